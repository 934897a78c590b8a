"""IMP classification (Def. 3), and the generators built to be IMP, or not, for a given A."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from hypothesis import given
from scipy.linalg import block_diag

from sim import AgentModel, Attack, Signal
from theorems.strategies import agent_models
from verify.imp import SPECTRA, classify_signal, generators_by_spectrum, imp_generators


def test_rotation_exosystem_is_imp_for_the_oscillator() -> None:
    osc = AgentModel.named("oscillator")
    c = classify_signal(Signal("imp", 2, W=np.array([[0.0, -1.0], [1.0, 0.0]]), f0=np.ones(2)), osc.A)
    assert c.kind == "imp" and c.exact


def test_sin_k_is_not_imp_for_the_oscillator() -> None:
    """The paper calls sin(k) IMP-based for eq. (d1), whose eigenvalues are +-j = exp(+-j pi/2)."""
    c = classify_signal(Signal("sin", 1, frequency=1.0), AgentModel.named("oscillator").A)
    assert c.kind == "non-imp" and c.exact
    assert c.distance > 0.5


def test_constant_attack_is_imp_for_single_integrators_only() -> None:
    assert classify_signal(Signal("const", 1), AgentModel.named("single-integrator").A).kind == "imp"
    assert classify_signal(Signal("const", 1), AgentModel.named("oscillator").A).kind == "non-imp"


def test_repeated_eigenvalues_of_w() -> None:
    A = np.diag([1.0, 0.5, 0.5])
    W = np.array([[0.5, 1.0], [0.0, 0.5]])  # Jordan block: eigenvalue 0.5 twice
    assert classify_signal(Signal("imp", 2, W=W, f0=np.ones(2)), A).kind == "imp"
    assert classify_signal(Signal("imp", 2, W=np.diag([0.5, 2.0]), f0=np.ones(2)), A).kind == "non-imp"


# ------------------------------------------------------------- generators (Def. 3, the other way)


def _imp_signal(W: list[list[float]], rows: int) -> Signal:
    """The attack ``f(k+1) = W f(k)`` seen through ``C`` of ones (as the case schema reads it)."""
    table = {"agent": 1, "channel": "sensor", "signal": "imp", "W": W, "f0": [1.0] * len(W), "C": [[1.0] * len(W)] * rows}
    return Attack.from_table(table, 1, rows, 1, "attack").signal


def test_imp_generators_of_a_decimal_model_are_exact() -> None:
    auv = AgentModel.named("auv-diving")
    generators = imp_generators(auv.A)
    assert generators[0] == [[1.0]] and generators[-1] == auv.A.tolist()
    for W in generators:
        assert classify_signal(_imp_signal(W, 4), auv.A).kind == "imp"


def test_imp_generators_realize_each_factor_unit_circle_first() -> None:
    # z^3 - 2 (irreducible: a companion matrix), z - 1/2 (off the circle), z^2 + z + 1 (a third turn)
    A = block_diag([[0.0, 0.0, 2.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [[0.5]], [[-0.5, -1.0], [0.75, -0.5]])
    assert imp_generators(A) == [
        [[-0.5, -1.0], [0.75, -0.5]],
        [[0.5]],
        [[0.0, 0.0, 2.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        A.tolist(),
    ]
    for W in imp_generators(A):
        assert classify_signal(_imp_signal(W, 6), A).kind == "imp"


def test_imp_generators_skip_factors_without_a_float_exact_block() -> None:
    A = [[Fraction(1, 3), Fraction(0)], [Fraction(0), Fraction(1)]]
    assert imp_generators(A) == [[[1.0]], [[1 / 3, 0.0], [0.0, 1.0]]]


@given(agent_models(kind="any"))
def test_generators_by_spectrum_cover_disjoint_and_partly_overlapping_spectra(model: AgentModel) -> None:
    pools = generators_by_spectrum(model.A)
    assert tuple(pools) == SPECTRA
    assert pools["inside"] == imp_generators(model.A)
    assert pools["disjoint"]
    bounded_a = np.max(np.abs(np.linalg.eigvals(model.A))) <= 1 + 1e-9
    assert bool(pools["partial"]) or not bounded_a  # A's own blocks are bounded generators then
    for kind in ("disjoint", "partial"):
        for W in pools[kind]:
            assert classify_signal(_imp_signal(W, model.n), model.A, model.A_exact).kind == "non-imp"  # exact
            assert np.max(np.abs(np.linalg.eigvals(np.array(W)))) <= 1.0 + 1e-12  # a bounded attack
            shared = [z for z in np.linalg.eigvals(np.array(W)) if np.min(np.abs(np.linalg.eigvals(model.A) - z)) < 1e-9]
            assert (len(shared) > 0) == (kind == "partial")


def test_no_partial_generators_without_a_bounded_block_of_A() -> None:
    pools = generators_by_spectrum([[2.0]])
    assert pools["inside"] == [[[2.0]]] and pools["partial"] == []
    assert pools["disjoint"][0] == [[1.0]]
