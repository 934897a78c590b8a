"""Sec. IV: Lemma 3, (d7)-(d8), Theorem 5 with several [[attack]] tables (the exact decision of x - xhat, its
simulator cross-check, the exactly decided hypotheses) and the steps of its proof (Q2, the Lyapunov function d16)."""

from __future__ import annotations

import dataclasses
import json
from collections import Counter
from fractions import Fraction
from decimal import Decimal
from typing import Any

import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings

from paper_helpers import CROSS_CHECK_HEALTH_CHECKS, DRAWS, RNG_SEED, case_lhat, random_weights
from sim import Case, Digraph, simulate
from theorems import get_claim, run_claim
from theorems.campaign import canonical
from theorems.crosscheck import agrees, cross_check, simulated_resilient_behaviour
from verify.response import ResilientDecision, resilient_inputs, resilient_response
from theorems.papers.mustafa_modares import theorem_5
from theorems.papers.mustafa_modares.fixtures import compensated_oscillator_case
from theorems.papers.mustafa_modares.theorem_5 import (
    THEOREM_5,
    check_d16,
    check_theorem5,
    diagonal_certificate,
    in_range_designs,
    pinned_counterexample,
    ranges_hold,
    step_q2_positive_check,
    theta_limits,
)
from theorems.families import SymbolicResult
from theorems.papers.mustafa_modares.theorem5_conditions import theorem5_readings
from verify.symbolic import GraphShape
from theorems.instances import CaseInstance
from verify import Status
from verify.exact import to_float
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, UNDECIDED
from verify.theta import LimitKind

#: Theorem 5's ranges hold here (exactly, some reading); x - xhat is bounded at theta = 0.05, unbounded at 0.4.
ROTATION = {
    "agents": {"A": [[0.0, -1.0], [1.0, 0.0]], "B": [[1.0], [0.0]]},
    "graph": {"edges": [[1, 2]], "agents": 2},
    "gain": {"Q": "identity", "R": "identity", "c": 4.366025},
    "compensator": {"theta": 0.05},
}


def _spec(*tables: dict[str, Any], theta: float = 0.05) -> dict[str, Any]:
    return {**ROTATION, "compensator": {"theta": theta}, "attack": list(tables)}


def _const(agent: int, amplitude: float = 1.0, channel: str = "actuator", **extra: Any) -> dict[str, Any]:
    return {"agent": agent, "channel": channel, "signal": "const", "amplitude": amplitude, **extra}


# --------------------------------------------------------------- the claim: several tables, hypotheses


def test_several_tables_are_in_the_claims_class() -> None:
    claim = get_claim("theorem-5")
    names = [h.name for h in claim.hypotheses]
    assert not any("one [[attack]] table" in n for n in names)
    assert "[[attack]]" not in claim.not_reached and claim.not_reached == theorem_5.NOT_REACHED
    spec = _spec(_const(1), {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5, "start": 3})
    assert claim.failed_hypotheses(CaseInstance.parse(spec)) == []
    out = check_theorem5(CaseInstance.parse(spec))
    assert out.evidence["tables"] == 2 and len(out.evidence["theta_to_0"]) == 2  # z = 1 and e^(+-i/2)
    assert [type(d) for d in out.decisions] == [ResilientDecision]


def test_ranges_hold_only_when_decided_exactly(monkeypatch: pytest.MonkeyPatch) -> None:
    spec = _spec(_const(1))
    assert ranges_hold(CaseInstance.parse(spec))
    real = theorem5_readings

    def undecided(*args: Any) -> list[Any]:  # the float comparisons hold, the rigorous ones are undecided
        from dataclasses import replace

        return [replace(r, c_ok=True, theta_ok=True, c_decided=None, theta_decided=True) for r in real(*args)]

    monkeypatch.setattr(theorem_5, "theorem5_readings", undecided)
    assert not ranges_hold(CaseInstance.parse(spec))
    assert THEOREM_5.failed_hypotheses(CaseInstance.parse(spec)) == ["c and theta in Theorem 5's ranges (some reading)"]


