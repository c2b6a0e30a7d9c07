"""Sample-free obstacle avoidance for the proposed NLP (docs/design.md, "Sample-free avoidance").

The paper imposes eq. ``stt_obs_constr`` at sampled times.  Here ``[0, 1]`` (``tau = t / t_c``)
is split into pieces ``[a_k, b_k]``; on each piece the centre and width are again Bernstein
curves of degree ``d`` whose control points are linear in ``(C, W)``:
``C^(k) = C R_k`` with ``R_k`` the restriction matrix of [`piece_matrices`][stt.methods.proposed.avoidance.piece_matrices] (de Casteljau
subdivision, [`stt.core.bernstein.restrict`][stt.core.bernstein.restrict]).  For a face ``j`` of an obstacle ``A x <= b``,

    s_j(t) = A_j c(t) - |A_j| w(t) - b_j          (the box's closest point to the face)

is a Bernstein curve on the piece with control points ``S_jl = A_j C^(k)_l - |A_j| W^(k)_l - b_j``,
so ``s_j(t) >= min_l S_jl`` on the whole piece (convex hull).  ``s_j(t) > 0`` says face ``j``
separates the box ``c(t) +- w(t)`` from the obstacle.  The NLP holds, per piece ``k`` and face
``j``, an epigraph variable ``z_kj <= S_jl`` (linear rows, one per control point) and imposes the
paper's smoothed max over faces on ``z``:

    (1/k_s) log sum_j exp(k_s (z_kj - d_safe)) >= lb,   lb = max(0, ln(n_f) / k_s - d_safe + margin)

Since the log-sum-exp exceeds the max by at most ``ln(n_f) / k_s``, this proves
``max_j z_kj >= max(d_safe - ln(n_f) / k_s, margin) > 0`` and so ``T(t) cap O = empty`` for
**every** ``t`` in the piece.  The inner min is exact (epigraph rows), so the only
conservatism is the hull's, which shrinks quadratically with the piece length.

Piece layout (``pieces: auto``): ``ceil(L / PIECE_MOTION)`` uniform pieces with ``L`` the
straight-line distance from ``y(0)`` to the target's centre (so the count does not grow with
``t_c``), then pieces whose avoidance row is active and whose hull bound is more than
``REFINE_GAP`` below the clearance actually attained are halved and the NLP re-solved warm
([`pieces_to_refine`][stt.methods.proposed.avoidance.pieces_to_refine]); after a failed solve every piece is halved and the NLP re-solved
cold ([`stt.methods.proposed.driver.synthesize_proposed`][stt.methods.proposed.driver.synthesize_proposed]).

Moving obstacles (docs/design.md, "Moving obstacles").  An obstacle translated by a Bernstein
curve ``p(tau)`` of degree ``q`` is ``{x : A x <= b + A p(tau)}``, so its face function is
``s_j = A_j (c - p) - |A_j| w - b_j``: the static one of the relative centre ``c - p``.  With
``r = max(d, q)``, the tube's piece points are degree-elevated to ``r`` (``C^(k) E``,
[`elevation_matrix`][stt.methods.proposed.avoidance.elevation_matrix]; elevation commutes with restriction) and the translation is elevated
to ``r`` and restricted to the piece, so on the piece the control points of ``s_j`` are
``A_j C^(k) E - |A_j| W^(k) E - (b_j + A_j P^(k))``: the static rows with a right-hand side per
control point ([`moving_offsets`][stt.methods.proposed.avoidance.moving_offsets], [`moving_avoidance_rows`][stt.methods.proposed.avoidance.moving_avoidance_rows]).  The proof is unchanged.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ...core.bernstein import elevate, evaluate, restrict

__all__ = [
    "PIECE_MOTION",
    "REFINE_GAP",
    "MAX_REFINE_ROUNDS",
    "initial_breaks",
    "layout_breaks",
    "motion_knots",
    "piece_matrices",
    "avoidance_rows",
    "epigraph_start",
    "row_lower_bound",
    "smoothed_rows",
    "obstacle_hull_minima",
    "pieces_to_refine",
    "elevation_matrix",
    "relative_degree",
    "moving_offsets",
    "obstacle_offsets",
    "moving_avoidance_rows",
    "moving_epigraph_start",
    "pieces_to_refine_moving",
]

PIECE_MOTION = 0.25
"""Metres of straight-line centre motion per piece of the first ``auto`` layout."""
REFINE_GAP = 0.02
"""A piece is halved when its hull bound lies this far (m) below the clearance attained on it."""
MAX_REFINE_ROUNDS = 3


def initial_breaks(n_pieces: int) -> np.ndarray:
    """Uniform break points ``0 = a_0 < ... < a_K = 1``."""
    if n_pieces < 1:
        raise ValueError(f"synthesis.proposed.pieces: must be >= 1, got {n_pieces}")
    return np.linspace(0.0, 1.0, n_pieces + 1)


def motion_knots(task) -> np.ndarray:
    """Every waypoint time (over ``t_c``) of the task's moving obstacles, sorted, distinct."""
    knots = [o.motion_knots for o in task.obstacles if o.moving]
    return np.unique(np.concatenate(knots)) if knots else np.zeros(0)


