"""The executable claims: catalogue, paper instances, and re-verified counterexamples."""

from __future__ import annotations

import json

import numpy as np
import pytest

from reports.cli import main
from sim import Case, Digraph, simulate
from theorems import CATALOGUE_IDS, UnknownClaim, executable_claims, get_claim, run_claim
from theorems.attack_claims import check_theorem31, check_theorem32
from theorems.graph_claims import check_lemma2
from verify import Status


def test_every_executable_claim_has_a_catalogue_id_and_a_statement() -> None:
    claims = executable_claims()
    assert set(claims) <= set(CATALOGUE_IDS)
    for c in claims.values():
        assert c.statement and c.where and c.method
        assert c.hypotheses or c.check is None  # instance checks state their hypotheses
        assert c.check is not None or c.extra is not None


def test_unknown_id_names_the_known_ones() -> None:
    with pytest.raises(UnknownClaim, match="expected one of: laplacian-spectrum, lemma-1"):
        get_claim("theorem-9")


def test_lemma_2_counterexample_is_minimal_and_re_verifies() -> None:
    v = run_claim(get_claim("lemma-2"), examples=20, rng_seed=0)
    assert v.status is Status.REFUTED
    g = Digraph.from_edges(v.counterexample["graph"]["edges"], n_agents=v.counterexample["graph"]["agents"])
    assert g.n == 2
    L = g.normalized_laplacian(sparse=False)
    M = L.T @ L - 2 * L
    x = np.linalg.eigh((M + M.T) / 2)[1][:, -1]
    assert x @ M @ x > 0.1  # an explicit vector with x^T M x > 0
    assert check_lemma2(Digraph.named("example-1")).status is Status.REFUTED  # also on the paper's own graph


def test_paper_facts() -> None:
    assert run_claim(get_claim("example-1"), examples=0).status is Status.PROVED
    for claim_id in ("step-q2-positive", "step-eq-d8"):
        v = run_claim(get_claim(claim_id), examples=0)
        assert v.status is Status.REFUTED
        assert all(p["status"] == "refuted" for p in v.evidence["paper_instances"])
    t1 = run_claim(get_claim("theorem-1"), examples=0)
    assert t1.status is Status.HOLDS
    assert all(p["status"] == "proved" for p in t1.evidence["paper_instances"])


THEOREM_31_COUNTEREXAMPLE = {
    "agents": {"A": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]], "B": [[1.0, 0.0], [0.0, 1.0], [1.0, -1.0]]},
    "graph": {"edges": [[1, 2]], "agents": 2},
    "gain": {"Q": "identity", "R": "identity", "c": 1.0},
    "attack": [{"agent": 1, "channel": "actuator", "signal": "imp", "W": [[-1.0]], "f0": [1.0], "C": [[1.0], [1.0]]}],
}


def test_imp_attack_that_misses_the_mode_is_a_counterexample_to_theorem_31() -> None:
    """W = [-1] is IMP for A = diag(1, 1, -1), but B C = (1, 1, 0)^T never reaches A's -1 mode."""
    claim = get_claim("theorem-3.1")
    assert claim.failed_hypotheses(THEOREM_31_COUNTEREXAMPLE) == []
    assert check_theorem31(THEOREM_31_COUNTEREXAMPLE).status is Status.REFUTED
    traj = simulate(Case.from_dict({**THEOREM_31_COUNTEREXAMPLE, "run": {"steps": 400, "seed": 1}}))
    late, early = np.abs(traj.x[300:]).max(), np.abs(traj.x[100:200]).max()
    assert late < 1.5 * early  # the simulation agrees: no growth
    resonant = {**THEOREM_31_COUNTEREXAMPLE, "attack": [{**THEOREM_31_COUNTEREXAMPLE["attack"][0], "C": [[1.0], [0.0]]}]}
    assert check_theorem31(resonant).status is Status.PROVED  # B C = (1, 0, 1): it reaches the mode


def test_random_attack_on_a_root_destabilizes_single_integrators() -> None:
    spec = {"agents": {"model": "single-integrator"}, "graph": {"edges": [[1, 2]]}, "gain": {"K": [[0.6]], "c": 1.0},
            "attack": [{"agent": 1, "signal": "random"}]}
    assert check_theorem32(spec).status is Status.REFUTED  # a bounded input drives a random walk


