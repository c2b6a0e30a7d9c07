"""Issue 14: the 3-D output scenario (config/scenarios/aerial_3d.yaml, m = 3) runs through
the workflow end to end, as a user would: ``snakemake -j2 --configfile
config/scenarios/aerial_3d.yaml`` in a temporary copy of the repository.

No override shrinks it: the robustness and claim-robustness studies (written for the
paper's two inputs) are not built for a task with three outputs, so what runs is the two
syntheses, their certificates, the three simulations and the report.
"""

from __future__ import annotations

import struct

import pandas as pd
import pytest
from workflow_helpers import copy_repo, snakemake

from stt.report import TABLE_ROWS, parse_table_tex

pytestmark = pytest.mark.workflow

RUN = "aerial-3d"


@pytest.fixture(scope="module")
def aerial_run(tmp_path_factory):
    work = copy_repo(tmp_path_factory.mktemp("aerial"))
    snakemake(work, "-j2", "--configfile", "config/scenarios/aerial_3d.yaml")
    return work


def _png_size(path) -> tuple[int, int]:
    return struct.unpack(">II", path.read_bytes()[16:24])


def test_3d_scenario_builds_its_artifacts(aerial_run):
    results, figures = aerial_run / "results" / RUN, aerial_run / "paper_figures" / RUN
    for name in ("effort.csv", "certificates/proposed.json", "certificates/das.json", "logs/proposed.mcap",
                 "logs/das.mcap", "logs/proposed-saturated.mcap"):
        assert (results / name).stat().st_size > 0, name
    for name in ("fig1.png", "fig1.pdf", "fig2.png", "fig2.pdf", "table.tex", "reproduction.md"):
        assert (figures / name).stat().st_size > 0, name
    # Not for a task with three outputs: the published tube's replay and the two studies.
    for name in ("replay.csv", "robustness.csv", "claim_robustness.csv"):
        assert not (results / name).exists(), name


def test_3d_figures_have_a_panel_per_axis(aerial_run):
    figures = aerial_run / "paper_figures" / RUN
    # Fig. 1 for m = 3 is two columns wide (planes beside the time panels), 7.0 x 6.4 in at 200 dpi.
    assert _png_size(figures / "fig1.png") == (1400, 1280)
    # Fig. 2: one panel per input, 1.45 in each plus 0.45 in.
    assert _png_size(figures / "fig2.png") == (700, round(200 * (1.45 * 3 + 0.45)))


def test_3d_table_has_one_block_per_input_matching_the_effort_table(aerial_run):
    effort = pd.read_csv(aerial_run / "results" / RUN / "effort.csv")
    table = parse_table_tex((aerial_run / "paper_figures" / RUN / "table.tex").read_text())
    assert {i for i, _, _ in table} == {"u1", "u2", "u3"}
    for rec in effort.itertuples(index=False):
        for row in TABLE_ROWS:
            assert table[(rec.input, row, rec.method)] == pytest.approx(getattr(rec, row), abs=5e-4)


def test_3d_reproduction_report_says_what_it_skipped(aerial_run):
    report = (aerial_run / "paper_figures" / RUN / "reproduction.md").read_text()
    assert "## Not built in this run" in report and "The task has 3 outputs" in report
    assert "## Control effort, per input" in report and "| u3 | sum u^2 |" in report
    assert "The paper's Table, cell by cell" not in report
    assert "proposed: required \\|u\\| <= u_max on every axis" in report


def test_3d_rerun_with_nothing_changed_runs_nothing(aerial_run):
    proc = snakemake(aerial_run, "-j2", "-n", "--configfile", "config/scenarios/aerial_3d.yaml")
    assert "Nothing to be done" in proc.stdout + proc.stderr
