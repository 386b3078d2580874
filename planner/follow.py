"""Follow a Cartesian path with one consistent branch and an arm angle chosen by a QP.

Steps (all sample-batched):

1. the geometry of every sample (unreachable samples raise, naming their waypoint);
2. the reference per sample (z, or x near the z0 axis, with hysteresis;
   :mod:`planner.references`) and chi offsets making the arm angle continuous;
3. the exact feasible arm angles of every sample and branch (``arm.feasible_arm_angles``,
   with the joint margin);
4. the corridor of every branch (:mod:`planner.corridor`); the caller may fix the branch or
   give a start configuration q0 (branch and psi0 then come from q0);
5. the branch of least cost among those that can follow the path: ``cost = -mean margin of
   the guess to the ends of its feasible run + mean distance to the preferred arm angle``
   (the second term only when a preference is given);
6. the QP (:mod:`planner.arm_angle_qp`), re-linearised ``relinearize`` times;
7. IK at every sample and verification: every joint inside its limits, no joint step above
   ``max_joint_step``, FK equal to the sample pose to 1e-9. A path that fails is never
   returned: the next branch in order of cost is tried, and if none verifies the error lists
   what failed on each.
"""

from __future__ import annotations

import numpy as np

from kinematics import BRANCHES, branch_index, wrap_angle
from kinematics.reference_attitude import Status, self_motion_geometry
from kinematics.self_motion import self_motion_rates
from kinematics.arm_angle import offset_from_frames
from kinematics.reference_attitude import local_frame

from .arm_angle_qp import QPWeights, solve_arm_angle_qp
from .corridor import backtrack, bounds_around, propagate
from .errors import InfeasiblePathError
from .joint_path import JointPath, branch_joints
from .path import CartesianPath
from .references import SWITCH_TO_X, SWITCH_TO_Z, chi_offsets, choose_references

__all__ = ["follow_path"]

_TWO_PI = 2.0 * np.pi


def _branch_name(row):
    s, e, w = BRANCHES[row]
    f = lambda v: "+" if v > 0 else "-"  # noqa: E731
    return f"(shoulder {f(s)}, elbow {f(e)}, wrist {f(w)})"


def _blocking_joints(arm, pose, use_x, c, window, row, margin):
    """1-based joints that block branch ``row`` at a sample, over the chi window (lo, hi)."""
    lo, hi = window
    if not np.isfinite(lo) or hi - lo >= _TWO_PI:
        lo, hi = -np.pi + c, np.pi + c
    chi = np.linspace(lo, hi, 361)
    res = arm.ik(np.broadcast_to(pose, (len(chi), 4, 4)), wrap_angle(chi - c), "x" if use_x else "z")
    q = res.q[:, row]
    bad = (q < arm.lower + margin) | (q > arm.upper - margin)  # (n, 7)
    always = np.flatnonzero(bad.all(axis=0))
    if len(always):
        return [int(j) + 1 for j in always]
    frac = bad.mean(axis=0)
    return [int(j) + 1 for j in np.flatnonzero(frac >= frac.max() - 1e-12) if frac[j] > 0]


