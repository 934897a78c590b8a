"""The Markdown certificate of ``dmas-verify certify --out FILE.md``, and in Jupyter.

It renders stored Verdicts (each section is :meth:`verify.Verdict.to_markdown`); it
decides nothing. :class:`Certificate` is what the Python API gives back for one design:
the verdicts of :func:`verify.certify.certify` with the name they are rendered under.
"""

from __future__ import annotations

import base64
import io
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sim import Case
from theorems import DEFAULT_PAPER, Paper, load_paper
from verify import Status, Verdict
from verify.certify import certify
from verify.interval_region import BoxRegion, CMargin, CRegion, RegionReport
from verify.verdict import markdown_cell

if TYPE_CHECKING:
    from matplotlib.figure import Figure

ADVICE = {
    "dare": "Check that (A, B) is stabilizable and that Q1, R1 are symmetric positive definite; a closed loop on the unit circle means the weights are degenerate (e.g. Q1 = 0).",
    "consensus": "Choose c inside the admissible interval of the sync-region check, or redesign K (e.g. another Q1, R1) so that every c lambda_i lies in the Schur region of A - sBK.",
    "sync-region": "The guaranteed disk is only sufficient: if consensus is proved, the design is fine; otherwise move c so that every c lambda_i lies within |1 - s| < r of the DARE disk.",
    "compensator": "The loop on (x - xhat, d) must be Schur: without a leader, a marginally stable A keeps its eigenvalues on the consensus direction, which the compensator cannot act on; pin the network to a leader or accept a bounded drift.",
    "hinf": "A gain without a certificate usually comes from a loop that is not certified Schur; the frequency-sweep lower bound in the evidence still shows the size of the gain.",
}


def render_certificate(source: str, checks: list[Verdict], figure: str | None, region: RegionReport | None = None,
                       region_figure: str | None = None, advice: Mapping[str, str] | None = None) -> str:
    """Markdown for the checks of one design; ``figure`` is the region figure's relative path.

    ``region`` (``certify --region``) adds a section on the certified regions, with the figure at
    ``region_figure``; without it the text is unchanged. ``advice``: what to change for a
    paper's design checks, by check id (:attr:`theorems.registry.Paper.check_advice`), beside
    :data:`ADVICE` for the paper-free ones.
    """
    advice = {**ADVICE, **(advice or {})}
    lines = [f"# Certificate: `{source}`", "", "| check | status | summary |", "|---|---|---|"]
    for v in checks:
        lines.append(f"| `{v.id}` | **{v.status.value}** | {markdown_cell(v.summary)} |")
    lines.append("")
    lines.append("Statuses: **proved** = rigorous certificate (exact or ball arithmetic); **holds** = numeric checks "
                 "passed, not a proof; **refuted** = counterexample re-checked; **vacuous** = the check's hypotheses "
                 "cannot hold; **inconclusive** = not decided.")
    for v in checks:
        lines += ["", v.to_markdown()]
        if v.id == "sync-region" and figure:
            lines += ["", f"![synchronization region]({figure})"]
        if v.status in (Status.REFUTED, Status.INCONCLUSIVE, Status.VACUOUS) and v.id in advice:
            lines += ["", f"*What to change:* {advice[v.id]}"]
    if region is not None:
        lines += ["", *render_region(region, region_figure)]
    return "\n".join(lines) + "\n"


def _end(point: dict[str, Any]) -> str:
    """A short exact value as written; anything else as a decimal with what it is exactly."""
    if point["exact"] and len(point["value"]) <= 20:
        return point["value"]
    if point["exact"]:
        return f"{float(Fraction(point['value'])):.12g} (exactly {point['value']})"
    return f"{point['value']} (root of {point['polynomial']} in [{point['isolating'][0]}, {point['isolating'][1]}])"


def region_line(region: CRegion | BoxRegion, margin: CMargin | None = None) -> str:
    """One line on a region: the proved set of c (and the design's certified margin), or the shares of a
    (c, theta) window."""
    if isinstance(region, CRegion):
        where = "" if margin is None else f"; {margin.describe()}"
        return f"region {region.check}: {region.describe()} (endpoints: {region.endpoints}){where}"
    shares = ", ".join(f"{s.value} {100 * region.share(s):.3g} %" for s in (Status.PROVED, Status.REFUTED, Status.INCONCLUSIVE))
    short = "" if region.reached else f" (the tolerance {100 * float(region.tolerance):g} % undecided not reached)"
    return f"region {region.check}: {shares} of the window in {len(region.boxes)} boxes{short}"