def test_an_unbounded_case_is_refuted_and_the_simulation_grows() -> None:
    spec = _spec(_const(1), theta=0.4)
    out = check_theorem5(CaseInstance.parse(spec))
    assert out.status is Status.REFUTED and out.kind == "unbounded"
    check = cross_check(Case.from_dict(spec), out.decisions)
    assert check.agreed == 1 and not check.disagreements
    sim = simulated_resilient_behaviour(Case.from_dict(spec))
    assert sim.behaviour == UNBOUNDED and sim.deterministic.growth > 10


def test_tables_at_one_frequency_are_summed_before_the_limit() -> None:
    """One exosystem for the const tables of one start: amplitudes add, opposite tables cancel exactly."""
    one = theta_limits(Case.from_dict(_spec(_const(1))))
    two = theta_limits(Case.from_dict(_spec(_const(1), _const(1, 0.5))))
    opposite = theta_limits(Case.from_dict(_spec(_const(1), _const(1, -1.0))))
    assert [x.kind for x in one] == [x.kind for x in two] == [LimitKind.PERSISTS]
    assert two[0].limit_amplitude == pytest.approx(1.5 * one[0].limit_amplitude)
    assert [(x.kind, x.order) for x in opposite] == [(LimitKind.VANISHES, None)]
    mixed = theta_limits(Case.from_dict(_spec(_const(1), {"agent": 1, "signal": "sin", "frequency": 0.5})))
    assert sorted(x.where for x in mixed) == ["z = 1", "z = e^(+-1/2 i)"]
    apart = theta_limits(Case.from_dict(_spec(_const(1), _const(1, -1.0, start=4))))  # each from its own start
    assert [(x.kind, x.order) for x in apart] == [(LimitKind.VANISHES, None)]
    spec = _spec(_const(1), _const(2, 0.5, start=4))
    assert [x.kind for x in theta_limits(Case.from_dict(spec))] == [LimitKind.PERSISTS]
    out = check_theorem5(CaseInstance.parse(spec))
    # the stronger kind first: this rotation design's loop leaves the circle inside the stated theta range
    assert out.status is Status.REFUTED and out.kind == "unbounded"
    over = out.evidence["bounded_for_every_theta"]
    assert over["bounded"] is False and over["x_minus_xhat_at_witness"] == UNBOUNDED
    assert Fraction(over["witness"]) ** 2 < Fraction(1, 2) and True in over["witness_in_the_range_of_the_readings_met"].values()
    at_witness = check_theorem5(CaseInstance.parse({**spec, "compensator": {"theta": float(Fraction(over["witness"]))}}))
    assert at_witness.status is Status.REFUTED and at_witness.kind == "unbounded"


def test_two_opposite_tables_cancel() -> None:
    for table in (_const(1), {"agent": 2, "channel": "sensor", "signal": "sin", "frequency": 0.5, "phase": 0.2}):
        spec = _spec(table, {**table, "amplitude": -1.0})
        assert resilient_response(Case.from_dict(spec)).behaviour == CONVERGES
        assert simulated_resilient_behaviour(Case.from_dict(spec)).behaviour == CONVERGES
        out = check_theorem5(CaseInstance.parse(spec))
        assert out.status is Status.PROVED and out.evidence["x_minus_xhat"] == CONVERGES


# ------------------------------------------------------------- property: exact against the simulator


