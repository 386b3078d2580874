"""The last resort from a start configuration: the greedy numerical follower's arm angles
(:func:`kinematics.numerical.greedy_follow`: damped least squares from q0, each sample seeded
from the last), verified like any planned path — on one branch, or through the shoulder and
wrist singular points where the greedy path changes branch.

Where the greedy path's sign of sin(theta2) or sin(theta6) flips between two samples, the
singular point it passes (:func:`planner.follow.crossings.crossing_between`) becomes a sample
of the path with its singular arm angle; the branch flips there, the coupled pair is made
continuous at it, and :class:`~planner.follow.JointPath` records ``branches`` and
``crossings`` (its ``configuration_at`` follows them, so the timing does).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.interpolate import CubicSpline

from kinematics.branches import branch_index
from kinematics.ik.singular import SINGULAR_SINE, pair_sines
from kinematics.numerical import greedy_follow

from ..errors import PathError
from ..path import CartesianPath
from .corridor import bounds_around, propagate
from .crossings import crossing_between, singular_arm_angle
from .joint_path import START_BLEND, JointPath, joint_path_of
from .options import FollowOptions
from .samples import MAX_REFINEMENTS, MIN_STEP_RATIO, REFINE_PARTS, REFINE_PROGRESS, sample_path
from .start import leaves
from .verify import FK_TOLERANCE, Candidate, largest_joint_step, optimise, verify

__all__ = ["from_greedy", "on_one_branch", "through_crossings", "sample_signs", "TRUST_RADII"]

#: Where the QP's answer on a seed's branch makes the joints jump, the QP is solved again with
#: chi within each of these (radians) of the seed's in turn, until one verifies (the seed's
#: joints step within the threshold; near it the linearised joint motion holds). On the joint
#: grid's paths from near-singular starts of benchmarks/planner.py the seed's arm angle was
#: kept unsmoothed, timed 6.15 s where the QP within 0.005 rad of it gives 4.35 s
#: (benchmarks/HISTORY.md).
TRUST_RADII = (0.02, 0.01, 0.005, 0.0025)
#: A crossing within this fraction of its interval from a sample takes that sample's place.
CROSSING_MERGE = 0.01
#: Where the greedy follower steps too far into a sample, the intervals next to it are cut into
#: this many parts and it runs again, at most this many times (its adaptive sampling).
GREEDY_PARTS, GREEDY_ROUNDS = 4, 3


def sample_signs(arm, q) -> np.ndarray:
    """(N, 3) the branch of every joint vector, an exactly singular one taking its neighbour's."""
    signs = np.array(arm.branch(q))
    sines = pair_sines(arm, q)
    for k in np.flatnonzero(sines.min(axis=1) < SINGULAR_SINE):
        signs[k] = signs[k + 1] if k + 1 < len(q) else signs[k - 1]
    return signs


def from_greedy(arm, path: CartesianPath, opts: FollowOptions, adaptive: bool = False, memo: dict | None = None) -> JointPath | None:
    """The path followed with the greedy follower's arm angles (see the module docstring), or
    None if the greedy path fails, or a pass of it through a singular point is not found, or
    the result does not verify. ``adaptive``: where the greedy follower steps too far, the path
    is cut there and it runs again (:func:`_greedy_on`); the returned path then has the samples
    inserted (its ``s`` and ``cartesian``). ``memo``: a dict that keeps the greedy follower's
    result on ``path`` for a later adaptive call (its first round)."""
    if adaptive:
        g, path = _greedy_on(arm, path, opts, None if memo is None else memo.get("greedy"))
    else:
        g = greedy_follow(arm, path.poses, opts.q0, max_joint_step=opts.max_joint_step, margin=opts.joint_margin, levels=None)
        if memo is not None:
            memo["greedy"] = g
    if not g.ok:
        return None
    signs = sample_signs(arm, g.q)
    if opts.branch is not None and branch_index(signs[0]) != opts.branch:
        return None
    switch = np.flatnonzero(np.any(signs[1:] != signs[:-1], axis=1))
    if len(switch) == 0:
        return on_one_branch(arm, path, opts, g.q, branch_index(signs[0]))
    return through_crossings(arm, path, opts, g.q, signs, switch)


def _greedy_on(arm, path: CartesianPath, opts: FollowOptions, first=None) -> tuple:
    """(the greedy follower's result, the path it ran on): where it steps beyond the threshold
    into a sample (or does not reach it), the intervals next to that sample are cut into
    ``GREEDY_PARTS`` and it runs again, at most ``GREEDY_ROUNDS`` times, down to the
    refinement's ``MIN_STEP_RATIO`` and while each round's step shrinks (``REFINE_PROGRESS``):
    a near-singular start's pair swings within a few samples, a jump stays one. ``first``: the
    follower's result on ``path`` if known."""
    last = np.inf
    for r in range(GREEDY_ROUNDS + 1):
        g = first if r == 0 and first is not None else greedy_follow(
            arm, path.poses, opts.q0, max_joint_step=opts.max_joint_step, margin=opts.joint_margin, levels=None)
        if g.stop not in ("step", "not reached"):
            return g, path
        k = len(g.q)  # the sample it did not step into
        cut = np.arange(max(k - 2, 0), min(k + 1, path.n_samples - 1))
        if g.step >= REFINE_PROGRESS * last or np.any(path.step_ratio[cut] < MIN_STEP_RATIO * GREEDY_PARTS):
            return g, path
        last = g.step
        path = path.refined(cut, GREEDY_PARTS)
    return g, path


