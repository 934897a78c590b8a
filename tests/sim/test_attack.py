"""sim/attack.py: the four attack signals, the two channels and the validation of attack tables.

- Signals against the formulas of their docstrings and docs/contracts.md, "[[attack]]", all zero before ``start``
  with ``k`` the absolute step: ``const`` = amplitude * vector; ``sin`` = amplitude *
  sin(frequency k + phase) * vector; ``imp`` = amplitude * C w(k), w(start) = f0,
  w(k+1) = W w(k) (Def. 3); ``random`` uniform in [-amplitude, amplitude], reproducible from
  its seed, one independent draw per agent and per table.
- Channels, through the simulator: an actuator attack enters u^c = u + u^a (eq. 7), a sensor
  attack x^c = x + x^a (eq. 8) and the neighbours receive x^c; tables on one agent add.
- Bad ``[[attack]]`` tables are refused with a one-line CaseError naming the field.
"""

from __future__ import annotations

import math
from decimal import Decimal
from fractions import Fraction
from typing import Any

import numpy as np
import pytest
import scipy.stats
from hypothesis import given
from hypothesis import strategies as st

from sim import Attack, Case, CaseError, Signal, simulate

reals = st.floats(-4.0, 4.0, allow_nan=False)
starts = st.integers(0, 8)
STEPS = 15


def _vectors(dim: int) -> st.SearchStrategy[list[float]]:
    return st.lists(reals, min_size=dim, max_size=dim)


# ------------------------------------------------------------------ signal values
@given(dim=st.integers(1, 3), amplitude=reals, start=starts, data=st.data())
def test_const_is_amplitude_times_vector_from_start(dim: int, amplitude: float, start: int, data: st.DataObject) -> None:
    vector = data.draw(_vectors(dim))
    signal = Signal.from_table({"signal": "const", "amplitude": amplitude, "vector": vector, "start": start}, dim, "attack")
    values = signal.values(STEPS)
    assert values.shape == (STEPS + 1, dim)
    assert np.all(values[:start] == 0.0)
    assert np.array_equal(values[start:], np.tile(amplitude * np.array(vector), (STEPS + 1 - start, 1)))


@given(dim=st.integers(1, 3), amplitude=reals, frequency=reals, phase=reals, start=starts, data=st.data())
def test_sin_is_amplitude_sin_frequency_k_plus_phase_at_the_absolute_step(
    dim: int, amplitude: float, frequency: float, phase: float, start: int, data: st.DataObject
) -> None:
    vector = data.draw(_vectors(dim))
    table = {"signal": "sin", "amplitude": amplitude, "frequency": frequency, "phase": phase, "vector": vector, "start": start}
    values = Signal.from_table(table, dim, "attack").values(STEPS)
    for k in range(STEPS + 1):
        expected = [0.0] * dim if k < start else [amplitude * math.sin(frequency * k + phase) * v for v in vector]
        assert np.allclose(values[k], expected, rtol=1e-12, atol=1e-12), k


def test_defaults_are_amplitude_1_frequency_1_phase_0_all_ones_from_step_0() -> None:
    values = Signal.from_table({"signal": "sin"}, 2, "attack").values(4)
    assert np.allclose(values, np.outer(np.sin(np.arange(5)), np.ones(2)), rtol=0, atol=1e-15)
    assert np.array_equal(Signal.from_table({"signal": "const"}, 3, "attack").values(2), np.ones((3, 3)))


def _int_matrices(rows: int, cols: int) -> st.SearchStrategy[list[list[int]]]:
    return st.lists(st.lists(st.integers(-2, 2), min_size=cols, max_size=cols), min_size=rows, max_size=rows)


@given(dim=st.integers(1, 3), q=st.integers(1, 3), amplitude=st.integers(-3, 3), start=starts, data=st.data())
def test_imp_is_the_exosystem_f_equals_C_w_with_w_from_f0(dim: int, q: int, amplitude: int, start: int, data: st.DataObject) -> None:
    """Integer W, f0, C: every value is an exact integer, compared with exact arithmetic."""
    W = data.draw(_int_matrices(q, q))
    f0 = data.draw(st.lists(st.integers(-2, 2), min_size=q, max_size=q))
    table: dict[str, Any] = {"signal": "imp", "amplitude": amplitude, "W": W, "f0": f0, "start": start}
    if q != dim or data.draw(st.booleans()):
        table["C"] = data.draw(_int_matrices(dim, q))
    C = table.get("C", np.eye(q, dtype=int).tolist())
    values = Signal.from_table(table, dim, "attack").values(STEPS)
    w = f0
    for k in range(STEPS + 1):
        if k < start:
            assert np.all(values[k] == 0.0), k
            continue
        expected = [amplitude * sum(c * x for c, x in zip(row, w)) for row in C]
        assert values[k].tolist() == expected, k
        w = [sum(a * x for a, x in zip(row, w)) for row in W]


