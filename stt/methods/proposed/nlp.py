"""The proposed actuator-aware tube synthesis: the paper's NLP (eq. ``stts_opt``) in CasADi.

Decision variables per output axis ``i`` (``m`` axes, degree ``d``):
``C_i`` and ``W_i`` (``d + 1`` Bernstein control points each, eq. ``stts``),
``cdot_max,i`` and ``wdot_min,i`` (the variable rate bounds of the paper).

==========================  ==================================================================
paper                       here (group name in ``SynthesisResult.residuals``)
==========================  ==================================================================
eq. stt_opt_cost_function   ``sum_i sum_j ||C_{i,j+1} - C_{i,j}||^2`` (eq. stts_opt_cost_func_desc)
eq. stt_opt_tube_width      ``W_{i,j} >= w_min`` for every control point          (width_min)
eq. stt_opt_center_traj     ``|d / t_c (C_{i,j+1} - C_{i,j})| <= cdot_max,i``     (center_speed)
eq. stt_opt_tube_width_rate ``d / t_c (W_{i,j+1} - W_{i,j}) >= wdot_min,i``       (width_rate)
eq. stt_opt_actuator        ``cdot_max,i - kappa_i wdot_min,i <= rhs_i`` ([`stt.core.actuator`][stt.core.actuator]) (actuator)
eq. stt_opt_ic              ``||C_0 - y(0)||_2 <= delta``                          (start_point)
eq. t-ras, T(0) in S        ``S_lo <= C_0 - W_0``, ``C_0 + W_0 <= S_hi``           (start_set)
eq. stt_opt_tc              ``|C_{d,i} - y_goal,i| + W_{d,i} <= rho_G,i`` per axis (target_set)
eq. t-ras, T(t) in Y        ``Y_lo <= C_j - W_j``, ``C_j + W_j <= Y_hi`` every j  (workspace)
eq. stt_obs_constr          ``(1/k) log sum_j exp(k p_j) >= lb`` per piece or sample (obstacle:<name>)
stage ``i >= 2`` (N >= 2)   docs/design.md section 13, [`stt.methods.proposed.stages`][stt.methods.proposed.stages]    (stage:<i>)
==========================  ==================================================================

with ``p_j = A_j c - |A_j| w - b_j - d_safe``: ``A_j c - |A_j| w`` is ``min_x A_j x``
over the box ``c +- w`` (the paper's ``A_j (c +- w)`` with the sign picked per face), so
``max_j p_j > 0`` says a face of the obstacle separates it from the box.  The per-axis
target reading makes eq. ``stt_opt_tc`` exactly ``T(t_c) in T`` for a box target.

Obstacle avoidance (``synthesis.proposed.avoidance``): ``subdivision`` (the default) imposes
it on Bernstein pieces of ``[0, t_c]`` through epigraph rows on each piece's control points
([`stt.methods.proposed.avoidance`][stt.methods.proposed.avoidance]), which proves ``T(t) cap O = empty`` for every ``t``; ``sampled`` is
the paper's form, at ``t = 0, sample_dt, ..., t_c`` with samples lifted to variables.
The speed, width-rate, actuator and workspace rows hold for all ``t`` by the convex-hull
property of the Bernstein control points (eq. ``stts_derivative``) in both forms.

Strict feasibility.  Every inequality is imposed tightened by ``MARGIN`` (IPOPT returns
points on the tightened boundary up to its tolerance, far below ``MARGIN``), so the returned
tube satisfies the untightened inequality exactly.  Where the task leaves no room (a start or
target set exactly ``2 w_min`` wide on an axis, as in the paper scenario) the tightening
would make the NLP infeasible; on such an axis the end point is polished instead (``W = w_min``,
``C`` = the set's centre) and the containment holds up to the rounding of the config's
decimals (``SNAP_ROUNDING``).  ``success`` means every row holds at tolerance 0 (those rows
up to ``SNAP_ROUNDING``); ``SynthesisResult.residuals`` reports the excess per group.

``cdot_max`` and ``wdot_min`` appear in no cost term, so (as the paper writes it) the
solver returns *some* pair that satisfies the constraints, not the tight one; the
result's stats record them as returned, and [`stt.certificate.all_t`][stt.certificate.all_t] reports the true
``sup |cdot|`` and ``inf wdot``.

The NLP is built once per *structure* (``m``, ``d``, avoidance form, number of samples or
pieces, obstacle face counts, workspace or none, IPOPT options, and with ``rows: lazy`` the
(piece, obstacle) pairs whose rows it holds, [`stt.methods.proposed.lazy`][stt.methods.proposed.lazy]) with SX symbols and
``nlpsol('ipopt')``; every number a sweep changes (``u_max``, ``alpha``, ``beta``, ``y(0)``,
``delta``, ``w_min``, ``S``, ``T``, ``Y``, ``t_c``, ``k``, ``d_safe``, the obstacles' ``A, b``,
the pieces' restriction matrices) is an NLP parameter, so later solves reuse it.
``timeout_s`` is IPOPT's ``max_wall_time`` for each solve; hitting it raises
[`SynthesisTimeout`][stt.core.errors.SynthesisTimeout].
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ...core.actuator import ActuatorCondition, condition_for
from ...core.separation import decimal_center
from ...core.task import SystemBounds, Task, as_axis_vector
from ...core.tube import BernsteinTube
from ..options import ProposedOptions
from . import avoidance as av
from . import stages as sg
from .parts import (
    MARGIN,
    SynthesisResult,
    _epigraph_floor,
    _first_piece_count,
    _moving_floor,
    _pattern,
    _pattern_sparsity,
    _public,
    _raise_failure,
    _sample_count,
    straight_line,
)

__all__ = [
    "MARGIN",
    "SNAP_ROUNDING",
    "ProposedOptions",
    "ProposedSynthesizer",
    "SynthesisResult",
]

_SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
_TIMEOUT = ("Maximum_WallTime_Exceeded", "Maximum_CpuTime_Exceeded")

SNAP_ROUNDING = 1e-12
"""Allowed excess on a polished end-point row: the rounding of the task's decimals."""


