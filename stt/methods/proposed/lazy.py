"""Lazy obstacle rows of the subdivision NLP (``synthesis.proposed.rows: lazy``; docs/design.md section 10).

In the subdivision form eq. ``stt_obs_constr`` is, per pair (piece ``k``, obstacle ``j``), one
smoothed row over ``n_f`` epigraph variables ``z_kj`` and ``n_f (d + 1)`` hull rows
``z_kj <= S_jl`` ([`stt.methods.proposed.avoidance`][stt.methods.proposed.avoidance]).  ``rows: all`` holds every pair's rows;
most of them are far from active, and they make up most of the KKT system IPOPT factorizes.
``rows: lazy`` holds only some:

1. the pairs *near* an obstacle at the sampled relaxation's tube (the tube
   [`stt.methods.proposed.driver`][stt.methods.proposed.driver] solves first): those whose row value, the smoothed max at
   the exact hull minima ([`row_values`][stt.methods.proposed.lazy.row_values]), lies less than ``NEAR_MARGIN`` above its
   bound ``lb`` ([`near_pairs`][stt.methods.proposed.lazy.near_pairs]);
2. the NLP is built with that pair set as a structural parameter (``ProposedSynthesizer``'s
   ``pairs``: only those pieces are lifted, only those ``z`` and rows exist, so IPOPT's KKT
   system is smaller, not merely holding relaxed rows) and solved, from the relaxation's tube;
3. every absent pair is checked exactly at the returned tube ([`failing_pairs`][stt.methods.proposed.lazy.failing_pairs]): its row
   at ``z`` = the hull minima, the largest ``z`` its epigraph rows admit (so the pair's rows
   hold for some ``z`` iff they hold there), against the untightened ``lb`` at tolerance 0, the
   test the NLP's ``success`` applies to the rows it holds;
4. the failing pairs (with the absent pairs now within ``NEAR_MARGIN``) join the set and the
   NLP is re-solved warm from the previous tube; until no absent pair fails.  Rows only
   grow; after ``MAX_LAZY_ROUNDS`` rounds every pair is present (then the NLP is the full one).

The sampled relaxation itself is lazy over the obstacles with ``rows: lazy``
([`relaxed_obstacles`][stt.methods.proposed.lazy.relaxed_obstacles]): it holds the obstacles whose sampled rows at the straight-line
start lie less than ``NEAR_MARGIN`` above 0; an absent obstacle whose sampled row at its tube
is below ``MARGIN`` (the bound the relaxation imposes) joins, with the absent ones within
``NEAR_MARGIN``, and it is re-solved warm.  With fewer rows it is still a relaxation of the
subdivision form, so a relaxation IPOPT finds infeasible still gives the task up; its tube
only picks the first pairs, which step 3 checks exactly either way.

The returned tube therefore satisfies every row of the full NLP, so the proof of
[`stt.methods.proposed.avoidance`][stt.methods.proposed.avoidance] (``T(t) cap O = empty`` for every ``t`` of every piece) holds
as with ``rows: all``; only the local optimum IPOPT stops at may differ (another NLP, other
iterates).  [`complete`][stt.methods.proposed.lazy.complete] fills in the absent pairs' rows and residuals of the result.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...core.bernstein import evaluate
from ...core.task import Task
from ..options import ProposedOptions
from . import avoidance as av
from .nlp import _TIMEOUT, MARGIN, synthesizer_for
from .parts import SynthesisResult, _public, _sample_count

__all__ = ["NEAR_MARGIN", "MAX_LAZY_ROUNDS", "row_values", "near_pairs", "failing_pairs", "split_pairs", "complete",
           "start_point", "solve_lazy", "sampled_row_minima", "relaxed_obstacles", "relaxation_fails"]

NEAR_MARGIN = 0.3
"""A pair's rows are held from the start when its row at the relaxation's tube lies less than this (m) above ``lb``."""
MAX_LAZY_ROUNDS = 4
"""Re-solves with grown row sets before every pair's rows are held."""


def row_values(C: np.ndarray, W: np.ndarray, task: Task, breaks: np.ndarray, options: ProposedOptions) -> list[np.ndarray]:
    """Per obstacle, ``(K,)``: the smoothed row of each piece at ``z`` = its exact hull minima
    (eq. ``stt_obs_constr`` in the subdivision form, [`stt.methods.proposed.avoidance.smoothed_rows`][stt.methods.proposed.avoidance.smoothed_rows])."""
    mats = av.piece_matrices(C.shape[1] - 1, breaks)
    return [av.smoothed_rows(av.obstacle_hull_minima(C, W, o, breaks, mats), options.k, options.d_safe)
            for o in task.obstacles]


