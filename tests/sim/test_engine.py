"""The simulator against an independent Kronecker implementation of eqs. (13)-(14)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sim.engine
from sim import Case, Digraph, consensus_run, simulate


def _attack_values(spec: dict[str, Any], dim: int, steps: int) -> np.ndarray:
    """Independent evaluation of a const / sin / imp signal for k = 0..steps."""
    k = np.arange(steps + 1)
    vec = np.asarray(spec.get("vector", np.ones(dim)), dtype=float)
    amp = spec.get("amplitude", 1.0)
    if spec["signal"] == "const":
        out = amp * np.outer(np.ones_like(k), vec)
    elif spec["signal"] == "sin":
        out = amp * np.outer(np.sin(spec.get("frequency", 1.0) * k + spec.get("phase", 0.0)), vec)
    else:
        W, f0 = np.asarray(spec["W"]), np.asarray(spec["f0"])
        out = np.array([amp * np.linalg.matrix_power(W, max(j - spec["start"], 0)) @ f0 for j in k])
    out[k < spec.get("start", 0)] = 0.0
    return out


def kronecker_reference(case: Case, spec: dict[str, Any]) -> dict[str, np.ndarray]:
    """x(k+1) = A_c x + (I kron B) f (eq. 13), f from eq. (14); resilient loop in the same form."""
    d = case.design
    A, B, K, c = d.model.A, d.model.B, d.K, d.c
    N, n, m = case.graph.n, A.shape[0], B.shape[1]
    Lhat = case.graph.normalized_laplacian(sparse=False)
    I = np.eye(N)
    Ac = np.kron(I, A) - c * np.kron(Lhat, B @ K)
    IB = np.kron(I, B)
    LK = np.kron(Lhat, K)
    steps = case.run.steps
    ua = np.zeros((steps + 1, N, m))
    xa = np.zeros((steps + 1, N, n))
    for atk in spec.get("attack", []):
        agents = np.atleast_1d(atk["agent"]) - 1
        target, dim = (ua, m) if atk["channel"] == "actuator" else (xa, n)
        target[:, agents, :] += _attack_values(atk, dim, steps)[:, None, :]
    x = case.run.x0.ravel().copy()
    xh = (case.run.xhat0 if case.run.xhat0 is not None else case.run.x0).ravel().copy()
    dd = np.zeros(N * m)
    comp = d.compensator
    xs, xhs, ds = [], [], []
    for k in range(steps + 1):
        xs.append(x), xhs.append(xh), ds.append(dd)
        f = -c * LK @ xa[k].ravel() + ua[k].ravel()  # eq. (14)
        active = comp is not None and k >= comp.start
        x_next = Ac @ x + IB @ (f - dd if active else f)
        if active:
            dd = comp.theta * (c * LK @ (x + xa[k].ravel() - xh) + dd)
        x, xh = x_next, Ac @ xh
    shape = lambda arrs, w: np.array(arrs).reshape(steps + 1, N, w)  # noqa: E731
    return {"x": shape(xs, n), "xhat": shape(xhs, n), "d": shape(ds, m)}


@st.composite
def attacked_cases(draw: st.DrawFn) -> dict[str, Any]:
    n_agents = draw(st.integers(2, 7))
    n = draw(st.integers(1, 3))
    m = draw(st.integers(1, 2))
    seed = draw(st.integers(0, 10**6))
    rng = np.random.default_rng(seed)
    graph = Digraph.random(n_agents, seed, roots=draw(st.integers(1, n_agents)), weighted=True)
    A = rng.uniform(-1, 1, (n, n))
    A /= max(1.0, np.max(np.abs(np.linalg.eigvals(A))))  # keep runs of moderate size
    attacks = []
    for _ in range(draw(st.integers(0, 3))):
        channel = draw(st.sampled_from(["actuator", "sensor"]))
        dim = m if channel == "actuator" else n
        kind = draw(st.sampled_from(["const", "sin", "imp"]))
        agents = draw(st.lists(st.integers(1, n_agents), min_size=1, max_size=3, unique=True))
        atk: dict[str, Any] = {
            "agent": agents if len(agents) > 1 else agents[0],
            "channel": channel,
            "signal": kind,
            "amplitude": draw(st.floats(0.1, 3.0)),
            "start": draw(st.integers(0, 6)),
        }
        if kind == "sin":
            atk.update(frequency=draw(st.floats(0.05, 3.0)), phase=draw(st.floats(-3, 3)))
        if kind == "imp":
            theta = draw(st.floats(0.0, np.pi))
            W = rng.uniform(-1, 1, (dim, dim))
            if dim == 2:
                W = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
            W /= max(1.0, np.max(np.abs(np.linalg.eigvals(W))))
            atk.update(W=W.tolist(), f0=rng.uniform(-1, 1, dim).tolist())
        attacks.append(atk)
    spec: dict[str, Any] = {
        "agents": {"A": A.tolist(), "B": rng.uniform(-1, 1, (n, m)).tolist()},
        "graph": {"edges": graph.edges(), "agents": n_agents},
        "gain": {"K": rng.uniform(-1, 1, (m, n)).tolist(), "c": draw(st.floats(0.1, 2.0))},
        "attack": attacks,
        "run": {
            "steps": draw(st.integers(1, 25)),
            "x0": rng.standard_normal((n_agents, n)).tolist(),
            "xhat0": rng.standard_normal((n_agents, n)).tolist(),
        },
    }
    if draw(st.booleans()):
        spec["compensator"] = {"theta": draw(st.floats(0.05, 1.0)), "start": draw(st.integers(0, 5))}
    return spec


def _close(a: np.ndarray, b: np.ndarray, rtol: float = 1e-10) -> bool:
    return bool(np.max(np.abs(a - b), initial=0.0) <= rtol * max(1.0, float(np.max(np.abs(b), initial=0.0))))


@given(attacked_cases())
def test_simulator_matches_the_kronecker_form(spec: dict[str, Any]) -> None:
    case = Case.from_dict(spec)
    traj = simulate(case)
    ref = kronecker_reference(case, spec)
    for name in ("x", "xhat", "d"):
        assert _close(getattr(traj, name), ref[name]), name
    Lhat = case.graph.normalized_laplacian(sparse=False)
    assert _close(traj.eps, -np.einsum("ij,kjn->kin", Lhat, traj.x))
    assert _close(traj.epsbar, -np.einsum("ij,kjn->kin", Lhat, traj.xc))
    assert _close(traj.epshat, -np.einsum("ij,kjn->kin", Lhat, traj.xhat))
    adj = case.graph.adjacency.toarray()
    gamma = [sum(np.sum((x[i] - x[j]) ** 2) for i, j in zip(*np.nonzero(adj))) for x in traj.x]
    assert _close(traj.Gamma, np.array(gamma))


@given(attacked_cases())
def test_sparse_path_and_subsampled_recording_agree(spec: dict[str, Any]) -> None:
    dense = simulate(Case.from_dict(spec))
    spec = {**spec, "run": {**spec["run"], "record_every": 3}}
    old = sim.engine._sparse_product
    try:
        sim.engine._sparse_product = lambda graph: True
        sparse = simulate(Case.from_dict(spec))
    finally:
        sim.engine._sparse_product = old
    keep = np.unique(np.r_[np.arange(0, dense.k[-1] + 1, 3), dense.k[-1]])
    assert sparse.k.tolist() == keep.tolist()
    for name in ("x", "xc", "xhat", "d", "eps", "epsbar", "epshat", "Gamma"):
        assert _close(getattr(sparse, name), getattr(dense, name)[keep]), name


def _example_1(**extra: Any) -> dict[str, Any]:
    return {
        "agents": {"model": "single-integrator"},
        "graph": {"name": "example-1"},
        "gain": {"K": [[1.0]], "c": 1.0},
        "run": {"steps": 80, "x0": [[1.0], [3.0], [-2.0], [5.0]]},
        **extra,
    }


def test_example_1_without_attack_reaches_the_average_of_agents_1_and_2() -> None:
    traj = simulate(Case.from_dict(_example_1()))
    assert np.allclose(traj.x[-1], 2.0, rtol=0, atol=1e-12)
    assert traj.Gamma[-1] < 1e-20


def test_example_1_under_a_constant_attack_on_agent_1_grows_without_consensus() -> None:
    traj = simulate(Case.from_dict(_example_1(attack=[{"agent": 1, "signal": "const"}])))
    growth = traj.x[-1, :, 0] - traj.x[-2, :, 0]
    assert np.allclose(growth, 0.5, atol=1e-9)  # each step adds the same amount: no bounded state
    assert traj.Gamma[-1] > 1.0


def test_predictor_ignores_attacks_and_compensator_stays_zero_without_attack() -> None:
    healthy = simulate(Case.from_dict(_example_1(compensator={"theta": 0.4})))
    attacked = simulate(Case.from_dict(_example_1(compensator={"theta": 0.4}, attack=[{"agent": 3, "signal": "sin"}])))
    assert np.array_equal(healthy.xhat, attacked.xhat)
    assert np.all(healthy.d == 0.0)
    assert np.any(attacked.d != 0.0)


def test_record_selects_fields() -> None:
    traj = simulate(Case.from_dict({**_example_1(), "run": {**_example_1()["run"], "record": ["x", "Gamma"]}}))
    assert traj.x is not None and traj.Gamma is not None
    assert traj.xhat is None and traj.d is None and traj.eps is None


def _leader_case(relay: str = "network", **extra: Any) -> dict[str, Any]:
    return {
        "agents": {"model": "auv-diving"},
        "graph": {"edges": [[2, 1], [2, 3], [3, 4], [4, 5]]},
        "gain": {"Q": "identity", "R": "identity", "c": 2.0},
        "leader": {"sign": -1, "listeners": [2], "relay": relay, "reference": {"signal": "sin", "frequency": 0.05}},
        "run": {"steps": 150, "seed": 1},
        **extra,
    }


def test_leader_follower_tracks_the_leader_when_its_input_is_relayed() -> None:
    traj = simulate(Case.from_dict(_leader_case()))
    assert np.max(np.abs(traj.x[-1] - traj.x_leader[-1])) < 1e-6
    assert np.max(np.abs(traj.x_leader)) > 0.1  # the reference moves the leader


def test_leader_follower_in_kronecker_form() -> None:
    case = Case.from_dict(_leader_case(relay="listeners", attack=[{"agent": 4, "signal": "const"}]))
    traj = simulate(case)
    d = case.design
    A, B, K, c = d.model.A, d.model.B, d.K, d.c
    N = case.graph.n
    adj = np.zeros((N + 1, N + 1))
    adj[1:, 1:] = case.graph.adjacency.toarray()
    adj[2, 0] = 1.0
    h = adj.sum(axis=1)
    Lhat = np.diag(1 / (1 + h)) @ (np.diag(h) - adj)
    Ac = np.kron(np.eye(N + 1), A) - c * np.kron(Lhat, B @ K)
    x = np.concatenate([traj.x_leader[0], traj.x[0].ravel()])
    listener = np.zeros(N + 1)
    listener[[0, 2]] = 1.0  # the leader applies u0, the one listener adds it
    attack = np.zeros((N + 1, 2))
    attack[4] = 1.0
    for k in range(case.run.steps):
        u0 = -case.leader.K0 @ x[:4] + np.sin(0.05 * k) * np.ones(2)
        x = Ac @ x + np.kron(np.eye(N + 1), B) @ (np.kron(listener, u0) + attack.ravel())
    assert _close(np.concatenate([traj.x_leader[-1], traj.x[-1].ravel()]), x)


def test_hundred_thousand_agents_run_with_sparse_laplacian() -> None:
    spec = {
        "agents": {"model": "oscillator"},
        "graph": {"name": "random:100000:5"},
        "gain": {"Q": "identity", "R": "identity", "c": 0.8},
        "attack": [{"agent": [1, 2, 3], "signal": "sin", "channel": "sensor"}],
        "compensator": {"theta": 0.3},
        "run": {"steps": 20, "record_every": 10, "record": ["x", "Gamma"]},
    }
    traj = simulate(Case.from_dict(spec))
    assert traj.x.shape == (3, 100_000, 2)
    assert np.all(np.isfinite(traj.x))


def _five_agents(steps: int) -> dict[str, Any]:
    return {"agents": {"model": "single-integrator"}, "graph": {"name": "path:5"},
            "gain": {"K": [[1.0]], "c": 0.5}, "run": {"steps": steps}}


def test_huge_runs_are_refused_before_any_allocation(monkeypatch: Any) -> None:
    """simulate() checks the run's work and memory first; certify, which never simulates, is not blocked."""
    import pytest

    from sim import CaseError
    from sim.case import MAX_AGENT_STEPS, MEMORY_BUDGET_BYTES, STEP_OVERHEAD_AGENTS

    made = []
    real_empty = np.empty
    monkeypatch.setattr(np, "empty", lambda shape, *a, **k: made.append(shape) or real_empty(shape, *a, **k))
    with pytest.raises(CaseError, match=r"^run\.steps: .*MAX_AGENT_STEPS") as work:
        simulate(Case.from_dict(_five_agents(10**9)))
    with pytest.raises(CaseError, match=r"^run\.steps: .*MEMORY_BUDGET_BYTES.*run\.record_every.*run\.record") as memory:
        simulate(Case.from_dict({**_five_agents(10**6), "graph": {"name": "path:50"}}))
    with pytest.raises(CaseError, match=r"^run\.steps: .*MAX_AGENT_STEPS"):  # a long run of one small network
        simulate(Case.from_dict({**_five_agents(6 * 10**6), "graph": {"name": "path:2"}}))
    assert all(np.prod(shape) < 10**4 for shape in made)  # refused before any large array was made
    assert "\n" not in str(work.value) and "\n" not in str(memory.value)
    assert MAX_AGENT_STEPS == 2 * 10**9 and MEMORY_BUDGET_BYTES == 2 * 2**30 and STEP_OVERHEAD_AGENTS == 400
    from sim.case import recorded_bytes

    small = Case.from_dict({**_five_agents(10_000_000), "run": {"steps": 10_000_000, "record_every": 10_000}})
    assert recorded_bytes(small.run, 5, 1, 1) <= MEMORY_BUDGET_BYTES  # the same run fits when it records less


