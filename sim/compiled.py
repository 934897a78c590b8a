"""The compiled step of large runs: every per-agent operation after the Laplacian product, in one pass.

:func:`sim.engine.simulate` runs a step as a sparse product ``Lhat [X^c | Xhat]`` and then,
below :data:`sim.engine.COMPILED_AGENT_STEPS` agent-steps, about ten numpy passes over the
agents (small products, the compensator, the injections). On 100,000 agents those passes
cost as much again as the product. :func:`step_rows` does them in one compiled pass
(numba), agent by agent, with the same operations in the same order.

The small factors (``A^T``, ``B^T``, ``-c K^T``, ``c K^T``) are tuples of tuples: their
lengths are part of the compiled type, so each ``(n, m)`` gets machine code of its own
whose loops over components have fixed lengths (with the sizes read at run time instead,
the pass was four times slower). The code is compiled once per machine and shape and
cached (numba's ``cache=True``); a process that loads it pays about half a second, which
is why small runs stay in numpy.
"""

from __future__ import annotations

import numpy as np
from numba import njit

Factor = tuple[tuple[float, ...], ...]


@njit(cache=True, nogil=True)
def step_rows(Z: np.ndarray, LZ: np.ndarray, D: np.ndarray, Z_next: np.ndarray, AT: Factor, BT: Factor,
              ncKT: Factor, cKT: Factor, theta: float, active: bool, rows: np.ndarray, values: np.ndarray,
              u0: np.ndarray, relay: np.ndarray, leader: bool) -> None:
    """One step of every agent after the product: ``Z_next`` and, when ``active``, ``D`` in place.

    For agent ``i`` and each layer ``l`` (the state, then the predictor state), with
    ``z = Z[i, l n : (l + 1) n]`` and ``e = LZ[i, l n : (l + 1) n]`` (``Lhat`` times the
    corrupted state, so ``e = -epsbar`` or ``-epshat``):

    1. ``v = e (-c K^T)`` (eq. 3 / d11a);
    2. layer 0, ``active``: ``v -= D[i]`` (d9);
    3. ``relay[i]``: ``v += u0``; the leader (row 0, ``leader``): ``v = u0``;
    4. layer 0 of an attacked agent (``rows``, ascending, values row by row): ``v += values[k]`` (eq. 7);
    5. ``Z_next[i, layer l] = z A^T + v B^T`` (eq. 1).

    Then, when ``active``, ``D[i] <- theta ((e_0 - e_1) c K^T + D[i])`` (d10).

    Parameters
    ----------
    Z, LZ, Z_next : numpy.ndarray
        ``M x L n`` (C-contiguous): the states, ``Lhat`` times the corrupted states, the next states.
    D : numpy.ndarray
        ``M x m``: the compensator states.
    AT, BT, ncKT, cKT : tuple of tuple of float
        ``A^T`` (n x n), ``B^T`` (m x n), ``-c K^T`` and ``c K^T`` (n x m), row by row.
    theta : float
        The compensator's theta.
    active : bool
        Whether the compensator runs at this step.
    rows, values : numpy.ndarray
        The actuator-attacked agents (ascending) and their injections at this step (``len(rows) x m``).
    u0 : numpy.ndarray
        The leader's input ``u_0`` (m), zeros without a leader.
    relay : numpy.ndarray
        Booleans (M): the agents that add ``u0``.
    leader : bool
        Whether row 0 is the leader (its input is ``u0``).
    """
    M = Z.shape[0]
    n = len(AT)
    m = len(BT)
    layers = Z.shape[1] // n
    v = np.empty(m)
    k = 0
    attacked = rows.shape[0]
    for i in range(M):
        hit = k < attacked and rows[k] == i
        for layer in range(layers):
            o = layer * n
            for b in range(m):
                s = 0.0
                for a in range(n):
                    s += LZ[i, o + a] * ncKT[a][b]
                v[b] = s
            if layer == 0 and active:
                for b in range(m):
                    v[b] -= D[i, b]
            if relay[i]:
                for b in range(m):
                    v[b] += u0[b]
            if leader and i == 0:
                for b in range(m):
                    v[b] = u0[b]
            if layer == 0 and hit:
                for b in range(m):
                    v[b] += values[k, b]
            for c in range(n):
                sa = 0.0
                for a in range(n):
                    sa += Z[i, o + a] * AT[a][c]
                sb = 0.0
                for b in range(m):
                    sb += v[b] * BT[b][c]
                Z_next[i, o + c] = sa + sb
        if active:
            for b in range(m):
                s = 0.0
                for a in range(n):
                    s += (LZ[i, a] - LZ[i, n + a]) * cKT[a][b]
                D[i, b] = theta * (s + D[i, b])
        if hit:
            k += 1


def factor(X: np.ndarray) -> Factor:
    """A small matrix as the tuple of its rows (what :func:`step_rows` takes)."""
    return tuple(tuple(float(x) for x in row) for row in np.asarray(X, dtype=float))
