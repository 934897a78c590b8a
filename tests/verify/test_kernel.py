"""Tests of verify.kernel against 50- and 100-digit mpmath recomputations and exact constructions."""

from __future__ import annotations

import math
from decimal import Decimal
from fractions import Fraction

import mpmath
import numpy as np
import pytest
import sympy
from flint import acb, acb_mat, arb, ctx, fmpq, fmpq_mat
from hypothesis import assume, given, target
from hypothesis import strategies as st

from verify.kernel import (
    SCHUR_MARGIN,
    KernelError,
    ball_endpoints,
    eigenvalue_enclosures,
    is_lyapunov_certificate,
    is_positive_definite_exact,
    is_positive_definite_hermitian_exact,
    is_positive_semidefinite_exact,
    schur_certificate,
    to_fmpq,
    to_fmpq_mat,
)

# --- helpers: independent mpmath recomputations, exact constructions ---------------------


def mp_matrix(Q: fmpq_mat) -> mpmath.matrix:
    return mpmath.matrix([[mpmath.mpf(int(Q[i, j].p)) / int(Q[i, j].q) for j in range(Q.ncols())]
                          for i in range(Q.nrows())])


def mp_eigenvalues(M) -> list[mpmath.mpc]:
    """Eigenvalues at the caller's mpmath precision. Run at 100 digits, so that a defective
    eigenvalue (accurate to 100/k digits for a k-block) is still good to 25 digits for k <= 4."""
    Q = to_fmpq_mat(M)
    if Q.nrows() == 1:  # mpmath.eig returns a nested list for 1 x 1 input
        return [mpmath.mpc(mp_matrix(Q)[0, 0])]
    return list(mpmath.eig(mp_matrix(Q), left=False, right=False))


def min_eig_50(M) -> mpmath.mpf:
    with mpmath.workdps(50):
        return min(mpmath.eigsy(mp_matrix(to_fmpq_mat(M)), eigvals_only=True))


def cholesky_50_succeeds(M) -> bool:
    with mpmath.workdps(50):
        try:
            mpmath.cholesky(mp_matrix(to_fmpq_mat(M)))
        except ValueError:
            return False
        return True


def jordan(lam: float, n: int) -> np.ndarray:
    return lam * np.eye(n) + np.diag(np.ones(n - 1), 1)


def identity(n: int) -> fmpq_mat:
    return fmpq_mat(n, n, [int(i == j) for i in range(n) for j in range(n)])


def cayley(S: fmpq_mat) -> fmpq_mat:
    """(I - S)(I + S)^-1: an exact rational orthogonal matrix for skew-symmetric S."""
    eye = identity(S.nrows())
    return (eye - S) * (eye + S).inv()


# --- flint behaviour the kernel relies on ----------------------------------------------


def test_flint_arb_comparisons_are_false_when_undecided() -> None:
    straddles = arb(1, 0.5)
    assert not (straddles < 1) and not (straddles > 1)
    assert not (straddles <= 1) and not (straddles >= 1)
    assert not (straddles == 1) and not (straddles != 1)
    assert arb(0.5, 0.1) < 1 and not (arb(0.5, 0.1) > 1)
    assert not (arb("nan") < 1) and not (arb("nan") > 1)
    assert abs(acb(3, 4)) == 5 and not (abs(acb(3, 4)) < 5)
    # truthiness says nothing: even an exact zero ball is truthy
    assert bool(arb(0)) and bool(arb(0, 1))
    with pytest.raises(TypeError):
        _ = acb(1, 1) < 2


def test_flint_eig_failure_modes() -> None:
    """Why eigenvalue_enclosures falls back to charpoly roots, not to eig(multiple=True)."""
    with pytest.raises(ValueError, match="failed to isolate"):
        acb_mat(np.eye(2).tolist()).eig()
    assert len(acb_mat(np.eye(2).tolist()).eig(multiple=True)) == 2
    with ctx.workprec(424):
        J = acb_mat(jordan(0.5, 2).tolist())
        with pytest.raises(ValueError, match="failed to isolate"):
            J.eig()
        with pytest.raises(ValueError, match="failed to isolate"):
            J.eig(multiple=True)  # a Jordan block fails at any precision
        with pytest.raises(ValueError, match="failed to isolate"):
            acb_mat(np.diag([0.5, 0.5, 0.3]).tolist()).eig(multiple=True)
    assert len(acb_mat(np.diag([0.3, 0.5, 0.5]).tolist()).eig(multiple=True)) == 3  # order matters
    t = 1.0604892635371497e-262  # eigenvalues +-sqrt(t / 2), about 7e-132
    wide = acb_mat([[t, 0.5], [t, t]]).eig(multiple=True)
    assert all(abs(e).rad() > 1e30 for e in wide)


