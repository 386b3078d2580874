"""Exact analytical inverse kinematics with the (dual) arm angle: all 8 solutions.

For a pose and an arm angle psi, 0R3 = R(w_hat, psi) 0R3^{psi=0} (Eq. 13) gives the shoulder
angles (Eqs. 17-22) and 4R7 = (0R3 3R4)^T 0R7 the wrist angles (Eqs. 25-26, corrected).
Rows of the result are branches, in the order of the paper's tables: elbow (theta4 < 0
first), then shoulder (theta2 > 0 first), then wrist (theta6 > 0 first); ``BRANCHES[i]`` is
the (shoulder, elbow, wrist) sign triple of row i.

Numerical treatment:

* theta1 and theta5 come from Eqs. (22)/(26); theta3 and theta7 are then read from the
  remaining rotation (``(0R1 1R2)^T 0R3`` and ``(4R5 5R6)^T 4R7``), so forward kinematics
  of the result is exact to rounding even where sin(theta2) or sin(theta6) is tiny.
* Singular shoulder (``|sin theta2| < 1e-12``): theta1 and theta3 are coupled (only
  theta1 - theta3 matters at theta2 = 0, theta1 + theta3 at theta2 = pi); the coupled angle
  is split evenly between them *in the robot's joint values* (``|q1| = |q3|``, the
  minimum-norm pair). Likewise for a singular wrist (theta5 + theta7 at theta6 = 0,
  theta5 - theta7 at theta6 = pi; ``|q5| = |q7|``).
* The negative shoulder (wrist) solution is (theta1 + pi, -theta2, theta3 + pi) of the positive
  one (likewise theta5..7); at a singular shoulder (wrist) both rows hold the same solution.
* Angles are wrapped to (-pi, pi] in the chain, then mapped to robot joint values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _checks, _ik_scalar
from .errors import SingularReferenceError, UnreachablePoseError
from .reference_attitude import Status, parse_reference, self_motion_geometry
from .rotations import wrap_angle

__all__ = ["BRANCHES", "IKResult", "inverse_kinematics", "inverse_kinematics_branch", "solve_chain", "raise_for_status"]

#: (8, 3) sign triples (shoulder = sign theta2, elbow = sign theta4, wrist = sign theta6) of the rows.
BRANCHES = np.array(
    [[s, e, w] for e in (-1, 1) for s in (1, -1) for w in (1, -1)], dtype=int
)
BRANCHES.setflags(write=False)

_SINGULAR_JOINT = 1e-12


def raise_for_status(status) -> None:
    """Raise the typed error of the first non-OK status code in ``status``."""
    status = np.asarray(status)
    if np.all(status == Status.OK):
        return
    idx = np.argwhere(status != Status.OK)[0]
    code = int(status[tuple(idx)])
    where = f" (pose index {tuple(int(i) for i in idx)})" if status.ndim else ""
    cls = SingularReferenceError if code == Status.SINGULAR_REFERENCE else UnreachablePoseError
    raise cls(Status.MESSAGES[code] + where)


def _split_coupled(first, second, kappa, singular, o_first, o_second):
    """Split a coupled pair evenly in the robot's joint values, where ``singular``.

    On entry ``first = 0`` and ``second`` is the angle that reproduces the rotation; only
    ``theta_first + kappa * theta_second`` matters (kappa = +-1). With robot values
    ``q = sign * (theta - offset)`` the minimum-norm pair has ``|q_first| = |q_second|``:
    ``theta_first = g / 2 + o_first``, ``theta_second = kappa g / 2 + o_second`` with
    ``g = wrap(kappa * second - o_first - kappa * o_second)``.
    """
    g = wrap_angle(kappa * second - o_first - kappa * o_second)
    return (
        np.where(singular, wrap_angle(0.5 * g + o_first), first),
        np.where(singular, wrap_angle(kappa * 0.5 * g + o_second), second),
    )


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


def _chain_parts(geo, psi, offset, elbow=None, negative=None):
    """The distinct chain angles of each pose: 7 arrays (theta1 .. theta7).

    theta1..3 have shape (2[elbow], 2[shoulder sign], ...), theta4 (2[elbow], ...) and
    theta5..7 (2[elbow], 2[wrist sign], ...), for poses of shape ``...``. Written
    component-wise (like :mod:`kinematics._ik_scalar`), with the elbow axis first so that
    every operation runs on contiguous arrays: 0R3 = [n3, o3, a3] from Eq. (13) in the local
    frame, Eq. (16) for the shoulder and 4R7 = 3R4^T 0R3^T 0R7 for the wrist. theta1/theta5
    come from Eqs. (22)/(26); theta3/theta7 are read from the remaining rotation, so FK of
    the result is exact to rounding. ``elbow`` (0: theta4 < 0, 1: theta4 > 0) keeps only
    that elbow (the elbow axis then has length 1); ``negative`` = (shoulder, wrist) bools
    keeps only those signs (the sign axes then have length 1).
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
    s2 = np.hypot(ox, oy)
    sing2 = s2 < _SINGULAR_JOINT
    any2 = bool(np.any(sing2))
    t2 = np.arctan2(s2, oz)
    t1 = np.arctan2(-oy, -ox)
    if any2:
        safe2 = np.where(sing2, 1.0, s2)  # divide (not multiply by 1 / s2): the same bits as the regular case
        t1 = np.where(sing2, 0.0, t1)
        c1, s1 = np.where(sing2, 1.0, -ox / safe2), np.where(sing2, 0.0, -oy / safe2)
    else:
        c1, s1 = -ox / s2, -oy / s2
    c1c2, s1c2 = c1 * oz, s1 * oz
    # 2R3 = Rz(t3) Rx(-90) = (0R1 1R2)^T 0R3
    m00 = c1c2 * n3x + s1c2 * n3y + s2 * n3z
    m10 = s1 * n3x - c1 * n3y
    m02 = c1c2 * a3x + s1c2 * a3y + s2 * a3z
    m12 = s1 * a3x - c1 * a3y
    t3 = np.arctan2(m10 - m02, m00 + m12)
    t1 = np.broadcast_to(t1, t3.shape)
    if any2:
        t1, t3 = _split_coupled(t1, t3, -np.sign(oz), sing2, offset[0], offset[2])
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
    s6 = np.hypot(w02, w12)
    sing6 = s6 < _SINGULAR_JOINT
    any6 = bool(np.any(sing6))
    t6 = np.arctan2(s6, w22)
    t5 = np.arctan2(w12, w02)
    if any6:
        safe6 = np.where(sing6, 1.0, s6)
        t5 = np.where(sing6, 0.0, t5)
        c5, s5 = np.where(sing6, 1.0, w02 / safe6), np.where(sing6, 0.0, w12 / safe6)
    else:
        c5, s5 = w02 / s6, w12 / s6
    c5c6, s5c6 = c5 * w22, s5 * w22
    # 6R7 = Rz(t7) = (4R5 5R6)^T 4R7
    n00 = c5c6 * w00 + s5c6 * w10 - s6 * w20
    n10 = -s5 * w00 + c5 * w10
    n01 = c5c6 * w01 + s5c6 * w11 - s6 * w21
    n11 = -s5 * w01 + c5 * w11
    t7 = np.arctan2(n10 - n01, n00 + n11)
    if any6:
        t5, t7 = _split_coupled(t5, t7, np.sign(w22), sing6, offset[4], offset[6])
    wrist = _both_signs(t5, t6, t7, sing6) if negative is None else _one_sign(t5, t6, t7, sing6, negative[1])
    elbow = np.where(t4 <= -np.pi, np.pi, t4)  # beta - pi = -pi -> pi
    return (*shoulder, elbow, *wrist)


