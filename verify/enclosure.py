"""Rigorous spectral enclosures of large strongly connected blocks of ``Lhat``.

``Lhat = I - T`` with ``T = (I + H)^-1 (I + A_adj)`` nonnegative and row-stochastic. For the
agents ``S`` of one strongly connected block, enclosures of the spectrum of
``Lhat[S, S]`` that cost ``O(nnz)``, all decided on the block's exact rational entries
(weights as written) or in floats with stated a priori error bounds:

* uniform blocks (:func:`uniform_block`): every edge into ``S`` has the same weight ``w``,
  every agent of ``S`` the same in-degree ``d`` (edges from anywhere), and the edges inside
  ``S`` form a directed cycle (each agent one in-neighbour in ``S``) or a complete graph.
  Then ``Lhat[S, S] = beta (d I - W)`` with ``beta = w / (1 + d w)`` and ``W`` the 0/1 matrix
  of a cyclic permutation or ``J - I``: the eigenvalues are ``beta (d - exp(2 pi i j / m))``
  (``j = 0 .. m - 1``) for the cycle and ``beta (d + 1 - m)`` (once), ``beta (d + 1)``
  (``m - 1`` times) for the complete graph, in closed form. Only integer counts and one
  exact weight are compared, never a float threshold.
* Perron discs (:func:`perron_bound`), for a block that receives from outside it (not the
  root block): ``T[S, S]`` is nonnegative with ``rho < 1``. For any ``v > 0`` the
  Collatz-Wielandt bounds ``min_i (T v)_i / v_i <= rho(T[S, S]) <= max_i (T v)_i / v_i``
  hold, and ``rho(T[S, S])`` is an eigenvalue (Perron-Frobenius), so ``1 - rho`` is a real
  eigenvalue of ``Lhat[S, S]`` inside an exact interval. Gershgorin's theorem on
  ``diag(v)^-1 T[S, S] diag(v)`` puts every eigenvalue ``mu`` of ``T[S, S]`` in a disc of
  centre ``T_ii`` and radius ``rho_i - T_ii`` (``rho_i = (T v)_i / v_i <= r``), and these
  discs are nested in ``|mu - t| <= r - t`` for ``t = min_i T_ii``; so every eigenvalue of
  ``Lhat[S, S]`` lies in the disc ``|lambda - (1 - t)| <= r - t``; a second scaling cuts
  the disc at ``Re lambda <= re_max``. The scalings are float proposals (power iteration
  towards Perron vectors), taken as the binary values of their floats; the ratios are
  exact rationals.
* exclusion (:meth:`BlockMatrix.excludes`): a box proved free of eigenvalues of
  ``Lhat[S, S]`` by a scaled diagonal dominance of ``Lhat[S, S] - z I`` for every ``z`` in
  it, checked in floats with a priori rounding bounds;
* arc boxes (:func:`circle_box`): exact rational boxes that enclose an arc of a circle
  ``z0 + R exp(i pi q)``, from arb's rigorous sines and cosines, for cutting a circle of
  eigenvalues or the boundary of a disc into pieces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import scipy.sparse as sp
from flint import arb, ctx, fmpq

from sim import Digraph

from .kernel import ball_endpoints

#: Power iterations at most when proposing the Perron vector of a block (each costs ``O(nnz)``).
MAX_PERRON_ITERATIONS = 5000
#: Stop the iteration once the Collatz-Wielandt ratios agree to this relative spread.
PERRON_SPREAD = 1e-14


@dataclass(frozen=True)
class Box:
    """The exact rational box ``[re_lo, re_hi] x [im_lo, im_hi]``."""

    re_lo: Fraction
    re_hi: Fraction
    im_lo: Fraction
    im_hi: Fraction


_U = 2.0**-53  # unit roundoff of IEEE double, round to nearest
_TINY = 2.0**-500  # products of floats above this neither underflow nor lose relative accuracy


def _down(q: Fraction) -> float:
    """The largest float ``<= q``."""
    f = float(q)
    return f if Fraction(f) <= q else math.nextafter(f, -math.inf)


def _up(q: Fraction) -> float:
    """The smallest float ``>= q``."""
    f = float(q)
    return f if Fraction(f) >= q else math.nextafter(f, math.inf)


@dataclass(frozen=True, eq=False)
class BlockMatrix:
    """``Lhat[S, S]`` in floats, for proving boxes free of eigenvalues (:meth:`excludes`).

    Attributes
    ----------
    diagonal : numpy.ndarray
        ``float(Lhat_ii)``, each the correctly rounded value of the exact rational.
    off : scipy.sparse.csr_matrix
        ``float(-Lhat_ij) >= 0`` for ``i != j``, correctly rounded likewise.
    """

    diagonal: np.ndarray
    off: sp.csr_matrix

    def excludes(self, box: Box, iterations: int = 60) -> bool:
        """Proved: no eigenvalue of ``Lhat[S, S]`` lies in the box.

        For ``z`` in the box, ``|Lhat_ii - z| >= delta_i``, the distance from ``Lhat_ii`` to
        the box, rounded down. If some ``x > 0`` has
        ``delta_i x_i > sum_j |Lhat_ij| x_j`` for every ``i``, then
        ``diag(x)^-1 (Lhat[S, S] - z I) diag(x)`` is strictly diagonally dominant, hence
        nonsingular, for every such ``z`` (Varga, Gersgorin and His Circles, Sec. 4.1: the
        box misses the minimal Gershgorin set). ``x`` is a float proposal (power iteration
        on ``diag(delta)^-1 |N| + I``); the inequality is checked in floats with a priori
        bounds: the stored entries are within a relative ``u = 2^-53`` of the exact ones, a
        computed ``k``-term nonnegative dot product ``s`` has exact value at most
        ``s / (1 - gamma_k)`` (Higham, Accuracy and Stability, Thm. 3.1; any summation
        order), every product is kept above underflow, and each comparison absorbs its
        last roundings with a factor of ``1 + 2^-50``. The distances are rounded down.
        """
        ell = self.diagonal
        ell_up, ell_down = np.nextafter(ell, np.inf), np.nextafter(ell, -np.inf)  # bracket the exact Lhat_ii
        shrink = 1 - 2.0**-50
        a, b = _down(box.re_lo), _up(box.re_hi)
        dx = np.maximum(0.0, np.maximum((a - ell_up) * shrink, (ell_down - b) * shrink))
        dy = _down(box.im_lo) if box.im_lo > 0 else (-_up(box.im_hi) if box.im_hi < 0 else 0.0)
        gap = np.maximum(dx, dy)
        # sqrt(dx^2 + dy^2), each of its four roundings absorbed by `shrink`; where the
        # larger gap is below 2^-400 a square could underflow, and the larger gap is used
        hyp = np.sqrt(dx * dx + dy * dy) * shrink
        delta = np.where(gap >= 2.0**-400, np.maximum(hyp, gap), gap)
        if not np.all(delta > 0):
            return False
        scaled = sp.diags(1 / delta) @ self.off
        x = np.ones(ell.size)
        for _ in range(iterations):
            x = scaled @ x + x
            x /= np.max(x)
        if not (np.all(np.isfinite(x)) and np.min(x) >= _TINY):
            return False
        sums = self.off @ x
        counts = np.diff(self.off.indptr)
        factor = 1 + (counts + 2) * 2.0**-51  # exact floats; fl(sums * factor) >= exact sum
        rhs = (sums * factor) * (1 + 2.0**-51)
        return bool(np.all(delta * x > rhs))


@dataclass(frozen=True)
class Disc:
    """The closed disc ``|z - centre| <= radius`` with a real centre, cut to ``Re z <= re_max``.

    ``re_max`` is None for the whole disc, else strictly between its leftmost and
    rightmost points.
    """

    centre: Fraction
    radius: Fraction
    re_max: Fraction | None = None
    block: BlockMatrix | None = field(default=None, compare=False, repr=False)

    def meets(self, box: Box) -> bool:
        """Whether the box meets the (cut) disc, decided exactly."""
        if self.re_max is not None and box.re_lo > self.re_max:
            return False
        dx = max(box.re_lo - self.centre, Fraction(0), self.centre - box.re_hi)
        dy = max(box.im_lo, Fraction(0), -box.im_hi)
        return dx * dx + dy * dy <= self.radius**2

    @property
    def cut_height(self) -> Fraction:
        """A rational ``>= sqrt(radius^2 - (re_max - centre)^2)``, the half-height of the cut."""
        if self.re_max is None:
            return Fraction(0)
        square = self.radius**2 - (self.re_max - self.centre) ** 2
        p, q = square.numerator, square.denominator
        return Fraction(math.isqrt(p * q) + 1, q)


@dataclass(frozen=True)
class CircleArc:
    """The simple eigenvalues ``centre - radius exp(2 pi i j / size)``, ``first <= j <= last``.

    ``centre`` and ``radius`` are exact; the eigenvalues are the algebraic numbers of a
    uniform cycle block (:class:`UniformBlock`), ``last - first + 1`` of them.
    """

    centre: Fraction
    radius: Fraction
    size: int
    first: int
    last: int

    @property
    def count(self) -> int:
        """Number of eigenvalues on the arc."""
        return self.last - self.first + 1

    def angle(self, j: int) -> Fraction:
        """``q`` with ``centre - radius exp(2 pi i j / size) = centre + radius exp(i pi q)``."""
        return 1 + Fraction(2 * j, self.size)

    def box(self, prec: int = 53) -> Box:
        """An exact box holding every eigenvalue of the arc (and the arc between them)."""
        return circle_box(self.centre, self.radius, self.angle(self.first), self.angle(self.last), prec)

    def halves(self) -> tuple[CircleArc, CircleArc]:
        """The arc cut in two at its middle index (``count >= 2``)."""
        mid = (self.first + self.last) // 2
        return (CircleArc(self.centre, self.radius, self.size, self.first, mid),
                CircleArc(self.centre, self.radius, self.size, mid + 1, self.last))

    def canonical(self) -> tuple[CircleArc, ...]:
        """Arcs with indices in ``[0, size / 2]`` holding these eigenvalues or their conjugates.

        ``j`` and ``size - j`` give conjugate eigenvalues; for a real matrix ``A - s B K``
        the spectral radius at ``conj(s)`` is the one at ``s``, so either may be checked.
        """
        half = self.size // 2
        pieces = []
        if self.first <= half:
            pieces.append((self.first, min(self.last, half)))
        if self.last > half:
            pieces.append((self.size - self.last, self.size - max(self.first, half + 1)))
        if len(pieces) == 2 and pieces[1][0] <= pieces[0][1] + 1 and pieces[0][0] <= pieces[1][1] + 1:
            pieces = [(min(pieces[0][0], pieces[1][0]), max(pieces[0][1], pieces[1][1]))]
        return tuple(CircleArc(self.centre, self.radius, self.size, a, b) for a, b in pieces)


def _fraction(x: fmpq) -> Fraction:
    return Fraction(int(x.p), int(x.q))


def circle_box(centre: Fraction, radius: Fraction, q_lo: Fraction, q_hi: Fraction, prec: int = 53) -> Box:
    """An exact box holding the arc ``centre + radius exp(i pi q)``, ``q_lo <= q <= q_hi``.

    ``cos(pi q)`` is monotone between consecutive integers ``q`` and ``sin(pi q)`` between
    consecutive half-integers, so the extremes over the arc are at its ends or at the
    integers (half-integers) inside it, where they are exactly -1 or 1. The ends are
    enclosed by arb at ``prec`` bits and rounded outward to rationals.

    Parameters
    ----------
    centre, radius : Fraction
        Real centre and radius ``>= 0`` of the circle.
    q_lo, q_hi : Fraction
        The arc's angles, in units of ``pi``, ``q_lo <= q_hi``.
    prec : int
        Working precision of the end values.
    """
    with ctx.workprec(prec):
        ends = [tuple(ball_endpoints(x) for x in arb.sin_cos_pi_fmpq(fmpq(q.numerator, q.denominator)))
                for q in {q_lo, q_hi}]  # ((sin_lo, sin_hi), (cos_lo, cos_hi)) at each end
    sin_lo, sin_hi = min(s[0] for s, _ in ends), max(s[1] for s, _ in ends)
    cos_lo, cos_hi = min(c[0] for _, c in ends), max(c[1] for _, c in ends)
    for k in range(math.floor(q_lo), math.floor(q_hi) + 1):  # integers in [q_lo, q_hi]
        if q_lo <= k <= q_hi:
            cos_lo, cos_hi = (min(cos_lo, Fraction(-1)), cos_hi) if k % 2 else (cos_lo, max(cos_hi, Fraction(1)))
        half = k + Fraction(1, 2)
        if q_lo <= half <= q_hi:
            sin_lo, sin_hi = (min(sin_lo, Fraction(-1)), sin_hi) if k % 2 else (sin_lo, max(sin_hi, Fraction(1)))
    cos_lo, cos_hi = max(cos_lo, Fraction(-1)), min(cos_hi, Fraction(1))
    sin_lo, sin_hi = max(sin_lo, Fraction(-1)), min(sin_hi, Fraction(1))
    return Box(centre + radius * cos_lo, centre + radius * cos_hi, radius * sin_lo, radius * sin_hi)


@dataclass(frozen=True)
class UniformBlock:
    """A block with ``Lhat[S, S] = beta (d I - W)`` (see the module docstring).

    Attributes
    ----------
    kind : str
        ``"cycle"`` (``W`` a cyclic permutation) or ``"complete"`` (``W = J - I``).
    size : int
        Agents ``m`` in the block.
    weight : Fraction
        The common weight ``w`` of every edge into the block.
    in_degree : int
        The common number ``d`` of in-neighbours (inside and outside the block).
    """

    kind: str
    size: int
    weight: Fraction
    in_degree: int

    @property
    def beta(self) -> Fraction:
        """``w / (1 + d w)``."""
        return self.weight / (1 + self.in_degree * self.weight)

    def arc(self, first: int, last: int) -> CircleArc:
        """The cycle's eigenvalues ``beta (d - exp(2 pi i j / m))`` for ``first <= j <= last``."""
        return CircleArc(self.beta * self.in_degree, self.beta, self.size, first, last)


