"""Cases from TOML, JSON and mappings: every kind of bad input gets its one-line error."""

from __future__ import annotations

import copy
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from case_files import CASE_FILES
from sim import Case, CaseError, load_case

BASE: dict[str, Any] = {
    "agents": {"model": "oscillator"},
    "graph": {"edges": [[2, 1], [2, 3], [3, 4], [4, 5]]},
    "gain": {"Q": "identity", "R": "identity", "c": 1.0},
    "attack": [{"agent": 3, "channel": "actuator", "signal": "sin"}],
    "run": {"steps": 10},
}


def _with(path: str, value: Any) -> dict[str, Any]:
    spec = copy.deepcopy(BASE)
    *parents, last = path.split(".")
    node = spec
    for p in parents:
        node = node[int(p)] if p.isdigit() else node.setdefault(p, {})
    if value is _DELETE:
        del node[last]
    else:
        node[last] = value
    return spec


_DELETE = object()


@pytest.mark.parametrize("path", CASE_FILES, ids=lambda p: p.name)
def test_every_example_loads(path: Path) -> None:
    case = load_case(path)
    assert case.graph.has_spanning_tree or case.leader is not None
    assert case.run.steps > 0


def test_decimal_input_is_kept_exact(tmp_path: Path) -> None:
    f = tmp_path / "c.toml"
    f.write_text('[agents]\nA = [[0.1]]\nB = [[1]]\n[graph]\nname = "path:2"\n[gain]\nK = [[0.3]]\nc = 1\n')
    case = load_case(f)
    assert case.model.A_exact == ((Fraction(1, 10),),)
    assert case.model.A[0, 0] == 0.1


def test_json_and_toml_give_the_same_case(tmp_path: Path) -> None:
    import json

    j = tmp_path / "c.json"
    j.write_text(json.dumps(BASE))
    a = load_case(j)
    b = Case.from_dict(BASE)
    assert np.array_equal(a.design.K, b.design.K)
    assert a.spec == b.spec


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        (_with("agents", {"A": [[1, 2]], "B": [[1]]}), "agents.A: has shape 1 x 2; expected a square n x n matrix"),
        (_with("agents", {"A": [[1, 0], [0, 1]], "B": [[1]]}), "agents.B: has 1 rows; expected 2 (the rows of A)"),
        (_with("agents.model", "rocket"), "agents.model: expected one of auv-diving, oscillator, single-integrator; found 'rocket'"),
        (_with("graph", {"edges": [[1, 2], [3, 4]]}), "graph: expected a digraph with a spanning tree (Assumption 1); found 2 groups"),
        (_with("graph", {"adjacency": [[0, -1], [1, 0]]}), "graph.adjacency[1][2]: expected a non-negative weight; found -1.0"),
        (_with("graph", {}), "graph: expected exactly one of adjacency, edges, name; found none"),
        (_with("gain.c", -1.0), "gain.c: expected a positive coupling gain; found -1.0"),
        (_with("gain.c", float("nan")), "gain.c: expected a finite real number; found nan"),
        (_with("gain.Q", [[1, 0], [0, 0]]), "gain.Q: expected a positive definite matrix; found smallest eigenvalue 0"),
        (_with("gain.K", [[1, 0]]), "gain: expected either K or Q and R (the DARE design (d7)-(d8)); found both"),
        (_with("gain", {"K": [[1, 0, 0]], "c": 1}), "gain.K: has shape 1 x 3; expected 1 x 2 (m x n)"),
        (_with("run.steps", 0), "run.steps: expected an integer >= 1; found 0"),
        (_with("run.x0", [[1, 2]]), "run.x0: has shape 1 x 2; expected 5 x 2 (N agents x n states)"),
        (_with("run.record", ["x", "u"]), "run.record: expected one of 'x', 'xc'"),
        (_with("compensator", {"theta": 0}), "compensator.theta: expected a positive number; found 0.0"),
        (_with("claims", {}), "claims: unknown key; expected one of: agents, graph, gain"),
        (_with("leader", {"listeners": [1]}), "leader.K0: missing; expected the leader's m x n feedback gain"),
        (_with("leader", {"K0": [[1, 1]], "listeners": [7]}), "leader.listeners: expected follower numbers in 1..5; found 7"),
        (_with("leader", {"K0": [[1, 1]], "listeners": [1], "sign": 2}), "leader.sign: expected 1 (u0 = K0 x0 + r, as printed) or -1"),
        (_with("gain", _DELETE), "gain: missing; a case needs [agents], [graph] and [gain]"),
    ],
)
def test_bad_input_names_the_field(spec: dict[str, Any], message: str) -> None:
    with pytest.raises(CaseError) as err:
        Case.from_dict(spec)
    text = str(err.value)
    assert text.startswith(message), text
    assert "\n" not in text


