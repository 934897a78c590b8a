"""The exact injection algebra (verify.attacks): the agents an attack affects (Def. 2), whole signals, marginal stability."""

from __future__ import annotations

from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq_mat, fmpq_poly
from hypothesis import given
from hypothesis import strategies as st

from sim import Case
from verify.attacks import (
    WholeSignal,
    agent_signals,
    attack_tables,
    compromised_agents,
    exact_left_null_vector,
    injected_agents,
    listed_agents,
    marginally_stable,
)
from verify.systems import design_values, loop_laplacian

TWO_INPUTS = {"agents": {"A": [[1.0]], "B": [[1.0, 1.0]]}, "graph": {"edges": [[1, 2], [2, 3]], "agents": 3},
              "gain": {"K": [[0.3], [0.3]], "c": 1.0}}
EXAMPLE_1 = {"agents": {"model": "single-integrator"}, "graph": {"name": "example-1"}, "gain": {"K": [[1.0]], "c": 1.0}}


@dataclass(frozen=True)
class _Attacked:
    """A parsed case and its ``[[attack]]`` tables as written: the plain values the algebra takes."""

    case: Case
    tables: list[dict[str, Any]]

    @property
    def B(self) -> fmpq_mat:
        return design_values(self.case.design).B


def _with(base: dict, *tables: dict) -> _Attacked:
    spec = {**base, "attack": list(tables)}
    return _Attacked(Case.from_dict(spec), attack_tables(spec))


def _compromised(x: _Attacked) -> tuple[int, ...]:
    return compromised_agents(x.tables, x.B)


def _signals(x: _Attacked) -> tuple[WholeSignal, ...]:
    return agent_signals(x.tables, x.B)


def test_an_actuator_attack_that_B_annihilates_compromises_nobody() -> None:
    spec = _with(TWO_INPUTS, {"agent": 1, "signal": "const", "vector": [1.0, -1.0]})
    assert _compromised(spec) == () and listed_agents(spec.case.spec) == (0,)
    assert _compromised(_with(TWO_INPUTS, {"agent": 1, "signal": "const", "vector": [1.0, 0.0]})) == (0,)


def test_decimals_are_decided_as_written_not_as_floats() -> None:
    # 0.1 + 0.2 - 0.3 is 0 exactly as decimals, 5.6e-17 as binary floats
    spec = _with(TWO_INPUTS, {"agent": 2, "signal": "const", "vector": [Decimal("0.1"), Decimal("0.2")]},
                 {"agent": 2, "signal": "const", "vector": [Decimal("-0.3"), Decimal("0")]})
    assert _compromised(spec) == ()
    floats = _with(TWO_INPUTS, {"agent": 2, "signal": "const", "vector": [0.1, 0.2]},
                   {"agent": 2, "signal": "const", "vector": [-0.3, 0.0]})
    assert _compromised(floats) == (1,)  # the binary values do not cancel


def test_cancellation_needs_the_same_start() -> None:
    same = _with(EXAMPLE_1, {"agent": 3, "signal": "const"}, {"agent": 3, "signal": "const", "amplitude": -1.0})
    assert _compromised(same) == ()
    late = _with(EXAMPLE_1, {"agent": 3, "signal": "const"}, {"agent": 3, "signal": "const", "amplitude": -1.0, "start": 2})
    assert _compromised(late) == (2,)


def test_sines_cancel_only_at_equal_frequency_and_phase() -> None:
    mirrored = _with(EXAMPLE_1, {"agent": 1, "signal": "sin", "frequency": 0.5},
                     {"agent": 1, "signal": "sin", "frequency": -0.5})
    assert _compromised(mirrored) == ()  # sin(-w k) = -sin(w k)
    shifted = _with(EXAMPLE_1, {"agent": 1, "signal": "sin", "frequency": 0.5},
                    {"agent": 1, "signal": "sin", "frequency": 0.5, "phase": 0.25, "amplitude": -1.0})
    assert _compromised(shifted) == (0,)  # Lindemann-Weierstrass: distinct rational phases never cancel
    assert _compromised(_with(EXAMPLE_1, {"agent": 1, "signal": "sin", "frequency": 0.0})) == ()  # sin(0) = 0