def _assemble(parts):
    """(..., 8, 7) rows [elbow, shoulder, wrist] from the 7 arrays of :func:`_chain_parts`."""
    lead = parts[3].shape[1:]
    out = np.empty((7, 2, 2, 2) + lead)
    for j in range(3):
        out[j] = parts[j][:, :, None]
    out[3] = parts[3][:, None, None]
    for j in range(4, 7):
        out[j] = parts[j][:, None, :]
    out = out.reshape((7, 8) + lead)
    return np.ascontiguousarray(np.moveaxis(out, (0, 1), (-1, -2)))


def solve_chain(geo, psi, joint_offset):
    """Chain angles (..., 8, 7) for a :class:`SelfMotionGeometry` and arm angles psi (...).

    ``joint_offset`` (7,) is the arm's robot-to-chain offset (used only to split coupled
    joints at a singular shoulder or wrist evenly in robot joint values).

    Row i = 4 * elbow + 2 * shoulder + wrist, 0 meaning theta4 < 0 / theta2 > 0 / theta6 > 0.
    Angles are wrapped to (-pi, pi].
    """
    return wrap_angle(_assemble(_chain_parts(geo, np.asarray(psi, dtype=float), joint_offset)))


def _solve_robot(arm, geo, psi):
    """Robot joint values (..., 8, 7) and per-row limit flags (..., 8).

    The chain-to-robot map and the limit test run on the 26 distinct angles of a pose (the
    shoulder and wrist triples and the elbow) before they are combined into 8 rows of 7.
    """
    parts = _chain_parts(geo, np.asarray(psi, dtype=float), arm.joint_offset)
    sign, off, lo, hi = arm.joint_sign.tolist(), arm.joint_offset.tolist(), arm.lower.tolist(), arm.upper.tolist()
    q = [wrap_angle(sign[j] * (parts[j] - off[j])) for j in range(7)]
    ok = [(q[j] >= lo[j]) & (q[j] <= hi[j]) for j in range(7)]
    ok_s, ok_w = ok[0] & ok[1] & ok[2], ok[4] & ok[5] & ok[6]  # (2, 2, ...)
    within = ok_s[:, :, None] & ok[3][:, None, None] & ok_w[:, None, :]
    lead = parts[3].shape[1:]
    return _assemble(q), np.moveaxis(within.reshape((8,) + lead), 0, -1)