def test_leader_graph_must_reach_every_follower() -> None:
    spec = _with("leader", {"K0": [[1, 1]], "listeners": [1]})
    spec["graph"] = {"edges": [[2, 1], [2, 3], [3, 4], [4, 5]]}
    with pytest.raises(CaseError, match=r"^leader.listeners: expected a digraph with a spanning tree"):
        Case.from_dict(spec)  # agents 2..5 cannot be reached from the leader through agent 1


def test_a_paper_may_admit_digraphs_without_a_spanning_tree() -> None:
    from sim.case import validate_spec

    spec = _with("graph", {"edges": [[1, 2], [3, 4]]})
    with pytest.raises(CaseError, match=r"^graph: expected a digraph with a spanning tree"):
        validate_spec(spec, "case.toml")  # the schema's default: Assumption 1
    case = validate_spec(spec, "case.toml", spanning_tree=False)
    assert case.graph.n == 4 and not case.graph.has_spanning_tree
    led = _with("leader", {"K0": [[1, 1]], "listeners": [1]})
    assert Case.from_dict(led, spanning_tree=False).leader is not None  # the leader reaches agent 1 alone
    with pytest.raises(CaseError, match=r"^agents.model"):
        Case.from_dict(_with("agents.model", "no-such-model"), spanning_tree=False)  # every other field still checked


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[agents\nmodel = 1", "is not valid TOML"),
        ('[agents]\nmodel = "oscillator"\n[graph]\nname = "path:3"\n[gain]\nK = [[nan, 1]]\nc = 1', "gain.K[1][1]: expected a finite real number; found NaN"),
    ],
)
def test_bad_files(tmp_path: Path, text: str, message: str) -> None:
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(CaseError) as err:
        load_case(f)
    assert message in str(err.value)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(CaseError, match="cannot be read"):
        load_case(tmp_path / "nope.toml")


# ----------------------------------------------------------------- issue 9: hostile input
@pytest.mark.parametrize(
    ("spec", "message"),
    [
        (_with("graph.seed", 3), 'graph.seed: expected only beside name = "random:N" (it seeds that graph); found it beside edges'),
        (_with("graph", {"name": "path:5", "agents": 5}), "graph.agents: expected only beside edges (it sets the number of agents); found it beside name"),
        (_with("graph", {"name": "path:5", "seed": 1}), 'graph.seed: expected only beside name = "random:N"'),
        (_with("graph", {"name": "random:5:2", "seed": 1}), "graph.seed: expected the seed in graph.name or in graph.seed, not both"),
        (_with("leader", {"K0": [[1, 1]], "listeners": [2, 2]}), "leader.listeners: expected each follower once; found 2 twice"),
        (_with("leader", {"K0": [[1, 1]], "listeners": [2], "sign": True}), "leader.sign: expected 1 (u0 = K0 x0 + r, as printed) or -1"),
        (_with("leader", {"K0": [[1, 1]], "listeners": [2], "reference": {"signal": "const", "frequency": 2}}),
         "leader.reference.frequency: expected only amplitude, vector, start beside signal = 'const'"),
        (_with("attack.0.seed", 4), "attack[1].seed: expected only amplitude, frequency, phase, vector, start beside signal = 'sin'"),
        (_with("attack", [{"agent": 1, "signal": "random", "vector": [1]}]), "attack[1].vector: expected only amplitude, start, seed"),
        (_with("attack", [{"agent": 1, "signal": "const", "W": [[1]]}]), "attack[1].W: expected only amplitude, vector, start"),
        (_with("agents.model", []), "agents.model: expected one of auv-diving, oscillator, single-integrator; found []"),
        (_with("agents.model", {}), "agents.model: expected one of auv-diving, oscillator, single-integrator; found {}"),
        (_with("graph", {"name": "path:\u00b2"}), "graph.name: expected one of example-1"),
        (_with("graph", {"name": "random:1e22"}), "graph.name: expected one of example-1"),
        (_with("graph", {"name": "random:" + "9" * 30}), "graph.name: expected at most 1000000 agents in a named graph"),
        (_with("graph", {"name": "complete:5000"}), "graph.name: expected at most 10000000 edges in a named graph"),
        (_with("gain.c", 10**5000), "gain.c: expected an integer of at most 300 digits"),
    ],
)
def test_ignored_contradictory_and_hostile_fields_are_named(spec: dict[str, Any], message: str) -> None:
    with pytest.raises(CaseError) as err:
        Case.from_dict(spec)
    assert str(err.value).startswith(message), str(err.value)


