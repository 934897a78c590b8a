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


def test_a_sensor_attack_on_a_root_is_not_on_a_non_root_node() -> None:
    """r^T Lhat = 0 makes S(k) = 0 for every sensor attack, also on the root: that is no attack on a non-root node."""
    from theorems.instances import CaseInstance

    spec = {"agents": {"A": [[1.0]], "B": [[1.0]]}, "graph": {"edges": [[1, 2], [2, 3]], "agents": 3},
            "gain": {"K": [[0.6180339887498948]], "c": 3.0},
            "attack": [{"agent": 1, "channel": "sensor", "signal": "imp", "W": [[1.0]], "f0": [1.0]}]}
    failed = get_claim("corollary-2.2").failed_hypotheses(CaseInstance.parse(spec))
    assert failed and "non-root" in failed[0]
    on_3 = CaseInstance.parse({**spec, "attack": [{**spec["attack"][0], "agent": 3}]})
    assert get_claim("corollary-2.2").failed_hypotheses(on_3) == []


def test_corollary_23_says_which_ones_do_not_tend_to_0() -> None:
    from theorems.instances import CaseInstance

    spec = {"agents": {"A": [[1.0]], "B": [[1.0]]}, "graph": {"edges": [[1, 2]], "agents": 2},
            "gain": {"K": [[0.6180339887498948]], "c": 3.0}, "attack": [{"agent": 1, "signal": "const"}]}
    out = get_claim("corollary-2.3").check(CaseInstance.parse(spec))
    assert out.status is Status.REFUTED and "not both" not in out.summary
    assert "eps_i and Gamma's edge differences do not tend to 0" in out.summary
