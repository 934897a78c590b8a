"""Verdicts: what every check and claim returns, and their JSON form.

A check never returns a bool. It returns a :class:`Verdict` whose :class:`Status`
is one of five values (docs/contracts.md, "Statuses"), together with the evidence that
decided it, the number of cases tried, a counterexample when one was found, and
the tolerance the decision used. :func:`combine_statuses` folds per-case
statuses into one.

Named groups of statuses, in cvxpy's ``SOLUTION_PRESENT`` style, say what a test of a
status means (:data:`RIGOROUS`, :data:`PASSED`, :data:`DECIDED`, :data:`NOT_PASSED`,
:data:`PROVED_OR_VACUOUS`), and :class:`DecidedBy` names the trust base a decision rests on.

:meth:`Verdict.to_markdown` is the one Markdown form of a verdict: the section that
``dmas-verify certify --out`` writes for each check (``reports.certificate``), and what
Jupyter shows (``_repr_markdown_``). It lives beside ``to_json`` so that both layers above
render a verdict the same way without importing upward.
"""

from __future__ import annotations

import enum
import json
import math
import numbers
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from decimal import Decimal
from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq, fmpz

__all__ = [
    "DECIDED",
    "NOT_PASSED",
    "PASSED",
    "PROVED_OR_VACUOUS",
    "RIGOROUS",
    "DecidedBy",
    "Status",
    "Tolerance",
    "Verdict",
    "combine_statuses",
    "markdown_cell",
    "to_jsonable",
]


class Status(enum.Enum):
    """The five outcomes of a check; see docs/contracts.md, "Statuses"."""

    PROVED = "proved"
    HOLDS = "holds"
    REFUTED = "refuted"
    VACUOUS = "vacuous"
    INCONCLUSIVE = "inconclusive"


RIGOROUS = frozenset({Status.PROVED, Status.REFUTED})
"""The statuses only a rigorous certificate gives (exact or ball arithmetic, checked by the
kernel): a solver, a float computation or a search that found nothing never does."""

PASSED = frozenset({Status.PROVED, Status.HOLDS})
"""The conclusion passed: rigorously (``proved``) or on every case tried (``holds``)."""

NOT_PASSED = frozenset(Status) - PASSED
"""Not shown to pass: refuted, vacuous (nothing to say here) or inconclusive."""

DECIDED = frozenset(Status) - {Status.INCONCLUSIVE}
"""Every status that settles the question on the cases tried (all but ``inconclusive``)."""

PROVED_OR_VACUOUS = frozenset({Status.PROVED, Status.VACUOUS})
"""The parts of one instance that together make it ``proved`` (:func:`combine_statuses`):
each part proved, or vacuous (its hypotheses cannot hold, so it asks nothing)."""


class DecidedBy(enum.StrEnum):
    """The trust base of a decision: what a claim's or check's status rests on.

    The values are the texts the reports print (``decided_by``). :attr:`rigorous` says
    whether the base can carry ``proved`` or ``refuted`` (:data:`RIGOROUS`).
    """

    EXACT = "exact"
    """Exact rational arithmetic (flint ``fmpq_mat``, Python ``Fraction``)."""
    SYMBOLIC = "symbolic (sympy, exact)"
    """Exact symbolic algebra over a family of instances (sympy): a statement decided for every positive
    weight of every digraph shape of a family at once (:mod:`verify.symbolic`)."""
    BALL_ARITHMETIC = "ball arithmetic"
    """Interval/ball arithmetic whose balls enclose every rounding error (flint ``arb``, ``acb``)."""
    SOLVER_CERTIFICATE = "kernel-checked solver certificate"
    """A solver's proposal (cvxpy + Clarabel, scipy) that the kernel re-checked exactly."""
    LINEAR_STRUCTURE = "exact linear structure"
    """The exact spectrum and Jordan structure of a linear system with its attack generator."""
    SIMULATION = "simulation"
    """The reference simulator (floating point): a cross-check, never a proof."""
    NUMERIC = "numeric"
    """Floating-point computation (numpy, scipy) with tolerances: never a proof."""

    @property
    def rigorous(self) -> bool:
        """Whether a decision on this base may be ``proved`` or ``refuted``."""
        return self not in (DecidedBy.SIMULATION, DecidedBy.NUMERIC)


