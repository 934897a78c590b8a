"""Example 1 (eqs. ex1-ex31): four single integrators diverge under the attack on agent 1."""

from __future__ import annotations

import numpy as np

from sim import simulate
from theorems.claim import Claim, Hypothesis, Instance, Outcome
from theorems.instances import CaseInstance
from verify.response import exact_signal
from verify import Status
from verify.exact import fraction
from verify.verdict import DecidedBy

from .fixtures import example_1_case
from .hypotheses import COMPROMISED, SINGLE_ATTACK, SINGLE_INTEGRATORS


def constant_actuator_attack_on_agent_1(inst: CaseInstance) -> bool:
    """The first table is a constant actuator attack on agent 1 alone, and agent 1 is a root, exactly.

    With :data:`.hypotheses.SINGLE_ATTACK` (one table) and :data:`.hypotheses.COMPROMISED`
    (its injection not identically zero), this is Example 1's attack ``u_ac``; a root has
    ``p_1 > 0`` (Lemma 1), read from the digraph's structure.
    """
    attack = inst.case.attacks[0]
    return (attack.channel == "actuator" and attack.agents == (0,) and attack.signal.kind == "const"
            and 0 in inst.case.graph.root_set)


def check_example1(inst: CaseInstance) -> Outcome:
    """Divergence under a constant actuator attack on agent 1, from the exact linear structure.

    The consensus coordinate ``s = r^T x`` obeys ``s(k+1) = s(k) + r_1 f`` (single
    integrators, ``r^T Lhat = 0``), so ``s(k) = s(0) + k r_1 f``: unbounded iff
    ``r_1 f != 0``; ``r_1`` is exact. The simulation cross-checks the growth.
    """
    case = inst.case
    r = inst.left_null_vector
    f = exact_signal(case.attacks[0].signal).amplitude  # as written
    rate = fraction(r[case.attacks[0].agents[0]]) * f
    traj = simulate(case)
    growth = float(np.mean(traj.x[-1] - traj.x[-2]))
    evidence = {"r": [str(x) for x in r], "growth_per_step_exact": str(rate), "growth_per_step_simulated": growth}
    if rate != 0:
        return Outcome(Status.PROVED,
                       f"The consensus coordinate r^T x grows by r_1 f = {rate} each step, exactly: every agent "
                       f"diverges (the simulation shows a growth of {growth:.6g} per step).",
                       abs(float(rate)), evidence, DecidedBy.LINEAR_STRUCTURE)
    return Outcome(Status.REFUTED, "r_1 f = 0: the attack does not make the states diverge", 0.0, evidence,
                   DecidedBy.LINEAR_STRUCTURE)


EXAMPLE_1 = Claim(
    id="example-1",
    where="Example 1, eqs. (ex1)-(ex31)",
    statement="If the attacker launches an attack on Agent 1 ... the system states never achieve the desired consensus "
              "behavior and they converge to infinity",
    hypotheses=(SINGLE_INTEGRATORS, SINGLE_ATTACK, COMPROMISED,
                Hypothesis("a constant actuator attack on agent 1 (a root)", constant_actuator_attack_on_agent_1)),
    check=check_example1,
    paper_instances=lambda: [Instance("paper: u_ac = 1 on agent 1, K = 1, c = 1", {
        **example_1_case(1), "run": {"steps": 40, "x0": [[1.0], [3.0], [-2.0], [5.0]]}})],
    strategy=None,
    method="Exact: r^T x grows by r_1 f per step; simulation cross-check.",
)


CLAIMS = (EXAMPLE_1,)
