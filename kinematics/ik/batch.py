"""The batch IK kernel: the chain angles of all (or one) of the 8 branches, component-wise.

For a pose and an arm angle psi, 0R3 = R(w_hat, psi) 0R3^{psi=0} (Eq. 13) gives the shoulder
angles (Eqs. 17-22) and 4R7 = (0R3 3R4)^T 0R7 the wrist angles (Eqs. 25-26, corrected).
Written component-wise with the elbow axis first, so that every operation runs on contiguous
arrays instead of stacks of 3x3 matrices (the fast path of batches; one pose goes through
:mod:`kinematics.ik.scalar`).

Numerical treatment:

* theta1 and theta5 come from Eqs. (22)/(26); theta3 and theta7 are then read from the
  remaining rotation (``(0R1 1R2)^T 0R3`` and ``(4R5 5R6)^T 4R7``), so forward kinematics
  of the result is exact to rounding even where sin(theta2) or sin(theta6) is tiny.
* A singular shoulder or wrist is split evenly in the robot's joint values
  (:func:`kinematics.ik.singular.split_coupled`).
* The negative shoulder (wrist) solution is (theta1 + pi, -theta2, theta3 + pi) of the positive
  one (likewise theta5..7); at a singular shoulder (wrist) both rows hold the same solution.
"""

from __future__ import annotations

import numpy as np

from ..angles import wrap_about
from .singular import SINGULAR_JOINT, split_coupled

__all__ = ["chain_parts", "assemble", "robot_solutions", "robot_branch"]


def _flip(x):
    """wrap(x + pi) for x in (-pi, pi]."""
    return np.where(x > 0, x - np.pi, x + np.pi)


def _both_signs(t_a, t_b, t_c, singular):
    """The positive solution (a, b, c) and the other sign (a + pi, -b, c + pi) of a spherical
    joint, or the same solution twice where ``singular``: three arrays (2[elbow], 2[sign], ...)
    from (2[elbow], ...) arrays."""
    if np.any(singular):
        second = (np.where(singular, t_a, _flip(t_a)), np.where(singular, t_b, -t_b), np.where(singular, t_c, _flip(t_c)))
    else:
        second = (_flip(t_a), -t_b, _flip(t_c))
    return tuple(np.stack([p, s], axis=1) for p, s in zip((t_a, t_b, t_c), second))


def _one_sign(t_a, t_b, t_c, singular, negative):
    """One sign of a spherical joint's solution, shaped like :func:`_both_signs` with a sign
    axis of length 1: the positive (a, b, c), or (a + pi, -b, c + pi) (the same where
    ``singular``)."""
    if negative:
        if np.any(singular):
            t_a, t_b, t_c = np.where(singular, t_a, _flip(t_a)), np.where(singular, t_b, -t_b), np.where(singular, t_c, _flip(t_c))
        else:
            t_a, t_b, t_c = _flip(t_a), -t_b, _flip(t_c)
    return tuple(t[:, None] for t in (t_a, t_b, t_c))


def _first_two(x, y, z):
    """The first two angles of a spherical joint (positive solution) from the first joint's
    axis components: ``s = |(x, y)|``, the singular mask ``s < SINGULAR_JOINT`` and whether any
    pose is singular, ``theta_first = atan2(y, x)`` (0 where singular), ``theta_mid = atan2(s, z)``,
    and ``(cos, sin)`` of theta_first (1, 0 where singular)."""
    s = np.hypot(x, y)
    sing = s < SINGULAR_JOINT
    any_singular = bool(np.any(sing))
    t_mid = np.arctan2(s, z)
    t_first = np.arctan2(y, x)
    if any_singular:
        safe = np.where(sing, 1.0, s)  # divide (not multiply by 1 / s): the same bits as the regular case
        t_first = np.where(sing, 0.0, t_first)
        return s, sing, True, t_first, t_mid, np.where(sing, 1.0, x / safe), np.where(sing, 0.0, y / safe)
    return s, sing, False, t_first, t_mid, x / s, y / s


