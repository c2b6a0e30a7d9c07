"""The control-effort table of the paper's Section Comparison, computed from MCAP logs (pandas).

Per log and per input ``u_i`` (one row each):

* ``u_min``, ``u_max`` -- extremes of the logged command;
* ``sum_sq`` -- ``sum_k u_i(t_k)^2`` over the logged controller samples, the paper's
  ``sum ||u_i||^2`` (it scales with the number of samples, i.e. with the control period);
* ``int_sq_dt`` -- ``integral u_i^2 dt`` of the zero-order-held command,
  ``sum_k u_i(t_k)^2 (t_{k+1} - t_k)``, which does not depend on the period;
* ``status`` -- ``completed`` or ``tube_exit`` (then the numbers cover the run up to the exit;
  a run that leaves at t = 0 has ``samples = 0`` and empty figures).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
import pandas as pd

from .mcaplog import read_log

__all__ = ["effort_rows", "effort_of", "effort_table", "effort_csv_text", "write_effort_csv", "EFFORT_COLUMNS"]

EFFORT_COLUMNS = ["method", "input", "u_min", "u_max", "sum_sq", "int_sq_dt", "status", "samples"]


def effort_rows(u: pd.DataFrame, *, method: str, status: str) -> list[dict]:
    """Effort figures of one log's ``/control/u`` frame (columns ``t``, ``u1``, ``u2``, ...)."""
    t = u["t"].to_numpy()
    held = np.diff(t)
    rows = []
    for col in sorted(c for c in u.columns if c.startswith("u") and c[1:].isdigit()):
        v = u[col].to_numpy()
        # A zero-sample run (the robot starts outside its tube) has no figures: empty
        # cells, not a sum of 0 that would read as "no effort".
        nan = float("nan")
        rows.append(
            {
                "method": method,
                "input": col,
                "u_min": float(v.min()) if v.size else nan,
                "u_max": float(v.max()) if v.size else nan,
                "sum_sq": float(np.sum(v**2)) if v.size else nan,
                "int_sq_dt": (float(np.sum(v[:-1] ** 2 * held)) if v.size > 1 else 0.0) if v.size else nan,
                "status": status,
                "samples": int(v.size),
            }
        )
    return rows


def effort_of(log, *, method: str) -> list[dict]:
    """Effort rows of a :class:`~stt.simulate.SimulationLog` (its status included)."""
    u = pd.DataFrame({"t": log.t, **{f"u{i + 1}": log.u[:, i] for i in range(log.u.shape[1])}})
    return effort_rows(u, method=method, status=log.status)


def effort_table(logs: Mapping[str, str]) -> pd.DataFrame:
    """One row per (log, input) for the logs ``{method: path}``, in the given order."""
    rows: list[dict] = []
    for method, path in logs.items():
        log, _ = read_log(path)  # one validated pass over the file
        rows.extend(effort_of(log, method=method))
    return pd.DataFrame(rows, columns=EFFORT_COLUMNS)


def effort_csv_text(table: pd.DataFrame) -> str:
    """CSV with fixed float formatting, so equal numbers give byte-identical files; a
    figure a run has no sample for (a zero-sample run) is an empty cell."""
    return table.to_csv(index=False, float_format="%.9g", lineterminator="\n", na_rep="")


def write_effort_csv(table: pd.DataFrame, path) -> None:
    from .atomic import atomic_write_text

    atomic_write_text(path, effort_csv_text(table))
