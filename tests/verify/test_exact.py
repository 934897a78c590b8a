"""verify.exact: exact assembly against numpy and sympy, and the one rounding to floats."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
import sympy as sp
from flint import fmpq, fmpq_mat
from hypothesis import given
from hypothesis import strategies as st

import verify.exact as exact
import verify.kernel as kernel
from verify.exact import (
    block,
    block_diagonal,
    column,
    eye,
    fraction,
    hstack,
    kron,
    submatrix,
    symmetric_part,
    to_float,
    vstack,
    zeros,
)

fractions_ = st.fractions(min_value=-10, max_value=10, max_denominator=50)


@st.composite
def rational_matrices(draw: st.DrawFn, rows: int | None = None, cols: int | None = None) -> fmpq_mat:
    r = draw(st.integers(1, 3)) if rows is None else rows
    c = draw(st.integers(1, 3)) if cols is None else cols
    entries = draw(st.lists(fractions_, min_size=r * c, max_size=r * c))
    return fmpq_mat([[fmpq(x.numerator, x.denominator) for x in entries[i * c:(i + 1) * c]] for i in range(r)])


def _sympy(X: fmpq_mat) -> sp.Matrix:
    return sp.Matrix(X.nrows(), X.ncols(), [sp.Rational(int(x.p), int(x.q)) for x in X.entries()])


def test_conversions_in_are_the_kernels() -> None:
    assert exact.to_fmpq_mat is kernel.to_fmpq_mat and exact.to_fmpq is kernel.to_fmpq
    assert exact.to_fmpq("0.65") == fmpq(13, 20) and exact.to_fmpq(0.1) == fmpq(*(0.1).as_integer_ratio())
    with pytest.raises(kernel.KernelError, match="x is True; expected a real number, not a bool"):
        exact.to_fmpq(True)


@given(p=st.integers(-(2**80), 2**80), q=st.integers(1, 2**70))
def test_to_float_rounds_to_nearest(p: int, q: int) -> None:
    assert to_float(fmpq_mat([[fmpq(p, q)]]))[0, 0] == float(Fraction(p, q))  # Fraction rounds correctly


@pytest.mark.parametrize("m", [2**52 + 1, 2**53 - 1, 2**52 + 12345])
def test_to_float_breaks_ties_to_even(m: int) -> None:
    half_way = fmpq(2 * m + 1, 2)  # exactly between the floats m and m + 1 (both representable)
    assert to_float(fmpq_mat([[half_way]]))[0, 0] == float(m + (m % 2))


@given(data=st.lists(st.floats(-1e300, 1e300, allow_nan=False), min_size=6, max_size=6))
def test_to_float_gives_the_floats_an_exact_matrix_was_built_from(data: list[float]) -> None:
    A = np.array(data).reshape(2, 3)
    back = to_float(exact.to_fmpq_mat(A))
    assert back.shape == (2, 3) and back.dtype == float and np.array_equal(back, A)


def test_fraction_and_identities() -> None:
    assert fraction(fmpq(-3, 7)) == Fraction(-3, 7)
    assert to_float(eye(3)).tolist() == np.eye(3).tolist()
    assert (zeros(2, 4).nrows(), zeros(2, 4).ncols()) == (2, 4) and all(x == 0 for x in zeros(2, 4).entries())


@given(X=rational_matrices(), Y=rational_matrices())
def test_kron_is_sympys(X: fmpq_mat, Y: fmpq_mat) -> None:
    assert _sympy(kron(X, Y)) == sp.kronecker_product(_sympy(X), _sympy(Y))


@given(A=rational_matrices(2, 2), B=rational_matrices(3, 1), C=rational_matrices(2, 2), D=rational_matrices(1, 2))
def test_kron_mixed_product(A: fmpq_mat, B: fmpq_mat, C: fmpq_mat, D: fmpq_mat) -> None:
    assert kron(A, B) * kron(C, D) == kron(A * C, B * D)


@given(P=rational_matrices(2, 3), Q=rational_matrices(2, 1), R=rational_matrices(1, 3), S=rational_matrices(1, 1))
def test_block_stacks_are_numpys(P: fmpq_mat, Q: fmpq_mat, R: fmpq_mat, S: fmpq_mat) -> None:
    Pf, Qf, Rf, Sf = (to_float(X) for X in (P, Q, R, S))
    assert np.array_equal(to_float(block([[P, Q], [R, S]])), np.block([[Pf, Qf], [Rf, Sf]]))
    assert np.array_equal(to_float(hstack([P, Q])), np.hstack([Pf, Qf]))
    assert np.array_equal(to_float(vstack([P, R])), np.vstack([Pf, Rf]))
    D = block_diagonal([P, S])
    assert (D.nrows(), D.ncols()) == (3, 4)
    assert submatrix(D, range(2), range(3)) == P and submatrix(D, [2], [3]) == S
    assert all(x == 0 for x in submatrix(D, [2], range(3)).entries() + submatrix(D, range(2), [3]).entries())


def test_block_names_the_block_that_does_not_fit() -> None:
    with pytest.raises(ValueError, match=r"block \(1, 1\) has shape \(1, 2\); expected \(1, 1\)"):
        block([[eye(2), zeros(2, 1)], [zeros(1, 2), zeros(1, 2)]])
    with pytest.raises(ValueError, match="block row 1 has 1 blocks; expected 2"):
        block([[eye(1), eye(1)], [eye(1)]])
    with pytest.raises(ValueError, match="no blocks"):
        block([])


def test_stacks_of_empty_blocks_keep_their_shape() -> None:
    assert (hstack([zeros(3, 0), zeros(3, 0)]).nrows(), hstack([zeros(3, 0), zeros(3, 0)]).ncols()) == (3, 0)
    assert vstack([eye(2), zeros(0, 2)]) == eye(2)


def test_submatrix_selects_in_the_given_order() -> None:
    X = fmpq_mat([[1, 2, 3], [4, 5, 6]])
    assert submatrix(X, [1, 0], [2]) == fmpq_mat([[6], [3]])
    assert submatrix(X, cols=[0]) == fmpq_mat([[1], [4]]) and submatrix(X) == X


def test_column_reads_rows_in_order_and_floats_exactly() -> None:
    assert column(fmpq_mat([[1, 2], [3, 4]])) == fmpq_mat([[1], [2], [3], [4]])
    assert column([0.1, -2]) == fmpq_mat([[fmpq(*(0.1).as_integer_ratio())], [-2]])


@given(X=rational_matrices(3, 3))
def test_symmetric_part(X: fmpq_mat) -> None:
    S = symmetric_part(X)
    assert S == S.transpose() and X - S == -(X - S).transpose()
