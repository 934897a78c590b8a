"""theorem-5 with several [[attack]] tables: the exact decision of x - xhat, its simulator cross-check, and the
exactly decided hypotheses."""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings

from sim import Case
from theorems import resilient_claims
from theorems.campaign import canonical
from theorems.catalogue import get_claim
from theorems.linear import (
    ResilientDecision,
    agrees,
    cross_check,
    resilient_response,
    simulated_resilient_behaviour,
)
from theorems.resilient_claims import (
    THEOREM_5,
    _in_range_designs,
    _ranges_hold,
    _steady_size,
    check_theorem5,
)
from verify import Status
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, UNDECIDED
from verify.theorem5 import theorem5_readings

#: Theorem 5's ranges hold here (exactly, some reading); x - xhat is bounded at theta = 0.05, unbounded at 0.4.
ROTATION = {
    "agents": {"A": [[0.0, -1.0], [1.0, 0.0]], "B": [[1.0], [0.0]]},
    "graph": {"edges": [[1, 2]], "agents": 2},
    "gain": {"Q": "identity", "R": "identity", "c": 4.366025},
    "compensator": {"theta": 0.05},
}


def _spec(*tables: dict[str, Any], theta: float = 0.05) -> dict[str, Any]:
    return {**ROTATION, "compensator": {"theta": theta}, "attack": list(tables)}


def _const(agent: int, amplitude: float = 1.0, channel: str = "actuator", **extra: Any) -> dict[str, Any]:
    return {"agent": agent, "channel": channel, "signal": "const", "amplitude": amplitude, **extra}


# --------------------------------------------------------------- the claim: several tables, hypotheses


def test_several_tables_are_in_the_claims_class() -> None:
    claim = get_claim("theorem-5")
    names = [h.name for h in claim.hypotheses]
    assert not any("one [[attack]] table" in n for n in names)
    assert "[[attack]]" not in claim.not_reached and claim.not_reached == resilient_claims.NOT_REACHED
    spec = _spec(_const(1), {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5, "start": 3})
    assert claim.failed_hypotheses(spec) == []
    out = check_theorem5(spec)
    assert out.evidence["tables"] == 2 and "summed over the frequencies" in out.evidence["steady_size_method"]
    assert [type(d) for d in out.decisions] == [ResilientDecision]


def test_ranges_hold_only_when_decided_exactly(monkeypatch: pytest.MonkeyPatch) -> None:
    spec = _spec(_const(1))
    assert _ranges_hold(spec)
    real = theorem5_readings

    def undecided(*args: Any) -> list[Any]:  # the float comparisons hold, the rigorous ones are undecided
        from dataclasses import replace

        return [replace(r, c_ok=True, theta_ok=True, c_decided=None, theta_decided=True) for r in real(*args)]

    monkeypatch.setattr(resilient_claims, "theorem5_readings", undecided)
    assert not _ranges_hold(spec)
    assert THEOREM_5.failed_hypotheses(spec) == ["c and theta in Theorem 5's ranges (some reading)"]


def test_an_unbounded_case_is_refuted_and_the_simulation_grows() -> None:
    spec = _spec(_const(1), theta=0.4)
    out = check_theorem5(spec)
    assert out.status is Status.REFUTED and out.kind == "unbounded"
    check = cross_check(Case.from_dict(spec), out.decisions)
    assert check.agreed == 1 and not check.disagreements
    sim = simulated_resilient_behaviour(Case.from_dict(spec))
    assert sim.behaviour == UNBOUNDED and sim.deterministic.growth > 10


