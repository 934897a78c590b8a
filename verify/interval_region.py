"""Certified regions of the coupling gain ``c`` (and of ``theta``): where every mode of a loop is Schur.

The loops are block triangular over the eigenvalues ``lambda`` of ``Lhat`` (a Schur
triangularization of ``Lhat``), so a loop is Schur iff every per-mode block is:

* the standard loop (the ``consensus`` check, the nonzero eigenvalues):
  ``A - c lambda B K``;
* the resilient loop (the ``compensator`` check, every eigenvalue, and apart from it the
  disagreement modes, the nonzero ones):
  ``R(lambda) = [[A - c lambda B K, -B], [theta c lambda K, theta I]]``.

Both depend on ``c lambda`` only: ``F(t, s) = det(s I - block(t))`` is computed once in
``QQ[t, s]`` from ``A``, ``B``, ``K``, ``theta`` as written.

One parameter (:func:`c_region`, ``theta`` fixed). The eigenvalues come from the exact
characteristic polynomial of ``Lhat``, factored over Q. For a factor ``q(lambda)`` of
degree 1, ``G(c, s) = F(lambda c, s)``; for a higher degree, ``G(c, s) =
Res_lambda(q(lambda), F(c lambda, s))``, the product of ``F(c lambda_j, s)`` over the roots
of ``q`` (all of them eigenvalues of ``Lhat``), so the endpoints are exact algebraic
numbers either way. Each irreducible factor ``g`` of ``G`` in ``QQ[c, s]`` (monic in
``s``: its roots move continuously with ``c`` and never escape) can change where a root
lies only at the real roots of ``g(c, 1)``, ``g(c, -1)`` and the resultant in ``s`` of
``g`` and its reciprocal ``s^d g(c, 1/s)`` (zero where roots ``z`` and ``1 / conj z``
meet, so where one lies on the circle). Those roots are isolated exactly (sympy) and one
rational ``c`` per open interval between them decides the interval (the roots of the
exact ``g(c0, s)`` located rigorously, :mod:`verify.longrun`). At a critical point:
``g(c*, +-1) = 0`` is an eigenvalue on the circle (not Schur, exactly); beside an unstable
interval the spectral radius is ``>= 1`` by continuity (not Schur); between two stable
intervals, Schur-Cohn in balls at ``c*`` enclosed proves it Schur, else it is undecided.
A factor free of ``c`` has fixed roots, located once; a factor whose resultant with its
reciprocal vanishes identically pairs its roots ``z``, ``1 / z`` for every ``c`` and is
never Schur.

Past :data:`MAX_REGION_AGENTS` agents, or where a resultant would pass
:data:`MAX_RESULTANT_DEGREE`, the one-parameter region is decided in balls instead on
segments of ``c`` (the rigorous mode boxes of :func:`verify.spectrum.laplacian_modes`,
the test of the boxes below with theta fixed): its endpoints are then *enclosed* in
undecided segments, not exact, and :attr:`CRegion.endpoints` says so.

Two parameters (:func:`box_region`): a subdivision of the window into boxes, each decided
by ball arithmetic on the per-mode blocks with the box as balls of ``c`` and ``theta``
(``lambda`` as the balls of the exact factors' roots), every point of the box at once:

* Gershgorin discs of ``V^-1 R V`` (``V`` the float eigenvectors of the box centre, ``V^-1``
  enclosed): every disc inside the circle proves the box; an isolated disc outside it
  refutes every point;
* Schur-Cohn in balls on the characteristic polynomial, whose coefficients for a rational
  eigenvalue come from the exact polynomial in ``(c, theta)`` in the mean-value form;
* or no root on the unit circle anywhere in the box (the circle cut into arcs, each
  polynomial value's ball free of 0): then where the roots lie is the same at every point,
  and the exact decision at the box centre (the witness) decides the whole box.

A box none of these decides is cut in two (across the parameter whose width spreads the
coefficient balls most), the largest first, until the undecided area is at most
``tolerance`` of the window's.
"""

from __future__ import annotations

import functools
import heapq
import time
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
import sympy as sp
from flint import acb, acb_mat, arb, ctx, fmpq, fmpq_mat, fmpq_poly

from sim import Case, augmented_graph

from .enclosure import circle_box
from .exact import block, eye, fraction
from .kernel import complex_roots, schur_certificate, to_fmpq_mat
from .longrun import Location
from .modes import _ball, _schur_cohn
from .parametric import critical_factors, locate
from .spectrum import laplacian_modes
from .systems import DesignValues, design_values, loop_laplacian
from .verdict import Status

C, S, T, LAMBDA, THETA = sp.symbols("c s t lambda theta")

#: Width (relative to the window) to which a critical point's isolating interval is refined.
CRITICAL_WIDTH = Fraction(1, 10**12)
#: Most agents for the exact characteristic polynomial of ``Lhat`` that a region needs.
MAX_REGION_AGENTS = 40
#: Largest ``deg q * deg_s F`` of a resultant eliminating an irrational eigenvalue.
MAX_RESULTANT_DEGREE = 24
#: Default undecided share of a two-parameter window, and the most boxes decided.
DEFAULT_TOLERANCE = Fraction(1, 100)
MAX_BOXES = 40_000
#: Undecided share of the window, and the most segments, of a one-parameter region decided in balls.
BALL_TOLERANCE = Fraction(1, 10**4)
MAX_SEGMENTS = 4096
#: Working precision (bits) of a box's ball test.
BOX_PREC = 64
#: The unit circle's upper half starts in this many arcs when roots are kept off it, each halved at most this often.
ARC_START = 8
MAX_ARC_DEPTH = 7


class RegionError(ValueError):
    """A region asked of a design that cannot have it (no compensator for theta, an empty window)."""


# --- exact polynomials --------------------------------------------------------------------


def _rational(x: Any) -> sp.Rational:
    f = fraction(x) if not isinstance(x, Fraction) else x
    return sp.Rational(f.numerator, f.denominator)


def _sym(X: fmpq_mat) -> sp.Matrix:
    return sp.Matrix(X.nrows(), X.ncols(), lambda i, j: _rational(X[i, j]))


def block_charpoly(values: DesignValues, theta: Fraction | sp.Symbol | None) -> sp.Poly:
    """``F(t, s) = det(s I - block(t))`` in ``QQ[t, s]``: the standard block ``A - t B K`` (``theta`` None)
    or the resilient one ``[[A - t B K, -B], [theta t K, theta I]]``, from the exact values.

    Parameters
    ----------
    values : DesignValues
        The design's exact ``A``, ``B``, ``K``.
    theta : Fraction, the symbol THETA, or None
        The compensator's parameter (the symbol: ``F`` in ``QQ[t, s, theta]``), None for the standard loop.
    """
    A, B, K = _sym(values.A), _sym(values.B), _sym(values.K)
    top = A - T * B * K
    gens = (T, S)
    if theta is None:
        M = top
    else:
        th = theta if isinstance(theta, sp.Symbol) else _rational(theta)
        gens += (th,) if isinstance(th, sp.Symbol) else ()
        M = sp.BlockMatrix([[top, -B], [th * T * K, th * sp.eye(values.m)]]).as_explicit()
    return sp.Poly((S * sp.eye(M.rows) - M).det(method="berkowitz"), *gens, domain=sp.QQ)


