"""reports.certificate_files: names, atomic deterministic files, the report's count, and recheck against
the checker's API (a stand-in ``checker`` module: the real one is the checker/ package of its own branch)."""

from __future__ import annotations

import io
import json
import sys
import types
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

import reports.certificate_files as cf
from case_files import EXAMPLES
from reports.cli import main
from sim import load_case, read_spec
from verify import Status, Verdict
from verify.certificates import consensus_witness, document, to_bytes
from verify.certify import certify


def _doc(claim: str = "lemma-2", instance: str = "paper: Example 1", complete: bool = True) -> dict[str, Any]:
    return {"format": "dmas-verify certificate", "version": 1,
            "statement": {"kind": "quadratic-form", "id": claim, "paper": "p", "instance": instance, "reading": None},
            "verdict": "refuted", "case": {}, "values": {}, "derived_by": {}, "method": "m",
            "steps": [{"step": "witness"}] if complete else [], "rests_on_engine": [] if complete else ["all of it"]}


def test_names_are_unique_in_order() -> None:
    docs = [_doc(instance="a b"), _doc(instance="a-b"), _doc(instance="A B"), _doc(claim="lemma-1", instance="a b")]
    assert [n for n, _ in cf.named(docs)] == ["lemma-2--a-b.json", "lemma-2--a-b-2.json", "lemma-2--a-b-3.json",
                                             "lemma-1--a-b.json"]


def test_certify_certificates_are_the_consensus_checks_only() -> None:
    written = read_spec(EXAMPLES / "example-1.toml")
    case = load_case(EXAMPLES / "example-1.toml")
    checks = certify(case)
    docs = cf.check_certificates(case, written, checks, "examples/example-1.toml")
    assert [d["statement"]["id"] for d in docs] == ["consensus"]
    undecided = [Verdict(Status.INCONCLUSIVE, "consensus", "check", "not decided")]
    assert cf.check_certificates(case, written, undecided, "x") == []


def test_a_certificate_carries_the_case_as_written_and_the_checker_rederives_it(tmp_path: Path) -> None:
    """A weight no float carries (0.1000000000000000000001) stays exact in the certificate's case, so the
    checker's own reading of the case agrees with the engine's values."""
    import checker

    path = tmp_path / "exact.toml"
    path.write_text('agents = { A = [[0.5]], B = [[1]] }\ngraph = { edges = [[1, 2, 0.1000000000000000000001], [2, 1]] }\n'
                    'gain = { K = [[1]], c = 0.5 }\n')
    written, case = read_spec(path), load_case(path)
    (doc,) = cf.check_certificates(case, written, certify(case), str(path))
    assert doc["case"]["graph"]["edges"][0][2] == "0.1000000000000000000001"
    result = checker.check(doc)
    assert result.ok and result.values_rederived, result.reason


