"""The tuning of the jerk-limited timing, validated once: :class:`TimingConfig`; and the
joint rate limits it works against: :class:`RateLimits`."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from kinematics.arm import RATE_RANGES
from kinematics.errors import InvalidArgumentError
from kinematics.validation import is_integer, is_real_number

__all__ = ["TimingConfig", "RateLimits"]


@dataclass(frozen=True)
class RateLimits:
    """Joint velocity ``v``, acceleration ``a`` and jerk ``j`` limits (7,) each, rad/s^k."""

    v: np.ndarray
    a: np.ndarray
    j: np.ndarray

    @classmethod
    def of(cls, arm, speed_scale: float = 1.0) -> RateLimits:
        """The arm's limits times ``speed_scale`` (each still within its
        :data:`kinematics.arm.RATE_RANGES`, else an :class:`InvalidArgumentError` naming
        ``speed_scale``), each acceleration limit lowered to the most
        that the joint's velocity and jerk limits let it reach, ``sqrt(2 v j)``.

        That bound removes no motion: at a peak a_p of |q_ddot| the jerk bound keeps
        |q_ddot| >= a_p - j |t - t_p| for a_p / j either side (inside the motion, which
        starts and ends at rest with q_ddot = 0), so the velocity changes by at least
        a_p^2 / j there, and by at most 2 v. Without it an acceleration limit far above the
        others (1e8 rad/s^2 beside a jerk of 60 rad/s^3) let the speed profile ask the jerk
        filter for widths of weeks (a MemoryError); for the presets it changes nothing.
        """
        scaled = [np.asarray(x, float) * speed_scale for x in (arm.max_velocity, arm.max_acceleration, arm.max_jerk)]
        for (key, (lo, _hi, unit)), x in zip(RATE_RANGES.items(), scaled):
            if np.any(x < lo):  # (the arm's own limits are within the ranges: only a small speed_scale gets here)
                k = int(np.argmax(x < lo))
                raise InvalidArgumentError(
                    f"speed_scale {speed_scale:.3g} scales joint {k + 1}'s {key} to {x[k]:.3g} {unit}, below the {lo:g} "
                    "that the timing accepts", argument="speed_scale")
        v, a, j = scaled
        return cls(v, np.minimum(a, np.sqrt(2.0 * v * j)), j)


@dataclass(frozen=True)
class TimingConfig:
    """Shares, bounds and rounds of :func:`planner.timing.time_parameterize` (see its module
    docstring for the steps they belong to). The defaults are what the benchmarks measure;
    shares are fractions of a limit, in (0, 1] unless said otherwise.

    Attributes
    ----------
    target_ratio : the repairs aim every predicted rate / limit at or below this.
    repair_overshoot : a repair lowers a little more than the ratio asks (fewer rounds).
    jerk_repair_overshoot : the same for the jerk, whose repairs act less directly.
    velocity_share : share of the velocity limit the speed profile may reach.
    jerk_cap_share : share of the jerk limit left for the ``q3 s_dot^3`` term by the speed cap.
    acceleration_share : share of the acceleration limit the speed profile may use.
    jerk_q2_share : share of the jerk left for ``3 q2 s_dot s_ddot`` by the usable acceleration.
    acceleration_cap_share : share of the acceleration cap (no s_ddot left) the profile may reach.
    jerk_filter_share : share of the jerk limit the filter gives to the ramps of the acceleration.
    max_segment_duration : seconds; a segment whose time law would take longer is refused.
    min_grid_intervals : fewest grid intervals per segment (>= 4).
    plateau_rounds : rounds of plateaus cut into the first profile (>= 0).
    plateau_lowest : a plateau is cut no lower than this share of the speed squared at its peak.
    max_slowdown : a motion that would have to be slowed down more than this is refused (> 1).
    fallback_rounds : rounds of the Ruckig fallback of a segment (>= 1).
    jerk_profile_share : share of the acceleration and jerk limits the jerk-limited profile
        (:mod:`planner.timing.jerk_profile`) may use.
    jerk_profile_points : a path of at most this many grid points in all is also timed by the
        jerk-limited profile, segment by segment, which is kept where it is faster than the
        filter (>= 0; 0: never). Its cost grows faster than the grid's size. Not used with
        a ``cartesian_speed``: the filtered law holds a process speed to 1% where the
        profile's bound of the jerk at each grid point runs a dense path about 2% below it.
    """

    target_ratio: float = 0.99
    repair_overshoot: float = 0.985
    jerk_repair_overshoot: float = 0.97
    velocity_share: float = 0.985
    jerk_cap_share: float = 0.6
    acceleration_share: float = 0.985
    jerk_q2_share: float = 0.5
    acceleration_cap_share: float = 0.95
    jerk_filter_share: float = 1.0
    max_segment_duration: float = 600.0
    min_grid_intervals: int = 64
    plateau_rounds: int = 3
    plateau_lowest: float = 0.5
    max_slowdown: float = 20.0
    fallback_rounds: int = 12
    jerk_profile_share: float = 0.985
    jerk_profile_points: int = 600

    def __post_init__(self):
        """Validate every field (raises :class:`InvalidArgumentError` naming it)."""
        counts = {"min_grid_intervals": 4, "plateau_rounds": 0, "fallback_rounds": 1, "jerk_profile_points": 0}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in counts:
                if not is_integer(v) or v < counts[f.name]:
                    raise InvalidArgumentError(f"{f.name} must be an integer >= {counts[f.name]}, got {v!r}", argument=f.name)
                continue
            ok = is_real_number(v)
            if f.name == "max_segment_duration":
                ok = ok and v > 0
            elif f.name == "max_slowdown":
                ok = ok and v > 1
            else:
                ok = ok and 0 < v <= 1
            if not ok:
                raise InvalidArgumentError(f"TimingConfig.{f.name} is out of range: {v!r}", argument=f.name)
