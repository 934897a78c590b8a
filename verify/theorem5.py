"""The parameter ranges of Theorem 5 and whether a design meets them.

Theorem 5's proof asks for ``2 / lambda_m < c < 1 / (lambda_m sqrt(2 lambda_min(T Q1^-1)))``
with ``T = K^T B^T P1 B K`` and ``theta < 1 / sqrt(2 + lambda_min(c Lhat B^T P1 B Rbar^-1))``.
Two expressions are ill-formed as printed, so every reasonable reading is checked and
reported apart:

* ``lambda_m``, "the real part of the minimum eigenvalue of Lhat": the smallest eigenvalue
  is 0, which makes ``2 / lambda_m`` infinite; the readings are the smallest real part of
  a nonzero eigenvalue (``min-real-part``) and the real part of the nonzero eigenvalue of
  smallest modulus (``min-modulus``).
* ``lambda_min(c Lhat B^T P1 B Rbar^-1)`` multiplies an N x N by an m x m matrix; the
  readings are the Kronecker product over all eigenvalues of Lhat (its smallest real
  part, 0 from the zero eigenvalue: ``kron-all``) and over the nonzero ones
  (``kron-nonzero``: ``c lambda_m lambda_min(B^T P1 B Rbar^-1)``).

``T Q1^-1`` is similar to ``Q1^-1/2 T Q1^-1/2``, which is symmetric positive
semidefinite, so its ``lambda_min`` is real; it is 0 when ``m < n``, and the upper bound
on ``c`` is then infinite. Likewise ``B^T P1 B Rbar^-1`` is similar to
``Rbar^-1/2 B^T P1 B Rbar^-1/2``, so its eigenvalues are real.

Every reading is evaluated twice: in floats (``c_ok``, ``theta_ok``, the printed bounds)
and rigorously (``c_decided``, ``theta_decided``: True, False or None for undecided).
The rigorous decisions take ``B``, ``Q1``, ``R1``, ``c``, ``theta`` as written and ``P1``,
``K`` as the binary values of their floats; ``lambda_min(T Q1^-1) >= t`` is decided as
``T - t Q1 >= 0`` and ``lambda_min(B^T P1 B Rbar^-1) >= t`` as ``B^T P1 B - t Rbar >= 0``
(exact definiteness, :mod:`verify.kernel`), and ``lambda_m`` is enclosed by the rigorous
boxes of :func:`verify.spectrum.laplacian_modes`. Only those decisions make the
``theorem-5-conditions`` check ``proved`` or ``refuted``.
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
import scipy.linalg as sla
import sympy as sp
from flint import fmpq_mat, fmpq_poly
from sympy.polys.matrices import DomainMatrix

from sim import CaseError, Design

from .exact import block_diagonal, eye, kron, submatrix, symmetric_part, to_float, to_fmpq, zeros
from .kernel import is_positive_definite_exact, is_positive_semidefinite_exact, to_fmpq_mat
from .longrun import Location
from .parametric import critical_factors, locate
from .region import Interval
from .spectrum import LaplacianModes, exact_normalized_laplacian, laplacian_modes
from .systems import design_values, resilient_loop
from .verdict import Status, Verdict

Bounds = tuple[Fraction, Fraction]


@dataclass(frozen=True)
class Theorem5Reading:
    """One reading of the ranges and what it asks of ``c`` and ``theta``.

    ``lambda_m``, ``c_range``, ``theta_bound``, ``c_ok``, ``theta_ok`` and
    ``compatible_with_schur`` are floating-point (the last from the numerical scan of
    :func:`verify.region.admissible_c`). ``c_decided`` and ``theta_decided`` are the
    rigorous decisions of ``c_ok`` and ``theta_ok`` (None: not decided), ``lambda_m_bounds``
    the proved enclosure of ``lambda_m`` and ``theta_term`` that of the term under the root
    of the theta bound, ``theta < 1 / sqrt(2 + term)`` (None if none).
    """

    name: str
    lambda_m: float
    c_range: Interval
    theta_bound: float
    c_ok: bool
    theta_ok: bool
    compatible_with_schur: bool
    c_decided: bool | None = None
    theta_decided: bool | None = None
    lambda_m_bounds: Bounds | None = None
    theta_term: Bounds | None = None

    @property
    def met_decided(self) -> bool | None:
        """Rigorously: both ranges met (True), one of them failed (False), or undecided (None)."""
        return _and(self.c_decided, self.theta_decided)


def _and(a: bool | None, b: bool | None) -> bool | None:
    if a is False or b is False:
        return False
    if a is True and b is True:
        return True
    return None


def lambda_min_bounds(T: fmpq_mat, W: fmpq_mat, name: str = "T") -> Bounds | None:
    """Proved ``lo <= lambda_min(W^-1 T) <= hi`` for symmetric ``T`` and ``W > 0`` (exact).

    ``T - lo W >= 0`` and ``T - hi W`` not positive semidefinite are checked exactly,
    around a float estimate; an exactly singular ``T >= 0`` gives ``(0, 0)``: then
    ``lambda_min = 0`` exactly. None if ``W`` is not exactly positive definite or no
    bracket is found.
    """
    if not is_positive_definite_exact(W, f"{name}: W"):
        return None
    if T.det() == 0 and is_positive_semidefinite_exact(T, name):
        return (Fraction(0), Fraction(0))
    Tf, Wf = to_float(T), to_float(W)
    try:
        est = float(np.min(sla.eigh(Tf, Wf, eigvals_only=True)))
        w_min = float(np.min(np.linalg.eigvalsh(Wf)))
    except (np.linalg.LinAlgError, ValueError):
        return None
    scale = max(abs(est), float(np.linalg.norm(Tf)) / max(w_min, 1e-300), 1e-300)
    lo = hi = None
    width = 1e-12
    while width <= 1e3 and (lo is None or hi is None):
        if lo is None:
            cand = Fraction(est - width * scale)
            if is_positive_semidefinite_exact(T - to_fmpq(cand) * W, f"{name} - t W"):
                lo = cand
        if hi is None:
            cand = Fraction(est + width * scale)
            if not is_positive_semidefinite_exact(T - to_fmpq(cand) * W, f"{name} - t W"):
                hi = cand
        width *= 10
    return None if lo is None or hi is None else (lo, hi)


def _mul(a: Bounds, b: Bounds) -> Bounds:
    prods = [x * y for x in a for y in b]
    return min(prods), max(prods)


def _lambda_m_enclosures(spectrum: LaplacianModes) -> dict[str, Bounds]:
    """Proved enclosures of both readings of ``lambda_m`` from the mode boxes."""
    modes = spectrum.modes
    out = {"min-real-part": (min(m.re_lo for m in modes), min(m.re_hi for m in modes))}

    def mod2_lo(m: Any) -> Fraction:
        re = min(max(Fraction(0), m.re_lo), m.re_hi)
        im = min(max(Fraction(0), m.im_lo), m.im_hi)
        return re * re + im * im

    def mod2_hi(m: Any) -> Fraction:
        return max(r * r + i * i for r in (m.re_lo, m.re_hi) for i in (m.im_lo, m.im_hi))

    best = min(mod2_hi(m) for m in modes)
    candidates = [m for m in modes if mod2_lo(m) <= best]
    out["min-modulus"] = (min(m.re_lo for m in candidates), max(m.re_hi for m in candidates))
    return out


@dataclass(frozen=True)
class _Exact:
    lambda_m: dict[str, Bounds] | None
    lam_t: Bounds | None
    lam_b: Bounds | None
    c: Fraction
    theta: Fraction
    detail: str


def _exact_terms(design: Design, n_eigenvalues: int | None, spectrum: LaplacianModes | None = None) -> _Exact:
    """The rigorous ingredients of every reading (see the module docstring), on ``spectrum``
    when given (then ``n_eigenvalues`` None: no float eigenvalues to count against)."""
    values = design_values(design)
    B, Q, R, c, theta = values.B, values.Q, values.R, values.c, values.theta
    P = symmetric_part(to_fmpq_mat(design.dare.P, "P1"))
    notes = []
    S = symmetric_part(B.transpose() * P * B)
    BK = values.BK
    T = symmetric_part(BK.transpose() * P * BK)
    sym = Q.transpose() == Q and R.transpose() == R
    lam_t = lambda_min_bounds(T, Q, "T") if sym else None
    lam_b = lambda_min_bounds(S, R + S, "B^T P1 B") if sym else None
    if lam_t is None or lam_b is None:
        notes.append("lambda_min(T Q1^-1) or lambda_min(B^T P1 B Rbar^-1) not bracketed exactly")
    lambda_m = None
    try:
        spectrum = spectrum or laplacian_modes(design.graph)
    except CaseError as exc:
        notes.append(f"no rigorous spectrum ({exc})")
    else:
        if (n_eigenvalues is not None and spectrum.count != n_eigenvalues) or not spectrum.modes:
            notes.append(f"the graph has {spectrum.count} nonzero eigenvalues enclosed but {n_eigenvalues} were given")
        elif not spectrum.zero_simple:
            notes.append("0 not proved a simple eigenvalue of Lhat")
        else:
            lambda_m = _lambda_m_enclosures(spectrum)
    return _Exact(lambda_m, lam_t, lam_b, c, theta, "; ".join(notes) or "every quantity enclosed rigorously")


def _decide_c(ex: _Exact, lm: Bounds | None) -> bool | None:
    """``2 / lambda_m < c < 1 / (lambda_m sqrt(2 lam_t))`` rigorously (``lambda_m > 0``)."""
    if lm is None or ex.lam_t is None or lm[0] <= 0:
        return None
    c = ex.c
    low = True if c * lm[0] > 2 else False if c * lm[1] <= 2 else None
    lt_lo, lt_hi = ex.lam_t
    if lt_hi == 0:
        high = True
    else:
        high = True if 2 * c * c * lm[1] ** 2 * lt_hi < 1 else False if 2 * c * c * lm[0] ** 2 * lt_lo >= 1 else None
    return _and(low, high)


def theta_in_range(theta: Fraction, term: Bounds | None) -> bool | None:
    """``theta < 1 / sqrt(2 + term)`` (always true when ``2 + term <= 0``), i.e. ``term < theta^-2 - 2``, rigorously
    for ``term`` enclosed in ``[lo, hi]`` (None: undecided)."""
    if term is None:
        return None
    limit = 1 / (theta * theta) - 2
    return True if term[1] < limit else False if term[0] >= limit else None


def theorem5_readings(design: Design, lhat_eigenvalues: np.ndarray | None, admissible: tuple[Interval, ...],
                      spectrum: LaplacianModes | None = None) -> list[Theorem5Reading]:
    """Evaluate every reading on the design, in floats and rigorously.

    Parameters
    ----------
    design : Design
        A DARE design with a compensator. Its graph must be the one whose nonzero
        eigenvalues are ``lhat_eigenvalues`` (a leader's augmented graph for the pinned
        Laplacian); otherwise the rigorous decisions stay None.
    lhat_eigenvalues : numpy.ndarray or None
        The nonzero eigenvalues of the (pinned) Laplacian, floats for the printed values:
        :func:`verify.spectrum.nonzero_eigenvalues` of the graph (the zero removed exactly).
        None on a network too large for them: then ``spectrum`` is required, and the float
        ``lambda_m`` are the midpoints of its rigorous enclosures (the box centres where
        there are none).
    admissible : tuple of Interval
        The ``c`` for which every ``A - c lambda_i BK`` is Schur (Lemma 3's condition).
    spectrum : LaplacianModes, optional
        :func:`verify.spectrum.laplacian_modes` of the design's graph when already computed
        (else it is computed here).
    """
    if design.dare is None or design.compensator is None:
        raise ValueError("Theorem 5's ranges need a DARE design (Q, R) and a compensator")
    B, P, Q, R = design.model.B, design.dare.P, design.dare.Q, design.dare.R
    K, c, theta = design.K, design.c, design.compensator.theta
    T = K.T @ B.T @ P @ B @ K
    L = np.linalg.cholesky(Q)
    Linv = np.linalg.inv(L)
    lam_t = max(float(np.min(np.linalg.eigvalsh(Linv @ T @ Linv.T))), 0.0)
    rbar = R + B.T @ P @ B
    lam_b = float(np.min(np.real(np.linalg.eigvals(B.T @ P @ B @ np.linalg.inv(rbar)))))
    if lhat_eigenvalues is None and spectrum is None:
        raise ValueError("lhat_eigenvalues is None; expected the float eigenvalues or a spectrum to read them from")
    given = lhat_eigenvalues is not None
    lams = np.asarray(lhat_eigenvalues if given else [m.center for m in spectrum.modes], dtype=complex)
    lambda_m = {
        "min-real-part": float(np.min(lams.real)),
        "min-modulus": float(lams[np.argmin(np.abs(lams))].real),
    }
    ex = _exact_terms(design, lams.size if given else None, spectrum)
    if not given and ex.lambda_m is not None:
        lambda_m = {name: float((lo + hi) / 2) for name, (lo, hi) in ex.lambda_m.items()}
    theta_terms = {"kron-all": min(0.0, c * lambda_m["min-real-part"] * lam_b), "kron-nonzero": None}
    readings = []
    for lm_name, lm in lambda_m.items():
        low = 2.0 / lm
        high = float("inf") if lam_t == 0.0 else 1.0 / (lm * np.sqrt(2.0 * lam_t))
        lm_x = None if ex.lambda_m is None else ex.lambda_m[lm_name]
        c_dec = _decide_c(ex, lm_x)
        for th_name, term in theta_terms.items():
            term = c * lm * lam_b if term is None else term
            bound = 1.0 / np.sqrt(2.0 + term) if 2.0 + term > 0 else float("inf")
            compatible = any(max(low, iv.low) < min(high, iv.high) for iv in admissible)
            term_x = None
            if ex.lam_b is not None and ex.lambda_m is not None:
                if th_name == "kron-all":
                    p = _mul((ex.c, ex.c), _mul(ex.lambda_m["min-real-part"], ex.lam_b))
                    term_x = (min(Fraction(0), p[0]), min(Fraction(0), p[1]))
                else:
                    term_x = _mul((ex.c, ex.c), _mul(lm_x, ex.lam_b))
            readings.append(
                Theorem5Reading(f"lambda_m: {lm_name}; theta: {th_name}", lm, Interval(low, high), bound,
                                low < c < high, theta < bound, compatible,
                                c_dec, theta_in_range(ex.theta, term_x), lm_x, term_x)
            )
    return readings


@dataclass(frozen=True)
class LyapunovD16:
    """The function V of (d16) on the attack-free resilient loop, with ``R2 = I``.

    ``V(z) = e^T (Q2 kron P1) e + theta^-2 d^T (R2 kron Rbar1) d`` with
    ``Q2 = c R2 Lhat``; as a quadratic form only the symmetric part of ``Q2`` counts.
    Every flag is decided exactly: ``A``, ``B``, ``K``, ``c``, ``theta``, ``R1`` as written,
    ``P1`` (and a DARE ``K``) as the binary values of their floats, ``Lhat`` as
    ``lhat_source`` says.
    """

    q2_symmetric: bool
    q2_positive_definite: bool
    v_positive_definite: bool
    v_nonincreasing: bool
    v_decreasing: bool
    lhat_source: str = ""


def _exact_lhat(design: Design, lhat: Any) -> tuple[fmpq_mat, str]:
    """``lhat`` exactly, and where it came from: the graph's Lhat from its weights as written
    (or, on a leader's augmented graph, its followers' block) when ``lhat`` is that matrix
    (exactly, for an exact ``lhat``; to within rounding, for a float one), else ``lhat`` as
    given (exact), else the binary values of the floats given."""
    exact = isinstance(lhat, fmpq_mat) or (isinstance(lhat, np.ndarray) and lhat.dtype == object)
    given = to_fmpq_mat(lhat, "lhat") if exact else None
    lf = to_float(given) if exact else np.asarray(lhat, dtype=float)
    N, g = lf.shape[0], design.graph
    if g.n in (N, N + 1) and lf.shape == (N, N):
        off = g.n - N
        cand = submatrix(exact_normalized_laplacian(g), range(off, g.n), range(off, g.n))
        if (cand == given if exact else
                np.allclose(to_float(cand), lf, rtol=0, atol=1e-12 * max(1.0, float(np.abs(lf).max())))):
            what = "the graph's" if off == 0 else "the followers' block of the augmented graph's"
            return cand, f"exact: {what} Lhat from the edge weights as written"
    if exact:
        return given, "exact, as given"
    return to_fmpq_mat(lf, "lhat"), "the binary values of the float Lhat given"


def lyapunov_d16(design: Design, lhat: Any) -> LyapunovD16:
    """Evaluate (d16) exactly on the attack-free loop ``z+ = M z`` of :func:`verify.systems.resilient_loop`.

    ``lhat`` is the loop's Laplacian, exact or in floats (then its exact counterpart is
    taken from the design's graph when they match, see :class:`LyapunovD16`).
    """
    if design.dare is None or design.compensator is None:
        raise ValueError("(d16) needs a DARE design (Q, R) and a compensator")
    Lx, source = _exact_lhat(design, lhat)
    values = design_values(design)
    P = symmetric_part(to_fmpq_mat(design.dare.P, "P1"))
    N = Lx.nrows()
    q2 = to_fmpq(values.c) * Lx
    rbar = symmetric_part(values.R + values.B.transpose() * P * values.B)
    theta = to_fmpq(values.theta)
    W = block_diagonal([kron(symmetric_part(q2), P), kron(eye(N), rbar) / (theta * theta)])
    M = resilient_loop(design, Lx).M
    drop = W - M.transpose() * W * M
    symmetric = q2.transpose() == q2
    return LyapunovD16(
        q2_symmetric=symmetric,
        q2_positive_definite=symmetric and is_positive_definite_exact(q2, "Q2"),
        v_positive_definite=is_positive_definite_exact(W, "V"),
        v_nonincreasing=is_positive_semidefinite_exact(drop, "V - V(M .)"),
        v_decreasing=is_positive_definite_exact(drop, "V - V(M .)"),
        lhat_source=source,
    )


def _word(x: bool | None) -> str | None:
    return None if x is None else ("met" if x else "failed")


def theorem5_verdict(
    design: Design, lhat_eigenvalues: np.ndarray | None, admissible: tuple[Interval, ...], lhat: Any = None,
    spectrum: LaplacianModes | None = None,
) -> Verdict:
    """The ``theorem-5-conditions`` check.

    ``vacuous`` when, under every reading, no ``c`` meets both the range of Theorem 5 and
    the Schur condition of Lemma 3 for this model and graph (the admissible ``c`` come
    from the numerical scan of :func:`verify.region.admissible_c`). Otherwise, by the
    rigorous decisions of :func:`theorem5_readings`: ``proved`` when the design's ``c`` and
    ``theta`` meet the ranges under every reading, ``refuted`` when under none. When the
    rigorous decisions leave a reading open: ``holds`` if the floats say every reading is
    met (not a proof), ``inconclusive`` otherwise, also when the readings disagree.
    With ``lhat`` (the loop's Laplacian, exact or in floats), the evidence also says whether the Lyapunov
    function (d16) is positive definite and decreasing on this design (:func:`lyapunov_d16`).
    ``lhat_eigenvalues`` and ``spectrum`` are as in :func:`theorem5_readings`: on a large
    network the eigenvalues are None and every ``lambda_m`` comes from the rigorous boxes.
    """
    readings = theorem5_readings(design, lhat_eigenvalues, admissible, spectrum)
    met = [r.c_ok and r.theta_ok for r in readings]
    decided = [r.met_decided for r in readings]
    evidence: dict[str, Any] = {
        "readings": [
            {
                "reading": r.name,
                "lambda_m": r.lambda_m,
                "lambda_m_bounds": None if r.lambda_m_bounds is None else [float(x) for x in r.lambda_m_bounds],
                "c_range": [r.c_range.low, r.c_range.high],
                "theta_bound": r.theta_bound,
                "c_ok": r.c_ok,
                "theta_ok": r.theta_ok,
                "c_rigorous": _word(r.c_decided),
                "theta_rigorous": _word(r.theta_decided),
                "range_meets_schur_condition": r.compatible_with_schur,
            }
            for r in readings
        ],
        "c": design.c,
        "theta": design.compensator.theta,
        "admissible_c_schur": [[iv.low, iv.high] for iv in admissible],
        "exactness": "c_ok, theta_ok, c_range, theta_bound: floats; c_rigorous, theta_rigorous: exact definiteness "
                     "checks and rigorous eigenvalue boxes (B, Q1, R1, c, theta as written; P1, K as their binary "
                     "floats); range_meets_schur_condition: numerical scan",
    }
    if lhat is not None:
        evidence["lyapunov_d16_with_R2_identity"] = dataclasses.asdict(lyapunov_d16(design, lhat))
    c, theta = design.c, design.compensator.theta
    if not any(r.compatible_with_schur for r in readings):
        status = Status.VACUOUS
        summary = (
            "Under every reading, no c satisfies both Theorem 5's range and the Schur condition of Lemma 3 "
            "on this model and graph (numerical scan of the Schur condition): the theorem's hypotheses cannot hold here."
        )
    elif all(d is True for d in decided):
        status = Status.PROVED
        summary = f"c = {c:g} and theta = {theta:g} meet Theorem 5's ranges under every reading (decided exactly)."
    elif all(d is False for d in decided):
        worst = readings[0]
        status = Status.REFUTED
        summary = (
            f"c = {c:g}, theta = {theta:g} meet Theorem 5's ranges under no reading, decided exactly "
            f"(e.g. {worst.name}: c in ({worst.c_range.low:.4g}, {worst.c_range.high:.4g}), theta < {worst.theta_bound:.4g})."
        )
    elif any(d is True for d in decided) and any(d is False for d in decided):
        status = Status.INCONCLUSIVE
        summary = "The readings of Theorem 5's ranges disagree on this design (decided exactly); each is in the evidence."
    elif all(met):
        status = Status.HOLDS
        summary = (f"c = {c:g} and theta = {theta:g} meet Theorem 5's ranges under every reading in floating point; "
                   "some comparisons could not be decided exactly, so this is not a proof.")
    else:
        status = Status.INCONCLUSIVE
        summary = ("Theorem 5's ranges could not be decided exactly under every reading; the floating-point "
                   "comparisons are in the evidence.")
    return Verdict(status, "theorem-5-conditions", "check", summary, evidence, cases=len(readings),
                   tolerance={"comparison": "exact (strict inequalities as printed) where decided; floats otherwise"})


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
            order, amp = a - b, None
            if order == 0:
                lead = _coefficients(D2)[b] * phi.derivative()
                sizes = [_amplitude(Y, a, lead, complex(z)) for z in np.roots([complex(c) for c in reversed(phi.coeffs())])]
                amp = None if None in sizes else max(sizes)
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
        a, b = _order(Y, None), _order([den], None)
        orders.append(None if a is None else a - b)
        schur.append(_limit_schur(den))
        amps.append(_amplitude(Y, a, _coefficients(den)[b], z) if orders[-1] == 0 else None)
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
    order = None if a is None else a - _order([den], None)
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
