"""checker/schema.json: a valid JSON Schema (draft 2020-12) of the version-1 document that admits every
valid certificate, and never admits less than the checker (whatever it refuses, the checker rejects)."""

from __future__ import annotations

import json
from decimal import Decimal
from pathlib import Path
from typing import Any

import jsonschema
import pytest

import checker
from checker import check
from test_mutations import BASES, mutants

SCHEMA = json.loads((Path(checker.__file__).parent / "schema.json").read_text())
VALIDATOR = jsonschema.Draft202012Validator(SCHEMA)


def _json(doc: Any) -> str:
    return json.dumps(doc, default=lambda d: float(d) if isinstance(d, Decimal) else str(d))


def _schema_valid(doc: Any) -> bool:
    return bool(VALIDATOR.is_valid(json.loads(_json(doc))))


def test_the_schema_is_a_valid_draft_2020_12_schema_and_admits_every_valid_certificate() -> None:
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    assert SCHEMA["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    for doc in BASES:
        assert _schema_valid(doc), doc["statement"]


@pytest.mark.slow
def test_whatever_the_schema_refuses_the_checker_rejects() -> None:
    refused = 0
    for doc in (BASES[0], BASES[3], BASES[8], BASES[9], BASES[13], BASES[14]):  # each kind, each verdict, a named case
        for mutant in mutants(doc):
            if not _schema_valid(mutant):
                refused += 1
                assert not check(mutant).ok, check(mutant).line("mutant")
    assert refused > 100


@pytest.mark.parametrize("change", [{"version": 2}, {"verdict": "maybe"}, {"values": {"edges": [], "agents": 0}},
                                    {"steps": [{"step": "laplacian", "Lhat": [[0.5]]}]},
                                    {"steps": [{"step": "eigenvalues", "z": ["1"]}]},
                                    {"statement": {"kind": "consensus"}}])
def test_a_few_malformed_documents_both_refuse(change: dict[str, Any]) -> None:
    doc = {**BASES[0], **change}
    assert not _schema_valid(doc) and not check(doc).ok
