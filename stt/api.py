"""The public Python API: load a scenario, synthesize, certify, simulate, tabulate.

For readers who script rather than run the workflow; the ``stt`` command line and every
workflow script call exactly these functions. Each returns its result object and, with
``out=``, also writes the file the workflow writes (atomically)::

    import stt
    scenario = stt.load_scenario("config/config.yaml")
    result = stt.synthesize(scenario, method="proposed")
    certificate = stt.certify(scenario, result)
    log = stt.simulate(scenario, result)

Options are keyword-only. Certifying and simulating import no solver: what the
certificate needs from a method (its width bound and actuator reading) comes with the
result, or from the tube file's ``method`` block ([`stt.methods`][stt.methods]).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, Mapping

from . import methods
from .analysis.effort import effort_csv_text, effort_table
from .analysis.report import table_tex
from .certificate.all_t import certify as certify_tube
from .certificate.all_t import save_certificate
from .certificate.verdicts import dense_check
from .config.layers import load_layers
from .config.overrides import apply
from .config.scenario import Scenario
from .config.validate import validate_config
from .core.actuator import DEFAULT_E_BAR
from .core.errors import SynthesisError
from .core.reach_avoid import TaskMonitor, outcome
from .core.task import as_axis_vector
from .core.tube import SampledBallTube
from .core.tube import load_tube as read
from .io.atomic import atomic_path, atomic_write_text, check_outputs
from .io.inputs import distinct_inputs
from .io.jsonsafe import json_safe
from .methods import MethodResult
from .tracking.simulator import simulate as run
from .tracking.simulator import simulate_feedback

__all__ = ["load_scenario", "synthesize", "certify", "simulate", "tabulate", "load_tube", "diagnose", "u_max_warnings",
           "run_controller", "log_label", "CONTROL_RUN_FORMAT"]

#: The ``format`` of a controller method's run file when ``stt control --out`` ends in ``.json``
#: (any other name is an MCAP log).
CONTROL_RUN_FORMAT = "stt-control-run/1"


def load_scenario(source, *, overrides: Mapping[str, Any] | None = None) -> Scenario:
    """A [`Scenario`][stt.config.scenario.Scenario] from a YAML file, a list of YAML layers (later wins,
    over the paper's defaults when partial: [`stt.config.layers`][stt.config.layers]) or a mapping, validated first
    (``overrides``: ``{dotted key: value}``, applied before validation; the CLI's ``--set``)."""

    if isinstance(source, Mapping):
        return Scenario.from_config(validate_config(apply(source, overrides or {})))
    paths = [source] if isinstance(source, (str, Path)) else list(source)
    return replace(Scenario.from_config(load_layers(paths, overrides=overrides)), source=str(paths[-1]),
                   sources=tuple(str(p) for p in paths))


def _check_out(out, scenario: Scenario | None = None, *inputs) -> None:
    """The command line's output rule ([`stt.io.atomic.check_outputs`][stt.io.atomic.check_outputs]): ``out`` may not be
    a directory, a device, the scenario's config file or an input file."""

    if out is None:
        return
    named = {f"input {i + 1}": p for i, p in enumerate(inputs) if isinstance(p, (str, Path))}
    if scenario is not None:
        named.update({f"config {i + 1}": p for i, p in enumerate(scenario.sources or (scenario.source,))})
    check_outputs({"out": out}, named)


def _method_block(name: str, scenario: Scenario) -> dict:
    method = methods.get(name)
    block = {"name": name, **method.certificate_reading(scenario.options_for(name))}
    if methods.replaced_by(name) is not None:
        block["replaced_by"] = methods.replaced_by(name)
    return block


#: The keys of a tube file's ``method`` block; ``replaced_by`` only for a built-in a plugin replaced.
BLOCK_KEYS = ("name", "w_min", "alpha_mode", "replaced_by")
ALPHA_MODES = ("paper", "conservative", "sound")  # stt.core.actuator.ALPHA_MODES


def check_method_block(block, *, tube, where: str) -> dict | None:
    """A tube file's ``method`` block, validated like the rest of the tube: a registered
    ``name`` whose tubes are of this tube's kind, a positive finite ``w_min``, an
    ``alpha_mode`` of ``ALPHA_MODES``; ``None`` when the file has none."""
    if block is None:
        return None
    if not isinstance(block, dict):
        raise ValueError(f"{where}: method: expected a mapping (name, w_min, alpha_mode), got {type(block).__name__}")
    for key in block:
        if key not in BLOCK_KEYS:
            raise ValueError(f"{where}: method.{key}: unknown key (allowed: {', '.join(BLOCK_KEYS)})")
    for key in BLOCK_KEYS[:3]:
        if key not in block:
            raise ValueError(f"{where}: method.{key}: required key is missing")
    name, w_min, mode = block["name"], block["w_min"], block["alpha_mode"]
    if not isinstance(name, str):
        raise ValueError(f"{where}: method.name: expected a method name, got {json.dumps(name)}")
    try:
        impl = methods.get(name)
    except methods.UnknownMethod as exc:
        raise ValueError(f"{where}: method.name: {exc}") from None
    if isinstance(w_min, bool) or not isinstance(w_min, (int, float)) or not (math.isfinite(w_min) and w_min > 0):
        raise ValueError(f"{where}: method.w_min: must be a positive number (m), got {json.dumps(w_min)}")
    if mode not in ALPHA_MODES:
        raise ValueError(f"{where}: method.alpha_mode: expected one of {', '.join(ALPHA_MODES)}, got {json.dumps(mode)}")
    if not isinstance(block.get("replaced_by", ""), str):
        raise ValueError(f"{where}: method.replaced_by: expected a module name")
    kind = getattr(impl, "tube_kind", None)
    if kind is not None and kind != tube.to_dict()["kind"]:
        raise ValueError(f"{where}: method.name: {name!r} makes {kind} tubes, this one is {tube.to_dict()['kind']}")
    return block


def synthesize(scenario: Scenario, *, method: str, out=None) -> MethodResult:
    """Synthesize a tube with the registered ``method``; with ``out``, write ``stt-tube/1`` JSON.

    Raises [`stt.core.errors.SynthesisError`][stt.core.errors.SynthesisError] (nothing is written) when the task is infeasible;
    for a method that can explain its failures (one with ``diagnose``, as ``proposed``) its ``diagnosis`` holds the lines of [`diagnose`][stt.api.diagnose].
    The returned stats keep the wall-clock times; the file does not, so the same config
    gives a byte-identical tube.
    """

    impl = methods.get(method)
    _check_out(out, scenario)
    try:
        result = impl.synthesize(scenario)
    except SynthesisError as exc:
        if hasattr(impl, "diagnose") and not exc.diagnosis:
            exc.diagnosis = tuple(impl.diagnose(scenario))
        raise
    stats = dict(result.stats)
    timings = {k: v for k, v in stats.items() if k.endswith("_time_s")}
    tube = replace(result.tube, stats={k: v for k, v in stats.items() if k not in timings})
    block = _method_block(method, scenario)
    if out is not None:
        tube.save(out, extra={"task": scenario.task.to_dict(), "method": block})
    return MethodResult(tube=tube, stats=stats, method=block)


def diagnose(scenario: Scenario, *, method: str | None = None) -> list[str]:
    """Why a synthesis finds no tube for the scenario, in its terms (the method's own ``diagnose``;
    the proposed method's: [`stt.methods.proposed.diagnosis`][stt.methods.proposed.diagnosis]): one line per failed check,
    naming the key to change and a value that would pass it, or why no check fails.
    ``synthesize`` attaches them to its ``SynthesisError`` as ``diagnosis``. ``method``: a method
    with ``diagnose`` (default: the first registered one, ``proposed``)."""

    method = method if method is not None else next(m for m in methods.names() if hasattr(methods.get(m), "diagnose"))
    return methods.get(method).diagnose(scenario)


def load_tube(path) -> MethodResult:
    """A tube file as a [`MethodResult`][stt.methods.MethodResult]: the tube, its stats and its
    ``method`` block (``None`` for a tube file written elsewhere; a malformed one is
    refused, [`check_method_block`][stt.api.check_method_block])."""

    tube = read(path)
    block = check_method_block(json.loads(Path(path).read_text()).get("method"), tube=tube, where=str(path))
    return MethodResult(tube=tube, stats=dict(tube.stats), method=block)


def _as_result(tube) -> MethodResult:
    return tube if isinstance(tube, MethodResult) else load_tube(tube)


def certify(scenario: Scenario, tube, *, method: str | None = None, out=None):
    """All-t certificate ([`stt.certificate.all_t.certify`][stt.certificate.all_t.certify]) of ``tube`` (a result of
    [`synthesize`][stt.api.synthesize] or a tube file) against the scenario's task, bounds and ``u_max``,
    with the width bound and ``alpha`` reading of the tube's method (its ``method`` block),
    and for an N-th order cascade the conditions of stages 2..N; with ``out``, JSON.

    ``method`` names the method whose reading (from the scenario's options) certifies a
    tube that has no block, e.g. one written by hand or the paper's published tube; for a
    tube that has one it must agree with it.
    """

    _check_out(out, scenario, tube)
    record = _as_result(tube)
    where = tube if not isinstance(tube, MethodResult) else "the tube"
    block = record.method
    has_block = isinstance(block, dict) and {"name", "w_min", "alpha_mode"} <= set(block)
    if method is not None:
        if has_block and block["name"] != method:
            raise ValueError(f"{where}: its method block says {block['name']!r}, not {method!r}")
        if not has_block:
            block = _method_block(method, scenario)
    elif not has_block:
        raise ValueError(f"{where}: no method block (name, w_min, alpha_mode) to certify with; name the method "
                         f"whose width bound and actuator reading apply (--method, one of {', '.join(methods.names())})")
    bounds = scenario.require("bounds")
    mode = block["alpha_mode"]
    sound = _sound_inputs(scenario) if mode == "sound" else None
    stages = None if scenario.stage_limits is None else (scenario.controller_for(saturated=True), scenario.stage_limits,
                                                          mode, float(scenario.config["simulation"]["control_period"])
                                                          if sound is not None else 0.0)
    alpha = bounds.alpha(mode).tolist() if sound is None else [0.0] * scenario.task.m
    cert = certify_tube(record.tube, scenario.task, w_min=float(block["w_min"]), u_max=list(scenario.require("u_max")),
                        alpha=alpha, beta=bounds.beta().tolist(), stages=stages, sound=sound)
    if out is not None:
        save_certificate(cert, out)
    return cert


def _sound_inputs(scenario: Scenario) -> dict:
    """What the certificate's own check of the sound actuator reading reads: the saturated
    law's gains, ``e_bar``, the control period and the input-gain bounds."""

    ctrl, sim, bounds = scenario.config.get("controller") or {}, scenario.config.get("simulation") or {}, scenario.bounds
    if "K" not in ctrl or "control_period" not in sim:
        raise ValueError("a tube of alpha_mode sound is certified against controller.K and simulation.control_period, "
                         "absent from this config")
    m = scenario.task.m
    cascade = scenario.stage_limits is not None  # stage 1's input is the state x_2: not held
    return {"K": list(as_axis_vector(ctrl["K"], "controller.K", m)),
            "e_bar": list(as_axis_vector(ctrl.get("e_bar", DEFAULT_E_BAR), "controller.e_bar", m)),
            "hold_s": 0.0 if cascade else float(sim["control_period"]), "g_low": list(bounds.g_low),
            "g_up": list(bounds.g_up), "g_off": list(bounds.g_off)}


def _check_tube_for_task(tube, task, *, source) -> None:
    """Refuse a tube made for another ``t_c`` or output dimension (the run and its log would
    disagree with the task)."""
    import math

    if not math.isclose(tube.t_c, float(task.t_c), rel_tol=1e-12, abs_tol=0.0):
        raise ValueError(f"{source}: the tube's t_c = {tube.t_c} s differs from the config's task.t_c = {task.t_c} s")
    if tube.m != task.m:
        raise ValueError(f"{source}: the tube has {tube.m} axes, the config's task has {task.m}")


def simulate(scenario: Scenario, tube, *, saturated: bool = False, method: str | None = None, out=None,
             record_warnings: bool = False):
    """Track ``tube`` (a result or a tube file) with the PPC on the scenario's system model;
    with ``out``, write the MCAP log (labelled ``method``, default the tube's method).
    Returns the [`SimulationLog`][stt.tracking.records.SimulationLog].

    ``record_warnings`` (``stt simulate`` sets it) keeps [`u_max_warnings`][stt.api.u_max_warnings] in the log's
    metadata; the workflow leaves it off, so its logs keep the bytes of the paper run."""

    _check_out(out, scenario, tube)
    record = _as_result(tube)
    the_tube = record.tube
    _check_tube_for_task(the_tube, scenario.task, source="the tube" if isinstance(tube, MethodResult) else tube)
    log = run(the_tube, scenario.controller_for(saturated=saturated), scenario.require("simulation"),
              system=scenario.require("system"))
    if out is not None:
        from .logs.writer import write_log

        write_log(out, log, method=method or _label(record, tube), task=scenario.task, tube=the_tube,
                  config=dict(scenario.config), solver_stats=the_tube.stats,
                  controller="saturated" if saturated else "unsaturated",
                  replaced_by=(record.method or {}).get("replaced_by"),
                  warnings=u_max_warnings(log, scenario.require("u_max")) if record_warnings else ())
    return log


def log_label(tube) -> str:
    """The label of a log of ``tube`` when none is given, the one rule of the API and the CLI: the
    name in its ``method`` block (a result of [`synthesize`][stt.api.synthesize] or a tube file that
    names its method), else the tube file's stem (``"tube"`` for a result without one)."""
    return _label(_as_result(tube), tube)


def _label(record: MethodResult, tube) -> str:
    name = (record.method or {}).get("name")
    if name:
        return str(name)
    return "tube" if isinstance(tube, MethodResult) else Path(tube).stem


def run_controller(scenario: Scenario, *, method: str, saturated: bool = False, out=None, online_times: bool = True):
    """Run the controller method ``method`` (``stt.methods.CONTROLLERS``) on the scenario's
    robot under ``simulation.disturbance``, every RK4 step judged against the task
    ([`stt.core.reach_avoid`][stt.core.reach_avoid]); ``saturated`` clips its input to ``u_max``. Returns
    ``(run, outcome)``: the [`ControlRun`][stt.tracking.records.ControlRun] and the task status (``completed`` when the
    task is met).

    With ``out``, write the run: an MCAP log ([`stt.logs.writer.write_control_log`][stt.logs.writer.write_control_log], the tube
    logs' channels, the real-time tube as a [`SampledBallTube`][stt.core.tube.SampledBallTube] on ``/tube/ball``, dense
    checks in the record), or, for a name ending in ``.json``, the ``stt-control-run/1`` JSON of
    earlier versions. Online seconds per step and the set-up time are wall-clock, the only
    figures that differ between equal runs: ``online_times=False`` leaves them out, and equal
    runs then write byte-identical files."""
    import numpy as np

    _check_out(out, scenario)
    impl = methods.get_controller(method)
    law = impl.controller(scenario)
    u_max = np.asarray(scenario.require("u_max"), dtype=float)
    run = simulate_feedback(law, scenario.require("simulation"), scenario.task.t_c, system=scenario.require("system"),
                            monitor=TaskMonitor(scenario.task), u_max=u_max if saturated else None)
    status = outcome(scenario.task, run.status, run.y_end)
    if out is None:
        return run, status
    ball = _sampled_tube(law)
    if str(out).lower().endswith(".json"):
        _write_control_json(out, run, law, method=method, saturated=saturated, status=status, online_times=online_times)
        return run, status
    from .logs.writer import write_control_log

    system = scenario.require("system")
    y = np.asarray(system.output(np.asarray(run.x, dtype=float)), dtype=float).reshape(len(run.t), scenario.task.m)
    write_control_log(out, run, y=y, method=method, status=status, task=scenario.task, config=dict(scenario.config),
                      options=json_safe(asdict(impl.options(scenario))), saturated=saturated, ball=ball,
                      checks=_ball_checks(run, ball, y), warnings=u_max_warnings(run, u_max),
                      online_times=online_times, setup_s=float(law.setup_s))
    return run, status


def _sampled_tube(law) -> SampledBallTube | None:
    """The tube a controller law computed online (its ``trace``: time, centre, radius; the
    real-time tube of ``realtime_stt``) as a [`SampledBallTube`][stt.core.tube.SampledBallTube]; ``None`` for a law that
    keeps none or a run stopped before its first step."""
    trace = getattr(law, "trace", None)
    if not trace or not trace.get("t"):
        return None
    return SampledBallTube(trace["t"], trace["center"], trace["radius"])


def _ball_checks(run, ball: SampledBallTube | None, y) -> dict:
    """The dense checks of a run's sampled ball tube ([`stt.certificate.verdicts.dense_check`][stt.certificate.verdicts.dense_check]:
    held where checked, never ``proved``): ``in_tube``, the least ``rho - |y - sigma|`` over the
    control steps (and the output where the run stopped), and ``tube_clearance``, the least
    distance of the ball from every obstacle (distance minus radius) over the control steps,
    as the law measured it (``counts.tube_clearance_min_m``). Empty without a ball."""
    import numpy as np

    if ball is None:
        return {}
    times, outputs = list(run.t), list(np.asarray(y, dtype=float))
    stopped = run.stop_t is not None and ball.span[0] <= run.stop_t <= ball.span[1]
    if stopped:
        times.append(run.stop_t)
        outputs.append(np.asarray(run.y_end, dtype=float))
    checks = {}
    if times:
        tt = np.asarray(times, dtype=float)
        margin = ball.radius(tt) - np.linalg.norm(np.asarray(outputs) - ball.center(tt).T, axis=1)
        k = int(np.argmin(margin))
        where = f"{len(run.t)} control steps" + (f" and the stop at {run.stop_t:.4g} s" if stopped else "")
        checks["in_tube"] = dense_check(
            float(margin[k]), float(tt[k]), f"the output inside the ball |y - sigma| < rho at the {where} of this "
            "run (least rho - |y - sigma|); nothing between them, nor for another run", samples=int(tt.size)).to_dict()
    clearance = run.counts.get("tube_clearance_min_m")
    if clearance is not None:
        checks["tube_clearance"] = dense_check(
            float(clearance), None, "the ball clear of every obstacle at each control step of this run (least "
            "distance minus radius); nothing between them, nor for another run", samples=int(ball.t.size)).to_dict()
    return checks


def _write_control_json(out, run, law, *, method, saturated, status, online_times) -> None:
    """The ``stt-control-run/1`` JSON of a controller run (``out`` ending in ``.json``)."""
    import numpy as np

    doc = {"format": CONTROL_RUN_FORMAT, "method": method, "saturated": saturated, "status": status,
           "run_status": run.status, "stop_t": run.stop_t, "counts": run.counts, "setup_s": law.setup_s,
           "t": run.t.tolist(), "x": run.x.tolist(), "u": run.u.tolist(), "online_s": run.online_s.tolist(),
           "y_end": np.asarray(run.y_end).tolist()}
    if not online_times:
        del doc["setup_s"], doc["online_s"]
    if getattr(law, "trace", None):
        doc["tube"] = law.trace  # a tube computed online (realtime_stt): time, centre, radius
    atomic_write_text(out, json.dumps(json_safe(doc), indent=1, allow_nan=False) + "\n")


def u_max_warnings(log, u_max) -> list[dict]:
    """Where the run's input left the actuator limit, ``max_t |u_i(t)| > u_max_i``, one entry
    per axis (``kind``, ``axis`` from 0, ``max_abs_u``, ``u_max``, ``t`` of the peak); empty
    when the run stays within ``u_max``. The run itself is not refused: the tube's claim that
    ``u_max`` suffices is what fails (``stt simulate`` warns on stderr)."""
    import numpy as np

    u = np.abs(np.asarray(log.u, dtype=float))
    if u.size == 0:
        return []
    out = []
    for i, limit in enumerate(u_max):
        k = int(np.argmax(u[:, i]))
        if u[k, i] > float(limit):
            out.append({"kind": "u_max_exceeded", "axis": i, "max_abs_u": float(u[k, i]), "u_max": float(limit),
                        "t": float(log.t[k])})
    return out


def tabulate(logs: Mapping[str, Any], *, csv=None, tex=None):
    """The effort table ([`stt.analysis.effort`][stt.analysis.effort]) of the MCAP logs ``{label: path}``; with ``csv``
    and ``tex``, also the CSV and the paper's LaTeX table (columns in the order of
    ``logs``), all or nothing: both are computed before the first is written. A log given
    twice (under two labels, or as a link) is refused. Returns the DataFrame."""
    import contextlib


    distinct_inputs({f"log {k}": v for k, v in logs.items()})
    check_outputs({"csv": csv, "tex": tex}, {f"log {k}": v for k, v in logs.items()})
    table = effort_table({k: str(Path(v)) for k, v in logs.items()})
    texts = {}
    if csv is not None:
        texts[csv] = effort_csv_text(table)
    if tex is not None:
        texts[tex] = table_tex(table, methods=list(logs))
    with contextlib.ExitStack() as stack:
        for path, text in texts.items():
            stack.enter_context(atomic_path(path)).write_text(text, encoding="utf-8")
    return table
