"""Certificates (format version 1, docs/certificates.md): the exact witness data of a decided verdict.

A certificate is one JSON document per ``proved`` or ``refuted`` verdict that a small separate
checker (``checker/``) re-verifies without the engine. This module builds the statement-kind
parts from the engine's own exact computations, paper-free:

- :func:`consensus_witness`: the ``consensus`` statement (the ``consensus`` check of ``certify``,
  Theorem 1's condition): ``Lhat``, ``Ltilde``, the exact characteristic polynomial of the
  disagreement dynamics ``I kron A - c Ltilde kron BK`` and its exact Schur-Cohn reflections
  (:func:`schur_cohn`), up to :data:`MAX_WHOLE_STATES` states; beyond it, or on a leader's
  augmented graph, no steps, and ``rests_on_engine`` names the per-mode decision;
- :func:`left_null_vector_witness`: ``r^T Lhat = 0``, ``sum r = 1`` and the signs of ``r``;
- :func:`quadratic_form_witness`: an exact ``x`` with ``x^T M x > 0``,
  ``M = Lhat^T Lhat - 2 Lhat`` (a refutation of negative semidefiniteness).

:func:`document` wraps a :class:`Witness` with the statement and the case into the whole
document, :func:`to_bytes` gives its deterministic bytes and :func:`file_name` its file name.
Every number of ``values`` and ``steps`` is an exact string or an integer (:func:`exact_only`
refuses a float); the document carries no time.
"""

from __future__ import annotations

import enum
import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from flint import fmpq, fmpq_mat, fmpq_poly, fmpz_poly

from sim import Case, Digraph

from .exact import eye, kron, to_fmpq
from .spectrum import exact_normalized_laplacian
from .systems import deflation, design_values
from .verdict import Status, to_jsonable

#: The ``format`` field of every certificate.
FORMAT = "dmas-verify certificate"
#: The format version this module writes.
VERSION = 1
#: Most states ``(N - 1) n`` of the disagreement dynamics a ``consensus`` certificate carries whole
#: (its characteristic polynomial and reflections); beyond it the decision rests on the engine.
MAX_WHOLE_STATES = 60
#: Most characters of exact numbers a ``consensus`` certificate's charpoly and reflections may carry: a DARE gain's
#: binary values make the Schur-Cohn numbers grow with every step (60 states: megabytes, seconds to recheck);
#: beyond it the certificate carries no steps and says the decision rests on the engine.
MAX_WITNESS_DIGITS = 200_000


class Kind(enum.StrEnum):
    """The statement kinds of format version 1."""

    CONSENSUS = "consensus"
    LEFT_NULL_VECTOR = "left-null-vector"
    QUADRATIC_FORM = "quadratic-form"


@dataclass(frozen=True)
class Witness:
    """The statement-kind part of a certificate: what :func:`document` adds the statement and case to.

    Attributes
    ----------
    kind : Kind
        The statement kind.
    values : dict
        The exact inputs the statement is about (exact strings, integers, lists of them).
    method : str
        One line: what the steps show.
    steps : tuple of dict
        The exact steps, in order; empty when the decision rests on the engine.
    shows : Status or None
        The verdict the steps give (``PROVED`` or ``REFUTED``); None without steps.
    rests_on_engine : tuple of str
        The parts of the decision the checker cannot re-verify; empty: the certificate is complete.
    derived_by : dict
        For each value the case does not write explicitly, how the engine derived it.
    reading : str or None
        The reading of the statement decided, where the claim names one.
    """

    kind: Kind
    values: dict[str, Any]
    method: str
    steps: tuple[dict[str, Any], ...]
    shows: Status | None
    rests_on_engine: tuple[str, ...] = ()
    derived_by: dict[str, str] = field(default_factory=dict)
    reading: str | None = None

    @property
    def complete(self) -> bool:
        """Whether nothing rests on the engine."""
        return not self.rests_on_engine


class CertificateError(ValueError):
    """A certificate that would not be true: its steps do not give the verdict, or a float slipped in."""


# --- exact JSON ------------------------------------------------------------------------------


def exact(x: fmpq | Fraction | int) -> str:
    """One exact number as the format writes it: ``"p/q"`` or ``"p"`` (flint's ``str(fmpq)``)."""
    return str(to_fmpq(x) if not isinstance(x, fmpq) else x)


def matrix(M: fmpq_mat) -> list[list[str]]:
    """An exact matrix as a list of rows of exact strings."""
    return [[exact(M[i, j]) for j in range(M.ncols())] for i in range(M.nrows())]


