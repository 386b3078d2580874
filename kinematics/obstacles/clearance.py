"""The clearance of the arm's body from keep-out shapes at given joint values: what verifies
a planned trajectory and names the shape that blocks a path."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .body import arm_body, body_points
from .clear_sets import capsule_clearance
from .shapes import as_keep_out

__all__ = ["body_clearance"]


def body_clearance(arm, q: ArrayLike, keep_out, link_radius=None) -> np.ndarray:
    """The least clearance (m) of the body from each shape, (..., n_shapes), at joint values
    q (..., 7): negative where a capsule overlaps the shape (a lower bound, to 1e-8 m, for
    boxes and cylinders). ``link_radius`` as in :func:`~kinematics.obstacles.arm_body`."""
    shapes = as_keep_out(keep_out)
    body = arm_body(arm, link_radius)
    pts = body_points(arm, q)
    caps = body.capsules(abs(arm.d4) > 0.0)
    out = np.full(pts.shape[:-2] + (len(shapes),), np.inf)
    for k, shape in enumerate(shapes):
        for i, j, r in caps:
            out[..., k] = np.minimum(out[..., k], capsule_clearance(shape, pts[..., i, :], pts[..., j, :], r)[0])
    return out
