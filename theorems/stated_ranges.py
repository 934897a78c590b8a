"""The ranges of the parameters a paper states, as plot-ready data (:attr:`theorems.registry.Paper.stated_ranges`).

A paper's hook computes them for one design and a window of ``c``; the reports draw and
print what it returns (``certify --region``'s parameter figure, a sweep's figures, its
``points.json`` and ``summary.md``) and know no theorem. Everything here is floats, read,
never decided.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class CRange:
    """An interval ``low < c < high`` that a statement asks for, drawn as vertical lines at its finite ends > 0."""

    label: str
    low: float
    high: float
    style: str = "-"
    colour: str = "#08306b"


@dataclass(frozen=True)
class ThetaBound:
    """A bound ``theta < bound(c)`` that a statement asks for, drawn as a curve through ``(c, theta)``."""

    label: str
    c: tuple[float, ...]
    theta: tuple[float, ...]
    style: str = "-."
    colour: str = "#d95f02"


@dataclass(frozen=True)
class StatedRanges:
    """What a paper states about ``c`` and ``theta`` for one design, ready to draw and to print.

    Attributes
    ----------
    c_ranges : tuple of CRange
        The ranges of ``c``, in the order they are drawn and listed.
    theta_bounds : tuple of ThetaBound
        The bounds on ``theta`` as curves over ``c``.
    note : str
        Why some of the paper's ranges are missing for this design (empty when none are).
    cells : tuple of (str, str)
        ``(column, text)``: the ranges in words, one table column each (a sweep's
        ``summary.md``); the same columns for every design of one paper.
    record : mapping
        The ranges as JSON data (a sweep's ``points.json``, beside ``graph``, ``QR`` and ``note``).
    about : str
        One paragraph on what the ranges are and where the paper states them.
    """

    c_ranges: tuple[CRange, ...] = ()
    theta_bounds: tuple[ThetaBound, ...] = ()
    note: str = ""
    cells: tuple[tuple[str, str], ...] = ()
    record: Mapping[str, Any] = field(default_factory=dict)
    about: str = ""
