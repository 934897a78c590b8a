"""Theorem 3: the attacker's internal model principle (Def. 3, eqs. 20-20c, Im_14, Im_15).

Each long-run statement is decided from the exact linear structure
(:mod:`verify.response`, :mod:`verify.longrun`): the attack generator is put into the
state, and the minimal part that the attack reaches and each agent's state sees decides
whether that state converges, stays bounded or grows without bound.
"""

from __future__ import annotations

from dataclasses import replace

from sim import Case
from theorems.claim import Claim, Hypothesis, Instance, Outcome, behaviour_status
from theorems.instances import CaseInstance
from verify.response import Decision, agent_output, decide
from verify import Status
from verify.longrun import CONVERGES, UNBOUNDED
from verify.verdict import DecidedBy

from .fixtures import ROTATION, SIN_K, attacked_designs, example_1_case, oscillator_case
from .hypotheses import (
    COMPROMISED,
    DEF2,
    GENERATED_NOTE,
    GENERATED_READINGS,
    IMP_BASED,
    IMP_HYPOTHESIS,
    MARGINAL,
    PROTOCOL,
    READINGS,
    READINGS_NOTE,
    ROOT_ATTACK,
    ROOT_HYPOTHESIS,
    ROOT_NOTE,
    ROOT_READINGS,
    S_READING,
    compromised_by_reading,
    imp_readings,
    kinds_with_readings,
    reading_kind,
    reading_kinds,
    root_readings,
    with_readings,
)


def _agent_behaviours(case: Case) -> list[Decision]:
    """Each agent's state from rest under the attack, decided exactly."""
    return [decide(case, agent_output(case, i), True, f"x_{i + 1}") for i in range(case.graph.n)]


# --- theorem-3.1 ------------------------------------------------------------------------


def check_theorem31(inst: CaseInstance) -> Outcome:
    """Every agent's state is unbounded under the attack (from rest), decided exactly."""
    decisions = tuple(_agent_behaviours(inst.case))
    found = [d.behaviour for d in decisions]
    evidence = {"agent_behaviour": {str(i + 1): b for i, b in enumerate(found)}}
    status = behaviour_status(found, all(b == UNBOUNDED for b in found))
    if status is Status.PROVED:
        return Outcome(status, "every agent's state grows without bound (exact linear structure).", 1.0,
                       evidence, DecidedBy.LINEAR_STRUCTURE, decisions=decisions)
    if status is Status.INCONCLUSIVE:
        return Outcome(status, "some agent's long-run behaviour is undecided", 0.0, evidence,
                       DecidedBy.LINEAR_STRUCTURE)
    calm = [i + 1 for i, b in enumerate(found) if b != UNBOUNDED]
    return Outcome(Status.REFUTED,
                   f"this IMP-based attack with S(k) != 0 or on a root node leaves agents {calm} bounded: it does not "
                   "destabilize the complete network", -1.0, evidence, DecidedBy.LINEAR_STRUCTURE, decisions=decisions)


def check_theorem31_readings(inst: CaseInstance) -> Outcome:
    """:func:`check_theorem31`, with the readings of "on a root node" and of Def. 3 that the instance meets."""
    return with_readings(check_theorem31(inst), {ROOT_HYPOTHESIS: root_readings(inst), IMP_HYPOTHESIS: imp_readings(inst)})


THEOREM_31 = Claim(
    id="theorem-3.1",
    where="Theorem 3, part 1 (eqs. 20-20c, Im_14)",
    statement="An IMP-based attack destabilizes the complete network, if S(k) != 0, i.e., if attack is on a root node",
    hypotheses=(COMPROMISED, MARGINAL, PROTOCOL, IMP_BASED, ROOT_ATTACK),
    check=check_theorem31_readings,
    paper_instances=lambda: [
        Instance("paper: Example 1, u_ac = 1 on agent 1", example_1_case(1)),
        Instance("paper: oscillators, u_2^a = sin(k) on agent 2 (called IMP-based in Sec. V-B)", oscillator_case(2, SIN_K)),
        Instance("oscillators, the IMP attack w(k+1) = A w(k) on agent 2", oscillator_case(2, ROTATION)),
    ],
    strategy=lambda: attacked_designs(targets="root", kinds=("imp", "const"), channels=("actuator",), spectra=("inside",)),
    failure_kinds=kinds_with_readings((), ROOT_READINGS, GENERATED_READINGS),
    method="Exact: the attack generator joins the state; the minimal part each agent's state sees decides growth. "
           "A sensor attack on a root has S(k) = 0 (r^T Lhat = 0), and attacks on two roots can cancel in S, so "
           "the two readings differ." + ROOT_NOTE + GENERATED_NOTE,
)


# --- theorem-3.2 ------------------------------------------------------------------------


