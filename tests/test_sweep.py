"""Sweeps (stt.studies.sweep, workflow/rules/sweep.smk), the claim-robustness study and the SLURM profile.

Spec expansion and the batch / claim-robustness functions run in process; a small sweep,
the refusal of an invalid point, the SLURM dry run and the ``--config`` behaviour run
snakemake in a temporary copy of the repository (as a user would).
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pandas as pd
import pytest
import yaml
from workflow_helpers import (
    TINY_SWEEP_ARGS,
    TINY_SWEEP_FILES,
    cluster_extra_env,
    copy_repo,
    private_copy,
    shared_run,
    snakemake,
)

from stt.config.scenario import Scenario
from stt.config.validate import ConfigError, validate_config
from stt.io.atomic import write_csv
from stt.studies.sweep import (
    batches,
    check_claim_robustness,
    claim_robustness,
    claim_robustness_summary,
    expand_sweep,
    run_batch,
    summarize,
)

REPO = Path(__file__).resolve().parents[1]
BASE = yaml.safe_load((REPO / "config" / "config.yaml").read_text())


def with_sweep(**sweep) -> dict:
    cfg = yaml.safe_load(yaml.safe_dump(BASE))
    cfg["sweep"] = {"name": "t", **sweep}
    return validate_config(cfg)


# ----------------------------------------------------------------------------- spec expansion


def test_grid_is_the_product_in_order_with_broadcasting():
    spec, points = expand_sweep(with_sweep(parameters={"controller.u_max": [0.5, 1.0], "controller.K": [1, [2.0, 3.0], 3]}))
    assert spec.size == len(points) == 6
    assert [p.index for p in points] == list(range(6))
    # u_max varies slowest (listed first), K fastest; scalars broadcast to both axes
    assert [p.config["controller"]["u_max"] for p in points] == [[0.5, 0.5]] * 3 + [[1.0, 1.0]] * 3
    assert [p.config["controller"]["K"] for p in points] == [[1, 1], [2.0, 3.0], [3, 3]] * 2
    assert points[0].id == "000-u_max=0.5,K=1"
    assert points[4].columns == {"u_max": 1.0, "K": "[2.0, 3.0]"}  # not one number: JSON text
    # everything else is the base config, validated (defaults filled)
    assert points[0].config["task"] == validate_config(BASE)["task"]
    assert "sweep" not in points[0].config and "run" not in points[0].config


def test_per_axis_values_get_a_column_per_axis():
    _, points = expand_sweep(with_sweep(parameters={"controller.u_max": [[0.8, 1.2], [1.0, 1.0]]}))
    assert points[0].columns == {"u_max[0]": 0.8, "u_max[1]": 1.2}
    assert points[1].config["controller"]["u_max"] == [1.0, 1.0]


def test_set_and_follow():
    spec, points = expand_sweep(with_sweep(
        set={"simulation.disturbance": {"model": "random", "seed": 3, "hold_s": 0.25}},
        parameters={"simulation.disturbance.bound": [0.0, 0.1]},
        follow={"system.d_up": "simulation.disturbance.bound"},
    ))
    assert points[1].config["simulation"]["disturbance"] == {"model": "random", "seed": 3, "hold_s": 0.25, "bound": [0.1, 0.1]}
    assert points[1].config["system"]["d_up"] == [0.1, 0.1]
    assert points[0].config["system"]["d_up"] == [0.0, 0.0]
    assert [p.id for p in points] == ["000-bound=0", "001-bound=0.1"]


def test_labels_are_the_shortest_unique_suffix():
    spec, points = expand_sweep(with_sweep(parameters={"synthesis.proposed.degree": [6], "synthesis.das.degree": [4]}))
    assert spec.labels == {"synthesis.proposed.degree": "proposed.degree", "synthesis.das.degree": "das.degree"}
    assert points[0].config["synthesis"]["proposed"]["degree"] == 6 and points[0].config["synthesis"]["das"]["degree"] == 4


@pytest.mark.parametrize(
    "sweep, expected",
    [
        ({"parameters": {"controller.u_max": [1.0, -0.5]}}, ["sweep t, point 001-u_max=-0.5", "controller.u_max[0]"]),
        ({"parameters": {"synthesis.proposed.degree": [7, 0]}}, ["point 001-degree=0", "synthesis.proposed.degree"]),
        ({"parameters": {"simulation.disturbance.bound": [0.1]}, "follow": {"system.d_up": "simulation.disturbance.bnd"}},
         ["point 000-bound=0.1", "sweep.follow.system.d_up"]),
        ({"parameters": {"controller.umax": [1.0]}}, ["sweep.parameters.controller.umax", "not a key"]),
        ({"parameters": {"run": ["x"]}}, ["sweep.parameters.run", "cannot be changed"]),
        ({"parameters": {"controller.u_max": [1.0]}, "frontier": {"parameter": "controller.K"}}, ["sweep.frontier.parameter"]),
        ({"parameters": {"controller.u_max": [1.0]}, "plot": {"ys": ["u3_peak"]}}, ["sweep.plot.ys", "u3_peak"]),
    ],
)
def test_invalid_sweeps_name_the_point_and_key(sweep, expected):
    with pytest.raises(ConfigError) as err:
        expand_sweep(with_sweep(**sweep))
    for text in expected:
        assert text in str(err.value)


def test_batches_keep_grid_order():
    _, points = expand_sweep(with_sweep(parameters={"controller.K": [1, 2, 3, 4, 5]}))
    assert [[p.index for p in b] for b in batches(points, 2)] == [[0, 1], [2, 3], [4]]


# ----------------------------------------------------------------------------- batch function


def test_batch_outputs_are_byte_identical_and_infeasible_points_are_rows(tmp_path):
    _, points = expand_sweep(with_sweep(parameters={"controller.u_max": [0.15, 1.0]}))
    params = [p.to_params() for p in points]  # what the rule passes through params:
    out = []
    for run in ("a", "b"):
        d = tmp_path / run
        run_batch(params, methods=["proposed", "das"], points_dir=d / "points", out_csv=d / "000.csv",
                  timings_csv=d / "000.timings.csv", batch="000")
        summarize([d / "000.csv"], [d / "000.timings.csv"], summary_csv=d / "summary.csv", timings_csv=d / "timings.csv",
                  points_dir=d / "points")
        out.append(d)
    a, b = out
    assert (a / "summary.csv").read_bytes() == (b / "summary.csv").read_bytes()
    assert (a / "000.csv").read_bytes() == (a / "summary.csv").read_bytes()
    for rel in ["points/001-u_max=1/tubes/proposed.json", "points/001-u_max=1/certificates/das.json",
                "points/001-u_max=1/logs/proposed.mcap", "points/000-u_max=0.15/point.json"]:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel
    table = pd.read_csv(a / "summary.csv")
    assert list(table["point"]) == ["000-u_max=0.15"] * 2 + ["001-u_max=1"] * 2
    assert list(table["method"]) == ["proposed", "das"] * 2
    bad = table.iloc[0]
    assert not bad["feasible"] and "proposed synthesis failed" in bad["message"] and pd.isna(bad["u1_peak"])
    assert not (a / "points/000-u_max=0.15/tubes/proposed.json").exists()
    assert (a / "points/000-u_max=0.15/logs/das.mcap").is_file()  # das does not see u_max
    ok = table.iloc[2]
    assert ok["feasible"] and ok["certificate_passed"] and not ok["tube_exit"]
    assert ok["peak_over_u_max"] == pytest.approx(max(ok["u1_peak"], ok["u2_peak"]) / 1.0)
    point = json.loads((a / "points/000-u_max=0.15/point.json").read_text())
    assert point["methods"]["proposed"]["feasible"] is False and point["parameters"] == {"controller.u_max": 0.15}
    times = pd.read_csv(a / "timings.csv")
    assert list(times["solver_built"]) == [True, False, False, False]  # one NLP build for the batch
    assert "synthesis_solve_s" in times and "synthesis_solve_s" not in table


# ----------------------------------------------------------------------------- claim robustness


def test_claim_robustness_rows_and_summary(tmp_path):
    import stt
    from stt.analysis.effort import effort_table

    cfg = validate_config(BASE)
    scenario = Scenario.from_config(cfg)
    for method in ("proposed", "das"):
        result = stt.synthesize(scenario, method=method)
        stt.simulate(scenario, result, out=tmp_path / f"{method}.mcap")
    das = cfg["synthesis"]["das"]
    grid = {"degrees": [das["degree"]], "sample_dts": [das["sample_dt"]], "seeds": [das["seed"] + 1, das["seed"]]}
    table, proposed = claim_robustness(Scenario.from_config(cfg), tmp_path / "proposed.mcap", **grid)
    assert list(table["seed"]) == sorted(grid["seeds"])  # fixed row order
    # the paper's own variant reproduces the paper run's das log and its reduction
    paper = effort_table({"proposed": str(tmp_path / "proposed.mcap"), "das": str(tmp_path / "das.mcap")})
    row = table[table["seed"] == das["seed"]].iloc[0]
    d = paper[paper["method"] == "das"].set_index("input")
    p = paper[paper["method"] == "proposed"].set_index("input")
    assert row["feasible"] and row["das_status"] == "completed"
    assert row["das_u1_sum_sq"] == pytest.approx(d.loc["u1", "sum_sq"], rel=1e-12)
    assert row["das_u2_peak"] == pytest.approx(max(abs(d.loc["u2", "u_min"]), abs(d.loc["u2", "u_max"])), rel=1e-12)
    assert row["reduction_total"] == pytest.approx(1 - p["sum_sq"].sum() / d["sum_sq"].sum(), rel=1e-12)
    assert row["reduction_u1"] == pytest.approx(1 - p.loc["u1", "sum_sq"] / d.loc["u1", "sum_sq"], rel=1e-12)
    under = all(proposed[f"u{i}_peak"] <= 1.0 for i in (1, 2))
    over = row["das_u1_peak"] > 1.0 or row["das_u2_peak"] > 1.0
    assert row["proposed_under_das_over"] == (under and over)
    summary = claim_robustness_summary(table, proposed, grid=grid, paper_das=das)
    assert summary["n_variants"] == 2 and summary["n_feasible"] + summary["n_infeasible"] == 2
    assert summary["paper_variant"]["reduction_total"] == pytest.approx(row["reduction_total"], rel=1e-8)
    reductions = table["reduction_total"].dropna()
    assert summary["reduction_total"]["min"] == pytest.approx(reductions.min(), rel=1e-8)
    assert summary["proposed_under_das_over"]["count"] == int((table["proposed_under_das_over"] == True).sum())  # noqa: E712
    json.dumps(summary, allow_nan=False)
    write_csv(table, tmp_path / "a.csv")
    write_csv(claim_robustness(Scenario.from_config(cfg), tmp_path / "proposed.mcap", **grid)[0], tmp_path / "b.csv")
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()


def test_claim_robustness_defaults_and_sample_step_check():
    cfg = validate_config(BASE)
    assert cfg["claim_robustness"] == {"degrees": [3, 4, 5], "sample_dts": [0.25, 0.4, 0.5], "seeds": [0, 1, 2, 3, 4]}
    cfg["claim_robustness"]["sample_dts"] = [0.5, 100.0]
    with pytest.raises(ConfigError, match=r"claim_robustness\.sample_dts\[1\]"):
        check_claim_robustness(cfg)


# ----------------------------------------------------------------------------- workflow


def job_counts(proc: subprocess.CompletedProcess) -> dict[str, int]:
    counts, in_table = {}, False
    for line in (proc.stdout + proc.stderr).splitlines():
        parts = line.split()
        if parts[:2] == ["job", "count"]:
            in_table = True
        elif in_table and len(parts) == 2 and parts[1].isdigit():
            if parts[0] == "total":
                break
            counts[parts[0]] = int(parts[1])
    return counts


@pytest.fixture(scope="module")
def tiny_sweep(tmp_path_factory) -> Path:
    """The session's tiny sweep (shared with the cluster test, tests/test_cluster.py)."""
    return shared_run(tmp_path_factory, "tiny-sweep", *TINY_SWEEP_ARGS, files=TINY_SWEEP_FILES)


