"""Cases from python-control objects and numpy arrays, for the Python API.

:func:`case_from_statespace` takes a discrete-time ``control.StateSpace`` or the pair of
arrays ``(A, B)``, writes the case schema's dict (docs/contracts.md, "Case schema") from its keyword arguments and
validates it with the one validator, :func:`sim.case.validate_spec`. The dict is the
returned case's ``spec``: plain floats and lists, ready for :func:`sim.case_to_toml` or
``json.dumps``.

The gain's sign
---------------
The paper's protocol is ``u_i = c K eps_i`` (eq. 3) with
``eps_i = (1 + h_i)^-1 sum_j a_ij (x_j - x_i)``, so ``eps = -(Lhat kron I) x`` and each
Laplacian mode ``lambda`` feeds back ``u = -c lambda K x``: the closed loop is
``A - c lambda B K``. python-control's ``dlqr`` designs ``u = -K x`` (closed loop
``A - B K``) with ``K = (R + B^T P B)^-1 B^T P A``, which is the paper's (d7). The two
conventions agree: ``dlqr``'s ``K`` is passed as it is, no sign changes, and a ``K`` from
``dlqr(A, B, Q, R)`` is the gain the suite solves for itself from ``Q`` and ``R``.

Only ``A`` and ``B`` of a state-space system enter the case: the agents exchange their
states (eq. 2), never outputs, so ``C`` and ``D`` play no part. The sample time is not part
of a case either (the dynamics run in steps ``k``); the system only has to be discrete-time.
Values are read as floats, so what is certified is their binary values (docs/contracts.md, "Rigour").
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from types import ModuleType
from typing import Any

import numpy as np
import numpy.typing as npt

from .case import Case, validate_spec
from .errors import CaseError
from .values import describe

#: The Python argument each table (or table.key) of the schema comes from; ``gain`` alone is
#: the DARE's failure on an unstabilizable ``(A, B)``.
_ARGUMENTS = {"agents": "sys", "gain": "sys", "gain.K": "K", "gain.Q": "Q", "gain.R": "R", "gain.c": "c",
              "graph": "graph", "compensator": "compensator", "attack": "attacks", "run": "run"}


def _control() -> ModuleType:
    try:
        import control
    except ImportError:
        raise ImportError("case_from_statespace needs python-control for a StateSpace (not for a pair (A, B)), which is "
                          "not installed: pip install control") from None
    return control


def _matrix(value: Any, argument: str) -> list[list[float]]:
    """``value`` as a nested list of floats, refusing what is not a 2-D real array."""
    try:
        array = np.asarray(value)
        if np.iscomplexobj(array):
            raise TypeError("complex entries")
        array = array.astype(float)
    except (TypeError, ValueError):
        raise CaseError(argument, f"expected a 2-D array of real numbers; found {describe(value)}") from None
    if array.ndim != 2:
        raise CaseError(argument, f"expected a 2-D array (a matrix); found an array of shape {array.shape}")
    return array.tolist()


def _weight(value: Any, argument: str) -> str | list[list[float]]:
    return value if isinstance(value, str) else _matrix(value, argument)


def _graph(graph: Any) -> dict[str, Any]:
    if isinstance(graph, str):
        return {"name": graph}
    if isinstance(graph, Mapping):
        return dict(graph)
    return {"adjacency": _matrix(graph, "graph")}


def _table(value: Any) -> Any:
    """A mapping as the dict the validator reads (anything else is left for it to refuse)."""
    return dict(value) if isinstance(value, Mapping) else value


def _gain(K: Any, Q: Any, R: Any, c: Any) -> dict[str, Any]:
    if isinstance(c, bool) or not isinstance(c, (int, float, np.integer, np.floating)):
        raise CaseError("c", f"expected a positive real number; found {describe(c)}")
    weights = [name for name, value in (("Q", Q), ("R", R)) if value is not None]
    if K is None and not weights:
        raise CaseError("K", "expected K (e.g. from control.dlqr), Q and R (the suite solves the DARE (d7)-(d8)), or "
                        "both; found neither")
    if isinstance(K, tuple) and len(K) == 3:
        raise CaseError("K", "expected an m x n gain matrix; found a tuple of 3 (control.dlqr returns (K, S, E): pass K)")
    gain: dict[str, Any] = {}
    if K is not None and not weights:  # beside Q and R, K is checked against their design (_designed_gain)
        gain["K"] = _matrix(K, "K")
    if Q is not None:
        gain["Q"] = _weight(Q, "Q")
    if R is not None:
        gain["R"] = _weight(R, "R")
    gain["c"] = float(c)
    return gain


def _agents(sys: Any) -> dict[str, list[list[float]]]:
    """The ``[agents]`` table of a discrete-time StateSpace or of a pair ``(A, B)``."""
    if isinstance(sys, (tuple, list)):
        if len(sys) != 2:
            raise CaseError("sys", f"expected a control.StateSpace or the pair (A, B); found a sequence of {len(sys)}")
        return {"A": _matrix(sys[0], "sys[0]"), "B": _matrix(sys[1], "sys[1]")}
    control = _control()
    if not isinstance(sys, control.StateSpace):
        raise CaseError("sys", f"expected a control.StateSpace or the pair (A, B); found {type(sys).__name__} "
                        "(control.ss(sys) realizes one; a given K must be for that realization)")
    if not control.isdtime(sys, strict=True):
        found = ("an unspecified timebase (dt = None); give it one, e.g. control.ss(A, B, C, D, dt=True)" if sys.dt is None
                 else f"a continuous-time system (dt = {sys.dt!r}); discretize it with control.c2d(sys, Ts)")
        raise CaseError("sys", f"expected a discrete-time system (dt True or a positive sample time); found {found}")
    return {"A": _matrix(sys.A, "sys.A"), "B": _matrix(sys.B, "sys.B")}


def _validated(spec: dict[str, Any]) -> Case:
    """:func:`sim.case.validate_spec`, its error re-raised against the Python argument it concerns."""
    try:
        return validate_spec(spec, "case_from_statespace")
    except CaseError as exc:
        match = re.match(r"([a-z]+)(\.[A-Za-z0-9_]+)?", exc.field)
        argument = (_ARGUMENTS.get(match.group(0)) or _ARGUMENTS.get(match.group(1))) if match else None
        if argument is None or argument == exc.field:
            raise
        raise CaseError(argument, str(exc)) from None


def case_from_statespace(
    sys: Any,
    *,
    graph: str | Mapping[str, Any] | npt.ArrayLike,
    c: float,
    K: npt.ArrayLike | None = None,
    Q: npt.ArrayLike | str | None = None,
    R: npt.ArrayLike | str | None = None,
    compensator: Mapping[str, Any] | None = None,
    attacks: Sequence[Mapping[str, Any]] = (),
    run: Mapping[str, Any] | None = None,
) -> Case:
    """Build a validated case whose agents are ``x(k+1) = A x(k) + B u(k)``.

    Parameters
    ----------
    sys : control.StateSpace or (array_like, array_like)
        A discrete-time ``control.StateSpace`` (``sys.dt`` True or a positive sample time),
        of which only ``A`` and ``B`` are used (the agents exchange states, not outputs);
        or the pair ``(A, B)`` of an n x n and an n x m array, which needs no python-control.
    graph : str, mapping or array_like
        A named graph (``"cycle:6"``, ``"path:5"``, ``"example-1"``, ...), a ``[graph]``
        table (e.g. ``{"edges": [[1, 2], [2, 3]]}``, 1-based), or an N x N adjacency with
        ``a_ij > 0`` iff agent i receives from agent j.
    c : float
        The coupling gain of ``u_i = c K eps_i`` (eq. 3).
    K : array_like, optional
        The m x n gain, e.g. the first result of ``control.dlqr(A, B, Q, R)``, passed as it is
        (the conventions agree; see the module docstring). Alone, the case's gain is ``K``;
        beside ``Q``/``R`` it must be their DARE design's gain (to :data:`GAIN_AGREEMENT`).
    Q, R : array_like or "identity", optional
        Weights of the DARE design (d7)-(d8), which the suite solves; one left out is the
        identity. Given (with or without ``K``), the case is that design: its ``[gain]`` holds
        ``Q`` and ``R``, so the checks of the DARE (``dare``) see them.
    compensator : mapping, optional
        The ``[compensator]`` table, e.g. ``{"theta": 0.3}``: the resilient protocol.
    attacks : sequence of mappings
        ``[[attack]]`` tables, e.g. ``{"agent": 3, "channel": "actuator", "signal": "sin"}``.
    run : mapping, optional
        The ``[run]`` table, e.g. ``{"steps": 200, "seed": 1}``.

    Returns
    -------
    Case
        Validated by :func:`sim.case.validate_spec`; its ``spec`` is the case dict (floats
        and lists), for :func:`sim.case_to_toml`.

    Raises
    ------
    ImportError
        When ``sys`` is not a pair and python-control is not installed.
    CaseError
        On one line, naming the argument (and the schema field) that is wrong: ``sys`` when
        it is not a StateSpace or a pair, is continuous-time (discretize it with
        ``control.c2d``) or its ``A``, ``B`` are not a model; ``K`` when, given beside ``Q``
        and ``R``, it is not their design's gain.
    """
    spec: dict[str, Any] = {"agents": _agents(sys), "graph": _graph(graph), "gain": _gain(K, Q, R, c)}
    if compensator is not None:
        spec["compensator"] = _table(compensator)
    if not isinstance(attacks, (list, tuple)):
        raise CaseError("attacks", "expected a list of attack tables (dicts with the keys of [[attack]]); "
                        f"found {describe(attacks)}")
    if attacks:
        spec["attack"] = [_table(a) for a in attacks]
    if run is not None:
        spec["run"] = _table(run)
    case = _validated(spec)
    if K is not None and (Q is not None or R is not None):
        _designed_gain(case, _matrix(K, "K"))
    return case


#: How far (largest entry, relative to the largest of the design's gain) a ``K`` given beside ``Q``
#: and ``R`` may be from their DARE gain: dlqr's and scipy's solutions of one DARE agree far closer.
GAIN_AGREEMENT = 1e-8


def _designed_gain(case: Case, K: list[list[float]]) -> None:
    """Refuse a ``K`` given beside ``Q`` and ``R`` that is not their DARE design's gain (d7)."""
    given, designed = np.asarray(K, dtype=float), case.design.K
    if given.shape != designed.shape:
        raise CaseError("K", f"expected the {designed.shape[0]} x {designed.shape[1]} DARE gain of Q and R "
                        f"(control.dlqr(A, B, Q, R)[0]); found a {given.shape[0]} x {given.shape[1]} matrix")
    gap = float(np.max(np.abs(given - designed)))
    if not gap <= GAIN_AGREEMENT * max(1.0, float(np.max(np.abs(designed)))):  # a nan in K too
        raise CaseError("K", "expected the DARE gain of Q and R (control.dlqr(A, B, Q, R)[0]); found one that differs "
                        f"from it by {gap:.3g} (largest entry): pass K alone for a gain of another design")
