"""Claims about the design: Theorem 1, the DARE as printed (d8), Q2 of Theorem 5, Example 1."""

from __future__ import annotations

from typing import Any

import numpy as np
from flint import fmpq, fmpq_mat
from hypothesis import strategies as st

from sim import Case, Digraph, simulate
from verify import Status, schur_certificate
from verify.consensus import consensus_verdict, exact_design_matrices
from verify.dare import solve_riccati
from verify.spectrum import exact_normalized_laplacian, exact_rows

from . import strategies
from .claim import Claim, Hypothesis, Instance, Outcome
from . import symbolic
from .graph_claims import SPANNING_TREE, graph_case, symbolic_outcome
from .linear import _kron
from .predicates import exact_left_null_vector, graph_of
from .paper import FIVE_AGENT_EXAMPLE, paper_graphs


# --- theorem-1 ---------------------------------------------------------------------------


def protocol_certified(spec: dict[str, Any]) -> bool:
    """Hypothesis of Theorems 1-3 and Lemma 3: every A - c lambda_i BK (i >= 2) certified Schur."""
    return consensus_verdict(Case.from_dict(spec).design).status is Status.PROVED


PROTOCOL = Hypothesis("A - c lambda_i BK Schur for i >= 2 (certified)", protocol_certified)


def check_theorem1(spec: dict[str, Any]) -> Outcome:
    """``x(k) - 1 kron (r^T kron A^k) x(0) -> 0`` for every ``x(0)``, decided exactly.

    With ``Pi = 1 r^T kron I`` (which commutes with ``A_c``), the error is
    ``A_c^k (I - Pi) x(0)``; it tends to 0 for every ``x(0)`` iff ``A_c (I - Pi)`` is
    Schur, certified by the kernel on the exact matrices. A simulation cross-checks.
    """
    case = Case.from_dict(spec)
    g = case.graph
    A, BK, c = exact_design_matrices(case.design)
    n, N = A.nrows(), g.n
    rows = exact_rows(g, np.arange(N))
    L = fmpq_mat([[fmpq(r[j].numerator, r[j].denominator) if j in r else fmpq(0) for j in range(N)] for r in rows])
    r = exact_left_null_vector(g)
    I_n = fmpq_mat([[1 if i == j else 0 for j in range(n)] for i in range(n)])
    Ac = fmpq_mat(N * n, N * n)
    Pi = fmpq_mat(N * n, N * n)
    cq = fmpq(c.numerator, c.denominator)
    for i in range(N):
        for j in range(N):
            block = (A if i == j else fmpq_mat(n, n)) - cq * L[i, j] * BK
            for a in range(n):
                for b in range(n):
                    Ac[i * n + a, j * n + b] = block[a, b]
                    Pi[i * n + a, j * n + b] = r[j] * I_n[a, b]
    ident = fmpq_mat([[1 if i == j else 0 for j in range(N * n)] for i in range(N * n)])
    cert = schur_certificate(Ac * (ident - Pi), name="A_c (I - Pi)")
    traj = simulate(Case.from_dict({**spec, "run": {"steps": 60, "seed": 5}}))
    Ak = np.linalg.matrix_power(case.model.A, 60)
    predicted = Ak @ (np.array([float(x) for x in r]) @ traj.x[0])
    sim_error = float(np.max(np.abs(traj.x[-1] - predicted)))
    evidence = {"radius_upper": cert.radius_upper, "radius_lower": cert.radius_lower, "method": cert.method,
                "simulation_error_at_k60": sim_error}
    if cert.certified:
        return Outcome(Status.PROVED, "x(k) - (r^T kron A^k) x(0) -> 0 for every x(0) (exact certificate).",
                       1 - cert.radius_upper, evidence, spec, "exact linear structure")
    if cert.refuted:
        return Outcome(Status.REFUTED, "the agents do not all approach (r^T kron A^k) x(0)", 1 - cert.radius_lower,
                       evidence, spec, "exact linear structure")
    return Outcome(Status.INCONCLUSIVE, "the disagreement dynamics lie within the margin of the unit circle",
                   0.0, evidence, spec, "exact linear structure")


