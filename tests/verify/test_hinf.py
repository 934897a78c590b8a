"""The hinf check: its systems are built exactly from the design as written, and the
kernel checks every certificate on those exact systems."""

from __future__ import annotations

import math
import tomllib
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from flint import fmpq, fmpq_mat

import verify.hinf as hinf_module
from sim import Case, load_case
from verify import Status
from verify.exact import eye, kron
from verify.hinf import (MAX_BRL_STATES, _evaluate, agent_systems, gain_systems, hinf_verdict, laplacian_structure,
                         loop_rows, network_gains)
from verify.hinf_norm import hinf_norm_brl, hinf_norm_sweep, is_brl_certificate
from verify.systems import case_loop, loop_laplacian

from test_certify import REPRO  # tests/verify is on sys.path (rootdir-less test folders)

LEADER = """[agents]
A = [[0.65, 0.54], [0.21, 0.48]]
B = [[0.08], [0.13]]
[graph]
edges = [[1, 2], [2, 3]]
[gain]
K = [[0.35, 0.3]]
c = 1.9
[compensator]
theta = 0.35
[leader]
K0 = [[0.0, 0.0]]
listeners = [1]
[[attack]]
agent = 2
channel = "{channel}"
signal = "const"
"""


def _load(tmp_path: Path, text: str) -> Case:
    path = tmp_path / "design.toml"
    path.write_text(text, encoding="utf-8")
    return load_case(path)


def _sympy_error_loop(text: str, lhat: sp.Matrix) -> sp.Matrix:
    """The loop on (x - xhat, d) from the decimals of the TOML text, by sympy."""
    spec = tomllib.loads(text, parse_float=sp.Rational)
    A, B, K = (sp.Matrix(x) for x in (spec["agents"]["A"], spec["agents"]["B"], spec["gain"]["K"]))
    c, theta = sp.Rational(spec["gain"]["c"]), sp.Rational(spec["compensator"]["theta"])
    N, m = lhat.shape[0], B.shape[1]
    kron = sp.kronecker_product
    return sp.Matrix(sp.BlockMatrix([[kron(sp.eye(N), A) - c * kron(lhat, B * K), -kron(sp.eye(N), B)],
                                     [theta * c * kron(lhat, K), theta * sp.eye(N * m)]]))


def _fmpq(M: sp.Matrix) -> fmpq_mat:
    return fmpq_mat([[fmpq(int(sp.fraction(x)[0]), int(sp.fraction(x)[1])) for x in M.row(i)] for i in range(M.rows)])


def test_systems_are_the_exact_loop_of_the_decimals(tmp_path: Path) -> None:
    case = _load(tmp_path, REPRO)
    systems = gain_systems(case)
    lhat = sp.Matrix([[0, 0], [sp.Rational(-1, 2), sp.Rational(1, 2)]])  # path:2, agent 1 -> agent 2
    assert np.array_equal(case.graph.normalized_laplacian(sparse=False), np.array(lhat, dtype=float))
    full = systems[0]
    assert full.A_exact == _fmpq(_sympy_error_loop(REPRO, lhat))
    assert full.A_exact[4, 4] == fmpq(3, 10)  # theta as written, not the binary value of 0.3
    for s in systems:
        assert s.A_exact is not None and s.A.shape[0] <= MAX_BRL_STATES
        for X, Y in ((s.A, s.A_exact), (s.B, s.B_exact), (s.C, s.C_exact)):
            assert X.shape == (Y.nrows(), Y.ncols())
            assert all(X[i, j] == float(Fraction(int(Y[i, j].p), int(Y[i, j].q)))
                       for i in range(X.shape[0]) for j in range(X.shape[1]))


