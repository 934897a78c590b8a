"""Campaigns: the paper's instances, the corpus, symbolic families, then a hypothesis search.

Every instance arrives as a case dict and is typed once, by the claim's
:attr:`~theorems.claim.Claim.prepare`; its hypotheses (in order, up to the first that
fails) and its check take that typed instance, and a refuted one is reported as
:attr:`~theorems.claim.Claim.to_case` of it.

Known counterexamples (the committed corpus, :mod:`theorems.corpus`) are decided before
any search, so no budget or seed loses one. The search draws instances from the claim's strategy, skips those that break a
hypothesis (they never count against the conclusion), pushes toward violation with
``hypothesis.target(-margin)``, and on a counterexample lets hypothesis shrink it to a
minimal one, which the check re-verifies on its printed form (:func:`confirm`) before it
is reported. Each way a conclusion can fail (the claim's ``failure_kinds``) raises its
own exception, so hypothesis shrinks each kind apart and never trades an unbounded
counterexample for a merely bounded one; the strongest kind is reported first. The claim's status
follows docs/contracts.md, "Folding statuses": any verified counterexample refutes; otherwise ``holds`` (never
``proved``: "no counterexample found" is not a proof), ``vacuous`` when no instance
satisfied the hypotheses, or ``inconclusive``. A claim about a single instance of the
paper (no strategy, one instance) takes that instance's status, ``proved`` included.
"""

from __future__ import annotations

import hashlib
import inspect
import os
import threading
import time
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, Future
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from types import TracebackType
from typing import Any

from hypothesis import HealthCheck, Phase, given, seed, settings, target
from hypothesis.errors import HypothesisDeprecationWarning

from verify import Status, Verdict, combine_statuses
from verify.certificates import document

from sim import CaseError, case_to_toml

from . import corpus
from .claim import HYPOTHESES, Claim, Outcome
from .corpus import canonical
from .crosscheck import cross_check
from .executor import InlineExecutor
from .instances import CaseInstance
from .paper_code import ClaimPhase, PaperCodeError, call, portable_errors, raised_in
from .registry import DEFAULT_PAPER, Paper, get_claim, get_paper, load_paper, paper_spec
from .reproducible import fixed_constant_pool


class _Counterexample(Exception):
    def __init__(self, data: Any, outcome: Outcome) -> None:
        super().__init__(outcome.summary)
        self.data = data
        self.outcome = outcome


_KIND_ERRORS: dict[str, type[_Counterexample]] = {}


def _kind_error(kind: str) -> type[_Counterexample]:
    """One exception class per failure kind: hypothesis shrinks each kind apart."""
    if kind not in _KIND_ERRORS:
        _KIND_ERRORS[kind] = type(f"Counterexample_{kind.replace('-', '_')}", (_Counterexample,), {})
    return _KIND_ERRORS[kind]


def _raised(exc: BaseException) -> list[_Counterexample]:
    if isinstance(exc, _Counterexample):
        return [exc]
    if isinstance(exc, BaseExceptionGroup):
        return [c for e in exc.exceptions for c in _raised(e)]
    return []


def _raise_paper_code_error(claim: Claim[Any], exc: BaseException) -> None:
    """Raise the paper's own error a search ended with, if it did: a :class:`PaperCodeError` (alone or in a
    group beside counterexamples: the error comes first), or any other exception the draws raised, which
    comes from the claim's strategy. Counterexamples and ``KeyboardInterrupt`` return."""
    if isinstance(exc, PaperCodeError):
        raise exc
    if isinstance(exc, BaseExceptionGroup):
        for e in exc.exceptions:
            _raise_paper_code_error(claim, e)
        return
    if isinstance(exc, Exception) and not isinstance(exc, _Counterexample):
        raise raised_in(exc, claim.id, ClaimPhase.STRATEGY, skip=_frames_above_the_strategy(exc.__traceback__)) from exc


#: Where the frames above a strategy's own code are: this module's search, and hypothesis drawing.
_ABOVE_A_STRATEGY = (__file__, os.path.join(Path(inspect.getfile(HealthCheck)).parent, ""))


def _frames_above_the_strategy(tb: TracebackType | None) -> int:
    """How many outermost frames of a draw's traceback are the search's and hypothesis's, not the strategy's."""
    count = 0
    while tb is not None and tb.tb_frame.f_code.co_filename.startswith(_ABOVE_A_STRATEGY):
        count, tb = count + 1, tb.tb_next
    return count


def _checked(claim: Claim[Any], data: Any) -> Outcome:
    """The claim's check on a typed instance; a refutation carries the instance as a case (:attr:`Claim.to_case`)."""
    assert claim.check is not None
    outcome = call(claim.id, ClaimPhase.CHECK, claim.check, data)
    return replace(outcome, case=call(claim.id, ClaimPhase.TO_CASE, claim.to_case, data)) if outcome.status is Status.REFUTED \
        else outcome


