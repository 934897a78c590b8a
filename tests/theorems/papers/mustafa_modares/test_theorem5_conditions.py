"""theorems/papers/mustafa_modares/theorem5_conditions.py: Theorem 5's ranges (readings, compatibility
with the Schur condition, exact decisions), the Lyapunov function (d16), and the paper's design
check in ``certify``."""

from __future__ import annotations

import dataclasses
from decimal import Decimal
from fractions import Fraction
from typing import Any

import numpy as np
import pytest

from sim import Case
from theorems.papers.mustafa_modares.theorem5_conditions import (
    CHECK_ID,
    MAX_DENSE_CHECK_AGENTS,
    design_checks,
    float_range_problem,
    lyapunov_d16,
    theorem5_readings,
    theorem5_verdict,
    theta_in_range,
)
from verify import Status
from verify.certify import CheckedDesign
from verify.systems import case_graph
from verify.kernel import to_fmpq_mat
from verify.region import admissible_c
from verify.spectrum import exact_normalized_laplacian, laplacian_modes

OSCILLATOR_PATH = [[2, 1], [2, 3], [3, 4], [4, 5]]  # lambda = 1/2 (x4): lambda_m = 1/2 exactly, c > 4


def _design(model: str, c, theta, edges: list) -> Case:
    return Case.from_dict({
        "agents": {"model": model},
        "graph": {"edges": edges},
        "gain": {"Q": "identity", "R": "identity", "c": c},
        "compensator": {"theta": theta},
    })


def _check(case: Case):
    lhat = case.graph.normalized_laplacian(sparse=False)
    eig = np.linalg.eigvals(lhat)
    eig = eig[np.abs(eig) > 1e-12]
    return eig, admissible_c(case.model.A, case.design.BK, list(eig))


def test_single_integrators_on_example_1_make_theorem_5_vacuous() -> None:
    """lambda = 1, 1/2, 1/2: Theorem 5 asks c > 2 / lambda_m = 4, Schur needs c < 2."""
    case = _design("single-integrator", 1.0, 0.3, [[2, 1], [1, 2], [2, 3], [1, 4]])
    eig, adm = _check(case)
    v = theorem5_verdict(case.design, eig, adm)
    assert v.status is Status.VACUOUS
    assert all(r["c_range"][0] == 4.0 for r in v.evidence["readings"])
    assert all(r["c_rigorous"] == "failed" for r in v.evidence["readings"])


def test_upper_bound_on_c_is_infinite_when_m_is_less_than_n() -> None:
    """T = K^T B^T P B K has rank m < n, so lambda_min(T Q1^-1) = 0 (exactly: det T = 0)."""
    case = _design("oscillator", 5.0, 0.3, OSCILLATOR_PATH)
    eig, adm = _check(case)
    for r in theorem5_readings(case.design, eig, adm):
        assert r.c_range.high == float("inf")
        assert r.c_ok and r.theta_ok and r.compatible_with_schur  # c = 5 lies in (4, 5.46)
        assert r.c_decided is True and r.theta_decided is True
        assert r.lambda_m_bounds == (Fraction(1, 2), Fraction(1, 2))
    assert theorem5_verdict(case.design, eig, adm).status is Status.PROVED


def test_theta_too_large_is_refuted() -> None:
    case = _design("oscillator", 5.0, 0.9, OSCILLATOR_PATH)
    eig, adm = _check(case)
    v = theorem5_verdict(case.design, eig, adm)
    assert v.status is Status.REFUTED
    assert all(r["theta_rigorous"] == "failed" for r in v.evidence["readings"])


def test_c_just_above_the_bound_is_met_although_its_float_is_not() -> None:
    """c = 4 + 1e-17 rounds to 4.0, which fails 2 / lambda_m < c in floats; exactly it holds."""
    case = _design("oscillator", Decimal("4.00000000000000001"), Decimal("0.3"), OSCILLATOR_PATH)
    assert case.design.c == 4.0
    eig, adm = _check(case)
    readings = theorem5_readings(case.design, eig, adm)
    assert not any(r.c_ok for r in readings)  # the float comparison
    assert all(r.c_decided is True for r in readings)
    assert theorem5_verdict(case.design, eig, adm).status is Status.PROVED


def test_c_on_the_bound_is_refuted_exactly() -> None:
    case = _design("oscillator", Decimal("4"), Decimal("0.3"), OSCILLATOR_PATH)
    eig, adm = _check(case)
    assert all(r.c_decided is False for r in theorem5_readings(case.design, eig, adm))
    assert theorem5_verdict(case.design, eig, adm).status is Status.REFUTED


