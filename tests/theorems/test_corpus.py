"""The committed corpus of counterexamples: printed form, storage, and replay."""

from __future__ import annotations

import json
from decimal import Decimal
from pathlib import Path

import pytest

from theorems import corpus, get_claim, run_claim
from theorems.corpus import CORPUS_DIR, canonical
from verify import Status

COMMITTED = Path(__file__).resolve().parents[2] / "reports" / "paper" / "verdicts.json"


def test_canonical_keeps_values_as_printed() -> None:
    case = {"agents": {"A": [[0.1]], "B": [[1.0]]}, "gain": {"K": [[0.6180339887498948]], "c": 3},
            "attack": [{"agent": 1, "signal": "const", "amplitude": Decimal("0.30000000000000001")}]}
    back = canonical(case)
    assert back["agents"]["A"] == [[Decimal("0.1")]]  # the decimal that is printed, not 0.1's binary value
    assert back["gain"]["K"] == [[Decimal("0.6180339887498948")]] and back["gain"]["c"] == 3
    assert back["attack"][0]["amplitude"] == Decimal("0.30000000000000001")  # an exact decimal stays exact
    assert canonical(back) == back


def test_save_stores_one_file_per_case(tmp_path: Path) -> None:
    first = corpus.save("lemma-2", {"graph": {"edges": [[1, 2]]}}, "found\nby a test", root=tmp_path)
    assert first is not None and first.read_text().startswith("# found\n# by a test\n")
    assert corpus.save("lemma-2", {"graph": {"edges": [[1, 2]]}}, "again", root=tmp_path) is None
    assert [e.case for e in corpus.entries("lemma-2", tmp_path)] == [{"graph": {"edges": [[1, 2]]}}]
    assert corpus.entries("no-such-claim", tmp_path) == []


def _stored() -> list[tuple[str, Path]]:
    return [(folder.name, p) for folder in sorted(CORPUS_DIR.iterdir()) if folder.is_dir() for p in sorted(folder.glob("*.toml"))]


@pytest.mark.parametrize(("claim_id", "path"), _stored(), ids=lambda x: x if isinstance(x, str) else x.name)
def test_every_stored_counterexample_is_inside_the_hypotheses_and_refutes(claim_id: str, path: Path) -> None:
    from theorems.campaign import check_case
    from sim import read_spec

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
