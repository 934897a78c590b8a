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


@pytest.mark.slow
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


@pytest.mark.slow
def test_the_report_writes_links_and_counts_its_certificates(report: Path) -> None:
    text = (report / "paper-verification.md").read_text()
    files = sorted((report / "certificates").iterdir())
    assert files and all(f.name.startswith("lemma-2--") for f in files)  # of IDS, only lemma-2 has a hook
    linked = re.findall(r"\[certificate\]\((certificates/[^)]+)\)", text)
    assert linked and all((report / link).is_file() for link in linked)
    docs = [json.loads(f.read_text()) for f in files]
    complete = sum(bool(d["steps"]) and not d["rests_on_engine"] for d in docs)
    claims = json.loads((report / "verdicts.json").read_text())["claims"]
    decided = sum(e["status"] in ("proved", "refuted") for c in claims for key in ("paper_instances", "corpus")
                  for e in c["evidence"].get(key, []))
    assert f"**Certificates:** {complete} of {decided} proved and refuted instances" in text


@pytest.mark.slow
def test_verdicts_json_holds_every_claim(report: Path) -> None:
    doc = json.loads((report / "verdicts.json").read_text())
    assert [c["claim"] for c in doc["claims"]] == list(IDS)
    assert doc["provenance"]["seed"] == 3


@pytest.mark.slow
def test_same_seed_writes_the_same_bytes_and_the_timings_go_to_the_untracked_run_log(report: Path, tmp_path: Path) -> None:
    """The tracked files (Markdown, JSON, figures) are byte-identical from run to run; the date, run time,
    seconds per claim and versions are only in run-log.json, which git ignores."""
    import subprocess

    again = tmp_path / "again"
    write_report(again, examples=5, seed=3, quiet=True, ids=IDS)
    tracked = sorted(p.relative_to(report) for p in report.rglob("*") if p.is_file() and p.name != paper_report.RUN_LOG)
    assert tracked == sorted(p.relative_to(again) for p in again.rglob("*")
                             if p.is_file() and p.name != paper_report.RUN_LOG)
    for name in tracked:
        assert (report / name).read_bytes() == (again / name).read_bytes(), name
    text = (report / "paper-verification.md").read_text() + (report / "verdicts.json").read_text()
    assert not re.search(r"\b20\d\d-\d\d-\d\d\b|run time|\"seconds\"|numpy", text)
    log = json.loads((again / paper_report.RUN_LOG).read_text())
    assert set(log["seconds per claim"]) == set(IDS) and log["run time (s)"] > 0 and "numpy" in log["versions"]
    root = Path(__file__).resolve().parents[2]
    ignored = subprocess.run(["git", "check-ignore", "-q", "reports/paper/" + paper_report.RUN_LOG], cwd=root)
    assert ignored.returncode == 0


@pytest.mark.slow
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


@pytest.mark.slow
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


# --- every line of the committed report is true of the case it stands next to ------------------------------------

#: A float's rounding residue printed where the value is exact ("real parts <= 1.57e-16" for an exact 0).
_RESIDUE = re.compile(r"\d(?:\.\d+)?e-(?:1[2-9]|[2-9]\d)\b")
#: A claim of exactness in a summary: it must rest on an exact or rigorous decision, not a numeric one.
_EXACT_WORDS = re.compile(r"\bexact(?:ly)?\b")
#: A line saying an agent's overall injection (eq. 10) is not identically zero.
_INJECTION_NONZERO = re.compile(r"injection[^;]*not identically zero")
_ROOT = re.compile(r"\b(?:on|is) a root\b|\(a root\)|on a root node")
#: The negated forms, which say nothing of a root ("not on a root node", "no compromised agent (Def. 2) is a root").
_NOT_ROOT = re.compile(r"\bnot on a root( node)?\b|\bno [^;,]*? is a root\b|non-root")


def _report_lines(verdict: dict, claim) -> list[tuple[str, str, dict | None, str]]:
    """(where, text, case or None, decided_by) for every summary and hypothesis line of one claim's section."""
    cases = {inst.label: inst.case for inst in claim.paper_instances()}
    out = []
    for entry in verdict["evidence"].get("counterexamples", []):
        where = f"{verdict['claim']}: counterexample from {entry['source']}"
        out.append((where, entry["summary"], entry.get("case"), entry["decided_by"]))
        out += [(where, h.name, entry.get("case"), "hypothesis") for h in claim.hypotheses]
    for entry in verdict["evidence"].get("paper_instances", []) + verdict["evidence"].get("corpus", []):
        case = cases.get(entry["instance"])
        out.append((f"{verdict['claim']}: {entry['instance']}", f"{entry['instance']}: {entry['summary']}", case,
                    entry["decided_by"]))
    for entry in verdict["evidence"].get("families", []):
        out.append((f"{verdict['claim']}: family", entry["summary"], None, entry["decided_by"]))
    out.append((f"{verdict['claim']}: result", verdict["summary"], verdict["counterexample"], ""))
    return out


