"""``reproduction.md``: every published number beside ours, and the status of each claim.

Inputs are files only (the effort table, the effort limit, the replay table, the
certificates, the tubes and the paper's published numbers), so the report never re-runs
anything.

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

from ..methods.registry import Comparison, comparison, names, prose_name, published_keys, with_role
from .claims import (
    BASELINE_COLUMNS,
    BOTH_HOLD_COLUMN,
    EFFORT_REDUCTION,
    EXCEEDS_LIMIT,
    REDUCTION_EACH_MIN,
    REDUCTION_TOTAL_MIN,
    WITHIN_LIMIT,
    Claim,
    reduction,
)

__all__ = ["skipped_notes", "claims", "limit_section", "robustness_claims", "robustness_section", "sufficient_section", "reproduction_markdown", "REDUCTION_TOTAL_MIN", "REDUCTION_EACH_MIN"]

# (effort.csv column, key suffix in paper_published.json, row label)
_ROWS = (("u_min", "min", "u_min"), ("u_max", "max", "u_max"), ("sum_sq", "sum_sq", "sum u^2"))


def _cell(effort: pd.DataFrame, method: str, inp: str, col: str) -> float:
    sel = effort[(effort["method"] == method) & (effort["input"] == inp)]
    return float(sel[col].iloc[0]) if len(sel) else float("nan")


def _status(effort: pd.DataFrame, method: str) -> str:
    sel = effort.loc[effort["method"] == method, "status"]
    return str(sel.iloc[0]) if len(sel) else "missing"


def _peak_claim(effort: pd.DataFrame, method: str, inputs, u_max, claim: str, judged: Claim) -> dict:
    """C1 or C2 (``judged``, [`stt.analysis.claims`][stt.analysis.claims]) on one run of the effort table."""
    peaks = [max(abs(_cell(effort, method, i, "u_min")), abs(_cell(effort, method, i, "u_max"))) for i in inputs]
    status = _status(effort, method)
    ratio = max(p / float(u) for p, u in zip(peaks, u_max))
    measured = ", ".join(f"max|{i}| = {_fmt(p)}" for i, p in zip(inputs, peaks)) + ("" if status == "completed" else f" (run: {status})")
    return {"claim": claim, "measured": measured, "holds": judged.judge(status == "completed", ratio).verdict()}


def _name(method: str) -> str:
    """How the report's sentences name a run: a registered method's ``prose_name`` (its label), else the run's name."""
    return prose_name(method) if method in names() else method


def _comparison(effort: pd.DataFrame, given: Comparison | None) -> Comparison:
    """``given``, or the roles the methods of the effort table declare ([`stt.methods.comparison`][stt.methods.comparison])."""
    return given if given is not None else comparison(methods=list(dict.fromkeys(str(v) for v in effort["method"])))


def claims(effort: pd.DataFrame, *, u_max: Sequence[float], comparison: Comparison | None = None) -> list[dict]:
    """The paper's three comparison claims evaluated on an effort table, as
    [`stt.analysis.claims`][stt.analysis.claims] defines them (the population and the claim-robustness
    study judge the same way): a run that left its tube is undetermined (``holds`` is ``None``,
    its status in the measured text) unless the part that exists already decides the claim.
    ``comparison`` names the subject (C1) and the baselines (C2, and C3 against each); by default
    the roles the table's methods declare."""
    inputs = sorted(effort["input"].unique())
    present = set(effort["method"])
    cmp = _comparison(effort, comparison)
    subject = cmp.subject if cmp.subject in present else None
    baselines = [b for b in cmp.baselines if b in present]
    out = []
    if subject is not None:
        out.append(_peak_claim(effort, subject, inputs, u_max, f"{_name(subject)}: required |u| <= u_max on every axis",
                               WITHIN_LIMIT))
    for b in baselines:
        out.append(_peak_claim(effort, b, inputs, u_max, f"{_name(b)}: required |u| exceeds u_max on some axis",
                               EXCEEDS_LIMIT))
    claim = f"effort (sum u^2) reduced by about 50 % (>= {100 * REDUCTION_TOTAL_MIN:.0f} % total, >= {100 * REDUCTION_EACH_MIN:.0f} % each)"
    if subject is None:
        return out
    for b in baselines:
        out.append(_reduction_claim(effort, subject, b, inputs, claim if len(baselines) == 1 else f"{claim}, against {_name(b)}"))
    return out


