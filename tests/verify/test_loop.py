"""The resilient loop as one linear system, checked against the simulator."""

from __future__ import annotations

import numpy as np

from sim import Case, simulate
from verify.loop import attack_columns, loop_gains, loop_laplacian, resilient_loop

SPEC = {
    "agents": {"model": "auv-diving"},
    "graph": {"edges": [[2, 1], [2, 3], [3, 4], [4, 5]]},
    "gain": {"Q": "identity", "R": "identity", "c": 2.0},
    "leader": {"sign": -1, "listeners": [2]},
    "compensator": {"theta": 0.3},
    "attack": [{"agent": 2, "signal": "const", "amplitude": 5.0}],
    "run": {"steps": 400, "seed": 3},
}


def test_loop_matrix_reproduces_the_simulated_error() -> None:
    case = Case.from_dict(SPEC)
    traj = simulate(case)
    loop = resilient_loop(case.design, loop_laplacian(case))
    N, n, m = 5, 4, 2
    z = np.concatenate([(traj.x[0] - traj.xhat[0]).ravel(), traj.d[0].ravel()])
    E = attack_columns(loop, "actuator", (1,), m)
    for k in range(60):
        z = loop.M @ z + E @ (5.0 * np.ones(m))
        assert np.allclose(z[: N * n], (traj.x[k + 1] - traj.xhat[k + 1]).ravel(), atol=1e-9 * max(1, np.abs(z).max()))
        assert np.allclose(z[N * n :], traj.d[k + 1].ravel(), atol=1e-9 * max(1, np.abs(z).max()))


def test_dc_gain_predicts_the_steady_error() -> None:
    case = Case.from_dict(SPEC)
    traj = simulate(case)
    loop = resilient_loop(case.design, loop_laplacian(case))
    E = attack_columns(loop, "actuator", (1,), 2)
    gains = loop_gains(loop, E)
    assert gains.schur.certified
    steady = np.linalg.solve(np.eye(loop.M.shape[0]) - loop.M, E @ (5.0 * np.ones(2)))[:20]
    assert np.allclose(steady, (traj.x[-1] - traj.xhat[-1]).ravel(), atol=1e-8)
    assert np.linalg.norm(steady) <= gains.dc_error * np.linalg.norm(5.0 * np.ones(2)) + 1e-9


def test_exact_loop_holds_the_values_as_written() -> None:
    from decimal import Decimal
    from fractions import Fraction

    from verify.loop import exact_loop_laplacian, exact_resilient_loop

    spec = {**SPEC, "compensator": {"theta": Decimal("0.3")}}  # as read from TOML
    case = Case.from_dict(spec)
    exact = exact_resilient_loop(case.design, exact_loop_laplacian(case))
    floats = resilient_loop(case.design, loop_laplacian(case))
    assert exact.exact and not floats.exact
    N, n = 5, 4
    assert exact.M[N * n, N * n] == Fraction(3, 10) != Fraction(0.3)  # theta as written
    assert Case.from_dict(SPEC).design.compensator.theta_exact == Fraction(0.3)  # a Python float: its binary value
    assert np.allclose(exact.M.astype(float), floats.M, rtol=0, atol=1e-12 * np.abs(floats.M).max())
    assert np.array_equal(exact.lhat.astype(float), floats.lhat)