def check_theorem32(inst: CaseInstance) -> Outcome:
    """Every state bounded, and every agent reachable from a compromised one deviates."""
    case = inst.case
    decisions = tuple(_agent_behaviours(case))
    bounded = [d.behaviour for d in decisions]
    deviation = bounded  # the attack's effect from rest: bounded or not, and whether it tends to 0
    readings = compromised_by_reading(inst)
    reach = {r: sorted({int(i) for a in hit for i in case.graph.reachable_from(a)} - set(hit))  # intact agents
             for r, hit in readings.items()}
    evidence = {"agent_behaviour": {str(i + 1): b for i, b in enumerate(bounded)},
                "intact_reachable_from_compromised": {r: [i + 1 for i in reach[r]] for r in READINGS}}
    grown = [i + 1 for i, b in enumerate(bounded) if b == UNBOUNDED]
    calm = {r: [i + 1 for i in reach[r] if deviation[i] == CONVERGES] for r in READINGS}
    failed = [r for r in READINGS if calm[r]]
    if behaviour_status(bounded, not grown and not failed) is Status.INCONCLUSIVE:
        return Outcome(Status.INCONCLUSIVE, "some agent's long-run behaviour is undecided", 0.0, evidence,
                       DecidedBy.LINEAR_STRUCTURE)
    if grown:
        kinds = "/".join(sorted({a.signal.kind for a in case.attacks}))
        where = f"a {kinds} attack on agent(s) {[a + 1 for a in readings[DEF2]]}"
        if any(w.random for w in inst.signals):  # a statement about the input class, not about one realization
            evidence["reading"] = RANDOM_READING
            summary = (f"{where} reaches a mode of the loop on or outside the unit circle: some bounded input of its "
                       f"class makes agents {grown} unbounded (BIBO; for independent draws, almost surely), so it can "
                       "cause instability; this says nothing of one finite realization")
        else:
            summary = f"{where} makes agents {grown} unbounded: it does cause instability"
        return Outcome(Status.REFUTED, summary, -1.0, evidence, DecidedBy.LINEAR_STRUCTURE, kind="instability",
                       decisions=decisions)
    if failed:
        return Outcome(Status.REFUTED, f"intact agents {calm[failed[0]]} are reachable from a compromised agent but do "
                       f"not deviate, with compromised read as in {failed[0]} ({reading_kind(failed)})",
                       -0.5, evidence, DecidedBy.LINEAR_STRUCTURE, kind=reading_kind(failed, "no deviation, "),
                       decisions=decisions)
    return Outcome(Status.PROVED, "every state stays bounded and every reachable agent deviates (exact).", 1.0,
                   evidence, DecidedBy.LINEAR_STRUCTURE, decisions=decisions)


#: What a decision about a random attack is about (Def. 3: no dynamics), said in the evidence.
RANDOM_READING = ("a random attack is read as the class of bounded inputs it draws from: 'unbounded' means the attack "
                  "channel reaches a loop mode on or outside the unit circle, so some bounded input (and, for "
                  "independent draws, almost every realization) makes the state unbounded; 'bounded' means every "
                  "bounded input keeps it bounded (BIBO)")
#: The hypothesis of part 2 read by each pair of readings (Def. 3, where the attack is).
SOME_READINGS = ", some readings of the hypothesis only"


def part2_readings(inst: CaseInstance) -> tuple[str, ...]:
    """The reading pairs under which "non-IMP, or IMP with S(k) = 0" holds: not (IMP-based and S(k) != 0 / on a root)."""
    imp, roots = imp_readings(inst), root_readings(inst)
    return tuple(f"Def. 3 {g}; {'S(k) = 0' if r == S_READING else 'not on a root node'}"
                 for g in GENERATED_READINGS for r in ROOT_READINGS if not (g in imp and r in roots))


def check_theorem32_readings(inst: CaseInstance) -> Outcome:
    """:func:`check_theorem32`, with the reading pairs under which the hypothesis holds (a refutation under some only is apart)."""
    out = check_theorem32(inst)
    held = part2_readings(inst)
    out = replace(out, evidence={**out.evidence, "hypothesis_readings": list(held)})
    if out.status is not Status.REFUTED or len(held) == len(GENERATED_READINGS) * len(ROOT_READINGS):
        return out
    return replace(out, kind=out.kind + SOME_READINGS, summary=f"{out.summary} (the hypothesis holds under {list(held)} only)")


_PART2_KINDS = ("instability",) + reading_kinds("no deviation, ")

THEOREM_32 = Claim(
    id="theorem-3.2",
    where="Theorem 3, part 2 (eqs. Im_15)",
    statement="Any non-IMP based attack or IMP-based attack with S(k) = 0 deviates agents from the desired consensus "
              "behavior but does not cause instability, if agents are reachable from the compromised one",
    hypotheses=(COMPROMISED, MARGINAL, PROTOCOL,
                Hypothesis("non-IMP attack, or IMP with S(k) = 0 (eq. 20c) / not on a root node (some reading, exact)",
                           lambda inst: bool(part2_readings(inst)))),
    check=check_theorem32_readings,
    paper_instances=lambda: [
        Instance("paper: oscillators, u_3^a = sin(k) on agent 3 (non-root)", oscillator_case(3, SIN_K)),
        Instance("paper: oscillators, u_2^a = sin(k) on agent 2 (root; not IMP for eq. d1)", oscillator_case(2, SIN_K)),
        Instance("Example 1 graph, u_ac = 1 on agent 3 (non-root)", example_1_case(3)),
    ],
    strategy=attacked_designs,
    failure_kinds=_PART2_KINDS + tuple(k + SOME_READINGS for k in _PART2_KINDS),
    method="Exact linear structure per agent: bounded or not from rest; deviation = the error to the attack-free run "
           "does not tend to 0. " + RANDOM_READING[0].upper() + RANDOM_READING[1:] + "." + READINGS_NOTE + ROOT_NOTE
           + GENERATED_NOTE,
)


CLAIMS = (THEOREM_31, THEOREM_32)
