"""Follow a Cartesian path with one consistent branch and an arm angle chosen by a QP.

:func:`follow_path` runs these stages, each a function below (all sample-batched):

1. :func:`_samples`: the pose geometry of every sample (unreachable samples raise, naming
   their waypoint); the reference per sample (z, or x near the z0 axis, with hysteresis;
   :mod:`planner.follow.references`) and the chi offsets that make the arm angle continuous;
   the exact feasible arm angles of every sample and branch (``arm.feasible_arm_angles``,
   with the joint margin), as runs.
2. :func:`_start`: the branch fixed by the caller or by a start configuration q0 (then the
   start's chi too).
3. the corridor of every candidate branch (:mod:`planner.follow.corridor`); if none
   continues to the end, :func:`_infeasible` says where and which joints block each branch.
4. :func:`_rank`: the branches that can follow the path, by cost ``-mean margin of the
   guess to the ends of its feasible run + mean distance to the preferred arm angle`` (the
   second term only when a preference is given).
5. :func:`planner.follow.verify.optimise` (the QP, :mod:`planner.follow.qp`, as a sequential
   QP on the true joint motion) and :func:`planner.follow.verify.verify` (IK at every sample;
   every joint inside its limits, no joint step above ``max_joint_step``, FK equal to the
   sample pose), in order of cost: the first branch that verifies is returned.
6. If none does and some joint stepped beyond ``max_joint_step``, the intervals where it did
   (and their neighbours) are cut into ``REFINE_PARTS`` and stages 1-5 run again, at most
   ``MAX_REFINEMENTS`` times and down to ``MIN_STEP_RATIO`` of the default step: a path is
   refused for a jump only where the joints jump at that resolution. The returned
   :class:`JointPath` then has the inserted samples too (its ``s`` and ``cartesian``).

With a start configuration q0 and no ``preferred_psi``, the arm angle is held near q0's
(the QP's pull and the branch cost); a q0 with an exactly singular shoulder or wrist is on
two (four) branches, and the first step leaves it the way the damped least squares step
from q0 does (:func:`kinematics.numerical.dls_ik`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from kinematics import SRSArm
from kinematics.angles import TWO_PI, wrap_angle
from kinematics.arm_angle import geometry_offset
from kinematics.branches import BRANCHES, branch_index, branch_name
from kinematics.errors import InvalidArgumentError, Status
from kinematics.geometry import self_motion_geometry
from kinematics.ik import continue_through_singular
from kinematics.ik.singular import SINGULAR_SINE
from kinematics.numerical import dls_ik, greedy_follow

from ..errors import InfeasiblePathError
from ..path import CartesianPath
from .corridor import TIE, backtrack, bounds_around, propagate
from .joint_path import JointPath
from .options import FollowOptions
from .references import chi_offsets, choose_references
from .verify import Candidate, optimise, verify

__all__ = ["follow_path"]

#: Feasible runs kept per sample and branch.
MAX_RUNS = 6
#: Poses per call of the feasible sets (their intermediate arrays take ~10 kB a pose: chunks
#: keep the peak memory of a long path bounded).
FEASIBILITY_CHUNK = 2048
#: Arm angles tried per sample to name the joints that block a branch.
BLOCKING_SAMPLES = 361
#: Where the joints of every candidate step beyond the jump threshold between two samples,
#: those intervals (and their neighbours) are cut into this many and the path planned again ...
REFINE_PARTS = 4
#: ... at most this many times, and never below this fraction of the default sampling step
#: (1/256 of 5 mm and 0.5 degrees: 0.02 mm and 0.002 degrees).
MAX_REFINEMENTS = 4
MIN_STEP_RATIO = 1.0 / 256
#: Arm angles tried for the first step away from a singular start configuration.
LEAVING_SAMPLES = 801


@dataclass(frozen=True)
class _Samples:
    """Per-sample arrays of a path: poses (N, 4, 4), use_x (N,) bool, phi and c (N,) radians
    (chi = psi + c), and the feasible runs (N, 8, MAX_RUNS) of psi per branch."""

    path: CartesianPath
    poses: np.ndarray
    use_x: np.ndarray
    phi: np.ndarray
    c: np.ndarray
    run_lo: np.ndarray
    run_hi: np.ndarray


def _samples(arm, path: CartesianPath, opts: FollowOptions) -> _Samples:
    """Stage 1: geometry, references, chi offsets and feasible runs of every sample."""
    poses = path.poses
    geo = self_motion_geometry(arm, arm.flange_pose(poses), "z")
    bad = np.flatnonzero((geo.status != Status.OK) & (geo.status != Status.SINGULAR_REFERENCE))
    if len(bad):
        raise _unreachable(arm, path, geo, bad)
    w_hat = geo.w / geo.w_norm[:, None]
    use_x = choose_references(np.hypot(w_hat[:, 0], w_hat[:, 1]), opts.switch_to_x, opts.switch_to_z)
    phi = geometry_offset(geo)  # Eq. (36), from the geometry at hand (arm.reference_offset recomputes it)
    run_lo = np.empty((len(poses), 8, MAX_RUNS))
    run_hi = np.empty((len(poses), 8, MAX_RUNS))
    for flag, ref in ((False, "z"), (True, "x")):
        rows = np.flatnonzero(use_x == flag)
        for part in np.array_split(rows, -(-len(rows) // FEASIBILITY_CHUNK)) if len(rows) else ():
            fa = arm.feasible_arm_angles(poses[part], ref, margin=opts.joint_margin)
            run_lo[part], run_hi[part] = fa.runs(MAX_RUNS)
    return _Samples(path, poses, use_x, phi, chi_offsets(use_x, phi), run_lo, run_hi)


def _unreachable(arm, path: CartesianPath, geo, bad) -> InfeasiblePathError:
    """The refusal of a path that leaves the arm's reach: the first waypoint out of reach if a
    waypoint itself is, else the first sample; with its distance from the shoulder (m) and the
    arm's reach, and a hint when the numbers suggest millimetres given for metres."""
    out = np.flatnonzero(np.isin(path.sample_of_waypoint, bad))
    k = int(path.sample_of_waypoint[out[0]]) if len(out) else int(bad[0])
    where = (f"waypoint {int(out[0])} at {_xyz(path.poses[k, :3, 3])} m" if len(out) else
             f"sample {k} (s = {path.s[k]:.4f}, on the segment from waypoint {path.waypoint_of(k)}) at "
             f"{_xyz(path.poses[k, :3, 3])} m")
    if int(geo.status[k]) != Status.UNREACHABLE:
        why = Status.MESSAGES[int(geo.status[k])]
    else:
        near = float(np.hypot(arm.d3 - arm.d5, arm.d4))
        far = float(np.hypot(arm.d3 + arm.d5, arm.d4))
        dist = float(geo.w_norm[k])
        why = (f"its wrist centre would be {dist:.3f} m from the shoulder, and the {arm.name} reaches "
               f"{near:.3f} to {far:.3f} m")
        if dist > 10 * far:
            why += " (positions are metres: were millimetres given?)"
    return InfeasiblePathError(f"{where} is not reachable: {why}", sample=k, s=float(path.s[k]),
                               waypoint=int(out[0]) if len(out) else path.waypoint_of(k), reason="unreachable")


