"""The figures of this paper's counterexamples (:attr:`theorems.claim.Claim.figure`): what each claim is about.

Each function takes a claim's typed instance (its counterexample as the claim types it) and
returns plot data (:mod:`theorems.plots`), which the report draws. Simulated runs use the
reference simulator (:func:`sim.simulate`, the protocol the case states); matrix
quantities are floats of the case's values. A figure shows; the verdicts are decided elsewhere.
"""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction
from typing import Any

import numpy as np

from sim import Case, Digraph, Trajectory, simulate
from theorems.instances import CaseInstance
from theorems.plots import Figure, Panel, Reference, Scale, series
from verify.exact import to_float
from verify.systems import resilient_loop

#: Steps of a simulated figure (the report's generic counterexample figure runs as many).
STEPS = 120


def run(spec: dict[str, Any], record: tuple[str, ...], steps: int = STEPS) -> Trajectory:
    """The case simulated for ``steps`` steps (seed 0) recording ``record``."""
    return simulate(Case.from_dict({**spec, "run": {**spec.get("run", {}), "steps": steps, "seed": 0,
                                                    "record": list(record)}}))


def _agent(i: int, compromised: tuple[int, ...] = ()) -> str:
    return f"agent {i + 1}" + (" (compromised)" if i in compromised else "")


def _norms(values: np.ndarray) -> np.ndarray:
    """``||v_i(k)||`` per recorded step and agent of a ``[step, agent, component]`` array."""
    return np.linalg.norm(values, axis=2)


def estimation_error(inst: CaseInstance, evidence: dict[str, Any]) -> Figure:
    """Theorem 5: ``||x_i(k) - xhat_i(k)||`` under the resilient protocol at the case's theta and, when the
    check found one, at its witness theta (also in Theorem 5's range) where the error grows."""
    spec = inst.spec
    thetas = [Fraction(str(spec["compensator"]["theta"]))]
    witness = evidence.get("bounded_for_every_theta", {}).get("witness")
    if witness is not None and Fraction(witness) not in thetas:
        thetas.append(Fraction(witness))
    panels = []
    for theta in thetas:
        value = Decimal(theta.numerator) / Decimal(theta.denominator)
        traj = run({**spec, "compensator": {**spec["compensator"], "theta": value}}, ("x", "xhat"))
        error = _norms(traj.x - traj.xhat)
        panels.append(Panel(f"the compensator's estimation error at theta = {theta}"
                            + (" (the case)" if theta == thetas[0] else " (the check's witness, in Theorem 5's range)"),
                            tuple(series(_agent(i, inst.compromised), error[:, i], traj.k) for i in range(error.shape[1])),
                            Scale.LOG, y_label="\u2016x\u1d62 \u2212 x\u0302\u1d62\u2016"))
    return Figure("theorem-5: x - xhat under the resilient protocol (d9)-(d11a)", tuple(panels))


def attack_free_beside_attacked(inst: CaseInstance) -> Figure:
    """Theorem 2.2: the attack-free run beside the attacked one (first state component), and each agent's
    deviation ``||x_i - x_i^free||`` from the attack-free run (the desired consensus behaviour)."""
    free, attacked = run(inst.without_attacks().spec, ("x",)), run(inst.spec, ("x",))
    hit = inst.compromised
    n_agents = attacked.x.shape[1]
    deviation = _norms(attacked.x - free.x)

    def states(traj: Trajectory) -> tuple[Any, ...]:
        return tuple(series(_agent(i, hit), traj.x[:, i, 0], traj.k) for i in range(n_agents))

    return Figure("theorem-2.2: the attack-free run beside the attacked one", (
        Panel("attack-free run: x_i[1](k)", states(free), y_label="x[1]"),
        Panel("attacked run: x_i[1](k)", states(attacked), y_label="x[1]"),
        Panel("deviation from the attack-free run (zero: the agent never deviates)",
              tuple(series(_agent(i, hit), deviation[:, i], attacked.k) for i in range(n_agents)), Scale.LOG,
              y_label="\u2016x\u1d62 \u2212 x\u1d62\u1da0\u02b3\u1d49\u1d49\u2016"),
    ))


def _normalized_laplacian(graph: Digraph) -> np.ndarray:
    return np.asarray(graph.normalized_laplacian(sparse=False), dtype=float)


