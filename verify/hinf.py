"""The ``hinf`` check: l2 gains from an attack to the local error eps and to x - xhat.

For the standard protocol (3) the error ``e = x - xhat`` obeys ``e+ = A_c e + (I kron B) f``;
for the resilient protocol it is the loop on ``(x - xhat, d)``; both are built by
:mod:`verify.systems`. ``eps`` does not see the
consensus direction, and without a leader that direction carries A's eigenvalues, on the
unit circle for a marginally stable A; the exact similarity ``T = [1 | e_2 .. e_N]``
(``T^-1 Lhat T = [[0, l^T], [0, Ltilde]]``) splits the disagreement part off, and the
gain to eps is computed on it (exactly the same transfer function, now from a Schur
matrix). The gain to ``x - xhat`` uses the whole loop.

Every system is built exactly from ``A``, ``B``, ``K``, ``c``, ``theta`` as written and the
exact ``Lhat`` (the similarity too); the solver and the sweep see its rounded floats, and
the kernel checks each certificate of a system small enough for the bounded real lemma on
the exact system, so a ``proved`` gain is about the design as written.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from flint import fmpq_mat

from sim import Case

from .exact import to_float
from .hinf_norm import HinfResult, hinf_norm_brl, hinf_norm_sweep
from .systems import Loop, attack_inputs, case_loop, disagreement_loop, loop_laplacian
from .verdict import Status, Verdict, combine_statuses

#: Systems with more states than this get the frequency sweep only (no LMI certificate).
MAX_BRL_STATES = 40


@dataclass(frozen=True, eq=False)
class GainSystem:
    """One input-output pair as a state space ``(A, B, C)`` (no feedthrough).

    ``A``, ``B``, ``C`` are floats (the sweep's and the solver's data), the rounded entries of
    ``A_exact``, ``B_exact``, ``C_exact``: the same system built exactly from the design's
    values as written, which the kernel's checks are about; those are None for a system of
    more than :data:`MAX_BRL_STATES` states (then only the sweep runs).
    """

    name: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    A_exact: fmpq_mat | None = None
    B_exact: fmpq_mat | None = None
    C_exact: fmpq_mat | None = None


def _gain_system(name: str, A: fmpq_mat, B: fmpq_mat, C: fmpq_mat) -> GainSystem:
    exact = (A, B, C) if A.nrows() <= MAX_BRL_STATES else (None, None, None)
    return GainSystem(name, to_float(A), to_float(B), to_float(C), *exact)


def gain_systems(case: Case) -> list[GainSystem]:
    """The systems whose l2 gains the ``hinf`` check bounds, one pair per attack and output.

    Without ``[[attack]]`` tables, an actuator attack on every agent is taken. Every system is
    built exactly (:mod:`verify.systems`) from the design's values as written and the exact
    ``Lhat``: to ``x - xhat`` the case's loop (:func:`verify.systems.case_loop`), to ``eps``
    the same loop with a leader (the pinned ``Lhat`` is nonsingular), else its disagreement
    part (:func:`verify.systems.disagreement_loop`). Its floats are the rounded exact entries.
    """
    loop = case_loop(case)
    resilient = case.design.compensator is not None
    core: Loop = loop if case.leader is not None else disagreement_loop(case.design, loop_laplacian(case), resilient)
    systems = []
    for channel, agents in attack_inputs(case):
        label = f"{channel} attack on agent{'s' if len(agents) > 1 else ''} {', '.join(str(a + 1) for a in agents)}"
        systems.append(_gain_system(f"{label} -> x - xhat", loop.M, loop.attack_input(channel, agents), loop.C_state))
        systems.append(_gain_system(f"{label} -> eps", core.M, core.attack_input(channel, agents), core.C_eps))
    return systems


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
