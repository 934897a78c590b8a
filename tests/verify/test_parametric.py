"""Critical parameters of a polynomial family and exact root location."""

from __future__ import annotations

import sympy as sp
from flint import fmpq_poly
from hypothesis import given, settings
from hypothesis import strategies as st

from verify.longrun import Location
from verify.parametric import critical_factors, locate

P, S = sp.symbols("p s")


def _roots(factors: list[tuple[sp.Poly, str]], kind: str) -> set:
    return {r for f, k in factors if k == kind for r in sp.roots(f, P)}


def test_a_root_moving_as_2p_meets_the_circle_at_p_plus_and_minus_one_half() -> None:
    factors = critical_factors(sp.Poly(S - 2 * P, P, S), P, S)
    assert _roots(factors, "s = 1") == {sp.Rational(1, 2)} and _roots(factors, "s = -1") == {sp.Rational(-1, 2)}
    assert _roots(factors, "circle") == {sp.Rational(1, 2), sp.Rational(-1, 2)}
    assert _roots(factors, "lead") == set()  # monic in s: nothing escapes
    assert all(f.LC() == 1 for f, _ in factors)


def test_a_complex_pair_on_the_circle_is_found_by_the_resultant_only() -> None:
    """s^2 + p: roots +-i sqrt(p), on the circle at p = 1 where neither s = 1 nor s = -1 is a root."""
    factors = critical_factors(sp.Poly(S**2 + P, P, S), P, S)
    assert 1 in _roots(factors, "circle") and 1 not in _roots(factors, "s = 1") | _roots(factors, "s = -1")


def test_an_escaping_root_is_critical_where_the_leading_coefficient_vanishes() -> None:
    factors = critical_factors(sp.Poly((P - sp.Rational(1, 3)) * S - 1, P, S), P, S)
    assert _roots(factors, "lead") == {sp.Rational(1, 3)}


def test_a_self_reciprocal_family_is_never_inside_and_says_so() -> None:
    assert critical_factors(sp.Poly(S**2 - P * S + 1, P, S), P, S) is None  # roots z, 1/z for every p


@settings(max_examples=30, deadline=None)
@given(st.fractions(-3, 3).filter(lambda r: r != 0), st.integers(1, 4))
def test_the_critical_points_bracket_every_change_of_where_the_roots_lie(a, k) -> None:
    """g = s^k - a p: |s| = |a p|^(1/k); it crosses the circle exactly at |p| = 1/|a|, a root of some factor."""
    a = sp.Rational(a.numerator, a.denominator)
    factors = critical_factors(sp.Poly(S**k - a * P, P, S), P, S)
    assert {1 / abs(a), -1 / abs(a)} & _roots(factors, "circle")


def test_locate_is_exact_on_the_circle_and_rigorous_off_it() -> None:
    assert locate(fmpq_poly([1, 0, 1])) == {Location.ON}  # s^2 + 1
    assert locate(fmpq_poly([-1, 2])) == {Location.INSIDE}  # s - 1/2
    assert locate(fmpq_poly([-2, 1])) == {Location.OUTSIDE}
    assert locate(fmpq_poly([3])) == set()
    assert locate(fmpq_poly([-1, 0, 1]) * fmpq_poly([1, 3])) == {Location.ON, Location.INSIDE}  # +-1, -1/3
