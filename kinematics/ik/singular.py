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

__all__ = ["SINGULAR_JOINT", "SINGULAR_SINE", "split_coupled", "continue_through_singular"]

#: IK treats a shoulder (wrist) as singular where |sin theta2| (|sin theta6|) is below this.
SINGULAR_JOINT = 1e-12
#: Along a path, a sample counts as singular where |sin theta2| (|sin theta6|) is below this.
SINGULAR_SINE = 1e-9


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
    sign = arm.joint_sign
    for col, (a, b, mid) in enumerate(((0, 2, 1), (4, 6, 5))):
        sing = np.abs(np.sin(theta[:, mid])) < SINGULAR_SINE
        if force is not None:
            sing |= np.asarray(force, dtype=bool)[:, col]
        if not sing.any():
            continue
        # kappa: theta_a + kappa theta_b is fixed (shoulder: -cos theta2; wrist: +cos theta6)
        kappa = np.sign(np.cos(theta[:, mid])) * (-1.0 if mid == 1 else 1.0)
        for k in np.flatnonzero(sing):
            ref = q[k - 1] if k > 0 else q[k + 1]
            ra, rb = wrap_angle(ref[a] - q[k, a]), wrap_angle(ref[b] - q[k, b])
            # d q_a = s_a t, d q_b = -kappa s_b t  (d theta_a = t, d theta_b = -kappa t)
            t = 0.5 * (sign[a] * ra - kappa[k] * sign[b] * rb)
            q[k, a] = q[k, a] + sign[a] * t
            q[k, b] = q[k, b] - kappa[k] * sign[b] * t
            q[k, [a, b]] = wrap_angle(q[k, [a, b]])
    return q
