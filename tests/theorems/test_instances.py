"""The typed instance of a case: parsed once, the dict kept as written, derived values computed once."""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction

import pytest
from flint import fmpq_mat

from sim import Case, CaseError
from theorems.instances import CaseInstance, every_listed_agent_compromised, graph_of
from verify.response import standard
from verify.spectrum import exact_normalized_laplacian, nonzero_eigenvalues
from verify.systems import design_values, pinned_laplacian, standard_loop

EXAMPLE_1 = {"agents": {"model": "single-integrator"}, "graph": {"name": "example-1"},
             "gain": {"K": [[1]], "c": Decimal("0.5")}, "attack": [{"agent": 3, "signal": "const"}]}
LEADER = {"agents": {"model": "single-integrator"}, "graph": {"edges": [[1, 2]]}, "gain": {"K": [[1]], "c": 1},
          "leader": {"listeners": [1], "K0": [[0]]}}


def test_parse_keeps_the_dict_as_written_and_goes_back_to_it() -> None:
    inst = CaseInstance.parse(EXAMPLE_1)
    assert inst.to_case() is EXAMPLE_1  # the one way back: the dict as written, decimals and all
    assert isinstance(inst.case, Case) and inst.case.graph.n == 4
    assert inst.values.c == Fraction(1, 2)  # the decimal as written, not its float
    with pytest.raises(CaseError):
        CaseInstance.parse({**EXAMPLE_1, "gain": {"c": 1}})


def test_derived_values_are_the_builders_and_computed_once(monkeypatch: pytest.MonkeyPatch) -> None:
    inst = CaseInstance.parse(EXAMPLE_1)
    expected = standard_loop(inst.case.design, exact_normalized_laplacian(inst.case.graph))
    assert inst.loop.M == expected.M and inst.laplacian == exact_normalized_laplacian(inst.case.graph)
    assert inst.values.A == design_values(inst.case.design).A
    assert [str(x) for x in inst.left_null_vector] == ["1/2", "1/2", "0", "0"]  # Lemma 1: the roots 1 and 2
    assert inst.compromised == inst.injected == (2,)
    calls = []
    monkeypatch.setattr("theorems.instances.compromised_agents", lambda *args: calls.append(args) or (0,))
    fresh = CaseInstance.parse(EXAMPLE_1)
    assert fresh.compromised == fresh.compromised == (0,) and len(calls) == 1  # cached on the instance
    assert calls[0][0] == EXAMPLE_1["attack"] and calls[0][1] == fresh.values.B  # the tables as written, the exact B
    assert inst.compromised == (2,)  # and per instance


def test_a_leader_case_reads_the_pinned_laplacian_and_its_modes() -> None:
    inst = CaseInstance.parse(LEADER)
    assert inst.laplacian == pinned_laplacian(inst.case.graph, inst.case.leader)
    assert inst.loop_graph.n == 3  # the augmented graph, leader 0
    assert sorted(inst.modes.real) == pytest.approx(sorted(nonzero_eigenvalues(inst.loop_graph).real))
    assert len(inst.modes) == 2  # the pinned Laplacian's two eigenvalues: the augmented graph's zero removed exactly


def test_without_attacks_keeps_the_design_and_drops_only_the_tables() -> None:
    inst = CaseInstance.parse(EXAMPLE_1)
    calm = inst.without_attacks()
    assert calm.case.attacks == () and calm.spec["attack"] == [] and calm.case.spec["attack"] == []
    assert calm.case.design is inst.case.design  # not parsed again: the DARE is not solved again
    assert inst.case.attacks and EXAMPLE_1["attack"]  # the original is untouched
    assert calm.without_attacks() is calm
    assert calm.compromised == () and isinstance(calm.loop.M, fmpq_mat)


def test_the_whole_signals_are_kept_per_agent_and_channel_and_agree_with_compromised() -> None:
    inst = CaseInstance.parse({**EXAMPLE_1, "attack": [{"agent": 1, "signal": "const"},
                                                       {"agent": 3, "channel": "sensor", "signal": "const"},
                                                       {"agent": 3, "channel": "sensor", "signal": "const", "amplitude": -1.0},
                                                       {"agent": 2, "signal": "sin", "frequency": 1.0}]})
    assert inst.signals is inst.signals  # cached
    assert [(w.agent, w.channel) for w in inst.signals] == [(0, "actuator"), (1, "actuator")]  # agent 3's tables cancel
    assert tuple(sorted({w.agent for w in inst.signals})) == inst.compromised == (0, 1)


def test_the_instance_shares_the_loop_every_decision_on_its_case_uses() -> None:
    inst = CaseInstance.parse(EXAMPLE_1)
    assert inst.loop is standard(inst.case) is standard(inst.case)


def test_every_listed_agent_compromised_needs_a_table_and_a_nonzero_injection_on_each() -> None:
    two_inputs = {"agents": {"A": [[1.0]], "B": [[1.0, 1.0]]}, "graph": {"edges": [[1, 2], [2, 3]], "agents": 3},
                  "gain": {"K": [[0.3], [0.3]], "c": 1.0}}
    annihilated = {"agent": 1, "signal": "const", "vector": [1.0, -1.0]}  # B u^a = 0
    assert not every_listed_agent_compromised(CaseInstance.parse({**two_inputs, "attack": [annihilated]}))
    assert not every_listed_agent_compromised(CaseInstance.parse({**two_inputs, "attack": []}))
    felt = {"agent": 2, "signal": "const", "vector": [1.0, 0.0]}
    assert every_listed_agent_compromised(CaseInstance.parse({**two_inputs, "attack": [felt]}))
    assert not every_listed_agent_compromised(CaseInstance.parse({**two_inputs, "attack": [felt, annihilated]}))
    assert graph_of(two_inputs).n == 3
