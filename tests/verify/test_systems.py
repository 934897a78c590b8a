"""verify.systems: every loop exactly as the paper's equations give it, and as the simulator steps it.

The closed loop is checked against sympy on the decimals of a TOML file (a hand
computation of eqs. (2), (5), (3)); the attacked loops against :func:`sim.simulate` one step
at a time, from states that are not at rest, with actuator and sensor attacks at once; the
disagreement loop against its defining similarity, exactly.
"""

from __future__ import annotations

import tomllib
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp
from flint import fmpq, fmpq_mat

from sim import Case, Digraph, consensus_run, parse_spec, simulate
from verify.exact import block_diagonal, eye, kron, to_float, to_fmpq
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED
from verify.spectrum import exact_laplacian, exact_normalized_laplacian
from verify.systems import (
    attack_inputs,
    case_loop,
    closed_loop,
    consensus_iteration,
    consensus_long_run,
    consensus_projection,
    consensus_states,
    deflation,
    design_values,
    disagreement_loop,
    loop_laplacian,
    pinned_laplacian,
    resilient_loop,
    resilient_pencil,
    standard_loop,
)

THREE = """[agents]
A = [[0.65, 0.54], [0.21, 0.9]]
B = [[0.08], [0.13]]
[graph]
edges = [[1, 2, 0.3], [2, 3], [3, 1, 1.7], [1, 3]]
[gain]
K = [[0.35, -1.1]]
c = 0.7
[compensator]
theta = 0.3
"""


def _case(text: str, **extra: object) -> Case:
    spec = parse_spec(text, "test.toml")
    return Case.from_dict({**spec, **extra})


def _sympy_closed_loop(text: str) -> sp.Matrix:
    """``I kron A - c Lhat kron BK`` by hand from the TOML decimals, ``Lhat = (I + H)^-1 (H - Adj)``."""
    spec = tomllib.loads(text, parse_float=sp.Rational)
    A, B, K = (sp.Matrix(spec[k1][k2]) for k1, k2 in (("agents", "A"), ("agents", "B"), ("gain", "K")))
    c = sp.Rational(spec["gain"]["c"])
    adj = sp.zeros(3, 3)
    for edge in spec["graph"]["edges"]:
        j, i = edge[0] - 1, edge[1] - 1  # edge j -> i: agent i receives from j, a_ij > 0
        adj[i, j] = sp.Rational(edge[2]) if len(edge) > 2 else 1
    H = sp.diag(*[sum(adj.row(i)) for i in range(3)])
    lhat = (sp.eye(3) + H).inv() * (H - adj)
    return sp.kronecker_product(sp.eye(3), A) - c * sp.kronecker_product(lhat, B * K)


def _sympy(X: fmpq_mat) -> sp.Matrix:
    return sp.Matrix(X.nrows(), X.ncols(), [sp.Rational(int(x.p), int(x.q)) for x in X.entries()])


def test_closed_loop_is_the_hand_computation_on_the_decimals_as_written() -> None:
    case = _case(THREE)
    Ac = closed_loop(case.design, loop_laplacian(case))
    assert _sympy(Ac) == _sympy_closed_loop(THREE)
    v = design_values(case.design)
    assert v.c == Fraction(7, 10) and v.theta == Fraction(3, 10) and v.A[0, 0] == fmpq(13, 20)
    assert standard_loop(case.design, loop_laplacian(case)).M == Ac == case_loop(_case(THREE.split("[compensator]")[0])).M