def exact_only(value: Any, where: str = "certificate") -> None:
    """Refuse a float (or anything but strings, integers, booleans, None, lists and dicts of them).

    Raises
    ------
    CertificateError
        Naming the first place where something else was found.
    """
    if isinstance(value, float):
        raise CertificateError(f"{where}: expected an exact number (an integer or a 'p/q' string); found the float {value!r}")
    if isinstance(value, Mapping):
        for k, v in value.items():
            exact_only(v, f"{where}.{k}")
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            exact_only(v, f"{where}[{i}]")
    elif value is not None and not isinstance(value, (str, int)):
        raise CertificateError(f"{where}: expected JSON of exact numbers; found {type(value).__name__}")


def edges(graph: Digraph) -> list[list[int | str]]:
    """The graph's edges ``[from, to, weight]`` on agents ``1..N`` with exact weights, sorted."""
    recv, send, w = graph.edge_arrays
    rows = sorted((int(j) + 1, int(i) + 1, exact(graph.exact_weight(int(i), int(j), float(wt))))
                  for i, j, wt in zip(recv, send, w))
    return [list(e) for e in rows]


def graph_values(graph: Digraph) -> dict[str, Any]:
    """``{"edges": ..., "agents": N}``: a graph's part of ``values``."""
    return {"edges": edges(graph), "agents": graph.n}


def laplacian_step(graph: Digraph) -> tuple[fmpq_mat, dict[str, Any]]:
    """``Lhat`` of the graph exactly, and its ``laplacian`` step."""
    lhat = exact_normalized_laplacian(graph)
    return lhat, {"step": "laplacian", "Lhat": matrix(lhat)}


def _graph_derived_by(spec: Mapping[str, Any]) -> dict[str, str]:
    graph = spec.get("graph", {})
    if isinstance(graph, Mapping) and "edges" in graph:
        return {}
    name = graph.get("name") if isinstance(graph, Mapping) else None
    return {"edges": f"the named graph {name!r} of the case schema" if name else "the case's graph as the engine built it"}


# --- Schur-Cohn --------------------------------------------------------------------------------


