"""Several [[attack]] tables: the exact long-run decision against the reference simulator."""

from __future__ import annotations

from collections import Counter
from decimal import Decimal
from fractions import Fraction
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from case_files import SCENARIOS
from sim import Case, load_case
from theorems.linear import (
    _run,
    _run_resilient,
    agent_output,
    agrees,
    attack_response,
    cross_check,
    decide,
    decide_resilient,
    resilient_response,
    simulated_behaviour,
    simulated_behaviours,
    simulated_resilient_behaviour,
)
from theorems.strategies import agent_models, attacks, coupling_gains, dare_gains, digraphs
from verify import to_fmpq_mat
from verify.exact import to_float
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, UNDECIDED

EXAMPLE_1 = {"agents": {"model": "single-integrator"}, "graph": {"name": "example-1"}, "gain": {"K": [[1.0]], "c": 1.0}}
OSCILLATOR = {"agents": {"model": "oscillator"}, "graph": {"edges": [[1, 2], [2, 1], [2, 3], [3, 4]]},
              "gain": {"Q": "identity", "R": "identity", "c": 1.0}}


def _case(base: dict[str, Any], *tables: dict[str, Any]) -> Case:
    return Case.from_dict({**base, "attack": list(tables)})


def _exact(case: Case, agent: int, from_rest: bool = True) -> str:
    return attack_response(case, agent_output(case, agent), from_rest).behaviour


def _const(agent: int, amplitude: float = 1.0, start: int = 0, **extra: Any) -> dict[str, Any]:
    return {"agent": agent, "signal": "const", "amplitude": amplitude, "start": start, **extra}


# ------------------------------------------------------------------ deterministic cases


def test_two_opposite_constant_attacks_on_one_agent_cancel() -> None:
    case = _case(EXAMPLE_1, _const(1), _const(1, -1.0))
    assert [_exact(case, i) for i in range(4)] == [CONVERGES] * 4
    assert all(s.behaviour == CONVERGES for s in simulated_behaviours(case, [agent_output(case, i) for i in range(4)], True))


def test_opposite_constant_attacks_with_different_starts_leave_a_finite_pulse() -> None:
    case = _case(EXAMPLE_1, _const(1, start=2), _const(1, -1.0, start=5))
    # three steps of input into the integrators' consensus mode: a bounded, nonzero limit
    assert [_exact(case, i) for i in range(4)] == [BOUNDED] * 4
    assert agrees(attack_response(case, agent_output(case, 0), True), simulated_behaviour(case, agent_output(case, 0), True))


def test_an_imp_attack_on_a_root_of_single_integrators_is_unbounded() -> None:
    case = _case(EXAMPLE_1, {"agent": 1, "signal": "imp", "W": [[1.0]], "f0": [1.0], "start": 3},
                 _const(3, 0.5, start=1))
    for i in range(4):
        run = attack_response(case, agent_output(case, i), True)
        assert run.behaviour == UNBOUNDED
        assert agrees(run, simulated_behaviour(case, agent_output(case, i), True))


def test_a_constant_attack_on_a_non_root_is_bounded_but_not_convergent() -> None:
    case = _case(EXAMPLE_1, _const(3), {"agent": 4, "channel": "sensor", "signal": "const", "amplitude": 2.0, "start": 4})
    assert not {int(a) for a in case.graph.root_set} & {2, 3}
    for i in range(4):
        run = attack_response(case, agent_output(case, i), True)
        assert run.behaviour in (BOUNDED, CONVERGES)
        assert agrees(run, simulated_behaviour(case, agent_output(case, i), True))
    assert _exact(case, 2) == BOUNDED  # the attacked agent itself settles away from the others