def chain_parts(geo, psi, offset, elbow=None, negative=None) -> tuple:
    """The distinct chain angles of each pose: 7 arrays (theta1 .. theta7).

    theta1..3 have shape (2[elbow], 2[shoulder sign], ...), theta4 (2[elbow], ...) and
    theta5..7 (2[elbow], 2[wrist sign], ...), for poses of shape ``...``. Written
    component-wise (like :mod:`kinematics.ik.scalar`), with the elbow axis first so that
    every operation runs on contiguous arrays: 0R3 = [n3, o3, a3] from Eq. (13) in the local
    frame, Eq. (16) for the shoulder and 4R7 = 3R4^T 0R3^T 0R7 for the wrist. theta1/theta5
    come from Eqs. (22)/(26); theta3/theta7 are read from the remaining rotation, so FK of
    the result is exact to rounding. ``elbow`` (0: theta4 < 0, 1: theta4 > 0) keeps only
    that elbow (the elbow axis then has length 1); ``negative`` = (shoulder, wrist) bools
    keeps only those signs (the sign axes then have length 1).

    Long by design: one straight kernel of element-wise array operations; split into
    functions it would pass a dozen component arrays between them.
    """
    F = np.moveaxis(geo.F, (-2, -1), (0, 1))
    R7 = np.moveaxis(geo.R7, (-2, -1), (0, 1))
    (ux, nx, bx), (uy, ny, by), (uz, nz, bz) = F
    sp, cp = np.sin(psi), np.cos(psi)
    ca, sa = geo.cos_alpha, geo.sin_alpha
    # n(psi) = c n + s b, b(psi) = c b - s n; o3 = -(ca w + sa n(psi)), t = sa w - ca n(psi)
    npx, npy, npz = cp * nx + sp * bx, cp * ny + sp * by, cp * nz + sp * bz
    bpx, bpy, bpz = cp * bx - sp * nx, cp * by - sp * ny, cp * bz - sp * nz
    ox, oy, oz = -(ca * ux + sa * npx), -(ca * uy + sa * npy), -(ca * uz + sa * npz)
    tx, ty, tz = sa * ux - ca * npx, sa * uy - ca * npy, sa * uz - ca * npz
    pick = slice(None) if elbow is None else slice(elbow, elbow + 1)
    cg = np.ascontiguousarray(np.moveaxis(geo.cos_gamma, -1, 0)[pick])  # (2 or 1, ...)
    sg = np.ascontiguousarray(np.moveaxis(geo.sin_gamma, -1, 0)[pick])
    n3x, n3y, n3z = cg * tx + sg * bpx, cg * ty + sg * bpy, cg * tz + sg * bpz
    a3x, a3y, a3z = sg * tx - cg * bpx, sg * ty - cg * bpy, sg * tz - cg * bpz

    # shoulder, positive solution: theta2 = atan2(|s2|, o3z), theta1 = atan2(-o3y, -o3x)
    s2, sing2, any2, t1, t2, c1, s1 = _first_two(-ox, -oy, oz)
    c1c2, s1c2 = c1 * oz, s1 * oz
    # 2R3 = Rz(t3) Rx(-90) = (0R1 1R2)^T 0R3
    m00 = c1c2 * n3x + s1c2 * n3y + s2 * n3z
    m10 = s1 * n3x - c1 * n3y
    m02 = c1c2 * a3x + s1c2 * a3y + s2 * a3z
    m12 = s1 * a3x - c1 * a3y
    t3 = np.arctan2(m10 - m02, m00 + m12)
    t1 = np.broadcast_to(t1, t3.shape)
    if any2:
        t1, t3 = split_coupled(t1, t3, -np.sign(oz), sing2, offset[0], offset[2])
    t2 = np.broadcast_to(t2, t3.shape)
    shoulder = _both_signs(t1, t2, t3, sing2) if negative is None else _one_sign(t1, t2, t3, sing2, negative[0])

    # X = 0R3^T 0R7 (rows n3, o3, a3 dotted with the columns of 0R7), then 4R7 = 3R4^T X
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R7
    x00 = n3x * r00 + n3y * r10 + n3z * r20
    x01 = n3x * r01 + n3y * r11 + n3z * r21
    x02 = n3x * r02 + n3y * r12 + n3z * r22
    x10 = ox * r00 + oy * r10 + oz * r20
    x11 = ox * r01 + oy * r11 + oz * r21
    x12 = ox * r02 + oy * r12 + oz * r22
    w10 = a3x * r00 + a3y * r10 + a3z * r20
    w11 = a3x * r01 + a3y * r11 + a3z * r21
    w12 = a3x * r02 + a3y * r12 + a3z * r22
    t4 = np.ascontiguousarray(np.moveaxis(geo.theta4, -1, 0)[pick])
    s4, c4 = np.sin(t4), np.cos(t4)
    w00, w01, w02 = c4 * x00 + s4 * x10, c4 * x01 + s4 * x11, c4 * x02 + s4 * x12
    w20, w21, w22 = s4 * x00 - c4 * x10, s4 * x01 - c4 * x11, s4 * x02 - c4 * x12

    # wrist, positive solution: theta6 = atan2(|s6|, m22), theta5 = atan2(m12, m02)
    s6, sing6, any6, t5, t6, c5, s5 = _first_two(w02, w12, w22)
    c5c6, s5c6 = c5 * w22, s5 * w22
    # 6R7 = Rz(t7) = (4R5 5R6)^T 4R7
    n00 = c5c6 * w00 + s5c6 * w10 - s6 * w20
    n10 = -s5 * w00 + c5 * w10
    n01 = c5c6 * w01 + s5c6 * w11 - s6 * w21
    n11 = -s5 * w01 + c5 * w11
    t7 = np.arctan2(n10 - n01, n00 + n11)
    if any6:
        t5, t7 = split_coupled(t5, t7, np.sign(w22), sing6, offset[4], offset[6])
    wrist = _both_signs(t5, t6, t7, sing6) if negative is None else _one_sign(t5, t6, t7, sing6, negative[1])
    elbow = np.where(t4 <= -np.pi, np.pi, t4)  # beta - pi = -pi -> pi
    return (*shoulder, elbow, *wrist)


