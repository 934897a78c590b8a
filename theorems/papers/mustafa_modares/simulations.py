"""Sec. V, the simulation section's claims, over every choice consistent with the text.

Sec. V-B (leaderless oscillators, eq. d1): the graph is "the same graph topology" as the
AUV figure, which is missing; every 5-agent digraph with at most 5 unit edges in which
agent 2 is a root, agent 3 is not and agents 4 and 5 are reachable from 3
(:func:`.fixtures.five_agent_graphs`) is checked, with ``c`` the midpoint of the
admissible interval that contains 1 (or of the next one) at which Theorem 1's condition is
proved exactly (a float scan proposes the intervals; the chosen ``c`` is certified), and
``theta = 0.3`` (the paper gives neither). Sec. V-A (the AUVs, leader-follower) is checked on the sparsest such
follower graphs. Each figure's statement is decided from the exact linear structure.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sim import AgentModel, Case, Digraph, augmented_graph, dare_gain
from theorems.claim import Basis, Claim, Hypothesis, Instance, Outcome, behaviour_status
from verify.response import agent_output, attack_response, error_outputs
from theorems.instances import graph_of
from verify import Status
from verify.systems import case_graph
from verify.consensus import consensus_verdict
from verify.exact import submatrix
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, Behaviour
from verify.region import Interval, admissible_c
from verify.spectrum import nonzero_eigenvalues
from verify.verdict import DecidedBy

from .checks import eps_rows, resilient_behaviour
from .fixtures import SIN_K, consistent_with_text, digraph_case, five_agent_graphs

#: The attack u^a = sin(k) of Sec. V-B on the actuator channel.
SIN_ACTUATOR = {"channel": "actuator", **SIN_K}


#: What a figure statement's status reads as in the evidence and the tally.
_WORDS = {Status.PROVED: "holds", Status.REFUTED: "fails", Status.INCONCLUSIVE: "undecided"}
#: The basis of a follower graph on which no c certifies every pinned mode.
CERTIFIED_MODES = Basis(DecidedBy.BALL_ARITHMETIC, words="certified modes")


@dataclass(frozen=True, eq=False)
class Choice:
    """One choice the text leaves open, the typed instance of the simulation claims.

    Attributes
    ----------
    graph : Digraph
        A 5-agent (follower) graph.
    c : float or None
        The coupling gain the figures use on it (see the module docstring); None when no
        ``c`` makes the protocol's modes Schur there.
    """

    graph: Digraph
    c: float | None


def choice_identity(choice: Choice) -> tuple[Any, ...]:
    """The exact key of a choice (:attr:`theorems.claim.Claim.identity`): the graph's agents, edges and exact
    weights, and ``c``; the checks read nothing else."""
    g = choice.graph
    return g.n, tuple(map(tuple, g.edges())), tuple(sorted((g.exact_weights or {}).items())), choice.c


#: Hypothesis of both claims: the graph is one the text allows.
CONSISTENT = Hypothesis("consistent with the text: 2 a root, 3 not, 4 and 5 reachable from 3",
                        lambda choice: consistent_with_text(choice.graph))


def attack_behaviour(case: Case, C: Any, from_rest: bool = False) -> Behaviour:
    """The exact long-run behaviour of the output ``C`` under the standard protocol and the case's attacks."""
    return attack_response(case, C, from_rest).behaviour


def _word(behaviours: Sequence[Behaviour], ok: bool) -> str:
    """``"holds"``, ``"fails"`` or ``"undecided"``: a statement on exact behaviours (:func:`theorems.claim.behaviour_status`)."""
    return _WORDS[behaviour_status(behaviours, ok)]


# --- sim-leaderless ---------------------------------------------------------------------------


def _proved_midpoint(intervals: Sequence[Interval], spec_at: Callable[[float], dict[str, Any]]) -> float | None:
    """The midpoint (6 decimals) of the first of ``intervals`` (a float scan's proposal) at which Theorem 1's
    condition is proved exactly on the case ``spec_at(c)`` (:func:`verify.consensus.consensus_verdict`, on
    :func:`verify.systems.case_graph`: with a leader, its augmented graph)."""
    for iv in intervals:
        high = iv.high if np.isfinite(iv.high) else 2 * iv.low + 1
        c = round(float(iv.low + high) / 2, 6)
        case = Case.from_dict(spec_at(c))
        design = dataclasses.replace(case.design, graph=case_graph(case))
        if consensus_verdict(design, leader=case.leader is not None).status is Status.PROVED:
            return c
    return None


