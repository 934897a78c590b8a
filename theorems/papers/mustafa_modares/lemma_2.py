"""Lemma 2 (Sec. III-C, used in Theorem 4's proof): Lhat^T Lhat - 2 Lhat negative semidefinite.

M is not symmetric, so "negative semidefinite" is read as ``x^T M x <= 0`` for every real
x (the quadratic form Theorem 4's Lyapunov argument needs), a statement about its
symmetric part; decided exactly on the paper's graphs and drawn digraphs, and
symbolically over every 2- and 3-node digraph together with the proof's eigenvalue step.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import numpy as np
import sympy as sp
from flint import fmpq, fmpq_mat, fmpq_poly

from sim import Digraph
from theorems.claim import Outcome
from theorems.families import SymbolicResult, matrix_text, spanning_tree_family, weight_grid
from verify.symbolic import GraphShape, exact_lhat, plain_number, spanning_tree_shapes, sympy_matrix, sympy_rational
from verify import Status, is_positive_semidefinite_exact
from verify.certificates import (QUADRATIC_FORM_READING, Kind, Witness, engine_witness, graph_values,
                                 quadratic_form_witness)
from verify.exact import fraction, symmetric_part, to_float, to_fmpq
from verify.spectrum import exact_normalized_laplacian
from verify.verdict import DecidedBy

from .checks import graph_claim
from .fixtures import digraph_case
from .claim_figures import lemma_2_spectrum


def _quadratic(x: Sequence[fmpq], M: fmpq_mat) -> fmpq:
    n = len(x)
    return sum((x[i] * M[i, j] * x[j] for i in range(n) for j in range(n)), fmpq(0))


def _witness_vector(S: fmpq_mat, M: fmpq_mat) -> list[fmpq] | None:
    """A rational x with ``x^T M x > 0``, rounded from the top eigenvector of symmetric S."""
    _, vecs = np.linalg.eigh(to_float(S))
    v = vecs[:, -1] / np.max(np.abs(vecs[:, -1]))
    for denominator in (10, 100, 10**4, 10**8):
        xq = [to_fmpq(Fraction(float(c)).limit_denominator(denominator)) for c in v]
        if _quadratic(xq, M) > 0:
            return xq
    return None


def _lemma2_counterexample(shape: GraphShape) -> dict[str, Any] | None:
    """The first grid weights where the symmetric part of ``Lhat^T Lhat - 2 Lhat`` is not <= 0."""
    for values in weight_grid(len(shape.edges)):
        lhat = exact_lhat(shape, values)
        M = lhat.transpose() * lhat - 2 * lhat
        S = symmetric_part(M)
        if is_positive_semidefinite_exact(-S):
            continue
        x = _witness_vector(S, M)
        return {
            "graph": shape.case_graph(values),
            "Lhat": matrix_text(sympy_matrix(lhat)),
            "symmetric_part": matrix_text(sympy_matrix(S)),
            "symmetric_part_eigenvalues": [str(e) for e in sympy_matrix(S).eigenvals(multiple=True)],
            "x": None if x is None else [fraction(c) for c in x],
            "xT_M_x": None if x is None else fraction(_quadratic(x, M)),
        }
    return None


def _trace(Q: fmpq_mat) -> fmpq:
    return sum((Q[i, i] for i in range(Q.nrows())), fmpq(0))


def _eigen_step_counterexample(shape: GraphShape) -> dict[str, Any] | None:
    """The first grid weights where ``tr(Lhat^T Lhat - 2 Lhat) != sum_k (lambda_k^2 - 2 lambda_k)``.

    ``sum_k lambda_k^2 = tr(Lhat^2)`` exactly, and ``tr(Lhat^T Lhat) - tr(Lhat^2) =
    ||Lhat - Lhat^T||_F^2 / 2``: the traces differ exactly when Lhat is not symmetric.
    """
    for values in weight_grid(len(shape.edges)):
        lhat = exact_lhat(shape, values)
        M = lhat.transpose() * lhat - 2 * lhat
        claimed = _trace(lhat * lhat) - 2 * _trace(lhat)
        if _trace(M) == claimed:
            continue
        exact = sympy_matrix(lhat)
        return {
            "graph": shape.case_graph(values),
            "Lhat": matrix_text(exact),
            "eigenvalues_of_M": [str(e) for e in sympy_matrix(M).eigenvals(multiple=True)],
            "claimed_lambda2_minus_2lambda": [str(sp.radsimp(x**2 - 2 * x)) for x in exact.eigenvals(multiple=True)],
            "trace_M": plain_number(sympy_rational(_trace(M))),
            "claimed_trace": plain_number(sympy_rational(claimed)),
        }
    return None


def lemma2_small(max_nodes: int = 3) -> SymbolicResult:
    """Decide Lemma 2 (``Lhat^T Lhat - 2 Lhat`` negative semidefinite) for every small digraph.

    M is not symmetric, so "negative semidefinite" is read as ``x^T M x <= 0`` for every
    real x, i.e. of its symmetric part ``Lhat^T Lhat - Lhat - Lhat^T``.

    Parameters
    ----------
    max_nodes : int
        Largest number of nodes of the family.

    Returns
    -------
    SymbolicResult
        ``parts[0]``: the proof's step ``eig(Lhat^T Lhat - 2 Lhat) = lambda_k^2 - 2 lambda_k``.

    Notes
    -----
    Every shape is searched over weights in :data:`theorems.families.GRID_WEIGHTS`; a counterexample is
    decided exactly (the kernel's charpoly test of the symmetric part) and carries a
    rational x with ``x^T M x > 0``. Why it fails: the symmetric part is
    ``P^T P - I`` with ``P = I - Lhat`` row-stochastic, so it is <= 0 iff
    ``||P||_2 <= 1`` iff P is doubly stochastic (``1^T Lhat = 0``); a non-root node, or
    unbalanced weights, breaks that.
    """
    shapes = spanning_tree_shapes(max_nodes)
    family = spanning_tree_family(max_nodes, shapes)
    found = [c for c in map(_lemma2_counterexample, shapes) if c is not None]
    steps = [c for c in map(_eigen_step_counterexample, shapes) if c is not None]
    n = len(shapes)
    step = SymbolicResult(
        statement="the eigenvalues of Lhat^T Lhat - 2 Lhat are lambda_k^2 - 2 lambda_k (proof of Lemma 2, eq. Ad_1)",
        holds=False if steps else None,
        family=family,
        instances=n,
        counterexample=steps[0] if steps else None,
        detail=f"Refuted on {len(steps)}/{n} shapes: at the weights given, tr(Lhat^T Lhat - 2 Lhat) differs exactly "
        "from sum_k (lambda_k^2 - 2 lambda_k) = tr(Lhat^2) - 2 tr(Lhat). The two traces differ by "
        "||Lhat - Lhat^T||_F^2 / 2, so the step fails whenever Lhat is not symmetric.",
    )
    return SymbolicResult(
        statement="Lhat^T Lhat - 2 Lhat is negative semidefinite (x^T M x <= 0 for all real x)",
        holds=False if found else None,
        family=family,
        instances=n,
        counterexample=found[0] if found else None,
        detail=f"Refuted on {len(found)}/{n} shapes: at the weights given, the symmetric part Lhat^T Lhat - Lhat - "
        "Lhat^T has a positive eigenvalue (exact charpoly test) and the rational x has x^T M x > 0 exactly. "
        "The symmetric part is P^T P - I with P = I - Lhat row-stochastic: it is <= 0 iff P is doubly stochastic, "
        "i.e. 1^T Lhat = 0.",
        parts=(step,),
    )


def _spectral_reading(M: fmpq_mat) -> tuple[str, dict[str, Any]]:
    """The largest real part of an eigenvalue of ``M``, decided exactly where it is exact.

    The exact characteristic polynomial is ``lambda^m q(lambda)`` with ``q(0) != 0``: 0 is an
    eigenvalue of multiplicity ``m`` exactly (``M 1 = 0`` makes ``m >= 1`` here); the roots of
    ``q`` are enclosed in rigorous balls (flint), whose real parts are compared with 0.
    Returns the sentence the summary prints and the evidence.
    """
    p = M.charpoly()
    coeffs = p.coeffs()
    m = next(i for i, c in enumerate(coeffs) if c != 0)
    q = fmpq_poly(coeffs[m:])
    roots = [z for z, _ in q.numer().complex_roots()] if q.degree() > 0 else []
    upper = max((float(z.real.upper()) for z in roots), default=None)
    evidence = {"zero_eigenvalue_multiplicity": m, "max_real_part_of_nonzero_eigenvalues_upper": upper}
    if all(z.real < 0 for z in roots):
        if not m:
            return "every eigenvalue has real part < 0 (rigorous enclosure)", {**evidence, "max_real_part": "< 0"}
        return (f"its eigenvalues have real parts <= 0, the largest exactly 0 (0 an eigenvalue of multiplicity {m}, "
                "exact; every other real part < 0, rigorous enclosure)"), {**evidence, "max_real_part": "0"}
    if any(z.real > 0 for z in roots):
        return "some eigenvalue has real part > 0 (rigorous enclosure)", {**evidence, "max_real_part": "> 0"}
    return ("whether every eigenvalue has real part <= 0 is undecided: a nonzero eigenvalue's real part has an "
            "enclosure containing 0", {**evidence, "max_real_part": "undecided"})


def check_lemma2(g: Digraph) -> Outcome:
    """``x^T (Lhat^T Lhat - 2 Lhat) x <= 0`` for all x, decided exactly on the symmetric part.

    The reading that Theorem 4's proof needs (Delta V <= 0 for every state). The spectral
    reading (eigenvalues with nonpositive real part) is reported as evidence.
    """
    L = exact_normalized_laplacian(g)
    M = L.transpose() * L - 2 * L
    sym = symmetric_part(M)
    nsd = is_positive_semidefinite_exact(-sym, "-(Lhat^T Lhat - 2 Lhat)_sym")
    top = float(np.max(np.linalg.eigvalsh(to_float(sym))))
    spectral, spectrum = _spectral_reading(M)
    evidence = {"max_eig_symmetric_part_approx": top, "spectrum": spectrum,
                "reading": "x^T M x <= 0 for all x (the quadratic form Theorem 4's Lyapunov argument needs)"}
    if nsd:
        return Outcome(Status.PROVED, "Lhat^T Lhat - 2 Lhat is negative semidefinite (exact).", -top, evidence,
                       DecidedBy.EXACT)
    return Outcome(Status.REFUTED,
                   f"x^T (Lhat^T Lhat - 2 Lhat) x > 0 for some x on this {g.n}-agent digraph: the symmetric part has a "
                   f"positive eigenvalue (exact check; about {top:.4g}); {spectral}.",
                   -top, evidence, DecidedBy.EXACT)


def lemma2_certificate(g: Digraph, outcome: Outcome) -> Witness:
    """The ``quadratic-form`` witness: a refutation's exact ``x`` with ``x^T M x > 0``
    (:func:`_witness_vector`, proposed by floats, its value exact); a proved instance's
    certificate has no steps (its exact semidefiniteness test rests on the engine)."""
    spec = digraph_case(g)
    if outcome.status is Status.PROVED:
        return engine_witness(Kind.QUADRATIC_FORM, graph_values(g),
                              "the exact positive-semidefiniteness test of -(M + M^T)/2 (the kernel's charpoly signs)",
                              "x^T (Lhat^T Lhat - 2 Lhat) x <= 0 for every x: -(M + M^T)/2 positive semidefinite",
                              reading=QUADRATIC_FORM_READING)
    L = exact_normalized_laplacian(g)
    M = L.transpose() * L - 2 * L
    return quadratic_form_witness(g, _witness_vector(symmetric_part(M), M), spec)


LEMMA_2 = graph_claim(
    id="lemma-2",
    where="Lemma 2 (Sec. III-C), used in Theorem 4 (eq. Im_21)",
    statement="[Lhat^T Lhat - 2 Lhat] is negative semidefinite",
    check=check_lemma2,
    max_agents=8,
    method="Exact positive semidefiniteness of -(M + M^T)/2 over the rationals (M is not symmetric, so a "
           "semidefinite quadratic form is a statement about its symmetric part); symbolically over every 2- and "
           "3-node digraph, with the proof's eigenvalue step checked too.",
    family=lemma2_small,
    figure=lemma_2_spectrum,
    certificate=lemma2_certificate,
)

CLAIMS = (LEMMA_2,)