def assemble(parts) -> np.ndarray:
    """(..., 8, 7) rows [elbow, shoulder, wrist] from the 7 arrays of :func:`chain_parts`."""
    lead = parts[3].shape[1:]
    out = np.empty((7, 2, 2, 2) + lead)
    for j in range(3):
        out[j] = parts[j][:, :, None]
    out[3] = parts[3][:, None, None]
    for j in range(4, 7):
        out[j] = parts[j][:, None, :]
    out = out.reshape((7, 8) + lead)
    return np.ascontiguousarray(np.moveaxis(out, (0, 1), (-1, -2)))


def robot_solutions(arm, geo, psi) -> tuple:
    """Robot joint values (..., 8, 7) and per-row limit flags (..., 8).

    The chain-to-robot map and the limit test run on the 26 distinct angles of a pose (the
    shoulder and wrist triples and the elbow) before they are combined into 8 rows of 7.
    """
    parts = chain_parts(geo, np.asarray(psi, dtype=float), arm.joint_offset)
    sign, off, lo, hi, _, center = arm._scalar_maps
    q = [wrap_about(sign[j] * (parts[j] - off[j]), center[j]) for j in range(7)]
    ok = [(q[j] >= lo[j]) & (q[j] <= hi[j]) for j in range(7)]
    ok_s, ok_w = ok[0] & ok[1] & ok[2], ok[4] & ok[5] & ok[6]  # (2, 2, ...)
    within = ok_s[:, :, None] & ok[3][:, None, None] & ok_w[:, None, :]
    lead = parts[3].shape[1:]
    return assemble(q), np.moveaxis(within.reshape((8,) + lead), 0, -1)




def robot_branch(arm, geo, psi, signs) -> np.ndarray:
    """Robot joint values (..., 7) of the one branch ``signs`` = (shoulder, elbow, wrist), +-1.

    The same arithmetic as the matching row of :func:`robot_solutions`, on one elbow and one
    sign of shoulder and wrist only (about half the work): bit-identical to that row.
    """
    shoulder, elbow, wrist = signs
    parts = chain_parts(geo, np.asarray(psi, dtype=float), arm.joint_offset, elbow=0 if elbow < 0 else 1,
                        negative=(shoulder < 0, wrist < 0))
    chain = [p[0, 0] for p in parts[:3]] + [parts[3][0]] + [p[0, 0] for p in parts[4:]]
    sign, off, _, _, _, center = arm._scalar_maps
    return np.stack([wrap_about(sign[j] * (chain[j] - off[j]), center[j]) for j in range(7)], axis=-1)
