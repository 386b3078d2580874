"""Jerk-limited timing of a joint path with Ruckig, staying exactly on the Cartesian path.

Method:

1. The path parameter s (waypoint index + fraction) is the only timed quantity. Between
   waypoints the joints are ``q(s) = IK(pose(s), psi(s))`` on the path's branch, with the arm
   angle a cubic spline of the planned chi over s (:meth:`JointPath.configuration_at`); the
   TCP is therefore *exactly* on the commanded Cartesian path at every instant, and the timing
   only decides how fast s advances.
2. The motion comes to rest at every waypoint: straight segments meet at corners, where a TCP
   that keeps moving would have to leave the path.
3. Per segment, on a grid of ``subdivisions`` points per path sample, finite differences give
   dq/ds, d2q/ds2; they bound the path speed ``s_dot`` (joint velocity; the centripetal part
   ``d2q/ds2 s_dot^2`` of the joint acceleration to 80% of its limit; the Cartesian speed
   limit), and ``A = min_j amax_j / |dq_j/ds|``, ``J = min_j jmax_j / |dq_j/ds|`` bound the path
   acceleration and jerk (the cross terms they neglect are caught by step 6).
4. A forward-backward pass over the path samples (the knots) gives a knot speed profile that a
   jerk-limited motion can follow: between knots, a speed change from v0 to v1 with zero
   acceleration at both knots needs ``d >= (v0 + v1) / 2 * T(|v1 - v0|)`` with
   ``T = 2 sqrt(dv / J)`` (dv <= A^2 / J) or ``dv / A + A / J``.
5. Ruckig (1 DOF, offline ``calculate``; never ``intermediate_positions``) produces the
   time-optimal jerk-limited s(t) between consecutive knots, each knot's acceleration set to
   the one the speed profile implies (``v dv/ds``, at most A/2); where that state cannot be
   reached without moving backwards along the path, the knot acceleration falls back to 0.
6. The result is sampled every dt, joints by IK; joint velocity, acceleration and jerk are
   the finite differences of the samples. They are verified against the limits (and the
   position limits at every sample); where the ratio exceeds 1 the whole time law is
   stretched in time (velocity / alpha, acceleration / alpha^2, jerk / alpha^3) and verified
   again.
"""

from __future__ import annotations

import math

import numpy as np
from ruckig import InputParameter, Result, Ruckig, RuckigError, Trajectory as RuckigTrajectory

from kinematics.errors import ArmangleError

from .joint_path import JointPath
from .trajectory import Trajectory

__all__ = ["time_parameterize", "TimingError"]


class TimingError(ArmangleError):
    """The joint path cannot be timed within the limits (e.g. a joint limit is left between samples)."""


def _ramp_time(dv, A, J):
    dv = abs(dv)
    if dv <= A * A / J:
        return 2.0 * math.sqrt(dv / J)
    return dv / A + A / J


def _max_next_speed(v0, d, vcap, A, J):
    """Largest v1 <= vcap reachable from v0 (zero acceleration at both ends) over distance d."""
    if (v0 + vcap) / 2 * _ramp_time(vcap - v0, A, J) <= d:
        return vcap
    lo, hi = min(v0, vcap), vcap
    if lo >= hi:
        return vcap
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if (v0 + mid) / 2 * _ramp_time(mid - v0, A, J) <= d:
            lo = mid
        else:
            hi = mid
    return lo