def inverse_kinematics_branch(arm, pose, psi, branch, reference: str = "auto"):
    """The IK solution of one branch: robot joint values (..., 7), radians, wrapped to
    (-pi, pi], for world <- TCP pose(s) (..., 4, 4) and arm angle(s) psi (...) (broadcast).

    ``branch``: a (shoulder, elbow, wrist) sign triple (a row of :data:`BRANCHES`). Equal to
    ``inverse_kinematics(arm, pose, psi, reference).solution(branch)`` (the same arithmetic,
    on one elbow only: about half the work). Unsolvable poses give NaN rows for a batch and
    raise the typed error for a single pose. Returns ``(q, status)`` (status (...) as in
    :class:`IKResult`)."""
    row = branch_index(branch)
    shoulder, elbow, wrist = BRANCHES[row].tolist()
    reference = parse_reference(reference)
    T, psi, shape = _checks.poses_and_angles(pose, psi)
    geo = self_motion_geometry(arm, arm.flange_pose(T), reference)
    if shape == ():
        raise_for_status(geo.status)
    parts = _chain_parts(
        geo, np.asarray(psi, dtype=float), arm.joint_offset, elbow=0 if elbow < 0 else 1,
        negative=(shoulder < 0, wrist < 0),
    )
    chain = [p[0, 0] for p in parts[:3]] + [parts[3][0]] + [p[0, 0] for p in parts[4:]]
    sign, off = arm.joint_sign.tolist(), arm.joint_offset.tolist()
    q = np.stack([wrap_angle(sign[j] * (chain[j] - off[j])) for j in range(7)], axis=-1)
    ok = geo.status == Status.OK
    if not ok.all():
        q[~ok] = np.nan
    return q, geo.status


@dataclass(frozen=True)
class IKResult:
    """All 8 inverse-kinematics solutions of a batch of poses.

    Attributes
    ----------
    q : (..., 8, 7) array
        Robot joint values, radians, wrapped to (-pi, pi]; NaN where ``valid`` is False.
    valid : (..., 8) bool
        The pose was solvable (reachable, W != S, reference not singular).
    within_limits : (..., 8) bool
        ``valid`` and every joint inside the arm's position limits.
    branches : (8, 3) int
        (shoulder, elbow, wrist) signs of the chain's (theta2, theta4, theta6) per row.
    status : (...) int
        :class:`~kinematics.reference_attitude.Status` code per pose.
    reference : (...) array of "z"/"x"
        The reference actually used per pose (``"auto"`` resolves to one of them).
    psi : (...) array
        The arm angle used, radians (about ``reference``).
    """

    q: np.ndarray
    valid: np.ndarray
    within_limits: np.ndarray
    branches: np.ndarray
    status: np.ndarray
    reference: np.ndarray
    psi: np.ndarray

    @property
    def reasons(self) -> np.ndarray:
        """(...) array of human-readable status messages."""
        return np.vectorize(Status.MESSAGES.get, otypes=[object])(self.status)

    def solution(self, branch) -> np.ndarray:
        """Joint values (..., 7) of the row whose sign triple is ``branch`` (shoulder, elbow, wrist)."""
        return self.q[..., branch_index(branch), :]


