"""Tests for stt.baseline: the Das et al. tube baseline solved with Z3 (docs/design.md section 3)."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

from stt.baseline import (
    sample_times,
    sampled_violations,
    synthesize_das,
)
from stt.errors import SynthesisError, SynthesisTimeout
from stt.options import DasOptions
from stt.task import task_from_config
from stt.tube import load_tube, save_tube


@pytest.fixture(scope="module")
def options(config) -> DasOptions:
    return DasOptions.from_section(config["synthesis"]["das"])


@pytest.fixture(scope="module")
def result(task, options):
    return synthesize_das(task, options)


def test_paper_config_solves_and_meets_every_sampled_constraint(result, task, options):
    assert result.success and result.status == "sat"
    assert result.tube.degree == options.degree
    assert result.n_samples == len(sample_times(task.t_c, options.sample_dt)) == 16
    assert sampled_violations(result.tube, task, options) == []


def test_stats_are_in_result_and_tube(result, options):
    stats = result.stats
    assert stats["method"] == "das" and stats["solver"] == "z3" and stats["status"] == "sat"
    assert stats["degree"] == options.degree and stats["seed"] == options.seed
    assert stats["n_constraints"] == result.n_constraints > 0
    for key in ("z3_version", "sample_dt", "eta_min", "eta_max", "n_samples", "build_time_s", "solve_time_s"):
        assert key in stats
    assert result.tube.stats == stats


def test_json_round_trip_keeps_coefficients(result, tmp_path):
    path = tmp_path / "das.json"
    save_tube(result.tube, path)
    back = load_tube(path)
    np.testing.assert_array_equal(back.lower_coefficients, result.tube.lower_coefficients)
    np.testing.assert_array_equal(back.upper_coefficients, result.tube.upper_coefficients)
    assert back.t_c == result.tube.t_c and back.stats["method"] == "das"


def test_two_solves_give_identical_coefficients(result, task, options):
    # A different problem in between must not change the pick (each solve has its own Z3 context).
    synthesize_das(task, dataclasses.replace(options, degree=3))
    again = synthesize_das(task, options)
    np.testing.assert_array_equal(again.tube.lower_coefficients, result.tube.lower_coefficients)
    np.testing.assert_array_equal(again.tube.upper_coefficients, result.tube.upper_coefficients)


def test_sampled_violations_reports_a_box_inside_an_obstacle(result, task, options):
    bad = dataclasses.replace(result.tube, lower_coefficients=np.zeros_like(result.tube.lower_coefficients))
    assert any(v.startswith("width") for v in sampled_violations(bad, task, options))
    assert any(v.startswith("target") for v in sampled_violations(bad, task, options))


def _with_obstacle(config: dict, lower, upper, name: str):
    changed = copy.deepcopy(config)
    changed["task"]["obstacles"].append({"name": name, "lower": lower, "upper": upper})
    return task_from_config(changed)


WALL = ([-1.0, 2.5], [7.0, 3.0])  # across the whole workspace between S and T


def test_wall_between_start_and_target_is_unsat_for_straight_bounds(config, options):
    # Degree-1 bounds move at constant speed, so some sample box must meet the wall.
    with pytest.raises(SynthesisError, match="infeasible") as info:
        synthesize_das(_with_obstacle(config, *WALL, "wall"), dataclasses.replace(options, degree=1))
    assert info.value.status == "unsat" and not isinstance(info.value, SynthesisTimeout)
    assert "degree 1" in str(info.value) and "16 samples" in str(info.value) and "3 obstacles" in str(info.value)


def test_sampled_constraints_let_higher_degrees_jump_the_wall(config, options):
    # Constraints hold only at samples: a degree >= 2 tube passes the wall between two of
    # them. This is the baseline as its authors run it; the all-t certificate catches it.
    task = _with_obstacle(config, *WALL, "wall")
    result = synthesize_das(task, options)
    assert result.status == "sat" and sampled_violations(result.tube, task, options) == []


def test_obstacle_in_the_core_of_the_target_is_unsat(config, options):
    # Any box of full width > 0.4 inside T = [4.6, 5.4]^2 contains (5, 5).
    with pytest.raises(SynthesisError, match="sampled constraints are infeasible") as info:
        synthesize_das(_with_obstacle(config, [4.8, 4.8], [5.2, 5.2], "core"), options)
    assert info.value.status == "unsat" and info.value.stats["status"] == "unsat"


def test_timeout_raises_synthesis_timeout(task, options):
    # Degree 7 at 0.1 s takes ~25 s to solve here; 1 ms cannot be enough.
    hard = dataclasses.replace(options, degree=7, sample_dt=0.1, timeout_s=0.001)
    with pytest.raises(SynthesisTimeout, match="timed out after 0.001 s") as info:
        synthesize_das(task, hard)
    assert info.value.status == "unknown"


def test_sample_dt_longer_than_t_c_is_rejected(task, options):
    with pytest.raises(ValueError, match=r"^synthesis\.das\.sample_dt"):
        synthesize_das(task, dataclasses.replace(options, sample_dt=task.t_c + 1.0))


def test_sample_times_end_at_t_c():
    np.testing.assert_allclose(sample_times(7.5, 2.0), [0.0, 2.0, 4.0, 6.0, 7.5])
    np.testing.assert_allclose(sample_times(7.5, 0.5), np.arange(16) * 0.5)


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"degree": 0}, "degree"),
        ({"degree": 2.0}, "degree"),
        ({"eta_min": 0.8, "eta_max": 0.8}, "eta_max"),
        ({"eta_min": 0.9, "eta_max": 0.8}, "eta_max"),
        ({"eta_min": -0.1}, "eta_min"),
        ({"sample_dt": -0.5}, "sample_dt"),
        ({"sample_dt": 0.0}, "sample_dt"),
        ({"timeout_s": 0}, "timeout_s"),
        ({"seed": -1}, "seed"),
    ],
)
def test_invalid_options_name_the_field(changes, field):
    kwargs = {"degree": 5, "sample_dt": 0.5, "eta_min": 0.4, "eta_max": 0.8, "seed": 0, "timeout_s": 120} | changes
    with pytest.raises(ValueError, match=rf"^synthesis\.das\.{field}:"):
        DasOptions(**kwargs)


def test_options_from_config_names_missing_fields(config):
    broken = copy.deepcopy(config)
    del broken["synthesis"]["das"]["eta_max"]
    with pytest.raises(ValueError, match=r"^synthesis\.das\.eta_max: required field is missing"):
        DasOptions.from_section(broken["synthesis"]["das"])
    with pytest.raises(ValueError, match=r"^synthesis\.das: expected a mapping"):
        DasOptions.from_section(None)


def test_options_from_config_reads_the_paper_values(options):
    assert options == DasOptions(degree=5, sample_dt=0.5, eta_min=0.4, eta_max=0.8, seed=0, timeout_s=120)
