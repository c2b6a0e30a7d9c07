"""stt.core.bernstein against closed forms and hand-derived control points (deterministic, milliseconds).

tests/test_bernstein.py checks the algebra's properties on random curves (hypothesis); this
file pins what the certificate's proof uses on curves whose answer is known by hand: the
basis ``binom(d, i) tau^i (1 - tau)^(d - i)``, the derivative's control points
``d (C_{i+1} - C_i)``, de Casteljau's split written out for degree 2, the hull bounds, and
the certified minimum and the nonpositive set of curves whose minimum and roots are known in
closed form (``|1 - 2 tau|``, ``(tau - 1/3)^2 - 0.1``, ``(tau - 1/4)(tau - 3/4)``, constants),
including the ties the branch and bound decides (a constant curve, a minimum at an end point).
These are the tests the mutation run (tools/mutation.py) kills the module's mutants with.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from stt.core.bernstein import (
    CertifiedMin,
    _halve,
    basis_matrix,
    bernstein_to_monomial,
    derivative,
    elevate,
    evaluate,
    hull_bounds,
    minimize_each,
    minimize_max,
    monomial_to_bernstein,
    nonpositive_intervals,
    restrict,
    subdivide,
)

TAU = np.array([0.0, 0.2, 0.5, 0.9, 1.0])


def _curve(P, tau) -> np.ndarray:
    """``sum_i P_i binom(d, i) tau^i (1 - tau)^(d - i)`` in plain math, per row of ``P``."""
    P = np.atleast_2d(np.asarray(P, dtype=float))
    d = P.shape[-1] - 1
    return np.array([[sum(p[i] * math.comb(d, i) * t**i * (1 - t) ** (d - i) for i in range(d + 1)) for t in tau]
                     for p in P])


def _quadratic(a: float, b: float, c: float) -> list[float]:
    """Bernstein points of ``a + b tau + c tau^2`` (degree 2): ``(a, a + b/2, a + b + c)``."""
    return [a, a + b / 2.0, a + b + c]


def test_basis_is_binomial_times_powers():
    M = basis_matrix(3, TAU)
    expected = [[math.comb(3, i) * t**i * (1 - t) ** (3 - i) for i in range(4)] for t in TAU]
    np.testing.assert_allclose(M, expected, rtol=1e-15, atol=0)
    assert M[0].tolist() == [1.0, 0.0, 0.0, 0.0] and M[-1].tolist() == [0.0, 0.0, 0.0, 1.0]
    assert basis_matrix(0, [0.3, 1.0]).tolist() == [[1.0], [1.0]]
    assert basis_matrix(2, 0.5).tolist() == [[0.25, 0.5, 0.25]]
    with pytest.raises(ValueError, match="degree must be >= 0"):
        basis_matrix(-1, TAU)


def test_basis_is_real_valued_at_high_degree_and_integer_tau():
    # binom(70, 35) > 2^63 and 2^64 overflow int64: both are read as floats
    M = basis_matrix(70, [0.5, 0.25])
    assert M.dtype == np.float64 and np.allclose(M.sum(axis=1), 1.0, rtol=0, atol=1e-12)
    assert M[0, 35] == pytest.approx(math.comb(70, 35) / 2.0**70, rel=1e-12)
    # outside [0, 1] the basis is the same polynomial: B_64^64(2) = 2^64
    assert basis_matrix(64, 2)[0, -1] == 2.0**64


def test_evaluate_is_the_basis_sum_with_the_shape_of_its_arguments():
    P = np.array([[1.0, -2.0, 0.5, 3.0], [0.0, 4.0, -1.0, 2.0]])
    np.testing.assert_allclose(evaluate(P, TAU), _curve(P, TAU), rtol=1e-14, atol=1e-15)
    assert evaluate(P, 0.5).shape == (2,) and evaluate(P, [[0.1, 0.2], [0.3, 0.4]]).shape == (2, 2, 2)
    assert evaluate(P[0], [[0.1, 0.2], [0.3, 0.4]])[1, 0] == pytest.approx(_curve(P[0], [0.3])[0, 0], rel=1e-14)
    with pytest.raises(ValueError, match="at least one entry"):
        evaluate(np.zeros((2, 0)), TAU)
    with pytest.raises(ValueError, match="at least one entry"):
        evaluate(3.0, TAU)


def test_derivative_points_and_values():
    # c(tau) = 1 + 2 tau - 3 tau^2 + tau^3: c'(tau) = 2 - 6 tau + 3 tau^2
    c = np.array([1.0, 1.0 + 2 / 3, 1.0 + 4 / 3 - 1.0, 1.0 + 2.0 - 3.0 + 1.0])
    dP = derivative(c)
    np.testing.assert_allclose(dP, 3 * np.diff(c), rtol=1e-15)
    np.testing.assert_allclose(_curve(dP, TAU)[0], 2 - 6 * TAU + 3 * TAU**2, rtol=1e-13, atol=1e-14)
    rows = derivative([[1.0, 4.0], [2.0, -1.0]])
    assert rows.tolist() == [[3.0], [-3.0]]
    const = derivative([[5.0], [-2.0]])
    assert const.tolist() == [[0.0], [0.0]] and const.shape == (2, 1)


def test_change_of_basis_by_hand():
    # a0 + a1 tau + a2 tau^2 + a3 tau^3 -> C_i = sum_{j <= i} binom(i, j) / binom(3, j) a_j
    a = [2, -3, 5, 1]  # integer coefficients are read as reals
    C = monomial_to_bernstein(a)
    np.testing.assert_allclose(C, [2.0, 2.0 - 1.0, 2.0 - 2.0 + 5 / 3, 2.0 - 3.0 + 5.0 + 1.0], rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(_curve(C, TAU)[0], 2 - 3 * TAU + 5 * TAU**2 + TAU**3, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(monomial_to_bernstein([[1.0, 2.0], [0.0, -4.0]]), [[1.0, 3.0], [0.0, -4.0]], rtol=1e-15)
    # the inverse: a_j = binom(d, j) sum_{i <= j} (-1)^(j - i) binom(j, i) C_i
    np.testing.assert_allclose(bernstein_to_monomial([2, 1, 4]), [2.0, 2 * (1 - 2), 4 - 2 * 1 + 2], rtol=1e-15)
    np.testing.assert_allclose(bernstein_to_monomial(C), a, rtol=1e-14, atol=1e-14)


def test_degree_elevation_by_hand():
    # degree d -> d + 1: C'_i = (i / (d + 1)) C_{i-1} + (1 - i / (d + 1)) C_i
    np.testing.assert_allclose(elevate([1, 5]), [1.0, 3.0, 5.0], rtol=1e-15)
    np.testing.assert_allclose(elevate([[1.0, 5.0]], times=2), [[1.0, 1 + 4 / 3, 1 + 8 / 3, 5.0]], rtol=1e-15)
    P = [3.0, -2.0, 7.0]
    np.testing.assert_allclose(elevate(P), [3.0, 3.0 / 3 + (-2.0) * 2 / 3, (-2.0) * 2 / 3 + 7.0 / 3, 7.0], rtol=1e-15)
    np.testing.assert_allclose(_curve(elevate(P, times=3), TAU), _curve(P, TAU), rtol=1e-13, atol=1e-13)
    assert np.array_equal(elevate(P, times=0), P)


def test_de_casteljau_split_of_a_quadratic_by_hand():
    p0, p1, p2, s = 2.0, -1.0, 5.0, 0.3
    left, right = subdivide([p0, p1, p2], s)
    q0, q1 = (1 - s) * p0 + s * p1, (1 - s) * p1 + s * p2
    r = (1 - s) * q0 + s * q1
    np.testing.assert_allclose(left, [p0, q0, r], rtol=1e-15)
    np.testing.assert_allclose(right, [r, q1, p2], rtol=1e-15)
    left, right = subdivide([[0, 1, 4], [1, 1, 1]])  # default s = 1/2, vectorized, integer points read as reals
    np.testing.assert_allclose(left, [[0.0, 0.5, 1.5], [1.0, 1.0, 1.0]], rtol=1e-15)
    np.testing.assert_allclose(right, [[1.5, 2.5, 4.0], [1.0, 1.0, 1.0]], rtol=1e-15)
    P = [3.0, -2.0, 7.0, 1.0]
    lo, hi = subdivide(P, 0.6)
    np.testing.assert_allclose(_curve(lo, TAU)[0], _curve(P, 0.6 * TAU)[0], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(_curve(hi, TAU)[0], _curve(P, 0.6 + 0.4 * TAU)[0], rtol=1e-13, atol=1e-13)


def test_halving_splits_every_interval_in_two_by_hand():
    """The branch and bound's step: pieces ``(q, k, n)`` on ``[a, a + h]`` become ``(2q, k, n)``,
    each piece's left half then its right half, on ``[a, a + h/2]`` and ``[a + h/2, a + h]``."""
    P = np.array([[[0.0, 1.0, 4.0], [1.0, 1.0, 1.0]], [[2.0, 0.0, 2.0], [3.0, 1.0, -1.0]]])  # q = 2, k = 2, degree 2
    halves, starts, h = _halve(P, np.array([0.0, 0.5]), 0.5)
    assert halves.shape == (4, 2, 3) and h == 0.25
    np.testing.assert_array_equal(starts, [0.0, 0.25, 0.5, 0.75])
    np.testing.assert_array_equal(halves[0, 0], [0.0, 0.5, 1.5])  # the first piece's first curve, left half
    np.testing.assert_array_equal(halves[1, 0], [1.5, 2.5, 4.0])  # ... and its right half
    np.testing.assert_array_equal(halves[2, 1], [3.0, 2.0, 1.0])
    np.testing.assert_array_equal(halves[3, 1], [1.0, 0.0, -1.0])


