"""Theorem 5's ranges: readings, compatibility with the Schur condition, exact decisions."""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction
from typing import Any

import mpmath
import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from sim import Case
from verify import Status
from verify.kernel import to_fmpq_mat
from verify.spectrum import exact_normalized_laplacian, laplacian_modes
from verify.region import admissible_c
from verify.theorem5 import (
    _RING,
    S,
    THETA,
    bounded_for_every_theta,
    theta_in_range,
    AffineLoop,
    Exosystem,
    LimitKind,
    exosystem_limit,
    lambda_min_bounds,
    lyapunov_d16,
    noise_limit,
    sinusoid_limit,
    theorem5_readings,
    theorem5_verdict,
)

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


def test_lambda_min_of_a_singular_T_is_exactly_zero() -> None:
    assert lambda_min_bounds(to_fmpq_mat([[0, 0], [0, 1]]), to_fmpq_mat([[3, 0], [0, 1]])) == (0, 0)


@given(st.integers(1, 50), st.integers(1, 50), st.integers(-20, 20), st.fractions(Fraction(-3), Fraction(3), max_denominator=7))
def test_lambda_min_bounds_bracket_the_generalized_eigenvalue(w1: int, w2: int, off: int, shift: Fraction) -> None:
    """2 x 2: lambda_min(W^-1 T) against the smaller root of det(T - x W) = 0 at 50 digits."""
    a11, a12, a22 = 1 + shift, Fraction(off, 10), 2 + shift
    W = to_fmpq_mat([[w1, 0], [0, w2]])
    T = to_fmpq_mat([[a11, a12], [a12, a22]])
    b = lambda_min_bounds(T, W, "T")
    assert b is not None
    lo, hi = b
    mpmath.mp.dps = 50
    mp = lambda x: mpmath.mpf(x.numerator) / x.denominator  # noqa: E731
    qa, qb, qc = mp(Fraction(w1 * w2)), -mp(a11 * w2 + a22 * w1), mp(a11 * a22 - a12 * a12)
    root = (-qb - mpmath.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
    assert mp(lo) <= root <= mp(hi)
    assert hi - lo <= Fraction(1, 10**6)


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


# --------------------------------------------------------------- theta -> 0+ on hand-made loops


def _scalar_loop(a: Fraction, b: Fraction, k: Fraction) -> AffineLoop:
    """One agent, n = m = 1: e+ = a e - b d + u, d+ = theta (k e + d) (the resilient form)."""
    return AffineLoop(to_fmpq_mat([[a, -b], [0, 0]]), to_fmpq_mat([[0, 0], [k, 1]]), 1)


def _col(*xs: int) -> Any:
    return to_fmpq_mat([[x] for x in xs])


ONE = to_fmpq_mat([[1]])


def _residue_at_1(a: float, b: float, k: float, theta: float, via_d: bool) -> float:
    """The steady value of e under a unit constant input, in floats: (s - theta) e = ... at s = 1."""
    den = (1 - theta) * (1 - a) + theta * b * k
    return abs(-b * theta / den) if via_d else abs((1 - theta) / den)


def test_a_constant_input_on_e_keeps_its_limit_as_theta_goes_to_0() -> None:
    loop = _scalar_loop(Fraction(1, 2), Fraction(1), Fraction(1, 4))
    [part] = exosystem_limit(loop, ONE, [Exosystem(_col(1, 0), _col(0, 0), ONE, ONE, 0)], "u")
    assert (part.where, part.kind, part.order, part.limit_loop_schur) == ("z = 1", LimitKind.PERSISTS, 0, True)
    assert part.limit_amplitude == pytest.approx(2.0) == pytest.approx(_residue_at_1(0.5, 1, 0.25, 1e-9, False))


def test_an_input_through_theta_vanishes_and_a_pole_reaching_1_grows() -> None:
    loop = _scalar_loop(Fraction(1, 2), Fraction(1), Fraction(1, 4))
    [part] = exosystem_limit(loop, ONE, [Exosystem(_col(0, 0), _col(0, 1), ONE, ONE, 0)], "x^a")
    assert (part.kind, part.order, part.limit_loop_schur) == (LimitKind.VANISHES, 1, True)
    # a = 1: the loop's pole tends to z = 1 as theta -> 0, the residue there grows like 1 / theta
    [grows] = exosystem_limit(_scalar_loop(Fraction(1), Fraction(1), Fraction(1, 4)), ONE,
                              [Exosystem(_col(1, 0), _col(0, 0), ONE, ONE, 0)], "u")
    assert (grows.kind, grows.order, grows.limit_loop_schur) == (LimitKind.GROWS, -1, None)
    assert _residue_at_1(1, 1, 0.25, 1e-3, False) > 100 * _residue_at_1(1, 1, 0.25, 1e-1, False)


def test_opposite_tables_of_different_starts_cancel_and_a_pole_inside_is_transient() -> None:
    loop = _scalar_loop(Fraction(1, 2), Fraction(1), Fraction(1, 4))
    up, down = Exosystem(_col(1, 0), _col(0, 0), ONE, ONE, 0), Exosystem(_col(-1, 0), _col(0, 0), ONE, ONE, 5)
    [part] = exosystem_limit(loop, ONE, [up, down], "u")
    assert (part.kind, part.order) == (LimitKind.VANISHES, None)
    decaying = Exosystem(_col(1, 0), _col(0, 0), to_fmpq_mat([[Fraction(1, 3)]]), ONE, 0)
    assert exosystem_limit(loop, ONE, [decaying], "u") == []


def test_sinusoids_are_read_at_their_transcendental_point() -> None:
    loop = _scalar_loop(Fraction(1, 2), Fraction(1), Fraction(1, 4))
    part = sinusoid_limit(loop, ONE, [(_col(1, 0), _col(0, 0), Fraction(0))], Fraction(1, 2), "sin")
    z = np.exp(0.5j)
    assert (part.kind, part.order, part.limit_loop_schur) == (LimitKind.PERSISTS, 0, True)
    assert part.limit_amplitude == pytest.approx(1 / abs(z - 0.5))
    small = sinusoid_limit(loop, ONE, [(_col(0, 0), _col(0, 1), Fraction(0))], Fraction(1, 2), "sin")
    assert (small.kind, small.order) == (LimitKind.VANISHES, 1)
    two = sinusoid_limit(loop, ONE, [(_col(1, 0), _col(0, 0), Fraction(0)), (_col(2, 0), _col(0, 0), Fraction(1))],
                         Fraction(1, 2), "sin")
    assert two.kind is LimitKind.UNDECIDED  # two phases at one order might cancel
    noise = noise_limit(loop, ONE, _col(1, 0), _col(0, 0), "random")
    assert (noise.kind, noise.order) == (LimitKind.PERSISTS, 0)


@given(st.fractions(Fraction(-9, 10), Fraction(9, 10), max_denominator=20),
       st.fractions(Fraction(1, 10), Fraction(2), max_denominator=10),
       st.fractions(Fraction(1, 10), Fraction(1), max_denominator=10))
def test_the_exact_limit_is_the_float_response_at_a_tiny_theta(a: Fraction, b: Fraction, k: Fraction) -> None:
    [part] = exosystem_limit(_scalar_loop(a, b, k), ONE, [Exosystem(_col(1, 0), _col(0, 0), ONE, ONE, 0)], "u")
    assert part.kind is LimitKind.PERSISTS and part.order == 0
    assert part.limit_amplitude == pytest.approx(_residue_at_1(float(a), float(b), float(k), 1e-10, False), rel=1e-6)


def test_a_loop_not_of_the_resilient_form_is_refused() -> None:
    loop = AffineLoop(to_fmpq_mat([[Fraction(1, 2), 0], [1, 0]]), to_fmpq_mat([[0, 0], [0, 1]]), 1)
    with pytest.raises(ValueError, match="resilient form"):
        exosystem_limit(loop, ONE, [Exosystem(_col(1, 0), _col(0, 0), ONE, ONE, 0)], "u")


# --------------------------------------------------------------- bounded for every theta of a range


def _poly(expr: str) -> Any:
    """An element of QQ[theta, s] from its text."""
    return _RING.from_sympy(sp.sympify(expr, locals={"theta": THETA, "s": S}))


HALF = Fraction(1, 2)  # theta < 1/sqrt(2)


def test_a_pole_that_leaves_the_circle_inside_the_range_gives_a_rational_witness_beyond_it() -> None:
    out = bounded_for_every_theta([(_poly("s - 2*theta"), True)], HALF)  # |2 theta| = 1 at theta = 1/2
    assert out.bounded is False and out.witness is not None
    assert Fraction(1, 2) < out.witness and out.witness**2 < HALF
    assert any(a <= Fraction(1, 2) <= b for a, b in out.touching)


def test_poles_inside_for_every_theta_are_bounded_with_no_critical_theta() -> None:
    out = bounded_for_every_theta([(_poly("(s - theta/2) * (s**2 + theta**2/4)"), True)], HALF)
    assert out.bounded is True and out.witness is None and out.touching == ()
    assert all(0 < t and t * t < HALF for t in out.samples)


def test_a_fixed_pole_on_the_circle_is_bounded_only_when_simple_under_a_deterministic_input() -> None:
    assert bounded_for_every_theta([(_poly("(s - 1) * (s - theta/3)"), True)], HALF).bounded is True
    assert bounded_for_every_theta([(_poly("(s - 1) * (s - theta/3)"), False)], HALF).bounded is False  # BIBO
    assert bounded_for_every_theta([(_poly("(s - 1)**2"), True)], HALF).bounded is False


def test_a_pole_touching_the_circle_at_one_theta_leaves_that_theta_open() -> None:
    # s = 1 - 4 (theta - 1/4)^2... a real root reaching z = 1 at theta = 1/4 only, inside elsewhere near it
    out = bounded_for_every_theta([(_poly("s - 1 + 4*(theta - 1/4)**2"), True)], Fraction(1, 16) * 3)
    assert out.bounded is True and len(out.touching) == 1
    (a, b), = out.touching
    assert a <= Fraction(1, 4) <= b and b - a <= Fraction(1, 10**9)


@pytest.mark.parametrize(("theta", "term", "inside"), [
    (Fraction(1, 2), (Fraction(1), Fraction(1)), True),  # 1/2 < 1/sqrt(3)
    (Fraction(3, 5), (Fraction(1), Fraction(1)), False),  # 3/5 > 1/sqrt(3)
    (Fraction(1, 2), (Fraction(1), Fraction(3)), None),  # 1/sqrt(5) < 1/2 < 1/sqrt(3): undecided
    (Fraction(9, 10), (Fraction(-5), Fraction(-3)), True),  # 2 + term <= 0: every theta
])
def test_theta_in_range_is_decided_on_the_enclosure_of_the_term(theta: Fraction, term: tuple, inside: bool | None) -> None:
    assert theta_in_range(theta, term) is inside
