"""The small trusted kernel: exact and rigorous matrix checks.

Every function here decides a property of the *exact rational value* of its input:
a float is taken as the binary number it stores (``0.1`` is 3602879701896397/2**55),
a decimal string as the decimal it spells (``"0.65"`` is 13/20). Decisions are made
in exact rational arithmetic (flint ``fmpq_mat``) or in ball arithmetic (flint
``acb_mat``) whose balls enclose every rounding error. A floating-point computation
may *propose* a certificate (a Lyapunov matrix for :func:`is_lyapunov_certificate`);
only its exact check decides.

The kernel imports python-flint, fractions and numpy (only to read arrays), and no
solver. Misuse (wrong shapes, non-finite or non-real entries, a non-symmetric matrix
where a symmetric one is required) raises :class:`KernelError`; a property that fails
is a result.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass
from decimal import Decimal
from fractions import Fraction
from typing import Any, cast

import numpy as np
from flint import acb, acb_mat, arb, ctx, fmpq, fmpq_mat, fmpq_poly, fmpz, fmpz_mat, fmpz_poly

__all__ = [
    "SCHUR_MARGIN",
    "EigenvalueEnclosure",
    "KernelError",
    "SchurCertificate",
    "ball_endpoints",
    "complex_roots",
    "eigenvalue_enclosures",
    "is_lyapunov_certificate",
    "is_positive_definite_exact",
    "is_positive_definite_hermitian_exact",
    "is_positive_semidefinite_exact",
    "schur_certificate",
    "to_fmpq",
    "to_fmpq_mat",
]

SCHUR_MARGIN = 1e-12
"""Default margin of :func:`schur_certificate`: a spectral radius within this distance
of 1 is neither certified below 1 nor refuted above it."""


class KernelError(ValueError):
    """Misuse of the kernel: an input of the wrong shape, type or structure."""


# --- exact conversion ---------------------------------------------------------------


def to_fmpq(x: Any, where: str = "x") -> fmpq:
    """Convert a real number to an exact rational, as :func:`to_fmpq_mat` converts entries.

    Parameters
    ----------
    x : int, float, Fraction, Decimal, str, fmpq or fmpz
        Floats are taken as their exact binary value, strings and Decimals as the exact
        decimal rational they spell (``"0.65"`` is 13/20, ``"3/4"`` is 3/4).
    where : str
        Name of the value in error messages.

    Returns
    -------
    fmpq
        The exact rational.

    Raises
    ------
    KernelError
        If `x` is a bool, non-finite, complex or not a number.
    """
    if isinstance(x, (bool, np.bool_)):
        raise KernelError(f"{where} is {x!r}; expected a real number, not a bool")
    if isinstance(x, (fmpq, fmpz)):
        return fmpq(x)
    if isinstance(x, numbers.Integral):
        return fmpq(int(x))
    if isinstance(x, str):
        try:
            q = Fraction(x.strip())
        except (ValueError, ZeroDivisionError):
            raise KernelError(f"{where} is {x!r}; expected a decimal or p/q rational") from None
        return fmpq(q.numerator, q.denominator)
    if isinstance(x, (numbers.Real, Decimal)):
        ratio = getattr(x, "as_integer_ratio", None)  # float, numpy's floats, Fraction, Decimal: not every Real
        if ratio is None:
            raise KernelError(f"{where} is {x!r} of type {type(x).__name__}; expected a real number with an exact "
                              "ratio (as_integer_ratio)")
        try:
            p, d = ratio()
        except (ValueError, OverflowError):
            raise KernelError(f"{where} is {x!r}; expected a finite number") from None
        return fmpq(p, d)
    raise KernelError(f"{where} is {x!r} of type {type(x).__name__}; expected a real number")


def to_fmpq_mat(M: Any, name: str = "M") -> fmpq_mat:
    """Convert a matrix to an exact rational flint matrix.

    Parameters
    ----------
    M : array_like or fmpq_mat or fmpz_mat
        A 2-D numpy array of ints or floats, or nested lists of int, float,
        ``Fraction``, ``Decimal``, ``fmpq`` or str (``"0.65"``, ``"3/4"``). Floats are
        converted to their exact binary value, strings and Decimals to the exact
        decimal rational they spell.
    name : str
        Name of the matrix in error messages.

    Returns
    -------
    fmpq_mat
        The exact rational matrix.

    Raises
    ------
    KernelError
        If `M` is not 2-D, is empty, is ragged, or has a non-finite, complex or
        non-numeric entry.
    """
    if isinstance(M, fmpq_mat):
        Q = M
    elif isinstance(M, fmpz_mat):
        Q = fmpq_mat(M)
    else:
        if isinstance(M, np.ndarray):
            if M.ndim != 2:
                raise KernelError(f"{name} has shape {M.shape}; expected a 2-D matrix")
            if np.iscomplexobj(M):
                raise KernelError(f"{name} has dtype {M.dtype}; expected real entries")
            M = M.tolist()
        if isinstance(M, (str, bytes)) or not hasattr(M, "__len__"):
            raise KernelError(f"{name} is {M!r}; expected a 2-D matrix")
        rows = list(M)
        if not all(hasattr(r, "__len__") and not isinstance(r, (str, bytes)) for r in rows):
            raise KernelError(f"{name} is not a list of rows; expected a 2-D matrix")
        widths = {len(r) for r in rows}
        if len(widths) > 1:
            raise KernelError(f"{name} has rows of lengths {sorted(widths)}; expected equal lengths")
        Q = fmpq_mat([[to_fmpq(x, f"{name}[{i}, {j}]") for j, x in enumerate(r)] for i, r in enumerate(rows)])
    if Q.nrows() == 0 or Q.ncols() == 0:
        raise KernelError(f"{name} has shape ({Q.nrows()}, {Q.ncols()}); expected at least one entry")
    return Q


def _square(M: Any, name: str) -> fmpq_mat:
    Q = to_fmpq_mat(M, name)
    if Q.nrows() != Q.ncols():
        raise KernelError(f"{name} has shape ({Q.nrows()}, {Q.ncols()}); expected a square matrix")
    return Q


def _symmetric(M: Any, name: str) -> fmpq_mat:
    Q = _square(M, name)
    n = Q.nrows()
    for i in range(n):
        for j in range(i + 1, n):
            if Q[i, j] != Q[j, i]:
                raise KernelError(
                    f"{name} is not symmetric: {name}[{i}, {j}] = {Q[i, j]} but {name}[{j}, {i}] = {Q[j, i]}; "
                    "expected a symmetric matrix"
                )
    return Q


# --- exact definiteness -------------------------------------------------------------


def _is_psd(S: fmpq_mat, strict: bool) -> bool:
    """Decide ``S >= 0`` (``S > 0`` if `strict`) for an exactly symmetric rational S.

    S has real eigenvalues lambda_i, and ``det(x I + S) = prod_i (x + lambda_i)`` has the
    elementary symmetric functions ``e_k(lambda)`` as coefficients. They are all >= 0 iff
    every lambda_i >= 0 (a polynomial with leading coefficient 1 and no negative
    coefficient has no positive root), and all > 0 iff every lambda_i > 0.
    """
    coeffs = (-S).charpoly().coeffs()
    return all(c > 0 for c in coeffs) if strict else all(c >= 0 for c in coeffs)


def is_positive_definite_exact(M: Any, name: str = "M") -> bool:
    """Decide exactly whether a symmetric rational matrix is positive definite.

    Parameters
    ----------
    M : array_like
        A symmetric matrix, in any form :func:`to_fmpq_mat` accepts.
    name : str
        Name of the matrix in error messages.

    Returns
    -------
    bool
        True iff ``x^T M x > 0`` for every nonzero real x.

    Raises
    ------
    KernelError
        If `M` is not square or not exactly symmetric (it is never symmetrized).

    Notes
    -----
    Decided by the signs of the coefficients of the exact ``det(x I + M)``: all > 0.
    """
    return _is_psd(_symmetric(M, name), strict=True)


def is_positive_semidefinite_exact(M: Any, name: str = "M") -> bool:
    """Decide exactly whether a symmetric rational matrix is positive semidefinite.

    Parameters
    ----------
    M : array_like
        A symmetric matrix, in any form :func:`to_fmpq_mat` accepts.
    name : str
        Name of the matrix in error messages.

    Returns
    -------
    bool
        True iff ``x^T M x >= 0`` for every real x.

    Raises
    ------
    KernelError
        If `M` is not square or not exactly symmetric (it is never symmetrized).

    Notes
    -----
    Decided by the signs of the coefficients of the exact ``det(x I + M)``: all >= 0. A
    zero eigenvalue needs no pivoting care: it only makes trailing coefficients zero.
    """
    return _is_psd(_symmetric(M, name), strict=False)


def is_positive_definite_hermitian_exact(re: Any, im: Any, name: str = "H") -> bool:
    """Decide exactly whether ``H = re + 1j * im`` (Gaussian rationals) is positive definite.

    H is Hermitian iff `re` is symmetric and `im` antisymmetric; then H is positive
    definite iff the real symmetric matrix ``[[re, -im], [im, re]]`` is.

    Parameters
    ----------
    re, im : array_like
        Real and imaginary parts, in any form :func:`to_fmpq_mat` accepts.
    name : str
        Name of H in error messages.

    Returns
    -------
    bool
        True iff ``z^H H z > 0`` for every nonzero complex z.

    Raises
    ------
    KernelError
        If the parts differ in shape, or H is not exactly Hermitian.
    """
    R = _symmetric(re, f"{name}.real")
    Y = to_fmpq_mat(im, f"{name}.imag")
    n = R.nrows()
    if (Y.nrows(), Y.ncols()) != (n, n):
        raise KernelError(f"{name}.imag has shape ({Y.nrows()}, {Y.ncols()}); expected ({n}, {n}) like {name}.real")
    if Y.transpose() != -Y:
        raise KernelError(f"{name}.imag is not antisymmetric; expected a Hermitian {name}")
    E = fmpq_mat([[R[i, j] for j in range(n)] + [-Y[i, j] for j in range(n)] for i in range(n)]
                 + [[Y[i, j] for j in range(n)] + [R[i, j] for j in range(n)] for i in range(n)])
    return _is_psd(E, strict=True)


def _check_margin(margin: float) -> Fraction:
    if not (isinstance(margin, numbers.Real) and math.isfinite(margin) and 0 <= margin < 1):
        raise KernelError(f"margin is {margin!r}; expected a real number in [0, 1)")
    return Fraction(margin)


def is_lyapunov_certificate(M: Any, P: Any, margin: float = 0.0) -> bool:
    """Check exactly that P proves the spectral radius of M below ``1 - margin``.

    The certificate holds iff ``P > 0`` and ``(1 - margin)**2 P - M^T P M > 0``, decided
    in exact rational arithmetic; it implies ``max |lambda(M)| < 1 - margin``.

    Parameters
    ----------
    M : array_like
        A square real matrix, in any form :func:`to_fmpq_mat` accepts.
    P : array_like
        A proposed symmetric matrix of the same size (symmetrize it first: it is never
        symmetrized here).
    margin : float
        Required distance of the spectral radius below 1, in ``[0, 1)``.

    Returns
    -------
    bool
        Whether both inequalities hold exactly.

    Raises
    ------
    KernelError
        On shape mismatch, non-symmetric P or a margin outside ``[0, 1)``.
    """
    Q = _square(M, "M")
    S = _symmetric(P, "P")
    if S.nrows() != Q.nrows():
        raise KernelError(f"P has shape ({S.nrows()}, {S.ncols()}); expected ({Q.nrows()}, {Q.nrows()}) like M")
    r = (1 - _check_margin(margin)) ** 2
    decrease = to_fmpq(r) * S - Q.transpose() * S * Q
    return _is_psd(S, strict=True) and _is_psd(decrease, strict=True)


# --- rigorous eigenvalue enclosures -------------------------------------------------


@dataclass(frozen=True)
class EigenvalueEnclosure:
    """Rigorous balls enclosing the eigenvalues of a real rational matrix.

    Attributes
    ----------
    eigenvalues : tuple of acb
        n complex balls containing the n eigenvalues, counted with multiplicity: a run
        of k identical balls holds exactly k eigenvalues (a cluster, or one eigenvalue
        of algebraic multiplicity k).
    prec : int
        Working precision in bits.
    method : str
        ``"acb_mat.eig"`` (every eigenvalue isolated) or ``"exact charpoly roots"`` (the
        roots of the exact characteristic polynomial, multiplicities exact).
    """

    eigenvalues: tuple[acb, ...]
    prec: int
    method: str


def complex_roots(p: fmpz_poly | fmpq_poly) -> list[tuple[acb, int]]:
    """The roots of ``p``: ball enclosures (:class:`flint.acb`), each with its multiplicity.

    python-flint's ``complex_roots`` gives these pairs; its 0.9 stubs say ``list[acb]``.
    """
    return cast(list[tuple[acb, int]], p.complex_roots())


def eigenvalue_enclosures(M: Any, prec: int = 53, name: str = "M") -> EigenvalueEnclosure:
    """Enclose every eigenvalue of a real rational matrix in a rigorous complex ball.

    Tries flint's ``acb_mat.eig()``, which succeeds when it can isolate every eigenvalue
    (the matrix entries are enclosed in balls, so the result holds for the exact
    rational matrix). When it cannot (repeated or clustered eigenvalues), encloses the
    complex roots of the exact characteristic polynomial (``fmpq_mat.charpoly``; the
    squarefree factorization behind ``fmpz_poly.complex_roots`` makes multiplicities
    exact). That step never fails, so neither does this function.

    ``acb_mat.eig(multiple=True)`` is not used: it fails at every precision on a
    non-trivial Jordan block, on ``diag(0.5, 0.5, 0.3)`` (not on ``diag(0.3, 0.5, 0.5)``)
    and on Kronecker closed loops ``I kron A - c Lhat kron BK`` of symmetric graphs; where
    it succeeds it can return balls of radius 1e31 around eigenvalues of size 1e-131; and
    it is slower than the charpoly route on every case measured.

    Parameters
    ----------
    M : array_like
        A square real matrix, in any form :func:`to_fmpq_mat` accepts.
    prec : int
        Working precision in bits, ``>= 2``; the balls shrink as it grows.
    name : str
        Name of the matrix in error messages.

    Returns
    -------
    EigenvalueEnclosure
        The balls, and which method produced them.

    Raises
    ------
    KernelError
        If `M` is not square or has invalid entries, or `prec` is invalid.
    """
    Q = _square(M, name)
    if isinstance(prec, bool) or not isinstance(prec, int) or prec < 2:
        raise KernelError(f"prec is {prec!r}; expected an int >= 2 (bits)")
    with ctx.workprec(prec):
        try:
            E = acb_mat(Q).eig()
        except ValueError:  # "failed to isolate eigenvalues"
            E = None
        if E is not None and all(e.is_finite() for e in E):
            return EigenvalueEnclosure(tuple(E), prec, "acb_mat.eig")
        roots = complex_roots(Q.charpoly().numer())
        return EigenvalueEnclosure(tuple(z for z, k in roots for _ in range(k)), prec, "exact charpoly roots")


# --- Schur stability ----------------------------------------------------------------


@dataclass(frozen=True)
class SchurCertificate:
    """The rigorous answer to "is every eigenvalue of M inside the unit circle?".

    Attributes
    ----------
    certified : bool
        True only if it is proved that every ``|lambda| < 1 - margin``.
    refuted : bool
        True only if it is proved that some ``|lambda| > 1 + margin``.
    radius_upper, radius_lower : float
        Rigorous bounds on the spectral radius, rounded outward to floats.
    method : str
        The :attr:`EigenvalueEnclosure.method` of the balls that decided.
    margin : float
        The margin the decision used.
    prec : int
        Working precision (bits) of those balls.
    detail : str
        How the decision was reached, in one phrase.
    """

    certified: bool
    refuted: bool
    radius_upper: float
    radius_lower: float
    method: str
    margin: float
    prec: int
    detail: str

    def to_dict(self) -> dict[str, Any]:
        """Return the fields as a dict."""
        return asdict(self)


def _float_up(q: Fraction) -> float:
    try:
        f = float(q)
    except OverflowError:  # q >= 2**1024
        return math.inf
    return f if Fraction(f) >= q else math.nextafter(f, math.inf)


def _float_down(q: Fraction) -> float:
    f = float(q)  # only called on 0 <= q <= an upper bound that _float_up handles
    return f if Fraction(f) <= q else math.nextafter(f, -math.inf)


def ball_endpoints(x: arb) -> tuple[Fraction, Fraction]:
    """The exact endpoints ``mid -/+ rad`` of a finite real ball.

    Parameters
    ----------
    x : arb
        A finite real ball.

    Returns
    -------
    (Fraction, Fraction)
        Exact rational lower and upper bounds of every number the ball contains.
    """
    (m, e), (r, f) = x.mid().man_exp(), x.rad().man_exp()
    mid, rad = Fraction(int(m)) * Fraction(2) ** int(e), Fraction(int(r)) * Fraction(2) ** int(f)
    return mid - rad, mid + rad


def schur_certificate(
    M: Any, margin: float = SCHUR_MARGIN, prec: int = 53, max_prec: int = 1024, name: str = "M"
) -> SchurCertificate:
    """Decide rigorously whether a real rational matrix is Schur stable, with a margin.

    Encloses the eigenvalues (:func:`eigenvalue_enclosures`), encloses each ``|lambda|``
    in a real ball, and compares the exact endpoints of those balls with ``1 - margin``
    and ``1 + margin``: certified if every upper endpoint is below ``1 - margin``,
    refuted if some lower endpoint is above ``1 + margin``, and settled as neither if
    every ``|lambda|`` is surely below ``1 + margin`` and one surely above
    ``1 - margin``. Otherwise the precision doubles, up to `max_prec`.

    A spectral radius in ``[1 - margin, 1 + margin]`` is never certified nor refuted:
    the default margin keeps matrices within 1e-12 of the unit circle, whose stability
    float data cannot be trusted to carry, from being certified. With ``margin=0`` a
    spectral radius of exactly 1 is still never certified (its balls always straddle 1).

    Parameters
    ----------
    M : array_like
        A square real matrix, in any form :func:`to_fmpq_mat` accepts.
    margin : float
        Required distance of the spectral radius from 1, in ``[0, 1)``.
    prec, max_prec : int
        First and highest working precision in bits.
    name : str
        Name of the matrix in error messages.

    Returns
    -------
    SchurCertificate
        ``certified`` and ``refuted`` are never both True; both False means undecided.

    Raises
    ------
    KernelError
        If `M` is not square or has invalid entries, the margin is outside ``[0, 1)``,
        or ``prec > max_prec``.
    """
    Q = _square(M, name)
    m = _check_margin(margin)
    if isinstance(max_prec, bool) or not isinstance(max_prec, int) or max_prec < prec:
        raise KernelError(f"max_prec is {max_prec!r}; expected an int >= prec = {prec!r}")
    p = prec
    while True:
        enc = eigenvalue_enclosures(Q, prec=p, name=name)
        with ctx.workprec(p):
            ends = [ball_endpoints(abs(e)) for e in enc.eigenvalues]
        lows, highs = [max(lo, Fraction(0)) for lo, _ in ends], [hi for _, hi in ends]
        certified = all(hi < 1 - m for hi in highs)
        refuted = any(lo > 1 + m for lo in lows)
        in_band = all(hi < 1 + m for hi in highs) and any(lo > 1 - m for lo in lows)
        if certified or refuted or in_band or 2 * p > max_prec:
            break
        p *= 2
    word = "certified" if certified else "refuted" if refuted else "within the margin band" if in_band else "undecided"
    return SchurCertificate(
        certified, refuted, _float_up(max(highs)), _float_down(max(lows)), enc.method, float(margin), p,
        f"{enc.method} balls at {p} bits: {word}",
    )
