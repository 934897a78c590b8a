"""Theorem 3: IMP-based attacks, decided exactly and re-checked by simulation."""

from __future__ import annotations

import numpy as np
import pytest

from paper_helpers import assert_decisions_agree_with_simulator
from sim import Case, simulate
from theorems import get_claim
from theorems.papers.mustafa_modares.theorem_3 import check_theorem31, check_theorem32
from theorems.instances import CaseInstance
from verify import Status

THEOREM_31_COUNTEREXAMPLE = {
    "agents": {"A": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]], "B": [[1.0, 0.0], [0.0, 1.0], [1.0, -1.0]]},
    "graph": {"edges": [[1, 2]], "agents": 2},
    "gain": {"Q": "identity", "R": "identity", "c": 1.0},
    "attack": [{"agent": 1, "channel": "actuator", "signal": "imp", "W": [[-1.0]], "f0": [1.0], "C": [[1.0], [1.0]]}],
}


def test_imp_attack_that_misses_the_mode_is_a_counterexample_to_theorem_31() -> None:
    """W = [-1] is IMP for A = diag(1, 1, -1), but B C = (1, 1, 0)^T never reaches A's -1 mode."""
    claim = get_claim("theorem-3.1")
    assert claim.failed_hypotheses(CaseInstance.parse(THEOREM_31_COUNTEREXAMPLE)) == []
    assert check_theorem31(CaseInstance.parse(THEOREM_31_COUNTEREXAMPLE)).status is Status.REFUTED
    traj = simulate(Case.from_dict({**THEOREM_31_COUNTEREXAMPLE, "run": {"steps": 400, "seed": 1}}))
    late, early = np.abs(traj.x[300:]).max(), np.abs(traj.x[100:200]).max()
    assert late < 1.5 * early  # the simulation agrees: no growth
    resonant = {**THEOREM_31_COUNTEREXAMPLE, "attack": [{**THEOREM_31_COUNTEREXAMPLE["attack"][0], "C": [[1.0], [0.0]]}]}
    assert check_theorem31(CaseInstance.parse(resonant)).status is Status.PROVED  # B C = (1, 0, 1): it reaches the mode


def test_random_attack_on_a_root_destabilizes_single_integrators() -> None:
    spec = {"agents": {"model": "single-integrator"}, "graph": {"edges": [[1, 2]]}, "gain": {"K": [[0.6]], "c": 1.0},
            "attack": [{"agent": 1, "signal": "random"}]}
    assert check_theorem32(CaseInstance.parse(spec)).status is Status.REFUTED  # a bounded input drives a random walk


@pytest.mark.parametrize("claim_id", ["theorem-3.1", pytest.param("theorem-3.2", marks=pytest.mark.slow)])
def test_every_exact_decision_of_a_claim_agrees_with_the_simulator(claim_id: str) -> None:
    assert_decisions_agree_with_simulator(claim_id)


#: Integrators A = B = 1 on 1 <-> 2 (two roots, p = (1/2, 1/2)): opposite constant attacks cancel in S(k).
TWO_ROOTS = {"agents": {"A": [[1.0]], "B": [[1.0]]}, "graph": {"edges": [[1, 2], [2, 1]], "agents": 2},
             "gain": {"K": [[0.6180339887498948]], "c": 3.0}}


def test_theorem_31_read_on_a_root_node_is_refuted_apart_from_s_nonzero() -> None:
    claim = get_claim("theorem-3.1")
    for tables in ([{"agent": 1, "signal": "const"}, {"agent": 2, "signal": "const", "amplitude": -1.0}],
                   [{"agent": 1, "channel": "sensor", "signal": "const"}]):
        inst = CaseInstance.parse({**TWO_ROOTS, "attack": tables})
        assert claim.failed_hypotheses(inst) == []
        out = claim.check(inst)
        assert out.status is Status.REFUTED and out.kind == "on a root node only"
        assert out.kind in claim.failure_kinds
    inst = CaseInstance.parse({**TWO_ROOTS, "attack": [{"agent": 1, "signal": "const"}]})
    assert claim.check(inst).status is Status.PROVED


def test_a_split_impulse_is_not_imp_for_theorem_31() -> None:
    claim = get_claim("theorem-3.1")
    inst = CaseInstance.parse({**TWO_ROOTS, "attack": [{"agent": 1, "signal": "const"},
                                                       {"agent": 1, "signal": "const", "amplitude": -1.0, "start": 1}]})
    assert claim.failed_hypotheses(inst) and "IMP" in claim.failed_hypotheses(inst)[0]


def test_a_random_attack_is_decided_as_its_input_class() -> None:
    spec = {**TWO_ROOTS, "graph": {"edges": [[1, 2]], "agents": 2}, "attack": [{"agent": 1, "signal": "random"}]}
    out = get_claim("theorem-3.2").check(CaseInstance.parse(spec))
    assert out.status is Status.REFUTED and out.kind == "instability"
    assert "some bounded input" in out.summary and "realization" in out.evidence["reading"]
