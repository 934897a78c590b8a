"""Figures: a claim's plot data (:mod:`theorems.plots`), trajectories of a simulated case, Schur regions, and
the (c, theta) maps of a sweep."""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import matplotlib

# Agg: files only, no display. Not in a notebook's kernel, whose inline backend a certificate displayed
# there must not replace (every figure here is drawn to PNG and closed either way).
if "ipykernel" not in sys.modules:
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.collections  # noqa: E402
import matplotlib.lines  # noqa: E402
import matplotlib.patches  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402

from sim import Trajectory  # noqa: E402
from theorems.plots import Figure, Scale  # noqa: E402

from .files import write_atomic  # noqa: E402

if TYPE_CHECKING:  # the stated ranges a paper returns, drawn as they are
    from theorems.stated_ranges import CRange, ThetaBound

#: At most this many agents are drawn; beyond it an evenly spaced subset is shown.
MAX_AGENTS_DRAWN = 50


#: The names of the AUV's states (Sec. V-A), in the order of its model.
AUV_STATES = ["heave speed w", "pitch rate q", "depth z", "pitch theta"]


def state_names(model_name: str | None) -> list[str] | None:
    """The names a named model's states are drawn with (the AUV's), None for ``x[1], x[2], ...``."""
    return list(AUV_STATES) if model_name == "auv-diving" else None


_SUPERSCRIPTS = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079")


def decade_label(value: float, _position: int | None = None) -> str:
    """A log axis' tick label: ``10`` with the exponent in Unicode superscripts for a power of ten
    (``10\u207b\u2075``), else the value in ``%g``.

    Plain text, not mathtext: matplotlib parses mathtext again for every figure, which was a
    third of the time to draw the report's trajectory figures.
    """
    if value <= 0 or not math.isfinite(value):
        return ""
    exponent = round(math.log10(value))
    if math.isclose(value, 10.0**exponent, rel_tol=1e-9):
        return "10" + str(exponent).translate(_SUPERSCRIPTS)
    return f"{value:g}"


def _log_floor(series: list[np.ndarray]) -> float:
    """Where a log axis draws zeros: 1e-15 below the largest finite value."""
    finite = np.concatenate([v[np.isfinite(v)] for v in series]) if series else np.zeros(0)
    top = float(finite.max()) if finite.size else 0.0
    return 1e-15 * top if top > 0 else 1e-15


def _log_plot(ax: plt.Axes, k: np.ndarray, series: list[np.ndarray], colors: list) -> None:
    """Plot non-negative series on a log axis; zeros are drawn at a floor 1e-15 below the top."""
    floor = _log_floor(series)
    for values, color in zip(series, colors):
        ax.plot(k, np.maximum(values, floor), color=color, lw=1.1)
    _log_axis(ax)


def _log_axis(ax: plt.Axes) -> None:
    """A log y axis with decade ticks in plain text (:func:`decade_label`)."""
    ax.set_yscale("log")
    ax.yaxis.set_major_locator(matplotlib.ticker.LogLocator(numticks=5))
    ax.yaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(decade_label))
    ax.yaxis.set_minor_locator(matplotlib.ticker.NullLocator())


