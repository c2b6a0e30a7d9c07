"""Lazy obstacle rows of the proposed NLP (``synthesis.proposed.rows: lazy``, stt.methods.proposed.lazy;
docs/design.md, "Sample-free avoidance"): the lazy tube keeps the proof of every (piece,
obstacle) pair, is certified at tolerance 0, holds fewer rows than ``rows: all``, adds the rows
of a pair that fails in a later round, and a bad value is refused naming its key."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest
from paper_data import REPO

import stt
from stt.certificate.all_t import certify
from stt.certificate.verdicts import PROVED
from stt.config.validate import ConfigError, validate_config
from stt.core.actuator import ActuatorCondition
from stt.core.task import Polytope, Task
from stt.methods.options import ProposedOptions
from stt.methods.proposed import avoidance as av
from stt.methods.proposed import lazy as lz
from stt.methods.proposed.driver import synthesize_proposed, synthesizer_for
from stt.methods.proposed.nlp import ProposedSynthesizer


def _options(config, rows="lazy", **kw) -> ProposedOptions:
    return dataclasses.replace(ProposedOptions.from_section(config["synthesis"]["proposed"]), rows=rows, **kw)


def _certified(result, task, bounds, options, config):
    cert = certify(result.tube, task, w_min=options.w_min, u_max=config["controller"]["u_max"],
                   alpha=bounds.alpha(options.alpha_mode), beta=bounds.beta(), feasibility_tol=0.0)
    assert cert.passed, {k: c.worst for k, c in cert.conditions.items() if not c.passed}
    for o in task.obstacles:
        assert cert.conditions[f"obstacle:{o.name}"].detail == PROVED
    return cert


def _full_rows_hold(result, task, options):
    """Every hull and smoothed row of the full NLP (``rows: all``) on the result's layout holds
    at tolerance 0 at the lazy tube (lifted variables and ``z`` computed from ``(C, W)``)."""
    breaks = np.asarray(result.avoidance["breaks"])
    full = synthesizer_for(task, dataclasses.replace(options, rows="all"), n_pieces=len(breaks) - 1)
    C, W = result.tube.center_points, result.tube.width_points
    mats = av.piece_matrices(options.degree, breaks)
    x = full._pack(task, C, W, mats, breaks)
    m = task.m  # any actuator row: the avoidance rows read none of its parameters
    actuator = ActuatorCondition("paper", rhs=np.ones(m), kappa=np.ones(m), alpha=np.ones(m), beta=np.zeros(m))
    g = np.asarray(full._g_fun(x, full._params(task, actuator, options, np.ones(m), mats, None, breaks))).ravel()
    for j, o in enumerate(task.obstacles):
        assert g[full._group_slices[f"hull:{j}"]].min() >= 0.0
        assert g[full._group_slices[f"obstacle:{j}"]].min() >= av.row_lower_bound(o.n_faces, options.k, options.d_safe)


def _off_path(task, offsets=(0.95, -0.95), fractions=(0.3, 0.5, 0.7), side=0.2, keep=True) -> Task:
    """Boxes of side ``side`` beside the straight line from ``y(0)`` to the target's centre, at
    perpendicular ``offsets`` (m) at the ``fractions`` of its length: far from a straight tube;
    the task's own obstacles too if ``keep``."""
    a, b = np.array(task.y0), task.target.center
    normal = np.array([a[1] - b[1], b[0] - a[0]]) / np.linalg.norm(b - a)
    boxes = []
    for i, f in enumerate(fractions):
        for k, s in enumerate(offsets):
            c = a + f * (b - a) + s * normal
            boxes.append(Polytope.from_box(tuple(c - side / 2), tuple(c + side / 2), name=f"box{i}{k}"))
    return Task(task.start, task.target, tuple(boxes) + (task.obstacles if keep else ()), task.t_c, task.y0,
                task.workspace)


def test_the_lazy_paper_tube_is_certified_and_holds_fewer_rows(config, task, bounds):
    options = _options(config)
    result = synthesize_proposed(task, bounds, options, u_max=config["controller"]["u_max"])
    assert result.success and result.avoidance["rows"] == "lazy"
    _certified(result, task, bounds, options, config)
    _full_rows_hold(result, task, options)
    held, total = result.avoidance["pairs_held"], result.avoidance["pairs_total"]
    assert 0 < held < total == len(task.obstacles) * result.avoidance["pieces"]
    pairs = result.avoidance["pairs"]
    assert sum(len(p) for p in pairs) == held
    lazy = synthesizer_for(task, options, n_pieces=result.avoidance["pieces"], pairs=pairs)
    full = synthesizer_for(task, _options(config, rows="all"), n_pieces=result.avoidance["pieces"])
    assert lazy._lbg.size < full._lbg.size and lazy._nvar < full._nvar
    hull_rows = sum(o.n_faces * (options.degree + 1) * len(p) for o, p in zip(task.obstacles, pairs))
    assert sum(lazy._group_slices[f"hull:{j}"].stop - lazy._group_slices[f"hull:{j}"].start
               for j in range(len(task.obstacles))) == hull_rows