def _xyz(p) -> str:
    """A position as '(x, y, z)' with millimetre resolution."""
    return "(" + ", ".join(f"{float(v):.3f}" for v in p) + ")"


def _start(arm, smp: _Samples, opts: FollowOptions):
    """Stage 2: (candidate rows or None for all, start (rows, chi0) or None), checking q0
    against the path. A q0 with an exactly singular shoulder (wrist) lies on both shoulder
    (wrist) branches: the path may leave it on either, so both are candidates."""
    fixed = None if opts.branch is None else [opts.branch]
    if opts.q0 is None:
        return fixed, None
    q0 = opts.q0
    T0 = arm.fk(q0)
    dp = np.linalg.norm(T0[:3, 3] - smp.poses[0, :3, 3])
    dr = np.linalg.norm(T0[:3, :3] - smp.poses[0, :3, :3])
    if dp > 1e-6 or dr > 1e-6:
        raise InfeasiblePathError(
            f"q0 does not reproduce the first pose (position error {dp:.3g} m, rotation matrix difference "
            f"{dr:.3g}, Frobenius norm; both must be within 1e-6)",
            sample=0, s=0.0, waypoint=0, reason="start configuration",
        )
    if not arm.within_limits(q0):
        raise InfeasiblePathError("q0 is outside the joint limits", sample=0, s=0.0, waypoint=0, reason="start configuration")
    rows = _start_rows(arm, q0)
    if fixed is not None and fixed[0] not in rows:
        raise InfeasiblePathError(
            f"q0 is on branch {' or '.join(branch_name(r) for r in rows)}, not the requested {branch_name(fixed[0])}",
            sample=0, s=0.0, waypoint=0, reason="start configuration",
        )
    rows = fixed if fixed is not None else rows
    psi0 = float(arm.arm_angle(q0, "x" if smp.use_x[0] else "z"))
    return rows, (rows, psi0 + smp.c[0])


