"""Forward kinematics of the canonical chain: frames, TCP pose, shoulder/elbow/wrist points.

Frames follow Eq. (2)/(4) of the paper (standard DH). Chain points: S = origin of frame 1
= (0, 0, d1); E = origin of frame 3; W = origin of frame 5 (= frame 6, as d6 = 0).
Inputs are robot joint values (..., 7) in radians; outputs are in the world frame
(``arm.base`` applied) unless a function says "chain" (robot base frame, flange).
"""

from __future__ import annotations

import numpy as np

from . import _checks
from .model import CHAIN_ALPHA
from .rotations import dh_transform

__all__ = ["chain_frames", "chain_flange_pose", "forward_kinematics", "shoulder_elbow_wrist"]


def chain_frames(arm, theta) -> np.ndarray:
    """Base <- frame i for i = 1..7, shape (..., 7, 4, 4), from chain angles ``theta`` (..., 7)."""
    theta = np.asarray(theta, dtype=float)
    T = dh_transform(theta, arm.d, CHAIN_ALPHA)  # (..., 7, 4, 4)
    out = np.empty_like(T)
    acc = T[..., 0, :, :]
    out[..., 0, :, :] = acc
    for i in range(1, 7):
        acc = acc @ T[..., i, :, :]
        out[..., i, :, :] = acc
    return out


def chain_flange_pose(arm, theta) -> np.ndarray:
    """Base <- flange (frame 7) pose (..., 4, 4) from chain angles (..., 7)."""
    return chain_frames(arm, theta)[..., 6, :, :]


def forward_kinematics(arm, q) -> np.ndarray:
    """World <- TCP pose (..., 4, 4) of robot joint values ``q`` (..., 7), radians."""
    q = _checks.as_joints(q, "q")
    return arm.tcp_pose(chain_flange_pose(arm, arm.to_chain(q)))


def shoulder_elbow_wrist(arm, q) -> np.ndarray:
    """Rows S, E, W (..., 3, 3) in the world frame (metres) for robot joint values (..., 7)."""
    q = _checks.as_joints(q, "q")
    F = chain_frames(arm, arm.to_chain(q))
    pts = np.stack([F[..., 0, :3, 3], F[..., 2, :3, 3], F[..., 4, :3, 3]], axis=-2)
    if arm.base is not None:
        pts = pts @ arm.base[:3, :3].T + arm.base[:3, 3]
    return pts
