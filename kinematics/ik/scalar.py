"""Single-pose fast path of the inverse kinematics, in plain Python floats.

The same method and conventions as :mod:`kinematics.geometry` and :mod:`kinematics.ik.batch`
(which document them), written for one pose so that a single call costs tens of
microseconds instead of the fixed overhead of ~400 small NumPy operations.
``tests/test_ik_scalar.py`` checks that both paths agree on random poses and singular ones.
"""

from __future__ import annotations

import math

from ..angles import wrap_about_float as _wrap_about
from ..angles import wrap_float as _wrap
from ..errors import Status
from ..geometry import AUTO_SWITCH_THRESHOLD, REACH_TOLERANCE, SINGULAR_THRESHOLD, WRIST_AT_SHOULDER
from .singular import SINGULAR_JOINT as _SINGULAR_JOINT

__all__ = ["pose_frame", "elbow_gamma", "solve_single"]


def _split(first, second, kappa, singular, o_first, o_second):
    """Floats version of :func:`kinematics.ik.singular.split_coupled`."""
    if singular:
        g = _wrap(kappa * second - o_first - kappa * o_second)
        return _wrap(0.5 * g + o_first), _wrap(kappa * 0.5 * g + o_second)
    return first, second


def _robot_pair(t, j0, singular, maps):
    """Both sign solutions of a spherical joint in robot values, from the positive chain triple t.

    ``t = (theta_j0, theta_j0+1, theta_j0+2)`` with j0 = 0 (shoulder) or 4 (wrist). The other
    sign, (theta_a + pi, -theta_b, theta_c + pi) in the chain, is (q_a +- pi, k_b - q_b,
    q_c +- pi) in robot values, with ``k_b = -2 sign_b offset_b`` (see ``SRSArm``), each in its
    joint's window about ``w`` (:mod:`kinematics.joint_windows`). Returns two tuples (q_a, q_b,
    q_c, within_limits); the same one twice where ``singular``.
    """
    sign, off, lo, hi, k, w = maps
    j1, j2 = j0 + 1, j0 + 2
    wa, wb, wc = w[j0], w[j1], w[j2]  # (inline wrapping: a call per value costs 4% of one IK call)
    a = sign[j0] * (t[0] - off[j0])
    if not wa - math.pi < a <= wa + math.pi:
        a = wa + _wrap(a - wa)
    b = sign[j1] * (t[1] - off[j1])
    if not wb - math.pi < b <= wb + math.pi:
        b = wb + _wrap(b - wb)
    c = sign[j2] * (t[2] - off[j2])
    if not wc - math.pi < c <= wc + math.pi:
        c = wc + _wrap(c - wc)
    first = (a, b, c, lo[j0] <= a <= hi[j0] and lo[j1] <= b <= hi[j1] and lo[j2] <= c <= hi[j2])
    if singular:
        return first, first
    a = a - math.pi if a > wa else a + math.pi
    if a <= wa - math.pi:  # a tiny positive a - wa
        a = wa + math.pi
    b = k[j1] - b
    if not wb - math.pi < b <= wb + math.pi:
        b = wb + _wrap(b - wb)
    c = c - math.pi if c > wc else c + math.pi
    if c <= wc - math.pi:
        c = wc + math.pi
    return first, (a, b, c, lo[j0] <= a <= hi[j0] and lo[j1] <= b <= hi[j1] and lo[j2] <= c <= hi[j2])


def _copysign1(x):
    return 1.0 if x >= 0 else -1.0


def _first_two(sgn, s_abs, x, y, z, singular):
    """Floats version of :func:`kinematics.ik.batch._first_two` for the solution of sign
    ``sgn``: (s, theta_first, theta_mid, cos, sin) with ``s = sgn |(x, y)|``."""
    s = sgn * s_abs
    t_mid = math.atan2(s, z)
    if singular:
        return s, 0.0, t_mid, 1.0, 0.0
    return s, math.atan2(sgn * y, sgn * x), t_mid, x / s, y / s


def _shoulder(sgn, s2abs, ox, oy, oz, n3x, n3y, n3z, a3x, a3y, a3z, singular, off):
    """theta1..3 from the columns n3, o3, a3 of 0R3 (Eq. 16; see :func:`kinematics.ik.batch.chain_parts`)."""
    s2, t1, t2, c1, s1 = _first_two(sgn, s2abs, -ox, -oy, oz, singular)
    c2 = oz
    m00 = c1 * c2 * n3x + s1 * c2 * n3y + s2 * n3z
    m10 = s1 * n3x - c1 * n3y
    m02 = c1 * c2 * a3x + s1 * c2 * a3y + s2 * a3z
    m12 = s1 * a3x - c1 * a3y
    t3 = math.atan2(m10 - m02, m00 + m12)
    t1, t3 = _split(t1, t3, -_copysign1(oz), singular, off[0], off[2])
    return t1, t2, t3