@dataclass(frozen=True)
class ModeFactor:
    """An irreducible factor over Q of the characteristic polynomial of ``Lhat``.

    ``coefficients`` from degree 0 up; ``rational`` its root when of degree 1; ``zero`` when
    it is ``lambda`` itself (the consensus direction).
    """

    coefficients: tuple[Fraction, ...]
    rational: Fraction | None

    @property
    def zero(self) -> bool:
        """Whether the factor is ``lambda``."""
        return self.rational == 0

    @property
    def degree(self) -> int:
        """Its degree."""
        return len(self.coefficients) - 1

    def text(self) -> str:
        """The factor as an expression in lambda."""
        return str(sp.Poly(list(map(_rational, reversed(self.coefficients))), LAMBDA).as_expr())


def mode_factors(lhat: Any) -> tuple[ModeFactor, ...]:
    """The distinct irreducible factors over Q of ``det(lambda I - Lhat)``, exactly.

    Parameters
    ----------
    lhat : fmpq_mat or array_like
        The Laplacian (:func:`verify.systems.loop_laplacian`).
    """
    L = to_fmpq_mat(lhat, "lhat")
    _, factors = L.charpoly().factor()
    out = []
    for f, _ in factors:
        coeffs = tuple(fraction(c) for c in f.coeffs())
        coeffs = tuple(c / coeffs[-1] for c in coeffs)
        out.append(ModeFactor(coeffs, -coeffs[0] if len(coeffs) == 2 else None))
    return tuple(sorted(out, key=lambda f: (f.degree, f.coefficients)))


def mode_polynomial(F: sp.Poly, factor: ModeFactor) -> sp.Poly:
    """``G(c, s)`` in ``QQ[c, s]``: ``F(lambda c, s)`` for a rational eigenvalue, else
    ``Res_lambda(q(lambda), F(c lambda, s))`` (the modes of every root of ``q`` at once)."""
    expr = F.as_expr()
    if factor.rational is not None:
        return sp.Poly(expr.subs(T, _rational(factor.rational) * C), C, S, domain=sp.QQ)
    q = sp.Poly(list(map(_rational, reversed(factor.coefficients))), LAMBDA, domain=sp.QQ)
    moved = sp.Poly(expr.subs(T, C * LAMBDA), LAMBDA, C, S, domain=sp.QQ)
    return sp.Poly(sp.resultant(q.as_expr(), moved.as_expr(), LAMBDA), C, S, domain=sp.QQ)


def _in_s(g: sp.Poly, c: Fraction) -> fmpq_poly:
    """``g(c, s)`` for a rational ``c`` as a flint polynomial in ``s``."""
    return _fmpq_poly(sp.Poly(g.as_expr().subs(C, _rational(c)), S, domain=sp.QQ))


def _fmpq_poly(p: sp.Poly) -> fmpq_poly:
    """A univariate sympy polynomial over QQ as a flint polynomial."""
    return fmpq_poly([_fmpq(x) for x in reversed(p.all_coeffs())])


def _fmpq(x: Any) -> fmpq:
    x = sp.Rational(x)
    return fmpq(int(x.p), int(x.q))


def _status(where: set[Location]) -> Status:
    if Location.OUTSIDE in where or Location.ON in where:
        return Status.REFUTED
    return Status.PROVED if where <= {Location.INSIDE} else Status.INCONCLUSIVE


# --- algebraic numbers in c ------------------------------------------------------------------


@dataclass(frozen=True)
class Point:
    """A real algebraic number, isolated: the only root of ``polynomial`` in ``[low, high]``.

    ``low == high`` for a rational (then exact); ``polynomial`` is None for a window end.
    """

    low: Fraction
    high: Fraction
    polynomial: str | None = None

    @property
    def exact(self) -> Fraction | None:
        """The value when rational."""
        return self.low if self.low == self.high else None

    def __float__(self) -> float:
        return float((self.low + self.high) / 2)

    def to_dict(self) -> dict[str, Any]:
        """``value`` (a rational string, or the decimal midpoint), the isolating interval and the polynomial."""
        exact = self.exact
        return {"value": str(exact) if exact is not None else f"{float(self):.15g}",
                "exact": exact is not None, "isolating": [str(self.low), str(self.high)],
                "polynomial": self.polynomial}


def _simplest_between(low: Fraction, high: Fraction) -> Fraction:
    """A simple rational strictly between ``low < high`` (continued fractions: 0 or an integer when one lies
    between, else the shortest expansion)."""
    if low < 0 < high:
        return Fraction(0)
    if high <= 0:
        return -_simplest_between(-high, -low)
    whole = low.numerator // low.denominator
    if whole + 1 < high:
        return Fraction(whole + 1)
    if low == whole:
        return whole + Fraction(1, int(1 / (high - whole)) + 1)
    return whole + 1 / _simplest_between(1 / (high - whole), 1 / (low - whole))


@dataclass(frozen=True)
class _Critical:
    """A critical point, or (``cluster``) an interval holding several that refinement did not separate."""

    point: Point
    kinds: frozenset[str]
    cluster: bool = False


#: Most refinement steps spent separating two neighbouring critical points (roots of huge polynomials
#: closer than any practical width); past it they are kept together as one undecided cluster.
MAX_SEPARATION_STEPS = 60


def _fraction_of(x: sp.Rational) -> Fraction:
    return Fraction(int(x.p), int(x.q))


