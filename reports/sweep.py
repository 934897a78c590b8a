"""``dmas-verify sweep SWEEP.toml``: where a design is certified, over graphs, c, theta, Q/R and attacks.

The sweep file, its validation and its points are :mod:`reports.sweep_file`; this module runs
the points and writes the output.

Output (``--out DIR``, default ``sweep-<file stem>``), replaced whole when complete
(:func:`reports.files.swap_folder`): ``points.csv``, ``points.json``, ``figures/*.png``
and ``summary.md``. Neither table depends on the number of workers: the points are cut into
chunks of consecutive points, one task each, and merged in point order.

A point's row: ``point, graph, QR, attack, c, theta``, then in certify mode each check's
status (the checks of ``certify``, in its order) and the margins the checks give
(:data:`CERTIFY_MEASURES`); in simulate mode the run's summary (:data:`SIMULATE_MEASURES`).
``points.json`` holds the same per point with the validated case dict and every Verdict's
JSON (or the summary), and the paper's ranges computed for each graph and Q/R.

The paper's stated ranges (its hook :attr:`theorems.registry.Paper.stated_ranges`; for the
default paper :mod:`theorems.papers.mustafa_modares.ranges`), computed for each graph and
Q/R across the c axis by the paper, are drawn on the figures, stored in ``points.json``
(beside ``graph``, ``QR`` and ``note``) and listed in ``summary.md``; the paper's design
checks (:attr:`theorems.registry.Paper.design_checks`) join every certified point's.
The paper is the default one, or another with ``--paper``.
"""

from __future__ import annotations

import csv
import datetime
import io
import json
import math
import re
import shutil
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from sim import Case, simulate
from theorems import DEFAULT_PAPER, load_paper
from theorems.stated_ranges import StatedRanges
from verify import Status
from verify.certify import certify
from verify.verdict import Verdict, markdown_cell, to_jsonable

from .figures import MapRow, save_figure, sweep_map_figure
from .files import make_staging, recover_folder, swap_folder
from .progress import Progress
from .sweep_file import Mode, Sweep, as_written
from .workers import executor, run_in_order

#: Most points in one task; a sweep is cut into about :data:`TASKS_PER_WORKER` tasks a worker.
MAX_CHUNK = 8
TASKS_PER_WORKER = 8
#: Most rows (graph x QR x attack slices) in one figure.
MAX_MAP_ROWS = 8

#: The margins of a certified point, from its verdicts' evidence (None where a check gives none):
#: upper bounds of the spectral radii of ``A - BK`` (dare), of ``A - c lambda_i BK`` over the
#: modes (consensus) and of the resilient loop (compensator); ``disk radius - max |1 - c lambda_i|``
#: (sync-region, > 0 inside the guaranteed disk); the largest certified l2 gain (hinf; None
#: unless every gain is certified).
CERTIFY_MEASURES = ("dare_rho_upper", "consensus_rho_upper", "sync_region_margin", "compensator_rho_upper",
                    "hinf_gamma_upper")
#: The summary of a simulated point at its last step ``K``: ``Gamma(K)`` (eq. d71) and its
#: largest value over the run, ``max_i ||eps_i(K)||`` (eq. 2), ``max |x(K)|`` and, with a
#: compensator, ``max |x(K) - xhat(K)|`` (the error the compensator acts on).
SIMULATE_MEASURES = ("Gamma_final", "Gamma_max", "eps_final", "x_final", "x_minus_xhat_final")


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


def run_chunk(sweep: Sweep, items: tuple[tuple[int, int], ...], paper: str = DEFAULT_PAPER) -> ChunkResult:
    """Run the points ``(number, grid index)`` of ``items`` here (a task of its own), with the design
    checks of ``paper`` (a spec for :func:`theorems.load_paper`)."""
    design_checks = load_paper(paper).design_checks
    rows, records = [], []
    for number, flat in items:
        point = sweep.point(flat, number)
        case = sweep.validate(point)
        record: dict[str, Any] = {"point": number, "graph": point.graph, "QR": point.qr, "attack": point.attack,
                                  "c": point.c, "theta": point.theta, "case": case.spec}
        statuses: tuple[tuple[str, Status], ...] = ()
        if sweep.mode is Mode.CERTIFY:
            checks = certify(case, design_checks)
            statuses = tuple((v.id, v.status) for v in checks)
            measures = certify_measures(checks)
            record["checks"] = [v.to_json() for v in checks]
        else:
            measures = simulate_measures(case)
        record["measures"] = dict(zip(_measure_names(sweep.mode), measures))
        rows.append(PointResult(number, point.graph, point.qr, point.attack, as_written(point.c),
                                None if point.theta is None else as_written(point.theta), statuses, measures))
        records.append(json.dumps(to_jsonable(record, f"point {number}"), allow_nan=False))
    return ChunkResult(tuple(rows), tuple(records))


