"""Bad input raises typed errors that name the problem."""

import warnings

import numpy as np
import pytest

import kinematics
from kinematics import (
    ArmangleError,
    InvalidModelError,
    NonFiniteError,
    NotARotationError,
    ShapeError,
    SingularReferenceError,
    SRSArm,
    Status,
    UnreachablePoseError,
    iiwa14,
)


def _reachable(arm):
    return arm.fk(np.array([0.1, 0.5, 0.2, -1.0, 0.3, 0.8, 0.1]))


def test_errors_are_value_errors():
    for cls in (ShapeError, NonFiniteError, NotARotationError, InvalidModelError, UnreachablePoseError, SingularReferenceError):
        assert issubclass(cls, ArmangleError) and issubclass(cls, ValueError)


def test_non_finite_pose_and_psi(iiwa):
    T = _reachable(iiwa)
    bad = T.copy()
    bad[0, 3] = np.nan
    with pytest.raises(NonFiniteError, match="pose"):
        iiwa.ik(bad, 0.0)
    with pytest.raises(NonFiniteError, match="psi"):
        iiwa.ik(T, np.inf)
    with pytest.raises(NonFiniteError, match="q"):
        iiwa.fk(np.full(7, np.nan))


def test_not_a_rotation(iiwa):
    T = _reachable(iiwa)
    T[:3, :3] *= 1.01
    with pytest.raises(NotARotationError, match="not a rotation"):
        iiwa.ik(T, 0.0)
    T = _reachable(iiwa)
    T[:3, :3] = -T[:3, :3]  # det = -1
    with pytest.raises(NotARotationError):
        iiwa.ik(T, 0.0)
    T = _reachable(iiwa)
    T[3, 0] = 0.5
    with pytest.raises(NotARotationError, match="bottom row"):
        iiwa.ik(T, 0.0)


@pytest.mark.parametrize("entry", [(0, 0), (1, 2), (2, 1), (3, 0), (3, 3), (0, 3)])
@pytest.mark.parametrize("delta", [0.0, 4e-7, 3e-6, -0.02, np.nan, np.inf])
def test_one_pose_and_a_batch_of_it_are_validated_alike(iiwa, entry, delta):
    """A single float pose is checked in plain floats (kinematics.validation.as_pose), a batch
    with arrays: both accept or refuse the same poses, with the same error type."""
    T = _reachable(iiwa)
    T[entry] += delta
    results = []
    for pose in (T, T[None], T.tolist()):
        try:
            kinematics.validation.as_pose(pose)
            results.append(None)
        except kinematics.ArmangleError as exc:
            results.append(type(exc))
    assert results[0] == results[1] == results[2]
    assert (results[0] is None) == (np.isfinite(delta) and (abs(delta) < 1e-6 or entry[1] == 3 and entry[0] < 3))


def test_wrong_shapes(iiwa):
    with pytest.raises(ShapeError, match=r"\(\.\.\., 4, 4\)"):
        iiwa.ik(np.eye(3), 0.0)
    with pytest.raises(ShapeError, match=r"\(\.\.\., 7\)"):
        iiwa.fk(np.zeros(6))
    with pytest.raises(ShapeError, match="broadcast"):
        iiwa.ik(np.broadcast_to(_reachable(iiwa), (3, 4, 4)), np.zeros(4))
    with pytest.raises(ShapeError):
        iiwa.ik("not a pose", 0.0)


def test_unreachable_single_raises_and_batch_reports(iiwa):
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.5]
    with pytest.raises(UnreachablePoseError, match="unreachable"):
        iiwa.ik(far, 0.0)
    batch = np.stack([_reachable(iiwa), far])
    res = iiwa.ik(batch, 0.0)
    assert res.valid[0].all() and not res.valid[1].any()
    assert np.isnan(res.q[1]).all() and np.isfinite(res.q[0]).all()
    assert res.status[1] == Status.UNREACHABLE and "unreachable" in res.reasons[1]
    with pytest.raises(UnreachablePoseError):
        iiwa.reference_attitude(far)


def test_wrist_at_shoulder():
    arm = SRSArm(d1=0.3, d3=0.4, d4=0.0, d5=0.4, d7=0.1)
    theta = np.array([0.0, 0.3, 0.0, np.pi, 0.0, 0.5, 0.0])  # folded: W = S
    T = arm.fk(theta)
    with pytest.raises(UnreachablePoseError, match="coincides with the shoulder"):
        arm.ik(T, 0.0)
    res = arm.ik(T[None], 0.0)
    assert res.status[0] == Status.WRIST_AT_SHOULDER and not res.valid.any()


def test_explicit_singular_reference(iiwa):
    q = np.array([0.3, 0.0, 0.0, 0.0, 0.4, 0.9, -0.2])  # W on the z0 axis
    with pytest.raises(SingularReferenceError, match="reference"):
        iiwa.ik(iiwa.fk(q), 0.0, reference="z")
    with pytest.raises(SingularReferenceError):
        iiwa.arm_angle(q, reference="z")
    assert np.isfinite(iiwa.arm_angle(q, reference="auto"))
    psi_z, psi_x = iiwa.dual_arm_angle(q)
    assert psi_z == psi_x  # phi = 0 convention
    assert iiwa.reference_offset(iiwa.fk(q)) == 0.0


def test_bad_reference_name(iiwa):
    with pytest.raises(ArmangleError, match="reference"):
        iiwa.ik(_reachable(iiwa), 0.0, reference="y")


