"""Tests of verify.lmi: only OPTIMAL reaches the kernel, and the kernel decides.

Certificates are re-checked here independently of verify.lmi: the BRL matrix is rebuilt
with Python ``Fraction`` object arrays and handed to the kernel's exact definiteness test.
Known answers carry their source and tolerance.
"""

from __future__ import annotations

import json
import math
from fractions import Fraction

import cvxpy as cp
import numpy as np
import pytest
from hypothesis import assume, event, given
from hypothesis import strategies as st

import verify.lmi as lmi
from verify.kernel import is_lyapunov_certificate, is_positive_definite_exact, schur_certificate
from verify.lmi import (
    NOT_RUN,
    SweepResult,
    certificate_usable,
    hinf_norm_brl,
    hinf_norm_sweep,
    is_brl_certificate,
    lyapunov_lmi,
    rationalize_symmetric,
)
from verify.verdict import Status, to_jsonable

# --- helpers ---------------------------------------------------------------------------


def matrices(rows: int, cols: int) -> st.SearchStrategy[np.ndarray]:
    return st.lists(st.floats(-1, 1), min_size=rows * cols, max_size=rows * cols).map(
        lambda v: np.array(v, dtype=float).reshape(rows, cols)
    )


def with_radius(M0: np.ndarray, rho: float) -> np.ndarray:
    r0 = max(abs(np.linalg.eigvals(M0)))
    assume(r0 > 1e-3)
    return M0 * (rho / r0)


def exact_brl_holds(A, B, C, D, P, gamma: float) -> bool:
    """P > 0 and the BRL matrix with gamma^2 < 0, built from exact Fractions (not by verify.lmi)."""
    F = np.vectorize(Fraction, otypes=[object])
    A, B, C, D, P = (F(np.asarray(X, dtype=float)) for X in (A, B, C, D, P))
    m = B.shape[1]
    gI = np.array([[Fraction(gamma) ** 2 if i == j else Fraction(0) for j in range(m)] for i in range(m)], dtype=object)
    L = np.vstack([np.hstack([A.T @ P @ A - P + C.T @ C, A.T @ P @ B + C.T @ D]),
                   np.hstack([B.T @ P @ A + D.T @ C, B.T @ P @ B + D.T @ D - gI])])
    return is_positive_definite_exact(P.tolist()) and is_positive_definite_exact((-L).tolist())


def rotation(r: float, theta: float) -> np.ndarray:
    return r * np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])


@pytest.fixture
def reported_status(monkeypatch: pytest.MonkeyPatch):
    """Make every cvxpy problem report a chosen status after a real solve (values stay set)."""

    def force(status: str) -> None:
        monkeypatch.setattr(cp.Problem, "status", property(lambda self: status))

    return force


# --- the status gate -------------------------------------------------------------------


def test_only_optimal_is_usable() -> None:
    statuses = [cp.OPTIMAL, cp.OPTIMAL_INACCURATE, cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE, cp.UNBOUNDED,
                cp.UNBOUNDED_INACCURATE, cp.settings.INFEASIBLE_OR_UNBOUNDED, cp.USER_LIMIT, cp.SOLVER_ERROR]
    assert [certificate_usable(s) for s in statuses] == [True] + [False] * (len(statuses) - 1)
    for unknown in ("Solved", "OPTIMAL", "", "optimal "):
        assert certificate_usable(unknown) is False


def test_rationalize_symmetric_is_exact_and_close() -> None:
    rng = np.random.default_rng(0)
    P = rng.standard_normal((4, 4)) * 1e3
    R = rationalize_symmetric(P)
    assert np.array_equal(R, R.T)
    e = math.frexp(float(np.max(np.abs((P + P.T) / 2))))[1]
    steps = R * 2.0 ** (40 - e)
    assert np.array_equal(steps, np.round(steps))  # on the 40-bit grid
    assert np.max(np.abs(R - (P + P.T) / 2)) <= 2.0 ** (e - 41)


# --- Lyapunov --------------------------------------------------------------------------


@given(n=st.integers(1, 4), data=st.data(), rho=st.floats(0.1, 0.95))
def test_schur_matrix_is_proved_and_p_rechecks(n: int, data: st.DataObject, rho: float) -> None:
    M = with_radius(data.draw(matrices(n, n)), rho)
    r = lyapunov_lmi(M)
    assert r.status is Status.PROVED, r.detail
    assert r.solver_status == cp.OPTIMAL
    assert np.array_equal(r.P, r.P.T)
    assert is_lyapunov_certificate(M, r.P)  # the kernel, called directly on the returned P
    assert r.margin_found > 0
    assert np.linalg.eigvalsh(r.P)[0] >= 1 - 1e-6  # the normalization P >= I


@given(n=st.integers(1, 3), data=st.data(), rho=st.floats(1.001, 1.5))
def test_unstable_matrix_is_refuted_by_the_kernel_not_by_the_solver(n: int, data: st.DataObject, rho: float) -> None:
    M = with_radius(data.draw(matrices(n, n)), rho)
    r = lyapunov_lmi(M)
    assert r.status is Status.REFUTED
    assert r.method.startswith("kernel.schur_certificate")


