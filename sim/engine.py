"""The reference simulator: the paper's dynamics, vectorized over agents.

One step, with ``X`` the ``N x n`` matrix whose rows are the agents' states::

    eps    = -Lhat X                       local neighbourhood tracking error (eq. 2)
    X^c    = X + X^a                       sensor attacks (eq. 8)
    epsbar = -Lhat X^c                     what the controllers see (d91a)
    epshat = -Lhat Xhat                    predictor's error (d5)
    U      = c epsbar K^T - D + U^a        standard (eq. 3) or resilient (d9), actuator attacks (eq. 7)
    X     <- X A^T + U B^T                 (eq. 1)
    Xhat  <- Xhat A^T + c epshat K^T B^T   expected state predictor (d11a)
    D     <- theta (c (epshat - epsbar) K^T + D)    compensator (d10)

``Lhat`` is sparse from :data:`DENSE_BELOW` agents on unless the graph is dense; a step has
no Python loop over agents or attacks. After the product, a step is about ten numpy passes
over the agents, or, from :data:`COMPILED_AGENT_STEPS` agent-steps on, one compiled pass
(:func:`sim.compiled.step_rows`): the same operations in the same order. The predictor
(the attack-free reference, the "desired consensus" of Lemma 3) runs when the compensator
or what is recorded uses it;
``D`` stays zero under the standard protocol and before the compensator's ``start``. With
a leader (agent 0, see :class:`sim.case.Leader`) the graph is augmented by the leader and
its edges to the listeners, the leader applies ``u_0 = sign K0 x_0 + r(k)`` and the
followers (and their predictors) add ``u_0``.

:func:`consensus_run` is the classic iteration ``x(k+1) = (I - step L) x(k)`` of single
integrators with the plain ``L = D - A`` (or ``Lhat``), in floats, for other papers' figures.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

try:  # SciPy's private CSR kernel: the one ``lhat @ z`` runs, without its dispatch
    from scipy.sparse._sparsetools import csr_matvecs
except ImportError:  # a SciPy that moved it: the public product, the same sums
    csr_matvecs = None

from .attack import Attack
from .case import Case, augmented_graph, check_resources
from .graph import Digraph


@dataclass(frozen=True)
class Event:
    """Something that starts at a step (an attack, the compensator), for plots and reports."""

    step: int
    label: str


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Recorded steps of a simulation; fields not recorded are ``None``.

    Arrays are indexed ``[recorded step, agent, component]`` (agents are the followers
    when there is a leader, whose state is in ``x_leader``).

    Attributes
    ----------
    k : numpy.ndarray
        The recorded steps, from 0 to ``steps``.
    x, xc, xhat : numpy.ndarray
        States, corrupted states (eq. 8), predictor states (d11a): ``(K, N, n)``.
    eps, epsbar, epshat : numpy.ndarray
        Local errors from ``x`` (eq. 2), from ``x^c`` (d91a), from ``xhat`` (d5).
    d : numpy.ndarray
        Compensator states (d10): ``(K, N, m)``.
    Gamma : numpy.ndarray
        Global performance (eq. d71) over every edge of the graph: ``(K,)``.
    x_leader : numpy.ndarray or None
        The leader's state ``(K, n)``.
    events : tuple of Event
        Attack and compensator starts.
    """

    k: np.ndarray
    x: np.ndarray | None
    xc: np.ndarray | None
    eps: np.ndarray | None
    epsbar: np.ndarray | None
    epshat: np.ndarray | None
    xhat: np.ndarray | None
    d: np.ndarray | None
    Gamma: np.ndarray | None
    x_leader: np.ndarray | None
    events: tuple[Event, ...]

    def to_json(self) -> dict[str, Any]:
        """The ``simulate --json`` document: ``{"k": [...], "x": [...], ...}``.

        Only recorded fields appear; non-finite numbers (a diverged run) become ``null``.
        """
        out: dict[str, Any] = {"k": self.k.tolist()}
        for name in ("x", "xc", "xhat", "d", "eps", "epsbar", "epshat", "Gamma", "x_leader"):
            value = getattr(self, name)
            if value is not None:
                out[name] = _finite_or_none(value)
        out["events"] = [{"step": e.step, "label": e.label} for e in self.events]
        return out


