"""The ranges of ``c`` and ``theta`` the paper states, for the figures and tables of ``certify --region`` and ``sweep``.

The paper's hook :attr:`theorems.registry.Paper.stated_ranges` (:func:`stated_ranges`),
computed for one design by the functions ``certify`` uses (never typed in), on a leader's
augmented graph when there is a leader:

- Theorem 1 (eq. 6; also Lemma 3's hypothesis): ``A - c lambda_i BK`` Schur for every
  nonzero eigenvalue ``lambda_i`` of ``Lhat``: the certified region of ``c`` in
  ``(0, 2 c_high)`` for the window ``(c_low, c_high)`` (:func:`verify.interval_region.c_region`:
  exact intervals, endpoints isolated algebraic numbers, drawn at their floats);
- Theorem 5 (its proof, the condition before (d12bb)): ``2 / lambda_m < c < 1 / (lambda_m
  sqrt(2 lambda_min(T Q1^-1)))`` and ``theta < 1 / sqrt(2 + lambda_min(c Lhat B^T P1 B
  Rbar1^-1))``, under each reading of :mod:`.theorem5_conditions`
  (:func:`.theorem5_conditions.theorem5_readings`, floats); the theta bound is a curve over
  :data:`RANGE_CURVE_POINTS` values of ``c`` across the window. Only for a DARE gain with a
  compensator, on at most :data:`.theorem5_conditions.MAX_DENSE_CHECK_AGENTS` agents (the
  readings' dense eigenvalues).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import replace
from fractions import Fraction
from typing import Any

import numpy as np

from sim import Case
from theorems.stated_ranges import CRange, StatedRanges, ThetaBound
from verify.systems import case_graph
from verify.interval_region import c_region
from verify.region import admissible_c
from verify.spectrum import nonzero_eigenvalues

from .theorem5_conditions import MAX_DENSE_CHECK_AGENTS, theorem5_readings

#: Values of c at which Theorem 5's theta bound is evaluated for the figures.
RANGE_CURVE_POINTS = 41
#: Line styles of the readings of Theorem 5's ranges on the figures (one per distinct reading).
THEOREM5_STYLES = ("--", ":")

#: What the ranges are, for a summary's text.
ABOUT = ("Theorem 1 (eq. 6, Lemma 3's hypothesis), `A - c lambda_i BK` Schur for every nonzero eigenvalue of "
         "Lhat (the certified region of c, exact intervals); Theorem 5 (its proof, before (d12bb)), `2/lambda_m < c < 1/(lambda_m sqrt(2 "
         "lambda_min(T Q1^-1)))` and `theta < 1/sqrt(2 + lambda_min(c Lhat B^T P1 B Rbar1^-1))`, under each reading "
         "(`theorems.papers.mustafa_modares.theorem5_conditions`).")


def _distinct(items: Iterable[Any], key: Callable[[Any], Any]) -> tuple[Any, ...]:
    """The items whose ``key`` differs from every earlier one's (readings that coincide are drawn once)."""
    seen, out = set(), []
    for item in items:
        k = tuple(round(v, 12) if math.isfinite(v) else v for v in np.ravel(key(item)))
        if k not in seen:
            seen.add(k)
            out.append(item)
    return tuple(out)


def _stated(schur: tuple[CRange, ...], theorem5_c: tuple[CRange, ...], theorem5_theta: tuple[ThetaBound, ...],
            note: str = "") -> StatedRanges:
    """The ranges with their words (a summary's columns) and their JSON (a sweep's ``points.json``)."""
    cells = (
        ("Theorem 1: admissible c", ", ".join(f"({x.low:.4g}, {x.high:.4g})" for x in schur) or "none"),
        ("Theorem 5: c", "; ".join(x.label for x in theorem5_c) or note),
        ("Theorem 5: theta bound over the c axis",
         "; ".join(f"{b.label}: {min(b.theta):.4g} to {max(b.theta):.4g}" for b in theorem5_theta) or "-"),
    )
    record = {"theorem_1_admissible_c": [[r.low, r.high] for r in schur],
              "theorem_5_c": [{"reading": r.label, "low": r.low, "high": r.high} for r in theorem5_c],
              "theorem_5_theta_bound": [{"reading": b.label, "c": list(b.c), "theta": list(b.theta)}
                                        for b in theorem5_theta]}
    return StatedRanges(schur + theorem5_c, theorem5_theta, note, cells, record, ABOUT)


def stated_ranges(case: Case, c_window: tuple[Fraction, Fraction]) -> StatedRanges:
    """Theorem 1's and Theorem 5's ranges for the case's design across ``c_window`` (see the module docstring).

    Parameters
    ----------
    case : sim.Case
        The design (its ``c`` and ``theta`` are not read: the ranges are over ``c``).
    c_window : (Fraction, Fraction)
        ``(low, high)``, ``low <= high``: the values of ``c`` the figure spans (a single
        value: the theta bound at that ``c`` only).
    """
    certified = c_region(case, Fraction(0), 2 * c_window[1], resilient=False)  # past the window: its end is no boundary
    schur = tuple(CRange(f"Theorem 1 (certified): A - c lambda_i BK Schur, {float(lo):.4g} < c < {float(hi):.4g}",
                         float(lo), float(hi)) for lo, _, hi, _ in certified.stable_runs())
    graph = case_graph(case)
    design = replace(case.design, graph=graph)
    if design.dare is None or design.compensator is None:
        return _stated(schur, (), (), "Theorem 5 is about a DARE gain (d7)-(d8) with the compensator (d9)-(d10); " + (
            "this design gives K directly" if design.dare is None else "this design has no compensator"))
    if graph.n > MAX_DENSE_CHECK_AGENTS:
        return _stated(schur, (), (), f"Theorem 5's ranges are drawn up to {MAX_DENSE_CHECK_AGENTS} agents "
                       f"(MAX_DENSE_CHECK_AGENTS); this graph has {graph.n}")
    eig = nonzero_eigenvalues(graph)
    admissible = admissible_c(design.model.A, design.BK, list(eig))  # the floats Theorem 5's readings compare with
    low, high = float(c_window[0]), float(c_window[1])
    grid = np.linspace(low, high, RANGE_CURVE_POINTS) if low < high else np.array([low])
    curves: dict[str, list[float]] = {}
    c_ranges: dict[str, CRange] = {}
    for ci in grid:
        for r in theorem5_readings(replace(design, c=float(ci), c_exact=None), eig, admissible):
            lm_reading, th_reading = (part.split(": ")[1] for part in r.name.split("; "))
            c_ranges.setdefault(lm_reading, CRange(f"Theorem 5 (lambda_m {lm_reading}): {r.c_range.low:.3g} < c < "
                                                   f"{r.c_range.high:.3g}", float(r.c_range.low), float(r.c_range.high),
                                                   THEOREM5_STYLES[len(c_ranges) % 2], "#6a3d9a"))
            curves.setdefault(f"{lm_reading}; {th_reading}", []).append(float(r.theta_bound))
    return _stated(schur, _distinct(c_ranges.values(), lambda r: (r.low, r.high)),
                   _distinct([ThetaBound(f"Theorem 5 theta bound ({name})", tuple(float(c) for c in grid), tuple(v),
                                         THEOREM5_STYLES[k % 2], "#d95f02")
                              for k, (name, v) in enumerate(curves.items())], lambda b: b.theta))
