"""The paper's hypotheses: S(k) of eq. (20c), Theorem 4's single integrators, the readings of "compromised"."""

from __future__ import annotations

from decimal import Decimal

from hypothesis import given

from theorems.instances import CaseInstance
from theorems.papers.mustafa_modares.fixtures import attacked_designs
from theorems.papers.mustafa_modares.hypotheses import (
    COMPROMISED,
    FROM_LAUNCH,
    GENERATED_READINGS,
    NON_ROOT,
    READINGS,
    ROOT_READING,
    ROOT_READINGS,
    SINGLE_ATTACK,
    compromised_by_reading,
    constant_attack,
    constant_readings,
    imp_based,
    imp_readings,
    kinds_with_readings,
    on_root,
    reading_kind,
    reading_kinds,
    root_readings,
    s_nonzero,
    single_integrators_unit_gain,
)

EXAMPLE_1 = {"agents": {"model": "single-integrator"}, "graph": {"name": "example-1"}, "gain": {"K": [[1.0]], "c": 1.0}}


def _with(base: dict, *tables: dict) -> CaseInstance:
    return CaseInstance.parse({**base, "attack": list(tables)})


def _design(spec: dict) -> CaseInstance:
    return CaseInstance.parse(spec)


def test_s_is_zero_off_the_roots_and_for_sensor_attacks_on_roots() -> None:
    assert s_nonzero(_with(EXAMPLE_1, {"agent": 1, "signal": "const"}))
    assert not s_nonzero(_with(EXAMPLE_1, {"agent": 3, "signal": "const"}))
    assert not s_nonzero(_with(EXAMPLE_1, {"agent": 1, "channel": "sensor", "signal": "const"}))  # r^T Lhat = 0
    # two roots (p_1 = p_2 = 1/2) with opposite constant attacks: S(k) = 0 exactly
    assert not s_nonzero(_with(EXAMPLE_1, {"agent": 1, "signal": "const"}, {"agent": 2, "signal": "const", "amplitude": -1.0}))


def test_single_integrators_need_c_K_equal_to_one() -> None:
    assert single_integrators_unit_gain(_design(EXAMPLE_1))
    assert single_integrators_unit_gain(_design({**EXAMPLE_1, "gain": {"K": [[0.5]], "c": 2.0}}))
    assert not single_integrators_unit_gain(_design({**EXAMPLE_1, "gain": {"K": [[0.5]], "c": 1.0}}))
    assert single_integrators_unit_gain(_design({**EXAMPLE_1, "agents": {"A": [[Decimal("1.0")]], "B": [[1]]}}))


def test_one_table_is_counted_on_the_parsed_case() -> None:
    assert SINGLE_ATTACK.holds(_with(EXAMPLE_1, {"agent": [1, 2], "signal": "const"}))
    assert not SINGLE_ATTACK.holds(_with(EXAMPLE_1, {"agent": 1, "signal": "const"}, {"agent": 2, "signal": "sin"}))
    # one table written as a TOML [attack] table (a dict, not a list of one) is one table too
    assert SINGLE_ATTACK.holds(_design({**EXAMPLE_1, "attack": {"agent": 1, "signal": "const", "amplitude": 2.0}}))


def test_a_sensor_attack_injects_into_the_out_neighbours() -> None:
    path = {"agents": {"model": "single-integrator"}, "graph": {"name": "path:3"}, "gain": {"K": [[1.0]], "c": 1.0}}
    readings = compromised_by_reading(_with(path, {"agent": 2, "channel": "sensor", "signal": "const"}))
    assert readings == {"Def. 2": (1,), "eq. (10)": (1, 2)}  # agent 3 receives the corrupted x_2^c
    no_coupling = {"agents": {"A": [[0.5]], "B": [[0.0]]}, "graph": {"edges": [[1, 2]]}, "gain": {"K": [[0.0]], "c": 1.0}}
    assert compromised_by_reading(_with(no_coupling, {"agent": 1, "channel": "sensor", "signal": "const"})) == {
        "Def. 2": (0,), "eq. (10)": ()}


