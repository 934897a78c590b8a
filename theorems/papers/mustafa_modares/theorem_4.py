"""Theorem 4 (eqs. si_1-c14): single integrators under a constant attack.

The intact agents' local errors ``eps_i`` (eq. 2) and the edge differences behind
``Gamma`` (eq. d71) are decided from the exact linear structure, every initial state,
under both readings of "compromised" (:func:`.checks.eps_and_gamma`).
"""

from __future__ import annotations

from theorems.claim import Claim, Instance, Outcome
from theorems.instances import CaseInstance
from verify.longrun import CONVERGES

from .checks import distinct_decisions, eps_and_gamma, outcome_by_reading
from .fixtures import attacked_designs, example_1_case
from .hypotheses import (
    COMPROMISED,
    CONSTANT,
    CONSTANT_HYPOTHESIS,
    GENERATED_READINGS,
    READINGS,
    READINGS_NOTE,
    SINGLE_INTEGRATORS,
    constant_readings,
    kinds_with_readings,
    reading_kinds,
    with_readings,
)


def check_theorem4(inst: CaseInstance) -> Outcome:
    """``eps_i -> 0`` for intact agents (every initial state) while the agents do not reach consensus."""
    e, g = eps_and_gamma(inst)
    eps_b, gamma_b = {r: d.behaviour for r, d in e.items()}, g.behaviour
    evidence = {"eps_intact": eps_b, "edge_differences": gamma_b}
    out = outcome_by_reading({r: eps_b[r] == CONVERGES and gamma_b != CONVERGES for r in READINGS},
                              (*eps_b.values(), gamma_b),
                              "the intact agents' local errors tend to 0 while the agents do not reach consensus",
                              {r: f"under this constant attack the intact agents' local errors are {eps_b[r]}"
                                  + (", not tending to 0" if eps_b[r] != CONVERGES else "")
                                  + f"; the edge differences behind Gamma are {gamma_b}" for r in READINGS},
                              evidence, distinct_decisions(*e.values(), g))
    return with_readings(out, {CONSTANT_HYPOTHESIS: constant_readings(inst)})


THEOREM_4 = Claim(
    id="theorem-4", where="Theorem 4 (eqs. si_1-c14)",
    statement="single integrator dynamics under a constant attack signal f(k): the local neighborhood tracking error "
              "for intact agents is zero while agents do not reach the desired consensus",
    hypotheses=(COMPROMISED, SINGLE_INTEGRATORS, CONSTANT),
    check=check_theorem4,
    paper_instances=lambda: [Instance("paper: Example 1, u_ac = 1 on agent 1", example_1_case(1)),
                             Instance("Example 1 graph, u_ac = 1 on agent 3", example_1_case(3))],
    strategy=lambda: attacked_designs(kinds=("const",), integrators=True),
    failure_kinds=kinds_with_readings(reading_kinds(), GENERATED_READINGS),
    method="Exact long-run behaviour of the intact agents' eps (every initial state) and of the edge differences "
           "x_i - x_j (Gamma)." + READINGS_NOTE + " 'Constant' is decided on each attacked agent's whole signal per "
           "channel (minimal polynomial z - 1, exact, whatever tables wrote it), for every k >= 0 or from the launch "
           "(last start) on; a counterexample under the second only is reported apart.",
)


CLAIMS = (THEOREM_4,)
