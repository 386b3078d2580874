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
  is split evenly between them (the minimum-norm pair). Likewise for a singular wrist
  (theta5 + theta7 at theta6 = 0, theta5 - theta7 at theta6 = pi).
* Angles are wrapped to (-pi, pi] in the chain, then mapped to robot joint values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _checks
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


def _split_coupled(first, second, coupled_sign, singular):
    """At singular entries set ``first = coupled_sign * second / 2``, ``second = second / 2``."""
    return (
        np.where(singular, coupled_sign * 0.5 * second, first),
        np.where(singular, 0.5 * second, second),
    )


_SIGNS = np.array([1.0, -1.0])


def _shoulder_angles(R3):
    """theta1..3, each (..., 2, 2) [elbow, shoulder sign +/-], from 0R3 (..., 2, 3, 3) (Eq. 16)."""
    r = R3[..., None, :, :]
    r00, r01, r02 = r[..., 0, 0], r[..., 0, 1], r[..., 0, 2]
    r10, r11, r12 = r[..., 1, 0], r[..., 1, 1], r[..., 1, 2]
    r20, r21, r22 = r[..., 2, 0], r[..., 2, 1], r[..., 2, 2]
    s2abs = np.hypot(r01, r11)
    singular = s2abs < _SINGULAR_JOINT
    t2 = np.arctan2(_SIGNS * s2abs, r21)
    t1 = np.where(singular, 0.0, np.arctan2(-_SIGNS * r11, -_SIGNS * r01))
    # 2R3 = Rz(t3) Rx(-90) = (0R1 1R2)^T 0R3, with 0R1 1R2 = [[c1c2, s1, c1s2], [s1c2, -c1, s1s2], [s2, 0, -c2]]
    c1, s1, c2, s2 = np.cos(t1), np.sin(t1), np.cos(t2), np.sin(t2)
    m00 = c1 * c2 * r00 + s1 * c2 * r10 + s2 * r20
    m10 = s1 * r00 - c1 * r10
    m02 = c1 * c2 * r02 + s1 * c2 * r12 + s2 * r22
    m12 = s1 * r02 - c1 * r12
    t3 = np.arctan2(m10 - m02, m00 + m12)
    t1, t3 = _split_coupled(t1, t3, -np.sign(r21), singular)
    return t1, t2, t3


def _wrist_angles(R47):
    """theta5..7, each (..., 2, 2) [elbow, wrist sign +/-], from 4R7 (..., 2, 3, 3) (Eq. 25 as 4R7)."""
    m = R47[..., None, :, :]
    m00, m01, m02 = m[..., 0, 0], m[..., 0, 1], m[..., 0, 2]
    m10, m11, m12 = m[..., 1, 0], m[..., 1, 1], m[..., 1, 2]
    m20, m21, m22 = m[..., 2, 0], m[..., 2, 1], m[..., 2, 2]
    s6abs = np.hypot(m02, m12)
    singular = s6abs < _SINGULAR_JOINT
    t6 = np.arctan2(_SIGNS * s6abs, m22)
    t5 = np.where(singular, 0.0, np.arctan2(_SIGNS * m12, _SIGNS * m02))
    # 6R7 = Rz(t7) = (4R5 5R6)^T 4R7, with 4R5 5R6 = [[c5c6, -s5, c5s6], [s5c6, c5, s5s6], [-s6, 0, c6]]
    c5, s5, c6, s6 = np.cos(t5), np.sin(t5), np.cos(t6), np.sin(t6)
    n00 = c5 * c6 * m00 + s5 * c6 * m10 - s6 * m20
    n10 = -s5 * m00 + c5 * m10
    n01 = c5 * c6 * m01 + s5 * c6 * m11 - s6 * m21
    n11 = -s5 * m01 + c5 * m11
    t7 = np.arctan2(n10 - n01, n00 + n11)
    t5, t7 = _split_coupled(t5, t7, np.sign(m22), singular)
    return t5, t6, t7


# Row i = 4 * elbow + 2 * shoulder + wrist (0 = negative elbow / positive shoulder / positive wrist).
_ROW_ELBOW = np.repeat([0, 1], 4)
_ROW_SHOULDER = np.tile(np.repeat([0, 1], 2), 2)
_ROW_WRIST = np.tile([0, 1], 4)


def solve_chain(geo, psi):
    """Chain angles (..., 8, 7) for a :class:`SelfMotionGeometry` and arm angles psi (...)."""
    R3 = geo.shoulder_rotation(psi)  # (..., 2, 3, 3)
    R47 = geo.elbow_rotation_transposed() @ (np.swapaxes(R3, -1, -2) @ geo.R7[..., None, :, :])
    t1, t2, t3 = _shoulder_angles(R3)  # (..., 2, 2)
    t5, t6, t7 = _wrist_angles(R47)
    es, ew = (_ROW_ELBOW, _ROW_SHOULDER), (_ROW_ELBOW, _ROW_WRIST)
    theta = np.stack(
        [t1[..., es[0], es[1]], t2[..., es[0], es[1]], t3[..., es[0], es[1]], geo.theta4[..., _ROW_ELBOW],
         t5[..., ew[0], ew[1]], t6[..., ew[0], ew[1]], t7[..., ew[0], ew[1]]],
        axis=-1,
    )
    return wrap_angle(theta)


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
    T = _checks.as_pose(pose, "pose")
    psi = _checks.as_angles(psi, "psi")
    try:
        shape = np.broadcast_shapes(T.shape[:-2], psi.shape)
    except ValueError as exc:
        from .errors import ShapeError

        raise ShapeError(f"pose batch shape {T.shape[:-2]} and psi shape {psi.shape} do not broadcast") from exc
    T = np.broadcast_to(T, shape + (4, 4))
    psi = np.broadcast_to(psi, shape)
    geo = self_motion_geometry(arm, arm.flange_pose(T), reference)
    if shape == ():
        raise_for_status(geo.status)
    theta = solve_chain(geo, psi)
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
