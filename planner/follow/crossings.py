"""Where a path passes through a shoulder or wrist singularity: the points (s*, psi*) at which
a continuous joint path may change the sign of sin(theta2) or sin(theta6), i.e. its branch.

For one pose and elbow, ``cos theta2`` and ``cos theta6`` are sinusoids ``a sin psi + b cos psi
+ c`` of the arm angle (:mod:`kinematics.feasibility.sinusoids`): theta = 0 is reached at some
psi iff ``A + c = 1`` (``A = hypot(a, b)``; at ``psi* = atan2(a, b)``), theta = pi iff
``c - A = -1`` (at ``atan2(-a, -b)``). ``g = 1 - (A + c)`` (or ``1 + c - A``) is >= 0 and, along
a path that crosses the poses where the singularity is reachable, touches 0 like ``(s - s*)^2``:
the singular point is isolated in the (s, psi) plane, and a path through it in that plane
passes from one branch to the other with continuous joints (theta6 changes sign, theta5 and
theta7 keep their values; likewise theta2, theta1, theta3). Away from it, a branch must swing
the coupled pair by about pi to pass the point: that is the jump the planner refuses.
:func:`crossing_between` finds the point in an interval of s: a bounded search on g, then
Newton's method on the coupled pair's atan2 numerator and denominator (the *tilt*), which
vanish linearly there, so that the point is located to rounding, not to sqrt(eps).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from kinematics.feasibility.sinusoids import joint_sinusoids
from kinematics.geometry import self_motion_geometry

__all__ = ["Crossing", "crossing_between", "crossings_on", "singular_arm_angle", "TOUCH_GAP", "NEAR_GAP", "SCAN_POINTS",
           "SCAN_GAP"]

#: g must fall below this for a touching point (|theta| about 1.4e-7 rad); Newton on the
#: tilt then locates it to rounding.
TOUCH_GAP = 1e-14
#: A sample where g has a local minimum below this (|theta| about 0.3 rad) has its two intervals
#: searched for a singular point by :func:`crossings_on`.
NEAR_GAP = 0.05
#: The points per interval and the g below which :func:`crossings_on` searches it for a point.
SCAN_POINTS, SCAN_GAP = 33, 1e-3
_ELBOW_ROW = (0, 4)  # rows of BRANCHES with elbow -1 and +1 (cos theta2, cos theta6 depend on the elbow only)


@dataclass(frozen=True)
class Crossing:
    """A singular point on the path: at path parameter ``s`` and arm angle ``psi`` (radians,
    about the reference ``"x"`` or ``"z"``), ``joint`` 1 (shoulder, theta2) or 5 (wrist, theta6)
    (0-based chain index) is 0 (``kind`` 0) or pi (``kind`` 1) for elbow sign ``elbow``; ``gap``
    the residual g there."""

    s: float
    psi: float
    reference: str
    joint: int
    elbow: int
    kind: int
    gap: float


def _gaps(arm, poses, reference) -> tuple:
    """g (n, 2 elbows, 2 joints, 2 kinds) and psi* (same shape) for poses (n, 4, 4)."""
    geo = self_motion_geometry(arm, arm.flange_pose(poses), reference)
    cos_arg = joint_sinusoids(geo, arm.joint_offset).cos_arg[..., list(_ELBOW_ROW), :, :]  # (n, 2, 2, 3)
    a, b, c = cos_arg[..., 0], cos_arg[..., 1], cos_arg[..., 2]
    amp = np.hypot(a, b)
    g = np.stack([1.0 - (amp + c), 1.0 + (c - amp)], axis=-1)
    psi = np.stack([np.arctan2(a, b), np.arctan2(-a, -b)], axis=-1)
    ok = np.isfinite(g)
    return np.where(ok, g, np.inf), psi


def singular_arm_angle(arm, pose, reference: str, crossing: Crossing) -> float:
    """The arm angle (radians, about ``reference``) at which ``crossing``'s joint is singular
    for the pose (4, 4): the crossing's psi recomputed in a sample's own reference."""
    return float(_gaps(arm, pose[None], reference)[1][0, 0 if crossing.elbow < 0 else 1, 0 if crossing.joint == 1 else 1,
                                                     crossing.kind])


def _tilt(arm, path, s: float, psi: float, reference: str, joint: int, elbow: int) -> tuple:
    """((N, D), (dN/dpsi, dD/dpsi)) of the atan2 of theta1 (shoulder) or theta5 (wrist) at
    (s, psi): both vanish, linearly, at the singular point (unlike 1 - cos theta, which
    vanishes quadratically and so locates it only to about sqrt(eps))."""
    geo = self_motion_geometry(arm, arm.flange_pose(path.pose_at(np.array([s]))), reference)
    js = joint_sinusoids(geo, arm.joint_offset)
    row, t = (0 if elbow < 0 else 4), (0 if joint == 1 else 2)
    coef = np.stack([js.tan_num[0, row, t], js.tan_den[0, row, t]])  # (2, 3): [a, b, c]
    sn, cs = np.sin(psi), np.cos(psi)
    return coef[:, 0] * sn + coef[:, 1] * cs + coef[:, 2], coef[:, 0] * cs - coef[:, 1] * sn


def _newton(arm, path, c: Crossing, s_a: float, s_b: float) -> Crossing:
    """The crossing located to rounding by Newton's method on the tilt (N, D) = 0 in (s, psi)."""
    s, psi = c.s, c.psi
    hs = 1e-6 * (s_b - s_a)
    for _ in range(8):
        F, dpsi = _tilt(arm, path, s, psi, c.reference, c.joint, c.elbow)
        if np.abs(F).max() < 1e-15:
            break
        Fp, _ = _tilt(arm, path, min(s + hs, s_b), psi, c.reference, c.joint, c.elbow)
        Fm, _ = _tilt(arm, path, max(s - hs, s_a), psi, c.reference, c.joint, c.elbow)
        J = np.column_stack([(Fp - Fm) / (min(s + hs, s_b) - max(s - hs, s_a)), dpsi])
        try:
            ds, dp = np.linalg.solve(J, -F)
        except np.linalg.LinAlgError:
            break
        s, psi = float(np.clip(s + ds, s_a, s_b)), float(psi + dp)
    return Crossing(s, float(np.arctan2(np.sin(psi), np.cos(psi))), c.reference, c.joint, c.elbow, c.kind, c.gap)


