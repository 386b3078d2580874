"""The arm angle of a joint vector, the dual arm angle (psi_z, psi_x), the offset phi
between the two reference planes (Eq. 36), and the branch flags of a joint vector.

Conventions: psi is right-handed about w_hat (from S to W) and psi = 0 puts the elbow in the
reference plane on the far side of line SW from the reference vector (the second form of
Eq. 32; Eq. 35 as printed returns psi + 180 deg). The arm angle is read from the frame-3
attitude: ``0R3 = R(w_hat, psi) 0R3^{psi=0}``; where S, E, W are not collinear this equals
the angle of the arm plane SEW (Eqs. 29-35), and it stays defined when they are (d4 = 0 with
a stretched elbow), so that ``ik(fk(q), arm_angle(q))`` contains q for every q.

Where a reference is exactly singular (w parallel to it), :func:`dual_arm_angle` uses the
paper's convention phi = 0 (psi_z = psi_x, Section 6.2.1).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .chain import chain_frames
from .errors import SingularReferenceError, UnreachablePoseError
from .geometry import (
    SINGULAR_THRESHOLD,
    WRIST_AT_SHOULDER,
    choose_reference,
    elbow_gamma,
    local_frame,
    parse_reference,
    self_motion_geometry,
)
from .validation import as_joints, as_pose

if TYPE_CHECKING:
    from .arm import SRSArm

__all__ = ["arm_angle", "dual_arm_angle", "reference_offset", "geometry_offset", "offset_from_frames", "branch"]


def _chain_state(arm, q):
    """Chain angles, 0R3 (..., 3, 3) and w_hat (..., 3) of robot joint values q (..., 7)."""
    q = as_joints(q, "q")
    theta = arm.to_chain(q)
    frames = chain_frames(arm, theta)
    w = frames[..., 4, :3, 3] - frames[..., 0, :3, 3]
    wn = np.linalg.norm(w, axis=-1)
    if np.any(wn < WRIST_AT_SHOULDER):
        raise UnreachablePoseError("the wrist centre coincides with the shoulder: the arm angle is undefined")
    return theta, frames[..., 2, :3, :3], w / wn[..., None]


def _angle_about(w_hat, use_x, R3, theta4, arm):
    """psi (...) of the frame-3 attitude R3 about the reference chosen by use_x, and k = |w_hat x V|."""
    F, k = local_frame(w_hat, use_x)
    cg, sg = elbow_gamma(arm, theta4)
    b = sg[..., None] * R3[..., :, 0] - cg[..., None] * R3[..., :, 2]  # b(psi) in the base frame
    b_loc = np.einsum("...ji,...j->...i", F, b)
    return np.arctan2(-b_loc[..., 1], b_loc[..., 2]), k


def arm_angle(arm: SRSArm, q: ArrayLike, reference: str = "auto") -> np.ndarray:
    """Arm angle (...) in radians, (-pi, pi], of robot joint values ``q`` (..., 7).

    ``reference`` is ``"auto"`` (psi_z, or psi_x within 1 mrad of the z reference's
    singularity, matching :func:`kinematics.ik.inverse_kinematics`), ``"z"`` or ``"x"``.
    Raises :class:`SingularReferenceError` where the requested reference is singular.
    """
    reference = parse_reference(reference)
    theta, R3, w_hat = _chain_state(arm, q)
    use_x = choose_reference(w_hat, reference)
    psi, k = _angle_about(w_hat, use_x, R3, theta[..., 3], arm)
    if np.any(k < SINGULAR_THRESHOLD):
        raise SingularReferenceError(
            f"the wrist centre lies on the {reference}0 axis: psi_{reference} is undefined (use 'auto' or dual_arm_angle)"
        )
    return psi


def dual_arm_angle(arm: SRSArm, q: ArrayLike) -> np.ndarray:
    """(..., 2) array (psi_z, psi_x), radians; phi = 0 convention where one reference is singular."""
    theta, R3, w_hat = _chain_state(arm, q)
    psi_z, kz = _angle_about(w_hat, np.zeros(w_hat.shape[:-1], bool), R3, theta[..., 3], arm)
    psi_x, kx = _angle_about(w_hat, np.ones(w_hat.shape[:-1], bool), R3, theta[..., 3], arm)
    psi_z = np.where(kz < SINGULAR_THRESHOLD, psi_x, psi_z)
    psi_x = np.where(kx < SINGULAR_THRESHOLD, psi_z, psi_x)
    return np.stack([psi_z, psi_x], axis=-1)


def offset_from_frames(Fz, Fx) -> np.ndarray:
    """phi (...) with psi_x = psi_z + phi: the angle from n_x to n_z about w_hat."""
    nz, nx, w = Fz[..., :, 1], Fx[..., :, 1], Fz[..., :, 0]
    return np.arctan2(np.sum(w * np.cross(nx, nz), axis=-1), np.sum(nx * nz, axis=-1))


def reference_offset(arm: SRSArm, pose: ArrayLike) -> np.ndarray:
    """phi (...) radians with psi_x = psi_z + phi (Eq. 36) for world <- TCP pose(s) (..., 4, 4).

    phi = 0 where either reference is singular (the paper's convention). Raises
    :class:`UnreachablePoseError` if a pose's wrist centre coincides with the shoulder.
    """
    T = as_pose(pose, "pose")
    geo = self_motion_geometry(arm, arm.flange_pose(T), "z")
    if np.any(geo.w_norm < WRIST_AT_SHOULDER):
        raise UnreachablePoseError("the wrist centre coincides with the shoulder: phi is undefined")
    return geometry_offset(geo)


def geometry_offset(geo) -> np.ndarray:
    """phi (...) of a :class:`~kinematics.geometry.SelfMotionGeometry` whose wrist centres are
    away from the shoulder (as :func:`reference_offset`, without validating the poses again)."""
    w_hat = geo.w / geo.w_norm[..., None]
    Fz, kz = local_frame(w_hat, np.zeros(w_hat.shape[:-1], bool))
    Fx, kx = local_frame(w_hat, np.ones(w_hat.shape[:-1], bool))
    phi = offset_from_frames(Fz, Fx)
    return np.where((kz < SINGULAR_THRESHOLD) | (kx < SINGULAR_THRESHOLD), 0.0, phi)


def branch(arm: SRSArm, q: ArrayLike) -> np.ndarray:
    """(..., 3) int signs of the chain's (theta2, theta4, theta6): (shoulder, elbow, wrist).

    Zero counts as +1. These are signs of the *chain* angles (see ``SRSArm.to_chain``).
    """
    theta = arm.to_chain(as_joints(q, "q"))
    return np.where(theta[..., [1, 3, 5]] >= 0, 1, -1)
