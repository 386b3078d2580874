"""Follow a Cartesian path with one consistent branch and an arm angle chosen by a QP.

:func:`follow_path` runs these stages, each a function below (all sample-batched):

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
6. If none does and some joint stepped beyond ``max_joint_step``, the intervals where it did
   (and their neighbours) are cut into ``REFINE_PARTS`` and stages 1-5 run again, at most
   ``MAX_REFINEMENTS`` times, down to ``MIN_STEP_RATIO`` of the default step, while each
   round shrinks the largest jump (below ``REFINE_PROGRESS`` of the last): a path is refused
   for a jump only where the joints jump at that resolution or cutting does not shrink it. The returned
   :class:`JointPath` then has the inserted samples too (its ``s`` and ``cartesian``).

With a start configuration q0 and no ``preferred_psi`` (``prefer="auto"``), stages 1-5 run with
the arm angle held near q0's (the QP's pull and the branch cost); if a jump refuses that,
:func:`planner.follow.greedy.from_greedy` seeds the QP with the greedy numerical follower's arm
angles; then stages 1-5 with the arm angle kept mid-range, and stage 6 with each of the two
preferences (resumed from that preference's refusal as sampled, not planned again from it: the
same answers, bit for bit, the near-singular lines in 70% of the time). A singular q0's first
step leaves it as the damped least squares step from q0 does
(:func:`planner.follow.start.leaving_chi`). Last, from q0, where a jump refused the path,
:func:`planner.follow.joint_grid.from_joint_grid` seeds the QP with the arm angles of the
least-joint-motion path on a grid of exact IK whose every step keeps every joint within
``max_joint_step`` (the corridor that sees what verification checks). (Why the greedy seed
comes right after the first refusal: benchmarks/HISTORY.md, 2026-12-25.) From q0, an arm
with a joint range wider than a turn is planned in that joint's window about q0, and once
more a quarter turn along where it blocks (:mod:`planner.follow.windows`).

7. If a jump still refuses the path (and it has at most ``UNIFORM_MAX_SAMPLES`` samples, none
   finer than ``UNIFORM_PARTS`` times the minimum step), the whole path is planned once more
   with every interval cut into ``UNIFORM_PARTS`` (from q0 the greedy seed first, then the
   first preference with stage 6): where the local cuts of stage 6 went after one jump while
   the path needed finer steps elsewhere.
8. From q0: the greedy seed once more, the path cut into ``GREEDY_PARTS`` where the
   greedy follower steps too far, while the step shrinks (:func:`planner.follow.greedy.from_greedy`
   with ``adaptive``; a near-singular start's pair that swings within the first samples).
9. From q0, last (after a singular q0's turned starts too), where a jump refused the path, or
   the exact sets did next to a q0 near a singularity (``NEAR_SAMPLES``, ``NEAR_SINGULAR``; their
   rule that chi_k, chi_k+1 share a run of sample k): the joint grid, bridged (``bridge``).

A q0 singular at both pairs that no direction leaves continuing both, or at one that a jump
refuses from q0's own split, is followed from a q0* that turns of the pair(s) reach with the
TCP held (:mod:`planner.follow.reconfigure`; ``JointPath.start_motion``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from kinematics import SRSArm
from kinematics.angles import TWO_PI
from kinematics.arm import as_arm
from kinematics.branches import branch_name
from kinematics.errors import InvalidArgumentError
from kinematics.geometry import self_motion_geometry
from kinematics.obstacles import body_clearance

from ..errors import InfeasiblePathError
from ..path import CartesianPath
from .corridor import TIE, backtrack, bounds_around, propagate
from .elbow import elbow_chi
from .greedy import from_greedy
from .joint_grid import bridged_after, from_joint_grid
from .joint_path import JointPath, joint_path_of
from .options import FollowOptions
from .reconfigure import doubly_singular, reconfigured_starts, turned_starts
from .references import references_of
from .refusal import infeasible
from .samples import MAX_REFINEMENTS, MIN_STEP_RATIO, REFINE_PARTS, REFINE_PROGRESS, UNIFORM_MAX_SAMPLES, UNIFORM_PARTS, Samples, sample_path
from .start import leaves, leaving_chi, start_of, start_rows
from .verify import Candidate, largest_joint_step, optimise, verify
from .windows import in_windows_about

__all__ = ["follow_path"]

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


def follow_path(arm: SRSArm, path: CartesianPath, options: FollowOptions | None = None, **overrides) -> JointPath:
    """Plan joint values along ``path``: one branch, the arm angle chosen by a QP, verified.

    Parameters
    ----------
    arm : SRSArm
        The arm.
    path : CartesianPath
        The sampled Cartesian path (world <- TCP poses).
    options : FollowOptions or None
        The options (see :class:`~planner.follow.FollowOptions`); defaults if None.
    **overrides
        Fields of :class:`~planner.follow.FollowOptions` given by name (``branch``, ``q0``,
        ``preferred_psi``, ``prefer``, ``max_psi_step``, ``joint_margin``, ``max_joint_step``, ``weights``,
        ``relinearize``, ``switch_to_x``, ``switch_to_z``, ``elbow``, ``keep_out``, ``link_radius``,
        ``clearance_margin``).

    Returns the :class:`JointPath` (with the samples inserted where the joints moved too fast
    between the path's own, see the module docstring). Raises :class:`~planner.errors.InfeasiblePathError` (with the
    sample, s, waypoint and the blocking joints per branch) if no branch follows the path, and
    :class:`~kinematics.errors.InvalidArgumentError` for a bad option.
    """
    as_arm(arm)
    opts = FollowOptions.build(options, **overrides)
    if not isinstance(path, CartesianPath):
        raise InvalidArgumentError(f"path must be a CartesianPath, got {type(path).__name__}", argument="path")
    if opts.q0 is not None and opts.keep_out:
        clear = body_clearance(arm, opts.q0, opts.keep_out, opts.link_radius)
        if np.any(clear < 0):
            o = int(np.argmin(clear))
            raise InfeasiblePathError(f"the start configuration q0 puts the arm {-clear[o] * 1e3:.1f} mm inside keep-out zone "
                                      f"'{opts.keep_out[o].name}'", sample=0, s=0.0, waypoint=0, zones={(): [opts.keep_out[o].name]},
                                      reason="start configuration")
    if opts.q0 is None:
        return _follow_from(arm, path, opts)
    follow = _follow_singular if len(start_rows(arm, opts.q0)) > 1 else _follow_from
    jp, planning = in_windows_about(arm, opts.q0, lambda a: _or_bridged(a, path, opts, follow))  # (ranges wider than a turn)
    return jp if planning is arm else replace(jp, joint_center=planning.joint_center.copy())


def _or_bridged(arm, path: CartesianPath, opts: FollowOptions, follow) -> JointPath:
    """``follow(arm, path, opts)`` from q0, else stage 9: the joint grid with its steps bridged."""
    try:
        return follow(arm, path, opts)
    except InfeasiblePathError as exc:
        jp = bridged_after(arm, path, opts, exc)
        if jp is None:
            raise
        return jp


def _follow_singular(arm, path: CartesianPath, opts: FollowOptions) -> JointPath:
    """From a singular q0 (exactly, at the shoulder, the wrist or both): at both, where no
    direction leaves q0 continuing both pairs, from the first q0* that a turn of one coupled
    pair reaches with the TCP held (:func:`~planner.follow.reconfigure.reconfigured_starts`)
    that plans; else from q0 itself, and where a jump refuses that (or no such q0* planned),
    from the first q0* that turns of the singular pairs reach (``turned_starts``) that a first
    try or the greedy seed follows (those of every start before the cascade of any);
    ``start_motion = [q0, q0*]``. If none does, q0's own refusal."""
    geo = self_motion_geometry(arm, arm.flange_pose(path.poses[:1]), "z")
    use_x0 = bool(references_of(geo, opts.switch_to_x, opts.switch_to_z)[0])
    starts, refusal = [], None
    if doubly_singular(arm, opts.q0):
        direct, starts = reconfigured_starts(arm, path, opts.q0, use_x0)
        starts = [] if direct else starts
    if not starts:
        try:
            return _follow_from(arm, path, opts)
        except InfeasiblePathError as exc:
            if exc.reason != "verification":
                raise
            refusal = exc
    jp = (_from_starts(arm, path, opts, starts, (0, 1))
          or _from_starts(arm, path, opts, turned_starts(arm, path, opts.q0, use_x0, opts.max_psi_step), (0, 1))
          or _from_starts(arm, path, opts, starts, (2,)))  # (the cheap tries of every start before a cascade)
    if jp is not None:
        return jp
    if refusal:
        raise refusal
    return _follow_from(arm, path, opts, grid=False)  # refused: q0's own reason (the grid added none on the suite)


