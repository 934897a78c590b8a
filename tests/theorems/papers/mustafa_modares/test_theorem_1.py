"""Theorem 1: the consensus value, exact on the paper's designs and against the simulator."""

from __future__ import annotations

import numpy as np

from sim import Case, simulate
from theorems import get_claim, run_claim
from theorems.papers.mustafa_modares.fixtures import paper_designs
from theorems.papers.mustafa_modares.theorem_1 import THEOREM_1
from verify.attacks import exact_left_null_vector
from theorems.instances import CaseInstance
from verify import Status


def test_theorem_1_holds_and_is_proved_on_every_paper_design() -> None:
    t1 = run_claim(get_claim("theorem-1"), examples=0)
    assert t1.status is Status.HOLDS
    assert all(p["status"] == "proved" for p in t1.evidence["paper_instances"])


def test_the_consensus_value_is_the_simulators() -> None:
    """Example 1 without attack: x(k) -> 1 (r^T x(0)) (single integrators, A = 1)."""
    spec = paper_designs()[0].case
    assert THEOREM_1.failed_hypotheses(CaseInstance.parse(spec)) == []
    traj = simulate(Case.from_dict({**spec, "run": {"steps": 400, "x0": [[1.0], [3.0], [-2.0], [5.0]]}}))
    r = np.array([float(x) for x in exact_left_null_vector(Case.from_dict(spec).graph)])
    assert np.allclose(traj.x[-1, :, 0], r @ np.array([1.0, 3.0, -2.0, 5.0]), atol=1e-9)


def test_every_paper_design_has_a_complete_consensus_certificate_of_its_verdict() -> None:
    t1 = run_claim(get_claim("theorem-1"), examples=0)
    docs = {d["statement"]["instance"]: d for d in t1.certificates}
    assert sorted(docs) == sorted(p["instance"] for p in t1.evidence["paper_instances"])
    for p in t1.evidence["paper_instances"]:
        doc = docs[p["instance"]]
        assert doc["verdict"] == p["status"] and doc["statement"]["kind"] == "consensus"
        assert doc["steps"][-1]["schur"] is (p["status"] == "proved") and doc["rests_on_engine"] == []
    oscillator = next(d for d in t1.certificates if "oscillators" in d["statement"]["instance"])
    assert "DARE" in oscillator["derived_by"]["BK"]  # the gain is the engine's DARE solution, taken as given
