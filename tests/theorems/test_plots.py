"""theorems/plots.py: a claim's figure as plain data."""

from __future__ import annotations

import numpy as np
import pytest

from theorems.plots import Figure, Panel, Reference, Scale, Series, series


def test_series_default_to_the_steps_and_hold_floats() -> None:
    s = series("x", np.array([1, 2, 4]))
    assert s == Series("x", (0.0, 1.0, 2.0), (1.0, 2.0, 4.0)) and all(type(v) is float for v in s.x + s.y)
    assert series("p", [3], [2.5], points=True) == Series("p", (2.5,), (3.0,), True)


def test_a_series_needs_as_many_x_as_y() -> None:
    with pytest.raises(ValueError, match="series 'x': expected as many x as y; found 2 and 1"):
        Series("x", (0.0, 1.0), (1.0,))


def test_panels_default_to_linear_over_the_steps() -> None:
    panel = Panel("p", (series("x", [1]),))
    assert panel.scale is Scale.LINEAR and panel.reference is None and panel.x_label == "step k"
    fig = Figure("t", (panel, Panel("q", (), Scale.LOG, Reference("bound", 2.0))))
    assert fig.panels[1].reference == Reference("bound", 2.0) and Scale("log") is Scale.LOG
