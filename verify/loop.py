"""The resilient loop (d9)-(d11a) as one linear system, and its response to attacks.

With ``e = x - xhat`` and the compensator state ``d``, the protocol (d9)-(d10) and the
predictor (d11a) give, for actuator attacks ``u^a`` and sensor attacks ``x^a``::

    e(k+1) = A_c e - (I kron B) d - c (Lhat kron BK) x^a + (I kron B) u^a
    d(k+1) = theta c (Lhat kron K) (e + x^a) + theta d

so ``z = (e, d)`` obeys ``z+ = M z + E_a u^a + E_s x^a`` with
``M = [[A_c, -I kron B], [theta c Lhat kron K, theta I]]``; the predictor itself is
attack-free. Outputs: ``e`` and the local error ``eps = -(Lhat kron I) x`` (which the
attack moves through ``e``, as ``xhat`` is attack-free; the predictor's own ``epshat``
is removed). With a leader, ``Lhat`` is the followers' block of the augmented graph
(the pinned Laplacian), and the leader's error is zero.

The same assembly runs in floats (:func:`resilient_loop`, for simulation-size numbers
such as DC gains) or exactly on the values as written (:func:`exact_resilient_loop`,
the only one whose stability the ``compensator`` check decides).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
from flint import fmpq_mat

from sim import Case, Design, augmented_graph

from .kernel import SchurCertificate, schur_certificate, to_fmpq_mat
from .spectrum import exact_normalized_laplacian

#: Loops with more states than this are not decided (the exact eigenvalue enclosure of
#: the kernel would not finish quickly); the ``compensator`` check is then inconclusive.
MAX_EXACT_LOOP_STATES = 60


@dataclass(frozen=True, eq=False)
class ResilientLoop:
    """``z+ = M z + E u``, ``y = C z`` for one attack channel and its attacked agents.

    Built in floats by :func:`resilient_loop`, or exactly by :func:`exact_resilient_loop`
    (then every array has dtype object and holds :class:`fractions.Fraction` entries;
    ``to_fmpq_mat`` reads them exactly and ``astype(float)`` rounds them).

    Attributes
    ----------
    M : numpy.ndarray
        The loop matrix on ``z = (x - xhat, d)``.
    E_actuator, E_sensor : numpy.ndarray
        Input matrices of the actuator (``N m`` columns) and sensor (``N n``) attacks.
    C_error, C_eps : numpy.ndarray
        Outputs ``x - xhat`` and ``eps`` (attack part).
    lhat : numpy.ndarray
        The Laplacian used (pinned with a leader).
    """

    M: np.ndarray
    E_actuator: np.ndarray
    E_sensor: np.ndarray
    C_error: np.ndarray
    C_eps: np.ndarray
    lhat: np.ndarray

    @property
    def exact(self) -> bool:
        """Whether the entries are exact rationals (built by :func:`exact_resilient_loop`)."""
        return self.M.dtype == object


def loop_laplacian(case: Case) -> np.ndarray:
    """Lhat of the leaderless graph, or the followers' block of the augmented graph."""
    if case.leader is None:
        return case.graph.normalized_laplacian(sparse=False)
    return augmented_graph(case.graph, case.leader).normalized_laplacian(sparse=False)[1:, 1:]


def exact_loop_laplacian(case: Case) -> fmpq_mat:
    """:func:`loop_laplacian` exactly (edge weights as the values of their floats)."""
    if case.leader is None:
        return exact_normalized_laplacian(case.graph)
    full = exact_normalized_laplacian(augmented_graph(case.graph, case.leader))
    N = case.graph.n
    return fmpq_mat([[full[i, j] for j in range(1, N + 1)] for i in range(1, N + 1)])


def fraction_array(M: Any, name: str = "M") -> np.ndarray:
    """An exact matrix (anything :func:`verify.kernel.to_fmpq_mat` reads) as an object array
    of :class:`fractions.Fraction`, which numpy's ``kron``, ``block`` and ``@`` keep exact."""
    Q = to_fmpq_mat(M, name)
    out = np.empty((Q.nrows(), Q.ncols()), dtype=object)
    for i in range(Q.nrows()):
        for j in range(Q.ncols()):
            x = Q[i, j]
            out[i, j] = Fraction(int(x.p), int(x.q))
    return out


def exact_loop_values(design: Design) -> tuple[np.ndarray, np.ndarray, np.ndarray, Fraction, Fraction | None]:
    """``A``, ``B``, ``K``, ``c`` and ``theta`` as written (object arrays of Fraction).

    ``A``, ``B`` from :class:`sim.AgentModel`, ``K``, ``c``, ``theta`` from
    :class:`sim.Design`; a value without an exact counterpart (a DARE gain, floats from
    the Python API) is taken as the binary value of its float. ``theta`` is None
    without a compensator.
    """
    model, comp = design.model, design.compensator
    A = fraction_array(model.A_exact if model.A_exact is not None else model.A, "A")
    B = fraction_array(model.B_exact if model.B_exact is not None else model.B, "B")
    K = fraction_array(design.K_exact if design.K_exact is not None else design.K, "K")
    c = design.c_exact if design.c_exact is not None else Fraction(design.c)
    theta = None if comp is None else comp.theta_exact if comp.theta_exact is not None else Fraction(comp.theta)
    return A, B, K, c, theta