def _closed_loop(inst: CaseInstance) -> np.ndarray:
    """``A_c = I kron A - c Lhat kron BK`` in floats."""
    design = inst.case.design
    A, BK = design.model.A, design.model.B @ design.K
    return np.kron(np.eye(design.graph.n), A) - design.c * np.kron(_normalized_laplacian(design.graph), BK)


def binomial_gap(inst: CaseInstance, powers: int = 12) -> Figure:
    """Eq. (16): ``||A_c^k - (I kron A)^k (I - c Lhat kron A^-1 BK)^k||`` against k (zero only while the
    factors' failure to commute does not show, k <= 1)."""
    design = inst.case.design
    A, BK = design.model.A, design.model.B @ design.K
    N = design.graph.n
    X = np.kron(np.eye(N), A)
    Y = np.eye(X.shape[0]) - design.c * np.kron(_normalized_laplacian(design.graph), np.linalg.solve(A, BK))
    Ac = _closed_loop(inst)
    ks = range(powers + 1)
    gap = [np.linalg.norm(np.linalg.matrix_power(Ac, k) - np.linalg.matrix_power(X, k) @ np.linalg.matrix_power(Y, k))
           for k in ks]
    return Figure("step-binomial: eq. (16) against the true power of A_c", (
        Panel("\u2016A_c^k \u2212 (I\u2297A)^k (I \u2212 c L\u0302\u2297A\u207b\u00b9BK)^k\u2016 (Frobenius)",
              (series("the gap of eq. (16)", gap, ks),), Scale.LOG, x_label="power k", y_label="gap"),))


def sum_against_bound(inst: CaseInstance) -> Figure:
    """The step between (15a) and (15b): ``||sum_p A_c^(k-p-1) f(p)||`` against ``||f(k)|| / |lambda_min(A_c)|``
    for k up to the case's ``run.steps``."""
    case, loop = inst.case, inst.loop
    M = to_float(loop.M)
    atk = case.attacks[0]
    k_max = case.run.steps
    values = atk.signal.values(k_max, rows=len(atk.agents))
    inputs = [to_float(loop.attack_input("actuator", [a])) for a in atk.agents]
    f = [sum((E @ np.atleast_1d(values[p][r] if values[p].ndim == 2 else values[p]) for r, E in enumerate(inputs)),
             np.zeros(M.shape[0])) for p in range(k_max + 1)]
    lam = float(np.min(np.abs(np.linalg.eigvals(M))))
    total, lhs = np.zeros(M.shape[0]), [0.0]
    for p in range(k_max):
        total = M @ total + f[p]
        lhs.append(float(np.linalg.norm(total)))
    rhs = [float(np.linalg.norm(f[k])) / lam for k in range(k_max + 1)]
    ks = range(k_max + 1)
    return Figure("step-sum-bound: the sum against the bound of (15b)", (
        Panel("both sides against k", (series("\u2016\u03a3_p A_c^(k\u2212p\u22121) f(p)\u2016", lhs, ks),
                                       series("\u2016f(k)\u2016 / |\u03bb_min(A_c)|", rhs, ks)),
              x_label="k", y_label="norm"),))


def riccati_residuals(inst: CaseInstance, iterations: int = 40) -> Figure:
    """(d8): along the Riccati iteration ``P_(j+1) = A^T P_j A - A^T P_j B (R1 + B^T P_j B)^-1 B^T P_j A + Q1``
    (which converges to the P1 of (d7)), the residual of the printed (d8) (``= Q1``) and of the standard
    form (``= -Q1``); the printed one tends to ``||2 Q1||``."""
    design = inst.case.design
    A, B, Q, R = design.model.A, design.model.B, design.dare.Q, design.dare.R
    P = Q.copy()
    printed, standard = [], []
    for _ in range(iterations + 1):
        lhs = A.T @ P @ A - P - A.T @ P @ B @ np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
        printed.append(float(np.linalg.norm(lhs - Q)))
        standard.append(float(np.linalg.norm(lhs + Q)))
        P = A.T @ P @ A - A.T @ P @ B @ np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A) + Q
    js = range(iterations + 1)
    return Figure("step-eq-d8: the printed Riccati equation against the standard one", (
        Panel("residuals along the Riccati iteration toward the P1 of (d7) (Frobenius)",
              (series("(d8) as printed, = Q1", printed, js), series("standard form, = \u2212Q1", standard, js)), Scale.LOG,
              Reference("\u20162 Q1\u2016", float(np.linalg.norm(2 * Q))), x_label="iteration j", y_label="residual"),))


