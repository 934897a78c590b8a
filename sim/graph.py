"""Weighted digraphs in the paper's convention and their Laplacians.

``a_ij > 0`` iff agent i receives from agent j (an edge j -> i). In-degrees
``h_i = sum_j a_ij``, Laplacian ``L = H - A`` and normalized Laplacian
``Lhat = (I + H)^-1 L`` (eq. 5 of the paper). Indices are 0-based in the Python API and
1-based in case files and messages.

The adjacency is stored in floats (the simulator's values). A weight written as a decimal
(``0.1`` in TOML is 1/10) or given as a ``Fraction`` whose value differs from the binary
value of its float is also kept exactly, in :attr:`Digraph.exact_weights`, which the
rigorous checks of ``verify/`` read (:meth:`Digraph.exact_weight`). Unit and other
float-exact weights need no entry, so named and random graphs carry none. A positive weight
whose float is 0 is refused (the simulator would drop its edge), never stored as no edge.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from decimal import Decimal, localcontext
from fractions import Fraction
from functools import cached_property
from typing import Any, SupportsInt

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph

from .errors import CaseError
from .values import exact_scalar, matrix

ExactWeights = Mapping[tuple[int, int], Fraction]


def _exact_entries(pairs: Iterable[tuple[tuple[SupportsInt, SupportsInt], Fraction]]) -> ExactWeights | None:
    """The ``(i, j) -> Fraction`` entries whose exact value is not their float's, or None."""
    kept = {(int(i), int(j)): q for (i, j), q in pairs if Fraction(float(q)) != q}
    return kept or None

def _short(q: Fraction) -> str:
    """``q`` as its float, or to three significant digits where the float is 0 (a Fraction's own form may
    run to hundreds of digits)."""
    if float(q) or not q:
        return repr(float(q))
    with localcontext() as ctx:
        ctx.prec = 3
        return f"{Decimal(q.numerator) / Decimal(q.denominator):.2e}"


def _underflow(q: Fraction) -> str:
    """The refusal of a positive weight whose float is 0 (the simulator would drop its edge)."""
    return (f"expected a positive weight of at least {np.nextafter(0.0, 1.0):.1e} (the smallest float); "
            f"found {_short(q)}, whose float is 0.0 (the edge would be dropped)")


#: Above this many agents the Laplacians are built as ``scipy.sparse`` matrices.
SPARSE_THRESHOLD = 400
#: Up to this many agents, reachability (spanning tree, root set, reachable sets) is computed on bit masks.
SMALL_GRAPH = 64

NAMED_GRAPHS = ("example-1", "path:N", "cycle:N", "star:N", "complete:N", "random:N[:SEED]")

#: Most agents of a named graph (checked on the name, before anything is allocated).
MAX_NAMED_AGENTS = 10**6
#: Most edges of a named graph (``complete:N`` has N (N - 1)).
MAX_NAMED_EDGES = 10**7
#: Most digits of the SEED of ``random:N:SEED``.
MAX_SEED_DIGITS = 30


