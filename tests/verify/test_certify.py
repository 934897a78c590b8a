"""``certify``'s compensator check decides on the exact loop of the design as written.

Every small case here is also decided per Laplacian mode (:func:`verify.certify.compensator_mode_verdict`,
the route of loops past the exact whole-loop size), which must agree with the whole loop.

The designs are the issue's family: ``A = [[a, 1], [b, d]]`` with eigenvalues ``1 + delta``
and ``mu`` (``d = 1 + delta + mu - a``, ``b = a d - (1 + delta) mu``), ``B = I``,
``K = A - s I`` on the graph ``path:2``. Without a leader A's eigenvalues are eigenvalues
of the loop, so ``delta = 0`` gives spectral radius exactly 1, which no float loop can
carry (the entries are of size 1e6), and which the exact minimal polynomial refutes. Each design is written as TOML and read with
:func:`sim.load_case`, so its decimals flow as written; the expected status comes from
an independent exact computation (sympy: the loop from the decimals, its characteristic
polynomial factored over the rationals, each factor's roots to 40 digits).
"""

from __future__ import annotations

import tempfile
import tomllib
from decimal import Decimal, localcontext
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from sim import Case, load_case
from verify import Status, Verdict
from verify.certify import CHECK_IDS, CheckedDesign, certify, compensator_mode_verdict, compensator_verdict
from verify.systems import case_graph
from verify.loop import MAX_EXACT_LOOP_STATES, loop_states

REPRO = """[agents]
A = [[1000.9, 1.0], [-1000599.93, -999.7]]
B = [[1, 0], [0, 1]]
[graph]
name = "path:2"
[gain]
K = [[1000.4, 1.0], [-1000599.93, -1000.2]]
c = 2
[compensator]
theta = 0.3
"""


def _design_toml(a: str, mu: str, delta: str, s: str = "0.5", c: str = "2", theta: str = "0.3") -> str:
    with localcontext() as ctx:
        ctx.prec = 200
        A, M, lam, S = Decimal(a), Decimal(mu), 1 + Decimal(delta), Decimal(s)
        d = lam + M - A
        b = A * d - lam * M
        f = lambda x: format(x, "f")  # noqa: E731  plain digits, exact
        return (f"[agents]\nA = [[{f(A)}, 1.0], [{f(b)}, {f(d)}]]\nB = [[1, 0], [0, 1]]\n"
                f"[graph]\nname = \"path:2\"\n[gain]\nK = [[{f(A - S)}, 1.0], [{f(b)}, {f(d - S)}]]\nc = {c}\n"
                f"[compensator]\ntheta = {theta}\n")


def _load(tmp_path: Path, text: str, name: str = "design.toml") -> Case:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return load_case(path)


def _exact_radius_status(text: str, case: Case) -> Status:
    """The status the compensator check must give, from sympy on the decimals as written
    (the graph's weights from ``case``)."""
    spec = tomllib.loads(text, parse_float=lambda x: sp.Rational(x))
    A = sp.Matrix(spec["agents"]["A"])
    B = sp.Matrix(spec["agents"]["B"])
    K = sp.Matrix(spec["gain"]["K"])
    c = sp.Rational(spec["gain"]["c"])
    theta = sp.Rational(spec["compensator"]["theta"])
    adj = sp.Matrix([[sp.Rational(Fraction(float(x))) for x in row] for row in case.graph.adjacency.toarray()])
    N = adj.shape[0]
    D = sp.diag(*[sum(adj.row(i)) for i in range(N)])
    lhat = (sp.eye(N) + D).inv() * (D - adj)
    n, m = A.shape[0], B.shape[1]
    kron = sp.kronecker_product
    M = sp.Matrix(sp.BlockMatrix([
        [kron(sp.eye(N), A) - c * kron(lhat, B * K), -kron(sp.eye(N), B)],
        [theta * c * kron(lhat, K), theta * sp.eye(N * m)],
    ]))
    assert M.shape == (N * (n + m), N * (n + m))
    lam = sp.Symbol("lam")
    factors = sp.factor_list(M.charpoly(lam).as_expr(), lam)[1]
    radius = max(abs(r) for f, _ in factors for r in sp.Poly(f, lam).nroots(n=40, maxsteps=500))
    if abs(radius - 1) < sp.Float("1e-30", 40):
        return Status.REFUTED  # exactly on the unit circle: not Schur, decided by the exact roots
    assert abs(radius - 1) > sp.Float("1e-11", 40), "keep the designs out of the kernel's margin band"
    return Status.REFUTED if radius > 1 else Status.PROVED