def _finite_or_none(a: np.ndarray) -> list[Any]:
    if np.all(np.isfinite(a)):
        return a.tolist()
    entries = a.astype(object)
    entries[~np.isfinite(a)] = None
    return entries.tolist()


def _events(case: Case) -> tuple[Event, ...]:
    events = []
    for atk in case.attacks:
        who = ", ".join(str(a + 1) for a in atk.agents)
        plural = "s" if len(atk.agents) > 1 else ""
        events.append(Event(atk.signal.start, f"{atk.signal.kind} {atk.channel} attack on agent{plural} {who}"))
    comp = case.design.compensator
    if comp is not None:
        events.append(Event(comp.start, f"compensator on (theta = {comp.theta:g})"))
    return tuple(sorted(events, key=lambda e: e.step))


#: Below this many agents the products with Lhat are dense whatever the graph.
DENSE_BELOW = 48
#: Most bytes of attack and reference values computed ahead of the steps that use them; the
#: run is cut into blocks of steps that fit (at least one step a block).
BLOCK_BYTES = 2**24
#: Most multiply-adds of one call to a small matrix product (``X A^T`` and the like), larger
#: ones being cut into blocks of rows: OpenBLAS runs a product past 262,144 multiply-adds on
#: several threads, which on a busy machine made one 200,000 x 2 by 2 x 2 product twenty
#: times slower.
PRODUCT_MULTIPLY_ADDS = 2**17
#: From this many agent-steps (agents, the leader included, times steps) on, the per-agent part of
#: a step runs compiled (:func:`sim.compiled.step_rows`, one pass instead of about ten numpy
#: passes): about 23 ns less per agent-step, against about 0.7 s to import numba and load the
#: machine code in a process (the first run on a machine also compiles it, about a second a shape).
COMPILED_AGENT_STEPS = 2**25


def runs_compiled(agents: int, steps: int) -> bool:
    """Whether :func:`simulate` runs the per-agent part of ``steps`` steps of ``agents`` agents (the leader
    included) compiled (:data:`COMPILED_AGENT_STEPS`)."""
    return agents * steps >= COMPILED_AGENT_STEPS

#: An attack's rows are added as one strided slice when that adds at most this many rows
#: that no attack reaches (a slice is a view; a list of rows is copied in and out).
SLICE_SLACK_ROWS = 4096


def _sparse_product(graph: Digraph) -> bool:
    """Whether ``Lhat @ X`` is faster sparse: from :data:`DENSE_BELOW` agents on, unless dense
    (a nonzero in more than one entry of 8, diagonal included)."""
    n = graph.n
    return n >= DENSE_BELOW and 8 * (graph.adjacency.nnz + n) < n * n


def _laplacian_product(lhat: np.ndarray | sp.csr_matrix) -> Callable[[np.ndarray, np.ndarray], None]:
    """``product(z, out)`` writes ``Lhat z`` into ``out`` (both C-contiguous, ``M x w``).

    The sparse product calls SciPy's CSR kernel directly: the one ``lhat @ z`` runs, so the
    same sums in the same order, without the 10 us of dispatch a call costs (more than the
    product itself below a few hundred agents).
    """
    if isinstance(lhat, np.ndarray):
        def dense(z: np.ndarray, out: np.ndarray) -> None:
            np.dot(lhat, z, out=out)
        return dense
    if csr_matvecs is None:
        def public(z: np.ndarray, out: np.ndarray) -> None:
            out[...] = lhat @ z
        return public
    size, indptr, indices, data = lhat.shape[0], lhat.indptr, lhat.indices, lhat.data

    def product(z: np.ndarray, out: np.ndarray) -> None:
        out.fill(0.0)  # the kernel adds into out
        csr_matvecs(size, size, z.shape[1], indptr, indices, data, z.ravel(), out.ravel())

    return product


