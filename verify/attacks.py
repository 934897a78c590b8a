"""The exact injection algebra of the ``[[attack]]`` tables (part of the trusted base).

Definition 2 calls an agent *compromised* when the attacker affects it directly. An
``[[attack]]`` table that injects nothing (an actuator attack with ``B u^a`` identically
zero, such as ``B = [1, 1]`` and ``vector = [1, -1]``; a zero amplitude; two tables that
cancel) leaves its agent intact, so such an instance is never a counterexample to a
claim about compromised agents. Every predicate on an attack is decided on the agent's
*whole* signal per channel (the sum of its tables, each from its own start:
:class:`WholeSignal`), exactly, on the values as written (decimals as the rationals they
spell, floats as their binary values):

* ``const`` and ``imp`` tables are one rational exosystem from ``k = 0`` (a delay line
  releases each table at its start, :func:`verify.imp.delayed_realization`), whose exact
  minimal polynomial is the minimal generator's (:func:`verify.imp.sequence_minimal_polynomial`):
  the signal is identically zero iff it is 1, constant iff it is ``z - 1``, IMP-based
  (Def. 3) iff its roots are eigenvalues of ``A``.
* ``sin`` tables ``a sin(w k + phi) v`` with rational ``w, phi``: ``exp(i w)`` is
  transcendental, so these never cancel against the exosystem part, and by
  Lindemann-Weierstrass the factors ``exp(i phi)`` of distinct rational phases are
  linearly independent over the algebraic numbers: the sines of one (frequency, phase)
  group cancel only among themselves. Frequency 0 is the constant ``sin(phi) a v``.
* ``random`` tables draw independent uniform values: not identically zero unless the
  amplitude or the output map is zero; no dynamics (Def. 3).

Everything here takes plain values: the ``[[attack]]`` tables as written (dicts, from
:func:`attack_tables`), exact matrices (``B``, ``Lhat``, :class:`verify.systems.DesignValues`),
:class:`sim.Digraph` and :class:`sim.Case`. The typed instance of a claim
(:class:`theorems.instances.CaseInstance`) keeps the answers.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from flint import fmpq, fmpq_mat, fmpq_poly

from sim import Case, Digraph
from sim.values import exact_scalar

from .exact import eye, fraction, submatrix, to_fmpq, to_fmpq_mat, vstack
from .imp import Part, delayed_realization, generator_inside, sequence_minimal_polynomial, tail_realization
from .spectrum import exact_normalized_laplacian
from .systems import DesignValues


def _column(values: list[Fraction]) -> fmpq_mat:
    return to_fmpq_mat([[x] for x in values], "vector")


def _exact_rows(value: Any, field: str) -> list[list[Fraction]]:
    return [[exact_scalar(v, f"{field}[{i + 1}][{j + 1}]") for j, v in enumerate(row)] for i, row in enumerate(value)]


def _exact_list(value: Any, field: str) -> list[Fraction]:
    return [exact_scalar(v, f"{field}[{i + 1}]") for i, v in enumerate(value)]


@dataclass(frozen=True)
class Term:
    """One table's contribution ``G (a * signal(k))`` to a channel, from step ``start``.

    ``kind`` is ``"exo"`` (``H W^(k - start) w0``, const and imp), ``"sin"``
    (``sin(w k + phi) h``) or ``"random"`` (nonzero unless ``h`` is).
    """

    kind: str
    start: int
    H: fmpq_mat | None = None
    W: fmpq_mat | None = None
    w0: fmpq_mat | None = None
    frequency: Fraction = Fraction(0)
    phase: Fraction = Fraction(0)
    h: fmpq_mat | None = None


def table_term(table: dict[str, Any], G: fmpq_mat, weight: Fraction = Fraction(1), field: str = "attack") -> Term:
    """The exact contribution of one attack table through the output map ``G`` (d x dim).

    ``weight`` scales it (the entry ``p_1j`` of Lemma 1's ``r`` for ``S(k)``).
    """
    dim = G.ncols()
    get = table.get
    amp = exact_scalar(get("amplitude", 1), f"{field}.amplitude") * weight
    start = int(get("start", 0))
    kind = get("signal")
    vec = _exact_list(get("vector"), f"{field}.vector") if "vector" in table else [Fraction(1)] * dim
    if kind == "random":
        return Term("random", start, h=G * to_fmpq(amp))
    if kind == "sin":
        v = G * _column(vec) * to_fmpq(amp)
        return Term("sin", start, frequency=exact_scalar(get("frequency", 1), f"{field}.frequency"),
                    phase=exact_scalar(get("phase", 0), f"{field}.phase"), h=v)
    if kind == "const":
        return Term("exo", start, H=G * _column(vec) * to_fmpq(amp), W=eye(1), w0=eye(1))
    W = to_fmpq_mat(_exact_rows(table["W"], f"{field}.W"), f"{field}.W")
    C = to_fmpq_mat(_exact_rows(table["C"], f"{field}.C"), f"{field}.C") if "C" in table else eye(W.nrows())
    f0 = _column(_exact_list(table["f0"], f"{field}.f0"))
    return Term("exo", start, H=G * C * to_fmpq(amp), W=W, w0=f0)


def _is_zero(M: fmpq_mat) -> bool:
    return all(M[i, j] == 0 for i in range(M.nrows()) for j in range(M.ncols()))


@dataclass(frozen=True)
class WholeSignal:
    """One agent's whole attack signal on one channel: the sum of its tables, each from its own start, exactly.

    Def. 3 speaks of *the* attack signal ``f_i(k)`` and of what generates it; an agent with
    several tables on a channel has one signal, their sum (through ``B`` on the actuator
    channel, as it enters the agent: the part of ``u^a`` in the kernel of ``B`` is no
    attack). It is split into coordinates that cannot cancel one another
    (Lindemann-Weierstrass: ``1``, ``sin(phi)`` and ``exp(+-i w k)`` for distinct rational
    ``phi``, ``w > 0`` are linearly independent over the algebraic numbers): the rational
    part (``const`` and ``imp`` tables), each constant ``sin(phi) h`` of frequency 0, and
    each sinusoid ``sin(w k + phi) s(k)`` of frequency ``w > 0`` with ``s(k)`` the sum of its
    tables' vectors started so far. Each coordinate is a rational exosystem (a sinusoid's
    is its step sequence ``s``, whose roots ``exp(+-i w)`` multiplies), with an exact
    minimal polynomial (:func:`verify.imp.sequence_minimal_polynomial`); the signal's
    roots are the union of its coordinates'.

    Attributes
    ----------
    agent : int
        0-based.
    channel : str
        ``"actuator"`` or ``"sensor"``.
    from_zero : fmpq_poly
        The minimal polynomial of the rational roots of the whole signal on ``k >= 0``
        (the lcm over the rational coordinates, and ``z^j`` for a sinusoid's launch
        transient): Def. 3 as written, ``f(k+1) = W f(k)`` for every ``k >= 0``. A table
        that starts later makes the signal zero before its start, a transient that only
        the eigenvalue 0 generates.
    from_launch : fmpq_poly
        The same from the last start on (the attack as launched; the transient dropped).
    frequencies : tuple of Fraction
        The frequencies ``w > 0`` of sinusoids that do not vanish from the last start on:
        the transcendental eigenvalues ``exp(+-i w)`` of the generator, never one of a
        rational ``A``'s.
    random : bool
        A random part that is not zero (no dynamics, Def. 3).
    """

    agent: int
    channel: str
    from_zero: fmpq_poly
    from_launch: fmpq_poly
    frequencies: tuple[Fraction, ...]
    random: bool

    def generated(self, from_zero: bool) -> fmpq_poly | None:
        """The minimal polynomial of the signal's rational generator on the reading's steps, or None.

        ``from_zero``: every ``k >= 0`` (Def. 3 as written), else from the last start on.
        None for a random part or a sinusoid (transcendental eigenvalues) and for a signal
        that is zero on the reading's steps (no attack there to be generated).
        """
        mu = self.from_zero if from_zero else self.from_launch
        return None if self.random or self.frequencies or mu.degree() == 0 else mu

    def imp(self, A: fmpq_mat, from_zero: bool) -> bool:
        """Def. 3: IMP-based, every eigenvalue of the minimal generator one of ``A``'s, on the reading's steps, exactly."""
        mu = self.generated(from_zero)
        return mu is not None and generator_inside(mu, A)

    def constant(self, from_zero: bool) -> bool:
        """``f(k+1) = f(k)`` (Theorem 4) on the reading's steps, and not zero there: the minimal polynomial is ``z - 1``."""
        return self.generated(from_zero) == fmpq_poly([-1, 1])


