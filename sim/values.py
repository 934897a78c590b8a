"""Conversion of user values (TOML/JSON numbers, nested lists) to checked arrays.

Decimal numbers from TOML and JSON are parsed as :class:`decimal.Decimal`, so the
exact rational value the user wrote ("0.65" is 13/20) is kept beside the float array
the simulator computes with; the rigorous checkers of ``verify/`` use the exact one.

Every number is range-checked *before* it is converted, so a hostile value can neither
hang the conversion (``1e999999999`` would otherwise build 10^999999999) nor overflow a
float later. The limits, all named below, are far beyond any control design:

- a decimal's exponent (of its leading digit, ``Decimal.adjusted``) is within
  ``-MAX_EXPONENT .. MAX_EXPONENT`` (zero is accepted with any exponent), so every
  accepted nonzero value has a magnitude between 1e-300 and 1e301 and fits a float;
- a decimal has at most ``MAX_DIGITS`` significant digits and an integer at most
  ``MAX_DIGITS`` digits;
- values nest (tables and lists) at most ``MAX_NESTING`` deep;
- a case file is a regular file of at most ``MAX_FILE_BYTES`` bytes (see
  :func:`sim.case.read_spec`).
"""

from __future__ import annotations

from collections.abc import Iterable
from decimal import Decimal
from fractions import Fraction
from typing import Any, Literal, overload

import numpy as np

from .errors import CaseError

ExactMatrix = tuple[tuple[Fraction, ...], ...]

#: Largest ``|exponent|`` of a decimal's leading digit (``1e300`` and ``1e-300`` pass, ``1e301`` not).
MAX_EXPONENT = 300
#: Most digits of an integer, and most significant digits of a decimal.
MAX_DIGITS = 300
#: Deepest nesting of tables and lists in a case (the schema needs 5).
MAX_NESTING = 32
#: Largest case file read, in bytes (10 MiB).
MAX_FILE_BYTES = 10 * 2**20

_INT_LIMIT = 10**MAX_DIGITS
#: Fractions (from the Python API) must stay below this magnitude to convert to a float.
_MAGNITUDE_LIMIT = Fraction(10) ** (MAX_EXPONENT + 1)


