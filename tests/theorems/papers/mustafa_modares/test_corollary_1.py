"""Corollary 1: an IMP-based attack and the H-infinity protocol, against the simulator."""

from __future__ import annotations

import numpy as np

from paper_helpers import assert_decisions_agree_with_simulator
from sim import Case, simulate
from theorems.papers.mustafa_modares.corollary_1 import COROLLARY_1, check_corollary1
from theorems.papers.mustafa_modares.fixtures import ROTATION, oscillator_case
from theorems.instances import CaseInstance
from verify.verdict import RIGOROUS
from verify.longrun import CONVERGES


def test_the_outcome_on_the_rotation_attack_matches_a_simulation() -> None:
    """The oscillators under the IMP attack W = A on agent 3 (a non-root): what the exact decision says of the
    intact agents' eps the simulation shows."""
    spec = oscillator_case(3, ROTATION)
    assert COROLLARY_1.failed_hypotheses(CaseInstance.parse(spec)) == []
    out = check_corollary1(CaseInstance.parse(spec))
    assert out.status in RIGOROUS
    traj = simulate(Case.from_dict({**spec, "run": {"steps": 500, "seed": 1}}))
    intact = [0, 1, 3, 4]
    late = np.abs(traj.eps[-50:, intact]).max()
    assert bool(late < 1e-6) is (out.evidence["eps_intact"]["Def. 2"] == CONVERGES)


def test_every_exact_decision_of_the_claim_agrees_with_the_simulator() -> None:
    assert_decisions_agree_with_simulator("corollary-1")


def test_the_evidence_says_only_what_was_decided() -> None:
    """Nothing about an H-infinity design is decided: a refutation speaks of the intact agents' local errors only."""
    from theorems.papers.mustafa_modares.fixtures import example_1_case
    from verify import Status

    out = check_corollary1(CaseInstance.parse(example_1_case(1)))
    assert out.status is Status.REFUTED and "H-infinity" not in out.summary and "do not tend to 0" in out.summary
