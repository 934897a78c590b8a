"""The DARE design (d7)-(d8): solution, gain, residuals and certificates.

scipy's ``solve_discrete_are`` proposes ``P1``; the kernel certifies that ``P1 > 0``
and that ``A - B K`` is Schur. A zero residual alone proves nothing: for ``Q = 0`` scipy
returns ``P = 0`` with zero residual and a closed loop of spectral radius exactly 1 (for
a marginally stable ``A``), which is detected here and never certified.

``A``, ``B``, ``Q1``, ``R1`` enter every check exactly as given (a design's values as
the user wrote them, see :func:`design_riccati`); scipy sees their rounded floats, and
the proposed ``P1`` and ``K`` are checked as the binary values of their floats.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from flint import fmpq_mat

from sim import DareGain, Design, riccati_gain

from .exact import fraction, to_float
from .kernel import SCHUR_MARGIN, SchurCertificate, is_positive_definite_exact, schur_certificate, to_fmpq_mat
from .systems import design_values
from .verdict import Status, Tolerance, Verdict

#: Residual tolerance of the DARE, relative to the size of its terms.
DARE_TOLERANCE = Tolerance(atol=1e-12, rtol=1e-9)


@dataclass(frozen=True, eq=False)
class RiccatiSolution:
    """A checked solution of (d8) and its gain (d7).

    Attributes
    ----------
    P, K : numpy.ndarray
        ``P1`` and ``K = (R1 + B^T P1 B)^-1 B^T P1 A``.
    residual : float
        1-norm of ``A^T P A - P - A^T P B Rbar^-1 B^T P A + Q`` (the standard DARE),
        computed exactly (``P`` as its binary floats, ``A``, ``B``, ``Q``, ``R`` as given)
        and rounded; ``inf`` if ``Rbar`` is singular.
    residual_as_printed : float
        1-norm of ``A^T P A - P - A^T P B Rbar^-1 B^T P A - Q``: (d8) as the paper prints
        it, with ``= Q1`` on the right (computed the same way).
    scale : float
        1-norm of the terms, the scale of the tolerance.
    closed_loop : SchurCertificate
        The kernel's decision on ``A - B K`` (exact ``A``, ``B``; ``K`` as its floats).
    p_positive_definite : bool
        ``P1 > 0`` decided exactly (on the binary values of its entries).
    weights_positive_definite : bool
        ``Q1`` and ``R1`` exactly symmetric and positive definite, as given: (d7)-(d8)
        assume both.
    """

    P: np.ndarray
    K: np.ndarray
    residual: float
    residual_as_printed: float
    scale: float
    closed_loop: SchurCertificate
    p_positive_definite: bool
    weights_positive_definite: bool

    @property
    def residual_ok(self) -> bool:
        """Whether the standard residual is within :data:`DARE_TOLERANCE` of the scale."""
        return self.residual <= DARE_TOLERANCE.bound(self.scale)


def _norm1(X: fmpq_mat) -> float:
    """The 1-norm (largest column sum of moduli), exactly and then rounded."""
    return float(max(sum(abs(fraction(X[i, j])) for i in range(X.nrows())) for j in range(X.ncols())))


def _symmetric_pd(X: fmpq_mat, name: str) -> bool:
    return X.nrows() == X.ncols() and X.transpose() == X and is_positive_definite_exact(X, name)


def solve_riccati(A: Any, B: Any, Q: Any, R: Any) -> RiccatiSolution:
    """Solve (d8) with scipy and check the answer rigorously.

    Parameters
    ----------
    A, B, Q, R : array_like
        ``n x n``, ``n x m``, ``n x n``, ``m x m``, in any form
        :func:`verify.kernel.to_fmpq_mat` reads: the checks use these exact values
        (floats as their binary values, ``Fraction`` entries as written), scipy their
        rounded floats.

    Raises
    ------
    numpy.linalg.LinAlgError, ValueError
        When scipy finds no stabilizing solution.
    verify.kernel.KernelError
        When a matrix is not a finite real matrix.
    """
    Ax, Bx, Qx, Rx = (to_fmpq_mat(X, name) for X, name in ((A, "A"), (B, "B"), (Q, "Q"), (R, "R")))
    gain: DareGain = riccati_gain(to_float(Ax), to_float(Bx), to_float(Qx), to_float(Rx))
    P, K = gain.P, gain.K
    Pq, Kq = to_fmpq_mat(P, "P1"), to_fmpq_mat(K, "K")
    AtPA = Ax.transpose() * Pq * Ax
    BtPA = Bx.transpose() * Pq * Ax
    try:
        core = AtPA - Pq - BtPA.transpose() * (Rx + Bx.transpose() * Pq * Bx).solve(BtPA)
        residual, residual_printed = _norm1(core + Qx), _norm1(core - Qx)
    except ZeroDivisionError:  # Rbar singular
        residual = residual_printed = float("inf")
    return RiccatiSolution(
        P=P,
        K=K,
        residual=residual,
        residual_as_printed=residual_printed,
        scale=_norm1(AtPA) + _norm1(Pq) + _norm1(Qx),
        closed_loop=schur_certificate(Ax - Bx * Kq, name="A - BK"),
        p_positive_definite=is_positive_definite_exact(P, "P1"),
        weights_positive_definite=_symmetric_pd(Qx, "Q1") and _symmetric_pd(Rx, "R1"),
    )


def design_riccati(design: Design) -> RiccatiSolution:
    """:func:`solve_riccati` on a DARE design's ``A``, ``B``, ``Q1``, ``R1`` as written.

    Raises
    ------
    ValueError
        If the design's gain is not from (d7)-(d8).
    """
    if design.dare is None:
        raise ValueError("design.dare is None; expected a DARE design (Q, R given)")
    values = design_values(design)
    return solve_riccati(values.A, values.B, values.Q, values.R)


def dare_verdict(sol: RiccatiSolution) -> Verdict:
    """The ``dare`` check of ``certify``.

    ``proved``: ``Q1, R1 > 0``, ``P1 > 0`` and ``A - B K`` Schur, each certified exactly,
    with the residual of (d8) (standard form) within tolerance. ``refuted``: the closed
    loop is rigorously not Schur. ``inconclusive``: anything else, e.g. the degenerate
    answer with spectral radius 1 that scipy gives for ``Q = 0``.
    """
    cl = sol.closed_loop
    problems = []
    if not sol.weights_positive_definite:
        problems.append("Q1 or R1 is not symmetric positive definite, as (d7)-(d8) assume")
    if not sol.residual_ok:
        problems.append(f"the residual {sol.residual:.3g} exceeds the tolerance {DARE_TOLERANCE.bound(sol.scale):.3g}")
    if not sol.p_positive_definite:
        problems.append("P1 is not positive definite")
    if not cl.certified and not cl.refuted:
        problems.append(
            f"the closed loop A - BK has spectral radius in [{cl.radius_lower:.6g}, {cl.radius_upper:.6g}], "
            "not certified below 1 (a degenerate solution: a zero residual alone proves nothing)"
        )
    if cl.refuted:
        status = Status.REFUTED
        summary = f"The DARE gain K does not stabilize A - BK: spectral radius >= {cl.radius_lower:.6g}."
    elif problems:
        status = Status.INCONCLUSIVE
        summary = "The DARE design could not be certified: " + "; ".join(problems) + "."
    else:
        status = Status.PROVED
        summary = (
            f"P1 > 0 and A - BK Schur (spectral radius <= {cl.radius_upper:.6g}) are certified exactly; "
            f"the residual of (d8) is {sol.residual:.2g}."
        )
    return Verdict(
        status=status,
        id="dare",
        kind="check",
        summary=summary,
        evidence={
            "K": sol.K,
            "P1": sol.P,
            "residual_standard": sol.residual,
            "residual_as_printed_d8": sol.residual_as_printed,
            "note_d8": "(d8) is printed with = Q1 on the right; the standard DARE (whose solution K (d7) uses) has -Q1",
            "closed_loop": cl.to_dict(),
            "P1_positive_definite": sol.p_positive_definite,
            "weights_positive_definite": sol.weights_positive_definite,
        },
        cases=1,
        tolerance={"residual": DARE_TOLERANCE.to_dict(), "scale": sol.scale, "schur_margin": SCHUR_MARGIN},
    )
