"""Sec. V: the simulation figures' statements on the examples' 5-agent graph, with the simulator's view."""

from __future__ import annotations

import numpy as np

from sim import Case, Digraph, load_case, simulate
from theorems.papers.mustafa_modares import PAPER
from theorems.papers.mustafa_modares.fixtures import FIVE_AGENT_EXAMPLE, digraph_case
from theorems.papers.mustafa_modares.simulations import (
    SIM_LEADER_FOLLOWER,
    SIM_LEADERLESS,
    check_leader_follower,
    check_leaderless,
)

EXAMPLE_GRAPH = Digraph.from_edges(FIVE_AGENT_EXAMPLE)


def test_leaderless_figures_on_the_example_graph() -> None:
    choice = SIM_LEADERLESS.prepare(digraph_case(EXAMPLE_GRAPH))
    assert choice.graph.edges() == EXAMPLE_GRAPH.edges() and SIM_LEADERLESS.failed_hypotheses(choice) == []
    out = check_leaderless(choice)
    s = out.evidence["statements"]
    assert s["s1a: agents 4 and 5 do not converge to the desired consensus value"] == "holds"
    # sin(k) is not IMP for eq. (d1): the root attack leaves the network bounded (no destabilization)
    assert s["s3a: the attack on agent 2 destabilizes the entire network"] == "fails"
    spec = {"agents": {"model": "oscillator"}, "graph": {"edges": FIVE_AGENT_EXAMPLE},
            "gain": {"Q": "identity", "R": "identity", "c": out.evidence["c"]},
            "attack": [{"agent": 2, "signal": "sin"}], "run": {"steps": 2000, "seed": 1, "record_every": 50}}
    traj = simulate(Case.from_dict(spec))
    assert np.abs(traj.x).max() < 50  # the simulation agrees: bounded


def test_leader_follower_figures_on_the_example_graph() -> None:
    choice = SIM_LEADER_FOLLOWER.prepare(digraph_case(EXAMPLE_GRAPH))
    out = check_leader_follower(choice)
    case = SIM_LEADER_FOLLOWER.to_case(choice)  # the case a refutation is reported as: Fig. lf2's AUVs on the graph
    assert case["leader"]["listeners"] == [2] and case["attack"][0]["agent"] == 3
    assert SIM_LEADER_FOLLOWER.prepare(case).graph.edges() == EXAMPLE_GRAPH.edges()  # and back
    s = out.evidence["statements"]
    assert s["lf1: in healthy mode the agents follow the leader"] == "holds"
    assert s["lf2a: agents reachable from AUV 3 deviate"] == "holds"
    assert s["lf6b: with the compensator the agents achieve the desired behaviour"] == "fails"
    # the simulation agrees: with the compensator from t = 61 the constant attack leaves a steady error
    assert PAPER.examples is not None
    traj = simulate(load_case(PAPER.examples / "auv-attack-2-compensated.toml"))
    assert np.abs(traj.x[-1] - traj.xhat[-1]).max() > 1.0


def test_a_graph_the_text_excludes_is_outside_the_hypotheses() -> None:
    from theorems.papers.mustafa_modares.simulations import CONSISTENT, Choice

    three_a_root = Digraph.from_edges([[3, 1], [1, 2], [2, 4], [4, 5]])  # agent 3 the only root
    assert SIM_LEADERLESS.failed_hypotheses(Choice(three_a_root, None)) == [CONSISTENT.name]
    assert SIM_LEADER_FOLLOWER.failed_hypotheses(Choice(EXAMPLE_GRAPH, None)) == []


def test_a_failed_statement_reads_as_the_paper_statement_and_the_decision() -> None:
    """A failed figure statement is printed as 'the paper states X; decided: not so (what was found)', never as X
    alone (which would read as the finding)."""
    out = check_leaderless(SIM_LEADERLESS.prepare(digraph_case(EXAMPLE_GRAPH)))
    s3a = "s3a: the attack on agent 2 destabilizes the entire network"
    assert out.evidence["statements"][s3a] == "fails"
    assert "s3a: the paper states the attack on agent 2 destabilizes the entire network; decided: not so (x_1 bounded" \
        in out.summary
    failed = [k for k, v in out.evidence["statements"].items() if v == "fails"]
    assert out.summary.count("the paper states") == out.summary.count("decided: not so") == len(failed)
    assert all(k not in out.summary for k in failed)  # no failed statement printed bare
