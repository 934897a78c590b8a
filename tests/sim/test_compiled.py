"""The compiled step against the five operations its docstring lists, written out in numpy."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from sim.compiled import factor, step_rows


def _reference(Z, LZ, D, A, B, K, c, theta, active, rows, values, u0, relay, leader):
    M, n = Z.shape[0], A.shape[0]
    layers = Z.shape[1] // n
    Z_next, D = np.empty_like(Z), D.copy()
    for i in range(M):
        for layer in range(layers):
            z, e = Z[i, layer * n:(layer + 1) * n], LZ[i, layer * n:(layer + 1) * n]
            v = -c * (K @ e)
            if layer == 0 and active:
                v = v - D[i]
            if relay[i]:
                v = v + u0
            if leader and i == 0:
                v = u0.copy()
            if layer == 0 and i in rows:
                v = v + values[list(rows).index(i)]
            Z_next[i, layer * n:(layer + 1) * n] = A @ z + B @ v
        if active:
            D[i] = theta * (c * (K @ (LZ[i, :n] - LZ[i, n:2 * n])) + D[i])
    return Z_next, D


@st.composite
def steps(draw: st.DrawFn) -> dict:
    n, m = draw(st.integers(1, 3)), draw(st.integers(1, 2))
    M = draw(st.integers(1, 9))
    layers = draw(st.integers(1, 2))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    rows = np.array(sorted(draw(st.sets(st.integers(0, M - 1), max_size=M))), dtype=np.int64)
    return {"Z": rng.standard_normal((M, layers * n)), "LZ": rng.standard_normal((M, layers * n)),
            "D": rng.standard_normal((M, m)), "A": rng.standard_normal((n, n)), "B": rng.standard_normal((n, m)),
            "K": rng.standard_normal((m, n)), "c": float(rng.uniform(0.1, 2)), "theta": float(rng.uniform(0, 1)),
            "active": layers == 2 and draw(st.booleans()), "rows": rows,
            "values": rng.standard_normal((rows.size, m)), "u0": rng.standard_normal(m),
            "relay": rng.random(M) < 0.5, "leader": draw(st.booleans())}


@given(steps())
def test_one_compiled_step_is_the_documented_operations(s: dict) -> None:
    A, B, K, c = s["A"], s["B"], s["K"], s["c"]
    Z_next, D = np.empty_like(s["Z"]), s["D"].copy()
    step_rows(s["Z"], s["LZ"], D, Z_next, factor(A.T), factor(B.T), factor(-(c * K.T)), factor(c * K.T), s["theta"],
              s["active"], s["rows"], s["values"], s["u0"], s["relay"], s["leader"])
    ref_Z, ref_D = _reference(s["Z"], s["LZ"], s["D"], A, B, K, c, s["theta"], s["active"], s["rows"], s["values"],
                              s["u0"], s["relay"], s["leader"])
    assert np.allclose(Z_next, ref_Z, rtol=1e-12, atol=1e-12)
    assert np.allclose(D, ref_D, rtol=1e-12, atol=1e-12)
    if not s["active"]:
        assert np.array_equal(D, s["D"])  # the compensator holds still


def test_a_factor_is_the_tuple_of_its_rows() -> None:
    assert factor(np.array([[1, 2], [3, 4]])) == ((1.0, 2.0), (3.0, 4.0))
    assert factor(np.zeros((1, 3))) == ((0.0, 0.0, 0.0),)