def layout_breaks(n_pieces: int, knots) -> np.ndarray:
    """``n_pieces`` pieces whose breaks hold every knot (docs/design.md section 18): uniform
    without knots; with them, the segments between knots, the longest halved until there
    are ``n_pieces`` (so on every piece each waypoint motion is one linear segment)."""
    knots = np.asarray(knots, dtype=float)
    if knots.size == 0:
        return initial_breaks(n_pieces)
    breaks = np.unique(np.concatenate([[0.0, 1.0], knots]))
    if n_pieces < len(breaks) - 1:
        raise ValueError(f"synthesis.proposed.pieces: {n_pieces} cannot hold the {len(knots)} waypoint times "
                         f"(at least {len(breaks) - 1})")
    while len(breaks) - 1 < n_pieces:
        k = int(np.argmax(np.diff(breaks)))
        breaks = np.sort(np.append(breaks, (breaks[k] + breaks[k + 1]) / 2.0))
    return breaks


def auto_piece_count(y0, target_center) -> int:
    """The first ``auto`` layout: one piece per ``PIECE_MOTION`` of straight-line motion, at least 4."""
    dist = float(np.linalg.norm(np.asarray(target_center, float) - np.asarray(y0, float)))
    return max(4, int(math.ceil(dist / PIECE_MOTION - 1e-9)))


def piece_matrices(degree: int, breaks: np.ndarray) -> np.ndarray:
    """``(K, n, n)`` matrices ``R_k`` with ``restrict(C, a_k, a_{k+1}) == C @ R_k``."""
    eye = np.eye(degree + 1)
    return np.stack([restrict(eye, float(a), float(b)) for a, b in zip(breaks[:-1], breaks[1:])])


def avoidance_rows(pieces, A, b, z, p_k, p_dsafe):
    """SX rows of one obstacle over all pieces: ``(linear, lse)``.

    ``pieces`` lists ``(C^(k), W^(k))``, each piece's ``(m, n)`` control points (lifted NLP
    variables tied to ``(C, W)`` by ``C^(k) = C R_k``); ``z`` is an ``(n_f, K)`` symbol.
    ``linear >= 0`` are the epigraph rows ``S_jl - z_kj``; ``lse`` the smoothed max per piece
    (bounded below by the caller, see the module docstring).
    """
    nf = A.shape[0]
    absA = ca.fabs(A)
    linear, lse = [], []
    for k, (Ck, Wk) in enumerate(pieces):
        n = Ck.shape[1]
        S = ca.mtimes(A, Ck) - ca.mtimes(absA, Wk) - ca.repmat(b, 1, n)
        linear.append(ca.vec(S - ca.repmat(z[:, k], 1, n)))
        p = z[:, k] - p_dsafe
        lse.append(ca.logsumexp(p_k * p) / p_k if nf > 1 else p)
    return ca.vertcat(*linear), ca.vertcat(*lse)


def epigraph_start(C: np.ndarray, W: np.ndarray, A: np.ndarray, b: np.ndarray, mats: np.ndarray) -> np.ndarray:
    """A starting ``z`` (``(n_f, K)``, column-major like the NLP's ``vec``): the exact hull minima."""
    out = []
    for Rk in mats:
        S = A @ (C @ Rk) - np.abs(A) @ (W @ Rk) - b[:, None]
        out.append(S.min(axis=1))
    return np.stack(out, axis=1)