def test_different_starts_are_propagated_exactly() -> None:
    alternating = {"agent": 1, "signal": "imp", "W": [[-1.0]], "f0": [1.0]}
    late = {**alternating, "amplitude": -1.0}
    # from their common start on, (-1)^k and -(-1)^(k - s) cancel (s even) or add (s odd);
    # before it, the pulse 1, -1, 1, ... enters the integrators' consensus mode
    cases = {
        (0, 1): BOUNDED,  # 2 (-1)^k from step 1 on
        (0, 2): CONVERGES,  # pulse 1, -1: the consensus mode receives 0 in total
        (0, 3): BOUNDED,  # pulse 1, -1, 1: a nonzero limit
        (2, 2): CONVERGES,  # the same signal twice, opposite: nothing
    }
    for (s1, s2), expected in cases.items():
        case = _case(EXAMPLE_1, {**alternating, "start": s1}, {**late, "start": s2})
        run = attack_response(case, agent_output(case, 0), True)
        assert run.behaviour == expected, (s1, s2, run.detail)
        assert agrees(run, simulated_behaviour(case, agent_output(case, 0), True))


def test_sinusoids_of_one_frequency_cancel_and_a_sinusoid_does_not_cancel_a_resonance() -> None:
    sine = {"agent": 1, "signal": "sin", "frequency": 0.5, "phase": 0.25}
    assert [_exact(_case(EXAMPLE_1, sine, {**sine, "amplitude": -1.0}), i) for i in range(4)] == [CONVERGES] * 4
    mixed = _case(EXAMPLE_1, sine, _const(2, start=3))
    assert [_exact(mixed, i) for i in range(4)] == [UNBOUNDED] * 4  # k grows; a sinusoid cannot cancel it
    bounded = _case(EXAMPLE_1, sine, _const(3, start=3))
    assert [_exact(bounded, i) for i in range(4)] == [BOUNDED] * 4


def test_random_tables_are_bounded_inputs_and_a_shared_seed_is_one_source() -> None:
    noise = {"agent": 1, "signal": "random", "seed": 7}
    case = _case(EXAMPLE_1, noise, {**noise, "amplitude": -1.0})
    assert _exact(case, 0) == CONVERGES  # the same draws, opposite signs: nothing enters
    assert simulated_behaviour(case, agent_output(case, 0), True).behaviour == CONVERGES
    walk = _case(EXAMPLE_1, noise, {**noise, "seed": 8, "agent": 3})
    run = attack_response(walk, agent_output(walk, 3), True)
    assert run.behaviour == UNBOUNDED  # a random walk along the consensus mode
    assert agrees(run, simulated_behaviour(walk, agent_output(walk, 3), True))
    calm = _case(EXAMPLE_1, {**noise, "agent": 3})
    assert _exact(calm, 2) == BOUNDED and _exact(calm, 0) == CONVERGES  # a non-root: a stable filter of the noise
    assert _exact(calm, 2, from_rest=False) == BOUNDED  # the consensus mode from x0 stays bounded


def test_oscillators_mixed_tables_agree_with_the_simulator() -> None:
    case = _case(OSCILLATOR, {"agent": 1, "signal": "sin", "frequency": 0.5, "start": 2},
                 {"agent": 3, "channel": "sensor", "signal": "const", "start": 4},
                 {"agent": 2, "signal": "imp", "W": [[0.0, -1.0], [1.0, 0.0]], "f0": [1.0, 0.0], "C": [[1.0, 0.0]]})
    outputs = [agent_output(case, i) for i in range(4)]
    exact = [attack_response(case, C, True) for C in outputs]
    assert [r.behaviour for r in exact] == [UNBOUNDED] * 4  # the imp attack on a root resonates
    assert all(agrees(e, s) for e, s in zip(exact, simulated_behaviours(case, outputs, True)))


def test_simulator_check_rejects_what_it_does_not_model() -> None:
    case = Case.from_dict({**OSCILLATOR, "compensator": {"theta": 0.5}})
    with pytest.raises(ValueError, match="compensator"):
        simulated_behaviour(case, agent_output(case, 0), True)


# ------------------------------------------------------------------- property: many tables

#: sin and random first: hypothesis favours the first choices, and const/imp tables are the easy ones
KINDS = ("sin", "random", "imp", "const")