def test_check_cli_is_deterministic_and_rejects_unknown_ids(capsys: pytest.CaptureFixture[str]) -> None:
    runs = []
    for _ in range(2):
        assert main(["check", "lemma-1", "theorem-3.2", "--examples", "8", "--seed", "4", "--json"]) == 0
        doc = json.loads(capsys.readouterr().out)
        for v in doc["claims"]:
            v["evidence"].pop("seconds")
        runs.append(doc)
    assert runs[0] == runs[1]
    assert main(["check", "lemma-7"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "expected one of: laplacian-spectrum" in err
    assert main(["claims", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert {c["id"] for c in listed["claims"]} == set(executable_claims())


def test_theorem_4_fails_on_the_papers_own_example() -> None:
    """Example 1, u_ac = 1 on agent 1 (a root): agent 3 tracks agent 2 with a constant lag, eps_3 -> 1/2."""
    from theorems.attack_claims import _example_1_case
    from theorems.effect_claims import check_theorem4

    out = check_theorem4(_example_1_case(1))
    assert out.status is Status.REFUTED
    traj = simulate(Case.from_dict({**_example_1_case(1), "run": {"steps": 200, "x0": [[1.0], [3.0], [-2.0], [5.0]]}}))
    assert abs(traj.eps[-1, 2, 0] - 0.5) < 1e-9  # the simulation agrees: eps_3 does not vanish
    assert check_theorem4(_example_1_case(3)).status is Status.PROVED  # attack on a non-root agent: it holds


def test_attack_free_corollary_holds_on_the_paper_designs() -> None:
    v = run_claim(get_claim("corollary-2.1"), examples=5, rng_seed=0)
    assert v.status is Status.HOLDS
    assert all(p["status"] == "proved" for p in v.evidence["paper_instances"])


THEOREM_5_COUNTEREXAMPLE = {
    "agents": {"A": [[0.0, -1.0], [1.0, 0.0]], "B": [[1.0], [0.0]]},
    "graph": {"edges": [[1, 2]], "agents": 2},
    "gain": {"Q": "identity", "R": "identity", "c": 4.366025},
    "compensator": {"theta": 0.05},
    "attack": [{"agent": 1, "channel": "actuator", "signal": "const", "amplitude": 1.0}],
}


def test_theorem_5_error_does_not_shrink_with_theta() -> None:
    from theorems.resilient_claims import check_theorem5

    claim = get_claim("theorem-5")
    assert claim.failed_hypotheses(THEOREM_5_COUNTEREXAMPLE) == []  # the ranges of Theorem 5 hold here
    out = check_theorem5(THEOREM_5_COUNTEREXAMPLE)
    assert out.status is Status.REFUTED
    finals = []
    for theta in (0.05, 0.01):  # the simulation agrees: a smaller theta does not shrink the error
        spec = {**THEOREM_5_COUNTEREXAMPLE, "compensator": {"theta": theta}, "run": {"steps": 3000, "seed": 2,
                "record_every": 100}}
        traj = simulate(Case.from_dict(spec))
        finals.append(np.abs(traj.x[-1] - traj.xhat[-1]).max())
    assert min(finals) > 0.5


def test_leaderless_figures_on_the_example_graph() -> None:
    from theorems.sim_claims import check_leaderless

    out = check_leaderless(Digraph.from_edges([[2, 1], [2, 3], [3, 4], [4, 5]]))
    s = out.evidence["statements"]
    assert s["s1a: agents 4 and 5 do not converge to the desired consensus value"] == "holds"
    # sin(k) is not IMP for eq. (d1): the root attack leaves the network bounded (no destabilization)
    assert s["s3a: the attack on agent 2 destabilizes the entire network"] == "fails"
    spec = {"agents": {"model": "oscillator"}, "graph": {"edges": [[2, 1], [2, 3], [3, 4], [4, 5]]},
            "gain": {"Q": "identity", "R": "identity", "c": out.evidence["c"]},
            "attack": [{"agent": 2, "signal": "sin"}], "run": {"steps": 2000, "seed": 1, "record_every": 50}}
    traj = simulate(Case.from_dict(spec))
    assert np.abs(traj.x).max() < 50  # the simulation agrees: bounded


def test_proof_steps() -> None:
    from theorems.proof_claims import check_d16, check_sum_bound

    from theorems.proof_claims import STEP_SUM_BOUND, _sum_bound_case

    out = check_sum_bound(_sum_bound_case(20, 1.0))  # c = 0.5: A_c nonsingular, the sum grows past the bound
    assert out.status is Status.REFUTED and out.evidence["lhs"] > out.evidence["norm_f_k"] / out.evidence["lambda_min_modulus"][0]
    assert check_sum_bound(_sum_bound_case(1, 1.0)).status is Status.HOLDS  # k = 1: the sum is f(0), within the bound
    # Example 1 as printed (c = 1): an eigenvalue of A_c is exactly 0, the bound is undefined, not violated
    assert STEP_SUM_BOUND.failed_hypotheses(_sum_bound_case(20, 1.0, 1, 1.0)) == [STEP_SUM_BOUND.hypotheses[3].name]
    spec = {"agents": {"model": "oscillator"}, "graph": {"edges": [[1, 2]]},
            "gain": {"Q": "identity", "R": "identity", "c": 4.5}, "compensator": {"theta": 0.2}}
    d16 = check_d16(spec)
    assert d16.status is Status.REFUTED and not d16.evidence["v_positive_definite"]
    v = run_claim(get_claim("theorem-2.3"), examples=0)
    assert v.status is Status.REFUTED  # Example 1: ||x(k)|| grows, the bound (15b) is a constant


def test_leader_follower_figures_on_the_example_graph() -> None:
    from theorems.sim_claims import check_leader_follower

    out = check_leader_follower(Digraph.from_edges([[2, 1], [2, 3], [3, 4], [4, 5]]))
    s = out.evidence["statements"]
    assert s["lf1: in healthy mode the agents follow the leader"] == "holds"
    assert s["lf2a: agents reachable from AUV 3 deviate"] == "holds"
    assert s["lf6b: with the compensator the agents achieve the desired behaviour"] == "fails"
    # the simulation agrees: with the compensator from t = 61 the constant attack leaves a steady error
    from sim import load_case
    from pathlib import Path

    traj = simulate(load_case(Path(__file__).resolve().parents[2] / "examples" / "auv-attack-2-compensated.toml"))
    assert np.abs(traj.x[-1] - traj.xhat[-1]).max() > 1.0


def test_counterexamples_are_cases_that_simulate_and_certify_accept(tmp_path) -> None:
    for claim_id in ("lemma-2", "theorem-3.1", "step-q2-positive"):
        v = run_claim(get_claim(claim_id), examples=20, rng_seed=0)
        assert v.status is Status.REFUTED
        path = tmp_path / f"{claim_id}.json"
        path.write_text(json.dumps({**v.counterexample, "run": {"steps": 5}}))
        assert main(["simulate", str(path), "--json"]) == 0
        assert main(["certify", str(path), "--json"]) == 0


LONG_RUN_CLAIMS = ("theorem-2.2", "theorem-2.3", "theorem-3.1", "theorem-3.2", "theorem-4", "corollary-1",
                   "corollary-2.1", "corollary-2.2", "corollary-2.3")


@pytest.mark.parametrize("claim_id", LONG_RUN_CLAIMS)
def test_every_exact_decision_of_a_claim_agrees_with_the_simulator(claim_id: str) -> None:
    """The mission's cross-check: instances drawn from the claim's own strategy, each exact long-run
    decision its conclusion rests on against the reference simulator's trend."""
    from hypothesis import HealthCheck, given, settings

    from sim import Case
    from theorems.linear import cross_check

    claim = get_claim(claim_id)
    seen = {"decisions": 0, "untold": 0}

    @settings(max_examples=6, suppress_health_check=list(HealthCheck), deadline=None)
    @given(claim.strategy())
    def run(data: dict) -> None:
        if claim.failed_hypotheses(data):
            return
        outcome = claim.check(data)
        if not outcome.decisions:
            return
        check = cross_check(Case.from_dict(data), outcome.decisions)
        assert not check.disagreements, check.disagreements
        seen["decisions"] += check.agreed + len(check.untold)
        seen["untold"] += len(check.untold)

    run()
    # some decisions told apart (floats cannot resolve eps -> 0 beside a state growing with an unstable A:
    # those are counted as untold, never as agreement)
    assert seen["decisions"] - seen["untold"] > 0
