"""theorems/papers/mustafa_modares/ranges.py: the ranges of Theorems 1 and 5 the figures draw.

Theorem 1's admissible c ends where ``rho(A - c lambda BK)`` reaches 1, Theorem 5's c range
starts at ``2 / lambda_m`` of the graph's eigenvalues, and its theta bounds are Theorem 5's
formula; the words and the JSON say the same; a design Theorem 5 is not about gets a note.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np
import pytest

from sim import Case
from theorems import get_paper
from theorems.papers.mustafa_modares.ranges import RANGE_CURVE_POINTS, stated_ranges
from verify.region import spectral_radius_grid
from verify.spectrum import nonzero_eigenvalues

WINDOW = (Fraction(1, 2), Fraction(9, 2))


def _case(**gain: Any) -> Case:
    spec: dict[str, Any] = {"agents": {"model": "oscillator"}, "graph": {"name": "path:4"},
                            "gain": {"Q": "identity", "R": "identity", "c": 1.0, **gain}, "compensator": {"theta": 0.3}}
    return Case.from_dict(spec)


def test_theorem_1_ends_where_a_mode_reaches_the_circle_and_theorem_5_is_its_formula() -> None:
    case = _case()
    out = stated_ranges(case, WINDOW)
    assert get_paper("mustafa-modares").stated_ranges(case, WINDOW) == out  # the hook is this function
    A, BK = case.model.A, case.design.BK
    lams = nonzero_eigenvalues(case.graph)
    (low, high), = out.record["theorem_1_admissible_c"]
    assert low == 0.0 and out.c_ranges[0].label.startswith("Theorem 1 (certified)")
    rho = spectral_radius_grid(A, BK, np.array([high * lams, (1 - 1e-6) * high * lams]))
    assert abs(rho[0].max() - 1) < 1e-6 and rho[1].max() < 1
    lambda_m = float(np.min(lams.real))  # reading "min-real-part" of lambda_m
    t5 = next(r for r in out.record["theorem_5_c"] if "min-real-part" in r["reading"])
    assert t5["low"] == pytest.approx(2 / lambda_m, rel=1e-12)
    bounds = {b.label: b for b in out.theta_bounds}
    kron_all = next(b for name, b in bounds.items() if "kron-all" in name)
    assert np.allclose(kron_all.theta, 1 / np.sqrt(2), rtol=1e-12)
    kron = next(b for name, b in bounds.items() if "min-real-part; kron-nonzero" in name)
    c = np.array(kron.c)
    term = 1 / np.array(kron.theta) ** 2 - 2  # theta = 1/sqrt(2 + c lambda_m lambda_min(...)): linear in c
    assert len(c) == RANGE_CURVE_POINTS and c[0] == 0.5 and c[-1] == 4.5
    assert np.allclose(term / c, term[0] / c[0], rtol=1e-9) and term[0] > 0
    assert [b["reading"] for b in out.record["theorem_5_theta_bound"]] == list(bounds)
    cells = dict(out.cells)
    assert list(cells) == ["Theorem 1: admissible c", "Theorem 5: c", "Theorem 5: theta bound over the c axis"]
    assert cells["Theorem 1: admissible c"] == f"({low:.4g}, {high:.4g})" and out.note == ""


def test_a_single_c_gives_the_bound_at_that_c_and_a_given_k_a_note() -> None:
    out = stated_ranges(_case(), (Fraction(1), Fraction(1)))
    assert all(b.c == (1.0,) for b in out.theta_bounds)
    given = Case.from_dict({"agents": {"model": "single-integrator"}, "graph": {"name": "path:3"},
                            "gain": {"K": [[1]], "c": 1}, "compensator": {"theta": 0.5}})
    out = stated_ranges(given, WINDOW)
    assert out.theta_bounds == () and "this design gives K directly" in out.note
    assert dict(out.cells)["Theorem 5: c"] == out.note and out.record["theorem_5_c"] == []
