"""Plants in the lower-triangular form of eq. ``MIMO_system`` with ``N >= 2`` (NumPy only).

Each model has the members a system model has (``name``, ``n_state``, ``n_output``,
``derivative``, ``output``, ``held_rate``, ``bounds``) plus ``order`` (``N``),
``stages(x)`` (the state as ``(..., N, m)``, ``x_1`` first, for
:class:`stt.backstepping.BacksteppingController`) and ``stage_bounds`` (the bounds of
Assumptions 1-2 for every stage).

* :class:`OmnidirectionalAcceleration` -- the omnidirectional robot driven by body-frame
  accelerations: state ``(p1, p2, x3, v1, v2)`` with world-frame position ``p``, heading
  ``x3`` and world-frame velocity ``v``; ``p' = v + d_1`` (``f_1 = 0``, ``G_1 = I``),
  ``v' = R2(x3) a + d_2`` (``f_2 = 0``, ``G_2 = R2(x3)``), ``x3' = u3`` (a constant yaw
  rate, as for the first-order robot); ``y = p``.  As there, the symmetric part of
  ``R2(x3)`` is ``cos(x3) I``: ``g_low,2 = min cos x3`` over the run's heading range,
  ``g_up,2 = 1``.

The disturbance ``d`` given to :meth:`derivative` is ``(R, N m)`` (``d_1`` then ``d_2``),
or ``(R, m)``: ``d_1`` alone, on the output, where the first-order models take theirs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["OmnidirectionalAcceleration", "StageModelBounds"]


@dataclass(frozen=True)
class StageModelBounds:
    """Per-axis bounds of Assumptions 1-2 that a model guarantees for one stage."""

    f_up: tuple[float, ...]
    g_up: tuple[float, ...]
    g_low: tuple[float, ...]
    reason: str = ""


def _min_cos(a: float, b: float) -> float:
    """``min cos(x)`` for ``x`` in ``[a, b]``."""
    lo, hi = min(a, b), max(a, b)
    k = math.ceil((lo - math.pi) / (2.0 * math.pi))
    if math.pi + 2.0 * math.pi * k <= hi:
        return -1.0
    return min(math.cos(lo), math.cos(hi))


@dataclass(frozen=True)
class OmnidirectionalAcceleration:
    """See the module docstring; ``u3`` is the constant yaw rate (rad/s)."""

    u3: float = 0.0
    name: str = "omnidirectional_acceleration"
    n_state: int = 5
    n_output: int = 2
    order: int = 2

    def __post_init__(self):
        if not math.isfinite(float(self.u3)):
            raise ValueError(f"system.u3: must be finite, got {self.u3!r}")

    def stages(self, x) -> np.ndarray:
        """``(..., 2, 2)``: ``x_1 = p`` and ``x_2 = v``."""
        x = np.asarray(x, dtype=float)
        return np.stack([x[..., 0:2], x[..., 3:5]], axis=-2)

    def derivative(self, x, u, d):
        """``xdot`` for ``x`` (R, 5), accelerations ``u`` (R, 2), ``d`` (R, 4): ``(d_1, d_2)``,
        or (R, 2): ``d_1`` with ``d_2 = 0``."""
        d = np.asarray(d, dtype=float)
        if d.shape[-1] == 2:
            d = np.concatenate([d, np.zeros_like(d)], axis=-1)
        elif d.shape[-1] != 4:
            raise ValueError(f"disturbance: expected (R, 2) or (R, 4), got {d.shape}")
        c, s = np.cos(x[:, 2]), np.sin(x[:, 2])
        out = np.empty_like(x)
        out[:, 0] = x[:, 3] + d[:, 0]
        out[:, 1] = x[:, 4] + d[:, 1]
        out[:, 2] = self.u3
        out[:, 3] = c * u[:, 0] - s * u[:, 1] + d[:, 2]
        out[:, 4] = s * u[:, 0] + c * u[:, 1] + d[:, 3]
        return out

    def output(self, x):
        return np.asarray(x)[..., 0:2]

    def held_rate(self, x, u):
        return None  # the position moves with the velocity, which the held input changes

    def stage_bounds(self, *, x0, t_c: float) -> tuple[StageModelBounds, StageModelBounds]:
        x3 = float(x0[2])
        end = x3 + float(self.u3) * float(t_c)
        g_low = _min_cos(x3, end)
        reason = f"min cos x3 for x3 in [{min(x3, end):g}, {max(x3, end):g}] rad (x3(0) = {x3:g}, u3 = {self.u3:g} rad/s)"
        return (StageModelBounds((0.0, 0.0), (1.0, 1.0), (1.0, 1.0), "p' = v: G_1 = I"),
                StageModelBounds((0.0, 0.0), (1.0, 1.0), (g_low, g_low), reason))

    def bounds(self, *, x0, t_c: float) -> StageModelBounds:
        """Stage 1's bounds (what a first-order reading of the model would check)."""
        return self.stage_bounds(x0=x0, t_c=t_c)[0]
