"""Parameter sweeps, batched execution, the feasibility frontier and the claim-robustness study.

Not in the paper itself; these measure how its Section Comparison claim ("the proposed
tube keeps the unsaturated demand ``u = -K ln((1 + e) / (1 - e))`` below ``u_max``; the
Das et al. tube does not") depends on the numbers the paper fixes.

=================================  ==========================================================
paper                              here
=================================  ==========================================================
``u_max`` (Section Comparison,     a ``controller.u_max`` sweep; :func:`refine_frontier`: the
eq. stt_opt_actuator_constraints)  smallest ``u_max`` for which eq. ``stts_opt`` is feasible
``K = diag(1.5, 1.5)``             a ``controller.K`` sweep (the PPC gain)
``d_up`` (Assumption 2)            a disturbance sweep, ``system.d_up`` following the bound
degree 7 (Section Result)          a ``synthesis.proposed.degree`` sweep
"Z3 returns *a* feasible tube"     :func:`claim_robustness`: the baseline over degree x sample
(docs/design.md section 3)              step x Z3 seed against the paper run's proposed log
=================================  ==========================================================

**Sweep spec** (config section ``sweep``, see ``config/sweeps/*.yaml``): ``parameters`` maps a
dotted key into the config (``controller.u_max``, ``task.obstacles[0].upper``) to a list of
values; the grid is the product of the lists, in the order given (the last key varies
fastest). A number given for a per-axis key (a list in the config, or a vector in the
schema) is broadcast to every axis. ``set`` fixes keys for every point; ``follow`` makes a
key take the per-axis absolute value of another, applied last (``system.d_up`` follows a
disturbance bound, since ``d_up`` bounds ``|d|``). Each point's config is the base config
with these applied, validated by :func:`stt.config.validate_config` before any job runs.

**Batches.** A job processes ``batch_size`` points in one process, so imports and the
CasADi NLP build (:func:`stt.synthesis.synthesizer_for` caches it per structure) are paid
once per job, not per point. Per point it writes ``points/<id>/{tubes,certificates,logs}/
<method>.*`` and ``point.json`` (atomically, :mod:`stt.atomic`) and returns one row per
(point, method); an infeasible synthesis (:class:`stt.errors.SynthesisError`) is a row with
``feasible = False`` and the solver's message, not a failed job.

**Determinism.** ``summary.csv`` (and each batch CSV) holds no wall-clock time: rows in
grid order, then method order, floats as ``%.9g``, so equal configs give byte-identical
files; the times go to ``timings.csv``.

**Frontier** (:func:`refine_frontier`, ``frontier.json``): feasibility of eq. ``stts_opt`` is
monotone in ``u_max`` (the actuator constraint's right side ``alpha u_max - beta`` grows with
it), so the smallest feasible grid value is bisected against the largest infeasible one in
one process, every solve reusing the built NLP.

**Claim robustness** (:func:`claim_robustness`, part of the paper run): 1 - proposed / das
sums of squares and the "proposed within ``u_max``, das beyond it" flag per Z3 variant.
"""

from __future__ import annotations

import copy
import itertools
import json
import math
import re
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd

from .atomic import atomic_write_text
from .config import ConfigError, schema, validate_config

__all__ = [
    "SweepSpec",
    "FrontierSpec",
    "PlotSpec",
    "SweepPoint",
    "parse_key",
    "assign",
    "sweep_spec_from_config",
    "expand_sweep",
    "batches",
    "point_config",
    "metric_columns",
    "run_batch",
    "summarize",
    "frontier_groups",
    "refine_frontier",
    "plot_summary",
    "claim_robustness",
    "claim_robustness_summary",
    "check_claim_robustness",
    "write_csv",
]

_KEY = re.compile(r"^[A-Za-z_]\w*(\[\d+\])*(\.[A-Za-z_]\w*(\[\d+\])*)*$")
_PART = re.compile(r"([A-Za-z_]\w*)|\[(\d+)\]")
#: Top-level keys a sweep may not change: the sweep itself and what names the outputs.
_RESERVED = ("sweep", "run", "methods", "claim_robustness")
#: Config sections a point's results depend on (what goes into the point's params and logs).
POINT_SECTIONS = ("task", "system", "controller", "synthesis", "simulation")
FLOAT_FORMAT = "%.9g"


# ----------------------------------------------------------------------------- keys


def parse_key(key: str) -> tuple[str | int, ...]:
    """``"task.obstacles[0].upper"`` -> ``("task", "obstacles", 0, "upper")``."""
    if not isinstance(key, str) or not _KEY.match(key):
        raise ValueError(f"{key!r}: not a dotted config key (like controller.u_max or task.obstacles[0].upper)")
    return tuple(int(i) if i else name for name, i in _PART.findall(key))


def _get(cfg, parts):
    node = cfg
    for p in parts:
        if isinstance(p, int):
            if not isinstance(node, list) or p >= len(node):
                raise KeyError(p)
        elif not isinstance(node, dict) or p not in node:
            raise KeyError(p)
        node = node[p]
    return node


