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

A loop of more than :data:`MAX_BRL_STATES` states (up to :data:`MAX_HINF_AGENTS` agents) is
bounded per Laplacian mode instead (:func:`network_gains`): the loop, its attack inputs and
its outputs are ``I kron X0 + Lhat kron X1`` for small per-agent matrices
(:func:`agent_systems`), so ``Lhat = V diag(lambda) V^-1`` splits the transfer function into
``G_lambda``, and ``||G|| <= kappa(V) max ||G_lambda||`` over rigorous boxes of the
eigenvalues (:func:`verify.spectrum.laplacian_modes`), each bounded by a bounded-real-lemma
certificate checked exactly at the box's corners (:func:`verify.hinf_norm.box_hinf_upper`).
``kappa(V)`` is proved by an exact test of ``Lhat`` (:func:`laplacian_structure`); a
``Lhat`` that passes none gets a small-gain bound, and the evidence says which bound was used.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
from flint import arb, fmpq_mat

from sim import Case, augmented_graph

from .enclosure import Box, CircleArc
from .exact import block, eye, to_float, to_fmpq, zeros
from .hinf_norm import (AffineFamily, BoxBound, HinfResult, box_centre, box_hinf_upper, family_sweep, hinf_norm_brl,
                        hinf_norm_sweep, witness_lower)
from .kernel import _float_down, _float_up, ball_endpoints
from .loop import circle_roots, describe_root
from .spectrum import Mode, exact_rows, laplacian_modes
from .systems import Loop, attack_inputs, case_loop, design_values, disagreement_loop, loop_laplacian
from .verdict import Status, Verdict, combine_statuses

#: Systems with more states than this get the frequency sweep only (no LMI certificate);
#: :func:`hinf_verdict` takes the per-mode route (:func:`network_gains`) for them.
MAX_BRL_STATES = 40
#: Most agents (followers, with a leader) of the per-mode route; past it ``hinf`` is ``inconclusive``.
MAX_HINF_AGENTS = 1000
#: Most boxes of Laplacian modes (or of diagonal entries) decided per bound.
MAX_GAIN_PIECES = 400
#: Boxes are cut until the largest certified bound is within this relative distance of the
#: largest float estimate (at a box centre), or :data:`MAX_GAIN_PIECES` is reached.
GAIN_TOLERANCE = Fraction(1, 20)
#: Most distinct diagonal entries of ``Lhat`` the small-gain bound takes one by one (else their interval).
MAX_DIAGONAL_VALUES = 64
#: Boxes holding eigenvalues tried for the lower bound, largest float estimate first.
WITNESS_TRIES = 4
#: Narrowest box of modes that is cut further.
MIN_PIECE_WIDTH = Fraction(1, 2**20)
#: Most products of the exact normality test ``Lhat^T Lhat == Lhat Lhat^T`` (sparse rows).
MAX_NORMALITY_PRODUCTS = 4_000_000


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
        label = _label(channel, agents, case.graph.n)
        systems.append(_gain_system(f"{label} -> x - xhat", loop.M, loop.attack_input(channel, agents), loop.C_state))
        systems.append(_gain_system(f"{label} -> eps", core.M, core.attack_input(channel, agents), core.C_eps))
    return systems


def _label(channel: str, agents: tuple[int, ...], n: int) -> str:
    """``actuator attack on agents 1, 2`` (at most six numbers), or ``on every agent``."""
    if len(set(agents)) == n > 1:
        return f"{channel} attack on every agent"
    shown = ", ".join(str(a + 1) for a in agents[:6]) + (f", ... ({len(agents)} agents)" if len(agents) > 6 else "")
    return f"{channel} attack on agent{'s' if len(agents) > 1 else ''} {shown}"


