"""The mutation campaign: certificates built by the tests' own code (tests/checker/independent.py),
each mutated in every way listed below; the checker must reject every mutant whose claim is false,
decided independently (numpy eigenvalues with a margin, or the tests' own exact arithmetic).

Mutations: every number of ``values``, ``steps`` and the case perturbed (+1, -1, negated, doubled,
+1/7, zero, as a float, as a bool), each list of numbers shortened and lengthened, each step removed,
duplicated, swapped with the next or renamed, the Schur flag flipped, the verdict, kind, version and
format changed, every key of every object dropped, and the case and values edited together (c, an
edge weight, a gain) with the steps recomputed for the new design but the old verdict kept.
"""

from __future__ import annotations

import copy
from collections import Counter
from collections.abc import Iterator
from decimal import Decimal
from fractions import Fraction
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

import checker
import checker.steps
from independent import (BIPATH3, CYCLE4, DOUBLE, EXAMPLE1, OSCILLATOR, PATH3, SI, TREE4, TWO_ROOTS, consensus,
                         left_null, quadratic, true_certificate)

Path = tuple[Any, ...]

#: (model, K, c, agents, edges): Schur and not-Schur designs, each far from the unit circle (test_bases checks).
DESIGNS = [
    (SI, ("0.5",), "1", 3, PATH3),
    (SI, ("1.5",), "1.2", 4, CYCLE4),
    (SI, ("3",), "1", 3, BIPATH3),
    (SI, ("0.5",), "1", 3, TWO_ROOTS),
    (OSCILLATOR, ("0.2 0.5",), "0.65", 3, BIPATH3),
    (OSCILLATOR, ("0.2 0.5",), "0.65", 3, PATH3),
    (DOUBLE, ("0.3 0.9",), "0.5", 4, TREE4),
    (DOUBLE, ("2 2",), "1", 3, PATH3),
]


def bases() -> list[dict[str, Any]]:
    """The valid certificates the campaign mutates."""
    docs = [consensus(*d) for d in DESIGNS]
    docs.append(consensus(OSCILLATOR, ("0.2 0.5",), "0.65", 3, PATH3, named=True))
    docs += [left_null(4, EXAMPLE1), left_null(4, TREE4), left_null(3, BIPATH3, roots=False),
             left_null(4, TREE4, roots=False)]
    docs += [quadratic(3, PATH3), quadratic(4, CYCLE4), quadratic(3, BIPATH3), quadratic(4, TREE4)]
    return docs


BASES = bases()


def _get(doc: Any, path: Path) -> Any:
    for key in path:
        doc = doc[key]
    return doc


def _set(doc: dict[str, Any], path: Path, value: Any) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    _get(out, path[:-1])[path[-1]] = value
    return out


