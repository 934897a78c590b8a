"""Steps of the proofs: the bounds (15a)-(15b) of Theorem 2, the Lyapunov function (d16), Remark 3."""

from __future__ import annotations

from typing import Any

from fractions import Fraction

import numpy as np
from flint import fmpq, fmpq_mat
from hypothesis import strategies as st

from sim import Case
from verify import Status
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, UNDECIDED, response
from verify import to_fmpq_mat
from verify.kernel import eigenvalue_enclosures, schur_certificate
from verify.theorem5 import lyapunov_d16

from .attack_claims import COMPROMISED, PROTOCOL, SINGLE_ATTACK, _example_1_case, _oscillator_case
from .claim import Claim, Hypothesis, Instance, Outcome
from .effect_claims import _attacked
from .linear import _eye, closed_loop, decide
from .predicates import compromised_agents, exact_left_null_vector, model_marginally_stable, s_nonzero
from .resilient_claims import _in_range_designs, _paper, _ranges_hold


def _bounded_signal(s: Any) -> bool:
    if s.kind in ("const", "sin", "random"):  # random: uniform in [-amplitude, amplitude]
        return True
    C = s.C if s.C is not None else np.eye(s.W.shape[0])
    return response(s.W, None, None, [], C, s.f0).behaviour in (CONVERGES, BOUNDED)


def _bounded_attack(spec: dict[str, Any]) -> bool:
    return all(_bounded_signal(a.signal) for a in Case.from_dict(spec).attacks)


def _nonsingular(spec: dict[str, Any]) -> bool:
    return closed_loop(Case.from_dict(spec)).det() != 0


# --- step-sum-bound ------------------------------------------------------------------------


def _injections(case: Case, k: int) -> list[fmpq_mat]:
    """``(I kron B) f(p)`` for ``p = 0..k``, exactly from the attack's values (floats as their values)."""
    atk = case.attacks[0]
    N, n = case.graph.n, case.model.n
    Bq = to_fmpq_mat(case.model.B_exact if case.model.B_exact is not None else case.model.B, "B")
    values = atk.signal.values(k, rows=len(atk.agents))
    out = []
    for p in range(k + 1):
        col = fmpq_mat(N * n, 1)
        for r, a in enumerate(atk.agents):
            u = values[p][r] if values[p].ndim == 2 else values[p]
            Bu = Bq * to_fmpq_mat(np.asarray(u, dtype=float).reshape(-1, 1), "f")
            for i in range(n):
                col[a * n + i, 0] += Bu[i, 0]
        out.append(col)
    return out


def check_sum_bound(spec: dict[str, Any]) -> Outcome:
    """``||sum_p A_c^(k-p-1) (I kron B) f(p)|| <= ||(I kron B) f(k)|| / |lambda_min(A_c)|`` at ``k = run.steps``.

    ``f`` is the case's actuator attack; the left side is exact (rationals), the right
    side uses a rigorous lower bound on the smallest eigenvalue modulus (``A_c`` is not
    symmetric), so a refutation compares exact squares with that bound.
    """
    case = Case.from_dict(spec)
    M = closed_loop(case)
    k = case.run.steps
    f = _injections(case, k)
    total = fmpq_mat(M.nrows(), 1)
    for p in range(k):
        total = M * total + f[p]  # Horner: sum_p M^(k-p-1) f(p)
    lhs2 = sum((total[i, 0] ** 2 for i in range(total.nrows())), fmpq(0))
    rhs_num2 = sum((f[k][i, 0] ** 2 for i in range(f[k].nrows())), fmpq(0))
    enc = eigenvalue_enclosures(M)
    lam_lo = min(float(abs(z).lower()) for z in enc.eigenvalues)
    lam_hi = min(float(abs(z).upper()) for z in enc.eigenvalues)
    evidence = {"k": k, "lhs": float(lhs2) ** 0.5, "norm_f_k": float(rhs_num2) ** 0.5,
                "lambda_min_modulus": [lam_lo, lam_hi]}
    if lam_lo > 0:
        lam = Fraction(lam_lo)
        refuted = Fraction(int(lhs2.p), int(lhs2.q)) * lam * lam > Fraction(int(rhs_num2.p), int(rhs_num2.q))
        if refuted:
            return Outcome(Status.REFUTED, f"at k = {k} the sum has norm {float(lhs2) ** 0.5:.4g} but the bound gives "
                           f"{float(rhs_num2) ** 0.5 / lam_lo:.4g} or less", -1.0, evidence, spec,
                           "exact sum, rigorous eigenvalue enclosure")
    return Outcome(Status.HOLDS, "the inequality holds at this k", 1.0, evidence, spec, "exact sum, eigenvalue enclosure")


