"""Performance measurements of dmas-verify, each figure beside its baseline in the same run.

    python benchmarks/run.py [--quick] [--json] [--out DIR] [--only SECTION,...] [--from JSON]

Sections (issues 11 and 12), one function each:

- ``report``: seconds per claim of the default paper at the report's settings, in one
  process, and the wall time of ``dmas-verify report`` on 1 and 2 workers.
- ``certification``: the rigorous ``consensus`` check per graph family and N, with the
  float baseline (numpy eigenvalues of Lhat and of ``A - c lambda BK``) where dense is
  feasible; ``certify`` with every check on ``path:1000``; the mode decomposition against
  one monolithic Schur certificate; ``certify`` on ``cycle``, ``random`` and ``path`` at
  N = 1,000 / 10,000 / 100,000 with a compensator (oscillator and AUV), each check's seconds
  and status beside the spectrum enclosure they all start from.
- ``simulation``: :func:`sim.simulate` (standard and resilient protocol, attacked) against
  a plain sparse numpy loop, a plain dense loop, the floor of the Lhat products alone and
  ``control.forced_response`` on the Kronecker state space, checking that the trajectories
  agree; 100,000 agents of the resilient protocol against the floor; the structured step
  against ``scipy.signal.dlsim``.
- ``campaign``: a 2,000-example campaign on a 2-worker Dask LocalCluster against one
  process, and the throughput of ``dmas-verify sweep`` on 1 and 2 workers.

The machine is shared and has few cores, so every figure is a ratio of times measured in
this run, the subject and its baseline interleaved and the best of several repeats taken;
seconds are for orientation only. Writes ``performance.md`` and ``performance-scaling.png``
(time against N, log-log) into ``reports/`` (or ``--out``); ``--json`` prints every row as
one JSON document.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
import tracemalloc
from collections import Counter
from collections.abc import Callable, Sequence
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import scipy
import scipy.signal
import scipy.sparse as sp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from reports.files import write_text_atomic  # noqa: E402
from sim import Case, simulate  # noqa: E402
from sim.engine import runs_compiled  # noqa: E402
from sim.graph import MAX_NAMED_EDGES  # noqa: E402
import checker  # noqa: E402
import verify.certify as certify_module  # noqa: E402
from verify.certificates import consensus_witness, document, to_bytes  # noqa: E402
from verify.certify import certify  # noqa: E402
from verify.systems import case_graph  # noqa: E402
from verify.consensus import consensus_verdict  # noqa: E402
from verify.interval_region import box_region, c_region  # noqa: E402
from verify.kernel import schur_certificate  # noqa: E402
from verify.verdict import Status  # noqa: E402

try:  # optional baseline
    import control
except ImportError:  # pragma: no cover - python-control is a test dependency
    control = None

SECTIONS = ("report", "certification", "simulation", "campaign")
FAMILIES = ("cycle", "random", "complete", "star", "path")
#: Largest N for the dense float baselines (numpy eigenvalues of Lhat).
DENSE_FLOAT_AGENTS = 2_000
#: Largest N for ``control.forced_response`` (dense Kronecker state space): standard, resilient.
FORCED_RESPONSE_AGENTS = {"standard": 1_000, "resilient": 300}
#: Largest N for the plain dense numpy loop.
DENSE_LOOP_AGENTS = 100
#: The targets of issues 11 and 12.
TARGETS = {
    "report_wall_2_workers_s": 45.0,
    "certify_all_s": 30.0,
    "consensus_10000_s": 60.0,
    "certify_scale_slowest_s": 60.0,
    "simulate_over_plain_sparse": 1.2,
    "simulate_over_plain_dense": 1.0,
    "resilient_100k_over_floor": 1.3,
    "campaign_speedup": 1.7,
}
#: Claims tried for the campaign speed-up (a search that is not trivially short).
CAMPAIGN_CANDIDATES = ("laplacian-spectrum", "lemma-2", "theorem-2.3")
#: Fast claims for the per-claim split under ``--quick``.
QUICK_CLAIMS = ("laplacian-spectrum", "lemma-1", "lemma-2", "step-q2-positive", "step-eq-d8")


# ---------------------------------------------------------------------------------------
# timing and tables


def _best_of(repeats: int, fn: Callable[[], Any]) -> tuple[float, Any]:
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def interleaved(repeats: int, subjects: dict[str, Callable[[], Any]]) -> tuple[dict[str, float], dict[str, Any]]:
    """The best time of each callable over ``repeats`` rounds, the callables interleaved.

    Parameters
    ----------
    repeats : int
        Rounds; each round runs every callable once, in reverse order on odd rounds so that
        none is always first after the others' garbage.
    subjects : dict of str to callable
        What to time, by name.

    Returns
    -------
    (dict, dict)
        The best seconds and the last result of each callable, by name.
    """
    best = {name: float("inf") for name in subjects}
    out: dict[str, Any] = {}
    names = list(subjects)
    for r in range(repeats):
        for name in names if r % 2 == 0 else names[::-1]:
            t0 = time.perf_counter()
            out[name] = subjects[name]()
            best[name] = min(best[name], time.perf_counter() - t0)
    return best, out


def _ratio(num: float | None, den: float | None) -> float | None:
    return num / den if num is not None and den else None


def _fmt(value: Any, spec: str = ".3g") -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)) and spec in (".3g", ","):
        return f"{value:,}"
    if isinstance(value, float):
        return format(value, spec)
    return str(value)


def table(columns: Sequence[tuple[str, str]], rows: Sequence[Sequence[Any]]) -> list[str]:
    """A Markdown table.

    Parameters
    ----------
    columns : sequence of (str, str)
        Each column's header and alignment (``"<"`` left, ``">"`` right).
    rows : sequence of sequence
        The cells, already formatted (``|`` in a cell is escaped).

    Returns
    -------
    list of str
        The table's lines.
    """
    cell = lambda v: str(v).replace("|", "\\|")  # noqa: E731
    lines = ["| " + " | ".join(h for h, _ in columns) + " |",
             "|" + "|".join("---:" if a == ">" else "---" for _, a in columns) + "|"]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows]
    return lines


# ---------------------------------------------------------------------------------------
# 1. the report, split by claim


def report_split(claim_ids: Sequence[str] | None, examples: int) -> dict[str, Any]:
    """Seconds per claim of the default paper at the report's settings, in this process.

    Parameters
    ----------
    claim_ids : sequence of str, optional
        The claims (default the paper's whole catalogue, as ``dmas-verify report`` runs them).
    examples : int
        Hypothesis examples per claim (the report's default is 100), seed 0.

    Returns
    -------
    dict
        ``claims``: one row per claim (id, seconds, status), slowest first; ``total_s``;
        ``top3_share``: the fraction of the total in the three slowest.
    """
    from theorems import DEFAULT_PAPER, get_claim, get_paper, run_claim

    paper = get_paper(DEFAULT_PAPER)
    ids = list(claim_ids) if claim_ids is not None else list(paper.catalogue)
    rows = []
    for cid in ids:
        t0 = time.perf_counter()
        verdict = run_claim(get_claim(cid, paper), examples=examples, rng_seed=0)
        rows.append({"claim": cid, "seconds": time.perf_counter() - t0, "status": verdict.status.value})
    rows.sort(key=lambda r: -r["seconds"])
    total = sum(r["seconds"] for r in rows)
    for r in rows:
        r["share"] = r["seconds"] / total
    return {"examples": examples, "claims": rows, "total_s": total,
            "top3_share": sum(r["seconds"] for r in rows[:3]) / total}


def _dmas_verify() -> list[str]:
    script = Path(sys.executable).with_name("dmas-verify")
    if script.exists():
        return [str(script)]
    found = shutil.which("dmas-verify")
    return [found] if found else [sys.executable, "-m", "reports.cli"]


def report_wall(workers: Sequence[int], repeats: int = 2) -> list[dict[str, Any]]:
    """Wall seconds of ``dmas-verify report --out TMP --quiet --workers W`` (a subprocess, default settings).

    Parameters
    ----------
    workers : sequence of int
        The worker counts to run, interleaved (all of them, then all again).
    repeats : int
        Runs of each worker count; the best is taken, as for every other figure here.

    Returns
    -------
    list of dict
        One row per worker count: the best seconds, every run's, the worst exit status, and
        the target where it applies.
    """
    runs: dict[int, list[tuple[float, int]]] = {w: [] for w in workers}
    for _ in range(repeats):
        for w in workers:
            with tempfile.TemporaryDirectory() as tmp:
                t0 = time.perf_counter()
                done = subprocess.run([*_dmas_verify(), "report", "--out", str(Path(tmp) / "paper"), "--quiet",
                                       "--workers", str(w)], cwd=ROOT, capture_output=True, text=True, timeout=3600)
                runs[w].append((time.perf_counter() - t0, done.returncode))
    return [{"workers": w, "seconds": min(t for t, _ in runs[w]), "runs_s": [t for t, _ in runs[w]],
             "exit_status": max((code for _, code in runs[w]), key=abs),
             "target_s": TARGETS["report_wall_2_workers_s"] if w == 2 else None} for w in workers]


# ---------------------------------------------------------------------------------------
# 2. certification


def _consensus_case(graph: str, model: str, c: float | Decimal, **extra: Any) -> Case:
    return Case.from_dict({"agents": {"model": model}, "graph": {"name": graph},
                           "gain": {"Q": "identity", "R": "identity", "c": c}, **extra})


def _family_c(family: str, model: str) -> float:
    return 2.0 if model == "auv-diving" and family in ("star", "path") else 0.8


def _graph_name(family: str, n: int) -> str | None:
    if family == "complete" and n * (n - 1) > MAX_NAMED_EDGES:
        return None
    return f"random:{n}:1" if family == "random" else f"{family}:{n}"


def _short_method(method: str, width: int = 64) -> str:
    head = method.split(":")[0].strip()
    return head if len(head) <= width else head[: width - 3] + "..."


def deciding_method(verdict: Any) -> str:
    """The mode methods that decided a ``consensus`` verdict, with their counts.

    Refuted: the methods of the refuted modes; inconclusive: those of the undecided modes;
    proved: those of every mode (each as the text before its first colon).
    """
    modes = verdict.evidence["modes"]
    if verdict.status.value == "refuted":
        modes = [m for m in modes if m["refuted"]]
    elif verdict.status.value == "inconclusive":
        modes = [m for m in modes if not m["certified"] and not m["refuted"]] or modes
    counts = Counter(_short_method(m["method"]) for m in modes)
    return "; ".join(f"{k} (x{v})" if v > 1 else k for k, v in counts.most_common(3))


def float_spectral_margin(case: Case, eigenvalues: np.ndarray) -> tuple[float, float]:
    """The float spectral radius over the modes of ``A - c lambda BK`` and ``|1 - rho|``.

    Parameters
    ----------
    case : Case
        The design.
    eigenvalues : numpy.ndarray
        The eigenvalues of Lhat (numpy, floats); the one nearest 0 is dropped.
    """
    d = case.design
    lam = eigenvalues[np.argsort(np.abs(eigenvalues))[1:]]
    M = d.model.A[None, :, :] - d.c * lam[:, None, None] * d.BK[None, :, :]
    rho = float(np.max(np.abs(np.linalg.eigvals(M))))
    return rho, abs(1.0 - rho)


def certification_families(sizes: Sequence[int], models: Sequence[str] = ("oscillator", "auv-diving")) -> list[dict[str, Any]]:
    """The rigorous ``consensus`` check per graph family and N, beside the float baseline.

    Parameters
    ----------
    sizes : sequence of int
        The agent counts N (``complete:N`` only up to :data:`sim.graph.MAX_NAMED_EDGES` edges).
    models : sequence of str
        Named models; c = 0.8, but 2.0 for ``auv-diving`` on stars and paths.

    Returns
    -------
    list of dict
        One row per family, N and model: verdict, seconds, the spectrum method and the mode
        methods that decided; where N <= :data:`DENSE_FLOAT_AGENTS` the float baseline
        (seconds of numpy's eigenvalues of Lhat and of the modes, the float radius and
        margin |1 - rho|) and ``ratio_rigorous_over_float``.
    """
    rows = []
    for family in FAMILIES:
        for n in sizes:
            graph = _graph_name(family, n)
            if graph is None:
                continue
            eig_s, eig = None, None
            for model in models:
                case = _consensus_case(graph, model, _family_c(family, model))
                t, verdict = _best_of(1, lambda: consensus_verdict(case.design))
                row = {"family": family, "graph": graph, "agents": n, "model": model, "c": case.design.c,
                       "status": verdict.status.value, "seconds": t,
                       "spectrum_method": verdict.evidence["spectrum_method"], "method": deciding_method(verdict),
                       "float_s": None, "float_rho": None, "float_margin": None, "ratio_rigorous_over_float": None,
                       "agrees_with_float": None}
                if n <= DENSE_FLOAT_AGENTS:
                    if eig is None:
                        eig_s, eig = _best_of(1, lambda: np.linalg.eigvals(case.graph.normalized_laplacian(sparse=False)))
                    modes_s, (rho, margin) = _best_of(1, lambda: float_spectral_margin(case, eig))
                    row.update(float_s=eig_s + modes_s, float_rho=rho, float_margin=margin,
                               ratio_rigorous_over_float=t / (eig_s + modes_s),
                               agrees_with_float={"proved": rho < 1, "refuted": rho > 1}.get(row["status"], True))
                # decided, as issue 11 requires wherever the float margin is at least 1e-6 (or unknown)
                row["decided"] = row["status"] != "inconclusive"
                row["decided_as_required"] = row["decided"] or (row["float_margin"] is not None and row["float_margin"] < 1e-6)
                rows.append(row)
    return rows


def certify_all(graph: str) -> dict[str, Any]:
    """``certify`` with every check (a compensator, theta = 0.5) on the oscillators on ``graph``.

    Returns
    -------
    dict
        Total seconds, the target, each check's status, and the float baseline (numpy
        eigenvalues of Lhat and the float margin) with ``ratio_certify_over_float``.
    """
    case = _consensus_case(graph, "oscillator", 0.8, compensator={"theta": 0.5})
    t, verdicts = _best_of(1, lambda: certify(case, _design_checks()))
    t_float, (rho, margin) = _best_of(1, lambda: float_spectral_margin(
        case, np.linalg.eigvals(case.graph.normalized_laplacian(sparse=False))))
    return {"graph": graph, "agents": case.graph.n, "seconds": t, "target_s": TARGETS["certify_all_s"],
            "checks": [{"id": v.id, "status": v.status.value} for v in verdicts],
            "float_s": t_float, "float_rho": rho, "float_margin": margin, "ratio_certify_over_float": t / t_float}


def certification_vs_monolithic(sizes: Sequence[int]) -> list[dict[str, Any]]:
    """Mode decomposition (``consensus`` check) against one rigorous Schur certificate of the
    whole disagreement dynamics ``I kron A - c Ltilde kron BK`` ((N - 1) n states)."""
    rows = []
    for n_agents in sizes:
        case = _consensus_case(f"random:{n_agents}:2", "oscillator", 0.8)
        t_modes, verdict = _best_of(1, lambda: consensus_verdict(case.design))
        lhat = case.graph.normalized_laplacian(sparse=False)
        ltilde = lhat[1:, 1:] - lhat[0:1, 1:]
        d = case.design
        mono = np.kron(np.eye(n_agents - 1), d.model.A) - d.c * np.kron(ltilde, d.BK)
        t_mono, cert = _best_of(1, lambda: schur_certificate(mono))
        rows.append({"agents": n_agents, "modes_s": t_modes, "monolithic_s": t_mono, "ratio_monolithic_over_modes": t_mono / t_modes,
                     "modes_status": verdict.status.value, "monolithic_certified": bool(cert.certified)})
    return rows


def certificate_writing(sizes: Sequence[int], repeats: int = 3) -> list[dict[str, Any]]:
    """The ``consensus`` check's decision against writing its certificate (format 1, whole up to
    :data:`verify.certificates.MAX_WHOLE_STATES` states) and against re-checking it with the separate
    checker (:func:`checker.check`, the issue's target: re-checking costs at most the decision):
    oscillators on ``random:N:2``, c = 0.8, the three interleaved (:func:`interleaved`). The
    certificate is built from the engine's exact values (the exact characteristic polynomial and
    Schur-Cohn reflections), not from the decision."""
    rows = []
    for n_agents in sizes:
        # c as a file writes it (a decimal): the certificate's case then says what the engine read
        case = _consensus_case(f"random:{n_agents}:2", "oscillator", Decimal("0.8"))

        def write() -> dict[str, Any]:
            doc = document(consensus_witness(case), "consensus", verdict.status, case.spec, f"random:{n_agents}:2")
            to_bytes(doc)
            return doc

        verdict = consensus_verdict(case.design)
        written = write()
        best, out = interleaved(repeats, {"decision": lambda: consensus_verdict(case.design), "certificate": write,
                                          "recheck": lambda: checker.check(written)})
        doc = out["certificate"]
        assert out["recheck"].ok, out["recheck"].reason
        rows.append({"agents": n_agents, "states": (n_agents - 1) * case.model.n, "status": verdict.status.value,
                     "complete": bool(doc["steps"]) and not doc["rests_on_engine"], "decision_s": best["decision"],
                     "certificate_s": best["certificate"], "recheck_s": best["recheck"],
                     "ratio_certificate_over_decision": _ratio(best["certificate"], best["decision"]),
                     "ratio_recheck_over_decision": _ratio(best["recheck"], best["decision"])})
    return rows


#: The functions of :mod:`verify.certify` that :func:`certify_scale` times inside one ``certify``
#: call, and the check (or the shared spectrum) each one's seconds count for.
CERTIFY_PARTS = {"design_riccati": "dare", "dare_verdict": "dare", "laplacian_modes": "spectrum",
                 "check_modes": "consensus", "consensus_verdict_from": "consensus", "sync_region_verdict": "sync-region",
                 "compensator_verdict": "compensator", "hinf_verdict": "hinf"}
#: What :func:`certify_scale` counts the default paper's design checks (its hook, timed whole) as.
DESIGN_CHECKS_PART = "theorem-5-conditions"


def _design_checks() -> Any:
    """The default paper's design checks, which ``dmas-verify certify`` runs (:attr:`theorems.Paper.design_checks`)."""
    from theorems import DEFAULT_PAPER, get_paper

    return get_paper(DEFAULT_PAPER).design_checks
