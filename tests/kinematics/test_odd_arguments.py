"""Every public callable of kinematics, each argument replaced by odd values in turn (wrong
types, shapes, dtypes, NaN, infinities, numbers beyond float range): the answer or a typed
error of the library, never a raw exception, a warning or a hang (tests/odd_arguments.py)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import kinematics as K

from ..helpers import examples
from ..odd_arguments import failures, junk, odd_values, one_replaced, slots

ARM = K.iiwa14()
Q = np.array([0.1, 0.5, 0.2, -1.2, 0.3, 0.8, 0.1])
T = ARM.fk(Q)
T2 = ARM.fk(Q + 0.05)
ODD = odd_values(T, np.stack([T, T2]))
FA = ARM.feasible_arm_angles(np.stack([T, T2]))
INTERVALS = FA.intervals(0, 0)
IK = ARM.ik(T, 0.1)
MODEL = {k: getattr(ARM, k) for k in ("d1", "d3", "d4", "d5", "d7", "lower", "upper", "max_velocity", "max_acceleration", "max_jerk",
                                     "joint_sign", "joint_offset", "base", "tool", "name", "joint_names", "approximation")}
MODEL["joint_center"] = np.zeros(7)
WIDE = ARM.with_(lower=np.r_[ARM.lower[:6], -2 * np.pi], upper=np.r_[ARM.upper[:6], 2 * np.pi])

#: (name, callable, args, kwargs, elementwise: NaN with NumPy's warning for non-finite entries)
CASES = [
    ("fk", ARM.fk, (Q,), {}, False),
    ("ik", ARM.ik, (T, 0.1), {"reference": "auto"}, False),
    ("ik_branch", ARM.ik_branch, (T, 0.1, 0), {"reference": "z"}, False),
    ("arm_angle", ARM.arm_angle, (Q,), {"reference": "auto"}, False),
    ("dual_arm_angle", ARM.dual_arm_angle, (Q,), {}, False),
    ("branch", ARM.branch, (Q,), {}, False),
    ("within_limits", ARM.within_limits, (Q,), {"margin": 0.0}, False),
    ("feasible_arm_angles", ARM.feasible_arm_angles, (T,), {"reference": "auto", "margin": 0.0, "method": "auto",
                                                            "keep_out": None, "link_radius": None, "min_sine": 0.0}, False),
    ("jacobian", ARM.jacobian, (Q,), {}, False),
    ("sew", ARM.sew, (Q,), {}, False),
    ("self_motion_derivative", ARM.self_motion_derivative, (T, 0.1), {"reference": "auto", "order": 1}, False),
    ("reference_attitude", ARM.reference_attitude, (T,), {"reference": "auto"}, False),
    ("reference_offset", ARM.reference_offset, (T,), {}, False),
    ("flange_pose", ARM.flange_pose, (T,), {}, False),
    ("tcp_pose", ARM.tcp_pose, (T,), {}, False),
    ("to_chain", ARM.to_chain, (Q,), {}, True),
    ("from_chain", ARM.from_chain, (Q,), {}, True),
    ("wrap_joints", WIDE.wrap_joints, (Q,), {}, True),
    ("centred_at", WIDE.centred_at, (Q + np.r_[np.zeros(6), 3.0],), {}, False),
    ("joint_label", ARM.joint_label, (0,), {}, False),
    ("with_", ARM.with_, (), {"tool": np.eye(4), "base": np.eye(4)}, False),
    ("SRSArm", K.SRSArm, (), MODEL, False),
    ("arm_from_description", K.arm_from_description, (K.arm_description(ARM),), {}, False),
    ("preset", K.preset, ("iiwa14",), {}, False),
    ("from_urdf", K.from_urdf, ("/nonexistent/robot.urdf",), {"base_link": None, "tip_link": None, "tolerance": 1e-6,
                                                               "max_velocity": None, "name": None, "seed": 0}, False),
    ("kuka_redundancy", K.kuka_redundancy, (ARM, Q), {}, False),
    ("branch_index", K.branch_index, ((1, 1, 1),), {}, False),
    ("branch_name", K.branch_name, ((1, 1, 1),), {}, False),
    ("short_branch_names", K.short_branch_names, ((1, 1, 1),), {}, False),
    ("rotation_about", K.rotation_about, ([0.0, 0.0, 1.0], 0.1), {}, False),
    ("nearest_pose", K.nearest_pose, (T,), {}, False),
    ("wrap_angle", K.wrap_angle, (0.1,), {}, True),
    ("FeasibleArmAngles.contains", FA.contains, (0.1,), {}, False),
    ("FeasibleArmAngles.interval_containing", FA.interval_containing, (0.1,), {}, False),
    ("FeasibleArmAngles.intervals", FA.intervals, (0,), {"branch": 0}, False),
    ("FeasibleArmAngles.runs", FA.runs, (), {"max_runs": 6}, False),
    ("ArmAngleIntervals.contains", INTERVALS.contains, (0.1,), {}, False),
    ("ArmAngleIntervals.interval_containing", INTERVALS.interval_containing, (0.1,), {}, False),
    ("IKResult.solution", IK.solution, ((1, 1, 1),), {}, False),
    ("arm_differences", K.arm_differences, (ARM, K.iiwa7()), {"tolerance": 1e-12}, False),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_every_argument_meets_odd_values_with_a_typed_error(case):
    name, fn, args, kwargs, elementwise = case
    found = failures(fn, args, kwargs, ODD, nan_ok=elementwise)
    assert not found, f"{name}: " + "; ".join(f"argument {a} = {v}: {what}" for a, v, what in found)


@settings(max_examples=examples(60))
@given(st.sampled_from(CASES), st.data())
def test_random_junk_in_any_argument_gives_a_typed_error(case, data):
    name, fn, args, kwargs, elementwise = case
    slot = data.draw(st.sampled_from(slots(args, kwargs)), label="argument")
    what = one_replaced(fn, args, kwargs, slot, data.draw(junk(), label="value"), nan_ok=elementwise)
    assert not what, f"{name}, argument {slot}: {what}"


def test_the_checks_name_the_argument_and_the_problem():
    with pytest.raises(K.InvalidArgumentError, match="axis must be a unit vector, got one of length 2"):
        K.rotation_about([0.0, 0.0, 2.0], 0.1)  # (it had rotated by twice the angle)
    with pytest.raises(K.ShapeError, match="angle must be real numbers"):
        K.wrap_angle(np.array([1j]))  # (the imaginary part had been dropped)
    with pytest.raises(K.InvalidArgumentError, match=r"j must lie in \[0, 6\], got 7"):
        ARM.joint_label(7)
    with pytest.raises(K.ShapeError, match=r"q must have shape \(\.\.\., 7\)"):
        ARM.to_chain(np.zeros(6))
    with pytest.raises(K.InvalidModelError, match="joint_offset of joint 1"):
        K.SRSArm(**{**MODEL, "joint_offset": np.r_[1e308, np.zeros(6)]})


def test_a_margin_wider_than_every_joint_leaves_no_arm_angle():
    fa = ARM.feasible_arm_angles(T, margin=1e308)  # (had overflowed converting an infinite arc end)
    assert np.all(fa.measure() == 0)