def _chi_of(arm, smp, q) -> np.ndarray:
    """The continuous arm angle chi (N,) of joint vectors q (N, 7) on the samples ``smp``."""
    psi = np.where(smp.use_x, arm.arm_angle(q, "x"), arm.arm_angle(q, "z"))
    return np.unwrap(psi + smp.c)


def on_one_branch(arm, path, opts, q, row) -> JointPath | None:
    """A joint path q (N, 7) from ``opts.q0`` on branch ``row`` (the greedy follower's, or
    :mod:`planner.follow.joint_grid`'s): its arm angles as the QP's first guess (the QP's
    answer, else its answer within ``TRUST_RADII`` of them), or as they are, verified (and its
    first step checked to leave a singular q0 continuously); None if none verifies."""
    smp = sample_path(arm, path, opts)
    chi = _chi_of(arm, smp, q)
    lo, hi = bounds_around(smp.run_lo, smp.run_hi, smp.c, chi, row)
    cand = Candidate(0.0, row, chi, np.minimum(lo, chi), np.maximum(hi, chi), chi, 1)
    chi_qp, q_qp, optimised = optimise(arm, smp, cand, ([row], chi[0]), opts)
    out = verify(arm, smp, row, chi_qp, opts.q0, opts.max_joint_step, q=q_qp)
    for tau in TRUST_RADII:  # where the QP's answer jumps: the QP within tau of the seed
        if out.ok:
            break
        near = replace(cand, lo=np.maximum(cand.lo, chi - tau), hi=np.minimum(cand.hi, chi + tau))
        chi_qp, q_qp, optimised = optimise(arm, smp, near, ([row], chi[0]), opts)
        out = verify(arm, smp, row, chi_qp, opts.q0, opts.max_joint_step, q=q_qp)
    if not out.ok:
        out, optimised = verify(arm, smp, row, chi, opts.q0, opts.max_joint_step), False
    slope, why = leaves(arm, path, smp, out, row, opts.q0) if out.ok else (None, out.failure)
    if why:
        return None
    feasible = propagate(smp.run_lo, smp.run_hi, smp.c, opts.max_psi_step).dead == -1
    feasible[row] = True
    return replace(joint_path_of(path, smp, out, row, feasible, slope), arm_angle_optimised=optimised)


def through_crossings(arm, path, opts, q, signs, switch) -> JointPath | None:
    """A joint path q (N, 7) from q0 (the greedy follower's, or
    :mod:`planner.follow.grid_crossing`'s) with the branches ``signs`` (N, 3), through the
    singular points between the samples ``switch`` and the next (one per flipped sign: a
    shoulder and a wrist point may share an interval; see the module docstring), verified;
    None where a point is not found or it does not verify."""
    smp0 = sample_path(arm, path, opts)
    crossings = []  # (crossing, sample before it, sign column)
    for k in switch:
        for col in np.flatnonzero(signs[k] != signs[k + 1]):
            if col == 1:
                return None  # the elbow cannot flip
            joint = 1 if col == 0 else 5
            c = crossing_between(arm, path, path.s[k], path.s[k + 1], "x" if smp0.use_x[k] else "z", joint, signs[k][1])
            if c is None or c.s in (path.s[k], path.s[k + 1]) or any(c.s == o.s for o, _, _ in crossings):
                return None
            crossings.append((c, k, col))
    merged = _without_next_to(path, crossings)
    if merged is not None:  # the crossing instead of the sample beside it, then as any other
        fewer, keep = merged
        return through_crossings(arm, fewer, opts, q[keep], signs[keep], np.flatnonzero(np.any(signs[keep][1:] != signs[keep][:-1], axis=1)))
    fine = path.with_samples([c.s for c, _, _ in crossings])
    smp = sample_path(arm, fine, opts)
    old = np.searchsorted(fine.s, path.s)
    chi = np.empty(fine.n_samples)
    chi[old] = _chi_of(arm, smp0, q) - smp0.c + smp.c[old]
    prev = np.searchsorted(path.s, fine.s, side="right") - 1  # the old sample at or before each sample
    new_signs = signs[prev].copy()
    kc = np.searchsorted(fine.s, [c.s for c, _, _ in crossings])
    for (c, k, col), at in zip(crossings, kc):
        new_signs[(fine.s >= c.s) & (prev == k), col] *= -1  # flipped from the point to the next old sample
        star = singular_arm_angle(arm, smp.poses[at], "x" if smp.use_x[at] else "z", c) + smp.c[at]
        chi[at] = star + 2 * np.pi * np.round((chi[at - 1] - star) / (2 * np.pi))
    return _verified_through(arm, opts, fine, chi, new_signs, crossings, kc)


