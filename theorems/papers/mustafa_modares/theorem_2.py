"""Theorem 2 (attack propagation), with the steps of its proof: eqs. (16)-(18) and (15a)-(15b).

Part 1 is Theorem 1 without attack (:func:`.checks.check_theorem1`); part 2 (an intact
agent reachable from a compromised one deviates) and part 3 (the bound of eq. 15b) are
decided from the exact linear structure (:mod:`verify.response`), part 2 under both
readings of "compromised". The proof's steps: the factorization and binomial expansion of
``A_c^k`` (eqs. 16-18, ``step-binomial``), exactly per design and symbolically on the
paper's oscillator; and the inequality between (15a) and (15b) (``step-sum-bound``), both
sides exact.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np
import sympy as sp
from flint import fmpq, fmpq_mat
from hypothesis import strategies as st

from sim import Case
from theorems.claim import Basis, Claim, Hypothesis, Instance, Outcome, behaviour_status
from theorems.instances import CaseInstance
from verify.response import agent_output, decide, exact_signal
from theorems.families import SymbolicResult, matrix_text
from verify.symbolic import GraphShape, normalized_laplacian
from verify import Status
from verify.exact import column, eye, fraction, kron, submatrix, to_float, to_fmpq, zeros
from verify.kernel import eigenvalue_enclosures
from verify.longrun import BOUNDED, CONVERGES, UNBOUNDED, response
from verify.spectrum import exact_normalized_laplacian
from verify.systems import Loop
from verify.verdict import DecidedBy

from .claim_figures import attack_free_beside_attacked, binomial_gap, sum_against_bound
from .checks import NON_DEGENERATE, check_theorem1, outcome_by_reading, symbolic_outcome, theorem1_certificate
from .fixtures import attacked_designs, design_specs, example_1_case, oscillator_case, oscillator_kernel_case, paper_designs
from .hypotheses import (
    ASSUMPTION_1,
    COMPROMISED,
    MARGINAL,
    PROTOCOL,
    READINGS,
    READINGS_NOTE,
    SINGLE_ATTACK,
    compromised_by_reading,
    reading_kinds,
)

#: The bases of the step between (15a) and (15b): the sum exact, ``|lambda_min(A_c)|`` enclosed
#: rigorously (a refutation compares exact squares with the enclosure's lower end).
SUM_BOUND_REFUTED = Basis(DecidedBy.EXACT, DecidedBy.BALL_ARITHMETIC, "exact sum, rigorous eigenvalue enclosure")
SUM_BOUND_HOLDS = Basis(DecidedBy.EXACT, DecidedBy.BALL_ARITHMETIC, "exact sum, eigenvalue enclosure")


def _nonsingular(inst: CaseInstance) -> bool:
    """A_c nonsingular, exactly: (15b) and the step before it divide by ``|lambda_min(A_c)|``."""
    return inst.loop.M.det() != 0


# --- theorem-2.1 --------------------------------------------------------------------------------

THEOREM_21 = Claim(
    id="theorem-2.1", where="Theorem 2, part 1",
    statement="All agents reach consensus if f_i(k) = 0 for all i",
    hypotheses=(ASSUMPTION_1, PROTOCOL), check=check_theorem1, paper_instances=paper_designs, strategy=design_specs,
    certificate=theorem1_certificate,
    method="As Theorem 1 (exact). The hypothesis 'A_c in (5) is Schur' is read as A - c lambda_i BK Schur for "
           "i >= 2: A_c itself has A's eigenvalues (lambda_1 = 0), so it is never Schur for the marginally stable A "
           "the paper assumes, and the literal reading would make the theorem vacuous there.",
)


# --- theorem-2.2 --------------------------------------------------------------------------------


def _reachable_intact(case: Case, attacked: tuple[int, ...]) -> list[int]:
    return sorted({int(i) for a in attacked for i in case.graph.reachable_from(a)} - set(attacked))


#: How an intact reachable agent fails to deviate, strongest first: its deviation is identically zero (it never
#: deviates, under every reading of "deviates"), or it tends to 0 (no deviation "at steady state", eq. 19).
NEVER = "never deviates, "
DIES_OUT = "deviation dies out, "


def _never_deviates(inst: CaseInstance, i: int) -> bool:
    """``x_i - xhat_i`` identically zero from ``e(0) = 0``, exactly: no table's injection reaches agent ``i``.

    Every Markov parameter ``C_i M^j E`` (``j < dim M``, Cayley-Hamilton) of every table's exact
    injection columns ``E`` (its vector, or the columns of an imp table's output ``C``)
    vanishes. Sufficient for the deviation to be identically zero for the table's signal;
    where it fails the agent may still never deviate (tables that cancel), and is then
    counted as one whose deviation dies out, which is true too.
    """
    loop = inst.loop
    M, C = loop.M, agent_output(inst.case, i)
    for atk in inst.case.attacks:
        x = exact_signal(atk.signal)
        directions = [x.vector] if x.C is None else [submatrix(x.C, cols=[j]) for j in range(x.C.ncols())]
        for d in directions:
            v = loop.injection(atk.channel, atk.agents, d)
            for _ in range(M.nrows()):
                if any(e != 0 for e in (C * v).entries()):
                    return False
                v = M * v
    return True


def check_theorem22(inst: CaseInstance) -> Outcome:
    """Every intact agent reachable from a compromised one: ``x_i - xhat_i`` does not tend to 0.

    Decided under both readings of "compromised" (:data:`.hypotheses.READINGS`). A failure
    is of the kind ``never deviates`` when, under every reading it fails under, some intact
    reachable agent's deviation is identically zero (:func:`_never_deviates`), else
    ``deviation dies out``.
    """
    case = inst.case
    readings = compromised_by_reading(inst)
    reach = {r: _reachable_intact(case, a) for r, a in readings.items()}
    made = {i: decide(case, agent_output(case, i), True, f"x_{i + 1} - xhat_{i + 1}")
            for i in sorted(set().union(*reach.values()))}
    found = {i: d.behaviour for i, d in made.items()}
    calm = {r: [i + 1 for i in reach[r] if found[i] == CONVERGES] for r in READINGS}
    never = {i + 1 for i in made if found[i] == CONVERGES and _never_deviates(inst, i)}
    failed = [r for r in READINGS if calm[r]]
    strongest = NEVER if failed and all(never & set(calm[r]) for r in failed) else DIES_OUT
    evidence = {"deviation": {str(i + 1): b for i, b in found.items()},
                "identically_zero": sorted(never),
                "readings": {r: {"compromised": [a + 1 for a in readings[r]], "intact_reachable": [i + 1 for i in reach[r]],
                                 "not_deviating": calm[r]} for r in READINGS}}

    def bad(r: str) -> str:
        zero = [i for i in calm[r] if i in never]
        how = (f"never deviate (x_i - xhat_i identically zero, exact: agents {zero})" if strongest == NEVER else
               "do not deviate at steady state (x_i - xhat_i tends to 0, exact: the deviation dies out)")
        return f"intact agents {calm[r]} are reachable from a compromised agent but {how}, with compromised read as in {r}"

    return outcome_by_reading({r: not calm[r] for r in READINGS}, tuple(found.values()),
                              "every intact agent reachable from a compromised one deviates from the attack-free run "
                              "(both readings of 'compromised')",
                              {r: bad(r) for r in READINGS}, evidence, tuple(made.values()), prefix=strongest)


THEOREM_22 = Claim(
    id="theorem-2.2", where="Theorem 2, part 2 (eqs. 13-19)",
    statement="The intact agent deviates from the desired consensus value if it is reachable from a compromised agent",
    hypotheses=(COMPROMISED, PROTOCOL),
    check=check_theorem22,
    figure=attack_free_beside_attacked,
    paper_instances=lambda: [Instance("paper: oscillators, u_3^a = sin(k) on agent 3", oscillator_case(3, {"signal": "sin"})),
                             Instance("paper: Example 1, u_ac = 1 on agent 1", example_1_case(1)),
                             Instance("the paper's oscillators, K = [0.7320508075688772, 0] (the DARE gain "
                                      "[sqrt(3) - 1, 0] rounded, its 0 exact), sensor attack x_3^a = [0, 1] (in ker K) "
                                      "on agent 3", oscillator_kernel_case(3))],
    strategy=lambda: attacked_designs(marginal=False),
    failure_kinds=reading_kinds(NEVER) + reading_kinds(DIES_OUT),
    setting=(NON_DEGENERATE, MARGINAL),
    method="Exact: for each intact agent reachable from a compromised one, does x_i - xhat_i (the attack's effect, "
           "from e(0) = 0) tend to 0? Deviation is read as the proof reads it (eq. 19, 'at steady state'): an attack "
           "that dies out leaves no deviation. A random attack counts as an arbitrary bounded input. The failures "
           "are ranked: an agent that never deviates (x_i - xhat_i identically zero, exact: every Markov parameter "
           "of the injection seen by it vanishes) refutes under every reading of 'deviates', one whose deviation "
           "dies out only under the steady-state one." + READINGS_NOTE,
)


# --- step-binomial (eqs. 16-18, in the proof of part 2) ------------------------------------------


def _a_invertible(inst: CaseInstance) -> bool:
    return inst.values.A.det() != 0


def check_binomial(inst: CaseInstance) -> Outcome:
    """Eq. (16) on one design, exactly: ``A_c^p = (I kron A)^p (I - c Lhat kron A^-1 BK)^p``?

    The factors ``X = I kron A`` and ``Y = I - c Lhat kron A^-1 BK`` give ``X Y = A_c``; the
    factorization of the power, and with it the binomial expansion (18), needs them to
    commute. Decided in exact rationals on the design's values (a DARE gain as its float).
    """
    case, v = inst.case, inst.values
    A, BK = v.A, v.BK
    L = exact_normalized_laplacian(case.graph)
    N, n = case.graph.n, A.nrows()
    X = kron(eye(N), A)
    Y = eye(N * n) - to_fmpq(v.c) * kron(L, A.inv() * BK)
    Ac = X * Y
    commute = X * Y == Y * X
    agree = [Ac**p == X**p * Y**p for p in range(1, 4)]
    evidence = {"factors_commute": commute, "A_c^p == X^p Y^p for p = 1, 2, 3": agree,
                "A BK == BK A": A * BK == BK * A}
    if all(agree):
        return Outcome(Status.PROVED if commute else Status.HOLDS,
                       "the factorization of eq. (16) holds here" + (" (the factors commute, so for every power)"
                                                                     if commute else " for p <= 3"),
                       1.0, evidence, DecidedBy.EXACT)
    p = 1 + agree.index(False)
    return Outcome(Status.REFUTED, f"A_c^{p} != (I kron A)^{p} (I - c Lhat kron A^-1 BK)^{p} exactly: the factors of eq. (16) "
                   "do not commute (A BK != BK A), so the expansion (18) gives a wrong x(k)", -1.0, evidence,
                   DecidedBy.EXACT)


def _noncommutative_gap() -> bool:
    """``(X + Y)^2 - (X^2 + 2XY + Y^2) = YX - XY`` (nonzero) for noncommuting symbols."""
    X, Y = sp.symbols("X Y", commutative=False)
    gap = sp.expand((X + Y) ** 2 - (X**2 + 2 * X * Y + Y**2))
    return gap == Y * X - X * Y and gap != 0


def _commutator_identity() -> bool:
    """``[I kron A, Lhat kron A^-1 BK] = Lhat kron (BK - A^-1 BK A)`` for symbolic 2x2 A, Lhat."""
    A = sp.Matrix(2, 2, sp.symbols("a11 a12 a21 a22"))
    B = sp.Matrix(2, 1, sp.symbols("b1 b2"))
    K = sp.Matrix(1, 2, sp.symbols("k1 k2"))
    L = sp.Matrix(2, 2, sp.symbols("l11 l12 l21 l22"))
    X = sp.kronecker_product(sp.eye(2), A)
    Y = sp.kronecker_product(L, A.inv() * B * K)
    expected = sp.kronecker_product(L, B * K - A.inv() * B * K * A)
    return (X * Y - Y * X - expected).applyfunc(sp.cancel) == sp.zeros(4, 4)


def _in_q_sqrt3(M: sp.Matrix) -> sp.Matrix:
    """Entries in the canonical form ``a + b sqrt(3)`` (rationalized, expanded), so ``==`` decides."""
    return M.applyfunc(lambda x: sp.expand(sp.radsimp(x)))


def _oscillator_gain() -> tuple[sp.Matrix, sp.Matrix, sp.Matrix] | None:
    """A, B of (d1) and ``K = [sqrt(3) - 1, 0]``, after checking K solves (d7)-(d8) with Q1 = I, R1 = 1.

    ``P = diag(sqrt(3), 1 + sqrt(3))`` satisfies the DARE exactly, is positive definite, and
    ``K = (R1 + B^T P B)^-1 B^T P A``. Returns None if any check fails.
    """
    s3 = sp.sqrt(3)
    A = sp.Matrix([[0, -1], [1, 0]])
    B = sp.Matrix([[0], [1]])
    P = sp.diag(s3, 1 + s3)
    rbar = 1 + (B.T * P * B)[0]
    residual = _in_q_sqrt3(A.T * P * A - P - A.T * P * B * B.T * P * A / rbar + sp.eye(2))
    K = _in_q_sqrt3(B.T * P * A / rbar)
    ok = residual == sp.zeros(2, 2) and P.is_positive_definite and K == sp.Matrix([[s3 - 1, 0]])
    return (A, B, K) if ok else None


def step_binomial_check() -> SymbolicResult:
    """Decide the expansion of ``A_c^k`` used in eqs. (16)-(18) of Theorem 2's proof.

    Eq. (16) writes ``A_c^k = (I kron A)^k (I - c Lhat kron A^-1 BK)^k`` and (18) expands
    the second factor binomially. The binomial step is exact (I commutes with
    everything); the factorization ``(XY)^k = X^k Y^k`` needs ``X = I kron A`` and
    ``Y = I - c Lhat kron A^-1 BK`` to commute.

    Returns
    -------
    SymbolicResult
        Refuted on the paper's oscillator ``A = [[0, -1], [1, 0]]``, ``B = [0, 1]^T``,
        ``K = [sqrt(3) - 1, 0]`` (the DARE gain of (d7)-(d8) with ``Q1 = I``, ``R1 = 1``,
        verified exactly), the 2-agent path 1 -> 2 with weight 1 and ``c = 1``, exactly in
        ``Q(sqrt(3))``.

    Notes
    -----
    sympy verifies, for symbolic 2x2 A (invertible), B, K and Lhat, that
    ``[I kron A, Lhat kron A^-1 BK] = Lhat kron (BK - A^-1 BK A)``: the factors commute
    iff ``c Lhat = 0`` or ``A BK = BK A``; and, for noncommuting symbols, that
    ``(X + Y)^2 - (X^2 + 2XY + Y^2) = YX - XY``.
    """
    statement = "A_c^k = (I kron A)^k (I - c Lhat kron A^-1 BK)^k, expanded binomially (eqs. 16-18)"
    family = (
        "the oscillator of (d1) with its DARE gain, the 2-agent path 1 -> 2 with weight 1, c = 1; the "
        "commutation condition for symbolic 2x2 A, B, K, Lhat"
    )
    gain = _oscillator_gain()
    if gain is None or not (_commutator_identity() and _noncommutative_gap()):
        return SymbolicResult(statement, None, family, 1, None, "A supporting symbolic identity did not verify.")
    A, B, K = gain
    shape = GraphShape(2, ((0, 1),))
    c, I2 = 1, sp.eye(2)
    lhat = normalized_laplacian(shape, [1])
    X = sp.kronecker_product(I2, A)
    Y = sp.kronecker_product(lhat, A.inv() * B * K)
    Ac = X - c * sp.kronecker_product(lhat, B * K)

    def eq18(p: int) -> sp.Matrix:
        return _in_q_sqrt3(X**p * sum((sp.binomial(p, m) * (-c * Y) ** m for m in range(p + 1)), sp.zeros(4, 4)))

    binomial_exact = all(eq18(p) == _in_q_sqrt3(X**p * (sp.eye(4) - c * Y) ** p) for p in range(4))
    agree = [_in_q_sqrt3(Ac**p) == eq18(p) for p in range(3)]
    commutator = _in_q_sqrt3(A * B * K - B * K * A)
    # x(0) = 0, f(0) = [1, 0] (agent 1), f(p) = 0 for p >= 1: x(3) = A_c^2 (I kron B) f(0)
    drive = sp.kronecker_product(I2, B) * sp.Matrix([1, 0])
    x_true, x_eq18 = _in_q_sqrt3(Ac**2 * drive), _in_q_sqrt3(eq18(2) * drive)
    refuted = binomial_exact and commutator != sp.zeros(2, 2) and agree == [True, True, False] and x_true != x_eq18
    counterexample = {
        "agents": {"A": [[0, -1], [1, 0]], "B": [[0], [1]]},
        "graph": shape.case_graph([1]),
        "gain": {"Q": "identity", "R": "identity", "c": c, "K_exact": [str(k) for k in K]},
        "A_BK_minus_BK_A": matrix_text(commutator),
        "Ac_squared": matrix_text(_in_q_sqrt3(Ac**2)),
        "eq18_squared": matrix_text(eq18(2)),
        "attack": {"agent": 1, "f0": [1, 0], "f_later": 0, "x0": 0},
        "k": 3,
        "x_true": [str(v) for v in x_true],
        "x_eq18": [str(v) for v in x_eq18],
    }
    return SymbolicResult(
        statement=statement,
        holds=False if refuted else None,
        family=family,
        instances=1,
        counterexample=counterexample if refuted else None,
        detail="Verified symbolically: (X + Y)^2 - (X^2 + 2XY + Y^2) = YX - XY for noncommuting X, Y, and "
        "[I kron A, Lhat kron A^-1 BK] = Lhat kron (BK - A^-1 BK A): the two factors of eq. (16) commute iff "
        "A BK = BK A (or c Lhat = 0), and only then is (XY)^k = X^k Y^k guaranteed. The binomial expansion of "
        "(I - c Lhat kron A^-1 BK)^p itself is exact. "
        f"Oscillator (K = [sqrt(3) - 1, 0] solves the DARE exactly): A BK - BK A = {matrix_text(commutator)} "
        f"!= 0, and the expansion equals A_c^p for p = 0, 1 but not 2. So x(k) from eq. (18) is right for k <= 2 "
        "(its attack terms use powers k - p - 1 <= 1) and wrong from k = 3: with x(0) = 0, f(0) = [1, 0], "
        f"f(p) = 0 for p >= 1, x(3) = {[str(v) for v in x_true]} but eq. (18) gives {[str(v) for v in x_eq18]}.",
    )


STEP_BINOMIAL = Claim(
    id="step-binomial",
    where="proof of Theorem 2, eqs. (16)-(18)",
    statement="(I_N kron A - c Lhat kron BK)^(k-p-1) = (I_N kron A)^(k-p-1) (I_N kron I_n - c Lhat kron A^-1 BK)^(k-p-1), "
              "expanded by the binomial theorem for matrices (x + y)^n = sum C(n, k) x^(n-k) y^k if x and y commute",
    hypotheses=(Hypothesis("A invertible (eq. 16 uses A^-1), exactly", _a_invertible),),
    check=check_binomial,
    figure=binomial_gap,
    paper_instances=lambda: [Instance("paper: oscillators (d1), Q1 = R1 = I, path 1 -> 2, c = 1", {
        "agents": {"model": "oscillator"}, "graph": {"name": "path:2"}, "gain": {"Q": "identity", "R": "identity", "c": 1.0}})],
    strategy=design_specs,
    method="Exact, per design: do X = I kron A and Y = I - c Lhat kron A^-1 BK commute, and is A_c^p = X^p Y^p for "
           "p <= 3? Symbolic (sympy): the commutator [I kron A, Lhat kron A^-1 BK] and the expansion against the true "
           "power, exactly in Q(sqrt(3)) for the oscillator's exact DARE gain.",
    extra=lambda: [symbolic_outcome(step_binomial_check())],
)


# --- step-sum-bound (between eqs. 15a and 15b, in the proof of part 3) ---------------------------


def _injections(case: Case, loop: Loop, k: int) -> list[fmpq_mat]:
    """``(I kron B) f(p)`` for ``p = 0..k`` through the case's standard loop, exactly from the attack's values (floats
    as their values)."""
    atk = case.attacks[0]
    values = atk.signal.values(k, rows=len(atk.agents))
    out = []
    for p in range(k + 1):
        col = zeros(loop.M.nrows(), 1)
        for r, a in enumerate(atk.agents):
            u = values[p][r] if values[p].ndim == 2 else values[p]
            col += loop.attack_input("actuator", [a]) * column(u, "f")
        out.append(col)
    return out


def check_sum_bound(inst: CaseInstance) -> Outcome:
    """``||sum_p A_c^(k-p-1) (I kron B) f(p)|| <= ||(I kron B) f(k)|| / |lambda_min(A_c)|`` at ``k = run.steps``.

    ``f`` is the case's actuator attack; the left side is exact (rationals), the right
    side uses a rigorous lower bound on the smallest eigenvalue modulus (``A_c`` is not
    symmetric), so a refutation compares exact squares with that bound.
    """
    case = inst.case
    M = inst.loop.M
    k = case.run.steps
    f = _injections(case, inst.loop, k)
    total = fmpq_mat(M.nrows(), 1)
    for p in range(k):
        total = M * total + f[p]  # Horner: sum_p M^(k-p-1) f(p)
    lhs2 = sum((total[i, 0] ** 2 for i in range(total.nrows())), fmpq(0))
    rhs_num2 = sum((f[k][i, 0] ** 2 for i in range(f[k].nrows())), fmpq(0))
    enc = eigenvalue_enclosures(M)
    lam_lo = min(float(abs(z).lower()) for z in enc.eigenvalues)
    lam_hi = min(float(abs(z).upper()) for z in enc.eigenvalues)
    evidence = {"k": k, "lhs": float(lhs2) ** 0.5, "norm_f_k": float(rhs_num2) ** 0.5,
                "lambda_min_modulus": [lam_lo, lam_hi]}
    if lam_lo > 0:
        lam = Fraction(lam_lo)
        if fraction(lhs2) * lam * lam > fraction(rhs_num2):
            return Outcome(Status.REFUTED, f"at k = {k} the sum has norm {float(lhs2) ** 0.5:.4g} but the bound gives "
                           f"{float(rhs_num2) ** 0.5 / lam_lo:.4g} or less", -1.0, evidence, SUM_BOUND_REFUTED)
    return Outcome(Status.HOLDS, "the inequality holds at this k", 1.0, evidence, SUM_BOUND_HOLDS)


def sum_bound_case(k: int, amplitude: float, agent: int = 1, c: float = 0.5) -> dict[str, Any]:
    """Example 1's graph and integrators, ``u = c eps``: with ``c = 1`` one eigenvalue of A_c is exactly 0."""
    return {**example_1_case(agent), "gain": {"K": [[1.0]], "c": c},
            "attack": [{"agent": agent, "signal": "const", "amplitude": amplitude}], "run": {"steps": k}}


STEP_SUM_BOUND = Claim(
    id="step-sum-bound", where="proof of Theorem 2, between eqs. (15a) and (15b)",
    statement="|| sum_{p=0}^{k-1} (A_c)^(k-p-1) f(p) || <= || f(k) || / | lambda_min(A_c) |",
    hypotheses=(SINGLE_ATTACK, COMPROMISED,
                Hypothesis("an actuator attack", lambda inst: inst.case.attacks[0].channel == "actuator"),
                Hypothesis("A_c nonsingular, exactly (the bound divides by |lambda_min(A_c)|)", _nonsingular)),
    check=check_sum_bound,
    figure=sum_against_bound,
    paper_instances=lambda: [
        Instance("Example 1, c = 0.5, constant u_ac = 1 on agent 1, k = 20", sum_bound_case(20, 1.0)),
        Instance("Example 1, c = 0.5, constant u_ac = 1 on agent 3 (non-root), k = 20", sum_bound_case(20, 1.0, 3)),
        Instance("Example 1 as printed (c = 1): A_c is singular, (15b) undefined", sum_bound_case(20, 1.0, 1, 1.0)),
    ],
    strategy=lambda: st.builds(sum_bound_case, st.integers(1, 30), st.sampled_from([0.5, 1.0, 2.0]),
                               st.sampled_from([1, 2, 3, 4]), st.sampled_from([0.5, 0.25, 1.5, 1.0])),
    method="Both sides at k = run.steps for the case's attack: the sum exactly (rationals), |lambda_min(A_c)| "
           "(smallest eigenvalue modulus; A_c is not symmetric) by a rigorous enclosure.",
    not_reached="attack sequences other than the schema's signals on Example 1's agents (the search draws constant "
                "attacks on Example 1's graph; the paper instances and the corpus carry the rest)",
)


# --- theorem-2.3 --------------------------------------------------------------------------------


def _bounded_signal(s: Any) -> bool:
    if s.kind in ("const", "sin", "random"):  # random: uniform in [-amplitude, amplitude]
        return True
    C = s.C if s.C is not None else np.eye(s.W.shape[0])
    return response(s.W, None, None, [], C, s.f0).behaviour in (CONVERGES, BOUNDED)


def _bounded_attack(inst: CaseInstance) -> bool:
    return all(_bounded_signal(a.signal) for a in inst.case.attacks)


def check_theorem23(inst: CaseInstance) -> Outcome:
    """The bound (15b) from rest: ``||x(k)|| <= N_f ||B|| b_f / |lambda_min(A_c)|`` for every k."""
    case = inst.case
    M = inst.loop.M
    n = M.nrows()
    lam = float(np.min(np.abs(np.linalg.eigvals(to_float(M)))))
    # b_f: the largest |f_i(k)| over the tables, measured on the signals' first 400 values (an estimate; any
    # finite value serves, since the refutation is an unbounded ||x(k)|| against a finite right side)
    b_f = max(float(np.max(np.linalg.norm(a.signal.values(400, rows=len(a.agents)), axis=-1))) for a in case.attacks)
    n_f = len(inst.compromised)
    bound = n_f * float(np.linalg.norm(case.model.B, 2)) * b_f / lam if lam > 0 else float("inf")
    run = decide(case, eye(n), True, "x")
    evidence = {"bound_15b": bound, "N_f": n_f, "b_f_estimate": b_f, "x_behaviour_from_rest": run.behaviour,
                "lambda_min_modulus": lam}
    status = behaviour_status([run.behaviour], not (run.behaviour == UNBOUNDED and np.isfinite(bound)), Status.HOLDS)
    if status is Status.REFUTED:
        return Outcome(status, f"||x(k)|| grows without bound (exact) while (15b) bounds it by {bound:.4g}",
                       -1.0, evidence, DecidedBy.LINEAR_STRUCTURE, decisions=(run,))
    if status is Status.INCONCLUSIVE:
        return Outcome(status, "undecided", 0.0, evidence, DecidedBy.LINEAR_STRUCTURE)
    return Outcome(status, "x stays bounded; (15b) not contradicted in the long run", 1.0, evidence,
                   DecidedBy.LINEAR_STRUCTURE, decisions=(run,))


THEOREM_23 = Claim(
    id="theorem-2.3", where="Theorem 2, part 3, eq. (15b)",
    statement="The deviation of the network from the desired behavior depends on the number of compromised agents, "
              "their attack signal magnitude and the number of agents reachable from them: ||x(k)|| <= "
              "||(r^T kron A^k) x(0)|| + N_f ||B|| b_f / |lambda_min(A_c)|",
    hypotheses=(COMPROMISED, PROTOCOL,
                Hypothesis("a bounded attack: b_f finite (const, sin, or imp whose C W^k f0 is bounded, exact)",
                           _bounded_attack),
                Hypothesis("A_c nonsingular, exactly: (15b) divides by |lambda_min(A_c)|", _nonsingular)),
    check=check_theorem23,
    paper_instances=lambda: [Instance("paper: Example 1, u_ac = 1 on agent 1", example_1_case(1)),
                             Instance("Example 1 graph, u_ac = 1 on agent 3", example_1_case(3))],
    strategy=attacked_designs,
    method="From rest (x(0) = 0, so the first term is 0): if x(k) grows without bound (exact), the finite bound "
           "(15b) fails, whatever finite b_f is. lambda_min(A_c) is read as the smallest eigenvalue modulus; an A_c "
           "with an exact zero eigenvalue (Example 1 as printed, c K = 1) makes the bound undefined and is outside "
           "the hypotheses. Several attack tables, each with its own signal, channel and start (eq. 14).",
)


CLAIMS = (THEOREM_21, THEOREM_22, STEP_BINOMIAL, STEP_SUM_BOUND, THEOREM_23)