@st.composite
def attacked_cases(draw: st.DrawFn) -> Case:
    """Marginal agents, a DARE gain, c inside the admissible set, one to three attack tables."""
    model = draw(agent_models(n=(1, 2), m=(1, 2), kind="marginal"))
    graph = draw(digraphs(min_agents=2, max_agents=4))
    gain = draw(dare_gains(model))
    c = draw(coupling_gains(model, gain.K, graph, inside=True))
    fewest = draw(st.sampled_from((2, 1, 3)))
    tables = draw(attacks(graph.n, model.n, model.m, graph=graph, kinds=KINDS, A=model.A, min_tables=fewest, max_tables=3))
    spec = {"agents": {"A": model.A.tolist(), "B": model.B.tolist()},
            "graph": {"edges": graph.edges(), "agents": graph.n} if graph.edges() else {"adjacency": [[0.0]]},
            "gain": {"K": gain.K.tolist(), "c": c}, "attack": tables,
            "run": {"seed": draw(st.integers(0, 2**16 - 1))}}
    return Case.from_dict(spec)


def _tally() -> dict[str, Any]:
    return {"examples": 0, "outputs": 0, "exact_undecided": 0, "simulated_undecided": 0, "agreed": 0,
            "tables": Counter(), "kinds": Counter(), "behaviours": Counter()}


def _agreement(tally: dict[str, Any]) -> Any:
    @given(attacked_cases(), st.booleans())
    def check(case: Case, from_rest: bool) -> None:
        outputs = [agent_output(case, i) for i in range(case.graph.n)]
        exact = [attack_response(case, C, from_rest) for C in outputs]
        simulated = simulated_behaviours(case, outputs, from_rest)
        tally["examples"] += 1
        tally["tables"][len(case.attacks)] += 1
        tally["kinds"].update(f"{a.signal.kind}/{a.channel}" for a in case.attacks)
        for i, (e, s) in enumerate(zip(exact, simulated)):
            tally["outputs"] += 1
            tally["behaviours"][e.behaviour] += 1
            if e.behaviour == UNDECIDED:
                tally["exact_undecided"] += 1
            elif s.behaviour == UNDECIDED:
                tally["simulated_undecided"] += 1  # a near-resonance or a beat the horizon cannot resolve
            else:
                assert agrees(e, s), f"agent {i + 1}: exact {e.behaviour} ({e.detail}), simulated {s}"
                tally["agreed"] += 1

    return check


@pytest.mark.slow
def test_exact_decision_agrees_with_the_simulator_on_drawn_cases() -> None:
    """Every decided agent output agrees with the simulator; UNDECIDED (exact or simulated) is rare."""
    tally = _tally()
    _agreement(tally)()
    print(tally)
    assert sum(n for k, n in tally["tables"].items() if k > 1) > tally["examples"] / 3  # mostly several tables
    assert tally["agreed"] > 0
    assert tally["exact_undecided"] < tally["outputs"] / 4
    assert tally["simulated_undecided"] < tally["outputs"] / 4


@pytest.mark.parametrize("name", ["oscillator-attack-2", "oscillator-attack-3", "auv-attack-2", "auv-attack-3"])
def test_paper_cases_with_and_without_a_leader_agree(name: str) -> None:
    case = load_case(SCENARIOS / f"{name}.toml")
    outputs = [agent_output(case, i) for i in range(case.graph.n)]
    for from_rest in (True, False):
        exact = [attack_response(case, C, from_rest) for C in outputs]
        assert all(agrees(e, s) for e, s in zip(exact, simulated_behaviours(case, outputs, from_rest)))


# ------------------------------------------------------------ the resilient protocol (d9)-(d11a)

ROTATION_RESILIENT = {"agents": {"A": [[0.0, -1.0], [1.0, 0.0]], "B": [[1.0], [0.0]]},
                      "graph": {"edges": [[1, 2]], "agents": 2},
                      "gain": {"Q": "identity", "R": "identity", "c": 4.366025}, "compensator": {"theta": 0.05}}
STABLE_RESILIENT = {"agents": {"A": [[0.5]], "B": [[1.0]]}, "graph": {"edges": [[1, 2], [2, 1]], "agents": 2},
                    "gain": {"K": [[0.5]], "c": 1.0}, "compensator": {"theta": 0.05}}


