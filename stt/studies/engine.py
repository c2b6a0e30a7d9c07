"""The study engine shared by sweeps and populations (docs/design.md section 11): a grid of
items cut into batches, a *trial* per (item, method) and the batch CSVs stacked into a summary.

A trial is what every study does to one method on one config: synthesize (``stt.synthesize``),
certify (``stt.certify``) and run the unsaturated PPC of Section Comparison with its MCAP log
(``stt.simulate``), then read the effort off the log. The studies differ only in the rows
they make of it (a sweep's point columns, a population's environment columns and its
robustness runs), so they keep that and hand the rest here.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import pandas as pd

from ..analysis.effort import effort_of, peaks
from ..api import certify, simulate, synthesize
from ..config.overrides import subset
from ..config.scenario import SIMULATION_KEYS, Scenario
from ..core.errors import SynthesisError
from ..io.atomic import atomic_write_text, stacked_csv, write_csv
from ..io.progress import progress

__all__ = ["batches", "trial_files", "remove_files", "Trial", "run_trial", "log_effort", "peak_over", "run_items",
           "summarize"]


def batches(items: Sequence, batch_size: int) -> list[list]:
    """Consecutive runs of ``batch_size`` items (the last may be shorter), in the given order."""
    return [list(items[i: i + batch_size]) for i in range(0, len(items), batch_size)]


def trial_files(directory: Path, method: str, *, saturated: bool = False) -> dict[str, Path]:
    """Where one method's tube, certificate and log (and its saturated log) go under ``directory``."""
    files = {"tube": directory / "tubes" / f"{method}.json", "certificate": directory / "certificates" / f"{method}.json",
             "log": directory / "logs" / f"{method}.mcap"}
    if saturated:
        files["saturated"] = directory / "logs" / f"{method}-saturated.mcap"
    return files


def remove_files(files: Mapping[str, Path]) -> None:
    """No stale result of an earlier run may survive a method that produced none."""
    for path in files.values():
        path.unlink(missing_ok=True)


def log_effort(log, m: int) -> dict:
    """Peak ``|u_i|``, ``sum_k u_i^2`` and ``int u_i^2 dt`` of a run ([`stt.analysis.effort.effort_of`][stt.analysis.effort.effort_of]),
    as ``u<i>_peak``, ``u<i>_sum_sq``, ``u<i>_int_sq_dt``; the sums are ``None`` where the peak is."""
    rows = effort_of(log, method="")
    out = {}
    for row, peak in zip(rows, peaks(rows)):
        i = row["input"]
        out[f"{i}_peak"] = peak
        out[f"{i}_sum_sq"] = None if peak is None else row["sum_sq"]
        out[f"{i}_int_sq_dt"] = None if peak is None else row["int_sq_dt"]
    return out


def peak_over(effort: Mapping[str, Any], u_max: Sequence[float]) -> float | None:
    """``max_i peak_i / u_max,i`` of a [`log_effort`][stt.studies.engine.log_effort] (``None`` if a peak is missing)."""
    values = [effort[f"u{i + 1}_peak"] for i in range(len(u_max))]
    return None if None in values else max(p / float(u) for p, u in zip(values, u_max))


@dataclass
class Trial:
    """One method on one config: the synthesis (or its failure), certificate, log and effort.

    ``failure`` is set (and everything after synthesis is ``None``) when the synthesis was
    infeasible or timed out; ``seconds`` holds the wall-clock ``synthesis_s``, ``certify_s``
    and ``simulate_s`` (never written into a study's rows)."""

    method: str
    scenario: Scenario
    result: Any = None
    failure: SynthesisError | None = None
    certificate: Any = None
    log: Any = None
    effort: dict = field(default_factory=dict)
    seconds: dict = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        return self.failure is None

    @property
    def simulation_scenario(self) -> Scenario:
        """The config's simulation sections only: what the logged runs depend on."""
        return Scenario.from_config(subset(self.scenario.config, SIMULATION_KEYS))


def run_trial(scenario: Scenario, *, method: str, kind: str, files: Mapping[str, Path] | None, m: int) -> Trial:
    """Synthesize ``kind`` (a registered tube method) on ``scenario``, certify it and log its
    unsaturated PPC run as ``method`` (a study's name for the variant); with ``files`` None the
    trial writes nothing (the claim-robustness study keeps its rows only). An infeasible
    synthesis removes the method's earlier files and returns a trial with its ``failure``."""
    files = dict(files or {})
    t0 = time.perf_counter()
    trial = Trial(method=method, scenario=scenario)
    try:
        trial.result = synthesize(scenario, method=kind, out=files.get("tube"))
    except SynthesisError as exc:
        remove_files(files)
        trial.failure = exc
        trial.seconds = {"synthesis_s": time.perf_counter() - t0}
        return trial
    t1 = time.perf_counter()
    trial.certificate = certify(scenario, trial.result, out=files.get("certificate"))
    t2 = time.perf_counter()
    trial.log = simulate(trial.simulation_scenario, trial.result, method=method, out=files.get("log"))
    t3 = time.perf_counter()
    trial.effort = log_effort(trial.log, m)
    trial.seconds = {"synthesis_s": t1 - t0, "certify_s": t2 - t1, "simulate_s": t3 - t2}
    return trial


def run_items(items: Iterable, run_item: Callable[[Any], tuple[list[dict], list[dict]]], *, columns: Sequence[str],
              timing_columns: Sequence[str], desc: str, unit: str, out_csv=None,
              timings_csv=None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """``run_item`` on every item of a batch in this process; its rows and timings as tables
    (and as the batch CSVs, when given: one float format, atomic)."""
    rows, timings = [], []
    for item in progress(list(items), desc=desc, unit=unit):
        r, t = run_item(item)
        rows += r
        timings += t
    table, times = pd.DataFrame(rows, columns=list(columns)), pd.DataFrame(timings, columns=list(timing_columns))
    if out_csv is not None:
        write_csv(table, out_csv)
    if timings_csv is not None:
        write_csv(times, timings_csv)
    return table, times


def summarize(batch_csvs: Sequence, timing_csvs: Sequence, *, summary_csv, timings_csv,
              expected: Callable[[pd.DataFrame], Iterable[Path]] | None = None, what: str = "per-item",
              rule: str = "") -> pd.DataFrame:
    """Concatenate the batch CSVs (in batch order) into ``summary_csv`` and ``timings_csv``.

    The cells are copied as text, so the summary is byte-identical whenever the batches are.
    ``expected(table)`` lists the per-item files the rows promise; any missing one is an
    error that names the batch rule to rerun."""
    table, summary_text = stacked_csv(batch_csvs)
    _, timings_text = stacked_csv(timing_csvs)
    if expected is not None:
        missing = [str(f) for f in expected(table) if not Path(f).is_file()]
        if missing:
            raise FileNotFoundError(f"{what} outputs are missing (rerun with --forcerun {rule}): {missing[:5]}")
    atomic_write_text(summary_csv, summary_text)
    atomic_write_text(timings_csv, timings_text)
    return table
