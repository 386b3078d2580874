"""The path-following planner on the iiwa14."""

import numpy as np
import pytest

from kinematics import BRANCHES, iiwa14, rotation_about, wrap_angle
from planner import CartesianPath, InfeasiblePathError, PathError, follow_path, time_parameterize
from planner.path import arc_around_base, demo_waypoints, line_over_base

ARM = iiwa14()


def _check_success(arm, path, jp, max_step=0.2):
    assert jp.q.shape == (path.n_samples, 7)
    # one branch at every sample
    assert np.all(arm.branch(jp.q) == jp.branch)
    assert np.all(arm.within_limits(jp.q))
    steps = np.abs(wrap_angle(np.diff(jp.q, axis=0)))
    assert steps.max() <= max_step
    fk = arm.fk(jp.q)
    assert np.abs(fk - path.poses).max() < 1e-9
    # psi is the arm angle of q about the sample's reference
    for ref in ("z", "x"):
        m = jp.reference == ref
        if m.any():
            assert np.max(np.abs(wrap_angle(arm.arm_angle(jp.q[m], ref) - jp.psi[m]))) < 1e-8


# Found by a seeded random search over 3-waypoint paths: on no branch does a constant arm
# angle keep the joints inside the limits along this path, but a varying one does.
MOVING_PSI_PATH = np.array([
    [[0.43014, -0.50106, -0.75094, -0.06588], [-0.90179, -0.27714, -0.33163, 0.44835], [-0.04195, 0.81984, -0.57106, 0.36496], [0, 0, 0, 1]],
    [[0.31577, -0.81262, -0.48984, 0.18004], [-0.59543, 0.23224, -0.76911, 0.29849], [0.73875, 0.53452, -0.41052, 0.4659], [0, 0, 0, 1]],
    [[0.7094, -0.41898, -0.56675, 0.32029], [-0.25574, 0.59631, -0.76093, 0.18567], [0.65677, 0.68475, 0.31588, 0.24901], [0, 0, 0, 1]],
])


def test_no_constant_psi_works_but_the_planner_does():
    from kinematics import nearest_pose

    path = CartesianPath.from_poses(nearest_pose(MOVING_PSI_PATH), translation_step=0.01, rotation_step=np.deg2rad(1))
    grid = np.linspace(-np.pi, np.pi, 1440, endpoint=False)
    res = ARM.ik(path.poses[:, None], grid[None, :], "z")  # (N, G, 8)
    assert not res.within_limits.all(axis=0).any()  # every constant psi_z fails on every branch
    fa = ARM.feasible_arm_angles(path.poses)
    const = np.concatenate([fa.contains(chunk[:, None]).all(axis=1) for chunk in np.array_split(grid, 8)])
    assert not const.any()  # ... and the exact ranges agree
    jp = follow_path(ARM, path)
    _check_success(ARM, path, jp)
    assert np.ptp(jp.chi) > 0.2


def test_demo_path():
    path = CartesianPath.from_poses(demo_waypoints())
    jp = follow_path(ARM, path)
    _check_success(ARM, path, jp)


def test_only_some_branches_follow_the_arc():
    path = CartesianPath.from_poses(arc_around_base(161.0), translation_step=0.01, rotation_step=np.deg2rad(1))
    jp = follow_path(ARM, path)
    _check_success(ARM, path, jp)
    assert jp.feasible_branches.any() and not jp.feasible_branches.all()
    blocked = int(np.flatnonzero(~jp.feasible_branches)[0])
    with pytest.raises(InfeasiblePathError) as info:
        follow_path(ARM, path, branch=BRANCHES[blocked])
    err = info.value
    assert err.reason == "joint limits" and err.sample is not None and err.waypoint is not None
    assert tuple(BRANCHES[blocked]) in err.blocking
    assert err.blocking[tuple(BRANCHES[blocked])] == [1]  # joint 1 reaches its limit behind the robot
    assert "blocked there by q1" in str(err) and "waypoint" in str(err)  # joints named q1..q7
    assert f"to sample {err.sample} " in str(err) and f"segment from waypoint {err.waypoint})" in str(err)
    assert 0 < err.sample < path.n_samples and 0 <= err.waypoint < len(path.waypoints) - 1
    assert path.waypoint_s[err.waypoint] <= err.s <= path.waypoint_s[err.waypoint + 1]  # its segment


def test_wrist_through_z0_axis_is_followed_continuously():
    path = CartesianPath.from_poses(line_over_base())
    W = path.poses[:, :3, 3] - 0.126 * path.poses[:, :3, 2]
    assert np.min(np.hypot(W[:, 0], W[:, 1])) < 1e-12  # the wrist centre crosses the z0 axis
    jp = follow_path(ARM, path)
    _check_success(ARM, path, jp, max_step=0.05)
    assert (jp.reference == "x").any() and (jp.reference == "z").any()
    # chi is continuous across the reference switches
    assert np.max(np.abs(np.diff(jp.chi))) <= 0.05 + 1e-9


