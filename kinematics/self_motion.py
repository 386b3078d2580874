"""Self-motion derivatives: how each joint moves when the arm angle moves, analytically.

From the closed forms of :mod:`kinematics.joint_sinusoids`: for ``theta = atan2(N, D)``,
``d theta / d psi = (N' D - N D') / (N^2 + D^2)``; for ``theta = s acos(f)``,
``d theta / d psi = -s f' / sqrt(1 - f^2)``; theta4 does not move. Second derivatives follow
by differentiating once more. Values are in the robot's joint values (times the joint sign),
radians per radian; they are infinite or NaN at a singular arm angle.
"""

from __future__ import annotations

import numpy as np

from . import _checks
from .joint_sinusoids import joint_sinusoids
from .reference_attitude import Status, parse_reference, self_motion_geometry

__all__ = ["self_motion_derivatives", "self_motion_rates"]


def self_motion_derivatives(arm, pose, psi, reference: str = "auto", order: int = 1):
    """dq/dpsi (..., 8, 7) at world <- TCP pose(s) (..., 4, 4) and arm angle(s) psi (...).

    With ``order=2`` returns ``(dq/dpsi, d2q/dpsi2)``. ``reference`` as in IK. Rows are the IK
    branches. Poses that IK cannot solve give NaN (a single such pose raises).
    """
    from .inverse import raise_for_status

    reference = parse_reference(reference)
    if order not in (1, 2):
        raise ValueError(f"order must be 1 or 2, got {order!r}")
    T, psi, shape = _checks.poses_and_angles(pose, psi)
    geo = self_motion_geometry(arm, arm.flange_pose(T), reference)
    if shape == ():
        raise_for_status(geo.status)
    js = joint_sinusoids(geo, arm.joint_offset)
    p = np.broadcast_to(psi[..., None, None], shape + (8, 1))
    bad = (geo.status != Status.OK)[..., None, None]
    d1 = np.where(bad, np.nan, js.derivatives(p, 1)[..., 0, :] * arm.joint_sign)
    if order == 1:
        return d1
    d2 = np.where(bad, np.nan, js.derivatives(p, 2)[..., 0, :] * arm.joint_sign)
    return d1, d2


def _solve3(a, b, c, v):
    """x (..., 3) with x0 a + x1 b + x2 c = v (Cramer's rule); inf/NaN where a, b, c are dependent."""
    bc, ca, ab = np.cross(b, c), np.cross(c, a), np.cross(a, b)
    det = np.sum(a * bc, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.stack([np.sum(v * bc, -1), np.sum(v * ca, -1), np.sum(v * ab, -1)], axis=-1) / det[..., None]


def self_motion_rates(arm, q):
    """dq/dpsi (..., 7) at robot joint values ``q`` (..., 7), from the arm's own joint axes.

    The self-motion turns the upper arm about the unit vector w_hat = (W - S)/|W - S| at unit
    rate while the flange stays still: the shoulder joints give angular velocity w_hat
    (``sum_{j=1..3} dtheta_j z_{j-1} = w_hat``), the elbow keeps its angle and the wrist joints
    cancel it (``sum_{j=5..7} dtheta_j z_{j-1} = -w_hat``); chain rates times the joint signs
    are the robot rates. The same values as :func:`self_motion_derivatives` for the branch and
    arm angle of q (psi right-handed about w_hat, for either reference: psi_x - psi_z depends on
    the pose only). Inf or NaN where the shoulder or wrist is singular.
    """
    from .forward import chain_frames

    q = _checks.as_joints(q, "q")
    F = chain_frames(arm, arm.to_chain(q))
    z = F[..., :, :3, 2]  # (..., 7, 3): z axis of frames 1..7
    w = F[..., 4, :3, 3] - np.array([0.0, 0.0, arm.d1])
    w_hat = w / np.linalg.norm(w, axis=-1, keepdims=True)
    z0 = np.broadcast_to(np.array([0.0, 0.0, 1.0]), w.shape)
    shoulder = _solve3(z0, z[..., 0, :], z[..., 1, :], w_hat)
    wrist = _solve3(z[..., 3, :], z[..., 4, :], z[..., 5, :], -w_hat)
    chain = np.concatenate([shoulder, np.zeros(w.shape[:-1] + (1,)), wrist], axis=-1)
    return chain * arm.joint_sign