def _evaluate(sys: GainSystem) -> tuple[Status, dict]:
    D = np.zeros((sys.C.shape[0], sys.B.shape[1]))
    if sys.A_exact is None:
        sweep = hinf_norm_sweep(sys.A, sys.B, sys.C, D)
        return Status.INCONCLUSIVE, {
            "system": sys.name, "states": sys.A.shape[0], "gamma_sweep_lower": sweep.gamma_lower,
            "peak_frequency": sweep.peak_frequency, "method": f"sweep only (more than {MAX_BRL_STATES} states)",
        }
    poles = circle_roots(sys.A_exact, start=sys.B_exact, C=sys.C_exact)
    if poles:
        return Status.REFUTED, _infinite(sys.name, describe_root(poles[0]),
                                         "exact: a pole of the transfer function on or outside the unit circle, from "
                                         "the exact minimal polynomial of the part of the loop the attack reaches and "
                                         "the output sees",
                                         "the impulse response does not decay, so no finite l2 gain exists",
                                         sys.A.shape[0])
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


def _infinite(system: str, pole: str, method: str, detail: str, states: int | None = None) -> dict[str, Any]:
    """The evidence of a gain that is infinite: a pole of its transfer function on or outside the unit circle
    (``states``: of the whole loop, when it was built)."""
    return {"system": system, **({} if states is None else {"states": states}), "status": Status.REFUTED.value,
            "gamma_upper": None, "gamma": "infinite", "bound": "infinite", "pole": pole, "method": method,
            "detail": detail}


def hinf_verdict(case: Case) -> Verdict:
    """``proved`` when every gain has a kernel-checked bounded-real-lemma bound; ``refuted`` when
    some gain is infinite, decided exactly (a pole of its transfer function on or outside the
    unit circle: the minimal part the attack reaches and the output sees, or, per mode, the
    consensus mode's block); else ``inconclusive``.

    A loop of at most :data:`MAX_BRL_STATES` states is decided whole (:func:`gain_systems`),
    a larger one of at most :data:`MAX_HINF_AGENTS` agents per mode (:func:`network_gains`);
    past that the check is ``inconclusive`` at once.
    """
    agents = case.graph.n
    if agents > MAX_HINF_AGENTS:
        return Verdict(Status.INCONCLUSIVE, "hinf", "check",
                       f"too large for this check ({agents} agents; limit MAX_HINF_AGENTS = {MAX_HINF_AGENTS}): "
                       "not decided.", {"agents": agents}, cases=0, tolerance={"max_hinf_agents": MAX_HINF_AGENTS})
    per_agent = case.design.model.A.shape[0] + (0 if case.design.compensator is None else case.design.model.B.shape[1])
    if agents * per_agent <= MAX_BRL_STATES:
        results = [_evaluate(s) for s in gain_systems(case)]
    else:
        results = [(g.status, g.evidence()) for g in network_gains(case)]
    status = combine_statuses([s for s, _ in results], single_instance=True)
    gains = [r for _, r in results]
    proved = [g for g in gains if g.get("status") == "proved"]
    infinite = [g for g in gains if g.get("gamma") == "infinite"]
    if infinite:
        summary = (f"The l2 gain {infinite[0]['system']} is infinite: its transfer function has the pole "
                   f"{infinite[0]['pole']}, decided exactly" + (f" ({len(infinite)} of {len(gains)} gains infinite)."
                                                                 if len(infinite) > 1 else "."))
    elif status is Status.PROVED:
        summary = "Certified l2 gains: " + "; ".join(f"{g['system']} <= {g['gamma_upper']:.4g}" for g in gains) + "."
    else:
        summary = (
            f"{len(proved)} of {len(gains)} l2 gains certified; the others have no certificate "
            "(a loop that is not certified Schur, e.g. with unit-circle eigenvalues, has no finite certified gain)."
        )
    return Verdict(status, "hinf", "check", summary, {"gains": gains}, cases=len(gains),
                   tolerance={"brl": "kernel re-check of the bounded real lemma with inflated gamma"})


# --- the per-mode route: any number of agents -------------------------------------------


