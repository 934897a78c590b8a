"""Certificates built by the tests' own simple code (Fractions and numpy; never the checker's), and
an independent oracle of a certificate's truth.

Matrices are lists of lists of Fraction; a certificate's numbers are written as ``str(Fraction)``
(``"p/q"`` or ``"p"``), its case's decimals as :class:`decimal.Decimal` (as ``check_file`` reads them).
"""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction
from typing import Any

import numpy as np

Matrix = list[list[Fraction]]

SI = ("1",), ("1",)  # a single integrator: A = [1], B = [1]
OSCILLATOR = ("0.6 0.8", "-0.8 0.6"), ("0", "1")  # a rotation by atan(4/3): eigenvalues on the circle
DOUBLE = ("1 1", "0 1"), ("0", "1")  # a double integrator (a Jordan block)

PATH3 = [(1, 2, "1"), (2, 3, "1")]
CYCLE4 = [(1, 2, "1"), (2, 3, "1"), (3, 4, "1"), (4, 1, "1")]
BIPATH3 = [(1, 2, "1"), (2, 1, "1"), (2, 3, "0.5"), (3, 2, "0.5")]
TREE4 = [(1, 2, "0.5"), (1, 3, "1.5"), (3, 4, "1"), (2, 4, "2")]  # a digraph with a spanning tree, root 1
TWO_ROOTS = [(1, 3, "1"), (2, 3, "1")]  # no spanning tree
EXAMPLE1 = [(2, 1, "1"), (1, 2, "1"), (2, 3, "1"), (1, 4, "1")]  # roots 1 and 2


def q(text: str | int | Decimal) -> Fraction:
    """A written decimal as its exact rational."""
    return Fraction(text)


def txt(x: Fraction) -> str:
    return str(x)


def mtxt(M: Matrix) -> list[list[str]]:
    return [[txt(x) for x in row] for row in M]


def parse(rows: tuple[str, ...]) -> Matrix:
    return [[q(x) for x in row.split()] for row in rows]


def mul(P: Matrix, Q: Matrix) -> Matrix:
    return [[sum((P[i][k] * Q[k][j] for k in range(len(Q))), Fraction(0)) for j in range(len(Q[0]))] for i in range(len(P))]


def lhat(n: int, edges: list[tuple[int, int, str]]) -> Matrix:
    L = [[Fraction(0)] * n for _ in range(n)]
    for j, i, w in edges:
        L[i - 1][j - 1] -= q(w)
        L[i - 1][i - 1] += q(w)
    return [[x / (1 + L[i][i]) for x in L[i]] for i in range(n)]


def deflate(L: Matrix) -> Matrix:
    return [[L[i][j] - L[0][j] for j in range(1, len(L))] for i in range(1, len(L))]


def disagreement(A: Matrix, BK: Matrix, c: Fraction, Lt: Matrix) -> Matrix:
    n, m = len(A), len(Lt)
    return [[(A[a][b] if i == j else 0) - c * Lt[i][j] * BK[a][b] for j in range(m) for b in range(n)]
            for i in range(m) for a in range(n)]


def charpoly(M: Matrix) -> list[Fraction]:
    """Faddeev-LeVerrier, lowest degree first."""
    n = len(M)
    coeffs = [Fraction(0)] * n + [Fraction(1)]
    N = [[Fraction(0)] * n for _ in range(n)]
    for k in range(1, n + 1):
        N = [[N[i][j] + (coeffs[n - k + 1] if i == j else 0) for j in range(n)] for i in range(n)]
        N = mul(M, N)
        coeffs[n - k] = -sum((N[i][i] for i in range(n)), Fraction(0)) / k
    return coeffs


def schur_cohn(p: list[Fraction]) -> tuple[bool, list[Fraction]]:
    """As the format writes it: ``(lead(p) p - p(0) p*) / z``."""
    ks = []
    while len(p) > 1:
        ks.append(p[0] / p[-1])
        if abs(ks[-1]) >= 1:
            return False, ks
        rev = p[::-1]
        p = [p[-1] * a - p[0] * b for a, b in zip(p, rev)][1:]
        g = max(abs(x) for x in p)
        p = [x / g for x in p]  # the scale does not change k
    return True, ks


