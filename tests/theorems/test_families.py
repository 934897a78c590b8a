"""The symbolic families' claim-facing part (theorems.families): results, the search's weight grid, evidence text."""

from __future__ import annotations

import dataclasses
import json
from fractions import Fraction

import pytest
import sympy as sp

from theorems.families import SymbolicResult, matrix_text, spanning_tree_family, weight_grid
from verify.symbolic import spanning_tree_shapes


def test_weight_grid_tries_all_ones_first() -> None:
    grid = list(weight_grid(2))
    assert grid[0] == (1, 1) and len(grid) == 9 and len(set(grid)) == 9


def test_results_are_frozen_and_serialize() -> None:
    part = SymbolicResult("a step", None, "a family", 1, None, "undecided")
    r = SymbolicResult("a statement", False, "a family", 2, {"graph": {"edges": [[1, 2, Fraction(1, 2)]], "agents": 2}},
                       "refuted", parts=(part,))
    assert dataclasses.is_dataclass(r)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.holds = None  # type: ignore[misc]
    doc = r.to_dict()
    json.dumps(doc, allow_nan=False)
    assert doc["counterexample"]["graph"]["edges"] == [[1, 2, "1/2"]] and doc["parts"][0]["holds"] is None


def test_matrix_text_and_family_words() -> None:
    assert matrix_text(sp.Matrix([[sp.Rational(2, 3), 0]])) == [["2/3", "0"]]
    assert spanning_tree_family(3, spanning_tree_shapes(3)).startswith("all 14 digraphs on 2..3 nodes with a spanning tree")
