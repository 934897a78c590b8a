"""verify.loop: the resilient loop's DC gains against the simulator, its size, and steady responses."""

from __future__ import annotations

import numpy as np
import pytest
from flint import fmpq, fmpq_mat

from sim import Case, simulate
from verify.exact import to_float
from verify.kernel import schur_certificate
from verify.longrun import Location
from verify.loop import (DcGain, circle_roots, dc_gain, describe_root, exact_loop_laplacian, exact_resilient_loop, loop_states,
                         steady_sizes)
from verify.systems import loop_laplacian, resilient_loop

SPEC = {
    "agents": {"model": "auv-diving"},
    "graph": {"edges": [[2, 1], [2, 3], [3, 4], [4, 5]]},
    "gain": {"Q": "identity", "R": "identity", "c": 2.0},
    "leader": {"sign": -1, "listeners": [2]},
    "compensator": {"theta": 0.3},
    "attack": [{"agent": 2, "signal": "const", "amplitude": 5.0}],
    "run": {"steps": 400, "seed": 3},
}


def test_dc_gain_bounds_the_simulated_steady_error() -> None:
    case = Case.from_dict(SPEC)
    traj = simulate(case)
    loop = resilient_loop(case.design, loop_laplacian(case))
    E = loop.attack_input("actuator", (1,))
    assert schur_certificate(loop.M).certified  # so the error settles to the DC response
    Mf, Ef = to_float(loop.M), to_float(E)
    steady = np.linalg.solve(np.eye(Mf.shape[0]) - Mf, Ef @ (5.0 * np.ones(2)))[:20]
    assert np.allclose(steady, (traj.x[-1] - traj.xhat[-1]).ravel(), atol=1e-8)
    gain = dc_gain(loop.M, E, loop.C_state).value
    assert np.linalg.norm(steady) <= gain * np.linalg.norm(5.0 * np.ones(2)) * (1 + 1e-12)
    eps = -np.kron(to_float(loop.lhat), np.eye(4)) @ steady
    assert np.linalg.norm(eps) <= dc_gain(loop.M, E, loop.C_eps).value * np.linalg.norm(5.0 * np.ones(2)) * (1 + 1e-12)


def test_dc_gain_of_a_loop_with_eigenvalue_one_is_infinite() -> None:
    one = fmpq_mat([[1]])
    assert dc_gain(one, one, one) == DcGain(True, float("inf"), dc_gain(one, one, one).detail)
    assert dc_gain(one, one, one).to_json() == "infinite (pole at z = 1)"
    half = fmpq_mat([[1, 2]]) * 0  # 1 x 2 zero input, on a loop M = 1/2
    assert dc_gain(fmpq_mat([[1]]) / 2, half, one).value == 0.0


def test_dc_gain_at_an_exact_pole_is_infinite_only_where_the_pole_is_reached_and_seen() -> None:
    M = fmpq_mat([[1, 0], [0, fmpq(1, 2)]])  # I - M singular exactly
    assert dc_gain(M, fmpq_mat([[1], [1]]), fmpq_mat([[1, 1]])).pole
    unreached = dc_gain(M, fmpq_mat([[0], [1]]), fmpq_mat([[1, 1]]))
    unseen = dc_gain(M, fmpq_mat([[1], [1]]), fmpq_mat([[0, 1]]))
    assert not unreached.pole and not unseen.pole
    assert unreached.value == unseen.value == 2.0  # 1 / (1 - 1/2), exactly what remains
    jordan = fmpq_mat([[1, 1], [0, 1]])
    assert dc_gain(jordan, fmpq_mat([[0], [1]]), fmpq_mat([[0, 1]])).pole  # through the chain
    assert dc_gain(jordan, fmpq_mat([[1], [0]]), fmpq_mat([[0, 1]])).to_json() == 0.0
    near = fmpq_mat([[1 - fmpq(1, 10**30)]])  # a float loop would round I - M to 0
    assert dc_gain(near, fmpq_mat([[1]]), fmpq_mat([[1]])) == DcGain(False, 1e30, dc_gain(near, near, near).detail)