def _sum_bound_case(k: int, amplitude: float, agent: int = 1, c: float = 0.5) -> dict[str, Any]:
    """Example 1's graph and integrators, ``u = c eps``: with ``c = 1`` one eigenvalue of A_c is exactly 0."""
    return {**_example_1_case(agent), "gain": {"K": [[1.0]], "c": c},
            "attack": [{"agent": agent, "signal": "const", "amplitude": amplitude}], "run": {"steps": k}}


STEP_SUM_BOUND = Claim(
    id="step-sum-bound", where="proof of Theorem 2, between eqs. (15a) and (15b)",
    statement="|| sum_{p=0}^{k-1} (A_c)^(k-p-1) f(p) || <= || f(k) || / | lambda_min(A_c) |",
    hypotheses=(SINGLE_ATTACK, COMPROMISED,
                Hypothesis("an actuator attack", lambda s: s["attack"][0].get("channel", "actuator") == "actuator"),
                Hypothesis("A_c nonsingular, exactly (the bound divides by |lambda_min(A_c)|)", _nonsingular)),
    check=check_sum_bound,
    paper_instances=lambda: [
        Instance("Example 1, c = 0.5, constant u_ac = 1 on agent 1, k = 20", _sum_bound_case(20, 1.0)),
        Instance("Example 1, c = 0.5, constant u_ac = 1 on agent 3 (non-root), k = 20", _sum_bound_case(20, 1.0, 3)),
        Instance("Example 1 as printed (c = 1): A_c is singular, (15b) undefined", _sum_bound_case(20, 1.0, 1, 1.0)),
    ],
    strategy=lambda: st.builds(_sum_bound_case, st.integers(1, 30), st.sampled_from([0.5, 1.0, 2.0]),
                               st.sampled_from([1, 2, 3, 4]), st.sampled_from([0.5, 0.25, 1.5, 1.0])),
    method="Both sides at k = run.steps for the case's attack: the sum exactly (rationals), |lambda_min(A_c)| "
           "(smallest eigenvalue modulus; A_c is not symmetric) by a rigorous enclosure.",
    not_reached="attack sequences other than the schema's signals on Example 1's agents (the search draws constant "
                "attacks on Example 1's graph; the paper instances and the corpus carry the rest)",
)


# --- theorem-2.3 -----------------------------------------------------------------------------


def check_theorem23(spec: dict[str, Any]) -> Outcome:
    """The bound (15b) from rest: ``||x(k)|| <= N_f ||B|| b_f / |lambda_min(A_c)|`` for every k."""
    case = Case.from_dict(spec)
    M = closed_loop(case)
    n = M.nrows()
    Mf = np.array([[float(M[i, j]) for j in range(n)] for i in range(n)])
    lam = float(np.min(np.abs(np.linalg.eigvals(Mf))))
    # b_f: the largest |f_i(k)| over the tables, measured on the signals' first 400 values (an estimate; any
    # finite value serves, since the refutation is an unbounded ||x(k)|| against a finite right side)
    b_f = max(float(np.max(np.linalg.norm(a.signal.values(400, rows=len(a.agents)), axis=-1))) for a in case.attacks)
    n_f = len(compromised_agents(spec))
    bound = n_f * float(np.linalg.norm(case.model.B, 2)) * b_f / lam if lam > 0 else float("inf")
    run = decide(case, _eye(n), True, "x")
    evidence = {"bound_15b": bound, "N_f": n_f, "b_f_estimate": b_f, "x_behaviour_from_rest": run.behaviour,
                "lambda_min_modulus": lam}
    if run.behaviour == UNBOUNDED and np.isfinite(bound):
        return Outcome(Status.REFUTED, f"||x(k)|| grows without bound (exact) while (15b) bounds it by {bound:.4g}",
                       -1.0, evidence, spec, "exact linear structure", decisions=(run,))
    if run.behaviour == UNDECIDED:
        return Outcome(Status.INCONCLUSIVE, "undecided", 0.0, evidence, spec, "exact linear structure")
    return Outcome(Status.HOLDS, "x stays bounded; (15b) not contradicted in the long run", 1.0, evidence, spec,
                   "exact linear structure", decisions=(run,))


