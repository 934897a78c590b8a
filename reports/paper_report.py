"""``dmas-verify report``: every claim of the paper decided, rendered with its figures.

The claims are decided by :mod:`theorems` (this module only runs and renders them); the
paper's record (:class:`theorems.Paper`, default the default paper) gives its catalogue,
title, figures and scenario files.
Output: ``DIR/paper-verification.md``, ``DIR/verdicts.json``, ``DIR/figures/*.png``,
``DIR/certificates/*.json`` (the certificates of the proved and refuted instances,
docs/certificates.md, linked from the Markdown, which counts the complete ones), the
same bytes on every run of the same tree, settings and installed packages' outputs (so the
committed report is what the main job writes on a fresh clone), and ``DIR/run-log.json``
(:data:`RUN_LOG`, untracked): what differs from run to run (the date, the run time, the
seconds of each claim, the package versions). All are written into a fresh staging folder that replaces ``DIR`` only when complete, so a failed or
interrupted run leaves the previous report whole (see :func:`reports.files.swap_folder`;
the next run restores a report left in ``.DIR.old`` and removes stale staging folders).
"""

from __future__ import annotations

import datetime
import io
import importlib.metadata
import json
import platform
import shutil
import sys
import time
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from sim import CaseError, Case, read_spec, simulate
from sim.case import validate_spec

from theorems import DEFAULT_PAPER, Paper, get_claim, get_paper, interrupted, load_paper, paper_spec, parts, run_claims
from theorems.paper_code import ClaimPhase, call
from verify import Verdict
from verify.verdict import markdown_cell

from .figures import figure_writer, plot_figure, state_names, trajectory_figure
from .certificate_files import REPORT_FOLDER, certificate_links, count_line, verdict_certificates, write_certificates
from .files import make_staging, recover_folder, swap_folder
from .progress import Progress
from .workers import executor, run_in_order
from sim.toml_writer import case_to_toml


def decide_all(ids: tuple[str, ...], examples: int, seed: int, progress: Progress, paper_spec: str = DEFAULT_PAPER,
               pool: Executor | None = None) -> list[Verdict]:
    """Decide the claims ``ids`` of a paper (:func:`theorems.run_claims`); their verdicts in the order of ``ids``.

    Parameters
    ----------
    ids : tuple of str
        Claim ids of the paper.
    examples, seed : int
        Each claim's search budget and seed.
    progress : Progress
        Told of each part (a claim's known cases, each search shard) as it is in, and of each
        claim's status as it is decided.
    paper_spec : str
        The paper, as :func:`theorems.load_paper` takes it (an id, a module, or an absolute
        ``.py`` path): worker processes load it themselves.
    pool : concurrent.futures.Executor, optional
        Where the parts run (:func:`reports.workers.executor`); None: here, one after another.
        The verdicts do not depend on the pool or on the number of its workers.

    Raises
    ------
    KeyboardInterrupt
        When interrupted: a report is written whole or not at all.
    """
    paper = load_paper(paper_spec)
    claims = [get_claim(claim_id, paper) for claim_id in ids]
    verdicts = run_claims(claims, examples=examples, rng_seed=seed, paper=paper, pool=pool, progress=progress.done,
                          finished=lambda v: progress.finished(f"{v.id}: {v.status.value}"))
    if interrupted(verdicts, len(claims)):
        raise KeyboardInterrupt
    return verdicts


#: The run's details that differ from run to run, beside the report and not tracked.
RUN_LOG = "run-log.json"


def _versions() -> dict[str, str]:
    names = ("dmas-verify", "numpy", "scipy", "sympy", "python-flint", "cvxpy", "clarabel", "hypothesis", "matplotlib")
    out = {"python": platform.python_version()}
    for name in names:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def _one_line(v: Verdict) -> str:
    text = v.summary.split(". ")[0]
    return text if len(text) <= 160 else text[:157] + "..."