def row_lower_bound(n_faces: int, k: float, d_safe: float) -> float:
    """``lb`` of the smoothed row (module docstring) before the margin: ``max(0, ln(n_f)/k - d_safe)``."""
    return max(0.0, math.log(n_faces) / k - d_safe) if n_faces > 1 else 0.0


def smoothed_rows(z: np.ndarray, k: float, d_safe: float) -> np.ndarray:
    """Per piece (column of ``z``, ``(n_f, K)``), the smoothed max of eq. ``stt_obs_constr`` on the
    epigraph values, ``(1/k) log sum_f exp(k (z_f - d_safe))``, evaluated as CasADi's ``logsumexp``
    in the NLP (shifted by the max)."""
    p = z - d_safe
    if p.shape[0] == 1:
        return p[0]
    x = k * p
    top = x.max(axis=0)
    return (top + np.log(np.exp(x - top).sum(axis=0))) / k


def obstacle_hull_minima(C: np.ndarray, W: np.ndarray, obstacle, breaks: np.ndarray, mats=None) -> np.ndarray:
    """``(n_f, K)``: per piece, ``min_l S_fl`` of every face of ``obstacle`` (static, or moving on
    its relative centre) at the tube ``(C, W)``: the largest ``z`` the epigraph rows admit;
    ``mats`` are the pieces' matrices ([`piece_matrices`][stt.methods.proposed.avoidance.piece_matrices]) when the caller has them."""
    d = C.shape[1] - 1
    mats = piece_matrices(d, breaks) if mats is None else mats
    if not obstacle.moving:
        return epigraph_start(C, W, obstacle.A_array, obstacle.b_array, mats)
    r = max(d, obstacle.motion_degree)
    return moving_epigraph_start(C, W, obstacle.A_array, obstacle_offsets(obstacle, r, breaks), mats,
                                 elevation_matrix(d, r))


def pieces_to_refine(C, W, obstacles, breaks, lse_values, lse_lower, *, active_tol: float = 1e-4) -> list[int]:
    """Indices of pieces whose avoidance row is active while the hull is conservative.

    ``lse_values[j]`` and ``lse_lower[j]`` are the per-piece smoothed rows of obstacle ``j`` at
    the solution and their lower bounds.  The attained clearance on a piece is
    ``max_f s_f(t)`` at 9 points of it; the hull bound is ``max_f min_l S_fl``.
    """
    refine = set()
    mats = piece_matrices(C.shape[1] - 1, breaks)
    for (A, b), vals, lows in zip(obstacles, lse_values, lse_lower):
        for k, Rk in enumerate(mats):
            if vals[k] - lows[k] > active_tol:
                continue
            hull = float((A @ (C @ Rk) - np.abs(A) @ (W @ Rk) - b[:, None]).min(axis=1).max())
            tau = np.linspace(breaks[k], breaks[k + 1], 9)
            c, w = evaluate(C, tau), evaluate(W, tau)
            attained = float((A @ c - np.abs(A) @ w - b[:, None]).max(axis=0).min())
            if attained - hull > REFINE_GAP:
                refine.add(k)
    return sorted(refine)


def split(breaks: np.ndarray, pieces: list[int]) -> np.ndarray:
    """The break points with each listed piece halved."""
    mids = [(breaks[k] + breaks[k + 1]) / 2.0 for k in pieces]
    return np.sort(np.concatenate([breaks, mids]))


# ----------------------------------------------------------------------------- moving obstacles


def relative_degree(degree: int, translation_points: np.ndarray) -> int:
    """``r = max(d, q)``: the degree of ``c - p`` for a tube of degree ``d`` and a translation of degree ``q``."""
    return max(int(degree), int(np.asarray(translation_points).shape[-1]) - 1)


def obstacle_offsets(obstacle, to_degree: int, breaks: np.ndarray) -> np.ndarray:
    """``moving_offsets`` of a moving obstacle, its translation given as one Bernstein curve or
    on waypoints (then every piece must lie in one segment: ``layout_breaks``)."""
    A, b = obstacle.A_array, obstacle.b_array
    if obstacle.waypoints is None:
        return moving_offsets(A, b, obstacle.translation_points, to_degree, breaks)
    return np.stack([b[:, None] + A @ obstacle.segment_points(float(a0), float(a1), to_degree)
                     for a0, a1 in zip(breaks[:-1], breaks[1:])])