def _set(cfg: dict, parts, value, key: str) -> None:
    node = cfg
    for depth, p in enumerate(parts[:-1]):
        nxt = parts[depth + 1]
        if isinstance(p, int):
            if not isinstance(node, list) or p >= len(node):
                raise ValueError(f"{key}: index [{p}] is out of range")
        elif not isinstance(node, dict):
            raise ValueError(f"{key}: {p!r} is not inside a mapping")
        elif p not in node or node[p] is None:
            node[p] = [] if isinstance(nxt, int) else {}
        node = node[p]
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise ValueError(f"{key}: index [{last}] is out of range")
    elif not isinstance(node, dict):
        raise ValueError(f"{key}: {last!r} is not inside a mapping")
    node[last] = value


def _resolve(node: dict | None, root: dict) -> dict | None:
    while isinstance(node, dict) and "$ref" in node:
        node = root["definitions"][node["$ref"].rsplit("/", 1)[-1]]
    return node


def _schema_node(parts) -> dict | None:
    """The JSON-Schema node a key points to (``None`` if the schema has no such key)."""
    root = schema()
    node: dict | None = root
    for p in parts:
        node = _resolve(node, root)
        if node is None:
            return None
        if isinstance(p, int):
            node = node.get("items")
        else:
            props = node.get("properties", {})
            if p in props:
                node = props[p]
            elif isinstance(node.get("additionalProperties"), dict):
                node = node["additionalProperties"]
            else:
                return None
    return _resolve(node, root)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _is_vector_node(node: dict | None) -> bool:
    return bool(node) and node.get("type") == "array" and (node.get("items") or {}).get("type") == "number"


def _axes(cfg: Mapping) -> int:
    try:
        return len(cfg["task"]["start_set"]["lower"])
    except (KeyError, TypeError):
        return 2


def assign(cfg: dict, key: str, value) -> None:
    """Set ``key`` in ``cfg`` (in place) to a copy of ``value``, broadcasting a number to every axis.

    A number is broadcast when the key holds a list of numbers in ``cfg`` (to its length)
    or, when absent, when the schema says it is a per-axis vector (to the number of axes).
    """
    parts = parse_key(key)
    if parts[0] in _RESERVED:
        raise ValueError(f"{key}: {parts[0]!r} cannot be changed by a sweep")
    node = _schema_node(parts)
    if node is None:
        raise ValueError(f"{key}: not a key of the config schema")
    if _is_number(value):
        try:
            current = _get(cfg, parts)
        except KeyError:
            current = None
        if isinstance(current, list) and current and all(_is_number(v) for v in current):
            value = [value] * len(current)
        elif current is None and _is_vector_node(node):
            value = [value] * _axes(cfg)
    _set(cfg, parts, copy.deepcopy(value), key)


def _magnitude(value, key: str):
    if _is_number(value):
        return abs(value)
    if isinstance(value, list) and all(_is_number(v) for v in value):
        return [abs(v) for v in value]
    raise ValueError(f"{key}: expected a number or a list of numbers to follow, got {value!r}")


# ----------------------------------------------------------------------------- spec


@dataclass(frozen=True, kw_only=True)
class FrontierSpec:
    """Bisect the proposed synthesis' feasibility along ``parameter`` (infeasible below, feasible above)."""

    parameter: str
    lower: float = 0.05
    tol: float = 1e-3

    def __post_init__(self):
        if not (_is_number(self.lower) and math.isfinite(self.lower) and self.lower > 0):
            raise ValueError(f"sweep.frontier.lower: must be a positive number, got {self.lower!r}")
        if not (_is_number(self.tol) and math.isfinite(self.tol) and self.tol > 0):
            raise ValueError(f"sweep.frontier.tol: must be a positive number, got {self.tol!r}")


@dataclass(frozen=True, kw_only=True)
class PlotSpec:
    """Arguments of :func:`stt.plotting.sweep_plot`; empty ``x`` / ``ys`` take defaults."""

    x: str = ""
    ys: tuple[str, ...] = ()
    hue: str = "method"
    title: str = ""