def _c_for(graph: Digraph) -> float | None:
    if not graph.has_spanning_tree:
        return None
    model = AgentModel.named("oscillator")
    K = dare_gain(model).K
    eig = nonzero_eigenvalues(graph)
    intervals = admissible_c(model.A, model.B @ K, list(eig), samples=400)
    first = sorted(intervals, key=lambda i: not i.low < 1 < i.high)  # the one containing 1 first
    return _proved_midpoint(first, lambda c: {"agents": {"model": "oscillator"},  # the design alone, on this graph
                                              "graph": {"edges": graph.edges(), "agents": graph.n},
                                              "gain": {"Q": "identity", "R": "identity", "c": c}})


def _leaderless_spec(graph: Digraph, c: float, agent: int, compensator: bool) -> dict[str, Any]:
    spec = {"agents": {"model": "oscillator"}, "graph": {"edges": graph.edges(), "agents": 5},
            "gain": {"Q": "identity", "R": "identity", "c": c}, "attack": [{"agent": agent, **SIN_ACTUATOR}]}
    if compensator:
        spec["compensator"] = {"theta": 0.3}
    return spec


def leaderless_choice(spec: dict[str, Any]) -> Choice:
    """The typed instance of ``sim-leaderless``: the case's graph and the midpoint ``c`` of :func:`_c_for`."""
    graph = graph_of(spec)
    return Choice(graph, _c_for(graph))


def leaderless_case(choice: Choice) -> dict[str, Any] | None:
    """A refuted choice as a case: the oscillators of Fig. s3a on its graph (u_2^a = sin(k), no compensator)."""
    return None if choice.c is None else _leaderless_spec(choice.graph, choice.c, 2, False)


def _found(names: Sequence[str], behaviours: Sequence[Behaviour]) -> str:
    """What the exact decision found, in words: ``"x_1 bounded, x_2 converges to 0"``."""
    return ", ".join(f"{n} {b}" for n, b in zip(names, behaviours))


def _finding(statement: str, found: str) -> str:
    """A failed statement as the finding it is: ``"s3a: the paper states X; decided: not so (found)"``."""
    tag, _, text = statement.partition(": ")
    return f"{tag}: the paper states {text}; decided: not so ({found})"


def _statements_outcome(results: dict[str, str], found: dict[str, str], evidence: dict[str, Any], where: str,
                        figures: str) -> Outcome:
    """A graph's outcome from its statements' words (:func:`_word`): refuted by any that fails (the summary
    names each as the paper's statement and what was decided instead, ``found``), inconclusive while any is
    undecided, proved when every one holds."""
    failed = [k for k, v in results.items() if v == "fails"]
    evidence = {**evidence, "decided": found}
    if failed:
        return Outcome(Status.REFUTED, f"{where}: " + "; ".join(_finding(k, found[k]) for k in failed), -len(failed),
                       evidence, DecidedBy.LINEAR_STRUCTURE)
    if "undecided" in results.values():
        return Outcome(Status.INCONCLUSIVE, "some statement undecided", 0.0, evidence, DecidedBy.LINEAR_STRUCTURE)
    return Outcome(Status.PROVED, f"every statement of {figures} holds on this graph", 1.0, evidence,
                   DecidedBy.LINEAR_STRUCTURE)


def check_leaderless(choice: Choice) -> Outcome:
    """Figs. s3a, s3b, s1, s2 on one consistent graph (see the module docstring)."""
    graph, c = choice.graph, choice.c
    if c is None:
        return Outcome(Status.INCONCLUSIVE, "no coupling gain makes A - c lambda_i BK Schur", 0.0, {}, DecidedBy.NUMERIC)
    results: dict[str, str] = {}
    found: dict[str, str] = {}

    def record(statement: str, names: Sequence[str], behaviours: Sequence[Behaviour], ok: bool) -> None:
        results[statement] = _word(behaviours, ok)
        found[statement] = _found(names, behaviours)

    every = [f"x_{i + 1}" for i in range(5)]
    s3a = Case.from_dict(_leaderless_spec(graph, c, 2, False))
    states = [attack_behaviour(s3a, agent_output(s3a, i)) for i in range(5)]
    record("s3a: the attack on agent 2 destabilizes the entire network", every, states,
           all(b == UNBOUNDED for b in states))
    s3b = Case.from_dict(_leaderless_spec(graph, c, 2, True))
    err = resilient_behaviour(s3b, 0.3)
    record("s3b: with the compensator the states achieve the desired consensus", ["x - xhat"], [err], err == CONVERGES)
    s1 = Case.from_dict(_leaderless_spec(graph, c, 3, False))
    dev = [attack_behaviour(s1, agent_output(s1, i), from_rest=True) for i in (3, 4)]
    eps = attack_behaviour(s1, submatrix(error_outputs(s1), rows=eps_rows(s1, [0, 1, 3, 4])))
    record("s1a: agents 4 and 5 do not converge to the desired consensus value",
           ["the deviation of agent 4", "of agent 5"], dev, all(b in (BOUNDED, UNBOUNDED) for b in dev))
    record("s1b: the local errors of the intact agents go to zero", ["eps of agents 1, 2, 4, 5"], [eps], eps == CONVERGES)
    s2 = Case.from_dict(_leaderless_spec(graph, c, 3, True))
    err3 = resilient_behaviour(s2, 0.3)
    record("s2: with the compensator the states achieve the desired consensus", ["x - xhat"], [err3], err3 == CONVERGES)
    return _statements_outcome(results, found, {"c": c, "theta": 0.3, "statements": results},
                               f"on the graph {graph.edges()}", "Figs. s1-s3")


