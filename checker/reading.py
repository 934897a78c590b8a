"""``values`` read exactly, and compared with the checker's own reading of the case (step 0,
``values-from-case``).

What the case writes explicitly is re-derived: ``agents.A``, ``B K`` from ``agents.B`` and
``gain.K``, ``gain.c``, the graph from ``graph.edges`` (weight 1 when left out; ``graph.agents``
or the largest agent named) or ``graph.adjacency``; so are the case schema's named models
(:data:`NAMED_MODELS`, the paper's matrices as printed) and its named graphs ``example-1``,
``path:N``, ``cycle:N``, ``star:N`` and ``complete:N`` (unit weights). A random named graph, a DARE
gain (``gain.Q`` / ``gain.R``) and a leader's augmented graph are taken from ``values`` as given.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from flint import fmpq, fmpq_mat

from .algebra import Edges
from .rationals import Mismatch, describe, exact, integer, matrix, rows, show, written

#: The keys of ``values``.
VALUE_KEYS = ("A", "BK", "c", "edges", "agents")
#: The case schema's named models, ``(A, B)`` as the paper prints them: the AUV's diving subsystem (Sec. V-A),
#: the oscillator of eq. (d1), the single integrator of eq. (ex1).
NAMED_MODELS: dict[str, tuple[list[list[str]], list[list[str]]]] = {
    "auv-diving": ([["0.65", "0.54", "0.0", "-0.0019"], ["0.21", "1.48", "0.0", "-0.01"], ["0.83", "0.84", "1.0", "0.99"],
                    ["0.11", "1.21", "0.0", "0.99"]], [["0.08", "0.13"], ["-0.13", "0.20"], ["0.02", "0.09"], ["-0.07", "0.09"]]),
    "oscillator": ([["0", "-1"], ["1", "0"]], [["0"], ["1"]]),
    "single-integrator": ([["1"]], [["1"]]),
}
#: Most agents of a named graph the checker builds (the case schema's own cap is larger; past it: taken).
MAX_NAMED_AGENTS = 2000


@dataclass(frozen=True)
class Values:
    """The statement's exact inputs: ``A``, ``BK``, ``c`` (None when absent) and the graph."""

    agents: int
    edges: dict[tuple[int, int], fmpq]
    A: fmpq_mat | None
    BK: fmpq_mat | None
    c: fmpq | None


def read_values(values: Any, needed: tuple[str, ...]) -> Values:
    """``values`` as exact numbers, with the keys ``needed`` present."""
    if not isinstance(values, dict):
        raise Mismatch(f"values: expected an object; found {describe(values)}")
    unknown = sorted(set(values) - set(VALUE_KEYS))
    if unknown:
        raise Mismatch(f"values.{unknown[0]}: unknown key; expected some of {', '.join(VALUE_KEYS)}")
    for key in needed:
        if key not in values:
            raise Mismatch(f"values.{key}: missing; this statement needs {', '.join(needed)}")
    agents = integer(values.get("agents"), "values.agents", 1)
    edges = read_edges(values.get("edges"), agents)
    A = matrix(values["A"], "values.A") if "A" in values else None
    n = A.nrows() if A is not None else None
    if A is not None and A.ncols() != n:
        raise Mismatch(f"values.A: expected a square matrix; found {A.nrows()} x {A.ncols()}")
    BK = None
    if "BK" in values:
        first = rows(values["BK"], "values.BK")
        side = n if n is not None else len(first)
        BK = matrix(first, "values.BK", shape=(side, side))
    c = exact(values["c"], "values.c") if "c" in values else None
    return Values(agents, edges, A, BK, c)


def read_edges(value: Any, agents: int) -> dict[tuple[int, int], fmpq]:
    """``[from, to, weight]`` triples on agents ``1..agents`` (0-based ``(j, i)`` keys), weights > 0."""
    if not isinstance(value, list):
        raise Mismatch(f"values.edges: expected a list of [from, to, weight]; found {describe(value)}")
    edges: dict[tuple[int, int], fmpq] = {}
    for e, edge in enumerate(value):
        where = f"values.edges[{e + 1}]"
        if not isinstance(edge, list) or len(edge) != 3:
            raise Mismatch(f"{where}: expected [from, to, weight]; found {describe(edge)}")
        j, i = (integer(v, where, 1) - 1 for v in edge[:2])
        w = exact(edge[2], f"{where}[3]")
        if max(i, j) >= agents or i == j or w <= 0 or (j, i) in edges:
            raise Mismatch(f"{where}: expected an edge between two distinct agents of 1..{agents}, a positive "
                           f"weight, each edge once; found {describe(edge)}")
        edges[(j, i)] = w
    return edges


def _case_graph(graph: Any) -> tuple[int, dict[tuple[int, int], fmpq]] | str:
    """The agents and edges the case writes, or why they are taken from ``values``."""
    given = [k for k in ("edges", "adjacency", "name") if k in graph]
    if len(given) != 1:
        raise Mismatch(f"case.graph: expected exactly one of edges, adjacency, name; found {given or 'none'}")
    if given == ["name"]:
        return _named_graph(graph["name"])
    edges: dict[tuple[int, int], fmpq] = {}
    if given == ["adjacency"]:
        adjacency = matrix(graph["adjacency"], "case.graph.adjacency", written)
        for i in range(adjacency.nrows()):
            for j in range(adjacency.ncols()):
                if adjacency[i, j] != 0:
                    edges[(j, i)] = adjacency[i, j]
        return adjacency.nrows(), edges
    listed = graph["edges"]
    if not isinstance(listed, list):
        raise Mismatch(f"case.graph.edges: expected a list of [from, to] or [from, to, weight]; found {describe(listed)}")
    for e, edge in enumerate(listed):
        where = f"case.graph.edges[{e + 1}]"
        if not isinstance(edge, list) or len(edge) not in (2, 3):
            raise Mismatch(f"{where}: expected [from, to] or [from, to, weight]; found {describe(edge)}")
        j, i = (integer(v, where, 1) - 1 for v in edge[:2])
        if (j, i) in edges:
            raise Mismatch(f"{where}: repeats the edge {j + 1} -> {i + 1}")
        edges[(j, i)] = written(edge[2], f"{where}[3]") if len(edge) == 3 else fmpq(1)
    largest = max((max(p) + 1 for p in edges), default=0)
    agents = integer(graph["agents"], "case.graph.agents", 1) if "agents" in graph else largest
    return agents, edges


