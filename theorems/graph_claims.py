"""Claims about the normalized Laplacian: Sec. II-B's spectrum, Lemma 1, Lemma 2."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from flint import fmpq

from sim import Digraph
from verify import Status, is_positive_semidefinite_exact
from verify.spectrum import exact_normalized_laplacian, laplacian_modes

from . import strategies, symbolic
from .predicates import exact_left_null_vector, graph_of
from .claim import Claim, Hypothesis, Instance, Outcome
from .paper import paper_graphs


def _plain(value: object) -> object:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return float(value) if isinstance(value, Fraction) else value


def symbolic_outcome(result: symbolic.SymbolicResult) -> Outcome:
    """A family decided by sympy as an Outcome: True proved, False refuted, None inconclusive."""
    status = {True: Status.PROVED, False: Status.REFUTED}.get(result.holds, Status.INCONCLUSIVE)
    case = None
    ce = result.counterexample
    if ce is not None and "graph" in ce:
        graph = _plain(ce["graph"])
        case = graph_case({k: v for k, v in graph.items() if k in ("edges", "agents")}) if "leader" not in graph else {"graph": graph}
        if "agents" in ce and "gain" in ce:  # a whole design: keep its model and gain (schema keys only)
            case = {**case, "agents": _plain(ce["agents"]),
                    "gain": {k: v for k, v in _plain(ce["gain"]).items() if k in ("K", "Q", "R", "c")}}
    summary = f"{result.statement}: {'proved' if result.holds else 'refuted' if result.holds is False else 'undecided'} over {result.family}. {result.detail}"
    return Outcome(status, summary, 0.0, result.to_dict(), case, "symbolic (sympy, exact)")

SPANNING_TREE = Hypothesis("Assumption 1: the digraph has a spanning tree", lambda g: g.has_spanning_tree)


def _case(g: Digraph) -> dict:
    """A graph as a whole case (single integrators, K = 1, c = 1) that simulate and certify accept."""
    return graph_case({"edges": g.edges(), "agents": g.n})


def graph_case(graph: dict) -> dict:
    """Complete a ``[graph]`` table into a case: single integrators with K = 1, c = 1."""
    return {"agents": {"model": "single-integrator"}, "graph": graph, "gain": {"K": [[1.0]], "c": 1.0}}


# --- laplacian-spectrum -----------------------------------------------------------------


def check_spectrum(g: Digraph) -> Outcome:
    """0 simple and every other eigenvalue strictly inside ``|lambda - 1| < 1``, rigorously."""
    lm = laplacian_modes(g)
    worst = max((max((1 - re) ** 2 + im**2 for re, im in m.vertices()) for m in lm.modes), default=Fraction(0))
    margin = 1 - float(worst) ** 0.5
    if lm.zero_simple and worst < 1:
        return Outcome(Status.PROVED, "0 is simple and every other eigenvalue lies in |lambda - 1| < 1.", margin,
                       {"method": lm.method, "max_distance_from_1": float(worst) ** 0.5}, _case(g), "ball arithmetic")
    if "Gershgorin" in lm.method:
        return Outcome(Status.HOLDS if worst < 1 else Status.INCONCLUSIVE, "coarse enclosure", margin, {}, _case(g), "numeric")
    refuted_disk = any(min((1 - re) ** 2 + im**2 for re, im in m.vertices()) >= 1 and m.half_width == 0 for m in lm.modes)
    status = Status.REFUTED if refuted_disk else Status.INCONCLUSIVE
    return Outcome(status, "an eigenvalue of Lhat lies outside |lambda - 1| < 1 or 0 is not simple", margin,
                   {"zero_simple": lm.zero_simple}, _case(g), "ball arithmetic")


LAPLACIAN_SPECTRUM = Claim(
    id="laplacian-spectrum",
    where="Sec. II-B, after eq. (5)",
    statement="lambda_i lies inside unit circle centered at 1+j0 for i = 2, ..., N and lambda_1 = 0",
    hypotheses=(SPANNING_TREE,),
    check=check_spectrum,
    paper_instances=lambda: [Instance(label, g) for label, g in paper_graphs()],
    strategy=lambda: strategies.digraphs(min_agents=2, max_agents=12),
    from_case=graph_of,
    method="Rigorous enclosures of the spectrum of Lhat (exact block decomposition, flint balls), "
           "compared exactly with the disk |lambda - 1| < 1; symbolically over every 2- and 3-node digraph.",
    extra=lambda: [symbolic_outcome(symbolic.laplacian_spectrum_small())],
)


# --- lemma-1 ------------------------------------------------------------------------------


def check_lemma1(g: Digraph) -> Outcome:
    """Exact left null vector: ``p_i > 0`` on roots, ``p_i = 0`` elsewhere."""
    r = exact_left_null_vector(g)
    n = g.n
    roots = set(int(a) for a in g.root_set)
    bad = [i + 1 for i in range(n) if (r[i] > 0) != (i in roots) or r[i] < 0]
    margin = min(float(r[i]) for i in roots) if roots else 0.0
    if bad:
        return Outcome(Status.REFUTED, f"p_i has the wrong sign for agents {bad}", -1.0, {"r": [str(x) for x in r]}, _case(g), "exact")
    return Outcome(Status.PROVED, "p_i > 0 exactly on the root set and 0 elsewhere.", margin,
                   {"r": [str(x) for x in r], "roots": sorted(a + 1 for a in roots)}, _case(g), "exact")


LEMMA_1 = Claim(
    id="lemma-1",
    where="Lemma 1 (Sec. II-B)",
    statement="r = [p_1, ..., p_N]^T, the left eigenvector of Lhat for lambda_1 = 0: p_i > 0 if i in R and p_i = 0 if i not in R",
    hypotheses=(SPANNING_TREE,),
    check=check_lemma1,
    paper_instances=lambda: [Instance(label, g) for label, g in paper_graphs()],
    strategy=lambda: strategies.digraphs(min_agents=2, max_agents=12),
    from_case=graph_of,
    method="The left null vector solved exactly over the rationals and its signs compared with the root set; "
           "symbolically over every 2- and 3-node digraph.",
    extra=lambda: [symbolic_outcome(symbolic.lemma1_small())],
)


# --- lemma-2 ------------------------------------------------------------------------------


def check_lemma2(g: Digraph) -> Outcome:
    """``x^T (Lhat^T Lhat - 2 Lhat) x <= 0`` for all x, decided exactly on the symmetric part.

    The reading that Theorem 4's proof needs (Delta V <= 0 for every state). The spectral
    reading (eigenvalues with nonpositive real part) is reported as evidence.
    """
    L = exact_normalized_laplacian(g)
    M = L.transpose() * L - 2 * L
    sym = (M + M.transpose()) * fmpq(1, 2)
    nsd = is_positive_semidefinite_exact(-sym, "-(Lhat^T Lhat - 2 Lhat)_sym")
    Lf = g.normalized_laplacian(sparse=False)
    Mf = Lf.T @ Lf - 2 * Lf
    top = float(np.max(np.linalg.eigvalsh((Mf + Mf.T) / 2)))
    spectral = float(np.max(np.linalg.eigvals(Mf).real))
    evidence = {"max_eig_symmetric_part": top, "max_real_eig": spectral,
                "reading": "x^T M x <= 0 for all x (the quadratic form Theorem 4's Lyapunov argument needs)"}
    if nsd:
        return Outcome(Status.PROVED, "Lhat^T Lhat - 2 Lhat is negative semidefinite (exact).", -top, evidence, _case(g), "exact")
    return Outcome(Status.REFUTED,
                   f"x^T (Lhat^T Lhat - 2 Lhat) x > 0 for some x on this {g.n}-agent digraph: the symmetric part has "
                   f"eigenvalue {top:.4g} > 0 (exact check); its eigenvalues have real parts <= {spectral:.3g}.",
                   -top, evidence, _case(g), "exact")


LEMMA_2 = Claim(
    id="lemma-2",
    where="Lemma 2 (Sec. III-C), used in Theorem 4 (eq. Im_21)",
    statement="[Lhat^T Lhat - 2 Lhat] is negative semidefinite",
    hypotheses=(SPANNING_TREE,),
    check=check_lemma2,
    paper_instances=lambda: [Instance(label, g) for label, g in paper_graphs()],
    strategy=lambda: strategies.digraphs(min_agents=2, max_agents=8),
    from_case=graph_of,
    method="Exact positive semidefiniteness of -(M + M^T)/2 over the rationals (M is not symmetric, so a "
           "semidefinite quadratic form is a statement about its symmetric part); symbolically over every 2- and "
           "3-node digraph, with the proof's eigenvalue step checked too.",
    extra=lambda: [symbolic_outcome(symbolic.lemma2_small())],
)

CLAIMS = (LAPLACIAN_SPECTRUM, LEMMA_1, LEMMA_2)