def test_theta_below_one_over_sqrt_2_is_not_falsely_refuted() -> None:
    """theta = 0.70710678118654752 < 1/sqrt(2) (the kron-all bound), but its float is above
    float(1/sqrt(2)): floats fail every reading; exactly the kron-all readings hold and the
    kron-nonzero ones fail, so the readings disagree."""
    case = _design("oscillator", Decimal("5"), Decimal("0.70710678118654752"), OSCILLATOR_PATH)
    eig, adm = _check(case)
    readings = theorem5_readings(case.design, eig, adm)
    assert not any(r.c_ok and r.theta_ok for r in readings)
    by_name = {r.name.split("theta: ")[1]: r.theta_decided for r in readings}
    assert by_name == {"kron-all": True, "kron-nonzero": False}
    assert theorem5_verdict(case.design, eig, adm).status is Status.INCONCLUSIVE


def test_eigenvalues_of_another_graph_leave_the_decisions_open() -> None:
    case = _design("oscillator", 5.0, 0.3, OSCILLATOR_PATH)
    eig, adm = _check(case)
    readings = theorem5_readings(case.design, eig[:2], adm)
    assert all(r.c_decided is None and r.theta_decided is None for r in readings)
    assert theorem5_verdict(case.design, eig[:2], adm).status is Status.HOLDS  # floats only


@pytest.mark.parametrize(("model", "c", "theta", "edges"), [
    ("oscillator", 5.0, 0.3, OSCILLATOR_PATH),  # exact lambda_m = 1/2: proved
    ("oscillator", 1.0, 0.3, OSCILLATOR_PATH),  # c < 2 / lambda_m: refuted
    ("auv-diving", 2.0, 0.3, [[1, 2], [2, 3], [3, 4], [4, 1], [1, 3]]),  # irrational lambda in balls
])
def test_the_rigorous_boxes_alone_decide_as_the_dense_eigenvalues_do(model: str, c: float, theta: float, edges: list) -> None:
    """On a large network certify gives no float eigenvalues, only ``laplacian_modes``: the
    rigorous decisions are the same, and so is the verdict, ending by its own logic."""
    case = _design(model, c, theta, edges)
    eig, adm = _check(case)
    spectrum = laplacian_modes(case.graph)
    dense, boxes = theorem5_readings(case.design, eig, adm), theorem5_readings(case.design, None, adm, spectrum)
    assert [(r.c_decided, r.theta_decided, r.lambda_m_bounds) for r in dense] == \
        [(r.c_decided, r.theta_decided, r.lambda_m_bounds) for r in boxes]
    for r in boxes:  # the float lambda_m is the midpoint of its proved enclosure
        lo, hi = r.lambda_m_bounds
        assert float(lo) <= r.lambda_m <= float(hi)
    assert theorem5_verdict(case.design, None, adm, spectrum=spectrum).status is theorem5_verdict(case.design, eig, adm).status
    with pytest.raises(ValueError, match="lhat_eigenvalues is None"):
        theorem5_readings(case.design, None, adm)


def test_d16_is_decided_on_the_exact_laplacian() -> None:
    case = Case.from_dict({
        "agents": {"model": "oscillator"},
        "graph": {"edges": [[2, 1, Decimal("0.1")], [1, 2], [2, 3, Decimal("0.3")]]},
        "gain": {"Q": "identity", "R": "identity", "c": Decimal("1.1")},
        "compensator": {"theta": Decimal("0.3")},
    })
    flags = lyapunov_d16(case.design, case.graph.normalized_laplacian(sparse=False))
    assert flags.lhat_source.startswith("exact: the graph's Lhat")
    assert flags.v_positive_definite is False  # Lhat 1 = 0: V vanishes on 1 kron v (every design)
    assert flags.q2_symmetric is False
    other = lyapunov_d16(case.design, np.eye(3))  # not the graph's Lhat: its binary values count
    assert other.lhat_source == "the binary values of the float Lhat given"
    assert other.q2_symmetric is True and other.q2_positive_definite is True
    exact = lyapunov_d16(case.design, exact_normalized_laplacian(case.graph))  # recognized exactly, same flags
    assert exact == flags
    given = lyapunov_d16(case.design, to_fmpq_mat(np.eye(3)))
    assert given.lhat_source == "exact, as given" and given.q2_positive_definite is True


@pytest.mark.parametrize("theta", ["0.2", "0.05"])
def test_verdict_carries_d16_flags(theta: str) -> None:
    case = _design("oscillator", Decimal("5"), Decimal(theta), OSCILLATOR_PATH)
    eig, adm = _check(case)
    v = theorem5_verdict(case.design, eig, adm, case.graph.normalized_laplacian(sparse=False))
    assert v.status is Status.PROVED
    assert v.evidence["lyapunov_d16_with_R2_identity"]["v_positive_definite"] is False


