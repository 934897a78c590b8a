"""The solver adapter: cvxpy with Clarabel proposes, the kernel decides.

:func:`solve_clarabel` runs a cvxpy problem and reports a :class:`SolverOutcome`; only a
status in :data:`USABLE_STATUSES` (``OPTIMAL``) lets a solution reach the kernel
(:func:`certificate_usable`): ``OPTIMAL_INACCURATE``, ``USER_LIMIT``, ``INFEASIBLE`` and
every other status, known or not, are inconclusive (docs/contracts.md, "Rigour"), and an infeasible
LMI is never a refutation. :func:`rationalize_symmetric` turns a solver's float proposal into
the exactly symmetric rational matrix the kernel checks. Nothing here makes a result
``proved``: :mod:`verify.lyapunov` and :mod:`verify.hinf_norm` hand every candidate to
:mod:`verify.kernel`, whose exact check alone decides.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import cvxpy as cp
import numpy as np

__all__ = [
    "NOT_RUN",
    "RATIONAL_BITS",
    "USABLE_STATUSES",
    "SolverOutcome",
    "certificate_usable",
    "rationalize_symmetric",
    "solve_clarabel",
    "solver_matrix",
]

NOT_RUN = "not_run"
"""``solver_status`` of a result whose LMI was not solved (e.g. A not certified Schur)."""

USABLE_STATUSES = frozenset({cp.OPTIMAL})
"""The cvxpy statuses whose solution may be re-checked as a certificate; every status not
listed here is unusable (cvxpy's ``status_map.get(..., SOLVER_ERROR)`` rule)."""

RATIONAL_BITS = 40
"""Bits a proposed certificate keeps relative to its largest entry (:func:`rationalize_symmetric`)."""


@dataclass(frozen=True)
class SolverOutcome:
    """What cvxpy with Clarabel returned for one problem.

    Attributes
    ----------
    solver_status : str
        The cvxpy status (``cvxpy.OPTIMAL``, ``cvxpy.OPTIMAL_INACCURATE``, ...), or
        ``cvxpy.SOLVER_ERROR`` when cvxpy raised ``SolverError``.
    usable : bool
        Whether the solution may be handed to the kernel (status OPTIMAL only).
    iterations : int or None
        Clarabel's iteration count, when cvxpy reports it.
    solve_time : float or None
        Clarabel's solve time in seconds, when cvxpy reports it.
    """

    solver_status: str
    usable: bool
    iterations: int | None
    solve_time: float | None


def certificate_usable(solver_status: str) -> bool:
    """Return whether a cvxpy status lets a solution be re-checked as a certificate.

    Parameters
    ----------
    solver_status : str
        A cvxpy problem status.

    Returns
    -------
    bool
        True for ``cvxpy.OPTIMAL`` only; any other status, known or not, is False.
    """
    return solver_status in USABLE_STATUSES


def solve_clarabel(problem: cp.Problem, settings: Mapping[str, Any] | None = None) -> SolverOutcome:
    """Solve a cvxpy problem with Clarabel and report the outcome.

    A solver failure (cvxpy's ``SolverError``, a Rust panic inside Clarabel) is reported
    as ``cvxpy.SOLVER_ERROR``, not raised; cvxpy's "Solution may be inaccurate" warning is
    silenced, since the status carries it. Misuse, such as an unknown setting, raises.

    Parameters
    ----------
    problem : cvxpy.Problem
        The problem; its variables hold the solution afterwards, if any.
    settings : mapping, optional
        Clarabel settings (``max_iter``, ``tol_feas``, ...), passed through cvxpy.

    Returns
    -------
    SolverOutcome
        The status and whether the solution is usable.
    """
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            problem.solve(solver=cp.CLARABEL, **dict(settings or {}))
    except cp.error.SolverError:
        return SolverOutcome(cp.SOLVER_ERROR, False, None, None)
    except BaseException as error:  # Clarabel's Rust panics arrive as pyo3 PanicException, a BaseException
        if type(error).__name__ != "PanicException":
            raise
        return SolverOutcome(cp.SOLVER_ERROR, False, None, None)
    status = str(problem.status)
    stats = problem.solver_stats
    return SolverOutcome(status, certificate_usable(status), stats.num_iters, stats.solve_time)


def rationalize_symmetric(P: np.ndarray, bits: int = RATIONAL_BITS) -> np.ndarray:
    """Round a float matrix to an exactly symmetric one on a grid of `bits` bits.

    Every entry becomes ``k * 2**(e - bits)`` with an integer k, where ``2**e`` bounds
    the largest entry; these are floats, so the returned array *is* the exact rational
    certificate that :func:`verify.kernel.to_fmpq_mat` reads.

    Parameters
    ----------
    P : numpy.ndarray
        A finite square matrix (a solver's proposal).
    bits : int
        Bits kept relative to the largest entry, at most 52.

    Returns
    -------
    numpy.ndarray
        The rounded, exactly symmetric matrix.
    """
    S = (P + P.T) / 2  # exactly symmetric: a + b == b + a in floating point
    shift = bits - math.frexp(float(np.max(np.abs(S))))[1]
    return np.ldexp(np.round(np.ldexp(S, shift)), -shift)  # power-of-two scalings and rounding are exact


def solver_matrix(X: Any, name: str) -> np.ndarray:
    """A matrix as the solver's float data, checked: real, finite, 2-D and non-empty.

    Parameters
    ----------
    X : array_like
        Anything numpy reads as a float matrix (exact entries are rounded).
    name : str
        Name of the matrix in error messages.

    Returns
    -------
    numpy.ndarray
        The float matrix.

    Raises
    ------
    ValueError
        If `X` is not a finite, non-empty real 2-D matrix.
    """
    try:
        Y = np.asarray(X, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} is {X!r}; expected a real matrix") from None
    if Y.ndim != 2 or Y.size == 0:
        raise ValueError(f"{name} has shape {Y.shape}; expected a non-empty 2-D matrix")
    if not np.all(np.isfinite(Y)):
        raise ValueError(f"{name} has non-finite entries; expected finite real numbers")
    return Y
