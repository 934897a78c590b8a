"""The parameter ranges of Theorem 5, whether a design meets them, and the ``theorem-5-conditions`` check.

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
(exact definiteness, :mod:`verify.kernel`; :func:`verify.region.lambda_min_bounds`), and
``lambda_m`` is enclosed by the rigorous boxes of :func:`verify.spectrum.laplacian_modes`. Only
those decisions make the ``theorem-5-conditions`` check ``proved`` or ``refuted``.

This module is the paper's hook into ``certify`` (:attr:`theorems.registry.Paper.design_checks`):
:func:`design_checks` gives the ``theorem-5-conditions`` verdict of a design after the
paper-free checks of :func:`verify.certify.certify` (the package's ``CHECK_ADVICE`` says what
to change when it fails, :attr:`theorems.registry.Paper.check_advice`). The Lyapunov function (d16)
of the proof (:func:`lyapunov_d16`) is decided here too.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq_mat

from sim import CaseError, Design
from verify.certify import CheckedDesign, too_large
from verify.exact import block_diagonal, eye, kron, submatrix, symmetric_part, to_float, to_fmpq
from verify.kernel import is_positive_definite_exact, is_positive_semidefinite_exact, to_fmpq_mat
from verify.region import Interval, admissible_c, lambda_min_bounds
from verify.spectrum import LaplacianModes, exact_normalized_laplacian, laplacian_modes, nonzero_eigenvalues
from verify.systems import design_values, loop_laplacian, resilient_loop
from verify.verdict import Status, Verdict

#: The id of this paper's design check (after ``compensator``, before ``hinf`` in ``certify``'s output).
CHECK_ID = "theorem-5-conditions"
#: Most agents (leader included) for which ``theorem-5-conditions`` reads the dense
#: eigenvalues of ``Lhat``; past it, the rigorous mode boxes (up to
#: :data:`verify.certify.MAX_SPECTRUM_AGENTS`).
MAX_DENSE_CHECK_AGENTS = 100
#: Largest magnitude of an entry of ``B``, ``K``, ``Q1``, ``R1``, ``P1`` for the float bounds of
#: ``theorem-5-conditions`` (products of up to five of them, e.g. ``K^T B^T P1 B K``, must stay
#: finite in floats); past it the check ends ``inconclusive`` at once, naming the entry.
MAX_FLOAT_MAGNITUDE = 1e50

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
    return Verdict(status, CHECK_ID, "check", summary, evidence, cases=len(readings),
                   tolerance={"comparison": "exact (strict inequalities as printed) where decided; floats otherwise"})


def float_range_problem(design: Design) -> str | None:
    """The first entry of ``B``, ``K``, ``Q1``, ``R1`` or scipy's ``P1`` (floats) whose magnitude
    exceeds :data:`MAX_FLOAT_MAGNITUDE`, in words, or None when all are within it."""
    dare = design.dare
    named = [("agents.B", design.model.B), ("gain.K (from the DARE)", design.K)]
    if dare is not None:
        named += [("gain.Q", dare.Q), ("gain.R", dare.R), ("P1 (scipy)", dare.P)]
    for field, X in named:
        big = np.argwhere(~(np.abs(np.asarray(X, dtype=float)) <= MAX_FLOAT_MAGNITUDE))
        if big.size:
            i, j = big[0]
            return (f"{field}[{i + 1}][{j + 1}] is {float(X[i, j]):.3g}; expected a magnitude at most "
                    f"{MAX_FLOAT_MAGNITUDE:g}, where the float bounds of this check stay finite")
    return None


def design_checks(checked: CheckedDesign) -> list[Verdict]:
    """The paper's design checks in ``certify`` (:attr:`theorems.registry.Paper.design_checks`):
    ``theorem-5-conditions`` for a design with a ``[compensator]``, none otherwise.

    ``vacuous`` for a design that gives ``K`` directly (Theorem 5 assumes K from (d7)-(d8)).
    On a network of more than :data:`MAX_DENSE_CHECK_AGENTS` agents ``lambda_m`` is read
    from the rigorous boxes of :func:`verify.spectrum.laplacian_modes` (their centres for
    the floats) instead of the dense eigenvalues; without those boxes (past
    :data:`verify.certify.MAX_SPECTRUM_AGENTS`) the check is ``inconclusive``, and so it is
    at once when an entry passes :data:`MAX_FLOAT_MAGNITUDE` (:func:`float_range_problem`).
    """
    case, design, spectrum = checked.case, checked.design, checked.spectrum
    if design.compensator is None:
        return []
    if design.dare is None:
        return [Verdict(Status.VACUOUS, CHECK_ID, "check",
                        "Theorem 5 assumes K from (d7)-(d8); this design gives K directly, so its ranges say nothing here.",
                        {}, cases=0)]
    graph = design.graph
    if spectrum is None and graph.n > MAX_DENSE_CHECK_AGENTS:
        return [too_large(CHECK_ID, case.graph.n)]
    if (problem := float_range_problem(design)) is not None:
        return [Verdict(Status.INCONCLUSIVE, CHECK_ID, "check", f"not decided: {problem}.", {"float_range": problem},
                        cases=0, tolerance={"max_float_magnitude": MAX_FLOAT_MAGNITUDE})]
    if graph.n > MAX_DENSE_CHECK_AGENTS:
        centres = [m.center for m in spectrum.modes]  # the floats sync-region scans
        return [theorem5_verdict(design, None, admissible_c(design.model.A, design.BK, centres), spectrum=spectrum)]
    eig = nonzero_eigenvalues(graph)  # of the pinned Laplacian, with a leader
    return [theorem5_verdict(design, eig, admissible_c(design.model.A, design.BK, list(eig)), loop_laplacian(case))]