# a line from q0 (generic line 5 of the from-q0 suite of benchmarks/planner.py) whose wrist comes
# near the z0 axis: the reference switches to x at sample 13 and back at sample 45
SWITCH_Q0 = [0.9351233604840368, 0.21505778033632206, -0.220019088504114, 0.24213638108959823, -0.17681904051457042,
             -1.4540664453720775, -1.3172405210127385]
SWITCH_T1 = [[0.7141700677749103, -0.3011424090850901, -0.6318816057971688, -0.1217529829806843],
             [-0.4245887611224578, 0.5313141930117917, -0.7330959093002257, -0.2234873091512669],
             [0.5564939336802124, 0.791844983411941, 0.2515870108381326, 1.1382217340239076], [0.0, 0.0, 0.0, 1.0]]


def _stretched_wrist_line():
    q = np.array([-0.85, 0.34, 0.0, 0.7457522283903731, -0.029791153793979674, 0.0, 0.0]) * ARM.upper
    T0 = ARM.fk(q)  # a nearly stretched wrist at q6 = 0 (the reference switches from x to z at sample 7)
    T1 = T0.copy()
    T1[:3, 3] += [0.0, -0.25, 0.0]
    axis = np.array([-0.3559, 0.3554, 0.9331])
    T1[:3, :3] = rotation_about(axis / np.linalg.norm(axis), 0.136) @ T0[:3, :3]
    return CartesianPath.from_poses(np.stack([T0, T1]), 0.01, np.deg2rad(1)), None


def _switch_line_from_q0():
    q0 = np.array(SWITCH_Q0)
    path = CartesianPath.from_poses(np.stack([ARM.fk(q0), np.array(SWITCH_T1)]), translation_step=0.005,
                                    rotation_step=np.deg2rad(0.5))
    return path, q0


def _phi_wrapping_line():
    # the wrist centre passes 2 cm from the z0 axis; phi crosses +-pi between samples 8 and 9,
    # next to the switch into x at sample 9
    R = [[0.5324208302591528, -0.7201401659251736, -0.44488897595626886], [-0.2074213467657139, -0.6205443574920898, 0.7562414199781883],
         [-0.8206731654026782, -0.3103592141470791, -0.47976318510485527]]
    poses = np.tile(np.eye(4), (2, 1, 1))
    poses[:, :3, :3] = R
    poses[:, :3, 3] = [[-0.013115810068778287, 0.13339805968085225, 0.8659159845986096],
                       [-0.04879045282009409, 0.03833407322424003, 0.8454303076472135]]
    return CartesianPath.from_poses(poses), None


@pytest.mark.parametrize("line", [_stretched_wrist_line, _switch_line_from_q0, _phi_wrapping_line])
def test_the_joints_keep_their_rates_across_a_reference_switch(line):
    """chi is psi plus a constant per run of equal references, and psi_x = psi_z + phi(pose): a
    motion smooth in chi would bend the joints at a switch by d phi / ds (here by 0.18-3.6 rad
    per unit of s at rates below 3), which no slowing down can time. The QP measures the arm
    angle's smoothness in one reference across a switch, and between samples each run's spline
    is blended into the next one's around the switch (in the x reference, with phi at s), so
    the one-sided rates agree at every sample near a switch and the path is timed."""
    path, q0 = line()
    jp = follow_path(ARM, path, q0=q0)
    switches = np.flatnonzero(jp.reference[1:] != jp.reference[:-1]) + 1
    assert len(switches)
    e = 1e-6 * np.min(np.diff(jp.s))
    for k in np.unique(np.clip(np.concatenate([switches - 1, switches, switches + 1]), 1, jp.n_samples - 2)):
        q = jp.configuration_at(ARM, jp.s[k] + e * np.array([-2.0, -1.0, 1.0, 2.0]))
        before, after = (q[1] - q[0]) / e, (q[3] - q[2]) / e
        assert np.abs(after - before).max() < 1e-3, (k, after - before)
    tr = time_parameterize(ARM, jp)
    assert np.all(ARM.within_limits(tr.q)) and np.abs(np.diff(tr.q, axis=0)).max() < 0.01
    psi, ref = jp.arm_angle_at(tr.s, ARM)  # what the trajectory records is the arm angle of its joints
    for r in ("x", "z"):
        assert np.abs(wrap_angle(ARM.arm_angle(tr.q[ref == r], r) - psi[ref == r])).max() < 1e-9


def test_unreachable_path_names_waypoint():
    T0 = demo_waypoints()[0]
    T1 = T0.copy()
    T1[:3, 3] = [1.6, 0.0, 0.4]
    T2 = T1.copy()
    T2[:3, 3] = [1.6, 0.3, 0.4]
    with pytest.raises(InfeasiblePathError) as info:
        follow_path(ARM, CartesianPath.from_poses(np.stack([T0, T1, T2])))
    err = info.value
    assert err.reason == "unreachable" and err.waypoint == 1  # the waypoint out of reach is named
    assert "waypoint 1 at (1.600, 0.000, 0.400) m is not reachable" in str(err)
    assert "m from the shoulder, and the iiwa14 reaches 0.020 to 0.820 m" in str(err)
    T3 = T0.copy()
    T3[:3, 3] = [550.0, 250.0, 350.0]  # millimetres given for metres
    with pytest.raises(InfeasiblePathError, match="were millimetres given"):
        follow_path(ARM, CartesianPath.from_poses(np.stack([T0, T3])))


