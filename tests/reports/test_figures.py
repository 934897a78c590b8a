"""reports/figures.py: what each figure draws, and how figures are written.

- ``trajectory_figure``: one axes per state component (a line per drawn agent, the leader
  dashed), then ``||eps_i||`` and ``Gamma`` on log axes (zeros drawn at a floor, never lost),
  a vertical line per event on every axes; at most :data:`MAX_AGENTS_DRAWN` agents, evenly
  spaced from the first to the last, and the title says how many.
- ``region_figure``: the exact region ``{s : rho(A - sBK) < 1}`` (for A = BK = 1 the disk
  ``|1 - s| < 1``), the guaranteed disk and the ``c lambda_i``, each in the legend when given,
  the region computed on a window that holds every ``c lambda_i``.
- ``sweep_map_figure``: a panel per row and column, each point at ``(c, theta)`` coloured by
  its status (:data:`STATUS_COLOURS`) or by the log of its value; every panel of a row carries
  the row's ranges (vertical lines at the finite positive ends of each ``CRange``, a curve per
  ``ThetaBound``), listed in a legend beside the row; one legend of the statuses drawn.
- ``plot_figure``: a claim's plot data (:mod:`theorems.plots`), an axes per panel with its title and
  labels, a line (or markers) per series, a log panel's zeros at a floor, the reference dashed in
  black, a legend beside; the same data gives the same PNG bytes.
- ``figure_writer`` / ``save_figure``: a PNG (magic bytes, the figure's size at 110 dpi),
  the figure closed afterwards, and nothing half-written left when saving fails.
"""

from __future__ import annotations

import dataclasses
import io
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.colors  # noqa: E402
import matplotlib.contour  # noqa: E402
import matplotlib.lines  # noqa: E402
import matplotlib.patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import verify.region  # noqa: E402
from reports.figures import (  # noqa: E402
    MAX_AGENTS_DRAWN,
    STATUS_COLOURS,
    MapRow,
    figure_writer,
    region_figure,
    save_figure,
    sweep_map_figure,
    trajectory_figure,
)
from sim import Digraph, Event, Trajectory  # noqa: E402
from theorems.stated_ranges import CRange, ThetaBound  # noqa: E402

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
STEPS = 30


def _trajectory(n_agents: int, n: int = 2, *, eps: bool = True, gamma: bool = True, leader: bool = False,
                events: tuple[Event, ...] = ()) -> Trajectory:
    rng = np.random.default_rng(n_agents)
    shape = (STEPS + 1, n_agents, n)
    return Trajectory(
        k=np.arange(STEPS + 1), x=rng.standard_normal(shape), xc=None,
        eps=rng.standard_normal(shape) if eps else None, epsbar=None, epshat=None, xhat=None, d=None,
        Gamma=rng.uniform(0.1, 1.0, STEPS + 1) if gamma else None,
        x_leader=rng.standard_normal((STEPS + 1, n)) if leader else None, events=events,
    )


def _data_lines(ax: plt.Axes) -> list[matplotlib.lines.Line2D]:
    """The series of an axes (drawn over every k), not the vertical event lines."""
    return [line for line in ax.lines if len(line.get_xdata()) == STEPS + 1]


def _event_steps(ax: plt.Axes) -> list[float]:
    return sorted(float(line.get_xdata()[0]) for line in ax.lines if len(line.get_xdata()) == 2)


@pytest.fixture(autouse=True)
def _close_figures() -> Iterator[None]:
    yield
    plt.close("all")