def elevation_matrix(degree: int, to_degree: int) -> np.ndarray:
    """``(d + 1, r + 1)`` matrix ``E`` with ``elevate(C, r - d) == C @ E``."""
    return elevate(np.eye(degree + 1), to_degree - degree)


def moving_offsets(A: np.ndarray, b: np.ndarray, translation_points: np.ndarray, to_degree: int,
                   breaks: np.ndarray) -> np.ndarray:
    """``(K, n_f, r + 1)``: per piece, ``b + A P^(k)`` with ``P^(k)`` the translation elevated to
    degree ``r`` and restricted to the piece (the right-hand side of each control-point row)."""
    P = np.asarray(translation_points, dtype=float)
    P = elevate(P, to_degree - (P.shape[-1] - 1))
    out = [b[:, None] + A @ restrict(P, float(a0), float(a1)) for a0, a1 in zip(breaks[:-1], breaks[1:])]
    return np.stack(out)


def moving_avoidance_rows(pieces, A, offsets, elevation, z, p_k, p_dsafe):
    """SX rows of one moving obstacle over all pieces, as [`avoidance_rows`][stt.methods.proposed.avoidance.avoidance_rows] for the relative centre.

    ``offsets`` is the ``(n_f, K (r + 1))`` parameter of [`moving_offsets`][stt.methods.proposed.avoidance.moving_offsets] (pieces side by
    side), ``elevation`` the constant ``E`` of [`elevation_matrix`][stt.methods.proposed.avoidance.elevation_matrix].
    """
    nf = A.shape[0]
    absA = ca.fabs(A)
    E = ca.DM(elevation)
    n = elevation.shape[1]
    linear, lse = [], []
    for k, (Ck, Wk) in enumerate(pieces):
        S = ca.mtimes(A, ca.mtimes(Ck, E)) - ca.mtimes(absA, ca.mtimes(Wk, E)) - offsets[:, k * n:(k + 1) * n]
        linear.append(ca.vec(S - ca.repmat(z[:, k], 1, n)))
        p = z[:, k] - p_dsafe
        lse.append(ca.logsumexp(p_k * p) / p_k if nf > 1 else p)
    return ca.vertcat(*linear), ca.vertcat(*lse)


def _moving_hulls(C, W, A, offsets, mats, elevation) -> list[np.ndarray]:
    """Per piece, the control points ``(n_f, r + 1)`` of every relative face function."""
    return [A @ (C @ Rk @ elevation) - np.abs(A) @ (W @ Rk @ elevation) - off for Rk, off in zip(mats, offsets)]


def moving_epigraph_start(C, W, A, offsets, mats, elevation) -> np.ndarray:
    """A starting ``z`` (``(n_f, K)``) for a moving obstacle: the exact hull minima of the relative rows."""
    return np.stack([S.min(axis=1) for S in _moving_hulls(C, W, A, offsets, mats, elevation)], axis=1)


def pieces_to_refine_moving(C, W, obstacle, breaks, lse_values, lse_lower, *, active_tol: float = 1e-4) -> list[int]:
    """[`pieces_to_refine`][stt.methods.proposed.avoidance.pieces_to_refine] for one moving obstacle (a [`stt.core.task.Polytope`][stt.core.task.Polytope] with a
    translation): the attained clearance of the relative face functions against their hull bound."""
    A = obstacle.A_array
    d = C.shape[1] - 1
    r = max(d, obstacle.motion_degree)
    E = elevation_matrix(d, r)
    offsets = obstacle_offsets(obstacle, r, breaks)
    hulls = _moving_hulls(C, W, A, offsets, piece_matrices(d, breaks), E)
    refine = []
    for k, S in enumerate(hulls):
        if lse_values[k] - lse_lower[k] > active_tol:
            continue
        tau = np.linspace(breaks[k], breaks[k + 1], 9)
        c, w = evaluate(C, tau), evaluate(W, tau)
        attained = float((A @ c - np.abs(A) @ w - obstacle.offset_b(tau)).max(axis=0).min())
        if attained - float(S.min(axis=1).max()) > REFINE_GAP:
            refine.append(k)
    return refine
