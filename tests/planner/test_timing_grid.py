"""q(s) on the timing's grid: per-interval cubics and their derivatives."""

import numpy as np
import pytest

from kinematics import iiwa14
from planner import CartesianPath, follow_path
from planner.path import demo_waypoints
from planner.timing.grid import PathGrid

ARM = iiwa14()


@pytest.fixture(scope="module")
def demo():
    jp = follow_path(ARM, CartesianPath.from_poses(demo_waypoints()[:3]))
    return jp, PathGrid(ARM, jp)


def _fd(jp, s, h=2e-4):
    """dq/ds, d2q/ds2, d3q/ds3 by central differences of IK around s (all inside one knot interval)."""
    q = jp.configuration_at(ARM, s[:, None] + h * np.array([-2.0, -1.0, 0.0, 1.0, 2.0]))
    d1 = (q[:, 3] - q[:, 1]) / (2 * h)
    d2 = (q[:, 3] - 2 * q[:, 2] + q[:, 1]) / h**2
    d3 = (q[:, 4] - 2 * q[:, 3] + 2 * q[:, 1] - q[:, 0]) / (2 * h**3)
    return d1, d2, d3


def test_grid_points_are_the_path_samples_and_the_waypoints(demo):
    jp, grid = demo
    assert np.all(np.isin(np.round(jp.s, 12), np.round(grid.s, 12)))
    assert np.all(grid.count >= 65)
    # the two copies of a waypoint are kept apart, with a zero step between them
    assert grid.s[grid.start[1]] == grid.s[grid.start[1] - 1] == 1.0
    assert grid.h[grid.start[1] - 1] == 0.0


def test_derivatives_match_finite_differences_inside_the_intervals(demo):
    jp, grid = demo
    rng = np.random.default_rng(3)
    i = rng.integers(0, len(grid.h), 60)
    i = i[grid.h[i] > 0]
    s = grid.s[i] + grid.h[i] * rng.uniform(0.25, 0.75, len(i))
    seg = grid.seg[i]
    q1, q2, q3 = grid.at(s, seg)
    d1, d2, d3 = _fd(jp, s)
    scale = lambda d: np.maximum(np.abs(d), 1.0)  # noqa: E731
    assert np.max(np.abs(q1 - d1) / scale(d1)) < 1e-4
    assert np.max(np.abs(q2 - d2) / scale(d2)) < 1e-3
    assert np.max(np.abs(q3 - d3) / scale(d3)) < 0.05


def test_the_third_derivative_jumps_at_a_knot_as_the_arm_angle_spline_does():
    """Each interval has its own cubic: the third derivatives on both sides of a knot are
    those of finite differences taken on that side (a central difference would average
    them). Near waypoint 3 of the demo loop the jump is large (q3 changes sign)."""
    jp = follow_path(ARM, CartesianPath.from_poses(demo_waypoints()))
    grid = PathGrid(ARM, jp)
    inner = np.zeros(len(grid.s), dtype=bool)
    inner[1:-1] = (grid.h[1:] > 0) & (grid.h[:-1] > 0)  # not a segment's end
    knots = np.flatnonzero(np.isin(np.round(grid.s, 12), np.round(jp.s, 12)) & inner)
    eps = 1e-6
    left = grid.at(grid.s[knots] - eps, grid.seg[knots])[2]
    right = grid.at(grid.s[knots] + eps, grid.seg[knots])[2]
    jump = np.max(np.abs(left - right), axis=1)
    k = int(np.argmax(jump))
    assert jump[k] > 0.5 * np.max(np.abs(left[k]))  # a real jump
    s, h = grid.s[knots[k]], grid.h[knots[k]]
    fd_left = _fd(jp, np.array([s - 0.5 * h]), 0.05 * h)[2][0]
    fd_right = _fd(jp, np.array([s + 0.5 * h]), 0.05 * h)[2][0]
    tol = 0.05 * np.max(np.abs(left[k]))
    assert np.max(np.abs(left[k] - fd_left)) < tol and np.max(np.abs(right[k] - fd_right)) < tol
    # the point's own q3 is the larger of both sides (the speed cap must hold for both)
    assert np.all(np.abs(grid.q3[knots[k]]) >= np.minimum(np.abs(left[k]), np.abs(right[k])) - 1e-9)


def test_first_and_second_derivatives_at_the_points_are_those_of_both_sides(demo):
    jp, grid = demo
    k = grid.start[1] + 5
    from_left = [d[0] for d in grid.at(np.array([grid.s[k] - 1e-12]), np.array([1]))]
    from_right = [d[0] for d in grid.at(np.array([grid.s[k] + 1e-12]), np.array([1]))]
    assert np.allclose(grid.q1[k], 0.5 * (from_left[0] + from_right[0]), rtol=1e-6, atol=1e-9)
    assert np.allclose(grid.q2[k], 0.5 * (from_left[1] + from_right[1]), rtol=1e-6, atol=1e-6)
