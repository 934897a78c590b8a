"""The attacked standard protocol as an exact linear system with its attack generator.

``x(k+1) = A_c x(k) + (I kron B) f(k)`` (eqs. 13-14): an actuator attack enters as
``(e_a kron B) u^a``, a sensor attack as ``-c (Lhat e_a kron BK) x^a``. The error to the
attack-free run, ``e = x - xhat`` (same initial state), obeys the same equation from
``e(0) = 0``. The loops are :mod:`verify.systems`'s, built once, exactly, from the design's
values as written and the exact ``Lhat`` (pinned with a leader), so structural eigenvalues
(A's own, on the consensus direction) stay exact; :mod:`verify.longrun` then decides, for
any number of ``[[attack]]`` tables (:func:`attack_response`, and :func:`resilient_response`
for the resilient protocol). :func:`simulated_behaviour` classifies the same output's trend
in the reference simulator, and :func:`agrees` compares the two.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq_mat

from sim import Attack, Case, Signal, simulate
from verify import to_fmpq_mat
from verify.exact import block_diagonal, eye, hstack, kron, submatrix, to_float, to_fmpq, vstack, zeros
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, UNDECIDED, Behaviour, LongRun, Sinusoid, superposed_response
from verify.systems import Loop, design_values, loop_laplacian, resilient_loop, standard_loop


#: The standard loop of each live Case object (:func:`standard`): a check decides several outputs of one case.
_LOOPS: weakref.WeakKeyDictionary[Case, Loop] = weakref.WeakKeyDictionary()


def standard(case: Case, lhat: fmpq_mat | None = None) -> Loop:
    """The case's standard protocol (3) under attack (:func:`verify.systems.standard_loop`), built once per
    Case object (remembered while it lives; a Case is immutable); ``lhat``: the case's
    :func:`verify.systems.loop_laplacian` when the caller has it already.

    On :func:`verify.systems.loop_laplacian`: with a leader whose input reaches every
    follower (``relay = "network"``), the followers' errors to the leader, ``x_i - x_0``,
    obey the leaderless equations with the pinned Laplacian; every function here then
    describes those errors.
    """
    loop = _LOOPS.get(case)
    if loop is None:
        loop = _LOOPS[case] = standard_loop(case.design, loop_laplacian(case) if lhat is None else lhat)
    return loop


def agent_output(case: Case, i: int) -> fmpq_mat:
    """``C`` selecting agent ``i``'s state (0-based): its rows of the loop's ``C_state``."""
    n = case.model.n
    return submatrix(eye(case.graph.n * n), rows=range(i * n, (i + 1) * n))


def error_outputs(case: Case) -> fmpq_mat:
    """Rows of the local errors ``eps_i`` (eq. 2): ``-(Lhat kron I) x``, the loop's ``C_eps``."""
    return standard(case).C_eps


def edge_differences(case: Case) -> fmpq_mat:
    """Rows ``x_i - x_j`` for every edge ``j -> i``: ``Gamma(k) -> 0`` (eq. d71) iff these do."""
    recv, send, _ = case.graph.edge_arrays
    N = case.graph.n
    rows = fmpq_mat([[1 if a == i else -1 if a == j else 0 for a in range(N)] for i, j in zip(recv, send)])
    return kron(rows, eye(case.model.n))


def _floats(C: Any) -> np.ndarray:
    """An exact matrix (:func:`verify.exact.to_float`) or anything array-like as a 2-D float array."""
    return to_float(C) if isinstance(C, fmpq_mat) else np.atleast_2d(np.asarray(C, dtype=float))


@dataclass(frozen=True)
class _Exosystem:
    """One const or imp table: ``f(k) = E w(k)``, ``w(k+1) = W w(k)``, ``w(start) = w0``."""

    E: fmpq_mat
    W: fmpq_mat
    w0: fmpq_mat
    start: int


