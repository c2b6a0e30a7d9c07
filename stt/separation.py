"""Separating functions of a tube box and an obstacle, for the all-t certificate (NumPy; SciPy
for the extents of a general polytope). The reading is :mod:`stt.certificate`'s docstring
("Separating functions"): every function is linear in the Bernstein control points
``(C, W)``, so it is itself a Bernstein polynomial of the tube's degree.
"""

from __future__ import annotations

import numpy as np

from .task import Box, Polytope

__all__ = ["axis_extents", "separating_functions", "box_margins"]

_EXTENT_PAD = 1e-9  # relative outward rounding of LP-computed polytope extents


def axis_extents(poly: Polytope) -> tuple[np.ndarray, np.ndarray, bool]:
    """``(lo, hi, empty)``: the obstacle's bounding box (``+-inf`` where unbounded)."""
    A, b = poly.A_array, poly.b_array
    m = A.shape[1]
    lo, hi = np.full(m, -np.inf), np.full(m, np.inf)
    if np.all(np.count_nonzero(A, axis=1) == 1):
        # Every face is axis-aligned: the polytope is exactly a product of intervals.
        for row, bf in zip(A, b):
            i = int(np.flatnonzero(row)[0])
            bound = bf / row[i]
            if row[i] > 0:
                hi[i] = min(hi[i], bound)
            else:
                lo[i] = max(lo[i], bound)
        return lo, hi, bool(np.any(lo > hi))
    from scipy.optimize import linprog

    for i in range(m):
        for sign in (1.0, -1.0):
            cost = np.zeros(m)
            cost[i] = sign
            res = linprog(cost, A_ub=A, b_ub=b, bounds=[(None, None)] * m, method="highs")
            if res.status == 2:
                return lo, hi, True
            if res.status == 3:
                continue
            if res.status != 0:
                raise RuntimeError(f"obstacle {poly.name}: extent LP failed ({res.message})")
            v = float(res.x[i])
            pad = _EXTENT_PAD * max(1.0, abs(v))
            if sign > 0:
                lo[i] = v - pad
            else:
                hi[i] = v + pad
    return lo, hi, False


def separating_functions(C: np.ndarray, W: np.ndarray, poly: Polytope, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Bernstein control points ``(K, d + 1)`` of every separating function ``s_k``."""
    A, b = poly.A_array, poly.b_array
    norms = np.linalg.norm(A, axis=1)
    a_unit = A / norms[:, None]
    rows = [a_unit @ C - np.abs(a_unit) @ W - (b / norms)[:, None]]
    for i in range(C.shape[0]):
        if np.isfinite(hi[i]):
            rows.append((C[i] - W[i] - hi[i])[None])
        if np.isfinite(lo[i]):
            rows.append((lo[i] - C[i] - W[i])[None])
    return np.vstack(rows)


def box_margins(c: np.ndarray, w: np.ndarray, box: Box) -> np.ndarray:
    """Containment slack of ``c +- w`` in ``box``: ``(2, m)``, rows lower side, upper side."""
    return np.vstack([c - w - np.array(box.lower), np.array(box.upper) - c - w])
