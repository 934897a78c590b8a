"""Sec. II-B: the spectrum of the normalized Laplacian, and Lemma 1 (the left null vector).

Each is decided exactly on the paper's graphs and on drawn digraphs, and symbolically over
every 2- and 3-node digraph at all positive weights (the symbolic engine,
:mod:`verify.symbolic`).
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

import sympy as sp

from sim import Digraph
from theorems.claim import Outcome
from verify.attacks import exact_left_null_vector
from verify.certificates import Witness, left_null_vector_witness
from theorems.families import SymbolicResult, spanning_tree_family
from verify.symbolic import (
    LAMBDA,
    GraphShape,
    laplacian_factors,
    normalized_laplacian,
    sign_for_positive,
    spanning_tree_shapes,
)
from verify import Status
from verify.spectrum import laplacian_modes
from verify.verdict import DecidedBy

from .checks import graph_claim
from .fixtures import digraph_case

# --- laplacian-spectrum -----------------------------------------------------------------


def _zero_is_simple(shape: GraphShape) -> bool:
    """``det(lambda I - Lhat) = lambda q(lambda)`` with ``q(0)`` of one sign for all positive weights.

    ``det(lambda I - Lhat) = det(lambda D - L) / det D`` with ``det D = prod (1 + h_i) > 0``,
    so the signs are read off the polynomial ``det(lambda D - L)``.
    """
    L, D = laplacian_factors(shape)
    coeffs = sp.Poly((LAMBDA * D - L).det(method="berkowitz"), LAMBDA).all_coeffs()
    w = shape.weights()
    return (
        sign_for_positive(D.det(), w) == 1
        and sign_for_positive(coeffs[-1], w) == 0
        and sign_for_positive(coeffs[-2], w) in (1, -1)
    )


def _gershgorin_row(lhat: sp.Matrix, i: int, symbols: Sequence[sp.Symbol]) -> bool:
    """Row i's disc has centre = radius = ``d_i`` with ``0 <= d_i < 1``, for all positive weights."""
    centre = lhat[i, i]
    radius = sum((sp.Abs(lhat[i, j]) for j in range(lhat.cols) if j != i), sp.Integer(0))
    return (
        sign_for_positive(radius - centre, symbols) == 0
        and sign_for_positive(centre, symbols) in (0, 1)
        and sign_for_positive(1 - centre, symbols) == 1
    )


def _disc_meets_circle_only_at_zero() -> bool:
    """Verify ``1 - |z - 1|^2 = (d - r)(2 - d + r) + 2 r (1 - d)(1 + cos phi)`` for ``z = d + r e^{i phi}``.

    For ``0 <= r <= d < 1`` both terms are >= 0, so the disc ``|z - d| <= d`` lies in
    ``|z - 1| <= 1``; equality needs ``r = d`` and ``cos phi = -1`` (or ``r = d = 0``),
    i.e. ``z = 0``.
    """
    d, r, phi = sp.symbols("d r phi", real=True)
    dist2 = (d + r * sp.cos(phi) - 1) ** 2 + (r * sp.sin(phi)) ** 2
    return sp.simplify(1 - dist2 - (d - r) * (2 - d + r) - 2 * r * (1 - d) * (1 + sp.cos(phi))) == 0