def test_resilient_sensor_columns_are_the_loops_own() -> None:
    from fractions import Fraction

    from theorems.linear import resilient_inputs
    from verify.loop import exact_loop_laplacian, exact_resilient_loop

    table = {"agent": 1, "channel": "sensor", "signal": "const", "vector": [1.0, -2.0], "amplitude": 0.5}
    case = _case(ROTATION_RESILIENT, table)
    loop = exact_resilient_loop(case.design, exact_loop_laplacian(case))
    column = resilient_inputs(case).exosystems[0][1].E
    assert column == loop.E_sensor * to_fmpq_mat([[Fraction(1, 2)], [-1], [0], [0]])  # x^a of agent 1, stacked
    assert resilient_inputs(case).M == to_fmpq_mat(loop.M)


def test_resilient_opposite_tables_cancel_and_several_tables_agree_with_the_simulator() -> None:
    sine = {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5, "phase": 0.2, "start": 3}
    case = _case(ROTATION_RESILIENT, sine, {**sine, "amplitude": -1.0})
    assert resilient_response(case).behaviour == CONVERGES
    assert simulated_resilient_behaviour(case).behaviour == CONVERGES
    mixed = _case(ROTATION_RESILIENT, sine, _const(1, start=2), {"agent": 1, "signal": "random", "seed": 3})
    run = resilient_response(mixed)
    assert run.behaviour == UNBOUNDED  # the random table walks along A's modes on the consensus direction
    assert agrees(run, simulated_resilient_behaviour(mixed))
    calm = _case(ROTATION_RESILIENT, sine, _const(2, start=2))
    assert agrees(resilient_response(calm), simulated_resilient_behaviour(calm))
    assert resilient_response(calm).behaviour == BOUNDED


def test_resilient_compensator_start_is_minded() -> None:
    late = {**ROTATION_RESILIENT, "compensator": {"theta": 0.05, "start": 30}}
    for tables in ([_const(1)], [_const(1, start=40), {"agent": 1, "signal": "imp", "W": [[-1.0]], "f0": [1.0], "start": 10}]):
        case = _case(late, *tables)
        assert agrees(resilient_response(case), simulated_resilient_behaviour(case))
    early_sine = _case(late, {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5})
    run = resilient_response(early_sine)
    assert run.behaviour == UNDECIDED and "before the compensator" in run.detail  # A's modes never decay
    stable = _case({**STABLE_RESILIENT, "compensator": {"theta": 0.05, "start": 30}},
                   {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5})
    assert resilient_response(stable).behaviour == BOUNDED  # the free response decays: decided
    assert agrees(resilient_response(stable), simulated_resilient_behaviour(stable))


def test_resilient_simulation_does_not_count_growth_from_rounding() -> None:
    # theta = 0.4 leaves a disagreement mode outside the circle; an attack on both agents alike never reaches it
    spec = {"agents": {"A": [[-1.0]], "B": [[1.0]]}, "graph": {"edges": [[1, 2, 1.5], [2, 1]], "agents": 2},
            "gain": {"Q": "identity", "R": "identity", "c": 2.380031}, "compensator": {"theta": 0.4}}
    case = _case(spec, {"agent": [1, 2], "signal": "sin", "frequency": 0.5, "start": 4})
    assert resilient_response(case).behaviour == BOUNDED
    assert simulated_resilient_behaviour(case).behaviour == UNDECIDED  # floats excite it from 1e-16
    reached = _case(spec, {"agent": 1, "signal": "sin", "frequency": 0.5, "start": 4})
    assert resilient_response(reached).behaviour == UNBOUNDED
    assert simulated_resilient_behaviour(reached).behaviour == UNBOUNDED


def test_resilient_sensor_input_needs_t0() -> None:
    spec = {"agents": {"A": [[0.5]], "B": [[1.0, 1.0]]}, "graph": {"edges": [[1, 2], [2, 1]], "agents": 2},
            "gain": {"K": [[1.0], [-1.0]], "c": 1.0}, "compensator": {"theta": 0.05}}  # B K = 0, K != 0
    run = resilient_response(_case(spec, {"agent": 1, "channel": "sensor", "signal": "const"}))
    assert run.behaviour == UNDECIDED and "T0" in run.detail
    actuator = _case(spec, _const(1))  # only a sensor input needs the lift
    assert resilient_response(actuator).behaviour == BOUNDED
    assert agrees(resilient_response(actuator), simulated_resilient_behaviour(actuator))


