"""The public API of kinematics after the redesign: one branch type, one reference default,
one derivative call, the method= dispatcher of the feasible sets, typed errors."""

import warnings

import numpy as np
import pytest

import kinematics
from kinematics import BRANCHES, InvalidArgumentError, branch_index, branch_name, iiwa14, nearest_pose
from kinematics.feasibility import METHODS

ARM = iiwa14()
Q = np.array([0.3, -0.7, 0.4, 1.2, -0.5, 0.8, 0.2])
POSE = ARM.fk(Q)


def test_branch_accepts_a_sign_triple_or_a_row_index_and_nothing_else():
    for i, b in enumerate(BRANCHES):
        assert branch_index(b) == branch_index(tuple(b)) == branch_index(i) == branch_index(np.int64(i)) == i
        assert branch_index(b.astype(float)) == i
    assert branch_name((1, -1, 1)) == "(shoulder +, elbow -, wrist +)" == branch_name(branch_index((1, -1, 1)))
    for bad in ((2, 1, 1), (1, 1), "abc", 8, -1, True, (1, 0, 1), None, 1.5):
        with pytest.raises(InvalidArgumentError, match="branch") as info:
            branch_index(bad)
        assert info.value.argument == "branch"


def test_solution_intervals_and_ik_branch_take_the_same_branch_forms():
    psi = float(ARM.arm_angle(Q))
    res = ARM.ik(POSE, psi)
    fa = ARM.feasible_arm_angles(POSE)
    for i, b in enumerate(BRANCHES):
        np.testing.assert_array_equal(res.solution(b), res.solution(i))
        np.testing.assert_array_equal(ARM.ik_branch(POSE, psi, b), ARM.ik_branch(POSE, psi, i))
        np.testing.assert_array_equal(fa.intervals((), b).intervals, fa.intervals((), i).intervals)


def test_reference_defaults_to_auto_everywhere_and_z_is_strict():
    """``"auto"`` is the default of ik, arm_angle and feasible_arm_angles; an explicit ``"z"``
    at a pose whose wrist centre is on the z0 axis is an algorithm singularity in each."""
    arm = iiwa14()
    q_axis = np.zeros(7)  # the arm straight up: W exactly on the z0 axis
    T = arm.fk(q_axis)
    fa = arm.feasible_arm_angles(T)
    assert fa.reference == "x"  # auto uses psi_x on the axis
    assert arm.arm_angle(q_axis) == pytest.approx(arm.arm_angle(q_axis, "auto"))
    with pytest.raises(kinematics.SingularReferenceError):
        arm.feasible_arm_angles(T, "z")
    with pytest.raises(kinematics.SingularReferenceError):
        arm.arm_angle(q_axis, "z")
    batch = arm.feasible_arm_angles(np.stack([T, POSE]), "z")
    assert batch.status[0] == kinematics.Status.SINGULAR_REFERENCE and batch.measure()[0].max() == 0


@pytest.mark.parametrize("method", METHODS)
def test_every_method_gives_the_same_sets(method):
    rng = np.random.default_rng(5)
    poses = ARM.fk(rng.uniform(ARM.lower, ARM.upper, (25, 7)))
    ref = ARM.feasible_arm_angles(poses, method="parity")
    got = ARM.feasible_arm_angles(poses, method=method)
    for a, b in zip(got.runs(), ref.runs()):
        np.testing.assert_allclose(np.nan_to_num(a, nan=9.0), np.nan_to_num(b, nan=9.0), atol=1e-9)
    single = ARM.feasible_arm_angles(poses[0], method=method)
    assert single.method == {"auto": "scalar", "scalar": "scalar"}.get(method, method)
    assert set(got.method.tolist()) <= {"events", "parity"} if method != "parity" else set(got.method.tolist()) == {"parity"}


def test_bad_method_and_margin_are_typed_errors():
    with pytest.raises(InvalidArgumentError, match="method") as info:
        ARM.feasible_arm_angles(POSE, method="fast")
    assert info.value.argument == "method"
    with pytest.raises(InvalidArgumentError, match="margin"):
        ARM.feasible_arm_angles(POSE, margin=-0.1)
    with pytest.raises(InvalidArgumentError, match="reference"):
        ARM.feasible_arm_angles(POSE, reference=3)


