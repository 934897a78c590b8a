"""A case: design + attacks (+ leader) + run settings, from TOML, JSON or a mapping.

The schema is the one of ``docs/contracts.md, "Case schema"``; every object is validated where it is built and
every error names its field. Decimal numbers are read exactly (see :mod:`sim.values`).
"""

from __future__ import annotations

import errno
import json
import math
import os
import stat
import tomllib
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from .attack import SIGNAL_KEYS, Attack, Signal
from .design import Design
from .errors import CaseError
from .graph import Digraph, _exact_entries
from .model import NAMED_MODELS, AgentModel
from .values import (
    MAX_DIGITS,
    MAX_FILE_BYTES,
    MAX_NESTING,
    check_nesting,
    choice,
    describe,
    exact_vector,
    integer,
    matrix,
    table,
    vector,
)

TOP_KEYS = ("agents", "graph", "gain", "compensator", "attack", "leader", "run")
RECORDABLE = ("x", "xc", "eps", "epsbar", "epshat", "xhat", "d", "Gamma")

#: Most bytes a simulation may record (2 GiB): recorded steps (``steps / record_every + 1``)
#: x agents x components (n, or m for ``d``) x 8 bytes, summed over ``run.record`` (plus the
#: leader's state and ``Gamma``). Checked when the case is validated, before any allocation.
MEMORY_BUDGET_BYTES = 2 * 2**30
#: Most work a simulation may do, in agent-steps: ``run.steps`` x (agents, leader included,
#: + :data:`STEP_OVERHEAD_AGENTS`), about two minutes on one core.
MAX_AGENT_STEPS = 2 * 10**9
#: The fixed cost of one step, in agent-steps (measured: about 25 us a step on a few agents,
#: 76 ns an agent-step at 100,000 agents), so that long runs of small networks are bounded too.
STEP_OVERHEAD_AGENTS = 400

#: The keys each signal kind reads (``Signal.stream``); any other signal key would be ignored,
#: so a case that gives one is rejected.
SIGNAL_USES = {
    "const": ("signal", "amplitude", "vector", "start"),
    "sin": ("signal", "amplitude", "frequency", "phase", "vector", "start"),
    "imp": ("signal", "amplitude", "start", "W", "f0", "C"),
    "random": ("signal", "amplitude", "start", "seed"),
}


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
    exact_weights: tuple[Fraction, ...] | None = None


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
    def from_dict(cls, spec: Any, *, spanning_tree: bool = True) -> Case:
        """Validate a case given as a mapping with the keys of the schema.

        ``spanning_tree`` (the schema's default): the graph must have a spanning tree
        (Assumption 1), with the leader when there is one. ``False`` admits every digraph:
        for a paper whose claims are about digraphs without one (``theorems.Paper.validate``).
        """
        table(spec, "", TOP_KEYS)
        check_nesting(spec, "case")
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
        leader = _leader(spec["leader"], model, graph, seed, spanning_tree) if "leader" in spec else None
        if leader is None and spanning_tree:
            graph.require_spanning_tree()
        design = Design.build(model, graph, gain, comp)
        attacks_spec = spec.get("attack", [])
        if isinstance(attacks_spec, dict):
            attacks_spec = [attacks_spec]
        if not isinstance(attacks_spec, list):
            raise CaseError("attack", f"expected a list of [[attack]] tables; found {attacks_spec!r}")
        attacks = tuple(
            Attack.from_table(_used_signal_keys(a, f"attack[{i + 1}]"), graph.n, model.n, model.m, f"attack[{i + 1}]",
                              default_seed=seed + i + 1)
            for i, a in enumerate(attacks_spec)
        )
        run = _run(run_spec, graph.n, model.n, seed)  # its resources are checked by simulate(), which uses them
        return cls(design, attacks, leader, run, _plain(spec))


