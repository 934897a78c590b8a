"""reports/sweep.py: the sweep file's schema, a sweep end to end through the CLI, and its output.

- every bad input is one line ``dmas-verify: error: <file>: <field or point>: ...``, exit 2, and
  nothing is written (the folder holds only the sweep file afterwards);
- a small certify sweep: one row per point, in grid order; each point's case is the validated
  base + axis values; the statuses of ``points.csv`` are those of the verdicts in
  ``points.json``; the figures are real PNGs; the same sweep on two workers writes the same
  ``points.csv`` and ``points.json`` byte for byte;
- the paper's ranges are computed: Theorem 1's admissible c ends where ``rho(A - c lambda BK)``
  reaches 1 and agree with the consensus statuses of the points, Theorem 5's c range starts
  at ``2 / lambda_m`` of the graph's eigenvalues, and its theta bounds are Theorem 5's formula.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from reports.cli import main
from reports.sweep import MAX_POINTS, load_sweep
from sim import Case, Digraph
from verify.region import spectral_radius_grid
from verify.spectrum import nonzero_eigenvalues

BASE = """
[base.agents]
model = "oscillator"
[base.gain]
Q = "identity"
R = "identity"
[base.compensator]
start = 0
[[base.attack]]
agent = 2
channel = "actuator"
signal = "sin"
amplitude = 1.0
frequency = 1.0
"""
SWEEP = BASE + """
[sweep]
graphs = ["path:4", "cycle:4"]
c = [0.5, 4.5]
theta = [0.3, 0.8]
"""


def _run(tmp_path: Path, text: str, *options: str, name: str = "s.toml") -> tuple[int, Path]:
    path = tmp_path / name
    path.write_text(text)
    out = tmp_path / "out"
    return main(["sweep", str(path), "--out", str(out), "--workers", "1", *options]), out


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (SWEEP + "[extra]\n", "extra: unknown key; expected one of: base, sweep"),
        (BASE, "sweep: missing; a sweep file has a [base] case and a [sweep] table"),
        (SWEEP + "colour = 1\n", "sweep.colour: unknown key"),
        (SWEEP.replace("[base.gain]", "[base.graph]\nname = \"path:3\"\n[base.gain]"),
         "sweep.graphs: expected the values in [sweep] or [base.graph] in [base], not both; found both"),
        (SWEEP.replace("c = [0.5, 4.5]\n", ""), "sweep.c: missing; expected a list of values or {from, to, points}"),
        (SWEEP.replace("Q = \"identity\"", "c = 1"), "sweep.c: expected the values in [sweep] or base.gain.c"),
        (SWEEP + "QR = [{label = \"I\"}]\n", "sweep.QR: expected the values in [sweep] or K, Q or R of [base.gain]"),
        (SWEEP.replace("c = [0.5, 4.5]", "c = [0.5, 0.50]"), "sweep.c: expected distinct values; found 0.5 at positions 1 and 2"),
        (SWEEP.replace("c = [0.5, 4.5]", "c = []"), "sweep.c: expected a non-empty list of numbers or {from, to, points}; found []"),
        (SWEEP.replace("c = [0.5, 4.5]", "c = [0.5, \"x\"]"), "sweep.c[2]: expected a finite real number; found 'x'"),
        (SWEEP.replace("c = [0.5, 4.5]", "c = {from = 2, to = 1, points = 3}"), "sweep.c: expected from < to; found from = 2, to = 1"),
        (SWEEP.replace("c = [0.5, 4.5]", "c = {from = 1, to = 2}"), "sweep.c.points: missing"),
        (SWEEP.replace("c = [0.5, 4.5]", f"c = {{from = 1, to = 2, points = {MAX_POINTS + 1}}}"),
         f"sweep.c.points: expected at most {MAX_POINTS} (MAX_POINTS); found {MAX_POINTS + 1}"),
        (SWEEP.replace("c = [0.5, 4.5]", "c = {from = 1, to = 2, points = 400}").replace("theta = [0.3, 0.8]",
                                                                                          "theta = {from = 0.1, to = 0.9, points = 400}"),
         f"sweep: expected at most {MAX_POINTS} points (MAX_POINTS); found 2 graphs x 400 c x 400 theta = 320000"),
        (SWEEP + "sample = {random = 9}\n", "sweep.sample.random: expected at most the 8 points of the grid; found 9"),
        (SWEEP + "sample = \"all\"\n", "sweep.sample: expected \"grid\" or {random = N, seed = S}; found 'all'"),
        (SWEEP + "mode = \"prove\"\n", "sweep.mode: expected one of 'certify', 'simulate'; found 'prove'"),
        (SWEEP.replace("graphs = [\"path:4\", \"cycle:4\"]", "graphs = [\"path:4\", \"path:4\"]"),
         "sweep.graphs[2]: expected distinct labels; found 'path:4' twice"),
        (SWEEP.replace("graphs = [\"path:4\", \"cycle:4\"]", "graphs = [{edges = [[1, 2]]}]"),
         "sweep.graphs[1].label: expected a non-empty string; found None"),
        (SWEEP + "[[sweep.attacks]]\nlabel = \"none\"\n", "sweep.attacks: expected the values in [sweep] or [[base.attack]]"),
        (SWEEP.replace("[[base.attack]]", "[[base.nothing]]"), "base.nothing: unknown key"),
        (SWEEP + "mode = \"simulate\"\n[base.run]\nrecord = [\"x\"]\n", "base.run.record: expected none in a simulate sweep"),
        # points: validated by the one validator, named by their axis values
        (SWEEP.replace("c = [0.5, 4.5]", "c = [0, 4.5]"),
         "point 1 (graph path:4, c = 0, theta = 0.3): gain.c: expected a positive coupling gain; found 0.0"),
        (SWEEP.replace("graphs = [\"path:4\", \"cycle:4\"]", "graphs = [\"path:4\", \"path:2\"]").replace("agent = 2", "agent = 3"),
         "point 5 (graph path:2, c = 0.5, theta = 0.3): attack[1].agent: expected"),
        (SWEEP.replace("theta = [0.3, 0.8]", "theta = [0.3, -0.8]"),
         "point 2 (graph path:4, c = 0.5, theta = -0.8): compensator.theta: expected a positive number; found -0.8"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                          text: str, expected: str) -> None:
    code, _ = _run(tmp_path, text)
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"dmas-verify: error: {tmp_path / 's.toml'}: ")
    assert expected in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_a_file_that_is_not_toml_and_an_out_that_is_a_file_are_one_line(tmp_path: Path,
                                                                        capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(tmp_path, "[base\n")[0] == 2
    assert "is not valid TOML" in capsys.readouterr().err
    (tmp_path / "out").write_text("a file")
    assert _run(tmp_path, SWEEP)[0] == 2
    assert "--out: expected a folder; found" in capsys.readouterr().err


def test_grids_and_random_samples(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(SWEEP.replace("c = [0.5, 4.5]", "c = {from = 1, to = 2, points = 4}") + "sample = {random = 5, seed = 3}\n")
    sweep = load_sweep(path)
    assert [str(v) for v in sweep.c] == ["1", "1.33333333333333", "1.66666666666667", "2"]  # DIGITS significant digits
    drawn = sweep.sampled()
    assert drawn.size == 5 and np.all(np.diff(drawn) > 0) and np.array_equal(drawn, load_sweep(path).sampled())
    assert sweep.grid_size == 2 * 4 * 2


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
    summary = (out / "summary.md").read_text()
    assert "| path:4 | `consensus` |" in summary and "![path:4](figures/region-01-path-4.png)" in summary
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


@pytest.mark.slow
def test_the_paper_ranges_are_computed_for_each_graph(swept: tuple[Path, Path]) -> None:
    out, _ = swept
    doc = json.loads((out / "points.json").read_text())
    rows = _rows(out)
    case = Case.from_dict(doc["points"][0]["case"])
    A, BK = case.model.A, case.design.BK
    assert [r["graph"] for r in doc["ranges"]] == ["path:4"]
    for ranges in doc["ranges"]:
        lams = nonzero_eigenvalues(Digraph.named(ranges["graph"]))
        (low, high), = ranges["theorem_1_admissible_c"]
        assert low == 0.0
        # Theorem 1's end: some mode reaches the unit circle there, every mode is inside just below it
        rho = spectral_radius_grid(A, BK, np.array([high * lams, (1 - 1e-6) * high * lams]))
        assert abs(rho[0].max() - 1) < 1e-6 and rho[1].max() < 1
        for row in (r for r in rows if r["graph"] == ranges["graph"]):
            assert row["consensus"] == ("proved" if float(row["c"]) < high else "refuted")
        lambda_m = float(np.min(lams.real))  # reading "min-real-part" of lambda_m
        t5 = next(r for r in ranges["theorem_5_c"] if "min-real-part" in r["reading"])
        assert t5["low"] == pytest.approx(2 / lambda_m, rel=1e-12)
        bounds = {b["reading"]: b for b in ranges["theorem_5_theta_bound"]}
        kron_all = next(b for name, b in bounds.items() if "kron-all" in name)
        assert np.allclose(kron_all["theta"], 1 / np.sqrt(2), rtol=1e-12)
        kron = next(b for name, b in bounds.items() if "min-real-part; kron-nonzero" in name)
        c = np.array(kron["c"])
        term = 1 / np.array(kron["theta"]) ** 2 - 2  # theta = 1/sqrt(2 + c lambda_m lambda_min(...)): linear in c
        assert c[0] == 0.5 and c[-1] == 4.5 and np.allclose(term / c, term[0] / c[0], rtol=1e-9) and term[0] > 0


def test_simulate_mode_records_a_summary_per_point(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = SWEEP.replace("c = [0.5, 4.5]", "c = [0.5, 1.5]") + "mode = \"simulate\"\n[base.run]\nsteps = 60\n"
    code, out = _run(tmp_path, text, "--json")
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


def test_the_example_sweep_files_are_valid_sweeps() -> None:
    from case_files import SWEEP_FILES

    assert SWEEP_FILES
    for path in SWEEP_FILES:
        sweep = load_sweep(path)
        assert sweep.grid_size > 1
