"""The damped least squares baseline (kinematics.numerical): one pose, and a path from q0."""

import numpy as np
import pytest

from kinematics import InvalidArgumentError, iiwa14
from kinematics.numerical import dls_ik, greedy_follow

from ..helpers import line_end

ARM = iiwa14()


def _line(seed, q2=None, q6=None):
    """q0 (7,) and the poses (N, 4, 4) of a seeded straight line from fk(q0) (0.1-0.3 m,
    10-60 degrees; 5 mm / 0.5 degree steps), with q2 and q6 set where given."""
    from planner import CartesianPath

    rng = np.random.default_rng(seed)
    q0 = rng.uniform(0.8 * ARM.lower, 0.8 * ARM.upper)
    q0[1] = q0[1] if q2 is None else q2
    q0[5] = q0[5] if q6 is None else q6
    T1 = line_end(ARM, q0, rng)
    return q0, CartesianPath.from_poses(np.stack([ARM.fk(q0), T1]), rotation_step=np.deg2rad(0.5)).poses


def test_dls_ik_reaches_a_nearby_pose_and_one_beyond_ninety_degrees():
    q0 = np.array([0.3, 0.5, -0.2, -1.2, 0.4, 0.9, -0.3])
    for dq in (0.05, 0.6):
        target = ARM.fk(q0 + dq)
        q, _, ok = dls_ik(ARM, target, q0, max_iter=200)
        assert ok and np.abs(ARM.fk(q) - target).max() < 1e-10


def test_greedy_follow_follows_a_line_from_q0():
    q0, poses = _line(0)
    res = greedy_follow(ARM, poses, q0)
    assert res.ok and res.reason == "" and np.array_equal(res.q[0], q0)
    assert np.abs(ARM.fk(res.q) - poses).max() < 1e-9


def test_a_branch_change_without_a_pass_through_the_singular_point_is_not_a_success():
    """Near a singular wrist (q6 = 0.0053) the greedy steps from one wrist branch to the other
    with small steps at the samples, but between them no pose of the path is singular: the
    continuous motion swings q5/q7 instead (seen by the continuation between the samples)."""
    q0, poses = _line(302576411, -0.0001, 0.005304510481657134)
    loose = greedy_follow(ARM, poses, q0, margin=0.01, levels=None)
    strict = greedy_follow(ARM, poses, q0, margin=0.01)
    assert loose.ok
    assert not strict.ok and "without a continuous pass" in strict.reason


def test_greedy_follow_validates_its_arguments():
    with pytest.raises(InvalidArgumentError, match="poses must be"):
        greedy_follow(ARM, np.eye(4), np.zeros(7))


@pytest.mark.parametrize("kw, name", [({"max_joint_step": 0.0}, "max_joint_step"), ({"margin": -1.0}, "margin"),
                                      ({"levels": 0}, "levels"), ({"damping": float("nan")}, "damping"),
                                      ({"max_iter": True}, "max_iter"), ({"tol": "small"}, "tol")])
def test_greedy_follow_names_a_bad_option(kw, name):
    q0, poses = _line(0)
    with pytest.raises(InvalidArgumentError) as err:
        greedy_follow(ARM, poses[:3], q0, **kw)
    assert err.value.argument == name