def test_imp_signal_with_output_map() -> None:
    """A rotation read through C = [1, 0] from f0 = [1, 0] at step 2: cos(pi/2 (k - 2))."""
    spec = {"signal": "imp", "W": [[0, -1], [1, 0]], "f0": [1, 0], "C": [[1, 0]], "start": 2}
    values = Signal.from_table(spec, 1, "attack").values(6)
    assert values[:, 0].tolist() == [0, 0, 1, 0, -1, 0, 1]


def test_signals_keep_the_exact_values_as_written() -> None:
    table = {"signal": "imp", "amplitude": Decimal("0.1"), "W": [[Decimal("0.65")]], "f0": [Decimal("0.3")], "C": [[1], [Decimal("2.5")]]}
    signal = Signal.from_table(table, 2, "attack")
    assert signal.amplitude_exact == Fraction(1, 10) and signal.amplitude == 0.1
    assert signal.W_exact == ((Fraction(13, 20),),)
    assert signal.f0_exact == (Fraction(3, 10),)
    assert signal.C_exact == ((Fraction(1),), (Fraction(5, 2),))
    assert signal.vector_exact == (Fraction(1), Fraction(1))  # the default vector, exactly
    sin = Signal.from_table({"signal": "sin", "vector": [Decimal("0.2"), 3]}, 2, "attack")
    assert sin.vector_exact == (Fraction(1, 5), Fraction(3)) and sin.vector.tolist() == [0.2, 3.0]
    assert Signal.from_table({"signal": "const", "amplitude": 0.1}, 1, "attack").amplitude_exact == Fraction(0.1)
    timed = Signal.from_table({"signal": "sin", "frequency": Decimal("0.30000000000000000001"), "phase": Fraction(1, 3)},
                              1, "attack")
    assert timed.frequency_exact == Fraction(3, 10) + Fraction(1, 10**20) and timed.frequency == 0.3
    assert timed.phase_exact == Fraction(1, 3) and timed.phase == 1 / 3
    default = Signal.from_table({"signal": "sin"}, 1, "attack")
    assert (default.frequency_exact, default.phase_exact) == (Fraction(1), Fraction(0))


@given(kind=st.sampled_from(["const", "sin", "imp", "random"]), dim=st.integers(1, 3), size=st.integers(1, 7),
       rows=st.integers(1, 3), start=starts, frequency=reals, phase=reals)
def test_blocks_of_values_are_the_stream_bit_for_bit(kind: str, dim: int, size: int, rows: int, start: int,
                                                     frequency: float, phase: float) -> None:
    """Signal.chunks (the simulator's) computes const and sin a block at a time; the numbers are those of stream."""
    table: dict[str, Any] = {"signal": kind, "amplitude": 1.5, "start": start}
    if kind in ("const", "sin"):
        table["vector"] = np.linspace(-1.0, 2.0, dim).tolist()
    if kind == "sin":
        table.update(frequency=frequency, phase=phase)
    if kind == "imp":
        table.update(W=(0.8 * np.eye(dim) + 0.1).tolist(), f0=np.arange(1.0, dim + 1).tolist())
    signal = Signal.from_table(table, dim, "attack")
    chunks, stream = signal.chunks(size, rows), signal.stream(rows)
    blocks = np.concatenate([next(chunks) for _ in range(3)])
    expected = np.stack([next(stream) for _ in range(3 * size)])
    assert blocks.shape == expected.shape == ((3 * size, rows, dim) if kind == "random" else (3 * size, dim))
    assert np.array_equal(blocks, expected)
    assert np.array_equal(signal.values(3 * size - 1, rows), expected)


# ------------------------------------------------------------------ random
@given(amplitude=st.floats(0.01, 100.0), start=starts, rows=st.integers(1, 4), dim=st.integers(1, 3), seed=st.integers(0, 2**32))
def test_random_is_bounded_zero_before_start_and_a_function_of_its_seed(
    amplitude: float, start: int, rows: int, dim: int, seed: int
) -> None:
    table = {"signal": "random", "amplitude": amplitude, "start": start, "seed": seed}
    signal = Signal.from_table(table, dim, "attack")
    values = signal.values(STEPS, rows=rows)
    assert values.shape == (STEPS + 1, rows, dim)
    assert np.all(values[:start] == 0.0)
    assert np.all(np.abs(values) <= amplitude)
    assert np.array_equal(values, Signal.from_table(table, dim, "attack").values(STEPS, rows=rows))  # reproducible
    assert np.array_equal(values[:6], signal.values(5, rows=rows))  # a value depends on k, not on how far one reads
    other = Signal.from_table({**table, "seed": seed + 1}, dim, "attack").values(STEPS, rows=rows)
    assert not np.array_equal(values[start:], other[start:])


