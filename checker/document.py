"""The certificate document (format version 1): its shape, its steps in order, the result.

Steps are numbered as the output line shows them: 0 is ``values-from-case`` (``values``
against the checker's own reading of the case), 1, 2, ... the document's ``steps``; a
document whose shape is wrong is rejected before any step (``failed_step`` None).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path
from typing import Any

from .rationals import Mismatch, describe
from .reading import read_values, values_from_case
from .steps import KINDS, NEEDS, State

FORMAT = "dmas-verify certificate"
VERSION = 1
#: Verdict statuses a version-1 certificate may carry (the others only with ``steps: []``).
STATUSES = ("proved", "refuted", "holds", "vacuous", "inconclusive")
TOP_KEYS = ("format", "version", "statement", "verdict", "case", "values", "derived_by", "method", "steps",
            "rests_on_engine")
STATEMENT_KEYS = ("kind", "id", "paper", "instance", "reading")
#: Largest certificate file read, in bytes.
MAX_FILE_BYTES = 64 * 2**20


@dataclass(frozen=True)
class Result:
    """What the checker found on one certificate.

    Attributes
    ----------
    ok : bool
        Every step recomputed equal and the steps give the verdict.
    kind, verdict : str or None
        The statement kind and verdict (None when the document has none readable).
    failed_step : int or None
        Where it failed: 0 ``values-from-case``, i the i-th of ``steps``; None if ok or the
        document itself is malformed.
    reason : str
        Why it failed (empty if ok).
    complete : bool
        Nothing rests on the engine (``rests_on_engine`` empty).
    values_rederived : bool
        Every value the statement is about was re-derived from the case (none taken as given).
    failed_kind : str or None
        The failed step's kind (``values-from-case``, ``laplacian``, ...).
    taken : tuple of str
        The values taken from the engine, each ``"key: why"``.
    rests_on_engine : tuple of str
        The certificate's own list of what the checker cannot re-verify.
    """

    ok: bool
    kind: str | None
    verdict: str | None
    failed_step: int | None
    reason: str
    complete: bool
    values_rederived: bool
    failed_kind: str | None = None
    taken: tuple[str, ...] = ()
    rests_on_engine: tuple[str, ...] = ()

    def line(self, path: str) -> str:
        """The output line: ``PATH: verified (kind, verdict)`` or ``PATH: REJECTED at step N (kind): why``."""
        if not self.ok:
            where = "(document)" if self.failed_step is None else f"at step {self.failed_step} ({self.failed_kind})"
            return f"{path}: REJECTED {where}: {self.reason}"
        text = f"{path}: verified ({self.kind}, {self.verdict})"
        if self.taken:
            text += f"; values: taken from the engine ({'; '.join(self.taken)})"
        if self.rests_on_engine:
            text += f"; incomplete, rests on the engine: {'; '.join(self.rests_on_engine)}"
        return text


class Unreadable(OSError, ValueError):
    """A certificate file that cannot be read as JSON (exit 2); the message is one line."""


def _reject(reason: str, kind: str | None = None, verdict: str | None = None, step: int | None = None,
            step_kind: str | None = None) -> Result:
    return Result(False, kind, verdict, step, reason, False, False, step_kind)


def _shape(document: Any) -> str | None:
    """Why the document's top level is not a version-1 certificate, or None."""
    if not isinstance(document, dict):
        return f"expected a JSON object; found {describe(document)}"
    unknown = sorted(set(document) - set(TOP_KEYS), key=str)
    missing = [k for k in TOP_KEYS if k not in document]
    if unknown or missing:
        return f"unknown key {unknown[0]!r}" if unknown else f"missing key {missing[0]!r}"
    if document["format"] != FORMAT:
        return f"format: expected {FORMAT!r}; found {describe(document['format'])}"
    version = document["version"]
    if isinstance(version, bool) or not isinstance(version, int) or version != VERSION:
        return f"version: expected {VERSION} (the version this checker reads); found {describe(version)}"
    statement = document["statement"]
    if not isinstance(statement, dict) or sorted(statement) != sorted(STATEMENT_KEYS):
        return f"statement: expected an object with the keys {', '.join(STATEMENT_KEYS)}; found {describe(statement)}"
    if statement["kind"] not in KINDS:
        return f"statement.kind: expected one of {', '.join(KINDS)}; found {describe(statement['kind'])}"
    if not isinstance(statement["id"], str) or not all(statement[k] is None or isinstance(statement[k], str)
                                                       for k in ("paper", "instance", "reading")):
        return "statement: expected id a string and paper, instance, reading strings or null"
    if document["verdict"] not in STATUSES:
        return f"verdict: expected one of {', '.join(STATUSES)}; found {describe(document['verdict'])}"
    derived = document["derived_by"]
    if not isinstance(derived, dict) or not all(isinstance(v, str) for v in derived.values()):
        return f"derived_by: expected an object of strings; found {describe(derived)}"
    if not isinstance(document["method"], str):
        return f"method: expected a string; found {describe(document['method'])}"
    rests = document["rests_on_engine"]
    if not isinstance(rests, list) or not all(isinstance(r, str) and r for r in rests):
        return f"rests_on_engine: expected a list of non-empty strings; found {describe(rests)}"
    steps = document["steps"]
    if not isinstance(steps, list) or not all(isinstance(s, dict) and isinstance(s.get("step"), str) for s in steps):
        return f"steps: expected a list of objects, each with a string \"step\"; found {describe(steps)}"
    if not steps and not rests:
        return "steps: empty, and nothing rests on the engine: nothing shows the verdict"
    return None