@pytest.mark.parametrize(
    "M",
    [
        [[1.0]],
        [[-1.0]],
        [[0.0, -1.0], [1.0, 0.0]],  # eigenvalues +-i
        [[1.0, 1.0], [0.0, 1.0]],  # Jordan block at 1
        [[-1.0, 0.0], [0.0, 0.3]],
        [[1 - 2.0**-46]],  # Schur, but within the kernel's margin 1e-12 of the circle
    ],
)
def test_spectral_radius_one_is_never_proved(M) -> None:
    r = lyapunov_lmi(M)
    assert r.status is Status.INCONCLUSIVE


def test_infeasible_is_not_a_refutation() -> None:
    """Radius 1 - 2**-36: Schur (the kernel certifies it), but P would need entries ~ 1e11."""
    M = np.array([[1 - 2.0**-36, 1.0], [0.0, 0.5]])
    assert schur_certificate(M).certified
    r = lyapunov_lmi(M)
    assert r.status is not Status.REFUTED
    if r.solver_status != cp.OPTIMAL:  # Clarabel 0.11 reports infeasible here
        assert r.status is Status.INCONCLUSIVE and r.P is None


@pytest.mark.parametrize("status", [cp.OPTIMAL_INACCURATE, cp.USER_LIMIT, cp.INFEASIBLE, "a_future_status"])
def test_non_optimal_status_is_inconclusive_even_with_a_good_solution(reported_status, status: str) -> None:
    M = np.array([[0.5, 1.0], [0.0, 0.3]])
    assert lyapunov_lmi(M).status is Status.PROVED
    reported_status(status)
    r = lyapunov_lmi(M)
    assert (r.status, r.solver_status, r.P) == (Status.INCONCLUSIVE, status, None)


def test_iteration_limit_is_inconclusive() -> None:
    r = lyapunov_lmi(np.array([[0.5, 1.0], [0.0, 0.3]]), solver_settings={"max_iter": 1})
    assert r.solver_status == cp.USER_LIMIT
    assert r.status is Status.INCONCLUSIVE


def test_solver_error_is_inconclusive(monkeypatch: pytest.MonkeyPatch) -> None:
    def fail(self, *args, **kwargs):
        raise cp.error.SolverError("Solver 'CLARABEL' failed.")

    monkeypatch.setattr(cp.Problem, "solve", fail)
    r = lyapunov_lmi([[0.5]])
    assert (r.status, r.solver_status) == (Status.INCONCLUSIVE, cp.SOLVER_ERROR)


def test_clarabel_panic_is_a_solver_error(monkeypatch: pytest.MonkeyPatch) -> None:
    """Clarabel's Rust panics surface as pyo3's PanicException, which derives from BaseException."""
    PanicException = type("PanicException", (BaseException,), {})

    def panic(self, *args, **kwargs):
        raise PanicException("Eigval error: Eigen(1)")

    monkeypatch.setattr(cp.Problem, "solve", panic)
    assert lmi.solve_clarabel(cp.Problem(cp.Minimize(0))).solver_status == cp.SOLVER_ERROR
    r = hinf_norm_brl([[0.5]], [[1.0]], [[1.0]], [[0.0]])
    assert (r.status, r.solver_status) == (Status.INCONCLUSIVE, cp.SOLVER_ERROR)

    def interrupt(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(cp.Problem, "solve", interrupt)
    with pytest.raises(KeyboardInterrupt):
        lyapunov_lmi([[0.5]])


def test_failed_exact_check_is_inconclusive(monkeypatch: pytest.MonkeyPatch) -> None:
    """An OPTIMAL solve whose candidate fails the kernel gives INCONCLUSIVE, never PROVED."""
    M = np.array([[0.5, 2.0], [0.0, 0.5]])  # Schur, but P = I is no certificate (||M|| > 1)
    monkeypatch.setattr(lmi, "rationalize_symmetric", lambda P: np.eye(2))
    r = lyapunov_lmi(M)
    assert (r.status, r.solver_status) == (Status.INCONCLUSIVE, cp.OPTIMAL)
    assert not is_lyapunov_certificate(M, r.P)


def test_lyapunov_rejects_bad_input() -> None:
    with pytest.raises(ValueError, match=r"M has shape \(2, 3\); expected a square matrix"):
        lyapunov_lmi(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="non-finite"):
        lyapunov_lmi([[np.nan]])
    with pytest.raises(ValueError, match="margin"):
        lyapunov_lmi([[0.5]], margin=0.0)


# --- H-infinity ------------------------------------------------------------------------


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
    monkeypatch.setattr(lmi, "rationalize_symmetric", lambda P: np.zeros_like(P))
    r = hinf_norm_brl([[0.5, 8.0], [0.0, -0.3]], [[1.0], [1.0]], [[1.0, 1.0]], [[0.0]])  # balancing moves it
    assert (r.status, r.solver_status, r.gamma_upper) == (Status.INCONCLUSIVE, cp.OPTIMAL, None)
    assert r.detail.count("failed the exact BRL check") == 4  # every proposal was tried and checked


def test_bound_below_the_sweep_is_not_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(lmi, "hinf_norm_sweep", lambda *args: SweepResult(4.0, 0.0, 1, "stub"))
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


def test_results_are_json_evidence() -> None:
    for r in (lyapunov_lmi([[0.5]]), hinf_norm_brl([[0.5]], [[1.0]], [[1.0]], [[0.0]])):
        d = json.loads(json.dumps(to_jsonable(r.to_dict()), allow_nan=False))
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