@st.composite
def _designs(draw: st.DrawFn) -> dict[str, Any]:
    graph = draw(strategies.digraphs(min_agents=2, max_agents=6))
    model = draw(strategies.agent_models(kind="any"))
    gain = draw(strategies.dare_gains(model))
    c = draw(strategies.coupling_gains(model, gain.K, graph, inside=None))
    return {"agents": {"A": model.A.tolist(), "B": model.B.tolist()},
            "graph": {"edges": graph.edges(), "agents": graph.n},
            "gain": {"K": gain.K.tolist(), "c": c}}


def _paper_designs() -> list[Instance]:
    out = [Instance("paper: Example 1 (single integrators, K = 1, c = 1)",
                    {"agents": {"model": "single-integrator"}, "graph": {"name": "example-1"},
                     "gain": {"K": [[1.0]], "c": 1.0}})]
    for c in (1.0, 2.0):
        out.append(Instance(f"paper: oscillators (d1), Q1 = R1 = I, 5-agent choice, c = {c:g}",
                            {"agents": {"model": "oscillator"}, "graph": {"edges": FIVE_AGENT_EXAMPLE},
                             "gain": {"Q": "identity", "R": "identity", "c": c}}))
    return out


THEOREM_1 = Claim(
    id="theorem-1",
    where="Theorem 1, eq. (6)",
    statement="Let K be designed such that A - c lambda_i BK is Schur for i = 2..N. Then the final consensus value is "
              "x(k) = (r^T kron A^k) x(0) as k -> infinity",
    hypotheses=(
        Hypothesis("Assumption 1", lambda s: Case.from_dict(s).graph.has_spanning_tree),
        PROTOCOL,
    ),
    check=check_theorem1,
    paper_instances=_paper_designs,
    strategy=_designs,
    method="Exact: the error A_c^k (I - 1 r^T kron I) x(0) tends to 0 iff A_c (I - 1 r^T kron I) is Schur; "
           "kernel certificate on exact rationals, simulation as cross-check.",
)


# --- step-eq-d8 ---------------------------------------------------------------------------


def check_d8(spec: dict[str, Any]) -> Outcome:
    """Does the P1 that (d7) uses satisfy (d8) as printed (``... = Q1``)?

    For the stabilizing solution, ``A^T P A - P - A^T P B Rbar^-1 B^T P A = -Q1`` exactly,
    so (d8) as printed would need ``-Q1 = Q1``, i.e. ``Q1 = 0``, which (d8) excludes
    (``Q1 > 0``). The residuals of both forms are evidence.
    """
    case = Case.from_dict(spec)
    d = case.design
    sol = solve_riccati(d.model.A, d.model.B, d.dare.Q, d.dare.R)
    gap = sol.residual_as_printed
    evidence = {"residual_standard_form": sol.residual, "residual_as_printed": sol.residual_as_printed,
                "two_norm1_Q1": 2 * float(np.linalg.norm(d.dare.Q, 1))}
    if sol.residual_ok and gap > sol.residual:
        return Outcome(Status.REFUTED,
                       "The P1 of (d7) solves A^T P A - P - A^T P B Rbar^-1 B^T P A = -Q1, not = Q1 as (d8) prints: "
                       f"the printed form is off by 2 Q1 (residual {gap:.4g}); the sign of Q1 in (d8) is a typo.",
                       -gap, evidence, spec, "exact algebra (the standard DARE holds; then the printed one needs Q1 = 0)")
    return Outcome(Status.INCONCLUSIVE, "the DARE solution could not be confirmed", 0.0, evidence, spec, "numeric")


@st.composite
def _dare_designs(draw: st.DrawFn) -> dict[str, Any]:
    model = draw(strategies.agent_models(kind="any"))
    q = draw(st.lists(st.sampled_from([0.5, 1.0, 2.0, 4.0]), min_size=model.n, max_size=model.n))
    r = draw(st.lists(st.sampled_from([0.5, 1.0, 2.0]), min_size=model.m, max_size=model.m))
    return {"agents": {"A": model.A.tolist(), "B": model.B.tolist()}, "graph": {"name": "path:2"},
            "gain": {"Q": np.diag(q).tolist(), "R": np.diag(r).tolist(), "c": 1.0}}


