"""Symbolic decisions over graph shapes, for all positive weights at once (sympy, exact; part of the trusted base).

A family of statements over digraphs takes every digraph shape on a few nodes (an edge
set, up to isomorphism: :func:`spanning_tree_shapes`, :func:`pinned_shapes`), gives each
edge a symbolic weight (a sympy symbol with ``positive=True``) and decides the statement
for all positive weights at once, on the shape's exact Laplacian (:func:`laplacian_factors`,
:func:`normalized_laplacian`; at rational weights :func:`exact_lhat`, flint).

The sign of a rational function of positive weights is decided by :func:`sign_for_positive`:
``p / q`` with polynomials p and q whose coefficients each have one sign keeps that sign
at every positive point. Rationals cross between flint and sympy exactly
(:func:`sympy_rational`, :func:`sympy_matrix`); nothing here is a float. What a decision
over a family returns (:class:`theorems.families.SymbolicResult`) and where a search for
counterexamples proposes weights (:func:`theorems.families.weight_grid`) are the claim
engine's; a family decided here reports :attr:`verify.verdict.DecidedBy.SYMBOLIC`.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import sympy as sp
from flint import fmpq, fmpq_mat

from sim import Digraph

from .exact import to_fmpq

__all__ = [
    "LAMBDA",
    "GraphShape",
    "exact_lhat",
    "laplacian_factors",
    "normalized_laplacian",
    "pinned_shapes",
    "plain_number",
    "sign_for_positive",
    "spanning_tree_shapes",
    "sympy_matrix",
    "sympy_rational",
]

#: The eigenvalue variable of characteristic polynomials.
LAMBDA = sp.Symbol("lambda")


# --- shapes -----------------------------------------------------------------------------

@dataclass(frozen=True)
class GraphShape:
    """A digraph with unweighted edges; its weights are symbols or given values.

    Attributes
    ----------
    n : int
        Number of nodes, the leader included.
    edges : tuple of (int, int)
        0-based edges ``(j, i)``: node i receives from node j (``a_ij > 0``), sorted.
    leader : bool
        Whether node 0 is a leader (it receives from nobody; the others are followers).
    """

    n: int
    edges: tuple[tuple[int, int], ...]
    leader: bool = False

    def label(self, node: int) -> int:
        """The node's number in cases and messages: 1-based, or 0 for the leader."""
        return node if self.leader else node + 1

    def weights(self) -> tuple[sp.Symbol, ...]:
        """One positive symbol ``a_i_j`` per edge j -> i, in the order of :attr:`edges`."""
        return tuple(sp.Symbol(f"a_{self.label(i)}_{self.label(j)}", positive=True) for j, i in self.edges)

    def case_graph(self, values: Sequence[Any]) -> dict[str, Any]:
        """The shape with the given weights in the case format ``{"edges", "agents"}``."""
        edges = [[self.label(j), self.label(i), plain_number(v)] for (j, i), v in zip(self.edges, values)]
        graph: dict[str, Any] = {"edges": edges, "agents": self.n - 1 if self.leader else self.n}
        if self.leader:
            graph["leader"] = 0
        return graph

    def digraph(self) -> Digraph:
        """The shape with unit weights (node k of the shape is agent k + 1)."""
        return Digraph.from_edges([[j + 1, i + 1] for j, i in self.edges], n_agents=self.n)


def plain_number(v: Any) -> int | Fraction:
    """A rational (sympy, Fraction, int) as an ``int`` when whole, else a ``Fraction``."""
    q = Fraction(int(v.p), int(v.q)) if isinstance(v, sp.Rational) else Fraction(v)
    return int(q) if q.denominator == 1 else q


def _canonical(n: int, edges: Iterable[tuple[int, int]], fixed: int) -> tuple[tuple[int, int], ...]:
    """The least relabelling of `edges` over permutations of the nodes ``fixed..n-1``."""
    pairs = list(edges)

    def relabelled(perm: tuple[int, ...]) -> tuple[tuple[int, int], ...]:
        p = list(range(fixed)) + list(perm)
        return tuple(sorted((p[j], p[i]) for j, i in pairs))

    return min(relabelled(perm) for perm in itertools.permutations(range(fixed, n)))


def _shapes(n: int, pairs: list[tuple[int, int]], leader: bool) -> list[GraphShape]:
    seen: set[tuple[tuple[int, int], ...]] = set()
    out = []
    for r in range(1, len(pairs) + 1):
        for subset in itertools.combinations(pairs, r):
            key = _canonical(n, subset, 1 if leader else 0)
            if key in seen:
                continue
            seen.add(key)
            shape = GraphShape(n, key, leader)
            g = shape.digraph()
            if (g.reachable_from(0).size == n) if leader else g.has_spanning_tree:
                out.append(shape)
    return out


