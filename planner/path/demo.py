"""Built-in demo and test paths on the iiwa14 (world = robot base frame), metres and radians."""

from __future__ import annotations

import numpy as np

from kinematics.errors import InvalidArgumentError
from kinematics.rotations import rotation_about
from kinematics.validation import bounded_number, is_integer

#: The largest radius, height and half length (metres) of the built-in paths' arguments.
MAX_EXTENT = 10.0

__all__ = ["arc_around_base", "line_over_base", "demo_waypoints"]


def arc_around_base(span_deg: float = 161.0, n_waypoints: int = 41, radius: float = 0.55, height: float = 0.45) -> np.ndarray:
    """Waypoints (n, 4, 4) on a horizontal circle around the base, azimuth -span..+span degrees,
    the tool pointing down with its x axis radial. For spans near 160 degrees joint 1 reaches
    its limit, so only some branches can follow it."""
    span_deg = bounded_number("span_deg", span_deg, 0.0, 180.0, low_open=True)
    if not is_integer(n_waypoints) or not 2 <= n_waypoints <= 10_000:
        raise InvalidArgumentError(f"n_waypoints must be an integer in [2, 10000], got {n_waypoints!r}", argument="n_waypoints")
    radius = bounded_number("radius", radius, 0.0, MAX_EXTENT, low_open=True)
    height = bounded_number("height", height, -MAX_EXTENT, MAX_EXTENT)
    W = []
    for a in np.deg2rad(np.linspace(-span_deg, span_deg, n_waypoints)):
        T = np.eye(4)
        T[:3, 3] = [radius * np.cos(a), radius * np.sin(a), height]
        x = np.array([np.cos(a), np.sin(a), 0.0])
        z = np.array([0.0, 0.0, -1.0])
        T[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
        W.append(T)
    return np.stack(W)


def line_over_base(height: float = 0.9, half_length: float = 0.3) -> np.ndarray:
    """Two waypoints of a straight line whose wrist centre passes over the base (through the
    z0 axis): the tool points along +x, the line runs along x at ``height``."""
    height = bounded_number("height", height, -MAX_EXTENT, MAX_EXTENT)
    half_length = bounded_number("half_length", half_length, 0.0, MAX_EXTENT, low_open=True)
    R = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    T0 = np.eye(4)
    T0[:3, :3] = R
    T0[:3, 3] = np.array([-half_length, 0.0, height]) + 0.126 * R[:, 2]
    T1 = T0.copy()
    T1[:3, 3] += [2 * half_length, 0.0, 0.0]
    return np.stack([T0, T1])


def demo_waypoints() -> np.ndarray:
    """The demo path of ``armangle demo``: a closed pick-and-place-like loop around the iiwa14,
    the tool pointing down and turning about its axis (six waypoints)."""
    R_down = np.diag([1.0, -1.0, -1.0])
    pts = [
        (0.55, -0.30, 0.35, 0.0),
        (0.55, 0.25, 0.35, 0.6),
        (0.35, 0.45, 0.55, 1.2),
        (-0.05, 0.50, 0.60, 1.6),
        (0.30, -0.05, 0.75, 0.4),
        (0.55, -0.30, 0.35, 0.0),
    ]
    W = []
    for x, y, z, yaw in pts:
        T = np.eye(4)
        T[:3, :3] = rotation_about(np.array([0.0, 0.0, 1.0]), yaw) @ R_down
        T[:3, 3] = [x, y, z]
        W.append(T)
    return np.stack(W)