def tally(outcomes: list[Outcome]) -> str:
    """How often each figure statement holds and fails over the choices."""
    counts: dict[str, dict[str, int]] = {}
    for o in outcomes:
        for statement, result in o.evidence.get("statements", {}).items():
            counts.setdefault(statement, {}).setdefault(result, 0)
            counts[statement][result] += 1
    parts = [f"{s.split(':')[0]} {'holds' if r.get('fails', 0) == 0 and r.get('undecided', 0) == 0 else 'fails'} "
             f"({', '.join(f'{k} {v}' for k, v in sorted(r.items()))})" for s, r in counts.items()]
    return f"Over {len(outcomes)} choices consistent with the text: " + "; ".join(parts) + "."


SIM_LEADERLESS = Claim(
    id="sim-leaderless", where="Sec. V-B, Figs. s3, s1, s2",
    statement="(s3a) the compromised agent 2 destabilizes the entire network; (s3b) with the compensator the system "
              "states achieve the desired consensus behavior; (s1) agents 4 and 5 reachable from agent 3 do not converge "
              "to the desired consensus value and the local neighborhood tracking error goes to zero for intact agents; "
              "(s2) with the compensator the states achieve the desired consensus and the local error goes to zero",
    hypotheses=(CONSISTENT,),
    check=check_leaderless,
    paper_instances=lambda: [Instance(f"5-agent graph {g.edges()}", digraph_case(g)) for g in five_agent_graphs()],
    strategy=None,
    aggregate=tally,
    prepare=leaderless_choice,
    to_case=leaderless_case,
    identity=choice_identity,
    method="Every unit-weight 5-agent digraph with at most 5 edges consistent with the text; c the midpoint of the "
           "admissible interval containing 1 (Theorem 1's condition proved exactly there), theta = 0.3; attack "
           "u^a = sin(k) from k = 0; each figure's statement "
           "decided from the exact linear structure (with the compensator: x - xhat -> 0).",
)


# --- sim-leader-follower ---------------------------------------------------------------------

AUV_SIN = {"channel": "actuator", "signal": "sin", "amplitude": 10.0, "frequency": 1.0, "start": 61}
AUV_CONST = {"channel": "actuator", "signal": "const", "amplitude": 5.0, "start": 61}


def _auv_spec(graph: Digraph, c: float, attack: dict[str, Any] | None, agent: int, compensator: bool) -> dict[str, Any]:
    spec: dict[str, Any] = {
        "agents": {"model": "auv-diving"}, "graph": {"edges": graph.edges(), "agents": 5},
        "gain": {"Q": "identity", "R": "identity", "c": c},
        "leader": {"sign": -1, "listeners": [int(a) + 1 for a in graph.root_set], "relay": "network"},
    }
    if attack is not None:
        spec["attack"] = [{"agent": agent, **attack}]
    if compensator:
        spec["compensator"] = {"theta": 0.3, "start": 61}
    return spec


def _auv_c(graph: Digraph) -> float | None:
    base = Case.from_dict(_auv_spec(graph, 1.0, None, 1, False))
    aug = augmented_graph(base.graph, base.leader)
    if not aug.has_spanning_tree:
        return None
    eig = nonzero_eigenvalues(aug)  # the pinned Laplacian's: the leader's zero removed exactly
    intervals = admissible_c(base.model.A, base.design.BK, list(eig), samples=400)
    return _proved_midpoint(intervals, lambda c: _auv_spec(graph, c, None, 1, False))


def leader_follower_choice(spec: dict[str, Any]) -> Choice:
    """The typed instance of ``sim-leader-follower``: the case's follower graph and the ``c`` of :func:`_auv_c`
    (None on a graph the text does not allow, where the AUV network of Sec. V-A cannot be built)."""
    graph = graph_of(spec)
    return Choice(graph, _auv_c(graph) if consistent_with_text(graph) else None)


