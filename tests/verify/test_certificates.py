"""verify.certificates: exact, float-free, deterministic certificate documents; the consensus
certificate's polynomial agrees with an independent float eigenvalue picture."""

from __future__ import annotations

import json
import re
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from flint import fmpq, fmpq_mat
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from case_files import EXAMPLES
from sim import Case, load_case
from sim.graph import Digraph
from theorems import strategies
from verify import Status
from verify.attacks import exact_left_null_vector
from verify.certificates import (
    FORMAT,
    MAX_WHOLE_STATES,
    VERSION,
    CertificateError,
    Kind,
    consensus_witness,
    document,
    edges,
    exact_only,
    file_name,
    is_complete,
    left_null_vector_witness,
    quadratic_form_witness,
    schur_cohn,
    slug,
    to_bytes,
)
from verify.certify import certify
from verify.exact import to_float
from verify.spectrum import exact_normalized_laplacian


def _floats(value: Any, where: str = "") -> list[str]:
    """Every place a float sits in a JSON value (an independent walk, not exact_only)."""
    if isinstance(value, float):
        return [where]
    if isinstance(value, dict):
        return [w for k, v in value.items() for w in _floats(v, f"{where}.{k}")]
    if isinstance(value, list):
        return [w for i, v in enumerate(value) for w in _floats(v, f"{where}[{i}]")]
    return []


def _case(spec: dict[str, Any]) -> Case:
    return Case.from_dict(spec)


def _integrators(edge_list: list[list[Any]], c: float, K: float = 1.0) -> Case:
    return _case({"agents": {"model": "single-integrator"}, "graph": {"edges": edge_list},
                  "gain": {"K": [[K]], "c": c}})


# --- Schur-Cohn --------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(st.lists(st.fractions(min_value=-2, max_value=2, max_denominator=8), min_size=1, max_size=6))
def test_schur_cohn_agrees_with_the_roots_away_from_the_circle(lower: list[Fraction]) -> None:
    coeffs = [fmpq(x.numerator, x.denominator) for x in lower] + [fmpq(1)]  # monic
    roots = np.roots([float(x) for x in reversed(lower + [Fraction(1)])])
    top = max(abs(roots)) if len(roots) else 0.0
    assume(abs(top - 1) > 1e-6)
    schur, reflections = schur_cohn(coeffs)
    assert schur == (top < 1)
    assert len(reflections) <= len(lower)
    assert all(abs(k) < 1 for k in reflections[:-1])
    assert schur == all(abs(k) < 1 for k in reflections)


def test_schur_cohn_stops_at_the_first_reflection_outside_and_refuses_a_zero_lead() -> None:
    assert schur_cohn([fmpq(2), fmpq(0), fmpq(1)]) == (False, [fmpq(2)])  # z^2 + 2: roots of modulus sqrt 2
    assert schur_cohn([fmpq(-1), fmpq(1)]) == (False, [fmpq(-1)])  # z - 1: a root on the circle
    assert schur_cohn([fmpq(1, 4), fmpq(1)]) == (True, [fmpq(1, 4)])
    with pytest.raises(ValueError, match="nonzero leading coefficient"):
        schur_cohn([fmpq(1), fmpq(0)])


# --- consensus ------------------------------------------------------------------------------------


def test_example_1_certificate_is_complete_exact_and_proved() -> None:
    case = load_case(EXAMPLES / "example-1.toml")
    w = consensus_witness(case)
    assert w.kind is Kind.CONSENSUS and w.shows is Status.PROVED and w.complete
    assert [s["step"] for s in w.steps] == ["laplacian", "deflation", "charpoly", "schur-cohn"]
    assert w.values["edges"] == [[1, 2, "1"], [1, 4, "1"], [2, 1, "1"], [2, 3, "1"]]  # [from, to, weight]
    assert w.values["agents"] == 4 and w.values["c"] == "1"
    assert set(w.derived_by) == {"A", "BK", "edges"}  # named model and graph
    charpoly = w.steps[2]["coefficients"]
    assert len(charpoly) == 3 * 1 + 1 and charpoly[-1] == "1"  # monic of degree (N - 1) n
    verdict = next(v for v in certify(case) if v.id == "consensus")
    doc = document(w, "consensus", verdict.status, case.spec, "examples/example-1.toml")
    assert doc["format"] == FORMAT and doc["version"] == VERSION and doc["verdict"] == "proved"
    assert list(doc) == ["format", "version", "statement", "verdict", "case", "values", "derived_by", "method",
                         "steps", "rests_on_engine"]
    assert _floats(doc["values"]) == [] and _floats(doc["steps"]) == []
    assert is_complete(doc)
    assert file_name(doc) == "consensus--examples-example-1-toml.json"


