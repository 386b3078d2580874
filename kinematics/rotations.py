"""SO(3)/SE(3) helpers: rotations about an axis, the angle between rotations, and the
projection of a rounded matrix onto SE(3).

Built on :class:`scipy.spatial.transform.Rotation` where it does the job. All functions are
vectorised over leading dimensions; angles are radians, positions metres.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .errors import InvalidArgumentError, NonFiniteError, ShapeError
from .validation import ROTATION_TOLERANCE, as_finite_array, as_float_array

__all__ = ["rotation_about", "nearest_pose", "rotation_angle_between", "unit_vector"]


def rotation_about(axis, angle) -> np.ndarray:
    """Rotation matrices (..., 3, 3) about unit ``axis`` (..., 3) by ``angle`` (...), right-handed.

    Raises :class:`~kinematics.errors.ShapeError` (not real numbers; an axis not (..., 3); shapes
    that do not broadcast), :class:`~kinematics.errors.NonFiniteError` and
    :class:`~kinematics.errors.InvalidArgumentError` for an axis whose length is not 1 (within
    ``ROTATION_TOLERANCE``: it would scale the angle)."""
    k = as_finite_array(axis, "axis")
    a = as_finite_array(angle, "angle")
    if k.ndim < 1 or k.shape[-1] != 3:
        raise ShapeError(f"axis must have shape (..., 3), got {k.shape}")
    with np.errstate(over="ignore"):  # (an axis of huge entries: its norm is inf, refused below)
        norm = np.linalg.norm(k, axis=-1)
    if np.any(np.abs(norm - 1.0) > ROTATION_TOLERANCE):
        bad = float(norm.flat[int(np.argmax(np.abs(norm - 1.0)))])
        raise InvalidArgumentError(f"axis must be a unit vector, got one of length {bad:.6g}", argument="axis")
    try:
        shape = np.broadcast_shapes(k.shape[:-1], a.shape)
    except ValueError as exc:
        raise ShapeError(f"axis batch shape {k.shape[:-1]} and angle shape {a.shape} do not broadcast") from exc
    rotvec = np.broadcast_to(k, shape + (3,)) * np.broadcast_to(a, shape)[..., None]
    return Rotation.from_rotvec(rotvec.reshape(-1, 3)).as_matrix().reshape(shape + (3, 3))


def nearest_pose(pose) -> np.ndarray:
    """Project (..., 4, 4) near-rigid matrices onto SE(3) (the rotation block's polar factor).

    Use it for matrices printed with few decimals (such as the paper's Eq. 48), which the
    library's strict rotation check (``max|R^T R - I| <= 1e-6``) would otherwise reject.
    Raises :class:`~kinematics.errors.ShapeError` unless the shape is (..., 4, 4) and
    :class:`~kinematics.errors.NonFiniteError` for NaN or infinite entries.
    """
    T = np.array(as_float_array(pose, "pose"), dtype=float, copy=True)
    if T.ndim < 2 or T.shape[-2:] != (4, 4):
        raise ShapeError(f"pose must have shape (..., 4, 4), got {T.shape}")
    if not np.all(np.isfinite(T)):
        raise NonFiniteError("pose contains NaN or infinity: it cannot be projected onto SE(3)")
    U, _, Vt = np.linalg.svd(T[..., :3, :3])
    D = np.ones(T.shape[:-2] + (3,))
    D[..., 2] = np.sign(np.linalg.det(U @ Vt))
    T[..., :3, :3] = (U * D[..., None, :]) @ Vt
    T[..., 3, :] = (0.0, 0.0, 0.0, 1.0)
    return T


def rotation_angle_between(R1, R2) -> np.ndarray:
    """Angle (...) in radians of the relative rotation ``R1^T R2`` of (..., 3, 3) rotations, robust near 0."""
    M = np.swapaxes(R1, -1, -2) @ R2
    v = np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0], M[..., 1, 0] - M[..., 0, 1]], -1)
    return np.arctan2(0.5 * np.linalg.norm(v, axis=-1), 0.5 * (np.trace(M, axis1=-2, axis2=-1) - 1.0))


def unit_vector(v) -> np.ndarray:
    """``v`` (..., 3), finite and nonzero, scaled to unit length: by its largest entry first, so
    that the norm of huge entries (1e200) cannot overflow to inf."""
    v = np.asarray(v, float)
    v = v / np.abs(v).max(axis=-1, keepdims=True)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)
