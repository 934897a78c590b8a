"""The steps of each statement kind, each recomputed from ``values`` and compared with its record.

A step function gets the :class:`State` (the values and what earlier steps built), the step's
record and the certificate's verdict; it raises :class:`~checker.rationals.Mismatch` at the
first difference, and returns the conclusion (the verdict the steps give) at a final step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from flint import fmpq, fmpq_mat

from . import algebra
from .rationals import Mismatch, describe, exact, integer, matrix, show, vector
from .reading import Values

#: Most agents of a graph the checker builds Lhat for.
MAX_AGENTS = 2000
#: Largest disagreement matrix, (N - 1) n, the checker builds whole.
MAX_DIMENSION = 60
DISAGREEMENT = "I (x) A - c Ltilde (x) BK"
SYMMETRIC_PART = "-(M + M^T)/2"


@dataclass
class State:
    """The statement's values and the matrices built so far."""

    values: Values
    built: dict[str, Any] = field(default_factory=dict)


def _keys(record: dict[str, Any], required: tuple[str, ...], optional: tuple[str, ...] = ()) -> None:
    allowed = ("step", *required, *optional)
    unknown = sorted(set(record) - set(allowed))
    missing = [k for k in required if k not in record]
    if unknown or missing:
        what = f"unknown key {unknown[0]!r}" if unknown else f"missing key {missing[0]!r}"
        raise Mismatch(f"{what}; expected the keys {', '.join(allowed)}")


def _equal(mine: fmpq_mat, record: Any, name: str) -> None:
    if mine.nrows() == 0:  # one agent: Ltilde is 0 x 0
        if record != []:
            raise Mismatch(f"{name}: expected [] (0 x 0); found {describe(record)}")
        return
    given = matrix(record, name, shape=(mine.nrows(), mine.ncols()))
    for i in range(mine.nrows()):
        for j in range(mine.ncols()):
            if given[i, j] != mine[i, j]:
                raise Mismatch(f"{name}[{i + 1}][{j + 1}]: expected {show(mine[i, j])}; found {show(given[i, j])}")


def _list(mine: list[fmpq], record: Any, name: str) -> None:
    if not isinstance(record, list) or len(record) != len(mine):
        raise Mismatch(f"{name}: expected {len(mine)} exact numbers; found {describe(record)}")
    for i, (a, b) in enumerate(zip(mine, vector(record, name, len(mine)))):
        if a != b:
            raise Mismatch(f"{name}[{i + 1}]: expected {show(a)}; found {show(b)}")


def _lhat(state: State) -> fmpq_mat:
    L: fmpq_mat = state.built["Lhat"]
    return L


def laplacian(state: State, record: dict[str, Any], verdict: str) -> str | None:
    """``Lhat = (I + D)^-1 (D - Adj)``, with ``Lhat 1 = 0``."""
    _keys(record, ("Lhat",))
    v = state.values
    if v.agents > MAX_AGENTS:
        raise Mismatch(f"N = {v.agents}: beyond the checker's limit of {MAX_AGENTS} agents for Lhat")
    L = algebra.normalized_laplacian(v.agents, v.edges)
    if any(algebra.row_sums(L)):
        raise Mismatch("Lhat 1 != 0")  # never, by construction; the deflation rests on it
    _equal(L, record["Lhat"], "Lhat")
    state.built["Lhat"] = L
    return None


def _matrices(state: State) -> tuple[fmpq_mat, fmpq_mat, fmpq]:
    v = state.values
    if v.A is None or v.BK is None or v.c is None:
        raise Mismatch("values: a consensus statement needs A, BK and c")
    size = (v.agents - 1) * v.A.nrows()
    if size > MAX_DIMENSION:
        raise Mismatch(f"(N - 1) n = {size}: beyond the checker's whole-matrix limit of {MAX_DIMENSION}")
    return v.A, v.BK, v.c


def deflation(state: State, record: dict[str, Any], verdict: str) -> str | None:
    """``Ltilde = S Lhat E``."""
    _keys(record, ("Ltilde",))
    _matrices(state)
    Lt = algebra.deflation(_lhat(state))
    _equal(Lt, record["Ltilde"], "Ltilde")
    state.built["Ltilde"] = Lt
    return None


def charpoly(state: State, record: dict[str, Any], verdict: str) -> str | None:
    """The characteristic polynomial of ``I (x) A - c Ltilde (x) BK``."""
    _keys(record, ("of", "coefficients"))
    if record["of"] != DISAGREEMENT:
        raise Mismatch(f"of: expected {DISAGREEMENT!r}; found {describe(record['of'])}")
    A, BK, c = _matrices(state)
    p = algebra.charpoly(algebra.disagreement(A, BK, c, state.built["Ltilde"]))
    _list(p, record["coefficients"], "coefficients")
    state.built["charpoly"] = p
    return None


def schur_cohn(state: State, record: dict[str, Any], verdict: str) -> str | None:
    """The Schur-Cohn recursion; ``proved`` iff Schur."""
    _keys(record, ("schur", "reflection"))
    schur, reflection = algebra.schur_cohn(state.built["charpoly"])
    if record["schur"] is not schur:
        raise Mismatch(f"schur: expected {str(schur).lower()}; found {describe(record['schur'])}")
    _list(reflection, record["reflection"], "reflection")
    return "proved" if schur else "refuted"


