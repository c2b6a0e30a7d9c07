"""Control-affine systems and disturbance models (NumPy only).

Paper mapping: Section Result, the omnidirectional robot
``xdot = R(x3) (u1, u2, u3) + d(t)``, ``y = (x1, x2)`` with ``R`` the planar rotation
about the heading ``x3``. The PPC commands the two translational inputs; ``u3 = 0``.

A system implements :class:`ControlAffineSystem`: ``xdot = f(t, x) + g(t, x) u + d``,
an output map and the state dimension; the simulator needs nothing else.

Disturbances (the paper's ``d(t)``, ``|d_i| <= d_up,i``; not published, see README):
``none``, ``constant``, ``sinusoid``, seeded bounded ``random`` (piecewise constant),
and ``outward``, the worst case that pushes the output away from the tube centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Protocol

import numpy as np

__all__ = [
    "ControlAffineSystem",
    "OmnidirectionalRobot",
    "Disturbance",
    "disturbance_from_config",
]


class ControlAffineSystem(Protocol):
    n_state: int
    n_output: int

    def f(self, t: float, x: np.ndarray) -> np.ndarray: ...

    def g(self, t: float, x: np.ndarray) -> np.ndarray: ...

    def output(self, x: np.ndarray) -> np.ndarray: ...

    def state_derivative(self, t: float, x, u, d) -> list[float]:
        """``xdot`` for state ``x``, input ``u`` and disturbance ``d`` (length ``n_state``),
        all plain float sequences."""
        ...


@dataclass(frozen=True)
class OmnidirectionalRobot:
    """``xdot = R(x3) [u1, u2, 0] + d``, ``y = (x1, x2)``: the paper's Section Result robot."""

    n_state: int = 3
    n_output: int = 2

    def f(self, t: float, x: np.ndarray) -> np.ndarray:
        return np.zeros(3)

    def g(self, t: float, x: np.ndarray) -> np.ndarray:
        c, s = math.cos(x[2]), math.sin(x[2])
        return np.array([[c, -s], [s, c], [0.0, 0.0]])

    def output(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x[:2], dtype=float)

    def state_derivative(self, t: float, x, u, d) -> list[float]:
        """``f + g u + d`` on plain float sequences (the simulator's inner loop)."""
        c, s = math.cos(x[2]), math.sin(x[2])
        return [c * u[0] - s * u[1] + d[0], s * u[0] + c * u[1] + d[1], d[2]]


@dataclass(frozen=True)
class Disturbance:
    """Additive disturbance on the output channels; ``value(t, e)`` has one entry per output.

    ``e`` is the current normalized tube error, used only by the ``outward`` model.
    """

    model: str = "none"
    value_: tuple[float, ...] = ()
    amplitude: tuple[float, ...] = ()
    frequency_hz: float = 0.0
    phase: float = 0.0
    bound: tuple[float, ...] = ()
    seed: int = 0
    hold_s: float = 0.1
    m: int = 2
    _table: np.ndarray | None = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if self.model not in ("none", "constant", "sinusoid", "random", "outward"):
            raise ValueError(
                f"simulation.disturbance.model: expected none, constant, sinusoid, random or outward, got {self.model!r}"
            )
        if self.model in ("random", "outward"):
            if len(self.bound) != self.m or any(b < 0 or not math.isfinite(b) for b in self.bound):
                raise ValueError(f"simulation.disturbance.bound: need {self.m} finite values >= 0, got {list(self.bound)}")
        if self.model == "random" and not (self.hold_s > 0):
            raise ValueError(f"simulation.disturbance.hold_s: must be > 0, got {self.hold_s}")

    def sup_norm(self) -> np.ndarray:
        """Per-axis bound ``sup_t |d_i(t)|`` of this model."""
        if self.model == "constant":
            return np.abs(np.array(self.value_))
        if self.model == "sinusoid":
            return np.abs(np.array(self.amplitude))
        if self.model in ("random", "outward"):
            return np.array(self.bound)
        return np.zeros(self.m)

    def random_table(self, t_end: float) -> np.ndarray:
        """The seeded piecewise-constant samples, one row per hold interval."""
        n = int(math.ceil(t_end / self.hold_s)) + 2
        rng = np.random.default_rng(self.seed)
        return rng.uniform(-1.0, 1.0, size=(n, self.m)) * np.array(self.bound)

    def on_grid(self, times: np.ndarray, *, table: np.ndarray | None = None) -> np.ndarray:
        """``d(t)`` at every time in ``times``, shape ``(len(times), m)``; not for ``outward``,
        which depends on the state."""
        times = np.asarray(times, dtype=float)
        if self.model == "none":
            return np.zeros((times.size, self.m))
        if self.model == "constant":
            return np.tile(np.array(self.value_), (times.size, 1))
        if self.model == "sinusoid":
            return np.sin(2.0 * math.pi * self.frequency_hz * times + self.phase)[:, None] * np.array(self.amplitude)
        if self.model == "random":
            if table is None:
                raise ValueError("random disturbance needs its table (see random_table)")
            idx = np.minimum((times / self.hold_s).astype(int), len(table) - 1)
            return table[idx]
        raise ValueError("the outward disturbance depends on the state; use value()")

    def value(self, t: float, e: np.ndarray | None = None, *, table: np.ndarray | None = None) -> np.ndarray:
        if self.model == "none":
            return np.zeros(self.m)
        if self.model == "constant":
            return np.array(self.value_)
        if self.model == "sinusoid":
            return np.array(self.amplitude) * math.sin(2.0 * math.pi * self.frequency_hz * t + self.phase)
        if self.model == "random":
            if table is None:
                raise ValueError("random disturbance needs its table (see random_table)")
            return table[min(int(t / self.hold_s), len(table) - 1)]
        # outward: push away from the centre on every axis (sign(0) taken as +1).
        sign = np.where(np.asarray(e) < 0.0, -1.0, 1.0) if e is not None else np.ones(self.m)
        return np.array(self.bound) * sign


def _vec(entry, key, m, where):
    v = entry.get(key)
    if v is None:
        raise ValueError(f"{where}.{key}: required for this disturbance model")
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        v = [v] * m
    arr = np.asarray(v, dtype=float)
    if arr.shape != (m,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{where}.{key}: expected {m} finite numbers, got {v!r}")
    return tuple(float(a) for a in arr)


def disturbance_from_config(entry: Mapping[str, Any] | None, m: int) -> Disturbance:
    """Build a :class:`Disturbance` from ``simulation.disturbance``."""
    where = "simulation.disturbance"
    if not entry:
        return Disturbance("none", m=m)
    model = entry.get("model", "none")
    if model == "none":
        return Disturbance("none", m=m)
    if model == "constant":
        return Disturbance("constant", value_=_vec(entry, "value", m, where), m=m)
    if model == "sinusoid":
        return Disturbance(
            "sinusoid",
            amplitude=_vec(entry, "amplitude", m, where),
            frequency_hz=float(entry.get("frequency_hz", 0.5)),
            phase=float(entry.get("phase", 0.0)),
            m=m,
        )
    if model in ("random", "outward"):
        return Disturbance(
            model,
            bound=_vec(entry, "bound", m, where),
            seed=int(entry.get("seed", 0)),
            hold_s=float(entry.get("hold_s", 0.1)),
            m=m,
        )
    return Disturbance(model, m=m)  # raises with the field named
