"""``dmas-verify sweep SWEEP.toml``: where a design is certified, over graphs, c, theta, Q/R and attacks.

The sweep file
--------------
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

Output (``--out DIR``, default ``sweep-<file stem>``), replaced whole when complete
(:func:`reports.files.swap_folder`): ``points.csv``, ``points.json``, ``figures/*.png``
and ``summary.md``. Neither table depends on the number of workers: the points are cut into
chunks of consecutive points, one task each, and merged in point order.

A point's row: ``point, graph, QR, attack, c, theta``, then in certify mode each check's
status (:data:`verify.certify.CHECK_IDS`) and the margins the checks give
(:data:`CERTIFY_MEASURES`); in simulate mode the run's summary (:data:`SIMULATE_MEASURES`).
``points.json`` holds the same per point with the validated case dict and every Verdict's
JSON (or the summary), and the paper's ranges computed for each graph and Q/R.

The paper's ranges drawn on the figures, computed for each graph and Q/R by the functions
``certify`` uses (never typed in):

- Theorem 1 (eq. 6; also Lemma 3's hypothesis): ``A - c lambda_i BK`` Schur for every
  nonzero eigenvalue ``lambda_i`` of ``Lhat``: the certified region of ``c`` in ``(0, 2 max c)``
  (:func:`verify.interval_region.c_region`: exact intervals, endpoints isolated algebraic
  numbers, drawn at their floats);
- Theorem 5 (its proof, the condition before (d12bb)): ``2 / lambda_m < c < 1 / (lambda_m
  sqrt(2 lambda_min(T Q1^-1)))`` and ``theta < 1 / sqrt(2 + lambda_min(c Lhat B^T P1 B
  Rbar1^-1))``, under each reading of :mod:`verify.theorem5` (:func:`verify.theorem5.theorem5_readings`);
  the theta bound is drawn as a curve over c. Only for a DARE gain with a compensator.
"""

from __future__ import annotations

import copy
import csv
import datetime
import enum
import io
import json
import math
import re
import shutil
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from decimal import Decimal, localcontext
from fractions import Fraction
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from sim import Case, CaseError, augmented_graph, read_spec, simulate
from sim.case import TOP_KEYS, check_resources, validate_spec
from sim.values import choice, describe, exact_scalar, integer, table
from verify import Status
from verify.certify import CHECK_IDS, certify
from verify.interval_region import c_region
from verify.region import admissible_c
from verify.spectrum import nonzero_eigenvalues
from verify.theorem5 import theorem5_readings
from verify.verdict import Verdict, markdown_cell, to_jsonable

from .figures import CRange, MapRow, ThetaBound, save_figure, sweep_map_figure
from .files import make_staging, recover_folder, swap_folder
from .progress import Progress
from .workers import executor, run_in_order

#: Most points a sweep runs.
MAX_POINTS = 100_000
#: Largest grid that ``sample = {random = N}`` draws from.
MAX_GRID_POINTS = 10**9
#: Significant digits of the values of a ``{from, to, points}`` axis.
DIGITS = 15
#: Most points in one task; a sweep is cut into about :data:`TASKS_PER_WORKER` tasks a worker.
MAX_CHUNK = 8
TASKS_PER_WORKER = 8
#: Values of c at which Theorem 5's theta bound is evaluated for the figures.
RANGE_CURVE_POINTS = 41
#: Most rows (graph x QR x attack slices) in one figure.
MAX_MAP_ROWS = 8

#: Line styles of the readings of Theorem 5's ranges on the figures (one per distinct reading).
THEOREM5_STYLES = ("--", ":")

SWEEP_KEYS = ("graphs", "c", "theta", "QR", "attacks", "mode", "sample")
#: What a simulated point records (its summary needs them).
SIM_RECORD = ("x", "xhat", "eps", "Gamma")

#: The margins of a certified point, from its verdicts' evidence (None where a check gives none):
#: upper bounds of the spectral radii of ``A - BK`` (dare), of ``A - c lambda_i BK`` over the
#: modes (consensus) and of the resilient loop (compensator); ``disk radius - max |1 - c lambda_i|``
#: (sync-region, > 0 inside the guaranteed disk); the largest certified l2 gain (hinf; None
#: unless every gain is certified).
CERTIFY_MEASURES = ("dare_rho_upper", "consensus_rho_upper", "sync_region_margin", "compensator_rho_upper",
                    "hinf_gamma_upper")
