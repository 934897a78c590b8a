"""The sweep file of ``dmas-verify sweep SWEEP.toml``: its format, its validation, and the points it spans.

Two tables, nothing else::

    [base]                      # a case (docs/contracts.md, "Case schema"), without the swept parts
    agents = { model = "oscillator" }
    gain = { Q = "identity", R = "identity" }      # no c: it is swept
    compensator = { start = 0 }                    # no theta: it is swept
    [[base.attack]]
    agent = 2
    channel = "actuator"
    signal = "sin"
    amplitude = 1.0
    frequency = 1.0
    [base.run]
    steps = 200

    [sweep]
    graphs = ["cycle:6", "random:6:3"]             # names (Digraph.named), or tables {label = ..., edges = ...}
    c = { from = 0.2, to = 2.0, points = 10 }      # a linear grid, or a list of values: c = [0.5, 1.0]
    theta = [0.1, 0.3, 0.5]
    mode = "certify"                               # or "simulate"; default "certify"
    sample = "grid"                                # or { random = N, seed = S }; default "grid"
    # optional axes:
    # QR = [{ label = "Q = R = I", Q = "identity", R = "identity" }, { label = "R = 10", R = [[10]] }]
    # [[sweep.attacks]]                            # each a labelled list of [[attack]] tables
    # label = "none"
    # attack = []

Rules (every breach is one line naming the file and the field, exit status 2, nothing written):

- ``[sweep]`` keys: ``graphs``, ``c``, ``theta``, ``QR``, ``attacks``, ``mode``, ``sample``; any
  other key, here or in the tables of ``[base]`` and of the axes, is an error.
- A swept part is given once: ``graphs`` or ``[base.graph]``, ``c`` or ``base.gain.c``,
  ``theta`` or ``base.compensator.theta``, ``QR`` or ``K``/``Q``/``R`` in ``[base.gain]``,
  ``attacks`` or ``[[base.attack]]``; both is an error. ``graphs`` and ``c`` are needed (here
  or in the base); without ``theta`` the compensator is the base's (or there is none).
- An axis is a non-empty list of distinct values, or ``{from, to, points}`` (``from < to``,
  ``points >= 2``): ``from + (to - from) i / (points - 1)`` for ``i = 0 .. points - 1``,
  rounded to :data:`DIGITS` significant digits, the value written to the case and certified.
  Graph, ``QR`` and attack labels are distinct; a graph given as a table needs a ``label``.
- ``sample = "grid"``: every point of the product graphs x QR x attacks x c x theta, in that
  order (theta varies fastest), at most :data:`MAX_POINTS`. ``{random = N, seed = S}``: N
  points drawn without replacement from that grid (at most :data:`MAX_GRID_POINTS`), in grid
  order; N at most :data:`MAX_POINTS`. Sizes are checked before anything is built.
- Every point is a full case (base + its axis values) validated by the one validator
  (:func:`sim.case.validate_spec`). An invalid point (c <= 0, an attacked agent past the
  graph, ...) is an error that names the point, never a skipped point: the first point of
  every graph x QR x attack slice that has points to run and the points at the ends of the
  c and theta axes are validated before any work, every point again where it runs.
- ``mode = "simulate"`` records what its summary needs, so ``base.run.record`` is refused.
"""

from __future__ import annotations

import copy
import enum
import math
from dataclasses import dataclass, replace
from decimal import Decimal, localcontext
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from sim import Case, CaseError, read_spec
from sim.case import TOP_KEYS, check_resources, validate_spec
from sim.values import choice, describe, exact_scalar, integer, table

#: Most points a sweep runs.
MAX_POINTS = 100_000
#: Largest grid that ``sample = {random = N}`` draws from.
MAX_GRID_POINTS = 10**9
#: Significant digits of the values of a ``{from, to, points}`` axis.
DIGITS = 15

SWEEP_KEYS = ("graphs", "c", "theta", "QR", "attacks", "mode", "sample")
#: What a simulated point records (its summary needs them).
SIM_RECORD = ("x", "xhat", "eps", "Gamma")


class Mode(enum.Enum):
    """What is done at each point."""

    CERTIFY = "certify"
    SIMULATE = "simulate"


@dataclass(frozen=True)
class Choice:
    """One value of a labelled axis: a graph table, a ``[gain]`` fragment or a list of attacks."""

    label: str
    value: Any


