"""The proposed synthesis, its entry point [`synthesize_proposed`][stt.methods.proposed.driver.synthesize_proposed]: how it chooses its pieces
and when it gives up (docs/design.md section 10).

[`stt.methods.proposed.nlp`][stt.methods.proposed.nlp] builds and solves the NLP of eq. ``stts_opt`` for one structure (its
[`ProposedSynthesizer`][stt.methods.proposed.driver.ProposedSynthesizer], re-exported here); this module drives it: the sampled
relaxation first, then the subdivision form from its own cold start, then the refinement
rounds of ``pieces: auto``; with ``rows: lazy`` each solve is the lazy loop of
[`stt.methods.proposed.lazy`][stt.methods.proposed.lazy], the first started at the relaxation's tube.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ...core.actuator import ActuatorCondition, condition_for
from ...core.task import SystemBounds, Task, as_axis_vector
from ...core.tube import BernsteinTube
from ..options import ProposedOptions
from . import avoidance as av
from . import lazy as lz
from . import stages as sg
from .nlp import _CACHE, _SUCCESS, _TIMEOUT, MARGIN, ProposedSynthesizer, synthesizer_for
from .parts import SynthesisResult, _first_piece_count, _public, _raise_failure, straight_line

__all__ = ["synthesize_proposed", "synthesize_adaptive", "ProposedSynthesizer", "synthesizer_for", "MARGIN"]


def _relaxation(task: Task, bounds: SystemBounds, options: ProposedOptions, u_max, stages=None, actuator=None, *,
                lazy: bool = False) -> SynthesisResult:
    """The sampled form of the same task at the break points and mid-points of the first
    piece layout (``2 K + 1`` samples, so their number does not grow with ``t_c``): a
    relaxation of the subdivision form; with ``lazy`` over the obstacles near its tube
    ([`stt.methods.proposed.lazy`][stt.methods.proposed.lazy]).  Its build times, where this call built the NLPs, are
    counted in its solve time, and its solve times and iterations add up over the rounds."""
    half_pieces = 2 * _first_piece_count(task, options)
    sampled = replace(options, avoidance="sampled", pieces="auto", sample_dt=task.t_c / half_pieces)
    if not lazy:
        return _sampled_solve(task, bounds, sampled, u_max, stages, actuator)
    line = straight_line(task, options.w_min, options.degree)
    held = lz.relaxed_obstacles(lz.sampled_row_minima(*line, task, sampled))
    start, spent, iters, rounds = None, 0.0, 0, 0
    while True:
        held_task = replace(task, obstacles=tuple(task.obstacles[j] for j in held))
        result = _sampled_solve(held_task, bounds, sampled, u_max, stages, actuator, start)
        spent, iters = spent + result.solve_time_s, iters + result.iterations
        if result.status not in _SUCCESS or rounds == lz.MAX_LAZY_ROUNDS:
            break
        rows = lz.sampled_row_minima(result.tube.center_points, result.tube.width_points, task, sampled)
        if not lz.relaxation_fails(rows, held):
            break
        held, start, rounds = lz.relaxed_obstacles(rows, held), result.tube, rounds + 1
    avoidance = dict(result.avoidance, obstacles_held=len(held), obstacles_total=len(task.obstacles), rounds=rounds)
    return replace(result, solve_time_s=spent, iterations=iters, avoidance=avoidance)


def _sampled_solve(task: Task, bounds: SystemBounds, sampled: ProposedOptions, u_max, stages, actuator,
                   start: BernsteinTube | None = None) -> SynthesisResult:
    """One solve of the sampled NLP (from the straight line, or warm at ``start``), its build
    time counted in its solve time where this call built it."""
    n_later = sg.count(stages)
    fresh = tuple(ProposedSynthesizer.structure_of(task, sampled, stages=n_later).values()) not in _CACHE
    synth = synthesizer_for(task, sampled, stages=n_later)
    x0 = None if start is None else synth.guess_from(task, start)
    result = synth.solve(task, bounds, sampled, u_max=u_max, x0=x0, raise_on_failure=False, stages=stages,
                         actuator=actuator)
    return replace(result, solve_time_s=result.solve_time_s + (synth.build_time_s if fresh else 0.0))


def _relaxation_summary(result: SynthesisResult) -> dict:
    held = {k: result.avoidance[k] for k in ("obstacles_held", "obstacles_total", "rounds") if k in result.avoidance}
    return {"form": "sampled", "samples": result.avoidance.get("samples"), "status": result.status,
            "iterations": result.iterations, "success": result.status in _SUCCESS, **held}



def _pieces_to_refine(result: SynthesisResult, task: Task, breaks, lse, low) -> list[int]:
    """[`stt.methods.proposed.avoidance.pieces_to_refine`][stt.methods.proposed.avoidance.pieces_to_refine] over the static obstacles, united with
    [`stt.methods.proposed.avoidance.pieces_to_refine_moving`][stt.methods.proposed.avoidance.pieces_to_refine_moving] over the moving ones."""
    C, W = result.tube.center_points, result.tube.width_points
    static = [j for j, o in enumerate(task.obstacles) if not o.moving]
    todo = set(av.pieces_to_refine(C, W, [(task.obstacles[j].A_array, task.obstacles[j].b_array) for j in static],
                                   breaks, [lse[j] for j in static], [low[j] for j in static]))
    for j, o in enumerate(task.obstacles):
        if o.moving:
            todo.update(av.pieces_to_refine_moving(C, W, o, breaks, lse[j], low[j]))
    return sorted(todo)


@dataclass(frozen=True)
class _Run:
    """One synthesis call's fixed inputs; the layout, the start and the rows vary per solve."""

    task: Task
    bounds: SystemBounds
    options: ProposedOptions
    u_max: object
    stages: object
    actuator: ActuatorCondition

    @property
    def lazy(self) -> bool:
        """``rows: lazy`` on a task with obstacles ([`stt.methods.proposed.lazy`][stt.methods.proposed.lazy])."""
        return self.options.rows == "lazy" and self.options.avoidance == "subdivision" and bool(self.task.obstacles)

    def solve(self, breaks, start, pairs=None):
        """One layout's solve: ``(result, build_s, pairs, lazy_rounds)``; ``breaks=None`` is the
        first layout; ``start`` the primal start ([`stt.methods.proposed.lazy.start_point`][stt.methods.proposed.lazy.start_point])."""
        n_later = sg.count(self.stages)
        if self.lazy:
            result, pairs, rounds, build = lz.solve_lazy(self.task, self.bounds, self.options, u_max=self.u_max,
                                                         breaks=breaks, pairs=pairs, start=start, stages=self.stages,
                                                         actuator=self.actuator, n_later=n_later)
            return result, build, pairs, rounds
        synth = synthesizer_for(self.task, self.options, n_pieces=None if breaks is None else len(breaks) - 1,
                                stages=n_later)
        result = synth.solve(self.task, self.bounds, self.options, u_max=self.u_max, breaks=breaks,
                             x0=lz.start_point(synth, self.task, start, breaks), raise_on_failure=False,
                             stages=self.stages, actuator=self.actuator)
        return result, synth.build_time_s, None, 0


