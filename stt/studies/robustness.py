"""Robustness of the proposed tube under bounded disturbances, saturated PPC (NumPy + pandas).

This is where the feasibility condition of the paper is *tested* rather than assumed.
The paper (eq. ``stt_derived_actuator_constr``, imposed as eq.
``stt_opt_actuator_constraints``) claims that a tube with

    cdot_max - wdot_min <= alpha u_max - beta,   alpha = g_up + g_low,
                                                  beta  = f_up + g_up p2 + d_up

is tracked by the saturated law of eq. ``control_scheme``
(``u = -u_max (2/pi) arctan(K eps)``) for every disturbance ``|d| <= d_up``. We
simulate exactly that: the proposed tube, synthesized with ``alpha_mode`` ``paper``
(``g_up + g_low``) and ``conservative`` (``g_low``), tracked by the saturated
controller under

* ``random``: seeded, bounded, piecewise-constant disturbances ([`stt.tracking.disturbance`][stt.tracking.disturbance],
  ``Disturbance("random", bound=d_up, seed=seed + i, hold_s=h)``), ``n`` runs for
  each hold time ``h`` in ``HOLD_TIMES_S``;
* ``outward``: the worst case that pushes every output away from the tube centre at
  every instant (every RK4 stage), with ``|d_i| = d_up,i``;
* ``constant``: the ``2^m`` constant corners ``(+-d_up,1, ..., +-d_up,m)`` (four for the
  paper's two outputs, eight for a 3-D task).

Hold times ([`hold_times`][stt.studies.robustness.hold_times]: the config's ``control_period``, then
``HOLD_TIMES_S`` = 0.1 and 1.0 s): the controller's ZOH period (a new value at
every control sample, the fastest change the digital loop can see), the model's
default 0.1 s, and 1 s, slower than the closed loop (near ``e = 0`` the saturated PPC
acts like a gain of ``(4/pi) K u_max / w``, about 4.8 1/s for K = 1.5, u_max = 1,
w = 0.4, i.e. ~0.2 s), so the disturbance acts as a slowly switching bias, the harder
case for a PPC; fast disturbances average out.

Per run (``monte_carlo``): status, the exit time, output and ``e`` if the output left
the tube (an event, never a NaN), ``max |e_i|`` at the controller samples (what the
MCAP log holds), ``max |e|`` over every RK4 step (the resolution at which exits are
detected), and ``max |u_i| / u_max,i``.

The actuator margin of each tube is evaluated with the tube's *true*
``max_t |cdot_i(t)|`` and ``min_t wdot_i(t)`` (the synthesis variables ``cdot_max``,
``wdot_min`` are only bounds and can be slack): attained values on a 1 ms grid, and a
rigorous hull bound from [`stt.core.bernstein`][stt.core.bernstein] on 256 subintervals, which gives
``margin_lower_bound``.

Simulation: [`stt.tracking.simulator.simulate_batch`][stt.tracking.simulator.simulate_batch], the one simulator, vectorized over the
runs of a Monte Carlo (RK4 at ``dt``, zero-order hold at ``control_period``, exit check
after every RK4 step, outward disturbance evaluated at each stage), on the scenario's
system model.

Variants (``VARIANTS``, [`study_variants`][stt.studies.robustness.study_variants] for ``m`` outputs): besides the config's
task, the same study on a *fast* task (``t_c = 4 s``) and on a *weak actuator*
(``u_max = 0.6`` on every axis), chosen before any
result was seen: there the paper's ``alpha = 2`` admits centre speeds up to
``2 u_max - d_up`` that a controller saturated at ``u_max`` cannot follow. In both the
conservative mode declares the task infeasible, so neither tests that mode; a sweep of
``t_c`` (7.5 down to 4 s in 0.5 s steps) showed 5.5 s to be the shortest ``t_c`` at which
the conservative synthesis is feasible, and ``tight t_c=5.5`` was added (after the
sweep, by that rule) so that the conservative condition is tested where it is active.
A synthesis the mode declares infeasible is a result (``synthesis`` column), not an
error.

Why an active condition (margin 0) is not enough for the saturated law, even with
``alpha = g_low``: ``u = -u_max (2/pi) arctan(K eps)`` reaches ``u_max`` only as
``|e| -> 1``, and its deficit ``u_max - |u| ~ (2 u_max / pi) / (K ln(2 / (1 - |e|)))``
shrinks only logarithmically, so where the demand ``|cdot| - wdot + d_up`` equals
``u_max`` the error reaches the boundary in finite time. The minimum-effort objective
drives the synthesized tube onto the constraint, i.e. to margin 0.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import partial
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd

from .. import methods
from ..config.overrides import apply
from ..config.scenario import Scenario
from ..core import bernstein
from ..core.actuator import ActuatorCondition
from ..core.errors import SynthesisError
from ..io.progress import progress
from ..tracking.control import PPController
from ..tracking.disturbance import Disturbance
from ..tracking.simulator import SimulationOptions, dividing_period, simulate_batch

__all__ = [
    "HOLD_TIMES_S",
    "hold_times",
    "VARIANTS",
    "study_variants",
    "monte_carlo",
    "tube_margins",
    "summarize",
    "run_study",
]

HOLD_TIMES_S: tuple[float, ...] = (0.1, 1.0)

_WEAK_U_MAX = 0.6


def study_variants(m: int) -> dict[str, dict[str, Any]]:
    """The study's variants for a task with ``m`` outputs: name -> {dotted config key: value};
    "default" is the config as given, the weak actuator has ``u_max = 0.6`` on every axis."""
    return {
        "default": {},
        "fast t_c=4": {"task.t_c": 4.0},
        f"weak u_max={_WEAK_U_MAX:g}": {"controller.u_max": [_WEAK_U_MAX] * m},
        "tight t_c=5.5": {"task.t_c": 5.5},
    }


#: The variants of the paper's two-output task.
VARIANTS: dict[str, dict[str, Any]] = study_variants(2)

# --------------------------------------------------------------------------- Monte Carlo


def _as_holds(hold_s) -> tuple[float, ...]:
    holds = (hold_s,) if isinstance(hold_s, (int, float)) else tuple(hold_s)
    if not holds or any(not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0) for v in holds):
        raise ValueError(f"robustness.hold_s: need positive hold times in seconds, got {hold_s!r}")
    return tuple(float(v) for v in holds)


def hold_times(options: SimulationOptions, hold_s=None) -> tuple[float, ...]:
    """``hold_s`` if given, else the control period and ``HOLD_TIMES_S``, sorted, without repeats."""
    if hold_s is not None:
        return _as_holds(hold_s)
    return tuple(sorted({round(options.control_period, 12), *HOLD_TIMES_S}))


def _disturbance_set(d_up, *, n: int, seed: int, holds, m: int, outward: bool, corners: bool):
    """The runs of one Monte Carlo: ``(dist, kind, hold_s, seed, corner)`` per run."""
    bound = tuple(float(v) for v in d_up)
    runs = []
    for hold in holds:
        for i in range(n):
            runs.append((Disturbance("random", bound=bound, seed=seed + i, hold_s=hold, m=m), "random", hold, seed + i, ""))
    if outward:
        runs.append((Disturbance("outward", bound=bound, m=m), "outward", None, None, ""))
    if corners:
        for signs in itertools.product((1, -1), repeat=m):  # 2^m: (+,+), (+,-), (-,+), (-,-) for m = 2
            value = tuple(s * b for s, b in zip(signs, bound))
            label = "".join("+" if s > 0 else "-" for s in signs)
            runs.append((Disturbance("constant", value_=value, m=m), "constant", None, None, label))
    return runs


def monte_carlo(tube, controller: PPController, options: SimulationOptions, *, d_up, n: int, seed: int,
                hold_s=None, outward: bool = True, corners: bool = True, system=None) -> pd.DataFrame:
    """``n`` seeded random disturbances per hold time (``seed + i``, ``|d_i| <= d_up,i``),
    the ``outward`` worst case and the ``2^m`` constant corners, tracked by ``controller``.
    ``hold_s``: one hold time or several (default [`hold_times`][stt.studies.robustness.hold_times]).

    Runs [`stt.tracking.simulator.simulate_batch`][stt.tracking.simulator.simulate_batch] on ``system`` (default: the omnidirectional robot).
    One row per run: ``kind``, ``hold_s``, ``seed``, ``corner``, ``status``
    (``completed`` | ``tube_exit`` | ``funnel_exit``, the last for an N-th order cascade
    whose stage-``i >= 2`` error left its funnel), ``exit_t``, ``exit_output``, ``exit_e`` (missing
    when completed), ``max_abs_e`` (every RK4 step, every axis), ``max_abs_e_y<i>`` and
    ``u_ratio_u<i>`` = ``max |u_i| / u_max,i`` at the controller samples.
    """
    m = len(controller.u_max)
    if not (isinstance(n, int) and n >= 0):
        raise ValueError(f"robustness.n_monte_carlo: must be an integer >= 0, got {n!r}")
    d_up = np.asarray(d_up, dtype=float).reshape(-1)
    if d_up.size != m or np.any(d_up < 0) or not np.all(np.isfinite(d_up)):
        raise ValueError(f"system.d_up: need {m} finite values >= 0, got {d_up.tolist()}")
    runs = _disturbance_set(d_up, n=n, seed=int(seed), holds=hold_times(options, hold_s), m=m, outward=outward, corners=corners)
    res = simulate_batch(tube, controller, options, [r[0] for r in runs], system=system)
    u_max = np.array(controller.u_max)
    data: dict[str, Any] = {
        "kind": [r[1] for r in runs],
        "hold_s": pd.array([r[2] for r in runs], dtype="Float64"),
        "seed": pd.array([r[3] for r in runs], dtype="Int64"),
        "corner": [r[4] for r in runs],
        "status": np.where(res.completed, "completed", np.where(res.exit_stage > 1, "funnel_exit", "tube_exit")),
        "exit_t": pd.array([None if c else v for c, v in zip(res.completed, res.exit_t)], dtype="Float64"),
        "exit_output": [None if c else (f"y{a + 1}" if st <= 1 else f"stage {st} axis {a + 1}")
                        for c, a, st in zip(res.completed, res.exit_axis, res.exit_stage)],
        "exit_e": pd.array([None if c else v for c, v in zip(res.completed, res.exit_e)], dtype="Float64"),
        "max_abs_e": res.max_abs_e_steps,
    }
    for i in range(m):
        data[f"max_abs_e_y{i + 1}"] = pd.array([None if not np.isfinite(v) else v for v in res.max_abs_e_samples[:, i]], dtype="Float64")
    for i in range(m):
        ratio = res.max_abs_u[:, i] / u_max[i]
        data[f"u_ratio_u{i + 1}"] = pd.array([None if not np.isfinite(v) else v for v in ratio], dtype="Float64")
    return pd.DataFrame(data)


# --------------------------------------------------------------------------- tube margins


def _abs_max_bounds(points: np.ndarray, t_c: float, pieces: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """Per row: attained ``max_t |p(t)|`` on a 1 ms grid, and a hull upper bound."""
    tau = np.linspace(0.0, 1.0, max(2, int(round(t_c / 0.001)) + 1))
    attained = np.abs(bernstein.evaluate(points, tau)).max(axis=-1)
    edges = np.linspace(0.0, 1.0, pieces + 1)
    upper = np.max([np.abs(bernstein.restrict(points, a, b)).max(axis=-1) for a, b in zip(edges[:-1], edges[1:])], axis=0)
    return attained, np.maximum(upper, attained)


def _min_bounds(points: np.ndarray, t_c: float, pieces: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """Per row: attained ``min_t p(t)`` on a 1 ms grid, and a hull lower bound."""
    tau = np.linspace(0.0, 1.0, max(2, int(round(t_c / 0.001)) + 1))
    attained = bernstein.evaluate(points, tau).min(axis=-1)
    edges = np.linspace(0.0, 1.0, pieces + 1)
    lower = np.min([bernstein.restrict(points, a, b).min(axis=-1) for a, b in zip(edges[:-1], edges[1:])], axis=0)
    return attained, np.minimum(lower, attained)


def tube_margins(tube, *, condition: ActuatorCondition, conservative: ActuatorCondition) -> dict[str, np.ndarray]:
    """The actuator margin of ``condition`` ([`stt.core.actuator.ActuatorCondition`][stt.core.actuator.ActuatorCondition]) per axis with
    the tube's true rates (eq. ``stt_derived_actuator_constr``), its rigorous lower bound, and
    the margin of the ``conservative`` reading for comparison."""
    C, W = tube.bernstein_form()
    dC = bernstein.derivative(C) / tube.t_c
    dW = bernstein.derivative(W) / tube.t_c
    speed, speed_up = _abs_max_bounds(dC, tube.t_c)
    wrate, wrate_lo = _min_bounds(dW, tube.t_c)
    return {
        "cdot_max": speed,
        "wdot_min": wrate,
        "margin": condition.margin(speed, wrate),
        "margin_lower_bound": condition.margin(speed_up, wrate_lo),
        "margin_conservative": conservative.margin(speed, wrate),
    }


# --------------------------------------------------------------------------- the study


def _robustness_settings(cfg: Mapping[str, Any]) -> dict:
    """The validated ``robustness`` section (defaults: the schema's)."""
    r = cfg.get("robustness")
    if not isinstance(r, Mapping) or not {"n_monte_carlo", "seed", "alpha_modes"} <= set(r):
        raise ValueError("robustness: the section (n_monte_carlo, seed, alpha_modes) is missing")
    return {"n": int(r["n_monte_carlo"]), "seed": int(r["seed"]), "alpha_modes": tuple(r["alpha_modes"])}


_KIND_ORDER = {"random": 0, "outward": 1, "constant": 2}


def summarize(runs: pd.DataFrame) -> pd.DataFrame:
    """Per ``(variant, alpha_mode, kind, hold_s)``: runs, exits, earliest exit, worst
    ``max |e|`` (every RK4 step) and worst ``max |u| / u_max`` over the runs. An exit is a
    run that did not complete: it left the tube, or (N >= 2) a stage's funnel."""
    keys = ["variant", "alpha_mode", "kind", "hold_s"]
    ratio_cols = [c for c in runs.columns if c.startswith("u_ratio_")]
    rows = []
    for key, g in runs.groupby(keys, dropna=False, sort=False):
        exits = g["status"] != "completed"  # a tube exit, or an N-th order run's funnel exit
        rows.append(dict(zip(keys, key)) | {
            "runs": len(g),
            "exits": int(exits.sum()),
            "first_exit_t": g.loc[exits, "exit_t"].min() if exits.any() else None,
            "worst_max_abs_e": float(g["max_abs_e"].max()),
            "worst_u_ratio": float(g[ratio_cols].astype(float).max().max()),
        })
    return pd.DataFrame(rows)


def _sort(df: pd.DataFrame) -> pd.DataFrame:
    order = {name: i for i, name in enumerate(VARIANTS)}
    variant_rank = df["variant"].map(lambda v: order.get(v, len(order)))
    kind_rank = df["kind"].map(lambda k: _KIND_ORDER.get(k, 9))
    hold = df["hold_s"].astype("Float64").fillna(-1.0)
    rank = pd.DataFrame({"v": variant_rank, "vn": df["variant"], "a": df["alpha_mode"], "k": kind_rank, "h": hold})
    if "seed" in df.columns:
        rank["s"] = df["seed"].astype("Int64").fillna(-1)
        rank["c"] = df["corner"]
    idx = rank.sort_values(list(rank.columns), kind="mergesort").index
    return df.loc[idx].reset_index(drop=True)


def _not_built(variant, mode, synthesis, *, task, bounds, sim, n, seed, hold_s, tube_cols=None) -> pd.DataFrame:
    """The summary rows of a tube that was not built (infeasible, or a reading the task cannot
    take): every disturbance kind and hold time with no run, and empty tube columns."""
    tube_cols = dict(tube_cols or {"t_c": task.t_c, "control_period": sim.control_period})
    rows = _disturbance_set(bounds.d_up, n=n, seed=seed, holds=hold_times(sim, hold_s), m=task.m, outward=True, corners=True)
    empty = pd.DataFrame({"kind": [r[1] for r in rows], "hold_s": pd.array([r[2] for r in rows], dtype="Float64")})
    s = empty.drop_duplicates().reset_index(drop=True)
    s = s.assign(variant=variant, alpha_mode=mode, runs=0, exits=0, first_exit_t=None, worst_max_abs_e=None,
                 worst_u_ratio=None)
    for col in ("cdot_max", "wdot_min", "margin"):
        for i in range(task.m):
            tube_cols[f"{col}_y{i + 1}"] = None
    tube_cols["margin_lower_bound"] = None
    tube_cols["margin_conservative"] = None
    return s.assign(synthesis=synthesis, **tube_cols)


def _with_dividing_period(cfg: dict) -> dict:
    """A variant that changes ``t_c`` keeps a control period that divides it: the longest one
    up to the config's ([`stt.tracking.simulator.dividing_period`][stt.tracking.simulator.dividing_period]); the summary's
    ``control_period`` column says which period each variant ran at."""
    sim, t_c = cfg["simulation"], float(cfg["task"]["t_c"])
    period, dt = float(sim["control_period"]), float(sim["dt"])
    ratio = t_c / period
    if abs(ratio - round(ratio)) <= 1e-9 * max(1.0, ratio):
        return cfg
    better = dividing_period(t_c, period, dt)
    if better is None:
        return cfg  # the scenario refuses it, naming simulation.control_period
    return {**cfg, "simulation": {**sim, "control_period": round(better, 12)}}


@dataclass(frozen=True)
class _Study:
    """The settings every tube of the study shares, and the study of one tube."""

    alpha_modes: tuple[str, ...]
    n: int
    seed: int
    hold_s: Any
    subject: Any  # the registered method whose tubes are studied

    def mode(self, variant: str, base: dict, variant_scenario: Scenario, mode: str) -> tuple[pd.DataFrame, pd.DataFrame | None]:
        """The summary rows and runs (``None`` when no tube was built) of one variant (its config
        ``base`` and scenario) under one alpha mode: synthesize the subject's tube with that mode, then
        run [`monte_carlo`][stt.studies.robustness.monte_carlo] with the saturated controller and ``d_up`` of ``system``."""
        task, bounds = variant_scenario.task, variant_scenario.require("bounds")
        sim = variant_scenario.require("simulation")
        # The limit in stage 1's condition: the actuator's for N = 1, the virtual control's
        # (controller.u_max) for an N-th order cascade, whose controller.u_max is u_bar_N.
        u_max = np.array(variant_scenario.require("u_max"))
        tube_cols: dict[str, Any] = {"t_c": task.t_c, "control_period": sim.control_period}
        not_built = partial(_not_built, variant, mode, task=task, bounds=bounds, sim=sim, n=self.n, seed=self.seed,
                            hold_s=self.hold_s, tube_cols=tube_cols)
        try:
            mode_scenario = Scenario.from_config(apply(base, {f"synthesis.{self.subject.name}.alpha_mode": mode}))
            condition = mode_scenario.actuator_condition(mode, w_min=mode_scenario.options_for(self.subject.name).w_min)
        except ValueError as exc:  # a reading this task cannot take (sound for a cascade, a premise)
            for i in range(task.m):
                tube_cols.update({f"u_max_u{i + 1}": u_max[i], f"alpha_y{i + 1}": None, f"beta_y{i + 1}": None})
            return not_built(f"not built ({exc})"), None
        for i in range(task.m):
            tube_cols.update({f"u_max_u{i + 1}": u_max[i], f"alpha_y{i + 1}": condition.alpha[i],
                              f"beta_y{i + 1}": condition.beta[i]})
        try:
            result = self.subject.synthesize(mode_scenario)
        except SynthesisError as exc:
            return not_built(f"infeasible ({exc.status})"), None
        tube_cols.update(_margin_columns(result.tube, condition, variant_scenario.actuator_condition("conservative", w_min=0.0),
                                         task.m))
        runs = monte_carlo(result.tube, variant_scenario.controller_for(saturated=True), sim, d_up=bounds.d_up, n=self.n,
                           seed=self.seed, hold_s=self.hold_s, system=variant_scenario.require("system"))
        runs.insert(0, "alpha_mode", mode)
        runs.insert(0, "variant", variant)
        return summarize(runs).assign(synthesis="ok", **tube_cols), runs


def _margin_columns(tube, condition: ActuatorCondition, conservative: ActuatorCondition, m: int) -> dict[str, float]:
    """The summary's columns of [`tube_margins`][stt.studies.robustness.tube_margins]."""
    margins = tube_margins(tube, condition=condition, conservative=conservative)
    out = {f"{col}_y{i + 1}": margins[col][i] for col in ("cdot_max", "wdot_min", "margin") for i in range(m)}
    out["margin_lower_bound"] = float(margins["margin_lower_bound"].min())
    out["margin_conservative"] = float(margins["margin_conservative"].min())
    return out


def run_study(scenario, *, alpha_modes: Sequence[str] | None = None,
              variants: Mapping[str, Mapping[str, Any]] | None = None, n: int | None = None, seed: int | None = None,
              hold_s=None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The robustness study of a [`Scenario`][stt.config.scenario.Scenario]: ``(summary, runs)``.

    Reads the scenario's task, system (model and bounds), controller, ``synthesis.proposed``,
    simulation (step, control period, initial state; its disturbance is replaced) and
    ``robustness`` (``n_monte_carlo``, ``seed``, ``alpha_modes``; keyword arguments win;
    ``hold_s`` only as an argument, default [`hold_times`][stt.studies.robustness.hold_times]). ``variants`` (``{name:
    {dotted key: value}}``, [`stt.config.overrides`][stt.config.overrides]) defaults to [`study_variants`][stt.studies.robustness.study_variants] of the task's ``m``.
    For each variant and alpha mode: synthesize the proposed tube with that mode (through
    the method registry), run [`monte_carlo`][stt.studies.robustness.monte_carlo] with the saturated controller and
    ``d_up`` of ``system``.
    """

    settings = _robustness_settings(scenario.config)
    study = _Study(alpha_modes=tuple(alpha_modes if alpha_modes is not None else settings["alpha_modes"]),
                   n=settings["n"] if n is None else n, seed=settings["seed"] if seed is None else seed, hold_s=hold_s,
                   subject=methods.get(methods.default_comparison().subject))  # its actuator row's alpha modes
    variants = dict(study_variants(scenario.task.m) if variants is None else variants)
    summaries, all_runs = [], []
    for variant, overrides in progress(list(variants.items()), desc="robustness study", unit="variant"):
        base = _with_dividing_period(apply(scenario.config, overrides))
        variant_scenario = Scenario.from_config(base)
        for mode in study.alpha_modes:
            summary, runs = study.mode(variant, base, variant_scenario, mode)
            summaries.append(summary)
            if runs is not None:
                all_runs.append(runs)

    summary = pd.concat(summaries, ignore_index=True)
    first = ["variant", "alpha_mode", "kind", "hold_s", "synthesis", "runs", "exits", "first_exit_t",
             "worst_max_abs_e", "worst_u_ratio"]
    summary = summary[first + [c for c in summary.columns if c not in first]]
    for col in summary.columns:
        if col not in ("variant", "alpha_mode", "kind", "synthesis", "runs", "exits"):
            summary[col] = summary[col].astype("Float64")
    runs = pd.concat(all_runs, ignore_index=True) if all_runs else pd.DataFrame()
    return _sort(summary), (_sort(runs) if len(runs) else runs)