@dataclass(frozen=True)
class Point:
    """One point of a sweep: its number in the run (1-based; None if not sampled) and its case dict."""

    number: int | None
    graph: str
    qr: str | None
    attack: str | None
    c: Any
    theta: Any
    spec: dict[str, Any]

    def describe(self) -> str:
        """The point's axis values, for messages."""
        parts = [f"graph {self.graph}"]
        parts += [f"QR {self.qr}"] if self.qr is not None else []
        parts += [f"attack {self.attack}"] if self.attack is not None else []
        parts.append(f"c = {as_written(self.c)}")
        parts += [f"theta = {as_written(self.theta)}"] if self.theta is not None else []
        head = f"point {self.number}" if self.number is not None else "grid point"
        return f"{head} ({', '.join(parts)})"


@dataclass(frozen=True)
class Sweep:
    """A validated sweep file (see the module docstring)."""

    source: str
    base: dict[str, Any]
    graphs: tuple[Choice, ...]
    qr: tuple[Choice, ...] | None
    attacks: tuple[Choice, ...] | None
    c: tuple[Any, ...]
    theta: tuple[Any, ...] | None
    mode: Mode
    random: tuple[int, int] | None  # (N, seed) of sample = {random = N, seed = S}

    @property
    def shape(self) -> tuple[int, int, int, int, int]:
        """Lengths of the axes graphs, QR, attacks, c, theta (1 for an axis not swept)."""
        return (len(self.graphs), len(self.qr or (None,)), len(self.attacks or (None,)), len(self.c),
                len(self.theta or (None,)))

    @property
    def grid_size(self) -> int:
        """Points of the whole grid."""
        return math.prod(self.shape)

    def sampled(self) -> np.ndarray:
        """The grid indices of the points run, in grid order."""
        if self.random is None:
            return np.arange(self.grid_size)
        n, seed = self.random
        return np.sort(np.random.default_rng(seed).choice(self.grid_size, size=n, replace=False))

    def point(self, flat: int, number: int | None) -> Point:
        """The point at grid index ``flat``: the base with its axis values put in."""
        g, q, a, i, j = (int(v) for v in np.unravel_index(flat, self.shape))
        spec = copy.deepcopy(self.base)
        graph = self.graphs[g]
        if "graph" not in self.base:
            spec["graph"] = copy.deepcopy(graph.value)
        gain = spec.setdefault("gain", {})
        if self.qr is not None:
            gain.update(copy.deepcopy(self.qr[q].value))
        if "c" not in gain:
            gain["c"] = self.c[i]
        theta = None
        if self.theta is not None:
            theta = self.theta[j]
            spec["compensator"] = {**spec.get("compensator", {}), "theta": theta}
        elif isinstance(spec.get("compensator"), dict):
            theta = spec["compensator"].get("theta")
        if self.attacks is not None:
            spec["attack"] = copy.deepcopy(self.attacks[a].value)
        if self.mode is Mode.SIMULATE:
            spec["run"] = {**spec.get("run", {}), "record": list(SIM_RECORD)}
        return Point(number, graph.label, None if self.qr is None else self.qr[q].label,
                     None if self.attacks is None else self.attacks[a].label, gain["c"], theta, spec)

    def validate(self, point: Point) -> Case:
        """The point's case, from the one validator; a CaseError names the point."""
        try:
            case = validate_spec(point.spec, "case")
            if self.mode is Mode.SIMULATE:
                check_resources(case.run, case.graph.n, case.model.n, case.model.m, case.leader is not None)
        except CaseError as exc:
            raise CaseError(f"{self.source}: {point.describe()}", str(exc)) from None
        return case


def as_written(value: Any) -> str:
    """A number as written (a Decimal in plain notation)."""
    if isinstance(value, Decimal):
        return format(value.normalize(), "f")
    return str(value)


def _grid_value(q: Fraction) -> Decimal:
    with localcontext() as ctx:
        ctx.prec = DIGITS
        return Decimal(format((Decimal(q.numerator) / Decimal(q.denominator)).normalize(), "f"))


