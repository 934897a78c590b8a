"""Stabilizable agent models ``(A, B)`` with exact dyadic entries and a chosen spectrum."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from flint import fmpq_mat
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from sim import AgentModel
from verify.exact import fraction, to_fmpq_mat

from ._common import ENTRIES, bounds

__all__ = ["agent_models"]

# the spectra agent_models draws (its kind)
_MODEL_KINDS = ("marginal", "unstable", "stable", "any")

# cosines of the rotation angles: pi/2, pi/3, 2pi/3, acos(1/4), ... (dyadic on purpose)
_COSINES = tuple(Fraction(c) for c in ("0", "1/2", "-1/2", "1/4", "-1/4", "3/4", "-3/4"))


@dataclass(frozen=True)
class _Block:
    """A real Jordan-like block of ``J``: its entries, and its eigenvalue class."""

    rows: tuple[tuple[Fraction, ...], ...]
    key: tuple[Fraction, ...]
    stable: bool


def _single(value: Fraction) -> _Block:
    return _Block(((value,),), (value,), abs(value) < 1)


def _turn(cos: Fraction, radius: Fraction = Fraction(1)) -> _Block:
    """``radius * [[c, -1], [1 - c^2, c]]``: eigenvalues ``radius * exp(+-i acos c)``."""
    rows = ((radius * cos, -radius), (radius * (1 - cos * cos), radius * cos))
    return _Block(rows, (cos, radius), radius < 1)


def _families(*radii: str) -> tuple[tuple[_Block, ...], tuple[_Block, ...]]:
    """1 x 1 and 2 x 2 blocks with eigenvalues of the given moduli."""
    singles = tuple(_single(Fraction(sign) * Fraction(r)) for r in radii for sign in (1, -1))
    turns = tuple(_turn(c, Fraction(r)) for r in radii for c in _COSINES)
    return singles, turns


_FAMILIES = {
    "marginal": _families("1"),
    "stable": _families("1/2", "3/4"),
    "unstable": _families("2", "3/2", "5/4"),
}
_FAMILIES["any"] = (tuple(b for k in ("marginal", "stable", "unstable") for b in _FAMILIES[k][0]),
                    tuple(b for k in ("marginal", "stable", "unstable") for b in _FAMILIES[k][1]))


def agent_models(
    *,
    n: int | tuple[int, int] = (1, 4),
    m: int | tuple[int, int] = (1, 2),
    kind: str = "marginal",
) -> st.SearchStrategy[AgentModel]:
    """Stabilizable agent models ``(A, B)`` with exact dyadic entries.

    ``A = T J T^-1`` with ``J`` block diagonal: 1 x 1 blocks (real eigenvalues) and
    2 x 2 blocks ``r [[c, -1], [1 - c^2, c]]`` (eigenvalues ``r exp(+-i acos c)``, ``c``
    in {0, +-1/2, +-1/4, +-3/4}; ``c = 0, r = 1`` is the paper's oscillator), and ``T``
    a product of unit lower and upper bidiagonal matrices with entries in {0, 1, -1}
    (integer, determinant 1, well conditioned; ``T = I`` leaves ``J`` block diagonal).
    ``B = T B_J`` is controllable on every eigenvalue with ``|lambda| >= 1`` by
    construction: each such block is fed through its first row by its own input column
    (the k-th block with the same eigenvalue by column k); a drawn perturbation of
    ``B_J`` is kept only when the PBH test still passes.

    Parameters
    ----------
    n, m : int or (int, int)
        State and input dimensions, exact or bounds.
    kind : {"marginal", "unstable", "stable", "any"}
        ``marginal``: every eigenvalue of A on the unit circle and semisimple (the
        paper's assumption, Sec. IV); ``unstable``: at least one eigenvalue outside it;
        ``stable``: all inside; ``any``: a mix (shrinking toward marginal blocks).

    Returns
    -------
    SearchStrategy[AgentModel]
        Models built with :meth:`AgentModel.from_matrices` from Fractions, so
        ``A_exact``/``B_exact`` hold the exact values (equal to the floats).

    Examples
    --------
    >>> from hypothesis import find
    >>> find(agent_models(n=2), lambda model: True).A.tolist()
    [[0.0, -1.0], [1.0, 0.0]]
    """
    if kind not in _MODEL_KINDS:
        raise InvalidArgument(f"Cannot have kind={kind!r}; expected one of {', '.join(_MODEL_KINDS)}")
    n_lo, n_hi = bounds(n, "n", 1)
    m_lo, m_hi = bounds(m, "m", 1)
    if kind == "marginal" and n_hi > 2 * m_lo * (1 + len(_COSINES)):
        raise InvalidArgument(
            f"Cannot have n={n!r} with m={m!r} for kind='marginal'; expected n <= {2 * (1 + len(_COSINES))} m "
            "(each unit-circle eigenvalue needs its own input per repetition)"
        )
    return _agent_models(n_lo, n_hi, m_lo, m_hi, kind)


@st.composite
def _agent_models(draw: st.DrawFn, n_lo: int, n_hi: int, m_lo: int, m_hi: int, kind: str) -> AgentModel:
    n = draw(st.integers(n_lo, n_hi))
    m = draw(st.integers(m_lo, m_hi))
    if kind == "marginal":
        singles, turns = _FAMILIES[kind]
        cap1, cap2 = len(singles) * m, len(turns) * m
        least, most = max(n % 2, n - 2 * cap2), min(n, cap1)
        most -= (most - n) % 2
    else:
        least, most = n % 2, n
    n_singles = least + 2 * draw(st.integers(0, (most - least) // 2))
    uses: Counter[tuple[Fraction, ...]] = Counter()
    J = [[Fraction(0)] * n for _ in range(n)]
    BJ = [[Fraction(0)] * m for _ in range(n)]
    row = 0
    for slot in range(n_singles + (n - n_singles) // 2):
        family = _FAMILIES["any" if kind == "unstable" and slot else kind][0 if slot < n_singles else 1]
        block = draw(st.sampled_from([b for b in family if b.stable or uses[b.key] < m]))
        size = len(block.rows)
        for i in range(size):
            J[row + i][row : row + size] = block.rows[i]
        BJ[row][0 if block.stable else uses[block.key]] = Fraction(1)
        uses[block.key] += 1
        row += size
    bump = draw(st.lists(st.sampled_from(ENTRIES), min_size=n * m, max_size=n * m))
    bumped = [[BJ[i][j] + Fraction(bump[i * m + j]) for j in range(m)] for i in range(n)]
    if _pbh_controllable(J, bumped):
        BJ = bumped
    band = st.lists(st.sampled_from((0, 1, -1)), min_size=n - 1, max_size=n - 1)
    lower, upper = draw(band), draw(band)
    L = [[int(i == j) + (lower[j] if i == j + 1 else 0) for j in range(n)] for i in range(n)]
    U = [[int(i == j) + (upper[i] if j == i + 1 else 0) for j in range(n)] for i in range(n)]
    T = to_fmpq_mat(L) * to_fmpq_mat(U)
    A = T * to_fmpq_mat(J) * T.inv()
    B = T * to_fmpq_mat(BJ)
    return AgentModel.from_matrices(_fractions(A), _fractions(B))


def _fractions(M: fmpq_mat) -> list[list[Fraction]]:
    return [[fraction(M[i, j]) for j in range(M.ncols())] for i in range(M.nrows())]


def _pbh_controllable(A: list[list[Fraction]], B: list[list[Fraction]]) -> bool:
    """PBH on every eigenvalue with ``|lambda| >= 1``: ``[A - lambda I, B]`` full row rank."""
    a, b = np.array(A, dtype=float), np.array(B, dtype=float)
    n = a.shape[0]
    for lam in np.linalg.eigvals(a):
        if abs(lam) >= 1 - 1e-9:
            sigma = np.linalg.svd(np.hstack([a - lam * np.eye(n), b]), compute_uv=False)
            if sigma[-1] <= 1e-8 * max(1.0, sigma[0]):
                return False
    return True
