"""Jerk-limited timing: limits by finite differences (1%), deviation from the path, rest at the
ends, exports."""

from dataclasses import replace

import numpy as np
import pytest

from kinematics import arm_differences, iiwa14
from kinematics.rotations import rotation_angle_between
from planner import CartesianPath, TimingError, follow_path, plan, read_trajectory, time_parameterize
from planner.path import demo_waypoints, line_over_base

from .test_follow import MOVING_PSI_PATH

ARM = iiwa14()


def _dense_path_points(cart, n=20001):
    s = np.linspace(0, len(cart.waypoints) - 1, n)
    return cart.pose_at(s)


def _check(arm, p, speed_scale=1.0):
    tr = p.trajectory
    dt = tr.dt
    assert dt == pytest.approx(0.001)
    for k, lim in ((1, arm.max_velocity), (2, arm.max_acceleration), (3, arm.max_jerk)):
        fd = np.diff(tr.q, k, axis=0) / dt**k
        assert np.all(np.abs(fd) <= 1.01 * speed_scale * lim), k
    assert np.all(arm.within_limits(tr.q))
    # at rest at both ends
    assert np.allclose(tr.q[0], tr.q[1]) and np.allclose(tr.q[-1], tr.q[-2])
    assert np.all(tr.qd[[0, -1]] == 0) and np.all(tr.qdd[[0, -1]] == 0)
    # the TCP against the path at the same parameter ...
    fk = arm.fk(tr.q)
    at_s = p.cartesian.pose_at(tr.s)
    assert np.max(np.linalg.norm(fk[:, :3, 3] - at_s[:, :3, 3], axis=1)) < 1e-4
    assert np.max(rotation_angle_between(fk[:, :3, :3], at_s[:, :3, :3])) < np.deg2rad(0.05)
    # ... and against the nearest point of the (densely sampled) path
    dense = _dense_path_points(p.cartesian)
    idx = np.linspace(0, len(tr.q) - 1, 400).astype(int)
    d = np.linalg.norm(fk[idx, None, :3, 3] - dense[None, :, :3, 3], axis=2)
    near = np.argmin(d, axis=1)
    assert d[np.arange(len(idx)), near].max() < 1e-4
    assert np.max(rotation_angle_between(fk[idx, :3, :3], dense[near, :3, :3])) < np.deg2rad(0.05)
    # ends at the path ends
    np.testing.assert_allclose(fk[0], p.cartesian.poses[0], atol=1e-9)
    np.testing.assert_allclose(fk[-1], p.cartesian.poses[-1], atol=1e-9)
    return tr


def test_straight_line():
    T0 = demo_waypoints()[0]
    T1 = T0.copy()
    T1[:3, 3] += [0.0, 0.4, 0.1]
    _check(ARM, plan(ARM, np.stack([T0, T1])))


def test_through_the_z0_axis():
    p = plan(ARM, line_over_base())
    assert (p.path.reference == "x").any()
    _check(ARM, p)


def test_psi_varying_a_lot_and_speed_scaling():
    from kinematics import nearest_pose

    W = nearest_pose(MOVING_PSI_PATH)
    p = plan(ARM, W, translation_step=0.01, rotation_step=np.deg2rad(1))
    assert np.ptp(p.path.chi) > 0.2
    _check(ARM, p)
    slow = plan(ARM, W, translation_step=0.01, rotation_step=np.deg2rad(1), speed_scale=0.5)
    _check(ARM, slow, speed_scale=0.5)
    # halving every limit slows a jerk-limited motion by at least 2 ** (1/3)
    assert slow.trajectory.duration >= 0.99 * 2 ** (1 / 3) * p.trajectory.duration


def test_cartesian_speed_limit():
    p = plan(ARM, demo_waypoints()[:3], cartesian_speed=0.05)
    fk = ARM.fk(p.trajectory.q)
    v = np.linalg.norm(np.diff(fk[:, :3, 3], axis=0), axis=1) / p.trajectory.dt
    assert v.max() <= 0.05 * 1.01
    _check(ARM, p)