@dataclass(frozen=True)
class LaplacianStructure:
    """What is proved about the eigenvectors of ``Lhat = V diag(lambda) V^-1``, exactly.

    Attributes
    ----------
    kind : str
        ``"normal"`` (``Lhat^T Lhat == Lhat Lhat^T``: V unitary), ``"symmetrizable"``
        (``Delta Lhat`` symmetric for ``Delta = diag(1 / (1 - Lhat_ii)) > 0``: V =
        ``Delta^-1/2 U``, U orthogonal, and the spectrum is real) or ``"general"`` (neither).
    kappa_squared : Fraction or None
        An exact upper bound on ``kappa(V)^2 = (||V|| ||V^-1||)^2``: 1 when normal,
        ``max Delta / min Delta`` when symmetrizable; None for a general ``Lhat``.
    real_spectrum : bool
        Proved real eigenvalues (symmetrizable).
    detail : str
    """

    kind: str
    kappa_squared: Fraction | None
    real_spectrum: bool
    detail: str


def laplacian_structure(rows: list[dict[int, Fraction]]) -> LaplacianStructure:
    """Decide exactly whether a sparse ``Lhat`` is symmetrizable by its diagonal, or normal.

    Parameters
    ----------
    rows : list of dict
        Row ``i`` maps a column to the exact entry (:func:`verify.spectrum.exact_rows`); every
        diagonal entry is below 1 (it is ``d_i / (1 + d_i)``).
    """
    delta = [1 / (1 - row.get(i, Fraction(0))) for i, row in enumerate(rows)]
    symmetric = all(delta[i] * x == delta[j] * rows[j].get(i, Fraction(0))
                    for i, row in enumerate(rows) for j, x in row.items() if j != i)
    ratio = max(delta) / min(delta)
    if symmetric and ratio == 1:
        return LaplacianStructure("normal", Fraction(1), True, "Delta Lhat is symmetric with Delta constant: Lhat is "
                                  "symmetric, V orthogonal, kappa(V) = 1 (exact check)")
    cols: list[dict[int, Fraction]] = [{} for _ in rows]
    for i, row in enumerate(rows):
        for j, x in row.items():
            cols[j][i] = x
    products = sum(len(r) ** 2 for r in rows) + sum(len(c) ** 2 for c in cols)
    if products <= MAX_NORMALITY_PRODUCTS and _gram(cols) == _gram(rows):
        return LaplacianStructure("normal", Fraction(1), symmetric, "Lhat^T Lhat == Lhat Lhat^T (exact check): V "
                                  "unitary, kappa(V) = 1")
    if symmetric:
        return LaplacianStructure("symmetrizable", ratio, True,
                                  f"Delta Lhat is symmetric for Delta = diag(1 / (1 - Lhat_ii)) (exact check): "
                                  f"V = Delta^-1/2 U with U orthogonal, kappa(V)^2 <= max Delta / min Delta = {ratio}")
    normality = ("not normal" if products <= MAX_NORMALITY_PRODUCTS
                 else f"normality not tested (more than {MAX_NORMALITY_PRODUCTS} products)")
    return LaplacianStructure("general", None, False, f"Delta Lhat is not symmetric and Lhat is {normality}")


def _gram(vectors: list[dict[int, Fraction]]) -> dict[tuple[int, int], Fraction]:
    """``sum_k v_k v_k^T`` over sparse vectors: with rows, ``Lhat^T Lhat``; with columns, ``Lhat Lhat^T``."""
    out: dict[tuple[int, int], Fraction] = {}
    for v in vectors:
        for a, x in v.items():
            for b, y in v.items():
                out[(a, b)] = out.get((a, b), Fraction(0)) + x * y
    return {k: x for k, x in out.items() if x != 0}


