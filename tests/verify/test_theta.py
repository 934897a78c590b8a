"""verify/theta.py: the resilient loop's response as an exact function of theta (its limit as
theta -> 0+ on hand-made loops) and "bounded for every theta of a range"."""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from verify.kernel import to_fmpq_mat
from verify.theta import (
    _RING,
    S,
    THETA,
    AffineLoop,
    Exosystem,
    LimitKind,
    bounded_for_every_theta,
    exosystem_limit,
    noise_limit,
    sinusoid_limit,
)

# --------------------------------------------------------------- theta -> 0+ on hand-made loops


def _scalar_loop(a: Fraction, b: Fraction, k: Fraction) -> AffineLoop:
    """One agent, n = m = 1: e+ = a e - b d + u, d+ = theta (k e + d) (the resilient form)."""
    return AffineLoop(to_fmpq_mat([[a, -b], [0, 0]]), to_fmpq_mat([[0, 0], [k, 1]]), 1)


def _col(*xs: int) -> Any:
    return to_fmpq_mat([[x] for x in xs])


ONE = to_fmpq_mat([[1]])


def _residue_at_1(a: float, b: float, k: float, theta: float, via_d: bool) -> float:
    """The steady value of e under a unit constant input, in floats: (s - theta) e = ... at s = 1."""
    den = (1 - theta) * (1 - a) + theta * b * k
    return abs(-b * theta / den) if via_d else abs((1 - theta) / den)


def test_a_constant_input_on_e_keeps_its_limit_as_theta_goes_to_0() -> None:
    loop = _scalar_loop(Fraction(1, 2), Fraction(1), Fraction(1, 4))
    [part] = exosystem_limit(loop, ONE, [Exosystem(_col(1, 0), _col(0, 0), ONE, ONE, 0)], "u")
    assert (part.where, part.kind, part.order, part.limit_loop_schur) == ("z = 1", LimitKind.PERSISTS, 0, True)
    assert part.limit_amplitude == pytest.approx(2.0) == pytest.approx(_residue_at_1(0.5, 1, 0.25, 1e-9, False))


def test_an_input_through_theta_vanishes_and_a_pole_reaching_1_grows() -> None:
    loop = _scalar_loop(Fraction(1, 2), Fraction(1), Fraction(1, 4))
    [part] = exosystem_limit(loop, ONE, [Exosystem(_col(0, 0), _col(0, 1), ONE, ONE, 0)], "x^a")
    assert (part.kind, part.order, part.limit_loop_schur) == (LimitKind.VANISHES, 1, True)
    # a = 1: the loop's pole tends to z = 1 as theta -> 0, the residue there grows like 1 / theta
    [grows] = exosystem_limit(_scalar_loop(Fraction(1), Fraction(1), Fraction(1, 4)), ONE,
                              [Exosystem(_col(1, 0), _col(0, 0), ONE, ONE, 0)], "u")
    assert (grows.kind, grows.order, grows.limit_loop_schur) == (LimitKind.GROWS, -1, None)
    assert _residue_at_1(1, 1, 0.25, 1e-3, False) > 100 * _residue_at_1(1, 1, 0.25, 1e-1, False)


def test_opposite_tables_of_different_starts_cancel_and_a_pole_inside_is_transient() -> None:
    loop = _scalar_loop(Fraction(1, 2), Fraction(1), Fraction(1, 4))
    up, down = Exosystem(_col(1, 0), _col(0, 0), ONE, ONE, 0), Exosystem(_col(-1, 0), _col(0, 0), ONE, ONE, 5)
    [part] = exosystem_limit(loop, ONE, [up, down], "u")
    assert (part.kind, part.order) == (LimitKind.VANISHES, None)
    decaying = Exosystem(_col(1, 0), _col(0, 0), to_fmpq_mat([[Fraction(1, 3)]]), ONE, 0)
    assert exosystem_limit(loop, ONE, [decaying], "u") == []


