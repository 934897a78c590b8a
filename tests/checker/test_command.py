"""checker.command and ``python -m checker``: one line per certificate, exit 0 / 1 / 2."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from decimal import Decimal
from pathlib import Path

import pytest

import independent as ind
from checker.command import main

ROOT = Path(__file__).resolve().parents[2]


def _write(path: Path, doc: object) -> Path:
    path.write_text(json.dumps(doc, default=lambda d: float(d) if isinstance(d, Decimal) else str(d)))
    return path


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    good = ind.consensus(ind.SI, ("0.5",), "1", 3, ind.PATH3)
    return {"good": _write(tmp_path / "good.json", good),
            "bad": _write(tmp_path / "bad.json", {**good, "verdict": "refuted"}),
            "junk": tmp_path / "junk.json"}


def test_all_verified_exit_0(files: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(files["good"]), str(files["good"])]) == 0
    assert capsys.readouterr().out == f"{files['good']}: verified (consensus, proved)\n" * 2


def test_one_rejected_exit_1(files: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(files["good"]), str(files["bad"])]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert lines[1] == (f"{files['bad']}: REJECTED at step 4 (schur-cohn): the steps give 'proved'; "
                        "the certificate says 'refuted'")


def test_unreadable_exit_2_in_one_line(files: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    files["junk"].write_text("{not json")
    assert main([str(files["bad"]), str(files["junk"]), str(files["good"])]) == 2
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 3 and out[1].startswith(f"{files['junk']}: UNREADABLE: cannot read ")
    assert main([]) == 2 and "usage: python -m checker" in capsys.readouterr().err
    assert main(["--help"]) == 2


def test_python_m_checker(files: dict[str, Path]) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-m", "checker", str(files["good"]), str(files["bad"])], capture_output=True,
                          text=True, env=env, cwd=ROOT)
    assert done.returncode == 1 and done.stderr == ""
    assert done.stdout.splitlines()[0] == f"{files['good']}: verified (consensus, proved)"
