"""theorems.strategies.gains: DARE weights and gains, coupling gains on the promised side of
Theorem 1's set, and designs that their tables rebuild."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import find, given
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument
from strategy_helpers import FIND, largest_radius, modes

from sim import AgentModel, Case, Design, Digraph, dare_gain
from theorems.strategies import (
    agent_models,
    coupling_gains,
    dare_gains,
    design_table,
    designs,
    digraphs,
    weight_matrices,
)


@given(st.integers(1, 5).flatmap(weight_matrices))
def test_weight_matrices_are_symmetric_positive_definite_and_dyadic(M: np.ndarray) -> None:
    assert np.array_equal(M, M.T)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    assert np.array_equal(M * 64, np.round(M * 64))


def test_weight_matrices_shrink_to_the_identity() -> None:
    assert np.array_equal(find(weight_matrices(3), lambda M: True, settings=FIND), np.eye(3))


@given(st.data())
def test_dare_gains_solve_the_dare_of_their_weights(data: st.DataObject) -> None:
    model = data.draw(agent_models(kind="any"), label="model")
    gain = data.draw(dare_gains(model), label="gain")
    np.testing.assert_array_equal(gain.K, dare_gain(model, gain.Q, gain.R).K)
    assert float(np.max(np.abs(np.linalg.eigvals(model.A - model.B @ gain.K)))) < 1


@pytest.mark.parametrize("inside", [True, False])
def test_coupling_gains_are_inside_or_outside_the_admissible_set(inside: bool) -> None:
    @given(st.data())
    def check(data: st.DataObject) -> None:
        model = data.draw(agent_models(kind=data.draw(st.sampled_from(["marginal", "any"]))), label="model")
        graph = data.draw(digraphs(max_agents=8), label="graph")
        K = data.draw(dare_gains(model), label="gain").K
        c = data.draw(coupling_gains(model, K, graph, inside=inside), label="c")
        rho = largest_radius(model.A, model.B @ K, c, modes(graph))
        assert c > 0
        assert (rho < 1) if inside else (rho > 1)

    check()


def test_coupling_gains_need_a_spanning_tree_and_take_inside_by_keyword() -> None:
    model = AgentModel.named("oscillator")
    K = dare_gain(model).K
    split = Digraph.from_adjacency(np.zeros((2, 2)))
    with pytest.raises(InvalidArgument, match="spanning tree"):
        coupling_gains(model, K, split)
    assert not coupling_gains(model, K, split, inside=None).is_empty
    with pytest.raises(TypeError):
        coupling_gains(model, K, Digraph.named("path:3"), True)  # type: ignore[misc]


@given(designs(models=agent_models(kind="any"), inside=None))
def test_design_tables_rebuild_the_design(design: Design) -> None:
    spec = design_table(design) | {"run": {"steps": 1}}
    again = Case.from_dict(spec).design
    assert np.array_equal(again.model.A, design.model.A) and np.array_equal(again.model.B, design.model.B)
    assert again.graph.edges() == design.graph.edges()
    np.testing.assert_array_equal(again.K, design.K)
    assert again.c == design.c
    assert (again.compensator is None) == (design.compensator is None)
    if design.compensator is not None:
        assert again.compensator.theta == design.compensator.theta