def test_restriction_and_its_hull_bounds():
    P = np.array([[3.0, -2.0, 7.0, 1.0], [0.0, 1.0, -1.0, 0.5]])
    for a, b in ((0.0, 0.4), (0.25, 1.0), (0.3, 0.7)):
        R = restrict(P, a, b)
        np.testing.assert_allclose(_curve(R, TAU), _curve(P, a + (b - a) * TAU), rtol=1e-12, atol=1e-12)
        lo, hi = hull_bounds(P, a, b)
        assert lo.tolist() == R.min(axis=-1).tolist() and hi.tolist() == R.max(axis=-1).tolist()
    lo, hi = hull_bounds(P)
    assert lo.tolist() == [-2.0, -1.0] and hi.tolist() == [7.0, 1.0]
    # over the last axis for any leading shape: (pieces, curves, points) as the branch and bound passes them
    lo, hi = hull_bounds(np.stack([P, -P]))
    assert lo.tolist() == [[-2.0, -1.0], [-7.0, -1.0]] and hi.tolist() == [[7.0, 1.0], [2.0, 1.0]]
    assert np.array_equal(restrict(P, 0.0, 1.0), P)
    for a, b in ((0.5, 0.5), (-0.1, 0.5), (0.2, 1.1), (1.0, 1.0), (0.0, 2.0), (0.0, 0.0)):
        with pytest.raises(ValueError, match="need 0 <= tau_a < tau_b <= 1"):
            restrict(P, a, b)
        with pytest.raises(ValueError, match="need 0 <= tau_a < tau_b <= 1"):
            hull_bounds(P, a, b)


