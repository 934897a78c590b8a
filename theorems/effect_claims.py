"""What attacks do to the local errors and to Gamma: Theorems 2.1, 2.2, 4, Corollaries 1-2, Lemma 3.

Each conclusion is a set of long-run statements about outputs of the exact linear
system (:mod:`theorems.linear`): ``eps_i`` (eq. 2), the edge differences whose squares
make ``Gamma`` (eq. d71), the agents' states, and the error to the attack-free run.
``eps_i`` is read as eq. (2) defines it, from the true states; under a sensor attack the
error an agent measures (d91a, from ``x^c``) differs, and a neighbour that tracks a
corrupted measurement keeps a nonzero true ``eps_i``.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from hypothesis import assume
from hypothesis import strategies as st

from sim import Case
from sim.attack import CHANNELS
from verify import Status
from verify.longrun import CONVERGES, UNBOUNDED, UNDECIDED

from . import strategies
from .attack_claims import (
    IMP_BASED,
    MARGINAL,
    PROTOCOL,
    ROTATION,
    COMPROMISED,
    S_NONZERO,
    _example_1_case,
    _oscillator_case,
)
from .predicates import (
    DEF2,
    READINGS,
    READINGS_NOTE,
    compromised_by_reading,
    every_listed_agent_compromised,
    reading_kind,
    reading_kinds,
    s_nonzero,
    single_integrators_unit_gain,
)
from .claim import Claim, Hypothesis, Instance, Outcome
from .design_claims import THEOREM_1, _designs, _paper_designs, check_theorem1
from .linear import Decision, agent_output, decide, edge_differences, error_outputs, select_rows


def _intact(case: Case, spec: dict[str, Any]) -> dict[str, list[int]]:
    """The intact agents under each reading of "compromised"."""
    hit = compromised_by_reading(spec) if case.attacks else {r: () for r in READINGS}
    return {r: [i for i in range(case.graph.n) if i not in hit[r]] for r in READINGS}


def _eps_rows(case: Case, agents: list[int]) -> list[int]:
    n = case.model.n
    return [i * n + a for i in agents for a in range(n)]


def _outcome(ok: bool, undecided: bool, good: str, bad: str, evidence: dict, spec: dict,
             decisions: tuple[Decision, ...] = ()) -> Outcome:
    if undecided:
        return Outcome(Status.INCONCLUSIVE, "a long-run behaviour is undecided", 0.0, evidence, spec, "exact linear structure")
    if ok:
        return Outcome(Status.PROVED, good, 1.0, evidence, spec, "exact linear structure", decisions=decisions)
    return Outcome(Status.REFUTED, bad, -1.0, evidence, spec, "exact linear structure", decisions=decisions)


# --- theorem-2.1 and lemma-3: the attack-free protocol and the predictor ----------------------

THEOREM_21 = Claim(
    id="theorem-2.1", where="Theorem 2, part 1",
    statement="All agents reach consensus if f_i(k) = 0 for all i",
    hypotheses=THEOREM_1.hypotheses, check=check_theorem1, paper_instances=_paper_designs, strategy=_designs,
    method="As Theorem 1 (exact). The hypothesis 'A_c in (5) is Schur' is read as A - c lambda_i BK Schur for "
           "i >= 2: A_c itself has A's eigenvalues (lambda_1 = 0), so it is never Schur for the marginally stable A "
           "the paper assumes, and the literal reading would make the theorem vacuous there.",
)

LEMMA_3 = Claim(
    id="lemma-3", where="Lemma 3, eqs. (d3)-(eq_d61)",
    statement="the expected state predictor state xhat(k) converges to the desired consensus value",
    hypotheses=THEOREM_1.hypotheses, check=check_theorem1, paper_instances=_paper_designs, strategy=_designs,
    method="The predictor (d11a) is xhat(k+1) = A_c xhat(k) (eq. d6), the attack-free protocol itself, so the "
           "decision is Theorem 1's (exact) applied to xhat(0).",
)


# --- theorem-2.2 --------------------------------------------------------------------------------


def _reachable_intact(case: Case, attacked: tuple[int, ...]) -> list[int]:
    return sorted({int(i) for a in attacked for i in case.graph.reachable_from(a)} - set(attacked))


def check_theorem22(spec: dict[str, Any]) -> Outcome:
    """Every intact agent reachable from a compromised one: ``x_i - xhat_i`` does not tend to 0.

    Decided under both readings of "compromised" (:data:`theorems.predicates.READINGS`).
    """
    case = Case.from_dict(spec)
    readings = compromised_by_reading(spec)
    reach = {r: _reachable_intact(case, a) for r, a in readings.items()}
    made = {i: decide(case, agent_output(case, i), True, f"x_{i + 1} - xhat_{i + 1}")
            for i in sorted(set().union(*reach.values()))}
    found = {i: d.behaviour for i, d in made.items()}
    calm = {r: [i + 1 for i in reach[r] if found[i] == CONVERGES] for r in READINGS}
    failed = [r for r in READINGS if calm[r]]
    evidence = {"deviation": {str(i + 1): b for i, b in found.items()},
                "readings": {r: {"compromised": [a + 1 for a in readings[r]], "intact_reachable": [i + 1 for i in reach[r]],
                                 "not_deviating": calm[r]} for r in READINGS}}
    if UNDECIDED in found.values():
        return _outcome(True, True, "", "", evidence, spec)
    if not failed:
        return _outcome(True, False, "every intact agent reachable from a compromised one deviates from the attack-free "
                        "run (both readings of 'compromised')", "", evidence, spec, tuple(made.values()))
    r = failed[0]
    return replace(_outcome(False, False, "", f"intact agents {calm[r]} are reachable from a compromised agent but do not "
                            f"deviate, with compromised read as in {r} ({reading_kind(failed)})", evidence, spec,
                            tuple(made.values())), kind=reading_kind(failed))


@st.composite
def _attacked(draw: st.DrawFn, kinds: tuple[str, ...] = ("const", "sin", "imp", "random"), targets: str = "any",
              channels: tuple[str, ...] = CHANNELS, marginal: bool = True, integrators: bool = False,
              spectra: tuple[str, ...] = strategies.SPECTRA, max_tables: int = 3) -> dict[str, Any]:
    graph = draw(strategies.digraphs(min_agents=2, max_agents=5))
    if integrators:
        model_spec = {"model": "single-integrator"}
        from sim import AgentModel

        model = AgentModel.named("single-integrator")
        gain = {"K": [[1.0]], "c": 1.0}
    else:
        model = draw(strategies.agent_models(n=(1, 3), m=(1, 2), kind="marginal" if marginal else "any"))
        dare = draw(strategies.dare_gains(model))
        c = draw(strategies.coupling_gains(model, dare.K, graph, inside=True))
        model_spec = {"A": model.A.tolist(), "B": model.B.tolist()}
        gain = {"K": dare.K.tolist(), "c": c}
    tables = draw(strategies.attacks(graph.n, model.n, model.m, graph=graph, A=model.A, max_attacked=2, max_tables=max_tables,
                                     kinds=kinds, targets=targets, channels=channels, spectra=spectra))
    spec = {"agents": model_spec, "graph": {"edges": graph.edges(), "agents": graph.n}, "gain": gain, "attack": tables}
    assume(every_listed_agent_compromised(spec))  # Def. 2: draw attacks that inject something
    return spec


THEOREM_22 = Claim(
    id="theorem-2.2", where="Theorem 2, part 2 (eqs. 13-19)",
    statement="The intact agent deviates from the desired consensus value if it is reachable from a compromised agent",
    hypotheses=(COMPROMISED, PROTOCOL),
    check=check_theorem22,
    paper_instances=lambda: [Instance("paper: oscillators, u_3^a = sin(k) on agent 3", _oscillator_case(3, {"signal": "sin"})),
                             Instance("paper: Example 1, u_ac = 1 on agent 1", _example_1_case(1))],
    strategy=lambda: _attacked(marginal=False),
    failure_kinds=reading_kinds(),
    method="Exact: for each intact agent reachable from a compromised one, does x_i - xhat_i (the attack's effect, "
           "from e(0) = 0) tend to 0? Deviation is read as the proof reads it (eq. 19, 'at steady state'): an attack "
           "that dies out leaves no deviation. A random attack counts as an arbitrary bounded input." + READINGS_NOTE,
)


# --- theorem-4 and corollary-1 ---------------------------------------------------------------------


def _eps_and_gamma(spec: dict[str, Any]) -> tuple[dict[str, Decision], Decision, dict[int, Decision]]:
    """The intact agents' eps (per reading), the edge differences and each state, every initial state (exact)."""
    case = Case.from_dict(spec)
    eps = error_outputs(case)
    none = Decision("none", None, False, CONVERGES)
    eps_by: dict[str, Decision] = {}
    intact_by = _intact(case, spec)
    for r, intact in intact_by.items():
        same = next((d for q, d in eps_by.items() if intact_by[q] == intact), None)
        eps_by[r] = same or (decide(case, select_rows(eps, _eps_rows(case, intact)), False,
                                    f"eps of the intact agents ({r})") if intact else none)
    gamma_b = decide(case, edge_differences(case), False, "edge differences (Gamma)") if case.graph.adjacency.nnz else none
    states = {i: decide(case, agent_output(case, i), False, f"x_{i + 1}") for i in range(case.graph.n)}
    return eps_by, gamma_b, states