def test_start_configuration_fixes_branch_and_psi():
    W = demo_waypoints()
    path = CartesianPath.from_poses(W)
    jp = follow_path(ARM, path)
    # start from another branch's IK solution at the first pose
    res = ARM.ik(W[0], jp.psi[0] + 0.3, "z")
    rows = np.flatnonzero(res.within_limits)
    for row in rows[:2]:
        q0 = res.q[row]
        try:
            jp0 = follow_path(ARM, path, q0=q0)
        except InfeasiblePathError as exc:
            assert exc.reason in ("joint limits", "start configuration")
            continue
        assert np.array_equal(jp0.branch, BRANCHES[row])
        np.testing.assert_allclose(jp0.q[0], q0, atol=1e-12)
        _check_success(ARM, path, jp0)
    bad = ARM.ik(W[1], 0.0, "z").q[0]
    with pytest.raises(InfeasiblePathError, match="q0 does not reproduce"):
        follow_path(ARM, path, q0=bad)


def test_preferred_psi_pulls_the_elbow():
    path = CartesianPath.from_poses(demo_waypoints()[:3])
    a = follow_path(ARM, path, preferred_psi=-2.5)
    b = follow_path(ARM, path, preferred_psi=2.5, branch=a.branch)
    assert np.mean(np.abs(wrap_angle(a.psi + 2.5))) < np.mean(np.abs(wrap_angle(b.psi + 2.5)))


@pytest.mark.parametrize(
    "waypoints,match",
    [
        (demo_waypoints()[:1], "at least two"),
        (np.stack([demo_waypoints()[0]] * 2), "duplicates"),
        (np.full((2, 4, 4), np.nan), "NaN"),
        (np.stack([np.diag([2.0, 1.0, 1.0, 1.0]), np.eye(4)]), "rotation"),
    ],
)
def test_bad_paths(waypoints, match):
    with pytest.raises(PathError, match=match):
        CartesianPath.from_poses(waypoints)


def test_quaternion_path_matches_matrix_path():
    from scipy.spatial.transform import Rotation

    W = demo_waypoints()
    quats = Rotation.from_matrix(W[:, :3, :3]).as_quat(scalar_first=True)
    p1 = CartesianPath.from_poses(W)
    p2 = CartesianPath.from_positions_quaternions(W[:, :3, 3], quats)
    np.testing.assert_allclose(p1.poses, p2.poses, atol=1e-12)
    with pytest.raises(PathError, match="unit norm"):
        CartesianPath.from_positions_quaternions(W[:, :3, 3], 2 * quats)


def test_sampling_steps():
    W = demo_waypoints()
    p = CartesianPath.from_poses(W, translation_step=0.004, rotation_step=np.deg2rad(0.5))
    d = np.linalg.norm(np.diff(p.poses[:, :3, 3], axis=0), axis=1)
    assert d.max() <= 0.004 + 1e-12
    np.testing.assert_allclose(p.poses[p.sample_of_waypoint], W, atol=1e-15)
    assert p.s[0] == 0 and p.s[-1] == len(W) - 1


def test_verification_failure_tries_every_branch_then_reports():
    W = demo_waypoints()[:2].copy()
    W[1] = W[0]
    W[1, :3, 3] += [0.0, 0.02, 0.0]  # short: the refinement that a too-small step asks for stays cheap
    path = CartesianPath.from_poses(W)
    with pytest.raises(InfeasiblePathError) as info:
        follow_path(ARM, path, max_joint_step=1e-6)  # no real path moves its joints this little
    err = info.value
    assert err.reason == "verification"
    alive = follow_path(ARM, path).feasible_branches.sum()
    assert str(err).count("jumps") == alive  # every feasible branch was tried and failed the jump check


def test_a_symmetric_path_does_not_let_rounding_choose_the_side():
    """The demo loop is symmetric: at its last sample the first pass's target (psi = 0) lies
    exactly between two feasible ends. A change of the waypoints at the rounding level
    (1e-15 m) must not move the elbow to the other side (it did, by 3.9 rad)."""
    W = demo_waypoints()
    ref = follow_path(ARM, CartesianPath.from_poses(W))
    rng = np.random.default_rng(0)
    for _ in range(3):
        V = W.copy()
        V[:, :3, 3] += rng.uniform(-1e-15, 1e-15, (len(W), 3))
        jp = follow_path(ARM, CartesianPath.from_poses(V))
        assert np.array_equal(jp.branch, ref.branch)
        assert np.max(np.abs(jp.chi - ref.chi)) < 1e-6
