"""H-infinity (l2) gain bounds: a frequency sweep from below, the bounded real lemma from above.

* :func:`hinf_norm_sweep` lower-bounds the gain of ``x+ = A x + B w``, ``z = C x + D w`` by
  evaluating the frequency response (floating point, not rigorous);
* :func:`hinf_norm_brl` proposes an upper bound with Clarabel (:mod:`verify.solver`) and has
  :func:`is_brl_certificate` check it exactly: ``P > 0`` and the bounded real lemma's
  matrix ``< 0``, decided by the kernel's exact definiteness test. Only that check makes a
  bound ``proved``; a status other than ``OPTIMAL``, a failed check or a bound below the
  sweep is ``inconclusive``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from fractions import Fraction
from typing import Any

import cvxpy as cp
import numpy as np
from flint import acb, acb_mat, arb, ctx, fmpq_mat

from .enclosure import Box
from .exact import block, block_diagonal, eye, hstack, to_float, to_fmpq, zeros
from .kernel import SchurCertificate, ball_endpoints, is_positive_definite_exact, schur_certificate, to_fmpq_mat
from .solver import NOT_RUN, RATIONAL_BITS, SolverOutcome, rationalize_symmetric, solve_clarabel, solver_matrix
from .verdict import Status

__all__ = ["AffineFamily", "BoxBound", "HinfResult", "SweepResult", "box_centre", "box_corners", "box_hinf_upper", "family_sweep", "hinf_norm_brl",
           "hinf_norm_sweep", "is_box_brl_certificate", "is_brl_certificate", "witness_lower"]

_GAMMA_ATOL = 1e-9  # absolute inflation of gamma, in the normalized units of the BRL
_ZOOM_PEAKS = 8  # local maxima of the sweep grid that are refined
_ZOOM_LEVELS = 5
_ZOOM_POINTS = 65
_CHUNK = 2**20  # complex entries per batched solve of the sweep
_BALANCE_SWEEPS = 100
_MAX_SCALE_EXP = 100
_TRACE_WEIGHT = 1e-6
_NARROW = Fraction(1, 2**30)  # a box narrower than this is proposed at its centre only
_MARGIN_RETRY = 100  # the box LMI is retried with this many times the margin
_BOX_BITS = 52  # bits of the box certificates' P  # times the scaled gain^2, on trace(P)/n in the last BRL proposal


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
        The cvxpy status, or :data:`verify.solver.NOT_RUN`.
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
    return _sweep(A, B, C, D, points, complex_data=False)


def _sweep(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, points: int, complex_data: bool) -> SweepResult:
    """:func:`hinf_norm_sweep` on checked data; complex data need the whole circle ``[-pi, pi]``."""
    start = -np.pi if complex_data else 0.0
    grid = np.linspace(start, np.pi, points)
    values = _sigma_max(A, B, C, D, grid)
    best = int(np.argmax(values))
    best_w, best_value = float(grid[best]), float(values[best])
    padded = np.concatenate(([-np.inf], values, [-np.inf]))
    peaks = np.flatnonzero((values >= padded[:-2]) & (values >= padded[2:]) & np.isfinite(values))
    for k in peaks[np.argsort(values[peaks])[::-1][:_ZOOM_PEAKS]]:
        w, value = float(grid[k]), float(values[k])
        half = (np.pi - start) / (points - 1)
        for _ in range(_ZOOM_LEVELS):
            ws = np.linspace(max(w - half, start), min(w + half, np.pi), _ZOOM_POINTS)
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
        f"{points}-point grid on [{'-pi' if complex_data else '0'}, pi], then {_ZOOM_LEVELS} zoom levels of {_ZOOM_POINTS} points "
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
        An exactly symmetric (n, n) matrix (see :func:`verify.solver.rationalize_symmetric`).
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
    Pf = solver_matrix(P, "P")
    n, m = B.nrows(), B.ncols()
    if Pf.shape != (n, n):
        raise ValueError(f"P has shape {Pf.shape}; expected ({n}, {n}) like A")
    if not math.isfinite(gamma):
        raise ValueError(f"gamma is {gamma!r}; expected a finite number")
    E = hstack([A, B])
    F = hstack([C, D])
    Pq = to_fmpq_mat(Pf, "P")
    g = to_fmpq(float(gamma), "gamma")
    L = (E.transpose() * Pq * E - block_diagonal([Pq, zeros(m, m)]) + F.transpose() * F
         - block_diagonal([zeros(n, n), g * g * eye(m)]))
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
    checked: tuple[Any, Any, Any, Any] = (A, B, C, D) if exact is None else _exact_system(*exact)  # floats or exact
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
        if gamma is None or P_cert is None:  # both or neither
            tried.append(f"{coordinates}: solver status {outcome.solver_status} is not OPTIMAL")
        elif not (math.isfinite(gamma) and np.all(np.isfinite(P_cert))
                  and is_brl_certificate(*checked, P_cert, gamma)):
            tried.append(f"{coordinates}: the {RATIONAL_BITS}-bit rational P with gamma = {gamma!r} "
                         "failed the exact BRL check")
        elif gamma < sweep.gamma_lower:
            return result(Status.INCONCLUSIVE, outcome.solver_status,
                          f"the exactly checked bound {gamma!r} is below the sweep value {sweep.gamma_lower!r}: "
                          "a contradiction, so neither is reported as certified")
        else:
            return result(Status.PROVED, outcome.solver_status,
                          f"the kernel proved the l2 gain < {gamma!r} (BRL in {coordinates}, "
                          f"{RATIONAL_BITS}-bit rational P); the sweep reaches {sweep.gamma_lower!r} "
                          f"at w = {sweep.peak_frequency:.6g}", gamma, P_cert)
    return result(Status.INCONCLUSIVE, outcome.solver_status, "; ".join(tried))


# --- helpers --------------------------------------------------------------------------


def _system(A: Any, B: Any, C: Any, D: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    A, B, C, D = (solver_matrix(X, name) for X, name in ((A, "A"), (B, "B"), (C, "C"), (D, "D")))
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
    beta = _power_of_two(float(np.linalg.norm(Bt, 2)))
    kappa = _power_of_two(float(np.linalg.norm(np.hstack([Ct, D / beta]), 2)))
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
    if not outcome.usable or g.value is None or P.value is None:  # a usable (optimal) solve has both values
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


# --- affine families: one small system per Laplacian mode ---------------------------------


@dataclass(frozen=True, eq=False)
class AffineFamily:
    """The systems ``x+ = M(s) x + E(s) w``, ``z = C(s) x`` with ``X(s) = X0 + s X1``, exactly.

    One system per complex ``s`` (a Laplacian eigenvalue, :mod:`verify.hinf`); every matrix
    is a real exact ``fmpq_mat`` (``M0``, ``M1`` square ``n``, ``E0``, ``E1`` of ``m``
    columns, ``C0``, ``C1`` of ``p`` rows). As the data are real, the system at
    ``conj(s)`` has the conjugate frequency response and the same l2 gain.
    """

    M0: fmpq_mat
    M1: fmpq_mat
    E0: fmpq_mat
    E1: fmpq_mat
    C0: fmpq_mat
    C1: fmpq_mat

    def at(self, re: Fraction, im: Fraction, real_form: bool) -> tuple[fmpq_mat, fmpq_mat, fmpq_mat]:
        """``(M, E, C)`` at ``s = re + i im`` as real systems, exactly: with `real_form` the
        real forms ``[[X0 + re X1, -im X1], [im X1, X0 + re X1]]`` (the same system on the
        real and imaginary parts of complex signals), else (``im == 0``) the matrices."""
        if not real_form and im != 0:
            raise ValueError(f"s has imaginary part {im}; a complex s needs real_form=True")
        out = []
        for X0, X1 in ((self.M0, self.M1), (self.E0, self.E1), (self.C0, self.C1)):
            real = X0 + to_fmpq(re) * X1
            out.append(block([[real, -to_fmpq(im) * X1], [to_fmpq(im) * X1, real]]) if real_form else real)
        return out[0], out[1], out[2]

    def floats(self, s: complex) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(M(s), E(s), C(s))`` as complex floats (the sweep's data)."""
        M, E, C = (to_float(X0) + s * to_float(X1) for X0, X1 in ((self.M0, self.M1), (self.E0, self.E1), (self.C0, self.C1)))
        return M, E, C


