"""Schur stability of an affine pencil ``M(lambda) = M0 + lambda M1`` for every ``lambda`` in a box.

The pencil is a :class:`Pencil` of exact rational matrices; for the eigenvalues ``lambda``
of ``Lhat`` in a :class:`~verify.spectrum.Mode` it decides whether ``M(lambda)`` is Schur.
Two pencils are used: the Laplacian modes ``A - c lambda B K`` of the ``consensus`` check
(:meth:`Pencil.laplacian_mode`, behind :func:`mode_schur`), and the blocks
``[[A - c lambda B K, -B], [theta c lambda K, theta I]]`` of the resilient loop
(:func:`verify.systems.resilient_pencil`). A loop ``I kron M0 + Lhat kron M1`` is, by a
Schur triangularization ``Lhat = U T U^H``, similar to a block triangular matrix with the
diagonal blocks ``M(lambda_i)``, so its spectrum is the union of theirs.

Two rigorous methods, both exact on the design's matrices (floats taken as their binary
values, decimals from a case file as the decimals they spell):

* ball arithmetic: the box becomes a complex ball ``[lambda]`` and flint encloses the
  eigenvalues of ``M0 + [lambda] M1`` for every ``lambda`` in it (``acb_mat.eig``); every
  ``|z| < 1`` certifies the mode, some ``|z| > 1`` refutes it;
* a vertex Lyapunov certificate: ``[[P, M(lambda)^H P], [P M(lambda), P]] > 0`` is affine
  in ``lambda``, so a Hermitian ``P`` (proposed from the box centre) that passes the
  kernel's exact check at the box corners holds on the whole box. This covers defective
  eigenvalues, where the balls fail.

A mode whose eigenvalue is an exact rational (a one-agent block) is a real rational
matrix and goes straight to :func:`verify.kernel.schur_certificate`.

Two shapes of many modes at once (:attr:`verify.spectrum.Mode.shape`) are cut into pieces,
each a rational box decided by ball arithmetic (with the Schur-Cohn test on the
characteristic polynomial in balls where ``acb_mat.eig`` cannot isolate eigenvalues):

* a :class:`~verify.enclosure.Disc` holding eigenvalues (cut by a vertical line or not):
  ``lambda -> rho(M0 + lambda M1)`` is subharmonic, as is the spectral radius of every
  analytic matrix function, here an affine one (Vesentini, Boll. Un. Mat. Ital. 1968;
  Aupetit, A Primer on Spectral Theory, Thm. 3.4.7), so its maximum over the closed (cut)
  disc is attained on the boundary, and certifying boxes that cover the boundary certifies
  the whole disc. As ``M0``, ``M1`` are real and the disc is symmetric under conjugation,
  ``rho`` at ``conj(lambda)`` is ``rho`` at ``lambda``, and the upper half boundary
  suffices. Where the boundary leaves the Schur region, the upper half disc is covered by
  boxes instead, each certified or proved free of eigenvalues by scaled diagonal dominance
  of ``Lhat[S, S] - z I`` (:meth:`verify.enclosure.BlockMatrix.excludes`). A disc is never
  refuted (it holds eigenvalues somewhere, not at a known point);
* a :class:`~verify.enclosure.CircleArc` of known eigenvalues: boxes over sub-arcs, halved
  down to one eigenvalue where needed; a box rigorously outside the Schur region refutes,
  since it holds an eigenvalue. Conjugate eigenvalues are checked once.

Pieces are cut where the box is undecided, up to :data:`MAX_PIECES` boxes per mode.
"""

from __future__ import annotations

import dataclasses
import heapq
import math
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import scipy.linalg as sla
from flint import acb, acb_mat, arb, ctx, fmpq, fmpq_mat

from .enclosure import Box, CircleArc, Disc, circle_box
from .exact import block, symmetric_part, to_float, to_fmpq
from .kernel import SCHUR_MARGIN, ball_endpoints, is_lyapunov_certificate, schur_certificate
from .spectrum import Mode

