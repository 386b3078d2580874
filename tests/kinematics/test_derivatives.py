"""dq/dpsi against central differences of IK; the Jacobian against differences of FK."""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from kinematics import iiwa14, paper_arm, wrap_angle

from ..strategies import arms, chain_angles


@given(arm=arms(), theta=chain_angles(), psi=st.floats(-3.0, 3.0))
def test_dq_dpsi_matches_finite_differences(arm, theta, psi):
    pose = arm.fk(arm.from_chain(theta))
    try:
        res = arm.ik(pose, psi)
    except ValueError:
        assume(False)
    sines = np.abs(np.sin(arm.to_chain(res.q)[:, [1, 5]]))
    assume(sines.min() > 1e-2)
    h = 1e-6
    d1, d2 = (arm.self_motion_derivative(pose, psi, order=k) for k in (1, 2))
    fd = wrap_angle(arm.ik(pose, psi + h).q - arm.ik(pose, psi - h).q) / (2 * h)
    scale = 1 + np.abs(d1)
    assert np.all(np.abs(d1 - fd) / scale < 1e-5)
    h2 = 1e-4
    fd2 = wrap_angle(arm.ik(pose, psi + h2).q - 2 * res.q + arm.ik(pose, psi - h2).q) / h2**2
    assert np.all(np.abs(d2 - fd2) / (1 + np.abs(d2)) < 1e-3)


def test_dq_dpsi_shapes():
    arm = iiwa14()
    q = np.random.default_rng(0).uniform(arm.lower, arm.upper, (5, 7))
    d = arm.self_motion_derivative(arm.fk(q), np.zeros(5))
    assert d.shape == (5, 8, 7)
    assert np.all(d[..., 3] == 0)


@pytest.mark.parametrize("arm", [iiwa14(), paper_arm()])
def test_jacobian_matches_finite_differences(arm):
    rng = np.random.default_rng(1)
    tool = np.eye(4)
    tool[:3, 3] = [0.01, 0.02, 0.1]
    arm = arm.with_(tool=tool)
    for q in rng.uniform(-2.5, 2.5, (20, 7)):
        J = arm.jacobian(q)
        h = 1e-6
        for j in range(7):
            dq = np.zeros(7)
            dq[j] = h
            Tp, Tm = arm.fk(q + dq), arm.fk(q - dq)
            v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ arm.fk(q)[:3, :3].T
            w = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
            np.testing.assert_allclose(J[:3, j], v, atol=1e-7)
            np.testing.assert_allclose(J[3:, j], w, atol=1e-7)
    assert arm.jacobian(rng.uniform(-1, 1, (3, 4, 7))).shape == (3, 4, 6, 7)
