"""A claim of the paper as an executable statement.

A :class:`Claim` holds the paper's words, its hypotheses as predicates and its
conclusion as a check. The check is run on each instance the hypotheses admit and
returns an :class:`Outcome`; the campaign (:mod:`theorems.campaign`) folds outcomes
into the claim's :class:`verify.Verdict`. Statement lives here, decision in ``verify/``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from hypothesis.strategies import SearchStrategy

from verify import Status


@dataclass(frozen=True)
class Hypothesis:
    """A named hypothesis: ``holds(instance)`` says whether the instance satisfies it."""

    name: str
    holds: Callable[[Any], bool]


@dataclass(frozen=True)
class Outcome:
    """The conclusion checked on one instance.

    Attributes
    ----------
    status : Status
        ``PROVED`` / ``HOLDS`` (passed rigorously / numerically), ``REFUTED`` (a
        counterexample, re-checked), ``INCONCLUSIVE``. ``VACUOUS`` is set by the campaign
        when a hypothesis fails.
    summary : str
        One sentence.
    margin : float
        How far the instance is from violating the conclusion (positive: holds with
        room); the search maximizes ``-margin`` with ``hypothesis.target``.
    evidence : dict
        What decided it.
    case : dict or None
        The instance as a case in the schema, for counterexamples.
    decided_by : str
        ``"exact"``, ``"ball arithmetic"``, ``"linear structure"``, ``"simulation"``,
        ``"numeric"``... : which method decided.
    kind : str
        For a refutation, how the conclusion fails (one of the claim's
        ``failure_kinds``; ``"refuted"`` when the claim names none). Shrinking keeps it.
    decisions : tuple
        The exact long-run decisions the conclusion rests on
        (:class:`theorems.linear.Decision`), which the campaign cross-checks by
        simulation before it reports a counterexample; not part of the JSON.
    """

    status: Status
    summary: str
    margin: float = 0.0
    evidence: dict[str, Any] = field(default_factory=dict)
    case: dict[str, Any] | None = None
    decided_by: str = "numeric"
    kind: str = "refuted"
    decisions: tuple[Any, ...] = ()


@dataclass(frozen=True)
class Instance:
    """One instance to check: a label (``"paper: Example 1"``) and the data the check takes."""

    label: str
    data: Any


@dataclass(frozen=True)
class Claim:
    """An executable claim.

    Attributes
    ----------
    id : str
        The fixed id of DESIGN.md's catalogue.
    where : str
        Where it stands in the paper (section, equation numbers).
    statement : str
        The paper's words.
    hypotheses : tuple of Hypothesis
        Predicates an instance must satisfy for the conclusion to be asked of it.
    check : callable or None
        ``check(data) -> Outcome``: the conclusion on one instance; None for a claim
        decided over whole families only (``extra``).
    paper_instances : callable
        ``() -> list[Instance]``: the paper's own instances, checked first.
    strategy : callable or None
        ``() -> SearchStrategy``: every instance the hypotheses admit, for the search.
    method : str
        How the conclusion is decided, in a sentence.
    extra : callable or None
        ``() -> list[Outcome]``: further checks over whole families (symbolic).
    aggregate : callable or None
        ``(outcomes) -> str``: the claim's summary from all paper-instance outcomes, for
        claims checked over many choices (the default names the first counterexample).
    from_case : callable or None
        ``(case dict) -> data``: the instance the check takes, from a case in the schema
        (``dmas-verify check ID --case FILE``, the corpus); None when the data is the
        case dict itself.
    failure_kinds : tuple of str
        The ways the conclusion can fail, strongest first; each kind is shrunk apart and
        reported, strongest first.
    not_reached : str
        The part of the class the paper states that the search cannot draw, said in the
        evidence and the report (empty when the whole class is reached).
    """

    id: str
    where: str
    statement: str
    hypotheses: tuple[Hypothesis, ...]
    check: Callable[[Any], Outcome] | None
    paper_instances: Callable[[], Sequence[Instance]]
    strategy: Callable[[], SearchStrategy[Any]] | None
    method: str
    extra: Callable[[], Sequence[Outcome]] | None = None
    aggregate: Callable[[Sequence[Outcome]], str] | None = None
    from_case: Callable[[dict[str, Any]], Any] | None = None
    failure_kinds: tuple[str, ...] = ("refuted",)
    not_reached: str = ""

    def failed_hypotheses(self, data: Any) -> list[str]:
        """The first hypothesis ``data`` does not satisfy, as a one-element list (empty if all hold).

        Hypotheses are evaluated in order and later ones are not evaluated once one
        fails: a later hypothesis may presuppose an earlier one (an attack table to
        read, a spanning tree).
        """
        for h in self.hypotheses:
            if not h.holds(data):
                return [h.name]
        return []

    def instance(self, case: dict[str, Any]) -> Any:
        """The data :attr:`check` takes, built from a case dict."""
        return case if self.from_case is None else self.from_case(case)

    def kind_rank(self, kind: str) -> int:
        """Position of a failure kind in :attr:`failure_kinds` (unknown kinds last)."""
        return self.failure_kinds.index(kind) if kind in self.failure_kinds else len(self.failure_kinds)
