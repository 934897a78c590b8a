"""Plot data: what a claim's figure shows, as data the reports draw (:attr:`theorems.claim.Claim.figure`).

A claim says what its counterexample's figure is about (an estimation error, a deviation
against graph distance, a matrix quantity against ``k``) by returning a :class:`Figure`:
titled panels of titled series, each panel linear or log in ``y``, with an optional
horizontal reference line and its axis labels. :mod:`reports.figures` draws it
(:func:`reports.figures.plot_figure`) without knowing the claim; the values are floats
(a figure shows, it never decides).
"""

from __future__ import annotations

import enum
from collections.abc import Iterable
from dataclasses import dataclass


class Scale(enum.StrEnum):
    """How a panel's ``y`` axis is scaled."""

    LINEAR = "linear"
    LOG = "log"
    """Non-negative values; zeros are drawn at a floor far below the largest value."""


@dataclass(frozen=True)
class Series:
    """One titled series of a panel: ``y`` against ``x``, drawn as a line or as points.

    Attributes
    ----------
    title : str
        Its name in the panel's legend.
    x, y : tuple of float
        The points, as many ``x`` as ``y``.
    points : bool
        Draw markers without a line (values at discrete places, e.g. per agent).
    """

    title: str
    x: tuple[float, ...]
    y: tuple[float, ...]
    points: bool = False

    def __post_init__(self) -> None:
        if len(self.x) != len(self.y):
            raise ValueError(f"series {self.title!r}: expected as many x as y; found {len(self.x)} and {len(self.y)}")


@dataclass(frozen=True)
class Reference:
    """A horizontal reference line of a panel (a bound, the average a claim promises), with its title."""

    title: str
    y: float


@dataclass(frozen=True)
class Panel:
    """One titled panel: its series, its scale, an optional reference line and its axis labels."""

    title: str
    series: tuple[Series, ...]
    scale: Scale = Scale.LINEAR
    reference: Reference | None = None
    x_label: str = "step k"
    y_label: str = ""


@dataclass(frozen=True)
class Figure:
    """A claim's figure of one instance: a title and its panels, drawn one under the other."""

    title: str
    panels: tuple[Panel, ...]


def series(title: str, y: Iterable[float], x: Iterable[float] | None = None, points: bool = False) -> Series:
    """A :class:`Series` of floats (``x`` default ``0, 1, 2, ...``: the steps ``k``)."""
    ys = tuple(float(v) for v in y)
    xs = tuple(float(v) for v in x) if x is not None else tuple(float(k) for k in range(len(ys)))
    return Series(title, xs, ys, points)