def uniform_block(graph: Digraph, agents: np.ndarray) -> UniformBlock | None:
    """Recognise a uniform cycle or complete block exactly (see the module docstring).

    Parameters
    ----------
    graph : Digraph
        The graph.
    agents : numpy.ndarray
        The 0-based agents of one strongly connected component, at least 3 of them.

    Returns
    -------
    UniformBlock or None
        None when the block is not uniform.
    """
    m = agents.size
    rows = graph.adjacency[agents]
    degrees = np.diff(rows.indptr)
    if rows.nnz == 0 or not rows.data[0] > 0 or np.any(degrees != degrees[0]) or np.any(rows.data != rows.data[0]):
        return None
    inside = np.zeros(graph.n, dtype=bool)
    inside[agents] = True
    internal = np.add.reduceat(inside[rows.indices].astype(np.int64), rows.indptr[:-1])
    if np.any(internal != internal[0]) or internal[0] not in (1, m - 1):
        return None
    weight = Fraction(float(rows.data[0]))
    if graph.exact_weights:
        members = {int(a) for a in agents}
        written = {q for (i, _), q in graph.exact_weights.items() if i in members}
        count = sum(1 for (i, _) in graph.exact_weights if i in members)
        if written:  # some weights were written as decimals: all must be, and agree
            if len(written) > 1 or count != rows.nnz:
                return None
            weight = written.pop()
    return UniformBlock("cycle" if internal[0] == 1 else "complete", m, weight, int(degrees[0]))