def floats(M: Matrix) -> np.ndarray:
    return np.array([[float(x) for x in row] for row in M], dtype=float).reshape(len(M), len(M[0]) if M else 0)


def spectral_radius(M: Matrix) -> float:
    return float(max(abs(np.linalg.eigvals(floats(M))))) if M else 0.0


def _case_matrix(M: tuple[str, ...]) -> list[list[Decimal]]:
    return [[Decimal(x) for x in row.split()] for row in M]


def _document(kind: str, verdict: str, case: Any, values: dict[str, Any], steps: list[dict[str, Any]],
              **statement: Any) -> dict[str, Any]:
    return {"format": "dmas-verify certificate", "version": 1,
            "statement": {"kind": kind, "id": statement.get("id", kind), "paper": None,
                          "instance": statement.get("instance", "test"), "reading": None},
            "verdict": verdict, "case": case, "values": values, "derived_by": statement.get("derived_by", {}),
            "method": "built by the tests' own code", "steps": steps, "rests_on_engine": []}


def graph_values(n: int, edges: list[tuple[int, int, str]]) -> dict[str, Any]:
    return {"edges": [[j, i, txt(q(w))] for j, i, w in edges], "agents": n}


def consensus(model: tuple[tuple[str, ...], tuple[str, ...]], K: tuple[str, ...], c: str, n: int,
              edges: list[tuple[int, int, str]], named: bool = False) -> dict[str, Any]:
    """A consensus certificate; ``named``: the case names a random graph and asks for a DARE gain (values the
    checker takes as given)."""
    A, B = parse(model[0]), parse(model[1])
    BK = mul(B, parse(K))
    L = lhat(n, edges)
    Lt = deflate(L)
    p = charpoly(disagreement(A, BK, q(c), Lt))
    schur, ks = schur_cohn(p)
    if named:
        case: dict[str, Any] = {"agents": {"A": _case_matrix(model[0]), "B": _case_matrix(model[1])},
                                "graph": {"name": f"random:{n}:1"},
                                "gain": {"Q": "identity", "R": "identity", "c": Decimal(c)}}
    else:
        case = {"agents": {"A": _case_matrix(model[0]), "B": _case_matrix(model[1])},
                "graph": {"edges": [[j, i, Decimal(w)] if w != "1" else [j, i] for j, i, w in edges]},
                "gain": {"K": _case_matrix(K), "c": Decimal(c)}}
    values = {"A": mtxt(A), "BK": mtxt(BK), "c": txt(q(c)), **graph_values(n, edges)}
    steps = [{"step": "laplacian", "Lhat": mtxt(L)}, {"step": "deflation", "Ltilde": mtxt(Lt)},
             {"step": "charpoly", "of": "I (x) A - c Ltilde (x) BK", "coefficients": [txt(x) for x in p]},
             {"step": "schur-cohn", "schur": schur, "reflection": [txt(k) for k in ks]}]
    return _document("consensus", "proved" if schur else "refuted", case, values, steps,
                     derived_by={"BK": "DARE"} if named else {})


def solve(Mt: Matrix, rhs: list[Fraction]) -> list[Fraction] | None:
    """The unique solution of a square system by Gauss-Jordan, or None when singular."""
    n = len(Mt)
    rows = [row[:] + [b] for row, b in zip(Mt, rhs)]
    for col in range(n):
        pivot = next((r for r in range(col, n) if rows[r][col] != 0), None)
        if pivot is None:
            return None
        rows[col], rows[pivot] = rows[pivot], rows[col]
        for r in range(n):
            if r != col and rows[r][col] != 0:
                f = rows[r][col] / rows[col][col]
                rows[r] = [a - f * b for a, b in zip(rows[r], rows[col])]
    return [rows[i][n] / rows[i][i] for i in range(n)]