def _numbers(node: Any, path: Path = ()) -> Iterator[Path]:
    """Paths of every number (an int, an exact string, a case decimal) under ``node``."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _numbers(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _numbers(v, (*path, i))
    elif isinstance(node, (int, Decimal)) and not isinstance(node, bool):
        yield path
    elif isinstance(node, str):
        try:
            Fraction(node)
        except ValueError:
            return
        yield path


def _perturbed(value: Any) -> list[Any]:
    x = Fraction(value)
    new = [x + 1, x - 1, -x, 2 * x, x + Fraction(1, 7), Fraction(0)]
    if isinstance(value, Decimal):
        return [Decimal(int(y)) if y.denominator == 1 else Decimal(y.numerator) / Decimal(y.denominator) for y in new]
    if isinstance(value, int):
        return [int(y) for y in new if y.denominator == 1] + [float(x), True, str(x)]
    return [str(y) for y in new] + [float(x), True, None]


def _lists(node: Any, path: Path = ()) -> Iterator[Path]:
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _lists(v, (*path, k))
    elif isinstance(node, list):
        yield path
        for i, v in enumerate(node):
            yield from _lists(v, (*path, i))


def _objects(node: Any, path: Path = ()) -> Iterator[Path]:
    if isinstance(node, dict):
        yield path
        for k, v in node.items():
            yield from _objects(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _objects(v, (*path, i))


def _redesigned(doc: dict[str, Any], design: tuple[Any, ...]) -> Iterator[dict[str, Any]]:
    """The case and values edited together, steps recomputed, the old verdict kept."""
    model, K, c, n, edges = design
    w = [(j, i, "2.5") if e == 0 else (j, i, wt) for e, (j, i, wt) in enumerate(edges)]
    for new in (consensus(model, K, str(Decimal(c) * 3), n, edges), consensus(model, K, str(Decimal(c) / 4), n, edges),
                consensus(model, tuple(" ".join(str(Decimal(x) * 5) for x in k.split()) for k in K), c, n, edges),
                consensus(model, K, c, n, w)):
        yield {**new, "verdict": doc["verdict"]}


def mutants(doc: dict[str, Any]) -> Iterator[dict[str, Any]]:
    """Every mutation of one valid certificate."""
    for section in ("values", "steps", "case"):
        for path in _numbers(doc[section], (section,)):
            for value in _perturbed(_get(doc, path)):
                yield _set(doc, path, value)
    for section in ("values", "steps"):
        for path in _lists(doc[section], (section,)):
            items = _get(doc, path)
            if items:
                yield _set(doc, path, items[:-1])
                yield _set(doc, path, [*items, items[-1]])
                yield _set(doc, path, [items[0], *items])
    steps = doc["steps"]
    names = sorted({s["step"] for b in BASES for s in b["steps"]})
    for i in range(len(steps)):
        yield {**doc, "steps": steps[:i] + steps[i + 1:]}
        yield {**doc, "steps": steps[:i + 1] + steps[i:]}
        if i + 1 < len(steps):
            yield {**doc, "steps": steps[:i] + [steps[i + 1], steps[i]] + steps[i + 2:]}
        for name in names:
            if name != steps[i]["step"]:
                yield _set(doc, ("steps", i, "step"), name)
        if "schur" in steps[i]:
            yield _set(doc, ("steps", i, "schur"), not steps[i]["schur"])
    for verdict in ("proved", "refuted", "holds", "inconclusive", "vacuous", "PROVED", None):
        if verdict != doc["verdict"]:
            yield {**doc, "verdict": verdict}
    for kind in ("consensus", "left-null-vector", "quadratic-form", "lyapunov", None):
        if kind != doc["statement"]["kind"]:
            yield _set(doc, ("statement", "kind"), kind)
    for version in (2, 0, "1", 1.0, True, None):
        yield {**doc, "version": version}
    yield {**doc, "format": "dmas-verify certificate v1"}
    for path in _objects(doc):
        for key in _get(doc, path):
            smaller = copy.deepcopy(doc)
            del _get(smaller, path)[key]
            yield smaller
    design = next((d for d in DESIGNS if consensus(*d) == doc), None) if doc["statement"]["kind"] == "consensus" else None
    if design is not None:
        yield from _redesigned(doc, design)


def test_the_bases_are_true_and_verified_and_far_from_the_circle() -> None:
    for doc in BASES:
        assert true_certificate(doc), doc["statement"]
        result = checker.check(doc)
        assert result.ok and result.complete, result.line(doc["statement"]["instance"])
    verdicts = Counter((d["statement"]["kind"], d["verdict"]) for d in BASES)
    assert verdicts[("consensus", "proved")] >= 3 and verdicts[("consensus", "refuted")] >= 3, verdicts
    assert verdicts[("quadratic-form", "proved")] and verdicts[("quadratic-form", "refuted")], verdicts
    assert verdicts[("left-null-vector", "proved")] and verdicts[("left-null-vector", "refuted")], verdicts


def test_no_mutant_whose_claim_is_false_is_accepted(record_property: Any) -> None:
    counts: Counter[str] = Counter()
    false_accepted = []
    for doc in BASES:
        for mutant in mutants(doc):
            result = checker.check(mutant)
            if not result.ok:
                counts["rejected"] += 1
            elif true_certificate(mutant):
                counts["accepted-true"] += 1
            else:
                false_accepted.append((doc["statement"], result.line("mutant")))
    total = counts["rejected"] + counts["accepted-true"] + len(false_accepted)
    summary = f"{total} mutants: {counts['accepted-true']} accepted (true), {counts['rejected']} rejected, " \
              f"{len(false_accepted)} accepted false"
    record_property("mutation_campaign", summary)
    print(summary)
    assert total >= 1000, summary
    assert not false_accepted, f"{summary}; first: {false_accepted[0]}"
    assert counts["rejected"] > 0.8 * total and counts["accepted-true"] > 0, summary


@given(st.sampled_from(BASES), st.data())
def test_two_mutations_at_once_never_give_an_accepted_false_certificate(doc: dict[str, Any], data: st.DataObject) -> None:
    mutant = data.draw(st.sampled_from(list(mutants(doc))))
    try:
        again = list(mutants(mutant))
    except (KeyError, TypeError, AttributeError, IndexError):  # a dropped or retyped field: no second mutation
        again = []
    if again:
        mutant = data.draw(st.sampled_from(again))
    result = checker.check(mutant)
    assert not result.ok or true_certificate(mutant), result.line("mutant")


def test_the_campaign_has_teeth(monkeypatch: pytest.MonkeyPatch) -> None:
    """A checker that takes the Schur-Cohn conclusion on trust accepts false mutants, and the campaign sees them."""
    lax = tuple((name, (lambda state, record, verdict: verdict) if name == "schur-cohn" else step)
                for name, step in checker.steps.KINDS["consensus"]["proved"])
    monkeypatch.setitem(checker.steps.KINDS, "consensus", {"proved": lax, "refuted": lax})
    false = [m for doc in BASES[:4] for m in mutants(doc) if checker.check(m).ok and not true_certificate(m)]
    assert false and {m["verdict"] for m in false} <= {"proved", "refuted"}


@pytest.mark.parametrize("doc", BASES[:2], ids=["consensus-proved", "consensus-proved-cycle"])
def test_a_mutant_is_rejected_at_the_step_it_touches(doc: dict[str, Any]) -> None:
    result = checker.check(_set(doc, ("steps", 2, "coefficients", 0), "12345"))
    assert (result.ok, result.failed_step, result.failed_kind) == (False, 3, "charpoly")
    assert "coefficients[1]: expected" in result.reason