def test_circle_roots_are_exact_where_floats_cannot_tell() -> None:
    assert [describe_root(r) for r in circle_roots(fmpq_mat([[1]]))] == [
        "z = 1 (on the unit circle, multiplicity 1 in the minimal polynomial)"]
    rotation = fmpq_mat([[fmpq(3, 5), fmpq(-4, 5)], [fmpq(4, 5), fmpq(3, 5)]])
    assert {r.location for r in circle_roots(rotation)} == {Location.ON} and len(circle_roots(rotation)) == 2
    assert circle_roots(fmpq_mat([[1 - fmpq(1, 10**40)]])) == ()
    (outside,) = circle_roots(fmpq_mat([[1 + fmpq(1, 10**40)]]))
    assert outside.location is Location.OUTSIDE
    # only the part that the start reaches and the output sees
    assert circle_roots(fmpq_mat([[1, 0], [0, 0]]), start=fmpq_mat([[0], [1]]), C=fmpq_mat([[1, 1]])) == ()


def test_loop_states_counts_x_minus_xhat_and_d() -> None:
    case = Case.from_dict(SPEC)
    assert loop_states(case.design, case.graph.n) == 5 * (4 + 2) == resilient_loop(
        case.design, loop_laplacian(case)).M.nrows()


def test_names_theorems_imports_are_the_builders() -> None:
    case = Case.from_dict(SPEC)
    assert exact_loop_laplacian(case) == loop_laplacian(case)
    assert exact_resilient_loop(case.design, exact_loop_laplacian(case)).M == resilient_loop(
        case.design, loop_laplacian(case)).M


M_STEADY = fmpq_mat([[fmpq(1, 2), 0, 0, 0], [fmpq(1, 4), fmpq(1, 3), 0, 0], [0, 0, fmpq(-1, 5), 1], [0, 1, 0, fmpq(1, 7)]])
E_STEADY = fmpq_mat([[1], [0], [fmpq(1, 2)], [0]])


def test_steady_sizes_are_exact_at_z_1_and_enclose_the_float_response_on_the_circle() -> None:
    for omega in (fmpq(0), fmpq(1, 3), fmpq(3)):
        sizes = steady_sizes(M_STEADY, E_STEADY, 2, omega)
        z = np.exp(1j * float(omega))
        G = np.linalg.solve(z * np.eye(4) - to_float(M_STEADY), to_float(E_STEADY))
        floats = [float(np.linalg.norm(G[2 * b:2 * b + 2]) ** 2) for b in range(2)]
        assert (sizes.exact is not None) == (omega == 0)
        for b in range(2):
            assert sizes.balls[b].contains(sizes.balls[b].mid()) and abs(float(sizes.balls[b].mid()) - floats[b]) < 1e-12
            assert abs(sizes.size(b) ** 2 - floats[b]) < 1e-12
        assert sizes.compare(0, 1) == (1 if floats[1] > floats[0] else -1)
    exact = steady_sizes(M_STEADY, E_STEADY, 2, fmpq(0)).exact
    assert exact is not None and all(isinstance(q, fmpq) for q in exact)


def test_steady_sizes_decide_equality_only_exactly_and_refuse_a_pole() -> None:
    twin = fmpq_mat([[fmpq(1, 2), 0], [0, fmpq(1, 2)]])
    same = fmpq_mat([[1], [1]])
    assert steady_sizes(twin, same, 1, fmpq(0)).compare(0, 1) == 0  # equal, exactly
    assert steady_sizes(twin, same, 1, fmpq(1, 2)).compare(0, 1) is None  # equal balls overlap: never "equal"
    with pytest.raises(ZeroDivisionError):  # z = 1 is an eigenvalue: no steady response
        steady_sizes(fmpq_mat([[1]]), fmpq_mat([[1]]), 1, fmpq(0))