@dataclass(frozen=True)
class BoxBound:
    """A rigorous upper bound on the l2 gain of every system of a family on a box of ``s``.

    Attributes
    ----------
    box : Box
        The exact box of ``s``.
    certified : bool
        The kernel checked the bounded real lemma at every corner (module docstring of
        :func:`box_hinf_upper`), so every system on the box is Schur with gain < `gamma_upper`.
    gamma_upper : Fraction or None
        The bound (exact), when certified.
    estimate : float
        The float sweep's gain at the box centre (a guide, not rigorous).
    detail : str
        How, or why not.
    """

    box: Box
    certified: bool
    gamma_upper: Fraction | None
    estimate: float
    detail: str


def box_corners(box: Box) -> list[tuple[Fraction, Fraction]]:
    """The distinct corners ``(re, im)`` of an exact box (one point for a degenerate box)."""
    return [(r, i) for r in sorted({box.re_lo, box.re_hi}) for i in sorted({box.im_lo, box.im_hi})]


def box_centre(box: Box) -> complex:
    """The centre of an exact box as a complex float."""
    return complex(float((box.re_lo + box.re_hi) / 2), float((box.im_lo + box.im_hi) / 2))


def family_sweep(family: AffineFamily, s: complex, points: int = 400) -> SweepResult:
    """:func:`hinf_norm_sweep` of the family's system at ``s`` (floats; over ``[-pi, pi]`` for a complex ``s``).

    Parameters
    ----------
    family : AffineFamily
    s : complex
    points : int
        Size of the initial grid, ``>= 2``.
    """
    M, E, C = family.floats(s)
    return _sweep(M, E, C, np.zeros((C.shape[0], E.shape[1])), points, complex_data=s.imag != 0)