def _made(*decisions: Decision) -> tuple[Decision, ...]:
    out: list[Decision] = []
    for d in decisions:
        if d.C is not None and all(d is not o for o in out):
            out.append(d)
    return tuple(out)


def _by_reading(ok: dict[str, bool], undecided: bool, good: str, bad: dict[str, str], evidence: dict, spec: dict,
                decisions: tuple[Decision, ...]) -> Outcome:
    """One outcome from the conclusion under each reading; the kind names the readings it fails under."""
    failed = [r for r in READINGS if not ok[r]]
    out = _outcome(not failed, undecided, good, bad[failed[0]] + f" ({reading_kind(failed)})" if failed else "",
                   evidence, spec, decisions)
    return replace(out, kind=reading_kind(failed)) if failed and out.status is Status.REFUTED else out


def check_theorem4(spec: dict[str, Any]) -> Outcome:
    """``eps_i -> 0`` for intact agents (every initial state) while the agents do not reach consensus."""
    e, g, _ = _eps_and_gamma(spec)
    eps_b, gamma_b = {r: d.behaviour for r, d in e.items()}, g.behaviour
    evidence = {"eps_intact": eps_b, "edge_differences": gamma_b}
    return _by_reading({r: eps_b[r] == CONVERGES and gamma_b != CONVERGES for r in READINGS},
                       UNDECIDED in (*eps_b.values(), gamma_b),
                       "the intact agents' local errors tend to 0 while the agents do not reach consensus",
                       {r: f"under this constant attack the intact agents' local errors are {eps_b[r]}"
                           + (", not tending to 0" if eps_b[r] != CONVERGES else "")
                           + f"; the edge differences behind Gamma are {gamma_b}" for r in READINGS},
                       evidence, spec, _made(*e.values(), g))


