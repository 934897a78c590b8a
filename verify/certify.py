"""``certify``: every check of a design, as Verdicts with fixed ids.

``dare`` (when Q/R are given), ``consensus``, ``sync-region``, ``compensator`` and
``theorem-5-conditions`` (when ``[compensator]`` is given), ``hinf``. A design with a
leader is checked on the augmented graph (leader and followers), whose nonzero
eigenvalues are those of the followers' pinned Laplacian.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from flint import fmpq_mat

from sim import Case, Design, augmented_graph

from .consensus import check_modes, consensus_verdict_from
from .dare import dare_verdict, design_riccati
from .hinf import hinf_verdict
from .kernel import SCHUR_MARGIN, schur_certificate
from .loop import MAX_EXACT_LOOP_STATES, circle_roots, dc_gain, describe_root, loop_states
from .region import admissible_c, sync_region_verdict
from .spectrum import laplacian_modes, nonzero_eigenvalues
from .systems import Loop, attack_inputs, loop_laplacian, resilient_loop
from .theorem5 import theorem5_verdict
from .verdict import Status, Verdict

#: Most agents (leader included) for the checks whose cost grows as a dense N x N problem
#: (``hinf``: a frequency sweep or LMI over the whole loop; ``theorem-5-conditions``: the
#: dense eigenvalues of ``Lhat``); past it they end ``inconclusive`` at once, while ``dare``,
#: ``consensus``, ``sync-region`` and ``compensator`` (which has its own limit) still run.
MAX_DENSE_CHECK_AGENTS = 100
#: Most agents for the spectrum enclosure that ``consensus`` and ``sync-region`` need
#: (a few seconds at 10,000 agents, 10 to 30 s at 100,000 on two cores for the named
#: families, linear in the edges but for the arcs of a cycle); past it they end ``inconclusive``.
MAX_SPECTRUM_AGENTS = 100_000

#: Largest magnitude of an entry of ``B``, ``K``, ``Q1``, ``R1``, ``P1`` for the float bounds of
#: ``theorem-5-conditions`` (products of up to five of them, e.g. ``K^T B^T P1 B K``, must stay
#: finite in floats); past it the check ends ``inconclusive`` at once, naming the entry.
MAX_FLOAT_MAGNITUDE = 1e50

CHECK_IDS = ("dare", "consensus", "sync-region", "compensator", "theorem-5-conditions", "hinf")


def _excitation(loop: Loop, E: fmpq_mat | None) -> bool:
    """Whether the loop's unit-circle (or outside) modes show in ``x - xhat`` from every
    initial state (``E`` None) or from the attack input ``E`` (decided exactly)."""
    return bool(circle_roots(loop.M, start=E, C=loop.C_state))


def compensator_verdict(case: Case) -> Verdict:
    """The ``compensator`` check: the resilient loop on ``(x - xhat, d)`` is Schur.

    The loop matrix is built exactly from ``A``, ``B``, ``K``, ``c``, ``theta`` as the
    user wrote them and the exact ``Lhat`` (:func:`verify.systems.resilient_loop`),
    and the kernel decides on it; where its balls straddle the unit circle, the roots of
    the loop's exact minimal polynomial decide (:func:`verify.loop.circle_roots`). The DC
    gains in the evidence are decided exactly (:func:`verify.loop.dc_gain`).

    ``proved``: certified Schur, so ``x - xhat -> 0`` without attack and stays bounded
    under every bounded attack; ``refuted``: some eigenvalue rigorously outside the unit
    circle, or exactly on it (e.g. A's eigenvalue 1 on an agent without in-neighbours, whose
    compensator never acts), the root named as the witness, with whether the initial states
    and each attack excite it in ``x - xhat``; ``inconclusive``: a radius within the
    margin of 1 and no root on or outside the circle (every root inside, closer to it than
    the margin), or a loop of more than :data:`verify.loop.MAX_EXACT_LOOP_STATES` states,
    too large for the exact check.
    """
    design = case.design
    if design.compensator is None:
        raise ValueError("case.design has no [compensator]; expected one for the compensator check")
    states = loop_states(design, case.graph.n)
    evidence: dict[str, Any] = {"theta": design.compensator.theta, "states": states,
                                "exactness": "A, B, K, c, theta as written (a DARE gain K as its floats' "
                                             "binary values); Lhat exact from the edge weights"}
    tolerance = {"schur_margin": SCHUR_MARGIN, "max_exact_states": MAX_EXACT_LOOP_STATES}
    if states > MAX_EXACT_LOOP_STATES:
        return Verdict(Status.INCONCLUSIVE, "compensator", "check",
                       f"The resilient loop has {states} states, too large for the exact check "
                       f"(at most {MAX_EXACT_LOOP_STATES}): its stability is not decided.",
                       evidence, cases=0, tolerance=tolerance)
    loop = resilient_loop(design, loop_laplacian(case))
    schur = schur_certificate(loop.M, name="M")
    witnesses = () if schur.certified or schur.refuted else circle_roots(loop.M)
    gains = []
    for channel, agents in attack_inputs(case):
        E = loop.attack_input(channel, agents)
        gain = {"attack": f"{channel} on {', '.join(str(a + 1) for a in agents)}",
                "dc_gain_to_x_minus_xhat": dc_gain(loop.M, E, loop.C_state).to_json(),
                "dc_gain_to_eps": dc_gain(loop.M, E, loop.C_eps).to_json()}
        if witnesses:
            gain["excites_unit_circle_mode"] = _excitation(loop, E)
        gains.append(gain)
    evidence.update(loop=schur.to_dict(), gains=gains)
    if schur.certified:
        status = Status.PROVED
        summary = (f"The resilient loop (x - xhat, d) is Schur (spectral radius <= {schur.radius_upper:.6g}): "
                   "x - xhat stays bounded under every bounded attack and tends to 0 without one.")
    elif schur.refuted:
        status = Status.REFUTED
        summary = f"The resilient loop is unstable: spectral radius >= {schur.radius_lower:.6g}."
    elif witnesses:
        status = Status.REFUTED
        seen = _excitation(loop, None)
        evidence.update(witness_roots=[{"re": r.value.real, "im": r.value.imag, "location": str(r.location),
                                        "multiplicity": r.multiplicity} for r in witnesses],
                        initial_state_excites_x_minus_xhat=seen,
                        witness_method="roots of the loop's exact minimal polynomial, located exactly")
        excited = [g["attack"] for g in gains if g["excites_unit_circle_mode"]]
        summary = (f"The resilient loop is not Schur: its exact minimal polynomial has the root "
                   f"{describe_root(witnesses[0])}; x - xhat "
                   + ("does not tend to 0 from some initial state" if seen else "never shows it (unobservable there)")
                   + (f", and the attack ({'; '.join(excited)}) excites it." if excited
                      else ", and no attack of the case excites it." if gains else "."))
    else:
        status = Status.INCONCLUSIVE
        summary = (f"The resilient loop has spectral radius in [{schur.radius_lower:.6g}, {schur.radius_upper:.6g}], "
                   "inside the unit circle but within the margin: boundedness under attack is not certified.")
    return Verdict(status, "compensator", "check", summary, evidence, cases=1, tolerance=tolerance)


def float_range_problem(design: Design) -> str | None:
    """The first entry of ``B``, ``K``, ``Q1``, ``R1`` or scipy's ``P1`` (floats) whose magnitude
    exceeds :data:`MAX_FLOAT_MAGNITUDE`, in words, or None when all are within it."""
    dare = design.dare
    named = [("agents.B", design.model.B), ("gain.K (from the DARE)", design.K)]
    if dare is not None:
        named += [("gain.Q", dare.Q), ("gain.R", dare.R), ("P1 (scipy)", dare.P)]
    for field, X in named:
        big = np.argwhere(~(np.abs(np.asarray(X, dtype=float)) <= MAX_FLOAT_MAGNITUDE))
        if big.size:
            i, j = big[0]
            return (f"{field}[{i + 1}][{j + 1}] is {float(X[i, j]):.3g}; expected a magnitude at most "
                    f"{MAX_FLOAT_MAGNITUDE:g}, where the float bounds of this check stay finite")
    return None


def too_large(check: str, agents: int, limit: str = "MAX_DENSE_CHECK_AGENTS") -> Verdict:
    """The ``inconclusive`` verdict of a check skipped past its agent limit (a constant of this module)."""
    value = globals()[limit]
    return Verdict(Status.INCONCLUSIVE, check, "check",
                   f"too large for this check ({agents} agents; limit {limit} = {value}): not decided.",
                   {"agents": agents}, cases=0, tolerance={limit.lower(): value})


def certify(case: Case) -> list[Verdict]:
    """Run every check that applies to the case's design.

    On a network of more than :data:`MAX_DENSE_CHECK_AGENTS` agents the checks that do
    not scale (``hinf``, ``theorem-5-conditions``) are ``inconclusive`` without running;
    past :data:`MAX_SPECTRUM_AGENTS`, so are ``consensus`` and ``sync-region``.
    """
    design = case.design
    graph = augmented_graph(case.graph, case.leader) if case.leader is not None else case.graph
    design = dataclasses.replace(design, graph=graph)
    verdicts = []
    sol = None
    if design.dare is not None:
        sol = design_riccati(design)
        verdicts.append(dare_verdict(sol))
    if graph.n > MAX_SPECTRUM_AGENTS:
        verdicts += [too_large(c, graph.n, "MAX_SPECTRUM_AGENTS") for c in ("consensus", "sync-region")]
    else:
        spectrum, checks = check_modes(design, laplacian_modes(graph))
        verdicts.append(consensus_verdict_from(design, spectrum, checks, leader=case.leader is not None))
        verdicts.append(sync_region_verdict(design, spectrum, sol))
    if design.compensator is not None:
        verdicts.append(compensator_verdict(case))
        if design.dare is not None and graph.n > MAX_DENSE_CHECK_AGENTS:
            verdicts.append(too_large("theorem-5-conditions", graph.n))
        elif design.dare is not None and (problem := float_range_problem(design)) is not None:
            verdicts.append(Verdict(Status.INCONCLUSIVE, "theorem-5-conditions", "check",
                                    f"not decided: {problem}.", {"float_range": problem}, cases=0,
                                    tolerance={"max_float_magnitude": MAX_FLOAT_MAGNITUDE}))
        elif design.dare is not None:
            eig = nonzero_eigenvalues(graph)  # of the pinned Laplacian, with a leader
            verdicts.append(theorem5_verdict(design, eig, admissible_c(design.model.A, design.BK, list(eig)),
                                             loop_laplacian(case)))
        else:
            verdicts.append(Verdict(Status.VACUOUS, "theorem-5-conditions", "check",
                                    "Theorem 5 assumes K from (d7)-(d8); this design gives K directly, so its ranges say nothing here.",
                                    {}, cases=0))
    verdicts.append(hinf_verdict(case) if graph.n <= MAX_DENSE_CHECK_AGENTS else too_large("hinf", graph.n))
    return verdicts