def _is_real(box: Box) -> bool:
    return box.im_lo == box.im_hi == 0


def _affine_brl(M: Any, E: Any, C: Any, P: Any, g: Any) -> Any:
    """``[[-P, 0, M^T P, C^T], [0, -g I, E^T P, 0], [P M, P E, -P, 0], [C, 0, 0, -I]]`` (cvxpy blocks):
    negative definite iff (Schur complements) ``P > 0`` and the bounded real lemma with
    ``gamma^2 = g`` holds; affine in ``(M, E, C)`` for fixed ``P``, and in ``(P, g)`` for fixed data."""
    n, m, p = M.shape[0], E.shape[1], C.shape[0]
    return [[-P, np.zeros((n, m)), M.T @ P, C.T],
            [np.zeros((m, n)), -g * np.eye(m), E.T @ P, np.zeros((m, p))],
            [P @ M, P @ E, -P, np.zeros((n, p))],
            [C, np.zeros((p, m)), np.zeros((p, n)), -np.eye(p)]]


def is_box_brl_certificate(family: AffineFamily, box: Box, P: Any, gamma: float) -> bool:
    """Check exactly that ``(P, gamma)`` proves every system of the family on the box Schur with l2 gain < gamma.

    At every corner of the box :func:`is_brl_certificate` decides the bounded real lemma
    with this one ``P``. By Schur complements (``P > 0``) it holds at a corner iff the matrix
    of :func:`_affine_brl` is negative definite there; that matrix is affine in ``s`` for a
    fixed ``P``, so it is negative definite on the convex hull of the corners, the box, and
    so the lemma holds at every ``s`` of the box.

    Parameters
    ----------
    family : AffineFamily
    box : Box
        Exact box of ``s``; a real box (``im_lo == im_hi == 0``) uses the real systems, any
        other the real forms (then ``P`` is of twice the size).
    P : array_like
        Exactly symmetric, of the size of :meth:`AffineFamily.at`'s ``M``.
    gamma : float
        The bound, taken as an exact binary float.

    Returns
    -------
    bool
        Whether the lemma holds exactly at every corner.
    """
    for re, im in box_corners(box):
        M, E, C = family.at(re, im, not _is_real(box))
        if not is_brl_certificate(M, E, C, zeros(C.nrows(), E.ncols()), P, gamma):
            return False
    return True


