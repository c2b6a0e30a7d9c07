"""The paper's claims defined once (stt.analysis.claims), by hand at their boundaries, and the
three places that judge them (the reproduction report, the claim-robustness rows, a
population) agreeing on the same runs, exits included."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from stt.analysis.claims import (
    EFFORT_REDUCTION,
    EXCEEDS_LIMIT,
    WITHIN_LIMIT,
    Claim,
    exceeds_limit,
    reduction,
    reduction_holds,
    within_limit,
)
from stt.analysis.reproduction import claims as report_claims
from stt.studies.population.claims import CLAIM_SET, CLAIMS, SubjectClaim, claims_document
from stt.studies.population.claims import claims as population_claims
from stt.studies.population.report import report_markdown

ABOVE = float(np.nextafter(1.0, 2.0))


@pytest.mark.parametrize("completed, peak, expected", [
    (True, 0.9, True), (True, 1.0, True), (True, ABOVE, False),  # u_max itself is within
    (False, 0.9, None), (False, 1.0, None),  # left the tube before its demand was measured
    (False, ABOVE, False), (False, 3.0, False),  # above u_max before the exit: decided
])
def test_within_limit_by_hand(completed, peak, expected):
    assert within_limit(completed, peak).verdict() is expected


@pytest.mark.parametrize("completed, peak, expected", [
    (True, 1.0, False), (True, ABOVE, True), (True, 0.2, False),
    (False, 1.0, None), (False, 0.5, None), (False, ABOVE, True),
])
def test_exceeds_limit_by_hand(completed, peak, expected):
    assert exceeds_limit(completed, peak).verdict() is expected


def test_a_run_without_a_peak_decides_nothing():
    """A run that stopped before its first sample has no peak (None, NaN in a table)."""
    assert within_limit(False, None).verdict() is None and exceeds_limit(False, None).verdict() is None
    assert within_limit([False, True], [None, 0.5]).verdict(1) is True
    assert within_limit(False, float("nan")).verdict() is None


def test_judgements_are_element_wise():
    j = within_limit([True, False, False], [0.5, 0.5, 2.0])
    assert [j.verdict(i) for i in range(3)] == [True, None, False]
    assert exceeds_limit([False, True], [0.5, 2.0]).verdict(1) is True


def test_reduction_by_hand():
    total, each = reduction([1.0, 3.0], [2.0, 8.0])
    assert total == pytest.approx(0.6, abs=1e-15) and each == pytest.approx([0.5, 0.625], abs=1e-15)
    totals, eaches = reduction([[1.0, 3.0], [4.0, 4.0]], [[2.0, 8.0], [4.0, 8.0]])
    assert totals == pytest.approx([0.6, 1 - 8 / 12]) and eaches[1] == pytest.approx([0.0, 0.5])


@pytest.mark.parametrize("total, each, expected", [
    (0.40, [0.30, 0.30], True), (0.60, [0.50, 0.70], True),
    (float(np.nextafter(0.40, 0.0)), [0.5, 0.5], False), (0.5, [float(np.nextafter(0.30, 0.0)), 0.9], False),
    (0.5, [0.9, 0.1], False),
])
def test_reduction_holds_at_its_thresholds(total, each, expected):
    assert bool(reduction_holds(total, each)) is expected


def test_reduction_holds_per_row():
    assert list(reduction_holds([0.5, 0.5], [[0.4, 0.4], [0.4, 0.2]])) == [True, False]


def test_the_population_states_the_paper_claims_as_defined():
    assert [CLAIMS[c.key] for c in (WITHIN_LIMIT, EXCEEDS_LIMIT, EFFORT_REDUCTION)] == [
        WITHIN_LIMIT.text, EXCEEDS_LIMIT.text, EFFORT_REDUCTION.text]
    assert EFFORT_REDUCTION.text == "effort reduction >= 40 % total and >= 30 % on each input"


def _effort_table(status: dict, peak: dict, sum_sq: dict) -> pd.DataFrame:
    rows = []
    for method in status:
        for i, inp in enumerate(("u1", "u2")):
            rows.append({"method": method, "input": inp, "status": status[method], "u_min": -peak[method][i],
                         "u_max": peak[method][i], "sum_sq": sum_sq[method][i]})
    return pd.DataFrame(rows)


def _population_table(status: dict, peak: dict, sum_sq: dict) -> pd.DataFrame:
    rows = []
    for method in status:
        rows.append({"env": "e0000", "method": method, "feasible": True, "status": "Solve_Succeeded",
                     "sim_status": status[method], "peak_over_u_max": max(peak[method]), "straight_overlap_m": 0.1,
                     "u1_sum_sq": sum_sq[method][0], "u2_sum_sq": sum_sq[method][1], "sat_status": "completed",
                     "mc_runs": 1, "mc_random_exits": 0, "mc_worst_exits": 0, "certificate_passed": True,
                     "certificate_proved": True, "certificate_failed": ""})
    return pd.DataFrame(rows)


@pytest.mark.parametrize("proposed_status, das_status, das_peak", [
    ("completed", "completed", (1.3, 2.0)),
    ("tube_exit", "completed", (1.3, 2.0)),  # the proposed run left its tube within u_max
    ("completed", "tube_exit", (0.4, 0.6)),  # the 3-D case: the baseline left after two samples
    ("completed", "tube_exit", (0.4, 1.5)),  # ... but above u_max first
])
def test_the_report_and_the_population_judge_a_run_alike(proposed_status, das_status, das_peak):
    status = {"proposed": proposed_status, "das": das_status}
    peak = {"proposed": (0.7, 0.9), "das": das_peak}
    sum_sq = {"proposed": (10.0, 20.0), "das": (30.0, 40.0)}
    report = {c["claim"].split(":")[0]: c["holds"] for c in report_claims(_effort_table(status, peak, sum_sq), u_max=[1.0, 1.0])}
    doc = population_claims(_population_table(status, peak, sum_sq), bootstrap_n=10, bootstrap_seed=0)

    def share(entry):  # a population of one: 1 holds, 0 does not, None undetermined
        return None if entry["of"] == 0 else bool(entry["holds"])

    assert report["proposed"] is share(doc["C1"]["proposed"])
    assert report["Das et al."] is share(doc["C2"]["das"])
    both = proposed_status == das_status == "completed"
    reduction_entry = doc["C3"]["proposed vs das"]
    assert reduction_entry["n"] == (1 if both else 0)
    effort = [c["holds"] for c in report_claims(_effort_table(status, peak, sum_sq), u_max=[1.0, 1.0])][-1]
    assert effort is (bool(reduction_entry["share_claim"]["value"] == 1.0) if both else None)


def test_the_report_and_the_population_read_the_same_claim_objects():
    """C1-C3 of the population are the stt.analysis.claims objects the report judges with."""
    assert [c.claim for c in CLAIM_SET[:3]] == [WITHIN_LIMIT, EXCEEDS_LIMIT, EFFORT_REDUCTION]
    assert EFFORT_REDUCTION.judge([True, False], [0.5, 0.9], [[0.4, 0.4], [0.9, 0.9]]).verdict(1) is None
    assert EFFORT_REDUCTION.judge(True, 0.5, [0.4, 0.2]).verdict() is False


class Headroom(SubjectClaim):
    """A toy claim, added as a user would add one: the subject's peak stays within 80 % of u_max."""

    claim = Claim("C6", "proposed tube needs at most 80 % of u_max", "a toy claim of this test",
                  lambda completed, peak: within_limit(completed, np.asarray(peak) / 0.8))

    def evaluate(self, pop, entry):
        ok = pop.feasible(entry.method)
        judged = self.claim.judge(ok["sim_status"] == "completed", ok["peak_over_u_max"].astype(float))
        return pop.share(pd.Series(judged.holds, index=ok.index)[judged.determined], entry.method)

    def failures(self, pop, entry):
        return [(-r["peak_over_u_max"], e, f"peak {r['peak_over_u_max']:.2f}")
                for e, r in pop.feasible(entry.method).iterrows() if r["peak_over_u_max"] > 0.8]

    def body(self, doc):
        return [f"- {m}: {c['holds']} of {c['of']}" for m, c in doc[self.key].items()]


