"""Synchronization regions, admissible c, and the guaranteed disk."""

from __future__ import annotations

import dataclasses
from decimal import Decimal
from fractions import Fraction

import mpmath
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from sim import AgentModel, Case
from verify import Status
from verify.dare import dare_verdict, design_riccati, riccati_bracket, solve_riccati
from verify.kernel import to_fmpq_mat
from verify.region import admissible_c, guaranteed_disk, lambda_min_bounds, spectral_radius_grid, sync_region_verdict
from verify.spectrum import laplacian_modes


def test_single_integrators_of_example_1_admit_c_below_2() -> None:
    """1 - c lambda in (-1, 1) for lambda in {1, 1/2}: 0 < c < 2 (closed form)."""
    intervals = admissible_c(np.array([[1.0]]), np.array([[1.0]]), [1.0, 0.5])
    assert len(intervals) == 1
    assert intervals[0].low == 0.0 and abs(intervals[0].high - 2.0) < 1e-8


def test_disk_is_inside_the_exact_region() -> None:
    for name in ("oscillator", "auv-diving", "single-integrator"):
        m = AgentModel.named(name)
        sol = solve_riccati(m.A, m.B, np.eye(m.n), np.eye(m.m))
        disk = guaranteed_disk(sol, np.eye(m.n), np.eye(m.m), m.B, m.A, s_max=4)
        assert disk.rigorous and disk.design_mu_upper is not None
        assert disk.mu_lower <= disk.mu_upper
        lo, hi = disk.radius_bounds
        assert lo <= disk.radius <= hi
        angles = np.linspace(0, 2 * np.pi, 64)
        s = 1 + 0.999 * lo * np.exp(1j * angles)
        assert np.all(spectral_radius_grid(m.A, m.B @ sol.K, s) < 1)


def test_without_A_the_disk_is_only_an_estimate() -> None:
    m = AgentModel.named("oscillator")
    sol = solve_riccati(m.A, m.B, np.eye(m.n), np.eye(m.m))
    disk = guaranteed_disk(sol, np.eye(m.n), np.eye(m.m), m.B)
    assert not disk.rigorous and disk.radius_bounds is None
    assert abs(disk.radius - 1 / np.sqrt(2)) < 1e-12


def _scalar_dare(a: Fraction, b: Fraction, q: Fraction, r: Fraction) -> tuple[mpmath.mpf, mpmath.mpf]:
    """Closed form: b^2 p^2 + (r (1 - a^2) - b^2 q) p - r q = 0 (positive root), and mu*."""
    a, b, q, r = (mpmath.mpf(x.numerator) / x.denominator for x in (a, b, q, r))
    beta = r * (1 - a**2) - b**2 * q
    p = (-beta + mpmath.sqrt(beta**2 + 4 * b**2 * r * q)) / (2 * b**2)
    k = b * p * a / (r + b**2 * p)
    return p, k**2 * (r + b**2 * p) / q


def test_golden_ratio_disk_has_radius_exactly_one() -> None:
    """A = B = Q = R = 1: P* = (1 + sqrt 5) / 2 is irrational, but mu* = P*^2 / (1 + P*) = 1."""
    sol = solve_riccati([[1]], [[1]], [[1]], [[1]])
    bracket = riccati_bracket([[1]], [[1]], [[1]], [[1]], sol.P)
    assert bracket is not None
    mpmath.mp.dps = 80
    phi = (1 + mpmath.sqrt(5)) / 2
    c, t, h = bracket.P[0, 0], bracket.t, bracket.H[0, 0]
    centre = mpmath.mpf(int(c.p)) / int(c.q)  # scipy's P refined by Newton steps
    width = mpmath.mpf(t.numerator) / t.denominator * mpmath.mpf(int(h.p)) / int(h.q)
    assert centre - width <= phi <= centre + width
    assert width < 1e-30 and bracket.newton_steps >= 1
    disk = guaranteed_disk(sol, [[1]], [[1]], [[1]], [[1]], s_max=3)
    assert disk.mu_lower < 1 < disk.mu_upper
    assert disk.mu_upper - disk.mu_lower < Fraction(1, 10**9)


def _single_integrator_case(c: str) -> Case:
    """Agent 2 listens to agent 1 (weight 1): lambda = 1/2 exactly, so s = c / 2."""
    return Case.from_dict({"agents": {"A": [[1]], "B": [[1]]}, "graph": {"edges": [[1, 2]]},
                           "gain": {"Q": "identity", "R": "identity", "c": Decimal(c)}})


@pytest.mark.parametrize(("c", "status"), [("3.99", Status.PROVED), ("4", Status.INCONCLUSIVE), ("4.01", Status.REFUTED),
                                           ("3.9999999", Status.PROVED), ("4.0000001", Status.REFUTED)])
def test_boundary_of_the_golden_disk_is_decided_exactly(c: str, status: Status) -> None:
    """|1 - s| < 1 exactly (mu* = 1): s = 2 lies on the boundary and is neither proved nor refuted."""
    d = _single_integrator_case(c).design
    v = sync_region_verdict(d, laplacian_modes(d.graph), design_riccati(d))
    assert v.status is status
    assert v.evidence["c_exact"] == str(Fraction(Decimal(c)))