def box_hinf_upper(family: AffineFamily, box: Box, margin: float = 1e-7, inflation: float = 1e-6,
                   solver_settings: Mapping[str, Any] | None = None) -> BoxBound:
    """Prove an upper bound on the l2 gain of every system of the family on a box of ``s``.

    With the output scaled by the power of two ``kappa`` nearest to ``max ||C||`` over the
    corners, and the input by the power of two ``beta`` nearest to the estimate (the float
    sweep's gain at the box centre) over ``kappa``, Clarabel minimizes ``g`` subject to the
    matrix of :func:`_affine_brl` at every corner ``<= -margin diag(P, g I, P, I)`` with one
    common ``P`` (on a complex box the real form of a Hermitian ``P``), and again with 100
    times the margin if that fails. ``gamma = beta kappa (sqrt(g) (1 + inflation) + 1e-9)``
    and the 52-bit rational ``kappa^2 P`` go to :func:`is_box_brl_certificate` on the
    unscaled family (scaling by powers of two is a congruence of the lemma's matrix), which
    alone makes the bound certified; so any solution the solver returns is tried, an
    inaccurate one too. The problem is compiled once per shape (cvxpy parameters) and
    re-solved for each box. When that fails, or on a box narrower than ``2^-30`` (whose
    nearly equal corners make a degenerate problem), the proposals of :func:`hinf_norm_brl`
    at the centre (given and balanced coordinates) are each checked at the corners.

    Parameters
    ----------
    family : AffineFamily
    box : Box
        Exact box of ``s``.
    margin, inflation : float
        As in :func:`hinf_norm_brl`.
    solver_settings : mapping, optional
        Clarabel settings.

    Returns
    -------
    BoxBound
    """
    estimate = family_sweep(family, box_centre(box)).gamma_lower
    real_form = not _is_real(box)
    tried = []
    if max(box.re_hi - box.re_lo, box.im_hi - box.im_lo) >= _NARROW:  # nearly equal corners: a degenerate problem
        corners = [tuple(to_float(X) for X in family.at(re, im, real_form)) for re, im in box_corners(box)]
        n, m, p = corners[0][0].shape[0], corners[0][1].shape[1], corners[0][2].shape[0]
        kappa = _power_of_two(max(float(np.linalg.norm(Cv, 2)) for _, _, Cv in corners))
        beta = _power_of_two(estimate / kappa) if estimate > 0 else 1.0
        for relative in (margin, margin * _MARGIN_RETRY):  # a wider margin survives rounding P near the circle
            problem, P, g, params = _box_problem(n, m, p, len(corners), not real_form, relative)
            for (Mv, Ev, Cv), (Mp, Ep, Cp) in zip(corners, params):
                Mp.value, Ep.value, Cp.value = Mv, Ev / beta, Cv / kappa
            outcome = solve_clarabel(problem, solver_settings)
            if (outcome.solver_status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or g.value is None
                    or not np.all(np.isfinite(P.value))):  # the status first: a reused problem keeps old values
                tried.append(f"corners, margin {relative:g}: solver status {outcome.solver_status} gave no solution")
                continue
            gamma = (math.sqrt(max(float(g.value), 0.0)) * (1 + inflation) + _GAMMA_ATOL) * beta * kappa
            P_cert = rationalize_symmetric(np.asarray(P.value), bits=_BOX_BITS) * kappa**2
            if is_box_brl_certificate(family, box, P_cert, gamma):
                return BoxBound(box, True, Fraction(gamma), estimate, f"bounded real lemma at the {len(corners)} "
                                f"corner(s), margin {relative:g}, one {_BOX_BITS}-bit rational P, exact check")
            tried.append(f"corners, margin {relative:g}: the {_BOX_BITS}-bit P with gamma = {gamma!r} (solver status "
                         f"{outcome.solver_status}) failed the exact check")
    M, E, C = (to_float(X) for X in family.at((box.re_lo + box.re_hi) / 2, (box.im_lo + box.im_hi) / 2, real_form))
    D = np.zeros((C.shape[0], E.shape[1]))
    for coordinates, t in (("given", np.ones(M.shape[0])), ("balanced", _balance_states(M, E, C))):
        outcome, found, P_cert = _brl_proposal(M, E, C, D, t, estimate, 0.0, margin, inflation, solver_settings)
        if found is None or P_cert is None:  # both or neither
            tried.append(f"centre, {coordinates} coordinates: solver status {outcome.solver_status}")
        elif math.isfinite(found) and np.all(np.isfinite(P_cert)) and is_box_brl_certificate(family, box, P_cert, found):
            return BoxBound(box, True, Fraction(found), estimate, f"bounded real lemma at the centre ({coordinates} "
                            f"coordinates), checked exactly at the {len(box_corners(box))} corner(s)")
        else:
            tried.append(f"centre, {coordinates} coordinates: the {RATIONAL_BITS}-bit P with gamma = {found!r} "
                         "failed the exact check at the corners")
    return BoxBound(box, False, None, estimate, "; ".join(tried))