def _model(spec: Any) -> AgentModel:
    table(spec, "agents", ("model", "A", "B"))
    if "model" in spec:
        if "A" in spec or "B" in spec:
            raise CaseError("agents", "expected either model or A and B; found both")
        if not isinstance(spec["model"], str):
            raise CaseError("agents.model", f"expected one of {', '.join(NAMED_MODELS)}; found {describe(spec['model'])}")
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
    if "seed" in spec and not (isinstance(spec.get("name"), str) and spec["name"].startswith("random:")):
        raise CaseError("graph.seed", "expected only beside name = \"random:N\" (it seeds that graph); found it beside "
                        + next(k for k in ("name", "edges", "adjacency") if k in spec))
    if "agents" in spec and "edges" not in spec:
        raise CaseError("graph.agents", "expected only beside edges (it sets the number of agents); found it beside "
                        + next(k for k in ("name", "adjacency") if k in spec))
    if "name" in spec:
        seed = integer(spec["seed"], "graph.seed", minimum=0) if "seed" in spec else None
        if seed is not None and spec["name"].count(":") > 1:
            raise CaseError("graph.seed", f"expected the seed in graph.name or in graph.seed, not both; found both (name = {spec['name']!r})")
        return Digraph.named(spec["name"], seed=seed)
    if "edges" in spec:
        n = integer(spec["agents"], "graph.agents", minimum=1) if "agents" in spec else None
        return Digraph.from_edges(spec["edges"], n_agents=n)
    return Digraph.from_adjacency(spec["adjacency"])


def _leader(spec: Any, model: AgentModel, graph: Digraph, seed: int, spanning_tree: bool = True) -> Leader:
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
    if isinstance(sign, bool) or not isinstance(sign, (int, Decimal, float)) or sign not in (1, -1):
        raise CaseError("leader.sign", f"expected 1 (u0 = K0 x0 + r, as printed) or -1 (u0 = -K0 x0 + r); found {sign!r}")
    ref_spec = table(spec.get("reference", {"signal": "const", "amplitude": 0}), "leader.reference", SIGNAL_KEYS)
    ref_spec = _used_signal_keys(ref_spec, "leader.reference")
    reference = Signal.from_table(ref_spec, model.m, "leader.reference", default_seed=seed)
    raw = spec.get("listeners")
    if not isinstance(raw, list) or not raw:
        raise CaseError("leader.listeners", f"expected a non-empty list of follower numbers 1..{graph.n}; found {raw!r}")
    listeners = []
    for a in raw:
        a = integer(a, "leader.listeners")
        if not 1 <= a <= graph.n:
            raise CaseError("leader.listeners", f"expected follower numbers in 1..{graph.n}; found {a}")
        if a - 1 in listeners:
            raise CaseError("leader.listeners", f"expected each follower once; found {a} twice")
        listeners.append(a - 1)
    exact = exact_vector(spec["weights"], "leader.weights", len(listeners)) if "weights" in spec else [Fraction(1)] * len(listeners)
    weights = np.array([float(w) for w in exact])
    if np.any(weights <= 0):
        raise CaseError("leader.weights", f"expected positive weights; found {weights.min()}")
    relay = choice(spec.get("relay", "network"), "leader.relay", ("network", "listeners"))
    x0 = vector(spec["x0"], "leader.x0", model.n) if "x0" in spec else None
    leader = Leader(k0, float(sign), reference, tuple(listeners), weights, relay, x0, tuple(exact))
    if spanning_tree:
        augmented_graph(graph, leader).require_spanning_tree("leader.listeners")
    return leader


T = TypeVar("T")


def _used_signal_keys(spec: T, field: str) -> T:
    """Reject a signal key that the table's kind would ignore (e.g. ``frequency`` of a const)."""
    if not isinstance(spec, dict):
        return spec
    kind = spec.get("signal")
    uses = SIGNAL_USES.get(kind) if isinstance(kind, str) else None
    if uses is None:
        return spec  # a missing or unknown signal gets its own error
    for key in SIGNAL_KEYS:
        if key in spec and key not in uses:
            raise CaseError(f"{field}.{key}", f"expected only {', '.join(uses[1:])} beside signal = {kind!r}; found {key}, which it does not use")
    return spec


