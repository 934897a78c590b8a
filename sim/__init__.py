"""The reference simulator of dmas-verify: the paper's dynamics and nothing else.

Bottom layer: ``reports -> theorems -> verify -> sim``. Build a :class:`Case` from a
mapping or a file (:func:`load_case`), or from a python-control ``StateSpace`` or numpy
arrays (:func:`case_from_statespace`); run it with :func:`simulate`. :func:`consensus_run`
simulates the classic single-integrator iteration ``x(k+1) = (I - step L) x(k)`` (plain or
normalized Laplacian), for figures of consensus claims.
"""

from .attack import Attack, Signal
from .case import Case, Leader, RunSettings, augmented_graph, load_case, parse_spec, read_spec
from .design import Compensator, DareGain, Design, dare_gain, riccati_gain
from .engine import Event, Trajectory, consensus_run, simulate
from .errors import CaseError
from .graph import SPARSE_THRESHOLD, Digraph
from .interop import case_from_statespace
from .model import NAMED_MODELS, AgentModel
from .toml_writer import case_to_toml

__all__ = [
    "AgentModel",
    "Attack",
    "Case",
    "CaseError",
    "Compensator",
    "DareGain",
    "Design",
    "Digraph",
    "Event",
    "Leader",
    "NAMED_MODELS",
    "RunSettings",
    "SPARSE_THRESHOLD",
    "Signal",
    "Trajectory",
    "augmented_graph",
    "case_from_statespace",
    "case_to_toml",
    "consensus_run",
    "dare_gain",
    "riccati_gain",
    "load_case",
    "parse_spec",
    "read_spec",
    "simulate",
]