def test_files_are_written_atomically_sorted_and_byte_for_byte(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    case = load_case(EXAMPLES / "example-1.toml")
    doc = document(consensus_witness(case), "consensus", Status.PROVED, case.spec, "e.toml")
    calls: list[Path] = []
    real = cf.write_atomic

    def spy(path: Any, write: Any) -> None:
        calls.append(Path(path))
        real(path, write)

    monkeypatch.setattr(cf, "write_atomic", spy)
    folder = tmp_path / "certs"
    paths = cf.write_certificates(folder, [("b.json", doc), ("a.json", _doc())])
    assert paths == [folder / "a.json", folder / "b.json"] == calls  # every file through the one atomic path
    assert (folder / "b.json").read_bytes() == to_bytes(doc)
    assert sorted(p.name for p in folder.iterdir()) == ["a.json", "b.json"]  # no temporary files left


def test_a_failed_write_leaves_the_previous_certificate_whole(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    cf.write_certificates(tmp_path, [("a.json", _doc())])
    before = (tmp_path / "a.json").read_bytes()

    def broken(data: bytes) -> Any:
        def write(handle: Any) -> None:
            handle.write(data[:10])
            raise OSError("disk full")
        return write

    monkeypatch.setattr(cf, "_writer", broken)
    with pytest.raises(OSError, match="disk full"):
        cf.write_certificates(tmp_path, [("a.json", _doc(instance="other"))])
    assert (tmp_path / "a.json").read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]


def test_the_count_line_counts_complete_certificates_against_every_decided_instance() -> None:
    v = Verdict(Status.REFUTED, "lemma-2", "claim", "refuted",
                {"paper_instances": [{"instance": "a", "status": "refuted"}, {"instance": "b", "status": "proved"},
                                     {"instance": "c", "status": "inconclusive"}],
                 "corpus": [{"instance": "d", "status": "refuted"}]},
                certificates=(_doc(instance="a"), _doc(instance="b", complete=False),
                              {**_doc(instance="d"), "case": {"agents": {"model": "oscillator"}, "gain": {"Q": "identity"}},
                               "derived_by": {"A": "the named model 'oscillator'", "BK": "scipy's DARE gain of gain.Q, gain.R"}},
                              {**_doc(instance="f"), "case": {"graph": {"name": "path:4"}},
                               "derived_by": {"edges": "the named graph 'path:4' of the schema"}}))
    other = Verdict(Status.HOLDS, "remark-1", "claim", "holds", {"paper_instances": [{"instance": "e", "status": "proved"}]})
    line = cf.count_line([v, other])
    assert line.startswith("**Certificates:** 3 of 4 proved and refuted instances") and "1 more have one" in line
    assert "1 of them carry a value the checker takes as given" in line
    assert cf.certificate_links([v, other]) == {("lemma-2", "a"): "lemma-2--a.json", ("lemma-2", "b"): "lemma-2--b.json",
                                                ("lemma-2", "d"): "lemma-2--d.json", ("lemma-2", "f"): "lemma-2--f.json"}
    assert Verdict.from_json(v.to_json()) == v  # certificates are not part of the JSON nor of equality


@dataclass(frozen=True)
class _Result:
    ok: bool
    kind: str
    verdict: str
    failed_step: int | None
    reason: str
    complete: bool
    values_rederived: bool


@pytest.fixture
def stand_in_checker(monkeypatch: pytest.MonkeyPatch) -> types.ModuleType:
    """``checker`` with ``check_file(path) -> Result``: verified unless the file says ``"verdict": "bad"``."""
    module = types.ModuleType("checker")

    def check_file(path: str) -> _Result:
        doc = json.loads(Path(path).read_text())
        if doc["verdict"] == "bad":
            return _Result(False, doc["statement"]["kind"], "bad", 2, "Ltilde differs at (1, 1)", True, True)
        return _Result(True, doc["statement"]["kind"], doc["verdict"], None, "", not doc["rests_on_engine"],
                       not doc["derived_by"])

    module.check_file = check_file  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "checker", module)
    return module


def test_recheck_prints_one_line_each_and_exits_by_the_worst(tmp_path: Path, stand_in_checker: types.ModuleType) -> None:
    good, partial, bad, broken = (tmp_path / f"{n}.json" for n in ("good", "partial", "bad", "broken"))
    good.write_text(json.dumps(_doc()))
    partial.write_text(json.dumps({**_doc(complete=False), "derived_by": {"A": "named model"}}))
    bad.write_text(json.dumps({**_doc(), "verdict": "bad"}))
    broken.write_text("{not json")
    out, err = io.StringIO(), io.StringIO()
    assert cf.recheck([str(good), str(partial)], out, err) == cf.RECHECK_VERIFIED
    lines = out.getvalue().splitlines()
    assert lines[0] == f"{good}: verified (quadratic-form, refuted)"
    assert lines[1] == (f"{partial}: verified (quadratic-form, refuted); values: taken from the engine (named model / "
                        "DARE gain); not complete: rests partly on the engine")
    out = io.StringIO()
    assert cf.recheck([str(good), str(bad)], out, err) == cf.RECHECK_REJECTED
    assert out.getvalue().splitlines()[1] == f"{bad}: REJECTED at step 2: Ltilde differs at (1, 1)"
    err = io.StringIO()
    assert cf.recheck([str(bad), str(broken), str(tmp_path / "missing.json")], io.StringIO(), err) == cf.RECHECK_UNREADABLE
    assert len(err.getvalue().splitlines()) == 2 and "Traceback" not in err.getvalue()


def test_the_checkers_own_line_is_used_where_its_result_has_one() -> None:
    @dataclass(frozen=True)
    class WithLine(_Result):
        def line(self, path: str) -> str:
            return f"{path}: the checker's words"

    assert cf.result_line("c.json", WithLine(True, "consensus", "proved", None, "", True, True)) == "c.json: the checker's words"
    malformed = _Result(False, None, None, None, "no statement", True, True)  # type: ignore[arg-type]
    assert cf.result_line("c.json", malformed) == "c.json: REJECTED (document): no statement"


def test_recheck_without_the_checker_package_is_one_line_exit_2(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "checker", None)  # import fails
    assert main(["recheck", str(tmp_path / "x.json")]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "package 'checker'" in err


def test_recheck_command_runs_the_checker(tmp_path: Path, stand_in_checker: types.ModuleType,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "c.json"
    path.write_text(json.dumps(_doc()))
    assert main(["recheck", str(path)]) == 0
    assert capsys.readouterr().out == f"{path}: verified (quadratic-form, refuted)\n"
