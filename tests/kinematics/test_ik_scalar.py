"""The single-pose fast path agrees with the batch path (same method, two implementations)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from kinematics import iiwa14, paper_arm

from ..helpers import angle_diff, pose_error
from ..strategies import arms, chain_angles


@pytest.mark.parametrize("reference", ["z", "x", "auto"])
@given(arm=arms(), theta=chain_angles(), psi=st.floats(-np.pi, np.pi))
def test_single_equals_batch(reference, arm, theta, psi):
    pose = arm.fk(arm.from_chain(theta))
    batch = arm.ik(pose[None], np.array([psi]), reference)  # a batch reports, never raises
    if not batch.valid[0].all():
        with pytest.raises(ValueError):
            arm.ik(pose, psi, reference)
        return
    single = arm.ik(pose, psi, reference)
    # identical up to rounding, amplified only near a singular joint (eps / |sin theta|)
    sines = np.abs(np.sin(arm.to_chain(batch.q[0])[:, [1, 3, 5]])).min()
    if sines > 1e-6:
        assert np.max(angle_diff(single.q, batch.q[0])) < 1e-9
    dp, dr = pose_error(arm.fk(single.q), np.broadcast_to(pose, (8, 4, 4)))
    assert dp < 1e-10 and dr < 1e-10
    assert single.reference == batch.reference[0]
    np.testing.assert_array_equal(single.within_limits, arm.within_limits(single.q))


@pytest.mark.parametrize("theta", [
    [0.7, 0.0, -0.4, -1.1, 0.3, 0.0, 1.2],
    [0.7, np.pi, -0.4, 0.0, 0.3, np.pi, 1.2],
    [0.3, 1.0, 0.2, np.pi, 0.4, 0.9, -0.2],
])
def test_single_equals_batch_singular(theta):
    arm = paper_arm(d4=0.0, d5=0.6)
    pose = arm.fk(np.array(theta))
    for psi in (-1.0, 0.0, 2.0):
        np.testing.assert_allclose(arm.ik(pose, psi).q, arm.ik(pose[None], [psi]).q[0], atol=1e-12)


def test_single_with_base_and_tool():
    base = np.eye(4)
    base[:3, 3] = [0.2, 0.1, -0.3]
    tool = np.eye(4)
    tool[:3, 3] = [0.0, 0.0, 0.15]
    arm = iiwa14(base=base, tool=tool)
    pose = arm.fk(np.array([0.2, -0.6, 0.4, 1.2, -0.3, 0.7, 0.5]))
    np.testing.assert_allclose(arm.ik(pose, 0.4).q, arm.ik(pose[None], [0.4]).q[0], atol=1e-12)


@given(q=st.lists(st.floats(-3.0, 3.0), min_size=7, max_size=7), psi=st.floats(-np.pi, np.pi))
def test_single_limit_flags_match_batch(q, psi):
    """The fast path maps to robot values and tests limits per triple; it must agree row by row."""
    arm = iiwa14()
    pose = arm.fk(np.array(q))
    batch = arm.ik(pose[None], np.array([psi]))
    if not batch.valid[0].all():
        return
    single = arm.ik(pose, psi)
    np.testing.assert_array_equal(single.within_limits, arm.within_limits(single.q))
    np.testing.assert_array_equal(batch.within_limits[0], arm.within_limits(batch.q[0]))
    # equal as angles (a value within rounding of +-pi may come out as pi in one path and -pi + eps in the other)
    assert np.max(angle_diff(single.q, batch.q[0])) < 1e-9 or np.abs(np.sin(arm.to_chain(single.q)[:, [1, 5]])).min() < 1e-6