def test_at_interpolates_between_samples():
    p = plan(ARM, demo_waypoints()[:2])
    tr = p.trajectory
    q, qd, qdd = tr.at(tr.t[10:20] + 0.0005)
    assert q.shape == (10, 7)
    np.testing.assert_allclose(tr.at(tr.t[10])[0], tr.q[10], atol=1e-15)
    assert np.max(np.abs(q - 0.5 * (tr.q[10:20] + tr.q[11:21]))) < 1e-6


@pytest.mark.parametrize("ext", [".csv", ".npz", ".json"])
def test_export_round_trip(tmp_path, ext):
    """Every format reads back what it stores: the rates, s, psi, reference, branch and the arm."""
    tr = plan(ARM, demo_waypoints()[:2]).trajectory
    f = tmp_path / f"traj{ext}"
    tr.save(f)
    back = read_trajectory(f)
    for name in ("q", "qd", "qdd", "jerk", "s", "psi", "reference", "branch"):
        np.testing.assert_array_equal(getattr(back, name), getattr(tr, name))
    np.testing.assert_allclose(back.t, tr.t, rtol=0, atol=1e-9 if ext == ".json" else 0)  # JSON: ns
    assert back.arm.name == "iiwa14" and not arm_differences(back.arm, ARM, 0.0)


def test_bad_timing_options():
    jp = follow_path(ARM, CartesianPath.from_poses(demo_waypoints()[:2]))
    with pytest.raises(ValueError, match="speed_scale"):
        time_parameterize(ARM, jp, speed_scale=0)
    with pytest.raises(ValueError, match="dt"):
        time_parameterize(ARM, jp, dt=-1)
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="subdivisions"):
            time_parameterize(ARM, jp, subdivisions=bad)
    assert issubclass(TimingError, ValueError)


def test_ruckig_fallback_for_a_segment_that_does_not_verify(monkeypatch):
    """If the filtered time law of a segment cannot be brought within the limits, that segment
    is timed by Ruckig under constant limits valid along it; the result keeps every promise.

    Reaches two private names on purpose: it documents the internal contract between the
    filtered time law and the per-segment fallback, which no public input triggers reliably
    (a healthy path always verifies without the fallback)."""
    import planner.timing.parameterize as parameterize

    real = parameterize._filtered_time_law

    def too_fast(joints, law, max_repairs, speed_ratios=None):
        _, _, lengths = real(joints, law, max_repairs, speed_ratios)
        w = 1  # segment 1 runs twice as fast: its jerk is 8x over the limit
        fast = law.pieces[w][::2].copy()
        fast[-1] = law.pieces[w][-1]
        law.pieces[w] = fast
        return None, False, lengths

    called = []
    ruckig = parameterize.ruckig_segment

    def spy(*args):
        called.append(args[6])
        return ruckig(*args)

    monkeypatch.setattr(parameterize, "_filtered_time_law", too_fast)
    monkeypatch.setattr(parameterize, "ruckig_segment", spy)
    p = plan(ARM, demo_waypoints()[:3])
    assert called == [1]
    _check(ARM, p)


#: q2 = 0 lines 14 and 17 of ``benchmarks/planner.py``'s q2 = 0 suite (start, end pose):
#: followed, but until 2026-12-24 not timed (see the test below).
SINGULAR_LINES = {
    14: ([1.2945101900819584, 0.0, -2.238885993651641, 0.05194843260559612, -1.796475139727292, -1.6208827812991127,
          1.6951418810780905],
         [[0.5187212817006419, -0.4835571446594422, 0.7050536999120353, 0.19425626469945387],
          [-0.8168807311043793, -0.5236557412877398, 0.2418481667632862, 0.1835387198605566],
          [0.2522580089139253, -0.7013965728923937, -0.6666398911508276, 1.056250631779515], [0.0, 0.0, 0.0, 1.0]]),
    17: ([-1.8389982269531662, 0.0, -0.48596088547554683, 0.9608771596431127, 0.8348155817873444, 0.9826792581298072,
          -0.5022338230702659],
         [[-0.49829869590884357, -0.06840859949119898, 0.8643024199730087, 0.4595775303400149],
          [-0.16026486496139855, -0.9724354044174078, -0.1693651596239843, 0.19429992603269677],
          [0.8520643066778766, -0.22291174879580866, 0.47359979891712783, 0.8867648596097877], [0, 0, 0, 1.0]]),
}


