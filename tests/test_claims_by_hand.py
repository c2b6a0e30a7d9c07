"""stt.studies.population.claims on a summary table built by hand: every share, count and tally written out.

Seven environments, the proposed method and the Das et al. tube, with every case the claims
distinguish (docs/design.md section 11): an infeasible synthesis of each, a run that left its
tube, a peak exactly at ``u_max`` (C1 holds, C2 does not), a baseline that left its tube below
``u_max`` (not measured) and one above it (measured), a total reduction exactly 40 %, an input
below 30 %, disturbance exits of the random and of the worst-case runs, a saturated run that
left its tube, certificate failures of both kinds, straight overlaps on the bins' edges. The
expected figures below are counted from the table in the comments, not computed by the module;
the bootstrap intervals are recomputed from their definition (``n`` seeded resamples of the
environments, percentiles 2.5 and 97.5) and every reported number is rounded to 6 significant
digits. No solve, no file: milliseconds.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from stt.studies.population.claims import CLAIMS, SOURCES, _each_input, bootstrap, claims, reduction_table
from stt.studies.population.claims import _g as reported
from stt.studies.population.study import row_columns

NAN = float("nan")
BOOT = dict(bootstrap_n=16, bootstrap_seed=5)  # few resamples: the interval depends on the seed
# env: feasible, status, sim_status, peak_over_u_max, straight_overlap_m, sat_status, random and worst exits,
#      mc_runs, certificate passed, proved, sum_sq of u1 and u2. The feasible cells are read as a CSV
#      text read or pandas gives them: bool, np.bool_ or "True"/"False".
PROPOSED = {
    "e0": (True, "Solve_Succeeded", "completed", 0.8, 0.0, "completed", 0, 0, 4, True, True, 10.0, 20.0),
    "e1": ("True", "Solve_Succeeded", "completed", 1.0, 0.25, "completed", 1, 1, 4, True, False, 26.0, 26.0),
    "e2": (np.bool_(True), "Solve_Succeeded", "tube_exit", 0.9, 0.5, "completed", 0, 2, 4, False, False, 5.0, 5.0),
    "e3": ("False", "Infeasible_Problem_Detected", "", NAN, 0.1, "", 0, 0, 0, False, False, NAN, NAN),
    "e4": (True, "Solve_Succeeded", "completed", 1.2, 0.7, "tube_exit", 1, 0, 6, True, True, 8.0, 2.0),
    "e5": (True, "Solve_Succeeded", "completed", 0.5, 0.0, "completed", 0, 0, 4, True, True, 6.0, 6.0),
    "e6": (True, "Solve_Succeeded", "completed", 0.95, 0.25, "completed", 0, 0, 4, True, False, 10.0, 10.0),
}
# env: feasible, status, sim_status, peak_over_u_max, certificate passed, failed conditions, sum_sq u1, u2
DAS = {
    "e0": (True, "sat", "completed", 1.5, False, "obstacle:o1;actuator", 40.0, 30.0),
    "e1": (True, "sat", "completed", 0.95, True, "", 40.0, 40.0),
    "e2": (True, "sat", "tube_exit", 0.7, False, "actuator", 9.0, 9.0),
    "e3": (True, "sat", "tube_exit", 1.3, False, "obstacle:o2", 1.0, 1.0),
    "e4": (False, "Maximum_Iterations_Exceeded", "", NAN, False, "", NAN, NAN),
    "e5": (True, "sat", "completed", 2.0, True, "", 10.0, 10.0),
    "e6": (True, "sat", "completed", 1.0, True, "", 10.0, 10.0),
}


def _table(*, das: bool = True, cascade: bool = False) -> pd.DataFrame:
    rows = []
    for i, (env, (feas, status, sim, peak, overlap, sat, rnd, wst, runs, passed, proved, s1, s2)) in enumerate(PROPOSED.items()):
        rows.append({"env": env, "index": i, "method": "proposed", "feasible": feas, "status": status, "sim_status": sim,
                     "peak_over_u_max": peak, "straight_overlap_m": overlap, "sat_status": sat, "mc_random_exits": rnd,
                     "mc_worst_exits": wst, "mc_runs": runs, "certificate_passed": passed, "certificate_proved": proved,
                     "certificate_failed": "" if passed else "obstacle:o1", "u1_sum_sq": s1, "u2_sum_sq": s2})
    for i, (env, (feas, status, sim, peak, passed, failed, s1, s2)) in enumerate(DAS.items() if das else ()):
        rows.append({"env": env, "index": i, "method": "das", "feasible": feas, "status": status, "sim_status": sim,
                     "peak_over_u_max": peak, "straight_overlap_m": 0.0, "sat_status": "", "mc_random_exits": 0,
                     "mc_worst_exits": 0, "mc_runs": 0, "certificate_passed": passed, "certificate_proved": False,
                     "certificate_failed": failed, "u1_sum_sq": s1, "u2_sum_sq": s2})
    table = pd.DataFrame(rows, columns=row_columns(2, order=2 if cascade else 1)).astype({"feasible": object})
    if cascade:
        # e2's run left a stage's funnel, e4's saturated run too, and e1's random exit was a funnel exit
        table.loc[(table.method == "proposed") & (table.env == "e2"), "sim_status"] = "funnel_exit"
        table.loc[(table.method == "proposed") & (table.env == "e4"), "sat_status"] = "funnel_exit"
        table["mc_funnel_exits"] = [0, 1, 0, 0, 0, 0, 0] + ([0] * 7 if das else [])
    return table


def test_a_method_infeasible_everywhere_is_counted_not_dropped():
    table = _table(das=False)
    table["feasible"], table["status"] = False, "Infeasible_Problem_Detected"
    doc = claims(table, **BOOT)
    empty = {"value": None, "ci95": [None, None], "n": 0}
    tally = {"holds": 0, "of": 0, "environments": 7, "not_evaluated": {"infeasible:Infeasible_Problem_Detected": 7}}
    assert doc["feasible"] == {"proposed": 0}
    assert doc["C1"] == {"proposed": {**empty, **tally, "peak_max": None, "undetermined_tube_exit": 0, "tube_exit": 0}}
    assert doc["C4"] == {"proposed": {**empty, **tally, "random_only": empty, "worst_only": empty, "runs_per_tube": 0}}
    assert doc["proposed_certified"] == {"proposed": {"holds": 0, "of": 0, "proved": 0}}
    assert [b["of"] for b in doc["C1_by_straight_overlap"]["proposed"]] == [0, 0, 0, 0]
    # no environment compared: the reduction table still has its columns
    assert list(reduction_table(_table().query("env == 'e3'"), "proposed", "das").columns) == [
        "env", "reduction_total", "reduction_u1", "reduction_u2"]


def _g(v: float) -> float:
    return float(f"{v:.6g}")  # 6 significant digits, as the module reports


def _boot(flags, stat: str = "mean") -> dict:
    """The percentile bootstrap by its definition: seeded resamples of the environments."""
    x = np.asarray(flags, dtype=float)
    rng = np.random.default_rng(BOOT["bootstrap_seed"])
    idx = rng.integers(0, x.size, size=(BOOT["bootstrap_n"], x.size))
    f = (lambda a: a.mean(axis=1)) if stat == "mean" else (lambda a: np.median(a, axis=1))
    lo, hi = np.quantile(f(x[idx]), [0.025, 0.975])
    value = x.mean() if stat == "mean" else np.median(x)
    return {"value": _g(value), "ci95": [_g(lo), _g(hi)], "n": int(x.size)}


def _share(flags, *, holds, not_evaluated, **extra) -> dict:
    assert sum(flags) == holds
    return {**_boot(flags), "holds": holds, "of": len(flags), "environments": 7, "not_evaluated": not_evaluated, **extra}


def test_every_claim_of_the_hand_built_table():
    doc = claims(_table(), **BOOT)
    assert {k: doc[k] for k in ("format", "environments", "methods", "inputs", "claims", "sources", "not_evaluated")} == {
        "format": "stt-population-claims/1", "environments": 7, "methods": ["proposed", "das"], "inputs": ["u1", "u2"],
        "claims": CLAIMS, "sources": SOURCES, "not_evaluated": {}}
    assert doc["feasible"] == {"proposed": 6, "das": 6}
    proposed_infeasible = {"infeasible:Infeasible_Problem_Detected": 1}
    # C1 over e0 e1 e4 e5 e6: peak <= 1 in e0, e1 (exactly 1), e5, e6; e2 left its tube at a
    # peak of 0.9: its demand is not measured, so it is undetermined (stt.analysis.claims), as
    # the reproduction report reads such a run
    assert doc["C1"] == {"proposed": _share([1, 1, 0, 1, 1], holds=4, undetermined_tube_exit=1, peak_max=1.2, tube_exit=1,
                                            not_evaluated={**proposed_infeasible, "tube_exit": 1})}
    assert doc["C1_by_straight_overlap"] == {"proposed": [
        {"straight_overlap": "0 (straight line clear)", "holds": 2, "of": 2, "peak_median": 0.65},   # e0, e5
        {"straight_overlap": "(0, 0.25] m", "holds": 2, "of": 2, "peak_median": 0.975},             # e1, e6
        {"straight_overlap": "(0.25, 0.5] m", "holds": 0, "of": 1, "peak_median": 0.9},             # e2
        {"straight_overlap": "> 0.5 m", "holds": 0, "of": 1, "peak_median": 1.2}]}                  # e4
    # C4: saturated run completed and no random or worst-case exit: e0, e5, e6 (e1 has one of each)
    assert doc["C4"] == {"proposed": _share([1, 0, 0, 0, 1, 1], holds=3, not_evaluated=proposed_infeasible,
                                            random_only=_boot([1, 0, 1, 0, 1, 1]), worst_only=_boot([1, 0, 0, 0, 1, 1]),
                                            runs_per_tube=6)}
    assert doc["proposed_certified"] == {"proposed": {"holds": 5, "of": 6, "proved": 3}}
    # C2: measured where the peak exceeded u_max or the run completed (e2 left its tube at 0.7: not measured)
    assert doc["C2"] == {"das": _share([1, 0, 1, 1, 0], holds=3, undetermined_tube_exit=1, peak_median=1.15,
                                       not_evaluated={"infeasible:Maximum_Iterations_Exceeded": 1, "tube_exit": 1})}
    assert doc["C5"] == {"das": _share([0, 1, 0, 0, 1, 1], holds=3, obstacle_failures=2, actuator_failures=2,
                                       not_evaluated={"infeasible:Maximum_Iterations_Exceeded": 1})}


def test_the_effort_reduction_of_the_hand_built_table():
    # compared where both completed: e0, e1, e5, e6; totals 1 - 30/70, 1 - 52/80, 1 - 12/20 = 0.4 exactly
    # (each input 0.4 too: the claim holds there), 0
    red = reduction_table(_table(), "proposed", "das")
    assert list(red.columns) == ["env", "reduction_total", "reduction_u1", "reduction_u2"]
    assert list(red["env"]) == ["e0", "e1", "e5", "e6"]
    np.testing.assert_allclose(red["reduction_total"], [4 / 7, 0.35, 0.4, 0.0], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(red["reduction_u1"], [0.75, 0.35, 0.4, 0.0], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(red["reduction_u2"], [1 / 3, 0.35, 0.4, 0.0], rtol=1e-14, atol=1e-15)
    # both runs must have completed: a completed baseline run (e3) does not bring in an infeasible proposed one
    table = _table()
    table.loc[(table.method == "das") & (table.env == "e3"), "sim_status"] = "completed"
    assert list(reduction_table(table, "proposed", "das")["env"]) == ["e0", "e1", "e5", "e6"]
    c3 = claims(_table(), **BOOT)["C3"]
    assert list(c3) == ["proposed vs das"]
    total_40, each_30 = [1, 0, 1, 0], [1, 1, 1, 0]
    assert c3["proposed vs das"] == {
        "n": 4, "environments": 7, "not_compared": 3,
        "median": _boot([4 / 7, 0.35, 0.4, 0.0], stat="median"),
        "iqr": [_g(0.75 * 0.35), _g(0.4 + 0.25 * (4 / 7 - 0.4))],
        "share_total_ge_40": _boot(total_40), "share_each_input_ge_30": _boot(each_30),
        "share_claim": _boot([1, 0, 1, 0]), "share_negative": 0.0,
        "median_u1": _g((0.35 + 0.4) / 2), "median_u2": _g((1 / 3 + 0.35) / 2)}
    assert c3["proposed vs das"]["median"]["value"] == 0.375


def test_a_cascade_counts_its_funnel_exits():
    doc = claims(_table(cascade=True), **BOOT)
    c1, c4 = doc["C1"]["proposed"], doc["C4"]["proposed"]
    # e2's run left a funnel at a peak of 0.9: undetermined for C1, like a tube exit
    assert (c1["holds"], c1["of"], c1["tube_exit"], c1["funnel_exit"], c1["undetermined_tube_exit"]) == (4, 5, 0, 1, 1)
    assert (c4["holds"], c4["of"], c4["funnel_exits"], c4["saturated_funnel_exit"]) == (3, 6, 1, 1)
    plain = claims(_table(), **BOOT)
    assert "funnel_exit" not in plain["C1"]["proposed"] and "funnel_exits" not in plain["C4"]["proposed"]
    assert "saturated_funnel_exit" not in plain["C4"]["proposed"]


def test_claims_without_a_baseline_are_listed_with_the_reason():
    doc = claims(_table(das=False), **BOOT)
    assert doc["not_evaluated"] == {"C2": "population.methods has no Das et al. variant",
                                    "C5": "population.methods has no Das et al. variant",
                                    "C3": "needs a proposed method and a Das et al. variant in population.methods"}
    assert doc["C2"] == doc["C3"] == doc["C5"] == {}
    assert doc["C1"]["proposed"]["holds"] == 4
    only_das = claims(_table().query("method == 'das'"), **BOOT)["not_evaluated"]
    assert only_das == {"C1": "population.methods has no proposed method",
                        "C4": "population.methods has no proposed method",
                        "C3": "needs a proposed method and a Das et al. variant in population.methods"}


def test_each_input_reads_30_percent_as_met():
    red = pd.DataFrame({"env": ["a", "b", "c"], "reduction_total": [0.0, 0.0, 0.0],
                        "reduction_u1": [0.3, 0.3, 0.9], "reduction_u2": [0.3, 0.29, 0.3], "reduction_u3": [1.0, 1.0, 0.2]})
    assert list(_each_input(red, 0.3)) == [True, False, False]
    assert list(_each_input(red.drop(columns="reduction_u3"), 0.3)) == [True, False, True]


def test_bootstrap_of_a_share_and_of_a_median():
    x = [1.0, 0.0, 0.0, 1.0, 1.0]
    assert bootstrap(x, stat="mean", n=16, seed=5) == _boot(x)
    y = [3.0, 1.0, 2.0, 10.0]
    doc = bootstrap(y, stat="median", n=16, seed=5)
    assert doc == _boot(y, stat="median") and doc["value"] == 2.5
    assert bootstrap([], stat="mean", n=10, seed=0) == {"value": None, "ci95": [None, None], "n": 0}
    assert math.isclose(bootstrap([2.0 / 3.0], stat="mean", n=10, seed=0)["value"], 0.666667, rel_tol=0, abs_tol=0)


def test_a_reported_number_has_6_significant_digits_and_no_number_is_none():
    assert [reported(None), reported(NAN), reported(float("inf")), reported(np.float64("-inf"))] == [None] * 4
    assert [reported(2 / 3), reported(np.float64(1234567.8)), reported(3), reported(-0.0001234567)] == [
        0.666667, 1234570.0, 3.0, -0.000123457]


@pytest.mark.parametrize("cell", [True, np.bool_(True), "True"])
def test_a_feasible_cell_is_read_in_each_form(cell):
    table = _table(das=False)
    table.loc[table.env == "e3", "feasible"] = cell
    table.loc[table.env == "e3", ["sim_status", "peak_over_u_max", "sat_status", "mc_runs"]] = ["completed", 0.1, "completed", 4]
    assert claims(table, **BOOT)["feasible"]["proposed"] == 7


def test_every_interval_of_the_claims_is_drawn_from_the_given_seed(monkeypatch):
    """Every bootstrap the claims take gets the population's seed and resample count (a
    dropped seed would make the report change from one run to the next)."""
    import stt.studies.population.claims as module

    calls = []

    def recording(values, *, stat, n, seed):
        calls.append((stat, n, seed))
        return bootstrap(values, stat=stat, n=n, seed=seed)

    monkeypatch.setattr(module, "bootstrap", recording)
    claims(_table(), **BOOT)
    assert len(calls) >= 10 and {"mean", "median"} <= {stat for stat, _, _ in calls}
    assert {(n, seed) for _, n, seed in calls} == {(BOOT["bootstrap_n"], BOOT["bootstrap_seed"])}
