"""The simulator's cross-check (theorems.crosscheck): the second route against the exact long-run decisions."""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from case_files import SCENARIOS
from sim import Case, load_case
from theorems.crosscheck import (
    _run,
    _run_resilient,
    agrees,
    cross_check,
    simulated_behaviour,
    simulated_behaviours,
    simulated_resilient_behaviour,
)
from theorems.strategies import agent_models, attacks, coupling_gains, dare_gains, digraphs
from verify.exact import to_float
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, UNDECIDED
from verify.response import agent_output, attack_response, decide, decide_resilient, resilient_response

EXAMPLE_1 = {"agents": {"model": "single-integrator"}, "graph": {"name": "example-1"}, "gain": {"K": [[1.0]], "c": 1.0}}
OSCILLATOR = {"agents": {"model": "oscillator"}, "graph": {"edges": [[1, 2], [2, 1], [2, 3], [3, 4]]},
              "gain": {"Q": "identity", "R": "identity", "c": 1.0}}


def _case(base: dict[str, Any], *tables: dict[str, Any]) -> Case:
    return Case.from_dict({**base, "attack": list(tables)})


def _const(agent: int, amplitude: float = 1.0, start: int = 0, **extra: Any) -> dict[str, Any]:
    return {"agent": agent, "signal": "const", "amplitude": amplitude, "start": start, **extra}


def _agree_on_every_agent(case: Case, from_rest: bool = True) -> list[str]:
    """Every agent's exact behaviour, after asserting that the simulator agrees on each."""
    outputs = [agent_output(case, i) for i in range(case.graph.n)]
    exact = [attack_response(case, C, from_rest) for C in outputs]
    for i, (e, s) in enumerate(zip(exact, simulated_behaviours(case, outputs, from_rest))):
        assert agrees(e, s), f"agent {i + 1}: exact {e.behaviour}, simulated {s.behaviour}"
    return [e.behaviour for e in exact]


# ------------------------------------------------------------------ deterministic cases


def test_the_simulator_agrees_on_cancelling_pulsed_resonant_and_settling_tables() -> None:
    assert _agree_on_every_agent(_case(EXAMPLE_1, _const(1), _const(1, -1.0))) == [CONVERGES] * 4
    assert _agree_on_every_agent(_case(EXAMPLE_1, _const(1, start=2), _const(1, -1.0, start=5))) == [BOUNDED] * 4
    resonant = _case(EXAMPLE_1, {"agent": 1, "signal": "imp", "W": [[1.0]], "f0": [1.0], "start": 3}, _const(3, 0.5, start=1))
    assert _agree_on_every_agent(resonant) == [UNBOUNDED] * 4
    settling = _case(EXAMPLE_1, _const(3), {"agent": 4, "channel": "sensor", "signal": "const", "amplitude": 2.0, "start": 4})
    assert set(_agree_on_every_agent(settling)) <= {BOUNDED, CONVERGES}


def test_the_simulator_agrees_on_tables_with_different_starts() -> None:
    alternating = {"agent": 1, "signal": "imp", "W": [[-1.0]], "f0": [1.0]}
    for s1, s2 in ((0, 1), (0, 2), (0, 3), (2, 2)):
        case = _case(EXAMPLE_1, {**alternating, "start": s1}, {**alternating, "amplitude": -1.0, "start": s2})
        assert agrees(attack_response(case, agent_output(case, 0), True), simulated_behaviour(case, agent_output(case, 0), True))


def test_random_tables_are_simulated_in_replicas_and_a_shared_seed_is_one_source() -> None:
    noise = {"agent": 1, "signal": "random", "seed": 7}
    case = _case(EXAMPLE_1, noise, {**noise, "amplitude": -1.0})
    assert simulated_behaviour(case, agent_output(case, 0), True).behaviour == CONVERGES
    walk = _case(EXAMPLE_1, noise, {**noise, "seed": 8, "agent": 3})
    run = attack_response(walk, agent_output(walk, 3), True)
    assert run.behaviour == UNBOUNDED and agrees(run, simulated_behaviour(walk, agent_output(walk, 3), True))