#: The graph families of :func:`certify_scale`.
SCALE_FAMILIES = ("cycle", "random", "path")
#: Largest N of :func:`certify_scale`'s rows with a leader (every size: ``sim.augmented_graph`` is sparse).
LEADER_SCALE_AGENTS = 100_000
#: The leader's gain for the oscillators (the AUV model carries the paper's K0).
OSCILLATOR_K0 = [[0.1, 0.2]]
#: Most states of the resilient loop for :func:`certify_scale`'s float baseline (numpy's eigenvalues of the dense
#: loop: about a minute at 3,000 states on the shared machine, so only the --quick rows have it).
FLOAT_LOOP_STATES = 1_200


def float_resilient_radius(case: Case) -> float:
    """The float spectral radius of the case's dense resilient loop
    ``[[I kron A - c L kron BK, -I kron B], [theta c L kron K, theta I]]`` (numpy), ``L`` the
    float ``Lhat`` of the followers (the pinned block, with a leader)."""
    d = case.design
    L = case_graph(case).normalized_laplacian(sparse=False)
    if case.leader is not None:
        L = L[1:, 1:]  # the followers' block (node 0 the leader): the pinned Laplacian
    N, A, B, K, theta = L.shape[0], d.model.A, d.model.B, d.K, d.compensator.theta
    M = np.block([[np.kron(np.eye(N), A) - d.c * np.kron(L, B @ K), -np.kron(np.eye(N), B)],
                  [theta * d.c * np.kron(L, K), theta * np.eye(N * B.shape[1])]])
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def timed_certify(case: Case) -> tuple[float, dict[str, float], list[Any]]:
    """One ``certify`` call with the default paper's design checks, with the seconds spent in each of
    :data:`CERTIFY_PARTS` and in the design checks (:data:`DESIGN_CHECKS_PART`).

    The functions are wrapped in the :mod:`verify.certify` namespace for this call only (and
    restored after), so the checks run exactly as ``certify`` runs them.

    Returns
    -------
    (float, dict, list)
        Total seconds, seconds per check (and ``spectrum``), the verdicts.
    """
    spent: Counter[str] = Counter()
    originals = {name: getattr(certify_module, name) for name in CERTIFY_PARTS}

    def timed(name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def run(*args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[CERTIFY_PARTS[name]] += time.perf_counter() - t0
        return run

    paper_checks = _design_checks()

    def design_checks(checked: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return paper_checks(checked)
        finally:
            spent[DESIGN_CHECKS_PART] += time.perf_counter() - t0

    try:
        for name, fn in originals.items():
            setattr(certify_module, name, timed(name, fn))
        t0 = time.perf_counter()
        verdicts = certify(case, design_checks)
        total = time.perf_counter() - t0
    finally:
        for name, fn in originals.items():
            setattr(certify_module, name, fn)
    return total, dict(spent), verdicts


def certify_scale(sizes: Sequence[int], models: Sequence[str] = ("oscillator", "auv-diving")) -> list[dict[str, Any]]:
    """``certify`` with a compensator (theta = 0.3, c = 1, Q = R = I) per family, N and model.

    Parameters
    ----------
    sizes : sequence of int
        The agent counts N of ``cycle:N``, ``random:N`` and ``path:N``.
    models : sequence of str
        Named models.

    Returns
    -------
    list of dict
        One row per graph, model and leader (none, and up to :data:`LEADER_SCALE_AGENTS`
        agents a leader that every agent listens to, ``sign = -1``): the total seconds,
        each check's seconds and status, the seconds of the spectrum enclosure
        (``laplacian_modes``, which ``consensus``, ``sync-region``, ``compensator`` and
        ``theorem-5-conditions`` share), and ``ratio_certify_over_spectrum``: the whole call
        over that floor; up to :data:`FLOAT_LOOP_STATES` loop states the float baseline
        (:func:`float_resilient_radius`: its seconds, the radius, ``ratio_certify_over_float``).
    """
    rows = []
    for family in SCALE_FAMILIES:
        for n in sizes:
            for model, leader in [(m, lead) for lead in (False, True) for m in models if not lead or n <= LEADER_SCALE_AGENTS]:
                extra: dict[str, Any] = {"compensator": {"theta": 0.3}}
                if leader:
                    extra["leader"] = {"sign": -1, "listeners": list(range(1, n + 1)),
                                       **({"K0": OSCILLATOR_K0} if model == "oscillator" else {})}
                case = _consensus_case(f"{family}:{n}", model, 1.0, **extra)
                total, spent, verdicts = timed_certify(case)
                spectrum_s = spent.get("spectrum")
                float_s, rho = (_best_of(1, lambda: float_resilient_radius(case))
                                if n * (case.model.n + case.model.m) <= FLOAT_LOOP_STATES else (None, None))
                rows.append({"graph": f"{family}:{n}", "agents": n, "model": model, "leader": leader, "seconds": total,
                             "spectrum_s": spectrum_s, "ratio_certify_over_spectrum": _ratio(total, spectrum_s),
                             "float_s": float_s, "float_loop_rho": rho, "ratio_certify_over_float": _ratio(total, float_s),
                             "checks": [{"id": v.id, "status": v.status.value, "seconds": spent.get(v.id),
                                         "too_large": v.summary.startswith("too large for this check")} for v in verdicts]})
    return rows


#: The design of :func:`certified_regions`: the paper's compensated oscillators.
REGION_DESIGN = ROOT / "theorems/papers/mustafa_modares/scenarios/oscillator-attack-3-compensated.toml"


def certified_regions(box_counts: Sequence[int], c_high: int = 10) -> dict[str, Any]:
    """``certify --region`` on :data:`REGION_DESIGN`: the exact c intervals (standard and resilient loops) and,
    for each of ``box_counts``, the (c, theta) boxes in ``[0, c_high] x [0, 1]`` decided within that many boxes.

    Returns
    -------
    dict
        ``c``: per loop the interval text, its pieces and seconds; ``boxes``: per count the boxes
        decided, the undecided, proved and refuted shares of the window, and seconds.
    """
    from sim import load_case

    case = load_case(REGION_DESIGN)
    window = (Fraction(0), Fraction(c_high))
    intervals = []
    for resilient in (False, True):
        t0 = time.perf_counter()
        region = c_region(case, *window, resilient=resilient, zero_mode=False)
        intervals.append({"check": region.check, "region": region.describe(), "pieces": len(region.pieces),
                          "seconds": time.perf_counter() - t0})
    boxes = []
    for count in box_counts:
        t0 = time.perf_counter()
        found = box_region(case, window, (Fraction(0), Fraction(1)), tolerance=Fraction(1, 10**6), zero_mode=False,
                           max_boxes=count)
        boxes.append({"max_boxes": count, "boxes": found.decided_boxes, "seconds": time.perf_counter() - t0,
                      **{f"{s.value}_share": float(found.share(s)) for s in (Status.INCONCLUSIVE, Status.PROVED,
                                                                           Status.REFUTED)}})
    return {"design": REGION_DESIGN.name, "c_window": [0, c_high], "c": intervals, "boxes": boxes}


# ---------------------------------------------------------------------------------------
# 3. simulation


ATTACK = {"agent": [1, 2], "channel": "actuator", "signal": "sin", "amplitude": 2.0, "start": 3}
THETA = 0.5


def simulation_case(n_agents: int, steps: int, protocol: str, model: str = "oscillator") -> Case:
    """The benchmark's attacked case: ``model`` on ``random:N:1``, c = 0.8, a sinusoidal actuator
    attack on agents 1 and 2 from k = 3; ``resilient`` adds the compensator (theta = 0.5) from k = 0.
    Only the first and last steps of ``x`` are recorded."""
    spec: dict[str, Any] = {"agents": {"model": model}, "graph": {"name": f"random:{n_agents}:1"},
                            "gain": {"Q": "identity", "R": "identity", "c": 0.8}, "attack": [ATTACK],
                            "run": {"steps": steps, "seed": 0, "record": ["x"], "record_every": steps}}
    if protocol == "resilient":
        spec["compensator"] = {"theta": THETA, "start": 0}
    return Case.from_dict(spec)


def _attack_rows(case: Case) -> tuple[np.ndarray, np.ndarray]:
    atk = case.attacks[0]
    return np.array(atk.agents), atk.signal.values(case.run.steps)


def _x0(case: Case) -> np.ndarray:
    return np.random.default_rng(case.run.seed).standard_normal((case.graph.n, case.model.n))


def plain_loop(case: Case, lhat: np.ndarray | sp.csr_matrix, protocol: str) -> np.ndarray:
    """What a user would write: ``X <- X A^T - c (Lhat X)(BK)^T + F B^T`` in numpy, the attack
    added on its rows only; resilient: the predictor and the compensator beside it. Returns
    the last state."""
    d = case.design
    A, B, K, c = d.model.A, d.model.B, d.K, d.c
    AT, BT, cBKT, cKT = A.T.copy(), B.T.copy(), (c * d.BK).T.copy(), (c * K).T.copy()
    rows, values = _attack_rows(case)
    injected = values @ BT  # (steps + 1) x n
    X = _x0(case)
    if protocol == "standard":
        for k in range(case.run.steps):
            X = X @ AT - (lhat @ X) @ cBKT
            X[rows] += injected[k]
        return X
    Xh, D = X.copy(), np.zeros((X.shape[0], B.shape[1]))
    for k in range(case.run.steps):
        LX, LXh = lhat @ X, lhat @ Xh
        U = -(LX @ cKT) - D
        U[rows] += values[k]
        D = THETA * ((LX - LXh) @ cKT + D)
        X = X @ AT + U @ BT
        Xh = Xh @ AT - LXh @ cBKT
    return X


def laplacian_floor(case: Case, lhat: sp.csr_matrix, products: int) -> None:
    """The floor: ``products`` sparse products ``Lhat X`` per step and nothing else."""
    X = _x0(case)
    for _ in range(case.run.steps):
        for _ in range(products):
            lhat @ X


def forced_response_run(case: Case, protocol: str) -> np.ndarray:
    """``control.forced_response`` on the Kronecker state space of the case; the last ``x``.

    Standard: ``x+ = (I kron A - c Lhat kron BK) x + (I kron B) f``; resilient: the state
    ``(x, xhat, d)`` of the protocol with the compensator. The output is one component (the
    states come back with ``return_x``), so the baseline is not charged for a large ``C``.
    """
    d = case.design
    N, n, m, steps = case.graph.n, d.model.n, d.model.m, case.run.steps
    L = case.graph.normalized_laplacian(sparse=True)
    I = sp.identity(N, format="csr")
    Ac = sp.kron(I, d.model.A) - d.c * sp.kron(L, d.BK)
    IB = sp.kron(I, d.model.B)
    cLK = d.c * sp.kron(L, d.K)
    rows, values = _attack_rows(case)
    f = np.zeros((N, m, steps + 1))
    f[rows] = values.T[None]
    x0 = _x0(case).ravel()
    if protocol == "standard":
        Abig, Bbig, s0 = Ac, IB, x0
    else:
        Z = sp.csr_matrix((N * n, N * n))
        Abig = sp.bmat([[Ac, None, -IB], [Z, Ac, None], [THETA * cLK, -THETA * cLK, THETA * sp.identity(N * m)]])
        Bbig = sp.vstack([IB, sp.csr_matrix((N * n, N * m)), sp.csr_matrix((N * m, N * m))])
        s0 = np.concatenate([x0, x0, np.zeros(N * m)])
    states = Abig.shape[0]
    C = np.zeros((1, states))
    C[0, 0] = 1.0
    system = control.ss(Abig.toarray(), Bbig.toarray(), C, np.zeros((1, N * m)), dt=1)
    res = control.forced_response(system, T=np.arange(steps + 1), U=f.reshape(N * m, steps + 1), X0=s0, return_x=True)
    return np.asarray(res.states)[: N * n, -1].reshape(N, n)


def _rel_difference(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def simulation_vs_plain(sizes: Sequence[int], steps: dict[int, int] | int, repeats: int,
                        protocols: Sequence[str] = ("standard", "resilient")) -> list[dict[str, Any]]:
    """``simulate`` against the plain loops, the Laplacian floor and ``control.forced_response``.

    Parameters
    ----------
    sizes : sequence of int
        Agent counts N (``random:N:1``, oscillators, c = 0.8, attacked).
    steps : int or dict
        Steps T, or T per N.
    repeats : int
        Interleaved rounds; the best time of each is kept (``forced_response`` runs once from 300 agents).
    protocols : sequence of str
        ``standard`` (one Lhat product per step in the floor) and ``resilient`` (two).

    Returns
    -------
    list of dict
        Per protocol and N: seconds of ``simulate``, the plain sparse loop, the plain dense loop
        (N <= :data:`DENSE_LOOP_AGENTS`), the floor and ``forced_response`` (N up to
        :data:`FORCED_RESPONSE_AGENTS`, when python-control is installed), the ratios
        ``ratio_simulate_over_*``, and the max relative difference of the last states.
    """
    rows = []
    for protocol in protocols:
        for n_agents in sizes:
            T = steps[n_agents] if isinstance(steps, dict) else steps
            case = simulation_case(n_agents, T, protocol)
            sparse_l = case.graph.normalized_laplacian(sparse=True)
            subjects: dict[str, Callable[[], Any]] = {
                "simulate": lambda: simulate(case).x[-1],
                "plain_sparse": lambda: plain_loop(case, sparse_l, protocol),
                "floor": lambda: laplacian_floor(case, sparse_l, 1 if protocol == "standard" else 2),
            }
            if n_agents <= DENSE_LOOP_AGENTS:
                dense_l = case.graph.normalized_laplacian(sparse=False)
                subjects["plain_dense"] = lambda: plain_loop(case, dense_l, protocol)
            best, out = interleaved(repeats, subjects)
            row = {"protocol": protocol, "agents": n_agents, "steps": T, "simulate_s": best["simulate"],
                   "plain_sparse_s": best["plain_sparse"], "plain_dense_s": best.get("plain_dense"),
                   "floor_s": best["floor"], "forced_response_s": None}
            diffs = [_rel_difference(out["simulate"], out["plain_sparse"])]
            if "plain_dense" in out:
                diffs.append(_rel_difference(out["simulate"], out["plain_dense"]))
            if control is not None and n_agents <= FORCED_RESPONSE_AGENTS[protocol]:
                t_fr, x_fr = _best_of(1 if n_agents >= 300 else min(repeats, 3), lambda: forced_response_run(case, protocol))
                row["forced_response_s"] = t_fr
                row["max_rel_difference_forced_response"] = _rel_difference(out["simulate"], x_fr)
            row.update(
                max_rel_difference=max(diffs),
                ratio_simulate_over_plain_sparse=row["simulate_s"] / row["plain_sparse_s"],
                ratio_simulate_over_plain_dense=_ratio(row["simulate_s"], row["plain_dense_s"]),
                ratio_simulate_over_floor=row["simulate_s"] / row["floor_s"],
                ratio_forced_response_over_simulate=_ratio(row["forced_response_s"], row["simulate_s"]),
            )
            rows.append(row)
    return rows


def resilient_scale(n_agents: int, steps: int, repeats: int) -> dict[str, Any]:
    """The resilient protocol under attack on ``n_agents`` x ``steps``: ``simulate`` against the
    floor of two sparse Lhat products per step and the plain sparse loop, then one more run of
    ``simulate`` under :mod:`tracemalloc` for its peak memory."""
    case = simulation_case(n_agents, steps, "resilient")
    lhat = case.graph.normalized_laplacian(sparse=True)
    start = time.perf_counter()
    simulate(case)  # the first call of the process: numba imported, the compiled step loaded (or compiled)
    first = time.perf_counter() - start
    best, out = interleaved(repeats, {"simulate": lambda: simulate(case).x[-1],
                                      "floor": lambda: laplacian_floor(case, lhat, 2),
                                      "plain_sparse": lambda: plain_loop(case, lhat, "resilient")})
    tracemalloc.start()
    simulate(case)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return {"agents": n_agents, "steps": steps, "simulate_s": best["simulate"], "first_call_s": first, "floor_s": best["floor"],
            "compiled": runs_compiled(n_agents, steps),
            "plain_sparse_s": best["plain_sparse"], "ratio_simulate_over_floor": best["simulate"] / best["floor"],
            "ratio_simulate_over_plain_sparse": best["simulate"] / best["plain_sparse"],
            "target_over_floor": TARGETS["resilient_100k_over_floor"],
            "agent_steps_per_second": n_agents * steps / best["simulate"], "peak_memory_MiB": peak / 2**20,
            "peak_memory_in_states": peak / (n_agents * case.model.n * 8),
            "max_rel_difference": _rel_difference(out["simulate"], out["plain_sparse"]),
            "finite": bool(np.all(np.isfinite(out["simulate"])))}


def _kronecker_run(case: Case) -> np.ndarray:
    d = case.design
    N, n, m = case.graph.n, d.model.n, d.model.m
    Lhat = case.graph.normalized_laplacian(sparse=False)
    Ac = np.kron(np.eye(N), d.model.A) - d.c * np.kron(Lhat, d.BK)
    IB = np.kron(np.eye(N), d.model.B)
    steps = case.run.steps
    f = np.zeros((steps + 1, N, m))
    atk = case.attacks[0]
    f[:, list(atk.agents), :] = atk.signal.values(steps)[:, None, :]
    system = (Ac, IB, np.eye(N * n), np.zeros((N * n, N * m)), 1)
    _, y, _ = scipy.signal.dlsim(system, f.reshape(steps + 1, N * m), x0=_x0(case).ravel())
    return y.reshape(steps + 1, N, n)


def simulation_vs_dlsim(sizes: Sequence[int], steps: int, repeats: int) -> list[dict[str, Any]]:
    """The structured step against ``scipy.signal.dlsim`` on ``A_c = I kron A - c Lhat kron BK``
    (the AUV model, n = 4, m = 2, every step recorded), with the max relative difference."""
    rows = []
    for n_agents in sizes:
        case = _dlsim_case(n_agents, steps)
        best, out = interleaved(repeats, {"simulate": lambda: simulate(case).x, "dlsim": lambda: _kronecker_run(case)})
        rows.append({"agents": n_agents, "steps": steps, "simulate_s": best["simulate"], "dlsim_s": best["dlsim"],
                     "ratio_dlsim_over_simulate": best["dlsim"] / best["simulate"],
                     "max_rel_difference": _rel_difference(out["simulate"], out["dlsim"])})
    return rows


def _dlsim_case(n_agents: int, steps: int) -> Case:
    return Case.from_dict({"agents": {"model": "auv-diving"}, "graph": {"name": f"random:{n_agents}:1"},
                           "gain": {"Q": "identity", "R": "identity", "c": 0.8}, "attack": [ATTACK],
                           "run": {"steps": steps, "seed": 0, "record": ["x"]}})


# ---------------------------------------------------------------------------------------
# 4. campaigns and sweeps on Dask


#: One campaign in a fresh process (single-threaded BLAS, as in a Dask worker): its seconds and verdict as JSON.
_SERIAL_CAMPAIGN = """
import json, sys, time
from theorems import DEFAULT_PAPER, get_claim, get_paper, run_claims
paper = get_paper(DEFAULT_PAPER)
claim = get_claim(sys.argv[1], paper)
t0 = time.perf_counter()
v = run_claims([claim], examples=int(sys.argv[2]), rng_seed=0, paper=paper)[0]
print(json.dumps({"seconds": time.perf_counter() - t0, "status": v.status.value, "summary": v.summary}))
"""


def _serial_campaign(claim_id: str, examples: int) -> dict[str, Any]:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    done = subprocess.run([sys.executable, "-c", _SERIAL_CAMPAIGN, claim_id, str(examples)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=3600)
    if done.returncode != 0:
        raise RuntimeError(f"the serial campaign failed: {done.stderr.strip()[-500:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def _dask_campaign(claim_id: str, examples: int, workers: int) -> dict[str, Any]:
    from reports.workers import executor
    from theorems import DEFAULT_PAPER, get_claim, get_paper, run_claims

    paper = get_paper(DEFAULT_PAPER)
    t0 = time.perf_counter()
    with executor(workers) as pool:
        t1 = time.perf_counter()
        v = run_claims([get_claim(claim_id, paper)], examples=examples, rng_seed=0, paper=paper, pool=pool)[0]
        t2 = time.perf_counter()
    return {"start_s": t1 - t0, "run_s": t2 - t1, "close_s": time.perf_counter() - t2, "status": v.status.value,
            "summary": v.summary}


def campaign_speedup(candidates: Sequence[str], examples: int, probe_examples: int, workers: int = 2,
                     rounds: int = 2) -> dict[str, Any]:
    """A campaign of ``examples`` examples on a Dask LocalCluster of ``workers`` against one process.

    Each candidate claim is first run here with ``probe_examples`` examples (one shard); the
    one with the longest search is taken. Then, in ``rounds`` interleaved rounds,
    ``theorems.run_claims([claim], examples, rng_seed=0)`` in a fresh process (caches cold,
    imports not timed) and with ``pool=reports.workers.executor(workers)``, a fresh cluster
    each round (its workers' first imports are in the run's time); the best of each is kept.

    Returns
    -------
    dict
        The probe times, the claim taken, the serial seconds, the cluster's start, run and
        close seconds, ``ratio_speedup`` (serial over the run alone),
        ``ratio_speedup_with_start`` (serial over start and run), and whether the verdicts agree.
    """
    from theorems import DEFAULT_PAPER, get_claim, get_paper, run_claims

    paper = get_paper(DEFAULT_PAPER)
    probes = []
    for cid in candidates:
        t, v = _best_of(1, lambda: run_claims([get_claim(cid, paper)], examples=probe_examples, rng_seed=0, paper=paper))
        probes.append({"claim": cid, "examples": probe_examples, "seconds": t, "status": v[0].status.value})
    chosen = max(probes, key=lambda p: p["seconds"])["claim"]
    serial, dask = [], []
    for r in range(rounds):
        for run in ("serial", "dask") if r % 2 == 0 else ("dask", "serial"):
            if run == "serial":
                serial.append(_serial_campaign(chosen, examples))
            else:
                dask.append(_dask_campaign(chosen, examples, workers))
    best_serial = min(serial, key=lambda x: x["seconds"])
    best_dask = min(dask, key=lambda x: x["run_s"])
    verdicts = {(x["status"], x["summary"]) for x in serial + dask}
    return {"probes": probes, "claim": chosen, "examples": examples, "workers": workers, "rounds": rounds,
            "target_speedup": TARGETS["campaign_speedup"], "serial_s": best_serial["seconds"], "status": best_serial["status"],
            "dask_start_s": best_dask["start_s"], "dask_run_s": best_dask["run_s"], "dask_close_s": best_dask["close_s"],
            "ratio_speedup": best_serial["seconds"] / best_dask["run_s"],
            "ratio_speedup_with_start": best_serial["seconds"] / min(x["start_s"] + x["run_s"] for x in dask),
            "same_verdict": len(verdicts) == 1}


def sweep_throughput(sweep_file: Path, workers: Sequence[int]) -> dict[str, Any]:
    """Points per second of ``dmas-verify sweep SWEEP --workers W --json --quiet`` (a subprocess).

    Returns
    -------
    dict
        ``rows`` (per worker count: points, the command's own seconds and points per second,
        the wall seconds of the process) and ``ratio_speedup`` (2 workers over 1, by the
        command's points per second), or a ``note`` when the file or the command is missing.
    """
    if not sweep_file.is_file():
        return {"file": str(sweep_file.relative_to(ROOT)), "rows": [], "note": f"{sweep_file.name} not found: not measured"}
    rows = []
    for w in workers:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            done = subprocess.run([*_dmas_verify(), "sweep", str(sweep_file), "--workers", str(w), "--json", "--quiet",
                                   "--out", str(Path(tmp) / "sweep")], cwd=ROOT, capture_output=True, text=True, timeout=3600)
            wall = time.perf_counter() - t0
        if done.returncode != 0:
            return {"file": str(sweep_file.relative_to(ROOT)), "rows": rows,
                    "note": f"dmas-verify sweep failed (exit {done.returncode}): {done.stderr.strip()[-200:]}"}
        doc = json.loads(done.stdout)
        rows.append({"workers": w, "points": doc["points"], "seconds": doc["seconds"],
                     "points_per_second": doc["points_per_second"], "wall_s": wall,
                     "wall_points_per_second": doc["points"] / wall})
    by = {r["workers"]: r["points_per_second"] for r in rows}
    return {"file": str(sweep_file.relative_to(ROOT)), "rows": rows, "note": None,
            "ratio_speedup": by[2] / by[1] if 1 in by and 2 in by else None}


# ---------------------------------------------------------------------------------------
# plot and Markdown


def plot_scaling(results: dict[str, Any], path: Path) -> None:
    """Log-log time against N: the simulator and its baselines (seconds per 1,000 steps, left),
    the rigorous ``consensus`` check per family and the float eigenvalues (right)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.4))
    sim_rows = results.get("simulation", {}).get("vs_plain", [])
    styles = {"simulate_s": ("simulate", "o-"), "plain_sparse_s": ("plain sparse loop", "s--"),
              "plain_dense_s": ("plain dense loop", "^:"), "floor_s": ("Lhat products only", "v-."),
              "forced_response_s": ("control.forced_response", "x-")}
    colours = {"standard": "C0", "resilient": "C3"}
    for protocol in ("standard", "resilient"):
        rows = [r for r in sim_rows if r["protocol"] == protocol]
        scale = results.get("simulation", {}).get("scale") if protocol == "resilient" else None
        for key, (label, style) in styles.items():
            pts = [(r["agents"], 1000 * r[key] / r["steps"]) for r in rows if r.get(key)]
            if scale and key in scale:
                pts.append((scale["agents"], 1000 * scale[key] / scale["steps"]))
            if pts:
                x, y = zip(*pts)
                left.loglog(x, y, style, color=colours[protocol], label=f"{protocol}: {label}", ms=4, lw=1)
    left.set_xlabel("agents N")
    left.set_ylabel("seconds per 1,000 steps")
    left.set_title("Simulation (oscillators, random:N:1, attacked)")
    if sim_rows:
        left.legend(fontsize=6, loc="best")
    cert_rows = [r for r in results.get("certification", {}).get("families", []) if r["model"] == "oscillator"]
    for i, family in enumerate(FAMILIES):
        rows = [r for r in cert_rows if r["family"] == family]
        if rows:
            right.loglog([r["agents"] for r in rows], [r["seconds"] for r in rows], "o-", color=f"C{i}", label=f"{family}: consensus (rigorous)", ms=4)
            fl = [r for r in rows if r["float_s"]]
            if fl:
                right.loglog([r["agents"] for r in fl], [r["float_s"] for r in fl], "x:", color=f"C{i}", label=f"{family}: numpy eigenvalues", ms=4)
    right.set_xlabel("agents N")
    right.set_ylabel("seconds")
    right.set_title("Certification (oscillators, c = 0.8)")
    if cert_rows:
        right.legend(fontsize=6, loc="best")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _render_report(r: dict[str, Any]) -> list[str]:
    split = r["split"]
    lines = ["## Report: time split by claim", "",
             f"Each claim of the default paper with `theorems.run_claim(claim, examples={split['examples']}, rng_seed=0)`, "
             f"one after the other in this process before any other section (so a claim may find caches that earlier "
             f"claims warmed, as in the report on one worker); total "
             f"{split['total_s']:.1f} s, {100 * split['top3_share']:.0f}% of it in the three slowest.", ""]
    lines += table([("claim", "<"), ("seconds", ">"), ("share", ">"), ("status", "<")],
                   [(f"`{c['claim']}`", f"{c['seconds']:.2f}", f"{100 * c['share']:.1f}%", c["status"]) for c in split["claims"]])
    lines += [""]
    if r["wall"]:
        lines += ["Wall time of `dmas-verify report --out TMP --quiet --workers W` (default settings, a subprocess, "
                  "the worker counts interleaved, the best of the runs; "
                  f"target <= {TARGETS['report_wall_2_workers_s']:.0f} s with 2 workers):", ""]
        w1 = next((w["seconds"] for w in r["wall"] if w["workers"] == 1), None)
        lines += table([("workers", ">"), ("wall (s)", ">"), ("every run (s)", ">"), ("ratio to 1 worker", ">"),
                        ("exit status", ">"), ("target (s)", ">")],
                       [(w["workers"], f"{w['seconds']:.1f}", ", ".join(f"{t:.1f}" for t in w.get("runs_s", [w["seconds"]])),
                         _fmt(_ratio(w["seconds"], w1), ".2f"), w["exit_status"], _fmt(w["target_s"], ".0f"))
                        for w in r["wall"]])
    else:
        lines += [f"The full report was not run ({r['wall_note']})."]
    return lines + [""]


def _render_certification(r: dict[str, Any]) -> list[str]:
    lines = ["## Certification per graph family and N", "",
             "The `consensus` check (`verify.consensus.consensus_verdict`) on DARE designs (Q = R = I): oscillators (n = 2) "
             "at c = 0.8, the AUV (n = 4) at c = 0.8 on cycles, random and complete graphs and c = 2.0 on stars and paths. "
             "`method` is what decided the modes (refuted: the refuted modes; proved: all of them), after the spectrum's "
             f"enclosure method. The float baseline, where N <= {DENSE_FLOAT_AGENTS:,}: `numpy.linalg.eigvals` of the dense Lhat "
             "and the spectral radius rho of `A - c lambda BK` over its nonzero eigenvalues, with the float margin |1 - rho|. "
             "`decided`: proved or refuted, as required wherever that margin is at least 1e-6 (or not computed); "
             "a float margin below 1e-6 excuses an inconclusive verdict.", ""]
    lines += table(
        [("graph", "<"), ("model", "<"), ("c", ">"), ("verdict", "<"), ("decided", "<"), ("seconds", ">"), ("float (s)", ">"),
         ("rigorous / float", ">"), ("float rho", ">"), ("margin", ">"), ("spectrum method", "<"), ("method", "<")],
        [(f"`{x['graph']}`", x["model"], f"{x['c']:g}", x["status"], _fmt(x["decided_as_required"]), f"{x['seconds']:.3f}",
          _fmt(x["float_s"], ".3f"),
          _fmt(x["ratio_rigorous_over_float"], ".3g"), _fmt(x["float_rho"], ".6f"), _fmt(x["float_margin"], ".1e"),
          x["spectrum_method"], x["method"]) for x in r["families"]])
    a = r["certify_all"]
    lines += ["", f"`certify` with every check (a compensator, theta = 0.5) on `{a['graph']}`, oscillators, c = 0.8: "
              f"**{a['seconds']:.2f} s** (target <= {a['target_s']:.0f} s); the float baseline (numpy eigenvalues of Lhat "
              f"and of the modes) {a['float_s']:.2f} s, margin {a['float_margin']:.1e}; ratio certify / float "
              f"{a['ratio_certify_over_float']:.3g}.", ""]
    lines += table([("check", "<"), ("status", "<")], [(f"`{c['id']}`", c["status"]) for c in a["checks"]])
    lines += ["", "Mode decomposition against one monolithic certificate: oscillators on `random:N:2`, c = 0.8, the "
              "`consensus` check against the kernel's `schur_certificate` of `I kron A - c Ltilde kron BK`.", ""]
    lines += table([("agents", ">"), ("modes (s)", ">"), ("monolithic (s)", ">"), ("monolithic / modes", ">"),
                    ("modes verdict", "<"), ("monolithic certified", "<")],
                   [(x["agents"], f"{x['modes_s']:.3f}", f"{x['monolithic_s']:.3f}", f"{x['ratio_monolithic_over_modes']:.1f}x",
                     x["modes_status"], _fmt(x["monolithic_certified"])) for x in r["vs_monolithic"]])
    if "certificates" in r:
        lines += ["", "Certificate writing (docs/certificates.md) against the decision: the same `consensus` check, "
                  "oscillators on `random:N:2`, c = 0.8; the certificate's exact characteristic polynomial of the whole "
                  "disagreement dynamics and its Schur-Cohn reflections, written to bytes; then re-checked by the "
                  "separate checker (`checker.check`; target: re-checking costs at most the decision).", ""]
        lines += table([("agents", ">"), ("states", ">"), ("verdict", "<"), ("complete", "<"), ("decision (s)", ">"),
                        ("certificate (s)", ">"), ("recheck (s)", ">"), ("certificate / decision", ">"),
                        ("recheck / decision", ">")],
                       [(x["agents"], x["states"], x["status"], _fmt(x["complete"]), f"{x['decision_s']:.3f}",
                         f"{x['certificate_s']:.3f}", f"{x['recheck_s']:.3f}",
                         _fmt(x["ratio_certificate_over_decision"], ".3g"), _fmt(x["ratio_recheck_over_decision"], ".3g"))
                        for x in r["certificates"]])
    if "scale" in r:
        ids = [c["id"] for c in r["scale"][0]["checks"]] if r["scale"] else []
        lines += ["", "`certify` at scale: a compensator (theta = 0.3), c = 1, Q = R = I, without a leader and (up to "
                  f"N = {LEADER_SCALE_AGENTS:,}) with one; each check's seconds inside "
                  "the one call (status, seconds), the spectrum enclosure (`laplacian_modes`, shared by consensus, "
                  "sync-region, compensator and theorem-5-conditions) apart, and the whole call over it; up to "
                  f"{FLOAT_LOOP_STATES:,} loop states the float baseline: numpy's eigenvalues of the dense resilient loop.", ""]
        lines += table([("graph", "<"), ("model", "<"), ("leader", "<"), ("certify (s)", ">"), ("spectrum (s)", ">"),
                        ("certify / spectrum", ">"), ("float loop (s)", ">"), ("certify / float loop", ">"),
                        ("float loop rho", ">")] + [(i, "<") for i in ids],
                       [(f"`{x['graph']}`", x["model"], "every agent listens" if x["leader"] else "none",
                         f"{x['seconds']:.2f}", _fmt(x["spectrum_s"], ".2f"),
                         _fmt(x["ratio_certify_over_spectrum"], ".2f"), _fmt(x["float_s"], ".2f"),
                         _fmt(x["ratio_certify_over_float"], ".3g"), _fmt(x["float_loop_rho"], ".6f"))
                        + tuple(f"{c['status']} ({_fmt(c['seconds'], '.2f')})" if c["seconds"] is not None else c["status"]
                                for c in x["checks"]) for x in r["scale"]])
    if "regions" in r:
        g = r["regions"]
        lines += ["", f"Certified regions (`certify --region`) on `{g['design']}`: the exact intervals of c in "
                  f"[{g['c_window'][0]}, {g['c_window'][1]}] (endpoints isolated algebraic numbers), then the (c, theta) "
                  "boxes of [0, 10] x [0, 1] decided within a budget of boxes: the undecided share of the window "
                  "against the boxes.", ""]
        lines += table([("loop", "<"), ("region", "<"), ("pieces", ">"), ("seconds", ">")],
                       [(x["check"], x["region"], x["pieces"], f"{x['seconds']:.2f}") for x in g["c"]])
        lines += [""]
        lines += table([("boxes", ">"), ("undecided", ">"), ("proved", ">"), ("refuted", ">"), ("seconds", ">")],
                       [(x["boxes"], f"{100 * x['inconclusive_share']:.2f} %", f"{100 * x['proved_share']:.1f} %",
                         f"{100 * x['refuted_share']:.1f} %", f"{x['seconds']:.2f}") for x in g["boxes"]])
    return lines + [""]


def _render_simulation(r: dict[str, Any]) -> list[str]:
    lines = ["## Simulation against plain loops", "",
             "Oscillators (n = 2, m = 1) on `random:N:1`, c = 0.8, a sinusoidal actuator attack on agents 1 and 2; resilient: "
             f"the compensator with theta = {THETA} from k = 0. `simulate` against (a) a plain sparse numpy loop "
             "`X <- X A^T - c (Lhat X)(BK)^T`, the attack added on its rows, (b) the same with a dense Lhat "
             f"(N <= {DENSE_LOOP_AGENTS}), (c) the floor: one (standard) or two (resilient) sparse `Lhat @ X` per step and "
             "nothing else, (d) `control.forced_response` on the Kronecker state space (standard up to "
             f"{FORCED_RESPONSE_AGENTS['standard']:,} agents, resilient up to {FORCED_RESPONSE_AGENTS['resilient']:,}: it is "
             "dense). Targets: simulate / plain sparse <= 1.2 from N = 100 up, simulate / plain dense <= 1 below. "
             "`difference`: the max relative difference of the last states (simulate against the plain loops; "
             "forced_response apart).", ""]
    lines += table(
        [("protocol", "<"), ("N", ">"), ("T", ">"), ("simulate (s)", ">"), ("plain sparse (s)", ">"), ("plain dense (s)", ">"),
         ("floor (s)", ">"), ("forced_response (s)", ">"), ("simulate / plain sparse", ">"), ("simulate / plain dense", ">"),
         ("simulate / floor", ">"), ("forced_response / simulate", ">"), ("difference", ">"), ("difference, forced_response", ">")],
        [(x["protocol"], x["agents"], x["steps"], f"{x['simulate_s']:.4f}", f"{x['plain_sparse_s']:.4f}", _fmt(x["plain_dense_s"], ".4f"),
          f"{x['floor_s']:.4f}", _fmt(x["forced_response_s"], ".3f"), f"{x['ratio_simulate_over_plain_sparse']:.2f}",
          _fmt(x["ratio_simulate_over_plain_dense"], ".2f"), f"{x['ratio_simulate_over_floor']:.2f}",
          _fmt(x["ratio_forced_response_over_simulate"], ".3g"), f"{x['max_rel_difference']:.1e}",
          _fmt(x.get("max_rel_difference_forced_response"), ".1e")) for x in r["vs_plain"]])
    s = r["scale"]
    lines += ["", f"### Resilient protocol at scale: {s['agents']:,} agents x {s['steps']:,} steps, attacked", "",
              ("`simulate` runs this size compiled (`sim/compiled.py`, from 2^25 agent-steps on). " if s["compiled"] else "")
              + f"Its first call in the process took {s['first_call_s']:.2f} s (numba imported and the machine code loaded, "
              "or compiled on a machine's first run); the table gives the best of the interleaved runs.", ""]
    lines += table([("simulate (s)", ">"), ("floor: two Lhat products a step (s)", ">"), ("plain sparse (s)", ">"),
                    ("simulate / floor", ">"), ("target", ">"), ("simulate / plain sparse", ">"), ("agent-steps/s", ">"),
                    ("peak memory (MiB)", ">"), ("peak / one state", ">"), ("difference", ">")],
                   [(f"{s['simulate_s']:.2f}", f"{s['floor_s']:.2f}", f"{s['plain_sparse_s']:.2f}", f"{s['ratio_simulate_over_floor']:.2f}",
                     f"<= {s['target_over_floor']}", f"{s['ratio_simulate_over_plain_sparse']:.2f}", f"{s['agent_steps_per_second']:.3g}",
                     f"{s['peak_memory_MiB']:.0f}", f"{s['peak_memory_in_states']:.1f}", f"{s['max_rel_difference']:.1e}")])
    lines += ["", "The structured step against `scipy.signal.dlsim` on `A_c = I kron A - c Lhat kron BK` (the AUV, n = 4, "
              "m = 2, every step recorded):", ""]
    lines += table([("agents", ">"), ("steps", ">"), ("simulate (s)", ">"), ("dlsim (s)", ">"), ("dlsim / simulate", ">"),
                    ("difference", ">")],
                   [(x["agents"], x["steps"], f"{x['simulate_s']:.4f}", f"{x['dlsim_s']:.4f}", f"{x['ratio_dlsim_over_simulate']:.1f}x",
                     f"{x['max_rel_difference']:.1e}") for x in r["vs_dlsim"]])
    return lines + [""]


def _render_campaign(r: dict[str, Any]) -> list[str]:
    c = r["campaign"]
    lines = ["## Campaigns and sweeps on Dask", "",
             f"Candidates, each run here at {c['probes'][0]['examples']} examples (one shard); the longest search is taken:", ""]
    lines += table([("claim", "<"), ("examples", ">"), ("seconds", ">"), ("status", "<")],
                   [(f"`{p['claim']}`", p["examples"], f"{p['seconds']:.2f}", p["status"]) for p in c["probes"]])
    lines += ["", f"`theorems.run_claims([{c['claim']}], examples={c['examples']:,}, rng_seed=0)` in a fresh process "
              "(single-threaded BLAS; its imports not timed, its caches cold) against "
              f"`reports.workers.executor({c['workers']})` (a fresh Dask LocalCluster of {c['workers']} single-threaded worker "
              f"processes), {c['rounds']} interleaved round(s), the best of each; target speed-up >= {c['target_speedup']}x. "
              "`cluster start`: until the cluster answers; `on 2 workers`: the campaign alone, the workers' first imports "
              f"included. Verdict: {c['status']}; the same in every run: {_fmt(c['same_verdict'])}.", ""]
    lines += table([("claim", "<"), ("examples", ">"), ("1 process (s)", ">"), ("cluster start (s)", ">"), ("on 2 workers (s)", ">"),
                    ("cluster close (s)", ">"), ("speed-up", ">"), ("speed-up with the start", ">")],
                   [(f"`{c['claim']}`", c["examples"], f"{c['serial_s']:.2f}", _fmt(c["dask_start_s"], ".2f"), _fmt(c["dask_run_s"], ".2f"),
                     _fmt(c["dask_close_s"], ".2f"), _fmt(c["ratio_speedup"], ".2f"), _fmt(c["ratio_speedup_with_start"], ".2f"))])
    s = r["sweep"]
    lines += ["", f"Sweep throughput: `dmas-verify sweep {s['file']} --workers W --json --quiet` (a subprocess; the command's "
              "own points per second, and by the process's wall time including start-up and output).", ""]
    if s["rows"]:
        lines += table([("workers", ">"), ("points", ">"), ("seconds", ">"), ("points/s", ">"), ("wall (s)", ">"), ("points/s by wall", ">")],
                       [(x["workers"], x["points"], f"{x['seconds']:.2f}", f"{x['points_per_second']:.2f}", f"{x['wall_s']:.2f}",
                         f"{x['wall_points_per_second']:.2f}") for x in s["rows"]])
        if s.get("ratio_speedup") is not None:
            lines += ["", f"Sweep speed-up, 2 workers over 1: {s['ratio_speedup']:.2f}x."]
    if s["note"]:
        lines += [f"Not measured: {s['note']}."]
    return lines + [""]


def targets(results: dict[str, Any]) -> list[dict[str, Any]]:
    """Each target of issues 11 and 12 beside what this run measured (``met`` None: not measured here)."""
    rows: list[dict[str, Any]] = []

    def add(what: str, value: float | None, limit: float, below: bool = True, unit: str = "") -> None:
        met = None if value is None else (value <= limit if below else value >= limit)
        rows.append({"target": f"{what} {'<=' if below else '>='} {limit:g}{unit}", "measured": value, "met": met})

    report = results.get("report", {})
    wall2 = [w["seconds"] for w in report.get("wall", []) if w["workers"] == 2]
    add("`dmas-verify report`, 2 workers, wall", wall2[0] if wall2 else None, TARGETS["report_wall_2_workers_s"], unit=" s")
    cert = results.get("certification", {})
    if cert:
        add(f"`certify`, every check, `{cert['certify_all']['graph']}`", cert["certify_all"]["seconds"], TARGETS["certify_all_s"], unit=" s")
        fam = cert["families"]
        rows.append({"target": "`consensus` decided wherever the float margin >= 1e-6 (rows)",
                     "measured": f"{sum(r['decided_as_required'] for r in fam)} of {len(fam)}",
                     "met": all(r["decided_as_required"] for r in fam)})
        big = [r["seconds"] for r in fam if r["agents"] >= 10_000]
        add("`consensus` at N = 10,000, slowest", max(big) if big else None, TARGETS["consensus_10000_s"], unit=" s")
        scale = [r for r in cert.get("scale", []) if r["agents"] >= 10_000 and not r["leader"]]
        add("`certify` with a compensator, N = 10,000 and 100,000, slowest", max((r["seconds"] for r in scale), default=None),
            TARGETS["certify_scale_slowest_s"], unit=" s")
        if scale:
            rows.append({"target": "no check 'too large' at N = 10,000 and 100,000 but hinf (rows)",
                         "measured": f"{sum(_decided_at_scale(r) for r in scale)} of {len(scale)}",
                         "met": all(_decided_at_scale(r) for r in scale)})
    sim = results.get("simulation", {})
    if sim:
        large = [r["ratio_simulate_over_plain_sparse"] for r in sim["vs_plain"] if r["agents"] >= 100]
        small = [r["ratio_simulate_over_plain_dense"] for r in sim["vs_plain"] if r["ratio_simulate_over_plain_dense"] and r["agents"] < 100]
        add("simulate / plain sparse loop, worst from N = 100", max(large) if large else None, TARGETS["simulate_over_plain_sparse"])
        add("simulate / plain dense loop, worst below N = 100", max(small) if small else None, TARGETS["simulate_over_plain_dense"])
        scale = sim["scale"]
        add(f"resilient, {scale['agents']:,} x {scale['steps']:,}, simulate / floor", scale["ratio_simulate_over_floor"],
            TARGETS["resilient_100k_over_floor"])
    camp = results.get("campaign", {}).get("campaign")
    if camp:
        add(f"campaign speed-up on 2 workers (`{camp['claim']}`, {camp['examples']:,} examples, without the cluster start)",
            camp["ratio_speedup"], TARGETS["campaign_speedup"], below=False, unit="x")
    return rows


def _decided_at_scale(row: dict[str, Any]) -> bool:
    """No check of a :func:`certify_scale` row but ``hinf`` ended 'too large for this check'."""
    return all(c["id"] == "hinf" or not c["too_large"] for c in row["checks"])


def _render_targets(rows: list[dict[str, Any]]) -> list[str]:
    lines = ["## Targets", ""]
    lines += table([("target", "<"), ("measured", ">"), ("met", "<")],
                   [(r["target"], _fmt(r["measured"], ".3g"), "not measured" if r["met"] is None else _fmt(r["met"]))
                    for r in rows])
    return lines + [""]


RENDERERS = {"report": _render_report, "certification": _render_certification, "simulation": _render_simulation,
             "campaign": _render_campaign}


def render(results: dict[str, Any], plot: str | None) -> str:
    """The Markdown of ``performance.md``: the run's settings, then one part per section measured."""
    m = results["meta"]
    lines = ["# Performance", "",
             f"Generated by `python benchmarks/run.py{' --quick' if m['quick'] else ''}` in {m['seconds']:.0f} s; "
             f"Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, python-control {m['control'] or 'absent'}, "
             f"{m['machine']}, {m['cores']} usable cores, load average {m['load_before']:.1f} before and {m['load_after']:.1f} after "
             "(the machine is shared)."
             + (f" A fixed pure-Python loop ({YARDSTICK_ITERATIONS:,} iterations, `yardstick`) took "
                f"{m['yardstick_before']:.2f} s before and {m['yardstick_after']:.2f} s after: the machine's speed, which "
                "other tenants change by a quarter or more." if "yardstick_before" in m and not m["quick"] else ""),
             "Figures are ratios of times measured in this run, subject and baseline interleaved, the best of several "
             "repeats; seconds are for orientation only."]
    for again in m.get("remeasured", []):
        lines.append(f"Measured again afterwards (`--from JSON --only {','.join(again['sections'])}`, {again['seconds']:.0f} s, "
                     f"load average {again['load_before']:.1f} before and {again['load_after']:.1f} after): "
                     f"{', '.join(again['sections'])}.")
    lines.append("")
    if plot:
        lines += [f"![time against N, log-log]({plot})", "",
                  f"[`{plot}`]({plot}): time against N, log-log: the simulator and its baselines (left, seconds per 1,000 "
                  "steps), the rigorous `consensus` check per graph family beside numpy's float eigenvalues (right).", ""]
    lines += _render_targets(results["targets"])
    for name in SECTIONS:
        if name in results:
            lines += RENDERERS[name](results[name])
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------


#: Iterations of :func:`yardstick`'s loop.
YARDSTICK_ITERATIONS = 30_000_000


def yardstick(iterations: int = YARDSTICK_ITERATIONS) -> float:
    """Seconds of a fixed pure-Python loop: the machine's speed at that moment.

    Other tenants of a shared machine slow it down by a quarter or more, which the load
    average does not show; ratios measured here are paired, seconds are not.
    """
    start = time.perf_counter()
    total = 0
    for i in range(iterations):
        total += i * i % 7
    return time.perf_counter() - start


def measure(quick: bool, only: Sequence[str] = SECTIONS) -> dict[str, Any]:
    """Run the sections ``only`` at full or ``quick`` sizes and return every row.

    Returns
    -------
    dict
        ``meta`` (versions, machine, load, seconds) and one entry per section measured.
    """
    t0 = time.perf_counter()
    results: dict[str, Any] = {"meta": {
        "quick": quick, "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
        "control": getattr(control, "__version__", None), "machine": platform.machine(),
        "cores": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count(),
        "load_before": os.getloadavg()[0], "yardstick_before": yardstick(10**6 if quick else YARDSTICK_ITERATIONS),
        "targets": TARGETS}}
    if "report" in only:  # first, so that no other section warms the claims' caches
        results["report"] = {"split": report_split(QUICK_CLAIMS if quick else None, examples=5 if quick else 100),
                             "wall": [] if quick else report_wall([1, 2]),
                             "wall_note": "skipped under --quick" if quick else None}
    if "certification" in only:
        results["certification"] = {
            "families": certification_families([20, 50] if quick else [100, 1_000, 10_000]),
            "certify_all": certify_all("path:1000"),
            "vs_monolithic": certification_vs_monolithic([8, 16] if quick else [8, 16, 32, 48]),
            "certificates": certificate_writing([8] if quick else [8, 16, 31]),
            "scale": certify_scale([200] if quick else [1_000, 10_000, 100_000]),
            "regions": certified_regions([200, 800] if quick else [1_000, 4_000, 16_000]),
        }
    if "simulation" in only:
        sizes = [4, 10, 50] if quick else [4, 10, 100, 300, 1_000, 10_000]
        steps = 50 if quick else {n: 2_000 if n <= 1_000 else 1_000 for n in sizes}
        results["simulation"] = {
            "vs_plain": simulation_vs_plain(sizes, steps, repeats=3 if quick else 5),
            "scale": resilient_scale(*((2_000, 20) if quick else (100_000, 1_000)), repeats=2 if quick else 3),
            "vs_dlsim": simulation_vs_dlsim([10, 50] if quick else [10, 50, 200, 1_000], steps=50 if quick else 200,
                                            repeats=2 if quick else 3),
        }
    if "campaign" in only:
        results["campaign"] = {
            "campaign": campaign_speedup(CAMPAIGN_CANDIDATES[:2] if quick else CAMPAIGN_CANDIDATES,
                                         examples=40 if quick else 2_000, probe_examples=5 if quick else 250,
                                         rounds=1 if quick else 2),
            "sweep": ({"file": "examples/sweep-oscillator.toml", "rows": [], "note": "skipped under --quick"} if quick
                      else sweep_throughput(ROOT / "examples" / "sweep-oscillator.toml", [1, 2])),
        }
    results["meta"].update(load_after=os.getloadavg()[0], seconds=time.perf_counter() - t0,
                           yardstick_after=yardstick(10**6 if quick else YARDSTICK_ITERATIONS))
    results["targets"] = targets(results)
    return results


def _finite(obj: Any) -> Any:
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def main(argv: Sequence[str] | None = None) -> int:
    """The command line: measure, write ``performance.md`` and the plot, print Markdown or JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="tiny sizes, for the tests and a fast look (under a minute)")
    parser.add_argument("--json", action="store_true", help="print every row as one JSON document")
    parser.add_argument("--out", type=Path, default=ROOT / "reports", help="folder of performance.md and its plot (default reports/)")
    parser.add_argument("--only", help=f"comma-separated sections to measure (default all: {','.join(SECTIONS)}; with --from, none)")
    parser.add_argument("--from", dest="source", type=Path, metavar="JSON",
                        help="start from the --json output of an earlier run: measure only the --only sections again "
                             "(at that run's sizes), keep the rest, and render")
    args = parser.parse_args(argv)
    only = [s.strip() for s in args.only.split(",") if s.strip()] if args.only else []
    unknown = sorted(set(only) - set(SECTIONS))
    if unknown:
        parser.error(f"--only: expected sections among {', '.join(SECTIONS)}; found {', '.join(unknown)}")
    if args.source is not None:
        results = json.loads(args.source.read_text())
        if only:
            fresh = _finite(measure(results["meta"]["quick"], only))
            results.update({name: fresh[name] for name in only})
            results["meta"].setdefault("remeasured", []).append(
                {"sections": only, **{k: fresh["meta"][k] for k in ("seconds", "load_before", "load_after")}})
        results["targets"] = targets(results)
    else:
        results = _finite(measure(args.quick, only or SECTIONS))
    args.out.mkdir(parents=True, exist_ok=True)
    plot = "performance-scaling.png"
    plot_scaling(results, args.out / plot)
    markdown = render(results, plot)
    write_text_atomic(args.out / "performance.md", markdown)
    print(json.dumps(results, indent=2, allow_nan=False) if args.json else markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())