@pytest.mark.workflow
def test_small_sweep_end_to_end(tiny_sweep):
    out = tiny_sweep / "results/sweeps/tiny"
    table = pd.read_csv(out / "summary.csv")
    assert list(table["point"]) == ["000-u_max=0.15"] * 2 + ["001-u_max=0.8"] * 2 + ["002-u_max=1.2"] * 2
    assert list(table.columns[:3]) == ["point", "u_max", "method"]
    infeasible = table[(table["u_max"] == 0.15) & (table["method"] == "proposed")].iloc[0]
    assert not infeasible["feasible"] and "proposed synthesis failed" in infeasible["message"]
    assert table.drop(index=infeasible.name)["feasible"].all()
    for row in table[table["feasible"]].itertuples():
        for sub, ext in (("tubes", "json"), ("certificates", "json"), ("logs", "mcap")):
            assert (out / "points" / row.point / sub / f"{row.method}.{ext}").is_file()
    assert len(pd.read_csv(out / "timings.csv")) == 6
    assert sorted(p.name for p in (out / "batches").glob("*.csv")) == ["000.csv", "000.timings.csv", "001.csv", "001.timings.csv"]
    for name in ("summary.png", "summary.pdf"):
        assert (out / name).stat().st_size > 0
    frontier = json.loads((out / "frontier.json").read_text())
    group = frontier["groups"][0]
    assert group["grid_smallest_feasible"] == 0.8 and group["status"] == "bracketed"
    assert 0.15 <= group["lower"] < group["upper"] == frontier["frontier"] <= 0.8
    assert group["upper"] - group["lower"] <= 1e-3
    steps = group["bisection"]
    assert steps and all(s["feasible"] == (s["value"] >= frontier["frontier"]) for s in steps)  # monotone
    assert not list(tiny_sweep.rglob(".*.tmp")), "temporary files left behind"