def test_every_signal_kind_accepts_the_keys_it_uses() -> None:
    from sim.case import SIGNAL_USES

    tables = {
        "const": {"amplitude": 1, "vector": [1], "start": 2},
        "sin": {"amplitude": 1, "frequency": 0.5, "phase": 1, "vector": [1], "start": 2},
        "imp": {"amplitude": 1, "start": 2, "W": [[1]], "f0": [1], "C": [[1]]},
        "random": {"amplitude": 1, "start": 2, "seed": 7},
    }
    assert set(tables) == set(SIGNAL_USES)
    for kind, extra in tables.items():
        Case.from_dict(_with("attack", [{"agent": 1, "signal": kind, **extra}]))


_TOML_BASE = '[agents]\nmodel = "oscillator"\n[graph]\nname = "path:3"\n[gain]\nK = [[1, 0]]\n'


@pytest.mark.parametrize(
    ("name", "data", "message"),
    [
        ("ff.toml", b"\xff[agents]\n", "expected UTF-8 text; found the byte 0xff at offset 0"),
        ("latin1.toml", b"# caf\xe9\n" + _TOML_BASE.encode() + b"c = 1\n", "expected UTF-8 text; found the byte 0xe9"),
        ("utf16.toml", (_TOML_BASE + "c = 1\n").encode("utf-16"), "(a UTF-16 byte-order mark)"),
        ("deep.toml", b"x = " + b"[" * 5000 + b"]" * 5000 + b"\n", "expected tables and lists nested at most 32 deep"),
        ("deep.json", b'{"a": ' + b"[" * 5000 + b"]" * 5000 + b"}", "expected tables and lists nested at most 32 deep"),
        ("int.toml", (_TOML_BASE + "c = " + "9" * 5000 + "\n").encode(), "expected integers of at most 300 digits"),
        ("int.json", b'{"c": ' + b"9" * 5000 + b"}", "expected integers of at most 300 digits; found one of 5000"),
        ("top.json", b"[1, 2]", "expected a table at the top level; found list"),
        ("dup.json", b'{"graph": {}, "graph": {}}', "expected each key once in a JSON object; found 'graph' twice"),
    ],
)
def test_unreadable_files_name_the_file(tmp_path: Path, name: str, data: bytes, message: str) -> None:
    f = tmp_path / name
    f.write_bytes(data)
    with pytest.raises(CaseError) as err:
        load_case(f)
    assert err.value.field == str(f)
    assert message in str(err.value)


def test_values_past_the_limits_name_their_field_fast(tmp_path: Path) -> None:
    import time

    for value, field in (("1e400", "gain.c"), ("1e-999999999", "gain.c"), ("1e999999999", "gain.c")):
        f = tmp_path / "c.toml"
        f.write_text(_TOML_BASE + f"c = {value}\n")
        t0 = time.perf_counter()
        with pytest.raises(CaseError, match=f"^{field}: expected a magnitude between"):
            load_case(f)
        assert time.perf_counter() - t0 < 2
    j = tmp_path / "c.json"
    j.write_text('{"agents": {"model": "oscillator"}, "graph": {"name": "path:3"}, "gain": {"K": [[1, 0]], "c": 1e400}}')
    with pytest.raises(CaseError, match=r"^gain.c: expected a magnitude"):
        load_case(j)


