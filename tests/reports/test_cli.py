"""The command line: simulate's outputs and the one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from case_files import CASE_FILES, EXAMPLES, SCENARIOS
from reports.cli import main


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
    assert main(["simulate", str(SCENARIOS / "auv-attack-3.toml"), "--plot", str(out)]) == 0
    _png_is_a_real_figure(out)
    summary = capsys.readouterr().out
    assert "5 agents" in summary and "from step 61: sin actuator attack on agent 3" in summary
    assert not list(tmp_path.glob(".*.tmp"))


def test_simulate_json_prints_every_trajectory(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", str(SCENARIOS / "oscillator-attack-3-compensated.toml"), "--json"]) == 0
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
    assert main(["certify", str(SCENARIOS / "oscillator-attack-3-compensated.toml"), "--out", str(out)]) == 0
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


CERTIFY_PAPER = """
from theorems import Paper
from theorems.stated_ranges import CRange, StatedRanges
from verify import Status, Verdict


def checks(checked):
    return [Verdict(Status.REFUTED, "planted-check", "check", f"{checked.design.graph.n} agents", {})]


def ranges(case, window):
    return StatedRanges((CRange("planted range", 1.0, 2.0),))


PAPER = Paper("planted-certify", "planted", (), dict, design_checks=checks, check_advice={"planted-check": "planted advice"},
              stated_ranges=ranges)