# --- exact conversion --------------------------------------------------------------------


def test_to_fmpq_mat_is_exact() -> None:
    Q = to_fmpq_mat([["0.65", "3/4", Decimal("0.1")], [0.1, Fraction(-2, 3), 5]])
    assert Q[0, 0] == fmpq(13, 20) and Q[0, 1] == fmpq(3, 4) and Q[0, 2] == fmpq(1, 10)
    assert Q[1, 0] == fmpq(3602879701896397, 2**55) and Q[1, 1] == fmpq(-2, 3) and Q[1, 2] == 5
    A = np.array([[np.float32(0.1), 2]], dtype=np.float32)
    assert to_fmpq_mat(A)[0, 0] == fmpq(*np.float32(0.1).as_integer_ratio())
    assert to_fmpq_mat(np.array([[1, -2]], dtype=np.int64))[0, 1] == -2
    assert to_fmpq_mat(Q) is Q


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        ([[1.0, math.nan]], r"M\[0, 1\] is nan; expected a finite number"),
        ([[math.inf]], r"M\[0, 0\] is inf; expected a finite number"),
        ([[Decimal("inf")]], "expected a finite number"),
        ([[1j]], "expected a real number"),
        ([[True]], "not a bool"),
        ([["0.6.5"]], "expected a decimal or p/q rational"),
        ([[1, 2], [3]], r"rows of lengths \[1, 2\]"),
        (np.zeros(3), r"shape \(3,\); expected a 2-D matrix"),
        (np.zeros((0, 0)), r"shape \(0, 0\); expected at least one entry"),
        (np.array([[1 + 1j]]), "expected real entries"),
        ([1, 2], "not a list of rows"),
    ],
)
def test_to_fmpq_mat_rejects(bad, message: str) -> None:
    with pytest.raises(KernelError, match=message):
        to_fmpq_mat(bad)


def test_shape_errors_name_the_object() -> None:
    with pytest.raises(KernelError, match=r"A has shape \(2, 3\); expected a square matrix"):
        schur_certificate(np.ones((2, 3)), name="A")
    with pytest.raises(KernelError, match=r"P has shape \(3, 3\); expected \(2, 2\)"):
        is_lyapunov_certificate(np.eye(2), np.eye(3))
    with pytest.raises(KernelError, match="margin"):
        schur_certificate(np.eye(2), margin=1.5)


# --- exact definiteness ------------------------------------------------------------------


def test_definiteness_small_cases() -> None:
    assert is_positive_definite_exact([[2, 1], [1, 2]])
    assert is_positive_semidefinite_exact([[1, 1], [1, 1]]) and not is_positive_definite_exact([[1, 1], [1, 1]])
    assert not is_positive_semidefinite_exact([[0, 1], [1, 0]])
    assert is_positive_semidefinite_exact([[0, 0], [0, 0]]) and not is_positive_definite_exact([[0, 0], [0, 0]])
    assert is_positive_semidefinite_exact([[0, 0], [0, 1]])
    assert not is_positive_semidefinite_exact([[1, 0], [0, "-1/10000000000000000000000000000000"]])


def test_non_symmetric_input_raises() -> None:
    with pytest.raises(KernelError, match=r"S is not symmetric: S\[0, 1\] = 1/2 but S\[1, 0\] = 0"):
        is_positive_definite_exact([["1", "0.5"], [0, 1]], name="S")
    with pytest.raises(KernelError, match="not symmetric"):
        is_positive_semidefinite_exact(np.array([[1.0, 0.1], [np.nextafter(0.1, 1), 1.0]]))
    with pytest.raises(KernelError, match="square"):
        is_positive_definite_exact(np.ones((2, 3)))


