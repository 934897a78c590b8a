"""Corollary 1 (eq. hin): an IMP-based attack bypasses the H-infinity protocol.

Read as its proof argues (via Theorem 4): the intact agents' local errors tend to 0 while
consensus is lost, decided exactly under both readings of "compromised".
"""

from __future__ import annotations

from theorems.claim import Claim, Instance, Outcome
from theorems.instances import CaseInstance
from verify.longrun import CONVERGES, UNBOUNDED

from .checks import distinct_decisions, eps_and_gamma, outcome_by_reading, state_decisions
from .fixtures import ROTATION, attacked_designs, example_1_case, oscillator_case
from .hypotheses import (
    COMPROMISED,
    GENERATED_NOTE,
    GENERATED_READINGS,
    IMP_BASED,
    IMP_HYPOTHESIS,
    MARGINAL,
    PROTOCOL,
    READINGS,
    READINGS_NOTE,
    imp_readings,
    kinds_with_readings,
    reading_kinds,
    with_readings,
)


def check_corollary1(inst: CaseInstance) -> Outcome:
    """Under an IMP attack the intact local errors vanish while consensus is lost (x or Gamma)."""
    e, g = eps_and_gamma(inst)
    made = state_decisions(inst)
    eps_b, gamma_b = {r: d.behaviour for r, d in e.items()}, g.behaviour
    states = {i: d.behaviour for i, d in made.items()}
    lost = gamma_b != CONVERGES or UNBOUNDED in states.values()
    evidence = {"eps_intact": eps_b, "edge_differences": gamma_b, "states": {str(i + 1): b for i, b in states.items()}}
    out = outcome_by_reading({r: eps_b[r] == CONVERGES and lost for r in READINGS}, (*eps_b.values(), gamma_b),
                             "the intact agents' local errors tend to 0 while consensus is lost",
                             {r: (f"under this IMP-based attack the intact agents' local errors do not tend to 0 (they are "
                                  f"{eps_b[r]}; edge differences: {gamma_b})")
                                 if eps_b[r] != CONVERGES else
                                 "under this IMP-based attack the intact local errors tend to 0 but consensus is not lost"
                                 for r in READINGS},
                             evidence, distinct_decisions(*e.values(), g, *made.values()))
    return with_readings(out, {IMP_HYPOTHESIS: imp_readings(inst)})


COROLLARY_1 = Claim(
    id="corollary-1", where="Corollary 1 (eq. hin)",
    statement="Let the attacker design its attack signal using the internal model principle approach described in "
              "Theorem 3. Then, it bypasses the H-infinity control protocol",
    hypotheses=(COMPROMISED, MARGINAL, PROTOCOL, IMP_BASED),
    check=check_corollary1,
    paper_instances=lambda: [Instance("paper: Example 1, u_ac = 1 on agent 1", example_1_case(1)),
                             Instance("oscillators, IMP rotation attack on agent 2", oscillator_case(2, ROTATION)),
                             Instance("oscillators, IMP rotation attack on agent 3", oscillator_case(3, ROTATION))],
    strategy=lambda: attacked_designs(kinds=("imp", "const"), spectra=("inside",)),
    failure_kinds=kinds_with_readings(reading_kinds(), GENERATED_READINGS),
    method="Read as its proof argues (via Theorem 4): the intact agents' eps -> 0 while consensus is lost "
           "(Gamma does not tend to 0, or the states grow). Exact long-run decisions; nothing about an H-infinity "
           "design (eq. hin) itself is decided." + READINGS_NOTE + GENERATED_NOTE,
)


CLAIMS = (COROLLARY_1,)