# ------------------------------------------------------------------ the fast paths against a plain loop
def plain_loop(case: Case) -> dict[str, np.ndarray]:
    """The dynamics of ``sim.engine``'s docstring step by step: dense Lhat, each attack's ``Signal.stream``,
    the predictor always run; every field at every step."""
    from sim.case import augmented_graph

    d, run, leader = case.design, case.run, case.leader
    A, B, K, c = d.model.A, d.model.B, d.K, d.c
    n, m, N = A.shape[0], B.shape[1], case.graph.n
    graph = augmented_graph(case.graph, leader) if leader is not None else case.graph
    off, M = (1 if leader is not None else 0), graph.n
    L = graph.normalized_laplacian(sparse=False)
    rng = np.random.default_rng(run.seed)
    X = np.zeros((M, n))
    X[off:] = run.x0 if run.x0 is not None else rng.standard_normal((N, n))
    if leader is not None:
        X[0] = leader.x0 if leader.x0 is not None else rng.standard_normal(n)
    Xhat = X.copy()
    if run.xhat0 is not None:
        Xhat[off:] = run.xhat0
    D = np.zeros((M, m))
    streams = [(atk, atk.signal.stream(len(atk.agents))) for atk in case.attacks]
    reference = leader.reference.stream() if leader is not None else None
    out: dict[str, list[Any]] = {f: [] for f in ("x", "xc", "eps", "epsbar", "epshat", "xhat", "d", "Gamma", "x_leader")}
    recv, send, _ = graph.edge_arrays
    for k in range(run.steps + 1):
        Ua, Xa = np.zeros((M, m)), np.zeros((M, n))
        for atk, stream in streams:
            (Ua if atk.channel == "actuator" else Xa)[np.array(atk.agents) + off] += next(stream)
        Xc = X + Xa
        eps, epsbar, epshat = -L @ X, -L @ Xc, -L @ Xhat
        for f, v in (("x", X), ("xc", Xc), ("eps", eps), ("epsbar", epsbar), ("epshat", epshat), ("xhat", Xhat), ("d", D)):
            out[f].append(v[off:].copy())
        out["Gamma"].append(float(np.sum((X[recv] - X[send]) ** 2)))
        out["x_leader"].append(X[0].copy())
        U, Uhat = c * epsbar @ K.T, c * epshat @ K.T
        active = d.compensator is not None and k >= d.compensator.start
        if active:
            U = U - D
        if leader is not None:
            u0 = leader.sign * leader.K0 @ X[0] + next(reference)
            relay = np.arange(1, M) if leader.relay == "network" else np.array(leader.listeners) + 1
            for V in (U, Uhat):
                V[relay] += u0
                V[0] = u0
        U = U + Ua
        if active:
            D = d.compensator.theta * (c * (epshat - epsbar) @ K.T + D)
        X, Xhat = X @ A.T + U @ B.T, Xhat @ A.T + Uhat @ B.T
    return {f: np.array(v) for f, v in out.items()}


