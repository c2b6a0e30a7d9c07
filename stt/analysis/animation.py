"""An animation of a run (a GIF written with Pillow, as matplotlib's ``PillowWriter`` writes one): the task of a planar log, its tube
box ``c(t) +- w(t)`` (or, for a controller log, its sampled ball tube, or no tube), the robot's
output and its trace, and every obstacle where it is at ``t`` (moving obstacles of
docs/design.md section 18). The still part (task, axes, legend) is rendered once and each
frame draws only what moves over it (blitting), at a layout solved once. It reads the log only: the task from its ``stt`` metadata, the tube
and the output from its topics ([`stt.logs.reader.read_log`][stt.logs.reader.read_log],
[`stt.logs.reader.read_sampled_tube`][stt.logs.reader.read_sampled_tube]).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402
from PIL import Image  # noqa: E402

from ..core.task import Task, task_from_config  # noqa: E402
from ..io.atomic import atomic_path  # noqa: E402

__all__ = ["animate_log", "frame_rows", "MAX_FRAMES"]

MAX_FRAMES = 2000
"""The most frames an animation may have (``t_c / step``), so a tiny step is refused, not rendered."""
_FPS = 10


def frame_rows(t: np.ndarray, step: float) -> np.ndarray:
    """Indices of the log rows nearest to ``0, step, 2 step, ...`` up to the last row (included)."""
    if not (np.isfinite(step) and step > 0):
        raise ValueError(f"--step: must be a positive number of seconds, got {step!r}")
    t = np.asarray(t, dtype=float)
    n = int(np.floor(t[-1] / step + 1e-9)) + 1
    if n > MAX_FRAMES:
        raise ValueError(f"--step: {step:g} s gives {n} frames over {t[-1]:g} s, more than {MAX_FRAMES}")
    rows = np.searchsorted(t, np.arange(n) * step - 1e-9)
    return np.unique(np.append(np.clip(rows, 0, len(t) - 1), len(t) - 1))


def _static(ax, task: Task) -> None:
    limits = task.workspace
    for box, color, name in ((task.start, "#B8E186", "S"), (task.target, "#FDD49E", "T")):
        ax.add_patch(Rectangle(box.lower, *(2 * box.half_width), facecolor=color, edgecolor="0.2", linewidth=0.7))
        ax.annotate(name, box.lower + 2 * box.half_width, xytext=(2, 2), textcoords="offset points", fontsize=9,
                    fontweight="bold")
    for obs in task.obstacles:
        if not obs.moving:
            verts = obs.vertices_2d(clip=limits)
            if len(verts):
                ax.add_patch(Polygon(verts, closed=True, facecolor="0.72", edgecolor="0.3", linewidth=0.7))
    if limits is not None:
        ax.set_xlim(limits.lower[0], limits.upper[0])
        ax.set_ylim(limits.lower[1], limits.upper[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(r"$y_1$ (m)")
    ax.set_ylabel(r"$y_2$ (m)")


def _frames(fig, ax, task: Task, log, rows: np.ndarray, ball=None):
    """The per-frame artists and the function that moves them to a log row."""
    has_box = bool(np.all(np.isfinite(log.c)) and np.all(np.isfinite(log.w)))
    box = ax.add_patch(Rectangle((0, 0), 1, 1, fill=True, facecolor="#0072B2", alpha=0.2, edgecolor="#0072B2",
                                 visible=has_box))
    disc = None if ball is None else ax.add_patch(Circle((0, 0), 1, fill=True, facecolor="#0072B2", alpha=0.2,
                                                         edgecolor="#0072B2", visible=False))
    (trace,) = ax.plot([], [], "-", color="#0072B2", linewidth=1.0)
    (robot,) = ax.plot([], [], "o", color="k", markersize=4)
    movers = [(obs, ax.add_patch(Polygon(np.zeros((3, 2)), closed=True, facecolor="#7F3C8D", alpha=0.5,
                                         edgecolor="0.3"))) for obs in task.obstacles if obs.moving]
    title = ax.set_title("", y=1.0)  # a fixed place: the auto one moves while the title is hidden (_render)
    tube = [box] if has_box else [disc] if ball is not None else []
    handles = [*tube, robot, *([movers[0][1]] if movers else [])]
    labels = [*(["tube box c(t) +- w(t)"] if has_box else ["ball |y - sigma(t)| < rho(t)"] if ball is not None else []),
              "robot y(t)", *(["obstacle at t"] if movers else [])]
    fig.legend(handles, labels, loc="outside lower center", ncols=len(handles), fontsize=7, frameon=False)

    def draw(k: int):
        row = rows[k]
        t = float(log.t[row])
        if has_box:
            lo, hi = log.lower[row, :2], log.upper[row, :2]
            box.set_xy(lo)
            box.set_width(hi[0] - lo[0])
            box.set_height(hi[1] - lo[1])
        if disc is not None:
            lo_t, hi_t = ball.span
            inside = lo_t <= t <= hi_t
            disc.set_visible(inside and float(ball.radius(t)) > 0)
            if inside:
                disc.set_center(tuple(ball.center(t)[:2]))
                disc.set_radius(max(float(ball.radius(t)), 0.0))
        trace.set_data(log.y[: row + 1, 0], log.y[: row + 1, 1])
        robot.set_data([log.y[row, 0]], [log.y[row, 1]])
        for obs, patch in movers:
            verts = obs.at(t / task.t_c).vertices_2d(clip=task.workspace)
            patch.set_xy(verts if len(verts) else np.zeros((3, 2)))
        title.set_text(f"t = {t:.2f} s")
        return [box, *([disc] if disc is not None else []), trace, robot, title, *(p for _, p in movers)]

    return draw


def animate_log(log, meta: dict, out, *, step: float = 0.1, ball=None) -> int:
    """Write the GIF of a planar run (``log``, ``meta`` as [`stt.logs.reader.read_log`][stt.logs.reader.read_log] returns
    them) to ``out``, a frame every ``step`` seconds at 10 frames per second; returns the number
    of frames. ``ball``: the log's [`SampledBallTube`][stt.core.tube.SampledBallTube], drawn where it is known. Written
    atomically; the same log and step give the same bytes."""
    task = task_from_config({"task": meta["task"]})
    if task.m != 2:
        raise ValueError(f"the animation draws a planar task (m = 2), the log's task has m = {task.m}")
    rows = frame_rows(log.t, step)
    fig = Figure(figsize=(4.0, 4.4), dpi=100, layout="constrained")
    ax = fig.add_subplot()
    _static(ax, task)
    draw = _frames(fig, ax, task, log, rows, ball)
    images = _render(fig, draw, len(rows))
    with atomic_path(out, suffix=".gif") as tmp:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=int(1000 / _FPS), loop=0)
    return len(rows)


def _render(fig: Figure, draw, n: int) -> list:
    """The ``n`` frames as images: the layout solved once (on the last frame, the longest trace;
    solved per frame it cost most of the render and moved the axes), the still part rendered
    once without the moving artists, and each frame those artists drawn over it."""
    canvas = FigureCanvasAgg(fig)
    moving = draw(n - 1)
    canvas.draw()
    fig.set_layout_engine("none")
    shown = [a.get_visible() for a in moving]
    for a in moving:
        a.set_visible(False)
    canvas.draw()
    still = canvas.copy_from_bbox(fig.bbox)
    for a, v in zip(moving, shown):
        a.set_visible(v)
    images = []
    for k in range(n):
        canvas.restore_region(still)
        for a in draw(k):
            fig.draw_artist(a)
        images.append(Image.frombuffer("RGBA", canvas.get_width_height(), bytes(canvas.buffer_rgba()), "raw", "RGBA", 0, 1))
    return images