@dataclass(frozen=True, kw_only=True)
class SweepSpec:
    """A sweep (config section ``sweep``): the grid, what every point shares, how it runs."""

    name: str
    parameters: tuple[tuple[str, tuple], ...]
    fixed: tuple[tuple[str, Any], ...] = ()
    follow: tuple[tuple[str, str], ...] = ()
    methods: tuple[str, ...] = ("proposed", "das")
    batch_size: int = 8
    frontier: FrontierSpec | None = None
    plot: PlotSpec = PlotSpec()

    def __post_init__(self):
        if not (isinstance(self.name, str) and re.match(r"^[A-Za-z0-9_.-]+$", self.name)):
            raise ValueError(f"sweep.name: letters, digits, '_', '.', '-' only, got {self.name!r}")
        if not self.parameters:
            raise ValueError("sweep.parameters: at least one parameter is needed")
        for key, values in self.parameters:
            parse_key(key)
            if not values:
                raise ValueError(f"sweep.parameters.{key}: the list of values is empty")
        for key in (*(k for k, _ in self.fixed), *(k for k, _ in self.follow), *(s for _, s in self.follow)):
            parse_key(key)
        if not (isinstance(self.batch_size, int) and not isinstance(self.batch_size, bool) and self.batch_size >= 1):
            raise ValueError(f"sweep.batch_size: must be an integer >= 1, got {self.batch_size!r}")
        bad = [m for m in self.methods if m not in ("proposed", "das")]
        if bad or not self.methods:
            raise ValueError(f"sweep.methods: expected a non-empty subset of proposed, das, got {list(self.methods)}")
        if self.frontier is not None:
            if self.frontier.parameter not in dict(self.parameters):
                raise ValueError(f"sweep.frontier.parameter: {self.frontier.parameter!r} is not one of sweep.parameters")
            if "proposed" not in self.methods:
                raise ValueError("sweep.frontier: the frontier is the proposed synthesis', so sweep.methods must include proposed")

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.parameters)

    @property
    def labels(self) -> dict[str, str]:
        """Short column names: the shortest unique trailing part of each key (``u_max``, ``K``)."""
        tokens = {k: k.split(".") for k in self.keys}
        out = {}
        for k, tok in tokens.items():
            for n in range(1, len(tok) + 1):
                cand = ".".join(tok[-n:])
                if all(".".join(o[-n:]) != cand for j, o in tokens.items() if j != k):
                    out[k] = cand
                    break
            else:
                out[k] = k
        return out

    @property
    def size(self) -> int:
        return math.prod(len(v) for _, v in self.parameters)


def sweep_spec_from_config(config: Mapping[str, Any]) -> SweepSpec:
    """Build :class:`SweepSpec` from ``config["sweep"]`` (the one conversion point)."""
    s = config.get("sweep")
    if not isinstance(s, Mapping):
        raise ValueError("sweep: the config has no sweep section")
    frontier = s.get("frontier")
    plot = s.get("plot") or {}
    try:
        return SweepSpec(
            name=s.get("name"),
            parameters=tuple((k, tuple(v)) for k, v in (s.get("parameters") or {}).items()),
            fixed=tuple((s.get("set") or {}).items()),
            follow=tuple((s.get("follow") or {}).items()),
            methods=tuple(s.get("methods") or config.get("methods") or ("proposed", "das")),
            batch_size=s.get("batch_size", 8),
            frontier=FrontierSpec(**frontier) if frontier else None,
            plot=PlotSpec(x=plot.get("x", ""), ys=tuple(plot.get("ys", ())), hue=plot.get("hue", "method"),
                          title=plot.get("title", "")),
        )
    except TypeError as exc:
        raise ValueError(f"sweep: {exc}") from None


# ----------------------------------------------------------------------------- points


@dataclass(frozen=True, kw_only=True)
class SweepPoint:
    """One grid point: its position, id, the parameter values as given and its validated config."""

    index: int
    id: str
    values: tuple[tuple[str, Any], ...]
    columns: dict
    config: dict

    def to_params(self) -> dict:
        """The plain dict a Snakemake rule passes to its script through ``params:``."""
        return {"index": self.index, "id": self.id, "values": [list(v) for v in self.values],
                "columns": dict(self.columns), "config": self.config}

    @classmethod
    def from_params(cls, d: Mapping[str, Any]) -> "SweepPoint":
        return cls(index=int(d["index"]), id=str(d["id"]), values=tuple((k, v) for k, v in d["values"]),
                   columns=dict(d["columns"]), config=dict(d["config"]))


def _uniform(value):
    """A scalar for a scalar or an all-equal list (a broadcast value), else ``None``."""
    if isinstance(value, list) and value and all(not isinstance(v, (list, dict)) for v in value):
        return value[0] if all(v == value[0] for v in value) else None
    if not isinstance(value, (list, dict)):
        return value
    return None


def _column_layout(spec: SweepSpec) -> dict[str, list[str]]:
    """Per key, its summary columns: one (scalars or broadcast lists), one per axis, or JSON text."""
    out = {}
    for key, values in spec.parameters:
        label = spec.labels[key]
        if all(_uniform(v) is not None for v in values):
            out[key] = [label]
        elif all(isinstance(v, list) and len(v) == len(values[0]) and all(_is_number(x) for x in v) for v in values):
            out[key] = [f"{label}[{i}]" for i in range(len(values[0]))]
        else:
            out[key] = [label]
    return out


def _columns_of(spec: SweepSpec, layout, values) -> dict:
    cols = {}
    for key, value in values:
        names = layout[key]
        if len(names) > 1:
            cols.update(dict(zip(names, value)))
        else:
            u = _uniform(value)
            cols[names[0]] = u if u is not None else json.dumps(value, sort_keys=True)
    return cols


def _slug(value) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:.10g}"
    if isinstance(value, list):
        return "x".join(_slug(v) for v in value)
    return str(value)


