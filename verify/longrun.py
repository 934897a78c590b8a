"""Long-run behaviour of a linear system driven by an attack generator, decided exactly.

``x(k+1) = M x(k) + E w(k)``, ``w(k+1) = W w(k)``, ``y = C x``. The augmented matrix
``[[M, E], [0, W]]`` acts on ``(x, w)``; only the part that the initial conditions (every
``x(0)``, or a given one, and the given ``w(0)``) reach and that ``y`` observes matters.
Its minimal polynomial ``mu`` is computed exactly over the rationals (two Krylov
subspaces, flint ``fmpq_mat``), factored over Q, and each root's modulus is decided by
rigorous balls; a root of an irreducible self-reciprocal factor whose ball is isolated
from the other roots' reflections lies exactly on the unit circle. Then ``y -> 0`` iff every
root is inside; ``y`` stays bounded iff the unit-circle roots are simple in ``mu`` (no
resonance, no Jordan chain); otherwise it grows without bound.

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
from dataclasses import dataclass
from enum import StrEnum
from fractions import Fraction
from typing import Any

import numpy as np
from flint import acb, acb_mat, arb, ctx, fmpq_mat, fmpq_poly, fmpz_mat

from .exact import block, column, eye, hstack, submatrix, to_float, to_fmpq, vstack, zeros
from .kernel import to_fmpq_mat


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
    """The decided behaviour of the output and the roots that decided it."""

    behaviour: Behaviour
    roots: tuple[Root, ...]
    dimension: int
    detail: str


def _primitive_columns(X: fmpz_mat) -> fmpz_mat:
    """Each column divided by the gcd of its entries (the same span, smaller integers)."""
    rows = X.tolist()
    for j in range(X.ncols()):
        g = math.gcd(*(int(r[j]) for r in rows))
        if g > 1:
            for r in rows:
                r[j] = int(r[j]) // g
    return fmpz_mat(rows) if rows and X.ncols() else X


def _pivot_columns(X: fmpz_mat) -> list[int]:
    """The columns of ``X`` at the pivots of its reduced row echelon form: a basis of its column space."""
    R, _, rank = X.rref()
    pivots: list[int] = []
    for j in range(X.ncols()):
        if len(pivots) < rank and R[len(pivots), j] != 0:
            pivots.append(j)
    return pivots


def _columns(X: fmpz_mat, cols: list[int]) -> fmpz_mat:
    rows = X.tolist()
    return fmpz_mat([[r[j] for j in cols] for r in rows]) if cols else fmpz_mat(X.nrows(), 0)


def _krylov(M: fmpq_mat, start: fmpq_mat) -> fmpq_mat:
    """A basis (as columns) of the span of ``M^k start``, k >= 0, exactly.

    In integers: ``M`` times its common denominator has the same Krylov spaces, and the
    basis keeps the Krylov vectors themselves (made primitive) at the pivots, so their
    entries grow only linearly with k.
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


#: Most entries :func:`_modes` remembers: the same loop is decided many times (every statement
#: of a figure, the re-check of a printed counterexample, the standard and resilient parts).
MODES_CACHE_SIZE = 512
_MODES_CACHE: OrderedDict[tuple[Any, ...], tuple[tuple[Mode, ...], int]] = OrderedDict()


def _matrix_key(X: fmpq_mat) -> tuple[int, int, tuple[Any, ...]]:
    return X.nrows(), X.ncols(), tuple(X.entries())


def _modes(Ma: fmpq_mat, Z0: fmpq_mat, Ca: fmpq_mat, prec: int = 200) -> tuple[tuple[Mode, ...], int]:
    """Keyed roots of the minimal polynomial of the part of ``Ma`` reached from ``Z0`` and seen by ``Ca``.

    Remembered by the exact entries of the three matrices (the result is a function of
    them alone), the last :data:`MODES_CACHE_SIZE` inputs.
    """
    key = (_matrix_key(Ma), _matrix_key(Z0), _matrix_key(Ca), prec)
    if key in _MODES_CACHE:
        _MODES_CACHE.move_to_end(key)
        return _MODES_CACHE[key]
    found = _decide_modes(Ma, Z0, Ca, prec)
    _MODES_CACHE[key] = found
    if len(_MODES_CACHE) > MODES_CACHE_SIZE:
        _MODES_CACHE.popitem(last=False)
    return found