#: The summary of a simulated point at its last step ``K``: ``Gamma(K)`` (eq. d71) and its
#: largest value over the run, ``max_i ||eps_i(K)||`` (eq. 2), ``max |x(K)|`` and, with a
#: compensator, ``max |x(K) - xhat(K)|`` (the error of Theorem 5, eq. d12).
SIMULATE_MEASURES = ("Gamma_final", "Gamma_max", "eps_final", "x_final", "x_minus_xhat_final")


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
        parts.append(f"c = {_text(self.c)}")
        parts += [f"theta = {_text(self.theta)}"] if self.theta is not None else []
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


def _text(value: Any) -> str:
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
            raise CaseError(field, f"expected from < to; found from = {_text(value['from'])}, to = {_text(value['to'])}")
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
            raise CaseError(field, f"expected distinct values; found {_text(v)} at positions {seen[exact] + 1} and {k + 1}")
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


# ---------------------------------------------------------------- running the points
@dataclass(frozen=True)
class PointResult:
    """One point's row: its axis values, each check's status (certify) and its measures.

    ``measures`` are :data:`CERTIFY_MEASURES` or :data:`SIMULATE_MEASURES` in that order.
    """

    point: int
    graph: str
    qr: str | None
    attack: str | None
    c: str
    theta: str | None
    statuses: tuple[tuple[str, Status], ...]
    measures: tuple[float | None, ...]


@dataclass(frozen=True)
class ChunkResult:
    """The results of consecutive points, and each one's ``points.json`` record (one line of JSON)."""

    points: tuple[PointResult, ...]
    records: tuple[str, ...]


def _max(values: list[Any]) -> float | None:
    return None if not values or any(v is None for v in values) else float(max(values))


def certify_measures(checks: Sequence[Verdict]) -> tuple[float | None, ...]:
    """The margins :data:`CERTIFY_MEASURES` from the verdicts' evidence."""
    ev = {v.id: v.evidence for v in checks}
    dare = ev.get("dare", {}).get("closed_loop", {}).get("radius_upper")
    consensus = _max([m.get("radius_upper") for m in ev.get("consensus", {}).get("modes", [])])
    region = ev.get("sync-region", {})
    far = _max([abs(1 - complex(z["re"], z["im"])) for z in region.get("c_lambda", [])])
    disk = region.get("disk_radius")
    margin = None if disk is None or far is None else float(disk) - far
    loop = ev.get("compensator", {}).get("loop", {}).get("radius_upper")
    gamma = _max([g.get("gamma_upper") for g in ev.get("hinf", {}).get("gains", [])])
    return (dare, consensus, margin, loop, gamma)


def simulate_measures(case: Case) -> tuple[float | None, ...]:
    """The summary :data:`SIMULATE_MEASURES` of the case's run."""
    traj = simulate(case)
    x_minus_xhat = None
    if case.design.compensator is not None and traj.xhat is not None:
        x_minus_xhat = float(np.max(np.abs(traj.x[-1] - traj.xhat[-1])))
    return (float(traj.Gamma[-1]), float(np.max(traj.Gamma)), float(np.max(np.linalg.norm(traj.eps[-1], axis=1))),
            float(np.max(np.abs(traj.x[-1]))), x_minus_xhat)


def run_chunk(sweep: Sweep, items: tuple[tuple[int, int], ...]) -> ChunkResult:
    """Run the points ``(number, grid index)`` of ``items`` here (a task of its own)."""
    rows, records = [], []
    for number, flat in items:
        point = sweep.point(flat, number)
        case = sweep.validate(point)
        record: dict[str, Any] = {"point": number, "graph": point.graph, "QR": point.qr, "attack": point.attack,
                                  "c": point.c, "theta": point.theta, "case": case.spec}
        statuses: tuple[tuple[str, Status], ...] = ()
        if sweep.mode is Mode.CERTIFY:
            checks = certify(case)
            statuses = tuple((v.id, v.status) for v in checks)
            measures = certify_measures(checks)
            record["checks"] = [v.to_json() for v in checks]
        else:
            measures = simulate_measures(case)
        record["measures"] = dict(zip(_measure_names(sweep.mode), measures))
        rows.append(PointResult(number, point.graph, point.qr, point.attack, _text(point.c),
                                None if point.theta is None else _text(point.theta), statuses, measures))
        records.append(json.dumps(to_jsonable(record, f"point {number}"), allow_nan=False))
    return ChunkResult(tuple(rows), tuple(records))