def _isolate(polys: dict[sp.Expr, tuple[sp.Poly, set[str]]], low: Fraction, high: Fraction) -> list[_Critical]:
    """The real roots in ``(low, high)`` of the distinct irreducible ``polys``: rational ones exactly, the others
    isolated (refined to :data:`CRITICAL_WIDTH` of the window, inside it, with a gap between neighbours)."""
    lo, hi = _rational(low), _rational(high)
    width = _rational((high - low) * CRITICAL_WIDTH)
    roots: list[list[Any]] = []  # [a, b, owner, kinds]
    for p, kinds in polys.values():
        if p.degree() == 1:
            r = -p.nth(0) / p.nth(1)
            if lo < r < hi:
                roots.append([r, r, p, kinds])
            continue
        for (a, b), _ in p.intervals(eps=width):
            while (a <= lo < b or a < hi <= b) and not (b <= lo or a >= hi):
                a, b = p.refine_root(a, b, eps=(b - a) / 4)
            if lo < a and b < hi:
                roots.append([a, b, p, kinds])
    roots.sort(key=lambda r: r[0])
    kept: list[list[Any]] = []  # [a, b, owner or None (a cluster), kinds]
    for right in roots:  # a gap between neighbours, for a sample between them
        left = kept[-1] if kept else None
        steps = 0
        while left is not None and left[1] >= right[0] and steps < MAX_SEPARATION_STEPS:
            for r in (left, right):
                if r[0] != r[1] and r[2] is not None:
                    r[0], r[1] = r[2].refine_root(r[0], r[1], eps=(r[1] - r[0]) / 4)
            steps += 1
        if left is not None and left[1] >= right[0]:
            kept[-1] = [min(left[0], right[0]), max(left[1], right[1]), None, left[3] | right[3]]
        else:
            kept.append(right)
    return [_Critical(Point(_fraction_of(a), _fraction_of(b), "several roots" if p is None else str(p.as_expr())),
                      frozenset(kinds), p is None) for a, b, p, kinds in kept]


# --- one parameter ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Piece:
    """An open interval between consecutive points of the region, or a point itself (``low is high``).

    ``status``: proved (every mode Schur at every ``c`` of it), refuted (not Schur at every
    ``c`` of it), inconclusive. ``sample``: the rational ``c`` that decided an interval.
    """

    low: Point
    high: Point
    status: Status
    detail: str
    sample: Fraction | None = None

    @property
    def is_point(self) -> bool:
        """Whether the piece is one point."""
        return self.low is self.high

    def to_dict(self) -> dict[str, Any]:
        """The JSON of the piece (``c`` with ``low``/``high``)."""
        return {"status": self.status.value, "c": {"low": self.low.to_dict(), "high": self.high.to_dict()},
                "point": self.is_point, "sample": None if self.sample is None else str(self.sample),
                "detail": self.detail}


@dataclass(frozen=True)
class CMargin:
    """A design's ``c`` against a one-parameter region (:meth:`CRegion.margin`).

    ``inside``: ``c`` lies in a proved run; then ``below`` and ``above`` are rational lower
    bounds on its distances to the run's ends, and ``at_window_edge`` says which end is only
    the window's edge (the region may go on past it).
    """

    c: Fraction
    inside: bool
    below: Fraction | None
    above: Fraction | None
    at_window_edge: tuple[bool, bool]

    def describe(self) -> str:
        """``the design's c = 1 lies in it, at least 1 from its lower end and 4.4641 from its upper end``."""
        if not self.inside or self.below is None or self.above is None:  # inside: both distances
            return f"the design's c = {self.c} is not in it"
        ends = []
        for name, d, edge in (("lower", self.below, self.at_window_edge[0]), ("upper", self.above, self.at_window_edge[1])):
            ends.append(f"{float(d):.6g} from {'the window' if edge else 'its'} {name} end")
        return f"the design's c = {self.c} lies in it, at least " + " and ".join(ends) + " (certified)"

    def to_json(self) -> dict[str, Any]:
        """The margin as JSON (distances as exact rationals, as strings)."""
        return {"c": str(self.c), "inside": self.inside,
                "below_at_least": None if self.below is None else str(self.below),
                "above_at_least": None if self.above is None else str(self.above),
                "at_window_edge": list(self.at_window_edge)}


@dataclass(frozen=True)
class CRegion:
    """The set of ``c`` in a closed window where every mode of a loop is Schur, decided exactly.

    ``pieces`` alternate points and open intervals from the window's low end to its high
    end. ``endpoints``: ``"exact"`` (isolated real algebraic numbers) or why not.
    """

    check: str
    modes: str
    window: tuple[Fraction, Fraction]
    theta: Fraction | None
    pieces: tuple[Piece, ...]
    endpoints: str
    detail: str

    def stable_runs(self) -> list[tuple[Point, bool, Point, bool]]:
        """Maximal runs of proved pieces: ``(low, low included, high, high included)``."""
        runs: list[list[Any]] = []
        previous = False
        for piece in self.pieces:
            proved = piece.status is Status.PROVED
            if proved and previous:
                runs[-1][2], runs[-1][3] = piece.high, piece.is_point
            elif proved:
                runs.append([piece.low, piece.is_point, piece.high, piece.is_point])
            previous = proved
        return [tuple(r) for r in runs]

    def margin(self, c: Fraction) -> CMargin:
        """How far ``c`` (a design's, exact) is from the boundary of the proved set, rigorously.

        Inside a proved run the distances to its ends are bounded below by the ends'
        isolating intervals (``c - low.high``, ``high.low - c``); a run that includes the
        window's end point may go on past it (``at_window_edge``): that end is no boundary.
        """
        for lo, lo_in, hi, hi_in in self.stable_runs():
            above_low = c > lo.high or (lo_in and c >= lo.high)
            below_high = c < hi.low or (hi_in and c <= hi.low)
            if above_low and below_high:
                return CMargin(c, True, c - lo.high, hi.low - c,  # an end the run includes at the window's edge
                               (lo_in and lo.exact == self.window[0], hi_in and hi.exact == self.window[1]))
        return CMargin(c, False, None, None, (False, False))

    def describe(self) -> str:
        """The proved set in words, e.g. ``c in (0.5, 1.25]``."""
        runs = self.stable_runs()
        if not runs:
            return "no c in the window"
        return " or ".join(f"c in {'[' if a else '('}{_num(lo)}, {_num(hi)}{']' if b else ')'}" for lo, a, hi, b in runs)

    def to_json(self) -> dict[str, Any]:
        """The JSON of the region."""
        return {"check": self.check, "parameters": ["c"], "modes": self.modes,
                "window": {"c": [str(self.window[0]), str(self.window[1])]},
                "theta": None if self.theta is None else str(self.theta), "endpoints": self.endpoints,
                "stable": self.describe(), "detail": self.detail,
                "intervals": [p.to_dict() for p in self.pieces]}


def _num(p: Point) -> str:
    """A short rational as written, anything else as a 12-digit decimal (the JSON keeps the exact value)."""
    return str(p.exact) if p.exact is not None and len(str(p.exact)) <= 20 else f"{float(p):.12g}"


@dataclass(frozen=True)
class _Factor:
    g: sp.Poly
    fixed: set[Location] | None


