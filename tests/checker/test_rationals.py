"""checker.rationals: a certificate's exact numbers and the case's decimals as written."""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction

import pytest
from flint import fmpq
from hypothesis import given
from hypothesis import strategies as st

from checker.rationals import MAX_CHARS, Mismatch, describe, exact, integer, matrix, show, vector, written


@given(st.fractions(max_denominator=10**30))
def test_every_rational_reads_back_from_its_string(x: Fraction) -> None:
    assert exact(str(x), "f") == fmpq(x.numerator, x.denominator)
    assert exact(str(fmpq(x.numerator, x.denominator)), "f") == fmpq(x.numerator, x.denominator)


@given(st.integers(min_value=-10**40, max_value=10**40))
def test_integers_read_as_json_integers_and_strings(n: int) -> None:
    assert exact(n, "f") == exact(str(n), "f") == fmpq(n)


@pytest.mark.parametrize("value", [0.5, True, None, "0.5", "1/0", "1/-2", " 1", "1e3", "+1", "", [1], "1" * (MAX_CHARS + 1),
                                   Decimal("0.5")])
def test_anything_else_is_no_certificate_number(value: object) -> None:
    with pytest.raises(Mismatch, match="^f: expected"):
        exact(value, "f")


@pytest.mark.parametrize(("value", "expected"), [(Decimal("0.65"), fmpq(13, 20)), (Decimal("1.0"), fmpq(1)),
                                                 (Decimal("-2.5E-3"), fmpq(-1, 400)), (7, fmpq(7)), (0.1, fmpq(1, 10)),
                                                 (Decimal("0E-999"), fmpq(0)), ("0.1000000000000000000001",
                                                 fmpq(10**21 + 1, 10**22)), ("-1/3", fmpq(-1, 3)), ("2.5E-1", fmpq(1, 4))])
def test_a_case_decimal_is_the_rational_it_writes(value: object, expected: fmpq) -> None:
    assert written(value, "case.gain.c") == expected


@pytest.mark.parametrize("value", [Decimal("1e301"), Decimal("1e-301"), Decimal("NaN"), Decimal("Infinity"), float("inf"),
                                   "0.5.1", "1e", "identity", True, None, Decimal("1." + "1" * 300), "1" * 700])
def test_a_case_number_outside_the_schema_is_refused(value: object) -> None:
    with pytest.raises(Mismatch, match="^case.gain.c: expected a finite number"):
        written(value, "case.gain.c")


def test_matrices_and_vectors_check_their_shape() -> None:
    assert matrix([["1", "1/2"], [0, "-3"]], "M") == matrix([[1, "1/2"], ["0", -3]], "M")
    with pytest.raises(Mismatch, match=r"^M: expected a 2 x 2 matrix; found 1 x 2"):
        matrix([["1", "2"]], "M", shape=(2, 2))
    with pytest.raises(Mismatch, match="one length"):
        matrix([["1", "2"], ["3"]], "M")
    for bad in ([], [[]], "1", [1, 2]):
        with pytest.raises(Mismatch, match="^M: expected"):
            matrix(bad, "M")
    with pytest.raises(Mismatch, match=r"^M\[2\]\[1\]: expected an exact number"):
        matrix([["1"], [0.5]], "M")
    assert vector(["1/3", 2], "r", 2) == [fmpq(1, 3), fmpq(2)]
    with pytest.raises(Mismatch, match="^r: expected a list of 3"):
        vector(["1"], "r", 3)


def test_integers_and_messages() -> None:
    assert integer(3, "n", 1) == 3
    for bad in (0, True, "3", 3.0):
        with pytest.raises(Mismatch, match="^n: expected an integer >= 1"):
            integer(bad, "n", 1)
    assert len(describe("x" * 1000)) <= 60 and len(show(fmpq(10**100, 3))) <= 40 and show(fmpq(1, 3)) == "1/3"