THEOREM_23 = Claim(
    id="theorem-2.3", where="Theorem 2, part 3, eq. (15b)",
    statement="The deviation of the network from the desired behavior depends on the number of compromised agents, "
              "their attack signal magnitude and the number of agents reachable from them: ||x(k)|| <= "
              "||(r^T kron A^k) x(0)|| + N_f ||B|| b_f / |lambda_min(A_c)|",
    hypotheses=(COMPROMISED, PROTOCOL,
                Hypothesis("a bounded attack: b_f finite (const, sin, or imp whose C W^k f0 is bounded, exact)",
                           _bounded_attack),
                Hypothesis("A_c nonsingular, exactly: (15b) divides by |lambda_min(A_c)|", _nonsingular)),
    check=check_theorem23,
    paper_instances=lambda: [Instance("paper: Example 1, u_ac = 1 on agent 1", _example_1_case(1)),
                             Instance("Example 1 graph, u_ac = 1 on agent 3", _example_1_case(3))],
    strategy=_attacked,
    method="From rest (x(0) = 0, so the first term is 0): if x(k) grows without bound (exact), the finite bound "
           "(15b) fails, whatever finite b_f is. lambda_min(A_c) is read as the smallest eigenvalue modulus; an A_c "
           "with an exact zero eigenvalue (Example 1 as printed, c K = 1) makes the bound undefined and is outside "
           "the hypotheses. Several attack tables, each with its own signal, channel and start (eq. 14).",
)


# --- step-lyapunov-d16 ---------------------------------------------------------------------


def check_d16(spec: dict[str, Any]) -> Outcome:
    """(d16) positive definite? ``V(1 kron v, d = 0) = c (1^T R2 Lhat 1)(v^T P1 v) = 0`` for every R2."""
    case = Case.from_dict(spec)
    lhat = case.graph.normalized_laplacian(sparse=False)
    flags = lyapunov_d16(case.design, lhat)
    evidence = {"R2": "identity (for the flags)", **flags.__dict__,
                "structural": "Lhat 1 = 0, so V vanishes at x - xhat = 1 kron v, d = 0 for every R2 > 0"}
    if not flags.v_positive_definite:
        return Outcome(Status.REFUTED,
                       "V of (d16) is not positive definite: Lhat 1 = 0 makes it vanish on x - xhat = 1 kron v, "
                       f"d = 0 (for every R2); with R2 = I it is {'non-increasing' if flags.v_nonincreasing else 'not non-increasing'} "
                       "along the loop", -1.0, evidence, spec, "exact")
    return Outcome(Status.HOLDS if flags.v_nonincreasing else Status.REFUTED,
                   "V positive definite" + ("" if flags.v_nonincreasing else " but not decreasing along the loop"),
                   0.0, evidence, spec, "exact")


STEP_D16 = Claim(
    id="step-lyapunov-d16", where="proof of Theorem 5, eqs. (d16)-(d26), (d12bb)",
    statement="V(k) = x~^T (Q2 kron P1) x~ + theta^-2 d~^T (R2 kron Rbar1) d~ is a Lyapunov candidate with "
              "Delta V <= 0 on the stated ranges of c and theta outside the ball (d12bb)",
    hypotheses=(Hypothesis("K from (d7)-(d8) and a compensator", lambda s: "Q" in s["gain"] and "compensator" in s),
                Hypothesis("c and theta in Theorem 5's ranges (some reading)", _ranges_hold)),
    check=check_d16,
    paper_instances=lambda: [Instance("paper: oscillators, theta = 0.3, c = 1", _paper(2, {"signal": "sin"}))],
    strategy=_in_range_designs,
    method="Exact definiteness (kernel) of the quadratic form V on (x - xhat, d) with R2 = I, and of V - V(M .) "
           "along the attack-free loop; the structural zero Lhat 1 = 0 holds for every R2.",
)


# --- remark-3 --------------------------------------------------------------------------------


#: Two steady deviations this close (relative) count as equal, for the strict reading of "more".
REMARK3_RTOL = 1e-9


def _steady(case: Case, i: int) -> float:
    """Steady size of agent i's deviation from the attack-free run, ``|G_i(z) f|``.

    ``M' = M - (1 r^T) kron A`` equals ``A_c`` on the disagreement subspace and is 0 on
    the consensus direction (the projector ``1 r^T kron I`` commutes with ``A_c``): when
    the attack does not drive the consensus direction (``S(k) = 0``) or ``A`` is Schur, the
    steady response is ``(z I - M')^-1 E``, defined for a marginally stable ``A`` too.
    """
    M = closed_loop(case)
    n = M.nrows()
    Mf = np.array([[float(M[a, b]) for b in range(n)] for a in range(n)])
    if not _schur_agent(case):
        r = np.array([float(x) for x in exact_left_null_vector(case.graph)])
        Mf = Mf - np.kron(np.outer(np.ones(case.graph.n), r), case.model.A)
    atk = case.attacks[0]
    s = atk.signal
    nn = case.model.n
    sel = np.zeros(case.graph.n)
    sel[list(atk.agents)] = 1.0
    vec = s.vector if s.vector is not None else np.ones(s.dim)
    E = np.kron(sel, case.model.B @ (s.amplitude * vec))
    z = 1.0 if s.kind == "const" else np.exp(1j * s.frequency)
    G = np.linalg.solve(z * np.eye(n) - Mf, E)
    return float(np.linalg.norm(G[i * nn : (i + 1) * nn]))


