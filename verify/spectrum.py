"""Rigorous enclosures of the nonzero eigenvalues of the normalized Laplacian.

``Lhat`` is block triangular along the strongly connected components of the graph
(ordered by the condensation), so its spectrum is the union of the spectra of its
diagonal blocks ``Lhat[S, S]``. A one-agent block is the exact rational
``h_i / (1 + h_i)``. The root block (the only source component under Assumption 1)
carries the eigenvalue 0: since ``Lhat_RR 1 = 0``, the exact similarity
``T = [1 | e_2 .. e_r]`` deflates it to ``Lhat_RR[1:, 1:] - 1 Lhat_RR[0, 1:]``, whose
eigenvalues are the other eigenvalues of the block. Every other block of at most
:data:`MAX_BALL_BLOCK` agents is enclosed by rigorous balls
(:func:`verify.kernel.eigenvalue_enclosures`) on its exact rational entries (weights as
written: a decimal weight is the rational it spells, kept by
:attr:`sim.Digraph.exact_weights`; any other weight is the binary value of its float).
A larger block (:mod:`verify.enclosure`) is

* a uniform directed cycle or complete graph: its eigenvalues in closed form, exact
  rationals for the complete graph, arcs of a circle of algebraic numbers for the cycle
  (:class:`verify.enclosure.CircleArc`; the root cycle's ``j = 0`` is the zero);
* any other non-root block: its Perron eigenvalue ``1 - rho(T[S, S])`` in an exact real
  interval and all its eigenvalues in one disc (:class:`verify.enclosure.Disc`), from the
  exact Collatz-Wielandt ratios of a float Perron vector;
* any other root block: one box over its Gershgorin discs, which reaches 0 (not decided).

A :class:`Mode` is a rational box holding ``count`` eigenvalues; a disc or an arc rides
along in :attr:`Mode.shape` for the checks that can use it (:func:`verify.modes.mode_schur`).
The zero eigenvalue is proved simple when no box of a remaining eigenvalue contains 0.

:func:`nonzero_eigenvalues` gives the same eigenvalues as floats, for floating-point uses:
the zero is removed by the exact deflation, never by a threshold.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq_mat

from sim import Digraph

from .enclosure import CircleArc, Disc, UniformBlock, perron_bound, uniform_block
from .exact import to_float
from .kernel import ball_endpoints, eigenvalue_enclosures, to_fmpq
from .memo import Memo, array_key

#: Blocks larger than this are enclosed by the methods of :mod:`verify.enclosure` instead of balls.
MAX_BALL_BLOCK = 60


@dataclass(frozen=True)
class Mode:
    """A rational box ``[re_lo, re_hi] x [im_lo, im_hi]`` holding ``count`` eigenvalues.

    ``exact`` is set when the eigenvalue is known exactly (a one-agent block, a uniform
    complete block). ``shape``, when set, is a tighter enclosure inside the box: a
    :class:`~verify.enclosure.Disc` holding the ``count`` eigenvalues, or the
    :class:`~verify.enclosure.CircleArc` that they are.
    """

    re_lo: Fraction
    re_hi: Fraction
    im_lo: Fraction
    im_hi: Fraction
    count: int
    exact: Fraction | None
    agents: tuple[int, ...]
    shape: Disc | CircleArc | None = None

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
    notes : tuple of str
        Why an enclosure is coarse (a large root block of no recognised structure).
    """

    modes: tuple[Mode, ...]
    zero_simple: bool
    method: str
    blocks: int
    notes: tuple[str, ...] = ()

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
    index = {int(a): k for k, a in enumerate(agents)}
    rows = []
    for k, a in enumerate(agents):
        weights = _in_weights(graph, int(a))
        scale = 1 + sum((w for _, w in weights), Fraction(0))
        row = {k: (scale - 1) / scale}
        for j, w in weights:
            if j in index:
                row[index[j]] = row.get(index[j], Fraction(0)) - w / scale
        rows.append(row)
    return rows


def _in_weights(graph: Digraph, agent: int) -> list[tuple[int, Fraction]]:
    """The in-neighbours of a 0-based agent and their weights as written (:meth:`sim.Digraph.exact_weight`)."""
    adj, exact = graph.adjacency, graph.exact_weights or {}
    start, end = adj.indptr[agent], adj.indptr[agent + 1]
    return [(int(j), exact.get((agent, int(j))) or Fraction(float(w)))
            for j, w in zip(adj.indices[start:end], adj.data[start:end])]


