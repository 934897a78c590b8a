"""Sec. II-B and Lemma 1: the symbolic families re-derived numerically, the claims on the paper's graphs."""

from __future__ import annotations

import json
from fractions import Fraction

import numpy as np
import pytest

from paper_helpers import DRAWS, RNG_SEED, SHAPES, digraph, random_weights
from sim import Digraph
from theorems import get_claim, run_claim
from theorems.papers.mustafa_modares.laplacian import check_lemma1, check_spectrum, laplacian_spectrum_small, lemma1_small
from theorems.families import SymbolicResult
from verify import Status


@pytest.fixture(scope="module")
def spectrum() -> SymbolicResult:
    return laplacian_spectrum_small()


@pytest.fixture(scope="module")
def lemma1() -> SymbolicResult:
    return lemma1_small()


def test_the_family_proves_the_strict_disk_the_paper_states(spectrum: SymbolicResult) -> None:
    """The proved statement is the paper's 'inside' (|lambda - 1| < 1); the closed disk is only a named weaker part."""
    assert "strictly inside" in spectrum.statement and "|lambda - 1| < 1" in spectrum.statement
    assert spectrum.parts[0].statement.startswith("the weaker statement") and "<= 1" in spectrum.parts[0].statement


def test_without_the_strict_step_the_claim_is_not_called_proved(monkeypatch: pytest.MonkeyPatch) -> None:
    import theorems.papers.mustafa_modares.laplacian as lap

    monkeypatch.setattr(lap, "_disc_meets_circle_only_at_zero", lambda: False)
    weak = lap.laplacian_spectrum_small(2)
    assert weak.holds is None and weak.parts[0].holds is True
    assert "Only the weaker statement |lambda - 1| <= 1" in weak.detail


def test_spectrum_proved_and_confirmed_numerically(spectrum: SymbolicResult) -> None:
    assert spectrum.holds is True and spectrum.instances == 14 and spectrum.counterexample is None
    assert spectrum.parts[0].holds is True
    json.dumps(spectrum.to_dict(), allow_nan=False)
    rng = np.random.default_rng(RNG_SEED)
    for shape in SHAPES:
        for _ in range(DRAWS):
            lam = np.linalg.eigvals(digraph(shape, random_weights(rng, len(shape.edges))).normalized_laplacian())
            small = np.abs(lam) < 1e-12
            assert small.sum() == 1, (shape, lam)
            assert np.all(np.abs(lam[~small] - 1) < 1), (shape, lam)


def test_lemma1_proved_and_confirmed_numerically(lemma1: SymbolicResult) -> None:
    assert lemma1.holds is True and lemma1.instances == 14
    json.dumps(lemma1.to_dict(), allow_nan=False)
    rng = np.random.default_rng(RNG_SEED + 1)
    for shape in SHAPES:
        roots = set(shape.digraph().root_set.tolist())
        for _ in range(DRAWS):
            lhat = digraph(shape, random_weights(rng, len(shape.edges))).normalized_laplacian()
            _, s, vt = np.linalg.svd(lhat.T)
            r = vt[-1] / vt[-1].sum()
            assert s[-1] < 1e-12 * s[0]
            for i in range(shape.n):
                assert (r[i] > 1e-9) if i in roots else (abs(r[i]) < 1e-9), (shape, r)


def test_both_are_proved_on_the_papers_graph_and_agree_with_numpy() -> None:
    g = Digraph.named("example-1")
    assert check_spectrum(g).status is Status.PROVED
    lemma = check_lemma1(g)
    assert lemma.status is Status.PROVED
    lhat = g.normalized_laplacian(sparse=False)
    r = np.array([float(Fraction(x)) for x in lemma.evidence["r"]])
    assert np.allclose(r @ lhat, 0, atol=1e-12) and np.isclose(r.sum(), 1)
    assert lemma.evidence["roots"] == sorted(int(a) + 1 for a in g.root_set)


def test_the_claims_hold_without_a_search() -> None:
    for claim_id in ("laplacian-spectrum", "lemma-1"):
        v = run_claim(get_claim(claim_id), examples=0)
        assert v.status is Status.HOLDS and all(p["status"] == "proved" for p in v.evidence["paper_instances"])
        assert [f["status"] for f in v.evidence["families"]] == ["proved"]


def test_lemma_1_paper_graphs_have_complete_left_null_vector_certificates() -> None:
    v = run_claim(get_claim("lemma-1"), examples=0)
    assert len(v.certificates) == len(v.evidence["paper_instances"])
    for doc in v.certificates:
        assert doc["statement"]["kind"] == "left-null-vector" and doc["verdict"] == "proved"
        (step,) = [s for s in doc["steps"] if s["step"] == "left-null-vector"]
        assert sum(Fraction(x) for x in step["r"]) == 1 and step["positive"]
        assert doc["derived_by"] == {}  # the edges are written in the case: the checker compares them