@pytest.mark.workflow
def test_small_sweep_reruns_nothing(tiny_sweep, tmp_path):
    work = private_copy(tiny_sweep, tmp_path / "work")
    assert job_counts(snakemake(work, "-n", *TINY_SWEEP_ARGS)) == {}


@pytest.mark.workflow
def test_invalid_sweep_point_is_refused_before_any_job(tmp_path):
    work = copy_repo(tmp_path)
    bad = {"sweep": {"name": "bad", "parameters": {"controller.u_max": [1.0, 0.0]}}}
    (work / "bad.yaml").write_text(yaml.safe_dump(bad))
    proc = snakemake(work, "-j2", "--configfile", "bad.yaml", check=False)
    assert proc.returncode != 0
    assert "point 001-u_max=0" in proc.stdout + proc.stderr and "controller.u_max[0]" in proc.stdout + proc.stderr
    assert not (work / "results").exists()


@pytest.mark.workflow
def test_slurm_profile_dry_run_plans_the_sweep(tmp_path):
    """No sbatch, sinfo or sacct is needed: -n plans the jobs with the profile's resources."""
    work, env = copy_repo(tmp_path), cluster_extra_env()
    proc = snakemake(work, "-n", "--profile", "profiles/slurm", "--configfile", "config/sweeps/u_max.yaml", env=env)
    counts = job_counts(proc)
    assert counts == {"sweep_batch": 2, "sweep_summary": 1, "sweep_plot": 1, "sweep_frontier": 1, "all": 1}, counts
    text = proc.stdout + proc.stderr
    batch_jobs = text.split("rule sweep_batch:")[1:]
    assert len(batch_jobs) == 2
    for job in batch_jobs:
        resources = next(line for line in job.splitlines() if line.strip().startswith("resources:"))
        assert "runtime=30" in resources and "mem_mb=3000" in resources and "cpus_per_task=1" in resources
    paper = job_counts(snakemake(work, "-n", "--profile", "profiles/slurm", env=env))
    # proposed, das and the sufficient tube (proposed-sound)
    assert paper.get("claim_robustness") == 1 and paper.get("synthesize") == 3