@dataclass(frozen=True)
class ExactSignal:
    """A signal's values as written (:class:`sim.Signal`'s ``*_exact`` fields), as exact rationals.

    A field the Signal does not carry exactly (a float from the Python API) is the float's
    exact binary value; the default vector is all ones.

    Attributes
    ----------
    amplitude, frequency, phase : Fraction
    vector : fmpq_mat
        ``amplitude * vector`` as one column (const and sin).
    W, f0, C : fmpq_mat or None
        The imp generator, its initial state and output (``C`` the identity when not given,
        times ``amplitude``); None for the other kinds.
    """

    amplitude: Fraction
    frequency: Fraction
    phase: Fraction
    vector: fmpq_mat
    W: fmpq_mat | None
    f0: fmpq_mat | None
    C: fmpq_mat | None


def _number(exact: Fraction | None, value: float) -> Fraction:
    return exact if exact is not None else Fraction(value)


def _matrix(exact: Any, value: Any, name: str) -> fmpq_mat:
    return to_fmpq_mat([list(row) for row in exact] if exact is not None else np.atleast_2d(value), name)


def exact_signal(s: Signal) -> ExactSignal:
    """The exact values of ``s`` that every long-run decision reads (see :class:`ExactSignal`)."""
    amp = _number(s.amplitude_exact, s.amplitude)
    if s.vector_exact is not None:
        vec = [[x] for x in s.vector_exact]
    else:
        vec = np.ones((s.dim, 1)) if s.vector is None else np.asarray(s.vector, dtype=float).reshape(-1, 1)
    W = f0 = C = None
    if s.kind == "imp":
        W = _matrix(s.W_exact, s.W, "W")
        f0 = _matrix(None if s.f0_exact is None else [[x] for x in s.f0_exact], np.reshape(s.f0, (-1, 1)), "f0")
        C = (eye(W.nrows()) if s.C is None else _matrix(s.C_exact, s.C, "C")) * to_fmpq(amp)
    return ExactSignal(amp, _number(s.frequency_exact, s.frequency), _number(s.phase_exact, s.phase),
                        to_fmpq_mat(vec, "vector") * to_fmpq(amp), W, f0, C)


def _injection(loop: Loop, atk: Attack, direction: fmpq_mat) -> fmpq_mat:
    """The column one unit of the table's attack along ``direction`` (exact) adds to the loop's state."""
    return loop.injection(atk.channel, atk.agents, direction)


def _exosystem(loop: Loop, atk: Attack) -> _Exosystem:
    """A const (or frequency-0 sin, without its factor ``sin(phase)``) or imp table's exosystem on the loop,
    from the table's exact values."""
    s = atk.signal
    x = exact_signal(s)
    if x.W is not None:
        E = hstack([_injection(loop, atk, submatrix(x.C, cols=[j])) for j in range(x.C.ncols())])
        return _Exosystem(E, x.W, x.f0, s.start)
    return _Exosystem(_injection(loop, atk, x.vector), eye(1), eye(1), s.start)


def _noise_columns(loop: Loop, tables: list[Attack]) -> fmpq_mat | None:
    """Columns on the loop of the independent random sources: one per draw of each seed's stream.

    ``Signal.stream`` draws ``rows x dim`` values per step from ``(seed, k)``, so tables
    with the same seed share their first draws (the same numbers, in row-major order):
    they are one source, and their columns add. Each column carries the table's exact
    amplitude.
    """
    sources: dict[int, dict[int, fmpq_mat]] = {}
    for atk in tables:
        s = atk.signal
        amp = to_fmpq(exact_signal(s).amplitude)
        draws = sources.setdefault(s.seed, {})
        for row, agent in enumerate(atk.agents):
            one = replace(atk, agents=(agent,))
            for j in range(s.dim):
                col = _injection(loop, one, submatrix(eye(s.dim), cols=[j]) * amp)
                p = row * s.dim + j
                draws[p] = draws[p] + col if p in draws else col
    columns = [col for draws in sources.values() for col in draws.values()]
    return hstack(columns) if columns else None


