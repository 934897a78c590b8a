"""Exact rational matrices: assembly, and the conversions in and out.

Every function here works on flint ``fmpq_mat`` and stays exact: the Kronecker products,
identities, stacks and block matrices that :mod:`verify.systems` assembles the paper's
loops from, and that the checkers use for their own exact quadratic forms.

Conversions in are the kernel's (:func:`verify.kernel.to_fmpq_mat` for matrices,
:func:`verify.kernel.to_fmpq` for numbers, re-exported here): numpy arrays and nested lists
of int, float (its exact binary value), ``Fraction``, ``Decimal`` and decimal strings (the
rational they spell). Conversions out: :func:`fraction` (one entry as a ``Fraction``) and
:func:`to_float`, the one way verify/ rounds an exact matrix to floats (every entry to the
nearest double).
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq, fmpq_mat

# re-exported: the conversion a certificate is about lives in the trusted kernel only
from .kernel import to_fmpq, to_fmpq_mat

__all__ = [
    "block",
    "block_diagonal",
    "column",
    "eye",
    "fraction",
    "hstack",
    "kron",
    "submatrix",
    "symmetric_part",
    "to_float",
    "to_fmpq",
    "to_fmpq_mat",
    "vstack",
    "zeros",
]


def fraction(x: fmpq) -> Fraction:
    """One exact rational as a :class:`fractions.Fraction`.

    Parameters
    ----------
    x : fmpq
        An entry of an ``fmpq_mat``, or any flint rational.

    Returns
    -------
    Fraction
        The same number.
    """
    return Fraction(int(x.p), int(x.q))


def to_float(X: fmpq_mat) -> np.ndarray:
    """The matrix with every entry rounded to the nearest float.

    Parameters
    ----------
    X : fmpq_mat
        An exact matrix.

    Returns
    -------
    numpy.ndarray
        A ``(rows, cols)`` array of float64; ``float(fmpq)`` rounds correctly (to nearest,
        ties to even), so an exact matrix built from floats gives those floats back.
    """
    return np.array([float(x) for x in X.entries()], dtype=float).reshape(X.nrows(), X.ncols())


def eye(n: int) -> fmpq_mat:
    """The ``n x n`` identity."""
    out = fmpq_mat(n, n)
    for i in range(n):
        out[i, i] = 1
    return out


def zeros(rows: int, cols: int) -> fmpq_mat:
    """The ``rows x cols`` zero matrix."""
    return fmpq_mat(rows, cols)


def kron(X: fmpq_mat, Y: fmpq_mat) -> fmpq_mat:
    """The Kronecker product ``X kron Y``, exactly (the zero entries of ``X`` and ``Y`` cost nothing).

    Parameters
    ----------
    X, Y : fmpq_mat
        Any shapes.

    Returns
    -------
    fmpq_mat
        ``(X.nrows() Y.nrows()) x (X.ncols() Y.ncols())``, block ``(i, j)`` equal to ``X[i, j] Y``.
    """
    ry, cy = Y.nrows(), Y.ncols()
    out = fmpq_mat(X.nrows() * ry, X.ncols() * cy)
    ys = [(k // cy, k % cy, y) for k, y in enumerate(Y.entries()) if y != 0]
    for k, x in enumerate(X.entries()):
        if x != 0:
            i, j = divmod(k, X.ncols())
            for a, b, y in ys:
                out[i * ry + a, j * cy + b] = x * y
    return out


def block(rows: Sequence[Sequence[fmpq_mat]]) -> fmpq_mat:
    """The block matrix ``[[X11, X12, ...], [X21, ...], ...]``, exactly.

    Parameters
    ----------
    rows : sequence of sequences of fmpq_mat
        One sequence of blocks per block row, every block row with the same number of
        blocks; blocks in one block row share their number of rows, blocks in one block
        column their number of columns.

    Returns
    -------
    fmpq_mat
        The assembled matrix.

    Raises
    ------
    ValueError
        If the blocks do not fit together.
    """
    if not rows or not rows[0]:
        raise ValueError("block has no blocks; expected at least one block row with one block")
    widths = [X.ncols() for X in rows[0]]
    for r, row in enumerate(rows):
        if len(row) != len(widths):
            raise ValueError(f"block row {r} has {len(row)} blocks; expected {len(widths)} like block row 0")
        for b, X in enumerate(row):
            if X.nrows() != row[0].nrows() or X.ncols() != widths[b]:
                raise ValueError(f"block ({r}, {b}) has shape ({X.nrows()}, {X.ncols()}); expected "
                                 f"({row[0].nrows()}, {widths[b]}) (rows of block ({r}, 0), columns of block (0, {b}))")
    out = fmpq_mat(sum(row[0].nrows() for row in rows), sum(widths))
    top = 0
    for row in rows:
        left = 0
        for X in row:
            cols = X.ncols()
            for k, x in enumerate(X.entries()):
                if x != 0:
                    out[top + k // cols, left + k % cols] = x
            left += cols
        top += row[0].nrows()
    return out


def hstack(blocks: Sequence[fmpq_mat]) -> fmpq_mat:
    """``[X1 X2 ...]``: blocks side by side (equal numbers of rows)."""
    return block([list(blocks)])


def vstack(blocks: Sequence[fmpq_mat]) -> fmpq_mat:
    """``[X1; X2; ...]``: blocks on top of each other (equal numbers of columns)."""
    return block([[X] for X in blocks])


def block_diagonal(blocks: Sequence[fmpq_mat]) -> fmpq_mat:
    """``diag(X1, X2, ...)`` with zero off-diagonal blocks (any shapes)."""
    return block([[X if i == j else zeros(X.nrows(), Y.ncols()) for j, Y in enumerate(blocks)]
                  for i, X in enumerate(blocks)])


def submatrix(X: fmpq_mat, rows: Sequence[int] | None = None, cols: Sequence[int] | None = None) -> fmpq_mat:
    """The entries of ``X`` in the given rows and columns, in that order (None: all of them)."""
    rs = range(X.nrows()) if rows is None else rows
    cs = range(X.ncols()) if cols is None else cols
    out = fmpq_mat(len(rs), len(cs))
    for a, i in enumerate(rs):
        for b, j in enumerate(cs):
            out[a, b] = X[i, j]
    return out


def column(v: Any, name: str = "v") -> fmpq_mat:
    """A vector as one exact column: an ``fmpq_mat`` read row by row, anything else through its
    floats (their exact binary values)."""
    if isinstance(v, fmpq_mat):
        return fmpq_mat([[x] for x in v.entries()])
    return to_fmpq_mat(np.asarray(v, dtype=float).reshape(-1, 1), name)


def symmetric_part(X: fmpq_mat) -> fmpq_mat:
    """``(X + X^T) / 2`` (square ``X``)."""
    return (X + X.transpose()) * fmpq(1, 2)