def laplacian_spectrum_small(max_nodes: int = 3) -> SymbolicResult:
    """Decide Sec. II-B's spectrum statement for every small digraph and all positive weights.

    The statement, as the paper writes it: 0 is a simple eigenvalue of ``Lhat`` and every
    other eigenvalue lies inside the circle ``|lambda - 1| = 1`` (strictly: ``|lambda - 1| < 1``).
    It is proved only when the strict part is; the closed disk alone is reported as the
    weaker statement it is, never as the claim.

    Parameters
    ----------
    max_nodes : int
        Largest number of nodes of the family.

    Returns
    -------
    SymbolicResult
        ``parts[0]``: the weaker closed-disk statement ``|lambda - 1| <= 1``, decided apart.

    Notes
    -----
    Simple zero: ``det(lambda I - Lhat) = lambda q(lambda)`` (constant term identically 0)
    and ``q(0)`` is a rational function of one sign for all positive weights
    (:func:`sign_for_positive`). Disk: Gershgorin, checked symbolically per row: centre
    ``h_i/(1+h_i)`` equals radius, and ``0 <= h_i/(1+h_i) < 1``; such a disc lies in
    ``|lambda - 1| <= 1`` and meets the circle only at 0 (an identity sympy verifies), so
    with 0 simple every other eigenvalue is strictly inside.
    """
    shapes = spanning_tree_shapes(max_nodes)
    simple = disk = 0
    for shape in shapes:
        w, lhat = shape.weights(), normalized_laplacian(shape)
        simple += _zero_is_simple(shape)
        disk += all(_gershgorin_row(lhat, i, w) for i in range(shape.n))
    n = len(shapes)
    closed = simple == n and disk == n
    meets_only_at_zero = _disc_meets_circle_only_at_zero()
    family = spanning_tree_family(max_nodes, shapes)
    detail = (
        f"0 simple proved on {simple}/{n} shapes: det(lambda I - Lhat) = lambda q(lambda) with q(0) a ratio of "
        f"polynomials with one-signed coefficients. Gershgorin on {disk}/{n} shapes: every row's disc has centre = "
        "radius = h_i/(1+h_i) in [0, 1), checked symbolically (no eigenvalue is computed). "
        + ("Such a disc meets the circle |z - 1| = 1 only at z = 0: 1 - |z - 1|^2 = (d - r)(2 - d + r) + "
           "2r(1 - d)(1 + cos phi) for z = d + r e^{i phi} (verified by sympy), so with 0 simple every other "
           "eigenvalue lies strictly inside, as the paper's 'inside' says; the argument holds for every N."
           if closed and meets_only_at_zero else
           "Only the weaker statement |lambda - 1| <= 1 (the closed disk) is shown here; the paper's 'inside' (strictly) "
           "is not proved by it." if closed else "The disk statement is not shown on every shape.")
    )
    weaker = SymbolicResult(
        statement="the weaker statement: 0 is a simple eigenvalue of Lhat and every other eigenvalue satisfies "
                  "|lambda - 1| <= 1 (the closed disk, Gershgorin)",
        holds=True if closed else None,
        family=family,
        instances=n,
        counterexample=None,
        detail="Gershgorin's discs of Lhat have centre = radius = h_i/(1+h_i) < 1 and lie in |z - 1| <= 1.",
    )
    return SymbolicResult(
        statement="0 is a simple eigenvalue of Lhat and every other eigenvalue lies strictly inside the circle "
                  "|lambda - 1| = 1 (|lambda - 1| < 1, the paper's 'inside')",
        holds=True if closed and meets_only_at_zero else None,
        family=family,
        instances=n,
        counterexample=None,
        detail=detail,
        parts=(weaker,),
    )


def check_spectrum(g: Digraph) -> Outcome:
    """0 simple and every other eigenvalue strictly inside ``|lambda - 1| < 1``, rigorously."""
    lm = laplacian_modes(g)
    worst = max((max((1 - re) ** 2 + im**2 for re, im in m.vertices()) for m in lm.modes), default=Fraction(0))
    margin = 1 - float(worst) ** 0.5
    if lm.zero_simple and worst < 1:
        return Outcome(Status.PROVED, "0 is simple and every other eigenvalue lies in |lambda - 1| < 1.", margin,
                       {"method": lm.method, "max_distance_from_1": float(worst) ** 0.5}, DecidedBy.BALL_ARITHMETIC)
    if "Gershgorin" in lm.method:
        return Outcome(Status.HOLDS if worst < 1 else Status.INCONCLUSIVE, "coarse enclosure", margin, {}, DecidedBy.NUMERIC)
    refuted_disk = any(min((1 - re) ** 2 + im**2 for re, im in m.vertices()) >= 1 and m.half_width == 0 for m in lm.modes)
    status = Status.REFUTED if refuted_disk else Status.INCONCLUSIVE
    return Outcome(status, "an eigenvalue of Lhat lies outside |lambda - 1| < 1 or 0 is not simple", margin,
                   {"zero_simple": lm.zero_simple}, DecidedBy.BALL_ARITHMETIC)


LAPLACIAN_SPECTRUM = graph_claim(
    id="laplacian-spectrum",
    where="Sec. II-B, after eq. (5)",
    statement="lambda_i lies inside unit circle centered at 1+j0 for i = 2, ..., N and lambda_1 = 0",
    check=check_spectrum,
    max_agents=12,
    method="Rigorous enclosures of the spectrum of Lhat (exact block decomposition, flint balls), "
           "compared exactly with the disk |lambda - 1| < 1; symbolically over every 2- and 3-node digraph.",
    family=laplacian_spectrum_small,
)


# --- lemma-1 ------------------------------------------------------------------------------