def _lcm(polys: list[fmpq_poly]) -> fmpq_poly:
    out = fmpq_poly([1])
    for p in polys:
        out = out * p / out.gcd(p)
    return out


def _zero_root_power(mu: fmpq_poly) -> fmpq_poly:
    """``z^j`` for the multiplicity ``j`` of the root 0 of ``mu``."""
    j = next(i for i, c in enumerate(mu.coeffs()) if c != 0)
    return fmpq_poly([0] * j + [1])


@dataclass(frozen=True)
class _Coordinates:
    """The parts of a channel's signal that cannot cancel one another (see :class:`WholeSignal`).

    ``rational``: one list of parts per rational coordinate (the exosystem part, each
    frequency-0 ``sin(phi)``); ``sines``: the step-sequence parts of each sinusoid group,
    by frequency ``w > 0``; ``random``: a random part that is not zero.
    """

    rational: tuple[list[Part], ...]
    sines: tuple[tuple[Fraction, list[Part]], ...]
    random: bool


def _coordinates(terms: list[Term]) -> _Coordinates:
    exo: list[Part] = []
    constants: dict[Fraction, list[Part]] = {}
    sines: dict[tuple[Fraction, Fraction], list[Part]] = {}
    random = False
    for t in terms:
        if t.kind == "exo":
            assert t.H is not None and t.W is not None and t.w0 is not None, "table_term gives an exo term its H, W and w0"
            exo.append((t.start, t.H, t.W, t.w0))
            continue
        assert t.h is not None, "table_term gives a sin or random term its column h"
        if t.kind == "random":
            random = random or not _is_zero(t.h)
        else:
            w_, phi, h = t.frequency, t.phase, t.h
            if w_ < 0:  # sin(-w k + phi) = -sin(w k - phi)
                w_, phi, h = -w_, -phi, h * -1
            if w_ > 0:
                sines.setdefault((w_, phi), []).append((t.start, h, eye(1), eye(1)))
            elif phi != 0:  # frequency 0: the constant sin(phi) h (zero for phi = 0)
                phi, h = (phi, h) if phi > 0 else (-phi, h * -1)
                constants.setdefault(phi, []).append((t.start, h, eye(1), eye(1)))
    rational = tuple(parts for parts in [exo, *constants.values()] if parts)
    return _Coordinates(rational, tuple((w_, parts) for (w_, _), parts in sines.items()), random)