def _measure_names(mode: Mode) -> tuple[str, ...]:
    return CERTIFY_MEASURES if mode is Mode.CERTIFY else SIMULATE_MEASURES


# ---------------------------------------------------------------- the paper's ranges
@dataclass(frozen=True)
class StatedRanges:
    """The ranges the paper states for c and theta, computed for one graph and Q/R.

    ``schur_c``: Theorem 1's admissible c (the certified region's proved runs); ``theorem5_c`` and
    ``theorem5_theta``: Theorem 5's, one per distinct reading; ``note`` says why Theorem 5's
    are missing, if they are.
    """

    graph: str
    qr: str | None
    schur_c: tuple[CRange, ...]
    theorem5_c: tuple[CRange, ...]
    theorem5_theta: tuple[ThetaBound, ...]
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """Plain data for ``points.json``."""
        return {"graph": self.graph, "QR": self.qr, "note": self.note,
                "theorem_1_admissible_c": [[r.low, r.high] for r in self.schur_c],
                "theorem_5_c": [{"reading": r.label, "low": r.low, "high": r.high} for r in self.theorem5_c],
                "theorem_5_theta_bound": [{"reading": b.label, "c": list(b.c), "theta": list(b.theta)}
                                          for b in self.theorem5_theta]}


def stated_ranges(sweep: Sweep, graph: int, qr: int) -> StatedRanges:
    """The paper's ranges for the ``graph``-th graph and ``qr``-th Q/R of the sweep (a task of its own).

    Computed as ``certify`` does (on a leader's augmented graph when there is a leader): Theorem
    1's by :func:`verify.interval_region.c_region`, Theorem 5's floats from
    :func:`verify.region.admissible_c` on :func:`verify.spectrum.nonzero_eigenvalues`, and
    :func:`verify.theorem5.theorem5_readings` at :data:`RANGE_CURVE_POINTS` values of c
    across the sweep's c axis for the theta bound.
    """
    flat = int(np.ravel_multi_index((graph, qr, 0, 0, 0), sweep.shape))
    point = sweep.point(flat, None)
    case = sweep.validate(point)
    design = case.design
    g = augmented_graph(case.graph, case.leader) if case.leader is not None else case.graph
    design = replace(design, graph=g)
    eig = nonzero_eigenvalues(g)
    admissible = admissible_c(design.model.A, design.BK, list(eig))  # the floats Theorem 5's readings compare with
    c_high = 2 * max(Fraction(str(v)) for v in sweep.c)  # past the axis, so that its end is no boundary
    certified = c_region(case, Fraction(0), c_high, resilient=False)
    schur = tuple(CRange(f"Theorem 1 (certified): A - c lambda_i BK Schur, {float(lo):.4g} < c < {float(hi):.4g}",
                         float(lo), float(hi)) for lo, _, hi, _ in certified.stable_runs())
    if design.dare is None or design.compensator is None:
        note = "Theorem 5 is about a DARE gain (d7)-(d8) with the compensator (d9)-(d10); " + (
            "this design gives K directly" if design.dare is None else "this sweep has no compensator")
        return StatedRanges(point.graph, point.qr, schur, (), (), note)
    cs = [float(v) for v in sweep.c]
    grid = np.linspace(min(cs), max(cs), RANGE_CURVE_POINTS) if len(cs) > 1 else np.array(cs)
    curves: dict[str, list[float]] = {}
    c_ranges: dict[str, CRange] = {}
    for ci in grid:
        for r in theorem5_readings(replace(design, c=float(ci), c_exact=None), eig, admissible):
            lm_reading, th_reading = (part.split(": ")[1] for part in r.name.split("; "))
            c_ranges.setdefault(lm_reading, CRange(f"Theorem 5 (lambda_m {lm_reading}): {r.c_range.low:.3g} < c < "
                                                   f"{r.c_range.high:.3g}", float(r.c_range.low), float(r.c_range.high),
                                                   THEOREM5_STYLES[len(c_ranges) % 2], "#6a3d9a"))
            curves.setdefault(f"{lm_reading}; {th_reading}", []).append(float(r.theta_bound))
    return StatedRanges(point.graph, point.qr, schur, _distinct(c_ranges.values(), lambda r: (r.low, r.high)),
                        _distinct([ThetaBound(f"Theorem 5 theta bound ({name})", tuple(float(c) for c in grid), tuple(v),
                                              THEOREM5_STYLES[k % 2], "#d95f02")
                                   for k, (name, v) in enumerate(curves.items())], lambda b: b.theta))


