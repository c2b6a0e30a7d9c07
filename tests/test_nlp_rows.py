"""The proposed NLP's rows (eq. ``stts_opt``), row by row, against their formulas written out here.

The NLP is built for small structures (two axes, degree 3, one to three faces per obstacle,
two pieces or three samples) and its constraint function ``g(x, p)`` is evaluated at a random
point ``x`` (every variable, the lifted ones included, drawn independently, so each row has
its own non-zero value) with the parameters of a task. Every expected row is computed from
the module docstring of :mod:`stt.methods.proposed.nlp` in NumPy, with the Bernstein basis and the
pieces' control points derived here (an interpolation through ``n`` points of the piece),
never with the synthesizer's own matrices. The bounds of each row (``lbg``, ``ubg``), the
tightening by ``MARGIN``, the proof bound of the smoothed max and the pinned end-point axes
are checked the same way. No solve: each test takes well under a second; these are the tests
the mutation run (tools/mutation.py) kills the rows' mutants with.

The variables are ``x = (vec C, vec W, cdot_max, wdot_min, lifted, z_1, .., z_J)``
(column-major ``vec``, as :meth:`ProposedSynthesizer.solve` reads them back): ``lifted`` are
the pieces' control points ``(P_c, P_w)`` (``m x n K`` each) or the samples ``(Z_c, Z_w)``
(``m x S``), ``z_j`` the ``n_f x K`` epigraph variables of obstacle ``j``.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from stt.core.actuator import ActuatorCondition
from stt.core.task import Box, Polytope, SystemBounds, Task
from stt.methods.options import ProposedOptions
from stt.methods.proposed.avoidance import initial_breaks, piece_matrices
from stt.methods.proposed.nlp import MARGIN, ProposedSynthesizer
from stt.methods.proposed.stages import count
from stt.tracking.stage_bounds import StageRows

D = 3
N = D + 1
T_C = 2.0
OPTIONS = dict(degree=D, w_min=0.1, delta=0.05, k=7.0, d_safe=0.02, alpha_mode="paper", pieces=2, timeout_s=30.0,
               max_iter=50, tol=1e-8)
# Three obstacles with three, one and two faces; a zero entry in the first (a sparse A).
TRIANGLE = Polytope(A=((1.0, 0.0), (-0.6, 1.3), (-0.5, -1.1)), b=(3.0, 2.2, -3.5), name="triangle")
HALF_PLANE = Polytope(A=((0.0, -2.0),), b=(-10.4,), name="half_plane")
WEDGE = Polytope(A=((1.5, 0.7), (-0.3, 2.0)), b=(-3.0, -2.5), name="wedge")
# The actuator row with every coefficient different from 1 and from each other.
ACTUATOR = ActuatorCondition("paper", rhs=np.array([1.3 * 0.8 - 0.11, 0.7 * 1.2 - 0.23]), kappa=np.array([1.25, 0.6]),
                             alpha=np.array([1.3, 0.7]), beta=np.array([0.11, 0.23]))
U_MAX = np.array([0.8, 1.2])


def _task(*, workspace: bool = True, start=((0.1, 0.2), (0.9, 1.4)), target=((3.6, 3.3), (4.5, 4.9)), y0=(0.4, 0.7),
          obstacles=(TRIANGLE, HALF_PLANE, WEDGE)) -> Task:
    ws = Box((-1.0, -0.5), (6.0, 5.5), name="workspace") if workspace else None
    return Task(Box(*start, name="start_set"), Box(*target, name="target_set"), obstacles, T_C, y0, ws)


def _options(avoidance: str, **kw) -> ProposedOptions:
    return ProposedOptions(**{**OPTIONS, "sample_dt": 1.0, "avoidance": avoidance, **kw})


def _built(task: Task, options: ProposedOptions) -> ProposedSynthesizer:
    """A fresh synthesizer (not the process cache: every build is the code under test)."""
    return ProposedSynthesizer(**ProposedSynthesizer.structure_of(task, options))


def _basis(tau: np.ndarray) -> np.ndarray:
    """``B[s, i] = binom(d, i) tau_s^i (1 - tau_s)^(d - i)``."""
    return np.array([[math.comb(D, i) * t**i * (1.0 - t) ** (D - i) for i in range(N)] for t in tau])


def _restricted(P: np.ndarray, a: float, b: float) -> np.ndarray:
    """Control points of the curve ``P`` on ``[a, b]`` (re-parameterized to [0, 1]): the degree-d
    curve through its values at ``n`` points of the piece."""
    s = np.linspace(0.0, 1.0, N)
    values = P @ _basis(a + (b - a) * s).T  # (m, n)
    return np.linalg.solve(_basis(s), values.T).T


def _vec(M: np.ndarray) -> np.ndarray:
    return np.asarray(M).ravel(order="F")


def _lse(k: float, p: np.ndarray) -> float:
    return float(np.log(np.sum(np.exp(k * p))) / k)


def _unpack(x: np.ndarray, m: int, lifted_cols: int, face_counts, pieces: int, stages: int = 0):
    """``C, W, cdot_max, wdot_min, Lc, Lw, [z_j]`` from ``x`` (layout in the module docstring;
    with later stages, ``(wdot_abs, w_low)`` follow, returned as ``x``'s last ``2 m`` entries)."""
    n = N
    C = x[: m * n].reshape((m, n), order="F")
    W = x[m * n: 2 * m * n].reshape((m, n), order="F")
    o = 2 * m * n
    cdot, wdot = x[o: o + m], x[o + m: o + 2 * m]
    o += 2 * m
    Lc = x[o: o + m * lifted_cols].reshape((m, lifted_cols), order="F")
    Lw = x[o + m * lifted_cols: o + 2 * m * lifted_cols].reshape((m, lifted_cols), order="F")
    o += 2 * m * lifted_cols
    zs = []
    for nf in face_counts if pieces else ():
        zs.append(x[o: o + nf * pieces].reshape((nf, pieces), order="F"))
        o += nf * pieces
    assert o == x.size - (2 * m if stages else 0)
    return C, W, cdot, wdot, Lc, Lw, zs


def _common_rows(task: Task, opts: ProposedOptions, C, W, cdot, wdot, act: ActuatorCondition = ACTUATOR,
                 u_max: np.ndarray = U_MAX) -> dict[str, np.ndarray]:
    """The rows both avoidance forms share, from the module docstring's table."""
    speed = D / task.t_c * np.diff(C, axis=1)
    wrate = D / task.t_c * np.diff(W, axis=1)
    c0, w0, cd, wd = C[:, 0], W[:, 0], C[:, D], W[:, D]
    s_lo, s_hi = np.array(task.start.lower), np.array(task.start.upper)
    t_lo, t_hi = np.array(task.target.lower), np.array(task.target.upper)
    rows = {
        "width_min": _vec(W - opts.w_min),
        "center_speed": np.concatenate([_vec(speed - cdot[:, None]), _vec(-speed - cdot[:, None])]),
        "width_rate": _vec(wrate - wdot[:, None]),
        "actuator": cdot - act.kappa * wdot - (act.alpha * u_max - act.beta),
        "start_point": np.array([np.sum((c0 - np.array(task.y0)) ** 2) - opts.delta**2]),
        "start_set": np.concatenate([c0 - w0 - s_lo, s_hi - c0 - w0]),
        "target_set": np.concatenate([cd - wd - t_lo, t_hi - cd - wd]),
    }
    if task.workspace is not None:
        y_lo, y_hi = np.array(task.workspace.lower)[:, None], np.array(task.workspace.upper)[:, None]
        rows["workspace"] = np.concatenate([_vec(C - W - y_lo), _vec(y_hi - C - W)])
    return rows


def _subdivision_rows(task, opts, C, W, Pc, Pw, zs, breaks) -> dict[str, np.ndarray]:
    """Lifting, hull (epigraph) and smoothed-max rows of the subdivision form (stt.methods.proposed.avoidance)."""
    K = len(breaks) - 1
    Rc = np.hstack([_restricted(C, breaks[k], breaks[k + 1]) for k in range(K)])
    Rw = np.hstack([_restricted(W, breaks[k], breaks[k + 1]) for k in range(K)])
    rows = {"piece_lift": np.concatenate([_vec(Pc - Rc), _vec(Pw - Rw)])}
    for obs, z in zip(task.obstacles, zs):
        A, b = obs.A_array, obs.b_array
        hull, lse = [], []
        for k in range(K):
            S = A @ Pc[:, k * N:(k + 1) * N] - np.abs(A) @ Pw[:, k * N:(k + 1) * N] - b[:, None]  # (n_f, n)
            hull.append(_vec(S - z[:, k][:, None]))
            p = z[:, k] - opts.d_safe
            lse.append(_lse(opts.k, p) if obs.n_faces > 1 else float(p[0]))
        rows[f"hull:{obs.name}"] = np.concatenate(hull)
        rows[f"obstacle:{obs.name}"] = np.array(lse)
    return rows


def _sampled_rows(task, opts, C, W, Zc, Zw) -> dict[str, np.ndarray]:
    """Lifting and smoothed-max rows of the sampled form at ``t = 0, sample_dt, .., t_c``."""
    S = Zc.shape[1]
    B = _basis(np.linspace(0.0, 1.0, S))
    rows = {"sample_lift": np.concatenate([_vec(Zc - C @ B.T), _vec(Zw - W @ B.T)])}
    for obs in task.obstacles:
        A, b = obs.A_array, obs.b_array
        P = A @ Zc - np.abs(A) @ Zw - b[:, None] - opts.d_safe  # (n_f, S)
        rows[f"obstacle:{obs.name}"] = (np.array([_lse(opts.k, P[:, s]) for s in range(S)]) if obs.n_faces > 1
                                        else _vec(P))
    return rows


def _groups(s: ProposedSynthesizer, task: Task, x: np.ndarray, p: np.ndarray) -> dict[str, np.ndarray]:
    """``g(x, p)`` split by row group, obstacles named as in the result's residuals."""
    g = np.asarray(s._g_fun(x, p)).ravel()
    out = {}
    for name, sl in s._group_slices.items():
        if ":" in name and not name.startswith("stage:"):
            kind, j = name.split(":")
            name = f"{kind}:{task.obstacles[int(j)].name}"
        out[name] = g[sl]
    return out


def _evaluate(avoidance: str, task: Task, seed: int, stages: StageRows | None = None, act=ACTUATOR, u_max=U_MAX):
    opts = _options(avoidance)
    s = ProposedSynthesizer(**ProposedSynthesizer.structure_of(task, opts, stages=count(stages)))
    breaks = initial_breaks(2) if avoidance == "subdivision" else np.zeros(0)
    mats = piece_matrices(D, breaks) if breaks.size else np.zeros((0, N, N))
    p = s._params(task, act, opts, u_max, mats, stages, breaks)
    x = np.random.default_rng(seed).uniform(-2.0, 2.0, s._nvar)
    return s, opts, breaks, x, _groups(s, task, x, p)


@pytest.mark.parametrize("workspace", [True, False])
def test_every_row_of_the_subdivision_form_equals_its_formula(workspace):
    task = _task(workspace=workspace)
    s, opts, breaks, x, got = _evaluate("subdivision", task, seed=1)
    faces = [o.n_faces for o in task.obstacles]
    C, W, cdot, wdot, Pc, Pw, zs = _unpack(x, task.m, N * 2, faces, pieces=2)
    expected = {**_common_rows(task, opts, C, W, cdot, wdot), **_subdivision_rows(task, opts, C, W, Pc, Pw, zs, breaks)}
    assert sorted(got) == sorted(expected)
    for name, rows in expected.items():
        np.testing.assert_allclose(got[name], rows, rtol=1e-12, atol=1e-12, err_msg=name)
    # the epigraph variables of each obstacle, where solve and the lifting read them
    start = 2 * task.m * N + 2 * task.m + 2 * task.m * N * 2
    assert s._z_slices == [slice(start, start + 6), slice(start + 6, start + 8), slice(start + 8, start + 12)]


def test_one_axis_with_a_two_face_obstacle():
    # an interval obstacle on one axis: n_f = 2 > m = 1, the smoothed max over its two faces
    interval = Polytope(A=((1.0,), (-1.0,)), b=(2.0, -1.5), name="interval")
    task = Task(Box((0.0,), (0.5,), name="start_set"), Box((3.0,), (3.5,), name="target_set"), (interval,), T_C, (0.2,),
                Box((-1.0,), (6.0,), name="workspace"))
    act = ActuatorCondition("paper", rhs=np.array([0.9 * 1.7 - 0.3]), kappa=np.array([0.8]), alpha=np.array([0.9]),
                            beta=np.array([0.3]))
    s, opts, breaks, x, got = _evaluate("subdivision", task, seed=5, act=act, u_max=np.array([1.7]))
    C, W, cdot, wdot, Pc, Pw, zs = _unpack(x, 1, N * 2, [2], pieces=2)
    expected = {**_common_rows(task, opts, C, W, cdot, wdot, act, np.array([1.7])),
                **_subdivision_rows(task, opts, C, W, Pc, Pw, zs, breaks)}
    assert sorted(got) == sorted(expected) and got["obstacle:interval"].size == 2
    for name, rows in expected.items():
        np.testing.assert_allclose(got[name], rows, rtol=1e-12, atol=1e-12, err_msg=name)


def test_without_obstacles_there_is_no_lifting_and_the_rows_stay():
    task = _task(obstacles=())
    s, opts, _, x, got = _evaluate("subdivision", task, seed=3)
    assert s._nvar == 2 * task.m * N + 2 * task.m and s._z_slices == []
    C, W, cdot, wdot, *_ = _unpack(x, task.m, 0, [], pieces=0)
    expected = _common_rows(task, opts, C, W, cdot, wdot)
    assert sorted(got) == sorted(expected)
    for name, rows in expected.items():
        np.testing.assert_allclose(got[name], rows, rtol=1e-12, atol=1e-12, err_msg=name)


def test_the_later_stages_rows_of_a_cascade():
    # N = 3 (two later stages): psi_1 (cdot_max + wdot_abs) - A_i w_low <= later_rhs (stt.methods.proposed.stages)
    rows = StageRows(stage1_rhs=np.array([1.0, 1.0]), psi1=np.array([0.7, 1.9]), caps=np.array([[2.5, 0.4], [1.1, 3.3]]),
                     later_rhs=np.array([-0.3, -1.2]))
    task = _task()
    s, opts, breaks, x, got = _evaluate("subdivision", task, seed=4, stages=rows)
    faces = [o.n_faces for o in task.obstacles]
    C, W, cdot, wdot, Pc, Pw, zs = _unpack(x, task.m, N * 2, faces, pieces=2, stages=2)
    wabs, wlow = x[-4:-2], x[-2:]
    rate = D / task.t_c * np.diff(W, axis=1)
    expected = {**_common_rows(task, opts, C, W, cdot, wdot), **_subdivision_rows(task, opts, C, W, Pc, Pw, zs, breaks),
                "stage_width_rate": np.concatenate([_vec(rate - wabs[:, None]), _vec(-rate - wabs[:, None])]),
                "stage_width_low": _vec(W - wlow[:, None]),
                "stage:2": rows.psi1 * (cdot + wabs) - rows.caps[0] * wlow - rows.later_rhs,
                "stage:3": rows.psi1 * (cdot + wabs) - rows.caps[1] * wlow - rows.later_rhs}
    assert sorted(got) == sorted(expected)
    for name, want in expected.items():
        np.testing.assert_allclose(got[name], want, rtol=1e-12, atol=1e-12, err_msg=name)


def test_the_built_structure_is_the_cache_key_and_the_build_is_timed():
    task = _task()
    opts = _options("sampled")
    structure = ProposedSynthesizer.structure_of(task, opts)
    before = time.perf_counter()
    s = ProposedSynthesizer(**{k: v for k, v in structure.items() if k != "stages"})  # N = 1 by default
    assert s.stages == 0 and s._structure == structure and s._z_slices == []
    assert 0.0 < s.build_time_s <= time.perf_counter() - before


def test_every_row_of_the_sampled_form_equals_its_formula():
    task = _task()
    s, opts, _, x, got = _evaluate("sampled", task, seed=2)
    n_samples = int(math.ceil(task.t_c / opts.sample_dt)) + 1
    assert s.n_samples == n_samples == 3
    C, W, cdot, wdot, Zc, Zw, _ = _unpack(x, task.m, n_samples, [], pieces=0)
    expected = {**_common_rows(task, opts, C, W, cdot, wdot), **_sampled_rows(task, opts, C, W, Zc, Zw)}
    assert sorted(got) == sorted(expected)
    for name, rows in expected.items():
        np.testing.assert_allclose(got[name], rows, rtol=1e-12, atol=1e-12, err_msg=name)


# (lower, upper) of each row group before tightening: inequalities one-sided, liftings equalities.
SIDES = {"width_min": (0.0, math.inf), "center_speed": (-math.inf, 0.0), "width_rate": (0.0, math.inf),
         "actuator": (-math.inf, 0.0), "start_point": (-math.inf, 0.0), "start_set": (0.0, math.inf),
         "target_set": (0.0, math.inf), "workspace": (0.0, math.inf), "piece_lift": (0.0, 0.0),
         "sample_lift": (0.0, 0.0)}


def _sides(name: str, opts: ProposedOptions, task: Task, avoidance: str) -> tuple[float, float]:
    """A group's exact ``(lower, upper)``; the smoothed max of subdivision has the proof bound."""
    if name in SIDES:
        return SIDES[name]
    kind, obstacle = name.split(":")
    nf = next(o.n_faces for o in task.obstacles if o.name == obstacle)
    if kind == "obstacle" and avoidance == "subdivision" and nf > 1:
        # max_j z >= d_safe - ln(n_f)/k > 0 follows from lse >= lb with lb >= 0 (stt.methods.proposed.avoidance)
        return max(0.0, math.log(nf) / opts.k - opts.d_safe), math.inf
    return 0.0, math.inf


def _expected_bounds(s: ProposedSynthesizer, task: Task, opts: ProposedOptions, avoidance: str):
    """Exact and tightened ``(lbg, ubg)`` row by row: a finite side of an inequality moves inward by MARGIN."""
    exact_lo, exact_hi = np.zeros(s._lbg.size), np.zeros(s._lbg.size)
    for name, sl in s._group_slices.items():
        if ":" in name and not name.startswith("stage:"):
            kind, j = name.split(":")
            name = f"{kind}:{task.obstacles[int(j)].name}"
        exact_lo[sl], exact_hi[sl] = _sides(name, opts, task, avoidance)
    inequality = exact_lo < exact_hi
    lo = np.where(inequality & np.isfinite(exact_lo), exact_lo + MARGIN, exact_lo)
    hi = np.where(inequality & np.isfinite(exact_hi), exact_hi - MARGIN, exact_hi)
    return exact_lo, exact_hi, lo, hi


@pytest.mark.parametrize("avoidance", ["subdivision", "sampled"])
def test_row_bounds_are_the_tightened_inequalities(avoidance):
    task = _task()
    opts = _options(avoidance)
    s = _built(task, opts)
    lbg, ubg, exact, snap = s._bounds(task, opts)
    assert snap == {"start": [], "target": []}
    exact_lo, exact_hi, lo, hi = _expected_bounds(s, task, opts, avoidance)
    assert np.array_equal(exact, exact_lo) and np.array_equal(s._ubg, exact_hi)
    assert np.array_equal(lbg, lo) and np.array_equal(ubg, hi)
    if avoidance == "subdivision":  # the wedge's (2 faces) proof bound, positive at k = 7, d_safe = 0.02
        assert exact[s._group_slices["obstacle:2"]] == pytest.approx([math.log(2) / 7 - 0.02] * 2, rel=1e-15)


def test_a_set_exactly_2_w_min_wide_pins_its_axis_instead_of_its_rows():
    # start axis 0 and target axis 1 are 2 w_min wide; target axis 0 is 2 w_min + 9e-7 wide: its
    # half-width exceeds w_min by 4.5e-7, more than 4 MARGIN, so its rows are kept
    task = _task(start=((0.3, 0.2), (0.5, 1.4)), target=((3.6, 4.1), (3.8000009, 4.3)))
    opts = _options("subdivision")
    s = _built(task, opts)
    lbg, ubg, exact, snap = s._bounds(task, opts)
    assert snap == {"start": [0], "target": [1]}
    m = task.m
    exact_lo, exact_hi, lo, hi = _expected_bounds(s, task, opts, "subdivision")
    start, target, width = (s._group_slices[g].start for g in ("start_set", "target_set", "width_min"))
    # the pinned axes' set rows and their width_min row at that end point are dropped ...
    for row in (start + 0, start + m + 0, width + 0, target + 1, target + m + 1, width + 1 + m * D):
        lo[row] = -math.inf
    # ... and the workspace rows there keep their exact bound (Y may touch S or T at the pinned point)
    ws = s._group_slices["workspace"].start
    for row in (ws + 0, ws + m * N + 0, ws + 1 + m * D, ws + m * N + 1 + m * D):
        lo[row] = exact_lo[row]
    assert np.array_equal(exact, exact_lo)
    assert np.array_equal(lbg, lo) and np.array_equal(ubg, hi)


def test_a_set_exactly_4_margin_wider_than_w_min_keeps_its_rows():
    # half-width 5e-7 - w_min 1e-7 == 4 MARGIN exactly in floating point: not below it, so not pinned
    task = _task(start=((0.0, 0.2), (1e-6, 1.4)), y0=(5e-7, 0.7))
    opts = _options("subdivision", w_min=1e-7)
    assert task.start.half_width[0] - opts.w_min == 4 * MARGIN
    s = _built(task, opts)
    assert s._bounds(task, opts)[3] == {"start": [], "target": []}


@pytest.mark.parametrize("avoidance", ["subdivision", "sampled"])
def test_a_solve_returns_a_tube_that_meets_the_rows_and_prints_nothing(avoidance, capfd):
    # one obstacle far off the straight line and an actuator row with room: the NLP is easy
    task = _task(obstacles=(HALF_PLANE,))
    act = ActuatorCondition("paper", rhs=np.array([4.0, 4.0]), kappa=np.array([1.0, 1.0]), alpha=np.array([5.0, 5.0]),
                            beta=np.array([0.0, 0.0]))
    opts = _options(avoidance)
    bounds = SystemBounds(f_up=(0.0, 0.0), g_up=(1.0, 1.0), g_low=(1.0, 1.0), d_up=(0.0, 0.0), p2=(0.0, 0.0))
    result = _built(task, opts).solve(task, bounds, opts, u_max=[0.8, 0.8], actuator=act)
    assert result.success and capfd.readouterr().out == ""
    C, W = (np.asarray(v, dtype=float) for v in (result.tube.center_points, result.tube.width_points))
    rows = _common_rows(task, opts, C, W, result.cdot_max, result.wdot_min, act, np.array([0.8, 0.8]))
    for name in ("width_min", "width_rate", "start_set", "target_set", "workspace"):
        assert np.all(rows[name] >= 0.0), name
    for name in ("center_speed", "actuator", "start_point"):
        assert np.all(rows[name] <= 0.0), name
    # the reported objective is the cost sum ||C_{j+1} - C_j||^2 of the returned tube
    assert result.objective == pytest.approx(float(np.sum(np.diff(C, axis=1) ** 2)), rel=1e-12)


@pytest.mark.parametrize("avoidance", ["subdivision", "sampled"])
def test_a_moving_obstacle_that_stands_still_has_the_rows_of_the_static_one_where_it_stands(avoidance):
    """A translation that keeps the obstacle at ``delta`` (a degree-1 curve with both control
    points ``delta``) gives, at any point of the NLP, the rows of the static obstacle
    ``A (x - delta) <= b``: the moving rows on the relative centre ``c - p`` (docs/design.md
    section 18), their parameters from the pieces' breaks, in both forms."""
    delta = np.array([0.3, -0.2])
    A = np.array(TRIANGLE.A)
    there = Polytope(A=TRIANGLE.A, b=tuple(np.array(TRIANGLE.b) + A @ delta), name="triangle")
    still = Polytope(A=TRIANGLE.A, b=TRIANGLE.b, name="triangle", translation=(tuple(delta), tuple(delta)))
    s_static, _, _, x, static = _evaluate(avoidance, _task(obstacles=(there, HALF_PLANE)), seed=3)
    s_moving, _, _, y, moving = _evaluate(avoidance, _task(obstacles=(still, HALF_PLANE)), seed=3)
    assert s_moving.motion_degrees == (D, -1) and s_static.motion_degrees == (-1, -1)
    assert s_static._nvar == s_moving._nvar and np.array_equal(x, y)
    assert sorted(static) == sorted(moving)
    for name, rows in static.items():
        np.testing.assert_allclose(moving[name], rows, rtol=1e-12, atol=1e-12, err_msg=name)


def test_a_pair_set_builds_only_its_pieces_rows():
    """``pairs`` (rows: lazy) is structural: obstacle j's smoothed rows exist on its listed pieces
    only, and the structure records the set (so a solve with another set is refused)."""
    task, options = _task(), _options("subdivision", pieces=4)
    full = _built(task, options)
    pairs = ((0, 2), (), (1,))
    lazy = ProposedSynthesizer(**ProposedSynthesizer.structure_of(task, options, pairs=pairs))
    assert [lazy.pieces_of(j) for j in range(3)] == [(0, 2), (), (1,)]
    assert [full.pieces_of(j) for j in range(3)] == [(0, 1, 2, 3)] * 3
    for j, pieces in enumerate(pairs):
        rows = lazy._group_slices.get(f"obstacle:{j}")
        n = 0 if rows is None else rows.stop - rows.start
        assert n == len(pieces), (j, n)
        assert full._group_slices[f"obstacle:{j}"].stop - full._group_slices[f"obstacle:{j}"].start == 4


def _rows_at(s: ProposedSynthesizer, task: Task, opts: ProposedOptions, C: np.ndarray, W: np.ndarray, breaks):
    """Every row group of ``s`` at the tube ``(C, W)`` (lifted variables and ``z`` computed from it)."""
    mats = piece_matrices(D, breaks)
    x = s._pack(task, C, W, mats, breaks)
    return _groups(s, task, x, s._params(task, ACTUATOR, opts, U_MAX, mats, None, breaks))


@pytest.mark.parametrize("pairs", [((1, 3), (0, 2), ()), ((0,), (3,), (1, 2))])
def test_a_pair_set_holds_the_full_nlps_rows_of_its_pieces_for_a_moving_obstacle(pairs):
    """With ``pairs`` (rows: lazy), obstacle ``j``'s hull and smoothed rows are the full NLP's rows
    of the pieces it lists, block for block, at any tube: a moving obstacle's rows read the
    offsets of their own pieces (columns ``k (r + 1) .. (k + 1)(r + 1)`` of its parameter), not
    the first pieces'."""
    moving = Polytope(A=TRIANGLE.A, b=TRIANGLE.b, name="triangle", translation=((0.0, 0.0), (0.9, -0.4), (1.6, 0.5)))
    task, opts = _task(obstacles=(moving, HALF_PLANE, WEDGE)), _options("subdivision", pieces=4)
    full = _built(task, opts)
    lazy = ProposedSynthesizer(**ProposedSynthesizer.structure_of(task, opts, pairs=pairs))
    assert full.motion_degrees[0] == D and lazy.lifted == tuple(sorted(set().union(*pairs)))
    rng = np.random.default_rng(5)
    C, W = rng.uniform(0.0, 4.0, (task.m, N)), rng.uniform(0.1, 0.6, (task.m, N))
    breaks = np.array([0.0, 0.2, 0.45, 0.8, 1.0])  # uneven: every piece's offsets differ
    got, want = _rows_at(lazy, task, opts, C, W, breaks), _rows_at(full, task, opts, C, W, breaks)
    for j, (o, pieces) in enumerate(zip(task.obstacles, pairs)):
        block = o.n_faces * (full.motion_degrees[j] + 1 if full.motion_degrees[j] >= 0 else N)
        hull = want[f"hull:{o.name}"].reshape(4, block)
        np.testing.assert_array_equal(got[f"hull:{o.name}"], hull[list(pieces)].ravel(), err_msg=o.name)
        np.testing.assert_array_equal(got[f"obstacle:{o.name}"], want[f"obstacle:{o.name}"][list(pieces)], err_msg=o.name)
    assert not np.array_equal(want["hull:triangle"].reshape(4, -1)[1], want["hull:triangle"].reshape(4, -1)[0])


def test_an_empty_pair_set_lifts_no_piece_and_keeps_the_other_rows():
    """A lazy NLP whose relaxation is far from every obstacle holds no pair: no piece is lifted,
    no avoidance row exists, and the task's rows are those of the full NLP."""
    task, opts = _task(), _options("subdivision", pieces=2)
    empty = ProposedSynthesizer(**ProposedSynthesizer.structure_of(task, opts, pairs=((), (), ())))
    assert empty.lifted == () and empty._nvar == 2 * task.m * N + 2 * task.m  # C, W, cdot_max, wdot_min
    sizes = {name: sl.stop - sl.start for name, sl in empty._group_slices.items()}
    assert {k: v for k, v in sizes.items() if k.startswith(("hull", "obstacle", "piece_lift"))} == {
        "piece_lift": 0, "hull:0": 0, "obstacle:0": 0, "hull:1": 0, "obstacle:1": 0, "hull:2": 0, "obstacle:2": 0}
    C, W = np.random.default_rng(2).uniform(0.0, 4.0, (task.m, N)), np.full((task.m, N), 0.2)
    breaks = initial_breaks(2)
    got, want = _rows_at(empty, task, opts, C, W, breaks), _rows_at(_built(task, opts), task, opts, C, W, breaks)
    for name in ("width_min", "center_speed", "width_rate", "actuator", "start_point", "start_set", "target_set", "workspace"):
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)
