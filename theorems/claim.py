"""A claim of the paper as an executable statement.

A :class:`Claim` holds the paper's words, its hypotheses as predicates and its
conclusion as a check, over a type ``T`` of typed instances. Every instance arrives as a
case dict (the paper's instances, the corpus, the search's draws, ``check --case``);
:attr:`Claim.prepare` turns it into a ``T`` once, the hypotheses and the check take that
``T``, and :attr:`Claim.to_case` is the one way back to a case dict (a counterexample).
For claims about a case ``T`` is :class:`theorems.instances.CaseInstance` (the default);
claims over other data (a digraph alone) name their own. The check returns an
:class:`Outcome`; the campaign (:mod:`theorems.campaign`) folds outcomes into the claim's
:class:`verify.Verdict`. Statement lives here, decision in ``verify/``.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Generic, TypeVar

from hypothesis.strategies import SearchStrategy

from verify import Status
from verify.certificates import Witness
from verify.longrun import Behaviour
from verify.verdict import DecidedBy

from .instances import CaseInstance
from .paper_code import ClaimPhase, call
from .plots import Figure

#: The type of a claim's typed instances (what its hypotheses and check take).
T = TypeVar("T")


@dataclass(frozen=True)
class Hypothesis(Generic[T]):
    """A named hypothesis: ``holds(instance)`` says whether the typed instance satisfies it."""

    name: str
    holds: Callable[[T], bool]


class Simulated(enum.StrEnum):
    """The reference simulator's cross-check of an outcome's exact decisions (:func:`theorems.campaign.confirm`)."""

    AGREES = "simulation agrees"
    """Every decision the simulator could tell agrees."""
    DISAGREES = "vs simulation"
    """Some decision and the simulator disagree: the outcome is ``inconclusive``."""


@dataclass(frozen=True)
class Basis:
    """What an outcome's status rests on, when one :class:`verify.verdict.DecidedBy` does not say it all.

    Attributes
    ----------
    base : DecidedBy
        The trust base of the status.
    secondary : DecidedBy or None
        A second method the outcome also rests on (an eigenvalue enclosure beside an exact
        sum, a numeric scan beside an exact decision); None when there is none.
    words : str
        How the reports name the basis when the base's text alone does not
        (``"exact sum, eigenvalue enclosure"``, ``"hypotheses"``); empty: the base's text.
    simulated : Simulated or None
        The simulator's cross-check of the outcome's decisions; None when not cross-checked.

    Notes
    -----
    ``str()`` is the text the reports and the JSON print: the words (or the base's text),
    then ``", simulation agrees"`` or ``" vs simulation"``.
    """

    base: DecidedBy
    secondary: DecidedBy | None = None
    words: str = ""
    simulated: Simulated | None = None

    def __str__(self) -> str:
        text = self.words or str(self.base)
        if self.simulated is None:
            return text
        return f"{text}, {self.simulated}" if self.simulated is Simulated.AGREES else f"{text} {self.simulated}"

    def cross_checked(self, agrees: bool) -> Basis:
        """The same basis with the simulator's cross-check: it agrees, or it does not."""
        return replace(self, simulated=Simulated.AGREES if agrees else Simulated.DISAGREES)


#: The basis of an outcome decided by the claim's hypotheses (``vacuous``, or a counterexample
#: whose printed form breaks one): the predicates of :mod:`verify.attacks`, exact.
HYPOTHESES = Basis(DecidedBy.EXACT, words="hypotheses")


def behaviour_status(behaviours: Sequence[Behaviour], holds: bool, passed: Status = Status.PROVED) -> Status:
    """The status of a conclusion decided from exact long-run behaviours (:mod:`verify.longrun`).

    Parameters
    ----------
    behaviours : sequence of Behaviour
        The behaviours the conclusion rests on; any ``UNDECIDED`` one leaves it undecided.
    holds : bool
        Whether the conclusion holds on them (read only when every one is decided).
    passed : Status
        The status of a conclusion that holds: ``PROVED`` (decided exactly) or ``HOLDS``
        (a part rests on something weaker).

    Returns
    -------
    Status
        ``INCONCLUSIVE`` when a behaviour is undecided, else `passed` if `holds`, else ``REFUTED``.
    """
    if Behaviour.UNDECIDED in behaviours:
        return Status.INCONCLUSIVE
    return passed if holds else Status.REFUTED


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
    decided_by : DecidedBy or Basis
        What the status rests on: a trust base, or a :class:`Basis` for the compound forms
        (a second method, the simulator's cross-check); :attr:`basis` is always a Basis.
    kind : str
        For a refutation, how the conclusion fails (one of the claim's
        ``failure_kinds``; ``"refuted"`` when the claim names none). Shrinking keeps it.
    decisions : tuple
        The exact long-run decisions the conclusion rests on
        (:class:`verify.response.Decision`), which the campaign cross-checks by
        simulation before it reports a counterexample; not part of the JSON.
    case : dict or None
        A refutation's counterexample as a case in the schema. The campaign sets it from
        :attr:`Claim.to_case` of the instance a check refuted, so checks leave it None; an
        outcome of :attr:`Claim.extra` carries its family's witness here.
    outside : tuple of str or None
        For a confirmed refutation, the names of the claim's :attr:`Claim.setting`
        predicates its printed case does not meet (empty: in the text's own setting); None
        when not evaluated (a family refuted without a case). Set by the campaign; it ranks
        counterexamples and never filters them.
    certificate : dict or None
        The certificate document of a proved or refuted instance (docs/certificates.md), set by
        the campaign from :attr:`Claim.certificate`; checks leave it None. Not part of the JSON.
    """

    status: Status
    summary: str
    margin: float = 0.0
    evidence: dict[str, Any] = field(default_factory=dict)
    decided_by: DecidedBy | Basis = DecidedBy.NUMERIC
    kind: str = "refuted"
    decisions: tuple[Any, ...] = ()
    case: dict[str, Any] | None = None
    outside: tuple[str, ...] | None = None
    certificate: dict[str, Any] | None = None

    @property
    def basis(self) -> Basis:
        """:attr:`decided_by` as a :class:`Basis`."""
        return self.decided_by if isinstance(self.decided_by, Basis) else Basis(DecidedBy(self.decided_by))


@dataclass(frozen=True)
class Instance:
    """One instance to check: a label (``"paper: Example 1"``) and its case dict, which :attr:`Claim.prepare` types."""

    label: str
    case: dict[str, Any]


def no_instances() -> tuple[Instance, ...]:
    """No paper instances (the default of :attr:`Claim.paper_instances`)."""
    return ()


def _first_sentence(check: Callable[..., Any]) -> str:
    """The first sentence of a check's docstring: the method of a claim that names none ("" without a docstring)."""
    doc = " ".join((getattr(check, "__doc__", None) or "").split())
    return doc.split(". ")[0].rstrip(".") if doc else ""


@dataclass(frozen=True, kw_only=True)
class Claim(Generic[T]):
    """An executable claim over typed instances ``T``.

    Built from keywords: ``id``, ``statement`` and ``check`` are required, every other
    field has a default (no hypotheses, no paper instances, no search).

    Attributes
    ----------
    id : str
        The fixed id of the paper's catalogue (docs/contracts.md, "Claim ids").
    where : str
        Where it stands in the paper (section, equation numbers); default empty.
    statement : str
        The paper's words.
    hypotheses : tuple of Hypothesis
        Predicates on ``T`` an instance must satisfy for the conclusion to be asked of it,
        evaluated in order; default none.
    check : callable or None
        ``check(T) -> Outcome``: the conclusion on one instance (leaving ``Outcome.case``
        None: the campaign sets it); None for a claim decided over whole families only
        (``extra``).
    paper_instances : callable
        ``() -> list[Instance]``: the paper's own instances (case dicts), checked first;
        default none (:func:`no_instances`).
    strategy : callable or None
        ``() -> SearchStrategy[dict]``: case dicts of every instance the hypotheses
        admit, for the search; None (the default): no search.
    method : str
        How the conclusion is decided, in a sentence; default the first sentence of the
        check's docstring (empty without one).
    extra : callable or None
        ``() -> list[Outcome]``: further checks over whole families (symbolic).
    aggregate : callable or None
        ``(outcomes) -> str``: the claim's summary from all paper-instance outcomes, for
        claims checked over many choices (the default names the first counterexample).
    prepare : callable
        ``(case dict) -> T``: the one way from a case dict to the typed instance, run once
        per instance by the campaign (default :meth:`CaseInstance.parse`).
    to_case : callable
        ``(T) -> case dict or None``: the one way back, the case a refuted instance is
        reported, stored and re-checked as (default :meth:`CaseInstance.to_case`, the
        dict as written).
    failure_kinds : tuple of str
        The ways the conclusion can fail, strongest first; each kind is shrunk apart and
        reported, strongest first.
    not_reached : str
        The part of the class the paper states that the search cannot draw, said in the
        evidence and the report (empty when the whole class is reached).
    identity : callable or None
        ``(T) -> hashable``: an exact key of a typed instance, equal for two instances only
        when the hypotheses and the check cannot tell them apart (every value they read,
        exactly). When a refuted instance's printed case types to an instance with the same
        key, :func:`theorems.campaign.confirm` takes the first check as the check of the
        printed case instead of running it again. None (the default): always run again.
    setting : tuple of Hypothesis
        The text's own setting beyond the hypotheses: its standing assumptions where the
        statement relies on them (a marginally stable A, unit weights where a remark derives
        with them) and non-degeneracy (something is coupled and injected). They rank the
        counterexamples, never filter them: within a failure kind, those in the setting come
        first, then those meeting more of it, then the smaller; the search pushes toward
        them and shrinks those in the setting apart from the others. Evaluated only on
        instances that meet the hypotheses.
    figure : callable or None
        ``(T) -> theorems.plots.Figure or None``: the figure of a counterexample, as plot data
        from the claim's own dynamics (what the claim is about: an estimation error, a
        deviation against distance, a matrix quantity against ``k``), which the report draws
        (:func:`reports.figures.plot_figure`); returning None: no figure. None (the default):
        the engine's generic figure, the counterexample simulated by :mod:`sim` with the
        standard or resilient protocol when it is a case the simulator runs, else none.
    certificate : callable or None
        ``(T, Outcome) -> verify.certificates.Witness or None``: the exact witness data of a
        proved or refuted instance (docs/certificates.md), from the claim's own exact
        computation; the campaign wraps it into the certificate document of each proved or
        refuted paper instance, corpus entry and ``check --case`` case
        (:func:`verify.certificates.document`, which refuses a witness whose steps give another
        verdict). None (the default), or a None returned: no certificate, and the report counts
        the instance among those without a complete one.
    """

    id: str
    statement: str
    check: Callable[[T], Outcome] | None
    where: str = ""
    hypotheses: tuple[Hypothesis[T], ...] = ()
    paper_instances: Callable[[], Sequence[Instance]] = no_instances
    strategy: Callable[[], SearchStrategy[dict[str, Any]]] | None = None
    method: str = ""
    extra: Callable[[], Sequence[Outcome]] | None = None
    aggregate: Callable[[Sequence[Outcome]], str] | None = None
    prepare: Callable[[dict[str, Any]], T] = CaseInstance.parse  # type: ignore[assignment]
    to_case: Callable[[T], dict[str, Any] | None] = CaseInstance.to_case  # type: ignore[assignment]
    failure_kinds: tuple[str, ...] = ("refuted",)
    not_reached: str = ""
    identity: Callable[[T], Hashable] | None = None
    setting: tuple[Hypothesis[T], ...] = ()
    figure: Callable[[T], Figure | None] | None = None
    certificate: Callable[[T, Outcome], Witness | None] | None = None

    def __post_init__(self) -> None:
        if not self.method and self.check is not None:
            object.__setattr__(self, "method", _first_sentence(self.check))

    def outside_setting(self, data: T) -> tuple[str, ...]:
        """The names of the :attr:`setting` predicates ``data`` does not meet (empty: in the text's setting)."""
        return tuple(h.name for h in self.setting if not call(self.id, ClaimPhase.SETTING, h.holds, data, part=h.name))

    def setting_rank(self, outside: tuple[str, ...] | None) -> int:
        """How far an outcome's case is from the text's setting: 0 in it (or without a setting), else the
        number of predicates it misses; one more than all of them when not evaluated."""
        if not self.setting:
            return 0
        return len(self.setting) + 1 if outside is None else len(outside)

    def failed_hypotheses(self, data: T) -> list[str]:
        """The first hypothesis ``data`` does not satisfy, as a one-element list (empty if all hold).

        Hypotheses are evaluated in order and later ones are not evaluated once one
        fails: a later hypothesis may presuppose an earlier one (an attack table to
        read, a spanning tree). An exception inside one is a
        :class:`theorems.paper_code.PaperCodeError` naming the claim and the hypothesis.
        """
        for h in self.hypotheses:
            if not call(self.id, ClaimPhase.HYPOTHESIS, h.holds, data, part=h.name):
                return [h.name]
        return []

    def kind_rank(self, kind: str) -> int:
        """Position of a failure kind in :attr:`failure_kinds` (unknown kinds last)."""
        return self.failure_kinds.index(kind) if kind in self.failure_kinds else len(self.failure_kinds)
