"""Built-in arms: the paper's case-study arm and the KUKA LBR iiwa 7 R800 / 14 R820.

The iiwas are given in the robot's own joint convention (all zeros = arm straight up, joint
directions as in the robot's public URDF / DH model). Their standard DH chain (the common
URDF) is ``alpha = (-90, 90, 90, -90, -90, 90, 0) deg`` with ``d = (d1, 0, d3, 0, 0.400, 0,
0.126) m``; it equals the canonical chain with ``theta = q + (pi, -pi, pi, 0, -pi, 0, 0)``,
because ``Rx(-alpha) = Rz(pi) Rx(alpha) Rz(-pi)`` and Rz(pi) commutes with the joint rotation.
So joint signs are all +1, and the chain's shoulder flag (sign of theta2 = q2 - pi wrapped)
is the *opposite* of the sign of the iiwa's q2; the elbow and wrist flags are the signs of
q4 and q6.

Sources:

* Lengths: KUKA LBR iiwa 7 R800 / 14 R820 specification (link lengths 340/400/400/126 mm
  and 360/420/400/126 mm), as in the public iiwa URDFs (e.g. drake's iiwa_description).
* Position limits: KUKA specification, +-170, +-120, +-170, +-120, +-170, +-120, +-175 deg
  for both robots.
* Maximum joint speeds: KUKA specification; iiwa 14 R820: 85, 85, 100, 75, 130, 135, 135
  deg/s (also drake's iiwa_description README, "Velocity and Effort Limits"); iiwa 7 R800:
  98, 98, 100, 130, 140, 180, 180 deg/s.
* Acceleration and jerk: KUKA publishes none. Chosen defaults: acceleration = 4 x max speed
  per second (full speed in 0.25 s) and jerk = 10 x that acceleration per second. Override
  them with ``arm.with_(max_acceleration=..., max_jerk=...)`` for your controller.
* The paper arm: Eq. (1), d = (0.3, 0, 0.7, -0.3, 0.7, 0, 0.3) m; +-170 deg on every joint
  (the paper states no limits), 1.5 rad/s, 6 rad/s^2, 60 rad/s^3 (chosen).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .arm import SRSArm
from .errors import InvalidArgumentError

__all__ = [
    "paper_arm", "iiwa7", "iiwa14", "PRESETS", "preset", "IIWA_JOINT_OFFSET",
    "ACCELERATION_PER_VELOCITY", "JERK_PER_ACCELERATION",
]

#: Default acceleration limit of the iiwa presets, per unit of the maximum speed (1/s):
#: full speed in 0.25 s.
ACCELERATION_PER_VELOCITY = 4.0
#: Default jerk limit of every preset, per unit of its acceleration limit (1/s).
JERK_PER_ACCELERATION = 10.0

#: theta (canonical chain) = q (iiwa) + IIWA_JOINT_OFFSET
IIWA_JOINT_OFFSET = np.array([np.pi, -np.pi, np.pi, 0.0, -np.pi, 0.0, 0.0])

_IIWA_LIMITS_DEG = np.array([170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0])


def paper_arm(**overrides) -> SRSArm:
    """The offset-elbow arm of the paper's case study (Eq. 1), in chain joint values."""
    fields = dict(
        d1=0.3, d3=0.7, d4=-0.3, d5=0.7, d7=0.3,
        lower=np.full(7, -np.deg2rad(170.0)), upper=np.full(7, np.deg2rad(170.0)),
        max_velocity=np.full(7, 1.5), max_acceleration=np.full(7, 6.0),
        max_jerk=np.full(7, 6.0 * JERK_PER_ACCELERATION), name="paper-arm",
    )
    fields.update(overrides)
    return SRSArm(**fields)


def _iiwa(d1, d3, vmax_deg, name, overrides) -> SRSArm:
    """An iiwa of lengths d1, d3 (m) and speeds vmax_deg (deg/s) with ``overrides`` applied."""
    vmax = np.deg2rad(np.asarray(vmax_deg, dtype=float))
    fields = dict(
        d1=d1, d3=d3, d4=0.0, d5=0.400, d7=0.126,
        lower=-np.deg2rad(_IIWA_LIMITS_DEG), upper=np.deg2rad(_IIWA_LIMITS_DEG),
        max_velocity=vmax, max_acceleration=ACCELERATION_PER_VELOCITY * vmax,
        max_jerk=JERK_PER_ACCELERATION * ACCELERATION_PER_VELOCITY * vmax,
        joint_sign=np.ones(7), joint_offset=IIWA_JOINT_OFFSET, name=name,
    )
    fields.update(overrides)
    return SRSArm(**fields)


def iiwa7(**overrides) -> SRSArm:
    """KUKA LBR iiwa 7 R800 in its own joint convention (see the module docstring)."""
    return _iiwa(0.340, 0.400, [98, 98, 100, 130, 140, 180, 180], "iiwa7", overrides)


def iiwa14(**overrides) -> SRSArm:
    """KUKA LBR iiwa 14 R820 in its own joint convention (see the module docstring)."""
    return _iiwa(0.360, 0.420, [85, 85, 100, 75, 130, 135, 135], "iiwa14", overrides)


#: The built-in arms by name (the CLI's ``--robot`` and the path files' ``preset``).
PRESETS: dict[str, Callable[..., SRSArm]] = {"iiwa14": iiwa14, "iiwa7": iiwa7, "paper": paper_arm}


def preset(name: str, **overrides) -> SRSArm:
    """The built-in arm ``name`` (a key of :data:`PRESETS`) with fields ``overrides`` replaced."""
    if not isinstance(name, str) or name not in PRESETS:
        raise InvalidArgumentError(f"unknown robot preset {name!r} (use {', '.join(PRESETS)})", argument="preset")
    return PRESETS[name](**overrides)
