"""The single-pose fast path of the feasible arm angles agrees with the batch path, and with
dense sampling of IK (same sets, two implementations: events vs parities)."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from kinematics import SRSArm, iiwa14

from ..helpers import examples
from ..strategies import arms, chain_angles
from .test_feasibility import ARMS, _random_poses


def _canonical(lo, hi):
    """Runs (..., R) with a start within 1e-9 of +pi moved to -pi (a critical angle on the seam
    may round to either side of it, deep profile seed 20261250), re-sorted by their starts."""
    seam = lo > np.pi - 1e-9
    lo, hi = np.where(seam, lo - 2 * np.pi, lo), np.where(seam, hi - 2 * np.pi, hi)
    order = np.argsort(np.nan_to_num(lo, nan=np.inf), axis=-1)
    return np.take_along_axis(lo, order, -1), np.take_along_axis(hi, order, -1)


def _same_runs(a, b):
    """Two (lo, hi) run arrays describe the same sets (to 1e-9 rad)."""
    for x, y in zip(_canonical(*a), _canonical(*b)):
        np.testing.assert_allclose(np.nan_to_num(x, nan=9.0), np.nan_to_num(y, nan=9.0), atol=1e-9)


def _same_sets(single, batch_row):
    """Both results describe the same feasible set: equal merged runs for every branch."""
    _same_runs(single.runs(), batch_row)


@pytest.mark.parametrize("name", list(ARMS))
@pytest.mark.parametrize("margin", [0.0, 0.05, "per-joint"])
def test_single_equals_batch(name, margin):
    arm = ARMS[name]
    if margin == "per-joint":
        margin = np.linspace(0.0, 0.2, 7)
    poses = _random_poses(arm, 40, seed=3)
    lo_b, hi_b = arm.feasible_arm_angles(poses, margin=margin).runs()
    used_fast = 0
    for i, pose in enumerate(poses):
        single = arm.feasible_arm_angles(pose, margin=margin)
        used_fast += single.method == "scalar"
        assert single.points.shape[0] == 8 and single.status == 0
        _same_sets(single, (lo_b[i], hi_b[i]))
    assert used_fast >= 30  # random poses are clean: the fast path decides almost all


@settings(max_examples=examples(60), deadline=None)
@given(arm=arms(), theta=chain_angles(), width=st.floats(0.3, 3.0), seed=st.integers(0, 2**16))
def test_single_equals_batch_random_geometry(arm, theta, width, seed):
    rng = np.random.default_rng(seed)
    lo = -rng.uniform(0.2, width, 7)
    arm = arm.with_(lower=lo, upper=lo + rng.uniform(0.3, 2 * width, 7))
    pose = arm.fk(arm.from_chain(theta))
    batch = arm.feasible_arm_angles(pose[None])
    if batch.status[0] != 0:
        return
    lo_b, hi_b = batch.runs()
    _same_sets(arm.feasible_arm_angles(pose), (lo_b[0], hi_b[0]))


def test_single_against_dense_sampling():
    arm = iiwa14()
    psi = np.linspace(-np.pi, np.pi, 10_000, endpoint=False)
    for pose in _random_poses(arm, 5, seed=11):
        fa = arm.feasible_arm_angles(pose, margin=0.02)
        res = arm.ik(np.broadcast_to(pose, (len(psi), 4, 4)), psi, "auto")
        sampled = np.all((res.q >= arm.lower + 0.02) & (res.q <= arm.upper - 0.02), axis=-1)  # (N, 8)
        claimed = fa.contains(psi)  # (N, 8)
        assert np.array_equal(claimed, sampled)


def test_unclean_poses_fall_back_to_the_parity_method():
    arm = iiwa14()
    home = arm.fk(np.zeros(7))  # shoulder and wrist singular for every psi (coupled joints)
    single = arm.feasible_arm_angles(home)
    assert single.method == "parity"
    lo_b, hi_b = arm.feasible_arm_angles(home[None]).runs()
    _same_sets(single, (lo_b[0], hi_b[0]))


@settings(max_examples=examples(40), deadline=None)
@given(arm=arms(), seed=st.integers(0, 2**16), margin=st.floats(0.0, 0.3))
@example(arm=SRSArm(d1=0.0, d3=1.0, d4=0.0, d5=0.5, d7=0.0, joint_sign=-np.ones(7), joint_offset=np.zeros(7),
                    lower=np.full(7, -np.pi), upper=np.full(7, np.pi)), seed=38218, margin=0.0)  # a run on the seam
def test_event_batch_equals_parity_method(arm, seed, margin):
    """The batch event path (most poses) and the parity path (the fallback) describe the same sets."""
    rng = np.random.default_rng(seed)
    lo = -rng.uniform(0.3, 3.0, 7)
    arm = arm.with_(lower=lo, upper=lo + rng.uniform(0.5, 5.0, 7))
    poses = arm.fk(rng.uniform(-np.pi, np.pi, (20, 7)))
    events = arm.feasible_arm_angles(poses, margin=margin, method="events")
    parity = arm.feasible_arm_angles(poses, margin=margin, method="parity")
    assert np.all(parity.method == "parity")
    _same_runs(events.runs(), parity.runs())
