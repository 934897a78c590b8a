"""Long-run behaviour of a linear system driven by an attack generator, decided exactly.

``x(k+1) = M x(k) + E w(k)``, ``w(k+1) = W w(k)``, ``y = C x``. The augmented matrix
``[[M, E], [0, W]]`` acts on ``(x, w)``; only the part that the initial conditions (every
``x(0)``, or a given one, and the given ``w(0)``) reach and that ``y`` observes matters.
Its minimal polynomial ``mu`` is computed exactly over the rationals (two Krylov
subspaces, flint ``fmpq_mat``; a subspace that is the whole space passes the matrix itself
on), factored over Q, and each root's modulus is decided by
rigorous balls; a root of an irreducible self-reciprocal factor whose ball is isolated
from the other roots' reflections lies exactly on the unit circle. Then ``y -> 0`` iff every
root is inside; ``y`` stays bounded iff the unit-circle roots are simple in ``mu`` (no
resonance, no Jordan chain); otherwise it grows without bound.

How a Krylov subspace is found: a word-size prime proposes and exact arithmetic decides.
Modulo the prime (flint ``nmod_mat``), the rref of ``[S, M S, M^2 S, ...]`` says which
Krylov vectors to keep; those vectors are then built exactly in integers, and the answer
is used only when it passes an exact check: the kept vectors are Krylov vectors, they are
independent (a nonsingular minor modulo the prime is a nonzero integer), and every start
column and the image of every kept vector lie in their span (solved exactly, then ``B X =
T`` multiplied out exactly). Such a span contains the start, is M-invariant and lies in
the Krylov space, so it is the Krylov space, and the restriction read off from the same
equations is exact. A prime that divides a minor only makes the check fail (the next
prime, then exact rational elimination, takes over); it never changes an answer. Results
are remembered by exact keys (the integer numerators and common denominator of every
input matrix), so equal inputs give the computed answer and nothing else.

Floats enter as their exact binary values. A sinusoidal attack has the transcendental
poles ``exp(+-i w)`` and is not put into the state: :func:`sinusoid_response` decides it
from the loop's own modes (a rational loop never resonates with a nonzero rational
frequency, by Lindemann-Weierstrass).

Several attacks at once: :func:`superposed_response` adds a rational exosystem, sinusoids
and arbitrary bounded inputs term by term (roots keyed exactly by their irreducible factor,
:class:`Mode`), and says UNDECIDED where a cancellation between parts cannot be excluded.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from fractions import Fraction
from typing import Any, TypeVar

import numpy as np
from flint import acb, acb_mat, arb, ctx, fmpq, fmpq_mat, fmpq_poly, fmpz, fmpz_mat, nmod_mat

from .exact import block, column, eye, hstack, submatrix, to_fmpq, vstack, zeros
from .kernel import complex_roots, to_fmpq_mat


class Behaviour(StrEnum):
    """The long-run behaviour of an output; the values are the strings the JSON carries."""

    CONVERGES = "converges to 0"
    BOUNDED = "bounded"
    UNBOUNDED = "unbounded"
    UNDECIDED = "undecided"


#: The behaviours under the names theorems/ imports.
CONVERGES, BOUNDED, UNBOUNDED, UNDECIDED = Behaviour.CONVERGES, Behaviour.BOUNDED, Behaviour.UNBOUNDED, Behaviour.UNDECIDED


class Location(StrEnum):
    """Where a root lies with respect to the unit circle, as rigorous balls decide it."""

    INSIDE = "inside"
    ON = "on"
    OUTSIDE = "outside"
    UNDECIDED = "undecided"


@dataclass(frozen=True)
class Root:
    """A root of the minimal polynomial: value, modulus bounds, multiplicity, where it lies."""

    value: complex
    modulus_lower: float
    modulus_upper: float
    multiplicity: int
    location: Location


@dataclass(frozen=True)
class LongRun:
    """The decided behaviour of the output and the roots that decided it.

    Attributes
    ----------
    behaviour : Behaviour
    roots : tuple of Root
    dimension : int
        The dimension of the minimal part(s) that decided it.
    detail : str
        What decided it, in words.
    bound : float or None
        When BOUNDED from a given state (:func:`superposed_response`): a rigorous upper
        bound of ``sup_k ||y(k)||_2`` over every step from that state on, rounded up to a
        float (see :func:`modal_sup`); None when none was established, and
        ``bound_detail`` says why.
    bound_detail : str
        ``"sup ||y|| <= X (rigorous)"`` with how it was found, or why there is no bound.
    """

    behaviour: Behaviour
    roots: tuple[Root, ...]
    dimension: int
    detail: str
    bound: float | None = None
    bound_detail: str = ""


def _primitive_columns(X: fmpz_mat) -> fmpz_mat:
    """Each column divided by the gcd of its entries (the same span, smaller integers)."""
    return _primitive(X)[0]


def _primitive(X: fmpz_mat) -> tuple[fmpz_mat, list[fmpz]]:
    """``X`` with each column divided by the gcd of its entries, and those gcds (0 for a zero column)."""
    rows, cols = X.nrows(), X.ncols()
    flat = X.entries()
    contents = []
    for j in range(cols):
        g = fmpz(0)
        for i in range(j, rows * cols, cols):
            g = g.gcd(flat[i])
            if g == 1:
                break
        contents.append(g)
    if any(g > 1 for g in contents):
        flat = [e // contents[k % cols] if contents[k % cols] > 1 else e for k, e in enumerate(flat)]
        return fmpz_mat(rows, cols, flat), contents
    return X, contents


def _pivot_columns(X: fmpz_mat | nmod_mat) -> list[int]:
    """The columns of ``X`` at the pivots of its reduced row echelon form: a basis of its column space."""
    R: fmpz_mat | nmod_mat
    if isinstance(X, nmod_mat):
        R, rank = X.rref()
    else:
        R, _, rank = X.rref()
    flat, cols = R.entries(), R.ncols()
    pivots: list[int] = []
    j = 0
    for i in range(rank):  # row i of the echelon form starts at its pivot, to the right of row i - 1's
        while flat[i * cols + j] == 0:
            j += 1
        pivots.append(j)
        j += 1
    return pivots


def _columns(X: fmpz_mat, cols: list[int]) -> fmpz_mat:
    n, m = X.nrows(), X.ncols()
    flat = X.entries()
    return fmpz_mat(n, len(cols), [flat[i * m + j] for i in range(n) for j in cols]) if cols else fmpz_mat(n, 0)


def _krylov_exact(M: fmpq_mat, start: fmpq_mat) -> fmpq_mat:
    """A basis (as columns) of the span of ``M^k start``, k >= 0, by exact rational elimination alone.

    In integers: ``M`` times its common denominator has the same Krylov spaces, and the
    basis keeps the Krylov vectors themselves (made primitive) at the pivots, so their
    entries grow only linearly with k. The fallback of :func:`_krylov_restricted` (and its
    reference in the tests).
    """
    if start.ncols() == 0:
        return start
    Mi, _ = M.numer_denom()
    S = _primitive_columns(start.numer_denom()[0])
    basis = _columns(S, _pivot_columns(S))
    new = basis
    while new.ncols():
        grown = _primitive_columns(Mi * new)
        together = fmpz_mat([a + b for a, b in zip(basis.tolist(), grown.tolist())])
        pivots = _pivot_columns(together)  # the old basis columns are independent: pivots, first
        new = _columns(grown, [j - basis.ncols() for j in pivots if j >= basis.ncols()])
        basis = _columns(together, pivots)
    return fmpq_mat(basis)


#: Word-size primes the Krylov pivots are proposed modulo (:func:`_krylov_modular`), tried in
#: order; the exact check decides each proposal, and :func:`_krylov_exact` runs when none passes.
KRYLOV_PRIMES = (4611686018427387847, 2305843009213693951)  # 2^62 - 57, 2^61 - 1


def _propose_chains(Mi: fmpz_mat, S: fmpz_mat, p: int) -> list[int]:
    """Modulo ``p``: for each column ``s_j`` of ``S``, how many of ``s_j, Mi s_j, Mi^2 s_j, ...`` the
    greedy basis of the block Krylov sequence ``S, Mi S, Mi^2 S, ...`` keeps.

    Over any field, once ``Mi^k s_j`` depends on the vectors before it (in the order by
    ``k``, then ``j``), so do all ``Mi^(k+i) s_j``: the kept vectors form chains. The pivots
    of the rref of ``[S, Mi S, ..., Mi^L S]`` mod p are that greedy choice.
    """
    n, t = S.nrows(), S.ncols()
    Mp, block = nmod_mat(Mi, p), nmod_mat(S, p)
    levels = n - block.rank() + 1  # the basis grows by at least one vector per level until it stops
    blocks = [block]
    for _ in range(levels):
        block = Mp * block
        blocks.append(block)
    flat = [e for b in blocks for e in b.transpose().entries()]  # the transposed blocks, stacked
    krylov = nmod_mat(len(blocks) * t, n, flat, p).transpose()
    lengths = [0] * t
    for q in _pivot_columns(krylov):
        lengths[q % t] += 1
    return lengths


def _krylov_modular(M: fmpq_mat, start: fmpq_mat, p: int) -> tuple[fmpq_mat, fmpq_mat] | None:
    """The Krylov basis ``B`` and the restriction ``R`` (``M B = B R``), proposed mod ``p`` and checked exactly.

    The prime only proposes which Krylov vectors to keep (:func:`_propose_chains`); the
    vectors are then built exactly in integers, ``b' = Mi b / gcd``, and the answer stands
    only after these exact facts hold:

    1. every column of ``B`` is a Krylov vector (a positive multiple of ``M^k s_j``, by
       construction), so ``span B`` lies in the Krylov space;
    2. ``B`` has full column rank: a set ``P`` of rows where ``B`` is nonsingular mod p
       (hence its determinant is a nonzero integer);
    3. every start column not kept and the image ``Mi b`` of each chain's last vector
       lies in ``span B``: ``X`` solved exactly from the rows ``P``, and ``B X = T``
       checked exactly on every row. With the chains' other images (exactly a multiple of
       the next vector), ``span B`` contains the start and is M-invariant, so it contains
       the Krylov space.

    Hence ``span B`` is the Krylov space and ``R`` (read off from the chains and ``X``) is
    the exact restriction. When the proposal keeps ``n`` vectors, they are independent mod p
    and so over Q: the space is all of Q^n, and the answer is the identity and ``M`` (no
    vectors built, nothing solved). Returns None when a check fails (``p`` divided a minor, and the
    greedy choice stopped a chain too early), never a wrong basis.
    """
    n = M.nrows()
    Mi, d = M.numer_denom()
    S, _ = _primitive(start.numer_denom()[0])
    lengths = _propose_chains(Mi, S, p)
    if sum(lengths) == n:  # n Krylov vectors independent mod p, hence over Q: the space is all of Q^n
        return eye(n), fmpq_mat(M)
    t = S.ncols()
    sflat = S.entries()
    # level by level: the exact vectors of the chains still running; positions in B level-major
    order: list[tuple[int, int]] = []  # (chain j, level k) of each column of B
    columns: list[list[fmpz]] = []
    scale: dict[int, fmpz] = {}  # position of b -> the gcd g with Mi b = g b'
    targets: list[list[fmpz]] = [[sflat[i * t + j] for i in range(n)] for j in range(t) if lengths[j] == 0]
    ends: list[int] = []  # position of the last vector of each chain, in the order of ``targets`` after the starts
    current = [j for j in range(t) if lengths[j] > 0]
    vectors = {j: [sflat[i * t + j] for i in range(n)] for j in current}
    position: dict[int, int] = {}
    k = 0
    while current:
        for j in current:
            position[j] = len(order)
            order.append((j, k))
            columns.append(vectors[j])
        V = fmpz_mat(n, len(current), [vectors[j][i] for i in range(n) for j in current])
        grown, contents = _primitive(Mi * V)
        gflat, a = grown.entries(), len(current)
        following = []
        for c, j in enumerate(current):
            if lengths[j] > k + 1:
                scale[position[j]] = contents[c]
                vectors[j] = [gflat[i * a + c] for i in range(n)]
                following.append(j)
            else:
                ends.append(position[j])
                targets.append([gflat[i * a + c] * contents[c] for i in range(n)])  # Mi b, exactly
        current = following
        k += 1
    r = len(columns)
    if r == 0:
        return (fmpq_mat(n, 0), fmpq_mat(0, 0)) if all(v == 0 for v in sflat) else None
    B = fmpz_mat(n, r, [columns[c][i] for i in range(n) for c in range(r)])
    rows = _pivot_columns(nmod_mat(B, p).transpose())
    if len(rows) < r:
        return None
    T = fmpz_mat(n, len(targets), [col[i] for i in range(n) for col in targets]) if targets else fmpz_mat(n, 0)
    R = fmpq_mat(r, r)
    if targets:
        BP = fmpz_mat(r, r, [columns[c][i] for i in rows for c in range(r)])
        TP = fmpz_mat(r, len(targets), [col[i] for i in rows for col in targets])
        X = fmpq_mat(BP).solve(fmpq_mat(TP), "dixon")  # nonsingular: det BP is nonzero mod p
        Xn, xd = X.numer_denom()
        if B * Xn != T * xd:
            return None
        first_end = len(targets) - len(ends)
        for e, pos in enumerate(ends):
            for i in range(r):
                R[i, pos] = X[i, first_end + e] / d  # M b = Mi b / d = B X / d
    successor = {(j, k): pos for pos, (j, k) in enumerate(order)}
    # rescale to the Krylov vectors themselves, u = M^k s_j = D b: then M u = u' on each chain
    # and R's other columns hold the (small) coefficients of the linear relations of the u
    D = [fmpq(1)] * r
    for pos, (j, k) in enumerate(order):
        if k:
            prev = successor[(j, k - 1)]
            D[pos] = D[prev] * scale[prev] / d
    for pos in scale:
        j, k = order[pos]
        R[successor[(j, k + 1)], pos] = 1
    for e, pos in enumerate(ends):
        for i in range(r):
            if R[i, pos] != 0:
                R[i, pos] = R[i, pos] * D[pos] / D[i]
    scaling = fmpq_mat(r, r)
    for i in range(r):
        scaling[i, i] = D[i]
    return fmpq_mat(B) * scaling, R


def _krylov_certified(M: fmpq_mat, start: fmpq_mat) -> tuple[fmpq_mat, fmpq_mat]:
    """A basis ``B`` of the span of ``M^k start`` (k >= 0) and ``R`` with ``M B = B R``, exactly.

    Proposed modulo the primes of :data:`KRYLOV_PRIMES` and decided by the exact check of
    :func:`_krylov_modular`; if no prime's proposal passes, by exact elimination
    (:func:`_krylov_exact`, :func:`_restrict`).
    """
    if start.ncols() == 0:
        return fmpq_mat(start.nrows(), 0), fmpq_mat(0, 0)
    for p in KRYLOV_PRIMES:
        found = _krylov_modular(M, start, p)
        if found is not None:
            return found
    basis = _krylov_exact(M, start)
    return basis, (_restrict(M, basis) if basis.ncols() else fmpq_mat(0, 0))


def _krylov_restricted(M: fmpq_mat, start: fmpq_mat, keys: tuple[Key, Key] | None = None) -> tuple[fmpq_mat, fmpq_mat]:
    """:func:`_krylov_certified`, remembered by the exact entries of ``M`` and ``start``.

    ``keys`` are exact keys of the two (:func:`_matrix_key`, or ``("T", key)`` for the
    transpose of the matrix of ``key``) when the caller has them. The matrices returned are
    the cache's own: read them, never write to them.
    """
    key = keys if keys is not None else (_matrix_key(M), _matrix_key(start))
    return _remember(_KRYLOV_CACHE, key, lambda: _krylov_certified(M, start))


def _krylov(M: fmpq_mat, start: fmpq_mat) -> fmpq_mat:
    """A basis (as columns) of the span of ``M^k start``, k >= 0, exactly (see :func:`_krylov_certified`)."""
    return fmpq_mat(_krylov_restricted(M, start)[0])  # a copy: the cached basis stays as it is


def _restrict(M: fmpq_mat, basis: fmpq_mat) -> fmpq_mat:
    """``R`` with ``M basis = basis R`` (exact; the span of ``basis`` is M-invariant).

    ``basis`` has full column rank, so on a set of rows where it is nonsingular (the pivots
    of its transpose) ``R = basis_P^-1 (M basis)_P``.
    """
    rows = _pivot_columns(basis.transpose().numer_denom()[0])
    return submatrix(basis, rows=rows).solve(submatrix(M * basis, rows=rows))


def _modulus_location(z: acb, factor: fmpq_poly, others: list[acb]) -> tuple[Location, float, float]:
    mod = abs(z)
    lo, hi = float(mod.lower()), float(mod.upper())
    if mod < 1:
        return Location.INSIDE, lo, hi
    if mod > 1:
        return Location.OUTSIDE, lo, hi
    coeffs = factor.coeffs()
    if factor.degree() == 1 and abs(coeffs[0]) == abs(coeffs[1]):
        return Location.ON, 1.0, 1.0
    rev = coeffs[::-1]
    self_reciprocal = all(a == b for a, b in zip(coeffs, rev)) or all(a == -b for a, b in zip(coeffs, rev))
    if self_reciprocal:
        mirror = 1 / z.conjugate()
        if not any(mirror.overlaps(w) for w in others):
            return Location.ON, 1.0, 1.0  # 1/conj(z) is a root in z's own isolating ball: |z| = 1
    return Location.UNDECIDED, lo, hi


@dataclass(frozen=True)
class Mode:
    """A root of a minimal polynomial with its exact identity.

    Two modes are the same algebraic number iff their ``factor`` (the monic irreducible
    factor over Q, as its coefficients from degree 0 up) and ``index`` (the position of
    the root among that factor's roots, which are distinct and isolated by balls) agree.
    """

    factor: tuple[str, ...]
    index: int
    root: Root


#: An exact key of a matrix (:func:`_matrix_key`), or ``("T", key)``: the transpose of the matrix of ``key``.
Key = tuple[Any, ...]


#: Most entries :func:`_modes` remembers: the same loop is decided many times (every statement
#: of a figure, the re-check of a printed counterexample, the standard and resilient parts).
MODES_CACHE_SIZE = 512
_MODES_CACHE: OrderedDict[tuple[Any, ...], tuple[tuple[Mode, ...], int]] = OrderedDict()
#: Most entries each inner cache remembers: the Krylov bases and restrictions by their exact
#: inputs (one loop is reached from several starts and seen through several outputs), and
#: the located roots by the exact minimal part (different starts and outputs often leave the
#: same one). Their matrices hold large integers, hence fewer entries than the outer cache.
STAGE_CACHE_SIZE = 128
_KRYLOV_CACHE: OrderedDict[tuple[Any, ...], tuple[fmpq_mat, fmpq_mat]] = OrderedDict()
_ROOTS_CACHE: OrderedDict[tuple[Any, ...], tuple[Mode, ...]] = OrderedDict()
#: The located roots by the minimal polynomial itself: different minimal parts (another output of
#: the same loop, another agent) often have one minimal polynomial, whose factors and roots are
#: then found once. Entries are small: a polynomial's integer coefficients.
_POLY_CACHE: OrderedDict[tuple[Any, ...], tuple[Mode, ...]] = OrderedDict()


K = TypeVar("K")
V = TypeVar("V")


def _remember(cache: OrderedDict[K, V], key: K, compute: Callable[[], V], size: int | None = None) -> V:
    """``cache[key]``, computed by ``compute()`` on a miss; the least recently used entry goes beyond ``size``."""
    if key in cache:
        cache.move_to_end(key)
        return cache[key]
    value = compute()
    cache[key] = value
    if len(cache) > (STAGE_CACHE_SIZE if size is None else size):
        cache.popitem(last=False)
    return value


def _matrix_key(X: fmpq_mat) -> tuple[int, int, tuple[int, ...], int]:
    """An exact key of ``X``: its shape, the integer numerators over the common denominator, that denominator.

    Equal keys iff equal matrices (flint keeps every rational reduced, the common
    denominator is the least one); Python ints hash fast, flint's rationals do not.
    """
    numer, denom = X.numer_denom()
    return X.nrows(), X.ncols(), tuple(map(int, numer.entries())), int(denom)


def _modes(Ma: fmpq_mat, Z0: fmpq_mat, Ca: fmpq_mat, prec: int = 200) -> tuple[tuple[Mode, ...], int]:
    """Keyed roots of the minimal polynomial of the part of ``Ma`` reached from ``Z0`` and seen by ``Ca``.

    Remembered by the exact entries of the three matrices (the result is a function of
    them alone), the last :data:`MODES_CACHE_SIZE` inputs.
    """
    keys = (_matrix_key(Ma), _matrix_key(Z0), _matrix_key(Ca))
    return _remember(_MODES_CACHE, (*keys, prec), lambda: _decide_modes(Ma, Z0, Ca, prec, keys), MODES_CACHE_SIZE)


def _decide_modes(Ma: fmpq_mat, Z0: fmpq_mat, Ca: fmpq_mat, prec: int, keys: tuple[Key, Key, Key]) -> tuple[tuple[Mode, ...], int]:
    """:func:`_modes` computed (``keys``: the three matrices' :func:`_matrix_key`): exact Krylov bases, the
    minimal polynomial, its roots located.

    Where a stage keeps everything (the start reaches every state, or the output sees every
    state reached), its restriction is similar to the matrix it restricts, and the next
    stage works on that matrix instead: the same minimal polynomial and dimension, from
    smaller numbers, and shared with every other input that keeps everything.
    """
    kM, kZ, kC = keys
    R, Mr = _krylov_restricted(Ma, Z0, (kM, kZ))
    if R.ncols() == 0:
        return (), 0
    if R.ncols() == Ma.nrows():
        Mr, Cr, kMr, kCr = Ma, Ca, kM, kC
    else:
        Cr = Ca * R
        kMr, kCr = _matrix_key(Mr), _matrix_key(Cr)
    O, Mo = _krylov_restricted(Mr.transpose(), Cr.transpose(), (("T", kMr), ("T", kCr)))
    if O.ncols() == 0:
        return (), 0
    part, kpart = (Mr, kMr) if O.ncols() == Mr.nrows() else (Mo, _matrix_key(Mo))
    return _remember(_ROOTS_CACHE, (kpart, prec), lambda: polynomial_modes(part.minpoly(), prec)), O.ncols()


def polynomial_modes(mu: fmpq_poly, prec: int) -> tuple[Mode, ...]:
    """:func:`_located_modes` of ``mu``, remembered by its exact coefficients (:data:`_POLY_CACHE`)."""
    key = (tuple(int(c) for c in mu.numer().coeffs()), int(mu.denom()), prec)
    return _remember(_POLY_CACHE, key, lambda: _located_modes(mu, prec), MODES_CACHE_SIZE)


def _located_modes(mu: fmpq_poly, prec: int) -> tuple[Mode, ...]:
    """The roots of the minimal polynomial ``mu``, keyed by their irreducible factor and located."""
    modes = []
    with ctx.workprec(prec):
        _, factors = mu.factor()
        monic = [(f / f.coeffs()[-1], e) for f, e in factors]
        all_roots = [(z, f, e, j) for f, e in monic for j, (z, _) in enumerate(complex_roots(f))]
        for k, (z, f, e, j) in enumerate(all_roots):
            others = [w for i, (w, _, _, _) in enumerate(all_roots) if i != k]
            where, lo, hi = _modulus_location(z, f, others)
            key = tuple(str(c) for c in f.coeffs())
            modes.append(Mode(key, j, Root(complex(z), lo, hi, int(e), where)))
    return tuple(modes)


def minimal_roots(Ma: fmpq_mat, Z0: fmpq_mat, Ca: fmpq_mat, prec: int = 200) -> tuple[tuple[Root, ...], int]:
    """Roots of the minimal polynomial of the output sequence ``Ca Ma^k Z0``, exactly decided."""
    modes, dim = _modes(Ma, Z0, Ca, prec)
    return tuple(m.root for m in modes), dim


def classify(roots: tuple[Root, ...]) -> Behaviour:
    """The behaviour the roots imply (see the module docstring)."""
    if any(r.location is Location.OUTSIDE or (r.location is Location.ON and r.multiplicity > 1) for r in roots):
        return UNBOUNDED
    if any(r.location is Location.UNDECIDED for r in roots):
        return UNDECIDED
    if any(r.location is Location.ON for r in roots):
        return BOUNDED
    return CONVERGES


def _exact(X: Any, name: str) -> fmpq_mat:
    return to_fmpq_mat(np.atleast_2d(np.asarray(X, dtype=float)) if not isinstance(X, fmpq_mat) else X, name)


def _augmented(Mx: fmpq_mat, E: Any, W: Any, w0: Any, Cx: fmpq_mat, x0: Any | None) -> tuple[fmpq_mat, fmpq_mat, fmpq_mat]:
    """``[[M, E], [0, W]]``, the initial columns (every ``x(0)`` or the given one, and ``w(0)``), ``[C, 0]``."""
    n = Mx.nrows()
    Wx = None if W is None else _exact(W, "W")
    q = 0 if Wx is None else Wx.nrows()
    Ma = Mx if Wx is None or not q else block([[Mx, _exact(E, "E")], [zeros(q, n), Wx]])
    columns = [vstack([eye(n) if x0 is None else column(x0, "x0"), zeros(q, n if x0 is None else 1)])]
    if q:
        columns.append(vstack([zeros(n, 1), column(w0, "w0")]))
    Ca = hstack([Cx, zeros(Cx.nrows(), q)]) if q else Cx
    return Ma, hstack(columns), Ca


def _describe(roots: tuple[Root, ...]) -> str:
    return ", ".join(f"{r.value.real:.4g}{r.value.imag:+.4g}j ({r.location}, x{r.multiplicity})" for r in roots)


def response(M: Any, E: Any, W: Any, w0: Any, C: Any, x0: Any | None = None) -> LongRun:
    """Decide the output of ``x+ = M x + E w``, ``w+ = W w``, ``y = C x``.

    Parameters
    ----------
    M, E, W, C : array_like
        Real matrices (floats are taken as their exact values, ``fmpq_mat`` as they
        are); ``W`` may be None (no attack).
    w0 : array_like or fmpq_mat
        The attack generator's initial state.
    x0 : array_like or fmpq_mat or None
        A given initial state, or None for "every initial state".
    """
    Mx, Cx = _exact(M, "M"), _exact(C, "C")
    roots, dim = minimal_roots(*_augmented(Mx, E, W, w0, Cx, x0))
    return LongRun(classify(roots), roots, dim, f"minimal part of dimension {dim}; roots: {_describe(roots)}")


def sinusoid_response(M: Any, E: Any, C: Any, frequency: Fraction | float, x0: Any | None = None) -> LongRun:
    """Output of ``x+ = M x + E u`` under ``u(k) = sin(frequency k + phase) v`` (any ``v``, phase).

    The loop's own minimal part (reached from the input and the initial states, seen by
    ``C``) decides: a root outside, or a repeated one on the circle, makes ``y``
    unbounded; otherwise ``y`` is bounded, since ``exp(i frequency)`` is never a root of
    the rational loop for a nonzero rational frequency (no resonance). It does not tend
    to 0 when the input reaches what ``C`` sees (some ``C M^j E`` nonzero, exactly): the
    steady state ``Im(exp(i (frequency k + phase)) C (zI - M)^-1 E v)`` is then nonzero for
    some ``v``, since ``(zI - M)^-1`` at the transcendental ``z = exp(i frequency)`` is a
    polynomial in ``M`` with algebraically independent coefficients (Lindemann-Weierstrass).
    Otherwise the free loop decides.
    """
    Mx, Ex, Cx = _exact(M, "M"), _exact(E, "E"), _exact(C, "C")
    n = Mx.nrows()
    start = hstack([eye(n), Ex]) if x0 is None else Ex
    roots, dim = minimal_roots(Mx, start, Cx)
    if dim == 0:
        return LongRun(CONVERGES, roots, 0, "the output sees nothing the input or the initial states reach: y = 0")
    loop = classify(roots)
    if loop in (UNBOUNDED, UNDECIDED):
        return LongRun(loop, roots, dim, f"the loop's minimal part is {loop}")
    if _seen(Mx, Ex, Cx):
        return LongRun(BOUNDED, roots, dim, f"loop {loop}; the input reaches the output: a nonzero steady state "
                       f"at exp(i {float(frequency):g}) (no resonance)")
    return LongRun(loop, roots, dim, f"loop {loop}; the input never reaches the output")


def bibo_response(M: Any, E: Any, C: Any, x0: Any | None = None) -> LongRun:
    """Output of ``x+ = M x + E u`` for an arbitrary bounded input ``u`` (e.g. a random attack).

    Bounded for every bounded input iff every root of the part reached from ``E`` (and the
    initial states) and seen by ``C`` is strictly inside the unit circle; a root on or
    outside it lets some bounded input (an i.i.d. random one almost surely) drive ``y``
    without bound.
    """
    Mx, Ex, Cx = _exact(M, "M"), _exact(E, "E"), _exact(C, "C")
    n = Mx.nrows()
    start = hstack([eye(n), Ex]) if x0 is None else Ex
    roots, dim = minimal_roots(Mx, start, Cx)
    if any(r.location in (Location.ON, Location.OUTSIDE) for r in roots):
        behaviour = UNBOUNDED
    elif any(r.location is Location.UNDECIDED for r in roots):
        behaviour = UNDECIDED
    else:
        behaviour = BOUNDED if dim else CONVERGES
    return LongRun(behaviour, roots, dim, f"bounded-input bounded-output test on a minimal part of dimension {dim}")


#: Behaviours in increasing order: :func:`superposed_response` bounds the behaviour between two ranks.
_ORDER = (CONVERGES, BOUNDED, UNBOUNDED)


@dataclass(frozen=True)
class Sinusoid:
    """The input ``sin(frequency k + phase) column`` for steps ``k >= start``, zero before.

    ``column`` is the direction the input enters the state with, amplitude included
    (exact, or floats as their exact values); ``frequency`` and ``phase`` are exact
    rationals (a float counts as its exact binary value), and ``frequency`` must be nonzero.
    """

    column: Any
    frequency: Fraction | float
    phase: Fraction | float = 0.0
    start: int = 0


def _term_ranks(location: Location, multiplicity: int) -> tuple[int, int]:
    """Lowest and highest rank (in :data:`_ORDER`) of ``p(k) mu^k`` with ``deg p = multiplicity - 1``."""
    if multiplicity == 0 or location is Location.INSIDE:
        return 0, 0
    if location is Location.OUTSIDE:
        return 2, 2
    if location is Location.ON:
        return (1, 1) if multiplicity == 1 else (2, 2)
    return 0, 2  # modulus undecided


def _ranks(modes: tuple[Mode, ...]) -> tuple[int, int]:
    """The ranks of a sequence whose minimal polynomial has exactly these roots (what :func:`classify` decides)."""
    ranks = [_term_ranks(m.root.location, m.root.multiplicity) for m in modes]
    return max((r[0] for r in ranks), default=0), max((r[1] for r in ranks), default=0)


def _seen(Mx: fmpq_mat, column: fmpq_mat, Cx: fmpq_mat) -> bool:
    """Whether some Markov parameter ``C M^j column`` is nonzero (the input reaches what ``C`` sees)."""
    v = column
    for _ in range(Mx.nrows()):
        if any(x != 0 for x in (Cx * v).entries()):
            return True
        v = Mx * v
    return False


def _merged(Mx: fmpq_mat, Cx: fmpq_mat, sinusoids: Any) -> dict[tuple[Fraction, Fraction, int], fmpq_mat]:
    """Sinusoids by (frequency > 0, phase, start), columns summed exactly; those ``y`` never sees dropped."""
    merged: dict[tuple[Fraction, Fraction, int], fmpq_mat] = {}
    for s in sinusoids:
        if s.frequency == 0:
            raise ValueError("a Sinusoid has frequency 0; expected a nonzero frequency (a constant input is an exosystem)")
        col, w, phi = column(s.column, "sinusoid column"), Fraction(s.frequency), Fraction(s.phase)
        if w < 0:  # sin(-w k + phi) = -sin(w k - phi)
            w, phi, col = -w, -phi, -col
        key = (w, phi, int(s.start))
        merged[key] = merged[key] + col if key in merged else col
    return {key: col for key, col in merged.items() if _seen(Mx, col, Cx)}


def _unit(angle: Fraction) -> acb:
    return acb(0, arb(to_fmpq(angle))).exp()


def _steady_ranks(Mx: fmpq_mat, Cx: fmpq_mat, omega: Fraction, classes: list[tuple[Fraction, fmpq_mat]],
                  prec: int = 200) -> tuple[int, int]:
    """Ranks of the steady state ``Im(exp(i omega k) C (zI - M)^-1 sum_phi exp(i phi) G_phi)``, ``z = exp(i omega)``.

    By Lindemann-Weierstrass, ``exp(i phi)`` for distinct rational ``phi`` are linearly
    independent over the algebraic numbers and ``z`` is transcendental, so one phase class
    that ``y`` sees gives a nonzero steady state exactly; several are compared by balls.
    """
    classes = [(phi, G) for phi, G in classes if _seen(Mx, G, Cx)]
    if not classes:
        return 0, 0
    if len(classes) == 1:
        return 1, 1
    n = Mx.nrows()
    with ctx.workprec(prec):
        z = _unit(omega)
        A = acb_mat(n, n)
        g = acb_mat(n, 1)
        for i in range(n):
            for j in range(n):
                A[i, j] = (z if i == j else acb(0)) - acb(arb(Mx[i, j]))
        for phi, G in classes:
            e = _unit(phi)
            for i in range(n):
                g[i, 0] += e * acb(arb(G[i, 0]))
        try:
            h = acb_mat(Cx) * A.solve(g)
        except (ZeroDivisionError, ValueError):
            return 0, 1
        return (1, 1) if any(not h[i, 0].contains(0) for i in range(h.nrows())) else (0, 1)


# ------------------------------------------------------------------ rigorous bounds on sup ||y||

#: Working precisions (bits) of :func:`modal_sup`, tried in order until its modal system is solved.
BOUND_PRECISIONS = (128, 512)
#: The roots of each irreducible factor as balls, by (factor, precision): a bound reads them again.
_ROOT_BALLS: OrderedDict[tuple[Any, ...], tuple[acb, ...]] = OrderedDict()


def _factor_roots(factor: tuple[str, ...], prec: int) -> tuple[acb, ...]:
    """The roots of the monic factor with these coefficients (degree 0 up), as balls at ``prec`` bits."""
    def compute() -> tuple[acb, ...]:
        with ctx.workprec(prec):
            return tuple(z for z, _ in complex_roots(fmpq_poly([fmpq(c) for c in factor])))
    return _remember(_ROOT_BALLS, (factor, prec), compute, MODES_CACHE_SIZE)


def _root_ball(mode: Mode, prec: int, located: int = 200) -> acb:
    """The root of ``mode`` as a ball at ``prec`` bits: the one of its factor's roots inside the ball that
    :func:`_located_modes` isolated at ``located`` bits (the factor's roots are distinct, so exactly one)."""
    isolated = _factor_roots(mode.factor, located)[mode.index]
    if prec == located:
        return isolated
    found = [z for z in _factor_roots(mode.factor, prec) if z.overlaps(isolated)]
    return found[0] if len(found) == 1 else isolated


def _float_up(x: arb) -> float:
    """A float that is at least every point of ``x`` (its upper end, rounded up)."""
    top = x.upper()
    value = float(top)
    return value if arb(value) >= top else math.nextafter(value, math.inf)


def _norm_up(entries: Sequence[acb]) -> arb:
    """A ball whose upper end bounds the 2-norm of a complex vector given by balls (from the entries'
    upper ends, so a ball around 0 gives a finite bound, not the square root of a negative number)."""
    total = arb(0)
    for e in entries:
        top = abs(e).upper()
        total += top * top
    return total.upper().sqrt()


def _chain_peak(r: arb, j: int) -> arb:
    """An upper bound of ``max_(k >= j) binom(k, j) rho^(k - j)`` for every ``0 <= rho <= r < 1`` (``r`` exact).

    The terms grow in ``rho``, so ``r`` bounds them; in ``k`` they rise while
    ``r (k + 1) >= k + 1 - j``, i.e. up to about ``k* = j / (1 - r)``, and fall after, so the
    largest over a window of integers around ``k*`` (from its enclosure) is the maximum; 1
    for ``j = 0``. Beyond ``k* = 10^6``, the sum ``(1 - r)^-(j + 1)`` over every ``k`` instead.
    """
    if j == 0:
        return arb(1)
    r = r.upper()
    peak = arb(j) / (1 - r)
    if not (peak.is_finite() and peak < 10**6 and peak.rad() < 1):
        return 1 / (1 - r) ** (j + 1)  # the sum over k bounds the peak too
    best = arb(0)
    first = max(j, math.floor(float(peak.lower())) - 2)
    for k in range(first, max(first, math.ceil(float(peak.upper())) + 2) + 1):  # k* among them
        best = best.max(arb(math.comb(k, j)) * r ** (k - j))
    return best


def modal_sup(modes: Sequence[Mode], values: Callable[[], acb_mat], width: int,
              summed: bool = False) -> tuple[arb | None, str]:
    """A rigorous bound of ``sup_k sum_g ||y_g(k)||_2`` (``summed``: of ``sum_k``) over ``k >= 0``.

    ``y(k)`` is a sequence of vectors annihilated by ``prod (z - lambda)^e`` over the modes
    (each mode's root ``lambda`` and its multiplicity ``e``), so ``y(k) = sum_lambda sum_(j < e)
    c_(lambda, j) binom(k, j) lambda^(k - j)``. The coefficients are solved in balls from
    ``y(0), ..., y(D - 1)`` (``D = sum e``, a confluent Vandermonde system), and each term is
    bounded by ``||c|| sup_k binom(k, j) |lambda|^(k - j)``: 1 for ``j = 0`` (``|lambda| <= 1``),
    else the peak over ``k`` at ``r``, the upper end of ``|lambda| < 1`` (:func:`_chain_peak`); when
    ``summed``, by ``||c|| sum_k binom(k, j) r^(k - j) = ||c|| (1 - r)^-(j + 1)``. ``y_g`` are the consecutive groups of
    ``width`` entries of ``y``.

    Parameters
    ----------
    modes : sequence of Mode
        Located roots (:func:`_modes`); a root on the circle must be simple (and ``summed``
        False), every other root inside.
    values : callable
        ``values()`` returns the ``D x (groups * width)`` matrix of ``y(0), ..., y(D - 1)`` (row
        ``k`` is ``y(k)``) as balls at the working precision it is called under; it is called
        once per precision of :data:`BOUND_PRECISIONS` until the system is solved.
    width : int
        Entries per group.
    summed : bool
        Bound the sum over ``k`` instead of the supremum.

    Returns
    -------
    (arb or None, str)
        The bound (read its upper end), or None and why there is none.
    """
    terms = [(m, j) for m in modes for j in range(m.root.multiplicity)]
    for m in modes:
        loc = m.root.location
        if loc is Location.ON and (summed or m.root.multiplicity > 1) or loc not in (Location.ON, Location.INSIDE):
            return None, f"a root {m.root.value:.4g} {loc} (x{m.root.multiplicity}) bounds no {'sum' if summed else 'supremum'}"
    if not terms:
        return arb(0), "no mode"
    D = len(terms)
    for prec in BOUND_PRECISIONS:
        with ctx.workprec(prec):
            roots = {id(m): _root_ball(m, prec) for m in modes}
            V = acb_mat(D, D)
            for col, (m, j) in enumerate(terms):
                z = roots[id(m)]
                for k in range(j, D):
                    V[k, col] = acb(math.comb(k, j)) * z ** (k - j)
            try:
                Y = values()
                if Y.nrows() != D:
                    raise ValueError(f"modal_sup has {Y.nrows()} values; expected {D} (the multiplicities' sum)")
                X = V.solve(Y)
            except ZeroDivisionError:  # a singular ball: more bits
                continue
            total = arb(0)
            radii: list[arb | None] = []  # |lambda| bounded above, None on the circle
            sizes: list[arb] = []  # sum over the groups of ||c||
            for row, (m, j) in enumerate(terms):
                r = None if m.root.location is Location.ON else abs(roots[id(m)]).upper()
                if r is not None and not r < 1:
                    return None, f"|{m.root.value:.4g}| not proved below 1 at {prec} bits"
                size = sum((_norm_up([X[row, c] for c in range(g, g + width)]) for g in range(0, X.ncols(), width)), arb(0))
                radii.append(r)
                sizes.append(size)
                if r is None:
                    total += size  # |lambda^k| = 1
                else:
                    total += size * ((1 / (1 - r) ** (j + 1)) if summed else _chain_peak(r, j))
            if not total.is_finite():
                continue
            how = f"{D} modal coefficients in balls ({prec} bits)"
            if not summed:
                first = max((_group_norms(Y, k, width) for k in range(D)), key=lambda x: float(x.upper()))
                if total.upper() > 2 * first.upper():  # loose (cancelling terms): the first steps exactly, then the tail
                    refined = _head_and_tail(X, terms, roots, radii, sizes, width, first)
                    if refined is not None and refined[0].upper() < total.upper():
                        return refined[0], f"{how}, its first {refined[1]} steps in balls and the tail after"
            return total, how
    return None, f"the modal system of {D} roots is not solved in balls at {BOUND_PRECISIONS[-1]} bits"


#: Most steps :func:`_head_and_tail` evaluates before it bounds the rest by the modes' tails.
HEAD_STEPS = 1024


def _group_norms(Y: acb_mat, k: int, width: int) -> arb:
    """``sum_g ||y_g(k)||`` of row ``k`` of ``Y`` (groups of ``width`` entries), bounded above."""
    return sum((_norm_up([Y[k, c] for c in range(g, g + width)]) for g in range(0, Y.ncols(), width)), arb(0))


def _chain_tail(r: arb, j: int, K: int) -> arb:
    """An upper bound of ``sup_(k >= K) binom(k, j) rho^(k - j)`` for ``0 <= rho <= r < 1``."""
    if K <= j:
        return _chain_peak(r, j)
    if j == 0:
        return r ** K
    peak = arb(j) / (1 - r)
    if peak.is_finite() and peak + 1 < K:  # past the peak the terms fall
        return arb(math.comb(K, j)) * r ** (K - j)
    return _chain_peak(r, j)


def _head_and_tail(X: acb_mat, terms: list[tuple[Mode, int]], roots: dict[int, acb], radii: list[arb | None],
                   sizes: list[arb], width: int, first: arb) -> tuple[arb, int] | None:
    """``max(max_(k < K) ||y(k)||, sum_on ||c|| + sum_inside ||c|| tail_K)``: a tighter bound where modal terms cancel.

    ``y(k)`` for ``k < K`` from the modal form in balls (one matrix product); ``K`` the first
    power of 2 from 32 at which the inside terms' tails add at most a tenth of the larger of
    the circle's terms and the first values, at most :data:`HEAD_STEPS` (None beyond).
    """
    on = sum((size for size, r in zip(sizes, radii) if r is None), arb(0))
    scale = on.upper().max(first.upper())
    K = 32
    while True:
        tail = sum((size * _chain_tail(r, j, K) for size, r, (_, j) in zip(sizes, radii, terms) if r is not None), arb(0))
        if tail.upper() <= scale / 10:
            break
        K *= 2
        if K > HEAD_STEPS:
            return None
    D = len(terms)
    P = acb_mat(K, D)
    for col, (m, j) in enumerate(terms):
        z, power = roots[id(m)], acb(1)
        for k in range(j, K):
            P[k, col] = acb(math.comb(k, j)) * power
            power *= z
    H = P * X
    head = arb(0)
    for k in range(K):
        head = head.max(_group_norms(H, k, width).upper())
    return head.max((on + tail).upper()), K


def _exact_values(M: fmpq_mat, start: fmpq_mat, C: fmpq_mat, D: int) -> fmpq_mat:
    """``C M^k start`` for ``k = 0..D-1``, exactly, row ``k`` the entries column after column."""
    rows = []
    v = start
    for _ in range(D):
        y = C * v
        rows.append([y[i, j] for j in range(y.ncols()) for i in range(y.nrows())])
        v = M * v
    return fmpq_mat(rows) if rows else fmpq_mat(0, C.nrows() * start.ncols())


def _sequence_sup(modes: Sequence[Mode], M: fmpq_mat, start: fmpq_mat, C: fmpq_mat,
                  summed: bool = False) -> tuple[arb | None, str]:
    """:func:`modal_sup` of ``C M^k start`` (one group per column of ``start``), from its exact values."""
    Y = _exact_values(M, start, C, sum(m.root.multiplicity for m in modes))
    return modal_sup(modes, lambda: acb_mat(Y), C.nrows(), summed)


def _sinusoid_sup(Mx: fmpq_mat, Cx: fmpq_mat, key: tuple[Fraction, Fraction, int], b: fmpq_mat) -> tuple[arb | None, str]:
    """A rigorous bound of ``sup_k ||y(k)||`` for ``x+ = M x + sin(w k + phi) b`` from rest at step ``s``.

    ``x(k) = Im(exp(i (w k + phi)) q) - M^(k - s) Im(exp(i theta) q)``, ``q = (zI - M)^-1 b``,
    ``z = exp(i w)``, ``theta = w s + phi``: the steady state's part is at most ``||C q||``,
    the free response's is :func:`modal_sup` on the modes reached from ``b`` (``q`` lies in
    their Krylov space).
    """
    w, phi, start = key
    modes, _ = _modes(Mx, b, Cx)
    D = sum(m.root.multiplicity for m in modes)
    n = Mx.nrows()
    steady: list[arb] = []

    def values() -> acb_mat:
        z = _unit(w)
        A = acb_mat(n, n)
        for i in range(n):
            for j in range(n):
                A[i, j] = (z if i == j else acb(0)) - acb(arb(Mx[i, j]))
        q = A.solve(acb_mat(b))
        Ca = acb_mat(Cx)
        steady[:] = [_norm_up([e for e in (Ca * q).entries()])]
        e = _unit(w * start + phi)
        v = acb_mat(n, 1, [acb((e * x).imag) for x in q.entries()])
        Ma = acb_mat(Mx)
        rows = []
        for _ in range(D):
            rows.append((Ca * v).entries())
            v = Ma * v
        return acb_mat(rows) if rows else acb_mat(0, Cx.nrows())

    free, how = modal_sup(modes, values, Cx.nrows())
    if free is None:
        return None, how
    if not steady:  # nothing reached from b is seen: y = 0
        return arb(0), how
    return steady[0] + free, how


def superposed_response(
    M: Any,
    C: Any,
    x0: Any | None = None,
    E: Any = None,
    W: Any = None,
    w0: Any = None,
    sinusoids: Any = (),
    noise: Any = None,
    earlier: Sequence[fmpq_mat] = (),
) -> LongRun:
    """Decide ``y = C x`` for ``x+ = M x + E w + sum_j sinusoid_j(k) + N u(k)``, ``w+ = W w``.

    By linearity ``y`` is the sum of three parts, each decided exactly: the rational part
    (``x0`` and the exosystem ``w``, :func:`response`), the sinusoids (each from rest at
    its start) and the response to ``u``, an arbitrary bounded input (i.i.d. random
    components, each column of ``N`` one of them). After every start, ``y`` is a finite
    sum of terms ``p_mu(k) mu^k`` plus the random part, and the parts are combined term by
    term:

    - the rational part's terms are exact (roots and multiplicities of the minimal
      polynomial of its output sequence);
    - a sinusoid ``sin(w k + phi) b`` from rest at ``s`` is its steady state at the
      transcendental ``exp(+-i w)``, which no other term shares, plus the free loop
      response from ``-Im(exp(i theta) (zI - M)^-1 b)``, ``theta = w s + phi``. That state
      is ``Q b`` for a function ``Q`` of ``M`` that is invertible on every eigenvalue except
      ``-1`` when ``theta = w / 2`` (and ``0``) (Lindemann-Weierstrass), so with a single
      sinusoid its free response has exactly the roots of the loop part reached from ``b``
      and seen by ``C``; with several, only that upper bound is known;
    - where the rational part and the sinusoids' free responses share a root and the
      sinusoids' multiplicity is not known to differ, the coefficients could cancel and
      that term is only bounded above;
    - the random part is unbounded (almost surely; no deterministic part cancels a
      growing variance) if it reaches a root on or outside the circle, bounded and not
      convergent if it reaches anything at all.

    Each term gives a lowest and a highest behaviour; the result is decided when the
    highest over the terms equals the lowest, and UNDECIDED otherwise.

    Parameters
    ----------
    M, C : array_like or fmpq_mat
        Loop and output.
    x0 : array_like or fmpq_mat or None
        The state when the exosystem's state is ``w0``, or None for "every initial
        state": then the worst behaviour over all of them, the larger of the free loop's
        (the same for every scaling of ``x0``) and that of the response from rest.
    E, W, w0 : array_like or fmpq_mat, optional
        The rational exosystem and its state (None: none).
    sinusoids : sequence of Sinusoid
        Sinusoidal inputs; same frequency, phase and start are summed exactly first (two
        opposite ones cancel).
    noise : array_like or fmpq_mat, optional
        Columns along which independent arbitrary bounded inputs enter, each input in
        ``[-1, 1]`` (the bound assumes it; the behaviour does not).
    earlier : sequence of fmpq_mat
        The rational part's states (columns over ``M``'s space) at the steps before the one
        of ``x0``, when ``x0`` was reached from them: their outputs join the bound.

    Returns
    -------
    LongRun
        The behaviour, the roots of every part, the sum of the parts' dimensions and a
        detail naming each part's contribution. When BOUNDED from a given ``x0``, ``bound``
        is a rigorous upper bound of ``sup ||y(k)||_2`` over the steps of ``earlier`` and
        every step from ``x0``'s on: the rational part's (the larger of ``earlier``'s exact
        outputs and :func:`modal_sup` from ``x0``), plus each sinusoid's (its steady state and
        free response, from rest at its start), plus the bounded inputs' (the sum over
        ``k`` of the impulse response's norm, each input in ``[-1, 1]``).
    """
    Mx, Cx = _exact(M, "M"), _exact(C, "C")
    n = Mx.nrows()
    parts: list[str] = []
    every = x0 is None
    Ma, Z0, Ca = _augmented(Mx, E, W, w0, Cx, fmpq_mat(n, 1) if every else x0)
    rational, dim = _modes(Ma, Z0, Ca)
    terms: dict[tuple[tuple[str, ...], int], list[Any]] = {(m.factor, m.index): [m.root, m.root.multiplicity, 0, False]
                                                           for m in rational}
    roots = [m.root for m in rational]
    parts.append(f"rational part from rest (dimension {dim}): {_describe(tuple(roots)) or 'none'}")
    lo = hi = 0
    merged = _merged(Mx, Cx, sinusoids)
    if merged:
        free, fdim = _modes(Mx, hstack(list(merged.values())), Cx)
        dim += fdim
        single = next(iter(merged)) if len(merged) == 1 else None
        corner = single is not None and 2 * (single[0] * single[2] + single[1]) == single[0]  # theta = w / 2
        for m in free:
            term = terms.setdefault((m.factor, m.index), [m.root, 0, 0, False])
            term[2] = m.root.multiplicity
            term[3] = len(merged) == 1 and not (corner and m.factor == ("1", "1"))
            roots.append(m.root)
        for omega in sorted({key[0] for key in merged}):
            classes: dict[Fraction, fmpq_mat] = {}
            for (w_, phi_, _), col in merged.items():
                if w_ == omega:
                    classes[phi_] = classes[phi_] + col if phi_ in classes else col
            s_lo, s_hi = _steady_ranks(Mx, Cx, omega, list(classes.items()))
            lo, hi = max(lo, s_lo), max(hi, s_hi)
            parts.append(f"steady state at frequency {float(omega):g}: {'/'.join(sorted({_ORDER[s_lo], _ORDER[s_hi]}))}")
        parts.append(f"{len(merged)} sinusoid(s), free responses {'exact' if len(merged) == 1 else 'bounded above'} "
                     f"(dimension {fdim}): {_describe(tuple(m.root for m in free)) or 'none'}")
    for root, e_r, e_f, known in terms.values():
        if e_f == 0 or e_r > e_f:
            low = high = e_r
        elif known and e_f > e_r:
            low = high = e_f
        else:
            low, high = 0, e_f  # the coefficients may cancel
        lo, hi = max(lo, _term_ranks(root.location, low)[0]), max(hi, _term_ranks(root.location, high)[1])
    found: tuple[Mode, ...] = ()
    N = None if noise is None else _exact(noise, "noise")
    if N is not None:
        found, ndim = _modes(Mx, N, Cx)
        dim += ndim
        roots += [m.root for m in found]
        if any(m.root.location in (Location.ON, Location.OUTSIDE) for m in found):
            lo, hi = 2, 2  # a growing variance
        elif ndim:
            undecided = any(m.root.location is Location.UNDECIDED for m in found)
            lo, hi = max(lo, 1), max(hi, 2 if undecided else 1)
        parts.append(f"bounded input (dimension {ndim}): {_describe(tuple(m.root for m in found)) or 'none'}")
    if every:
        found, idim = _modes(Mx, eye(n), Cx)
        dim += idim
        roots += [m.root for m in found]
        f_lo, f_hi = _ranks(found)
        lo, hi = max(lo, f_lo), max(hi, f_hi)
        parts.append(f"free loop from every initial state (dimension {idim})")
    behaviour = _ORDER[lo] if lo == hi else UNDECIDED
    if behaviour is not BOUNDED:
        return LongRun(behaviour, tuple(roots), dim, "; ".join(parts))
    if every:
        return LongRun(behaviour, tuple(roots), dim, "; ".join(parts), None,
                       "no bound: it scales with the initial state, which is not given")
    state = Z0 * fmpq_mat([[1]] * Z0.ncols())  # (x0, w0): the columns of the given state and the generator's, added
    rational_sup, how = _sequence_sup(rational, Ma, state, Ca)
    if rational_sup is not None and earlier:
        before = max(_norm_up([acb(arb(v)) for v in (Cx * x).entries()]).upper() for x in earlier)
        rational_sup, how = rational_sup.upper().max(before), f"{how} and {len(earlier)} earlier steps exactly"
    parts_sup = [("rational part", rational_sup, how)]
    parts_sup += [(f"sinusoid at frequency {float(key[0]):g}", *_sinusoid_sup(Mx, Cx, key, col)) for key, col in merged.items()]
    if N is not None:  # each source in [-1, 1]: at most the sum over k of the impulse response's norm
        parts_sup.append(("bounded input", *_sequence_sup(found, Mx, N, Cx, summed=True)))
    missing = [f"{name}: {how}" for name, value, how in parts_sup if value is None]
    if missing:
        return LongRun(behaviour, tuple(roots), dim, "; ".join(parts), None, "no rigorous bound (" + "; ".join(missing) + ")")
    bound = _float_up(sum((value for _, value, _ in parts_sup if value is not None), arb(0)))
    how = "; ".join(f"{name} by {how}" for name, _, how in parts_sup)
    return LongRun(behaviour, tuple(roots), dim, "; ".join(parts), bound,
                   f"sup ||y|| <= {bound:.6g} (rigorous: the sum of the parts' bounds; {how})")