def test_certified_minimum_of_the_absolute_value_kink():
    # max(1 - 2 tau, 2 tau - 1) = |1 - 2 tau|: minimum 0 at tau = 1/2, the first midpoint tried
    r = minimize_max(np.array([[1.0, -1.0], [-1.0, 1.0]]), tol=1e-6, max_depth=18)
    assert r == CertifiedMin(lower=0.0, value=0.0, tau=0.5, converged=True)


@pytest.mark.parametrize("tol", [1e-3, 1e-9])
def test_certified_minimum_of_a_quadratic_brackets_its_closed_form(tol):
    # (tau - 1/3)^2 - 0.1 = (1/9 - 0.1) - (2/3) tau + tau^2: minimum -0.1 at tau = 1/3
    r = minimize_max(np.array([_quadratic(1 / 9 - 0.1, -2 / 3, 1.0)]), tol=tol, max_depth=18)
    assert r.lower <= -0.1 <= r.value and r.value - r.lower <= tol and r.converged
    assert r.value == pytest.approx((r.tau - 1 / 3) ** 2 - 0.1, abs=1e-15)
    assert abs(r.tau - 1 / 3) <= math.sqrt(tol) + 1e-12


def test_certified_minimum_with_too_little_depth_is_not_converged_and_still_a_bound():
    r = minimize_max(np.array([_quadratic(1 / 9 - 0.1, -2 / 3, 1.0)]), tol=1e-12, max_depth=3)
    assert r.converged is False and r.lower < -0.1 < r.value
    # the lower bound is the hull bound of the surviving depth-3 pieces: at least the bound at depth 0
    assert r.lower >= min(_quadratic(1 / 9 - 0.1, -2 / 3, 1.0))
    # the best sampled point: midpoints of the depth-3 pieces, tau = 5/16 is closest to 1/3
    assert r.tau == 5 / 16 and r.value == pytest.approx((5 / 16 - 1 / 3) ** 2 - 0.1, abs=1e-15)


