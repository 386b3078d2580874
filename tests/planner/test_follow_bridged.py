"""Bridges in the joint grid, the last stage of following from q0 (issue 14: "subdivide the Cartesian path there ... down to a
documented minimum step ... so a path is refused only when the joints really jump"): from a
start within 1e-4 rad of the shoulder and the wrist singularities, the arm angle has to leave
q0's within a cone, and a pair swings by radians while the TCP moves a millimetre; the grid's
step from q0 is bisected in (s, chi) until every joint step is below the threshold, and the
midpoints become samples. Near-singular line 20 of benchmarks/planner.py's from-q0 suites
was refused before (q3 "jumps 4.421 rad"); the segment bisection itself is checked against
exact IK."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics.angles import wrap_angle
from kinematics.numerical import greedy_follow
from planner import follow_path, time_parameterize
from planner.follow.bridge import BRIDGE_DEPTH, bridges
from planner.follow.samples import MIN_STEP_RATIO

from .test_follow_from_q0 import ARM, _check, _line

NEAR_20 = ([1.3475168800655113, -0.0002773262542008084, -0.8870552753036802, 0.7883049367695725, 2.0002987913647394,
            0.00010360594209479525, -1.840494908274433],
           [[-0.15245009002258847, -0.5410164877134368, -0.8270792767772153, -0.4090127521642286],
            [0.7250783883637579, 0.5074406929986941, -0.46558057714730805, -0.1722122284407766],
            [0.6715804499685204, -0.6706751099535612, 0.31491998366070395, 0.8868500016572136], [0, 0, 0, 1]])


def test_a_near_singular_start_whose_pair_swings_at_once_is_followed_with_a_bridge():
    """The joint path starts at q0, inserts samples in the first interval finer than the
    refinement's minimum step (the bridge), moves a joint by more than a radian there with no
    step above 0.2 rad, holds every pose, and is timed from q0 within every rate limit. The
    greedy numerical follower cannot follow the line."""
    q0, T1 = np.array(NEAR_20[0]), np.array(NEAR_20[1])
    path = _line(q0, T1)
    assert not greedy_follow(ARM, path.poses, q0, max_joint_step=0.2, margin=0.01).ok
    jp = follow_path(ARM, path, q0=q0)
    assert jp.found_by == "joint grid, bridged"
    _check(jp, q0)
    assert np.all(np.isin(path.s, jp.s))  # the path's samples kept
    first = jp.s < path.s[1]
    assert first.sum() > 2 and jp.cartesian.step_ratio[first[:-1]].min() < MIN_STEP_RATIO
    assert np.abs(np.diff(jp.q[: first.sum() + 1], axis=0)).sum(axis=0).max() > 1.0  # a pair swings
    tr = time_parameterize(ARM, jp)
    assert np.array_equal(tr.q[0], q0) and np.all(ARM.within_limits(tr.q))
    for k, lim in enumerate((ARM.max_velocity, ARM.max_acceleration, ARM.max_jerk), start=1):
        assert np.all(np.abs(np.diff(tr.q, k, axis=0)) / tr.dt**k <= lim * (1 + 1e-9))


def _segments(seed, n=24):
    """Segments of one iiwa14 line from a near-singular q0 (all in the z reference): from the
    start's arm angle to arm angles around it at the first sample, and between random arm
    angles at two random consecutive samples."""
    rng = np.random.default_rng(seed)
    q0 = rng.uniform(0.8 * ARM.lower, 0.8 * ARM.upper)
    q0[[1, 5]] = rng.choice([-1.0, 1.0], 2) * 10 ** rng.uniform(-4, -2, 2)
    T1 = ARM.fk(q0)
    T1[:3, 3] += rng.normal(size=3) * 0.1
    path = _line(q0, T1)
    row = int(np.argmin(np.abs(ARM.ik(ARM.fk(q0), ARM.arm_angle(q0, "z"), "z").q - q0).max(axis=1)))
    k = int(rng.integers(0, path.n_samples - 1))
    psi0 = float(ARM.arm_angle(q0, "z"))
    sa = np.where(np.arange(n) < n // 2, 0.0, path.s[k])
    sb = np.where(np.arange(n) < n // 2, path.s[1], path.s[k + 1])
    ca = np.where(np.arange(n) < n // 2, psi0, psi0 + rng.uniform(-np.pi, np.pi, n))
    cb = ca + rng.uniform(-0.05, 0.05, n)
    qa = ARM.ik_branch(path.pose_at(sa), ca, row, "z")
    qa[: n // 2] = q0
    qb = ARM.ik_branch(path.pose_at(sb), cb, row, "z")
    return path, row, (sa, ca, qa), (sb, cb, qb)


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_a_bridge_is_continuous_exact_ik_and_a_refused_segment_really_jumps(seed):
    """Every bridge's samples lie strictly between its ends in s, on the straight segment in
    (s, chi), are the branch's exact IK there inside the limits, and no joint steps above the
    threshold along it; a segment refused is one whose joints, sampled 2**BRIDGE_DEPTH times
    evenly along it (the points a bisection to that depth can make), leave the limits or step above the threshold."""
    path, row, a, b = _segments(seed)
    ok = np.all(np.isfinite(a[2]), axis=1) & np.all(np.isfinite(b[2]), axis=1)
    a, b = tuple(x[ok] for x in a), tuple(x[ok] for x in b)
    got = bridges(ARM, path, row, "z", 0.0, a, b, 0.2, 0.01)
    for i, bridge in enumerate(got):
        ends = np.array([a[0][i], b[0][i]])
        if bridge is not None:
            assert np.all(np.diff(np.r_[ends[0], bridge.s, ends[1]]) > 0)
            u = (bridge.s - ends[0]) / (ends[1] - ends[0])
            assert np.allclose(bridge.chi, a[1][i] + u * (b[1][i] - a[1][i]), atol=1e-12)
            q = ARM.ik_branch(path.pose_at(bridge.s), wrap_angle(bridge.chi), row, "z")
            assert np.array_equal(q, bridge.q) and np.all(ARM.within_limits(q, 0.01))
            assert np.abs(np.diff(np.vstack([a[2][i], q, b[2][i]]), axis=0)).max() <= 0.2
            continue
        u = np.linspace(0.0, 1.0, 2**BRIDGE_DEPTH + 1)[1:-1]
        q = ARM.ik_branch(path.pose_at(ends[0] + u * (ends[1] - ends[0])), a[1][i] + u * (b[1][i] - a[1][i]), row, "z")
        inside = np.all(np.isfinite(q), axis=1) & ARM.within_limits(np.nan_to_num(q), 0.01)
        steps = np.abs(np.diff(np.vstack([a[2][i], q, b[2][i]]), axis=0)).max()
        assert not inside.all() or not np.isfinite(steps) or steps > 0.2

