"""Geometric Jacobian of the TCP.

``J(q)`` (..., 6, 7) maps robot joint velocities (rad/s) to the TCP twist in the world frame,
rows ``[linear velocity of the TCP point (m/s); angular velocity (rad/s)]``. Column j is the
chain's joint axis z_{j-1} (times the joint's sign of the robot-to-chain map).
"""

from __future__ import annotations

import numpy as np

from . import _checks
from .forward import chain_frames

__all__ = ["jacobian"]


def jacobian(arm, q) -> np.ndarray:
    """Geometric Jacobian (..., 6, 7) in the world frame for robot joint values (..., 7)."""
    q = _checks.as_joints(q, "q")
    frames = chain_frames(arm, arm.to_chain(q))  # base <- frame i, i = 1..7
    flange = frames[..., 6, :, :]
    tcp = flange @ arm.tool if arm.tool is not None else flange
    z = np.concatenate([np.broadcast_to([0.0, 0.0, 1.0], q.shape[:-1] + (1, 3)), frames[..., :6, :3, 2]], axis=-2)
    o = np.concatenate([np.zeros(q.shape[:-1] + (1, 3)), frames[..., :6, :3, 3]], axis=-2)
    lin = np.cross(z, tcp[..., None, :3, 3] - o)
    J = np.concatenate([np.swapaxes(lin, -1, -2), np.swapaxes(z, -1, -2)], axis=-2) * arm.joint_sign
    if arm.base is not None:
        Rb = arm.base[:3, :3]
        J = np.concatenate([Rb @ J[..., :3, :], Rb @ J[..., 3:, :]], axis=-2)
    return J