def render_region(report: RegionReport, figure: str | None) -> list[str]:
    """Markdown lines of the section on the certified regions (:func:`verify.interval_region.certify_region`)."""
    window = f"c in [{report.c_window[0]}, {report.c_window[1]}]"
    if report.theta_window is not None:
        window += f", theta in [{report.theta_window[0]}, {report.theta_window[1]}]"
    lines = ["## Certified regions", "", f"Window: {window}; decided in {report.seconds:.2f} s. **proved**: every mode "
             "Schur at every point; **refuted**: at none (or, for a point, not Schur there); **inconclusive**: not decided. "
             "A, B, K, theta are taken as written (a DARE gain K as its floats' binary values, so its boundaries "
             "are exact rationals of long denominators)."]
    for region in report.regions:
        lines += ["", f"### `{region.check}`: {region.modes}", "", markdown_cell(region_line(region, report.margin(region))), "",
                  markdown_cell(region.detail)]
        if isinstance(region, CRegion):
            lines += ["", "| status | from | to | how |", "|---|---|---|---|"]
            for piece in region.pieces:
                d = piece.to_dict()
                to = "(the point)" if piece.is_point else markdown_cell(_end(d["c"]["high"]))
                lines.append(f"| **{d['status']}** | {markdown_cell(_end(d['c']['low']))} | {to} | {markdown_cell(piece.detail)} |")
    if figure:
        lines += ["", f"![certified region]({figure})"]
    return lines


def figure_path(out: Path) -> Path:
    """Where the region figure of a certificate at ``out`` goes (beside it)."""
    return out.with_name(out.stem + "-region.png")


def parameter_figure_path(out: Path) -> Path:
    """Where the figure of ``certify --region`` goes (beside the certificate at ``out``)."""
    return out.with_name(out.stem + "-parameters.png")


@dataclass(frozen=True)
class Certificate:
    """The checks of one design, which Jupyter renders as the certificate's Markdown and its region figure.

    Parameters
    ----------
    source : str
        What the checks are about: the title of the certificate (in the CLI, the design
        file's name).
    checks : tuple of Verdict
        The verdicts of :func:`verify.certify.certify`, in its order (a list is taken as a tuple).
    advice : mapping
        What to change for the paper's design checks, by check id (:attr:`theorems.registry.Paper.check_advice`).
    case : sim.Case, optional
        The design checked (:meth:`from_case` keeps it), from which a notebook draws the
        region figure; without it the certificate is its text alone.
    """

    source: str
    checks: tuple[Verdict, ...]
    advice: Mapping[str, str] = field(default_factory=dict)
    case: Case | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "checks", tuple(self.checks))

    @classmethod
    def from_case(cls, case: Case, source: str = "case", paper: Paper | str | None = None) -> Certificate:
        """Run every check of ``dmas-verify certify`` on ``case`` (:func:`verify.certify.certify`).

        Parameters
        ----------
        case : sim.Case
            E.g. from :func:`sim.load_case` or :func:`sim.case_from_statespace`.
        source : str
            The certificate's title.
        paper : theorems.Paper or str, optional
            The paper whose design checks join the paper-free ones (a record or a spec for
            :func:`theorems.load_paper`); default :data:`theorems.DEFAULT_PAPER`.
        """
        if not isinstance(paper, Paper):
            paper = load_paper(DEFAULT_PAPER if paper is None else paper)
        return cls(source, tuple(certify(case, paper.design_checks)), paper.check_advice, case)

    def region_png(self) -> bytes | None:
        """The region figure of ``certify --out`` (:func:`region_plot`) as PNG; None without the case or the
        ``sync-region`` check's modes."""
        if self.case is None:
            return None
        from .figures import figure_writer

        fig = region_plot(self.case, list(self.checks), self.source)
        if fig is None:
            return None
        buffer = io.BytesIO()
        figure_writer(fig)(buffer)
        return buffer.getvalue()

    def _repr_markdown_(self) -> str:
        """The text of ``certify --out`` (:func:`render_certificate`), the region figure in it when there is one."""
        return self._markdown(self.region_png())

    def _repr_mimebundle_(self, include: Any = None, exclude: Any = None) -> dict[str, str | bytes]:
        """What Jupyter shows: the Markdown (:meth:`_repr_markdown_`, the figure inline) and the region figure alone
        as ``image/png`` beside it, for a front end that takes the image."""
        png = self.region_png()
        bundle: dict[str, str | bytes] = {"text/markdown": self._markdown(png)}
        if png is not None:
            bundle["image/png"] = png
        return bundle

    def _markdown(self, png: bytes | None) -> str:
        """:func:`render_certificate`, the figure ``png`` inline (a data URI) where ``certify --out`` links its file."""
        figure = "data:image/png;base64," + base64.b64encode(png).decode("ascii") if png is not None else None
        return render_certificate(self.source, list(self.checks), figure, advice=self.advice)


def region_plot(case: Case, checks: list[Verdict], source: str) -> Figure | None:
    """The region figure of a certificate: the exact Schur region of ``A - sBK``, the guaranteed disk and the
    modes ``c lambda_i`` of the ``sync-region`` check (:func:`reports.figures.region_figure`); None without them."""
    from .figures import region_figure

    sync = next((v for v in checks if v.id == "sync-region" and "c_lambda" in v.evidence), None)
    if sync is None:
        return None
    points = [complex(p["re"], p["im"]) for p in sync.evidence["c_lambda"]]
    title = f"{source}: Schur region of A - sBK and the modes c lambda_i"
    return region_figure(case.design.model.A, case.design.BK, points, sync.evidence.get("disk_radius"), title)