def trajectory_figure(traj: Trajectory, title: str, state_names: list[str] | None = None) -> plt.Figure:
    """Every state component of every agent over time, ``||eps_i||`` and ``Gamma``.

    Attack and compensator starts are marked by vertical lines; a leader is drawn in
    black. Above :data:`MAX_AGENTS_DRAWN` agents an evenly spaced subset is drawn and the
    title says so.
    """
    x = traj.x
    if x is None:
        raise ValueError("the trajectory has no recorded x; record x to plot it")
    n_agents, n = x.shape[1], x.shape[2]
    shown = np.unique(np.linspace(0, n_agents - 1, min(n_agents, MAX_AGENTS_DRAWN)).round().astype(int))
    if shown.size < n_agents:
        title += f" ({shown.size} of {n_agents} agents drawn)"
    names = state_names or [f"x[{j + 1}]" for j in range(n)]
    rows = n + (traj.eps is not None) + (traj.Gamma is not None)
    fig, axes = plt.subplots(rows, 1, figsize=(10, 1.9 * rows + 0.8), sharex=True, squeeze=False)
    axes = axes[:, 0]
    colors = _colours(shown.size)
    k = traj.k
    for j in range(n):
        ax = axes[j]
        for color, i in zip(colors, shown):
            ax.plot(k, x[:, i, j], color=color, lw=1.1, label=f"agent {i + 1}")
        if traj.x_leader is not None:
            ax.plot(k, traj.x_leader[:, j], color="black", lw=1.6, ls="--", label="leader")
        ax.set_ylabel(names[j])
    row = n
    if traj.eps is not None:
        ax = axes[row]
        norms = np.linalg.norm(traj.eps, axis=2)
        _log_plot(ax, k, [norms[:, i] for i in shown], list(colors))
        ax.set_ylabel("\u2016\u03b5\u1d62\u2016")  # ||eps_i||, plain text (see decade_label)
        row += 1
    if traj.Gamma is not None:
        ax = axes[row]
        _log_plot(ax, k, [traj.Gamma], ["tab:red"])
        ax.set_ylabel("\u0393(k)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        for event in traj.events:
            ax.axvline(event.step, color="0.35", ls=":", lw=1.2)
    top = axes[0]
    for row_of_text, event in enumerate(traj.events):
        top.annotate(f"k = {event.step}: {event.label}", (event.step, 1.0), xycoords=("data", "axes fraction"),
                     xytext=(3, -3 - 9 * row_of_text), textcoords="offset points", va="top", fontsize=7,
                     color="0.2", bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8})
    legend = shown.size <= 12
    if legend:
        top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    axes[-1].set_xlabel("step k")
    fig.suptitle(title, fontsize=11)
    # fixed margins in inches (tight_layout measured every label: a third of the figure's time)
    width, height = fig.get_size_inches()
    fig.subplots_adjust(left=0.95 / width, right=1 - (1.25 if legend else 0.25) / width, bottom=0.55 / height,
                        top=1 - 0.45 / height, hspace=0.14)
    return fig


def _colours(count: int) -> list[Any]:
    return list(plt.get_cmap("tab10")(np.arange(count)) if count <= 10 else plt.get_cmap("viridis")(np.linspace(0, 1, count)))


def plot_figure(data: Figure) -> plt.Figure:
    """A claim's figure (:class:`theorems.plots.Figure`): its panels one under the other.

    Each panel draws its series (lines, or markers for ``points``) in its scale (a log
    panel draws zeros at a floor 1e-15 below its largest value), its reference line dashed
    in black, its title, axis labels and, up to 12 series and a reference, a legend beside it.
    The draws depend on the data alone, so the PNG's bytes do too.
    """
    if not data.panels:
        raise ValueError(f"figure {data.title!r}: expected at least one panel")
    rows = len(data.panels)
    fig, axes = plt.subplots(rows, 1, figsize=(10, 2.3 * rows + 0.9), squeeze=False)
    legend = False
    for ax, panel in zip(axes[:, 0], data.panels):
        ys = [np.array(one.y, dtype=float) for one in panel.series]
        if panel.scale is Scale.LOG:
            floor = _log_floor(ys)
            ys = [np.maximum(np.abs(y), floor) for y in ys]
        for one, y, colour in zip(panel.series, ys, _colours(len(panel.series))):
            style = {"ls": "", "marker": "o", "ms": 5} if one.points else {"lw": 1.1}
            ax.plot(one.x, y, color=colour, label=one.title, **style)
        if panel.scale is Scale.LOG:
            _log_axis(ax)
        if panel.reference is not None:
            ax.axhline(panel.reference.y, color="black", ls="--", lw=1.4, label=panel.reference.title)
        ax.set_title(panel.title, fontsize=9, loc="left")
        ax.set_xlabel(panel.x_label, fontsize=8)
        ax.set_ylabel(panel.y_label, fontsize=8)
        ax.grid(True, alpha=0.3)
        if 0 < len(panel.series) + (panel.reference is not None) <= 13:
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
            legend = True
    fig.suptitle(data.title, fontsize=11)
    width, height = fig.get_size_inches()  # fixed margins in inches, as trajectory_figure
    fig.subplots_adjust(left=0.95 / width, right=1 - (2.2 if legend else 0.25) / width, bottom=0.55 / height,
                        top=1 - 0.8 / height, hspace=0.6)
    return fig