def _at_ball(g: sp.Poly, point: Point, prec: int = 256) -> bool:
    """Schur-Cohn in balls: every root of ``g(c, s)`` inside the circle for every ``c`` in the point's interval."""
    with ctx.workprec(prec):
        c = _ball(point.low, point.high)
        coeffs = []
        for expr in sp.Poly(g.as_expr(), S).all_coeffs():
            value = arb(0)
            for x in sp.Poly(expr, C, domain=sp.QQ).all_coeffs():
                value = value * c + arb(_fmpq(x))
            coeffs.append(value)
        monic = [x / coeffs[0] for x in coeffs[1:]]
        d = len(monic)
        companion = acb_mat(d, d)
        for i in range(1, d):
            companion[i, i - 1] = acb(1)
        for i in range(d):
            companion[i, d - 1] = -acb(monic[d - 1 - i])
        return _schur_cohn(companion, Fraction(1))


def _combine(a: Status, b: Status) -> Status:
    if Status.REFUTED in (a, b):
        return Status.REFUTED
    return Status.PROVED if a is b is Status.PROVED else Status.INCONCLUSIVE


def c_region(case: Case, low: Fraction, high: Fraction, resilient: bool, zero_mode: bool = True) -> CRegion:
    """Decide, for every ``c`` in ``[low, high]``, whether every mode of the case's loop is Schur (theta as written).

    Parameters
    ----------
    case : sim.Case
        The design (with a leader, on the pinned Laplacian).
    low, high : Fraction
        The window, ``low < high``.
    resilient : bool
        The resilient loop's blocks (needs a ``[compensator]``) instead of the standard loop's.
    zero_mode : bool
        With ``resilient``: include the eigenvalue 0 of a leaderless ``Lhat`` (the whole
        loop, as the ``compensator`` check) or not (the disagreement modes only). The
        standard loop never includes it (Theorem 1's nonzero eigenvalues).

    Returns
    -------
    CRegion
    """
    if not low < high:
        raise RegionError(f"the window of c is [{low}, {high}]; expected low < high")
    design = case.design
    if resilient and design.compensator is None:
        raise RegionError("the resilient loop's region needs a [compensator]; found none")
    values = design_values(design)
    theta = values.theta if resilient else None
    check = ("compensator" if zero_mode else "compensator-disagreement") if resilient else "consensus"
    include_zero = resilient and zero_mode
    modes = ("every eigenvalue of Lhat (the whole resilient loop)" if include_zero else
             "the nonzero eigenvalues of Lhat" + (" (the disagreement modes)" if resilient else ""))
    window = (low, high)
    ends = Point(low, low), Point(high, high)
    if case.graph.n > MAX_REGION_AGENTS:
        return _ball_c_region(case, low, high, resilient, include_zero, (check, modes),
                              f"{case.graph.n} agents: the exact characteristic polynomial of Lhat is limited to "
                              f"{MAX_REGION_AGENTS}, MAX_REGION_AGENTS")
    F = block_charpoly(values, theta)
    factors: list[_Factor] = []
    notes = []
    for mf in mode_factors(loop_laplacian(case)):
        if mf.zero and not include_zero:
            continue
        if mf.rational is None and mf.degree * F.degree(S) > MAX_RESULTANT_DEGREE:
            notes.append(f"the eigenvalues of {mf.text()} need a resultant of degree {mf.degree * F.degree(S)} in s "
                         f"(limit MAX_RESULTANT_DEGREE = {MAX_RESULTANT_DEGREE})")
            continue
        for g, _ in mode_polynomial(F, mf).factor_list()[1]:
            if g.degree(S) == 0:
                continue
            fixed = locate(_fmpq_poly(sp.Poly(g.as_expr(), S, domain=sp.QQ))) if g.degree(C) == 0 else None
            factors.append(_Factor(g, fixed))
    if notes:
        return _ball_c_region(case, low, high, resilient, include_zero, (check, modes), "; ".join(notes))
    fixed_roots = [f.fixed for f in factors if f.fixed is not None]
    fixed_status = _status(set().union(*fixed_roots)) if fixed_roots else Status.PROVED
    if fixed_status is Status.REFUTED or len(fixed_roots) == len(factors):
        detail = ("every root is free of c" if fixed_status is not Status.REFUTED else
                  "a fixed root (free of c) lies on or outside the unit circle: not Schur for any c"
                  + (" (the eigenvalue 0 of Lhat keeps A's eigenvalues in the loop)" if include_zero else ""))
        return CRegion(check, modes, window, theta, (Piece(ends[0], ends[1], fixed_status, detail),), "exact", detail)
    polys: dict[sp.Expr, tuple[sp.Poly, set[str]]] = {}
    moving = []
    for f in factors:
        if f.fixed is not None:
            continue
        crit = critical_factors(f.g, C, S)
        if crit is None:
            detail = f"the factor {f.g.as_expr()} pairs its roots z, 1/z for every c: not Schur for any c"
            return CRegion(check, modes, window, theta, (Piece(ends[0], ends[1], Status.REFUTED, detail),), "exact", detail)
        moving.append(f.g)
        for p, kind in crit:
            polys.setdefault(p.as_expr(), (p, set()))[1].add(kind)
    critical = _isolate(polys, low, high)

    def decide(c: Fraction) -> Status:
        where: set[Location] = set()
        for g in moving:
            where |= locate(_in_s(g, c))
        return _combine(_status(where), fixed_status)

    points = [ends[0]] + [x.point for x in critical] + [ends[1]]
    intervals = []
    for a, b in zip(points, points[1:]):
        c0 = _simplest_between(a.high, b.low)
        st = decide(c0)
        intervals.append(Piece(a, b, st, f"decided at c = {c0}", c0))
    pieces: list[Piece] = [Piece(ends[0], ends[0], decide(low), "the window's end, decided exactly")]
    for k, x in enumerate(critical):
        left, right = intervals[k], intervals[k + 1]
        pieces.append(left)
        p = x.point
        if x.cluster:
            st, why = ((Status.PROVED, "Schur-Cohn in balls on the whole cluster") if fixed_status is Status.PROVED
                       and all(_at_ball(g, p) for g in moving) else
                       (Status.INCONCLUSIVE, "several critical points closer than refinement separates"))
        elif p.exact is not None:
            st, why = decide(p.exact), "a rational critical point, decided exactly"
        elif x.kinds & {"s = 1", "s = -1"}:
            st, why = Status.REFUTED, "an eigenvalue +1 or -1 exactly here"
        elif "lead" not in x.kinds and Status.REFUTED in (left.status, right.status):
            st, why = Status.REFUTED, "beside an unstable interval: spectral radius >= 1 here by continuity"
        elif all(_at_ball(g, p) for g in moving) and fixed_status is Status.PROVED:
            st, why = Status.PROVED, "Schur-Cohn in balls on the isolating interval"
        else:
            st, why = Status.INCONCLUSIVE, "a root may touch the circle here (not decided in balls)"
        pieces.append(Piece(p, p, st, f"critical point ({', '.join(sorted(x.kinds))}): {why}"))
    pieces.append(intervals[-1])
    pieces.append(Piece(ends[1], ends[1], decide(high), "the window's end, decided exactly"))
    region = CRegion(check, modes, window, theta, tuple(pieces), "exact",
                     f"{len(critical)} critical point(s) in the window from {len(moving)} moving factor(s) of "
                     f"degree <= {max((g.degree(S) for g in moving), default=0)} in s")
    return region


