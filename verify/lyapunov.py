"""Schur stability by an LMI Lyapunov certificate: the solver proposes, the kernel decides.

:func:`lyapunov_lmi` asks Clarabel (:mod:`verify.solver`) for ``P = P^T >= I`` with
``M^T P M - P <= -margin I``; only on status ``OPTIMAL`` is ``P`` rounded to a rational
(:func:`verify.solver.rationalize_symmetric`) and checked exactly by
:func:`verify.kernel.is_lyapunov_certificate`, whose answer alone makes the result
``proved``. A failed or skipped check is ``inconclusive``, unless the kernel's
:func:`~verify.kernel.schur_certificate` refutes Schur stability outright: an infeasible
LMI never refutes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import cvxpy as cp
import numpy as np

from .kernel import SCHUR_MARGIN, is_lyapunov_certificate, schur_certificate
from .solver import RATIONAL_BITS, rationalize_symmetric, solve_clarabel, solver_matrix
from .verdict import Status

__all__ = ["LyapunovLMIResult", "lyapunov_lmi"]


@dataclass(frozen=True, eq=False)
class LyapunovLMIResult:
    """The outcome of :func:`lyapunov_lmi`.

    Attributes
    ----------
    status : Status
        ``PROVED`` when the rationalized P passed the kernel's exact Lyapunov check;
        ``REFUTED`` when it did not and the kernel's ``schur_certificate`` refutes
        Schur stability; ``INCONCLUSIVE`` otherwise (solver not OPTIMAL, including
        INFEASIBLE, or the exact check failed).
    solver_status : str
        The cvxpy status.
    P : numpy.ndarray or None
        The rationalized candidate (exact binary floats) whenever the solver was
        OPTIMAL, passed or not; None otherwise.
    margin_found : float or None
        Smallest eigenvalue of ``P - M^T P M`` in floats (informative, not rigorous).
    margin : float
        The LMI margin requested.
    check_margin : float
        The exact check proves every ``|lambda(M)| < 1 - check_margin``.
    method : str
        What decided the status.
    detail : str
        How, in one sentence.
    """

    status: Status
    solver_status: str
    P: np.ndarray | None
    margin_found: float | None
    margin: float
    check_margin: float
    method: str
    detail: str

    def to_dict(self) -> dict[str, Any]:
        """Return the fields as a dict (arrays and the status stay as they are)."""
        return asdict(self)


def lyapunov_lmi(
    M: Any,
    margin: float = 1.0,
    check_margin: float = SCHUR_MARGIN,
    solver_settings: Mapping[str, Any] | None = None,
) -> LyapunovLMIResult:
    """Prove M Schur with an LMI Lyapunov certificate, re-checked exactly.

    Solves ``minimize trace(P)`` subject to ``P = P^T >= I`` and
    ``M^T P M - P <= -margin I`` with Clarabel. If and only if the status is OPTIMAL,
    P is rounded to 40 bits (:func:`verify.solver.rationalize_symmetric`) and the kernel checks
    exactly that ``P > 0`` and ``(1 - check_margin)**2 P - M^T P M > 0``.
    The LMI is homogeneous in (P, margin), so `margin` only sets the scale of P
    against the normalization ``P >= I``; it is the slack that solver error and
    rounding must not eat.

    Parameters
    ----------
    M : array_like
        A real square matrix; its float entries are taken as exact binary values.
    margin : float
        Margin of the LMI, ``> 0``.
    check_margin : float
        Margin of the exact check, in ``[0, 1)`` (default: the kernel's
        ``SCHUR_MARGIN``, so that this agrees with ``schur_certificate``).
    solver_settings : mapping, optional
        Clarabel settings, e.g. ``{"max_iter": 50}``.

    Returns
    -------
    LyapunovLMIResult
        ``PROVED`` only on a passed exact check; a failed or skipped check is
        ``INCONCLUSIVE`` unless the kernel refutes Schur stability outright.

    Raises
    ------
    ValueError
        If M is not a finite real square matrix or `margin` is not positive.
    """
    Mf = solver_matrix(M, "M")
    if Mf.shape[0] != Mf.shape[1]:
        raise ValueError(f"M has shape {Mf.shape}; expected a square matrix")
    if not (math.isfinite(margin) and margin > 0):
        raise ValueError(f"margin is {margin!r}; expected a finite number > 0")
    n = Mf.shape[0]
    P = cp.Variable((n, n), symmetric=True)
    decrease = Mf.T @ P @ Mf - P
    problem = cp.Problem(cp.Minimize(cp.trace(P)), [P >> np.eye(n), (decrease + decrease.T) / 2 << -margin * np.eye(n)])
    outcome = solve_clarabel(problem, solver_settings)
    method = "LMI (cvxpy + Clarabel), exact rational re-check (kernel.is_lyapunov_certificate)"
    candidate, margin_found = None, None
    if not outcome.usable:
        detail = f"solver status {outcome.solver_status} is not OPTIMAL, so no certificate was checked"
    else:
        assert P.value is not None, "a usable (optimal) solve gives P its value"
        candidate = rationalize_symmetric(P.value)
        margin_found = float(np.linalg.eigvalsh(candidate - Mf.T @ candidate @ Mf)[0])
        if is_lyapunov_certificate(Mf, candidate, check_margin):
            return LyapunovLMIResult(
                Status.PROVED, outcome.solver_status, candidate, margin_found, margin, check_margin, method,
                f"the {RATIONAL_BITS}-bit rational P passed the exact check P > 0, "
                f"(1 - {check_margin:g})^2 P - M^T P M > 0",
            )
        detail = f"the {RATIONAL_BITS}-bit rational P failed the exact check"
    schur = schur_certificate(Mf, margin=check_margin)
    if schur.refuted:
        return LyapunovLMIResult(
            Status.REFUTED, outcome.solver_status, candidate, margin_found, margin, check_margin,
            f"kernel.schur_certificate ({schur.method})",
            f"{detail}; the kernel refutes Schur stability: {schur.detail}",
        )
    return LyapunovLMIResult(
        Status.INCONCLUSIVE, outcome.solver_status, candidate, margin_found, margin, check_margin, method, detail
    )