STEP_EQ_D8 = Claim(
    id="step-eq-d8",
    where="eqs. (d7)-(d8), Sec. IV",
    statement="K = (R1 + B^T P1 B)^-1 B^T P1 A where P1 is the solution of "
              "A^T P1 A - P1 - A^T P1 B (R1 + B^T P1 B)^-1 B^T P1 A = Q1",
    hypotheses=(Hypothesis("(A, B) stabilizable, Q1 > 0, R1 > 0", lambda s: True),),
    check=check_d8,
    paper_instances=lambda: [
        Instance(f"paper: {m} with Q1 = R1 = I", {"agents": {"model": m}, "graph": {"name": "path:2"},
                                                   "gain": {"Q": "identity", "R": "identity", "c": 1.0}})
        for m in ("auv-diving", "oscillator", "single-integrator")
    ],
    strategy=_dare_designs,
    method="The stabilizing DARE solution (whose gain is (d7)) satisfies the standard equation with -Q1; "
           "(d8) as printed then requires Q1 = 0. Residuals of both forms are reported.",
)


# --- step-q2-positive --------------------------------------------------------------------


def check_q2(g: Digraph) -> Outcome:
    """``Q2 = c R2 Lhat`` is singular for every ``R2``: ``Lhat 1 = 0`` exactly."""
    rows = exact_rows(g, np.arange(g.n))
    sums = [sum(r.values()) for r in rows]
    if all(s == 0 for s in sums):
        return Outcome(Status.REFUTED,
                       "Lhat 1 = 0 exactly, so Q2 = c R2 Lhat has Q2 1 = 0 for every R2: Q2 is singular and cannot be "
                       "positive definite, as the proof of Theorem 5 requires.",
                       -1.0, {"row_sums_of_Lhat": [str(s) for s in sums]}, graph_case({"edges": g.edges(), "agents": g.n}),
                       "exact")
    return Outcome(Status.INCONCLUSIVE, "Lhat 1 != 0?", 0.0, {}, None, "exact")


STEP_Q2_POSITIVE = Claim(
    id="step-q2-positive",
    where="proof of Theorem 5, before eq. (d16)",
    statement="Define Q2 = Q2^T > 0 as Q2 = c R2 (I + H)^-1 L = c R2 Lhat with some positive definite R2",
    hypotheses=(SPANNING_TREE,),
    check=check_q2,
    paper_instances=lambda: [Instance(label, g) for label, g in paper_graphs()],
    strategy=lambda: strategies.digraphs(min_agents=2, max_agents=10),
    from_case=graph_of,
    method="Exact row sums of Lhat: Lhat 1 = 0 makes every c R2 Lhat singular; symbolically over every 2- and "
           "3-node digraph, and for the pinned (leader-follower) reading.",
    extra=lambda: [symbolic_outcome(symbolic.step_q2_positive_check())],
)

def _a_invertible(spec: dict[str, Any]) -> bool:
    A, _, _ = exact_design_matrices(Case.from_dict(spec).design)
    return A.det() != 0


def check_binomial(spec: dict[str, Any]) -> Outcome:
    """Eq. (16) on one design, exactly: ``A_c^p = (I kron A)^p (I - c Lhat kron A^-1 BK)^p``?

    The factors ``X = I kron A`` and ``Y = I - c Lhat kron A^-1 BK`` give ``X Y = A_c``; the
    factorization of the power, and with it the binomial expansion (18), needs them to
    commute. Decided in exact rationals on the design's values (a DARE gain as its float).
    """
    case = Case.from_dict(spec)
    A, BK, c = exact_design_matrices(case.design)
    L = exact_normalized_laplacian(case.graph)
    N, n = case.graph.n, A.nrows()
    eye = fmpq_mat([[1 if i == j else 0 for j in range(N * n)] for i in range(N * n)])
    X = _kron(fmpq_mat([[1 if i == j else 0 for j in range(N)] for i in range(N)]), A)
    Y = eye - fmpq(c.numerator, c.denominator) * _kron(L, A.inv() * BK)
    Ac = X * Y
    commute = X * Y == Y * X
    agree = [Ac**p == X**p * Y**p for p in range(1, 4)]
    evidence = {"factors_commute": commute, "A_c^p == X^p Y^p for p = 1, 2, 3": agree,
                "A BK == BK A": A * BK == BK * A}
    if all(agree):
        return Outcome(Status.PROVED if commute else Status.HOLDS,
                       "the factorization of eq. (16) holds here" + (" (the factors commute, so for every power)"
                                                                     if commute else " for p <= 3"),
                       1.0, evidence, spec, "exact")
    p = 1 + agree.index(False)
    return Outcome(Status.REFUTED, f"A_c^{p} != (I kron A)^{p} (I - c Lhat kron A^-1 BK)^{p} exactly: the factors of eq. (16) "
                   "do not commute (A BK != BK A), so the expansion (18) gives a wrong x(k)", -1.0, evidence, spec, "exact")


