"""What every feasibility method shares: the tolerances, and each joint's allowed arc.

A joint's range ``[lower + margin, upper - margin]`` (robot values, radians), within its
window (its planning range, :mod:`kinematics.joint_windows`), is, in the chain's angle
``theta = sign q + offset``, an arc of the circle starting at ``start`` with ``length``; its
ends are where a limit crossing happens. :func:`joint_arcs` returns the
table of the 7 joints for an arm and a margin (cached: the fast single-pose path calls it
once per pose).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from ..angles import TWO_PI, wrap_float

__all__ = [
    "DEDUP", "SINGULAR_ANGLE_TOLERANCE", "DEGENERATE_TOLERANCE", "DOUBLE_ROOT", "FLAT_SINUSOID",
    "JointArc", "joint_arcs",
]

#: Two critical arm angles closer than this (radians) are one.
DEDUP = 1e-12
#: An isolated psi is a singular arm angle where ``1 - |cos theta2|`` (or theta6) reaches
#: below this (the shoulder or wrist passes within ~1.4e-5 rad of its singularity).
SINGULAR_ANGLE_TOLERANCE = 1e-10
#: A shoulder (wrist) is singular for every psi (coupled joints) where the sinusoid of
#: cos(theta2) (cos(theta6)) has amplitude below this and |offset| within it of 1.
DEGENERATE_TOLERANCE = 1e-12
#: ``|c / R|`` above ``1 - DOUBLE_ROOT``: a limit touched tangentially (a double root).
DOUBLE_ROOT = 1e-9
#: A sinusoid ``a sin + b cos + c`` with ``hypot(a, b)`` below this is constant.
FLAT_SINUSOID = 1e-12
#: An arc this short of a turn (radians) is the full circle: a range wider than a turn with
#: no margin is its window, (c - pi) to (c + pi), whose length rounds to either side of 2 pi;
#: just below, its two ends fell on one arm angle and the single-pose method found no arm
#: angle feasible where the batch methods found every one (the deep profile, seed 20261300).
FULL_SLACK = 1e-9


@dataclass(frozen=True)
class JointArc:
    """One joint's allowed range: robot limits ``lo``, ``hi`` (margin applied, inside the
    window about ``center``), the map ``theta = sign q + offset``, and in chain angles the arc's ``start`` and ``length``, its
    two ``ends`` as (b, cos b, sin b, is_start) with b wrapped to (-pi, pi], whether the arc
    is the ``full`` circle or ``empty``."""

    lo: float
    hi: float
    sign: float
    offset: float
    start: float
    length: float
    ends: tuple
    full: bool
    empty: bool
    center: float = 0.0


@lru_cache(maxsize=64)
def _table(sign, offset, lower, upper, margin, center):
    out = []
    for j in range(7):
        c = center[j]  # the window's edges c -+ pi are limits too (its planning range)
        lo = min(max(lower[j], c - math.pi) + margin[j], c + math.pi)  # (in the window for any margin:
        hi = max(min(upper[j], c + math.pi) - margin[j], c - math.pi)  # a margin over half the range empties it)
        length = hi - lo
        start = (lo if sign[j] > 0 else -hi) + offset[j]
        ends = tuple((b, math.cos(b), math.sin(b), is_start)
                     for b, is_start in ((wrap_float(start), True), (wrap_float(start + length), False)))
        out.append(JointArc(lo, hi, sign[j], offset[j], start, length, ends, length >= TWO_PI - FULL_SLACK, length < 0, c))
    return tuple(out)


def joint_arcs(arm, margin) -> tuple:
    """The 7 :class:`JointArc` of ``arm`` with the limits shrunk by ``margin`` (7 floats, radians)."""
    sign, off, lower, upper, _, center = arm._scalar_maps
    return _table(tuple(sign), tuple(off), tuple(lower), tuple(upper), tuple(float(m) for m in margin), tuple(center))
