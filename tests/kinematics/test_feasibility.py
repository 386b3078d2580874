"""Exact feasible arm-angle ranges against dense sampling of IK, on random poses, geometries,
limit sets and margins; interval ends are limits or singular arm angles."""

import zlib

import numpy as np
import pytest

from kinematics import SRSArm, iiwa14, paper_arm
from kinematics.errors import ArmangleError, UnreachablePoseError

N_SAMPLES = 10_000


def _arms():
    rng = np.random.default_rng(42)
    tight_lo = -rng.uniform(0.5, 2.0, 7)
    tight_hi = rng.uniform(0.5, 2.0, 7)
    return {
        "paper": paper_arm(),
        "iiwa14": iiwa14(),
        "no-offset-tight": SRSArm(d1=0.3, d3=0.45, d4=0.0, d5=0.4, d7=0.1, lower=tight_lo, upper=tight_hi),
        "offset-tight-mapped": SRSArm(
            d1=0.2, d3=0.5, d4=0.12, d5=0.45, d7=0.15, lower=tight_lo[::-1], upper=tight_hi[::-1],
            joint_sign=np.array([1, -1, 1, -1, 1, 1, -1.0]), joint_offset=np.array([0, np.pi / 2, 0, np.pi, 0, -np.pi / 2, 0.3]),
        ),
    }


ARMS = _arms()