#: Most boxes one disc or arc of modes is cut into before it is left undecided.
MAX_PIECES = 4096
#: The upper half circle of a disc starts in this many pieces.
DISC_START_PIECES = 16
#: Narrowest piece of a disc's boundary (in units of pi), and narrowest box of a cover.
MIN_DISC_PIECE = Fraction(1, 2**40)


def _ball(lo: Fraction, hi: Fraction) -> arb:
    return arb(to_fmpq(lo)).union(arb(to_fmpq(hi)))


@dataclass(frozen=True, eq=False)
class Pencil:
    """The affine matrix function ``lambda -> M0 + lambda M1``, exactly.

    Attributes
    ----------
    M0, M1 : fmpq_mat
        Real rational square matrices of one size.
    name : str
        The pencil at a ball ``[lambda]`` in the methods' words.
    where : str
        The pencil at a point, in the methods' words.
    """

    M0: fmpq_mat
    M1: fmpq_mat
    name: str = "M0 + [lambda] M1"
    where: str = "M0 + lambda M1"

    @classmethod
    def laplacian_mode(cls, A: fmpq_mat, BK: fmpq_mat, c: Fraction) -> Pencil:
        """The pencil ``A - c lambda B K`` of the ``consensus`` check (``M0 = A``, ``M1 = -c B K``)."""
        return cls(A, -to_fmpq(c) * BK, "A - c[lambda]BK", "A - c lambda B K")

    def at(self, lam: Fraction) -> fmpq_mat:
        """``M0 + lam M1`` at a rational ``lam``, exactly."""
        return self.M0 + to_fmpq(lam) * self.M1

    def ball(self, lam: acb) -> acb_mat:
        """``M0 + [lam] M1`` for a complex ball ``[lam]``, at the current precision."""
        return acb_mat(self.M0) + lam * acb_mat(self.M1)

    def real_form(self, re: Fraction, im: Fraction) -> fmpq_mat:
        """The real matrix acting as ``M0 + (re + 1j im) M1`` on ``(x, y)``, exactly."""
        return _real_form(self.at(re), to_fmpq(im) * self.M1)

    def floats(self) -> tuple[np.ndarray, np.ndarray]:
        """``(M0, M1)`` rounded to floats (for proposals only)."""
        return to_float(self.M0), to_float(self.M1)


@dataclass(frozen=True)
class ModeCheck:
    """The verdict on one box of modes ``lambda`` of a :class:`Pencil`.

    Attributes
    ----------
    mode : Mode
        The eigenvalue box of ``Lhat`` (for the Laplacian modes: before multiplying by ``c``).
    certified, refuted : bool
        Rigorously: every ``M0 + lambda M1`` with ``lambda`` in the box is Schur / some
        eigenvalue of it has modulus above 1 for every ``lambda`` in the box.
    radius_lower, radius_upper : float
        Rigorous bounds on the spectral radius over the box (``nan`` when unknown); for a
        refuted arc, over the piece that refuted it; for a certified disc or arc, the
        largest upper bound over its pieces.
    method : str
    witness : Mode or None
        For a mode cut into pieces and refuted: the piece (a box holding eigenvalues of
        ``Lhat``) on which ``M0 + lambda M1`` is rigorously not Schur.
    pieces : int
        Boxes decided.
    """

    mode: Mode
    certified: bool
    refuted: bool
    radius_lower: float
    radius_upper: float
    method: str
    witness: Mode | None = None
    pieces: int = 1


def _real_form(re: fmpq_mat, im: fmpq_mat) -> fmpq_mat:
    """``[[re, -im], [im, re]]``: the real matrix acting as ``re + 1j im`` on ``(x, y)``."""
    return block([[re, -im], [im, re]])


def _rational(M: np.ndarray, bits: int = 40) -> fmpq_mat:
    return fmpq_mat([[to_fmpq(Fraction(float(x)).limit_denominator(2**bits)) for x in row] for row in M])


