import numpy as np
import pytest

from kinematics import iiwa7, iiwa14, paper_arm
from kinematics.chain import dh_transform


def _iiwa_urdf_dh(q, d1, d3):
    alpha = np.deg2rad([-90, 90, 90, -90, -90, 90, 0])
    d = [d1, 0.0, d3, 0.0, 0.400, 0.0, 0.126]
    T = np.eye(4)
    for i in range(7):
        T = T @ dh_transform(q[..., i], d[i], alpha[i])
    return T


@pytest.mark.parametrize("factory,d1,d3", [(iiwa14, 0.36, 0.42), (iiwa7, 0.34, 0.40)])
def test_iiwa_preset_matches_urdf_chain(factory, d1, d3):
    arm = factory()
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, (500, 7))
    np.testing.assert_allclose(arm.fk(q), _iiwa_urdf_dh(q, d1, d3), atol=1e-12, rtol=0)


def test_iiwa_zero_is_straight_up():
    arm = iiwa14()
    T = arm.fk(np.zeros(7))
    np.testing.assert_allclose(T[:3, 3], [0, 0, 0.36 + 0.42 + 0.40 + 0.126], atol=1e-12)
    sew = arm.sew(np.zeros(7))
    np.testing.assert_allclose(sew[:, :2], 0, atol=1e-12)


def test_iiwa_limits_and_rates():
    arm = iiwa14()
    np.testing.assert_allclose(np.rad2deg(arm.upper), [170, 120, 170, 120, 170, 120, 175])
    np.testing.assert_allclose(np.rad2deg(arm.max_velocity), [85, 85, 100, 75, 130, 135, 135])
    np.testing.assert_allclose(np.rad2deg(iiwa7().max_velocity), [98, 98, 100, 130, 140, 180, 180])
    assert np.all(arm.max_acceleration > 0) and np.all(arm.max_jerk > arm.max_acceleration)


def test_paper_arm_geometry():
    arm = paper_arm()
    np.testing.assert_allclose(arm.d, [0.3, 0, 0.7, -0.3, 0.7, 0, 0.3])


def test_arm_is_immutable():
    arm = paper_arm()
    from dataclasses import FrozenInstanceError

    with pytest.raises(FrozenInstanceError):
        arm.d3 = 1.0
    with pytest.raises(ValueError):
        arm.upper[0] = 0.0
