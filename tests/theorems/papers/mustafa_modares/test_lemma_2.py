"""Lemma 2: the counterexamples, exact and symbolic, re-checked with numpy."""

from __future__ import annotations

import json
from fractions import Fraction

import numpy as np
import pytest

from paper_helpers import case_lhat, digraph
from sim import Digraph
from theorems import get_claim, run_claim
from theorems.papers.mustafa_modares.lemma_2 import check_lemma2, lemma2_small
from theorems.families import SymbolicResult
from verify.symbolic import GraphShape
from verify import Status


@pytest.fixture(scope="module")
def lemma2() -> SymbolicResult:
    return lemma2_small()


def test_lemma_2_counterexample_is_minimal_and_re_verifies() -> None:
    v = run_claim(get_claim("lemma-2"), examples=20, rng_seed=0)
    assert v.status is Status.REFUTED
    g = Digraph.from_edges(v.counterexample["graph"]["edges"], n_agents=v.counterexample["graph"]["agents"])
    assert g.n == 2
    L = g.normalized_laplacian(sparse=False)
    M = L.T @ L - 2 * L
    x = np.linalg.eigh((M + M.T) / 2)[1][:, -1]
    assert x @ M @ x > 0.1  # an explicit vector with x^T M x > 0
    assert check_lemma2(Digraph.named("example-1")).status is Status.REFUTED  # also on the paper's own graph


def test_lemma2_counterexample_rechecked(lemma2: SymbolicResult) -> None:
    assert lemma2.holds is False
    json.dumps(lemma2.to_dict(), allow_nan=False)
    cx = lemma2.counterexample
    lhat = case_lhat(cx["graph"])
    M = lhat.T @ lhat - 2 * lhat
    x = np.array([float(Fraction(v)) for v in cx["x"]])
    assert x @ M @ x > 1e-3
    assert np.isclose(x @ M @ x, float(Fraction(cx["xT_M_x"])), rtol=1e-12)
    assert np.linalg.eigvalsh((M + M.T) / 2).max() > 1e-3


def test_lemma2_holds_exactly_when_doubly_stochastic() -> None:
    """The detail's characterization: a balanced 3-cycle passes, unbalancing one weight fails."""
    cycle = GraphShape(3, ((0, 1), (1, 2), (2, 0)))
    for weights, negative in (([1.0, 1.0, 1.0], True), ([1.0, 2.0, 1.0], False)):
        lhat = digraph(cycle, np.array(weights)).normalized_laplacian()
        S = lhat.T @ lhat - lhat - lhat.T
        assert bool(np.linalg.eigvalsh(S).max() <= 1e-12) is negative


def test_lemma2_eigenvalue_step_counterexample(lemma2: SymbolicResult) -> None:
    step = lemma2.parts[0]
    assert step.holds is False
    lhat = case_lhat(step.counterexample["graph"])
    lam = np.linalg.eigvals(lhat)
    mu = np.linalg.eigvals(lhat.T @ lhat - 2 * lhat)
    assert not np.allclose(np.sort_complex(mu), np.sort_complex(lam**2 - 2 * lam), atol=1e-6)
    assert not np.isclose(mu.sum().real, float(Fraction(step.counterexample["claimed_trace"])))


def test_the_spectral_reading_prints_an_exact_zero_not_a_rounding_error() -> None:
    """Lhat 1 = 0 makes 0 an eigenvalue of Lhat^T Lhat - 2 Lhat exactly: the summary says 'exactly 0' (no 1e-16),
    and the other real parts are enclosed below 0."""
    from theorems.papers.mustafa_modares.fixtures import paper_graphs
    from theorems.papers.mustafa_modares.lemma_2 import check_lemma2

    for _, g in paper_graphs():
        out = check_lemma2(g)
        assert "e-1" not in out.summary and "the largest exactly 0" in out.summary
        spectrum = out.evidence["spectrum"]
        assert spectrum["zero_eigenvalue_multiplicity"] == 1 and spectrum["max_real_part"] == "0"
        assert spectrum["max_real_part_of_nonzero_eigenvalues_upper"] < 0


def test_lemma_2_refutation_certificates_carry_an_exact_witness_and_a_proof_rests_on_the_engine() -> None:
    from theorems.papers.mustafa_modares.lemma_2 import lemma2_certificate

    v = run_claim(get_claim("lemma-2"), examples=0)
    refuted = [d for d in v.certificates if d["verdict"] == "refuted"]
    assert refuted and all(d["rests_on_engine"] == [] for d in refuted)
    for doc in refuted:
        (step,) = [s for s in doc["steps"] if s["step"] == "witness"]
        x = np.array([float(Fraction(c)) for c in step["x"]])
        g = Digraph.from_edges([e[:2] + [float(Fraction(e[2]))] for e in doc["values"]["edges"]],
                               n_agents=doc["values"]["agents"])
        L = g.normalized_laplacian(sparse=False)
        assert Fraction(step["value"]) > 0 and np.isclose(x @ (L.T @ L - 2 * L) @ x, float(Fraction(step["value"])))
    balanced = Digraph.from_edges([[1, 2], [2, 1]], n_agents=2)  # a doubly stochastic I - Lhat: the form is <= 0
    outcome = check_lemma2(balanced)
    assert outcome.status is Status.PROVED
    w = lemma2_certificate(balanced, outcome)
    assert w.steps == () and w.rests_on_engine and w.reading is not None