def test_a_dare_gain_is_derived_by_the_engine_and_a_bad_c_is_refuted() -> None:
    spec = {"agents": {"model": "oscillator"}, "graph": {"edges": [[2, 1], [2, 3], [3, 4], [4, 5]]},
            "gain": {"Q": "identity", "R": "identity", "c": 7.0}}
    case = _case(spec)
    w = consensus_witness(case)
    assert w.shows is Status.REFUTED and abs(Fraction(w.steps[-1]["reflection"][-1])) >= 1
    assert "DARE" in w.derived_by["BK"] and "edges" not in w.derived_by  # edges as written
    verdict = next(v for v in certify(case) if v.id == "consensus")
    assert verdict.status is Status.REFUTED
    assert document(w, "consensus", verdict.status, spec, "bad-c.toml")["verdict"] == "refuted"


def _disagreement_float(case: Case) -> np.ndarray:
    """I kron A - c Ltilde kron BK in floats, Ltilde by its own slicing (independent of verify.systems)."""
    L = to_float(exact_normalized_laplacian(case.graph))
    Lt = L[1:, 1:] - np.outer(np.ones(case.graph.n - 1), L[0, 1:])
    A, B, K = case.model.A, case.model.B, case.design.K
    return np.kron(np.eye(case.graph.n - 1), A) - case.design.c * np.kron(Lt, B @ K)


@settings(max_examples=25, deadline=None)
@given(strategies.digraphs(min_agents=2, max_agents=5), st.fractions(min_value=Fraction(1, 10), max_value=3,
                                                                     max_denominator=10))
def test_the_charpoly_and_the_reflections_agree_with_numpys_eigenvalues(g: Digraph, c: Fraction) -> None:
    case = _case({"agents": {"model": "single-integrator"}, "graph": {"edges": g.edges(), "agents": g.n},
                  "gain": {"K": [[1.0]], "c": float(c)}})
    w = consensus_witness(case)
    M = _disagreement_float(case)
    eig = np.linalg.eigvals(M)
    coeffs = [float(Fraction(x)) for x in w.steps[2]["coefficients"]]
    assert np.allclose(np.poly(M)[::-1], coeffs, atol=1e-8)  # the same characteristic polynomial
    top = float(np.max(np.abs(eig)))
    assume(abs(top - 1) > 1e-6)
    assert w.steps[3]["schur"] == (top < 1)
    assert w.shows is (Status.PROVED if top < 1 else Status.REFUTED)


def test_beyond_the_whole_matrix_limit_and_with_a_leader_the_decision_rests_on_the_engine() -> None:
    n_agents = MAX_WHOLE_STATES + 2
    ring = [[i, i % n_agents + 1] for i in range(1, n_agents + 1)]
    w = consensus_witness(_integrators(ring, 0.5))
    assert w.steps == () and w.shows is None and not w.complete
    assert f"(N - 1) n = {n_agents - 1}" in w.rests_on_engine[0]
    led = _case({"agents": {"model": "single-integrator"}, "graph": {"edges": [[1, 2]]}, "gain": {"K": [[1.0]], "c": 0.5},
                 "leader": {"listeners": [1], "K0": [[0.5]]}})
    w = consensus_witness(led)
    assert w.steps == () and "leader" in w.rests_on_engine[0]
    doc = document(w, "consensus", Status.PROVED, led.spec, "led.toml")  # no steps: nothing to contradict
    assert not is_complete(doc) and doc["rests_on_engine"] == list(w.rests_on_engine)


def test_a_witness_past_the_digit_cap_carries_no_steps(monkeypatch: pytest.MonkeyPatch) -> None:
    import verify.certificates as certificates

    case = load_case(EXAMPLES / "example-1.toml")
    assert consensus_witness(case).complete
    monkeypatch.setattr(certificates, "MAX_WITNESS_DIGITS", 10)
    w = consensus_witness(case)
    assert w.steps == () and w.shows is None and "digits, beyond 10" in w.rests_on_engine[0]


def test_document_refuses_another_verdict_than_the_steps_show_and_undecided_verdicts() -> None:
    case = load_case(EXAMPLES / "example-1.toml")
    w = consensus_witness(case)
    with pytest.raises(CertificateError, match="steps of the certificate show proved"):
        document(w, "consensus", Status.REFUTED, case.spec, "x")
    with pytest.raises(CertificateError, match="expected proved or refuted"):
        document(w, "consensus", Status.INCONCLUSIVE, case.spec, "x")


