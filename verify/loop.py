"""The resilient loop's size limit, its DC gains from an attack, and steady responses to a sinusoid.

The loop itself, ``z+ = M z + E u`` on ``z = (x - xhat, d)``, is built once, exactly, by
:func:`verify.systems.resilient_loop` (see :mod:`verify.systems` for its equations); the
``compensator`` check (:func:`verify.certify.compensator_verdict`) decides its stability with
the kernel, up to :data:`MAX_EXACT_LOOP_STATES` states (past it, per Laplacian mode, without
the gains), and reports the DC gains of :func:`dc_gain` beside it: decided exactly (infinite exactly when ``z = 1`` is a pole of the
attack-to-output map, a pole that the input reaches and the output sees), their finite
values the rounded norm of the exact matrix ``C (I - M)^-1 E``. :func:`circle_roots` decides
exactly which eigenvalues of a rational matrix lie on or outside the unit circle, for the
Schur checks whose balls straddle it. :func:`steady_sizes` gives the size of each block of
the steady response ``(zI - M)^-1 E`` to an input ``e^{i omega k}``: exactly at ``omega = 0``,
as balls (flint ``acb``) on the unit circle.

``exact_loop_laplacian`` and ``exact_resilient_loop`` are :func:`verify.systems.loop_laplacian`
and :func:`verify.systems.resilient_loop` under the names that theorems/ imports from here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from flint import acb, acb_mat, arb, ctx, fmpq, fmpq_mat

from sim import Design

from .exact import eye, hstack, submatrix, to_float
from .longrun import Location, Root, minimal_roots
from .systems import loop_laplacian as exact_loop_laplacian
from .systems import resilient_loop as exact_resilient_loop

__all__ = [
    "MAX_EXACT_LOOP_STATES",
    "DcGain",
    "SteadySizes",
    "circle_roots",
    "dc_gain",
    "describe_root",
    "exact_loop_laplacian",
    "exact_resilient_loop",
    "loop_states",
    "steady_sizes",
]

#: Loops with more states than this are not decided whole (the exact eigenvalue enclosure of
#: the kernel would not finish quickly); the ``compensator`` check then decides them per
#: Laplacian mode (:func:`verify.certify.compensator_mode_verdict`), without DC gains.
MAX_EXACT_LOOP_STATES = 60
#: Working precision (bits) of the ball solve of :func:`steady_sizes` on the unit circle.
STEADY_PREC = 256

def circle_roots(M: fmpq_mat, start: fmpq_mat | None = None, C: fmpq_mat | None = None) -> tuple[Root, ...]:
    """The eigenvalues of ``M`` on or outside the unit circle, decided exactly.

    The roots of the exact minimal polynomial of ``M`` (of the part that ``start`` reaches
    and ``C`` sees, when given), located by :func:`verify.longrun.minimal_roots`: a root
    exactly on the circle (``z = 1``, ``z = -1``, a root of a self-reciprocal irreducible
    factor) is :attr:`~verify.longrun.Location.ON`, whatever its distance to 1 in floats.

    Parameters
    ----------
    M : fmpq_mat
        A square exact matrix.
    start, C : fmpq_mat, optional
        Initial columns and output (default: the identity, i.e. the whole of ``M``).

    Returns
    -------
    tuple of Root
        The roots located ``ON`` or ``OUTSIDE`` (empty when every root is inside, or undecided).
    """
    n = M.nrows()
    roots, _ = minimal_roots(M, eye(n) if start is None else start, eye(n) if C is None else C)
    return tuple(r for r in roots if r.location in (Location.ON, Location.OUTSIDE))


def describe_root(root: Root) -> str:
    """``z = -1 (on the unit circle, x1)``, in words."""
    z = root.value
    value = f"{z.real:.6g}" if z.imag == 0 else f"{z.real:.6g}{z.imag:+.6g}j"
    where = "on the unit circle" if root.location is Location.ON else "outside the unit circle"
    return f"z = {value} ({where}, multiplicity {root.multiplicity} in the minimal polynomial)"


def loop_states(design: Design, agents: int) -> int:
    """Dimension ``N (n + m)`` of the resilient loop of ``agents`` agents."""
    return agents * (design.model.n + design.model.m)


@dataclass(frozen=True)
class DcGain:
    """The DC gain ``C (I - M)^-1 E`` of ``z+ = M z + E u``, ``y = C z``, decided exactly.

    Attributes
    ----------
    pole : bool
        ``z = 1`` is a pole of ``C (zI - M)^-1 E`` (decided exactly): the DC gain is infinite.
    value : float
        Largest singular value of the exact DC gain matrix, rounded (``inf`` at a pole, or
        when the finite gain exceeds the float range).
    detail : str
        How it was decided, in one phrase.
    """

    pole: bool
    value: float
    detail: str

    def to_json(self) -> float | str:
        """The value for a Verdict's evidence: the float, or ``"infinite (pole at z = 1)"``."""
        if self.pole:
            return "infinite (pole at z = 1)"
        return self.value if math.isfinite(self.value) else "finite, beyond the float range"


