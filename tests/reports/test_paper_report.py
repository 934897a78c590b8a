"""The paper report: rendering, figures, atomic replacement, determinism."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

import reports.paper_report as paper_report
from reports.paper_report import write_report

from inline_pool import InlineExecutor
from test_cli import _png_is_a_real_figure  # tests/reports is on sys.path (rootdir-less test folders)

IDS = ("lemma-2", "example-1", "theorem-4")


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("rep") / "paper"
    write_report(out, examples=5, seed=3, quiet=True, ids=IDS)
    return out


def test_markdown_has_the_summary_table_and_valid_relative_images(report: Path) -> None:
    text = (report / "paper-verification.md").read_text()
    assert "| claim | where | status | cases (proved) | evidence |" in text
    for claim_id in IDS:
        assert f"## `{claim_id}`: **" in text
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert any(i.startswith("figures/paper-") for i in images)
    assert any(i.startswith("figures/counterexample-") for i in images)
    for image in images:
        assert not image.startswith("/")
        _png_is_a_real_figure(report / image)
    assert "```toml" in text and "## Provenance" in text
    assert not re.search(r"<[a-zA-Z_.]+ object at|Fraction\(|np\.float64|Status\.", text)  # no raw Python reprs


def test_verdicts_json_holds_every_claim(report: Path) -> None:
    doc = json.loads((report / "verdicts.json").read_text())
    assert [c["claim"] for c in doc["claims"]] == list(IDS)
    assert doc["provenance"]["seed"] == 3


def test_same_seed_gives_identical_verdicts_apart_from_timings(report: Path, tmp_path: Path) -> None:
    again = tmp_path / "again"
    write_report(again, examples=5, seed=3, quiet=True, ids=IDS)

    def strip(path: Path) -> dict:
        doc = json.loads((path / "verdicts.json").read_text())
        for c in doc["claims"]:
            c["evidence"].pop("seconds")
        for key in ("date", "run time (s)"):
            doc["provenance"].pop(key)
        return doc

    assert strip(report) == strip(again)


def test_an_interrupted_run_leaves_the_old_report_whole(report: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    before = {p.relative_to(report): p.read_bytes() for p in report.rglob("*") if p.is_file()}

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(paper_report, "render_report", boom)
    with pytest.raises(KeyboardInterrupt):
        write_report(report, examples=5, seed=9, quiet=True, ids=IDS)
    after = {p.relative_to(report): p.read_bytes() for p in report.rglob("*") if p.is_file()}
    assert after == before
    assert not [p for p in report.parent.iterdir() if p.name.startswith(".")]  # no staging folder left


COMMITTED = Path(__file__).resolve().parents[2] / "reports" / "paper" / "verdicts.json"


def _committed_counterexamples() -> list[tuple[str, dict]]:
    doc = json.loads(COMMITTED.read_text())
    return [(v["claim"], v["counterexample"]) for v in doc["claims"] if v["counterexample"] is not None]


@pytest.mark.parametrize(("claim_id", "case"), _committed_counterexamples(), ids=lambda x: x if isinstance(x, str) else "")
def test_every_published_counterexample_refutes_again_through_check_case(
    claim_id: str, case: dict, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from reports.cli import main
    from sim import case_to_toml

    path = tmp_path / f"{claim_id}.toml"
    path.write_text(case_to_toml(case))  # printed as the report prints it
    assert main(["check", claim_id, "--case", str(path), "--json"]) == 0
    verdict = json.loads(capsys.readouterr().out)["claims"][0]
    assert all(h["holds"] for h in verdict["evidence"]["hypotheses"])  # inside every hypothesis, decided exactly
    assert verdict["status"] == "refuted", verdict["summary"]


@pytest.mark.campaign
@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_the_committed_statuses_do_not_depend_on_the_seed(seed: int) -> None:
    """Every claim, at the default budget and another seed, keeps the status the committed report gives it."""
    from theorems import get_claim, run_claim

    doc = json.loads(COMMITTED.read_text())
    examples = doc["provenance"]["examples per claim"]
    for v in doc["claims"]:
        assert run_claim(get_claim(v["claim"]), examples=examples, rng_seed=seed).status.value == v["status"], v["claim"]


def test_the_figures_are_drawn_as_tasks_and_the_same_as_here(report: Path, tmp_path: Path) -> None:
    from reports.paper_report import figure_jobs, render_report
    from theorems import DEFAULT_PAPER, get_paper
    from verify import Verdict

    doc = json.loads((report / "verdicts.json").read_text())
    verdicts = [Verdict.from_json(c) for c in doc["claims"]]
    paper = get_paper(DEFAULT_PAPER)
    jobs = figure_jobs(verdicts, paper)
    assert [j.name for j in jobs if j.name.startswith("counterexample-")] == [
        f"counterexample-{v.id}.png" for v in verdicts if v.counterexample]
    assert len(jobs) > len(paper.figures)
    import pickle

    assert pickle.loads(pickle.dumps(jobs)) == jobs  # the cases themselves go to the workers, no file of ours
    here, there = tmp_path / "here", tmp_path / "there"
    here.mkdir(), there.mkdir()
    pool = InlineExecutor()
    text_there = render_report(verdicts, doc["provenance"], there, paper, pool)
    assert pool.ran == ["figure_png"] * len(jobs)
    assert render_report(verdicts, doc["provenance"], here) == text_there
    assert sorted(p.name for p in there.iterdir()) == sorted(j.name for j in jobs)
    for job in jobs:
        _png_is_a_real_figure(there / job.name)
        assert (there / job.name).read_bytes() == (here / job.name).read_bytes()