def test_not_small_with_two_tables_uses_the_steady_size_of_the_sum() -> None:
    one = Case.from_dict(_spec(_const(1)))
    two = Case.from_dict(_spec(_const(1), _const(1, 0.5)))
    opposite = Case.from_dict(_spec(_const(1), _const(1, -1.0)))
    assert _steady_size(two, 0.05) == pytest.approx(1.5 * _steady_size(one, 0.05))  # one frequency: one phasor
    assert _steady_size(opposite, 0.05) == 0.0
    mixed = Case.from_dict(_spec(_const(1), {"agent": 1, "signal": "sin", "frequency": 0.5}))
    sine = Case.from_dict(_spec({"agent": 1, "signal": "sin", "frequency": 0.5}))
    assert _steady_size(mixed, 0.05) == pytest.approx(_steady_size(one, 0.05) + _steady_size(sine, 0.05))
    out = check_theorem5(_spec(_const(1), _const(2, 0.5, start=4)))
    assert out.status is Status.REFUTED and out.kind == "not-small"


def test_two_opposite_tables_cancel() -> None:
    for table in (_const(1), {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5, "phase": 0.2}):
        spec = _spec(table, {**table, "amplitude": -1.0})
        assert resilient_response(Case.from_dict(spec)).behaviour == CONVERGES
        assert simulated_resilient_behaviour(Case.from_dict(spec)).behaviour == CONVERGES
        out = check_theorem5(spec)
        assert out.status is Status.HOLDS and out.evidence["x_minus_xhat"] == CONVERGES


# ------------------------------------------------------------- property: exact against the simulator


def test_exact_decision_agrees_with_the_simulator_on_the_claims_draws() -> None:
    """The claim's own strategy (one to three tables), each exact decision of x - xhat against the simulator.

    At most one random table per case: the simulator's random-walk test (GROWTH_RATIO over its horizon) can miss a
    walk whose replicas also carry a bounded random source (their variance fills the first window), a limit of the
    trend classifier, not of the exact decision.
    """
    tally: Counter[str] = Counter()

    @settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
    @given(_in_range_designs())
    def run(spec: dict[str, Any]) -> None:
        assume(sum(t["signal"] == "random" for t in spec["attack"]) <= 1)
        case = Case.from_dict(canonical(spec))
        exact = resilient_response(case)
        simulated = simulated_resilient_behaviour(case)
        tally[f"tables {len(case.attacks)}"] += 1
        if UNDECIDED in (exact.behaviour, simulated.behaviour):
            tally["untold"] += 1
            return
        assert agrees(exact, simulated), f"exact {exact.behaviour} ({exact.detail}), simulated {simulated}"
        tally[exact.behaviour] += 1

    run()
    print(dict(tally))
    assert tally["tables 2"] + tally["tables 3"] > 0
    assert tally[UNBOUNDED] > 0 and tally[BOUNDED] + tally[CONVERGES] > 0
    assert tally["untold"] <= sum(tally[k] for k in (UNBOUNDED, BOUNDED, CONVERGES))


def test_paper_instances_keep_their_behaviour() -> None:
    for inst in THEOREM_5.paper_instances():
        case = Case.from_dict(inst.data)
        assert resilient_response(case).behaviour == BOUNDED
        assert np.isfinite(_steady_size(case, 0.1))


def test_every_exact_decision_of_the_claim_agrees_with_the_simulator() -> None:
    """As for the standard-protocol claims (test_claims.py), through the outcome's decisions and
    :func:`theorems.linear.cross_check`; at most one random table (see above)."""
    seen: Counter[str] = Counter()

    @settings(max_examples=8, deadline=None, suppress_health_check=list(HealthCheck))
    @given(THEOREM_5.strategy())
    def run(spec: dict[str, Any]) -> None:
        assume(sum(t["signal"] == "random" for t in spec["attack"]) <= 1)
        if THEOREM_5.failed_hypotheses(spec):
            return
        outcome = THEOREM_5.check(spec)
        check = cross_check(Case.from_dict(spec), outcome.decisions)
        assert not check.disagreements, check.disagreements
        seen["agreed"] += check.agreed
        seen["untold"] += len(check.untold)

    run()
    assert seen["agreed"] > 0
