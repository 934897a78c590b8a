"""The papers the suite checks: a :class:`Paper` record per paper, and claim lookup by id.

A paper is a package (or a user's ``.py`` file) that defines ``PAPER``, a :class:`Paper`:
its claim ids in the paper's order, its claims (built on first use), the figures its
report reproduces, and where its scenario files and corpus of counterexamples live. The
engine knows the registered papers only through this module, which imports a paper's
package on first use (:func:`papers`), so importing :mod:`theorems` stays cheap.

Claim ids are bare (``"theorem-4"``, in the given or the default paper) or namespaced
(``"mustafa-modares/theorem-4"``).
"""

from __future__ import annotations

import difflib
import hashlib
import importlib
import importlib.util
import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sim import Case
from sim.case import validate_spec

from .claim import Claim
from .paper_code import ClaimPhase, call

if TYPE_CHECKING:  # annotations only: importing the registry stays cheap
    from verify.certify import CheckedDesign
    from verify.verdict import Verdict

    from .stated_ranges import StatedRanges

#: The paper of bare claim ids when none is given.
DEFAULT_PAPER = "mustafa-modares"

#: The packages of the papers registered on first use (:func:`papers`).
_BUILTIN = ("theorems.papers.mustafa_modares",)

_REGISTERED: dict[str, Paper] = {}


class UnknownClaim(LookupError):
    """A claim id that is not in a paper's catalogue (or not executable yet)."""


class PaperError(LookupError):
    """A paper that cannot be found or loaded; the message names the spec, what was expected and found."""


@dataclass(frozen=True)
class PaperFigure:
    """A figure of the paper that its report reproduces from a scenario file.

    Attributes
    ----------
    id : str
        The paper's name of the figure (``"lf1"``).
    example : str
        The scenario file in the paper's :attr:`Paper.examples` folder that reproduces it.
    caption : str
        What the paper says the figure shows.
    claim : str
        The claim whose verdict says what the suite found.
    key : str or None
        The prefix of the claim's statements (in its paper instances' evidence) that speak
        of this figure; None when the claim's status and summary speak of it.
    """

    id: str
    example: str
    caption: str
    claim: str
    key: str | None


@dataclass(frozen=True)
class Paper:
    """One paper: its catalogue of claims, its figures and its folders.

    Attributes
    ----------
    id : str
        The paper's id, the namespace of its claim ids (``"mustafa-modares"``).
    title : str
        The title of its report.
    catalogue : tuple of str
        Every claim id of the paper, in the paper's order.
    claims : callable
        ``() -> dict[str, Claim]``: the executable claims by id, in catalogue order, built
        on first call (claim modules are imported then).
    figures : tuple of PaperFigure
        The simulation figures its report reproduces.
    examples : pathlib.Path or None
        The folder of its scenario files (the figures' ``example`` files).
    corpus : pathlib.Path or None
        The folder of its committed counterexamples (:mod:`theorems.corpus`), one
        subfolder per claim id; None when it keeps none.
    out : str
        The default folder of its report.
    reference : str
        The paper's full title, as its report cites it (empty: "the paper").
    design_checks : callable or None
        ``(CheckedDesign) -> Sequence[Verdict]``: the checks the paper adds to ``certify``
        and ``sweep`` for a design (:func:`verify.certify.certify`), after ``compensator`` and
        before ``hinf``; none where they do not apply. None: the paper adds no check.
    check_advice : mapping
        What to change, by check id, when one of its design checks is refuted, inconclusive
        or vacuous (the certificate's advice).
    stated_ranges : callable or None
        ``(Case, (c_low, c_high)) -> theorems.stated_ranges.StatedRanges``: the ranges of ``c`` and
        ``theta`` the paper states for a design across a window of ``c``, drawn and printed
        by ``certify --region`` and ``sweep``. None: the paper states none.
    validate : callable
        ``(case dict, source) -> sim.Case or None``: the paper's schema, what every case
        from outside is checked against before a claim's :attr:`Claim.prepare` types it
        (``check --case FILE``, the corpus, a counterexample's simulator cross-check). It
        raises :class:`sim.CaseError` with one line naming ``source`` or the field. Default
        :func:`sim.case.validate_spec`, the case schema of docs/contracts.md (graphs with a
        spanning tree); a paper about other digraphs passes e.g.
        ``functools.partial(validate_spec, spanning_tree=False)``. It returns the
        :class:`sim.Case` the reference simulator runs, or None when its instances are not
        simulator cases (then nothing is cross-checked by simulation).
    """

    id: str
    title: str
    catalogue: tuple[str, ...]
    claims: Callable[[], dict[str, Claim]]
    figures: tuple[PaperFigure, ...] = ()
    examples: Path | None = None
    corpus: Path | None = None
    out: str = "reports/paper"
    reference: str = ""
    design_checks: Callable[[CheckedDesign], Sequence[Verdict]] | None = None
    check_advice: Mapping[str, str] = field(default_factory=dict)
    stated_ranges: Callable[[Case, tuple[Fraction, Fraction]], StatedRanges] | None = None
    validate: Callable[[dict[str, Any], str], Case | None] = validate_spec


