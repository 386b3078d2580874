"""A start configuration singular at the shoulder and at the wrist at once (q2 = q6 = 0 with
q0, as in the iiwa's upright poses): the turn of one coupled pair, the TCP held, before the path.

As a path leaves a singular q0, the limit of the joints (s -> 0+) depends on the direction
``d chi / ds`` by which the arm angle leaves (:func:`planner.follow.start.leaving_slope`): one
direction continues q0's split of the shoulder pair (q1, q3), another its split of the wrist
pair (q5, q7), and in general no direction continues both, so no path leaves q0 without a
jump. But at q2 = 0 the axes of joints 1 and 3 line up (at q6 = 0 those of 5 and 7): the pair
can turn along its null direction with every link beyond it, and the TCP, held
(:func:`kinematics.ik.singular.turn_pair`). So a continuous motion exists: first turn one pair
to the split that the direction continuing the other pair ends in, then follow the path from
that configuration q0*. :func:`reconfigured_starts` finds the q0* (for each branch q0 lies on
and each pair kept: the direction that continues the kept pair, refined as in
:func:`~planner.follow.start.leaving_slope`, and the turn of the other pair to its limit,
taken the shortest way that stays inside the joint limits), the smallest turns first;
:func:`planner.follow_path` tries them where q0 itself cannot be left continuing both pairs
(each start's first try, then each one's greedy seed, then those of :func:`turned_starts`,
then each one's whole cascade), and the timing puts the turn before the path as a straight, jerk-limited joint motion from rest to rest
(:attr:`planner.follow.JointPath.start_motion`).

A q0 singular at one pair only can leave in every direction continuing the other joints, but
only one direction continues its split of the pair; where a jump refuses the path from q0
(that direction leaves the corridor, or leads to a jump later on), :func:`turned_starts` gives
the splits of other leaving directions, within the arm-angle step of one sample, as turns of
the pair: the path is then followed from one of those (``start_motion`` again). At q2 = q6 =
0, where no turn of one pair plans, the same with both pairs turned at once (the TCP held: each
pair's null motion keeps its singular joint at 0).
"""

from __future__ import annotations

import numpy as np

from kinematics.angles import TWO_PI, wrap_angle
from kinematics.ik.singular import PAIRS, SINGULAR_SINE, pair_sines, pair_turn, turn_pair

from ..path import CartesianPath
from .start import LEAVING_OFFSET, LEAVING_TOLERANCE, best_direction, start_rows

__all__ = ["doubly_singular", "reconfigured_starts", "turned_starts", "start_motion_note", "MAX_RECONFIGURATIONS", "TURN_SLOPES",
           "TURN_APART", "MAX_TURNED"]

#: At most this many reconfigured starts are tried (the smallest turns first).
MAX_RECONFIGURATIONS = 4
#: A start singular at one pair: the arm-angle slopes (evenly within +-max_psi_step per sample)
#: whose splits of the pair are the candidate turns; of those, turns at least ``TURN_APART``
#: (radians) from each other and from q0's own split, at most ``MAX_TURNED``, the smallest first.
TURN_SLOPES, TURN_APART, MAX_TURNED = 9, 0.1, 6


def doubly_singular(arm, q0) -> bool:
    """True if q0 (7,) is exactly singular at the shoulder and at the wrist (|sin| of theta2
    and theta6 below ``SINGULAR_SINE``)."""
    return bool(np.all(pair_sines(arm, q0) < SINGULAR_SINE))


def _limit(arm, pose, psi0, eps, row, ref, keep_idx, q0):
    """(miss, joints (7,)) of the direction that best continues the joints ``keep_idx`` of q0:
    the largest difference on them at s = eps over every direction of the half plane s > 0
    (:func:`~planner.follow.start.best_direction`)."""
    def joints(m):
        m = np.atleast_1d(m)
        return arm.ik_branch(np.broadcast_to(pose, (len(m), 4, 4)), psi0 + m * eps, row, ref)

    def misses(m):
        d = np.abs(wrap_angle(joints(m) - q0))[:, keep_idx].max(axis=1)
        return np.where(np.isfinite(d), d, np.inf)

    def miss(m):  # one direction, through the single-pose IK
        d = np.abs(wrap_angle(arm.ik_branch(pose, psi0 + m * eps, row, ref) - q0))[keep_idx].max()
        return float(d) if np.isfinite(d) else np.inf

    best, least = best_direction(misses, miss)
    return least, joints(best)[0]