def test_reproduction_has_an_infinite_gain_to_the_error_decided_exactly(tmp_path: Path) -> None:
    """The loop keeps a unit-circle eigenvalue that the attack reaches and x - xhat sees: no finite l2 gain,
    refuted with the pole, not left inconclusive."""
    v = hinf_verdict(_load(tmp_path, REPRO))
    assert v.status is Status.REFUTED and "is infinite" in v.summary
    to_error = [g for g in v.evidence["gains"] if g["system"].endswith("x - xhat")]
    assert to_error and all(g["status"] == "refuted" and g["gamma"] == "infinite" for g in to_error)
    assert all("on the unit circle" in g["pole"] or "outside" in g["pole"] for g in to_error)


@pytest.mark.parametrize("channel", ["actuator", "sensor"])
def test_proved_gains_hold_on_the_exact_system(tmp_path: Path, channel: str) -> None:
    text = LEADER.format(channel=channel)
    case = _load(tmp_path, text)
    v = hinf_verdict(case)
    assert v.status is Status.PROVED
    full = gain_systems(case)[0]
    half = sp.Rational(1, 2)  # the followers' block of leader -> 1 -> 2 -> 3
    lhat = sp.Matrix([[half, 0, 0], [-half, half, 0], [0, -half, half]])
    exact = _sympy_error_loop(text, lhat)
    assert full.A_exact == _fmpq(exact)
    D = np.zeros((full.C.shape[0], full.B.shape[1]))
    r = hinf_norm_brl(full.A, full.B, full.C, D, exact=(full.A_exact, full.B_exact, full.C_exact, D))
    assert r.status is Status.PROVED
    assert is_brl_certificate(_fmpq(exact), full.B_exact, full.C_exact, D, r.P, r.gamma_upper)


# --- the per-mode route -------------------------------------------------------------------------


def _case(graph: dict, comp: bool = False, leader: list[int] | None = None, model: str = "oscillator", c: float = 0.8,
          attack: list[dict] | None = None, weights: list[int] | None = None) -> Case:
    spec: dict = {"agents": {"model": model}, "graph": graph, "gain": {"Q": "identity", "R": "identity", "c": c}}
    if comp:
        spec["compensator"] = {"theta": 0.5}
    if leader:
        n = {"oscillator": 2, "single-integrator": 1}[model]
        spec["leader"] = {"K0": [[0.0] * n], "listeners": leader, **({"weights": weights} if weights else {})}
    if attack:
        spec["attack"] = attack
    return Case.from_dict(spec)


UNDIRECTED_PATH = {"edges": [[1, 2], [2, 1], [2, 3], [3, 2], [3, 4], [4, 3]]}
UNDIRECTED_STAR = {"edges": [[1, 2], [2, 1], [1, 3], [3, 1], [1, 4], [4, 1]]}


@pytest.mark.parametrize(("comp", "leader"), [(False, None), (True, None), (False, [1]), (True, [2])])
def test_agent_systems_assemble_the_exact_loop(comp: bool, leader: list[int] | None) -> None:
    """I kron M0 + Lhat kron M1 (and the inputs and outputs alike), permuted from agent-major to the loop's
    (e block, d block) order, is exactly verify.systems' loop."""
    case = _case({"name": "example-1"}, comp=comp, leader=leader)
    loop, L, parts = case_loop(case), loop_laplacian(case), agent_systems(case)
    N, n, m = L.nrows(), loop.n, loop.m
    k = parts.M0.nrows()
    order = [i * n + j if j < n else N * n + i * m + (j - n) for i in range(N) for j in range(k)]
    perm = fmpq_mat(N * k, N * k)
    for row, col in enumerate(order):
        perm[col, row] = 1  # agent-major coordinate `row` is the loop's coordinate `col`

    def assemble(X0: fmpq_mat, X1: fmpq_mat) -> fmpq_mat:
        return kron(eye(N), X0) + kron(L, X1)

    assert perm * assemble(parts.M0, parts.M1) * perm.transpose() == loop.M
    assert perm * assemble(*parts.inputs["actuator"]) == loop.E_actuator
    sensor = assemble(*parts.inputs["sensor"])
    assert perm * sensor == loop.E_sensor
    assert assemble(*parts.outputs["x - xhat"]) * perm.transpose() == loop.C_state
    assert assemble(*parts.outputs["eps"]) * perm.transpose() == loop.C_eps


