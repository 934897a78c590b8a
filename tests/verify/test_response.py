"""The attacked loops' exact responses: several [[attack]] tables decided exactly (verify.response)."""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction
from typing import Any

from hypothesis import given
from hypothesis import strategies as st

from sim import Case
from verify import to_fmpq_mat
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, UNDECIDED
from verify.response import agent_output, attack_response, resilient_inputs, resilient_response, standard

EXAMPLE_1 = {"agents": {"model": "single-integrator"}, "graph": {"name": "example-1"}, "gain": {"K": [[1.0]], "c": 1.0}}
OSCILLATOR = {"agents": {"model": "oscillator"}, "graph": {"edges": [[1, 2], [2, 1], [2, 3], [3, 4]]},
              "gain": {"Q": "identity", "R": "identity", "c": 1.0}}
ROTATION_RESILIENT = {"agents": {"A": [[0.0, -1.0], [1.0, 0.0]], "B": [[1.0], [0.0]]},
                      "graph": {"edges": [[1, 2]], "agents": 2},
                      "gain": {"Q": "identity", "R": "identity", "c": 4.366025}, "compensator": {"theta": 0.05}}
STABLE_RESILIENT = {"agents": {"A": [[0.5]], "B": [[1.0]]}, "graph": {"edges": [[1, 2], [2, 1]], "agents": 2},
                    "gain": {"K": [[0.5]], "c": 1.0}, "compensator": {"theta": 0.05}}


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


def test_opposite_constant_attacks_with_different_starts_leave_a_finite_pulse() -> None:
    case = _case(EXAMPLE_1, _const(1, start=2), _const(1, -1.0, start=5))
    # three steps of input into the integrators' consensus mode: a bounded, nonzero limit
    assert [_exact(case, i) for i in range(4)] == [BOUNDED] * 4


def test_an_imp_attack_on_a_root_of_single_integrators_is_unbounded() -> None:
    case = _case(EXAMPLE_1, {"agent": 1, "signal": "imp", "W": [[1.0]], "f0": [1.0], "start": 3},
                 _const(3, 0.5, start=1))
    assert [_exact(case, i) for i in range(4)] == [UNBOUNDED] * 4


def test_a_constant_attack_on_a_non_root_is_bounded_but_not_convergent() -> None:
    case = _case(EXAMPLE_1, _const(3), {"agent": 4, "channel": "sensor", "signal": "const", "amplitude": 2.0, "start": 4})
    assert not {int(a) for a in case.graph.root_set} & {2, 3}
    assert {_exact(case, i) for i in range(4)} <= {BOUNDED, CONVERGES}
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


def test_sinusoids_of_one_frequency_cancel_and_a_sinusoid_does_not_cancel_a_resonance() -> None:
    sine = {"agent": 1, "signal": "sin", "frequency": 0.5, "phase": 0.25}
    assert [_exact(_case(EXAMPLE_1, sine, {**sine, "amplitude": -1.0}), i) for i in range(4)] == [CONVERGES] * 4
    mixed = _case(EXAMPLE_1, sine, _const(2, start=3))
    assert [_exact(mixed, i) for i in range(4)] == [UNBOUNDED] * 4  # k grows; a sinusoid cannot cancel it
    bounded = _case(EXAMPLE_1, sine, _const(3, start=3))
    assert [_exact(bounded, i) for i in range(4)] == [BOUNDED] * 4


def test_random_tables_are_bounded_inputs_and_a_shared_seed_is_one_source() -> None:
    noise = {"agent": 1, "signal": "random", "seed": 7}
    assert _exact(_case(EXAMPLE_1, noise, {**noise, "amplitude": -1.0}), 0) == CONVERGES  # the same draws, opposite signs
    walk = _case(EXAMPLE_1, noise, {**noise, "seed": 8, "agent": 3})
    assert _exact(walk, 3) == UNBOUNDED  # a random walk along the consensus mode
    calm = _case(EXAMPLE_1, {**noise, "agent": 3})
    assert _exact(calm, 2) == BOUNDED and _exact(calm, 0) == CONVERGES  # a non-root: a stable filter of the noise
    assert _exact(calm, 2, from_rest=False) == BOUNDED  # the consensus mode from x0 stays bounded


def test_the_standard_loop_is_built_once_per_case_object() -> None:
    from verify.systems import loop_laplacian, standard_loop

    spec = {"agents": {"model": "oscillator"}, "graph": {"name": "path:3"}, "gain": {"Q": "identity", "R": "identity", "c": 1.0}}
    case = Case.from_dict(spec)
    assert standard(case) is standard(case)  # every decision on one case object shares one loop
    other = Case.from_dict(spec)
    assert standard(other) is not standard(case)  # another case object: its own loop, with the same entries
    fresh = standard_loop(other.design, loop_laplacian(other))
    assert standard(other).M == fresh.M and standard(other).C_eps == fresh.C_eps


# ------------------------------------------------------------ the resilient protocol (d9)-(d11a)


def test_resilient_sensor_columns_are_the_loops_own() -> None:
    from verify.loop import exact_loop_laplacian, exact_resilient_loop

    table = {"agent": 1, "channel": "sensor", "signal": "const", "vector": [1.0, -2.0], "amplitude": 0.5}
    case = _case(ROTATION_RESILIENT, table)
    loop = exact_resilient_loop(case.design, exact_loop_laplacian(case))
    column = resilient_inputs(case).exosystems[0][1].E
    assert column == loop.E_sensor * to_fmpq_mat([[Fraction(1, 2)], [-1], [0], [0]])  # x^a of agent 1, stacked
    assert resilient_inputs(case).M == to_fmpq_mat(loop.M)


