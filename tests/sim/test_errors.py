"""sim/errors.py: CaseError, the one error class of the simulator layer.

Its text is ``"field: message"`` (the field first, so every error names it; the message
alone when there is no field), it is a ValueError (callers that catch bad input as
ValueError catch it), :meth:`CaseError.within` prefixes the field path, and it survives
pickling and copying (an error raised in a worker process must reach the caller).
"""

from __future__ import annotations

import copy
import pickle
import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sim import CaseError

names = st.from_regex(r"[a-z][a-z0-9_]{0,6}", fullmatch=True)
paths = st.lists(st.one_of(names, st.integers(1, 99).map(lambda i: f"[{i}]")), min_size=1, max_size=4).map(
    lambda parts: parts[0] + "".join(p if p.startswith("[") else "." + p for p in parts[1:])
)
messages = st.text(st.characters(blacklist_categories=("Cs",)), min_size=1, max_size=40)


@given(field=paths, message=messages)
def test_the_text_is_the_field_then_the_message(field: str, message: str) -> None:
    err = CaseError(field, message)
    assert str(err) == f"{field}: {message}"
    assert (err.field, err.message) == (field, message)
    with pytest.raises(ValueError, match="^" + re.escape(f"{field}: ")):
        raise err


def test_without_a_field_the_text_is_the_message() -> None:
    assert str(CaseError("", "expected a case")) == "expected a case"


@pytest.mark.parametrize(
    ("field", "prefix", "expected"),
    [
        ("agent", "attack[2]", "attack[2].agent"),
        ("[1][2]", "gain.K", "gain.K[1][2]"),
        ("[3].agent", "attack", "attack[3].agent"),
        ("", "run.x0", "run.x0"),
        ("signal", "", "signal"),
    ],
)
def test_within_prefixes_the_field_path(field: str, prefix: str, expected: str) -> None:
    err = CaseError(field, "bad").within(prefix)
    assert err.field == expected and err.message == "bad"
    assert str(err) == f"{expected}: bad"


@given(field=paths, outer=names, inner=names, message=messages)
def test_within_composes_and_keeps_the_message(field: str, outer: str, inner: str, message: str) -> None:
    err = CaseError(field, message)
    nested = err.within(inner).within(outer)
    assert nested.field == err.within(f"{outer}.{inner}").field
    assert nested.field.endswith(field) and nested.message == message
    assert isinstance(nested, CaseError) and err.field == field  # the original is unchanged


def test_a_case_error_survives_pickling_and_copying() -> None:
    err = CaseError("attack[1].agent", "expected an agent number in 1..5; found 9")
    for clone in (pickle.loads(pickle.dumps(err)), copy.copy(err)):
        assert (clone.field, clone.message, str(clone)) == (err.field, err.message, str(err))
