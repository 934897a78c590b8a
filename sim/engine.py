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

``Lhat`` is sparse above :data:`sim.graph.SPARSE_THRESHOLD` agents; there is no Python
loop over agents. The predictor runs in both protocols (it is the attack-free reference,
the "desired consensus" of Lemma 3); ``D`` stays zero under the standard protocol and
before the compensator's ``start``. With a leader (agent 0, see :class:`sim.case.Leader`)
the graph is augmented by the leader and its edges to the listeners, the leader applies
``u_0 = sign K0 x_0 + r(k)`` and the followers (and their predictors) add ``u_0``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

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


def _finite_or_none(a: np.ndarray) -> Any:
    if np.all(np.isfinite(a)):
        return a.tolist()
    return np.where(np.isfinite(a), a, None).tolist()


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


def _sparse_product(graph: Digraph) -> bool:
    """Whether ``Lhat @ X`` is faster sparse: from :data:`DENSE_BELOW` agents on, unless dense
    (a nonzero in more than one entry of 8, diagonal included)."""
    n = graph.n
    return n >= DENSE_BELOW and 8 * (graph.adjacency.nnz + n) < n * n


def simulate(case: Case) -> Trajectory:
    """Run a case and return its :class:`Trajectory`.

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

    rng = np.random.default_rng(run.seed)
    X = np.zeros((M, n))
    X[off:] = run.x0 if run.x0 is not None else rng.standard_normal((N, n))
    if leader is not None:
        X[0] = leader.x0 if leader.x0 is not None else rng.standard_normal(n)
    Xhat = X.copy()
    if run.xhat0 is not None:
        Xhat[off:] = run.xhat0
    D = np.zeros((M, m))

    AT, BT, cKT = A.T, B.T, c * K.T
    actuator = [(np.array(a.agents) + off, a.signal.stream(len(a.agents))) for a in case.attacks if a.channel == "actuator"]
    sensor_attacks = [a for a in case.attacks if a.channel == "sensor"]
    sensor_rows = np.unique(np.concatenate([np.array(a.agents) + off for a in sensor_attacks])) if sensor_attacks else None
    sensor = [
        (np.searchsorted(sensor_rows, np.array(a.agents) + off), a.signal.stream(len(a.agents))) for a in sensor_attacks
    ]
    comp = design.compensator
    if leader is not None:
        K0 = leader.sign * leader.K0
        reference = leader.reference.stream()
        relay = np.arange(1, M) if leader.relay == "network" else np.array(leader.listeners) + 1

    recorded = sorted(set(range(0, run.steps + 1, run.record_every)) | {run.steps})
    fields = set(run.record)
    dims = {"x": n, "xc": n, "eps": n, "epsbar": n, "epshat": n, "xhat": n, "d": m}
    store = {f: np.empty((len(recorded), N, dims[f])) for f in fields if f != "Gamma"}
    gamma = np.empty(len(recorded)) if "Gamma" in fields else None
    x_leader = np.empty((len(recorded), n)) if leader is not None else None
    recv, send, _ = graph.edge_arrays
    slot = 0
    # the predictor (d11a) feeds only the compensator and what is recorded of it
    predict = comp is not None or bool(fields & {"xhat", "epshat"})

    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(run.steps + 1):
            if sensor_attacks:
                Xa = np.zeros((sensor_rows.size, n))
                for pos, stream in sensor:
                    Xa[pos] += next(stream)
                Xc = X.copy()
                Xc[sensor_rows] += Xa
                epsbar = -(lhat @ Xc)
                eps = -(lhat @ X) if "eps" in fields and slot < len(recorded) and recorded[slot] == k else None
            else:
                Xc = X
                epsbar = eps = -(lhat @ X)
            epshat = -(lhat @ Xhat) if predict else None

            if slot < len(recorded) and recorded[slot] == k:
                values = {"x": X, "xc": Xc, "eps": eps, "epsbar": epsbar, "epshat": epshat, "xhat": Xhat, "d": D}
                for f, arr in store.items():
                    arr[slot] = values[f][off:]
                if gamma is not None:
                    diff = X[recv] - X[send]
                    gamma[slot] = np.einsum("ij,ij->", diff, diff)
                if x_leader is not None:
                    x_leader[slot] = X[0]
                slot += 1
            if k == run.steps:
                break

            U = epsbar @ cKT
            Uhat = epshat @ cKT if predict else None
            active = comp is not None and k >= comp.start
            if active:
                U -= D
            if leader is not None:
                u0 = K0 @ X[0] + next(reference)
                U[relay] += u0
                U[0] = u0
                if predict:
                    Uhat[relay] += u0
                    Uhat[0] = u0
            for rows, stream in actuator:
                U[rows] += next(stream)
            if active:
                D = comp.theta * ((epshat - epsbar) @ cKT + D)
            X = X @ AT + U @ BT
            if predict:
                Xhat = Xhat @ AT + Uhat @ BT

    return Trajectory(
        k=np.array(recorded),
        **{f: store.get(f) for f in ("x", "xc", "eps", "epsbar", "epshat", "xhat", "d")},
        Gamma=gamma,
        x_leader=x_leader,
        events=_events(case),
    )