@dataclass(frozen=True, eq=False)
class AgentSystems:
    """One agent's matrices of the case's loop, exactly: ``z+ = (I kron M0 + Lhat kron M1) z``
    in agent-major coordinates (``z_i = e_i``, or ``(e_i, d_i)`` for the resilient protocol).

    ``inputs[channel] = (E0, E1)``: the channel on every agent enters as
    ``I kron E0 + Lhat kron E1``; ``outputs[name] = (C0, C1)``: ``x - xhat`` and ``eps``
    leave as ``I kron C0 + Lhat kron C1`` (:mod:`verify.systems`, permuted agent-major).
    """

    M0: fmpq_mat
    M1: fmpq_mat
    inputs: dict[str, tuple[fmpq_mat, fmpq_mat]]
    outputs: dict[str, tuple[fmpq_mat, fmpq_mat]]

    def family(self, channel: str, output: str) -> AffineFamily:
        """The family ``s -> (M0 + s M1, E0 + s E1, C0 + s C1)`` of one input-output pair."""
        return AffineFamily(self.M0, self.M1, *self.inputs[channel], *self.outputs[output])


def agent_systems(case: Case) -> AgentSystems:
    """The per-agent matrices of :func:`verify.systems.case_loop` (see :class:`AgentSystems`)."""
    v = design_values(case.design)
    n, m, c, BK = v.n, v.m, to_fmpq(v.c), v.BK
    if case.design.compensator is None:
        return AgentSystems(v.A, -c * BK, {"actuator": (v.B, zeros(n, m)), "sensor": (zeros(n, n), -c * BK)},
                            {"x - xhat": (eye(n), zeros(n, n)), "eps": (zeros(n, n), -eye(n))})
    theta = to_fmpq(v.theta)
    M0 = block([[v.A, -v.B], [zeros(m, n), theta * eye(m)]])
    M1 = block([[-c * BK, zeros(n, m)], [theta * c * v.K, zeros(m, m)]])
    sensor = block([[-c * BK], [theta * c * v.K]])
    C_state, C_zero = block([[eye(n), zeros(n, m)]]), zeros(n, n + m)
    return AgentSystems(M0, M1, {"actuator": (block([[v.B], [zeros(m, m)]]), zeros(n + m, m)),
                                 "sensor": (zeros(n + m, n), sensor)},
                        {"x - xhat": (C_state, C_zero), "eps": (C_zero, -C_state)})


@dataclass(frozen=True)
class _Piece:
    """A box of ``s``; ``arc`` the closed-form eigenvalues it holds, ``holds`` whether it holds an eigenvalue."""

    box: Box
    arc: CircleArc | None
    holds: bool

    def halves(self) -> tuple[_Piece, ...]:
        if self.arc is not None and self.arc.count > 1:
            return tuple(_Piece(a.box(), a, True) for a in self.arc.halves())
        b = self.box
        if b.re_hi - b.re_lo >= b.im_hi - b.im_lo:
            mid = (b.re_lo + b.re_hi) / 2
            return _Piece(Box(b.re_lo, mid, b.im_lo, b.im_hi), None, False), _Piece(Box(mid, b.re_hi, b.im_lo, b.im_hi), None, False)
        mid = (b.im_lo + b.im_hi) / 2
        return _Piece(Box(b.re_lo, b.re_hi, b.im_lo, mid), None, False), _Piece(Box(b.re_lo, b.re_hi, mid, b.im_hi), None, False)

    @property
    def sample(self) -> complex:
        """A point that the pieces cut from this one keep covering: the arc's middle eigenvalue, else the box centre."""
        a = self.arc
        if a is None:
            return box_centre(self.box)
        j = (a.first + a.last) // 2
        return complex(float(a.centre) - float(a.radius) * np.exp(2j * np.pi * j / a.size))

    @property
    def splittable(self) -> bool:
        """An arc of several eigenvalues, or a box wider than :data:`MIN_PIECE_WIDTH` (cutting
        a narrower one does not help a solver that fails on it)."""
        if self.arc is not None:
            return self.arc.count > 1
        return max(self.box.re_hi - self.box.re_lo, self.box.im_hi - self.box.im_lo) > MIN_PIECE_WIDTH