"""


def test_certify_takes_another_papers_checks_advice_and_ranges_with_paper(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    paper = tmp_path / "planted_paper.py"
    paper.write_text(CERTIFY_PAPER)
    design = SCENARIOS / "oscillator-attack-3-compensated.toml"
    assert main(["certify", str(design), "--json", "--paper", str(paper)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [c["check"] for c in doc["checks"]] == ["dare", "consensus", "sync-region", "compensator", "planted-check",
                                                   "hinf"]  # in place of theorem-5-conditions, before hinf
    out = tmp_path / "cert.md"
    assert main(["certify", str(design), "--paper", str(paper), "--region", "c=0.5:3", "--out", str(out)]) == 0
    text = out.read_text()
    assert "*What to change:* planted advice" in text and "Theorem 5" not in text
    _png_is_a_real_figure(tmp_path / "cert-parameters.png")
    assert main(["certify", str(design), "--paper", "no-such-paper"]) == 2
    assert capsys.readouterr().err.startswith("dmas-verify: error: --paper: ")


def test_the_description_names_the_default_paper_from_the_registry(capsys: pytest.CaptureFixture[str]) -> None:
    from theorems import DEFAULT_PAPER

    with pytest.raises(SystemExit):
        main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"(default paper: {DEFAULT_PAPER})" in text and "Mustafa" not in text


def test_report_rejects_bad_options(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["report", "--examples", "-1", "--out", str(tmp_path / "r")]) == 2
    afile = tmp_path / "file"
    afile.write_text("x")
    assert main(["report", "--out", str(afile)]) == 2
    assert main(["report", "--workers", "0", "--out", str(tmp_path / "r")]) == 2
    assert main(["report", "--scheduler", "", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 4 and "--examples" in err and "--out" in err
    assert "--workers: expected an integer >= 1; found 0" in err and "--scheduler: expected" in err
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


def test_save_keeps_one_search_counterexample_per_new_kind(tmp_path: Path) -> None:
    from dataclasses import replace
    from types import SimpleNamespace

    from reports.cli import _save_counterexamples
    from theorems import DEFAULT_PAPER, corpus, get_paper

    paper = replace(get_paper(DEFAULT_PAPER), corpus=tmp_path)
    found = [{"source": "paper: Example 1", "kind": "unbounded", "summary": "s", "case": {"n": 1}},
             {"source": "search (seed 0)", "kind": "unbounded", "summary": "s", "case": {"n": 2}},
             {"source": "search (seed 0)", "kind": "not-small", "summary": "s", "case": {"n": 3}},
             {"source": "search (seed 0)", "kind": "not-small", "summary": "s", "case": {"n": 4}}]
    verdict = SimpleNamespace(id="theorem-5", evidence={"counterexamples": found})
    saved = _save_counterexamples([verdict], paper)
    assert [corpus.entries("theorem-5", tmp_path)[0].case] == [{"n": 3}] and len(saved) == 1
    assert _save_counterexamples([verdict], paper) == []  # stored already


# ----------------------------------------------------------------- issue 10: users' own claims
CLAIMS_FILE = EXAMPLES / "claims" / "consensus_claims.py"


@pytest.mark.slow
def test_a_users_claims_file_goes_through_claims_check_and_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """examples/claims end to end: the true claim holds (no counterexample), the false one is refuted with a
    minimal case that check --case refutes again; the report is written for that paper."""
    assert main(["claims", "--paper", str(CLAIMS_FILE), "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert listed["paper"] == "consensus-examples"
    assert [c["id"] for c in listed["claims"]] == ["consensus-on-spanning-trees", "average-consensus"]
    assert main(["check", "consensus-on-spanning-trees", "consensus-examples/average-consensus", "--paper",
                 str(CLAIMS_FILE), "--examples", "20", "--json"]) == 0
    true, false = json.loads(capsys.readouterr().out)["claims"]
    assert true["status"] == "holds" and not true["evidence"]["counterexamples"]
    assert false["status"] == "refuted"
    smallest = false["evidence"]["counterexamples"][0]
    assert smallest["case"]["graph"]["agents"] == 2  # shrunk to two agents
    case = tmp_path / "refuting.json"
    case.write_text(json.dumps(smallest["case"]))
    assert main(["check", "average-consensus", "--paper", str(CLAIMS_FILE), "--case", str(case), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["claims"][0]["status"] == "refuted"
    out = tmp_path / "report"
    rc = main(["report", "--paper", str(CLAIMS_FILE), "--out", str(out), "--examples", "5", "--quiet"])
    assert rc == 0, capsys.readouterr().err
    capsys.readouterr()
    text = (out / "paper-verification.md").read_text()
    assert text.startswith("# Two consensus claims, verified")
    assert [c["status"] for c in json.loads((out / "verdicts.json").read_text())["claims"]] == ["holds", "refuted"]


@pytest.mark.parametrize("spec", ["no-such-paper", "no_such_module.claims", "missing.py"])
def test_an_unknown_paper_is_one_line_exit_2(spec: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["claims", "--paper", spec]) == 2
    assert _one_error_line(capsys.readouterr().err).startswith(f"dmas-verify: error: --paper: paper {spec!r}: expected")


def test_a_claims_file_that_fails_to_import_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    broken = tmp_path / "broken.py"
    broken.write_text("import no_such_module_anywhere\n")
    assert main(["check", "x", "--paper", str(broken)]) == 2
    assert "ModuleNotFoundError" in _one_error_line(capsys.readouterr().err)


BUGGY_PAPER = '''from hypothesis import strategies as st

from theorems.api import Claim, Instance, Outcome, Paper, Status


def check(n):
    """n divides 12."""
    return Outcome(Status.PROVED if 12 % n == 0 else Status.REFUTED, f"n = {n}")


def numbers():
    return st.integers(0, 5).map(lambda n: {"n": n})


def drawn():
    return st.integers(0, 5).map(lambda n: {"n": n // (n - n)})


NUMBERS = {"prepare": lambda case: case["n"], "to_case": lambda n: {"n": n}}
CLAIMS = (
    Claim(id="divides", statement="n divides 12", check=check, paper_instances=lambda: [Instance("n = 0", {"n": 0})],
          **NUMBERS),
    Claim(id="searched", statement="n divides 12", check=check, strategy=numbers, **NUMBERS),
    Claim(id="drawn", statement="n divides 12", check=check, strategy=drawn, **NUMBERS),
)
PAPER = Paper(id="buggy", title="buggy", catalogue=tuple(c.id for c in CLAIMS), claims=lambda: {c.id: c for c in CLAIMS})
'''


@pytest.mark.parametrize(("claim", "workers", "phase", "line", "source"), [
    ("divides", "1", "check", 8, "12 % n"),
    ("searched", "1", "check", 8, "12 % n"),
    ("searched", "2", "check", 8, "12 % n"),  # raised in a Dask worker process: the traceback crosses as text
    ("drawn", "1", "strategy", 16, "n // (n - n)"),
])
def test_an_exception_in_a_users_paper_file_is_their_error_with_its_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], claim: str, workers: str, phase: str, line: int, source: str
) -> None:
    paper = tmp_path / "buggy.py"
    paper.write_text(BUGGY_PAPER)
    assert main(["check", claim, "--paper", str(paper), "--examples", "10", "--workers", workers]) == 2
    err = capsys.readouterr().err
    assert f'File "{paper}", line {line}' in err and source in err
    assert err.rstrip().splitlines()[-1] == (f"dmas-verify: error in your paper file {paper}: claim {claim!r}, {phase}: "
                                             f"ZeroDivisionError: integer {'modulo' if phase == 'check' else 'division or modulo'} "
                                             "by zero")
    assert "bug in dmas-verify" not in err


def test_an_exception_in_a_users_claims_loader_names_the_loader(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    paper = tmp_path / "loader.py"
    paper.write_text("from theorems.api import Paper\n\n\ndef claims():\n    return {c.id: c for c in CLAIMS}\n\n\n"
                     "PAPER = Paper(id='loader', title='loader', catalogue=('a',), claims=claims)\n")
    for command in (["claims"], ["check", "a"]):
        assert main([*command, "--paper", str(paper)]) == 2
        err = capsys.readouterr().err
        assert f'File "{paper}", line 5, in claims' in err
        assert err.rstrip().splitlines()[-1] == (f"dmas-verify: error in your paper file {paper}: claims() loader: "
                                                 "NameError: name 'CLAIMS' is not defined")


def test_an_exception_in_this_suites_own_paper_stays_an_internal_error(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import dataclasses

    import theorems.papers.mustafa_modares as ours

    def broken(inst: object) -> None:
        raise RuntimeError("kaput")

    found = tuple(dataclasses.replace(c, check=broken) if c.id == "lemma-1" else c for c in ours._found())
    monkeypatch.setattr(ours, "_found", lambda: found)
    assert main(["check", "lemma-1", "--examples", "0"]) == 3
    err = _one_error_line(capsys.readouterr().err)
    assert "internal error (PaperCodeError: claim 'lemma-1', check: RuntimeError: kaput)" in err and "bug in dmas-verify" in err


def test_a_mistyped_claim_id_gets_the_closest_ids(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "exmaple-1", "--examples", "0"]) == 2
    assert _one_error_line(capsys.readouterr().err).rstrip().endswith("; did you mean 'example-1'?")
    assert main(["claims", "--paper", "mustafa-modars"]) == 2
    assert _one_error_line(capsys.readouterr().err).rstrip().endswith("; did you mean 'mustafa-modares'?")


@pytest.mark.slow
def test_bare_and_namespaced_ids_of_this_paper_agree(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "lemma-1", "mustafa-modares/lemma-1", "--examples", "0", "--json"]) == 0
    bare, namespaced = json.loads(capsys.readouterr().out)["claims"]
    assert bare["status"] == namespaced["status"] and bare["claim"] == namespaced["claim"] == "lemma-1"


# ----------------------------------------------------------------- issue 9: hostile input
_BASE = '[agents]\nmodel = "oscillator"\n[graph]\nname = "path:3"\n[gain]\nK = [[1, 0]]\n'
_LEADER = '[agents]\nmodel = "auv-diving"\n[graph]\nname = "path:3"\n[gain]\nQ = "identity"\nR = "identity"\nc = 1\n'


def _one_error_line(err: str) -> str:
    assert err.count("\n") == 1 and err.startswith("dmas-verify: error: "), err
    assert "Traceback" not in err
    return err


@pytest.mark.parametrize(
    ("name", "data", "names"),
    [
        ("c400.toml", (_BASE + "c = 1e400\n").encode(), "gain.c: expected a magnitude"),
        ("ctiny.toml", (_BASE + "c = 1e-999999999\n").encode(), "gain.c: expected a magnitude"),
        ("chuge.toml", (_BASE + "c = 1e999999999\n").encode(), "gain.c: expected a magnitude"),
        ("weight.toml", (_BASE.replace('name = "path:3"', "edges = [[1, 2, 1" + "0" * 400 + "], [2, 3]]") + "c = 1\n").encode(),
         "graph.edges[1][3]: expected an integer of at most 300 digits"),
        ("ff.toml", b"\xff[agents]\n", "ff.toml: expected UTF-8 text"),
        ("latin1.toml", b"# caf\xe9\n" + (_BASE + "c = 1\n").encode(), "latin1.toml: expected UTF-8 text"),
        ("utf16.toml", (_BASE + "c = 1\n").encode("utf-16"), "utf16.toml: expected UTF-8 text"),
        ("model-list.toml", (_BASE.replace('"oscillator"', "[]") + "c = 1\n").encode(), "agents.model: expected one of"),
        ("model-table.toml", (_BASE.replace('"oscillator"', "{}") + "c = 1\n").encode(), "agents.model: expected one of"),
        ("deep.toml", b"x = " + b"[" * 5000 + b"]" * 5000 + b"\n", "deep.toml: expected tables and lists nested"),
        ("sup2.toml", (_BASE.replace("path:3", "path:\u00b2") + "c = 1\n").encode(), "graph.name: expected one of"),
        ("r1e22.toml", (_BASE.replace("path:3", "random:1e22") + "c = 1\n").encode(), "graph.name: expected one of"),
        ("digits.toml", (_BASE + "c = " + "9" * 5000 + "\n").encode(), "digits.toml: expected integers of at most 300 digits"),
        ("top.json", b"[1, 2, 3]", "top.json: expected a table at the top level"),
        ("nan-seed.json", b'{"agents": {"model": "oscillator"}, "graph": {"name": "path:3", "seed": NaN}, '
         b'"gain": {"K": [[1, 0]], "c": 1}}', "graph.seed: expected only beside"),
        ("seed-edges.toml", (_BASE.replace('name = "path:3"', "edges = [[1, 2], [2, 3]]\nseed = 3") + "c = 1\n").encode(),
         "graph.seed: expected only beside"),
        ("agents-name.toml", (_BASE.replace('name = "path:3"', 'name = "path:3"\nagents = 3') + "c = 1\n").encode(),
         "graph.agents: expected only beside edges"),
        ("listeners.toml", (_LEADER + "[leader]\nlisteners = [1, 1]\n").encode(), "leader.listeners: expected each follower once"),
        ("sign.toml", (_LEADER + "[leader]\nlisteners = [1]\nsign = true\n").encode(), "leader.sign: expected 1"),
    ],
)
@pytest.mark.parametrize("command", ["simulate", "certify"])
def test_hostile_files_are_one_line_exit_2_and_nothing_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, data: bytes, names: str, command: str
) -> None:
    case = tmp_path / name
    case.write_bytes(data)
    out = tmp_path / ("out.png" if command == "simulate" else "out.md")
    option = "--plot" if command == "simulate" else "--out"
    assert main([command, str(case), option, str(out)]) == 2
    err = _one_error_line(capsys.readouterr().err)
    assert f"dmas-verify: error: {names}" in err or names in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


@pytest.mark.parametrize("path", ["/dev/zero", "FIFO", "FOLDER"])
def test_only_regular_files_are_read_no_hang(tmp_path: Path, capsys: pytest.CaptureFixture[str], path: str) -> None:
    import os

    if path == "FIFO":
        path = str(tmp_path / "case.toml")
        os.mkfifo(path)
    elif path == "FOLDER":
        path = str(tmp_path / "case.toml")
        os.mkdir(path)
    assert main(["simulate", path]) == 2
    err = _one_error_line(capsys.readouterr().err)
    assert f"error: {path}: expected a regular file; found " in err


@pytest.mark.parametrize("command", ["certify", "simulate"])
def test_an_output_path_that_is_a_folder_is_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str
) -> None:
    folder = tmp_path / "X"
    folder.mkdir()
    option = "--out" if command == "certify" else "--plot"
    assert main([command, str(EXAMPLES / "example-1.toml"), option, str(folder)]) == 2
    err = _one_error_line(capsys.readouterr().err)
    assert f"{option}: expected a file path; found the folder" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["X"] and not any(folder.iterdir())


def test_certify_refuses_a_figure_path_that_is_a_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "cert-region.png").mkdir()
    assert main(["certify", str(EXAMPLES / "example-1.toml"), "--out", str(tmp_path / "cert.md")]) == 2
    assert "--out (its figure): expected a file path" in _one_error_line(capsys.readouterr().err)
    assert not (tmp_path / "cert.md").exists()


def test_plot_without_recorded_states_names_run_record(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    case = tmp_path / "gamma.toml"
    case.write_text(_BASE + 'c = 1\n[run]\nsteps = 5\nrecord = ["Gamma"]\n')
    out = tmp_path / "o.png"
    assert main(["simulate", str(case), "--plot", str(out)]) == 2
    err = _one_error_line(capsys.readouterr().err)
    assert err.startswith('dmas-verify: error: run.record: expected "x" among the recorded fields')
    assert not out.exists()


def test_help_says_existing_files_are_replaced(capsys: pytest.CaptureFixture[str]) -> None:
    for command in ("simulate", "certify"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        assert "replaced" in " ".join(capsys.readouterr().out.split())


def test_an_unexpected_exception_is_one_internal_error_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import reports.cli as cli

    def broken(case: object) -> None:
        raise RuntimeError("kaput\nsecond line")

    monkeypatch.setattr(cli, "simulate", broken)
    assert main(["simulate", str(EXAMPLES / "example-1.toml")]) == cli.EXIT_INTERNAL == 3
    err = _one_error_line(capsys.readouterr().err)
    assert err.startswith("dmas-verify: error: internal error (RuntimeError: kaput second line); this is a bug")
    assert "report it" in err


def test_keyboard_interrupt_stays_130(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    import reports.cli as cli

    def interrupted(case: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "simulate", interrupted)
    assert main(["simulate", str(EXAMPLES / "example-1.toml")]) == 130
    assert capsys.readouterr().err == "dmas-verify: interrupted\n"


_MUTATIONS = ["1e400", "1e-999999999", "-1", "0", "[]", "{}", "true", '"x"', "nan", "inf", "[[1, 2], [3]]", "9" * 400,
              '"path:\u00b2"', '"random:1e22"', "[1, 1]", "1e300", '"identity"', "[[[[[1]]]]]", "{ a = 1 }"]
_INSERTS = ["seed = 3", "agents = 4", "frequency = 2", "phase = 1", "vector = [1]", "sign = true", "listeners = [1, 1]",
            "weights = [1e30]", 'record = ["Gamma"]', "colour = 1", "[extra]", "\u00e9 = 1", "x = " + "[" * 3000]


@pytest.mark.slow
def test_mutated_case_files_never_give_a_traceback(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Mutated examples through the CLI entry point: exit 0, or exit 2 with one line and no file."""
    import contextlib
    import io

    from hypothesis import given, settings
    from hypothesis import strategies as st

    examples = CASE_FILES

    @st.composite
    def mutated(draw: st.DrawFn) -> str:
        lines = draw(st.sampled_from(examples)).read_text().splitlines()
        for _ in range(draw(st.integers(1, 3))):
            k = draw(st.integers(0, len(lines) - 1))
            op = draw(st.sampled_from(["value", "delete", "insert", "bytes"]))
            if op == "value" and "=" in lines[k]:
                lines[k] = lines[k].split("=")[0] + "= " + draw(st.sampled_from(_MUTATIONS))
            elif op == "delete":
                del lines[k]
                lines = lines or [""]
            elif op == "insert":
                lines.insert(k, draw(st.sampled_from(_INSERTS)))
            else:
                lines[k] = draw(st.text(max_size=20))
        return "\n".join(line.replace("steps = ", "steps = 3 # ") for line in lines)

    @settings(max_examples=60, deadline=None, database=None)
    @given(mutated())
    def run(text: str) -> None:
        folder = tmp_path_factory.mktemp("m")
        case = folder / "case.toml"
        case.write_text(text, encoding="utf-8", errors="surrogateescape")
        out = folder / "out.png"
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            rc = main(["simulate", str(case), "--plot", str(out)])
        assert rc in (0, 2), err.getvalue()
        if rc == 2:
            _one_error_line(err.getvalue())
            assert not out.exists()

    run()


