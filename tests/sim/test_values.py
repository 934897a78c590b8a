"""The range checks of user values: limits checked before anything is converted or expanded."""

from __future__ import annotations

import time
from decimal import Decimal
from fractions import Fraction

import pytest

from sim import CaseError
from sim.values import (
    MAX_DIGITS,
    MAX_EXPONENT,
    MAX_NESTING,
    check_nesting,
    describe,
    exact_scalar,
    integer,
    real_scalar,
)


@pytest.mark.parametrize("text", ["1e-999999999", "1e999999999", "-1e999999999", "1e400", "1e-400", "1e301"])
def test_huge_and_tiny_exponents_are_rejected_without_expanding(text: str) -> None:
    t0 = time.perf_counter()
    with pytest.raises(CaseError, match=r"^c: expected a magnitude between 1e-300 and 1e301 \(or 0\); found a decimal with exponent"):
        exact_scalar(Decimal(text), "c")
    assert time.perf_counter() - t0 < 0.5


@pytest.mark.parametrize("text", ["1e300", "-1e-300", "9.99e300", "0e-999999999", "0.65"])
def test_values_inside_the_limits_convert_to_finite_floats(text: str) -> None:
    q = exact_scalar(Decimal(text), "c")
    assert q == Fraction(Decimal(text))
    assert abs(real_scalar(Decimal(text), "c")) < float("inf")


def test_digit_limits_for_decimals_and_integers() -> None:
    assert MAX_EXPONENT == 300 and MAX_DIGITS == 300
    with pytest.raises(CaseError, match=f"^c: expected a decimal of at most {MAX_DIGITS} significant digits"):
        exact_scalar(Decimal("1." + "0" * MAX_DIGITS), "c")
    exact_scalar(Decimal("1." + "0" * (MAX_DIGITS - 1)), "c")
    with pytest.raises(CaseError, match=f"^w: expected an integer of at most {MAX_DIGITS} digits; found a longer one"):
        exact_scalar(10**MAX_DIGITS, "w")
    assert exact_scalar(10**MAX_DIGITS - 1, "w") == 10**MAX_DIGITS - 1
    with pytest.raises(CaseError, match="^run.steps: expected an integer of at most"):
        integer(10**5000, "run.steps", minimum=1)
    with pytest.raises(CaseError, match="^q: expected a magnitude below 1e301"):
        exact_scalar(Fraction(10**400, 3), "q")


def test_describe_never_prints_a_huge_integer() -> None:
    assert describe(10**5000) == f"an integer of more than {MAX_DIGITS} digits"
    assert "\n" not in describe("a\nb")
    assert len(describe("x" * 1000)) == 60


def test_nesting_is_checked_without_recursion() -> None:
    deep: list = []
    node = deep
    for _ in range(100_000):
        node.append([])
        node = node[0]
    with pytest.raises(CaseError, match=f"^case: expected tables and lists nested at most {MAX_NESTING} deep"):
        check_nesting({"x": deep}, "case")
    check_nesting({"a": {"b": [[1, 2], [3, 4]]}}, "case")


def test_a_numpy_float32_is_read_as_its_exact_binary_value() -> None:
    import numpy as np

    from sim.values import exact_scalar

    assert exact_scalar(np.float32(0.1), "x") == Fraction(float(np.float32(0.1)))  # not a TypeError from Fraction
    assert exact_scalar(np.float64(0.5), "x") == Fraction(1, 2)