def confirm(claim: Claim[Any], outcome: Outcome, checked: Any = None, paper: Paper | None = None) -> Outcome:
    """Re-check a refutation on the case as it is printed (decimals as written).

    The printed case is typed again (:attr:`Claim.prepare`), must satisfy every
    hypothesis and refute the conclusion again, and
    every exact long-run decision the refutation rests on (``Outcome.decisions``) must
    agree with the reference simulator (:func:`theorems.crosscheck.cross_check`); otherwise
    the refutation is ``inconclusive`` with both sides in the evidence. Refutations
    decided over symbolic families (no case) are returned as they are. A confirmed
    refutation carries the :attr:`Claim.setting` predicates its printed case misses
    (``Outcome.outside``), which rank it (:func:`rank`).

    ``checked`` is the typed instance ``outcome`` was checked on: when the printed case
    types to the same instance (equal :attr:`Claim.identity`), ``outcome`` is the check of
    the printed case too (the check is a function of the instance), and only the
    hypotheses and the simulator's cross-check run again.

    The simulator runs the printed case as the claim's typed instance holds it (a
    :class:`~theorems.instances.CaseInstance`) or as ``paper``'s :attr:`Paper.validate`
    (default the default paper's) reads it; when that gives no simulator case, the
    refutation is not cross-checked and the evidence says so.
    """
    if outcome.status is not Status.REFUTED or outcome.case is None or claim.check is None:
        return outcome
    printed = canonical(outcome.case)
    data = call(claim.id, ClaimPhase.PREPARE, claim.prepare, printed)
    failed = claim.failed_hypotheses(data)
    if failed:
        return Outcome(Status.INCONCLUSIVE, f"a counterexample breaks the hypothesis '{failed[0]}' on its printed values",
                       0.0, {"first_found": outcome.summary}, HYPOTHESES, case=printed)
    same = (claim.identity is not None and checked is not None
            and call(claim.id, ClaimPhase.IDENTITY, claim.identity, data) == call(claim.id, ClaimPhase.IDENTITY, claim.identity, checked))
    again = outcome if same else call(claim.id, ClaimPhase.CHECK, claim.check, data)
    if again.status is not Status.REFUTED:
        return Outcome(Status.INCONCLUSIVE, f"a counterexample did not re-verify on its printed values: {again.summary}",
                       0.0, {"first_found": outcome.summary, "recheck": again.evidence}, again.decided_by, case=printed)
    outside = claim.outside_setting(data)
    if not again.decisions:
        return replace(again, case=printed, outside=outside)
    # the second route: the reference simulator on every exact decision the refutation rests on
    case = data.case if isinstance(data, CaseInstance) else (paper or get_paper(DEFAULT_PAPER)).validate(
        printed, "the printed counterexample")
    try:
        if case is None:
            raise ValueError("the paper's schema gives no simulator case")
        check = cross_check(case, again.decisions)
    except ValueError as exc:  # a protocol the cross-check does not simulate
        return replace(again, case=printed, outside=outside,
                       evidence={**again.evidence, "simulation": f"not cross-checked: {exc}"})
    evidence = {**again.evidence, "simulation": check.to_dict()}
    if check.disagreements:
        return Outcome(Status.INCONCLUSIVE, "the exact decision and the simulator disagree on a counterexample: "
                       + "; ".join(check.disagreements), 0.0, evidence, again.basis.cross_checked(False), case=printed)
    return replace(again, case=printed, evidence=evidence, decided_by=again.basis.cross_checked(True), outside=outside)


@dataclass(frozen=True)
class Found:
    """A confirmed counterexample and where it came from (``paper: ...``, ``corpus: ...``, ``search``)."""

    source: str
    outcome: Outcome


@dataclass(frozen=True)
class SearchReport:
    """What the hypothesis search did: counterexamples, one per failure kind, strongest first."""

    tried: int
    vacuous: int
    outcomes: tuple[Outcome, ...]
    counterexamples: tuple[Outcome, ...]


#: The health checks a claim's search turns off, each for its reason; any other still fails loudly.
SEARCH_HEALTH_CHECKS = (
    HealthCheck.too_slow,  # one example is an exact decision on a whole case: seconds, not microseconds
    HealthCheck.data_too_large,  # a whole case (graph, design, attack tables) is a large draw by design
    HealthCheck.large_base_example,  # even the smallest case is a full design
    HealthCheck.filter_too_much,  # the strategies' filters (a spanning tree, a Schur design) reject many draws
    HealthCheck.nested_given,  # the engine's own property tests run searches inside a given
)


