"""The simulator's cross-check of the exact long-run decisions: a second route, not part of the trusted base.

:mod:`verify.response` decides, exactly, how an output of an attacked loop behaves in the
long run; this module runs the same case in the reference simulator (:func:`sim.simulate`,
floating point) and classifies the same output's trend from two windows of the run
(:func:`simulated_behaviour`, :func:`simulated_resilient_behaviour`). :func:`agrees` compares
one exact decision with one simulated trend, and :func:`cross_check` every
:class:`verify.response.Decision` a refutation rests on. A disagreement makes the campaign
report the refutation ``inconclusive`` (:func:`theorems.campaign.confirm`); an agreement
adds ``"simulation agrees"`` to its basis. Nothing here ever decides a status: floats
propose and cross-check, the exact route decides.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from flint import fmpq_mat

from sim import Attack, Case, Signal, simulate
from verify.exact import to_float
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, UNDECIDED, Behaviour, LongRun
from verify.response import Decision, ResilientDecision, standard
from verify.systems import loop_laplacian, resilient_loop


def _floats(C: Any) -> np.ndarray:
    """An exact matrix (:func:`verify.exact.to_float`) or anything array-like as a 2-D float array."""
    return to_float(C) if isinstance(C, fmpq_mat) else np.atleast_2d(np.asarray(C, dtype=float))

# ----------------------------------------------------------------- simulator cross-check

#: Shortest and longest horizon (steps after the latest start) of a cross-check run;
#: a case needing more than :data:`SIM_MAX_STEPS` to tell is simulated as UNDECIDED.
SIM_MIN_STEPS = 1024
SIM_MAX_STEPS = 16384
#: Every transient has decayed by :data:`SETTLE_FACTOR` when the first window opens
#: (the slowest stable mode's ``rho^k``, times :data:`SETTLE_MARGIN` for polynomial factors).
SETTLE_FACTOR = 1e-3
SETTLE_MARGIN = 2.0
#: Float eigenvalues with ``||lambda| - 1|`` below this are on the unit circle.
MARGINAL_TOLERANCE = 1e-6
#: Two unit-circle eigenvalues (of the loop or a generator) closer than this (radians) are one.
SAME_ANGLE = 1e-9
#: The first window spans at least this many radians of the slowest beat between two persistent
#: frequencies (so a window's RMS is within about 10 % of the mean power); a sinusoid within
#: float distance of a loop eigenvalue (a near-resonance) can never be told apart.
BEAT_RADIANS = 20.0
#: ``y`` is zero when its peak is below this, relative to the inputs and the output's size.
ZERO_OUTPUT = 1e-10
#: ``y`` converges when its peak over the last window is below this fraction of its peak.
CONVERGED_RATIO = 1e-8
#: ``y`` grows when its RMS over the last window is at least this multiple of the first's:
#: about 16 for a linear (resonant) growth, 4 for a random walk, 1 for a bounded output.
GROWTH_RATIO = 2.0
#: Random attacks are simulated apart, this many times with independent seeds (the first the
#: case's own), and the mean square over the runs is what grows or not.
NOISE_REPLICAS = 8
#: The window fractions of the horizon ``T``: first ``[T/32, T/16)``, last ``[T/2, T]``.
_FIRST, _LAST = (32, 16), 2
#: A state norm beyond which the run is cut (its squares would overflow).
STATE_LIMIT = 1e100
#: An output within this many machine epsilons of ||C|| ||x(k)|| is rounding noise ...
ROUNDING_FLOOR = 1e6
#: ... once the state has grown by this factor from the early window to the late one.
STATE_GROWTH = 1e6
_SEED_STRIDE = 2**32


@dataclass(frozen=True)
class Trend:
    """What one set of runs (the deterministic part, or the random part's replicas) showed.

    Attributes
    ----------
    behaviour : Behaviour
        CONVERGES, BOUNDED, UNBOUNDED (or UNDECIDED when the horizon cannot tell).
    steps : int
        Steps simulated (0 when not simulated).
    start : int
        The latest start of the run's attacks: the windows are counted from it.
    early, late : float
        RMS of ``|y(k)|`` (mean square over replicas) over the first and the last window.
    late_peak, peak : float
        Largest ``|y(k)|`` over the last window and over the whole run.
    growth : float
        ``late / early`` (``inf`` when ``early`` is 0 and ``late`` is not, 1 when both are).
    """

    behaviour: Behaviour
    steps: int
    start: int
    early: float
    late: float
    late_peak: float
    peak: float
    growth: float


@dataclass(frozen=True)
class SimulatedBehaviour:
    """The long-run behaviour of ``y = C x`` seen by the reference simulator.

    Attributes
    ----------
    behaviour : Behaviour
        The larger of the two parts' behaviours (the random part is independent of the
        rest, so nothing cancels it), or UNDECIDED when a part is.
    steps : int
        Longest run simulated.
    deterministic, noise : Trend or None
        The run without the random tables (from ``x0``), and the random tables' replicas
        (from rest); None when the part is absent (identically zero).
    """

    behaviour: Behaviour
    steps: int
    deterministic: Trend | None
    noise: Trend | None


def _circle_distance(a: float, b: float) -> float:
    return abs(math.remainder(a - b, 2 * math.pi))


def _horizon(loop: np.ndarray, attacks: Sequence[Attack]) -> int | None:
    """Steps after the latest start to tell the trend (see the constants), or None beyond the cap."""
    eig = list(np.linalg.eigvals(loop))
    algebraic: list[float] = []
    sines: list[float] = []
    for atk in attacks:
        s = atk.signal
        if s.kind == "imp":
            assert s.W is not None, "an imp signal has its W"
            eig += list(np.linalg.eigvals(s.W))
        elif s.kind == "const" or (s.kind == "sin" and s.frequency == 0):
            algebraic.append(0.0)
        elif s.kind == "sin":
            sines += [s.frequency, -s.frequency]
    algebraic += [float(np.angle(z)) for z in eig if abs(abs(z) - 1) <= MARGINAL_TOLERANCE]
    rho = max((abs(z) for z in eig if abs(z) < 1 - MARGINAL_TOLERANCE), default=0.0)
    settle = SETTLE_MARGIN * math.log(SETTLE_FACTOR) / math.log(rho) if rho > 0 else float(loop.shape[0])
    need = _FIRST[0] * settle
    points = [(a, False) for a in algebraic] + [(w, True) for w in sorted(set(sines))]
    gaps = [
        _circle_distance(a, b)
        for i, (a, sa) in enumerate(points)
        for b, sb in points[i + 1:]
        if sa or sb or _circle_distance(a, b) > SAME_ANGLE
    ]
    if gaps:
        gap = min(gaps)
        need = max(need, math.inf if gap == 0 else _FIRST[0] * BEAT_RADIANS / gap)
    if not need <= SIM_MAX_STEPS:  # beyond the cap, or infinite (a sinusoid at a loop eigenvalue's own angle)
        return None
    return max(SIM_MIN_STEPS, math.ceil(need))


def _run(case: Case, attacks: Sequence[Attack], x0: np.ndarray, steps: int) -> np.ndarray:
    """States (followers' errors to the leader, if any) at k = 0..steps, stacked: ``(steps + 1, N n)``."""
    leader = case.leader
    if leader is not None:  # the errors do not depend on the leader's state or its reference r(k)
        leader = replace(leader, x0=np.zeros(case.model.n), reference=Signal("const", case.model.m, amplitude=0.0))
    run = replace(case.run, steps=steps, x0=x0, xhat0=x0, record=("x",), record_every=1)
    trajectory = simulate(replace(case, attacks=tuple(attacks), leader=leader, run=run))
    assert trajectory.x is not None, "the run records x"
    X = trajectory.x.reshape(steps + 1, -1)
    if trajectory.x_leader is not None:
        X = X - np.tile(trajectory.x_leader, case.graph.n)
    return X


def _trend(runs: list[np.ndarray], Cf: np.ndarray, start: int, scale: float) -> Trend:
    """Classify ``y = Cf x`` over the runs (see the constants).

    Floats cannot resolve an output far below the state it is computed from: rounding puts
    an error of about ``eps ||C|| ||x(k)||`` on it each step. Where the state grows (an
    unstable ``A`` on the consensus direction), the run is cut where the state passes
    :data:`STATE_LIMIT`, and once the state has grown by :data:`STATE_GROWTH`, an output
    that stays within :data:`ROUNDING_FLOOR` machine epsilons of it is undecided, neither
    converging nor growing.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        state = np.max([np.sqrt(np.sum(X**2, axis=1)) for X in runs], axis=0)
    bad = np.flatnonzero(~np.isfinite(state) | (state > STATE_LIMIT))
    if bad.size:
        runs = [X[: bad[0]] for X in runs]
        state = state[: bad[0]]
    steps = runs[0].shape[0] - 1
    horizon = steps - start
    if horizon < 2 * _FIRST[0]:
        return _undecided(start)
    squares = np.array([np.sum((X @ Cf.T) ** 2, axis=1) for X in runs])
    mean, top = squares.mean(axis=0), np.sqrt(squares.max(axis=0))
    a, b, c = start + horizon // _FIRST[0], start + horizon // _FIRST[1], start + horizon // _LAST
    early, late = float(np.sqrt(mean[a:b].mean())), float(np.sqrt(mean[c:].mean()))
    late_peak, peak = float(top[c:].max()), float(top.max())
    growth = late / early if early > 0 else (math.inf if late > 0 else 1.0)
    noise = ROUNDING_FLOOR * np.finfo(float).eps * float(np.linalg.norm(Cf, 2)) * float(state[c:].max())
    state_grew = float(state[c:].max()) > STATE_GROWTH * max(float(state[a:b].max()), np.finfo(float).tiny)
    if state_grew and late_peak <= noise:
        behaviour = UNDECIDED  # at the rounding level of a state too large to resolve it
    elif peak <= ZERO_OUTPUT * scale or late_peak <= CONVERGED_RATIO * peak:
        behaviour = CONVERGES
    elif growth >= GROWTH_RATIO:
        behaviour = UNBOUNDED
    else:
        behaviour = BOUNDED
    return Trend(behaviour, steps, start, early, late, late_peak, peak, growth)


def _undecided(start: int) -> Trend:
    return Trend(UNDECIDED, 0, start, math.nan, math.nan, math.nan, math.nan, math.nan)


def _replica(atk: Attack, r: int) -> Attack:
    return replace(atk, signal=replace(atk.signal, seed=atk.signal.seed + r * _SEED_STRIDE))


def simulated_behaviours(
    case: Case, outputs: Sequence[Any], from_rest: bool, steps: int | None = None
) -> tuple[SimulatedBehaviour, ...]:
    """:func:`simulated_behaviour` for several outputs, from the same runs.

    Parameters
    ----------
    case : Case
    outputs : sequence of fmpq_mat or array_like
        Output matrices ``C`` over the stacked state.
    from_rest : bool
    steps : int, optional
        Steps of every run (default: a horizon from the case, see :func:`simulated_behaviour`).

    Returns
    -------
    tuple of SimulatedBehaviour
        One per output, in order.
    """
    if case.design.compensator is not None:
        raise ValueError("simulated_behaviours models the standard protocol; found a [compensator] (remove it)")
    if case.leader is not None and case.leader.relay != "network":
        raise ValueError(f'leader.relay is {case.leader.relay!r}; expected "network" (the errors to the leader '
                         "then obey the leaderless equations that attack_response decides)")
    N, n = case.graph.n, case.model.n
    loop = to_float(standard(case).M)
    Cs = [_floats(C) for C in outputs]
    for C in Cs:
        if C.shape[1] != N * n:
            raise ValueError(f"an output has {C.shape[1]} columns; expected {N * n} (N agents x n states)")
    x0 = np.zeros((N, n)) if from_rest else np.random.default_rng(case.run.seed).standard_normal((N, n))

    def run(attacks: list[Attack], total: int, noise: bool) -> np.ndarray:
        return _run(case, attacks, np.zeros((N, n)) if noise else x0, total)

    return _simulate_parts(case, Cs, loop, steps, run, free=not from_rest)


def _simulate_parts(case: Case, Cs: list[np.ndarray], loop: np.ndarray, steps: int | None,
                    run: Any, free: bool = False, not_before: int = 0,
                    adjust: Any = None) -> tuple[SimulatedBehaviour, ...]:
    """The trends of the outputs: deterministic tables in one run, random ones in replicas.

    ``run(attacks, total_steps, noise)`` simulates; ``free``: the deterministic part runs
    even without tables (a free initial state); ``not_before``: the windows start no
    earlier (a compensator's start); ``adjust(runs, C, trend, scale)`` may revise a trend.
    """
    deterministic = [a for a in case.attacks if a.signal.kind != "random"]
    random = [a for a in case.attacks if a.signal.kind == "random"]
    size = max([1.0] + [abs(a.signal.amplitude) for a in case.attacks])
    trends: list[list[Trend | None]] = [[None, None] for _ in Cs]
    longest = 0
    for part, attacks in enumerate((deterministic, random)):
        if not attacks and (part == 1 or not free):
            continue  # identically zero
        start = max([a.signal.start for a in attacks] + [not_before])
        horizon = steps - start if steps is not None else _horizon(loop, attacks)
        if horizon is None:
            for t in trends:
                t[part] = _undecided(start)
            continue
        if horizon < _FIRST[0]:
            raise ValueError(f"steps is {steps}; expected at least {start + _FIRST[0]} (the latest start + {_FIRST[0]})")
        if part == 0:
            runs = [run(attacks, start + horizon, False)]
        else:
            runs = [run([_replica(a, r) for a in attacks], start + horizon, True) for r in range(NOISE_REPLICAS)]
        longest = max(longest, start + horizon)
        for t, C in zip(trends, Cs):
            scale = size * max(1.0, float(np.abs(C).max()))
            trend = _trend(runs, C, start, scale)
            t[part] = adjust(runs, C, trend, scale) if adjust is not None else trend
    out = []
    for det, noise in trends:
        found = [t.behaviour for t in (det, noise) if t is not None]
        if UNDECIDED in found:
            behaviour = UNDECIDED
        else:
            behaviour = max(found, key=(CONVERGES, BOUNDED, UNBOUNDED).index, default=CONVERGES)
        out.append(SimulatedBehaviour(behaviour, longest, det, noise))
    return tuple(out)


def simulated_behaviour(case: Case, C: Any, from_rest: bool, steps: int | None = None) -> SimulatedBehaviour:
    """The trend of ``y = C x`` in the reference simulator (:func:`sim.simulate`): a cross-check.

    From rest (``x0 = xhat0 = 0``) the state is exactly the attacks' effect; otherwise
    ``x0`` is drawn from the case's seed. With a leader, its state and reference are set
    to zero (the followers' errors do not depend on them) and ``x`` is the errors. The
    deterministic tables run once; the random tables run apart, :data:`NOISE_REPLICAS`
    times with independent seeds (tables sharing a seed keep sharing it). Each part runs
    for a horizon after its latest start that lets the slowest stable mode settle and
    the slowest beat between persistent frequencies average out (see the constants; at
    least :data:`SIM_MIN_STEPS`, at most :data:`SIM_MAX_STEPS`, else UNDECIDED), and its
    output is classified from two windows: zero, or converged (:data:`CONVERGED_RATIO`);
    growing (:data:`GROWTH_RATIO`: polynomial, exponential or random-walk growth); else
    bounded.

    Parameters
    ----------
    case : Case
        A standard-protocol case (no compensator), with or without a leader
        (``relay = "network"``).
    C : fmpq_mat or array_like
        Output rows over the stacked state (agent-major), as for :func:`verify.response.attack_response`.
    from_rest : bool
        As for :func:`verify.response.attack_response`.
    steps : int, optional
        Steps of each run instead of the computed horizon.

    Returns
    -------
    SimulatedBehaviour

    Raises
    ------
    ValueError
        With a compensator, a leader relaying to its listeners only, an output of the
        wrong width, or ``steps`` too short for the windows.
    """
    return simulated_behaviours(case, [C], from_rest, steps)[0]


def agrees(exact: LongRun | Behaviour, simulated: SimulatedBehaviour) -> bool:
    """Whether a decided exact behaviour and a decided simulated one are the same.

    Parameters
    ----------
    exact : LongRun or Behaviour
        :func:`verify.response.attack_response`'s result, or its ``behaviour``.
    simulated : SimulatedBehaviour

    Returns
    -------
    bool
        False when either is UNDECIDED.
    """
    behaviour = exact.behaviour if isinstance(exact, LongRun) else exact
    return behaviour != UNDECIDED and behaviour == simulated.behaviour



@dataclass(frozen=True)
class CrossCheck:
    """The simulator against a conclusion's exact decisions.

    ``disagreements`` lists the decisions the simulation contradicts (both sides named);
    ``untold`` those it could not tell (a near-resonant sinusoid, a horizon too short).
    """

    agreed: int
    disagreements: tuple[str, ...]
    untold: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"agreed": self.agreed, "disagreements": list(self.disagreements), "untold": list(self.untold)}


def _compare(decisions: Sequence[Decision], sims: Sequence[SimulatedBehaviour], agreed: list[str], bad: list[str],
             untold: list[str]) -> None:
    for d, sim in zip(decisions, sims):
        if sim.behaviour == UNDECIDED or d.behaviour == UNDECIDED:
            untold.append(f"{d.label}: exact {d.behaviour}, simulated {sim.behaviour}")
        elif agrees(d.behaviour, sim):
            agreed.append(d.label)
        else:
            bad.append(f"{d.label}: exact {d.behaviour}, simulated {sim.behaviour} over {sim.steps} steps")


def cross_check(case: Case, decisions: Sequence[Decision]) -> CrossCheck:
    """Simulate the case and compare every decision with the simulated trend of its output.

    A :class:`verify.response.ResilientDecision` is simulated under the resilient protocol
    (:func:`simulated_resilient_behaviours`), every other :class:`verify.response.Decision` under the
    standard one (:func:`simulated_behaviours`).
    """
    agreed: list[str] = []
    bad: list[str] = []
    untold: list[str] = []
    standard = [d for d in decisions if not isinstance(d, ResilientDecision)]
    for from_rest in (True, False):
        group = [d for d in standard if d.from_rest == from_rest]
        if group:
            _compare(group, simulated_behaviours(case, [d.C for d in group], from_rest), agreed, bad, untold)
    resilient = [d for d in decisions if isinstance(d, ResilientDecision)]
    if resilient:
        _compare(resilient, simulated_resilient_behaviours(case, [d.C for d in resilient]), agreed, bad, untold)
    return CrossCheck(len(agreed), tuple(bad), tuple(untold))


def _run_resilient(case: Case, attacks: Sequence[Attack], steps: int) -> np.ndarray:
    """``x - xhat`` from rest at k = 0..steps, stacked: ``(steps + 1, N n)``."""
    leader = case.leader
    if leader is not None:  # x - xhat does not depend on the leader (u_0 enters x and xhat alike)
        leader = replace(leader, x0=np.zeros(case.model.n), reference=Signal("const", case.model.m, amplitude=0.0))
    zero = np.zeros((case.graph.n, case.model.n))
    run = replace(case.run, steps=steps, x0=zero, xhat0=zero, record=("x", "xhat"), record_every=1)
    trajectory = simulate(replace(case, attacks=tuple(attacks), leader=leader, run=run))
    assert trajectory.x is not None and trajectory.xhat is not None, "the run records x and xhat"
    return (trajectory.x - trajectory.xhat).reshape(steps + 1, -1)


def _grew_from_rounding(runs: list[np.ndarray], Cf: np.ndarray, trend: Trend, scale: float) -> bool:
    """Whether an exponential growth in ``runs`` starts from below ``ZERO_OUTPUT * scale`` at ``trend.start``.

    The rate is read over the last window (up to the last finite, nonzero step of the
    RMS over the runs) and the growth is extrapolated back to the start; an attack that
    reaches an unstable mode starts it at the attack's own size, a float rounding at
    about the unit roundoff.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        size = np.sqrt(np.array([np.sum((X @ Cf.T) ** 2, axis=1) for X in runs]).mean(axis=0))
    ok = np.flatnonzero(np.isfinite(size) & (size > 0))
    ok = ok[ok > trend.start]
    if ok.size < 2:
        return False
    k2 = int(ok[-1])
    k1 = int(ok[max(0, int(np.searchsorted(ok, trend.start + (k2 - trend.start) // _LAST)))]) if k2 > trend.start else k2
    if k1 >= k2 or size[k2] <= size[k1]:
        return False
    rate = math.log(size[k2] / size[k1]) / (k2 - k1)
    return math.log(size[k2]) - rate * (k2 - trend.start) < math.log(ZERO_OUTPUT * scale)


def simulated_resilient_behaviours(
    case: Case, outputs: Sequence[Any] | None = None, steps: int | None = None
) -> tuple[SimulatedBehaviour, ...]:
    """The trend of ``y = C (x - xhat)`` in the reference simulator, for a compensated case.

    As :func:`simulated_behaviours` (same horizon rule on the resilient loop, same windows,
    thresholds and random replicas), from rest: ``x0 = xhat0 = 0``, so ``x - xhat`` is
    exactly the attacks' effect. The windows are counted from the latest of the part's
    attack starts and the compensator's ``start`` (before it the standard protocol runs).
    When the float loop has an eigenvalue outside the unit circle, a growing run whose
    growth, extrapolated back to that start at its own late rate, began below
    :data:`ZERO_OUTPUT` times the inputs' size grew from rounding errors, which excite a
    mode the attacks may not reach exactly: that trend is UNDECIDED (see
    :func:`_grew_from_rounding`).

    Parameters
    ----------
    case : Case
        A case with a ``[compensator]``.
    outputs : sequence of fmpq_mat or array_like, optional
        Rows over ``x - xhat`` (``N n`` columns); default one output, the identity.
    steps : int, optional
        Steps of every run instead of the computed horizon.

    Raises
    ------
    ValueError
        Without a compensator, with an output of the wrong width, or ``steps`` too short.
    """
    comp = case.design.compensator
    if comp is None:
        raise ValueError("simulated_resilient_behaviours needs a [compensator]; use simulated_behaviours")
    Nn = case.graph.n * case.model.n
    Cs = [np.eye(Nn)] if outputs is None else [_floats(C) for C in outputs]
    for C in Cs:
        if C.shape[1] != Nn:
            raise ValueError(f"an output has {C.shape[1]} columns; expected {Nn} (x - xhat: N agents x n states)")
    loop = to_float(resilient_loop(case.design, loop_laplacian(case)).M)
    unstable = bool(np.any(np.abs(np.linalg.eigvals(loop)) > 1 + MARGINAL_TOLERANCE))

    def run(attacks: list[Attack], total: int, noise: bool) -> np.ndarray:
        return _run_resilient(case, attacks, total)

    def adjust(runs: list[np.ndarray], C: np.ndarray, trend: Trend, scale: float) -> Trend:
        if trend.behaviour == UNBOUNDED and unstable and _grew_from_rounding(runs, C, trend, scale):
            return replace(trend, behaviour=UNDECIDED)
        return trend

    return _simulate_parts(case, Cs, loop, steps, run, not_before=comp.start, adjust=adjust)


def simulated_resilient_behaviour(case: Case, C: Any = None, steps: int | None = None) -> SimulatedBehaviour:
    """:func:`simulated_resilient_behaviours` for one output (default ``x - xhat`` itself)."""
    return simulated_resilient_behaviours(case, None if C is None else [C], steps)[0]