def _first_solve(run: _Run, relaxed: SynthesisResult | None, initial_tube: BernsteinTube | None):
    """The first layout's solve from the straight line (or ``initial_tube``); with ``rows: lazy``
    its rows are the pairs near the relaxation's tube."""
    task, options = run.task, run.options
    if not run.lazy:
        return run.solve(None, initial_tube)
    breaks = av.layout_breaks(_first_piece_count(task, options), av.motion_knots(task))
    C, W = relaxed.tube.center_points, relaxed.tube.width_points
    return run.solve(breaks, initial_tube if initial_tube is not None else relaxed, lz.near_pairs(C, W, task, breaks, options))


def _refine(run: _Run, result: SynthesisResult, relaxed: SynthesisResult, pairs, totals: dict) -> SynthesisResult:
    """The refinement rounds of ``pieces: auto`` (see [`synthesize_adaptive`][stt.methods.proposed.driver.synthesize_adaptive]); ``totals``
    (``build``, ``solve``, ``iters``, ``rounds``, ``lazy_rounds``) accumulates."""
    task, options = run.task, run.options
    breaks = np.asarray(result.avoidance["breaks"])
    halved = False
    while totals["rounds"] < av.MAX_REFINE_ROUNDS and result.status not in _TIMEOUT and totals["solve"] < options.timeout_s:
        if not result.success:
            # The hulls may be too loose for a tight task (once: an infeasible task would
            # otherwise cost ever larger solves).
            if halved:
                break
            halved, todo, start = True, list(range(len(breaks) - 1)), relaxed
        else:
            todo, start = _pieces_to_refine(result, task, breaks, [r[0] for r in result.avoidance_rows],
                                            [r[1] for r in result.avoidance_rows]), result
            if not todo:
                break
        pairs = None if pairs is None else lz.split_pairs(pairs, len(breaks) - 1, todo)
        breaks = av.split(breaks, todo)
        if pairs is not None:
            pairs = lz.near_pairs(start.tube.center_points, start.tube.width_points, task, breaks, options, base=pairs)
        result, build, pairs, lazy_rounds = run.solve(breaks, start, pairs)
        _add(totals, build=build, solve=result.solve_time_s, iters=result.iterations, rounds=1, lazy_rounds=lazy_rounds)
    return result