# --- two parameters -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Box:
    """``[c_low, c_high] x [theta_low, theta_high]`` and what was proved on it.

    ``status``: proved (Schur at every point), refuted (not Schur at every point; the
    centre is a witness), inconclusive (undecided).
    """

    c_low: Fraction
    c_high: Fraction
    theta_low: Fraction
    theta_high: Fraction
    status: Status

    @property
    def area(self) -> Fraction:
        """Its area."""
        return (self.c_high - self.c_low) * (self.theta_high - self.theta_low)

    def to_dict(self) -> dict[str, Any]:
        """The JSON of the box (``c`` and ``theta`` with ``low``/``high``)."""
        return {"status": self.status.value, "c": {"low": str(self.c_low), "high": str(self.c_high)},
                "theta": {"low": str(self.theta_low), "high": str(self.theta_high)}}


@dataclass(frozen=True)
class BoxRegion:
    """A subdivision of a ``(c, theta)`` window into decided and undecided boxes.

    ``undecided_fraction`` etc. are shares of the window's area; ``tolerance`` the asked
    undecided share; ``reached`` whether it was reached within :data:`MAX_BOXES`.
    """

    check: str
    modes: str
    c_window: tuple[Fraction, Fraction]
    theta_window: tuple[Fraction, Fraction]
    boxes: tuple[Box, ...]
    tolerance: Fraction
    reached: bool
    detail: str
    decided_boxes: int = 0

    def share(self, status: Status) -> float:
        """The share of the window's area of the boxes of one status."""
        total = (self.c_window[1] - self.c_window[0]) * (self.theta_window[1] - self.theta_window[0])
        return float(sum((b.area for b in self.boxes if b.status is status), Fraction(0)) / total)

    def to_json(self) -> dict[str, Any]:
        """The JSON of the region."""
        return {"check": self.check, "parameters": ["c", "theta"], "modes": self.modes,
                "window": {"c": [str(x) for x in self.c_window], "theta": [str(x) for x in self.theta_window]},
                "tolerance": str(self.tolerance), "reached": self.reached, "detail": self.detail,
                "boxes_decided": self.decided_boxes,
                "shares": {s.value: self.share(s) for s in (Status.PROVED, Status.REFUTED, Status.INCONCLUSIVE)},
                "boxes": [b.to_dict() for b in self.boxes]}


def _eigenvalue_balls(factors: Sequence[ModeFactor]) -> list[tuple[acb, Fraction | None]]:
    """Balls of every root of the factors, one of each conjugate pair, with the exact value of a rational one."""
    out: list[tuple[acb, Fraction | None]] = []
    for mf in factors:
        if mf.rational is not None:
            out.append((acb(_fmpq(_rational(mf.rational))), mf.rational))
            continue
        p = fmpq_poly([fmpq(x.numerator, x.denominator) for x in mf.coefficients])
        with ctx.workprec(BOX_PREC * 2):
            out += [(z, None) for z, _ in complex_roots(p) if float(z.imag.mid()) >= 0]
    return out


def _box_matrix(values: DesignValues, lam: acb, c: arb, theta: arb | None) -> acb_mat:
    """The mode block in balls: ``A - c lambda B K`` (``theta`` None) or the resilient ``R(lambda)``."""
    n, m = values.n, values.m
    A, BK, B, K = acb_mat(values.A), acb_mat(values.BK), acb_mat(values.B), acb_mat(values.K)
    top = A - (c * lam) * BK
    if theta is None:
        return top
    low = (theta * c * lam) * K
    M = acb_mat(n + m, n + m)
    for i in range(n):
        for j in range(n):
            M[i, j] = top[i, j]
        for j in range(m):
            M[i, n + j] = -B[i, j]
    for i in range(m):
        for j in range(n):
            M[n + i, j] = low[i, j]
        M[n + i, n + i] = theta
    return M


@functools.lru_cache(maxsize=8192)
def _arc_ball(k: int, depth: int) -> acb:
    """A ball holding the unit circle's arc ``exp(i pi q)``, ``k <= q (ARC_START 2^depth) <= k + 1``."""
    parts = ARC_START * 2**depth
    box = circle_box(Fraction(0), Fraction(1), Fraction(k, parts), Fraction(k + 1, parts), BOX_PREC)
    with ctx.workprec(BOX_PREC):
        return acb(_ball(box.re_lo, box.re_hi), _ball(box.im_lo, box.im_hi))


def _off_circle(coeffs: Sequence[acb], half: bool) -> bool:
    """Proved: the polynomial (ball coefficients from degree 0 up) has no root on the unit circle, for every
    polynomial in the balls; the circle is cut into arcs where a value's ball holds 0 (``half``: the upper half
    suffices, real coefficients)."""
    stack = [(k, 0) for k in range(ARC_START * (1 if half else 2))]
    zero = acb(0)
    with ctx.workprec(BOX_PREC):
        while stack:
            k, depth = stack.pop()
            z = _arc_ball(k, depth)
            value = zero
            for x in reversed(coeffs):
                value = value * z + x
            if value.contains(zero):
                if depth >= MAX_ARC_DEPTH:
                    return False
                stack += [(2 * k, depth + 1), (2 * k + 1, depth + 1)]
    return True


def _point_status(values: DesignValues, lam: acb, exact_lam: Fraction | None, c: Fraction, theta: Fraction | None) -> Status:
    """The block at one rational ``c`` (and ``theta``): exactly for a rational eigenvalue, else in balls."""
    if exact_lam is not None:
        t = exact_lam * c
        R = (values.A - fmpq(t.numerator, t.denominator) * values.BK if theta is None
             else resilient_block(values, t, theta))
        with ctx.workprec(BOX_PREC):
            if _schur_cohn(acb_mat(R), Fraction(1)):
                return Status.PROVED
        cert = schur_certificate(R, margin=0.0, name="R")
        return Status.PROVED if cert.certified else Status.REFUTED if cert.refuted else Status.INCONCLUSIVE
    with ctx.workprec(BOX_PREC * 4):
        M = _box_matrix(values, lam, arb(_fmpq(_rational(c))), None if theta is None else arb(_fmpq(_rational(theta))))
        if _schur_cohn(M, Fraction(1)):
            return Status.PROVED
        try:
            eig = M.eig()
        except ValueError:
            return Status.INCONCLUSIVE
        return Status.REFUTED if any(abs(e) > 1 for e in eig) else Status.INCONCLUSIVE