def figure_writer(fig: plt.Figure) -> Callable[[IO[bytes]], None]:
    """A writer (for :func:`reports.files.publish_together`) that saves ``fig`` as PNG and closes it."""

    def write(handle: IO[bytes]) -> None:
        try:
            fig.savefig(handle, format="png", dpi=110)
        finally:
            plt.close(fig)

    return write


def save_figure(fig: plt.Figure, path: str | Path) -> None:
    """Save ``fig`` as PNG atomically and close it."""
    try:
        write_atomic(path, lambda handle: fig.savefig(handle, format="png", dpi=110))
    finally:
        plt.close(fig)


def region_figure(A: np.ndarray, BK: np.ndarray, points: list[complex], disk_radius: float | None, title: str) -> plt.Figure:
    """The exact Schur region ``{s : rho(A - sBK) < 1}``, the guaranteed disk and the ``c lambda_i``."""
    from verify.region import spectral_radius_grid

    pts = np.array(points, dtype=complex) if points else np.zeros(0, dtype=complex)
    span = max(2.5, 1.3 * float(np.max(np.abs(pts))) if pts.size else 2.5)
    re = np.linspace(-0.5, span, 320)
    im = np.linspace(-span / 1.6, span / 1.6, 240)
    grid = re[None, :] + 1j * im[:, None]
    rho = spectral_radius_grid(A, BK, grid)
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    ax.contourf(re, im, (rho < 1).astype(float), levels=[0.5, 1.5], colors=["#cfe3f5"])
    ax.contour(re, im, rho, levels=[1.0], colors=["#1f5f99"], linewidths=1.2)
    handles = [matplotlib.patches.Patch(color="#cfe3f5", label=r"exact region $\rho(A - sBK) < 1$")]
    if disk_radius is not None:
        circle = matplotlib.patches.Circle((1, 0), disk_radius, fill=False, ec="tab:green", lw=1.6, ls="--")
        ax.add_patch(circle)
        handles.append(matplotlib.lines.Line2D([], [], color="tab:green", ls="--", label=f"guaranteed disk |1 - s| < {disk_radius:.3g}"))
    if pts.size:
        ax.plot(pts.real, pts.imag, "x", color="tab:red", ms=8, mew=2)
        handles.append(matplotlib.lines.Line2D([], [], color="tab:red", marker="x", ls="", mew=2, label=r"$c\lambda_i$, $i \geq 2$"))
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    ax.set_xlabel("Re s")
    ax.set_ylabel("Im s")
    ax.set_aspect("equal")
    ax.legend(handles=handles, loc="upper right", fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


#: The colour of each verdict status on a sweep map.
STATUS_COLOURS = {"proved": "#1a9850", "holds": "#a6d96a", "inconclusive": "#bdbdbd", "vacuous": "#9ecae1",
                  "refuted": "#d73027"}


@dataclass(frozen=True)
class MapRow:
    """One row of a sweep map: the points of one slice and what is drawn over them.

    ``columns`` are ``(name, values)``, one value per point: status strings (colour-coded by
    :data:`STATUS_COLOURS`) or floats (a log colour scale; NaN not drawn). ``theta`` None:
    the slice has no theta axis, and the points are drawn on one line.
    """

    label: str
    c: tuple[float, ...]
    theta: tuple[float, ...] | None
    columns: tuple[tuple[str, tuple[Any, ...]], ...]
    c_ranges: tuple[CRange, ...] = ()
    theta_bounds: tuple[ThetaBound, ...] = ()


def _limits(values: np.ndarray) -> tuple[float, float]:
    lo, hi = float(values.min()), float(values.max())
    pad = (hi - lo) / max(2 * (np.unique(values).size - 1), 1) if hi > lo else max(abs(lo) * 0.1, 0.1)
    return lo - pad, hi + pad


def sweep_map_figure(rows: Sequence[MapRow], title: str) -> plt.Figure:
    """A panel per row and column: each point at ``(c, theta)``, coloured by its status or value.

    Every panel of a row carries the row's ranges (vertical lines at the finite ends of each
    :class:`CRange`, a curve per :class:`ThetaBound`), listed with their labels in a legend
    beside the row; a legend of the statuses drawn is under the figure.
    """
    if not rows:
        raise ValueError("a sweep map needs at least one row")
    ncols = max(len(r.columns) for r in rows)
    fig, axes = plt.subplots(len(rows), ncols, figsize=(3.4 * ncols + 3.8, 2.7 * len(rows) + 1.2), squeeze=False,
                             layout="constrained")
    seen: list[str] = []
    for axes_row, row in zip(axes, rows):
        c = np.array(row.c, dtype=float)
        theta = np.zeros_like(c) if row.theta is None else np.array(row.theta, dtype=float)
        xlim, ylim = _limits(c), _limits(theta)
        cells = max(np.unique(c).size, np.unique(theta).size)
        size = float(np.clip((150.0 / cells) ** 2, 6.0, 260.0))
        handles = []
        for k, ax in enumerate(axes_row):
            if k >= len(row.columns):
                ax.set_visible(False)
                continue
            name, values = row.columns[k]
            if values and isinstance(values[0], str):
                ax.scatter(c, theta, c=[STATUS_COLOURS.get(v, "black") for v in values], marker="s", s=size,
                           edgecolors="none", zorder=2)
                seen += [v for v in values if v not in seen]
            else:
                v = np.array(values, dtype=float)
                shown = np.isfinite(v) & (v > 0)
                art = ax.scatter(c[shown], theta[shown], c=np.log10(v[shown]), cmap="viridis", marker="s", s=size,
                                 edgecolors="none", zorder=2)
                fig.colorbar(art, ax=ax, label=f"log10 {name}", shrink=0.85)
            handles = []
            for r in row.c_ranges:
                low, high = max(r.low, xlim[0]), min(r.high, xlim[1])
                if low < high:
                    ax.axvspan(low, high, color=r.colour, alpha=0.07, lw=0, zorder=0)
                for end in (r.low, r.high):
                    if math.isfinite(end) and end > 0:
                        ax.axvline(end, color=r.colour, ls=r.style, lw=1.4, zorder=3)
                handles.append(matplotlib.lines.Line2D([], [], color=r.colour, ls=r.style, lw=1.4, label=r.label))
            if row.theta is not None:
                for b in row.theta_bounds:
                    ax.plot(b.c, b.theta, color=b.colour, ls=b.style, lw=1.6, zorder=3)
                    handles.append(matplotlib.lines.Line2D([], [], color=b.colour, ls=b.style, lw=1.6, label=b.label))
            ax.set_xlim(*xlim)
            ax.set_ylim(*ylim)
            ax.set_title(name, fontsize=9)
            ax.set_xlabel("c", fontsize=8)
            ax.tick_params(labelsize=7)
            if row.theta is None:
                ax.set_yticks([])
            if k == 0:
                ax.set_ylabel(f"{row.label}\n" + ("theta" if row.theta is not None else "(no theta axis)"), fontsize=8)
        if handles:
            last = axes_row[len(row.columns) - 1]
            last.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=6.5, frameon=False)
    if seen:
        order = [s for s in STATUS_COLOURS if s in seen] + [s for s in seen if s not in STATUS_COLOURS]
        fig.legend(handles=[matplotlib.patches.Patch(color=STATUS_COLOURS.get(s, "black"), label=s) for s in order],
                   loc="outside lower center", ncols=len(order), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=10)
    return fig