def test_consensus_projection_is_one_r_transpose_kron_the_block_and_commutes_with_the_closed_loop() -> None:
    case = _case(THREE)
    lhat = loop_laplacian(case)
    (null,) = _sympy(lhat).T.nullspace()  # the left null vector, normalized so that r^T 1 = 1
    r = [Fraction(int(x.p), int(x.q)) for x in null / sum(null)]
    A = design_values(case.design).A
    Pi = consensus_projection(r, eye(2))
    assert _sympy(consensus_projection([Fraction(1, 2), Fraction(1, 4), Fraction(1, 4)], A)) == sp.kronecker_product(
        sp.Matrix([[1], [1], [1]]) * sp.Matrix([[sp.Rational(1, 2), sp.Rational(1, 4), sp.Rational(1, 4)]]), _sympy(A))
    assert Pi * Pi == Pi  # a projection: r^T 1 = 1
    Ac = closed_loop(case.design, lhat)
    assert Ac * Pi == Pi * Ac == consensus_projection(r, A)  # A_c acts on the consensus direction as A


def test_floats_are_the_float_path_rounded_once() -> None:
    case = _case(THREE)
    d = case.design
    lhat = case.graph.normalized_laplacian(sparse=False)
    float_path = np.kron(np.eye(3), d.model.A) - d.c * np.kron(lhat, d.BK)
    exact = to_float(closed_loop(d, loop_laplacian(case)))
    assert np.allclose(exact, float_path, rtol=0, atol=1e-15)
    assert np.array_equal(to_float(loop_laplacian(case)), np.array(_sympy(loop_laplacian(case)), dtype=float))


def test_dare_gain_enters_as_its_binary_floats() -> None:
    case = _case(THREE.replace("K = [[0.35, -1.1]]", 'Q = "identity"\nR = "identity"'))
    v = design_values(case.design)
    assert np.array_equal(to_float(v.K), case.design.K)
    assert v.K[0, 0] == to_fmpq(float(case.design.K[0, 0]))  # the float's exact value, not a rounder rational
    assert v.Q == eye(2) and v.R == eye(1)


ATTACKS = [{"agent": 1, "channel": "actuator", "signal": "const", "amplitude": 0.5},
           {"agent": 2, "channel": "sensor", "signal": "const", "amplitude": -0.25, "vector": [1.0, 2.0]}]
X0 = [[1.0, -2.0], [0.5, 0.25], [-1.5, 3.0]]
XHAT0 = [[0.0, 1.0], [2.0, -1.0], [0.5, 0.5]]


def _attack_vectors(case: Case) -> tuple[np.ndarray, np.ndarray]:
    """The stacked constant actuator and sensor attacks of :data:`ATTACKS` (agent-major)."""
    N, n, m = case.graph.n, case.model.n, case.model.m
    ua, xa = np.zeros(N * m), np.zeros(N * n)
    ua[0:m] = 0.5
    xa[n:2 * n] = -0.25 * np.array([1.0, 2.0])
    return ua, xa


@pytest.mark.parametrize("start", [0, 2])
def test_resilient_loop_is_the_simulators_step(start: int) -> None:
    text = THREE.replace("theta = 0.3", f"theta = 0.3\nstart = {start}")
    case = _case(text, attack=ATTACKS, run={"steps": 4, "x0": X0, "xhat0": XHAT0})
    traj = simulate(case)
    on, off = (resilient_loop(case.design, loop_laplacian(case), active=a) for a in (True, False))
    ua, xa = _attack_vectors(case)
    for k in range(4):
        loop = on if k >= start else off
        z = np.concatenate([(traj.x[k] - traj.xhat[k]).ravel(), traj.d[k].ravel()])
        step = to_float(loop.M) @ z + to_float(loop.E_actuator) @ ua + to_float(loop.E_sensor) @ xa
        assert np.allclose(step[:6], (traj.x[k + 1] - traj.xhat[k + 1]).ravel(), rtol=1e-12, atol=1e-12)
        assert np.allclose(step[6:], traj.d[k + 1].ravel(), rtol=1e-12, atol=1e-12)
        assert np.allclose(to_float(loop.C_state) @ z, (traj.x[k] - traj.xhat[k]).ravel(), rtol=0, atol=0)
        # eps of x - xhat: the attack-free predictor's epshat removed
        assert np.allclose(to_float(loop.C_eps) @ z, (traj.eps[k] - traj.epshat[k]).ravel(), rtol=1e-12, atol=1e-12)


