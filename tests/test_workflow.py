"""The Snakemake workflow end to end, in a temporary copy of the repository.

Runs snakemake in a subprocess (as a user would), so these are the slowest tests.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pandas as pd
import pytest
import yaml
from workflow_helpers import SNAKEMAKE, copy_repo, private_copy, shared_run, snakemake

from stt.analysis.report import parse_table_tex

REPO = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.workflow


def planned_rules(proc: subprocess.CompletedProcess) -> set[str]:
    """Rule names in the dry-run's job table."""
    text = proc.stdout + proc.stderr
    rules, in_table = set(), False
    for line in text.splitlines():
        parts = line.split()
        if parts[:2] == ["job", "count"]:
            in_table = True
            continue
        if in_table:
            if len(parts) == 2 and parts[1].isdigit() and parts[0] != "total":
                rules.add(parts[0])
            elif parts and parts[0] == "total":
                break
    return rules


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory) -> Path:
    """A private copy of the session's clean paper run (the tests here add config files)."""
    return private_copy(shared_run(tmp_path_factory, "paper"), tmp_path_factory.mktemp("run1") / "work")


ARTIFACTS = [
    "results/paper/tubes/proposed.json",
    "results/paper/tubes/das.json",
    "results/paper/certificates/proposed.json",
    "results/paper/certificates/das.json",
    "results/paper/logs/proposed.mcap",
    "results/paper/logs/das.mcap",
    "results/paper/logs/proposed-saturated.mcap",
    "results/paper/effort.csv",
    "results/paper/effort_limit.json",
    "results/paper/replay.csv",
    "results/paper/robustness.csv",
    "results/paper/robustness_runs.csv",
    "results/paper/claim_robustness.csv",
    "results/paper/claim_robustness_summary.json",
    "results/paper/logs/foxglove_layout.json",
    "paper_figures/fig1.pdf",
    "paper_figures/fig1.png",
    "paper_figures/fig2.pdf",
    "paper_figures/fig2.png",
    "paper_figures/table.tex",
    "paper_figures/reproduction.md",
    "paper_figures/animation.gif",
]


def test_every_artifact_is_produced(paper_run):
    missing = [a for a in ARTIFACTS if not (paper_run / a).is_file() or (paper_run / a).stat().st_size == 0]
    assert not missing, missing
    leftovers = [p for p in paper_run.rglob(".*.tmp")] + [p for p in paper_run.rglob(".*.json")]
    assert not leftovers, f"temporary files left behind: {leftovers}"


def test_effort_csv_columns_and_table_agree(paper_run):
    effort = pd.read_csv(paper_run / "results/paper/effort.csv")
    assert list(effort.columns[:6]) == ["method", "input", "u_min", "u_max", "sum_sq", "int_sq_dt"]
    parsed = parse_table_tex((paper_run / "paper_figures/table.tex").read_text())
    for row in effort.itertuples(index=False):
        for col in ("u_min", "u_max", "sum_sq"):
            assert parsed[(row.input, col, row.method)] == pytest.approx(round(getattr(row, col), 3), abs=5e-4)


def test_reproduction_report_sets_each_run_beside_the_effort_limit(paper_run):
    limit = json.loads((paper_run / "results/paper/effort_limit.json").read_text())
    effort = pd.read_csv(paper_run / "results/paper/effort.csv")
    report = (paper_run / "paper_figures/reproduction.md").read_text()
    section = report.split("## Effort against the physical limit")[1].split("\n## ")[0]
    low, best = limit["lower_bound"]["dual_bound"], limit["best"]["total"]
    assert limit["status"] == "ok" and low <= best
    assert f"Limit bracket: [{low:.9g}, {best:.9g}]" in section
    for method, name in (("proposed", "proposed"), ("das", "Das et al.")):
        rows = effort[effort["method"] == method]
        total = float(rows["int_sq_dt"].sum())
        assert all(f"{v:.3f}" in section for v in rows["int_sq_dt"]) and f"{total:.3f}" in section
        assert f"the {name} run needs {total / best:.2f} times the limit" in section, section
    print(section)


def test_rerun_with_nothing_changed_runs_nothing(paper_run):
    proc = snakemake(paper_run, "-n", "-j2")
    assert planned_rules(proc) == set(), proc.stdout


