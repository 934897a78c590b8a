"""Schur stability of the Laplacian modes ``A - s B K`` for every ``s`` in a box.

Two rigorous methods, both exact on the design's matrices (floats taken as their binary
values, decimals from a case file as the decimals they spell):

* ball arithmetic: the box becomes a complex ball ``[s]`` and flint encloses the
  eigenvalues of ``A - [s] B K`` for every ``s`` in it (``acb_mat.eig``); every
  ``|lambda| < 1`` certifies the mode, some ``|lambda| > 1`` refutes it;
* a vertex Lyapunov certificate: ``[[P, M(s)^H P], [P M(s), P]] > 0`` is affine in
  ``s``, so a Hermitian ``P`` (proposed from the box centre) that passes the kernel's
  exact check at the box corners holds on the whole box. This covers defective
  eigenvalues, where the balls fail.

A mode whose eigenvalue is an exact rational (a one-agent block) is a real rational
matrix and goes straight to :func:`verify.kernel.schur_certificate`.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import scipy.linalg as sla
from flint import acb, acb_mat, arb, ctx, fmpq, fmpq_mat

from .exact import block, symmetric_part, to_float, to_fmpq
from .kernel import SCHUR_MARGIN, ball_endpoints, is_lyapunov_certificate, schur_certificate
from .spectrum import Mode


def _ball(lo: Fraction, hi: Fraction) -> arb:
    return arb(to_fmpq(lo)).union(arb(to_fmpq(hi)))


@dataclass(frozen=True)
class ModeCheck:
    """The verdict on one box of modes ``s = c lambda``.

    Attributes
    ----------
    mode : Mode
        The eigenvalue box of ``Lhat`` (before multiplying by ``c``).
    certified, refuted : bool
        Rigorously: every ``A - c lambda B K`` with ``lambda`` in the box is Schur / some
        eigenvalue of it has modulus above 1 for every ``lambda`` in the box.
    radius_lower, radius_upper : float
        Rigorous bounds on the spectral radius over the box (``nan`` when unknown).
    method : str
    """

    mode: Mode
    certified: bool
    refuted: bool
    radius_lower: float
    radius_upper: float
    method: str


def _real_form(re: fmpq_mat, im: fmpq_mat) -> fmpq_mat:
    """``[[re, -im], [im, re]]``: the real matrix acting as ``re + 1j im`` on ``(x, y)``."""
    return block([[re, -im], [im, re]])


def _rational(M: np.ndarray, bits: int = 40) -> fmpq_mat:
    return fmpq_mat([[to_fmpq(Fraction(float(x)).limit_denominator(2**bits)) for x in row] for row in M])


def _vertex_lyapunov(A: fmpq_mat, BK: fmpq_mat, c: Fraction, mode: Mode, margin: float) -> bool:
    centre = complex(mode.center) * float(c)
    M = to_float(A) - centre * to_float(BK)
    if np.max(np.abs(np.linalg.eigvals(M))) >= 1 - margin:
        return False
    P = sla.solve_discrete_lyapunov(M.conj().T, np.eye(M.shape[0]))  # P - M^H P M = I
    P = (P + P.conj().T) / 2
    Pr, Pi = _rational(P.real), _rational(P.imag)
    Pr = symmetric_part(Pr)
    Pi = (Pi - Pi.transpose()) * fmpq(1, 2)
    RP = _real_form(Pr, Pi)
    for re, im in mode.vertices():
        sr, si = to_fmpq(c * re), to_fmpq(c * im)
        RM = _real_form(A - sr * BK, -si * BK)
        if not is_lyapunov_certificate(RM, RP, margin):
            return False
    return True


def mode_schur(A: fmpq_mat, BK: fmpq_mat, c: Fraction, mode: Mode, margin: float = SCHUR_MARGIN) -> ModeCheck:
    """Decide rigorously whether ``A - c lambda B K`` is Schur for every ``lambda`` in the box.

    Parameters
    ----------
    A, BK : flint.fmpq_mat
        The exact ``A`` and ``B K``.
    c : Fraction
        The exact coupling gain.
    mode : Mode
        A box of eigenvalues of ``Lhat``.
    margin : float
        A radius within ``margin`` of 1 is neither certified nor refuted.
    """
    if mode.exact is not None:
        cert = schur_certificate(A - to_fmpq(c * mode.exact) * BK, margin=margin)
        return ModeCheck(mode, cert.certified, cert.refuted, cert.radius_lower, cert.radius_upper,
                         f"exact mode, {cert.method}")
    m = Fraction(margin)
    for prec in (53, 106, 212):
        with ctx.workprec(prec):
            s = acb(_ball(mode.re_lo, mode.re_hi), _ball(mode.im_lo, mode.im_hi)) * arb(to_fmpq(c))
            M = acb_mat(A) - s * acb_mat(BK)
            try:
                eig = M.eig()  # simple eigenvalues only: flint's multiple mode is unreliable
            except ValueError:
                break  # repeated eigenvalues: no precision helps; use the vertex certificate
            if not all(e.is_finite() for e in eig):
                continue
            bounds = [ball_endpoints(abs(e)) for e in eig]
            lower = max(lo for lo, _ in bounds)
            upper = max(hi for _, hi in bounds)
            certified, refuted = upper < 1 - m, lower > 1 + m
            if certified or refuted:
                return ModeCheck(mode, certified, refuted, float(lower), float(upper),
                                 f"ball arithmetic on A - c[lambda]BK at {prec} bits")
    if _vertex_lyapunov(A, BK, c, mode, margin):
        return ModeCheck(mode, True, False, float("nan"), 1.0 - margin, "vertex Lyapunov certificate (exact)")
    return ModeCheck(mode, False, False, float("nan"), float("nan"), "undecided: balls too wide, no vertex certificate")
