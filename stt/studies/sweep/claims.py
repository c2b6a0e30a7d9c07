"""The claim-robustness study (part of the paper run): the comparison's baseline (the Das et
al. one by default) over degree x sample step x Z3 seed against the log of the comparison's
subject. Does the effort claim of Section Comparison depend on which feasible tube Z3 picks?
(docs/design.md section 3.) The table's columns keep their published names
([`stt.analysis.claims.BASELINE_COLUMNS`][stt.analysis.claims.BASELINE_COLUMNS]) whichever
methods are compared."""

from __future__ import annotations

import itertools
import math
from typing import Any, Mapping, Sequence

import pandas as pd

from ...analysis.claims import BASELINE_COLUMNS, BOTH_HOLD_COLUMN, EXCEEDS_LIMIT, SUBJECT_COLUMNS, WITHIN_LIMIT
from ...analysis.effort import effort_table, peaks
from ...config.overrides import _is_number, apply
from ...config.scenario import Scenario
from ...config.validate import check_claim_robustness
from ...io.progress import progress
from ...methods.registry import Comparison, comparison
from ..engine import Trial, run_trial

__all__ = ["CLAIM_COLUMNS", "claim_columns", "check_claim_robustness", "claim_robustness", "claim_robustness_summary"]


def claim_columns(m: int) -> list[str]:
    """The table's columns for a task with ``m`` inputs (per input: peak, sum of squares, reduction)."""
    inputs, b = [f"u{i + 1}" for i in range(m)], BASELINE_COLUMNS
    return (["degree", "sample_dt", "seed", "feasible", "status", "certificate_passed", f"{b}_status"]
            + [f"{b}_{u}_peak" for u in inputs] + [f"{b}_{u}_sum_sq" for u in inputs] + ["reduction_total"]
            + [f"reduction_{u}" for u in inputs] + [BOTH_HOLD_COLUMN, "message"])


#: The columns for the paper's two inputs.
CLAIM_COLUMNS = claim_columns(2)


def _subject_effort(log_path, subject: str) -> dict:

    table = effort_table({subject: str(log_path)})
    rows = table.to_dict("records")
    out = {}
    for r, peak in zip(rows, peaks(rows)):
        out[f"{r['input']}_peak"] = peak
        out[f"{r['input']}_sum_sq"] = r["sum_sq"]
    out["status"] = str(table["status"].iloc[0]) if len(table) else "empty"
    return out


def claim_robustness(scenario, proposed_log, *, degrees: Sequence[int], sample_dts: Sequence[float],
                     seeds: Sequence[int], comparison: Comparison | None = None) -> tuple[pd.DataFrame, dict]:
    """The baseline over ``degrees x sample_dts x seeds`` against the subject's log ``proposed_log``.

    ``comparison`` names the subject and the baseline (its first; default: the roles the
    scenario's methods declare, [`stt.methods.comparison`][stt.methods.comparison]); the baseline's
    section must have ``degree``, ``sample_dt`` and ``seed`` (the Das et al. one has). Each
    variant is synthesized (``synthesis.<baseline>`` of the scenario with degree, sample step and
    seed replaced), certified for all ``t`` and tracked by the unsaturated PPC of Section
    Comparison with the scenario's controller, simulation and system model ([`stt.api`][stt.api]).
    Per variant: ``reduction_* = 1 - subject sum_sq / baseline sum_sq`` (total: summed over the
    inputs), only for a baseline run that completed; ``proposed_under_das_over`` = the subject's
    peak is within ``u_max`` on every axis and the baseline's exceeds it on some axis (left empty
    when the baseline run left its tube before any sample showed an exceedance: then the
    unsaturated demand is not measured). Returns ``(table, subject's effort)``; rows sorted by
    degree, sample step, seed.
    """

    cmp = comparison if comparison is not None else _comparison_of(scenario.config)
    m = scenario.task.m
    # The limit the unsaturated log is judged against: the actuator's (u_bar_N of a cascade).
    u_max = list(scenario.require("controller").u_max)
    proposed = _subject_effort(proposed_log, cmp.subject)
    p_peaks = [proposed[f"u{i + 1}_peak"] for i in range(m)]
    p_sq = [proposed[f"u{i + 1}_sum_sq"] for i in range(m)]
    proposed_under = WITHIN_LIMIT.judge(proposed["status"] == "completed", _ratio(p_peaks, u_max)).verdict()
    rows, grid = [], list(itertools.product(sorted(degrees), sorted(sample_dts), sorted(seeds)))
    for degree, dt, seed in progress(grid, desc=f"claim robustness ({cmp.baseline} runs)", unit="run"):
        row: dict[str, Any] = {"degree": degree, "sample_dt": dt, "seed": seed, "message": ""}
        section = f"synthesis.{cmp.baseline}"
        variant = Scenario.from_config(apply(scenario.config, {f"{section}.degree": int(degree),
                                                               f"{section}.sample_dt": float(dt),
                                                               f"{section}.seed": int(seed)}))
        trial = run_trial(variant, method=cmp.baseline, kind=cmp.baseline, files=None, m=m)
        if not trial.feasible:
            row.update(feasible=False, status=trial.failure.status or "failed",
                       message=str(trial.failure).replace("\n", " "))
            rows.append(row)
            continue
        rows.append(_variant_row(row, trial, cmp, proposed_under, p_sq, u_max))
    table = pd.DataFrame(rows, columns=claim_columns(m))
    proposed_doc = {"u_max": u_max, "status": proposed["status"], "under_u_max": proposed_under,
                    **{f"u{i + 1}_peak": p_peaks[i] for i in range(m)}, **{f"u{i + 1}_sum_sq": p_sq[i] for i in range(m)}}
    return table, proposed_doc


