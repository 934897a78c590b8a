"""Papers' claims as executable hypotheses and conclusions, with campaigns.

The engine (:class:`Claim`, campaigns, the corpus, strategies, the symbolic families, the
simulator's cross-check) and, per paper, a package of claims (:mod:`theorems.papers`) that the registry
(:mod:`theorems.registry`) holds. ``executable_claims()`` lists a paper's claims (default
this suite's first subject, Mustafa & Modares); ``run_claim(claim, examples, seed)``
decides one; ``check_case(claim, case, source)`` decides one on a user's case. An
:class:`Outcome` says what it rests on by a :class:`verify.verdict.DecidedBy` or a
:class:`Basis`; :func:`behaviour_status` turns exact long-run behaviours into a status.
A claim's instances arrive as case dicts and are typed once (:attr:`Claim.prepare`; for a
case, :class:`CaseInstance`). ``CATALOGUE_IDS`` is the default paper's catalogue, looked up
on first use.
"""

from __future__ import annotations

from .campaign import SHARD_EXAMPLES, check_case, confirm, interrupted, parts, run_claim, run_claims, shards
from .claim import Basis, Claim, Hypothesis, Instance, Outcome, behaviour_status
from .instances import CaseInstance
from .registry import (
    DEFAULT_PAPER,
    Paper,
    PaperError,
    PaperFigure,
    UnknownClaim,
    executable_claims,
    get_claim,
    get_paper,
    load_paper,
    paper_spec,
    register,
)

__all__ = [
    "CATALOGUE_IDS",
    "Basis",
    "CaseInstance",
    "Claim",
    "DEFAULT_PAPER",
    "SHARD_EXAMPLES",
    "Hypothesis",
    "Instance",
    "Outcome",
    "Paper",
    "PaperError",
    "PaperFigure",
    "UnknownClaim",
    "behaviour_status",
    "check_case",
    "confirm",
    "executable_claims",
    "get_claim",
    "get_paper",
    "interrupted",
    "load_paper",
    "register",
    "paper_spec",
    "parts",
    "run_claim",
    "run_claims",
    "shards",
]


def __getattr__(name: str) -> tuple[str, ...]:
    if name == "CATALOGUE_IDS":
        return get_paper(DEFAULT_PAPER).catalogue
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