def _measure_names(mode: Mode) -> tuple[str, ...]:
    return CERTIFY_MEASURES if mode is Mode.CERTIFY else SIMULATE_MEASURES


# ---------------------------------------------------------------- the paper's ranges
@dataclass(frozen=True)
class SliceRanges:
    """The paper's stated ranges (:class:`theorems.stated_ranges.StatedRanges`) for one graph and Q/R of a sweep."""

    graph: str
    qr: str | None
    ranges: StatedRanges

    def to_dict(self) -> dict[str, Any]:
        """Plain data for ``points.json``: the graph, the Q/R, the paper's note and its record."""
        return {"graph": self.graph, "QR": self.qr, "note": self.ranges.note, **self.ranges.record}


def c_window(sweep: Sweep) -> tuple[Fraction, Fraction]:
    """The smallest and the largest value of the sweep's c axis, exactly as written."""
    values = [Fraction(str(v)) for v in sweep.c]
    return min(values), max(values)


def slice_ranges(sweep: Sweep, graph: int, qr: int, paper: str = DEFAULT_PAPER) -> SliceRanges:
    """The stated ranges of ``paper`` (a spec for :func:`theorems.load_paper`, whose
    :attr:`theorems.registry.Paper.stated_ranges` is not None) for the ``graph``-th graph and
    the ``qr``-th Q/R of the sweep across its c axis (a task of its own)."""
    point = sweep.point(int(np.ravel_multi_index((graph, qr, 0, 0, 0), sweep.shape)), None)
    return SliceRanges(point.graph, point.qr, load_paper(paper).stated_ranges(sweep.validate(point), c_window(sweep)))


# ---------------------------------------------------------------- output
@dataclass(frozen=True)
class SweepRun:
    """What a sweep did: its points in point order, the ranges of each graph x QR, the time taken."""

    sweep: Sweep
    points: tuple[PointResult, ...]
    ranges: tuple[SliceRanges, ...]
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
              stderr: TextIO = sys.stderr, paper: str = DEFAULT_PAPER) -> SweepRun:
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
    paper : str
        The paper whose design checks join each point's and whose stated ranges are drawn (a
        spec for :func:`theorems.load_paper`, loaded again in each worker).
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
                calls = [(sweep, tuple((k + 1, int(flats[k])) for k in chunk), paper) for chunk in chunks]
                for result in run_in_order(pool, run_chunk, calls, written):
                    rows.extend(result.points)
                stated = load_paper(paper).stated_ranges is not None
                ranges = run_in_order(pool, slice_ranges, [(sweep, g, q, paper) for g, q in pairs] if stated else [],
                                      lambda i, r: None)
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
    """The checks of the points, in the order of ``certify``'s output (the same at every point)."""
    return list(dict.fromkeys(check for p in run.points for check, _ in p.statuses))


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
        stated = ranges[(g, q)].ranges if (g, q) in ranges else StatedRanges()  # a paper that states none
        rows.append(MapRow(label, tuple(float(Decimal(p.c)) for p in points),
                           None if sweep.theta is None else tuple(float(Decimal(p.theta)) for p in points),
                           columns, stated.c_ranges, stated.theta_bounds))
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
            for check in _check_ids(run):
                if check in per:
                    lines.append(f"| {markdown_cell(graph)} | `{check}` | "
                                 + " | ".join(str(per[check].get(s, 0)) for s in statuses) + " |")
    else:
        k = SIMULATE_MEASURES.index("Gamma_final")
        lines += ["## Simulated points per graph", "", "| graph | points | Gamma(K) min | Gamma(K) max |", "|---|---|---|---|"]
        for graph in counts:
            values = [p.measures[k] for p in run.points if p.graph == graph]
            lines.append(f"| {markdown_cell(graph)} | {len(values)} | {min(values):.4g} | {max(values):.4g} |")
    if run.ranges:
        columns = [name for name, _ in run.ranges[0].ranges.cells]
        lines += ["", "## The paper's ranges", "",
                  "Computed for each graph and Q/R by the paper (its `stated_ranges`), with the functions `certify` "
                  f"uses: {run.ranges[0].ranges.about}", "", "| graph | QR | " + " | ".join(columns) + " |",
                  "|---|---|" + "---|" * len(columns)]
        for r in run.ranges:
            cells = " | ".join(markdown_cell(text) for _, text in r.ranges.cells)
            lines.append(f"| {markdown_cell(r.graph)} | {markdown_cell(r.qr or '-')} | {cells} |")
    lines += ["", "## Figures", ""]
    for caption, name in figures:
        lines += [f"![{caption}](figures/{name})", ""]
    return "\n".join(lines)