@dataclass(frozen=True)
class Tolerance:
    """A named, scale-aware tolerance ``atol + rtol * norm(M, 1)``.

    Parameters
    ----------
    atol : float
        Absolute part, ``>= 0``.
    rtol : float
        Relative part, ``>= 0``, multiplied by the 1-norm of the matrix at hand.
    """

    atol: float
    rtol: float

    def __post_init__(self) -> None:
        for name in ("atol", "rtol"):
            value = getattr(self, name)
            if not (isinstance(value, numbers.Real) and math.isfinite(value) and float(value) >= 0):
                raise ValueError(f"Tolerance {name}={value!r}; expected a finite real number >= 0")
            object.__setattr__(self, name, float(value))

    def bound(self, M: Any) -> float:
        """Return ``atol + rtol * norm(M, 1)``.

        Parameters
        ----------
        M : array_like
            The scalar, vector or matrix that sets the scale.

        Returns
        -------
        float
            The threshold below which a margin counts as zero.
        """
        a = np.atleast_1d(np.asarray(M, dtype=float))
        return self.atol + self.rtol * float(np.linalg.norm(a, 1))

    def to_dict(self) -> dict[str, float]:
        """Return ``{"atol": atol, "rtol": rtol}``."""
        return {"atol": self.atol, "rtol": self.rtol}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Tolerance:
        """Inverse of :meth:`to_dict`."""
        return cls(atol=d["atol"], rtol=d["rtol"])


def _json_float(x: float) -> float | str:
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


def to_jsonable(value: Any, where: str = "value") -> Any:
    """Convert `value` to plain JSON data (dicts, lists, str, int, float, bool, None).

    numpy scalars and arrays become numbers and nested lists, ``Fraction`` and flint's
    ``fmpq`` a string ``"p/q"`` (``fmpz`` an int), complex
    numbers ``{"re": ..., "im": ...}``, non-finite floats the strings ``"inf"``,
    ``"-inf"``, ``"nan"``, enums their value, and objects with a ``to_dict`` method
    that dict. Tuples become lists.

    Parameters
    ----------
    value : Any
        The value to convert.
    where : str
        Name of the value, used in the error message.

    Returns
    -------
    Any
        JSON data that ``json.dumps(..., allow_nan=False)`` accepts.

    Raises
    ------
    TypeError
        If `value` (or anything inside it) has no JSON form, or a dict key is not a str.
    """
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, enum.Enum):
        return to_jsonable(value.value, where)
    if isinstance(value, (numbers.Integral, fmpz)):
        return int(value)
    if isinstance(value, (Fraction, fmpq)):
        return str(value)
    if isinstance(value, Decimal):  # a value as the user wrote it: a number when a float carries it exactly
        return float(value) if value.is_finite() and Decimal(repr(float(value))) == value else str(value)
    if isinstance(value, numbers.Real):
        return _json_float(float(value))
    if isinstance(value, numbers.Complex):
        z = complex(value)
        return {"re": _json_float(z.real), "im": _json_float(z.imag)}
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist(), where)
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise TypeError(f"{where} has key {k!r} of type {type(k).__name__}; expected str")
            out[k] = to_jsonable(v, f"{where}[{k!r}]")
        return out
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if hasattr(value, "to_dict"):
        return to_jsonable(value.to_dict(), where)
    raise TypeError(f"{where} has type {type(value).__name__}; expected a JSON-able value")


def markdown_cell(text: str) -> str:
    """Text safe inside a Markdown table cell: ``|`` escaped, every line break a space."""
    return text.replace("|", "\\|").replace("\r\n", " ").replace("\r", " ").replace("\n", " ")