def _reduction_claim(effort: pd.DataFrame, subject: str, baseline: str, inputs, claim: str) -> dict:
    """C3 on the subject's and one baseline's run: undetermined unless both completed."""
    incomplete = {m: _status(effort, m) for m in (subject, baseline) if _status(effort, m) != "completed"}
    if incomplete:
        return {"claim": claim, "holds": None, "measured": "not comparable: " + ", ".join(
            f"the {m} run did not complete ({s})" for m, s in incomplete.items())}
    total, each = reduction([_cell(effort, subject, i, "sum_sq") for i in inputs],
                            [_cell(effort, baseline, i, "sum_sq") for i in inputs])
    text = f"total {100 * total:.1f} %; " + ", ".join(f"{i} {100 * v:.1f} %" for i, v in zip(inputs, each))
    return {"claim": claim, "measured": text, "holds": EFFORT_REDUCTION.judge(True, total, each).verdict()}


def _fmt(v: float) -> str:
    if not np.isfinite(v):
        return "n/a"
    text = f"{v:.3f}"
    return "0.000" if text == "-0.000" else text


def _effort_section(effort: pd.DataFrame, published: Mapping, cmp: Comparison) -> list[str]:
    """The paper's Table beside ours, for the compared methods whose numbers the paper published
    (each method's ``published_key``: its column in the published table)."""
    table = published["published_effort_table"]
    keys = published_keys()
    cols = {m: keys[m] for m in (cmp.subject, *cmp.baselines) if m in keys}
    lines = ["## The paper's Table, cell by cell", "",
             "| input | row | " + " | ".join(f"paper: {_name(m)} | ours: {_name(m)}" for m in cols) + " |",
             "|---|---|" + "---:|---:|" * len(cols)]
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


def limit_section(limit: Mapping, effort: pd.DataFrame) -> list[str]:
    """The ``reproduction.md`` section (Markdown lines) setting each run's ``int u^2 dt``
    (``effort.csv``) beside the task's effort limit (``effort_limit.json``, docs/design.md
    section 14): the bracket [certified lower bound, best found] and the ratios."""
    lines = ["## Effort against the physical limit", ""]
    if limit["status"] == "not evaluated":
        return lines + [f"Not evaluated: {limit['reason']}", ""]
    best, low = limit.get("best"), limit["lower_bound"]
    bound = low["dual_bound"]
    n_ok = sum(s["status"] == "ok" for s in limit["starts"])
    lines += ["The least integral of |u|^2 dt that any input held over the control period and within u_max "
              "needs for this task (same robot, y(0), target box, workspace and obstacles, the disturbance "
              "known; `results/<run>/effort_limit.json`). The obstacle-free problem is convex and its dual "
              f"bound {_fmt(bound)} is a certified lower bound; the best of {len(limit['starts'])} starts of the "
              f"problem with obstacles ({n_ok} solved) is an input that does the task, an upper bound. The limit "
              "lies between the two.", "",
              "| effort | " + " | ".join(f"int {i}^2 dt" for i in _inputs(effort)) + " | total |",
              "|---|" + "---:|" * (len(_inputs(effort)) + 1)]
    runs = []
    for method in dict.fromkeys(str(v) for v in effort["method"]):
        per = [_cell(effort, method, i, "int_sq_dt") for i in _inputs(effort)]
        status = _status(effort, method)
        runs.append((method, sum(per), status))
        note = "" if status == "completed" else f" (run: {status})"
        lines.append(f"| {_name(method)} run{note} | " + " | ".join(_fmt(v) for v in per)
                     + f" | {_fmt(sum(per))} |")
    solved = "" if low["obstacle_free_status"] == "ok" else f", IPOPT: {low['obstacle_free_status']}"
    lines.append(f"| limit, lower bound: obstacle-free optimum (dual bound {_fmt(bound)}{solved}) | "
                 + " | ".join(_fmt(v) for v in low["per_input"]) + f" | {_fmt(low['total'])} |")
    if best is None:
        return lines + ["", f"No start of the problem with obstacles was solved ({limit['status']}): the limit "
                        f"is at least {_fmt(bound)}, with no upper bound.", ""]
    clip = "" if best["clip_m"] == 0 else f", clips an obstacle by {best['clip_m']:.2g} m on the RK4 grid"
    lines += [f"| limit, best found (start: {best['start']}{clip}) | " + " | ".join(_fmt(v) for v in best["per_input"])
              + f" | {_fmt(best['total'])} |", "",
              f"Limit bracket: [{bound:.9g}, {best['total']:.9g}], relative width "
              f"{(best['total'] - bound) / best['total']:.2g} (the split per input is that of the inputs found, "
              "not a limit per input).", ""]
    for method, total, status in runs:
        name = _name(method)
        if status != "completed":
            lines.append(f"- the {name} run did not complete ({status}): not compared with the limit.")
            continue
        lo, hi = total / best["total"], total / bound
        times = f"{lo:.2f}" if f"{lo:.2f}" == f"{hi:.2f}" else f"between {lo:.2f} and {hi:.2f}"
        lines.append(f"- the {name} run needs {times} times the limit.")
    return lines + [""]


