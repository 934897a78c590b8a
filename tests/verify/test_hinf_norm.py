"""Tests of verify.hinf_norm: the sweep's known answers, and every BRL bound re-checked exactly.

Certificates are re-checked here independently of verify.hinf_norm: the BRL matrix is
rebuilt with Python ``Fraction`` object arrays and handed to the kernel's exact
definiteness test. Known answers carry their source and tolerance.
"""

from __future__ import annotations

import json
import math
from fractions import Fraction

import cvxpy as cp
import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st

import verify.hinf_norm as hinf_norm
from lmi_helpers import matrices, with_radius  # tests/verify is on sys.path (rootdir-less test folders)
from verify.enclosure import Box
from verify.hinf_norm import (AffineFamily, SweepResult, box_corners, box_hinf_upper, family_sweep, hinf_norm_brl,
                              hinf_norm_sweep, is_box_brl_certificate, is_brl_certificate, witness_lower)
from verify.kernel import is_positive_definite_exact, to_fmpq_mat
from verify.solver import NOT_RUN
from verify.verdict import Status, to_jsonable


def exact_brl_holds(A, B, C, D, P, gamma: float) -> bool:
    """P > 0 and the BRL matrix with gamma^2 < 0, built from exact Fractions (not by verify.hinf_norm)."""
    F = np.vectorize(Fraction, otypes=[object])
    A, B, C, D, P = (F(np.asarray(X, dtype=float)) for X in (A, B, C, D, P))
    m = B.shape[1]
    gI = np.array([[Fraction(gamma) ** 2 if i == j else Fraction(0) for j in range(m)] for i in range(m)], dtype=object)
    L = np.vstack([np.hstack([A.T @ P @ A - P + C.T @ C, A.T @ P @ B + C.T @ D]),
                   np.hstack([B.T @ P @ A + D.T @ C, B.T @ P @ B + D.T @ D - gI])])
    return is_positive_definite_exact(P.tolist()) and is_positive_definite_exact((-L).tolist())


def rotation(r: float, theta: float) -> np.ndarray:
    return r * np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])


@pytest.mark.parametrize("a", [0.3, 0.9, 0.99, -0.5, -0.95])
def test_scalar_gain_known_answer(a: float) -> None:
    """x+ = a x + w, z = x: |G(e^jw)| = 1/|e^jw - a| peaks at e^jw = sign(a), gain 1/(1 - |a|).

    Tolerances: the sweep hits the peak frequency exactly (a grid point), so it agrees to
    1e-12; the certified bound is above the gain by ~ margin/(2(1-|a|)) + inflation < 1e-4.
    """
    truth = 1 / (1 - abs(a))
    r = hinf_norm_brl([[a]], [[1.0]], [[1.0]], [[0.0]])
    assert r.status is Status.PROVED, r.detail
    assert r.peak_frequency == (0.0 if a > 0 else pytest.approx(math.pi, abs=1e-12))
    assert r.gamma_sweep_lower == pytest.approx(truth, rel=1e-12)
    assert truth <= r.gamma_upper <= truth * (1 + 1e-4)
    assert exact_brl_holds([[a]], [[1.0]], [[1.0]], [[0.0]], r.P, r.gamma_upper)


@given(
    dims=st.tuples(st.integers(1, 3), st.integers(1, 2), st.integers(1, 2)),
    data=st.data(),
    rho=st.floats(0.1, 0.9),
    with_d=st.booleans(),
)
def test_random_stable_system_bounds_are_sound(dims: tuple[int, int, int], data: st.DataObject, rho: float,
                                               with_d: bool) -> None:
    """Whatever the solver does, a PROVED bound is exactly valid, above the sweep and tight."""
    n, m, p = dims
    A = with_radius(data.draw(matrices(n, n)), rho)
    B, C = data.draw(matrices(n, m)), data.draw(matrices(p, n))
    D = data.draw(matrices(p, m)) if with_d else np.zeros((p, m))
    sweep = hinf_norm_sweep(A, B, C, D)
    assume(sweep.gamma_lower > 1e-3)  # a gain of ~0 leaves nothing to compare (see test_zero_gain...)
    r = hinf_norm_brl(A, B, C, D)
    event(r.status.value)
    assert r.gamma_sweep_lower == sweep.gamma_lower
    if r.status is not Status.PROVED:  # allowed, never silently: the detail names each failed proposal
        assert r.status is Status.INCONCLUSIVE and r.gamma_upper is None and r.detail
        return
    assert r.gamma_upper >= r.gamma_sweep_lower
    assert 0 <= r.relative_gap < 1e-3
    assert exact_brl_holds(A, B, C, D, r.P, r.gamma_upper)
    assert is_brl_certificate(A, B, C, D, r.P, r.gamma_upper)


