"""theorems.strategies.models: agent models with the promised spectrum, stabilizable, shrinking small."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import find, given
from hypothesis.errors import InvalidArgument
from strategy_helpers import FIND

from sim import AgentModel, riccati_gain
from theorems.strategies import agent_models


def _stabilizable(A: np.ndarray, B: np.ndarray) -> bool:
    """Independently of the PBH construction: the DARE with Q = I, R = I stabilizes."""
    sol = riccati_gain(A, B, np.eye(A.shape[0]), np.eye(B.shape[1]))
    return float(np.max(np.abs(np.linalg.eigvals(A - B @ sol.K)))) < 1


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


def test_model_options_are_checked_and_keyword_only() -> None:
    with pytest.raises(InvalidArgument, match="kind"):
        agent_models(kind="chaotic")
    with pytest.raises(InvalidArgument, match="marginal"):
        agent_models(n=40, m=1)
    with pytest.raises(TypeError):
        agent_models((1, 2))  # type: ignore[misc]