@dataclass(frozen=True)
class FigureJob:
    """One figure of the report (:func:`figure_png`): a claim's own figure of its counterexample, or a case
    simulated and drawn.

    Attributes
    ----------
    name : str
        The PNG's file name in ``figures/``.
    title : str
        The figure's title (a simulated case's; a claim's figure carries its own).
    case : dict
        The case as a dict: a counterexample (already validated), or a scenario file as read
        here (so a worker on another machine needs no file of ours).
    claim : str or None
        The claim whose :attr:`theorems.Claim.figure` draws ``case``; None: ``case`` is simulated
        (:func:`sim.simulate`) and drawn as trajectories.
    paper : str or None
        With ``claim``, its paper as :func:`theorems.load_paper` takes it (:func:`theorems.paper_spec`).
    """

    name: str
    title: str
    case: dict[str, Any]
    claim: str | None = None
    paper: str | None = None


def figure_png(job: FigureJob) -> bytes:
    """The PNG of ``job`` (empty when the claim's figure gives none for this case).

    A claim's figure is its plot data (:attr:`theorems.Claim.figure`, of the case as the
    claim types it) drawn by :func:`reports.figures.plot_figure`; a case without a claim is
    simulated and drawn by :func:`reports.figures.trajectory_figure`. A module-level
    function of picklable arguments, so the report's figures are drawn on the same workers
    as its claims.
    """
    if job.claim is not None:
        claim = get_claim(job.claim, load_paper(job.paper or DEFAULT_PAPER))
        assert claim.figure is not None
        data = call(claim.id, ClaimPhase.FIGURE, claim.figure, call(claim.id, ClaimPhase.PREPARE, claim.prepare, job.case))
        if data is None:
            return b""
        fig = plot_figure(data)
    else:
        case = Case.from_dict(job.case)
        fig = trajectory_figure(simulate(case), job.title, state_names(case.model.name))
    buffer = io.BytesIO()
    figure_writer(fig)(buffer)
    return buffer.getvalue()


#: Steps of a counterexample's simulated figure; a random attack's figure runs longer, so that the
#: growth of one realization (a random walk grows like sqrt(k)) shows, where 120 steps look bounded.
FIGURE_STEPS, RANDOM_FIGURE_STEPS = 120, 5000


def _counterexample_job(v: Verdict) -> FigureJob | None:
    """The figure of a counterexample that is a whole case the simulator runs, else None."""
    case_dict = v.counterexample
    if not case_dict or not {"agents", "graph", "gain"} <= set(case_dict):
        return None
    random = any(a.get("signal") == "random" for a in case_dict.get("attack", []))
    steps = RANDOM_FIGURE_STEPS if random else FIGURE_STEPS
    case_dict = {**case_dict, "run": {"steps": steps, "seed": 0}}
    try:
        Case.from_dict(case_dict)
    except CaseError:
        return None
    what = "one realization of its random attack, seed 0" if random else "simulated"
    return FigureJob(f"counterexample-{v.id}.png", f"{v.id}: counterexample ({what}, {steps} steps)", case_dict)


def figure_jobs(verdicts: list[Verdict], paper: Paper) -> list[FigureJob]:
    """Every figure :func:`render_report` shows: each counterexample's (in the order of ``verdicts``), then the paper's.

    A counterexample of a claim with its own :attr:`theorems.Claim.figure` is drawn from that; of one
    without, the generic figure (:func:`_counterexample_job`).
    """
    jobs = []
    for v in verdicts:
        if v.counterexample and get_claim(v.id, paper).figure is not None:
            jobs.append(FigureJob(f"counterexample-{v.id}.png", "", v.counterexample, v.id, paper_spec(paper)))
        elif (job := _counterexample_job(v)) is not None:
            jobs.append(job)
    if paper.figures and paper.examples is not None:
        for fig in paper.figures:
            path = paper.examples / fig.example
            spec = read_spec(path)
            validate_spec(spec, str(path))  # a scenario file that is not a valid case is an error here, naming it
            jobs.append(FigureJob(f"paper-{fig.id}.png", f"Fig. {fig.id}: {fig.example}", spec))
    return jobs


