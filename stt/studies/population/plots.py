"""Figures of a population study (matplotlib, Agg; files in, files out, nothing re-run).

* [`reduction_cdf`][stt.studies.population.plots.reduction_cdf] -- the empirical CDF of the effort reduction
  ``1 - sum_sq(proposed) / sum_sq(das)`` over environments (claim C3), one panel per
  alpha mode, one curve per baseline variant, the paper's "about 50 %" and our 40 % marked;
* [`peak_histograms`][stt.studies.population.plots.peak_histograms] -- ``max_i peak |u_i| / u_max,i`` of the unsaturated PPC per
  method (claims C1, C2), the runs that left their tube hollow and hatched, the limit at 1;
* [`gallery`][stt.studies.population.plots.gallery] -- the environments that break a claim worst: obstacles, ``S``, ``T``,
  the tubes' footprints, the trajectories (read back from the MCAP logs) and tube (and,
  for N >= 2, funnel) exits as hollow markers in the run's colour; a 3-D task in its three
  plane projections, as Fig. 1 draws it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch, Polygon, Rectangle  # noqa: E402

from ...analysis.plotting import STYLE, _draw_moving, _footprint_mask, _obstacle_shadow, _project_box, _save  # noqa: E402
from ...core.task import task_from_config
from ...core.tube import load_tube
from ...methods.registry import style as method_style
from .methods import BASELINE, SUBJECT

__all__ = ["reduction_cdf", "peak_histograms", "gallery"]


def _color(name: str) -> str:
    """The colour the run's method declares (stt.methods.style), dark grey for none."""
    shown = method_style(name)
    return shown[1] if shown else "#333333"


def reduction_cdf(reductions: Mapping[str, Mapping[str, Sequence[float]]], *, out_png, out_pdf, title: str) -> None:
    """``reductions[alpha mode][das variant]`` = per-environment total reductions (fractions)."""
    modes = list(reductions)
    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=(3.4 * max(1, len(modes)), 3.5), layout="constrained")
        axes = fig.subplots(1, max(1, len(modes)), squeeze=False, sharey=True)[0]
        every = np.concatenate([np.asarray(v, dtype=float) for r in reductions.values() for v in r.values()] or [np.zeros(0)])
        lo = min(30.0, 100 * float(every.min())) - 3 if every.size else 0.0
        hi = max(55.0, 100 * float(every.max())) + 3 if every.size else 100.0
        for ax, mode in zip(axes, modes):
            ax.set_xlim(lo, hi)
            for variant, values in reductions[mode].items():
                x = np.sort(np.asarray(values, dtype=float))
                if x.size:
                    # Extended to the right edge so the last step to 1 is visible.
                    ax.step(np.append(100 * x, hi), np.append(np.arange(1, x.size + 1) / x.size, 1.0), where="post",
                            color=_color(variant), label=f"vs {variant} (n = {x.size})")
            ax.axvline(50, color="0.3", linestyle=":", linewidth=0.8, label="paper: about 50 %")
            ax.axvline(40, color="0.3", linestyle="--", linewidth=0.8, label="C3 reads it as >= 40 %")
            ax.set_xlabel("effort reduction, total sum of $u^2$ (%)")
            ax.set_title(mode, fontsize=9)
            if any(len(v) for v in reductions[mode].values()):
                ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.22), ncols=2, fontsize=7)
            else:  # no environment compared (every tube infeasible or left): say so
                ax.text(0.5, 0.5, "no environment compared", ha="center", va="center", transform=ax.transAxes,
                        fontsize=8)
            ax.set_ylim(0, 1.02)
        axes[0].set_ylabel("share of environments")
        fig.suptitle(title, fontsize=9)
        _save(fig, out_pdf=out_pdf, out_png=out_png)


def _left(table: pd.DataFrame) -> pd.Series:
    """Rows whose unsaturated run left its tube (or funnel): ``sim_status`` is not ``completed``."""
    return table["sim_status"].astype(str).isin(tuple(_EXIT_MARKERS))