# ------------------------------------------------------------------ trajectory_figure
@pytest.mark.parametrize("n_agents", [1, 3, 12, 13, MAX_AGENTS_DRAWN, MAX_AGENTS_DRAWN + 1, 137])
def test_one_axes_per_component_then_eps_and_gamma_with_at_most_max_agents(n_agents: int) -> None:
    traj = _trajectory(n_agents)
    fig = trajectory_figure(traj, "T")
    states, eps_ax, gamma_ax = fig.axes[:2], fig.axes[2], fig.axes[3]
    assert len(fig.axes) == 4
    drawn = min(n_agents, MAX_AGENTS_DRAWN)
    shown = [int(line.get_label().removeprefix("agent ")) - 1 for line in _data_lines(states[0])]
    assert len(shown) == drawn and shown[0] == 0 and shown[-1] == n_agents - 1
    gaps = np.diff(shown)
    assert np.all(gaps >= 1) and (gaps.size == 0 or gaps.max() - gaps.min() <= 1)  # evenly spaced
    assert fig.get_suptitle() == ("T" if n_agents <= MAX_AGENTS_DRAWN else f"T ({drawn} of {n_agents} agents drawn)")
    for j, ax in enumerate(states):
        assert ax.get_ylabel() == f"x[{j + 1}]" and ax.get_yscale() == "linear"
        for line, i in zip(_data_lines(ax), shown):
            assert np.array_equal(line.get_xdata(), traj.k) and np.array_equal(line.get_ydata(), traj.x[:, i, j])
    norms = np.linalg.norm(traj.eps, axis=2)
    eps_lines = _data_lines(eps_ax)
    assert len(eps_lines) == drawn and eps_ax.get_yscale() == "log"
    for line, i in zip(eps_lines, shown):
        assert np.allclose(line.get_ydata(), norms[:, i], rtol=1e-15, atol=0)
    (gamma_line,) = _data_lines(gamma_ax)
    assert np.array_equal(gamma_line.get_ydata(), traj.Gamma) and gamma_ax.get_yscale() == "log"
    assert (states[0].get_legend() is not None) == (drawn <= 12)
    assert fig.axes[-1].get_xlabel() == "step k"


def test_events_are_marked_on_every_axes_and_named_on_the_first() -> None:
    events = (Event(5, "sin actuator attack on agent 3"), Event(12, "compensator on (theta = 0.3)"))
    fig = trajectory_figure(_trajectory(4, events=events), "T")
    for ax in fig.axes:
        assert _event_steps(ax) == [5.0, 12.0]
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert texts == ["k = 5: sin actuator attack on agent 3", "k = 12: compensator on (theta = 0.3)"]


def test_the_leader_is_drawn_dashed_in_black_and_names_label_the_states() -> None:
    traj = _trajectory(3, n=3, eps=False, gamma=False, leader=True)
    fig = trajectory_figure(traj, "T", state_names=["depth", "pitch", "rate"])
    assert len(fig.axes) == 3
    assert [ax.get_ylabel() for ax in fig.axes] == ["depth", "pitch", "rate"]
    for j, ax in enumerate(fig.axes):
        (leader,) = [line for line in _data_lines(ax) if line.get_label() == "leader"]
        assert leader.get_linestyle() == "--" and matplotlib.colors.to_hex(leader.get_color()) == "#000000"
        assert np.array_equal(leader.get_ydata(), traj.x_leader[:, j])
        assert len(_data_lines(ax)) == 4


def test_zeros_on_the_log_axes_are_drawn_at_a_floor_below_the_top() -> None:
    traj = _trajectory(2)
    traj.Gamma[10:] = 0.0  # consensus reached exactly
    traj.eps[:, 1] = 0.0  # an agent with no error at all
    fig = trajectory_figure(traj, "T")
    (gamma,) = _data_lines(fig.axes[3])
    top = traj.Gamma.max()
    assert np.all(gamma.get_ydata()[10:] == 1e-15 * top) and np.array_equal(gamma.get_ydata()[:10], traj.Gamma[:10])
    eps_top = np.linalg.norm(traj.eps, axis=2).max()
    assert np.all(_data_lines(fig.axes[2])[1].get_ydata() == 1e-15 * eps_top)


def test_log_ticks_are_powers_of_ten_in_plain_text_superscripts() -> None:
    from reports.figures import decade_label

    assert [decade_label(v) for v in (1e-15, 1e-5, 1.0, 10.0, 1e12)] == ["10⁻¹⁵", "10⁻⁵", "10⁰", "10¹", "10¹²"]
    assert [decade_label(v) for v in (2.5, 3e-7, 0.0, -1.0, float("inf"))] == ["2.5", "3e-07", "", "", ""]
    fig = trajectory_figure(_trajectory(2), "T")
    fig.canvas.draw()
    labels = [t.get_text() for ax in fig.axes[2:] for t in ax.get_yticklabels() if t.get_text()]
    assert labels and all("$" not in t and t.startswith("10") for t in labels)  # no mathtext to parse per figure
    assert [ax.get_ylabel() for ax in fig.axes[2:]] == ["‖εᵢ‖", "Γ(k)"]


def test_a_trajectory_without_x_is_refused() -> None:
    traj = _trajectory(2)
    with pytest.raises(ValueError, match="record x"):
        trajectory_figure(dataclasses.replace(traj, x=None), "T")


