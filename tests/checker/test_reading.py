"""checker.reading: values read exactly and compared with the checker's own reading of the case."""

from __future__ import annotations

from decimal import Decimal
from typing import Any

import pytest
from flint import fmpq, fmpq_mat

from checker.rationals import Mismatch
from checker.reading import case_values, read_values, values_from_case

VALUES = {"A": [["1", "1"], ["0", "1"]], "BK": [["0", "0"], ["1/2", "3/2"]], "c": "13/20",
          "edges": [[1, 2, "1"], [2, 3, "1/2"]], "agents": 3}
CASE = {"agents": {"A": [[1, 1], [0, 1]], "B": [[0], [1]]}, "graph": {"edges": [[1, 2], [2, 3, Decimal("0.5")]]},
        "gain": {"K": [[Decimal("0.5"), Decimal("1.5")]], "c": Decimal("0.65")}}
ALL = ("A", "BK", "c", "edges", "agents")


def _taken(case: Any, values: dict[str, Any] = VALUES) -> tuple[str, ...]:
    return values_from_case(case, read_values(values, ALL), set(values))


def test_explicit_values_are_rederived_exactly() -> None:
    found, taken = case_values(CASE)
    assert taken == {} and found["c"] == fmpq(13, 20) and found["agents"] == 3
    assert found["BK"] == fmpq_mat([[0, 0], [fmpq(1, 2), fmpq(3, 2)]])
    assert _taken(CASE) == ()
    adjacency = {**CASE, "graph": {"adjacency": [[0, 0, 0], [1, 0, 0], [0, Decimal("0.5"), 0]]}}
    assert _taken(adjacency) == ()
    assert _taken({**CASE, "graph": {"edges": [[2, 3, Decimal("0.5")], [1, 2, 1]], "agents": 3}}) == ()
    assert _taken({**CASE, "gain": {**CASE["gain"], "c": "13/20"}}) == ()  # an exact string, as the engine writes one


@pytest.mark.parametrize(("case", "taken"), [
    ({**CASE, "agents": {"model": "rocket"}}, ("A: named model 'rocket'", "BK: named model 'rocket'")),
    ({**CASE, "gain": {"Q": "identity", "c": Decimal("0.65")}}, ("BK: DARE gain",)),
    ({**CASE, "graph": {"name": "random:3:1"}}, ("edges: named graph 'random:3:1'",)),
    ({**CASE, "leader": {"listeners": [1]}}, ("edges: a leader's augmented graph",)),
    (None, ("A: no case", "BK: no case", "c: no case", "edges: no case")),
])
def test_named_models_graphs_and_dare_gains_are_taken_and_said(case: Any, taken: tuple[str, ...]) -> None:
    assert _taken(case) == taken


def test_the_schemas_named_models_and_named_graphs_are_rederived() -> None:
    """The paper's models as printed and the unit-weight named graphs: nothing taken, and a value that differs from
    them is a mismatch."""
    oscillator = {"agents": {"model": "oscillator"}, "graph": {"name": "example-1"}, "gain": {"K": [[1, 2]], "c": 1}}
    values = {"A": [["0", "-1"], ["1", "0"]], "BK": [["0", "0"], ["1", "2"]], "c": "1",
              "edges": [[1, 2, "1"], [1, 4, "1"], [2, 1, "1"], [2, 3, "1"]], "agents": 4}
    assert _taken(oscillator, values) == ()
    for name, edges in (("path:3", [[1, 2, "1"], [2, 3, "1"]]), ("cycle:3", [[1, 2, "1"], [2, 3, "1"], [3, 1, "1"]]),
                        ("star:3", [[1, 2, "1"], [1, 3, "1"]]),
                        ("complete:3", [[j, i, "1"] for j in (1, 2, 3) for i in (1, 2, 3) if i != j])):
        assert _taken({**oscillator, "graph": {"name": name}}, {**values, "edges": edges, "agents": 3}) == ()
    with pytest.raises(Mismatch, match="values.edges: differ"):
        _taken({**oscillator, "graph": {"name": "path:4"}}, values)
    auv = {"agents": {"model": "auv-diving"}, "graph": {"name": "path:2"}, "gain": {"K": [[1, 0, 0, 0], [0, 1, 0, 0]]}}
    found, taken = case_values(auv)
    assert found["A"][0, 0] == fmpq(13, 20) and found["A"][0, 3] == fmpq(-19, 10000) and found["BK"][1, 0] == fmpq(-13, 100)
    assert "A" not in taken and "BK" not in taken


@pytest.mark.parametrize(("case", "message"), [
    ({**CASE, "gain": {**CASE["gain"], "c": Decimal("0.66")}}, r"values.c: expected 33/50 \(case.gain.c\); found 13/20"),
    ({**CASE, "agents": {"A": [[1, 1], [0, Decimal("1.01")]], "B": [[0], [1]]}}, "values.A: differs"),
    ({**CASE, "gain": {**CASE["gain"], "K": [[Decimal("0.5"), 1]]}}, "values.BK: differs"),
    ({**CASE, "graph": {"edges": [[1, 2], [2, 3]]}}, "values.edges: differ from the case's graph at the edge 2 -> 3"),
    ({**CASE, "graph": {"edges": [[1, 2], [2, 3, Decimal("0.5")], [3, 1]]}}, "edge 3 -> 1"),
    ({**CASE, "graph": {"edges": [[1, 2], [2, 3, Decimal("0.5")]], "agents": 4}}, "values.agents: expected 4"),
    ({**CASE, "graph": {"edges": [[1, 2], [1, 2]]}}, "repeats the edge 1 -> 2"),
    ({**CASE, "graph": {"edges": [[1, 2]], "name": "path:3"}}, "exactly one of"),
    ({**CASE, "gain": {**CASE["gain"], "K": [[1], [2]]}}, "case.gain.K: expected 1 rows"),
    ({**CASE, "gain": {**CASE["gain"], "c": "identity"}}, "case.gain.c: expected a finite number"),
    ({**CASE, "agents": [1]}, "case.agents: expected a table"),
    ([CASE], "case: expected an object or null"),
])
def test_a_value_the_case_contradicts_is_refused(case: Any, message: str) -> None:
    with pytest.raises(Mismatch, match=message):
        _taken(case)


@pytest.mark.parametrize(("values", "message"), [
    ({**VALUES, "K": [["1"]]}, "values.K: unknown key"),
    ({k: v for k, v in VALUES.items() if k != "c"}, "values.c: missing"),
    ({**VALUES, "agents": 0}, "values.agents: expected an integer >= 1"),
    ({**VALUES, "edges": [[1, 1, "1"]]}, r"values.edges\[1\]: expected an edge between two distinct agents"),
    ({**VALUES, "edges": [[1, 4, "1"]]}, "distinct agents of 1..3"),
    ({**VALUES, "edges": [[1, 2, "0"]]}, "a positive weight"),
    ({**VALUES, "edges": [[1, 2, "1"], [1, 2, "2"]]}, "each edge once"),
    ({**VALUES, "edges": [[1, 2]]}, r"values.edges\[1\]: expected \[from, to, weight\]"),
    ({**VALUES, "A": [["1", "2"]]}, "values.A: expected a square matrix"),
    ({**VALUES, "BK": [["1"]]}, "values.BK: expected a 2 x 2 matrix"),
    ("values", "values: expected an object"),
])
def test_malformed_values_are_refused(values: Any, message: str) -> None:
    with pytest.raises(Mismatch, match=message):
        read_values(values, ALL)