def test_a_many_obstacle_task_is_certified_with_lazy_rows(config, task, bounds):
    """18 obstacles; the tube bends round the paper's two, and two rounds halve pieces there (a
    halved piece keeps its pairs in both halves)."""
    many = _off_path(task, offsets=(1.3, -1.0, 1.9, -1.6), fractions=(0.2, 0.4, 0.6, 0.8))
    options = _options(config)
    result = synthesize_proposed(many, bounds, options, u_max=config["controller"]["u_max"])
    assert result.success and len(many.obstacles) == 18 and result.avoidance["refine_rounds"] >= 1
    _certified(result, many, bounds, options, config)
    _full_rows_hold(result, many, options)
    assert result.avoidance["pairs_held"] < result.avoidance["pairs_total"] / 4
    # The relaxation held only the obstacles near its tube, and its tube meets every obstacle's
    # sampled rows all the same.
    relaxation = result.avoidance["relaxation"]
    assert relaxation["obstacles_total"] == 18 and 2 <= relaxation["obstacles_held"] < 18, relaxation


def _relaxed(task, bounds, options, u_max):
    from stt.methods.proposed import driver

    return driver._relaxation(task, bounds, options, u_max, lazy=True)


def _sampled_options(task, options):
    from stt.methods.proposed.parts import _first_piece_count

    return dataclasses.replace(options, avoidance="sampled", pieces="auto",
                               sample_dt=task.t_c / (2 * _first_piece_count(task, options)))


def test_the_lazy_relaxation_holds_the_obstacles_near_it_and_meets_every_obstacles_sampled_rows(config, task, bounds):
    """With rows: lazy the sampled relaxation holds the obstacles the straight line comes near;
    its tube keeps every obstacle's sampled row at or above 0, the 16 it does not hold included."""
    many = _off_path(task, offsets=(1.3, -1.0, 1.9, -1.6), fractions=(0.2, 0.4, 0.6, 0.8))
    options = _options(config)
    relaxed = _relaxed(many, bounds, options, config["controller"]["u_max"])
    sampled = _sampled_options(many, options)
    line = lz.sampled_row_minima(*_line(many, options), many, sampled)
    assert relaxed.status == "Solve_Succeeded" and relaxed.avoidance["obstacles_held"] == int((line < lz.NEAR_MARGIN).sum())
    rows = lz.sampled_row_minima(relaxed.tube.center_points, relaxed.tube.width_points, many, sampled)
    assert rows.min() >= 0.0, rows
    # the NumPy rows are the sampled NLP's own (CasADi) rows, obstacle by obstacle
    full = synthesizer_for(many, sampled)
    x = full.guess_from(many, relaxed.tube)
    m = many.m
    actuator = ActuatorCondition("paper", rhs=np.ones(m), kappa=np.ones(m), alpha=np.ones(m), beta=np.zeros(m))
    g = np.asarray(full._g_fun(x, full._params(many, actuator, sampled, np.ones(m), np.zeros((0, 8, 8)), None,
                                               np.zeros(0)))).ravel()
    own = [g[full._group_slices[f"obstacle:{j}"]].min() for j in range(len(many.obstacles))]
    np.testing.assert_allclose(rows, own, rtol=0, atol=1e-12)
    assert not lz.relaxation_fails(rows, range(len(many.obstacles)))


def _line(task, options):
    from stt.methods.proposed.parts import straight_line

    return straight_line(task, options.w_min, options.degree)


def test_an_obstacle_the_relaxed_tube_meets_joins_and_the_relaxation_is_solved_again(config, task, bounds, monkeypatch):
    """Started with no obstacle held, the relaxation's tube (straight, where the straight line
    meets the first of the paper's obstacles) fails: the obstacles near it join, it is solved
    again warm, and the synthesis is certified."""
    real, calls = lz.relaxed_obstacles, []

    def none_first(rows, held=()):
        calls.append(tuple(held))
        return () if len(calls) == 1 else real(rows, held)

    monkeypatch.setattr(lz, "relaxed_obstacles", none_first)
    options = _options(config)
    sampled = _sampled_options(task, options)
    relaxed = _relaxed(task, bounds, options, config["controller"]["u_max"])
    assert calls == [(), ()] and relaxed.avoidance["rounds"] == 1 and relaxed.avoidance["obstacles_held"] == 2
    assert lz.sampled_row_minima(*_line(task, options), task, sampled).min() < 0.0  # the straight line meets one
    # Unpatched, the relaxation holds the one obstacle the straight line comes near (the other's
    # sampled rows stay above NEAR_MARGIN there) and the pairs of both are checked exactly.
    result = synthesize_proposed(task, bounds, options, u_max=config["controller"]["u_max"])
    assert {k: result.avoidance["relaxation"][k] for k in ("obstacles_held", "obstacles_total", "rounds")} == {
        "obstacles_held": 1, "obstacles_total": 2, "rounds": 0}
    _certified(result, task, bounds, options, config)
    _full_rows_hold(result, task, options)