def resilient_block(values: DesignValues, t: Fraction, theta: Fraction) -> fmpq_mat:
    """``R = [[A - t B K, -B], [theta t K, theta I]]`` exactly, for rational ``t = c lambda`` and ``theta``."""
    tq, thq = fmpq(t.numerator, t.denominator), fmpq(theta.numerator, theta.denominator)
    return block([[values.A - tq * values.BK, -values.B], [thq * tq * values.K, thq * eye(values.m)]])


Terms = tuple[tuple[int, int, fmpq], ...]


@dataclass(frozen=True)
class ModePolynomial:
    """``det(s I - block(c lambda, theta))`` of one rational eigenvalue ``lambda``: the coefficient of ``s^k``
    (``k`` from 0 up) as terms ``(i, j, q)`` of ``q c^i theta^j``, with its two partial derivatives, for
    boxes' coefficient balls in the mean-value form (far tighter than the charpoly of a ball matrix)."""

    value: tuple[Terms, ...]
    d_c: tuple[Terms, ...]
    d_theta: tuple[Terms, ...]

    def balls(self, c: tuple[Fraction, Fraction], theta: tuple[Fraction, Fraction]) -> BallPolynomial:
        """Coefficient balls holding every coefficient over the box: the value at its centre plus the
        gradient over the box times the half-widths."""
        (c_lo, c_hi), (t_lo, t_hi) = c, theta
        cm, tm = _fmpq(_rational((c_lo + c_hi) / 2)), _fmpq(_rational((t_lo + t_hi) / 2))
        cb, tb = _ball(c_lo, c_hi), _ball(t_lo, t_hi)
        rc, rt = arb(0, _fmpq(_rational((c_hi - c_lo) / 2))), arb(0, _fmpq(_rational((t_hi - t_lo) / 2)))
        out = []
        for value, dc, dt in zip(self.value, self.d_c, self.d_theta):
            centre = sum((q * cm**i * tm**j for i, j, q in value), fmpq(0))
            out.append(acb(arb(centre) + _terms_ball(dc, cb, tb) * rc + _terms_ball(dt, cb, tb) * rt))
        return BallPolynomial(tuple(out))


    def spread(self, c: tuple[Fraction, Fraction], theta: tuple[Fraction, Fraction]) -> tuple[float, float]:
        """How much of the coefficients' radii over the box comes from its width in ``c`` and in ``theta``
        (floats, to choose where to cut the box; nothing is decided by them)."""
        (c_lo, c_hi), (t_lo, t_hi) = c, theta
        cb, tb = _ball(c_lo, c_hi), _ball(t_lo, t_hi)
        along_c = sum(float(abs(_terms_ball(dc, cb, tb)).upper()) for dc in self.d_c) * float(c_hi - c_lo)
        along_t = sum(float(abs(_terms_ball(dt, cb, tb)).upper()) for dt in self.d_theta) * float(t_hi - t_lo)
        return along_c, along_t


def _terms_ball(terms: Terms, c: arb, theta: arb) -> arb:
    return sum((arb(q) * c**i * theta**j for i, j, q in terms), arb(0))


@dataclass(frozen=True)
class BallPolynomial:
    """Ball coefficients (degree 0 up) standing for a matrix whose characteristic polynomial they enclose, as
    :func:`verify.modes._schur_cohn` takes it."""

    coefficients: tuple[acb, ...]

    def charpoly(self) -> BallPolynomial:
        """Itself (the polynomial the Schur-Cohn test reads)."""
        return self

    def coeffs(self) -> list[acb]:
        """The coefficients, degree 0 up."""
        return list(self.coefficients)


def mode_polynomial_in_box(values: DesignValues, lam: Fraction, resilient: bool) -> ModePolynomial:
    """:class:`ModePolynomial` of a rational eigenvalue (``theta`` free for the resilient block)."""
    F = block_charpoly(values, THETA if resilient else None)
    P = sp.Poly(F.as_expr().subs(T, _rational(lam) * C), S, C, THETA, domain=sp.QQ)
    value: list[list[tuple[int, int, fmpq]]] = [[] for _ in range(P.degree(S) + 1)]
    d_c: list[list[tuple[int, int, fmpq]]] = [[] for _ in value]
    d_theta: list[list[tuple[int, int, fmpq]]] = [[] for _ in value]
    for (k, i, j), q in P.terms():
        q = _fmpq(q)
        value[k].append((i, j, q))
        if i:
            d_c[k].append((i - 1, j, i * q))
        if j:
            d_theta[k].append((i, j - 1, j * q))
    return ModePolynomial(*(tuple(tuple(x) for x in part) for part in (value, d_c, d_theta)))


BoxMode = tuple[acb, Fraction | None, ModePolynomial | None]


def _with_polynomials(values: DesignValues, lams: Sequence[tuple[acb, Fraction | None]], resilient: bool) -> list[BoxMode]:
    return [(lam, exact, None if exact is None else mode_polynomial_in_box(values, exact, resilient))
            for lam, exact in lams]


def _gershgorin(M: acb_mat) -> Status:
    """Gershgorin discs of ``V^-1 M V`` for a ball matrix ``M``, ``V`` the float eigenvectors of its centre
    (floats propose; the balls of ``V^-1``, the exact inverse enclosed, decide): PROVED when every disc lies
    inside the unit circle (every matrix in ``M`` is Schur), REFUTED when a disc disjoint from the others lies
    outside it (it holds an eigenvalue of every matrix in ``M``), else INCONCLUSIVE."""
    d = M.nrows()
    centre = np.array([[complex(M[i, j].mid()) for j in range(d)] for i in range(d)])
    try:
        _, vectors = np.linalg.eig(centre)
        V = acb_mat([[acb(float(x.real), float(x.imag)) for x in row] for row in vectors])
        G = V.inv() * M * V
    except (np.linalg.LinAlgError, ZeroDivisionError, ValueError):
        return Status.INCONCLUSIVE
    middle = [G[i, i] for i in range(d)]
    radii = [sum((abs(G[i, j]) for j in range(d) if j != i), arb(0)) for i in range(d)]
    if all(abs(z) + r < 1 for z, r in zip(middle, radii)):
        return Status.PROVED
    for i in range(d):
        alone = all(abs(middle[i] - middle[j]) > radii[i] + radii[j] for j in range(d) if j != i)
        if alone and abs(middle[i]) - radii[i] > 1:
            return Status.REFUTED
    return Status.INCONCLUSIVE


