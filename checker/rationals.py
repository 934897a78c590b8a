"""Exact numbers: the certificate's own (``values`` and ``steps``) and the case's as written.

A certificate writes every number exactly: a JSON integer, or a string ``"p"`` or ``"p/q"``
(flint's ``str(fmpq)``). The case keeps the user's numbers as written: a JSON integer, a
decimal that :func:`checker.check_file` reads as a :class:`decimal.Decimal` (``0.65`` is
13/20, the case schema's reading), or an exact string where no float carries the decimal
(``"0.1000000000000000000001"``, ``"1/3"``); a float given to :func:`checker.check` is read
by its shortest decimal form (``repr``), the decimal written whenever it had at most 15
significant digits.
"""

from __future__ import annotations

import re
from decimal import Decimal
from typing import Any

from flint import fmpq, fmpq_mat, fmpz

#: Longest number string read (characters): a bound on work (a Schur-Cohn coefficient of degree 60 has ~20,000).
MAX_CHARS = 1_000_000
#: Largest |exponent| and most significant digits of a case decimal (the case schema's limits).
MAX_EXPONENT = 300
MAX_DIGITS = 300

_RATIONAL = re.compile(r"-?[0-9]+(/[0-9]+)?")
_DECIMAL = re.compile(r"-?[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?")


class Mismatch(Exception):
    """A check that failed; the message is one line saying what was expected and found."""


def describe(value: Any) -> str:
    """A short one-line description of a document value."""
    try:
        text = " ".join(repr(value).split())
    except (RecursionError, ValueError):
        return f"a {type(value).__name__}"
    return text if len(text) <= 60 else text[:57] + "..."


def show(q: fmpq) -> str:
    """An exact number as written in a certificate, cut short for a message."""
    text = str(q)
    return text if len(text) <= 40 else text[:37] + "..."


def exact(value: Any, field: str) -> fmpq:
    """A certificate number: a JSON integer or a string ``"p"`` / ``"p/q"`` with ``q > 0``."""
    if isinstance(value, int) and not isinstance(value, bool):
        return fmpq(value)
    if isinstance(value, str) and len(value) <= MAX_CHARS and _RATIONAL.fullmatch(value):
        p, _, q = value.partition("/")
        if q and fmpz(q) == 0:
            raise Mismatch(f"{field}: expected a nonzero denominator; found {describe(value)}")
        return fmpq(fmpz(p), fmpz(q) if q else fmpz(1))
    raise Mismatch(f"{field}: expected an exact number (an integer or a string \"p/q\"); found {describe(value)}")


def written(value: Any, field: str) -> fmpq:
    """A case number as written: an integer, a decimal (or float) as the decimal it writes, or an exact
    string (a decimal no float carries, ``"0.1000000000000000000001"``, or ``"p/q"``)."""
    if isinstance(value, int) and not isinstance(value, bool):
        return fmpq(value)
    if isinstance(value, str) and _RATIONAL.fullmatch(value) and len(value) <= 2 * MAX_DIGITS:
        return exact(value, field)
    if isinstance(value, str) and _DECIMAL.fullmatch(value):
        value = Decimal(value)
    elif isinstance(value, float):
        value = Decimal(repr(value))
    if isinstance(value, Decimal) and value.is_finite():
        digits = len(value.as_tuple().digits)
        if digits <= MAX_DIGITS and (not value or abs(value.adjusted()) <= MAX_EXPONENT):
            p, q = value.as_integer_ratio()
            return fmpq(p, q)
    raise Mismatch(f"{field}: expected a finite number of the case schema's range; found {describe(value)}")


def rows(value: Any, field: str) -> list[list[Any]]:
    """A matrix's rows: a non-empty list of non-empty lists of one length."""
    if not isinstance(value, list) or not value or not all(isinstance(r, list) for r in value):
        raise Mismatch(f"{field}: expected a matrix as a non-empty list of rows; found {describe(value)}")
    width = len(value[0])
    if width == 0 or any(len(r) != width for r in value):
        raise Mismatch(f"{field}: expected non-empty rows of one length; found rows of lengths "
                       f"{describe([len(r) for r in value])}")
    return value


def matrix(value: Any, field: str, reader: Any = exact, shape: tuple[int, int] | None = None) -> fmpq_mat:
    """A matrix of exact numbers (``reader``: :func:`exact` or :func:`written`), of ``shape`` if given."""
    entries = rows(value, field)
    found = (len(entries), len(entries[0]))
    if shape is not None and found != shape:
        raise Mismatch(f"{field}: expected a {shape[0]} x {shape[1]} matrix; found {found[0]} x {found[1]}")
    return fmpq_mat([[reader(v, f"{field}[{i + 1}][{j + 1}]") for j, v in enumerate(r)] for i, r in enumerate(entries)])


def vector(value: Any, field: str, length: int) -> list[fmpq]:
    """A list of ``length`` exact numbers."""
    if not isinstance(value, list) or len(value) != length:
        raise Mismatch(f"{field}: expected a list of {length} exact numbers; found {describe(value)}")
    return [exact(v, f"{field}[{i + 1}]") for i, v in enumerate(value)]


def integer(value: Any, field: str, minimum: int) -> int:
    """A JSON integer of at least ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise Mismatch(f"{field}: expected an integer >= {minimum}; found {describe(value)}")
    return value