def _axis(value: Any, field: str) -> tuple[Any, ...]:
    if isinstance(value, dict):
        table(value, field, ("from", "to", "points"))
        for key in ("from", "to", "points"):
            if key not in value:
                raise CaseError(f"{field}.{key}", "missing; expected {from, to, points}")
        lo, hi = exact_scalar(value["from"], f"{field}.from"), exact_scalar(value["to"], f"{field}.to")
        points = integer(value["points"], f"{field}.points", minimum=2)
        if points > MAX_POINTS:
            raise CaseError(f"{field}.points", f"expected at most {MAX_POINTS} (MAX_POINTS); found {points}")
        if not lo < hi:
            raise CaseError(field, f"expected from < to; found from = {as_written(value['from'])}, to = {as_written(value['to'])}")
        values: tuple[Any, ...] = tuple(_grid_value(lo + (hi - lo) * k / (points - 1)) for k in range(points))
    elif isinstance(value, list) and value:
        if len(value) > MAX_POINTS:
            raise CaseError(field, f"expected at most {MAX_POINTS} values (MAX_POINTS); found {len(value)}")
        values = tuple(value)
    else:
        raise CaseError(field, f"expected a non-empty list of numbers or {{from, to, points}}; found {describe(value)}")
    seen: dict[Fraction, int] = {}
    for k, v in enumerate(values):
        exact = exact_scalar(v, f"{field}[{k + 1}]")
        if exact in seen:
            raise CaseError(field, f"expected distinct values; found {as_written(v)} at positions {seen[exact] + 1} and {k + 1}")
        seen[exact] = k
    return values


def _choices(value: Any, field: str, keys: tuple[str, ...], strings: bool = False) -> tuple[Choice, ...]:
    """A non-empty list of labelled tables (``label`` + ``keys``); with ``strings``, a string is a graph name."""
    if not isinstance(value, list) or not value:
        raise CaseError(field, f"expected a non-empty list; found {describe(value)}")
    if len(value) > MAX_POINTS:
        raise CaseError(field, f"expected at most {MAX_POINTS} entries (MAX_POINTS); found {len(value)}")
    out, labels = [], set()
    for k, entry in enumerate(value):
        where = f"{field}[{k + 1}]"
        if strings and isinstance(entry, str):
            label, rest = entry, {"name": entry}
        elif isinstance(entry, dict):
            table(entry, where, ("label",) + keys)
            label = entry.get("label")
            if not isinstance(label, str) or not label.strip():
                raise CaseError(f"{where}.label", f"expected a non-empty string; found {describe(label)}")
            rest = {key: v for key, v in entry.items() if key != "label"}
        else:
            raise CaseError(where, f"expected {'a graph name or ' if strings else ''}a table with a label; found {describe(entry)}")
        if label in labels:
            raise CaseError(where, f"expected distinct labels; found {label!r} twice")
        labels.add(label)
        out.append(Choice(label, rest))
    return tuple(out)


def _once(swept: bool, in_base: bool, field: str, base_field: str) -> None:
    if swept and in_base:
        raise CaseError(field, f"expected the values in [sweep] or {base_field} in [base], not both; found both")


def parse_sweep(doc: dict[str, Any], source: str) -> Sweep:
    """Check a sweep document read from ``source`` and validate its corner points (see the module docstring).

    Raises
    ------
    CaseError
        One line naming ``source`` and the field (or the point) and what was expected.
    """
    try:
        sweep = _parse(doc, source)
    except CaseError as exc:
        raise CaseError(f"{source}: {exc.field}" if exc.field else source, exc.message) from None
    for point in _corners(sweep):
        sweep.validate(point)
    return sweep


