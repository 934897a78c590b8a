"""Conclusions that several of the paper's claims share, so that no claim module imports another.

- :func:`check_theorem1`: Theorem 1's consensus, which Theorem 2 part 1, Corollary 2 part 1
  and Lemma 3 (the predictor is the attack-free protocol) conclude too, and
  :func:`theorem1_certificate`, the ``consensus`` certificate of the instances it decides;
- :func:`eps_and_gamma`, :func:`state_decisions`, :func:`outcome_by_reading`, :func:`exact_outcome`,
  :func:`distinct_decisions`, :func:`eps_rows`: the long-run decisions of the local errors
  ``eps_i`` (eq. 2) and of the edge differences behind ``Gamma`` (eq. d71), and the outcome
  under each reading of "compromised" (Theorems 2 and 4, Corollaries 1 and 2, Sec. V);
- :func:`resilient_behaviour`: ``x - xhat`` under the resilient protocol (Theorem 5, Sec. V);
- :func:`symbolic_outcome`: a family decided by the symbolic engine as an Outcome, and
  :func:`graph_claim`, the form of the claims about the digraph alone (Sec. II-B, Lemmas 1
  and 2, the Q2 step of Theorem 5);
- :data:`NON_DEGENERATE`, :data:`UNIT_WEIGHTS`: predicates of the text's own setting
  (:attr:`theorems.claim.Claim.setting`), which rank a claim's counterexamples.

``eps_i`` is read as eq. (2) defines it, from the true states; under a sensor attack the
error an agent measures (d91a, from ``x^c``) differs, and a neighbour that tracks a
corrupted measurement keeps a nonzero true ``eps_i``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq_mat

from sim import Case, Digraph, RunSettings, simulate
from theorems import strategies
from theorems.claim import Claim, Hypothesis, Instance, Outcome, behaviour_status
from theorems.instances import CaseInstance, graph_of
from theorems.plots import Figure
from verify.response import Decision, agent_output, decide, edge_differences, resilient_response
from theorems.families import SymbolicResult
from verify import Status, schur_certificate
from verify.certificates import Witness, consensus_witness
from verify.exact import eye, submatrix
from verify.longrun import CONVERGES, Behaviour
from verify.spectrum import exact_normalized_laplacian
from verify.systems import closed_loop, consensus_projection
from verify.verdict import DecidedBy

from .fixtures import digraph_case, graph_case, paper_graphs
from .hypotheses import READINGS, SPANNING_TREE, compromised_by_reading, reading_kind

# --- Theorem 1 --------------------------------------------------------------------------


def check_theorem1(inst: CaseInstance) -> Outcome:
    """``x(k) - 1 kron (r^T kron A^k) x(0) -> 0`` for every ``x(0)``, decided exactly.

    With ``Pi = 1 r^T kron I`` (which commutes with ``A_c``), the error is
    ``A_c^k (I - Pi) x(0)``; it tends to 0 for every ``x(0)`` iff ``A_c (I - Pi)`` is
    Schur, certified by the kernel on the exact matrices. A simulation of the attack-free
    protocol (60 steps from standard normal states, seed 5) cross-checks.
    """
    case = inst.case
    n, N = case.model.n, case.graph.n
    Ac = closed_loop(case.design, exact_normalized_laplacian(case.graph))
    r = inst.left_null_vector
    Pi = consensus_projection(r, eye(n))
    cert = schur_certificate(Ac * (eye(N * n) - Pi), name="A_c (I - Pi)")
    traj = simulate(replace(inst.without_attacks().case, run=RunSettings(steps=60, seed=5)))  # attack-free, as (6)
    Ak = np.linalg.matrix_power(case.model.A, 60)
    predicted = Ak @ (np.array([float(x) for x in r]) @ traj.x[0])
    sim_error = float(np.max(np.abs(traj.x[-1] - predicted)))
    evidence = {"radius_upper": cert.radius_upper, "radius_lower": cert.radius_lower, "method": cert.method,
                "simulation_error_at_k60": sim_error}
    if cert.certified:
        return Outcome(Status.PROVED, "x(k) - (r^T kron A^k) x(0) -> 0 for every x(0) (exact certificate).",
                       1 - cert.radius_upper, evidence, DecidedBy.LINEAR_STRUCTURE)
    if cert.refuted:
        return Outcome(Status.REFUTED, "the agents do not all approach (r^T kron A^k) x(0)", 1 - cert.radius_lower,
                       evidence, DecidedBy.LINEAR_STRUCTURE)
    return Outcome(Status.INCONCLUSIVE, "the disagreement dynamics lie within the margin of the unit circle",
                   0.0, evidence, DecidedBy.LINEAR_STRUCTURE)


def theorem1_certificate(inst: CaseInstance, outcome: Outcome) -> Witness:
    """The ``consensus`` witness of an instance :func:`check_theorem1` decided
    (:func:`verify.certificates.consensus_witness`), for every claim decided by it.

    ``A_c`` commutes with ``Pi = 1 r^T kron I``, whose range ``1 kron R^n`` is invariant, so
    ``A_c (I - Pi)`` is Schur iff ``A_c`` on ``R^(Nn) / (1 kron R^n)``, the disagreement dynamics
    ``I kron A - c Ltilde kron BK``, is: Theorem 1's conclusion holds iff that is Schur.
    """
    return consensus_witness(inst.case)


# --- eps and Gamma under each reading of "compromised" ---------------------------------------


def _intact(inst: CaseInstance) -> dict[str, list[int]]:
    """The intact agents under each reading of "compromised"."""
    hit = compromised_by_reading(inst) if inst.case.attacks else {r: () for r in READINGS}
    return {r: [i for i in range(inst.case.graph.n) if i not in hit[r]] for r in READINGS}


def eps_rows(case: Case, agents: list[int]) -> list[int]:
    """The rows of ``eps`` (:func:`verify.response.error_outputs`) that belong to ``agents`` (0-based)."""
    n = case.model.n
    return [i * n + a for i in agents for a in range(n)]


def exact_outcome(ok: bool, behaviours: Sequence[Behaviour], good: str, bad: str, evidence: dict[str, Any],
                  decisions: tuple[Decision, ...] = ()) -> Outcome:
    """A conclusion decided from the exact linear structure: proved, refuted, or inconclusive when one of the
    `behaviours` it rests on is undecided (:func:`theorems.claim.behaviour_status`)."""
    status = behaviour_status(behaviours, ok)
    if status is Status.INCONCLUSIVE:
        return Outcome(status, "a long-run behaviour is undecided", 0.0, evidence, DecidedBy.LINEAR_STRUCTURE)
    proved = status is Status.PROVED
    return Outcome(status, good if proved else bad, 1.0 if proved else -1.0, evidence, DecidedBy.LINEAR_STRUCTURE,
                   decisions=decisions)


def eps_and_gamma(inst: CaseInstance) -> tuple[dict[str, Decision], Decision]:
    """The intact agents' eps (per reading) and the edge differences, every initial state (exact)."""
    case = inst.case
    eps = inst.loop.C_eps  # the local errors eps_i (eq. 2), :func:`verify.response.error_outputs`
    none = Decision("none", None, False, CONVERGES)
    eps_by: dict[str, Decision] = {}
    intact_by = _intact(inst)
    for r, intact in intact_by.items():
        same = next((d for q, d in eps_by.items() if intact_by[q] == intact), None)
        eps_by[r] = same or (decide(case, submatrix(eps, rows=eps_rows(case, intact)), False,
                                    f"eps of the intact agents ({r})") if intact else none)
    gamma_b = decide(case, edge_differences(case), False, "edge differences (Gamma)") if case.graph.adjacency.nnz else none
    return eps_by, gamma_b


