"""Fixed-step closed-loop simulation of a tube-tracking PPC (NumPy only).

The plant is integrated with classical RK4 at step ``dt``; the controller samples the
output every ``control_period`` and holds its command in between (zero-order hold), as a
digital controller would. Each controller sample is logged: ``t, x, y, u, e, c, w``.

The run stops at ``t_c`` or at the first tube exit (``|e_i| >= 1`` at any integration
step), which is recorded as an event ``{"t", "axis", "kind": "tube_exit", "e"}``; the
log never contains NaN or Inf.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from .control import PPController, TubeExit
from .dynamics import Disturbance, OmnidirectionalRobot, disturbance_from_config

__all__ = ["SimulationOptions", "SimulationLog", "simulate", "simulation_options_from_config", "controller_from_config"]


@dataclass(frozen=True)
class SimulationOptions:
    """``dt``: RK4 step; ``control_period``: ZOH period (an integer multiple of ``dt``)."""

    dt: float = 0.001
    control_period: float = 0.001
    initial_state: tuple[float, ...] = (0.0, 0.0, 0.0)
    disturbance: Disturbance = field(default_factory=Disturbance)

    def __post_init__(self):
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise ValueError(f"simulation.dt: must be > 0, got {self.dt}")
        if not (math.isfinite(self.control_period) and self.control_period > 0):
            raise ValueError(f"simulation.control_period: must be > 0, got {self.control_period}")
        ratio = self.control_period / self.dt
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio) or round(ratio) < 1:
            raise ValueError(
                f"simulation.control_period: {self.control_period} must be an integer multiple of simulation.dt = {self.dt}"
            )
        x0 = np.asarray(self.initial_state, dtype=float)
        if x0.ndim != 1 or not np.all(np.isfinite(x0)):
            raise ValueError(f"simulation.initial_state: expected finite numbers, got {self.initial_state!r}")
        object.__setattr__(self, "initial_state", tuple(float(v) for v in x0))

    @property
    def substeps(self) -> int:
        return int(round(self.control_period / self.dt))


@dataclass
class SimulationLog:
    """What a run produced, one row per controller sample."""

    t: np.ndarray  # (N,)
    x: np.ndarray  # (N, n)
    y: np.ndarray  # (N, m)
    u: np.ndarray  # (N, m)
    e: np.ndarray  # (N, m)
    c: np.ndarray  # (N, m)  tube centre
    w: np.ndarray  # (N, m)  tube half-width
    events: list[dict] = field(default_factory=list)
    saturated: bool = False

    @property
    def status(self) -> str:
        return "tube_exit" if any(ev["kind"] == "tube_exit" for ev in self.events) else "completed"

    @property
    def lower(self) -> np.ndarray:
        return self.c - self.w

    @property
    def upper(self) -> np.ndarray:
        return self.c + self.w


def simulate(tube, controller: PPController, options: SimulationOptions, *, system=None) -> SimulationLog:
    """Track ``tube`` with ``controller`` from ``options.initial_state`` over ``[0, t_c]``."""
    system = system or OmnidirectionalRobot()
    x = np.array(options.initial_state, dtype=float)
    if x.size != system.n_state:
        raise ValueError(f"simulation.initial_state: needs {system.n_state} values for this system, got {x.size}")
    dist = options.disturbance
    table = dist.random_table(tube.t_c) if dist.model == "random" else None
    n_ctrl = int(math.floor(tube.t_c / options.control_period + 1e-9))
    h = options.dt
    sub = options.substeps
    # Tube on the integration grid (incl. half steps for RK4's stages), computed once.
    n_steps = n_ctrl * sub
    grid = np.arange(2 * n_steps + 1) * (h / 2.0)
    # The loops run on Python floats: for a 3-state robot, NumPy's per-call overhead
    # would dominate the arithmetic several times over.
    centers, widths = tube.center(grid).T.tolist(), tube.width(grid).T.tolist()
    m, n = system.n_output, system.n_state
    outward = dist.model == "outward"
    if outward:
        bound = list(dist.bound)
    else:
        d_grid = dist.on_grid(grid, table=table).tolist()
    pad = [0.0] * (n - m)
    f = system.state_derivative

    def d_at(i, x):
        if not outward:
            return d_grid[i] + pad
        c = centers[i]
        return [b if x[j] >= c[j] else -b for j, b in enumerate(bound)] + pad

    rows_t, rows_x, rows_u, rows_e, rows_c, rows_w = [], [], [], [], [], []
    events: list[dict] = []
    x = [float(v) for v in x]
    half = h / 2.0
    for k in range(n_ctrl + 1):
        i0 = 2 * k * sub
        t_k = k * options.control_period
        try:
            u, e = controller.control_values(x[:m], centers[i0], widths[i0])
        except TubeExit as exit_:
            events.append({"t": t_k, "axis": exit_.axis, "kind": "tube_exit", "e": exit_.e})
            break
        rows_t.append(t_k)
        rows_x.append(list(x))
        rows_u.append(u)
        rows_e.append(e)
        rows_c.append(centers[i0])
        rows_w.append(widths[i0])
        if k == n_ctrl:
            break
        exit_event = None
        for s in range(sub):
            i = i0 + 2 * s
            t = i * half
            k1 = f(t, x, u, d_at(i, x))
            x2 = [a + half * b for a, b in zip(x, k1)]
            k2 = f(t + half, x2, u, d_at(i + 1, x2))
            x3 = [a + half * b for a, b in zip(x, k2)]
            k3 = f(t + half, x3, u, d_at(i + 1, x3))
            x4 = [a + h * b for a, b in zip(x, k3)]
            k4 = f(t + h, x4, u, d_at(i + 2, x4))
            x = [a + (h / 6.0) * (b1 + 2.0 * b2 + 2.0 * b3 + b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)]
            c, w = centers[i + 2], widths[i + 2]
            for axis in range(m):
                e_axis = (x[axis] - c[axis]) / w[axis] if w[axis] > 0 else math.inf  # no interior: outside
                if not abs(e_axis) < 1.0:  # also catches NaN
                    e_axis = e_axis if math.isfinite(e_axis) else math.copysign(1e6, e_axis if not math.isnan(e_axis) else 1.0)
                    exit_event = {"t": (i + 2) * half, "axis": axis, "kind": "tube_exit", "e": max(-1e6, min(1e6, e_axis))}
                    break
            if exit_event:
                break
        if exit_event:
            events.append(exit_event)
            break

    return SimulationLog(
        t=np.array(rows_t),
        x=np.array(rows_x).reshape(-1, system.n_state),
        y=np.array(rows_x).reshape(-1, system.n_state)[:, :m],
        u=np.array(rows_u).reshape(-1, m),
        e=np.array(rows_e).reshape(-1, m),
        c=np.array(rows_c).reshape(-1, m),
        w=np.array(rows_w).reshape(-1, m),
        events=events,
        saturated=controller.saturated,
    )


def controller_from_config(config: Mapping[str, Any], m: int, *, saturated: bool = False) -> PPController:
    from .task import as_axis_vector

    c = config.get("controller") or {}
    if "K" not in c:
        raise ValueError("controller.K: required field is missing")
    if "u_max" not in c:
        raise ValueError("controller.u_max: required field is missing")
    return PPController(
        tuple(as_axis_vector(c["K"], "controller.K", m)),
        tuple(as_axis_vector(c["u_max"], "controller.u_max", m)),
        saturated=saturated,
    )


def simulation_options_from_config(config: Mapping[str, Any], m: int) -> SimulationOptions:
    s = config.get("simulation") or {}
    try:
        dt = float(s.get("dt", 0.001))
        period = float(s.get("control_period", dt))
    except (TypeError, ValueError):
        raise ValueError("simulation.dt / simulation.control_period: must be numbers") from None
    x0 = s.get("initial_state")
    if x0 is None:
        raise ValueError("simulation.initial_state: required field is missing")
    return SimulationOptions(
        dt=dt,
        control_period=period,
        initial_state=tuple(x0),
        disturbance=disturbance_from_config(s.get("disturbance"), m),
    )
