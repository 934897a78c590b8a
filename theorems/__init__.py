"""The paper's claims as executable hypotheses and conclusions, with campaigns.

``executable_claims()`` lists them; ``run_claim(claim, examples, seed)`` decides one;
``check_case(claim, case, source)`` decides one on a user's case.
"""

from .campaign import check_case, confirm, run_claim
from .catalogue import CATALOGUE_IDS, UnknownClaim, executable_claims, get_claim
from .claim import Claim, Hypothesis, Instance, Outcome

__all__ = [
    "CATALOGUE_IDS",
    "Claim",
    "Hypothesis",
    "Instance",
    "Outcome",
    "UnknownClaim",
    "check_case",
    "confirm",
    "executable_claims",
    "get_claim",
    "run_claim",
]
