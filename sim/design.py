"""A gain design: agent model, graph, feedback gain K, coupling c and compensator."""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
import scipy.linalg as sla

from .errors import CaseError
from .graph import Digraph
from .model import AgentModel
from .values import ExactMatrix, exact_scalar, integer, matrix


@dataclass(frozen=True, eq=False)
class DareGain:
    """The design (d7)-(d8): ``K = (R1 + B^T P1 B)^-1 B^T P1 A``.

    ``P1`` is the stabilizing solution of the standard discrete algebraic Riccati
    equation ``A^T P A - P - A^T P B (R + B^T P B)^-1 B^T P A + Q = 0`` (scipy's
    ``solve_discrete_are``). The paper prints (d8) with ``= Q1`` on the right; whether
    that sign is consistent is a claim (``step-eq-d8``) for ``theorems/``, not a choice of
    the simulator. Its residual and stability are certified in ``verify/``.

    ``P`` and ``K`` are floating-point results: what ``verify/`` certifies about them is
    their binary values (together with the exact ``A``, ``B``, ``Q``, ``R``). ``Q_exact``
    and ``R_exact`` are the weights as the user wrote them (``"identity"`` exactly the
    identity); None when the weights came from the Python API as floats, whose binary
    values then count.
    """

    P: np.ndarray
    K: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    Q_exact: ExactMatrix | None = None
    R_exact: ExactMatrix | None = None


def _symmetric_pd(value: Any, size: int, field: str) -> tuple[np.ndarray, ExactMatrix]:
    """The weight as floats and as the exact rationals written."""
    if isinstance(value, str):
        if value != "identity":
            raise CaseError(field, f'expected "identity" or a {size} x {size} matrix; found {value!r}')
        identity = tuple(tuple(Fraction(int(i == j)) for j in range(size)) for i in range(size))
        return np.eye(size), identity
    mat, exact = matrix(value, field, exact=True)
    if mat.shape != (size, size):
        raise CaseError(field, f"has shape {mat.shape[0]} x {mat.shape[1]}; expected {size} x {size}")
    if not np.allclose(mat, mat.T, rtol=0, atol=1e-12 * max(1.0, np.abs(mat).max())):
        raise CaseError(field, "expected a symmetric matrix; found M != M^T")
    smallest = float(np.linalg.eigvalsh(mat).min())
    if smallest <= 0:
        raise CaseError(field, f"expected a positive definite matrix; found smallest eigenvalue {smallest:.3g}")
    return mat, exact


