"""Digraph: structure, Laplacians, root set and Lemma 1's left null vector."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sim.graph
from sim import CaseError, Digraph


def _reach_matrix(adj: np.ndarray) -> np.ndarray:
    """Independent reachability: R[j, i] is True iff i is reachable from j (j included)."""
    n = adj.shape[0]
    reach = (adj.T > 0) | np.eye(n, dtype=bool)
    for mid in range(n):  # Warshall
        reach |= reach[:, [mid]] & reach[[mid], :]
    return reach


@st.composite
def adjacency_matrices(draw: st.DrawFn, max_n: int = 9) -> np.ndarray:
    n = draw(st.integers(1, max_n))
    mask = draw(st.lists(st.lists(st.booleans(), min_size=n, max_size=n), min_size=n, max_size=n))
    weights = draw(st.lists(st.floats(0.1, 5.0), min_size=n * n, max_size=n * n))
    adj = np.array(mask, dtype=float) * np.array(weights).reshape(n, n)
    np.fill_diagonal(adj, 0.0)
    return adj


def test_example_1_is_fixed_by_equations_ex2a_to_ex2d() -> None:
    g = Digraph.named("example-1")
    expected = np.zeros((4, 4))
    expected[0, 1] = expected[1, 0] = expected[2, 1] = expected[3, 0] = 1.0  # a_12, a_21, a_32, a_41
    assert np.array_equal(g.adjacency.toarray(), expected)
    assert g.root_set.tolist() == [0, 1]
    assert np.allclose(g.left_null_vector, [0.5, 0.5, 0.0, 0.0], rtol=0, atol=1e-15)


@pytest.mark.parametrize(
    ("name", "roots", "edges"),
    [("path:5", [0], 4), ("cycle:4", [0, 1, 2, 3], 4), ("star:6", [0], 5), ("complete:4", [0, 1, 2, 3], 12)],
)
def test_named_graphs(name: str, roots: list[int], edges: int) -> None:
    g = Digraph.named(name)
    assert g.root_set.tolist() == roots
    assert g.adjacency.nnz == edges
    assert g.has_spanning_tree


def test_edges_round_trip_and_weights() -> None:
    g = Digraph.from_edges([[1, 2], [2, 3, 2.5], [3, 1]])
    assert g.adjacency[1, 0] == 1.0 and g.adjacency[2, 1] == 2.5 and g.adjacency[0, 2] == 1.0
    assert Digraph.from_edges(g.edges()).adjacency.toarray().tolist() == g.adjacency.toarray().tolist()
    assert g.in_degrees.tolist() == [1.0, 1.0, 2.5]
    assert sorted(g.neighbours(2).tolist()) == [1]


@given(adjacency_matrices())
def test_root_set_and_spanning_tree_match_brute_force_reachability(adj: np.ndarray) -> None:
    g = Digraph.from_adjacency(adj)
    reach = _reach_matrix(adj)
    brute_roots = np.flatnonzero(reach.all(axis=1))
    assert g.has_spanning_tree == (brute_roots.size > 0)
    assert g.root_set.tolist() == brute_roots.tolist()
    for j in range(adj.shape[0]):
        assert g.reachable_from(j).tolist() == np.flatnonzero(reach[j]).tolist()


@given(adjacency_matrices())
def test_laplacians_follow_eq_5(adj: np.ndarray) -> None:
    g = Digraph.from_adjacency(adj)
    h = adj.sum(axis=1)
    lap = np.diag(h) - adj
    assert np.allclose(g.laplacian(), lap, rtol=0, atol=1e-13)
    assert np.allclose(g.normalized_laplacian(), np.linalg.solve(np.eye(len(h)) + np.diag(h), lap), rtol=0, atol=1e-13)
    assert np.allclose(g.normalized_laplacian(sparse=True).toarray(), g.normalized_laplacian(), rtol=0, atol=0)


@given(st.integers(2, 30), st.integers(1, 30), st.integers(0, 2**32 - 1), st.booleans(), st.floats(0.0, 3.0))
def test_r_is_supported_exactly_on_the_root_set(n: int, roots: int, seed: int, weighted: bool, extra: float) -> None:
    roots = min(roots, n)
    g = Digraph.random(n, seed, roots=roots, weighted=weighted, mean_extra_in_degree=extra)
    assert g.has_spanning_tree
    assert g.root_set.size == roots
    r = g.left_null_vector
    outside = np.setdiff1d(np.arange(n), g.root_set)
    assert np.all(r[outside] == 0.0)  # exactly, as Lemma 1 states
    assert np.all(r[g.root_set] > 0)
    assert abs(r.sum() - 1.0) < 1e-12
    assert np.max(np.abs(r @ g.normalized_laplacian())) < 1e-12


def test_large_random_graph_is_sparse_and_has_r(monkeypatch: pytest.MonkeyPatch) -> None:
    g = Digraph.random(100_000, seed=3, roots=4)
    assert g.sparse and g.has_spanning_tree
    lhat = g.normalized_laplacian()
    assert hasattr(lhat, "tocsr")
    r = g.left_null_vector
    assert np.count_nonzero(r) == 4
    assert np.max(np.abs(lhat.T @ r)) < 1e-12
    monkeypatch.setattr(sim.graph, "SPARSE_THRESHOLD", 10**6)
    assert not g.sparse


def test_named_random_graph_is_reproducible() -> None:
    a = Digraph.named("random:40:9")
    b = Digraph.named("random:40", seed=9)
    assert a.name == b.name == "random:40:9"
    assert (a.adjacency != b.adjacency).nnz == 0


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Digraph.from_adjacency([[0, 1], [1, 0], [0, 0]]), "graph.adjacency: has shape 3 x 2; expected a square"),
        (lambda: Digraph.from_adjacency([[0, -1], [1, 0]]), "graph.adjacency[1][2]: expected a non-negative weight; found -1.0"),
        (lambda: Digraph.from_adjacency([[1, 1], [1, 0]]), "graph.adjacency[1][1]: expected 0 (no self-loops)"),
        (lambda: Digraph.from_adjacency([[0, float("nan")], [1, 0]]), "graph.adjacency[1][2]: expected a finite real number"),
        (lambda: Digraph.from_edges([[1, 1]]), "graph.edges[1]: is a self-loop at agent 1"),
        (lambda: Digraph.from_edges([[1, 2], [1, 2]]), "graph.edges[2]: repeats the edge 1 -> 2"),
        (lambda: Digraph.from_edges([[0, 2]]), "graph.edges[1]: expected 1-based agent numbers"),
        (lambda: Digraph.from_edges([[1, 2, -3]]), "graph.edges[1][3]: expected a positive weight; found -3.0"),
        (lambda: Digraph.named("wheel:5"), "graph.name: expected one of example-1"),
        (lambda: Digraph.named("path:1"), "graph.name: expected one of"),
    ],
)
def test_bad_graphs_are_named(build, message: str) -> None:
    with pytest.raises(CaseError) as err:
        build()
    assert str(err.value).startswith(message)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("weight", [Fraction(1, 10**400), Fraction(3, 10**330)])
def test_a_positive_weight_below_the_float_range_is_refused_not_dropped(weight: Fraction) -> None:
    for build, where in ((lambda: Digraph.from_adjacency([[0, weight], [1, 0]]), "graph.adjacency[1][2]"),
                         (lambda: Digraph.from_edges([[2, 1, weight], [1, 2]]), "graph.edges[1][3]")):
        with pytest.raises(CaseError) as err:
            build()
        message = str(err.value)
        assert message.startswith(f"{where}: expected a positive weight") and "whose float is 0.0" in message
        assert "\n" not in message and len(message) < 200


def test_tiny_weights_keep_their_exact_value_and_sign() -> None:
    subnormal = Fraction(1, 10**310)  # its float is a subnormal: an edge, kept exactly
    g = Digraph.from_adjacency([[0, subnormal], [1, 0]])
    assert g.adjacency[0, 1] > 0 and g.exact_weight(0, 1) == subnormal
    assert Digraph.from_edges([[2, 1, subnormal], [1, 2]]).exact_weight(0, 1) == subnormal
    with pytest.raises(CaseError, match=r"adjacency\[1\]\[2\]: expected a non-negative weight; found -1.00e-400"):
        Digraph.from_adjacency([[0, -Fraction(1, 10**400)], [1, 0]])  # its float is -0.0
    with pytest.raises(CaseError, match=r"edges\[1\]\[3\]: expected a positive weight; found -1.00e-400"):
        Digraph.from_edges([[2, 1, -Fraction(1, 10**400)]])


def test_no_spanning_tree_is_reported_with_the_unreached_groups() -> None:
    g = Digraph.from_edges([[1, 2], [3, 4]])
    assert not g.has_spanning_tree and g.root_set.size == 0
    with pytest.raises(CaseError, match=r"^graph: expected a digraph with a spanning tree .* found 2 groups"):
        g.require_spanning_tree()
    with pytest.raises(CaseError):
        _ = g.left_null_vector


# --- exact weights ---------------------------------------------------------------------


def test_decimal_edge_weight_is_kept_exactly() -> None:
    from decimal import Decimal
    from fractions import Fraction

    g = Digraph.from_edges([[1, 2, Decimal("0.1")], [2, 1], [2, 3, Decimal("2.5")]])
    assert g.adjacency[1, 0] == 0.1
    assert dict(g.exact_weights) == {(1, 0): Fraction(1, 10)}  # 2.5 is exact in binary: no entry
    assert g.exact_weight(1, 0) == Fraction(1, 10)
    assert g.exact_weight(2, 1) == Fraction(5, 2) and g.exact_weight(0, 1) == 1
    assert Fraction(0.1) != Fraction(1, 10)


def test_decimal_adjacency_is_kept_exactly() -> None:
    from decimal import Decimal
    from fractions import Fraction

    g = Digraph.from_adjacency([[0, Decimal("0.3"), 0], [Decimal("1"), 0, 0], [0, Fraction(1, 3), 0]])
    assert dict(g.exact_weights) == {(0, 1): Fraction(3, 10), (2, 1): Fraction(1, 3)}
    assert Digraph.from_adjacency([[0, 0.3], [1, 0]]).exact_weights is None  # a float is its binary value


def test_named_and_random_graphs_carry_no_exact_weights() -> None:
    assert Digraph.named("example-1").exact_weights is None
    assert Digraph.random(500, seed=1, weighted=True).exact_weights is None


def test_inconsistent_exact_weights_are_rejected() -> None:
    from fractions import Fraction

    g = Digraph.from_edges([[1, 2, 0.5], [2, 1]])
    with pytest.raises(CaseError, match="expected it to round to the stored weight"):
        Digraph(g.adjacency, exact_weights={(1, 0): Fraction(1, 3)})
    with pytest.raises(CaseError, match="expected it to round to the stored weight 0.0"):
        Digraph(g.adjacency, exact_weights={(0, 0): Fraction(1, 10)})


@given(st.lists(st.decimals(min_value="0.001", max_value="9.999", places=3), min_size=2, max_size=6))
def test_decimal_weights_round_to_their_floats(weights: list) -> None:
    from fractions import Fraction

    n = len(weights) + 1
    g = Digraph.from_edges([[k + 1, k + 2, w] for k, w in enumerate(weights)])
    for k, w in enumerate(weights):
        assert g.exact_weight(k + 1, k) == Fraction(w)
        assert g.adjacency[k + 1, k] == float(w)
    assert g.n == n


def _reference_structure(g):
    """The structure queries through scipy.sparse.csgraph (the path of large graphs)."""
    from scipy.sparse import csgraph

    count, labels = csgraph.connected_components(g.adjacency.T, directed=True, connection="strong")
    recv, send, _ = g.edge_arrays
    fed = np.zeros(count, dtype=bool)
    cross = labels[recv] != labels[send]
    fed[labels[recv[cross]]] = True
    sources = np.flatnonzero(~fed)
    roots = np.flatnonzero(labels == sources[0]) if len(sources) == 1 else np.zeros(0, dtype=np.int64)
    reach = [np.sort(csgraph.breadth_first_order(g.adjacency.T.tocsr(), j, directed=True, return_predecessors=False))
             for j in range(g.n)]
    return len(sources) == 1, roots, reach


@given(st.integers(1, 7).flatmap(lambda n: st.tuples(
    st.just(n), st.sets(st.tuples(st.integers(1, n), st.integers(1, n)).filter(lambda e: e[0] != e[1]), min_size=1))))
def test_small_graph_structure_agrees_with_csgraph(drawn) -> None:
    n, edges = drawn
    g = Digraph.from_edges([list(e) for e in sorted(edges)], n_agents=n)
    tree, roots, reach = _reference_structure(g)
    assert g.has_spanning_tree == tree
    assert np.array_equal(g.root_set, roots) and g.root_set.dtype == roots.dtype
    for j in range(n):
        assert np.array_equal(g.reachable_from(j), reach[j]) and g.reachable_from(j).dtype == reach[j].dtype


@given(st.lists(st.tuples(st.integers(1, 6), st.integers(1, 6), st.sampled_from([None, 1, 0.5, Fraction(1, 10), 2])), min_size=1, max_size=12))
def test_from_edges_builds_the_same_matrix_as_the_coo_construction(raw) -> None:
    import scipy.sparse as sp

    seen, edges = set(), []
    for j, i, w in raw:
        if i != j and (i, j) not in seen:
            seen.add((i, j))
            edges.append([j, i] if w is None else [j, i, w])
    if not edges:
        return
    try:
        g = Digraph.from_edges(edges)
    except CaseError:
        raise AssertionError(f"rejected {edges}")
    rows = [e[1] - 1 for e in edges]
    cols = [e[0] - 1 for e in edges]
    weights = [float(e[2]) if len(e) == 3 else 1.0 for e in edges]
    ref = sp.csr_matrix((weights, (rows, cols)), shape=(g.n, g.n))
    ref.sort_indices()
    a = g.adjacency
    for field in ("indptr", "indices", "data"):
        assert np.array_equal(getattr(a, field), getattr(ref, field)) and getattr(a, field).dtype == getattr(ref, field).dtype
    assert g.exact_weights == ({(e[1] - 1, e[0] - 1): Fraction(1, 10) for e in edges if len(e) == 3 and e[2] == Fraction(1, 10)} or None)