def test_only_regular_files_are_read(tmp_path: Path) -> None:
    import os

    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    with pytest.raises(CaseError, match=r"fifo.toml: expected a regular file; found a FIFO"):
        load_case(fifo)  # no writer: must not block
    with pytest.raises(CaseError, match=r"^/dev/zero: expected a regular file; found a character device"):
        load_case("/dev/zero")
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    with pytest.raises(CaseError, match=r"folder.toml: expected a regular file; found a folder"):
        load_case(folder)


def test_files_past_the_size_limit_are_not_read(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import sim.case

    assert sim.case.MAX_FILE_BYTES == 10 * 2**20
    monkeypatch.setattr(sim.case, "MAX_FILE_BYTES", 100)
    f = tmp_path / "big.toml"
    f.write_text("# " + "x" * 200 + "\n")
    with pytest.raises(CaseError, match=r"big.toml: expected a case file of at most 100 bytes; found 203"):
        load_case(f)


def test_numeric_failures_inside_validation_name_the_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import sim.case

    def boom(spec: Any, spanning_tree: bool = True) -> Any:
        raise OverflowError("math range error")

    monkeypatch.setattr(sim.case.Case, "from_dict", staticmethod(boom))
    f = tmp_path / "c.toml"
    f.write_text(_TOML_BASE + "c = 1\n")
    with pytest.raises(CaseError) as err:
        load_case(f)
    assert err.value.field == str(f) and "OverflowError: math range error" in str(err.value)


def test_the_leader_graph_keeps_every_weight_exact() -> None:
    """augmented_graph carries the followers' decimal weights and the leader's, as written."""
    from sim import augmented_graph, parse_spec

    spec = parse_spec('[agents]\nmodel = "single-integrator"\n[graph]\nedges = [[1, 2, 0.3]]\n[gain]\nK = [[1]]\n'
                      'c = 0.5\n[leader]\nK0 = [[0.5]]\nlisteners = [1]\nweights = [0.1]\n', "case")
    case = Case.from_dict(spec)
    full = augmented_graph(case.graph, case.leader)
    assert full.exact_weights == {(2, 1): Fraction(3, 10), (1, 0): Fraction(1, 10)}
    assert full.adjacency[2, 1] == 0.3 and full.adjacency[1, 0] == 0.1


def test_the_augmented_graph_is_sparse_at_any_size_and_keeps_every_weight() -> None:
    """Leader -> listeners beside the followers' edges, weights (and exact weights) kept; at 100,000 agents
    it allocates O(edges), not an N x N matrix (which would be 80 GB)."""
    import tracemalloc

    from sim import augmented_graph

    small = Case.from_dict({"agents": {"model": "single-integrator"}, "graph": {"edges": [[1, 2, 0.5], [2, 3]]},
                            "gain": {"K": [[1.0]], "c": 1.0},
                            "leader": {"listeners": [1, 3], "weights": [2.0, 0.25], "K0": [[0.5]]}})
    g = augmented_graph(small.graph, small.leader)
    dense = g.adjacency.toarray()
    assert g.n == 4 and dense[2, 1] == 0.5 and dense[3, 2] == 1.0  # followers' edges shifted by one
    assert dense[1, 0] == 2.0 and dense[3, 0] == 0.25 and dense[2, 0] == 0 and dense[0].sum() == 0
    tracemalloc.start()
    big = Case.from_dict({"agents": {"model": "oscillator"}, "graph": {"name": "path:100000"},
                          "gain": {"K": [[0.1, 0.2]], "c": 1.0}, "leader": {"listeners": [1], "K0": [[0.1, 0.2]]}})
    tracemalloc.reset_peak()
    assert augmented_graph(big.graph, big.leader).n == 100_001
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 100e6