def _broken_rules(where: str, text: str, case: dict | None, decided_by: str, claim) -> list[str]:
    """The rules a line breaks on its case (see the test below)."""
    from theorems.instances import CaseInstance
    from verify.attacks import listed_agents

    broken = []
    if _RESIDUE.search(text):
        broken.append(f"{where}: a rounding residue printed as a value: {text!r}")
    if decided_by.startswith("numeric") and _EXACT_WORDS.search(text):
        broken.append(f"{where}: says 'exact' but rests on {decided_by!r}: {text!r}")
    if case is None or claim.check is None:
        return broken
    data = claim.prepare(case)
    if decided_by == "hypothesis" and claim.failed_hypotheses(data):
        broken.append(f"{where}: the hypothesis {claim.failed_hypotheses(data)[0]!r} is false of its counterexample")
    if not isinstance(data, CaseInstance) or not data.spec.get("attack"):
        return broken
    listed = set(listed_agents(data.spec))
    roots = {int(a) for a in data.case.graph.root_set}
    if _INJECTION_NONZERO.search(text) and not listed <= set(data.injected):
        broken.append(f"{where}: says an injection is not identically zero, but agents "
                      f"{sorted(a + 1 for a in listed - set(data.injected))} inject nothing (eq. 10): {text!r}")
    if "non-root" in text and listed & roots:
        broken.append(f"{where}: says non-root, but agents {sorted(a + 1 for a in listed & roots)} are roots: {text!r}")
    elif _ROOT.search(_NOT_ROOT.sub("", text)) and not listed & roots:
        broken.append(f"{where}: says the attack is on a root, but no attacked agent is one: {text!r}")
    return broken


def test_every_summary_and_hypothesis_line_of_the_committed_report_is_true_of_its_case() -> None:
    """Walk every summary (result, paper instance, corpus entry, family, counterexample) and every hypothesis line
    next to a counterexample in reports/paper/verdicts.json, against the case it describes, by rules and not by
    today's words: the hypotheses hold on the counterexample (decided again on its printed case); a line saying an
    injection is not identically zero names agents whose eq. (10) injection is not; 'non-root' never stands next
    to an attack on a root, 'on a root' never next to one on no root; a summary saying 'exact' rests on more than a
    numeric decision; and no rounding residue (1e-16) is printed where a value is exact."""
    from theorems import get_claim

    doc = json.loads(COMMITTED.read_text())
    broken = []
    for verdict in doc["claims"]:
        claim = get_claim(verdict["claim"])
        seen = set()
        for where, text, case, decided_by in _report_lines(verdict, claim):
            key = (text, json.dumps(case, sort_keys=True), decided_by)
            if key in seen:
                continue
            seen.add(key)
            broken += _broken_rules(where, text, case, decided_by, claim)
    assert not broken, "\n".join(broken)


def test_the_walk_catches_a_false_line() -> None:
    """The rules fail where they should: an injection called nonzero next to B = 0, 'non-root' next to a root,
    'exact' on a numeric decision, and a printed 1e-16."""
    from theorems import get_claim

    claim = get_claim("theorem-2.2")
    zero = {"agents": {"A": [[0.5]], "B": [[0.0]]}, "graph": {"edges": [[1, 2]]}, "gain": {"K": [[0.0]], "c": 4.0},
            "attack": [{"agent": 1, "channel": "sensor", "signal": "const"}]}
    assert _broken_rules("w", "its injection is not identically zero (exact)", zero, "hypothesis", claim)
    assert _broken_rules("w", "an attack on a non-root node", zero, "exact", claim)  # agent 1 is the root
    assert not _broken_rules("w", "an attack on a root node", zero, "exact", claim)
    on_two = {**zero, "graph": {"edges": [[1, 2]]}, "attack": [{"agent": 2, "channel": "sensor", "signal": "const"}]}
    assert _broken_rules("w", "an attack on a root node", on_two, "exact", claim)  # agent 2 is no root
    assert not _broken_rules("w", "IMP with S(k) = 0 / not on a root node (some reading)", on_two, "exact", claim)
    assert not _broken_rules("w", "on a non-root node: no compromised agent (Def. 2) is a root", on_two, "exact", claim)
    assert _broken_rules("w", "deviates exactly as much", None, "numeric (steady-state gains)", claim)
    assert _broken_rules("w", "real parts <= 1.57e-16", None, "exact", claim)
    assert not _broken_rules("w", "real parts <= 0, the largest exactly 0", None, "exact", claim)


def test_a_claim_with_a_setting_shows_it_and_where_each_counterexample_stands() -> None:
    from theorems import DEFAULT_PAPER, get_claim, get_paper, run_claim

    paper = get_paper(DEFAULT_PAPER)
    v = run_claim(get_claim("remark-3"), examples=0)
    text = "\n".join(paper_report._claim_section(v, paper, set()))
    assert "**The text's setting** (ranks the counterexamples, filters none): A marginally stable" in text
    assert "| counterexample from | failure kind | setting | summary |" in text
    rows = [line for line in text.splitlines() if line.startswith("| ") and "deviates" in line]
    assert any("| in the text's setting |" in r for r in rows) and any("outside the text's setting" in r for r in rows)
    assert f"({v.evidence['counterexamples'][0]['kind']}, from " in text and "; in the text's setting)" in text