def _pieces(modes: list[Mode], real: bool) -> list[_Piece]:
    """Boxes holding every mode, each or its conjugate (a real family's gain is the same there),
    on the real axis when the spectrum is proved real."""
    out = []
    arcs: dict[tuple[Fraction, Fraction, int], list[tuple[int, int]]] = {}
    for mode in modes:
        if isinstance(mode.shape, CircleArc) and not real:
            for a in mode.shape.canonical():
                arcs.setdefault((a.centre, a.radius, a.size), []).append((a.first, a.last))
            continue
        if real or mode.exact is not None:
            lo, hi = Fraction(0), Fraction(0)
        else:  # the conjugates of the box's points with Im < 0 lie in the upper half
            lo, hi = (-mode.im_hi, -mode.im_lo) if mode.im_hi <= 0 else (max(mode.im_lo, Fraction(0)), max(mode.im_hi, -mode.im_lo))
        out.append(_Piece(Box(mode.re_lo, mode.re_hi, lo, hi), None, True))
    for (centre, radius, size), spans in arcs.items():  # conjugate arcs overlap: merge them
        spans.sort()
        merged = [list(spans[0])]
        for first, last in spans[1:]:
            if first <= merged[-1][1] + 1:
                merged[-1][1] = max(merged[-1][1], last)
            else:
                merged.append([first, last])
        out += [_Piece(a.box(), a, True) for a in (CircleArc(centre, radius, size, f, t) for f, t in merged)]
    return out


@dataclass(frozen=True)
class _Sup:
    """The rigorous sup of a family's gain over pieces: ``gamma`` (None if some piece is not
    certified), the pieces decided, the worst leaf, and why not."""

    gamma: Fraction | None
    pieces: int
    worst: BoxBound | None
    detail: str


def _sup_over(family: AffineFamily, pieces: list[_Piece]) -> _Sup:
    """Certify every piece, cutting the worst until it is within :data:`GAIN_TOLERANCE` of the best estimate."""
    heap: list[tuple[float, int, _Piece, BoxBound]] = []
    best = 0.0
    done = 0

    def push(piece: _Piece) -> BoxBound:
        nonlocal best, done
        bound = box_hinf_upper(family, piece.box)
        done += 1
        best = max(best, bound.estimate)
        key = -float(bound.gamma_upper) if bound.gamma_upper is not None else -math.inf  # certified: a bound
        heapq.heappush(heap, (key, done, piece, bound))
        return bound

    def hopeless(piece: _Piece, bound: BoxBound) -> bool:
        """Some piece always holds the sample, where the float loop is not Schur: no cut certifies it."""
        return not bound.certified and _radius(family, piece.sample) > 1 + 1e-9

    for piece in pieces:
        bound = push(piece)
        if hopeless(piece, bound):
            heap = [(-math.inf, done, piece, bound)]  # reported as the worst
            break
    while heap:
        _, _, piece, bound = heap[0]
        if bound.gamma_upper is not None and bound.gamma_upper <= (1 + GAIN_TOLERANCE) * Fraction(best):
            break
        if done + 2 > MAX_GAIN_PIECES or not piece.splittable or hopeless(piece, bound):
            break
        heapq.heappop(heap)
        for half in piece.halves():
            push(half)
    _, _, piece, worst = heap[0]
    if not worst.certified:
        z = box_centre(worst.box)
        at = (f"the box of s near {z.real:.6g}{z.imag:+.6g}j" if piece.arc is None else
              f"the box of {piece.arc.count} closed-form eigenvalue(s) around s = {piece.sample:.6g}")
        rho = _radius(family, piece.sample)
        return _Sup(None, done, worst, f"not certified on {at}, where the agents' loop M(s) has float spectral "
                    f"radius {rho:.6g} ({worst.detail}; {done} boxes)")
    return _Sup(worst.gamma_upper, done, worst, f"{done} boxes certified")


def _radius(family: AffineFamily, s: complex) -> float:
    """The float spectral radius of ``M(s)`` (a guide for where to stop, never a decision)."""
    return float(np.max(np.abs(np.linalg.eigvals(family.floats(s)[0]))))