def _wrist(sgn, s6abs, m00, m01, m02, m10, m11, m12, m20, m21, m22, singular, off):
    """theta5..7 from 4R7 (see :func:`kinematics.ik.batch.chain_parts`)."""
    s6, t5, t6, c5, s5 = _first_two(sgn, s6abs, m02, m12, m22, singular)
    c6 = m22
    n00 = c5 * c6 * m00 + s5 * c6 * m10 - s6 * m20
    n10 = -s5 * m00 + c5 * m10
    n01 = c5 * c6 * m01 + s5 * c6 * m11 - s6 * m21
    n11 = -s5 * m01 + c5 * m11
    t7 = math.atan2(n10 - n01, n00 + n11)
    t5, t7 = _split(t5, t7, _copysign1(m22), singular, off[4], off[6])
    return t5, t6, t7


def pose_frame(arm, T, reference) -> tuple:
    """The pose-level geometry of a validated base <- flange pose T (4x4 list of lists).

    Returns (status, use_x, frame) with ``frame = (beta, cos alpha, sin alpha, w_hat, n_hat,
    b_hat)`` (the local frame F = [w_hat, n_hat, b_hat] of the reference used; see
    :mod:`kinematics.geometry`), or None unless ``status`` is OK. ``reference`` is
    "z", "x" or "auto" (the x reference within ``AUTO_SWITCH_THRESHOLD`` of the z0 axis).
    """
    r02, px = T[0][2], T[0][3]
    r12, py = T[1][2], T[1][3]
    r22, pz = T[2][2], T[2][3]
    d1, d3, d4, d5, d7 = arm.d1, arm.d3, arm.d4, arm.d5, arm.d7
    wx, wy, wz = px - d7 * r02, py - d7 * r12, pz - d1 - d7 * r22
    wn = math.sqrt(wx * wx + wy * wy + wz * wz)
    if wn < WRIST_AT_SHOULDER:
        return Status.WRIST_AT_SHOULDER, False, None
    cb = (d3 * d3 + d5 * d5 + d4 * d4 - wn * wn) / (2.0 * d3 * d5)
    if abs(cb) > 1.0 + REACH_TOLERANCE:
        return Status.UNREACHABLE, False, None
    cb = min(1.0, max(-1.0, cb))
    beta = math.acos(cb)
    ca, sa = d3 - d5 * cb, math.hypot(d4, d5 * math.sin(beta))
    r = math.hypot(ca, sa)
    ca, sa = ca / r, sa / r
    ux, uy, uz = wx / wn, wy / wn, wz / wn
    if reference == "x":
        use_x = True
    elif reference == "z":
        use_x = False
    else:
        use_x = math.hypot(ux, uy) < AUTO_SWITCH_THRESHOLD
    if use_x:  # n = w_hat (w_hat . x) - x
        nx, ny, nz = ux * ux - 1.0, uy * ux, uz * ux
    else:
        nx, ny, nz = ux * uz, uy * uz, uz * uz - 1.0
    k = math.sqrt(nx * nx + ny * ny + nz * nz)
    if k < SINGULAR_THRESHOLD:
        return Status.SINGULAR_REFERENCE, use_x, None
    nx, ny, nz = nx / k, ny / k, nz / k
    d = nx * ux + ny * uy + nz * uz  # what rounding left along w_hat (see geometry.local_frame)
    nx, ny, nz = nx - d * ux, ny - d * uy, nz - d * uz
    r = math.sqrt(nx * nx + ny * ny + nz * nz)
    nx, ny, nz = nx / r, ny / r, nz / r
    bx, by, bz = uy * nz - uz * ny, uz * nx - ux * nz, ux * ny - uy * nx
    return Status.OK, use_x, (beta, ca, sa, (ux, uy, uz), (nx, ny, nz), (bx, by, bz))


def elbow_gamma(d4, d5, t4, s4) -> tuple:
    """(cos gamma, sin gamma) of chain elbow angle t4 with sin t4 = s4 (see :func:`kinematics.geometry.elbow_gamma`)."""
    g = math.hypot(d5 * s4, d4)
    if g < 1e-12 * d5:
        return (1.0 if t4 >= 0 else -1.0), 0.0
    return d5 * s4 / g, d4 / g