def state_decisions(inst: CaseInstance) -> dict[int, Decision]:
    """Each agent's state ``x_i`` (0-based ``i``), every initial state (exact)."""
    case = inst.case
    return {i: decide(case, agent_output(case, i), False, f"x_{i + 1}") for i in range(case.graph.n)}


def distinct_decisions(*decisions: Decision) -> tuple[Decision, ...]:
    """The decisions with an output map, each once (for the simulator's cross-check)."""
    out: list[Decision] = []
    for d in decisions:
        if d.C is not None and all(d is not o for o in out):
            out.append(d)
    return tuple(out)


def outcome_by_reading(ok: dict[str, bool], behaviours: Sequence[Behaviour], good: str, bad: dict[str, str],
                       evidence: dict[str, Any], decisions: tuple[Decision, ...], prefix: str = "") -> Outcome:
    """One outcome from the conclusion under each reading (as :func:`exact_outcome`); the kind names the readings
    it fails under, after ``prefix`` (how it fails, when a claim ranks that too)."""
    failed = [r for r in READINGS if not ok[r]]
    kind = reading_kind(failed, prefix) if failed else ""
    out = exact_outcome(not failed, behaviours, good, bad[failed[0]] + f" ({kind})" if failed else "", evidence,
                        decisions)
    return replace(out, kind=kind) if failed and out.status is Status.REFUTED else out


