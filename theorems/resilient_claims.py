"""Theorem 5: the resilient protocol (d9)-(d11a) under sensor and actuator attacks.

The error loop ``z = (x - xhat, d)`` of :mod:`verify.loop`, built exactly, with the attack
generator in the state, decides boundedness (:mod:`verify.longrun`). "The bound can be
made arbitrarily small" is read as: the steady-state size of ``x - xhat`` goes to 0 as
``theta`` ranges over (0, theta_max); it is measured numerically by the loop's gain at the
attack's frequencies over a grid of ``theta`` (a floating computation, said so).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq, fmpq_mat
from hypothesis import assume
from hypothesis import strategies as st

from sim import Case
from verify import Status, to_fmpq_mat
from verify.consensus import exact_design_matrices
from verify.longrun import UNBOUNDED, UNDECIDED, bibo_response, response, sinusoid_response
from verify.region import admissible_c
from verify.theorem5 import theorem5_readings

from . import strategies
from .claim import Claim, Hypothesis, Instance, Outcome
from .linear import _eye, _kron, loop_laplacian
from .design_claims import PROTOCOL
from .attack_claims import COMPROMISED, SINGLE_ATTACK
from .paper import FIVE_AGENT_EXAMPLE
from .predicates import every_listed_agent_compromised

THETA_GRID = (0.9, 0.5, 0.3, 0.1, 0.03, 0.01, 0.001)


def _loop(case: Case, theta: float) -> tuple[fmpq_mat, Any, Any]:
    """Exact ``M`` and the blocks needed for the inputs: ``(M, (B, BK, K, Lhat, c), sizes)``."""
    A, BK, c = exact_design_matrices(case.design)
    model = case.design.model
    B = to_fmpq_mat(model.B_exact if model.B_exact is not None else model.B, "B")
    K = to_fmpq_mat(case.design.K, "K")
    L = loop_laplacian(case)
    N, n, m = case.graph.n, A.nrows(), B.ncols()
    cq = fmpq(c.numerator, c.denominator)
    q = Fraction(theta)
    th = fmpq(q.numerator, q.denominator)
    top = _kron(_eye(N), A) - cq * _kron(L, BK)
    M = fmpq_mat(N * (n + m), N * (n + m))
    IB = _kron(_eye(N), B)
    LK = _kron(L, K)
    for i in range(N * n):
        for j in range(N * n):
            M[i, j] = top[i, j]
        for j in range(N * m):
            M[i, N * n + j] = -IB[i, j]
    for i in range(N * m):
        for j in range(N * n):
            M[N * n + i, j] = th * cq * LK[i, j]
        M[N * n + i, N * n + i] = th
    return M, (B, BK, K, L, cq, th), (N, n, m)


def _inputs(case: Case, parts: Any, sizes: Any, direction: np.ndarray) -> fmpq_mat:
    B, BK, K, L, cq, th = parts
    N, n, m = sizes
    atk = case.attacks[0]
    sel = fmpq_mat([[1 if a in atk.agents else 0] for a in range(N)])
    v = to_fmpq_mat(np.asarray(direction, dtype=float).reshape(-1, 1), "direction")
    if atk.channel == "actuator":
        top, bottom = _kron(sel, B * v), fmpq_mat(N * m, 1)
    else:
        top, bottom = -cq * _kron(L * sel, BK * v), th * cq * _kron(L * sel, K * v)
    return fmpq_mat([[top[i, 0]] for i in range(N * n)] + [[bottom[i, 0]] for i in range(N * m)])


def _columns(case: Case, parts: Any, sizes: Any) -> tuple[fmpq_mat, str, Any]:
    s = case.attacks[0].signal
    vec = s.vector if s.vector is not None else np.ones(s.dim)
    if s.kind == "imp":
        Cw = s.C if s.C is not None else np.eye(s.W.shape[0])
        cols = [_inputs(case, parts, sizes, s.amplitude * Cw[:, j]) for j in range(Cw.shape[1])]
    elif s.kind == "random":
        cols = [_inputs(case, parts, sizes, np.eye(s.dim)[:, j]) for j in range(s.dim)]
    else:
        cols = [_inputs(case, parts, sizes, s.amplitude * vec)]
    E = fmpq_mat([[c[i, 0] for c in cols] for i in range(cols[0].nrows())])
    return E, s.kind, s


def _behaviour(case: Case, theta: float) -> str:
    M, parts, sizes = _loop(case, theta)
    N, n, m = sizes
    C = fmpq_mat([[1 if j == i else 0 for j in range(N * (n + m))] for i in range(N * n)])
    E, kind, s = _columns(case, parts, sizes)
    if kind == "const":
        return response(M, E, np.eye(1), [1.0], C).behaviour
    if kind == "imp":
        return response(M, E, s.W, s.f0, C).behaviour
    if kind == "sin":
        return sinusoid_response(M, E, C, s.frequency).behaviour
    return bibo_response(M, E, C).behaviour


def _steady_size(case: Case, theta: float) -> float:
    """Numerical size of the steady error: the loop's gain at the attack's frequencies."""
    M, parts, sizes = _loop(case, theta)
    N, n, _ = sizes
    E, kind, s = _columns(case, parts, sizes)
    Mf = np.array([[float(M[i, j]) for j in range(M.ncols())] for i in range(M.nrows())])
    Ef = np.array([[float(E[i, j]) for j in range(E.ncols())] for i in range(E.nrows())])
    if kind == "const":
        points = [1.0]
    elif kind == "sin":
        points = [np.exp(1j * s.frequency)]
    elif kind == "imp":
        points = list(np.linalg.eigvals(s.W))
    else:
        points = list(np.exp(1j * np.linspace(0, np.pi, 257)))
    sizes_found = []
    for z in points:
        try:
            G = np.linalg.solve(z * np.eye(Mf.shape[0]) - Mf, Ef)[: N * n]
        except np.linalg.LinAlgError:
            return float("inf")
        sizes_found.append(float(np.linalg.norm(G, 2)))
    return max(sizes_found)


def _theta_bound(case: Case) -> float:
    """The largest theta bound over the readings whose c range holds (0 when none does)."""
    lhat = case.graph.normalized_laplacian(sparse=False)
    eig = np.linalg.eigvals(lhat)
    eig = eig[np.abs(eig) > 1e-12]
    adm = admissible_c(case.model.A, case.design.BK, list(eig))
    return max((r.theta_bound for r in theorem5_readings(case.design, eig, adm) if r.c_ok), default=0.0)


def check_theorem5(spec: dict[str, Any]) -> Outcome:
    """x - xhat bounded (exact), and its steady size going to 0 over the allowed theta (numeric).

    Failure kinds, strongest first: ``unbounded`` (x - xhat grows without bound at the
    case's theta, exact) and ``not-small`` (bounded, but its steady size does not shrink
    over the allowed thetas at which the loop keeps it bounded).
    """
    case = Case.from_dict(spec)
    theta = case.design.compensator.theta
    bounded = _behaviour(case, theta)
    evidence: dict[str, Any] = {"x_minus_xhat": bounded, "theta": theta}
    if bounded == UNDECIDED:
        return Outcome(Status.INCONCLUSIVE, "the long-run behaviour is undecided", 0.0, evidence, spec, "exact linear structure")
    if bounded == UNBOUNDED:
        atk = case.attacks[0]
        return Outcome(Status.REFUTED,
                       f"with the compensator (theta = {theta:g}), a {atk.signal.kind} {atk.channel} attack on agent(s) "
                       f"{[a + 1 for a in atk.agents]} drives x - xhat without bound", -2.0, evidence, spec,
                       "exact linear structure", kind="unbounded")
    limit = _theta_bound(case)
    grid = [t for t in THETA_GRID if t < limit] or [theta]
    stable = [t for t in grid if t == theta or _behaviour(case, t) not in (UNBOUNDED, UNDECIDED)]
    scan = {t: _steady_size(case, t) for t in stable}
    evidence["steady_size_by_theta"] = {str(t): v for t, v in scan.items()}
    evidence["theta_scan"] = (f"theta in {grid} below the readings' bound {limit:.4g}; only thetas where x - xhat "
                              "is bounded (exact) enter the scan")
    sizes = list(scan.values())
    small = min(sizes) <= 1e-3 * max(max(sizes), 1e-300) or max(sizes) < 1e-12
    if small:
        return Outcome(Status.HOLDS, "x - xhat stays bounded (exact) and its steady size shrinks with theta (numeric).",
                       1.0, evidence, spec, "exact linear structure + numeric theta scan")
    best = min(scan, key=lambda t: scan[t])
    return Outcome(Status.REFUTED,
                   f"x - xhat stays bounded here (theta = {theta:g}), but its steady size cannot be made small through "
                   f"theta: it is {scan[best]:.3g} at best (theta = {best:g}), over the allowed thetas {list(scan)} at "
                   "which the loop keeps it bounded (numeric gain of the exact loop)",
                   -min(sizes), evidence, spec, "exact boundedness + numeric theta scan", kind="not-small")


def _ranges_hold(spec: dict[str, Any]) -> bool:
    case = Case.from_dict(spec)
    lhat = case.graph.normalized_laplacian(sparse=False)
    eig = np.linalg.eigvals(lhat)
    eig = eig[np.abs(eig) > 1e-12]
    adm = admissible_c(case.model.A, case.design.BK, list(eig))
    return any(r.c_ok and r.theta_ok for r in theorem5_readings(case.design, eig, adm))


@st.composite
def _in_range_designs(draw: st.DrawFn) -> dict[str, Any]:
    """Designs whose c and theta meet Theorem 5's ranges (some reading) and Lemma 3's Schur condition."""
    graph = draw(strategies.digraphs(min_agents=2, max_agents=4))
    model = draw(strategies.agent_models(n=(1, 2), m=(1, 1), kind="marginal"))
    lhat = graph.normalized_laplacian(sparse=False)
    eig = np.linalg.eigvals(lhat)
    eig = eig[np.abs(eig) > 1e-12]
    lam_m = float(np.min(eig.real))
    spec = {"agents": {"A": model.A.tolist(), "B": model.B.tolist()},
            "graph": {"edges": graph.edges(), "agents": graph.n},
            "gain": {"Q": "identity", "R": "identity", "c": 1.0}}
    design = Case.from_dict(spec).design
    adm = [iv for iv in admissible_c(model.A, design.BK, list(eig)) if iv.high > 2 / lam_m]
    assume(adm)
    iv = draw(st.sampled_from(adm))
    low, high = max(iv.low, 2 / lam_m), min(iv.high, 4 / float(np.min(np.abs(eig))))
    assume(high > low)
    c = round(low + (high - low) * draw(st.sampled_from([0.25, 0.5, 0.75])), 6)
    theta = draw(st.sampled_from([0.05, 0.2, 0.4, 0.6]))
    tables = draw(strategies.attacks(graph.n, model.n, model.m, graph=graph, A=model.A, max_attacked=2, max_tables=1))
    out = {**spec, "gain": {**spec["gain"], "c": c}, "compensator": {"theta": theta}, "attack": tables}
    assume(every_listed_agent_compromised(out))  # Def. 2: draw attacks that inject something
    return out


def _paper(agent: int, signal: dict[str, Any]) -> dict[str, Any]:
    return {"agents": {"model": "oscillator"}, "graph": {"edges": FIVE_AGENT_EXAMPLE},
            "gain": {"Q": "identity", "R": "identity", "c": 1.0}, "compensator": {"theta": 0.3},
            "attack": [{"agent": agent, "channel": "actuator", **signal}]}


THEOREM_5 = Claim(
    id="theorem-5", where="Theorem 5 (eqs. d12-d12bb), Remark 7",
    statement="Let the control protocol be developed as (d9)-(d10). Then, the agent's consensus errors defined in "
              "(d12) are bounded, and the bound can be made arbitrarily small, despite the attack",
    hypotheses=(
        SINGLE_ATTACK,
        COMPROMISED,
        Hypothesis("K from (d7)-(d8) and a compensator", lambda s: "Q" in s["gain"] and "compensator" in s),
        PROTOCOL,
        Hypothesis("c and theta in Theorem 5's ranges (some reading)", _ranges_hold),
    ),
    check=check_theorem5,
    paper_instances=lambda: [
        Instance("paper: oscillators, u_2^a = sin(k) on agent 2, theta = 0.3 (theta and c not given)", _paper(2, {"signal": "sin"})),
        Instance("paper: oscillators, u_3^a = sin(k) on agent 3, theta = 0.3", _paper(3, {"signal": "sin"})),
        Instance("oscillators, constant actuator attack on agent 2 (root)", _paper(2, {"signal": "const"})),
    ],
    strategy=_in_range_designs,
    failure_kinds=("unbounded", "not-small"),
    not_reached="several [[attack]] tables at once (one table, on one or several agents, is searched)",
    method="Exact boundedness of x - xhat on the resilient loop with the attack generator in the state; the "
           "'arbitrarily small' part numerically: the loop's gain at the attack's frequencies over theta in "
           f"{list(THETA_GRID)}. The paper's own instances meet the ranges under no reading (c = 1 < 2 / lambda_m), "
           "so they are reported as vacuous: their behaviour is in the compensator check of certify.",
)

CLAIMS = (THEOREM_5,)