@pytest.mark.workflow
def test_sweep_mode_lint_is_clean(tmp_path):
    work = copy_repo(tmp_path)
    proc = snakemake(work, "--lint", "--configfile", "config/sweeps/u_max.yaml", check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.workflow
def test_config_on_the_command_line(tmp_path):
    """--config takes top-level KEY=VALUE: numbers, booleans and YAML lists of strings work;
    a dotted key is refused by Snakemake, and nested YAML values arrive as strings (YAML
    BaseLoader), so nested numbers go through --configfile."""
    work = copy_repo(tmp_path)
    proc = snakemake(work, "-n", "--config", "run=foo", "methods=[proposed]")
    assert "results/foo/logs/proposed.mcap" in proc.stdout and "results/foo/logs/das.mcap" not in proc.stdout
    dotted = snakemake(work, "-n", "--config", "controller.u_max=[0.8,0.8]", check=False)
    assert dotted.returncode != 0 and "must start with a valid identifier" in dotted.stdout + dotted.stderr
    nested = snakemake(work, "-n", "--config", "controller={u_max: [0.8, 0.8]}", check=False)
    assert nested.returncode != 0
    assert "controller.u_max[0]: '0.8' is not of type 'number'" in nested.stdout + nested.stderr
    (work / "u.yaml").write_text("controller: {u_max: [0.8, 0.8]}\nrun: u08\n")
    ok = snakemake(work, "-n", "--configfile", "u.yaml")
    assert "results/u08/tubes/proposed.json" in ok.stdout
