"""examples/claims/classic_consensus.py end to end: claims, check, check --case (digraphs without a spanning
tree included), report with figures of its own dynamics."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from reports.cli import main
from sim import read_spec

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "claims" / "classic_consensus.py"
TWO_GROUPS = EXAMPLE.parent / "two-groups.toml"
IDS = ["consensus-if", "consensus-only-if", "average-if", "average-only-if"]


def _module():
    name = "classic_consensus_under_test"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, EXAMPLE)
        sys.modules[name] = module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    return sys.modules[name]


def _json(capsys: pytest.CaptureFixture[str], argv: list[str], code: int = 0) -> dict:
    assert main(argv) == code, capsys.readouterr().err
    return json.loads(capsys.readouterr().out)


def test_the_four_halves_are_listed_and_each_holds(capsys: pytest.CaptureFixture[str]) -> None:
    listed = _json(capsys, ["claims", "--paper", str(EXAMPLE), "--json"])
    assert listed["paper"] == "classic-consensus" and [c["id"] for c in listed["claims"]] == IDS
    verdicts = _json(capsys, ["check", *IDS, "--paper", str(EXAMPLE), "--examples", "60", "--json"])["claims"]
    assert [v["status"] for v in verdicts] == ["holds"] * 4  # the theorem as stated: no counterexample
    for v in verdicts:
        assert [p["status"] for p in v["evidence"]["paper_instances"]] == ["proved", "proved"], v["claim"]
        assert v["evidence"]["search"]["tried"] > v["evidence"]["search"]["hypotheses_failed"], v["claim"]


def test_the_only_if_halves_are_decided_on_digraphs_without_a_spanning_tree(capsys: pytest.CaptureFixture[str]) -> None:
    only_if = _json(capsys, ["check", "consensus-only-if", "average-only-if", "--paper", str(EXAMPLE), "--case",
                             str(TWO_GROUPS), "--json"])["claims"]
    assert [v["status"] for v in only_if] == ["proved", "proved"]
    assert only_if[0]["evidence"]["conclusion"]["x0"] == ["1", "1", "0", "0"]  # a fixed disagreement, exact
    ifs = _json(capsys, ["check", "consensus-if", "--paper", str(EXAMPLE), "--case", str(TWO_GROUPS), "--json"])["claims"]
    assert ifs[0]["status"] == "vacuous"  # outside its hypothesis: the digraph has no spanning tree
    # the default paper's schema (Assumption 1) still rejects the same file, in one line
    assert main(["check", "theorem-4", "--case", str(TWO_GROUPS)]) == 2
    assert "graph: expected a digraph with a spanning tree" in capsys.readouterr().err


def test_unbalanced_with_a_spanning_tree_misses_the_average_from_a_unit_start(tmp_path: Path,
                                                                              capsys: pytest.CaptureFixture[str]) -> None:
    case = tmp_path / "path.toml"
    case.write_text('[agents]\nmodel = "single-integrator"\n[graph]\nedges = [[1, 2], [2, 3]]\n[gain]\nK = [[1]]\nc = 0.5\n')
    v = _json(capsys, ["check", "average-only-if", "average-if", "--paper", str(EXAMPLE), "--case", str(case),
                       "--json"])["claims"]
    assert v[0]["status"] == "proved" and v[0]["evidence"]["conclusion"]["w"] == ["1", "0", "0"]  # agent 1 leads
    assert v[1]["status"] == "vacuous"


def test_the_figure_simulates_this_protocol_and_shows_the_disagreement() -> None:
    mod = _module()
    spec = read_spec(TWO_GROUPS)
    mod.PAPER.validate(spec, str(TWO_GROUPS))  # the paper's schema admits it
    net = mod.Network.parse(spec)
    claim = mod.PAPER.claims()["average-only-if"]
    figure = claim.figure(net)
    (panel,) = figure.panels
    finals = [s.y[-1] for s in panel.series]
    assert finals == [1.0, 1.0, 0.0, 0.0]  # x(k) = x(0): the two groups never agree
    assert panel.reference is not None and panel.reference.y == 0.5  # the average line


VARIANT = '''
import dataclasses, importlib.util, sys
spec = importlib.util.spec_from_file_location("classic_consensus_for_the_variant", {example!r})
mod = importlib.util.module_from_spec(spec)
sys.modules[spec.name] = mod
spec.loader.exec_module(mod)
from theorems.api import Hypothesis
ANY_STEP = Hypothesis("0 < eps <= 1 (the bound eps < 1/Delta dropped)", lambda net: 0 < net.eps <= 1)
CLAIM = dataclasses.replace(mod.CLAIMS[0], id="consensus-if-any-step", hypotheses=(mod.INTEGRATORS, ANY_STEP, mod.TREE))
PAPER = dataclasses.replace(mod.PAPER, id="classic-consensus-variant", catalogue=(CLAIM.id,), claims=lambda: {{CLAIM.id: CLAIM}})
'''


def test_the_report_draws_each_counterexample_from_its_own_dynamics(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """The example's report (no counterexample: no counterexample figure), then a variant without the step bound,
    refuted, whose counterexample figure is this protocol diverging, not the suite's simulator."""
    out = tmp_path / "report"
    assert main(["report", "--paper", str(EXAMPLE), "--out", str(out), "--examples", "20", "--quiet"]) == 0
    assert [c["status"] for c in json.loads((out / "verdicts.json").read_text())["claims"]] == ["holds"] * 4
    assert not list((out / "figures").glob("counterexample-*.png"))
    variant = tmp_path / "variant.py"
    variant.write_text(VARIANT.format(example=str(EXAMPLE)))
    out = tmp_path / "variant-report"
    assert main(["report", "--paper", str(variant), "--out", str(out), "--examples", "60", "--quiet"]) == 0
    (verdict,) = json.loads((out / "verdicts.json").read_text())["claims"]
    assert verdict["status"] == "refuted"
    png = out / "figures" / "counterexample-consensus-if-any-step.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "![counterexample of consensus-if-any-step](figures/" in (out / "paper-verification.md").read_text()
    mod = _module()
    net = mod.Network.parse(verdict["counterexample"])
    (panel,) = mod.trajectories(mod.check_consensus_if, False, net).panels
    assert max(abs(s.y[-1]) for s in panel.series) > 10 * max(abs(s.y[0]) for s in panel.series)  # it diverges
    assert np.isfinite([s.y[-1] for s in panel.series]).all()
    capsys.readouterr()
