"""Theorem 2 and the steps of its proof: the binomial expansion (16)-(18), the bound (15a)-(15b)."""

from __future__ import annotations

import json
from math import comb

import numpy as np
import pytest
import scipy.linalg as sl
import sympy as sp

from paper_helpers import assert_decisions_agree_with_simulator, case_lhat
from theorems import get_claim, run_claim
from theorems.papers.mustafa_modares.theorem_2 import (
    STEP_SUM_BOUND,
    check_binomial,
    check_sum_bound,
    step_binomial_check,
    sum_bound_case,
)
from theorems.families import SymbolicResult
from theorems.instances import CaseInstance
from verify import Status


@pytest.fixture(scope="module")
def binomial() -> SymbolicResult:
    return step_binomial_check()


def test_binomial_counterexample_rechecked(binomial: SymbolicResult) -> None:
    assert binomial.holds is False
    json.dumps(binomial.to_dict(), allow_nan=False)
    A = np.array([[0.0, -1.0], [1.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    P = sl.solve_discrete_are(A, B, np.eye(2), np.eye(1))
    K = np.linalg.solve(1 + B.T @ P @ B, B.T @ P @ A)
    assert np.allclose(K, [[3**0.5 - 1, 0]], atol=1e-12)
    assert not np.allclose(A @ B @ K, B @ K @ A)
    lhat = case_lhat(binomial.counterexample["graph"])
    c, n = binomial.counterexample["gain"]["c"], 2
    X = np.kron(np.eye(n), A)
    Y = np.kron(lhat, np.linalg.solve(A, B @ K))
    Ac = X - c * np.kron(lhat, B @ K)

    def eq18(p: int) -> np.ndarray:
        return np.linalg.matrix_power(X, p) @ sum(comb(p, m) * np.linalg.matrix_power(-c * Y, m) for m in range(p + 1))

    assert np.allclose(Ac, eq18(1), atol=1e-12)
    assert not np.allclose(Ac @ Ac, eq18(2), atol=1e-6)
    drive = np.kron(np.eye(n), B) @ np.array([1.0, 0.0])
    x_true, x_eq18 = Ac @ Ac @ drive, eq18(2) @ drive
    assert not np.allclose(x_true, x_eq18, atol=1e-6)
    assert np.allclose(x_true, [float(sp.sympify(v)) for v in binomial.counterexample["x_true"]], atol=1e-12)
    assert np.allclose(x_eq18, [float(sp.sympify(v)) for v in binomial.counterexample["x_eq18"]], atol=1e-12)


def test_binomial_factorization_holds_when_the_factors_commute() -> None:
    """Single integrators: A = 1 commutes with everything, so eq. (16) factors for every power."""
    spec = {"agents": {"model": "single-integrator"}, "graph": {"name": "example-1"}, "gain": {"K": [[0.5]], "c": 1.0}}
    out = check_binomial(CaseInstance.parse(spec))
    assert out.status is Status.PROVED and out.evidence["factors_commute"]


def test_sum_bound_and_theorem_2_3() -> None:
    out = check_sum_bound(CaseInstance.parse(sum_bound_case(20, 1.0)))  # c = 0.5: A_c nonsingular, the sum grows past the bound
    assert out.status is Status.REFUTED and out.evidence["lhs"] > out.evidence["norm_f_k"] / out.evidence["lambda_min_modulus"][0]
    assert check_sum_bound(CaseInstance.parse(sum_bound_case(1, 1.0))).status is Status.HOLDS  # k = 1: the sum is f(0), within the bound
    # Example 1 as printed (c = 1): an eigenvalue of A_c is exactly 0, the bound is undefined, not violated
    assert STEP_SUM_BOUND.failed_hypotheses(CaseInstance.parse(sum_bound_case(20, 1.0, 1, 1.0))) == [STEP_SUM_BOUND.hypotheses[3].name]
    v = run_claim(get_claim("theorem-2.3"), examples=0)
    assert v.status is Status.REFUTED  # Example 1: ||x(k)|| grows, the bound (15b) is a constant


@pytest.mark.parametrize("claim_id", ["theorem-2.2", pytest.param("theorem-2.3", marks=pytest.mark.slow)])
def test_every_exact_decision_of_a_claim_agrees_with_the_simulator(claim_id: str) -> None:
    assert_decisions_agree_with_simulator(claim_id)


def test_an_intact_agent_that_never_deviates_is_the_strongest_kind_and_in_the_setting() -> None:
    """The paper's oscillators, a sensor attack along ker K on agent 3: Def. 2 counts agent 3 compromised, nothing is
    injected (eq. 10), so agents 4 and 5 never deviate (identically zero, exact): the strongest kind, in the text's
    setting (something coupled, A marginally stable)."""
    from theorems.papers.mustafa_modares.fixtures import oscillator_kernel_case
    from theorems.papers.mustafa_modares.theorem_2 import NEVER, THEOREM_22, check_theorem22

    inst = CaseInstance.parse(oscillator_kernel_case(3))
    assert THEOREM_22.failed_hypotheses(inst) == [] and THEOREM_22.outside_setting(inst) == ()
    assert inst.compromised == (2,) and inst.injected == ()
    out = check_theorem22(inst)
    assert out.status is Status.REFUTED and out.kind == f"{NEVER}Def. 2 reading only" == THEOREM_22.failure_kinds[1]
    assert out.evidence["identically_zero"] == [4, 5] and "never deviate" in out.summary


def test_a_decaying_attack_is_the_weaker_kind_and_b_zero_is_outside_the_setting() -> None:
    from theorems.papers.mustafa_modares.theorem_2 import DIES_OUT, THEOREM_22, check_theorem22

    decaying = {"agents": {"A": [[1.0]], "B": [[1.0]]}, "graph": {"edges": [[1, 2], [2, 1], [2, 3]]},
                "gain": {"K": [[0.6180339887498948]], "c": 1.6},
                "attack": [{"agent": 1, "channel": "sensor", "signal": "imp", "W": [[0.5]], "f0": [1.0]}]}
    out = check_theorem22(CaseInstance.parse(decaying))
    assert out.status is Status.REFUTED and out.kind.startswith(DIES_OUT) and out.evidence["identically_zero"] == []
    assert THEOREM_22.kind_rank(out.kind) > THEOREM_22.kind_rank(f"{THEOREM_22.failure_kinds[2]}")
    nothing = {"agents": {"A": [[0.5]], "B": [[0.0]]}, "graph": {"edges": [[1, 2]]}, "gain": {"K": [[0.0]], "c": 4.0},
               "attack": [{"agent": 1, "channel": "sensor", "signal": "const"}]}
    assert len(THEOREM_22.outside_setting(CaseInstance.parse(nothing))) == 2  # B K = 0, A = 1/2 not marginal


def test_theorem_2_1_paper_designs_carry_the_consensus_certificates_of_theorem_1() -> None:
    v = run_claim(get_claim("theorem-2.1"), examples=0)
    statuses = {p["instance"]: p["status"] for p in v.evidence["paper_instances"]}
    assert {d["statement"]["instance"]: d["verdict"] for d in v.certificates} == statuses  # all proved here
    assert all(d["statement"]["kind"] == "consensus" and d["steps"] and not d["rests_on_engine"] for d in v.certificates)
