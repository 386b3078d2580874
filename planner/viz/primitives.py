"""Unit primitives of meshcat placed by affine transforms: a cylinder onto a segment, a
triangle onto three points (meshcat animates transforms only, so moving parts are unit
primitives mapped per frame)."""

from __future__ import annotations

import numpy as np

__all__ = ["segment_transform", "triangle_transform"]


def segment_transform(a, b, radius):
    """Affine map of meshcat's unit cylinder (height 1 along y, centred) onto segment a -> b."""
    d = b - a
    length = np.linalg.norm(d)
    T = np.eye(4)
    if length < 1e-12:
        T[:3, :3] *= 1e-6
        T[:3, 3] = a
        return T
    y = d / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(y[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, y)
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    T[:3, 0], T[:3, 1], T[:3, 2] = x * radius, y * length, z * radius
    T[:3, 3] = 0.5 * (a + b)
    return T


def triangle_transform(p0, p1, p2):
    """Affine map of the unit triangle (0,0,0), (1,0,0), (0,1,0) onto p0, p1, p2."""
    T = np.eye(4)
    e1, e2 = p1 - p0, p2 - p0
    n = np.cross(e1, e2)
    nn = np.linalg.norm(n)
    T[:3, 0], T[:3, 1] = e1, e2
    T[:3, 2] = n / nn * 1e-3 if nn > 1e-12 else np.array([0, 0, 1e-3])
    T[:3, 3] = p0
    return T
