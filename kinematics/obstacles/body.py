"""The arm's body as the keep-out checks see it, and how it moves with the arm angle.

The body is a chain of capsules (segments with a radius, metres) through the arm's points:
the shoulder S, the elbow E (the origin of chain frame 3), the offset elbow E' (frame 4, ``E +
d4 a3``; the same point as E on an arm without an elbow offset) and the wrist centre W. The
capsules are the upper arm S-E, the elbow offset E-E' (only where ``d4 != 0``, with the
upper arm's radius) and the forearm E'-W. ``ArmBody(elbow_only=True)`` is the elbow point
alone (a ball of the upper arm's radius about E').

For a pose, S and W are fixed and the self-motion turns E and E' about the line SW: every body
point moves on a circle ``P(psi) = C + U cos psi + V sin psi`` (U and V perpendicular to SW,
of equal length, perpendicular to each other), in the reference of the pose's geometry.
:func:`body_circles` gives C, U, V of S, E, E', W for both elbow solutions; :func:`body_points`
the points of joint values (for verifying a trajectory).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..chain import chain_frames
from ..errors import InvalidArgumentError
from ..validation import as_joints, length

__all__ = ["ArmBody", "DEFAULT_LINK_RADIUS", "FALLBACK_LINK_RADIUS", "arm_body", "body_circles", "body_points"]

#: Capsule radii (upper arm, forearm) in metres of the built-in arms: the housings' half
#: widths, rounded up (iiwa: about 0.13-0.14 m wide links; the paper's arm is abstract).
DEFAULT_LINK_RADIUS = {"iiwa14": (0.075, 0.07), "iiwa7": (0.07, 0.065), "paper-arm": (0.06, 0.06), "lwr4": (0.065, 0.06)}
#: The radius of an arm that has none in the table (a URDF arm, a custom one).
FALLBACK_LINK_RADIUS = 0.05


@dataclass(frozen=True)
class ArmBody:
    """Capsule radii (metres) of the upper arm and the forearm; ``elbow_only`` checks only a
    ball of radius ``upper`` about the elbow point."""

    upper: float
    fore: float
    elbow_only: bool = False

    def __post_init__(self):
        object.__setattr__(self, "upper", length("link_radius", self.upper, allow_zero=True))
        object.__setattr__(self, "fore", length("link_radius", self.fore, allow_zero=True))
        if not isinstance(self.elbow_only, bool):
            raise InvalidArgumentError("elbow_only must be True or False", argument="elbow_only")

    def capsules(self, offset: bool) -> tuple:
        """(start point, end point, radius) per capsule; points index S=0, E=1, E'=2, W=3."""
        if self.elbow_only:
            return ((2, 2, self.upper),)
        return ((0, 1, self.upper),) + (((1, 2, self.upper),) if offset else ()) + ((2, 3, self.fore),)


def arm_body(arm, link_radius=None) -> ArmBody:
    """The body of ``arm``: ``link_radius`` None (the arm's default, :data:`DEFAULT_LINK_RADIUS`),
    a number (both capsules), a pair (upper arm, forearm) or an :class:`ArmBody`."""
    if isinstance(link_radius, ArmBody):
        return link_radius
    if link_radius is None:
        r = DEFAULT_LINK_RADIUS.get(arm.name, (FALLBACK_LINK_RADIUS,) * 2)
        return ArmBody(*r)
    if isinstance(link_radius, (tuple, list)) and len(link_radius) == 2:
        return ArmBody(*link_radius)
    if isinstance(link_radius, (tuple, list)):
        raise InvalidArgumentError(f"link_radius must be a number or a pair (upper arm, forearm), got {len(link_radius)} values",
                                   argument="link_radius")
    return ArmBody(link_radius, link_radius)


def body_circles(arm, geo) -> tuple:
    """(C, U, V), each (..., 2, 4, 3) in the world frame: points S, E, E', W (third axis) of
    both elbow solutions (second axis) as ``C + U cos psi + V sin psi`` for the poses of the
    self-motion geometry ``geo`` (:func:`kinematics.geometry.self_motion_geometry`)."""
    w_hat, n_hat, b_hat = geo.F[..., :, 0], geo.F[..., :, 1], geo.F[..., :, 2]
    ca, sa = geo.cos_alpha[..., None, None], geo.sin_alpha[..., None, None]  # (..., 1, 1)
    cg, sg = geo.cos_gamma[..., None], geo.sin_gamma[..., None]  # (..., 2, 1)
    w, n, b = w_hat[..., None, :], n_hat[..., None, :], b_hat[..., None, :]
    S = np.broadcast_to(np.array([0.0, 0.0, arm.d1]), cg.shape[:-1] + (3,))
    zero = np.zeros_like(S)
    C_E, U_E, V_E = S + arm.d3 * ca * w, arm.d3 * sa * n + zero, arm.d3 * sa * b + zero
    # a3 = sg sa w + cos psi (-sg ca n - cg b) + sin psi (cg n - sg ca b)   (geometry's n3/a3 form)
    C_4 = C_E + arm.d4 * sg * sa * w
    U_4 = U_E + arm.d4 * (-sg * ca * n - cg * b)
    V_4 = V_E + arm.d4 * (cg * n - sg * ca * b)
    W = S + geo.w[..., None, :]
    C = np.stack([S, C_E, C_4, W + zero], axis=-2)
    U = np.stack([zero, U_E, U_4, zero], axis=-2)
    V = np.stack([zero, V_E, V_4, zero], axis=-2)
    if arm.base is not None:
        R, p = arm.base[:3, :3], arm.base[:3, 3]
        C, U, V = C @ R.T + p, U @ R.T, V @ R.T
    return C, U, V


def body_points(arm, q) -> np.ndarray:
    """Points S, E, E', W (..., 4, 3) in the world frame (metres) of joint values q (..., 7)."""
    q = as_joints(q, "q")
    F = chain_frames(arm, arm.to_chain(q))
    pts = np.stack([F[..., 0, :3, 3], F[..., 2, :3, 3], F[..., 3, :3, 3], F[..., 4, :3, 3]], axis=-2)
    if arm.base is not None:
        pts = pts @ arm.base[:3, :3].T + arm.base[:3, 3]
    return pts