def test_failure_kinds_name_the_readings_strongest_first() -> None:
    assert reading_kinds() == ("both readings", "Def. 2 reading only", "eq. (10) reading only")
    assert reading_kind(list(READINGS)) == "both readings"
    assert reading_kind(["eq. (10)"], "no deviation, ") == "no deviation, eq. (10) reading only"
    assert all(reading_kind(list(r)) in reading_kinds() for r in (READINGS[:1], READINGS[1:], READINGS))


@given(attacked_designs(max_tables=2))
def test_the_drawn_attacks_compromise_every_agent_they_name(spec: dict) -> None:
    inst = CaseInstance.parse(spec)
    assert COMPROMISED.holds(inst)
    assert set(compromised_by_reading(inst)["Def. 2"]) == {int(a) - 1 for t in spec["attack"]
                                                            for a in (t["agent"] if isinstance(t["agent"], list)
                                                                      else [t["agent"]])}


SI3 = {"agents": {"A": [[1.0]], "B": [[1.0]]}, "graph": {"edges": [[1, 2], [2, 1], [2, 3]], "agents": 3},
       "gain": {"K": [[0.6180339887498948]], "c": 3.0}}


def test_root_node_is_the_graphs_root_set_not_s() -> None:
    """A sensor attack on a root has S(k) = 0 but is on a root; attacks on two roots can cancel in S."""
    sensor = _with(SI3, {"agent": 1, "channel": "sensor", "signal": "const"})
    assert on_root(sensor) and root_readings(sensor) == (ROOT_READING,)
    cancel = _with(SI3, {"agent": 1, "signal": "const"}, {"agent": 2, "signal": "const", "amplitude": -1.0})
    assert root_readings(cancel) == (ROOT_READING,)
    assert root_readings(_with(SI3, {"agent": 1, "signal": "const"})) == ROOT_READINGS
    assert not on_root(_with(SI3, {"agent": 3, "signal": "const"})) and NON_ROOT.holds(_with(SI3, {"agent": 3, "signal": "const"}))


def test_imp_and_constant_are_decided_on_values_whatever_wrote_them() -> None:
    for table in ({"signal": "const"}, {"signal": "imp", "W": [[1]], "f0": [1]},
                  {"signal": "sin", "frequency": 0.0, "phase": 1.0}):
        inst = _with(EXAMPLE_1, {"agent": 1, **table})
        assert constant_readings(inst) == GENERATED_READINGS and imp_readings(inst) == GENERATED_READINGS, table
    late = _with(EXAMPLE_1, {"agent": 1, "signal": "const", "start": 3})
    assert constant_readings(late) == (FROM_LAUNCH,) and imp_readings(late) == (FROM_LAUNCH,)
    impulse = _with(EXAMPLE_1, {"agent": 1, "signal": "const"}, {"agent": 1, "signal": "const", "amplitude": -1.0, "start": 1})
    assert not imp_based(impulse) and not constant_attack(impulse)
    assert not imp_based(_with(EXAMPLE_1, {"agent": 1, "signal": "random"}))


def test_exact_values_decide_and_a_20th_digit_moves_the_verdict_to_its_side() -> None:
    """1 - 0.99999999999999999999 is 1e-20 exactly: a constant attack; as a float it is 1 - 1 = 0: no attack."""
    exact = _with(EXAMPLE_1, {"agent": 1, "signal": "const"},
                  {"agent": 1, "signal": "const", "amplitude": Decimal("-0.99999999999999999999")})
    assert constant_attack(exact) and exact.compromised == (0,)
    assert _with(EXAMPLE_1, {"agent": 1, "signal": "const"}, {"agent": 1, "signal": "const", "amplitude": -1.0}).signals == ()
    assert constant_attack(_with(EXAMPLE_1, {"agent": 1, "signal": "const", "amplitude": Decimal("0.1")}))
    assert constant_attack(_with(EXAMPLE_1, {"agent": 1, "signal": "const", "amplitude": 0.1}))


def test_kinds_by_reading_are_ordered_strongest_first() -> None:
    kinds = kinds_with_readings((), ROOT_READINGS, GENERATED_READINGS)
    assert kinds[0] == "refuted" and len(set(kinds)) == len(kinds) == 9
    assert kinds.index(f"{ROOT_READING} only") < kinds.index(f"{ROOT_READING} only, {FROM_LAUNCH} only")
