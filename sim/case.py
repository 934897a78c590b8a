"""A case: design + attacks (+ leader) + run settings, from TOML, JSON or a mapping.

The schema is the one of ``DESIGN.md``; every object is validated where it is built and
every error names its field. Decimal numbers are read exactly (see :mod:`sim.values`).
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path
from typing import Any

import numpy as np

from .attack import SIGNAL_KEYS, Attack, Signal
from .design import Design
from .errors import CaseError
from .graph import Digraph
from .model import AgentModel
from .values import choice, integer, matrix, table, vector

TOP_KEYS = ("agents", "graph", "gain", "compensator", "attack", "leader", "run")
RECORDABLE = ("x", "xc", "eps", "epsbar", "epshat", "xhat", "d", "Gamma")


@dataclass(frozen=True, eq=False)
class Leader:
    """The leader-follower variant of the simulation section.

    Agent 0 leads with ``u_0(k) = sign * K0 x_0(k) + r(k)`` and sends its state to the
    ``listeners`` (edge weight ``weights``); followers add the leader's input to their
    own, ``u_i = c K eps_i + u_0``, either all of them (``relay = "network"``, the
    leader's input passed along the network, which the text's "agents reach consensus by
    exchanging states and leader's input" describes) or only the listeners
    (``relay = "listeners"``). The paper prints ``u_0 = K0 x_0 + r`` (``sign = 1``);
    with its AUV gain that leader is unstable (``A + B K0`` has spectral radius 3.5) while
    ``A - B K0`` is stable, so the examples state ``sign = -1``.
    """

    K0: np.ndarray
    sign: float
    reference: Signal
    listeners: tuple[int, ...]
    weights: np.ndarray
    relay: str
    x0: np.ndarray | None


@dataclass(frozen=True, eq=False)
class RunSettings:
    """Steps, seed, initial states and what to record.

    ``x0`` (N x n) defaults to standard normal draws from ``seed``; ``xhat0`` defaults to
    ``x0``. Every ``record_every``-th step is recorded, and always the last one.
    """

    steps: int = 400
    seed: int = 0
    x0: np.ndarray | None = None
    xhat0: np.ndarray | None = None
    record_every: int = 1
    record: tuple[str, ...] = RECORDABLE


@dataclass(frozen=True, eq=False)
class Case:
    """Everything :func:`sim.simulate` needs; ``spec`` is the mapping it was built from."""

    design: Design
    attacks: tuple[Attack, ...]
    leader: Leader | None
    run: RunSettings
    spec: dict[str, Any]

    @property
    def graph(self) -> Digraph:
        """The followers' communication graph."""
        return self.design.graph

    @property
    def model(self) -> AgentModel:
        """The agents' dynamics."""
        return self.design.model

    @classmethod
    def from_dict(cls, spec: Any) -> Case:
        """Validate a case given as a mapping with the keys of the schema."""
        table(spec, "", TOP_KEYS)
        for key in ("agents", "graph", "gain"):
            if key not in spec:
                raise CaseError(key, "missing; a case needs [agents], [graph] and [gain]")
        model = _model(spec["agents"])
        graph = _graph(spec["graph"])
        gain = table(spec["gain"], "gain", ("K", "Q", "R", "c"))
        comp = spec.get("compensator")
        if comp is not None:
            table(comp, "compensator", ("theta", "start"))
        run_spec = table(spec.get("run", {}), "run", ("steps", "seed", "x0", "xhat0", "record_every", "record"))
        seed = integer(run_spec.get("seed", 0), "run.seed", minimum=0)
        leader = _leader(spec["leader"], model, graph, seed) if "leader" in spec else None
        if leader is None:
            graph.require_spanning_tree()
        design = Design.build(model, graph, gain, comp)
        attacks_spec = spec.get("attack", [])
        if isinstance(attacks_spec, dict):
            attacks_spec = [attacks_spec]
        if not isinstance(attacks_spec, list):
            raise CaseError("attack", f"expected a list of [[attack]] tables; found {attacks_spec!r}")
        attacks = tuple(
            Attack.from_table(a, graph.n, model.n, model.m, f"attack[{i + 1}]", default_seed=seed + i + 1)
            for i, a in enumerate(attacks_spec)
        )
        run = _run(run_spec, graph.n, model.n, seed)
        return cls(design, attacks, leader, run, _plain(spec))


def _model(spec: Any) -> AgentModel:
    table(spec, "agents", ("model", "A", "B"))
    if "model" in spec:
        if "A" in spec or "B" in spec:
            raise CaseError("agents", "expected either model or A and B; found both")
        return AgentModel.named(spec["model"])
    for key in ("A", "B"):
        if key not in spec:
            raise CaseError(f"agents.{key}", 'missing; expected A and B matrices or model = "auv-diving" | "oscillator" | "single-integrator"')
    return AgentModel.from_matrices(spec["A"], spec["B"])


def _graph(spec: Any) -> Digraph:
    table(spec, "graph", ("adjacency", "edges", "agents", "name", "seed"))
    given = [k for k in ("adjacency", "edges", "name") if k in spec]
    if len(given) != 1:
        raise CaseError("graph", f"expected exactly one of adjacency, edges, name; found {given or 'none'}")
    if "name" in spec:
        seed = integer(spec["seed"], "graph.seed", minimum=0) if "seed" in spec else None
        return Digraph.named(spec["name"], seed=seed)
    if "edges" in spec:
        n = integer(spec["agents"], "graph.agents", minimum=1) if "agents" in spec else None
        return Digraph.from_edges(spec["edges"], n_agents=n)
    return Digraph.from_adjacency(spec["adjacency"])


def _leader(spec: Any, model: AgentModel, graph: Digraph, seed: int) -> Leader:
    table(spec, "leader", ("K0", "sign", "reference", "listeners", "weights", "relay", "x0"))
    if "K0" in spec:
        k0, _ = matrix(spec["K0"], "leader.K0")
    elif model.K0 is not None:
        k0 = model.K0
    else:
        raise CaseError("leader.K0", "missing; expected the leader's m x n feedback gain")
    if k0.shape != (model.m, model.n):
        raise CaseError("leader.K0", f"has shape {k0.shape[0]} x {k0.shape[1]}; expected {model.m} x {model.n}")
    sign = spec.get("sign", 1)
    if sign not in (1, -1):
        raise CaseError("leader.sign", f"expected 1 (u0 = K0 x0 + r, as printed) or -1 (u0 = -K0 x0 + r); found {sign!r}")
    ref_spec = table(spec.get("reference", {"signal": "const", "amplitude": 0}), "leader.reference", SIGNAL_KEYS)
    reference = Signal.from_table(ref_spec, model.m, "leader.reference", default_seed=seed)
    raw = spec.get("listeners")
    if not isinstance(raw, list) or not raw:
        raise CaseError("leader.listeners", f"expected a non-empty list of follower numbers 1..{graph.n}; found {raw!r}")
    listeners = []
    for a in raw:
        a = integer(a, "leader.listeners")
        if not 1 <= a <= graph.n:
            raise CaseError("leader.listeners", f"expected follower numbers in 1..{graph.n}; found {a}")
        listeners.append(a - 1)
    weights = vector(spec["weights"], "leader.weights", len(listeners)) if "weights" in spec else np.ones(len(listeners))
    if np.any(weights <= 0):
        raise CaseError("leader.weights", f"expected positive weights; found {weights.min()}")
    relay = choice(spec.get("relay", "network"), "leader.relay", ("network", "listeners"))
    x0 = vector(spec["x0"], "leader.x0", model.n) if "x0" in spec else None
    leader = Leader(k0, float(sign), reference, tuple(listeners), weights, relay, x0)
    augmented_graph(graph, leader).require_spanning_tree("leader.listeners")
    return leader


def augmented_graph(graph: Digraph, leader: Leader) -> Digraph:
    """The graph of leader (node 0) and followers (nodes 1..N), leader -> listeners."""
    import scipy.sparse as sp

    n = graph.n
    adj = sp.lil_matrix((n + 1, n + 1))
    adj[1:, 1:] = graph.adjacency
    for i, w in zip(leader.listeners, leader.weights):
        adj[i + 1, 0] = w
    return Digraph(sp.csr_matrix(adj))


def _run(spec: dict[str, Any], n_agents: int, n: int, seed: int) -> RunSettings:
    steps = integer(spec.get("steps", 400), "run.steps", minimum=1)
    every = integer(spec.get("record_every", 1), "run.record_every", minimum=1)
    states = {}
    for key in ("x0", "xhat0"):
        if key in spec:
            arr, _ = matrix(spec[key], f"run.{key}")
            if arr.shape != (n_agents, n):
                raise CaseError(f"run.{key}", f"has shape {arr.shape[0]} x {arr.shape[1]}; expected {n_agents} x {n} (N agents x n states)")
            states[key] = arr
    record = spec.get("record", list(RECORDABLE))
    if not isinstance(record, list) or not record:
        raise CaseError("run.record", f"expected a non-empty list of {', '.join(RECORDABLE)}; found {record!r}")
    fields = tuple(choice(r, "run.record", RECORDABLE) for r in record)
    return RunSettings(steps, seed, states.get("x0"), states.get("xhat0"), every, fields)


def _plain(value: Any) -> Any:
    """The spec with exact decimals turned into floats (JSON- and TOML-ready)."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, Decimal):
        return float(value)
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value


def parse_spec(text: str, source: str, fmt: str = "toml") -> dict[str, Any]:
    """Parse case text (``fmt`` "toml" or "json") into a dict, decimals as :class:`decimal.Decimal`.

    Raises
    ------
    CaseError
        Naming ``source`` when the text is not valid TOML/JSON or not a table.
    """
    if fmt == "json":
        try:
            spec = json.loads(text, parse_float=Decimal, parse_constant=lambda s: math.nan)
        except json.JSONDecodeError as exc:
            raise CaseError(source, f"is not valid JSON: {exc}") from None
    else:
        try:
            spec = tomllib.loads(text, parse_float=Decimal)
        except tomllib.TOMLDecodeError as exc:
            raise CaseError(source, f"is not valid TOML: {exc}") from None
    if not isinstance(spec, dict):
        raise CaseError(source, f"expected a table at the top level; found {type(spec).__name__}")
    return spec


def read_spec(path: str | Path) -> dict[str, Any]:
    """Read a ``.toml`` or ``.json`` case file into a dict, every decimal exact (not validated).

    Raises
    ------
    CaseError
        If the file is missing or not valid TOML/JSON.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise CaseError(str(path), f"cannot be read ({exc.strerror or exc})") from None
    return parse_spec(text, str(path), "json" if path.suffix.lower() == ".json" else "toml")


def load_case(path: str | Path) -> Case:
    """Read and validate a case from a ``.toml`` or ``.json`` file.

    Raises
    ------
    CaseError
        If the file is missing, not valid TOML/JSON, or any field is invalid.
    """
    return Case.from_dict(read_spec(path))