def _segment_time_law(s_knots, v_cap, A, J, otg, inp):
    """Ruckig pieces [(t0, duration, trajectory)] through knots with speeds from a forward-backward pass."""
    n = len(s_knots)
    v = np.minimum(v_cap, np.inf).copy()
    v[0] = v[-1] = 0.0
    for k in range(n - 1):  # forward
        d = s_knots[k + 1] - s_knots[k]
        v[k + 1] = min(v[k + 1], _max_next_speed(v[k], d, v[k + 1], A[k], J[k]))
    for k in range(n - 1, 0, -1):  # backward
        d = s_knots[k] - s_knots[k - 1]
        v[k - 1] = min(v[k - 1], _max_next_speed(v[k], d, v[k - 1], A[k - 1], J[k - 1]))
    # knot accelerations implied by the speed profile (dv/dt = v dv/ds), within A
    acc = np.zeros(n)
    for k in range(1, n - 1):
        ds = s_knots[k + 1] - s_knots[k - 1]
        acc[k] = np.clip((v[k + 1] ** 2 - v[k - 1] ** 2) / (2 * ds), -0.5 * A[k], 0.5 * A[k])
    pieces = [None] * (n - 1)
    k = 0
    while k < n - 1:
        vm = 0.5 * (v[k] + v[k + 1])
        natural = float((s_knots[k + 1] - s_knots[k]) / vm) if vm > 1e-12 else None
        tr = None
        # the piece takes the time the speed profile implies (the time-optimal one would speed
        # up and brake again inside every piece); simpler target states as fallbacks
        for a1, min_dur in ((acc[k + 1], natural), (0.0, natural), (0.0, None)):
            inp.current_position = [float(s_knots[k])]
            inp.current_velocity = [float(v[k])]
            inp.current_acceleration = [float(acc[k])]
            inp.target_position = [float(s_knots[k + 1])]
            inp.target_velocity = [float(v[k + 1])]
            inp.target_acceleration = [float(a1)]
            inp.max_velocity = [float(max(v_cap[k], v_cap[k + 1], v[k], v[k + 1], 1e-9))]
            inp.max_acceleration = [float(A[k])]
            inp.max_jerk = [float(J[k])]
            inp.minimum_duration = min_dur
            cand = RuckigTrajectory(1)
            try:
                res = otg.calculate(inp, cand)
            except RuckigError:  # the state would exceed a limit: try a simpler target state
                continue
            if res not in (Result.Working, Result.Finished):
                continue
            ext = cand.position_extrema[0]
            if ext.min >= s_knots[k] - 1e-9 and ext.max <= s_knots[k + 1] + 1e-9:
                tr = cand
                acc[k + 1] = a1  # the next piece starts from the acceleration actually reached
                break
        if tr is not None:
            pieces[k] = tr
            k += 1
        elif k > 0 and acc[k] != 0.0:
            acc[k] = 0.0  # arrive at this knot without acceleration: redo the previous piece
            k -= 1
        else:
            raise TimingError(f"Ruckig could not time the path monotonically between s = {s_knots[k]:.4f} and {s_knots[k + 1]:.4f}")
    out, t0 = [], 0.0
    for tr in pieces:
        out.append((t0, tr.duration, tr))
        t0 += tr.duration
    pieces = out
    return pieces, t0