def leader_follower_case(choice: Choice) -> dict[str, Any] | None:
    """A refuted choice as a case: the AUVs of Fig. lf2 on its follower graph (the sin attack on AUV 3)."""
    return None if choice.c is None else _auv_spec(choice.graph, choice.c, AUV_SIN, 3, False)


def check_leader_follower(choice: Choice) -> Outcome:
    """Figs. lf1, lf2, lf4, lf6 on one consistent follower graph, the leader talking to its roots."""
    graph, c = choice.graph, choice.c
    if c is None:
        return Outcome(Status.VACUOUS, "no c makes every pinned mode A - c lambda_i BK Schur for the AUV on this graph",
                       0.0, {"graph": graph.edges()}, CERTIFIED_MODES)
    results: dict[str, str] = {}
    found: dict[str, str] = {}

    def record(statement: str, names: Sequence[str], behaviours: Sequence[Behaviour], ok: bool) -> None:
        results[statement] = _word(behaviours, ok)
        found[statement] = _found(names, behaviours)

    healthy = Case.from_dict(_auv_spec(graph, c, None, 1, False))
    track = [attack_behaviour(healthy, agent_output(healthy, i)) for i in range(5)]  # x_i - x_0 from every start
    record("lf1: in healthy mode the agents follow the leader", [f"x_{i + 1} - x_0" for i in range(5)], track,
           all(b == CONVERGES for b in track))
    for tags, attack, agent in ((("lf2a", "lf2b", "lf4"), AUV_SIN, 3), (("lf6a", None, "lf6b"), AUV_CONST, 2)):
        case = Case.from_dict(_auv_spec(graph, c, attack, agent, False))
        attacked = {agent - 1}
        reach = sorted({int(i) for i in graph.reachable_from(agent - 1)} - attacked)
        dev = [attack_behaviour(case, agent_output(case, i), from_rest=True) for i in reach]
        record(f"{tags[0]}: agents reachable from AUV {agent} deviate", [f"the deviation of AUV {i + 1}" for i in reach],
               dev, all(b != CONVERGES for b in dev))
        if tags[1] is not None:
            intact = [i for i in range(5) if i not in attacked]
            eps = attack_behaviour(case, submatrix(error_outputs(case), rows=eps_rows(case, intact)))
            record(f"{tags[1]}: the intact agents' local errors go to zero",
                   [f"eps of agents {', '.join(str(i + 1) for i in intact)}"], [eps], eps == CONVERGES)
        comp = Case.from_dict(_auv_spec(graph, c, attack, agent, True))
        err = resilient_behaviour(comp, 0.3)
        record(f"{tags[2]}: with the compensator the agents achieve the desired behaviour", ["x - xhat"], [err],
               err == CONVERGES)
    evidence = {"c": c, "theta": 0.3, "listeners": [int(a) + 1 for a in graph.root_set], "statements": results}
    return _statements_outcome(results, found, evidence, f"on the follower graph {graph.edges()}", "Figs. lf1-lf6")


SIM_LEADER_FOLLOWER = Claim(
    id="sim-leader-follower", where="Sec. V-A, Figs. lf1, lf2, lf4, lf6",
    statement="(lf1) in the absence of the attack, agents follow the desired depth trajectory; (lf2) agents reachable "
              "from the compromised AUV 3 are deviated, despite the local neighborhood tracking error going to zero for "
              "intact agents; (lf4) with the compensator the states achieve the desired consensus; (lf6) the constant "
              "attack on AUV 2 affects the reachable agents, and with the compensator the states achieve the desired "
              "consensus",
    hypotheses=(CONSISTENT,),
    check=check_leader_follower,
    paper_instances=lambda: [Instance(f"follower graph {g.edges()}", digraph_case(g))
                             for g in five_agent_graphs(max_edges=4)],
    strategy=None,
    aggregate=tally,
    prepare=leader_follower_choice,
    to_case=leader_follower_case,
    identity=choice_identity,
    method="Every follower tree consistent with the text (unit weights, 4 edges: the exact AUV loops are costly, so "
           "the sparsest choices), the leader sending to the "
           "followers' root set, its input relayed to every follower, u0 = -K0 x0 + r (the printed sign makes the "
           "leader unstable); c the midpoint of the first admissible interval whose modes are certified, theta = 0.3, "
           "attacks from t = 61 as printed. Long-run statements on the followers' errors to the leader, exactly.",
)

CLAIMS = (SIM_LEADER_FOLLOWER, SIM_LEADERLESS)
