"""The sweep files the sweep tests share (tests/reports/test_sweep_file.py, test_sweep.py)."""

from __future__ import annotations

from pathlib import Path

from reports.cli import main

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


def run_sweep_cli(tmp_path: Path, text: str, *options: str, name: str = "s.toml") -> tuple[int, Path]:
    """``dmas-verify sweep`` on ``text`` written to ``tmp_path / name``, into ``tmp_path / "out"``, on one worker."""
    path = tmp_path / name
    path.write_text(text)
    out = tmp_path / "out"
    return main(["sweep", str(path), "--out", str(out), "--workers", "1", *options]), out
