"""Remark 3: the steady deviations against the distance from the attacked agent, and against a simulation."""

from __future__ import annotations

import numpy as np

from sim import Case, simulate
from theorems.papers.mustafa_modares.fixtures import SIN_K, example_1_case, oscillator_case
from theorems.papers.mustafa_modares.remark_3 import REMARK_3, check_remark3
from theorems.instances import CaseInstance
from verify import Status


def test_steady_deviations_are_the_simulated_amplitudes() -> None:
    """Oscillators, sin(k) on agent 3: from rest the deviation is the state itself; its late per-component
    amplitudes make the 2-norm the check reports, and the nearer agent 4 deviates more than agent 5."""
    spec = oscillator_case(3, SIN_K)
    assert REMARK_3.failed_hypotheses(CaseInstance.parse(spec)) == []
    out = check_remark3(CaseInstance.parse(spec))
    assert out.status is Status.HOLDS
    traj = simulate(Case.from_dict({**spec, "run": {"steps": 3000, "x0": [[0.0, 0.0]] * 5}}))
    for agent in (4, 5):
        amplitude = np.linalg.norm(np.abs(traj.x[-1500:, agent - 1]).max(axis=0))
        assert np.isclose(amplitude, out.evidence["steady_deviation"][str(agent)], rtol=1e-4)
    assert out.evidence["distance"] == {"4": 1.0, "5": 2.0}


def test_an_attack_on_an_agent_that_reaches_nobody_is_vacuous_not_holds() -> None:
    """Example 1's graph, u_ac = 1 on agent 3 (no out-neighbours): no intact agent to compare, so the remark says
    nothing there (vacuous), and no summary says the deviation decreases."""
    from theorems.campaign import check_case

    inst = CaseInstance.parse(example_1_case(3))
    assert REMARK_3.failed_hypotheses(inst) == [REMARK_3.hypotheses[-1].name]
    assert "something to compare" in REMARK_3.hypotheses[-1].name
    verdict = check_case(REMARK_3, example_1_case(3), "example-1 on agent 3")
    assert verdict.status is Status.VACUOUS and "decreas" not in verdict.summary


def test_a_holding_instance_says_how_many_pairs_it_compared() -> None:
    out = check_remark3(CaseInstance.parse(oscillator_case(3, SIN_K)))
    assert out.status is Status.HOLDS and "1 pair(s)" in out.summary and "closer one deviates more" in out.summary


def test_a_counterexample_in_the_remarks_own_setting() -> None:
    """A = 1, unit weights, something coupled: the farther agent 4 deviates more than agent 3 (|a/(e^i - 1 + a)| > 1
    for a = 3/2), so the remark fails in the setting it is derived in, not only on weighted graphs or Schur A."""
    from theorems.papers.mustafa_modares.remark_3 import IN_SETTING_PATH

    inst = CaseInstance.parse(IN_SETTING_PATH)
    assert REMARK_3.failed_hypotheses(inst) == [] and REMARK_3.outside_setting(inst) == ()
    out = check_remark3(inst)
    assert out.status is Status.REFUTED and out.kind == "farther-deviates-more"
    a = 1.5
    gain = a / abs(np.exp(1j) - 1 + a)
    assert gain > 1 and np.isclose(out.evidence["steady_deviation"]["4"] / out.evidence["steady_deviation"]["3"], gain)
    weighted = {**IN_SETTING_PATH, "graph": {"edges": [[1, 2], [2, 3, 2.0], [3, 4]]}}
    assert REMARK_3.outside_setting(CaseInstance.parse(weighted)) == (REMARK_3.setting[1].name,)


def test_every_comparison_is_decided_exactly_or_by_balls_never_by_floats() -> None:
    """A constant attack: the steady sizes are exact rationals (z = 1) and equal sizes are found exactly; a sinusoid:
    balls at z = e^{i omega}, and the outcome rests on ball arithmetic."""
    from theorems.papers.mustafa_modares.remark_3 import IN_SETTING_PATH
    from verify.verdict import DecidedBy

    sin = check_remark3(CaseInstance.parse(IN_SETTING_PATH))
    assert sin.basis.base is DecidedBy.BALL_ARITHMETIC and "+/-" in sin.evidence["steady_deviation_squared"]["4"]
    const = {**IN_SETTING_PATH, "attack": [{"agent": 2, "channel": "actuator", "signal": "const"}]}
    out = check_remark3(CaseInstance.parse(const))
    assert out.basis.base is DecidedBy.EXACT
    # single integrators under a constant: every follower downstream passes the DC level on at gain 1, exactly
    assert len(set(out.evidence["steady_deviation_squared"].values())) == 1
    assert out.status is Status.REFUTED and out.kind == "equal-deviation"