def augmented_graph(graph: Digraph, leader: Leader) -> Digraph:
    """The graph of leader (node 0) and followers (nodes 1..N), leader -> listeners.

    The weights as written stay exact (:attr:`sim.Digraph.exact_weights`): the followers'
    and the leader's (``leader.exact_weights``).
    """
    import scipy.sparse as sp

    n = graph.n
    followers = sp.coo_matrix(graph.adjacency)  # sparse throughout: O(edges) memory at any N
    listeners = np.asarray(leader.listeners, dtype=np.int64)
    rows = np.concatenate([followers.row + 1, listeners + 1])
    cols = np.concatenate([followers.col + 1, np.zeros(len(listeners), dtype=np.int64)])
    data = np.concatenate([followers.data, np.asarray(leader.weights, dtype=float)])
    adj = sp.csr_matrix((data, (rows, cols)), shape=(n + 1, n + 1))
    exact = {(i + 1, j + 1): q for (i, j), q in (graph.exact_weights or {}).items()}
    if leader.exact_weights is not None:
        exact.update({(i + 1, 0): q for i, q in zip(leader.listeners, leader.exact_weights)})
    return Digraph(adj, exact_weights=_exact_entries(exact.items()))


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


def recorded_bytes(run: RunSettings, n_agents: int, n: int, m: int, leader: bool = False) -> int:
    """The bytes :func:`sim.simulate` allocates to record ``run`` (see :data:`MEMORY_BUDGET_BYTES`)."""
    slots = run.steps // run.record_every + 2  # every record_every-th step from 0, and the last one
    per_slot = sum(1 if f == "Gamma" else n_agents * (m if f == "d" else n) for f in set(run.record))
    if leader:
        per_slot += n
    return slots * per_slot * 8


