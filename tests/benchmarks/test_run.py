"""``benchmarks/run.py --quick --json``: the structure of its rows and of ``performance.md``.

Timings are never asserted (the machine is shared); what is asserted could fail: every
section and ratio is there and finite, the plain loops give simulate's trajectories, the
rigorous verdicts agree with the float spectral radius, the tables are well formed.
"""

from __future__ import annotations

import importlib.util
import json
import math
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "benchmarks" / "run.py"


def _module() -> Any:
    spec = importlib.util.spec_from_file_location("benchmarks_run", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def bench() -> Any:
    return _module()


@pytest.fixture(scope="module")
def quick(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], str, Path]:
    out = tmp_path_factory.mktemp("performance")
    done = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--json", "--out", str(out)], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout), (out / "performance.md").read_text(), out


def _numbers(obj: Any, path: str = "") -> list[tuple[str, Any]]:
    """Every (key path, value) of a JSON document whose key names a ratio or a time."""
    found = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            if isinstance(v, (dict, list)):
                found += _numbers(v, f"{path}.{k}")
            elif k.startswith("ratio_") or k.endswith("_s") or k == "seconds":
                found.append((f"{path}.{k}", v))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            found += _numbers(v, f"{path}[{i}]")
    return found


@pytest.mark.slow
def test_every_section_is_there(quick: tuple[dict[str, Any], str, Path]) -> None:
    results, _, _ = quick
    assert {"meta", "targets", "report", "certification", "simulation", "campaign"} <= set(results)
    assert len(results["targets"]) == 9 and all(t["met"] in (True, False, None) for t in results["targets"])
    assert results["meta"]["quick"] is True
    assert set(results["certification"]) == {"families", "certify_all", "vs_monolithic", "certificates", "scale", "regions"}
    assert set(results["simulation"]) == {"vs_plain", "scale", "vs_dlsim"}
    assert set(results["campaign"]) == {"campaign", "sweep"}


@pytest.mark.slow
def test_every_time_and_ratio_present_is_finite_and_positive(quick: tuple[dict[str, Any], str, Path]) -> None:
    results, _, _ = quick
    numbers = _numbers(results)
    assert len(numbers) > 100
    for where, value in numbers:
        if value is None:
            continue
        assert isinstance(value, (int, float)) and math.isfinite(value) and value > 0, (where, value)


@pytest.mark.slow
def test_simulation_rows_compare_honestly(quick: tuple[dict[str, Any], str, Path], bench: Any) -> None:
    results, _, _ = quick
    rows = results["simulation"]["vs_plain"]
    assert {r["protocol"] for r in rows} == {"standard", "resilient"}
    for r in rows:
        assert r["ratio_simulate_over_plain_sparse"] is not None and r["ratio_simulate_over_floor"] is not None
        assert (r["ratio_simulate_over_plain_dense"] is not None) == (r["agents"] <= bench.DENSE_LOOP_AGENTS)
        assert r["max_rel_difference"] < 1e-9, r  # the plain loops compute simulate's trajectory
        if bench.control is not None:
            assert r["ratio_forced_response_over_simulate"] is not None
            assert r["max_rel_difference_forced_response"] < 1e-9, r
    scale = results["simulation"]["scale"]
    assert scale["finite"] and scale["max_rel_difference"] < 1e-9
    assert scale["ratio_simulate_over_floor"] is not None and scale["peak_memory_MiB"] > 0
    assert all(r["max_rel_difference"] < 1e-9 for r in results["simulation"]["vs_dlsim"])


@pytest.mark.slow
def test_certification_rows_cover_the_families_and_agree_with_floats(quick: tuple[dict[str, Any], str, Path],
                                                                     bench: Any) -> None:
    results, _, _ = quick
    rows = results["certification"]["families"]
    assert {(r["family"], r["agents"], r["model"]) for r in rows} == {
        (f, n, m) for f in bench.FAMILIES for n in (20, 50) for m in ("oscillator", "auv-diving")}
    for r in rows:
        assert r["status"] in {"proved", "refuted", "inconclusive"}
        assert r["spectrum_method"] and r["method"]
        assert r["ratio_rigorous_over_float"] is not None and 0 <= r["float_margin"] == abs(1 - r["float_rho"])
        assert r["agrees_with_float"], r
        assert r["decided_as_required"], r
    every = results["certification"]["certify_all"]
    assert [c["id"] for c in every["checks"]] == ["dare", "consensus", "sync-region", "compensator", "theorem-5-conditions", "hinf"]
    assert all(c["status"] in {"proved", "refuted", "inconclusive", "vacuous"} for c in every["checks"])