def whole_signal(terms: list[Term], agent: int = 0, channel: str = "actuator") -> WholeSignal:
    """The :class:`WholeSignal` of the terms of one agent's channel (:func:`agent_terms`), decided exactly."""
    step = max((t.start for t in terms), default=0)
    coords = _coordinates(terms)
    from_zero = [sequence_minimal_polynomial(*delayed_realization(parts)) for parts in coords.rational]
    from_launch = [sequence_minimal_polynomial(*tail_realization(parts, step)) for parts in coords.rational]
    frequencies = set()
    for w_, parts in coords.sines:
        steps = sequence_minimal_polynomial(*delayed_realization(parts))
        from_zero.append(_zero_root_power(steps))  # exp(i w k) s(k): s's root 1 moves to exp(+-i w), its root 0 stays
        if sequence_minimal_polynomial(*tail_realization(parts, step)).degree() > 0:
            frequencies.add(w_)
    return WholeSignal(agent, channel, _lcm(from_zero), _lcm(from_launch), tuple(sorted(frequencies)), coords.random)


def _vanishes(parts: list[Part]) -> bool:
    """The sequence of :func:`verify.imp.delayed_realization` is zero for every ``k >= 0``: at its first D steps (Cayley-Hamilton)."""
    X, x, H = delayed_realization(parts)
    for _ in range(X.nrows()):
        if not _is_zero(H * x):
            return False
        x = X * x
    return True