def _vertex_lyapunov(pencil: Pencil, mode: Mode, margin: float) -> bool:
    M0f, M1f = pencil.floats()
    M = M0f + complex(mode.center) * M1f
    if np.max(np.abs(np.linalg.eigvals(M))) >= 1 - margin:
        return False
    P = sla.solve_discrete_lyapunov(M.conj().T, np.eye(M.shape[0]))  # P - M^H P M = I
    P = (P + P.conj().T) / 2
    Pr, Pi = _rational(P.real), _rational(P.imag)
    Pr = symmetric_part(Pr)
    Pi = (Pi - Pi.transpose()) * fmpq(1, 2)
    RP = _real_form(Pr, Pi)
    for re, im in mode.vertices():
        if not is_lyapunov_certificate(pencil.real_form(re, im), RP, margin):
            return False
    return True


@dataclass(frozen=True)
class _Piece:
    """The decision on one box: rigorous bounds on ``rho`` over it (``None`` if unknown)."""

    certified: bool
    refuted: bool
    lower: Fraction | None
    upper: Fraction | None

    def certified_upper(self) -> Fraction | None:
        """The proved bound ``rho < upper`` when the box is certified; None otherwise."""
        return self.upper if self.certified else None


def _schur_cohn(M: acb_mat, radius: Fraction) -> bool:
    """Proved: every eigenvalue of every matrix in the ball matrix ``M`` has modulus < ``radius``.

    Schur-Cohn on ``p(z) = det(z I - M)`` scaled to ``p(radius z)``: with ``|a_0| < |a_n|``,
    ``p`` has all its roots in the open unit disc iff ``(conj(a_n) p(z) - a_0 p*(z)) / z``
    has (Rouche on ``|z| = 1``, where ``|p*| = |p|``); with ``|a_0| >= |a_n|`` it has not.
    Every comparison is a certain ball comparison, so multiple eigenvalues are no obstacle.
    """
    r = arb(to_fmpq(radius))
    a = [x * r**k for k, x in enumerate(M.charpoly().coeffs())]
    while len(a) > 1:
        a0, an = a[0], a[-1]
        if not abs(a0) < abs(an):
            return False
        n = len(a) - 1
        a = [an.conjugate() * a[k] - a0 * a[n - k].conjugate() for k in range(1, n + 1)]
    return True


def _decide_piece(pencil: Pencil, box_at: Callable[[int], Box], m: Fraction, precisions: tuple[int, ...]) -> _Piece:
    """Ball arithmetic on ``M0 + [lambda] M1`` over one box, at rising precisions."""
    lower = upper = None
    for prec in precisions:
        with ctx.workprec(prec):
            box = box_at(prec)
            M = pencil.ball(acb(_ball(box.re_lo, box.re_hi), _ball(box.im_lo, box.im_hi)))
            try:
                eig = M.eig()
            except ValueError:
                eig = None
            if eig is not None and all(e.is_finite() for e in eig):
                bounds = [ball_endpoints(abs(e)) for e in eig]
                lower, upper = max(lo for lo, _ in bounds), max(hi for _, hi in bounds)
                if upper < 1 - m or lower > 1 + m:
                    return _Piece(upper < 1 - m, lower > 1 + m, lower, upper)
            elif _schur_cohn(M, 1 - m):
                return _Piece(True, False, None, 1 - m)
    return _Piece(False, False, lower, upper)