def parameter_region_figure(report: Any, c_ranges: Sequence[CRange], theta_bounds: Sequence[ThetaBound],
                            title: str) -> plt.Figure:
    """The certified regions of ``certify --region`` (:class:`verify.interval_region.RegionReport`).

    A one-parameter region is a row of intervals along ``c`` (points as ticks), a
    two-parameter one a panel of boxes in ``(c, theta)``, coloured by status
    (:data:`STATUS_COLOURS`); every panel carries the paper's stated ranges: vertical lines at
    the finite ends of each :class:`CRange` and, on ``(c, theta)`` panels, each
    :class:`ThetaBound` curve.
    """
    from verify.interval_region import BoxRegion

    regions = list(report.regions)
    fig, axes = plt.subplots(len(regions), 1, figsize=(8.5, 1.3 + (3.2 if report.theta_window else 1.1) * len(regions)),
                             squeeze=False, layout="constrained")
    c_lo, c_hi = (float(x) for x in report.c_window)
    handles: list[Any] = []
    for ax, region in zip(axes[:, 0], regions):
        if isinstance(region, BoxRegion):
            corners = [[(float(b.c_low), float(b.theta_low)), (float(b.c_high), float(b.theta_low)),
                        (float(b.c_high), float(b.theta_high)), (float(b.c_low), float(b.theta_high))] for b in region.boxes]
            ax.add_collection(matplotlib.collections.PolyCollection(
                corners, facecolors=[STATUS_COLOURS.get(b.status.value, "black") for b in region.boxes],
                edgecolors="none", linewidths=0))
            t_lo, t_hi = (float(x) for x in region.theta_window)
            for bound in theta_bounds:
                ax.plot(bound.c, bound.theta, color=bound.colour, ls=bound.style, lw=1.6, zorder=3)
            ax.set_ylim(t_lo, t_hi)
            ax.set_ylabel("theta", fontsize=8)
        else:
            for piece in region.pieces:
                colour = STATUS_COLOURS.get(piece.status.value, "black")
                if piece.is_point:
                    ax.plot([float(piece.low)], [0.5], "|", color=colour, ms=14, mew=2, zorder=3)
                else:
                    ax.barh(0.5, float(piece.high) - float(piece.low), left=float(piece.low), height=0.5, color=colour, lw=0)
            ax.set_ylim(0, 1)
            ax.set_yticks([])
        for r in c_ranges:
            for end in (r.low, r.high):
                if math.isfinite(end) and c_lo <= end <= c_hi:
                    ax.axvline(end, color=r.colour, ls=r.style, lw=1.4, zorder=4)
        ax.set_xlim(c_lo, c_hi)
        ax.set_xlabel("c", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title(f"{region.check}: {region.modes}", fontsize=9)
    handles += [matplotlib.lines.Line2D([], [], color=r.colour, ls=r.style, lw=1.4, label=r.label) for r in c_ranges]
    if report.theta_window is not None:
        handles += [matplotlib.lines.Line2D([], [], color=b.colour, ls=b.style, lw=1.6, label=b.label) for b in theta_bounds]
    handles += [matplotlib.patches.Patch(color=STATUS_COLOURS[s], label=s) for s in ("proved", "refuted", "inconclusive")]
    fig.legend(handles=handles, loc="outside lower center", ncols=2, fontsize=7, frameon=False)
    fig.suptitle(title, fontsize=10)
    return fig
