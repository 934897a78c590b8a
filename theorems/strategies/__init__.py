"""Hypothesis strategies for the paper's objects: graphs, agents, designs, attacks, cases.

Public for anyone writing property-based tests of their own theorems about discrete-time
multi-agent systems under attack. Every strategy draws small integers, booleans and
choices from short lists and builds validated project objects from them, so examples
shrink toward fewer agents, fewer edges, weight 1, the oscillator / single integrator,
no attack vector and step 0. Numbers are dyadic rationals (denominators dividing 64)
wherever the construction allows it: exact as floats, as decimals and as rationals, so a
case printed as JSON or TOML and pasted into ``dmas-verify simulate`` / ``certify`` is the
same case, exactly. (Only coupling gains are short decimals such as 0.3, whose float is
not exactly 3/10; they sit well inside or outside the admissible set, see
:data:`COUPLING_MARGIN`.) As in hypothesis's own API, every option is keyword-only.

One module per kind of object drawn, all re-exported here:

* :mod:`~theorems.strategies.graphs`: :func:`digraphs`, :data:`WEIGHTS`;
* :mod:`~theorems.strategies.models`: :func:`agent_models`;
* :mod:`~theorems.strategies.gains`: :func:`weight_matrices`, :func:`dare_gains`,
  :func:`coupling_gains` (:data:`COUPLING_MARGIN`), :func:`designs`, :func:`design_table`;
* :mod:`~theorems.strategies.attacks`: :func:`attacks` (:data:`SPECTRA`; its IMP
  generators are :func:`verify.imp.imp_generators` and :func:`verify.imp.generators_by_spectrum`);
* :mod:`~theorems.strategies.cases`: :func:`cases`.

>>> from hypothesis import given
>>> from sim import Case
>>> @given(cases(max_steps=5))
... def test_every_case_loads(spec):
...     Case.from_dict(spec)
"""

from __future__ import annotations

from .attacks import SPECTRA, attacks
from .cases import cases
from .gains import (
    COUPLING_MARGIN,
    coupling_gains,
    dare_gains,
    design_table,
    designs,
    weight_matrices,
)
from .graphs import WEIGHTS, digraphs
from .models import agent_models

__all__ = [
    "COUPLING_MARGIN",
    "SPECTRA",
    "WEIGHTS",
    "agent_models",
    "attacks",
    "cases",
    "coupling_gains",
    "dare_gains",
    "design_table",
    "designs",
    "digraphs",
    "weight_matrices",
]