@pytest.mark.slow
def test_certify_at_scale_rows_time_every_check_and_agree_with_the_float_loop(quick: tuple[dict[str, Any], str, Path],
                                                                            bench: Any) -> None:
    """Past the dense limits (200 agents under --quick) no check is 'too large' (hinf runs per mode up to
    verify.hinf.MAX_HINF_AGENTS); each check has its seconds, they add up to at most the whole call; the compensator's
    rigorous status is the side of 1 that the dense float loop is on."""
    results, markdown, _ = quick
    rows = results["certification"]["scale"]
    assert {(r["graph"], r["model"], r["leader"]) for r in rows} == {
        (f"{f}:200", m, lead) for f in bench.SCALE_FAMILIES for m in ("oscillator", "auv-diving") for lead in (False, True)}
    for r in rows:
        checks = {c["id"]: c for c in r["checks"]}
        assert list(checks) == ["dare", "consensus", "sync-region", "compensator", "theorem-5-conditions", "hinf"]
        assert bench._decided_at_scale(r) and not checks["hinf"]["too_large"], r
        timed = [c["seconds"] for c in r["checks"]]
        assert all(t is not None and t >= 0 for t in timed) and sum(timed) <= r["seconds"] * (1 + 1e-9)
        status, rho = checks["compensator"]["status"], r["float_loop_rho"]
        assert status in {"proved", "refuted"}, r
        assert rho < 1 if status == "proved" else rho > 1 - 1e-9, r  # an exact root on the circle reads 1 in floats
    assert any(c["status"] == "proved" for r in rows for c in r["checks"] if c["id"] == "compensator")
    assert "`certify` at scale" in markdown and "| certify / float loop |" in markdown


@pytest.mark.slow
def test_report_and_campaign_rows(quick: tuple[dict[str, Any], str, Path], bench: Any) -> None:
    results, _, _ = quick
    split = results["report"]["split"]
    assert {c["claim"] for c in split["claims"]} == set(bench.QUICK_CLAIMS)
    seconds = [c["seconds"] for c in split["claims"]]
    assert seconds == sorted(seconds, reverse=True)
    assert math.isclose(sum(c["share"] for c in split["claims"]), 1.0)
    campaign = results["campaign"]["campaign"]
    assert campaign["claim"] in {p["claim"] for p in campaign["probes"]}
    if campaign["dask_run_s"] is not None:
        assert campaign["same_verdict"] is True
        assert campaign["ratio_speedup"] is not None and campaign["ratio_speedup_with_start"] is not None


def _tables(markdown: str) -> list[list[str]]:
    tables, current = [], []
    for line in markdown.splitlines() + [""]:
        if line.startswith("|"):
            current.append(line)
        elif current:
            tables.append(current)
            current = []
    return tables


def _cells(line: str) -> int:
    return len(re.findall(r"(?<!\\)\|", line)) - 1