def _start_rows(arm, q0) -> list:
    """The branch rows a start configuration lies on: one, or two (four) where the shoulder
    and/or the wrist is exactly singular (|sin| below SINGULAR_SINE: either sign is q0's)."""
    theta = arm.to_chain(q0)
    signs = [np.array(arm.branch(q0))]
    for axis, joint in ((0, 1), (2, 5)):
        if abs(np.sin(theta[joint])) < SINGULAR_SINE:
            signs += [np.where(np.arange(3) == axis, -b, b) for b in signs]
    return sorted({branch_index(b) for b in signs})


def _blocking_joints(arm, smp: _Samples, k, window, row, margin):
    """1-based joints that block branch ``row`` at sample k, over the chi window (lo, hi)."""
    lo, hi = window
    c = smp.c[k]
    if not np.isfinite(lo) or hi - lo >= TWO_PI:
        lo, hi = -np.pi + c, np.pi + c
    chi = np.linspace(lo, hi, BLOCKING_SAMPLES)
    poses = np.broadcast_to(smp.poses[k], (len(chi), 4, 4))
    q = arm.ik_branch(poses, chi - c, row, "x" if smp.use_x[k] else "z")
    bad = (q < arm.lower + margin) | (q > arm.upper - margin)  # (n, 7)
    always = np.flatnonzero(bad.all(axis=0))
    if len(always):
        return [int(j) + 1 for j in always]
    frac = bad.mean(axis=0)
    return [int(j) + 1 for j in np.flatnonzero(frac >= frac.max() - 1e-12) if frac[j] > 0]


def _infeasible(arm, smp: _Samples, corridor, candidates, margin) -> InfeasiblePathError:
    """Stage 3's refusal: where the last branch stops and which joints block each one."""
    path = smp.path
    k = int(max(corridor.dead[r] for r in candidates))
    blocking = {}
    for r in candidates:
        kb = int(corridor.dead[r])
        win = corridor.window.get(r, (-np.inf, np.inf))
        blocking[tuple(int(v) for v in BRANCHES[r])] = _blocking_joints(arm, smp, kb, win, r, margin)
    best = max(candidates, key=lambda r: int(corridor.dead[r]))
    joints = lambda js: ", ".join(f"q{j}" for j in js) or "no single joint"  # noqa: E731
    detail = "\n".join(
        f"  branch {branch_name(b)} stops at sample {int(corridor.dead[branch_index(b)])}: blocked by {joints(j)}"
        for b, j in blocking.items()
    )
    return InfeasiblePathError(
        f"no branch follows the path beyond sample {k} (s = {path.s[k]:.4f}, on the segment from waypoint "
        f"{path.waypoint_of(k)}) within the joint limits (margin {margin:g} rad): the furthest, "
        f"{branch_name(best)}, is blocked there by {joints(blocking[tuple(int(v) for v in BRANCHES[best])])}"
        + (f"\n{detail}" if len(candidates) > 1 else ""),
        sample=k, s=float(path.s[k]), waypoint=path.waypoint_of(k), blocking=blocking, reason="joint limits",
    )


def _rank(arm, smp: _Samples, corridor, alive, pref_chi, opts: FollowOptions, start=None) -> list:
    """Stage 4: a :class:`Candidate` per branch that can follow the path, cheapest first.

    With a start configuration and no preference the arm angle is held at the start's (from
    a singular start: at the one it leaves by, :func:`_leaving_chi`)."""
    N = len(smp.c)
    singular_start = start is not None and len(_start_rows(arm, opts.q0)) > 1 and N > 1
    hold = start is not None and opts.prefer != "middle"
    ranked = []
    for r in alive:
        pref = pref_chi
        if pref is None and hold:
            pref = np.full(N, start[1])
            if singular_start:
                pref[1:] = _leaving_chi(arm, smp, r, start[1], opts.q0, opts.max_psi_step)
        target = pref if pref is not None else np.zeros(N) + smp.c  # first pass: nearest to psi = 0
        chi_bar = backtrack(corridor, r, target, opts.max_psi_step)
        lo, hi = bounds_around(smp.run_lo, smp.run_hi, smp.c, chi_bar, r)
        if pref is None:  # then pull towards the middle of each sample's feasible run
            target = np.where(np.isfinite(hi - lo) & (hi - lo < TWO_PI * 1.5), 0.5 * (lo + hi), chi_bar)
        margin = np.minimum(chi_bar - lo, hi - chi_bar)
        cost = -np.mean(np.minimum(margin, np.pi))
        if pref is not None:
            cost += np.mean(np.abs(chi_bar - pref))
        fixed = 0 if start is None else (2 if singular_start else 1)
        ranked.append(Candidate(float(cost), r, chi_bar, lo, hi, target, fixed))
    ranked.sort(key=lambda cand: round(cand.cost / TIE))  # equal costs (to TIE): the lower row first
    return ranked