def _decide_modes(Ma: fmpq_mat, Z0: fmpq_mat, Ca: fmpq_mat, prec: int) -> tuple[tuple[Mode, ...], int]:
    """:func:`_modes` computed: exact Krylov bases, the minimal polynomial, its roots located."""
    R = _krylov(Ma, Z0)
    if R.ncols() == 0:
        return (), 0
    Mr = _restrict(Ma, R)
    Cr = Ca * R
    O = _krylov(Mr.transpose(), Cr.transpose())
    if O.ncols() == 0:
        return (), 0
    Mo = _restrict(Mr.transpose(), O)
    mu = Mo.minpoly()
    modes = []
    with ctx.workprec(prec):
        _, factors = mu.factor()
        monic = [(f / f.coeffs()[-1], e) for f, e in factors]
        all_roots = [(z, f, e, j) for f, e in monic for j, (z, _) in enumerate(f.complex_roots())]
        for k, (z, f, e, j) in enumerate(all_roots):
            others = [w for i, (w, _, _, _) in enumerate(all_roots) if i != k]
            where, lo, hi = _modulus_location(z, f, others)
            key = tuple(str(c) for c in f.coeffs())
            modes.append(Mode(key, j, Root(complex(z), lo, hi, int(e), where)))
    return tuple(modes), O.ncols()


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
    Ma = Mx if not q else block([[Mx, _exact(E, "E")], [zeros(q, n), Wx]])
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


def sinusoid_response(M: Any, E: Any, C: Any, frequency: float, x0: Any | None = None) -> LongRun:
    """Output of ``x+ = M x + E u`` under ``u(k) = sin(frequency k + phase) v`` (any ``v``, phase).

    The loop's own minimal part (reached from the input and the initial states, seen by
    ``C``) decides: a root outside, or a repeated one on the circle, makes ``y``
    unbounded; otherwise ``y`` is bounded, since ``exp(i frequency)`` is never a root of
    the rational loop for a nonzero rational frequency (no resonance), and it does not
    tend to 0 unless the loop's gain at that frequency vanishes.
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
    z = np.exp(1j * frequency)
    Mf, Ef, Cf = (to_float(X) for X in (Mx, Ex, Cx))
    gain = float(np.linalg.norm(Cf @ np.linalg.solve(z * np.eye(n) - Mf, Ef), 2))
    behaviour = BOUNDED if gain > 1e-12 * max(1.0, float(np.linalg.norm(Cf, 2) * np.linalg.norm(Ef, 2))) else UNDECIDED
    return LongRun(behaviour, roots, dim, f"loop {loop}; gain at exp(i {frequency:g}) is {gain:.4g} (no resonance)")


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
    (exact, or floats as their exact values); ``frequency`` and ``phase`` are read as the
    exact rationals of their floats, and ``frequency`` must be nonzero.
    """

    column: Any
    frequency: float
    phase: float = 0.0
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


def superposed_response(
    M: Any,
    C: Any,
    x0: Any | None = None,
    E: Any = None,
    W: Any = None,
    w0: Any = None,
    sinusoids: Any = (),
    noise: Any = None,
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
        Columns along which independent arbitrary bounded inputs enter.

    Returns
    -------
    LongRun
        The behaviour, the roots of every part, the sum of the parts' dimensions and a
        detail naming each part's contribution.
    """
    Mx, Cx = _exact(M, "M"), _exact(C, "C")
    n = Mx.nrows()
    parts: list[str] = []
    every = x0 is None
    rational, dim = _modes(*_augmented(Mx, E, W, w0, Cx, fmpq_mat(n, 1) if every else x0))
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
    if noise is not None:
        found, ndim = _modes(Mx, _exact(noise, "noise"), Cx)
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
    return LongRun(behaviour, tuple(roots), dim, "; ".join(parts))
