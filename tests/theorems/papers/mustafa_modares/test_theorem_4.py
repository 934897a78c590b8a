"""Theorem 4: single integrators under a constant attack, on the paper's own example."""

from __future__ import annotations

from paper_helpers import assert_decisions_agree_with_simulator
from sim import Case, simulate
from theorems.papers.mustafa_modares.fixtures import example_1_case
from theorems.papers.mustafa_modares.theorem_4 import check_theorem4
from theorems.instances import CaseInstance
from verify import Status


def test_theorem_4_fails_on_the_papers_own_example() -> None:
    """Example 1, u_ac = 1 on agent 1 (a root): agent 3 tracks agent 2 with a constant lag, eps_3 -> 1/2."""
    out = check_theorem4(CaseInstance.parse(example_1_case(1)))
    assert out.status is Status.REFUTED
    traj = simulate(Case.from_dict({**example_1_case(1), "run": {"steps": 200, "x0": [[1.0], [3.0], [-2.0], [5.0]]}}))
    assert abs(traj.eps[-1, 2, 0] - 0.5) < 1e-9  # the simulation agrees: eps_3 does not vanish
    assert check_theorem4(CaseInstance.parse(example_1_case(3))).status is Status.PROVED  # attack on a non-root agent: it holds


def test_every_exact_decision_of_the_claim_agrees_with_the_simulator() -> None:
    assert_decisions_agree_with_simulator("theorem-4")


def test_value_equivalent_constants_get_the_same_verdict() -> None:
    """An imp table W = [[1]], a sin of frequency 0, a split table: the same constant attack as u_ac = 1."""
    from theorems import get_claim

    claim = get_claim("theorem-4")
    base = example_1_case(1)
    for table in ({"signal": "imp", "W": [[1]], "f0": [1]}, {"signal": "sin", "frequency": 0.0, "phase": 1.0}):
        inst = CaseInstance.parse({**base, "attack": [{"agent": 1, **table}]})
        assert claim.failed_hypotheses(inst) == [] and claim.check(inst).status is Status.REFUTED
    late = CaseInstance.parse({**base, "attack": [{"agent": 1, "signal": "const", "start": 2}]})
    out = claim.check(late)
    assert claim.failed_hypotheses(late) == [] and out.status is Status.REFUTED
    assert out.kind.endswith("from the launch on only") and out.kind in claim.failure_kinds