def test_random_stable_systems_are_proved() -> None:
    """Robustness, not soundness: 30 seeded dense systems (n <= 4, m, p <= 2, rho <= 0.95) all get a bound."""
    rng = np.random.default_rng(20240601)
    for _ in range(30):
        n, m, p = rng.integers(1, 5), rng.integers(1, 3), rng.integers(1, 3)
        A = rng.uniform(-1, 1, (n, n))
        A *= rng.uniform(0.1, 0.95) / max(abs(np.linalg.eigvals(A)))
        B, C, D = rng.uniform(-1, 1, (n, m)), rng.uniform(-1, 1, (p, n)), rng.uniform(-1, 1, (p, m)) * rng.integers(2)
        r = hinf_norm_brl(A, B, C, D)
        assert r.status is Status.PROVED, r.detail
        assert 0 <= r.relative_gap < 1e-3


def test_lightly_damped_peak_between_grid_points() -> None:
    """Poles 0.995 e^{+-j theta}, theta halfway between two grid frequencies.

    |G(e^jw)| = r sin(theta) / |e^2jw - 2 r cos(theta) e^jw + r^2| (B = e1, C = e2^T), evaluated
    on a 1e-7-spaced reference grid around theta; the 2000-point grid alone misses the peak
    by more than 1e-4, the sweep must not.
    """
    r_pole, step = 0.995, math.pi / 1999
    theta = 636.5 * step
    A, B, C, D = rotation(r_pole, theta), [[1.0], [0.0]], [[0.0, 1.0]], [[0.0]]

    def gain(w: np.ndarray) -> np.ndarray:
        z = np.exp(1j * w)
        return r_pole * math.sin(theta) / np.abs(z**2 - 2 * r_pole * math.cos(theta) * z + r_pole**2)

    reference = float(np.max(gain(np.arange(theta - 0.05, theta + 0.05, 1e-7))))
    assert float(np.max(gain(np.linspace(0, math.pi, 2000)))) < reference * (1 - 1e-4)
    r = hinf_norm_brl(A, B, C, D)
    assert r.gamma_sweep_lower >= reference * (1 - 1e-9)
    assert abs(r.peak_frequency - theta) < 0.01
    assert r.status is Status.PROVED, r.detail
    assert r.gamma_upper >= r.gamma_sweep_lower and r.relative_gap < 1e-3
    assert exact_brl_holds(A, B, C, D, r.P, r.gamma_upper)


def test_sweep_known_answers() -> None:
    # decoupled scalars: gains 1/(1 - 0.5) = 2 at w = 0 and 1/(1 - 0.8) = 5 at w = pi
    s = hinf_norm_sweep(np.diag([0.5, -0.8]), np.eye(2), np.eye(2), np.zeros((2, 2)))
    assert s.gamma_lower == pytest.approx(5.0, rel=1e-12) and s.peak_frequency == pytest.approx(math.pi)
    # static gain: the norm is sigma_max(D)
    D = np.array([[1.0, 2.0], [0.0, 3.0]])
    s = hinf_norm_sweep([[0.0]], [[0.0, 0.0]], [[0.0], [0.0]], D)
    assert s.gamma_lower == pytest.approx(np.linalg.norm(D, 2), rel=1e-12)


def test_sweep_skips_a_pole_on_the_grid() -> None:
    s = hinf_norm_sweep([[1.0]], [[1.0]], [[1.0]], [[0.0]])  # G(z) = 1/(z - 1), singular at w = 0
    assert math.isfinite(s.gamma_lower) and s.gamma_lower > 1e3


@pytest.mark.parametrize("a, refuted", [(1.05, True), (1.0, False), (-1.0, False)])
def test_non_schur_a_gets_no_bound(a: float, refuted: bool) -> None:
    r = hinf_norm_brl([[a]], [[1.0]], [[1.0]], [[0.0]])
    assert (r.status, r.solver_status, r.gamma_upper, r.P) == (Status.INCONCLUSIVE, NOT_RUN, None, None)
    assert r.schur.refuted is refuted and not r.schur.certified


