"""Random matrices for the tests of verify.lyapunov and verify.hinf_norm."""

from __future__ import annotations

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st


def matrices(rows: int, cols: int) -> st.SearchStrategy[np.ndarray]:
    """Float matrices with entries in [-1, 1]."""
    return st.lists(st.floats(-1, 1), min_size=rows * cols, max_size=rows * cols).map(
        lambda v: np.array(v, dtype=float).reshape(rows, cols)
    )


def with_radius(M0: np.ndarray, rho: float) -> np.ndarray:
    """``M0`` scaled to spectral radius ``rho`` (rejects a nearly nilpotent draw)."""
    r0 = max(abs(np.linalg.eigvals(M0)))
    assume(r0 > 1e-3)
    return M0 * (rho / r0)
