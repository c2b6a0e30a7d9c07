"""Tests for stt.tracking.simulator (with stt.tracking.control, stt.tracking.disturbance and stt.tracking.systems): PPC tracking of tubes.

The tubes are the one synthesized from config/config.yaml (built once per module) and
the paper's published tube (reference/paper_published.json, vendored in the repository).
"""

from __future__ import annotations

import copy
import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from paper_data import CONFIG_PATH, PUBLISHED_C, PUBLISHED_W

from stt.config.scenario import Scenario
from stt.config.validate import load_config
from stt.core.tube import BernsteinTube
from stt.methods.options import ProposedOptions
from stt.methods.proposed.driver import synthesizer_for
from stt.studies.robustness import monte_carlo
from stt.tracking.control import PPController
from stt.tracking.disturbance import Disturbance
from stt.tracking.simulator import SimulationOptions, simulate
from stt.tracking.systems import OmnidirectionalRobot

PUBLISHED = Path(__file__).resolve().parents[1] / "reference" / "paper_published.json"


@pytest.fixture(scope="module")
def sim_options(config, task) -> SimulationOptions:
    return SimulationOptions.from_section(config["simulation"], task.m)


@pytest.fixture(scope="module")
def tube(config, task, bounds) -> BernsteinTube:
    options = ProposedOptions.from_section(config["synthesis"]["proposed"])
    return synthesizer_for(task, options).solve(task, bounds, options, u_max=config["controller"]["u_max"]).tube


@pytest.fixture(scope="module")
def published_tube() -> BernsteinTube:
    if not PUBLISHED.is_file():
        pytest.fail(f"published reference data missing: {PUBLISHED}")
    doc = json.loads(PUBLISHED.read_text())["published_proposed_tube"]
    return BernsteinTube(doc["center_control_points"], doc["width_control_points"], 7.5)


def _random_options(sim_options: SimulationOptions, bound, seed: int) -> SimulationOptions:
    dist = Disturbance("random", bound=tuple(float(b) for b in bound), seed=seed, m=len(bound))
    return SimulationOptions(
        dt=sim_options.dt,
        control_period=sim_options.control_period,
        initial_state=sim_options.initial_state,
        disturbance=dist,
    )


def _assert_finite_log(log):
    for name in ("t", "x", "y", "u", "e", "c", "w"):
        arr = getattr(log, name)
        assert arr.size and np.all(np.isfinite(arr)), name
    json.dumps(log.events, allow_nan=False)  # events are JSON-safe: no NaN / Infinity


def test_saturated_controller_stays_in_tube_under_bounded_random_disturbance(config, task, bounds, tube, sim_options):
    controller = Scenario.from_config(config).controller_for(saturated=True)
    opts = _random_options(sim_options, bounds.d_up, seed=1)
    log = simulate(tube, controller, opts)
    assert log.status == "completed" and log.events == [] and log.saturated
    assert log.t[-1] == pytest.approx(tube.t_c)
    assert np.abs(log.e).max() < 1.0
    assert np.all(np.abs(log.u) <= np.array(controller.u_max))
    # y really is inside [c - w, c + w] at every logged sample
    assert np.all(log.y >= log.lower) and np.all(log.y <= log.upper)
    _assert_finite_log(log)
    # and the disturbance really was active and within its bound
    table = opts.disturbance.random_table(tube.t_c)
    assert np.all(np.abs(table) <= np.array(bounds.d_up)) and np.abs(table).max() > 0.5 * max(bounds.d_up)


def test_unsaturated_controller_tracks_the_published_tube(config, task, sim_options, published_tube):
    controller = Scenario.from_config(config).controller_for(saturated=False)
    log = simulate(published_tube, controller, sim_options)
    assert log.status == "completed" and log.events == []
    assert log.t[-1] == pytest.approx(published_tube.t_c)
    assert np.abs(log.e).max() < 1.0
    np.testing.assert_allclose(log.y[0], sim_options.initial_state[:2], atol=1e-12)
    _assert_finite_log(log)