def test_laplacian_structure_is_decided_exactly() -> None:
    cycle = laplacian_structure(loop_rows(_case({"name": "cycle:7"})))
    assert (cycle.kind, cycle.kappa_squared, cycle.real_spectrum) == ("normal", 1, False)
    path = laplacian_structure(loop_rows(_case(UNDIRECTED_PATH)))
    assert (path.kind, path.kappa_squared, path.real_spectrum) == ("symmetrizable", Fraction(3, 2), True)  # (1+2)/(1+1)
    ring = laplacian_structure(loop_rows(_case({"edges": [[1, 2], [2, 1], [2, 3], [3, 2], [3, 1], [1, 3]]})))
    assert (ring.kind, ring.kappa_squared) == ("normal", 1)  # symmetric with equal degrees
    assert laplacian_structure(loop_rows(_case({"name": "path:4"}))).kind == "general"
    assert laplacian_structure(loop_rows(_case({"name": "cycle:5"}, leader=[1]))).kind == "general"


@settings(max_examples=20, deadline=None)
@given(n=st.integers(3, 8), seed=st.integers(0, 2**16))
def test_symmetrizable_kappa_bounds_the_eigenvectors(n: int, seed: int) -> None:
    """For random weighted undirected graphs: the eigenvalues of Lhat are real and the eigenvector matrix
    V = Delta^-1/2 U has cond(V) <= sqrt(kappa_squared) (floats, to 1e-9)."""
    rng = np.random.default_rng(seed)
    edges = [[i + 1, i + 2, w] for i, w in zip(range(n - 1), rng.integers(1, 5, n - 1))]
    edges += [[j, i, w] for i, j, w in edges]
    case = _case({"edges": edges})
    s = laplacian_structure(loop_rows(case))
    assert s.kind in ("symmetrizable", "normal") and s.real_spectrum
    L = case.graph.normalized_laplacian(sparse=False)
    delta = 1 / (1 - np.diag(L))
    H = np.diag(np.sqrt(delta)) @ L @ np.diag(1 / np.sqrt(delta))
    assert np.allclose(H, H.T)
    _, U = np.linalg.eigh(H)
    V = np.diag(1 / np.sqrt(delta)) @ U
    assert np.allclose(L @ V, V @ np.diag(np.diag(np.linalg.solve(V, L @ V))))
    assert np.linalg.cond(V) <= math.sqrt(float(s.kappa_squared)) * (1 + 1e-9)


@pytest.mark.parametrize("case", [
    _case({"name": "cycle:4"}),  # normal
    _case(UNDIRECTED_PATH, leader=[1]),  # symmetrizable
    _case(UNDIRECTED_PATH, comp=True, leader=[1]),
    _case(UNDIRECTED_STAR, attack=[{"agent": 2, "channel": "sensor", "signal": "const"}]),
    _case({"edges": [[1, 2], [1, 3], [1, 4]]}, model="single-integrator", leader=[1, 2, 3, 4], weights=[4, 4, 4, 4]),
], ids=["cycle", "undirected-path-leader", "undirected-path-leader-resilient", "star-sensor", "small-gain"])
def test_per_mode_bounds_bracket_the_whole_loop(case: Case) -> None:
    """Upper bounds >= the whole loop's sweep value, lower bounds <= its certified bound; the route's
    gains are proved where the whole loop's are."""
    whole = [_evaluate(s)[1] for s in gain_systems(case)]
    gains = network_gains(case)
    assert [g.system for g in gains] == [w["system"] for w in whole]
    for g, w in zip(gains, whole):
        if w["status"] == "proved":
            assert g.status is Status.PROVED, g.detail
        if g.gamma_upper is not None:
            assert g.gamma_upper >= w["gamma_sweep_lower"]
        if g.gamma_lower is not None and w["gamma_upper"] is not None:
            assert g.gamma_lower <= w["gamma_upper"]
            assert g.gamma_upper is None or g.gamma_lower <= g.gamma_upper


