"""The resilient loop's response as an exact function of theta: its limit as theta -> 0+ and
whether it stays bounded for every theta of a range.

The loop ``z+ = (M0 + theta M1) z + E(theta) u`` on ``z = (x - xhat, d)`` (:class:`AffineLoop`,
the form of :func:`verify.systems.resilient_loop`) is eliminated exactly over ``QQ[theta, s]``
(:data:`THETA`, :data:`S`): every persistent part of ``C (x - xhat)`` under an exosystem
(:func:`exosystem_limit`), a sinusoid (:func:`sinusoid_limit`) or arbitrary bounded inputs
(:func:`noise_limit`) is a rational function of theta whose exact order as theta -> 0+
decides how it behaves (:class:`ThetaLimit`, never a grid of theta).
:func:`bounded_for_every_theta` decides where the cancelled denominators' poles lie for every
theta in ``(0, theta_max)`` by the critical polynomials of :mod:`verify.parametric`.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np
import sympy as sp
from flint import fmpq_mat, fmpq_poly
from sympy.polys.matrices import DomainMatrix

from .exact import eye, submatrix, to_fmpq, zeros
from .longrun import Location
from .parametric import critical_factors, locate

# --- theta -> 0+: the steady part of x - xhat as an exact function of theta ----------------------

#: The variables of the resilient loop's response: ``theta`` and the z-transform variable ``s``.
THETA, S = sp.symbols("theta s")
_RING = sp.QQ[THETA, S]
_T, _S = _RING.convert(THETA), _RING.convert(S)


class LimitKind(enum.StrEnum):
    """How a persistent part of ``x - xhat`` behaves as theta -> 0+ (the values are the JSON's texts)."""

    VANISHES = "vanishes"
    """Its amplitude is O(theta) (or identically 0)."""
    PERSISTS = "tends to a nonzero limit"
    """Its amplitude tends to a positive limit."""
    GROWS = "grows"
    """Its amplitude grows without bound as theta -> 0+ (or the response grows in k)."""
    UNDECIDED = "undecided"


@dataclass(frozen=True, eq=False)
class AffineLoop:
    """The resilient loop ``z+ = (M0 + theta M1) z + E(theta) u`` on ``z = (x - xhat, d)``, exactly.

    ``M0`` is the loop at theta = 0 and ``M1`` its slope; ``states`` the rows of ``x - xhat``
    (``N n``), the others the compensator states ``d`` (``N m``). The loop of
    :func:`verify.systems.resilient_loop` has ``M0 = [[A_c, -I kron B], [0, 0]]`` and
    ``M1 = [[0, 0], [c Lhat kron K, I]]``; :func:`theta_limit` checks that form exactly.
    """

    M0: fmpq_mat
    M1: fmpq_mat
    states: int


@dataclass(frozen=True)
class ThetaLimit:
    """One persistent part of ``x - xhat`` (the attack's frequencies ``where``) as theta -> 0+, decided exactly.

    ``order``: the amplitude is of exact order ``theta^order`` (None when it vanishes
    identically or is undecided). ``limit_loop_schur``: the response's other poles at
    theta = 0 lie strictly inside the unit circle (so, by continuity of the roots, for
    every theta in some (0, theta0) the response is bounded and this part is its steady
    amplitude); None when not decided. ``limit_amplitude``: for a nonzero finite limit,
    its 2-norm in floating point (for reading only). ``poles``: the cancelled
    denominators in ``QQ[theta, s]`` the part was read from, for
    :func:`bounded_for_every_theta`, with ``marginal_ok`` (a fixed simple pole on the
    circle keeps it bounded: not under arbitrary bounded inputs).
    """

    source: str
    where: str
    kind: LimitKind
    order: int | None
    limit_loop_schur: bool | None
    detail: str
    limit_amplitude: float | None = None
    poles: tuple[Any, ...] = field(default=(), compare=False, repr=False)
    marginal_ok: bool = True

    def to_dict(self) -> dict[str, Any]:
        """The fields the reports print (not the polynomials)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name not in ("poles", "marginal_ok")}


def _element(x: Any) -> Any:
    return _RING.ring.ground_new(x)


def _domain(X: fmpq_mat) -> DomainMatrix:
    return DomainMatrix([[_element(X[i, j]) for j in range(X.ncols())] for i in range(X.nrows())],
                        (X.nrows(), X.ncols()), _RING)


def _coefficients(f: Any) -> dict[int, fmpq_poly]:
    """``f(theta, s) = sum_i theta^i c_i(s)``: the ``c_i`` by ``i`` (the nonzero ones)."""
    rows: dict[int, dict[int, Any]] = {}
    for (i, j), c in f.terms():
        rows.setdefault(i, {})[j] = c
    return {i: fmpq_poly([row.get(j, 0) for j in range(max(row) + 1)]) for i, row in rows.items()}


def _order(entries: Sequence[Any], phi: fmpq_poly | None) -> int | None:
    """The least ``i`` at which some entry's ``c_i`` is nonzero at the roots of ``phi``.

    ``phi`` None: at a point that is no root of any nonzero rational polynomial (a
    transcendental ``e^{i omega}``), i.e. ``c_i`` nonzero as a polynomial. None when every
    coefficient vanishes there.
    """
    orders = [min((i for i, c in _coefficients(f).items() if (c if phi is None else c % phi) != 0), default=None)
              for f in entries]
    found = [o for o in orders if o is not None]
    return min(found) if found else None


def _denominator_order(den: Any) -> int:
    """:func:`_order` of a denominator as a polynomial: never None (a denominator is not zero)."""
    order = _order([den], None)
    assert order is not None, "a denominator is a nonzero polynomial"
    return order


def _divide(f: Any, phi: fmpq_poly) -> tuple[Any, int]:
    """``f = phi^k g`` with ``phi`` not dividing ``g`` (``phi`` a polynomial in ``s``): ``(g, k)``."""
    p = _in_s(phi)
    k = 0
    while True:
        q, r = f.div(p)
        if r != 0:
            return f, k
        f, k = q, k + 1


def _in_s(phi: fmpq_poly) -> Any:
    """``phi`` as an element of ``QQ[theta, s]``."""
    return sum((_element(c) * _S**j for j, c in enumerate(phi.coeffs())), _RING.zero)


def _limit_schur(f: Any) -> bool | None:
    """Every root in ``s`` of ``f(theta, s)`` inside the unit circle for every small theta > 0.

    True when ``f(0, s)`` keeps the degree of ``f`` in ``s`` and has every root strictly
    inside (the roots are continuous in theta); False when it has a root strictly outside;
    None otherwise.
    """
    c = _coefficients(f)
    c0 = c.get(0)
    degree = max(p.degree() for p in c.values())
    if c0 is None or c0.degree() < degree:
        return None
    where = locate(c0)
    return True if where <= {Location.INSIDE} else False if Location.OUTSIDE in where else None


def _response(loop: AffineLoop, C: fmpq_mat, b: DomainMatrix, scale: Any = None) -> tuple[list[Any], Any]:
    """``C e`` of ``(sI - M(theta)) z = b / scale``, cancelled: (numerators, denominator) over ``QQ[theta, s]``.

    The compensator states are eliminated exactly: ``(s - theta) d = theta M1_de e + b_d``
    gives ``[(s - theta)(sI - A_c) - theta M0_ed M1_de] e = (s - theta) b_e + M0_ed b_d``.
    """
    M0, M1, Nn = loop.M0, loop.M1, loop.states
    size = M0.nrows()
    e, d = range(Nn), range(Nn, size)
    form = (submatrix(M0, d, range(size)) == zeros(size - Nn, size) and submatrix(M1, e, range(size)) == zeros(Nn, size)
            and submatrix(M1, d, d) == eye(size - Nn))
    if not form:
        raise ValueError("the loop is not of the resilient form [[A_c, M_ed], [theta M_de, theta I]]")
    Mee, Med = submatrix(M0, e, e), submatrix(M0, e, d)
    I = DomainMatrix.eye(Nn, _RING)
    P = (I * _S - _domain(Mee)) * (_S - _T) - _domain(Med * submatrix(M1, d, e)) * _T
    be, bd = b.extract(list(e), list(range(b.shape[1]))), b.extract(list(d), list(range(b.shape[1])))
    num, den = P.solve_den(be * (_S - _T) + _domain(Med) * bd)
    Y = (_domain(C) * num).to_list_flat()
    den = den if scale is None else den * scale
    g = den
    for y in Y:
        g = g.gcd(y)
    return [y.exquo(g) for y in Y], den.exquo(g)


def _text(phi: fmpq_poly) -> str:
    """``z = r`` for a linear factor, else the roots of ``phi`` in ``s``."""
    c = phi.coeffs()
    return f"z = {-c[0] / c[1]}" if phi.degree() == 1 else f"the roots of {str(phi).replace('x', 's')}"


def _value(p: fmpq_poly | None, z: complex) -> complex:
    return 0j if p is None else complex(np.polyval([complex(c) for c in reversed(p.coeffs())], z))


def _amplitude(Y: Sequence[Any], a: int, denominator: fmpq_poly, z: complex) -> float | None:
    """``|(c_a(y)(z))_y| / |denominator(z)|`` in floats: a limit's size, for reading only (None if not finite)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        size = float(np.linalg.norm([_value(_coefficients(y).get(a), z) for y in Y]) / abs(_value(denominator, z)))
    return size if np.isfinite(size) else None


def _kind(order: int | None) -> LimitKind:
    return LimitKind.VANISHES if order is None or order > 0 else LimitKind.PERSISTS if order == 0 else LimitKind.GROWS


@dataclass(frozen=True, eq=False)
class Exosystem:
    """One table's generator on ``z``: ``z+ = M z + (E0 + theta E1) w``, ``w+ = W w``, ``w(start) = w0``, exactly."""

    E0: fmpq_mat
    E1: fmpq_mat
    W: fmpq_mat
    w0: fmpq_mat
    start: int


def exosystem_limit(loop: AffineLoop, C: fmpq_mat, tables: Sequence[Exosystem], source: str) -> list[ThetaLimit]:
    """The persistent parts of ``C (x - xhat)`` under the exosystem tables together, from rest, as theta -> 0+.

    Table ``j`` alone gives ``Y_j(theta, s) = C e`` of ``(sI - M) z = E_j(theta) (sI - W_j)^-1 w0_j``
    (the z-transform of ``w_j`` without its factor ``s``, nonzero on the circle), exact
    and cancelled; the tables together give ``sum_j s^(L - start_j) Y_j`` up to the
    factor ``s^L`` (``L`` the latest start; a shift leaves the poles and the order of the
    residues in theta as they are), cancelled again. For each irreducible factor ``phi``
    of the generators' denominators with a root not proved inside the unit circle: when
    ``phi`` divides the cancelled denominator once and its roots are on the circle, the
    steady part there is the residue ``Y_n(theta, lambda) / (phi'(lambda) D2(theta, lambda))``
    at each root ``lambda``, whose exact order in theta is that of the numerator's first
    theta-coefficient not divisible by ``phi`` minus the denominator's (the same for every
    root: divisibility by ``phi`` is exact). A factor dividing it more than once, or with a
    root outside, makes the response grow (for all but finitely many theta).
    """
    latest = max(x.start for x in tables)
    Y: list[Any] | None = None
    den, vden = _RING.one, _RING.one
    for x in tables:
        q = x.W.nrows()
        vnum, vd = (DomainMatrix.eye(q, _RING) * _S - _domain(x.W)).solve_den(_domain(x.w0))
        Yj, dj = _response(loop, C, (_domain(x.E0) + _domain(x.E1) * _T) * vnum, vd)
        shift = _S ** (latest - x.start)
        Y = [y * shift for y in Yj] if Y is None else [a * dj + b * den * shift for a, b in zip(Y, Yj)]
        den, vden = den * dj, vden * vd
    assert Y is not None, "tables is not empty (max above raises on none), so the loop set Y"
    g = den
    for y in Y:
        g = g.gcd(y)
    Y, den = [y.exquo(g) for y in Y], den.exquo(g)
    _, factors = _coefficients(vden)[0].factor()
    rest = den
    for phi, _ in factors:
        rest, _ = _divide(rest, phi)
    schur = _limit_schur(rest)
    out = []
    for phi, _ in factors:
        where = locate(phi)
        if where <= {Location.INSIDE}:
            continue
        D2, k = _divide(den, phi)
        text = _text(phi)
        if k == 0:
            out.append(ThetaLimit(source, text, LimitKind.VANISHES, None, schur, "cancelled: x - xhat does not see it",
                                  poles=(den,)))
        elif Location.UNDECIDED in where:
            out.append(ThetaLimit(source, text, LimitKind.UNDECIDED, None, schur, "where its roots lie is undecided",
                                  poles=(den,)))
        elif Location.OUTSIDE in where:
            out.append(ThetaLimit(source, text, LimitKind.GROWS, None, schur,
                                  "a root outside the unit circle is seen by x - xhat: it grows in k", poles=(den,)))
        elif k > 1:
            out.append(ThetaLimit(source, text, LimitKind.GROWS, None, schur,
                                  f"a pole of order {k} on the unit circle: x - xhat grows in k for all but finitely "
                                  "many theta", poles=(den,)))
        else:
            a, b = _order(Y, phi), _order([D2], phi)
            assert a is not None and b is not None, \
                "phi divides den once: not D2 = den / phi, nor every entry of Y (Y and den are coprime)"
            order, amp = a - b, None
            if order == 0:
                lead = _coefficients(D2)[b] * phi.derivative()
                sizes = [_amplitude(Y, a, lead, complex(z)) for z in np.roots([complex(c) for c in reversed(phi.coeffs())])]
                finite = [size for size in sizes if size is not None]
                amp = max(finite) if len(finite) == len(sizes) else None
            out.append(ThetaLimit(source, text, _kind(order), order, schur,
                                  f"the residue there is of exact order theta^{order} as theta -> 0+", amp, (den,)))
    return out


def sinusoid_limit(loop: AffineLoop, C: fmpq_mat, columns: Sequence[tuple[fmpq_mat, fmpq_mat, Fraction]],
                   frequency: Fraction, source: str) -> ThetaLimit:
    """The steady phasor of ``C (x - xhat)`` at ``z = e^{i frequency}`` as theta -> 0+, exactly.

    ``columns``: ``(E0, E1, phase)`` per phase, the input ``sin(frequency k + phase) E(theta)``.
    For a rational ``frequency != 0``, ``z`` is transcendental (Lindemann-Weierstrass), so a
    rational polynomial in ``s`` vanishes at ``z`` only when it is zero: the order in theta
    of ``Y(theta, z)`` is that of its first nonzero theta-coefficient minus the
    denominator's, decided exactly. Several phases: their sum's order is the least one
    when a single phase attains it (else undecided: they might cancel).
    """
    z = complex(np.exp(1j * float(frequency)))
    orders, schur, amps, dens = [], [], [], []
    for E0, E1, _ in columns:
        Y, den = _response(loop, C, _domain(E0) + _domain(E1) * _T)
        dens.append(den)
        a, b = _order(Y, None), _denominator_order(den)
        order = None if a is None else a - b
        orders.append(order)
        schur.append(_limit_schur(den))
        amps.append(_amplitude(Y, a, _coefficients(den)[b], z) if a is not None and order == 0 else None)
    found = [o for o in orders if o is not None]
    low = min(found, default=None)
    where = f"z = e^(+-{frequency} i)"
    loop_schur = True if all(x is True for x in schur) else False if False in schur else None
    if low is not None and orders.count(low) > 1:
        return ThetaLimit(source, where, LimitKind.UNDECIDED, None, loop_schur,
                          "tables of different phases reach the same order in theta: a cancellation is not excluded",
                          poles=tuple(dens))
    amp = amps[orders.index(low)] if low == 0 else None
    return ThetaLimit(source, where, _kind(low), low, loop_schur,
                      f"the steady phasor is of exact order theta^{low} as theta -> 0+" if low is not None
                      else "the steady phasor is identically 0", amp, tuple(dens))


def noise_limit(loop: AffineLoop, C: fmpq_mat, N0: fmpq_mat, N1: fmpq_mat, source: str) -> ThetaLimit:
    """The gain from arbitrary bounded inputs on the columns ``N0 + theta N1`` to ``C (x - xhat)``, as theta -> 0+.

    Its transfer function's order in theta at all but finitely many ``s`` (its first nonzero
    theta-coefficient as a polynomial, minus the denominator's): order <= 0 means the gain at
    those frequencies does not shrink (the worst case over bounded inputs of this size);
    order >= 1 with the limit loop Schur means the impulse response is O(theta) in l1.
    """
    Y, den = _response(loop, C, _domain(N0) + _domain(N1) * _T)
    a = _order(Y, None)
    order = None if a is None else a - _denominator_order(den)
    return ThetaLimit(source, "every frequency (arbitrary bounded inputs)", _kind(order), order, _limit_schur(den),
                      f"the transfer function is of exact order theta^{order} at all but finitely many frequencies"
                      if order is not None else "the transfer function is identically 0", poles=(den,), marginal_ok=False)


# --- bounded for every theta in a range ---------------------------------------------------------


@dataclass(frozen=True)
class ThetaRange:
    """Whether a response stays bounded for every theta in ``(0, sqrt(high_squared))``, decided exactly.

    ``bounded``: True when for every theta in the range, except possibly at the thetas in
    the isolating intervals ``touching`` (where a pole may meet the unit circle), every
    pole lies inside the circle or is a fixed simple pole on it (where that is bounded);
    False when on an open interval of the range some pole lies outside, ``witness`` a
    rational theta there; None when undecided (``detail`` says why). ``samples``: the
    rational thetas, one per interval between the critical points, at which the poles were
    located exactly.
    """

    high_squared: Fraction
    bounded: bool | None
    witness: Fraction | None
    touching: tuple[tuple[Fraction, Fraction], ...]
    samples: tuple[Fraction, ...]
    detail: str


def _at_theta(f: Any, theta: Fraction) -> fmpq_poly:
    """``f(theta, s)`` for a rational theta, as a polynomial in ``s``."""
    t = to_fmpq(theta)
    coeffs: dict[int, Any] = {}
    for (i, j), c in f.terms():
        coeffs[j] = coeffs.get(j, 0) + c * t**i
    return fmpq_poly([coeffs.get(j, 0) for j in range(max(coeffs) + 1)])


def _in_theta(f: Any) -> sp.Poly:
    """A polynomial of ``QQ[theta, s]`` free of ``s`` as a sympy Poly in :data:`THETA`."""
    return sp.Poly(f.as_expr(), THETA, domain=sp.QQ)


#: Width to which the critical thetas' isolating intervals are refined.
CRITICAL_WIDTH = Fraction(1, 10**9)


def _roots(p: sp.Poly) -> list[tuple[Fraction, Fraction]]:
    """Isolating intervals of the real roots of ``p`` (exact rationals), refined to :data:`CRITICAL_WIDTH`."""
    return [(Fraction(str(a)), Fraction(str(b))) for (a, b), _ in p.intervals(eps=sp.Rational(1, 10**9))]


def _rational_below_sqrt(x: Fraction) -> Fraction:
    """A rational ``r < sqrt(x)`` within ``10^-20`` of it."""
    scale = 10**20
    r = Fraction(math.isqrt(x.numerator * scale * scale // x.denominator), scale)
    return r - Fraction(1, scale) if r * r >= x else r


def _simple_between(low: Fraction, high: Fraction) -> Fraction:
    """A short decimal in ``(low, high)``, near the low end (the smallest thetas first)."""
    target = low + (high - low) / 8
    for digits in range(1, 30):
        x = Fraction(round(target * 10**digits), 10**digits)
        if low < x < high:
            return x
    return (low + high) / 2


def bounded_for_every_theta(poles: Sequence[tuple[Any, bool]], high_squared: Fraction) -> ThetaRange:
    """Decide, for every theta in ``(0, sqrt(high_squared))``, where the poles of responses lie.

    Parameters
    ----------
    poles : sequence of (polynomial, bool)
        Cancelled denominators in ``QQ[theta, s]`` (:attr:`ThetaLimit.poles`), each with
        whether a fixed simple pole on the unit circle keeps that response bounded (a
        generator's or the loop's marginal mode under a deterministic input: yes; under
        an arbitrary bounded input: no).
    high_squared : Fraction
        The square of the range's upper end.

    Notes
    -----
    Each denominator is factored over Q. A factor free of theta has fixed roots, located
    once; a factor free of ``s`` vanishes at finitely many theta (critical); for the
    others the roots in ``s`` move continuously with theta and can meet the circle only
    at the real roots of :func:`verify.parametric.critical_factors`' polynomials, isolated exactly. Between
    consecutive critical thetas where a root lies does not change, so one rational theta
    per interval (:attr:`ThetaRange.samples`) decides the interval exactly (rigorous
    balls on the exact polynomial in ``s`` there).
    """
    moving: list[Any] = []
    critical: list[tuple[Fraction, Fraction]] = []
    fixed_outside = ""
    for den, marginal_ok in poles:
        _, factors = den.factor_list()
        for g, e in factors:
            if g.degree(1) == 0:
                critical += _roots(_in_theta(g))
                continue
            if g.degree(0) == 0:
                where = locate(_at_theta(g, Fraction(0)))
                if Location.UNDECIDED in where:
                    return ThetaRange(high_squared, None, None, (), (), "where a fixed pole lies is undecided")
                if Location.OUTSIDE in where or (Location.ON in where and (e > 1 or not marginal_ok)):
                    fixed_outside = f"the fixed poles at the roots of {_text(_at_theta(g, Fraction(0)))}"
                continue
            polys = critical_factors(sp.Poly(g.as_expr(), THETA, S, domain=sp.QQ), THETA, S)
            if polys is None:
                return ThetaRange(high_squared, None, None, (), (), "a moving factor is self-reciprocal: its roots "
                                  "pair z with 1 / conj z for every theta")
            moving.append(g)
            for p, _ in polys:
                critical += _roots(p)
    inside = sorted((a, b) for a, b in critical if b > 0 and (a <= 0 or a * a < high_squared))
    merged: list[tuple[Fraction, Fraction]] = []
    for a, b in inside:
        if merged and a <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(b, merged[-1][1]))
        else:
            merged.append((a, b))
    edges = [Fraction(0)] + [x for ab in merged for x in ab]
    samples = []
    for low, high in zip(edges[::2], edges[1::2] + [None]):
        top = high if high is not None else _rational_below_sqrt(high_squared)
        if top > low:
            samples.append(_simple_between(max(low, Fraction(0)), top))
    if fixed_outside:
        return ThetaRange(high_squared, False, samples[0] if samples else None, tuple(merged), tuple(samples),
                          f"{fixed_outside} make the response grow for every theta")
    for theta in samples:
        for g in moving:
            p = _at_theta(g, theta)
            where = locate(p) if p.degree() == g.degree(1) else {Location.UNDECIDED}
            if Location.OUTSIDE in where:
                return ThetaRange(high_squared, False, theta, tuple(merged), tuple(samples),
                                  f"at theta = {theta} a pole lies outside the unit circle (and so on an open interval)")
            if where != {Location.INSIDE}:
                return ThetaRange(high_squared, None, None, tuple(merged), tuple(samples),
                                  f"where the poles lie at theta = {theta} is undecided")
    return ThetaRange(high_squared, True, None, tuple(merged), tuple(samples),
                      "every pole inside the unit circle (or fixed, simple and on it) for every theta in the range"
                      + (f" except possibly at the {len(merged)} critical theta(s) in the isolating intervals"
                         if merged else ""))
