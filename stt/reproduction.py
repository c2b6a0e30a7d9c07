"""``reproduction.md``: every published number beside ours, and the status of each claim.

Inputs are files only (the effort table, the replay table, the certificates, the tubes
and the paper's published numbers), so the report never re-runs anything.

Claims checked (the paper's Section Comparison and abstract):

1. the proposed tube's required effort stays within ``u_max`` on both axes;
2. the Das et al. tube's required effort exceeds ``u_max`` on at least one axis;
3. the required control effort (sum of ``u^2``) falls by about 50 %: we call it
   reproduced at >= 40 % in total and >= 30 % on each input (the thresholds of the
   test suite), and report the measured figure either way.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from .robustness import robustness_claims, robustness_section

__all__ = ["claims", "reproduction_markdown", "REDUCTION_TOTAL_MIN", "REDUCTION_EACH_MIN"]

REDUCTION_TOTAL_MIN = 0.40
REDUCTION_EACH_MIN = 0.30
# (effort.csv column, key suffix in paper_published.json, row label)
_ROWS = (("u_min", "min", "u_min"), ("u_max", "max", "u_max"), ("sum_sq", "sum_sq", "sum u^2"))


def _cell(effort: pd.DataFrame, method: str, inp: str, col: str) -> float:
    sel = effort[(effort["method"] == method) & (effort["input"] == inp)]
    return float(sel[col].iloc[0]) if len(sel) else float("nan")


def claims(effort: pd.DataFrame, *, u_max: Sequence[float]) -> list[dict]:
    """The paper's three comparison claims evaluated on an effort table."""
    inputs = sorted(effort["input"].unique())
    out = []
    if "proposed" in set(effort["method"]):
        peaks = [max(abs(_cell(effort, "proposed", i, "u_min")), abs(_cell(effort, "proposed", i, "u_max"))) for i in inputs]
        ok = all(p <= u for p, u in zip(peaks, u_max))
        out.append({"claim": "proposed: required |u| <= u_max on every axis", "measured": ", ".join(f"max|{i}| = {p:.3f}" for i, p in zip(inputs, peaks)), "holds": ok})
    if "das" in set(effort["method"]):
        peaks = [max(abs(_cell(effort, "das", i, "u_min")), abs(_cell(effort, "das", i, "u_max"))) for i in inputs]
        ok = any(p > u for p, u in zip(peaks, u_max))
        out.append({"claim": "Das et al.: required |u| exceeds u_max on some axis", "measured": ", ".join(f"max|{i}| = {p:.3f}" for i, p in zip(inputs, peaks)), "holds": ok})
    if {"proposed", "das"} <= set(effort["method"]):
        ours = {i: _cell(effort, "proposed", i, "sum_sq") for i in inputs}
        base = {i: _cell(effort, "das", i, "sum_sq") for i in inputs}
        total = 1.0 - sum(ours.values()) / sum(base.values())
        each = {i: 1.0 - ours[i] / base[i] for i in inputs}
        ok = total >= REDUCTION_TOTAL_MIN and all(v >= REDUCTION_EACH_MIN for v in each.values())
        text = f"total {100 * total:.1f} %; " + ", ".join(f"{i} {100 * v:.1f} %" for i, v in each.items())
        out.append({"claim": f"effort (sum u^2) reduced by about 50 % (>= {100 * REDUCTION_TOTAL_MIN:.0f} % total, >= {100 * REDUCTION_EACH_MIN:.0f} % each)", "measured": text, "holds": ok})
    return out


def _fmt(v: float) -> str:
    return "n/a" if not np.isfinite(v) else f"{v:.3f}"


def _effort_section(effort: pd.DataFrame, published: Mapping) -> list[str]:
    table = published["published_effort_table"]
    cols = {"proposed": "proposed", "das": "das_et_al"}
    lines = ["## The paper's Table, cell by cell", "",
             "| input | row | paper: proposed | ours: proposed | paper: Das et al. | ours: Das et al. |",
             "|---|---|---:|---:|---:|---:|"]
    for inp in ("u1", "u2"):
        for col, key, label in _ROWS:
            cells = []
            for method, pub in cols.items():
                cells += [_fmt(table[pub][f"{inp}_{key}"]), _fmt(_cell(effort, method, inp, col))]
            lines.append(f"| {inp} | {label} | " + " | ".join(cells) + " |")
    statuses = effort.groupby("method")["status"].first().to_dict()
    lines += ["", "Run status: " + ", ".join(f"{m}: {s}" for m, s in statuses.items()) + ".",
              "Sums are over the logged controller samples and so scale with the control period; "
              "`effort.csv` also has the period-free integral of u^2 dt.", ""]
    return lines


def _replay_section(replay: pd.DataFrame, simulation: Mapping | None) -> list[str]:
    settings = ""
    if simulation:
        settings = (f" (control period {simulation.get('control_period')} s, RK4 step {simulation.get('dt')} s, "
                    f"x(0) = {simulation.get('initial_state')}, disturbance {json.dumps(simulation.get('disturbance'))})")
    lines = ["## Replay of the published tube", "",
             f"The published C, W simulated with this run's simulation settings{settings} and the unsaturated law "
             "(`results/<run>/replay.csv`). The disturbance, period and initial state are not published; the "
             "defaults are the best fit found by `benchmarks/replay_search.py` (README, \"Replay\").", "",
             "| cell | paper | ours | ours - paper | relative |", "|---|---:|---:|---:|---:|"]
    for r in replay.itertuples(index=False):
        lines.append(f"| {r.input} {r.quantity} | {r.paper:.3f} | {r.ours:.3f} | {r.difference:+.3f} | {100 * r.relative:+.1f} % |")
    return lines + [""]