@pytest.mark.parametrize(("theta", "term", "inside"), [
    (Fraction(1, 2), (Fraction(1), Fraction(1)), True),  # 1/2 < 1/sqrt(3)
    (Fraction(3, 5), (Fraction(1), Fraction(1)), False),  # 3/5 > 1/sqrt(3)
    (Fraction(1, 2), (Fraction(1), Fraction(3)), None),  # 1/sqrt(5) < 1/2 < 1/sqrt(3): undecided
    (Fraction(9, 10), (Fraction(-5), Fraction(-3)), True),  # 2 + term <= 0: every theta
])
def test_theta_in_range_is_decided_on_the_enclosure_of_the_term(theta: Fraction, term: tuple, inside: bool | None) -> None:
    assert theta_in_range(theta, term) is inside


def _checked(case: Case) -> CheckedDesign:
    """What certify gives the hook: the design on the checks' graph and its spectrum."""
    graph = case_graph(case)
    return CheckedDesign(case, dataclasses.replace(case.design, graph=graph), laplacian_modes(graph))


def test_the_design_check_is_none_without_a_compensator_and_vacuous_for_a_given_k() -> None:
    plain = Case.from_dict({"agents": {"model": "oscillator"}, "graph": {"edges": OSCILLATOR_PATH},
                            "gain": {"Q": "identity", "R": "identity", "c": 5.0}})
    assert design_checks(_checked(plain)) == []
    given_k = Case.from_dict({"agents": {"model": "single-integrator"}, "graph": {"edges": [[1, 2]]},
                              "gain": {"K": [[1]], "c": 1}, "compensator": {"theta": 0.5}})
    (v,) = design_checks(_checked(given_k))
    assert (v.id, v.status) == (CHECK_ID, Status.VACUOUS) and "(d7)-(d8)" in v.summary


def test_the_design_check_is_the_verdict_on_the_dense_eigenvalues_with_d16() -> None:
    case = _design("oscillator", Decimal("5"), Decimal("0.3"), OSCILLATOR_PATH)
    (v,) = design_checks(_checked(case))
    eig, adm = _check(case)
    assert v == theorem5_verdict(case.design, eig, adm, case.graph.normalized_laplacian(sparse=False))
    assert v.status is Status.PROVED and "lyapunov_d16_with_R2_identity" in v.evidence


def test_an_entry_past_the_float_range_is_named_and_inconclusive() -> None:
    case = Case.from_dict({"agents": {"A": [[1]], "B": [[1]]}, "graph": {"edges": [[1, 2], [2, 1]]},
                           "gain": {"Q": [[1e300]], "R": [[1]], "c": 1}, "compensator": {"theta": 0.5}})
    assert float_range_problem(case.design).startswith("gain.Q[1][1] is 1e+300")
    (v,) = design_checks(_checked(case))
    assert v.status is Status.INCONCLUSIVE and "gain.Q[1][1] is 1e+300" in v.summary
    assert float_range_problem(_design("oscillator", 5.0, 0.3, OSCILLATOR_PATH).design) is None


@pytest.mark.parametrize(("model", "graph", "listen"), [
    ("auv-diving", "path:400", "first"),  # exact modes 1/2 (pinned path)
    ("oscillator", "cycle:400", None),  # arcs of a cycle
])
def test_past_the_dense_limit_the_mode_boxes_decide(model: str, graph: str, listen: str | None) -> None:
    spec: dict[str, Any] = {"agents": {"model": model}, "graph": {"name": graph},
                            "gain": {"Q": "identity", "R": "identity", "c": 2.0 if model == "auv-diving" else 1.0},
                            "compensator": {"theta": 0.3}}
    if listen is not None:
        spec["leader"] = {"sign": -1, "listeners": [1]}
    case = Case.from_dict(spec)
    assert case_graph(case).n > MAX_DENSE_CHECK_AGENTS
    (v,) = design_checks(_checked(case))
    assert v.status is not Status.INCONCLUSIVE and "too large" not in v.summary, v.summary
    assert all(r["lambda_m_bounds"] is not None for r in v.evidence["readings"])


def test_without_the_spectrum_a_large_network_is_too_large(monkeypatch: pytest.MonkeyPatch) -> None:
    import verify.certify as certify_module

    monkeypatch.setattr(certify_module, "MAX_SPECTRUM_AGENTS", 150)
    case = Case.from_dict({"agents": {"model": "single-integrator"}, "graph": {"name": "random:200"},
                           "gain": {"Q": [[1.0]], "R": [[1.0]], "c": 0.5}, "compensator": {"theta": 0.5}})
    (v,) = design_checks(CheckedDesign(case, case.design, None))
    assert v.status is Status.INCONCLUSIVE
    assert v.summary.startswith("too large for this check (200 agents; limit MAX_SPECTRUM_AGENTS = 150)")
