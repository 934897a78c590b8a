"""Example 1: the divergence under the attack on agent 1, exactly and by simulation."""

from __future__ import annotations

import numpy as np

from sim import Case, simulate
from theorems import get_claim, run_claim
from theorems.papers.mustafa_modares.example_1 import EXAMPLE_1, check_example1
from theorems.papers.mustafa_modares.fixtures import example_1_case
from verify import Status


def test_example_1_is_proved_and_the_growth_is_the_simulators() -> None:
    assert run_claim(get_claim("example-1"), examples=0).status is Status.PROVED
    spec = EXAMPLE_1.paper_instances()[0].data
    out = check_example1(spec)
    traj = simulate(Case.from_dict(spec))
    assert np.allclose(traj.x[-1] - traj.x[-2], out.evidence["growth_per_step_predicted"], atol=1e-9)


def test_no_attack_no_divergence() -> None:
    """The same graph with the attack on agent 1 set to zero: r_1 f = 0, the claim's conclusion fails."""
    spec = {**example_1_case(1), "attack": [{"agent": 1, "signal": "const", "amplitude": 0.0}], "run": {"steps": 40}}
    assert check_example1(spec).status is Status.REFUTED
