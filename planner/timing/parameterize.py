"""Jerk-limited timing of a joint path, staying exactly on the Cartesian path.

Method (one time law s(t) of the path parameter; the joints follow from IK):

1. **Exact path.** Between samples the joints are ``q(s) = IK(pose(s), psi(s))`` on the path's
   branch, the arm angle a cubic spline of the planned chi over s
   (:meth:`planner.follow.JointPath.configuration_at`). Every 1 ms sample is computed this way, so the TCP is
   on the commanded Cartesian path at the sample's own path parameter (to rounding).
2. **Rest at every stop.** Unblended segments meet at corners; a TCP that kept moving there
   would leave the path. The motion rests at the path's stops (its ends, every waypoint
   without a blend, every ``stop``) and each *stretch* between two stops is timed from rest
   to rest, independently, as one segment of the time law (s from w to w + 1). Through a
   blended waypoint the path is C2 (:mod:`planner.path.curve`) and the time law passes it at
   speed.
3. **Grid** (:class:`planner.timing.grid.PathGrid`): the path samples (subdivided, at least
   ``TimingConfig.min_grid_intervals`` intervals per segment); on each interval q(s) is the cubic through
   IK at four points, which gives q1 = dq/ds, q2 = d2q/ds2, q3 = d3q/ds3 anywhere (per
   interval, so the jumps of the spline's third derivative at its knots are kept).
4. **Speed profile** (:mod:`planner.timing.speed_profile`): the time-optimal profile of s_dot under
   the joint velocity (``velocity_share``) and acceleration (``acceleration_share``) limits
   (vectorised forward-backward pass in the phase plane), below caps for the Cartesian speed
   and for the ``q3 s_dot^3`` share of the jerk (``jerk_cap_share``), and with
   ``3 |q2| s_dot |s_ddot| <= JERK_Q2_SHARE jmax`` as one more bound on the path acceleration
   (its tangent at a coarse profile without it: a line in the phase plane, below the bound).
5. **Plateaus.** At a peak of the profile the path acceleration swings from accelerating to
   braking; a joint's acceleration can swing from +amax to -amax there, which a filter can
   only smooth over 2 amax / jmax. Where a segment needs a filter longer than the shortest
   (``amax / jmax``), its peaks are cut flat (a cruise of about two shortest filter lengths;
   ``plateau_rounds`` rounds to lengthen those too short). The time-optimal jerk-limited
   rest-to-rest motion of one joint has that shape: a plateau in its bang-bang speed.
6. **Jerk limit by a filter** (:mod:`planner.timing.jerk_filter`): the profile's time law s0(t) is
   sampled every dt and smoothed by centred moving averages, one width per piece between two
   cruises (each width the shortest that keeps the change of every joint's acceleration over
   it within ``jerk_filter_share`` of the jerk limit), joined inside the cruises where s0 is
   linear. A segment lasts its profile's time plus half the widths of its first and last
   piece. Both rest samples are kept at a waypoint (one sample of dwell).
6b. **The jerk-limited profile** (:mod:`planner.timing.jerk_profile`). On a path of at most
   ``jerk_profile_points`` grid points and without a ``cartesian_speed``, each segment is
   also timed by the profile that bounds the jerk itself (sequential linear programming in
   (s_dot^2, s_ddot), s(t) by quintics between the points), which keeps no margin for a
   filter; it replaces the filtered law of the segment where it is shorter (on short lines
   about 10% shorter in the median) and then takes the filter's place in steps 7-8 (its
   programme is solved again under the repaired caps).
7. **Check and repair.** The joint velocity, acceleration and jerk of the filtered time law
   are predicted from the grid (chain rule) at every sample; where one exceeds
   ``target_ratio`` of its limit the speed cap (and for acceleration and jerk the usable
   acceleration) is lowered locally by a raised-cosine dip, and steps 4-6 repeat for the
   segments whose caps changed.
8. **Verification on the real samples.** Joints by IK at every sample (step 1); velocity,
   acceleration and jerk by finite differences of the samples, each must be within its limit,
   and every joint within its position limits. A violation is repaired as in step 7 (the
   joints of unchanged segments are kept).
9. **Fallback: Ruckig.** A segment that still fails (or whose TCP still runs above
   ``cartesian_speed`` by more than ``TCP_SPEED_TOLERANCE``) is timed rest-to-rest with Ruckig (1 DOF
   on s; offline ``calculate``, never ``intermediate_positions``) under constant path limits
   that hold over the whole segment (the lowest speed cap, the acceleration and jerk that
   every grid point allows at that speed), lowered until its samples verify.
10. **Refusal.** A path that slowing down cannot bring within the limits (a singular start, a
   kink in q(s)) raises :class:`TimingError` naming the joint, the rate, s and the segment:
   when the uniform slowdown the worst ratio asks for exceeds ``max_slowdown``, when a
   segment would take longer than ``max_segment_duration``, or when the fallback stops
   improving.
11. **A start motion.** From a start singular at the shoulder and the wrist, a JointPath can
   begin with the turn of one coupled pair, the TCP held (``JointPath.start_motion``): it is
   timed from rest to rest on its straight joint line (:mod:`planner.timing.start_motion`) and
   put before the path's first sample.

Steps 4-7 live in :class:`planner.timing.law.TimeLaw`, the rates in :mod:`planner.timing.rates`,
step 9 in :mod:`planner.timing.fallback`; the shares and bounds named here are fields of
:class:`planner.timing.TimingConfig`.

Units: seconds, radians; s is dimensionless (stretch index + fraction), so s_dot is 1/s.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from kinematics import SRSArm, short_branch_names
from kinematics.arm import as_arm
from kinematics.errors import ArmangleError, InvalidArgumentError
from kinematics.validation import as_float_array, is_integer, is_real_number

from ..argument_ranges import DT_RANGE, MAX_CARTESIAN_SPEED
from ..errors import TimingError
from ..follow import JointPath
from .config import RateLimits, TimingConfig
from .fallback import ruckig_segment
from .grid import PathGrid
from .law import TimeLaw, base_caps
from .rates import join, predicted_ratios, rate_error, sample_ratios, segments_over, slowdown_needed
from .start_motion import start_motion_samples
from .trajectory import Trajectory

__all__ = ["time_parameterize", "dwell_seconds", "DT_RANGE", "MAX_TRAJECTORY_SAMPLES"]

#: The TCP may exceed ``cartesian_speed`` by this factor on a sample before a repair slows it.
TCP_SPEED_TOLERANCE = 1.005
#: The largest accepted ``subdivisions`` and ``max_repairs`` (``DT_RANGE`` and
#: ``MAX_CARTESIAN_SPEED``: :mod:`planner.argument_ranges`).
MAX_SUBDIVISIONS = 1000
MAX_REPAIRS = 1000
#: The most samples a trajectory may have (a bound on the memory and time asked for).
MAX_TRAJECTORY_SAMPLES = 20_000_000


class _SampleJoints:
    """IK joints of the per-segment samples of a time law, reusing the joints of every segment
    whose samples did not change since the last call (repairs are local)."""

    def __init__(self, arm, joint_path):
        """A cache for ``joint_path.configuration_at(arm, ...)``."""
        self.arm, self.joint_path, self.cache = arm, joint_path, {}

    def __call__(self, pieces):
        """(T, 7) joints of the joined samples (:func:`planner.timing.rates.join` order)."""
        changed = [w for w, p in enumerate(pieces) if w not in self.cache or not np.array_equal(self.cache[w][0], p)]
        if changed:
            q = self.joint_path.configuration_at(self.arm, np.concatenate([pieces[w] for w in changed]))
            for w, part in zip(changed, np.split(q, np.cumsum([len(pieces[w]) for w in changed])[:-1])):
                self.cache[w] = (pieces[w].copy(), part)
        return np.concatenate([self.cache[w][1] for w in range(len(pieces))])


def _first_round(law: TimeLaw) -> None:
    """The first profile and filtered law of every segment, with plateaus cut where wanted."""
    todo = np.arange(len(law.grid.count))
    law.profile(law.rows(todo))
    wanted = law.filter_segments(todo, want_plateaus=True)
    for _ in range(law.cfg.plateau_rounds):
        if not wanted:
            break
        touched = law.add_plateaus(wanted)
        if not len(touched):
            break
        rows = law.rows(touched)
        law.profile(rows)
        law.floor[rows] = 0
        wanted = law.filter_segments(touched, want_plateaus=True)


def _speed_ratios(cart, speed, dt):
    """A function of the joined samples s (T,) giving, per interval (T-1,), the TCP speed over
    ``TCP_SPEED_TOLERANCE`` times ``speed`` (m/s), for the repairs; None without a Cartesian speed."""
    if speed is None:
        return None

    def ratios(s):
        v = cart.tcp_rate(0.5 * (s[1:] + s[:-1])) * np.abs(np.diff(s)) / dt
        return v / (speed * TCP_SPEED_TOLERANCE)

    return ratios


def _filtered_time_law(joints, law: TimeLaw, max_repairs: int, speed_ratios=None):
    """Steps 4-8 of the module doc: profile, filter, predicted check and local repairs until
    the samples verify (or ``max_repairs`` rounds, or a slowdown beyond ``max_slowdown``).
    A round redoes only the segments whose caps it changed. Returns the joints of the last
    round (or None if the last round was not computed in joints), whether those joints
    verified, and the samples per segment of the first round; the samples are ``law.pieces``."""
    cfg, dt, lim = law.cfg, law.dt, law.lim
    _first_round(law)
    if speed_ratios is None:  # time-optimal: the jerk-limited profile where it is faster
        law.choose_jerk_profiles()
    first_duration, first_lengths = law.duration(), [len(p) for p in law.pieces]
    if sum(first_lengths) > MAX_TRAJECTORY_SAMPLES:
        raise TimingError(
            f"the trajectory would have {sum(first_lengths):,} samples (more than {MAX_TRAJECTORY_SAMPLES:,}): "
            f"{first_duration:.3g} s at dt = {dt:g} s", kind="duration",
        )
    todo = np.arange(len(law.grid.count))
    q = None
    for rnd in range(max_repairs + 1):
        if rnd:
            q = None
            law.profile(law.rows(todo))
            law.filter_segments(todo)
            if law.duration() > cfg.max_slowdown * first_duration:
                break
        s, seg = join([law.pieces[w] for w in todo], todo)
        todo = law.repair(s, seg, predicted_ratios(law.grid, s, seg, dt, lim), cfg.target_ratio)
        if len(todo):
            continue
        s, seg = join(law.pieces)
        q = joints(law.pieces)
        worst = [r.max(axis=1) for r in sample_ratios(q, dt, lim)]
        if slowdown_needed(worst) > cfg.max_slowdown:
            raise rate_error(s, seg, q, dt, lim, cfg.max_slowdown, law.grid.first_waypoint)
        if speed_ratios is not None:  # the Cartesian speed, checked on the samples like the rates
            worst[0] = np.maximum(worst[0], speed_ratios(s))
        todo = law.repair(s, seg, worst, 1.0)
        if not len(todo):
            return q, True, first_lengths
    return q, False, first_lengths


def _check_arguments(dt, speed_scale, cartesian_speed, subdivisions, max_repairs, config):
    """Typed errors for bad arguments of :func:`time_parameterize`; returns the config."""
    if not (is_real_number(speed_scale) and 0 < speed_scale <= 1):
        raise InvalidArgumentError(f"speed_scale must be a number in (0, 1], got {speed_scale!r:.60}", argument="speed_scale")
    if not (is_real_number(dt) and DT_RANGE[0] <= dt <= DT_RANGE[1]):
        raise InvalidArgumentError(
            f"dt must be a number of seconds in [{DT_RANGE[0]:g}, {DT_RANGE[1]:g}], got {dt!r:.60}", argument="dt"
        )
    for name, v, least, most in (("subdivisions", subdivisions, 1, MAX_SUBDIVISIONS), ("max_repairs", max_repairs, 0, MAX_REPAIRS)):
        if not is_integer(v) or not least <= v <= most:
            raise InvalidArgumentError(f"{name} must be an integer in [{least}, {most}], got {v!r:.60}", argument=name)
    if cartesian_speed is not None and not (is_real_number(cartesian_speed) and 0 < cartesian_speed <= MAX_CARTESIAN_SPEED):
        raise InvalidArgumentError(f"cartesian_speed must be a number of m/s in (0, {MAX_CARTESIAN_SPEED:g}] or None, "
                                   f"got {cartesian_speed!r:.60}", argument="cartesian_speed")
    if config is None:
        return TimingConfig()
    if not isinstance(config, TimingConfig):
        raise InvalidArgumentError(f"config must be a TimingConfig, got {config!r}", argument="config")
    return config


def time_parameterize(
    arm: SRSArm,
    joint_path: JointPath,
    dt: float = 0.001,
    speed_scale: float = 1.0,
    cartesian_speed: float | None = None,
    subdivisions: int = 1,
    max_repairs: int = 12,
    config: TimingConfig | None = None,
    dwell: ArrayLike | None = None,
) -> Trajectory:
    """Time ``joint_path`` under the arm's velocity, acceleration and jerk limits (see module doc).

    Parameters
    ----------
    dt : float
        Sample period, seconds (1 kHz by default).
    speed_scale : float in (0, 1]
        Fraction of the velocity, acceleration and jerk limits used.
    cartesian_speed : float or None
        Largest TCP translation speed, m/s.
    subdivisions : int >= 1
        Grid intervals per interval between path samples (each with its own cubic of q(s);
        at least ``config.min_grid_intervals`` per segment). A finer grid lets the speed
        profile follow its bounds more closely: 2 gives the demo loop a 2% shorter motion for
        about 20% more computing time.
    max_repairs : int >= 0
        Rounds of local slow-down allowed (predicted and verified together).
    config : TimingConfig or None
        The shares and bounds of the method (defaults if None).
    dwell : (M,) or None
        Seconds the arm stays at rest at each waypoint (a tool change, a weld's crater fill);
        non-zero only at stops of the path (its ends, unblended and ``stop`` waypoints).

    Returns a :class:`Trajectory` sampled every ``dt``, at rest at both ends and at every
    stop of the path. Raises :class:`TimingError` if the limits cannot be met (naming the path
    parameter, the joint and the limit) and :class:`InvalidArgumentError` for a bad argument.
    """
    as_arm(arm)
    if not isinstance(joint_path, JointPath):
        raise InvalidArgumentError(f"joint_path must be a JointPath (from follow_path), got {type(joint_path).__name__}",
                                   argument="joint_path")
    cfg = _check_arguments(dt, speed_scale, cartesian_speed, subdivisions, max_repairs, config)
    rests = _dwell_samples(dwell, joint_path.cartesian, dt)
    lim = RateLimits.of(arm, speed_scale)
    n_filter = max(1, math.ceil(float(np.max(lim.a / lim.j)) / (dt * cfg.target_ratio * 0.99)))
    grid = PathGrid(arm, joint_path, subdivisions, cfg.min_grid_intervals)
    tcp_rate = joint_path.cartesian.tcp_rate(grid.s) if cartesian_speed else None
    base_cap = base_caps(grid, lim, cfg, cartesian_speed, tcp_rate, reach=0.55 * n_filter * dt)
    plain_cap = base_caps(grid, lim, cfg, cartesian_speed, tcp_rate, jerk=False)
    law = TimeLaw(grid, base_cap, plain_cap, lim, dt, n_filter, cfg)
    joints = _SampleJoints(arm, joint_path)
    speed_ratios = _speed_ratios(joint_path.cartesian, cartesian_speed, dt)
    q, verified, first_lengths = _filtered_time_law(joints, law, max_repairs, speed_ratios)
    pieces = list(law.pieces)
    s, seg = join(pieces)
    if q is None:
        q = joints(pieces)
    bad = [] if verified else segments_over(q, seg, dt, lim)
    if speed_ratios is not None and not verified:  # the TCP above its speed where the repairs ran out
        bad = sorted(set(bad) | set(np.unique(seg[1:][speed_ratios(s) > 1.0]).tolist()))
    done = set()
    while bad:  # the fallback for the segments the filtered time law could not bring within the limits
        if done.issuperset(bad):
            raise rate_error(s, seg, q, dt, lim, cfg.max_slowdown, law.grid.first_waypoint)
        for w in sorted(set(bad) - done):
            pieces[w] = ruckig_segment(arm, joint_path, grid, base_cap, lim, dt, w, first_lengths[w], cfg)
            done.add(w)
        s, seg = join(pieces)
        q = joints(pieces)
        bad = segments_over(q, seg, dt, lim)
    if rests is not None:  # each stop's rest sample repeated for its dwell
        at = np.searchsorted(s, np.arange(len(rests), dtype=float))  # the first sample at each stop
        repeat = np.ones(len(s), dtype=np.int64)
        repeat[at] += rests
        s, q = np.repeat(s, repeat), np.repeat(q, repeat, axis=0)
    if joint_path.start_motion is not None:  # a coupled pair's turn before the path, the TCP held
        pre = start_motion_samples(joint_path.start_motion, lim, dt, cfg.target_ratio)
        s, q = np.concatenate([np.full(len(pre), s[0]), s]), np.vstack([pre, q])
    return _trajectory(arm, joint_path, s, q, dt)


def dwell_seconds(dwell, M: int) -> np.ndarray:
    """``dwell`` as (M,) seconds in [0, 3600], one per waypoint, or an
    :class:`InvalidArgumentError` naming it."""
    try:
        d = as_float_array(dwell, "dwell")
    except ArmangleError:
        d = np.array(np.nan)
    if d.shape != (M,) or not np.all(np.isfinite(d) & (d >= 0) & (d <= 3600)):
        raise InvalidArgumentError(f"dwell must be one number of seconds in [0, 3600] per waypoint ({M}), got {dwell!r}"[:200],
                                   argument="dwell")
    return d


def _dwell_samples(dwell, cart, dt) -> np.ndarray | None:
    """Extra rest samples (K+1,) at each stop for ``dwell`` (M,) seconds per waypoint, or None."""
    if dwell is None:
        return None
    d = dwell_seconds(dwell, len(cart.waypoints))
    moving = np.flatnonzero((d > 0) & ~cart.stops)
    if len(moving):
        raise InvalidArgumentError(f"dwell at waypoint {int(moving[0])}: the motion passes it on a blend; give it "
                                   "stop = true (or no blend) to rest there", argument="dwell")
    return np.round(d[cart.stops] / dt).astype(np.int64)


def _trajectory(arm, joint_path, s, q, dt) -> Trajectory:
    """The :class:`Trajectory` of samples s (T,) and joints q (T, 7), checked against the
    position limits; rates by central differences; psi and its reference as planned at s, the
    branch of each q."""
    t = np.arange(len(s)) * dt
    inside = arm.within_limits(q)
    if not np.all(inside):
        k = int(np.flatnonzero(~inside)[0])
        j = int(np.flatnonzero((q[k] < arm.lower) | (q[k] > arm.upper))[0])
        raise TimingError(f"the timed motion leaves the limits of joint {arm.joint_label(j)} at t = {t[k]:.3f} s (s = {s[k]:.4f})",
                          joint=j + 1, kind="position", s=float(s[k]))
    qd, qdd, jerk = np.zeros_like(q), np.zeros_like(q), np.zeros_like(q)
    qd[1:-1] = (q[2:] - q[:-2]) / (2 * dt)
    qdd[1:-1] = (q[2:] - 2 * q[1:-1] + q[:-2]) / dt**2
    jerk[1:-2] = (q[3:] - 3 * q[2:-1] + 3 * q[1:-2] - q[:-3]) / dt**3
    psi, reference = joint_path.arm_angle_at(s, arm)
    branch = short_branch_names(arm.branch(q))
    return Trajectory(t=t, q=q, qd=qd, qdd=qdd, jerk=jerk, s=s, psi=psi, reference=reference, branch=branch, arm=arm)
