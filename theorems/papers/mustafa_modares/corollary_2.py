"""Corollary 2: Gamma(k) (eq. d71) and the local errors eps_i(k) without attack and under IMP-based attacks.

Each part is a set of long-run statements about outputs of the exact linear system
(:mod:`verify.response`): ``eps_i`` (eq. 2), the edge differences whose squares make
``Gamma``, and the agents' states.
"""

from __future__ import annotations

from theorems.claim import Claim, Instance, Outcome
from theorems.instances import CaseInstance
from verify.response import decide, edge_differences
from verify.longrun import CONVERGES, UNBOUNDED

from .checks import distinct_decisions, eps_and_gamma, exact_outcome, outcome_by_reading, state_decisions
from .fixtures import ROTATION, attacked_designs, design_specs, example_1_case, oscillator_case, paper_designs
from .hypotheses import (
    ASSUMPTION_1,
    COMPROMISED,
    DEF2,
    GENERATED_NOTE,
    GENERATED_READINGS,
    IMP_BASED,
    IMP_HYPOTHESIS,
    MARGINAL,
    NON_ROOT,
    PROTOCOL,
    READINGS,
    READINGS_NOTE,
    ROOT_ATTACK,
    ROOT_HYPOTHESIS,
    ROOT_NOTE,
    ROOT_READINGS,
    imp_readings,
    kinds_with_readings,
    reading_kinds,
    root_readings,
    with_readings,
)


def check_corollary21(inst: CaseInstance) -> Outcome:
    """Without attack, every ``eps_i`` and the edge differences behind Gamma tend to 0 (every initial state)."""
    e, g = eps_and_gamma(inst.without_attacks())
    eps_b, gamma_b = e[DEF2].behaviour, g.behaviour  # no attack: every agent intact under both readings
    return exact_outcome(eps_b == CONVERGES and gamma_b == CONVERGES, (eps_b, gamma_b),
                         "without attack Gamma and every eps_i tend to 0", f"eps: {eps_b}; Gamma: {gamma_b}",
                         {"eps": eps_b, "edge_differences": gamma_b}, distinct_decisions(e[DEF2], g))

def check_corollary22(inst: CaseInstance) -> Outcome:
    """The intact agents' ``eps_i`` tend to 0 while the edge differences do not, under each reading."""
    e, g = eps_and_gamma(inst)
    eps_b, gamma_b = {r: d.behaviour for r, d in e.items()}, g.behaviour
    out = outcome_by_reading({r: eps_b[r] == CONVERGES and gamma_b != CONVERGES for r in READINGS},
                             (*eps_b.values(), gamma_b), "intact eps_i -> 0 while Gamma does not",
                             {r: f"under this IMP-based attack on agents {[a + 1 for a in inst.compromised]} "
                                 + (f"the intact agents' local errors are {eps_b[r]}, not tending to 0" if eps_b[r] != CONVERGES
                                    else "Gamma tends to 0 as well") for r in READINGS},
                             {"eps_intact": eps_b, "edge_differences": gamma_b}, distinct_decisions(*e.values(), g))
    return with_readings(out, {IMP_HYPOTHESIS: imp_readings(inst)})

def check_corollary23(inst: CaseInstance) -> Outcome:
    """Every ``eps_i`` and the edge differences tend to 0 while every state grows without bound."""
    case = inst.case
    made = (decide(case, inst.loop.C_eps, False, "eps of every agent"),
            decide(case, edge_differences(case), False, "edge differences (Gamma)"), *state_decisions(inst).values())
    eps_b, gamma_b, states = made[0].behaviour, made[1].behaviour, [d.behaviour for d in made[2:]]
    ok = eps_b == CONVERGES and gamma_b == CONVERGES and all(b == UNBOUNDED for b in states)
    missing = [what for what, b in (("the local errors eps_i", eps_b), ("Gamma's edge differences", gamma_b)) if b != CONVERGES]
    calm = [i + 1 for i, b in enumerate(states) if b != UNBOUNDED]
    failures = ([f"{' and '.join(missing)} do not tend to 0 (eps: {eps_b}; edge differences: {gamma_b})"] if missing else []) \
        + ([f"the states of agents {calm} do not grow without bound"] if calm else [])
    out = exact_outcome(ok, (eps_b, gamma_b, *states),
                        "every eps_i and Gamma tend to 0 while every state grows without bound",
                        "under this IMP-based attack with S(k) != 0 or on a root node " + "; ".join(failures),
                        {"eps_all": eps_b, "edge_differences": gamma_b, "states": states}, made)
    return with_readings(out, {ROOT_HYPOTHESIS: root_readings(inst), IMP_HYPOTHESIS: imp_readings(inst)})


COROLLARY_21 = Claim(
    id="corollary-2.1", where="Corollary 2, part 1",
    statement="Gamma(k) and eps_i(k) for all i converge to zero, if there is no attack. Moreover, agents achieve the "
              "desired consensus",
    hypotheses=(ASSUMPTION_1, PROTOCOL), check=check_corollary21, paper_instances=paper_designs, strategy=design_specs,
    method="Exact long-run behaviour of eps and of the edge differences, every initial state, no attack.",
)
COROLLARY_22 = Claim(
    id="corollary-2.2", where="Corollary 2, part 2",
    statement="If the attacker designs an IMP-based attack on the non-root node, then eps_i(k) for i in N_int "
              "converges to zero, but Gamma(k) does not converge to zero",
    hypotheses=(COMPROMISED, MARGINAL, PROTOCOL, IMP_BASED, NON_ROOT), check=check_corollary22,
    paper_instances=lambda: [Instance("Example 1 graph, u_ac = 1 on agent 3", example_1_case(3)),
                             Instance("oscillators, IMP rotation attack on agent 3", oscillator_case(3, ROTATION))],
    strategy=lambda: attacked_designs(kinds=("imp", "const"), targets="non-root", spectra=("inside",)),
    failure_kinds=kinds_with_readings(reading_kinds(), GENERATED_READINGS),
    method="Exact long-run behaviour of the intact agents' eps and of the edge differences. 'Non-root node': no "
           "compromised agent (Def. 2) is in the graph's root set (Lemma 1)." + READINGS_NOTE + GENERATED_NOTE,
)
COROLLARY_23 = Claim(
    id="corollary-2.3", where="Corollary 2, part 3",
    statement="If the attacker designs an IMP-based attack on the root node, then eps_i(k) and Gamma(k) for all i go "
              "to zero, despite agents do not achieve the desired consensus and the entire system get destabilized",
    hypotheses=(COMPROMISED, MARGINAL, PROTOCOL, IMP_BASED, ROOT_ATTACK), check=check_corollary23,
    paper_instances=lambda: [Instance("paper: Example 1, u_ac = 1 on agent 1", example_1_case(1)),
                             Instance("oscillators, IMP rotation attack on agent 2", oscillator_case(2, ROTATION))],
    strategy=lambda: attacked_designs(kinds=("imp", "const"), targets="root", channels=("actuator",), spectra=("inside",)),
    failure_kinds=kinds_with_readings((), ROOT_READINGS, GENERATED_READINGS),
    method="Exact long-run behaviour of every agent's eps, of the edge differences and of every state." + ROOT_NOTE
           + GENERATED_NOTE,
)

CLAIMS = (COROLLARY_21, COROLLARY_22, COROLLARY_23)
