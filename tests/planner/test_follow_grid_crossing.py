"""The joint grid across singular points, the last stage of following from q0 (issue 14: follow
a path from q0 "wherever a continuous joint path exists"): near-singular line 48 of
benchmarks/planner.py's from-q0 suites, refused before (q3 "jumps 4.481 rad"), has a continuous
joint path only through the shoulder singular point at s = 0.267, onto the other shoulder
branch; the dense search of tests/dense_search.py found it (and no path of q0's branch)."""

import numpy as np

from planner import follow_path, time_parameterize

from ..dense_search import dense_search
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
    tr = time_parameterize(ARM, jp)
    assert np.array_equal(tr.q[0], q0) and np.all(ARM.within_limits(tr.q))
    for k, lim in enumerate((ARM.max_velocity, ARM.max_acceleration, ARM.max_jerk), start=1):
        assert np.all(np.abs(np.diff(tr.q, k, axis=0)) / tr.dt**k <= lim * (1 + 1e-9))
