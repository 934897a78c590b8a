"""Several [[attack]] tables: the exact long-run decision against the reference simulator."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sim import Case, load_case
from theorems.linear import agent_output, agrees, attack_response, simulated_behaviour, simulated_behaviours
from theorems.strategies import agent_models, attacks, coupling_gains, dare_gains, digraphs
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, UNDECIDED

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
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
    tables = draw(attacks(graph.n, model.n, model.m, graph, kinds=KINDS, A=model.A, min_tables=fewest, max_tables=3))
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
    case = load_case(EXAMPLES / f"{name}.toml")
    outputs = [agent_output(case, i) for i in range(case.graph.n)]
    for from_rest in (True, False):
        exact = [attack_response(case, C, from_rest) for C in outputs]
        assert all(agrees(e, s) for e, s in zip(exact, simulated_behaviours(case, outputs, from_rest)))
