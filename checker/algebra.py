"""The statements' matrices rebuilt from ``values``, exactly (flint ``fmpq``), by short code of
the checker's own.

Graphs are in the paper's convention: an edge ``(j, i)`` with weight ``w`` (0-based here) means
agent i receives from agent j, ``a_ij = w``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from flint import fmpq, fmpq_mat

Edges = Mapping[tuple[int, int], fmpq]


def identity(n: int) -> fmpq_mat:
    """The n x n identity."""
    return fmpq_mat([[1 if i == j else 0 for j in range(n)] for i in range(n)]) if n else fmpq_mat(0, 0)


def normalized_laplacian(n: int, edges: Edges) -> fmpq_mat:
    """``Lhat = (I + D)^-1 (D - Adj)``: row i is ``(d_i e_i - sum_j a_ij e_j) / (1 + d_i)``."""
    rows = [[fmpq(0)] * n for _ in range(n)]
    for (j, i), w in edges.items():
        rows[i][j] -= w
        rows[i][i] += w
    return fmpq_mat([[x / (1 + rows[i][i]) for x in row] for i, row in enumerate(rows)])


def row_sums(M: fmpq_mat) -> list[fmpq]:
    """``M 1``."""
    return [sum((M[i, j] for j in range(M.ncols())), fmpq(0)) for i in range(M.nrows())]


def deflation(L: fmpq_mat) -> fmpq_mat:
    """``S L E`` with ``E = [e_2 ... e_N]``, ``S = [-1 | I]``: entry (i, j) is ``L[i+1, j+1] - L[0, j+1]``."""
    n = L.nrows() - 1
    if n == 0:
        return fmpq_mat(0, 0)
    return fmpq_mat([[L[i + 1, j + 1] - L[0, j + 1] for j in range(n)] for i in range(n)])


def kron(P: fmpq_mat, Q: fmpq_mat) -> fmpq_mat:
    """The Kronecker product ``P (x) Q``."""
    p, q = P.nrows(), Q.nrows()
    if p * q == 0:
        return fmpq_mat(0, 0)
    return fmpq_mat([[P[i // q, j // q] * Q[i % q, j % q] for j in range(p * q)] for i in range(p * q)])


def disagreement(A: fmpq_mat, BK: fmpq_mat, c: fmpq, Ltilde: fmpq_mat) -> fmpq_mat:
    """``I (x) A - c Ltilde (x) BK``."""
    if Ltilde.nrows() == 0:
        return fmpq_mat(0, 0)
    return kron(identity(Ltilde.nrows()), A) - kron(Ltilde, BK) * c


def charpoly(M: fmpq_mat) -> list[fmpq]:
    """The characteristic polynomial's coefficients, lowest degree first (monic)."""
    if M.nrows() == 0:
        return [fmpq(1)]
    return [fmpq(x) for x in M.charpoly().coeffs()]


def schur_cohn(coefficients: Sequence[fmpq]) -> tuple[bool, list[fmpq]]:
    """The Schur-Cohn recursion: (every root in the open unit disk, the reflection coefficients).

    ``k = p(0) / lead(p)``; ``|k| >= 1`` stops (not Schur); otherwise ``p <- (p - k p*) / z``,
    the same polynomial as ``(lead(p) p - p(0) p*) / z`` up to the factor ``lead(p)``.
    """
    p = list(coefficients)
    reflection: list[fmpq] = []
    while len(p) > 1:
        k = p[0] / p[-1]
        reflection.append(k)
        if abs(k) >= 1:
            return False, reflection
        p = [p[i] - k * p[-1 - i] for i in range(1, len(p))]
    return True, reflection


def roots(n: int, edges: Edges) -> list[int]:
    """The agents (0-based) from which every agent is reached along the edges (the root set)."""
    out: dict[int, list[int]] = {a: [] for a in range(n)}
    for j, i in edges:
        out[j].append(i)
    found = []
    for start in range(n):
        seen, todo = {start}, [start]
        while todo:
            for b in out[todo.pop()]:
                if b not in seen:
                    seen.add(b)
                    todo.append(b)
        if len(seen) == n:
            found.append(start)
    return found


def left_product(r: Sequence[fmpq], M: fmpq_mat) -> list[fmpq]:
    """``r^T M``."""
    return [sum((r[i] * M[i, j] for i in range(M.nrows())), fmpq(0)) for j in range(M.ncols())]


def quadratic_form(x: Sequence[fmpq], M: fmpq_mat) -> fmpq:
    """``x^T M x``."""
    return sum((v * x[j] for j, v in enumerate(left_product(x, M))), fmpq(0))


def lemma2_matrix(L: fmpq_mat) -> fmpq_mat:
    """``M = Lhat^T Lhat - 2 Lhat``."""
    return L.transpose() * L - L * 2


def ldl_product(L: fmpq_mat, D: Sequence[fmpq]) -> fmpq_mat:
    """``L diag(D) L^T``."""
    n = L.nrows()
    scaled = fmpq_mat([[L[i, j] * D[j] for j in range(n)] for i in range(n)])
    return scaled * L.transpose()