def _pivots(R: fmpq_mat, rank: int) -> list[int]:
    """The pivot columns of a reduced row echelon form of the given rank."""
    pivots: list[int] = []
    j = 0
    for i in range(rank):
        while R[i, j] == 0:
            j += 1
        pivots.append(j)
        j += 1
    return pivots


def _kernel(X: fmpq_mat) -> fmpq_mat:
    """A basis (as columns) of the null space of ``X``, exactly (from its rref)."""
    R, rank = X.rref()
    pivots = _pivots(R, rank)
    free = [j for j in range(X.ncols()) if j not in set(pivots)]
    basis = fmpq_mat(X.ncols(), len(free))
    for k, f in enumerate(free):
        basis[f, k] = 1
        for i, p in enumerate(pivots):
            basis[p, k] = -R[i, f]
    return basis


def _norm2(G: fmpq_mat) -> float:
    """Largest singular value of an exact matrix, from its rounded entries (``inf`` beyond the float range)."""
    try:
        Gf = to_float(G)
    except OverflowError:
        return math.inf
    with np.errstate(all="ignore"):
        norm = float(np.linalg.norm(Gf, 2))
    return norm if math.isfinite(norm) else math.inf


def dc_gain(M: fmpq_mat, E: fmpq_mat, C: fmpq_mat) -> DcGain:
    """The DC gain of ``z+ = M z + E u``, ``y = C z``, decided exactly.

    When ``I - M`` is nonsingular, the exact ``C (I - M)^-1 E``. Otherwise, with
    ``N = M - I`` of index ``k`` (``rank N^k = rank N^(k+1)``), the space splits exactly into
    ``ker N^k + range N^k``; ``E = K a + W b`` on bases of the two, and
    ``C (zI - M)^-1 E = sum_j C N^j K a / (z - 1)^(j+1) + C ((z - 1) I - N)^-1 W b``, whose
    second part is analytic at ``z = 1``. So ``z = 1`` is a pole iff some ``C N^j K a`` is
    nonzero, and otherwise the DC gain is ``-C W T^-1 b`` with ``N W = W T``.

    Parameters
    ----------
    M, E, C : fmpq_mat
        ``s x s``, ``s x p`` and ``q x s`` exact matrices.

    Returns
    -------
    DcGain
        Infinite exactly when ``z = 1`` is a pole that ``E`` reaches and ``C`` sees.
    """
    s = M.nrows()
    try:
        return DcGain(False, _norm2(C * (eye(s) - M).solve(E)), "I - M nonsingular: C (I - M)^-1 E exactly")
    except ZeroDivisionError:
        pass
    N = M - eye(s)
    power, rank = N, N.rank()
    while True:
        following = power * N
        if following.rank() == rank:
            break
        power, rank = following, following.rank()
    K = _kernel(power)
    W = submatrix(power, cols=_pivots(power.rref()[0], rank))  # power's pivot columns span its range
    a_b = hstack([K, W]).solve(E)
    a, b = submatrix(a_b, rows=range(K.ncols())), submatrix(a_b, rows=range(K.ncols(), s))
    chain = K * a
    for _ in range(K.ncols()):
        if any(x != 0 for x in (C * chain).entries()):
            return DcGain(True, math.inf, "z = 1 is a pole of C (zI - M)^-1 E (exact spectral splitting of M - I)")
        chain = N * chain
    if W.ncols() == 0:
        return DcGain(False, 0.0, "the input drives only the modes at z = 1, which the output does not see")
    rows = _pivots(W.transpose().rref()[0], W.ncols())
    T = submatrix(W, rows=rows).solve(submatrix(N * W, rows=rows))
    return DcGain(False, _norm2(-(C * W * T.solve(b))),
                  "M has the eigenvalue 1, which the input does not reach or the output does not see")