def identically_zero(terms: list[Term]) -> bool:
    """Whether ``sum_t 1[k >= start_t] term_t(k)`` is zero for every step ``k >= 0``, exactly.

    Each coordinate of :class:`WholeSignal` on its own (they cannot cancel one another):
    the signal is zero iff its :class:`WholeSignal` would have minimal polynomial 1, no
    sinusoid and no random part, decided here without the minimal polynomials.
    """
    coords = _coordinates(terms)
    return not coords.random and all(_vanishes(parts) for parts in [*coords.rational, *(p for _, p in coords.sines)])


def attack_tables(spec: dict[str, Any]) -> list[dict[str, Any]]:
    """The ``[[attack]]`` tables of a case dict (one table written as a dict counts as a list of one)."""
    raw = spec.get("attack", [])
    return [raw] if isinstance(raw, dict) else list(raw)


def table_agents(table: dict[str, Any]) -> tuple[int, ...]:
    """0-based agents of one ``[[attack]]`` table."""
    raw = table["agent"] if isinstance(table["agent"], list) else [table["agent"]]
    return tuple(int(a) - 1 for a in raw)


def _listed(tables: list[dict[str, Any]]) -> tuple[int, ...]:
    return tuple(sorted({a for t in tables for a in table_agents(t)}))


def listed_agents(spec: dict[str, Any]) -> tuple[int, ...]:
    """0-based agents named in any ``[[attack]]`` table, sorted."""
    return _listed(attack_tables(spec))


def agent_terms(tables: list[dict[str, Any]], B: fmpq_mat, agent: int, channel: str) -> list[Term]:
    """The exact terms of every table (:func:`attack_tables`) on one agent's channel: actuator through ``B``
    (``n x m``), sensor through the identity on the agent's ``n`` states."""
    G = B if channel == "actuator" else eye(B.nrows())
    return [table_term(t, G, field=f"attack[{i + 1}]") for i, t in enumerate(tables)
            if t.get("channel", "actuator") == channel and agent in table_agents(t)]


def agent_signals(tables: list[dict[str, Any]], B: fmpq_mat) -> tuple[WholeSignal, ...]:
    """The :class:`WholeSignal` of every agent a table names, on each channel where it is not identically zero.

    Agents in order, actuator before sensor; ``B`` the agents' exact input matrix.
    :attr:`theorems.instances.CaseInstance.signals` keeps the answer; Def. 2's compromised
    agents (:func:`compromised_agents`) are exactly the agents that appear.
    """
    channels = ((a, ch, agent_terms(tables, B, a, ch)) for a in _listed(tables) for ch in ("actuator", "sensor"))
    return tuple(whole_signal(terms, a, ch) for a, ch, terms in channels if not identically_zero(terms))


def compromised_agents(tables: list[dict[str, Any]], B: fmpq_mat) -> tuple[int, ...]:
    """0-based agents the attack affects directly (Def. 2), decided exactly.

    Actuator: ``B u_i^a`` not identically zero; sensor: ``x_i^a`` not identically zero.
    :attr:`theorems.instances.CaseInstance.compromised` keeps the answer.
    """
    return tuple(a for a in _listed(tables)
                 if any(not identically_zero(agent_terms(tables, B, a, ch)) for ch in ("actuator", "sensor")))


def injected_agents(tables: list[dict[str, Any]], values: DesignValues, L: fmpq_mat) -> tuple[int, ...]:
    """0-based agents whose overall injection ``B f_i`` of eqs. (10), (14) is not identically zero, exactly.

    ``(I kron B) f = (I kron B)(gamma kron I) u^a - c (Lhat kron BK)(delta kron I) x^a``: an
    actuator attack enters its own agent, a sensor attack on agent j enters every agent i
    with ``Lhat_ij != 0`` (itself, if it has in-neighbours, and its out-neighbours). This is
    the reading of "compromised" that the proofs of Theorems 2 and 4 use (``f_i = 0`` for an
    intact agent); Def. 2's reading is :func:`compromised_agents`. They differ only under
    sensor attacks. ``values``: the design's exact ``B``, ``BK`` and ``c``; ``L``: the loop's
    exact ``Lhat`` (:func:`verify.systems.loop_laplacian`, one row per agent).
    :attr:`theorems.instances.CaseInstance.injected` keeps the answer.
    """
    out = []
    for i in range(L.nrows()):
        terms = []
        for t_i, t in enumerate(tables):
            field = f"attack[{t_i + 1}]"
            if t.get("channel", "actuator") == "actuator":
                if i in table_agents(t):
                    terms.append(table_term(t, values.B, field=field))
                continue
            for j in table_agents(t):
                if L[i, j] != 0:
                    terms.append(table_term(t, values.BK * (-to_fmpq(values.c) * L[i, j]), field=field))
        if not identically_zero(terms):
            out.append(i)
    return tuple(out)


