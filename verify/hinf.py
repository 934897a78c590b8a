"""The ``hinf`` check: l2 gains from an attack to the local error eps and to x - xhat.

For the standard protocol (3) the error ``e = x - xhat`` obeys ``e+ = A_c e + (I kron B) f``;
for the resilient protocol it is the loop of :mod:`verify.loop`. ``eps`` does not see the
consensus direction, and without a leader that direction carries A's eigenvalues, on the
unit circle for a marginally stable A; the exact similarity ``T = [1 | e_2 .. e_N]``
(``T^-1 Lhat T = [[0, l^T], [0, Ltilde]]``) splits the disagreement part off, and the
gain to eps is computed on it (exactly the same transfer function, now from a Schur
matrix). The gain to ``x - xhat`` uses the whole loop.

Every system small enough for the bounded real lemma is built exactly from ``A``, ``B``,
``K``, ``c``, ``theta`` as written and the exact ``Lhat`` (the similarity too); the solver
and the sweep see its rounded floats, and the kernel checks each certificate on the exact
system, so a ``proved`` gain is about the design as written.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from flint import fmpq_mat

from sim import Case

from .kernel import to_fmpq_mat
from .lmi import HinfResult, hinf_norm_brl, hinf_norm_sweep
from .loop import (
    eye_like,
    exact_loop_laplacian,
    exact_loop_values,
    fraction_array,
    loop_laplacian,
    zeros_like,
)
from .verdict import Status, Verdict, combine_statuses

#: Systems with more states than this get the frequency sweep only (no LMI certificate).
MAX_BRL_STATES = 40


@dataclass(frozen=True, eq=False)
class GainSystem:
    """One input-output pair as a state space ``(A, B, C)`` (no feedthrough).

    ``A``, ``B``, ``C`` are floats (the sweep's and the solver's data); ``A_exact``,
    ``B_exact``, ``C_exact`` the same system built exactly from the design's values as
    written, which the kernel's checks are about, or None for a system of more than
    :data:`MAX_BRL_STATES` states (then only the sweep runs).
    """

    name: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    A_exact: fmpq_mat | None = None
    B_exact: fmpq_mat | None = None
    C_exact: fmpq_mat | None = None


def _deflation(lhat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(T^-1, Ltilde)`` with ``T = [1 | e_2 .. e_N]`` (exact for an object array)."""
    N = lhat.shape[0]
    Tinv = eye_like(N, lhat)
    Tinv[1:, 0] = -1
    T = eye_like(N, lhat)
    T[:, 0] = 1
    return Tinv, (Tinv @ lhat @ T)[1:, 1:]


def _assemble(case: Case, A: np.ndarray, B: np.ndarray, K: np.ndarray, c: Any, theta: Any,
              lhat: np.ndarray) -> list[tuple[str, np.ndarray, np.ndarray, np.ndarray]]:
    """``(name, A, B, C)`` of every gain system, from float arrays or exactly from object
    arrays of Fraction (``theta`` None for the standard protocol)."""
    n, m = A.shape[0], B.shape[1]
    N = lhat.shape[0]
    BK = B @ K
    attacks = [(a.channel, a.agents) for a in case.attacks] or [("actuator", tuple(range(N)))]
    pinned = case.leader is not None
    Tinv, ltilde = _deflation(lhat)
    # eps: whole system with a leader (pinned Lhat is nonsingular), disagreement part without
    lh, rows = (lhat, eye_like(N, lhat)) if pinned else (ltilde, Tinv[1:, :])
    Nr = lh.shape[0]
    Ac = np.kron(eye_like(N, A), A) - c * np.kron(lhat, BK)
    core = np.kron(eye_like(Nr, A), A) - c * np.kron(lh, BK)
    out = -np.kron(lhat if pinned else lhat[:, 1:], eye_like(n, A))
    systems = []
    for channel, agents in attacks:
        dim = m if channel == "actuator" else n
        label = f"{channel} attack on agent{'s' if len(agents) > 1 else ''} {', '.join(str(a + 1) for a in agents)}"
        cols = [a * dim + j for a in agents for j in range(dim)]
        if channel == "actuator":
            full_in, d_full = np.kron(eye_like(N, A), B), zeros_like(N * m, N * m, A)
            core_in, d_core = np.kron(rows, B), zeros_like(Nr * m, N * m, A)
        else:
            full_in = -c * np.kron(lhat, BK)
            core_in = -c * np.kron(rows @ lhat, BK)
            if theta is not None:
                d_full, d_core = theta * c * np.kron(lhat, K), theta * c * np.kron(rows @ lhat, K)
        if theta is None:
            systems.append((f"{label} -> x - xhat", Ac, full_in[:, cols], eye_like(N * n, A)))
            systems.append((f"{label} -> eps", core, core_in[:, cols], out))
            continue
        full = np.block([[Ac, -np.kron(eye_like(N, A), B)], [theta * c * np.kron(lhat, K), theta * eye_like(N * m, A)]])
        C_err = np.hstack([eye_like(N * n, A), zeros_like(N * n, N * m, A)])
        systems.append((f"{label} -> x - xhat", full, np.vstack([full_in, d_full])[:, cols], C_err))
        Ms = np.block([[core, -np.kron(eye_like(Nr, A), B)], [theta * c * np.kron(lh, K), theta * eye_like(Nr * m, A)]])
        Cs = np.hstack([out, zeros_like(N * n, Nr * m, A)])
        systems.append((f"{label} -> eps", Ms, np.vstack([core_in, d_core])[:, cols], Cs))
    return systems


