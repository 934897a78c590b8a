"""The corpus engine: the printed form of a counterexample, storage, and the paper's folder.

The stored counterexamples of a paper are checked with its claims (``tests/theorems/papers/``).
"""

from __future__ import annotations

from dataclasses import replace
from decimal import Decimal
from pathlib import Path

import pytest

from theorems import DEFAULT_PAPER, corpus, get_paper
from theorems.corpus import canonical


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


def test_the_default_folder_is_the_default_papers(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    paper = get_paper(DEFAULT_PAPER)
    assert corpus.default_root() == paper.corpus
    claim_id = next(p.name for p in sorted(paper.corpus.iterdir()) if p.is_dir())
    assert [e.path for e in corpus.entries(claim_id)] == [e.path for e in corpus.entries(claim_id, paper.corpus)]
    from theorems import registry

    monkeypatch.setitem(registry._REGISTERED, DEFAULT_PAPER, replace(paper, corpus=None))
    monkeypatch.setattr(registry, "_BUILTIN", ())
    assert corpus.entries(claim_id) == []
    with pytest.raises(ValueError, match="corpus folder: expected a folder"):
        corpus.save(claim_id, {"graph": {"edges": [[1, 2]]}}, "nowhere")