def exact_normalized_laplacian(graph: Digraph) -> fmpq_mat:
    """The whole ``Lhat`` exactly (weights as written, see :func:`exact_rows`)."""
    return _dense(exact_rows(graph, np.arange(graph.n)))


def exact_laplacian(graph: Digraph) -> fmpq_mat:
    """The plain (unnormalized) Laplacian ``L = D - A`` exactly, ``D`` the weighted in-degrees.

    Weights as written (see :func:`exact_rows`); row ``i`` is ``sum_j a_ij (e_i - e_j)``, so
    ``L 1 = 0``. The normalized ``Lhat = (I + D)^-1 L`` is :func:`exact_normalized_laplacian`.
    """
    rows = []
    for i in range(graph.n):
        row: dict[int, Fraction] = {}
        for j, w in _in_weights(graph, i):
            row[i] = row.get(i, Fraction(0)) + w
            row[j] = row.get(j, Fraction(0)) - w
        rows.append(row)
    return _dense(rows)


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


def _gershgorin_box(rows: list[dict[int, Fraction]], agents: tuple[int, ...], root: bool) -> Mode:
    """One box over the Gershgorin discs of ``Lhat[S, S]``, holding its eigenvalues (the
    root block's ``|S| - 1`` other than the zero; its discs touch 0)."""
    discs = [(row[i], sum((-x for j, x in row.items() if j != i), Fraction(0))) for i, row in enumerate(rows)]
    lo, hi = min(c - r for c, r in discs), max(c + r for c, r in discs)
    im = max(r for _, r in discs)
    return Mode(lo, hi, -im, im, len(rows) - (1 if root else 0), None, agents)


def _uniform_modes(block: UniformBlock, agents: tuple[int, ...], root: bool) -> tuple[list[Mode], dict[Fraction, int]]:
    """Modes of a uniform block: arcs of a cycle, or exact values (with counts) of a complete graph."""
    m, beta, d = block.size, block.beta, block.in_degree
    if block.kind == "complete":
        values = {beta * (d + 1): m - 1}
        if not root:
            values[beta * (d + 1 - m)] = values.get(beta * (d + 1 - m), 0) + 1
        return [], values
    half = m // 2
    arcs = [block.arc(1 if root else 0, half), block.arc(half + 1, m - 1)]
    modes = []
    for arc in arcs:
        box = arc.box()
        modes.append(Mode(box.re_lo, box.re_hi, box.im_lo, box.im_hi, arc.count, None, agents, arc))
    return modes, {}


def _perron_modes(rows: list[dict[int, Fraction]], agents: tuple[int, ...]) -> list[Mode] | None:
    """The Perron eigenvalue's interval and the disc of the other ``|S| - 1`` eigenvalues of a
    non-root block (:func:`verify.enclosure.perron_bound`); None on a float breakdown."""
    bound = perron_bound(rows)
    if bound is None:
        return None
    p, b = bound.perron_box, bound.box
    return [Mode(p.re_lo, p.re_hi, p.im_lo, p.im_hi, 1, None, agents),
            Mode(b.re_lo, b.re_hi, b.im_lo, b.im_hi, len(rows) - 1, None, agents, bound.disc)]


def _ball_modes(block: fmpq_mat, agents: tuple[int, ...]) -> tuple[list[Mode], str]:
    enc = eigenvalue_enclosures(block)
    boxes: Counter[tuple[Fraction, Fraction, Fraction, Fraction]] = Counter()
    for e in enc.eigenvalues:
        re_lo, re_hi = ball_endpoints(e.real)
        im_lo, im_hi = ball_endpoints(e.imag)
        boxes[(re_lo, re_hi, im_lo, im_hi)] += 1
    return [Mode(*box, count, None, agents) for box, count in boxes.items()], enc.method


def _blocks(graph: Digraph) -> Iterator[tuple[np.ndarray, bool]]:
    """``(agents, is_root)`` of every strongly connected component, the root's one-agent
    block (the zero eigenvalue alone) left out."""
    count, labels = graph.components
    root = graph.source_components[0]
    order = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[order], np.arange(count + 1))
    for comp in range(count):
        agents = order[bounds[comp]:bounds[comp + 1]]
        if agents.size == 1 and comp == root:
            continue  # the zero eigenvalue
        yield agents, comp == root