def _decide_box(values: DesignValues, lams: Sequence[BoxMode], c_lo: Fraction, c_hi: Fraction,
                theta: tuple[Fraction, Fraction] | None) -> Status:
    """Every mode Schur on the box (Schur-Cohn in balls; or no root on the circle anywhere in the box and Schur
    at its centre), not Schur anywhere in it (no root on the circle and unstable at the centre), or undecided.
    ``theta`` None: the standard block; ``(t, t)``: theta fixed. A rational eigenvalue's coefficients come
    from its :class:`ModePolynomial`, the others' from the charpoly of the ball matrix."""
    proved = True
    for lam, exact, poly in lams:
        with ctx.workprec(BOX_PREC):
            discs = _gershgorin(_box_matrix(values, lam, _ball(c_lo, c_hi), None if theta is None else _ball(*theta)))
        if discs is Status.REFUTED:
            return Status.REFUTED
        if discs is Status.PROVED:
            continue
        with ctx.workprec(BOX_PREC):
            if poly is not None:
                M: Any = poly.balls((c_lo, c_hi), theta or (Fraction(0), Fraction(0)))
            else:
                M = _box_matrix(values, lam, _ball(c_lo, c_hi), None if theta is None else _ball(*theta))
            if _schur_cohn(M, Fraction(1)):
                continue
            off = _off_circle(M.charpoly().coeffs(), lam.imag == 0)
        if not off:
            proved = False
            continue
        centre = _point_status(values, lam, exact, (c_lo + c_hi) / 2, None if theta is None else (theta[0] + theta[1]) / 2)
        if centre is Status.REFUTED:
            return Status.REFUTED
        proved = proved and centre is Status.PROVED
    return Status.PROVED if proved else Status.INCONCLUSIVE


def _ball_modes(case: Case, include_zero: bool) -> tuple[list[tuple[acb, Fraction | None]], str]:
    """Balls of the rigorous mode boxes of :func:`verify.spectrum.laplacian_modes` (with a leader, the augmented
    graph's, whose nonzero eigenvalues are the pinned Laplacian's), with the exact zero when asked."""
    graph = augmented_graph(case.graph, case.leader) if case.leader is not None else case.graph
    spectrum = laplacian_modes(graph)
    if not spectrum.zero_simple:
        return [], "0 is not proved a simple eigenvalue of Lhat"
    with ctx.workprec(BOX_PREC):
        lams = [(acb(_ball(m.re_lo, m.re_hi), _ball(m.im_lo, m.im_hi)), m.exact) for m in spectrum.modes]
    zero = [(acb(0), Fraction(0))] if include_zero and case.leader is None else []
    return lams + zero, spectrum.method


def _ball_c_region(case: Case, low: Fraction, high: Fraction, resilient: bool, include_zero: bool,
                   labels: tuple[str, str], reason: str) -> CRegion:
    """The one-parameter region by ball arithmetic on segments of ``c`` (the exact route was out of reach:
    ``reason``): segments halved, the longest undecided first, until the undecided length is at most
    :data:`BALL_TOLERANCE` of the window or :data:`MAX_SEGMENTS` were decided."""
    values = design_values(case.design)
    theta = None
    if resilient:
        assert values.theta is not None, "a resilient loop's design has its theta"
        theta = (values.theta, values.theta)
    check, modes = labels
    balls, method = _ball_modes(case, include_zero)
    lams = _with_polynomials(values, balls, resilient)
    if not lams:
        piece = Piece(Point(low, low), Point(high, high), Status.INCONCLUSIVE, method)
        return CRegion(check, modes, (low, high), values.theta if resilient else None, (piece,), "none", method)
    decided: list[Piece] = []
    heap: list[tuple[Fraction, Fraction, Fraction]] = []
    undecided = Fraction(0)
    count = 0

    def place(a: Fraction, b: Fraction) -> None:
        nonlocal undecided, count
        count += 1
        st = _decide_box(values, lams, a, b, theta)
        if st is Status.INCONCLUSIVE:
            heapq.heappush(heap, (a - b, a, b))
            undecided += b - a
        else:
            decided.append(Piece(Point(a, a), Point(b, b), st, "ball arithmetic on the closed segment"))

    place(low, high)
    while heap and undecided > BALL_TOLERANCE * (high - low) and count + 2 <= MAX_SEGMENTS:
        _, a, b = heapq.heappop(heap)
        undecided -= b - a
        place(a, (a + b) / 2)
        place((a + b) / 2, b)
    pieces = decided + [Piece(Point(a, a), Point(b, b), Status.INCONCLUSIVE, "undecided in balls") for _, a, b in heap]
    pieces.sort(key=lambda p: p.low.low)
    endpoints = "enclosed: each boundary lies in an undecided segment"
    return CRegion(check, modes, (low, high), values.theta if resilient else None, tuple(pieces), endpoints,
                   f"not exact ({reason}): {count} segments decided by ball arithmetic on the mode enclosures "
                   f"({method}); undecided length {float(undecided / (high - low)):.3g} of the window")


def _halves(b: Box, lams: Sequence[BoxMode], c_window: tuple[Fraction, Fraction],
            theta_window: tuple[Fraction, Fraction]) -> list[tuple[Fraction, Fraction, Fraction, Fraction]]:
    """Cut a box in two across the parameter whose width spreads the coefficient balls most
    (:meth:`ModePolynomial.spread`; without polynomials, the wider side relative to the window)."""
    c, theta = (b.c_low, b.c_high), (b.theta_low, b.theta_high)
    spreads = [poly.spread(c, theta) for _, _, poly in lams if poly is not None]
    if spreads:
        along_c, along_t = max(x for x, _ in spreads), max(y for _, y in spreads)
    else:
        along_c = float((b.c_high - b.c_low) / (c_window[1] - c_window[0]))
        along_t = float((b.theta_high - b.theta_low) / (theta_window[1] - theta_window[0]))
    if along_c >= along_t:
        mid = (b.c_low + b.c_high) / 2
        return [(b.c_low, mid, *theta), (mid, b.c_high, *theta)]
    mid = (b.theta_low + b.theta_high) / 2
    return [(*c, b.theta_low, mid), (*c, mid, b.theta_high)]