def left_null_vector(state: State, record: dict[str, Any], verdict: str) -> str | None:
    """``r^T Lhat = 0``, ``sum r = 1`` and the sign condition: every ``r_i > 0``, or with ``positive``
    and ``zero`` (Lemma 1; checked to be the root set and the other agents) ``r_i > 0`` on the
    first and ``r_i = 0`` on the second. Where the sign condition fails, or the root set is
    named, ``rank Lhat = N - 1`` makes r the only such vector."""
    _keys(record, ("r",), ("positive", "zero"))
    L = _lhat(state)
    n = L.nrows()
    r = vector(record["r"], "r", n)
    residual = algebra.left_product(r, L)
    if any(residual):
        i = next(i for i, x in enumerate(residual) if x)
        raise Mismatch(f"(r^T Lhat)[{i + 1}] = {show(residual[i])}; expected 0")
    if sum(r, fmpq(0)) != 1:
        raise Mismatch(f"sum r = {show(sum(r, fmpq(0)))}; expected 1")
    signs = "positive" in record or "zero" in record
    if signs:
        own = [a + 1 for a in algebra.roots(n, state.values.edges)]
        for key, agents in (("positive", own), ("zero", [a for a in range(1, n + 1) if a not in own])):
            listed = record.get(key)
            if not isinstance(listed, list) or [integer(a, key, 1) for a in listed] != agents:
                raise Mismatch(f"{key}: expected {agents} (the root set: the agents every agent is reached from, "
                               f"and the others); found {describe(listed)}")
        holds = all((x > 0) if i + 1 in own else (x == 0) for i, x in enumerate(r))
    else:
        holds = all(x > 0 for x in r)
    if (signs or not holds) and L.rank() != n - 1:
        raise Mismatch(f"rank Lhat = {L.rank()}; expected {n - 1} (r the only left null vector of sum 1)")
    return "proved" if holds else "refuted"


def witness(state: State, record: dict[str, Any], verdict: str) -> str | None:
    """``x^T M x = value > 0`` with ``M = Lhat^T Lhat - 2 Lhat``: M is not negative semidefinite."""
    _keys(record, ("x", "value"))
    M = algebra.lemma2_matrix(_lhat(state))
    x = vector(record["x"], "x", M.nrows())
    value = algebra.quadratic_form(x, M)
    if value != exact(record["value"], "value"):
        raise Mismatch(f"value: expected x^T M x = {show(value)}; found {describe(record['value'])}")
    if value <= 0:
        raise Mismatch(f"x^T M x = {show(value)}: expected > 0 for a witness")
    return "refuted"


def psd(state: State, record: dict[str, Any], verdict: str) -> str | None:
    """``S = -(M + M^T)/2 = L diag(D) L^T`` with L unit lower triangular and D >= 0: ``x^T M x <= 0``."""
    _keys(record, ("of", "ldl"))
    if record["of"] != SYMMETRIC_PART:
        raise Mismatch(f"of: expected {SYMMETRIC_PART!r}; found {describe(record['of'])}")
    ldl = record["ldl"]
    if not isinstance(ldl, dict) or sorted(ldl) != ["D", "L"]:
        raise Mismatch(f"ldl: expected an object with the keys L and D; found {describe(ldl)}")
    M = algebra.lemma2_matrix(_lhat(state))
    n = M.nrows()
    L, D = matrix(ldl["L"], "ldl.L", shape=(n, n)), vector(ldl["D"], "ldl.D", n)
    for i in range(n):
        for j in range(i, n):
            if L[i, j] != (1 if i == j else 0):
                raise Mismatch(f"ldl.L[{i + 1}][{j + 1}]: expected {int(i == j)} (unit lower triangular); found {show(L[i, j])}")
    if any(d < 0 for d in D):
        raise Mismatch("ldl.D: expected entries >= 0")
    S = (M + M.transpose()) * fmpq(-1, 2)
    if algebra.ldl_product(L, D) != S:
        raise Mismatch(f"L diag(D) L^T differs from {SYMMETRIC_PART}")
    return "proved"


Step = Callable[[State, dict[str, Any], str], "str | None"]

#: Each kind's steps in order, by verdict where they differ, and the values it needs.
KINDS: dict[str, dict[str, tuple[tuple[str, Step], ...]]] = {
    "consensus": {v: (("laplacian", laplacian), ("deflation", deflation), ("charpoly", charpoly),
                      ("schur-cohn", schur_cohn)) for v in ("proved", "refuted")},
    "left-null-vector": {v: (("laplacian", laplacian), ("left-null-vector", left_null_vector))
                         for v in ("proved", "refuted")},
    "quadratic-form": {"refuted": (("laplacian", laplacian), ("witness", witness)),
                       "proved": (("laplacian", laplacian), ("psd", psd))},
}
NEEDS = {"consensus": ("A", "BK", "c", "edges", "agents"), "left-null-vector": ("edges", "agents"),
         "quadratic-form": ("edges", "agents")}