def test_a_new_claim_is_one_class(tmp_path):
    """A claim added to the set is evaluated, tallied, listed with its worst cases and given
    its report section, with no other change."""
    toy = Headroom()
    table = pd.concat([_population_table({"proposed": "completed", "das": "completed"},
                                         {"proposed": (0.5, p), "das": (1.3, 2.0)},
                                         {"proposed": (10.0, 20.0), "das": (30.0, 40.0)}).assign(env=env)
                       for env, p in (("e0000", 0.7), ("e0001", 0.9), ("e0002", 0.95))], ignore_index=True)
    table.loc[(table.env == "e0002") & (table.method == "proposed"), "feasible"] = False
    table.loc[(table.env == "e0002") & (table.method == "proposed"), "status"] = "Infeasible_Problem_Detected"
    table.to_csv(tmp_path / "summary.csv", index=False)
    spec = {"name": "toy", "size": 3, "bootstrap": {"n": 10, "seed": 0}}
    doc = claims_document(tmp_path / "summary.csv", spec=spec, claim_set=(*CLAIM_SET, toy))
    assert doc["claims"]["C6"] == "proposed tube needs at most 80 % of u_max"
    assert doc["sources"]["C6"] == "a toy claim of this test"
    entry = doc["C6"]["proposed"]
    assert (entry["holds"], entry["of"], entry["not_evaluated"]) == (1, 2, {"infeasible:Infeasible_Problem_Detected": 1})
    assert doc["worst"]["C6 proposed"] == [{"env": "e0001", "why": "peak 0.90"}]
    assert doc["C1"] == claims_document(tmp_path / "summary.csv", spec=spec)["C1"]  # the others unchanged
    text = report_markdown(doc, name="toy", seed=0, worst=doc["worst"], figures=[], envs_dir="envs",
                           claim_set=(*CLAIM_SET, toy))
    assert "## C6: proposed tube needs at most 80 % of u_max (a toy claim of this test)\n\n- proposed: 1 of 2\n" in text
    assert "- **C6 proposed**: `e0001` (peak 0.90)" in text
    without = claims_document(tmp_path / "summary.csv", spec=spec)
    assert "C6" not in without and "C6" not in without["claims"]
