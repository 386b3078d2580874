"""Self-motion derivatives: how each joint moves when the arm angle moves, analytically.

From the closed forms of :mod:`kinematics.feasibility.sinusoids`: for ``theta = atan2(N, D)``,
``d theta / d psi = (N' D - N D') / (N^2 + D^2)``; for ``theta = s acos(f)``,
``d theta / d psi = -s f' / sqrt(1 - f^2)``; theta4 does not move. Second derivatives follow
by differentiating once more. Values are in the robot's joint values (times the joint sign),
radians per radian; they are infinite or NaN at a singular arm angle.

:func:`self_motion_rates` computes dq/dpsi of a joint vector from its joint axes instead
(no pose or arm angle needed); the planner's QP uses it.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .chain import chain_frames
from .errors import InvalidArgumentError, Status, raise_for_status
from .feasibility.sinusoids import joint_sinusoids
from .geometry import parse_reference, self_motion_geometry
from .validation import as_joints, is_integer, poses_and_angles

if TYPE_CHECKING:
    from .arm import SRSArm

__all__ = ["self_motion_derivative", "self_motion_derivatives", "self_motion_rates", "RATES_CHUNK"]

#: :func:`self_motion_rates` of a longer (N, 7) batch runs in chunks of this many (bounded memory).
RATES_CHUNK = 4096


def self_motion_derivative(arm: SRSArm, pose: ArrayLike, psi: ArrayLike, reference: str = "auto", order: int = 1) -> np.ndarray:
    """d^order q / d psi^order (..., 8, 7) at world <- TCP pose(s) (..., 4, 4) and arm angle(s) psi (...).

    ``order`` is 1 or 2; ``reference`` as in IK. Rows are the IK branches; robot joint
    values, radians per radian. Poses that IK cannot solve give NaN (a single such pose raises).
    """
    reference = parse_reference(reference)
    if not is_integer(order) or order not in (1, 2):
        raise InvalidArgumentError(f"order must be 1 or 2, got {order!r}", argument="order")
    T, psi, shape = poses_and_angles(pose, psi)
    geo = self_motion_geometry(arm, arm.flange_pose(T), reference)
    if shape == ():
        raise_for_status(geo.status)
    js = joint_sinusoids(geo, arm.joint_offset)
    p = np.broadcast_to(psi[..., None, None], shape + (8, 1))
    bad = (geo.status != Status.OK)[..., None, None]
    return np.where(bad, np.nan, js.derivatives(p, order)[..., 0, :] * arm.joint_sign)


def self_motion_derivatives(arm: SRSArm, pose: ArrayLike, psi: ArrayLike, reference: str = "auto", order: int = 1) -> np.ndarray | tuple:
    """Deprecated: dq/dpsi, or with ``order=2`` the tuple (dq/dpsi, d2q/dpsi2).

    Use :func:`self_motion_derivative`, which returns one array for either order.
    """
    warnings.warn(
        "self_motion_derivatives is deprecated: use self_motion_derivative(pose, psi, reference, order), "
        "which returns one array for either order", DeprecationWarning, stacklevel=3,
    )
    first = self_motion_derivative(arm, pose, psi, reference, 1)
    if order == 1:
        return first
    return first, self_motion_derivative(arm, pose, psi, reference, order)


def _solve3(a, b, c, v):
    """x (..., 3) with x0 a + x1 b + x2 c = v (Cramer's rule); inf/NaN where a, b, c are dependent."""
    bc, ca, ab = np.cross(b, c), np.cross(c, a), np.cross(a, b)
    det = np.sum(a * bc, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.stack([np.sum(v * bc, -1), np.sum(v * ca, -1), np.sum(v * ab, -1)], axis=-1) / det[..., None]


def self_motion_rates(arm: SRSArm, q: ArrayLike) -> np.ndarray:
    """dq/dpsi (..., 7) at robot joint values ``q`` (..., 7), from the arm's own joint axes.

    The self-motion turns the upper arm about the unit vector w_hat = (W - S)/|W - S| at unit
    rate while the flange stays still: the shoulder joints give angular velocity w_hat
    (``sum_{j=1..3} dtheta_j z_{j-1} = w_hat``), the elbow keeps its angle and the wrist joints
    cancel it (``sum_{j=5..7} dtheta_j z_{j-1} = -w_hat``); chain rates times the joint signs
    are the robot rates. The same values as :func:`self_motion_derivative` for the branch and
    arm angle of q (psi right-handed about w_hat, for either reference: psi_x - psi_z depends on
    the pose only). Inf or NaN where the shoulder or wrist is singular.
    """
    q = as_joints(q, "q")
    if q.ndim == 2 and len(q) > RATES_CHUNK:  # the chain frames take ~1.8 kB a joint vector
        return np.concatenate([self_motion_rates(arm, part) for part in np.array_split(q, -(-len(q) // RATES_CHUNK))])
    F = chain_frames(arm, arm.to_chain(q))
    z = F[..., :, :3, 2]  # (..., 7, 3): z axis of frames 1..7
    w = F[..., 4, :3, 3] - np.array([0.0, 0.0, arm.d1])
    w_hat = w / np.linalg.norm(w, axis=-1, keepdims=True)
    z0 = np.broadcast_to(np.array([0.0, 0.0, 1.0]), w.shape)
    shoulder = _solve3(z0, z[..., 0, :], z[..., 1, :], w_hat)
    wrist = _solve3(z[..., 3, :], z[..., 4, :], z[..., 5, :], -w_hat)
    chain = np.concatenate([shoulder, np.zeros(w.shape[:-1] + (1,)), wrist], axis=-1)
    return chain * arm.joint_sign