def _certificate_section(certificates: Mapping[str, Mapping]) -> list[str]:
    lines = ["## All-t certificates", "",
             "| method | condition | verdict | worst value | at t (s) |", "|---|---|---|---:|---:|"]
    for method, cert in certificates.items():
        for name, c in cert["conditions"].items():
            when = c.get("when_s")
            worst = c.get("worst")
            lines.append(f"| {method} | {name} | {'pass' if c['passed'] else 'FAIL'} | "
                         f"{'n/a' if worst is None else f'{worst:.4f}'} | {'' if when is None else f'{when:.3f}'} |")
        lines.append(f"| {method} | **overall** | {'pass' if cert['passed'] else 'FAIL'} | | |")
    return lines + [""]


def _claim_robustness_section(variants: pd.DataFrame, summary: Mapping) -> list[str]:
    """How the reduction depends on the baseline tube Z3 happens to return."""
    red = summary["reduction_total"]
    both = (variants["reduction_total"] >= REDUCTION_TOTAL_MIN) & (variants["reduction_u1"] >= REDUCTION_EACH_MIN) & (
        variants["reduction_u2"] >= REDUCTION_EACH_MIN)
    under = summary["proposed_under_das_over"]
    lines = ["## The claim's robustness: which baseline tube?", "",
             "Z3 returns *a* feasible tube, so the reduction depends on its pick. The baseline over degree x "
             "sample step x Z3 seed (`results/<run>/claim_robustness.csv`), each tracked like the paper run, "
             "against this run's proposed log:", "",
             f"- total reduction of sum u^2: median {100 * red['median']:.1f} %, min {100 * red['min']:.1f} %, "
             f"max {100 * red['max']:.1f} % over {red['n']} variants ({red['n_negative']} where the baseline needs less);",
             f"- variants meeting the thresholds (>= {100 * REDUCTION_TOTAL_MIN:.0f} % total and "
             f">= {100 * REDUCTION_EACH_MIN:.0f} % on each input): {int(both.sum())} of {len(variants)};",
             f"- proposed within u_max while the baseline exceeds it: {under['count']} of {under['out_of_feasible']} "
             f"feasible variants ({under['undetermined']} undetermined);",
             f"- baseline tubes that pass the all-t certificate: {summary['n_das_certified']} of {summary['n_variants']};",
             f"- the default baseline (degree {summary['paper_variant']['degree']}, {summary['paper_variant']['sample_dt']} s, "
             f"seed {summary['paper_variant']['seed']}): {100 * summary['paper_variant']['reduction_total']:.1f} %.", "",
             "| degree | sample step (s) | median total reduction over seeds | min | max | baseline peak \\|u\\| (median) |",
             "|---:|---:|---:|---:|---:|---:|"]
    variants = variants.assign(peak=variants[["das_u1_peak", "das_u2_peak"]].max(axis=1))
    for (deg, dt), g in variants.groupby(["degree", "sample_dt"], sort=True):
        r = g["reduction_total"]
        lines.append(f"| {deg} | {dt:g} | {100 * r.median():.1f} % | {100 * r.min():.1f} % | {100 * r.max():.1f} % | "
                     f"{g['peak'].median():.3f} |")
    return lines + [""]


def _tube_section(tubes: Mapping[str, Mapping], published: Mapping) -> list[str]:
    pub = published["published_proposed_tube"]
    lines = ["## Control points: published vs synthesized here", ""]
    if "proposed" in tubes:
        t = tubes["proposed"]
        for name, key, ours in (("C", "center_control_points", t["center"]), ("W", "width_control_points", t["width"])):
            for axis in range(len(ours)):
                lines.append(f"- {name}[{axis + 1}] paper: `{[round(v, 3) for v in pub[key][axis]]}`")
                lines.append(f"- {name}[{axis + 1}] ours:  `{[round(v, 3) for v in ours[axis]]}`")
    lines += ["", "The paper's obstacles are not published; ours (config/config.yaml) differ, so the "
              "control points are not expected to agree, only to be of the same kind.", ""]
    return lines


def reproduction_markdown(*, effort: pd.DataFrame, replay: pd.DataFrame | None, certificates: Mapping[str, Mapping],
                          tubes: Mapping[str, Mapping], published: Mapping, u_max: Sequence[float], label: str,
                          simulation: Mapping | None = None, robustness: pd.DataFrame | None = None,
                          claim_variants: pd.DataFrame | None = None, claim_summary: Mapping | None = None) -> str:
    lines = [f"# Reproduction report ({label})", "",
             "Generated by the workflow from files only; every number below comes from this run.", "",
             "## Claims", "", "| claim | measured here | status |", "|---|---|---|"]
    for c in claims(effort, u_max=u_max) + (robustness_claims(robustness) if robustness is not None else []):
        claim, measured = (c[k].replace("|", "\\|") for k in ("claim", "measured"))
        lines.append(f"| {claim} | {measured} | {'holds' if c['holds'] else '**does not hold**'} |")
    lines.append("")
    lines += _effort_section(effort, published)
    if replay is not None:
        lines += _replay_section(replay, simulation)
    if claim_variants is not None and claim_summary is not None:
        lines += _claim_robustness_section(claim_variants, claim_summary)
    lines += _certificate_section(certificates)
    if robustness is not None:
        lines += robustness_section(robustness)
    lines += _tube_section(tubes, published)
    return "\n".join(lines).rstrip() + "\n"


def load_json(path) -> dict:
    return json.loads(Path(path).read_text())