def _schur_agent(case: Case) -> bool:
    return schur_certificate(case.model.A_exact if case.model.A_exact is not None else case.model.A).certified


def _steady_exists(spec: dict[str, Any]) -> bool:
    case = Case.from_dict(spec)
    return _schur_agent(case) or (model_marginally_stable(case) and not s_nonzero(spec))


def check_remark3(spec: dict[str, Any]) -> Outcome:
    """Steady deviation of intact agents against their distance from the attacked agent.

    Failure kinds: ``farther-deviates-more`` (against both readings of "the closer, the
    more") and ``equal-deviation`` (against the strict reading only: a closer agent
    deviates exactly as much, within ``REMARK3_RTOL``).
    """
    case = Case.from_dict(spec)
    src = case.attacks[0].agents[0]
    from scipy.sparse.csgraph import shortest_path

    dist = shortest_path(case.graph.adjacency.T, indices=src, unweighted=True)
    intact = [i for i in range(case.graph.n) if i != src and np.isfinite(dist[i])]
    size = {i: _steady(case, i) for i in intact}
    pairs = [(i, j) for i in intact for j in intact if dist[i] < dist[j]]
    more = [(i + 1, j + 1) for i, j in pairs if size[j] > size[i] * (1 + REMARK3_RTOL) + 1e-300]
    equal = [(i + 1, j + 1) for i, j in pairs if abs(size[j] - size[i]) <= REMARK3_RTOL * max(size[i], size[j])]
    evidence = {"distance": {str(i + 1): float(dist[i]) for i in intact},
                "steady_deviation": {str(i + 1): size[i] for i in intact},
                "readings": {"weak (never less)": not more, "strict (always more)": not more and not equal}}
    how = "numeric (steady-state gains of the exact loop)"
    if more:
        i, j = more[0]
        return Outcome(Status.REFUTED, f"agent {j} is farther from the attacked agent than agent {i} but deviates more "
                       f"({size[j - 1]:.4g} > {size[i - 1]:.4g}): false under both readings of 'the closer, the more'",
                       -1.0, evidence, spec, how, kind="farther-deviates-more")
    if equal:
        i, j = equal[0]
        return Outcome(Status.REFUTED, f"agent {j} is farther from the attacked agent than agent {i} and deviates exactly "
                       f"as much ({size[j - 1]:.4g}): false under the strict reading of 'the more', true under the weak one",
                       -0.5, evidence, spec, how, kind="equal-deviation")
    return Outcome(Status.HOLDS, "deviation decreases strictly with distance here", 1.0, evidence, spec, how)


REMARK_3 = Claim(
    id="remark-3", where="Remark 3 (eq. 2q)",
    statement="the closer the agent is to the source of the attack, the more its value will be deviated from the "
              "desired consensus",
    hypotheses=(SINGLE_ATTACK, COMPROMISED, PROTOCOL,
                Hypothesis("one attacked agent, actuator, const or sin", lambda s: s["attack"][0]["signal"] in ("const", "sin")
                           and s["attack"][0].get("channel", "actuator") == "actuator"
                           and not isinstance(s["attack"][0]["agent"], list)),
                Hypothesis("a steady deviation exists: A Schur, or A marginally stable and S(k) = 0 (exact)", _steady_exists)),
    check=check_remark3,
    paper_instances=lambda: [Instance("oscillators, u_3^a = sin(k) on agent 3 (non-root)", _oscillator_case(3, {"signal": "sin"})),
                             Instance("Example 1 graph, u_ac = 1 on agent 3 (non-root)", _example_1_case(3))],
    strategy=lambda: _attacked(kinds=("const", "sin"), channels=("actuator",), marginal=False, max_tables=1),
    failure_kinds=("farther-deviates-more", "equal-deviation"),
    method="Steady-state deviation |G_i(z) f| of each intact agent (numeric gains of the exact loop, on the "
           "disagreement subspace for a marginally stable A) against its graph distance from the attacked agent. "
           "'The more' is read two ways, reported apart as failure kinds: weak (a farther agent never deviates more) "
           "and strict (a closer agent always deviates more). With a marginally stable A and an attack on a root the "
           "consensus direction is driven and no steady deviation exists to compare.",
    not_reached="sensor attacks, imp and random signals, several attacked agents (the remark speaks of one source)",
)

CLAIMS = (THEOREM_23, STEP_SUM_BOUND, STEP_D16, REMARK_3)
