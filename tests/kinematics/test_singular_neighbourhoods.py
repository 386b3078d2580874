"""The arm angles away from the shoulder and wrist singularities (``min_sine`` of
``SRSArm.feasible_arm_angles``): exact against IK on a fine grid of arm angles, and the rate
bound that makes them worth keeping to."""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from kinematics import InvalidArgumentError, UnreachablePoseError, iiwa14, paper_arm

from ..strategies import arms, chain_angles

#: Arm angles of the grid checked per pose.
GRID = 1440


def _grid_truth(arm, T, reference, min_sine, margin=0.0):
    """(psi (G,), inside (G, 8), decided (G, 8)): IK at every grid angle says which are inside
    the limits (less ``margin``) with |sin theta2|, |sin theta6| >= min_sine; ``decided``
    leaves out the angles within 1e-7 of a boundary (where rounding may go either way)."""
    psi = np.linspace(-np.pi, np.pi, GRID, endpoint=False) + 1e-5
    q = arm.ik(np.broadcast_to(T, (GRID, 4, 4)), psi, reference).q  # (G, 8, 7)
    sines = np.abs(np.sin(arm.to_chain(q)[..., [1, 5]]))
    inside = np.all(sines >= min_sine, axis=-1) & arm.within_limits(q, margin)
    near = np.any(np.abs(sines - min_sine) < 1e-7, axis=-1)
    near |= np.any((np.abs(q - arm.lower - margin) < 1e-7) | (np.abs(q - arm.upper + margin) < 1e-7), axis=-1)
    return psi, inside, ~near & np.all(np.isfinite(q), axis=-1)


@given(arm=arms(), theta=chain_angles(), min_sine=st.floats(0.01, 0.6))
def test_the_set_is_the_arm_angles_ik_puts_away_from_the_singularities(arm, theta, min_sine):
    T = arm.fk(arm.from_chain(theta))
    try:
        fa = arm.feasible_arm_angles(T, "auto", min_sine=min_sine)
    except UnreachablePoseError:  # the wrist centre on the shoulder (d3 = d5, theta4 = pi; deep profile, seed 20261251)
        assume(False)
    psi, inside, decided = _grid_truth(arm, T, str(fa.reference), min_sine)
    assert np.array_equal(fa.contains(psi)[decided], inside[decided])


@pytest.mark.parametrize("make", [iiwa14, paper_arm], ids=["iiwa14", "offset elbow"])
def test_with_joint_limits_the_set_is_their_intersection(make):
    arm = make()
    rng = np.random.default_rng(5)
    for t in range(60):
        q = rng.uniform(0.9 * arm.lower, 0.9 * arm.upper)
        q[[1, 5][t % 2]] = rng.normal(0.0, 0.1)  # often near a singularity
        T = arm.fk(q)
        fa = arm.feasible_arm_angles(T, "auto", margin=0.01, min_sine=0.2)
        psi, inside, decided = _grid_truth(arm, T, str(fa.reference), 0.2, margin=0.01)
        got = fa.contains(psi)
        assert np.array_equal(got[decided], inside[decided])
        assert not np.any(got & ~arm.feasible_arm_angles(T, "auto", margin=0.01).contains(psi))  # a subset


def test_outside_the_neighbourhoods_no_joint_turns_faster_than_one_over_min_sine():
    arm = iiwa14()
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(40):
        q = rng.uniform(arm.lower, arm.upper)
        q[1] = rng.normal(0.0, 0.2)
        T = arm.fk(q)
        fa = arm.feasible_arm_angles(T, "z", min_sine=0.1)
        psi = np.linspace(-np.pi, np.pi, 720, endpoint=False)
        rates = arm.self_motion_derivative(np.broadcast_to(T, (len(psi), 4, 4)), psi, "z")  # (G, 8, 7)
        kept = fa.contains(psi)
        worst = max(worst, float(np.nanmax(np.where(kept[..., None], np.abs(rates[..., [0, 2, 4, 6]]), 0.0))))
    assert worst <= 1.0 / 0.1 + 1e-6


def test_a_pose_singular_at_every_arm_angle_keeps_none():
    arm = iiwa14()
    q = np.array([0.3, 0.0, -0.2, 0.0, 0.4, 0.8, 0.1])  # q2 = q4 = 0: the shoulder is singular whatever psi
    fa = arm.feasible_arm_angles(arm.fk(q), "auto", min_sine=0.05)
    assert np.all(fa.measure() == 0.0)
    assert np.any(arm.feasible_arm_angles(arm.fk(q), "auto").measure() > 0.0)


def test_zero_keeps_the_feasible_set_and_bad_values_are_refused():
    arm = iiwa14()
    T = arm.fk(np.array([0.3, 0.5, -0.2, -1.0, 0.4, 0.8, 0.1]))
    a, b = arm.feasible_arm_angles(T), arm.feasible_arm_angles(T, min_sine=0.0)
    assert np.array_equal(a.points, b.points, equal_nan=True) and np.array_equal(a.feasible, b.feasible)
    for bad in (-0.1, 1.0, float("nan"), "0.2", True):
        with pytest.raises(InvalidArgumentError, match="min_sine"):
            arm.feasible_arm_angles(T, min_sine=bad)