def eye_like(size: int, like: np.ndarray) -> np.ndarray:
    """The identity of ``size`` with the dtype of ``like`` (float, or object for exact arrays)."""
    return np.eye(size, dtype=like.dtype)


def zeros_like(rows: int, cols: int, like: np.ndarray) -> np.ndarray:
    """A zero matrix with the dtype of ``like`` (float, or object for exact arrays)."""
    return np.zeros((rows, cols), dtype=like.dtype)


def _assemble(A: np.ndarray, B: np.ndarray, K: np.ndarray, c: Any, theta: Any, lhat: np.ndarray) -> ResilientLoop:
    """The loop of the module docstring from float arrays, or exactly from object arrays."""
    N, n, m = lhat.shape[0], A.shape[0], B.shape[1]
    I = eye_like(N, A)
    BK = B @ K
    Ac = np.kron(I, A) - c * np.kron(lhat, BK)
    IB = np.kron(I, B)
    LK = np.kron(lhat, K)
    M = np.block([[Ac, -IB], [theta * c * LK, theta * eye_like(N * m, A)]])
    E_act = np.vstack([IB, zeros_like(N * m, N * m, A)])
    E_sen = np.vstack([-c * np.kron(lhat, BK), theta * c * LK])
    C_err = np.hstack([eye_like(N * n, A), zeros_like(N * n, N * m, A)])
    C_eps = np.hstack([-np.kron(lhat, eye_like(n, A)), zeros_like(N * n, N * m, A)])
    return ResilientLoop(M, E_act, E_sen, C_err, C_eps, lhat)


def resilient_loop(design: Design, lhat: np.ndarray) -> ResilientLoop:
    """Assemble the loop of the module docstring in floats (dense; for networks of modest
    size). For decisions use :func:`exact_resilient_loop`."""
    if design.compensator is None:
        raise ValueError("design has no [compensator]; the resilient loop needs theta")
    return _assemble(design.model.A, design.model.B, design.K, design.c, design.compensator.theta, lhat)


def exact_resilient_loop(design: Design, lhat: Any) -> ResilientLoop:
    """Assemble the loop exactly from the design's values as written (:func:`exact_loop_values`)
    and an exact ``lhat`` (e.g. :func:`exact_loop_laplacian`); arrays of Fraction."""
    if design.compensator is None:
        raise ValueError("design has no [compensator]; the resilient loop needs theta")
    A, B, K, c, theta = exact_loop_values(design)
    return _assemble(A, B, K, c, theta, fraction_array(lhat, "lhat"))


def loop_states(design: Design, agents: int) -> int:
    """Dimension ``N (n + m)`` of the loop of ``agents`` agents."""
    return agents * (design.model.n + design.model.m)


def attack_columns(loop: ResilientLoop, channel: str, agents: tuple[int, ...], dim: int) -> np.ndarray:
    """Columns of the input matrix that the attacked agents' channel drives."""
    E = loop.E_actuator if channel == "actuator" else loop.E_sensor
    cols = [a * dim + j for a in agents for j in range(dim)]
    return E[:, cols]


@dataclass(frozen=True)
class LoopGains:
    """Certified stability of the loop and its gains from one attack to two outputs.

    ``schur`` is about the loop's exact entries (its binary floats for a float loop);
    the DC gains are floating-point estimates.
    """

    schur: SchurCertificate
    dc_error: float
    dc_eps: float


def dc_gain(M: np.ndarray, E: np.ndarray, C: np.ndarray) -> float:
    """Largest singular value of ``C (I - M)^-1 E`` in floats (``inf`` when ``I - M`` is
    singular); exact loops are rounded to floats first."""
    M, E, C = (np.asarray(X, dtype=float) for X in (M, E, C))
    try:
        G = C @ np.linalg.solve(np.eye(M.shape[0]) - M, E)
    except np.linalg.LinAlgError:
        return float("inf")
    return float(np.linalg.norm(G, 2)) if np.all(np.isfinite(G)) else float("inf")


def loop_gains(loop: ResilientLoop, E: np.ndarray) -> LoopGains:
    """Certify the loop's stability (kernel, on the loop's exact entries) and compute the
    DC gains of one attack input."""
    return LoopGains(schur_certificate(loop.M), dc_gain(loop.M, E, loop.C_error), dc_gain(loop.M, E, loop.C_eps))
