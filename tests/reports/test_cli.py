"""The command line: simulate's outputs and the one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from reports.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _png_is_a_real_figure(path: Path) -> None:
    import matplotlib.image

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    pixels = matplotlib.image.imread(path)[..., :3]
    assert pixels.shape[0] > 300 and pixels.shape[1] > 300
    assert pixels.std() > 0.05  # not blank
    colours = np.unique((pixels.reshape(-1, 3) * 255).astype(np.uint8), axis=0)
    assert len(colours) > 50  # lines of several colours, not a flat image


def test_simulate_plot_writes_a_readable_figure(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out.png"
    assert main(["simulate", str(EXAMPLES / "auv-attack-3.toml"), "--plot", str(out)]) == 0
    _png_is_a_real_figure(out)
    summary = capsys.readouterr().out
    assert "5 agents" in summary and "from step 61: sin actuator attack on agent 3" in summary
    assert not list(tmp_path.glob(".*.tmp"))


def test_simulate_json_prints_every_trajectory(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", str(EXAMPLES / "oscillator-attack-3-compensated.toml"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["k"] == list(range(151))
    for key in ("x", "xhat", "d", "eps", "Gamma"):
        assert len(doc[key]) == 151, key
    assert np.array(doc["x"]).shape == (151, 5, 2)
    assert np.array(doc["d"]).shape == (151, 5, 1)
    assert any(e["label"].startswith("sin actuator attack on agent 3") for e in doc["events"])


def test_json_of_a_diverging_run_is_valid(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = tmp_path / "blowup.toml"
    case.write_text('[agents]\nA = [[1e200]]\nB = [[1]]\n[graph]\nname = "path:2"\n[gain]\nK = [[0]]\nc = 1\n[run]\nsteps = 5\n')
    assert main(["simulate", str(case), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["x"][-1][0][0] is None


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("[agents\n", "is not valid TOML"),
        ('[agents]\nA = [[1, 2]]\nB = [[1]]\n[graph]\nname = "path:2"\n[gain]\nK = [[1]]\nc = 1\n', "agents.A: has shape 1 x 2"),
        ('[agents]\nmodel = "oscillator"\n[graph]\nedges = [[1, 2], [3, 4]]\n[gain]\nK = [[1, 0]]\nc = 1\n', "graph: expected a digraph with a spanning tree"),
        ('[agents]\nmodel = "oscillator"\n[graph]\nadjacency = [[0, -1], [1, 0]]\n[gain]\nK = [[1, 0]]\nc = 1\n', "graph.adjacency[1][2]: expected a non-negative weight"),
        ('[agents]\nmodel = "oscillator"\n[graph]\nname = "path:2"\n[gain]\nK = [[nan, 0]]\nc = 1\n', "gain.K[1][1]: expected a finite real number; found NaN"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_no_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, expected: str
) -> None:
    case = tmp_path / "bad.toml"
    case.write_text(text)
    out = tmp_path / "out.png"
    assert main(["simulate", str(case), "--plot", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("dmas-verify: error: ")
    assert expected in err
    assert not out.exists()


@pytest.mark.parametrize(
    "argv",
    [["frobnicate"], ["simulate"], ["simulate", "x.toml", "--plot", "/no/such/folder/out.png"]],
)
def test_usage_errors_are_one_line(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("dmas-verify: error: ")


def test_installed_entry_point_prints_no_traceback(tmp_path: Path) -> None:
    case = tmp_path / "bad.toml"
    case.write_text('[agents]\nmodel = "oscillator"\n[graph]\nname = "path:2"\n[gain]\nK = [[1, 0]]\nc = -1\n')
    proc = subprocess.run(
        [sys.executable, "-m", "reports.cli", "simulate", str(case)], capture_output=True, text=True, check=False
    )
    assert proc.returncode == 2
    assert proc.stderr == "dmas-verify: error: gain.c: expected a positive coupling gain; found -1.0\n"


def test_certify_writes_markdown_with_region_figure(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cert.md"
    assert main(["certify", str(EXAMPLES / "oscillator-attack-3-compensated.toml"), "--out", str(out)]) == 0
    text = out.read_text()
    for check in ("dare", "consensus", "sync-region", "compensator", "theorem-5-conditions", "hinf"):
        assert f"## `{check}`:" in text
    assert "![synchronization region](cert-region.png)" in text
    assert "<verify." not in text and "Fraction(" not in text  # no raw Python reprs
    _png_is_a_real_figure(tmp_path / "cert-region.png")
    assert "certificate written to" in capsys.readouterr().out


def test_certify_json_names_each_check_and_refutes_a_bad_c(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    design = tmp_path / "bad-c.toml"
    design.write_text(
        '[agents]\nmodel = "oscillator"\n[graph]\nedges = [[2, 1], [2, 3], [3, 4], [4, 5]]\n'
        '[gain]\nQ = "identity"\nR = "identity"\nc = 7.0\n'
    )
    assert main(["certify", str(design), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["design"]["gain"]["c"] == 7.0
    checks = {c["check"]: c for c in doc["checks"]}
    assert list(checks) == ["dare", "consensus", "sync-region", "hinf"]
    assert checks["consensus"]["status"] == "refuted"
    assert "lambda = 0.5" in checks["consensus"]["summary"]


def test_report_rejects_bad_options(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["report", "--examples", "-1", "--out", str(tmp_path / "r")]) == 2
    afile = tmp_path / "file"
    afile.write_text("x")
    assert main(["report", "--out", str(afile)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 2 and "--examples" in err and "--out" in err
    assert not (tmp_path / "r").exists()


CANCELLING = """[agents]
A = [[1.0]]
B = [[1.0, 1.0]]
[graph]
edges = [[1, 2], [2, 1]]
[gain]
K = [[0.25], [0.25]]
c = 1.0
[[attack]]
agent = 1
signal = "const"
vector = [1.0, -1.0]
"""


def test_check_case_names_the_failing_hypothesis(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "cancelling.toml"
    path.write_text(CANCELLING)  # B u^a = 0: agent 1 is not compromised (Def. 2)
    assert main(["check", "theorem-3.1", "--case", str(path), "--json"]) == 0
    v = json.loads(capsys.readouterr().out)["claims"][0]
    assert v["status"] == "vacuous" and "compromised" in v["summary"]
    assert v["evidence"]["hypotheses"][0]["holds"] is False  # the first: every named agent compromised
    assert all(h["holds"] is None for h in v["evidence"]["hypotheses"][1:])  # not evaluated after a failure


def test_check_case_bad_input_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(CANCELLING.replace("B = [[1.0, 1.0]]", "B = [[1.0, 1.0], [2.0, 2.0]]"))
    assert main(["check", "theorem-3.1", "--case", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dmas-verify: error: agents.B")
    assert main(["check", "theorem-3.1", "--case", str(bad), "--save"]) == 2


def test_save_keeps_one_search_counterexample_per_new_kind(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from types import SimpleNamespace

    from reports.cli import _save_counterexamples
    from theorems import corpus

    monkeypatch.setattr(corpus, "CORPUS_DIR", tmp_path)
    found = [{"source": "paper: Example 1", "kind": "unbounded", "summary": "s", "case": {"n": 1}},
             {"source": "search (seed 0)", "kind": "unbounded", "summary": "s", "case": {"n": 2}},
             {"source": "search (seed 0)", "kind": "not-small", "summary": "s", "case": {"n": 3}},
             {"source": "search (seed 0)", "kind": "not-small", "summary": "s", "case": {"n": 4}}]
    verdict = SimpleNamespace(id="theorem-5", evidence={"counterexamples": found})
    saved = _save_counterexamples([verdict])
    assert [corpus.entries("theorem-5")[0].case] == [{"n": 3}] and len(saved) == 1
    assert _save_counterexamples([verdict]) == []  # stored already
