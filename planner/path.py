"""Cartesian paths: waypoint poses joined by straight segments (positions) and slerp
(orientations), sampled finely enough for IK-based following.

Units and frames: metres and radians, world frame (the arm's TCP poses). Quaternions are
``(w, x, y, z)`` (scalar first), unit norm. The path parameter ``s`` of a sample is the index
of the waypoint it follows plus the fraction along the segment, so ``s = 2.5`` is half way
from waypoint 2 to waypoint 3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinematics import _checks
from kinematics.errors import ArmangleError

from .errors import PathError

__all__ = ["CartesianPath", "quaternion_to_matrix", "matrix_to_quaternion", "slerp"]

#: Default largest translation between consecutive samples, metres.
DEFAULT_TRANSLATION_STEP = 0.005
#: Default largest rotation between consecutive samples, radians (0.5 degrees).
DEFAULT_ROTATION_STEP = np.deg2rad(0.5)
#: Consecutive waypoints closer than this in translation (m) and rotation (rad) are duplicates.
DUPLICATE_TOLERANCE = 1e-9


def quaternion_to_matrix(q):
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4) in (w, x, y, z) order."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    R = np.empty(q.shape[:-1] + (3, 3))
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz, wx, wy, wz = x * y, x * z, y * z, w * x, w * y, w * z
    R[..., 0, 0] = 1 - 2 * (yy + zz)
    R[..., 0, 1] = 2 * (xy - wz)
    R[..., 0, 2] = 2 * (xz + wy)
    R[..., 1, 0] = 2 * (xy + wz)
    R[..., 1, 1] = 1 - 2 * (xx + zz)
    R[..., 1, 2] = 2 * (yz - wx)
    R[..., 2, 0] = 2 * (xz - wy)
    R[..., 2, 1] = 2 * (yz + wx)
    R[..., 2, 2] = 1 - 2 * (xx + yy)
    return R


def matrix_to_quaternion(R):
    """Unit quaternions (..., 4), (w, x, y, z) with w >= 0, of rotation matrices (..., 3, 3)."""
    R = np.asarray(R, dtype=float)
    m = R
    t = np.trace(m, axis1=-2, axis2=-1)
    cand = np.stack(
        [
            np.stack([1 + t, m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1),
            np.stack([m[..., 2, 1] - m[..., 1, 2], 1 + 2 * m[..., 0, 0] - t, m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0]], -1),
            np.stack([m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0], 1 + 2 * m[..., 1, 1] - t, m[..., 1, 2] + m[..., 2, 1]], -1),
            np.stack([m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1], 1 + 2 * m[..., 2, 2] - t], -1),
        ],
        -2,
    )
    diag = np.stack([t, m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]], -1)
    best = np.argmax(diag, axis=-1)
    q = np.take_along_axis(cand, best[..., None, None], -2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0, -q, q)


def slerp(q0, q1, u):
    """Spherical interpolation of unit quaternions q0, q1 (4,) at fractions u (n,) -> (n, 4)."""
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    d = float(np.dot(q0, q1))
    if d < 0:
        q1, d = -q1, -d
    u = np.asarray(u, float)[:, None]
    if d > 1 - 1e-12:
        q = (1 - u) * q0 + u * q1
    else:
        th = np.arccos(d)
        q = (np.sin((1 - u) * th) * q0 + np.sin(u * th) * q1) / np.sin(th)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _rotation_angle(R0, R1):
    M = R0.T @ R1
    v = np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
    return float(np.arctan2(0.5 * np.linalg.norm(v), 0.5 * (np.trace(M) - 1.0)))


@dataclass(frozen=True)
class CartesianPath:
    """A sampled Cartesian path.

    Attributes
    ----------
    waypoints : (M, 4, 4) world <- TCP poses.
    poses : (N, 4, 4) the samples, waypoints included.
    s : (N,) path parameter (waypoint index + fraction).
    arc_length : (N,) cumulative TCP translation, metres.
    rotation_length : (N,) cumulative rotation angle, radians.
    sample_of_waypoint : (M,) index of each waypoint's sample.
    """

    waypoints: np.ndarray
    poses: np.ndarray
    s: np.ndarray
    arc_length: np.ndarray
    rotation_length: np.ndarray
    sample_of_waypoint: np.ndarray

    @classmethod
    def from_poses(cls, waypoints, translation_step=DEFAULT_TRANSLATION_STEP, rotation_step=DEFAULT_ROTATION_STEP):
        """Path through (M, 4, 4) world <- TCP waypoint poses, M >= 2."""
        try:
            W = _checks.as_pose(waypoints, "waypoints")
        except ArmangleError as exc:
            raise PathError(str(exc)) from exc
        if W.ndim != 3:
            raise PathError(f"waypoints must have shape (M, 4, 4), got {W.shape}")
        if len(W) < 2:
            raise PathError(f"a path needs at least two waypoints, got {len(W)}")
        for name, v in (("translation_step", translation_step), ("rotation_step", rotation_step)):
            if not (np.isfinite(v) and v > 0):
                raise PathError(f"{name} must be positive and finite, got {v}")
        quats = matrix_to_quaternion(W[:, :3, :3])
        poses, s, arc, rot, at = [W[:1]], [np.zeros(1)], [np.zeros(1)], [np.zeros(1)], [0]
        total_t, total_r, count = 0.0, 0.0, 1
        for i in range(len(W) - 1):
            dp = W[i + 1, :3, 3] - W[i, :3, 3]
            dist = float(np.linalg.norm(dp))
            ang = _rotation_angle(W[i, :3, :3], W[i + 1, :3, :3])
            if dist < DUPLICATE_TOLERANCE and ang < DUPLICATE_TOLERANCE:
                raise PathError(f"waypoints {i} and {i + 1} are duplicates (the segment has zero length)")
            n = max(1, int(np.ceil(max(dist / translation_step, ang / rotation_step) - 1e-9)))
            u = np.arange(1, n + 1) / n
            seg = np.tile(np.eye(4), (n, 1, 1))
            seg[:, :3, 3] = W[i, :3, 3] + u[:, None] * dp
            seg[:, :3, :3] = quaternion_to_matrix(slerp(quats[i], quats[i + 1], u))
            seg[-1] = W[i + 1]  # exact waypoint
            poses.append(seg)
            s.append(i + u)
            arc.append(total_t + u * dist)
            rot.append(total_r + u * ang)
            total_t += dist
            total_r += ang
            count += n
            at.append(count - 1)
        return cls(
            waypoints=W, poses=np.concatenate(poses), s=np.concatenate(s), arc_length=np.concatenate(arc),
            rotation_length=np.concatenate(rot), sample_of_waypoint=np.array(at),
        )

    @classmethod
    def from_positions_quaternions(cls, positions, quaternions, **kw):
        """Path through positions (M, 3) metres and unit quaternions (M, 4), (w, x, y, z)."""
        P = _checks.as_float_array(positions, "positions")
        Q = _checks.as_float_array(quaternions, "quaternions")
        if P.ndim != 2 or P.shape[1] != 3 or Q.shape != (P.shape[0], 4):
            raise PathError(f"positions must be (M, 3) and quaternions (M, 4), got {P.shape} and {Q.shape}")
        for name, a in (("positions", P), ("quaternions", Q)):
            if not np.all(np.isfinite(a)):
                raise PathError(f"{name} contain NaN or infinity")
        norms = np.linalg.norm(Q, axis=1)
        if np.any(np.abs(norms - 1.0) > 1e-6):
            raise PathError(f"quaternions must have unit norm (w, x, y, z); norms {norms}")
        T = np.tile(np.eye(4), (len(P), 1, 1))
        T[:, :3, :3] = quaternion_to_matrix(Q)
        T[:, :3, 3] = P
        return cls.from_poses(T, **kw)

    def pose_at(self, s) -> np.ndarray:
        """Poses (..., 4, 4) at path parameters s (...), clipped to [0, M - 1]: straight segments
        in position, slerp in orientation, exactly as the samples are made."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, len(self.waypoints) - 1)
        seg = np.minimum(np.floor(s).astype(int), len(self.waypoints) - 2)
        u = (s - seg)[..., None]
        W = self.waypoints
        quats = matrix_to_quaternion(W[:, :3, :3])
        q0, q1 = quats[seg], quats[seg + 1]
        d = np.sum(q0 * q1, axis=-1, keepdims=True)
        q1 = np.where(d < 0, -q1, q1)
        d = np.abs(d)
        th = np.arccos(np.clip(d, -1.0, 1.0))
        small = th < 1e-9
        sin_th = np.where(small, 1.0, np.sin(th))
        w0 = np.where(small, 1.0 - u, np.sin((1.0 - u) * th) / sin_th)
        w1 = np.where(small, u, np.sin(u * th) / sin_th)
        q = w0 * q0 + w1 * q1
        T = np.zeros(s.shape + (4, 4))
        T[..., :3, :3] = quaternion_to_matrix(q)
        T[..., :3, 3] = W[seg, :3, 3] + u * (W[seg + 1, :3, 3] - W[seg, :3, 3])
        T[..., 3, 3] = 1.0
        return T

    @property
    def segment_lengths(self) -> np.ndarray:
        """(M - 1,) translation length of each segment, metres."""
        return np.linalg.norm(np.diff(self.waypoints[:, :3, 3], axis=0), axis=1)

    @property
    def n_samples(self) -> int:
        return len(self.s)

    def waypoint_of(self, sample: int) -> int:
        """The waypoint whose segment holds ``sample`` (the last waypoint for the final sample)."""
        return int(min(np.floor(self.s[sample]), len(self.waypoints) - 1))
