"""FK -> arm angle -> IK round trips over random geometries and joint vectors (hypothesis)."""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from kinematics import branch_index

from ..helpers import angle_diff, pose_error
from ..strategies import arms, chain_angles


def _conditioning(arm, q):
    sew = arm.sew(q)
    w = sew[2] - sew[0]
    w_hat = w / np.linalg.norm(w)
    return np.linalg.norm(np.cross(w_hat, [0, 0, 1])), np.linalg.norm(np.cross(w_hat, [1, 0, 0])), np.linalg.norm(w)


@pytest.mark.parametrize("reference", ["z", "x", "auto"])
@given(arm=arms(), theta=chain_angles())
def test_round_trip_contains_q(reference, arm, theta):
    q = arm.from_chain(theta)
    kz, kx, wn = _conditioning(arm, q)
    assume(wn > 1e-3)
    k = {"z": kz, "x": kx, "auto": kz if kz >= 1e-3 else kx}[reference]
    assume(k > 1e-4)
    pose = arm.fk(q)
    psi = arm.arm_angle(q, reference)
    res = arm.ik(pose, psi, reference)
    assert np.all(res.valid)
    # every solution reproduces the pose
    dp, dr = pose_error(arm.fk(res.q), pose)
    assert dp < 1e-10 and dr < 1e-10
    # the solution of q's own branch is q, unless q is exactly singular (theta2, theta4 or
    # theta6 at 0 or pi: there q is not unique, or determined only to sqrt(eps); near them q is recovered to about eps / |sin theta|)
    s = np.sort(np.abs(np.sin(theta[[1, 3, 5]])))
    assume(s[0] > 1e-4 and s[1] > 1e-2)
    row = branch_index(arm.branch(q))
    assert np.max(angle_diff(res.q[row], q)) < 1e-9
    # and it has the same arm angle
    assert angle_diff(arm.arm_angle(res.q[row], reference), psi) < 1e-9


@given(arm=arms(), theta=chain_angles())
def test_dual_arm_angle_relation(arm, theta):
    q = arm.from_chain(theta)
    kz, kx, wn = _conditioning(arm, q)
    assume(wn > 1e-3 and kz > 1e-5 and kx > 1e-4)
    psi_z, psi_x = arm.dual_arm_angle(q)
    phi = arm.reference_offset(arm.fk(q))
    assert angle_diff(psi_x, psi_z + phi) < 1e-9


def test_batch_broadcasting(iiwa):
    rng = np.random.default_rng(3)
    q = rng.uniform(iiwa.lower, iiwa.upper, (4, 5, 7))
    pose = iiwa.fk(q)
    assert pose.shape == (4, 5, 4, 4)
    res = iiwa.ik(pose, 0.2)
    assert res.q.shape == (4, 5, 8, 7) and res.valid.shape == (4, 5, 8)
    res2 = iiwa.ik(pose[0, 0], np.linspace(-1, 1, 9))
    assert res2.q.shape == (9, 8, 7)
    assert iiwa.arm_angle(q).shape == (4, 5)
    assert iiwa.dual_arm_angle(q).shape == (4, 5, 2)
    assert iiwa.branch(q).shape == (4, 5, 3)
    assert iiwa.sew(q).shape == (4, 5, 3, 3)
    assert iiwa.reference_attitude(pose).shape == (4, 5, 2, 3, 3)


def test_within_limits_flags(iiwa):
    rng = np.random.default_rng(5)
    q = rng.uniform(iiwa.lower, iiwa.upper, 7)
    res = iiwa.ik(iiwa.fk(q), iiwa.arm_angle(q))
    assert res.within_limits[branch_index(iiwa.branch(q))]
    np.testing.assert_array_equal(res.within_limits, iiwa.within_limits(res.q))


@pytest.mark.parametrize("reference", ["z", "x"])
@given(arm=arms(), theta=chain_angles())
def test_one_branch_is_the_same_row_of_all_eight(reference, arm, theta):
    """``ik_branch`` computes one elbow and one sign of shoulder and wrist only, with the same
    arithmetic: equal to the row of the 8-solution IK bit for bit (singular states included)."""
    from kinematics import BRANCHES

    q = arm.from_chain(theta)
    poses = np.stack([arm.fk(q)] * 3)
    psi = np.array([0.0, 1.0, -2.5])
    res = arm.ik(poses, psi, reference)
    for row, branch in enumerate(BRANCHES):
        assert np.array_equal(arm.ik_branch(poses, psi, branch, reference), res.q[:, row], equal_nan=True)


@pytest.mark.parametrize("reference", ["z", "x", "auto"])
@given(arm=arms(), theta=chain_angles(), psi=st.floats(-np.pi, np.pi))
def test_one_branch_of_a_single_pose_is_the_same_row_of_all_eight(reference, arm, theta, psi):
    """A single pose goes through the plain-float fast path in both calls: the same row bit for
    bit, and a batch of one agrees to rounding (away from a singular joint) and raises nothing."""
    q = arm.from_chain(theta)
    pose = arm.fk(q)
    batch = arm.ik_branch(pose[None], [psi], 0, reference)
    if not np.isfinite(batch).all():
        with pytest.raises(ValueError):
            arm.ik_branch(pose, psi, 0, reference)
        return
    res = arm.ik(pose, psi, reference)
    for row in range(8):
        one = arm.ik_branch(pose, psi, row, reference)
        assert one.shape == (7,) and np.array_equal(one, res.q[row])
        if np.abs(np.sin(arm.to_chain(one)[[1, 3, 5]])).min() > 1e-6:
            assert np.max(angle_diff(one, arm.ik_branch(pose[None], [psi], row, reference)[0])) < 1e-9
