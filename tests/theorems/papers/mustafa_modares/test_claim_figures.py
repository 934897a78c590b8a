"""The figures of this paper's counterexamples: each says what its claim is about (on the committed ones)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from theorems import get_claim
from theorems.corpus import canonical
from theorems.plots import Figure, Scale

COMMITTED = Path(__file__).resolve().parents[4] / "reports" / "paper" / "verdicts.json"
DRAWN = ("theorem-2.2", "lemma-2", "theorem-5", "step-eq-d8", "step-binomial", "step-sum-bound", "step-q2-positive",
         "step-lyapunov-d16", "remark-3")


def _figure(claim_id: str) -> Figure:
    doc = json.loads(COMMITTED.read_text())
    (case,) = [v["counterexample"] for v in doc["claims"] if v["claim"] == claim_id]
    claim = get_claim(claim_id)
    figure = claim.figure(claim.prepare(canonical(case)))
    assert figure is not None and figure.panels
    for panel in figure.panels:
        assert panel.title and panel.series
        for s in panel.series:
            assert s.title and np.isfinite(s.y).all(), (claim_id, panel.title, s.title)
    return figure


def _y(figure: Figure, panel: int, series: int = 0) -> np.ndarray:
    return np.array(figure.panels[panel].series[series].y)


@pytest.mark.parametrize("claim_id", DRAWN)
def test_each_figure_is_finite_titled_plot_data(claim_id: str) -> None:
    assert _figure(claim_id).title.startswith(claim_id)


def test_the_claims_without_a_figure_of_their_own_keep_the_engines() -> None:
    from theorems import executable_claims

    own = {i for i, c in executable_claims().items() if c.figure is not None}
    assert own == set(DRAWN)


def test_theorem_5_shows_x_minus_xhat_at_the_cases_theta_and_growing_at_the_witness() -> None:
    fig = _figure("theorem-5")
    assert [p.scale for p in fig.panels] == [Scale.LOG, Scale.LOG]
    assert "theta = 1/20" in fig.panels[0].title and "theta = 3/10" in fig.panels[1].title
    bounded, growing = _y(fig, 0, 1), _y(fig, 1, 1)  # the intact agent 2
    assert growing[-1] > 1e3 * bounded[-1] and growing[-1] > growing[60] > growing[20]


def test_theorem_2_2_draws_the_attack_free_run_beside_the_attacked_one() -> None:
    fig = _figure("theorem-2.2")
    assert [p.title.split(":")[0] for p in fig.panels[:2]] == ["attack-free run", "attacked run"]
    assert all(not _y(fig, 2, i).any() for i in range(5))  # the kernel attack moves no agent: no deviation


def test_remark_3_draws_deviation_against_graph_distance() -> None:
    fig = _figure("remark-3")
    steady = fig.panels[0]
    assert steady.x_label == "graph distance from the attacked agent" and all(s.points for s in steady.series)
    (near, far) = sorted(steady.series, key=lambda s: s.x[0])
    assert (near.x[0], far.x[0]) == (1.0, 2.0) and far.y[0] > near.y[0]  # the farther agent deviates more


def test_the_matrix_claims_draw_their_matrix_quantity() -> None:
    binomial = _y(_figure("step-binomial"), 0)
    assert binomial[:2].max() < 1e-12 < binomial[2]  # eq. (16) right for k <= 1, wrong from k = 2
    bound = _figure("step-sum-bound").panels[0]
    assert bound.series[0].y[-1] > bound.series[1].y[-1]  # the sum outgrows the bound of (15b)
    d8 = _figure("step-eq-d8").panels[0]
    assert d8.series[1].y[-1] < 1e-9 and d8.series[0].y[-1] == pytest.approx(d8.reference.y)  # off by 2 Q1
    lemma2 = _figure("lemma-2")
    assert _y(lemma2, 0).max() > 0 == lemma2.panels[0].reference.y  # a positive eigenvalue: not <= 0
    q2 = _figure("step-q2-positive")
    assert _y(q2, 0).min() <= 1e-12 and np.abs(_y(q2, 1)).max() < 1e-12  # not positive definite: Q2 1 = 0
    d16 = _figure("step-lyapunov-d16")
    assert np.abs(_y(d16, 0, 0)).max() < 1e-9 < _y(d16, 0, 1).min()  # V = 0 on a nonzero state
    assert (np.diff(_y(d16, 1)) > 0).any()  # and it rises from a generic start