def describe(value: Any) -> str:
    """A short one-line description of a user value (never a huge or deep repr)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= _INT_LIMIT:
        return f"an integer of more than {MAX_DIGITS} digits"
    try:
        text = repr(value) if not isinstance(value, (Decimal, Fraction)) else str(value)
    except (RecursionError, ValueError):
        return f"a {type(value).__name__}"
    text = text.replace("\n", " ").replace("\r", " ")
    return text if len(text) <= 60 else text[:57] + "..."


def check_decimal(value: Decimal, field: str) -> Decimal:
    """Check a finite decimal's exponent and digit count (cheap: nothing is expanded).

    Raises
    ------
    CaseError
        If ``|value.adjusted()| > MAX_EXPONENT`` (for a nonzero value) or it has more
        than ``MAX_DIGITS`` significant digits.
    """
    digits = len(value.as_tuple().digits)
    if digits > MAX_DIGITS:
        raise CaseError(field, f"expected a decimal of at most {MAX_DIGITS} significant digits; found one of {digits}")
    if value and abs(value.adjusted()) > MAX_EXPONENT:
        raise CaseError(
            field,
            f"expected a magnitude between 1e-{MAX_EXPONENT} and 1e{MAX_EXPONENT + 1} (or 0); found a decimal "
            f"with exponent {value.adjusted()}",
        )
    return value


def check_int(value: int, field: str) -> int:
    """Check an integer has at most ``MAX_DIGITS`` digits (compared, never printed)."""
    if abs(value) >= _INT_LIMIT:
        raise CaseError(field, f"expected an integer of at most {MAX_DIGITS} digits; found a longer one")
    return value


def check_nesting(value: Any, field: str, limit: int = MAX_NESTING) -> None:
    """Check, without recursion, that tables and lists nest at most ``limit`` deep."""
    stack = [(value, 1)]
    while stack:
        node, depth = stack.pop()
        children: Iterable[Any]
        if isinstance(node, dict):
            children = node.values()
        elif isinstance(node, (list, tuple)):
            children = node
        else:
            continue
        if depth > limit:
            raise CaseError(field, f"expected tables and lists nested at most {limit} deep; found deeper nesting")
        stack.extend((child, depth + 1) for child in children)


def exact_scalar(value: Any, field: str) -> Fraction:
    """Return ``value`` as an exact rational, rejecting non-numbers and non-finite values.

    Parameters
    ----------
    value : int, float, Decimal, Fraction or numpy scalar
        The number; a float converts to its exact binary value.
    field : str
        Field name for the error message.

    Raises
    ------
    CaseError
        If ``value`` is not a finite real number.
    """
    if isinstance(value, bool) or not isinstance(
        value, (int, float, Decimal, Fraction, np.integer, np.floating)
    ):
        raise CaseError(field, f"expected a finite real number; found {describe(value)}")
    if isinstance(value, (float, np.floating)) and not np.isfinite(value):
        raise CaseError(field, f"expected a finite real number; found {value}")
    if isinstance(value, Decimal):
        if not value.is_finite():
            raise CaseError(field, f"expected a finite real number; found {value}")
        return Fraction(check_decimal(value, field))
    if isinstance(value, (int, np.integer)):
        return Fraction(check_int(int(value), field))
    if isinstance(value, Fraction) and abs(value) >= _MAGNITUDE_LIMIT:
        raise CaseError(field, f"expected a magnitude below 1e{MAX_EXPONENT + 1}; found a larger fraction")
    return Fraction(float(value) if isinstance(value, np.floating) else value)  # a float32 is no float: exactly one


def real_scalar(value: Any, field: str) -> float:
    """Return ``value`` as a finite float (see :func:`exact_scalar`)."""
    return float(exact_scalar(value, field))


@overload
def matrix(value: Any, field: str, *, exact: Literal[True]) -> tuple[np.ndarray, ExactMatrix]: ...


@overload
def matrix(value: Any, field: str, *, exact: Literal[False] = ...) -> tuple[np.ndarray, None]: ...


def matrix(value: Any, field: str, *, exact: bool = False) -> tuple[np.ndarray, ExactMatrix | None]:
    """Parse a 2-D real matrix given as nested lists (or an array).

    Parameters
    ----------
    value : nested list or numpy array
        Rows of equal length, each entry a finite real number.
    field : str
        Field name for error messages.
    exact : bool
        Also return the exact rational entries.

    Returns
    -------
    (numpy.ndarray, tuple of tuples of Fraction or None)
        The float matrix and, when ``exact``, the exact one.
    """
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or not value:
        raise CaseError(field, f"expected a matrix as a non-empty list of rows; found {describe(value)}")
    if not all(isinstance(row, (list, tuple)) for row in value):
        raise CaseError(field, f"expected a matrix as a list of rows (lists); found {describe(value)}")
    width = len(value[0])
    for i, row in enumerate(value):
        if len(row) != width or width == 0:
            raise CaseError(
                field, f"row {i + 1} has {len(row)} entries; expected {width} like row 1 (rows must be non-empty and of equal length)"
            )
    rows = [
        tuple(exact_scalar(v, f"{field}[{i + 1}][{j + 1}]") for j, v in enumerate(row))
        for i, row in enumerate(value)
    ]
    array = np.array([[float(v) for v in row] for row in rows], dtype=float)
    return array, (tuple(rows) if exact else None)


def exact_vector(value: Any, field: str, length: int | None = None) -> tuple[Fraction, ...]:
    """Parse a 1-D real vector as exact rationals, optionally of a required ``length``.

    Raises
    ------
    CaseError
        If ``value`` is not a non-empty list of finite real numbers of ``length`` entries.
    """
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)) or not value:
        raise CaseError(field, f"expected a non-empty list of numbers; found {describe(value)}")
    out = tuple(exact_scalar(v, f"{field}[{i + 1}]") for i, v in enumerate(value))
    if length is not None and len(out) != length:
        raise CaseError(field, f"has {len(out)} entries; expected {length}")
    return out


def vector(value: Any, field: str, length: int | None = None) -> np.ndarray:
    """Parse a 1-D real vector, optionally of a required ``length`` (see :func:`exact_vector`)."""
    return np.array([float(v) for v in exact_vector(value, field, length)], dtype=float)


def integer(value: Any, field: str, *, minimum: int | None = None) -> int:
    """Parse an integer, optionally bounded below."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise CaseError(field, f"expected an integer; found {describe(value)}")
    value = check_int(int(value), field)
    if minimum is not None and value < minimum:
        raise CaseError(field, f"expected an integer >= {minimum}; found {value}")
    return value


def choice(value: Any, field: str, options: tuple[str, ...]) -> str:
    """Parse a string that must be one of ``options``."""
    if not isinstance(value, str) or value not in options:
        listed = ", ".join(repr(o) for o in options)
        raise CaseError(field, f"expected one of {listed}; found {describe(value)}")
    return value


def table(value: Any, field: str, allowed: tuple[str, ...]) -> dict[str, Any]:
    """Check that ``value`` is a table whose keys are all in ``allowed``."""
    if not isinstance(value, dict):
        raise CaseError(field or "case", f"expected a table; found {describe(value)}")
    unknown = sorted(set(value) - set(allowed), key=str)
    if unknown:
        listed = ", ".join(allowed)
        raise CaseError(f"{field}.{unknown[0]}" if field else unknown[0], f"unknown key; expected one of: {listed}")
    return value
