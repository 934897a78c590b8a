"""Attack signals on the actuator (eq. 7) and sensor (eq. 8) channels.

A :class:`Signal` is one of ``const``, ``sin``, ``imp`` (an exosystem
``w(k+1) = W w(k)``, ``f = C w``, Def. 3) or seeded ``random``; it is zero before its
``start`` step and ``k`` is always the absolute step. An :class:`Attack` applies a
signal to one channel of one or several agents. The leader's reference ``r(k)`` is a
:class:`Signal` too.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from .errors import CaseError
from .values import ExactMatrix, choice, exact_scalar, exact_vector, integer, matrix, table

SIGNALS = ("const", "sin", "imp", "random")
CHANNELS = ("actuator", "sensor")

SIGNAL_KEYS = ("signal", "amplitude", "frequency", "phase", "vector", "start", "W", "f0", "C", "seed")


@dataclass(frozen=True, eq=False)
class Signal:
    """A deterministic or seeded vector signal of dimension ``dim``.

    Parameters
    ----------
    kind : {"const", "sin", "imp", "random"}
        ``const``: ``amplitude * vector``; ``sin``: ``amplitude * sin(frequency k + phase)
        * vector``; ``imp``: ``amplitude * C W^(k - start) f0``; ``random``: independent
        draws uniform in ``[-amplitude, amplitude]`` per component (and per agent), from
        ``seed``.
    dim : int
        Dimension of the values (m for an actuator, n for a sensor).
    start : int
        The signal is zero for ``k < start``.
    amplitude_exact, vector_exact, W_exact, f0_exact, C_exact, frequency_exact, phase_exact : optional
        The exact rationals the user wrote for ``amplitude``, ``vector``, ``W``, ``f0``,
        ``C``, ``frequency`` and ``phase`` (decimals as decimals), beside the floats the
        simulator uses; None
        when not given in a case table (a float from the Python API counts as its
        binary value; the default vector is all ones exactly).
    """

    kind: str
    dim: int
    amplitude: float = 1.0
    frequency: float = 1.0
    phase: float = 0.0
    vector: np.ndarray | None = None
    start: int = 0
    W: np.ndarray | None = None
    f0: np.ndarray | None = None
    C: np.ndarray | None = None
    seed: int = 0
    amplitude_exact: Fraction | None = None
    vector_exact: tuple[Fraction, ...] | None = None
    W_exact: ExactMatrix | None = None
    f0_exact: tuple[Fraction, ...] | None = None
    C_exact: ExactMatrix | None = None
    frequency_exact: Fraction | None = None
    phase_exact: Fraction | None = None

    @classmethod
    def from_table(cls, spec: dict[str, Any], dim: int, field: str, default_seed: int = 0) -> Signal:
        """Validate a signal table (the keys of an ``[[attack]]`` or ``reference``)."""
        kind = choice(spec.get("signal"), f"{field}.signal", SIGNALS)
        get = spec.get
        vec_exact = exact_vector(get("vector"), f"{field}.vector", dim) if "vector" in spec else (Fraction(1),) * dim
        W = f0 = C = W_exact = f0_exact = C_exact = None
        if kind == "imp":
            for key in ("W", "f0"):
                if key not in spec:
                    raise CaseError(f"{field}.{key}", "missing; an imp signal needs W and f0 (f(start) = C f0, f(k+1) = W f(k))")
            W, W_exact = matrix(spec["W"], f"{field}.W", exact=True)
            q = W.shape[0]
            if W.shape[1] != q:
                raise CaseError(f"{field}.W", f"has shape {W.shape[0]} x {W.shape[1]}; expected a square matrix")
            f0_exact = exact_vector(spec["f0"], f"{field}.f0", q)
            f0 = np.array([float(v) for v in f0_exact])
            if "C" in spec:
                C, C_exact = matrix(spec["C"], f"{field}.C", exact=True)
                if C.shape != (dim, q):
                    raise CaseError(f"{field}.C", f"has shape {C.shape[0]} x {C.shape[1]}; expected {dim} x {q}")
            elif q != dim:
                raise CaseError(f"{field}.W", f"is {q} x {q}; expected {dim} x {dim} (the channel's dimension), or give C ({dim} x {q})")
        for unused in ("W", "f0", "C"):
            if kind != "imp" and unused in spec:
                raise CaseError(f"{field}.{unused}", f"is only used by signal = \"imp\"; found signal = {kind!r}")
        amplitude = exact_scalar(get("amplitude", 1), f"{field}.amplitude")
        frequency = exact_scalar(get("frequency", 1), f"{field}.frequency")
        phase = exact_scalar(get("phase", 0), f"{field}.phase")
        return cls(
            kind,
            dim,
            amplitude=float(amplitude),
            frequency=float(frequency),
            phase=float(phase),
            vector=np.array([float(v) for v in vec_exact]),
            start=integer(get("start", 0), f"{field}.start", minimum=0),
            W=W,
            f0=f0,
            C=C,
            seed=integer(get("seed", default_seed), f"{field}.seed", minimum=0),
            amplitude_exact=amplitude,
            vector_exact=vec_exact,
            W_exact=W_exact,
            f0_exact=f0_exact,
            C_exact=C_exact,
            frequency_exact=frequency,
            phase_exact=phase,
        )

    def stream(self, rows: int = 1) -> Iterator[np.ndarray]:
        """Yield the values at k = 0, 1, 2, ...: arrays of shape ``(dim,)``, or
        ``(rows, dim)`` for ``random`` (one independent draw per attacked agent)."""
        zero = np.zeros((rows, self.dim) if self.kind == "random" else self.dim)
        vec = self.vector if self.vector is not None else np.ones(self.dim)
        state = None if self.f0 is None else self.f0.copy()
        k = 0
        while True:
            if k < self.start:
                yield zero
            elif self.kind == "const":
                yield self.amplitude * vec
            elif self.kind == "sin":
                yield self.amplitude * np.sin(self.frequency * k + self.phase) * vec
            elif self.kind == "imp":
                assert state is not None and self.W is not None, "from_table gives an imp signal its W and f0"
                out = state if self.C is None else self.C @ state
                yield self.amplitude * out
                state = self.W @ state
            else:
                rng = np.random.default_rng([self.seed, k])
                yield self.amplitude * rng.uniform(-1.0, 1.0, (rows, self.dim))
            k += 1

    def chunks(self, size: int, rows: int = 1) -> Iterator[np.ndarray]:
        """Yield the values in consecutive blocks of ``size`` steps from k = 0: arrays of
        shape ``(size, dim)``, or ``(size, rows, dim)`` for ``random``.

        The values are those of :meth:`stream`, by the same floating-point operations;
        ``const`` and ``sin`` are computed a block at a time, vectorized over k.
        """
        if self.kind in ("const", "sin"):
            vec = self.vector if self.vector is not None else np.ones(self.dim)
            for first in itertools.count(0, size):
                k = np.arange(first, first + size)
                if self.kind == "const":
                    block = np.tile(self.amplitude * vec, (size, 1))
                else:
                    block = (self.amplitude * np.sin(self.frequency * k + self.phase))[:, None] * vec
                block[k < self.start] = 0.0
                yield block
        else:
            it = self.stream(rows)
            while True:
                yield np.stack([next(it) for _ in range(size)])

    def values(self, steps: int, rows: int = 1) -> np.ndarray:
        """The first ``steps + 1`` values stacked: shape ``(steps + 1, dim)`` or, for
        ``random``, ``(steps + 1, rows, dim)``."""
        return next(self.chunks(steps + 1, rows))


@dataclass(frozen=True, eq=False)
class Attack:
    """A signal injected into one channel of some agents.

    Parameters
    ----------
    agents : tuple of int
        0-based indices of the compromised agents (1-based in case files).
    channel : {"actuator", "sensor"}
        ``actuator``: ``u_i^c = u_i + u_i^a`` (eq. 7), dimension m; ``sensor``:
        ``x_i^c = x_i + x_i^a`` (eq. 8), dimension n.
    signal : Signal
    """

    agents: tuple[int, ...]
    channel: str
    signal: Signal

    @classmethod
    def from_table(cls, spec: Any, n_agents: int, n: int, m: int, field: str, default_seed: int = 0) -> Attack:
        """Validate an ``[[attack]]`` table against N agents with n states and m inputs."""
        table(spec, field, ("agent", "channel") + SIGNAL_KEYS)
        if "agent" not in spec:
            raise CaseError(f"{field}.agent", f"missing; expected an agent number 1..{n_agents} or a list of them")
        raw = spec["agent"] if isinstance(spec["agent"], list) else [spec["agent"]]
        if not raw:
            raise CaseError(f"{field}.agent", f"expected an agent number 1..{n_agents} or a non-empty list; found []")
        agents = []
        for a in raw:
            a = integer(a, f"{field}.agent")
            if not 1 <= a <= n_agents:
                raise CaseError(f"{field}.agent", f"expected an agent number in 1..{n_agents}; found {a}")
            agents.append(a - 1)
        if len(set(agents)) != len(agents):
            raise CaseError(f"{field}.agent", f"lists an agent twice: {raw}")
        channel = choice(spec.get("channel", "actuator"), f"{field}.channel", CHANNELS)
        dim = m if channel == "actuator" else n
        return cls(tuple(agents), channel, Signal.from_table(spec, dim, field, default_seed))
