"""The paper's linear systems, each built once, exactly, from a :class:`sim.Design` (and a :class:`sim.Case`).

Every matrix here is an exact rational ``fmpq_mat`` built from the design's values as the
user wrote them (:func:`design_values`: decimals as the rationals they spell; a DARE gain,
or a float from the Python API, as the binary value of its float) and from the exact
``Lhat`` (weights as written, :func:`verify.spectrum.exact_normalized_laplacian`). Floats
come from these objects in one way only: :func:`verify.exact.to_float`.

With ``x`` the stacked agent states (agent-major, ``N n`` rows):

* the standard protocol (3) (:func:`standard_loop`): ``x+ = A_c x + (I kron B) u^a
  - c (Lhat kron BK) x^a`` with the closed loop ``A_c = I kron A - c Lhat kron BK``
  (:func:`closed_loop`); an actuator attack ``u^a`` enters its agent through ``B``
  (eq. 7), a sensor attack ``x^a`` through ``x^c = x + x^a``, which the agent and its
  out-neighbours read (eqs. 8, 10, 14);
* the resilient protocol (d9)-(d11a) (:func:`resilient_loop`), on ``z = (e, d)`` with
  ``e = x - xhat`` and the compensator states ``d``::

      e(k+1) = A_c e - (I kron B) d - c (Lhat kron BK) x^a + (I kron B) u^a
      d(k+1) = theta c (Lhat kron K) (e + x^a) + theta d

  (the predictor (d11a) is attack-free, so ``xhat`` drops out); before the compensator's
  start (``active=False``) ``d`` stays 0 and ``e`` follows the standard protocol;
* the outputs: the states (``x``, or ``e``) and the local errors ``eps = -(Lhat kron I) x``
  (eq. 2; on ``e`` the attack's part of ``eps``, ``xhat``'s own ``epshat`` removed).

With a leader the Laplacian is the followers' block of the augmented graph (the pinned
Laplacian, :func:`pinned_laplacian`), the state the followers' errors to the leader
(``relay = "network"``), and ``x - xhat`` does not depend on the leader at all.
:func:`disagreement_loop` splits the consensus direction off a leaderless loop by the exact
similarity ``T = [1 | e_2 .. e_N]``.

Beside the paper's protocol, the classic consensus iteration ``x(k+1) = (I - step L) x(k)``
of single integrators, with the plain Laplacian ``L = D - A`` or the normalized ``Lhat``
(:func:`consensus_iteration`): its states exactly (:func:`consensus_states`) and its long
run decided exactly (:func:`consensus_long_run`); :func:`sim.consensus_run` simulates it in
floats.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, TypeVar

from flint import fmpq_mat

from sim import Case, Design, Digraph, Leader, augmented_graph

from .exact import block, block_diagonal, column, eye, hstack, kron, submatrix, to_fmpq, vstack, zeros
from .kernel import to_fmpq_mat
from .longrun import LongRun, response
from .modes import Pencil
from .spectrum import deflated, exact_laplacian, exact_normalized_laplacian

__all__ = [
    "CHANNELS",
    "DesignValues",
    "Loop",
    "attack_inputs",
    "case_loop",
    "closed_loop",
    "consensus_iteration",
    "consensus_long_run",
    "consensus_projection",
    "consensus_states",
    "deflation",
    "design_values",
    "disagreement_loop",
    "loop_laplacian",
    "pinned_laplacian",
    "resilient_loop",
    "resilient_pencil",
    "standard_loop",
]

#: The attack channels, in the order of :attr:`sim.Attack.channel`.
CHANNELS = ("actuator", "sensor")


@dataclass(frozen=True, eq=False)
class DesignValues:
    """A design's values as the user wrote them, exactly.

    Attributes
    ----------
    A, B, K : fmpq_mat
        ``n x n``, ``n x m``, ``m x n``.
    c : Fraction
        The coupling gain.
    theta : Fraction or None
        The compensator's parameter; None without a compensator.
    Q, R : fmpq_mat or None
        The DARE weights ``Q1``, ``R1`` (d7)-(d8); None when K was given directly.
    """

    A: fmpq_mat
    B: fmpq_mat
    K: fmpq_mat
    c: Fraction
    theta: Fraction | None
    Q: fmpq_mat | None
    R: fmpq_mat | None

    @property
    def BK(self) -> fmpq_mat:
        """The product ``B K`` (``n x n``), exactly."""
        return self.B * self.K

    @property
    def n(self) -> int:
        """State dimension."""
        return self.A.nrows()

    @property
    def m(self) -> int:
        """Input dimension."""
        return self.B.ncols()


E = TypeVar("E")
V = TypeVar("V")


def case_graph(case: Case) -> Digraph:
    """The graph the checks run on: the case's, or with a leader its augmented graph (node 0
    the leader), whose nonzero eigenvalues are those of the pinned Laplacian."""
    return augmented_graph(case.graph, case.leader) if case.leader is not None else case.graph


def _written(exact: E | None, value: V) -> E | V:
    return exact if exact is not None else value


def design_values(design: Design) -> DesignValues:
    """The exact ``A``, ``B``, ``K``, ``c``, ``theta``, ``Q1``, ``R1`` of a design.

    ``A``, ``B`` from :class:`sim.AgentModel`, ``K``, ``c``, ``theta``, ``Q1``, ``R1`` from
    :class:`sim.Design`, each as written when the design keeps the exact value, else as the
    binary value of its float (a DARE gain ``K`` is a floating-point result).
    """
    model, comp, dare = design.model, design.compensator, design.dare
    return DesignValues(
        A=to_fmpq_mat(_written(model.A_exact, model.A), "A"),
        B=to_fmpq_mat(_written(model.B_exact, model.B), "B"),
        K=to_fmpq_mat(_written(design.K_exact, design.K), "K"),
        c=_written(design.c_exact, Fraction(design.c)),
        theta=None if comp is None else _written(comp.theta_exact, Fraction(comp.theta)),
        Q=None if dare is None else to_fmpq_mat(_written(dare.Q_exact, dare.Q), "Q1"),
        R=None if dare is None else to_fmpq_mat(_written(dare.R_exact, dare.R), "R1"),
    )


# --- Laplacians -------------------------------------------------------------------------


def pinned_laplacian(graph: Digraph, leader: Leader) -> fmpq_mat:
    """The followers' block of the leader's augmented graph's ``Lhat`` (node 0 the leader), exactly.

    Parameters
    ----------
    graph : Digraph
        The followers' graph.
    leader : Leader
        The leader and its listeners (:func:`sim.augmented_graph`).
    """
    full = exact_normalized_laplacian(augmented_graph(graph, leader))
    followers = range(1, graph.n + 1)
    return submatrix(full, followers, followers)


def loop_laplacian(case: Case) -> fmpq_mat:
    """The ``Lhat`` of the case's loops: the graph's, or with a leader the pinned one, exactly."""
    if case.leader is None:
        return exact_normalized_laplacian(case.graph)
    return pinned_laplacian(case.graph, case.leader)


def deflation(lhat: fmpq_mat) -> tuple[fmpq_mat, fmpq_mat]:
    """``(S, Ltilde)``: the disagreement coordinates of a leaderless ``Lhat``, exactly.

    With ``T = [1 | e_2 .. e_N]``, ``T^-1 Lhat T = [[0, l^T], [0, Ltilde]]`` because
    ``Lhat 1 = 0`` (:func:`verify.spectrum.deflated`); ``S`` is the last ``N - 1`` rows of
    ``T^-1`` (``x_i - x_1``, i >= 2), so ``S Lhat = Ltilde S``.

    Raises
    ------
    ValueError
        If ``Lhat 1 != 0`` (a pinned Laplacian has no consensus direction to split off).
    """
    N = lhat.nrows()
    if any(x != 0 for x in (lhat * fmpq_mat([[1]] * N)).entries()):
        raise ValueError("lhat has Lhat 1 != 0; expected a leaderless normalized Laplacian (rows summing to 0)")
    S = fmpq_mat(N - 1, N)
    for i in range(N - 1):
        S[i, 0] = -1
        S[i, i + 1] = 1
    return S, deflated(lhat)


# --- the consensus iteration of single integrators ---------------------------------------


def consensus_iteration(graph: Digraph, step: Any, normalized: bool = False) -> fmpq_mat:
    """``M = I - step L`` exactly: the iteration ``x(k+1) = M x(k)`` of single integrators.

    Parameters
    ----------
    graph : Digraph
        The communication graph (weights as written).
    step : int, str, Fraction, Decimal, fmpq or float
        The step size ``eps`` (:func:`verify.kernel.to_fmpq`: a decimal string or Decimal
        is the rational it spells, a float its binary value).
    normalized : bool
        ``L`` the normalized ``Lhat = (I + D)^-1 (D - A)`` (the paper's protocol (3) with
        ``A = B = K = 1`` and ``c = step``) instead of the plain ``D - A``.
    """
    L = exact_normalized_laplacian(graph) if normalized else exact_laplacian(graph)
    return eye(graph.n) - to_fmpq(step, "step") * L


def _state(x0: Any) -> fmpq_mat:
    """An initial state as an exact column: an ``fmpq_mat`` as it is, else entry by entry (:func:`verify.kernel.to_fmpq`)."""
    return column(x0) if isinstance(x0, fmpq_mat) else to_fmpq_mat([[v] for v in x0], "x0")


def consensus_states(M: fmpq_mat, x0: Any, steps: int) -> list[fmpq_mat]:
    """The exact states ``x(0), ..., x(steps)`` of ``x(k+1) = M x(k)``, as columns.

    ``x0`` holds one number per agent (int, str, Fraction, Decimal, fmpq or float, each
    exactly as :func:`verify.kernel.to_fmpq` reads it) or is an ``fmpq_mat`` column.
    """
    states = [_state(x0)]
    for _ in range(steps):
        states.append(M * states[-1])
    return states


def consensus_long_run(M: fmpq_mat, x0: Any | None = None) -> LongRun:
    """Whether the agents of ``x(k+1) = M x(k)`` reach consensus, decided exactly.

    The disagreements ``x_i - x_1`` (:func:`deflation`'s ``S``) are the output of
    :func:`verify.longrun.response`: ``CONVERGES`` is consensus (from every ``x(0)`` when
    ``x0`` is None, else from ``x0``), ``BOUNDED`` a persistent disagreement (e.g. a graph
    without a spanning tree), ``UNBOUNDED`` a diverging one (a step too large).

    Raises
    ------
    ValueError
        If ``M 1 != 1`` (not a consensus iteration: the rows of ``I - M`` must sum to 0).
    """
    ones = fmpq_mat([[1]] * M.nrows())
    if M * ones != ones:
        raise ValueError("M has M 1 != 1; expected a consensus iteration I - step L (the rows of L summing to 0)")
    S, _ = deflation(eye(M.nrows()) - M)
    return response(M, None, None, None, S, None if x0 is None else _state(x0))


# --- loops ------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Loop:
    """One loop of the module docstring: ``z+ = M z + E_actuator u^a + E_sensor x^a``, exactly.

    The attack inputs are stacked agent-major: column ``a m + j`` of ``E_actuator`` is
    component ``j`` of agent ``a``'s ``u^a``, column ``a n + j`` of ``E_sensor`` component
    ``j`` of its ``x^a``.

    Attributes
    ----------
    M : fmpq_mat
        The loop matrix: ``A_c`` (standard protocol) or the matrix on ``(e, d)``.
    E_actuator, E_sensor : fmpq_mat
        Input matrices of the actuator (``N m`` columns) and sensor (``N n``) attacks.
    C_state : fmpq_mat
        The output ``x`` (standard), ``e = x - xhat`` (resilient), or the disagreement
        coordinates (:func:`disagreement_loop`).
    C_eps : fmpq_mat
        The output ``eps = -(Lhat kron I) x`` (on ``e``: the attack's part).
    lhat : fmpq_mat
        The Laplacian the loop was built on.
    n, m : int
        The agents' state and input dimensions.
    """

    M: fmpq_mat
    E_actuator: fmpq_mat
    E_sensor: fmpq_mat
    C_state: fmpq_mat
    C_eps: fmpq_mat
    lhat: fmpq_mat
    n: int
    m: int

    def attack_input(self, channel: str, agents: Sequence[int]) -> fmpq_mat:
        """The columns of the input matrix that the agents' channel drives (agent by agent).

        Parameters
        ----------
        channel : {"actuator", "sensor"}
        agents : sequence of int
            0-based agents (of the followers, with a leader).
        """
        if channel not in CHANNELS:
            raise ValueError(f"channel is {channel!r}; expected one of {CHANNELS}")
        E, dim = (self.E_actuator, self.m) if channel == "actuator" else (self.E_sensor, self.n)
        return submatrix(E, cols=[a * dim + j for a in agents for j in range(dim)])

    def injection(self, channel: str, agents: Sequence[int], direction: Any) -> fmpq_mat:
        """The column ``z+ - M z`` that one unit of attack along ``direction`` on every listed agent adds.

        Parameters
        ----------
        channel : {"actuator", "sensor"}
        agents : sequence of int
            0-based agents; each receives the same attack.
        direction : array_like or fmpq_mat
            The attack vector (``m`` entries for an actuator, ``n`` for a sensor attack);
            floats count as their binary values.
        """
        v = column(direction, "direction")
        return self.attack_input(channel, agents) * kron(fmpq_mat([[1]] * len(agents)), v)


def closed_loop(design: Design, lhat: Any) -> fmpq_mat:
    """``A_c = I kron A - c Lhat kron BK`` of the standard protocol (3), exactly.

    Parameters
    ----------
    design : Design
        Its values as written (:func:`design_values`).
    lhat : fmpq_mat or array_like
        The Laplacian (e.g. :func:`loop_laplacian`), in any form
        :func:`verify.kernel.to_fmpq_mat` reads.
    """
    return _closed_loop(design_values(design), to_fmpq_mat(lhat, "lhat"))


def standard_loop(design: Design, lhat: Any) -> Loop:
    """The standard protocol (3) under attack on ``x`` (module docstring), exactly.

    Parameters
    ----------
    design : Design
    lhat : fmpq_mat or array_like
        The Laplacian (e.g. :func:`loop_laplacian`).
    """
    return _standard(design_values(design), to_fmpq_mat(lhat, "lhat"))


def resilient_loop(design: Design, lhat: Any, active: bool = True) -> Loop:
    """The resilient protocol (d9)-(d11a) under attack on ``z = (x - xhat, d)`` (module docstring), exactly.

    Parameters
    ----------
    design : Design
        A design with a ``[compensator]``.
    lhat : fmpq_mat or array_like
        The Laplacian (e.g. :func:`loop_laplacian`).
    active : bool
        The compensator runs (from its ``start`` on); False: before it, ``d`` stays 0 and
        ``x - xhat`` follows the standard protocol.

    Raises
    ------
    ValueError
        If the design has no compensator.
    """
    return _resilient(_compensated_values(design), to_fmpq_mat(lhat, "lhat"), active)


def _compensated_values(design: Design) -> DesignValues:
    """:func:`design_values` of a design that must have a compensator (ValueError otherwise)."""
    if design.compensator is None:
        raise ValueError("design has no [compensator]; the resilient loop needs theta")
    return design_values(design)


def resilient_pencil(design: Design) -> Pencil:
    """One Laplacian mode of the active resilient loop: ``R(lambda) = M0 + lambda M1``, exactly.

    The loop matrix of :func:`resilient_loop` is ``I kron M0 + Lhat kron M1`` up to the
    order of its states (``e`` then ``d``, each agent-major), with
    ``M0 = [[A, -B], [0, theta I]]`` and ``M1 = [[-c B K, 0], [theta c K, 0]]``, so
    ``R(lambda) = [[A - c lambda B K, -B], [theta c lambda K, theta I]]``; its spectrum is the
    union of the spectra of ``R(lambda_i)`` over the eigenvalues ``lambda_i`` of ``Lhat``
    (:mod:`verify.modes`). ``lambda = 0`` (the consensus direction of a leaderless graph,
    or an agent without in-neighbours, whose row of ``Lhat`` is zero) gives
    ``[[A, -B], [0, theta I]]``: the compensator does not act there.

    Parameters
    ----------
    design : Design
        A design with a ``[compensator]``; its values as written (:func:`design_values`).

    Raises
    ------
    ValueError
        If the design has no compensator.
    """
    v = _compensated_values(design)
    n, m = v.n, v.m
    theta, c = to_fmpq(v.theta), to_fmpq(v.c)
    M0 = block([[v.A, -v.B], [zeros(m, n), theta * eye(m)]])
    M1 = block([[-c * v.BK, zeros(n, m)], [theta * c * v.K, zeros(m, m)]])
    return Pencil(M0, M1, "R([lambda])", "R(lambda)")


def consensus_projection(r: Sequence[Any], block: fmpq_mat) -> fmpq_mat:
    """``(1 r^T) kron block``, exactly: with Lemma 1's left null vector ``r`` the consensus part of a loop.

    ``1 r^T`` (``N x N``) projects onto the consensus direction along the disagreement
    subspace (``r^T Lhat = 0``, ``r^T 1 = 1``). With ``block = I_n`` it is the projection
    ``Pi = 1 r^T kron I`` of Theorem 1, which commutes with ``A_c``; with ``block = A`` it is
    ``A_c``'s action on the consensus direction, ``A_c Pi``.

    Parameters
    ----------
    r : sequence
        ``N`` entries in any form :func:`verify.kernel.to_fmpq_mat` reads (fmpq, Fraction, int).
    block : fmpq_mat
        The right factor (``n x n``).
    """
    one_r = fmpq_mat([[1]] * len(r)) * to_fmpq_mat([list(r)], "r")
    return kron(one_r, block)


def _closed_loop(v: DesignValues, L: fmpq_mat) -> fmpq_mat:
    return kron(eye(L.nrows()), v.A) - to_fmpq(v.c) * kron(L, v.BK)


def _standard(v: DesignValues, L: fmpq_mat) -> Loop:
    N, n = L.nrows(), v.n
    return Loop(
        M=_closed_loop(v, L),
        E_actuator=kron(eye(N), v.B),
        E_sensor=-to_fmpq(v.c) * kron(L, v.BK),
        C_state=eye(N * n),
        C_eps=-kron(L, eye(n)),
        lhat=L,
        n=n,
        m=v.m,
    )


def _resilient(v: DesignValues, L: fmpq_mat, active: bool = True) -> Loop:
    std = _standard(v, L)
    N, n, m = L.nrows(), v.n, v.m
    theta = to_fmpq(v.theta) if active else to_fmpq(0)
    LK = theta * to_fmpq(v.c) * kron(L, v.K)
    return Loop(
        M=block([[std.M, -std.E_actuator if active else zeros(N * n, N * m)], [LK, theta * eye(N * m)]]),
        E_actuator=vstack([std.E_actuator, zeros(N * m, N * m)]),
        E_sensor=vstack([std.E_sensor, LK]),
        C_state=hstack([std.C_state, zeros(N * n, N * m)]),
        C_eps=hstack([std.C_eps, zeros(N * n, N * m)]),
        lhat=L,
        n=n,
        m=m,
    )


def disagreement_loop(design: Design, lhat: Any, resilient: bool) -> Loop:
    """A leaderless loop on the disagreement coordinates ``S z`` (:func:`deflation`), exactly.

    The consensus direction, which carries ``A``'s own eigenvalues, is split off: the loop
    matrix is the same protocol's on ``Ltilde``, the inputs are ``S`` applied to the full
    loop's (``S kron I`` on ``x`` and, resilient, on ``d``), ``C_eps`` gives the same
    ``eps`` (``Lhat T = [0 | Lhat[:, 1:]]``) and ``C_state`` the coordinates themselves.

    Parameters
    ----------
    design : Design
        The design (with a compensator when `resilient`).
    lhat : fmpq_mat or array_like
        A leaderless Laplacian (``Lhat 1 = 0``).
    resilient : bool
        The resilient protocol's loop (else the standard one).
    """
    if resilient and design.compensator is None:
        raise ValueError("design has no [compensator]; the resilient loop needs theta")
    v, L = design_values(design), to_fmpq_mat(lhat, "lhat")
    S, ltilde = deflation(L)
    build = _resilient if resilient else _standard
    full, core = build(v, L), build(v, ltilde)
    n, m, Nr = full.n, full.m, ltilde.nrows()
    project = block_diagonal([kron(S, eye(n))] + ([kron(S, eye(m))] if resilient else []))
    eps = -kron(submatrix(L, cols=range(1, L.ncols())), eye(n))
    return Loop(
        M=core.M,
        E_actuator=project * full.E_actuator,
        E_sensor=project * full.E_sensor,
        C_state=core.C_state,
        C_eps=hstack([eps, zeros(eps.nrows(), Nr * m)]) if resilient else eps,
        lhat=ltilde,
        n=n,
        m=m,
    )


def case_loop(case: Case) -> Loop:
    """The case's own loop: resilient with a ``[compensator]`` (active), else standard, on :func:`loop_laplacian`."""
    build = standard_loop if case.design.compensator is None else resilient_loop
    return build(case.design, loop_laplacian(case))


def attack_inputs(case: Case) -> list[tuple[str, tuple[int, ...]]]:
    """``(channel, agents)`` of every ``[[attack]]`` table, or, without any, an actuator attack on every agent."""
    return [(a.channel, a.agents) for a in case.attacks] or [("actuator", tuple(range(case.graph.n)))]
