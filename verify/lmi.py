"""LMI certificates: cvxpy + Clarabel propose, the kernel decides.

* :func:`lyapunov_lmi` looks for ``P = P^T >= I`` with ``M^T P M - P <= -margin I``
  (discrete-time Lyapunov); a rationalized P that passes the kernel's exact check
  proves M Schur.
* :func:`hinf_norm_brl` bounds the l2 (H-infinity) gain of ``x+ = A x + B w``,
  ``z = C x + D w`` from above by the bounded real lemma, re-checked exactly, and from
  below by a frequency sweep (:func:`hinf_norm_sweep`).

The rule (DESIGN.md, "Rigour"): only cvxpy status ``OPTIMAL`` lets a solver's solution
reach the kernel (:func:`certificate_usable`); ``OPTIMAL_INACCURATE``, ``USER_LIMIT``,
``INFEASIBLE`` and every other status are inconclusive. An infeasible LMI is never a
refutation: only the kernel's :func:`~verify.kernel.schur_certificate` refutes.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import cvxpy as cp
import numpy as np
from flint import fmpq_mat

from verify.kernel import (
    SCHUR_MARGIN,
    SchurCertificate,
    is_lyapunov_certificate,
    is_positive_definite_exact,
    schur_certificate,
    to_fmpq_mat,
)
from verify.verdict import Status

__all__ = [
    "NOT_RUN",
    "HinfResult",
    "LyapunovLMIResult",
    "SolverOutcome",
    "SweepResult",
    "certificate_usable",
    "hinf_norm_brl",
    "hinf_norm_sweep",
    "is_brl_certificate",
    "lyapunov_lmi",
    "rationalize_symmetric",
    "solve_clarabel",
]

NOT_RUN = "not_run"
"""``solver_status`` of a result whose LMI was not solved (e.g. A not certified Schur)."""

_USABLE = frozenset({cp.OPTIMAL})  # every status not listed here is unusable
_RATIONAL_BITS = 40
_GAMMA_ATOL = 1e-9  # absolute inflation of gamma, in the normalized units of the BRL
_ZOOM_PEAKS = 8  # local maxima of the sweep grid that are refined
_ZOOM_LEVELS = 5
_ZOOM_POINTS = 65
_CHUNK = 2**20  # complex entries per batched solve of the sweep
_BALANCE_SWEEPS = 100
_MAX_SCALE_EXP = 100
_TRACE_WEIGHT = 1e-6  # times the scaled gain^2, on trace(P)/n in the last BRL proposal


# --- the solver -----------------------------------------------------------------------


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
    return solver_status in _USABLE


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


def rationalize_symmetric(P: np.ndarray, bits: int = _RATIONAL_BITS) -> np.ndarray:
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


# --- Lyapunov -------------------------------------------------------------------------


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
    P is rounded to 40 bits (:func:`rationalize_symmetric`) and the kernel checks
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
    Mf = _real_matrix(M, "M")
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
        candidate = rationalize_symmetric(P.value)
        margin_found = float(np.linalg.eigvalsh(candidate - Mf.T @ candidate @ Mf)[0])
        if is_lyapunov_certificate(Mf, candidate, check_margin):
            return LyapunovLMIResult(
                Status.PROVED, outcome.solver_status, candidate, margin_found, margin, check_margin, method,
                f"the {_RATIONAL_BITS}-bit rational P passed the exact check P > 0, "
                f"(1 - {check_margin:g})^2 P - M^T P M > 0",
            )
        detail = f"the {_RATIONAL_BITS}-bit rational P failed the exact check"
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


# --- H-infinity -----------------------------------------------------------------------


@dataclass(frozen=True)
class SweepResult:
    """A frequency-sweep lower bound on the H-infinity norm (floating point, not rigorous).

    Attributes
    ----------
    gamma_lower : float
        ``max sigma_max(C (e^{jw} I - A)^-1 B + D)`` over every frequency evaluated.
    peak_frequency : float
        The frequency in ``[0, pi]`` where that maximum was found.
    evaluations : int
        How many frequencies were evaluated.
    method : str
        How the frequencies were chosen.
    """

    gamma_lower: float
    peak_frequency: float
    evaluations: int
    method: str


@dataclass(frozen=True, eq=False)
class HinfResult:
    """The outcome of :func:`hinf_norm_brl`.

    Attributes
    ----------
    status : Status
        ``PROVED`` when the kernel proved the l2 gain below `gamma_upper` and the bound
        is not below the sweep; ``INCONCLUSIVE`` otherwise (A not certified Schur,
        solver not OPTIMAL, exact check failed, or bound contradicting the sweep).
    solver_status : str
        The cvxpy status, or :data:`NOT_RUN`.
    gamma_upper : float or None
        The proved upper bound (its exact binary value is what the kernel checked).
    gamma_sweep_lower : float
        The frequency-sweep lower bound.
    peak_frequency : float
        Where the sweep found its maximum.
    relative_gap : float or None
        ``(gamma_upper - gamma_sweep_lower) / gamma_upper`` when proved.
    P : numpy.ndarray or None
        The certificate matrix for the original (A, B, C, D), when proved.
    schur : SchurCertificate
        The kernel's verdict on A.
    margin, inflation : float
        The strictness margin of the LMI and the relative inflation of gamma.
    method : str
        What decided the status.
    detail : str
        How, in one sentence.
    """

    status: Status
    solver_status: str
    gamma_upper: float | None
    gamma_sweep_lower: float
    peak_frequency: float
    relative_gap: float | None
    P: np.ndarray | None
    schur: SchurCertificate
    margin: float
    inflation: float
    method: str
    detail: str

    def to_dict(self) -> dict[str, Any]:
        """Return the fields as a dict (arrays and the status stay as they are)."""
        return asdict(self)


def hinf_norm_sweep(A: Any, B: Any, C: Any, D: Any, points: int = 2000) -> SweepResult:
    """Lower-bound the H-infinity norm by evaluating the frequency response.

    Evaluates ``sigma_max(G(e^{jw}))``, ``G(z) = C (z I - A)^-1 B + D``, on `points`
    equally spaced frequencies in ``[0, pi]`` (enough for a real system), then zooms
    in on the highest local maxima of that grid. Every value is a computed response,
    so the maximum is a lower bound on the norm up to floating-point rounding.
    Frequencies where ``e^{jw} I - A`` is singular in floats are skipped. It needs no
    LMI, so it scales to systems too large for :func:`hinf_norm_brl`.

    Parameters
    ----------
    A, B, C, D : array_like
        Real matrices of shapes (n, n), (n, m), (p, n), (p, m).
    points : int
        Size of the initial grid, ``>= 2``.

    Returns
    -------
    SweepResult
        The bound and where it was found.

    Raises
    ------
    ValueError
        On shapes that do not fit together or non-finite entries.
    """
    A, B, C, D = _system(A, B, C, D)
    if not (isinstance(points, int) and points >= 2):
        raise ValueError(f"points is {points!r}; expected an int >= 2")
    grid = np.linspace(0.0, np.pi, points)
    values = _sigma_max(A, B, C, D, grid)
    best = int(np.argmax(values))
    best_w, best_value = float(grid[best]), float(values[best])
    padded = np.concatenate(([-np.inf], values, [-np.inf]))
    peaks = np.flatnonzero((values >= padded[:-2]) & (values >= padded[2:]) & np.isfinite(values))
    for k in peaks[np.argsort(values[peaks])[::-1][:_ZOOM_PEAKS]]:
        w, value = float(grid[k]), float(values[k])
        half = np.pi / (points - 1)
        for _ in range(_ZOOM_LEVELS):
            ws = np.linspace(max(w - half, 0.0), min(w + half, np.pi), _ZOOM_POINTS)
            vs = _sigma_max(A, B, C, D, ws)
            j = int(np.argmax(vs))
            if vs[j] > value:
                w, value = float(ws[j]), float(vs[j])
            half = (ws[-1] - ws[0]) / (_ZOOM_POINTS - 1)
        if value > best_value:
            best_w, best_value = w, value
    evaluations = points + min(peaks.size, _ZOOM_PEAKS) * _ZOOM_LEVELS * _ZOOM_POINTS
    return SweepResult(
        best_value, best_w, evaluations,
        f"{points}-point grid on [0, pi], then {_ZOOM_LEVELS} zoom levels of {_ZOOM_POINTS} points "
        f"around each of the {_ZOOM_PEAKS} highest local maxima",
    )


def is_brl_certificate(A: Any, B: Any, C: Any, D: Any, P: Any, gamma: float) -> bool:
    """Check exactly that (P, gamma) proves the l2 gain of (A, B, C, D) below gamma.

    Decides, in exact rational arithmetic by the kernel, that ``P > 0`` and
    ``[[A^T P A - P + C^T C, A^T P B + C^T D], [B^T P A + D^T C, B^T P B + D^T D - gamma^2 I]] < 0``
    (the discrete-time bounded real lemma; it implies A Schur and
    ``||C (zI - A)^-1 B + D||_inf < gamma``).

    Parameters
    ----------
    A, B, C, D : array_like
        Real matrices of shapes (n, n), (n, m), (p, n), (p, m), in any form
        :func:`verify.kernel.to_fmpq_mat` reads: floats are taken as their exact binary
        values, ``Fraction``, ``fmpq_mat`` and decimal strings exactly.
    P : array_like
        An exactly symmetric (n, n) matrix (see :func:`rationalize_symmetric`).
    gamma : float
        The bound, taken as an exact binary float.

    Returns
    -------
    bool
        Whether both inequalities hold exactly.

    Raises
    ------
    ValueError
        On mismatched shapes, non-finite entries or a P that is not exactly symmetric.
    """
    A, B, C, D = _exact_system(A, B, C, D)
    Pf = _real_matrix(P, "P")
    n, m = B.nrows(), B.ncols()
    if Pf.shape != (n, n):
        raise ValueError(f"P has shape {Pf.shape}; expected ({n}, {n}) like A")
    if not math.isfinite(gamma):
        raise ValueError(f"gamma is {gamma!r}; expected a finite number")
    E = _hstack_exact(A, B)
    F = _hstack_exact(C, D)
    Pq = to_fmpq_mat(Pf, "P")
    S = to_fmpq_mat(np.pad(Pf, ((0, m), (0, m))), "diag(P, 0)")
    G = to_fmpq_mat(np.diag([0.0] * n + [float(gamma)] * m), "diag(0, gamma I)")
    L = E.transpose() * Pq * E - S + F.transpose() * F - G * G
    return is_positive_definite_exact(Pq, "P") and is_positive_definite_exact(-L, "-(BRL matrix)")


def hinf_norm_brl(
    A: Any,
    B: Any,
    C: Any,
    D: Any,
    margin: float = 1e-7,
    inflation: float = 1e-6,
    points: int = 2000,
    solver_settings: Mapping[str, Any] | None = None,
    exact: tuple[Any, Any, Any, Any] | None = None,
) -> HinfResult:
    """Certify an upper bound on the l2 gain by the bounded real lemma; sweep a lower bound.

    1. :func:`hinf_norm_sweep` gives the lower bound; the kernel's
       ``schur_certificate(A)`` must certify A Schur, else the LMI is not run.
       With `exact`, the kernel's checks (this one and step 3) are made on the exact
       system, the floats only feed the sweep and the solver.
    2. With input and output scaled by powers of two ``beta ~ ||B||`` and
       ``kappa ~ ||[C, D/beta]||`` (exact, and it keeps the data of order 1), Clarabel
       solves ``minimize g`` subject to ``L(P, g) <= -margin diag(P, g I)`` and
       ``P >= margin g I``, L the BRL matrix of :func:`is_brl_certificate` with
       ``gamma^2 = g``; the relative margin keeps the solution strictly feasible.
    3. Only on status OPTIMAL: ``gamma = sqrt(g) (1 + inflation) + 1e-9`` (scaled units),
       P rounded to 40 bits, both mapped back to the original data exactly, and
       :func:`is_brl_certificate` decides there.

    Steps 2-3 are tried in turn on up to three proposals, stopping at the first that the
    kernel accepts: the given state coordinates; balanced ones (``x = diag(t) xs``, t
    powers of two balancing the rows of ``[A B]`` against the columns of ``[A; C]``,
    LAPACK gebal's rule as SLICOT's TB01ID applies it); and the given coordinates with
    ``1e-6 gamma_sweep^2 trace(P)/n`` added to the objective, which stops P drifting
    along uncontrollable directions. Each proposal is only a candidate; the kernel
    decides, so trying several cannot make a wrong bound pass.

    Parameters
    ----------
    A, B, C, D : array_like
        Real matrices of shapes (n, n), (n, m), (p, n), (p, m).
    margin : float
        Relative strictness margin of the LMI, in ``(0, 1)``; it costs roughly
        ``margin / (2 (1 - rho))`` in relative tightness for a resonance at pole radius rho.
    inflation : float
        Relative inflation of the solver's gamma before the exact check, ``>= 0``.
    points : int
        Grid size of the sweep.
    solver_settings : mapping, optional
        Clarabel settings, e.g. ``{"max_iter": 50}``.
    exact : tuple of four array_like, optional
        The system the certificate is about, ``(A, B, C, D)`` in any form
        :func:`verify.kernel.to_fmpq_mat` reads (e.g. ``fmpq_mat`` of a design's values
        as written), of the same shapes as the floats; by default the binary values of
        the floats ``A, B, C, D``.

    Returns
    -------
    HinfResult
        ``PROVED`` with `gamma_upper` only when the exact check passed.

    Raises
    ------
    ValueError
        On shapes that do not fit together, non-finite entries or bad parameters.
    """
    A, B, C, D = _system(A, B, C, D)
    if not (math.isfinite(margin) and 0 < margin < 1):
        raise ValueError(f"margin is {margin!r}; expected a number in (0, 1)")
    if not (math.isfinite(inflation) and inflation >= 0):
        raise ValueError(f"inflation is {inflation!r}; expected a finite number >= 0")
    checked = (A, B, C, D) if exact is None else _exact_system(*exact)
    if exact is not None:
        for name, X, Y in zip("ABCD", (A, B, C, D), checked):
            if (Y.nrows(), Y.ncols()) != X.shape:
                raise ValueError(f"exact {name} has shape ({Y.nrows()}, {Y.ncols()}); expected {X.shape} like {name}")
    sweep = hinf_norm_sweep(A, B, C, D, points)
    schur = schur_certificate(checked[0], name="A")
    method = "bounded real lemma (cvxpy + Clarabel), exact rational re-check; frequency sweep lower bound"

    def result(status: Status, solver_status: str, detail: str, gamma: float | None = None,
               P: np.ndarray | None = None) -> HinfResult:
        gap = None if gamma is None else (gamma - sweep.gamma_lower) / gamma
        return HinfResult(status, solver_status, gamma, sweep.gamma_lower, sweep.peak_frequency, gap, P, schur,
                          margin, inflation, method, detail)

    if schur.refuted:
        return result(Status.INCONCLUSIVE, NOT_RUN,
                      f"A is not Schur ({schur.detail}), so the BRL has no solution and was not run; the l2 gain "
                      "is infinite unless every unstable mode is uncontrollable from w or unobservable from z")
    if not schur.certified:
        return result(Status.INCONCLUSIVE, NOT_RUN,
                      f"A is not certified Schur ({schur.detail}), so the BRL was not run and no finite gain "
                      "is certified")
    tried: list[str] = []
    given, balanced = np.ones(A.shape[0]), _balance_states(A, B, C)
    gamma_lower = sweep.gamma_lower
    proposals = [("given coordinates, gain scaled to ~1", given, gamma_lower, 0.0),
                 ("given coordinates, B scaled to norm ~1", given, 0.0, 0.0),
                 ("balanced coordinates, gain scaled to ~1", balanced, gamma_lower, 0.0),
                 # the trace term keeps P from drifting along directions that cost nothing (uncontrollable modes)
                 (f"given coordinates, gain scaled to ~1, objective g + {_TRACE_WEIGHT:g} gamma^2 trace(P)/n", given,
                  gamma_lower, _TRACE_WEIGHT)]
    if gamma_lower == 0:  # no gain to scale by: only the second proposal differs
        proposals = proposals[1:2]
    elif np.all(balanced == 1):
        del proposals[2]
    for coordinates, t, gain, weight in proposals:
        outcome, gamma, P_cert = _brl_proposal(A, B, C, D, t, gain, weight, margin, inflation, solver_settings)
        if gamma is None:
            tried.append(f"{coordinates}: solver status {outcome.solver_status} is not OPTIMAL")
        elif not (math.isfinite(gamma) and np.all(np.isfinite(P_cert))
                  and is_brl_certificate(*checked, P_cert, gamma)):
            tried.append(f"{coordinates}: the {_RATIONAL_BITS}-bit rational P with gamma = {gamma!r} "
                         "failed the exact BRL check")
        elif gamma < sweep.gamma_lower:
            return result(Status.INCONCLUSIVE, outcome.solver_status,
                          f"the exactly checked bound {gamma!r} is below the sweep value {sweep.gamma_lower!r}: "
                          "a contradiction, so neither is reported as certified")
        else:
            return result(Status.PROVED, outcome.solver_status,
                          f"the kernel proved the l2 gain < {gamma!r} (BRL in {coordinates}, "
                          f"{_RATIONAL_BITS}-bit rational P); the sweep reaches {sweep.gamma_lower!r} "
                          f"at w = {sweep.peak_frequency:.6g}", gamma, P_cert)
    return result(Status.INCONCLUSIVE, outcome.solver_status, "; ".join(tried))


# --- helpers --------------------------------------------------------------------------


def _real_matrix(X: Any, name: str) -> np.ndarray:
    try:
        Y = np.asarray(X, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} is {X!r}; expected a real matrix") from None
    if Y.ndim != 2 or Y.size == 0:
        raise ValueError(f"{name} has shape {Y.shape}; expected a non-empty 2-D matrix")
    if not np.all(np.isfinite(Y)):
        raise ValueError(f"{name} has non-finite entries; expected finite real numbers")
    return Y


def _system(A: Any, B: Any, C: Any, D: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    A, B, C, D = (_real_matrix(X, name) for X, name in ((A, "A"), (B, "B"), (C, "C"), (D, "D")))
    n = A.shape[0]
    if A.shape != (n, n):
        raise ValueError(f"A has shape {A.shape}; expected a square matrix")
    if B.shape[0] != n:
        raise ValueError(f"B has {B.shape[0]} rows; expected {n} (rows of A)")
    if C.shape[1] != n:
        raise ValueError(f"C has {C.shape[1]} columns; expected {n} (columns of A)")
    if D.shape != (C.shape[0], B.shape[1]):
        raise ValueError(f"D has shape {D.shape}; expected {(C.shape[0], B.shape[1])} (rows of C, columns of B)")
    return A, B, C, D


def _exact_system(A: Any, B: Any, C: Any, D: Any) -> tuple[fmpq_mat, fmpq_mat, fmpq_mat, fmpq_mat]:
    """The system as exact rational matrices, with the shape checks of :func:`_system`."""
    A, B, C, D = (to_fmpq_mat(X, name) for X, name in ((A, "A"), (B, "B"), (C, "C"), (D, "D")))
    n = A.nrows()
    if A.ncols() != n:
        raise ValueError(f"A has shape ({n}, {A.ncols()}); expected a square matrix")
    if B.nrows() != n:
        raise ValueError(f"B has {B.nrows()} rows; expected {n} (rows of A)")
    if C.ncols() != n:
        raise ValueError(f"C has {C.ncols()} columns; expected {n} (columns of A)")
    if (D.nrows(), D.ncols()) != (C.nrows(), B.ncols()):
        raise ValueError(f"D has shape ({D.nrows()}, {D.ncols()}); expected ({C.nrows()}, {B.ncols()}) "
                         "(rows of C, columns of B)")
    return A, B, C, D


def _hstack_exact(X: fmpq_mat, Y: fmpq_mat) -> fmpq_mat:
    """``[X Y]`` exactly (equal numbers of rows)."""
    return fmpq_mat([[X[i, j] for j in range(X.ncols())] + [Y[i, j] for j in range(Y.ncols())]
                     for i in range(X.nrows())])


def _brl_proposal(
    A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, t: np.ndarray, gain: float, weight: float,
    margin: float, inflation: float, settings: Mapping[str, Any] | None,
) -> tuple[SolverOutcome, float | None, np.ndarray | None]:
    """Solve the BRL LMI in scaled variables; return (outcome, gamma, P) for the original data.

    ``x = diag(t) xs``, ``z = kappa zs`` with ``kappa ~ ||[C t, D / ||B/t||]||``, and
    ``w = beta ws`` with ``beta ~ gain / kappa`` (scaled gain ~1) if ``gain > 0``, else
    ``beta ~ ||B/t||``: powers of two, so mapping back is exact. `weight` (times
    ``gain^2``) puts ``trace(P)/n`` into the objective. gamma and P are None unless the
    status is OPTIMAL.
    """
    n, m = B.shape
    As, Bt, Ct = A * t / t[:, None], B / t[:, None], C * t
    beta = _power_of_two(np.linalg.norm(Bt, 2))
    kappa = _power_of_two(np.linalg.norm(np.hstack([Ct, D / beta]), 2))
    if gain > 0:
        beta = _power_of_two(gain / kappa)
    Bs, Cs, Ds = Bt / beta, Ct / kappa, D / (beta * kappa)
    P = cp.Variable((n, n), symmetric=True)
    g = cp.Variable()
    L = cp.bmat([[As.T @ P @ As - P + Cs.T @ Cs, As.T @ P @ Bs + Cs.T @ Ds],
                 [Bs.T @ P @ As + Ds.T @ Cs, Bs.T @ P @ Bs + Ds.T @ Ds - g * np.eye(m)]])
    scale = cp.bmat([[P, np.zeros((n, m))], [np.zeros((m, n)), g * np.eye(m)]])
    problem = cp.Problem(cp.Minimize(g + weight * (gain / (beta * kappa)) ** 2 * cp.trace(P) / n),
                         [(L + L.T) / 2 << -margin * scale, P >> margin * g * np.eye(n)])
    outcome = solve_clarabel(problem, settings)
    if not outcome.usable:
        return outcome, None, None
    gamma = (math.sqrt(max(float(g.value), 0.0)) * (1 + inflation) + _GAMMA_ATOL) * beta * kappa
    return outcome, gamma, rationalize_symmetric(P.value) * kappa**2 / np.outer(t, t)


def _balance_states(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """Powers of two t such that ``[A B]`` rows and ``[A; C]`` columns of state i have similar 1-norms
    after ``A -> diag(t)^-1 A diag(t)``, ``B -> diag(t)^-1 B``, ``C -> C diag(t)`` (LAPACK gebal's rule)."""
    n = A.shape[0]
    off = np.abs(A) - np.diag(np.abs(np.diag(A)))
    row_b, col_c = np.abs(B).sum(axis=1), np.abs(C).sum(axis=0)
    e = np.zeros(n, dtype=int)
    for _ in range(_BALANCE_SWEEPS):
        changed = False
        for i in range(n):
            t = np.ldexp(1.0, e)
            col = t[i] * (off[:, i] @ (1 / t) + col_c[i])
            row = (off[i, :] @ t + row_b[i]) / t[i]
            if 0 < col < math.inf and 0 < row < math.inf:
                k = _clamp(e[i] + round(0.5 * (math.log2(row) - math.log2(col)))) - e[i]
                if k and col * 2.0**k + row * 2.0**-k < 0.95 * (col + row):
                    e[i] += k
                    changed = True
        if not changed:
            break
    return np.ldexp(1.0, e)


def _power_of_two(x: float) -> float:
    """The power of two nearest to x in log scale (1 for 0 or a non-finite x)."""
    return math.ldexp(1.0, _clamp(round(math.log2(x)))) if 0 < x < math.inf else 1.0


def _clamp(exponent: int) -> int:
    """Scaling exponents stay within +-_MAX_SCALE_EXP, so no product of scalings leaves the float range."""
    return max(-_MAX_SCALE_EXP, min(_MAX_SCALE_EXP, exponent))


def _sigma_max(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``sigma_max(G(e^{jw}))`` per frequency; ``-inf`` where ``e^{jw} I - A`` is singular in floats."""
    n = A.shape[0]
    out = np.full(w.shape, -np.inf)
    step = max(1, _CHUNK // (n * n))
    for start in range(0, w.size, step):
        idx = np.arange(start, min(start + step, w.size))
        Z = np.exp(1j * w[idx])[:, None, None] * np.eye(n) - A
        try:
            out[idx] = np.linalg.svd(C @ np.linalg.solve(Z, B) + D, compute_uv=False)[:, 0]
        except np.linalg.LinAlgError:  # a pole on the grid: evaluate the points one by one
            if idx.size > 1:
                out[idx] = np.concatenate([_sigma_max(A, B, C, D, w[i:i + 1]) for i in idx])
    return out
