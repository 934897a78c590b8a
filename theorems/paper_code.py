"""Calls into a paper's own code, each named by its claim and its phase.

The engine calls a paper's code at fixed points: the paper's ``claims()`` loader, and per
claim its ``paper_instances``, ``prepare``, hypotheses, ``check``, ``to_case``,
``identity``, setting predicates, ``strategy`` (built, then drawn from), ``extra`` and
``aggregate``. :func:`call` makes each such call; an exception raised inside becomes a
:class:`PaperCodeError` that names the claim and the :class:`ClaimPhase` and carries the
exception's one-line text and its traceback as text, from the call into the paper's code
down (a plain string, so it crosses a Dask worker's pickling unchanged).

Whose bug it is, the engine does not decide: the command line does, from the paper it was
given (:func:`theorems.registry.from_user`). An error in a user's paper file is reported
with its traceback as an error in that file (exit 2); one in this suite's own papers stays
an internal error.
"""

from __future__ import annotations

import enum
import traceback
from collections.abc import Callable
from typing import Any, TypeVar

__all__ = ["ClaimPhase", "PaperCodeError", "call", "portable_errors", "raised_in"]

R = TypeVar("R")


class ClaimPhase(enum.StrEnum):
    """Where the engine was calling a paper's code."""

    CLAIMS = "claims() loader"
    PAPER_INSTANCES = "paper_instances"
    PREPARE = "prepare"
    HYPOTHESIS = "hypothesis"
    CHECK = "check"
    TO_CASE = "to_case"
    IDENTITY = "identity"
    SETTING = "setting"
    STRATEGY = "strategy"
    EXTRA = "extra"
    AGGREGATE = "aggregate"
    VALIDATE = "validate (the paper's schema)"
    FIGURE = "figure"
    CERTIFICATE = "certificate"


class PaperCodeError(Exception):
    """An exception raised inside a paper's own code.

    Attributes
    ----------
    claim : str
        The claim's id (empty for the paper's ``claims()`` loader).
    phase : str
        The :class:`ClaimPhase`, with the predicate's name for a hypothesis or a setting
        predicate (``"hypothesis 'n > 0'"``).
    error : str
        The exception's type and first line (``"ZeroDivisionError: division by zero"``).
    trace : str
        Its traceback, formatted, from the call into the paper's code down.
    """

    def __init__(self, claim: str, phase: str, error: str, trace: str) -> None:
        super().__init__(claim, phase, error, trace)
        self.claim, self.phase, self.error, self.trace = claim, phase, error, trace

    def __str__(self) -> str:
        where = f"claim {self.claim!r}, {self.phase}" if self.claim else self.phase
        return f"{where}: {self.error}"

    def portable(self) -> PaperCodeError:
        """The same error (its notes too) without a traceback or a chain: what a worker process sends back
        (a search's traceback runs deep through hypothesis, too deep to pickle; :attr:`trace` holds it as text)."""
        clean = PaperCodeError(*self.args)
        for note in getattr(self, "__notes__", ()):
            clean.add_note(note)
        return clean


def portable_errors(task: Callable[..., R], *args: Any) -> R:
    """``task(*args)`` in a worker process: a :class:`PaperCodeError` leaves it :meth:`~PaperCodeError.portable`."""
    try:
        return task(*args)
    except PaperCodeError as exc:
        error = exc.portable()
    raise error  # outside the handler: no context to pickle


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return f"{type(exc).__name__}: {text.splitlines()[0]}" if text else type(exc).__name__


def raised_in(exc: BaseException, claim: str, phase: ClaimPhase, part: str = "", skip: int = 0) -> PaperCodeError:
    """The :class:`PaperCodeError` of ``exc``, raised in ``claim``'s ``phase`` (``part``: the predicate's name).

    ``skip`` drops that many outermost frames of the traceback (the engine's own, above the
    paper's code).
    """
    tb = exc.__traceback__
    for _ in range(skip):
        tb = tb.tb_next if tb is not None and tb.tb_next is not None else tb
    trace = "".join(traceback.format_exception(type(exc), exc, tb))
    return PaperCodeError(claim, f"{phase} {part!r}" if part else str(phase), _first_line(exc), trace)


def call(claim: str, phase: ClaimPhase, fn: Callable[..., R], *args: Any, part: str = "",
         passes: tuple[type[Exception], ...] = ()) -> R:
    """``fn(*args)``, a paper's code; an exception inside becomes a :class:`PaperCodeError` naming the claim and phase.

    A :class:`PaperCodeError` from a nested call, the exceptions of ``passes`` (a
    ``sim.CaseError`` of a user's case file: bad input, not the paper's bug),
    ``KeyboardInterrupt`` and every other ``BaseException`` that is not an ``Exception``
    pass unchanged.
    """
    passing: tuple[type[Exception], ...] = (PaperCodeError, *passes)
    try:
        return fn(*args)
    except passing:
        raise
    except Exception as exc:
        raise raised_in(exc, claim, phase, part, skip=1) from exc