def _small_product(rows: int, factor: np.ndarray) -> Callable[[np.ndarray, np.ndarray], None]:
    """``product(a, out)`` writes ``a @ factor`` into ``out`` for ``a`` of ``rows`` rows and a small
    C-contiguous ``factor``, one block of rows at a time (:data:`PRODUCT_MULTIPLY_ADDS`).

    Each row of a product is computed alone, so the blocks give the numbers of one call.
    """
    block = max(1, PRODUCT_MULTIPLY_ADDS // factor.size)
    if rows <= block:
        def whole(a: np.ndarray, out: np.ndarray) -> None:
            np.dot(a, factor, out=out)
        return whole
    bounds = [(lo, min(lo + block, rows)) for lo in range(0, rows, block)]

    def product(a: np.ndarray, out: np.ndarray) -> None:
        for lo, hi in bounds:
            np.dot(a[lo:hi], factor, out=out[lo:hi])

    return product


def _halves(a: np.ndarray, width: int) -> tuple[np.ndarray, np.ndarray]:
    """The views ``a[:, :width]`` and ``a[:, width:]`` of an ``M x 2 width`` array (states beside
    predictor states), for elementwise operations.

    With an even ``width`` each pair of columns is viewed as one complex number (complex
    addition and subtraction are the real ones, componentwise): numpy's inner loop over such a
    view is then not ``width`` numbers long, which made a subtraction of 100,000 x 2 halves ten
    times slower.
    """
    if width % 2 == 0:
        a = a.view(np.complex128)
        width //= 2
    return a[:, :width], a[:, width:]


def _flat(a: np.ndarray) -> np.ndarray:
    """A contiguous ``M x w`` array in the layout :func:`_halves` gives for ``w`` columns."""
    return a.view(np.complex128) if a.shape[1] % 2 == 0 else a


@dataclass(frozen=True, eq=False)
class _Injection:
    """The attacks on one channel, summed over the rows they reach.

    Attributes
    ----------
    index : slice or numpy.ndarray
        The rows they are added to, in the row-stacked state or input (:func:`simulate` keeps
        agent ``i``'s row at ``i * stride``): a strided slice when the attacked agents are
        nearly consecutive (:data:`SLICE_SLACK_ROWS`), else their rows.
    agents : numpy.ndarray
        The agents (ascending, with the leader's offset) whose rows ``index`` selects, in its order.
    dim : int
        Dimension of the values (m for an actuator, n for a sensor).
    attacks : tuple of (numpy.ndarray, Attack)
        Each attack with its agents' positions among the ``width`` rows.
    """

    index: slice | np.ndarray
    agents: np.ndarray
    dim: int
    attacks: tuple[tuple[np.ndarray, Attack], ...]

    @property
    def width(self) -> int:
        """Number of rows ``index`` selects."""
        return self.agents.size

    @classmethod
    def build(cls, attacks: list[Attack], offset: int, stride: int, dim: int) -> _Injection | None:
        """The injection of ``attacks`` (None for none) on agents numbered from ``offset``."""
        if not attacks:
            return None
        agents = [np.array(a.agents) + offset for a in attacks]
        rows = np.unique(np.concatenate(agents))
        lo, hi = int(rows[0]), int(rows[-1]) + 1
        if hi - lo <= rows.size + SLICE_SLACK_ROWS:
            index: slice | np.ndarray = slice(lo * stride, hi * stride, stride)
            rows = np.arange(lo, hi)
        else:
            index = rows * stride
        return cls(index, rows, dim, tuple((np.searchsorted(rows, ag), a) for ag, a in zip(agents, attacks)))

    def blocks(self, size: int) -> Iterator[np.ndarray]:
        """Yield the summed values of consecutive blocks of ``size`` steps from k = 0:
        ``(size, width, dim)``, the attacks added in their order."""
        chunks = [atk.signal.chunks(size, len(atk.agents)) for _, atk in self.attacks]
        while True:
            out = np.zeros((size, self.width, self.dim))
            for (pos, atk), values in zip(self.attacks, chunks):
                out[:, pos] += next(values) if atk.signal.kind == "random" else next(values)[:, None, :]
            yield out


def _stacked(a: np.ndarray, layers: int) -> np.ndarray:
    """The ``M x layers w`` array ``a`` as ``M layers x w`` rows: agent ``i``'s layer ``l`` at row ``i layers + l``."""
    return a.reshape(a.shape[0] * layers, a.shape[1] // layers)


#: The per-agent part of a step, after the product: ``rows(Z, Z_next, Z2, Zn2, active, u0, ua)`` writes the
#: next states into ``Z_next`` (``Z2``, ``Zn2``: both as :func:`_stacked` rows) and, when the compensator is
#: ``active``, the next ``D``; ``u0`` is the leader's input and ``ua`` the actuator injections (None: none).
Rows = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool, np.ndarray | None, np.ndarray | None], None]