def _translated(x: float) -> np.ndarray:
    T = np.eye(4)
    T[0, 3] = x
    return T


@pytest.mark.parametrize(
    "changes,match",
    [
        (dict(d3=0.0), "d3 and d5"),
        (dict(d5=-0.1), "d3 and d5"),
        (dict(d1=np.nan), "d1 must be finite"),
        (dict(lower=np.zeros(7), upper=np.zeros(7)), "lower limit"),
        (dict(max_velocity=np.zeros(7)), "max_velocity"),
        (dict(max_jerk=-1.0), "max_jerk"),
        (dict(joint_sign=np.full(7, 2.0)), "joint_sign"),
        (dict(lower=np.zeros(6)), "lower"),
        (dict(base=np.eye(4) * 2), "base"),
        (dict(tool=np.ones((4, 4))), "tool"),
        # beyond any robot: a unit error, or numbers the geometry and the timing overflowed on
        (dict(d3=5e-4), "d3 and d5 must be at least 1 mm"),
        # limits beyond two turns (degrees given for radians, most likely)
        (dict(lower=np.r_[-170.0, -np.ones(6)], upper=np.r_[170.0, np.ones(6)]), r"joint 1: limits \[-170, 170\] rad must lie within"),
        (dict(lower=np.r_[-np.ones(6), -1e300], upper=np.r_[np.ones(6), -3.0]), r"joint 7: .* must lie within \+-12.5664 rad"),
        (dict(lower=np.r_[-np.ones(6), -1.0], upper=np.r_[np.ones(6), 12.5666]), r"joint 7: limits \[-1, 12.5666\] rad must lie"),
        # a window that misses the limits, or one beyond two turns
        (dict(joint_center=np.r_[np.zeros(6), 5.0]), r"joint_center of joint 7 must put its window \(5 \+- pi rad\) over"),
        (dict(lower=np.full(7, -10.0), upper=np.full(7, 10.0), joint_center=np.full(7, 13.0)), "joint_center of joint 1"),
        (dict(joint_center=np.zeros(3)), "joint_center"),
        (dict(joint_center=np.full(7, np.nan)), "joint_center"),
        (dict(d1=1e300), "d1 must be at most 1000 m"),
        (dict(d4=-2e3), "d4 must be at most 1000 m"),
        (dict(d7=1e300), "d7 must be at most 1000 m"),
        (dict(max_velocity=1e300), r"max_velocity of joint 1 must be within \[1e-06, 1000\] rad/s,"),
        (dict(max_acceleration=np.r_[np.ones(6), 1e-300]), r"max_acceleration of joint 7 must be within .* rad/s\^2"),
        (dict(max_jerk=1e-6), r"max_jerk of joint 1 must be within \[0.001, 1e\+09\] rad/s\^3"),
        (dict(base=_translated(2e3)), "base's translation must be at most 1000 m"),
        (dict(tool=_translated(1e300)), "tool's translation must be at most 1000 m"),
    ],
)
def test_invalid_model(changes, match):
    with pytest.raises(InvalidModelError, match=match):
        iiwa14(**changes)


def test_base_and_tool_are_applied():
    base = np.eye(4)
    base[:3, 3] = [1.0, -2.0, 0.5]
    c, s = np.cos(0.3), np.sin(0.3)
    base[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    tool = np.eye(4)
    tool[:3, 3] = [0.0, 0.05, 0.1]
    arm = iiwa14(base=base, tool=tool)
    plain = iiwa14()
    q = np.array([0.2, -0.6, 0.4, 1.2, -0.3, 0.7, 0.5])
    np.testing.assert_allclose(arm.fk(q), base @ plain.fk(q) @ tool, atol=1e-14)
    res = arm.ik(arm.fk(q), arm.arm_angle(q))
    row = kinematics.branch_index(arm.branch(q))
    np.testing.assert_allclose(res.q[row], q, atol=1e-10)


@pytest.mark.parametrize("third", [1.0, -1.0])
def test_a_block_of_huge_entries_is_no_rotation(iiwa, third):
    """(Its products overflow: inf - inf is NaN, and NaN compared as "not bad", so a batch of
    poses with [[1e200, 1e200, 0], [1e200, -1e200, 0], [0, 0, -1]] was taken for a rotation,
    with NumPy's overflow warnings; deep profile, seed 20261276)"""
    T = np.tile(np.eye(4), (2, 1, 1))
    T[0, :3, :3] = [[1e200, 1e200, 0], [1e200 * third, -1e200 * third, 0], [0, 0, -third]]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(NotARotationError, match=r"pose\[0\] is not a rotation"):
            iiwa.ik(T, 0.0)


@pytest.mark.parametrize("changes, field", [(dict(d3=5e-4), "d3"), (dict(d5=0.0), "d5"), (dict(max_jerk=1e-6), "max_jerk"),
                                            (dict(lower=np.full(7, 20.0), upper=np.full(7, 21.0)), "lower"),
                                            (dict(joint_center=np.full(7, 4.0)), "joint_center"),
                                            (dict(tool=np.ones((4, 4))), "tool"), (dict(joint_names=("a",) * 7), "joint_names")])
def test_a_bad_model_names_its_field(changes, field):
    with pytest.raises(InvalidModelError) as info:
        iiwa14(**changes)
    assert info.value.field == field