def _lemma1_shape(shape: GraphShape) -> bool:
    """Solve ``r^T Lhat = 0, r^T 1 = 1`` symbolically and check the sign of every ``p_i``.

    With ``Lhat = D^-1 L`` and ``r = D q`` the system is ``q^T L = 0``, ``q^T D 1 = 1``, with
    polynomial coefficients.
    """
    w = shape.weights()
    L, D = laplacian_factors(shape)
    q = sp.symbols(f"q1:{shape.n + 1}")
    row = sp.Matrix([q])
    solutions = list(sp.linsolve(list(row * L) + [(row * D * sp.ones(shape.n, 1))[0] - 1], q))
    if len(solutions) != 1 or any(x.free_symbols & set(q) for x in solutions[0]):
        return False
    r = sp.Matrix([solutions[0]]) * D
    residual = list(r * normalized_laplacian(shape)) + [sum(r) - 1]
    roots = set(shape.digraph().root_set.tolist())
    return (
        all(sign_for_positive(e, w) == 0 for e in residual)
        and all(sign_for_positive(sp.fraction(sp.cancel(x))[1], w) in (1, -1) for x in r)
        and _zero_is_simple(shape)
        and all(sign_for_positive(r[i], w) == (1 if i in roots else 0) for i in range(shape.n))
    )


def lemma1_small(max_nodes: int = 3) -> SymbolicResult:
    """Decide Lemma 1 for every small digraph and all positive weights.

    Lemma 1: the left null vector r of ``Lhat`` (``r^T Lhat = 0``, ``r^T 1 = 1``) has
    ``p_i > 0`` for the root nodes and ``p_i = 0`` for the others.

    Parameters
    ----------
    max_nodes : int
        Largest number of nodes of the family.

    Returns
    -------
    SymbolicResult

    Notes
    -----
    ``sympy.linsolve`` gives r as rational functions of the weights; the solution is
    substituted back (identically 0 residual), its denominators are shown of one sign
    (never 0), and 0 is shown simple, so it is the unique null vector at every positive
    weight. Each ``p_i`` is then decided by :func:`sign_for_positive`; roots come from
    :attr:`sim.Digraph.root_set`.
    """
    shapes = spanning_tree_shapes(max_nodes)
    proved = sum(_lemma1_shape(s) for s in shapes)
    n = len(shapes)
    return SymbolicResult(
        statement="the left null vector r of Lhat with r^T 1 = 1 has p_i > 0 for root nodes and p_i = 0 otherwise",
        holds=True if proved == n else None,
        family=spanning_tree_family(max_nodes, shapes),
        instances=n,
        counterexample=None,
        detail=f"Proved on {proved}/{n} shapes: r solved with sympy.linsolve (as r = D q with q^T L = 0), substituted "
        "back, 0 shown simple; each root's p_i is shown positive (a ratio of polynomials with one-signed "
        "coefficients), each non-root's p_i is identically 0.",
    )


def check_lemma1(g: Digraph) -> Outcome:
    """Exact left null vector: ``p_i > 0`` on roots, ``p_i = 0`` elsewhere."""
    r = exact_left_null_vector(g)
    n = g.n
    roots = set(int(a) for a in g.root_set)
    bad = [i + 1 for i in range(n) if (r[i] > 0) != (i in roots) or r[i] < 0]
    margin = min(float(r[i]) for i in roots) if roots else 0.0
    if bad:
        return Outcome(Status.REFUTED, f"p_i has the wrong sign for agents {bad}", -1.0, {"r": [str(x) for x in r]},
                       DecidedBy.EXACT)
    return Outcome(Status.PROVED, "p_i > 0 exactly on the root set and 0 elsewhere.", margin,
                   {"r": [str(x) for x in r], "roots": sorted(a + 1 for a in roots)}, DecidedBy.EXACT)


def lemma1_certificate(g: Digraph, outcome: Outcome) -> Witness:
    """The ``left-null-vector`` witness: the exact ``r`` and the root set its signs are compared with."""
    return left_null_vector_witness(g, exact_left_null_vector(g), digraph_case(g))


LEMMA_1 = graph_claim(
    id="lemma-1",
    where="Lemma 1 (Sec. II-B)",
    statement="r = [p_1, ..., p_N]^T, the left eigenvector of Lhat for lambda_1 = 0: p_i > 0 if i in R and p_i = 0 if i "
              "not in R",
    check=check_lemma1,
    max_agents=12,
    method="The left null vector solved exactly over the rationals and its signs compared with the root set; "
           "symbolically over every 2- and 3-node digraph.",
    family=lemma1_small,
    certificate=lemma1_certificate,
)


CLAIMS = (LAPLACIAN_SPECTRUM, LEMMA_1)