def _leaving_chi(arm, smp: _Samples, row, chi0, q0, max_step) -> float:
    """The chi of sample 1 by which a continuous path on branch ``row`` leaves the singular
    start q0 (within max_step of chi0). At a singular shoulder or wrist the coupled pair's
    split fixes that direction, in a neighbourhood too narrow for a grid: the damped least
    squares step from q0 to sample 1 finds it when it lands on ``row``; otherwise the arm
    angle on a grid whose joints are nearest q0 (largest joint difference)."""
    ref = "x" if smp.use_x[1] else "z"
    q1, _, ok = dls_ik(arm, smp.poses[1], q0)
    if ok and branch_index(arm.branch(q1)) == row:
        chi1 = float(arm.arm_angle(q1, ref)) + smp.c[1]
        chi1 += TWO_PI * round((chi0 - chi1) / TWO_PI)
        if abs(chi1 - chi0) <= max_step:
            return chi1
    chi = chi0 + np.linspace(-max_step, max_step, LEAVING_SAMPLES)
    poses = np.broadcast_to(smp.poses[1], (len(chi), 4, 4))
    q = arm.ik_branch(poses, chi - smp.c[1], row, ref)
    theta = arm.to_chain(q)
    for k in np.flatnonzero(np.abs(np.sin(theta[:, [1, 5]])).min(axis=1) < SINGULAR_SINE):
        q[k] = continue_through_singular(arm, np.stack([q0, q[k]]))[1]  # still singular: continue q0's split
    step = np.abs(wrap_angle(q - q0)).max(axis=1)
    return float(chi[np.argmin(np.where(np.isfinite(step), step, np.inf))])


