"""The scenarios beyond the paper (config/scenarios/), end to end from their configs:
the omnidirectional robot with acceleration inputs (N = 2) through the command line and
the workflow; the aerial robot in a 3-D room (m = 3) through the command line (through
the workflow: tests/test_workflow_3d.py)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from workflow_helpers import copy_repo, snakemake

from stt.logs.reader import read_log, validate_log

REPO = Path(__file__).resolve().parents[1]
STT = Path(sys.executable).with_name("stt")
N2 = REPO / "config" / "scenarios" / "omni_acceleration.yaml"
M3 = REPO / "config" / "scenarios" / "aerial_3d.yaml"


def _stt(*args, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([str(STT), *map(str, args)], cwd=cwd, capture_output=True, text=True)


@pytest.mark.parametrize("config, m, n_state", [(N2, 2, 5), (M3, 3, 3)], ids=["N=2", "m=3"])
def test_scenario_runs_through_the_command_line(tmp_path, config, m, n_state):
    for method in ("proposed", "das"):
        proc = _stt("synthesize", "--config", config, "--method", method, "--out", f"{method}.json", cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
    proc = _stt("verify", "--config", config, "--tube", "proposed.json", "--out", "cert.json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    cert = json.loads((tmp_path / "cert.json").read_text())
    assert cert["passed"] is True
    assert ("stage:2" in cert["conditions"]) == (config == N2)  # N = 2: stage 2's condition, named
    statuses = {}
    for method in ("proposed", "das"):
        proc = _stt("simulate", "--config", config, "--tube", f"{method}.json", "--out", f"{method}.mcap", cwd=tmp_path)
        assert proc.returncode in (0, 1), proc.stderr  # 1: the run left its tube, a result
        validate_log(tmp_path / f"{method}.mcap")  # CRCs, schemas, the Foxglove scene (3-D boxes for m = 3)
        log, _ = read_log(tmp_path / f"{method}.mcap")
        assert log.y.shape[1] == m and log.x.shape[1] == n_state and log.u.shape[1] == m
        statuses[method] = str(log.status)
    proc = _stt("simulate", "--config", config, "--tube", "proposed.json", "--out", "sat.mcap", "--saturated", cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    proc = _stt("table", "proposed=proposed.mcap", "das=das.mcap", "--csv", "effort.csv", "--tex", "table.tex", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    effort = pd.read_csv(tmp_path / "effort.csv")
    assert sorted(effort["input"].unique()) == [f"u{i + 1}" for i in range(m)]
    assert statuses["proposed"] == "completed"


def test_second_order_scenario_runs_through_the_workflow(tmp_path):
    """Every rule of the paper run on the second-order scenario. Its claim-robustness grid is cut
    to one variant (a second config file, as a user would give one): the study's 45 cascade runs
    were a third of the test, and the 3-D scenario's test runs its whole grid."""
    work = copy_repo(tmp_path)
    (work / "one_variant.yaml").write_text("claim_robustness: {degrees: [5], sample_dts: [0.5], seeds: [0]}\n")
    snakemake(work, "-j2", "--configfile", "config/scenarios/omni_acceleration.yaml", "one_variant.yaml")
    results = work / "results" / "omni-acceleration"
    for name in ("effort.csv", "replay.csv", "robustness.csv", "claim_robustness.csv", "logs/proposed-saturated.mcap"):
        assert (results / name).stat().st_size > 0, name
    for name in ("fig1.png", "fig2.png", "table.tex", "reproduction.md"):
        assert (work / "paper_figures" / "omni-acceleration" / name).stat().st_size > 0, name
    robustness = pd.read_csv(results / "robustness.csv")
    default = robustness[(robustness["variant"] == "default") & (robustness["alpha_mode"] == "paper")]
    assert (default["u_max_u1"] == 1.0).all()  # stage 1's condition: the velocity command's limit
    assert int(default["runs"].sum()) == 605
