"""Tests of verify.solver: only OPTIMAL is usable, solver failures are statuses, proposals round exactly."""

from __future__ import annotations

import math

import cvxpy as cp
import numpy as np
import pytest

from verify.solver import (
    USABLE_STATUSES,
    certificate_usable,
    rationalize_symmetric,
    solve_clarabel,
    solver_matrix,
)


def _small_problem() -> tuple[cp.Problem, cp.Variable]:
    x = cp.Variable()
    return cp.Problem(cp.Minimize(x), [x >= 1]), x


def test_only_optimal_is_usable() -> None:
    statuses = [cp.OPTIMAL, cp.OPTIMAL_INACCURATE, cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE, cp.UNBOUNDED,
                cp.UNBOUNDED_INACCURATE, cp.settings.INFEASIBLE_OR_UNBOUNDED, cp.USER_LIMIT, cp.SOLVER_ERROR]
    assert [certificate_usable(s) for s in statuses] == [True] + [False] * (len(statuses) - 1)
    for unknown in ("Solved", "OPTIMAL", "", "optimal "):
        assert certificate_usable(unknown) is False
    assert USABLE_STATUSES == {cp.OPTIMAL}


def test_an_optimal_solve_is_usable_and_reports_its_statistics() -> None:
    problem, x = _small_problem()
    outcome = solve_clarabel(problem)
    assert (outcome.solver_status, outcome.usable) == (cp.OPTIMAL, True)
    assert isinstance(outcome.iterations, int) and outcome.iterations > 0
    assert outcome.solve_time is not None and outcome.solve_time >= 0
    assert x.value == pytest.approx(1.0, abs=1e-7)


def test_iteration_limit_is_not_usable() -> None:
    problem, _ = _small_problem()
    outcome = solve_clarabel(problem, {"max_iter": 1})
    assert (outcome.solver_status, outcome.usable) == (cp.USER_LIMIT, False)


def test_unknown_setting_is_misuse() -> None:
    problem, _ = _small_problem()
    with pytest.raises(Exception, match="no_such_setting"):
        solve_clarabel(problem, {"no_such_setting": 1})


def test_solver_error_is_a_status(monkeypatch: pytest.MonkeyPatch) -> None:
    def fail(self, *args, **kwargs):
        raise cp.error.SolverError("Solver 'CLARABEL' failed.")

    monkeypatch.setattr(cp.Problem, "solve", fail)
    outcome = solve_clarabel(_small_problem()[0])
    assert (outcome.solver_status, outcome.usable, outcome.iterations) == (cp.SOLVER_ERROR, False, None)


def test_clarabel_panic_is_a_solver_error_and_an_interrupt_is_not(monkeypatch: pytest.MonkeyPatch) -> None:
    """Clarabel's Rust panics surface as pyo3's PanicException, which derives from BaseException."""
    PanicException = type("PanicException", (BaseException,), {})

    def panic(self, *args, **kwargs):
        raise PanicException("Eigval error: Eigen(1)")

    monkeypatch.setattr(cp.Problem, "solve", panic)
    assert solve_clarabel(cp.Problem(cp.Minimize(0))).solver_status == cp.SOLVER_ERROR

    def interrupt(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(cp.Problem, "solve", interrupt)
    with pytest.raises(KeyboardInterrupt):
        solve_clarabel(cp.Problem(cp.Minimize(0)))


def test_rationalize_symmetric_is_exact_and_close() -> None:
    rng = np.random.default_rng(0)
    P = rng.standard_normal((4, 4)) * 1e3
    R = rationalize_symmetric(P)
    assert np.array_equal(R, R.T)
    e = math.frexp(float(np.max(np.abs((P + P.T) / 2))))[1]
    steps = R * 2.0 ** (40 - e)
    assert np.array_equal(steps, np.round(steps))  # on the 40-bit grid
    assert np.max(np.abs(R - (P + P.T) / 2)) <= 2.0 ** (e - 41)


def test_solver_matrix_rejects_what_no_solver_should_see() -> None:
    assert solver_matrix([[1, 2]], "X").dtype == float
    with pytest.raises(ValueError, match=r"X has shape \(2,\); expected a non-empty 2-D matrix"):
        solver_matrix([1.0, 2.0], "X")
    with pytest.raises(ValueError, match="X has non-finite entries"):
        solver_matrix([[np.inf]], "X")
    with pytest.raises(ValueError, match="expected a real matrix"):
        solver_matrix([["a"]], "X")