def schur_cohn(coefficients: Sequence[fmpq]) -> tuple[bool, list[fmpq]]:
    """The exact Schur-Cohn recursion on a real polynomial: whether every root has modulus < 1.

    With ``p`` of degree ``m``, ``k = p(0) / lead(p)``; ``|k| >= 1`` means not Schur (the
    reflections end with that ``k``); otherwise ``p <- (lead(p) p - p(0) p*) / z`` (``p*`` the
    reversed polynomial, degree ``m - 1``) and on. The recursion runs on integer coefficients
    (the polynomial times its denominator), each new ``p`` divided by its content (scaling
    changes no ``k``), in flint's polynomial arithmetic.
    The ball version on a matrix's characteristic polynomial is :func:`verify.modes._schur_cohn`.

    Parameters
    ----------
    coefficients : sequence of fmpq
        ``p``'s coefficients, lowest degree first, the last nonzero.

    Returns
    -------
    (bool, list of fmpq)
        Schur or not, and the reflections ``k_1, k_2, ...`` computed.
    """
    if not coefficients or coefficients[-1] == 0:
        raise ValueError("coefficients: expected a polynomial with a nonzero leading coefficient (lowest degree first)")
    p = fmpq_poly([to_fmpq(c) for c in coefficients]).numer()  # the same roots, integer coefficients
    reflections: list[fmpq] = []
    while p.degree() > 0:
        m = p.degree()
        a = p.coeffs()
        k = fmpq(a[0], a[m])
        reflections.append(k)
        if abs(k) >= 1:
            return False, reflections
        p = (a[m] * p - a[0] * fmpz_poly(a[::-1])).right_shift(1)
        g = p.content()
        p = fmpz_poly([c // g for c in p.coeffs()]) if g > 1 else p
    return True, reflections


# --- the statement kinds -------------------------------------------------------------------------


CONSENSUS_METHOD = ("Lhat from the exact weights, Ltilde = S Lhat E on R^N / span(1), the exact characteristic "
                    "polynomial of I kron A - c Ltilde kron BK and its exact Schur-Cohn reflections: consensus for "
                    "every x(0) iff every |k| < 1")


def consensus_witness(case: Case) -> Witness:
    """The ``consensus`` statement on a case's design and graph, from the engine's exact values.

    ``values``: ``A``, ``BK`` (the exact product, :func:`verify.systems.design_values`), ``c``,
    the graph's ``edges`` and ``agents``. Steps ``laplacian``, ``deflation``, ``charpoly`` and
    ``schur-cohn`` up to :data:`MAX_WHOLE_STATES` states of ``I kron A - c Ltilde kron BK``;
    without steps (resting on the engine's per-mode decision) beyond it and for a leader's
    augmented graph.
    """
    spec = case.spec
    values = design_values(case.design)
    n, N = values.A.nrows(), case.graph.n
    data = {"A": matrix(values.A), "BK": matrix(values.BK), "c": exact(values.c), **graph_values(case.graph)}
    derived: dict[str, str] = {}
    agents = spec.get("agents", {})
    if not (isinstance(agents, Mapping) and "A" in agents and "B" in agents):
        name = agents.get("model") if isinstance(agents, Mapping) else None
        derived["A"] = f"the named model {name!r} of the case schema" if name else "the case's model as the engine built it"
    gain = spec.get("gain", {})
    if not (isinstance(gain, Mapping) and "K" in gain):
        derived["BK"] = ("the product of B and K, the design's gain (scipy's DARE gain of gain.Q, gain.R, "
                         "as its binary value)")
    elif "BK" not in derived and "A" in derived:
        derived["BK"] = "the product of the named model's B and K as written"
    derived.update(_graph_derived_by(spec))
    states = (N - 1) * n
    if case.leader is not None or states > MAX_WHOLE_STATES:
        why = ("a leader's augmented graph (not a statement of version 1)" if case.leader is not None
               else f"(N - 1) n = {states} states, beyond the whole-matrix limit of {MAX_WHOLE_STATES}")
        return Witness(Kind.CONSENSUS, data, CONSENSUS_METHOD, (), None,
                       (f"per-mode ball enclosures of Lhat's spectrum and Schur certificates of A - c lambda BK ({why})",),
                       derived)
    lhat, laplacian = laplacian_step(case.graph)
    _, ltilde = deflation(lhat)
    disagreement = kron(eye(N - 1), values.A) - kron(ltilde, values.BK) * to_fmpq(values.c)
    coeffs = disagreement.charpoly().coeffs()
    schur, reflections = schur_cohn(coeffs)
    digits = sum(len(exact(x)) for x in (*coeffs, *reflections))
    if digits > MAX_WITNESS_DIGITS:
        return Witness(Kind.CONSENSUS, data, CONSENSUS_METHOD, (), None,
                       (f"per-mode ball enclosures of Lhat's spectrum and Schur certificates of A - c lambda BK (the "
                        f"whole matrix's Schur-Cohn numbers have {digits} digits, beyond {MAX_WITNESS_DIGITS})",),
                       derived)
    steps = (laplacian, {"step": "deflation", "Ltilde": matrix(ltilde)},
             {"step": "charpoly", "of": "I (x) A - c Ltilde (x) BK", "coefficients": [exact(x) for x in coeffs]},
             {"step": "schur-cohn", "schur": schur, "reflection": [exact(k) for k in reflections]})
    return Witness(Kind.CONSENSUS, data, CONSENSUS_METHOD, steps, Status.PROVED if schur else Status.REFUTED, (), derived)


def left_null_vector_witness(graph: Digraph, r: Sequence[fmpq], spec: Mapping[str, Any]) -> Witness:
    """``r^T Lhat = 0``, ``sum r = 1``, ``r_i > 0`` on the root set and ``r_i = 0`` elsewhere (Lemma 1).

    Parameters
    ----------
    graph : Digraph
        The graph.
    r : sequence of fmpq
        The engine's exact left null vector (:func:`verify.attacks.exact_left_null_vector`).
    spec : dict
        The case as written (for ``derived_by``).
    """
    lhat, laplacian = laplacian_step(graph)
    roots = sorted(int(a) + 1 for a in graph.root_set)
    others = [i for i in range(1, graph.n + 1) if i not in roots]
    rq = [to_fmpq(x) if not isinstance(x, fmpq) else x for x in r]
    null = all(sum((rq[i] * lhat[i, j] for i in range(graph.n)), fmpq(0)) == 0 for j in range(graph.n))
    signs = all(rq[i - 1] > 0 for i in roots) and all(rq[i - 1] == 0 for i in others)
    ok = null and sum(rq, fmpq(0)) == 1 and signs
    step = {"step": "left-null-vector", "r": [exact(x) for x in rq], "positive": roots, "zero": others}
    return Witness(Kind.LEFT_NULL_VECTOR, graph_values(graph),
                   "r^T Lhat = 0 and sum r = 1 exactly, r_i > 0 on the agents listed positive (the root set, the "
                   "agents that reach every agent) and r_i = 0 on the others",
                   (laplacian, step), Status.PROVED if ok else Status.REFUTED, (), _graph_derived_by(spec))


QUADRATIC_FORM_READING = "x^T M x <= 0 for every real x, M = Lhat^T Lhat - 2 Lhat"


def quadratic_form_witness(graph: Digraph, x: Sequence[fmpq] | None, spec: Mapping[str, Any]) -> Witness:
    """``x^T M x > 0`` exactly for ``M = Lhat^T Lhat - 2 Lhat``: negative semidefiniteness refuted.

    Parameters
    ----------
    graph : Digraph
        The graph.
    x : sequence of fmpq or None
        The engine's witness; None when it found none (the refutation then rests on the
        engine's exact test of the symmetric part, and the certificate has no steps).
    spec : dict
        The case as written (for ``derived_by``).
    """
    method = "x^T (Lhat^T Lhat - 2 Lhat) x > 0 exactly for the x given: the form is not negative semidefinite"
    if x is None:
        return Witness(Kind.QUADRATIC_FORM, graph_values(graph), method, (), None,
                       ("the exact positive-semidefiniteness test of the symmetric part (no rational witness x found)",),
                       _graph_derived_by(spec), QUADRATIC_FORM_READING)
    lhat, laplacian = laplacian_step(graph)
    M = lhat.transpose() * lhat - 2 * lhat
    xq = [to_fmpq(v) if not isinstance(v, fmpq) else v for v in x]
    value = (fmpq_mat([xq]) * M * fmpq_mat([[v] for v in xq]))[0, 0]
    step = {"step": "witness", "x": [exact(v) for v in xq], "value": exact(value)}
    return Witness(Kind.QUADRATIC_FORM, graph_values(graph), method, (laplacian, step),
                   Status.REFUTED if value > 0 else None, (), _graph_derived_by(spec), QUADRATIC_FORM_READING)


def engine_witness(kind: Kind, values: dict[str, Any], decision: str, method: str,
                   derived_by: Mapping[str, str] | None = None, reading: str | None = None) -> Witness:
    """A witness without steps: the whole ``decision`` rests on the engine (counted as not complete)."""
    return Witness(kind, values, method, (), None, (decision,), dict(derived_by or {}), reading)


# --- the document -----------------------------------------------------------------------------------


def document(witness: Witness, statement_id: str, verdict: Status, case: Mapping[str, Any], instance: str,
             paper: str | None = None) -> dict[str, Any]:
    """The whole certificate of one decided verdict.

    Parameters
    ----------
    witness : Witness
        The statement-kind part.
    statement_id : str
        The check id (``"consensus"``) or claim id.
    verdict : Status
        The engine's verdict, ``PROVED`` or ``REFUTED``.
    case : dict
        The case as written (decimals become JSON numbers where a float carries them exactly, else
        exact strings: :func:`verify.verdict.to_jsonable`, as in the verdicts' JSON).
    instance : str
        What the verdict is about: the case file as given, or the claim instance's label.
    paper : str or None
        The paper's id for a claim; None for a paper-free check.

    Raises
    ------
    CertificateError
        If the verdict is neither proved nor refuted, if the witness's steps give another
        verdict, or if a float is in ``values`` or ``steps``.
    """
    if verdict not in (Status.PROVED, Status.REFUTED):
        raise CertificateError(f"verdict: expected proved or refuted; found {verdict.value}")
    if witness.steps and witness.shows is not verdict:
        shown = witness.shows.value if witness.shows is not None else "no verdict"
        raise CertificateError(f"{statement_id} on {instance}: the engine's verdict is {verdict.value}, but the exact "
                               f"steps of the certificate show {shown}")
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "statement": {"kind": str(witness.kind), "id": statement_id, "paper": paper, "instance": instance,
                      "reading": witness.reading},
        "verdict": verdict.value,
        "case": to_jsonable(dict(case), "case"),
        "values": witness.values,
        "derived_by": witness.derived_by,
        "method": witness.method,
        "steps": list(witness.steps),
        "rests_on_engine": list(witness.rests_on_engine),
    }
    exact_only(doc["values"], "values")
    exact_only(doc["steps"], "steps")
    return doc


def is_complete(doc: Mapping[str, Any]) -> bool:
    """Whether a certificate document has steps and nothing resting on the engine."""
    return bool(doc["steps"]) and not doc["rests_on_engine"]


def to_bytes(doc: Mapping[str, Any]) -> bytes:
    """The document's file bytes: UTF-8 JSON, one space indentation, keys in the document's order,
    a final newline; the same document gives the same bytes."""
    return (json.dumps(doc, indent=1, ensure_ascii=False, allow_nan=False) + "\n").encode("utf-8")


def slug(text: str) -> str:
    """``text`` in lowercase letters, digits and ``-`` only (runs of anything else become one ``-``)."""
    out = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")
    return out or "instance"


def file_name(doc: Mapping[str, Any]) -> str:
    """``<statement id>--<instance slug>.json``."""
    statement = doc["statement"]
    return f"{slug(statement['id'])}--{slug(statement['instance'])}.json"