def _inputs(effort: pd.DataFrame) -> list[str]:
    return sorted(effort["input"].unique(), key=lambda n: (len(n), n))


def _verdict(cert: Mapping) -> str:
    """A certificate's overall verdict: proved, met in a reading that is not sufficient, or failed."""
    if not cert["passed"]:
        return "FAIL"
    if cert.get("proved", False):
        return "proved"
    return "passed, not proved (" + ", ".join(cert.get("not_sufficient", [])) + ": not sufficient)"


def _certificate_section(certificates: Mapping[str, Mapping]) -> list[str]:
    lines = ["## All-t certificates", "",
             "`proved` is a proof for all t; `met (not sufficient)` is a condition that holds in a reading "
             "that does not guarantee what it is meant to (the paper's and the conservative actuator rows: "
             "docs/design.md section 15); `informational` is a measurement.", "",
             "| method | condition | verdict | worst value | at t (s) |", "|---|---|---|---:|---:|"]
    for method, cert in certificates.items():
        for name, c in cert["conditions"].items():
            when = c.get("when_s")
            worst = c.get("worst")
            lines.append(f"| {method} | {name} | {c['detail'] if c['passed'] else 'FAIL'} | "
                         f"{'n/a' if worst is None else f'{worst:.4f}'} | {'' if when is None else f'{when:.3f}'} |")
        lines.append(f"| {method} | **overall** | {_verdict(cert)} | | |")
    return lines + [""]


def sufficient_section(*, tube: Mapping, certificate: Mapping, runs: pd.DataFrame, limit: Mapping | None,
                       u_max: Sequence[float], subject: str | None = None) -> list[str]:
    """The ``reproduction.md`` section on the tube with the sufficient actuator row (``alpha_mode:
    sound``) beside the paper's reading: its certificate, the premises it rests on, the effort of
    both tubes with the unsaturated and the saturated PPC, and their gap to the physical limit.
    ``runs`` is an effort table ([`stt.analysis.effort.effort_table`][stt.analysis.effort.effort_table]) of the logs ``<subject>``,
    ``<subject>-saturated``, ``<subject>-sound`` and ``<subject>-sound-saturated`` (``subject``: the
    comparison's, by default the method with the role ``subject``)."""
    subject = subject if subject is not None else with_role("subject")[0]
    reading = tube.get("stats", {}).get("actuator", {})
    act = certificate["conditions"]["actuator"]
    lines = ["## The sufficient tube (alpha_mode sound)", "",
             "The paper's actuator row (alpha = g_up + g_low) and the conservative one (alpha = g_low) are not "
             "sufficient for the saturated PPC: the saturated law restores with u_max (2/pi) arctan(K eps), which "
             "reaches u_max only as |e| -> 1, so a tube on either row can lose the robot (docs/design.md section 15). "
             "The sufficient row asks cdot_max - e_bar min(wdot_min, 0) <= g_low sigma(e_in) u_max - g_off (...) - beta, "
             "which keeps |e| <= e_bar for every disturbance |d| <= d_up under the zero-order hold. The Table above "
             "keeps the paper's reading, which is what the paper computed; this tube is built beside it.", ""]
    if reading:
        lines += [f"- premises: e_bar = {reading['e_bar']}, K = {reading['K']}, control period h = {reading['hold_s']} s, "
                  f"w_min = {reading['w_min']}; sigma(e_bar) = {_fmts(reading['sigma_e_bar'])}, the lowest error the held "
                  f"input can have been computed at e_in = {_fmts(reading['e_in'])}, sigma(e_in) = {_fmts(reading['sigma_e_in'])};",
                  f"- right-hand side per axis: {_fmts(act['rhs'])} (the paper's reading: g_up + g_low times u_max minus beta);"]
    lines += [f"- certificate: {_verdict(certificate)}; actuator row {act['detail']}, margin {act['worst']:.4g} "
              f"(certified lower bound {act['lower_bound']:.4g}).", "",
              "| tube | PPC | status | max\\|u\\|/u_max | " + " | ".join(f"int {i}^2 dt" for i in _inputs(runs))
              + " | total | against the limit |", "|---|---|---|---:|" + "---:|" * (len(_inputs(runs)) + 2)]
    for suffix, tube_name, law in (("", "paper's reading", "unsaturated"), ("-saturated", "paper's reading", "saturated"),
                                   ("-sound", "sufficient row", "unsaturated"),
                                   ("-sound-saturated", "sufficient row", "saturated")):
        label = subject + suffix
        if label not in set(runs["method"]):
            continue
        per = [_cell(runs, label, i, "int_sq_dt") for i in _inputs(runs)]
        peak = max(max(abs(_cell(runs, label, i, "u_min")), abs(_cell(runs, label, i, "u_max"))) / u
                   for i, u in zip(_inputs(runs), u_max))
        lines.append(f"| {tube_name} | {law} | {_status(runs, label)} | {_fmt(peak)} | "
                     + " | ".join(_fmt(v) for v in per) + f" | {_fmt(sum(per))} | {_against_limit(sum(per), limit)} |")
    return lines + [""]