def _point_id(index: int, width: int, columns: Mapping[str, Any]) -> str:
    slug = ",".join(f"{k}={_slug(v)}" for k, v in columns.items())
    slug = re.sub(r"[^A-Za-z0-9_.,=+\-\[\]]", "_", slug)[:120]
    return f"{index:0{width}d}-{slug}"


def point_config(base: Mapping[str, Any], spec: SweepSpec, values) -> dict:
    """``base`` with ``spec.fixed``, then ``values`` (pairs key, value), then ``spec.follow`` applied."""
    cfg = copy.deepcopy(dict(base))
    cfg.pop("sweep", None)
    for key, value in (*spec.fixed, *values):
        assign(cfg, key, value)
    for target, source in spec.follow:
        try:
            src = _get(cfg, parse_key(source))
        except KeyError:
            raise ValueError(f"sweep.follow.{target}: the key it follows, {source}, is not set") from None
        assign(cfg, target, _magnitude(src, f"sweep.follow.{target}"))
    return cfg


def expand_sweep(config: Mapping[str, Any]) -> tuple[SweepSpec, list[SweepPoint]]:
    """The spec and every grid point of ``config["sweep"]``, each point validated.

    Raises :class:`stt.config.ConfigError` naming the sweep, the point and the key.
    """
    try:
        spec = sweep_spec_from_config(config)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    for section, pairs in (("parameters", spec.parameters), ("set", spec.fixed)):
        for key, _ in pairs:
            try:
                parts = parse_key(key)
                if parts[0] in _RESERVED:
                    raise ValueError(f"{parts[0]!r} cannot be changed by a sweep")
                if _schema_node(parts) is None:
                    raise ValueError("not a key of the config schema")
            except ValueError as exc:
                raise ConfigError(f"sweep {spec.name}: sweep.{section}.{key}: {str(exc).removeprefix(key + ': ')}") from None
    layout = _column_layout(spec)
    width = max(3, len(str(spec.size - 1)))
    points = []
    for index, combo in enumerate(itertools.product(*(v for _, v in spec.parameters))):
        values = tuple(zip(spec.keys, combo))
        columns = _columns_of(spec, layout, values)
        pid = _point_id(index, width, columns)
        where = f"sweep {spec.name}, point {pid}"
        try:
            cfg = point_config(config, spec, values)
        except ValueError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        cfg = validate_config(cfg, source=where)
        sub = {name: cfg[name] for name in POINT_SECTIONS}
        points.append(SweepPoint(index=index, id=pid, values=values, columns=columns, config=_canonical(sub)))
    _check_plot(spec, layout, _axes(config))
    return spec, points


def _canonical(obj):
    if isinstance(obj, dict):
        return {k: _canonical(obj[k]) for k in sorted(obj)}
    if isinstance(obj, list):
        return [_canonical(v) for v in obj]
    return obj


def batches(points: Sequence[SweepPoint], batch_size: int) -> list[list[SweepPoint]]:
    """Consecutive runs of ``batch_size`` points (the last may be shorter), in grid order."""
    return [list(points[i: i + batch_size]) for i in range(0, len(points), batch_size)]


def metric_columns(m: int = 2) -> list[str]:
    """The result columns of a (point, method) row, after the point and parameter columns."""
    return (["method", "feasible", "status", "certificate_passed"]
            + [f"u{i + 1}_peak" for i in range(m)] + [f"u{i + 1}_sum_sq" for i in range(m)]
            + [f"u{i + 1}_int_sq_dt" for i in range(m)] + ["peak_over_u_max", "tube_exit", "message"])


TIMING_COLUMNS = ["point", "method", "batch", "solver_built", "synthesis_build_s", "synthesis_solve_s",
                  "certify_s", "simulate_s", "total_s"]


def _check_plot(spec: SweepSpec, layout, m: int) -> None:
    known = [c for names in layout.values() for c in names] + metric_columns(m)
    p = spec.plot
    for where, col in (("x", p.x), *(("ys", y) for y in p.ys)):
        if col and col not in known:
            raise ConfigError(f"sweep {spec.name}: sweep.plot.{where}: no column {col!r} (columns: {', '.join(known)})")
    if p.hue != "method" and p.hue not in known:
        raise ConfigError(f"sweep {spec.name}: sweep.plot.hue: no column {p.hue!r}")


# ----------------------------------------------------------------------------- one point


def write_csv(table: pd.DataFrame, path) -> None:
    """CSV with fixed float formatting and ``\\n`` line ends (equal numbers, equal bytes)."""
    atomic_write_text(path, table.to_csv(index=False, float_format=FLOAT_FORMAT, lineterminator="\n"))


def _log_effort(log, m: int) -> dict:
    """Peak ``|u_i|``, ``sum_k u_i^2`` and ``int u_i^2 dt`` of a run, as :mod:`stt.effort` computes
    them from its MCAP log (times quantized to the log's integer nanoseconds)."""
    from .effort import effort_rows

    t = np.array([round(v * 1e9) for v in np.asarray(log.t).tolist()], dtype=np.int64) / 1e9
    frame = pd.DataFrame({"t": t, **{f"u{i + 1}": log.u[:, i] for i in range(m)}})
    out = {}
    for row in effort_rows(frame, method="", status=log.status):
        i = row["input"]
        empty = row["samples"] == 0
        out[f"{i}_peak"] = None if empty else max(abs(row["u_min"]), abs(row["u_max"]))
        out[f"{i}_sum_sq"] = None if empty else row["sum_sq"]
        out[f"{i}_int_sq_dt"] = None if empty else row["int_sq_dt"]
    return out