# ------------------------------------------------------------------ region_figure
def test_the_region_of_a_single_integrator_is_the_unit_disk_about_one() -> None:
    points = [0.5 + 0.25j, 1.5 - 0.5j]
    fig = region_figure(np.array([[1.0]]), np.array([[1.0]]), points, 0.75, "region")
    (ax,) = fig.axes
    (contour,) = [c for c in ax.collections if isinstance(c, matplotlib.contour.ContourSet) and list(c.levels) == [1.0]]
    boundary = contour.get_paths()[0].vertices  # the contour rho = 1
    assert np.allclose(np.hypot(boundary[:, 0] - 1, boundary[:, 1]), 1.0, atol=0.02)
    (disk,) = [p for p in ax.patches if isinstance(p, matplotlib.patches.Circle)]
    assert disk.center == (1, 0) and disk.radius == 0.75
    (marks,) = [line for line in ax.lines if line.get_marker() == "x"]
    assert marks.get_xdata().tolist() == [0.5, 1.5] and marks.get_ydata().tolist() == [0.25, -0.5]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert len(labels) == 3 and labels[1] == "guaranteed disk |1 - s| < 0.75"
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_title()) == ("Re s", "Im s", "region")


def test_without_disk_or_points_only_the_region_is_drawn() -> None:
    fig = region_figure(np.array([[1.0]]), np.array([[1.0]]), [], None, "region")
    (ax,) = fig.axes
    assert not [p for p in ax.patches if isinstance(p, matplotlib.patches.Circle)]
    assert not [line for line in ax.lines if line.get_marker() == "x"]
    assert len(ax.get_legend().get_texts()) == 1


class _GridSeen(Exception):
    """Stops region_figure once it has asked for the spectral radii on its grid."""

    def __init__(self, grid: np.ndarray) -> None:
        self.grid = grid


def _region_window(points: list[complex], monkeypatch: pytest.MonkeyPatch) -> np.ndarray:
    def seen(A: np.ndarray, BK: np.ndarray, grid: np.ndarray) -> np.ndarray:
        raise _GridSeen(grid)

    monkeypatch.setattr(verify.region, "spectral_radius_grid", seen)
    with pytest.raises(_GridSeen) as grid:
        region_figure(np.array([[1.0]]), np.array([[0.1]]), points, None, "region")
    return grid.value.grid


def _c_lambdas(graph: str, c: float) -> list[complex]:
    """``c lambda_i`` for every nonzero eigenvalue of the graph's normalized Laplacian."""
    eig = np.linalg.eigvals(Digraph.named(graph).normalized_laplacian(sparse=False))
    return [c * complex(lam) for lam in eig if abs(lam) > 1e-9]


@pytest.mark.parametrize(("graph", "c"), [("path:5", 1.0), ("path:5", 30.0), ("cycle:3", 1.0), ("cycle:10", 8.0),
                                         ("complete:6", 8.0), ("random:8:3", 4.0)])
def test_the_region_is_computed_where_every_c_lambda_lies(graph: str, c: float, monkeypatch: pytest.MonkeyPatch) -> None:
    points = _c_lambdas(graph, c)
    grid = _region_window(points, monkeypatch)
    for p in points:
        assert grid.real.min() <= p.real <= grid.real.max() and grid.imag.min() <= p.imag <= grid.imag.max(), p


# ------------------------------------------------------------------ writing
def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == PNG_MAGIC
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")  # IHDR width, height


def _expected_size(fig: plt.Figure) -> tuple[int, int]:
    width, height = fig.get_size_inches() * 110
    return round(width), round(height)


def _half_written(handle: IO[bytes], **_: Any) -> None:
    handle.write(PNG_MAGIC + b"half")
    raise OSError(28, "No space left on device")


def test_figure_writer_writes_a_png_and_closes_the_figure() -> None:
    fig = trajectory_figure(_trajectory(2), "T")
    size = _expected_size(fig)
    buffer = io.BytesIO()
    figure_writer(fig)(buffer)
    assert _png_size(buffer.getvalue()) == size
    assert not plt.fignum_exists(fig.number)


def test_figure_writer_closes_the_figure_when_saving_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    fig = trajectory_figure(_trajectory(2), "T")
    monkeypatch.setattr(fig, "savefig", _half_written)
    with pytest.raises(OSError, match="No space left"):
        figure_writer(fig)(io.BytesIO())
    assert not plt.fignum_exists(fig.number)


