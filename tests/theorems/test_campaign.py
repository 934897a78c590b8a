"""The campaign machinery on claims whose truth is known by construction."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import strategies as st

from theorems import Claim, Hypothesis, Instance, Outcome, Paper, check_case, run_claim
from theorems import corpus
from sim import CaseError
from theorems.paper_code import PaperCodeError

from inline_pool import InlineExecutor
from planted_claims import planted_paper, without_seconds
from verify import Status
from verify.certificates import Kind, Witness


def _trace_check(M: np.ndarray) -> Outcome:
    t = float(np.trace(M))
    return Outcome(Status.HOLDS if t >= 0 else Status.REFUTED, f"trace {t}", margin=t)


#: Instances that are numbers, as the case dicts ``{"n": n}``.
NUMBERS = {"prepare": lambda c: int(c["n"]), "to_case": lambda n: {"n": n}}


def _numbers(lo: int, hi: int) -> st.SearchStrategy[dict]:
    return st.integers(lo, hi).map(lambda n: {"n": n})


def _numbers_schema(spec: dict, source: str) -> None:
    """The schema of a paper about numbers (its :attr:`Paper.validate`): ``{"n": int}``."""
    if set(spec) != {"n"} or not isinstance(spec["n"], int):
        raise CaseError(source, f"expected {{n = <integer>}}; found {spec!r}")


TEXTBOOK = Claim(
    id="planted-true", where="textbook", statement="a positive semidefinite matrix has a nonnegative trace",
    hypotheses=(Hypothesis("M = G^T G", lambda M: True),), check=_trace_check,
    paper_instances=lambda: [Instance("identity", {"M": [[1.0, 0.0], [0.0, 1.0]]})],
    strategy=lambda: st.lists(st.floats(-3, 3), min_size=4, max_size=4).map(
        lambda v: {"M": (np.array(v).reshape(2, 2).T @ np.array(v).reshape(2, 2)).tolist()}),
    method="trace", prepare=lambda c: np.array(c["M"]), to_case=lambda M: {"M": M.tolist()},
)


def _below_500(n: int) -> Outcome:
    return Outcome(Status.HOLDS if n < 500 else Status.REFUTED, f"n = {n}", margin=500 - n)


FALSE_VARIANT = Claim(
    id="planted-false", where="planted", statement="every n in [0, 1000] is below 500",
    hypotheses=(), check=_below_500, paper_instances=lambda: [Instance("n = 3", {"n": 3})],
    strategy=lambda: _numbers(0, 1000), method="comparison", **NUMBERS,
)

CONTRADICTORY = Claim(
    id="planted-vacuous", where="planted", statement="if n > 5 and n < 3 then n = 4",
    hypotheses=(Hypothesis("n > 5", lambda n: n > 5), Hypothesis("n < 3", lambda n: n < 3)),
    check=lambda n: Outcome(Status.HOLDS if n == 4 else Status.REFUTED, "n"),
    paper_instances=lambda: [Instance("n = 4", {"n": 4})], strategy=lambda: _numbers(0, 10), method="comparison",
    **NUMBERS,
)


def _two_ways(n: int) -> Outcome:
    if n < 500:
        return Outcome(Status.HOLDS, f"n = {n}", margin=500 - n)
    kind = "far" if n >= 900 else "near"
    return Outcome(Status.REFUTED, f"n = {n} ({kind})", margin=500 - n, kind=kind)


TWO_KINDS = Claim(
    id="planted-two-kinds", where="planted", statement="every n in [0, 1000] is below 500",
    hypotheses=(), check=_two_ways, paper_instances=lambda: [], strategy=lambda: _numbers(0, 1000),
    method="comparison", failure_kinds=("far", "near"), **NUMBERS,
)


def test_planted_true_statement_holds_but_is_not_proved() -> None:
    v = run_claim(TEXTBOOK, examples=50, rng_seed=1)
    assert v.status is Status.HOLDS
    assert v.counterexample is None
    assert v.evidence["search"]["tried"] >= 50


def test_planted_false_variant_is_refuted_with_a_minimal_counterexample() -> None:
    v = run_claim(FALSE_VARIANT, examples=200, rng_seed=3)
    assert v.status is Status.REFUTED
    assert v.counterexample == {"n": 500}  # shrunk to the boundary, and re-checked
    assert "n = 500" in v.summary


def test_contradictory_hypotheses_are_vacuous() -> None:
    v = run_claim(CONTRADICTORY, examples=50, rng_seed=0)
    assert v.status is Status.VACUOUS
    assert v.evidence["search"]["hypotheses_failed"] == v.evidence["search"]["tried"]


def test_same_seed_same_verdict() -> None:
    a = run_claim(FALSE_VARIANT, examples=100, rng_seed=7).to_json()
    b = run_claim(FALSE_VARIANT, examples=100, rng_seed=7).to_json()
    a["evidence"].pop("seconds"), b["evidence"].pop("seconds")
    assert a == b


def test_each_failure_kind_is_shrunk_apart_and_the_strongest_reported_first() -> None:
    v = run_claim(TWO_KINDS, examples=300, rng_seed=0)
    assert v.status is Status.REFUTED
    found = {c["kind"]: c["case"] for c in v.evidence["counterexamples"]}
    assert found == {"far": {"n": 900}, "near": {"n": 500}}  # shrinking never crossed a kind
    assert v.evidence["counterexamples"][0]["kind"] == "far"
    assert v.counterexample == {"n": 900}


ODD = Hypothesis("n odd (the planted setting)", lambda n: n % 2 == 1)
IN_SETTING = Claim(
    id="planted-setting", where="planted", statement="every n in [0, 1000] is below 500",
    hypotheses=(), check=_below_500, paper_instances=lambda: [Instance("n = 600", {"n": 600})],
    strategy=lambda: _numbers(0, 1000), method="comparison", setting=(ODD,), **NUMBERS,
)


def test_a_counterexample_in_the_setting_is_listed_first_and_none_is_dropped() -> None:
    """Shrinking keeps in-setting apart (501, not the smaller 500 outside it); the out-of-setting ones stay
    listed after it, each saying which setting it is in; the printed one is in the setting."""
    v = run_claim(IN_SETTING, examples=300, rng_seed=0)
    assert v.status is Status.REFUTED
    listed = [(c["case"], c["setting"]) for c in v.evidence["counterexamples"]]
    assert listed[0] == ({"n": 501}, "in the text's setting")
    assert ({"n": 500}, "outside the text's setting: n odd (the planted setting)") in listed
    assert ({"n": 600}, "outside the text's setting: n odd (the planted setting)") in listed
    assert v.counterexample == {"n": 501} and "outside" not in v.summary
    assert v.evidence["setting"] == {"predicates": [ODD.name], "kinds_without_a_counterexample_in_it": []}


def test_without_a_counterexample_in_the_setting_the_verdict_says_so() -> None:
    never = Hypothesis("n > 5000 (unreachable)", lambda n: n > 5000)
    claim = Claim(id="planted-setting-never", where="planted", statement="every n in [0, 1000] is below 500",
                  hypotheses=(), check=_below_500, paper_instances=lambda: [], strategy=lambda: _numbers(0, 1000),
                  method="comparison", setting=(never,), **NUMBERS)
    v = run_claim(claim, examples=100, rng_seed=0)
    assert v.status is Status.REFUTED and v.counterexample == {"n": 500}
    assert v.evidence["setting"]["kinds_without_a_counterexample_in_it"] == ["refuted"]
    assert v.summary.endswith("[outside the text's setting: n > 5000 (unreachable)]")


def test_check_case_tells_the_setting_of_its_case() -> None:
    v = check_case(IN_SETTING, {"n": 700}, "n.toml")
    assert v.status is Status.REFUTED and v.evidence["setting"] == [{"predicate": ODD.name, "holds": False}]


def test_the_corpus_is_replayed_before_any_search(tmp_path) -> None:
    assert corpus.save("planted-false", {"n": 731}, "planted", root=tmp_path) is not None
    assert corpus.save("planted-false", {"n": 731}, "again", root=tmp_path) is None  # one file per case
    planted = Paper(id="planted", title="planted", catalogue=(FALSE_VARIANT.id,),
                    claims=lambda: {FALSE_VARIANT.id: FALSE_VARIANT}, corpus=tmp_path, validate=_numbers_schema)
    v = run_claim(FALSE_VARIANT, examples=0, rng_seed=0, paper=planted)
    assert v.status is Status.REFUTED
    assert v.evidence["counterexamples"][0]["source"].startswith("corpus: planted-false/")
    assert v.counterexample == {"n": 731}
    # a paper that keeps no corpus replays none (not the default paper's)
    bare = run_claim(FALSE_VARIANT, examples=0, rng_seed=0, paper=Paper("bare", "bare", (), dict))
    assert bare.status is Status.HOLDS and bare.evidence["corpus"] == []


def test_a_corpus_file_the_paper_rejects_is_an_error_naming_it(tmp_path) -> None:
    path = corpus.save("planted-false", {"n": 731}, "planted", root=tmp_path)
    path.write_text("m = 3\n")
    planted = Paper(id="planted", title="planted", catalogue=(FALSE_VARIANT.id,),
                    claims=lambda: {FALSE_VARIANT.id: FALSE_VARIANT}, corpus=tmp_path, validate=_numbers_schema)
    with pytest.raises(CaseError, match=f"^{path}: expected {{n = <integer>}}"):
        run_claim(FALSE_VARIANT, examples=0, paper=planted)


def test_a_strategy_that_draws_non_cases_is_named_with_its_claim() -> None:
    drifting = Claim(id="planted-drift", where="planted", statement="s", hypotheses=(),
                     check=lambda inst: Outcome(Status.HOLDS, "fine"), paper_instances=lambda: [],
                     strategy=lambda: st.just({"graph": {"edges": [[1, 2]]}}), method="none")
    with pytest.raises(CaseError) as err:  # the default paper's schema and prepare (CaseInstance.parse)
        run_claim(drifting, examples=5)
    text = str(err.value)
    assert text.startswith("claim 'planted-drift', its strategy: expected instances of paper 'mustafa-modares'")
    assert "agents: missing" in text and "\n" not in text
    numbers = Paper("numbers", "numbers", (), dict, validate=_numbers_schema)
    typed = Claim(id="planted-typed", where="planted", statement="s", hypotheses=(),
                  check=lambda n: Outcome(Status.HOLDS, "fine"), paper_instances=lambda: [],
                  strategy=lambda: st.just([1, 2]), method="none", prepare=lambda c: _reject(c))
    with pytest.raises(CaseError, match=r"^claim 'planted-typed', its strategy: .*found a draw they reject \(a list"):
        run_claim(typed, examples=5, paper=numbers)


def _reject(spec: object) -> int:
    raise CaseError("", f"expected a dict; found {spec!r}")


def test_check_case_reports_the_failing_hypothesis_and_skips_the_rest() -> None:
    v = check_case(CONTRADICTORY, {"n": 4}, "n4.toml")
    assert v.status is Status.VACUOUS
    assert [h["holds"] for h in v.evidence["hypotheses"]] == [False, None]
    refuted = check_case(FALSE_VARIANT, {"n": 600}, "n600.toml")
    assert refuted.status is Status.REFUTED and refuted.counterexample == {"n": 600}


def test_each_instance_is_typed_once_and_a_refutation_goes_back_through_to_case() -> None:
    typed: list[dict] = []

    def prepare(case: dict) -> int:
        typed.append(case)
        return int(case["n"])

    seen: list[int] = []
    claim = Claim(id="planted-typed", where="planted", statement="every n is below 500",
                  hypotheses=(Hypothesis("n >= 0", lambda n: seen.append(n) or n >= 0),
                              Hypothesis("n is even", lambda n: seen.append(n) or n % 2 == 0)),
                  check=_below_500, paper_instances=lambda: [Instance("n = 600", {"n": 600, "note": "as written"})],
                  strategy=None, method="comparison", prepare=prepare, to_case=lambda n: {"n": n, "typed": True})
    v = run_claim(claim, examples=0)
    # the paper instance, then its printed form in the confirmation: each typed once, as the campaign passes it on
    assert typed == [{"n": 600, "note": "as written"}, {"n": 600, "typed": True}]
    assert seen == [600, 600, 600, 600]  # both hypotheses, in order, on the instance and on its printed form
    assert v.status is Status.REFUTED and v.counterexample == {"n": 600, "typed": True}
    assert v.evidence["counterexamples"][0]["case"] == {"n": 600, "typed": True}
    odd = check_case(claim, {"n": 601}, "odd.toml")
    assert odd.status is Status.VACUOUS and odd.counterexample is None  # the second hypothesis fails


# ----------------------------------------------------------------- shards and pools (issue 12)
def test_the_shard_layout_depends_on_the_budget_and_the_seed_alone() -> None:
    from theorems import SHARD_EXAMPLES, shards

    assert shards(0, 5) == ()
    (only,) = shards(SHARD_EXAMPLES, 5)
    assert (only.index, only.examples, only.seed) == (0, SHARD_EXAMPLES, 5)  # one shard: the plain search
    layout = shards(2 * SHARD_EXAMPLES + 7, 5)
    assert [s.examples for s in layout] == [SHARD_EXAMPLES, SHARD_EXAMPLES, 7]
    assert layout[0].seed == 5 and len({s.seed for s in layout}) == 3
    assert layout == shards(2 * SHARD_EXAMPLES + 7, 5) and layout[1].seed != shards(2 * SHARD_EXAMPLES, 6)[1].seed


def test_a_sharded_search_lists_each_shards_counterexample_by_its_seed() -> None:
    from theorems import SHARD_EXAMPLES, shards

    v = run_claim(FALSE_VARIANT, examples=2 * SHARD_EXAMPLES, rng_seed=3)
    assert v.status is Status.REFUTED
    assert v.evidence["search"]["shards"] == 2
    sources = {c["source"] for c in v.evidence["counterexamples"]}
    assert sources <= {f"search (seed {s.seed})" for s in shards(2 * SHARD_EXAMPLES, 3)}
    assert all(c["case"] == {"n": 500} for c in v.evidence["counterexamples"])  # each shard shrinks to the boundary


@pytest.mark.slow
def test_a_process_pool_gives_the_verdicts_of_this_process(tmp_path) -> None:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from theorems import load_paper, run_claims

    paper = load_paper(planted_paper(tmp_path))
    claims = list(paper.claims().values())
    here = [without_seconds(v.to_json()) for v in run_claims(claims, examples=600, rng_seed=2, paper=paper)]
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        there = [without_seconds(v.to_json()) for v in run_claims(claims, examples=600, rng_seed=2, paper=paper, pool=pool)]
    assert there == here
    assert [v["status"] for v in here] == ["refuted", "holds"]
    assert here[1]["evidence"]["search"]["tried"] == 600


def test_a_paper_built_in_place_cannot_go_to_a_pool() -> None:
    from theorems import PaperError, paper_spec

    with pytest.raises(PaperError, match="built in place"):
        paper_spec(Paper("adhoc", "adhoc", (), dict))


def test_ctrl_c_keeps_the_shards_that_finished(monkeypatch) -> None:
    from theorems import SHARD_EXAMPLES, campaign

    real = campaign.search_shard

    def interrupted_on_the_second(claim, shard, paper=None):
        if shard.index == 1:
            raise KeyboardInterrupt
        return real(claim, shard, paper)

    monkeypatch.setattr(campaign, "search_shard", interrupted_on_the_second)
    (v,) = campaign.run_claims([FALSE_VARIANT], examples=3 * SHARD_EXAMPLES, rng_seed=3)
    assert v.evidence["search"]["interrupted"] == {"shards_done": 1, "shards": 3}
    assert v.summary.startswith("Interrupted (Ctrl-C) after 1 of 3 search shards")
    assert v.status is Status.REFUTED  # what the first shard found stands


def test_a_printed_case_of_the_same_identity_is_not_checked_twice() -> None:
    checks: list[int] = []

    def counted(n: int) -> Outcome:
        checks.append(n)
        return _below_500(n)

    paper = [Instance("n = 600", {"n": 600})]
    plain = Claim(id="planted-recheck", where="planted", statement="every n is below 500", hypotheses=(), check=counted,
                  paper_instances=lambda: paper, strategy=None, method="comparison", **NUMBERS)
    assert run_claim(plain, examples=0).status is Status.REFUTED
    assert checks == [600, 600]  # no identity: the printed case is checked again
    checks.clear()
    keyed = Claim(id="planted-recheck", where="planted", statement="every n is below 500", hypotheses=(), check=counted,
                  paper_instances=lambda: paper, strategy=None, method="comparison", identity=lambda n: n, **NUMBERS)
    v = run_claim(keyed, examples=0)
    assert v.status is Status.REFUTED and v.counterexample == {"n": 600} and checks == [600]
    checks.clear()
    rounded = Claim(id="planted-recheck", where="planted", statement="every n is below 500", hypotheses=(), check=counted,
                    paper_instances=lambda: paper, strategy=None, method="comparison", identity=lambda n: n,
                    prepare=lambda c: int(c["n"]), to_case=lambda n: {"n": n + 1})  # the printed case is another one
    assert run_claim(rounded, examples=0).status is Status.REFUTED and checks == [600, 601]


@pytest.mark.slow
def test_every_search_shard_is_submitted_before_the_known_cases(tmp_path) -> None:
    from theorems import load_paper, run_claims

    paper = load_paper(planted_paper(tmp_path))
    claims = list(paper.claims().values())
    pool = InlineExecutor()
    there = run_claims(claims, examples=600, rng_seed=2, paper=paper, pool=pool)
    assert pool.ran == ["_shard_task"] * 6 + ["_known_task"] * 2  # 3 shards of each claim, then what is known
    here = run_claims(claims, examples=600, rng_seed=2, paper=paper)
    assert [without_seconds(v.to_json()) for v in there] == [without_seconds(v.to_json()) for v in here]


def test_a_conclusion_that_presupposes_its_hypotheses_is_not_evaluated_outside_them() -> None:
    def needs_an_attack(case: dict) -> Outcome:
        return _below_500(case["attack"][0]["n"])  # reads what the hypothesis guarantees

    claim = Claim(id="planted-presupposes", where="planted", statement="an attack's n is below 500",
                  hypotheses=(Hypothesis("one attack", lambda case: len(case.get("attack", [])) == 1),),
                  check=needs_an_attack, paper_instances=lambda: [], strategy=None, method="comparison",
                  prepare=lambda c: c, to_case=lambda c: c)
    v = check_case(claim, {"attack": []}, "free.toml")
    assert v.status is Status.VACUOUS
    anyway = v.evidence["conclusion"]["conclusion_without_the_hypotheses"]
    assert anyway["status"] == "not evaluated" and "IndexError" in anyway["summary"]
    outside = check_case(claim, {"attack": [{"n": 600}, {"n": 1}]}, "two.toml")  # runs there: said as it is
    assert outside.status is Status.VACUOUS
    assert outside.evidence["conclusion"]["conclusion_without_the_hypotheses"]["status"] == "refuted"


def test_progress_counts_every_part_as_it_finishes_and_each_claim_is_reported_once(tmp_path) -> None:
    """With a pool the notes come from the futures' callbacks (every part once, whatever the order), without
    one in process; ``finished`` gets each verdict in catalogue order, both ways."""
    from theorems import load_paper, parts, run_claims

    paper = load_paper(planted_paper(tmp_path))
    claims = list(paper.claims().values())
    for pool in (InlineExecutor(), None):
        notes, closed = [], []
        verdicts = run_claims(claims, examples=600, rng_seed=2, paper=paper, pool=pool, progress=notes.append,
                              finished=closed.append)
        assert len(notes) == parts(claims, 600, 2) == 8
        assert sorted(n for n in notes if "known" in n) == sorted(f"{c.id}: known cases" for c in claims)
        assert [v.id for v in closed] == [c.id for c in claims] and closed == verdicts


def _fails(n: int) -> bool:
    raise ValueError(f"planted bug at {n}")


def _planted_error(**fields) -> Claim:
    base = {"id": "planted-error", "statement": "every n is below 500", "check": _below_500,
            "paper_instances": lambda: [Instance("n = 3", {"n": 3})], "strategy": lambda: _numbers(0, 1000), **NUMBERS}
    return Claim(**{**base, **fields})


@pytest.mark.parametrize(("fields", "phase"), [
    ({"prepare": lambda c: _fails(c["n"])}, "prepare"),
    ({"hypotheses": (Hypothesis("n even", _fails),)}, "hypothesis 'n even'"),
    ({"check": lambda n: Outcome(Status.HOLDS, "ok") if n < 3 else _fails(n)}, "check"),
    ({"to_case": lambda n: _fails(n), "paper_instances": lambda: [Instance("n = 600", {"n": 600})]}, "to_case"),
    ({"setting": (Hypothesis("n odd", _fails),), "paper_instances": lambda: [Instance("n = 600", {"n": 600})]}, "setting 'n odd'"),
    ({"paper_instances": lambda: _fails(0)}, "paper_instances"),
    ({"strategy": lambda: _fails(0)}, "strategy"),
    ({"strategy": lambda: st.integers(0, 9).map(lambda n: {"n": _fails(n)})}, "strategy"),
    ({"extra": lambda: [_fails(0)]}, "extra"),
    ({"aggregate": lambda outcomes: str(_fails(len(outcomes)))}, "aggregate"),
    ({"check": lambda n: Outcome(Status.PROVED, "ok"), "certificate": lambda n, o: _fails(n)}, "certificate"),
])
def test_an_exception_in_a_claims_own_code_names_the_claim_and_the_phase(fields: dict, phase: str) -> None:
    with pytest.raises(PaperCodeError) as info:
        run_claim(_planted_error(**fields), examples=20, rng_seed=0)
    error = info.value
    assert (error.claim, error.phase) == ("planted-error", phase)
    assert error.error.startswith("ValueError: planted bug at") and "in _fails" in error.trace
    assert error.trace.lstrip().startswith("Traceback") and "hypothesis/core.py" not in error.trace


def test_an_exception_in_a_search_beside_a_counterexample_is_raised_not_dropped() -> None:
    def check(n: int) -> Outcome:
        return _fails(n) if n == 7 else _below_500(n)

    with pytest.raises(PaperCodeError, match="claim 'planted-error', check: ValueError: planted bug at 7"):
        run_claim(_planted_error(check=check, strategy=lambda: st.sampled_from([7, 600]).map(lambda n: {"n": n})),
                  examples=20, rng_seed=0)


def test_check_case_names_the_phase_of_a_raising_hypothesis() -> None:
    claim = _planted_error(hypotheses=(Hypothesis("n even", _fails),))
    with pytest.raises(PaperCodeError, match="hypothesis 'n even'"):
        check_case(claim, {"n": 4}, "case.json")


def test_check_case_leaves_a_bad_case_files_case_error_to_the_user() -> None:
    from sim import CaseError

    def strict(case: dict) -> int:
        raise CaseError("n", f"expected an int; found {case['n']!r}")

    with pytest.raises(CaseError, match="n: expected an int"):
        check_case(_planted_error(prepare=strict), {"n": "x"}, "case.json")
    with pytest.raises(PaperCodeError, match="claim 'planted-error', prepare: CaseError"):
        run_claim(_planted_error(prepare=strict), examples=0)  # the paper's own instance: the paper's error


def test_in_process_the_parts_run_claim_by_claim_each_verdict_before_the_next_claims_parts(tmp_path) -> None:
    """With no pool the parts go to an :class:`InlineExecutor`: the same code, each claim's known cases, then its
    shards, then its verdict, before anything of the next claim runs."""
    from theorems import load_paper, run_claims

    paper = load_paper(planted_paper(tmp_path))
    claims = list(paper.claims().values())
    events: list[str] = []
    run_claims(claims, examples=600, rng_seed=2, paper=paper, progress=events.append,
               finished=lambda v: events.append(f"{v.id}: verdict"))
    assert events == [f"{c.id}: {part}" for c in claims
                      for part in ("known cases", "shard 1/3", "shard 2/3", "shard 3/3", "verdict")]


def test_a_printed_case_that_breaks_a_hypothesis_is_inconclusive_and_keeps_that_case() -> None:
    from theorems import confirm
    from theorems.claim import HYPOTHESES

    paper = [Instance("n = 600", {"n": 600})]
    rounded = Claim(id="planted-printed", where="planted", statement="every n other than 601 is below 500",
                    hypotheses=(Hypothesis("n is not 601", lambda n: n != 601),), check=_below_500,
                    paper_instances=lambda: paper, strategy=None, method="comparison",
                    prepare=lambda c: int(c["n"]), to_case=lambda n: {"n": n + 1})  # printed: 601
    found = _below_500(600)
    assert found.status is Status.REFUTED
    o = confirm(rounded, replace(found, case={"n": 601}))
    assert o.status is Status.INCONCLUSIVE and "breaks the hypothesis 'n is not 601'" in o.summary
    assert o.case == {"n": 601} and o.decided_by == HYPOTHESES and o.kind == "refuted"


def _parity(n: int) -> Outcome:
    return Outcome(Status.PROVED if n % 2 == 0 else Status.HOLDS if n % 3 == 0 else Status.REFUTED, f"n = {n}")


def _parity_witness(n: int, outcome: Outcome) -> Witness:
    return Witness(Kind.LEFT_NULL_VECTOR, {"n": n}, "planted", ({"step": "planted", "n": n},), outcome.status)


CERTIFIED = Claim(id="planted-certified", statement="n is even", check=_parity, certificate=_parity_witness,
                  paper_instances=lambda: [Instance(f"n = {n}", {"n": n}) for n in (2, 3, 5)], **NUMBERS)


def test_proved_and_refuted_instances_carry_their_certificate_documents() -> None:
    v = run_claim(CERTIFIED, examples=0, rng_seed=0)
    assert [(d["statement"]["instance"], d["verdict"]) for d in v.certificates] == [("n = 2", "proved"), ("n = 5", "refuted")]
    doc = v.certificates[0]
    assert doc["statement"] == {"kind": "left-null-vector", "id": "planted-certified", "paper": "mustafa-modares",
                                "instance": "n = 2", "reading": None}
    assert doc["case"] == {"n": 2} and doc["steps"] == [{"step": "planted", "n": 2}]
    assert "certificates" not in v.to_json()
    one = check_case(CERTIFIED, {"n": 4}, "four.toml")
    assert [d["statement"]["instance"] for d in one.certificates] == ["four.toml"]
    assert check_case(CERTIFIED, {"n": 3}, "three.toml").certificates == ()  # holds: no certificate
    assert run_claim(replace(CERTIFIED, certificate=None), examples=0, rng_seed=0).certificates == ()


def test_a_witness_that_shows_another_verdict_is_refused() -> None:
    lying = replace(CERTIFIED, certificate=lambda n, o: _parity_witness(n, Outcome(Status.REFUTED, "no")))
    with pytest.raises(PaperCodeError, match="certificate"):
        run_claim(lying, examples=0, rng_seed=0)