def _lower(task: Task, options: ProposedOptions) -> list[float]:
    return [av.row_lower_bound(o.n_faces, options.k, options.d_safe) for o in task.obstacles]


def near_pairs(C, W, task: Task, breaks: np.ndarray, options: ProposedOptions, *, base=None,
               margin: float | None = None) -> tuple[tuple[int, ...], ...]:
    """Per obstacle, the pieces whose row at the tube ``(C, W)`` lies less than ``margin``
    (default ``NEAR_MARGIN``) above its bound, united with ``base`` (a pair set of the same layout)."""
    margin = NEAR_MARGIN if margin is None else margin
    out = []
    for j, (v, lo) in enumerate(zip(row_values(C, W, task, breaks, options), _lower(task, options))):
        near = set(np.flatnonzero(v - lo < margin).tolist()) | set(base[j] if base is not None else ())
        out.append(tuple(sorted(int(k) for k in near)))
    return tuple(out)


def failing_pairs(C, W, task: Task, breaks: np.ndarray, options: ProposedOptions, pairs) -> tuple[tuple[int, ...], ...]:
    """Per obstacle, the absent pieces (not in ``pairs``) whose row fails at the tube ``(C, W)``:
    the row at the hull minima below the untightened bound (tolerance 0)."""
    out = []
    for j, (v, lo) in enumerate(zip(row_values(C, W, task, breaks, options), _lower(task, options))):
        out.append(tuple(int(k) for k in np.flatnonzero(v < lo) if k not in set(pairs[j])))
    return tuple(out)


def split_pairs(pairs, n_pieces: int, halved) -> tuple[tuple[int, ...], ...]:
    """The pair set on the layout ``av.split`` makes by halving the pieces ``halved``: a pair's
    piece becomes both halves."""
    halved, index, new = set(halved), 0, []
    for k in range(n_pieces):
        new.append((index, index + 1) if k in halved else (index,))
        index += len(new[-1])
    return tuple(tuple(sorted(i for k in p for i in new[k])) for p in pairs)


def _all_pairs(task: Task, n_pieces: int) -> tuple[tuple[int, ...], ...]:
    return tuple(tuple(range(n_pieces)) for _ in task.obstacles)


def complete(result: SynthesisResult, task: Task, breaks: np.ndarray, options: ProposedOptions, pairs,
             **extra) -> SynthesisResult:
    """The result with the absent pairs' rows filled in (``avoidance_rows`` per piece, as
    ``rows: all`` reports them, for [`stt.methods.proposed.avoidance.pieces_to_refine`][stt.methods.proposed.avoidance.pieces_to_refine]), their excess in
    ``residuals["obstacle:<name>"]`` and in ``success``; its ``avoidance`` records the pairs held
    (``pairs``: per obstacle, in task order, the pieces; ``pairs_held`` of ``pairs_total``) and
    ``extra``."""
    C, W = result.tube.center_points, result.tube.width_points
    rows, residuals = [], dict(result.residuals)
    for j, (v, lo, o) in enumerate(zip(row_values(C, W, task, breaks, options), _lower(task, options), task.obstacles)):
        present = list(pairs[j])
        absent = np.setdiff1d(np.arange(v.size), present)
        excess = float(np.maximum(lo - v[absent], 0.0).max()) if absent.size else 0.0
        residuals[f"obstacle:{o.name}"] = max(residuals[f"obstacle:{o.name}"], excess)
        v = v.copy()
        v[present] = result.avoidance_rows[j][0]  # the NLP's own rows where it holds them
        rows.append((v, np.full(v.size, lo)))
    success = result.success and all(r <= 0.0 for r in residuals.values())
    held = sum(len(p) for p in pairs)
    result = replace(result, avoidance_rows=tuple(rows), residuals=residuals, success=success)
    return _public(result, rows="lazy", pairs_held=held, pairs_total=len(task.obstacles) * (len(breaks) - 1),
                   pairs=[list(p) for p in pairs], **extra)