def test_save_figure_replaces_the_file_with_a_png(tmp_path: Path) -> None:
    out = tmp_path / "fig.png"
    out.write_bytes(b"old")
    fig = region_figure(np.array([[1.0]]), np.array([[1.0]]), [0.5], 0.5, "region")
    size = _expected_size(fig)
    save_figure(fig, out)
    assert _png_size(out.read_bytes()) == size
    assert not plt.fignum_exists(fig.number)
    assert [p.name for p in tmp_path.iterdir()] == ["fig.png"]


def test_a_failed_save_leaves_the_previous_file_whole_and_no_temporary_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "fig.png"
    out.write_bytes(b"previous figure")
    fig = trajectory_figure(_trajectory(2), "T")
    monkeypatch.setattr(fig, "savefig", _half_written)
    with pytest.raises(OSError, match="No space left"):
        save_figure(fig, out)
    assert out.read_bytes() == b"previous figure"
    assert [p.name for p in tmp_path.iterdir()] == ["fig.png"]
    assert not plt.fignum_exists(fig.number)


def test_saving_into_a_missing_folder_fails_and_closes_the_figure(tmp_path: Path) -> None:
    fig = trajectory_figure(_trajectory(2), "T")
    with pytest.raises(FileNotFoundError):
        save_figure(fig, tmp_path / "missing" / "fig.png")
    assert not plt.fignum_exists(fig.number) and not list(tmp_path.iterdir())


# ------------------------------------------------------------------ sweep_map_figure
def _map_row(columns: tuple, theta: tuple | None = (0.1, 0.5, 0.1, 0.5)) -> MapRow:
    return MapRow("cycle:4", (1.0, 1.0, 2.0, 2.0), theta, columns,
                  (CRange("Theorem 1", 0.0, 1.5), CRange("Theorem 5", 1.8, float("inf"), "--", "#6a3d9a")),
                  (ThetaBound("theta bound", (1.0, 2.0), (0.4, 0.3)),))


def test_each_point_is_drawn_at_c_theta_in_its_status_colour_with_the_ranges_on_every_panel() -> None:
    statuses = ("proved", "refuted", "inconclusive", "proved")
    fig = sweep_map_figure([_map_row((("consensus", statuses), ("hinf", ("holds",) * 4)))], "T")
    panels = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in panels] == ["consensus", "hinf"] and fig.get_suptitle() == "T"
    for ax, expected in zip(panels, (statuses, ("holds",) * 4)):
        (points,) = ax.collections
        assert np.array_equal(points.get_offsets(), [[1.0, 0.1], [1.0, 0.5], [2.0, 0.1], [2.0, 0.5]])
        colours = [matplotlib.colors.to_hex(c) for c in points.get_facecolors()]
        assert colours == [STATUS_COLOURS[s] for s in expected]
        vertical = sorted(float(line.get_xdata()[0]) for line in ax.lines if len(line.get_xdata()) == 2
                          and line.get_xdata()[0] == line.get_xdata()[1])
        assert vertical == [1.5, 1.8]  # the finite ends > 0 only (not 0, not inf)
        (curve,) = [line for line in ax.lines if list(line.get_xdata()) == [1.0, 2.0]]
        assert list(curve.get_ydata()) == [0.4, 0.3]
    labels = [t.get_text() for t in panels[-1].get_legend().get_texts()]
    assert labels == ["Theorem 1", "Theorem 5", "theta bound"]
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["proved", "holds", "inconclusive", "refuted"]


def test_values_are_drawn_on_a_log_scale_and_without_theta_on_one_line() -> None:
    fig = sweep_map_figure([_map_row((("Gamma_final", (1.0, 10.0, float("nan"), 100.0)),), theta=None)], "T")
    ax = fig.axes[0]
    points = ax.collections[0]
    assert np.array_equal(points.get_offsets(), [[1.0, 0.0], [1.0, 0.0], [2.0, 0.0]])  # NaN left out
    assert np.allclose(points.get_array(), [0.0, 1.0, 2.0])
    assert "no theta axis" in ax.get_ylabel()
    assert not [line for line in ax.lines if list(line.get_xdata()) == [1.0, 2.0]]  # no theta curve without theta
    assert not fig.legends  # no statuses drawn


def test_a_sweep_map_needs_a_row() -> None:
    with pytest.raises(ValueError, match="at least one row"):
        sweep_map_figure([], "T")