@dataclass(frozen=True)
class _Symbols:
    """The NLP's symbols: the decision variables ``C, W, cdot_max, wdot_min`` of eq. ``stts_opt``
    and the parameters every solve sets (module docstring), with the obstacles' ``A, b`` and
    the pieces' restriction matrices ``R``."""

    C: ca.SX
    W: ca.SX
    cdot_max: ca.SX
    wdot_min: ca.SX
    u_max: ca.SX
    alpha: ca.SX
    beta: ca.SX
    y0: ca.SX
    delta: ca.SX
    w_min: ca.SX
    s_lo: ca.SX
    s_hi: ca.SX
    t_lo: ca.SX
    t_hi: ca.SX
    y_lo: ca.SX
    y_hi: ca.SX
    t_c: ca.SX
    k: ca.SX
    d_safe: ca.SX
    kappa: ca.SX
    A: list
    b: list
    R: list

    def parameters(self) -> list[ca.SX]:
        """The parameter vector's parts, in the order `ProposedSynthesizer._params` fills them."""
        head = [self.u_max, self.alpha, self.beta, self.y0, self.delta, self.w_min, self.s_lo, self.s_hi, self.t_lo,
                self.t_hi, self.y_lo, self.y_hi, self.t_c, self.k, self.d_safe, self.kappa]
        return head + [ca.vertcat(*a.nonzeros()) for a in self.A] + [ca.vec(b) for b in self.b] + [ca.vec(r) for r in self.R]


class _Rows:
    """The constraint groups ``(name, g, lbg, ubg)`` in the order they are added; each group's
    name is its key in ``SynthesisResult.residuals``."""

    def __init__(self):
        self.groups: list[tuple[str, ca.SX, np.ndarray, np.ndarray]] = []

    def add(self, name: str, expr, lb: float, ub: float) -> None:
        expr = ca.vec(expr)
        self.groups.append((name, expr, np.full(expr.shape[0], lb), np.full(expr.shape[0], ub)))

    def g(self) -> ca.SX:
        return ca.vertcat(*[group[1] for group in self.groups])

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return np.concatenate([group[2] for group in self.groups]), np.concatenate([group[3] for group in self.groups])

    def slices(self) -> dict[str, slice]:
        out, offset = {}, 0
        for name, expr, _, _ in self.groups:
            out[name] = slice(offset, offset + expr.shape[0])
            offset += expr.shape[0]
        return out


def task_rows(rows: _Rows, s: _Symbols, workspace: bool) -> None:
    """The rows of eq. ``stts_opt`` that both avoidance forms share (the module docstring's table,
    ``width_min`` to ``workspace``); each holds for all ``t`` by the convex-hull property."""
    d, n = s.C.shape[1] - 1, s.C.shape[1]
    dC = s.C[:, 1:] - s.C[:, :-1]
    dW = s.W[:, 1:] - s.W[:, :-1]
    rows.add("width_min", s.W - s.w_min, 0.0, ca.inf)
    speed = d / s.t_c * dC
    rows.add("center_speed", ca.vertcat(ca.vec(speed) - ca.repmat(s.cdot_max, d, 1), -ca.vec(speed) - ca.repmat(s.cdot_max, d, 1)),
             -ca.inf, 0.0)
    rows.add("width_rate", ca.vec(d / s.t_c * dW) - ca.repmat(s.wdot_min, d, 1), 0.0, ca.inf)
    rows.add("actuator", s.cdot_max - s.kappa * s.wdot_min - (s.alpha * s.u_max - s.beta), -ca.inf, 0.0)
    rows.add("start_point", ca.sumsqr(s.C[:, 0] - s.y0) - s.delta**2, -ca.inf, 0.0)
    rows.add("start_set", ca.vertcat(s.C[:, 0] - s.W[:, 0] - s.s_lo, s.s_hi - s.C[:, 0] - s.W[:, 0]), 0.0, ca.inf)
    rows.add("target_set", ca.vertcat(s.C[:, d] - s.W[:, d] - s.t_lo, s.t_hi - s.C[:, d] - s.W[:, d]), 0.0, ca.inf)
    if workspace:  # on every control point, so for all t (convex hull)
        lower = ca.vec(s.C - s.W - ca.repmat(s.y_lo, 1, n))
        rows.add("workspace", ca.vertcat(lower, ca.vec(ca.repmat(s.y_hi, 1, n) - s.C - s.W)), 0.0, ca.inf)