def _preferred_chi(smp: _Samples, opts: FollowOptions):
    """The preferred arm angle per sample in chi (N,), or None."""
    pz = opts.preferred_per_waypoint(len(smp.path.waypoints))
    if pz is None:
        return None
    pz_k = np.interp(smp.path.s, np.arange(len(pz)), np.unwrap(pz))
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
        ``relinearize``, ``switch_to_x``, ``switch_to_z``).

    Returns the :class:`JointPath` (with the samples inserted where the joints moved too fast
    between the path's own, see the module docstring). Raises :class:`~planner.errors.InfeasiblePathError` (with the
    sample, s, waypoint and the blocking joints per branch) if no branch follows the path, and
    :class:`~kinematics.errors.InvalidArgumentError` for a bad option.
    """
    opts = FollowOptions.build(options, **overrides)
    if not isinstance(path, CartesianPath):
        raise InvalidArgumentError(f"path must be a CartesianPath, got {type(path).__name__}", argument="path")
    tries = [opts]
    if opts.q0 is not None and opts.prefer == "auto" and opts.preferred_psi is None:
        tries = [replace(opts, prefer="start"), replace(opts, prefer="middle")]
    errors = []
    for o in tries:
        try:
            return _follow_refining(arm, path, o)
        except InfeasiblePathError as exc:
            if opts.q0 is None or exc.reason in ("start configuration", "unreachable"):
                raise
            errors.append(exc)
    seeded = _from_greedy(arm, path, opts)
    if seeded is not None:
        return seeded
    raise errors[0]


def _follow_refining(arm, path: CartesianPath, opts: FollowOptions) -> JointPath:
    """:func:`_follow`, with the intervals where the joints step too far cut finer and tried
    again (stage 6 of the module docstring); raises the last refusal."""
    for attempt in range(MAX_REFINEMENTS + 1):
        try:
            result = _follow(arm, path, opts)
        except InfeasiblePathError as exc:
            if opts.q0 is None or exc.reason != "joint limits":
                raise
            result = (exc, np.zeros(0, dtype=np.int64))  # the corridor's refusal: the greedy may still try
        if isinstance(result, JointPath):
            return result
        error, fast = result
        coarse = MIN_STEP_RATIO * REFINE_PARTS * (1 - 1e-9)
        fast = fast[path.step_ratio[fast] > coarse]
        if not len(fast) or attempt == MAX_REFINEMENTS:
            break
        near = np.unique(np.clip(np.concatenate([fast - 1, fast, fast + 1]), 0, path.n_samples - 2))
        path = path.refined(near[path.step_ratio[near] > coarse], REFINE_PARTS)
    raise error


def _from_greedy(arm, path: CartesianPath, opts: FollowOptions) -> JointPath | None:
    """The last resort from a start configuration: the arm angles of the greedy numerical
    follower (:func:`kinematics.numerical.greedy_follow`, damped least squares from q0, each
    sample seeded from the last) as the QP's first guess, or as they are if the QP's result
    does not verify; verified like any other. None if the greedy path fails, changes branch
    (passes through a shoulder or wrist singularity) or does not verify."""
    g = greedy_follow(arm, path.poses, opts.q0, max_joint_step=opts.max_joint_step, margin=opts.joint_margin)
    if not g.ok:
        return None
    theta = arm.to_chain(g.q)
    regular = np.abs(np.sin(theta[:, [1, 5]])).min(axis=1) >= SINGULAR_SINE
    rows = {branch_index(b) for b in arm.branch(g.q[regular])}
    if len(rows) != 1 or (opts.branch is not None and opts.branch not in rows):
        return None
    row = rows.pop()
    smp = _samples(arm, path, opts)
    psi = np.where(smp.use_x, arm.arm_angle(g.q, "x"), arm.arm_angle(g.q, "z"))
    chi = np.unwrap(psi + smp.c)
    lo, hi = bounds_around(smp.run_lo, smp.run_hi, smp.c, chi, row)
    start = ([row], chi[0])
    cand = Candidate(0.0, row, chi, np.minimum(lo, chi), np.maximum(hi, chi), chi, 1)
    out = verify(arm, smp, row, optimise(arm, smp, cand, start, opts), opts.q0, opts.max_joint_step)
    if not out.ok:
        out = verify(arm, smp, row, chi, opts.q0, opts.max_joint_step)
    if not out.ok:
        return None
    feasible = propagate(smp.run_lo, smp.run_hi, smp.c, opts.max_psi_step).dead == -1
    feasible[row] = True
    return _joint_path(path, smp, out, row, feasible)


def _joint_path(path: CartesianPath, smp: _Samples, out, row: int, feasible_branches) -> JointPath:
    """The :class:`JointPath` of a verified outcome on branch ``row``."""
    return JointPath(
        s=path.s.copy(), poses=smp.poses, q=out.q, psi=out.psi, reference=np.where(smp.use_x, "x", "z"),
        branch=BRANCHES[row].copy(), arc_length=path.arc_length.copy(), chi=out.chi,
        feasible_branches=feasible_branches, cartesian=path,
    )


def _follow(arm, path: CartesianPath, opts: FollowOptions):
    """One attempt at the path as sampled: the JointPath, or (the error, the sample intervals
    where the best candidates' joints stepped beyond the jump threshold)."""
    smp = _samples(arm, path, opts)
    pref_chi = _preferred_chi(smp, opts)
    fixed_rows, start = _start(arm, smp, opts)
    candidates = fixed_rows if fixed_rows is not None else list(range(8))
    corridor = propagate(smp.run_lo, smp.run_hi, smp.c, opts.max_psi_step, start, rows=candidates)
    alive = [r for r in candidates if corridor.dead[r] < 0]
    if not alive:
        raise _infeasible(arm, smp, corridor, candidates, opts.joint_margin)
    feasible_branches = corridor.dead == -1
    ranked = _rank(arm, smp, corridor, alive, pref_chi, opts, start)
    del corridor  # its sets (a few hundred bytes a sample and branch) are not needed any more
    failures, fast = [], []
    for cand in ranked:
        chi = optimise(arm, smp, cand, start, opts)
        out = verify(arm, smp, cand.row, chi, opts.q0 if start is not None else None, opts.max_joint_step)
        if out.ok:
            break
        failures.append(f"branch {branch_name(cand.row)}: {out.failure}")
        fast.append(out.fast)
    else:
        error = InfeasiblePathError("no planned path passed verification: " + "; ".join(failures), reason="verification")
        return error, np.unique(np.concatenate(fast)).astype(np.int64)
    return _joint_path(path, smp, out, cand.row, feasible_branches)
