"""The result of the proposed synthesis and the NLP's structural helpers (CasADi), split
out of [`stt.methods.proposed.driver`][stt.methods.proposed.driver] to keep each module short; see that module for the NLP."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from ...core.errors import SynthesisError, SynthesisTimeout
from ...core.task import Task
from ...core.tube import BernsteinTube
from ..options import ProposedOptions
from . import avoidance as av

_TIMEOUT = ("Maximum_WallTime_Exceeded", "Maximum_CpuTime_Exceeded")

MARGIN = 1e-7
"""Every inequality row is imposed this much (m, m/s) inside its bound ([`stt.methods.proposed.driver`][stt.methods.proposed.driver])."""


@dataclass(frozen=True)
class SynthesisResult:
    """What a solve returned (see eq. ``stts_opt``)."""

    success: bool
    status: str
    iterations: int
    build_time_s: float
    solve_time_s: float
    objective: float
    tube: BernsteinTube
    cdot_max: np.ndarray
    wdot_min: np.ndarray
    residuals: dict[str, float]
    options: ProposedOptions
    actuator_margin: np.ndarray = field(default_factory=lambda: np.zeros(0))
    avoidance: dict = field(default_factory=dict)
    #: per obstacle, the smoothed rows per piece at the solution and their lower bounds
    #: (what ``stt.methods.proposed.avoidance.pieces_to_refine`` reads); not part of ``stats``.
    avoidance_rows: tuple = ()
    #: N >= 2: per later stage (``stage:<i>``), its row's slack per axis at the solution.
    stage_margin: dict = field(default_factory=dict)

    @property
    def violated(self) -> tuple[str, ...]:
        return tuple(name for name, r in self.residuals.items() if r > 0.0)

    @property
    def stats(self) -> dict:
        return {
            "method": "proposed",
            "solver": "ipopt (casadi nlpsol, SX)",
            "casadi_version": ca.__version__,
            "success": self.success,
            "status": self.status,
            "iterations": self.iterations,
            "build_time_s": self.build_time_s,
            "solve_time_s": self.solve_time_s,
            "objective": self.objective,
            "cdot_max": self.cdot_max.tolist(),
            "wdot_min": self.wdot_min.tolist(),
            "actuator_margin": self.actuator_margin.tolist(),
            "alpha_mode": self.options.alpha_mode,
            "degree": self.options.degree,
            "avoidance": dict(self.avoidance),
            "margin": MARGIN,
            "residuals": dict(self.residuals),
            **({"stage_margin": dict(self.stage_margin)} if self.stage_margin else {}),
        }


def _sample_count(t_c: float, sample_dt: float) -> int:
    return max(2, int(math.ceil(t_c / sample_dt - 1e-9)) + 1)


def _pattern(A: np.ndarray) -> tuple[tuple[int, int], ...]:
    """The non-zero entries of ``A``, column-major (CasADi's order)."""
    return tuple((int(r), int(c)) for c, r in zip(*np.nonzero(A.T)))


def _pattern_sparsity(pattern, rows: int, cols: int) -> ca.Sparsity:
    return ca.Sparsity.triplet(rows, cols, [r for r, _ in pattern], [c for _, c in pattern])


def _epigraph_floor(task: Task) -> list[np.ndarray]:
    """Per obstacle, a lower bound for each face's epigraph variable ``z`` (stt.methods.proposed.avoidance).

    Bounded only above (``z <= S_jl``) and ignored by the soft max when its face does not
    separate, ``z`` would be driven to ``-inf`` by IPOPT's barrier.  The floor is what
    ``A_j x - b_j - |A_j| w`` takes ten scene radii away (``R`` bounds ``|y(0)|`` and every
    corner of ``S``, ``T`` and ``Y``; ``w`` up to ``R``): only a tube that far beyond the
    face plane could meet it, and the proof of avoidance never uses it.
    """
    boxes = [task.start, task.target] + ([task.workspace] if task.workspace is not None else [])
    corners = [np.abs(np.array(b.lower)) for b in boxes] + [np.abs(np.array(b.upper)) for b in boxes]
    radius = 1.0 + float(np.linalg.norm(np.max(np.vstack(corners + [np.abs(np.array(task.y0))]), axis=0)))
    floors = []
    for o in task.obstacles:
        A, b = o.A_array, o.b_array
        floors.append(-(10.0 * radius * (np.linalg.norm(A, axis=1) + np.abs(A).sum(axis=1)) + np.abs(b)))
    return floors


def _moving_floor(task: Task, floors: list[np.ndarray]) -> list[np.ndarray]:
    """``_epigraph_floor`` lowered, for a moving obstacle, by the farthest its faces move
    (``|A_j| max |p|``, so the floor stays ten scene radii beyond every position)."""
    return [lo - np.abs(o.A_array) @ o.motion_bound() if o.moving else lo
            for lo, o in zip(floors, task.obstacles)]


def _first_piece_count(task: Task, options: ProposedOptions) -> int:
    """The first layout's pieces: ``pieces`` or the ``auto`` count, at least one per waypoint segment."""
    n = int(options.pieces) if options.pieces != "auto" else av.auto_piece_count(task.y0, task.target.center)
    knots = av.motion_knots(task)
    return max(n, len(knots) + 1) if knots.size else n


def straight_line(task: Task, w_min: float, degree: int) -> tuple[np.ndarray, np.ndarray]:
    """The NLP's cold start ``(C, W)``: the centre on the line from ``y(0)`` to the target's
    centre, the width ``w_min``."""
    s = np.linspace(0.0, 1.0, degree + 1)
    y0 = np.array(task.y0)
    return y0[:, None] + (task.target.center - y0)[:, None] * s, np.full((task.m, degree + 1), w_min)


def _public(result: SynthesisResult, **extra) -> SynthesisResult:
    """The result with its tube carrying the stats (and ``extra`` avoidance entries)."""
    result = replace(result, avoidance=dict(result.avoidance, **extra))
    C, W = result.tube.center_points, result.tube.width_points
    return replace(result, tube=BernsteinTube(C, W, result.tube.t_c, stats=result.stats))


def _raise_failure(result: SynthesisResult, task: Task, rhs: np.ndarray) -> None:
    status, residuals, options = result.status, result.residuals, result.options
    if status in _TIMEOUT:
        raise SynthesisTimeout(
            f"proposed synthesis: IPOPT stopped at its time limit of {options.timeout_s:g} s "
            f"(synthesis.proposed.timeout_s) after {result.iterations} iterations, status {status}",
            status=status, stats=result.stats,
        )
    violated = result.violated
    what = ", ".join(f"{v} (by {residuals[v]:.3g})" for v in violated) or "none reported"
    hint = ""
    if "actuator" in violated or status in ("Infeasible_Problem_Detected", "Restoration_Failed"):
        tube = result.tube
        need = np.abs(np.diff(tube.center_points, axis=1)).max(axis=1) * options.degree / task.t_c
        hint = (f"; the actuator bound alpha*u_max - beta = {rhs.round(4).tolist()} "
                f"while the tube at the returned point needs cdot_max - wdot_min = "
                f"{(result.cdot_max - result.wdot_min).round(4).tolist()} (centre speed bound {need.round(4).tolist()})")
    relaxed = result.avoidance.get("relaxation")
    if relaxed is not None and not relaxed["success"]:
        hint += (f"; the subdivision form was not attempted: its relaxation, the sampled form at "
                 f"{relaxed['samples']} times, failed with IPOPT status {relaxed['status']}")
    raise SynthesisError(
        f"proposed synthesis failed: IPOPT status {status}; constraint groups violated at the returned point: {what}{hint}",
        status=status, violated=violated, stats=result.stats,
    )