@given(
    B=st.integers(1, 4).flatmap(
        lambda n: st.lists(st.lists(st.integers(-4, 4), min_size=n - 1, max_size=n - 1), min_size=n, max_size=n)
    ).filter(lambda B: len(B[0]) > 0)
)
def test_rank_deficient_gram_is_psd_not_pd(B: list[list[int]]) -> None:
    Bq = fmpq_mat(B)
    G = Bq * Bq.transpose()  # rank <= n - 1: PSD and exactly singular
    eye = identity(G.nrows())
    assert is_positive_semidefinite_exact(G)
    assert not is_positive_definite_exact(G)
    assert is_positive_definite_exact(G + fmpq(1, 10**30) * eye)
    assert not is_positive_semidefinite_exact(G - fmpq(1, 10**30) * eye)


@given(
    n=st.integers(1, 5),
    data=st.data(),
)
def test_definiteness_agrees_with_mpmath_away_from_boundary(n: int, data: st.DataObject) -> None:
    B = np.array(data.draw(st.lists(st.floats(-2, 2), min_size=n * n, max_size=n * n))).reshape(n, n)
    shift = data.draw(st.floats(-1, 3))
    M = (B + B.T) / 2 + shift * np.eye(n)  # exactly symmetric in floating point
    lam = min_eig_50(M)
    assume(abs(lam) > mpmath.mpf(10) ** -30)
    target(-float(abs(lam)))
    assert is_positive_definite_exact(M) == (lam > 0) == cholesky_50_succeeds(M)
    assert is_positive_semidefinite_exact(M) == (lam > 0)


@given(
    st.integers(1, 3).flatmap(
        lambda n: st.tuples(
            st.lists(st.lists(st.integers(-3, 3), min_size=n, max_size=n), min_size=n, max_size=n),
            st.lists(st.lists(st.integers(-3, 3), min_size=n, max_size=n), min_size=n, max_size=n),
        )
    )
)
def test_hermitian_gram_matrices(parts: tuple[list[list[int]], list[list[int]]]) -> None:
    X, Y = (np.array(p) for p in parts)
    C = X + 1j * Y
    H = C @ C.conj().T  # Hermitian PSD with Gaussian-integer entries, exactly
    nonsingular = (sympy.Matrix(parts[0]) + sympy.I * sympy.Matrix(parts[1])).det() != 0  # exact
    assert is_positive_definite_hermitian_exact(H.real, H.imag) == nonsingular
    shifted = H + np.eye(H.shape[0])
    assert is_positive_definite_hermitian_exact(shifted.real, shifted.imag)


def test_hermitian_rejects_non_hermitian() -> None:
    with pytest.raises(KernelError, match="antisymmetric"):
        is_positive_definite_hermitian_exact(np.eye(2), [[0, 1], [1, 0]])
    assert not is_positive_definite_hermitian_exact(np.eye(2), [[0, 1], [-1, 0]])  # eigenvalues 0 and 2
    assert is_positive_definite_hermitian_exact(np.eye(2), [["0", "0.5"], ["-0.5", "0"]])


# --- Lyapunov certificates ----------------------------------------------------------------


def test_lyapunov_certificate_check() -> None:
    assert is_lyapunov_certificate(0.5 * np.eye(2), np.eye(2))
    assert is_lyapunov_certificate(0.5 * np.eye(2), np.eye(2), margin=0.49)
    assert not is_lyapunov_certificate(0.5 * np.eye(2), np.eye(2), margin=0.5)
    nonnormal = [[0.5, 10.0], [0.0, 0.5]]  # Schur stable, but P = I does not show it
    assert not is_lyapunov_certificate(nonnormal, np.eye(2))
    assert not is_lyapunov_certificate(0.5 * np.eye(2), -np.eye(2))
    with pytest.raises(KernelError, match="P is not symmetric"):
        is_lyapunov_certificate(np.eye(2), [[1, 1], [0, 1]])


# --- eigenvalue enclosures ------------------------------------------------------------------


matrix_entries = st.one_of(st.floats(-1.5, 1.5), st.sampled_from([0.0, 0.5, -0.5, 1.0, 0.25, -1.0]))


def random_matrix(data: st.DataObject, n: int) -> np.ndarray:
    """Generic float entries mixed with a few exact values, which make repeated eigenvalues
    and Jordan blocks (and so every path of eigenvalue_enclosures) common."""
    return np.array(data.draw(st.lists(matrix_entries, min_size=n * n, max_size=n * n))).reshape(n, n)