def _named_graph(name: Any) -> tuple[int, dict[tuple[int, int], fmpq]] | str:
    """A named graph's agents and unit-weight edges (``(sender, receiver)``, 0-based), or why it is taken."""
    one = fmpq(1)
    if name == "example-1":  # 1 <-> 2, 2 -> 3, 1 -> 4: Example 1's equations (ex2a)-(ex2d)
        return 4, {(1, 0): one, (0, 1): one, (1, 2): one, (0, 3): one}
    kind, _, size = name.partition(":") if isinstance(name, str) else ("", "", "")
    if kind not in ("path", "cycle", "star", "complete") or not (size.isascii() and size.isdigit()) \
            or not 2 <= int(size) <= MAX_NAMED_AGENTS:
        return f"named graph {describe(name)}"
    n = int(size)
    pairs = {"path": [(j, j + 1) for j in range(n - 1)], "cycle": [(j, (j + 1) % n) for j in range(n)],
             "star": [(0, i) for i in range(1, n)],
             "complete": [(j, i) for j in range(n) for i in range(n) if i != j]}[kind]
    return n, {p: one for p in pairs}


def _table(case: dict[str, Any], key: str) -> dict[str, Any]:
    table = case.get(key, {})
    if not isinstance(table, dict):
        raise Mismatch(f"case.{key}: expected a table; found {describe(table)}")
    return table


def case_values(case: Any) -> tuple[dict[str, Any], dict[str, str]]:
    """The values the case writes explicitly (by key), and why each other value is taken as given."""
    if case is None:
        return {}, {key: "no case" for key in VALUE_KEYS}
    if not isinstance(case, dict):
        raise Mismatch(f"case: expected an object or null; found {describe(case)}")
    found: dict[str, Any] = {}
    taken: dict[str, str] = {}
    agents, gain = _table(case, "agents"), _table(case, "gain")
    model = NAMED_MODELS.get(agents["model"]) if isinstance(agents.get("model"), str) else None
    if "A" in agents:
        found["A"] = matrix(agents["A"], "case.agents.A", written)
    elif model is not None:
        found["A"] = matrix(model[0], "the named model's A", written)
    else:
        taken["A"] = f"named model {describe(agents['model'])}" if "model" in agents else "not in the case"
    B_written = agents["B"] if "B" in agents else model[1] if model is not None else None
    if "Q" in gain or "R" in gain:
        taken["BK"] = "DARE gain"
    elif B_written is not None and "K" in gain:
        B, K = matrix(B_written, "case.agents.B", written), matrix(gain["K"], "case.gain.K", written)
        if B.ncols() != K.nrows():
            raise Mismatch(f"case.gain.K: expected {B.ncols()} rows (the columns of B); found {K.nrows()}")
        found["BK"] = B * K
    else:
        taken["BK"] = taken["A"] if "model" in agents else "not in the case"
    if "c" in gain:
        found["c"] = written(gain["c"], "case.gain.c")
    else:
        taken["c"] = "not in the case"
    graph = _table(case, "graph")
    derived = "a leader's augmented graph" if "leader" in case else _case_graph(graph) if graph else "not in the case"
    if isinstance(derived, str):
        taken["edges"] = taken["agents"] = derived
    else:
        found["agents"], found["edges"] = derived
    return found, taken


def _same_matrix(mine: fmpq_mat, given: fmpq_mat | None) -> bool:
    return given is not None and (mine.nrows(), mine.ncols()) == (given.nrows(), given.ncols()) and mine == given


def values_from_case(case: Any, values: Values, present: set[str]) -> tuple[str, ...]:
    """Compare ``values`` with the case; return what was taken from the engine, ``"key: why"`` each."""
    found, taken = case_values(case)
    for key in ("A", "BK"):
        if key in found and key in present and not _same_matrix(found[key], getattr(values, key)):
            raise Mismatch(f"values.{key}: differs from the case's ({'agents.A' if key == 'A' else 'agents.B times gain.K'})")
    if "c" in found and "c" in present and found["c"] != values.c:
        raise Mismatch(f"values.c: expected {show(found['c'])} (case.gain.c); found {show(values.c or fmpq(0))}")
    if "agents" in found:
        if found["agents"] != values.agents:
            raise Mismatch(f"values.agents: expected {found['agents']} (the case's graph); found {values.agents}")
        edges: Edges = found["edges"]
        if dict(edges) != values.edges:
            extra = sorted(set(values.edges) ^ set(edges)) or sorted(p for p in edges if edges[p] != values.edges[p])
            j, i = extra[0]
            raise Mismatch(f"values.edges: differ from the case's graph at the edge {j + 1} -> {i + 1}")
    return tuple(f"{key}: {why}" for key, why in taken.items() if key in present and key != "agents")