def gain_systems(case: Case) -> list[GainSystem]:
    """The systems whose l2 gains the ``hinf`` check bounds, one pair per attack and output.

    Without ``[[attack]]`` tables, an actuator attack on every agent is taken. When some
    system has at most :data:`MAX_BRL_STATES` states, all are built exactly from the
    design's values as written (:func:`verify.loop.exact_loop_values`) and the exact
    ``Lhat``, and their floats are the rounded exact entries; otherwise in floats only.
    """
    design = case.design
    n, m, N = design.model.n, design.model.m, case.graph.n
    per_agent = n + m if design.compensator is not None else n
    if (N - 1 if case.leader is None else N) * per_agent <= MAX_BRL_STATES:
        A, B, K, c, theta = exact_loop_values(design)
        built = _assemble(case, A, B, K, c, theta, fraction_array(exact_loop_laplacian(case), "lhat"))
        return [
            GainSystem(name, *(X.astype(float) for X in (Ms, Es, Cs)),
                       *((to_fmpq_mat(Ms, "A"), to_fmpq_mat(Es, "B"), to_fmpq_mat(Cs, "C"))
                         if Ms.shape[0] <= MAX_BRL_STATES else (None, None, None)))
            for name, Ms, Es, Cs in built
        ]
    theta = None if design.compensator is None else design.compensator.theta
    built = _assemble(case, design.model.A, design.model.B, design.K, design.c, theta, loop_laplacian(case))
    return [GainSystem(name, Ms, Es, Cs) for name, Ms, Es, Cs in built]


def _evaluate(sys: GainSystem) -> tuple[Status, dict]:
    D = np.zeros((sys.C.shape[0], sys.B.shape[1]))
    if sys.A_exact is None:
        sweep = hinf_norm_sweep(sys.A, sys.B, sys.C, D)
        return Status.INCONCLUSIVE, {
            "system": sys.name, "states": sys.A.shape[0], "gamma_sweep_lower": sweep.gamma_lower,
            "peak_frequency": sweep.peak_frequency, "method": f"sweep only (more than {MAX_BRL_STATES} states)",
        }
    res: HinfResult = hinf_norm_brl(sys.A, sys.B, sys.C, D, exact=(sys.A_exact, sys.B_exact, sys.C_exact, D))
    return res.status, {
        "system": sys.name,
        "states": sys.A.shape[0],
        "status": res.status.value,
        "gamma_upper": res.gamma_upper,
        "gamma_sweep_lower": res.gamma_sweep_lower,
        "peak_frequency": res.peak_frequency,
        "relative_gap": res.relative_gap,
        "loop_radius_upper": res.schur.radius_upper,
        "method": res.method,
        "detail": res.detail,
    }


def hinf_verdict(case: Case) -> Verdict:
    """``proved`` when every gain has a kernel-checked bounded-real-lemma bound, else
    ``inconclusive`` (a loop with unit-circle eigenvalues has no finite certified gain)."""
    results = [_evaluate(s) for s in gain_systems(case)]
    status = combine_statuses([s for s, _ in results], single_instance=True)
    gains = [r for _, r in results]
    proved = [g for g in gains if g.get("status") == "proved"]
    if status is Status.PROVED:
        summary = "Certified l2 gains: " + "; ".join(f"{g['system']} <= {g['gamma_upper']:.4g}" for g in gains) + "."
    else:
        summary = (
            f"{len(proved)} of {len(gains)} l2 gains certified; the others have no certificate "
            "(a loop that is not certified Schur, e.g. with unit-circle eigenvalues, has no finite certified gain)."
        )
    return Verdict(status, "hinf", "check", summary, {"gains": gains}, cases=len(gains),
                   tolerance={"brl": "kernel re-check of the bounded real lemma with inflated gamma"})