THEOREM_4 = Claim(
    id="theorem-4", where="Theorem 4 (eqs. si_1-c14)",
    statement="single integrator dynamics under a constant attack signal f(k): the local neighborhood tracking error "
              "for intact agents is zero while agents do not reach the desired consensus",
    hypotheses=(COMPROMISED,
                Hypothesis("single integrators, u = -Lhat x + f: A = B = 1 and c K = 1 (eqs. si_1-si_2, exact)",
                           single_integrators_unit_gain),
                Hypothesis("constant attack (every table const)", lambda s: all(t["signal"] == "const" for t in s["attack"]))),
    check=check_theorem4,
    paper_instances=lambda: [Instance("paper: Example 1, u_ac = 1 on agent 1", _example_1_case(1)),
                             Instance("Example 1 graph, u_ac = 1 on agent 3", _example_1_case(3))],
    strategy=lambda: _attacked(kinds=("const",), integrators=True),
    failure_kinds=reading_kinds(),
    method="Exact long-run behaviour of the intact agents' eps (every initial state) and of the edge differences "
           "x_i - x_j (Gamma)." + READINGS_NOTE,
)


def check_corollary1(spec: dict[str, Any]) -> Outcome:
    """Under an IMP attack the intact local errors vanish while consensus is lost (x or Gamma)."""
    e, g, made = _eps_and_gamma(spec)
    eps_b, gamma_b = {r: d.behaviour for r, d in e.items()}, g.behaviour
    states = {i: d.behaviour for i, d in made.items()}
    lost = gamma_b != CONVERGES or UNBOUNDED in states.values()
    evidence = {"eps_intact": eps_b, "edge_differences": gamma_b, "states": {str(i + 1): b for i, b in states.items()}}
    return _by_reading({r: eps_b[r] == CONVERGES and lost for r in READINGS}, UNDECIDED in (*eps_b.values(), gamma_b),
                       "the intact local errors tend to 0 (an H-infinity design on eps sees nothing) while consensus is lost",
                       {r: (f"under this IMP-based attack the intact agents' local errors do not tend to 0 (they are "
                            f"{eps_b[r]}), so an eps-based H-infinity protocol still sees it (edge differences: {gamma_b})")
                           if eps_b[r] != CONVERGES else
                           "under this IMP-based attack the intact local errors tend to 0 but consensus is not lost"
                           for r in READINGS},
                       evidence, spec, _made(*e.values(), g, *made.values()))


