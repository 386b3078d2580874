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

__all__ = ["BRANCHES", "IKResult", "inverse_kinematics", "solve_chain", "raise_for_status"]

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


def _second_solution(t_a, t_b, t_c, singular):
    """The other sign of a spherical joint: (a + pi, -b, c + pi), or the same where singular."""
    flip = lambda x: np.where(x > 0, x - np.pi, x + np.pi)  # noqa: E731  wrap(x + pi) for x in (-pi, pi]
    return (
        np.where(singular, t_a, flip(t_a)),
        np.where(singular, t_b, -t_b),
        np.where(singular, t_c, flip(t_c)),
    )


def _shoulder_angles(R3, offset):
    """theta1..3, each (..., 2, 2) [elbow, shoulder sign +/-], from 0R3 (..., 2, 3, 3) (Eq. 16)."""
    r00, r01, r02 = R3[..., 0, 0], R3[..., 0, 1], R3[..., 0, 2]
    r10, r11, r12 = R3[..., 1, 0], R3[..., 1, 1], R3[..., 1, 2]
    r20, r21, r22 = R3[..., 2, 0], R3[..., 2, 1], R3[..., 2, 2]
    s2 = np.hypot(r01, r11)  # the positive shoulder solution
    singular = s2 < _SINGULAR_JOINT
    t2 = np.arctan2(s2, r21)
    t1 = np.where(singular, 0.0, np.arctan2(-r11, -r01))
    # 2R3 = Rz(t3) Rx(-90) = (0R1 1R2)^T 0R3, with 0R1 1R2 = [[c1c2, s1, c1s2], [s1c2, -c1, s1s2], [s2, 0, -c2]];
    # cos/sin of t1 and t2 straight from the atan2 arguments (0R3 is orthonormal to rounding).
    inv = 1.0 / np.where(singular, 1.0, s2)
    c1, s1, c2 = np.where(singular, 1.0, -r01 * inv), np.where(singular, 0.0, -r11 * inv), r21
    m00 = c1 * c2 * r00 + s1 * c2 * r10 + s2 * r20
    m10 = s1 * r00 - c1 * r10
    m02 = c1 * c2 * r02 + s1 * c2 * r12 + s2 * r22
    m12 = s1 * r02 - c1 * r12
    t3 = np.arctan2(m10 - m02, m00 + m12)
    t1, t3 = _split_coupled(t1, t3, -np.sign(r21), singular, offset[0], offset[2])
    return tuple(np.stack(p, axis=-1) for p in zip((t1, t2, t3), _second_solution(t1, t2, t3, singular)))


def _wrist_angles(R47, offset):
    """theta5..7, each (..., 2, 2) [elbow, wrist sign +/-], from 4R7 (..., 2, 3, 3) (Eq. 25 as 4R7)."""
    m00, m01, m02 = R47[..., 0, 0], R47[..., 0, 1], R47[..., 0, 2]
    m10, m11, m12 = R47[..., 1, 0], R47[..., 1, 1], R47[..., 1, 2]
    m20, m21, m22 = R47[..., 2, 0], R47[..., 2, 1], R47[..., 2, 2]
    s6 = np.hypot(m02, m12)  # the positive wrist solution
    singular = s6 < _SINGULAR_JOINT
    t6 = np.arctan2(s6, m22)
    t5 = np.where(singular, 0.0, np.arctan2(m12, m02))
    # 6R7 = Rz(t7) = (4R5 5R6)^T 4R7, with 4R5 5R6 = [[c5c6, -s5, c5s6], [s5c6, c5, s5s6], [-s6, 0, c6]]
    inv = 1.0 / np.where(singular, 1.0, s6)
    c5, s5, c6 = np.where(singular, 1.0, m02 * inv), np.where(singular, 0.0, m12 * inv), m22
    n00 = c5 * c6 * m00 + s5 * c6 * m10 - s6 * m20
    n10 = -s5 * m00 + c5 * m10
    n01 = c5 * c6 * m01 + s5 * c6 * m11 - s6 * m21
    n11 = -s5 * m01 + c5 * m11
    t7 = np.arctan2(n10 - n01, n00 + n11)
    t5, t7 = _split_coupled(t5, t7, np.sign(m22), singular, offset[4], offset[6])
    return tuple(np.stack(p, axis=-1) for p in zip((t5, t6, t7), _second_solution(t5, t6, t7, singular)))


def solve_chain(geo, psi, joint_offset):
    """Chain angles (..., 8, 7) for a :class:`SelfMotionGeometry` and arm angles psi (...).

    ``joint_offset`` (7,) is the arm's robot-to-chain offset (used only to split coupled
    joints at a singular shoulder or wrist evenly in robot joint values).

    Row i = 4 * elbow + 2 * shoulder + wrist, 0 meaning theta4 < 0 / theta2 > 0 / theta6 > 0.
    """
    R3 = geo.shoulder_rotation(psi)  # (..., 2, 3, 3)
    R47 = geo.elbow_rotation_transposed() @ (np.swapaxes(R3, -1, -2) @ geo.R7[..., None, :, :])
    shoulder = _shoulder_angles(R3, joint_offset)  # 3 x (..., 2, 2) [elbow, shoulder]
    wrist = _wrist_angles(R47, joint_offset)  # 3 x (..., 2, 2) [elbow, wrist]
    out = np.empty(geo.theta4.shape[:-1] + (2, 2, 2, 7))  # [elbow, shoulder, wrist, joint]
    for j, t in enumerate(shoulder):
        out[..., j] = t[..., :, :, None]
    out[..., 3] = np.where(geo.theta4 <= -np.pi, np.pi, geo.theta4)[..., :, None, None]  # beta - pi = -pi -> pi
    for j, t in enumerate(wrist):
        out[..., 4 + j] = t[..., :, None, :]
    # atan2 results, their halves and the pi-shifted second solutions are already in (-pi, pi]
    return out.reshape(geo.theta4.shape[:-1] + (8, 7))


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
    theta = solve_chain(geo, psi, arm.joint_offset)
    q = arm.from_chain(theta)
    ok = geo.status == Status.OK
    q = np.where(ok[..., None, None], q, np.nan)
    valid = np.broadcast_to(ok[..., None], shape + (8,)).copy()
    return IKResult(
        q=q,
        valid=valid,
        within_limits=valid & arm.within_limits(q),
        branches=BRANCHES,
        status=geo.status,
        reference=np.where(geo.use_x, "x", "z"),
        psi=np.array(psi),
    )


_ALL_VALID = np.ones(8, dtype=bool)
_ALL_VALID.setflags(write=False)
_STATUS_OK = np.array(Status.OK)
_STATUS_OK.setflags(write=False)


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
    rows, status, use_x = _ik_scalar.solve_single(arm, T, psi_f, reference)
    if status != Status.OK:
        raise_for_status(np.array(status))
    q = arm.from_chain(np.array(rows))
    return IKResult(
        q=q, valid=_ALL_VALID, within_limits=((q >= arm.lower) & (q <= arm.upper)).all(axis=1),
        branches=BRANCHES, status=_STATUS_OK, reference=np.array("x" if use_x else "z"), psi=np.array(psi_f),
    )