def _whole_loop_agrees_with_modes(case: Case) -> Status:
    """The whole exact loop's status, after checking that the per-mode decision agrees with it:
    per-mode proves iff the whole loop proves, and refutes only where the whole loop refutes."""
    assert loop_states(case.design, case.graph.n) <= MAX_EXACT_LOOP_STATES  # the whole-loop route
    whole = compensator_verdict(case).status
    per = compensator_mode_verdict(case).status
    assert (per is Status.PROVED) == (whole is Status.PROVED), (whole, per)
    assert per is not Status.REFUTED or whole is Status.REFUTED, (whole, per)
    return whole


def test_reproduction_is_refuted_on_its_exact_unit_circle_root(tmp_path: Path) -> None:
    case = _load(tmp_path, REPRO)
    assert _exact_radius_status(REPRO, case) is Status.REFUTED  # the exact loop has radius exactly 1
    v = compensator_verdict(case)
    assert v.status is Status.REFUTED
    per = compensator_mode_verdict(case)
    assert per.status is Status.REFUTED and "z = 1 (on the unit circle" in per.summary
    assert "lambda = 0 " in per.summary  # the root agent's block [[A, -B], [0, theta I]]
    assert v.evidence["loop"]["radius_lower"] <= 1 <= v.evidence["loop"]["radius_upper"]
    assert {"re": 1.0, "im": 0.0, "location": "on", "multiplicity": 1} in v.evidence["witness_roots"]
    checks = {w.id: w for w in certify(case)}
    assert checks["compensator"].status is Status.REFUTED
    assert checks["consensus"].status is Status.PROVED  # A - c (1/2) BK = I/2 exactly
    assert checks["hinf"].status is Status.REFUTED  # the loop to x - xhat has an eigenvalue 1 the attack reaches
    assert "is infinite" in checks["hinf"].summary


VARIANTS = [
    (a, mu, delta)
    for a in ("1000.9", "2000.37", "1234.567", "3000.01", "999.99")
    for mu, delta in (("0.2", "0"), ("0.35", "0"), ("0.2", "1e-9"), ("0.35", "-1e-9"), ("0.2", "-1e-7"))
]


@pytest.mark.parametrize(("a", "mu", "delta"), VARIANTS)
def test_perturbed_digits_are_decided_as_the_exact_loop(tmp_path: Path, a: str, mu: str, delta: str) -> None:
    text = _design_toml(a, mu, delta)
    case = _load(tmp_path, text)
    expected = _exact_radius_status(text, case)
    assert expected is {"0": Status.REFUTED, "1e-9": Status.REFUTED}.get(delta, Status.PROVED)
    assert _whole_loop_agrees_with_modes(case) is expected


@settings(max_examples=25, deadline=None)
@given(
    st.integers(500_00, 9_000_00).map(lambda k: str(Decimal(k) / 100)),
    st.sampled_from(["0.2", "0.35", "-0.3", "0.05"]),
    st.sampled_from(["0", "0", "1e-9", "-1e-9", "3e-8", "-2e-6"]),
    st.sampled_from(["0.5", "0.25"]),
    st.sampled_from(["1", "2", "0.7"]),
    st.sampled_from(["0.3", "0.15", "0.65"]),
)
def test_random_designs_of_the_family_agree_with_sympy(a: str, mu: str, delta: str, s: str, c: str, theta: str) -> None:
    text = _design_toml(a, mu, delta, s, c, theta)
    with tempfile.TemporaryDirectory() as tmp:
        case = _load(Path(tmp), text)
    assert _whole_loop_agrees_with_modes(case) is _exact_radius_status(text, case)


