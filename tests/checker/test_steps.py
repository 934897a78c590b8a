"""checker.steps: each step recomputed and compared; the verdicts agree with numpy's eigenvalues on
designs built by the tests' own code (tests/checker/independent.py), far from the unit circle."""

from __future__ import annotations

import copy
import re
from decimal import Decimal
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import checker
import independent as ind
from checker.steps import MAX_DIMENSION

models = st.sampled_from([ind.SI, ind.OSCILLATOR, ind.DOUBLE])
decimals = st.decimals(min_value=Decimal("-3"), max_value=Decimal("3"), places=2).map(lambda d: str(d.normalize()))


@st.composite
def spanning_tree_graphs(draw: st.DrawFn) -> tuple[int, list[tuple[int, int, str]]]:
    """A random tree from agent 1 (each agent receives from an earlier one) plus random extra edges."""
    n = draw(st.integers(2, 4))
    weight = st.sampled_from(["1", "0.5", "2", "0.25"])
    edges = {(draw(st.integers(1, i - 1)), i): draw(weight) for i in range(2, n + 1)}
    for j, i in draw(st.lists(st.tuples(st.integers(1, n), st.integers(1, n)), max_size=3)):
        if i != j:
            edges.setdefault((j, i), draw(weight))
    return n, [(j, i, w) for (j, i), w in edges.items()]


@given(models, st.data(), spanning_tree_graphs(), st.sampled_from(["0.25", "0.65", "1", "1.5"]))
def test_the_verdict_is_numpys_on_designs_far_from_the_circle(model: Any, data: st.DataObject,
                                                              graph: tuple[int, list[Any]], c: str) -> None:
    n, edges = graph
    K = (" ".join(data.draw(decimals) for _ in model[0]),)
    doc = ind.consensus(model, K, c, n, edges)
    A, BK = ind.parse(model[0]), ind.mul(ind.parse(model[1]), ind.parse(K))
    rho = ind.spectral_radius(ind.disagreement(A, BK, ind.q(c), ind.deflate(ind.lhat(n, edges))))
    assume(abs(rho - 1) > 1e-3)
    result = checker.check(doc)
    assert result.ok and result.verdict == ("proved" if rho < 1 else "refuted"), result.line("design")
    flipped = checker.check({**doc, "verdict": "refuted" if rho < 1 else "proved"})
    assert (flipped.ok, flipped.failed_step, flipped.failed_kind) == (False, 4, "schur-cohn")


def _step(doc: dict[str, Any], index: int, **changes: Any) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    out["steps"][index].update(changes)
    return out


CONSENSUS = ind.consensus(ind.OSCILLATOR, ("0.2 0.5",), "0.65", 3, ind.BIPATH3)


@pytest.mark.parametrize(("doc", "step", "kind", "message"), [
    (_step(CONSENSUS, 0, Lhat=[["1"]]), 1, "laplacian", "Lhat: expected a 3 x 3 matrix"),
    (_step(CONSENSUS, 0, extra=1), 1, "laplacian", "unknown key 'extra'"),
    (_step(CONSENSUS, 1, Ltilde=[["0", "0"], ["0", "0"]]), 2, "deflation", r"Ltilde\[1\]\[1\]: expected"),
    (_step(CONSENSUS, 2, of="A - c L BK"), 3, "charpoly", "of: expected 'I \\(x\\) A - c Ltilde \\(x\\) BK'"),
    (_step(CONSENSUS, 2, coefficients=["1"]), 3, "charpoly", "coefficients: expected 5 exact numbers"),
    (_step(CONSENSUS, 3, schur=False), 4, "schur-cohn", "schur: expected true"),
    (_step(CONSENSUS, 3, schur="true"), 4, "schur-cohn", "schur: expected true"),
    (_step(CONSENSUS, 3, reflection=["0"] * 4), 4, "schur-cohn", r"reflection\[1\]: expected"),
])
def test_a_step_that_differs_is_rejected_there_with_why(doc: dict[str, Any], step: int, kind: str, message: str) -> None:
    result = checker.check(doc)
    assert (result.ok, result.failed_step, result.failed_kind) == (False, step, kind)
    assert re.search(message, result.reason), result.reason


