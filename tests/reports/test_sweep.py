"""reports/sweep.py: a sweep end to end through the CLI, and its output.

- a small certify sweep: one row per point, in grid order; each point's case is the validated
  base + axis values; the statuses of ``points.csv`` are those of the verdicts in
  ``points.json``; the figures are real PNGs; the same sweep on two workers writes the same
  ``points.csv`` and ``points.json`` byte for byte;
- the paper's hooks: the default paper's design check and stated ranges are in the output,
  and ``--paper`` puts another paper's (its check between compensator and hinf, its ranges'
  record in ``points.json`` and its columns in ``summary.md``), or none;
- simulate mode records a summary per point.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from reports.cli import main
from sim import Case
from sweep_helpers import SWEEP, run_sweep_cli

def _rows(out: Path) -> list[dict[str, str]]:
    with (out / "points.csv").open() as handle:
        return list(csv.DictReader(handle))


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The sweep SWEEP on one worker and on two."""
    folder = tmp_path_factory.mktemp("sweep")
    (folder / "s.toml").write_text(SWEEP.replace("graphs = [\"path:4\", \"cycle:4\"]", "graphs = [\"path:4\"]"))
    outs = []
    for workers in ("1", "2"):
        out = folder / f"out-{workers}"
        assert main(["sweep", str(folder / "s.toml"), "--out", str(out), "--workers", workers]) == 0
        outs.append(out)
    return outs[0], outs[1]


@pytest.mark.slow
def test_a_sweep_writes_one_row_per_point_in_grid_order(swept: tuple[Path, Path]) -> None:
    out, _ = swept
    rows = _rows(out)
    assert [(r["point"], r["graph"], r["c"], r["theta"]) for r in rows] == [
        (str(k + 1), "path:4", c, t) for k, (c, t) in enumerate((c, t) for c in ("0.5", "4.5") for t in ("0.3", "0.8"))]
    doc = json.loads((out / "points.json").read_text())
    assert doc["mode"] == "certify" and len(doc["points"]) == 4
    for row, point in zip(rows, doc["points"]):
        case = Case.from_dict(point["case"])  # a full, valid case
        assert case.design.c == float(row["c"]) and case.design.compensator.theta == float(row["theta"])
        assert point["case"]["graph"] == {"name": row["graph"]} and len(case.attacks) == 1
        statuses = {v["check"]: v["status"] for v in point["checks"]}
        assert statuses == {k: row[k] for k in statuses}
        rho = max(m["radius_upper"] for m in next(v for v in point["checks"] if v["check"] == "consensus")["evidence"]["modes"])
        assert float(row["consensus_rho_upper"]) == rho
    assert [v["check"] for v in doc["points"][0]["checks"]] == [
        "dare", "consensus", "sync-region", "compensator", "theorem-5-conditions", "hinf"]  # the default paper's check
    assert list(rows[0])[6:12] == ["dare", "consensus", "sync-region", "compensator", "theorem-5-conditions", "hinf"]
    (ranges,) = doc["ranges"]  # the default paper's stated ranges, beside the graph and the Q/R
    assert list(ranges)[:3] == ["graph", "QR", "note"] and ranges["graph"] == "path:4" and ranges["theorem_5_c"]
    summary = (out / "summary.md").read_text()
    assert "| path:4 | `consensus` |" in summary and "![path:4](figures/region-01-path-4.png)" in summary
    assert "| graph | QR | Theorem 1: admissible c | Theorem 5: c |" in summary
    assert sorted(p.name for p in out.iterdir()) == ["figures", "points.csv", "points.json", "summary.md"]


def _real_png(path: Path) -> None:
    import matplotlib.image

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    pixels = (matplotlib.image.imread(path)[..., :3] * 255).astype(np.uint32)
    assert pixels.shape[0] > 300 and pixels.shape[1] > 600 and pixels.std() > 0.05 * 255
    assert np.unique(pixels[..., 0] << 16 | pixels[..., 1] << 8 | pixels[..., 2]).size > 50  # colours, not a flat image


@pytest.mark.slow
def test_the_figure_is_a_real_png(swept: tuple[Path, Path]) -> None:
    out, _ = swept
    assert sorted(p.name for p in (out / "figures").iterdir()) == ["region-01-path-4.png"]
    _real_png(out / "figures" / "region-01-path-4.png")


@pytest.mark.slow
def test_two_workers_write_the_same_tables(swept: tuple[Path, Path]) -> None:
    one, two = swept
    assert (one / "points.csv").read_bytes() == (two / "points.csv").read_bytes()
    assert (one / "points.json").read_bytes() == (two / "points.json").read_bytes()
    assert "workers: 2" in (two / "summary.md").read_text()