def _random_poses(arm, n, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(np.maximum(arm.lower, -np.pi), np.minimum(arm.upper, np.pi), (n, 7))
    return arm.fk(q)


@pytest.mark.parametrize("name", list(ARMS))
@pytest.mark.parametrize("margin", [0.0, 0.05])
def test_intervals_match_dense_sampling(name, margin):
    arm = ARMS[name]
    poses = _random_poses(arm, 12, seed=zlib.crc32(name.encode()) % 1000)  # reproducible (hash() is salted)
    fa = arm.feasible_arm_angles(poses, margin=margin)
    psi = np.linspace(-np.pi, np.pi, N_SAMPLES, endpoint=False)
    res = arm.ik(poses[:, None], psi[None, :], "auto")
    sampled = np.all(
        (res.q >= arm.lower + margin) & (res.q <= arm.upper - margin), axis=-1
    )  # (12, N, 8)
    claimed = np.concatenate([fa.contains(chunk[:, None]) for chunk in np.array_split(psi, 10)]).transpose(1, 0, 2)
    # every sampled feasible psi is inside a returned interval, and vice versa
    assert np.array_equal(claimed, sampled)
    # measures agree with the sampling to the sampling resolution
    meas = fa.measure()
    frac = sampled.mean(axis=1) * 2 * np.pi
    assert np.all(np.abs(meas - frac) < 40 * 2 * np.pi / N_SAMPLES)


@pytest.mark.parametrize("name", list(ARMS))
def test_interval_ends_are_limits_or_singular(name):
    arm = ARMS[name]
    poses = _random_poses(arm, 10, seed=7)
    fa = arm.feasible_arm_angles(poses)
    checked = 0
    for i in range(len(poses)):
        for b in range(8):
            iv = fa.intervals(i, b)
            for lo, hi in iv.intervals:
                for end in (lo, hi):
                    if abs(abs(end) - np.pi) < 1e-12 and np.isclose(end, -np.pi if end < 0 else np.pi):
                        # the seam of a wrapped interval is not an end
                        other = np.pi if end < 0 else -np.pi
                        if np.any(np.isclose(iv.intervals, other, atol=1e-12)):
                            continue
                    if np.any(np.abs(iv.singular - end) < 1e-9):
                        continue
                    q = arm.ik(poses[i], end, "auto").q[b]
                    gap = np.min(np.abs(np.concatenate([q - arm.lower, arm.upper - q])))
                    assert gap < 1e-9, (name, i, b, end, gap)
                    checked += 1
    assert checked > 0


def test_every_psi_inside_is_feasible():
    arm = ARMS["offset-tight-mapped"]
    poses = _random_poses(arm, 20, seed=3)
    fa = arm.feasible_arm_angles(poses, margin=0.02)
    rng = np.random.default_rng(0)
    for i in range(len(poses)):
        for b in range(8):
            for lo, hi in fa.intervals(i, b).intervals:
                psi = rng.uniform(lo, hi, 50)
                q = arm.ik(np.broadcast_to(poses[i], (50, 4, 4)), psi, "auto").q[:, b]
                assert np.all(arm.within_limits(q, margin=0.02))


def test_interval_containing_and_helpers():
    arm = iiwa14()
    pose = arm.fk(np.array([0.2, 0.7, -0.3, -1.2, 0.4, 0.9, 0.1]))
    fa = arm.feasible_arm_angles(pose)
    psi0 = arm.arm_angle(np.array([0.2, 0.7, -0.3, -1.2, 0.4, 0.9, 0.1]), "auto")
    ic = fa.interval_containing(psi0)  # (8, 2)
    b = 0
    iv = fa.intervals((), b)
    for b in range(8):
        iv = fa.intervals((), b)
        if iv.contains(psi0):
            lo, hi = ic[b]
            assert lo <= psi0 + 1e-12 and psi0 <= hi + 1e-12 or not np.isfinite(lo)
            assert iv.measure() > 0
        else:
            assert np.all(np.isnan(ic[b]))
    assert fa.contains(psi0).shape == (8,)


def test_angles_broadcast_against_the_pose_batch():
    """(N, B) angles for B poses give (N, B, 8) and (N, B, 8, 2), entry by entry the answer for
    that angle alone (interval_containing raised a raw ValueError for them: deep profile, seed
    20261260)."""
    arm = iiwa14()
    q = np.array([0.2, 0.7, -0.3, -1.2, 0.4, 0.9, 0.1])
    fa = arm.feasible_arm_angles(arm.fk(np.stack([q, q + 0.05])))
    psi = np.array([[0.1, 0.2], [1.0, -2.0], [3.0, 0.5]])
    ic, c = fa.interval_containing(psi), fa.contains(psi)
    assert ic.shape == (3, 2, 8, 2) and c.shape == (3, 2, 8)
    for n, b in np.ndindex(3, 2):
        np.testing.assert_array_equal(ic[n, b], fa.interval_containing(psi[n, b])[b])
        np.testing.assert_array_equal(c[n, b], fa.contains(psi[n, b])[b])


def test_wrapped_interval_through_pi():
    arm = paper_arm(lower=np.full(7, -np.pi), upper=np.full(7, np.pi))
    pose = arm.fk(np.array([0.3, 0.8, 0.2, -1.0, 0.5, 0.7, 0.1]))
    fa = arm.feasible_arm_angles(pose)
    # with no limits every branch is feasible on the whole circle
    assert np.allclose(fa.measure(), 2 * np.pi)
    iv = fa.intervals((), 0)
    assert iv.contains(np.pi) and iv.contains(-np.pi)
    ic = fa.interval_containing(np.pi)
    assert np.all(ic[:, 0] <= -1e300) and np.all(ic[:, 1] >= 1e300)


def test_singular_reference_pose_uses_x():
    arm = iiwa14()
    q = np.array([0.3, 0.0, 0.0, 0.0, 0.4, 0.9, -0.2])  # W on the z0 axis
    fa = arm.feasible_arm_angles(arm.fk(q))
    assert fa.reference == "x"
    psi_x = arm.arm_angle(q, "auto")
    from kinematics import branch_index

    assert fa.contains(psi_x)[branch_index(arm.branch(q))]


def test_degenerate_home_pose_iiwa():
    """q = 0 on the iiwa: shoulder and wrist singular for every psi (coupled joints)."""
    arm = iiwa14()
    pose = arm.fk(np.zeros(7))
    fa = arm.feasible_arm_angles(pose)
    psi = np.linspace(-np.pi, np.pi, 4001, endpoint=False)
    res = arm.ik(np.broadcast_to(pose, (len(psi), 4, 4)), psi, "auto")
    claimed = fa.contains(psi)  # (N, 8): psi broadcasts against the pose's (empty) batch shape
    assert np.array_equal(claimed, res.within_limits)


def test_bad_input():
    arm = iiwa14()
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.0]
    with pytest.raises(UnreachablePoseError):
        arm.feasible_arm_angles(far)
    batch = arm.feasible_arm_angles(np.stack([far, arm.fk(np.full(7, 0.3))]))
    assert batch.measure()[0].max() == 0 and batch.status[0] != 0
    with pytest.raises(ArmangleError, match="margin"):
        arm.feasible_arm_angles(arm.fk(np.full(7, 0.3)), margin=-0.1)
    # a margin that empties a joint's range empties every branch
    assert arm.feasible_arm_angles(arm.fk(np.full(7, 0.3)), margin=2.5).measure().max() == 0