def _distinct(items: Any, key: Any) -> tuple[Any, ...]:
    """The items whose ``key`` differs from every earlier one's (readings that coincide are drawn once)."""
    seen, out = set(), []
    for item in items:
        k = tuple(round(v, 12) if math.isfinite(v) else v for v in np.ravel(key(item)))
        if k not in seen:
            seen.add(k)
            out.append(item)
    return tuple(out)


# ---------------------------------------------------------------- output
@dataclass(frozen=True)
class SweepRun:
    """What a sweep did: its points in point order, the ranges of each graph x QR, the time taken."""

    sweep: Sweep
    points: tuple[PointResult, ...]
    ranges: tuple[StatedRanges, ...]
    seconds: float
    workers: str

    @property
    def points_per_second(self) -> float:
        """Throughput of the run (validation, certification or simulation; output not counted)."""
        return len(self.points) / self.seconds if self.seconds > 0 else float("inf")

    def counts(self) -> dict[str, dict[str, dict[str, int]]]:
        """Per graph, per check (certify) or ``"points"`` (simulate): how many points of each status."""
        out: dict[str, dict[str, dict[str, int]]] = {}
        for p in self.points:
            per = out.setdefault(p.graph, {})
            for check, status in p.statuses or (("points", None),):
                key = "run" if status is None else status.value
                per.setdefault(check, {})
                per[check][key] = per[check].get(key, 0) + 1
        return out


def _chunks(n: int, workers: int) -> list[range]:
    size = max(1, min(MAX_CHUNK, math.ceil(n / (TASKS_PER_WORKER * max(1, workers)))))
    return [range(i, min(n, i + size)) for i in range(0, n, size)]


