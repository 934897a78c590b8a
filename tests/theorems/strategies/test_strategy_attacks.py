"""theorems.strategies.attacks: attack tables on the requested targets, IMP generators from A,
every kind and channel covered, shrinking to one constant attack."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, find, given
from hypothesis import strategies as st
from strategy_helpers import FIND

from sim import Attack, Digraph
from sim.attack import CHANNELS, SIGNALS
from theorems.strategies import agent_models, attacks, digraphs
from verify.imp import classify_signal


@given(st.data())
def test_attacks_hit_the_requested_targets_and_load(data: st.DataObject) -> None:
    graph = data.draw(digraphs(max_agents=8), label="graph")
    targets = data.draw(st.sampled_from(["root", "non-root", "any"]), label="targets")
    assume(targets != "non-root" or len(graph.root_set) < graph.n)
    tables = data.draw(attacks(graph.n, 2, 1, graph=graph, targets=targets), label="attacks")
    roots = set(graph.root_set.tolist())
    for i, table in enumerate(tables):
        attack = Attack.from_table(table, graph.n, 2, 1, f"attack[{i + 1}]")
        assert 1 <= len(attack.agents) <= 3
        if targets != "any":
            assert all((a in roots) == (targets == "root") for a in attack.agents)
        assert np.any(attack.signal.values(10, rows=len(attack.agents)) != 0)


@given(st.data())
def test_imp_attacks_have_eigenvalues_of_A(data: st.DataObject) -> None:
    model = data.draw(agent_models(kind="any"), label="model")
    tables = data.draw(attacks(3, model.n, model.m, kinds=("imp",), A=model.A, spectra=("inside",)), label="attacks")
    eig_a = np.linalg.eigvals(model.A)
    for table in tables:
        signal = Attack.from_table(table, 3, model.n, model.m, "attack").signal
        assert classify_signal(signal, model.A, model.A_exact).kind == "imp"
        for z in np.linalg.eigvals(signal.W):
            assert np.min(np.abs(eig_a - z)) < 1e-6


@given(st.data())
def test_non_imp_spectra_give_non_imp_attacks(data: st.DataObject) -> None:
    model = data.draw(agent_models(kind="marginal"), label="model")
    spectra = data.draw(st.sampled_from([("disjoint",), ("partial",)]), label="spectra")
    tables = data.draw(attacks(3, model.n, model.m, kinds=("imp",), A=model.A, spectra=spectra), label="attacks")
    for table in tables:
        signal = Attack.from_table(table, 3, model.n, model.m, "attack").signal
        assert classify_signal(signal, model.A, model.A_exact).kind == "non-imp"


def test_attacks_cover_every_kind_channel_and_several_agents() -> None:
    seen: set[object] = set()

    @given(attacks(4, 2, 1, A=[[0, -1], [1, 0]]))
    def collect(tables: list[dict]) -> None:
        seen.update((t["signal"], t["channel"], isinstance(t["agent"], list)) for t in tables)

    collect()
    assert {s for s, _, _ in seen} == set(SIGNALS)
    assert {c for _, c, _ in seen} == set(CHANNELS)
    assert {True, False} == {several for _, _, several in seen}


def test_attacks_shrink_to_one_constant_on_the_first_agents() -> None:
    strategy = attacks(4, 2, 1, A=[[0, -1], [1, 0]])
    assert find(strategy, lambda ts: True, settings=FIND) == [
        {"agent": 1, "channel": "actuator", "signal": "const", "amplitude": 1.0, "start": 0}
    ]
    several = find(strategy, lambda ts: any(isinstance(t["agent"], list) for t in ts), settings=FIND)
    assert several[0]["agent"] == [1, 2]


def test_attacks_on_impossible_targets_are_an_empty_strategy() -> None:
    assert attacks(3, 2, 1, graph=Digraph.named("cycle:3"), targets="non-root").is_empty


def test_attack_options_are_keyword_only() -> None:
    with pytest.raises(TypeError):
        attacks(3, 2, 1, Digraph.named("path:3"))  # type: ignore[misc]
