"""The DARE design (d7)-(d8): solution, gain, residuals and a proved enclosure of the exact solution.

scipy's ``solve_discrete_are`` proposes ``P1``; the exact stabilizing solution ``P*``
(irrational in general) counts only through a rigorous enclosure (:class:`RiccatiBracket`,
:func:`riccati_bracket`): scipy's ``P`` is refined by Newton-Kleinman steps (each
correction solved in floats, every residual exact), and around the refined centre
``P - t H <= P* <= P + t H`` is proved by exact checks. Then ``P* > 0`` is decided on the
lower end, and scipy's ``P`` (which the design's ``K`` comes from) is accepted only when
it lies within :data:`DARE_RELATIVE_TOLERANCE` of ``P*``, a relative distance proved
from the enclosure, never an absolute residual: with ``Q1 = 1e-12`` and ``R1 = 1e8`` a
residual of ``3e-13`` hides a ``P`` 18% off ``P*``.

A zero residual alone proves nothing either: for ``Q = 0`` scipy returns ``P = 0`` with
zero residual and a closed loop of spectral radius exactly 1 (for a marginally stable
``A``), which is detected here and never certified.

``A``, ``B``, ``Q1``, ``R1`` enter every check exactly as given (a design's values as
the user wrote them, see :func:`design_riccati`); scipy sees their rounded floats, and
the proposed ``P1`` and ``K`` are checked as the binary values of their floats.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
import scipy.linalg as sla
from flint import fmpq_mat

from sim import DareGain, Design, riccati_gain

from .exact import fraction, symmetric_part, to_float
from .kernel import (
    SCHUR_MARGIN,
    KernelError,
    SchurCertificate,
    is_positive_definite_exact,
    is_positive_semidefinite_exact,
    schur_certificate,
    to_fmpq,
    to_fmpq_mat,
)
from .memo import Memo
from .systems import design_values
from .verdict import Status, Verdict

#: Largest proved relative distance ``||P - P*|| / ||P*||`` (spectral norms) of scipy's ``P``
#: from the exact solution for the design to count as (d7)-(d8).
DARE_RELATIVE_TOLERANCE = 1e-9
#: Multiples of the residual of the refined centre tried as the half-width ``t`` of the bracket.
BRACKET_FACTORS = (2, 8, 64, 1024)
#: Most Newton-Kleinman steps refining scipy's ``P``.
MAX_NEWTON_STEPS = 12
#: The refinement stops once ``||res(P)||_1 <= NEWTON_TARGET ||P||_1``.
NEWTON_TARGET = Fraction(1, 2**110)


def positive_definite(X: fmpq_mat, name: str) -> bool:
    """``X > 0`` decided exactly (:func:`verify.kernel.is_positive_definite_exact`); False, not
    an error, for a matrix that is not exactly symmetric."""
    try:
        return is_positive_definite_exact(X, name)
    except KernelError:
        return False


def _norm1_exact(X: fmpq_mat) -> Fraction:
    """The 1-norm (largest column sum of moduli), exactly; for a symmetric ``X`` it bounds
    its spectral norm."""
    return max(sum((abs(fraction(X[i, j])) for i in range(X.nrows())), Fraction(0)) for j in range(X.ncols()))


def _max_entry(X: fmpq_mat) -> Fraction:
    """The largest modulus of an entry: a lower bound of the spectral norm."""
    return max(abs(fraction(x)) for x in X.entries())


def _float_up(q: Fraction) -> float:
    """A float ``>= q`` (``inf`` beyond the float range)."""
    try:
        f = float(q)
    except OverflowError:
        return math.inf
    return f if Fraction(f) >= q else math.nextafter(f, math.inf)


@dataclass(frozen=True, eq=False)
class RiccatiBracket:
    """A proved enclosure ``P - t H <= P* <= P + t H`` (Loewner order) of the exact
    stabilizing solution ``P*`` of the standard DARE.

    With ``res(X) = A^T X A - X - A^T X B (R + B^T X B)^-1 B^T X A + Q`` and, for every
    symmetric ``X`` with ``Rbar(X) > 0``, the exact identity
    ``res(X + E) = res(X) + Ac(X)^T E Ac(X) - E - Ac(X)^T E B (Rbar(X) + B^T E B)^-1 B^T E Ac(X)``:
    ``res(P + tH) <= 0`` with ``A - B K(P + tH)`` Schur gives ``P* <= P + tH`` (and, with
    ``Q1 > 0``, that the stabilizing ``P*`` exists), and ``res(P - tH) >= 0`` gives
    ``P - tH <= P*`` (``P*`` is the largest solution of ``res(X) >= 0``). ``P`` is scipy's
    answer refined by Newton-Kleinman steps; ``H`` a float proposal (``H - Ac^T H Ac = I``),
    taken as its binary value; every check is exact.

    Attributes
    ----------
    P, H : fmpq_mat
        The centre (exactly symmetric) and the direction (exactly symmetric, ``H > 0``).
    t : Fraction
        The half-width.
    residual : float
        ``||res(P)||_1`` of the centre (rounded up), which set ``t``.
    newton_steps : int
        Newton-Kleinman steps from scipy's ``P`` to the centre.
    """

    P: fmpq_mat
    H: fmpq_mat
    t: Fraction
    residual: float
    newton_steps: int = 0

    @property
    def lower(self) -> fmpq_mat:
        """``P - t H <= P*``, exactly."""
        return self.P - to_fmpq(self.t) * self.H

    @property
    def upper(self) -> fmpq_mat:
        """``P* <= P + t H``, exactly."""
        return self.P + to_fmpq(self.t) * self.H

    @property
    def radius(self) -> Fraction:
        """An exact bound ``||P* - P||_2 <= t ||H||_1``."""
        return self.t * _norm1_exact(self.H)

    def distance_bounds(self, X: fmpq_mat) -> tuple[Fraction, Fraction]:
        """Exact bounds ``lo <= ||X - P*||_2 <= hi`` for a symmetric ``X``."""
        D = X - self.P
        return max(_max_entry(D) - self.radius, Fraction(0)), _norm1_exact(D) + self.radius

    def relative_distance_bounds(self, X: fmpq_mat) -> tuple[Fraction, Fraction | None]:
        """Exact bounds on ``||X - P*||_2 / ||P*||_2`` (None above when ``P*`` may be 0)."""
        lo, hi = self.distance_bounds(X)
        norm_lo, norm_hi = _max_entry(self.P) - self.radius, _norm1_exact(self.P) + self.radius
        return (lo / norm_hi if norm_hi > 0 else Fraction(0)), (hi / norm_lo if norm_lo > 0 else None)


def _riccati_parts(A: fmpq_mat, B: fmpq_mat, Q: fmpq_mat, R: fmpq_mat, X: fmpq_mat) -> tuple[fmpq_mat, fmpq_mat] | None:
    """``res(X)`` and ``A - B K(X)`` exactly, or None unless ``Rbar(X) > 0`` exactly."""
    rbar = R + B.transpose() * X * B
    if not positive_definite(rbar, "Rbar"):
        return None
    BtXA = B.transpose() * X * A
    K = rbar.solve(BtXA)
    res = symmetric_part(A.transpose() * X * A - X - BtXA.transpose() * K + Q)
    return res, A - B * K


def _finite_float(X: fmpq_mat) -> np.ndarray | None:
    """The rounded entries, or None when one leaves the float range."""
    try:
        Xf = to_float(X)
    except OverflowError:
        return None
    return Xf if np.all(np.isfinite(Xf)) else None


def _lyapunov(Ac: fmpq_mat, rhs: np.ndarray) -> np.ndarray | None:
    """A float proposal ``D`` with ``D - Ac^T D Ac = rhs`` (None when it fails)."""
    acf = _finite_float(Ac)
    if acf is None:
        return None
    try:
        with np.errstate(all="ignore"):
            D = sla.solve_discrete_lyapunov(acf.T, rhs)
    except (np.linalg.LinAlgError, ValueError):
        return None
    return (D + D.T) / 2 if np.all(np.isfinite(D)) else None


def _newton(A: fmpq_mat, B: fmpq_mat, Q: fmpq_mat, R: fmpq_mat, P: fmpq_mat) -> tuple[fmpq_mat, int]:
    """Newton-Kleinman steps ``P <- P + D``, ``D - Ac(P)^T D Ac(P) = res(P)``: the residual exact,
    the correction a float proposal (its binary value), until the relative residual is below
    :data:`NEWTON_TARGET`, it stops decreasing, or :data:`MAX_NEWTON_STEPS`."""
    best, best_res, steps = P, None, 0
    X = P
    for step in range(MAX_NEWTON_STEPS + 1):
        parts = _riccati_parts(A, B, Q, R, X)
        if parts is None:
            break
        res, Ac = parts
        size = _norm1_exact(res)
        if best_res is not None and size >= best_res:
            break
        best, best_res, steps = X, size, step
        if size <= NEWTON_TARGET * _norm1_exact(X) or step == MAX_NEWTON_STEPS:
            break
        resf = _finite_float(res)
        D = None if resf is None else _lyapunov(Ac, resf)
        if D is None:
            break
        X = symmetric_part(X + to_fmpq_mat(D, "D"))
    return best, steps


def riccati_bracket(A: Any, B: Any, Q: Any, R: Any, P: Any) -> RiccatiBracket | None:
    """Prove ``P - tH <= P* <= P + tH`` for the stabilizing solution ``P*`` (see
    :class:`RiccatiBracket`) around the Newton-Kleinman refinement of the proposal ``P``,
    or return None when no ``t`` of :data:`BRACKET_FACTORS` times its residual passes every check.

    ``Q`` and ``R`` must be symmetric positive definite (checked exactly here), so that
    ``P*`` exists once some ``A - BK`` is Schur and is the unique stabilizing solution.
    """
    Ax, Bx, Qx, Rx = (to_fmpq_mat(X, name) for X, name in ((A, "A"), (B, "B"), (Q, "Q1"), (R, "R1")))
    if not (positive_definite(Qx, "Q1") and positive_definite(Rx, "R1")):
        return None
    Px, steps = _newton(Ax, Bx, Qx, Rx, symmetric_part(to_fmpq_mat(P, "P1")))
    parts = _riccati_parts(Ax, Bx, Qx, Rx, Px)
    if parts is None:
        return None
    res, Ac = parts
    n = Ax.nrows()
    Hf = _lyapunov(Ac, np.eye(n))
    if Hf is None:
        return None
    Hx = symmetric_part(to_fmpq_mat(Hf, "H"))
    rho = _norm1_exact(res)  # >= the spectral norm of the symmetric res
    candidates = [Fraction(0)] if rho == 0 else [rho * k for k in BRACKET_FACTORS]
    for t in candidates:
        hi = _riccati_parts(Ax, Bx, Qx, Rx, Px + to_fmpq(t) * Hx)
        lo = _riccati_parts(Ax, Bx, Qx, Rx, Px - to_fmpq(t) * Hx)
        if hi is None or lo is None:
            continue
        if (is_positive_semidefinite_exact(-hi[0], "-res(P + tH)") and is_positive_semidefinite_exact(lo[0], "res(P - tH)")
                and schur_certificate(hi[1], margin=0.0, name="A - B K(P + tH)").certified):
            return RiccatiBracket(Px, Hx, t, _float_up(rho), steps)
    return None


@dataclass(frozen=True, eq=False)
class RiccatiSolution:
    """A checked solution of (d8) and its gain (d7).

    Attributes
    ----------
    P, K : numpy.ndarray
        scipy's ``P1`` and ``K = (R1 + B^T P1 B)^-1 B^T P1 A`` (the design's gain).
    residual : float
        1-norm of ``A^T P A - P - A^T P B Rbar^-1 B^T P A + Q`` (the standard DARE),
        computed exactly (``P`` as its binary floats, ``A``, ``B``, ``Q``, ``R`` as given)
        and rounded up; ``inf`` if ``Rbar`` is singular. Evidence only: an absolute
        residual decides nothing.
    residual_as_printed : float
        1-norm of ``A^T P A - P - A^T P B Rbar^-1 B^T P A - Q``: (d8) as the paper prints
        it, with ``= Q1`` on the right (computed the same way).
    closed_loop : SchurCertificate
        The kernel's decision on ``A - B K`` (exact ``A``, ``B``; ``K`` as its floats).
    p_positive_definite : bool
        ``P* > 0`` for the exact solution, decided exactly on the lower end of the enclosure
        (False without an enclosure).
    weights_positive_definite : bool
        ``Q1`` and ``R1`` exactly symmetric and positive definite, as given: (d7)-(d8)
        assume both.
    enclosure : RiccatiBracket or None
        The proved enclosure of the exact stabilizing solution ``P*``; None when it failed.
    relative_error : tuple of (Fraction, Fraction or None), or None
        Proved bounds on ``||P - P*||_2 / ||P*||_2`` for scipy's ``P`` (None without an enclosure).
    """

    P: np.ndarray
    K: np.ndarray
    residual: float
    residual_as_printed: float
    closed_loop: SchurCertificate
    p_positive_definite: bool
    weights_positive_definite: bool
    enclosure: RiccatiBracket | None = None
    relative_error: tuple[Fraction, Fraction | None] | None = None

    @property
    def residual_ok(self) -> bool:
        """Whether scipy's ``P`` is proved within :data:`DARE_RELATIVE_TOLERANCE` of the exact
        solution (a relative distance from the enclosure, never an absolute residual)."""
        if self.relative_error is None or self.relative_error[1] is None:
            return False
        return self.relative_error[1] <= Fraction(DARE_RELATIVE_TOLERANCE)


def _norm1(X: fmpq_mat) -> float:
    """The 1-norm (largest column sum of moduli), exactly and then rounded up."""
    return _float_up(_norm1_exact(X))


def solve_riccati(A: Any, B: Any, Q: Any, R: Any) -> RiccatiSolution:
    """Solve (d8) with scipy and check the answer rigorously.

    Parameters
    ----------
    A, B, Q, R : array_like
        ``n x n``, ``n x m``, ``n x n``, ``m x m``, in any form
        :func:`verify.kernel.to_fmpq_mat` reads: the checks use these exact values
        (floats as their binary values, ``Fraction`` entries as written), scipy their
        rounded floats.

    Raises
    ------
    numpy.linalg.LinAlgError, ValueError
        When scipy finds no stabilizing solution.
    verify.kernel.KernelError
        When a matrix is not a finite real matrix.
    """
    Ax, Bx, Qx, Rx = (to_fmpq_mat(X, name) for X, name in ((A, "A"), (B, "B"), (Q, "Q"), (R, "R")))
    floats = [X for X in (_finite_float(X) for X in (Ax, Bx, Qx, Rx)) if X is not None]
    if len(floats) < 4:
        raise ValueError("A, B, Q or R has an entry beyond the float range; expected floats scipy can propose P1 from")
    gain: DareGain = riccati_gain(*floats)
    P, K = gain.P, gain.K
    Pq, Kq = to_fmpq_mat(P, "P1"), to_fmpq_mat(K, "K")
    AtPA = Ax.transpose() * Pq * Ax
    BtPA = Bx.transpose() * Pq * Ax
    try:
        core = AtPA - Pq - BtPA.transpose() * (Rx + Bx.transpose() * Pq * Bx).solve(BtPA)
        residual, residual_printed = _norm1(core + Qx), _norm1(core - Qx)
    except ZeroDivisionError:  # Rbar singular
        residual = residual_printed = float("inf")
    weights = positive_definite(Qx, "Q1") and positive_definite(Rx, "R1")
    enclosure = riccati_bracket(Ax, Bx, Qx, Rx, Pq) if weights else None
    return RiccatiSolution(
        P=P,
        K=K,
        residual=residual,
        residual_as_printed=residual_printed,
        closed_loop=schur_certificate(Ax - Bx * Kq, name="A - BK"),
        p_positive_definite=enclosure is not None and positive_definite(enclosure.lower, "P1* lower bound"),
        weights_positive_definite=weights,
        enclosure=enclosure,
        relative_error=None if enclosure is None else enclosure.relative_distance_bounds(symmetric_part(Pq)),
    )


#: Most DARE solutions :func:`design_riccati` remembers (certify and the paper's claims ask for the same one).
RICCATI_CACHE_SIZE = 64
_SOLUTIONS = Memo(RICCATI_CACHE_SIZE)


def design_riccati(design: Design) -> RiccatiSolution:
    """:func:`solve_riccati` on a DARE design's ``A``, ``B``, ``Q1``, ``R1`` as written.

    Remembered by the exact values (the last :data:`RICCATI_CACHE_SIZE` designs), so a
    caller that needs the enclosure of ``P*`` (``sol.enclosure``) again pays nothing.

    Raises
    ------
    ValueError
        If the design's gain is not from (d7)-(d8).
    """
    if design.dare is None:
        raise ValueError("design.dare is None; expected a DARE design (Q, R given)")
    values = design_values(design)
    Q, R = values.Q, values.R
    assert Q is not None and R is not None, "a DARE design's exact values hold its weights"
    key = tuple(X.str() for X in (values.A, values.B, Q, R))
    return _SOLUTIONS.get(key, lambda: solve_riccati(values.A, values.B, Q, R))


def _relative(q: Fraction | None) -> float:
    return math.inf if q is None else _float_up(q)


def dare_verdict(sol: RiccatiSolution) -> Verdict:
    """The ``dare`` check of ``certify``.

    ``proved``: ``Q1, R1 > 0`` exactly; the exact stabilizing solution ``P*`` enclosed
    (:class:`RiccatiBracket`, which also proves it stabilizing) with ``P* > 0`` on the
    enclosure's lower end; scipy's ``P`` (the design's ``K`` comes from it) proved within
    :data:`DARE_RELATIVE_TOLERANCE` of ``P*``; and the design's ``A - B K`` certified Schur.
    ``refuted``: the design's closed loop is rigorously not Schur. ``inconclusive``:
    anything else, with why (no enclosure; scipy's ``P`` farther from ``P*`` than the
    tolerance, or not proved near it; the degenerate answer with spectral radius 1 that
    scipy gives for ``Q = 0``).
    """
    cl = sol.closed_loop
    enc = sol.enclosure
    problems = []
    # scipy's P's proved relative distance from P*: there when P* is enclosed
    lo, hi = sol.relative_error if sol.relative_error is not None else (None, None)
    if not sol.weights_positive_definite:
        problems.append("Q1 or R1 is not symmetric positive definite, as (d7)-(d8) assume")
    elif enc is None:
        problems.append("the exact DARE solution could not be enclosed around scipy's P (refined by Newton steps)")
    else:
        if not sol.p_positive_definite:
            problems.append("P1* > 0 could not be proved on the enclosure's lower end")
        if not sol.residual_ok:
            problems.append(f"scipy's P1 is {_relative(lo):.3g} to {_relative(hi):.3g} (relative, proved) from the exact "
                            f"solution, not within {DARE_RELATIVE_TOLERANCE:g}: the design's K is not the gain (d7) of P1*")
    if not cl.certified and not cl.refuted:
        problems.append(
            f"the closed loop A - BK has spectral radius in [{cl.radius_lower:.6g}, {cl.radius_upper:.6g}], "
            "not certified below 1 (a degenerate solution: a zero residual alone proves nothing)"
        )
    if cl.refuted:
        status = Status.REFUTED
        summary = f"The DARE gain K does not stabilize A - BK: spectral radius >= {cl.radius_lower:.6g}."
    elif problems:
        status = Status.INCONCLUSIVE
        summary = "The DARE design could not be certified: " + "; ".join(problems) + "."
    else:
        status = Status.PROVED
        summary = (
            f"The exact P1* is enclosed, with scipy's P1 within {_relative(hi):.2g} of it (relative, "
            f"proved); P1* > 0 and stabilizing, and A - BK Schur (spectral radius <= {cl.radius_upper:.6g}), all certified exactly."
        )
    enclosure = None if enc is None else {
        "t": _float_up(enc.t), "residual_of_centre": enc.residual, "newton_steps": enc.newton_steps,
        "radius_upper": _float_up(enc.radius),
        "scipy_relative_error": [_relative(lo), _relative(hi)],
        "centre": _finite_float(enc.P),
    }
    return Verdict(
        status=status,
        id="dare",
        kind="check",
        summary=summary,
        evidence={
            "K": sol.K,
            "P1": sol.P,
            "P1_enclosure": enclosure,
            "residual_standard": sol.residual,
            "residual_as_printed_d8": sol.residual_as_printed,
            "note_d8": "(d8) is printed with = Q1 on the right; the standard DARE (whose solution K (d7) uses) has -Q1",
            "closed_loop": cl.to_dict(),
            "P1_positive_definite": sol.p_positive_definite,
            "weights_positive_definite": sol.weights_positive_definite,
        },
        cases=1,
        tolerance={"relative_distance_to_exact_P1": DARE_RELATIVE_TOLERANCE, "schur_margin": SCHUR_MARGIN},
    )