def test_random_draws_are_uniform_and_independent_across_agents_and_components() -> None:
    amplitude = 2.5
    values = Signal.from_table({"signal": "random", "amplitude": amplitude, "seed": 3}, 2, "attack").values(2499, rows=2)
    flat = values.reshape(-1)
    assert scipy.stats.kstest(flat, scipy.stats.uniform(-amplitude, 2 * amplitude).cdf).pvalue > 1e-3
    assert flat.min() < -0.99 * amplitude and flat.max() > 0.99 * amplitude  # the whole interval is reached
    columns = values.reshape(len(values), -1).T  # (agent 1, x1), (agent 1, x2), (agent 2, x1), (agent 2, x2)
    correlation = np.corrcoef(columns)
    assert np.max(np.abs(correlation - np.eye(4))) < 0.1


# ------------------------------------------------------------------ channels, through the simulator
_SIGNAL_EXTRAS: dict[str, st.SearchStrategy[dict[str, Any]]] = {
    "const": st.fixed_dictionaries({}),
    "sin": st.fixed_dictionaries({"frequency": reals, "phase": reals}),
    "imp": st.fixed_dictionaries({"W": st.just([[0.8]]), "f0": st.lists(reals, min_size=1, max_size=1)}),
    "random": st.fixed_dictionaries({}, optional={"seed": st.integers(0, 50)}),
}


@st.composite
def attack_tables(draw: st.DrawFn, n_agents: int, n: int, m: int) -> dict[str, Any]:
    kind = draw(st.sampled_from(sorted(_SIGNAL_EXTRAS)))
    channel = draw(st.sampled_from(["actuator", "sensor"]))
    agents = draw(st.lists(st.integers(1, n_agents), min_size=1, max_size=n_agents, unique=True))
    table = {"agent": agents if len(agents) > 1 else agents[0], "channel": channel, "signal": kind,
             "amplitude": draw(reals), "start": draw(st.integers(0, 4)), **draw(_SIGNAL_EXTRAS[kind])}
    if kind == "imp":
        table["C"] = [[1.0]] * (m if channel == "actuator" else n)  # W is 1 x 1: C maps it onto the channel
    return table


@st.composite
def attacked_cases(draw: st.DrawFn) -> dict[str, Any]:
    n_agents, n, m = draw(st.integers(2, 4)), draw(st.integers(1, 3)), draw(st.integers(1, 2))
    rng = np.random.default_rng(draw(st.integers(0, 2**32)))
    A = rng.uniform(-1, 1, (n, n))
    return {
        "agents": {"A": (A / max(1.0, np.max(np.abs(np.linalg.eigvals(A))))).tolist(), "B": rng.uniform(-1, 1, (n, m)).tolist()},
        "graph": {"name": f"{draw(st.sampled_from(['path', 'cycle', 'star', 'complete']))}:{n_agents}"},
        "gain": {"K": rng.uniform(-1, 1, (m, n)).tolist(), "c": draw(st.floats(0.1, 1.0))},
        "attack": draw(st.lists(attack_tables(n_agents, n, m), min_size=1, max_size=3)),
        "run": {"steps": 8, "seed": draw(st.integers(0, 100))},
    }


def _injections(case: Case) -> tuple[np.ndarray, np.ndarray]:
    """u^a (steps+1, N, m) and x^a (steps+1, N, n): every table's values summed on its agents."""
    steps, N, n, m = case.run.steps, case.graph.n, case.model.n, case.model.m
    ua, xa = np.zeros((steps + 1, N, m)), np.zeros((steps + 1, N, n))
    for attack in case.attacks:
        values = attack.signal.values(steps, rows=len(attack.agents))
        if values.ndim == 2:  # one value for every attacked agent
            values = values[:, None, :]
        target = ua if attack.channel == "actuator" else xa
        target[:, list(attack.agents)] += values
    return ua, xa


def _assert_close(found: np.ndarray, expected: np.ndarray, scale: np.ndarray) -> None:
    assert np.max(np.abs(found - expected), initial=0.0) <= 1e-12 * max(1.0, float(np.max(np.abs(scale))))


