"""Example 1: the divergence under the attack on agent 1, exactly and by simulation."""

from __future__ import annotations

import numpy as np

import pytest

from sim import simulate
from theorems import get_claim, run_claim
from theorems.instances import CaseInstance
from theorems.papers.mustafa_modares.example_1 import EXAMPLE_1, check_example1
from theorems.papers.mustafa_modares.fixtures import example_1_case
from theorems.papers.mustafa_modares.hypotheses import COMPROMISED_NAME
from verify import Status


def test_example_1_is_proved_and_the_growth_is_the_simulators() -> None:
    assert run_claim(get_claim("example-1"), examples=0).status is Status.PROVED
    inst = CaseInstance.parse(EXAMPLE_1.paper_instances()[0].case)
    assert EXAMPLE_1.failed_hypotheses(inst) == []
    out = check_example1(inst)
    traj = simulate(inst.case)
    assert out.evidence["growth_per_step_exact"] == "1/2" and "r_1 f = 1/2 each step, exactly" in out.summary
    assert np.allclose(traj.x[-1] - traj.x[-2], 0.5, atol=1e-9)


def test_no_attack_no_divergence() -> None:
    """The same graph with the attack on agent 1 set to zero: r_1 f = 0, the conclusion fails, and agent 1 is not
    compromised (Def. 2), so the claim says nothing there."""
    inst = CaseInstance.parse({**example_1_case(1), "attack": [{"agent": 1, "signal": "const", "amplitude": 0.0}],
                               "run": {"steps": 40}})
    assert check_example1(inst).status is Status.REFUTED
    assert EXAMPLE_1.failed_hypotheses(inst) == [COMPROMISED_NAME]


@pytest.mark.parametrize(("attack", "gain"), [
    ({"agent": 3, "signal": "const"}, {"K": [[1.0]], "c": 1.0}),  # agent 3: not agent 1, and not a root
    ({"agent": 1, "channel": "sensor", "signal": "const"}, {"K": [[1.0]], "c": 1.0}),  # a sensor attack
    ({"agent": 1, "signal": "sin"}, {"K": [[1.0]], "c": 1.0}),  # not constant
    ({"agent": [1, 2], "signal": "const"}, {"K": [[1.0]], "c": 1.0}),  # not agent 1 alone
])
def test_the_attack_hypothesis_is_example_1s_attack_exactly(attack: dict, gain: dict) -> None:
    inst = CaseInstance.parse({**example_1_case(1), "gain": gain, "attack": [attack]})
    assert EXAMPLE_1.failed_hypotheses(inst) == ["a constant actuator attack on agent 1 (a root)"]


def test_the_dynamics_are_example_1s() -> None:
    inst = CaseInstance.parse({**example_1_case(1), "gain": {"K": [[0.5]], "c": 1.0}})  # c K = 1/2
    assert EXAMPLE_1.failed_hypotheses(inst) == [EXAMPLE_1.hypotheses[0].name]
