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
from kinematics.joint_windows import default_centers

from ..errors import InfeasiblePathError

__all__ = ["in_windows_about"]

#: How far the windows of a blocking wide joint are moved on the second and third tries, radians.
WINDOW_SHIFT = 0.5 * math.pi


def in_windows_about(arm: SRSArm, q0: np.ndarray, follow: Callable):
    """``follow(planning_arm)`` with ``arm``'s windows centred at q0, and, if that is refused
    with a joint of a range wider than a turn among the blocking ones, with the windows of
    those joints moved by +-``WINDOW_SHIFT`` (where they stay inside the limits); returns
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
        center = _centers(planning)
        center[moved] = np.clip(center[moved] + sign * WINDOW_SHIFT, arm.lower[moved] + math.pi, arm.upper[moved] - math.pi)
        if np.array_equal(center, _centers(planning)):
            continue
        shifted = arm.with_(joint_center=center)
        try:
            return follow(shifted), shifted
        except InfeasiblePathError:
            continue
    raise first


def _centers(arm: SRSArm) -> np.ndarray:
    """The centres (7,) of ``arm``'s windows (a copy)."""
    return default_centers(arm.lower, arm.upper) if arm.joint_center is None else np.array(arm.joint_center, dtype=float)