def _paper_figures(verdicts: dict[str, Verdict], paper: Paper) -> list[str]:
    if not paper.figures or paper.examples is None:
        return []
    folder = paper.examples.name
    claims = ", ".join(f"`{c}`" for c in dict.fromkeys(f.claim for f in paper.figures))
    lines = ["## The paper's simulation figures, reproduced", "",
             f"Each scenario is a file in `{folder}/` that states in comments every value the paper leaves out. "
             "A finite run shows behaviour; the verdicts below come from the exact linear structure over every "
             f"choice consistent with the text (see the claims {claims}).", ""]
    for fig in paper.figures:
        tag, example, key = fig.id, fig.example, fig.key
        name = f"paper-{tag}.png"
        v = verdicts.get(fig.claim)
        if v is None:
            found = f"`{fig.claim}` was not decided in this run"
        elif key is None:
            found = f"**{v.status.value}**: {markdown_cell(_one_line(v))}"
        else:
            tallies: dict[str, dict[str, int]] = {}
            for inst in v.evidence.get("paper_instances", []):
                for statement, result in inst.get("evidence", {}).get("statements", {}).items():
                    if statement.startswith(key):
                        tallies.setdefault(statement, {}).setdefault(result, 0)
                        tallies[statement][result] += 1
            found = "; ".join(f"{s}: " + ", ".join(f"{r} on {n}" for r, n in sorted(c.items()))
                              for s, c in tallies.items()) or "no statement checked"
            found += " of the consistent choices"
        lines += [f"### Fig. {tag} (`{folder}/{example}`)", "", f"![Fig. {tag}](figures/{name})", "",
                  f"- **The paper:** {fig.caption}", f"- **The suite:** {found}", ""]
    return lines


def _status_cell(v: Verdict, instance: dict[str, Any], links: dict[tuple[str, str], str]) -> str:
    """An instance's status, linked to its certificate when it has one."""
    name = links.get((v.id, instance["instance"]))
    return instance["status"] if name is None else f"{instance['status']} ([certificate]({REPORT_FOLDER}/{name}))"


