"""Corollary 2: Gamma and the local errors without attack and under IMP-based attacks."""

from __future__ import annotations

import pytest

from paper_helpers import assert_decisions_agree_with_simulator
from theorems import get_claim, run_claim
from verify import Status


def test_attack_free_corollary_holds_on_the_paper_designs() -> None:
    v = run_claim(get_claim("corollary-2.1"), examples=5, rng_seed=0)
    assert v.status is Status.HOLDS
    assert all(p["status"] == "proved" for p in v.evidence["paper_instances"])


@pytest.mark.parametrize("claim_id", ["corollary-2.1", "corollary-2.2", "corollary-2.3"])
def test_every_exact_decision_of_a_claim_agrees_with_the_simulator(claim_id: str) -> None:
    assert_decisions_agree_with_simulator(claim_id)