def test_sinusoids_are_read_at_their_transcendental_point() -> None:
    loop = _scalar_loop(Fraction(1, 2), Fraction(1), Fraction(1, 4))
    part = sinusoid_limit(loop, ONE, [(_col(1, 0), _col(0, 0), Fraction(0))], Fraction(1, 2), "sin")
    z = np.exp(0.5j)
    assert (part.kind, part.order, part.limit_loop_schur) == (LimitKind.PERSISTS, 0, True)
    assert part.limit_amplitude == pytest.approx(1 / abs(z - 0.5))
    small = sinusoid_limit(loop, ONE, [(_col(0, 0), _col(0, 1), Fraction(0))], Fraction(1, 2), "sin")
    assert (small.kind, small.order) == (LimitKind.VANISHES, 1)
    two = sinusoid_limit(loop, ONE, [(_col(1, 0), _col(0, 0), Fraction(0)), (_col(2, 0), _col(0, 0), Fraction(1))],
                         Fraction(1, 2), "sin")
    assert two.kind is LimitKind.UNDECIDED  # two phases at one order might cancel
    noise = noise_limit(loop, ONE, _col(1, 0), _col(0, 0), "random")
    assert (noise.kind, noise.order) == (LimitKind.PERSISTS, 0)


@given(st.fractions(Fraction(-9, 10), Fraction(9, 10), max_denominator=20),
       st.fractions(Fraction(1, 10), Fraction(2), max_denominator=10),
       st.fractions(Fraction(1, 10), Fraction(1), max_denominator=10))
def test_the_exact_limit_is_the_float_response_at_a_tiny_theta(a: Fraction, b: Fraction, k: Fraction) -> None:
    [part] = exosystem_limit(_scalar_loop(a, b, k), ONE, [Exosystem(_col(1, 0), _col(0, 0), ONE, ONE, 0)], "u")
    assert part.kind is LimitKind.PERSISTS and part.order == 0
    assert part.limit_amplitude == pytest.approx(_residue_at_1(float(a), float(b), float(k), 1e-10, False), rel=1e-6)


def test_a_loop_not_of_the_resilient_form_is_refused() -> None:
    loop = AffineLoop(to_fmpq_mat([[Fraction(1, 2), 0], [1, 0]]), to_fmpq_mat([[0, 0], [0, 1]]), 1)
    with pytest.raises(ValueError, match="resilient form"):
        exosystem_limit(loop, ONE, [Exosystem(_col(1, 0), _col(0, 0), ONE, ONE, 0)], "u")


# --------------------------------------------------------------- bounded for every theta of a range


def _poly(expr: str) -> Any:
    """An element of QQ[theta, s] from its text."""
    return _RING.from_sympy(sp.sympify(expr, locals={"theta": THETA, "s": S}))


HALF = Fraction(1, 2)  # theta < 1/sqrt(2)


def test_a_pole_that_leaves_the_circle_inside_the_range_gives_a_rational_witness_beyond_it() -> None:
    out = bounded_for_every_theta([(_poly("s - 2*theta"), True)], HALF)  # |2 theta| = 1 at theta = 1/2
    assert out.bounded is False and out.witness is not None
    assert Fraction(1, 2) < out.witness and out.witness**2 < HALF
    assert any(a <= Fraction(1, 2) <= b for a, b in out.touching)


def test_poles_inside_for_every_theta_are_bounded_with_no_critical_theta() -> None:
    out = bounded_for_every_theta([(_poly("(s - theta/2) * (s**2 + theta**2/4)"), True)], HALF)
    assert out.bounded is True and out.witness is None and out.touching == ()
    assert all(0 < t and t * t < HALF for t in out.samples)


def test_a_fixed_pole_on_the_circle_is_bounded_only_when_simple_under_a_deterministic_input() -> None:
    assert bounded_for_every_theta([(_poly("(s - 1) * (s - theta/3)"), True)], HALF).bounded is True
    assert bounded_for_every_theta([(_poly("(s - 1) * (s - theta/3)"), False)], HALF).bounded is False  # BIBO
    assert bounded_for_every_theta([(_poly("(s - 1)**2"), True)], HALF).bounded is False


def test_a_pole_touching_the_circle_at_one_theta_leaves_that_theta_open() -> None:
    # s = 1 - 4 (theta - 1/4)^2... a real root reaching z = 1 at theta = 1/4 only, inside elsewhere near it
    out = bounded_for_every_theta([(_poly("s - 1 + 4*(theta - 1/4)**2"), True)], Fraction(1, 16) * 3)
    assert out.bounded is True and len(out.touching) == 1
    (a, b), = out.touching
    assert a <= Fraction(1, 4) <= b and b - a <= Fraction(1, 10**9)