def _numpy_rows(LZ: np.ndarray, D: np.ndarray, factors: tuple[np.ndarray, ...], theta: float, compensated: bool,
                act: _Injection | None, relays: np.ndarray, leader: bool) -> Rows:
    """The per-agent part of a step as about ten numpy passes over the agents.

    ``LZ`` and ``D`` are the run's arrays (``Lhat`` times the corrupted states, the
    compensator states), ``factors`` are ``A^T``, ``B^T``, ``-c K^T``, ``c K^T``, and
    ``relays`` flags the agents that add the leader's input (row 0 is the leader when
    ``leader``).
    """
    AT, BT, ncKT, cKT = factors
    (M, width), (n, m) = LZ.shape, (AT.shape[0], BT.shape[0])
    layers = width // n
    V = np.empty((M, layers * m))  # [U | Uhat]
    VB = np.empty_like(LZ)  # V B^T
    LZ2, V2, VB2 = (_stacked(a, layers) for a in (LZ, V, VB))
    times_AT, times_BT, times_ncKT = (_small_product(M * layers, f) for f in (AT, BT, ncKT))
    times_cKT = _small_product(M, cKT)
    relay = (slice(layers, None) if relays[1:].all() and not relays[0]  # their rows, for U and Uhat
             else (np.flatnonzero(relays)[:, None] * layers + np.arange(layers)).ravel())
    if compensated:
        LXc, LXhat = _halves(LZ, n)
        U = _halves(V, m)[0]
        Dv, gap = _flat(D), np.empty((M, n))
        gap_v, DK = _flat(gap), np.empty((M, m))

    def rows(Z: np.ndarray, Z_next: np.ndarray, Z2: np.ndarray, Zn2: np.ndarray, active: bool,
             u0: np.ndarray | None, ua: np.ndarray | None) -> None:
        times_ncKT(LZ2, V2)
        if active:
            np.subtract(U, Dv, out=U)
        if leader:
            V2[relay] += u0
            V2[:layers] = u0
        if ua is not None:
            assert act is not None, "actuator values come only with an actuator injection"
            V2[act.index] += ua
        if active:  # D <- theta ((epshat - epsbar) c K^T + D)
            np.subtract(LXc, LXhat, out=gap_v)
            times_cKT(gap, DK)
            np.add(DK, D, out=DK)
            np.multiply(DK, theta, out=D)
        times_AT(Z2, Zn2)
        times_BT(V2, VB2)
        np.add(Z_next, VB, out=Z_next)

    return rows


def _compiled_rows(LZ: np.ndarray, D: np.ndarray, factors: tuple[np.ndarray, ...], theta: float, compensated: bool,
                   act: _Injection | None, relays: np.ndarray, leader: bool) -> Rows:
    """The per-agent part of a step as one compiled pass (:func:`sim.compiled.step_rows`); arguments as
    :func:`_numpy_rows`."""
    from .compiled import factor, step_rows

    AT, BT, ncKT, cKT = (factor(f) for f in factors)
    m = D.shape[1]
    agents = act.agents if act is not None else np.zeros(0, dtype=np.int64)
    no_values, no_u0 = np.zeros((0, m)), np.zeros(m)

    def rows(Z: np.ndarray, Z_next: np.ndarray, Z2: np.ndarray, Zn2: np.ndarray, active: bool,
             u0: np.ndarray | None, ua: np.ndarray | None) -> None:
        step_rows(Z, LZ, D, Z_next, AT, BT, ncKT, cKT, theta, active, agents, no_values if ua is None else ua,
                  no_u0 if u0 is None else u0, relays, leader)

    return rows