def attack_response(case: Case, C: fmpq_mat, from_rest: bool) -> LongRun:
    """Behaviour of ``y = C x`` under every ``[[attack]]`` table of the case (or none).

    Each table keeps its own signal, channel, agents and start. ``const`` and ``imp``
    tables form one block-diagonal exact exosystem (const: ``W = [1]``); from rest, the
    exact rational state (loop and generators) is propagated to the latest of their
    starts, and decided from there. ``sin`` tables are sinusoidal inputs and ``random``
    tables arbitrary bounded inputs (one independent source per seed, see
    :func:`_noise_columns`); :func:`verify.longrun.superposed_response` combines the
    parts, and answers UNDECIDED where it cannot prove the combination (a shared root
    whose coefficients might cancel, a steady state not proved nonzero, an undecided
    modulus).

    Parameters
    ----------
    case : Case
        A standard-protocol case (the compensator, if any, is not modelled), with or
        without a leader (then ``x`` is the followers' errors to the leader).
    C : fmpq_mat
        Output rows over the stacked state ``x`` (agent-major).
    from_rest : bool
        The error to the attack-free run (``e(0) = 0``); otherwise every initial state is
        allowed, and the worst behaviour over them is returned.

    Returns
    -------
    LongRun
        ``sin`` tables with frequency 0 are the constants ``amplitude sin(phase) vector``,
        transcendental unless zero: alone among the const and imp tables they are decided
        (the behaviour does not depend on a nonzero scale), else UNDECIDED.
    """
    loop = standard(case)
    M = loop.M
    n = M.nrows()
    exos: list[_Exosystem] = []
    sinusoids: list[Sinusoid] = []
    constant_sines: list[Attack] = []
    random: list[Attack] = []
    for atk in case.attacks:
        s = atk.signal
        if s.kind in ("const", "imp"):
            exos.append(_exosystem(loop, atk))
        elif s.kind == "random":
            random.append(atk)
        else:
            x = exact_signal(s)
            if x.frequency != 0:
                sinusoids.append(Sinusoid(_injection(loop, atk, x.vector), x.frequency, x.phase, s.start))
            elif x.amplitude != 0 and x.phase != 0:
                constant_sines.append(atk)
    if constant_sines:
        if exos or len(constant_sines) > 1:
            return LongRun(UNDECIDED, (), 0, "constant sin tables (frequency 0) with transcendental values "
                           "beside other constant or imp tables: a cancellation cannot be excluded exactly")
        exos.append(_exosystem(loop, constant_sines[0]))
    noise = _noise_columns(loop, random)
    if not exos:
        return superposed_response(M, C, fmpq_mat(n, 1) if from_rest else None, sinusoids=sinusoids, noise=noise)
    latest = max(e.start for e in exos)
    x = fmpq_mat(n, 1)
    earlier: list[fmpq_mat] = []
    w: list[fmpq_mat | None] = [None] * len(exos)
    for k in range(latest + 1):
        w = [e.w0 if e.start == k else state for e, state in zip(exos, w)]
        if k == latest:
            break
        if from_rest:
            earlier.append(x)
            x = M * x
            for e, state in zip(exos, w):
                if state is not None:
                    x += e.E * state
        w = [e.W * state if state is not None else None for e, state in zip(exos, w)]
    return superposed_response(M, C, x if from_rest else None, hstack([e.E for e in exos]),
                               block_diagonal([e.W for e in exos]), vstack(w), sinusoids, noise, earlier)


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
        Output rows over the stacked state (agent-major), as for :func:`attack_response`.
    from_rest : bool
        As for :func:`attack_response`.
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
        :func:`attack_response`'s result, or its ``behaviour``.
    simulated : SimulatedBehaviour

    Returns
    -------
    bool
        False when either is UNDECIDED.
    """
    behaviour = exact.behaviour if isinstance(exact, LongRun) else exact
    return behaviour != UNDECIDED and behaviour == simulated.behaviour


@dataclass(frozen=True, eq=False)
class Decision:
    """One exact long-run decision a conclusion rests on, kept to be cross-checked by simulation.

    Attributes
    ----------
    label : str
        What the output is (``"x_3"``, ``"eps of the intact agents"``...).
    C : fmpq_mat
        The output ``y = C x``.
    from_rest : bool
        The attack's effect from ``x(0) = 0``, or every initial state.
    behaviour : Behaviour
        The exact decision.
    bound : float or None
        With a BOUNDED decision from rest: the rigorous upper bound of ``sup_k ||y(k)||``
        (:attr:`verify.longrun.LongRun.bound`); None otherwise.
    bound_detail : str
        ``"sup ||y|| <= X (rigorous: ...)"``, or why there is no bound (empty unless BOUNDED).
    """

    label: str
    C: Any
    from_rest: bool
    behaviour: Behaviour
    bound: float | None = None
    bound_detail: str = ""


def decide(case: Case, C: fmpq_mat, from_rest: bool, label: str) -> Decision:
    """:func:`attack_response` on one output, kept as a :class:`Decision` (with its bound)."""
    run = attack_response(case, C, from_rest)
    return Decision(label, C, from_rest, run.behaviour, run.bound, run.bound_detail)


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

    A :class:`ResilientDecision` is simulated under the resilient protocol
    (:func:`simulated_resilient_behaviours`), every other :class:`Decision` under the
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


# ------------------------------------------------------------- the resilient protocol (d9)-(d11a)
#
# With a [compensator], ``z = (x - xhat, d)`` obeys (:func:`verify.systems.resilient_loop`)
#     z+ = M z + [I kron B; 0] u^a + [-c (Lhat kron BK); theta c (Lhat kron K)] x^a,
#     M  = [[A_c, -I kron B], [theta c Lhat kron K, theta I]],
# from z = 0 (the predictor starts where the agents do, d(0) = 0), and before the
# compensator's ``start`` the standard protocol runs (d stays 0, no d-input: the loop with
# ``active=False``). The tables go through the same helpers as :func:`attack_response`
# (:func:`_exosystem`, :func:`_noise_columns`), on these loops. A sensor attack is decided
# only when some ``T0`` has ``T0 B K = K`` exactly (B injective on the range of K: always for
# a B of full column rank and for a DARE gain's exact value), the condition under which the
# compensator's sensor input is the standard injection lifted by ``-theta (I kron T0)``.


def _sensor_lift_exists(BK: fmpq_mat, K: fmpq_mat) -> bool:
    """Whether some ``T0`` has ``T0 B K = K`` exactly: every row of ``K`` a combination of the rows of ``B K``."""
    return vstack([BK, K]).rank() == BK.rank()


@dataclass(frozen=True, eq=False)
class ResilientInputs:
    """The exact resilient error loop of a compensated case and its tables on ``z``.

    Attributes
    ----------
    M : fmpq_mat
        The loop on ``z = (x - xhat, d)`` (``N n`` then ``N m`` rows), exactly as written
        (:func:`verify.systems.resilient_loop` on the exact ``Lhat``).
    standard : fmpq_mat
        The loop before the compensator's start: ``[[A_c, 0], [0, 0]]``.
    states : int
        ``N n``, the rows of ``x - xhat``.
    exosystems : tuple of (Attack, _Exosystem, _Exosystem)
        Each const or imp table (and a constant sin table, frequency 0, without its
        factor ``sin(phase)``), with its exosystem on ``z`` from the compensator's start
        and on ``z`` before it (no d-input).
    sinusoids : tuple of (Attack, Sinusoid)
        Each sin table of nonzero frequency, its column on ``z`` and its own start.
    noise : fmpq_mat or None
        Columns on ``z`` of the independent random sources (as :func:`_noise_columns`).
    detail : str
        Why a sensor attack is not decided (no ``T0``), else empty; then the collections are empty.
    """

    M: fmpq_mat
    standard: fmpq_mat
    states: int
    exosystems: tuple[tuple[Attack, _Exosystem, _Exosystem], ...]
    sinusoids: tuple[tuple[Attack, Sinusoid], ...]
    noise: fmpq_mat | None
    detail: str = ""


def _with_theta(case: Case, theta: Any) -> Case:
    """The case with another theta (a float counts as the decimal it prints as); None: as it is."""
    if theta is None:
        return case
    comp = case.design.compensator
    exact = theta if isinstance(theta, Fraction) else Fraction(repr(float(theta)))
    return replace(case, design=replace(case.design, compensator=replace(comp, theta=float(exact), theta_exact=exact)))


def resilient_inputs(case: Case, theta: Any = None) -> ResilientInputs:
    """The exact resilient loop of ``case`` and its ``[[attack]]`` tables on ``z`` (see above).

    Parameters
    ----------
    case : Case
        A case with a ``[compensator]`` (with or without a leader: then ``Lhat`` is pinned).
    theta : Fraction or float, optional
        Another theta for the same case (a float counts as the decimal it prints as);
        default the compensator's own value as written.
    """
    if case.design.compensator is None:
        raise ValueError("resilient_inputs needs a [compensator] (the resilient protocol's theta)")
    design = _with_theta(case, theta).design
    lhat = loop_laplacian(case)
    on, before = resilient_loop(design, lhat), resilient_loop(design, lhat, active=False)
    Nn = case.graph.n * case.model.n
    values = design_values(design)
    if any(a.channel == "sensor" for a in case.attacks) and not _sensor_lift_exists(values.BK, values.K):
        return ResilientInputs(on.M, before.M, Nn, (), (), None, "no T0 with T0 B K = K (B not injective on the range "
                               "of K): the compensator's sensor input is not lifted from the standard injection")
    exos: list[tuple[Attack, _Exosystem, _Exosystem]] = []
    sinusoids: list[tuple[Attack, Sinusoid]] = []
    random: list[Attack] = []
    for atk in case.attacks:
        s = atk.signal
        if s.kind == "random":
            random.append(atk)
            continue
        exo = _exosystem(on, atk)  # for sin: its column (amplitude and vector) as a const table's
        x = exact_signal(s)
        if s.kind == "sin" and x.frequency != 0:
            sinusoids.append((atk, Sinusoid(exo.E, x.frequency, x.phase, s.start)))
        elif s.kind != "sin" or (x.amplitude != 0 and x.phase != 0):
            exos.append((atk, exo, _exosystem(before, atk)))
    return ResilientInputs(on.M, before.M, Nn, tuple(exos), tuple(sinusoids), _noise_columns(on, random))


def resilient_response(case: Case, C: Any = None, theta: Any = None) -> LongRun:
    """Behaviour of ``y = C (x - xhat)`` under the resilient protocol (d9)-(d11a), from rest.

    The same superposition as :func:`attack_response` on the loop ``z = (x - xhat, d)``:
    const and imp tables form one exact exosystem, propagated from rest (through the
    standard protocol before the compensator's ``start``, then the resilient loop) to the
    latest of their starts and the compensator's; ``sin`` tables are sinusoidal inputs,
    ``random`` tables arbitrary bounded inputs; :func:`verify.longrun.superposed_response`
    decides, UNDECIDED where it cannot. A ``sin`` or ``random`` table that starts before a
    later compensator start leaves a non-rational state at that start: decided only when
    the resilient loop's free response (seen by ``C``) converges, else UNDECIDED.

    Parameters
    ----------
    case : Case
        A case with a ``[compensator]``.
    C : fmpq_mat or array_like, optional
        Rows over ``x - xhat`` (agent-major, ``N n`` columns); default the identity.
    theta : optional
        Another theta (see :func:`resilient_inputs`).

    Returns
    -------
    LongRun
        As :func:`attack_response`; constant sin tables follow its rule (alone among the
        const and imp tables they are decided, else UNDECIDED).
    """
    lifted = resilient_inputs(case, theta)
    M, Nn = lifted.M, lifted.states
    size = M.nrows()
    Cx = eye(Nn) if C is None else to_fmpq_mat(C, "C") if not isinstance(C, fmpq_mat) else C
    if Cx.ncols() != Nn:
        raise ValueError(f"C has {Cx.ncols()} columns; expected {Nn} (x - xhat: N agents x n states)")
    Ca = hstack([Cx, zeros(Cx.nrows(), size - Nn)])
    if lifted.detail:
        return LongRun(UNDECIDED, (), 0, lifted.detail)
    constant_sines = [a for a, _, _ in lifted.exosystems if a.signal.kind == "sin"]
    if constant_sines and (len(lifted.exosystems) > 1):
        return LongRun(UNDECIDED, (), 0, "constant sin tables (frequency 0) with transcendental values "
                       "beside other constant or imp tables: a cancellation cannot be excluded exactly")
    s = case.design.compensator.start
    early = [a for a, _ in lifted.sinusoids if a.signal.start < s]
    early += [a for a in case.attacks if a.signal.kind == "random" and a.signal.start < s]
    if early:
        free = superposed_response(M, Ca, None)
        if free.behaviour != CONVERGES:
            return LongRun(UNDECIDED, free.roots, free.dimension, f"{len(early)} sin or random table(s) start before the "
                           f"compensator (step {s}) and the loop's free response is {free.behaviour}: the state they "
                           "leave at its start is not rational")
    sinusoids = [replace(sn, start=max(sn.start, s)) for _, sn in lifted.sinusoids]
    exos = [(on, before) for _, on, before in lifted.exosystems]
    if not exos:
        found = superposed_response(M, Ca, fmpq_mat(size, 1), sinusoids=sinusoids, noise=lifted.noise)
    else:
        found = _resilient_exosystems(M, Ca, lifted, exos, s, sinusoids)
    if early and found.bound is not None:  # the bound counts them from the compensator's start only
        return replace(found, bound=None, bound_detail=f"no bound: {len(early)} sin or random table(s) start before "
                       f"the compensator (step {s}), and the state they leave there is not bounded here")
    return found


def _resilient_exosystems(M: fmpq_mat, Ca: fmpq_mat, lifted: ResilientInputs,
                          exos: list[tuple[_Exosystem, _Exosystem]], s: int, sinusoids: list[Sinusoid]) -> LongRun:
    """:func:`resilient_response` with const or imp tables: their exact state propagated from rest (the
    standard loop before the compensator's start ``s``) to the latest start, then superposed."""
    size = M.nrows()
    latest = max([on.start for on, _ in exos] + [s])
    z = fmpq_mat(size, 1)
    earlier: list[fmpq_mat] = []
    w: list[fmpq_mat | None] = [None] * len(exos)
    for k in range(latest + 1):
        w = [on.w0 if on.start == k else state for (on, _), state in zip(exos, w)]
        if k == latest:
            break
        earlier.append(z)
        z = (M if k >= s else lifted.standard) * z
        for (on, before), state in zip(exos, w):
            if state is not None:
                z += (on.E if k >= s else before.E) * state
        w = [on.W * state if state is not None else None for (on, _), state in zip(exos, w)]
    return superposed_response(M, Ca, z, hstack([on.E for on, _ in exos]), block_diagonal([on.W for on, _ in exos]),
                               vstack(w), sinusoids, lifted.noise, earlier)


def _run_resilient(case: Case, attacks: Sequence[Attack], steps: int) -> np.ndarray:
    """``x - xhat`` from rest at k = 0..steps, stacked: ``(steps + 1, N n)``."""
    leader = case.leader
    if leader is not None:  # x - xhat does not depend on the leader (u_0 enters x and xhat alike)
        leader = replace(leader, x0=np.zeros(case.model.n), reference=Signal("const", case.model.m, amplitude=0.0))
    zero = np.zeros((case.graph.n, case.model.n))
    run = replace(case.run, steps=steps, x0=zero, xhat0=zero, record=("x", "xhat"), record_every=1)
    trajectory = simulate(replace(case, attacks=tuple(attacks), leader=leader, run=run))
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
    k1 = int(ok[max(0, np.searchsorted(ok, trend.start + (k2 - trend.start) // _LAST))]) if k2 > trend.start else k2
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


@dataclass(frozen=True, eq=False)
class ResilientDecision(Decision):
    """A :class:`Decision` about ``x - xhat`` under the resilient protocol (d9)-(d11a).

    ``C`` has rows over ``x - xhat`` (``N n`` columns) and ``from_rest`` is True
    (``x0 = xhat0``, ``d(0) = 0``); :func:`cross_check` simulates it with
    :func:`simulated_resilient_behaviours`, where a plain :class:`Decision` goes to
    :func:`cross_check` (the standard protocol).
    """


def decide_resilient(case: Case, C: Any = None, label: str = "x - xhat") -> ResilientDecision:
    """:func:`resilient_response` on one output (rows over ``x - xhat``; default the identity)."""
    Cx = eye(case.graph.n * case.model.n) if C is None else C
    run = resilient_response(case, Cx)
    return ResilientDecision(label, Cx, True, run.behaviour, run.bound, run.bound_detail)