def _add(totals: dict, **amounts) -> None:
    for key, value in amounts.items():
        totals[key] += value


def synthesize_adaptive(task: Task, bounds: SystemBounds, options: ProposedOptions, *, u_max, raise_on_failure: bool = True,
                        initial_tube: BernsteinTube | None = None, stages=None,
                        actuator: ActuatorCondition | None = None) -> SynthesisResult:
    """Build (or reuse) the NLP and solve it; raises ``SynthesisError`` on failure.

    ``initial_tube`` starts IPOPT at its control points instead of the straight line;
    ``stages`` ([`stt.tracking.stage_bounds.StageRows`][stt.tracking.stage_bounds.StageRows]) adds the rows of stages 2..N.

    With ``pieces: auto`` (subdivision form, obstacles present) the paper's sampled form of
    the same task is solved first.  It is a relaxation of the subdivision form (its samples
    are points of the pieces, and each piece's hull row bounds the sampled row from below),
    so when IPOPT finds it infeasible the subdivision form is not attempted: the task is
    given up at the relaxation's cost (docs/design.md section 10).  Otherwise the
    subdivision NLP is solved from its own cold start (the relaxation does not change the
    tube it returns), a solve whose hull bound is loose on an active piece is followed by a
    warm-started re-solve with those pieces halved ([`stt.methods.proposed.avoidance.pieces_to_refine`][stt.methods.proposed.avoidance.pieces_to_refine]),
    and a failed solve by a re-solve with every piece halved (once), started at the
    relaxation's tube; at most ``MAX_REFINE_ROUNDS`` rounds.  Build and solve times and
    iterations add up, the relaxation's included.  With ``rows: lazy`` the relaxation is
    solved for any ``pieces`` (its tube picks the rows, and the first solve starts there
    unless ``initial_tube`` is given) and each solve is the lazy loop of
    [`stt.methods.proposed.lazy`][stt.methods.proposed.lazy] (a piece halved keeps its pairs in both halves).
    """
    adaptive = options.avoidance == "subdivision" and options.pieces == "auto" and bool(task.obstacles)
    actuator = actuator or condition_for(options.alpha_mode, bounds, as_axis_vector(u_max, "controller.u_max", task.m))
    run = _Run(task, bounds, options, u_max, stages, actuator)
    relaxed = _relaxation(task, bounds, options, u_max, stages, actuator, lazy=run.lazy) if adaptive or run.lazy else None
    totals = {"build": 0.0, "solve": 0.0, "iters": 0, "rounds": 0, "lazy_rounds": 0}
    if relaxed is not None:
        _add(totals, solve=relaxed.solve_time_s, iters=relaxed.iterations)
    # IPOPT's verdict on the relaxation decides (the strict tolerance-0 judgement is for tubes
    # returned, not for a filter).
    relaxed_ok = relaxed is None or relaxed.status in _SUCCESS
    if not relaxed_ok:
        result = replace(relaxed, avoidance={"form": "subdivision", "pieces": 0, "breaks": [],
                                             "relaxation": _relaxation_summary(relaxed)})
    else:
        result, build, pairs, lazy_rounds = _first_solve(run, relaxed, initial_tube)
        _add(totals, build=build, solve=result.solve_time_s, iters=result.iterations, lazy_rounds=lazy_rounds)
        if adaptive:
            result = _refine(run, result, relaxed, pairs, totals)
    result = replace(result, build_time_s=totals["build"], solve_time_s=totals["solve"], iterations=totals["iters"])
    extra = {"refine_rounds": totals["rounds"]} if options.avoidance == "subdivision" else {}
    if run.lazy and relaxed_ok:
        extra["lazy_rounds"] = totals["lazy_rounds"]
    if relaxed is not None:
        extra["relaxation"] = _relaxation_summary(relaxed)
    result = _public(result, **extra)
    if raise_on_failure and not result.success:
        _raise_failure(result, task, actuator.rhs)
    return result


def synthesize_proposed(task: Task, bounds: SystemBounds, options: ProposedOptions, *, u_max, raise_on_failure: bool = True,
                        initial_tube: BernsteinTube | None = None, stages=None,
                        actuator: ActuatorCondition | None = None) -> SynthesisResult:
    """Solve eq. ``stts_opt`` for ``task``, choosing the pieces ([`synthesize_adaptive`][stt.methods.proposed.driver.synthesize_adaptive]);
    ``actuator`` is the actuator row (required for ``alpha_mode: sound``,
    [`stt.config.scenario.Scenario.actuator_condition`][stt.config.scenario.Scenario.actuator_condition])."""
    return synthesize_adaptive(task, bounds, options, u_max=u_max, raise_on_failure=raise_on_failure,
                               initial_tube=initial_tube, stages=stages, actuator=actuator)
