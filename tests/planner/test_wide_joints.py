"""Arms whose joint ranges lie beyond +-pi or span more than a turn (a last joint of +-2 pi,
+-200 degrees, a range of [0.5, 3.5] rad): the path is followed in each joint's window
(:mod:`kinematics.joint_windows`; from q0 centred at it), so the joint values are the robot's
own, continuous through +-pi, inside the limits, timed from q0 itself.

Before the windows, the first case below (q7 = 3.3 rad inside +-3.5 rad) raised a TimingError
("jerk reaches 6.7e7 times its limit"): the planner reported q7 wrapped to (-pi, pi], a jump of
2 pi after the start's own 3.3."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from kinematics import iiwa14
from kinematics.joint_windows import JOINT_VALUE_BOUND
from planner import CartesianPath, InfeasiblePathError, follow_path, plan, time_parameterize

from ..helpers import examples

BASE = iiwa14()
Q = np.array([0.1, 0.5, 0.2, -1.2, 0.3, 0.8, 0.1])


def _with_joint(j, lo, hi, arm=BASE):
    lower, upper = arm.lower.copy(), arm.upper.copy()
    lower[j], upper[j] = lo, hi
    return arm.with_(lower=lower, upper=upper)


def _turn_tool(arm, q0, angle, shift=(0.0, 0.0, 0.0)):
    """Waypoints from FK(q0): the tool turned by ``angle`` about its own z, moved by ``shift``."""
    T0 = arm.fk(q0)
    T1 = T0.copy()
    T1[:3, :3] = T0[:3, :3] @ Rotation.from_rotvec([0.0, 0.0, angle]).as_matrix()
    T1[:3, 3] += shift
    return np.stack([T0, T1])


def _check(arm, result, q0=None):
    """A plan's joint path and trajectory: the robot's own values, inside the limits,
    continuous (no step beyond what the velocity limit allows in a time step), from q0."""
    jp, tr = result.path, result.trajectory
    assert np.all(arm.within_limits(jp.q)) and np.all(arm.within_limits(tr.q))
    assert np.abs(np.diff(jp.q, axis=0)).max() <= 0.2  # no wrapping: plain differences
    assert np.all(np.abs(np.diff(tr.q, axis=0)) <= arm.max_velocity * tr.dt * 1.01)
    np.testing.assert_allclose(arm.fk(jp.q), jp.poses, atol=1e-9)
    if q0 is not None:
        assert np.array_equal(jp.q[0], q0)
        np.testing.assert_allclose(tr.q[0], q0, atol=1e-9)


@pytest.mark.parametrize("angle", [-0.6, 0.15, 0.6])
def test_a_start_beyond_pi_inside_limits_wider_than_a_turn(angle):
    arm = _with_joint(6, -3.5, 3.5)
    q0 = np.r_[0.0, 0.5, 0.0, -1.2, 0.0, 1.0, 3.3]
    result = plan(arm, _turn_tool(arm, q0, angle), q0=q0)
    _check(arm, result, q0)
    assert np.all(result.path.q[:, 6] > np.pi - 0.5)  # (q7 stays on its side of pi: 3.3 - 0.6 and up)
    assert result.path.joint_center is not None and result.path.joint_center[6] == pytest.approx(3.5 - np.pi)


def test_a_last_joint_of_two_turns_turns_through_pi():
    arm = _with_joint(6, -2 * np.pi, 2 * np.pi)
    q0 = np.r_[0.0, 0.5, 0.0, -1.2, 0.0, 1.0, 2.9]
    result = plan(arm, _turn_tool(arm, q0, 0.8), q0=q0)
    _check(arm, result, q0)
    assert result.path.q[:, 6].max() > np.pi + 0.2  # through pi, as the robot's own value
    assert result.path.joint_center[6] == 2.9  # its window about q0


def test_a_range_beyond_pi_within_a_turn_is_used_whole():
    """[0.5, 3.5] rad: before the windows only its part up to pi was used."""
    arm = _with_joint(6, 0.5, 3.5)
    q0 = np.r_[0.0, 0.5, 0.0, -1.2, 0.0, 1.0, 2.9]
    for start in (q0, None):
        result = plan(arm, _turn_tool(arm, q0, 0.5), q0=start)
        _check(arm, result, start)
        if start is not None:
            assert result.path.q[:, 6].max() > np.pi
        assert result.path.joint_center is None  # (the arm's own window holds the range)


@pytest.mark.parametrize("degrees", [250, 300])
def test_a_continuous_last_joint_turns_the_tool_beyond_half_a_turn(degrees):
    """Beyond half a turn from q0 the window about q0 blocks q7; the window a quarter turn
    along follows (planner.follow.windows). The greedy seed had followed it through the
    window's edge, a 2 pi jump of q7 that verification's wrapped steps did not see (now plain
    differences: the timing refused it, jerk 1.3e8 x its limit)."""
    arm = _with_joint(6, -4 * np.pi, 4 * np.pi)
    q0 = np.r_[0.0, 0.5, 0.0, -1.2, 0.0, 1.0, 0.0]
    T0 = arm.fk(q0)
    waypoints = []
    for a in np.linspace(0.0, np.deg2rad(degrees), 4):  # (each step under half a turn: the slerp's way)
        T = T0.copy()
        T[:3, :3] = T0[:3, :3] @ Rotation.from_rotvec([0.0, 0.0, a]).as_matrix()
        waypoints.append(T)
    result = plan(arm, np.stack(waypoints), q0=q0)
    _check(arm, result, q0)
    assert result.path.q[:, 6].max() > 4.0  # beyond the window about q0
    assert result.path.joint_center[6] == pytest.approx(np.pi / 2)


def test_beyond_three_quarters_of_a_turn_from_q0_the_refusal_names_the_joint():
    """The windows about q0 and a quarter turn along each way hold q7 within three quarters of
    a turn of q0: a tool turned by 330 degrees (the other joints cannot take it up) is refused
    as blocked by q7, the refusal of the window about q0."""
    arm = _with_joint(6, -4 * np.pi, 4 * np.pi)
    q0 = np.r_[0.0, 0.5, 0.0, -1.2, 0.0, 1.0, 0.0]
    T0 = arm.fk(q0)
    waypoints = []
    for a in np.linspace(0.0, np.deg2rad(330), 5):
        T = T0.copy()
        T[:3, :3] = T0[:3, :3] @ Rotation.from_rotvec([0.0, 0.0, a]).as_matrix()
        waypoints.append(T)
    with pytest.raises(InfeasiblePathError, match="blocked there by q7") as info:
        plan(arm, np.stack(waypoints), q0=q0)
    assert info.value.reason == "joint limits"


def test_a_free_start_on_a_wide_range_plans_in_the_arm_s_own_window():
    arm = _with_joint(0, -4.0, 5.0)
    q0 = np.r_[0.3, 0.5, 0.0, -1.2, 0.0, 1.0, 0.2]
    result = plan(arm, _turn_tool(arm, q0, 0.3, (0.0, 0.05, 0.0)))
    _check(arm, result)
    lo, hi = arm.joint_window
    assert np.all((result.path.q >= lo) & (result.path.q <= hi))


def test_time_parameterize_takes_the_window_of_the_joint_path():
    """A joint path planned from q0 in a window of its own is timed in that window whichever
    copy of the arm is passed (the arm's own window would put q7 a turn away)."""
    arm = _with_joint(6, -3.5, 3.5)
    q0 = np.r_[0.0, 0.5, 0.0, -1.2, 0.0, 1.0, 3.3]
    jp = follow_path(arm, CartesianPath.from_poses(_turn_tool(arm, q0, -0.3)), q0=q0)
    tr = time_parameterize(arm, jp)
    assert np.abs(tr.q[:, 6] - 3.3).max() < 0.4
    np.testing.assert_allclose(jp.configuration_at(arm, jp.s), jp.q, atol=1e-12)


@settings(max_examples=examples(12), deadline=None)
@given(j=st.integers(0, 6), width=st.floats(1.0, 3.8 * np.pi), place=st.floats(0.0, 1.0), seed=st.integers(0, 2**16),
       angle=st.floats(-0.8, 0.8), free=st.booleans())
def test_any_range_within_two_turns_plans_the_robot_s_own_values_or_refuses(j, width, place, seed, angle, free):
    """A joint's range replaced by one of any width placed anywhere within two turns of 0, q0
    inside it; a short line from FK(q0) plans (checked as above) or is refused as infeasible."""
    lo = -JOINT_VALUE_BOUND + place * (2 * JOINT_VALUE_BOUND - width)
    arm = _with_joint(j, lo, lo + width)
    rng = np.random.default_rng(seed)
    q0 = Q.copy()
    q0[j] = rng.uniform(lo + 0.05, lo + width - 0.05)
    try:
        result = plan(arm, _turn_tool(arm, q0, angle, (0.0, 0.03, 0.0)), q0=None if free else q0)
    except InfeasiblePathError:
        return
    _check(arm, result, None if free else q0)


def test_the_joint_plot_says_limits_far_off_the_motion_instead_of_squashing_it(tmp_path, monkeypatch):
    """(limit lines at +-720 degrees flattened q7's motion of 11 degrees to a line)"""
    import matplotlib.axes

    from planner.viz import plot_joints

    arm = _with_joint(6, -4 * np.pi, 4 * np.pi)
    q0 = np.r_[0.0, 0.5, 0.0, -1.2, 0.0, 1.0, 0.3]
    result = plan(arm, _turn_tool(arm, q0, 0.0, (0.0, 0.1, 0.0)), q0=q0)
    seen, original = [], matplotlib.axes.Axes.text
    monkeypatch.setattr(matplotlib.axes.Axes, "text", lambda self, *a, **k: seen.append(a[2]) or original(self, *a, **k))
    out = plot_joints(result, tmp_path / "j.png")
    assert (tmp_path / "j.png").stat().st_size > 1000 and str(out).endswith("j.png")
    assert seen == ["limit -720 and 720 deg off the plot"]