def test_resilient_opposite_tables_cancel() -> None:
    sine = {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5, "phase": 0.2, "start": 3}
    assert resilient_response(_case(ROTATION_RESILIENT, sine, {**sine, "amplitude": -1.0})).behaviour == CONVERGES
    mixed = _case(ROTATION_RESILIENT, sine, _const(1, start=2), {"agent": 1, "signal": "random", "seed": 3})
    assert resilient_response(mixed).behaviour == UNBOUNDED  # the random table walks along A's modes
    assert resilient_response(_case(ROTATION_RESILIENT, sine, _const(2, start=2))).behaviour == BOUNDED


def test_resilient_compensator_start_is_minded() -> None:
    late = {**ROTATION_RESILIENT, "compensator": {"theta": 0.05, "start": 30}}
    early_sine = _case(late, {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5})
    run = resilient_response(early_sine)
    assert run.behaviour == UNDECIDED and "before the compensator" in run.detail  # A's modes never decay
    stable = _case({**STABLE_RESILIENT, "compensator": {"theta": 0.05, "start": 30}},
                   {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5})
    assert resilient_response(stable).behaviour == BOUNDED  # the free response decays: decided
    assert resilient_response(stable).bound is None  # the sine's state at the compensator's start is not bounded here


def test_resilient_sensor_input_needs_t0() -> None:
    spec = {"agents": {"A": [[0.5]], "B": [[1.0, 1.0]]}, "graph": {"edges": [[1, 2], [2, 1]], "agents": 2},
            "gain": {"K": [[1.0], [-1.0]], "c": 1.0}, "compensator": {"theta": 0.05}}  # B K = 0, K != 0
    run = resilient_response(_case(spec, {"agent": 1, "channel": "sensor", "signal": "const"}))
    assert run.behaviour == UNDECIDED and "T0" in run.detail
    assert resilient_response(_case(spec, _const(1))).behaviour == BOUNDED  # only a sensor input needs the lift


# ------------------------------------------------------------- attack values read exactly

PATH_3 = {"agents": {"model": "single-integrator"}, "graph": {"edges": [[1, 2], [2, 3]]}, "gain": {"K": [[0.5]], "c": 1.0}}
ROTATION_W = [[Decimal("0.6"), Decimal("-0.8")], [Decimal("0.8"), Decimal("0.6")]]


def test_constants_differing_in_the_twentieth_digit_do_not_cancel() -> None:
    tiny = _case(PATH_3, _const(1, Decimal(1)), _const(1, Decimal("-1.0000000000000000001")))
    assert tiny.attacks[0].signal.amplitude == -tiny.attacks[1].signal.amplitude  # the floats cancel
    unit = _case(PATH_3, _const(1, Decimal(1)))
    for i in range(3):
        assert _exact(tiny, i) == _exact(unit, i) == UNBOUNDED  # a root's integrator drifts, however small
    exact_zero = _case(PATH_3, _const(1, Decimal(1)), _const(1, Fraction(-1)))
    assert [_exact(exact_zero, i) for i in range(3)] == [CONVERGES] * 3


def test_an_exact_rotation_generator_stays_on_the_unit_circle() -> None:
    imp = {"agent": 2, "signal": "imp", "W": ROTATION_W, "f0": [1, 0], "C": [[1, 0]]}
    case = _case(OSCILLATOR, imp)
    (a, b), _ = case.attacks[0].signal.W
    assert Fraction(a) ** 2 + Fraction(b) ** 2 != 1  # its floats are not a rotation
    assert [_exact(case, i) for i in range(4)] == [BOUNDED] * 4
    grown = _case(OSCILLATOR, {**imp, "W": [[x * Decimal("1.00000000000000000001") for x in row] for row in ROTATION_W]})
    assert _exact(grown, 1) == UNBOUNDED  # the attacked agent sees |lambda| > 1, by 1e-20


@given(st.integers(-9, 9).filter(bool), st.integers(1, 4), st.sampled_from(["const", "sin"]))
def test_a_twentieth_digit_written_as_decimal_or_fraction_decides_like_the_net_value(
        digits: int, agent: int, kind: str) -> None:
    # a - (a + delta) = -delta exactly: the pair must decide as one table of amplitude -delta would,
    # which (by scaling) is the behaviour of a unit table; a Fraction and a decimal string agree
    a = Decimal(digits) / 4
    delta = Decimal("1e-20")
    extra = {"frequency": Decimal("0.3"), "phase": Decimal("0.1")} if kind == "sin" else {}
    one = {"agent": agent, "signal": kind, **extra}
    unit = _case(EXAMPLE_1, {**one, "amplitude": 1})
    for write in (Decimal, Fraction):
        pair = _case(EXAMPLE_1, {**one, "amplitude": write(a)}, {**one, "amplitude": -write(a + delta)})
        for i in range(4):
            assert _exact(pair, i) == _exact(unit, i)
    frequency_apart = _case(EXAMPLE_1, {**one, "amplitude": 1},
                            {**one, "amplitude": -1, **({"frequency": Decimal("0.3") + delta} if kind == "sin" else {})})
    assert all(_exact(frequency_apart, i) == (CONVERGES if kind == "const" else _exact(unit, i)) for i in range(4))