def test_inaccurate_P_is_refined_and_never_proves_what_the_exact_solution_refutes() -> None:
    """A P off by 1e-6 (residual 1e-6) makes the float disk |1 - s| < 1 + 3e-7; s = 2 + 1e-7 lies
    outside the true disk. The enclosure starts from that P, refines it by Newton steps and
    encloses P* tightly, so the check refutes as with scipy's P, and the dare check does not
    accept the inaccurate P."""
    d = _single_integrator_case("4.0000002").design
    sol = design_riccati(d)
    assert sync_region_verdict(d, laplacian_modes(d.graph), sol).status is Status.REFUTED
    P = sol.P * (1 - 1e-6)
    float_mu = float(sol.K[0, 0] ** 2 * (1 + P[0, 0]))
    assert (1 + 1e-7) ** 2 * float_mu * (1 + 1e-9) < 1  # the float disk contains s
    enclosure = riccati_bracket([[1]], [[1]], [[1]], [[1]], P)
    assert enclosure is not None and enclosure.newton_steps >= 2 and enclosure.radius < Fraction(1, 10**20)
    bad = dataclasses.replace(sol, P=P, enclosure=enclosure,
                              relative_error=enclosure.relative_distance_bounds(to_fmpq_mat(P)))
    v = sync_region_verdict(d, laplacian_modes(d.graph), bad)
    assert v.status is Status.REFUTED
    lo, hi = v.evidence["disk_mu_bounds"]
    assert lo <= 1 <= hi and hi - lo < 1e-11
    assert 0.9e-6 < bad.relative_error[0] <= bad.relative_error[1] < 1.1e-6
    assert dare_verdict(bad).status is Status.INCONCLUSIVE


@given(st.integers(-30, 30), st.integers(1, 30), st.integers(1, 20), st.integers(1, 20))
def test_scalar_disk_bounds_enclose_the_closed_form(a10: int, b10: int, q10: int, r10: int) -> None:
    a, b, q, r = Fraction(a10, 10), Fraction(b10, 10), Fraction(q10, 10), Fraction(r10, 10)
    sol = solve_riccati([[a]], [[b]], [[q]], [[r]])
    assume(sol.closed_loop.certified)
    mpmath.mp.dps = 50
    _, mu = _scalar_dare(a, b, q, r)
    disk = guaranteed_disk(sol, [[q]], [[r]], [[b]], [[a]], s_max=2)
    assert disk.rigorous
    lo, hi = (mpmath.mpf(x.numerator) / x.denominator for x in (disk.mu_lower, disk.mu_upper))
    assert lo <= mu <= hi
    assert hi - lo <= 1e-6 * max(mu, 1)


def test_sync_region_outside_the_disk_is_refuted() -> None:
    case = Case.from_dict({"agents": {"model": "oscillator"}, "graph": {"name": "path:3"},
                           "gain": {"Q": "identity", "R": "identity", "c": 0.5}})
    d = case.design
    sol = solve_riccati(d.model.A, d.model.B, d.dare.Q, d.dare.R)
    v = sync_region_verdict(d, laplacian_modes(d.graph), sol)
    assert v.status is Status.REFUTED  # c lambda = 0.25, disk |1 - s| < 0.707
    assert v.evidence["admissible_c_exact_region"][0][1] > 5
    assert abs(v.evidence["disk_radius"] - 1 / np.sqrt(2)) < 1e-12


def test_sync_region_inside_the_disk_is_proved() -> None:
    case = Case.from_dict({"agents": {"model": "oscillator"}, "graph": {"name": "path:3"},
                           "gain": {"Q": "identity", "R": "identity", "c": 2}})
    d = case.design
    v = sync_region_verdict(d, laplacian_modes(d.graph), design_riccati(d))
    assert v.status is Status.PROVED  # c lambda = 1, |1 - s| = 0 < 0.707
    assert v.evidence["c_lambda"] == [{"re": 1.0, "im": 0.0}]


def test_sync_region_is_vacuous_without_a_dare_gain() -> None:
    case = Case.from_dict({"agents": {"model": "single-integrator"}, "graph": {"name": "path:3"},
                           "gain": {"K": [[0.5]], "c": 1}})
    v = sync_region_verdict(case.design, laplacian_modes(case.graph), None)
    assert v.status is Status.VACUOUS
    assert v.evidence.get("disk_radius") is None


def _cycle_verdict(model: dict, c: float, monkeypatch: pytest.MonkeyPatch | None = None, pieces: int | None = None):
    import verify.region as region

    if pieces is not None:
        monkeypatch.setattr(region, "MAX_ARC_PIECES", pieces)
    case = Case.from_dict({"agents": model, "graph": {"name": "cycle:1000"}, "gain": {"Q": [[1.0]] if "A" in model
                           else "identity", "R": [[1.0]] if "A" in model else "identity", "c": c}})
    d = case.design
    return sync_region_verdict(d, laplacian_modes(d.graph), design_riccati(d))


def test_a_cycles_arc_across_the_disk_boundary_is_cut_until_a_piece_is_outside(monkeypatch: pytest.MonkeyPatch) -> None:
    """The directed cycle's eigenvalues lie on |lambda - 1/2| = 1/2: near 0, |1 - lambda| ~ 1 > 0.707, outside the
    oscillator's disk; the whole arc's box straddles it (undecided without cutting)."""
    v = _cycle_verdict({"model": "oscillator"}, 1.0)
    assert v.status is Status.REFUTED and "lies outside the guaranteed disk" in v.summary
    assert _cycle_verdict({"model": "oscillator"}, 1.0, monkeypatch, pieces=0).status is Status.INCONCLUSIVE


def test_a_cycles_arc_inside_the_disk_whose_box_is_not_is_proved_by_cutting(monkeypatch: pytest.MonkeyPatch) -> None:
    """A = 1/2: disk radius 2.578; with c = 3.2 every c lambda has |1 - c lambda| <= 2.2, while the whole arc's
    box has a corner at |1 - s|^2 = 7.4 > 2.578^2."""
    model = {"A": [[0.5]], "B": [[1.0]]}
    assert _cycle_verdict(model, 3.2).status is Status.PROVED
    assert _cycle_verdict(model, 3.2, monkeypatch, pieces=0).status is Status.INCONCLUSIVE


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
