"""Stage 2 of following: a start configuration q0 checked against the path, the branches it
lies on (two or four at a singular shoulder or wrist) and the first step off a singular one."""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar

from kinematics.angles import TWO_PI, wrap_angle
from kinematics.branches import branch_index, branch_name
from kinematics.ik import continue_through_singular
from kinematics.ik.singular import SINGULAR_SINE, pair_sines
from kinematics.numerical import dls_ik

from ..errors import InfeasiblePathError
from .options import FollowOptions
from .samples import Samples

__all__ = ["start_of", "start_rows", "leaving_chi", "leaving_slope", "best_direction", "leaves", "LEAVING_SAMPLES", "LEAVING_OFFSET",
           "LEAVING_TOLERANCE"]

#: Arm angles tried for the first step away from a singular start configuration.
LEAVING_SAMPLES = 801
#: The limit of the joints as the path leaves a singular start is taken this fraction of the
#: first interval along it (close enough for a limit, far enough for |sin| >> 1e-9).
LEAVING_OFFSET = 1e-6
#: A branch leaves a singular start continuously if that limit is within this of q0 (radians).
LEAVING_TOLERANCE = 1e-4


def start_of(arm, smp: Samples, opts: FollowOptions):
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
    rows = start_rows(arm, q0)
    if fixed is not None and fixed[0] not in rows:
        raise InfeasiblePathError(
            f"q0 is on branch {' or '.join(branch_name(r) for r in rows)}, not the requested {branch_name(fixed[0])}",
            sample=0, s=0.0, waypoint=0, reason="start configuration",
        )
    rows = fixed if fixed is not None else rows
    psi0 = float(arm.arm_angle(q0, "x" if smp.use_x[0] else "z"))
    return rows, (rows, psi0 + smp.c[0])


def start_rows(arm, q0) -> list:
    """The branch rows a start configuration lies on: one, or two (four) where the shoulder
    and/or the wrist is exactly singular (|sin| below SINGULAR_SINE: either sign is q0's)."""
    signs = [np.array(arm.branch(q0))]
    for axis, sine in zip((0, 2), pair_sines(arm, q0)):
        if sine < SINGULAR_SINE:
            signs += [np.where(np.arange(3) == axis, -b, b) for b in signs]
    return sorted({branch_index(b) for b in signs})


def leaving_chi(arm, smp: Samples, row, chi0, q0, max_step) -> float:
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
    for k in np.flatnonzero(pair_sines(arm, q).min(axis=1) < SINGULAR_SINE):
        q[k] = continue_through_singular(arm, np.stack([q0, q[k]]))[1]  # still singular: continue q0's split
    step = np.abs(wrap_angle(q - q0)).max(axis=1)
    return float(chi[np.argmin(np.where(np.isfinite(step), step, np.inf))])


def leaving_slope(arm, path, chi, c0, use_x0, row, q0) -> tuple:
    """(m, miss): d chi / ds at s = 0 by which the path leaves the singular start q0 on branch
    ``row``, the slope m whose joints at ``s = eps`` on the line ``chi0 + m s`` are nearest q0
    (every direction of the half plane s > 0 on a grid, the best refined by a bounded scalar
    search), eps = ``LEAVING_OFFSET`` of the first interval; and the largest joint difference
    left there (radians; 0 where the branch leaves q0 continuously). ``chi`` (N,) the planned
    path, ``c0`` and ``use_x0`` the first sample's chi offset and reference."""
    ds = path.s[1] - path.s[0]
    m1 = (chi[1] - chi[0]) / ds
    eps = LEAVING_OFFSET * ds
    pose = path.pose_at(np.array([path.s[0] + eps]))
    ref = "x" if use_x0 else "z"

    def misses(m):
        q = arm.ik_branch(np.broadcast_to(pose, (len(m), 4, 4)), chi[0] + m * eps - c0, row, ref)
        return np.abs(wrap_angle(q - q0)).max(axis=1)

    def miss(m):  # one direction, through the single-pose IK
        return float(np.abs(wrap_angle(arm.ik_branch(pose[0], chi[0] + m * eps - c0, row, ref) - q0)).max())

    return best_direction(misses, miss, max(abs(m1), 1.0))  # (the slopes m1-scaled)


def best_direction(misses, miss, scale: float = 1.0) -> tuple:
    """(m, miss): of every direction of the half plane s > 0, the slope m = ``scale`` tan(phi)
    with the least miss, on a grid of ``LEAVING_SAMPLES`` directions (``misses``: an array of
    slopes -> their misses) and the best refined by a bounded scalar search (``miss``: one slope
    -> its miss); miss inf where no direction of the grid has a finite one."""
    phi = np.linspace(-0.5 * np.pi, 0.5 * np.pi, LEAVING_SAMPLES)[1:-1]
    grid = misses(scale * np.tan(phi))
    i = int(np.argmin(np.where(np.isfinite(grid), grid, np.inf)))
    if not np.isfinite(grid[i]):
        return float(scale * np.tan(phi[i])), np.inf
    res = minimize_scalar(lambda p: miss(scale * np.tan(p)), bounds=(phi[max(i - 1, 0)], phi[min(i + 1, len(phi) - 1)]),
                          method="bounded", options={"xatol": 1e-12})
    best = scale * np.tan(res.x) if res.fun <= grid[i] else scale * np.tan(phi[i])
    return float(best), float(min(res.fun, grid[i]))


def leaves(arm, path, smp: Samples, out, row: int, q0) -> tuple:
    """(slope, "") if the verified outcome ``out`` leaves the start q0 continuously (slope None
    unless q0 is singular: see :func:`leaving_slope`), else (None, why not)."""
    if q0 is None or len(start_rows(arm, q0)) == 1 or len(out.chi) < 3:
        return None, ""
    slope, miss = leaving_slope(arm, path, out.chi, smp.c[0], bool(smp.use_x[0]), row, q0)
    if miss > LEAVING_TOLERANCE:
        return None, f"no direction leaves the singular q0 on this branch without a jump (at least {miss:.3f} rad)"
    return slope, ""
