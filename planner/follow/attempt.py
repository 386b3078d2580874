"""One attempt at following a path with one consistent branch and an arm angle chosen by a QP:
stages 1-6 (:func:`attempt`, :func:`follow_refining`). The order of the attempts, from q0
above all, is :mod:`planner.follow.follow`'s.

1. :func:`planner.follow.samples.sample_path`: the pose geometry of every sample
   (unreachable samples raise, naming their waypoint); the reference per sample (z, or x
   near the z0 axis, with hysteresis; :mod:`planner.follow.references`) and the chi offsets
   that make the arm angle continuous; the exact feasible arm angles of every sample and
   branch (``arm.feasible_arm_angles``, with the joint margin), as runs.
2. :func:`planner.follow.start.start_of`: the branch fixed by the caller or by a start
   configuration q0 (then the start's chi too; two or four branches at a singular q0).
3. the corridor of every candidate branch (:mod:`planner.follow.corridor`); if none
   continues to the end, :func:`planner.follow.refusal.infeasible` says where and which joints (or keep-out
   zones) block each branch. Then the corridor once more on the runs away from the singular
   neighbourhoods (``|sin theta2|, |sin theta6| >= FollowOptions.min_sine``,
   :mod:`kinematics.singular_neighbourhoods`, where no joint turns faster than
   ``1 / min_sine`` per radian of arm angle): the branches that follow the path that way are
   tried first (stages 4-5 on those runs, so the QP keeps to them too), then every branch on
   the full runs (through the neighbourhoods; verification decides whether the joints stay
   continuous there).
4. :func:`_rank`: the branches that can follow the path, by cost ``-mean margin of the
   guess to the ends of its feasible run + mean distance to the preferred arm angle`` (the
   second term only when a preference is given).
5. :func:`planner.follow.verify.optimise` (the QP, :mod:`planner.follow.qp`, as a sequential
   QP on the true joint motion) and :func:`planner.follow.verify.verify` (IK at every sample;
   every joint inside its limits, no joint step above ``max_joint_step``, FK equal to the
   sample pose), in order of cost: the first branch that verifies is returned.
6. :func:`follow_refining`: if none does and some joint stepped beyond ``max_joint_step``, the
   intervals where it did (and their neighbours) are cut into ``REFINE_PARTS`` and stages 1-5
   run again, at most ``MAX_REFINEMENTS`` times, down to ``MIN_STEP_RATIO`` of the default
   step, while each round shrinks the largest jump (below ``REFINE_PROGRESS`` of the last): a
   path is refused for a jump only where the joints jump at that resolution or cutting does
   not shrink it. The returned :class:`JointPath` then has the inserted samples too (its ``s``
   and ``cartesian``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from kinematics.angles import TWO_PI
from kinematics.branches import branch_name
from kinematics.errors import InvalidArgumentError

from ..errors import InfeasiblePathError
from ..path import CartesianPath
from .corridor import TIE, backtrack, bounds_around, propagate
from .elbow import elbow_chi
from .joint_path import JointPath, joint_path_of
from .options import FollowOptions
from .refusal import infeasible
from .samples import MIN_STEP_RATIO, REFINE_PARTS, REFINE_PROGRESS, Samples, sample_path
from .start import leaves, leaving_chi, start_of, start_rows
from .verify import Candidate, largest_joint_step, optimise, verify

__all__ = ["attempt", "follow_refining"]


def _rank(arm, smp: Samples, corridor, alive, pref_chi, opts: FollowOptions, start=None) -> list:
    """Stage 4: a :class:`Candidate` per branch that can follow the path, cheapest first.

    With a start configuration and no preference the arm angle is held at the start's (from
    a singular start: at the one it leaves by, :func:`planner.follow.start.leaving_chi`)."""
    N = len(smp.c)
    singular_start = start is not None and len(start_rows(arm, opts.q0)) > 1 and N > 1
    hold = start is not None and opts.prefer != "middle"
    fixed = 0 if start is None else (2 if singular_start else 1)
    ranked = []
    for r in alive:
        pref = pref_chi
        if pref is None and hold:
            pref = np.full(N, start[1])
            if singular_start:
                pref[1:] = leaving_chi(arm, smp, r, start[1], opts.q0, opts.max_psi_step)
        target = pref if pref is not None else np.zeros(N) + smp.c  # first pass: nearest to psi = 0
        chi_bar = backtrack(corridor, r, target, opts.max_psi_step)
        lo, hi = bounds_around(smp.run_lo, smp.run_hi, smp.c, chi_bar, r)
        if pref is None:  # then pull towards the middle of each sample's feasible run
            target = np.where(np.isfinite(hi - lo) & (hi - lo < TWO_PI * 1.5), 0.5 * (lo + hi), chi_bar)
        margin = np.minimum(chi_bar - lo, hi - chi_bar)
        cost = -np.mean(np.minimum(margin, np.pi))
        if pref is not None:
            cost += np.mean(np.abs(chi_bar - pref))
        ranked.append(Candidate(float(cost), r, chi_bar, lo, hi, target, fixed))
    ranked.sort(key=lambda cand: round(cand.cost / TIE))  # equal costs (to TIE): the lower row first
    return ranked


def _preferred_chi(arm, smp: Samples, opts: FollowOptions):
    """The preferred arm angle per sample in chi (N,), or None."""
    if opts.elbow is not None:
        if isinstance(opts.elbow, tuple) and len(opts.elbow) != len(smp.path.waypoints):
            raise InvalidArgumentError(f"elbow must be one preference or one per waypoint ({len(smp.path.waypoints)}), "
                                       f"got {len(opts.elbow)}", argument="elbow")
        return elbow_chi(arm, smp.poses, smp.use_x, smp.c, opts.elbow, smp.path.segment_at(smp.path.s))
    pz = opts.preferred_per_waypoint(len(smp.path.waypoints))
    if pz is None:
        return None
    pz_k = np.interp(smp.path.s, smp.path.waypoint_s, np.unwrap(pz))
    return np.where(smp.use_x, pz_k + smp.phi, pz_k) + smp.c


def attempt(arm, path: CartesianPath, opts: FollowOptions):
    """:func:`_once`, with the corridor's refusal from q0 returned as a refusal that cut
    nothing (the greedy may still try) instead of raised."""
    try:
        return _once(arm, path, opts)
    except InfeasiblePathError as exc:
        if opts.q0 is None or exc.reason != "joint limits":
            raise
        return exc, np.zeros(0, dtype=np.int64), np.inf


def follow_refining(arm, path: CartesianPath, opts: FollowOptions, rounds: int, first=None) -> JointPath:
    """:func:`_once` (through :func:`attempt`), with the intervals where the joints step too far cut finer and tried
    again up to ``rounds`` times (stage 6); raises the last refusal.
    ``first``: the refusal of the path as sampled (:func:`attempt`), when it was tried before."""
    last = np.inf
    for attempt_no in range(rounds + 1):
        result = first if attempt_no == 0 and first is not None else attempt(arm, path, opts)
        if isinstance(result, JointPath):
            return replace(result, found_by="refined" if attempt_no else "as sampled")
        error, fast, jump = result
        coarse = MIN_STEP_RATIO * REFINE_PARTS * (1 - 1e-9)
        fast = fast[path.step_ratio[fast] > coarse]
        if not len(fast) or attempt_no == rounds or jump > REFINE_PROGRESS * last:
            break  # nothing left to cut, or cutting does not shrink the jump: the joints do jump
        last = jump
        near = np.unique(np.clip(np.concatenate([fast - 1, fast, fast + 1]), 0, path.n_samples - 2))
        path = path.refined(near[path.step_ratio[near] > coarse], REFINE_PARTS)
    raise error


def _once(arm, path: CartesianPath, opts: FollowOptions):
    """One attempt at the path as sampled: the JointPath, or (the error, the sample intervals
    where the candidates' joints stepped beyond the jump threshold, the smallest of their
    largest steps in radians).

    The branches that follow the path away from the singular neighbourhoods
    (``FollowOptions.min_sine``) are tried first, on those runs; then every branch the
    corridor lets through, on the full runs (passing through the neighbourhoods)."""
    smp = sample_path(arm, path, opts, away=True)
    pref_chi = _preferred_chi(arm, smp, opts)
    fixed_rows, start = start_of(arm, smp, opts)
    candidates = fixed_rows if fixed_rows is not None else list(range(8))
    corridor = propagate(smp.run_lo, smp.run_hi, smp.c, opts.max_psi_step, start, rows=candidates)
    alive = [r for r in candidates if corridor.dead[r] < 0]
    if not alive:
        raise infeasible(arm, smp, corridor, candidates, opts.joint_margin)
    feasible_branches = corridor.dead == -1
    tiers = []
    away = smp.away()
    if away is not None:
        kept = propagate(away.run_lo, away.run_hi, away.c, opts.max_psi_step, start, rows=alive)
        kept_alive = [r for r in alive if kept.dead[r] < 0]
        if kept_alive:
            tiers.append((away, _rank(arm, away, kept, kept_alive, pref_chi, opts, start)))
        del kept
    tiers.append((smp, _rank(arm, smp, corridor, alive, pref_chi, opts, start)))
    del corridor  # its sets (a few hundred bytes a sample and branch) are not needed any more
    failures, fast, jump = [], [], np.inf
    for tier, ranked in tiers:
        for cand in ranked:
            chi, q, optimised = optimise(arm, tier, cand, start, opts)
            out = verify(arm, tier, cand.row, chi, opts.q0 if start is not None else None, opts.max_joint_step, q=q)
            slope, why = leaves(arm, path, tier, out, cand.row, opts.q0) if out.ok else (None, out.failure)
            if not why:
                return replace(joint_path_of(path, tier, out, cand.row, feasible_branches, slope), arm_angle_optimised=optimised)
            failures.append(f"branch {branch_name(cand.row)}: {why}")
            fast.append(out.fast)
            if len(out.fast):
                jump = min(jump, largest_joint_step(out.q))
    error = InfeasiblePathError("no planned path passed verification: " + "; ".join(failures), reason="verification")
    return error, np.unique(np.concatenate(fast)).astype(np.int64), jump
