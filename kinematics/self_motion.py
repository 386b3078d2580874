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

__all__ = ["self_motion_derivatives"]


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
