"""The one closed-loop simulator: a tube-tracking PPC on a system model, batched over runs (NumPy).

Scheme (docs/design.md section 5): the plant ``xdot = f(x) + g(x) u + d`` of a
[`SystemModel`][stt.tracking.systems.SystemModel] is integrated with classical RK4 at step ``dt``; the
PPC ([`PPController`][stt.tracking.control.PPController], eq. ``control_scheme``) samples the output every
``control_period`` and holds its command in between (zero-order hold), as a digital
controller would. A run stops at ``t_c`` or at its first tube exit, ``|e_i| >= 1`` at a
controller sample or after any RK4 step, which is recorded as an event
``{"t", "axis", "kind": "tube_exit", "e"}`` (``|e|`` clipped to ``E_CLIP``);
nothing is ever NaN.

An N-th order cascade ([`BacksteppingController`][stt.tracking.backstepping.BacksteppingController], on a model with
``order`` and ``stages``, [`stt.tracking.systems`][stt.tracking.systems]) is evaluated on the model's stage
states at each sample; a run whose stage-``i >= 2`` error leaves its funnel stops there
with an event of kind ``funnel_exit`` (with its ``stage``), as the law is not defined
beyond it.

[`simulate_batch`][stt.tracking.simulator.simulate_batch] runs many disturbances on one tube at once, vectorized over runs
(the robustness study runs ~600 per tube); [`simulate`][stt.tracking.simulator.simulate] is one run of it, returned as
a [`SimulationLog`][stt.tracking.records.SimulationLog] (what the MCAP log stores). The replay of the
published tube and every workflow simulation go through [`simulate`][stt.tracking.simulator.simulate].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from .control import PPController
from .disturbance import Disturbance
from .records import E_CLIP, ControlRun, EventKind, SimulationLog
from .systems import OmnidirectionalRobot

__all__ = ["check_period", "dividing_period", "SimulationOptions", "BatchResult", "simulate_batch", "simulate",
           "check_size", "MAX_STEPS", "StopRun", "simulate_feedback"]

#: Most RK4 steps (``t_c / dt``) per run, and most recorded controller samples over a
#: batch, the simulator accepts: its integration grid takes about 340 bytes per step for
#: two outputs (measured with tracemalloc), so a run stays near 0.7 GB.
MAX_STEPS = 2_000_000
_BYTES_PER_STEP = 340


@dataclass(frozen=True, kw_only=True)
class SimulationOptions:
    """``dt``: RK4 step; ``control_period``: ZOH period (an integer multiple of ``dt``);
    ``initial_state``: ``x(0)``; ``disturbance``: ``d(t)`` (config section ``simulation``)."""

    dt: float
    control_period: float
    initial_state: tuple[float, ...]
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

    @classmethod
    def from_section(cls, section: Mapping[str, Any], m: int) -> "SimulationOptions":
        """From a validated ``simulation`` section (defaults: the schema's)."""
        for key in ("dt", "control_period", "initial_state"):
            if key not in section:
                raise ValueError(f"simulation.{key}: required field is missing")
        return cls(dt=float(section["dt"]), control_period=float(section["control_period"]),
                   initial_state=tuple(section["initial_state"]),
                   disturbance=Disturbance.from_section(section.get("disturbance"), m))


@dataclass
class BatchResult:
    """What [`simulate_batch`][stt.tracking.simulator.simulate_batch] measured, one entry per run (arrays of length ``R``).

    ``exit_t``/``exit_axis``/``exit_e`` are NaN/-1/NaN for runs that completed;
    ``max_abs_e_samples`` and ``max_abs_u`` are NaN for a run that left the tube before
    its first sample; ``logs`` holds one [`SimulationLog`][stt.tracking.simulator.SimulationLog] per run when recorded.
    """

    completed: np.ndarray  # (R,) bool
    exit_t: np.ndarray  # (R,)
    exit_axis: np.ndarray  # (R,) int, -1 if none
    exit_e: np.ndarray  # (R,)
    max_abs_e_samples: np.ndarray  # (R, m) at the controller samples (the log's e)
    max_abs_e_steps: np.ndarray  # (R,) over every RK4 step and axis, incl. the exit step
    max_abs_u: np.ndarray  # (R, m) at the controller samples (the log's u)
    n_samples: np.ndarray  # (R,) logged controller samples
    final_x: np.ndarray  # (R, n) state at the end (t_c, or the exit)
    logs: list[SimulationLog] | None = None
    exit_stage: np.ndarray | None = None  # (R,) int: 0 completed, 1 tube exit, i >= 2 funnel exit of stage i


def check_size(t_c: float, options: SimulationOptions, *, runs: int = 1, record: bool = True) -> None:
    """Refuse, before anything is allocated, a simulation whose grid or records cannot fit:
    ``t_c / dt`` above ``MAX_STEPS``, or (``record``) ``runs * t_c / control_period``
    controller samples above it."""
    steps = t_c / options.dt
    if steps > MAX_STEPS:
        raise ValueError(f"simulation.dt: {options.dt:g} s gives task.t_c / dt = {steps:.3g} RK4 steps per run, above "
                         f"the {MAX_STEPS:,} the simulator accepts (about {steps * _BYTES_PER_STEP / 2**30:.3g} GiB); "
                         "raise simulation.dt")
    samples = runs * t_c / options.control_period
    if record and samples > MAX_STEPS:
        raise ValueError(f"simulation.control_period: {runs} recorded run(s) of {t_c / options.control_period:.3g} "
                         f"samples each exceed the {MAX_STEPS:,} samples the simulator records; raise "
                         "simulation.control_period or record fewer runs")


def dividing_period(t_c: float, period: float, dt: float) -> float | None:
    """The longest control period up to ``period`` that divides ``t_c`` and is a whole number
    of RK4 steps ``dt`` (``None`` if none is within 1,000 periods of it)."""
    for n in range(math.ceil(t_c / period - 1e-9), math.ceil(t_c / period) + 1000):
        candidate = t_c / n
        steps = candidate / dt
        if abs(steps - round(steps)) <= 1e-9 * max(1.0, steps):
            return candidate
    return None


def check_period(t_c: float, options: SimulationOptions) -> None:
    """Refuse a control period that does not divide ``t_c`` (the run would stop short of
    ``t_c`` without its last sample) or exceeds it, naming ``simulation.control_period`` and
    the longest period that would do."""
    period = options.control_period
    if period > t_c * (1 + 1e-12):
        raise ValueError(f"simulation.control_period: {period} s exceeds task.t_c = {t_c} s (the run would have one sample)")
    ratio = t_c / period
    if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
        better = dividing_period(t_c, period, options.dt)
        hint = f"; e.g. simulation.control_period: {better:.6g}" if better is not None else ""
        raise ValueError(f"simulation.control_period: {period} s does not divide task.t_c = {t_c} s "
                         f"({ratio:.6g} periods); the run would stop short of t_c without its last sample{hint}")


def _disturbance_tables(disturbances: Sequence[Disturbance], grid: np.ndarray, m: int):
    """Per run: a padded table of values and, per distinct index pattern, the table row
    used at each grid time (the same lookup as ``Disturbance.on_grid``)."""
    tables, row_keys, patterns = [], [], {}
    for dist in disturbances:
        if dist.m != m:
            raise ValueError(f"disturbance has m = {dist.m}, the system has {m} outputs")
        if dist.model == "random":
            table = dist.random_table(float(grid[-1]))
            key = ("random", dist.hold_s, len(table))
            if key not in patterns:
                patterns[key] = np.minimum((grid / dist.hold_s).astype(int), len(table) - 1)
        elif dist.model in ("none", "constant", "outward"):
            table = dist.on_grid(np.zeros(1)) if dist.model != "outward" else np.zeros((1, m))
            key = ("const",)
            if key not in patterns:
                patterns[key] = np.zeros(grid.size, dtype=int)
        else:  # sinusoid: its value at every grid time
            table = dist.on_grid(grid)
            key = ("grid",)
            if key not in patterns:
                patterns[key] = np.arange(grid.size)
        tables.append(table)
        row_keys.append(key)
    keys = list(patterns)
    T = np.zeros((len(tables), max(len(t) for t in tables), m))
    for r, t in enumerate(tables):
        T[r, : len(t)] = t
    idx = np.stack([patterns[k] for k in keys])  # (P, n_grid)
    run_pattern = np.array([keys.index(k) for k in row_keys], dtype=int)
    return T, idx, run_pattern


def _clip_e(e):
    e = np.where(np.isnan(e), E_CLIP, e)
    return np.clip(e, -E_CLIP, E_CLIP)


def _check_cascade(controller, system) -> bool:
    """Whether ``controller`` is an N-th order cascade ([`stt.tracking.backstepping`][stt.tracking.backstepping]), which reads
    the model's stage states; its order must be the model's (a first-order model has none)."""
    order = getattr(system, "order", 1)
    cascade = hasattr(controller, "evaluate")
    if (getattr(controller, "order", 1) if cascade else 1) != order:
        raise ValueError(f"controller: the {system.name} model has order N = {order}, the controller "
                         f"{'has ' + str(controller.order) + ' stages' if cascade else 'is first order'}")
    return cascade


@dataclass
class _Outcome:
    """Per-run results of [`simulate_batch`][stt.tracking.simulator.simulate_batch], filled as runs leave and at the end."""

    exit_t: np.ndarray
    exit_axis: np.ndarray
    exit_e: np.ndarray
    exit_stage: np.ndarray
    max_e: np.ndarray
    max_e_step: np.ndarray
    max_u: np.ndarray
    n_samples: np.ndarray
    final_x: np.ndarray
    events: list[list[dict]]

    @classmethod
    def empty(cls, runs: int, m: int, x0: np.ndarray) -> "_Outcome":
        return cls(np.full(runs, np.nan), np.full(runs, -1, dtype=int), np.full(runs, np.nan),
                   np.zeros(runs, dtype=int), np.full((runs, m), np.nan), np.zeros(runs),
                   np.full((runs, m), np.nan), np.zeros(runs, dtype=int), np.tile(x0, (runs, 1)),
                   [[] for _ in range(runs)])


class _WorkingSet:
    """The runs still inside the tube: their ids, disturbance tables and running statistics
    (the largest ``|e|`` at any step, ``|e|`` and ``|u|`` at the samples, the sample count),
    written back to the `_Outcome` when a run leaves and at the end."""

    def __init__(self, runs: int, m: int, tables, pattern, outward, bound):
        self.ids = np.arange(runs)
        self.tables, self.pattern, self.outward, self.bound = tables, pattern, outward, bound
        self.step, self.e, self.u = np.zeros(runs), np.full((runs, m), -np.inf), np.full((runs, m), -np.inf)
        self.n = np.zeros(runs, dtype=int)
        self._outward_rows()

    def _outward_rows(self) -> None:
        self.out_rows, self.b_out = np.flatnonzero(self.outward), self.bound[self.outward]

    def keep(self, mask: np.ndarray) -> None:
        for name in ("ids", "tables", "pattern", "outward", "bound", "step", "e", "u", "n"):
            setattr(self, name, getattr(self, name)[mask])
        self._outward_rows()

    def write_back(self, outcome: _Outcome, rows: np.ndarray, mask: np.ndarray) -> None:
        outcome.max_e_step[rows] = self.step[mask]
        outcome.n_samples[rows] = self.n[mask]
        seen = self.n[mask] > 0
        outcome.max_e[rows[seen]] = self.e[mask][seen]
        outcome.max_u[rows[seen]] = self.u[mask][seen]


class _BatchLoop:
    """The closed loop of [`simulate_batch`][stt.tracking.simulator.simulate_batch]: the tube on the RK4 grid, the working set
    and the outcome as named state, one control sample (`sample`) and one control
    period (`period`) at a time."""

    def __init__(self, tube, controller, options: SimulationOptions, disturbances: Sequence[Disturbance], system,
                 record: bool):
        self.system, self.controller, self.options, self.record = system, controller, options, record
        m, n = system.n_output, system.n_state
        self.cascade = _check_cascade(controller, system)
        runs = len(disturbances)
        if runs == 0:
            raise ValueError("simulate_batch: no disturbances given")
        x0 = np.array(options.initial_state, dtype=float)
        if x0.size != n:
            raise ValueError(f"simulation.initial_state: needs {n} values for the {system.name} model, got {x0.size}")
        check_size(tube.t_c, options, runs=runs, record=record)
        self.runs, self.x0 = runs, x0
        self.n_ctrl = int(math.floor(tube.t_c / options.control_period + 1e-9))
        self.h, self.sub = options.dt, options.substeps
        self.half = self.h / 2.0
        # The tube on the integration grid, half steps included (RK4's stages), computed once.
        grid = np.arange(2 * self.n_ctrl * self.sub + 1) * self.half
        self.centers, self.widths = tube.center(grid).T.copy(), tube.width(grid).T.copy()  # (G, m)
        tables, self.idx, pattern = _disturbance_tables(disturbances, grid, m)
        if n > m:  # the disturbance acts on the outputs only
            tables = np.concatenate([tables, np.zeros(tables.shape[:2] + (n - m,))], axis=2)
        outward = np.array([d.model == "outward" for d in disturbances])
        bound = np.array([d.bound if d.model == "outward" else (0.0,) * m for d in disturbances], dtype=float)
        self.live = _WorkingSet(runs, m, tables, pattern, outward, bound)
        self.outcome = _Outcome.empty(runs, m, x0)
        self.samples: list[tuple] = []  # (k, ids, x, u, e) per controller sample when recording
        self.steps = np.arange(self.sub)
        self.ends = 2 * (self.steps + 1)  # grid offsets of the RK4 step ends within a control period

    def retire(self, mask, t, e_rows, x_rows, *, stage=None) -> np.ndarray:
        """Record the exits of the working-set rows in ``mask`` at time ``t`` (one for all, or
        one per working-set row); ``stage`` (per working-set row) marks a cascade's funnel
        exit at that stage; return the rows kept."""
        out, live = self.outcome, self.live
        axis = np.argmax(~(np.abs(e_rows[mask]) < 1.0), axis=1)  # the first axis that left
        gone = live.ids[mask]
        out.exit_t[gone] = np.broadcast_to(t, mask.shape)[mask]
        out.exit_axis[gone] = axis
        out.exit_e[gone] = _clip_e(e_rows[mask][np.arange(axis.size), axis])
        out.final_x[gone] = x_rows[mask]
        live.write_back(out, gone, mask)
        out.exit_stage[gone] = 1 if stage is None else stage[mask]
        for r in gone:
            event = {"t": float(out.exit_t[r]), "axis": int(out.exit_axis[r]), "kind": str(EventKind.TUBE_EXIT),
                     "e": float(out.exit_e[r])}
            if out.exit_stage[r] > 1:
                event.update(kind=str(EventKind.FUNNEL_EXIT), stage=int(out.exit_stage[r]))
            out.events[r].append(event)
        keep = ~mask
        live.keep(keep)
        return keep

    def rate(self, xs, u, d, gi, held=None):
        """``xdot`` at one RK4 stage (``d``: the stage's disturbance, padded to ``n``); the
        ``outward`` rows push +-d_up away from the centre at the stage's own output. With
        ``held`` (``f + g u``, [`held_rate`][stt.tracking.systems.SystemModel.held_rate]) the rate is ``held + d``: the model's
        own sum, without evaluating ``f + g u`` at every stage again."""
        live, m = self.live, self.system.n_output
        d = d[:, :m]
        if live.out_rows.size:
            d = d.copy()
            d[live.out_rows] = np.where(self.system.output(xs[live.out_rows]) >= self.centers[gi], live.b_out,
                                        -live.b_out)
        if held is None:
            return self.system.derivative(xs, u, d)
        out = held.copy()
        out[:, :m] += d
        return out

    def held_period(self, x, held, D, i0):
        """One control period when ``f + g u`` is held ([`held_rate`][stt.tracking.systems.SystemModel.held_rate]), in closed form
        (`_held_steps`: the step loop's additions, bit for bit). Exits are found at the first
        step that leaves."""
        sub, steps, ends = self.sub, self.steps, self.ends
        X = _held_steps(x, held, D, self.h, sub)  # (A, sub, n)
        gi = i0 + ends
        E = (self.system.output(X) - self.centers[gi]) / self.widths[gi]
        step_max = np.abs(E).max(axis=2)  # (A, sub)
        bad = ~(step_max < 1.0)  # also catches NaN
        left = bad.any(axis=1)
        first = np.where(left, bad.argmax(axis=1), sub - 1)
        upto = steps[None, :] <= first[:, None]
        np.maximum(self.live.step, np.where(upto, np.fmin(step_max, E_CLIP), 0.0).max(axis=1), out=self.live.step)
        rows = np.arange(X.shape[0])
        x_end, e_end = X[rows, first], E[rows, first]
        if left.any():
            keep = self.retire(left, (i0 + ends[first]) * self.half, e_end, x_end)
            x_end = x_end[keep]
        return x_end

    def outward_period(self, x, held, D, i0):
        """``D`` with the ``outward`` rows' disturbance filled in for this control period, when
        each such row keeps one sign per axis at every RK4 stage of the period; else ``None``.

        With ``f + g u`` held, a constant sign makes every stage rate equal, so the stage
        states follow from the period's start in closed form (the additions of the step loop,
        as in `held_period`) and the sign is checked at all of them."""
        live, system, centers = self.live, self.system, self.centers
        h, half, sub, n = self.h, self.half, self.sub, self.system.n_state
        xo, ho, b_out = x[live.out_rows], held[live.out_rows], live.b_out
        sign = np.where(system.output(xo) >= centers[i0], b_out, -b_out)  # (O, m)
        pad = np.zeros_like(xo)
        pad[:, :system.n_output] = sign
        k = ho + pad
        inc = (h / 6.0) * (k + 2.0 * k + 2.0 * k + k)
        X = np.cumsum(np.concatenate([xo[:, None, :], np.broadcast_to(inc[:, None, :], (xo.shape[0], sub, n))], axis=1), axis=1)
        starts = X[:, :-1]  # (O, sub, n): the state at each step's first stage
        gi = i0 + 2 * self.steps
        same = np.ones(xo.shape[0], dtype=bool)
        for state, g in ((starts, gi), (starts + half * k[:, None, :], gi + 1), (starts + h * k[:, None, :], gi + 2)):
            stage_sign = np.where(system.output(state) >= centers[g], b_out[:, None, :], -b_out[:, None, :])
            same &= (stage_sign == sign[:, None, :]).all(axis=(1, 2))
        if not same.all():
            return None
        D = D.copy()
        D[live.out_rows] = pad[:, None, :]
        return D

    def sample(self, k: int, x):
        """The controller's sample ``k``: the runs that left the tube (or, for a cascade, a
        funnel) retire; the rest get their input. Returns ``(x, u)`` of the runs kept, or
        ``None`` when none is left."""
        i0, t = 2 * k * self.sub, k * self.options.control_period
        e = (self.system.output(x) - self.centers[i0]) / self.widths[i0]
        abs_e = np.abs(e)
        if not (abs_e < 1.0).all():
            keep = self.retire(~(abs_e < 1.0).all(axis=1), t, e, x)
            x, e, abs_e = x[keep], e[keep], abs_e[keep]
            if self.live.ids.size == 0:
                return None
        if self.cascade:  # stages 2..N: the virtual controls' funnels (stage 1, the tube, is checked above)
            out, stage_exit = self.controller.evaluate(t, self.system.stages(x), self.centers[i0], self.widths[i0])
            v = out.v
            left = stage_exit > 1
            if left.any():
                e_stage = out.e[np.arange(self.live.ids.size), np.maximum(stage_exit, 1) - 1]
                keep = self.retire(left, t, e_stage, x, stage=stage_exit)
                x, e, abs_e, v = x[keep], e[keep], abs_e[keep], v[keep]
                if self.live.ids.size == 0:
                    return None
            u = v[:, -1, :]
        else:
            u = self.controller.command(e)
        live = self.live
        np.maximum(live.e, abs_e, out=live.e)
        np.maximum(live.u, np.abs(u), out=live.u)
        live.n += 1
        if self.record:
            self.samples.append((k, live.ids.copy(), x.copy(), u, e))
        return x, u

    def period(self, k: int, x, u):
        """Control period ``k`` under the held input ``u``: in closed form where ``f + g u`` is
        held (`held_period`) over more than one RK4 step, else RK4 step by step; returns the
        state of the runs kept."""
        live, i0, half = self.live, 2 * k * self.sub, self.half
        # The disturbance over this control period for the working set: (A, 2 sub + 1, n).
        D = live.tables[np.arange(live.ids.size)[:, None], self.idx[:, i0: i0 + 2 * self.sub + 1][live.pattern]]
        held = self.system.held_rate(x, u)
        # One RK4 step per period (control_period = dt, as in the sound tube's 1 ms check) is
        # stepped: the step is cheaper than the closed form's set-up (1.0 s against 1.4 s for
        # the five worst cases on the paper task) and makes the same additions. The step loop
        # reads the held rate where there is one (an outward sign that changes within the period
        # changes d, not f + g u).
        closed = held is not None and self.sub > 1
        if closed and live.out_rows.size:
            filled = self.outward_period(x, held, D, i0)
            if filled is None:  # an outward sign changes within the period: step by step
                closed = False
            else:
                D = filled
        if closed:
            return self.held_period(x, held, D, i0)
        for s in range(self.sub):
            gi = i0 + 2 * s
            k1 = self.rate(x, u, D[:, 2 * s], gi, held)
            k2 = self.rate(x + half * k1, u, D[:, 2 * s + 1], gi + 1, held)
            k3 = self.rate(x + half * k2, u, D[:, 2 * s + 1], gi + 1, held)
            k4 = self.rate(x + self.h * k3, u, D[:, 2 * s + 2], gi + 2, held)
            x = x + (self.h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            e_s = (self.system.output(x) - self.centers[gi + 2]) / self.widths[gi + 2]
            step_max = np.abs(e_s).max(axis=1)
            np.maximum(self.live.step, np.fmin(step_max, E_CLIP), out=self.live.step)
            if not (step_max < 1.0).all():  # also catches NaN
                keep = self.retire(~(step_max < 1.0), (gi + 2) * half, e_s, x)
                x, u, D = x[keep], u[keep], D[keep]
                held = None if held is None else held[keep]
                if self.live.ids.size == 0:
                    break
        return x

    def run(self) -> BatchResult:
        x = np.tile(self.x0, (self.runs, 1))
        # A tube of zero width has no interior: e = +-inf or NaN there, which counts as an exit.
        with np.errstate(divide="ignore", invalid="ignore"):
            for k in range(self.n_ctrl + 1):
                sampled = self.sample(k, x)
                if sampled is None:  # every run has left
                    x = x[:0]
                    break
                x, u = sampled
                if k == self.n_ctrl:
                    break
                x = self.period(k, x, u)
                if self.live.ids.size == 0:
                    break
        return self.result(x)

    def result(self, x) -> BatchResult:
        out, live = self.outcome, self.live
        live.write_back(out, live.ids, np.ones(live.ids.size, dtype=bool))
        completed = np.zeros(self.runs, dtype=bool)
        completed[live.ids] = True
        out.final_x[live.ids] = x
        logs = (_logs(self.samples, out.events, self.runs, self.system, self.centers, self.widths, self.sub,
                      self.options, self.controller) if self.record else None)
        return BatchResult(completed, out.exit_t, out.exit_axis, out.exit_e, out.max_e, out.max_e_step, out.max_u,
                           out.n_samples, out.final_x, logs, exit_stage=out.exit_stage)


def simulate_batch(tube, controller: PPController, options: SimulationOptions, disturbances: Sequence[Disturbance], *,
                   system=None, record: bool = False) -> BatchResult:
    """Run the closed loop for every disturbance at once (``options.disturbance`` is
    ignored; run ``r`` uses ``disturbances[r]``), vectorized over runs. ``record`` keeps
    every controller sample of every run (`BatchResult.logs`)."""
    return _BatchLoop(tube, controller, options, disturbances, system or OmnidirectionalRobot(), record).run()


def _logs(samples, events, R, system, centers, widths, sub, options, controller) -> list[SimulationLog]:
    m, n = system.n_output, system.n_state
    rows: list[dict[str, list]] = [{"t": [], "x": [], "u": [], "e": [], "k": []} for _ in range(R)]
    for k, ids, x, u, e in samples:
        for row, r in enumerate(ids):
            rows[r]["t"].append(k * options.control_period)
            rows[r]["k"].append(k)
            rows[r]["x"].append(x[row])
            rows[r]["u"].append(u[row])
            rows[r]["e"].append(e[row])
    out = []
    for r in range(R):
        grid_i = np.array([2 * k * sub for k in rows[r]["k"]], dtype=int)
        x = np.array(rows[r]["x"]).reshape(-1, n)
        out.append(SimulationLog(
            t=np.array(rows[r]["t"], dtype=float),
            x=x,
            y=np.asarray(system.output(x)).reshape(-1, m),
            u=np.array(rows[r]["u"]).reshape(-1, m),
            e=np.array(rows[r]["e"]).reshape(-1, m),
            c=centers[grid_i].reshape(-1, m),
            w=widths[grid_i].reshape(-1, m),
            events=events[r],
            saturated=controller.saturated,
        ))
    return out


def simulate(tube, controller: PPController, options: SimulationOptions, *, system=None) -> SimulationLog:
    """Track ``tube`` with ``controller`` from ``options.initial_state`` over ``[0, t_c]``:
    one recorded run of [`simulate_batch`][stt.tracking.simulator.simulate_batch] with ``options.disturbance``."""
    return simulate_batch(tube, controller, options, [options.disturbance], system=system, record=True).logs[0]


class StopRun(Exception):
    """Raised by a feedback law that has no input to give (an infeasible QP, an output outside
    its tube): the run stops there with ``status``."""

    def __init__(self, status: str):
        super().__init__(status)
        self.status = status


def simulate_feedback(law, options: SimulationOptions, t_c: float, *, system=None, disturbance: Disturbance | None = None,
                      monitor=None, u_max=None) -> ControlRun:
    """Run the state-feedback ``law`` (``law.command(t, x) -> u``, called every
    ``control_period`` and held in between, as [`simulate_batch`][stt.tracking.simulator.simulate_batch] holds the PPC's) on
    ``system`` with the same RK4 scheme, from ``options.initial_state`` over ``[0, t_c]``.

    ``disturbance`` (default ``options.disturbance``) may be any model but ``outward``, which
    is defined by a tube. ``monitor(t, Y)`` sees the outputs at every RK4 step of a period
    (and ``y(0)``) and returns ``(index, status)`` of the first step that ends the run, or
    ``None``; a law that raises [`StopRun`][stt.tracking.simulator.StopRun] ends it at the sample. ``u_max`` clips the
    law's input to ``|u_i| <= u_max,i`` (the saturated run). The per-step wall-clock time of
    ``law.command`` is ``online_s``.
    """
    import time

    system = system or OmnidirectionalRobot()
    m, n = system.n_output, system.n_state
    dist = options.disturbance if disturbance is None else disturbance
    if dist.model == "outward":
        raise ValueError("simulation.disturbance.model: outward is defined by a tube; a feedback run takes none, "
                         "constant, sinusoid or random")
    x = np.array(options.initial_state, dtype=float)
    if x.size != n:
        raise ValueError(f"simulation.initial_state: needs {n} values for the {system.name} model, got {x.size}")
    check_size(t_c, options)
    n_ctrl = int(math.floor(t_c / options.control_period + 1e-9))
    sub, h = options.substeps, options.dt
    grid = np.arange(2 * n_ctrl * sub + 1) * (h / 2.0)
    T, idx, _ = _disturbance_tables([dist], grid, m)
    D_all = np.zeros((grid.size, n))
    D_all[:, :m] = T[0][idx[0]]
    ts, xs, us, online = [], [], [], []
    stop = _first_stop(monitor, np.zeros(1), system.output(x[None, :]))
    status, stop_t = (stop[1], 0.0) if stop is not None else ("completed", None)
    for k in range(n_ctrl if stop is None else 0):
        t = k * options.control_period
        t0 = time.perf_counter()
        try:
            u = np.asarray(law.command(t, x.copy()), dtype=float).reshape(m)
        except StopRun as exc:
            status, stop_t = exc.status, t
            break
        online.append(time.perf_counter() - t0)
        if u_max is not None:
            u = np.clip(u, -np.asarray(u_max, dtype=float), np.asarray(u_max, dtype=float))
        ts.append(t)
        xs.append(x.copy())
        us.append(u)
        X = _feedback_period(system, x, u, D_all[2 * k * sub: 2 * (k + 1) * sub + 1], h, sub)
        t_steps = t + h * np.arange(1, sub + 1)
        stop = _first_stop(monitor, t_steps, system.output(X))
        if stop is not None:
            status, stop_t = stop[1], float(t_steps[stop[0]])
            x = X[stop[0]]
            break
        x = X[-1]
    return ControlRun(t=np.array(ts), x=np.array(xs).reshape(-1, n), u=np.array(us).reshape(-1, m),
                      online_s=np.array(online), status=status, stop_t=stop_t, y_end=system.output(x[None, :])[0],
                      counts=dict(getattr(law, "counts", {}) or {}))


def _first_stop(monitor, t, Y):
    return None if monitor is None else monitor(t, np.asarray(Y).reshape(len(t), -1))


def _feedback_period(system, x, u, D, h: float, sub: int) -> np.ndarray:
    """The states after each of the ``sub`` RK4 steps of one control period with ``u`` held
    (``D``: the disturbance at the period's ``2 sub + 1`` half steps, padded to ``n``). With
    ``f + g u`` held (``SystemModel.held_rate``) the increments are summed at once, as
    [`simulate_batch`][stt.tracking.simulator.simulate_batch] does (the step loop's additions); otherwise step by step."""
    held = system.held_rate(x[None, :], u[None, :])
    if held is not None:
        return _held_steps(x[None, :], held, D[None], h, sub)[0]
    out = np.empty((sub, x.size))
    xr, ur = x[None, :], u[None, :]
    m = system.n_output
    for s in range(sub):
        j = 2 * s
        k1 = system.derivative(xr, ur, D[j: j + 1, :m])
        k2 = system.derivative(xr + 0.5 * h * k1, ur, D[j + 1: j + 2, :m])
        k3 = system.derivative(xr + 0.5 * h * k2, ur, D[j + 1: j + 2, :m])
        k4 = system.derivative(xr + h * k3, ur, D[j + 2: j + 3, :m])
        xr = xr + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        out[s] = xr[0]
    return out


def _held_steps(x: np.ndarray, held: np.ndarray, D: np.ndarray, h: float, sub: int) -> np.ndarray:
    """``(A, sub, n)``: the states after each RK4 step of a control period in which ``f + g u``
    is held (``held``, ``(A, n)``; ``D`` the disturbance at the period's ``2 sub + 1`` half
    steps, ``(A, 2 sub + 1, n)``). The stages no longer depend on the state (``k3 = k2``), so
    every increment is computed at once and summed in order by ``np.cumsum`` from ``x``: the
    same additions, bit for bit, as the step-by-step loop."""
    k1, k2, k4 = (held[:, None, :] + D[:, o: o + 2 * sub: 2] for o in (0, 1, 2))
    inc = (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k2 + k4)
    return np.cumsum(np.concatenate([x[:, None, :], inc], axis=1), axis=1)[:, 1:]
