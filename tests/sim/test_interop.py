"""sim/interop.py: cases from python-control objects and arrays, validated by the one validator.

A case built from a ``control.StateSpace`` (or from the pair ``(A, B)``) is the case written by
hand: it simulates to the same trajectories, and its ``spec`` is a case file. ``dlqr``'s
``K`` is the paper's ``K`` as it is (both close the loop on ``A - B K``). Every bad
argument is a one-line CaseError that names it.
"""

from __future__ import annotations

import subprocess
import sys
from types import ModuleType
from typing import Any

import numpy as np
import pytest

from sim import Case, CaseError, case_from_statespace, case_to_toml, dare_gain, simulate
from sim.case import parse_spec, validate_spec
from sim.model import AgentModel

A2 = np.array([[1.0, 1.0], [0.0, 1.0]])  # double integrator
B2 = np.array([[0.0], [1.0]])
HAND_WRITTEN = """
[agents]
A = [[1, 1], [0, 1]]
B = [[0], [1]]
[graph]
name = "cycle:4"
[gain]
Q = "identity"
R = "identity"
c = 0.5
[compensator]
theta = 0.3
[[attack]]
agent = 2
channel = "actuator"
signal = "sin"
amplitude = 0.5
frequency = 0.2
start = 5
[run]
steps = 60
seed = 3
"""
ATTACK = {"agent": 2, "channel": "actuator", "signal": "sin", "amplitude": 0.5, "frequency": 0.2, "start": 5}

#: (A, B, Q, R) for the dlqr convention: SISO, an oscillator, and MIMO with weights that are not the identity.
DESIGNS = {
    "double-integrator": (A2, B2, np.eye(2), np.eye(1)),
    "oscillator": (np.array([[0.0, -1.0], [1.0, 0.0]]), B2, np.diag([2.0, 0.5]), np.array([[3.0]])),
    "mimo": (np.array([[1.1, 0.2, 0.0], [0.0, 0.9, 0.3], [0.1, 0.0, 1.2]]), np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]),
             np.array([[2.0, 0.5, 0.0], [0.5, 1.0, 0.0], [0.0, 0.0, 1.0]]), np.array([[1.0, 0.2], [0.2, 2.0]])),
}


@pytest.fixture
def control() -> ModuleType:
    return pytest.importorskip("control")


def _same_run(a: Case, b: Case) -> None:
    ta, tb = simulate(a), simulate(b)
    for name in ("x", "xhat", "d", "Gamma"):
        np.testing.assert_array_equal(getattr(ta, name), getattr(tb, name), err_msg=name)


def test_a_statespace_gives_the_case_written_by_hand(control: ModuleType) -> None:
    sys_ = control.ss(A2, B2, np.eye(2), np.zeros((2, 1)), dt=0.1)
    case = case_from_statespace(sys_, graph="cycle:4", c=0.5, Q=np.eye(2), R=np.eye(1), compensator={"theta": 0.3},
                                attacks=[ATTACK], run={"steps": 60, "seed": 3})
    by_hand = validate_spec(parse_spec(HAND_WRITTEN, "hand"), "hand")
    np.testing.assert_array_equal(case.design.K, by_hand.design.K)
    _same_run(case, by_hand)
    again = validate_spec(parse_spec(case_to_toml(case.spec), "written"), "written")  # the spec is a case file
    _same_run(case, again)
    assert np.max(np.abs(simulate(case).x[-1])) > 0  # a run that moved, not two zero trajectories


def test_a_pair_of_arrays_and_an_adjacency_give_the_same_case_as_the_names() -> None:
    cycle = np.roll(np.eye(4), 1, axis=0)  # a_ij = 1 for j -> j + 1: agent i receives from i - 1
    run = {"steps": 30, "x0": np.arange(8.0).reshape(4, 2)}
    named = case_from_statespace((A2, B2), graph="cycle:4", c=0.5, K=[[0.4, 1.2]], run=run)
    given = case_from_statespace((A2.tolist(), B2), graph=cycle, c=0.5, K=np.array([[0.4, 1.2]]), run=run)
    assert given.spec["graph"] == {"adjacency": cycle.tolist()}
    _same_run(named, given)