def symmetric_part_spectrum(title: str, matrix: np.ndarray, what: str) -> Figure:
    """The eigenvalues of a matrix's symmetric part (its quadratic form's range), against 0."""
    eigenvalues = np.linalg.eigvalsh((matrix + matrix.T) / 2)
    return Figure(title, (Panel(f"eigenvalues of the symmetric part of {what}",
                                (series("eigenvalue", eigenvalues, range(1, eigenvalues.size + 1), points=True),),
                                reference=Reference("0", 0.0), x_label="index (ascending)", y_label="eigenvalue"),))


def lemma_2_spectrum(graph: Digraph) -> Figure:
    """Lemma 2: the quadratic form of ``Lhat^T Lhat - 2 Lhat`` (a positive eigenvalue: not negative semidefinite)."""
    L = _normalized_laplacian(graph)
    return symmetric_part_spectrum("lemma-2: x\u1d40 (L\u0302\u1d40L\u0302 \u2212 2L\u0302) x on this digraph",
                                   L.T @ L - 2 * L, "L\u0302\u1d40L\u0302 \u2212 2L\u0302 (\u2264 0 needs every one \u2264 0)")


def q2_spectrum(graph: Digraph) -> Figure:
    """Q2 = c R2 Lhat with c = 1, R2 = I: the eigenvalues of its symmetric part (not all > 0), and ``Q2 1`` per agent,
    zero (``Lhat 1 = 0``, for every R2), so never positive definite."""
    L = _normalized_laplacian(graph)
    spectrum = symmetric_part_spectrum("step-q2-positive: Q2 = c R2 L\u0302 with c = 1, R2 = I", L,
                                       "Q2 (> 0 needs every one > 0)")
    rows = Panel("(Q2 1)_i = c (R2 L\u0302 1)_i: zero for every R2, so 1\u1d40 Q2 1 = 0",
                 (series("(Q2 1)_i", L @ np.ones(graph.n), range(1, graph.n + 1), points=True),),
                 reference=Reference("0", 0.0), x_label="agent i", y_label="(Q2 1)_i")
    return Figure(spectrum.title, (*spectrum.panels, rows))


def lyapunov_along_the_loop(inst: CaseInstance, steps: int = 60) -> Figure:
    """(d16): ``V(k) = z^T W z``, ``W = diag(Q2 kron P1, theta^-2 I kron Rbar1)`` with ``R2 = I``, along the
    attack-free resilient loop ``z+ = M z`` on ``z = (x - xhat, d)``: from ``x - xhat = 1 kron e_1, d = 0``
    (where V is 0, though z is not) and from a fixed generic start (seed 0)."""
    design = inst.case.design
    M = to_float(resilient_loop(design, inst.laplacian).M)
    N, n = design.graph.n, design.model.n
    L = to_float(inst.laplacian)
    P, B = design.dare.P, design.model.B
    rbar = design.dare.R + B.T @ P @ B
    theta = float(design.compensator.theta)
    q2 = design.c * (L + L.T) / 2
    m = rbar.shape[0]
    W = np.block([[np.kron(q2, P), np.zeros((N * n, N * m))], [np.zeros((N * m, N * n)), np.kron(np.eye(N), rbar) / theta**2]])
    ones = np.concatenate([np.kron(np.ones(N), np.eye(n)[0]), np.zeros(M.shape[0] - N * n)])

    def along(z: np.ndarray) -> tuple[list[float], list[float]]:
        values, sizes = [], []
        for _ in range(steps + 1):
            values.append(float(z @ W @ z))
            sizes.append(float(z @ z))
            z = M @ z
        return values, sizes

    zero_v, zero_size = along(ones)
    generic_v, _ = along(np.random.default_rng(0).standard_normal(M.shape[0]))
    return Figure("step-lyapunov-d16: V of (d16) along the attack-free resilient loop, R2 = I", (
        Panel("from x - xhat = 1 kron e_1, d = 0: V stays 0 while the state does not (V is not positive definite)",
              (series("V(k)", zero_v), series("\u2016z(k)\u2016\u00b2", zero_size)), reference=Reference("0", 0.0),
              y_label="value"),
        Panel("from a generic start (seed 0): where V(k) rises, Delta V > 0", (series("V(k)", generic_v),), Scale.LOG,
              y_label="V(k)"),
    ))
