"""theorems.strategies.graphs: digraphs with the promised roots and source groups, shrinking small."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import find, given
from hypothesis.errors import InvalidArgument
from hypothesis import strategies as st
from strategy_helpers import FIND

from sim import Digraph
from theorems.strategies import WEIGHTS, digraphs


@given(st.data())
def test_digraphs_have_a_spanning_tree_and_the_requested_roots(data: st.DataObject) -> None:
    roots = data.draw(st.sampled_from([None, 1, 2, (2, 4), (1, 12)]), label="roots")
    graph = data.draw(digraphs(max_agents=12, roots=roots), label="graph")
    lo, hi = (1, graph.n) if roots is None else (roots, roots) if isinstance(roots, int) else roots
    assert graph.has_spanning_tree
    assert lo <= len(graph.root_set) <= min(hi, graph.n)
    recv, send, weights = graph.edge_arrays
    assert set(weights.tolist()) <= set(WEIGHTS)
    is_root = np.isin(np.arange(graph.n), graph.root_set)
    assert not np.any(is_root[recv] & ~is_root[send]), "a non-root feeds the root set"
    again = Digraph.from_edges(graph.edges(), n_agents=graph.n)
    assert (again.adjacency != graph.adjacency).nnz == 0


@given(digraphs(max_agents=10, spanning_tree=False))
def test_digraphs_without_the_assumption_have_one_to_three_source_groups(graph: Digraph) -> None:
    assert 1 <= len(graph.source_components) <= 3
    assert graph.has_spanning_tree == (len(graph.source_components) == 1)


@given(digraphs(max_agents=10, strongly_connected=True))
def test_strongly_connected_digraphs_let_every_agent_reach_every_other(graph: Digraph) -> None:
    for j in range(graph.n):  # sim.Digraph's own reachability decides it
        assert len(graph.reachable_from(j)) == graph.n, f"agent {j + 1} does not reach every agent"
    assert len(graph.root_set) == graph.n


@pytest.mark.parametrize("option", [{"roots": 2}, {"spanning_tree": False}])
def test_strongly_connected_refuses_options_it_contradicts(option: dict[str, object]) -> None:
    with pytest.raises(InvalidArgument, match="strongly_connected"):
        digraphs(strongly_connected=True, **option)  # type: ignore[arg-type]


def test_digraphs_shrink_to_few_agents_and_edges() -> None:
    graph = find(digraphs(), lambda g: g.n >= 3, settings=FIND)
    assert graph.n == 3
    assert graph.edges() == [[1, 2], [1, 3]]
    ring = find(digraphs(max_agents=8, roots=3), lambda g: g.n >= 4, settings=FIND)
    assert ring.n == 4 and len(ring.root_set) == 3 and len(ring.edges()) == 4
    split = find(digraphs(max_agents=8, spanning_tree=False), lambda g: not g.has_spanning_tree, settings=FIND)
    assert split.n == 2 and split.adjacency.nnz == 0
    cycle = find(digraphs(strongly_connected=True), lambda g: g.n >= 3, settings=FIND)
    assert cycle.edges() == [[1, 2], [2, 3], [3, 1]]


def test_digraph_options_are_keyword_only() -> None:
    with pytest.raises(TypeError):
        digraphs(2, 5)  # type: ignore[misc]