def _check(document: Any) -> Result:
    why = _shape(document)
    if why is not None:
        return _reject(why)
    kind, verdict = document["statement"]["kind"], document["verdict"]
    rests = tuple(document["rests_on_engine"])
    steps: list[dict[str, Any]] = document["steps"]
    sequence = KINDS[kind].get(verdict)
    if sequence is None and steps:
        return _reject(f"verdict: a {kind} certificate with steps proves or refutes; found {verdict!r}", kind, verdict)
    try:
        values = read_values(document["values"], NEEDS[kind])
    except Mismatch as exc:
        return _reject(str(exc), kind, verdict)
    present = {k for k in document["values"]}
    try:
        taken = values_from_case(document["case"], values, present)
    except Mismatch as exc:
        return _reject(str(exc), kind, verdict, 0, "values-from-case")
    state = State(values)
    conclusion = None
    for index, (name, step) in enumerate(sequence or (), start=1):
        if index > len(steps):
            if rests:
                break  # the rest of the decision is the engine's (rests_on_engine says which)
            return _reject(f"the steps end here; expected a {name!r} step next", kind, verdict, index, name)
        record = steps[index - 1]
        if record["step"] != name:
            return _reject(f"expected a {name!r} step; found {describe(record['step'])}", kind, verdict, index, name)
        try:
            conclusion = step(state, record, verdict)
        except Mismatch as exc:
            return _reject(str(exc), kind, verdict, index, name)
        if conclusion is not None and conclusion != verdict:
            return _reject(f"the steps give {conclusion!r}; the certificate says {verdict!r}", kind, verdict, index, name)
    if len(steps) > len(sequence or ()):
        extra = len(sequence or ()) + 1
        return _reject(f"a step after the conclusion: {describe(steps[extra - 1]['step'])}", kind, verdict, extra,
                       steps[extra - 1]["step"])
    return Result(True, kind, verdict, None, "", not rests, not taken, None, taken, rests)


def check(document: dict[str, Any]) -> Result:
    """Check one certificate (a parsed JSON document; decimals of the case best as ``Decimal``).

    Never raises: a malformed document, an unknown kind or version is a rejected
    :class:`Result` with its reason.
    """
    try:
        return _check(document)
    except Exception as exc:  # a document shape the checks above missed: rejected, never accepted
        return _reject(f"unreadable certificate data ({type(exc).__name__}: {' '.join(str(exc).split())[:120]})")


def _unique(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"the key {key!r} twice in one object")
        out[key] = value
    return out


def _constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number of a certificate")


def load(path: str | Path) -> Any:
    """A certificate file's JSON (decimals as :class:`decimal.Decimal`, no repeated key, no NaN).

    Raises
    ------
    Unreadable
        If the file cannot be read, is too large, or is not JSON; one line.
    """
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_FILE_BYTES + 1)
        if len(data) > MAX_FILE_BYTES:
            raise ValueError(f"larger than {MAX_FILE_BYTES} bytes")
        return json.loads(data.decode("utf-8"), parse_float=Decimal, parse_constant=_constant,
                          object_pairs_hook=_unique)
    except (OSError, ValueError, RecursionError) as exc:
        raise Unreadable(f"cannot read {path}: {' '.join(str(exc).split())[:200]}") from None


def check_file(path: str | Path) -> Result:
    """Read and check one certificate file (see :func:`check`; :class:`Unreadable` if not JSON)."""
    return check(load(path))
