"""The canonical chain: DH transforms, frames, forward kinematics, S/E/W points, Jacobian.

Canonical chain (the paper's Table I, standard DH ``Rz(theta) Tz(d) Rx(alpha)``, a = 0):
``alpha = (90, 90, -90, 90, -90, 90, 0) deg``, ``d = (d1, 0, d3, d4, d5, 0, d7)``; the
chain's angles theta enter with no offset. Frames follow Eqs. (2)/(4) of the paper. Chain
points: S = origin of frame 1 = (0, 0, d1); E = origin of frame 3; W = origin of frame 5
(= frame 6, as d6 = 0). Functions named ``chain_*`` take chain angles (..., 7) and work in
the robot base frame; the others take robot joint values (..., 7) and return world-frame
results (``arm.base`` and ``arm.tool`` applied). Units: metres, radians.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .validation import as_joints

if TYPE_CHECKING:
    from .arm import SRSArm

__all__ = [
    "CHAIN_ALPHA", "dh_transform", "chain_frames", "chain_flange_pose", "forward_kinematics",
    "shoulder_elbow_wrist", "jacobian",
]

#: Twist angles alpha_i (radians) of the canonical chain.
CHAIN_ALPHA = np.deg2rad([90.0, 90.0, -90.0, 90.0, -90.0, 90.0, 0.0])
CHAIN_ALPHA.setflags(write=False)


def dh_transform(theta, d, alpha) -> np.ndarray:
    """Standard (distal) DH transforms ``Rz(theta) Tz(d) Rx(alpha)``, shape (..., 4, 4).

    ``theta`` (...) radians; ``d`` metres and ``alpha`` radians broadcast against it.
    """
    theta, d, alpha = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (theta, d, alpha)))
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    T = np.zeros(theta.shape + (4, 4))
    T[..., 0, 0], T[..., 0, 1], T[..., 0, 2] = ct, -st * ca, st * sa
    T[..., 1, 0], T[..., 1, 1], T[..., 1, 2] = st, ct * ca, -ct * sa
    T[..., 2, 1], T[..., 2, 2], T[..., 2, 3] = sa, ca, d
    T[..., 3, 3] = 1.0
    return T


def chain_frames(arm: SRSArm, theta: ArrayLike) -> np.ndarray:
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


def chain_flange_pose(arm: SRSArm, theta: ArrayLike) -> np.ndarray:
    """Base <- flange (frame 7) pose (..., 4, 4) from chain angles (..., 7)."""
    return chain_frames(arm, theta)[..., 6, :, :]


def forward_kinematics(arm: SRSArm, q: ArrayLike) -> np.ndarray:
    """World <- TCP pose (..., 4, 4) of robot joint values ``q`` (..., 7), radians."""
    q = as_joints(q, "q")
    return arm.tcp_pose(chain_flange_pose(arm, arm.to_chain(q)))


def shoulder_elbow_wrist(arm: SRSArm, q: ArrayLike) -> np.ndarray:
    """Rows S, E, W (..., 3, 3) in the world frame (metres) for robot joint values (..., 7)."""
    q = as_joints(q, "q")
    F = chain_frames(arm, arm.to_chain(q))
    pts = np.stack([F[..., 0, :3, 3], F[..., 2, :3, 3], F[..., 4, :3, 3]], axis=-2)
    if arm.base is not None:
        pts = pts @ arm.base[:3, :3].T + arm.base[:3, 3]
    return pts


def jacobian(arm: SRSArm, q: ArrayLike) -> np.ndarray:
    """Geometric Jacobian (..., 6, 7) of the TCP in the world frame for robot joint values (..., 7).

    Maps robot joint velocities (rad/s) to the TCP twist, rows ``[linear velocity of the TCP
    point (m/s); angular velocity (rad/s)]``. Column j is the chain's joint axis z_{j-1}
    (times the joint's sign of the robot-to-chain map).
    """
    q = as_joints(q, "q")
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