def exact_left_null_vector(g: Digraph) -> list[fmpq]:
    """``r`` with ``r^T Lhat = 0`` and ``r^T 1 = 1``, exactly (Lemma 1; needs a spanning tree).

    Under Assumption 1 the zero eigenvalue is simple, so dropping one of the dependent
    equations of ``Lhat^T r = 0`` for the normalization leaves a nonsingular system.
    """
    L = exact_normalized_laplacian(g)
    n = g.n
    system = vstack([submatrix(L.transpose(), rows=range(n - 1)), fmpq_mat([[1] * n])])
    rhs = fmpq_mat([[0]] * (n - 1) + [[1]])
    solution = system.solve(rhs)
    return [solution[i, 0] for i in range(n)]


def _self_reciprocal_on_circle(coeffs: list[Fraction]) -> bool:
    """Every root of an irreducible rational polynomial (degree >= 2, coefficients low to high) has modulus 1.

    A non-real root on the circle has its conjugate ``1 / z`` as a root too, so the factor is
    self-reciprocal and of even degree ``2e``: ``f(z) = z^e g(z + 1/z)``, and its roots lie on
    the circle iff the ``e`` roots of ``g`` are real and in ``[-2, 2]`` (Sturm count, exact).
    """
    import sympy as sp

    d = len(coeffs) - 1
    if d % 2 or coeffs != coeffs[::-1]:
        return False
    w = sp.Symbol("w")
    z = sp.Symbol("z")
    f = sum(sp.Rational(c.numerator, c.denominator) * z**i for i, c in enumerate(coeffs))
    # g(w) with f(z) = z^e g(z + 1/z): reduce by z^e and rewrite the symmetric Laurent polynomial in w
    e = d // 2
    laurent = sp.expand(f / z**e)
    g = sp.Integer(0)
    while laurent != 0:
        top = sp.Poly(sp.expand(laurent * z**e), z).degree() - e
        lead = sp.Poly(sp.expand(laurent * z**e), z).LC()
        g += lead * w**top
        laurent = sp.expand(laurent - lead * (z + 1 / z) ** top)
    poly = sp.Poly(g, w)
    return poly.degree() == e and poly.count_roots(-2, 2) == e


def marginally_stable(A: Any) -> bool:
    """Every eigenvalue of ``A`` on the unit circle and semisimple, decided exactly (values as written).

    Marginal stability (Sec. III-B): ``A^k`` bounded and not tending to 0, here with every
    eigenvalue on the circle, as the paper assumes; a Jordan block on the circle (the
    minimal polynomial not squarefree) makes ``A^k`` grow. ``A``: exact entries
    (Fractions, decimals) or floats (their binary values).
    """
    Ax = to_fmpq_mat(A, "A")
    minimal = Ax.minpoly()
    if minimal.gcd(minimal.derivative()).degree() > 0:
        return False
    for factor, _ in Ax.charpoly().factor()[1]:
        coeffs = [fraction(c) for c in factor.coeffs()]
        if len(coeffs) == 2:
            if abs(-coeffs[0] / coeffs[1]) != 1:
                return False
        elif not _self_reciprocal_on_circle([c / coeffs[-1] for c in coeffs]):
            return False
    return True


def model_marginally_stable(case: Case) -> bool:
    """:func:`marginally_stable` on the agents' ``A`` as written."""
    model = case.model
    return marginally_stable(model.A_exact if model.A_exact is not None else model.A)