def test_standard_loop_is_the_simulators_step_and_its_eps() -> None:
    text = THREE.split("[compensator]")[0]
    case = _case(text, attack=ATTACKS, run={"steps": 3, "x0": X0})
    traj = simulate(case)
    loop = case_loop(case)
    ua, xa = _attack_vectors(case)
    for k in range(3):
        x = traj.x[k].ravel()
        step = to_float(loop.M) @ x + to_float(loop.E_actuator) @ ua + to_float(loop.E_sensor) @ xa
        assert np.allclose(step, traj.x[k + 1].ravel(), rtol=1e-12, atol=1e-12)
        assert np.allclose(to_float(loop.C_eps) @ x, traj.eps[k].ravel(), rtol=1e-12, atol=1e-12)


def test_injection_is_one_unit_on_every_listed_agent() -> None:
    loop = resilient_loop(_case(THREE).design, loop_laplacian(_case(THREE)))
    col = loop.injection("sensor", (0, 2), [1.0, -3.0])
    cols = loop.attack_input("sensor", (0, 2))
    assert cols.ncols() == 4 and col == cols * fmpq_mat([[1], [-3], [1], [-3]])
    assert loop.injection("actuator", (1,), [2.0]) == loop.attack_input("actuator", (1,)) * 2
    with pytest.raises(ValueError, match="channel is 'network'"):
        loop.attack_input("network", (0,))


LEADER = {"sign": -1, "listeners": [2], "K0": [[0.0, 0.0]]}


def test_pinned_laplacian_is_the_followers_block_and_drives_the_errors_to_the_leader() -> None:
    text = THREE.split("[compensator]")[0]
    case = _case(text, leader=LEADER, run={"steps": 3, "x0": X0})
    L = pinned_laplacian(case.graph, case.leader)
    assert loop_laplacian(case) == L
    from sim import augmented_graph

    full = augmented_graph(case.graph, case.leader).normalized_laplacian(sparse=False)
    assert np.allclose(to_float(L), full[1:, 1:], rtol=0, atol=1e-15)
    assert to_float(L)[1, 1] == pytest.approx(1.3 / 2.3)  # agent 2 hears agent 1 (0.3) and the leader (1)
    traj = simulate(case)
    loop = case_loop(case)
    for k in range(3):
        e = (traj.x[k] - traj.x_leader[k]).ravel()
        e_next = (traj.x[k + 1] - traj.x_leader[k + 1]).ravel()
        assert np.allclose(to_float(loop.M) @ e, e_next, rtol=1e-12, atol=1e-12)


def test_disagreement_loop_is_the_similarity_of_the_full_loop() -> None:
    case = _case(THREE)
    L = loop_laplacian(case)
    S, ltilde = deflation(L)
    assert S * L == ltilde * S
    for resilient in (False, True):
        full = (resilient_loop if resilient else standard_loop)(case.design, L)
        core = disagreement_loop(case.design, L, resilient)
        P = block_diagonal([kron(S, eye(2))] + ([kron(S, eye(1))] if resilient else []))  # S on x (and on d)
        assert P * full.M == core.M * P  # S z obeys the core loop
        assert P * full.E_actuator == core.E_actuator and P * full.E_sensor == core.E_sensor
        assert core.C_eps * P == full.C_eps  # the same eps, seen from the disagreement part


def test_deflation_refuses_a_pinned_laplacian() -> None:
    case = _case(THREE.split("[compensator]")[0], leader=LEADER)
    with pytest.raises(ValueError, match="Lhat 1 != 0"):
        deflation(loop_laplacian(case))


def test_resilient_loop_needs_a_compensator() -> None:
    case = _case(THREE.split("[compensator]")[0])
    with pytest.raises(ValueError, match="no \\[compensator\\]"):
        resilient_loop(case.design, loop_laplacian(case))
    with pytest.raises(ValueError, match="no \\[compensator\\]"):
        disagreement_loop(case.design, loop_laplacian(case), resilient=True)
    with pytest.raises(ValueError, match="no \\[compensator\\]"):
        resilient_pencil(case.design)


