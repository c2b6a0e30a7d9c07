"""Bernstein polynomial algebra on tau in [0, 1] (NumPy only).

Paper mapping (eq. ``stts``): a curve of degree ``d`` is
``c(tau) = sum_i C_i B_i^d(tau)`` with ``B_i^d(tau) = binom(d, i) tau^i (1 - tau)^(d - i)``
and ``tau = t / t_c``.  Its derivative with respect to ``tau`` (eq. ``stts_derivative``,
before the ``1 / t_c`` factor) has control points ``d (C_{i+1} - C_i)``.

Control points are arrays whose **last** axis indexes the basis, so an ``(m, d + 1)``
array holds one curve per output axis.  Every function here is vectorized over the
leading axes.

The convex-hull property (a curve lies between the min and max of its control points
on [0, 1]) plus de Casteljau subdivision gives the rigorous bounds that
:mod:`stt.certificate` relies on.
"""

from __future__ import annotations

from math import comb

import numpy as np

__all__ = [
    "evaluate",
    "basis_matrix",
    "derivative",
    "elevate",
    "subdivide",
    "restrict",
    "hull_bounds",
    "monomial_to_bernstein",
    "bernstein_to_monomial",
]


def _as_points(points) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim == 0 or pts.shape[-1] < 1:
        raise ValueError("control points need at least one entry along the last axis")
    return pts


def basis_matrix(degree: int, tau) -> np.ndarray:
    """Matrix ``M[k, i] = B_i^degree(tau_k)`` for a 1-D array of tau values."""
    if degree < 0:
        raise ValueError(f"degree must be >= 0, got {degree}")
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    i = np.arange(degree + 1)
    binom = np.array([comb(degree, k) for k in i], dtype=float)
    # tau**0 == 1 also at tau == 0, so the endpoints interpolate exactly.
    return binom * tau[:, None] ** i * (1.0 - tau[:, None]) ** (degree - i)


def evaluate(points, tau) -> np.ndarray:
    """Evaluate Bernstein curve(s) at ``tau``; result shape ``points.shape[:-1] + tau.shape``."""
    pts = _as_points(points)
    tau_arr = np.asarray(tau, dtype=float)
    m = basis_matrix(pts.shape[-1] - 1, tau_arr.ravel())
    out = pts @ m.T
    return out.reshape(pts.shape[:-1] + tau_arr.shape)


def derivative(points) -> np.ndarray:
    """Control points of ``d c / d tau``: ``d (C_{i+1} - C_i)``, degree ``d - 1``.

    A degree-0 curve has derivative zero, returned as a single zero control point.
    """
    pts = _as_points(points)
    d = pts.shape[-1] - 1
    if d == 0:
        return np.zeros_like(pts)
    return d * np.diff(pts, axis=-1)


def elevate(points, times: int = 1) -> np.ndarray:
    """Degree elevation by ``times``: the same curve with ``times`` more control points."""
    pts = _as_points(points)
    for _ in range(times):
        n = pts.shape[-1]  # current degree + 1 ; new degree is n
        i = np.arange(1, n) / n
        inner = i * pts[..., :-1] + (1.0 - i) * pts[..., 1:]
        pts = np.concatenate([pts[..., :1], inner, pts[..., -1:]], axis=-1)
    return pts


def subdivide(points, s: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """De Casteljau split at ``s``: control points of the curve on [0, s] and on [s, 1],
    each re-parameterized to [0, 1]."""
    pts = _as_points(points).copy()
    n = pts.shape[-1]
    left = np.empty_like(pts)
    right = np.empty_like(pts)
    left[..., 0] = pts[..., 0]
    right[..., -1] = pts[..., -1]
    for r in range(1, n):
        pts = (1.0 - s) * pts[..., :-1] + s * pts[..., 1:]
        left[..., r] = pts[..., 0]
        right[..., n - 1 - r] = pts[..., -1]
    return left, right


def restrict(points, tau_a: float, tau_b: float) -> np.ndarray:
    """Control points of the curve restricted to [tau_a, tau_b], re-parameterized to [0, 1]."""
    if not 0.0 <= tau_a < tau_b <= 1.0:
        raise ValueError(f"need 0 <= tau_a < tau_b <= 1, got [{tau_a}, {tau_b}]")
    pts = _as_points(points)
    if tau_b < 1.0:
        pts, _ = subdivide(pts, tau_b)
    if tau_a > 0.0:
        _, pts = subdivide(pts, tau_a / tau_b)
    return pts


def hull_bounds(points, tau_a: float = 0.0, tau_b: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Rigorous (min, max) bounds of the curve on [tau_a, tau_b] from the convex hull
    of its restricted control points."""
    pts = restrict(points, tau_a, tau_b) if (tau_a, tau_b) != (0.0, 1.0) else _as_points(points)
    return pts.min(axis=-1), pts.max(axis=-1)


def monomial_to_bernstein(coefficients) -> np.ndarray:
    """Exact change of basis: ``sum_j a_j tau^j`` -> Bernstein control points of the same degree.

    ``C_i = sum_{j <= i} binom(i, j) / binom(d, j) a_j``.
    """
    a = _as_points(coefficients)
    d = a.shape[-1] - 1
    t = np.zeros((d + 1, d + 1))
    for i in range(d + 1):
        for j in range(i + 1):
            t[i, j] = comb(i, j) / comb(d, j)
    return a @ t.T


def bernstein_to_monomial(points) -> np.ndarray:
    """Inverse of :func:`monomial_to_bernstein`:
    ``a_j = binom(d, j) sum_{i <= j} (-1)^(j - i) binom(j, i) C_i``."""
    c = _as_points(points)
    d = c.shape[-1] - 1
    t = np.zeros((d + 1, d + 1))
    for j in range(d + 1):
        for i in range(j + 1):
            t[j, i] = comb(d, j) * comb(j, i) * (-1) ** (j - i)
    return c @ t.T