def search(claim: Claim[Any], examples: int, rng_seed: int, paper: Paper | None = None) -> SearchReport:
    """Run the hypothesis search of a claim (see the module docstring): each drawn case dict typed once.

    ``paper`` (default the default paper) is the claim's: its :attr:`Paper.validate` says what is wrong
    with a draw the claim's :attr:`Claim.prepare` rejects, and cross-checks counterexamples (:func:`confirm`).

    Raises
    ------
    sim.CaseError
        When the strategy draws something that is not an instance (prepare raises ``CaseError``): one line
        naming the claim, its strategy and what the paper's schema found wrong.
    """
    if claim.strategy is None or claim.check is None or examples <= 0:
        return SearchReport(0, 0, (), ())
    paper = paper or get_paper(DEFAULT_PAPER)
    tried = vacuous = 0
    kept: dict[Status, Outcome] = {}
    rejected: list[tuple[Any, CaseError]] = []

    @settings(
        max_examples=examples,
        database=None,
        deadline=None,
        derandomize=False,
        phases=(Phase.generate, Phase.target, Phase.shrink),
        suppress_health_check=SEARCH_HEALTH_CHECKS,
        print_blob=False,
        report_multiple_bugs=True,
    )
    @seed(rng_seed)
    @given(call(claim.id, ClaimPhase.STRATEGY, claim.strategy))
    def run(spec: dict[str, Any]) -> None:
        nonlocal tried, vacuous
        tried += 1
        try:
            data = call(claim.id, ClaimPhase.PREPARE, claim.prepare, spec, passes=(CaseError,))
        except CaseError as exc:  # the strategy's error, not the claim's: said once the search is over
            rejected.append((spec, exc))
            return
        if claim.failed_hypotheses(data):
            vacuous += 1
            return
        outcome = _checked(claim, data)
        target(-float(outcome.margin), label="closeness to violation")
        outside = claim.outside_setting(data)
        if claim.setting:  # toward the text's own setting, where a counterexample teaches most
            target(-float(len(outside)), label="predicates of the text's setting missed")
        kept.setdefault(outcome.status, outcome)
        if outcome.status is Status.REFUTED:
            # in the setting or not is part of the kind hypothesis shrinks apart: shrinking keeps it
            raise _kind_error(outcome.kind if not outside else f"{outcome.kind}, outside the setting")(data, outcome)

    found: list[_Counterexample] = []
    try:
        with fixed_constant_pool(), warnings.catch_warnings():  # the draws depend on the seed and the strategy alone
            # in a Dask worker, the worker's own threads draw from the global random module
            # between our draws; hypothesis takes that for a strategy using it (no claim does)
            warnings.filterwarnings("ignore", message="Do not use the `random` module inside strategies",
                                    category=HypothesisDeprecationWarning)
            run()
    except BaseException as exc:  # a counterexample, or a group of them (one per kind)
        _raise_paper_code_error(claim, exc)
        found = _raised(exc)
        if not found:
            raise
    if rejected:
        raise _not_an_instance(claim, paper, *rejected[0])
    confirmed = []
    for c in found:
        outcome = confirm(claim, c.outcome, c.data, paper)
        if outcome.status is Status.REFUTED:
            confirmed.append(outcome)
        else:
            kept[Status.INCONCLUSIVE] = outcome
    confirmed.sort(key=lambda o: rank(claim, o))
    return SearchReport(tried, vacuous, tuple(kept.values()), tuple(confirmed))


def _not_an_instance(claim: Claim[Any], paper: Paper, drawn: Any, exc: CaseError) -> CaseError:
    """The one-line error of a strategy that drew a non-instance: the paper's schema's words on the draw
    (:attr:`Paper.validate`), else the claim's prepare's."""
    why = str(exc)
    if isinstance(drawn, dict):
        try:
            call(claim.id, ClaimPhase.VALIDATE, paper.validate, drawn, "draw", passes=(CaseError,))
        except CaseError as schema:
            why = str(schema)
    else:
        why = f"a {type(drawn).__name__}, not a case dict"
    return CaseError(f"claim {claim.id!r}, its strategy", f"expected instances of paper {paper.id!r} (case dicts its "
                     f"schema and the claim's prepare accept); found a draw they reject ({' '.join(why.split())[:200]})")


def _decide(claim: Claim[Any], data: Any, failed: list[str] | None = None, paper: Paper | None = None) -> Outcome:
    """Hypotheses first (``failed``: already evaluated); the conclusion on a typed instance that meets them
    (refutations confirmed)."""
    failed = claim.failed_hypotheses(data) if failed is None else failed
    if failed:
        return Outcome(Status.VACUOUS, f"hypotheses fail: {', '.join(failed)}",
                       evidence={"conclusion_without_the_hypotheses": _anyway(claim, data)}, decided_by=HYPOTHESES)
    return confirm(claim, _checked(claim, data), data, paper)