def _claim_section(v: Verdict, paper: Paper, drawn: set[str],
                   links: dict[tuple[str, str], str] | None = None) -> list[str]:
    claim = get_claim(v.id, paper)
    lines = [f"## `{v.id}`: **{v.status.value}**", "", f"*{claim.where}.* {claim.statement}.", ""]
    if claim.hypotheses:
        lines += ["**Hypotheses:** " + "; ".join(h.name for h in claim.hypotheses) + ".", ""]
    setting = v.evidence.get("setting")
    if setting:
        lines += ["**The text's setting** (ranks the counterexamples, filters none): " + "; ".join(setting["predicates"])
                  + "." + (" No counterexample in it was found for: " + ", ".join(setting["kinds_without_a_counterexample_in_it"])
                           + "." if setting["kinds_without_a_counterexample_in_it"] else ""), ""]
    lines += [f"**Method:** {claim.method}", "", f"**Result:** {v.summary}", ""]
    paper = v.evidence.get("paper_instances", [])
    if paper:
        lines += ["| instance | status | decided by | summary |", "|---|---|---|---|"]
        shown = paper if len(paper) <= 12 else paper[:12]
        lines += [f"| {markdown_cell(p['instance'])} | {_status_cell(v, p, links or {})} | {p['decided_by']} | "
                  f"{markdown_cell(p['summary'])} |" for p in shown]
        if len(paper) > 12:
            lines.append(f"| ... {len(paper) - 12} more (see `verdicts.json`) | | | |")
        lines.append("")
    for fam in v.evidence.get("families", []):
        lines += [f"**Symbolic family ({fam['decided_by']}):** {fam['status']}: {markdown_cell(fam['summary'])}", ""]
    stored = v.evidence.get("corpus", [])
    if stored:
        refuting = sum(c["status"] == "refuted" for c in stored)
        lines += [f"**Corpus:** {len(stored)} stored counterexample(s) replayed before the search, {refuting} "
                  "refuting again.", ""]
    search = v.evidence.get("search", {})
    if search.get("examples"):
        lines += [f"**Search:** {search['tried']} cases tried (seed {search['seed']}), "
                  f"{search['hypotheses_failed']} of them outside the hypotheses.", ""]
    if v.evidence.get("not_reached"):
        lines += [f"**Not reached by the search:** {v.evidence['not_reached']}.", ""]
    found = v.evidence.get("counterexamples", [])
    if len(found) > 1:
        if setting:
            lines += ["| counterexample from | failure kind | setting | summary |", "|---|---|---|---|"]
            lines += [f"| {markdown_cell(c['source'])} | {c['kind']} | {markdown_cell(c['setting'])} | "
                      f"{markdown_cell(c['summary'])} |" for c in found[:12]]
        else:
            lines += ["| counterexample from | failure kind | summary |", "|---|---|---|"]
            lines += [f"| {markdown_cell(c['source'])} | {c['kind']} | {markdown_cell(c['summary'])} |" for c in found[:12]]
        if len(found) > 12:
            lines.append(f"| ... {len(found) - 12} more (see `verdicts.json`) |" + " |" * (3 if setting else 2))
        lines.append("")
    if v.counterexample:
        where = f"; {found[0]['setting']}" if found and found[0].get("setting") else ""
        head = f" ({found[0]['kind']}, from {found[0]['source']}{where})" if found else ""
        lines += [f"**Counterexample**{head}: `dmas-verify check {v.id} --case FILE` on this case refutes the claim "
                  "again; it also pastes into `dmas-verify simulate` or `certify`:", "", "```toml",
                  case_to_toml(v.counterexample).rstrip(), "```", ""]
        name = f"counterexample-{v.id}.png"
        if name in drawn:
            lines += [f"![counterexample of {v.id}](figures/{name})", ""]
    return lines


def render_report(verdicts: list[Verdict], provenance: dict[str, Any], figures: Path,
                  paper: Paper | None = None, pool: Executor | None = None,
                  progress: Callable[[str], None] | None = None) -> str:
    """The Markdown report of a paper (default the default paper) from stored verdicts.

    Writes the figures (:func:`figure_jobs`) into ``figures``, drawn on ``pool`` when one is
    given (:func:`reports.workers.run_in_order`), else here; ``progress`` is told the name
    of each figure as it is drawn.
    """
    paper = paper or get_paper(DEFAULT_PAPER)
    jobs = figure_jobs(verdicts, paper)
    tell = progress or (lambda name: None)
    drawn_now = run_in_order(pool, figure_png, [(job,) for job in jobs], lambda i, png: tell(jobs[i].name))
    for job, png in zip(jobs, drawn_now):
        if png:  # a claim's figure may say nothing helps for this case
            (figures / job.name).write_bytes(png)  # into the staging folder, published whole
    drawn = {job.name for job, png in zip(jobs, drawn_now) if png}
    by_id = {v.id: v for v in verdicts}
    cited = f"*{paper.reference}*" if paper.reference else "the paper"
    lines = [f"# {paper.title}", "",
             f"Every claim of {cited}, decided by `dmas-verify report`. **proved**: a rigorous certificate (exact or "
             "ball arithmetic); **holds**: no counterexample among the cases tried (not a proof); **refuted**: a "
             "counterexample, re-checked; **vacuous**: the hypotheses cannot hold; **inconclusive**: not decided.", "",
             "| claim | where | status | cases (proved) | evidence |", "|---|---|---|---|---|"]
    for v in verdicts:
        claim = get_claim(v.id, paper)
        proved = sum(p["status"] == "proved" for p in v.evidence.get("paper_instances", []))
        proved += sum(f["status"] == "proved" for f in v.evidence.get("families", []))
        lines.append(f"| [`{v.id}`](#{v.id.replace('.', '')}-{v.status.value}) | {markdown_cell(claim.where)} | "
                     f"**{v.status.value}** | {v.cases} ({proved}) | {markdown_cell(_one_line(v))} |")
    lines += ["", count_line(verdicts), ""]
    links = certificate_links(verdicts)
    for v in verdicts:
        lines += _claim_section(v, paper, drawn, links)
    lines += _paper_figures(by_id, paper)
    lines += ["## Provenance", "", "| | |", "|---|---|"]
    lines += [f"| {k} | {markdown_cell(str(val))} |" for k, val in provenance.items()]
    return "\n".join(lines) + "\n"


