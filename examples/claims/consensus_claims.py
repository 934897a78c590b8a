"""Two claims from the consensus literature, checked with dmas-verify's engine.

Run them as any paper's claims::

    dmas-verify claims --paper examples/claims/consensus_claims.py
    dmas-verify check consensus-on-spanning-trees average-consensus --paper examples/claims/consensus_claims.py
    dmas-verify check average-consensus --paper examples/claims/consensus_claims.py --case examples/example-1.toml
    dmas-verify report --paper examples/claims/consensus_claims.py --out /tmp/consensus-report

Both are about single integrators ``x_i(k+1) = x_i(k) + c eps_i(k)`` with the normalized local
error ``eps_i = (1 + h_i)^-1 sum_j a_ij (x_j - x_i)``: the protocol (3) of Mustafa & Modares
with ``A = B = K = 1``, so ``x(k+1) = (I - c Lhat) x(k)``.

- ``consensus-on-spanning-trees`` (true; Ren & Beard 2005, Thm. 2.33 in discrete time): for
  every digraph with a spanning tree and every ``0 < c <= 1`` the agents reach consensus.
  Each instance is decided by ``verify.consensus_verdict`` (every mode ``1 - c lambda_i``
  inside the unit circle, rigorously), so the claim is at best ``holds``: no counterexample
  among the instances tried.
- ``average-consensus`` (false as stated): they agree on the average of the initial states.
  The agreement value is ``r^T x(0)`` with ``r`` the left null vector of Lhat (Lemma 1),
  decided exactly; it is the average only when ``r = 1/N``. The normalization ``(1 + h_i)^-1``
  breaks this even on undirected graphs that are not regular (the path 1 - 2 - 3 has
  ``r = (2, 3, 2) / 7``), and so does any digraph that is not balanced.

A claims file defines ``PAPER``, a :class:`theorems.Paper`; each claim is a
:class:`theorems.Claim` (everything it needs comes from :mod:`theorems.api`, the claim
author's front door): hypotheses (predicates on the instance, checked in order), a check
that returns an :class:`theorems.Outcome`, the instances to decide first, and a hypothesis
strategy for the search, which shrinks any counterexample to a minimal one. Instances are
case dicts (the suite's case schema), so ``check --case FILE`` decides the claims on any
single-integrator case file; the engine parses each once into a
:class:`theorems.CaseInstance` (the dict as written, the parsed ``sim.Case`` and the exact
values derived from it), which the hypotheses and the check take, and a refuted instance is
reported as its dict.
"""

from __future__ import annotations

from decimal import Decimal
from typing import Any

from hypothesis import strategies as st

from theorems.api import (
    CaseInstance,
    Claim,
    DecidedBy,
    Hypothesis,
    Instance,
    Outcome,
    Paper,
    Status,
    consensus_verdict,
    digraphs,
    rational,
)

#: The step sizes the search draws: (0, 1], and a few outside it that the hypotheses reject.
STEPS = ("0.25", "0.5", "0.75", "1", "1.5")


def single_integrator_case(edges: list[list[Any]], n_agents: int, c: str) -> dict[str, Any]:
    """A case of ``n_agents`` single integrators with unit gain on these edges (``[from, to(, weight)]``)."""
    return {"agents": {"model": "single-integrator"}, "graph": {"edges": edges, "agents": n_agents},
            "gain": {"K": [[1]], "c": Decimal(c)}}


def _unit_single_integrators(inst: CaseInstance) -> bool:
    v = inst.values  # the design's exact values as written
    return [v.A.tolist(), v.B.tolist(), v.K.tolist()] == [[[1]]] * 3


def _spanning_tree(inst: CaseInstance) -> bool:
    return inst.case.graph.has_spanning_tree  # a case without a leader is rejected without one


def _step_in_range(inst: CaseInstance) -> bool:
    return 0 < inst.values.c <= 1


HYPOTHESES = (
    Hypothesis("single integrators, A = B = K = 1", _unit_single_integrators),
    Hypothesis("the graph has a spanning tree", _spanning_tree),
    Hypothesis("0 < c <= 1", _step_in_range),
)


def check_consensus(inst: CaseInstance) -> Outcome:
    """Consensus, decided rigorously by the engine's consensus check."""
    verdict = consensus_verdict(inst.case.design)
    return Outcome(verdict.status, verdict.summary, evidence=dict(verdict.evidence), decided_by=DecidedBy.BALL_ARITHMETIC)


def check_average(inst: CaseInstance) -> Outcome:
    """The agreement value ``r^T x(0)`` is the average for every ``x(0)`` iff ``r = 1/N``, exactly."""
    graph = inst.case.graph
    r = inst.left_null_vector  # Lemma 1's r, exactly (fmpq, the API's rational type)
    average = rational(1) / graph.n
    off = [(i + 1, v) for i, v in enumerate(r) if v != average]
    if not off:
        return Outcome(Status.PROVED, f"r = 1/{graph.n} exactly: the agents agree on the average",
                       decided_by=DecidedBy.EXACT)
    agent, weight = off[0]
    return Outcome(
        Status.REFUTED,
        f"r_{agent} = {weight} != 1/{graph.n}: from x(0) = e_{agent} the agents agree on {weight}, not on the "
        f"average 1/{graph.n}",
        margin=-float(abs(weight - average)),
        evidence={"r": [str(v) for v in r]}, decided_by=DecidedBy.EXACT)


def _paper_instances() -> list[Instance]:
    return [
        Instance("undirected path 1 - 2 - 3, c = 1/2",
                 single_integrator_case([[1, 2], [2, 1], [2, 3], [3, 2]], 3, "0.5")),
        Instance("directed cycle of 4, c = 1", single_integrator_case([[1, 2], [2, 3], [3, 4], [4, 1]], 4, "1")),
    ]


@st.composite
def _cases(draw: st.DrawFn) -> dict[str, Any]:
    graph = draw(digraphs(min_agents=2, max_agents=6))  # the case schema holds only graphs with a spanning tree
    return single_integrator_case(graph.edges(), graph.n, draw(st.sampled_from(STEPS)))


def _claim(claim_id: str, statement: str, check: Any, method: str) -> Claim:
    return Claim(id=claim_id, where="consensus literature (single integrators, protocol (3))", statement=statement,
                 hypotheses=HYPOTHESES, check=check, paper_instances=_paper_instances, strategy=_cases, method=method)


CLAIMS = (
    _claim("consensus-on-spanning-trees",
           "Single integrators with the normalized protocol reach consensus on every digraph with a spanning tree "
           "for every 0 < c <= 1",
           check_consensus, "verify.consensus_verdict: every mode 1 - c lambda_i of Lhat inside the unit circle, "
           "rigorously (exact spectrum and ball arithmetic)"),
    _claim("average-consensus",
           "Under the same hypotheses the agents agree on the average of their initial states",
           check_average, "the exact left null vector r of Lhat (Lemma 1) against 1/N"),
)

PAPER = Paper(
    id="consensus-examples",
    title="Two consensus claims, verified",
    catalogue=tuple(c.id for c in CLAIMS),
    claims=lambda: {c.id: c for c in CLAIMS},
    out="reports/consensus-examples",
    reference="single-integrator consensus (Ren & Beard, 2005; Olfati-Saber & Murray, 2004)",
)
