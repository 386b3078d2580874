"""The joint grid across singular points, the last stage of following from q0 (issue 14: follow
a path from q0 "wherever a continuous joint path exists"): near-singular line 48 of
benchmarks/planner.py's from-q0 suites, refused before (q3 "jumps 4.481 rad"), has a continuous
joint path only through the shoulder singular point at s = 0.267, onto the other shoulder
branch; the dense search of tests/dense_search.py found it (and no path of q0's branch). And
the property's lines (tests/planner/test_follow_complete.py) from near both singularities whose
only continuous path goes straight through the wrist point in the first samples."""

import numpy as np
import pytest

from planner import follow_path, time_parameterize

from ..dense_search import dense_search
from .test_follow_complete import _short_line
from .test_follow_from_q0 import ARM, _check, _line

NEAR_48 = ([0.7663834925220416, 0.0008831730957521165, 2.327245614446014, 0.5816089630730634, -0.04859645639467036,
            -0.0009882356364618963, 0.3221305573180997],
           [[-0.9870458796748698, 0.05498432413070565, -0.1507221135625173, 0.37331726406283783],
            [-0.10769969511265486, -0.9233907338119861, 0.3684431141747707, -0.25165951680903964],
            [-0.11891680743067416, 0.37990298341820294, 0.9173508140839276, 1.0862732839915195], [0, 0, 0, 1]])


def test_a_line_only_a_pass_through_a_singular_point_follows_is_followed_through_it():
    """The joint path starts at q0, changes the shoulder's branch once, mid-path, at a sample
    where theta2 is 0 to rounding (the singular point), keeps every joint continuous and every
    pose, and is timed from q0 within every rate limit; no continuous path of q0's branch
    alone follows the line."""
    q0, T1 = np.array(NEAR_48[0]), np.array(NEAR_48[1])
    path = _line(q0, T1)
    assert not dense_search(ARM, q0, path, through=False)
    jp = follow_path(ARM, path, q0=q0)
    assert jp.found_by == "joint grid through singular points"
    _check(jp, q0)
    signs = jp.branches
    changes = np.flatnonzero(np.any(signs[1:] != signs[:-1], axis=1))
    mid = [k for k in changes if 0.1 < jp.s[k] < 0.9]
    assert len(mid) == 1 and np.array_equal(signs[mid[0]] * [-1, 1, 1], signs[mid[0] + 1])  # the shoulder's flips
    at = [k for k in jp.crossings if abs(jp.s[k] - 0.267) < 0.01]
    assert len(at) == 1 and abs(np.sin(ARM.to_chain(jp.q[at[0]])[1])) < 1e-9
    _timed_within_limits(jp, q0)


def _timed_within_limits(jp, q0):
    tr = time_parameterize(ARM, jp)
    assert np.array_equal(tr.q[0], q0) and np.all(ARM.within_limits(tr.q))
    for k, lim in enumerate((ARM.max_velocity, ARM.max_acceleration, ARM.max_jerk), start=1):
        assert np.all(np.abs(np.diff(tr.q, k, axis=0)) / tr.dt**k <= lim * (1 + 1e-9))


@pytest.mark.parametrize("seed", [844, 926])
def test_a_pass_through_the_wrist_point_next_to_the_start_is_straight_in_the_arm_angle(seed):
    """From |sin q2|, |sin q6| of 0.012, 0.007 (seed 844) and 0.0005, 0.001 (926) the line's only
    continuous joint path passes the wrist singular point within its first 2 cm, where the
    coupled pair's joints there depend on the direction of approach in (s, chi): the path
    crosses it on a straight line (the arm angle's slope the same into and out of the
    crossing sample), the wrist's branch flips there, and it is timed within the limits."""
    q0, path = _short_line(seed)
    assert not dense_search(ARM, q0, path, through=False)
    jp = follow_path(ARM, path, q0=q0)
    assert jp.found_by == "joint grid through singular points"
    _check(jp, q0)
    first = jp.crossings[0]
    assert jp.s[first] < 0.02 and abs(np.sin(ARM.to_chain(jp.q[first])[5])) < 1e-9
    slope_in, slope_out = (np.diff(jp.chi[first - 1:first + 2]) / np.diff(jp.s[first - 1:first + 2]))
    assert abs(slope_in - slope_out) <= 1e-6 * max(1.0, abs(slope_in))
    assert np.array_equal(jp.branches[first] * [1, 1, -1], jp.branches[first - 1])
    _timed_within_limits(jp, q0)


@pytest.mark.xfail(strict=True, reason="a known gap: the pass through the wrist point at s = 0.029 is a direct grid step "
                                       "across it, its arm angle bent there (slopes -1.1 and 103), and the timing refuses "
                                       "the kink (joint 5's jerk 1.4e8 times its limit)")
def test_a_pass_through_a_singular_point_that_the_grid_bends_is_timed():
    """The property's seed 338, followed through the wrist and shoulder points (its only
    continuous paths, as the dense search finds), is timed. (Strict: when it is, this fails.)"""
    q0, path = _short_line(338)
    _timed_within_limits(follow_path(ARM, path, q0=q0), q0)