@pytest.mark.slow
def test_exact_decision_agrees_with_the_simulator_on_the_claims_draws() -> None:
    """The claim's own strategy (one to three tables), each exact decision of x - xhat against the simulator.

    At most one random table per case: the simulator's random-walk test (GROWTH_RATIO over its horizon) can miss a
    walk whose replicas also carry a bounded random source (their variance fills the first window), a limit of the
    trend classifier, not of the exact decision.
    """
    tally: Counter[str] = Counter()

    @settings(max_examples=25, deadline=None, suppress_health_check=CROSS_CHECK_HEALTH_CHECKS)
    @given(in_range_designs())
    def run(spec: dict[str, Any]) -> None:
        assume(sum(t["signal"] == "random" for t in spec["attack"]) <= 1)
        case = Case.from_dict(canonical(spec))
        exact = resilient_response(case)
        simulated = simulated_resilient_behaviour(case)
        tally[f"tables {len(case.attacks)}"] += 1
        if UNDECIDED in (exact.behaviour, simulated.behaviour):
            tally["untold"] += 1
            return
        assert agrees(exact, simulated), f"exact {exact.behaviour} ({exact.detail}), simulated {simulated}"
        tally[exact.behaviour] += 1

    run()
    print(dict(tally))
    assert tally["tables 2"] + tally["tables 3"] > 0
    assert tally[UNBOUNDED] > 0 and tally[BOUNDED] + tally[CONVERGES] > 0
    assert tally["untold"] <= sum(tally[k] for k in (UNBOUNDED, BOUNDED, CONVERGES))


def test_paper_instances_keep_their_behaviour() -> None:
    for inst in THEOREM_5.paper_instances():
        case = Case.from_dict(inst.case)
        assert resilient_response(case).behaviour == BOUNDED
        assert {x.kind for x in theta_limits(case)} == {LimitKind.PERSISTS}  # the compensator fades out as theta -> 0


def test_every_exact_decision_of_the_claim_agrees_with_the_simulator() -> None:
    """As for the standard-protocol claims (paper_helpers.assert_decisions_agree_with_simulator), through the outcome's decisions and
    :func:`theorems.crosscheck.cross_check`; at most one random table (see above)."""
    seen: Counter[str] = Counter()

    @settings(max_examples=8, deadline=None, suppress_health_check=CROSS_CHECK_HEALTH_CHECKS)
    @given(THEOREM_5.strategy())
    def run(spec: dict[str, Any]) -> None:
        assume(sum(t["signal"] == "random" for t in spec["attack"]) <= 1)
        inst = THEOREM_5.prepare(spec)
        if THEOREM_5.failed_hypotheses(inst):
            return
        outcome = THEOREM_5.check(inst)
        check = cross_check(inst.case, outcome.decisions)
        assert not check.disagreements, check.disagreements
        seen["agreed"] += check.agreed
        seen["untold"] += len(check.untold)

    run()
    assert seen["agreed"] > 0


# ------------------------------------------------------------------ the paper's facts, Lemma 3 and (d8)


def test_the_printed_d8_and_q2_are_refuted_on_every_paper_instance() -> None:
    for claim_id in ("step-q2-positive", "step-eq-d8"):
        v = run_claim(get_claim(claim_id), examples=0)
        assert v.status is Status.REFUTED
        assert all(p["status"] == "refuted" for p in v.evidence["paper_instances"])
        assert not any("numeric" in p["decided_by"] for p in v.evidence["paper_instances"])  # no float decides


@pytest.mark.parametrize(("agents", "gain", "holds"), [
    ({"model": "oscillator"}, {"Q": "identity", "R": "identity", "c": 1.0}, True),
    ({"model": "auv-diving"}, {"Q": [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, Decimal("0.5"), 0], [0, 0, 0, 1]], "R": "identity", "c": 1}, True),
    ({"model": "oscillator"}, {"K": [[0.7, 0.0]], "c": 1.0}, False),  # K given: not the DARE design (d7)-(d8)
])
def test_the_d8_hypothesis_is_the_dare_design_decided_exactly(agents: dict, gain: dict, holds: bool) -> None:
    from theorems.papers.mustafa_modares.theorem_5 import STEP_EQ_D8, dare_assumptions

    inst = CaseInstance.parse({"agents": agents, "graph": {"name": "path:2"}, "gain": gain})
    assert dare_assumptions(inst) is holds
    assert STEP_EQ_D8.failed_hypotheses(inst) == ([] if holds else [STEP_EQ_D8.hypotheses[0].name])