def test_exact_weights_and_the_case_as_written() -> None:
    spec = {"agents": {"model": "single-integrator"}, "graph": {"edges": [[1, 2, Fraction(1, 3)], [2, 1, Decimal("0.25")]]},
            "gain": {"K": [[1.0]], "c": 0.5}}
    case = _case(spec)
    assert edges(case.graph) == [[1, 2, "1/3"], [2, 1, "1/4"]]
    doc = document(consensus_witness(case), "consensus", Status.PROVED, spec, "w.toml")
    assert doc["case"]["graph"]["edges"] == [[1, 2, "1/3"], [2, 1, 0.25]]  # the user's numbers, as written


# --- exactness and bytes -------------------------------------------------------------------------------


def test_exact_only_finds_a_float_anywhere() -> None:
    exact_only({"a": [["1/2", 3]], "b": True, "c": None})
    with pytest.raises(CertificateError, match=r"values\.a\[0\]\[1\]: .*float 0\.5"):
        exact_only({"a": [["1/2", 0.5]]}, "values")
    with pytest.raises(CertificateError, match="found Fraction"):
        exact_only([Fraction(1, 2)])


def test_the_same_certificate_gives_the_same_bytes() -> None:
    case = load_case(EXAMPLES / "example-1.toml")
    one = to_bytes(document(consensus_witness(case), "consensus", Status.PROVED, case.spec, "e.toml"))
    again = load_case(EXAMPLES / "example-1.toml")
    two = to_bytes(document(consensus_witness(again), "consensus", Status.PROVED, again.spec, "e.toml"))
    assert one == two and one.endswith(b"\n")
    assert json.loads(one)["statement"]["instance"] == "e.toml"


@given(st.text(max_size=40))
def test_slugs_are_lowercase_letters_digits_and_dashes(text: str) -> None:
    s = slug(text)
    assert s and all(ch in "abcdefghijklmnopqrstuvwxyz0123456789-" for ch in s)
    assert not s.startswith("-") and "--" not in s


# --- left null vector and quadratic form ---------------------------------------------------------------


@settings(max_examples=20, deadline=None)
@given(strategies.digraphs(min_agents=2, max_agents=6))
def test_left_null_vector_witness_of_the_engines_r_is_proved_and_exact(g: Digraph) -> None:
    spec = {"graph": {"edges": g.edges(), "agents": g.n}}
    w = left_null_vector_witness(g, exact_left_null_vector(g), spec)
    assert w.shows is Status.PROVED and w.derived_by == {}
    step = w.steps[1]
    r = [Fraction(x) for x in step["r"]]
    L = exact_normalized_laplacian(g)
    assert sum(r) == 1
    assert all(sum(r[i] * Fraction(str(L[i, j])) for i in range(g.n)) == 0 for j in range(g.n))
    assert sorted(step["positive"] + step["zero"]) == list(range(1, g.n + 1))
    assert _floats(w.values) == [] and _floats(list(w.steps)) == []


def test_a_wrong_left_null_vector_shows_refuted() -> None:
    g = _integrators([[1, 2], [2, 1]], 1.0).graph
    w = left_null_vector_witness(g, [fmpq(1), fmpq(0)], {"graph": {"edges": [[1, 2], [2, 1]]}})
    assert w.shows is Status.REFUTED


def test_quadratic_form_witness_has_the_exact_value() -> None:
    g = _integrators([[1, 2]], 1.0).graph  # agent 2 listens to agent 1
    w = quadratic_form_witness(g, [fmpq(-1), fmpq(-2, 9)], {"graph": {"edges": [[1, 2]]}})
    assert w.steps[1] == {"step": "witness", "x": ["-1", "-2/9"], "value": "35/108"}
    assert w.shows is Status.REFUTED and w.reading is not None
    assert quadratic_form_witness(g, [fmpq(1), fmpq(1)], {}).shows is None  # x^T M x = 0: shows nothing
    none = quadratic_form_witness(g, None, {})
    assert none.steps == () and not none.complete
    lhat = fmpq_mat([[0, 0], [fmpq(-1, 2), fmpq(1, 2)]])
    assert exact_normalized_laplacian(g) == lhat


# --- the checker's JSON Schema (checker/schema.json, written on the checker's side) -----------------

SCHEMA = Path(__file__).resolve().parents[2] / "checker" / "schema.json"