def _signal_tables(dim: int) -> list[dict[str, Any]]:
    W = np.diag(np.linspace(0.9, 0.5, dim)) + np.diag(np.full(dim - 1, 0.2), 1)
    return [
        {"signal": "const", "amplitude": 0.7, "vector": np.linspace(1.0, -1.0, dim).tolist(), "start": 2},
        {"signal": "sin", "frequency": 0.4, "phase": 0.3, "amplitude": 1.5},
        {"signal": "imp", "W": W.tolist(), "f0": np.linspace(1.0, 2.0, dim).tolist(), "start": 3},
        {"signal": "random", "amplitude": 0.5, "seed": 4, "start": 1},
    ]


def _every_attack(n: int, m: int, agents: int) -> list[dict[str, Any]]:
    """Each signal on each channel, on agents that overlap (1 and 2 twice) and are scattered (1 and the last)."""
    groups = [[1, 2], [2], [1, agents], [2, 3]]
    return [
        {"agent": groups[i], "channel": channel, **table}
        for channel, dim in (("actuator", m), ("sensor", n))
        for i, table in enumerate(_signal_tables(dim))
    ]


PLAIN_CASES = {
    "standard, every attack": {
        "agents": {"model": "auv-diving"}, "graph": {"name": "cycle:6"}, "gain": {"Q": "identity", "R": "identity", "c": 1.5},
        "attack": _every_attack(4, 2, 6), "run": {"steps": 30, "seed": 3},
    },
    "standard, x only, every third step": {
        "agents": {"model": "oscillator"}, "graph": {"name": "random:9:2"}, "gain": {"Q": "identity", "R": "identity", "c": 0.8},
        "attack": _every_attack(2, 1, 9)[::3], "run": {"steps": 31, "record": ["x", "eps"], "record_every": 3},
    },
    "resilient, every attack": {
        "agents": {"model": "oscillator"}, "graph": {"name": "random:8:1"}, "gain": {"Q": "identity", "R": "identity", "c": 0.8},
        "compensator": {"theta": 0.4, "start": 5}, "attack": _every_attack(2, 1, 8), "run": {"steps": 30, "seed": 1},
    },
    "resilient, sensor attacks, xc and d": {
        "agents": {"model": "auv-diving"}, "graph": {"name": "path:5"}, "gain": {"Q": "identity", "R": "identity", "c": 1.5},
        "compensator": {"theta": 0.6}, "attack": _every_attack(4, 2, 5)[4:],
        "run": {"steps": 25, "record": ["xc", "epsbar", "d", "Gamma"], "record_every": 4},
    },
    "leader relayed by the network, resilient": {
        "agents": {"model": "auv-diving"}, "graph": {"edges": [[2, 1], [2, 3], [3, 4], [4, 5]]},
        "gain": {"Q": "identity", "R": "identity", "c": 2.0}, "compensator": {"theta": 0.5, "start": 3},
        "leader": {"sign": -1, "listeners": [2], "reference": {"signal": "sin", "frequency": 0.05}},
        "attack": _every_attack(4, 2, 5), "run": {"steps": 30, "seed": 2},
    },
    "leader heard by its listeners, xhat0": {
        "agents": {"model": "oscillator"}, "graph": {"name": "path:5"}, "gain": {"Q": "identity", "R": "identity", "c": 0.9},
        "leader": {"K0": [[0.1, 0.4]], "listeners": [1, 3], "relay": "listeners", "x0": [1.0, -1.0],
                   "reference": {"signal": "random", "seed": 5}},
        "attack": _every_attack(2, 1, 5)[1::2],
        "run": {"steps": 27, "record": ["x", "xhat", "epshat"], "x0": np.eye(5, 2).tolist(), "xhat0": np.ones((5, 2)).tolist()},
    },
}
PATHS = {  # each forces one way of the engine that small cases do not take by default
    "default": {},
    "sparse Lhat": {"_sparse_product": lambda graph: True},
    "sparse Lhat, public product": {"_sparse_product": lambda graph: True, "csr_matvecs": None},
    "attacked rows listed": {"SLICE_SLACK_ROWS": 0},
    "one step a block": {"BLOCK_BYTES": 1},
    "one row a product": {"PRODUCT_MULTIPLY_ADDS": 1},
    "compiled": {"COMPILED_AGENT_STEPS": 0},
    "compiled, sparse Lhat, attacked rows listed, one step a block": {
        "COMPILED_AGENT_STEPS": 0, "_sparse_product": lambda graph: True, "SLICE_SLACK_ROWS": 0, "BLOCK_BYTES": 1},
}


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("name", PLAIN_CASES)
def test_every_path_of_the_engine_gives_the_plain_loop(name: str, path: str, monkeypatch: pytest.MonkeyPatch) -> None:
    for attr, value in PATHS[path].items():
        monkeypatch.setattr(sim.engine, attr, value)
    case = Case.from_dict(PLAIN_CASES[name])
    traj = simulate(case)
    ref = plain_loop(case)
    assert traj.k.tolist() == sorted(set(range(0, case.run.steps + 1, case.run.record_every)) | {case.run.steps})
    for f in ("x", "xc", "eps", "epsbar", "epshat", "xhat", "d", "Gamma", "x_leader"):
        got = getattr(traj, f)
        if f == "x_leader" and case.leader is None or f not in case.run.record and f != "x_leader":
            assert got is None, f
            continue
        assert got.shape == ref[f][traj.k].shape, f
        assert _close(got, ref[f][traj.k], rtol=1e-12), f
    if path == "default":  # the attacks move the run: the comparison covers their injection
        healthy = plain_loop(Case.from_dict({**PLAIN_CASES[name], "attack": []}))
        assert np.max(np.abs(ref["xc"][-1] - healthy["xc"][-1])) > 1e-3