def _fmts(values) -> str:
    return "[" + ", ".join(f"{float(v):.4g}" for v in values) + "]"


def _against_limit(total: float, limit: Mapping | None) -> str:
    if limit is None or limit.get("status") == "not evaluated" or limit.get("best") is None:
        return "n/a"
    lo, hi = total / limit["best"]["total"], total / limit["lower_bound"]["dual_bound"]
    return f"{lo:.2f}x" if f"{lo:.2f}" == f"{hi:.2f}" else f"{lo:.2f}x to {hi:.2f}x"


def _claimrobustness_section(variants: pd.DataFrame, summary: Mapping) -> list[str]:
    """How the reduction depends on the baseline tube Z3 happens to return."""
    red = summary["reduction_total"]
    each = [c for c in variants.columns if c.startswith("reduction_u")]
    both = (variants["reduction_total"] >= REDUCTION_TOTAL_MIN) & (variants[each] >= REDUCTION_EACH_MIN).all(axis=1)
    under = summary[BOTH_HOLD_COLUMN]
    lines = ["## The claim's robustness: which baseline tube?", "",
             "Z3 returns *a* feasible tube, so the reduction depends on its pick. The baseline over degree x "
             "sample step x Z3 seed (`results/<run>/claim_robustness.csv`), each tracked like the paper run, "
             "against this run's proposed log:", "",
             f"- total reduction of sum u^2: median {_pct(red['median'])}, min {_pct(red['min'])}, "
             f"max {_pct(red['max'])} over {red['n']} variants ({red['n_negative']} where the baseline needs less);",
             f"- variants meeting the thresholds (>= {100 * REDUCTION_TOTAL_MIN:.0f} % total and "
             f">= {100 * REDUCTION_EACH_MIN:.0f} % on each input): {int(both.sum())} of {len(variants)};",
             f"- proposed within u_max while the baseline exceeds it: {under['count']} of {under['out_of_feasible']} "
             f"feasible variants ({under['undetermined']} undetermined);",
             f"- baseline tubes that pass the all-t certificate: {summary[f'n_{BASELINE_COLUMNS}_certified']} of {summary['n_variants']};",
             f"- the default baseline (degree {summary['paper_variant']['degree']}, {summary['paper_variant']['sample_dt']} s, "
             f"seed {summary['paper_variant']['seed']}): {_pct(summary['paper_variant']['reduction_total'])}.", "",
             "| degree | sample step (s) | median total reduction over seeds | min | max | baseline peak \\|u\\| (median) |",
             "|---:|---:|---:|---:|---:|---:|"]
    peaks = [c for c in variants.columns if c.startswith(f"{BASELINE_COLUMNS}_u") and c.endswith("_peak")]
    variants = variants.assign(peak=variants[peaks].max(axis=1))
    for (deg, dt), g in variants.groupby(["degree", "sample_dt"], sort=True):
        r = g["reduction_total"]
        lines.append(f"| {deg} | {dt:g} | {100 * r.median():.1f} % | {100 * r.min():.1f} % | {100 * r.max():.1f} % | "
                     f"{g['peak'].median():.3f} |")
    return lines + [""]