def _witness(family: AffineFamily, pieces: list[_Piece]) -> tuple[Fraction, float, complex] | None:
    """A rigorous lower bound from the piece holding an eigenvalue with the largest float estimate
    (an arc halved down to one eigenvalue): ``(bound, frequency, s)``, or None."""
    holding = [p for p in pieces if p.holds]
    if not holding:
        return None
    sweeps = [family_sweep(family, box_centre(p.box)) for p in holding]
    for k in np.argsort([-sw.gamma_lower for sw in sweeps])[:WITNESS_TRIES]:  # a wide box may give no bound
        piece, sweep = holding[k], sweeps[k]
        while piece.arc is not None and piece.arc.count > 1:
            halves = piece.halves()
            found = [family_sweep(family, box_centre(h.box)) for h in halves]
            j = int(np.argmax([sw.gamma_lower for sw in found]))
            piece, sweep = halves[j], found[j]
        lower = witness_lower(family, piece.box, sweep.peak_frequency)
        if lower is not None:
            return lower, sweep.peak_frequency, box_centre(piece.box)
    return None


@dataclass(frozen=True)
class NetworkGain:
    """A rigorous bound on one l2 gain of the network from its per-agent systems.

    Attributes
    ----------
    system : str
        The input-output pair (as :func:`gain_systems` names it).
    status : Status
        ``PROVED`` when `gamma_upper` is certified, ``REFUTED`` when the gain is infinite, else ``INCONCLUSIVE``.
    gamma_upper : float or None
        The proved upper bound (rounded up to a float).
    gamma_lower : float or None
        A proved lower bound (rounded down), from `witness_frequency` and `witness_mode`.
    witness_frequency : float or None
    witness_mode : complex or None
        The centre of the box of ``s`` (holding an eigenvalue of ``Lhat``) that gave `gamma_lower`.
    bound : str
        Which bound: per-mode (normal or symmetrizable ``Lhat``) or small-gain (any ``Lhat``).
    pieces : int
        Boxes decided.
    detail : str
        How, or why not.
    pole : str or None
        For an infinite gain (``REFUTED``): the pole on or outside the unit circle, in words.
    """

    system: str
    status: Status
    gamma_upper: float | None
    gamma_lower: float | None
    witness_frequency: float | None
    witness_mode: complex | None
    bound: str
    pieces: int
    detail: str
    pole: str | None = None

    def evidence(self) -> dict[str, Any]:
        """The gain as a verdict's evidence entry."""
        mode = self.witness_mode
        if self.pole is not None:
            return _infinite(self.system, self.pole, "exact minimal polynomial of the consensus mode's block", self.detail)
        return {"system": self.system, "status": self.status.value, "gamma_upper": self.gamma_upper,
                "gamma_lower": self.gamma_lower, "witness_frequency": self.witness_frequency,
                "witness_mode": None if mode is None else {"re": mode.real, "im": mode.imag},
                "method": "per-agent systems on boxes of Laplacian modes (bounded real lemma at box corners, exact "
                          "check; lower bound by ball arithmetic)", "bound": self.bound, "pieces": self.pieces,
                "detail": self.detail}


def _sqrt_up(q: Fraction) -> Fraction:
    return ball_endpoints(arb(to_fmpq(q)).sqrt())[1]


def _norm_up(X: fmpq_mat) -> Fraction:
    """``||X||_2 <= sqrt(||X^T X||_inf)`` (the spectral radius is below any induced norm), exactly rounded up."""
    G = X.transpose() * X
    rows = [sum((abs(Fraction(int(G[i, j].p), int(G[i, j].q))) for j in range(G.ncols())), Fraction(0))
            for i in range(G.nrows())]
    return _sqrt_up(max(rows, default=Fraction(0)))