def test_a_run_cut_into_blocks_gives_the_numbers_of_one_block(monkeypatch: pytest.MonkeyPatch) -> None:
    case = Case.from_dict(PLAIN_CASES["resilient, every attack"])
    whole = simulate(case)
    monkeypatch.setattr(sim.engine, "BLOCK_BYTES", 8 * 7 * 20)  # a few steps of attack values at a time
    monkeypatch.setattr(sim.engine, "PRODUCT_MULTIPLY_ADDS", 6)
    cut = simulate(case)
    for f in ("x", "xc", "eps", "epsbar", "epshat", "xhat", "d", "Gamma"):
        assert np.array_equal(getattr(cut, f), getattr(whole, f)), f


def test_runs_from_the_compiled_size_on_take_the_compiled_step(monkeypatch: pytest.MonkeyPatch) -> None:
    import sim.compiled

    case = Case.from_dict(PLAIN_CASES["resilient, every attack"])
    calls: list[int] = []
    real = sim.compiled.step_rows
    monkeypatch.setattr(sim.compiled, "step_rows", lambda *a: calls.append(1) or real(*a))
    agent_steps = case.graph.n * case.run.steps
    monkeypatch.setattr(sim.engine, "COMPILED_AGENT_STEPS", agent_steps + 1)
    simulate(case)
    assert not calls
    monkeypatch.setattr(sim.engine, "COMPILED_AGENT_STEPS", agent_steps)
    simulate(case)
    assert len(calls) == case.run.steps  # every step but the last, which only records