def _pct(v) -> str:
    """A reduction in percent; n/a where it is undefined (the baseline run did not complete)."""
    return "n/a (the baseline run did not complete)" if v is None or pd.isna(v) else f"{100 * float(v):.1f} %"


def _num(v, fmt="{:.3f}") -> str:
    if v is None or pd.isna(v):
        return "n/a"
    text = fmt.format(float(v))
    return text[1:] if text.startswith("-") and not any(c in "123456789" for c in text) else text


def _corners(summary: pd.DataFrame) -> str:
    """How many constant corners (2^m) the study ran, in words for the usual two and three outputs."""
    m = sum(1 for c in summary.columns if c.startswith("margin_y"))
    return {4: "four", 8: "eight"}.get(2 ** m, str(2 ** m))


def robustness_section(summary: pd.DataFrame) -> list[str]:
    """The ``reproduction.md`` section (Markdown lines) from ``robustness.csv``."""
    lines = ["## Robustness: the feasibility condition under disturbance", "",
             "The proposed tube, synthesized with each alpha mode, tracked by the **saturated** PPC of "
             "eq. control_scheme under disturbances bounded by d_up: seeded random (piecewise constant, "
             "per hold time), the outward worst case (pushes away from the tube centre at every instant) "
             f"and the {_corners(summary)} constant corners (`results/<run>/robustness.csv`, per run in "
             "`robustness_runs.csv`). max|e| is over every RK4 step (an exit has |e| >= 1); "
             "the margins use the tube's true max|cdot| and min wdot.", "",
             "| variant | alpha mode | disturbance | runs | tube exits | worst max\\|e\\| | worst max\\|u\\|/u_max "
             "| margin (mode's alpha) | margin (alpha = g_low) |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|"]
    seen = set()
    for r in summary.itertuples(index=False):
        dist = f"random, hold {r.hold_s:g} s" if r.kind == "random" else (
            "outward worst case" if r.kind == "outward" else "constant corners")
        if r.synthesis != "ok":
            if (r.variant, r.alpha_mode) not in seen:
                seen.add((r.variant, r.alpha_mode))
                lines.append(f"| {r.variant} | {r.alpha_mode} | all | 0 | no tube: synthesis {r.synthesis} | | | | |")
            continue
        margin = min(getattr(r, c) for c in summary.columns if c.startswith("margin_y"))
        exits = f"**{r.exits}**" if r.exits else "0"
        lines.append(f"| {r.variant} | {r.alpha_mode} | {dist} | {r.runs} | {exits} | {_num(r.worst_max_abs_e)} | "
                     f"{_num(r.worst_u_ratio)} | {_num(margin)} | {_num(r.margin_conservative)} |")
    ok = summary[summary["synthesis"] == "ok"]
    lines.append("")
    for (variant, mode), g in ok.groupby(["variant", "alpha_mode"], sort=False):
        total, exits = int(g["runs"].sum()), int(g["exits"].sum())
        margin = float(g[[c for c in g.columns if c.startswith("margin_y")]].astype(float).min().min())
        verdict = "no tube exit" if exits == 0 else f"**{exits} tube exits**"
        note = "; the condition holds and the output still leaves the tube" if exits and margin >= -1e-6 else ""
        lines.append(f"- {variant}, alpha mode `{mode}` (condition met with margin {_num(margin)}; "
                     f"with alpha = g_low: {_num(g['margin_conservative'].iloc[0])}): "
                     f"{verdict} in {total} runs, max|u|/u_max = {float(g['worst_u_ratio'].max()):.3f}{note}.")
    infeasible = summary[summary["synthesis"] != "ok"][["variant", "alpha_mode", "synthesis"]].drop_duplicates()
    for r in infeasible.itertuples(index=False):
        lines.append(f"- {r.variant}, alpha mode `{r.alpha_mode}`: the synthesis declares the task {r.synthesis}.")
    return lines + [""]


