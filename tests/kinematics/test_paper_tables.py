"""The paper's Tables II, III, VI and Eqs. (49)-(55), read from the shipped tables.json."""

import numpy as np
import pytest

from kinematics import paper_arm
from kinematics.geometry import self_motion_geometry
from kinematics.paper import paper_tables
from kinematics.rotations import nearest_pose

from ..helpers import angle_diff

CASES = paper_tables()["cases"]


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_table_rows(case):
    arm = paper_arm()
    pose = nearest_pose(np.array(case["pose"]))
    res = arm.ik(pose, np.deg2rad(case["psi_deg"]), reference=case["reference"])
    expected = np.deg2rad(np.array(case["joints_deg"]))
    assert res.q.shape == (8, 7)
    assert np.all(res.valid)
    assert np.max(angle_diff(res.q, expected)) < np.deg2rad(0.02)
    # every row reproduces the (projected) pose exactly
    assert np.abs(arm.fk(res.q) - pose).max() < 1e-10


def test_table_VI_auto_uses_x_reference():
    arm = paper_arm()
    case = next(c for c in CASES if c["name"] == "table_VI")
    pose = nearest_pose(np.array(case["pose"]))
    res = arm.ik(pose, np.deg2rad(case["psi_deg"]), reference="auto")
    assert res.reference == "x"
    assert np.max(angle_diff(res.q, np.deg2rad(case["joints_deg"]))) < np.deg2rad(0.02)


def test_equations_49_to_55():
    arm = paper_arm()
    case = CASES[0]
    inter = case["intermediate"]
    pose = nearest_pose(np.array(case["pose"]))
    geo = self_motion_geometry(arm, pose, "z")
    np.testing.assert_allclose(geo.w, inter["w"], atol=3e-4)  # Eq. 49
    np.testing.assert_allclose(np.mod(geo.theta4, 2 * np.pi), inter["theta4_rad"], atol=3e-4)  # Eq. 50
    np.testing.assert_allclose(np.cross(geo.w, [0, 0, 1]), inter["l"], atol=3e-4)  # Eq. 51
    assert abs(np.arccos(geo.cos_alpha) - inter["alpha_rad"]) < 3e-4  # Eq. 52
    R0 = arm.reference_attitude(pose, "z")
    np.testing.assert_allclose(R0[0][:, 1], inter["o3_psi0"], atol=3e-4)  # Eq. 53
    np.testing.assert_allclose(R0[1][:, 1], inter["o3_psi0"], atol=3e-4)
    np.testing.assert_allclose(R0[0], inter["R3_psi0_theta4_5.4105"], atol=3e-4)  # Eq. 54
    np.testing.assert_allclose(R0[1], inter["R3_psi0_theta4_0.8727"], atol=3e-4)  # Eq. 55


def test_arm_angle_of_table_rows():
    """The arm angle of every table row is the table's psi (the convention of the tables)."""
    arm = paper_arm()
    for case in CASES:
        q = np.deg2rad(np.array(case["joints_deg"]))
        psi = arm.arm_angle(q, reference=case["reference"])
        assert np.max(angle_diff(psi, np.deg2rad(case["psi_deg"]))) < np.deg2rad(0.05)