def test_certified_minimum_ties_keep_the_first_point_and_stop():
    # a constant: every candidate ties, tau = 0 stays; the bound meets the value at once
    assert minimize_max(np.array([[0.7, 0.7, 0.7]]), tol=0.0, max_depth=5) == CertifiedMin(0.7, 0.7, 0.0, True)
    # minimum at the end point 1: attained there exactly
    r = minimize_max(np.array([[3.0, 2.0, -1.5]]), tol=1e-9, max_depth=18)
    assert (r.value, r.tau, r.converged) == (-1.5, 1.0, True) and r.lower == -1.5
    # the max of two curves whose minimum is at a crossing inside the interval
    r = minimize_max(np.array([_quadratic(0.0, 1.0, 0.0), _quadratic(0.6, -1.0, 0.0)]), tol=1e-5, max_depth=18)
    assert r.lower <= 0.3 <= r.value <= 0.3 + 1e-5 and abs(r.tau - 0.3) <= 1e-5 and r.converged


def test_minimize_each_is_one_certified_minimum_per_row():
    out = minimize_each(np.array([[1.0, -1.0], [2.0, 3.0], [5.0, 5.0]]), tol=1e-9, max_depth=20)
    assert [(r.value, r.tau) for r in out] == [(-1.0, 1.0), (2.0, 0.0), (5.0, 0.0)]
    assert all(r.converged and r.lower == r.value for r in out)
    (single,) = minimize_each(np.array([4.0, 1.0, 4.0]), tol=1e-9, max_depth=20)
    assert single.value == 2.5 and single.tau == 0.5


def test_nonpositive_set_of_a_quadratic_with_two_roots():
    # (tau - 1/4)(tau - 3/4) = 3/16 - tau + tau^2 <= 0 exactly on [1/4, 3/4]
    P = np.array([_quadratic(3 / 16, -1.0, 1.0)])
    (iv,) = nonpositive_intervals(P, tol=1e-4, max_depth=18)
    assert iv[0] <= 0.25 <= iv[0] + 1e-4 and iv[1] - 1e-4 <= 0.75 <= iv[1]
    # dyadic roots: the pieces meet the roots exactly, so the set is the outer approximation of [1/4, 3/4]
    (iv,) = nonpositive_intervals(P, tol=0.1, max_depth=18)
    assert iv[0] <= 0.25 and iv[1] >= 0.75 and iv[1] - iv[0] <= 0.5 + 2 * 0.125


def test_nonpositive_set_edge_cases():
    assert nonpositive_intervals(np.array([[0.0, 0.0]]), tol=1e-3, max_depth=10) == [[0.0, 1.0]]     # == 0 counts
    assert nonpositive_intervals(np.array([[-1.0, -2.0, -0.5]]), tol=1e-3, max_depth=10) == [[0.0, 1.0]]
    assert nonpositive_intervals(np.array([[1.0, 0.5, 2.0]]), tol=1e-3, max_depth=10) == []
    # |1 - 2 tau| <= 0 only at 1/2: the two pieces beside it stay undecided down to the first length
    # below tol, 2^-17, and are returned merged (an outer approximation)
    h = 2.0**-17
    assert nonpositive_intervals(np.array([[1.0, -1.0], [-1.0, 1.0]]), tol=1e-5, max_depth=18) == [[0.5 - h, 0.5 + h]]
    # a line through 0 at tau = 1/2 with max_depth 0: the mixed whole interval is returned undecided
    assert nonpositive_intervals(np.array([[-1.0, 1.0]]), tol=1e-6, max_depth=0) == [[0.0, 1.0]]
    # tau - 0.3 with tol = 1/8: pieces are halved while h >= tol, so the undecided piece is [1/4, 5/16]
    assert nonpositive_intervals(np.array([[-0.3, 0.7]]), tol=0.125, max_depth=18) == [[0.0, 0.3125]]
    (iv,) = nonpositive_intervals(np.array([[-1.0, 1.0]]), tol=1e-5, max_depth=18)
    assert iv[0] == 0.0 and 0.5 <= iv[1] <= 0.5 + 1e-5
    # two separate pieces stay separate: (tau - 0.3)(tau - 0.7) >= 0 ... as -(...) <= 0 outside [0.3, 0.7]
    P = -np.array([_quadratic(0.21, -1.0, 1.0)])
    a, b = nonpositive_intervals(P, tol=1e-5, max_depth=18)
    assert a[0] == 0.0 and 0.3 <= a[1] <= 0.3 + 1e-5 and 0.7 - 1e-5 <= b[0] <= 0.7 and b[1] == 1.0