@dataclass(frozen=True)
class PerronBound:
    """Exact Collatz-Wielandt bounds on ``rho(T[S, S])`` for a non-root block.

    Attributes
    ----------
    low, high : Fraction
        ``low <= rho(T[S, S]) <= high``; ``1 - rho`` is an eigenvalue of ``Lhat[S, S]``.
    diagonal_min : Fraction
        ``t = min_i T_ii = min_i 1 / (1 + h_i)``.
    re_max : Fraction
        ``Re lambda <= re_max`` for every eigenvalue (see :func:`perron_bound`).
    box : Box
        A box holding every eigenvalue: the bounding box of the Perron-scaled Gershgorin
        discs of ``Lhat[S, S]``, cut at ``re_max``.
    iterations : int
        Power iterations spent on the two proposals.
    block : BlockMatrix or None
        The block in floats for exclusion tests (None if an entry is too small for them).
    """

    low: Fraction
    high: Fraction
    diagonal_min: Fraction
    re_max: Fraction
    box: Box
    iterations: int
    block: BlockMatrix | None = field(default=None, compare=False, repr=False)

    @property
    def disc(self) -> Disc:
        """``|lambda - (1 - t)| <= high - t`` and ``Re lambda <= re_max``: every eigenvalue of
        ``Lhat[S, S]`` is in it."""
        centre, radius = 1 - self.diagonal_min, self.high - self.diagonal_min
        cut = self.re_max if centre - radius < self.re_max < centre + radius else None
        return Disc(centre, radius, cut, self.block)

    @property
    def perron_box(self) -> Box:
        """The real interval ``[1 - high, 1 - low]`` holding the eigenvalue ``1 - rho``."""
        return Box(1 - self.high, 1 - self.low, Fraction(0), Fraction(0))


