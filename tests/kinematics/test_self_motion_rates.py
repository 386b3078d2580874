"""dq/dpsi from the joint axes (self_motion_rates) equals the sinusoid derivatives of IK."""

import numpy as np
import pytest

from kinematics import branch_index, iiwa14, paper_arm
from kinematics.self_motion import self_motion_rates


@pytest.mark.parametrize("arm", [iiwa14(), paper_arm(), paper_arm(d4=0.12)], ids=["iiwa14", "paper", "offset"])
@pytest.mark.parametrize("reference", ["z", "x"])
def test_rates_match_sinusoid_derivatives(arm, reference):
    rng = np.random.default_rng(1)
    q = rng.uniform(np.maximum(arm.lower, -3), np.minimum(arm.upper, 3), (300, 7))
    poses = arm.fk(q)
    d = arm.self_motion_derivative(poses, arm.arm_angle(q, reference), reference)
    rows = np.array([branch_index(b) for b in arm.branch(q)])
    expected = d[np.arange(len(q)), rows]
    got = self_motion_rates(arm, q)
    scale = 1.0 + np.abs(expected)
    assert np.max(np.abs(got - expected) / scale) < 1e-7