def test_an_empty_batch_of_poses_has_empty_results():
    empty = np.zeros((0, 4, 4))
    fa = ARM.feasible_arm_angles(empty)
    assert fa.points.shape[:2] == (0, 8) and fa.status.shape == (0,)
    assert ARM.ik(empty, np.zeros(0)).q.shape == (0, 8, 7)


def test_self_motion_derivative_returns_one_array_and_the_old_name_warns():
    psi = float(ARM.arm_angle(Q))
    d1 = ARM.self_motion_derivative(POSE, psi)
    d2 = ARM.self_motion_derivative(POSE, psi, order=2)
    assert d1.shape == d2.shape == (8, 7)
    with pytest.warns(DeprecationWarning, match="self_motion_derivative"):
        old1, old2 = ARM.self_motion_derivatives(POSE, psi, order=2)
    np.testing.assert_array_equal(old1, d1)
    np.testing.assert_array_equal(old2, d2)
    for bad in (0, 3, True, "1"):
        with pytest.raises(InvalidArgumentError, match="order"):
            ARM.self_motion_derivative(POSE, psi, order=bad)


def test_measure_is_a_method_on_both_result_types():
    fa = ARM.feasible_arm_angles(POSE)
    total = fa.measure()
    assert total.shape == (8,)
    for i in range(8):
        assert fa.intervals((), i).measure() == pytest.approx(total[i], abs=1e-12)


def test_nearest_pose_refuses_non_finite_input_at_once():
    """An infinite entry used to run an SVD forever; NaN raised numpy's LinAlgError."""
    for bad in (np.inf, np.nan):
        T = POSE.copy()
        T[0, 0] = bad
        with pytest.raises(kinematics.NonFiniteError, match="pose"):
            nearest_pose(T)
    with pytest.raises(kinematics.ShapeError):
        nearest_pose(np.eye(3))


def test_presets_registry():
    assert set(kinematics.PRESETS) == {"iiwa14", "iiwa7", "paper"}
    assert kinematics.preset("iiwa7").name == "iiwa7"
    assert kinematics.preset("paper", d1=0.25).d1 == 0.25
    with pytest.raises(InvalidArgumentError, match="preset"):
        kinematics.preset("ur5")


def test_arm_derived_fields_are_declared_and_hidden_from_repr_and_equality():
    a, b = iiwa14(), iiwa14()
    assert "scalar_maps" not in repr(a)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert a.with_(d7=0.2).d7 == 0.2
    names = {f for f in type(a).__dataclass_fields__}
    assert {"_base_inv", "_tool_inv", "_scalar_maps"} <= names
    assert set(vars(a)) == names  # nothing undeclared
    assert a is not b


def test_an_explicit_z_reference_near_the_base_axis_keeps_fk_exact():
    """|w_hat x z0| = 5e-8 (the deep profile's case): n_hat = n / k magnified rounding, so the
    local frame was not a rotation and FK(IK) missed by 8.7e-9; now it is exact to rounding."""
    from kinematics import SRSArm

    arm = SRSArm(d1=0.0, d3=1.0, d4=0.0, d5=0.5, d7=0.0, joint_sign=-np.ones(7), lower=np.full(7, -3.1), upper=np.full(7, 3.1))
    for theta4 in (6e-8, 1e-3):
        theta = np.array([0.3, 4.8e-8, 0.2, theta4, 0.1, 0.7, 0.4])
        pose = arm.fk(arm.from_chain(theta))
        res = arm.ik(pose, 0.0, "z")
        fk = arm.fk(res.q[res.valid])
        assert np.abs(fk - pose).max() < 1e-12


def test_a_margin_wider_than_half_a_range_leaves_nothing_feasible_in_every_method():
    arm = iiwa14(lower=np.full(7, -1.0), upper=np.full(7, 1.0))
    poses = arm.fk(np.random.default_rng(1).uniform(-0.9, 0.9, (6, 7)))
    for method in METHODS:
        fa = arm.feasible_arm_angles(poses, margin=np.array([0.0, 0.0, 1.05, 0.0, 0.0, 0.0, 0.0]), method=method)
        assert fa.measure().max() == 0.0
