"""IMP classification (Def. 3), and the generators built to be IMP, or not, for a given A."""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction

import numpy as np
from flint import fmpq_mat, fmpq_poly
from hypothesis import given
from hypothesis import strategies as st
from scipy.linalg import block_diag

from sim import AgentModel, Attack, Signal
from theorems.strategies import agent_models
from verify.exact import eye
from verify.imp import (
    SPECTRA,
    classify_signal,
    delayed_realization,
    generator_inside,
    generators_by_spectrum,
    imp_generators,
    sequence_minimal_polynomial,
    tail_realization,
)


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


# --- the minimal generator of a signal, on its exact values ---------------------------------

_small = st.integers(-2, 2)


def _outputs(X: fmpq_mat, x0: fmpq_mat, H: fmpq_mat, steps: int) -> list[fmpq_mat]:
    out, x = [], x0
    for _ in range(steps):
        out.append(H * x)
        x = X * x
    return out


def _annihilates(mu: fmpq_poly, ys: list[fmpq_mat]) -> bool:
    c = mu.coeffs()
    return all(sum((ys[k + i] * c[i] for i in range(1, len(c))), ys[k] * c[0]) == ys[k] * 0
               for k in range(len(ys) - len(c) + 1))


@given(st.integers(1, 3).flatmap(lambda d: st.tuples(
    st.lists(st.lists(_small, min_size=d, max_size=d), min_size=d, max_size=d),
    st.lists(_small, min_size=d, max_size=d), st.lists(_small, min_size=d, max_size=d))))
def test_the_minimal_polynomial_annihilates_the_sequence_and_no_proper_divisor_does(data) -> None:
    W, w0, h = data
    X, x0, H = fmpq_mat(W), fmpq_mat([[v] for v in w0]), fmpq_mat([h])
    mu = sequence_minimal_polynomial(X, x0, H)
    ys = _outputs(X, x0, H, 4 * X.nrows() + 2)
    assert _annihilates(mu, ys)
    assert X.minpoly() % mu == 0
    for factor, _ in mu.factor()[1]:
        assert not _annihilates(mu / factor, ys)  # dropping any root stops annihilating: minimal


def test_a_delayed_realization_is_each_part_from_its_start() -> None:
    R = fmpq_mat([[0, -1], [1, 0]])
    parts = [(0, eye(1), eye(1), eye(1)), (2, fmpq_mat([[1, 0]]), R, fmpq_mat([[1], [0]])), (3, -eye(1), eye(1), eye(1))]
    ys = _outputs(*delayed_realization(parts), 12)
    expected = [1 + (0 if k < 2 else [1, 0, -1, 0][(k - 2) % 4]) - (k >= 3) for k in range(12)]
    assert [int(y[0, 0]) for y in ys] == expected
    assert _outputs(*tail_realization(parts, 3), 9) == ys[3:]
    # +1 from k = 0 and -1 from k = 1: a one-step impulse, generated by the eigenvalue 0 alone
    impulse = delayed_realization([(0, eye(1), eye(1), eye(1)), (1, -eye(1), eye(1), eye(1))])
    assert sequence_minimal_polynomial(*impulse) == fmpq_poly([0, 1])


def test_def3_on_the_exact_values_as_written() -> None:
    """W = A exactly in decimals is IMP; the same W perturbed in the 20th digit is not (its eigenvalues moved)."""
    A = [[Decimal("0.6"), Decimal("-0.8")], [Decimal("0.8"), Decimal("0.6")]]
    table = {"signal": "imp", "W": A, "f0": [1, 0]}
    assert classify_signal(Signal.from_table(table, 2, "attack"), np.array(A, dtype=float), A).kind == "imp"
    exact = [[Fraction(3, 5), Fraction(-4, 5)], [Fraction(4, 5), Fraction(3, 5)]]
    assert classify_signal(Signal.from_table({**table, "W": exact}, 2, "attack"), np.array(A, dtype=float), A).kind == "imp"
    floats = Signal.from_table({**table, "W": [[0.6, -0.8], [0.8, 0.6]]}, 2, "attack")  # binary values: det != 1
    assert classify_signal(floats, np.array(A, dtype=float), A).kind == "non-imp"
    nudged = [[Decimal("0.60000000000000000001"), Decimal("-0.8")], [Decimal("0.8"), Decimal("0.6")]]
    assert classify_signal(Signal.from_table({**table, "W": nudged}, 2, "attack"), np.array(A, dtype=float), A).kind == "non-imp"


def test_a_sin_of_frequency_0_is_a_constant() -> None:
    integrator = AgentModel.named("single-integrator").A
    assert classify_signal(Signal("sin", 1, frequency=0.0, phase=1.0), integrator).kind == "imp"  # sin(1), constant
    assert classify_signal(Signal("sin", 1, frequency=0.0, phase=1.0), AgentModel.named("oscillator").A).kind == "non-imp"
    zero = classify_signal(Signal("sin", 1, frequency=0.0, phase=0.0), integrator)
    assert zero.kind == "non-imp" and "zero" in zero.detail


def test_a_generator_is_inside_when_its_distinct_roots_are_eigenvalues() -> None:
    A = fmpq_mat([[1, 0], [0, -1]])
    assert generator_inside(fmpq_poly([-1, 0, 1]), A)  # z^2 - 1
    assert generator_inside(fmpq_poly([1, -2, 1]), A)  # (z - 1)^2: the root 1 is A's (Def. 3 compares sets)
    assert not generator_inside(fmpq_poly([0, 1]), A)  # z: the eigenvalue 0 of a transient