@given(attacked_cases())
def test_actuator_attacks_enter_u_sensor_attacks_enter_the_exchanged_state(spec: dict[str, Any]) -> None:
    case = Case.from_dict(spec)
    traj = simulate(case)
    ua, xa = _injections(case)
    A, B, K, c = case.model.A, case.model.B, case.design.K, case.design.c
    Lhat = case.graph.normalized_laplacian(sparse=False)
    _assert_close(traj.xc - traj.x, xa, traj.x)  # eq. (8) on the attacked agents, x^c = x elsewhere
    _assert_close(traj.epsbar, -np.einsum("ij,kjn->kin", Lhat, traj.xc), traj.xc)  # neighbours receive x^c
    # eq. (1) with (3) and (7): x(k+1) = A x(k) + B (c K epsbar(k) + u^a(k))
    predicted = traj.x[:-1] @ A.T + (c * traj.epsbar[:-1] @ K.T + ua[:-1]) @ B.T
    _assert_close(traj.x[1:], predicted, traj.x)


def test_tables_on_one_agent_add() -> None:
    base = {"agents": {"model": "oscillator"}, "graph": {"name": "path:3"}, "gain": {"K": [[0.2, 0.3]], "c": 1},
            "run": {"steps": 6}}
    sensor = [{"agent": 2, "channel": "sensor", "signal": "const", "vector": [1, 2]},
              {"agent": [2, 3], "channel": "sensor", "signal": "sin", "amplitude": 0.5}]
    both = simulate(Case.from_dict({**base, "attack": sensor}))
    alone = [simulate(Case.from_dict({**base, "attack": [table]})) for table in sensor]
    assert np.allclose(both.xc - both.x, sum(t.xc - t.x for t in alone), rtol=0, atol=1e-14)
    two = simulate(Case.from_dict({**base, "attack": [{"agent": 1, "signal": "const"}, {"agent": 1, "signal": "const", "amplitude": 2}]}))
    one = simulate(Case.from_dict({**base, "attack": [{"agent": 1, "signal": "const", "amplitude": 3}]}))
    assert np.allclose(two.x, one.x, rtol=1e-14, atol=1e-14)
    assert not np.allclose(two.x, simulate(Case.from_dict(base)).x)  # the attack did act


def test_an_attack_is_on_one_channel_of_its_agents_with_that_channels_dimension() -> None:
    attack = Attack.from_table({"agent": [3, 1], "signal": "const"}, 4, 3, 2, "attack[1]")
    assert attack.agents == (2, 0) and attack.channel == "actuator" and attack.signal.dim == 2  # default: actuator, m
    sensor = Attack.from_table({"agent": 4, "channel": "sensor", "signal": "const"}, 4, 3, 2, "attack[1]")
    assert sensor.agents == (3,) and sensor.signal.dim == 3  # n


# ------------------------------------------------------------------ random tables within a case
def _random_case(*tables: dict[str, Any], seed: int = 0) -> Case:
    return Case.from_dict({"agents": {"model": "single-integrator"}, "graph": {"name": "path:2"},
                           "gain": {"K": [[1]], "c": 0.5}, "attack": list(tables), "run": {"steps": 3, "seed": seed}})


def test_random_tables_without_a_seed_draw_independently_of_each_other() -> None:
    table = {"agent": 1, "signal": "random"}
    first, second = (a.signal.values(50) for a in _random_case(table, table).attacks)
    assert not np.array_equal(first, second)
    assert abs(np.corrcoef(first.ravel(), second.ravel())[0, 1]) < 0.5
    seeded = {"agent": 2, "signal": "random", "seed": 9}
    alone = _random_case(seeded).attacks[0].signal.values(50)
    assert np.array_equal(alone, _random_case(table, table, seeded).attacks[2].signal.values(50))  # its seed decides
    assert not np.array_equal(_random_case(table, seed=0).attacks[0].signal.values(50),
                              _random_case(table, seed=1).attacks[0].signal.values(50))  # run.seed seeds the default


@pytest.mark.xfail(strict=True, reason="Signal.stream seeds step k with default_rng([seed, k]), and numpy's SeedSequence "
                   "zero-pads, so step 0 is default_rng(seed): a random leader reference (default seed run.seed) draws "
                   "r(0) from the very generator state that draws the initial states x(0)")
def test_a_random_leader_reference_does_not_reuse_the_initial_states_generator() -> None:
    case = Case.from_dict({"agents": {"model": "oscillator"}, "graph": {"name": "path:3"}, "gain": {"K": [[0.2, 0.3]], "c": 1},
                           "leader": {"K0": [[0.1, 0.4]], "listeners": [1], "reference": {"signal": "random"}},
                           "run": {"steps": 3, "seed": 7}})
    r0 = case.leader.reference.values(0)[0]
    assert not np.array_equal(r0, np.random.default_rng(case.run.seed).uniform(-1.0, 1.0, r0.shape))


