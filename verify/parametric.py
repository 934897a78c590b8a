"""Polynomial families in one parameter: where their roots can meet the unit circle, and where roots lie.

Both the certified regions of ``c`` (:mod:`verify.interval_region`) and "bounded for every
theta in the range" (:func:`verify.theta.bounded_for_every_theta`)
decide a family ``g(p, s)`` in ``QQ[p, s]`` over an interval of the parameter ``p``: the
roots in ``s`` move continuously with ``p``, so where they lie relative to the unit circle
can change only at the real roots in ``p`` of

* the leading coefficient in ``s`` (a root escapes to infinity or comes back),
* ``g(p, 1)`` and ``g(p, -1)`` (a real root crosses the circle),
* the resultant in ``s`` of ``g`` and its reciprocal ``s^d g(p, 1/s)`` (it vanishes where
  roots ``z`` and ``1 / conj z`` meet, so wherever a root lies on the circle).

:func:`critical_factors` gives those polynomials, factored over Q; between consecutive
real roots of them one rational ``p`` decides a whole open interval, the roots of the
exact ``g(p0, s)`` being located by :func:`locate`.
"""

from __future__ import annotations

import sympy as sp
from flint import fmpq_poly

from .longrun import Location, polynomial_modes

#: Working precisions (bits) of :func:`locate`, tried in turn until no root is undecided.
LOCATE_PRECISIONS = (200, 800)


def critical_factors(g: sp.Poly, p: sp.Symbol, s: sp.Symbol) -> list[tuple[sp.Poly, str]] | None:
    """The monic irreducible polynomials in ``p`` whose real roots hold every ``p`` at which a root in ``s`` of
    ``g`` meets the unit circle or escapes to infinity.

    Parameters
    ----------
    g : sympy.Poly
        A polynomial in ``p`` and ``s`` over QQ, of degree >= 1 in ``s``.
    p, s : sympy.Symbol
        The parameter and the variable.

    Returns
    -------
    list of (sympy.Poly, str) or None
        Each factor (a Poly in ``p``) with why it is critical: ``"lead"``, ``"s = 1"``,
        ``"s = -1"`` or ``"circle"`` (the resultant with the reciprocal). None when that
        resultant vanishes identically: the roots pair ``z`` with ``1 / conj z`` for every
        ``p``, so the family is never inside the circle.
    """
    expr = g.as_expr()
    d = sp.Poly(expr, s).degree()
    in_s = sp.Poly(expr, s, p, domain=sp.QQ)
    reciprocal = sp.Poly(sp.expand(s**d * expr.subs(s, 1 / s)), s, p, domain=sp.QQ)
    parts = [(sp.Poly(sp.Poly(expr, s).coeffs()[0], p, domain=sp.QQ), "lead"),
             (sp.Poly(expr.subs(s, 1), p, domain=sp.QQ), "s = 1"),
             (sp.Poly(expr.subs(s, -1), p, domain=sp.QQ), "s = -1"),
             (sp.Poly(in_s.resultant(reciprocal).as_expr(), p, domain=sp.QQ), "circle")]
    out = []
    for poly, kind in parts:
        if poly.is_zero:
            if kind == "circle":
                return None
            continue
        for f, _ in poly.factor_list()[1]:
            if f.degree() > 0:
                out.append((f.monic(), kind))
    return out


def locate(poly: fmpq_poly) -> set[Location]:
    """Where the roots of an exact polynomial lie (rigorous balls, exact on the circle), at rising precision.

    Empty for a constant; :attr:`Location.UNDECIDED` in the set when the last precision of
    :data:`LOCATE_PRECISIONS` still leaves some root's modulus undecided.
    """
    if poly.degree() < 1:
        return set()
    where: set[Location] = {Location.UNDECIDED}
    for prec in LOCATE_PRECISIONS:
        where = {m.root.location for m in polynomial_modes(poly, prec)}
        if Location.UNDECIDED not in where:
            break
    return where
