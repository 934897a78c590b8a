"""checker.document: the document's shape, the order of its steps, the Result and its line, the
file reader."""

from __future__ import annotations

import copy
import json
from decimal import Decimal
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

import independent as ind
from checker.document import Result, Unreadable, check, check_file, load

VALID = ind.consensus(ind.SI, ("0.5",), "1", 3, ind.PATH3)


@pytest.mark.parametrize(("change", "reason"), [
    ({"format": "x"}, "format: expected 'dmas-verify certificate'"),
    ({"version": 2}, "version: expected 1"),
    ({"version": True}, "version: expected 1"),
    ({"statement": {**VALID["statement"], "kind": "lyapunov"}}, "statement.kind: expected one of consensus"),
    ({"statement": {**VALID["statement"], "id": 3}}, "statement: expected id a string"),
    ({"statement": {"kind": "consensus"}}, "statement: expected an object with the keys"),
    ({"verdict": "maybe"}, "verdict: expected one of proved"),
    ({"verdict": "holds"}, "a consensus certificate with steps proves or refutes"),
    ({"derived_by": {"BK": 1}}, "derived_by: expected an object of strings"),
    ({"method": None}, "method: expected a string"),
    ({"rests_on_engine": [""]}, "rests_on_engine: expected a list of non-empty strings"),
    ({"steps": [1]}, "steps: expected a list of objects"),
    ({"steps": []}, "nothing shows the verdict"),
    ({"extra": 1}, "unknown key 'extra'"),
])
def test_a_malformed_document_is_rejected_before_any_step(change: dict[str, Any], reason: str) -> None:
    result = check({**VALID, **change})
    assert (result.ok, result.failed_step) == (False, None) and reason in result.reason, result.reason
    assert result.line("c.json") == f"c.json: REJECTED (document): {result.reason}"


def test_missing_keys_and_non_objects() -> None:
    for key in VALID:
        assert f"missing key {key!r}" == check({k: v for k, v in VALID.items() if k != key}).reason
    assert check([VALID]).reason.startswith("expected a JSON object")  # type: ignore[arg-type]


@given(st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=5),
                    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner, max_size=3),
                    max_leaves=12))
def test_no_exception_escapes_on_any_json(value: Any) -> None:
    assert not check(value).ok
    assert not check({**VALID, "values": value}).ok or value == VALID["values"]
    assert not check({**VALID, "steps": [value] + VALID["steps"][1:]}).ok


def test_steps_in_order_and_the_verdict_they_give() -> None:
    steps = VALID["steps"]
    cases = [({"steps": steps[:3]}, 4, "schur-cohn", "the steps end here; expected a 'schur-cohn' step next"),
             ({"steps": [steps[1], steps[0], *steps[2:]]}, 1, "laplacian", "expected a 'laplacian' step; found 'deflation'"),
             ({"steps": [*steps, steps[-1]]}, 5, "schur-cohn", "a step after the conclusion"),
             ({"verdict": "refuted"}, 4, "schur-cohn", "the steps give 'proved'; the certificate says 'refuted'"),
             ({"case": {**VALID["case"], "gain": {**VALID["case"]["gain"], "c": Decimal(2)}}}, 0, "values-from-case",
              "values.c: expected 2")]
    for change, step, kind, reason in cases:
        result = check({**VALID, **change})
        assert (result.failed_step, result.failed_kind) == (step, kind) and reason in result.reason, result.reason
        assert result.line("c.json").startswith(f"c.json: REJECTED at step {step} ({kind}): ")


def test_a_certificate_resting_on_the_engine_says_so() -> None:
    rest = "per-mode ball enclosures of Lhat's spectrum (N = 10000 beyond the checker's whole-matrix limit)"
    big = {**VALID, "steps": [], "rests_on_engine": [rest], "verdict": "inconclusive"}
    result = check(big)
    assert (result.ok, result.complete, result.rests_on_engine) == (True, False, (rest,))
    assert result.line("c.json") == f"c.json: verified (consensus, inconclusive); incomplete, rests on the engine: {rest}"
    partial = check({**VALID, "steps": VALID["steps"][:1], "rests_on_engine": [rest]})
    assert partial.ok and not partial.complete
    assert not check({**big, "values": {**VALID["values"], "c": "2"}}).ok  # the values are still compared with the case


def test_the_result_of_a_complete_certificate_and_of_one_with_values_taken() -> None:
    result = check(VALID)
    assert result == Result(True, "consensus", "proved", None, "", True, True)
    assert result.line("c.json") == "c.json: verified (consensus, proved)"
    named = check(ind.consensus(ind.OSCILLATOR, ("0.2 0.5",), "0.65", 3, ind.PATH3, named=True))
    assert named.ok and not named.values_rederived and named.complete
    assert named.line("n.json") == ("n.json: verified (consensus, proved); values: taken from the engine "
                                    "(BK: DARE gain; edges: named graph 'random:3:1')")


def test_check_file_reads_the_cases_decimals_exactly(tmp_path: Path) -> None:
    doc = ind.consensus(ind.OSCILLATOR, ("0.2 0.5",), "0.65", 3, ind.BIPATH3)
    path = tmp_path / "c.json"
    path.write_text(json.dumps(doc, default=float))  # the case's decimals as JSON numbers (c: 0.65)
    assert load(path)["case"]["gain"]["c"] == Decimal("0.65")
    assert check_file(path).ok and check_file(str(path)).ok
    floats = json.loads(path.read_text())  # parsed without Decimal: 0.65 is read by its shortest form, the same
    assert check(floats).ok


@pytest.mark.parametrize("text", ["{", '{"a": 1, "a": 2}', '{"a": NaN}', "\xff"])
def test_an_unreadable_file_raises_one_line(tmp_path: Path, text: str) -> None:
    path = tmp_path / "bad.json"
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(Unreadable, match=r"^cannot read .*bad.json: ") as info:
        check_file(path)
    assert "\n" not in str(info.value) and isinstance(info.value, ValueError) and isinstance(info.value, OSError)
    with pytest.raises(Unreadable, match="No such file"):
        check_file(tmp_path / "missing.json")
    with pytest.raises(Unreadable):
        check_file(tmp_path)


def test_a_deep_copy_is_checked_the_same() -> None:
    assert check(copy.deepcopy(VALID)) == check(VALID)