def test_an_imp_signal_whose_output_map_kills_its_orbit_is_zero() -> None:
    dead = _with(EXAMPLE_1, {"agent": 2, "signal": "imp", "W": [[0.0, 0.0], [0.0, 0.0]], "f0": [0.0, 1.0], "C": [[1.0, 0.0]]})
    assert _compromised(dead) == ()
    rotating = _with(EXAMPLE_1, {"agent": 2, "signal": "imp", "W": [[0.0, -1.0], [1.0, 0.0]], "f0": [0.0, 1.0], "C": [[1.0, 0.0]]})
    assert _compromised(rotating) == (1,)  # zero at start, nonzero one step later


_ENTRY = st.sampled_from([0.0, 1.0, -1.0, 0.5])


@st.composite
def _tables(draw: st.DrawFn) -> list[dict]:
    out = []
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["const", "imp", "sin"]))
        t = {"agent": 1, "signal": kind, "amplitude": draw(st.sampled_from([1.0, -1.0, 0.0])), "start": draw(st.integers(0, 3))}
        if kind == "imp":
            t.update(W=draw(st.sampled_from([[[1.0]], [[-1.0]], [[0.0]], [[0.5]]])), f0=[draw(_ENTRY)], C=[[draw(_ENTRY)], [draw(_ENTRY)]])
        else:
            t["vector"] = [draw(_ENTRY), draw(_ENTRY)]
        if kind == "sin":
            t["frequency"] = draw(st.sampled_from([1.0, -1.0, 0.5]))
        out.append(t)
    return out


@given(_tables())
def test_the_exact_decision_agrees_with_the_signal_values(tables: list[dict]) -> None:
    inst = _with(TWO_INPUTS, *tables)
    B = inst.case.model.B
    total = sum(B @ a.signal.values(40).T for a in inst.case.attacks)
    zero_exact = _compromised(inst) == ()
    if zero_exact:
        assert np.max(np.abs(total)) < 1e-12
    else:
        assert np.max(np.abs(total)) > 1e-9  # a nonzero sum shows within a few steps of the last start


def test_marginal_stability_is_decided_exactly() -> None:
    from fractions import Fraction as F

    assert marginally_stable([[0, -1], [1, 0]])  # +-i
    assert marginally_stable([[F(3, 5), F(-4, 5)], [F(4, 5), F(3, 5)]])  # cos = 3/5: on the circle, not a root of unity
    assert not marginally_stable([[0.6, -0.8], [0.8, 0.6]])  # the floats' binary values are off the circle
    assert marginally_stable([[0, -1], [1, 0.5]])  # det 1, trace 1/2
    assert not marginally_stable([[0, -1], [1, 3]])  # self-reciprocal, roots off the circle
    assert not marginally_stable([[1, 1], [0, 1]])  # a Jordan block on the circle grows
    assert not marginally_stable([[0.5]])


# --- each agent's whole signal (Def. 3, Theorem 4's constant) --------------------------------

SI = {"agents": {"A": [[1.0]], "B": [[1.0]]}, "graph": {"edges": [[1, 2], [2, 3]], "agents": 3},
      "gain": {"K": [[0.5]], "c": 1.0}}
_Z_MINUS_1 = fmpq_poly([-1, 1])


def _signal(*tables: dict) -> WholeSignal:
    (whole,) = _signals(_with(SI, *tables))
    return whole


def test_tables_that_add_to_an_impulse_are_one_signal_generated_by_0_alone() -> None:
    w = _signal({"agent": 2, "signal": "const"}, {"agent": 2, "signal": "const", "amplitude": -1.0, "start": 1})
    assert w.from_zero == fmpq_poly([0, 1]) and w.from_launch == fmpq_poly([1])
    assert not w.imp(fmpq_mat([[1]]), True) and not w.imp(fmpq_mat([[1]]), False) and not w.constant(True)


def test_value_equivalent_rewritings_of_a_constant_are_one_constant() -> None:
    writings = [
        [{"agent": 2, "signal": "const", "amplitude": 2.0}],
        [{"agent": 2, "signal": "imp", "W": [[1.0]], "f0": [2.0]}],
        [{"agent": 2, "signal": "const"}, {"agent": 2, "signal": "imp", "W": [[1]], "f0": [1]}],  # split
        [{"agent": 2, "signal": "imp", "W": [[1, 0], [0, 2]], "f0": [2, 0], "C": [[1, 1]]}],  # mode 2 never shown
        [{"agent": 2, "signal": "sin", "frequency": 0.0, "phase": 1.0}],  # sin(1): constant
    ]
    for tables in writings + [list(reversed(t)) for t in writings]:
        w = _signal(*tables)
        assert w.constant(True) and w.constant(False) and w.imp(fmpq_mat([[1]]), True), tables