_BOX_PROBLEMS: dict[tuple[int, int, int, int, bool, float], tuple[Any, Any, Any, list[tuple[Any, Any, Any]]]] = {}


def _box_problem(n: int, m: int, p: int, corners: int, real: bool, margin: float) -> tuple[Any, Any, Any, list[tuple[Any, Any, Any]]]:
    """The compiled problem of :func:`box_hinf_upper` for one shape: ``(problem, P, g, corner parameters)``."""
    key = (n, m, p, corners, real, margin)
    if key not in _BOX_PROBLEMS:
        if real:
            P = cp.Variable((n, n), symmetric=True)
        else:  # the real form of a Hermitian P: without it the optimal P are a degenerate face for the solver
            half = n // 2
            Pr, S = cp.Variable((half, half), symmetric=True), cp.Variable((half, half))
            P = cp.bmat([[Pr, S.T - S], [S - S.T, Pr]])
        g = cp.Variable()
        diagonal, sizes = [P, g * np.eye(m), P, np.eye(p)], [n, m, n, p]
        scale = cp.bmat([[diagonal[i] if i == j else np.zeros((sizes[i], sizes[j])) for j in range(4)] for i in range(4)])
        params = [(cp.Parameter((n, n)), cp.Parameter((n, m)), cp.Parameter((p, n))) for _ in range(corners)]
        constraints = []
        for Mp, Ep, Cp in params:
            L = cp.bmat(_affine_brl(Mp, Ep, Cp, P, g))
            constraints.append((L + L.T) / 2 << -margin * scale)
        _BOX_PROBLEMS[key] = (cp.Problem(cp.Minimize(g), constraints), P, g, params)
    return _BOX_PROBLEMS[key]


def witness_lower(family: AffineFamily, box: Box, frequency: float, prec: int = 106) -> Fraction | None:
    """A rigorous lower bound of ``sigma_max(G_s(e^{i w}))`` for every ``s`` in the box, or None.

    ``w = pi q`` with ``q`` the 40-bit rational nearest to ``frequency / pi``; the input
    direction is the float top right singular vector at the box centre, rounded to
    rationals ``u``; ball arithmetic (flint acb at `prec` bits, ``s`` a complex ball over
    the box) encloses ``y = C(s) (e^{i w} I - M(s))^{-1} E(s) u`` and the bound is the
    lower end of ``||y|| / ||u||``. None when the balls do not separate it from 0.

    Parameters
    ----------
    family : AffineFamily
    box : Box
    frequency : float
        The witness frequency in radians.
    prec : int
        Working precision in bits.
    """
    q = Fraction(frequency / math.pi).limit_denominator(2**40)
    Mf, Ef, Cf = family.floats(box_centre(box))
    try:
        G = Cf @ np.linalg.solve(np.exp(1j * math.pi * float(q)) * np.eye(Mf.shape[0]) - Mf, Ef)
    except np.linalg.LinAlgError:  # a pole at the frequency in floats
        return None
    u = np.linalg.svd(G)[2][0].conj()
    u = u / np.max(np.abs(u))
    ur = [acb(to_fmpq(Fraction(x.real).limit_denominator(2**30)), to_fmpq(Fraction(x.imag).limit_denominator(2**30)))
          for x in u]
    with ctx.workprec(prec):
        s = acb(arb(to_fmpq(box.re_lo)).union(arb(to_fmpq(box.re_hi))), arb(to_fmpq(box.im_lo)).union(arb(to_fmpq(box.im_hi))))
        M, E, C = (acb_mat(X0) + s * acb_mat(X1) for X0, X1 in ((family.M0, family.M1), (family.E0, family.E1),
                                                                   (family.C0, family.C1)))
        z = acb(to_fmpq(q)).exp_pi_i()
        n = M.nrows()
        try:
            y = C * (z * acb_mat(eye(n)) - M).solve(E * acb_mat([[x] for x in ur]))
        except ZeroDivisionError:
            return None
        num = sum((abs(y[i, 0]) ** 2 for i in range(y.nrows())), arb(0))
        den = sum((abs(x) ** 2 for x in ur), arb(0))
        if not (num.is_finite() and num > 0):
            return None
        lo, _ = ball_endpoints((num / den).sqrt())
    return lo if lo > 0 else None