def _power_proposal(M: sp.csr_matrix) -> tuple[np.ndarray, int] | None:
    """A float ``v > 0`` near the Perron vector of a primitive nonnegative ``M``: power
    iteration, the iterate whose Collatz-Wielandt ratios ``(M v)_i / v_i`` spread least."""
    v, best, best_spread = np.ones(M.shape[0]), None, np.inf
    for k in range(1, MAX_PERRON_ITERATIONS + 1):
        w = M @ v
        if not (np.all(np.isfinite(w)) and np.all(w > 0)):
            break
        ratios = w / v
        spread = float(np.max(ratios) - np.min(ratios))
        if spread < best_spread:
            best, best_spread = (v, k), spread
        if spread <= PERRON_SPREAD * float(np.max(ratios)):
            break
        v = w / np.max(w)
    return best


def perron_bound(rows: list[dict[int, Fraction]]) -> PerronBound | None:
    """Bound the spectrum of a non-root block by two exact Gershgorin scalings.

    ``T[S, S] = I - Lhat[S, S]`` is irreducible with a positive diagonal, hence primitive.

    * ``v`` near its Perron vector: the Collatz-Wielandt ratios ``rho_i = (T v)_i / v_i``
      bound ``rho`` (``min_i rho_i <= rho <= max_i rho_i``) and give the disc of the module
      docstring;
    * ``w`` near the Perron vector of ``N + (1 - D)`` (``N`` the off-diagonal part of
      ``T[S, S]``, ``D`` its diagonal; nonnegative, primitive as its diagonal is positive):
      Gershgorin's discs of ``diag(w)^-1 T[S, S] diag(w)`` have centres ``T_ii`` and radii
      ``(N w)_i / w_i``, so every eigenvalue ``mu`` of ``T[S, S]`` has
      ``Re mu >= min_i (T_ii - (N w)_i / w_i)``, and ``Re lambda = 1 - Re mu`` is bounded
      above. This scaling is the best one for the leftmost Gershgorin point, where the
      Perron scaling gives only ``2 t - rho``.

    Both proposals are floats; every ratio is exact.

    Parameters
    ----------
    rows : list of dict
        The exact rows of ``Lhat[S, S]`` (:func:`verify.spectrum.exact_rows`) of a strongly
        connected block of at least two agents, positions local to the block.

    Returns
    -------
    PerronBound or None
        None when no positive proposal ``v`` was found (a float breakdown).
    """
    size = len(rows)
    entries = [(i, j, float(x)) for i, row in enumerate(rows) for j, x in row.items()]
    ri, ci, xs = (np.array(col) for col in zip(*entries))
    ri, ci = ri.astype(np.int64), ci.astype(np.int64)
    T = sp.csr_matrix((np.where(ri == ci, 1.0, 0.0) - xs, (ri, ci)), shape=(size, size))
    shifted = sp.csr_matrix((np.where(ri == ci, xs, -xs), (ri, ci)), shape=(size, size))  # N + (1 - D)
    off = sp.csr_matrix((np.where(ri == ci, 0.0, -xs), (ri, ci)), shape=(size, size))
    off.eliminate_zeros()
    diagonal = np.zeros(size)
    diagonal[ri[ri == ci]] = xs[ri == ci]
    if off.nnz and float(np.min(off.data)) < _TINY:
        off = None  # entries this small could underflow in the exclusion test: no test
    found, second = _power_proposal(T), _power_proposal(shifted)
    if found is None:
        return None
    v = [Fraction(float(x)) for x in found[0]]
    w = None if second is None else [Fraction(float(x)) for x in second[0]]
    ratios, diag, lefts = [], [], []
    for i, row in enumerate(rows):
        t_ii = 1 - row[i]
        diag.append(t_ii)
        t_row = [(j, -x) for j, x in row.items() if j != i]  # T_ij = -Lhat_ij >= 0
        ratios.append(t_ii + sum((x * v[j] for j, x in t_row), Fraction(0)) / v[i])
        if w is not None:
            lefts.append(t_ii - sum((x * w[j] for j, x in t_row), Fraction(0)) / w[i])
    high = max(ratios)
    re_hi = max(1 - 2 * t + r for t, r in zip(diag, ratios))
    re_max = min(re_hi, 1 - min(lefts)) if lefts else re_hi
    im_hi = max(r - t for t, r in zip(diag, ratios))
    iterations = found[1] + (0 if second is None else second[1])
    block = None if off is None else BlockMatrix(diagonal, off)
    return PerronBound(min(ratios), high, min(diag), re_max, Box(1 - high, re_max, -im_hi, im_hi), iterations, block)