@pytest.mark.parametrize("status", [cp.OPTIMAL_INACCURATE, cp.USER_LIMIT, "a_future_status"])
def test_hinf_non_optimal_status_is_inconclusive(reported_status, status: str) -> None:
    reported_status(status)
    r = hinf_norm_brl([[0.5]], [[1.0]], [[1.0]], [[0.0]])
    assert (r.status, r.solver_status, r.gamma_upper, r.relative_gap) == (Status.INCONCLUSIVE, status, None, None)
    assert r.gamma_sweep_lower == pytest.approx(2.0)


def test_hinf_iteration_limit_is_inconclusive() -> None:
    r = hinf_norm_brl([[0.5]], [[1.0]], [[1.0]], [[0.0]], solver_settings={"max_iter": 1})
    assert (r.status, r.solver_status) == (Status.INCONCLUSIVE, cp.USER_LIMIT)


def test_hinf_failed_exact_check_is_inconclusive(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every proposal is OPTIMAL, but P = 0 is no certificate: no bound is reported."""
    monkeypatch.setattr(hinf_norm, "rationalize_symmetric", lambda P: np.zeros_like(P))
    r = hinf_norm_brl([[0.5, 8.0], [0.0, -0.3]], [[1.0], [1.0]], [[1.0, 1.0]], [[0.0]])  # balancing moves it
    assert (r.status, r.solver_status, r.gamma_upper) == (Status.INCONCLUSIVE, cp.OPTIMAL, None)
    assert r.detail.count("failed the exact BRL check") == 4  # every proposal was tried and checked


def test_bound_below_the_sweep_is_not_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(hinf_norm, "hinf_norm_sweep", lambda *args: SweepResult(4.0, 0.0, 1, "stub"))
    r = hinf_norm_brl([[0.5]], [[1.0]], [[1.0]], [[0.0]])  # true gain 2
    assert (r.status, r.gamma_upper) == (Status.INCONCLUSIVE, None)
    assert "contradiction" in r.detail


def test_brl_certificate_check_is_sharp() -> None:
    """Scalar a = 0.5 has gain exactly 2: the certificate holds at gamma_upper, no P certifies gamma = 2."""
    r = hinf_norm_brl([[0.5]], [[1.0]], [[1.0]], [[0.0]])
    assert is_brl_certificate([[0.5]], [[1.0]], [[1.0]], [[0.0]], r.P, r.gamma_upper)
    assert not is_brl_certificate([[0.5]], [[1.0]], [[1.0]], [[0.0]], r.P, 2.0)  # gain 2 is not < 2
    assert not is_brl_certificate([[0.5]], [[1.0]], [[1.0]], [[0.0]], -r.P, r.gamma_upper)


def test_zero_gain_system_is_inconclusive_not_wrong() -> None:
    """C = 0, D = 0: the LMI degenerates (P = 0, g = 0); no bound is certified, none is invented."""
    r = hinf_norm_brl(np.diag([0.5, 0.9]), [[1.0], [1.0]], np.zeros((1, 2)), [[0.0]])
    assert r.gamma_sweep_lower == 0.0
    assert r.status is Status.INCONCLUSIVE or exact_brl_holds(
        np.diag([0.5, 0.9]), [[1.0], [1.0]], np.zeros((1, 2)), [[0.0]], r.P, r.gamma_upper
    )


def test_hinf_rejects_bad_input() -> None:
    with pytest.raises(ValueError, match=r"B has 1 rows; expected 2 \(rows of A\)"):
        hinf_norm_brl(np.eye(2) / 2, [[1.0]], [[1.0, 0.0]], [[0.0]])
    with pytest.raises(ValueError, match=r"D has shape \(1, 2\); expected \(1, 1\)"):
        hinf_norm_sweep([[0.5]], [[1.0]], [[1.0]], [[0.0, 0.0]])
    with pytest.raises(ValueError, match="margin"):
        hinf_norm_brl([[0.5]], [[1.0]], [[1.0]], [[0.0]], margin=1.0)
    with pytest.raises(ValueError, match="points"):
        hinf_norm_sweep([[0.5]], [[1.0]], [[1.0]], [[0.0]], points=1)


def test_result_is_json_evidence() -> None:
    d = json.loads(json.dumps(to_jsonable(hinf_norm_brl([[0.5]], [[1.0]], [[1.0]], [[0.0]]).to_dict()), allow_nan=False))
    assert d["status"] == "proved" and d["solver_status"] == "optimal"


def test_brl_decides_on_the_exact_system_not_the_floats() -> None:
    floats = ([[0.5]], [[1.0]], [[1.0]], [[0.0]])
    r = hinf_norm_brl(*floats, exact=([[Fraction(1)]], [[1]], [[1]], [[0]]))  # exact A = 1: not Schur
    assert (r.status, r.solver_status, r.gamma_upper) == (Status.INCONCLUSIVE, NOT_RUN, None)
    assert not r.schur.certified
    exact = ([["0.5000000001"]], [[1]], [[1]], [[0]])  # gain 1 / (1 - a), just above 2
    r = hinf_norm_brl(*floats, exact=exact)
    assert r.status is Status.PROVED  # the solver's inflated bound for a = 0.5 also covers the exact system
    assert is_brl_certificate(*exact, r.P, r.gamma_upper)
    assert Fraction(r.gamma_upper) > 1 / (1 - Fraction("0.5000000001"))
    with pytest.raises(ValueError, match=r"exact A has shape \(2, 2\); expected \(1, 1\) like A"):
        hinf_norm_brl(*floats, exact=(np.eye(2) / 2, [[1], [1]], [[1, 1]], [[0]]))


def test_solver_error_gives_no_bound(monkeypatch: pytest.MonkeyPatch) -> None:
    def fail(self, *args, **kwargs):
        raise cp.error.SolverError("Solver 'CLARABEL' failed.")

    monkeypatch.setattr(cp.Problem, "solve", fail)
    r = hinf_norm_brl([[0.5]], [[1.0]], [[1.0]], [[0.0]])
    assert (r.status, r.solver_status, r.gamma_upper) == (Status.INCONCLUSIVE, cp.SOLVER_ERROR, None)


# --- affine families on boxes of s ------------------------------------------------------------

def scalar_family(a: float, b: float) -> AffineFamily:
    """x+ = (a + s b) x + w, z = x: the gain at s is 1 / (1 - |a + s b|) (peak at e^{jw} = (a + s b) / |a + s b|)."""
    return AffineFamily(*(to_fmpq_mat([[x]]) for x in (a, b, 1, 0, 1, 0)))


def box(re_lo, re_hi, im_lo=0, im_hi=0) -> Box:
    return Box(*(Fraction(x) for x in (re_lo, re_hi, im_lo, im_hi)))


def test_real_form_is_the_complex_system_on_real_and_imaginary_parts() -> None:
    fam = AffineFamily(*(to_fmpq_mat(X) for X in ([[1, 2], [3, 4]], [[0, 1], [1, 0]], [[1], [0]], [[0], [2]],
                                                   [[1, 1]], [[0, 3]])))
    s = complex(0.5, -0.25)
    M, E, C = fam.floats(s)
    Mr, Er, Cr = (np.array(X.entries(), dtype=float).reshape(X.nrows(), X.ncols())
                  for X in fam.at(Fraction(1, 2), Fraction(-1, 4), True))
    x, w = np.array([1 + 2j, -1j]), np.array([3 - 1j])
    xr, wr = np.concatenate([x.real, x.imag]), np.concatenate([w.real, w.imag])
    y, yr = M @ x + E @ w, Mr @ xr + Er @ wr
    assert np.allclose(yr, np.concatenate([y.real, y.imag]))
    assert np.allclose(Cr @ xr, np.concatenate([(C @ x).real, (C @ x).imag]))
    with pytest.raises(ValueError, match="real_form"):
        fam.at(Fraction(0), Fraction(1), False)
    assert len(box_corners(box(0, 1, 0, 1))) == 4 and len(box_corners(box(1, 1))) == 1


@pytest.mark.parametrize(("lo", "hi", "im"), [(0, 1, 0), (Fraction(1, 2), Fraction(1, 2), 0), (0, 1, Fraction(1, 2))])
def test_box_bound_contains_the_known_sup(lo, hi, im) -> None:
    """x+ = (0.5 - 0.3 s) x + w: |a + s b| is largest at the corner s = 0 (or s = 1/2 for the point box),
    so the sup over the box is 1 / (1 - |0.5 - 0.3 s|) there; the bound is above it and, on a real box, within 1e-4."""
    fam = scalar_family(0.5, -0.3)
    b = box(lo, hi, 0, im)
    worst = max(abs(0.5 - 0.3 * complex(float(r), float(i))) for r, i in box_corners(b))
    truth = 1 / (1 - worst)
    r = box_hinf_upper(fam, b)
    assert r.certified, r.detail
    assert truth <= float(r.gamma_upper)
    if im == 0:
        assert float(r.gamma_upper) <= truth * (1 + 1e-4)


def test_box_certificate_check_is_sharp() -> None:
    """P = 1/(1 - a), gamma^2 = 1/(1 - a)^2 is the BRL's boundary for x+ = a x + w at a = 1/2: slightly above
    passes on the point box, slightly below fails, and a box reaching a = 0.6 fails with the same pair."""
    fam = scalar_family(0.5, 0.1)
    P = [[2.0]]
    assert is_box_brl_certificate(fam, box(0, 0), P, 2.001)
    assert not is_box_brl_certificate(fam, box(0, 0), P, 1.999)
    assert not is_box_brl_certificate(fam, box(0, 1), P, 2.001)


def test_unstable_box_is_not_certified() -> None:
    fam = scalar_family(0.5, 0.3)
    r = box_hinf_upper(fam, box(0, 2))  # reaches a + s b = 1.1
    assert not r.certified and r.gamma_upper is None


def test_narrow_box_near_the_unit_circle_is_certified() -> None:
    """A box of width 2^-40 at a + s b = 1 - 1e-5: the centre proposals, checked at both corners."""
    fam = scalar_family(0.5, 0.5)
    centre = Fraction(1) - Fraction(2, 10**5)
    b = box(centre, centre + Fraction(1, 2**40))
    r = box_hinf_upper(fam, b)
    assert r.certified, r.detail
    assert 1e5 <= float(r.gamma_upper) <= 1e5 * 1.01


@settings(max_examples=25, deadline=None)
@given(dims=st.tuples(st.integers(1, 3), st.integers(1, 2), st.integers(1, 2)), data=st.data(),
       rho=st.floats(0.1, 0.9), width=st.floats(0, 0.3), height=st.sampled_from([0.0, 0.1]))
def test_random_box_bounds_are_sound(dims: tuple[int, int, int], data: st.DataObject, rho: float, width: float,
                                     height: float) -> None:
    """Every certified box bound is above the sweep at the box's corners and centre, and the witness lower
    bound at the centre's peak is below the sweep there (it holds for every s of the box)."""
    n, m, p = dims
    M0 = with_radius(data.draw(matrices(n, n)), rho)
    M1, E0, E1, C0, C1 = (data.draw(matrices(*shape)) * 0.3 for shape in ((n, n), (n, m), (n, m), (p, n), (p, n)))
    fam = AffineFamily(*(to_fmpq_mat(X) for X in (M0, M1, E0, E1, C0, C1)))
    b = Box(Fraction(0), Fraction(width), Fraction(0), Fraction(height))
    r = box_hinf_upper(fam, b)
    event(f"certified={r.certified}")
    points = [complex(float(x), float(y)) for x, y in box_corners(b)] + [complex(width / 2, height / 2)]
    sweeps = [family_sweep(fam, s) for s in points]
    if r.certified:
        assert all(sw.gamma_lower <= float(r.gamma_upper) * (1 + 1e-9) for sw in sweeps)
    lower = witness_lower(fam, b, sweeps[-1].peak_frequency)
    if lower is not None:
        assert float(lower) <= sweeps[-1].gamma_lower * (1 + 1e-9)
        if r.certified:
            assert lower <= r.gamma_upper


def test_witness_lower_on_a_point_is_the_value() -> None:
    """At s = 1/2, x+ = a x + w (a = 1/2 + (-0.3)/2 ~ 0.35, exactly) peaks at w = 0 with 1/(1 - a);
    the ball bound is below it, within 1e-12."""
    fam = scalar_family(0.5, -0.3)
    truth = 1 / (1 - (Fraction(1, 2) + Fraction(-0.3) / 2))
    lower = witness_lower(fam, box(Fraction(1, 2), Fraction(1, 2)), 0.0)
    assert lower is not None and truth * (1 - Fraction(1, 10**12)) <= lower <= truth
    assert witness_lower(scalar_family(1.0, 0.0), box(0, 0), 0.0) is None  # a pole at z = 1: no bound