def _from_starts(arm, path: CartesianPath, opts: FollowOptions, starts: list, kinds: tuple) -> JointPath | None:
    """The path from the first of ``starts`` (q0* (7,) each) that plans, with ``start_motion =
    [q0, q0*]``, by the attempts ``kinds`` in turn over every start: 0 its first try (its first
    preference, as sampled), 1 its greedy seed (what followed most of them on the suites), 2
    its whole cascade; None if none does."""
    attempts = (lambda o: _named(_follow_refining(arm, path, _preferences(o)[0], 0), _preferences(o)),
                lambda o: from_greedy(arm, path, o),
                lambda o: _follow_from(arm, path, o, grid=False))  # (the joint grid followed none of these on the suite)
    for attempt in (attempts[k] for k in kinds):
        for q_star in starts:
            try:
                jp = attempt(replace(opts, q0=q_star))
            except InfeasiblePathError:
                continue
            if jp is not None:  # (the greedy seed's None: it did not follow)
                moved = q_star != opts.q0
                turned = TURNED[bool(moved[0] or moved[2]), bool(moved[4] or moved[6])]
                return replace(jp, start_motion=np.stack([opts.q0, q_star]), found_by=turned + (jp.found_by or "greedy seed"))
    return None


#: How ``JointPath.found_by`` begins where coupled pairs turned first (``start_motion``), by
#: whether the shoulder's pair (q1, q3) and the wrist's (q5, q7) moved.
TURNED = {(True, False): "shoulder pair turned first, ", (False, True): "wrist pair turned first, ",
          (True, True): "both pairs turned first, "}