def test_only_a_and_b_of_the_system_enter_the_case(control: ModuleType) -> None:
    plain = control.ss(A2, B2, np.eye(2), np.zeros((2, 1)), dt=True)
    output = control.ss(A2, B2, [[1.0, 0.0]], [[2.0]], dt=0.05)  # another C, D != 0 and another sample time
    specs = [case_from_statespace(s, graph="path:3", c=1.0, Q="identity").spec for s in (plain, output)]
    assert specs[0] == specs[1]
    assert specs[0]["agents"] == {"A": A2.tolist(), "B": B2.tolist()}


@pytest.mark.parametrize("name", sorted(DESIGNS))
def test_dlqr_gain_is_the_papers_gain_as_it_is(control: ModuleType, name: str) -> None:
    A, B, Q, R = DESIGNS[name]
    K, S, E = control.dlqr(A, B, Q, R)
    suite = dare_gain(AgentModel.from_matrices(A, B), Q, R)
    tol = 1e-9 + 1e-9 * np.linalg.norm(K, 1)
    assert np.max(np.abs(suite.K - K)) <= tol  # no sign change: u = -K x is u_i = c K eps_i on a mode
    assert np.max(np.abs(suite.P - S)) <= 1e-9 + 1e-9 * np.linalg.norm(S, 1)
    closed = np.sort_complex(np.linalg.eigvals(A - B @ suite.K))  # the paper's A - c lambda BK at c lambda = 1
    assert np.max(np.abs(closed - np.sort_complex(E))) <= 1e-8
    assert np.max(np.abs(np.linalg.eigvals(A + B @ suite.K))) > 1  # the other sign would not be the design


def test_a_dlqr_gain_reaches_the_consensus_of_the_suites_own_design(control: ModuleType) -> None:
    K, _, _ = control.dlqr(A2, B2, np.eye(2), np.eye(1))
    run = {"steps": 80, "seed": 1}
    given = case_from_statespace(control.ss(A2, B2, np.eye(2), 0, dt=True), graph="complete:5", c=1.0, K=K, run=run)
    designed = case_from_statespace((A2, B2), graph="complete:5", c=1.0, Q="identity", R="identity", run=run)
    x_given, x_designed = simulate(given).x, simulate(designed).x
    np.testing.assert_allclose(x_given, x_designed, rtol=1e-8, atol=1e-8)
    spread = np.ptp(x_given, axis=1).max(axis=1)  # largest disagreement between agents, per step
    assert spread[-1] < 1e-3 * spread[0]
    flipped = case_from_statespace((A2, B2), graph="complete:5", c=1.0, K=-K, run=run)
    assert np.ptp(simulate(flipped).x[-1], axis=0).max() > spread[0]  # -K is not the same design


def _statespace_error(control: ModuleType, **overrides: Any) -> CaseError:
    args: dict[str, Any] = {"sys": control.ss(A2, B2, np.eye(2), 0, dt=True), "graph": "cycle:4", "c": 0.5, "Q": "identity"}
    args.update(overrides)
    with pytest.raises(CaseError) as info:
        case_from_statespace(args.pop("sys"), **args)
    return info.value


