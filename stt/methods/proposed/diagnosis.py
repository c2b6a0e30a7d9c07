"""Why the proposed synthesis finds no tube, in the task's terms: its geometry and bounds
against the least the tube of eq. ``stts_opt`` needs. Pure NumPy; no solver is run.

Each check is a necessary condition of the NLP, so a finding says the task as written has
no tube, and names the config key to change with a value that would pass that check:

``start_set``, ``target_set``
    ``T(0)`` in ``S`` and eq. ``stt_opt_tc`` with ``W >= w_min`` (eq. ``stt_opt_tube_width_constr``)
    need every side of ``S`` and ``T`` to be at least ``2 w_min``.
``start_point``
    eq. ``stt_opt_ic``, ``||C_0 - y(0)|| <= delta``, with ``C_0`` in ``[S_lo + W_0, S_hi - W_0]``
    and ``W_0 >= w_min``: the distance from ``y0`` to ``[S_lo + w_min, S_hi - w_min]`` (the
    centre of ``S`` when ``S`` is ``2 w_min`` wide, so ``W_0 = w_min`` pins ``C_0``) may not
    exceed ``delta``.
``passage`` (two axes, box obstacles)
    while the centre crosses from ``S`` to ``T`` along an axis it takes every value in between;
    at each, the box ``C +- W`` (``W >= w_min``) must fit in the free interval across, between
    obstacles within reach and the workspace: ``2 w_min`` plus, beside each obstacle, the
    clearance its row of eq. ``stt_obs_constr`` asks of the separating face,
    ``d_safe + lb = max(d_safe, ln(n_faces)/k)`` (``lb`` the floor of [`stt.methods.proposed.driver`][stt.methods.proposed.driver]).
    A polytope that is not an axis-aligned box is left out, which only widens a passage.
``time``
    the centre moves at most ``cdot_max <= rhs + kappa wdot_min`` (eq. ``stt_opt_actuator``,
    [`stt.core.actuator.condition_for`][stt.core.actuator.condition_for]), and the width can grow by at most ``rho_T - w_min``
    over ``[0, t_c]``, so crossing ``D`` metres on an axis takes at least
    ``(D - kappa (rho_T - w_min)) / rhs`` seconds (``D / rhs`` in the sound reading); more than
    ``t_c`` has no tube.

A task that passes every check may still defeat the solver (a layout that needs a higher
``synthesis.proposed.degree`` than the default); [`diagnose`][stt.methods.proposed.diagnosis.diagnose] then says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Finding", "diagnose", "passage_room", "box_of"]


@dataclass(frozen=True)
class Finding:
    """One reason the task has no tube: ``check`` (module docstring), the ``key`` to change,
    a ``value`` that would pass the check, and the sentence that says it."""

    check: str
    key: str
    value: float
    message: str

    def __str__(self) -> str:
        return self.message


def _down(x: float) -> float:
    """``x`` rounded down to the millimetre (a value that fits, as the config would write it)."""
    return math.floor(x * 1000.0 + 1e-9) / 1000.0


def _up(x: float) -> float:
    return math.ceil(x * 1000.0 - 1e-9) / 1000.0


def _fmt(v) -> str:
    return "[" + ", ".join(f"{float(x):.4g}" for x in v) + "]"


def _sides(task, w_min: float) -> list[Finding]:
    out = []
    for key, box in (("task.start_set", task.start), ("task.target_set", task.target)):
        side = np.asarray(box.upper) - np.asarray(box.lower)
        i = int(np.argmin(side))
        if side[i] < 2 * w_min - 1e-12:
            out.append(Finding(key.split(".")[1], "synthesis.proposed.w_min", _down(side[i] / 2),
                               f"{key} is {side[i]:.4g} m wide on axis {i + 1}, less than the tube's least box "
                               f"2 w_min = {2 * w_min:.4g} m: set synthesis.proposed.w_min <= {_down(side[i] / 2)} "
                               f"(or widen {key} on axis {i + 1} to >= {2 * w_min:.4g} m)"))
    return out


def _start_point(task, w_min: float, delta: float) -> list[Finding]:
    lo, hi = np.asarray(task.start.lower) + w_min, np.asarray(task.start.upper) - w_min
    if np.any(lo > hi + 1e-12):
        return []  # S too narrow: _sides says so
    y0 = np.asarray(task.y0, dtype=float)
    nearest = np.clip(y0, np.minimum(lo, hi), np.maximum(lo, hi))
    gap = float(np.linalg.norm(y0 - nearest))
    if gap <= delta + 1e-12:
        return []
    where = "the centre of S" if np.allclose(lo, hi) else f"the box {_fmt(lo)} to {_fmt(hi)}"
    return [Finding("start_point", "synthesis.proposed.delta", _up(gap + 1e-3),
                    f"task.y0 = {_fmt(y0)} is {gap:.4g} m from where the tube can start ({where}, C_0 with "
                    f"W_0 >= w_min = {w_min:g} inside S), but synthesis.proposed.delta = {delta:g} m: set "
                    f"synthesis.proposed.delta >= {_up(gap + 1e-3)} (or task.y0 = {_fmt(nearest)})")]


def box_of(obstacle):
    """``(lower, upper)`` of an obstacle that is an axis-aligned static box, else ``None`` (a moving
    obstacle blocks no passage for all time, so leaving it out keeps every finding necessary)."""
    if obstacle.moving:
        return None
    A, b = obstacle.A_array, obstacle.b_array
    if np.any(np.count_nonzero(A, axis=1) != 1):
        return None
    lower, upper = np.full(A.shape[1], -np.inf), np.full(A.shape[1], np.inf)
    for row, rhs in zip(A, b):
        j = int(np.flatnonzero(row)[0])
        if row[j] > 0:
            upper[j] = min(upper[j], rhs / row[j])
        else:
            lower[j] = max(lower[j], rhs / row[j])
    return lower, upper


def _clearance(obstacle, options) -> float:
    """What the obstacle row asks of the separating face (module docstring, ``passage``)."""
    return max(options.d_safe, math.log(obstacle.n_faces) / options.k) if obstacle.n_faces > 1 else options.d_safe


def passage_room(task, options, axis: int, x: float, w: float):
    """The widest room across ``axis`` for a box of half-width ``w`` centred at ``x`` along it:
    ``(room, lo, hi, names)``, ``room`` the free length minus the clearances beside obstacles,
    ``[lo, hi]`` the free interval and ``names`` what bounds it (obstacle names or ``workspace``)."""
    other = 1 - axis
    ws = task.workspace
    edges = (-np.inf, np.inf) if ws is None else (ws.lower[other], ws.upper[other])
    blocks = []
    for obs in task.obstacles:
        box = box_of(obs)
        if box is None:
            continue
        c = _clearance(obs, options)
        if box[0][axis] - c < x + w and x - w < box[1][axis] + c:
            blocks.append((box[0][other], box[1][other], c, obs.name))
    blocks.sort()
    best = (-np.inf, None, None, ())
    left, left_c, left_name = edges[0], 0.0, "workspace"
    for lo, hi, c, name in blocks + [(edges[1], np.inf, 0.0, "workspace")]:
        if lo > left:
            room = (lo - left) - left_c - c
            if room > best[0]:
                best = (room, left, lo, (left_name, name))
        if hi >= left:
            left, left_c, left_name = hi, c, name
    return best


def _crossing(task, w_min: float, axis: int):
    """The centre positions along ``axis`` every tube passes, ``(a, b)``, or ``None``."""
    s_lo, s_hi = task.start.lower[axis] + w_min, task.start.upper[axis] - w_min
    t_lo, t_hi = task.target.lower[axis] + w_min, task.target.upper[axis] - w_min
    if s_hi < t_lo:
        return s_hi, t_lo
    if t_hi < s_lo:
        return t_hi, s_lo
    return None


def _passages(task, options) -> list[Finding]:
    if task.m != 2:
        return []
    w = options.w_min
    out = []
    for axis in range(2):
        span = _crossing(task, w, axis)
        if span is None:
            continue
        cuts = {span[0], span[1]}
        for obs in task.obstacles:
            box = box_of(obs)
            if box is not None:
                c = _clearance(obs, options)
                cuts |= {box[0][axis] - c - w, box[1][axis] + c + w}
        cuts = sorted(v for v in cuts if span[0] <= v <= span[1])
        probes = [(a + b) / 2 for a, b in zip(cuts, cuts[1:])] or [span[0]]
        worst = min(((passage_room(task, options, axis, x, w), x) for x in probes), key=lambda r: r[0][0])
        (room, lo, hi, names), x = worst
        if room >= 2 * w - 1e-9:
            continue
        if lo is None:
            out.append(Finding("passage", "task.obstacles", float("nan"),
                               f"no passage at all across axis {2 - axis} at {x:.4g} m on axis {axis + 1}: "
                               "the obstacles close the workspace; move or shrink one of task.obstacles"))
            continue
        fit = _down(max(room, 0.0) / 2) if room > 0 else 0.0
        other = 2 - axis
        beside = " and ".join(dict.fromkeys(names))
        needs = (hi - lo) - room + 2 * w
        msg = (f"the narrowest passage on the way, across axis {other} at {x:.4g} m on axis {axis + 1} between "
               f"{beside} ({lo:.4g} to {hi:.4g} m), is {hi - lo:.4g} m wide, and the tube's least box needs "
               f"{needs:.4g} m there (2 w_min = {2 * w:.4g} m plus the clearance d_safe = {options.d_safe:g} m, or "
               f"ln(n_faces)/k when larger, beside each obstacle): ")
        if fit > 0:
            msg += f"set synthesis.proposed.w_min <= {fit}"
            out.append(Finding("passage", "synthesis.proposed.w_min", fit, msg))
        else:
            out.append(Finding("passage", "task.obstacles", float("nan"), msg + "widen the passage in task.obstacles"))
    return out


def _times(task, options, condition) -> list[Finding]:
    out = []
    w, delta = options.w_min, options.delta
    rhs, kappa = np.asarray(condition.rhs, dtype=float), np.asarray(condition.kappa, dtype=float)
    y0 = np.asarray(task.y0, dtype=float)
    for i in range(task.m):
        s_lo = max(task.start.lower[i] + w, y0[i] - delta)
        s_hi = min(task.start.upper[i] - w, y0[i] + delta)
        t_lo, t_hi = task.target.lower[i] + w, task.target.upper[i] - w
        dist = max(0.0, t_lo - s_hi, s_lo - t_hi)
        if rhs[i] <= 0:
            out.append(Finding("time", f"controller.u_max[{i}]", float("nan"),
                               f"axis {i + 1} has no authority left: the actuator row's right side alpha u_max - beta "
                               f"= {rhs[i]:.4g} m/s ({condition.mode} reading) is not positive; raise "
                               f"controller.u_max[{i}] above beta/alpha = {condition.beta[i] / condition.alpha[i]:.4g}"))
            continue
        slack = 0.0 if condition.sufficient else float(kappa[i]) * max(0.0, (task.target.upper[i] - task.target.lower[i]) / 2 - w)
        need = max(0.0, dist - slack) / rhs[i]
        if need <= task.t_c * (1 + 1e-9):
            continue
        msg = (f"the tube's centre must cross at least {dist:.4g} m on axis {i + 1}; at the authority alpha u_max - beta "
               f"= {rhs[i]:.4g} m/s (synthesis.proposed.alpha_mode {condition.mode}) that takes {need:.4g} s, more than "
               f"task.t_c = {task.t_c:g} s: set task.t_c >= {_up(need)}")
        if condition.mode in ("paper", "conservative"):
            u = (max(0.0, dist - slack) / task.t_c + condition.beta[i]) / condition.alpha[i]
            msg += f" (or controller.u_max[{i}] >= {_up(u)})"
        out.append(Finding("time", "task.t_c", _up(need), msg))
    return out


def diagnose(task, options, condition) -> list[Finding]:
    """The findings of every check (module docstring) for ``task`` ([`Task`][stt.core.task.Task]),
    the proposed method's ``options`` ([`ProposedOptions`][stt.methods.options.ProposedOptions]) and its actuator
    row ``condition`` ([`ActuatorCondition`][stt.core.actuator.ActuatorCondition]); empty when none fails."""
    return (_sides(task, options.w_min) + _start_point(task, options.w_min, options.delta) + _passages(task, options)
            + _times(task, options, condition))


def explain(findings, options) -> list[str]:
    """The lines a user reads: one per finding, or why none was found."""
    if findings:
        return [str(f) for f in findings]
    return [f"no check finds the task infeasible (the sides of S and T, y0 against delta, the passages, the time at "
            f"the actuator's authority); the layout may need a higher synthesis.proposed.degree (now {options.degree}) "
            f"or synthesis.proposed.avoidance: sampled"]
