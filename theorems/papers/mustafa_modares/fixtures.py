"""The paper's own instances, every choice consistent with what it leaves out, and the drawn designs.

The paper fixes Example 1 (four single integrators, eqs. ex2a-ex2d) and the agents of its
simulations (the oscillator of eq. (d1), the AUV); the 5-agent graph of the simulation
section is a missing figure: the text fixes that agent 2 is a root, agent 3 is not, and
agents 4 and 5 are reachable from 3. Every digraph on 5 agents with unit weights, a
spanning tree and those properties is a consistent choice; :func:`five_agent_graphs`
enumerates them up to a bound on the edges (the sparse ones, which a figure of a 5-agent
network shows). The strategies draw what the claims' hypotheses admit beyond the paper's
instances (:mod:`theorems.strategies` supplies the parts).
"""

from __future__ import annotations

import itertools
from functools import lru_cache
from typing import Any

from hypothesis import assume
from hypothesis import strategies as st

from sim import AgentModel, Digraph
from sim.attack import CHANNELS, SIGNALS
from theorems import strategies
from theorems.claim import Instance
from theorems.instances import CaseInstance, every_listed_agent_compromised

#: The graph of Example 1 (eqs. ex2a-ex2d), by its name in :meth:`sim.Digraph.named`.
EXAMPLE_1_GRAPH = "example-1"
#: The choice the scenario files of the paper's figures make (``scenarios/``): agent 2 the only root.
FIVE_AGENT_EXAMPLE = [[2, 1], [2, 3], [3, 4], [4, 5]]
#: The choice the schema example shows (docs/contracts.md, "Case schema"; agents 1 and 2 roots).
FIVE_AGENT_DESIGN_EXAMPLE = [[1, 2], [2, 1], [2, 3], [3, 4], [4, 5]]

#: The IMP attack w(k+1) = A w(k) for the oscillator of eq. (d1): W = A, read through its first component.
ROTATION = {"signal": "imp", "W": [[0.0, -1.0], [1.0, 0.0]], "f0": [1.0, 0.0], "C": [[1.0, 0.0]]}
#: The attack sin(k) of Sec. V-B.
SIN_K = {"signal": "sin", "amplitude": 1.0, "frequency": 1.0}


def consistent_with_text(g: Digraph) -> bool:
    """Agent 2 a root, agent 3 not, agents 4 and 5 reachable from 3 (Sec. V)."""
    if g.n != 5 or not g.has_spanning_tree:
        return False
    roots = set(int(a) for a in g.root_set)
    reach = set(int(a) for a in g.reachable_from(2))
    return 1 in roots and 2 not in roots and {3, 4} <= reach


@lru_cache(maxsize=1)
def five_agent_graphs(max_edges: int = 5) -> tuple[Digraph, ...]:
    """Every unit-weight digraph on 5 agents with at most ``max_edges`` edges consistent with the text."""
    pairs = [(j, i) for j in range(1, 6) for i in range(1, 6) if i != j]
    found = []
    others = {1, 3, 4, 5}  # one of these that no edge enters is reached by no other agent, so agent 2 is no root
    for k in range(4, max_edges + 1):
        for edges in itertools.combinations(pairs, k):
            if not others <= {i for _, i in edges}:
                continue  # not consistent with the text: skipped unbuilt
            g = Digraph.from_edges([list(e) for e in edges], n_agents=5)
            if consistent_with_text(g):
                found.append(g)
    return tuple(found)


def paper_graphs() -> list[tuple[str, Digraph]]:
    """The graphs the paper fixes or the suite's examples choose, labelled."""
    return [
        ("paper: Example 1 (eqs. ex2a-ex2d)", Digraph.named(EXAMPLE_1_GRAPH)),
        ("examples/: 5-agent choice 2->1, 2->3, 3->4, 4->5", Digraph.from_edges(FIVE_AGENT_EXAMPLE)),
        ("5-agent choice 1<->2, 2->3, 3->4, 4->5 (the schema example)", Digraph.from_edges(FIVE_AGENT_DESIGN_EXAMPLE)),
    ]


def graph_case(graph: dict[str, Any]) -> dict[str, Any]:
    """Complete a ``[graph]`` table into a case: single integrators with K = 1, c = 1."""
    return {"agents": {"model": "single-integrator"}, "graph": graph, "gain": {"K": [[1.0]], "c": 1.0}}


def digraph_case(g: Digraph) -> dict[str, Any]:
    """A digraph as a whole case (single integrators, K = 1, c = 1) that simulate and certify accept."""
    return graph_case({"edges": g.edges(), "agents": g.n})


def example_1_case(agent: int) -> dict[str, Any]:
    """Example 1's agents, graph and gain with the constant attack u_ac = 1 on ``agent`` (1-based)."""
    return {"agents": {"model": "single-integrator"}, "graph": {"name": EXAMPLE_1_GRAPH},
            "gain": {"K": [[1.0]], "c": 1.0}, "attack": [{"agent": agent, "signal": "const", "amplitude": 1.0}]}


def oscillator_case(agent: int, signal: dict[str, Any]) -> dict[str, Any]:
    """The oscillators of eq. (d1) on the examples' 5-agent graph (Q1 = R1 = I, c = 1), an actuator attack on ``agent``."""
    return {"agents": {"model": "oscillator"}, "graph": {"edges": FIVE_AGENT_EXAMPLE},
            "gain": {"Q": "identity", "R": "identity", "c": 1.0},
            "attack": [{"agent": agent, "channel": "actuator", **signal}]}