@dataclass(frozen=True)
class _Edge:
    """A piece of the upper half boundary of a (cut) disc: the arc ``centre + radius
    exp(i pi q)`` for ``lo <= q <= hi``, or, with ``segment``, the cut ``Re z = re_max``
    for ``lo <= Im z <= hi``."""

    disc: Disc
    lo: Fraction
    hi: Fraction
    segment: bool

    def box(self, prec: int) -> Box:
        if self.segment:
            assert self.disc.re_max is not None, "a segment is the cut of a cut disc"
            return Box(self.disc.re_max, self.disc.re_max, self.lo, self.hi)
        return circle_box(self.disc.centre, self.disc.radius, self.lo, self.hi, prec)

    def halves(self) -> tuple[_Edge, _Edge]:
        mid = (self.lo + self.hi) / 2
        return _Edge(self.disc, self.lo, mid, self.segment), _Edge(self.disc, mid, self.hi, self.segment)

    def where(self) -> str:
        d, t = self.disc, (self.lo + self.hi) / 2
        z = (complex(float(d.re_max or 0), float(t)) if self.segment  # a segment's disc is cut at re_max
             else float(d.centre) + float(d.radius) * complex(math.cos(math.pi * t), math.sin(math.pi * t)))
        return f"{z.real:.6g}{z.imag:+.6g}j"


def _cut_angle(disc: Disc) -> Fraction:
    """A rational ``q0`` with ``centre + radius cos(pi q0) >= re_max`` (so the arc
    ``q0 <= q <= 1`` holds the part of the upper half circle left of the cut), from the float
    ``arccos``, checked in arb; 0 (the whole half circle) when the check fails."""
    assert disc.re_max is not None, "only a cut disc has a cut angle"
    kappa = (disc.re_max - disc.centre) / disc.radius
    q0 = Fraction(math.acos(max(-1.0, min(1.0, float(kappa)))) / math.pi).limit_denominator(2**40) - Fraction(1, 2**40)
    if q0 <= 0:
        return Fraction(0)
    lo, _ = ball_endpoints(arb.cos_pi_fmpq(fmpq(q0.numerator, q0.denominator)))
    return q0 if lo >= kappa else Fraction(0)


def _disc_edges(disc: Disc) -> list[_Edge]:
    """Pieces covering the upper half of the boundary of the (cut) disc."""
    if disc.re_max is None:
        return [_Edge(disc, Fraction(k, DISC_START_PIECES), Fraction(k + 1, DISC_START_PIECES), False)
                for k in range(DISC_START_PIECES)]
    q0, height = _cut_angle(disc), disc.cut_height
    arc = [_Edge(disc, q0 + (1 - q0) * Fraction(k, DISC_START_PIECES), q0 + (1 - q0) * Fraction(k + 1, DISC_START_PIECES),
                 False) for k in range(DISC_START_PIECES)]
    cut = [_Edge(disc, height * Fraction(k, DISC_START_PIECES), height * Fraction(k + 1, DISC_START_PIECES), True)
           for k in range(DISC_START_PIECES)]
    return arc + cut


def _disc_schur(pencil: Pencil, mode: Mode, disc: Disc, m: Fraction) -> ModeCheck:
    """Certify ``M0 + lambda M1`` Schur on the whole (cut) disc from its upper half boundary."""
    edges = _disc_edges(disc)
    done, upper = 0, Fraction(0)
    shape = f"Perron disc |lambda - {float(disc.centre):.6g}| <= {float(disc.radius):.6g}" + (
        "" if disc.re_max is None else f", Re lambda <= {float(disc.re_max):.6g}")
    while edges:
        edge = edges.pop()
        piece = _decide_piece(pencil, edge.box, m, (53,))
        done += 1
        if (bound := piece.certified_upper()) is not None:
            upper = max(upper, bound)
            continue
        blocked = piece.refuted or (piece.lower is not None and piece.lower >= 1 - m)
        if blocked or edge.hi - edge.lo < 2 * MIN_DISC_PIECE or done + len(edges) + 2 > MAX_PIECES:
            why = (f"reaches where {pencil.where} is not Schur" if blocked
                   else f"is not certified within {MAX_PIECES} boxes")
            return ModeCheck(mode, False, False, float("nan"), float("nan"),
                             f"undecided: the {shape} {why} (boundary box near lambda = {edge.where()})", pieces=done)
        edges += edge.halves()
    return ModeCheck(mode, True, False, float("nan"), float(upper),
                     f"{shape}: {done} boxes on its boundary by ball arithmetic (rho is subharmonic)", pieces=done)