def _variant_row(row: dict, trial: Trial, cmp: Comparison, subject_under, p_sq, u_max) -> dict:
    """One feasible variant's row (its [`Trial`][stt.studies.engine.Trial]): its certificate, its unsaturated
    run, the reduction and the flag."""
    m, b, log = len(p_sq), BASELINE_COLUMNS, trial.log
    peaks_ = [trial.effort[f"u{i + 1}_peak"] for i in range(m)]
    sq = [trial.effort[f"u{i + 1}_sum_sq"] for i in range(m)]
    completed = log.status == "completed"
    row.update({"feasible": True, "status": trial.result.status, "certificate_passed": bool(trial.certificate.passed),
                f"{b}_status": str(log.status)})
    row.update({f"{b}_u{i + 1}_peak": peaks_[i] for i in range(m)})
    if completed:
        row.update({f"{b}_u{i + 1}_sum_sq": sq[i] for i in range(m)})
        row["reduction_total"] = 1.0 - sum(p_sq) / sum(sq)
        row.update({f"reduction_u{i + 1}": 1.0 - p_sq[i] / sq[i] for i in range(m)})
    baseline_over = EXCEEDS_LIMIT.judge(completed, _ratio(peaks_, u_max)).verdict()
    flag = _both(subject_under, baseline_over)
    if flag is not None:
        row[BOTH_HOLD_COLUMN] = flag
    elif baseline_over is None:
        row["message"] = f"{cmp.baseline} run left its tube at t = {log.events[0]['t']:g} s before exceeding u_max"
    else:
        row["message"] = f"the {cmp.subject} run left its tube within u_max: its demand is not measured"
    return row


def _comparison_of(config: Mapping[str, Any]) -> Comparison:
    """The config's comparison; refused (``ValueError``) without a subject and a baseline."""
    cmp = comparison(config)
    if not cmp.complete:
        raise ValueError(f"claim robustness: the comparison needs a subject and a baseline (got {cmp})")
    return cmp


def _ratio(peaks_: Sequence, u_max: Sequence[float]) -> float:
    """``max_i peak_i / u_max,i`` over the measured peaks (NaN when none is)."""
    ratios = [p / float(u) for p, u in zip(peaks_, u_max) if p is not None]
    return max(ratios) if ratios else float("nan")


def _both(a: bool | None, b: bool | None) -> bool | None:
    """Both claims hold: ``False`` as soon as one does not, undetermined while one is."""
    if a is False or b is False:
        return False
    return None if a is None or b is None else True


def _g9(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else float(f"{v:.9g}")


def claim_robustness_summary(table: pd.DataFrame, proposed: Mapping[str, Any], *, grid: Mapping[str, Any],
                             paper_das: Mapping[str, Any] | None = None) -> dict:
    """Median, min and max of the total reduction (over completed baseline runs) and how many variants
    show ``proposed_under_das_over``, out of the feasible ones; JSON-ready (no NaN). ``paper_das``:
    the baseline's own section (its default variant)."""
    b = BASELINE_COLUMNS
    feasible = table[table["feasible"] == True]  # noqa: E712
    completed = feasible[feasible[f"{b}_status"] == "completed"]
    red = completed["reduction_total"].astype(float)
    flag = feasible[BOTH_HOLD_COLUMN]
    doc = {
        "format": "stt-claim-robustness/1",
        "grid": {k: list(v) for k, v in grid.items()},
        "n_variants": int(len(table)),
        "n_feasible": int(len(feasible)),
        "n_infeasible": int(len(table) - len(feasible)),
        f"n_{b}_completed": int(len(completed)),
        f"n_{b}_tube_exit": int((feasible[f"{b}_status"] == "tube_exit").sum()),
        f"n_{b}_certified": int((feasible["certificate_passed"] == True).sum()),  # noqa: E712
        "reduction_total": {"median": _g9(red.median()) if len(red) else None, "min": _g9(red.min()) if len(red) else None,
                            "max": _g9(red.max()) if len(red) else None, "n": int(len(red)),
                            "n_negative": int((red < 0).sum())},
        BOTH_HOLD_COLUMN: {"count": int((flag == True).sum()), "out_of_feasible": int(len(feasible)),  # noqa: E712
                           "undetermined": int(flag.isna().sum())},
        SUBJECT_COLUMNS: {k: (_g9(v) if _is_number(v) else v) for k, v in proposed.items() if k != "u_max"},
        "u_max": list(proposed["u_max"]),
    }
    if paper_das is not None:
        hit = table[(table["degree"] == paper_das["degree"]) & (table["sample_dt"] == paper_das["sample_dt"])
                    & (table["seed"] == paper_das["seed"])]
        doc["paper_variant"] = {**{k: paper_das[k] for k in ("degree", "sample_dt", "seed")},
                                "in_grid": bool(len(hit)),
                                "reduction_total": _g9(hit["reduction_total"].iloc[0]) if len(hit) else None}
    return doc