def solve_single(arm, T, psi, reference) -> tuple:
    """Robot joint values of the 8 solutions for a validated base <- flange pose T (4x4 list of lists).

    Returns (flat, within, status, use_x): ``flat`` holds the 8 rows of 7 robot joint values
    (each in its joint's window) one after the other, ``within`` says per row whether every joint is
    inside the limits; both are None unless ``status`` is OK.
    """
    r00, r01, r02, _ = T[0]
    r10, r11, r12, _ = T[1]
    r20, r21, r22, _ = T[2]
    status, use_x, frame = pose_frame(arm, T, reference)
    if status != Status.OK:
        return None, None, status, use_x
    beta, ca, sa, (ux, uy, uz), (nx, ny, nz), (bx, by, bz) = frame
    d4, d5 = arm.d4, arm.d5
    sp, cp = math.sin(psi), math.cos(psi)
    # rotated in-plane axes: n(psi) = c n + s b, b(psi) = c b - s n
    npx, npy, npz = cp * nx + sp * bx, cp * ny + sp * by, cp * nz + sp * bz
    bpx, bpy, bpz = cp * bx - sp * nx, cp * by - sp * ny, cp * bz - sp * nz
    # o3 = -(ca w + sa n(psi)); t = sa w - ca n(psi)
    ox, oy, oz = -(ca * ux + sa * npx), -(ca * uy + sa * npy), -(ca * uz + sa * npz)
    tx, ty, tz = sa * ux - ca * npx, sa * uy - ca * npy, sa * uz - ca * npz
    maps = arm._scalar_maps
    sign, off, lo, hi, _, center = maps
    flat, within = [], []
    # elbow-independent parts: |sin theta2| and the o3 row of X = 0R3^T 0R7
    s2abs = math.hypot(ox, oy)
    sing2 = s2abs < _SINGULAR_JOINT
    x10 = ox * r00 + oy * r10 + oz * r20
    x11 = ox * r01 + oy * r11 + oz * r21
    x12 = ox * r02 + oy * r12 + oz * r22
    for t4 in (beta - math.pi, math.pi - beta):
        s4, c4 = math.sin(t4), math.cos(t4)
        cg, sg = elbow_gamma(d4, d5, t4, s4)
        # 0R3 columns n3, o3, a3
        n3x, n3y, n3z = cg * tx + sg * bpx, cg * ty + sg * bpy, cg * tz + sg * bpz
        a3x, a3y, a3z = sg * tx - cg * bpx, sg * ty - cg * bpy, sg * tz - cg * bpz
        # shoulder (Eq. 16): r01 = o3x, r11 = o3y, r21 = o3z
        first = _shoulder(1.0, s2abs, ox, oy, oz, n3x, n3y, n3z, a3x, a3y, a3z, sing2, off)
        qs = _robot_pair(first, 0, sing2, maps)
        # X = 0R3^T 0R7 (rows: n3, o3, a3 dotted with the columns of R7)
        x00 = n3x * r00 + n3y * r10 + n3z * r20
        x01 = n3x * r01 + n3y * r11 + n3z * r21
        x02 = n3x * r02 + n3y * r12 + n3z * r22
        x20 = a3x * r00 + a3y * r10 + a3z * r20
        x21 = a3x * r01 + a3y * r11 + a3z * r21
        x22 = a3x * r02 + a3y * r12 + a3z * r22
        # 4R7 = 3R4^T X, 3R4^T = [[c4, s4, 0], [0, 0, 1], [s4, -c4, 0]]
        m00, m01, m02 = c4 * x00 + s4 * x10, c4 * x01 + s4 * x11, c4 * x02 + s4 * x12
        m10, m11, m12 = x20, x21, x22
        m20, m21, m22 = s4 * x00 - c4 * x10, s4 * x01 - c4 * x11, s4 * x02 - c4 * x12
        s6abs = math.hypot(m02, m12)
        sing6 = s6abs < _SINGULAR_JOINT
        first = _wrist(1.0, s6abs, m00, m01, m02, m10, m11, m12, m20, m21, m22, sing6, off)
        qw = _robot_pair(first, 4, sing6, maps)
        t4w = math.pi if t4 <= -math.pi else t4
        v4 = _wrap_about(sign[3] * (t4w - off[3]), center[3])
        ok4 = lo[3] <= v4 <= hi[3]
        (a0, a1, a2, a_ok), (b0, b1, b2, b_ok) = qs
        (c0, c1, c2, c_ok), (e0, e1, e2, e_ok) = qw
        flat += (a0, a1, a2, v4, c0, c1, c2, a0, a1, a2, v4, e0, e1, e2,
                 b0, b1, b2, v4, c0, c1, c2, b0, b1, b2, v4, e0, e1, e2)
        within += (ok4 and a_ok and c_ok, ok4 and a_ok and e_ok, ok4 and b_ok and c_ok, ok4 and b_ok and e_ok)
    return flat, within, Status.OK, use_x