def _point_files(point_dir: Path, method: str) -> dict[str, Path]:
    return {"tube": point_dir / "tubes" / f"{method}.json",
            "certificate": point_dir / "certificates" / f"{method}.json",
            "log": point_dir / "logs" / f"{method}.mcap"}


def _run_method(cfg: dict, method: str, point_dir: Path, built: set) -> tuple[dict, dict]:
    """Synthesize, certify, simulate (unsaturated PPC) and log one method at one point."""
    from .errors import SynthesisError
    from .pipeline import simulate_to_log, synthesize, verify

    m = _axes(cfg)
    files = _point_files(point_dir, method)
    row: dict[str, Any] = {"method": method}
    timing: dict[str, Any] = {"method": method, "solver_built": False, "synthesis_build_s": 0.0}
    t0 = time.perf_counter()
    if method == "proposed":
        from .synthesis import ProposedSynthesizer, proposed_options_from_config
        from .task import task_from_config

        structure = tuple(ProposedSynthesizer.structure_of(task_from_config(cfg), proposed_options_from_config(cfg)).values())
        timing["solver_built"] = structure not in built
        built.add(structure)
    try:
        stats = synthesize(cfg, method, files["tube"])
    except SynthesisError as exc:
        for path in files.values():  # no stale result of an earlier run may survive
            path.unlink(missing_ok=True)
        stats = exc.stats
        row.update(feasible=False, status=exc.status or "failed", certificate_passed=None, tube_exit=None,
                   message=str(exc).replace("\n", " "))
        row.update({f"u{i + 1}_{k}": None for k in ("peak", "sum_sq", "int_sq_dt") for i in range(m)})
        row["peak_over_u_max"] = None
        timing.update(synthesis_solve_s=float(stats.get("solve_time_s", time.perf_counter() - t0)),
                      certify_s=0.0, simulate_s=0.0)
        if timing["solver_built"]:
            timing["synthesis_build_s"] = float(stats.get("build_time_s", 0.0))
        timing["total_s"] = time.perf_counter() - t0
        return row, timing
    t1 = time.perf_counter()
    cert = verify(cfg, files["tube"], files["certificate"])
    t2 = time.perf_counter()
    sim_cfg = _canonical({k: cfg[k] for k in ("task", "controller", "simulation")})
    log = simulate_to_log(sim_cfg, files["tube"], files["log"], method=method)
    t3 = time.perf_counter()
    effort = _log_effort(log, m)
    peaks = [effort[f"u{i + 1}_peak"] for i in range(m)]
    u_max = cfg["controller"]["u_max"]
    row.update(feasible=True, status=str(stats.get("status", "")), certificate_passed=bool(cert.passed),
               tube_exit=log.status == "tube_exit", message="")
    row.update(effort)
    row["peak_over_u_max"] = None if None in peaks else max(p / u for p, u in zip(peaks, u_max))
    timing.update(synthesis_solve_s=float(stats.get("solve_time_s", 0.0)), certify_s=t2 - t1, simulate_s=t3 - t2,
                  total_s=t3 - t0)
    if timing["solver_built"]:
        timing["synthesis_build_s"] = float(stats.get("build_time_s", 0.0))
    return row, timing


def run_batch(points: Sequence[SweepPoint | Mapping], *, methods: Sequence[str], points_dir, out_csv=None,
              timings_csv=None, batch: str = "") -> tuple[pd.DataFrame, pd.DataFrame]:
    """Run every (point, method) of a batch in this process; write per-point files and the batch CSVs.

    Returns ``(rows, timings)``: ``rows`` has the point id, its parameter columns and
    :func:`metric_columns`; ``timings`` the wall-clock times (:data:`TIMING_COLUMNS`).
    """
    pts = [p if isinstance(p, SweepPoint) else SweepPoint.from_params(p) for p in points]
    if not pts:
        raise ValueError("run_batch: no points")
    root = Path(points_dir)
    built: set = set()
    rows, timings = [], []
    for p in sorted(pts, key=lambda q: q.index):
        point_dir = root / p.id
        summary = {}
        for method in methods:
            row, timing = _run_method(p.config, method, point_dir, built)
            rows.append({"point": p.id, **p.columns, **row})
            timings.append({"point": p.id, "batch": batch, **timing})
            summary[method] = {k: row[k] for k in ("feasible", "status", "certificate_passed", "tube_exit", "message")}
        doc = {"format": "stt-sweep-point/1", "id": p.id, "index": p.index,
               "parameters": {k: v for k, v in p.values}, "methods": summary, "config": p.config}
        atomic_write_text(point_dir / "point.json", json.dumps(doc, indent=2, sort_keys=True, allow_nan=False) + "\n")
    m = _axes(pts[0].config)
    columns = ["point", *pts[0].columns, *metric_columns(m)]
    table = pd.DataFrame(rows, columns=columns)
    times = pd.DataFrame(timings, columns=TIMING_COLUMNS)
    if out_csv is not None:
        write_csv(table, out_csv)
    if timings_csv is not None:
        write_csv(times, timings_csv)
    return table, times


