"""Conversion of user values (TOML/JSON numbers, nested lists) to checked arrays.

Decimal numbers from TOML and JSON are parsed as :class:`decimal.Decimal`, so the
exact rational value the user wrote ("0.65" is 13/20) is kept beside the float array
the simulator computes with; the rigorous checkers of ``verify/`` use the exact one.
"""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction
from typing import Any

import numpy as np

from .errors import CaseError

ExactMatrix = tuple[tuple[Fraction, ...], ...]


def _describe(value: Any) -> str:
    text = repr(value) if not isinstance(value, (Decimal, Fraction)) else str(value)
    return text if len(text) <= 60 else text[:57] + "..."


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
        raise CaseError(field, f"expected a finite real number; found {_describe(value)}")
    if isinstance(value, (float, np.floating)) and not np.isfinite(value):
        raise CaseError(field, f"expected a finite real number; found {value}")
    if isinstance(value, Decimal):
        if not value.is_finite():
            raise CaseError(field, f"expected a finite real number; found {value}")
        return Fraction(value)
    if isinstance(value, np.integer):
        return Fraction(int(value))
    return Fraction(value)


def real_scalar(value: Any, field: str) -> float:
    """Return ``value`` as a finite float (see :func:`exact_scalar`)."""
    return float(exact_scalar(value, field))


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
        raise CaseError(field, f"expected a matrix as a non-empty list of rows; found {_describe(value)}")
    if not all(isinstance(row, (list, tuple)) for row in value):
        raise CaseError(field, f"expected a matrix as a list of rows (lists); found {_describe(value)}")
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
        raise CaseError(field, f"expected a non-empty list of numbers; found {_describe(value)}")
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
        raise CaseError(field, f"expected an integer; found {_describe(value)}")
    value = int(value)
    if minimum is not None and value < minimum:
        raise CaseError(field, f"expected an integer >= {minimum}; found {value}")
    return value


def choice(value: Any, field: str, options: tuple[str, ...]) -> str:
    """Parse a string that must be one of ``options``."""
    if not isinstance(value, str) or value not in options:
        listed = ", ".join(repr(o) for o in options)
        raise CaseError(field, f"expected one of {listed}; found {_describe(value)}")
    return value


def table(value: Any, field: str, allowed: tuple[str, ...]) -> dict[str, Any]:
    """Check that ``value`` is a table whose keys are all in ``allowed``."""
    if not isinstance(value, dict):
        raise CaseError(field, f"expected a table; found {_describe(value)}")
    unknown = sorted(set(value) - set(allowed))
    if unknown:
        listed = ", ".join(allowed)
        raise CaseError(f"{field}.{unknown[0]}" if field else unknown[0], f"unknown key; expected one of: {listed}")
    return value