def _grown(C, W, task, breaks, options, pairs, failing, rounds):
    if rounds >= MAX_LAZY_ROUNDS:
        return _all_pairs(task, len(breaks) - 1)
    return near_pairs(C, W, task, breaks, options, base=tuple(sorted(set(p) | set(f)) for p, f in zip(pairs, failing)))


def start_point(synth, task: Task, start, breaks):
    """The primal start of ``synth`` on ``breaks``: the straight line for ``None``, a tube's
    control points ([`stt.core.tube.BernsteinTube`][stt.core.tube.BernsteinTube], on the first layout), or a previous solve's
    tube and rate bounds (a ``SynthesisResult``, warm)."""
    if start is None:
        return None
    if isinstance(start, SynthesisResult):
        return synth.guess_at(task, start, breaks)
    return synth.guess_from(task, start)


def solve_lazy(task: Task, bounds, options: ProposedOptions, *, u_max, breaks: np.ndarray, pairs, start, stages,
               actuator, n_later: int):
    """Steps 2-4 of the module docstring on the layout ``breaks``, from the pair set ``pairs``;
    ``start`` is the first solve's primal start ([`start_point`][stt.methods.proposed.lazy.start_point]).  Returns ``(result, pairs, rounds,
    build_s)``: the completed result of the last solve (its solve time and iterations summed
    over the rounds), the final pair set, the re-solves and the summed build times."""
    rounds, build, solve, iters = 0, 0.0, 0.0, 0
    while True:
        synth = synthesizer_for(task, options, n_pieces=len(breaks) - 1, stages=n_later, pairs=pairs)
        x0 = start_point(synth, task, start, breaks)
        result = synth.solve(task, bounds, options, u_max=u_max, breaks=breaks, x0=x0, raise_on_failure=False,
                             stages=stages, actuator=actuator)
        build, solve, iters = build + synth.build_time_s, solve + result.solve_time_s, iters + result.iterations
        C, W = result.tube.center_points, result.tube.width_points
        failing = failing_pairs(C, W, task, breaks, options, pairs)
        if not result.success or not any(failing) or result.status in _TIMEOUT or solve >= options.timeout_s:
            break
        rounds += 1
        pairs, start = _grown(C, W, task, breaks, options, pairs, failing, rounds), result
    result = replace(result, solve_time_s=solve, iterations=iters)
    return complete(result, task, breaks, options, pairs, lazy_rounds=rounds), pairs, rounds, build


def sampled_row_minima(C: np.ndarray, W: np.ndarray, task: Task, options: ProposedOptions) -> np.ndarray:
    """Per obstacle, the least over the sampled form's samples (``options.sample_dt``) of its
    smoothed row ``(1/k) log sum_f exp(k p_f)``, ``p = A c(t_s) - |A| w(t_s) - b(t_s) - d_safe``
    (eq. ``stt_obs_constr``, [`stt.methods.proposed.avoidance.smoothed_rows`][stt.methods.proposed.avoidance.smoothed_rows]), at the tube ``(C, W)``."""
    tau = np.linspace(0.0, 1.0, _sample_count(task.t_c, options.sample_dt))
    c, w = evaluate(C, tau), evaluate(W, tau)  # (m, S)
    out = []
    for o in task.obstacles:
        b = o.offset_b(tau) if o.moving else o.b_array[:, None]
        out.append(float(av.smoothed_rows(o.A_array @ c - np.abs(o.A_array) @ w - b, options.k, options.d_safe).min()))
    return np.array(out)


def relaxed_obstacles(rows: np.ndarray, held=()) -> tuple[int, ...]:
    """The obstacles the relaxation holds, given each one's ``rows`` at its tube
    ([`sampled_row_minima`][stt.methods.proposed.lazy.sampled_row_minima]): ``held`` and those whose
    sampled rows lie less than ``NEAR_MARGIN`` above 0 somewhere (so every one that
    [`relaxation_fails`][stt.methods.proposed.lazy.relaxation_fails] names)."""
    return tuple(sorted(set(held) | {int(j) for j in np.flatnonzero(rows < max(NEAR_MARGIN, MARGIN))}))


def relaxation_fails(rows: np.ndarray, held) -> bool:
    """Whether an obstacle not in ``held`` has its sampled ``rows`` below ``MARGIN``."""
    return any(rows[j] < MARGIN for j in range(rows.size) if j not in set(held))
