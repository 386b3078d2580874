"""Singular shoulders and wrists: how the coupled joint pair is split.

At theta2 = 0 or pi (theta6 = 0 or pi) the axes of joints 1 and 3 (5 and 7) line up and only
``theta1 + kappa theta3`` (``theta5 + kappa theta7``) is fixed by the pose, kappa = +-1.
IK splits the coupled angle evenly *in the robot's joint values* (``|q1| = |q3|``, the
minimum-norm pair); along a path, :func:`continue_through_singular` moves the pair along its
null direction instead, to the values nearest the neighbouring sample. Radians.
"""

from __future__ import annotations

import numpy as np

from ..angles import wrap_angle

__all__ = ["SINGULAR_JOINT", "SINGULAR_SINE", "PAIRS", "pair_sines", "split_coupled", "pair_turn", "turn_pair", "continue_through_singular"]

#: IK treats a shoulder (wrist) as singular where |sin theta2| (|sin theta6|) is below this.
SINGULAR_JOINT = 1e-12
#: Along a path, a sample counts as singular where |sin theta2| (|sin theta6|) is below this.
SINGULAR_SINE = 1e-9


def pair_sines(arm, q) -> np.ndarray:
    """|sin theta2| and |sin theta6| (..., 2) of robot joint values q (..., 7): how near the
    shoulder and the wrist are to their singularities (0 there)."""
    return np.abs(np.sin(arm.to_chain(np.asarray(q, dtype=float))[..., [1, 5]]))


def split_coupled(first, second, kappa, singular, o_first, o_second) -> tuple:
    """Split a coupled pair evenly in the robot's joint values, where ``singular``.

    On entry ``first = 0`` and ``second`` is the angle that reproduces the rotation; only
    ``theta_first + kappa * theta_second`` matters (kappa = +-1). With robot values
    ``q = sign * (theta - offset)`` the minimum-norm pair has ``|q_first| = |q_second|``:
    ``theta_first = g / 2 + o_first``, ``theta_second = kappa g / 2 + o_second`` with
    ``g = wrap(kappa * second - o_first - kappa * o_second)``. Returns the two chain angles.
    """
    g = wrap_angle(kappa * second - o_first - kappa * o_second)
    return (
        np.where(singular, wrap_angle(0.5 * g + o_first), first),
        np.where(singular, wrap_angle(kappa * 0.5 * g + o_second), second),
    )


#: The coupled pairs: (first joint, second joint, the singular joint between them), indices.
PAIRS = {"shoulder": (0, 2, 1), "wrist": (4, 6, 5)}


def _kappa(arm, q, mid) -> np.ndarray:
    """kappa (...) of the pair around joint ``mid``: theta_a + kappa theta_b is what the pose fixes
    (shoulder: -cos theta2; wrist: +cos theta6, as signs)."""
    return np.sign(np.cos(arm.to_chain(q)[..., mid])) * (-1.0 if mid == 1 else 1.0)


def pair_turn(arm, q, towards, pair: str):
    """The turn t (radians of the chain's theta_a) along the null direction of ``pair``
    ("shoulder" or "wrist") of a singular q (..., 7) that brings its split nearest that of
    ``towards`` (..., 7, broadcast) (see :func:`turn_pair`): a float for one q and one
    ``towards``, else an array (...)."""
    a, b, mid = PAIRS[pair]
    sign = arm.joint_sign
    q, towards = np.asarray(q, dtype=float), np.asarray(towards, dtype=float)
    ra, rb = wrap_angle(towards[..., a] - q[..., a]), wrap_angle(towards[..., b] - q[..., b])
    t = 0.5 * (sign[a] * ra - _kappa(arm, q, mid) * sign[b] * rb)
    return float(t) if np.ndim(t) == 0 else t


def turn_pair(arm, q, pair: str, t) -> np.ndarray:
    """q (..., 7) with ``pair`` turned by t (a number or (...)) along its null direction
    (``d theta_a = t``, ``d theta_b = -kappa t``; no wrapping): at a singular shoulder (wrist)
    the pose does not change, and the joints between q and the result, on the straight line,
    keep it too."""
    a, b, mid = PAIRS[pair]
    sign = arm.joint_sign
    out = np.array(q, dtype=float, copy=True)
    out[..., a] = out[..., a] + sign[a] * t
    out[..., b] = out[..., b] - _kappa(arm, q, mid) * sign[b] * t
    return out


def continue_through_singular(arm, q, force=None) -> np.ndarray:
    """Make a joint sequence (N, 7) continuous through exactly singular samples.

    At a singular sample IK returns the even split, which need not join the neighbouring
    samples; here the pair is moved along its null direction to the values nearest the
    previous sample (the next one for the first sample). FK is unchanged. ``force`` (N, 2)
    bool treats the shoulder (column 0) or wrist (column 1) of those samples as singular too
    (a path's pass through a singular point: located to rounding, its |sin| is below the
    threshold already, and this makes the continuity certain). Returns a copy.
    """
    q = np.array(q, dtype=float, copy=True)
    if len(q) < 2:
        return q
    theta = arm.to_chain(q)
    for col, pair in enumerate(PAIRS):
        a, b, mid = PAIRS[pair]
        sing = np.abs(np.sin(theta[:, mid])) < SINGULAR_SINE
        if force is not None:
            sing |= np.asarray(force, dtype=bool)[:, col]
        for k in np.flatnonzero(sing):
            ref = q[k - 1] if k > 0 else q[k + 1]
            q[k] = turn_pair(arm, q[k], pair, pair_turn(arm, q[k], ref, pair))
            q[k, [a, b]] = arm.wrap_joints(q[k])[[a, b]]
    return q
