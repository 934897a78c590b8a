"""The campaign machinery on claims whose truth is known by construction."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from theorems import Claim, Hypothesis, Instance, Outcome, Paper, check_case, run_claim
from theorems import corpus
from verify import Status


def _trace_check(M: np.ndarray) -> Outcome:
    t = float(np.trace(M))
    return Outcome(Status.HOLDS if t >= 0 else Status.REFUTED, f"trace {t}", margin=t, case={"M": M.tolist()})


TEXTBOOK = Claim(
    id="planted-true", where="textbook", statement="a positive semidefinite matrix has a nonnegative trace",
    hypotheses=(Hypothesis("M = G^T G", lambda M: True),), check=_trace_check,
    paper_instances=lambda: [Instance("identity", np.eye(2))],
    strategy=lambda: st.lists(st.floats(-3, 3), min_size=4, max_size=4).map(
        lambda v: np.array(v).reshape(2, 2).T @ np.array(v).reshape(2, 2)),
    method="trace",
)


def _below_500(n: int) -> Outcome:
    return Outcome(Status.HOLDS if n < 500 else Status.REFUTED, f"n = {n}", margin=500 - n, case={"n": n})


FALSE_VARIANT = Claim(
    id="planted-false", where="planted", statement="every n in [0, 1000] is below 500",
    hypotheses=(), check=_below_500, paper_instances=lambda: [Instance("n = 3", 3)],
    strategy=lambda: st.integers(0, 1000), method="comparison", from_case=lambda c: int(c["n"]),
)

CONTRADICTORY = Claim(
    id="planted-vacuous", where="planted", statement="if n > 5 and n < 3 then n = 4",
    hypotheses=(Hypothesis("n > 5", lambda n: n > 5), Hypothesis("n < 3", lambda n: n < 3)),
    check=lambda n: Outcome(Status.HOLDS if n == 4 else Status.REFUTED, "n", case={"n": n}),
    paper_instances=lambda: [Instance("n = 4", 4)], strategy=lambda: st.integers(0, 10), method="comparison",
    from_case=lambda c: int(c["n"]),
)


def _two_ways(n: int) -> Outcome:
    if n < 500:
        return Outcome(Status.HOLDS, f"n = {n}", margin=500 - n, case={"n": n})
    kind = "far" if n >= 900 else "near"
    return Outcome(Status.REFUTED, f"n = {n} ({kind})", margin=500 - n, case={"n": n}, kind=kind)


TWO_KINDS = Claim(
    id="planted-two-kinds", where="planted", statement="every n in [0, 1000] is below 500",
    hypotheses=(), check=_two_ways, paper_instances=lambda: [], strategy=lambda: st.integers(0, 1000),
    method="comparison", from_case=lambda c: int(c["n"]), failure_kinds=("far", "near"),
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


def test_the_corpus_is_replayed_before_any_search(tmp_path) -> None:
    assert corpus.save("planted-false", {"n": 731}, "planted", root=tmp_path) is not None
    assert corpus.save("planted-false", {"n": 731}, "again", root=tmp_path) is None  # one file per case
    planted = Paper(id="planted", title="planted", catalogue=(FALSE_VARIANT.id,),
                    claims=lambda: {FALSE_VARIANT.id: FALSE_VARIANT}, corpus=tmp_path)
    v = run_claim(FALSE_VARIANT, examples=0, rng_seed=0, paper=planted)
    assert v.status is Status.REFUTED
    assert v.evidence["counterexamples"][0]["source"].startswith("corpus: planted-false/")
    assert v.counterexample == {"n": 731}
    # a paper that keeps no corpus replays none (not the default paper's)
    bare = run_claim(FALSE_VARIANT, examples=0, rng_seed=0, paper=Paper("bare", "bare", (), dict))
    assert bare.status is Status.HOLDS and bare.evidence["corpus"] == []


def test_check_case_reports_the_failing_hypothesis_and_skips_the_rest() -> None:
    v = check_case(CONTRADICTORY, {"n": 4}, "n4.toml")
    assert v.status is Status.VACUOUS
    assert [h["holds"] for h in v.evidence["hypotheses"]] == [False, None]
    refuted = check_case(FALSE_VARIANT, {"n": 600}, "n600.toml")
    assert refuted.status is Status.REFUTED and refuted.counterexample == {"n": 600}