def _singular_line(k):
    q0, T1 = (np.array(v, dtype=float) for v in SINGULAR_LINES[k])
    path = CartesianPath.from_poses(np.stack([ARM.fk(q0), T1]), translation_step=0.005, rotation_step=np.deg2rad(0.5))
    return q0, follow_path(ARM, path, q0=q0)


@pytest.mark.parametrize("k", sorted(SINGULAR_LINES))
def test_lines_leaving_an_exactly_singular_shoulder_are_timed_from_q0(k):
    """Leaving q2 = 0, the split of the coupled pair (q1, q3) that IK continues with differs
    from q0's (by 1.7e-5 rad on line 17) and IK's split is noisy while |sin q2| is tiny: the
    timing refused both lines ("joint 1 jerk reaches 2e7 times its limit", and Ruckig's
    solver on line 14) until the split was blended into IK's over the start of the first
    interval. The trajectory starts at q0 exactly, within every rate limit, and the TCP stays
    on the path over that stretch."""
    q0, jp = _singular_line(k)
    tr = time_parameterize(ARM, jp)
    np.testing.assert_array_equal(tr.q[0], q0)
    for k, lim in ((1, ARM.max_velocity), (2, ARM.max_acceleration), (3, ARM.max_jerk)):
        assert np.all(np.abs(np.diff(tr.q, k, axis=0) / tr.dt**k) <= 1.01 * lim), k  # (1%, as _check)
    s = np.linspace(jp.s[0], jp.s[1], 401)
    T, P = ARM.fk(jp.configuration_at(ARM, s)), jp.cartesian.pose_at(s)
    assert np.abs(T[:, :3, 3] - P[:, :3, 3]).max() < 1e-9 and np.abs(T[:, :3, :3] - P[:, :3, :3]).max() < 1e-9


def test_a_first_refusal_for_a_jump_takes_the_greedy_seed_before_the_detours():
    """From q0, holding q0's arm angle is refused for a jump on q2 = 0 line 17; the greedy
    follower's arm angles, seeded into the QP next, give a joint path timed in 0.86 s. When the
    mid-range preference and the refinements came first (before 2026-12-25), the path they
    found took 8.5 s."""
    q0, jp = _singular_line(17)
    assert jp.found_by == "greedy seed"
    assert time_parameterize(ARM, jp).duration < 1.5


def untimeable_joint_path():
    """A JointPath that jumps between its samples: a planned line's with the wrist sign of its
    branch flipped, so that IK between the samples (``configuration_at``) is on another branch
    than the planned joints at the samples."""
    q0 = np.array([-1.8389982269531662, 0.3, -0.48596088547554683, 0.9608771596431127, 0.8348155817873444,
                   0.9826792581298072, -0.5022338230702659])
    T1 = ARM.fk(q0)
    T1[:3, 3] += [0.0, 0.1, -0.05]
    path = CartesianPath.from_poses(np.stack([ARM.fk(q0), T1]), translation_step=0.005, rotation_step=np.deg2rad(0.5))
    jp = follow_path(ARM, path, q0=q0)
    return replace(jp, branch=jp.branch * np.array([1, 1, -1]))


def test_a_joint_path_that_jumps_between_its_samples_is_refused_with_the_joint_named():
    with pytest.raises(TimingError, match=r"rate limits: joint \d (velocity|acceleration|jerk)"):
        time_parameterize(ARM, untimeable_joint_path())


