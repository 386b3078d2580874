"""The arm angles away from the shoulder and wrist singularities: where ``|sin theta2|`` and
``|sin theta6|`` (chain angles) are at least ``min_sine``, per pose and elbow solution, and
their intersection with the feasible arm angles.

Why: the tangent-type joints of a pivot are ``theta1 = atan2(n, d)`` with ``n^2 + d^2 =
sin^2 theta2`` (the entries of a unit column of 0R3), and the derivative of that column with
the arm angle is a rotation about the shoulder-wrist axis, of length at most 1; so
``|d theta1 / d psi| <= 1 / |sin theta2|``, and likewise theta3 (shoulder) and theta5,
theta7 with ``sin theta6`` (wrist). Outside these neighbourhoods a step of the arm angle of
``dpsi`` moves no joint by more than ``dpsi / min_sine`` through the self-motion; inside them
a shoulder or wrist pair can turn fast, and at a singular arm angle (``sin = 0``) it turns by
up to pi at once.

The set is exact: ``cos theta2 = a sin psi + b cos psi + c`` (Eq. 14's r21, a sinusoid per
elbow solution, the same for both shoulder signs), so its boundaries are the roots of
``cos theta2 = +-sqrt(1 - min_sine^2)`` (at most four), and likewise ``cos theta6`` (m22 of
Eq. 24); every arc between the breakpoints is decided at its middle. A pose singular at the
shoulder or wrist for every arm angle has no arm angle outside the neighbourhoods.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .branches import BRANCHES
from .feasibility.result import FeasibleArmAngles
from .feasibility.sinusoids import joint_sinusoids, sinusoid, sinusoid_roots
from .geometry import self_motion_geometry
from .obstacles.arcs import ArcSet, from_breakpoints
from .obstacles.clear_sets import restricted_to
from .validation import as_pose, sine_bound

__all__ = ["singular_free_arcs", "away_from_singular"]

#: The first branch row of each elbow solution (theta4 < 0, theta4 > 0): the cosine-type
#: joints of a pose do not depend on the shoulder or wrist sign.
_ELBOW_ROWS = (int(np.flatnonzero(BRANCHES[:, 1] < 0)[0]), int(np.flatnonzero(BRANCHES[:, 1] > 0)[0]))


def singular_free_arcs(arm, geo, min_sine: float) -> ArcSet | None:
    """The arm angles (about ``geo``'s reference) with ``|sin theta2|`` and ``|sin theta6|``
    both at least ``min_sine``, for the poses of ``geo`` (flattened to P), as an
    :class:`~kinematics.obstacles.arcs.ArcSet` of rows ``2 p + e`` (pose p, elbow solution e);
    None where no pose comes that near a singularity at any arm angle (no arc to cut)."""
    kappa = math.sqrt(1.0 - min_sine * min_sine)
    cos_arg = joint_sinusoids(geo, arm.joint_offset).cos_arg  # (..., 8, 2, 3): cos theta2, cos theta6
    f = cos_arg[..., list(_ELBOW_ROWS), :, :].reshape(-1, 2, 3)  # (2P, 2, 3), row 2 p + e
    reach = np.hypot(f[..., 0], f[..., 1]) + np.abs(f[..., 2])  # max |cos| over psi
    if min_sine == 0.0 or not np.any(reach > kappa):
        return None
    shifted = np.stack([f - [0.0, 0.0, kappa], f + [0.0, 0.0, kappa]], axis=-2)  # (2P, 2, 2, 3)
    roots = sinusoid_roots(shifted).reshape(len(f), -1)  # (2P, 8)

    def clear(psi):
        return np.all(np.abs(sinusoid(f[:, None, :, :], psi[..., None])) <= kappa, axis=-1)

    return from_breakpoints(np.where(np.any(reach > kappa, axis=1)[:, None], roots, np.nan), clear)


def away_from_singular(arm, pose: ArrayLike, fa: FeasibleArmAngles, min_sine: float) -> FeasibleArmAngles:
    """``fa`` (the feasible arm angles of world <- TCP poses ``pose`` (..., 4, 4)) restricted to
    the arm angles with ``|sin theta2|, |sin theta6| >= min_sine`` (chain angles; see the
    module docstring); ``min_sine`` in [0, 1), 0 returns ``fa``. Radians about each pose's
    reference (``fa.reference``)."""
    min_sine = sine_bound("min_sine", min_sine)
    if min_sine == 0.0:
        return fa
    T = as_pose(pose, "pose")
    shape = T.shape[:-2]
    flat = arm.flange_pose(T).reshape(-1, 4, 4)
    if not len(flat):
        return fa
    use_x = np.broadcast_to(np.asarray(fa.reference), shape).reshape(-1) == "x"
    parts = []
    for flag in (False, True):  # each pose in the reference of its arm angles
        idx = np.flatnonzero(use_x == flag)
        arcs = singular_free_arcs(arm, self_motion_geometry(arm, flat[idx], "x" if flag else "z"), min_sine) if len(idx) else None
        if arcs is not None:
            parts.append(((2 * idx[:, None] + np.arange(2)).ravel(), arcs))
    return restricted_to(fa, parts, len(flat), shape) if parts else fa