COROLLARY_1 = Claim(
    id="corollary-1", where="Corollary 1 (eq. hin)",
    statement="Let the attacker design its attack signal using the internal model principle approach described in "
              "Theorem 3. Then, it bypasses the H-infinity control protocol",
    hypotheses=(COMPROMISED, MARGINAL, PROTOCOL, IMP_BASED),
    check=check_corollary1,
    paper_instances=lambda: [Instance("paper: Example 1, u_ac = 1 on agent 1", _example_1_case(1)),
                             Instance("oscillators, IMP rotation attack on agent 2", _oscillator_case(2, ROTATION)),
                             Instance("oscillators, IMP rotation attack on agent 3", _oscillator_case(3, ROTATION))],
    strategy=lambda: _attacked(kinds=("imp", "const"), spectra=("inside",)),
    failure_kinds=reading_kinds(),
    method="Read as its proof argues (via Theorem 4): the intact agents' eps -> 0 while consensus is lost "
           "(Gamma does not tend to 0, or the states grow). Exact long-run decisions." + READINGS_NOTE,
)


# --- corollary-2 -----------------------------------------------------------------------------------


def check_corollary21(spec: dict[str, Any]) -> Outcome:
    e, g, _ = _eps_and_gamma({**spec, "attack": []})
    eps_b, gamma_b = e[DEF2].behaviour, g.behaviour  # no attack: every agent intact under both readings
    return _outcome(eps_b == CONVERGES and gamma_b == CONVERGES, UNDECIDED in (eps_b, gamma_b),
                    "without attack Gamma and every eps_i tend to 0", f"eps: {eps_b}; Gamma: {gamma_b}",
                    {"eps": eps_b, "edge_differences": gamma_b}, spec, _made(e[DEF2], g))


def check_corollary22(spec: dict[str, Any]) -> Outcome:
    e, g, _ = _eps_and_gamma(spec)
    eps_b, gamma_b = {r: d.behaviour for r, d in e.items()}, g.behaviour
    return _by_reading({r: eps_b[r] == CONVERGES and gamma_b != CONVERGES for r in READINGS},
                       UNDECIDED in (*eps_b.values(), gamma_b), "intact eps_i -> 0 while Gamma does not",
                       {r: "under this IMP-based attack on a non-root node "
                           + (f"the intact agents' local errors are {eps_b[r]}, not tending to 0" if eps_b[r] != CONVERGES
                              else "Gamma tends to 0 as well") for r in READINGS},
                       {"eps_intact": eps_b, "edge_differences": gamma_b}, spec, _made(*e.values(), g))