def spanning_tree_shapes(max_nodes: int = 3) -> tuple[GraphShape, ...]:
    """Every digraph on 2..`max_nodes` nodes with a spanning tree, up to isomorphism.

    Parameters
    ----------
    max_nodes : int
        Largest number of nodes, ``>= 2``.

    Returns
    -------
    tuple of GraphShape
        2 shapes on 2 nodes and 12 on 3 nodes.
    """
    if not isinstance(max_nodes, int) or max_nodes < 2:
        raise ValueError(f"max_nodes is {max_nodes!r}; expected an int >= 2")
    return tuple(
        s
        for n in range(2, max_nodes + 1)
        for s in _shapes(n, [(j, i) for j in range(n) for i in range(n) if i != j], False)
    )


def pinned_shapes(max_followers: int = 3) -> tuple[GraphShape, ...]:
    """Every leader-follower digraph with 1..`max_followers` followers, up to isomorphism.

    Node 0 is the leader and receives from nobody; every follower is reachable from it.

    Parameters
    ----------
    max_followers : int
        Largest number of followers, ``>= 1``.

    Returns
    -------
    tuple of GraphShape
        1, 5 and 60 shapes with 1, 2 and 3 followers.
    """
    if not isinstance(max_followers, int) or max_followers < 1:
        raise ValueError(f"max_followers is {max_followers!r}; expected an int >= 1")
    return tuple(
        s
        for m in range(1, max_followers + 1)
        for s in _shapes(m + 1, [(j, i) for j in range(m + 1) for i in range(1, m + 1) if i != j], True)
    )


def _parts(shape: GraphShape, values: Sequence[Any], zero: Any) -> tuple[list[list[Any]], list[Any]]:
    """Rows of ``L = H - A`` and the in-degrees h, restricted to the followers for a leader shape."""
    n = shape.n
    adj = [[zero] * n for _ in range(n)]
    for (j, i), w in zip(shape.edges, values):
        adj[i][j] = w
    h = [sum(row, zero) for row in adj]
    keep = range(1, n) if shape.leader else range(n)
    return [[(h[i] if i == j else zero) - adj[i][j] for j in keep] for i in keep], [h[i] for i in keep]


def laplacian_factors(shape: GraphShape, values: Sequence[Any] | None = None) -> tuple[sp.Matrix, sp.Matrix]:
    """``L`` and ``D = I + H`` of a shape, so that ``Lhat = D^-1 L`` (eq. 5).

    Parameters
    ----------
    shape : GraphShape
        The graph. For a leader shape, the rows and columns of the followers (the pinned
        Laplacian, whose in-degrees count the leader's edges).
    values : sequence, optional
        Edge weights in the order of ``shape.edges`` (numbers or sympy expressions);
        default the positive symbols of :meth:`GraphShape.weights`.

    Returns
    -------
    L, D : sympy.Matrix
        L is polynomial in the weights, D diagonal with entries ``1 + h_i``.
    """
    weights = shape.weights() if values is None else [sp.sympify(v) for v in values]
    rows, h = _parts(shape, weights, sp.Integer(0))
    return sp.Matrix(rows), sp.diag(*[1 + x for x in h])


def normalized_laplacian(shape: GraphShape, values: Sequence[Any] | None = None) -> sp.Matrix:
    """``Lhat = (I + H)^-1 L`` of a shape, exactly (see :func:`laplacian_factors`)."""
    L, D = laplacian_factors(shape, values)
    return sp.Matrix(L.rows, L.cols, lambda i, j: L[i, j] / D[i, i])


def exact_lhat(shape: GraphShape, values: Sequence[Any]) -> fmpq_mat:
    """Lhat of a shape at rational weights (in the order of ``shape.edges``), in flint's exact rationals.

    For a leader shape, the followers' rows and columns (see :func:`laplacian_factors`).
    """
    rows, h = _parts(shape, [to_fmpq(Fraction(v)) for v in values], fmpq(0))
    return fmpq_mat([[x / (1 + hi) for x in row] for row, hi in zip(rows, h)])


# --- exact helpers ----------------------------------------------------------------------


def sign_for_positive(expr: sp.Expr, symbols: Sequence[sp.Symbol]) -> int | None:
    """The sign of `expr` at every positive value of `symbols`, when its form proves it.

    Parameters
    ----------
    expr : sympy expression
        A rational function of `symbols`.
    symbols : sequence of sympy.Symbol
        The variables, all taken positive.

    Returns
    -------
    int or None
        0 if `expr` is identically 0; +1 or -1 if ``expr = p / q`` (cancelled) where the
        coefficients of p all have one sign and those of q all have one sign; None
        otherwise (undecided: the sign may still be constant).
    """
    num, den = sp.fraction(sp.cancel(sp.together(expr)))
    if num == 0:
        return 0
    sign = 1
    for part in (num, den):
        try:
            signs = {sp.sign(c) for c in sp.Poly(part, *symbols).coeffs()}
        except sp.PolynomialError:
            return None
        if len(signs) != 1:
            return None
        sign *= int(signs.pop())
    return sign


def sympy_rational(x: fmpq) -> sp.Rational:
    """A flint rational as a sympy one."""
    return sp.Rational(int(x.p), int(x.q))


def sympy_matrix(Q: fmpq_mat) -> sp.Matrix:
    """A flint rational matrix as a sympy one."""
    return sp.Matrix(Q.nrows(), Q.ncols(), lambda i, j: sympy_rational(Q[i, j]))
