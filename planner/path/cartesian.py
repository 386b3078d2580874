"""Cartesian paths: waypoint poses joined by straight segments (or circular arcs through a via
point) in position and by the geodesic (slerp) in orientation, optionally blended at the inner
waypoints by curvature-continuous curves (:mod:`planner.path.curve`), sampled finely enough for
IK-based following.

Units and frames: metres and radians, world frame (the arm's TCP poses). Quaternions are
``(w, x, y, z)`` (scalar first), unit norm. Rotations are computed with scipy's
:class:`~scipy.spatial.transform.Rotation`: the orientation at fraction u of segment i is
``R_i exp(u log(R_i^T R_{i+1}))``, the slerp of the two waypoints' rotations.

The path parameter ``s``. The motion rests at the *stops*: the two ends, every inner waypoint
without a blend (blend radius 0, the default) and every waypoint marked ``stop``. Between two
stops lies a *stretch*; ``s`` is the stretch's index plus the fraction along it, proportional
to the curve's length parameter lambda (:mod:`planner.path.curve`). Without blends every
waypoint is a stop, so ``s`` is the index of the waypoint a sample follows plus the fraction
along the segment: ``s = 2.5`` is half way from waypoint 2 to waypoint 3.
:attr:`CartesianPath.waypoint_s` gives each waypoint's s in general.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from kinematics.errors import ArmangleError
from kinematics.rotations import rotation_angle_between
from kinematics.validation import MAX_LENGTH, as_float_array, as_index, as_one_index, as_pose, is_integer, positive_number

from ..errors import PathError
from .curve import PathCurve
from .shape_inputs import arcs_of, blend_radii, checked, path_parameters, stop_flags
from .spline import SplineCurve

__all__ = ["CartesianPath", "DEFAULT_TRANSLATION_STEP", "DEFAULT_ROTATION_STEP", "DUPLICATE_TOLERANCE", "MAX_SAMPLES"]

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


def _sample_counts(curve: PathCurve, translation_step: float, rotation_step: float) -> np.ndarray:
    """Samples per element (M-1,) (at least one) so that consecutive samples lie at most
    ``translation_step`` (m) and ``rotation_step`` (rad) apart, blends included: on element i
    the rates are at most those of the element and of the neighbours it blends with."""
    t_rate, a_rate = curve.translation / curve.length, curve.angle / curve.length
    t_max, a_max = t_rate.copy(), a_rate.copy()
    into, out_of = curve.tau[:-1] > 0, curve.tau[1:] > 0  # element i blends at its start / end
    t_max[1:] = np.where(into[1:], np.maximum(t_max[1:], t_rate[:-1]), t_max[1:])
    a_max[1:] = np.where(into[1:], np.maximum(a_max[1:], a_rate[:-1]), a_max[1:])
    t_max[:-1] = np.where(out_of[:-1], np.maximum(t_max[:-1], t_rate[1:]), t_max[:-1])
    a_max[:-1] = np.where(out_of[:-1], np.maximum(a_max[:-1], a_rate[1:]), a_max[:-1])
    single = ~(into | out_of)  # a lone segment: its own translation and angle, as ever
    wanted_t = np.where(single, curve.translation, curve.length * t_max) / translation_step
    wanted_r = np.where(single, curve.angle, curve.length * a_max) / rotation_step
    return np.maximum(wanted_t, wanted_r)


@dataclass(frozen=True)
class CartesianPath:
    """A sampled Cartesian path.

    Waypoints are validated (rotations within ``max|R^T R - I| <= 1e-6``, det > 0) and their
    rotation blocks projected onto SO(3) once, at the input: ``waypoints`` holds the projected
    poses, which the samples, the planner and its checks use.

    Attributes
    ----------
    waypoints : (M, 4, 4) world <- TCP poses (rotations projected onto SO(3)).
    poses : (N, 4, 4) the samples; the stops (the ends and unblended waypoints) exactly.
    s : (N,) path parameter (stretch index + fraction; see the module doc).
    arc_length : (N,) cumulative TCP translation along the (blended) path, metres.
    rotation_length : (N,) cumulative rotation angle, radians.
    sample_of_waypoint : (M,) index of each waypoint's sample (a blended waypoint's: the
        sample at its corner's parameter, the middle of its blend).
    curve : :class:`~planner.path.curve.PathCurve` (or :class:`~planner.path.spline.SplineCurve`), the geometry.
    stops : (M,) bool, where the motion rests (the ends, unblended and ``stop`` waypoints).
    blend_requested : (M,) the blend radius asked for per waypoint, metres.
    """

    waypoints: np.ndarray
    poses: np.ndarray
    s: np.ndarray
    arc_length: np.ndarray
    rotation_length: np.ndarray
    sample_of_waypoint: np.ndarray
    curve: PathCurve | SplineCurve
    stops: np.ndarray
    blend_requested: np.ndarray

    @classmethod
    def from_poses(
        cls, waypoints: ArrayLike, translation_step: float = DEFAULT_TRANSLATION_STEP,
        rotation_step: float = DEFAULT_ROTATION_STEP, *, blend_radius: float | ArrayLike = 0.0,
        stop: ArrayLike | None = None, via: Mapping | None = None, center: Mapping | None = None,
        spline: bool = False,
    ) -> CartesianPath:
        """Path through (M, 4, 4) world <- TCP waypoint poses, M >= 2, sampled at most
        ``translation_step`` metres and ``rotation_step`` radians apart.

        ``blend_radius`` (m; a scalar or one per waypoint; 0, the default, keeps the exact
        corner and a stop there) rounds each inner waypoint's corner on a G2 blend that leaves
        the incoming segment at that distance from the corner and joins the outgoing one at
        the same distance (on translation-dominated segments; see :mod:`planner.path.curve`),
        clipped to half of each neighbouring segment: :attr:`blend_radius` holds the radii
        used, :attr:`blend_clipped` the waypoints clipped. ``stop`` (M booleans) forces a rest
        at a waypoint (its corner exact) inside a blended path. ``via`` {k: [x, y, z]} makes
        the segment into waypoint k a circular arc through that point, ``center`` {k: [x, y,
        z]} the shorter arc about that centre (the orientation slerped along it). ``spline=True``
        replaces segments and blends by C2 splines through every waypoint, resting only at the
        ends and the ``stop`` waypoints (:mod:`planner.path.spline`: for dense paths sampled
        from a smooth curve)."""
        try:
            W = as_pose(waypoints, "waypoints")
        except ArmangleError as exc:
            raise PathError(str(exc)) from exc
        if W.ndim != 3:
            raise PathError(f"waypoints must have shape (M, 4, 4), got {W.shape}")
        if len(W) < 2:
            raise PathError(f"a path needs at least two waypoints, got {len(W)}")
        for name, v in (("translation_step", translation_step), ("rotation_step", rotation_step)):
            checked(positive_number, name, v)
        far = np.flatnonzero(np.abs(W[:, :3, 3]).max(axis=1) > MAX_LENGTH)
        if len(far):
            i = int(far[0])
            raise PathError(f"waypoints[{i}] lies {np.abs(W[i, :3, 3]).max():.3g} m from the origin (more than "
                            f"{MAX_LENGTH:g} m: positions are metres)")
        W = _projected(W)
        _, dist, ang, rotvec = _segments(W)
        dup = np.flatnonzero((dist < DUPLICATE_TOLERANCE) & (ang < DUPLICATE_TOLERANCE))
        if len(dup):
            i = int(dup[0])
            raise PathError(f"waypoints {i} and {i + 1} are duplicates (the segment has zero length)")
        wanted_r = blend_radii(blend_radius, len(W))
        stops = stop_flags(stop, len(W))
        if not isinstance(spline, (bool, np.bool_)):
            raise PathError(f"spline must be True or False, got {spline!r}")
        if spline:
            if np.any(wanted_r[1:-1] > 0) or via or center:
                raise PathError("spline=True passes every waypoint on a C2 spline: give no blend_radius, via or center with it")
            curve = SplineCurve.build(W, dist, ang, stops)
        else:
            arcs = arcs_of(via, center, W[:, :3, 3], MAX_LENGTH)
            curve = PathCurve.build(W, rotvec, ang, arcs, np.where(stops, 0.0, wanted_r))
        stops = stops | ~curve.passes
        wanted = _sample_counts(curve, translation_step, rotation_step)
        total = float(np.sum(np.ceil(wanted)))
        if not total <= MAX_SAMPLES:
            raise PathError(
                f"the path would have {total:.3g} samples (more than {MAX_SAMPLES:,}): translation_step "
                f"{translation_step:g} m and rotation_step {rotation_step:g} rad are too small for its "
                f"{curve.translation.sum():.3g} m and {ang.sum():.3g} rad"
            )
        n = np.maximum(1, np.ceil(wanted - 1e-9)).astype(np.int64)
        at = np.concatenate(([0], np.cumsum(n)))
        seg = np.repeat(np.arange(len(n)), n)
        u = (np.arange(at[-1]) - at[:-1][seg] + 1) / n[seg]
        blank = cls(W, np.empty((0, 4, 4)), np.empty(0), np.empty(0), np.empty(0), at, curve, stops, wanted_r)
        s = np.concatenate(([0.0], blank._s_of_element(seg, u)))
        return blank._with_s(s)

    @classmethod
    def from_positions_quaternions(cls, positions: ArrayLike, quaternions: ArrayLike, **kw) -> CartesianPath:
        """Path through positions (M, 3) metres and unit quaternions (M, 4), (w, x, y, z); a norm
        within ``QUATERNION_TOLERANCE`` of 1 is normalised, a farther one refused. ``kw`` go to
        :meth:`from_poses`."""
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

    # --- the parameter s and the curve's lambda -------------------------------------------
    @cached_property
    def _stop_index(self) -> np.ndarray:
        """(K+1,) the waypoints where the motion rests."""
        return np.flatnonzero(self.stops)

    @cached_property
    def _stretch_of_element(self) -> np.ndarray:
        """(M-1,) the stretch holding each element."""
        return np.searchsorted(self._stop_index, np.arange(len(self.waypoints) - 1), side="right") - 1

    @property
    def n_stretches(self) -> int:
        """Number of stretches K (motions from rest to rest): M - 1 without blends."""
        return len(self._stop_index) - 1

    @property
    def stretch_segments(self) -> np.ndarray:
        """(K,) the number of waypoint segments in each stretch (all 1 without blends)."""
        return np.diff(self._stop_index)

    def _stretch_lambda(self, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """lambda at the start of stretches k and their lengths."""
        knots = self.curve.knots[self._stop_index]
        return knots[k], knots[k + 1] - knots[k]

    def _s_of_element(self, i: np.ndarray, u: np.ndarray) -> np.ndarray:
        """s at fractions u of elements i (a lone segment's s is its stretch index + u)."""
        k = self._stretch_of_element[i]
        lam0, L = self._stretch_lambda(k)
        lam = self.curve.knots[i] * (1.0 - u) + self.curve.knots[i + 1] * u  # exact at both ends
        single = self._stop_index[k + 1] - self._stop_index[k] == 1
        return np.where(single, k + u, k + (lam - lam0) / L)

    def _where(self, s: np.ndarray) -> tuple:
        """The curve's :meth:`~planner.path.curve.PathCurve.locate` tuple at s (n,) (clipped)."""
        K = self.n_stretches
        s = np.clip(s, 0.0, K)
        k = np.minimum(np.floor(s).astype(np.int64), K - 1)
        f = s - k
        single = self._stop_index[k + 1] - self._stop_index[k] == 1
        lam0, L = self._stretch_lambda(k)
        i, u, j, sigma = self.curve.locate(lam0 + f * L)
        first = self._stop_index[k]
        return np.where(single, first, i), np.where(single, f, u), np.where(single, -1, j), sigma

    def _with_s(self, s: np.ndarray, poses: np.ndarray | None = None) -> CartesianPath:
        """The path with its samples at the sorted s (N,) (every element boundary among them),
        their poses computed unless given."""
        where = self._where(s)
        if poses is None:
            poses = self.curve.pose(where)
            poses[np.searchsorted(s, np.arange(self.n_stretches + 1, dtype=float))] = self.waypoints[self._stop_index]  # exact stops
        tr, ro = self.curve.lengths(where)
        return replace(self, poses=poses, s=s, arc_length=tr, rotation_length=ro,
                       sample_of_waypoint=np.searchsorted(s, self.waypoint_s))

    @cached_property
    def waypoint_s(self) -> np.ndarray:
        """(M,) s of each waypoint (a blended waypoint's: its corner's parameter, mid-blend)."""
        M = len(self.waypoints)
        i = np.minimum(np.arange(M), M - 2)
        return self._s_of_element(i, (np.arange(M) > M - 2).astype(float))

    # --- the pose -----------------------------------------------------------------------
    def pose_at(self, s: ArrayLike) -> np.ndarray:
        """Poses (..., 4, 4) at path parameters s (...), clipped to [0, K]: the lines, arcs,
        slerps and blends, exactly as the samples are made."""
        s = path_parameters(s)
        return self.curve.pose(self._where(s.reshape(-1))).reshape(s.shape + (4, 4))

    def tcp_rate(self, s: ArrayLike) -> np.ndarray:
        """|dp/ds| (...) at s (...): metres of TCP translation per unit of s (on a line
        without blends, the segment's length)."""
        s = path_parameters(s)
        flat = np.clip(s.reshape(-1), 0.0, self.n_stretches)
        k = np.minimum(np.floor(flat).astype(np.int64), self.n_stretches - 1)
        v, _ = self.curve.rates(self._where(flat))
        return (np.linalg.norm(v, axis=1) * self._stretch_lambda(k)[1]).reshape(s.shape)

    @property
    def blend_radius(self) -> np.ndarray:
        """(M,) the blend radius used at each waypoint, metres (0 at the stops)."""
        return self.curve.tau.copy()

    @property
    def blend_s(self) -> np.ndarray:
        """(M, 2) the path parameters where each waypoint's blend begins and ends (both equal
        to the waypoint's s where it has none)."""
        M = len(self.waypoints)
        k = self._stretch_of_element[np.minimum(np.arange(M), M - 2)]
        L = self._stretch_lambda(k)[1]
        half = self.curve.tau / L
        return np.stack([self.waypoint_s - half, self.waypoint_s + half], axis=1)

    @property
    def blend_clipped(self) -> np.ndarray:
        """The inner waypoints (indices) whose blend radius was clipped below the one asked for
        (to half of a neighbouring segment)."""
        inner = np.zeros(len(self.waypoints), dtype=bool)
        inner[1:-1] = True
        return np.flatnonzero(inner & ~self.stops & (self.curve.tau < self.blend_requested))

    @cached_property
    def step_ratio(self) -> np.ndarray:
        """(N-1,) each sample interval's length relative to the same stretch of path sampled at
        the default steps (1 there; 0.1 for a path sampled ten times finer, or for an interval
        :meth:`refined` into ten). The planner weighs its sums by it, so that its choice of the
        arm angle converges as the sampling gets finer."""
        n_default = np.maximum(1, np.ceil(_sample_counts(self.curve, DEFAULT_TRANSLATION_STEP, DEFAULT_ROTATION_STEP) - 1e-9))
        i = self._where(self.s[:-1])[0]
        k = self._stretch_of_element[i]
        return np.diff(self.s) * n_default[i] * (self._stretch_lambda(k)[1] / self.curve.length[i])

    def refined(self, intervals: ArrayLike, parts: int) -> CartesianPath:
        """The path with each sample interval ``intervals`` (indices into the N-1 intervals)
        cut into ``parts`` equal pieces in s (new samples on the same curve); the waypoints and
        the other samples are unchanged."""
        if not is_integer(parts) or parts < 1:
            raise PathError(f"parts must be an integer >= 1, got {parts!r}")
        if parts > MAX_SAMPLES:
            raise PathError(f"parts must be at most {MAX_SAMPLES:,} (a path has at most that many samples), got {parts!r}")
        idx = np.unique(checked(as_index, intervals, "intervals", self.n_samples - 1))
        if len(idx) == 0 or parts == 1:
            return self
        if self.n_samples + len(idx) * (parts - 1) > MAX_SAMPLES:
            raise PathError(f"cutting {len(idx)} intervals into {parts} would give more than {MAX_SAMPLES:,} samples")
        u = np.arange(1, parts) / parts
        return self.with_samples((self.s[idx, None] + u * (self.s[idx + 1] - self.s[idx])[:, None]).ravel())

    def with_samples(self, new_s: ArrayLike) -> CartesianPath:
        """The path with samples added at path parameters ``new_s`` (strictly inside (0, K),
        not equal to an existing sample's s); the waypoints and the other samples unchanged."""
        new_s = np.unique(checked(as_float_array, new_s, "new_s").ravel())
        if self.n_samples + len(new_s) > MAX_SAMPLES:
            raise PathError(f"{len(new_s)} new samples would give more than {MAX_SAMPLES:,}")
        if not np.all(np.isfinite(new_s)) or np.any(np.isin(new_s, self.s)) or np.any(
                (new_s <= 0) | (new_s >= self.n_stretches)):
            raise PathError("new samples must lie strictly inside the path, away from the existing ones")
        s = np.concatenate([self.s, new_s])
        order = np.argsort(s, kind="stable")
        poses = np.concatenate([self.poses, self.pose_at(new_s)])[order]  # the old samples bit for bit
        return self._with_s(s[order], poses)

    def without_samples(self, samples: ArrayLike) -> CartesianPath:
        """The path without the samples at indices ``samples`` (neither end, nor where an
        element or a blend begins); the waypoints and the other samples unchanged."""
        idx = np.unique(checked(as_index, samples, "samples", self.n_samples))
        u = self._where(self.s[idx])[1]
        if np.any((idx == 0) | (idx == self.n_samples - 1) | (u == 0.0) | np.isin(self.s[idx], self.blend_s)):
            raise PathError("only a sample inside an element of the path can be removed, not an end or a boundary")
        keep = np.setdiff1d(np.arange(self.n_samples), idx)
        return self._with_s(self.s[keep], self.poses[keep])

    @property
    def segment_lengths(self) -> np.ndarray:
        """(M - 1,) TCP translation of each segment (line or arc) between waypoints, metres."""
        return self.curve.translation.copy()

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return len(self.s)

    def waypoint_of(self, sample: int) -> int:
        """The waypoint whose segment holds ``sample`` (the last waypoint for the final sample)."""
        return self.waypoint_at(float(self.s[checked(as_one_index, sample, "sample", self.n_samples)]))

    def waypoint_at(self, s: float) -> int:
        """The waypoint whose segment holds path parameter s (the last waypoint at the end)."""
        s = path_parameters(s)
        if s.ndim:
            raise PathError(f"s must be one path parameter, got shape {s.shape}")
        return int(np.clip(np.searchsorted(self.waypoint_s, s, side="right") - 1, 0, len(self.waypoints) - 1))

    def segment_at(self, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(segment index, fraction between its two waypoints' s) at s (...): for values given
        per waypoint and blended along the path."""
        s = path_parameters(s)
        seg = np.clip(np.searchsorted(self.waypoint_s, s, side="right") - 1, 0, len(self.waypoints) - 2)
        w0, w1 = self.waypoint_s[seg], self.waypoint_s[seg + 1]
        return seg, np.clip((s - w0) / (w1 - w0), 0.0, 1.0)
