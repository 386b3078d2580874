"""Helpers shared by the tests: angle and pose differences."""

import os

import numpy as np

import kinematics
from kinematics.rotations import rotation_angle_between

#: How many times more examples the ``deep`` hypothesis profile runs.
DEEP_FACTOR = 20 if os.environ.get("HYPOTHESIS_PROFILE") == "deep" else 1


def examples(n: int) -> int:
    """``n`` hypothesis examples, times DEEP_FACTOR under the deep profile."""
    return n * DEEP_FACTOR


def angle_diff(a, b):
    """|wrap(a - b)| elementwise, radians."""
    return np.abs(kinematics.wrap_angle(np.asarray(a) - np.asarray(b)))


def pose_error(T1, T2):
    """(translation error metres, rotation error radians), elementwise max over the batch."""
    dp = np.linalg.norm(T1[..., :3, 3] - T2[..., :3, 3], axis=-1)
    dr = rotation_angle_between(T1[..., :3, :3], T2[..., :3, :3])
    return float(np.max(dp)), float(np.max(dr))
