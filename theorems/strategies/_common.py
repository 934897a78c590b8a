"""What the strategy modules share: option checking, and the small entries they draw."""

from __future__ import annotations

from hypothesis.errors import InvalidArgument

#: Small matrix and vector entries, 0 (what examples shrink to) first.
ENTRIES = (0.0, 1.0, -1.0, 0.5)


def bounds(value: int | tuple[int, int], name: str, minimum: int) -> tuple[int, int]:
    """``(low, high)`` of an exact value or of bounds, checked: ``minimum <= low <= high``.

    Raises
    ------
    InvalidArgument
        When the bounds are out of order or below ``minimum``.
    """
    lo, hi = (value, value) if isinstance(value, int) else value
    if lo < minimum or hi < lo:
        raise InvalidArgument(f"Cannot have {name}={value!r}; expected {minimum} <= low <= high")
    return lo, hi
