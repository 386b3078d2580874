"""Which turn a joint's value is reported in: each joint's *window* ``(center - pi, center + pi]``.

IK, and every map from the chain's angles to the robot's joint values, knows a joint's value
only up to whole turns. The arm reports each joint in one turn, its window, centred at
``center``: 0 for a joint whose limits lie within [-pi, pi] (its values are wrapped to
(-pi, pi], as they always were), else the middle of its limits, so that a range within one
turn but beyond +-pi (such as [0.5, 3.5] rad) has each of its values reported as itself.

A range wider than a turn (such as [-3.5, 3.5] rad, or +-2 pi for a last joint) holds some
values twice, and no one window holds it. The arm is then planned within one window, which
:func:`planner.follow_path` centres at the start configuration q0 (as near the middle of the
range as keeps q0 inside: :func:`centred_at`), and the feasible sets treat the window's
edges as limits too: its *planning range* (:func:`planning_range`), the part of the limits
inside the window. A continuous motion then never crosses an edge, where its reported value
would jump by 2 pi. ``SRSArm.joint_center`` sets the centres; ``SRSArm.joint_window`` gives
the planning ranges.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ArmangleError, InvalidModelError
from .validation import per_joint

__all__ = ["JOINT_VALUE_BOUND", "default_centers", "planning_range", "centred_at", "window_fits", "windows"]

#: Joint limits and window centres lie within this of 0 (radians: two turns either way, beyond
#: any revolute joint's range; far-off values lose the digits of the wrapping).
JOINT_VALUE_BOUND = 4.0 * math.pi
#: Limits beyond ``JOINT_VALUE_BOUND`` by at most this share of it are its rounding (a URDF or a
#: data sheet writes 4 pi as 12.5664, and a sum of limits can land an ulp beyond it), not
#: another unit: they are taken as given.
BOUND_ROUNDING = 1e-5
#: How far inside its window's open lower end :func:`centred_at` keeps a value, radians.
_EDGE = 1e-9


def default_centers(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The window centres (7,) of limits ``lower``, ``upper`` (7,) radians: 0 where the
    limits lie within [-pi, pi], else their middle."""
    inside = (lower >= -math.pi) & (upper <= math.pi)
    return np.where(inside, 0.0, 0.5 * (lower + upper))


def window_fits(lower: np.ndarray, upper: np.ndarray, center: np.ndarray) -> np.ndarray:
    """(7,) bool: each window about ``center`` holds the joint's limits, or lies inside them
    (a range wider than a turn), to ``_EDGE``: a window that covered only part of a range
    would report the rest a turn away, outside the limits."""
    holds = (center - math.pi <= lower + _EDGE) & (upper <= center + math.pi + _EDGE)
    inside = (lower <= center - math.pi + _EDGE) & (center + math.pi <= upper + _EDGE)
    return holds | inside


def planning_range(lower: np.ndarray, upper: np.ndarray, center: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) (7,) each: the limits inside each joint's window, radians (empty where lo >= hi)."""
    return np.maximum(lower, center - math.pi), np.minimum(upper, center + math.pi)


def centred_at(lower: np.ndarray, upper: np.ndarray, center: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The centres (7,) that keep ``center`` where the limits fit one window, and elsewhere (a
    range wider than a turn) move it as little from the middle of the limits as puts joint
    values ``q`` (7,) inside the window: ``clip(q, lower + pi, upper - pi)`` (less 1e-9 rad
    where q is at the lower limit, which the half-open window would leave out)."""
    wide = upper - lower > 2.0 * math.pi
    c = np.minimum(np.clip(q, lower + math.pi, upper - math.pi), q + math.pi - _EDGE)
    return np.where(wide, c, center)


def windows(lower: np.ndarray, upper: np.ndarray, joint_center) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(center, lo, hi) (7,) each of an arm's limits and ``joint_center`` (None: the defaults):
    the centres and the planning ranges. Raises :class:`InvalidModelError` naming ``lower``
    for limits beyond ``JOINT_VALUE_BOUND`` (more than its rounding, ``BOUND_ROUNDING``),
    ``joint_center`` for a centre that is not 7
    finite numbers within it or whose window neither holds the limits nor lies inside them."""
    far = np.maximum(np.abs(lower), np.abs(upper)) > JOINT_VALUE_BOUND * (1.0 + BOUND_ROUNDING)
    if np.any(far):
        j = int(np.argmax(far))
        raise InvalidModelError(f"joint {j + 1}: limits [{lower[j]:.6g}, {upper[j]:.6g}] rad must lie within "
                                f"+-{JOINT_VALUE_BOUND:.6g} rad (two turns; degrees given?)", field="lower")
    if joint_center is None:
        center = default_centers(lower, upper)
    else:
        try:
            center = per_joint(joint_center, "joint_center")
        except ArmangleError as exc:
            raise InvalidModelError(str(exc), field="joint_center") from exc
    bad = (np.abs(center) > JOINT_VALUE_BOUND) | ~window_fits(lower, upper, center)
    if np.any(bad):
        j = int(np.argmax(bad))
        raise InvalidModelError(f"joint_center of joint {j + 1} must put its window ({center[j]:.6g} +- pi rad) over its "
                                f"limits [{lower[j]:.6g}, {upper[j]:.6g}] rad (or inside them, where they span more than a "
                                f"turn) and lie within +-{JOINT_VALUE_BOUND:.6g} rad", field="joint_center")
    lo, hi = planning_range(lower, upper, center)
    return center, lo, hi