@given(n=st.integers(1, 4), data=st.data(), prec=st.sampled_from([53, 200]))
def test_enclosures_contain_the_high_precision_eigenvalues(n: int, data: st.DataObject, prec: int) -> None:
    M = random_matrix(data, n)
    enc = eigenvalue_enclosures(M, prec=prec)
    assert len(enc.eigenvalues) == n and enc.prec == prec
    with mpmath.workdps(100), ctx.workprec(400):
        for lam in mp_eigenvalues(M):
            z = acb(arb(mpmath.nstr(lam.real, 90), "1e-20"), arb(mpmath.nstr(lam.imag, 90), "1e-20"))
            assert any(e.overlaps(z) for e in enc.eigenvalues), (lam, enc)


def test_enclosures_never_fail_and_count_multiplicity() -> None:
    M = np.zeros((4, 4))
    M[:3, :3] = jordan(0.5, 3)
    M[3, 3] = 0.3
    enc = eigenvalue_enclosures(M)
    assert enc.method == "exact charpoly roots"
    assert len(enc.eigenvalues) == 4
    assert sum(e == acb(0.5) for e in enc.eigenvalues) == 3  # one exact ball, three times
    assert any(e.contains(acb(0.3)) and not e.contains(acb(0.5)) for e in enc.eigenvalues)
    assert eigenvalue_enclosures(np.diag([0.3, 0.5])).method == "acb_mat.eig"
    t = 1.0604892635371497e-262
    tight = eigenvalue_enclosures([[t, 0.5], [t, t]])
    assert tight.method == "exact charpoly roots" and all(abs(e) < 1e-131 for e in tight.eigenvalues)


def test_kronecker_closed_loop_with_repeated_modes() -> None:
    """I kron A - c Lhat kron BK for the complete graph on 5 agents: 4 repeated modes."""
    rng = np.random.default_rng(0)
    A, BK = 0.5 * rng.standard_normal((2, 2)), 0.3 * rng.standard_normal((2, 2))
    adj = np.ones((5, 5)) - np.eye(5)
    H = np.diag(adj.sum(axis=1))
    Lhat = np.linalg.inv(np.eye(5) + H) @ (H - adj)
    M = np.kron(np.eye(5), A) - 0.7 * np.kron(Lhat, BK)
    cert = schur_certificate(M)
    with mpmath.workdps(100):
        rho = max(abs(e) for e in mp_eigenvalues(M))
        assert cert.radius_lower <= rho + 1e-20 and rho <= cert.radius_upper + 1e-20
    assert cert.certified == (rho < 1)


# --- Schur certificates ----------------------------------------------------------------------


@given(n=st.integers(1, 4), data=st.data(), margin=st.sampled_from([SCHUR_MARGIN, 0.0]))
def test_schur_agrees_with_high_precision_spectral_radius(n: int, data: st.DataObject, margin: float) -> None:
    M = random_matrix(data, n)
    cert = schur_certificate(M, margin=margin)
    assert not (cert.certified and cert.refuted)
    with mpmath.workdps(100):  # every comparison at 100 digits, not just the eigenvalues
        rho = max(abs(e) for e in mp_eigenvalues(M))
        target(-abs(float(rho) - 1.0))
        slack = mpmath.mpf(10) ** -20  # above mpmath's own error on defective matrices
        assert cert.radius_lower <= rho + slack and rho <= cert.radius_upper + slack
        if cert.certified:
            assert rho < 1 - margin + slack
        if cert.refuted:
            assert rho > 1 + margin - slack
        if rho < 1 - mpmath.mpf(10) ** -6:
            assert cert.certified, cert