@dataclass(frozen=True)
class SteadySizes:
    """The squared sizes ``|G_i|^2`` of the blocks of a steady response ``G = (zI - M)^-1 E``.

    Attributes
    ----------
    exact : tuple of fmpq or None
        Each block's squared Euclidean norm, exactly, at ``z = 1``; None on the rest of the
        unit circle (there only the balls exist).
    balls : tuple of arb
        Enclosures of the same squared norms (at ``z = 1``, of the exact values).
    """

    exact: tuple[fmpq, ...] | None
    balls: tuple[arb, ...]

    def compare(self, i: int, j: int) -> int | None:
        """The sign of ``|G_j|^2 - |G_i|^2``: exact at ``z = 1``; elsewhere from the balls, None where they overlap
        (equality is never concluded from balls)."""
        if self.exact is not None:
            d = self.exact[j] - self.exact[i]
            return (d > 0) - (d < 0)
        a, b = self.balls[i], self.balls[j]
        return 1 if b > a else -1 if b < a else None

    def size(self, i: int) -> float:
        """``|G_i|`` rounded, for the evidence and the summaries (never for a decision)."""
        return math.sqrt(float(self.exact[i])) if self.exact is not None else math.sqrt(max(float(self.balls[i].mid()), 0.0))


def steady_sizes(M: fmpq_mat, E: fmpq_mat, block: int, omega: fmpq) -> SteadySizes:
    """The size of each ``block``-row block of the steady response ``(zI - M)^-1 E``, ``z = e^{i omega}``.

    At ``omega = 0`` (a constant input) the exact solve of ``(I - M) G = E`` and the exact
    squared norms; otherwise a ball solve at :data:`STEADY_PREC` bits of the exact matrices
    with ``z`` enclosed, and the squared moduli as balls.

    Parameters
    ----------
    M, E : fmpq_mat
        ``s x s`` and ``s x p`` exact matrices, ``s`` a multiple of ``block``.
    block : int
        The rows of one block (an agent's states).
    omega : fmpq
        The input's frequency, exactly.

    Raises
    ------
    ZeroDivisionError
        When ``zI - M`` is singular (exactly, at ``z = 1``) or the ball solve cannot certify
        it nonsingular.
    """
    s = M.nrows()
    blocks = range(s // block)
    if omega == 0:
        G = (eye(s) - M).solve(E)
        exact = tuple(sum((G[r, c] ** 2 for r in range(b * block, (b + 1) * block) for c in range(G.ncols())), fmpq(0))
                      for b in blocks)
        with ctx.workprec(STEADY_PREC):
            return SteadySizes(exact, tuple(arb(q) for q in exact))
    with ctx.workprec(STEADY_PREC):
        z = acb(0, arb(omega)).exp()
        shifted = acb_mat(eye(s)) * z - acb_mat(M)
        response = shifted.solve(acb_mat(E))
        balls = tuple(_squared_norm(response, range(b * block, (b + 1) * block)) for b in blocks)
    return SteadySizes(None, balls)


def _squared_norm(G: acb_mat, rows: range) -> arb:
    """The squared Frobenius norm of ``G``'s ``rows``, as a ball."""
    total = arb(0)
    for r in rows:
        for c in range(G.ncols()):
            total += abs(G[r, c]) ** 2
    return total
