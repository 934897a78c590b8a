"""What the tests of theorems.strategies share: search settings and independent float checks."""

from __future__ import annotations

import numpy as np
from hypothesis import Phase, settings

from sim import Digraph

#: For ``find``: enough examples to reach the minimal one, no database.
FIND = settings(database=None, max_examples=500, phases=[Phase.generate, Phase.shrink])


def modes(graph: Digraph) -> np.ndarray:
    """The nonzero eigenvalues of Lhat, by floats (independently of the strategies' own)."""
    eig = np.linalg.eigvals(graph.normalized_laplacian(sparse=False))
    return eig[np.abs(eig) > 1e-9]


def largest_radius(A: np.ndarray, BK: np.ndarray, c: float, lambdas: np.ndarray) -> float:
    """``max_i rho(A - c lambda_i BK)``."""
    return max(float(np.max(np.abs(np.linalg.eigvals(A - c * lam * BK)))) for lam in lambdas)