def crossing_between(arm, path, s_a: float, s_b: float, reference: str, joint: int, elbow: int,
                     kinds: tuple = (0, 1)) -> Crossing | None:
    """The singular point of ``joint`` (1: shoulder, 5: wrist; 0-based chain index) for elbow
    sign ``elbow`` with s in [s_a, s_b] (of the ``kinds``: theta = 0 or pi), or None if g does
    not touch 0 there (below ``TOUCH_GAP``)."""
    e, j = (0 if elbow < 0 else 1), (0 if joint == 1 else 1)
    best = None
    for kind in kinds:
        f = lambda s, kind=kind: float(_gaps(arm, path.pose_at(np.array([s])), reference)[0][0, e, j, kind])  # noqa: E731
        res = minimize_scalar(f, bounds=(s_a, s_b), method="bounded", options={"xatol": 1e-14, "maxiter": 200})
        if res.fun < TOUCH_GAP and (best is None or res.fun < best.gap):
            psi = float(_gaps(arm, path.pose_at(np.array([res.x])), reference)[1][0, e, j, kind])
            best = Crossing(float(res.x), psi, reference, joint, elbow, kind, float(res.fun))
    return None if best is None else _newton(arm, path, best, s_a, s_b)


def crossings_on(arm, path, use_x, elbow: int) -> list:
    """[(k, crossing)]: the shoulder and wrist singular points (theta = 0 or pi) of the path
    for elbow sign ``elbow``, each in the interval from sample k to k + 1; ``use_x`` (N,) the
    reference per sample. Searched (:func:`crossing_between`) in the two intervals beside each
    sample where g has a local minimum below ``NEAR_GAP``, for the kinds whose g falls below
    ``SCAN_GAP`` at one of ``SCAN_POINTS`` even points of the interval (all in one batch: where
    a joint path passes the point, its singular joint moving evenly by at most 1.4 rad over the
    interval, g is below 1 - cos(1.4 / 64) < SCAN_GAP at the nearest of them). On the 300
    paths of benchmarks/planner.py, for either elbow, it finds the same 584 points as the
    searches of every such interval and kind, bit for bit, in 42% of their time."""
    e = 0 if elbow < 0 else 1
    g = np.full((path.n_samples, 2), np.inf)
    for flag, ref in ((False, "z"), (True, "x")):
        at = np.flatnonzero(use_x == flag)
        if len(at):
            g[at] = _gaps(arm, path.poses[at], ref)[0][:, e].min(axis=-1)  # (either kind)
    found = []
    for j, joint in enumerate((1, 5)):
        v = np.concatenate([[np.inf], g[:, j], [np.inf]])
        low = np.flatnonzero((v[1:-1] < NEAR_GAP) & (v[1:-1] <= v[:-2]) & (v[1:-1] <= v[2:]))
        ks = np.unique(np.clip(np.concatenate([low - 1, low]), 0, path.n_samples - 2))
        for k, kinds in zip(ks, _scanned_kinds(arm, path, use_x, ks, e, j)):
            if not kinds:
                continue
            c = crossing_between(arm, path, path.s[k], path.s[k + 1], "x" if use_x[k] else "z", joint, elbow, kinds)
            if c is not None and path.s[k] < c.s < path.s[k + 1]:
                found.append((int(k), c))
    return sorted(found, key=lambda kc: kc[1].s)


def _scanned_kinds(arm, path, use_x, ks, e: int, j: int) -> list:
    """Per interval k of ``ks``, the kinds (0: theta = 0, 1: pi) of joint column j (0 shoulder,
    1 wrist) and elbow column e whose g falls below ``SCAN_GAP`` at one of ``SCAN_POINTS``
    even points of it (ends included)."""
    if not len(ks):
        return []
    t = np.linspace(0.0, 1.0, SCAN_POINTS)
    s = path.s[ks, None] + t * (path.s[ks + 1] - path.s[ks])[:, None]  # (n, SCAN_POINTS)
    low = np.zeros((len(ks), 2), dtype=bool)
    for flag, ref in ((False, "z"), (True, "x")):
        at = np.flatnonzero(use_x[ks] == flag)
        if len(at):
            g = _gaps(arm, path.pose_at(s[at].ravel()), ref)[0][:, e, j].reshape(len(at), SCAN_POINTS, 2)
            low[at] = g.min(axis=1) < SCAN_GAP
    return [tuple(np.flatnonzero(row).tolist()) for row in low]
