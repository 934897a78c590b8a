"""Theorem 5: the resilient protocol (d9)-(d11a) under sensor and actuator attacks.

The error loop ``z = (x - xhat, d)`` of :mod:`verify.loop`, built exactly, with the attack
generators in the state, decides boundedness for any number of ``[[attack]]`` tables
(:func:`theorems.linear.resilient_response`: the superposition of
:func:`theorems.linear.attack_response`, by :func:`verify.longrun.superposed_response`).
"The bound can be made arbitrarily small" is read as: the steady-state size of ``x - xhat``
goes to 0 as ``theta`` ranges over (0, theta_max); it is measured numerically by the loop's
gain at the attacks' frequencies over a grid of ``theta`` (a floating computation, said so).
The hypotheses are decided exactly: Theorem 5's ranges by the rigorous fields of
:func:`verify.theorem5.theorem5_readings`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

from sim import Case
from verify import Status
from verify.longrun import UNBOUNDED, UNDECIDED
from verify.region import admissible_c
from verify.theorem5 import theorem5_readings

from . import strategies
from .attack_claims import COMPROMISED
from .claim import Claim, Hypothesis, Instance, Outcome
from .design_claims import PROTOCOL
from .linear import (
    ResilientDecision,
    _eye,
    _float,
    resilient_inputs,
    resilient_response,
)
from .paper import FIVE_AGENT_EXAMPLE
from .predicates import every_listed_agent_compromised

THETA_GRID = (0.9, 0.5, 0.3, 0.1, 0.03, 0.01, 0.001)
#: Points on the unit circle where the gain to a random (arbitrary bounded) input is sampled.
_CIRCLE = tuple(np.exp(1j * np.linspace(0, np.pi, 257)))
#: Two frequency points closer than this are one (the steady state there is one phasor).
_SAME_POINT = 1e-12

#: What the search cannot draw (every signal kind, both channels, starts and one to three tables are drawn).
NOT_REACHED = ("agents with several inputs (m > 1) and agents whose A is not marginally stable: the search draws "
               "n <= 2, m = 1 and marginally stable A")

STEADY_SIZE_METHOD = (
    "steady size of x - xhat under all tables at once: at each frequency point z, the 2-norm of the loop's gain "
    "(zI - M)^-1 restricted to x - xhat applied to the inputs at z (const tables and same-frequency sin tables as "
    "their summed phasor, so opposite tables cancel; imp tables by their input columns at each eigenvalue of W), "
    "plus the largest gain over the unit circle of the random tables' columns; the terms are summed over the "
    "frequencies, an upper estimate of the steady amplitude of the sum (floating point)")


def _behaviour(case: Case, theta: float) -> str:
    """The exact behaviour of x - xhat at ``theta`` (the decimal it prints as), every table at once."""
    return resilient_response(case, theta=theta).behaviour


def _describe(case: Case) -> str:
    parts = [f"a {a.signal.kind} {a.channel} attack on agent(s) {[i + 1 for i in a.agents]}" for a in case.attacks]
    return parts[0] if len(parts) == 1 else f"{len(parts)} attacks ({'; '.join(parts)})"


def _steady_size(case: Case, theta: float) -> float:
    """Numerical size of the steady error, over every table (see :data:`STEADY_SIZE_METHOD`)."""
    lifted = resilient_inputs(case, theta)
    if lifted.detail:
        return float("inf")
    Mf = _float(lifted.M)
    Nn = lifted.states
    phasors: dict[tuple[float, float], tuple[complex, np.ndarray]] = {}

    def add_phasor(z: complex, column: np.ndarray) -> None:
        key = next((k for k, (w, _) in phasors.items() if abs(w - z) <= _SAME_POINT), None)
        if key is None:
            phasors[(z.real, z.imag)] = (z, column)
        else:
            phasors[key] = (phasors[key][0], phasors[key][1] + column)

    gains: list[tuple[complex, np.ndarray]] = []
    for atk, on, _ in lifted.exosystems:
        s = atk.signal
        E = _float(on.E).astype(complex)
        if s.kind == "imp":
            for z in np.linalg.eigvals(_float(on.W)):
                gains.append((complex(z), E))
        else:  # const (w = 1), or a constant sin table: its value is sin(phase) times the column
            add_phasor(1.0 + 0j, E[:, :1] * (np.sin(s.phase) if s.kind == "sin" else 1.0))
    for _, sn in lifted.sinusoids:
        w, phi, col = sn.frequency, sn.phase, _float(sn.column).reshape(-1, 1).astype(complex)
        if w < 0:  # sin(-w k + phi) = -sin(w k - phi)
            w, phi, col = -w, -phi, -col
        add_phasor(complex(np.exp(1j * w)), np.exp(1j * phi) * col)
    groups: list[tuple[complex, list[np.ndarray]]] = []
    for z, col in list(phasors.values()) + gains:
        for w, cols in groups:
            if abs(w - z) <= _SAME_POINT:
                cols.append(col)
                break
        else:
            groups.append((z, [col]))

    def gain(z: complex, cols: np.ndarray) -> float:
        G = np.linalg.solve(z * np.eye(Mf.shape[0]) - Mf, cols)[:Nn]
        return float(np.linalg.norm(G, 2)) if np.all(np.isfinite(G)) else float("inf")

    try:
        total = sum(gain(z, np.hstack(cols)) for z, cols in groups)
        if lifted.noise is not None:
            Nf = _float(lifted.noise).astype(complex)
            total += max(gain(z, Nf) for z in _CIRCLE)
    except np.linalg.LinAlgError:
        return float("inf")
    return float(total)


def _theta_bound(case: Case) -> float:
    """The largest theta bound over the readings whose c range holds (0 when none does).

    Floating point on purpose (``theta_bound``, ``c_ok``): it only chooses the grid of the
    numeric theta scan; the hypotheses themselves are decided exactly (:func:`_ranges_hold`).
    """
    lhat = case.graph.normalized_laplacian(sparse=False)
    eig = np.linalg.eigvals(lhat)
    eig = eig[np.abs(eig) > 1e-12]
    adm = admissible_c(case.model.A, case.design.BK, list(eig))
    return max((r.theta_bound for r in theorem5_readings(case.design, eig, adm) if r.c_ok), default=0.0)


def check_theorem5(spec: dict[str, Any]) -> Outcome:
    """x - xhat bounded (exact), and its steady size going to 0 over the allowed theta (numeric).

    Every ``[[attack]]`` table acts at once (independent signals, channels, agents and
    starts). Failure kinds, strongest first: ``unbounded`` (x - xhat grows without bound at
    the case's theta, exact) and ``not-small`` (bounded, but its steady size does not
    shrink over the allowed thetas at which the loop keeps it bounded). The exact decision
    at the case's theta is returned in ``decisions`` (a :class:`theorems.linear.ResilientDecision`)
    for the simulator's cross-check.
    """
    case = Case.from_dict(spec)
    theta = case.design.compensator.theta
    run = resilient_response(case)
    bounded = run.behaviour
    decisions = (ResilientDecision("x - xhat", _eye(case.graph.n * case.model.n), True, bounded),)
    evidence: dict[str, Any] = {"x_minus_xhat": bounded, "theta": theta, "tables": len(case.attacks),
                                "long_run": run.detail}
    if bounded == UNDECIDED:
        return Outcome(Status.INCONCLUSIVE, "the long-run behaviour is undecided", 0.0, evidence, spec,
                       "exact linear structure", decisions=decisions)
    if bounded == UNBOUNDED:
        return Outcome(Status.REFUTED,
                       f"with the compensator (theta = {theta:g}), {_describe(case)} drives x - xhat without bound",
                       -2.0, evidence, spec, "exact linear structure", kind="unbounded", decisions=decisions)
    limit = _theta_bound(case)
    grid = [t for t in THETA_GRID if t < limit] or [theta]
    stable = [t for t in grid if t == theta or _behaviour(case, t) not in (UNBOUNDED, UNDECIDED)]
    scan = {t: _steady_size(case, t) for t in stable}
    evidence["steady_size_by_theta"] = {str(t): v for t, v in scan.items()}
    evidence["steady_size_method"] = STEADY_SIZE_METHOD
    evidence["theta_scan"] = (f"theta in {grid} below the readings' bound {limit:.4g} (floating point: it only chooses "
                              "the grid); only thetas where x - xhat is bounded (exact) enter the scan")
    sizes = list(scan.values())
    small = min(sizes) <= 1e-3 * max(max(sizes), 1e-300) or max(sizes) < 1e-12
    if small:
        return Outcome(Status.HOLDS, "x - xhat stays bounded (exact) and its steady size shrinks with theta (numeric).",
                       1.0, evidence, spec, "exact linear structure + numeric theta scan", decisions=decisions)
    best = min(scan, key=lambda t: scan[t])
    return Outcome(Status.REFUTED,
                   f"x - xhat stays bounded here (theta = {theta:g}), but its steady size cannot be made small through "
                   f"theta: it is {scan[best]:.3g} at best (theta = {best:g}), over the allowed thetas {list(scan)} at "
                   "which the loop keeps it bounded (numeric gain of the exact loop)",
                   -min(sizes), evidence, spec, "exact boundedness + numeric theta scan", kind="not-small",
                   decisions=decisions)


def _ranges_hold(spec: dict[str, Any]) -> bool:
    """Theorem 5's ranges of c and theta under some reading, decided exactly.

    Only the rigorous fields count (``c_decided is True and theta_decided is True``): an
    undecided comparison means the hypothesis does not hold, so a counterexample always
    meets the hypotheses exactly.
    """
    case = Case.from_dict(spec)
    lhat = case.graph.normalized_laplacian(sparse=False)
    eig = np.linalg.eigvals(lhat)
    eig = eig[np.abs(eig) > 1e-12]
    adm = admissible_c(case.model.A, case.design.BK, list(eig))
    return any(r.c_decided is True and r.theta_decided is True for r in theorem5_readings(case.design, eig, adm))


@st.composite
def _in_range_designs(draw: st.DrawFn) -> dict[str, Any]:
    """Designs whose c and theta meet Theorem 5's ranges (some reading, floats) and Lemma 3's Schur condition,
    with one to three [[attack]] tables (every signal kind, both channels, their own starts)."""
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
    tables = draw(strategies.attacks(graph.n, model.n, model.m, graph=graph, A=model.A, max_attacked=2, max_tables=3))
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
    not_reached=NOT_REACHED,
    method="Exact boundedness of x - xhat on the resilient loop with every table's attack generator in the state "
           "(superposed); the 'arbitrarily small' part numerically: the loop's gain at the attacks' frequencies, summed "
           "over frequencies, over theta in "
           f"{list(THETA_GRID)}. The paper's own instances meet the ranges under no reading (c = 1 < 2 / lambda_m), "
           "so they are reported as vacuous: their behaviour is in the compensator check of certify.",
)

CLAIMS = (THEOREM_5,)
