"""Remark 3 (eq. 2q): the closer an intact agent is to the attack source, the larger its deviation.

Decided on the exact loop: the steady-state deviation of each intact agent against its graph
distance from the attacked agent (:func:`verify.loop.steady_sizes`: exact for a constant attack,
ball arithmetic for a sinusoid), "the more" read two ways (weak and strict) and reported apart.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse.csgraph import shortest_path

from sim import Case
from theorems.claim import Basis, Claim, Hypothesis, Instance, Outcome
from theorems.instances import CaseInstance
from theorems.plots import Figure, Panel, series
from flint import fmpq

from verify.attacks import model_marginally_stable
from verify import Status
from verify.kernel import schur_certificate, to_fmpq
from verify.loop import SteadySizes, steady_sizes
from verify.response import exact_signal
from verify.systems import consensus_projection
from verify.verdict import DecidedBy

from .fixtures import attacked_designs, example_1_case, oscillator_case
from .checks import NON_DEGENERATE, UNIT_WEIGHTS
from .claim_figures import run
from .hypotheses import COMPROMISED, MARGINAL, PROTOCOL, SINGLE_ATTACK, s_nonzero

#: The basis of an outcome on a constant attack: the exact steady-state gains of the exact loop (z = 1).
EXACT_GAINS = Basis(DecidedBy.EXACT, words="exact steady-state gains of the exact loop (z = 1)")
#: The basis of an outcome on a sinusoid: the steady-state gains at z = e^{i omega} enclosed by balls.
BALL_GAINS = Basis(DecidedBy.BALL_ARITHMETIC, words="ball arithmetic (steady-state gains of the exact loop at z = e^{i omega})")


#: A case in the remark's own setting (A = 1 marginally stable, unit weights, something coupled): each follower of
#: the path passes its in-neighbour's sinusoid on through a/(z - 1 + a), a = c K / 2 = 3/2, whose gain at z = e^i
#: exceeds 1, so the farther agent deviates more.
IN_SETTING_PATH = {"agents": {"A": [[1]], "B": [[1]]}, "graph": {"edges": [[1, 2], [2, 3], [3, 4]]},
                   "gain": {"K": [[1]], "c": 3}, "attack": [{"agent": 2, "channel": "actuator", "signal": "sin"}]}


def _steady(inst: CaseInstance) -> SteadySizes:
    """Steady sizes of every agent's deviation from the attack-free run, ``|G_i(z) f|`` (squared), exactly or as balls.

    ``M' = M - (1 r^T) kron A`` equals ``A_c`` on the disagreement subspace and is 0 on
    the consensus direction (the projector ``1 r^T kron I`` commutes with ``A_c``): when
    the attack does not drive the consensus direction (``S(k) = 0``) or ``A`` is Schur, the
    steady response is ``(z I - M')^-1 E``, defined for a marginally stable ``A`` too. ``E``
    is the table's exact injection (amplitude and direction as written), ``z = 1`` for a
    constant, ``e^{i omega}`` for a sinusoid of the written frequency ``omega``.

    Raises
    ------
    ZeroDivisionError
        When ``zI - M'`` is singular or its ball solve cannot certify it nonsingular.
    """
    case, loop = inst.case, inst.loop
    M = loop.M
    if not _schur_agent(case):
        M = M - consensus_projection(inst.left_null_vector, inst.values.A)
    atk = case.attacks[0]
    signal = exact_signal(atk.signal)
    E = loop.injection(atk.channel, atk.agents, signal.vector)
    omega = fmpq(0) if atk.signal.kind == "const" else to_fmpq(signal.frequency)
    return steady_sizes(M, E, case.model.n, omega)


def _schur_agent(case: Case) -> bool:
    return schur_certificate(case.model.A_exact if case.model.A_exact is not None else case.model.A).certified


def _steady_exists(inst: CaseInstance) -> bool:
    return _schur_agent(inst.case) or (model_marginally_stable(inst.case) and not s_nonzero(inst))


def _one_source(inst: CaseInstance) -> bool:
    """The one table attacks one agent, through the actuator, with a const or sin signal."""
    attack = inst.case.attacks[0]
    return attack.signal.kind in ("const", "sin") and attack.channel == "actuator" and len(attack.agents) == 1


def _intact_by_distance(inst: CaseInstance) -> tuple[dict[int, float], list[tuple[int, int]]]:
    """The graph distance of every intact agent reachable from the attacked one, and the pairs ``(i, j)`` of them
    with ``i`` closer than ``j`` (0-based): what "the closer, the more" compares."""
    case = inst.case
    src = case.attacks[0].agents[0]
    dist = shortest_path(case.graph.adjacency.T, indices=src, unweighted=True)
    intact = {i: float(dist[i]) for i in range(case.graph.n) if i != src and np.isfinite(dist[i])}
    return intact, [(i, j) for i in intact for j in intact if intact[i] < intact[j]]


def _something_to_compare(inst: CaseInstance) -> bool:
    """Two intact agents reachable from the attacked one at different graph distances from it."""
    return bool(_intact_by_distance(inst)[1])


def check_remark3(inst: CaseInstance) -> Outcome:
    """Steady deviation of intact agents against their distance from the attacked agent.

    Failure kinds: ``farther-deviates-more`` (against both readings of "the closer, the
    more") and ``equal-deviation`` (against the strict reading only: a closer agent
    deviates exactly as much, decided only where the sizes are exact, a constant attack).
    Every comparison is decided exactly (z = 1) or by disjoint balls (a sinusoid); a pair
    whose balls overlap leaves the instance inconclusive.
    """
    dist, pairs = _intact_by_distance(inst)
    intact = list(dist)
    try:
        sizes = _steady(inst)
    except ZeroDivisionError:
        return Outcome(Status.INCONCLUSIVE, "no steady deviation decided: zI - M' is singular, or its ball solve could "
                       "not certify it nonsingular", 0.0, {}, BALL_GAINS)
    basis = EXACT_GAINS if sizes.exact is not None else BALL_GAINS
    signs = {(i, j): sizes.compare(i, j) for i, j in pairs}
    more = [(i + 1, j + 1) for (i, j), sign in signs.items() if sign == 1]
    equal = [(i + 1, j + 1) for (i, j), sign in signs.items() if sign == 0]
    open_pairs = [(i + 1, j + 1) for (i, j), sign in signs.items() if sign is None]
    size = {i: sizes.size(i) for i in intact}
    evidence = {"distance": {str(i + 1): dist[i] for i in intact},
                "steady_deviation": {str(i + 1): size[i] for i in intact},
                "steady_deviation_squared": {str(i + 1): str(sizes.exact[i]) if sizes.exact is not None
                                             else sizes.balls[i].str(10, radius=True) for i in intact},
                "readings": {"weak (never less)": not more and not open_pairs,
                             "strict (always more)": not more and not equal and not open_pairs}}
    if more:
        i, j = more[0]
        return Outcome(Status.REFUTED, f"agent {j} is farther from the attacked agent than agent {i} but deviates more "
                       f"({size[j - 1]:.4g} > {size[i - 1]:.4g}): false under both readings of 'the closer, the more'",
                       -1.0, evidence, basis, kind="farther-deviates-more")
    if equal:
        i, j = equal[0]
        return Outcome(Status.REFUTED, f"agent {j} is farther from the attacked agent than agent {i} and deviates exactly "
                       f"as much ({size[j - 1]:.4g}): false under the strict reading of 'the more', true under the weak one",
                       -0.5, evidence, basis, kind="equal-deviation")
    if open_pairs:
        i, j = open_pairs[0]
        return Outcome(Status.INCONCLUSIVE, f"agents {i} and {j}: their steady deviations' balls overlap, so which is "
                       "larger is not decided", 0.0, evidence, basis)
    return Outcome(Status.HOLDS, f"over the {len(pairs)} pair(s) of intact agents at different distances from the "
                   "attacked agent, the closer one deviates more (" + basis.words + ")", 1.0, evidence, basis)


def deviation_by_distance(inst: CaseInstance) -> Figure:
    """Remark 3's figure: each intact agent's steady deviation (what the check compares) against its graph distance
    from the attacked agent, and the simulated deviation from the attack-free run over k."""
    dist, _ = _intact_by_distance(inst)
    sizes = _steady(inst)
    free, attacked = run(inst.without_attacks().spec, ("x",)), run(inst.spec, ("x",))
    deviation = np.linalg.norm(attacked.x - free.x, axis=2)

    def label(i: int) -> str:
        return f"agent {i + 1} (distance {dist[i]:g})"

    return Figure("remark-3: deviation against graph distance from the attacked agent", (
        Panel("steady deviation |G_i(z) f| of each intact agent reachable from the attacked one (the remark: "
              "decreasing in distance)", tuple(series(label(i), [sizes.size(i)], [dist[i]], points=True) for i in dist),
              x_label="graph distance from the attacked agent", y_label="steady deviation"),
        Panel("simulated deviation from the attack-free run", tuple(series(label(i), deviation[:, i], attacked.k)
                                                                   for i in dist), y_label="‖xᵢ − xᵢᶠʳᵉᵉ‖"),
    ))


REMARK_3 = Claim(
    id="remark-3", where="Remark 3 (eq. 2q)",
    statement="the closer the agent is to the source of the attack, the more its value will be deviated from the "
              "desired consensus",
    hypotheses=(SINGLE_ATTACK, COMPROMISED, PROTOCOL,
                Hypothesis("one attacked agent, actuator, const or sin", _one_source),
                Hypothesis("a steady deviation exists: A Schur, or A marginally stable and S(k) = 0 (exact)", _steady_exists),
                Hypothesis("something to compare: two intact agents reachable from the attacked one at different graph "
                           "distances from it", _something_to_compare)),
    check=check_remark3,
    figure=deviation_by_distance,
    paper_instances=lambda: [Instance("oscillators, u_3^a = sin(k) on agent 3 (non-root)", oscillator_case(3, {"signal": "sin"})),
                             Instance("Example 1 graph, u_ac = 1 on agent 3 (non-root)", example_1_case(3)),
                             Instance("constructed in the remark's setting: single integrators on the path 1 -> 2 -> 3 -> 4 "
                                      "(a_ij = 1), K = 1, c = 3, u_2^a = sin(k) on agent 2 (non-root)", IN_SETTING_PATH)],
    strategy=lambda: attacked_designs(kinds=("const", "sin"), channels=("actuator",), marginal=False, max_tables=1),
    failure_kinds=("farther-deviates-more", "equal-deviation"),
    setting=(MARGINAL, UNIT_WEIGHTS, NON_DEGENERATE),
    method="Steady-state deviation |G_i(z) f| of each intact agent (the exact loop's gains, on the disagreement "
           "subspace for a marginally stable A: exact at z = 1 for a constant attack, ball arithmetic at z = e^{i omega} "
           "for a sinusoid) against its graph distance from the attacked agent. "
           "'The more' is read two ways, reported apart as failure kinds: weak (a farther agent never deviates more) "
           "and strict (a closer agent always deviates more). With a marginally stable A and an attack on a root the "
           "consensus direction is driven and no steady deviation exists to compare. Counterexamples are ranked by the "
           "remark's own setting: a marginally stable A (Sec. III-B) and unit weights a_ij = 1 (eq. 2q), non-degenerate.",
    not_reached="sensor attacks, imp and random signals, several attacked agents (the remark speaks of one source)",
)


CLAIMS = (REMARK_3,)