def branch_index(branch) -> int:
    """Row index (0..7) of a (shoulder, elbow, wrist) sign triple."""
    b = np.asarray(branch)
    hits = np.flatnonzero(np.all(BRANCHES == np.sign(b), axis=1))
    if b.shape != (3,) or hits.size != 1:
        raise ValueError(f"branch must be three signs (shoulder, elbow, wrist), got {branch!r}")
    return int(hits[0])


def inverse_kinematics(arm, pose, psi, reference: str = "auto") -> IKResult:
    """All 8 IK solutions for world <- TCP pose(s) (..., 4, 4) and arm angle(s) psi (...).

    ``reference``: ``"z"`` (psi = psi_z), ``"x"`` (psi = psi_x) or ``"auto"`` (psi = psi_z,
    except within 1 mrad of the z reference's algorithm singularity, where psi = psi_x with
    phi = 0 as in the paper's Fig. 11; see ``AUTO_SWITCH_THRESHOLD``). Pose and psi
    broadcast. For a single pose (shape (4, 4), scalar psi) that cannot be solved this raises
    :class:`UnreachablePoseError` or :class:`SingularReferenceError`; for a batch, such poses
    are marked ``valid = False`` with a status per pose.
    """
    reference = parse_reference(reference)
    fast = _single_pose(arm, pose, psi, reference)
    if fast is not None:
        return fast
    T, psi, shape = _checks.poses_and_angles(pose, psi)
    geo = self_motion_geometry(arm, arm.flange_pose(T), reference)
    if shape == ():
        raise_for_status(geo.status)
    q, within = _solve_robot(arm, geo, psi)
    ok = geo.status == Status.OK
    valid = np.broadcast_to(ok[..., None], shape + (8,)).copy()
    if not ok.all():
        q[~ok] = np.nan
        within &= valid
    return IKResult(
        q=q,
        valid=valid,
        within_limits=within,
        branches=BRANCHES,
        status=geo.status,
        reference=np.where(geo.use_x, "x", "z"),
        psi=np.array(psi),
    )


_ALL_VALID = np.ones(8, dtype=bool)
_ALL_VALID.setflags(write=False)
_STATUS_OK = np.array(Status.OK)
_STATUS_OK.setflags(write=False)
_REF_X, _REF_Z = np.array("x"), np.array("z")
_REF_X.setflags(write=False)
_REF_Z.setflags(write=False)


def _single_pose(arm, pose, psi, reference):
    """The plain-float fast path for one (4, 4) pose and a scalar psi; None to use the batch path."""
    if not isinstance(pose, np.ndarray) or pose.shape != (4, 4) or not isinstance(psi, (float, int, np.floating, np.integer)):
        return None
    psi_f = float(psi)
    if not math.isfinite(psi_f):
        return None  # the batch path raises the typed error
    T = pose.tolist()
    if _ik_scalar.validate_pose_list(T, _checks.ROTATION_TOLERANCE) is not None:
        return None  # the batch path raises the typed error
    if arm.base is not None or arm.tool is not None:
        T = arm.flange_pose(pose).tolist()
    flat, within, status, use_x = _ik_scalar.solve_single(arm, T, psi_f, reference)
    if status != Status.OK:
        raise_for_status(np.array(status))
    result = object.__new__(IKResult)  # the frozen dataclass's fields, set without its slower __init__
    result.__dict__.update(
        q=np.array(flat).reshape(8, 7), valid=_ALL_VALID, within_limits=np.array(within), branches=BRANCHES,
        status=_STATUS_OK, reference=_REF_X if use_x else _REF_Z, psi=np.array(psi_f),
    )
    return result