#: How ``JointPath.found_by`` names the preferences tried from q0 with ``prefer="auto"``.
_PREFERENCE = {"start": "q0's arm angle held, ", "middle": "arm angle mid-range, "}


def _named(jp: JointPath, tries: list, i: int = 0, before: str = "") -> JointPath:
    """``jp`` (found by :func:`_follow_refining` with preference ``tries[i]``) with its
    ``found_by`` naming the preference where there was a choice, after ``before``."""
    return replace(jp, found_by=before + (_PREFERENCE[tries[i].prefer] if len(tries) > 1 else "") + jp.found_by)


def _preferences(opts: FollowOptions) -> list:
    """The options of each preference tried in turn: from q0 without a preference, holding q0's
    arm angle and then keeping it mid-range; else ``opts`` alone."""
    if opts.q0 is not None and opts.prefer == "auto" and opts.preferred_psi is None and opts.elbow is None:
        return [replace(opts, prefer="start"), replace(opts, prefer="middle")]
    return [opts]


def _follow_from(arm, path: CartesianPath, opts: FollowOptions, grid: bool = True) -> JointPath:
    """Stages 1-6 with each preference, the greedy seed after the first refusal for a jump (see
    the module docstring; else after the last refusal), then, if a jump refused it (and
    ``grid``), the joint grid's (:mod:`planner.follow.joint_grid`); then the whole path with
    every interval cut: the greedy seed and the first preference, refined (stage 7)."""
    tries = _preferences(opts)
    errors = []
    seeded, greedy_tried, memo = None, False, {}
    # each preference as sampled first, then each with the sampling refined where it jumped;
    # from q0, the greedy seed as soon as the first of them is refused for a jump
    attempts = [(i, 0) for i in range(len(tries))] + ([(i, MAX_REFINEMENTS) for i in range(len(tries))] if len(tries) > 1 else [])
    as_sampled = {}  # a preference's refusal as sampled, where the refinement of it resumes
    for n, (i, rounds) in enumerate(attempts):
        if n == 1 and errors[-1].reason == "verification":  # (opts.q0 is set: without it the first refusal is raised)
            greedy_tried = True
            seeded = from_greedy(arm, path, opts, memo=memo)
            if seeded is not None:
                return replace(seeded, found_by="greedy seed")
        try:
            if len(tries) > 1 and rounds == 0:
                result = as_sampled[i] = _attempt(arm, path, tries[i])
                if isinstance(result, JointPath):
                    return replace(result, found_by=_PREFERENCE[tries[i].prefer] + "as sampled")
                raise result[0]
            return _named(_follow_refining(arm, path, tries[i], rounds if len(tries) > 1 else MAX_REFINEMENTS, as_sampled.get(i)),
                          tries, i)
        except InfeasiblePathError as exc:
            if opts.q0 is None or exc.reason in ("start configuration", "unreachable"):
                raise
            errors.append(exc)
            if exc.reason != "verification":
                break  # the corridor's refusal does not depend on the preference
    if not greedy_tried:
        seeded = from_greedy(arm, path, opts, memo=memo) if opts.q0 is not None else None
    jumped = any(e.reason == "verification" for e in errors)  # (else the exact sets refused: no grid path exists)
    how = "greedy seed"
    if seeded is None and opts.q0 is not None and jumped and grid:
        seeded, how = from_joint_grid(arm, path, opts), "joint grid"
    if seeded is not None:
        return replace(seeded, found_by=how)
    error = errors[len(tries)] if len(errors) > len(tries) else errors[0]  # the first preference, refined
    coarse = MIN_STEP_RATIO * UNIFORM_PARTS * (1 - 1e-9)
    if jumped and path.n_samples <= UNIFORM_MAX_SAMPLES and np.all(
            path.step_ratio > coarse):
        finer = path.refined(np.arange(path.n_samples - 1), UNIFORM_PARTS)
        seeded = from_greedy(arm, finer, opts) if opts.q0 is not None else None
        if seeded is not None:
            return replace(seeded, found_by="every interval cut, greedy seed")
        try:  # (the other preference never followed what these two did not, on the suites)
            return _named(_follow_refining(arm, finer, tries[0], MAX_REFINEMENTS), tries, 0, "every interval cut, ")
        except InfeasiblePathError:
            pass
    seeded = from_greedy(arm, path, opts, adaptive=True, memo=memo) if opts.q0 is not None else None
    if seeded is not None:  # last: the greedy seed with the path cut where the greedy follower stepped too far
        return replace(seeded, found_by="greedy seed, cut where it stepped too far")
    raise error


