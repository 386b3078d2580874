"""Validation of the options that shape a path between its waypoints: the blend radius, the
stops and the via points or centres of arcs (:meth:`planner.CartesianPath.from_poses`); and of
the path parameters and indices its methods take.

Each bad value raises :class:`~planner.errors.PathError` naming the argument, the waypoint and
the problem.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping

import numpy as np

from kinematics.errors import ArmangleError
from kinematics.validation import as_finite_array, as_float_array, is_integer, is_real_number

from ..errors import PathError
from .curve import arc_through

__all__ = ["blend_radii", "stop_flags", "arcs_of", "checked", "path_parameters"]

#: The largest blend radius accepted, metres (a bound on obviously wrong units).
MAX_BLEND_RADIUS = 100.0


def checked(check, value, *args):
    """``check(value, *args)`` (a checker of :mod:`kinematics.validation`) with the library's
    errors raised as :class:`PathError`."""
    try:
        return check(value, *args)
    except ArmangleError as exc:
        raise PathError(str(exc)) from exc


def path_parameters(s) -> np.ndarray:
    """Path parameters s (any shape) as a finite float array, else a :class:`PathError` naming s."""
    return checked(as_finite_array, s, "s")


def _is_number(v) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float, np.integer, np.floating))


def blend_radii(blend_radius, M: int) -> np.ndarray:
    """The wanted blend radius per waypoint (M,), metres, from a scalar or M values (each
    finite, >= 0; the ends' values are not used: the ends are exact)."""
    if _is_number(blend_radius):
        if not (is_real_number(blend_radius) and 0 <= blend_radius <= MAX_BLEND_RADIUS):
            raise PathError(f"blend_radius must be a finite number of metres in [0, {MAX_BLEND_RADIUS:g}], got {blend_radius!r:.60}")
        r = np.full(M, float(blend_radius))
    else:
        try:
            r = as_float_array(blend_radius, "blend_radius")
        except ArmangleError as exc:
            raise PathError(f"blend_radius must be a number of metres or one per waypoint ({M}): {exc}") from exc
        if r.shape != (M,):
            raise PathError(f"blend_radius must be a number of metres or one per waypoint ({M}), got shape {r.shape}")
    bad = np.flatnonzero(~(np.isfinite(r) & (r >= 0) & (r <= MAX_BLEND_RADIUS)))
    if len(bad):
        i = int(bad[0])
        raise PathError(f"blend_radius of waypoint {i} must be a finite number of metres in [0, {MAX_BLEND_RADIUS:g}], "
                        f"got {r[i]:g}")
    return r


def stop_flags(stop, M: int) -> np.ndarray:
    """(M,) bool: where the motion must rest, from None or M booleans; the ends always."""
    flags = np.zeros(M, dtype=bool)
    if stop is not None:
        try:
            values = None if isinstance(stop, (str, bytes, Mapping)) else list(itertools.islice(stop, M + 1))
        except TypeError:  # not iterable (a number, a 0-d array)
            values = None
        if values is None or len(values) != M or not all(isinstance(v, (bool, np.bool_)) for v in values):
            raise PathError(f"stop must be None or one boolean per waypoint ({M}), got {stop!r}")
        flags[:] = values
    flags[[0, -1]] = True
    return flags


#: The two ends of an arc given by its centre must lie this close (m) to one circle.
RADIUS_TOLERANCE = 1e-6


def _points(name, mapping, M, max_coordinate) -> dict:
    """{waypoint k: (3,) point} of a ``via`` or ``center`` mapping, checked."""
    if mapping is None:
        return {}
    if not isinstance(mapping, Mapping):
        raise PathError(f"{name} must be None or a mapping {{waypoint: [x, y, z]}} (the arc into that waypoint), "
                        f"got {mapping!r}")
    out = {}
    for k, p in mapping.items():
        if not is_integer(k) or not 1 <= k <= M - 1:
            raise PathError(f"{name} keys must be waypoint indices in [1, {M - 1}] (the arc ends there), got {k!r}")
        try:
            v = np.asarray(p, dtype=float)
        except (TypeError, ValueError) as exc:
            raise PathError(f"{name}[{k}] must be a point [x, y, z] in metres, got {p!r}") from exc
        if v.shape != (3,) or not np.all(np.isfinite(v)) or np.abs(v).max() > max_coordinate:
            raise PathError(f"{name}[{k}] must be a finite point [x, y, z] within {max_coordinate:g} m of the origin, got {p!r}")
        out[int(k)] = v
    return out


def _arc_around(a, c, b, k):
    """(center, e1, e2, theta) of the shorter arc from a to b about the centre c."""
    ra, rb = np.linalg.norm(a - c), np.linalg.norm(b - c)
    if abs(ra - rb) > RADIUS_TOLERANCE or ra <= RADIUS_TOLERANCE:
        raise PathError(f"center[{k}]: waypoints {k - 1} and {k} lie {ra:.6g} m and {rb:.6g} m from it: an arc needs "
                        f"both ends on one circle (within {RADIUS_TOLERANCE:g} m)")
    n = np.cross(a - c, b - c)
    if np.linalg.norm(n) <= 1e-9 * ra * rb:
        raise PathError(f"center[{k}]: waypoints {k - 1} and {k} are opposite (or equal) on the circle, so the arc's "
                        "plane is not defined: give a via point instead")
    e1 = a - c
    e2 = np.cross(n / np.linalg.norm(n), e1)
    return c, e1, e2, float(np.arctan2((b - c) @ e2, (b - c) @ e1))


def arcs_of(via, center, points: np.ndarray, max_coordinate: float) -> dict:
    """{element i: (center, e1, e2, theta)} for ``via`` and ``center``: None or mappings
    {waypoint k: (3,) point}; the segment from waypoint k - 1 to waypoint k is the arc through
    the via point, or the shorter arc about the centre."""
    M = len(points)
    vias, centers = _points("via", via, M, max_coordinate), _points("center", center, M, max_coordinate)
    both = sorted(set(vias) & set(centers))
    if both:
        raise PathError(f"waypoint {both[0]} has both a via point and a center: give one")
    arcs = {}
    for k, v in vias.items():
        arc = arc_through(points[k - 1], v, points[k])
        if arc is None:
            raise PathError(f"via[{k}] lies on the line from waypoint {k - 1} to waypoint {k} (or on one of them): "
                            "an arc needs three points not on one line")
        arcs[k - 1] = arc
    for k, c in centers.items():
        arcs[k - 1] = _arc_around(points[k - 1], c, points[k], k)
    return arcs