def check_corollary23(spec: dict[str, Any]) -> Outcome:
    case = Case.from_dict(spec)
    made = (decide(case, error_outputs(case), False, "eps of every agent"),
            decide(case, edge_differences(case), False, "edge differences (Gamma)"),
            *(decide(case, agent_output(case, i), False, f"x_{i + 1}") for i in range(case.graph.n)))
    eps_b, gamma_b, states = made[0].behaviour, made[1].behaviour, [d.behaviour for d in made[2:]]
    ok = eps_b == CONVERGES and gamma_b == CONVERGES and all(b == UNBOUNDED for b in states)
    return _outcome(ok, UNDECIDED in (eps_b, gamma_b, *states),
                    "every eps_i and Gamma tend to 0 while every state grows without bound",
                    f"under this IMP-based attack on a root node the local errors are {eps_b} and Gamma's edge "
                    f"differences {gamma_b} (not both tending to 0), with the states {sorted(set(states))}",
                    {"eps_all": eps_b, "edge_differences": gamma_b, "states": states}, spec, made)


_NON_ROOT = Hypothesis("on a non-root node (S(k) = 0, exact)", lambda s: not s_nonzero(s))
_ROOT = S_NONZERO

COROLLARY_21 = Claim(
    id="corollary-2.1", where="Corollary 2, part 1",
    statement="Gamma(k) and eps_i(k) for all i converge to zero, if there is no attack. Moreover, agents achieve the "
              "desired consensus",
    hypotheses=THEOREM_1.hypotheses, check=check_corollary21, paper_instances=_paper_designs, strategy=_designs,
    method="Exact long-run behaviour of eps and of the edge differences, every initial state, no attack.",
)
COROLLARY_22 = Claim(
    id="corollary-2.2", where="Corollary 2, part 2",
    statement="If the attacker designs an IMP-based attack on the non-root node, then eps_i(k) for i in N_int "
              "converges to zero, but Gamma(k) does not converge to zero",
    hypotheses=(COMPROMISED, MARGINAL, PROTOCOL, IMP_BASED, _NON_ROOT), check=check_corollary22,
    paper_instances=lambda: [Instance("Example 1 graph, u_ac = 1 on agent 3", _example_1_case(3)),
                             Instance("oscillators, IMP rotation attack on agent 3", _oscillator_case(3, ROTATION))],
    strategy=lambda: _attacked(kinds=("imp", "const"), targets="non-root", spectra=("inside",)),
    failure_kinds=reading_kinds(),
    method="Exact long-run behaviour of the intact agents' eps and of the edge differences." + READINGS_NOTE,
)
COROLLARY_23 = Claim(
    id="corollary-2.3", where="Corollary 2, part 3",
    statement="If the attacker designs an IMP-based attack on the root node, then eps_i(k) and Gamma(k) for all i go "
              "to zero, despite agents do not achieve the desired consensus and the entire system get destabilized",
    hypotheses=(COMPROMISED, MARGINAL, PROTOCOL, IMP_BASED, _ROOT), check=check_corollary23,
    paper_instances=lambda: [Instance("paper: Example 1, u_ac = 1 on agent 1", _example_1_case(1)),
                             Instance("oscillators, IMP rotation attack on agent 2", _oscillator_case(2, ROTATION))],
    strategy=lambda: _attacked(kinds=("imp", "const"), targets="root", channels=("actuator",), spectra=("inside",)),
    method="Exact long-run behaviour of every agent's eps, of the edge differences and of every state.",
)

CLAIMS = (THEOREM_21, THEOREM_22, THEOREM_4, COROLLARY_1, COROLLARY_21, COROLLARY_22, COROLLARY_23, LEMMA_3)