def reconfigured_starts(arm, path: CartesianPath, q0, use_x0: bool) -> tuple:
    """(direct, starts): ``direct`` True if a path can leave the doubly singular q0 itself
    continuing both pairs (on some branch q0 lies on); ``starts`` the start configurations q0*
    (7,) that a turn of one coupled pair reaches from q0 (the TCP held) from which a path
    leaving along ``path`` continues both pairs, inside the joint limits, the smallest turn
    first (at most ``MAX_RECONFIGURATIONS``). ``use_x0``: the first sample's reference.
    (False, []) if q0 is not doubly singular."""
    q0 = np.asarray(q0, dtype=float)
    if not doubly_singular(arm, q0) or path.n_samples < 2:
        return False, []
    ref = "x" if use_x0 else "z"
    psi0 = float(arm.arm_angle(q0, ref))
    eps = LEAVING_OFFSET * (path.s[1] - path.s[0])
    pose = path.pose_at(np.array([path.s[0] + eps]))[0]
    found, direct = [], False
    for row in start_rows(arm, q0):
        for turn in ("wrist", "shoulder"):  # keep the shoulder pair and turn the wrist pair, or the other way
            a, b, _ = PAIRS[turn]
            keep_idx = [j for j in range(7) if j not in (a, b)]
            miss, q_lim = _limit(arm, pose, psi0, eps, row, ref, keep_idx, q0)
            if miss > LEAVING_TOLERANCE:
                continue
            t = pair_turn(arm, q0, q_lim, turn)
            if abs(t) <= LEAVING_TOLERANCE:
                direct = True  # this direction continues both pairs of q0 itself
                continue
            for tt in sorted((t, t - TWO_PI, t + TWO_PI), key=abs):
                q_star = turn_pair(arm, q0, turn, tt)
                if arm.within_limits(q_star):
                    found.append((abs(tt), q_star))
                    break
    return direct, _smallest_first(found)


def turned_starts(arm, path: CartesianPath, q0, use_x0: bool, max_step: float) -> list:
    """The start configurations q0* (7,) that turns of the singular coupled pairs of q0 (one,
    or both at q2 = q6 = 0) reach with the TCP held: each the splits that a path leaving q0's
    arm angle with one of ``TURN_SLOPES`` slopes within ``max_step`` (radians per first
    interval) continues, inside the joint limits (each pair the shortest way that keeps them),
    the smallest total turn first, each at least ``TURN_APART`` (on every pair) from the others
    and from q0 (at most ``MAX_TURNED``). [] if q0 is not singular. ``use_x0``: the first
    sample's reference."""
    q0 = np.asarray(q0, dtype=float)
    singular = pair_sines(arm, q0) < SINGULAR_SINE
    pairs = [pair for pair, sing in zip(("shoulder", "wrist"), singular) if sing]
    if not pairs or path.n_samples < 2:
        return []
    ref = "x" if use_x0 else "z"
    slopes = np.linspace(-max_step, max_step, TURN_SLOPES) * LEAVING_OFFSET  # chi at s = eps
    pose = path.pose_at(np.array([path.s[0] + LEAVING_OFFSET * (path.s[1] - path.s[0])]))[0]
    found = []
    for row in start_rows(arm, q0):
        limits = arm.ik_branch(np.broadcast_to(pose, (TURN_SLOPES, 4, 4)), float(arm.arm_angle(q0, ref)) + slopes, row, ref)
        limits = limits[np.isfinite(limits).all(axis=1)]
        for turns in zip(*(np.atleast_1d(pair_turn(arm, q0, limits, pair)) for pair in pairs)):
            ways = np.array(np.meshgrid(*[(t, t - TWO_PI, t + TWO_PI) for t in turns])).reshape(len(pairs), -1).T
            inside = [w for w in ways[np.argsort(np.abs(ways).sum(axis=1), kind="stable")] if arm.within_limits(_turned(arm, q0, pairs, w))]
            if inside:
                found.append(inside[0])
    kept = [np.zeros(len(pairs))]  # q0's own split: tried before
    for t in sorted(found, key=lambda w: float(np.abs(w).sum())):
        if all(np.abs(t - k).max() >= TURN_APART for k in kept):
            kept.append(t)
    return [_turned(arm, q0, pairs, t) for t in kept[1:MAX_TURNED + 1]]


def _turned(arm, q0, pairs, turns) -> np.ndarray:
    """q0 (7,) with each of ``pairs`` turned by its entry of ``turns`` (:func:`turn_pair`)."""
    q = q0
    for pair, t in zip(pairs, turns):
        q = turn_pair(arm, q, pair, t)
    return q


def _smallest_first(found: list) -> list:
    """The distinct configurations of ``found`` ((turn, q (7,)) pairs), the smallest turn first,
    at most ``MAX_RECONFIGURATIONS``."""
    found.sort(key=lambda f: f[0])
    unique = []
    for _, q_star in found:
        if not any(np.allclose(q_star, u, atol=1e-9) for u in unique):
            unique.append(q_star)
    return unique[:MAX_RECONFIGURATIONS]


def start_motion_note(arm, start_motion, seconds: float) -> str:
    """One line on what a path's ``start_motion`` [q0, q0*] (2, 7) does and why, the turn
    taking ``seconds``."""
    turn = start_motion[1] - start_motion[0]
    names = " and ".join(f"{arm.joint_label(j)} by {np.rad2deg(turn[j]):+.1f} deg" for j in np.flatnonzero(turn != 0))
    singular = pair_sines(arm, start_motion[0]) < SINGULAR_SINE
    if singular.all():
        why = "q0 is singular at the shoulder and the wrist (q2 = q6 = 0): no path leaves it continuously"
    else:
        a, b, _ = PAIRS["shoulder" if singular[0] else "wrist"]
        why = (f"q0 is singular at the {'shoulder' if singular[0] else 'wrist'}: the path cannot leave it with its "
               f"split of {arm.joint_label(a)} and {arm.joint_label(b)} without a jump")
    return f"{why}, so the trajectory first turns {names} with the TCP held ({seconds:.2f} s)"
