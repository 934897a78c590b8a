"""The attacked loops' exact responses and their long-run decisions (part of the trusted base).

``x(k+1) = A_c x(k) + (I kron B) f(k)`` (eqs. 13-14): an actuator attack enters as
``(e_a kron B) u^a``, a sensor attack as ``-c (Lhat e_a kron BK) x^a``. The error to the
attack-free run, ``e = x - xhat`` (same initial state), obeys the same equation from
``e(0) = 0``. The loops are :mod:`verify.systems`'s, built once, exactly, from the design's
values as written and the exact ``Lhat`` (pinned with a leader), so structural eigenvalues
(A's own, on the consensus direction) stay exact; each ``[[attack]]`` table's generator is
put into the state exactly, and :mod:`verify.longrun` decides the superposed response, for
any number of tables (:func:`attack_response`, and :func:`resilient_response` for the
resilient protocol). A :class:`Decision` keeps one such decision (its output, its behaviour,
its rigorous bound) for the second route, the reference simulator's cross-check
(:mod:`theorems.crosscheck`, outside the trusted base), which only ever confirms or
questions it.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq_mat

from sim import Attack, Case, Signal

from .exact import block_diagonal, eye, hstack, kron, submatrix, to_fmpq, vstack, zeros
from .kernel import to_fmpq_mat
from .longrun import CONVERGES, UNDECIDED, Behaviour, LongRun, Sinusoid, superposed_response
from .systems import Loop, design_values, loop_laplacian, resilient_loop, standard_loop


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
    vec: list[list[Fraction]] | np.ndarray
    if s.vector_exact is not None:
        vec = [[x] for x in s.vector_exact]
    else:
        vec = np.ones((s.dim, 1)) if s.vector is None else np.asarray(s.vector, dtype=float).reshape(-1, 1)
    W = f0 = C = None
    if s.kind == "imp":
        assert s.f0 is not None, "an imp signal has its f0"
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
        assert x.f0 is not None and x.C is not None, "exact_signal gives an imp signal its W, f0 and C together"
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
            values = exact_signal(s)
            if values.frequency != 0:
                sinusoids.append(Sinusoid(_injection(loop, atk, values.vector), values.frequency, values.phase, s.start))
            elif values.amplitude != 0 and values.phase != 0:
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
                               block_diagonal([e.W for e in exos]), vstack(_started(w)), sinusoids, noise, earlier)


def _started(w: list[fmpq_mat | None]) -> list[fmpq_mat]:
    """The generators' states at the latest start, when every table has started (None: not yet)."""
    states = [state for state in w if state is not None]
    assert len(states) == len(w), "every table starts at or before the latest start"
    return states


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
    assert comp is not None, "resilient_inputs calls it only for a case with a [compensator]"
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
    comp = case.design.compensator
    assert comp is not None, "resilient_inputs raised without a [compensator]"
    s = comp.start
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
                               vstack(_started(w)), sinusoids, lifted.noise, earlier)


@dataclass(frozen=True, eq=False)
class ResilientDecision(Decision):
    """A :class:`Decision` about ``x - xhat`` under the resilient protocol (d9)-(d11a).

    ``C`` has rows over ``x - xhat`` (``N n`` columns) and ``from_rest`` is True
    (``x0 = xhat0``, ``d(0) = 0``); the simulator's cross-check
    (:func:`theorems.crosscheck.cross_check`) runs it under the resilient protocol, a plain
    :class:`Decision` under the standard one.
    """


def decide_resilient(case: Case, C: Any = None, label: str = "x - xhat") -> ResilientDecision:
    """:func:`resilient_response` on one output (rows over ``x - xhat``; default the identity)."""
    Cx = eye(case.graph.n * case.model.n) if C is None else C
    run = resilient_response(case, Cx)
    return ResilientDecision(label, Cx, True, run.behaviour, run.bound, run.bound_detail)