def null_vector(L: Matrix) -> list[Fraction] | None:
    """The r with r^T L = 0 and sum r = 1, when unique: columns 2..N of L^T r = 0 and 1^T r = 1."""
    n = len(L)
    system = [[L[i][j] for i in range(n)] for j in range(1, n)] + [[Fraction(1)] * n]
    return solve(system, [Fraction(0)] * (n - 1) + [Fraction(1)])


def reach_roots(n: int, edges: list[tuple[int, int, str]]) -> list[int]:
    adj = np.zeros((n, n), dtype=int)
    for j, i, _ in edges:
        adj[j - 1, i - 1] = 1
    reach = np.linalg.matrix_power(adj + np.eye(n, dtype=int), n) > 0
    return [j + 1 for j in range(n) if reach[j].all()]


def left_null(n: int, edges: list[tuple[int, int, str]], roots: bool = True) -> dict[str, Any]:
    L = lhat(n, edges)
    r = null_vector(L)
    assert r is not None
    step: dict[str, Any] = {"step": "left-null-vector", "r": [txt(x) for x in r]}
    if roots:
        step["positive"] = reach_roots(n, edges)
        step["zero"] = [a for a in range(1, n + 1) if a not in step["positive"]]
        ok = all((x > 0) if i + 1 in step["positive"] else (x == 0) for i, x in enumerate(r))
    else:
        ok = all(x > 0 for x in r)
    case = {"graph": {"edges": [[j, i, Decimal(w)] for j, i, w in edges]}}
    return _document("left-null-vector", "proved" if ok else "refuted", case, graph_values(n, edges),
                     [{"step": "laplacian", "Lhat": mtxt(L)}, step], id="lemma-1")


def lemma2(L: Matrix) -> Matrix:
    n = len(L)
    LtL = mul([list(col) for col in zip(*L)], L)
    return [[LtL[i][j] - 2 * L[i][j] for j in range(n)] for i in range(n)]


def quad(x: list[Fraction], M: Matrix) -> Fraction:
    return sum((x[i] * M[i][j] * x[j] for i in range(len(x)) for j in range(len(x))), Fraction(0))


def ldl(S: Matrix) -> tuple[Matrix, list[Fraction]] | None:
    """S = L D L^T (unit lower L, D >= 0) when S is positive semidefinite, else None."""
    n = len(S)
    W = [row[:] for row in S]
    Lm = [[Fraction(int(i == j)) for j in range(n)] for i in range(n)]
    D = []
    for k in range(n):
        d = W[k][k]
        if d < 0 or (d == 0 and any(W[i][k] for i in range(k + 1, n))):
            return None
        D.append(d)
        for i in range(k + 1, n):
            Lm[i][k] = W[i][k] / d if d else Fraction(0)
        for i in range(k + 1, n):
            for j in range(k + 1, n):
                W[i][j] -= Lm[i][k] * d * Lm[j][k]
    return Lm, D


def quadratic(n: int, edges: list[tuple[int, int, str]]) -> dict[str, Any]:
    """Lemma 2 on a graph: a witness x with x^T M x > 0, or an LDL proof of -(M + M^T)/2 >= 0."""
    L = lhat(n, edges)
    M = lemma2(L)
    S = [[-(M[i][j] + M[j][i]) / 2 for j in range(n)] for i in range(n)]
    proof = ldl(S)
    case = {"graph": {"edges": [[j, i, Decimal(w)] for j, i, w in edges]}}
    steps: list[dict[str, Any]] = [{"step": "laplacian", "Lhat": mtxt(L)}]
    if proof is not None:
        steps.append({"step": "psd", "of": "-(M + M^T)/2", "ldl": {"L": mtxt(proof[0]), "D": [txt(d) for d in proof[1]]}})
        return _document("quadratic-form", "proved", case, graph_values(n, edges), steps, id="lemma-2")
    _, vecs = np.linalg.eigh(-floats(S))
    x = [Fraction(float(v)).limit_denominator(100) for v in vecs[:, -1]]
    assert quad(x, M) > 0
    steps.append({"step": "witness", "x": [txt(v) for v in x], "value": txt(quad(x, M))})
    return _document("quadratic-form", "refuted", case, graph_values(n, edges), steps, id="lemma-2")