def _large_block(graph: Digraph, agents: np.ndarray) -> UniformBlock | None:
    return uniform_block(graph, agents) if agents.size > MAX_BALL_BLOCK else None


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
    notes = []
    for members, root in _blocks(graph):
        who = tuple(int(a) for a in members)
        uniform = _large_block(graph, members)
        found: list[Mode] | None = None
        if uniform is not None:
            found, values = _uniform_modes(uniform, who, root)
            methods.add(f"closed-form spectrum of a uniform {uniform.kind} block")
        else:
            rows = exact_rows(graph, members)
            if len(who) == 1:
                values = {rows[0][0]: 1}
                methods.add("exact one-agent blocks")
            elif len(rows) <= MAX_BALL_BLOCK:
                values = {}
                block = _dense(rows)
                found, method = _ball_modes(deflated(block) if root else block, who)
                methods.add(method)
            else:
                values = {}
                found = None if root else _perron_modes(rows, who)
                if found is not None:
                    methods.add("Perron interval and disc (exact Collatz-Wielandt bounds)")
                else:
                    found = [_gershgorin_box(rows, who, root)]
                    methods.add("Gershgorin discs")
                    notes.append(f"the root block of {len(who)} agents is neither a uniform directed cycle nor a "
                                 "uniform complete graph, and its Gershgorin discs reach 0" if root else
                                 f"no positive Perron vector was found for the block of {len(who)} agents")
        for value, k in values.items():
            exact_values[value] += k
            exact_agents.setdefault(value, []).extend(who)
        modes.extend(found or [])
    for value, k in sorted(exact_values.items()):
        modes.append(Mode(value, value, Fraction(0), Fraction(0), k, value, tuple(exact_agents[value])))
    zero_simple = not any(m.contains_zero() for m in modes)
    return LaplacianModes(tuple(modes), zero_simple, " + ".join(sorted(methods)) or "none (one agent)",
                          graph.components[0], tuple(notes))


def _uniform_values(block: UniformBlock, root: bool) -> Sequence[complex]:
    """The closed-form eigenvalues of a uniform block as floats, the root's zero left out."""
    m, beta, d = block.size, float(block.beta), block.in_degree
    if block.kind == "complete":
        return [beta * (d + 1)] * (m - 1) + ([] if root else [beta * (d + 1 - m)])
    j = np.arange(1 if root else 0, m)
    return list(beta * (d - np.exp(2j * np.pi * j / m)))


def nonzero_eigenvalues(graph: Digraph) -> np.ndarray:
    """The ``N - 1`` eigenvalues of ``Lhat`` other than its simple zero, as complex floats.

    Which eigenvalue is the zero is decided exactly, never by a threshold on a float: it is
    the root block's, removed by the exact deflation of the module docstring (or the
    closed form of a uniform root block). The others are, block by block, the exact value
    of a one-agent block, the midpoints of the rigorous balls of
    :func:`verify.kernel.eigenvalue_enclosures` on the block's exact entries, or, for a
    block of more than :data:`MAX_BALL_BLOCK` agents, the closed form of a uniform block
    or floating-point eigenvalues of its exact entries. These are estimates for
    floating-point uses (printed values, numerical scans); :func:`laplacian_modes`
    encloses the same eigenvalues rigorously.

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
    return _NONZERO.get(_graph_key(graph), lambda: _nonzero_eigenvalues(graph)).copy()  # a copy: no caller changes a kept one


#: Most graphs :func:`nonzero_eigenvalues` remembers (a strategy meets the same graph once per draw).
NONZERO_CACHE_SIZE = 256
_NONZERO = Memo(NONZERO_CACHE_SIZE)


def _graph_key(graph: Digraph) -> tuple[Any, ...] | None:
    """An exact key of the graph's weights: the CSR arrays of ``adjacency`` as stored and the exact weights."""
    adj = graph.adjacency
    parts = (array_key(adj.indptr), array_key(adj.indices), array_key(adj.data))
    if None in parts:
        return None
    exact = tuple(sorted((graph.exact_weights or {}).items()))
    return adj.shape, *parts, exact


def _nonzero_eigenvalues(graph: Digraph) -> np.ndarray:
    """:func:`nonzero_eigenvalues` computed."""
    values: list[complex] = []
    for members, root in _blocks(graph):
        uniform = _large_block(graph, members)
        if uniform is not None:
            values += _uniform_values(uniform, root)
            continue
        rows = exact_rows(graph, members)
        if members.size == 1:
            values.append(complex(rows[0][0]))
            continue
        block = _dense(rows)
        block = deflated(block) if root else block
        if len(rows) <= MAX_BALL_BLOCK:
            values += [complex(e) for e in eigenvalue_enclosures(block).eigenvalues]
        else:
            values += list(np.linalg.eigvals(to_float(block)))
    return np.array(values, dtype=complex)
