"""The fields of a path file that shape the path between its waypoints: ``blend_radius`` and
``spline`` in ``[options]``, ``blend_radius``, ``stop``, ``dwell``, ``via`` and ``center`` on waypoints
(see :func:`planner.CartesianPath.from_poses`)."""

from __future__ import annotations

import numpy as np

from kinematics.validation import MAX_LENGTH

from ..errors import PathError, PathFileError
from ..path.shape_inputs import MAX_BLEND_RADIUS, arcs_of
from .fields import number, show, vector

__all__ = ["shape_options", "check_arcs"]


def _radius(value, field) -> float:
    """A blend radius (metres, in [0, MAX_BLEND_RADIUS]) of the file, or an error naming ``field``."""
    r = number(value, field)
    if not 0 <= r <= MAX_BLEND_RADIUS:
        raise PathFileError(f"{field} must be metres in [0, {MAX_BLEND_RADIUS:g}], got {show(value)}", field=field)
    return r


def shape_options(items, options) -> dict:
    """Keyword arguments ``blend_radius``, ``stop``, ``dwell``, ``via``, ``center`` and ``spline`` of
    :func:`planner.plan` from the waypoints' own fields and ``options.blend_radius``,
    ``options.spline`` (a waypoint's value wins)."""
    M = len(items)
    radius = np.full(M, _radius(options["blend_radius"], "options.blend_radius") if "blend_radius" in options else 0.0)
    stop, via, center, dwell = np.zeros(M, dtype=bool), {}, {}, np.zeros(M)
    for i, w in enumerate(items):
        if "blend_radius" in w:
            radius[i] = _radius(w["blend_radius"], f"waypoints[{i}].blend_radius")
        if "stop" in w:
            if not isinstance(w["stop"], bool):
                raise PathFileError(f"waypoints[{i}].stop must be true or false, got {show(w['stop'])}", field=f"waypoints[{i}].stop")
            stop[i] = w["stop"]
        if "dwell" in w:
            dwell[i] = number(w["dwell"], f"waypoints[{i}].dwell")
            if not 0 <= dwell[i] <= 3600:
                raise PathFileError(f"waypoints[{i}].dwell must be seconds in [0, 3600], got {show(w['dwell'])}",
                                    field=f"waypoints[{i}].dwell")
        for key, into in (("via", via), ("center", center)):
            if key in w:
                if i == 0:
                    raise PathFileError(f"waypoints[0].{key}: the first waypoint has no segment into it", field=f"waypoints[0].{key}")
                into[i] = vector(w[key], 3, f"waypoints[{i}].{key}")
    kw = {}
    if np.any(dwell > 0):
        kw["dwell"] = dwell
    if "spline" in options:
        if not isinstance(options["spline"], bool):
            raise PathFileError(f"options.spline must be true or false, got {show(options['spline'])}", field="options.spline")
        kw["spline"] = options["spline"]
    if center:
        kw["center"] = center
    if np.any(radius != 0):
        kw["blend_radius"] = radius
    if np.any(stop):
        kw["stop"] = stop.tolist()
    if via:
        kw["via"] = via
    return kw


def check_arcs(kw: dict, W: np.ndarray) -> None:
    """Check each arc of ``kw`` (``via``, ``center``) against the waypoints W (M, 4, 4), so
    that its error names the file's field."""
    for key in ("via", "center"):
        for k, point in kw.get(key, {}).items():
            try:
                arcs_of(**{"via": None, "center": None, key: {k: point}}, points=W[:, :3, 3], max_coordinate=MAX_LENGTH)
            except PathError as exc:
                raise PathFileError(f"waypoints[{k}].{key}: {exc}", field=f"waypoints[{k}].{key}") from exc
