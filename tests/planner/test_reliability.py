"""Bad or extreme input: typed errors naming the argument, bounded work, no silent refusal of
accepted input (issue: reliability)."""

import numpy as np
import pytest

from kinematics import InvalidArgumentError, ShapeError, iiwa14
from planner import CartesianPath, PathError, follow_path, plan, time_parameterize
from planner.path import demo_waypoints

ARM = iiwa14()
W = demo_waypoints()


@pytest.mark.parametrize("waypoints", [W.astype(np.float32), np.round(W, 6), np.round(W, 7)],
                         ids=["float32", "6 decimals", "7 decimals"])
def test_accepted_rotations_are_projected_and_plan(waypoints):
    """Rotations within the 1e-6 tolerance used to pass validation and then always fail the
    planner's final FK check (against the unprojected pose): now they are projected once, at
    the input, and the path verifies against what was projected."""
    p = plan(ARM, waypoints)
    R = p.cartesian.waypoints[:, :3, :3]
    assert np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(3)).max() < 1e-14
    assert np.abs(p.cartesian.waypoints - np.asarray(waypoints, float)).max() < 2e-6
    fk = ARM.fk(p.path.q)
    assert np.abs(fk - p.path.poses).max() < 1e-9


@pytest.mark.parametrize("kw, match", [
    ({"translation_step": 1e-9}, r"2\.51e\+09 samples"), ({"rotation_step": 1e-6}, "samples"),
    ({"translation_step": 0.0}, "translation_step"), ({"rotation_step": np.nan}, "rotation_step"),
    ({"translation_step": "0.01"}, "translation_step"),
])
def test_the_work_asked_for_is_bounded_before_anything_is_allocated(kw, match):
    with pytest.raises(PathError, match=match):
        CartesianPath.from_poses(W, **kw)


@pytest.mark.parametrize("value", [1e308, 1e38, 5e3, np.inf])
def test_waypoints_far_from_the_origin_are_refused(value):
    V = W.copy()
    V[2, 1, 3] = value
    with pytest.raises(PathError, match=r"waypoints|NaN or infinity"):
        CartesianPath.from_poses(V)


@pytest.mark.parametrize("bad", [W.astype(complex), "abc", [[1, 2], [3]], W.astype(bool)])
def test_non_real_waypoints_are_shape_errors(bad):
    with pytest.raises(PathError, match="waypoints"):
        CartesianPath.from_poses(bad)


def test_a_complex_pose_to_ik_is_a_typed_error():
    with pytest.raises(ShapeError, match="real numbers"):
        ARM.ik(ARM.fk(np.zeros(7)).astype(complex), 0.0)
    with pytest.raises(ShapeError, match="real numbers"):
        ARM.feasible_arm_angles(ARM.fk(np.zeros(7)).astype(complex))


@pytest.mark.parametrize("dt", [1.0, 10.0, 0.051, 1e-6, 0.0])
def test_dt_outside_its_range_is_refused(dt):
    """A dt of 1 s or 10 s used to return a 2-sample trajectory whose ``at()`` left the path by 6.7 mm."""
    jp = follow_path(ARM, CartesianPath.from_poses(W[:2]))
    with pytest.raises(InvalidArgumentError, match=r"dt must be .* in \[1e-05, 0\.05\]"):
        time_parameterize(ARM, jp, dt=dt)


def test_the_largest_accepted_dt_keeps_the_trajectory_on_the_path():
    p = plan(ARM, W[:2], dt=0.05)
    t = np.linspace(0, p.trajectory.duration, 400)
    q, _, _ = p.trajectory.at(t)
    s = np.interp(t, p.trajectory.t, p.trajectory.s)
    dev = np.linalg.norm(ARM.fk(q)[:, :3, 3] - p.cartesian.pose_at(s)[:, :3, 3], axis=1)
    assert dev.max() < 1e-3  # metres, between samples 50 ms apart (at 1 kHz it is 1e-12)


def test_max_repairs_must_be_a_non_negative_integer():
    jp = follow_path(ARM, CartesianPath.from_poses(W[:2]))
    with pytest.raises(InvalidArgumentError, match="max_repairs"):
        time_parameterize(ARM, jp, max_repairs=-1)



def test_the_duration_converges_as_the_sampling_gets_finer():
    """The same 0.1 m line used to take 0.59 s at 5 mm steps, 2.1 s at 0.1 mm and 5.1 s at 3 um:
    the QP's sums grew or shrank with the number of samples (now integrals over the path, with
    max_psi_step per default sample) and the timing's grid followed the user's samples (now at
    most 512 knot intervals a segment)."""
    q = np.array([0.2, 0.6, 0.1, -1.2, 0.3, 0.9, 0.1])
    T0 = ARM.fk(q)
    T1 = T0.copy()
    T1[:3, 3] += [0.0, 0.1, 0.0]
    durations = []
    for step in (5e-3, 1e-3, 1e-4, 1e-5):
        jp = follow_path(ARM, CartesianPath.from_poses(np.stack([T0, T1]), translation_step=step))
        durations.append(time_parameterize(ARM, jp).duration)
    assert max(durations) <= 1.15 * min(durations), durations



def test_preferred_psi_in_degrees_is_refused_with_a_hint():
    with pytest.raises(InvalidArgumentError, match=r"\[-pi, pi\] radians, got 90 \(degrees given\? 90 deg = 1.5708 rad\)"):
        plan(ARM, W[:2], preferred_psi=90)


def test_near_unit_quaternions_are_normalised_and_far_ones_refused():
    from scipy.spatial.transform import Rotation

    quats = np.round(Rotation.from_matrix(W[:, :3, :3]).as_quat(scalar_first=True), 4)  # 4 decimals
    p = CartesianPath.from_positions_quaternions(W[:, :3, 3], quats)
    assert np.abs(p.waypoints[:, :3, :3] - W[:, :3, :3]).max() < 1e-3
    with pytest.raises(PathError, match=r"quaternions\[0\] must have unit norm .* got norm 1.01"):
        CartesianPath.from_positions_quaternions(W[:, :3, 3], quats * 1.01)


def test_a_path_from_an_exactly_singular_start_times_from_the_planned_first_sample():
    """The deep profile's case: q2 = q4 = 0 at the start. The planner matched the coupled
    q1/q3 to its next sample, the timing's first 1 ms samples met them from inside the path:
    'leaves the limits of joint 1 at t = 0'. Now both start from the same joints."""
    from kinematics import rotation_about

    q = np.array([0, 0, 0, 0, 0, -0.5, 0.5]) * ARM.upper
    T0 = ARM.fk(q)
    T1 = T0.copy()
    T1[:3, 3] += [0.0, 0.0625, 0.0]
    T1[:3, :3] = rotation_about(np.array([0.0, 1.0, 0.0]), 0.5) @ T0[:3, :3]
    p = plan(ARM, np.stack([T0, T1]), translation_step=0.01, rotation_step=np.deg2rad(1))
    assert np.abs(p.path.q[0] - p.trajectory.q[0]).max() < 1e-3
    assert np.all(ARM.within_limits(p.trajectory.q))


def test_within_limits_wants_joint_vectors():
    with pytest.raises(ShapeError, match=r"q must have shape \(\.\.\., 7\)"):
        ARM.within_limits(np.zeros(6))
    assert ARM.within_limits(np.zeros((3, 7))).shape == (3,)