def test_a_later_launch_is_constant_from_the_launch_on_only() -> None:
    w = _signal({"agent": 2, "signal": "const", "start": 3})
    assert w.from_zero == fmpq_poly([0, 0, 0, -1, 1]) and w.from_launch == _Z_MINUS_1
    assert not w.constant(True) and w.constant(False)
    steps = _signal({"agent": 2, "signal": "const"}, {"agent": 2, "signal": "const", "start": 3})  # 1, 1, 1, 2, 2, ...
    assert not steps.constant(True) and steps.constant(False)


def test_sinusoids_are_never_imp_unless_they_cancel() -> None:
    sin = {"agent": 2, "signal": "sin", "frequency": 1.0}
    assert _signal(sin).frequencies == (Fraction(1),) and not _signal(sin).imp(fmpq_mat([[1]]), False)
    both = _signal(sin, {**sin, "frequency": -1.0, "phase": 3.0}, {"agent": 2, "signal": "const"})
    assert both.frequencies == (Fraction(1),)  # sin(k) - sin(k - 3): different phases, no cancellation
    assert _signals(_with(SI, sin, {**sin, "amplitude": -1.0})) == ()  # cancels: no attack at all
    late = _signal({"agent": 2, "signal": "const"}, sin, {**sin, "amplitude": -1.0, "start": 2})
    assert late.frequencies == () and late.from_zero == fmpq_poly([0, 0, -1, 1])  # sin(k) on k < 2 only: a transient


_SCALAR_W = st.sampled_from([Fraction(1), Fraction(-1), Fraction(1, 2), Fraction(2)])


@given(st.lists(st.tuples(_SCALAR_W, st.integers(-2, 2), st.integers(0, 3)), min_size=1, max_size=3))
def test_the_whole_signal_from_k0_is_annihilated_exactly_by_its_minimal_polynomial(parts) -> None:
    tables = [{"agent": 2, "signal": "imp", "W": [[w]], "f0": [Fraction(a)], "start": s} for w, a, s in parts]
    inst = _with(SI, *tables)
    f = [sum((a * w ** (k - s) for w, a, s in parts if k >= s), Fraction(0)) for k in range(16)]
    if all(v == 0 for v in f):
        assert _signals(inst) == () and _compromised(inst) == ()
        return
    (w,) = _signals(inst)
    c = [Fraction(int(x.p), int(x.q)) for x in w.from_zero.coeffs()]
    assert all(sum(c[i] * f[k + i] for i in range(len(c))) == 0 for k in range(16 - len(c) + 1))
    assert w.from_zero.degree() > 0 and (w.from_zero % w.from_launch) == 0  # the tail's generator divides the whole's


# --- the proofs' reading (eq. 10) and Lemma 1's vector -----------------------------------------


def test_a_sensor_attack_on_a_root_is_injected_into_its_out_neighbour_only() -> None:
    x = _with(SI, {"agent": 1, "channel": "sensor", "signal": "const"})
    values, L = design_values(x.case.design), loop_laplacian(x.case)
    assert _compromised(x) == (0,)  # Def. 2: its own channel
    assert injected_agents(x.tables, values, L) == (1,)  # eq. (10): Lhat_21 c BK x^a; Lhat_11 = 0 (no in-neighbour)
    assert injected_agents(_with(SI, {"agent": 1, "signal": "const"}).tables, values, L) == (0,)  # actuator: its own


def test_the_left_null_vector_is_exact_and_lives_on_the_roots() -> None:
    g = Case.from_dict({**SI, "attack": []}).graph
    r = exact_left_null_vector(g)
    assert [str(p) for p in r] == ["1", "0", "0"]  # the path 1 -> 2 -> 3: agent 1 the only root
    L = loop_laplacian(Case.from_dict({**SI, "attack": []}))
    assert all(sum(r[i] * L[i, j] for i in range(3)) == 0 for j in range(3))
