"""The steps of the workflow as plain functions: config dict in, files out.

Each Snakemake script and each ``stt`` CLI command is a thin call into one of these, so
the workflow and the command line run exactly the same code. ``cfg`` is a validated
config (:func:`stt.config.validate_config`) or the subset of it that a rule passes
through ``params:`` (the sections each function reads are named in its docstring).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any, Mapping

from .task import system_bounds_from_config, task_from_config

__all__ = ["synthesize", "verify", "simulate_to_log", "effort", "METHODS"]

METHODS = ("proposed", "das")


def synthesize(cfg: Mapping[str, Any], method: str, out) -> dict:
    """Synthesize a tube with ``method`` and write ``stt-tube/1`` JSON to ``out``.

    Reads ``task``, and for ``proposed`` also ``system``, ``controller.u_max`` and
    ``synthesis.proposed``; for ``das``, ``synthesis.das``. Raises
    :class:`stt.errors.SynthesisError` (nothing is written) when the task is infeasible.
    """
    task = task_from_config(cfg)
    if method == "proposed":
        from .synthesis import proposed_options_from_config, synthesize_proposed

        result = synthesize_proposed(
            task, system_bounds_from_config(cfg, task.m), proposed_options_from_config(cfg), u_max=cfg["controller"]["u_max"]
        )
        stats = result.stats
    elif method == "das":
        from .baseline import das_options_from_config, synthesize_das

        result = synthesize_das(task, das_options_from_config(cfg))
        stats = result.stats
    else:
        raise ValueError(f"methods: unknown method {method!r} (expected one of {', '.join(METHODS)})")
    # Wall-clock times go to the job log, not into the file: the same config must give
    # a byte-identical tube (and MCAP logs, which embed these stats).
    timings = {k: v for k, v in stats.items() if k.endswith("_time_s")}
    tube = replace(result.tube, stats={k: v for k, v in stats.items() if k not in timings})
    tube.save(out, extra={"task": task.to_dict()})
    return stats


def certificate_parameters(cfg: Mapping[str, Any], tube) -> dict:
    """``w_min`` for the width condition (the method's own lower bound) and the actuator numbers."""
    from .synthesis import proposed_options_from_config
    from .tube import MonomialBoundsTube

    task = task_from_config(cfg)
    options = proposed_options_from_config(cfg)
    bounds = system_bounds_from_config(cfg, task.m)
    if isinstance(tube, MonomialBoundsTube):
        w_min = float(cfg["synthesis"]["das"]["eta_min"]) / 2.0
    else:
        w_min = options.w_min
    return {
        "w_min": w_min,
        "u_max": list(map(float, cfg["controller"]["u_max"])),
        "alpha": bounds.alpha(options.alpha_mode).tolist(),
        "beta": bounds.beta().tolist(),
    }


def verify(cfg: Mapping[str, Any], tube_path, out):
    """All-t certificate of the tube at ``tube_path`` against the config's task; JSON to ``out``.

    Reads ``task``, ``system``, ``controller.u_max``, ``synthesis``. Returns the certificate.
    """
    from .certificate import certify, save_certificate
    from .tube import load_tube

    tube = load_tube(tube_path)
    task = task_from_config(cfg)
    cert = certify(tube, task, **certificate_parameters(cfg, tube))
    save_certificate(cert, out)
    return cert


def check_tube_for_task(tube, task, *, source) -> None:
    """Refuse a tube made for another ``t_c`` (the run and its log would disagree on it)."""
    import math

    if not math.isclose(tube.t_c, float(task.t_c), rel_tol=1e-12, abs_tol=0.0):
        raise ValueError(f"{source}: the tube's t_c = {tube.t_c} s differs from the config's task.t_c = {task.t_c} s")
    if tube.m != task.m:
        raise ValueError(f"{source}: the tube has {tube.m} axes, the config's task has {task.m}")


def simulate_to_log(cfg: Mapping[str, Any], tube_path, out, *, method: str, saturated: bool = False):
    """Track the tube with the PPC and write the MCAP log ``out``.

    Reads ``task``, ``controller``, ``simulation``. Returns the :class:`SimulationLog`.
    """
    from .mcaplog import write_log
    from .simulate import controller_from_config, simulate, simulation_options_from_config
    from .tube import load_tube

    tube = load_tube(tube_path)
    task = task_from_config(cfg)
    check_tube_for_task(tube, task, source=tube_path)
    controller = controller_from_config(cfg, task.m, saturated=saturated)
    log = simulate(tube, controller, simulation_options_from_config(cfg, task.m))
    write_log(
        out,
        log,
        method=method,
        task=task,
        tube=tube,
        config=dict(cfg),
        solver_stats=tube.stats,
        controller="saturated" if saturated else "unsaturated",
    )
    return log


def effort(log_paths: Mapping[str, Any], out_csv):
    """Effort table (:mod:`stt.effort`) of the logs ``{method: path}`` written to ``out_csv``."""
    from .effort import effort_table, write_effort_csv

    table = effort_table({k: str(Path(v)) for k, v in log_paths.items()})
    write_effort_csv(table, out_csv)
    return table


class logged:
    """Send a job's stdout and stderr (and any traceback) to its log file.

    ``with logged(snakemake.log[0]): ...`` in a workflow script.
    """

    def __init__(self, path):
        self.path = Path(path)

    def __enter__(self):
        import sys

        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "w")
        self._saved = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = self._file
        return self

    def __exit__(self, exc_type, exc, tb):
        import sys
        import traceback

        if exc is not None:
            if isinstance(exc, ValueError | RuntimeError):
                print(f"error: {exc}", file=self._file)
            else:
                traceback.print_exception(exc_type, exc, tb, file=self._file)
        sys.stdout, sys.stderr = self._saved
        self._file.close()
        return False