#: The oscillators' DARE gain of (d7)-(d8) with Q1 = I, R1 = 1: K = [sqrt(3) - 1, 0] exactly (step-binomial verifies
#: it in Q(sqrt(3))); written with its first entry rounded and its second entry the exact 0 the float solver misses.
OSCILLATOR_K = [[0.7320508075688772, 0.0]]


def oscillator_kernel_case(agent: int) -> dict[str, Any]:
    """The oscillators of eq. (d1) on the examples' 5-agent graph with :data:`OSCILLATOR_K`, ``c = 1``, and a
    constant sensor attack ``x^a = [0, 1]`` on ``agent``: a direction in ker K, so the corrupted measurement
    changes nobody's input (Def. 2 counts the agent compromised; eq. (10) sees no injection)."""
    return {"agents": {"model": "oscillator"}, "graph": {"edges": FIVE_AGENT_EXAMPLE},
            "gain": {"K": OSCILLATOR_K, "c": 1.0},
            "attack": [{"agent": agent, "channel": "sensor", "signal": "const", "vector": [0.0, 1.0]}]}


def compensated_oscillator_case(agent: int, signal: dict[str, Any]) -> dict[str, Any]:
    """:func:`oscillator_case` with the compensator (d9)-(d10) at theta = 0.3 (the paper gives neither theta nor c)."""
    return {"agents": {"model": "oscillator"}, "graph": {"edges": FIVE_AGENT_EXAMPLE},
            "gain": {"Q": "identity", "R": "identity", "c": 1.0}, "compensator": {"theta": 0.3},
            "attack": [{"agent": agent, "channel": "actuator", **signal}]}


def paper_designs() -> list[Instance]:
    """The paper's attack-free designs: Example 1, and the oscillators with the DARE gain at c = 1 and 2."""
    out = [Instance("paper: Example 1 (single integrators, K = 1, c = 1)",
                    {"agents": {"model": "single-integrator"}, "graph": {"name": EXAMPLE_1_GRAPH},
                     "gain": {"K": [[1.0]], "c": 1.0}})]
    for c in (1.0, 2.0):
        out.append(Instance(f"paper: oscillators (d1), Q1 = R1 = I, 5-agent choice, c = {c:g}",
                            {"agents": {"model": "oscillator"}, "graph": {"edges": FIVE_AGENT_EXAMPLE},
                             "gain": {"Q": "identity", "R": "identity", "c": c}}))
    return out


@st.composite
def design_specs(draw: st.DrawFn) -> dict[str, Any]:
    """An attack-free design: a digraph with a spanning tree, any stabilizable model, its DARE gain, any c."""
    graph = draw(strategies.digraphs(min_agents=2, max_agents=6))
    model = draw(strategies.agent_models(kind="any"))
    gain = draw(strategies.dare_gains(model))
    c = draw(strategies.coupling_gains(model, gain.K, graph, inside=None))
    return {"agents": {"A": model.A.tolist(), "B": model.B.tolist()},
            "graph": {"edges": graph.edges(), "agents": graph.n},
            "gain": {"K": gain.K.tolist(), "c": c}}


@st.composite
def attacked_designs(draw: st.DrawFn, kinds: tuple[str, ...] = SIGNALS, targets: str = "any",
                     channels: tuple[str, ...] = CHANNELS, marginal: bool = True, integrators: bool = False,
                     spectra: tuple[str, ...] = strategies.SPECTRA, max_tables: int = 3) -> dict[str, Any]:
    """A design with a certified protocol and one to ``max_tables`` attack tables on compromised agents.

    Parameters
    ----------
    kinds, targets, channels, spectra, max_tables
        The attacks drawn (:func:`theorems.strategies.attacks`).
    marginal : bool
        A marginally stable model (else any stabilizable one), with its DARE gain and a c
        inside the admissible set.
    integrators : bool
        Single integrators with K = 1, c = 1 (Theorem 4's dynamics) instead.
    """
    # sizes keep the exact Krylov computations (rationals of 53-bit floats) fast
    graph = draw(strategies.digraphs(min_agents=2, max_agents=5))
    if integrators:
        model_spec: dict[str, Any] = {"model": "single-integrator"}
        model = AgentModel.named("single-integrator")
        gain: dict[str, Any] = {"K": [[1.0]], "c": 1.0}
    else:
        model = draw(strategies.agent_models(n=(1, 3), m=(1, 2), kind="marginal" if marginal else "any"))
        dare = draw(strategies.dare_gains(model))
        c = draw(strategies.coupling_gains(model, dare.K, graph, inside=True))
        model_spec = {"A": model.A.tolist(), "B": model.B.tolist()}
        gain = {"K": dare.K.tolist(), "c": c}
    tables = draw(strategies.attacks(graph.n, model.n, model.m, graph=graph, A=model.A, max_attacked=2,
                                     max_tables=max_tables, kinds=kinds, targets=targets, channels=channels,
                                     spectra=spectra))
    spec = {"agents": model_spec, "graph": {"edges": graph.edges(), "agents": graph.n}, "gain": gain, "attack": tables}
    assume(every_listed_agent_compromised(CaseInstance.parse(spec)))  # Def. 2: draw attacks that inject something
    return spec
