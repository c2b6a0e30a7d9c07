"""Issue 14: the 3-D output scenario (config/scenarios/aerial_3d.yaml, m = 3) runs through
the workflow end to end, as a user would: ``snakemake -j2 --configfile
config/scenarios/aerial_3d.yaml`` in a temporary copy of the repository.

No override shrinks it: the two syntheses, their certificates, the three simulations, the
robustness study (2^3 = 8 constant corners) and the claim-robustness study (a column per
input; the scenario's own grid) and the report. Only the published tube's replay, which is
planar, is not built.
"""

from __future__ import annotations

import struct

import pandas as pd
import pytest
import yaml
from workflow_helpers import copy_repo, snakemake

from stt.analysis.report import TABLE_ROWS, parse_table_tex

pytestmark = pytest.mark.workflow

RUN = "aerial-3d"


#: The scenario with a claim-robustness grid of four baseline variants: the scenario's own has
#: 30, each a Z3 synthesis, a certificate and a 3-D run, most of this file's time. The study's
#: rows are tested in tests/test_sweep.py; the paper run (tests/test_workflow.py) runs a whole grid.
GRID = {"degrees": [4, 5], "sample_dts": [0.5], "seeds": [0, 1]}
CONFIGS = ("config/scenarios/aerial_3d.yaml", "grid.yaml")


@pytest.fixture(scope="module")
def aerial_run(tmp_path_factory):
    work = copy_repo(tmp_path_factory.mktemp("aerial"))
    (work / "grid.yaml").write_text(yaml.safe_dump({"claim_robustness": GRID}))
    snakemake(work, "-j2", "--configfile", *CONFIGS)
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
    # Not for a task with three outputs: the published (planar) tube's replay.
    assert not (results / "replay.csv").exists()


def test_3d_robustness_rows_cover_every_axis_and_corner(aerial_run):
    results = aerial_run / "results" / RUN
    summary = pd.read_csv(results / "robustness.csv")
    runs = pd.read_csv(results / "robustness_runs.csv")
    assert {"margin_y3", "cdot_max_y3", "u_max_u3"} <= set(summary.columns)
    default = runs[(runs["variant"] == "default") & (runs["alpha_mode"] == "paper")]
    corners = default[default["kind"] == "constant"]
    assert len(corners) == 8 and corners["corner"].nunique() == 8 and corners["corner"].str.len().eq(3).all()
    assert {"max_abs_e_y3", "u_ratio_u3"} <= set(runs.columns)
    assert set(summary["variant"]) == {"default", "fast t_c=4", "weak u_max=0.6", "tight t_c=5.5"}
    claim = pd.read_csv(results / "claim_robustness.csv")
    assert {"das_u3_peak", "das_u3_sum_sq", "reduction_u3"} <= set(claim.columns)
    assert len(claim) == 2 * 1 * 2  # the grid given: degrees x sample steps x seeds
    assert sorted(zip(claim["degree"], claim["seed"])) == [(4, 0), (4, 1), (5, 0), (5, 1)]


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


def test_3d_reproduction_report_says_what_it_skipped_and_reports_the_studies(aerial_run):
    report = (aerial_run / "paper_figures" / RUN / "reproduction.md").read_text()
    assert "## Not built in this run" in report and "The task has 3 outputs" in report
    assert "skipped" not in report
    assert "## Robustness: the feasibility condition under disturbance" in report and "eight constant corners" in report
    assert "## The claim's robustness: which baseline tube?" in report
    assert "saturated PPC, proposed tube (alpha mode paper)" in report
    assert "## Control effort, per input" in report and "| u3 | sum u^2 |" in report
    assert "The paper's Table, cell by cell" not in report
    assert "proposed: required \\|u\\| <= u_max on every axis" in report


def test_3d_rerun_with_nothing_changed_runs_nothing(aerial_run):
    proc = snakemake(aerial_run, "-j2", "-n", "--configfile", *CONFIGS)
    assert "Nothing to be done" in proc.stdout + proc.stderr
