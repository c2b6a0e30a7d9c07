"""The proposed actuator-aware tube synthesis: the paper's NLP (eq. ``stts_opt``) in CasADi.

Decision variables per output axis ``i`` (``m`` axes, degree ``d``):
``C_i`` and ``W_i`` (``d + 1`` Bernstein control points each, eq. ``stts``),
``cdot_max,i`` and ``wdot_min,i`` (the variable rate bounds of the paper).

==========================  ==================================================================
paper                       here (group name in :attr:`SynthesisResult.residuals`)
==========================  ==================================================================
eq. stt_opt_cost_function   ``sum_i sum_j ||C_{i,j+1} - C_{i,j}||^2`` (eq. stts_opt_cost_func_desc)
eq. stt_opt_tube_width      ``W_{i,j} >= w_min`` for every control point          (width_min)
eq. stt_opt_center_traj     ``|d / t_c (C_{i,j+1} - C_{i,j})| <= cdot_max,i``     (center_speed)
eq. stt_opt_tube_width_rate ``d / t_c (W_{i,j+1} - W_{i,j}) >= wdot_min,i``       (width_rate)
eq. stt_opt_actuator        ``cdot_max,i - wdot_min,i <= alpha_i u_max,i - beta_i`` (actuator)
eq. stt_opt_ic              ``||C_0 - y(0)||_2 <= delta``                          (start_point)
eq. t-ras, T(0) in S        ``S_lo <= C_0 - W_0``, ``C_0 + W_0 <= S_hi``           (start_set)
eq. stt_opt_tc              ``|C_{d,i} - y_goal,i| + W_{d,i} <= rho_G,i`` per axis (target_set)
eq. stt_obs_constr          ``(1/k) log sum_j exp(k p_j(t_s)) >= 0`` at samples   (obstacle:<name>)
==========================  ==================================================================

with ``p_j = A_j c(t) - |A_j| w(t) - b_j - d_safe``: ``A_j c - |A_j| w`` is ``min_x A_j x``
over the box ``c +- w`` (the paper's ``A_j (c +- w)`` with the sign picked per face), so
``max_j p_j > 0`` says a face of the obstacle separates it from the box.  The per-axis
target reading makes eq. ``stt_opt_tc`` exactly ``T(t_c) in T`` for a box target.

``cdot_max`` and ``wdot_min`` appear in no cost term, so (as the paper writes it) the
solver returns *some* pair that satisfies the constraints, not the tight one; the
result's stats record them as returned, and :mod:`stt.certificate` reports the true
``sup |cdot|`` and ``inf wdot``.

Since the Bernstein derivative's control points are the scaled differences (eq.
``stts_derivative``), the speed, width-rate and actuator constraints hold for all ``t``
by the convex-hull property; only obstacle avoidance is sampled.

The NLP is built once per *structure* (``m``, ``d``, number of samples, obstacle face
counts) with SX symbols and ``nlpsol('ipopt')``; every number a sweep changes (``u_max``,
``alpha``, ``beta``, ``y(0)``, ``delta``, ``w_min``, ``S``, ``T``, ``t_c``, ``k``,
``d_safe``, the obstacles' ``A, b``) is an NLP parameter, so later solves reuse it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from .errors import SynthesisError
from .options import ProposedOptions
from .task import SystemBounds, Task, as_axis_vector
from .tube import BernsteinTube

__all__ = [
    "ProposedOptions",
    "ProposedSynthesizer",
    "SynthesisResult",
    "synthesize_proposed",
]

_SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


@dataclass(frozen=True)
class SynthesisResult:
    """What a solve returned (see eq. ``stts_opt``)."""

    success: bool
    status: str
    iterations: int
    build_time_s: float
    solve_time_s: float
    objective: float
    tube: BernsteinTube
    cdot_max: np.ndarray
    wdot_min: np.ndarray
    residuals: dict[str, float]
    options: ProposedOptions
    actuator_margin: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def violated(self) -> tuple[str, ...]:
        return tuple(name for name, r in self.residuals.items() if r > self.options.feasibility_tol)

    @property
    def stats(self) -> dict:
        return {
            "method": "proposed",
            "solver": "ipopt (casadi nlpsol, SX)",
            "casadi_version": ca.__version__,
            "success": self.success,
            "status": self.status,
            "iterations": self.iterations,
            "build_time_s": self.build_time_s,
            "solve_time_s": self.solve_time_s,
            "objective": self.objective,
            "cdot_max": self.cdot_max.tolist(),
            "wdot_min": self.wdot_min.tolist(),
            "actuator_margin": self.actuator_margin.tolist(),
            "alpha_mode": self.options.alpha_mode,
            "degree": self.options.degree,
            "residuals": dict(self.residuals),
        }


def _sample_count(t_c: float, sample_dt: float) -> int:
    return max(2, int(math.ceil(t_c / sample_dt - 1e-9)) + 1)


class ProposedSynthesizer:
    """The NLP of eq. ``stts_opt`` built once for a structure; :meth:`solve` takes the numbers.

    ``face_counts`` is the number of faces of each obstacle, in task order.
    """

    def __init__(self, *, m: int, degree: int, n_samples: int, face_counts: tuple[int, ...], max_iter: int, tol: float):
        t0 = time.perf_counter()
        self.m, self.degree, self.n_samples, self.face_counts = m, degree, n_samples, tuple(face_counts)
        d = degree
        n = d + 1
        C = ca.SX.sym("C", m, n)
        W = ca.SX.sym("W", m, n)
        cdot_max = ca.SX.sym("cdot_max", m)
        wdot_min = ca.SX.sym("wdot_min", m)

        p_u_max = ca.SX.sym("u_max", m)
        p_alpha = ca.SX.sym("alpha", m)
        p_beta = ca.SX.sym("beta", m)
        p_y0 = ca.SX.sym("y0", m)
        p_delta = ca.SX.sym("delta")
        p_wmin = ca.SX.sym("w_min")
        p_s_lo, p_s_hi = ca.SX.sym("S_lo", m), ca.SX.sym("S_hi", m)
        p_t_lo, p_t_hi = ca.SX.sym("T_lo", m), ca.SX.sym("T_hi", m)
        p_tc = ca.SX.sym("t_c")
        p_k = ca.SX.sym("k")
        p_dsafe = ca.SX.sym("d_safe")
        obs_A = [ca.SX.sym(f"A{j}", nf, m) for j, nf in enumerate(self.face_counts)]
        obs_b = [ca.SX.sym(f"b{j}", nf) for j, nf in enumerate(self.face_counts)]
        params = [p_u_max, p_alpha, p_beta, p_y0, p_delta, p_wmin, p_s_lo, p_s_hi, p_t_lo, p_t_hi, p_tc, p_k, p_dsafe]
        params += [ca.vec(a) for a in obs_A] + obs_b

        dC = C[:, 1:] - C[:, :-1]
        dW = W[:, 1:] - W[:, :-1]
        groups: list[tuple[str, ca.SX, float, float]] = []  # (name, g, lbg, ubg)

        def add(name, expr, lb, ub):
            expr = ca.vec(expr)
            groups.append((name, expr, np.full(expr.shape[0], lb), np.full(expr.shape[0], ub)))

        add("width_min", W - p_wmin, 0.0, ca.inf)
        speed = d / p_tc * dC
        add("center_speed", ca.vertcat(ca.vec(speed) - ca.repmat(cdot_max, d, 1), -ca.vec(speed) - ca.repmat(cdot_max, d, 1)), -ca.inf, 0.0)
        add("width_rate", ca.vec(d / p_tc * dW) - ca.repmat(wdot_min, d, 1), 0.0, ca.inf)
        add("actuator", cdot_max - wdot_min - (p_alpha * p_u_max - p_beta), -ca.inf, 0.0)
        add("start_point", ca.sumsqr(C[:, 0] - p_y0) - p_delta**2, -ca.inf, 0.0)
        add("start_set", ca.vertcat(C[:, 0] - W[:, 0] - p_s_lo, p_s_hi - C[:, 0] - W[:, 0]), 0.0, ca.inf)
        add("target_set", ca.vertcat(C[:, d] - W[:, d] - p_t_lo, p_t_hi - C[:, d] - W[:, d]), 0.0, ca.inf)

        tau = np.linspace(0.0, 1.0, n_samples)
        basis = np.array([[math.comb(d, i) * s**i * (1 - s) ** (d - i) for i in range(n)] for s in tau])  # (S, n)
        # Lifted samples: Z = (c(t_s), w(t_s)) are variables tied to (C, W) by linear
        # equalities, so each log-sum-exp depends on 2m variables only and the Hessian
        # stays block-sparse (an order of magnitude cheaper than the dense form).
        Zc = ca.SX.sym("Zc", m, n_samples)
        Zw = ca.SX.sym("Zw", m, n_samples)
        add("sample_lift", ca.vertcat(ca.vec(Zc - ca.mtimes(C, basis.T)), ca.vec(Zw - ca.mtimes(W, basis.T))), 0.0, 0.0)
        for j, (A, b) in enumerate(zip(obs_A, obs_b)):
            nf = self.face_counts[j]
            # p[f, s] = A_f c_s - |A_f| w_s - b_f - d_safe   (eq. stt_obs_constr)
            P = ca.mtimes(A, Zc) - ca.mtimes(ca.fabs(A), Zw) - ca.repmat(b, 1, n_samples) - p_dsafe
            lse = ca.vertcat(*[ca.logsumexp(p_k * P[:, s]) / p_k for s in range(n_samples)]) if nf > 1 else ca.vec(P)
            add(f"obstacle:{j}", lse, 0.0, ca.inf)
        self._basis = basis

        x = ca.vertcat(ca.vec(C), ca.vec(W), cdot_max, wdot_min, ca.vec(Zc), ca.vec(Zw))
        f = ca.sumsqr(dC)
        g = ca.vertcat(*[grp[1] for grp in groups])
        self._lbg = np.concatenate([grp[2] for grp in groups])
        self._ubg = np.concatenate([grp[3] for grp in groups])
        self._group_slices: list[tuple[str, slice]] = []
        offset = 0
        for name, expr, _, _ in groups:
            self._group_slices.append((name, slice(offset, offset + expr.shape[0])))
            offset += expr.shape[0]
        self._n_params = [p.shape[0] for p in params]
        nlp = {"x": x, "p": ca.vertcat(*params), "f": f, "g": g}
        opts = {
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "print_time": False,
            "ipopt.max_iter": int(max_iter),
            "ipopt.tol": float(tol),
            "ipopt.acceptable_tol": 1e-6,
            "ipopt.mu_strategy": "adaptive",
            # Measured on the paper scenario: same iterations and optimum, ~30 % faster
            # factorizations (MUMPS ordering 6 keeps the KKT fronts small).
            "ipopt.mumps_pivot_order": 6,
            "ipopt.mumps_scaling": 0,
            "ipopt.fast_step_computation": "yes",
            "error_on_fail": False,
        }
        self._solver = ca.nlpsol("stt_proposed", "ipopt", nlp, opts)
        self._n = n
        self.build_time_s = time.perf_counter() - t0

    @staticmethod
    def structure_of(task: Task, options: ProposedOptions) -> dict:
        return {
            "m": task.m,
            "degree": options.degree,
            "n_samples": _sample_count(task.t_c, options.sample_dt),
            "face_counts": tuple(o.n_faces for o in task.obstacles),
            "max_iter": options.max_iter,
            "tol": options.tol,
        }

    def _initial_guess(self, task: Task, w_min: float, u_lim: np.ndarray) -> np.ndarray:
        """Straight line from ``y(0)`` to the target centre, constant width ``w_min``."""
        m, n = self.m, self._n
        s = np.linspace(0.0, 1.0, n)
        C = np.array(task.y0)[:, None] + (task.target.center - np.array(task.y0))[:, None] * s
        W = np.full((m, n), w_min)
        speed = np.abs(np.diff(C, axis=1)).max(axis=1) * (n - 1) / task.t_c
        zc, zw = C @ self._basis.T, W @ self._basis.T
        return np.concatenate([C.ravel(order="F"), W.ravel(order="F"), speed, np.zeros(m), zc.ravel(order="F"), zw.ravel(order="F")])

    def _guess_from(self, tube: BernsteinTube) -> np.ndarray:
        """Start IPOPT at ``tube``'s control points (rates from its own differences)."""
        C, W = np.asarray(tube.center_points, dtype=float), np.asarray(tube.width_points, dtype=float)
        if C.shape != (self.m, self._n):
            raise ValueError(f"initial_tube: expected control points of shape {(self.m, self._n)}, got {C.shape}")
        speed = np.abs(np.diff(C, axis=1)).max(axis=1) * (self._n - 1) / tube.t_c
        wdot = np.minimum(np.diff(W, axis=1).min(axis=1) * (self._n - 1) / tube.t_c, 0.0)
        zc, zw = C @ self._basis.T, W @ self._basis.T
        return np.concatenate([C.ravel(order="F"), W.ravel(order="F"), speed, wdot, zc.ravel(order="F"), zw.ravel(order="F")])

    def solve(self, task: Task, bounds: SystemBounds, options: ProposedOptions, *, u_max, raise_on_failure: bool = True,
              initial_tube: BernsteinTube | None = None) -> SynthesisResult:
        """Solve eq. ``stts_opt`` for ``task`` with actuator limits ``u_max`` (per axis).

        ``initial_tube`` starts IPOPT there instead of at the straight line (the default).
        """
        if self.structure_of(task, options) != {
            "m": self.m, "degree": self.degree, "n_samples": self.n_samples, "face_counts": self.face_counts,
            "max_iter": options.max_iter, "tol": options.tol,
        }:
            raise ValueError("this synthesizer was built for a different problem structure")
        m = task.m
        u_max = as_axis_vector(u_max, "controller.u_max", m)
        if np.any(u_max <= 0):
            raise ValueError(f"controller.u_max: must be positive, got {u_max.tolist()}")
        alpha, beta = bounds.alpha(options.alpha_mode), bounds.beta()
        p = [u_max, alpha, beta, np.array(task.y0), [options.delta], [options.w_min],
             np.array(task.start.lower), np.array(task.start.upper), np.array(task.target.lower), np.array(task.target.upper),
             [task.t_c], [options.k], [options.d_safe]]
        p += [o.A_array.ravel(order="F") for o in task.obstacles] + [o.b_array for o in task.obstacles]
        p_val = np.concatenate([np.atleast_1d(np.asarray(v, dtype=float)) for v in p])
        nvar = 2 * m * self._n + 2 * m + 2 * m * self.n_samples
        t0 = time.perf_counter()
        x0 = self._initial_guess(task, options.w_min, u_max) if initial_tube is None else self._guess_from(initial_tube)
        sol = self._solver(x0=x0, p=p_val, lbg=self._lbg, ubg=self._ubg,
                           lbx=-np.inf * np.ones(nvar), ubx=np.inf * np.ones(nvar))
        solve_time = time.perf_counter() - t0
        st = self._solver.stats()
        status = str(st.get("return_status", "unknown"))
        xs = np.asarray(sol["x"]).ravel()
        g = np.asarray(sol["g"]).ravel()
        viol = np.maximum(np.maximum(self._lbg - g, g - self._ubg), 0.0)
        residuals = {}
        for name, sl in self._group_slices:
            label = name
            if name.startswith("obstacle:"):
                label = f"obstacle:{task.obstacles[int(name.split(':')[1])].name}"
            residuals[label] = float(viol[sl].max()) if viol[sl].size else 0.0
        n = self._n
        C = xs[: m * n].reshape((m, n), order="F")
        W = xs[m * n: 2 * m * n].reshape((m, n), order="F")
        cdot_max = xs[2 * m * n: 2 * m * n + m]
        wdot_min = xs[2 * m * n + m: 2 * m * n + 2 * m]
        margin = alpha * u_max - beta - (cdot_max - wdot_min)
        tube = BernsteinTube(C, W, task.t_c)
        result = SynthesisResult(
            success=status in _SUCCESS and all(r <= options.feasibility_tol for r in residuals.values()),
            status=status,
            iterations=int(st.get("iter_count", -1)),
            build_time_s=self.build_time_s,
            solve_time_s=solve_time,
            objective=float(sol["f"]),
            tube=tube,
            cdot_max=cdot_max,
            wdot_min=wdot_min,
            residuals=residuals,
            options=options,
            actuator_margin=margin,
        )
        result = replace(result, tube=BernsteinTube(C, W, task.t_c, stats=result.stats))
        if raise_on_failure and not result.success:
            violated = result.violated
            what = ", ".join(f"{v} (by {residuals[v]:.3g})" for v in violated) or "none reported"
            hint = ""
            if "actuator" in violated or status in ("Infeasible_Problem_Detected", "Restoration_Failed"):
                need = np.abs(np.diff(tube.center_points, axis=1)).max(axis=1) * options.degree / task.t_c
                hint = (f"; the actuator bound alpha*u_max - beta = {(alpha * u_max - beta).round(4).tolist()} "
                        f"while the tube at the returned point needs cdot_max - wdot_min = {(cdot_max - wdot_min).round(4).tolist()} "
                        f"(centre speed bound {need.round(4).tolist()})")
            raise SynthesisError(
                f"proposed synthesis failed: IPOPT status {status}; constraint groups violated at the returned point: {what}{hint}",
                status=status, violated=violated, stats=result.stats,
            )
        return result


_CACHE: dict[tuple, ProposedSynthesizer] = {}


def synthesizer_for(task: Task, options: ProposedOptions) -> ProposedSynthesizer:
    """A built synthesizer for this structure, reused across calls in one process."""
    s = ProposedSynthesizer.structure_of(task, options)
    key = tuple(s.values())
    if key not in _CACHE:
        _CACHE[key] = ProposedSynthesizer(**s)
    return _CACHE[key]


def synthesize_proposed(task: Task, bounds: SystemBounds, options: ProposedOptions, *, u_max, raise_on_failure: bool = True,
                        initial_tube: BernsteinTube | None = None) -> SynthesisResult:
    """Build (or reuse) the NLP and solve it; raises :class:`SynthesisError` on failure."""
    return synthesizer_for(task, options).solve(task, bounds, options, u_max=u_max, raise_on_failure=raise_on_failure,
                                                initial_tube=initial_tube)