# ----------------------------------------------------------------------------- the oracle


def _fraction(value: Any) -> Fraction:
    if isinstance(value, bool) or not isinstance(value, (int, str)):
        raise ValueError(value)
    return Fraction(value)


def _matrix(rows: Any) -> Matrix:
    return [[_fraction(x) for x in row] for row in rows]


def _case_matrix_value(rows: Any) -> Matrix:
    return [[Fraction(x) for x in row] for row in rows]


def _case_agrees(case: Any, values: dict[str, Any]) -> bool:
    """Each value the case writes explicitly equals the certificate's."""
    if case is None:
        return True
    agents, gain, graph = case.get("agents", {}), case.get("gain", {}), case.get("graph", {})
    if "A" in agents and "A" in values and _case_matrix_value(agents["A"]) != _matrix(values["A"]):
        return False
    if "B" in agents and "K" in gain and "Q" not in gain and "R" not in gain and "BK" in values:
        if mul(_case_matrix_value(agents["B"]), _case_matrix_value(gain["K"])) != _matrix(values["BK"]):
            return False
    if "c" in gain and "c" in values and Fraction(gain["c"]) != _fraction(values["c"]):
        return False
    if "edges" in graph and "leader" not in case:
        mine = {(e[0], e[1]): Fraction(e[2]) if len(e) == 3 else Fraction(1) for e in graph["edges"]}
        given = {(e[0], e[1]): _fraction(e[2]) for e in values["edges"]}
        n = graph.get("agents", max(max(p) for p in mine))
        if mine != given or n != values["agents"] or len(graph["edges"]) != len(mine):
            return False
    return True


def true_certificate(doc: dict[str, Any]) -> bool:
    """Whether a certificate's claim holds, decided by this module's own code: the values are the
    case's where it writes them, and the verdict holds of the values."""
    try:
        kind, verdict, values = doc["statement"]["kind"], doc["verdict"], doc["values"]
        if not _case_agrees(doc["case"], values):
            return False
        n = values["agents"]
        if isinstance(n, bool) or not isinstance(n, int):
            return False
        edges = [(e[0], e[1], str(_fraction(e[2]))) for e in values["edges"]]
        if any(not 1 <= j <= n or not 1 <= i <= n or i == j or Fraction(w) <= 0 for j, i, w in edges):
            return False
        if len({(j, i) for j, i, _ in edges}) != len(edges):
            return False
        L = lhat(n, edges)
        if kind == "consensus":
            D = disagreement(_matrix(values["A"]), _matrix(values["BK"]), _fraction(values["c"]), deflate(L))
            rho = spectral_radius(D)
            schur = rho < 1 if abs(rho - 1) > 1e-6 else schur_cohn(charpoly(D))[0]
            return verdict == ("proved" if schur else "refuted")
        if kind == "left-null-vector":
            r = null_vector(L)
            if r is None:
                return False
            step = doc["steps"][-1]
            holds = (all((x > 0) == (i + 1 in reach_roots(n, edges)) and x >= 0 for i, x in enumerate(r))
                     if "positive" in step or "zero" in step else all(x > 0 for x in r))
            return verdict == ("proved" if holds else "refuted")
        if kind == "quadratic-form":
            M = lemma2(L)
            S = [[-(M[i][j] + M[j][i]) / 2 for j in range(n)] for i in range(n)]
            return verdict == ("proved" if ldl(S) is not None else "refuted")
    except (KeyError, TypeError, ValueError, IndexError, ZeroDivisionError, AttributeError):
        return False
    return False
