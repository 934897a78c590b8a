"""``certify``: every paper-free check of a design, as Verdicts with fixed ids, and a paper's own.

``dare`` (when Q/R are given), ``consensus``, ``sync-region``, ``compensator`` (when
``[compensator]`` is given), then the checks a paper adds (its ``design_checks`` hook,
:attr:`theorems.registry.Paper.design_checks`, given a :class:`CheckedDesign`), then ``hinf``.
A design with a leader is checked on the augmented graph (leader and followers), whose
nonzero eigenvalues are those of the followers' pinned Laplacian. ``compensator`` decides
a loop of up to :data:`verify.loop.MAX_EXACT_LOOP_STATES` states whole and exactly, a larger
one per Laplacian mode (:func:`compensator_mode_verdict`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq_mat

from sim import Case, CaseError, Design

from .consensus import check_modes, check_pencil, consensus_verdict_from, describe_mode, mode_evidence
from .dare import dare_verdict, design_riccati
from .hinf import hinf_verdict
from .kernel import SCHUR_MARGIN, schur_certificate
from .loop import MAX_EXACT_LOOP_STATES, circle_roots, dc_gain, describe_root, loop_states
from .region import sync_region_verdict
from .spectrum import LaplacianModes, Mode, laplacian_modes
from .systems import Loop, attack_inputs, case_graph, loop_laplacian, resilient_loop, resilient_pencil
from .verdict import Status, Verdict

#: Most agents for the spectrum enclosure that ``consensus`` and ``sync-region`` need
#: (a few seconds at 10,000 agents, 10 to 30 s at 100,000 on two cores for the named
#: families, linear in the edges but for the arcs of a cycle), and that the per-mode
#: ``compensator`` check (and a paper's design checks) read past their dense limits; past
#: it they end ``inconclusive``.
MAX_SPECTRUM_AGENTS = 100_000

#: The paper-free checks, in the order of ``certify``'s output; a paper's design checks
#: come between ``compensator`` and ``hinf``.
CHECK_IDS = ("dare", "consensus", "sync-region", "compensator", "hinf")


@dataclass(frozen=True)
class CheckedDesign:
    """What :func:`certify` gives a paper's design checks (:data:`DesignChecks`) to read.

    Attributes
    ----------
    case : Case
        The case as loaded.
    design : Design
        Its design on the graph the checks run on (:func:`case_graph`: with a leader, the
        augmented graph).
    spectrum : LaplacianModes or None
        :func:`verify.spectrum.laplacian_modes` of that graph, which ``consensus`` and
        ``sync-region`` read; None past :data:`MAX_SPECTRUM_AGENTS` agents.
    """

    case: Case
    design: Design
    spectrum: LaplacianModes | None


#: A paper's design checks: the Verdicts it adds to ``certify`` for a design (none where they do not apply).
DesignChecks = Callable[[CheckedDesign], Sequence[Verdict]]


def _excitation(loop: Loop, E: fmpq_mat | None) -> bool:
    """Whether the loop's unit-circle (or outside) modes show in ``x - xhat`` from every
    initial state (``E`` None) or from the attack input ``E`` (decided exactly)."""
    return bool(circle_roots(loop.M, start=E, C=loop.C_state))


def loop_modes(case: Case, spectrum: LaplacianModes) -> tuple[Mode, ...]:
    """Boxes holding every eigenvalue of the loop's Laplacian (:func:`verify.systems.loop_laplacian`),
    with multiplicity.

    ``spectrum`` (:func:`verify.spectrum.laplacian_modes` of :func:`case_graph`) encloses
    every eigenvalue but one zero: with a leader, that zero is the leader's own and the
    boxes are the pinned Laplacian's whole spectrum; without one, the exact mode
    ``lambda = 0`` of the root component is added first.
    """
    if case.leader is not None:
        return spectrum.modes
    _, labels = case.graph.components
    root = tuple(int(a) for a in np.flatnonzero(labels == case.graph.source_components[0]))
    zero = Mode(Fraction(0), Fraction(0), Fraction(0), Fraction(0), 1, Fraction(0), root)
    return (zero, *spectrum.modes)


def compensator_mode_verdict(case: Case, spectrum: LaplacianModes | None = None) -> Verdict:
    """The ``compensator`` check decided per Laplacian mode, at any network size.

    The loop matrix is ``I kron M0 + Lhat kron M1`` (:func:`verify.systems.resilient_pencil`),
    so its spectrum is the union of the spectra of the blocks
    ``R(lambda) = [[A - c lambda B K, -B], [theta c lambda K, theta I]]`` over the
    eigenvalues ``lambda`` of the loop's ``Lhat`` (:mod:`verify.modes`), enclosed by
    :func:`loop_modes`. Each box of eigenvalues is decided by
    :func:`verify.consensus.check_pencil` on the exact ``A``, ``B``, ``K``, ``c``,
    ``theta``, exact modes first: ``proved`` when every box is certified Schur, ``refuted``
    at the first box rigorously not Schur (or an exact mode with a root exactly on the unit
    circle), named as the witness, the boxes after it left unchecked; ``inconclusive``
    otherwise, with the first undecided box. The DC gains
    and the excitation of a unit-circle mode need the whole loop and are not computed.

    Parameters
    ----------
    case : Case
        A case whose design has a ``[compensator]``.
    spectrum : LaplacianModes, optional
        :func:`verify.spectrum.laplacian_modes` of :func:`case_graph` when already computed.

    Raises
    ------
    ValueError
        If the design has no compensator.
    """
    design = case.design
    if design.compensator is None:
        raise ValueError("case.design has no [compensator]; expected one for the compensator check")
    leader = case.leader is not None
    evidence: dict[str, Any] = {
        "theta": design.compensator.theta, "states": loop_states(design, case.graph.n),
        "method": "per Laplacian mode: the loop's spectrum is the union of the spectra of "
                  "R(lambda) = [[A - c lambda BK, -B], [theta c lambda K, theta I]] over the eigenvalues of Lhat",
        "exactness": "A, B, K, c, theta as written (a DARE gain K as its floats' binary values); "
                     "the eigenvalues of Lhat in rigorous boxes from the exact edge weights",
        "gains": f"not computed: the DC gains and the excitation of a unit-circle mode need the whole loop "
                 f"(at most {MAX_EXACT_LOOP_STATES} states)",
    }
    tolerance = {"schur_margin": SCHUR_MARGIN}
    try:
        spectrum = spectrum or laplacian_modes(case_graph(case))
    except CaseError as exc:
        return Verdict(Status.INCONCLUSIVE, "compensator", "check",
                       f"The eigenvalues of Lhat could not be enclosed ({exc}): the resilient loop is not decided.",
                       evidence, cases=0, tolerance=tolerance)
    modes = sorted(loop_modes(case, spectrum), key=lambda m: m.exact is None)  # exact modes (cheapest) first
    checks = check_pencil(resilient_pencil(design), modes, stop_at_refuted=True)
    evidence.update(eigenvalues_enclosed=sum(m.count for m in modes), spectrum_method=spectrum.method,
                    modes=[mode_evidence(ch, design.c, leader) for ch in checks],
                    mode_boxes_not_checked=len(modes) - len(checks))
    refuted = [ch for ch in checks if ch.refuted]
    undecided = [ch for ch in checks if not ch.certified and not ch.refuted]
    if refuted:
        worst = refuted[0]  # the only refuted box: checking stops there
        on_circle = "exact minimal polynomial" in worst.method
        status = Status.REFUTED
        summary = (f"The resilient loop is not Schur: its block R(lambda) at "
                   f"{describe_mode(worst.witness or worst.mode, leader)} "
                   + (f"has the root {worst.method.removeprefix('exact mode, exact minimal polynomial: ')}"
                      if on_circle else f"has spectral radius >= {worst.radius_lower:.6g}")
                   + " (decided per Laplacian mode"
                   + (f"; the other {len(modes) - len(checks)} mode boxes not checked, one witness decides"
                      if len(checks) < len(modes) else "")
                   + "; whether an attack excites it is not computed at this size).")
    elif undecided:
        first = undecided[0]
        status = Status.INCONCLUSIVE
        summary = (f"The resilient loop could not be decided per Laplacian mode: {len(undecided)} of {len(checks)} "
                   f"mode boxes neither certified nor refuted (first: {describe_mode(first.mode, leader)}: {first.method}).")
    else:
        bound = max((ch.radius_upper for ch in checks if np.isfinite(ch.radius_upper)), default=1 - SCHUR_MARGIN)
        shown = f"{bound:.6g}" if bound < 0.999995 else f"{bound:.13g}"  # never a rounded "<= 1"
        status = Status.PROVED
        summary = (f"The resilient loop (x - xhat, d) is Schur: R(lambda) is certified for all "
                   f"{evidence['eigenvalues_enclosed']} eigenvalues of Lhat (spectral radius <= {shown}), so "
                   "x - xhat stays bounded under every bounded attack and tends to 0 without one.")
    return Verdict(status, "compensator", "check", summary, evidence, cases=len(checks), tolerance=tolerance)


def compensator_verdict(case: Case, spectrum: LaplacianModes | None = None) -> Verdict:
    """The ``compensator`` check: the resilient loop on ``(x - xhat, d)`` is Schur.

    A loop of more than :data:`verify.loop.MAX_EXACT_LOOP_STATES` states is decided per
    Laplacian mode (:func:`compensator_mode_verdict`, with ``spectrum`` when given). A
    smaller loop matrix is built exactly from ``A``, ``B``, ``K``, ``c``, ``theta`` as the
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
    the margin).
    """
    design = case.design
    if design.compensator is None:
        raise ValueError("case.design has no [compensator]; expected one for the compensator check")
    states = loop_states(design, case.graph.n)
    if states > MAX_EXACT_LOOP_STATES:
        return compensator_mode_verdict(case, spectrum)
    evidence: dict[str, Any] = {"theta": design.compensator.theta, "states": states,
                                "exactness": "A, B, K, c, theta as written (a DARE gain K as its floats' "
                                             "binary values); Lhat exact from the edge weights"}
    tolerance = {"schur_margin": SCHUR_MARGIN, "max_exact_states": MAX_EXACT_LOOP_STATES}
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
                   + (f", and the attack ({'; '.join(map(str, excited))}) excites it." if excited
                      else ", and no attack of the case excites it." if gains else "."))
    else:
        status = Status.INCONCLUSIVE
        summary = (f"The resilient loop has spectral radius in [{schur.radius_lower:.6g}, {schur.radius_upper:.6g}], "
                   "inside the unit circle but within the margin: boundedness under attack is not certified.")
    return Verdict(status, "compensator", "check", summary, evidence, cases=1, tolerance=tolerance)


def too_large(check: str, agents: int) -> Verdict:
    """The ``inconclusive`` verdict of a check skipped past :data:`MAX_SPECTRUM_AGENTS` agents."""
    return Verdict(Status.INCONCLUSIVE, check, "check",
                   f"too large for this check ({agents} agents; limit MAX_SPECTRUM_AGENTS = {MAX_SPECTRUM_AGENTS}): "
                   "not decided.", {"agents": agents}, cases=0, tolerance={"max_spectrum_agents": MAX_SPECTRUM_AGENTS})


def certify(case: Case, design_checks: DesignChecks | None = None) -> list[Verdict]:
    """Run every check that applies to the case's design, and a paper's.

    ``hinf`` keeps its own limits (:data:`verify.hinf.MAX_BRL_STATES` for the whole loop,
    per Laplacian mode up to :data:`verify.hinf.MAX_HINF_AGENTS` agents). Past
    :data:`MAX_SPECTRUM_AGENTS` agents ``consensus``, ``sync-region`` and a ``compensator``
    loop too large for the exact whole-loop check are ``inconclusive``.

    Parameters
    ----------
    case : Case
        The design to check.
    design_checks : callable, optional
        A paper's checks (:attr:`theorems.registry.Paper.design_checks`), called once with
        a :class:`CheckedDesign`; their verdicts come after ``compensator`` and before
        ``hinf``. None: the paper-free checks only.

    Raises
    ------
    ValueError
        If a design check has the id of a paper-free check (:data:`CHECK_IDS`).
    """
    design = case.design
    graph = case_graph(case)
    design = dataclasses.replace(design, graph=graph)
    verdicts = []
    sol = None
    spectrum = None
    if design.dare is not None:
        sol = design_riccati(design)
        verdicts.append(dare_verdict(sol))
    if case.graph.n > MAX_SPECTRUM_AGENTS:  # the agents: a leader's node comes on top
        verdicts += [too_large(c, case.graph.n) for c in ("consensus", "sync-region")]
    else:
        spectrum, checks = check_modes(design, laplacian_modes(graph))
        verdicts.append(consensus_verdict_from(design, spectrum, checks, leader=case.leader is not None))
        verdicts.append(sync_region_verdict(design, spectrum, sol))
    if design.compensator is not None:
        exact_loop = loop_states(design, case.graph.n) <= MAX_EXACT_LOOP_STATES
        verdicts.append(compensator_verdict(case, spectrum) if spectrum is not None or exact_loop
                        else too_large("compensator", case.graph.n))
    if design_checks is not None:
        added = list(design_checks(CheckedDesign(case, design, spectrum)))
        taken = [v.id for v in added if v.id in CHECK_IDS]
        if taken:
            raise ValueError(f"a paper's design check has the id {taken[0]!r} of a paper-free check; expected another id")
        verdicts += added
    verdicts.append(hinf_verdict(case))  # whole loop, per mode, or too large: its own limits (verify.hinf)
    return verdicts