def register(paper: Paper) -> Paper:
    """Add a paper to the registry (again the same record: no change).

    Raises
    ------
    ValueError
        When another paper with the same id is registered.
    """
    known = _REGISTERED.get(paper.id)
    if known is not None and known is not paper:
        raise ValueError(f"paper id {paper.id!r} is registered already; expected a new id")
    _REGISTERED[paper.id] = paper
    return paper


def papers() -> dict[str, Paper]:
    """The registered papers by id (the built-in ones are imported and registered on first call)."""
    for name in _BUILTIN:
        register(importlib.import_module(name).PAPER)
    return dict(_REGISTERED)


def get_paper(paper_id: str) -> Paper:
    """The registered paper with this id.

    Raises
    ------
    PaperError
        With a message naming the registered ids.
    """
    known = papers()
    if paper_id not in known:
        raise PaperError(f"unknown paper {paper_id!r}; expected one of: {', '.join(known)}{did_you_mean(paper_id, known)}")
    return known[paper_id]


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """``"; did you mean 'x'?"`` (or ``'x' or 'y'``) for the known names closest to a mistyped one; empty when none is close.

    The closeness is :func:`difflib.get_close_matches`' (ratio at least 0.6, at most three names).
    """
    close = difflib.get_close_matches(name, list(known), n=3)
    return f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""


def from_user(spec: str | None) -> bool:
    """Whether the paper ``spec`` names (``--paper``) is a user's: a ``.py`` file, or a module outside this suite's packages.

    None (no ``--paper``) and a registered id are this suite's own papers. An exception in a
    user's paper is reported as an error in that file; in the suite's own, as an internal error.
    """
    if spec is None or spec in papers():
        return False
    if spec.endswith(".py") or Path(spec).is_file():
        suite, path = Path(__file__).resolve().parents[1], Path(spec).resolve()
        return not any(path.is_relative_to(suite / package) for package in _SUITE_PACKAGES)
    return spec.split(".")[0] not in _SUITE_PACKAGES


#: The packages of this suite: a paper module or file inside one of them is the suite's own.
_SUITE_PACKAGES = ("sim", "verify", "theorems", "reports", "benchmarks")


def _paper_of(module: object, spec: str, where: str) -> Paper:
    found = getattr(module, "PAPER", None)
    if not isinstance(found, Paper):
        what = "no PAPER" if found is None else f"PAPER of type {type(found).__name__}"
        raise PaperError(f"paper {spec!r}: expected {where} that defines PAPER, a theorems.Paper; found {what}")
    return found


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return f"{type(exc).__name__}: {text.splitlines()[0]}" if text else type(exc).__name__


def _load_file(spec: str) -> Paper:
    path = Path(spec)
    if not path.is_file():
        raise PaperError(f"paper {spec!r}: expected a .py file that defines PAPER; found no such file")
    name = "_dmas_verify_paper_" + hashlib.sha256(str(path.resolve()).encode()).hexdigest()[:16]
    if name in sys.modules:  # the same file, loaded before: the same record
        return _paper_of(sys.modules[name], spec, "a .py file")
    location = importlib.util.spec_from_file_location(name, path)
    if location is None or location.loader is None:
        raise PaperError(f"paper {spec!r}: expected a .py file that Python can import; found none")
    module = importlib.util.module_from_spec(location)
    sys.modules[name] = module
    try:
        location.loader.exec_module(module)
    except Exception as exc:  # the user's file: its error is bad input, said in one line
        del sys.modules[name]
        raise PaperError(f"paper {spec!r}: expected a .py file that imports; found {_one_line(exc)}") from None
    return _paper_of(module, spec, "a .py file")