def test_a_random_attack_counterexample_is_drawn_long_enough_for_its_growth_to_show() -> None:
    """A random-attack counterexample's figure runs RANDOM_FIGURE_STEPS (one realization, said so in the title);
    a deterministic one runs FIGURE_STEPS."""
    from types import SimpleNamespace

    base = {"agents": {"A": [[1.0]], "B": [[1.0]]}, "graph": {"edges": [[1, 2]]}, "gain": {"K": [[0.5]], "c": 1.0}}
    noisy = SimpleNamespace(id="x", counterexample={**base, "attack": [{"agent": 1, "signal": "random"}]})
    steady = SimpleNamespace(id="x", counterexample={**base, "attack": [{"agent": 1, "signal": "const"}]})
    long, short = paper_report._counterexample_job(noisy), paper_report._counterexample_job(steady)
    assert long.case["run"]["steps"] == paper_report.RANDOM_FIGURE_STEPS > 10 * paper_report.FIGURE_STEPS
    assert "one realization" in long.title and "one realization" not in short.title
    assert short.case["run"]["steps"] == paper_report.FIGURE_STEPS


def test_a_claims_own_figure_is_a_job_of_its_claim_and_may_draw_nothing(tmp_path: Path) -> None:
    from reports.paper_report import FigureJob, figure_jobs, figure_png
    from theorems import DEFAULT_PAPER, get_paper
    from verify import Verdict

    doc = json.loads(COMMITTED.read_text())
    verdicts = [Verdict.from_json(c) for c in doc["claims"] if c["claim"] in ("remark-3", "theorem-4")]
    generic, own = figure_jobs(verdicts, get_paper(DEFAULT_PAPER))[:2]  # in the order of the verdicts
    assert (own.name, own.claim, own.paper) == ("counterexample-remark-3.png", "remark-3", DEFAULT_PAPER)
    assert generic.name == "counterexample-theorem-4.png" and generic.claim is None  # the engine's trajectories
    assert figure_png(own)[:8] == b"\x89PNG\r\n\x1a\n"
    paper = tmp_path / "nothing.py"
    paper.write_text(
        "from theorems import Claim, Outcome, Paper\n"
        "from verify import Status\n"
        "C = Claim(id='n', where='w', statement='s', hypotheses=(), check=lambda n: Outcome(Status.REFUTED, 'n'),\n"
        "          paper_instances=list, strategy=None, method='m', prepare=lambda c: c['n'], to_case=lambda n: {'n': n},\n"
        "          figure=lambda n: None)\n"
        "PAPER = Paper('nothing', 't', ('n',), lambda: {'n': C}, validate=lambda spec, source: None)\n")
    assert figure_png(FigureJob("counterexample-n.png", "", {"n": 1}, "n", str(paper))) == b""  # nothing helps: none


#: The versions of the libraries that shape the committed report (``reports/paper``), as the report's run log
#: names them, written when it was last regenerated: with these installed the main job writes it byte for byte.
COMMITTED_VERSIONS = Path(__file__).with_name("committed_report_versions.json")


@pytest.mark.slow
def test_the_main_job_writes_the_committed_report_again(tmp_path: Path) -> None:
    """``dmas-verify report`` at its default settings (a local cluster of 2 workers) writes the files git tracks under
    ``reports/paper``: byte for byte where the libraries are the ones the committed report was made with, and the
    same verdict for every claim under any others (a newer hypothesis draws other search cases)."""
    import subprocess

    from reports.cli import main

    root = Path(__file__).resolve().parents[2]
    out = tmp_path / "paper"
    assert main(["report", "--out", str(out), "--quiet"]) == 0
    listed = subprocess.run(["git", "ls-files", "reports/paper"], cwd=root, capture_output=True, text=True, check=True)
    tracked = sorted(Path(line).relative_to("reports/paper") for line in listed.stdout.splitlines())
    assert tracked == sorted(p.relative_to(out) for p in out.rglob("*") if p.is_file() and p.name != paper_report.RUN_LOG)
    made_with = json.loads(COMMITTED_VERSIONS.read_text())
    here = {name: v for name, v in json.loads((out / paper_report.RUN_LOG).read_text())["versions"].items()
            if name != "dmas-verify"}
    if here == made_with:
        for name in tracked:
            assert (out / name).read_bytes() == (root / "reports" / "paper" / name).read_bytes(), name
    ours, committed = (json.loads((folder / "verdicts.json").read_text())["claims"] for folder in (out, root / "reports" / "paper"))
    assert [(v["claim"], v["status"]) for v in ours] == [(v["claim"], v["status"]) for v in committed]