def test_a_round_redoes_only_what_changed():
    """The predicted rates of a series of some segments equal those of the whole series there
    (segments are timed from rest to rest and do not interact), and the IK of the samples is
    redone only for segments whose samples changed.

    Reaches the private IK cache on purpose: it documents the contract that lets a repair
    round redo only the segments it changed (the timing's speed depends on it)."""
    from planner.timing import RateLimits
    from planner.timing.grid import PathGrid
    from planner.timing.parameterize import _SampleJoints
    from planner.timing.rates import join, predicted_ratios

    jp = follow_path(ARM, CartesianPath.from_poses(demo_waypoints()[:4]))
    grid = PathGrid(ARM, jp)
    tr = time_parameterize(ARM, jp)
    lim = RateLimits.of(ARM)
    ends = np.flatnonzero((np.diff(tr.s) == 0) & (np.abs(tr.s[1:] - np.round(tr.s[1:])) < 1e-12))
    pieces = np.split(tr.s, ends + 1)
    assert len(pieces) == 3
    full = predicted_ratios(grid, *join(pieces), 0.001, lim)
    part = predicted_ratios(grid, *join([pieces[0], pieces[2]], [0, 2]), 0.001, lim)
    n0, n2 = len(pieces[0]), len(pieces[2])
    for d, (f, p) in enumerate(zip(full, part), start=1):
        assert np.allclose(p[: n0 - d], f[: n0 - d], rtol=0, atol=1e-12)
        assert np.allclose(p[-(n2 - d) :], f[-(n2 - d) :], rtol=0, atol=1e-12)
        assert np.max(p) <= 1.0  # no phantom step across the skipped segment
    calls = []

    class Counting:
        def configuration_at(self, arm, s):
            calls.append(len(s))
            return jp.configuration_at(arm, s)

    joints = _SampleJoints(ARM, Counting())
    q = joints(pieces)
    assert np.array_equal(q, jp.configuration_at(ARM, tr.s)) and calls == [len(tr.s)]
    changed = [pieces[0], pieces[1][::2].copy(), pieces[2]]
    changed[1][-1] = pieces[1][-1]
    joints(changed)
    assert calls[-1] == len(changed[1])


@pytest.mark.parametrize("waypoints", [line_over_base(), demo_waypoints()[:3]], ids=["line", "demo first 3"])
def test_the_jerk_limit_costs_at_most_a_quarter_over_the_time_optimal_profile(waypoints):
    """The jerk-limited duration against the time-optimal one under the velocity and
    acceleration limits only (the same phase-plane pass, no jerk, on a fine grid; it equals
    TOPP-RA's to 0.5%, see benchmarks/timing.py): the plateaus and the per-piece filter widths
    keep the price of the jerk limit below 25% on these paths (one filter width per segment
    cost 26-33%)."""
    from planner.timing.grid import PathGrid
    from planner.timing.speed_profile import PhasePlane, acceleration_cap, forward_backward

    jp = follow_path(ARM, CartesianPath.from_poses(waypoints))
    tr = time_parameterize(ARM, jp)
    grid = PathGrid(ARM, jp, subdivisions=4)
    with np.errstate(divide="ignore"):
        cap = np.min((ARM.max_velocity / np.abs(grid.q1)) ** 2, axis=1)
    cap = np.minimum(np.minimum(cap, acceleration_cap(grid.q1, grid.q2, ARM.max_acceleration)), 1e12)
    cap[grid.start] = cap[grid.start + grid.count - 1] = 0.0
    x = forward_backward(grid.h, cap, PhasePlane(grid.q1, grid.q2, ARM.max_acceleration))
    v = np.sqrt(x)
    with np.errstate(divide="ignore", invalid="ignore"):
        steps = np.where(grid.h > 0, 2 * grid.h / (v[:-1] + v[1:]), 0.0)
    optimal = float(np.sum(steps))
    assert optimal < tr.duration <= 1.25 * optimal


def test_an_acceleration_limit_beyond_what_velocity_and_jerk_reach_changes_nothing():
    """A joint whose velocity and jerk are limited never accelerates beyond sqrt(2 v j)
    (RateLimits.of), so a larger acceleration limit times the same trajectory. It used to be
    taken as it stood: 1e6 rad/s^2 on the iiwa14 took 14 s to time, 1e8 asked for 100 GB."""
    T0 = demo_waypoints()[0]
    T1 = T0.copy()
    T1[:3, 3] += [0.0, 0.2, 0.1]
    reach = np.sqrt(2.0 * ARM.max_velocity * ARM.max_jerk)
    at_reach = plan(replace(ARM, max_acceleration=reach), np.stack([T0, T1])).trajectory
    fast = replace(ARM, max_acceleration=1e6)
    beyond = plan(fast, np.stack([T0, T1]))
    _check(fast, beyond)
    assert np.array_equal(beyond.trajectory.t, at_reach.t) and np.array_equal(beyond.trajectory.q, at_reach.q)
    assert np.all(np.abs(np.diff(at_reach.q, 2, axis=0)) / at_reach.dt**2 <= 1.01 * reach)