def robustness_claims(summary: pd.DataFrame, *, variant: str = "default") -> list[dict]:
    """Rows for the claims table of ``reproduction.md`` (``{"claim", "measured", "holds"}``, as
    [`stt.analysis.reproduction.claims`][stt.analysis.reproduction.claims]): per alpha mode, the saturated PPC keeps the output in the
    proposed tube with ``|u| <= u_max`` under every disturbance ``|d| <= d_up`` tried."""
    out = []
    rows = summary[summary["variant"] == variant]
    for mode, g in rows.groupby("alpha_mode", sort=True):
        claim = f"saturated PPC, proposed tube (alpha mode {mode}): stays in the tube, |u| <= u_max, for |d| <= d_up"
        if (g["synthesis"] != "ok").any():
            out.append({"claim": claim, "measured": f"no tube: synthesis {g['synthesis'].iloc[0]}", "holds": False})
            continue
        runs, exits = int(g["runs"].sum()), int(g["exits"].sum())
        ratio = float(g["worst_u_ratio"].max())
        measured = (f"{exits} exits in {runs} runs (random, outward, constant); worst max|e| = "
                    f"{float(g['worst_max_abs_e'].max()):.3f}, max|u|/u_max = {ratio:.3f}")
        out.append({"claim": claim, "measured": measured, "holds": exits == 0 and ratio <= 1.0})
    ok = summary[summary["synthesis"] == "ok"]
    for mode, g in ok.groupby("alpha_mode", sort=True):
        per_tube = g.groupby("variant", sort=False).agg(exits=("exits", "sum"), runs=("runs", "sum"))
        if per_tube.empty:
            continue
        failing = per_tube[per_tube["exits"] > 0]
        measured = f"{len(per_tube)} tubes meet it ({', '.join(per_tube.index)}); " + (
            "none has an exit" if failing.empty else
            "exits in " + ", ".join(f"{v} ({r.exits}/{r.runs})" for v, r in failing.iterrows()))
        out.append({"claim": f"feasibility condition (alpha mode {mode}) => saturated PPC stays in the tube for |d| <= d_up",
                    "measured": measured, "holds": failing.empty})
    return out


def _effort_only_section(effort: pd.DataFrame) -> list[str]:
    """This run's effort table, per input and method (no published numbers to set beside it)."""
    methods = list(dict.fromkeys(str(v) for v in effort["method"]))
    inputs = _inputs(effort)
    lines = ["## Control effort, per input", "",
             "| input | row | " + " | ".join(f"ours: {_name(mt)}" for mt in methods) + " |",
             "|---|---|" + "---:|" * len(methods)]
    for inp in inputs:
        for col, _, label in _ROWS:
            lines.append(f"| {inp} | {label} | " + " | ".join(_fmt(_cell(effort, mt, inp, col)) for mt in methods) + " |")
    statuses = effort.groupby("method")["status"].first().to_dict()
    return lines + ["", "Run status: " + ", ".join(f"{mt}: {s}" for mt, s in statuses.items()) + ".", ""]


#: The key of the paper's published tube in ``reference/paper_published.json`` (a published
#: file's format: the tube of the paper's own method, compared with the subject's).
PUBLISHED_TUBE = "published_proposed_tube"


def _tube_section(tubes: Mapping[str, Mapping], published: Mapping, subject: str | None) -> list[str]:
    pub = published[PUBLISHED_TUBE]
    lines = ["## Control points: published vs synthesized here", ""]
    if subject in tubes:
        t = tubes[subject]
        for name, key, ours in (("C", "center_control_points", t["center"]), ("W", "width_control_points", t["width"])):
            for axis in range(len(ours)):
                lines.append(f"- {name}[{axis + 1}] paper: `{[round(v, 3) for v in pub[key][axis]]}`")
                lines.append(f"- {name}[{axis + 1}] ours:  `{[round(v, 3) for v in ours[axis]]}`")
    lines += ["", "The paper's obstacles are not published; ours (config/config.yaml) differ, so the "
              "control points are not expected to agree, only to be of the same kind.", ""]
    return lines


