"""Whole case dicts: a design, its attacks and a ``[run]`` table, in the case schema (docs/contracts.md, "Case schema")."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from hypothesis import strategies as st

from sim import AgentModel, Design, Digraph
from sim.attack import CHANNELS, SIGNALS

from ._common import bounds
from .attacks import attacks
from .gains import design_table, designs

__all__ = ["cases"]


def cases(
    *,
    models: st.SearchStrategy[AgentModel] | None = None,
    graphs: st.SearchStrategy[Digraph] | None = None,
    inside: bool | None = True,
    compensator: bool | None = None,
    kinds: Sequence[str] = SIGNALS,
    channels: Sequence[str] = CHANNELS,
    targets: str = "any",
    max_attacked: int = 3,
    max_attacks: int = 2,
    max_steps: int = 20,
) -> st.SearchStrategy[dict[str, Any]]:
    """Whole case dicts in the case schema (docs/contracts.md, "Case schema"), accepted by :meth:`sim.Case.from_dict`.

    A design from :func:`designs` (written by :func:`design_table`), 0..``max_attacks``
    attack tables from :func:`attacks` (IMP generators from the drawn A) and
    ``[run]`` with 1..``max_steps`` steps and a drawn seed. Plain ints, floats, strings
    and lists only: ``json.dumps`` prints it, ``dmas-verify simulate`` reads it back.

    Parameters
    ----------
    models, graphs, inside, compensator
        As for :func:`designs`.
    kinds, channels, targets, max_attacked
        As for :func:`attacks`; drawn graphs without an eligible agent are rejected.
    max_attacks : int
        Most ``[[attack]]`` tables (0 allowed: the attack-free case).
    max_steps : int
        Most simulation steps.

    Returns
    -------
    SearchStrategy[dict]

    Examples
    --------
    >>> import json
    >>> from sim import Case, simulate
    >>> spec = cases(max_steps=5).example()
    >>> trajectory = simulate(Case.from_dict(json.loads(json.dumps(spec))))
    """
    bounds(max_steps, "max_steps", 1)
    bounds(max_attacks, "max_attacks", 0)
    return _cases(
        designs(models=models, graphs=graphs, inside=inside, compensator=compensator),
        tuple(kinds), tuple(channels), targets, max_attacked, max_attacks, max_steps,
    )


@st.composite
def _cases(
    draw: st.DrawFn,
    design_strategy: st.SearchStrategy[Design],
    kinds: tuple[str, ...],
    channels: tuple[str, ...],
    targets: str,
    max_attacked: int,
    max_attacks: int,
    max_steps: int,
) -> dict[str, Any]:
    design = draw(design_strategy)
    model, graph = design.model, design.graph
    spec = design_table(design)
    # W from the floats the case carries, so that W is IMP for the A that Case.from_dict reads
    tables = draw(attacks(graph.n, model.n, model.m, graph=graph, kinds=kinds, channels=channels, targets=targets,
                          max_attacked=max_attacked, A=model.A, min_tables=0, max_tables=max_attacks))
    if tables:
        spec["attack"] = tables
    spec["run"] = {"steps": draw(st.integers(1, max_steps)), "seed": draw(st.integers(0, 2**16 - 1))}
    return spec
