"""How well a timed trajectory holds a process speed: the share of the path at the speed, and
where and why it is slower.

Owns :class:`SpeedReport` and :class:`Slowdown` and :func:`speed_report`. The TCP speed of a
sample is the path's ``|dp/ds|`` at its s times its path speed (the TCP is on the path at every
sample). Each stretch of the path (rest to rest) ramps up from its first stop and down into
the next: those ramps are not slowdowns. Between them, every run of samples slower than
``(1 - tolerance)`` times the speed is a :class:`Slowdown`, named by what binds there: the
joint and the rate (velocity, acceleration, jerk) closest to its limit, or the path's curve when no rate
is near its limit (the timing's smoothing where the TCP's speed per unit of s changes, as on
a blend; see :mod:`planner.timing.law`).

Units: metres, seconds, m/s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinematics.arm import as_arm
from kinematics.errors import InvalidArgumentError, ShapeError
from kinematics.validation import as_finite_array, positive_number

from ..path import CartesianPath
from .trajectory import Trajectory

__all__ = ["Slowdown", "SpeedReport", "speed_report", "tcp_speed", "SPEED_TOLERANCE"]

#: A sample within this fraction below the process speed counts as at the speed.
SPEED_TOLERANCE = 0.01
#: A slowdown where no rate reaches this share of its limit is put down to the path's curve.
BINDING_SHARE = 0.8


@dataclass(frozen=True)
class Slowdown:
    """A stretch of the path slower than the process speed.

    ``s``, ``t``: (start, end) path parameter and seconds; ``waypoint``: the waypoint nearest
    (in s) to its slowest sample; ``speed``: the slowest TCP speed there, m/s; ``joint``:
    1-based joint and ``limit`` ("velocity", "acceleration", "jerk") nearest its limit
    there, with ``ratio`` (rate / limit); ``joint`` is None and ``limit`` "curve" when none
    comes within ``BINDING_SHARE`` of its limit, "ramp" for a stretch too short to reach the speed."""

    s: tuple[float, float]
    t: tuple[float, float]
    waypoint: int
    speed: float
    joint: int | None
    limit: str
    ratio: float

    def describe(self, arm=None) -> str:
        """One line: where, how slow, why."""
        why = {"curve": "the path's curve, no joint near its limit", "ramp": "too short to reach the speed"}.get(
            self.limit, self.limit) if self.joint is None else (
            f"joint {arm.joint_label(self.joint - 1) if arm is not None else f'q{self.joint}'} {self.limit} "
            f"at {self.ratio:.2f} of its limit")
        return (f"s {self.s[0]:.3f}-{self.s[1]:.3f} (t {self.t[0]:.2f}-{self.t[1]:.2f} s, near waypoint {self.waypoint}): "
                f"{self.speed:.3g} m/s, {why}")


@dataclass(frozen=True)
class SpeedReport:
    """``speed``: the process speed asked for, m/s; ``share``: the share of the path's length
    travelled within ``SPEED_TOLERANCE`` of it (ramps included in the length); ``ramp_share``:
    the share taken by the ramps at the stops; ``slowdowns``: the :class:`Slowdown` runs;
    ``tcp_speed`` (T,): the TCP speed of every sample, m/s."""

    speed: float
    share: float
    ramp_share: float
    slowdowns: tuple
    tcp_speed: np.ndarray

    def summary(self, arm=None, most: int = 3) -> str:
        """One line for a user: the share at speed and the first ``most`` slowdowns."""
        text = (f"TCP at {self.speed:g} m/s over {100 * self.share:.1f}% of the path "
                f"(ramps at the stops {100 * self.ramp_share:.1f}%)")
        if self.slowdowns:
            shown = "; ".join(d.describe(arm) for d in self.slowdowns[:most])
            more = f"; and {len(self.slowdowns) - most} more" if len(self.slowdowns) > most else ""
            text += f"; slower at {shown}{more}"
        return text


def _runs(mask: np.ndarray) -> list:
    """(start, end) index pairs (inclusive) of the runs of True in mask."""
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return list(zip(np.flatnonzero(d == 1).tolist(), (np.flatnonzero(d == -1) - 1).tolist()))


def _binding(traj, arm, k0: int, k1: int) -> tuple:
    """(joint, limit, ratio) nearest its limit over samples k0..k1."""
    best = (None, "curve", 0.0)
    for name, rate, lim in (("velocity", traj.qd, arm.max_velocity), ("acceleration", traj.qdd, arm.max_acceleration),
                            ("jerk", traj.jerk, arm.max_jerk)):
        r = np.abs(rate[k0 : k1 + 1]) / lim
        k, j = np.unravel_index(int(np.argmax(r)), r.shape)
        if r[k, j] > best[2]:
            best = (int(j) + 1, name, float(r[k, j]))
    return best if best[2] >= BINDING_SHARE else (None, "curve", best[2])


def tcp_speed(cartesian, s: np.ndarray, dt: float) -> np.ndarray:
    """The TCP speed (T,), m/s, of samples s (T,) taken every ``dt`` seconds along the
    :class:`~planner.CartesianPath` ``cartesian``: its |dp/ds| times the path speed."""
    if not isinstance(cartesian, CartesianPath):
        raise InvalidArgumentError(f"cartesian must be a CartesianPath, got {type(cartesian).__name__}", argument="cartesian")
    s = as_finite_array(s, "s")
    dt = positive_number("dt", dt)
    if s.ndim != 1:
        raise ShapeError(f"s must have shape (T,), got {s.shape}")
    if len(s) < 2:
        return np.zeros(len(s))
    return cartesian.tcp_rate(s) * np.abs(np.gradient(s, dt))


def speed_report(traj, cartesian, speed: float, arm=None) -> SpeedReport:
    """The :class:`SpeedReport` of trajectory ``traj`` (samples t, s, qd, qdd, jerk) along
    the :class:`~planner.CartesianPath` ``cartesian`` for the process speed ``speed`` (m/s);
    ``arm`` (default ``traj.arm``) gives the limits."""
    if not isinstance(traj, Trajectory):
        raise InvalidArgumentError(f"traj must be a Trajectory, got {type(traj).__name__}", argument="traj")
    speed = positive_number("speed", speed)
    arm = as_arm(traj.arm if arm is None else arm, "arm (this trajectory records none)" if traj.arm is None and arm is None else "arm")
    dt = float(traj.t[1] - traj.t[0]) if len(traj.t) > 1 else 1.0
    v = tcp_speed(cartesian, traj.s, dt)
    fast = v >= (1.0 - SPEED_TOLERANCE) * speed
    step = 0.5 * (v[1:] + v[:-1]) * dt  # metres travelled per interval
    total = float(step.sum()) or 1.0
    ramp = np.zeros(len(v), dtype=bool)
    slowdowns = []
    stretch = np.minimum(np.floor(traj.s).astype(np.int64), max(cartesian.n_stretches - 1, 0))
    for k in range(cartesian.n_stretches):
        idx = np.flatnonzero(stretch == k)
        if not len(idx):
            continue
        at = idx[fast[idx]]
        if not len(at):  # never reaches the speed: a ramp up and down, or held back by a limit
            joint, limit, ratio = _binding(traj, arm, int(idx[0]), int(idx[-1]))
            ramp[idx] = True
            slowdowns.append(_slowdown(traj, cartesian, v, int(idx[0]), int(idx[-1]), joint,
                                       "ramp" if joint is None else limit, ratio))
            continue
        ramp[idx[0] : at[0]] = True
        ramp[at[-1] + 1 : idx[-1] + 1] = True
        for a, b in _runs(~fast[at[0] : at[-1] + 1]):
            k0, k1 = int(at[0]) + a, int(at[0]) + b
            slowdowns.append(_slowdown(traj, cartesian, v, k0, k1, *_binding(traj, arm, k0, k1)))
    share = float(step[fast[1:] & fast[:-1]].sum()) / total
    ramp_share = float(step[ramp[1:] | ramp[:-1]].sum()) / total
    return SpeedReport(float(speed), share, ramp_share, tuple(slowdowns), v)


def _slowdown(traj, cartesian, v, k0, k1, joint, limit, ratio) -> Slowdown:
    """The :class:`Slowdown` of samples k0..k1."""
    k = k0 + int(np.argmin(v[k0 : k1 + 1]))
    return Slowdown(s=(float(traj.s[k0]), float(traj.s[k1])), t=(float(traj.t[k0]), float(traj.t[k1])),
                    waypoint=int(np.argmin(np.abs(cartesian.waypoint_s - traj.s[k]))), speed=float(v[k]), joint=joint, limit=limit,
                    ratio=ratio)
