"""Elbow preferences in words: ``elbow="up"``, ``"down"``, ``"left"``, ``"right"`` (world +z,
-z, +y, -y) or a target point, turned into a preferred arm angle per sample.

The elbow point moves on a circle ``E(psi) = C + U cos psi + V sin psi`` about the line SW
(:func:`kinematics.obstacles.body.body_circles`); the arm angle that puts it furthest along a
direction d (or closest to a point p, with ``d = p - C``) is ``atan2(V . d, U . d)``, in
closed form, the same for every branch.
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import ArmangleError, InvalidArgumentError
from kinematics.geometry import self_motion_geometry
from kinematics.obstacles.body import body_circles
from kinematics.validation import as_float_array, require_finite

__all__ = ["ELBOW_DIRECTIONS", "parse_elbow", "elbow_chi"]

#: The words of ``elbow=`` and their world directions.
ELBOW_DIRECTIONS = {"up": (0.0, 0.0, 1.0), "down": (0.0, 0.0, -1.0), "left": (0.0, 1.0, 0.0), "right": (0.0, -1.0, 0.0)}


def parse_elbow(value):
    """``value`` as a word of :data:`ELBOW_DIRECTIONS` or a (3,) target point (metres), or a typed error."""
    if value is None or (isinstance(value, str) and value in ELBOW_DIRECTIONS):
        return value
    if isinstance(value, str):
        raise InvalidArgumentError(f"elbow must be one of {', '.join(ELBOW_DIRECTIONS)} or a point [x, y, z]; "
                                   f"got {value!r}", argument="elbow")
    try:
        p = as_float_array(value, "elbow")
        require_finite(p, "elbow")
    except ArmangleError as exc:
        raise InvalidArgumentError(str(exc), argument="elbow") from exc
    if p.shape != (3,):
        raise InvalidArgumentError(f"elbow as a point must be 3 numbers (metres), got shape {p.shape}", argument="elbow")
    return p


def elbow_chi(arm, poses, use_x, c, elbow) -> np.ndarray:
    """The preferred continuous arm angle chi (N,) of samples ``poses`` (N, 4, 4) with their
    references ``use_x`` (N,) and chi offsets ``c`` (N,) for the preference ``elbow``."""
    psi = np.empty(len(poses))
    flange = arm.flange_pose(poses)
    for flag in (False, True):
        idx = np.flatnonzero(use_x == flag)
        if not len(idx):
            continue
        C, U, V = (x[:, 0, 1] for x in body_circles(arm, self_motion_geometry(arm, flange[idx], "x" if flag else "z")))
        d = np.asarray(ELBOW_DIRECTIONS[elbow]) if isinstance(elbow, str) else elbow - C
        psi[idx] = np.arctan2(np.sum(V * d, axis=-1), np.sum(U * d, axis=-1))
    return np.unwrap(psi + c)