def _sparse_norm_up(rows: list[dict[int, Fraction]], diagonal: bool) -> Fraction:
    """``||L||_2 <= sqrt(||L||_1 ||L||_inf)`` of the sparse rows (without the diagonal unless `diagonal`)."""
    row_sums = [Fraction(0)] * len(rows)
    col_sums = [Fraction(0)] * len(rows)
    for i, row in enumerate(rows):
        for j, x in row.items():
            if diagonal or j != i:
                row_sums[i] += abs(x)
                col_sums[j] += abs(x)
    return _sqrt_up(max(row_sums) * max(col_sums))


def _is_zero(X: fmpq_mat) -> bool:
    return all(x == 0 for x in X.entries())


def _small_gain(agents: AgentSystems, channel: str, output: str, rows: list[dict[int, Fraction]]) -> tuple[Fraction | None, int, str]:
    """The bound valid for any ``Lhat``: with ``R = (zI - I kron M0 - diag(Lhat) kron M1)^-1``
    (block diagonal) and ``N = offdiag(Lhat) kron M1``, ``(zI - M)^-1 = (I - R N)^-1 R``, so
    ``||G|| <= (||C0|| + ||L|| ||C1||) (nu(E0) + ||L|| nu(E1)) / (1 - ||offdiag L|| nu(M1))``,
    ``nu(X) = sup ||(zI - M0 - l M1)^-1 X||_inf`` over the diagonal entries ``l = Lhat_ii``
    (each exactly, or the interval between the least and the largest when there are more
    than :data:`MAX_DIAGONAL_VALUES`), certified for ``|z| >= 1``, so the loop is Schur too."""
    diag = [row.get(i, Fraction(0)) for i, row in enumerate(rows)]
    values = sorted(set(diag))
    if len(values) <= MAX_DIAGONAL_VALUES:
        interval = [_Piece(Box(x, x, Fraction(0), Fraction(0)), None, False) for x in values]
    else:
        interval = [_Piece(Box(values[0], values[-1], Fraction(0), Fraction(0)), None, False)]
    (E0, E1), (C0, C1) = agents.inputs[channel], agents.outputs[output]
    n = agents.M0.nrows()
    nu: dict[str, Fraction] = {}
    done = 0
    for name, X in (("M1", agents.M1), ("E0", E0), ("E1", E1)):
        if _is_zero(X):
            nu[name] = Fraction(0)
            continue
        sup = _sup_over(AffineFamily(agents.M0, agents.M1, X, zeros(n, X.ncols()), eye(n), zeros(n, n)), interval)
        done += sup.pieces
        if sup.gamma is None:
            return None, done, f"small gain: the agents' loop is {sup.detail}"
        nu[name] = sup.gamma
    loop = _sparse_norm_up(rows, diagonal=False) * nu["M1"]
    if loop >= 1:
        return None, done, f"small gain fails: ||offdiag Lhat|| nu(M1) <= {float(loop):.4g} is not below 1"
    L = _sparse_norm_up(rows, diagonal=True)
    gamma = (_norm_up(C0) + L * _norm_up(C1)) * (nu["E0"] + L * nu["E1"]) / (1 - loop)
    return gamma, done, (f"small gain on the diagonal agents' loops ({len(values)} values of Lhat_ii in "
                         f"[{float(values[0]):.6g}, {float(values[-1]):.6g}]): ||offdiag Lhat|| nu(M1) <= {float(loop):.4g}")


def loop_rows(case: Case) -> list[dict[int, Fraction]]:
    """The exact sparse rows of :func:`verify.systems.loop_laplacian` (:func:`verify.spectrum.exact_rows`)."""
    if case.leader is None:
        return exact_rows(case.graph, np.arange(case.graph.n))
    return exact_rows(augmented_graph(case.graph, case.leader), np.arange(1, case.graph.n + 1))


