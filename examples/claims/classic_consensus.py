"""The classic discrete-time consensus theorem, both halves of each "iff", checked with dmas-verify's engine.

Run it as any paper::

    dmas-verify claims --paper examples/claims/classic_consensus.py
    dmas-verify check consensus-only-if --paper examples/claims/classic_consensus.py
    dmas-verify check consensus-only-if --paper examples/claims/classic_consensus.py --case examples/claims/two-groups.toml
    dmas-verify report --paper examples/claims/classic_consensus.py --out /tmp/classic-consensus

The protocol is ``x(k+1) = P x(k)``, ``P = I - eps L``, with the plain (unnormalized) Laplacian
``L = D - A`` of a weighted digraph (``a_ij > 0`` when agent i receives from agent j, so
``L_ii = sum_j a_ij`` is agent i's weighted in-degree) and a step ``0 < eps < 1 / Delta``,
``Delta = max_i L_ii`` (Olfati-Saber, Fax & Murray 2007, Lemma 3: their "out-degree" counts the
agents i listens to, our in-degree; Ren & Beard 2005, Thm. 2.33). The theorem:

- the agents reach consensus from every ``x(0)`` iff the digraph has a spanning tree;
- with a spanning tree, the consensus value is the average of ``x(0)`` for every ``x(0)`` iff
  the digraph is weight-balanced (``sum_j a_ij = sum_j a_ji`` for every i).

Four claims, the two halves of each "iff"; the "only if" halves are stated as their
contrapositives and decided on digraphs WITHOUT a spanning tree (and, for the average, on
unbalanced ones with a spanning tree too), which the suite's case schema rejects by default:
this paper admits them (``PAPER.validate``). Each instance is a case file of the suite's schema
read as this protocol: single integrators with ``K = 1`` and ``gain.c = eps``. Every decision is
exact (rationals, the weights and eps as written): consensus by the deflated matrix
``I - eps Ltilde`` (the eigenvalues of ``P`` other than one 1) certified Schur by an exact Lyapunov
certificate (or ball arithmetic when the float proposal misses); a failure by an exact witness
``x(0)``. The figures simulate this protocol, not the suite's.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from decimal import Decimal
from typing import Any

import numpy as np
from flint import fmpq, fmpq_mat
from hypothesis import strategies as st
from scipy.linalg import solve_discrete_lyapunov

from theorems.api import (Case, Claim, DecidedBy, Digraph, Figure, Hypothesis, Instance, Outcome, Panel, Paper,
                          Reference, Status, deflated, digraphs, exact_laplacian, eye, is_lyapunov_certificate,
                          rational, schur_certificate, series, to_float, validate_spec)

#: The step sizes the search draws; those with eps >= 1/Delta on the drawn digraph fail the hypotheses.
STEPS = ("0.02", "0.05", "0.1", "0.2", "0.25", "0.3", "0.45", "0.5", "0.9", "1")


@dataclass(frozen=True, eq=False)
class Network:
    """A case read as this protocol: the case dict, its digraph, the exact plain ``L`` and ``eps``."""

    spec: dict[str, Any]
    case: Case
    L: fmpq_mat
    eps: fmpq

    @classmethod
    def parse(cls, spec: dict[str, Any]) -> Network:
        """The typed instance of a case dict (any digraph, with or without a spanning tree)."""
        case = Case.from_dict(spec, spanning_tree=False)
        return cls(spec, case, exact_laplacian(case.graph), rational(case.design.c_exact, "gain.c"))

    @property
    def n(self) -> int:
        return self.case.graph.n

    def P(self) -> fmpq_mat:
        """``I - eps L``, exactly."""
        return eye(self.n) - self.eps * self.L


def case_of(graph: Digraph, eps: str) -> dict[str, Any]:
    """Single integrators, ``K = 1``, ``c = eps`` on ``graph`` (a case of the suite's schema)."""
    edges = graph.edges()
    table = {"edges": edges, "agents": graph.n} if edges else {"adjacency": [[0] * graph.n] * graph.n}
    return {"agents": {"model": "single-integrator"}, "graph": table, "gain": {"K": [[1]], "c": Decimal(eps)}}


def _kernel(M: fmpq_mat) -> list[list[fmpq]]:
    """A basis of ``{v : M v = 0}``, exactly (from the reduced row echelon form)."""
    R, rank = M.rref()
    pivots = [next(j for j in range(M.ncols()) if R[r, j] != 0) for r in range(rank)]
    basis = []
    for free in (j for j in range(M.ncols()) if j not in pivots):
        v = [fmpq(0)] * M.ncols()
        v[free] = fmpq(1)
        for r, p in enumerate(pivots):
            v[p] = -R[r, free]
        basis.append(v)
    return basis


# ------------------------------------------------------------------------- the exact decisions


def consensus(net: Network) -> tuple[bool | None, DecidedBy, str]:
    """Whether ``x(k)`` reaches consensus from every ``x(0)``: ``I - eps Ltilde`` Schur (the eigenvalues of ``P``
    besides one 1), by an exact Lyapunov certificate proposed in floats, else ball arithmetic; None: undecided."""
    if net.n == 1:
        return True, DecidedBy.EXACT, "one agent"
    D = eye(net.n - 1) - net.eps * deflated(net.L)
    Df = to_float(D)
    try:
        X = solve_discrete_lyapunov(Df.T, np.eye(net.n - 1))  # X - D^T X D = I, proposed in floats
        if is_lyapunov_certificate(D, (X + X.T) / 2):  # checked exactly, the floats as their binary values
            return True, DecidedBy.EXACT, "I - eps Ltilde is Schur: an exact Lyapunov certificate"
    except (ValueError, np.linalg.LinAlgError):
        pass
    cert = schur_certificate(D)
    if cert.certified or cert.refuted:
        return cert.certified, DecidedBy.BALL_ARITHMETIC, f"I - eps Ltilde: {cert.detail}"
    return None, DecidedBy.BALL_ARITHMETIC, f"I - eps Ltilde undecided: {cert.detail}"


def fixed_disagreement(net: Network) -> list[fmpq] | None:
    """An ``x(0)`` with ``L x(0) = 0`` that is not constant (``P x(0) = x(0)``: no consensus ever), or None."""
    for v in _kernel(net.L):
        if any(x != v[0] for x in v):
            return v
    return None


def agreement_weights(net: Network) -> list[fmpq] | None:
    """The ``w`` with ``w^T L = 0``, ``w^T 1 = 1`` when the left kernel is one-dimensional (``w^T x(k)`` is then
    invariant, so a consensus is on ``w^T x(0)``), else None."""
    left = _kernel(net.L.transpose())
    if len(left) != 1 or sum(left[0], fmpq(0)) == 0:
        return None
    total = sum(left[0], fmpq(0))
    return [x / total for x in left[0]]


def _text(v: list[fmpq]) -> list[str]:
    return [str(x) for x in v]


def _no_consensus(net: Network) -> Outcome | None:
    """A proof that some ``x(0)`` does not reach consensus: a fixed non-constant ``x(0)``."""
    v = fixed_disagreement(net)
    if v is None:
        return None
    return Outcome(Status.PROVED, f"x(0) = {_text(v)} has L x(0) = 0: x(k) = x(0) for every k, never a consensus",
                   evidence={"x0": _text(v)}, decided_by=DecidedBy.EXACT)


def check_consensus_if(net: Network) -> Outcome:
    reached, basis, how = consensus(net)
    if reached:
        return Outcome(Status.PROVED, f"consensus from every x(0) ({how})", 1.0, {"how": how}, basis)
    if (stuck := _no_consensus(net)) is not None:
        return Outcome(Status.REFUTED, stuck.summary, -1.0, stuck.evidence, DecidedBy.EXACT)
    if reached is False:
        return Outcome(Status.REFUTED, f"some mode of P besides 1 is outside the unit circle ({how})", -1.0,
                       {"how": how, "x0": _text([fmpq(i + 1) for i in range(net.n)])}, basis)
    return Outcome(Status.INCONCLUSIVE, how, 0.0, {"how": how}, basis)


def check_consensus_only_if(net: Network) -> Outcome:
    found = _no_consensus(net)
    if found is not None:
        return found
    reached, basis, how = consensus(net)
    if reached:
        return Outcome(Status.REFUTED, f"consensus from every x(0) without a spanning tree ({how})", -1.0,
                       {"how": how}, basis)
    return Outcome(Status.INCONCLUSIVE, f"no fixed disagreement found; {how}", 0.0, {"how": how}, basis)


def check_average_if(net: Network) -> Outcome:
    reached, basis, how = consensus(net)
    w = agreement_weights(net)
    if reached and w is not None and all(x == fmpq(1, net.n) for x in w):
        return Outcome(Status.PROVED, f"consensus ({how}) on w^T x(0) with w = 1/{net.n} exactly: the average", 1.0,
                       {"w": _text(w)}, basis)
    if w is not None and (i := next((i for i, x in enumerate(w) if x != fmpq(1, net.n)), None)) is not None:
        return Outcome(Status.REFUTED, f"w_{i + 1} = {w[i]} != 1/{net.n}: from x(0) = e_{i + 1} a consensus is "
                       f"on {w[i]}, not the average 1/{net.n}", -1.0,
                       {"w": _text(w), "x0": _text([fmpq(int(j == i)) for j in range(net.n)])}, DecidedBy.EXACT)
    return check_consensus_if(net) if not reached else Outcome(Status.INCONCLUSIVE, how, 0.0, {"how": how}, basis)


def check_average_only_if(net: Network) -> Outcome:
    found = _no_consensus(net)
    if found is not None:
        return Outcome(Status.PROVED, found.summary + ", so never the average", evidence=found.evidence,
                       decided_by=DecidedBy.EXACT)
    w = agreement_weights(net)
    i = None if w is None else next((i for i, x in enumerate(w) if x != fmpq(1, net.n)), None)
    if i is not None:
        e = [fmpq(int(j == i)) for j in range(net.n)]
        return Outcome(Status.PROVED, f"w^T x(k) is invariant with w_{i + 1} = {w[i]}: from x(0) = e_{i + 1} "
                       f"a consensus can only be on {w[i]}, not the average 1/{net.n}",
                       evidence={"w": _text(w), "x0": _text(e)}, decided_by=DecidedBy.EXACT)
    reached, basis, how = consensus(net)
    if reached:
        return Outcome(Status.REFUTED, f"the average from every x(0) on an unbalanced digraph ({how})", -1.0,
                       {"how": how}, basis)
    return Outcome(Status.INCONCLUSIVE, how, 0.0, {"how": how}, basis)


# ------------------------------------------------------------------------- hypotheses, instances, search


def _integrators(net: Network) -> bool:
    v = net.case.design
    return v.model.A_exact == ((1,),) and v.model.B_exact == ((1,),) and v.K_exact == ((1,),)  # exact: Fraction(1) == 1


def _step(net: Network) -> bool:
    delta = max((net.L[i, i] for i in range(net.n)), default=fmpq(0))
    return net.eps > 0 and (delta == 0 or net.eps * delta < 1)


def _balanced(net: Network) -> bool:
    return all(sum((net.L[j, i] for j in range(net.n)), fmpq(0)) == 0 for i in range(net.n))  # 1^T L = 0


INTEGRATORS = Hypothesis("single integrators with K = 1 (x(k+1) = (I - eps L) x(k), eps = gain.c)", _integrators)
STEP = Hypothesis("0 < eps < 1/Delta, Delta = max_i sum_j a_ij", _step)
TREE = Hypothesis("the digraph has a spanning tree", lambda net: net.case.graph.has_spanning_tree)
NO_TREE = Hypothesis("the digraph has no spanning tree", lambda net: not net.case.graph.has_spanning_tree)
BALANCED = Hypothesis("the digraph is weight-balanced", _balanced)
UNBALANCED = Hypothesis("the digraph is not weight-balanced", lambda net: not _balanced(net))

EDGES = {"path 1 -> 2 -> 3": [[1, 2], [2, 3]], "cycle 1 -> 2 -> 3 -> 1": [[1, 2], [2, 3], [3, 1]],
         "two groups 1 <-> 2, 3 <-> 4": [[1, 2], [2, 1], [3, 4], [4, 3]], "two leaders 1 -> 3 <- 2": [[1, 3], [2, 3]],
         "undirected path 1 - 2 - 3": [[1, 2], [2, 1], [2, 3], [3, 2]]}


def _instances(*names: str) -> Any:
    return lambda: [Instance(f"{name}, eps = 0.25", case_of(Digraph.from_edges(EDGES[name]), "0.25")) for name in names]


def _cases(spanning_tree: bool, balanced: bool = False) -> Any:
    """Cases on drawn digraphs; ``balanced``: half of them made undirected (every edge both ways, one weight).

    A weight-balanced digraph with a spanning tree is strongly connected, but ``digraphs(strongly_connected=True)``
    (a cycle through every agent, plus chords) would leave out the undirected trees drawn here."""
    @st.composite
    def draw(draw: st.DrawFn) -> dict[str, Any]:
        graph = draw(digraphs(min_agents=2, max_agents=6, spanning_tree=spanning_tree))
        if balanced and graph.edges() and draw(st.booleans()):
            both = {(e[0], e[1]): e[2:] for e in graph.edges()} | {(e[1], e[0]): e[2:] for e in graph.edges()}
            graph = Digraph.from_edges([[a, b, *w] for (a, b), w in sorted(both.items())], n_agents=graph.n)
        return case_of(graph, draw(st.sampled_from(STEPS)))

    return draw


# ------------------------------------------------------------------------- figures: this protocol, simulated


def trajectories(check: Any, average: bool, net: Network, steps: int = 30) -> Figure:
    """``x_i(k)`` of ``x(k+1) = (I - eps L) x(k)`` from the check's witness ``x(0)`` (else ``1, 2, ..., N``),
    with the average of ``x(0)`` as the reference line for the average claims."""
    x0 = check(net).evidence.get("x0") or [str(i + 1) for i in range(net.n)]
    x = np.array([float(rational(v)) for v in x0])
    P = to_float(net.P())
    rows = [x]
    for _ in range(steps):
        rows.append(P @ rows[-1])
    xs = np.array(rows)
    mean = Reference("the average of x(0)", float(x.mean())) if average else None
    return Figure(f"x(k+1) = (I - eps L) x(k), eps = {float(net.eps):g}, from x(0) = ({', '.join(x0)})", (
        Panel("the agents' values", tuple(series(f"agent {i + 1}", xs[:, i]) for i in range(net.n)), reference=mean,
              y_label="x_i(k)"),))


def _claim(claim_id: str, statement: str, halves: tuple[Hypothesis[Network], ...], check: Any, method: str, tree: bool,
           instances: Any, average: bool) -> Claim[Network]:
    balanced = BALANCED in halves
    return Claim(id=claim_id, where="Ren & Beard 2005, Thm. 2.33; Olfati-Saber, Fax & Murray 2007, Lemma 3 and Thm. 6",
                 statement=statement, hypotheses=(INTEGRATORS, STEP, *halves), check=check, paper_instances=instances,
                 strategy=_cases(tree, balanced), method=method, prepare=Network.parse,
                 to_case=lambda net: net.spec, figure=functools.partial(trajectories, check, average))


#: How the consensus is decided, in every claim that needs it.
CONSENSUS = "I - eps Ltilde (the modes of P besides one 1) Schur by an exact Lyapunov certificate, else ball arithmetic"

CLAIMS = (
    _claim("consensus-if", "If the digraph has a spanning tree, the agents reach consensus from every x(0)", (TREE,),
           check_consensus_if, f"Exact: {CONSENSUS}.", True, _instances("path 1 -> 2 -> 3", "cycle 1 -> 2 -> 3 -> 1"), False),
    _claim("consensus-only-if", "The agents reach consensus from every x(0) only if the digraph has a spanning tree "
           "(without one, some x(0) does not reach consensus)", (NO_TREE,), check_consensus_only_if,
           "Exact: a non-constant x(0) in the kernel of L (a fixed point of P) is the witness.", False,
           _instances("two groups 1 <-> 2, 3 <-> 4", "two leaders 1 -> 3 <- 2"), False),
    _claim("average-if", "On a weight-balanced digraph with a spanning tree the consensus value is the average of "
           "x(0), for every x(0)", (TREE, BALANCED), check_average_if,
           f"Exact: {CONSENSUS}; the value is w^T x(0), w the left kernel of L with w^T 1 = 1, against 1/N.", True,
           _instances("cycle 1 -> 2 -> 3 -> 1", "undirected path 1 - 2 - 3"), True),
    _claim("average-only-if", "The consensus value is the average for every x(0) only if the digraph is weight-balanced "
           "(on an unbalanced digraph, with or without a spanning tree, some x(0) does not reach the average)",
           (UNBALANCED,), check_average_only_if, "Exact: a fixed non-constant x(0), or x(0) = e_i with w_i != 1/N "
           "(w^T x(k) is invariant, so a consensus is on w_i).", False, _instances("path 1 -> 2 -> 3", "two leaders 1 -> 3 <- 2"), True),
)

PAPER = Paper(
    id="classic-consensus",
    title="The classic discrete-time consensus theorem, verified",
    catalogue=tuple(c.id for c in CLAIMS),
    claims=lambda: {c.id: c for c in CLAIMS},
    out="reports/classic-consensus",
    reference="discrete-time consensus with the plain Laplacian (Ren & Beard, 2005; Olfati-Saber, Fax & Murray, 2007)",
    validate=functools.partial(validate_spec, spanning_tree=False),
)
