"""The public hypothesis strategies: what they draw holds the properties they promise,
loads as a case, and shrinks to the small examples their docstrings name."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import Phase, assume, find, given, settings
from hypothesis import strategies as st

from sim import AgentModel, Attack, Case, Digraph, riccati_gain, simulate
from sim.attack import CHANNELS, SIGNALS
from theorems.strategies import (
    WEIGHTS,
    agent_models,
    attacks,
    cases,
    coupling_gains,
    dare_gains,
    digraphs,
    imp_generators,
)
from verify.imp import classify_signal

FIND = settings(database=None, max_examples=500, phases=[Phase.generate, Phase.shrink])


def _modes(graph: Digraph) -> np.ndarray:
    eig = np.linalg.eigvals(graph.normalized_laplacian(sparse=False))
    return eig[np.abs(eig) > 1e-9]


def _largest_radius(A: np.ndarray, BK: np.ndarray, c: float, lambdas: np.ndarray) -> float:
    return max(float(np.max(np.abs(np.linalg.eigvals(A - c * lam * BK)))) for lam in lambdas)


def _stabilizable(A: np.ndarray, B: np.ndarray) -> bool:
    """Independently of the PBH construction: the DARE with Q = I, R = I stabilizes."""
    sol = riccati_gain(A, B, np.eye(A.shape[0]), np.eye(B.shape[1]))
    return float(np.max(np.abs(np.linalg.eigvals(A - B @ sol.K)))) < 1


# ---------------------------------------------------------------------------- digraphs


@given(st.data())
def test_digraphs_have_a_spanning_tree_and_the_requested_roots(data: st.DataObject) -> None:
    roots = data.draw(st.sampled_from([None, 1, 2, (2, 4), (1, 12)]), label="roots")
    graph = data.draw(digraphs(max_agents=12, roots=roots), label="graph")
    lo, hi = (1, graph.n) if roots is None else (roots, roots) if isinstance(roots, int) else roots
    assert graph.has_spanning_tree
    assert lo <= len(graph.root_set) <= min(hi, graph.n)
    recv, send, weights = graph.edge_arrays
    assert set(weights.tolist()) <= set(WEIGHTS)
    is_root = np.isin(np.arange(graph.n), graph.root_set)
    assert not np.any(is_root[recv] & ~is_root[send]), "a non-root feeds the root set"
    again = Digraph.from_edges(graph.edges(), n_agents=graph.n)
    assert (again.adjacency != graph.adjacency).nnz == 0


@given(digraphs(max_agents=10, spanning_tree=False))
def test_digraphs_without_the_assumption_have_one_to_three_source_groups(graph: Digraph) -> None:
    assert 1 <= len(graph.source_components) <= 3
    assert graph.has_spanning_tree == (len(graph.source_components) == 1)


def test_digraphs_shrink_to_few_agents_and_edges() -> None:
    graph = find(digraphs(), lambda g: g.n >= 3, settings=FIND)
    assert graph.n == 3
    assert graph.edges() == [[1, 2], [1, 3]]
    ring = find(digraphs(max_agents=8, roots=3), lambda g: g.n >= 4, settings=FIND)
    assert ring.n == 4 and len(ring.root_set) == 3 and len(ring.edges()) == 4
    split = find(digraphs(max_agents=8, spanning_tree=False), lambda g: not g.has_spanning_tree, settings=FIND)
    assert split.n == 2 and split.adjacency.nnz == 0


# ------------------------------------------------------------------------ agent models


@given(agent_models(n=(1, 6), m=(1, 3)))
def test_marginal_models_are_semisimple_on_the_unit_circle_and_stabilizable(model: AgentModel) -> None:
    eig, vectors = np.linalg.eig(model.A)
    np.testing.assert_allclose(np.abs(eig), 1.0, atol=1e-9)
    assert np.linalg.cond(vectors) < 1e8, "a Jordan block: not marginally stable"
    assert _stabilizable(model.A, model.B)
    assert np.array_equal(np.array(model.A_exact, dtype=float), model.A)


@pytest.mark.parametrize("kind", ["unstable", "stable", "any"])
def test_other_kinds_are_stabilizable_with_the_promised_spectrum(kind: str) -> None:
    @given(agent_models(n=(1, 5), kind=kind))
    def check(model: AgentModel) -> None:
        radius = float(np.max(np.abs(np.linalg.eigvals(model.A))))
        if kind == "unstable":
            assert radius > 1
        if kind == "stable":
            assert radius < 1
        assert _stabilizable(model.A, model.B)

    check()


def test_models_shrink_to_the_single_integrator_and_the_oscillator() -> None:
    assert find(agent_models(), lambda m: True, settings=FIND).A.tolist() == [[1.0]]
    oscillator = find(agent_models(), lambda m: m.n >= 2, settings=FIND)
    assert oscillator.A.tolist() == [[0.0, -1.0], [1.0, 0.0]]


# ----------------------------------------------------------------------- coupling gains


@pytest.mark.parametrize("inside", [True, False])
def test_coupling_gains_are_inside_or_outside_the_admissible_set(inside: bool) -> None:
    @given(st.data())
    def check(data: st.DataObject) -> None:
        model = data.draw(agent_models(kind=data.draw(st.sampled_from(["marginal", "any"]))), label="model")
        graph = data.draw(digraphs(max_agents=8), label="graph")
        K = data.draw(dare_gains(model), label="gain").K
        c = data.draw(coupling_gains(model, K, graph, inside=inside), label="c")
        rho = _largest_radius(model.A, model.B @ K, c, _modes(graph))
        assert c > 0
        assert (rho < 1) if inside else (rho > 1)

    check()


# ----------------------------------------------------------------------------- attacks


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
def test_generators_by_spectrum_cover_disjoint_and_partly_overlapping_spectra(data: st.DataObject) -> None:
    from theorems.strategies import generators_by_spectrum

    model = data.draw(agent_models(kind="any"), label="model")
    pools = generators_by_spectrum(model.A)
    assert pools["disjoint"]
    bounded_a = np.max(np.abs(np.linalg.eigvals(model.A))) <= 1 + 1e-9
    assert bool(pools["partial"]) or not bounded_a  # A's own blocks are bounded generators then
    for kind in ("disjoint", "partial"):
        for W in pools[kind]:
            signal = Attack.from_table({"agent": 1, "signal": "imp", "W": W, "f0": [1.0] * len(W),
                                        "C": [[1.0] * len(W)] * model.m}, 3, model.n, model.m, "attack").signal
            assert classify_signal(signal, model.A, model.A_exact).kind == "non-imp"  # Def. 3, exact
            assert np.max(np.abs(np.linalg.eigvals(np.array(W)))) <= 1.0 + 1e-12  # a bounded attack
            shared = [z for z in np.linalg.eigvals(np.array(W)) if np.min(np.abs(np.linalg.eigvals(model.A) - z)) < 1e-9]
            assert (len(shared) > 0) == (kind == "partial")


def test_imp_generators_of_a_decimal_model_are_exact() -> None:
    auv = AgentModel.named("auv-diving")
    generators = imp_generators(auv.A)
    assert generators[0] == [[1.0]] and generators[-1] == auv.A.tolist()
    for W in generators:
        table = {"agent": 1, "channel": "sensor", "signal": "imp", "W": W, "f0": [1.0] * len(W), "C": [[1.0] * len(W)] * 4}
        signal = Attack.from_table(table, 1, 4, 2, "attack").signal
        assert classify_signal(signal, auv.A).kind == "imp"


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


# ------------------------------------------------------------------------------- cases


@given(st.data())
def test_cases_load_from_json_and_simulate(data: st.DataObject) -> None:
    hostile = data.draw(st.booleans(), label="hostile")
    options = (
        dict(models=agent_models(kind="any"), inside=False, compensator=True, kinds=("imp",), targets="non-root")
        if hostile
        else {}
    )
    spec = data.draw(cases(max_steps=5, **options), label="spec")
    case = Case.from_dict(json.loads(json.dumps(spec)))
    trajectory = simulate(case)
    assert trajectory.x.shape == (case.run.steps + 1, case.graph.n, case.model.n)
    assert np.all(np.isfinite(trajectory.x))
    rho = _largest_radius(case.model.A, case.design.BK, case.design.c, _modes(case.graph))
    assert (rho > 1) if hostile else (rho < 1)
    if case.design.compensator is not None:
        assert 0 < case.design.compensator.theta < 1
    if hostile:
        roots = set(case.graph.root_set.tolist())
        assert case.design.compensator is not None
        assert all(a.signal.kind == "imp" and not roots & set(a.agents) for a in case.attacks)