# ----------------------------------------------------------------------------- summary


def summarize(batch_csvs: Sequence, timing_csvs: Sequence, *, summary_csv, timings_csv, points_dir=None) -> pd.DataFrame:
    """Concatenate the batch CSVs (given in batch order) into ``summary.csv`` and ``timings.csv``.

    The cells are copied as text, so the summary is byte-identical whenever the batches
    are. With ``points_dir``, every feasible row's tube, certificate and log must exist.
    """
    read = lambda p: pd.read_csv(p, dtype=str, keep_default_na=False)  # noqa: E731
    table = pd.concat([read(p) for p in batch_csvs], ignore_index=True)
    times = pd.concat([read(p) for p in timing_csvs], ignore_index=True)
    if points_dir is not None:
        missing = [str(f) for r in table.itertuples(index=False) if r.feasible == "True"
                   for f in _point_files(Path(points_dir) / r.point, r.method).values() if not f.is_file()]
        if missing:
            raise FileNotFoundError(f"per-point outputs are missing (rerun with --forcerun sweep_batch): {missing[:5]}")
    atomic_write_text(summary_csv, table.to_csv(index=False, lineterminator="\n"))
    atomic_write_text(timings_csv, times.to_csv(index=False, lineterminator="\n"))
    return table


def plot_summary(summary: pd.DataFrame, spec_plot: Mapping[str, Any], *, default_x: str, name: str, out_png, out_pdf) -> None:
    """:func:`stt.plotting.sweep_plot` of a summary; a ``hue`` other than ``method`` becomes
    ``"<hue>=<value>"`` series (prefixed by the method when there are several)."""
    from .plotting import sweep_plot

    x = spec_plot.get("x") or default_x
    m = sum(1 for c in summary.columns if re.fullmatch(r"u\d+_peak", c))
    ys = list(spec_plot.get("ys") or [*(f"u{i + 1}_peak" for i in range(m)), *(f"u{i + 1}_sum_sq" for i in range(m))])
    hue = spec_plot.get("hue") or "method"
    data = summary.copy()
    if hue != "method":
        several = data["method"].nunique() > 1
        data["series"] = [(f"{mt}, " if several else "") + f"{hue}={_slug(v)}" for mt, v in zip(data["method"], data[hue])]
        hue = "series"
    sweep_plot(data, x=x, ys=ys, hue=hue, out_png=out_png, out_pdf=out_pdf, title=spec_plot.get("title") or f"sweep {name}")


# ----------------------------------------------------------------------------- frontier


def frontier_groups(spec: SweepSpec, points: Sequence[SweepPoint]) -> list[dict]:
    """Points grouped by the values of the parameters other than the frontier's, for ``params:``."""
    if spec.frontier is None:
        return []
    key = spec.frontier.parameter
    label = spec.labels[key]
    groups: dict[str, dict] = {}
    for p in points:
        if label not in p.columns or not _is_number(p.columns[label]):
            raise ConfigError(f"sweep {spec.name}: sweep.frontier.parameter: {key} must take numbers (one per point, "
                              "broadcast to every axis)")
        fixed = {c: v for c, v in p.columns.items() if c != label}
        g = groups.setdefault(json.dumps(fixed, sort_keys=True), {"fixed": fixed, "grid": []})
        g["grid"].append({"id": p.id, "value": p.columns[label], "config": p.config})
    return list(groups.values())


def _proposed_feasible(cfg: dict) -> tuple[bool, str]:
    from .errors import SynthesisError
    from .synthesis import proposed_options_from_config, synthesize_proposed
    from .task import system_bounds_from_config, task_from_config

    task = task_from_config(cfg)
    try:
        r = synthesize_proposed(task, system_bounds_from_config(cfg, task.m), proposed_options_from_config(cfg),
                                u_max=cfg["controller"]["u_max"])
    except SynthesisError as exc:
        return False, exc.status or "failed"
    return True, r.status


