"""The approximation-free prescribed-performance controller (PPC), eq. ``control_scheme``.

Per output axis ``i`` (first stage, ``phi_1 = w(t)``, eq. ``error_norm``):

* normalized error ``e_i = (y_i - c_i(t)) / w_i(t)``;
* transformed error ``eps_i = ln((1 + e_i) / (1 - e_i))``;
* saturated law ``u_i = -u_max,i (2 / pi) arctan(K_i eps_i)`` (eq. ``control_scheme``);
* unsaturated law ``u_i = -K_i eps_i`` (Section Comparison).

Sign: eq. ``control_scheme`` is printed as ``-K ln((1 - e) / (1 + e))`` with
``e = (y - c) / w``, which pushes the output *out* of the tube (``e > 0`` gives
``u > 0``). We implement the stabilizing sign that Das et al.'s code uses and read the
printed sign as a typo (README "Ambiguities").

``|e_i| >= 1`` means the output has left the tube; :meth:`PPController.control`
reports it through :class:`TubeExit` instead of returning a NaN or Inf.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["PPController", "TubeExit", "normalized_error", "transformed_error"]


class TubeExit(Exception):
    """The output reached the tube boundary (``|e| >= 1``) on ``axis`` at normalized error ``e``."""

    def __init__(self, axis: int, e: float):
        super().__init__(f"output left the tube on axis {axis} (e = {e:+.6f})")
        self.axis = axis
        self.e = e


def normalized_error(y, center, width) -> np.ndarray:
    """``e = (y - c) / w`` (eq. ``error_norm`` with ``phi_1 = w``)."""
    return (np.asarray(y, dtype=float) - np.asarray(center, dtype=float)) / np.asarray(width, dtype=float)


def transformed_error(e) -> np.ndarray:
    """``eps = ln((1 + e) / (1 - e)) = 2 artanh(e)``, finite for ``|e| < 1``."""
    return 2.0 * np.arctanh(np.asarray(e, dtype=float))


@dataclass(frozen=True)
class PPController:
    """PPC with gains ``K`` (diagonal) and limits ``u_max`` per axis.

    ``saturated=False`` gives the raw demand ``-K eps`` used for the effort comparison.
    """

    K: tuple[float, ...]
    u_max: tuple[float, ...]
    saturated: bool = False

    def __post_init__(self):
        k = tuple(float(v) for v in self.K)
        u = tuple(float(v) for v in self.u_max)
        if len(k) != len(u):
            raise ValueError(f"controller.K has {len(k)} axes, controller.u_max has {len(u)}")
        if any(not (math.isfinite(v) and v > 0) for v in k):
            raise ValueError(f"controller.K: gains must be positive, got {list(k)}")
        if any(not (math.isfinite(v) and v > 0) for v in u):
            raise ValueError(f"controller.u_max: limits must be positive, got {list(u)}")
        object.__setattr__(self, "K", k)
        object.__setattr__(self, "u_max", u)

    def control(self, y, center, width) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(u, e)``; raise :class:`TubeExit` when ``|e| >= 1`` on some axis."""
        u, e = self.control_values(y, center, width)
        return np.array(u), np.array(e)

    def control_values(self, y, center, width) -> tuple[list[float], list[float]]:
        """:meth:`control` on plain float sequences, for the simulator's loop: NumPy's
        per-call overhead on 2-vectors costs more than the arithmetic."""
        u, e = [], []
        for i, (yi, ci, wi) in enumerate(zip(y, center, width)):
            ei = (float(yi) - float(ci)) / float(wi) if wi > 0 else math.inf  # a tube with no interior
            if not abs(ei) < 1.0:
                raise TubeExit(i, ei if math.isfinite(ei) else math.copysign(1e6, ei if not math.isnan(ei) else 1.0))
            eps = math.log((1.0 + ei) / (1.0 - ei))
            k = self.K[i]
            u.append(-self.u_max[i] * (2.0 / math.pi) * math.atan(k * eps) if self.saturated else -k * eps)
            e.append(ei)
        return u, e
