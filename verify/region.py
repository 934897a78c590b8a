"""Synchronization regions: the guaranteed disk of the DARE design, the exact region, and
the admissible coupling gains.

For ``K`` from (d7)-(d8) with ``Q1, R1 > 0``,
``(A - sBK)^H P (A - sBK) - P = -Q1 + K^T [|1 - s|^2 Rbar - |s|^2 R1] K``, so ``A - sBK``
is Schur on the disk ``|1 - s|^2 mu < 1`` with ``mu = lambda_max(Q1^-1 K^T Rbar K)``
(Hengster-Movric et al., Automatica 2013; Lewis et al., ch. 4). The exact region
``{s : rho(A - sBK) < 1}`` is sampled on a grid for the figure, and the admissible
``c`` (every ``c lambda_i`` inside it) is found numerically along the rays of the modes.

The identity holds for the exact DARE solution ``P*``, which is irrational in general;
scipy's ``P`` is not it. The disk is therefore bounded rigorously in two ways, with
``A``, ``B``, ``Q1``, ``R1`` as written and ``P``, ``K`` as the binary values of their
floats (:func:`guaranteed_disk`):

* the disk of ``P*`` itself: ``P - tH <= P* <= P + tH`` is proved by exact checks
  (:func:`verify.dare.riccati_bracket`), and since ``K*^T Rbar* K* = A^T P* A - P* + Q1`` is affine
  in ``P*``, ``mu*`` is bracketed by exact definiteness checks;
* the disk on which ``P`` proves the design's own ``K`` Schur: for any symmetric ``P``
  and any ``K``, ``P - M^H P M = Q1 - K^T[|1 - s|^2 Rbar - |s|^2 R1]K - D + conj(s) K^T G
  + s G^T K`` exactly, with the residuals ``D = A^T P A - P + Q1 - K^T Rbar K`` and
  ``G = B^T P A - Rbar K``; bounding ``||D|| + 2 |s| ||K^T G||`` by an exact rational
  ``e`` (Frobenius norms) gives Schur wherever ``|1 - s|^2 lambda_max((Q1 - e I)^-1 K^T Rbar K) < 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
import scipy.linalg as sla
from flint import fmpq_mat

from sim import Design

from .dare import RiccatiSolution, positive_definite
from .exact import eye, fraction, symmetric_part, to_float, to_fmpq
from .memo import Memo, array_key
from .kernel import (
    is_positive_definite_exact,
    is_positive_semidefinite_exact,
    to_fmpq_mat,
)
from .enclosure import CircleArc
from .spectrum import LaplacianModes, Mode
from .systems import design_values
from .verdict import Status, Verdict

#: Largest relative widening of a rigorous bracket around a float estimate before giving up.
MAX_BRACKET_WIDTH = 1e3
#: Most pieces an arc of known eigenvalues (a cycle's) is cut into against the disk's boundary.
MAX_ARC_PIECES = 4096


def _sqrt_up(x: Fraction) -> Fraction:
    """An exact rational upper bound of ``sqrt(x)`` for ``x >= 0``."""
    if x <= 0:
        return Fraction(0)
    p, q = x.numerator, x.denominator
    return Fraction(math.isqrt(p * q) + 1, q)


def _frobenius_up(X: fmpq_mat) -> Fraction:
    """An exact rational upper bound of the Frobenius norm (hence of the spectral norm)."""
    return _sqrt_up(sum((fraction(X[i, j]) ** 2 for i in range(X.nrows()) for j in range(X.ncols())), Fraction(0)))


def _psd(X: fmpq_mat, name: str) -> bool:
    return is_positive_semidefinite_exact(X, name)


def _pencil_estimate(M: fmpq_mat, W: fmpq_mat) -> float | None:
    """Float estimate of ``lambda_max(W^-1 M)`` for symmetric ``M`` and ``W > 0``."""
    try:
        vals = sla.eigh(to_float(M), to_float(W), eigvals_only=True)
    except (np.linalg.LinAlgError, ValueError):
        return None
    return float(np.max(vals)) if np.all(np.isfinite(vals)) else None


def _upper_bound(M: fmpq_mat, W: fmpq_mat, estimate: float, name: str) -> Fraction | None:
    """A rational ``hi`` with ``hi W - M > 0`` exactly (so ``lambda_max(W^-1 M) < hi`` when
    ``W > 0``), moved outward from the float estimate; None if none is found (also when the
    floats that propose it leave the float range)."""
    Wf = to_float(W)
    try:
        with np.errstate(all="ignore"):
            w_min = float(np.min(np.linalg.eigvalsh((Wf + Wf.T) / 2)))
            scale = max(abs(estimate), float(np.linalg.norm(to_float(M))) / w_min, 1e-300)
    except (np.linalg.LinAlgError, ValueError):
        return None
    if not (w_min > 0 and math.isfinite(scale) and math.isfinite(estimate)):
        return None
    width = 1e-12
    while width <= MAX_BRACKET_WIDTH and math.isfinite(estimate + width * scale):
        hi = Fraction(estimate + width * scale)
        if positive_definite(to_fmpq(hi) * W - M, name):
            return hi
        width *= 10
    return None


def _lower_bound(M: fmpq_mat, W: fmpq_mat, estimate: float, name: str) -> Fraction:
    """A rational ``lo >= 0`` with ``lo W - M`` not positive semidefinite exactly (so
    ``lambda_max(W^-1 M) > lo``), or 0 (the trivial bound) if none is found."""
    width = 1e-12
    while width < 1 and math.isfinite(estimate):
        lo = Fraction(max(estimate - width * abs(estimate), 0.0))
        if lo == 0:
            return Fraction(0)
        if not _psd(to_fmpq(lo) * W - M, name):
            return lo
        width *= 10
    return Fraction(0)


def lambda_min_bounds(T: fmpq_mat, W: fmpq_mat, name: str = "T") -> tuple[Fraction, Fraction] | None:
    """Proved ``lo <= lambda_min(W^-1 T) <= hi`` for symmetric ``T`` and ``W > 0`` (exact).

    ``T - lo W >= 0`` and ``T - hi W`` not positive semidefinite are checked exactly,
    around a float estimate; an exactly singular ``T >= 0`` gives ``(0, 0)``: then
    ``lambda_min = 0`` exactly. None if ``W`` is not exactly positive definite or no
    bracket is found.
    """
    if not is_positive_definite_exact(W, f"{name}: W"):
        return None
    if T.det() == 0 and is_positive_semidefinite_exact(T, name):
        return (Fraction(0), Fraction(0))
    Tf, Wf = to_float(T), to_float(W)
    try:
        est = float(np.min(sla.eigh(Tf, Wf, eigvals_only=True)))
        w_min = float(np.min(np.linalg.eigvalsh(Wf)))
    except (np.linalg.LinAlgError, ValueError):
        return None
    scale = max(abs(est), float(np.linalg.norm(Tf)) / max(w_min, 1e-300), 1e-300)
    lo = hi = None
    width = 1e-12
    while width <= MAX_BRACKET_WIDTH and (lo is None or hi is None):
        if lo is None:
            cand = Fraction(est - width * scale)
            if is_positive_semidefinite_exact(T - to_fmpq(cand) * W, f"{name} - t W"):
                lo = cand
        if hi is None:
            cand = Fraction(est + width * scale)
            if not is_positive_semidefinite_exact(T - to_fmpq(cand) * W, f"{name} - t W"):
                hi = cand
        width *= 10
    return None if lo is None or hi is None else (lo, hi)


@dataclass(frozen=True)
class Disk:
    """The guaranteed disk ``|1 - s| < radius`` and rigorous bounds on it.

    Attributes
    ----------
    radius : float
        Float estimate ``1 / sqrt(mu)`` from scipy's ``P`` and ``K`` (for figures; not a
        certificate). ``inf`` when ``mu = 0``.
    mu_lower, mu_upper : Fraction or None
        Proved ``mu_lower <= mu* <= mu_upper`` for ``mu*`` of the exact DARE solution
        (``mu_lower`` may be the trivial 0); None when the DARE bracket failed.
    design_mu_upper : Fraction or None
        Proved: ``A - sBK`` (the design's ``K``, its binary floats) is Schur, with ``P`` as
        Lyapunov matrix, wherever ``|1 - s|^2 design_mu_upper < 1`` and ``|s| <= s_max``;
        None when not established.
    s_max : Fraction
        The bound on ``|s|`` that ``design_mu_upper`` assumes.
    bracket : Fraction or None
        The half-width ``t`` of :class:`verify.dare.RiccatiBracket`.
    residual_bound : Fraction or None
        The rational ``e >= ||D|| + 2 s_max ||K^T G||`` of the module docstring.
    detail : str
        What was and was not established.
    """

    radius: float
    mu_lower: Fraction | None
    mu_upper: Fraction | None
    design_mu_upper: Fraction | None = None
    s_max: Fraction = Fraction(0)
    bracket: Fraction | None = None
    residual_bound: Fraction | None = None
    detail: str = ""

    @property
    def rigorous(self) -> bool:
        """Whether the disk of the exact DARE solution is bounded on both sides."""
        return self.mu_lower is not None and self.mu_upper is not None

    @property
    def radius_bounds(self) -> tuple[float, float] | None:
        """Proved ``(lower, upper)`` bounds on the radius ``1 / sqrt(mu*)``, rounded outward."""
        if self.mu_lower is None or self.mu_upper is None:  # not rigorous
            return None
        lo = 0.0 if self.mu_upper == 0 else math.nextafter(1 / math.sqrt(float(self.mu_upper)), 0.0)
        hi = math.inf if self.mu_lower == 0 else math.nextafter(1 / math.sqrt(float(self.mu_lower)), math.inf)
        return (max(lo * (1 - 1e-15), 0.0), hi * (1 + 1e-15))


def guaranteed_disk(sol: RiccatiSolution, Q: Any, R: Any, B: Any, A: Any = None, K: Any = None,
                    s_max: Fraction | int = 0) -> Disk:
    """The disk of the DARE design, bounded rigorously (see the module docstring).

    Parameters
    ----------
    sol : RiccatiSolution
        scipy's ``P`` and ``K`` (their binary values count).
    Q, R, B, A : array_like
        ``Q1``, ``R1``, ``B``, ``A`` in any form :func:`verify.kernel.to_fmpq_mat` reads
        (exact ``Fraction`` entries as written). Without ``A`` only the float estimate is
        computed and nothing is proved.
    K : array_like, optional
        The design's gain for the second bound (default ``sol.K``).
    s_max : Fraction
        Largest ``|s|`` the design's bound must cover.
    """
    Bx, Qx, Rx = to_fmpq_mat(B, "B"), to_fmpq_mat(Q, "Q1"), to_fmpq_mat(R, "R1")
    Pf, Kf = np.asarray(sol.P, dtype=float), np.asarray(sol.K, dtype=float)
    Qf, Rf, Bf = to_float(Qx), to_float(Rx), to_float(Bx)
    Mf = Kf.T @ (Rf + Bf.T @ Pf @ Bf) @ Kf
    try:
        mu = float(np.max(sla.eigh((Mf + Mf.T) / 2, Qf, eigvals_only=True)))
    except (np.linalg.LinAlgError, ValueError):
        mu = math.nan
    radius = math.inf if mu <= 0 else 1 / math.sqrt(mu) if math.isfinite(mu) else math.nan
    if A is None:
        return Disk(radius, None, None, detail="float estimate only (A not given)")
    Ax = to_fmpq_mat(A, "A")
    bracket = sol.enclosure
    notes = []
    mu_lo = mu_hi = None
    if bracket is None:
        notes.append("the exact DARE solution could not be enclosed around scipy's P refined by Newton steps "
                     "(or Q1, R1 are not exactly symmetric positive definite)")
    else:
        P, H, t = bracket.P, bracket.H, to_fmpq(bracket.t)
        MP = symmetric_part(Ax.transpose() * P * Ax - P + Qx)
        G = t * symmetric_part(Ax.transpose() * H * Ax + H)
        est = _pencil_estimate(MP, Qx)
        if est is not None:
            mu_hi = _upper_bound(MP + G, Qx, est, "mu Q1 - (A^T P A - P + Q1 + G)")
            mu_lo = _lower_bound(MP - G, Qx, est, "mu Q1 - (A^T P A - P + Q1 - G)")
        if mu_hi is None or mu_lo is None:
            notes.append("mu of the exact DARE solution could not be bounded above")
            mu_lo = None
        else:
            notes.append(f"P* bracketed within t = {float(bracket.t):.3g} (times H) of scipy's P refined by "
                         f"{bracket.newton_steps} Newton steps; mu* in "
                         f"[{float(mu_lo):.12g}, {float(mu_hi):.12g}]")
    design_hi = e = None
    Kx = to_fmpq_mat(sol.K if K is None else K, "K")
    Px = symmetric_part(to_fmpq_mat(sol.P, "P1"))
    rbar = Rx + Bx.transpose() * Px * Bx
    MK = symmetric_part(Kx.transpose() * rbar * Kx)
    D = symmetric_part(Ax.transpose() * Px * Ax - Px + Qx - MK)
    G = Bx.transpose() * Px * Ax - rbar * Kx
    e = _frobenius_up(D) + 2 * Fraction(s_max) * _frobenius_up(Kx.transpose() * G)
    W = Qx - to_fmpq(e) * eye(Qx.nrows())
    if positive_definite(Px, "P1") and positive_definite(W, "Q1 - e I"):
        est = _pencil_estimate(MK, W)
        if est is not None:
            design_hi = _upper_bound(MK, W, est, "mu (Q1 - e I) - K^T Rbar K")
    if design_hi is None:
        notes.append("the design's K could not be certified Schur on a disk with P as Lyapunov matrix")
    return Disk(radius, mu_lo, mu_hi, design_hi, Fraction(s_max), None if bracket is None else bracket.t, e,
                "; ".join(notes))


def _box_distance_bounds(mode: Mode, c: Fraction) -> tuple[Fraction, Fraction]:
    """Exact min and max of ``|1 - c z|^2`` over the mode's box."""
    corners = [(1 - c * re) ** 2 + (c * im) ** 2 for re, im in mode.vertices()]
    near_re = min(max(1 / c, mode.re_lo), mode.re_hi)
    near_im = min(max(Fraction(0), mode.im_lo), mode.im_hi)
    return (1 - c * near_re) ** 2 + (c * near_im) ** 2, max(corners)


def _disk_side(mode: Mode, c: Fraction, disk: Disk) -> bool | Mode | None:
    """True: every ``c z`` of the mode's box inside both proved disks; the mode itself: every one outside
    the exact DARE solution's disk; None: neither is shown (exact comparisons)."""
    near, far = _box_distance_bounds(mode, c)
    if (disk.mu_upper is not None and disk.design_mu_upper is not None
            and far * disk.mu_upper < 1 and far * disk.design_mu_upper < 1):
        return True
    if disk.mu_lower is not None and disk.mu_upper is not None and near * disk.mu_lower > 1:
        return mode
    return None


def _arc_side(mode: Mode, arc: CircleArc, c: Fraction, disk: Disk) -> bool | Mode | None:
    """A straddling arc of known eigenvalues cut into sub-arcs (conjugates once: ``|1 - c conj z| = |1 - c z|``)
    until each is inside, or one, which holds eigenvalues, is outside (returned as the witness); None when
    some piece stays undecided (one eigenvalue on the boundary within the disk's bounds, or
    :data:`MAX_ARC_PIECES` pieces spent) and none is outside."""
    work, pieces, undecided = list(arc.canonical()), 0, False
    while work and pieces < MAX_ARC_PIECES:
        piece = work.pop()
        pieces += 1
        box = piece.box()
        sub = Mode(box.re_lo, box.re_hi, box.im_lo, box.im_hi, piece.count, None, mode.agents, piece)
        side = _disk_side(sub, c, disk)
        if isinstance(side, Mode):
            return side
        if side is None and piece.count < 2:
            undecided = True
        elif side is None:
            work += piece.halves()
    return None if undecided or work else True


def spectral_radius_grid(A: np.ndarray, BK: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``rho(A - s BK)`` for every complex ``s`` in an array (vectorized, floats)."""
    mats = A[None, :, :] - s.reshape(-1, 1, 1) * BK[None, :, :]
    return np.max(np.abs(np.linalg.eigvals(mats)), axis=1).reshape(s.shape)


@dataclass(frozen=True)
class Interval:
    """An interval ``(low, high)`` of coupling gains (``high`` may be ``inf``)."""

    low: float
    high: float


def admissible_c(A: np.ndarray, BK: np.ndarray, lambdas: list[complex], c_max: float | None = None, samples: int = 4000) -> tuple[Interval, ...]:
    """Coupling gains ``c > 0`` with ``rho(A - c lambda_i BK) < 1`` for every ``lambda_i``.

    Numerical: a grid of ``samples`` gains up to ``c_max`` (default ``4 / min |lambda_i|``),
    each boundary refined by bisection to ``1e-10`` relative. A floating result, reported
    as such; the design's own ``c`` is certified by the ``consensus`` check.
    """
    lams = np.array(lambdas, dtype=complex)
    if lams.size == 0:
        return (Interval(0.0, float("inf")),)
    keys = (array_key(A), array_key(BK), array_key(lams))
    key = None if None in keys else (*keys, c_max, samples)
    return _ADMISSIBLE.get(key, lambda: _admissible_c(A, BK, lams, c_max, samples))


#: Most scans :func:`admissible_c` remembers (a strategy scans the same design once per draw).
ADMISSIBLE_CACHE_SIZE = 256
_ADMISSIBLE = Memo(ADMISSIBLE_CACHE_SIZE)


def _admissible_c(A: np.ndarray, BK: np.ndarray, lams: np.ndarray, c_max: float | None, samples: int) -> tuple[Interval, ...]:
    """:func:`admissible_c` computed (``lams`` non-empty)."""
    c_max = c_max or 4.0 / float(np.min(np.abs(lams)))
    grid = np.linspace(c_max / samples, c_max, samples)

    def ok(c: np.ndarray) -> np.ndarray:
        s = np.outer(c, lams)
        return np.all(spectral_radius_grid(A, BK, s) < 1.0, axis=1)

    inside = ok(grid)

    def edge(a: float, b: float, a_in: bool) -> float:
        for _ in range(60):
            mid = (a + b) / 2
            if bool(ok(np.array([mid]))[0]) == a_in:
                a = mid
            else:
                b = mid
            if b - a <= 1e-10 * b:
                break
        return (a + b) / 2

    intervals = []
    start = None
    for k, flag in enumerate(inside):
        if flag and start is None:
            start = 0.0 if k == 0 else edge(grid[k - 1], grid[k], False)
        if not flag and start is not None:
            intervals.append(Interval(start, edge(grid[k - 1], grid[k], True)))
            start = None
    if start is not None:
        intervals.append(Interval(start, float("inf") if inside[-1] else c_max))
    return tuple(intervals)


def _box_modulus_bound(mode: Mode, c: Fraction) -> Fraction:
    """A rational ``>= |c z|`` for every ``z`` in the mode's box."""
    re = max(abs(mode.re_lo), abs(mode.re_hi))
    im = max(abs(mode.im_lo), abs(mode.im_hi))
    return c * (re + im)


def sync_region_verdict(design: Design, spectrum: LaplacianModes, sol: RiccatiSolution | None) -> Verdict:
    """The ``sync-region`` check: every ``c lambda_i`` inside the guaranteed disk of (d7)-(d8).

    ``A``, ``B``, ``Q1``, ``R1`` and ``c`` as written; scipy's ``P`` and ``K`` as the binary
    values of their floats. ``proved``: every mode box lies, by exact comparison, inside
    the disk of the exact DARE solution (``mu*`` bounded above through the proved bracket
    of ``P*``) and inside the disk on which ``P`` proves the design's ``K`` Schur (residuals
    of ``P`` bounded exactly). ``refuted``: some mode box lies outside the exact DARE
    solution's disk (``mu*`` bounded below). ``inconclusive``: a box straddles the
    boundary, or the disk could not be bounded rigorously (the float estimate is then
    reported as such). ``vacuous`` when the gain is not a DARE design (no disk exists).
    The exact region's admissible ``c`` intervals are numerical evidence either way.
    """
    A, BK = design.model.A, design.BK
    values = design_values(design)
    c = values.c
    lambdas = [m.center for m in spectrum.modes]
    intervals = admissible_c(A, BK, lambdas)
    evidence: dict[str, Any] = {
        "c": design.c,
        "c_exact": str(c),
        "c_lambda": [{"re": design.c * z.real, "im": design.c * z.imag} for z in lambdas],
        "admissible_c_exact_region": [[iv.low, iv.high] for iv in intervals],
        "admissible_c_method": "numerical scan of rho(A - c lambda_i BK) < 1 with bisection",
    }
    if sol is None or design.dare is None:
        return Verdict(
            Status.VACUOUS, "sync-region", "check",
            "K is not from (d7)-(d8) (no Q, R given), so the guaranteed disk does not exist; "
            "the exact region's admissible c intervals are in the evidence.",
            evidence, cases=len(lambdas),
        )
    s_max = max((_box_modulus_bound(m, c) for m in spectrum.modes), default=Fraction(0))
    disk = guaranteed_disk(sol, values.Q, values.R, values.B, values.A, K=design.K, s_max=s_max)
    inside, outside = [], []
    for mode in spectrum.modes:
        side = _disk_side(mode, c, disk)
        if side is None and isinstance(mode.shape, CircleArc):
            side = _arc_side(mode, mode.shape, c, disk)
        if side is True:
            inside.append(mode)
        elif isinstance(side, Mode):
            outside.append(side)
    bounds = disk.radius_bounds
    evidence.update(
        disk_radius=disk.radius,
        disk_radius_method="float estimate 1/sqrt(mu) from scipy's P and K (not a certificate)",
        disk_radius_bounds=None if bounds is None else list(bounds),
        disk_mu_bounds=None if disk.mu_lower is None or disk.mu_upper is None else [float(disk.mu_lower),
                                                                                    float(disk.mu_upper)],
        design_disk_mu_upper=None if disk.design_mu_upper is None else float(disk.design_mu_upper),
        riccati_bracket_t=None if disk.bracket is None else float(disk.bracket),
        residual_bound_e=None if disk.residual_bound is None else float(disk.residual_bound),
        disk_detail=disk.detail,
        exactness="A, B, Q1, R1, c as written; scipy's P and K as the binary values of their floats; "
                  "the exact DARE solution P* enclosed by exact checks",
    )
    tolerance = {"disk": "mu* bracketed by exact definiteness checks around a proved enclosure of P*; "
                         "residuals of P bounded by exact Frobenius norms"}
    if outside:
        z = outside[0].center
        status = Status.REFUTED
        summary = (
            f"c lambda = {design.c * z.real:.4g}{design.c * z.imag:+.4g}j lies outside the guaranteed disk "
            f"|1 - s| < {disk.radius:.4g} (proved: |1 - c lambda|^2 mu* > 1 for the exact DARE solution); "
            "the DARE guarantee does not cover this design (the consensus check decides the exact question)."
        )
    elif len(inside) == len(spectrum.modes):
        status = Status.PROVED
        summary = (f"Every c lambda_i lies inside the guaranteed disk |1 - s| < {disk.radius:.4g} of the DARE design "
                   "(exact comparisons with the proved bounds of the disk).")
    elif not disk.rigorous or disk.design_mu_upper is None:
        status = Status.INCONCLUSIVE
        summary = (f"The guaranteed disk could not be bounded rigorously ({disk.detail}); its float estimate "
                   f"|1 - s| < {disk.radius:.4g} is not a certificate.")
    else:
        status = Status.INCONCLUSIVE
        summary = "Some mode boxes straddle the boundary of the guaranteed disk (within its proved bounds)."
    return Verdict(status, "sync-region", "check", summary, evidence, cases=len(spectrum.modes), tolerance=tolerance)
