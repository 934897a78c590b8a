"""The resilient loop's size limit and its DC gains from an attack.

The loop itself, ``z+ = M z + E u`` on ``z = (x - xhat, d)``, is built once, exactly, by
:func:`verify.systems.resilient_loop` (see :mod:`verify.systems` for its equations); the
``compensator`` check (:func:`verify.certify.compensator_verdict`) decides its stability with
the kernel, up to :data:`MAX_EXACT_LOOP_STATES` states, and reports the DC gains of
:func:`dc_gain` (floats) beside it.

``exact_loop_laplacian`` and ``exact_resilient_loop`` are :func:`verify.systems.loop_laplacian`
and :func:`verify.systems.resilient_loop` under the names that theorems/ imports from here.
"""

from __future__ import annotations

import numpy as np
from flint import fmpq_mat

from sim import Design

from .exact import to_float
from .systems import loop_laplacian as exact_loop_laplacian
from .systems import resilient_loop as exact_resilient_loop

__all__ = [
    "MAX_EXACT_LOOP_STATES",
    "dc_gain",
    "exact_loop_laplacian",
    "exact_resilient_loop",
    "loop_states",
]

#: Loops with more states than this are not decided (the exact eigenvalue enclosure of
#: the kernel would not finish quickly); the ``compensator`` check is then inconclusive.
MAX_EXACT_LOOP_STATES = 60


def loop_states(design: Design, agents: int) -> int:
    """Dimension ``N (n + m)`` of the resilient loop of ``agents`` agents."""
    return agents * (design.model.n + design.model.m)


def dc_gain(M: fmpq_mat, E: fmpq_mat, C: fmpq_mat) -> float:
    """Largest singular value of ``C (I - M)^-1 E``, in floats from the rounded exact entries
    (``inf`` when ``I - M`` is singular in floats)."""
    Mf, Ef, Cf = (to_float(X) for X in (M, E, C))
    try:
        G = Cf @ np.linalg.solve(np.eye(Mf.shape[0]) - Mf, Ef)
    except np.linalg.LinAlgError:
        return float("inf")
    return float(np.linalg.norm(G, 2)) if np.all(np.isfinite(G)) else float("inf")