def refine_frontier(frontier: Mapping[str, Any], groups: Sequence[Mapping], summary: pd.DataFrame, *,
                    follow: Sequence = ()) -> dict:
    """Smallest feasible grid value per group, refined by bisection to ``frontier["tol"]``.

    The bracket is (largest infeasible grid value below the smallest feasible one, or
    ``frontier["lower"]`` when there is none, which is then solved; smallest feasible grid
    value). Every bisection solve reuses the NLP built for the first one (same structure).
    Monotonicity (infeasible below the frontier, feasible above) is assumed; grid values
    that contradict it are listed under ``non_monotone``.
    """
    key, tol, lower = frontier["parameter"], float(frontier["tol"]), float(frontier["lower"])
    spec = SweepSpec(name="frontier", parameters=((key, (0.0,)),), follow=tuple(tuple(f) for f in follow))
    feasible_at = {r.point: r.feasible in (True, "True") for r in summary[summary["method"] == "proposed"].itertuples()}
    out_groups = []
    for g in groups:
        grid = sorted(g["grid"], key=lambda e: e["value"])
        ok = [(e["value"], feasible_at[e["id"]]) for e in grid]
        first = next((v for v, f in ok if f), None)
        entry: dict[str, Any] = {"fixed": g["fixed"], "grid": [{"value": v, "feasible": f} for v, f in ok],
                                 "grid_smallest_feasible": first,
                                 "non_monotone": [v for v, f in ok if first is not None and v > first and not f]}
        steps = []
        template = grid[0]["config"]

        def solve(v, _template=template, _steps=steps):
            cfg = validate_config(point_config(_template, spec, ((key, v),)), source=f"frontier at {key} = {v}")
            feasible, status = _proposed_feasible(cfg)
            _steps.append({"value": v, "feasible": feasible, "status": status})
            return feasible

        if first is None:
            entry.update(status="no_feasible_grid_value", lower=ok[-1][0], upper=None, frontier=None)
        else:
            below = [v for v, f in ok if v < first and not f]
            lo = max(below) if below else None
            if lo is None and lower < first:
                lo = lower if not solve(lower) else None
            if lo is None:
                entry.update(status="feasible_at_lower_bracket", lower=None, upper=min(lower, first), frontier=min(lower, first))
            else:
                hi = first
                while hi - lo > tol:
                    mid = 0.5 * (lo + hi)
                    if solve(mid):
                        hi = mid
                    else:
                        lo = mid
                entry.update(status="bracketed", lower=lo, upper=hi, frontier=hi)
        entry["bisection"] = steps
        out_groups.append(entry)
    doc = {"format": "stt-sweep-frontier/1", "parameter": key, "method": "proposed", "tol": tol,
           "groups": out_groups}
    if len(out_groups) == 1:
        doc["frontier"] = out_groups[0]["frontier"]
    return doc


# ----------------------------------------------------------------------------- claim robustness


CLAIM_COLUMNS = ["degree", "sample_dt", "seed", "feasible", "status", "certificate_passed", "das_status",
                 "das_u1_peak", "das_u2_peak", "das_u1_sum_sq", "das_u2_sum_sq", "reduction_total",
                 "reduction_u1", "reduction_u2", "proposed_under_das_over", "message"]


def check_claim_robustness(config: Mapping[str, Any]) -> None:
    """Each sample step of ``claim_robustness`` must fit in ``t_c`` (raises :class:`ConfigError`)."""
    t_c = float(config["task"]["t_c"])
    for i, dt in enumerate(config["claim_robustness"]["sample_dts"]):
        if dt > t_c:
            raise ConfigError(f"claim_robustness.sample_dts[{i}]: {dt} exceeds task.t_c = {t_c}")


def _proposed_effort(log_path, m: int) -> dict:
    from .effort import effort_table

    table = effort_table({"proposed": str(log_path)})
    out = {}
    for r in table.itertuples(index=False):
        out[f"{r.input}_peak"] = max(abs(r.u_min), abs(r.u_max))
        out[f"{r.input}_sum_sq"] = r.sum_sq
    out["status"] = str(table["status"].iloc[0]) if len(table) else "empty"
    return out