def follow_path(
    arm,
    path: CartesianPath,
    *,
    branch=None,
    q0=None,
    preferred_psi=None,
    max_psi_step: float = 0.05,
    joint_margin: float = 0.01,
    max_joint_step: float = 0.2,
    weights: QPWeights | None = None,
    relinearize: int = 2,
    switch_to_x: float = SWITCH_TO_X,
    switch_to_z: float = SWITCH_TO_Z,
) -> JointPath:
    """Plan joint values along ``path`` (see the module docstring).

    Parameters
    ----------
    branch : (3,) signs (shoulder, elbow, wrist) or None
        Fix the branch; None chooses it (or takes it from q0).
    q0 : (7,) robot joint values or None
        Start configuration; must reproduce the first pose (1e-6 m / rad).
    preferred_psi : float, (M,) per waypoint, or None
        Elbow preference as psi_z (radians), interpolated along s; pulls the QP and the branch cost.
    max_psi_step : float
        Largest change of the (continuous) arm angle between samples, radians.
    joint_margin : float
        The corridor keeps every joint this far (radians) inside its limits.
    max_joint_step : float
        Largest accepted joint change between consecutive samples, radians (the jump check).
    """
    weights = weights or QPWeights()
    poses = path.poses
    N = len(poses)
    flange = arm.flange_pose(poses)
    geo = self_motion_geometry(arm, flange, "z")
    bad = np.flatnonzero((geo.status != Status.OK) & (geo.status != Status.SINGULAR_REFERENCE))
    if len(bad):
        k = int(bad[0])
        raise InfeasiblePathError(
            f"sample {k} (s = {path.s[k]:.4f}, on the segment from waypoint {path.waypoint_of(k)}) is not "
            f"reachable: {Status.MESSAGES[int(geo.status[k])]}",
            sample=k, s=float(path.s[k]), waypoint=path.waypoint_of(k), reason="unreachable",
        )
    w_hat = geo.w / geo.w_norm[:, None]
    kz = np.hypot(w_hat[:, 0], w_hat[:, 1])
    use_x = choose_references(kz, switch_to_x, switch_to_z)
    Fz, _ = local_frame(w_hat, np.zeros(N, bool))
    Fx, _ = local_frame(w_hat, np.ones(N, bool))
    phi = np.where(kz < 1e-12, 0.0, offset_from_frames(Fz, Fx))
    c = chi_offsets(use_x, phi)

    # feasible runs per sample and branch
    R = 6
    run_lo = np.empty((N, 8, R))
    run_hi = np.empty((N, 8, R))
    for flag, ref in ((False, "z"), (True, "x")):
        m = use_x == flag
        if np.any(m):
            fa = arm.feasible_arm_angles(poses[m], ref, margin=joint_margin)
            lo, hi = fa.runs(R)
            run_lo[m], run_hi[m] = lo, hi

    # preferred arm angle, per sample, in chi
    pref_chi = None
    if preferred_psi is not None:
        pz = np.asarray(preferred_psi, dtype=float)
        if pz.ndim == 0:
            pz = np.full(len(path.waypoints), float(pz))
        if pz.shape != (len(path.waypoints),) or not np.all(np.isfinite(pz)):
            raise ValueError(f"preferred_psi must be a finite scalar or one value per waypoint ({len(path.waypoints)})")
        pz_k = np.interp(path.s, np.arange(len(pz)), np.unwrap(pz))
        pref_chi = np.where(use_x, pz_k + phi, pz_k) + c

    start = None
    fixed_row = None
    if branch is not None:
        fixed_row = branch_index(branch)
    if q0 is not None:
        q0 = np.asarray(q0, dtype=float)
        T0 = arm.fk(q0)
        dp = np.linalg.norm(T0[:3, 3] - poses[0, :3, 3])
        dr = np.linalg.norm(T0[:3, :3] - poses[0, :3, :3])
        if dp > 1e-6 or dr > 1e-6:
            raise InfeasiblePathError(
                f"q0 does not reproduce the first pose (position error {dp:.3g} m, rotation error {dr:.3g})",
                sample=0, s=0.0, waypoint=0, reason="start configuration",
            )
        if not arm.within_limits(q0):
            raise InfeasiblePathError("q0 is outside the joint limits", sample=0, s=0.0, waypoint=0, reason="start configuration")
        row0 = branch_index(arm.branch(q0))
        if fixed_row is not None and fixed_row != row0:
            raise InfeasiblePathError(
                f"q0 is on branch {_branch_name(row0)}, not the requested {_branch_name(fixed_row)}",
                sample=0, s=0.0, waypoint=0, reason="start configuration",
            )
        fixed_row = row0
        psi0 = float(arm.arm_angle(q0, "x" if use_x[0] else "z"))
        start = (row0, psi0 + c[0])

    candidates = [fixed_row] if fixed_row is not None else list(range(8))
    corridor = propagate(run_lo, run_hi, c, max_psi_step, start, rows=candidates)
    alive = [r for r in candidates if corridor.dead[r] < 0]
    feasible_branches = corridor.dead == -1  # (branches not propagated count as not shown feasible)
    if not alive:
        k = int(max(corridor.dead[r] for r in candidates))
        blocking = {}
        for r in candidates:
            kb = int(corridor.dead[r])
            win = corridor.window.get(r, (-np.inf, np.inf))
            blocking[tuple(int(v) for v in BRANCHES[r])] = _blocking_joints(arm, poses[kb], use_x[kb], c[kb], win, r, joint_margin)
        lines = "; ".join(
            f"branch {_branch_name(branch_index(b))} stops at sample {int(corridor.dead[branch_index(b)])}, blocked by joint(s) {j}"
            for b, j in blocking.items()
        )
        raise InfeasiblePathError(
            f"no branch continues beyond sample {k} (s = {path.s[k]:.4f}, on the segment from waypoint "
            f"{path.waypoint_of(k)}) within the joint limits (margin {joint_margin} rad): {lines}",
            sample=k, s=float(path.s[k]), waypoint=path.waypoint_of(k), blocking=blocking, reason="joint limits",
        )

    # candidate guesses and costs
    ranked = []
    for r in alive:
        target = pref_chi if pref_chi is not None else np.zeros(N) + c  # first pass: nearest to psi = 0
        chi_bar = backtrack(corridor, r, target, max_psi_step, run_lo, run_hi, c)
        lo, hi = bounds_around(run_lo, run_hi, c, chi_bar, r)
        if pref_chi is None:  # then pull towards the middle of each sample's feasible run
            target = np.where(np.isfinite(hi - lo) & (hi - lo < _TWO_PI * 1.5), 0.5 * (lo + hi), chi_bar)
        margin = np.minimum(chi_bar - lo, hi - chi_bar)
        cost = -np.mean(np.minimum(margin, np.pi))
        if pref_chi is not None:
            cost += np.mean(np.abs(chi_bar - pref_chi))
        ranked.append((cost, r, chi_bar, lo, hi, target))
    ranked.sort(key=lambda item: item[0])

    # the QP and the verification, in order of cost: the first branch that verifies is returned
    failures = []
    for _, row, chi_bar, lo, hi, target in ranked:
        result = _optimise_and_verify(
            arm, poses, use_x, c, row, chi_bar, lo, hi, target, start, q0, max_psi_step, max_joint_step,
            weights, relinearize,
        )
        if isinstance(result, tuple):
            q, psi, chi = result
            break
        failures.append(f"branch {_branch_name(row)}: {result}")
    else:
        raise InfeasiblePathError(
            "no planned path passed verification: " + "; ".join(failures), sample=None, reason="verification"
        )
    return JointPath(
        s=path.s.copy(), poses=poses, q=q, psi=psi, reference=np.where(use_x, "x", "z"),
        branch=BRANCHES[row].copy(), arc_length=path.arc_length.copy(), chi=chi, feasible_branches=feasible_branches,
        cartesian=path,
    )


