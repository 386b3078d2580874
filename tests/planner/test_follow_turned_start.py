"""A start singular at the shoulder or the wrist only (issue 14): where the path cannot leave
q0's split of the coupled pair without a jump (the one direction that continues it leaves the
corridor, or runs into a jump later), the pair first turns along its null direction with the
TCP held to the split of another leaving direction, then the path is followed from there. At
both, where no turn of one pair plans, both pairs turn.

These seeded lines were refused before ("joint q3 jumps ... between samples 0 and 1"), while
the same path plans from the same pose with the pair split otherwise.
"""

import numpy as np
import pytest

from kinematics.ik.singular import PAIRS
from kinematics.numerical import greedy_follow
from planner import follow_path, time_parameterize
from planner.follow.reconfigure import MAX_TURNED, TURN_APART, start_motion_note, turned_starts

from .test_follow_from_q0 import ARM, FOUND_BY, _check, _singular_start

CASES = [((1,), 41), ((1,), 39), ((5,), 53), ((5,), 3)]


@pytest.mark.parametrize("joints, seed", CASES, ids=["q2-held", "q2-greedy", "q6-held", "q6-held-b"])
def test_a_start_singular_at_one_pair_turns_it_first(joints, seed):
    """``start_motion`` is [q0, q0*] with only the singular pair turned and the TCP the same;
    the path starts at q0* and leaves it continuously; the trajectory starts at q0 exactly,
    holds the TCP while the pair turns, and keeps every rate within its limit (finite
    differences). The greedy numerical follower cannot follow the line from q0."""
    q0, path = _singular_start(joints, seed)
    jp = follow_path(ARM, path, q0=q0)
    assert jp.start_motion is not None and np.array_equal(jp.start_motion[0], q0)
    assert FOUND_BY.fullmatch(jp.found_by) and jp.found_by.startswith(f"{'shoulder' if joints == (1,) else 'wrist'} pair turned first, ")
    q_star = jp.start_motion[1]
    _check(jp, q_star)
    assert jp.start_slope is not None  # q0* is still singular: the path leaves it by its split
    a, b, mid = PAIRS["shoulder" if joints == (1,) else "wrist"]
    assert np.flatnonzero(q_star != q0).tolist() == [a, b] and q_star[mid] == 0.0
    assert np.abs(ARM.fk(q_star) - ARM.fk(q0)).max() < 1e-12
    inside = jp.configuration_at(ARM, np.array([1e-9, 1e-6]) * jp.s[1])
    assert np.abs(inside - q_star).max() < 1e-4
    tr = time_parameterize(ARM, jp)
    assert np.array_equal(tr.q[0], q0)
    before = np.flatnonzero(tr.s == tr.s[0])
    assert np.abs(ARM.fk(tr.q[before]) - ARM.fk(q0)).max() < 1e-12
    assert np.array_equal(tr.q[before[-1]], q_star)
    for k, lim in enumerate((ARM.max_velocity, ARM.max_acceleration, ARM.max_jerk), start=1):
        assert np.all(np.abs(np.diff(tr.q, k, axis=0)) / tr.dt**k <= lim * (1 + 1e-9))
    assert not greedy_follow(ARM, path.poses, q0, max_joint_step=0.2, margin=0.01).ok
    note = start_motion_note(ARM, jp.start_motion, 1.0)
    assert note.startswith(f"q0 is singular at the {'shoulder' if joints == (1,) else 'wrist'}: ")
    assert f"q{a + 1} by" in note and f"q{b + 1} by" in note and "q2 = q6 = 0" not in note


def test_the_turned_starts_hold_the_pose_and_are_apart():
    """Each candidate turns only the pair, keeps the pose, lies inside the limits, and the
    turns are at least TURN_APART from each other and from q0's own split, smallest first."""
    for joints, seed in CASES:
        q0, path = _singular_start(joints, seed)
        starts = turned_starts(ARM, path, q0, False, 0.05)
        a = PAIRS["shoulder" if joints == (1,) else "wrist"][0]
        turns = np.array([ARM.joint_sign[a] * (q[a] - q0[a]) for q in starts])
        assert 1 <= len(starts) <= MAX_TURNED
        assert np.all(np.diff(np.abs(turns)) >= 0)
        gaps = np.abs(np.subtract.outer(np.append(turns, 0.0), np.append(turns, 0.0)))
        assert gaps[~np.eye(len(turns) + 1, dtype=bool)].min() >= TURN_APART
        for q in starts:
            assert ARM.within_limits(q) and np.abs(ARM.fk(q) - ARM.fk(q0)).max() < 1e-12


@pytest.mark.parametrize("seed", [10, 30])
def test_a_start_singular_at_shoulder_and_wrist_turns_both_pairs_where_one_does_not_plan(seed):
    """q2 = q6 = 0 lines that no turn of one pair let plan (refused before): both pairs turn
    at once, the TCP held throughout (each pair's null motion keeps its joint at 0), then the
    path; the trajectory starts at q0 and keeps every rate within its limit."""
    q0, path = _singular_start((1, 5), seed)
    jp = follow_path(ARM, path, q0=q0)
    assert jp.found_by.startswith("both pairs turned first, ") and FOUND_BY.fullmatch(jp.found_by)
    q_star = jp.start_motion[1]
    _check(jp, q_star)
    assert np.flatnonzero(q_star != q0).tolist() == [0, 2, 4, 6] and q_star[1] == q_star[5] == 0.0
    tr = time_parameterize(ARM, jp)
    before = np.flatnonzero(tr.s == tr.s[0])
    assert np.array_equal(tr.q[0], q0) and np.array_equal(tr.q[before[-1]], q_star)
    assert np.abs(ARM.fk(tr.q[before]) - ARM.fk(q0)).max() < 1e-12
    for k, lim in enumerate((ARM.max_velocity, ARM.max_acceleration, ARM.max_jerk), start=1):
        assert np.all(np.abs(np.diff(tr.q, k, axis=0)) / tr.dt**k <= lim * (1 + 1e-9))
    note = start_motion_note(ARM, jp.start_motion, 1.0)
    assert note.startswith("q0 is singular at the shoulder and the wrist") and all(f"q{j} by" in note for j in (1, 3, 5, 7))


def test_turned_starts_turn_the_singular_pairs_only():
    """None off a singularity; at one pair that pair only; at both, both pairs, the pose held."""
    for joints, moved in (((), None), ((1,), [0, 2]), ((1, 5), [0, 2, 4, 6])):
        q0, path = _singular_start(joints, 10)
        starts = turned_starts(ARM, path, q0, False, 0.05)
        if moved is None:
            assert starts == []
            continue
        assert starts and all(set(np.flatnonzero(q != q0)) <= set(moved) for q in starts)
        assert any(np.flatnonzero(q != q0).tolist() == moved for q in starts)
        assert all(np.abs(ARM.fk(q) - ARM.fk(q0)).max() < 1e-12 for q in starts)
