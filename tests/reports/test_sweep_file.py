"""reports/sweep_file.py: the sweep file's schema, through the CLI, and the points it spans.

Every bad input is one line ``dmas-verify: error: <file>: <field or point>: ...``, exit 2, and
nothing is written (the folder holds only the sweep file afterwards); grids and random
samples give the points the docstring says; the example sweep files are valid.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from reports.sweep_file import MAX_POINTS, load_sweep
from sweep_helpers import BASE, SWEEP, run_sweep_cli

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
    code, _ = run_sweep_cli(tmp_path, text)
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"dmas-verify: error: {tmp_path / 's.toml'}: ")
    assert expected in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_a_file_that_is_not_toml_and_an_out_that_is_a_file_are_one_line(tmp_path: Path,
                                                                        capsys: pytest.CaptureFixture[str]) -> None:
    assert run_sweep_cli(tmp_path, "[base\n")[0] == 2
    assert "is not valid TOML" in capsys.readouterr().err
    (tmp_path / "out").write_text("a file")
    assert run_sweep_cli(tmp_path, SWEEP)[0] == 2
    assert "--out: expected a folder; found" in capsys.readouterr().err


def test_grids_and_random_samples(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(SWEEP.replace("c = [0.5, 4.5]", "c = {from = 1, to = 2, points = 4}") + "sample = {random = 5, seed = 3}\n")
    sweep = load_sweep(path)
    assert [str(v) for v in sweep.c] == ["1", "1.33333333333333", "1.66666666666667", "2"]  # DIGITS significant digits
    drawn = sweep.sampled()
    assert drawn.size == 5 and np.all(np.diff(drawn) > 0) and np.array_equal(drawn, load_sweep(path).sampled())
    assert sweep.grid_size == 2 * 4 * 2


def test_the_example_sweep_files_are_valid_sweeps() -> None:
    from case_files import SWEEP_FILES

    assert SWEEP_FILES
    for path in SWEEP_FILES:
        sweep = load_sweep(path)
        assert sweep.grid_size > 1