def _cover_schur(pencil: Pencil, mode: Mode, disc: Disc, m: Fraction) -> ModeCheck | None:
    """Certify every eigenvalue in the (cut) disc by covering its upper half with boxes,
    each certified Schur by ball arithmetic or proved free of eigenvalues
    (:meth:`verify.enclosure.BlockMatrix.excludes`); quadrisected where neither. An
    eigenvalue in the lower half has its conjugate, with the same ``rho``, in the upper.
    None when the block has no float form for exclusion tests."""
    if disc.block is None:
        return None
    boxes = [Box(mode.re_lo, mode.re_hi, Fraction(0), mode.im_hi)]
    done = excluded = 0
    upper = Fraction(0)
    while boxes:
        box = boxes.pop()
        if not disc.meets(box):
            continue
        piece = _decide_piece(pencil, lambda _: box, m, (53,))  # called at once, on this box
        done += 1
        if (bound := piece.certified_upper()) is not None:
            upper = max(upper, bound)
            continue
        if disc.block.excludes(box):
            excluded += 1
            continue
        if done + len(boxes) + 4 > MAX_PIECES or box.re_hi - box.re_lo < MIN_DISC_PIECE:
            z = complex(float((box.re_lo + box.re_hi) / 2), float((box.im_lo + box.im_hi) / 2))
            return ModeCheck(mode, False, False, float("nan"), float("nan"),
                             f"undecided: no cover of the Perron disc by boxes certified Schur or free of eigenvalues "
                             f"(a box near lambda = {z.real:.6g}{z.imag:+.6g}j is neither)", pieces=done)
        re, im = (box.re_lo + box.re_hi) / 2, (box.im_lo + box.im_hi) / 2
        boxes += [Box(box.re_lo, re, box.im_lo, im), Box(re, box.re_hi, box.im_lo, im),
                  Box(box.re_lo, re, im, box.im_hi), Box(re, box.re_hi, im, box.im_hi)]
    return ModeCheck(mode, True, False, float("nan"), float(upper),
                     f"Perron disc covered by {done} boxes: {done - excluded} certified by ball arithmetic, "
                     f"{excluded} proved free of eigenvalues (scaled diagonal dominance)", pieces=done)


def _arc_mode(mode: Mode, arc: CircleArc, box: Box) -> Mode:
    return Mode(box.re_lo, box.re_hi, box.im_lo, box.im_hi, arc.count, None, mode.agents, arc)


def _arc_schur(pencil: Pencil, mode: Mode, arc: CircleArc, m: Fraction) -> ModeCheck:
    """Decide every eigenvalue of the arc: certified if every piece is, refuted by one piece.

    Pieces are taken largest float spectral radius (at their middle eigenvalue) first, so
    that a refutation, if any, is found early and near the worst eigenvalue.
    """
    M0f, M1f = pencil.floats()

    def estimate(part: CircleArc) -> float:
        j = (part.first + part.last) // 2
        z = float(arc.centre) - float(arc.radius) * np.exp(2j * np.pi * j / arc.size)
        return float(np.max(np.abs(np.linalg.eigvals(M0f + z * M1f))))

    queue = [(-estimate(part), k, part) for k, part in enumerate(arc.canonical())]
    heapq.heapify(queue)
    done, upper, undecided, serial = 0, Fraction(0), 0, len(queue)
    while queue:
        _, _, part = heapq.heappop(queue)
        single = part.count == 1
        piece = _decide_piece(pencil, part.box, m, (53, 106, 212) if single else (53,))
        done += 1
        if (bound := piece.certified_upper()) is not None:
            upper = max(upper, bound)
        elif piece.refuted and piece.lower is not None and piece.upper is not None:  # refuted: both bounds
            return ModeCheck(mode, False, True, float(piece.lower), float(piece.upper),
                             f"closed-form eigenvalues, refuted on a box of {part.count} of them by ball arithmetic",
                             witness=_arc_mode(mode, part, part.box()), pieces=done)
        elif single or done + len(queue) + 2 > MAX_PIECES:
            undecided += part.count
        else:
            for half in part.halves():
                serial += 1
                heapq.heappush(queue, (-estimate(half), serial, half))
    if undecided:
        return ModeCheck(mode, False, False, float("nan"), float("nan"),
                         f"undecided: {undecided} closed-form eigenvalues (or their conjugates) neither certified "
                         f"nor refuted ({done} boxes)", pieces=done)
    return ModeCheck(mode, True, False, float("nan"), float(upper),
                     f"closed-form eigenvalues, {done} arc boxes by ball arithmetic", pieces=done)