def _schema_errors(value: Any, schema: dict[str, Any], root: dict[str, Any], where: str = "$") -> list[str]:
    """A tiny validator for the JSON Schema keywords a certificate schema uses (no jsonschema dependency)."""
    if "$ref" in schema:
        target: Any = root
        for part in schema["$ref"].removeprefix("#/").split("/"):
            target = target[part]
        return _schema_errors(value, target, root, where)
    errors: list[str] = []
    kinds = {"object": dict, "array": list, "string": str, "boolean": bool, "null": type(None)}
    if "type" in schema:
        wanted = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        ok = any((t == "integer" and isinstance(value, int) and not isinstance(value, bool))
                 or (t == "number" and isinstance(value, (int, float)) and not isinstance(value, bool))
                 or (t in kinds and isinstance(value, kinds[t]) and not (t != "boolean" and isinstance(value, bool)))
                 for t in wanted)
        if not ok:
            return [f"{where}: expected {wanted}; found {type(value).__name__}"]
    if "const" in schema and value != schema["const"]:
        errors.append(f"{where}: expected {schema['const']!r}")
    if "enum" in schema and value not in schema["enum"]:
        errors.append(f"{where}: expected one of {schema['enum']}")
    if isinstance(value, str) and len(value) < schema.get("minLength", 0):
        errors.append(f"{where}: shorter than {schema['minLength']}")
    if "pattern" in schema and isinstance(value, str) and not re.search(schema["pattern"], value):
        errors.append(f"{where}: {value!r} does not match {schema['pattern']}")
    if isinstance(value, dict):
        errors += [f"{where}: missing {k}" for k in schema.get("required", []) if k not in value]
        props = schema.get("properties", {})
        for k, v in value.items():
            if k in props:
                errors += _schema_errors(v, props[k], root, f"{where}.{k}")
            elif isinstance(schema.get("additionalProperties"), dict):
                errors += _schema_errors(v, schema["additionalProperties"], root, f"{where}.{k}")
            elif schema.get("additionalProperties") is False:
                errors.append(f"{where}: unexpected {k}")
    if isinstance(value, list):
        if not schema.get("minItems", 0) <= len(value) <= schema.get("maxItems", len(value)):
            errors.append(f"{where}: {len(value)} items, outside [{schema.get('minItems', 0)}, {schema.get('maxItems')}]")
        if isinstance(schema.get("items"), dict):
            for i, v in enumerate(value):
                errors += _schema_errors(v, schema["items"], root, f"{where}[{i}]")
    for key in ("oneOf", "anyOf"):
        if key in schema:
            passing = [s for s in schema[key] if not _schema_errors(value, s, root, where)]
            if not passing or (key == "oneOf" and len(passing) > 1):
                errors.append(f"{where}: {key} not met")
    for sub in schema.get("allOf", []):
        errors += _schema_errors(value, sub, root, where)
    return errors


def test_the_tiny_schema_validator_finds_what_it_should() -> None:
    schema = {"type": "object", "required": ["a"], "properties": {"a": {"type": "array", "items": {"type": "string",
                                                                                                   "pattern": "^-?[0-9]+(/[0-9]+)?$"}}}}
    assert _schema_errors({"a": ["1/2", "3"]}, schema, schema) == []
    assert _schema_errors({"a": ["1/2", 0.5]}, schema, schema) and _schema_errors({}, schema, schema)


@pytest.mark.skipif(not SCHEMA.is_file(), reason="checker/schema.json is written on the checker's side (its own branch)")
def test_every_kind_of_certificate_meets_the_checkers_schema() -> None:
    schema = json.loads(SCHEMA.read_text())
    case = load_case(EXAMPLES / "example-1.toml")
    g = _integrators([[1, 2]], 1.0).graph
    spec = {"agents": {"model": "single-integrator"}, "graph": {"edges": [[1, 2]]}, "gain": {"K": [[1.0]], "c": 1.0}}
    docs = [document(consensus_witness(case), "consensus", Status.PROVED, case.spec, "example-1.toml"),
            document(left_null_vector_witness(g, exact_left_null_vector(g), spec), "lemma-1", Status.PROVED, spec, "g", "p"),
            document(quadratic_form_witness(g, [fmpq(-1), fmpq(-2, 9)], spec), "lemma-2", Status.REFUTED, spec, "g", "p")]
    for doc in docs:
        assert _schema_errors(json.loads(to_bytes(doc)), schema, schema) == [], file_name(doc)