def test_a_far_pair_that_fails_after_the_first_round_is_added(config, task, bounds, monkeypatch):
    """With no margin, the first round holds only the pairs the relaxation's tube fails: none
    here (the boxes are beside a straight tube).  Without rows IPOPT returns a wider tube (the
    width is not in the cost), which meets boxes it was clear of, so the check finds failing
    pairs, a second round holds them and its tube is certified."""
    monkeypatch.setattr(lz, "NEAR_MARGIN", 0.0)
    beside = _off_path(task, offsets=(0.95, -0.95, 1.1, -1.1), keep=False)
    options = _options(config)
    relaxed_first = []
    original = lz.solve_lazy

    def spy(*args, **kw):
        relaxed_first.append(kw["pairs"])
        return original(*args, **kw)

    monkeypatch.setattr(lz, "solve_lazy", spy)
    result = synthesize_proposed(beside, bounds, options, u_max=config["controller"]["u_max"])
    assert relaxed_first and not any(relaxed_first[0])  # the first round held no pair
    assert result.success and result.avoidance["lazy_rounds"] >= 1 and result.avoidance["pairs_held"] > 0
    _certified(result, beside, bounds, options, config)
    _full_rows_hold(result, beside, options)


def test_a_moving_obstacle_task_is_certified_with_lazy_rows():
    """The moving obstacles' rows of the pairs held read their own pieces' offsets."""
    scenario = stt.load_scenario(REPO / "config" / "scenarios" / "moving.yaml")
    task, bounds = scenario.task, scenario.require("bounds")
    options = dataclasses.replace(scenario.options_for("proposed"), rows="lazy")
    assert all(o.moving for o in task.obstacles)
    result = synthesize_proposed(task, bounds, options, u_max=scenario.require("u_max"))
    assert result.success and result.avoidance["pairs_held"] < result.avoidance["pairs_total"]
    _certified(result, task, bounds, options, {"controller": {"u_max": scenario.require("u_max")}})
    _full_rows_hold(result, task, options)


def test_the_check_finds_a_failing_absent_pair_and_ignores_a_held_one(config, task, bounds):
    options = _options(config)
    breaks = av.initial_breaks(4)
    C = np.array([np.linspace(1.5, 5.0, 8), np.linspace(0.5, 5.0, 8)])
    W = np.full((2, 8), 0.4)
    mid = C[:, 4]
    hit = Task(task.start, task.target, (Polytope.from_box(tuple(mid - 0.1), tuple(mid + 0.1), name="hit"),), task.t_c,
               task.y0, task.workspace)
    failing = lz.failing_pairs(C, W, hit, breaks, options, ((),))
    assert failing[0] and set(failing[0]) <= {1, 2}
    assert lz.failing_pairs(C, W, hit, breaks, options, (failing[0],)) == ((),)
    assert set(failing[0]) <= set(lz.near_pairs(C, W, hit, breaks, options, margin=0.0)[0])


def test_a_halved_piece_keeps_its_pairs_in_both_halves():
    old = av.initial_breaks(4)
    new = av.split(old, [0, 3])
    pairs = lz.split_pairs(((0, 2), (), (3,)), 4, [0, 3])
    assert pairs == ((0, 1, 3), (), (4, 5))
    for before, after in zip(((0, 2), (), (3,)), pairs):  # the same stretch of [0, 1], piece by piece
        assert sorted((new[k], new[k + 1]) for k in after) == \
            sorted(iv for k in before for iv in (((old[k], (old[k] + old[k + 1]) / 2), ((old[k] + old[k + 1]) / 2, old[k + 1]))
                                               if k in (0, 3) else ((old[k], old[k + 1]),)))


def test_rows_all_is_the_default_and_leaves_the_tube_as_it_was(config, task, bounds):
    options = ProposedOptions.from_section(config["synthesis"]["proposed"])
    assert options.rows == "all" and "rows" not in config["synthesis"]["proposed"]
    assert ProposedSynthesizer.structure_of(task, options)["pairs"] is None
    result = synthesize_proposed(task, bounds, options, u_max=config["controller"]["u_max"])
    assert not {"rows", "pairs_held", "lazy_rounds"} & set(result.tube.stats["avoidance"])


@pytest.mark.parametrize("value", ["some", 1, None])
def test_an_invalid_rows_value_is_refused_naming_the_key(config, value):
    section = dict(config["synthesis"]["proposed"], rows=value)
    with pytest.raises(ValueError, match=r"synthesis\.proposed\.rows"):
        ProposedOptions.from_section(section)
    raw = copy.deepcopy(config)
    raw["synthesis"]["proposed"]["rows"] = value
    with pytest.raises(ConfigError, match=r"synthesis\.proposed\.rows"):
        validate_config(raw)
    raw["synthesis"]["proposed"]["rows"] = "lazy"
    assert ProposedOptions.from_section(validate_config(raw)["synthesis"]["proposed"]).rows == "lazy"