def test_sensor_attack_misses_the_consensus_mode() -> None:
    """Without a leader the loop carries A's unit-circle eigenvalues, but a sensor attack enters through Lhat
    (E0 = 0), so the consensus mode is not excited: a finite gain to x - xhat is proved per mode."""
    case = _case(UNDIRECTED_STAR, attack=[{"agent": 2, "channel": "sensor", "signal": "const"}])
    to_state = network_gains(case)[0]
    assert to_state.system.endswith("x - xhat") and to_state.status is Status.PROVED
    s = gain_systems(case)[0]
    sweep = hinf_norm_sweep(s.A, s.B, s.C, np.zeros((s.C.shape[0], s.B.shape[1])))
    assert np.isfinite(sweep.gamma_lower) and sweep.gamma_lower <= to_state.gamma_upper


def test_large_cycle_is_bounded_on_both_sides() -> None:
    """cycle:300: eps's gain proved within 5 % of a rigorous lower bound; x - xhat has A's unit-circle
    eigenvalues in the consensus mode, which the attack on every agent reaches: infinite, refuted exactly."""
    x, eps = network_gains(_case({"name": "cycle:300"}))
    assert eps.status is Status.PROVED and eps.gamma_lower is not None
    assert eps.gamma_lower <= eps.gamma_upper <= 1.05 * eps.gamma_lower
    assert x.status is Status.REFUTED and x.gamma_upper is None
    assert x.pole is not None and "on the unit circle" in x.pole and x.evidence()["gamma"] == "infinite"


def test_verdict_takes_the_per_mode_route_and_has_a_size_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    case = _case({"name": "cycle:30"})  # 60 states > MAX_BRL_STATES
    v = hinf_verdict(case)
    assert 30 * 2 > MAX_BRL_STATES
    assert all("bound" in g for g in v.evidence["gains"])
    eps = v.evidence["gains"][1]
    assert eps["status"] == "proved" and eps["gamma_lower"] <= eps["gamma_upper"]
    monkeypatch.setattr(hinf_module, "MAX_HINF_AGENTS", 29)
    v = hinf_verdict(case)
    assert v.status is Status.INCONCLUSIVE and v.cases == 0
    assert v.summary.startswith("too large for this check (30 agents; limit MAX_HINF_AGENTS = 29)")


def test_an_unstable_mode_ends_the_cutting_at_once() -> None:
    """auv-diving (unstable A) on cycle:60 with c = 0.8: the modes near 0 leave A - c s BK unstable, so the
    per-mode bound stops within a few boxes (not MAX_GAIN_PIECES) and says where the float loop is not Schur."""
    case = Case.from_dict({"agents": {"model": "auv-diving"}, "graph": {"name": "cycle:60"},
                           "gain": {"Q": "identity", "R": "identity", "c": 0.8}})
    x, eps = network_gains(case)
    assert x.status is Status.REFUTED and x.pole is not None  # A's own modes (z = 1 first) in the consensus direction
    assert eps.status is Status.INCONCLUSIVE and eps.pieces <= 8
    radius = float(eps.detail.split("float spectral radius ")[1].split(" ")[0])
    assert radius > 1


@pytest.mark.parametrize("graph", ["cycle:10", "path:12", "random:15"])
def test_an_infinite_gain_is_refuted_alike_on_the_whole_loop_and_per_mode(graph: str) -> None:
    """Leaderless oscillators: the consensus direction carries A's rotation, which an actuator attack on
    every agent reaches and x - xhat sees; the exact whole loop (<= 40 states) and the consensus mode's block
    refute the same gain, and eps (blind to that direction) is not refuted by either."""
    case = _case({"name": graph})
    whole = {g["system"]: g for g in (_evaluate(s)[1] for s in gain_systems(case))}
    modal = {g.system: g for g in network_gains(case)}
    assert set(whole) == set(modal)
    for name, g in whole.items():
        refuted = g.get("gamma") == "infinite"
        assert refuted == (modal[name].status is Status.REFUTED) == name.endswith("x - xhat")