def riccati_gain(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> DareGain:
    """Solve the standard DARE with scipy and form the gain (d7), without validating Q, R.

    ``verify/`` calls this on purpose with degenerate weights (``Q = 0``) to check that
    such answers are never certified; designs go through :func:`dare_gain`.

    Remembered by the exact bytes of ``A``, ``B``, ``Q``, ``R`` (the last
    :data:`RICCATI_CACHE_SIZE` inputs); every call returns its own copies of ``P`` and ``K``.

    Raises
    ------
    numpy.linalg.LinAlgError, ValueError
        When scipy finds no stabilizing solution.
    """
    keys = tuple(_array_key(X) for X in (A, B, Q, R))
    key = None if None in keys else keys
    found = None if key is None else _RICCATI_CACHE.get(key)
    if found is None:
        p = sla.solve_discrete_are(A, B, Q, R)
        p = (p + p.T) / 2
        k = np.linalg.solve(R + B.T @ p @ B, B.T @ p @ A)
        found = (p, k)
        for X in found:
            X.setflags(write=False)
        if key is not None:
            _RICCATI_CACHE[key] = found
            if len(_RICCATI_CACHE) > RICCATI_CACHE_SIZE:
                _RICCATI_CACHE.popitem(last=False)
    elif key is not None:  # found in the cache, so it has a key
        _RICCATI_CACHE.move_to_end(key)
    return DareGain(found[0].copy(), found[1].copy(), Q, R)  # copies: no caller can change a remembered gain


#: Most DARE solutions :func:`riccati_gain` remembers (every claim builds the same few designs many times).
RICCATI_CACHE_SIZE = 256
_RICCATI_CACHE: OrderedDict[tuple[Any, ...], tuple[np.ndarray, np.ndarray]] = OrderedDict()


def _array_key(X: Any) -> tuple[Any, ...] | None:
    """An exact key of a numeric array: dtype, shape and bytes (equal keys, equal inputs to scipy); None otherwise."""
    a = np.asarray(X)
    if a.dtype.kind not in "biufc":
        return None  # e.g. an object array: its bytes are addresses, not values
    return a.dtype.str, a.shape, np.ascontiguousarray(a).tobytes()


def dare_gain(model: AgentModel, Q: Any = "identity", R: Any = "identity", field: str = "gain") -> DareGain:
    """Solve (d7)-(d8) for the agent model with weights ``Q`` (n x n) and ``R`` (m x m).

    Parameters
    ----------
    model : AgentModel
        The agents' ``(A, B)``.
    Q, R : "identity" or matrix
        Symmetric positive definite weights ``Q1``, ``R1``.

    Returns
    -------
    DareGain
        With ``Q_exact``, ``R_exact`` the weights as written.

    Raises
    ------
    CaseError
        If a weight is not symmetric positive definite or no stabilizing solution exists.
    """
    q, q_exact = _symmetric_pd(Q, model.n, f"{field}.Q")
    r, r_exact = _symmetric_pd(R, model.m, f"{field}.R")
    try:
        gain = riccati_gain(model.A, model.B, q, r)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise CaseError(field, f"expected (A, B) stabilizable so that (d8) has a stabilizing solution; found none ({exc})") from None
    return DareGain(gain.P, gain.K, gain.Q, gain.R, q_exact, r_exact)


@dataclass(frozen=True, eq=False)
class Compensator:
    """The adaptive attack compensator (d10) with design parameter ``theta``.

    ``start`` is the step from which the resilient protocol (d9)-(d10) is applied; before
    it the agents run the standard protocol (3) and ``d = 0``. ``theta_exact`` is
    ``theta`` as the user wrote it ("0.3" is 3/10); None when ``theta`` came from the
    Python API as a float, whose binary value then counts.
    """

    theta: float
    start: int = 0
    theta_exact: Fraction | None = None

    def __post_init__(self) -> None:
        if self.theta_exact is not None and float(self.theta_exact) != self.theta:
            raise CaseError(
                "compensator.theta_exact",
                f"is {self.theta_exact}, whose float is {float(self.theta_exact)!r}; expected it to round to theta = {self.theta!r}",
            )


@dataclass(frozen=True, eq=False)
class Design:
    """Model + graph + gain + coupling, validated together.

    Parameters
    ----------
    model : AgentModel
    graph : Digraph
        The followers' graph (with a leader, see :class:`sim.case.Leader`).
    K : numpy.ndarray
        ``m x n`` feedback gain of ``u_i = c K eps_i`` (eq. 3).
    c : float
        Positive coupling gain.
    compensator : Compensator, optional
        Present for the resilient protocol (d9)-(d11a).
    dare : DareGain, optional
        Present when K came from (d7)-(d8).
    K_exact : tuple of tuples of Fraction, optional
        ``K`` as the user wrote it (decimals as decimals), when K was given directly.
        None for a DARE gain (a floating-point result: its binary value is what is
        certified) and for a float K from the Python API (likewise).
    c_exact : Fraction, optional
        ``c`` as the user wrote it; None for a float from the Python API.

    The floats ``K``, ``c`` (and ``compensator.theta``) are the simulator's values, the
    exact ones those of the rigorous checks; each exact value must round to its float.
    """

    model: AgentModel
    graph: Digraph
    K: np.ndarray
    c: float
    compensator: Compensator | None = None
    dare: DareGain | None = None
    K_exact: ExactMatrix | None = None
    c_exact: Fraction | None = None

    def __post_init__(self) -> None:
        if self.K_exact is not None:
            rows, cols = len(self.K_exact), len(self.K_exact[0]) if self.K_exact else 0
            if (rows, cols) != self.K.shape:
                raise CaseError("gain.K_exact", f"has shape {rows} x {cols}; expected {self.K.shape[0]} x {self.K.shape[1]} like K")
            if not np.array_equal(np.array([[float(v) for v in row] for row in self.K_exact], dtype=float), self.K):
                raise CaseError("gain.K_exact", "has entries that do not round to those of K; expected the exact values of K")
        if self.c_exact is not None and float(self.c_exact) != self.c:
            raise CaseError("gain.c_exact", f"is {self.c_exact}, whose float is {float(self.c_exact)!r}; expected it to round to c = {self.c!r}")

    @classmethod
    def build(
        cls,
        model: AgentModel,
        graph: Digraph,
        gain: dict[str, Any],
        compensator: dict[str, Any] | None = None,
    ) -> Design:
        """Validate a ``[gain]`` table (``K`` or ``Q``/``R``, and ``c``) and a ``[compensator]``."""
        if "c" not in gain:
            raise CaseError("gain.c", "missing; expected a positive coupling gain")
        c_exact = exact_scalar(gain["c"], "gain.c")
        c = float(c_exact)
        if c_exact <= 0:
            raise CaseError("gain.c", f"expected a positive coupling gain; found {c}")
        has_k = "K" in gain
        has_qr = "Q" in gain or "R" in gain
        if has_k == has_qr:
            raise CaseError("gain", "expected either K or Q and R (the DARE design (d7)-(d8)); found " + ("both" if has_k else "neither"))
        dare = k_exact = None
        if has_k:
            k, k_exact = matrix(gain["K"], "gain.K", exact=True)
            if k.shape != (model.m, model.n):
                raise CaseError("gain.K", f"has shape {k.shape[0]} x {k.shape[1]}; expected {model.m} x {model.n} (m x n)")
        else:
            dare = dare_gain(model, gain.get("Q", "identity"), gain.get("R", "identity"))
            k = dare.K
        k.setflags(write=False)
        comp = None
        if compensator is not None:
            if "theta" not in compensator:
                raise CaseError("compensator.theta", "missing; expected a positive design parameter")
            theta = exact_scalar(compensator["theta"], "compensator.theta")
            if theta <= 0:
                raise CaseError("compensator.theta", f"expected a positive number; found {float(theta)}")
            start = integer(compensator.get("start", 0), "compensator.start", minimum=0)
            comp = Compensator(float(theta), start, theta)
        return cls(model, graph, k, c, comp, dare, k_exact, c_exact)

    @property
    def BK(self) -> np.ndarray:
        """The product ``B K`` (n x n)."""
        return self.model.B @ self.K