def test_a_loop_past_the_exact_size_is_decided_per_mode_as_the_whole_loop_is(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import verify.certify as certify_module

    agents = MAX_EXACT_LOOP_STATES // 6 + 1  # n + m = 6 for the AUV model
    edges = ", ".join(f"[{i}, {i + 1}]" for i in range(1, agents))
    text = (f"[agents]\nmodel = \"auv-diving\"\n[graph]\nedges = [{edges}]\n"
            "[gain]\nQ = \"identity\"\nR = \"identity\"\nc = 2.0\n[compensator]\ntheta = 0.3\n"
            "[leader]\nsign = -1\nlisteners = [1]\n")
    case = _load(tmp_path, text)
    v = compensator_verdict(case)
    assert v.status is Status.PROVED, v.summary
    assert v.evidence["states"] == agents * 6 > MAX_EXACT_LOOP_STATES
    assert v.evidence["eigenvalues_enclosed"] == agents  # the pinned Laplacian: no zero mode
    assert "not computed" in v.evidence["gains"] and "per Laplacian mode" in v.evidence["method"]
    monkeypatch.setattr(certify_module, "MAX_EXACT_LOOP_STATES", agents * 6)
    whole = compensator_verdict(case)
    assert whole.status is Status.PROVED and "gains" in whole.evidence and isinstance(whole.evidence["gains"], list)


SMALL_GRAPHS = [
    ("oscillator", "cycle:6", 1.0, 0.3, None), ("oscillator", "cycle:12", 1.0, 0.3, "all"),
    ("oscillator", "random:15:4", 0.5, 0.5, "all"), ("oscillator", "star:8", 1.0, 0.05, "all"),
    ("auv-diving", "cycle:5", 2.0, 0.3, "all"), ("auv-diving", "random:9:2", 0.5, 0.1, "all"),
    ("auv-diving", "complete:4", 1.0, 0.3, None), ("auv-diving", "path:6", 2.0, 0.3, "first"),
    ("single-integrator", "random:20:5", 0.5, 0.5, None), ("single-integrator", "cycle:20", 1.0, 0.5, "first"),
]


@pytest.mark.parametrize(("model", "graph", "c", "theta", "listen"), SMALL_GRAPHS)
def test_per_mode_and_whole_loop_agree_on_balls_and_closed_forms(
        model: str, graph: str, c: float, theta: float, listen: str | None) -> None:
    """Named graphs whose modes are rigorous balls or closed forms (not only exact values),
    with and without a leader, on loops small enough for the whole exact loop."""
    spec: dict[str, Any] = {"agents": {"model": model}, "graph": {"name": graph},
                            "gain": {"Q": "identity", "R": "identity", "c": c}, "compensator": {"theta": theta}}
    n = int(graph.split(":")[1])
    if listen is not None:
        spec["leader"] = {"sign": -1, "listeners": list(range(1, n + 1)) if listen == "all" else [1]}
        if model != "auv-diving":
            spec["leader"]["K0"] = [[0.1] * (1 if model == "single-integrator" else 2)]
    case = Case.from_dict(spec)
    status = _whole_loop_agrees_with_modes(case)
    if listen is None and model != "single-integrator":
        assert status is Status.REFUTED  # lambda = 0 keeps A's eigenvalues on or outside the circle


def test_a_stable_leader_design_is_proved_on_its_exact_loop(tmp_path: Path) -> None:
    text = ("[agents]\nmodel = \"auv-diving\"\n[graph]\nedges = [[2, 1], [2, 3], [3, 4], [4, 5]]\n"
            "[gain]\nQ = \"identity\"\nR = \"identity\"\nc = 2.0\n[compensator]\ntheta = 0.3\n"
            "[leader]\nsign = -1\nlisteners = [2]\n")
    case = _load(tmp_path, text)
    v = compensator_verdict(case)
    assert v.status is Status.PROVED
    assert _whole_loop_agrees_with_modes(case) is Status.PROVED
    assert v.evidence["loop"]["radius_upper"] < 1
    assert all(isinstance(g["dc_gain_to_x_minus_xhat"], float) and np.isfinite(g["dc_gain_to_x_minus_xhat"])
               for g in v.evidence["gains"])


def test_large_networks_get_the_checks_that_scale_and_inconclusive_for_the_others(monkeypatch: pytest.MonkeyPatch) -> None:
    import verify.certify as certify_module
    from sim import Case
    from verify.certify import certify

    monkeypatch.setattr(certify_module, "MAX_SPECTRUM_AGENTS", 150)  # shows both guards on a quick size
    case = Case.from_dict({"agents": {"model": "single-integrator"}, "graph": {"name": "random:200"},
                           "gain": {"Q": [[1.0]], "R": [[1.0]], "c": 0.5}, "compensator": {"theta": 0.5},
                           "run": {"record": ["Gamma"]}})
    checks = {v.id: v for v in certify(case)}
    assert not checks["hinf"].summary.startswith("too large")  # per mode up to verify.hinf.MAX_HINF_AGENTS
    for cid in ("consensus", "sync-region", "compensator"):
        assert checks[cid].status is Status.INCONCLUSIVE
        assert checks[cid].summary.startswith("too large for this check (200 agents; limit MAX_SPECTRUM_AGENTS = 150)")
    assert checks["dare"].status is not Status.INCONCLUSIVE  # a check that scales still runs


def test_a_papers_design_checks_come_after_compensator_and_before_hinf_and_see_the_checks_graph() -> None:
    """The hook is called once, with the case, its design on the augmented graph and the spectrum
    that consensus read; its verdicts are placed between compensator and hinf, as given."""
    case = Case.from_dict({"agents": {"model": "auv-diving"}, "graph": {"name": "path:3"},
                           "leader": {"sign": -1, "listeners": [1]}, "gain": {"Q": "identity", "R": "identity", "c": 2.0},
                           "compensator": {"theta": 0.3}})
    seen: list[CheckedDesign] = []

    def planted(checked: CheckedDesign) -> list[Verdict]:
        seen.append(checked)
        return [Verdict(Status.HOLDS, "planted-a", "check", "a", {}), Verdict(Status.REFUTED, "planted-b", "check", "b", {})]

    ids = [v.id for v in certify(case, planted)]
    assert ids == ["dare", "consensus", "sync-region", "compensator", "planted-a", "planted-b", "hinf"]
    assert [v.id for v in certify(case)] == [i for i in ids if i in CHECK_IDS] == list(CHECK_IDS)
    (checked,) = seen
    assert checked.case is case and checked.design.graph.n == 4 == case_graph(case).n  # the leader's node 0 on top
    assert checked.spectrum is not None and checked.spectrum.count == 3
    with pytest.raises(ValueError, match="'hinf' of a paper-free check"):
        certify(case, lambda checked: [Verdict(Status.HOLDS, "hinf", "check", "a second hinf", {})])


@pytest.mark.parametrize(("model", "graph", "listen", "expected"), [
    ("auv-diving", "path:400", "first", Status.PROVED),  # exact modes 1/2 (pinned path)
    ("oscillator", "cycle:400", "all", Status.PROVED),  # one Perron disc of 400 eigenvalues
    ("oscillator", "cycle:400", None, Status.REFUTED),  # arcs; lambda = 0 keeps A's rotation
])
def test_past_the_dense_limits_compensator_is_decided(
        model: str, graph: str, listen: str | None, expected: Status) -> None:
    spec: dict[str, Any] = {"agents": {"model": model}, "graph": {"name": graph},
                            "gain": {"Q": "identity", "R": "identity", "c": 2.0 if model == "auv-diving" else 1.0},
                            "compensator": {"theta": 0.3}}
    n = int(graph.split(":")[1])
    if listen is not None:
        spec["leader"] = {"sign": -1, "listeners": list(range(1, n + 1)) if listen == "all" else [1]}
        if model == "oscillator":
            spec["leader"]["K0"] = [[0.1, 0.2]]
    checks = {v.id: v for v in certify(Case.from_dict(spec))}
    comp = checks["compensator"]
    assert comp.status is expected, comp.summary
    assert comp.evidence["eigenvalues_enclosed"] == n
    if expected is Status.REFUTED:  # the exact mode lambda = 0 is checked first and is the witness
        assert comp.evidence["modes"][-1]["lambda"] == {"re": 0.0, "im": 0.0} and "lambda = 0 " in comp.summary
        assert comp.evidence["mode_boxes_not_checked"] == 2 and "one witness decides" in comp.summary  # the two arcs
    else:
        assert comp.evidence["mode_boxes_not_checked"] == 0 and all(m["certified"] for m in comp.evidence["modes"])


def test_certify_decides_consensus_on_a_large_cycle_and_a_large_random_graph() -> None:
    from sim import Case
    from verify.certify import certify

    for graph in ("cycle:3000", "random:3000:2"):
        case = Case.from_dict({"agents": {"model": "oscillator"}, "graph": {"name": graph},
                               "gain": {"Q": "identity", "R": "identity", "c": 0.8}})
        checks = {v.id: v for v in certify(case)}
        assert checks["consensus"].status is Status.PROVED, (graph, checks["consensus"].summary)
        assert checks["consensus"].evidence["eigenvalues_enclosed"] == 2999


def test_a_root_agent_integrator_leaves_the_eigenvalue_one_in_the_loop_and_is_refuted() -> None:
    """Single integrators on the path 1 -> 2, K = 1, theta = 1/2: agent 1 has no in-neighbour,
    so its compensator never acts and x_1 - xhat_1 keeps A's eigenvalue 1."""
    case = Case.from_dict({"agents": {"A": [[1]], "B": [[1]]}, "graph": {"edges": [[1, 2]]},
                           "gain": {"K": [[1]], "c": 1}, "compensator": {"theta": 0.5},
                           "attack": [{"agent": 1, "signal": "const"}]})
    v = compensator_verdict(case)
    assert v.status is Status.REFUTED
    assert _whole_loop_agrees_with_modes(case) is Status.REFUTED
    assert "z = 1 (on the unit circle" in v.summary
    assert v.evidence["witness_roots"] == [{"re": 1.0, "im": 0.0, "location": "on", "multiplicity": 1}]
    assert v.evidence["initial_state_excites_x_minus_xhat"] is True
    (gain,) = v.evidence["gains"]
    assert gain["dc_gain_to_x_minus_xhat"] == "infinite (pole at z = 1)"  # exact, not a float near 1e16
    assert gain["excites_unit_circle_mode"] is True


def test_a_rotation_on_a_root_agent_is_refuted_at_its_complex_unit_circle_roots() -> None:
    """A rotation by the Pythagorean angle (cos, sin) = (3/5, 4/5): its roots are exactly on the
    circle though no float says so; the sensor attack on agent 2 reaches only agent 2's part."""
    case = Case.from_dict({"agents": {"A": [[Fraction(3, 5), Fraction(-4, 5)], [Fraction(4, 5), Fraction(3, 5)]],
                                      "B": [[0], [1]]},
                           "graph": {"edges": [[1, 2]]}, "gain": {"K": [[Fraction(1, 10), Fraction(1, 2)]], "c": 1},
                           "compensator": {"theta": 0.5}, "attack": [{"agent": 2, "channel": "sensor", "signal": "const"}]})
    v = compensator_verdict(case)
    assert v.status is Status.REFUTED
    assert _whole_loop_agrees_with_modes(case) is Status.REFUTED
    roots = {(round(r["re"], 12), round(r["im"], 12)) for r in v.evidence["witness_roots"]}
    assert roots == {(0.6, 0.8), (0.6, -0.8)}
    assert isinstance(v.evidence["gains"][0]["dc_gain_to_x_minus_xhat"], float)  # 1 is no pole here


HUGE = [
    ("[[1]]", "[[1]]", 'K = [[1e300]]', "0.5"),
    ("[[1e300]]", "[[1]]", 'K = [[1]]', "0.5"),
    ("[[1]]", "[[1]]", 'Q = [[1e300]]\nR = [[1]]', "0.5"),
    ("[[1]]", "[[1e200]]", 'Q = [[1]]\nR = [[1]]', "0.5"),
    ("[[1]]", "[[1]]", 'Q = [[1]]\nR = [[1e-300]]', "1e300"),
    ("[[1]]", "[[1]]", 'K = [[1]]', "1e309"),
]


@pytest.mark.parametrize(("A", "B", "gain", "theta"), HUGE)
def test_entries_at_the_edge_of_the_float_range_end_in_a_decision_or_a_refusal(
        tmp_path: Path, A: str, B: str, gain: str, theta: str) -> None:
    """Either the case is refused where it is read (one CaseError line: exit 2, naming the field)
    or every check ends in a verdict; no check fails inside (OverflowError, NaN from a solver)."""
    from sim import CaseError

    text = (f"[agents]\nA = {A}\nB = {B}\n[graph]\nedges = [[1, 2], [2, 1]]\n[gain]\n{gain}\nc = 1\n"
            f"[compensator]\ntheta = {theta}\n[[attack]]\nagent = 2\nsignal = \"const\"\n")
    try:
        case = _load(tmp_path, text)
    except CaseError as exc:
        assert "\n" not in str(exc) and "expected" in str(exc) and "found" in str(exc)
        return
    checks = {v.id: v for v in certify(case)}
    assert set(checks) <= set(CHECK_IDS) and "compensator" in checks
    for v in checks.values():
        assert v.status in Status and v.summary
    if "Q = [[1e300]]" in gain:
        assert checks["dare"].status is Status.PROVED  # P* = 1e300 (A = 1): enclosed exactly


def _integrators(a: Any, k: Any, theta: Any, c: Any = 1) -> Case:
    """Single integrators ``A = a`` on the path 1 -> 2: agent 1's compensator never acts, so
    ``a`` is an eigenvalue of the resilient loop; with ``lambda = 1/2``, ``a - c k / 2`` is the consensus mode."""
    return Case.from_dict({"agents": {"A": [[a]], "B": [[1]]}, "graph": {"edges": [[1, 2]]},
                           "gain": {"K": [[k]], "c": c}, "compensator": {"theta": theta}})


def _statuses(case: Case) -> dict[str, Status]:
    return {v.id: v.status for v in certify(case) if v.id in ("consensus", "compensator")}


#: (field, sign of the 1e-20 step) -> (consensus, compensator): consensus mode a - k / 2 = -1 and
#: the loop eigenvalue a = 1 on the circle; a step outward refutes, inward leaves a root inside
#: the circle by less than the margin (inconclusive); theta moves neither.
_EXPECTED = {
    ("a", -1): (Status.REFUTED, Status.INCONCLUSIVE),  # -1 - 1e-20 outside; 1 - 1e-20 inside
    ("a", 1): (Status.INCONCLUSIVE, Status.REFUTED),  # -1 + 1e-20 inside; 1 + 1e-20 outside
    ("k", -1): (Status.INCONCLUSIVE, Status.REFUTED),  # k = 4 - 1e-20: -1 + 5e-21 inside
    ("k", 1): (Status.REFUTED, Status.REFUTED),  # -1 - 5e-21 outside
}


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(["a", "k", "theta"]), st.sampled_from([-1, 0, 1]), st.booleans())
def test_exact_forms_and_twentieth_digit_perturbations_never_flip_a_verdict_to_the_wrong_side(
        field: str, sign: int, as_fraction: bool) -> None:
    """a = 1 (the root agent's integrator), k = 4 (consensus mode -1), theta = 1/2, each written as
    a decimal or as a Fraction, or moved by 1e-20 in one of them: the exact forms of one value give
    one verdict, each verdict is the side the exact perturbed value is on, nothing is ever proved."""
    values = {"a": Decimal(1), "k": Decimal(4), "theta": Decimal("0.5")}
    values[field] += sign * Decimal("1e-20")
    written = [Fraction(values[n]) if as_fraction else values[n] for n in ("a", "k", "theta")]
    statuses = _statuses(_integrators(*written))
    assert _whole_loop_agrees_with_modes(_integrators(*written)) is statuses["compensator"]
    assert statuses == _statuses(_integrators(*(Fraction(values[n]) for n in ("a", "k", "theta"))))
    assert Status.PROVED not in statuses.values()
    expected = _EXPECTED.get((field, sign), (Status.REFUTED, Status.REFUTED))
    assert (statuses["consensus"], statuses["compensator"]) == expected