@pytest.mark.parametrize("leader", [False, True])
def test_resilient_loop_spectrum_is_the_union_of_its_mode_blocks(leader: bool) -> None:
    """``det(zI - M) = prod_i det(zI - R(lambda_i))`` over the eigenvalues of Lhat, exactly: the
    product is the resultant in ``lambda`` of Lhat's characteristic polynomial and
    ``det(zI - M0 - lambda M1)`` (THREE's Lhat has irrational eigenvalues); with a leader, on the pinned Laplacian."""
    extra = {"leader": {"K0": [[0.1, 0.2]], "listeners": [2], "sign": -1}} if leader else {}
    case = _case(THREE, **extra)
    lhat = loop_laplacian(case)
    pencil = resilient_pencil(case.design)
    z, lam = sp.symbols("z lam")
    v = design_values(case.design)
    n, m = v.n, v.m
    assert pencil.at(Fraction(0)) == block_diagonal([v.A, to_fmpq(v.theta) * eye(m)]) + fmpq_mat(
        [[0] * n + [-x for x in row] for row in v.B.tolist()] + [[0] * (n + m)] * m)  # [[A, -B], [0, theta I]]
    block = _sympy(pencil.M0) + lam * _sympy(pencil.M1)
    per_mode = sp.resultant(_sympy(lhat).charpoly(lam).as_expr(), (z * sp.eye(n + m) - block).det(), lam)
    whole = _sympy(resilient_loop(case.design, lhat).M).charpoly(z).as_expr()
    assert sp.expand(per_mode - whole) == 0


def test_attack_inputs_default_to_an_actuator_attack_on_everyone() -> None:
    assert attack_inputs(_case(THREE)) == [("actuator", (0, 1, 2))]
    assert attack_inputs(_case(THREE, attack=ATTACKS)) == [("actuator", (0,)), ("sensor", (1,))]


CYCLE = Digraph.from_edges([[1, 2], [2, 3], [3, 1, 0.5]], n_agents=3)


@pytest.mark.parametrize("normalized", [False, True])
def test_the_consensus_iteration_is_i_minus_step_l_and_the_simulator_runs_it(normalized: bool) -> None:
    M = consensus_iteration(CYCLE, "0.4", normalized=normalized)
    L = exact_normalized_laplacian(CYCLE) if normalized else exact_laplacian(CYCLE)
    assert M == eye(3) - fmpq(2, 5) * L
    states = consensus_states(M, [3, 0, "1/2"], 6)
    assert len(states) == 7 and states[1] == M * states[0] and states[0][2, 0] == fmpq(1, 2)
    run = consensus_run(CYCLE, 0.4, [3, 0, 0.5], 6, normalized=normalized)
    assert run.shape == (7, 3)
    assert np.allclose(run, np.hstack([to_float(x) for x in states]).T, rtol=0, atol=1e-12)


def test_consensus_long_run_decides_agreement_divergence_and_a_graph_without_a_spanning_tree() -> None:
    assert consensus_long_run(consensus_iteration(CYCLE, "0.5")).behaviour is CONVERGES
    assert consensus_long_run(consensus_iteration(CYCLE, 2)).behaviour is UNBOUNDED  # the step too large
    split = Digraph.from_edges([[1, 2], [3, 2]], n_agents=3)  # 1 and 3 hear nobody: no spanning tree
    assert consensus_long_run(consensus_iteration(split, "0.25")).behaviour is BOUNDED
    agreed = consensus_long_run(consensus_iteration(split, "0.25"), x0=[1, 0, 1])  # the two sources agree already
    assert agreed.behaviour is CONVERGES
    with pytest.raises(ValueError, match="M 1 != 1"):
        consensus_long_run(fmpq_mat([[1, 1], [0, 1]]))