def peak_histograms(table: pd.DataFrame, *, out_png, out_pdf, title: str) -> None:
    """One panel per method: histogram of the unsaturated peak ``|u| / u_max`` (feasible runs),
    the runs that stayed in their tube filled, those that left it stacked on top, hollow and
    hatched (their peak is the one before the exit); the limit at 1."""
    methods = list(dict.fromkeys(table["method"]))
    cols = 3
    rows = int(np.ceil(len(methods) / cols))
    feas = table[table["feasible"].astype(str) == "True"]
    peaks = feas["peak_over_u_max"].astype(float)
    hi = max(2.0, float(np.nanmax(peaks)) if len(peaks) else 2.0)
    bins = np.linspace(0.0, hi * 1.02, 41)
    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=(7.0, 2.1 * rows + 0.7), layout="constrained")
        axes = fig.subplots(rows, cols, squeeze=False).ravel()
        for k, (ax, m) in enumerate(zip(axes, methods)):
            mine = feas[feas["method"] == m]
            left = _left(mine).to_numpy()
            v = mine["peak_over_u_max"].astype(float)
            stayed, gone = v[~left].dropna(), v[left].dropna()
            n_all = int((table["method"] == m).sum())
            below, _ = np.histogram(stayed, bins=bins)
            ax.hist(stayed, bins=bins, color=_color(m), alpha=0.85)
            ax.hist(gone, bins=bins, bottom=below, facecolor="white", edgecolor=_color(m), hatch="////", linewidth=0.6)
            if v.dropna().empty:  # every synthesis infeasible: say so rather than draw an empty axis
                ax.text(0.5, 0.5, "no feasible tube", ha="center", va="center", transform=ax.transAxes, fontsize=8)
                ax.set_yticks([])
            ax.axvline(1.0, color="red", linewidth=0.9)
            over = int((v.dropna() > 1.0).sum())
            ax.set_title(f"{m}\n{over} of {v.notna().sum()} above u_max, {len(gone)} left the tube, "
                         f"{n_all - len(mine)} infeasible", fontsize=7)
            ax.set_xlabel(r"peak $|u_i| / u_{max,i}$ (unsaturated)")
            if k % cols == 0:
                ax.set_ylabel("environments")
        for ax in axes[len(methods):]:
            ax.set_visible(False)
        handles = [Patch(facecolor="0.55", edgecolor="0.3"), Patch(facecolor="white", edgecolor="0.3", hatch="////"),
                   Line2D([], [], color="red", linewidth=0.9)]  # fmt: skip
        labels = ["run stayed in its tube", "run left its tube (peak before the exit)", r"$u_{max}$ (ratio 1)"]
        fig.legend(handles, labels, loc="outside lower center", ncols=3, fontsize=7)
        fig.suptitle(title, fontsize=9)
        _save(fig, out_pdf=out_pdf, out_png=out_png)


#: The planes a gallery row shows, by the number of outputs: the plane itself, or the three
#: projections of a 3-D task (obstacles as their shadows, as in Fig. 1).
_PLANES = {2: ((0, 1),), 3: ((0, 1), (0, 2), (1, 2))}
#: A run's exit: a hollow marker in the run's colour at its last sample.
_EXIT_MARKERS = {"tube_exit": "o", "funnel_exit": "s"}


def _runs(env_dir: Path, methods: Sequence[str], saturated: bool) -> tuple[dict, dict]:
    """The environment's tubes (``None``: infeasible) and logs (``(method, line style)`` -> log)."""
    from ...logs.writer import read_log

    tubes, logs = {}, {}
    for m in methods:
        path = env_dir / "tubes" / f"{m}.json"
        tubes[m] = load_tube(path) if path.is_file() else None
        for name, style in ((m, "-"), *(((f"{m}-saturated", "--"),) if saturated else ())):
            if tubes[m] is not None and (env_dir / "logs" / f"{name}.mcap").is_file():
                logs[(m, style)] = read_log(env_dir / "logs" / f"{name}.mcap")[0]
    return tubes, logs


