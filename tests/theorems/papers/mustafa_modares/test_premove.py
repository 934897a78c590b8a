"""The move of the paper's claims into this package (issue 10) changed no verdict.

``premove_verdicts.json`` holds, per claim, the status and the failure kinds of the
counterexamples (``evidence.counterexamples[*].kind``, in order) that
``dmas-verify check <every id> --examples 0 --json`` gave with the code before the move.
``--examples 0`` decides the paper's instances, the corpus and the symbolic families: no
search, so the fixture is a complete record of what the claims decide without one.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from theorems import get_claim, run_claim

RECORDED = json.loads((Path(__file__).parent / "premove_verdicts.json").read_text())
#: Minutes each at --examples 0 (about 20 and 4 before the move): the campaign test decides them.
SLOW = ("sim-leader-follower", "sim-leaderless")


def _recomputed(claim_id: str) -> dict:
    v = run_claim(get_claim(claim_id), examples=0)
    return {"status": v.status.value, "kinds": [c["kind"] for c in v.evidence["counterexamples"]]}


def test_the_record_covers_the_catalogue() -> None:
    from theorems import CATALOGUE_IDS

    assert list(RECORDED) == list(CATALOGUE_IDS)


@pytest.mark.parametrize("claim_id", [pytest.param(i, marks=pytest.mark.slow) if i == "theorem-5" else i
                                      for i in RECORDED if i not in SLOW])
def test_statuses_and_failure_kinds_are_those_before_the_move(claim_id: str) -> None:
    assert _recomputed(claim_id) == RECORDED[claim_id]


@pytest.mark.campaign
@pytest.mark.parametrize("claim_id", list(RECORDED))
def test_every_claim_keeps_its_status_and_failure_kinds(claim_id: str) -> None:
    assert _recomputed(claim_id) == RECORDED[claim_id]