def simulate(case: Case) -> Trajectory:
    """Run a case and return its :class:`Trajectory`.

    The state is kept row-stacked: agent ``i``'s state ``x_i`` beside its predictor state
    ``xhat_i`` (when the predictor runs), so that one sparse product per step gives both
    ``Lhat X^c`` and ``Lhat Xhat`` (the matrix read once), and one small product both next
    states. Attack values are computed a block of steps ahead (:data:`BLOCK_BYTES`); a
    sensor attack is added to the attacked rows for the product and taken off again (the
    saved rows written back, so exactly). Large runs do the rest of a step in one compiled
    pass (:data:`COMPILED_AGENT_STEPS`).

    Parameters
    ----------
    case : Case
        A validated case (see :func:`sim.load_case` and :meth:`sim.Case.from_dict`).

    Raises
    ------
    CaseError
        Naming ``run.steps`` when the run is past :data:`sim.case.MAX_AGENT_STEPS` or would
        record more than :data:`sim.case.MEMORY_BUDGET_BYTES` (checked before allocating).
    """
    design, run, leader = case.design, case.run, case.leader
    check_resources(run, case.graph.n, design.model.n, design.model.m, leader is not None)  # also for a hand-made Case
    A, B, K, c = design.model.A, design.model.B, design.K, design.c
    n, m = A.shape[0], B.shape[1]
    graph = augmented_graph(case.graph, leader) if leader is not None else case.graph
    off = 1 if leader is not None else 0
    N, M = case.graph.n, graph.n
    lhat = graph.normalized_laplacian(sparse=_sparse_product(graph))
    product = _laplacian_product(lhat)
    comp = design.compensator
    fields = set(run.record)
    # the predictor (d11a) feeds only the compensator and what is recorded of it
    predict = comp is not None or bool(fields & {"xhat", "epshat"})
    layers = 2 if predict else 1

    rng = np.random.default_rng(run.seed)
    Z = np.empty((M, layers * n))  # [X | Xhat]
    X = Z[:, :n]
    X[off:] = run.x0 if run.x0 is not None else rng.standard_normal((N, n))
    if leader is not None:
        X[0] = leader.x0 if leader.x0 is not None else rng.standard_normal(n)
    if predict:
        Z[:, n:] = X
        if run.xhat0 is not None:
            Z[off:, n:] = run.xhat0
    Z_next = np.empty_like(Z)
    LZ = np.empty_like(Z)  # Lhat [X^c | Xhat] = -[epsbar | epshat]
    D = np.zeros((M, m))
    Z2, Zn2 = _stacked(Z, layers), _stacked(Z_next, layers)
    # C-contiguous factors (the same numbers as transposed views, and up to five times faster);
    # U = epsbar cK^T = (Lhat X^c)(-cK^T), exactly
    factors = tuple(np.ascontiguousarray(f) for f in (A.T, B.T, -(c * K.T), c * K.T))
    act = _Injection.build([a for a in case.attacks if a.channel == "actuator"], off, layers, m)
    sen = _Injection.build([a for a in case.attacks if a.channel == "sensor"], off, layers, n)
    per_step = m + sum(inj.width * inj.dim for inj in (act, sen) if inj is not None)
    size = max(1, min(run.steps + 1, BLOCK_BYTES // (8 * per_step)))  # steps of attack values computed at once
    act_blocks = act.blocks(size) if act is not None else None
    sen_blocks = sen.blocks(size) if sen is not None else None
    relays = np.zeros(M, dtype=np.bool_)  # the agents that add u_0: the followers, or the listeners
    if leader is not None:
        K0 = leader.sign * leader.K0
        reference = leader.reference.chunks(size)
        relays[1:] = leader.relay == "network"
        relays[np.array(leader.listeners, dtype=int) + 1] = True
    theta, active_from = (comp.theta, comp.start) if comp is not None else (0.0, 0)
    rows = (_compiled_rows if runs_compiled(M, run.steps) else _numpy_rows)(
        LZ, D, factors, theta, comp is not None, act, relays, leader is not None)

    recorded = sorted(set(range(0, run.steps + 1, run.record_every)) | {run.steps})
    dims = {"x": n, "xc": n, "eps": n, "epsbar": n, "epshat": n, "xhat": n, "d": m}
    store = {f: np.empty((len(recorded), N, dims[f])) for f in fields if f != "Gamma"}
    gamma = np.empty(len(recorded)) if "Gamma" in fields else None
    x_leader = np.empty((len(recorded), n)) if leader is not None else None
    recv, send, _ = graph.edge_arrays
    slot, at = 0, recorded[0]

    with np.errstate(over="ignore", invalid="ignore"):
        for first in range(0, run.steps + 1, size):
            ua = next(act_blocks) if act_blocks is not None else None
            xa = next(sen_blocks) if sen_blocks is not None else None
            r = next(reference) if leader is not None else None
            for j in range(min(size, run.steps + 1 - first)):
                k = first + j
                X = Z[:, :n]
                if k == at:
                    for f, value in (("x", X), ("xhat", Z[:, n:]), ("d", D)):
                        if f in store:
                            store[f][slot] = value[off:]
                    if gamma is not None:
                        diff = X[recv] - X[send]
                        gamma[slot] = np.einsum("ij,ij->", diff, diff)
                    if x_leader is not None:
                        x_leader[slot] = X[0]
                if sen is not None and xa is not None:  # xa: sen's values in this block
                    clean = Z2[sen.index].copy()
                    Z2[sen.index] += xa[j]
                product(Z, LZ)
                if k == at:
                    if "xc" in store:
                        store["xc"][slot] = X[off:]
                    for f, value in (("epsbar", LZ[:, :n]), ("epshat", LZ[:, n:])):
                        if f in store:
                            np.negative(value[off:], out=store[f][slot])
                if sen is not None:
                    Z2[sen.index] = clean
                if k == at:
                    if "eps" in store:
                        eps = lhat @ np.ascontiguousarray(X) if sen is not None else LZ[:, :n]
                        np.negative(eps[off:], out=store["eps"][slot])
                    slot += 1
                    at = recorded[slot] if slot < len(recorded) else -1
                if k == run.steps:
                    break

                rows(Z, Z_next, Z2, Zn2, comp is not None and k >= active_from,
                     (K0 @ X[0] + r[j]).reshape(m) if r is not None else None, ua[j] if ua is not None else None)
                Z, Z_next, Z2, Zn2 = Z_next, Z, Zn2, Z2

    return Trajectory(
        k=np.array(recorded),
        **{f: store.get(f) for f in ("x", "xc", "eps", "epsbar", "epshat", "xhat", "d")},
        Gamma=gamma,
        x_leader=x_leader,
        events=_events(case),
    )


def consensus_run(graph: Digraph, step: float, x0: Any, steps: int, normalized: bool = False) -> np.ndarray:
    """Simulate ``x(k+1) = (I - step L) x(k)`` of single integrators in floats (for figures, never a proof).

    Parameters
    ----------
    graph : Digraph
        The communication graph.
    step : float
        The step size ``eps``.
    x0 : array_like
        The ``N`` initial states.
    steps : int
        The steps to run (``>= 0``).
    normalized : bool
        ``L`` the normalized ``Lhat`` (the paper's protocol (3) with ``A = B = K = 1``,
        ``c = step``) instead of the plain Laplacian ``D - A``.

    Returns
    -------
    numpy.ndarray
        ``(steps + 1, N)``: row ``k`` is ``x(k)``. The exact states are
        :func:`verify.systems.consensus_states`.

    Raises
    ------
    ValueError
        If ``x0`` does not hold ``N`` numbers or ``steps`` is negative.
    """
    x = np.asarray(x0, dtype=float).reshape(-1)
    if x.shape != (graph.n,):
        raise ValueError(f"x0 has {x.size} entries; expected {graph.n}, one per agent")
    if steps < 0:
        raise ValueError(f"steps is {steps}; expected an integer >= 0")
    lap = graph.normalized_laplacian(sparse=True) if normalized else sp.csr_matrix(graph.laplacian(sparse=True))
    out = np.empty((steps + 1, graph.n))
    out[0] = x
    for k in range(steps):
        out[k + 1] = out[k] - step * (lap @ out[k])
    return out
