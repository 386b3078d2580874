"""KUKA LBR iiwa redundancy information of joint configurations: E1, status and turn.

KUKA's Sunrise controller describes a Cartesian frame of the LBR iiwa together with the
values that pick one of its joint solutions: the redundancy angle E1, the status and the
turn. The definitions used here are those of the ``iiwa_msgs/RedundancyInformation``
message of the iiwa_stack ROS driver (IFL-CAMP, github.com/IFL-CAMP/iiwa_stack), which
states them from KUKA's Sunrise handbook:

* **E1**, the redundancy angle: the angle of the elbow joint, that is axis A3 (the joint
  that turns the upper arm about itself; the LBR's redundant axis), radians.
* **status**, three bits: bit 0 is 1 where the robot works above its head, 0 in the ground
  area; bit 1 is 1 where A4 < 0; bit 2 is 1 where A6 <= 0. The message does not say how
  "above its head" is measured; here it follows KUKA's rule for its other arms: the wrist
  root point (W, where the axes of A5, A6 and A7 meet) has a negative x in the frame of
  A1 (the base frame turned by A1 about its z axis). A point within
  :data:`ON_AXIS` of A1's axis counts as the ground area (rounding must not flip it).
* **turn**, seven bits: bit k - 1 is 1 where Ak < 0 (KUKA's rule for its other arms); the
  message notes that Sunrise does not use the turn for the iiwa.

The joint values must be the robot's own A1..A7 (as the iiwa presets and an iiwa URDF
give them). None of this has been checked on a controller: compare with a taught frame
before relying on it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from .arm import as_arm
from .validation import as_joints

__all__ = ["KukaRedundancy", "kuka_redundancy", "is_lbr_iiwa", "ON_AXIS"]

#: A wrist root point this close (metres) to A1's axis is in the ground area (status bit 0 = 0).
ON_AXIS = 1e-9


class KukaRedundancy(NamedTuple):
    """E1 (...) radians, status (...) and turn (...) integers of joint configurations."""

    e1: np.ndarray
    status: np.ndarray
    turn: np.ndarray


def is_lbr_iiwa(arm) -> bool:
    """True if ``arm`` is a KUKA LBR iiwa by name (the presets ``iiwa7`` and ``iiwa14``, or a
    URDF whose robot name contains "iiwa"): the arms whose trajectory files carry E1, status
    and turn."""
    return "iiwa" in str(getattr(arm, "name", "")).lower()


def kuka_redundancy(arm, q: ArrayLike) -> KukaRedundancy:
    """E1, status and turn (see the module docstring) of joint values ``q`` (..., 7), radians.

    Raises the library's errors (:class:`~kinematics.errors.ArmangleError`) for an ``arm`` that
    is not an :class:`~kinematics.SRSArm` and joint values of the wrong shape or not finite.
    """
    as_arm(arm)
    q = as_joints(q, "q")
    w = arm.sew(q)[..., 2, :]  # world frame
    if arm.base is not None:
        w = (w - arm.base[:3, 3]) @ arm.base[:3, :3]  # the robot's base frame: R^T (w - p)
    x_a1 = np.cos(q[..., 0]) * w[..., 0] + np.sin(q[..., 0]) * w[..., 1]
    status = (x_a1 < -ON_AXIS).astype(np.int64) | (q[..., 3] < 0).astype(np.int64) << 1 | (q[..., 5] <= 0).astype(np.int64) << 2
    turn = np.sum((q < 0).astype(np.int64) << np.arange(7), axis=-1)
    return KukaRedundancy(np.array(q[..., 2]), np.asarray(status), np.asarray(turn))
