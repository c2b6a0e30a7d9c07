"""Infeasibility explained (issue 23, item 2): stt.methods.proposed.diagnosis on the corridor and on
infeasible environments, and the diagnosis lines of ``stt synthesize``."""

from __future__ import annotations

from dataclasses import replace

import pytest
from test_task_files import CORRIDOR, run

import stt
from stt.methods.proposed.diagnosis import diagnose, explain

#: The corridor with 0.7 m gaps (walls to 2.3 m from alternate sides): the issue's first layout.
NARROW = CORRIDOR.replace("1.2]", "2.3]").replace("1.8]", "0.7]")
PERIOD = {"simulation.control_period": 0.025}


def scenario(tmp_path, text=NARROW, **overrides):
    path = tmp_path / "task.yaml"
    path.write_text(text)
    return stt.load_scenario(path, overrides={**PERIOD, **{k.replace("__", "."): v for k, v in overrides.items()}})


def findings(sc, **options):
    opts = replace(sc.options_for("proposed"), **options)
    return diagnose(sc.task, opts, sc.actuator_condition(opts.alpha_mode, w_min=opts.w_min))


def test_the_narrow_corridor_names_its_passage_and_the_w_min_that_fits(tmp_path):
    sc = scenario(tmp_path)
    [f] = findings(sc)
    assert (f.check, f.key, f.value) == ("passage", "synthesis.proposed.w_min", 0.3)
    assert "is 0.7 m wide" in f.message and "needs 0.9 m" in f.message and "w2" in f.message
    assert findings(sc, w_min=0.3) == []  # 2 * 0.3 + d_safe = 0.7: the check passes
    assert findings(sc, w_min=0.3, d_safe=0.2)[0].value == 0.25  # more clearance, a thinner tube
    assert findings(scenario(tmp_path, CORRIDOR)) == []


def test_y0_off_the_centre_is_read_against_delta(tmp_path):
    sc = scenario(tmp_path, CORRIDOR, task__y0=[0.79, 1.5])  # the 0.19 m, delta = 0.011
    [f] = findings(sc)
    assert (f.check, f.key, f.value) == ("start_point", "synthesis.proposed.delta", 0.191)
    assert "0.19 m from where the tube can start (the centre of S" in f.message and "task.y0 = [0.6, 1.5]" in f.message
    assert findings(sc, delta=0.191) == []
    assert findings(sc, w_min=0.2) == []  # a thinner tube may start off the centre


def test_too_little_time_at_the_available_authority(tmp_path):
    sc = scenario(tmp_path, CORRIDOR, task__t_c=4.0, simulation__control_period=0.02)
    [f] = findings(sc)
    assert (f.check, f.key) == ("time", "task.t_c") and "at least 8.8 m on axis 1" in f.message
    assert f.value == pytest.approx(8.8 / 1.925, abs=2e-3) and "controller.u_max[0] >= " in f.message
    assert findings(sc, alpha_mode="conservative")[0].value > f.value  # g_low u_max - beta < (g_up + g_low) u_max - beta
    assert findings(scenario(tmp_path, CORRIDOR, controller__u_max=[0.03, 1.0]))[0].key == "controller.u_max[0]"


def test_sets_narrower_than_the_tube_and_a_closed_workspace(tmp_path):
    sc = scenario(tmp_path, CORRIDOR)
    sides = findings(sc, w_min=0.45)
    assert [f.check for f in sides][:2] == ["start_set", "target_set"] and sides[0].value == 0.4
    wall = CORRIDOR.replace("[2.5, 0], upper: [2.7, 1.2]", "[2.5, 0], upper: [2.7, 3]")
    closed = [f for f in findings(scenario(tmp_path, wall)) if f.check == "passage"]
    assert closed and "no passage at all" in closed[0].message
    assert "degree (now 7)" in explain([], sc.options_for("proposed"))[0]


def test_synthesize_prints_the_diagnosis_and_writes_nothing(tmp_path, capsys):
    (tmp_path / "task.yaml").write_text(NARROW)
    out = tmp_path / "tube.json"
    code, _, err = run(capsys, "synthesize", "--config", tmp_path / "task.yaml", "--method", "proposed", "--out", out,
                       "--set", "simulation.control_period=0.025", "--set", "task.y0=[0.79, 1.5]")
    assert code == 1 and not out.exists()
    lines = err.splitlines()
    assert lines[0].startswith("stt synthesize: error: proposed synthesis failed")
    assert [ln.split(": ")[1] for ln in lines[1:]] == ["diagnosis", "diagnosis"]
    assert "synthesis.proposed.delta >= 0.191" in lines[1] and "synthesis.proposed.w_min <= 0.3" in lines[2]