@pytest.mark.slow
def test_markdown_has_every_section_ratio_column_and_the_plot(quick: tuple[dict[str, Any], str, Path]) -> None:
    results, markdown, out = quick
    for heading in ("## Targets", "## Report: time split by claim", "## Certification per graph family and N",
                    "## Simulation against plain loops", "### Resilient protocol at scale", "## Campaigns and sweeps on Dask"):
        assert heading in markdown
    for column in ("simulate / plain sparse", "simulate / plain dense", "simulate / floor", "forced_response / simulate",
                   "rigorous / float", "monolithic / modes", "dlsim / simulate", "speed-up", "speed-up with the start"):
        assert f"| {column} |" in markdown, column
    assert "](performance-scaling.png)" in markdown
    assert (out / "performance-scaling.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    tables = _tables(markdown)
    assert len(tables) >= 8
    for t in tables:
        assert len({_cells(line) for line in t}) == 1, t[:3]  # every row as wide as the header
        assert re.fullmatch(r"\|(---:?\|)+", t[1])
    sim_lines = [line for line in markdown.splitlines() if re.match(r"\| (standard|resilient) \| \d", line)]
    assert len(sim_lines) == len(results["simulation"]["vs_plain"])
    cert_lines = [line for line in markdown.splitlines() if re.match(r"\| `[a-z]+:[0-9:]+` \| (oscillator|auv-diving) \|", line)]
    assert len(cert_lines) == len(results["certification"]["families"]) + len(results["certification"]["scale"])


def test_table_escapes_pipes_and_aligns(bench: Any) -> None:
    lines = bench.table([("a", "<"), ("b", ">")], [("x|y", 1)])
    assert lines == ["| a | b |", "|---|---:|", "| x\\|y | 1 |"]


def test_interleaved_keeps_the_best_of_each(bench: Any) -> None:
    calls: list[str] = []
    best, out = bench.interleaved(3, {"a": lambda: calls.append("a") or 1, "b": lambda: calls.append("b") or 2})
    assert calls == ["a", "b", "b", "a", "a", "b"] and out == {"a": 1, "b": 2}
    assert all(0 <= t < 1 for t in best.values())


@pytest.mark.slow
def test_from_json_renders_the_same_markdown(quick: tuple[dict[str, Any], str, Path], tmp_path: Path) -> None:
    results, markdown, _ = quick
    source = tmp_path / "results.json"
    source.write_text(json.dumps(results))
    done = subprocess.run([sys.executable, str(SCRIPT), "--from", str(source), "--out", str(tmp_path / "again")], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert (tmp_path / "again" / "performance.md").read_text() == markdown


def test_the_certificate_row_times_decision_and_writing_of_one_verdict(bench: Any) -> None:
    (row,) = bench.certificate_writing([4], repeats=1)  # only this function, not the whole benchmark
    assert row["agents"] == 4 and row["states"] == 3 * 2 and row["status"] in ("proved", "refuted")
    assert row["complete"] is True and row["decision_s"] > 0 and row["certificate_s"] > 0
    assert row["ratio_certificate_over_decision"] == row["certificate_s"] / row["decision_s"]
    assert row["recheck_s"] > 0 and row["ratio_recheck_over_decision"] == row["recheck_s"] / row["decision_s"]
    lines = bench._render_certification({"families": [], "vs_monolithic": [], "certificates": [row],
                                         "certify_all": {"graph": "g", "seconds": 1.0, "target_s": 1.0, "float_s": 1.0,
                                                         "float_margin": 1.0, "ratio_certify_over_float": 1.0,
                                                         "checks": []}})
    assert ("| agents | states | verdict | complete | decision (s) | certificate (s) | recheck (s) | "
            "certificate / decision | recheck / decision |") in lines


def test_the_report_wall_time_is_the_best_of_interleaved_runs(bench: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[str] = []
    clock = iter([0.0, 50.0, 0.0, 40.0, 0.0, 45.0, 0.0, 44.0])  # run 1: 50 s, 40 s; run 2: 45 s, 44 s
    monkeypatch.setattr(bench.time, "perf_counter", lambda: next(clock))

    def fake_run(args: list[str], **kwargs: Any) -> subprocess.CompletedProcess:
        calls.append(args[-1])
        return subprocess.CompletedProcess(args, 3 if len(calls) == 3 else 0)

    monkeypatch.setattr(bench.subprocess, "run", fake_run)
    rows = bench.report_wall([1, 2], repeats=2)
    assert calls == ["1", "2", "1", "2"]  # interleaved
    assert [(r["workers"], r["seconds"], r["runs_s"], r["exit_status"]) for r in rows] == [
        (1, 45.0, [50.0, 45.0], 3), (2, 40.0, [40.0, 44.0], 0)]
    assert rows[1]["target_s"] == bench.TARGETS["report_wall_2_workers_s"] and rows[0]["target_s"] is None


@pytest.mark.slow
def test_region_rows_shrink_the_undecided_share_with_more_boxes(quick: tuple[dict[str, Any], str, Path]) -> None:
    results, markdown, _ = quick
    regions = results["certification"]["regions"]
    assert [x["check"] for x in regions["c"]][0] == "consensus" and all(x["pieces"] >= 1 for x in regions["c"])
    shares = [x["inconclusive_share"] for x in regions["boxes"]]
    assert shares == sorted(shares, reverse=True) and shares[-1] < 1
    for x in regions["boxes"]:
        assert abs(x["inconclusive_share"] + x["proved_share"] + x["refuted_share"] - 1) < 1e-9
    assert "Certified regions (`certify --region`)" in markdown
