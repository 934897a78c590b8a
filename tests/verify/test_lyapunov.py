"""Tests of verify.lyapunov: only OPTIMAL reaches the kernel, and the kernel decides.

The returned P is re-checked by calling the kernel directly; a spectral radius of 1, a
non-OPTIMAL status or a failed exact check never gives PROVED, and only the kernel refutes.
"""

from __future__ import annotations

import json

import cvxpy as cp
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import verify.lyapunov as lyapunov
from lmi_helpers import matrices, with_radius  # tests/verify is on sys.path (rootdir-less test folders)
from verify.kernel import is_lyapunov_certificate, schur_certificate
from verify.lyapunov import lyapunov_lmi
from verify.verdict import Status, to_jsonable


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


def test_failed_exact_check_is_inconclusive(monkeypatch: pytest.MonkeyPatch) -> None:
    """An OPTIMAL solve whose candidate fails the kernel gives INCONCLUSIVE, never PROVED."""
    M = np.array([[0.5, 2.0], [0.0, 0.5]])  # Schur, but P = I is no certificate (||M|| > 1)
    monkeypatch.setattr(lyapunov, "rationalize_symmetric", lambda P: np.eye(2))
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


def test_result_is_json_evidence() -> None:
    d = json.loads(json.dumps(to_jsonable(lyapunov_lmi([[0.5]]).to_dict()), allow_nan=False))
    assert d["status"] == "proved" and d["solver_status"] == "optimal"