def _parse(doc: dict[str, Any], source: str) -> Sweep:
    table(doc, "", ("base", "sweep"))
    for key in ("base", "sweep"):
        if key not in doc:
            raise CaseError(key, "missing; a sweep file has a [base] case and a [sweep] table")
    base = table(doc["base"], "base", TOP_KEYS)
    axes = table(doc["sweep"], "sweep", SWEEP_KEYS)
    gain = base.get("gain", {})
    table(gain, "base.gain", ("K", "Q", "R", "c"))
    comp = base.get("compensator")
    if comp is not None:
        table(comp, "base.compensator", ("theta", "start"))
    mode = Mode(choice(axes.get("mode", "certify"), "sweep.mode", tuple(m.value for m in Mode)))
    if mode is Mode.SIMULATE and "record" in table(base.get("run", {}), "base.run", ("steps", "seed", "x0", "xhat0",
                                                                                         "record_every", "record")):
        raise CaseError("base.run.record", f"expected none in a simulate sweep (it records {', '.join(SIM_RECORD)} for "
                        f"its summary); found {describe(base['run']['record'])}")
    _once("graphs" in axes, "graph" in base, "sweep.graphs", "[base.graph]")
    _once("c" in axes, "c" in gain, "sweep.c", "base.gain.c")
    _once("theta" in axes, comp is not None and "theta" in comp, "sweep.theta", "base.compensator.theta")
    _once("QR" in axes, bool({"K", "Q", "R"} & set(gain)), "sweep.QR", "K, Q or R of [base.gain]")
    _once("attacks" in axes, "attack" in base, "sweep.attacks", "[[base.attack]]")
    if "graphs" in axes:
        graphs = _choices(axes["graphs"], "sweep.graphs", ("name", "seed", "edges", "agents", "adjacency"), strings=True)
    elif "graph" in base:
        graph = table(base["graph"], "base.graph", ("adjacency", "edges", "agents", "name", "seed"))
        graphs = (Choice(graph["name"] if isinstance(graph.get("name"), str) else "base graph", graph),)
    else:
        raise CaseError("sweep.graphs", "missing; expected a list of graph names such as \"cycle:6\" (or a [base.graph] table)")
    if "c" not in axes and "c" not in gain:
        raise CaseError("sweep.c", "missing; expected a list of values or {from, to, points} (or base.gain.c)")
    c = _axis(axes["c"], "sweep.c") if "c" in axes else (gain["c"],)
    theta = _axis(axes["theta"], "sweep.theta") if "theta" in axes else None
    qr = _choices(axes["QR"], "sweep.QR", ("Q", "R")) if "QR" in axes else None
    attacks = None
    if "attacks" in axes:
        attacks = _choices(axes["attacks"], "sweep.attacks", ("attack",))
        for k, a in enumerate(attacks):
            if not isinstance(a.value.get("attack"), list):
                raise CaseError(f"sweep.attacks[{k + 1}].attack", "expected a list of [[attack]] tables ([] for none); found "
                                + describe(a.value.get("attack", "nothing")))
        attacks = tuple(Choice(a.label, a.value["attack"]) for a in attacks)
    sweep = Sweep(source, base, graphs, qr, attacks, c, theta, mode, None)
    sizes = " x ".join(f"{n} {name}" for n, name in zip(sweep.shape, ("graphs", "QR", "attacks", "c", "theta")) if n > 1)
    sample = axes.get("sample", "grid")
    if sample == "grid":
        if sweep.grid_size > MAX_POINTS:
            raise CaseError("sweep", f"expected at most {MAX_POINTS} points (MAX_POINTS); found {sizes} = {sweep.grid_size} "
                            "(sample = {random = N, seed = S} runs N of them)")
        return sweep
    if not isinstance(sample, dict):
        raise CaseError("sweep.sample", f"expected \"grid\" or {{random = N, seed = S}}; found {describe(sample)}")
    table(sample, "sweep.sample", ("random", "seed"))
    if "random" not in sample:
        raise CaseError("sweep.sample.random", "missing; expected the number of points to draw")
    n = integer(sample["random"], "sweep.sample.random", minimum=1)
    seed = integer(sample.get("seed", 0), "sweep.sample.seed", minimum=0)
    if n > MAX_POINTS:
        raise CaseError("sweep.sample.random", f"expected at most {MAX_POINTS} points (MAX_POINTS); found {n}")
    if sweep.grid_size > MAX_GRID_POINTS:
        raise CaseError("sweep", f"expected a grid of at most {MAX_GRID_POINTS} points (MAX_GRID_POINTS) to sample from; "
                        f"found {sizes} = {sweep.grid_size}")
    if n > sweep.grid_size:
        raise CaseError("sweep.sample.random", f"expected at most the {sweep.grid_size} points of the grid; found {n}")
    return replace(sweep, random=(n, seed))


def _corners(sweep: Sweep) -> list[Point]:
    """The first point of every graph x QR x attack slice with a point run, and the ends of the c and theta axes."""
    g, q, a, nc, nt = sweep.shape
    sampled = sweep.sampled()
    flats = {int(s) * nc * nt for s in np.unique(sampled // (nc * nt))}
    flats |= {int(np.ravel_multi_index((0, 0, 0, i, j), sweep.shape)) for i in (0, nc - 1) for j in (0, nt - 1)}
    numbers = {int(f): n + 1 for n, f in enumerate(sampled)}
    return [sweep.point(f, numbers.get(f)) for f in sorted(flats)]


def load_sweep(path: str | Path) -> Sweep:
    """Read and check a sweep file (see :func:`parse_sweep`)."""
    return parse_sweep(read_spec(path), str(path))