def _load_module(spec: str) -> Paper:
    try:
        found = importlib.util.find_spec(spec)
    except (ImportError, ValueError):
        found = None
    if found is None:
        raise PaperError(f"paper {spec!r}: expected a registered paper id ({', '.join(papers())}), an importable "
                         f"module or a .py file that defines PAPER; found none of these{did_you_mean(spec, papers())}")
    try:
        module = importlib.import_module(spec)
    except Exception as exc:  # the user's module: its error is bad input, said in one line
        raise PaperError(f"paper {spec!r}: expected a module that imports; found {_one_line(exc)}") from None
    return _paper_of(module, spec, "a module")


#: The spec each paper that :func:`load_paper` loaded from a module or file came from, by the record's identity.
_SOURCES: dict[int, tuple[Paper, str]] = {}


def paper_spec(paper: Paper) -> str:
    """The spec that loads ``paper`` again in another process (:func:`load_paper`): its id when
    registered, else the module or the absolute ``.py`` path it was loaded from.

    Raises
    ------
    PaperError
        For a paper neither registered nor loaded by :func:`load_paper` (built in place).
    """
    if papers().get(paper.id) is paper:
        return paper.id
    if id(paper) in _SOURCES:
        return _SOURCES[id(paper)][1]
    raise PaperError(f"paper {paper.id!r}: expected a registered paper or one loaded by load_paper (a worker process "
                     "loads it again); found one built in place")


def load_paper(spec: str) -> Paper:
    """The paper a user names: a registered paper id, an importable module, or a ``.py`` file.

    A module or file must define ``PAPER``, a :class:`Paper`; it is not registered (pass
    the record on, e.g. to :func:`get_claim`). A file is imported with
    :func:`importlib.util.spec_from_file_location`, once per path.

    Parameters
    ----------
    spec : str
        ``"mustafa-modares"``, ``"my_package.my_paper"`` or ``"path/to/claims.py"``.

    Raises
    ------
    PaperError
        With one line naming ``spec``, what was expected and what was found.
    """
    if spec in papers():
        return get_paper(spec)
    if spec.endswith(".py") or Path(spec).is_file():
        paper, source = _load_file(spec), str(Path(spec).resolve())
    else:
        paper, source = _load_module(spec), spec
    _SOURCES[id(paper)] = (paper, source)
    return paper


def _resolve(paper: Paper | str | None) -> Paper:
    if isinstance(paper, Paper):
        return paper
    return get_paper(DEFAULT_PAPER if paper is None else paper)


def executable_claims(paper: Paper | str | None = None) -> dict[str, Claim]:
    """The claims of a paper (default :data:`DEFAULT_PAPER`) that can be checked, by id, in catalogue order.

    An exception in the paper's ``claims()`` is a :class:`theorems.paper_code.PaperCodeError`.
    """
    return call("", ClaimPhase.CLAIMS, _resolve(paper).claims)


def get_claim(claim_id: str, paper: Paper | str | None = None) -> Claim:
    """The claim with this id.

    Parameters
    ----------
    claim_id : str
        A bare id of ``paper`` (``"theorem-4"``) or a namespaced one
        (``"mustafa-modares/theorem-4"``, the paper named by its id: ``paper`` itself or
        a registered one).
    paper : Paper or str, optional
        The paper of bare ids (a record or a registered id); default :data:`DEFAULT_PAPER`.

    Raises
    ------
    UnknownClaim
        With a message naming the known ids (or papers), and the closest ones (:func:`did_you_mean`).
    """
    home = _resolve(paper)
    if "/" in claim_id:
        prefix, bare = claim_id.split("/", 1)
        if prefix != home.id:
            known = papers()
            if prefix not in known:
                raise UnknownClaim(f"unknown paper {prefix!r} in claim id {claim_id!r}; expected one of: "
                                   f"{', '.join(sorted({home.id, *known}))}{did_you_mean(prefix, {home.id, *known})}")
            home = known[prefix]
        claim_id = bare
    claims = executable_claims(home)
    if claim_id in claims:
        return claims[claim_id]
    if claim_id in home.catalogue:
        raise UnknownClaim(f"claim {claim_id!r} is in the catalogue but not executable yet; executable: {', '.join(claims)}")
    raise UnknownClaim(f"unknown claim id {claim_id!r}; expected one of: {', '.join(home.catalogue)}"
                       f"{did_you_mean(claim_id, home.catalogue)}")
