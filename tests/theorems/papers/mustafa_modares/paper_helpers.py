"""Helpers the tests of the paper's modules share: random weights, matrices built by sim, the simulator cross-check."""

from __future__ import annotations

from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings

from sim import Digraph
from theorems import get_claim
from theorems.crosscheck import cross_check
from verify.symbolic import GraphShape, spanning_tree_shapes

RNG_SEED = 20240611
#: The health checks the simulator cross-checks suppress, each for its reason.
CROSS_CHECK_HEALTH_CHECKS = (
    HealthCheck.too_slow,  # each draw is a whole case decided exactly and simulated: seconds, not microseconds
    HealthCheck.data_too_large,  # a whole case (graph, design, attack tables) is a large draw by design
    HealthCheck.large_base_example,  # even the smallest case of the claims' strategies is a full design
    HealthCheck.filter_too_much,  # the claims' strategies filter (a spanning tree, a Schur design); theorem 5's assume()
)
DRAWS = 25
SHAPES = spanning_tree_shapes(3)


def random_weights(rng: np.random.Generator, count: int) -> np.ndarray:
    """Log-uniform positive weights over four decades."""
    return 10 ** rng.uniform(-2, 2, count)


def digraph(shape: GraphShape, weights: np.ndarray) -> Digraph:
    """The shape as a Digraph with the given weights (node k is agent k + 1)."""
    return Digraph.from_edges([[j + 1, i + 1, float(w)] for (j, i), w in zip(shape.edges, weights)], n_agents=shape.n)


def case_lhat(graph: dict[str, Any]) -> np.ndarray:
    """Lhat of a counterexample's graph, via Digraph; the followers' block if it has a leader."""
    leader = "leader" in graph
    edges = [[a + 1, b + 1, w] for a, b, w in graph["edges"]] if leader else graph["edges"]
    n = graph["agents"] + (1 if leader else 0)
    lhat = Digraph.from_edges(edges, n_agents=n).normalized_laplacian()
    return lhat[1:, 1:] if leader else lhat


def assert_decisions_agree_with_simulator(claim_id: str, examples: int = 6) -> None:
    """The mission's cross-check: instances drawn from the claim's own strategy, each exact long-run
    decision its conclusion rests on against the reference simulator's trend."""
    claim = get_claim(claim_id)
    seen = {"decisions": 0, "untold": 0}

    @settings(max_examples=examples, suppress_health_check=CROSS_CHECK_HEALTH_CHECKS, deadline=None)
    @given(claim.strategy())
    def run(spec: dict) -> None:
        inst = claim.prepare(spec)
        if claim.failed_hypotheses(inst):
            return
        outcome = claim.check(inst)
        if not outcome.decisions:
            return
        check = cross_check(inst.case, outcome.decisions)
        assert not check.disagreements, check.disagreements
        seen["decisions"] += check.agreed + len(check.untold)
        seen["untold"] += len(check.untold)

    run()
    # some decisions told apart (floats cannot resolve eps -> 0 beside a state growing with an unstable A:
    # those are counted as untold, never as agreement)
    assert seen["decisions"] - seen["untold"] > 0