def claim_robustness(cfg: Mapping[str, Any], proposed_log, *, degrees: Sequence[int], sample_dts: Sequence[float],
                     seeds: Sequence[int]) -> tuple[pd.DataFrame, dict]:
    """The Das et al. baseline over ``degrees x sample_dts x seeds`` against the proposed log.

    Each variant is synthesized with Z3 (``synthesis.das`` of ``cfg`` with degree, sample
    step and seed replaced), certified for all ``t`` and tracked by the unsaturated PPC of
    Section Comparison with ``cfg``'s controller and simulation. Per variant:
    ``reduction_* = 1 - proposed sum_sq / das sum_sq`` (total: summed over the inputs),
    only for a das run that completed; ``proposed_under_das_over`` = the proposed peak is
    within ``u_max`` on every axis and the das peak exceeds it on some axis (left empty
    when the das run left its tube before any sample showed an exceedance: then the
    unsaturated demand is not measured). Returns ``(table, proposed effort)``; rows sorted
    by degree, sample step, seed.
    """
    from .baseline import das_options_from_config, synthesize_das
    from .certificate import certify
    from .errors import SynthesisError
    from .pipeline import certificate_parameters
    from .simulate import controller_from_config, simulate, simulation_options_from_config
    from .task import task_from_config

    task = task_from_config(cfg)
    m = task.m
    if m != 2:
        raise ValueError(f"claim_robustness: the table has columns for two inputs, the task has {m} outputs")
    u_max = [float(u) for u in cfg["controller"]["u_max"]]
    proposed = _proposed_effort(proposed_log, m)
    p_peaks = [proposed[f"u{i + 1}_peak"] for i in range(m)]
    p_sq = [proposed[f"u{i + 1}_sum_sq"] for i in range(m)]
    proposed_under = proposed["status"] == "completed" and all(p <= u for p, u in zip(p_peaks, u_max))
    controller = controller_from_config(cfg, m, saturated=False)
    sim_options = simulation_options_from_config(cfg, m)
    base = das_options_from_config(cfg)
    rows = []
    for degree, dt, seed in itertools.product(sorted(degrees), sorted(sample_dts), sorted(seeds)):
        row: dict[str, Any] = {"degree": degree, "sample_dt": dt, "seed": seed, "message": ""}
        options = replace(base, degree=int(degree), sample_dt=float(dt), seed=int(seed))
        try:
            result = synthesize_das(task, options)
        except SynthesisError as exc:
            row.update(feasible=False, status=exc.status or "failed", message=str(exc).replace("\n", " "))
            rows.append(row)
            continue
        variant = copy.deepcopy(dict(cfg))
        variant["synthesis"]["das"].update(degree=int(degree), sample_dt=float(dt), seed=int(seed))
        cert = certify(result.tube, task, **certificate_parameters(variant, result.tube))
        log = simulate(result.tube, controller, sim_options)
        effort = _log_effort(log, m)
        peaks = [effort[f"u{i + 1}_peak"] for i in range(m)]
        sq = [effort[f"u{i + 1}_sum_sq"] for i in range(m)]
        completed = log.status == "completed"
        row.update(feasible=True, status=result.status, certificate_passed=bool(cert.passed), das_status=log.status)
        row.update({f"das_u{i + 1}_peak": peaks[i] for i in range(m)})
        if completed:
            row.update({f"das_u{i + 1}_sum_sq": sq[i] for i in range(m)})
            row["reduction_total"] = 1.0 - sum(p_sq) / sum(sq)
            row.update({f"reduction_u{i + 1}": 1.0 - p_sq[i] / sq[i] for i in range(m)})
        das_over = any(p is not None and p > u for p, u in zip(peaks, u_max))
        if completed or das_over:
            row["proposed_under_das_over"] = bool(proposed_under and das_over)
        else:
            row["message"] = f"das run left its tube at t = {log.events[0]['t']:g} s before exceeding u_max"
        rows.append(row)
    table = pd.DataFrame(rows, columns=CLAIM_COLUMNS)
    proposed_doc = {"u_max": u_max, "status": proposed["status"], "under_u_max": proposed_under,
                    **{f"u{i + 1}_peak": p_peaks[i] for i in range(m)}, **{f"u{i + 1}_sum_sq": p_sq[i] for i in range(m)}}
    return table, proposed_doc


def _g9(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else float(f"{v:.9g}")


def claim_robustness_summary(table: pd.DataFrame, proposed: Mapping[str, Any], *, grid: Mapping[str, Any],
                             paper_das: Mapping[str, Any] | None = None) -> dict:
    """Median, min and max of the total reduction (over completed das runs) and how many variants
    show ``proposed_under_das_over``, out of the feasible ones; JSON-ready (no NaN)."""
    feasible = table[table["feasible"] == True]  # noqa: E712
    completed = feasible[feasible["das_status"] == "completed"]
    red = completed["reduction_total"].astype(float)
    flag = feasible["proposed_under_das_over"]
    doc = {
        "format": "stt-claim-robustness/1",
        "grid": {k: list(v) for k, v in grid.items()},
        "n_variants": int(len(table)),
        "n_feasible": int(len(feasible)),
        "n_infeasible": int(len(table) - len(feasible)),
        "n_das_completed": int(len(completed)),
        "n_das_tube_exit": int((feasible["das_status"] == "tube_exit").sum()),
        "n_das_certified": int((feasible["certificate_passed"] == True).sum()),  # noqa: E712
        "reduction_total": {"median": _g9(red.median()) if len(red) else None, "min": _g9(red.min()) if len(red) else None,
                            "max": _g9(red.max()) if len(red) else None, "n": int(len(red)),
                            "n_negative": int((red < 0).sum())},
        "proposed_under_das_over": {"count": int((flag == True).sum()), "out_of_feasible": int(len(feasible)),  # noqa: E712
                                    "undetermined": int(flag.isna().sum())},
        "proposed": {k: (_g9(v) if _is_number(v) else v) for k, v in proposed.items() if k != "u_max"},
        "u_max": list(proposed["u_max"]),
    }
    if paper_das is not None:
        hit = table[(table["degree"] == paper_das["degree"]) & (table["sample_dt"] == paper_das["sample_dt"])
                    & (table["seed"] == paper_das["seed"])]
        doc["paper_variant"] = {**{k: paper_das[k] for k in ("degree", "sample_dt", "seed")},
                                "in_grid": bool(len(hit)),
                                "reduction_total": _g9(hit["reduction_total"].iloc[0]) if len(hit) else None}
    return doc