def _markdown_value(v: Any) -> str:
    """A compact rendering of an evidence value (JSON data): six digits, small matrices row by row."""
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, dict) and set(v) == {"re", "im"}:
        return f"{v['re']:.6g}{v['im']:+.6g}j"
    if isinstance(v, list) and len(v) <= 8 and all(isinstance(x, list) and len(x) <= 8 for x in v):
        return "[" + "; ".join(", ".join(_markdown_value(y) for y in x) for x in v) + "]"
    if isinstance(v, list) and len(v) <= 12 and all(not isinstance(x, (list, dict)) for x in v):
        return "[" + ", ".join(_markdown_value(x) for x in v) + "]"
    if isinstance(v, dict) and len(v) <= 10 and all(not isinstance(x, (list, dict)) for x in v.values()):
        return ", ".join(f"{k} = {_markdown_value(x)}" for k, x in v.items())
    if isinstance(v, (list, dict)):
        return f"({len(v)} entries, see the JSON)"
    return str(v)


def _markdown_rows(items: list[dict[str, Any]]) -> list[str]:
    """A table of records, one column per key of the first record that is not a nested record."""
    keys = [k for k in items[0] if not isinstance(items[0][k], dict) or set(items[0][k]) == {"re", "im"}]
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for item in items:
        lines.append("| " + " | ".join(markdown_cell(_markdown_value(item.get(k))) for k in keys) + " |")
    return lines


@dataclass(frozen=True)
class Verdict:
    """The result of a check (one design) or a claim (the paper's statement).

    Evidence, counterexample and tolerance are converted to plain JSON data when the
    Verdict is built (see :func:`to_jsonable`), so ``Verdict.from_json(v.to_json()) == v``.

    Parameters
    ----------
    status : Status
        The outcome.
    id : str
        The claim id or check id, e.g. ``"theorem-1"`` or ``"consensus"``.
    kind : {"claim", "check"}
        The JSON key the id is stored under.
    summary : str
        One sentence saying what was decided and why.
    evidence : dict
        Margins, bounds, methods: whatever decided the status.
    cases : int
        How many cases were tried.
    counterexample : dict or None
        A Case in the case schema (docs/contracts.md, "Case schema"), or None.
    tolerance : Tolerance or dict
        The tolerance the decision used.
    certificates : tuple of dict
        The certificate documents of the verdict's proved and refuted instances
        (:func:`verify.certificates.document`), which the reports write as files; not part of
        the JSON, nor of equality.
    """

    status: Status
    id: str
    kind: str
    summary: str
    evidence: dict[str, Any] = field(default_factory=dict)
    cases: int = 1
    counterexample: dict[str, Any] | None = None
    tolerance: dict[str, Any] = field(default_factory=dict)
    certificates: tuple[dict[str, Any], ...] = field(default=(), compare=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.status, Status):
            raise TypeError(f"Verdict status is {self.status!r}; expected a Status")
        if self.kind not in ("claim", "check"):
            raise ValueError(f"Verdict kind is {self.kind!r}; expected 'claim' or 'check'")
        if not (isinstance(self.id, str) and self.id):
            raise ValueError(f"Verdict id is {self.id!r}; expected a non-empty str")
        if not (isinstance(self.summary, str) and self.summary.strip()):
            raise ValueError(f"Verdict summary is {self.summary!r}; expected a non-empty sentence")
        if isinstance(self.cases, bool) or not isinstance(self.cases, numbers.Integral) or self.cases < 0:
            raise ValueError(f"Verdict cases is {self.cases!r}; expected an int >= 0")
        if not isinstance(self.evidence, Mapping):
            raise TypeError(f"Verdict evidence has type {type(self.evidence).__name__}; expected a dict")
        if self.counterexample is not None and not isinstance(self.counterexample, Mapping):
            raise TypeError(
                f"Verdict counterexample has type {type(self.counterexample).__name__}; expected a dict or None"
            )
        object.__setattr__(self, "cases", int(self.cases))
        object.__setattr__(self, "evidence", to_jsonable(self.evidence, "evidence"))
        object.__setattr__(self, "counterexample", to_jsonable(self.counterexample, "counterexample"))
        object.__setattr__(self, "tolerance", to_jsonable(self.tolerance, "tolerance"))

    def to_json(self) -> dict[str, Any]:
        """Return the JSON form, keys in the order of docs/contracts.md, "Verdict fields and JSON"."""
        return {
            "status": self.status.value,
            self.kind: self.id,
            "summary": self.summary,
            "evidence": self.evidence,
            "cases": self.cases,
            "counterexample": self.counterexample,
            "tolerance": self.tolerance,
        }

    def to_markdown(self) -> str:
        """Return the Markdown section of this verdict, as the certificate prints it.

        A heading with the id and status, the summary, a table of the evidence (a list of
        records as a table of its own), the tolerance and, when there is one, the
        counterexample as JSON (a case file for ``dmas-verify simulate`` or ``certify``).

        Returns
        -------
        str
            Markdown text, headed at level 2.
        """
        lines = [f"## `{self.id}`: {self.status.value}", "", self.summary, ""]
        tables = {k: x for k, x in self.evidence.items() if isinstance(x, list) and x and all(isinstance(r, dict) for r in x)}
        scalars = {k: x for k, x in self.evidence.items() if k not in tables}
        if scalars:
            lines += ["| evidence | value |", "|---|---|"]
            lines += [f"| {k} | {markdown_cell(_markdown_value(x))} |" for k, x in scalars.items()]
        for k, items in tables.items():
            lines += ["", f"**{k}**", ""] + _markdown_rows(items)
        if self.tolerance:
            lines += ["", "Tolerance: " + ", ".join(f"{k} = {_markdown_value(x)}" for k, x in self.tolerance.items())]
        if self.counterexample is not None:
            lines += ["", "**Counterexample** (a case file):", "", "```json", json.dumps(self.counterexample, indent=1), "```"]
        return "\n".join(lines)

    def _repr_markdown_(self) -> str:
        """Jupyter's rendering of the verdict: :meth:`to_markdown`."""
        return self.to_markdown()

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Verdict:
        """Inverse of :meth:`to_json`.

        Raises
        ------
        ValueError
            If `d` holds both or neither of ``"claim"`` and ``"check"``, or an unknown status.
        """
        kinds = [k for k in ("claim", "check") if k in d]
        if len(kinds) != 1:
            raise ValueError(f"Verdict JSON has id keys {kinds}; expected exactly one of 'claim', 'check'")
        try:
            status = Status(d["status"])
        except ValueError:
            raise ValueError(
                f"Verdict JSON status is {d['status']!r}; expected one of {[s.value for s in Status]}"
            ) from None
        return cls(
            status=status,
            id=d[kinds[0]],
            kind=kinds[0],
            summary=d["summary"],
            evidence=d.get("evidence", {}),
            cases=d.get("cases", 1),
            counterexample=d.get("counterexample"),
            tolerance=d.get("tolerance", {}),
        )