def network_gains(case: Case) -> list[NetworkGain]:
    """Rigorous bounds on the gains of :func:`gain_systems` from the per-agent systems, for any size.

    With ``Lhat = V diag(lambda) V^-1`` the loop's transfer function from a channel on every
    agent is ``(V kron I) diag(G_lambda) (V^-1 kron I)`` (:class:`AgentSystems`), so
    ``||G|| <= kappa(V) max_lambda ||G_lambda||``; an attack on some agents only selects
    columns (a contraction), which keeps the bound. ``kappa`` is proved by
    :func:`laplacian_structure`; the maximum runs over the rigorous mode boxes of
    :func:`verify.spectrum.laplacian_modes` (plus the exact consensus mode 0 without a
    leader, which ``eps`` does not see) by :func:`verify.hinf_norm.box_hinf_upper`. A
    general ``Lhat`` takes the small-gain bound of :func:`_small_gain`. The lower bound holds
    for an attack on every agent: at an eigenvalue ``lambda`` with eigenvector ``v``,
    ``G (v kron u) = v kron G_lambda u``, bounded below on a box holding ``lambda`` by
    :func:`verify.hinf_norm.witness_lower`.

    Parameters
    ----------
    case : Case
    """
    rows = loop_rows(case)
    N = len(rows)
    structure = laplacian_structure(rows)
    graph = case.graph if case.leader is None else augmented_graph(case.graph, case.leader)
    spectrum = laplacian_modes(graph)
    modes = list(spectrum.modes)
    agents = agent_systems(case)
    expected = N - 1 if case.leader is None else N
    gains = []
    for channel, attacked in attack_inputs(case):
        for output in ("x - xhat", "eps"):
            name = f"{_label(channel, attacked, case.graph.n)} -> {output}"
            family = agents.family(channel, output)
            pieces = _pieces(modes, structure.real_spectrum)
            if case.leader is None and not (_is_zero(family.E0) or _is_zero(family.C0)):
                pieces.append(_Piece(Box(*(Fraction(0),) * 4), None, True))  # the consensus mode, eigenvector 1
            witness = _witness(family, pieces) if len(set(attacked)) == N else None
            lower = None if witness is None else _float_down(witness[0])
            wf, ws = (None, None) if witness is None else (witness[1], witness[2])
            consensus = case.leader is None and len(set(attacked)) == N and not (_is_zero(family.E0)
                                                                               or _is_zero(family.C0))
            poles = circle_roots(agents.M0, start=family.E0, C=family.C0) if consensus else ()
            if poles:  # G (1 kron u) = 1 kron G_0 u exactly (Lhat 1 = 0): G_0's pole is G's
                gains.append(NetworkGain(name, Status.REFUTED, None, None, None, 0j, "infinite", 0,
                                         "the consensus mode's block has a pole on or outside the unit circle that "
                                         "the attack on every agent reaches and the output sees (exact; "
                                         "G (1 kron u) = 1 kron G_0 u since Lhat 1 = 0)", describe_root(poles[0])))
                continue
            if spectrum.count != expected:
                gains.append(NetworkGain(name, Status.INCONCLUSIVE, None, lower, wf, ws, "none", 0,
                                         f"the mode boxes hold {spectrum.count} eigenvalues, not {expected}"))
                continue
            if structure.kappa_squared is not None:
                sup = _sup_over(family, pieces)
                bound = f"per-mode, kappa(V) <= sqrt({structure.kappa_squared}): {structure.detail}"
                gamma = None if sup.gamma is None else _sqrt_up(structure.kappa_squared) * sup.gamma
                done, detail = sup.pieces, sup.detail
            else:
                bound = f"small gain (any Lhat; {structure.detail})"
                gamma, done, detail = _small_gain(agents, channel, output, rows)
            if len(set(attacked)) < N:
                detail += f"; the attack on {len(attacked)} of {N} agents selects inputs (||S|| <= 1), no modal lower bound"
            status = Status.INCONCLUSIVE if gamma is None else Status.PROVED
            gains.append(NetworkGain(name, status, None if gamma is None else _float_up(gamma), lower, wf, ws, bound, done,
                                     detail))
    return gains