@pytest.mark.slow
def test_a_running_cluster_that_loses_a_worker_writes_the_same_tables(swept: tuple[Path, Path], tmp_path: Path) -> None:
    """The sweep on a scheduler and two worker processes started here, one killed once the first
    chunk is back: the tables of one worker (the killed worker's chunk runs again)."""
    from dask_cluster import cluster_losing_a_worker

    one, _ = swept
    out = tmp_path / "out-cluster"
    with cluster_losing_a_worker() as (address, killed):
        assert main(["sweep", str(one.parent / "s.toml"), "--out", str(out), "--scheduler", address, "--quiet"]) == 0
    assert killed == [True]
    assert (one / "points.csv").read_bytes() == (out / "points.csv").read_bytes()
    assert (one / "points.json").read_bytes() == (out / "points.json").read_bytes()


def test_simulate_mode_records_a_summary_per_point(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = SWEEP.replace("c = [0.5, 4.5]", "c = [0.5, 1.5]") + "mode = \"simulate\"\n[base.run]\nsteps = 60\n"
    code, out = run_sweep_cli(tmp_path, text, "--json")
    captured = capsys.readouterr()
    assert code == 0 and captured.err == ""  # no progress bar off a terminal
    assert json.loads(captured.out)["counts"] == {"path:4": {"points": {"run": 4}}, "cycle:4": {"points": {"run": 4}}}
    rows = _rows(out)
    assert len(rows) == 8 and {"Gamma_final", "Gamma_max", "eps_final", "x_final", "x_minus_xhat_final"} <= set(rows[0])
    for row in rows:
        assert float(row["Gamma_max"]) >= float(row["Gamma_final"]) >= 0 and float(row["x_minus_xhat_final"]) >= 0
    names = sorted(p.name for p in (out / "figures").iterdir())
    assert names == ["region-01-path-4.png", "region-02-cycle-4.png", "region.png"]  # every graph, then each
    _real_png(out / "figures" / "region.png")


PLANTED_PAPER = """
from theorems import Paper
from theorems.stated_ranges import CRange, StatedRanges
from verify import Status, Verdict


def checks(checked):
    return [Verdict(Status.HOLDS, "planted-check", "check", f"{checked.design.graph.n} agents", {})]


def ranges(case, window):
    return StatedRanges((CRange("planted range", float(window[0]), float(window[1])),), (), "",
                        (("planted column", f"c from {window[0]} to {window[1]}"),),
                        {"planted": [str(window[0]), str(window[1])]}, "planted about.")


PAPER = Paper("planted-sweep", "planted", (), dict, design_checks=checks, stated_ranges=ranges)
BARE = Paper("planted-bare", "bare", (), dict)
"""


def test_another_papers_checks_and_ranges_join_the_sweep_with_paper(tmp_path: Path) -> None:
    paper = tmp_path / "planted_paper.py"
    paper.write_text(PLANTED_PAPER)
    code, out = run_sweep_cli(tmp_path, SWEEP.replace('graphs = ["path:4", "cycle:4"]', 'graphs = ["path:4"]'),
                              "--paper", str(paper), "--quiet")
    assert code == 0
    doc = json.loads((out / "points.json").read_text())
    assert [v["check"] for v in doc["points"][0]["checks"]] == [
        "dare", "consensus", "sync-region", "compensator", "planted-check", "hinf"]  # no theorem-5-conditions
    assert doc["points"][0]["checks"][4]["summary"] == "4 agents"
    assert doc["ranges"] == [{"graph": "path:4", "QR": None, "note": "", "planted": ["1/2", "9/2"]}]  # the c axis, exactly
    assert _rows(out)[0]["planted-check"] == "holds"
    summary = (out / "summary.md").read_text()
    assert "planted about." in summary and "| graph | QR | planted column |" in summary
    assert "| path:4 | - | c from 1/2 to 9/2 |" in summary and "Theorem" not in summary


def test_a_paper_without_hooks_gives_the_paper_free_checks_and_no_ranges(tmp_path: Path) -> None:
    paper = tmp_path / "planted_paper.py"
    paper.write_text(PLANTED_PAPER.replace("PAPER = Paper(\"planted-sweep\"", "FULL = Paper(\"planted-sweep\"")
                     .replace("BARE = Paper", "PAPER = Paper"))
    code, out = run_sweep_cli(tmp_path, SWEEP.replace('graphs = ["path:4", "cycle:4"]', 'graphs = ["path:4"]')
                              .replace("c = [0.5, 4.5]", "c = [0.5]"), "--paper", str(paper), "--quiet")
    assert code == 0
    doc = json.loads((out / "points.json").read_text())
    assert [v["check"] for v in doc["points"][0]["checks"]] == ["dare", "consensus", "sync-region", "compensator", "hinf"]
    assert doc["ranges"] == []
    assert "The paper's ranges" not in (out / "summary.md").read_text()


def test_an_unknown_paper_is_one_line_and_nothing_written(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out = run_sweep_cli(tmp_path, SWEEP, "--paper", "no-such-paper")
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("dmas-verify: error: --paper: ") and err.count("\n") == 1
    assert not out.exists()
