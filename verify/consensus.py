"""The ``consensus`` check: ``A - c lambda_i B K`` Schur for every nonzero eigenvalue of Lhat."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

from flint import fmpq_mat

from sim import Design

from .kernel import SCHUR_MARGIN
from .loop import circle_roots, describe_root
from .modes import ModeCheck, Pencil, pencil_schur
from .spectrum import LaplacianModes, Mode, laplacian_modes
from .systems import design_values
from .verdict import Status, Verdict


def exact_design_matrices(design: Design) -> tuple[fmpq_mat, fmpq_mat, Fraction]:
    """The exact ``A``, ``B K`` and ``c`` of a design (:func:`verify.systems.design_values`).

    ``A``, ``B``, ``K`` and ``c`` are the exact values the user wrote (decimals as
    decimals: ``"0.65"`` is 13/20), kept by :class:`sim.AgentModel` and
    :class:`sim.Design`. A DARE gain ``K`` is a floating-point result, so its binary
    value is taken, and so is any value given as a float through the Python API.

    Returns
    -------
    (fmpq_mat, fmpq_mat, Fraction)
        ``A`` (n x n), the product ``B K`` (n x n, exact) and ``c``.
    """
    values = design_values(design)
    return values.A, values.BK, values.c


def agent_labels(agents: tuple[int, ...], leader: bool) -> list[int]:
    """Case-file numbers of graph nodes: 1-based, or, on a leader's augmented graph (node 0
    the leader), the followers' own numbers 1..N."""
    return sorted(a if leader else a + 1 for a in agents)


def describe_mode(mode: Mode, leader: bool = False) -> str:
    """``lambda = 0.5 (x3; block of agents 3, 4, 5)`` in words."""
    z = mode.center
    value = f"{z.real:.6g}" if mode.im_hi == mode.im_lo == 0 else f"{z.real:.6g}{z.imag:+.6g}j"
    labels = agent_labels(mode.agents, leader)
    agents = ", ".join(str(a) for a in labels[:6]) + (", ..." if len(labels) > 6 else "")
    return f"lambda = {value} (x{mode.count}; block of agents {agents})"


def mode_evidence(check: ModeCheck, c: float, leader: bool = False) -> dict[str, Any]:
    """One mode as JSON-ready evidence."""
    z = check.mode.center
    return {
        "lambda": {"re": z.real, "im": z.imag},
        "c_lambda": {"re": c * z.real, "im": c * z.imag},
        "half_width": check.mode.half_width,
        "multiplicity": check.mode.count,
        "agents": agent_labels(check.mode.agents, leader),
        "certified": check.certified,
        "refuted": check.refuted,
        "radius_lower": check.radius_lower,
        "radius_upper": check.radius_upper,
        "method": check.method,
        "boxes": check.pieces,
    }


def decide_on_circle(pencil: Pencil, check: ModeCheck) -> ModeCheck:
    """An exact mode whose balls straddle the unit circle, decided by the roots of the exact
    minimal polynomial of ``M0 + lambda M1`` (:func:`verify.loop.circle_roots`): refuted
    when one lies exactly on the circle or outside it, unchanged otherwise.

    Parameters
    ----------
    pencil : Pencil
        The pencil the mode was checked on (:func:`verify.modes.pencil_schur`).
    check : ModeCheck
        Its verdict; only an exact mode neither certified nor refuted is looked at again.
    """
    if check.certified or check.refuted or check.mode.exact is None:
        return check
    roots = circle_roots(pencil.at(check.mode.exact))
    if not roots:
        return check
    return dataclasses.replace(check, refuted=True, radius_lower=max(1.0, check.radius_lower),
                               method=f"exact mode, exact minimal polynomial: {describe_root(roots[0])}")


def check_pencil(pencil: Pencil, modes: Sequence[Mode], stop_at_refuted: bool = False) -> list[ModeCheck]:
    """The modes decided on the pencil in order (:func:`verify.modes.pencil_schur`, then
    :func:`decide_on_circle` for an exact mode within the margin of the unit circle); with
    ``stop_at_refuted``, up to the first refuted one (one witness decides)."""
    checks = []
    for mode in modes:
        checks.append(decide_on_circle(pencil, pencil_schur(pencil, mode)))
        if stop_at_refuted and checks[-1].refuted:
            break
    return checks


