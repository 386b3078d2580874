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
4. A forward-backward pass over the grid gives the speed profile V(s) under the path
   acceleration bound (a share of it, leaving room for the jerk-limited ramps) and to rest at
   the neighbouring grid points (Ruckig brings s to rest at the segment ends itself).
5. Ruckig (1 DOF, online ``update`` at the sample period; never ``intermediate_positions``)
   moves s from rest to rest along the segment, its velocity limit updated every cycle to the
   smallest V over the distance it would need to brake (so it slows down in time), its
   acceleration and jerk limits to the local bounds.
6. The samples' joints come from IK; joint velocity, acceleration and jerk are finite
   differences of the samples. They are verified against the limits (and the position limits
   at every sample); where a ratio exceeds 1 the time law is recomputed with the limits of s
   scaled down (velocity / alpha, acceleration / alpha^2, jerk / alpha^3) and verified again.
"""

from __future__ import annotations

import math

import numpy as np
from ruckig import InputParameter, OutputParameter, Result, Ruckig

from kinematics.errors import ArmangleError

from .joint_path import JointPath
from .trajectory import Trajectory

__all__ = ["time_parameterize", "TimingError"]


#: Share of the path acceleration bound used by the forward-backward speed profile.
ACCELERATION_SHARE = 0.9


class TimingError(ArmangleError):
    """The joint path cannot be timed within the limits (e.g. a joint limit is left between samples)."""


def _speed_profile(sg, v_lim, A_g, share):
    """Forward-backward pass on the grid: V (G,) <= v_lim with |dV^2/ds| <= 2 share A (Ruckig's
    position target brings the motion to rest at the segment's end by itself)."""
    V = np.minimum(v_lim, 1e12).astype(float).copy()
    ds = np.diff(sg)
    for i in range(len(V) - 1):
        V[i + 1] = min(V[i + 1], math.sqrt(V[i] ** 2 + 2 * share * A_g[i] * ds[i]))
    for i in range(len(V) - 1, 0, -1):
        V[i - 1] = min(V[i - 1], math.sqrt(V[i] ** 2 + 2 * share * A_g[i - 1] * ds[i - 1]))
    return V


class _RangeMin:
    """Minimum of a[i:j] in O(1) (a sparse table of minima over power-of-two windows)."""

    def __init__(self, a):
        a = np.asarray(a, dtype=float)
        levels = [a]
        w = 1
        while 2 * w <= len(a):
            prev = levels[-1]
            levels.append(np.minimum(prev[:-w], prev[w:]))
            w *= 2
        self._levels = [lv.tolist() for lv in levels]

    def __call__(self, i, j):
        k = (j - i).bit_length() - 1
        lv = self._levels[k]
        return min(lv[i], lv[j - (1 << k)])


def _run_segment(sg, V, A_g, J_g, dt, s_out):
    """Online Ruckig from rest at sg[0] to rest at sg[-1]; appends the s samples (excluding the start)."""
    otg = Ruckig(1, dt)
    inp = InputParameter(1)
    out = OutputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [float(sg[0])], [0.0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [float(sg[-1])], [0.0], [0.0]
    s0 = float(sg[0])
    h = float(sg[1] - sg[0])
    G = len(sg)
    vfloor = 1e-3 * max(float(V.max()), 1e-9)
    v_min, a_min, j_min = _RangeMin(V), _RangeMin(A_g), _RangeMin(J_g)
    A_list, J_list = A_g.tolist(), J_g.tolist()
    append = s_out.append
    working, finished = Result.Working, Result.Finished
    s_end = float(sg[-1])
    frozen = False
    for _ in range(50_000_000):
        pos, vel = inp.current_position[0], inp.current_velocity[0]
        i = min(max(int((pos - s0) / h), 0), G - 1)
        if not frozen:
            # braking distance with the local limits, then again with the limits over that window
            a_loc, j_loc = A_list[i], J_list[i]
            brake = vel * vel / (2 * a_loc) + 2 * vel * a_loc / j_loc + 2 * h
            i_end = min(G, i + 2 + int(brake / h))
            a_w, j_w = a_min(i, i_end), j_min(i, i_end)
            brake = 1.5 * (vel * vel / (2 * a_w) + 2 * vel * a_w / j_w) + 2 * h
            i_end = min(G, i + 2 + int(brake / h))
            inp.max_velocity = [max(v_min(i, i_end), vfloor)]
            inp.max_acceleration = [a_min(i, i_end)]
            inp.max_jerk = [j_min(i, i_end)]
            # once the final stop has begun, keep the limits: changing them then could make
            # Ruckig brake past the end of the segment and come back
            frozen = s_end - pos <= brake
        res = otg.update(inp, out)
        if res != working and res != finished:
            raise TimingError(f"Ruckig failed at s = {pos:.4f} ({res})")
        append(min(out.new_position[0], s_end))
        out.pass_to_input(inp)
        if res == finished:
            return
    raise TimingError("the timing did not finish")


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
    seg_lengths = path.segment_lengths
    segments = []
    for w in range(len(path.waypoints) - 1):
        n_knots = int(np.sum((joint_path.s >= w - 1e-12) & (joint_path.s <= w + 1 + 1e-12)))
        sg = np.linspace(w, w + 1, (n_knots - 1) * subdivisions + 1)
        h = sg[1] - sg[0]
        qg = joint_path.configuration_at(arm, sg)
        d1 = np.gradient(qg, h, axis=0)
        d2 = np.gradient(d1, h, axis=0)
        with np.errstate(divide="ignore"):
            v_lim = np.min(vmax / np.abs(d1), axis=1)
            v_lim = np.minimum(v_lim, np.min(np.sqrt(0.8 * amax / np.abs(d2)), axis=1))
            A_g = np.minimum(np.min(amax / np.abs(d1), axis=1), 1e6)
            J_g = np.minimum(np.min(jmax / np.abs(d1), axis=1), 1e7)
        if cartesian_speed is not None and seg_lengths[w] > 0:
            v_lim = np.minimum(v_lim, cartesian_speed / seg_lengths[w])
        segments.append((sg, v_lim, A_g, J_g))

    alpha = 1.0
    for _ in range(max_stretch_iterations):
        s_list = [0.0]
        for sg, v_lim, A_g, J_g in segments:
            A_s, J_s = A_g / alpha**2, J_g / alpha**3
            V = _speed_profile(sg, v_lim / alpha, A_s, ACCELERATION_SHARE)
            _run_segment(sg, V, A_s, J_s, dt, s_list)
        s = np.array(s_list)
        s[-1] = joint_path.s[-1]
        t = np.arange(len(s)) * dt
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
        if alpha > 20.0:  # a rate that time scaling cannot tame: a kink in q(s), not a speed problem
            raise TimingError(
                f"the joint path cannot be timed within the rate limits (ratios {rv:.3f}, {ra:.3f}, {rj:.3f} "
                f"would need the motion slowed down by more than 20x)"
            )
    else:
        raise TimingError(f"could not meet the rate limits after {max_stretch_iterations} rescalings (ratios {rv:.3f}, {ra:.3f}, {rj:.3f})")
    if not np.all(arm.within_limits(q)):
        k = int(np.flatnonzero(~arm.within_limits(q))[0])
        raise TimingError(f"the timed motion leaves the joint limits at t = {t[k]:.3f} s (s = {s[k]:.4f})")
    return Trajectory(t=t, q=q, qd=qd, qdd=qdd, jerk=jerk, s=s)
