"""System models behind one interface (NumPy only), chosen by ``system.model``.

A model gives the state derivative ``xdot = f(x) + g(x) u + d`` batched over runs, the
output map ``y = h(x)``, and the bounds of Assumptions 1-2 over a run
(:meth:`SystemModel.bounds`), which the config layer checks against ``system.f_up``,
``system.g_up`` and ``system.g_low`` (a config may be more cautious than the model, never
less). The simulator (:mod:`stt.simulator`) needs nothing else.

Models (:data:`MODELS`):

* ``omnidirectional`` -- the paper's Section Result robot, ``xdot = R(x3) (u1, u2, u3) + d``,
  ``y = (x1, x2)``, with ``R`` the rotation about the heading ``x3``. The PPC commands
  ``u1, u2``; the yaw rate ``u3`` is a constant from ``system.u3`` (default 0), so the
  heading is ``x3(t) = x3(0) + u3 t``. On the output, ``g = R2(x3)`` (the planar
  rotation), whose symmetric part is ``cos(x3) I``: ``g_low = min cos x3`` over the run's
  heading range, ``g_up = |R2| = 1``, ``f_up = 0``.
* ``single_integrator`` -- ``ydot = u + d``, ``y = x``: ``f = 0``, ``g = I``.
* ``omnidirectional_acceleration`` -- the same robot driven by accelerations (N = 2,
  :mod:`stt.cascade_models`), tracked by the cascade of ``controller.stages``.

Adding a robot: a class with these members and one entry in :data:`MODELS` (and in the
schema's ``system.model`` enum).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Protocol

import numpy as np

__all__ = ["SystemModel", "ModelBounds", "OmnidirectionalRobot", "SingleIntegrator", "MODELS", "model_from_section",
           "check_bounds"]


@dataclass(frozen=True)
class ModelBounds:
    """Per-axis bounds of Assumptions 1-2 that a model guarantees over a run."""

    f_up: tuple[float, ...]
    g_up: tuple[float, ...]
    g_low: tuple[float, ...]
    reason: str = ""


class SystemModel(Protocol):
    """What the simulator and the config layer need from a system."""

    name: str
    n_state: int
    n_output: int

    def derivative(self, x: np.ndarray, u: np.ndarray, d: np.ndarray) -> np.ndarray:
        """``xdot`` for states ``x`` (R, n), inputs ``u`` (R, m), output disturbances ``d`` (R, m)."""
        ...

    def output(self, x: np.ndarray) -> np.ndarray:
        """``y = h(x)``, (R, n) -> (R, m)."""
        ...

    def held_rate(self, x: np.ndarray, u: np.ndarray) -> np.ndarray | None:
        """``f(x) + g(x) u`` (R, n) when it stays constant while ``u`` is held from ``x`` (the
        simulator then skips re-evaluating it at every RK4 stage), else ``None``."""
        ...

    def bounds(self, *, x0, t_c: float) -> ModelBounds:
        """The bounds of Assumptions 1-2 over ``[0, t_c]`` from the initial state ``x0``."""
        ...


def _min_cos(a: float, b: float) -> float:
    """``min cos(x)`` for ``x`` in ``[a, b]``."""
    lo, hi = min(a, b), max(a, b)
    k = math.ceil((lo - math.pi) / (2.0 * math.pi))
    if math.pi + 2.0 * math.pi * k <= hi:
        return -1.0
    return min(math.cos(lo), math.cos(hi))


@dataclass(frozen=True)
class OmnidirectionalRobot:
    """``xdot = R(x3) (u1, u2, u3) + d``, ``y = (x1, x2)``: the paper's Section Result robot."""

    u3: float = 0.0
    name: str = "omnidirectional"
    n_state: int = 3
    n_output: int = 2

    def derivative(self, x, u, d):
        c, s = np.cos(x[:, 2]), np.sin(x[:, 2])
        out = np.empty_like(x)
        out[:, 0] = c * u[:, 0] - s * u[:, 1] + d[:, 0]
        out[:, 1] = s * u[:, 0] + c * u[:, 1] + d[:, 1]
        out[:, 2] = self.u3  # the disturbance acts on the outputs
        return out

    def output(self, x):
        return x[..., :2]

    def held_rate(self, x, u):
        if self.u3 != 0.0:
            return None  # the heading turns, and R(x3) with it
        c, s = np.cos(x[:, 2]), np.sin(x[:, 2])
        out = np.zeros_like(x)
        out[:, 0] = c * u[:, 0] - s * u[:, 1]
        out[:, 1] = s * u[:, 0] + c * u[:, 1]
        return out

    def bounds(self, *, x0, t_c: float) -> ModelBounds:
        x3 = float(x0[2])
        end = x3 + self.u3 * float(t_c)
        g_low = _min_cos(x3, end)
        reason = f"min cos x3 for x3 in [{min(x3, end):g}, {max(x3, end):g}] rad (x3(0) = {x3:g}, u3 = {self.u3:g} rad/s)"
        return ModelBounds(f_up=(0.0, 0.0), g_up=(1.0, 1.0), g_low=(g_low, g_low), reason=reason)