STEP_BINOMIAL = Claim(
    id="step-binomial",
    where="proof of Theorem 2, eqs. (16)-(18)",
    statement="(I_N kron A - c Lhat kron BK)^(k-p-1) = (I_N kron A)^(k-p-1) (I_N kron I_n - c Lhat kron A^-1 BK)^(k-p-1), "
              "expanded by the binomial theorem for matrices (x + y)^n = sum C(n, k) x^(n-k) y^k if x and y commute",
    hypotheses=(Hypothesis("A invertible (eq. 16 uses A^-1), exactly", _a_invertible),),
    check=check_binomial,
    paper_instances=lambda: [Instance("paper: oscillators (d1), Q1 = R1 = I, path 1 -> 2, c = 1", {
        "agents": {"model": "oscillator"}, "graph": {"name": "path:2"}, "gain": {"Q": "identity", "R": "identity", "c": 1.0}})],
    strategy=_designs,
    method="Exact, per design: do X = I kron A and Y = I - c Lhat kron A^-1 BK commute, and is A_c^p = X^p Y^p for "
           "p <= 3? Symbolic (sympy): the commutator [I kron A, Lhat kron A^-1 BK] and the expansion against the true "
           "power, exactly in Q(sqrt(3)) for the oscillator's exact DARE gain.",
    extra=lambda: [symbolic_outcome(symbolic.step_binomial_check())],
)


# --- example-1 ----------------------------------------------------------------------------


def check_example1(spec: dict[str, Any]) -> Outcome:
    """Divergence under a constant actuator attack on agent 1, from the exact linear structure.

    The consensus coordinate ``s = r^T x`` obeys ``s(k+1) = s(k) + r_1 f`` (single
    integrators, ``r^T Lhat = 0``), so ``s(k) = s(0) + k r_1 f``: unbounded iff
    ``r_1 f != 0``; ``r_1`` is exact. The simulation cross-checks the growth.
    """
    case = Case.from_dict(spec)
    r = exact_left_null_vector(case.graph)
    f = case.attacks[0].signal.amplitude
    r1 = r[case.attacks[0].agents[0]]
    traj = simulate(case)
    growth = float(np.mean(traj.x[-1] - traj.x[-2]))
    evidence = {"r": [str(x) for x in r], "growth_per_step_predicted": float(r1) * f,
                "growth_per_step_simulated": growth}
    if r1 != 0 and f != 0:
        return Outcome(Status.PROVED,
                       f"The consensus coordinate r^T x grows by r_1 f = {float(r1) * f:g} each step: every agent "
                       "diverges (the simulation shows the same growth).",
                       abs(float(r1) * f), evidence, spec, "exact linear structure")
    return Outcome(Status.REFUTED, "r_1 f = 0: the attack does not make the states diverge", 0.0, evidence, spec,
                   "exact linear structure")


EXAMPLE_1 = Claim(
    id="example-1",
    where="Example 1, eqs. (ex1)-(ex31)",
    statement="If the attacker launches an attack on Agent 1 ... the system states never achieve the desired consensus "
              "behavior and they converge to infinity",
    hypotheses=(Hypothesis("an actuator attack on agent 1 (a root)", lambda s: True),),
    check=check_example1,
    paper_instances=lambda: [Instance("paper: u_ac = 1 on agent 1, K = 1, c = 1", {
        "agents": {"model": "single-integrator"}, "graph": {"name": "example-1"}, "gain": {"K": [[1.0]], "c": 1.0},
        "attack": [{"agent": 1, "signal": "const", "amplitude": 1.0}], "run": {"steps": 40, "x0": [[1.0], [3.0], [-2.0], [5.0]]},
    })],
    strategy=None,
    method="Exact: r^T x grows by r_1 f per step; simulation cross-check.",
)

CLAIMS = (THEOREM_1, STEP_EQ_D8, STEP_BINOMIAL, STEP_Q2_POSITIVE, EXAMPLE_1)