@given(attacked_cases())
def test_the_compiled_step_gives_the_numbers_of_the_numpy_passes(spec: dict[str, Any]) -> None:
    spec = {**spec, "run": {**spec["run"], "record": ["x", "xc", "xhat", "d", "eps", "epsbar", "epshat", "Gamma"]}}
    case = Case.from_dict(spec)
    passes = simulate(case)
    old = sim.engine.COMPILED_AGENT_STEPS
    try:
        sim.engine.COMPILED_AGENT_STEPS = 0
        compiled = simulate(case)
    finally:
        sim.engine.COMPILED_AGENT_STEPS = old
    scale = max(1.0, *(float(np.max(np.abs(getattr(passes, f)))) for f in ("x", "xhat", "d")))
    for f in ("x", "xc", "xhat", "d", "eps", "epsbar", "epshat", "Gamma"):
        a, b = getattr(compiled, f), getattr(passes, f)
        assert np.max(np.abs(a - b)) <= 1e-12 * (scale * scale if f == "Gamma" else scale), f


def test_consensus_run_iterates_i_minus_step_l_and_refuses_a_wrong_x0_or_negative_steps() -> None:
    path = Digraph.from_edges([[1, 2], [2, 1]], n_agents=2)  # L = [[1, -1], [-1, 1]], Lhat = L / 2
    assert consensus_run(path, 0.25, [1, 0], 1).tolist() == [[1, 0], [0.75, 0.25]]
    assert consensus_run(path, 0.25, [1, 0], 1, normalized=True).tolist() == [[1, 0], [0.875, 0.125]]
    with pytest.raises(ValueError, match="x0 has 1 entries; expected 2"):
        consensus_run(path, 0.5, [1], 3)
    with pytest.raises(ValueError, match="steps is -1"):
        consensus_run(path, 0.5, [1, 2], -1)