def ipopt_options(max_iter: int, tol: float, timeout_s: float, avoidance: str) -> dict:
    """IPOPT's settings for the NLP (``timeout_s`` its ``max_wall_time`` per solve)."""
    opts = {
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "print_time": False,
        "ipopt.max_iter": int(max_iter),
        "ipopt.tol": float(tol),
        "ipopt.acceptable_tol": 1e-6,
        "ipopt.mu_strategy": "adaptive",
        "ipopt.max_wall_time": float(timeout_s),
        # The tightened bounds are the bounds: no relaxation of them (module docstring).
        "ipopt.bound_relax_factor": 0.0,
        # Measured on the paper scenario: same iterations and optimum, ~30 % faster
        # factorizations (MUMPS ordering 6 keeps the KKT fronts small).
        "ipopt.mumps_pivot_order": 6,
        "ipopt.mumps_scaling": 0,
        "error_on_fail": False,
    }
    if avoidance == "sampled":
        opts["ipopt.fast_step_computation"] = "yes"
    # Not for subdivision: skipping IPOPT's residual checks there took the paper
    # scenario from 26 iterations to between 37 and 187 in our measurements.
    return opts


class ProposedSynthesizer:
    """The NLP of eq. ``stts_opt`` built once for a structure; [`solve`][stt.methods.proposed.nlp.ProposedSynthesizer.solve] takes the numbers.

    ``face_counts`` is the number of faces of each obstacle, in task order; ``avoidance`` is
    ``"sampled"`` (``n_samples`` samples) or ``"subdivision"`` (``n_pieces`` pieces).
    """

    def __init__(self, *, m: int, degree: int, avoidance: str, n_samples: int, n_pieces: int,
                 face_counts: tuple[int, ...], face_patterns: tuple, workspace: bool, max_iter: int, tol: float,
                 timeout_s: float, motion_degrees: tuple[int, ...], stages: int = 0, pairs: tuple | None = None):
        t0 = time.perf_counter()
        self.m, self.degree, self.face_counts, self.stages = m, degree, tuple(face_counts), stages
        self.avoidance, self.n_samples, self.n_pieces, self.workspace = avoidance, n_samples, n_pieces, workspace
        self.pairs = pairs  # per obstacle, the pieces whose rows are present (None: all; stt.methods.proposed.lazy)
        self._structure = {"m": m, "degree": degree, "avoidance": avoidance, "n_samples": n_samples,
                           "n_pieces": n_pieces, "face_counts": self.face_counts, "face_patterns": face_patterns,
                           "workspace": workspace, "max_iter": max_iter, "tol": tol, "timeout_s": timeout_s,
                           "stages": stages, "motion_degrees": tuple(motion_degrees), "pairs": pairs}
        # Per obstacle: -1 static, else r = max(d, q) of its relative centre (stt.methods.proposed.avoidance).
        self.motion_degrees = tuple(motion_degrees)
        self._n = degree + 1
        s = self._symbols(face_patterns)
        rows = _Rows()
        task_rows(rows, s, workspace)
        stage_x, stage_p, later = sg.stage_groups(s.W, s.cdot_max, degree / s.t_c * (s.W[:, 1:] - s.W[:, :-1]), stages)
        for row in later:  # N >= 2 only
            rows.add(*row)
        extra_x = []
        if avoidance == "sampled":
            extra_x = self._sampled_rows(rows, s)
        elif self.face_counts:
            extra_x = self._piece_rows(rows, s)
        x = ca.vertcat(ca.vec(s.C), ca.vec(s.W), s.cdot_max, s.wdot_min, *extra_x, *stage_x)
        self._z_slices = self._epigraph_slices()
        self._nvar = x.shape[0]
        f = ca.sumsqr(s.C[:, 1:] - s.C[:, :-1])
        self._f_fun = ca.Function("f", [x], [f])
        g = rows.g()
        self._lbg, self._ubg = rows.bounds()
        self._group_slices = rows.slices()
        nlp = {"x": x, "p": ca.vertcat(*s.parameters(), *stage_p), "f": f, "g": g}
        self._g_fun = ca.Function("g", [x, nlp["p"]], [g])
        self._solver = ca.nlpsol("stt_proposed", "ipopt", nlp, ipopt_options(max_iter, tol, timeout_s, avoidance))
        self.build_time_s = time.perf_counter() - t0

    def _symbols(self, face_patterns: tuple) -> "_Symbols":
        """The decision variables and the parameters of this structure."""
        m, n = self.m, self._n
        sym, patterns = ca.SX.sym, zip(self.face_counts, face_patterns)
        return _Symbols(
            C=sym("C", m, n), W=sym("W", m, n), cdot_max=sym("cdot_max", m), wdot_min=sym("wdot_min", m),
            u_max=sym("u_max", m), alpha=sym("alpha", m), beta=sym("beta", m), y0=sym("y0", m), delta=sym("delta"),
            w_min=sym("w_min"), s_lo=sym("S_lo", m), s_hi=sym("S_hi", m), t_lo=sym("T_lo", m), t_hi=sym("T_hi", m),
            y_lo=sym("Y_lo", m), y_hi=sym("Y_hi", m), t_c=sym("t_c"), k=sym("k"), d_safe=sym("d_safe"),
            kappa=sym("kappa", m),  # the actuator row's coefficient on wdot_min (stt.core.actuator)
            # Only the structurally non-zero entries of each A are symbols (an axis-aligned face
            # then touches one axis of C and W, halving the Jacobian of the avoidance rows).
            A=[sym(f"A{j}", _pattern_sparsity(pat, nf, m)) for j, (nf, pat) in enumerate(patterns)],
            b=[self._rhs_symbol(j, nf) for j, nf in enumerate(self.face_counts)],
            R=[sym(f"R{k}", n, n) for k in range(self.n_pieces)])

    def _sampled_rows(self, rows: "_Rows", s: "_Symbols") -> list:
        """The sampled form's rows (``sample_lift``, ``obstacle:<j>``): the paper's eq.
        ``stt_obs_constr`` at the ``n_samples`` sample times; returns the lifted samples.

        Lifted samples: ``Z = (c(t_s), w(t_s))`` are variables tied to ``(C, W)`` by linear
        equalities, so each log-sum-exp depends on ``2 m`` variables only and the Hessian
        stays block-sparse (an order of magnitude cheaper than the dense form)."""
        m, d, n_samples = self.m, self.degree, self.n_samples
        tau = np.linspace(0.0, 1.0, n_samples)
        basis = np.array([[math.comb(d, i) * t**i * (1 - t) ** (d - i) for i in range(d + 1)] for t in tau])  # (S, n)
        Zc = ca.SX.sym("Zc", m, n_samples)
        Zw = ca.SX.sym("Zw", m, n_samples)
        rows.add("sample_lift", ca.vertcat(ca.vec(Zc - ca.mtimes(s.C, basis.T)), ca.vec(Zw - ca.mtimes(s.W, basis.T))), 0.0, 0.0)
        for j, (A, b) in enumerate(zip(s.A, s.b)):
            # p[f, s] = A_f c_s - |A_f| w_s - b_f - d_safe   (eq. stt_obs_constr)
            # A moving obstacle's b is a column per sample, b + A p(t_s) (stt.methods.proposed.avoidance).
            rhs = b if self.motion_degrees[j] >= 0 else ca.repmat(b, 1, n_samples)
            P = ca.mtimes(A, Zc) - ca.mtimes(ca.fabs(A), Zw) - rhs - s.d_safe
            several = self.face_counts[j] > 1
            lse = ca.vertcat(*[ca.logsumexp(s.k * P[:, i]) / s.k for i in range(n_samples)]) if several else ca.vec(P)
            rows.add(f"obstacle:{j}", lse, 0.0, ca.inf)
        self._basis = basis
        return [ca.vec(Zc), ca.vec(Zw)]

    def _epigraph_slices(self) -> list[slice]:
        """Where each obstacle's epigraph variables ``z`` sit in the decision vector (subdivision form)."""
        if self.avoidance != "subdivision" or not self.face_counts:
            return []
        m, n = self.m, self._n
        start, out = 2 * m * n + 2 * m + 2 * m * n * len(self.lifted), []
        for j, nf in enumerate(self.face_counts):
            out.append(slice(start, start + nf * len(self.pieces_of(j))))
            start += nf * len(self.pieces_of(j))
        return out

    @property
    def lifted(self) -> tuple[int, ...]:
        """The pieces whose control points are lifted: those with a row of some obstacle."""
        if self.pairs is None:
            return tuple(range(self.n_pieces))
        return tuple(sorted(set().union(*self.pairs)))

    def pieces_of(self, j: int) -> tuple[int, ...]:
        """The pieces on which obstacle ``j``'s rows are present (all but with ``rows: lazy``)."""
        return tuple(range(self.n_pieces)) if self.pairs is None else tuple(self.pairs[j])

    def _piece_rows(self, rows: "_Rows", s: "_Symbols") -> list:
        """The subdivision form's rows per obstacle (``hull:<j>``, ``obstacle:<j>``, [`stt.methods.proposed.avoidance`][stt.methods.proposed.avoidance];
        a moving obstacle's on its relative centre) on the pieces ``pieces_of(j)``; returns the
        lifted piece points and the epigraph variables ``z``.

        Lifted pieces: each piece's control points are variables tied to ``(C, W)`` by linear
        equalities, shared by all obstacles, so each hull row touches 3 variables."""
        m, n, lifted = self.m, self.degree + 1, self.lifted
        Pc, Pw = ca.SX.sym("Pc", m, n * len(lifted)), ca.SX.sym("Pw", m, n * len(lifted))
        restricted = [ca.horzcat(*[ca.mtimes(P, s.R[k]) for k in lifted]) if lifted else ca.SX(m, 0) for P in (s.C, s.W)]
        rows.add("piece_lift", ca.vertcat(ca.vec(Pc - restricted[0]), ca.vec(Pw - restricted[1])), 0.0, 0.0)
        blocks = {k: (Pc[:, i * n:(i + 1) * n], Pw[:, i * n:(i + 1) * n]) for i, k in enumerate(lifted)}
        out = [ca.vec(Pc), ca.vec(Pw)]
        for j, (A, b) in enumerate(zip(s.A, s.b)):
            present, r = self.pieces_of(j), self.motion_degrees[j]
            z = ca.SX.sym(f"z{j}", self.face_counts[j], len(present))
            out.append(ca.vec(z))
            own = [blocks[k] for k in present]
            if not present:
                linear = lse = ca.SX(0, 1)
            elif r >= 0:
                cols = b if self.pairs is None else ca.horzcat(*[b[:, k * (r + 1):(k + 1) * (r + 1)] for k in present])
                linear, lse = av.moving_avoidance_rows(own, A, cols, av.elevation_matrix(self.degree, r), z, s.k, s.d_safe)
            else:
                linear, lse = av.avoidance_rows(own, A, b, z, s.k, s.d_safe)
            rows.add(f"hull:{j}", linear, 0.0, ca.inf)
            rows.add(f"obstacle:{j}", lse, 0.0, ca.inf)
        return out

    def _rhs_symbol(self, j: int, nf: int) -> ca.SX:
        """Obstacle ``j``'s right-hand side: ``b`` (static), or ``b + A p`` per sample (sampled form)
        or per piece control point (subdivision form) for a moving one."""
        r = self.motion_degrees[j]
        if r < 0:
            return ca.SX.sym(f"b{j}", nf)
        cols = self.n_samples if self.avoidance == "sampled" else (r + 1) * self.n_pieces
        return ca.SX.sym(f"b{j}", nf, cols)

    def _obstacle_rhs(self, task: Task, breaks: np.ndarray) -> list[np.ndarray]:
        """The values of ``_rhs_symbol`` per obstacle (column-major, as CasADi's ``vec``)."""
        out = []
        for o, r in zip(task.obstacles, self.motion_degrees):
            if r < 0:
                out.append(o.b_array)
            elif self.avoidance == "sampled":
                out.append(o.offset_b(np.linspace(0.0, 1.0, self.n_samples)).ravel(order="F"))
            else:
                offsets = av.obstacle_offsets(o, r, breaks)
                out.append(np.hstack(list(offsets)).ravel(order="F"))
        return out

    def _epigraph(self, task: Task, C, W, mats, breaks) -> list[np.ndarray]:
        """Per obstacle, the exact hull minima ``z`` (``(n_f, K)``) of its rows at ``(C, W)``, on
        the pieces its rows are present on."""
        out = []
        for j, (o, r) in enumerate(zip(task.obstacles, self.motion_degrees)):
            if r < 0:
                z = av.epigraph_start(C, W, o.A_array, o.b_array, mats)
            else:
                offsets = av.obstacle_offsets(o, r, breaks)
                z = av.moving_epigraph_start(C, W, o.A_array, offsets, mats, av.elevation_matrix(self.degree, r))
            out.append(z if self.pairs is None else z[:, list(self.pieces_of(j))])
        return out

    def _lift(self, C, W, mats) -> list[np.ndarray]:
        """The lifted piece points ``(C R_k, W R_k)`` of the lifted pieces, as the NLP orders them."""
        empty = np.zeros((self.m, 0))
        return [np.hstack([empty] + [P @ mats[k] for k in self.lifted]).ravel(order="F") for P in (C, W)]

    @staticmethod
    def structure_of(task: Task, options: ProposedOptions, *, n_pieces: int | None = None, stages: int = 0,
                     pairs: tuple | None = None) -> dict:
        """The structural parameters (the cache key); ``pairs``: per obstacle, the pieces whose
        rows the NLP holds (``None``: all of them; [`stt.methods.proposed.lazy`][stt.methods.proposed.lazy])."""
        sampled = options.avoidance == "sampled"
        return {
            "m": task.m,
            "degree": options.degree,
            "avoidance": options.avoidance,
            "n_samples": _sample_count(task.t_c, options.sample_dt) if sampled else 0,
            "n_pieces": 0 if sampled else (n_pieces or _first_piece_count(task, options)),
            "face_counts": tuple(o.n_faces for o in task.obstacles),
            "face_patterns": tuple(_pattern(o.A_array) for o in task.obstacles),
            "workspace": task.workspace is not None,
            "max_iter": options.max_iter,
            "tol": options.tol,
            "timeout_s": float(options.timeout_s), "stages": stages,
            "motion_degrees": tuple(max(options.degree, o.motion_degree) if o.moving else -1 for o in task.obstacles),
            "pairs": None if pairs is None else tuple(tuple(int(k) for k in p) for p in pairs),
        }

    def _breaks(self, breaks, task: Task) -> np.ndarray:
        """The given breaks, else the first layout's (uniform; split at the waypoint times)."""
        if self.avoidance == "sampled":
            return np.zeros(0)
        return av.layout_breaks(self.n_pieces, av.motion_knots(task)) if breaks is None else np.asarray(breaks, dtype=float)

    def _initial_guess(self, task: Task, w_min: float, mats: np.ndarray, breaks: np.ndarray) -> np.ndarray:
        """Straight line from ``y(0)`` to the target centre, constant width ``w_min``."""
        return self._pack(task, *straight_line(task, w_min, self.degree), mats, breaks)

    def guess_from(self, task: Task, tube: BernsteinTube) -> np.ndarray:
        """A primal start at ``tube``'s control points (lifted variables computed from them)."""
        C, W = np.asarray(tube.center_points, dtype=float), np.asarray(tube.width_points, dtype=float)
        if C.shape != (self.m, self._n):
            raise ValueError(f"initial_tube: expected control points of shape {(self.m, self._n)}, got {C.shape}")
        breaks = self._breaks(None, task)
        mats = av.piece_matrices(self.degree, breaks) if breaks.size else np.zeros((0, self._n, self._n))
        return self._pack(task, C, W, mats, breaks)

    def guess_at(self, task: Task, result: SynthesisResult, breaks: np.ndarray) -> np.ndarray:
        """A warm primal start on ``breaks`` at a previous solve's tube and its rate bounds."""
        C, W = result.tube.center_points, result.tube.width_points
        x0 = self._pack(task, C, W, av.piece_matrices(self.degree, breaks), breaks)
        m, n = self.m, self._n
        x0[2 * m * n: 2 * m * n + 2 * m] = np.concatenate([result.cdot_max, result.wdot_min])
        return x0

    def _pack(self, task: Task, C: np.ndarray, W: np.ndarray, mats: np.ndarray, breaks=None) -> np.ndarray:
        """The primal point of ``(C, W)``; ``breaks`` (uniform by default) are the pieces ``mats`` restrict to."""
        n = self._n
        breaks = self._breaks(breaks, task)
        speed = np.abs(np.diff(C, axis=1)).max(axis=1) * (n - 1) / task.t_c
        wrate = np.minimum(np.diff(W, axis=1).min(axis=1) * (n - 1) / task.t_c, 0.0)
        parts = [C.ravel(order="F"), W.ravel(order="F"), speed, wrate]
        if self.avoidance == "sampled":
            parts += [(C @ self._basis.T).ravel(order="F"), (W @ self._basis.T).ravel(order="F")]
        elif task.obstacles:
            parts += self._lift(C, W, mats)
            parts += [z.ravel(order="F") for z in self._epigraph(task, C, W, mats, breaks)]
        return np.concatenate(parts + ([sg.stage_start(W, task.t_c)] if self.stages else []))

    def _polish_lift(self, task: Task, xs: np.ndarray, C: np.ndarray, W: np.ndarray, mats: np.ndarray,
                     breaks: np.ndarray) -> np.ndarray:
        """Recompute the lifted variables from ``(C, W)`` so that every row is judged on the tube
        itself (IPOPT holds the lifting equalities only to its tolerance); an epigraph
        variable above its recomputed hull minimum is lowered to it."""
        xs = xs.copy()
        m, n = self.m, self._n
        start = 2 * m * n + 2 * m
        if self.avoidance == "sampled":
            lifted = [(C @ self._basis.T).ravel(order="F"), (W @ self._basis.T).ravel(order="F")]
        elif task.obstacles:
            lifted = self._lift(C, W, mats)
        else:
            return xs
        for part in lifted:
            xs[start: start + part.size] = part
            start += part.size
        for sl, z in zip(self._z_slices, self._epigraph(task, C, W, mats, breaks) if self._z_slices else []):
            xs[sl] = np.minimum(xs[sl], z.ravel(order="F"))
        return xs

    def _bounds(self, task: Task, options: ProposedOptions) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
        """Tightened ``(lbg, ubg)``, the untightened lower bounds, and the polished axes."""
        lbg, ubg = self._lbg.copy(), self._ubg.copy()
        if self.avoidance == "subdivision":
            for j, obs in enumerate(task.obstacles):
                # The proof bound of stt.methods.proposed.avoidance: max_j z >= max(d_safe - ln(n_f)/k, MARGIN).
                lbg[self._group_slices[f"obstacle:{j}"]] = av.row_lower_bound(obs.n_faces, options.k, options.d_safe)
        exact_lbg = lbg.copy()
        inequality = lbg < ubg
        lbg = np.where(np.isfinite(lbg) & inequality, lbg + MARGIN, lbg)
        ubg = np.where(np.isfinite(ubg) & inequality, ubg - MARGIN, ubg)
        m, d = self.m, self.degree
        snap = {"start": [], "target": []}
        for key, box, col, group in (("start", task.start, 0, "start_set"), ("target", task.target, d, "target_set")):
            for i in range(m):
                if box.half_width[i] - options.w_min < 4 * MARGIN:
                    # The three rows pin C and W there; as rows they would be degenerate
                    # (LICQ fails and IPOPT wanders), so they are dropped and the two
                    # variables fixed instead (see solve).
                    snap[key].append(i)
                    sl = self._group_slices[group]
                    for row in (sl.start + i, sl.start + m + i, self._group_slices["width_min"].start + i + m * col):
                        lbg[row] = -np.inf
                    if "workspace" in self._group_slices:  # Y may touch S or T there
                        ws = self._group_slices["workspace"].start
                        for row in (ws + i + m * col, ws + m * (d + 1) + i + m * col):
                            lbg[row] = exact_lbg[row]
        return lbg, ubg, exact_lbg, snap

    def _params(self, task: Task, actuator: ActuatorCondition, options: ProposedOptions, u_max: np.ndarray, mats,
                stages, breaks) -> np.ndarray:
        alpha, beta = actuator.alpha, actuator.beta
        ws = task.workspace
        y_lo = np.array(ws.lower) if ws is not None else np.zeros(task.m)
        y_hi = np.array(ws.upper) if ws is not None else np.zeros(task.m)
        p = [u_max, alpha, beta, np.array(task.y0), [options.delta], [options.w_min],
             np.array(task.start.lower), np.array(task.start.upper), np.array(task.target.lower), np.array(task.target.upper),
             y_lo, y_hi, [task.t_c], [options.k], [options.d_safe], actuator.kappa]
        p += [o.A_array.T[o.A_array.T != 0] for o in task.obstacles] + self._obstacle_rhs(task, breaks)
        p += [R.ravel(order="F") for R in mats] + ([stages.parameters()] if self.stages else [])
        return np.concatenate([np.atleast_1d(np.asarray(v, dtype=float)) for v in p])

    def solve(self, task: Task, bounds: SystemBounds, options: ProposedOptions, *, u_max, breaks=None, x0=None,
              raise_on_failure: bool = True, stages=None, actuator: ActuatorCondition | None = None) -> SynthesisResult:
        """Solve eq. ``stts_opt`` for ``task`` with actuator limits ``u_max`` (per axis).

        ``breaks`` are the piece boundaries in ``tau`` (``n_pieces + 1`` of them; uniform by
        default); ``x0`` a primal start (the straight line by default); ``stages``: N >= 2's rows;
        ``actuator`` the actuator row ([`stt.core.actuator.condition_for`][stt.core.actuator.condition_for]; by default the
        ``alpha_mode`` reading of ``bounds``, which the sound reading cannot be).
        """
        if self.structure_of(task, options, n_pieces=self.n_pieces or None, stages=sg.count(stages), pairs=self.pairs) != self._structure:
            raise ValueError("this synthesizer was built for a different problem structure")
        u_max = as_axis_vector(u_max, "controller.u_max", task.m)
        if np.any(u_max <= 0):
            raise ValueError(f"controller.u_max: must be positive, got {u_max.tolist()}")
        breaks = self._breaks(breaks, task)
        mats = av.piece_matrices(self.degree, breaks) if breaks.size else np.zeros((0, self._n, self._n))
        actuator = actuator or condition_for(options.alpha_mode, bounds, u_max)
        p_val = self._params(task, actuator, options, u_max, mats, stages, breaks)
        lbg, ubg, exact_lbg, snap = self._bounds(task, options)
        if x0 is None:
            x0 = self._initial_guess(task, options.w_min, mats, breaks)
        t0 = time.perf_counter()
        lbx, ubx = self._variable_bounds(task, options, snap, actuator)
        sol = self._solver(x0=np.clip(x0, lbx, ubx), p=p_val, lbg=lbg, ubg=ubg, lbx=lbx, ubx=ubx)
        solve_time = time.perf_counter() - t0
        xs = self._polished(task, options, np.asarray(sol["x"]).ravel().copy(), snap, mats, breaks)
        g = np.asarray(self._g_fun(xs, p_val)).ravel()
        result = _public(self._result(task, options, actuator, xs, g, exact_lbg, snap, breaks, solve_time))
        if raise_on_failure and not result.success:
            _raise_failure(result, task, actuator.rhs)
        return result

    def _variable_bounds(self, task: Task, options: ProposedOptions, snap: dict,
                         actuator: ActuatorCondition) -> tuple[np.ndarray, np.ndarray]:
        """``(lbx, ubx)``: the end points the task pins (``snap``, see `_bounds`), the epigraph
        variables' floors, and ``wdot_min <= 0`` under the sound reading."""
        m, n = self.m, self._n
        lbx, ubx = np.full(self._nvar, -np.inf), np.full(self._nvar, np.inf)
        for key, box, col in (("start", task.start, 0), ("target", task.target, n - 1)):
            center = decimal_center(box)
            for i in snap[key]:
                lbx[i + m * col] = ubx[i + m * col] = center[i]
                lbx[m * n + i + m * col] = ubx[m * n + i + m * col] = options.w_min
        for sl, lo in zip(self._z_slices, _moving_floor(task, _epigraph_floor(task))):
            lbx[sl] = np.tile(lo, (sl.stop - sl.start) // lo.size)
        if actuator.sufficient:  # the sound row is derived for wdot_min <= 0 (stt.core.actuator)
            ubx[2 * m * n + m: 2 * m * n + 2 * m] = 0.0
        return lbx, ubx

    def _polished(self, task: Task, options: ProposedOptions, xs: np.ndarray, snap: dict, mats, breaks) -> np.ndarray:
        """IPOPT's point with the pinned end points set exactly (module docstring) and the lifted
        and stage variables recomputed from the tube."""
        m, n = self.m, self._n
        C = xs[: m * n].reshape((m, n), order="F")
        W = xs[m * n: 2 * m * n].reshape((m, n), order="F")
        for key, box, col in (("start", task.start, 0), ("target", task.target, n - 1)):
            center = decimal_center(box)
            for i in snap[key]:
                W[i, col] = options.w_min
                C[i, col] = center[i]
        xs[: m * n], xs[m * n: 2 * m * n] = C.ravel(order="F"), W.ravel(order="F")
        return sg.polish(self._polish_lift(task, xs, C, W, mats, breaks), W, task.t_c, self.stages)

    def _residuals(self, task: Task, g: np.ndarray, exact_lbg: np.ndarray, snap: dict) -> dict[str, float]:
        """The excess of each row group over its untightened bounds (``SynthesisResult.residuals``),
        obstacles by name; equalities and the pinned end points' rows up to ``SNAP_ROUNDING``."""
        m = self.m
        viol = np.maximum(np.maximum(exact_lbg - g, g - self._ubg), 0.0)
        equal = self._lbg == self._ubg
        viol[equal] = np.maximum(viol[equal] - SNAP_ROUNDING, 0.0)
        for key, group in (("start", "start_set"), ("target", "target_set")):
            sl = self._group_slices[group]
            for i in snap[key]:
                for row in (sl.start + i, sl.start + m + i):
                    viol[row] = max(viol[row] - SNAP_ROUNDING, 0.0)
        residuals = {}
        for name, sl in self._group_slices.items():
            label = name
            if ":" in name and not name.startswith("stage:"):
                kind, j = name.split(":")
                label = f"{kind}:{task.obstacles[int(j)].name}"
            residuals[label] = float(viol[sl].max()) if viol[sl].size else 0.0
        return residuals

    def _result(self, task: Task, options: ProposedOptions, actuator: ActuatorCondition, xs: np.ndarray, g: np.ndarray,
                exact_lbg: np.ndarray, snap: dict, breaks: np.ndarray, solve_time: float) -> SynthesisResult:
        """The solve's result: ``success`` only if IPOPT succeeded and every row holds at tolerance 0."""
        m, n = self.m, self._n
        st = self._solver.stats()
        status = str(st.get("return_status", "unknown"))
        residuals = self._residuals(task, g, exact_lbg, snap)
        cdot_max = xs[2 * m * n: 2 * m * n + m]
        wdot_min = xs[2 * m * n + m: 2 * m * n + 2 * m]
        info, rows = {"form": self.avoidance}, ()
        if self.avoidance == "sampled":
            info["samples"] = self.n_samples
        else:
            info["pieces"] = self.n_pieces
            info["breaks"] = [float(v) for v in breaks]
            rows = tuple((g[self._group_slices[f"obstacle:{j}"]], exact_lbg[self._group_slices[f"obstacle:{j}"]])
                         for j in range(len(task.obstacles)))
        return SynthesisResult(
            success=status in _SUCCESS and all(r <= 0.0 for r in residuals.values()),
            status=status,
            iterations=int(st.get("iter_count", -1)),
            build_time_s=self.build_time_s,
            solve_time_s=solve_time,
            objective=float(self._f_fun(xs)),
            tube=BernsteinTube(xs[: m * n].reshape((m, n), order="F"), xs[m * n: 2 * m * n].reshape((m, n), order="F"),
                               task.t_c),
            cdot_max=cdot_max,
            wdot_min=wdot_min,
            residuals=residuals,
            options=options,
            actuator_margin=actuator.margin(cdot_max, wdot_min),
            avoidance=info,
            avoidance_rows=rows,
            stage_margin={k: (self._ubg[sl] - g[sl]).tolist() for k, sl in self._group_slices.items() if k.startswith("stage:")},
        )


_CACHE: dict[tuple, ProposedSynthesizer] = {}


def synthesizer_for(task: Task, options: ProposedOptions, *, n_pieces: int | None = None, stages: int = 0,
                    pairs: tuple | None = None) -> ProposedSynthesizer:
    """A built synthesizer for this structure, reused across calls in one process (``pairs``:
    the rows present, [`stt.methods.proposed.lazy`][stt.methods.proposed.lazy])."""
    s = ProposedSynthesizer.structure_of(task, options, n_pieces=n_pieces, stages=stages, pairs=pairs)
    key = tuple(s.values())
    if key not in _CACHE:
        _CACHE[key] = ProposedSynthesizer(**s)
    return _CACHE[key]