def _panel(ax, env_dir: Path, methods: Sequence[str], *, saturated: bool, title: str,
           plane: tuple[int, int] = (0, 1)) -> set[str]:
    """One environment on the plane of output axes ``plane`` (limits holding every tube and run,
    the workspace's edge drawn when one leaves it); returns the kinds of exit drawn (and
    ``workspace_edge`` when the edge is)."""
    import yaml

    from ...analysis.plotting import _plane_limits

    task = task_from_config(yaml.safe_load((env_dir / "config.yaml").read_text()))
    tubes, logs = _runs(env_dir, methods, saturated)
    full = _plane_limits(task, {m: tb for m, tb in tubes.items() if tb is not None}, {str(k): v for k, v in logs.items()})
    lim, (a, b), exits = _project_box(full, plane), plane, set()
    for obs in task.obstacles:
        verts = _obstacle_shadow(obs, plane, full) if not obs.moving else []
        if len(verts):
            ax.add_patch(Polygon(verts, closed=True, facecolor="0.72", edgecolor="0.3", linewidth=0.6))
    _draw_moving(ax, task, {}, {}, plane, full)  # moving obstacles at 0, t_c/4, ..., t_c
    for box, color in ((task.start, "#B8E186"), (task.target, "#FDD49E")):
        shadow = _project_box(box, plane)
        ax.add_patch(Rectangle(shadow.lower, *(2 * shadow.half_width), facecolor=color, edgecolor="0.2", linewidth=0.6))
    edge = task.workspace is not None and full is not task.workspace
    if edge:
        ws = _project_box(task.workspace, plane)
        ax.add_patch(Rectangle(ws.lower, *(2 * ws.half_width), fill=False, edgecolor="0.15", linestyle="-.", linewidth=0.7))
    xs = np.arange(lim.lower[0], lim.upper[0] + 0.02, 0.02)
    ys = np.arange(lim.lower[1], lim.upper[1] + 0.02, 0.02)
    for k, (m, tube) in enumerate(tubes.items()):
        if tube is None:
            ax.text(0.03, 0.97 - 0.09 * k, f"{m}: infeasible", transform=ax.transAxes, fontsize=6.5, color=_color(m),
                    va="top", bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8})  # fmt: skip
            continue
        mask = _footprint_mask(tube, xs, ys, plane).astype(float)
        ax.contourf(xs, ys, mask, levels=[0.5, 1.5], colors=[_color(m)], alpha=0.18)
        ax.contour(xs, ys, mask, levels=[0.5], colors=[_color(m)], linewidths=0.5)
    for (m, style), log in logs.items():
        ax.plot(log.y[:, a], log.y[:, b], style, color=_color(m), linewidth=0.8)
        if str(log.status) in _EXIT_MARKERS:
            exits.add(str(log.status))
            ax.plot(log.y[-1, a], log.y[-1, b], _EXIT_MARKERS[str(log.status)], markerfacecolor="none",
                    markeredgecolor=_color(m), markeredgewidth=1.1, markersize=6, zorder=6)
    if edge:
        exits.add("workspace_edge")
    ax.set_xlim(lim.lower[0], lim.upper[0])
    ax.set_ylim(lim.lower[1], lim.upper[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_title(title, fontsize=6.5)
    ax.tick_params(labelsize=6)
    ax.set_xlabel(rf"$y_{a + 1}$ (m)", fontsize=6.5, labelpad=1)
    ax.set_ylabel(rf"$y_{b + 1}$ (m)", fontsize=6.5, labelpad=1)
    return exits


def _outputs(envs_dir, worst: Sequence[Mapping[str, str]]) -> int:
    """The number of outputs of the gallery's environments (2 when it has none)."""
    import yaml

    if not worst:
        return 2
    cfg = yaml.safe_load((Path(envs_dir) / worst[0]["env"] / "config.yaml").read_text())
    return len(cfg["task"]["y0"])


def gallery(claim: str, worst: Sequence[Mapping[str, str]], *, envs_dir, out_png, out_pdf, description: str,
            tubes: Sequence[str] = (SUBJECT, BASELINE), saturated: bool = False) -> None:
    """Up to six environments that break ``claim`` worst (``worst``: dicts with ``env`` and ``why``):
    three per row for a planar task, one per row in its three plane projections for a 3-D one. It
    draws the ``tubes`` of those methods, and the saturated run too when ``saturated`` (the claim
    says which: [`PopulationClaim`][stt.studies.population.claims.PopulationClaim])."""
    methods = tuple(tubes)
    planes = _PLANES.get(_outputs(envs_dir, worst))
    if planes is None:
        raise ValueError(f"gallery: drawn for 2 or 3 outputs, the population has {_outputs(envs_dir, worst)}")
    n = max(1, len(worst))
    cols = 3
    rows = int(np.ceil(n / cols)) if len(planes) == 1 else n
    with matplotlib.rc_context(STYLE):
        height = 2.5 * rows + 0.6 if len(planes) == 1 else 2.0 * rows + 0.7
        fig = Figure(figsize=(7.0, height), layout="constrained")
        if len(planes) == 1:
            axes = fig.subplots(rows, cols, squeeze=False).ravel()
            titles = [f"{w['env']}: {w['why']}" for w in worst]
        else:  # one row per environment, its caption above the row's three projections
            rows_ = fig.subfigures(rows, 1, squeeze=False).ravel()
            axes = np.concatenate([sub.subplots(1, cols, squeeze=False).ravel() for sub in rows_])
            for sub, w in zip(rows_, worst):
                sub.suptitle(f"{w['env']}: {w['why']}", fontsize=7)
            titles = [f"y{a + 1}-y{b + 1}" for _ in worst for a, b in planes]
        if not worst:
            axes[0].text(0.5, 0.5, f"no environment breaks {claim}", ha="center", va="center", transform=axes[0].transAxes)
            axes[0].set_axis_off()
        exits: set[str] = set()
        panels = [(w, plane) for w in worst for plane in planes]
        for ax, (w, plane), title in zip(axes, panels, titles if len(planes) > 1 else
                                         [t for t in titles for _ in planes]):
            exits |= _panel(ax, Path(envs_dir) / w["env"], methods, saturated=saturated, title=title, plane=plane)
        for ax in axes[max(1, len(panels)):]:
            ax.set_visible(False)
        handles = [Patch(facecolor=_color(m), alpha=0.35, edgecolor=_color(m)) for m in methods]
        labels = [f"{m} tube, unsaturated PPC" for m in methods]
        if saturated:
            handles.append(Line2D([], [], color=_color(SUBJECT), linestyle="--"))
            labels.append("saturated PPC, config's disturbance")
        exit_style = {"markerfacecolor": "none", "markeredgecolor": "0.2", "linestyle": "none", "markersize": 6}
        handles.append(Line2D([], [], marker=_EXIT_MARKERS["tube_exit"], **exit_style))
        labels.append("tube exit (in the run's colour)")
        if "funnel_exit" in exits:
            handles.append(Line2D([], [], marker=_EXIT_MARKERS["funnel_exit"], **exit_style))
            labels.append("funnel exit")
        if "workspace_edge" in exits:
            handles.append(Patch(fill=False, edgecolor="0.15", linestyle="-.", linewidth=0.7))
            labels.append("workspace edge")
        fig.legend(handles, labels, loc="outside lower center", ncols=len(handles), fontsize=7)
        fig.suptitle(f"{claim} broken worst: {description}", fontsize=9)
        _save(fig, out_pdf=out_pdf, out_png=out_png)