def mode_schur(A: fmpq_mat, BK: fmpq_mat, c: Fraction, mode: Mode, margin: float = SCHUR_MARGIN) -> ModeCheck:
    """Decide rigorously whether ``A - c lambda B K`` is Schur for every ``lambda`` in the box.

    :func:`pencil_schur` on :meth:`Pencil.laplacian_mode`.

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
    return pencil_schur(Pencil.laplacian_mode(A, BK, c), mode, margin)


def pencil_schur(pencil: Pencil, mode: Mode, margin: float = SCHUR_MARGIN) -> ModeCheck:
    """Decide rigorously whether ``M0 + lambda M1`` is Schur for every ``lambda`` in the box.

    A mode with a :attr:`~verify.spectrum.Mode.shape` is decided on it (see the module
    docstring): an arc piece by piece; a disc after the balls on its box and before the
    vertex certificate of its box.

    Parameters
    ----------
    pencil : Pencil
        The exact ``M0``, ``M1``.
    mode : Mode
        A box of eigenvalues of ``Lhat``; an exact one (e.g. ``lambda = 0``) is decided on
        the rational matrix ``M0 + lambda M1`` by :func:`verify.kernel.schur_certificate`.
    margin : float
        A radius within ``margin`` of 1 is neither certified nor refuted.

    Returns
    -------
    ModeCheck
        Certified, refuted (with a witness piece for an arc), or neither, with the method.
    """
    if mode.exact is not None:
        cert = schur_certificate(pencil.at(mode.exact), margin=margin)
        return ModeCheck(mode, cert.certified, cert.refuted, cert.radius_lower, cert.radius_upper,
                         f"exact mode, {cert.method}")
    m = Fraction(margin)
    if isinstance(mode.shape, CircleArc):
        return _arc_schur(pencil, mode, mode.shape, m)
    for prec in (53, 106, 212):
        with ctx.workprec(prec):
            M = pencil.ball(acb(_ball(mode.re_lo, mode.re_hi), _ball(mode.im_lo, mode.im_hi)))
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
                                 f"ball arithmetic on {pencil.name} at {prec} bits")
    disc = _disc_schur(pencil, mode, mode.shape, m) if isinstance(mode.shape, Disc) else None
    if disc is not None and disc.certified:
        return disc
    cover = _cover_schur(pencil, mode, mode.shape, m) if disc is not None and isinstance(mode.shape, Disc) else None
    if cover is not None and cover.certified:
        return cover
    if _vertex_lyapunov(pencil, mode, margin):
        return ModeCheck(mode, True, False, float("nan"), 1.0 - margin, "vertex Lyapunov certificate (exact)")
    if disc is not None:
        return dataclasses.replace(disc, method=disc.method + ("" if cover is None else "; " + cover.method.removeprefix("undecided: ")),
                                   pieces=disc.pieces + (0 if cover is None else cover.pieces))
    return ModeCheck(mode, False, False, float("nan"), float("nan"), "undecided: balls too wide, no vertex certificate")