def test_oscillators_mixed_tables_agree_with_the_simulator() -> None:
    case = _case(OSCILLATOR, {"agent": 1, "signal": "sin", "frequency": 0.5, "start": 2},
                 {"agent": 3, "channel": "sensor", "signal": "const", "start": 4},
                 {"agent": 2, "signal": "imp", "W": [[0.0, -1.0], [1.0, 0.0]], "f0": [1.0, 0.0], "C": [[1.0, 0.0]]})
    assert _agree_on_every_agent(case) == [UNBOUNDED] * 4  # the imp attack on a root resonates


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
    for from_rest in (True, False):
        _agree_on_every_agent(case, from_rest)


# ------------------------------------------------------------ the resilient protocol (d9)-(d11a)

ROTATION_RESILIENT = {"agents": {"A": [[0.0, -1.0], [1.0, 0.0]], "B": [[1.0], [0.0]]},
                      "graph": {"edges": [[1, 2]], "agents": 2},
                      "gain": {"Q": "identity", "R": "identity", "c": 4.366025}, "compensator": {"theta": 0.05}}
STABLE_RESILIENT = {"agents": {"A": [[0.5]], "B": [[1.0]]}, "graph": {"edges": [[1, 2], [2, 1]], "agents": 2},
                    "gain": {"K": [[0.5]], "c": 1.0}, "compensator": {"theta": 0.05}}


def test_resilient_opposite_tables_cancel_and_several_tables_agree_with_the_simulator() -> None:
    sine = {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5, "phase": 0.2, "start": 3}
    assert simulated_resilient_behaviour(_case(ROTATION_RESILIENT, sine, {**sine, "amplitude": -1.0})).behaviour == CONVERGES
    for tables in ([sine, _const(1, start=2), {"agent": 1, "signal": "random", "seed": 3}], [sine, _const(2, start=2)]):
        case = _case(ROTATION_RESILIENT, *tables)
        assert agrees(resilient_response(case), simulated_resilient_behaviour(case))


def test_resilient_compensator_start_is_minded() -> None:
    late = {**ROTATION_RESILIENT, "compensator": {"theta": 0.05, "start": 30}}
    for tables in ([_const(1)], [_const(1, start=40), {"agent": 1, "signal": "imp", "W": [[-1.0]], "f0": [1.0], "start": 10}]):
        case = _case(late, *tables)
        assert agrees(resilient_response(case), simulated_resilient_behaviour(case))
    stable = _case({**STABLE_RESILIENT, "compensator": {"theta": 0.05, "start": 30}},
                   {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5})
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


def test_resilient_actuator_input_without_t0_agrees() -> None:
    spec = {"agents": {"A": [[0.5]], "B": [[1.0, 1.0]]}, "graph": {"edges": [[1, 2], [2, 1]], "agents": 2},
            "gain": {"K": [[1.0], [-1.0]], "c": 1.0}, "compensator": {"theta": 0.05}}  # B K = 0, K != 0
    actuator = _case(spec, _const(1))  # only a sensor input needs the lift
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
    spec = {"agents": {"A": [[0.0, -1.0], [1.0, 0.0]], "B": [[1.0], [0.0]]}, "graph": {"edges": [[1, 2]]},
            "gain": {"Q": "identity", "R": "identity", "c": 4.366025}, "compensator": {"theta": 0.05},
            "attack": [{"agent": 1, "signal": "sin", "frequency": float(np.pi / 2)}]}
    case = Case.from_dict(spec)
    assert simulated_resilient_behaviour(case).behaviour == UNDECIDED
    assert resilient_response(case).behaviour in (BOUNDED, UNBOUNDED, CONVERGES)