def test_the_d8_hypothesis_rests_on_the_kernels_certificates(monkeypatch: pytest.MonkeyPatch) -> None:
    """An uncertified closed loop (or weights not exactly positive definite) leaves (d8)'s assumptions unmet."""
    import dataclasses

    from theorems.papers.mustafa_modares import theorem_5
    from verify.dare import design_riccati

    inst = CaseInstance.parse({"agents": {"model": "oscillator"}, "graph": {"name": "path:2"},
                               "gain": {"Q": "identity", "R": "identity", "c": 1.0}})
    sol = design_riccati(inst.case.design)
    uncertified = dataclasses.replace(sol, closed_loop=dataclasses.replace(sol.closed_loop, certified=False))
    monkeypatch.setattr(theorem_5, "design_riccati", lambda design: uncertified)
    assert not theorem_5.dare_assumptions(inst)
    monkeypatch.setattr(theorem_5, "design_riccati", lambda design: dataclasses.replace(sol, weights_positive_definite=False))
    assert not theorem_5.dare_assumptions(inst)


def test_theorem_5_needs_the_dare_gain_and_a_compensator() -> None:
    from theorems.papers.mustafa_modares.theorem_5 import DARE_AND_COMPENSATOR

    base = {"agents": {"model": "oscillator"}, "graph": {"name": "path:2"}, "compensator": {"theta": 0.3}}
    assert DARE_AND_COMPENSATOR.holds(CaseInstance.parse({**base, "gain": {"R": "identity", "c": 1.0}}))  # Q = I
    assert not DARE_AND_COMPENSATOR.holds(CaseInstance.parse({**base, "gain": {"K": [[0.7, 0.0]], "c": 1.0}}))
    assert not DARE_AND_COMPENSATOR.holds(CaseInstance.parse({"agents": base["agents"], "graph": base["graph"],
                                                             "gain": {"Q": "identity", "R": "identity", "c": 1.0}}))


def test_lemma_3_is_theorem_1_applied_to_the_predictor() -> None:
    lemma3, theorem1 = get_claim("lemma-3"), get_claim("theorem-1")
    assert lemma3.check is theorem1.check and lemma3.hypotheses == theorem1.hypotheses


THEOREM_5_COUNTEREXAMPLE = {
    "agents": {"A": [[0.0, -1.0], [1.0, 0.0]], "B": [[1.0], [0.0]]},
    "graph": {"edges": [[1, 2]], "agents": 2},
    "gain": {"Q": "identity", "R": "identity", "c": 4.366025},
    "compensator": {"theta": 0.05},
    "attack": [{"agent": 1, "channel": "actuator", "signal": "const", "amplitude": 1.0}],
}


def test_theorem_5_error_does_not_shrink_with_theta() -> None:
    claim = get_claim("theorem-5")
    assert claim.failed_hypotheses(CaseInstance.parse(THEOREM_5_COUNTEREXAMPLE)) == []  # the ranges of Theorem 5 hold here
    out = check_theorem5(CaseInstance.parse(THEOREM_5_COUNTEREXAMPLE))
    assert out.status is Status.REFUTED
    finals = []
    for theta in (0.05, 0.01):  # the simulation agrees: a smaller theta does not shrink the error
        spec = {**THEOREM_5_COUNTEREXAMPLE, "compensator": {"theta": theta}, "run": {"steps": 3000, "seed": 2,
                "record_every": 100}}
        traj = simulate(Case.from_dict(spec))
        finals.append(np.abs(traj.x[-1] - traj.xhat[-1]).max())
    assert min(finals) > 0.5


#: Single integrators on the path 1 -> 2 with Q1 = 1, R1 = 100 (K = 2 / (1 + sqrt(401))): Theorem 5's ranges hold
#: (lambda_m = 1/2, c in (4, 4.58)); agent 1 has no in-neighbour, so its compensator never acts (d_1+ = theta d_1).
INTEGRATORS = {"agents": {"A": [[1]], "B": [[1]]}, "graph": {"edges": [[1, 2]], "agents": 2},
               "gain": {"Q": [[1]], "R": [[100]], "c": 4.3}, "compensator": {"theta": 0.05}}