def test_cross_check_routes_each_decision_to_its_protocol() -> None:
    standard = _case(EXAMPLE_1, _const(1))
    decisions = [decide(standard, agent_output(standard, i), True, f"x_{i + 1}") for i in range(4)]
    assert cross_check(standard, decisions).agreed == 4
    resilient = _case(ROTATION_RESILIENT, _const(1), _const(2, 0.5, start=3))
    checked = cross_check(resilient, [decide_resilient(resilient), decide_resilient(resilient, agent_output(
        Case.from_dict({**ROTATION_RESILIENT, "attack": []}), 1), "x_2 - xhat_2")])
    assert checked.agreed == 2 and not checked.disagreements
    with pytest.raises(ValueError, match="compensator"):  # a plain Decision on a compensated case: as cross_check
        cross_check(resilient, [decide(standard, agent_output(standard, 0), True, "x_1")])


def test_the_standard_loop_is_built_once_per_case_object() -> None:
    from theorems.instances import CaseInstance
    from theorems.linear import standard
    from verify.systems import loop_laplacian, standard_loop

    spec = {"agents": {"model": "oscillator"}, "graph": {"name": "path:3"}, "gain": {"Q": "identity", "R": "identity", "c": 1.0}}
    inst = CaseInstance.parse(spec)
    assert inst.loop is standard(inst.case) is standard(inst.case)  # the instance's decisions share one loop
    other = Case.from_dict(spec)
    assert standard(other) is not inst.loop  # another case object: its own loop, with the same entries
    fresh = standard_loop(other.design, loop_laplacian(other))
    assert standard(other).M == fresh.M and standard(other).C_eps == fresh.C_eps


# ------------------------------------------------------------- attack values read exactly

PATH_3 = {"agents": {"model": "single-integrator"}, "graph": {"edges": [[1, 2], [2, 3]]}, "gain": {"K": [[0.5]], "c": 1.0}}
ROTATION_W = [[Decimal("0.6"), Decimal("-0.8")], [Decimal("0.8"), Decimal("0.6")]]


def test_constants_differing_in_the_twentieth_digit_do_not_cancel() -> None:
    tiny = _case(PATH_3, _const(1, Decimal(1)), _const(1, Decimal("-1.0000000000000000001")))
    assert tiny.attacks[0].signal.amplitude == -tiny.attacks[1].signal.amplitude  # the floats cancel
    unit = _case(PATH_3, _const(1, Decimal(1)))
    for i in range(3):
        assert _exact(tiny, i) == _exact(unit, i) == UNBOUNDED  # a root's integrator drifts, however small
    exact_zero = _case(PATH_3, _const(1, Decimal(1)), _const(1, Fraction(-1)))
    assert [_exact(exact_zero, i) for i in range(3)] == [CONVERGES] * 3


def test_an_exact_rotation_generator_stays_on_the_unit_circle() -> None:
    imp = {"agent": 2, "signal": "imp", "W": ROTATION_W, "f0": [1, 0], "C": [[1, 0]]}
    case = _case(OSCILLATOR, imp)
    (a, b), _ = case.attacks[0].signal.W
    assert Fraction(a) ** 2 + Fraction(b) ** 2 != 1  # its floats are not a rotation
    assert [_exact(case, i) for i in range(4)] == [BOUNDED] * 4
    grown = _case(OSCILLATOR, {**imp, "W": [[x * Decimal("1.00000000000000000001") for x in row] for row in ROTATION_W]})
    assert _exact(grown, 1) == UNBOUNDED  # the attacked agent sees |lambda| > 1, by 1e-20