# ------------------------------------------------------------------ bad tables
def _case(*tables: dict[str, Any]) -> dict[str, Any]:
    """Five oscillators (n = 2 states, m = 1 input) with the given attack tables."""
    return {"agents": {"model": "oscillator"}, "graph": {"name": "path:5"}, "gain": {"K": [[0.2, 0.3]], "c": 1},
            "attack": list(tables), "run": {"steps": 3}}


GOOD = {"agent": 3, "channel": "actuator", "signal": "sin"}


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({"channel": "sensor", "signal": "const"}, "attack[2].agent: missing; expected an agent number 1..5 or a list of them"),
        ({**GOOD, "agent": 9}, "attack[2].agent: expected an agent number in 1..5; found 9"),
        ({**GOOD, "agent": 0}, "attack[2].agent: expected an agent number in 1..5; found 0"),
        ({**GOOD, "agent": []}, "attack[2].agent: expected an agent number 1..5 or a non-empty list; found []"),
        ({**GOOD, "agent": [2, 4, 2]}, "attack[2].agent: lists an agent twice: [2, 4, 2]"),
        ({**GOOD, "agent": "3"}, "attack[2].agent: expected an integer; found '3'"),
        ({**GOOD, "agent": True}, "attack[2].agent: expected an integer; found True"),
        ({**GOOD, "channel": "network"}, "attack[2].channel: expected one of 'actuator', 'sensor'; found 'network'"),
        ({"agent": 1}, "attack[2].signal: expected one of 'const', 'sin', 'imp', 'random'; found None"),
        ({**GOOD, "signal": "square"}, "attack[2].signal: expected one of 'const', 'sin', 'imp', 'random'; found 'square'"),
        ({**GOOD, "signal": "imp"}, "attack[2].W: missing; an imp signal needs W and f0"),
        ({"agent": 1, "signal": "imp", "W": [[1]]}, "attack[2].f0: missing; an imp signal needs W and f0"),
        ({"agent": 1, "signal": "imp", "W": [[1, 0]], "f0": [1]}, "attack[2].W: has shape 1 x 2; expected a square matrix"),
        ({"agent": 1, "signal": "imp", "W": [[1, 0], [0, 1]], "f0": [1, 0]},
         "attack[2].W: is 2 x 2; expected 1 x 1 (the channel's dimension), or give C (1 x 2)"),
        ({"agent": 1, "channel": "sensor", "signal": "imp", "W": [[1]], "f0": [1], "C": [[1]]},
         "attack[2].C: has shape 1 x 1; expected 2 x 1"),
        ({"agent": 1, "signal": "imp", "W": [[1, 0], [0, 1]], "f0": [1], "C": [[1, 1]]}, "attack[2].f0: has 1 entries; expected 2"),
        ({**GOOD, "vector": [1, 2]}, "attack[2].vector: has 2 entries; expected 1"),
        ({**GOOD, "channel": "sensor", "vector": [1]}, "attack[2].vector: has 1 entries; expected 2"),
        ({**GOOD, "amplitude": float("nan")}, "attack[2].amplitude: expected a finite real number; found nan"),
        ({**GOOD, "frequency": "fast"}, "attack[2].frequency: expected a finite real number; found 'fast'"),
        ({**GOOD, "start": -3}, "attack[2].start: expected an integer >= 0; found -3"),
        ({**GOOD, "start": 1.5}, "attack[2].start: expected an integer; found 1.5"),
        ({"agent": 1, "signal": "random", "seed": -1}, "attack[2].seed: expected an integer >= 0; found -1"),
        ({**GOOD, "colour": "red"}, "attack[2].colour: unknown key; expected one of: agent, channel, signal"),
    ],
)
def test_a_bad_table_is_refused_naming_its_field(table: dict[str, Any], message: str) -> None:
    with pytest.raises(CaseError) as err:
        Case.from_dict(_case(GOOD, table))  # the second table is the bad one
    text = str(err.value)
    assert text.startswith(message), text
    assert "\n" not in text


@pytest.mark.parametrize("key", ["W", "f0", "C"])
def test_exosystem_keys_are_refused_beside_another_signal(key: str) -> None:
    """Through the Python API (a case refuses them earlier, see tests/sim/test_case.py)."""
    with pytest.raises(CaseError, match=rf'^leader\.reference\.{key}: is only used by signal = "imp"; found signal = \'const\''):
        Signal.from_table({"signal": "const", key: [[1]]}, 1, "leader.reference")