def combine_statuses(statuses: Iterable[Status], *, single_instance: bool = False) -> Status:
    """Fold per-case statuses into one status, by the rule of docs/contracts.md, "Folding statuses".

    In order:

    1. no cases at all: ``INCONCLUSIVE`` (nothing was decided);
    2. any ``REFUTED``: ``REFUTED``;
    3. every case ``VACUOUS``: ``VACUOUS``;
    4. any ``INCONCLUSIVE``: ``INCONCLUSIVE``;
    5. otherwise every case is ``PROVED``, ``HOLDS`` or ``VACUOUS``, and at least one is
       not vacuous. With ``single_instance=False`` (a claim over many instances) the
       result is ``HOLDS``, even when every case was proved: finding no counterexample
       is never a proof. With ``single_instance=True`` (the cases are parts of one
       instance, e.g. every Laplacian mode of one design) the result is ``PROVED`` when
       every non-vacuous case is proved, else ``HOLDS``.

    Parameters
    ----------
    statuses : iterable of Status
        One status per case.
    single_instance : bool
        Whether all cases belong to one instance; the safe default is False.

    Returns
    -------
    Status
        The combined status.
    """
    seen = list(statuses)
    for s in seen:
        if not isinstance(s, Status):
            raise TypeError(f"statuses contains {s!r}; expected Status values")
    if not seen:
        return Status.INCONCLUSIVE
    if Status.REFUTED in seen:
        return Status.REFUTED
    if all(s is Status.VACUOUS for s in seen):
        return Status.VACUOUS
    if Status.INCONCLUSIVE in seen:
        return Status.INCONCLUSIVE
    if single_instance and all(s in PROVED_OR_VACUOUS for s in seen):
        return Status.PROVED
    return Status.HOLDS
