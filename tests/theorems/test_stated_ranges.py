"""theorems/stated_ranges.py: the plot-ready ranges a paper states (defaults that draw nothing)."""

from __future__ import annotations

from theorems.stated_ranges import CRange, StatedRanges, ThetaBound


def test_empty_ranges_draw_and_say_nothing() -> None:
    empty = StatedRanges()
    assert (empty.c_ranges, empty.theta_bounds, empty.note, empty.cells, dict(empty.record), empty.about) == \
        ((), (), "", (), {}, "")


def test_a_range_and_a_bound_keep_their_styles() -> None:
    r, b = CRange("r", 0.5, float("inf")), ThetaBound("b", (1.0, 2.0), (0.4, 0.3), ":")
    assert (r.style, b.style, b.colour) == ("-", ":", "#d95f02")
    assert StatedRanges((r,), (b,)).c_ranges[0].high == float("inf")