def certified(claim: Claim[Any], data: Any, outcome: Outcome, case: dict[str, Any], instance: str,
              paper: Paper | None = None) -> Outcome:
    """``outcome`` with the certificate document of a proved or refuted instance (:attr:`Claim.certificate`,
    :func:`verify.certificates.document`); unchanged for any other status or a claim without the hook.

    Parameters
    ----------
    claim, data, outcome
        The claim, the typed instance and its outcome.
    case : dict
        The instance's case as written; ``instance`` its label (or the case file).
    paper : Paper, optional
        The claim's paper (default the default paper), whose id the statement names.
    """
    if claim.certificate is None or outcome.status not in (Status.PROVED, Status.REFUTED):
        return outcome
    hook, paper_id = claim.certificate, (paper or get_paper(DEFAULT_PAPER)).id

    def certificate() -> dict[str, Any] | None:  # the paper's witness, refused here if its steps show another verdict
        witness = hook(data, outcome)
        return None if witness is None else document(witness, claim.id, outcome.status, case, instance, paper_id)

    doc = call(claim.id, ClaimPhase.CERTIFICATE, certificate)
    return outcome if doc is None else replace(outcome, certificate=doc)


def _decide_certified(claim: Claim[Any], case: dict[str, Any], label: str, paper: Paper) -> Outcome:
    """A known instance typed, decided (:func:`_decide`) and, when proved or refuted, certified (:func:`certified`)."""
    data = call(claim.id, ClaimPhase.PREPARE, claim.prepare, case)
    return certified(claim, data, _decide(claim, data, paper=paper), case, label, paper)


def _anyway(claim: Claim[Any], data: Any) -> dict[str, str] | None:
    """The conclusion on an instance outside the hypotheses, for the evidence of a vacuous verdict (None
    without a check). A check may presuppose its hypotheses (an attack table to read, a compensator);
    where it cannot run, the evidence says so instead."""
    if claim.check is None:
        return None
    try:
        anyway = claim.check(data)
    except Exception as exc:  # the check presupposes what a failed hypothesis states
        return {"status": "not evaluated", "summary": f"the conclusion presupposes the hypotheses ({type(exc).__name__}: "
                                                      f"{' '.join(str(exc).split())[:200]})"}
    return {"status": anyway.status.value, "summary": anyway.summary}


def check_case(claim: Claim[Any], case: dict[str, Any], source: str, paper: Paper | None = None) -> Verdict:
    """Decide a claim on one case (``dmas-verify check ID --case FILE``), already checked against ``paper``'s
    :attr:`Paper.validate` (default the default paper, whose schema also cross-checks a refutation).

    The case is typed once (:attr:`Claim.prepare`); every hypothesis is evaluated in order (a later one is not evaluated once one
    fails), then the conclusion; a refutation is confirmed on the printed case.
    """
    start = time.perf_counter()
    if claim.check is None:
        return Verdict(Status.INCONCLUSIVE, claim.id, "claim",
                       f"{claim.id} is decided over whole symbolic families, not on one case: run it without --case.",
                       {"case_file": source, "method": claim.method}, cases=0)
    data = call(claim.id, ClaimPhase.PREPARE, claim.prepare, case, passes=(CaseError,))  # the user's case: bad input
    table = []
    failed = None
    for h in claim.hypotheses:
        if failed is not None:
            table.append({"hypothesis": h.name, "holds": None, "why": "not evaluated: an earlier hypothesis fails"})
            continue
        holds = bool(call(claim.id, ClaimPhase.HYPOTHESIS, h.holds, data, part=h.name))
        table.append({"hypothesis": h.name, "holds": holds})
        if not holds:
            failed = h.name
    outcome = certified(claim, data, _decide(claim, data, [] if failed is None else [failed], paper), case, source, paper)
    if failed is not None:
        summary = f"The hypothesis '{failed}' fails on this case: the claim says nothing here."
    else:
        summary = outcome.summary
    outside = claim.outside_setting(data) if claim.setting and failed is None else ()
    evidence = {"case_file": source, "hypotheses": table, "decided_by": str(outcome.decided_by), "kind": outcome.kind
                if outcome.status is Status.REFUTED else None, "conclusion": outcome.evidence, "method": claim.method,
                **({"setting": [{"predicate": h.name, "holds": h.name not in outside} for h in claim.setting]}
                   if claim.setting and failed is None else {}),
                "seconds": round(time.perf_counter() - start, 3)}
    return Verdict(outcome.status, claim.id, "claim", summary, evidence, cases=1,
                   counterexample=outcome.case if outcome.status is Status.REFUTED else None,
                   certificates=() if outcome.certificate is None else (outcome.certificate,))


