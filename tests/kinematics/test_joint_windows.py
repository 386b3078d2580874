"""Joint ranges beyond +-pi and wider than a turn (:mod:`kinematics.joint_windows`): every
joint value reported in its window, and the feasible sets of such arms against dense
sampling of IK, the single-pose, batch-event and parity methods alike."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from kinematics import SRSArm, iiwa14
from kinematics.angles import wrap_about, wrap_about_float, wrap_angle
from kinematics.errors import InvalidArgumentError, NonFiniteError
from kinematics.joint_windows import JOINT_VALUE_BOUND, default_centers

from ..helpers import examples
from ..strategies import arms
from .test_feasibility_scalar import _same_runs

TURN = 2 * np.pi


def _limits(rng, kind):
    """(lower, upper) (7,): ranges narrower than a turn placed anywhere within two turns of 0
    ("shifted"), or 1.05 to 1.9 turns wide ("wide"), or a mix."""
    width = {"shifted": rng.uniform(0.5, 0.95 * TURN, 7), "wide": rng.uniform(1.05 * TURN, 1.9 * TURN, 7),
             "mix": np.where(rng.random(7) < 0.5, rng.uniform(0.5, 0.95 * TURN, 7), rng.uniform(1.05 * TURN, 1.9 * TURN, 7))}[kind]
    lower = rng.uniform(-JOINT_VALUE_BOUND, JOINT_VALUE_BOUND - width)
    return lower, lower + width


def _poses(arm, n, rng):
    q = rng.uniform(*arm.joint_window, (n, 7))
    return arm.fk(q), q


def test_default_windows():
    arm = iiwa14()
    assert np.array_equal(arm.joint_center if arm.joint_center is not None else np.zeros(7), np.zeros(7))
    np.testing.assert_array_equal(arm.joint_window, np.stack([arm.lower, arm.upper]))
    shifted = arm.with_(lower=np.r_[arm.lower[:6], 0.5], upper=np.r_[arm.upper[:6], 3.5])
    assert shifted.joint_window[:, 6].tolist() == [0.5, 3.5]
    assert shifted.from_chain(shifted.to_chain(np.r_[np.zeros(6), 3.4]))[6] == pytest.approx(3.4, abs=1e-14)
    wide = arm.with_(lower=np.r_[arm.lower[:6], -3.5], upper=np.r_[arm.upper[:6], 3.5])
    np.testing.assert_allclose(wide.joint_window[:, 6], [-np.pi, np.pi])
    about = wide.centred_at(np.r_[np.zeros(6), 3.3])
    assert about.joint_center[6] == pytest.approx(3.5 - np.pi) and np.all(about.joint_center[:6] == 0)
    np.testing.assert_allclose(about.joint_window[:, 6], [3.5 - TURN, 3.5])
    assert wide.centred_at(np.zeros(7)) is wide  # nothing to move
    at_lower = wide.centred_at(np.r_[np.zeros(6), -3.5])
    assert at_lower.from_chain(at_lower.to_chain(np.r_[np.zeros(6), -3.5]))[6] == pytest.approx(-3.5, abs=1e-12)
    with pytest.raises(NonFiniteError, match="q contains NaN"):
        wide.centred_at(np.full(7, np.nan))
    with pytest.raises(InvalidArgumentError, match="q must be 7 finite"):
        wide.centred_at(np.zeros((2, 7)))


def test_limits_at_two_turns_as_written_are_taken():
    """(A URDF or a data sheet writes 4 pi as 12.5664; a sum of limits landed an ulp beyond it in
    the deep profile, seed 20261298: both were refused as "degrees given?".)"""
    arm = iiwa14()
    for upper in (12.5664, np.nextafter(JOINT_VALUE_BOUND, 20.0), 720 * np.pi / 180):
        wide = arm.with_(lower=np.r_[arm.lower[:6], -upper], upper=np.r_[arm.upper[:6], upper])
        assert wide.upper[6] == upper and wide.lower[6] == -upper
        q = np.r_[np.zeros(6), 12.5]
        assert wide.centred_at(q).from_chain(wide.centred_at(q).to_chain(q))[6] == pytest.approx(12.5, abs=1e-12)


@given(x=st.floats(-50, 50), c=st.floats(-JOINT_VALUE_BOUND, JOINT_VALUE_BOUND))
def test_wrap_about_is_wrap_angle_moved_to_the_center(x, c):
    y = float(wrap_about(np.array([x]), c)[0])
    assert c - np.pi - 1e-12 < y <= c + np.pi + 1e-12
    assert abs(wrap_angle(np.array([y - x]))[0]) < 1e-9
    assert wrap_about_float(x, c) == pytest.approx(y, abs=1e-12)
    assert wrap_about(np.array([x]), 0.0)[0] == wrap_angle(np.array([x]))[0]  # bit for bit at 0
    assert wrap_about_float(x, 0.0) == wrap_angle(np.array([x]))[0]


@settings(max_examples=examples(40), deadline=None)
@given(arm=arms(), seed=st.integers(0, 2**16), kind=st.sampled_from(["shifted", "wide", "mix"]))
def test_every_joint_value_in_range_is_reported_as_itself(arm, seed, kind):
    """A value inside a range within a turn, and inside a window of a wider range centred at
    it, comes back from FK and IK as itself (not a turn away)."""
    rng = np.random.default_rng(seed)
    arm = arm.with_(lower=(lims := _limits(rng, kind))[0], upper=lims[1])
    q = rng.uniform(arm.lower, arm.upper, 7)
    arm = arm.centred_at(q)
    assert np.all((arm.joint_window[0] <= q) & (q <= arm.joint_window[1]))
    np.testing.assert_allclose(arm.from_chain(arm.to_chain(q)), q, atol=1e-12)
    res = arm.ik(arm.fk(q), arm.arm_angle(q, "z"), "z")
    best = np.argmin(np.abs(res.q - q).max(axis=-1))
    np.testing.assert_allclose(res.q[best], q, atol=1e-7)
    assert res.within_limits[best]
    c = default_centers(arm.lower, arm.upper) if arm.joint_center is None else arm.joint_center
    assert np.all(np.abs(res.q - c) <= np.pi + 1e-9)  # every solution in the windows


ARMS = {
    "shifted": SRSArm(d1=0.3, d3=0.45, d4=0.0, d5=0.4, d7=0.1, lower=np.array([0.5, -5.0, 2.0, -3.0, 3.3, -1.0, -7.0]),
                      upper=np.array([3.5, -1.5, 7.0, 0.2, 8.0, 4.0, -2.5])),
    "wide": SRSArm(d1=0.2, d3=0.5, d4=0.12, d5=0.45, d7=0.15, lower=np.array([-3.5, -2.0, -7.0, -2.5, -4.0, -2.0, -2 * np.pi]),
                   upper=np.array([3.5, 2.0, 1.0, 2.5, 6.0, 2.0, 2 * np.pi]),
                   joint_sign=np.array([1, -1, 1, -1, 1, 1, -1.0]), joint_offset=np.array([0, np.pi / 2, 0, np.pi, 0, -np.pi / 2, 0.3])),
}
ARMS["wide, centred"] = ARMS["wide"].centred_at(np.array([3.2, 0.5, -6.5, 1.0, 5.5, 0.5, 5.0]))


@pytest.mark.parametrize("name", list(ARMS))
@pytest.mark.parametrize("margin", [0.0, 0.05])
def test_feasible_sets_match_dense_sampling(name, margin):
    arm = ARMS[name]
    poses, _ = _poses(arm, 10, np.random.default_rng(7))
    fa = arm.feasible_arm_angles(poses, margin=margin)
    psi = np.linspace(-np.pi, np.pi, 6000, endpoint=False)
    res = arm.ik(poses[:, None], psi[None, :], "auto")
    lo, hi = arm.joint_window
    sampled = np.all((res.q >= lo + margin) & (res.q <= hi - margin), axis=-1)  # (10, N, 8)
    claimed = np.concatenate([fa.contains(chunk[:, None]) for chunk in np.array_split(psi, 6)]).transpose(1, 0, 2)
    assert np.array_equal(claimed, sampled)
    assert sampled.mean() > 0.05  # (the poses are the arm's own: the sets are not empty)
    for i, pose in enumerate(poses):  # the single-pose path says the same
        single = arm.feasible_arm_angles(pose, margin=margin)
        _same_runs(single.runs(), tuple(r[i] for r in fa.runs()))


#: The deep profile's seed 20261300: wide ranges with no margin, whose window's length rounds
#: below 2 pi (the single-pose method found four branches of a pose empty, the batch methods
#: the full circle).
_NO_MARGIN_WIDE = SRSArm(d1=0.0, d3=0.5686600586347099, d4=0.333984375, d5=0.625, d7=0.0, lower=np.full(7, -np.pi),
                         upper=np.full(7, np.pi), max_velocity=np.full(7, 1.5), max_acceleration=np.full(7, 6.0),
                         max_jerk=np.full(7, 60.0), joint_sign=np.array([-1.0, 1.0, 1.0, -1.0, -1.0, -1.0, -1.0]),
                         joint_offset=np.array([0.0, -np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0, 0.0, 0.0]))


#: The deep profile's seed 20261304: every joint wider than a turn, a margin of 1e-12: each
#: window's arc is within FULL_SLACK of a turn, the full circle for the event method, while the
#: parity method cut the circle at the roots of each joint's bounds (gaps of ~1e-12 rad).
_TINY_MARGIN_WIDE = SRSArm(d1=0.0, d3=1.0, d4=-0.25, d5=1.0, d7=0.0, lower=np.full(7, -np.pi), upper=np.full(7, np.pi),
                           joint_sign=-np.ones(7), joint_offset=np.zeros(7))


@settings(max_examples=examples(40), deadline=None)
@given(arm=arms(), seed=st.integers(0, 2**16), margin=st.floats(0.0, 0.3), kind=st.sampled_from(["shifted", "wide", "mix"]))
@example(arm=_NO_MARGIN_WIDE, seed=3454, margin=0.0, kind="wide")
@example(arm=_TINY_MARGIN_WIDE, seed=0, margin=1e-12, kind="wide")
def test_the_three_methods_agree_on_shifted_and_wide_ranges(arm, seed, margin, kind):
    rng = np.random.default_rng(seed)
    lower, upper = _limits(rng, kind)
    arm = arm.with_(lower=lower, upper=upper)
    arm = arm.centred_at(rng.uniform(lower, upper))
    poses, _ = _poses(arm, 12, rng)
    events = arm.feasible_arm_angles(poses, margin=margin, method="events")
    parity = arm.feasible_arm_angles(poses, margin=margin, method="parity")
    _same_runs(events.runs(), parity.runs())
    for i in range(3):
        single = arm.feasible_arm_angles(poses[i], margin=margin)
        if single.status == 0:
            _same_runs(single.runs(), tuple(r[i] for r in parity.runs()))