#: name -> (the arguments changed, given python-control; the argument named; a part of the message)
STATESPACE_ERRORS = {
    "continuous": (lambda c: {"sys": c.ss(A2, B2, np.eye(2), 0)},
                   "sys", "continuous-time system (dt = 0); discretize it with control.c2d"),
    "no timebase": (lambda c: {"sys": c.ss(A2, B2, np.eye(2), 0, dt=None)}, "sys", "unspecified timebase (dt = None)"),
    "transfer function": (lambda c: {"sys": c.tf([1], [1, 0.5], True)},
                          "sys", "expected a control.StateSpace or the pair (A, B); found TransferFunction"),
    "a triple": (lambda c: {"sys": (A2, B2, np.eye(2))}, "sys", "found a sequence of 3"),
    "siso K on mimo": (lambda c: {"sys": c.ss(DESIGNS["mimo"][0], DESIGNS["mimo"][1], np.eye(3), 0, dt=True), "Q": None,
                                  "K": c.dlqr(A2, B2, np.eye(2), np.eye(1))[0]}, "K", "gain.K: has shape 1 x 2; expected 2 x 3"),
    "dlqr tuple": (lambda c: {"Q": None, "K": c.dlqr(A2, B2, np.eye(2), np.eye(1))}, "K", "control.dlqr returns (K, S, E): pass K"),
    "nan in A": (lambda c: {"sys": c.ss([[1.0, np.nan], [0.0, 1.0]], B2, np.eye(2), 0, dt=True)},
                 "sys", "agents.A[1][2]: expected a finite real number; found nan"),
    "unstabilizable": (lambda c: {"sys": c.ss(A2, [[0.0], [0.0]], np.eye(2), 0, dt=True)}, "sys", "gain: expected (A, B) stabilizable"),
}


@pytest.mark.parametrize("name", sorted(STATESPACE_ERRORS))
def test_a_bad_system_or_gain_is_a_one_line_error_naming_it(control: ModuleType, name: str) -> None:
    overrides, argument, fragment = STATESPACE_ERRORS[name]
    error = _statespace_error(control, **overrides(control))
    assert error.field == argument and str(error).startswith(f"{argument}: ")
    assert fragment in str(error) and "\n" not in str(error)


#: name -> (the arguments changed from (A2, B2) on cycle:4 with Q; the argument named; a part of the message)
PAIR_ERRORS = {
    "nan in K": ({"Q": None, "K": [[np.nan, 1.0]]}, "K", "gain.K[1][1]: expected a finite real number; found nan"),
    "K a vector": ({"Q": None, "K": np.array([0.4, 1.2])}, "K", "expected a 2-D array (a matrix); found an array of shape (2,)"),
    "K not of Q": ({"K": [[0.4, 1.2]]}, "K", "expected the DARE gain of Q and R (control.dlqr(A, B, Q, R)[0]); found "
                   "one that differs from it by"),
    "K of another shape": ({"K": [[0.4, 1.2, 1.0]]}, "K", "expected the 1 x 2 DARE gain of Q and R"),
    "neither": ({"Q": None}, "K", "found neither"),
    "B rows": ({"B": [[0.0], [1.0], [2.0]]}, "sys", "agents.B: has 3 rows; expected 2"),
    "A ragged": ({"A": [[1.0, 1.0], [0.0]]}, "sys[0]", "expected a 2-D array of real numbers"),
    "A complex": ({"A": np.array([[1j, 0], [0, 1]])}, "sys[0]", "expected a 2-D array of real numbers"),
    "B a vector": ({"B": [0.0, 1.0]}, "sys[1]", "expected a 2-D array (a matrix); found an array of shape (2,)"),
    "unstabilizable": ({"B": [[0.0], [0.0]]}, "sys", "gain: expected (A, B) stabilizable"),
    "Q indefinite": ({"Q": np.diag([1.0, -1.0])}, "Q", "gain.Q: expected a positive definite matrix"),
    "R shape": ({"R": np.eye(2)}, "R", "gain.R: has shape 2 x 2; expected 1 x 1"),
    "c negative": ({"c": -1.0}, "c", "gain.c: expected a positive coupling gain"),
    "c text": ({"c": "0.5"}, "c", "expected a positive real number; found '0.5'"),
    "graph name": ({"graph": "ring:4"}, "graph", "graph.name: expected one of"),
    "graph without spanning tree": ({"graph": np.zeros((3, 3))}, "graph", "spanning tree"),
    "attack agent": ({"attacks": [{"agent": 9, "channel": "sensor", "signal": "const"}]}, "attacks", "attack[1].agent"),
    "attacks one table": ({"attacks": {"agent": 1, "channel": "sensor", "signal": "const"}},
                          "attacks", "expected a list of attack tables"),
    "run steps": ({"run": {"steps": 0}}, "run", "run.steps: expected an integer >= 1; found 0"),
    "run x0 shape": ({"run": {"x0": np.zeros((3, 2))}}, "run", "run.x0: has shape 3 x 2; expected 4 x 2"),
    "theta": ({"compensator": {"theta": -0.1}}, "compensator", "compensator.theta: expected a positive number"),
}