# --- the text's setting (ranks counterexamples, never filters them) ---------------------------------


def non_degenerate(inst: CaseInstance) -> bool:
    """Something is coupled: ``c K != 0`` and ``B K != 0``, exactly (``B K = 0`` couples and injects nothing)."""
    v = inst.values
    zero = fmpq_mat(v.BK.nrows(), v.BK.ncols())
    return v.c != 0 and v.BK != zero


def unit_weights(inst: CaseInstance) -> bool:
    """Every edge weight ``a_ij = 1`` exactly, as Remark 3 derives with."""
    g = inst.case.graph
    recv, send, w = g.edge_arrays
    return all(g.exact_weight(i, j, wt) == 1 for i, j, wt in zip(recv, send, w))


NON_DEGENERATE = Hypothesis("non-degenerate: c K != 0 and B K != 0, exactly (something is coupled)", non_degenerate)
UNIT_WEIGHTS = Hypothesis("unit edge weights a_ij = 1, exactly (as the text derives with)", unit_weights)


# --- the resilient protocol -------------------------------------------------------------------


def resilient_behaviour(case: Case, theta: float) -> Behaviour:
    """The exact behaviour of x - xhat at ``theta`` (the decimal it prints as), every table at once."""
    return resilient_response(case, theta=theta).behaviour


# --- symbolic families ------------------------------------------------------------------------


def _plain(value: object) -> object:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return float(value) if isinstance(value, Fraction) else value


def symbolic_outcome(result: SymbolicResult) -> Outcome:
    """A family decided by sympy as an Outcome: True proved, False refuted, None inconclusive."""
    status = {True: Status.PROVED, False: Status.REFUTED}.get(result.holds, Status.INCONCLUSIVE)
    case = None
    ce = result.counterexample
    if ce is not None and "graph" in ce:
        graph = _plain(ce["graph"])
        case = graph_case({k: v for k, v in graph.items() if k in ("edges", "agents")}) if "leader" not in graph else {"graph": graph}
        if "agents" in ce and "gain" in ce:  # a whole design: keep its model and gain (schema keys only)
            case = {**case, "agents": _plain(ce["agents"]),
                    "gain": {k: v for k, v in _plain(ce["gain"]).items() if k in ("K", "Q", "R", "c")}}
    summary = f"{result.statement}: {'proved' if result.holds else 'refuted' if result.holds is False else 'undecided'} over {result.family}. {result.detail}"
    return Outcome(status, summary, 0.0, result.to_dict(), DecidedBy.SYMBOLIC, case=case)


def graph_claim(id: str, where: str, statement: str, check: Callable[[Digraph], Outcome], max_agents: int,
                method: str, family: Callable[[], SymbolicResult],
                figure: Callable[[Digraph], Figure | None] | None = None,
                certificate: Callable[[Digraph, Outcome], Witness | None] | None = None) -> Claim[Digraph]:
    """A claim about the digraph alone: Assumption 1, the paper's graphs, drawn digraphs, a symbolic family.

    Its typed instance is the digraph (:func:`theorems.instances.graph_of` of a case dict), and a
    digraph goes back as single integrators on it (:func:`.fixtures.digraph_case`).

    Parameters
    ----------
    id, where, statement, method
        As :class:`theorems.claim.Claim`.
    check : callable
        The conclusion on one digraph.
    max_agents : int
        The largest digraph the search draws.
    family : callable
        The decision over every small digraph (:mod:`verify.symbolic`), reported as a family.
    figure : callable, optional
        A counterexample's figure of the digraph (:attr:`theorems.claim.Claim.figure`).
    certificate : callable, optional
        The witness of a proved or refuted digraph (:attr:`theorems.claim.Claim.certificate`).
    """
    return Claim(id=id, where=where, statement=statement, hypotheses=(SPANNING_TREE,), check=check,
                 paper_instances=lambda: [Instance(label, digraph_case(g)) for label, g in paper_graphs()],
                 strategy=lambda: strategies.digraphs(min_agents=2, max_agents=max_agents).map(digraph_case),
                 method=method, extra=lambda: [symbolic_outcome(family())], prepare=graph_of, to_case=digraph_case,
                 figure=figure, certificate=certificate)