@given(
    st.integers(2, 4).flatmap(
        lambda n: st.tuples(
            st.lists(st.integers(-3, 3), min_size=n * (n - 1) // 2, max_size=n * (n - 1) // 2),
            st.lists(st.integers(-2, 2), min_size=n * n, max_size=n * n),
            st.just(n),
        )
    ),
    st.sampled_from([SCHUR_MARGIN, 0.0]),
)
def test_exactly_unit_spectral_radius_is_never_decided(parts, margin: float) -> None:
    upper, t, n = parts
    S = fmpq_mat(n, n)
    for (i, j), s in zip(((i, j) for i in range(n) for j in range(i + 1, n)), upper):
        S[i, j], S[j, i] = s, -s
    T = fmpq_mat(n, n, t) + 3 * identity(n)
    assume(T.det() != 0)
    M = T * cayley(S) * T.inv()  # similar to an orthogonal matrix: spectral radius exactly 1
    cert = schur_certificate(M, margin=margin)
    assert not cert.certified and not cert.refuted
    assert cert.radius_lower <= 1 <= cert.radius_upper


@given(angle=st.floats(0.01, 3.13), delta=st.floats(-9e-13, 9e-13))
def test_near_unit_circle_is_never_certified(angle: float, delta: float) -> None:
    c, s = math.cos(angle), math.sin(angle)
    M = (1 - delta) * np.array([[c, -s], [s, c]])
    cert = schur_certificate(M)
    assert not cert.certified and not cert.refuted


@pytest.mark.parametrize("n", [2, 3, 4])
@pytest.mark.parametrize("margin", [SCHUR_MARGIN, 0.0])
def test_jordan_block_at_one_is_never_certified(n: int, margin: float) -> None:
    cert = schur_certificate(jordan(1.0, n), margin=margin)
    assert not cert.certified and not cert.refuted
    assert not schur_certificate((1 - 1e-13) * jordan(1.0, n)).certified


def test_margin_is_what_separates_a_radius_of_one_minus_1e_13() -> None:
    M = (1 - 1e-13) * np.array([[0.6, -0.8], [0.8, 0.6]])
    assert not schur_certificate(M).certified
    cert = schur_certificate(M, margin=0.0)
    assert cert.certified and cert.method == "acb_mat.eig"
    assert 1 - 1.1e-13 < cert.radius_lower <= cert.radius_upper < 1


@pytest.mark.parametrize("n", [2, 5, 10])
@pytest.mark.parametrize("lam", [0.5, -0.99])
def test_stable_jordan_block_is_certified(n: int, lam: float) -> None:
    cert = schur_certificate(jordan(lam, n))
    assert cert.certified and not cert.refuted
    assert cert.method == "exact charpoly roots"
    assert cert.radius_lower <= abs(lam) <= cert.radius_upper < 1


def test_repeated_semisimple_eigenvalues_are_certified() -> None:
    for d in ([0.5, 0.5, -0.5], [0.3, 0.5, 0.5], [0.5, 0.5, 0.3]):
        assert schur_certificate(np.diag(d)).certified


@pytest.mark.parametrize("M", [np.diag([2.0, 0.1]), jordan(1.5, 2), jordan(-1.5, 4), [["0", "2"], ["1", "0"]]])
def test_unstable_matrices_are_refuted(M) -> None:
    cert = schur_certificate(M)
    assert cert.refuted and not cert.certified
    assert cert.radius_lower > 1


def test_exact_rational_input() -> None:
    rot = [["3/5", "-4/5"], ["4/5", "3/5"]]
    assert not schur_certificate(rot, margin=0.0).certified
    assert schur_certificate([["0.65", "1"], ["0", "0.65"]]).certified


def test_to_fmpq_reads_numbers_as_to_fmpq_mat_reads_entries() -> None:
    for x in ("0.65", "3/4", Decimal("0.1"), 0.1, Fraction(-2, 3), 5, fmpq(7, 9)):
        assert to_fmpq(x) == to_fmpq_mat([[x]])[0, 0]
    assert to_fmpq("0.65") == fmpq(13, 20) and to_fmpq(0.1) != fmpq(1, 10)
    with pytest.raises(KernelError, match="c is nan; expected a finite number"):
        to_fmpq(float("nan"), "c")
    with pytest.raises(KernelError, match="c is 1j of type complex"):
        to_fmpq(1j, "c")


@given(st.fractions(-100, 100, max_denominator=1000), st.integers(20, 200))
def test_ball_endpoints_enclose_the_ball_exactly(q: Fraction, prec: int) -> None:
    with ctx.workprec(prec):
        x = arb(fmpq(q.numerator, q.denominator)) / 3
        lo, hi = ball_endpoints(x)
    assert lo <= q / 3 <= hi
    assert lo < hi or x.rad() == 0
    assert hi - lo <= Fraction(2) ** (8 - prec) * max(1, abs(q))  # about the working precision


def test_a_real_without_an_exact_ratio_is_refused_in_one_line() -> None:
    import numbers

    class Opaque:
        def __float__(self) -> float:
            return 0.5

    numbers.Real.register(Opaque)
    with pytest.raises(KernelError, match=r"^x is .* of type Opaque; expected a real number with an exact ratio"):
        to_fmpq(Opaque())
