"""Mustafa & Modares, "Attack Analysis and Resilient Control Design for Discrete-Time Distributed
Multi-Agent Systems": its claims, grouped as the paper is.

One module per section or theorem, with the proof steps the paper uses there:
:mod:`.laplacian` (Sec. II-B, Lemma 1), :mod:`.theorem_1`, :mod:`.theorem_2` (with the
steps of its proof, eqs. 15a-18), :mod:`.theorem_3`, :mod:`.example_1`, :mod:`.lemma_2`,
:mod:`.theorem_4`, :mod:`.remark_3`, :mod:`.corollary_1`, :mod:`.corollary_2`,
:mod:`.theorem_5` (Lemma 3, (d7)-(d8) and the steps of its proof) and
:mod:`.simulations` (Sec. V). They share the paper's instances (:mod:`.fixtures`), its
hypotheses (:mod:`.hypotheses`) and a few conclusions (:mod:`.checks`); no claim module
imports another. Its hooks into ``certify`` and ``sweep``: :mod:`.theorem5_conditions`
(the ``theorem-5-conditions`` check and its advice) and :mod:`.ranges` (the ranges
of Theorems 1 and 5 the figures draw). ``PAPER`` is the record the registry (:mod:`theorems.registry`) holds;
the claim modules are imported when ``PAPER.claims()`` is first called. The scenario files
of the paper's figures (``scenarios/``) and the corpus of counterexamples (``corpus/``) are
package data beside this module, so an installed package has them too.
"""

from __future__ import annotations

import importlib
from functools import cache
from pathlib import Path

from fractions import Fraction
from typing import TYPE_CHECKING

from theorems.claim import Claim
from theorems.registry import Paper, PaperFigure

if TYPE_CHECKING:
    from sim import Case
    from theorems.stated_ranges import StatedRanges
    from verify.certify import CheckedDesign
    from verify.verdict import Verdict

#: Every claim id of the catalogue (docs/contracts.md, "Claim ids"), in the paper's order.
CATALOGUE = (
    "laplacian-spectrum", "lemma-1", "theorem-1", "theorem-2.1", "theorem-2.2", "theorem-2.3",
    "theorem-3.1", "theorem-3.2", "lemma-2", "theorem-4", "corollary-1", "corollary-2.1",
    "corollary-2.2", "corollary-2.3", "lemma-3", "theorem-5", "step-eq-d8", "step-binomial",
    "step-sum-bound", "step-q2-positive", "step-lyapunov-d16", "remark-3", "example-1",
    "sim-leader-follower", "sim-leaderless",
)

#: The claim modules, in the paper's order.
MODULES = ("laplacian", "theorem_1", "theorem_2", "theorem_3", "example_1", "lemma_2", "theorem_4", "remark_3",
           "corollary_1", "corollary_2", "theorem_5", "simulations")

#: The paper's simulation figures, the example that reproduces each, what the paper says,
#: and the claim (and statement key prefix) whose verdict says what the suite found.
FIGURES = (
    PaperFigure("lf1", "auv-healthy.toml", "Agents' depth in healthy mode: the followers track the leader's depth.",
                "sim-leader-follower", "lf1"),
    PaperFigure("lf2", "auv-attack-3.toml", "Attack on AUV 3 (non-root) from t = 61: reachable agents deviate while "
                "the local errors of intact agents go to zero.", "sim-leader-follower", "lf2"),
    PaperFigure("lf4", "auv-attack-3-compensated.toml", "With the compensator from t = 61: the agents reach the "
                "desired consensus and the local errors go to almost zero.", "sim-leader-follower", "lf4"),
    PaperFigure("lf6a", "auv-attack-2.toml", "Constant attack on AUV 2 (root): the reachable agents are affected.",
                "sim-leader-follower", "lf6a"),
    PaperFigure("lf6b", "auv-attack-2-compensated.toml", "With the compensator: the agents achieve the desired "
                "consensus.", "sim-leader-follower", "lf6b"),
    PaperFigure("s3a", "oscillator-attack-2.toml", "IMP-based attack sin(k) on agent 2 (root): the whole network is "
                "destabilized.", "sim-leaderless", "s3a"),
    PaperFigure("s3b", "oscillator-attack-2-compensated.toml", "With the compensator: consensus despite the attack "
                "on the root.", "sim-leaderless", "s3b"),
    PaperFigure("s1", "oscillator-attack-3.toml", "Attack on agent 3 (non-root): agents 4 and 5 do not converge; "
                "intact agents' local errors go to zero.", "sim-leaderless", "s1"),
    PaperFigure("s2", "oscillator-attack-3-compensated.toml", "With the compensator: consensus and local errors to "
                "zero.", "sim-leaderless", "s2"),
    PaperFigure("example-1", "example-1-attack.toml", "Example 1: under the attack on agent 1 the states go to "
                "infinity.", "example-1", None),
)


@cache
def _found() -> tuple[Claim, ...]:
    return tuple(c for name in MODULES for c in importlib.import_module(f"{__name__}.{name}").CLAIMS)


def claims() -> dict[str, Claim]:
    """The executable claims by id, in catalogue order (the claim modules are imported on the first call)."""
    found = {c.id: c for c in _found()}
    return {i: found[i] for i in CATALOGUE if i in found}


#: What to change when the paper's design check is refuted, inconclusive or vacuous (the certificate's advice).
CHECK_ADVICE = {
    "theorem-5-conditions": "Theorem 5's ranges are sufficient conditions; if they cannot hold together with the Schur "
                            "condition, the theorem gives no guarantee for this model and graph, whatever theta is.",
}


def design_checks(checked: CheckedDesign) -> list[Verdict]:
    """The paper's checks in ``certify``: :func:`.theorem5_conditions.design_checks` (imported on the first call)."""
    from .theorem5_conditions import design_checks as checks

    return checks(checked)


def stated_ranges(case: Case, c_window: tuple[Fraction, Fraction]) -> StatedRanges:
    """The paper's ranges of c and theta: :func:`.ranges.stated_ranges` (imported on the first call)."""
    from .ranges import stated_ranges as ranges

    return ranges(case, c_window)


PAPER = Paper(
    id="mustafa-modares",
    title="Mustafa & Modares, verified",
    catalogue=CATALOGUE,
    claims=claims,
    figures=FIGURES,
    examples=Path(__file__).resolve().parent / "scenarios",
    corpus=Path(__file__).resolve().parent / "corpus",
    out="reports/paper",
    reference="Attack Analysis and Resilient Control Design for Discrete-Time Distributed Multi-Agent Systems",
    design_checks=design_checks,
    check_advice=CHECK_ADVICE,
    stated_ranges=stated_ranges,
)