def _size(case: dict[str, Any] | None) -> int:
    return 0 if case is None else len(case_to_toml(case))


def rank(claim: Claim[Any], outcome: Outcome) -> tuple[int, int, int]:
    """Where a confirmed counterexample stands among the claim's, first to last: the strongest failure kind
    first (:meth:`Claim.kind_rank`); within a kind, those in the text's setting first, then those missing fewer
    of its predicates (:meth:`Claim.setting_rank`); then the smallest printed case."""
    return claim.kind_rank(outcome.kind), claim.setting_rank(outcome.outside), _size(outcome.case)


def setting_words(claim: Claim[Any], outcome: Outcome) -> str:
    """Which setting a counterexample is in, as the evidence says it ("" for a claim without a setting)."""
    if not claim.setting:
        return ""
    if outcome.outside is None:
        return "setting not evaluated (no case)"
    if not outcome.outside:
        return "in the text's setting"
    return "outside the text's setting: " + "; ".join(outcome.outside)


#: Examples per shard of a search: a search of E examples runs as ``ceil(E / SHARD_EXAMPLES)``
#: shards, each its own hypothesis run from its own seed (:func:`shards`). The layout depends on
#: E and the seed alone, never on where the shards run, so the verdict does not either.
SHARD_EXAMPLES = 250


@dataclass(frozen=True)
class Shard:
    """One part of a claim's search: ``examples`` draws from ``seed`` (shard 0 keeps the search's seed)."""

    index: int
    examples: int
    seed: int