def _attempt(arm, path: CartesianPath, opts: FollowOptions):
    """:func:`_follow`, with the corridor's refusal from q0 returned as a refusal that cut
    nothing (the greedy may still try) instead of raised."""
    try:
        return _follow(arm, path, opts)
    except InfeasiblePathError as exc:
        if opts.q0 is None or exc.reason != "joint limits":
            raise
        return exc, np.zeros(0, dtype=np.int64), np.inf


def _follow_refining(arm, path: CartesianPath, opts: FollowOptions, rounds: int, first=None) -> JointPath:
    """:func:`_follow`, with the intervals where the joints step too far cut finer and tried
    again up to ``rounds`` times (stage 6 of the module docstring); raises the last refusal.
    ``first``: the refusal of the path as sampled (:func:`_attempt`), when it was tried before."""
    last = np.inf
    for attempt in range(rounds + 1):
        result = first if attempt == 0 and first is not None else _attempt(arm, path, opts)
        if isinstance(result, JointPath):
            return replace(result, found_by="refined" if attempt else "as sampled")
        error, fast, jump = result
        coarse = MIN_STEP_RATIO * REFINE_PARTS * (1 - 1e-9)
        fast = fast[path.step_ratio[fast] > coarse]
        if not len(fast) or attempt == rounds or jump > REFINE_PROGRESS * last:
            break  # nothing left to cut, or cutting does not shrink the jump: the joints do jump
        last = jump
        near = np.unique(np.clip(np.concatenate([fast - 1, fast, fast + 1]), 0, path.n_samples - 2))
        path = path.refined(near[path.step_ratio[near] > coarse], REFINE_PARTS)
    raise error


def _follow(arm, path: CartesianPath, opts: FollowOptions):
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