@given(st.integers(-9, 9).filter(bool), st.integers(1, 4), st.sampled_from(["const", "sin"]))
def test_a_twentieth_digit_written_as_decimal_or_fraction_decides_like_the_net_value(
        digits: int, agent: int, kind: str) -> None:
    # a - (a + delta) = -delta exactly: the pair must decide as one table of amplitude -delta would,
    # which (by scaling) is the behaviour of a unit table; a Fraction and a decimal string agree
    a = Decimal(digits) / 4
    delta = Decimal("1e-20")
    extra = {"frequency": Decimal("0.3"), "phase": Decimal("0.1")} if kind == "sin" else {}
    one = {"agent": agent, "signal": kind, **extra}
    unit = _case(EXAMPLE_1, {**one, "amplitude": 1})
    for write in (Decimal, Fraction):
        pair = _case(EXAMPLE_1, {**one, "amplitude": write(a)}, {**one, "amplitude": -write(a + delta)})
        for i in range(4):
            assert _exact(pair, i) == _exact(unit, i)
    frequency_apart = _case(EXAMPLE_1, {**one, "amplitude": 1},
                            {**one, "amplitude": -1, **({"frequency": Decimal("0.3") + delta} if kind == "sin" else {})})
    assert all(_exact(frequency_apart, i) == (CONVERGES if kind == "const" else _exact(unit, i)) for i in range(4))


# ------------------------------------------------------------- the rigorous bound of a bounded decision

def _sup(X: np.ndarray, C: Any) -> float:
    return float(np.max(np.linalg.norm(X @ to_float(C).T, axis=1)))


@settings(max_examples=12)
@given(attacked_cases())
def test_the_bound_of_a_bounded_decision_is_at_least_the_simulated_sup(case: Case) -> None:
    X = _run(case, case.attacks, np.zeros((case.graph.n, case.model.n)), 1200)
    for i in range(case.graph.n):
        C = agent_output(case, i)
        made = decide(case, C, True, f"x_{i + 1}")
        if made.behaviour != BOUNDED:
            assert made.bound is None
            continue
        assert made.bound is not None, made.bound_detail
        assert made.bound >= _sup(X, C) * (1 - 1e-9), made.bound_detail
        assert made.bound_detail.startswith(f"sup ||y|| <= {made.bound:.6g}")


def test_the_bound_counts_the_steps_before_the_latest_start_and_the_resilient_protocol() -> None:
    # a pulse on agent 1 from step 2 to 5 (opposite tables): the outputs peak before the latest start
    pulse = _case(EXAMPLE_1, _const(1, start=2), _const(1, -1.0, start=5), _const(3, 0.5, start=40))
    X = _run(pulse, pulse.attacks, np.zeros((4, 1)), 600)
    for i in range(4):
        made = decide(pulse, agent_output(pulse, i), True, f"x_{i + 1}")
        assert made.behaviour == BOUNDED and made.bound >= _sup(X, agent_output(pulse, i)) * (1 - 1e-9)
        assert "earlier steps exactly" in made.bound_detail
    sine = {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5, "phase": 0.2, "start": 3}
    calm = _case(ROTATION_RESILIENT, sine, _const(2, start=2))
    made = decide_resilient(calm)
    assert made.behaviour == BOUNDED and made.bound is not None
    assert made.bound >= _sup(_run_resilient(calm, calm.attacks, 3000), made.C) * (1 - 1e-9)


def test_a_sinusoid_at_a_loop_eigenvalues_own_angle_is_undecided_by_the_simulator_and_decided_exactly() -> None:
    """A rotation by pi/2 on the root of a path and sin(pi/2 k) on it: no beat separates them (the horizon
    is infinite: once an OverflowError); the simulator says undecided, the exact decision still decides."""
    from theorems.linear import resilient_response, simulated_resilient_behaviour

    spec = {"agents": {"A": [[0.0, -1.0], [1.0, 0.0]], "B": [[1.0], [0.0]]}, "graph": {"edges": [[1, 2]]},
            "gain": {"Q": "identity", "R": "identity", "c": 4.366025}, "compensator": {"theta": 0.05},
            "attack": [{"agent": 1, "signal": "sin", "frequency": float(np.pi / 2)}]}
    case = Case.from_dict(spec)
    assert simulated_resilient_behaviour(case).behaviour == UNDECIDED
    assert resilient_response(case).behaviour in (BOUNDED, UNBOUNDED, CONVERGES)
