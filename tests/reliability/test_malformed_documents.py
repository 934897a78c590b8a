"""Malformed case documents (issue 9): mutations of examples/ through the CLI entry point.

Each document is made by mutating an example (TOML, or its JSON translation): truncation,
byte flips, wrong types, huge numbers, NaN/inf, deep nesting, unknown keys, bad encodings.
Every one must end with exit 2 and exactly one ``dmas-verify: error:`` line (or exit 0 when
the mutation left a valid case), never a traceback, and write nothing beside the input.
"""

from __future__ import annotations

import json
import tomllib
from decimal import Decimal
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from case_files import CASE_FILES
from reports.cli import main

EXAMPLES = CASE_FILES
#: The health checks the document mutations suppress, each for its reason.
DOCUMENT_HEALTH_CHECKS = (
    HealthCheck.too_slow,  # each example runs the whole CLI on a document
    HealthCheck.function_scoped_fixture,  # capsys is function-scoped, but read afresh per example (readouterr empties it)
    HealthCheck.data_too_large,  # a mutated document is a large draw (whole files, deep nesting, huge numbers)
    HealthCheck.large_base_example,  # the smallest draw is still a whole example file
)
TEXTS = [p.read_text() for p in EXAMPLES]
pytestmark = pytest.mark.slow  # hundreds of documents through the whole CLI


def _json(text: str) -> str:
    return json.dumps(tomllib.loads(text, parse_float=Decimal), default=float)


BAD_VALUES = ["[]", "{}", '"x"', "true", "1e400", "-1e999999999", "1e-999999999", "nan", "inf", "-inf",
              "9" * 5000, "0", "-1", "1.5", "[[1.0, 2.0]]", "[" * 200 + "]" * 200]


def _mutate(data: st.DataObject, part: int | None = None) -> tuple[bytes, str]:
    """A malformed document and its format; ``part`` (0..3) picks a quarter of the examples and classes."""
    texts = TEXTS if part is None else TEXTS[part % len(TEXTS)::4]
    text = data.draw(st.sampled_from(texts))
    fmt = data.draw(st.sampled_from(["toml", "json"]))
    doc = _json(text) if fmt == "json" else text
    kind = data.draw(st.sampled_from(["truncate", "flip", "value", "unknown", "nest", "encoding"]))
    raw = doc.encode()
    if kind == "truncate":
        raw = raw[: data.draw(st.integers(0, len(raw) - 1))]
    elif kind == "flip":
        for _ in range(data.draw(st.integers(1, 4))):
            i = data.draw(st.integers(0, len(raw) - 1))
            raw = raw[:i] + bytes([data.draw(st.integers(0, 255))]) + raw[i + 1:]
    elif kind == "value":
        lines = doc.splitlines()
        spots = [i for i, line in enumerate(lines) if ("=" in line if fmt == "toml" else ":" in line)] or [0]
        bad = data.draw(st.sampled_from(BAD_VALUES))
        if fmt == "toml":
            i = data.draw(st.sampled_from(spots))
            key = lines[i].split("=")[0]
            lines[i] = f"{key}= {bad}"
            raw = "\n".join(lines).encode()
        else:
            spec = json.loads(doc)
            section = data.draw(st.sampled_from(sorted(k for k, v in spec.items() if isinstance(v, dict)) or [""]))
            target = spec.get(section, spec)
            key = data.draw(st.sampled_from(sorted(target) or ["x"]))
            target[key] = "__BAD__"
            raw = json.dumps(spec).replace('"__BAD__"', {"nan": "NaN", "inf": "Infinity", "-inf": "-Infinity",
                                                          "true": "true"}.get(bad, bad)).encode()
    elif kind == "unknown":
        raw = (doc + ("\n[bogus]\nx = 1\n" if fmt == "toml" else "")).encode() if fmt == "toml" else \
            json.dumps({**json.loads(doc), "bogus": 1}).encode()
    elif kind == "nest":
        depth = data.draw(st.sampled_from([40, 5000]))
        raw = ((doc + f"\n[zz]\nv = {'[' * depth}{']' * depth}\n") if fmt == "toml"
               else "[" * depth + doc + "]" * depth).encode()
    else:
        raw = data.draw(st.sampled_from([b"\xff", b"\xff\xfe", "# é\n".encode("latin-1")])) + raw
        if data.draw(st.booleans()):
            raw = doc.encode("utf-16")
    return raw, fmt


def _check(tmp_path: Path, raw: bytes, fmt: str, command: str, capsys: pytest.CaptureFixture[str]) -> None:
    case = tmp_path / f"case.{fmt}"
    case.write_bytes(raw)
    status = main([command, str(case)])
    out, err = capsys.readouterr()
    assert "Traceback" not in err and "Traceback" not in out
    assert sorted(p.name for p in tmp_path.iterdir()) == [case.name]
    if status == 0:
        return
    assert status == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dmas-verify: error:"), err


@pytest.mark.parametrize("part", range(4))
@settings(max_examples=500, derandomize=True, deadline=None, suppress_health_check=DOCUMENT_HEALTH_CHECKS)
@given(data=st.data())
def test_simulate_gives_one_line_errors_on_malformed_documents(part: int, data: st.DataObject, tmp_path_factory: pytest.TempPathFactory,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    raw, fmt = _mutate(data, part)
    _check(tmp_path_factory.mktemp("doc"), raw, fmt, "simulate", capsys)


@settings(max_examples=150, derandomize=True, deadline=None, suppress_health_check=DOCUMENT_HEALTH_CHECKS)
@given(data=st.data())
def test_certify_gives_one_line_errors_on_malformed_documents(data: st.DataObject, tmp_path_factory: pytest.TempPathFactory,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    raw, fmt = _mutate(data)
    _check(tmp_path_factory.mktemp("doc"), raw, fmt, "certify", capsys)