def _verified_through(arm, opts, fine: CartesianPath, chi, signs, crossings, kc) -> JointPath | None:
    """The joint path at chi (N,) on ``fine`` with the branches ``signs`` (N, 3) through the
    crossing samples ``kc``, verified (and the crossings' joints their limits along the path,
    :func:`_limits_at_crossings`); where the joints step too far between samples (next to a
    crossing too, once its joints are their limits), the intervals are cut finer along the
    arm-angle spline (the path's own continuous interpretation, which the timing follows),
    at most ``MAX_REFINEMENTS`` times. None if it does not verify."""
    row = branch_index(signs[0])
    for attempt in range(MAX_REFINEMENTS + 1):
        smp = sample_path(arm, fine, opts)
        out = verify(arm, smp, row, chi, opts.q0, opts.max_joint_step, branch=signs, force=_singular_mask(fine.n_samples, crossings, kc))
        fast = out.fast
        if out.ok:
            slope, why = leaves(arm, fine, smp, out, row, opts.q0)
            if why:
                return None
            feasible = np.zeros(8, bool)
            feasible[row] = True
            jp = replace(joint_path_of(fine, smp, out, row, feasible, slope, branches=signs, crossings=np.sort(kc)),
                         arm_angle_optimised=False)  # (the seed's arm angle through the points, no QP)
            jp, fast = _limits_at_crossings(arm, jp, opts.max_joint_step)
            if jp is not None:
                return jp
        if not len(fast) or attempt == MAX_REFINEMENTS:
            return None
        spline = CubicSpline(fine.s, chi)
        cut = np.unique(np.clip(np.concatenate([fast - 1, fast, fast + 1]), 0, fine.n_samples - 2))
        finer = fine.refined(cut, REFINE_PARTS)
        at = np.searchsorted(fine.s, finer.s, side="right") - 1
        kc = np.searchsorted(finer.s, fine.s[kc])
        fine, chi, signs = finer, spline(finer.s), signs[at]
    return None


def _without_next_to(path, crossings) -> tuple | None:
    """(the path without the samples within ``CROSSING_MERGE`` of an interval of a crossing in
    it, the indices of the samples kept), or None where there are none, or one is an end or a
    boundary of the path. The crossing replaces such a sample: two knots that near bend the arm
    angle's spline between them by what the greedy path's arm angle misses the singular one by,
    over that short stretch, and the timing all but stops there."""
    near = []
    for c, k, _ in crossings:
        h = path.s[k + 1] - path.s[k]
        if c.s - path.s[k] < CROSSING_MERGE * h or path.s[k + 1] - c.s < CROSSING_MERGE * h:
            near.append(k if c.s - path.s[k] < path.s[k + 1] - c.s else k + 1)
    if not near:
        return None
    try:
        fewer = path.without_samples(near)
    except PathError:
        return None
    return fewer, np.setdiff1d(np.arange(path.n_samples), near)


def _singular_mask(n: int, crossings, kc) -> np.ndarray:
    """(n, 2) bool: the shoulder (column 0) or wrist (1) of the crossing samples ``kc``."""
    force = np.zeros((n, 2), dtype=bool)
    for (c, _, _), k in zip(crossings, kc):
        force[k, 0 if c.joint == 1 else 1] = True
    return force


def _limits_at_crossings(arm, jp: JointPath, max_joint_step: float) -> tuple:
    """(``jp`` with the joints of each crossing sample replaced by their limit along the path
    (the mean of the joints ``START_BLEND`` of an interval before and after it, where the
    blend of :meth:`~planner.follow.JointPath.configuration_at` starts); None where the two
    differ by more than the joints move over such a stretch (a jump at the point, not a pass
    through it), or the path with the limits fails the checks of every sample (joint limits,
    ``max_joint_step``, FK to ``FK_TOLERANCE``); and the intervals (indices) where a joint
    then steps beyond ``max_joint_step`` (none where it failed for another reason))."""
    none = np.zeros(0, dtype=np.int64)
    q = jp.q.copy()
    for k in jp.crossings:
        d = START_BLEND * min(jp.s[k] - jp.s[k - 1], jp.s[k + 1] - jp.s[k])
        b2, b1, a1, a2 = jp._configuration(arm, jp.s[k] + d * np.array([-2.0, -1.0, 1.0, 2.0]), False)
        gap = a1 - b1
        rate = np.abs(a2 - a1) + np.abs(b1 - b2)  # what the joints move over d
        if np.any(np.abs(gap) > 10.0 * rate + 1e-6):
            return None, none  # a jump at the point, not a pass through it
        q[k] = arm.wrap_joints(b1 + 0.5 * gap)
    fk = arm.fk(q[jp.crossings])
    pose = jp.poses[jp.crossings]
    if max(np.abs(fk[:, :3, 3] - pose[:, :3, 3]).max(), np.abs(fk[:, :3, :3] - pose[:, :3, :3]).max()) > FK_TOLERANCE:
        return None, none
    if not np.all(arm.within_limits(q)):
        return None, none
    if largest_joint_step(q) > max_joint_step:
        return None, np.flatnonzero(np.abs(np.diff(q, axis=0)).max(axis=1) > max_joint_step)
    return replace(jp, q=q), none
