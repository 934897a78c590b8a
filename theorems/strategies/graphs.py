"""Digraphs in the paper's convention (Assumption 1: a spanning tree, or not; or strongly connected)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from sim import Digraph

from ._common import bounds

__all__ = ["WEIGHTS", "digraphs"]

#: Edge weights, the first one (1) being the one examples shrink to.
WEIGHTS = (1.0, 0.5, 2.0, 1.5, 3.0)


def digraphs(
    *,
    min_agents: int = 2,
    max_agents: int = 30,
    roots: int | tuple[int, int] | None = None,
    weighted: bool = True,
    spanning_tree: bool = True,
    strongly_connected: bool = False,
) -> st.SearchStrategy[Digraph]:
    """Weighted digraphs in the paper's convention, built from explicit edge lists.

    With ``spanning_tree`` the root set (Lemma 1) is a strongly connected group of
    agents that nobody outside feeds: a directed cycle through them plus chords among
    them. Every other agent receives from one agent placed before it (a spanning tree)
    and possibly from further agents, never sending into the root set. Agent numbers are
    a drawn permutation of these positions, so roots are not always agents 1..k.

    Parameters
    ----------
    min_agents, max_agents : int
        Bounds on the number of agents N (``1 <= min_agents <= max_agents``).
    roots : int or (int, int), optional
        Exact number, or bounds, of root nodes (clipped to N); default any 1..N. Only
        with ``spanning_tree``.
    weighted : bool
        Draw weights from :data:`WEIGHTS`; otherwise every weight is 1.
    spanning_tree : bool
        Only graphs with a spanning tree (Assumption 1). With ``False``: graphs with one
        to three such source groups, so with or without a spanning tree.
    strongly_connected : bool
        Only strongly connected graphs (every agent reaches every other): the whole graph is
        the root set, a directed cycle through every agent plus chords. Implies a spanning
        tree; not with ``roots`` or ``spanning_tree=False``.

    Returns
    -------
    SearchStrategy[Digraph]
        Shrinks toward fewer agents, one root, a star from agent 1, weight 1.

    Examples
    --------
    >>> from hypothesis import find
    >>> find(digraphs(), lambda g: g.n >= 3).edges()
    [[1, 2], [1, 3]]
    >>> g = digraphs(roots=2).example()
    >>> len(g.root_set)
    2
    >>> find(digraphs(strongly_connected=True), lambda g: g.n >= 3).edges()
    [[1, 2], [2, 3], [3, 1]]
    """
    lo, hi = bounds((min_agents, max_agents), "(min_agents, max_agents)", 1)
    if strongly_connected and (roots is not None or not spanning_tree):
        what = f"roots={roots!r}" if roots is not None else "spanning_tree=False"
        raise InvalidArgument(f"Cannot have strongly_connected=True with {what}; every agent is a root")
    if roots is not None and not spanning_tree:
        raise InvalidArgument(f"Cannot have roots={roots!r} with spanning_tree=False; the roots are drawn")
    roots_lo, roots_hi = bounds(roots, "roots", 1) if roots is not None else (1, hi)
    if roots_lo > hi:
        raise InvalidArgument(f"Cannot have roots={roots!r} > max_agents={max_agents}")
    return _digraphs(max(lo, roots_lo), hi, roots_lo, roots_hi, weighted, spanning_tree, strongly_connected)


@st.composite
def _digraphs(draw: st.DrawFn, lo: int, hi: int, roots_lo: int, roots_hi: int, weighted: bool, spanning_tree: bool,
              strongly_connected: bool) -> Digraph:
    n = draw(st.integers(lo, hi))
    if strongly_connected:
        groups = [n]
    elif spanning_tree:
        groups = [draw(st.integers(roots_lo, min(roots_hi, n)))]
    else:
        groups = [draw(st.integers(1, n))]
        while len(groups) < 3 and sum(groups) < n and draw(st.booleans()):
            groups.append(draw(st.integers(1, n - sum(groups))))
    order = draw(st.permutations(range(n)))
    edges: dict[tuple[int, int], float] = {}

    def add(sender: int, receiver: int) -> None:
        if sender != receiver and (sender, receiver) not in edges:
            edges[sender, receiver] = draw(st.sampled_from(WEIGHTS)) if weighted else 1.0

    start = 0
    for size in groups:
        if size > 1:
            for p in range(size):
                add(start + p, start + (p + 1) % size)
            members = st.integers(start, start + size - 1)
            for a, b in draw(st.lists(st.tuples(members, members), max_size=size)):
                add(a, b)
        start += size
    for p in range(start, n):
        add(draw(st.integers(0, p - 1)), p)
    if start < n:
        for a, b in draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(start, n - 1)), max_size=n)):
            add(a, b)
    if not edges:
        return Digraph.from_adjacency(np.zeros((n, n)))
    table = [
        [order[a] + 1, order[b] + 1] if w == 1.0 else [order[a] + 1, order[b] + 1, w]
        for (a, b), w in edges.items()
    ]
    return Digraph.from_edges(table, n_agents=n)