def test_a_disagreement_matrix_beyond_the_limit_is_not_built() -> None:
    n = MAX_DIMENSION // 2 + 2  # (N - 1) n > MAX_DIMENSION for the oscillator
    doc = ind.consensus(ind.SI, ("0.5",), "1", n, [(i, i + 1, "1") for i in range(1, n)])
    doc = {**doc, "values": {**doc["values"], "A": ind.mtxt(ind.parse(ind.OSCILLATOR[0])),
                             "BK": [["0", "0"], ["1/5", "1/2"]]}, "case": None}
    result = checker.check(doc)
    assert (result.failed_step, result.failed_kind) == (2, "deflation") and "whole-matrix limit of 60" in result.reason


def test_the_left_null_vector_step() -> None:
    doc = ind.left_null(4, ind.EXAMPLE1)
    assert checker.check(doc).ok
    assert doc["steps"][1]["positive"] == [1, 2] and doc["steps"][1]["zero"] == [3, 4]
    assert doc["steps"][1]["r"] == ["1/2", "1/2", "0", "0"]
    for changes, message in [({"r": ["1", "0", "0", "0"]}, r"\(r\^T Lhat\)\[1\] = 1/2; expected 0"),
                             ({"r": ["1", "1", "0", "0"]}, "sum r = 2; expected 1"),
                             ({"positive": [1]}, r"positive: expected \[1, 2\] \(the root set"),
                             ({"zero": [True, 4]}, r"zero: expected an integer >= 1; found True"),
                             ({"zero": [4]}, r"zero: expected \[3, 4\]")]:
        result = checker.check(_step(doc, 1, **changes))
        assert (result.failed_step, result.failed_kind) == (2, "left-null-vector") and \
            re.search(message, result.reason), result.reason
    positive = ind.left_null(4, ind.EXAMPLE1, roots=False)  # r has zeros: refuted, r being the only one
    assert positive["verdict"] == "refuted" and checker.check(positive).ok
    assert not checker.check({**positive, "verdict": "proved"}).ok


def test_the_witness_and_psd_steps() -> None:
    refuted, proved = ind.quadratic(3, ind.PATH3), ind.quadratic(4, ind.CYCLE4)
    assert (refuted["verdict"], proved["verdict"]) == ("refuted", "proved")
    assert checker.check(refuted).ok and checker.check(proved).ok
    x = [ind.q(v) for v in refuted["steps"][1]["x"]]
    result = checker.check(_step(refuted, 1, value=str(ind.quad(x, ind.lemma2(ind.lhat(3, ind.PATH3))) + 1)))
    assert result.failed_kind == "witness" and "value: expected x^T M x" in result.reason
    zero = checker.check(_step(refuted, 1, x=["0", "0", "0"], value="0"))
    assert "expected > 0 for a witness" in zero.reason
    assert "a 'psd' step" in checker.check({**refuted, "verdict": "proved"}).reason
    ldl = proved["steps"][1]["ldl"]
    upper = copy.deepcopy(ldl)
    upper["L"][0][1] = "1"
    negative = {"L": ldl["L"], "D": ["-1", *ldl["D"][1:]]}
    for bad, message in [(upper, "unit lower triangular"), (negative, "entries >= 0"),
                         ({"L": ldl["L"], "D": ["7", *ldl["D"][1:]]}, "differs from"), ({"L": ldl["L"]}, "keys L and D")]:
        assert message in checker.check(_step(proved, 1, ldl=bad)).reason
    eigenvalues = np.linalg.eigvalsh(-ind.floats(ind.lemma2(ind.lhat(4, ind.CYCLE4))) - ind.floats(ind.lemma2(ind.lhat(4, ind.CYCLE4))).T)
    assert eigenvalues.min() > -1e-9  # the proved one is: the oracle's float view agrees


def test_one_agent_has_no_disagreement() -> None:
    doc = {**ind.consensus(ind.SI, ("0.5",), "1", 1, []), "case": None}
    assert doc["steps"][1]["Ltilde"] == [] and checker.check(doc).ok
    wrong = _step(doc, 1, Ltilde=[["0"]])
    assert "Ltilde: expected [] (0 x 0)" in checker.check(wrong).reason
