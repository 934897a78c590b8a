"""Rigorous enclosures of the nonzero eigenvalues of the normalized Laplacian.

``Lhat`` is block triangular along the strongly connected components of the graph
(ordered by the condensation), so its spectrum is the union of the spectra of its
diagonal blocks ``Lhat[S, S]``. A one-agent block is the exact rational
``h_i / (1 + h_i)``. The root block (the only source component under Assumption 1)
carries the eigenvalue 0: since ``Lhat_RR 1 = 0``, the exact similarity
``T = [1 | e_2 .. e_r]`` deflates it to ``Lhat_RR[1:, 1:] - 1 Lhat_RR[0, 1:]``, whose
eigenvalues are the other eigenvalues of the block. Every other block is enclosed by
rigorous balls (:func:`verify.kernel.eigenvalue_enclosures`) on its exact rational
entries (weights as written: a decimal weight is the rational it spells, kept by
:attr:`sim.Digraph.exact_weights`; any other weight is the binary value of its float); a block larger than
:data:`MAX_BALL_BLOCK` agents by one box over its Gershgorin discs. The zero eigenvalue is proved simple when no enclosure of a
remaining eigenvalue contains 0.

:func:`nonzero_eigenvalues` gives the same eigenvalues as floats, for floating-point uses:
the zero is removed by the exact deflation, never by a threshold.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from flint import fmpq_mat

from sim import Digraph

from .exact import to_float
from .kernel import ball_endpoints, eigenvalue_enclosures, to_fmpq

#: Blocks larger than this are enclosed by scaled Gershgorin discs instead of balls.
MAX_BALL_BLOCK = 60


@dataclass(frozen=True)
class Mode:
    """A rational box ``[re_lo, re_hi] x [im_lo, im_hi]`` holding ``count`` eigenvalues.

    ``exact`` is set when the eigenvalue is known exactly (a one-agent block).
    """

    re_lo: Fraction
    re_hi: Fraction
    im_lo: Fraction
    im_hi: Fraction
    count: int
    exact: Fraction | None
    agents: tuple[int, ...]

    @property
    def center(self) -> complex:
        """The box centre as a complex float."""
        return complex(float((self.re_lo + self.re_hi) / 2), float((self.im_lo + self.im_hi) / 2))

    @property
    def half_width(self) -> float:
        """Largest half-side of the box."""
        return float(max(self.re_hi - self.re_lo, self.im_hi - self.im_lo) / 2)

    def contains_zero(self) -> bool:
        """Whether 0 lies in the box."""
        return self.re_lo <= 0 <= self.re_hi and self.im_lo <= 0 <= self.im_hi

    def vertices(self) -> list[tuple[Fraction, Fraction]]:
        """Corners of the box as exact (re, im) pairs (one point for an exact value)."""
        if self.exact is not None:
            return [(self.exact, Fraction(0))]
        res = sorted({self.re_lo, self.re_hi})
        ims = sorted({self.im_lo, self.im_hi})
        return [(r, i) for r in res for i in ims]


@dataclass(frozen=True)
class LaplacianModes:
    """Enclosures of the N - 1 eigenvalues of ``Lhat`` other than the simple zero.

    Attributes
    ----------
    modes : tuple of Mode
        Boxes holding, together, every eigenvalue but one zero (with multiplicity).
    zero_simple : bool
        Proved: 0 is a simple eigenvalue (no box contains 0). Requires a spanning tree.
    method : str
        How the blocks were enclosed.
    blocks : int
        Number of strongly connected components.
    """

    modes: tuple[Mode, ...]
    zero_simple: bool
    method: str
    blocks: int

    @property
    def count(self) -> int:
        """Eigenvalues enclosed (N - 1 when the graph has a spanning tree)."""
        return sum(m.count for m in self.modes)


def exact_rows(graph: Digraph, agents: np.ndarray) -> list[dict[int, Fraction]]:
    """Rows of ``Lhat[S, S]`` for the agents ``S``, exactly and sparsely.

    Row ``k`` maps a position in ``S`` to the entry; weights are as written
    (:meth:`sim.Digraph.exact_weight`: decimals as the rationals they spell, other weights
    as the binary values of their floats), in-degrees count every in-neighbour (also
    those outside ``S``).
    """
    adj = graph.adjacency
    exact = graph.exact_weights or {}
    index = {int(a): k for k, a in enumerate(agents)}
    rows = []
    for k, a in enumerate(agents):
        start, end = adj.indptr[a], adj.indptr[a + 1]
        weights = [(int(j), exact.get((int(a), int(j))) or Fraction(float(w)))
                   for j, w in zip(adj.indices[start:end], adj.data[start:end])]
        scale = 1 + sum((w for _, w in weights), Fraction(0))
        row = {k: (scale - 1) / scale}
        for j, w in weights:
            if j in index:
                row[index[j]] = row.get(index[j], Fraction(0)) - w / scale
        rows.append(row)
    return rows


def exact_normalized_laplacian(graph: Digraph) -> fmpq_mat:
    """The whole ``Lhat`` exactly (weights as written, see :func:`exact_rows`)."""
    return _dense(exact_rows(graph, np.arange(graph.n)))


def _dense(rows: list[dict[int, Fraction]]) -> fmpq_mat:
    out = fmpq_mat(len(rows), len(rows))
    for i, row in enumerate(rows):
        for j, x in row.items():
            out[i, j] = to_fmpq(x)
    return out


def deflated(block: fmpq_mat) -> fmpq_mat:
    """``Ltilde = L[1:, 1:] - 1 L[0, 1:]`` for a square ``L`` with ``L 1 = 0``, exactly.

    With ``T = [1 | e_2 .. e_r]``, ``T^-1 L T = [[0, l^T], [0, Ltilde]]``: the eigenvalues of
    ``Ltilde`` are those of ``L`` with one zero removed.
    """
    r = block.nrows()
    return fmpq_mat([[block[i, j] - block[0, j] for j in range(1, r)] for i in range(1, r)])


def _scaled_gershgorin(rows: list[dict[int, Fraction]], agents: tuple[int, ...], root: bool) -> list[Mode]:
    """One box over the Gershgorin discs of ``D^-1 Lhat[S, S] D`` with ``D = diag(v)``.

    For a non-root block, ``Lhat[S, S]`` is a nonsingular M-matrix, so some ``v > 0`` has
    ``Lhat[S, S] v > 0``; ``v`` is proposed in floats (``Lhat[S, S]^-1 1``) and the sign
    condition checked exactly. Then every disc, centre ``l_ii`` and radius
    ``l_ii - (Lhat v)_i / v_i``, keeps away from 0. For the root block, or if the check
    fails, ``v = 1`` gives the plain discs, which touch 0.
    """
    size = len(rows)
    v = [Fraction(1)] * size
    if not root:
        data = [(float(x), i, j) for i, row in enumerate(rows) for j, x in row.items()]
        mat = sp.csc_matrix(([d[0] for d in data], ([d[1] for d in data], [d[2] for d in data])), shape=(size, size))
        proposal = spla.spsolve(mat, np.ones(size))
        if np.all(np.isfinite(proposal)) and np.all(proposal > 0):
            v = [Fraction(float(x)).limit_denominator(2**40) for x in proposal]
    lo = hi = im = None
    for i, row in enumerate(rows):
        centre = row[i]
        radius = sum((-x * v[j] for j, x in row.items() if j != i), Fraction(0)) / v[i]
        lo = centre - radius if lo is None else min(lo, centre - radius)
        hi = centre + radius if hi is None else max(hi, centre + radius)
        im = radius if im is None else max(im, radius)
    return [Mode(lo, hi, -im, im, size - (1 if root else 0), None, agents)]


def _ball_modes(block: fmpq_mat, agents: tuple[int, ...]) -> tuple[list[Mode], str]:
    enc = eigenvalue_enclosures(block)
    boxes: Counter[tuple[Fraction, ...]] = Counter()
    for e in enc.eigenvalues:
        re_lo, re_hi = ball_endpoints(e.real)
        im_lo, im_hi = ball_endpoints(e.imag)
        boxes[(re_lo, re_hi, im_lo, im_hi)] += 1
    return [Mode(*box, count, None, agents) for box, count in boxes.items()], enc.method


def _blocks(graph: Digraph) -> Iterator[tuple[tuple[int, ...], list[dict[int, Fraction]], bool]]:
    """``(agents, exact rows, is_root)`` of every strongly connected component, the root's
    one-agent block (the zero eigenvalue alone) left out."""
    count, labels = graph.components
    root = graph.source_components[0]
    for comp in range(count):
        agents = np.flatnonzero(labels == comp)
        if agents.size == 1 and comp == root:
            continue  # the zero eigenvalue
        yield tuple(int(a) for a in agents), exact_rows(graph, agents), comp == root


def laplacian_modes(graph: Digraph) -> LaplacianModes:
    """Enclose every eigenvalue of ``Lhat`` except one zero (see the module docstring).

    Parameters
    ----------
    graph : Digraph
        A graph with a spanning tree (Assumption 1).
    """
    graph.require_spanning_tree()
    exact_values: Counter[Fraction] = Counter()
    exact_agents: dict[Fraction, list[int]] = {}
    modes: list[Mode] = []
    methods = set()
    for who, rows, root in _blocks(graph):
        if len(who) == 1:
            value = rows[0][0]
            exact_values[value] += 1
            exact_agents.setdefault(value, []).append(who[0])
            methods.add("exact one-agent blocks")
            continue
        if len(rows) <= MAX_BALL_BLOCK:
            block = _dense(rows)
            found, method = _ball_modes(deflated(block) if root else block, who)
        else:
            found, method = _scaled_gershgorin(rows, who, root), "scaled Gershgorin discs"
        methods.add(method)
        modes.extend(found)
    for value, k in sorted(exact_values.items()):
        modes.append(Mode(value, value, Fraction(0), Fraction(0), k, value, tuple(exact_agents[value])))
    zero_simple = not any(m.contains_zero() for m in modes)
    return LaplacianModes(tuple(modes), zero_simple, " + ".join(sorted(methods)) or "none (one agent)",
                          graph.components[0])


def nonzero_eigenvalues(graph: Digraph) -> np.ndarray:
    """The ``N - 1`` eigenvalues of ``Lhat`` other than its simple zero, as complex floats.

    Which eigenvalue is the zero is decided exactly, never by a threshold on a float: it is
    the root block's, removed by the exact deflation of the module docstring. The others
    are, block by block, the exact value of a one-agent block, the midpoints of the rigorous
    balls of :func:`verify.kernel.eigenvalue_enclosures` on the block's exact entries, or,
    for a block of more than :data:`MAX_BALL_BLOCK` agents, floating-point eigenvalues of
    its exact entries. These are estimates for floating-point uses (printed values,
    numerical scans); :func:`laplacian_modes` encloses the same eigenvalues rigorously.

    Parameters
    ----------
    graph : Digraph
        A graph with a spanning tree (Assumption 1).

    Returns
    -------
    numpy.ndarray
        ``N - 1`` complex values, counted with multiplicity, block by block.
    """
    graph.require_spanning_tree()
    values: list[complex] = []
    for who, rows, root in _blocks(graph):
        if len(who) == 1:
            values.append(complex(rows[0][0]))
            continue
        block = _dense(rows)
        block = deflated(block) if root else block
        if len(rows) <= MAX_BALL_BLOCK:
            values += [complex(e) for e in eigenvalue_enclosures(block).eigenvalues]
        else:
            values += list(np.linalg.eigvals(to_float(block)))
    return np.array(values, dtype=complex)