def run_sweep(sweep: Sweep, out: Path, workers: int = 1, scheduler: str | None = None, quiet: bool = False,
              stderr: TextIO = sys.stderr) -> SweepRun:
    """Run every point of ``sweep`` and write ``out`` (see the module docstring) atomically.

    Parameters
    ----------
    sweep : Sweep
        From :func:`load_sweep`.
    out : pathlib.Path
        The output folder; replaced whole when the new one is complete.
    workers, scheduler : int, str or None
        Where the points run (:func:`reports.workers.executor`); the output does not depend on it.
    quiet : bool
        No progress bar (there is none off a terminal either).
    stderr : text stream
        Where the progress bar goes.
    """
    flats = sweep.sampled()
    chunks = _chunks(flats.size, workers)
    recover_folder(out)
    staging = make_staging(out)
    try:
        parts = staging / ".parts"
        parts.mkdir()
        progress = Progress(stderr, quiet, int(flats.size), "point")
        rows: list[PointResult] = []

        def written(i: int, result: ChunkResult) -> None:
            (parts / f"{i:08d}.jsonl").write_text("".join(r + "\n" for r in result.records), encoding="utf-8")
            progress.done(f"{result.points[-1].graph}, c = {result.points[-1].c}", len(result.points))

        start = time.perf_counter()
        per_pair = math.prod(sweep.shape[2:])
        pairs = [divmod(int(k), sweep.shape[1]) for k in np.unique(flats // per_pair)]  # the graph x QR of points run
        try:
            with executor(workers, scheduler) as pool:
                calls = [(sweep, tuple((k + 1, int(flats[k])) for k in chunk)) for chunk in chunks]
                for result in run_in_order(pool, run_chunk, calls, written):
                    rows.extend(result.points)
                ranges = run_in_order(pool, stated_ranges, [(sweep, g, q) for g, q in pairs], lambda i, r: None)
        finally:
            progress.close()
        run = SweepRun(sweep, tuple(rows), tuple(ranges), time.perf_counter() - start, scheduler or str(workers))
        _write(run, staging, [parts / f"{i:08d}.jsonl" for i in range(len(chunks))])
        shutil.rmtree(parts)
        swap_folder(staging, out)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return run


def _csv_value(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _check_ids(run: SweepRun) -> list[str]:
    found = {check for p in run.points for check, _ in p.statuses}
    return [c for c in CHECK_IDS if c in found]


def points_csv(run: SweepRun) -> str:
    """The ``points.csv`` text: one row per point (see the module docstring)."""
    checks = _check_ids(run)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["point", "graph", "QR", "attack", "c", "theta", *checks, *_measure_names(run.sweep.mode)])
    for p in run.points:
        statuses = dict(p.statuses)
        writer.writerow([p.point, p.graph, _csv_value(p.qr), _csv_value(p.attack), p.c, _csv_value(p.theta),
                         *(statuses[c].value if c in statuses else "" for c in checks), *map(_csv_value, p.measures)])
    return buf.getvalue()


def _write(run: SweepRun, folder: Path, parts: list[Path]) -> None:
    sweep = run.sweep
    (folder / "points.csv").write_text(points_csv(run), encoding="utf-8")
    head = {"sweep": Path(sweep.source).name, "mode": sweep.mode.value, "grid_points": sweep.grid_size,
            "sample": "grid" if sweep.random is None else {"random": sweep.random[0], "seed": sweep.random[1]},
            "ranges": [r.to_dict() for r in run.ranges]}
    text = json.dumps(to_jsonable(head, "sweep"), allow_nan=False)
    with (folder / "points.json").open("w", encoding="utf-8") as handle:
        handle.write(text[:-1] + ', "points": [\n')
        first = True
        for part in parts:
            for line in part.read_text(encoding="utf-8").splitlines():
                handle.write(("" if first else ",\n") + line)
                first = False
        handle.write("\n]}\n")
    figures = folder / "figures"
    figures.mkdir()
    names = _figures(run, figures)
    (folder / "summary.md").write_text(render_summary(run, names), encoding="utf-8")


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-") or "graph"


def _map_rows(run: SweepRun, graph: str | None) -> list[MapRow]:
    """One row per graph x QR x attack slice (of ``graph``, or of every graph)."""
    sweep = run.sweep
    ranges = {(r.graph, r.qr): r for r in run.ranges}
    slices: dict[tuple[str, str | None, str | None], list[PointResult]] = {}
    for p in run.points:
        if graph is None or p.graph == graph:
            slices.setdefault((p.graph, p.qr, p.attack), []).append(p)
    rows = []
    for (g, q, a), points in slices.items():
        label = ", ".join([g] + [f"QR {q}"] * (q is not None) + [f"attack {a}"] * (a is not None))
        if sweep.mode is Mode.CERTIFY:
            columns = tuple((check, tuple(dict(p.statuses)[check].value for p in points))
                            for check in _check_ids(run) if check != "dare")
        else:
            columns = tuple((name, tuple(np.nan if p.measures[k] is None else p.measures[k] for p in points))
                            for k, name in enumerate(SIMULATE_MEASURES) if name in ("Gamma_final", "x_minus_xhat_final")
                            and any(p.measures[k] is not None for p in points))
        r = ranges[(g, q)]
        rows.append(MapRow(label, tuple(float(Decimal(p.c)) for p in points),
                           None if sweep.theta is None else tuple(float(Decimal(p.theta)) for p in points),
                           columns, r.schur_c + r.theorem5_c, r.theorem5_theta))
    return rows


def _figures(run: SweepRun, folder: Path) -> list[tuple[str, str]]:
    """Write the figures; their (caption, file name)."""
    graphs = list(dict.fromkeys(p.graph for p in run.points))
    what = "status of each check" if run.sweep.mode is Mode.CERTIFY else "simulated summary"
    names = []
    jobs = [(None, "region.png", "every graph")] if len(graphs) > 1 else []
    jobs += [(g, f"region-{k + 1:02d}-{_slug(g)}.png", g) for k, g in enumerate(graphs)]
    for graph, name, caption in jobs:
        rows = _map_rows(run, graph)
        title = f"{Path(run.sweep.source).name}: {what} in (c, theta), {caption}"
        if len(rows) > MAX_MAP_ROWS:
            title += f" (first {MAX_MAP_ROWS} of {len(rows)} slices)"
        save_figure(sweep_map_figure(rows[:MAX_MAP_ROWS], title), folder / name)
        names.append((caption, name))
    return names


def render_summary(run: SweepRun, figures: list[tuple[str, str]]) -> str:
    """The ``summary.md`` text: counts per graph, the paper's ranges, the figures, provenance."""
    sweep = run.sweep
    lines = [f"# Sweep `{Path(sweep.source).name}`", "",
             f"{len(run.points)} points ({sweep.mode.value}) of a grid of {sweep.grid_size}, "
             f"in {run.seconds:.1f} s ({run.points_per_second:.2f} points/s, workers: {run.workers}); "
             f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M UTC}. Every point in `points.csv` "
             "and `points.json`.", ""]
    counts = run.counts()
    if sweep.mode is Mode.CERTIFY:
        statuses = [s.value for s in (Status.PROVED, Status.HOLDS, Status.REFUTED, Status.VACUOUS, Status.INCONCLUSIVE)]
        lines += ["## Statuses per graph", "", "| graph | check | " + " | ".join(statuses) + " |",
                  "|---|---|" + "---|" * len(statuses)]
        for graph, per in counts.items():
            for check in CHECK_IDS:
                if check in per:
                    lines.append(f"| {markdown_cell(graph)} | `{check}` | "
                                 + " | ".join(str(per[check].get(s, 0)) for s in statuses) + " |")
    else:
        k = SIMULATE_MEASURES.index("Gamma_final")
        lines += ["## Simulated points per graph", "", "| graph | points | Gamma(K) min | Gamma(K) max |", "|---|---|---|---|"]
        for graph in counts:
            values = [p.measures[k] for p in run.points if p.graph == graph]
            lines.append(f"| {markdown_cell(graph)} | {len(values)} | {min(values):.4g} | {max(values):.4g} |")
    lines += ["", "## The paper's ranges", "",
              "Computed for each graph and Q/R by the functions `certify` uses: Theorem 1 (eq. 6, Lemma 3's "
              "hypothesis), `A - c lambda_i BK` Schur for every nonzero eigenvalue of Lhat (numerical scan); "
              "Theorem 5 (its proof, before (d12bb)), `2/lambda_m < c < 1/(lambda_m sqrt(2 lambda_min(T Q1^-1)))` "
              "and `theta < 1/sqrt(2 + lambda_min(c Lhat B^T P1 B Rbar1^-1))`, under each reading (`verify.theorem5`).",
              "", "| graph | QR | Theorem 1: admissible c | Theorem 5: c | Theorem 5: theta bound over the c axis |",
              "|---|---|---|---|---|"]
    for r in run.ranges:
        schur = ", ".join(f"({x.low:.4g}, {x.high:.4g})" for x in r.schur_c) or "none"
        t5c = "; ".join(markdown_cell(x.label) for x in r.theorem5_c) or markdown_cell(r.note)
        t5t = "; ".join(f"{markdown_cell(b.label)}: {min(b.theta):.4g} to {max(b.theta):.4g}" for b in r.theorem5_theta) or "-"
        lines.append(f"| {markdown_cell(r.graph)} | {markdown_cell(r.qr or '-')} | {schur} | {t5c} | {t5t} |")
    lines += ["", "## Figures", ""]
    for caption, name in figures:
        lines += [f"![{caption}](figures/{name})", ""]
    return "\n".join(lines)
