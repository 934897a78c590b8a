"""theorems.strategies.cases: whole cases that load from JSON and simulate, hostile ones included."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategy_helpers import largest_radius, modes

from sim import Case, simulate
from theorems.strategies import agent_models, cases


@given(st.data())
def test_cases_load_from_json_and_simulate(data: st.DataObject) -> None:
    hostile = data.draw(st.booleans(), label="hostile")
    options = (
        {"models": agent_models(kind="any"), "inside": False, "compensator": True, "kinds": ("imp",), "targets": "non-root"}
        if hostile
        else {}
    )
    spec = data.draw(cases(max_steps=5, **options), label="spec")
    case = Case.from_dict(json.loads(json.dumps(spec)))
    trajectory = simulate(case)
    assert trajectory.x.shape == (case.run.steps + 1, case.graph.n, case.model.n)
    assert np.all(np.isfinite(trajectory.x))
    rho = largest_radius(case.model.A, case.design.BK, case.design.c, modes(case.graph))
    assert (rho > 1) if hostile else (rho < 1)
    if case.design.compensator is not None:
        assert 0 < case.design.compensator.theta < 1
    if hostile:
        roots = set(case.graph.root_set.tolist())
        assert case.design.compensator is not None
        assert all(a.signal.kind == "imp" and not roots & set(a.agents) for a in case.attacks)


def test_case_options_are_keyword_only() -> None:
    with pytest.raises(TypeError):
        cases(None)  # type: ignore[misc]
