"""theorems.paper_code: a paper's own exception named by claim and phase, its traceback as text, fit to leave a worker."""

from __future__ import annotations

import pickle

import pytest

from theorems.paper_code import ClaimPhase, PaperCodeError, call, portable_errors


def _users_check(n: int) -> int:
    return 12 // n  # the line the traceback names


def test_call_returns_the_value_or_names_the_claim_the_phase_and_the_raising_line() -> None:
    assert call("divides", ClaimPhase.CHECK, _users_check, 4) == 3
    with pytest.raises(PaperCodeError) as info:
        call("divides", ClaimPhase.CHECK, _users_check, 0)
    error = info.value
    assert (error.claim, error.phase, error.error) == ("divides", "check", "ZeroDivisionError: integer division or modulo by zero")
    assert str(error) == "claim 'divides', check: ZeroDivisionError: integer division or modulo by zero"
    assert f'File "{__file__}"' in error.trace and "in _users_check" in error.trace and "return 12 // n" in error.trace
    assert "in call" not in error.trace  # from the call into the paper's code down
    assert isinstance(error.__cause__, ZeroDivisionError)


def test_a_predicate_is_named_and_the_loader_has_no_claim() -> None:
    with pytest.raises(PaperCodeError, match=r"^claim 'c', hypothesis 'n > 0': KeyError: 'n'$"):
        call("c", ClaimPhase.HYPOTHESIS, lambda case: case["n"] > 0, {}, part="n > 0")
    with pytest.raises(PaperCodeError, match=r"^claims\(\) loader: RuntimeError$"):
        call("", ClaimPhase.CLAIMS, lambda: (_ for _ in ()).throw(RuntimeError()))


def test_a_nested_error_keeps_the_innermost_phase_and_ctrl_c_passes() -> None:
    def outer() -> None:
        call("c", ClaimPhase.PREPARE, _users_check, 0)

    with pytest.raises(PaperCodeError, match="claim 'c', prepare"):
        call("c", ClaimPhase.CHECK, outer)

    def interrupted() -> None:
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        call("c", ClaimPhase.CHECK, interrupted)
    with pytest.raises(ZeroDivisionError):
        call("c", ClaimPhase.PREPARE, _users_check, 0, passes=(ArithmeticError,))


def _deep(n: int) -> int:
    return _deep(n - 1) if n else call("deep", ClaimPhase.CHECK, _users_check, 0)


def test_a_workers_error_crosses_dask_pickling_with_its_traceback_text() -> None:
    """A search's traceback runs hundreds of frames deep (hypothesis); Dask pickles the exception with it
    (tblib) and, when that fails, sends a bare Exception of its repr: the portable error crosses intact."""
    from distributed.core import clean_exception, error_message

    with pytest.raises(PaperCodeError) as deep:
        _deep(400)
    _, sent, _ = clean_exception(error_message(deep.value)["exception"].data)
    assert type(sent) is Exception  # what a worker sent before: the claim and phase only inside a repr

    def searched() -> int:
        try:
            return _deep(400)
        except PaperCodeError as exc:
            exc.add_note("Falsifying example: n = 0")  # as hypothesis adds it
            raise

    with pytest.raises(PaperCodeError) as info:
        portable_errors(searched)
    _, sent, _ = clean_exception(error_message(info.value)["exception"].data)
    assert isinstance(sent, PaperCodeError)
    assert (sent.claim, sent.phase, sent.trace) == ("deep", "check", deep.value.trace)
    assert sent.__notes__ == ["Falsifying example: n = 0"] and sent.__cause__ is None and sent.__context__ is None
    again = pickle.loads(pickle.dumps(sent))
    assert str(again) == str(sent) and again.trace == sent.trace
