"""Cartesian paths: waypoint poses joined by straight segments in position and by the
geodesic (slerp) in orientation, sampled finely enough for IK-based following.

Units and frames: metres and radians, world frame (the arm's TCP poses). Quaternions are
``(w, x, y, z)`` (scalar first), unit norm. The path parameter ``s`` of a sample is the index
of the waypoint it follows plus the fraction along the segment, so ``s = 2.5`` is half way
from waypoint 2 to waypoint 3. Rotations are computed with scipy's
:class:`~scipy.spatial.transform.Rotation`: the orientation at fraction u of segment i is
``R_i exp(u log(R_i^T R_{i+1}))``, the slerp of the two waypoints' rotations.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from kinematics.errors import ArmangleError
from kinematics.rotations import rotation_angle_between
from kinematics.validation import as_float_array, as_pose

from ..errors import PathError

__all__ = ["CartesianPath", "DEFAULT_TRANSLATION_STEP", "DEFAULT_ROTATION_STEP", "DUPLICATE_TOLERANCE", "MAX_SAMPLES", "MAX_COORDINATE"]

#: Default largest translation between consecutive samples, metres.
DEFAULT_TRANSLATION_STEP = 0.005
#: Default largest rotation between consecutive samples, radians (0.5 degrees).
DEFAULT_ROTATION_STEP = np.deg2rad(0.5)
#: Consecutive waypoints closer than this in translation (m) and rotation (rad) are duplicates.
DUPLICATE_TOLERANCE = 1e-9
#: Quaternions whose norm is within this of 1 (copied with 4 decimals, say) are normalised.
QUATERNION_TOLERANCE = 1e-3
#: The most samples a path may have (a bound on the memory and time asked for).
MAX_SAMPLES = 1_000_000
#: Waypoint positions must lie within this distance of the world origin, metres.
MAX_COORDINATE = 1e3


def _segments(W):
    """Per segment of waypoints W (M, 4, 4): translation (M-1, 3), length (M-1,), rotation
    angle (M-1,) and the rotation vector of R_i^T R_{i+1} (M-1, 3)."""
    dp = np.diff(W[:, :3, 3], axis=0)
    rel = Rotation.from_matrix(np.swapaxes(W[:-1, :3, :3], -1, -2) @ W[1:, :3, :3])
    return dp, np.linalg.norm(dp, axis=1), rotation_angle_between(W[:-1, :3, :3], W[1:, :3, :3]), rel.as_rotvec()


def _projected(W):
    """Waypoints (M, 4, 4) with every rotation block replaced by the nearest rotation (its
    polar factor): accepted rotations (``max|R^T R - I| <= 1e-6``) become orthonormal to
    rounding, so the samples, IK and the final check against them are exact."""
    U, _, Vt = np.linalg.svd(W[:, :3, :3])
    P = W.copy()
    P[:, :3, :3] = U @ Vt  # det > 0 is already checked
    P[:, 3, :] = (0.0, 0.0, 0.0, 1.0)
    return P


def _interpolate(W, rotvec, seg, u):
    """Poses (n, 4, 4) at fractions u (n,) of segments seg (n,) of waypoints W."""
    T = np.zeros((len(u), 4, 4))
    # R_i exp(u r_i): the rotations as matrices, composed by one batched product (scipy's
    # Rotation composition costs 5x more here)
    T[:, :3, :3] = W[seg, :3, :3] @ Rotation.from_rotvec(u[:, None] * rotvec[seg]).as_matrix()
    T[:, :3, 3] = W[seg, :3, 3] + u[:, None] * (W[seg + 1, :3, 3] - W[seg, :3, 3])
    T[:, 3, 3] = 1.0
    return T


@dataclass(frozen=True)
class CartesianPath:
    """A sampled Cartesian path.

    Waypoints are validated (rotations within ``max|R^T R - I| <= 1e-6``, det > 0) and their
    rotation blocks projected onto SO(3) once, at the input: ``waypoints`` holds the projected
    poses, which the samples, the planner and its checks use.

    Attributes
    ----------
    waypoints : (M, 4, 4) world <- TCP poses (rotations projected onto SO(3)).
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
    def from_poses(
        cls, waypoints: ArrayLike, translation_step: float = DEFAULT_TRANSLATION_STEP, rotation_step: float = DEFAULT_ROTATION_STEP
    ) -> CartesianPath:
        """Path through (M, 4, 4) world <- TCP waypoint poses, M >= 2, sampled at most
        ``translation_step`` metres and ``rotation_step`` radians apart."""
        try:
            W = as_pose(waypoints, "waypoints")
        except ArmangleError as exc:
            raise PathError(str(exc)) from exc
        if W.ndim != 3:
            raise PathError(f"waypoints must have shape (M, 4, 4), got {W.shape}")
        if len(W) < 2:
            raise PathError(f"a path needs at least two waypoints, got {len(W)}")
        for name, v in (("translation_step", translation_step), ("rotation_step", rotation_step)):
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not (np.isfinite(v) and v > 0):
                raise PathError(f"{name} must be a positive finite number, got {v!r}")
        far = np.flatnonzero(np.abs(W[:, :3, 3]).max(axis=1) > MAX_COORDINATE)
        if len(far):
            i = int(far[0])
            raise PathError(f"waypoints[{i}] lies {np.abs(W[i, :3, 3]).max():.3g} m from the origin (more than "
                            f"{MAX_COORDINATE:g} m: positions are metres)")
        W = _projected(W)
        dp, dist, ang, rotvec = _segments(W)
        dup = np.flatnonzero((dist < DUPLICATE_TOLERANCE) & (ang < DUPLICATE_TOLERANCE))
        if len(dup):
            i = int(dup[0])
            raise PathError(f"waypoints {i} and {i + 1} are duplicates (the segment has zero length)")
        wanted = np.maximum(dist / translation_step, ang / rotation_step)
        total = float(np.sum(np.ceil(wanted)))
        if not total <= MAX_SAMPLES:
            raise PathError(
                f"the path would have {total:.3g} samples (more than {MAX_SAMPLES:,}): translation_step "
                f"{translation_step:g} m and rotation_step {rotation_step:g} rad are too small for its "
                f"{dist.sum():.3g} m and {ang.sum():.3g} rad"
            )
        n = np.maximum(1, np.ceil(wanted - 1e-9)).astype(np.int64)
        at = np.concatenate(([0], np.cumsum(n)))
        seg = np.repeat(np.arange(len(n)), n)
        u = (np.arange(at[-1]) - at[:-1][seg] + 1) / n[seg]
        poses = np.concatenate([W[:1], _interpolate(W, rotvec, seg, u)])
        poses[at[1:]] = W[1:]  # exact waypoints
        starts_t = np.concatenate(([0.0], np.cumsum(dist)))
        starts_r = np.concatenate(([0.0], np.cumsum(ang)))
        return cls(
            waypoints=W, poses=poses, s=np.concatenate(([0.0], seg + u)),
            arc_length=np.concatenate(([0.0], starts_t[seg] + u * dist[seg])),
            rotation_length=np.concatenate(([0.0], starts_r[seg] + u * ang[seg])), sample_of_waypoint=at,
        )

    @classmethod
    def from_positions_quaternions(cls, positions: ArrayLike, quaternions: ArrayLike, **kw) -> CartesianPath:
        """Path through positions (M, 3) metres and unit quaternions (M, 4), (w, x, y, z); a norm
        within ``QUATERNION_TOLERANCE`` of 1 is normalised, a farther one refused."""
        P = as_float_array(positions, "positions")
        Q = as_float_array(quaternions, "quaternions")
        if P.ndim != 2 or P.shape[1] != 3 or Q.shape != (P.shape[0], 4):
            raise PathError(f"positions must be (M, 3) and quaternions (M, 4), got {P.shape} and {Q.shape}")
        for name, a in (("positions", P), ("quaternions", Q)):
            if not np.all(np.isfinite(a)):
                raise PathError(f"{name} contain NaN or infinity")
        norms = np.linalg.norm(Q, axis=1)
        off = np.flatnonzero(np.abs(norms - 1.0) > QUATERNION_TOLERANCE)
        if len(off):
            i = int(off[0])
            raise PathError(f"quaternions[{i}] must have unit norm (w, x, y, z), got norm {norms[i]:.6g} "
                            f"(accepted: within {QUATERNION_TOLERANCE:g} of 1, then normalised)")
        Q = Q / norms[:, None]
        T = np.tile(np.eye(4), (len(P), 1, 1))
        T[:, :3, :3] = Rotation.from_quat(Q, scalar_first=True).as_matrix()
        T[:, :3, 3] = P
        return cls.from_poses(T, **kw)

    @cached_property
    def _rotvec(self) -> np.ndarray:
        """(M-1, 3) rotation vectors of R_i^T R_{i+1}."""
        return _segments(self.waypoints)[3]

    def pose_at(self, s: ArrayLike) -> np.ndarray:
        """Poses (..., 4, 4) at path parameters s (...), clipped to [0, M - 1]: straight segments
        in position, slerp in orientation, exactly as the samples are made."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, len(self.waypoints) - 1)
        flat = s.reshape(-1)
        seg = np.minimum(np.floor(flat).astype(int), len(self.waypoints) - 2)
        return _interpolate(self.waypoints, self._rotvec, seg, flat - seg).reshape(s.shape + (4, 4))

    @cached_property
    def step_ratio(self) -> np.ndarray:
        """(N-1,) each sample interval's length relative to the same segment sampled at the
        default steps (1 there; 0.1 for a path sampled ten times finer, or for an interval
        :meth:`refined` into ten). The planner weighs its sums by it, so that its choice of the
        arm angle converges as the sampling gets finer."""
        _, dist, ang, _ = _segments(self.waypoints)
        n_default = np.maximum(1, np.ceil(np.maximum(dist / DEFAULT_TRANSLATION_STEP, ang / DEFAULT_ROTATION_STEP) - 1e-9))
        seg = np.minimum(np.floor(self.s[:-1]).astype(np.int64), len(dist) - 1)
        return np.diff(self.s) * n_default[seg]

    def refined(self, intervals: ArrayLike, parts: int) -> CartesianPath:
        """The path with each sample interval ``intervals`` (indices into the N-1 intervals)
        cut into ``parts`` equal pieces in s (new samples on the same segments and slerps);
        the waypoints and the other samples are unchanged."""
        if isinstance(parts, bool) or not isinstance(parts, (int, np.integer)) or parts < 1:
            raise PathError(f"parts must be an integer >= 1, got {parts!r}")
        try:
            idx = np.unique(np.asarray(intervals, dtype=np.int64))
        except (TypeError, ValueError, OverflowError) as exc:
            raise PathError(f"intervals must be integer interval indices, got {intervals!r}") from exc
        if len(idx) == 0 or parts == 1:
            return self
        if idx[0] < 0 or idx[-1] >= self.n_samples - 1:
            raise PathError(f"interval indices must lie in [0, {self.n_samples - 2}], got {idx[0]}..{idx[-1]}")
        u = np.arange(1, parts) / parts
        return self.with_samples((self.s[idx, None] + u * (self.s[idx + 1] - self.s[idx])[:, None]).ravel())

    def with_samples(self, new_s: ArrayLike) -> CartesianPath:
        """The path with samples added at path parameters ``new_s`` (strictly inside (0, M-1),
        not equal to an existing sample's s); the waypoints and the other samples unchanged."""
        try:
            new_s = np.unique(as_float_array(new_s, "new_s").ravel())
        except ArmangleError as exc:
            raise PathError(str(exc)) from exc
        if not np.all(np.isfinite(new_s)) or np.any(np.isin(new_s, self.s)) or np.any(
                (new_s <= 0) | (new_s >= len(self.waypoints) - 1)):
            raise PathError("new samples must lie strictly inside the path, away from the existing ones")
        s = np.concatenate([self.s, new_s])
        order = np.argsort(s, kind="stable")
        s = s[order]
        poses = np.concatenate([self.poses, self.pose_at(new_s)])[order]
        _, dist, ang, _ = _segments(self.waypoints)
        seg = np.minimum(np.floor(s).astype(np.int64), len(dist) - 1)
        frac = s - seg
        starts_t = np.concatenate(([0.0], np.cumsum(dist)))
        starts_r = np.concatenate(([0.0], np.cumsum(ang)))
        where = np.searchsorted(s, np.arange(len(self.waypoints)).astype(float))
        return CartesianPath(
            waypoints=self.waypoints, poses=poses, s=s, arc_length=starts_t[seg] + frac * dist[seg],
            rotation_length=starts_r[seg] + frac * ang[seg], sample_of_waypoint=where,
        )

    @property
    def segment_lengths(self) -> np.ndarray:
        """(M - 1,) translation length of each segment, metres."""
        return np.linalg.norm(np.diff(self.waypoints[:, :3, 3], axis=0), axis=1)

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return len(self.s)

    def waypoint_of(self, sample: int) -> int:
        """The waypoint whose segment holds ``sample`` (the last waypoint for the final sample)."""
        return int(min(np.floor(self.s[sample]), len(self.waypoints) - 1))