def check_resources(run: RunSettings, n_agents: int, n: int, m: int, leader: bool = False) -> None:
    """Refuse a run past :data:`MAX_AGENT_STEPS` or :data:`MEMORY_BUDGET_BYTES`, before any allocation.

    Raises
    ------
    CaseError
        Naming ``run.steps``.
    """
    work = run.steps * (n_agents + (1 if leader else 0) + STEP_OVERHEAD_AGENTS)
    if work > MAX_AGENT_STEPS:
        raise CaseError("run.steps", f"expected run.steps x (agents + {STEP_OVERHEAD_AGENTS}) of at most "
                        f"{MAX_AGENT_STEPS:.0e} agent-steps (MAX_AGENT_STEPS, about two minutes); found {run.steps} steps, "
                        f"{work:.3g} agent-steps")
    need = recorded_bytes(run, n_agents, n, m, leader)
    if need > MEMORY_BUDGET_BYTES:
        raise CaseError("run.steps", f"expected a run that records at most {MEMORY_BUDGET_BYTES / 2**30:g} GiB "
                        f"(MEMORY_BUDGET_BYTES); found {run.steps} steps recording {need / 2**30:.3g} GiB "
                        "(a larger run.record_every or a shorter run.record reduces it)")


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


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def parse_spec(text: str, source: str, fmt: str = "toml") -> dict[str, Any]:
    """Parse case text (``fmt`` "toml" or "json") into a dict, decimals as :class:`decimal.Decimal`.

    JSON objects must not repeat a key (TOML forbids it already). Integers longer than
    :data:`sim.values.MAX_DIGITS` digits and nesting deeper than
    :data:`sim.values.MAX_NESTING` are rejected here; the other limits of
    :mod:`sim.values` are checked field by field when the case is validated.

    Raises
    ------
    CaseError
        Naming ``source`` when the text is not valid TOML/JSON or not a table.
    """

    def unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key, value in pairs:
            if key in out:
                raise CaseError(source, f"expected each key once in a JSON object; found {describe(key)} twice")
            out[key] = value
        return out

    def short_int(digits: str) -> int:
        if len(digits.lstrip("-")) > MAX_DIGITS:
            raise CaseError(source, f"expected integers of at most {MAX_DIGITS} digits; found one of {len(digits.lstrip('-'))}")
        return int(digits)

    try:
        if fmt == "json":
            try:
                spec = json.loads(text, parse_float=Decimal, parse_int=short_int,
                                  parse_constant=lambda s: math.nan, object_pairs_hook=unique_keys)
            except json.JSONDecodeError as exc:
                raise CaseError(source, f"is not valid JSON: {_one_line(exc)}") from None
        else:
            try:
                spec = tomllib.loads(text, parse_float=Decimal)
            except tomllib.TOMLDecodeError as exc:
                raise CaseError(source, f"is not valid TOML: {_one_line(exc)}") from None
    except CaseError:
        raise
    except RecursionError:
        raise CaseError(source, f"expected tables and lists nested at most {MAX_NESTING} deep; found far deeper nesting") from None
    except ValueError as exc:  # e.g. an integer past Python's int-string limit (4300 digits)
        if "digits" in str(exc):
            raise CaseError(source, f"expected integers of at most {MAX_DIGITS} digits; found a longer one") from None
        raise CaseError(source, f"expected a valid {fmt.upper()} document; found {_one_line(exc)}") from None
    if not isinstance(spec, dict):
        raise CaseError(source, f"expected a table at the top level; found {type(spec).__name__}")
    check_nesting(spec, source)
    return spec


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def read_text(path: str | Path) -> str:
    """The UTF-8 text of a regular file of at most :data:`sim.values.MAX_FILE_BYTES` bytes.

    The file is opened without blocking (a FIFO cannot hang the read) and checked with
    ``fstat`` on the open descriptor; at most one byte past the limit is read.

    Raises
    ------
    CaseError
        Naming ``path`` when it is missing, unreadable, not a regular file, too large or
        not UTF-8.
    """
    name = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        if exc.errno == errno.EISDIR:
            raise CaseError(name, "expected a regular file; found a folder") from None
        raise CaseError(name, f"cannot be read ({exc.strerror or exc})") from None
    except ValueError as exc:  # e.g. a NUL byte in the path
        raise CaseError(name, f"expected a file name; found {_one_line(exc)}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise CaseError(name, f"expected a regular file; found {_kind(info.st_mode)}")
        if info.st_size > MAX_FILE_BYTES:
            raise CaseError(name, f"expected a case file of at most {MAX_FILE_BYTES} bytes; found {info.st_size}")
        with os.fdopen(fd, "rb", closefd=False) as handle:
            data = handle.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise CaseError(name, f"cannot be read ({exc.strerror or exc})") from None
    finally:
        os.close(fd)
    if len(data) > MAX_FILE_BYTES:
        raise CaseError(name, f"expected a case file of at most {MAX_FILE_BYTES} bytes; found more")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        hint = " (a UTF-16 byte-order mark)" if data[:2] in (b"\xff\xfe", b"\xfe\xff") else ""
        raise CaseError(name, f"expected UTF-8 text; found the byte 0x{data[exc.start]:02x} at offset {exc.start}{hint}") from None


def read_spec(path: str | Path) -> dict[str, Any]:
    """Read a ``.toml`` or ``.json`` case file into a dict, every decimal exact (not validated).

    Raises
    ------
    CaseError
        If the file is missing, not a regular UTF-8 file within the size limit, or not
        valid TOML/JSON (see :func:`read_text` and :func:`parse_spec`).
    """
    path = Path(path)
    return parse_spec(read_text(path), str(path), "json" if path.suffix.lower() == ".json" else "toml")


def validate_spec(spec: dict[str, Any], source: str, *, spanning_tree: bool = True) -> Case:
    """:meth:`Case.from_dict` for input read from ``source``: every failure is a CaseError.

    ``spanning_tree=False`` admits digraphs without a spanning tree (see :meth:`Case.from_dict`).

    A numeric or structural failure that the field checks did not name (numpy's or
    scipy's ``ValueError``, ``LinAlgError``, an ``ArithmeticError``, a ``TypeError`` on an
    unexpected value, a ``RecursionError``) is still bad input, reported against ``source``.
    """
    try:
        return Case.from_dict(spec, spanning_tree=spanning_tree)
    except CaseError:
        raise
    except (ArithmeticError, ValueError, TypeError, RecursionError) as exc:
        detail = _one_line(f"{type(exc).__name__}: {exc}")
        detail = detail if len(detail) <= 200 else detail[:197] + "..."
        raise CaseError(source, f"expected a case whose values can be checked; found one that fails validation ({detail})") from None


def load_case(path: str | Path) -> Case:
    """Read and validate a case from a ``.toml`` or ``.json`` file.

    Raises
    ------
    CaseError
        If the file is missing, not valid TOML/JSON, or any field is invalid.
    """
    return validate_spec(read_spec(path), str(path))
