"""The DARE design (d7)-(d8): a known-answer table and degenerate answers."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim import AgentModel
from verify import Status, schur_certificate
from verify.dare import solve_riccati, dare_verdict

GOLDEN = (1 + 5**0.5) / 2

# (model, known K, known closed-loop spectral radius, source, tolerance)
KNOWN = [
    ("single-integrator", [[1 / GOLDEN]], 1 / GOLDEN**2, "scalar DARE p^2 = p + 1 with Q1 = R1 = 1: p = golden ratio", 1e-12),
    ("oscillator", [[3**0.5 - 1, 0.0]], None, "DARE of eq. (d1) with Q1 = I, R1 = 1, solved symbolically: K = [sqrt(3) - 1, 0]", 1e-12),
]


@pytest.mark.parametrize(("name", "K", "radius", "source", "tol"), KNOWN, ids=[k[0] for k in KNOWN])
def test_known_answers(name: str, K: list, radius: float | None, source: str, tol: float) -> None:
    m = AgentModel.named(name)
    sol = solve_riccati(m.A, m.B, np.eye(m.n), np.eye(m.m))
    assert np.allclose(sol.K, K, rtol=0, atol=tol), source
    if radius is not None:
        assert abs(sol.closed_loop.radius_upper - radius) < tol
    assert dare_verdict(sol).status is Status.PROVED


def test_oscillator_gain_is_the_symbolic_solution() -> None:
    import sympy as s

    p1, p2, p3 = s.symbols("p1 p2 p3", real=True)
    A = s.Matrix([[0, -1], [1, 0]])
    B = s.Matrix([[0], [1]])
    P = s.Matrix([[p1, p2], [p2, p3]])
    rbar = 1 + (B.T * P * B)[0]
    eq = A.T * P * A - P - A.T * P * B * B.T * P * A / rbar + s.eye(2)
    sols = s.solve([eq[0, 0], eq[0, 1], eq[1, 1]], [p1, p2, p3], dict=True)
    positive = [x for x in sols if all(v.is_real for v in x.values()) and (P.subs(x)).is_positive_definite]
    assert len(positive) == 1
    K = (B.T * P.subs(positive[0]) * A / (1 + (B.T * P.subs(positive[0]) * B)[0])).applyfunc(s.nsimplify)
    assert s.simplify(K[0] - (s.sqrt(3) - 1)) == 0 and K[1] == 0


def test_auv_design_with_identity_weights() -> None:
    """Sec. V-A: Q1 = R1 = I for the Sentry diving model."""
    m = AgentModel.named("auv-diving")
    sol = solve_riccati(m.A, m.B, np.eye(4), np.eye(2))
    v = dare_verdict(sol)
    assert v.status is Status.PROVED
    assert sol.closed_loop.radius_upper < 0.672  # source: eigenvalues of A - BK, tolerance 1e-3
    # (d8) as printed (= Q1) is off by 2 Q1 from the standard DARE the gain solves
    assert abs(sol.residual_as_printed - 2.0) < 1e-9
    # the printed leader gain: A - B K0 is stable, A + B K0 (as printed, u0 = K0 x0) is not
    assert schur_certificate(m.A - m.B @ m.K0).certified
    assert schur_certificate(m.A + m.B @ m.K0).refuted


def test_zero_weight_is_never_proved() -> None:
    m = AgentModel.named("oscillator")
    sol = solve_riccati(m.A, m.B, np.zeros((2, 2)), np.eye(1))
    assert sol.residual < 1e-12  # scipy's answer passes a residual check ...
    v = dare_verdict(sol)
    assert v.status is Status.INCONCLUSIVE  # ... and is still not a certificate
    assert not sol.closed_loop.certified


@given(st.integers(1, 4), st.integers(1, 3), st.integers(0, 10**6))
def test_proved_designs_re_verify(n: int, m: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    A = rng.uniform(-1.5, 1.5, (n, n))
    B = rng.uniform(-1, 1, (n, m))
    Q = np.eye(n) + 0.1 * np.diag(rng.uniform(0, 1, n))
    try:
        sol = solve_riccati(A, B, Q, np.eye(m))
    except (np.linalg.LinAlgError, ValueError):
        return  # not stabilizable: nothing to certify
    v = dare_verdict(sol)
    if v.status is Status.PROVED:
        assert schur_certificate(A - B @ sol.K).certified
        assert np.min(np.linalg.eigvalsh(sol.P)) > 0
        assert np.max(np.abs(np.linalg.eigvals(A - B @ sol.K))) < 1


def test_design_riccati_checks_the_weights_and_system_as_written(tmp_path) -> None:
    from fractions import Fraction

    import sympy as sp

    from sim import load_case
    from verify.dare import design_riccati
    from verify.kernel import to_fmpq_mat

    path = tmp_path / "design.toml"
    path.write_text('[agents]\nA = [[0.65, 0.54], [0.21, 1.48]]\nB = [[0.08], [0.13]]\n[graph]\nedges = [[1, 2]]\n'
                    '[gain]\nQ = [[1.5, 0.1], [0.1, 2.0]]\nR = [[0.7]]\nc = 1\n', encoding="utf-8")
    d = load_case(path).design
    sol = design_riccati(d)
    assert dare_verdict(sol).status is Status.PROVED and sol.weights_positive_definite
    A = sp.Matrix([[sp.Rational(13, 20), sp.Rational(27, 50)], [sp.Rational(21, 100), sp.Rational(37, 25)]])
    B = sp.Matrix([[sp.Rational(2, 25)], [sp.Rational(13, 100)]])
    Q, R = sp.Matrix([[sp.Rational(3, 2), sp.Rational(1, 10)], [sp.Rational(1, 10), 2]]), sp.Matrix([[sp.Rational(7, 10)]])
    P = sp.Matrix(2, 2, lambda i, j: sp.Rational(Fraction(float(sol.P[i, j]))))
    K = sp.Matrix(1, 2, lambda i, j: sp.Rational(Fraction(float(sol.K[i, j]))))
    res = A.T * P * A - P - A.T * P * B * (R + B.T * P * B).inv() * B.T * P * A + Q
    exact_norm = max(sum(abs(res[i, j]) for i in range(2)) for j in range(2))
    assert Fraction(math.nextafter(sol.residual, 0)) < Fraction(str(exact_norm)) <= Fraction(sol.residual)  # rounded up
    assert sol.closed_loop == schur_certificate(to_fmpq_mat([[Fraction(str(x)) for x in row] for row in (A - B * K).tolist()]),
                                                name="A - BK")
    assert np.array_equal(sol.K, d.K)  # the design's gain is the one checked


def test_a_weight_that_is_not_exactly_symmetric_is_not_certified() -> None:
    m = AgentModel.named("oscillator")
    Q = [[Fraction(1), Fraction(1, 10)], [Fraction(1, 10) + Fraction(1, 10**20), Fraction(1)]]
    sol = solve_riccati(m.A_exact, m.B_exact, Q, [[Fraction(1)]])
    assert not sol.weights_positive_definite
    assert dare_verdict(sol).status is Status.INCONCLUSIVE


def test_an_ill_conditioned_design_is_judged_on_the_exact_solution_not_on_scipys_residual() -> None:
    """A = B = 1, Q1 = 1e-12, R1 = 1e8: P* = (q + sqrt(q^2 + 4 q r)) / 2 = 0.0100000000005. scipy's
    P (0.008192) passes an absolute residual test (3e-13 < 1e-12) while 18% off P*."""
    import mpmath

    q, r = Fraction(1, 10**12), Fraction(10**8)
    sol = solve_riccati([[1]], [[1]], [[q]], [[r]])
    assert sol.residual < 1e-12  # what the absolute criterion accepted
    enc = sol.enclosure
    assert enc is not None and enc.newton_steps >= 3
    mpmath.mp.dps = 60
    mq, mr = mpmath.mpf(q.numerator) / q.denominator, mpmath.mpf(r.numerator)
    exact = (mq + mpmath.sqrt(mq * mq + 4 * mq * mr)) / 2
    (lo,), (hi,) = enc.lower.entries(), enc.upper.entries()
    assert mpmath.mpf(int(lo.p)) / int(lo.q) <= exact <= mpmath.mpf(int(hi.p)) / int(hi.q)
    assert enc.radius < Fraction(1, 10**25)  # tight: relative to P* of size 1e-2
    true_error = abs(mpmath.mpf(float(sol.P[0, 0])) - exact) / exact
    low, high = sol.relative_error
    assert mpmath.mpf(low.numerator) / low.denominator <= true_error <= mpmath.mpf(high.numerator) / high.denominator
    assert 0.18 < float(low) <= float(high) < 0.182
    assert not sol.residual_ok and sol.p_positive_definite
    v = dare_verdict(sol)
    assert v.status is Status.INCONCLUSIVE
    assert "not within 1e-09" in v.summary
    assert v.evidence["P1_enclosure"]["scipy_relative_error"][0] > 0.18


def test_a_well_conditioned_design_is_proved_with_a_tight_enclosure() -> None:
    m = AgentModel.named("auv-diving")
    sol = solve_riccati(m.A, m.B, np.eye(4), np.eye(2))
    assert sol.residual_ok and sol.relative_error[1] < 1e-12
    assert sol.enclosure.radius < Fraction(1, 10**25)
    assert dare_verdict(sol).status is Status.PROVED


@settings(max_examples=30, deadline=None)
@given(st.integers(-30, 30), st.integers(1, 30), st.integers(-14, 2), st.integers(-2, 9))
def test_scalar_enclosures_contain_the_closed_form(a10: int, b10: int, q_exp: int, r_exp: int) -> None:
    """a^2 p - p - a^2 b^2 p^2 / (r + b^2 p) + q = 0: p* = (-beta + sqrt(beta^2 + 4 b^2 r q)) / (2 b^2),
    beta = r (1 - a^2) - b^2 q, over twelve decades of q / r."""
    import mpmath

    a, b, q, r = Fraction(a10, 10), Fraction(b10, 10), Fraction(10) ** q_exp, Fraction(10) ** r_exp
    try:
        sol = solve_riccati([[a]], [[b]], [[q]], [[r]])
    except (np.linalg.LinAlgError, ValueError):
        return  # scipy proposes nothing: nothing to enclose
    if sol.enclosure is None:
        assert dare_verdict(sol).status is not Status.PROVED
        return
    mpmath.mp.dps = 80
    A, B, Q, R = (mpmath.mpf(x.numerator) / x.denominator for x in (a, b, q, r))
    beta = R * (1 - A**2) - B**2 * Q
    exact = (-beta + mpmath.sqrt(beta**2 + 4 * B**2 * R * Q)) / (2 * B**2)
    (lo,), (hi,) = sol.enclosure.lower.entries(), sol.enclosure.upper.entries()
    slack = exact * mpmath.mpf(10) ** -70  # mpmath's own rounding (P* = Q1 exactly when a = 0)
    assert mpmath.mpf(int(lo.p)) / int(lo.q) - slack <= exact <= mpmath.mpf(int(hi.p)) / int(hi.q) + slack
    true_error = abs(mpmath.mpf(float(sol.P[0, 0])) - exact) / exact
    low, high = sol.relative_error
    assert mpmath.mpf(low.numerator) / low.denominator <= true_error + slack
    assert high is None or true_error <= mpmath.mpf(high.numerator) / high.denominator + slack
    assert (dare_verdict(sol).status is Status.PROVED) == (
        sol.closed_loop.certified and sol.p_positive_definite and high is not None and high <= Fraction(1, 10**9))
    if dare_verdict(sol).status is Status.PROVED:
        assert true_error <= 1e-9
