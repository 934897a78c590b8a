"""The ``dmas-verify`` command line.

Exit status:

- 0 when a command ran (whatever its verdicts); for ``recheck``, when every certificate is
  verified, 1 when one is rejected (and 2 for an unreadable one);
- 2 for bad input (command line, case file, output path), with one line on stderr,
  ``dmas-verify: error: <file or field>: expected ...; found ...``, and nothing written;
- 3 for an internal error (a bug: any other exception), also in one line that names the
  exception and asks for a report, never a traceback;
- 2 also for an exception raised inside a user's paper file (``--paper FILE`` or a module
  outside this suite): its traceback, then ``dmas-verify: error in your paper file FILE:
  claim 'ID', PHASE: ERROR`` (:mod:`theorems.paper_code`);
- 130 when interrupted (Ctrl-C);
- 141 (128 + SIGPIPE, what a shell reports for a writer a closed pipe ends) when stdout is
  closed before the output is written (``dmas-verify check ... --json | head``): quietly,
  nothing on stderr, and the rest of the output discarded.

``--json`` prints one JSON document on stdout. ``--out`` and ``--plot`` are checked before
any work (not a folder, in a writable folder); an existing file there is replaced.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from fractions import Fraction
from pathlib import Path
from typing import Any, NoReturn

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # small dense matrices: threads only contend

import numpy as np  # noqa: E402

from sim import CaseError, load_case, read_spec, simulate  # noqa: E402
from sim.case import validate_spec  # noqa: E402

PROG = "dmas-verify"

#: Exit status of bad input and of an internal error (see the module docstring).
EXIT_BAD_INPUT = 2
EXIT_INTERNAL = 3
EXIT_INTERRUPTED = 130
#: Exit status when the reader of stdout closed it early (128 + SIGPIPE, as a shell reports it).
EXIT_CLOSED_PIPE = 141


class UsageError(Exception):
    """Bad command-line usage; reported in one line with exit status 2."""


#: Where the help names the default paper (:data:`theorems.DEFAULT_PAPER`, looked up only when help is shown).
_DEFAULT_PAPER = "{default_paper}"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(message)

    def format_help(self) -> str:
        from theorems import DEFAULT_PAPER  # not at every start: the registry's package is imported on demand

        return super().format_help().replace(_DEFAULT_PAPER, DEFAULT_PAPER)


def _output_path(value: str, option: str) -> Path:
    """Check an output file path before any work: its folder exists and is writable, and
    the path itself is not a folder or another non-regular file (an existing file is replaced)."""
    path = Path(value)
    if not path.parent.is_dir():
        raise UsageError(f"{option}: expected a file in an existing folder; found no folder {str(path.parent)!r}")
    if path.is_dir():
        raise UsageError(f"{option}: expected a file path; found the folder {str(path)!r}")
    if path.exists() and not path.is_file():
        raise UsageError(f"{option}: expected a regular file path; found {str(path)!r}, which is not a regular file")
    if not os.access(path.parent, os.W_OK | os.X_OK):
        raise UsageError(f"{option}: expected a writable folder; found {str(path.parent)!r} not writable")
    return path


def _certificate_dir(value: str | None) -> Path | None:
    """Check ``--certificates DIR`` before any work: a folder, or a new one in an existing writable folder."""
    if value is None:
        return None
    path = Path(value)
    if path.exists() and not path.is_dir():
        raise UsageError(f"--certificates: expected a folder; found {str(path)!r}, which is not a folder")
    where = path if path.is_dir() else path.parent
    if not where.is_dir() or not os.access(where, os.W_OK | os.X_OK):
        raise UsageError(f"--certificates: expected a folder in an existing writable folder; found {str(where)!r} "
                         "missing or not writable")
    return path


def _write_certificate_files(folder: Path | None, docs: list[Any]) -> None:
    """Write ``docs`` (named, :func:`reports.certificate_files.named`) into ``folder`` and say where; nothing
    without ``--certificates``."""
    if folder is None:
        return
    from .certificate_files import write_certificates

    paths = write_certificates(folder, docs)
    print(f"{len(paths)} certificate(s) written to {folder}", file=sys.stderr)


def _cmd_simulate(args: argparse.Namespace) -> int:
    plot = _output_path(args.plot, "--plot") if args.plot else None
    case = load_case(args.case)
    if plot is not None and "x" not in case.run.record:
        raise CaseError("run.record", f'expected "x" among the recorded fields to draw --plot; found {list(case.run.record)}')
    traj = simulate(case)
    if plot is not None:
        from .figures import save_figure, state_names, trajectory_figure

        protocol = "resilient protocol (d9)-(d11a)" if case.design.compensator else "standard protocol (3)"
        title = f"{Path(args.case).name}: {case.graph.n} agents, {protocol}"
        save_figure(trajectory_figure(traj, title, state_names(case.model.name)), plot)
    if args.json:
        json.dump(traj.to_json(), sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
    else:
        print(_summary(case, traj, plot))
    return 0


def _summary(case: Any, traj: Any, plot: Path | None) -> str:
    lines = [
        f"{case.graph.n} agents (n = {case.model.n}, m = {case.model.m}), {case.run.steps} steps, "
        + ("resilient protocol (d9)-(d11a)" if case.design.compensator else "standard protocol (3)")
        + (", with leader" if case.leader else ""),
    ]
    for event in traj.events:
        lines.append(f"  from step {event.step}: {event.label}")
    if traj.x is not None:
        last = traj.x[-1]
        lines.append(f"  final max |x_i|: {np.max(np.abs(last)):.4g}")
        if traj.xhat is not None:
            lines.append(f"  final max |x_i - xhat_i|: {np.max(np.abs(last - traj.xhat[-1])):.4g}")
    if traj.Gamma is not None:
        lines.append(f"  Gamma: {traj.Gamma[0]:.4g} at k = 0, {traj.Gamma[-1]:.4g} at k = {traj.k[-1]}")
    if plot is not None:
        lines.append(f"  figure written to {plot}")
    lines.append("  (a finite run shows behaviour; it does not decide long-run claims)")
    return "\n".join(lines)


#: The parameters ``--region`` takes, in the order they must be given.
REGION_PARAMETERS = ("c", "theta")
REGION_FORMAT = "c=LO:HI[,theta=LO:HI] with numbers LO < HI"
_REGION_NUMBER = re.compile(r"[+-]?(\d{1,60}(\.\d{0,60})?|\.\d{1,60})([eE][+-]?\d{1,3})?|[+-]?\d{1,60}/[1-9]\d{0,59}")


def parse_region(text: str) -> dict[str, tuple[Fraction, Fraction]]:
    """The windows of ``--region c=LO:HI[,theta=LO:HI]``, each end the exact rational it spells.

    Raises
    ------
    UsageError
        One line naming the option, what was expected and what was found.
    """
    windows: dict[str, tuple[Fraction, Fraction]] = {}
    parts = text.split(",")
    for k, part in enumerate(parts):
        name, eq, rest = part.partition("=")
        name = name.strip()
        if k >= len(REGION_PARAMETERS) or name != REGION_PARAMETERS[k] or not eq:
            expected = REGION_PARAMETERS[k] if k < len(REGION_PARAMETERS) else "nothing more"
            raise UsageError(f"--region: expected {REGION_FORMAT} ({expected} at part {k + 1}); found {text!r}")
        ends = rest.split(":")
        if len(ends) != 2:
            raise UsageError(f"--region: expected {name}=LO:HI; found {part.strip()!r}")
        if not all(_REGION_NUMBER.fullmatch(e.strip()) for e in ends):
            raise UsageError(f"--region: expected decimal or p/q numbers (exponents of at most 3 digits) in "
                             f"{name}=LO:HI; found {part.strip()!r}")
        low, high = (Fraction(e.strip()) for e in ends)
        if not low < high:
            raise UsageError(f"--region: expected LO < HI in {name}=LO:HI; found {part.strip()!r}")
        windows[name] = (low, high)
    return windows


def _region_tolerance(text: str) -> Fraction:
    """The share of ``--region-tolerance``, exactly as written, in (0, 1)."""
    if not _REGION_NUMBER.fullmatch(text.strip()) or not 0 < Fraction(text.strip()) < 1:
        raise UsageError(f"--region-tolerance: expected a share strictly between 0 and 1; found {text!r}")
    return Fraction(text.strip())


def _cmd_certify(args: argparse.Namespace) -> int:
    windows = parse_region(args.region) if args.region is not None else None
    tolerance = _region_tolerance(args.region_tolerance)
    out = _output_path(args.out, "--out") if args.out else None
    if out is not None:
        from .certificate import figure_path, parameter_figure_path

        _output_path(str(figure_path(out)), "--out (its figure)")
        if windows is not None:
            _output_path(str(parameter_figure_path(out)), "--out (its region figure)")
    certificates = _certificate_dir(args.certificates)
    written = read_spec(args.design)  # as written (decimals exact): what a certificate carries
    case = validate_spec(written, args.design)
    if windows is not None and "theta" in windows and case.design.compensator is None:
        raise UsageError(f"--region: expected theta=LO:HI only for a design with a [compensator]; found none in "
                         f"{args.design!r}")
    from verify.certify import certify

    paper = _paper(args)
    checks = certify(case, paper.design_checks)
    region = None
    if windows is not None:
        from verify.interval_region import RegionError, certify_region

        try:
            region = certify_region(case, windows["c"], windows.get("theta"), tolerance)
        except RegionError as exc:
            raise UsageError(f"--region: {exc}") from None
    if out is not None:
        _write_certificate(case, checks, Path(args.design).name, out, paper, region)
    if certificates is not None:
        from .certificate_files import check_certificates, named

        _write_certificate_files(certificates, named(check_certificates(case, written, checks, args.design)))
    if args.json:
        doc = {"design": case.spec, "checks": [v.to_json() for v in checks]}
        if region is not None:
            doc["region"] = region.to_json()
        json.dump(doc, sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
    else:
        width = max(len(v.id) for v in checks)
        for v in checks:
            print(f"{v.id:<{width}}  {v.status.value:<12}  {v.summary}")
        if region is not None:
            from .certificate import region_line

            for r in region.regions:
                print(region_line(r, region.margin(r)))
        if out is not None:
            print(f"certificate written to {out}")
    return 0


def _write_certificate(case: Any, checks: list[Any], source: str, out: Path, paper: Any, region: Any = None) -> None:
    from .certificate import figure_path, parameter_figure_path, region_plot, render_certificate
    from .figures import figure_writer, parameter_region_figure
    from .files import publish_together

    fig_path = figure_path(out)
    files = []
    region_name = None
    if region is not None:
        region_path = parameter_figure_path(out)
        region_name = region_path.name
        ranges = paper.stated_ranges(case, region.c_window) if paper.stated_ranges is not None else None
        fig = parameter_region_figure(region, ranges.c_ranges if ranges else (), ranges.theta_bounds if ranges else (),
                                      f"{source}: certified regions")
        files.append((region_path, figure_writer(fig)))
    sync_fig = region_plot(case, checks, source)  # None when sync-region has no modes (too many agents for them)
    if sync_fig is not None:
        files.insert(0, (fig_path, figure_writer(sync_fig)))
    markdown = render_certificate(source, checks, fig_path.name if sync_fig is not None else None, region,
                                  region_name, paper.check_advice).encode("utf-8")
    # the figures and the Markdown are published together or not at all
    publish_together([*files, (out, lambda handle: handle.write(markdown))])


def _paper(args: argparse.Namespace) -> Any:
    """The paper ``--paper`` names (a registered id, a module or a .py file; default this suite's paper)."""
    from theorems import DEFAULT_PAPER, PaperError, get_paper, load_paper

    try:
        return load_paper(args.paper) if args.paper is not None else get_paper(DEFAULT_PAPER)
    except PaperError as exc:
        raise UsageError(f"--paper: {exc}") from None


def _cmd_claims(args: argparse.Namespace) -> int:
    from theorems import executable_claims

    paper = _paper(args)
    claims = executable_claims(paper)
    if args.json:
        doc = {"paper": paper.id, "claims": [
            {"id": c.id, "where": c.where, "statement": c.statement, "hypotheses": [h.name for h in c.hypotheses],
             "method": c.method}
            for c in claims.values()
        ], "not_yet_executable": [i for i in paper.catalogue if i not in claims]}
        json.dump(doc, sys.stdout)
        sys.stdout.write("\n")
        return 0
    width = max(len(i) for i in paper.catalogue)
    for claim_id in paper.catalogue:
        c = claims.get(claim_id)
        print(f"{claim_id:<{width}}  {c.where if c else '(not executable yet)'}")
        if c:
            print(f"{'':<{width}}  \"{c.statement}\"")
    return 0


def _cmd_check(args: argparse.Namespace) -> int:
    from theorems import UnknownClaim, check_case, get_claim, interrupted, run_claims
    from theorems.paper_code import ClaimPhase, call

    paper = _paper(args)
    try:
        claims = [get_claim(i, paper) for i in args.ids]
    except UnknownClaim as exc:
        raise UsageError(str(exc)) from None
    if args.examples < 0:
        raise UsageError(f"--examples: expected an integer >= 0; found {args.examples}")
    certificates = _certificate_dir(args.certificates)
    if args.save and paper.corpus is None:
        raise UsageError(f"--save: expected a paper with a corpus folder; paper {paper.id!r} keeps none (Paper.corpus)")
    if args.case is not None:
        if args.save:
            raise UsageError("--save: stores what a search finds; it does not go with --case")
        spec = read_spec(args.case)
        # the paper's schema: a bad case file is an error, not a verdict
        call("", ClaimPhase.VALIDATE, paper.validate, spec, args.case, passes=(CaseError,))
        verdicts = [check_case(c, spec, args.case, paper) for c in claims]
    else:
        from theorems import parts

        from .progress import Progress
        from .workers import WorkersError, executor

        progress = Progress(sys.stderr, args.quiet, parts(claims, args.examples, args.seed), "part")
        try:
            with executor(args.workers, args.scheduler) as pool:
                verdicts = run_claims(claims, examples=args.examples, rng_seed=args.seed, paper=paper, pool=pool,
                                      progress=progress.done)
        except WorkersError as exc:
            raise UsageError(str(exc)) from None
        finally:
            progress.close()
    stopped = interrupted(verdicts, len(claims))
    saved = _save_counterexamples(verdicts, paper) if args.save else []
    if certificates is not None:
        from .certificate_files import verdict_certificates

        _write_certificate_files(certificates, verdict_certificates(verdicts))
    if args.json:
        json.dump({"claims": [v.to_json() for v in verdicts]}, sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
    else:
        width = max(len(v.id) for v in verdicts)
        for v in verdicts:
            print(f"{v.id:<{width}}  {v.status.value:<12}  {v.cases:>5} cases  {v.summary}")
        for path in saved:
            print(f"saved to the corpus: {path}")
    if stopped:
        print(f"{PROG}: interrupted: {len(verdicts)} of {len(claims)} claims shown, from what had finished "
              "(their evidence says which search shards)", file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0


def _save_counterexamples(verdicts: list[Any], paper: Any) -> list[Path]:
    """Store the counterexamples this run's search found of a failure kind that no paper instance,
    corpus entry or family already shows (one per kind: the corpus stays small and replays fast),
    in the paper's corpus folder."""
    from theorems import corpus

    saved = []
    for v in verdicts:
        found = v.evidence.get("counterexamples", [])
        known = {c["kind"] for c in found if not c["source"].startswith("search")}
        for c in found:
            if c["source"].startswith("search") and c["case"] is not None and c["kind"] not in known:
                known.add(c["kind"])
                path = corpus.save(v.id, c["case"], f"{v.id}: {c['kind']} ({c['source']})\n{c['summary']}", paper.corpus)
                if path is not None:
                    saved.append(path)
    return saved


def _cmd_report(args: argparse.Namespace) -> int:
    from .paper_report import write_report

    if args.examples < 0:
        raise UsageError(f"--examples: expected an integer >= 0; found {args.examples}")
    paper = _paper(args)
    out = Path(args.out if args.out is not None else paper.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out: {str(out)!r} exists and is not a folder")
    from theorems import DEFAULT_PAPER

    from .workers import WorkersError, check_workers, usable_cores

    workers = usable_cores() if args.workers is None else args.workers
    try:
        check_workers(workers, args.scheduler)
        verdicts = write_report(out, args.examples, args.seed, quiet=args.quiet, paper=args.paper or DEFAULT_PAPER,
                                workers=workers, scheduler=args.scheduler)
    except WorkersError as exc:
        raise UsageError(str(exc)) from None
    counts: dict[str, int] = {}
    for v in verdicts:
        counts[v.status.value] = counts.get(v.status.value, 0) + 1
    print(f"{len(verdicts)} claims: " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())))
    print(f"report written to {out / 'paper-verification.md'}")
    return 0


def _cmd_recheck(args: argparse.Namespace) -> int:
    from .certificate_files import recheck

    return recheck(args.certificates, sys.stdout, sys.stderr)


def _cmd_sweep(args: argparse.Namespace) -> int:
    from theorems import paper_spec

    from .sweep import run_sweep
    from .sweep_file import load_sweep
    from .workers import WorkersError, check_workers, usable_cores

    out = Path(args.out if args.out is not None else f"sweep-{Path(args.sweep).stem}")
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out: expected a folder; found {str(out)!r}, which is not a folder")
    if not out.parent.is_dir() or not os.access(out.parent, os.W_OK | os.X_OK):
        raise UsageError(f"--out: expected a folder in an existing writable folder; found {str(out.parent)!r} missing or not writable")
    workers = usable_cores() if args.workers is None else args.workers
    try:
        check_workers(workers, args.scheduler)
        sweep = load_sweep(args.sweep)
        run = run_sweep(sweep, out, workers, args.scheduler, quiet=args.quiet, paper=paper_spec(_paper(args)))
    except WorkersError as exc:
        raise UsageError(str(exc)) from None
    if args.json:
        doc = {"sweep": args.sweep, "out": str(out), "mode": sweep.mode.value, "points": len(run.points),
               "grid_points": sweep.grid_size, "seconds": run.seconds, "points_per_second": run.points_per_second,
               "workers": run.workers, "counts": run.counts()}
        json.dump(doc, sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
        return 0
    print(f"{len(run.points)} points ({sweep.mode.value}) in {run.seconds:.1f} s ({run.points_per_second:.2f} points/s, "
          f"workers: {run.workers})")
    for graph, per in run.counts().items():
        print(f"  {graph}: " + "; ".join(f"{check} " + ", ".join(f"{n} {s}" for s, n in sorted(tally.items()))
                                       for check, tally in per.items()))
    print(f"sweep written to {out / 'summary.md'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``dmas-verify``."""
    parser = _Parser(prog=PROG, description="Verify multi-agent control designs and the claims of papers about them "
                     f"(default paper: {_DEFAULT_PAPER}).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sim_p = sub.add_parser("simulate", help="simulate a case (TOML or JSON) and plot or print its trajectories")
    sim_p.add_argument("case", metavar="CASE.toml", help="the case file (TOML or JSON)")
    sim_p.add_argument("--json", action="store_true", help="print the trajectories as one JSON document")
    sim_p.add_argument("--plot", metavar="FILE.png",
                       help="write a figure of every state, ||eps_i|| and Gamma (an existing file is replaced)")
    sim_p.set_defaults(run=_cmd_simulate)
    cert = sub.add_parser("certify", help="certify a gain design (TOML or JSON): every check, with its method")
    cert.add_argument("design", metavar="DESIGN.toml", help="the design file (the case schema)")
    cert.add_argument("--json", action="store_true", help='print {"design": ..., "checks": [Verdict, ...]}')
    cert.add_argument("--out", metavar="FILE.md", help="write a Markdown certificate (and FILE-region.png beside it); "
                      "existing files are replaced")
    cert.add_argument("--region", metavar="c=LO:HI[,theta=LO:HI]",
                      help="also certify the region of c (exact intervals) or of (c, theta) (boxes) in the window "
                      "where the consensus and compensator checks hold")
    cert.add_argument("--region-tolerance", metavar="SHARE", default="0.01",
                      help="with --region c=...,theta=...: refine the boxes until at most this share of the window "
                      "is undecided (default 0.01)")
    paper_help = ("the paper: a registered id, a module or a .py file that defines PAPER, a theorems.Paper "
                  f"(default: {_DEFAULT_PAPER}, bare ids)")
    cert.add_argument("--paper", metavar="P", help=paper_help + "; its design checks join the paper-free ones, "
                      "its stated ranges the --region figure")
    certificates_help = ("write a JSON certificate (docs/certificates.md) of each proved or refuted {what} into "
                         "DIR (made if missing; existing files are replaced), for `dmas-verify recheck`")
    cert.add_argument("--certificates", metavar="DIR", help=certificates_help.format(what="check (consensus)"))
    cert.set_defaults(run=_cmd_certify)
    lst = sub.add_parser("claims", help="list the paper's claims (fixed ids)")
    lst.add_argument("--paper", metavar="P", help=paper_help)
    lst.add_argument("--json", action="store_true", help="print the catalogue as JSON")
    lst.set_defaults(run=_cmd_claims)
    chk = sub.add_parser("check", help="decide claims: paper instances, symbolic families, then a hypothesis search")
    chk.add_argument("ids", metavar="CLAIM_ID", nargs="+", help="claim ids (see `dmas-verify claims`)")
    chk.add_argument("--paper", metavar="P", help=paper_help)
    chk.add_argument("--examples", type=int, default=100, help="hypothesis examples per claim (default 100)")
    chk.add_argument("--seed", type=int, default=0, help="seed of the search (default 0); same seed, same verdicts")
    chk.add_argument("--case", metavar="FILE", help="decide the claims on this case (TOML or JSON): hypotheses, then the conclusion")
    chk.add_argument("--save", action="store_true", help="add the counterexamples this search finds to the paper's corpus folder")
    chk.add_argument("--json", action="store_true", help='print {"claims": [Verdict, ...]}')
    chk.add_argument("--workers", type=int, default=1, metavar="W",
                     help="run the claims and their search shards on W local worker processes (a Dask LocalCluster; "
                     "default 1: this process); the verdicts do not depend on W")
    chk.add_argument("--scheduler", metavar="ADDRESS", help="run them on the Dask cluster at ADDRESS (tcp://host:8786)")
    chk.add_argument("--quiet", action="store_true", help="no progress bar on stderr (there is none off a terminal)")
    chk.add_argument("--certificates", metavar="DIR",
                     help=certificates_help.format(what="instance (paper instances, corpus entries, the --case case)"))
    chk.set_defaults(run=_cmd_check)
    rck = sub.add_parser("recheck", help="re-verify certificates with the separate checker (checker/), without the engine")
    rck.add_argument("certificates", metavar="CERT", nargs="+", help="certificate files (JSON, docs/certificates.md)")
    rck.set_defaults(run=_cmd_recheck)
    rep = sub.add_parser("report", help="decide every claim and write the paper's verification report")
    rep.add_argument("--paper", metavar="P", help=paper_help)
    rep.add_argument("--out", metavar="DIR",
                     help="output folder (default the paper's, reports/paper for mustafa-modares), replaced whole "
                     "when the new report is complete")
    rep.add_argument("--examples", type=int, default=100, help="hypothesis examples per claim (default 100)")
    rep.add_argument("--seed", type=int, default=0, help="seed of the searches (default 0)")
    rep.add_argument("--quiet", action="store_true", help="no progress bar on stderr (there is none off a terminal)")
    rep.add_argument("--workers", type=int, metavar="W",
                     help="run the claims on W local worker processes (a Dask LocalCluster; 1: this process only; "
                     "default: the usable cores); the verdicts do not depend on W")
    rep.add_argument("--scheduler", metavar="ADDRESS", help="run the claims on the Dask cluster at ADDRESS (tcp://host:8786)")
    rep.set_defaults(run=_cmd_report)
    swp = sub.add_parser("sweep", help="certify or simulate every point of a sweep over graphs, c, theta, Q/R and attacks")
    swp.add_argument("sweep", metavar="SWEEP.toml", help="the sweep file: a [base] case and a [sweep] table of axes")
    swp.add_argument("--out", metavar="DIR", help="output folder (default sweep-<file stem>), replaced whole when complete")
    swp.add_argument("--workers", type=int, metavar="W",
                     help="run the points on W local worker processes (a Dask LocalCluster; 1: this process only; "
                     "default: the usable cores); the output does not depend on W")
    swp.add_argument("--scheduler", metavar="ADDRESS", help="run the points on the Dask cluster at ADDRESS (tcp://host:8786)")
    swp.add_argument("--paper", metavar="P", help=paper_help + "; its design checks join each point's, "
                     "its stated ranges the figures")
    swp.add_argument("--json", action="store_true", help="print a JSON summary (counts per graph, points per second)")
    swp.add_argument("--quiet", action="store_true", help="no progress bar on stderr (there is none off a terminal)")
    swp.set_defaults(run=_cmd_sweep)
    return parser


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def internal_error_line(exc: BaseException) -> str:
    """The one stderr line of an unexpected exception (exit :data:`EXIT_INTERNAL`)."""
    detail = _one_line(exc) or "no message"
    if len(detail) > 300:
        detail = detail[:297] + "..."
    return (f"{PROG}: error: internal error ({type(exc).__name__}: {detail}); this is a bug in dmas-verify, "
            "please report it to its issue tracker with the command line and the input file")


def paper_file_error(exc: BaseException, spec: str | None) -> bool:
    """Report an exception raised inside a user's paper file (``--paper``, :func:`theorems.registry.from_user`):
    its traceback, then one line naming the file, the claim and the phase. False (nothing printed) for any
    other exception, and for one in this suite's own papers: an internal error."""
    if "theorems.paper_code" not in sys.modules:  # no paper's code ran
        return False
    from theorems.paper_code import PaperCodeError
    from theorems.registry import from_user

    if not isinstance(exc, PaperCodeError) or spec is None or not from_user(spec):
        return False
    print(exc.trace.rstrip("\n"), *getattr(exc, "__notes__", ()), sep="\n", file=sys.stderr)
    print(f"{PROG}: error in your paper file {spec}: {_one_line(exc)}", file=sys.stderr)
    return True


def _discard_stdout() -> None:
    """Point stdout at the null device: the interpreter's flush at exit then has nowhere to fail."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # stdout without a file descriptor (captured, replaced): nothing to redirect
        pass


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (see the module docstring)."""
    args = None
    try:
        args = build_parser().parse_args(argv)
        status = args.run(args)
        sys.stdout.flush()  # a closed pipe shows here, not at the interpreter's exit
        return status
    except BrokenPipeError:
        _discard_stdout()
        return EXIT_CLOSED_PIPE
    except (CaseError, UsageError) as exc:
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as exc:  # the last resort: one line, never a traceback (but for a user's paper file's)
        if paper_file_error(exc, getattr(args, "paper", None)):
            return EXIT_BAD_INPUT
        try:
            print(internal_error_line(exc), file=sys.stderr)
        except Exception:  # noqa: BLE001 - even printing failed (e.g. a closed stderr)
            pass
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