def time_parameterize(
    arm,
    joint_path: JointPath,
    dt: float = 0.001,
    speed_scale: float = 1.0,
    cartesian_speed: float | None = None,
    subdivisions: int = 4,
    max_stretch_iterations: int = 8,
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
    """
    if not (0 < speed_scale <= 1):
        raise ArmangleError(f"speed_scale must be in (0, 1], got {speed_scale}")
    if not (dt > 0 and math.isfinite(dt)):
        raise ArmangleError(f"dt must be positive, got {dt}")
    if cartesian_speed is not None and not cartesian_speed > 0:
        raise ArmangleError(f"cartesian_speed must be positive, got {cartesian_speed}")
    path = joint_path.cartesian
    vmax = arm.max_velocity * speed_scale
    amax = arm.max_acceleration * speed_scale
    jmax = arm.max_jerk * speed_scale
    otg = Ruckig(1)
    inp = InputParameter(1)
    seg_lengths = path.segment_lengths
    pieces = []
    t_total = 0.0
    for w in range(len(path.waypoints) - 1):
        ks = np.flatnonzero((joint_path.s >= w - 1e-12) & (joint_path.s <= w + 1 + 1e-12))
        s_knots = joint_path.s[ks]
        n_sub = (len(s_knots) - 1) * subdivisions
        sg = np.linspace(w, w + 1, n_sub + 1)
        h = sg[1] - sg[0]
        qg = joint_path.configuration_at(arm, sg)
        d1 = np.gradient(qg, h, axis=0)
        d2 = np.gradient(d1, h, axis=0)
        with np.errstate(divide="ignore"):
            v_lim = np.min(vmax / np.abs(d1), axis=1)
            v_lim = np.minimum(v_lim, np.min(np.sqrt(0.8 * amax / np.abs(d2)), axis=1))
            A_g = np.min(1.0 * amax / np.abs(d1), axis=1)
            J_g = np.min(1.0 * jmax / np.abs(d1), axis=1)
        if cartesian_speed is not None and seg_lengths[w] > 0:
            v_lim = np.minimum(v_lim, cartesian_speed / seg_lengths[w])
        # knots: the path samples; limits over each knot interval
        idx = np.searchsorted(sg, s_knots - 1e-12)
        idx = np.clip(idx, 0, len(sg) - 1)
        v_cap = np.array([v_lim[max(i - subdivisions, 0): i + subdivisions + 1].min() for i in idx])
        A = np.array([A_g[idx[k]: idx[k + 1] + 1].min() for k in range(len(idx) - 1)] + [A_g[-1]])
        J = np.array([J_g[idx[k]: idx[k + 1] + 1].min() for k in range(len(idx) - 1)] + [J_g[-1]])
        A = np.minimum(A, 1e6)
        J = np.minimum(J, 1e7)
        seg_pieces, dur = _segment_time_law(s_knots, v_cap, A, J, otg, inp)
        pieces.extend((t_total + t0, d, tr) for t0, d, tr in seg_pieces)
        t_total += dur

    starts = np.array([p[0] for p in pieces])
    alpha = 1.0
    for _ in range(max_stretch_iterations):
        n = int(math.ceil(alpha * t_total / dt - 1e-9)) + 1
        t = np.arange(n) * dt
        tau = t / alpha
        s = np.empty(n)
        which = np.clip(np.searchsorted(starts, tau, side="right") - 1, 0, len(pieces) - 1)
        for i in range(n):
            t0, d, tr = pieces[which[i]]
            s[i] = tr.at_time(min(max(tau[i] - t0, 0.0), d))[0][0]
        s[-1] = joint_path.s[-1]
        q = joint_path.configuration_at(arm, s)
        qd = np.zeros_like(q)
        qdd = np.zeros_like(q)
        jerk = np.zeros_like(q)
        qd[1:-1] = (q[2:] - q[:-2]) / (2 * dt)
        qdd[1:-1] = (q[2:] - 2 * q[1:-1] + q[:-2]) / dt**2
        jerk[1:-2] = (q[3:] - 3 * q[2:-1] + 3 * q[1:-2] - q[:-3]) / dt**3
        # the same checks as a user would make: forward differences of the samples
        v_fd = np.diff(q, 1, axis=0) / dt
        a_fd = np.diff(q, 2, axis=0) / dt**2
        j_fd = np.diff(q, 3, axis=0) / dt**3
        rv = np.max(np.abs(v_fd) / vmax) if len(v_fd) else 0.0
        ra = np.max(np.abs(a_fd) / amax) if len(a_fd) else 0.0
        rj = np.max(np.abs(j_fd) / jmax) if len(j_fd) else 0.0
        if max(rv, ra, rj) <= 1.0:
            break
        alpha *= max(rv, math.sqrt(ra), rj ** (1.0 / 3.0)) * 1.02
    else:
        raise TimingError(f"could not meet the rate limits after {max_stretch_iterations} stretches (ratios {rv:.3f}, {ra:.3f}, {rj:.3f})")
    if not np.all(arm.within_limits(q)):
        k = int(np.flatnonzero(~arm.within_limits(q))[0])
        raise TimingError(f"the timed motion leaves the joint limits at t = {t[k]:.3f} s (s = {s[k]:.4f})")
    return Trajectory(t=t, q=q, qd=qd, qdd=qdd, jerk=jerk, s=s)
