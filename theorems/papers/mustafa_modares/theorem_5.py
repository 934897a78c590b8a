"""Sec. IV: Lemma 3 (the predictor), the gain design (d7)-(d8), Theorem 5 and the steps of its proof.

Theorem 5 (the resilient protocol (d9)-(d11a) under sensor and actuator attacks): the
error loop ``z = (x - xhat, d)`` of :func:`verify.systems.resilient_loop`, built exactly, with the attack
generators in the state, decides boundedness for any number of ``[[attack]]`` tables
(:func:`verify.response.resilient_response`: the superposition of
:func:`verify.response.attack_response`, by :func:`verify.longrun.superposed_response`).
"The bound can be made arbitrarily small" is read as the proof reads it, theta -> 0+ (the
bound (d12bb) shrinks with theta): every persistent part of ``x - xhat`` is an exact rational
function of theta on the loop ``M0 + theta M1`` (:func:`theta_limits`, by
:mod:`verify.theta`), and its order as theta -> 0+ decides, never a grid of theta.
The hypotheses are decided exactly: Theorem 5's ranges by the rigorous fields of
:func:`.theorem5_conditions.theorem5_readings`.

Lemma 3's predictor (d11a) is the attack-free protocol itself (:func:`.checks.check_theorem1`).
The proof steps: (d8) as printed (``step-eq-d8``), ``Q2 = c R2 Lhat`` positive definite
(``step-q2-positive``, exactly and symbolically, with the pinned reading) and the
Lyapunov function (d16) (``step-lyapunov-d16``).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import replace
from fractions import Fraction
from typing import Any

import numpy as np
import sympy as sp
from flint import fmpq_mat
from hypothesis import assume
from hypothesis import strategies as st

from sim import Attack, Case, Digraph, dare_gain
from theorems import strategies
from theorems.claim import Basis, Claim, Hypothesis, Instance, Outcome, behaviour_status
from theorems.instances import CaseInstance, every_listed_agent_compromised
from verify.response import ResilientDecision, exact_signal, resilient_inputs, resilient_response
from theorems.families import SymbolicResult, matrix_text, spanning_tree_family, weight_grid
from verify.symbolic import (
    LAMBDA,
    GraphShape,
    exact_lhat,
    laplacian_factors,
    normalized_laplacian,
    pinned_shapes,
    plain_number,
    sign_for_positive,
    spanning_tree_shapes,
    sympy_matrix,
    sympy_rational,
)
from verify import Status
from verify.dare import design_riccati
from verify.exact import eye, fraction, submatrix
from verify.longrun import UNBOUNDED
from verify.region import admissible_c
from verify.spectrum import exact_rows, nonzero_eigenvalues
from verify.theta import (
    AffineLoop,
    Exosystem,
    LimitKind,
    ThetaLimit,
    bounded_for_every_theta,
    exosystem_limit,
    noise_limit,
    sinusoid_limit,
)
from verify.verdict import DecidedBy

from .claim_figures import estimation_error, lyapunov_along_the_loop, q2_spectrum, riccati_residuals
from .checks import check_theorem1, graph_claim, theorem1_certificate
from .fixtures import compensated_oscillator_case, design_specs, paper_designs
from .hypotheses import ASSUMPTION_1, COMPROMISED, PROTOCOL
from .theorem5_conditions import Theorem5Reading, lyapunov_d16, theorem5_readings, theta_in_range

# --- lemma-3 ----------------------------------------------------------------------------------

LEMMA_3 = Claim(
    id="lemma-3", where="Lemma 3, eqs. (d3)-(eq_d61)",
    statement="the expected state predictor state xhat(k) converges to the desired consensus value",
    hypotheses=(ASSUMPTION_1, PROTOCOL), check=check_theorem1, paper_instances=paper_designs, strategy=design_specs,
    certificate=theorem1_certificate,
    method="The predictor (d11a) is xhat(k+1) = A_c xhat(k) (eq. d6), the attack-free protocol itself, so the "
           "decision is Theorem 1's (exact) applied to xhat(0).",
)


# --- step-eq-d8 -------------------------------------------------------------------------------

#: The refutation of (d8) as printed: the stabilizing solution of the standard DARE enclosed
#: exactly (it solves the standard form, ``= -Q1``), then the printed form needs ``-Q1 = Q1``.
D8_ALGEBRA = Basis(DecidedBy.EXACT, words="exact algebra (the standard DARE's stabilizing solution enclosed exactly; "
                                          "then the printed form needs Q1 = 0)")


def dare_assumptions(inst: CaseInstance) -> bool:
    """The assumptions of (d7)-(d8), decided exactly on the values as written (:func:`verify.dare.design_riccati`).

    ``K`` from the DARE; ``Q1`` and ``R1`` symmetric positive definite (exact
    definiteness); ``(A, B)`` stabilizable, certified by the DARE gain itself: ``A - BK``
    Schur (the kernel's certificate) exhibits a stabilizing ``K``. An uncertified closed
    loop leaves the hypothesis unmet, so a counterexample always meets it exactly.
    """
    if inst.case.design.dare is None:
        return False
    sol = design_riccati(inst.case.design)
    return sol.weights_positive_definite and sol.closed_loop.certified


def check_d8(inst: CaseInstance) -> Outcome:
    """Does the P1 that (d7) uses satisfy (d8) as printed (``... = Q1``)?

    The stabilizing solution ``P1`` exists and solves
    ``A^T P A - P - A^T P B Rbar^-1 B^T P A = -Q1`` (its exact enclosure,
    :class:`verify.dare.RiccatiBracket`, proves both), so (d8) as printed would need
    ``-Q1 = Q1``, i.e. ``Q1 = 0``, which (d8) excludes (``Q1 > 0``, exact). The float
    residuals of both forms at scipy's ``P`` are evidence only.
    """
    d = inst.case.design
    sol = design_riccati(d)
    gap = sol.residual_as_printed
    evidence = {"residual_standard_form": sol.residual, "residual_as_printed": sol.residual_as_printed,
                "two_norm1_Q1": 2 * float(np.linalg.norm(d.dare.Q, 1))}
    if sol.enclosure is not None and sol.weights_positive_definite:
        return Outcome(Status.REFUTED,
                       "The P1 of (d7) solves A^T P A - P - A^T P B Rbar^-1 B^T P A = -Q1, not = Q1 as (d8) prints: "
                       f"the printed form is off by 2 Q1 (residual {gap:.4g}); the sign of Q1 in (d8) is a typo.",
                       -gap, evidence, D8_ALGEBRA)
    return Outcome(Status.INCONCLUSIVE, "the stabilizing DARE solution was not enclosed exactly, or Q1, R1 > 0 failed",
                   0.0, evidence, DecidedBy.EXACT)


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
    hypotheses=(Hypothesis("(A, B) stabilizable, Q1 > 0, R1 > 0 (exact: A - BK certified Schur for the DARE gain)",
                           dare_assumptions),),
    check=check_d8,
    figure=riccati_residuals,
    paper_instances=lambda: [
        Instance(f"paper: {m} with Q1 = R1 = I", {"agents": {"model": m}, "graph": {"name": "path:2"},
                                                   "gain": {"Q": "identity", "R": "identity", "c": 1.0}})
        for m in ("auv-diving", "oscillator", "single-integrator")
    ],
    strategy=_dare_designs,
    method="The stabilizing DARE solution (whose gain is (d7)) satisfies the standard equation with -Q1; "
           "(d8) as printed then requires Q1 = 0. Residuals of both forms are reported.",
)


# --- theorem-5 --------------------------------------------------------------------------------

#: What the search cannot draw (every signal kind, both channels, starts and one to three tables are drawn).
NOT_REACHED = ("agents with several inputs (m > 1) and agents whose A is not marginally stable: the search draws "
               "n <= 2, m = 1 and marginally stable A")

#: The bases of Theorem 5's outcomes past boundedness: x - xhat bounded at the case's theta (exact linear
#: structure) and its steady part as theta -> 0+ (exact rational functions of theta, sympy).
BOUNDED_AND_LIMIT = Basis(DecidedBy.LINEAR_STRUCTURE, DecidedBy.SYMBOLIC,
                          "exact linear structure + exact limit theta -> 0+")

THETA_LIMIT_METHOD = (
    "the resilient loop z+ = (M0 + theta M1) z + E(theta) u on z = (x - xhat, d) is affine in theta (checked exactly at "
    "theta = 0, 1, 2); its response C (sI - M(theta))^-1 E(theta) U(s) is built exactly in QQ[theta, s] (d eliminated), "
    "cancelled, and each persistent part read as theta -> 0+: const and imp tables (one exosystem per start) by the "
    "residue at each factor of their generator with a root on the unit circle (divisibility by the factor exact), sin "
    "tables by the phasor at the transcendental point e^(i omega) (a nonzero rational polynomial does not vanish there), "
    "random tables by the transfer function at all but finitely many frequencies (the worst case over bounded inputs); "
    "the order of theta in each is exact. limit_loop_schur: the other poles at theta = 0 strictly inside the unit "
    "circle (rigorous balls), so for small theta the loop keeps x - xhat bounded and the part is its steady amplitude")


#: The square of the widest upper end of theta over the readings: kron-all's term is 0 exactly (Lhat's zero
#: eigenvalue), so its range is theta < 1/sqrt(2); kron-nonzero's term is >= 0, its range inside.
WIDEST_THETA_SQUARED = Fraction(1, 2)

RANGE_METHOD = (
    "each part's cancelled denominator in QQ[theta, s] factored over Q; a factor's roots in s can meet the unit circle "
    "only at the real roots in theta of its leading coefficient, its values at s = 1 and s = -1 and its resultant with "
    "its reciprocal polynomial (isolated exactly, refined to 1e-9); one rational theta per interval between them "
    "decides the interval (rigorous balls on the exact polynomial in s there); a witness theta is re-decided by the "
    "exact long-run decision of x - xhat at that theta, and placed in each reading's range exactly")


def _describe(case: Case) -> str:
    parts = [f"a {a.signal.kind} {a.channel} attack on agent(s) {[i + 1 for i in a.agents]}" for a in case.attacks]
    return parts[0] if len(parts) == 1 else f"{len(parts)} attacks ({'; '.join(parts)})"


def _table(atk: Attack) -> str:
    return f"{atk.signal.kind} {atk.channel} attack on agent(s) {[i + 1 for i in atk.agents]}"


def _undecided(source: str, why: str) -> ThetaLimit:
    return ThetaLimit(source, "", LimitKind.UNDECIDED, None, None, why)


def theta_limits(case: Case) -> tuple[ThetaLimit, ...]:
    """Each persistent part of ``x - xhat`` as theta -> 0+, decided exactly (see :data:`THETA_LIMIT_METHOD`).

    The loop and every table's input on ``z`` come from :func:`verify.response.resilient_inputs`
    at theta = 0 and 1 (slope), checked affine at theta = 2. The const and imp tables are
    read together (:func:`verify.theta.exosystem_limit`, each from its own start), sin
    tables by frequency, random tables together. A table starting before the compensator
    leaves the loop a state at its start that this reading does not follow: undecided.
    """
    at = [resilient_inputs(case, Fraction(t)) for t in (0, 1, 2)]
    whole = "every table"
    if at[0].detail:
        return (_undecided(whole, at[0].detail),)
    affine = at[2].M - at[0].M == 2 * (at[1].M - at[0].M)
    if not affine:
        return (_undecided(whole, "the loop is not affine in theta"),)
    loop = AffineLoop(at[0].M, at[1].M - at[0].M, at[0].states)
    C = eye(loop.states)
    first = case.design.compensator.start
    if any(a.signal.start < first for a in case.attacks):
        return (_undecided(whole, f"a table starts before the compensator (step {first})"),)
    out: list[ThetaLimit] = []
    exos = [(atk, Exosystem(on0.E, on1.E - on0.E, on0.W, on0.w0, on0.start))
            for (atk, on0, _), (_, on1, _) in zip(at[0].exosystems, at[1].exosystems)]
    if exos:
        source = "; ".join(_table(a) for a, _ in exos)
        if len(exos) > 1 and any(a.signal.kind == "sin" for a, _ in exos):
            out.append(_undecided(source, "a constant sin table (a transcendental value) beside other tables"))
        else:
            out += exosystem_limit(loop, C, [x for _, x in exos], source)
    freqs: dict[Fraction, tuple[list[Attack], dict[Fraction, list[fmpq_mat]]]] = {}
    for (atk, s0), (_, s1) in zip(at[0].sinusoids, at[1].sinusoids):
        x = exact_signal(atk.signal)
        sign = 1 if x.frequency > 0 else -1  # sin(-w k + p) = -sin(w k - p); a start leaves the phasor as it is
        tables, phases = freqs.setdefault(sign * x.frequency, ([], {}))
        tables.append(atk)
        E0, E1 = s0.column * sign, (s1.column - s0.column) * sign
        if sign * x.phase in phases:
            phases[sign * x.phase] = [phases[sign * x.phase][0] + E0, phases[sign * x.phase][1] + E1]
        else:
            phases[sign * x.phase] = [E0, E1]
    for omega, (tables, phases) in freqs.items():
        out.append(sinusoid_limit(loop, C, [(E0, E1, phi) for phi, (E0, E1) in phases.items()], omega,
                                  "; ".join(_table(a) for a in tables)))
    if at[0].noise is not None:
        out.append(noise_limit(loop, C, at[0].noise, at[1].noise - at[0].noise, "the random tables"))
    return tuple(out)


def loop_readings(inst: CaseInstance) -> list[Theorem5Reading]:
    """Theorem 5's readings (:func:`.theorem5_conditions.theorem5_readings`) on the Laplacian of the case's loop.

    As the certify check evaluates them: on the graph, or with a leader on its augmented
    graph (the pinned Laplacian, which the resilient loop uses), with the nonzero
    eigenvalues the instance keeps (:attr:`theorems.instances.CaseInstance.modes`, the zero removed exactly)
    and the admissible ``c`` of Lemma 3. Empty when that graph has no spanning tree (no
    mode to read the ranges from).
    """
    graph, design = inst.loop_graph, inst.case.design
    if not graph.has_spanning_tree:
        return []
    eig = inst.modes
    adm = admissible_c(design.model.A, design.BK, list(eig))
    return theorem5_readings(replace(design, graph=graph), eig, adm)


def check_theorem5(inst: CaseInstance) -> Outcome:
    """x - xhat bounded at the case's theta (exact), and its steady part vanishing as theta -> 0+ (exact).

    Every ``[[attack]]`` table acts at once (independent signals, channels, agents and
    starts). Failure kinds, strongest first: ``unbounded`` (x - xhat grows without bound at
    the case's theta, or at another theta of the stated range: a rational witness from
    :func:`verify.theta.bounded_for_every_theta`, re-decided exactly and placed in the
    range of a reading the case meets; or for all but finitely many theta) and
    ``not-small`` (bounded, but some steady part of x - xhat does not tend to 0 as
    theta -> 0+: :func:`theta_limits`). ``proved`` when bounded for every theta of the
    range and every part vanishes; ``holds`` when that leaves the finitely many critical
    thetas open. The exact decision
    at the case's theta is returned in ``decisions`` (a :class:`verify.response.ResilientDecision`)
    for the simulator's cross-check.
    """
    case = inst.case
    theta = case.design.compensator.theta
    run = resilient_response(case)
    bounded = run.behaviour
    decisions = (ResilientDecision("x - xhat", eye(case.graph.n * case.model.n), True, bounded),)
    evidence: dict[str, Any] = {"x_minus_xhat": bounded, "theta": theta, "tables": len(case.attacks),
                                "long_run": run.detail}
    status = behaviour_status([bounded], bounded != UNBOUNDED)
    if status is Status.INCONCLUSIVE:
        return Outcome(status, "the long-run behaviour is undecided", 0.0, evidence,
                       DecidedBy.LINEAR_STRUCTURE, decisions=decisions)
    if status is Status.REFUTED:
        return Outcome(status,
                       f"with the compensator (theta = {theta:g}), {_describe(case)} drives x - xhat without bound",
                       -2.0, evidence, DecidedBy.LINEAR_STRUCTURE, kind="unbounded", decisions=decisions)
    limits = theta_limits(case)
    evidence["theta_to_0"] = [x.to_dict() for x in limits]
    evidence["theta_to_0_method"] = THETA_LIMIT_METHOD
    over = bounded_for_every_theta([(p, x.marginal_ok) for x in limits for p in x.poles], WIDEST_THETA_SQUARED)
    readings = [r for r in loop_readings(inst) if r.met_decided]
    in_range = {} if over.witness is None else {r.name: theta_in_range(over.witness, r.theta_term) for r in readings}
    witness_behaviour = None if over.witness is None else resilient_response(case, theta=over.witness).behaviour
    evidence["bounded_for_every_theta"] = {
        "range": "0 < theta < 1/sqrt(2) (the kron-all reading's, the widest: every reading's range lies in it)",
        "bounded": over.bounded, "detail": over.detail,
        "critical_thetas": [[float(a), float(b)] for a, b in over.touching],
        "samples": [str(t) for t in over.samples],
        "witness": None if over.witness is None else str(over.witness),
        "x_minus_xhat_at_witness": witness_behaviour,
        "witness_in_the_range_of_the_readings_met": in_range,
        "method": RANGE_METHOD,
    }
    if witness_behaviour == UNBOUNDED and any(v is True for v in in_range.values()):
        names = [name for name, v in in_range.items() if v is True]
        which = "every reading this case meets" if len(names) == len(in_range) else "; ".join(names)
        return Outcome(Status.REFUTED,
                       f"x - xhat stays bounded at theta = {theta:g}, but at theta = {float(over.witness):g}, also "
                       f"within Theorem 5's range (under {which}), {_describe(case)} drives it without bound, decided "
                       "exactly: the loop's poles cross the unit circle in between",
                       -2.0, evidence, BOUNDED_AND_LIMIT, kind="unbounded", decisions=decisions)
    failing = [x for x in limits if x.kind in (LimitKind.PERSISTS, LimitKind.GROWS)]
    if failing:
        worst = next((x for x in failing if x.kind is LimitKind.GROWS and x.order is None), failing[0])
        grows = worst.kind is LimitKind.GROWS and worst.order is None
        if grows:
            what = f"drives x - xhat without bound for all but finitely many theta ({worst.detail})"
        elif worst.kind is LimitKind.GROWS:
            what = f"leaves a steady part of x - xhat at {worst.where} that grows like theta^{worst.order} as theta -> 0+"
        else:
            size = "" if worst.limit_amplitude is None else f" (2-norm about {worst.limit_amplitude:.3g})"
            what = f"leaves a steady part of x - xhat at {worst.where} whose limit as theta -> 0+ is not 0{size}"
        bounded_near_0 = ("" if grows else " (for small theta the loop keeps x - xhat bounded)" if worst.limit_loop_schur
                          else " (whether the loop keeps x - xhat bounded for small theta is not decided: either way the "
                          "bound does not shrink)")
        return Outcome(Status.REFUTED,
                       f"x - xhat stays bounded here (theta = {theta:g}), but the bound cannot be made arbitrarily small "
                       f"through theta: {worst.source} {what}{bounded_near_0}; decided exactly on the loop as a rational "
                       "function of theta",
                       -1.0, evidence, BOUNDED_AND_LIMIT, kind="unbounded" if grows else "not-small",
                       decisions=decisions)
    open_parts = [x for x in limits if x.kind is LimitKind.UNDECIDED or x.limit_loop_schur is not True]
    if open_parts:
        return Outcome(Status.INCONCLUSIVE,
                       f"x - xhat stays bounded here (theta = {theta:g}, exact); as theta -> 0+ no part was shown not to "
                       f"vanish, but {open_parts[0].source}: {open_parts[0].detail or 'the limit loop is not proved Schur'}",
                       0.0, evidence, BOUNDED_AND_LIMIT, decisions=decisions)
    if over.bounded is True and not over.touching:
        return Outcome(Status.PROVED,
                       "x - xhat stays bounded for every theta in Theorem 5's range and every steady part of it vanishes "
                       "as theta -> 0+ (both exact).", 1.0, evidence, BOUNDED_AND_LIMIT, decisions=decisions)
    return Outcome(Status.HOLDS,
                   f"x - xhat stays bounded at theta = {theta:g} and for every small theta, and every steady part of it "
                   "vanishes as theta -> 0+ (both exact); bounded for every theta in the range: "
                   f"{over.detail if over.bounded is not False else 'not shown'}.",
                   1.0, evidence, BOUNDED_AND_LIMIT, decisions=decisions)


def ranges_hold(inst: CaseInstance) -> bool:
    """Theorem 5's ranges of c and theta under some reading, decided exactly.

    Only the rigorous fields count (``c_decided is True and theta_decided is True``): an
    undecided comparison means the hypothesis does not hold, so a counterexample always
    meets the hypotheses exactly.
    """
    return any(r.c_decided is True and r.theta_decided is True for r in loop_readings(inst))


@st.composite
def in_range_designs(draw: st.DrawFn) -> dict[str, Any]:
    """Designs whose c and theta meet Theorem 5's ranges (some reading, floats) and Lemma 3's Schur condition,
    with one to three [[attack]] tables (every signal kind, both channels, their own starts)."""
    graph = draw(strategies.digraphs(min_agents=2, max_agents=4))
    model = draw(strategies.agent_models(n=(1, 2), m=(1, 1), kind="marginal"))
    eig = nonzero_eigenvalues(graph)
    lam_m = float(np.min(eig.real))
    spec = {"agents": {"A": model.A.tolist(), "B": model.B.tolist()},
            "graph": {"edges": graph.edges(), "agents": graph.n},
            "gain": {"Q": "identity", "R": "identity", "c": 1.0}}
    BK = model.B @ dare_gain(model).K  # the gain the case's Q = R = I gives
    adm = [iv for iv in admissible_c(model.A, BK, list(eig)) if iv.high > 2 / lam_m]
    assume(adm)
    iv = draw(st.sampled_from(adm))
    low, high = max(iv.low, 2 / lam_m), min(iv.high, 4 / float(np.min(np.abs(eig))))
    assume(high > low)
    c = round(low + (high - low) * draw(st.sampled_from([0.25, 0.5, 0.75])), 6)
    theta = draw(st.sampled_from([0.05, 0.2, 0.4, 0.6]))
    tables = draw(strategies.attacks(graph.n, model.n, model.m, graph=graph, A=model.A, max_attacked=2, max_tables=3))
    out = {**spec, "gain": {**spec["gain"], "c": c}, "compensator": {"theta": theta}, "attack": tables}
    assume(every_listed_agent_compromised(CaseInstance.parse(out)))  # Def. 2: draw attacks that inject something
    return out


DARE_AND_COMPENSATOR = Hypothesis("K from (d7)-(d8) and a compensator",
                                  lambda inst: inst.case.design.dare is not None
                                  and inst.case.design.compensator is not None)
IN_RANGES = Hypothesis("c and theta in Theorem 5's ranges (some reading)", ranges_hold)


THEOREM_5 = Claim(
    id="theorem-5", where="Theorem 5 (eqs. d12-d12bb), Remark 7",
    statement="Let the control protocol be developed as (d9)-(d10). Then, the agent's consensus errors defined in "
              "(d12) are bounded, and the bound can be made arbitrarily small, despite the attack",
    hypotheses=(
        COMPROMISED,
        DARE_AND_COMPENSATOR,
        PROTOCOL,
        IN_RANGES,
    ),
    check=check_theorem5,
    figure=lambda inst: estimation_error(inst, check_theorem5(inst).evidence),
    paper_instances=lambda: [
        Instance("paper: oscillators, u_2^a = sin(k) on agent 2, theta = 0.3 (theta and c not given)",
                 compensated_oscillator_case(2, {"signal": "sin"})),
        Instance("paper: oscillators, u_3^a = sin(k) on agent 3, theta = 0.3",
                 compensated_oscillator_case(3, {"signal": "sin"})),
        Instance("oscillators, constant actuator attack on agent 2 (root)",
                 compensated_oscillator_case(2, {"signal": "const"})),
    ],
    strategy=in_range_designs,
    failure_kinds=("unbounded", "not-small"),
    not_reached=NOT_REACHED,
    method="Exact boundedness of x - xhat at the case's theta on the resilient loop with every table's attack generator "
           "in the state (superposed); 'the bound can be made arbitrarily small through theta' read as the proof reads "
           "it, theta -> 0+ (the bound (d12bb) shrinks with theta): each persistent part of x - xhat as an exact rational "
           "function of theta and its order as theta -> 0+ (see the evidence's theta_to_0_method). The paper states "
           "neither c nor theta: its instances here use c = 1 and theta = 0.3, our choices, and with c = 1 they are "
           "outside Theorem 5's c range under every reading (c = 1 < 2 / lambda_m), hence vacuous; whether any c meets "
           "the range and Lemma 3's Schur condition on the paper's graph is the theorem-5-conditions check of certify.",
)


# --- step-q2-positive -------------------------------------------------------------------------


def check_q2(g: Digraph) -> Outcome:
    """``Q2 = c R2 Lhat`` is singular for every ``R2``: ``Lhat 1 = 0`` exactly."""
    rows = exact_rows(g, np.arange(g.n))
    sums = [sum(r.values()) for r in rows]
    if all(s == 0 for s in sums):
        return Outcome(Status.REFUTED,
                       "Lhat 1 = 0 exactly, so Q2 = c R2 Lhat has Q2 1 = 0 for every R2: Q2 is singular and cannot be "
                       "positive definite, as the proof of Theorem 5 requires.",
                       -1.0, {"row_sums_of_Lhat": [str(s) for s in sums]}, DecidedBy.EXACT)
    return Outcome(Status.INCONCLUSIVE, "Lhat 1 != 0?", 0.0, {}, DecidedBy.EXACT)


def _no_r2_reason(Q: fmpq_mat) -> str | None:
    """Why no ``R2 > 0`` makes ``R2 Q`` symmetric PD, for a rational Q, decided exactly.

    Such R2 exists iff Q is diagonalizable with real positive eigenvalues: ``R2 Q = S > 0``
    makes Q similar to ``R2^-1/2 S R2^-1/2``; conversely ``Q = V D V^-1`` gives
    ``R2 = V^-T V^-1``.

    Returns
    -------
    str or None
        ``"complex"`` (the squarefree part of the charpoly has fewer real roots, counted
        by Sturm, than its degree), ``"defective"`` (a rational eigenvalue of algebraic
        multiplicity k with fewer than k independent eigenvectors), or None when neither
        obstruction was found.
    """
    n = Q.nrows()
    p = Q.charpoly()
    g = p.gcd(p.derivative())
    squarefree = sp.Poly([sympy_rational(c) for c in reversed((p / g).coeffs())], LAMBDA)
    if squarefree.count_roots() < squarefree.degree():
        return "complex"
    for root, k in g.roots():  # a root of multiplicity k + 1 in p has multiplicity k in gcd(p, p')
        if n - (Q - root * eye(n)).rank() < k + 1:
            return "defective"
    return None


def diagonal_certificate(shape: GraphShape) -> sp.Matrix | None:
    """A diagonal ``R2 > 0`` with ``R2 Lhat`` symmetric PD for all positive weights, or None.

    Parameters
    ----------
    shape : GraphShape
        A leader shape (:func:`pinned_shapes`); Lhat is its pinned normalized Laplacian.

    Returns
    -------
    sympy.Matrix or None
        R2 as rational functions of the weights, verified symbolically; None when the
        construction does not apply or a check is not established.

    Notes
    -----
    ``R2 Lhat = diag(s) L`` with ``s_i = R2_ii / (1 + h_i)``. When the followers' edges come
    in mutual pairs forming a forest, ``s_j = s_i l_ij / l_ji`` along each tree edge makes
    it symmetric. Then symmetry, ``s_i > 0`` and Sylvester's leading minors
    ``prod_{i<k} s_i * det L_k`` are verified by :func:`sign_for_positive`.
    """
    m = shape.n - 1
    follower = {(j - 1, i - 1) for j, i in shape.edges if j > 0}
    if any((i, j) not in follower for j, i in follower):
        return None
    w = shape.weights()
    L, D = laplacian_factors(shape)
    s: list[sp.Expr | None] = [None] * m
    trees = 0
    for start in range(m):
        if s[start] is not None:
            continue
        trees += 1
        s[start], stack = sp.Integer(1), [start]
        while stack:
            i = stack.pop()
            for j in sorted(a for a, b in follower if b == i):
                if s[j] is None:
                    s[j] = sp.cancel(s[i] * L[i, j] / L[j, i])
                    stack.append(j)
    if len(follower) // 2 != m - trees:  # not a forest
        return None
    X = sp.diag(*s) * L
    symmetric = all(sign_for_positive(X[i, j] - X[j, i], w) == 0 for i in range(m) for j in range(i + 1, m))
    positive = all(sign_for_positive(x, w) == 1 for x in s)
    minors = all(sign_for_positive(L[:k, :k].det(method="berkowitz"), w) == 1 for k in range(1, m + 1))
    return sp.diag(*s) * D if symmetric and positive and minors else None


def _matched_points(shape: GraphShape, values: Sequence[Any]) -> Iterable[list[Any]]:
    """Weights near `values` at which Lhat has a repeated eigenvalue, found by matching.

    Row i of Lhat depends only on the weights into node i. A follower on no cycle has the
    eigenvalue ``d_i = h_i / (1 + h_i)`` and Lhat is block triangular around it, so the
    other eigenvalues are those of Lhat without row and column i. For each rational one,
    ``mu``, in (0, 1), the weights into i are scaled by one positive factor so that
    ``h_i = mu / (1 - mu)``, i.e. ``d_i = mu``.
    """
    _, labels = shape.digraph().components
    Q = exact_lhat(shape, values)
    m = Q.nrows()
    for node in range(1, shape.n):
        if m == 1 or int((labels == labels[node]).sum()) > 1:
            continue
        keep = [k for k in range(m) if k != node - 1]
        rest = submatrix(Q, keep, keep)
        mus = [fraction(mu) for mu, _ in rest.charpoly().roots()]
        into = {e for e, (_, i) in enumerate(shape.edges) if i == node}
        total = sum(Fraction(values[e]) for e in into)
        for mu in (x for x in mus if 0 < x < 1):
            scale = mu / (1 - mu) / total
            yield [Fraction(v) * scale if k in into else v for k, v in enumerate(values)]


def pinned_counterexample(shape: GraphShape) -> dict[str, Any] | None:
    """Rational weights at which no ``R2 > 0`` makes ``R2 Lhat`` symmetric PD, or None.

    Parameters
    ----------
    shape : GraphShape
        A leader shape (:func:`pinned_shapes`).

    Returns
    -------
    dict or None
        ``graph`` (case format, leader 0), ``Lhat_followers`` (exact, as strings),
        ``reason`` (``"complex"`` or ``"defective"``, decided exactly), ``charpoly`` and
        ``eigenvalues_approx`` (floats, for reading only); None if the search found none.

    Notes
    -----
    Tries every point of :data:`theorems.families.GRID_WEIGHTS`, each followed by the points that
    :func:`_matched_points` derives from it.
    """
    for grid_point in weight_grid(len(shape.edges)):
        for values in itertools.chain([list(grid_point)], _matched_points(shape, grid_point)):
            Q = exact_lhat(shape, values)
            reason = _no_r2_reason(Q)
            if reason is None:
                continue
            M = sympy_matrix(Q)
            return {
                "graph": shape.case_graph(values),
                "Lhat_followers": matrix_text(M),
                "reason": reason,
                "charpoly": str(M.charpoly(LAMBDA).as_expr()),
                "eigenvalues_approx": [complex(z) for z in np.linalg.eigvals(np.array(M.evalf(), dtype=float))],
            }
    return None


def step_q2_positive_check(max_nodes: int = 3) -> SymbolicResult:
    """Decide the proof step of Theorem 5: ``Q2 = c R2 Lhat`` symmetric PD for some ``R2 > 0``.

    Parameters
    ----------
    max_nodes : int
        Largest number of nodes of the leaderless family, and largest number of followers
        of the pinned (leader-follower) family.

    Returns
    -------
    SymbolicResult
        Refuted for every graph: ``Lhat 1 = 0`` (verified symbolically on the family), so
        ``Q2 1 = 0`` for every R2 and Q2 is singular. ``parts[0]`` decides the pinned
        reading (followers' rows and columns of Lhat, nonsingular) per shape.

    Notes
    -----
    Pinned reading: R2 exists iff the pinned Lhat is diagonalizable with real positive
    eigenvalues. A shape is proved when a diagonal R2 is built and verified symbolically
    (:func:`diagonal_certificate`); refuted when weights in :data:`theorems.families.GRID_WEIGHTS`, or
    weights matched to give a repeated eigenvalue (:func:`_matched_points`), give
    non-real eigenvalues or a defective eigenvalue, decided exactly
    (:func:`_no_r2_reason`). The reported counterexample is the first with non-real
    eigenvalues if any shape has one (they persist under small weight changes), else the
    first defective one.
    """
    shapes = spanning_tree_shapes(max_nodes)
    null = sum(
        all(sign_for_positive(v, s.weights()) == 0 for v in normalized_laplacian(s) * sp.ones(s.n, 1)) for s in shapes
    )
    first = shapes[0]
    ones = [1] * len(first.edges)
    counterexample = {
        "graph": first.case_graph(ones),
        "c": 1,
        "R2": "any",
        "x": [1] * first.n,
        "Lhat_x": [plain_number(v) for v in normalized_laplacian(first, ones) * sp.ones(first.n, 1)],
        "xT_Q2_x": 0,
    }
    pinned = pinned_shapes(max_nodes)
    proved, refuted = 0, []
    for shape in pinned:
        if diagonal_certificate(shape) is not None:
            proved += 1
        elif (found := pinned_counterexample(shape)) is not None:
            refuted.append(found)
    kinds = {k: sum(c["reason"] == k for c in refuted) for k in ("complex", "defective")}
    shown = sorted(refuted, key=lambda c: c["reason"] != "complex")
    m = len(pinned)
    part = SymbolicResult(
        statement="for the pinned Lhat (followers' rows and columns, leader 0), some R2 > 0 makes R2 Lhat "
        "symmetric positive definite, for all positive weights",
        holds=False if refuted else (True if proved == m else None),
        family=f"all {m} leader-follower digraphs with 1..{max_nodes} followers, every follower reachable from the "
        "leader (up to isomorphism), every edge weight a positive symbol",
        instances=m,
        counterexample=shown[0] if refuted else None,
        detail=f"R2 exists iff the pinned Lhat is diagonalizable with real positive eigenvalues. Proved for all "
        f"weights on {proved}/{m} shapes (mutual follower edges forming a forest: a diagonal R2 built and verified "
        f"symbolically); refuted on {len(refuted)}/{m} shapes ({kinds['complex']} by non-real eigenvalues, "
        f"{kinds['defective']} by a defective eigenvalue, decided exactly at rational weights); "
        f"{m - proved - len(refuted)} undecided.",
    )
    n = len(shapes)
    return SymbolicResult(
        statement="Q2 = c R2 Lhat can be chosen symmetric positive definite with R2 > 0 (proof of Theorem 5)",
        holds=False if null == n else None,
        family=f"every digraph and every R2; Lhat 1 = 0 verified symbolically on {spanning_tree_family(max_nodes, shapes)}",
        instances=n,
        counterexample=counterexample if null == n else None,
        detail=f"Lhat 1 = 0 (rows of L sum to 0), so Q2 1 = c R2 Lhat 1 = 0 for every R2 and 1^T Q2 1 = 0: Q2 is "
        f"singular, never positive definite. Lhat 1 = 0 verified identically on {null}/{n} shapes.",
        parts=(part,),
    )


STEP_Q2_POSITIVE = graph_claim(
    id="step-q2-positive",
    where="proof of Theorem 5, before eq. (d16)",
    statement="Define Q2 = Q2^T > 0 as Q2 = c R2 (I + H)^-1 L = c R2 Lhat with some positive definite R2",
    check=check_q2,
    max_agents=10,
    method="Exact row sums of Lhat: Lhat 1 = 0 makes every c R2 Lhat singular; symbolically over every 2- and "
           "3-node digraph, and for the pinned (leader-follower) reading.",
    family=step_q2_positive_check,
    figure=q2_spectrum,
)


# --- step-lyapunov-d16 ------------------------------------------------------------------------


def check_d16(inst: CaseInstance) -> Outcome:
    """(d16) positive definite? ``V(1 kron v, d = 0) = c (1^T R2 Lhat 1)(v^T P1 v) = 0`` for every R2."""
    flags = lyapunov_d16(inst.case.design, inst.laplacian)
    evidence = {"R2": "identity (for the flags)", **flags.__dict__,
                "structural": "Lhat 1 = 0, so V vanishes at x - xhat = 1 kron v, d = 0 for every R2 > 0"}
    if not flags.v_positive_definite:
        return Outcome(Status.REFUTED,
                       "V of (d16) is not positive definite: Lhat 1 = 0 makes it vanish on x - xhat = 1 kron v, "
                       f"d = 0 (for every R2); with R2 = I it is {'non-increasing' if flags.v_nonincreasing else 'not non-increasing'} "
                       "along the loop", -1.0, evidence, DecidedBy.EXACT)
    return Outcome(Status.HOLDS if flags.v_nonincreasing else Status.REFUTED,
                   "V positive definite" + ("" if flags.v_nonincreasing else " but not decreasing along the loop"),
                   0.0, evidence, DecidedBy.EXACT)


STEP_D16 = Claim(
    id="step-lyapunov-d16", where="proof of Theorem 5, eqs. (d16)-(d26), (d12bb)",
    statement="V(k) = x~^T (Q2 kron P1) x~ + theta^-2 d~^T (R2 kron Rbar1) d~ is a Lyapunov candidate with "
              "Delta V <= 0 on the stated ranges of c and theta outside the ball (d12bb)",
    hypotheses=(DARE_AND_COMPENSATOR, IN_RANGES),
    check=check_d16,
    figure=lyapunov_along_the_loop,
    paper_instances=lambda: [Instance("paper: oscillators, theta = 0.3, c = 1",
                                      compensated_oscillator_case(2, {"signal": "sin"}))],
    strategy=in_range_designs,
    method="Exact definiteness (kernel) of the quadratic form V on (x - xhat, d) with R2 = I, and of V - V(M .) "
           "along the attack-free loop; the structural zero Lhat 1 = 0 holds for every R2.",
)


CLAIMS = (LEMMA_3, STEP_EQ_D8, THEOREM_5, STEP_Q2_POSITIVE, STEP_D16)