def write_report(out: Path, examples: int, seed: int, quiet: bool = False, ids: tuple[str, ...] | None = None,
                 stderr: TextIO | None = None, paper: str = DEFAULT_PAPER, workers: int = 1,
                 scheduler: str | None = None) -> list[Verdict]:
    """Decide every claim of a paper and write the report folder atomically (see the module docstring).

    Parameters
    ----------
    out : pathlib.Path
        The report folder (the paper's default is :attr:`theorems.Paper.out`).
    examples, seed : int
        The search's budget per claim and its seed.
    quiet : bool
        No progress lines on ``stderr``.
    ids : tuple of str, optional
        The claims to decide (default the paper's whole catalogue).
    stderr : text stream, optional
        Where progress goes (default ``sys.stderr`` at the call).
    paper : str
        The paper as :func:`theorems.load_paper` takes it (default :data:`theorems.DEFAULT_PAPER`);
        a ``.py`` path is made absolute for the workers.
    workers, scheduler : int, str or None
        Where the claims run (:func:`reports.workers.executor`): ``workers`` local processes
        (1: this process), or the Dask cluster at ``scheduler``. The verdicts are the same.
    """
    stderr = sys.stderr if stderr is None else stderr  # the stream at call time, not at import
    if paper.endswith(".py") or Path(paper).is_file():
        paper = str(Path(paper).resolve())
    record = load_paper(paper)
    ids = record.catalogue if ids is None else ids
    start = time.perf_counter()
    out = Path(out)
    recover_folder(out)  # a previous run killed mid-swap or mid-render
    progress = Progress(stderr, quiet, parts([get_claim(claim_id, record) for claim_id in ids], examples, seed), "part")
    with executor(max(1, min(workers, len(ids))) if scheduler is None else workers, scheduler) as pool:
        try:
            verdicts = decide_all(ids, examples, seed, progress, paper, pool)
        finally:
            progress.close()
        out.parent.mkdir(parents=True, exist_ok=True)
        staging = make_staging(out)
        try:
            figures = staging / "figures"
            figures.mkdir()
            provenance = {"seed": seed, "examples per claim": examples, "claims": len(ids),
                          "workers": scheduler or workers, "run details": f"{RUN_LOG} (not tracked)"}
            claims = [{**c, "evidence": {k: x for k, x in c["evidence"].items() if k != "seconds"}}
                      for c in (v.to_json() for v in verdicts)]  # a copy: the verdicts keep their seconds
            run_log = {"date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                       "run time (s)": None, "versions": _versions(),
                       "seconds per claim": {v.id: v.evidence.get("seconds") for v in verdicts}}
            drawing = Progress(stderr, quiet, len(figure_jobs(verdicts, record)), "figure")
            try:
                markdown = render_report(verdicts, provenance, figures, record, pool, drawing.done)
            finally:
                drawing.close()
            (staging / "paper-verification.md").write_text(markdown, encoding="utf-8")
            write_certificates(staging / REPORT_FOLDER, verdict_certificates(verdicts))
            doc = {"provenance": provenance, "claims": claims}
            (staging / "verdicts.json").write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n", encoding="utf-8")
            run_log["run time (s)"] = round(time.perf_counter() - start, 1)
            (staging / RUN_LOG).write_text(json.dumps(run_log, indent=1) + "\n", encoding="utf-8")
            swap_folder(staging, out)
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise
    return verdicts