@pytest.mark.parametrize("name", sorted(PAIR_ERRORS))
def test_a_bad_argument_is_a_one_line_error_naming_it(name: str) -> None:
    overrides, argument, fragment = PAIR_ERRORS[name]
    args: dict[str, Any] = {"A": A2, "B": B2, "graph": "cycle:4", "c": 0.5, "Q": "identity"}
    args.update(overrides)
    with pytest.raises(CaseError) as info:
        case_from_statespace((args.pop("A"), args.pop("B")), **args)
    assert info.value.field == argument and str(info.value).startswith(f"{argument}: ")
    assert fragment in str(info.value) and "\n" not in str(info.value)


def test_without_python_control_the_statespace_builder_says_how_to_install_it(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "control", None)  # import control now raises ImportError
    with pytest.raises(ImportError) as info:
        case_from_statespace(object(), graph="cycle:3", c=1.0, Q="identity")
    assert "pip install control" in str(info.value) and "\n" not in str(info.value)
    assert case_from_statespace((A2, B2), graph="cycle:3", c=1.0, Q="identity").graph.n == 3  # a pair needs no control


def test_importing_sim_does_not_import_control() -> None:
    code = "import sys, sim; assert callable(sim.case_from_statespace); print('control' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_a_dlqr_gain_beside_its_weights_is_their_design_which_the_dare_check_sees(control: ModuleType) -> None:
    from verify.certify import certify

    A, B, Q, R = DESIGNS["mimo"]
    K, _, _ = control.dlqr(A, B, Q, R)
    sys_ = control.ss(A, B, np.eye(A.shape[0]), 0, dt=0.1)
    case = case_from_statespace(sys_, graph="cycle:3", c=0.5, K=K, Q=Q, R=R)
    assert case.spec["gain"] == case_from_statespace(sys_, graph="cycle:3", c=0.5, Q=Q, R=R).spec["gain"]
    assert "K" not in case.spec["gain"] and case.spec["gain"]["Q"] == np.asarray(Q, dtype=float).tolist()
    assert np.max(np.abs(case.design.K - K)) <= 1e-8 * max(1.0, np.max(np.abs(K)))
    assert "dare" in [v.id for v in certify(case)]
    alone = case_from_statespace(sys_, graph="cycle:3", c=0.5, K=K)
    assert "dare" not in [v.id for v in certify(alone)]  # K alone: no weights to check it against
    other, _, _ = control.dlqr(A, B, 4 * np.asarray(Q), R)
    with pytest.raises(CaseError, match=r"^K: expected the DARE gain of Q and R"):
        case_from_statespace(sys_, graph="cycle:3", c=0.5, K=other, Q=Q, R=R)
    with pytest.raises(CaseError, match=r"^K: .* differs from it by nan"):
        case_from_statespace(sys_, graph="cycle:3", c=0.5, K=np.full_like(K, np.nan), Q=Q, R=R)


def test_the_readmes_python_control_route_runs_and_its_weights_reach_the_dare_check(control: ModuleType) -> None:
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    block = readme.split("From python-control, in a notebook", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    assert "K=K, Q=Q, R=R" in block
    names: dict[str, Any] = {}
    exec(compile(block, "README.md (python-control)", "exec"), names)
    case, traj = names["case"], names["traj"]
    assert case.spec["gain"]["Q"] == [[1.0, 0.0], [0.0, 1.0]] and traj.x.shape[1] == 3
    from reports.certificate import Certificate

    cert = Certificate.from_case(case, "double integrator on cycle:3")
    assert [v.id for v in cert.checks][0] == "dare" and cert.region_png() is not None
