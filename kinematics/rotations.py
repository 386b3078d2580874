"""Small SO(3)/SE(3) helpers: angle wrapping, Rodrigues rotations, DH transforms,
projection of a rounded matrix onto SO(3).

All functions are vectorised over leading dimensions. Angles are radians.
"""

from __future__ import annotations

import numpy as np

__all__ = ["wrap_angle", "rotation_about", "dh_transform", "nearest_pose", "rotation_angle_between"]


def wrap_angle(x):
    """Wrap angles to the half-open interval (-pi, pi]."""
    x = np.asarray(x, dtype=float)
    return x - (2.0 * np.pi) * np.ceil((x - np.pi) / (2.0 * np.pi))


def rotation_about(axis, angle):
    """Rotation matrices (..., 3, 3) about unit ``axis`` (..., 3) by ``angle`` (...), right-handed."""
    k = np.asarray(axis, dtype=float)
    a = np.asarray(angle, dtype=float)
    s, c = np.sin(a)[..., None, None], np.cos(a)[..., None, None]
    K = np.zeros(k.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2] = -k[..., 2], k[..., 1]
    K[..., 1, 0], K[..., 1, 2] = k[..., 2], -k[..., 0]
    K[..., 2, 0], K[..., 2, 1] = -k[..., 1], k[..., 0]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def dh_transform(theta, d, alpha):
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


def nearest_pose(pose):
    """Project (..., 4, 4) near-rigid matrices onto SE(3) (rotation block by SVD / polar factor).

    Use it for matrices printed with few decimals (such as the paper's Eq. 48), which the
    library's strict rotation check (``max|R^T R - I| <= 1e-6``) would otherwise reject.
    """
    T = np.array(pose, dtype=float, copy=True)
    U, _, Vt = np.linalg.svd(T[..., :3, :3])
    D = np.ones(T.shape[:-2] + (3,))
    D[..., 2] = np.sign(np.linalg.det(U @ Vt))
    T[..., :3, :3] = (U * D[..., None, :]) @ Vt
    T[..., 3, :] = (0.0, 0.0, 0.0, 1.0)
    return T


def rotation_angle_between(R1, R2):
    """Angle (radians) of the relative rotation ``R1^T R2``, robust near 0; shape (...)."""
    M = np.swapaxes(R1, -1, -2) @ R2
    v = np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0], M[..., 1, 0] - M[..., 0, 1]], -1)
    return np.arctan2(0.5 * np.linalg.norm(v, axis=-1), 0.5 * (np.trace(M, axis1=-2, axis2=-1) - 1.0))
