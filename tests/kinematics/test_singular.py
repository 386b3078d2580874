"""Exactly singular states, constructed: W on the z0 axis, theta2 = 0 / theta6 = 0,
stretched and folded elbows, d4 = 0. FK(IK) must reproduce the pose to 1e-10."""

import numpy as np
import pytest

from kinematics import SRSArm, iiwa14, paper_arm

from ..helpers import pose_error


def _check_all_rows(arm, pose, psi, reference="auto"):
    res = arm.ik(pose, psi, reference)
    assert np.all(res.valid)
    assert np.all(np.isfinite(res.q))
    dp, dr = pose_error(arm.fk(res.q), np.broadcast_to(pose, res.q.shape[:-1] + (4, 4)))
    assert dp < 1e-10 and dr < 1e-10
    return res


@pytest.mark.parametrize("psi", [-2.0, -0.5, 0.0, 1.3, np.pi])
def test_wrist_on_z0_axis(psi):
    # iiwa at q = 0 except a wrist bend: W exactly on the z0 axis
    arm = iiwa14()
    q = np.array([0.3, 0.0, 0.0, 0.0, 0.4, 0.9, -0.2])
    pose = arm.fk(q)
    sew = arm.sew(q)
    assert np.allclose(sew[2, :2], 0.0, atol=1e-15)
    res = _check_all_rows(arm, pose, psi, "auto")
    assert res.reference == "x"
    _check_all_rows(arm, pose, psi, "x")


def test_wrist_on_z0_axis_offset_elbow():
    arm = paper_arm()
    # Choose theta so that W lies on the z axis: build from the paper's singular case exactly
    theta = np.deg2rad([130.0, 164.11, 129.03, -20.33, 161.94, 32.98, -26.58])
    sew = arm.sew(theta)
    w = sew[2] - sew[0]
    # rotate the whole arm about the shoulder so that w is exactly vertical
    from kinematics.rotations import rotation_about

    axis = np.cross(w, [0, 0, 1.0])
    ang = np.arctan2(np.linalg.norm(axis), w[2])
    Rc = rotation_about(axis / np.linalg.norm(axis), ang)
    T = arm.fk(theta)
    S = sew[0]
    pose = np.eye(4)
    pose[:3, :3] = Rc @ T[:3, :3]
    pose[:3, 3] = Rc @ (T[:3, 3] - S) + S
    W = pose[:3, 3] - arm.d7 * pose[:3, 2]
    assert np.hypot(W[0], W[1]) < 1e-14
    for psi in (-0.9, 0.0, 2.0):
        _check_all_rows(arm, pose, psi, "auto")


@pytest.mark.parametrize("t2,t6", [(0.0, 0.0), (0.0, 0.7), (0.6, 0.0), (np.pi, 0.0), (0.0, np.pi), (np.pi, np.pi)])
def test_singular_shoulder_and_wrist(t2, t6):
    arm = paper_arm(lower=np.full(7, -np.pi), upper=np.full(7, np.pi))
    theta = np.array([0.7, t2, -0.4, -1.1, 0.3, t6, 1.2])
    pose = arm.fk(theta)
    psi = arm.arm_angle(theta, "auto")
    res = _check_all_rows(arm, pose, psi, "auto")
    # the documented convention: the coupled angle is split evenly (|q1| = |q3|, |q5| = |q7|)
    sol = res.q[0]
    if t2 in (0.0, np.pi):
        assert abs(abs(sol[0]) - abs(sol[2])) < 1e-12
    if t6 in (0.0, np.pi):
        assert abs(abs(sol[4]) - abs(sol[6])) < 1e-12


@pytest.mark.parametrize("d4", [0.0, -0.2, 0.15])
@pytest.mark.parametrize("t4", [0.0, np.pi])
def test_stretched_and_folded_elbow(d4, t4):
    arm = SRSArm(d1=0.3, d3=0.5, d4=d4, d5=0.4, d7=0.1, lower=np.full(7, -np.pi), upper=np.full(7, np.pi))
    theta = np.array([0.4, 0.8, -0.3, t4, 0.5, 1.0, -0.7])
    pose = arm.fk(theta)
    for psi in (-1.0, 0.0, 2.5):
        res = _check_all_rows(arm, pose, psi, "auto")
        assert np.allclose(np.abs(res.q[:, 3]), t4, atol=1e-6)


def test_d4_zero_round_trip_general():
    arm = SRSArm(d1=0.34, d3=0.4, d4=0.0, d5=0.4, d7=0.126)
    rng = np.random.default_rng(11)
    q = rng.uniform(-2.9, 2.9, (200, 7))
    res = arm.ik(arm.fk(q), arm.arm_angle(q, "auto"), "auto")
    dp, dr = pose_error(arm.fk(res.q), arm.fk(q)[:, None])
    assert dp < 1e-10 and dr < 1e-10