def _override(work: Path, name: str, change) -> Path:
    cfg = yaml.safe_load((work / "config/config.yaml").read_text())
    change(cfg)
    path = work / f"{name}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def test_changing_the_gain_reruns_simulation_not_synthesis(paper_run):
    """The paper's reading does not depend on K; the sufficient tube does (its row is the
    saturated law's authority), so only it is synthesized and certified again."""
    path = _override(paper_run, "gain", lambda c: c["controller"].update(K=[2.0, 2.0]))
    proc = snakemake(paper_run, "-n", "-j2", "--configfile", str(path))
    rules = planned_rules(proc)
    assert {"simulate", "simulate_saturated", "effort_table", "figures"} <= rules
    assert "effort_limit" not in rules
    for rule in ("synthesize", "certify"):
        jobs = re.findall(rf"rule {rule}:\n(?:.*\n)*?\s+wildcards: method=(\S+)", proc.stdout)
        assert jobs == ["proposed-sound"], (rule, jobs)


def test_changing_an_obstacle_reruns_everything(paper_run):
    def move(c):
        c["task"]["obstacles"][0]["upper"] = [4.4, 2.7]

    path = _override(paper_run, "obstacle", move)
    rules = planned_rules(snakemake(paper_run, "-n", "-j2", "--configfile", str(path)))
    assert {"synthesize", "certify", "simulate", "simulate_saturated", "effort_table", "figures", "latex_table"} <= rules


#: Outputs two runs of one config must give byte for byte (docs/design.md section 5).
DETERMINISTIC = ["results/paper/effort.csv", "paper_figures/table.tex", "results/paper/effort_limit.json",
                 "results/paper/tubes/proposed.json", "results/paper/tubes/das.json", "results/paper/logs/proposed.mcap",
                 "results/paper/logs/das.mcap", "results/paper/logs/proposed-saturated.mcap", "paper_figures/fig1.png",
                 "paper_figures/fig2.pdf", "paper_figures/animation.gif"]


@pytest.mark.parametrize(
    "change, key",
    [
        (lambda c: c["controller"].update(K=[-1.5, 1.5]), "controller.K[0]"),
        (lambda c: c.update(gains=[1.0]), "gains"),
        (lambda c: c["simulation"].update(dt="fast"), "simulation.dt"),
    ],
)
def test_invalid_config_is_refused_before_any_job(tmp_path, change, key):
    work = copy_repo(tmp_path)
    path = _override(work, "bad", change)
    proc = snakemake(work, "-j2", "--configfile", str(path), check=False)
    assert proc.returncode != 0
    assert key in proc.stdout + proc.stderr
    assert not (work / "results").exists() and not (work / "paper_figures").exists()


def test_snakemake_lint_is_clean(paper_run):
    proc = snakemake(paper_run, "--lint", check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_an_infeasible_task_fails_its_job_with_the_reason_and_leaves_no_tube(tmp_path):
    work = copy_repo(tmp_path)
    path = _override(work, "weak", lambda c: c["controller"].update(u_max=[0.1, 0.1]))
    proc = snakemake(work, "results/paper/tubes/proposed.json", "-j2", "--configfile", str(path), check=False)
    text = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "synthesize" in text and "IPOPT status" in text and "actuator" in text
    tubes = work / "results/paper/tubes"
    assert not tubes.exists() or not list(tubes.iterdir()), "a tube (or a temporary file) was left behind"


def test_a_killed_run_reruns_to_completion_with_valid_outputs_and_the_clean_runs_bytes(paper_run, tmp_path):
    import json
    import os
    import signal
    import time

    from stt.logs.writer import validate_log

    # The clean run with its tubes, certificates and logs gone: the run below synthesizes,
    # certifies and simulates again, with the figures, tables and studies that read them (the
    # robustness study, the effort limit and the replay read neither and are not redone).
    work = private_copy(paper_run, tmp_path / "work")
    for name in ("tubes", "certificates", "logs"):
        shutil.rmtree(work / "results/paper" / name)
    proc = subprocess.Popen([str(SNAKEMAKE), "-j2"], cwd=work, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not list((work / "results/paper/logs").glob("*.mcap")):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # the worst case: no chance to clean up
    proc.wait()
    snakemake(work, "--unlock")
    snakemake(work, "-j2")
    # A SIGKILL can leave a writer's hidden temporary file (stt.io.atomic); outputs are the rest.
    for log in (work / "results/paper/logs").glob("[!.]*.mcap"):
        validate_log(log)
    for doc in list((work / "results/paper").rglob("*.json")):
        json.loads(doc.read_text())
    missing = [a for a in ARTIFACTS if not (work / a).is_file()]
    assert not missing, missing
    # The run killed and resumed is a second clean run from the same config: its outputs are
    # the session's clean run's, byte for byte.
    clean = paper_run
    assert [rel for rel in DETERMINISTIC if (clean / rel).read_bytes() != (work / rel).read_bytes()] == []