def test_a_region_figure_has_a_panel_per_region_coloured_by_status_with_the_ranges() -> None:
    from fractions import Fraction as Fr

    from reports.figures import parameter_region_figure
    from sim import Case
    from verify.interval_region import certify_region

    case = Case.from_dict({"agents": {"A": [[Fr(1, 2)]], "B": [[1]]}, "graph": {"edges": [[1, 2]]},
                           "gain": {"K": [[1]], "c": 1}, "compensator": {"theta": Fr(1, 2)}})
    ranges = [CRange("Theorem 1", 0.5, 2.0)]
    bounds = [ThetaBound("theta bound", (0.0, 4.0), (0.7, 0.6))]
    one = certify_region(case, (Fr(-4), Fr(4)))
    fig = parameter_region_figure(one, ranges, bounds, "one")
    axes = fig.axes
    assert len(axes) == len(one.regions) == 3
    green = matplotlib.colors.to_rgba(STATUS_COLOURS["proved"])
    assert any(p.get_facecolor() == green for p in axes[0].patches)  # the proved interval (-1, 3)
    assert {ln.get_xdata()[0] for ln in axes[0].lines if ln.get_linestyle() == "-"} >= {0.5, 2.0}
    plt.close(fig)
    two = certify_region(case, (Fr(-4), Fr(4)), (Fr(0), Fr(1)), tolerance=Fr(5, 100))
    fig = parameter_region_figure(two, ranges, bounds, "two")
    boxes = fig.axes[1].collections[0]
    assert len(boxes.get_paths()) == len(two.regions[1].boxes)
    assert any(tuple(ln.get_ydata()) == (0.7, 0.6) for ln in fig.axes[1].lines)
    plt.close(fig)


def test_plot_figure_draws_each_panel_of_a_claims_plot_data() -> None:
    from reports.figures import plot_figure
    from theorems.plots import Figure, Panel, Reference, Scale, series

    data = Figure("a claim", (
        Panel("linear", (series("a", [1, 2, 3]), series("b", [3, 2], [0.5, 1.5], points=True)),
              reference=Reference("average", 2.0), x_label="k", y_label="x"),
        Panel("log", (series("e", [1.0, 0.0, 1e-3]),), Scale.LOG),
    ))
    fig = plot_figure(data)
    try:
        first, second = fig.axes[:2]
        assert len(fig.axes) == 2 and fig._suptitle.get_text() == "a claim"
        assert first.get_title(loc="left") == "linear" and first.get_xlabel() == "k" and first.get_ylabel() == "x"
        a, b, ref = first.lines
        assert list(a.get_xdata()) == [0.0, 1.0, 2.0] and b.get_linestyle() == "None" and b.get_marker() == "o"
        assert ref.get_linestyle() == "--" and ref.get_color() == "black" and list(ref.get_ydata()) == [2.0, 2.0]
        assert [t.get_text() for t in first.get_legend().get_texts()] == ["a", "b", "average"]
        assert second.get_yscale() == "log"
        (e,) = second.lines
        assert e.get_ydata()[1] == pytest.approx(1e-15)  # the zero at the floor, not lost
    finally:
        plt.close(fig)
    same = [io.BytesIO(), io.BytesIO()]
    for buffer in same:
        figure_writer(plot_figure(data))(buffer)
    assert same[0].getvalue() == same[1].getvalue()  # the PNG depends on the data alone


def test_plot_figure_needs_a_panel() -> None:
    from reports.figures import plot_figure
    from theorems.plots import Figure

    with pytest.raises(ValueError, match="figure 'empty': expected at least one panel"):
        plot_figure(Figure("empty", ()))


def test_in_a_notebooks_kernel_the_figures_keep_its_backend() -> None:
    """Importing the figures in a Jupyter kernel (a certificate displayed there) must not replace its inline backend;
    anywhere else they draw with Agg."""
    import subprocess
    import sys

    probe = ("import sys, types, matplotlib; {kernel}matplotlib.use('svg'); import reports.figures; "
             "print(matplotlib.get_backend())")
    seen = [subprocess.run([sys.executable, "-c", probe.format(kernel=kernel)], capture_output=True, text=True,
                           check=True).stdout.strip()
            for kernel in ("sys.modules['ipykernel'] = types.ModuleType('ipykernel'); ", "")]
    assert [b.lower() for b in seen] == ["svg", "agg"]