@dataclass(frozen=True)
class SingleIntegrator:
    """``ydot = u + d``, ``y = x`` with ``m`` axes."""

    m: int = 2
    name: str = "single_integrator"

    @property
    def n_state(self) -> int:
        return self.m

    @property
    def n_output(self) -> int:
        return self.m

    def derivative(self, x, u, d):
        return u + d

    def output(self, x):
        return x

    def held_rate(self, x, u):
        return np.array(u, dtype=float)

    def bounds(self, *, x0, t_c: float) -> ModelBounds:
        return ModelBounds(f_up=(0.0,) * self.m, g_up=(1.0,) * self.m, g_low=(1.0,) * self.m, reason="g = I")


def _omnidirectional(section: Mapping[str, Any], m: int) -> OmnidirectionalRobot:
    if m != 2:
        raise ValueError(f"system.model: the omnidirectional robot has a planar output, the task has {m} axes")
    return OmnidirectionalRobot(u3=float(section["u3"]))


def _single_integrator(section: Mapping[str, Any], m: int) -> SingleIntegrator:
    return SingleIntegrator(m=m)


def _omnidirectional_acceleration(section: Mapping[str, Any], m: int):
    from .cascade_models import OmnidirectionalAcceleration

    if m != 2:
        raise ValueError(f"system.model: the omnidirectional robot has a planar output, the task has {m} axes")
    return OmnidirectionalAcceleration(u3=float(section["u3"]))


#: ``system.model`` -> builder ``(system section, m) -> model``.
MODELS = {"omnidirectional": _omnidirectional, "single_integrator": _single_integrator,
          "omnidirectional_acceleration": _omnidirectional_acceleration}


def model_from_section(section: Mapping[str, Any], m: int) -> SystemModel:
    """The model of a validated ``system`` section (``model`` and its parameters)."""
    name = section.get("model")
    if name not in MODELS:
        raise ValueError(f"system.model: unknown model {name!r} (known: {', '.join(MODELS)})")
    return MODELS[name](section, m)


def check_bounds(model: SystemModel, bounds, *, x0, t_c: float) -> None:
    """Refuse config bounds that claim more than the model gives over the run (``ValueError``
    naming the key): ``f_up >= f``, ``g_up >= |g|``, ``0 < g_low <= lambda_min(sym g)``."""
    derived = model.bounds(x0=x0, t_c=t_c)
    if min(derived.g_low) <= 0.0:
        raise ValueError(f"system.u3: the {model.name} model loses its authority during the run "
                         f"(g_low = {min(derived.g_low):.6g} <= 0, {derived.reason}); Assumption 2 does not hold")
    tol = 1e-12
    for name, ours, theirs, worse in (
        ("f_up", bounds.f_up, derived.f_up, lambda a, b: a < b - tol),
        ("g_up", bounds.g_up, derived.g_up, lambda a, b: a < b - tol),
        ("g_low", bounds.g_low, derived.g_low, lambda a, b: a > b + tol),
    ):
        for i, (a, b) in enumerate(zip(ours, theirs)):
            if worse(a, b):
                rel = "at most" if name == "g_low" else "at least"
                raise ValueError(f"system.{name}[{i}]: {a:g} claims more than the {model.name} model gives; it must be "
                                 f"{rel} {b:.6g} ({derived.reason})")
