"""The joint windows a path from a start configuration q0 is planned in
(:mod:`kinematics.joint_windows`): a joint range wider than a turn is planned within half a
turn either way of q0 (its window centred at q0); where such a joint then blocks the path
(the corridor stops at its window's edge), the path is planned once more with that window a
quarter turn further along each way, q0 still inside it (so a last joint of +-2 pi turns a
tool by up to three quarters of a turn one way)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from kinematics import SRSArm

from ..errors import InfeasiblePathError

__all__ = ["in_windows_about"]

#: How far the windows of a blocking wide joint are moved on the second and third tries, radians.
WINDOW_SHIFT = 0.5 * math.pi


def in_windows_about(arm: SRSArm, q0: np.ndarray, follow: Callable):
    """``follow(planning_arm)`` with ``arm``'s windows centred at q0, and, if that is refused
    with a joint of a range wider than a turn among the blocking ones, with the windows of
    those joints centred at q0 +- ``WINDOW_SHIFT`` (``SRSArm.centred_at``: where they stay
    inside the limits); returns
    (the result, the arm it was planned with). Raises the first refusal if none plans."""
    planning = arm.centred_at(q0)
    try:
        return follow(planning), planning
    except InfeasiblePathError as exc:
        first = exc
    wide = np.flatnonzero(arm.upper - arm.lower > 2.0 * math.pi)
    blocking = {j - 1 for joints in first.blocking.values() for j in joints}
    moved = [j for j in wide if j in blocking]
    if first.reason != "joint limits" or not moved:
        raise first
    for sign in (1.0, -1.0):
        q = np.array(q0, dtype=float)
        q[moved] += sign * WINDOW_SHIFT  # (the windows about it hold q0, a quarter turn from their middle)
        shifted = arm.centred_at(q)
        if np.array_equal(shifted.joint_window, planning.joint_window):
            continue  # (at the end of the range: no room to move)
        try:
            return follow(shifted), shifted
        except InfeasiblePathError:
            continue
    raise first