@pytest.mark.parametrize(("agent", "channel", "kind", "limit"), [
    (2, "actuator", "not-small", 2 * (1 + 401 ** 0.5) / 2 / 4.3),  # e_2 -> 2 u / (c K): the standard protocol's error
    (2, "sensor", "not-small", 1.0),
    (1, "sensor", "not-small", 1.0),  # agent 2 follows x_1 + x^a
    (1, "actuator", "unbounded", None),  # the root's error integrates u for every theta
])
def test_integrators_on_a_path_are_refuted_by_the_limit_theta_to_0(agent: int, channel: str, kind: str,
                                                                      limit: float | None) -> None:
    spec = {**INTEGRATORS, "attack": [{"agent": agent, "channel": channel, "signal": "const"}]}
    inst = CaseInstance.parse(spec)
    assert THEOREM_5.failed_hypotheses(inst) == []
    out = check_theorem5(inst)
    assert out.status is Status.REFUTED and out.kind == kind
    if limit is not None:
        [part] = out.evidence["theta_to_0"]
        assert (part["where"], part["kind"], part["order"], part["limit_loop_schur"]) == ("z = 1", LimitKind.PERSISTS, 0, True)
        assert part["limit_amplitude"] == pytest.approx(limit)
        assert "theta_grid" not in json.dumps(out.evidence, default=str)


def test_the_decision_is_the_limit_not_a_grid_of_theta() -> None:
    """The limit does not depend on the case's theta, and matches the float response at tiny thetas."""
    cases = [Case.from_dict({**INTEGRATORS, "compensator": {"theta": t},
                             "attack": [{"agent": 2, "signal": "const"}]}) for t in (0.05, 0.3)]
    a, b = (theta_limits(c) for c in cases)
    assert a == b or [dataclasses.astuple(x) for x in a] == [dataclasses.astuple(x) for x in b]
    sizes = []
    for theta in ("1e-3", "1e-5"):  # z = 1 is also the loop's (unexcited) consensus mode: iterate from rest
        li = resilient_inputs(cases[0], Fraction(theta))
        M, E, z = to_float(li.M), to_float(li.exosystems[0][1].E)[:, 0], np.zeros(li.M.nrows())
        for _ in range(400):
            z = M @ z + E
        sizes.append(np.linalg.norm(z[:li.states]))
    assert sizes == pytest.approx([a[0].limit_amplitude] * 2, rel=1e-2)
    assert not hasattr(theorem_5, "THETA_GRID")


def test_the_paper_oscillators_keep_a_nonzero_error_as_theta_goes_to_0() -> None:
    """Attack on the non-root agent 3 (scenario oscillator-attack-3-compensated): the phasor at e^(i) tends to the
    standard protocol's (the compensator d+ = theta (...) fades out), checked against float solves at small theta."""
    case = Case.from_dict(compensated_oscillator_case(3, {"signal": "sin"}))
    [part] = theta_limits(case)
    assert (part.kind, part.order, part.limit_loop_schur) == (LimitKind.PERSISTS, 0, True)
    li = resilient_inputs(case, Fraction("1e-6"))
    col = to_float(li.sinusoids[0][1].column)[:, 0]
    phasor = np.linalg.solve(np.exp(1j) * np.eye(li.M.nrows()) - to_float(li.M), col)[:li.states]
    assert np.linalg.norm(phasor) == pytest.approx(part.limit_amplitude, rel=1e-4)


def test_the_lyapunov_function_d16_is_not_positive_definite() -> None:
    spec = {"agents": {"model": "oscillator"}, "graph": {"edges": [[1, 2]]},
            "gain": {"Q": "identity", "R": "identity", "c": 4.5}, "compensator": {"theta": 0.2}}
    d16 = check_d16(CaseInstance.parse(spec))
    assert d16.status is Status.REFUTED and not d16.evidence["v_positive_definite"]


# ------------------------------------------------------------------ step-q2-positive, symbolically