def test_certify_publishes_figure_and_markdown_together_or_not_at_all(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from reports import figures

    def broken(fig: object) -> object:
        def write(handle: object) -> None:
            raise OSError(28, "No space left on device")
        return write

    monkeypatch.setattr(figures, "figure_writer", broken)
    out = tmp_path / "cert.md"
    assert main(["certify", str(EXAMPLES / "example-1.toml"), "--out", str(out)]) != 0
    assert not out.exists() and not (tmp_path / "cert-region.png").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no temporary file left either
    capsys.readouterr()


def test_publish_together_undoes_the_first_rename_when_the_second_fails(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import os

    from reports import files

    real = os.replace
    calls = []

    def second_fails(src: str, dst: object) -> None:
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(5, "Input/output error")
        real(src, dst)

    monkeypatch.setattr(files.os, "replace", second_fails)
    with pytest.raises(OSError):
        files.publish_together([(tmp_path / "a.png", lambda h: h.write(b"png")), (tmp_path / "a.md", lambda h: h.write(b"md"))])
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------- issue 12: check on Dask
@pytest.mark.slow
def test_check_on_a_dask_cluster_gives_the_serial_verdicts_even_when_a_worker_dies(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A scheduler and two worker processes started here; one worker is killed once the first
    shard is back; the verdicts are those of --workers 1 (the killed worker's task runs again)."""
    from dask_cluster import cluster_losing_a_worker
    from planted_claims import planted_paper, without_seconds

    spec = planted_paper(tmp_path)
    argv = ["check", "below-900", "below-2000", "--paper", spec, "--examples", "1000", "--seed", "4", "--json"]
    assert main(argv + ["--workers", "1"]) == 0
    serial = without_seconds(json.loads(capsys.readouterr().out))
    with cluster_losing_a_worker() as (address, killed):
        assert main(argv + ["--scheduler", address]) == 0
    assert killed == [True]
    assert without_seconds(json.loads(capsys.readouterr().out)) == serial
    assert [c["status"] for c in serial["claims"]] == ["refuted", "holds"]


def test_every_claim_checks_an_attack_free_case_without_an_internal_error(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A valid case outside a claim's hypotheses (no attack, no compensator, 4 agents) is vacuous or decided, never
    an internal error: a conclusion that presupposes its hypotheses is not evaluated there."""
    from theorems import DEFAULT_PAPER, get_paper

    case = tmp_path / "free.toml"
    case.write_text('[agents]\nmodel = "oscillator"\n[graph]\nname = "path:4"\n[gain]\nQ = "identity"\nR = "identity"\nc = 0.8\n')
    for claim_id in get_paper(DEFAULT_PAPER).catalogue:
        rc = main(["check", claim_id, "--case", str(case), "--json"])
        out, err = capsys.readouterr()
        assert rc in (0, 1), (claim_id, err)
        assert json.loads(out)["claims"][0]["status"] in {"proved", "holds", "refuted", "vacuous", "inconclusive"}, claim_id


@pytest.mark.parametrize("argv", [["claims", "--json"], ["simulate", str(EXAMPLES / "example-1.toml"), "--json"]])
def test_a_closed_stdout_ends_quietly_with_141(argv: list[str]) -> None:
    import reports.cli as cli

    # the reader closes the pipe before the command writes (its imports alone take longer)
    proc = subprocess.Popen([sys.executable, "-m", "reports.cli", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == cli.EXIT_CLOSED_PIPE == 141
    assert err == ""


@pytest.mark.parametrize(
    ("region", "expected"),
    [
        ("c=1", "--region: expected c=LO:HI; found 'c=1'"),
        ("c=2:1", "--region: expected LO < HI in c=LO:HI; found 'c=2:1'"),
        ("theta=0:1", "--region: expected c=LO:HI[,theta=LO:HI] with numbers LO < HI (c at part 1); found 'theta=0:1'"),
        ("c=a:b", "--region: expected decimal or p/q numbers"),
        ("c=0:1e99999", "--region: expected decimal or p/q numbers"),
        ("c=0:1,foo=1:2", "(theta at part 2); found 'c=0:1,foo=1:2'"),
        ("c=0:1,theta=0:1,c=2:3", "(nothing more at part 3)"),
        ("c=0:1,theta=0:1", "--region: expected theta=LO:HI only for a design with a [compensator]; found none"),
        ("c=0:1 --region-tolerance 0", "--region-tolerance: expected a share strictly between 0 and 1; found '0'"),
        ("c=0:1 --region-tolerance x", "--region-tolerance: expected a share strictly between 0 and 1; found 'x'"),
    ],
)
def test_a_bad_region_is_one_line_exit_2(region: str, expected: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cert.md"
    region, *more = region.split(" ")
    argv = ["certify", str(SCENARIOS / "oscillator-attack-3.toml"), "--region", region, *more, "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("dmas-verify: error: --region") and expected in err
    assert "Traceback" not in err and not out.exists()


def test_certify_region_json_and_markdown(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    design = SCENARIOS / "oscillator-attack-3-compensated.toml"
    assert main(["certify", str(design), "--json"]) == 0
    assert "region" not in json.loads(capsys.readouterr().out)  # the contract without --region is unchanged
    out = tmp_path / "cert.md"
    assert main(["certify", str(design), "--json", "--region", "c=0:8", "--out", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [c["check"] for c in doc["checks"]][:2] == ["dare", "consensus"]
    regions = {r["check"]: r for r in doc["region"]["regions"]}
    assert list(regions) == ["consensus", "compensator", "compensator-disagreement"]
    consensus = regions["consensus"]
    assert consensus["endpoints"] == "exact" and consensus["stable"].startswith("c in (0, 5.464")
    assert all(p["status"] in ("proved", "refuted", "inconclusive") and {"low", "high"} <= set(p["c"])
               for p in consensus["intervals"])
    assert regions["compensator"]["stable"] == "no c in the window"
    text = out.read_text()
    assert "## Certified regions" in text and "![certified region](cert-parameters.png)" in text
    _png_is_a_real_figure(tmp_path / "cert-parameters.png")
    _png_is_a_real_figure(tmp_path / "cert-region.png")


def test_certify_region_in_c_and_theta_prints_shares(capsys: pytest.CaptureFixture[str]) -> None:
    design = SCENARIOS / "oscillator-attack-3-compensated.toml"
    assert main(["certify", str(design), "--region", "c=0:6,theta=0.2:0.4", "--region-tolerance", "0.05"]) == 0
    lines = capsys.readouterr().out.splitlines()
    region = [line for line in lines if line.startswith("region compensator-disagreement:")]
    assert len(region) == 1 and "proved" in region[0] and "boxes" in region[0] and "not reached" not in region[0]
    undecided = float(region[0].split("inconclusive ")[1].split(" %")[0])
    assert 0 < undecided <= 5
    assert any(line.startswith("region consensus: c in (0, 5.464") for line in lines)


def test_certify_and_check_write_certificates_into_the_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "certs"
    assert main(["certify", str(EXAMPLES / "example-1.toml"), "--certificates", str(folder)]) == 0
    (path,) = folder.iterdir()
    assert path.name.startswith("consensus--") and path.name.endswith("-examples-example-1-toml.json")  # the slug
    doc = json.loads(path.read_text())
    assert doc["statement"]["id"] == "consensus" and doc["verdict"] == "proved" and doc["steps"]
    assert "1 certificate(s) written" in capsys.readouterr().err
    assert main(["check", "lemma-1", "--examples", "0", "--certificates", str(folder)]) == 0
    names = sorted(p.name for p in folder.iterdir())
    assert sum(n.startswith("lemma-1--") for n in names) == 3  # the paper's three digraphs, all proved
    first = (folder / names[-1]).read_bytes()
    assert main(["check", "lemma-1", "--examples", "0", "--certificates", str(folder)]) == 0
    assert (folder / names[-1]).read_bytes() == first  # the same bytes again
    assert not [p for p in folder.iterdir() if p.name.startswith(".")]  # no temporary files left


def test_a_bad_certificates_folder_is_one_line_exit_2_before_any_work(tmp_path: Path,
                                                                      capsys: pytest.CaptureFixture[str]) -> None:
    afile = tmp_path / "file"
    afile.write_text("x")
    assert main(["certify", str(EXAMPLES / "example-1.toml"), "--certificates", str(afile)]) == 2
    assert main(["check", "lemma-1", "--certificates", str(tmp_path / "no" / "such")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and all(line.startswith("dmas-verify: error: --certificates: expected a folder") for line in err)