def _optimise_and_verify(arm, poses, use_x, c, row, chi_bar, lo, hi, target, start, q0, max_psi_step,
                         max_joint_step, weights, relinearize):
    """QP on one branch, IK and verification; returns (q, psi, chi) or a string saying what failed."""
    # keep the QP away from the run ends where the guess allows it
    shrink = np.minimum(0.02, 0.25 * (hi - lo))
    qlo = np.minimum(lo + shrink, chi_bar)
    qhi = np.maximum(hi - shrink, chi_bar)
    chi_bar = chi_bar.copy()
    if start is not None:
        qlo[0] = qhi[0] = chi_bar[0] = start[1]
    chi = chi_bar.copy()
    for _ in range(max(1, relinearize)):
        psi = wrap_angle(chi - c)
        q_bar = branch_joints(arm, poses, psi, use_x, BRANCHES[row])
        J = self_motion_rates(arm, q_bar)  # dq/dpsi at the current guess
        J = np.where(np.isfinite(J), J, 0.0)
        new = solve_arm_angle_qp(chi, q_bar, J, qlo, qhi, target, max_psi_step, weights)
        done = np.max(np.abs(new - chi)) < 1e-10
        chi = new
        if done:
            break
    psi = wrap_angle(chi - c)
    q = branch_joints(arm, poses, psi, use_x, BRANCHES[row])
    if start is not None:
        q[0] = q0
    inside = arm.within_limits(q)
    if not inside.all():
        return f"joint limits violated at sample {int(np.flatnonzero(~inside)[0])}"
    steps = np.abs(wrap_angle(np.diff(q, axis=0)))
    if steps.size and steps.max() > max_joint_step:
        k, j = np.unravel_index(np.argmax(steps), steps.shape)
        return f"joint {j + 1} jumps {steps[k, j]:.3f} rad between samples {k} and {k + 1}"
    fk = arm.fk(q)
    err = max(np.abs(fk[:, :3, 3] - poses[:, :3, 3]).max(), np.abs(fk[:, :3, :3] - poses[:, :3, :3]).max())
    if err > 1e-9:
        return f"FK deviates from the path by {err:.2e}"
    return q, psi, chi