def box_region(case: Case, c_window: tuple[Fraction, Fraction], theta_window: tuple[Fraction, Fraction],
               tolerance: Fraction = DEFAULT_TOLERANCE, zero_mode: bool = True, max_boxes: int = MAX_BOXES) -> BoxRegion:
    """Subdivide a ``(c, theta)`` window of the resilient loop into proved, refuted and undecided boxes.

    Parameters
    ----------
    case : sim.Case
        A design with a ``[compensator]`` (its theta is replaced by the window's).
    c_window, theta_window : (Fraction, Fraction)
        The window, each ``low < high``.
    tolerance : Fraction
        Stop when the undecided boxes cover at most this share of the window (default 1 %).
    zero_mode : bool
        Include the eigenvalue 0 of a leaderless ``Lhat`` (the ``compensator`` check) or
        only the disagreement modes.
    max_boxes : int
        Most boxes decided before stopping short of the tolerance.
    """
    (c_lo, c_hi), (t_lo, t_hi) = c_window, theta_window
    if not (c_lo < c_hi and t_lo < t_hi):
        raise RegionError(f"the window is c in [{c_lo}, {c_hi}], theta in [{t_lo}, {t_hi}]; expected low < high in each")
    if case.design.compensator is None:
        raise RegionError("a (c, theta) region needs a [compensator]; found none")
    if not 0 < tolerance < 1:
        raise RegionError(f"the tolerance is {tolerance}; expected a share in (0, 1)")
    values = design_values(case.design)
    check = "compensator" if zero_mode else "compensator-disagreement"
    modes = "every eigenvalue of Lhat (the whole resilient loop)" if zero_mode else "the nonzero eigenvalues of Lhat (the disagreement modes)"
    if case.graph.n > MAX_REGION_AGENTS:
        lams, method = _ball_modes(case, zero_mode)
        has_zero = any(exact == 0 for _, exact in lams)
    else:
        factors = [f for f in mode_factors(loop_laplacian(case)) if zero_mode or not f.zero]
        lams, method = _eigenvalue_balls(factors), "the exact characteristic polynomial of Lhat"
        has_zero = any(f.zero for f in factors)
    if has_zero and _status(locate(values.A.charpoly())) is Status.REFUTED:
        box = Box(c_lo, c_hi, t_lo, t_hi, Status.REFUTED)
        return BoxRegion(check, modes, c_window, theta_window, (box,), tolerance, True,
                         "the eigenvalue 0 of Lhat keeps A's eigenvalues in the loop, and A has one on or outside "
                         "the unit circle (exact): not Schur at any (c, theta)", 1)
    if not lams:
        box = Box(c_lo, c_hi, t_lo, t_hi, Status.INCONCLUSIVE)
        return BoxRegion(check, modes, c_window, theta_window, (box,), tolerance, False, f"not decided: {method}")
    box_modes = _with_polynomials(values, lams, True)
    total = (c_hi - c_lo) * (t_hi - t_lo)
    first = Box(c_lo, c_hi, t_lo, t_hi, _decide_box(values, box_modes, c_lo, c_hi, (t_lo, t_hi)))
    done: list[Box] = []
    heap: list[tuple[Fraction, int, Box]] = []
    undecided = Fraction(0)
    counter = 1

    def place(b: Box) -> None:
        nonlocal undecided
        if b.status is Status.INCONCLUSIVE:
            heapq.heappush(heap, (-b.area, counter, b))
            undecided += b.area
        else:
            done.append(b)

    place(first)
    while heap and undecided > tolerance * total and counter + 2 <= max_boxes:
        _, _, b = heapq.heappop(heap)
        undecided -= b.area
        for cl, ch, tl, th in _halves(b, box_modes, c_window, theta_window):
            counter += 1
            place(Box(cl, ch, tl, th, _decide_box(values, box_modes, cl, ch, (tl, th))))
    boxes = tuple(done + [b for _, _, b in heap])
    reached = undecided <= tolerance * total
    return BoxRegion(check, modes, c_window, theta_window, boxes, tolerance, reached,
                     f"{counter} boxes decided by ball arithmetic ({BOX_PREC} bits) over {len(box_modes)} eigenvalue "
                     f"enclosure(s) ({method}); undecided share {float(undecided / total):.4g}"
                     + ("" if reached else f", above the tolerance {float(tolerance):g} (MAX_BOXES = {max_boxes})"),
                     counter)


# --- the regions of a design ---------------------------------------------------------------------


@dataclass(frozen=True)
class RegionReport:
    """The regions ``certify --region`` prints: ``consensus`` over ``c``; with a compensator, ``compensator``
    over ``c`` (theta as written) or over ``(c, theta)``, and for a leaderless network also
    ``compensator-disagreement`` (the nonzero modes: the whole loop also carries A's own eigenvalues on the
    consensus direction). ``seconds``: the wall time the regions took."""

    c_window: tuple[Fraction, Fraction]
    theta_window: tuple[Fraction, Fraction] | None
    regions: tuple[CRegion | BoxRegion, ...]
    seconds: float
    design_c: Fraction | None = None

    def margin(self, region: CRegion | BoxRegion) -> CMargin | None:
        """The design's ``c`` against a one-parameter region (None for a box region or without a design c)."""
        return region.margin(self.design_c) if isinstance(region, CRegion) and self.design_c is not None else None

    def to_json(self) -> dict[str, Any]:
        """``{"window": ..., "seconds": ..., "regions": [...]}``, each one-parameter region with the design's margin."""
        window = {"c": [str(x) for x in self.c_window]}
        if self.theta_window is not None:
            window["theta"] = [str(x) for x in self.theta_window]
        regions = []
        for r in self.regions:
            margin = self.margin(r)
            regions.append({**r.to_json(), **({"design_margin": margin.to_json()} if margin is not None else {})})
        return {"window": window, "seconds": self.seconds, "regions": regions}


def certify_region(case: Case, c_window: tuple[Fraction, Fraction], theta_window: tuple[Fraction, Fraction] | None = None,
                   tolerance: Fraction = DEFAULT_TOLERANCE) -> RegionReport:
    """Every region of a design over a window of ``c`` (and of ``theta``).

    Parameters
    ----------
    case : sim.Case
        The design, as written.
    c_window : (Fraction, Fraction)
        ``[low, high]`` of ``c``.
    theta_window : (Fraction, Fraction) or None
        ``[low, high]`` of ``theta`` (needs a ``[compensator]``); None keeps the design's theta.
    tolerance : Fraction
        The undecided share at which a two-parameter subdivision stops.

    Raises
    ------
    RegionError
        A theta window without a compensator, or an empty window.
    """
    start = time.perf_counter()
    if theta_window is not None and case.design.compensator is None:
        raise RegionError("a theta window needs a [compensator] in the design; found none")
    regions: list[CRegion | BoxRegion] = [c_region(case, *c_window, resilient=False)]
    if case.design.compensator is not None:
        parts = (True, False) if case.leader is None else (True,)
        for zero in parts:
            regions.append(c_region(case, *c_window, resilient=True, zero_mode=zero) if theta_window is None
                           else box_region(case, c_window, theta_window, tolerance, zero_mode=zero))
    return RegionReport(c_window, theta_window, tuple(regions), time.perf_counter() - start, design_values(case.design).c)