@dataclass(frozen=True, eq=False)
class Digraph:
    """A weighted directed communication graph.

    Build it with :meth:`from_adjacency`, :meth:`from_edges`, :meth:`named` or
    :meth:`random`; the constructor expects an already validated sparse matrix.

    Parameters
    ----------
    adjacency : scipy.sparse.csr_matrix
        ``N x N`` matrix of the weights ``a_ij >= 0`` (i receives from j), zero diagonal.
    name : str or None
        The name it was built from, if any (kept for reports and serialization).
    exact_weights : mapping of (i, j) to Fraction, or None
        The exact values of the weights ``a_ij`` (0-based receiver i, sender j) that differ
        from the binary value of their float in ``adjacency`` (decimals as written); every
        other weight is exactly its float. Each entry must round to its float and name a
        stored (nonzero) entry; a private copy is kept.
    """

    adjacency: sp.csr_matrix
    name: str | None = None
    exact_weights: ExactWeights | None = field(default=None, repr=False, compare=False)
    _cache: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.exact_weights is None:
            return
        if not self.exact_weights:
            object.__setattr__(self, "exact_weights", None)
            return
        adj = self.adjacency
        for (i, j), q in self.exact_weights.items():
            stored = float(adj[i, j]) if 0 <= i < adj.shape[0] and 0 <= j < adj.shape[1] else 0.0
            if stored == 0.0 or float(q) != stored:
                raise CaseError(
                    "graph.exact_weights",
                    f"has a_{i + 1}{j + 1} = {q}, whose float is {float(q)!r}; expected it to round to the stored weight {stored!r}",
                )
        object.__setattr__(self, "exact_weights", {(int(i), int(j)): Fraction(q) for (i, j), q in self.exact_weights.items()})

    # ------------------------------------------------------------------ builders
    @classmethod
    def from_adjacency(cls, value: Any, field: str = "graph.adjacency", name: str | None = None) -> Digraph:
        """Build from a square matrix of non-negative weights with zero diagonal.

        Parameters
        ----------
        value : nested list, numpy array or scipy.sparse matrix
            ``a_ij > 0`` iff agent i receives from agent j.
        field : str
            Field name used in error messages.

        Raises
        ------
        CaseError
            Naming the entry: a negative weight (its sign decided on the exact value, so
            ``-1e-400`` is refused though its float is ``-0.0``), a self-loop, or a positive
            weight whose float is 0 (below the float range: the simulator would drop the edge).
        """
        if sp.issparse(value):
            mat = sp.csr_matrix(value, dtype=float)
            data = mat.data
            if mat.shape[0] != mat.shape[1]:
                raise CaseError(field, f"has shape {mat.shape}; expected a square N x N matrix")
            if not np.all(np.isfinite(data)):
                raise CaseError(field, "expected finite weights; found NaN or infinity")
            if np.any(data < 0):
                raise CaseError(field, f"expected non-negative weights; found {data.min()}")
            if np.any(mat.diagonal() != 0):
                i = int(np.flatnonzero(mat.diagonal())[0])
                raise CaseError(field, f"has a self-loop a_{i + 1}{i + 1} = {mat[i, i]}; expected a zero diagonal")
        else:
            dense, exact = matrix(value, field, exact=True)
            n_rows, n_cols = dense.shape
            if n_rows != n_cols:
                raise CaseError(field, f"has shape {n_rows} x {n_cols}; expected a square N x N matrix")
            for i, row in enumerate(exact):  # signs exactly: -1e-400 is negative, though its float is -0.0
                for j, q in enumerate(row):
                    if q < 0:
                        raise CaseError(f"{field}[{i + 1}][{j + 1}]", f"expected a non-negative weight; found {_short(q)}")
                    if q and not dense[i, j]:
                        raise CaseError(f"{field}[{i + 1}][{j + 1}]", _underflow(q))
            diag = np.flatnonzero(np.diag(dense))
            if diag.size:
                i = int(diag[0])
                raise CaseError(
                    f"{field}[{i + 1}][{i + 1}]", f"expected 0 (no self-loops); found {dense[i, i]}"
                )
            mat = sp.csr_matrix(dense)
            rows, cols = np.nonzero(dense)
            exact_weights = _exact_entries(((i, j), exact[i][j]) for i, j in zip(rows, cols))
            mat.eliminate_zeros()
            mat.sort_indices()
            return cls(mat, name, exact_weights)
        mat.eliminate_zeros()
        mat.sort_indices()
        return cls(mat, name)

    @classmethod
    def from_edges(
        cls, edges: Any, n_agents: int | None = None, field: str = "graph.edges", name: str | None = None
    ) -> Digraph:
        """Build from 1-based edges ``[from, to]`` or ``[from, to, weight]``.

        Parameters
        ----------
        edges : list of lists
            Each edge ``[j, i]`` or ``[j, i, w]`` sets ``a_ij = w`` (default 1): agent i
            receives from agent j.
        n_agents : int, optional
            Number of agents; default the largest index that appears.
        """
        if not isinstance(edges, (list, tuple)) or not edges:
            raise CaseError(field, f"expected a non-empty list of [from, to] or [from, to, weight]; found {edges!r}")
        rows, cols, weights, exact = [], [], [], []
        for e, edge in enumerate(edges):
            where = f"{field}[{e + 1}]"
            if not isinstance(edge, (list, tuple)) or len(edge) not in (2, 3):
                raise CaseError(where, f"expected [from, to] or [from, to, weight]; found {edge!r}")
            ends = []
            for k, v in enumerate(edge[:2]):
                if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                    raise CaseError(where, f"expected 1-based agent numbers (integers >= 1); found {edge!r}")
                ends.append(int(v) - 1)
            q = exact_scalar(edge[2], f"{where}[3]") if len(edge) == 3 else Fraction(1)
            if q <= 0:
                raise CaseError(f"{where}[3]", f"expected a positive weight; found {_short(q)}")
            w = float(q)
            if not w:
                raise CaseError(f"{where}[3]", _underflow(q))
            if ends[0] == ends[1]:
                raise CaseError(where, f"is a self-loop at agent {ends[0] + 1}; expected from != to")
            cols.append(ends[0])
            rows.append(ends[1])
            weights.append(w)
            exact.append(q)
        largest = max(max(rows), max(cols)) + 1
        n = largest if n_agents is None else n_agents
        if n < largest:
            raise CaseError(field, f"names agent {largest}; expected agents 1..{n}")
        pairs = set()
        for e, pair in enumerate(zip(rows, cols)):
            if pair in pairs:
                raise CaseError(f"{field}[{e + 1}]", f"repeats the edge {pair[1] + 1} -> {pair[0] + 1}")
            pairs.add(pair)
        # CSR directly (no COO round trip): rows sorted, columns sorted within each row, no duplicates
        r, c = np.asarray(rows, dtype=np.int32), np.asarray(cols, dtype=np.int32)
        order = np.lexsort((c, r))
        indptr = np.zeros(n + 1, dtype=np.int32)
        np.cumsum(np.bincount(r, minlength=n), out=indptr[1:])
        mat = sp.csr_matrix((np.asarray(weights, dtype=float)[order], c[order], indptr), shape=(n, n))
        mat.sort_indices()
        weighted = [(i, j, q) for i, j, q, edge in zip(rows, cols, exact, edges) if len(edge) == 3]  # 1 is exact
        return cls(mat, name, _exact_entries(((i, j), q) for i, j, q in weighted))

    @classmethod
    def named(cls, name: str, seed: int | None = None, field: str = "graph.name") -> Digraph:
        """Build one of the named graphs.

        Parameters
        ----------
        name : str
            ``"example-1"`` (the 4-agent graph of the paper's Example 1: 1 <-> 2, 2 -> 3,
            1 -> 4, as its equations (ex2a)-(ex2d) fix), ``"path:N"`` (1 -> 2 -> ... -> N),
            ``"cycle:N"``, ``"star:N"`` (1 -> every other agent), ``"complete:N"``, or
            ``"random:N"`` / ``"random:N:SEED"`` (see :meth:`random`).
        seed : int, optional
            Seed of a random graph when the name carries none.
        """
        if not isinstance(name, str):
            raise CaseError(field, f"expected one of {', '.join(NAMED_GRAPHS)}; found {name!r}")
        if name == "example-1":
            return cls.from_edges([[2, 1], [1, 2], [2, 3], [1, 4]], name=name)
        kind, _, rest = name.partition(":")
        parts = rest.split(":") if rest else []
        expected = f"expected one of {', '.join(NAMED_GRAPHS)} with N >= 2"
        shown = repr(name) if len(name) <= 60 else repr(name[:57]) + "..."
        if kind not in ("path", "cycle", "star", "complete", "random") or not parts or not all(
            p.isascii() and p.isdigit() for p in parts  # ASCII: "²".isdigit() is true, int("²") fails
        ):
            raise CaseError(field, f"{expected}; found {shown}")
        if (len(parts) > 1 and kind != "random") or len(parts) > 2:
            raise CaseError(field, f"{expected}; found {shown}")
        if len(parts[0]) > len(str(MAX_NAMED_AGENTS)) or int(parts[0]) > MAX_NAMED_AGENTS:
            raise CaseError(field, f"expected at most {MAX_NAMED_AGENTS} agents in a named graph; found {shown}")
        if len(parts) > 1 and len(parts[1]) > MAX_SEED_DIGITS:
            raise CaseError(field, f"expected a SEED of at most {MAX_SEED_DIGITS} digits; found {shown}")
        n = int(parts[0])
        if n < 2:
            raise CaseError(field, f"{expected}; found {shown}")
        if kind == "complete" and n * (n - 1) > MAX_NAMED_EDGES:
            raise CaseError(field, f"expected at most {MAX_NAMED_EDGES} edges in a named graph; found {shown} with {n * (n - 1)}")
        idx = np.arange(n)
        if kind == "path":
            rows, cols = idx[1:], idx[:-1]
        elif kind == "cycle":
            rows, cols = (idx + 1) % n, idx
        elif kind == "star":
            rows, cols = idx[1:], np.zeros(n - 1, dtype=int)
        elif kind == "complete":
            rows, cols = np.nonzero(~np.eye(n, dtype=bool))
        else:
            graph_seed = int(parts[1]) if len(parts) > 1 else (0 if seed is None else seed)
            return cls.random(n, seed=graph_seed)
        mat = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
        mat.sort_indices()
        return cls(mat, name)

    @classmethod
    def random(
        cls,
        n: int,
        seed: int = 0,
        *,
        roots: int = 1,
        mean_extra_in_degree: float = 1.0,
        weighted: bool = False,
    ) -> Digraph:
        """A seeded random digraph with a spanning tree and exactly ``roots`` root nodes.

        The root set is a directed cycle through ``roots`` agents (one agent when
        ``roots == 1``) plus random chords among them; every other agent receives from one
        agent placed before it (a random spanning tree), and about
        ``mean_extra_in_degree * n`` extra edges are added, never from a non-root into the
        root set (which would make that agent a root). Weights are 1, or uniform in
        [0.5, 2] when ``weighted``. Vectorized: fine for 10^5 agents. With the default
        options the graph is named ``"random:N:SEED"``, which :meth:`named` rebuilds.
        """
        if n < 1 or not 1 <= roots <= n:
            raise CaseError("graph", f"expected 1 <= roots <= n and n >= 1; found n={n}, roots={roots}")
        rng = np.random.default_rng(seed)
        order = rng.permutation(n)
        root_nodes = order[:roots]
        rows: list[np.ndarray] = []
        cols: list[np.ndarray] = []
        if roots > 1:
            rows.append(np.roll(root_nodes, -1))
            cols.append(root_nodes)
        # spanning tree: the agent at position p > roots - 1 receives from one placed before it
        positions = np.arange(roots, n)
        parents = order[(rng.random(positions.size) * positions).astype(int)]
        rows.append(order[positions])
        cols.append(parents)
        m = int(round(mean_extra_in_degree * n))
        if m:
            r, c = rng.integers(0, n, m), rng.integers(0, n, m)
            is_root = np.zeros(n, dtype=bool)
            is_root[root_nodes] = True
            keep = (r != c) & ~(is_root[r] & ~is_root[c])
            rows.append(r[keep])
            cols.append(c[keep])
        r_all, c_all = np.concatenate(rows), np.concatenate(cols)
        pairs = np.unique(r_all.astype(np.int64) * n + c_all)
        r_all, c_all = pairs // n, pairs % n
        w = rng.uniform(0.5, 2.0, r_all.size) if weighted else np.ones(r_all.size)
        mat = sp.csr_matrix((w, (r_all, c_all)), shape=(n, n))
        mat.sort_indices()
        default = roots == 1 and mean_extra_in_degree == 1.0 and not weighted
        return cls(mat, f"random:{n}:{seed}" if default else None)

    # ------------------------------------------------------------------ structure
    @property
    def n(self) -> int:
        """Number of agents N."""
        return self.adjacency.shape[0]

    @property
    def sparse(self) -> bool:
        """Whether the Laplacians are sparse (more than :data:`SPARSE_THRESHOLD` agents)."""
        return self.n > SPARSE_THRESHOLD

    @cached_property
    def in_degrees(self) -> np.ndarray:
        """Weighted in-degrees ``h_i = sum_j a_ij``."""
        return np.asarray(self.adjacency.sum(axis=1)).ravel()

    @cached_property
    def edge_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Edges as 0-based arrays ``(receiver i, sender j, weight a_ij)``."""
        coo = self.adjacency.tocoo()
        return coo.row.astype(np.int64), coo.col.astype(np.int64), coo.data.copy()

    def exact_weight(self, i: int, j: int, weight: float | None = None) -> Fraction:
        """The exact weight ``a_ij`` (0-based): as written when it was given as a decimal or
        a Fraction, else the binary value of the stored float (0 for no edge).

        ``weight``, when given, is the stored float (saves the lookup in ``adjacency``).
        """
        if self.exact_weights is not None:
            q = self.exact_weights.get((int(i), int(j)))
            if q is not None:
                return q
        return Fraction(float(self.adjacency[i, j] if weight is None else weight))

    def edges(self) -> list[list[float | int]]:
        """Edges in the case format: 1-based ``[from, to]`` or ``[from, to, weight]``."""
        recv, send, w = self.edge_arrays
        return [
            [int(j) + 1, int(i) + 1] if wt == 1.0 else [int(j) + 1, int(i) + 1, float(wt)]
            for i, j, wt in sorted(zip(recv, send, w), key=lambda e: (e[1], e[0]))
        ]

    def neighbours(self, i: int) -> np.ndarray:
        """0-based indices of the agents that agent ``i`` receives from."""
        a = self.adjacency
        return a.indices[a.indptr[i] : a.indptr[i + 1]].copy()

    def laplacian(self, sparse: bool | None = None) -> np.ndarray | sp.csr_matrix:
        """``L = H - A``; dense unless ``sparse`` (default: :attr:`sparse`)."""
        lap = sp.diags(self.in_degrees) - self.adjacency
        return sp.csr_matrix(lap) if (self.sparse if sparse is None else sparse) else lap.toarray()

    def normalized_laplacian(self, sparse: bool | None = None) -> np.ndarray | sp.csr_matrix:
        """``Lhat = (I + H)^-1 L`` (eq. 5); dense unless ``sparse`` (default: :attr:`sparse`)."""
        key = "lhat"
        if key not in self._cache:
            scale = sp.diags(1.0 / (1.0 + self.in_degrees))
            self._cache[key] = sp.csr_matrix(scale @ (sp.diags(self.in_degrees) - self.adjacency))
        lhat = self._cache[key]
        return lhat if (self.sparse if sparse is None else sparse) else lhat.toarray()

    @cached_property
    def components(self) -> tuple[int, np.ndarray]:
        """Strongly connected components: their number and each agent's component label."""
        # csgraph follows edges j -> i, i.e. the transpose of the adjacency
        return csgraph.connected_components(self.adjacency.T, directed=True, connection="strong")

    @cached_property
    def source_components(self) -> tuple[int, ...]:
        """Labels of the strongly connected components that receive from no other component."""
        count, labels = self.components
        recv, send, _ = self.edge_arrays
        fed = np.zeros(count, dtype=bool)
        cross = labels[recv] != labels[send]
        fed[labels[recv[cross]]] = True
        return tuple(int(c) for c in np.flatnonzero(~fed))

    @cached_property
    def _reach(self) -> tuple[int, ...] | None:
        """For at most :data:`SMALL_GRAPH` agents, each agent's reachable set (itself included) as a bit mask; else None.

        The structure queries of small graphs (the candidate graphs of a figure are
        enumerated by the ten thousand) use it instead of ``scipy.sparse.csgraph``.
        """
        n = self.n
        if n > SMALL_GRAPH:
            return None
        a = self.adjacency
        reach = [1 << j for j in range(n)]
        for i in range(n):  # a_ij > 0: the edge j -> i
            for j in a.indices[a.indptr[i] : a.indptr[i + 1]]:
                reach[int(j)] |= 1 << i
        for k in range(n):  # transitive closure (Warshall) on bit masks
            bit, row = 1 << k, reach[k]
            for i in range(n):
                if reach[i] & bit:
                    reach[i] |= row
        return tuple(reach)

    @property
    def has_spanning_tree(self) -> bool:
        """Assumption 1: some agent reaches every other through directed paths."""
        reach = self._reach
        if reach is not None:
            return (1 << self.n) - 1 in reach
        return len(self.source_components) == 1

    @cached_property
    def root_set(self) -> np.ndarray:
        """0-based indices of the root nodes (agents that reach every agent); empty if none."""
        reach = self._reach
        if reach is not None:
            every = (1 << self.n) - 1
            return np.array([i for i, r in enumerate(reach) if r == every], dtype=np.int64)
        if not self.has_spanning_tree:
            return np.zeros(0, dtype=np.int64)
        _, labels = self.components
        return np.flatnonzero(labels == self.source_components[0])

    def reachable_from(self, j: int) -> np.ndarray:
        """0-based indices of the agents reachable from agent ``j`` (``j`` included)."""
        reach = self._reach
        if reach is not None and 0 <= j < self.n:
            return np.array([i for i in range(self.n) if reach[j] >> i & 1], dtype=np.int32)
        order = csgraph.breadth_first_order(self.adjacency.T.tocsr(), j, directed=True, return_predecessors=False)
        return np.sort(order)

    def require_spanning_tree(self, field: str = "graph") -> None:
        """Raise :class:`CaseError` unless the graph satisfies Assumption 1."""
        if not self.has_spanning_tree:
            _, labels = self.components
            groups = [np.flatnonzero(labels == c)[:5] + 1 for c in self.source_components[:3]]
            shown = "; ".join("{" + ", ".join(str(int(a)) for a in g) + "}" for g in groups)
            raise CaseError(
                field,
                f"expected a digraph with a spanning tree (Assumption 1); found "
                f"{len(self.source_components)} groups of agents that no other agent reaches: {shown}",
            )

    @cached_property
    def left_null_vector(self) -> np.ndarray:
        """The left eigenvector ``r`` of ``Lhat`` for eigenvalue 0 with ``r^T 1 = 1``.

        Computed on the root set alone (agents outside it get exactly 0, as Lemma 1
        states): with ``q^T L_RR = 0`` for the Laplacian of the root component,
        ``r_R`` is proportional to ``(1 + h_R) q``.

        Raises
        ------
        CaseError
            If the graph has no spanning tree (then ``r`` is not unique).
        """
        self.require_spanning_tree()
        roots = self.root_set
        r = np.zeros(self.n)
        if roots.size == 1:
            r[roots] = 1.0
            return r
        lap = sp.csr_matrix(self.laplacian(sparse=True))[roots][:, roots]
        system = sp.lil_matrix(lap.T)
        system[0, :] = 1.0
        rhs = np.zeros(roots.size)
        rhs[0] = 1.0
        if roots.size <= SPARSE_THRESHOLD:
            q = np.linalg.solve(system.toarray(), rhs)
        else:
            from scipy.sparse.linalg import spsolve

            q = spsolve(system.tocsc(), rhs)
        weights = (1.0 + self.in_degrees[roots]) * q
        r[roots] = weights / weights.sum()
        return r