def test_tube_exit_is_an_event_and_the_log_stays_finite(task, tube, sim_options):
    weak = PPController((0.05, 0.05), (1.0, 1.0))
    log = simulate(tube, weak, sim_options)
    assert log.status == "tube_exit"
    assert len(log.events) == 1
    ev = log.events[0]
    assert set(ev) >= {"t", "axis", "kind", "e"}
    assert ev["kind"] == "tube_exit" and ev["axis"] in range(task.m)
    assert 0.0 < ev["t"] < tube.t_c and math.isfinite(ev["e"]) and abs(ev["e"]) >= 1.0
    assert log.t[-1] <= ev["t"] and len(log.t) < round(tube.t_c / sim_options.control_period) + 1
    assert np.abs(log.e).max() < 1.0  # only in-tube samples are logged
    _assert_finite_log(log)


def test_random_disturbance_is_reproducible(tube, bounds, sim_options):
    controller = PPController((1.5, 1.5), (1.0, 1.0))
    a = simulate(tube, controller, _random_options(sim_options, bounds.d_up, seed=1))
    b = simulate(tube, controller, _random_options(sim_options, bounds.d_up, seed=1))
    c = simulate(tube, controller, _random_options(sim_options, bounds.d_up, seed=2))
    for name in ("t", "x", "u", "e"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.events == b.events
    assert a.x.shape == c.x.shape and not np.array_equal(a.x, c.x)
    assert not np.array_equal(a.u, c.u)


@pytest.mark.parametrize("saturated", [False, True])
def test_ppc_sign_is_stabilizing(saturated):
    ctrl = PPController((1.5, 1.5), (1.0, 1.0), saturated=saturated)
    c, w = np.array([2.0, 3.0]), np.array([0.4, 0.4])
    u_above, e_above = ctrl.control(c + np.array([0.2, 0.1]), c, w)
    assert np.all(e_above > 0) and np.all(u_above < 0)
    u_below, _ = ctrl.control(c - np.array([0.2, 0.1]), c, w)
    assert np.all(u_below > 0)
    u_centre, _ = ctrl.control(c, c, w)
    assert np.all(u_centre == 0)
    if saturated:
        assert np.all(np.abs(u_above) < 1.0)


def test_closed_loop_pulls_an_offset_start_toward_the_centre(tube, sim_options):
    """With y(0) above the centre on both axes the error shrinks: the sign pulls inward."""
    c0, w0 = tube.center(0.0), tube.width(0.0)
    x0 = (*(c0 + 0.6 * w0), 0.0)
    opts = SimulationOptions(dt=sim_options.dt, control_period=sim_options.control_period, initial_state=x0)
    log = simulate(tube, PPController((1.5, 1.5), (1.0, 1.0)), opts)
    assert log.status == "completed"
    np.testing.assert_allclose(log.e[0], 0.6, atol=1e-9)
    assert np.all(log.u[0] < 0)
    assert np.all(np.abs(log.e[-1]) < 0.6)


X0 = (1.5, 0.5, 0.0)


def test_simulation_options_validation(config, task):
    with pytest.raises(ValueError, match=r"simulation\.control_period"):
        SimulationOptions(dt=0.001, control_period=0.0025, initial_state=X0)
    with pytest.raises(ValueError, match=r"simulation\.control_period"):
        SimulationOptions(dt=0.002, control_period=0.001, initial_state=X0)
    with pytest.raises(ValueError, match=r"simulation\.dt"):
        SimulationOptions(dt=0.0, control_period=0.001, initial_state=X0)
    bad = copy.deepcopy(config)
    bad["simulation"]["control_period"] = 0.0015
    with pytest.raises(ValueError, match=r"simulation\.control_period"):
        SimulationOptions.from_section(bad["simulation"], task.m)
    bad = copy.deepcopy(config)
    del bad["simulation"]["initial_state"]
    with pytest.raises(ValueError, match=r"simulation\.initial_state"):
        SimulationOptions.from_section(bad["simulation"], task.m)
    bad = copy.deepcopy(config)
    bad["simulation"]["disturbance"] = {"model": "gusty"}
    with pytest.raises(ValueError, match=r"simulation\.disturbance\.model"):
        SimulationOptions.from_section(bad["simulation"], task.m)
    ok = SimulationOptions.from_section(config["simulation"], task.m)
    assert ok.substeps == round(config["simulation"]["control_period"] / config["simulation"]["dt"])


def test_initial_state_size_must_match_the_system(tube):
    with pytest.raises(ValueError, match=r"simulation\.initial_state"):
        simulate(tube, PPController((1.5, 1.5), (1.0, 1.0)), SimulationOptions(dt=0.001, control_period=0.03, initial_state=(1.5, 0.5)))


def test_the_vendored_reference_is_the_tube_the_tests_transcribe():
    # Inside the repository only: the JSON the simulator tests read and the control points
    # tests/paper_data.py transcribes from the paper's Section Result are one tube.
    doc = json.loads(PUBLISHED.read_text())["published_proposed_tube"]
    assert doc["center_control_points"] == PUBLISHED_C
    assert doc["width_control_points"] == PUBLISHED_W


class _SteppedRobot(OmnidirectionalRobot):
    """The paper's robot without its held rate: the simulator steps every period RK4 by RK4."""

    def held_rate(self, x, u):
        return None


@pytest.mark.parametrize("control_period", [0.03, 0.001])
def test_the_closed_form_period_makes_the_step_loops_additions_bit_for_bit(control_period):
    """``held_period`` (and ``outward_period``'s fill) claim the step loop's additions exactly,
    and a one-step period is stepped outright: the random, outward and corner runs of
    ``monte_carlo`` give equal tables with and without the held rate (tube exits included)."""
    scenario = Scenario.from_config(load_config(CONFIG_PATH))
    tube = BernsteinTube(PUBLISHED_C, PUBLISHED_W, scenario.task.t_c)
    sim = replace(scenario.require("simulation"), control_period=control_period)
    runs = {name: monte_carlo(tube, scenario.controller_for(saturated=True), sim, d_up=[0.05, 0.05], n=2, seed=3,
                              hold_s=[0.1], system=system)
            for name, system in (("held", OmnidirectionalRobot()), ("stepped", _SteppedRobot()))}
    assert len(runs["held"]) == 7
    pd.testing.assert_frame_equal(runs["held"], runs["stepped"], check_exact=True)


class _Pull:
    """A state-feedback law towards a point (any law will do: the test compares two integrations)."""

    def command(self, t, x):
        return np.array([0.8 * (4.0 - x[0]) + 0.1 * math.sin(t), 0.6 * (3.5 - x[1])])


def test_a_feedback_runs_closed_form_period_makes_the_step_loops_additions_bit_for_bit():
    """``simulate_feedback`` (the controller methods' runs) sums a held period's increments as
    the batch simulator does, from the period's start: with and without the held rate the states
    are equal, bit for bit, under a random disturbance and a four-step control period."""
    from stt.tracking.simulator import simulate_feedback

    sim = replace(SimulationOptions(dt=0.01, control_period=0.04, initial_state=(1.5, 0.5, 0.3)),
                  disturbance=Disturbance(model="random", bound=(0.05, 0.05), seed=4, hold_s=0.1))
    held, stepped = (simulate_feedback(_Pull(), sim, 6.0, system=system) for system in (OmnidirectionalRobot(),
                                                                                        _SteppedRobot()))
    assert held.x.shape == (150, 3) and held.status == "completed"
    np.testing.assert_array_equal(held.x, stepped.x)
    np.testing.assert_array_equal(held.u, stepped.u)