def shards(examples: int, rng_seed: int) -> tuple[Shard, ...]:
    """The shards of a search of ``examples`` examples from ``rng_seed`` (none for 0 examples).

    Shard 0 runs from ``rng_seed`` itself, so a search of at most :data:`SHARD_EXAMPLES`
    examples is one hypothesis run from the seed given; shard ``i > 0`` from a seed derived
    from ``(rng_seed, i)`` by SHA-256.
    """
    count = -(-max(examples, 0) // SHARD_EXAMPLES)
    return tuple(Shard(i, min(SHARD_EXAMPLES, examples - i * SHARD_EXAMPLES), rng_seed if i == 0 else
                       int.from_bytes(hashlib.sha256(f"{rng_seed}:{i}".encode()).digest()[:8], "big"))
                 for i in range(count))


@dataclass(frozen=True)
class Decided:
    """A claim decided before any search: its paper instances, corpus entries and symbolic families."""

    paper: tuple[tuple[str, Outcome], ...]
    corpus: tuple[tuple[str, Outcome], ...]
    families: tuple[Outcome, ...]
    seconds: float


def _portable(o: Outcome) -> Outcome:
    """An outcome without its exact decisions (already cross-checked): what a worker sends back."""
    return replace(o, decisions=()) if o.decisions else o


#: Paper instances per task when a claim's known cases run on a pool (:func:`known_parts`).
KNOWN_CHUNK = 16


@dataclass(frozen=True)
class KnownPart:
    """Which of a claim's known cases one task decides: paper instances ``start:stop`` (all when
    ``stop`` is None), and whether the corpus and the symbolic families too."""

    start: int = 0
    stop: int | None = None
    rest: bool = True


def known_parts(claim: Claim[Any]) -> tuple[KnownPart, ...]:
    """A claim's known cases in tasks of :data:`KNOWN_CHUNK` paper instances, the corpus and families with the last."""
    count = len(call(claim.id, ClaimPhase.PAPER_INSTANCES, claim.paper_instances))
    edges = list(range(0, count, KNOWN_CHUNK)) + [count]
    if len(edges) <= 2:
        return (KnownPart(),)
    return tuple(KnownPart(a, b, b == count) for a, b in zip(edges, edges[1:]))


def decide_known(claim: Claim[Any], paper: Paper | None = None, part: KnownPart = KnownPart()) -> Decided:
    """Everything known before the search (or the ``part`` of it): the paper's instances, the corpus
    (known counterexamples first, so no budget or seed loses one) and the symbolic families.

    Each corpus file is checked against the paper's schema (:attr:`Paper.validate`) first: a stored
    case the paper no longer accepts is a :class:`sim.CaseError` naming the file."""
    start = time.perf_counter()
    paper = paper or get_paper(DEFAULT_PAPER)
    known = corpus.entries(claim.id, paper.corpus) if paper.corpus is not None and part.rest else []
    for entry in known:
        call(claim.id, ClaimPhase.PREPARE, paper.validate, entry.case, str(entry.path), passes=(CaseError,))
    instances = call(claim.id, ClaimPhase.PAPER_INSTANCES, claim.paper_instances)[part.start:part.stop]
    paper_outcomes = tuple((inst.label, _portable(_decide_certified(claim, inst.case, inst.label, paper)))
                           for inst in instances)
    stored = tuple((e.label, _portable(_decide_certified(claim, e.case, e.label, paper))) for e in known)
    families = tuple(_portable(confirm(claim, o, paper=paper)) for o in call(claim.id, ClaimPhase.EXTRA, claim.extra)) \
        if claim.extra and part.rest else ()
    return Decided(paper_outcomes, stored, families, time.perf_counter() - start)


def _joined(parts: Sequence[Decided]) -> Decided:
    """Known parts decided apart, as one (in the order of :func:`known_parts`)."""
    return Decided(tuple(o for d in parts for o in d.paper), tuple(o for d in parts for o in d.corpus),
                   tuple(o for d in parts for o in d.families), sum(d.seconds for d in parts))


@dataclass(frozen=True)
class Searched:
    """One shard's search (:class:`SearchReport`) and its seconds."""

    shard: Shard
    report: SearchReport
    seconds: float


def search_shard(claim: Claim[Any], shard: Shard, paper: Paper | None = None) -> Searched:
    """One shard of a claim's search (``paper``: the claim's, see :func:`search`)."""
    start = time.perf_counter()
    found = search(claim, shard.examples, shard.seed, paper)
    report = SearchReport(found.tried, found.vacuous, tuple(_portable(o) for o in found.outcomes),
                          tuple(_portable(o) for o in found.counterexamples))
    return Searched(shard, report, time.perf_counter() - start)


def _known_task(paper_spec: str, claim_id: str, part: KnownPart) -> Decided:
    def task() -> Decided:
        paper = load_paper(paper_spec)
        return decide_known(get_claim(claim_id, paper), paper, part)

    return portable_errors(task)


def _shard_task(paper_spec: str, claim_id: str, shard: Shard) -> Searched:
    paper = load_paper(paper_spec)
    return portable_errors(lambda: search_shard(get_claim(claim_id, paper), shard, paper))


@dataclass(frozen=True)
class Interrupted:
    """A run stopped by Ctrl-C: how many of the search's shards finished."""

    shards_done: int
    shards: int


def run_claims(claims: Sequence[Claim[Any]], examples: int = 100, rng_seed: int = 0, paper: Paper | None = None,
               pool: Executor | None = None, progress: Callable[[str], None] | None = None,
               finished: Callable[[Verdict], None] | None = None) -> list[Verdict]:
    """Decide several claims, each as :func:`run_claim`, their parts on ``pool`` when one is given.

    Parameters
    ----------
    claims : sequence of Claim
        Claims of ``paper``.
    examples, rng_seed : int
        Each claim's search budget and seed; the search runs as :func:`shards`.
    paper : Paper, optional
        The claims' paper (default :data:`theorems.registry.DEFAULT_PAPER`), whose corpus is
        replayed. With a pool it must be registered or loaded by :func:`load_paper` (the
        workers load it again by :func:`paper_spec`).
    pool : concurrent.futures.Executor, optional
        Where the parts run (a Dask cluster's executor, :mod:`reports.workers`): the tasks of
        :func:`known_parts` for what is known before the search and one per shard, every
        shard submitted first (the longest tasks). None: here, on an
        :class:`~theorems.executor.InlineExecutor` (the same code), each part when its claim is
        assembled: each claim's known cases, then its shards, claim by claim.
        The verdicts are the same either way, whatever the number of workers; a worker that
        dies costs only its task, which the pool runs again.
    progress : callable, optional
        Called with a short note as each part (what is known of a claim, each shard) is in:
        :func:`parts` of them in all. With a pool it is called as the parts finish, in any
        order, from the pool's callback thread.
    finished : callable, optional
        Called with each claim's verdict as soon as it is assembled, in the order of ``claims``.

    Notes
    -----
    On Ctrl-C (``KeyboardInterrupt``), the claims are assembled from what had finished: a
    shard that had not is left out, the verdict's evidence and summary say so, and its
    ``search.interrupted`` names the shards done. The claims after an interrupted one are
    not returned.
    """
    paper = paper or get_paper(DEFAULT_PAPER)
    layout = shards(examples, rng_seed)
    searched = [_searched(claim) for claim in claims]
    verdicts: list[Verdict] = []
    tell = progress or (lambda note: None)
    close = finished or (lambda verdict: None)
    run: Executor = InlineExecutor() if pool is None else pool
    spec = paper_spec(paper) if pool is not None else ""

    def known_task(claim: Claim[Any], part: KnownPart) -> Future[Decided]:
        if pool is None:  # here: the claim itself (a paper built in place is fine)
            return run.submit(decide_known, claim, paper, part)
        return run.submit(_known_task, spec, claim.id, part)  # a worker loads the paper and the claim again

    def shard_task(claim: Claim[Any], shard: Shard) -> Future[Searched]:
        return run.submit(search_shard, claim, shard, paper) if pool is None else run.submit(_shard_task, spec, claim.id, shard)

    # every search shard before any known part: a shard is one hypothesis run that cannot be split
    # further, the known parts are small; long tasks first keep the last worker from finishing alone
    # (here nothing runs until the loop below asks for it: each claim's known cases, then its shards)
    shard_f = [[shard_task(claim, shard) for shard in layout] if s else [] for claim, s in zip(claims, searched)]
    known_f = [[known_task(claim, part) for part in known_parts(claim)] for claim in claims]
    for claim, kf, sf in zip(claims, known_f, shard_f):  # progress as the parts finish, not in catalogue order
        _tell_when_all_done(kf, partial(tell, f"{claim.id}: known cases"))
        for i, f in enumerate(sf):
            f.add_done_callback(partial(_told, tell, f"{claim.id}: shard {i + 1}/{len(sf)}"))
    try:
        for claim, kf, sf in zip(claims, known_f, shard_f):
            known = _joined([f.result() for f in kf])
            try:
                done: list[Searched] = []
                for f in sf:
                    done.append(f.result())
            except KeyboardInterrupt:
                kept = [f.result() for f in sf if f.done() and not f.cancelled() and f.exception() is None]
                verdicts.append(_assemble(claim, known, kept, examples, rng_seed, Interrupted(len(kept), len(sf))))
                raise
            verdicts.append(_assemble(claim, known, done, examples, rng_seed))
            close(verdicts[-1])
    except KeyboardInterrupt:
        submitted: list[Future[Decided] | Future[Searched]] = [f for kf in known_f for f in kf]
        for part in submitted + [f for sf in shard_f for f in sf]:
            part.cancel()
    return verdicts


def _told(tell: Callable[[str], None], note: str, _: Future[Searched]) -> None:
    """A done callback that tells ``note``."""
    tell(note)


def _tell_when_all_done(futures: Sequence[Future[Any]], tell: Callable[[], None]) -> None:
    """Call ``tell()`` once, when the last of ``futures`` is done (at once when there are none)."""
    left = [len(futures)]
    lock = threading.Lock()

    def one(_: Future[Any]) -> None:
        with lock:
            left[0] -= 1
            last = left[0] == 0
        if last:
            tell()

    if not futures:
        tell()
    for f in futures:
        f.add_done_callback(one)


def interrupted(verdicts: Sequence[Verdict], claims: int) -> bool:
    """Whether :func:`run_claims` of ``claims`` claims stopped on Ctrl-C: fewer verdicts than
    claims, or a verdict whose search says ``interrupted``."""
    return len(verdicts) < claims or any("interrupted" in v.evidence.get("search", {}) for v in verdicts)


def _searched(claim: Claim[Any]) -> bool:
    return claim.strategy is not None and claim.check is not None


def parts(claims: Sequence[Claim[Any]], examples: int, rng_seed: int) -> int:
    """How many parts :func:`run_claims` decides: per claim, what is known, then each shard of its search."""
    return sum(1 + (len(shards(examples, rng_seed)) if _searched(claim) else 0) for claim in claims)


def run_claim(claim: Claim[Any], examples: int = 100, rng_seed: int = 0, paper: Paper | None = None,
              pool: Executor | None = None) -> Verdict:
    """Decide a claim: paper instances, the corpus, symbolic families, search; one Verdict.

    Parameters
    ----------
    claim : Claim
    examples : int
        Hypothesis examples for the search (0: paper instances, corpus and families only).
    rng_seed : int
        The search's seed: the same seed gives the same verdict.
    paper : Paper, optional
        The paper of the claim, whose corpus folder (:attr:`Paper.corpus`) is replayed;
        default the paper :data:`theorems.registry.DEFAULT_PAPER`.
    pool : concurrent.futures.Executor, optional
        Where its parts run (see :func:`run_claims`); the verdict is the same.
    """
    found = run_claims([claim], examples, rng_seed, paper, pool)
    if not found:
        raise KeyboardInterrupt
    return found[0]


def _merged(done: Sequence[Searched]) -> SearchReport:
    """The shards' searches as one, in shard order: the first outcome of each status, every counterexample."""
    kept: dict[Status, Outcome] = {}
    for d in done:
        for o in d.report.outcomes:
            kept.setdefault(o.status, o)
    return SearchReport(sum(d.report.tried for d in done), sum(d.report.vacuous for d in done), tuple(kept.values()),
                        tuple(o for d in done for o in d.report.counterexamples))


def _assemble(claim: Claim[Any], known: Decided, done: Sequence[Searched], examples: int, rng_seed: int,
              interrupted: Interrupted | None = None) -> Verdict:
    """The claim's Verdict from what is known and the searched shards."""
    paper_outcomes, stored, families = list(known.paper), list(known.corpus), list(known.families)
    found = _merged(done)
    statuses = [o.status for _, o in paper_outcomes + stored] + [o.status for o in families]
    statuses += [o.status for o in found.outcomes] + [o.status for o in found.counterexamples]
    proved = sum(o.status is Status.PROVED for _, o in paper_outcomes) + sum(o.status is Status.PROVED for o in families)
    # a claim about one instance of the paper (no search, no family) is decided on it alone
    status = combine_statuses(statuses, single_instance=claim.strategy is None and len(statuses) == 1)
    refuting = [Found(label, o) for label, o in paper_outcomes + stored if o.status is Status.REFUTED]
    refuting += [Found("symbolic family", o) for o in families if o.status is Status.REFUTED]
    refuting += [Found(f"search (seed {d.shard.seed})", o) for d in done for o in d.report.counterexamples]
    # strongest kind first, the text's setting first within a kind, then the smallest printed case (a paper
    # instance before others of its size); none is dropped
    refuting.sort(key=lambda f: rank(claim, f.outcome))
    counter = refuting[0].outcome if refuting else None
    if claim.aggregate is not None and paper_outcomes:
        summary = call(claim.id, ClaimPhase.AGGREGATE, claim.aggregate, [o for _, o in paper_outcomes])
    elif status is Status.REFUTED and counter is not None:
        summary = counter.summary
        if claim.setting and counter.outside != ():
            summary += f" [{setting_words(claim, counter)}]"
    elif status is Status.PROVED:
        summary = next(o.summary for _, o in paper_outcomes if o.status is Status.PROVED)
    elif status is Status.HOLDS:
        summary = (f"No counterexample in {len(paper_outcomes)} paper instances, {len(stored)} corpus cases, {len(families)} "
                   f"families and {found.tried - found.vacuous} searched cases ({proved} proved); not a proof over all "
                   "instances.")
    elif status is Status.VACUOUS:
        summary = "The hypotheses held on no instance tried: the claim says nothing there."
    else:
        summary = next((o.summary for _, o in paper_outcomes + stored if o.status is Status.INCONCLUSIVE),
                       next((o.summary for o in found.outcomes if o.status is Status.INCONCLUSIVE),
                            "Some cases were not decided."))
    if claim.not_reached and status is not Status.REFUTED:
        summary += f" Not reached by the search: {claim.not_reached}."
    if interrupted is not None:
        summary = (f"Interrupted (Ctrl-C) after {interrupted.shards_done} of {interrupted.shards} search shards; "
                   f"what was found so far: {summary}")

    def _entry(label: str, o: Outcome) -> dict[str, Any]:
        return {"instance": label, "status": o.status.value, "summary": o.summary, "decided_by": str(o.decided_by),
                "evidence": o.evidence}

    kinds: dict[str, int] = {}
    for f in refuting:
        kinds[f.outcome.kind] = kinds.get(f.outcome.kind, 0) + 1
    evidence = {
        "paper_instances": [_entry(label, o) for label, o in paper_outcomes],
        "corpus": [_entry(label, o) for label, o in stored],
        "families": [{"status": o.status.value, "summary": o.summary, "decided_by": str(o.decided_by), "evidence": o.evidence}
                     for o in families],
        "search": {"seed": rng_seed, "examples": examples, "tried": found.tried,
                   "hypotheses_failed": found.vacuous, **({"shards": len(done)} if len(done) > 1 else {}),
                   **({"interrupted": {"shards_done": interrupted.shards_done, "shards": interrupted.shards}}
                      if interrupted is not None else {})},
        "counterexamples": [{"source": f.source, "kind": f.outcome.kind, "summary": f.outcome.summary,
                             "decided_by": str(f.outcome.decided_by), "case": f.outcome.case,
                             **({"setting": setting_words(claim, f.outcome)} if claim.setting else {})}
                            for f in refuting],
        "failure_kinds_found": kinds,
        **({"setting": {"predicates": [h.name for h in claim.setting],
                        "kinds_without_a_counterexample_in_it": [k for k in kinds if all(
                            f.outcome.outside != () for f in refuting if f.outcome.kind == k)]}}
           if claim.setting else {}),
        "not_reached": claim.not_reached,
        "method": claim.method,
        "seconds": round(known.seconds + sum(d.seconds for d in done), 3),
    }
    return Verdict(
        status=status,
        id=claim.id,
        kind="claim",
        summary=summary,
        evidence=evidence,
        cases=len(paper_outcomes) + len(stored) + len(families) + found.tried,
        counterexample=counter.case if counter is not None else None,
        tolerance={},
        certificates=tuple(o.certificate for _, o in paper_outcomes + stored if o.certificate is not None),
    )
