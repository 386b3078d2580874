"""Stage 3's refusal of a path: where the furthest branch's corridor stops and which joints
(or keep-out zones) block each candidate branch there, as an :class:`InfeasiblePathError`."""

from __future__ import annotations

import numpy as np

from kinematics.angles import TWO_PI
from kinematics.branches import BRANCHES, branch_index, branch_name
from kinematics.obstacles import body_clearance

from ..errors import InfeasiblePathError
from .samples import Samples

__all__ = ["infeasible", "BLOCKING_SAMPLES"]

#: Arm angles tried per sample to name the joints that block a branch.
BLOCKING_SAMPLES = 361


def _blockers(arm, smp: Samples, k, window, row, margin) -> tuple:
    """(1-based joints, keep-out zone names) that block branch ``row`` at sample k over the
    chi window (lo, hi): those out of bounds at every arm angle tried, else the most often."""
    lo, hi = window
    c = smp.c[k]
    if not np.isfinite(lo) or hi - lo >= TWO_PI:
        lo, hi = -np.pi + c, np.pi + c
    chi = np.linspace(lo, hi, BLOCKING_SAMPLES)
    poses = np.broadcast_to(smp.poses[k], (len(chi), 4, 4))
    q = arm.ik_branch(poses, chi - c, row, "x" if smp.use_x[k] else "z")
    bad = (q < arm.joint_window[0] + margin) | (q > arm.joint_window[1] - margin)  # (n, 7)
    if smp.keep_out:
        bad = np.concatenate([bad, body_clearance(arm, q, smp.keep_out, smp.body) < smp.margin], axis=1)
    always = np.flatnonzero(bad.all(axis=0))
    if not len(always):
        frac = bad.mean(axis=0)
        always = [j for j in np.flatnonzero(frac >= frac.max() - 1e-12) if frac[j] > 0]
    return [int(j) + 1 for j in always if j < 7], [smp.keep_out[j - 7].name for j in always if j >= 7]


def infeasible(arm, smp: Samples, corridor, candidates, margin) -> InfeasiblePathError:
    """Stage 3's refusal: where the last branch stops and which joints (and keep-out zones)
    block each one."""
    path = smp.path
    k = int(max(corridor.dead[r] for r in candidates))
    blocking, zones = {}, {}
    for r in candidates:
        kb = int(corridor.dead[r])
        win = corridor.window.get(r, (-np.inf, np.inf))
        b = tuple(int(v) for v in BRANCHES[r])
        blocking[b], zones[b] = _blockers(arm, smp, kb, win, r, margin)
    best = tuple(int(v) for v in BRANCHES[max(candidates, key=lambda r: int(corridor.dead[r]))])

    def what(b):
        names = [arm.joint_label(j - 1) for j in blocking[b]] + [f"keep-out zone '{z}'" for z in zones[b]]
        return ", ".join(names) or "no single joint or zone"

    detail = "\n".join(f"  branch {branch_name(b)} stops before sample {int(corridor.dead[branch_index(b)])}: blocked by {what(b)}"
                       for b in blocking)
    within = f"within the joint limits (margin {margin:g} rad)" + (" and out of the keep-out zones" if smp.keep_out else "")
    segment = int(path.segment_at(path.s[k])[0])  # (the last segment's at the final sample)
    return InfeasiblePathError(
        f"no branch follows the path to sample {k} (s = {path.s[k]:.4f}, on the segment from waypoint "
        f"{segment}) {within}: the furthest, {branch_name(best)}, is blocked there by {what(best)}"
        + (f"\n{detail}" if len(candidates) > 1 else ""),
        sample=k, s=float(path.s[k]), waypoint=segment, blocking=blocking, zones=zones,
        reason="joint limits" if blocking[best] or not zones[best] else "keep-out",
    )
