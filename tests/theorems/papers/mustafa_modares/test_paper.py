"""The paper's record: catalogue, claims, figures, corpus; and the claims' counterexamples as cases."""

from __future__ import annotations

import importlib
import json
from pathlib import Path

import pytest

from reports.cli import main
from sim import read_spec
from theorems import CATALOGUE_IDS, check_case, executable_claims, get_claim, get_paper, run_claim
from theorems.papers import mustafa_modares
from theorems.papers.mustafa_modares import MODULES, PAPER
from verify import Status

COMMITTED = Path(__file__).resolve().parents[4] / "reports" / "paper" / "verdicts.json"


def test_the_record_is_the_registered_default_paper() -> None:
    assert get_paper("mustafa-modares") is PAPER and PAPER.catalogue == CATALOGUE_IDS
    assert PAPER.corpus is not None and PAPER.corpus.is_dir()
    assert PAPER.examples is not None and all((PAPER.examples / f.example).is_file() for f in PAPER.figures)
    assert {f.claim for f in PAPER.figures} <= set(PAPER.catalogue)


def test_every_claim_module_holds_its_claims_and_imports_no_other() -> None:
    found = []
    for name in MODULES:
        module = importlib.import_module(f"{mustafa_modares.__name__}.{name}")
        found += [c.id for c in module.CLAIMS]
        source = Path(module.__file__).read_text()
        assert not any(f"from .{other} import" in source or f"mustafa_modares.{other}" in source
                       for other in MODULES if other != name), name
    assert sorted(found) == sorted(CATALOGUE_IDS) and list(PAPER.claims()) == list(CATALOGUE_IDS)


def test_every_executable_claim_has_a_catalogue_id_and_a_statement() -> None:
    claims = executable_claims()
    assert set(claims) <= set(CATALOGUE_IDS)
    for c in claims.values():
        assert c.statement and c.where and c.method
        assert c.hypotheses or c.check is None  # instance checks state their hypotheses
        assert c.check is not None or c.extra is not None


@pytest.mark.slow
def test_check_cli_is_deterministic_and_rejects_unknown_ids(capsys: pytest.CaptureFixture[str]) -> None:
    runs = []
    for _ in range(2):
        assert main(["check", "lemma-1", "theorem-3.2", "--examples", "8", "--seed", "4", "--json"]) == 0
        doc = json.loads(capsys.readouterr().out)
        for v in doc["claims"]:
            v["evidence"].pop("seconds")
        runs.append(doc)
    assert runs[0] == runs[1]
    assert main(["check", "lemma-7"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "expected one of: laplacian-spectrum" in err
    assert main(["claims", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert {c["id"] for c in listed["claims"]} == set(executable_claims())


def test_counterexamples_are_cases_that_simulate_and_certify_accept(tmp_path: Path) -> None:
    for claim_id in ("lemma-2", "theorem-3.1", "step-q2-positive"):
        v = run_claim(get_claim(claim_id), examples=20, rng_seed=0)
        assert v.status is Status.REFUTED
        path = tmp_path / f"{claim_id}.json"
        path.write_text(json.dumps({**v.counterexample, "run": {"steps": 5}}))
        assert main(["simulate", str(path), "--json"]) == 0
        assert main(["certify", str(path), "--json"]) == 0


# --------------------------------------------------------------------------------------------- the corpus


def _stored() -> list[tuple[str, Path]]:
    assert PAPER.corpus is not None
    return [(folder.name, p) for folder in sorted(PAPER.corpus.iterdir()) if folder.is_dir()
            for p in sorted(folder.glob("*.toml"))]


@pytest.mark.parametrize(("claim_id", "path"), _stored(), ids=lambda x: x if isinstance(x, str) else x.name)
def test_every_stored_counterexample_is_inside_the_hypotheses_and_refutes(claim_id: str, path: Path) -> None:
    v = check_case(get_claim(claim_id), read_spec(path), str(path))
    assert all(h["holds"] for h in v.evidence["hypotheses"])
    assert v.status is Status.REFUTED, v.summary


def _refuted_in_the_report() -> list[str]:
    doc = json.loads(COMMITTED.read_text())
    return [v["claim"] for v in doc["claims"] if v["status"] == "refuted" and not v["claim"].startswith("sim-")]


@pytest.mark.parametrize("claim_id", _refuted_in_the_report())
def test_no_search_is_needed_for_a_known_refutation(claim_id: str) -> None:
    """``--examples 0`` (paper instances, corpus, families) refutes what the committed report refutes."""
    assert run_claim(get_claim(claim_id), examples=0).status is Status.REFUTED
