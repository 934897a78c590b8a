"""Remark 3 (eq. 2q): the closer an intact agent is to the attack source, the larger its deviation.

Decided numerically from the exact loop: the steady-state deviation of each intact agent
against its graph distance from the attacked agent, "the more" read two ways (weak and
strict) and reported apart.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.sparse.csgraph import shortest_path

from flint import fmpq_mat

from sim import Case
from theorems.claim import Basis, Claim, Hypothesis, Instance, Outcome
from theorems.linear import standard
from theorems.predicates import exact_left_null_vector, model_marginally_stable
from verify import Status
from verify.exact import kron, to_float
from verify.kernel import schur_certificate
from verify.systems import design_values
from verify.verdict import DecidedBy

from .fixtures import attacked_designs, example_1_case, oscillator_case
from .hypotheses import COMPROMISED, PROTOCOL, SINGLE_ATTACK, s_nonzero

#: Two steady deviations this close (relative) count as equal, for the strict reading of "more".
REMARK3_RTOL = 1e-9
#: The basis of every outcome: floating-point steady-state gains of the exact loop.
STEADY_GAINS = Basis(DecidedBy.NUMERIC, words="numeric (steady-state gains of the exact loop)")


def _steady(case: Case, i: int) -> float:
    """Steady size of agent i's deviation from the attack-free run, ``|G_i(z) f|``.

    ``M' = M - (1 r^T) kron A`` equals ``A_c`` on the disagreement subspace and is 0 on
    the consensus direction (the projector ``1 r^T kron I`` commutes with ``A_c``): when
    the attack does not drive the consensus direction (``S(k) = 0``) or ``A`` is Schur, the
    steady response is ``(z I - M')^-1 E``, defined for a marginally stable ``A`` too.
    """
    loop = standard(case)
    M = loop.M
    if not _schur_agent(case):
        one_r = fmpq_mat([[1]] * case.graph.n) * fmpq_mat([exact_left_null_vector(case.graph)])
        M = M - kron(one_r, design_values(case.design).A)
    n, nn = M.nrows(), case.model.n
    atk = case.attacks[0]
    s = atk.signal
    vec = s.vector if s.vector is not None else np.ones(s.dim)
    Mf, E = to_float(M), to_float(loop.injection(atk.channel, atk.agents, s.amplitude * vec))[:, 0]
    z = 1.0 if s.kind == "const" else np.exp(1j * s.frequency)
    G = np.linalg.solve(z * np.eye(n) - Mf, E)
    return float(np.linalg.norm(G[i * nn : (i + 1) * nn]))


def _schur_agent(case: Case) -> bool:
    return schur_certificate(case.model.A_exact if case.model.A_exact is not None else case.model.A).certified


def _steady_exists(spec: dict[str, Any]) -> bool:
    case = Case.from_dict(spec)
    return _schur_agent(case) or (model_marginally_stable(case) and not s_nonzero(spec))


def check_remark3(spec: dict[str, Any]) -> Outcome:
    """Steady deviation of intact agents against their distance from the attacked agent.

    Failure kinds: ``farther-deviates-more`` (against both readings of "the closer, the
    more") and ``equal-deviation`` (against the strict reading only: a closer agent
    deviates exactly as much, within ``REMARK3_RTOL``).
    """
    case = Case.from_dict(spec)
    src = case.attacks[0].agents[0]
    dist = shortest_path(case.graph.adjacency.T, indices=src, unweighted=True)
    intact = [i for i in range(case.graph.n) if i != src and np.isfinite(dist[i])]
    size = {i: _steady(case, i) for i in intact}
    pairs = [(i, j) for i in intact for j in intact if dist[i] < dist[j]]
    more = [(i + 1, j + 1) for i, j in pairs if size[j] > size[i] * (1 + REMARK3_RTOL) + 1e-300]
    equal = [(i + 1, j + 1) for i, j in pairs if abs(size[j] - size[i]) <= REMARK3_RTOL * max(size[i], size[j])]
    evidence = {"distance": {str(i + 1): float(dist[i]) for i in intact},
                "steady_deviation": {str(i + 1): size[i] for i in intact},
                "readings": {"weak (never less)": not more, "strict (always more)": not more and not equal}}
    if more:
        i, j = more[0]
        return Outcome(Status.REFUTED, f"agent {j} is farther from the attacked agent than agent {i} but deviates more "
                       f"({size[j - 1]:.4g} > {size[i - 1]:.4g}): false under both readings of 'the closer, the more'",
                       -1.0, evidence, spec, STEADY_GAINS, kind="farther-deviates-more")
    if equal:
        i, j = equal[0]
        return Outcome(Status.REFUTED, f"agent {j} is farther from the attacked agent than agent {i} and deviates exactly "
                       f"as much ({size[j - 1]:.4g}): false under the strict reading of 'the more', true under the weak one",
                       -0.5, evidence, spec, STEADY_GAINS, kind="equal-deviation")
    return Outcome(Status.HOLDS, "deviation decreases strictly with distance here", 1.0, evidence, spec, STEADY_GAINS)


REMARK_3 = Claim(
    id="remark-3", where="Remark 3 (eq. 2q)",
    statement="the closer the agent is to the source of the attack, the more its value will be deviated from the "
              "desired consensus",
    hypotheses=(SINGLE_ATTACK, COMPROMISED, PROTOCOL,
                Hypothesis("one attacked agent, actuator, const or sin", lambda s: s["attack"][0]["signal"] in ("const", "sin")
                           and s["attack"][0].get("channel", "actuator") == "actuator"
                           and not isinstance(s["attack"][0]["agent"], list)),
                Hypothesis("a steady deviation exists: A Schur, or A marginally stable and S(k) = 0 (exact)", _steady_exists)),
    check=check_remark3,
    paper_instances=lambda: [Instance("oscillators, u_3^a = sin(k) on agent 3 (non-root)", oscillator_case(3, {"signal": "sin"})),
                             Instance("Example 1 graph, u_ac = 1 on agent 3 (non-root)", example_1_case(3))],
    strategy=lambda: attacked_designs(kinds=("const", "sin"), channels=("actuator",), marginal=False, max_tables=1),
    failure_kinds=("farther-deviates-more", "equal-deviation"),
    method="Steady-state deviation |G_i(z) f| of each intact agent (numeric gains of the exact loop, on the "
           "disagreement subspace for a marginally stable A) against its graph distance from the attacked agent. "
           "'The more' is read two ways, reported apart as failure kinds: weak (a farther agent never deviates more) "
           "and strict (a closer agent always deviates more). With a marginally stable A and an attack on a root the "
           "consensus direction is driven and no steady deviation exists to compare.",
    not_reached="sensor attacks, imp and random signals, several attacked agents (the remark speaks of one source)",
)


CLAIMS = (REMARK_3,)
