"""Tiny populations (3 environments) of the 3-D and the N = 2 scenario through the workflow, as
a user runs them: the scenario, its population spec and a file that shrinks it, merged by
``snakemake --configfile`` in that order (docs/design.md section 11).

What is asserted is bookkeeping, not a claim's share: every (environment, method) is a row,
the counts by status add up to environments x methods in every claim's tally, the m = 3 rows
carry a column per input, and the N = 2 rows count funnel exits under their own status.
"""

from __future__ import annotations

import json
import struct

import pandas as pd
import pytest
import yaml
from test_sweep import job_counts
from workflow_helpers import copy_repo, snakemake

pytestmark = pytest.mark.workflow

N_ENVS = 3
TINY = {"population": {"size": N_ENVS, "batch_size": 2, "bootstrap": {"n": 200}, "gallery": 3}}
SCENARIOS = {
    "aerial_3d": ("config/scenarios/aerial_3d.yaml", "config/populations/aerial_3d.yaml", 3, 1),
    "omni_acceleration": ("config/scenarios/omni_acceleration.yaml", "config/populations/omni_acceleration.yaml", 2, 2),
}
STATUSES = {"completed", "tube_exit", "funnel_exit"}


@pytest.fixture(scope="module", params=list(SCENARIOS))
def tiny(request, tmp_path_factory):
    name = request.param
    scenario, spec, m, order = SCENARIOS[name]
    work = copy_repo(tmp_path_factory.mktemp(name))
    (work / "tiny.yaml").write_text(yaml.safe_dump(TINY))
    args = ("--configfile", scenario, spec, "tiny.yaml")
    snakemake(work, "-j2", *args)
    out = work / "results" / "populations" / name
    doc = json.loads((out / "claims.json").read_text())
    print(f"\npopulation {name} ({N_ENVS} environments): feasible {doc['feasible']}")
    # The methods the population file asks for (the sufficient reading only for a first-order model).
    methods = yaml.safe_load((work / spec).read_text())["population"]["methods"]
    return {"work": work, "name": name, "args": args, "out": out, "doc": doc, "m": m, "order": order,
            "table": pd.read_csv(out / "summary.csv"), "methods": methods}


def test_every_environment_and_method_is_a_row_with_a_column_per_input(tiny):
    table, m = tiny["table"], tiny["m"]
    assert len(table) == N_ENVS * len(tiny["methods"])
    assert sorted(table["method"].unique()) == sorted(tiny["methods"])
    assert [c for c in table.columns if c.endswith("_sum_sq")] == [f"u{i + 1}_sum_sq" for i in range(m)]
    assert ("mc_funnel_exits" in table.columns) == (tiny["order"] > 1)
    for env in table["env"].unique():
        cfg = yaml.safe_load((tiny["out"] / "envs" / env / "config.yaml").read_text())
        assert all(len(o["lower"]) == m for o in cfg["task"]["obstacles"])


def test_counts_by_status_add_up_to_environments_times_methods(tiny):
    table, doc = tiny["table"], tiny["doc"]
    feasible = table["feasible"].astype(bool)
    assert set(table.loc[feasible, "sim_status"]) <= STATUSES
    by_status = table.assign(s=table["sim_status"].where(feasible, "infeasible:" + table["status"].astype(str)))
    assert int(by_status.groupby("s").size().sum()) == N_ENVS * len(tiny["methods"])
    for claim in ("C1", "C2", "C4", "C5"):
        assert doc[claim], claim
        for method, c in doc[claim].items():
            counted = c["of"] + sum(c["not_evaluated"].values())
            assert counted == N_ENVS, (claim, method, c)
    for c in doc["C3"].values():
        assert c["n"] + c["not_compared"] == N_ENVS
    proposed = table[feasible & (table["method"] == "proposed")]
    # A disturbance run counts once: tube and funnel exits are both exits, never dropped.
    assert (proposed["mc_random_exits"] + proposed["mc_worst_exits"] <= proposed["mc_runs"]).all()
    assert (proposed["mc_runs"] == 1 + 2 ** tiny["m"] + 1).all()  # 1 random, outward, 2^m corners
    if tiny["order"] > 1:
        assert (proposed["mc_funnel_exits"] <= proposed["mc_random_exits"] + proposed["mc_worst_exits"]).all()


def _png_size(path) -> tuple[int, int]:
    return struct.unpack(">II", path.read_bytes()[16:24])


def test_report_and_figures_are_built(tiny):
    figures = tiny["work"] / "paper_figures" / tiny["name"]
    report = (figures / "population.md").read_text()
    assert f"over {N_ENVS} environments" in report and "## C5" in report
    assert ("eight constant corners" in report) == (tiny["m"] == 3)
    for name in ("reduction_cdf.png", "peak_hist.png", *(f"gallery_C{i}.png" for i in range(1, 6))):
        assert (figures / name).stat().st_size > 0, name
    width, height = _png_size(figures / "gallery_C1.png")
    assert width == 1400 and height > 0


def test_rerun_with_nothing_changed_runs_nothing(tiny):
    assert job_counts(snakemake(tiny["work"], "-n", *tiny["args"])) == {}