def skipped_notes(methods: Sequence[str], *, m: int = 2, comparison: Comparison | None = None) -> list[str]:
    """What a run with one method (``methods: [proposed]`` or ``[das]``), or on a task with
    ``m != 2`` outputs, does not build or judge: the comparison's subject or baseline (by
    default the methods declaring those roles) missing from ``methods``."""
    cmp = comparison if comparison is not None else Comparison(next(iter(with_role("subject")), None), with_role("baseline"))
    notes = []
    if m != 2:
        notes.append(f"The task has {m} outputs, the paper's has 2: the paper's published numbers (Table, "
                     "control points) are not compared cell by cell (this run's effort table is listed instead), "
                     "and the published (planar) tube is not replayed.")
    # A comparison resolved over the run's methods (the workflow's) lacks the role a missing
    # method plays: the method declaring it is what is not built.
    subject = cmp.subject if cmp.subject is not None else next(iter(with_role("subject")), None)
    baseline = cmp.baseline if cmp.baseline is not None else next(iter(with_role("baseline")), None)
    if baseline is not None and baseline not in methods:
        notes.append(f"The {_name(baseline)} baseline is not built (`methods` has no `{baseline}`): the Table and Fig. 2 "
                     f"show the {_name(subject)} method only, and the claims that the baseline exceeds u_max and that the "
                     "effort falls by about 50 % are not evaluated.")
    if subject is not None and subject not in methods:
        notes.append(f"The {_name(subject)} method is not built (`methods` has no `{subject}`): the Table and Fig. 2 show "
                     f"the {_name(baseline)} baseline only; the {subject}-method claim, the robustness study and the "
                     f"claim-robustness study (both need {subject} tubes or the {subject} log) are skipped.")
    return notes


def reproduction_markdown(*, effort: pd.DataFrame, replay: pd.DataFrame | None, certificates: Mapping[str, Mapping],
                          tubes: Mapping[str, Mapping], published: Mapping, u_max: Sequence[float], label: str,
                          simulation: Mapping | None = None, robustness: pd.DataFrame | None = None,
                          claim_variants: pd.DataFrame | None = None, claim_summary: Mapping | None = None,
                          methods: Sequence[str] | None = None, limit: Mapping | None = None,
                          sufficient: Mapping | None = None, comparison: Comparison | None = None) -> str:
    """The report's Markdown; ``sufficient`` (``tube``, ``certificate``, ``runs``) adds the section
    on the tube with the sufficient actuator row ([`sufficient_section`][stt.analysis.reproduction.sufficient_section]).
    ``methods``: the run's (default: the effort table's); ``comparison``: its subject and baselines
    (default: the roles the methods declare, [`stt.methods.comparison`][stt.methods.comparison])."""
    methods = list(methods) if methods is not None else list(dict.fromkeys(str(v) for v in effort["method"]))
    cmp = comparison if comparison is not None else _default_comparison(methods)
    lines = [f"# Reproduction report ({label})", "",
             "Generated by the workflow from files only; every number below comes from this run.", ""]
    m = int(effort["input"].nunique())
    notes = skipped_notes(methods, m=m, comparison=cmp)
    if notes:
        lines += ["## Not built in this run", "", *(f"- {n}" for n in notes), ""]
    lines += ["## Claims", "", "| claim | measured here | status |", "|---|---|---|"]
    for c in claims(effort, u_max=u_max, comparison=cmp) + (robustness_claims(robustness) if robustness is not None else []):
        claim, measured = (c[k].replace("|", "\\|") for k in ("claim", "measured"))
        verdict = "not evaluated" if c["holds"] is None else "holds" if c["holds"] else "**does not hold**"
        lines.append(f"| {claim} | {measured} | {verdict} |")
    lines.append("")
    lines += _effort_section(effort, published, cmp) if m == 2 else _effort_only_section(effort)
    if limit is not None:
        lines += limit_section(limit, effort)
    if replay is not None:
        lines += _replay_section(replay, simulation)
    if claim_variants is not None and claim_summary is not None:
        lines += _claimrobustness_section(claim_variants, claim_summary)
    if sufficient is not None:
        lines += sufficient_section(**sufficient, limit=limit, u_max=u_max, subject=cmp.subject)
    lines += _certificate_section({**certificates, **({f"{cmp.subject}-sound": sufficient["certificate"]} if sufficient else {})})
    if robustness is not None:
        lines += robustness_section(robustness)
    if m == 2:
        lines += _tube_section(tubes, published, cmp.subject)
    return "\n".join(lines).rstrip() + "\n"


def _default_comparison(methods: Sequence[str]) -> Comparison:
    """The roles' comparison, its subject and baseline kept when ``methods`` lacks them (the notes name them)."""
    subjects, baselines = with_role("subject"), with_role("baseline")
    built = comparison(methods=methods)
    return Comparison(built.subject or next(iter(subjects), None), built.baselines or baselines[:1])


def load_json(path) -> dict:
    return json.loads(Path(path).read_text())