@pytest.fixture(scope="module")
def q2() -> SymbolicResult:
    return step_q2_positive_check()


def test_q2_singular_for_every_graph(q2: SymbolicResult) -> None:
    assert q2.holds is False and q2.instances == 14
    json.dumps(q2.to_dict(), allow_nan=False)
    cx = q2.counterexample
    assert np.allclose(case_lhat(cx["graph"]) @ np.array(cx["x"], dtype=float), 0)
    for seed in range(10):
        g = Digraph.random(6, seed=seed, weighted=True)
        R2 = np.diag(np.random.default_rng(seed).uniform(0.5, 2.0, 6))
        assert np.allclose(R2 @ g.normalized_laplacian() @ np.ones(6), 0, atol=1e-12)


def test_q2_pinned_counterexample_has_complex_eigenvalues(q2: SymbolicResult) -> None:
    part = q2.parts[0]
    assert part.holds is False and part.instances == 66
    cx = part.counterexample
    assert cx["reason"] == "complex"
    lhat = case_lhat(cx["graph"])
    assert np.allclose(lhat, np.array(sp.Matrix(cx["Lhat_followers"]).evalf(), dtype=float), atol=1e-14)
    assert np.abs(np.linalg.eigvals(lhat).imag).max() > 1e-3


def test_pinned_defective_counterexample() -> None:
    """Leader -> 1 -> 2 with unit weights: Lhat = [[1/2, 0], [-1/2, 1/2]], a Jordan block."""
    cx = pinned_counterexample(GraphShape(3, ((0, 1), (1, 2)), leader=True))
    assert cx is not None and cx["reason"] == "defective"
    lhat = case_lhat(cx["graph"])
    lam = np.linalg.eigvals(lhat)
    assert np.allclose(lam, lam[0], atol=1e-6)
    assert np.linalg.matrix_rank(lhat - lam[0].real * np.eye(2), tol=1e-9) == 1


@pytest.mark.parametrize(
    "edges",
    [((0, 1), (1, 2), (2, 1)), ((0, 1), (1, 2), (2, 1), (2, 3), (3, 2)), ((0, 1), (0, 3), (1, 2), (2, 1))],
    ids=["mutual-pair", "mutual-path", "mutual-pair-plus-pinned"],
)
def test_pinned_certificate_confirmed_numerically(edges: tuple) -> None:
    shape = GraphShape(max(i for _, i in edges) + 1, edges, leader=True)
    R2 = diagonal_certificate(shape)
    assert R2 is not None and pinned_counterexample(shape) is None
    rng = np.random.default_rng(RNG_SEED + 2)
    weights = shape.weights()
    for _ in range(DRAWS):
        values = random_weights(rng, len(edges))
        lhat = case_lhat(shape.case_graph(list(values)))
        r2 = np.array(R2.subs(dict(zip(weights, values))).evalf(), dtype=float)
        X = r2 @ lhat
        assert np.all(np.diag(r2) > 0)
        assert np.allclose(X, X.T, rtol=1e-10, atol=1e-12)
        assert np.linalg.eigvalsh((X + X.T) / 2).min() > 0


def test_no_certificate_for_a_follower_cycle() -> None:
    cycle = GraphShape(4, ((0, 1), (1, 2), (2, 3), (3, 1)), leader=True)
    assert diagonal_certificate(cycle) is None
    cx = pinned_counterexample(cycle)
    assert cx is not None and np.abs(np.linalg.eigvals(case_lhat(cx["graph"])).imag).max() > 1e-3


def test_lemma_3_paper_designs_carry_the_consensus_certificates_of_theorem_1() -> None:
    v = run_claim(get_claim("lemma-3"), examples=0)
    statuses = {p["instance"]: p["status"] for p in v.evidence["paper_instances"]}
    assert {d["statement"]["instance"]: d["verdict"] for d in v.certificates} == statuses  # all proved here
    assert all(d["statement"]["kind"] == "consensus" and d["steps"] and not d["rests_on_engine"] for d in v.certificates)