def check_modes(design: Design, spectrum: LaplacianModes | None = None) -> tuple[LaplacianModes, list[ModeCheck]]:
    """Certify every mode of the design (see :func:`verify.modes.mode_schur`); an exact mode
    (a rational eigenvalue of ``Lhat``) within the margin of the unit circle is decided by the
    exact roots of ``A - c lambda B K`` on it (refuted when one lies on the circle), by
    :func:`check_pencil` on :meth:`verify.modes.Pencil.laplacian_mode`."""
    spectrum = spectrum or laplacian_modes(design.graph)
    A, BK, c = exact_design_matrices(design)
    return spectrum, check_pencil(Pencil.laplacian_mode(A, BK, c), spectrum.modes)


def consensus_verdict(design: Design, leader: bool = False) -> Verdict:
    """The ``consensus`` check of ``certify``: Theorem 1's condition on this design.

    With ``leader``, the design's graph is a leader's augmented graph.

    ``proved`` when 0 is proved a simple eigenvalue of Lhat and every mode is certified
    Schur; ``refuted`` when some mode is rigorously not Schur (the summary names it);
    ``inconclusive`` otherwise.
    """
    spectrum, checks = check_modes(design)
    return consensus_verdict_from(design, spectrum, checks, leader)


def consensus_verdict_from(
    design: Design, spectrum: LaplacianModes, checks: list[ModeCheck], leader: bool = False
) -> Verdict:
    """:func:`consensus_verdict` from modes already checked by :func:`check_modes`.

    ``leader``: the design's graph is a leader's augmented graph (node 0 the leader).
    """
    refuted = [ch for ch in checks if ch.refuted]
    undecided = [ch for ch in checks if not ch.certified and not ch.refuted]
    n_modes = spectrum.count
    if refuted:
        worst = max(refuted, key=lambda ch: ch.radius_lower)
        status = Status.REFUTED
        summary = (
            f"A - c lambda B K is not Schur for {describe_mode(worst.witness or worst.mode, leader)}: spectral radius >= "
            f"{worst.radius_lower:.6g} at c = {design.c:g}"
            + (f" ({worst.method.removeprefix('exact mode, exact minimal polynomial: ')})"
               if "exact minimal polynomial" in worst.method else "")
            + ", so the agents do not reach consensus for every initial state"
        )
    elif undecided or not spectrum.zero_simple:
        status = Status.INCONCLUSIVE
        if not spectrum.zero_simple:
            why = "0 could not be proved a simple eigenvalue of Lhat" + "".join(f" ({note})" for note in spectrum.notes)
        else:
            first = undecided[0]
            why = (f"{len(undecided)} of {len(checks)} mode boxes could be neither certified nor refuted "
                   f"(first: {describe_mode(first.mode, leader)}: {first.method})")
        summary = f"Consensus could not be decided: {why}."
    else:
        status = Status.PROVED
        summary = (
            f"A - c lambda_i B K is Schur for all {n_modes} nonzero eigenvalues of Lhat "
            f"(c = {design.c:g}), and 0 is a simple eigenvalue: the agents reach consensus (Theorem 1)."
        )
    return Verdict(
        status=status,
        id="consensus",
        kind="check",
        summary=summary,
        evidence={
            "c": design.c,
            "eigenvalues_enclosed": n_modes,
            "zero_simple": spectrum.zero_simple,
            "spectrum_method": spectrum.method,
            "spectrum_notes": list(spectrum.notes),
            "modes": [mode_evidence(ch, design.c, leader) for ch in checks],
            "exactness": "A, B, K and c as written (a DARE gain K as the binary values of its floats)",
        },
        cases=len(checks),
        counterexample=None,
        tolerance={"schur_margin": SCHUR_MARGIN},
    )
