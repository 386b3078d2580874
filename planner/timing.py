"""Jerk-limited timing of a joint path, staying exactly on the Cartesian path.

Method (one time law s(t) of the path parameter; the joints follow from IK):

1. **Exact path.** Between samples the joints are ``q(s) = IK(pose(s), psi(s))`` on the path's
   branch, the arm angle a cubic spline of the planned chi over s
   (:meth:`JointPath.configuration_at`). Every 1 ms sample is computed this way, so the TCP is
   on the commanded Cartesian path at the sample's own path parameter (to rounding).
2. **Rest at every waypoint.** Straight segments meet at corners; a TCP that kept moving
   there would leave the path. Each segment is timed from rest to rest, independently.
3. **Grid** (:class:`planner.path_grid.PathGrid`): the path samples (subdivided, at least
   ``MIN_GRID_INTERVALS`` intervals per segment); on each interval q(s) is the cubic through
   IK at four points, which gives q1 = dq/ds, q2 = d2q/ds2, q3 = d3q/ds3 anywhere (per
   interval, so the jumps of the spline's third derivative at its knots are kept).
4. **Speed profile** (:mod:`planner.speed_profile`): the time-optimal profile of s_dot under
   the joint velocity (``VELOCITY_SHARE``) and acceleration (``ACCELERATION_SHARE``) limits
   (vectorised forward-backward pass in the phase plane), below caps for the Cartesian speed
   and for the ``q3 s_dot^3`` share of the jerk (``JERK_CAP_SHARE``), and with
   ``3 |q2| s_dot |s_ddot| <= JERK_Q2_SHARE jmax`` as one more bound on the path acceleration
   (its tangent at a coarse profile without it: a line in the phase plane, below the bound).
5. **Plateaus.** At a peak of the profile the path acceleration swings from accelerating to
   braking; a joint's acceleration can swing from +amax to -amax there, which a filter can
   only smooth over 2 amax / jmax. Where a segment needs a filter longer than the shortest
   (``amax / jmax``), its peaks are cut flat (a cruise of about two shortest filter lengths;
   ``PLATEAU_ROUNDS`` rounds to lengthen those too short). The time-optimal jerk-limited
   rest-to-rest motion of one joint has that shape: a plateau in its bang-bang speed.
6. **Jerk limit by a filter** (:mod:`planner.jerk_filter`): the profile's time law s0(t) is
   sampled every dt and smoothed by centred moving averages, one width per piece between two
   cruises (each width the shortest that keeps the change of every joint's acceleration over
   it within ``JERK_FILTER_SHARE`` of the jerk limit), joined inside the cruises where s0 is
   linear. A segment lasts its profile's time plus half the widths of its first and last
   piece. Both rest samples are kept at a waypoint (one sample of dwell).
7. **Check and repair.** The joint velocity, acceleration and jerk of the filtered time law
   are predicted from the grid (chain rule) at every sample; where one exceeds
   ``TARGET_RATIO`` of its limit the speed cap (and for acceleration and jerk the usable
   acceleration) is lowered locally by a raised-cosine dip, and steps 4-6 repeat for the
   segments whose caps changed.
8. **Verification on the real samples.** Joints by IK at every sample (step 1); velocity,
   acceleration and jerk by finite differences of the samples, each must be within its limit,
   and every joint within its position limits. A violation is repaired as in step 7 (the
   joints of unchanged segments are kept).
9. **Fallback: Ruckig.** A segment that still fails is timed rest-to-rest with Ruckig (1 DOF
   on s; offline ``calculate``, never ``intermediate_positions``) under constant path limits
   that hold over the whole segment (the lowest speed cap, the acceleration and jerk that
   every grid point allows at that speed), lowered until its samples verify.
10. **Refusal.** A path that slowing down cannot bring within the limits (a singular start, a
   kink in q(s)) raises :class:`TimingError` naming the joint, the rate, s and the segment:
   when the uniform slowdown the worst ratio asks for exceeds ``MAX_SLOWDOWN``, when a
   segment would take longer than ``MAX_SEGMENT_DURATION``, or when the fallback stops
   improving.

Units: seconds, radians; s is dimensionless (waypoint index + fraction), so s_dot is 1/s.
"""

from __future__ import annotations

import math

import numpy as np
from ruckig import InputParameter, Result, Ruckig
from ruckig import Trajectory as RuckigTrajectory

from kinematics.errors import ArmangleError

from .jerk_filter import filter_segment
from .joint_path import JointPath
from .path_grid import PathGrid
from .speed_profile import PhasePlane, acceleration_cap, forward_backward
from .trajectory import Trajectory

__all__ = ["TimingError", "time_parameterize"]

#: The repairs aim every predicted ratio (rate / limit) at or below this.
TARGET_RATIO = 0.99
#: A repair lowers a little more than the ratio asks (fewer rounds).
REPAIR_OVERSHOOT = 0.985
#: The same for the jerk, whose repairs act less directly (the filter averages them).
JERK_REPAIR_OVERSHOOT = 0.97
#: Share of the velocity limit the speed profile may reach (room for the filter's rounding).
VELOCITY_SHARE = 0.985
#: Share of the jerk limit left for the ``q3 s_dot^3`` term by the speed cap.
JERK_CAP_SHARE = 0.6
#: Share of the acceleration limit the speed profile may use (room for the filter's mixing).
ACCELERATION_SHARE = 0.985
#: Share of the jerk limit left for the ``3 q2 s_dot s_ddot`` term by the usable path acceleration.
JERK_Q2_SHARE = 0.5
#: Share of the acceleration cap (no u left at all) that the profile may reach.
ACCELERATION_CAP_SHARE = 0.95
#: Share of the jerk limit that the filter gives to the ramps of the acceleration.
JERK_FILTER_SHARE = 1.0
#: A segment whose time law would take longer than this (seconds) is refused.
MAX_SEGMENT_DURATION = 600.0
#: Fewest grid intervals per segment (the derivatives of q(s) need some resolution).
MIN_GRID_INTERVALS = 64
#: Rounds of plateaus cut into the first profile (the later ones lengthen cruises too short
#: to join the filter's pieces).
PLATEAU_ROUNDS = 3
#: A plateau is cut no lower than this share of the speed (squared) at its peak.
PLATEAU_LOWEST = 0.5
#: A motion that would have to be slowed down more than this is refused (a kink in q(s)).
MAX_SLOWDOWN = 20.0


class TimingError(ArmangleError):
    """The joint path cannot be timed within the limits (e.g. a joint limit is left between samples)."""


class _SampleJoints:
    """IK joints of the per-segment samples of a time law, reusing the joints of every segment
    whose samples did not change since the last call (repairs are local)."""

    def __init__(self, arm, joint_path):
        self.arm, self.joint_path, self.cache = arm, joint_path, {}

    def __call__(self, pieces):
        """(T, 7) joints of the joined samples (:func:`_join` order)."""
        changed = [w for w, p in enumerate(pieces) if w not in self.cache or not np.array_equal(self.cache[w][0], p)]
        if changed:
            q = self.joint_path.configuration_at(self.arm, np.concatenate([pieces[w] for w in changed]))
            for w, part in zip(changed, np.split(q, np.cumsum([len(pieces[w]) for w in changed])[:-1])):
                self.cache[w] = (pieces[w].copy(), part)
        return np.concatenate([self.cache[w][1] for w in range(len(pieces))])


class _Limits:
    """Joint velocity, acceleration and jerk limits (7,) after the speed scale."""

    def __init__(self, vmax, amax, jmax):
        self.v, self.a, self.j = vmax, amax, jmax


def _base_caps(grid, lim, cartesian_speed, segment_lengths):
    """(P,) caps of x = s_dot^2 that do not depend on the repairs."""
    with np.errstate(divide="ignore", invalid="ignore"):
        cap = np.min((VELOCITY_SHARE * lim.v / np.abs(grid.q1)) ** 2, axis=1)
        cap = np.minimum(cap, np.min((JERK_CAP_SHARE * lim.j / np.abs(grid.q3)) ** (2.0 / 3.0), axis=1))
    if cartesian_speed is not None:
        L = segment_lengths[grid.seg]
        with np.errstate(divide="ignore"):
            cap = np.minimum(cap, np.where(L > 0, (cartesian_speed / L) ** 2, np.inf))
    cap = np.minimum(cap, 1e12)
    cap[grid.start] = 0.0
    cap[grid.start + grid.count - 1] = 0.0
    return cap


def _time_law(grid, x, dt, n_min, lim, floor, segments, pieces, widest, want_plateaus=False):
    """Filtered s samples of the ``segments`` from the profile x: ``pieces[w]`` (n_w,) from w
    to w + 1 at rest and ``widest[w]`` its longest moving-average width, set in place;
    ``floor`` (P,) the shortest width allowed at each grid point, raised in place to the
    widths used (a repaired stretch keeps its filter, so repairs do not undo each other). Returns
    (if ``want_plateaus``) the plateaus the profile should get: (s, seconds) for each cruise
    too short to join its pieces and, in a segment that needs a longer filter than
    ``n_min``, for each peak of its profile."""
    v = np.sqrt(x)
    budget = JERK_FILTER_SHARE * lim.j * dt
    wanted = []
    for w in np.asarray(segments).tolist():
        sl = slice(grid.start[w], grid.start[w] + grid.count[w])
        sv, vv, xv = grid.s[sl] - w, v[sl], x[sl]
        hv = np.diff(sv)
        with np.errstate(divide="ignore"):
            dts = 2 * hv / (vv[:-1] + vv[1:])
        if not np.all(np.isfinite(dts)):
            k = int(np.flatnonzero(~np.isfinite(dts))[0])
            raise TimingError(
                f"the joint path cannot be timed within the rate limits: the path speed drops to zero "
                f"inside segment {w} (s = {w + sv[k]:.4f})"
            )
        t = np.concatenate(([0.0], np.cumsum(dts)))
        if t[-1] > MAX_SEGMENT_DURATION:
            k = int(np.argmax(dts))
            raise TimingError(
                f"the joint path cannot be timed within the rate limits: segment {w} would take "
                f"{t[-1]:.3g} s (longer than {MAX_SEGMENT_DURATION:.0f} s); the path speed nearly stops "
                f"near s = {w + sv[k]:.4f} (a singularity or a kink in the joint path)"
            )
        n0 = max(math.ceil(t[-1] / dt - 1e-9), 1)
        tau = np.arange(n0 + 1) * (t[-1] / n0)  # the profile's own time, stretched to whole samples
        i = np.clip(np.searchsorted(t, tau, side="right") - 1, 0, len(sv) - 2)
        d = tau - t[i]
        u = (xv[i + 1] - xv[i]) / (2 * hv[i])
        s0 = np.minimum(sv[i] + vv[i] * d + 0.5 * u * d * d, sv[i + 1])
        s0[-1] = 1.0
        v0 = np.maximum(vv[i] + u * d, 0.0)
        g1, g2 = grid.at(w + s0, np.full(len(s0), w), orders=2)
        acc = g2 * (v0 * v0)[:, None] + g1 * u[:, None]
        level = np.abs(xv[1:] - xv[:-1]) <= 1e-12 * xv[:-1]
        flat = level[i] & (xv[i] > 0)
        at_grid = grid.start[w] + i
        z, used, short = filter_segment(s0, acc, flat, np.maximum(floor[at_grid], n_min), budget)
        np.maximum.at(floor, at_grid, used)
        n = int(used.max())
        widest[w] = n
        pieces[w] = w + z
        if want_plateaus:
            wanted += [(w + float(s0[k]), need * dt) for k, need in short]
            if n > n_min:
                wanted += [(w + float(sv[k]), (2 * (n_min // 2) + 4) * dt) for k in _peaks(xv)]
    return wanted


def _peaks(x):
    """Indices of the strict local maxima of x (P,) inside it (x rising into the point and
    falling after it; flat runs are cruises already and are not peaks)."""
    dx = np.diff(x)
    return np.flatnonzero((dx[:-1] > 1e-12 * x[1:-1]) & (dx[1:] < -1e-12 * x[1:-1])) + 1


def _join(pieces, segments=None):
    """One series from per-segment samples, and the segment of each sample (``segments``:
    the segment of each piece, 0, 1, ... by default). Both rest samples at a waypoint are kept
    (one sample of dwell): without it a third difference across the waypoint would add the
    stop's last jerk to the start's first."""
    segments = range(len(pieces)) if segments is None else segments
    seg = np.concatenate([np.full(len(p), w) for w, p in zip(segments, pieces)])
    return np.concatenate(pieces), seg


def _predicted_ratios(grid, s, seg, dt, lim):
    """Predicted rate / limit of the samples s (T,) (max over the joints), per kind: velocity
    (T-1,), acceleration (T-2,), jerk (T-3,), index k for the difference starting at sample k.

    Chain rule on the grid derivatives (``q1 v``, ``q2 v^2 + q1 a``,
    ``q3 v^3 + 3 q2 v a + q1 j``) with v, a, j the differences of s. A difference across a
    waypoint (where q1 changes) is taken from the joint steps ``q1 ds`` of its intervals,
    exact enough there since the motion is at rest."""
    v = np.diff(s) / dt
    v[seg[1:] != seg[:-1]] = 0.0  # both ends at rest (the series may skip segments)
    a = np.diff(v) / dt
    j = np.diff(a) / dt
    g = seg[1:]  # the segment of each interval
    d1, d2, d3 = grid.at(s, seg)  # (T, 7) each at the samples; between samples their mean
    m1 = 0.5 * (d1[:-1] + d1[1:])
    qd = m1 * v[:, None]
    rv = np.max(np.abs(qd) / lim.v, axis=1)
    vc = 0.5 * (v[:-1] + v[1:])
    qdd = d2[1:-1] * (vc * vc)[:, None] + d1[1:-1] * a[:, None]
    cross = np.flatnonzero(g[1:] != g[:-1])
    qdd[cross] = (qd[cross + 1] - qd[cross]) / dt
    ra = np.max(np.abs(qdd) / lim.a, axis=1)
    m2 = 0.5 * (d2[1:-2] + d2[2:-1])
    m3 = 0.5 * (d3[1:-2] + d3[2:-1])
    vj, aj = v[1:-1], 0.5 * (a[:-1] + a[1:])
    jerk = m3 * (vj**3)[:, None] + 3 * m2 * (vj * aj)[:, None] + m1[1:-1] * j[:, None]
    cross = np.flatnonzero((g[2:] != g[1:-1]) | (g[1:-1] != g[:-2]))
    jerk[cross] = (qd[cross + 2] - 2 * qd[cross + 1] + qd[cross]) / dt**2
    rj = np.max(np.abs(jerk) / lim.j, axis=1)
    return rv, ra, rj


def _sample_ratios(q, dt, lim):
    """Finite-difference rate / limit of the samples q (T, 7): (per sample, per joint) arrays."""
    v = np.diff(q, axis=0) / dt
    a = np.diff(v, axis=0) / dt
    j = np.diff(a, axis=0) / dt
    return np.abs(v) / lim.v, np.abs(a) / lim.a, np.abs(j) / lim.j


def _lower(factor, i0, i1, first, last, f):
    """factor[i] = min(factor[i], dip[i]) with dip = f on points i0..i1 and rising back to 1
    over as many points again on each side (a raised cosine: the lowered caps keep a
    continuous slope, so they add no steps to the path acceleration), within first..last."""
    width = max(i1 - i0, 4)
    lo, hi = max(i0 - width, first), min(i1 + width, last)
    idx = np.arange(lo, hi + 1)
    dist = np.maximum(np.maximum(i0 - idx, idx - i1), 0) / width
    dip = 1.0 - (1.0 - f) * 0.5 * (1.0 + np.cos(np.pi * np.minimum(dist, 1.0)))
    factor[lo : hi + 1] = np.minimum(factor[lo : hi + 1], dip)


def _repair(grid, s, seg, ratios, n_filter, cap_mult, acc_scale, target):
    """Lower the caps and the usable acceleration around every run of samples whose ratio is
    above ``target``. ratios: (rv, ra, rj), sample k of kind d covers samples k .. k + d.
    Returns the segments whose caps were lowered (sorted array; empty if nothing was above
    target)."""
    f_cap = np.ones(len(grid.s))
    f_acc = np.ones(len(grid.s))
    for d, r in enumerate(ratios, start=1):
        over = np.flatnonzero(r > target)
        if not len(over):
            continue
        breaks = np.flatnonzero(np.diff(over) > 1)
        starts = over[np.r_[0, breaks + 1]]
        ends = over[np.r_[breaks, len(over) - 1]]
        for k0, k1 in zip(starts.tolist(), ends.tolist()):
            f = (REPAIR_OVERSHOOT if d < 3 else JERK_REPAIR_OVERSHOOT) * target / float(r[k0 : k1 + 1].max())
            a0 = max(k0 - n_filter // 2, 0)
            a1 = min(k1 + d + n_filter // 2, len(s) - 1)
            for w in np.unique(seg[a0 : a1 + 1]).tolist():
                lo_s = max(float(s[a0]), w) if seg[a0] == w else float(w)
                hi_s = min(float(s[a1]), w + 1) if seg[a1] == w else float(w + 1)
                i = grid.locate(np.array([lo_s, hi_s]), np.array([w, w]))[0]
                span = (int(i[0]), int(i[1]) + 1, int(grid.start[w]), int(grid.start[w] + grid.count[w] - 1))
                if d == 1:  # velocity: x scales with the square
                    _lower(f_cap, *span, f * f)
                elif d == 2:  # acceleration: both terms scale with x and u
                    _lower(f_cap, *span, f)
                    _lower(f_acc, *span, f)
                else:  # jerk: q3 x^1.5 and the ramps of the acceleration
                    _lower(f_cap, *span, f ** (2.0 / 3.0))
                    _lower(f_acc, *span, f)
    cap_mult *= f_cap
    acc_scale *= f_acc
    return np.unique(grid.seg[(f_cap < 1) | (f_acc < 1)])  # a ratio above target lowers some point


def _add_plateaus(grid, x, wanted, plateau_cap):
    """Cut a cruise into the profile x (P,) for each (s, seconds) in ``wanted``: cap x at the
    highest level x_c at which the part of the profile around s above x_c lasts that long at
    speed sqrt(x_c) (at a peak, the top of the peak; in a valley or on a slope, an interval
    of that length around s at the level of s). Updates ``plateau_cap`` (P,) in place.

    At a peak the profile switches from accelerating to braking, and the time-optimal
    jerk-limited motion of one joint cruises there for about one filter length (a bang-bang
    speed with a plateau, filtered); a cruise is also where :func:`planner.jerk_filter.filter_segment` can change
    the filter width for free. Returns the segments touched (sorted array)."""
    touched = set()
    for s, duration in wanted:
        w = min(int(s), len(grid.count) - 1)
        lo, hi = int(grid.start[w]) + 1, int(grid.start[w] + grid.count[w]) - 2
        if hi - lo < 2:
            continue
        xs, ss = x[lo : hi + 1], grid.s[lo : hi + 1]
        c = int(np.clip(np.searchsorted(ss, s), 0, len(xs) - 1))
        top = level = float(xs[c])
        if not top > 0:
            continue
        while level >= PLATEAU_LOWEST * top:  # lower the level until the part above it lasts long enough
            above = xs >= level
            a = c - int(np.argmin(above[c::-1])) + 1 if not above[: c + 1].all() else 0
            b = c + int(np.argmin(above[c:])) - 1 if not above[c:].all() else len(xs) - 1
            width = duration * math.sqrt(level)
            if ss[b] - ss[a] >= width:
                break
            level *= 0.98
        else:
            continue  # a plateau that low would cost more than a longer filter: none
        # keep only the width needed, centred on s where the part above the level allows it
        a2 = max(a, int(np.searchsorted(ss, ss[c] - width / 2)) - 1)
        b2 = min(b, int(np.searchsorted(ss, ss[c] + width / 2)) + 1)
        if ss[b2] - ss[a2] < width:
            if a2 == a:
                b2 = min(b, int(np.searchsorted(ss, ss[a2] + width)) + 1)
            else:
                a2 = max(a, int(np.searchsorted(ss, ss[b2] - width)) - 1)
        plateau_cap[lo + a2 : lo + b2 + 1] = np.minimum(plateau_cap[lo + a2 : lo + b2 + 1], level)
        touched.add(w)
    return np.array(sorted(touched), dtype=np.int64)


def _profile(grid, base_cap, acc_cap, lim, cap_mult, acc_scale, plateau_cap, rows, x, tangent_at=None):
    """The speed profile on the grid points ``rows`` (whole segments; each segment is timed
    from rest to rest, so segments do not interact), written into x (P,) in place. The
    previous x there is the first guess of the active lines. With ``tangent_at`` (P,) the
    ``3 q2 s_dot u`` share of the jerk bounds u too (step 4 of the module doc)."""
    q1, q2 = grid.q1[rows], grid.q2[rows]
    u_line = None
    if tangent_at is not None:
        # 3 |q2| s_dot |u| <= JERK_Q2_SHARE jmax, i.e. |u| <= C / sqrt(x): its tangent at the
        # first profile lies below the convex bound everywhere (it never allows more), and is
        # exact there; a fixed tangent keeps the rounds from undoing each other's repairs
        with np.errstate(divide="ignore"):
            C = np.min(JERK_Q2_SHARE * lim.j / (3 * np.abs(q2)), axis=1)
        C = np.minimum(C, 1e12) * acc_scale[rows]  # the repairs lower it with the rest of u
        xg = tangent_at[rows]
        xg = np.maximum(xg, 1e-3 * float(np.max(xg)))
        xg[1:-1] = np.maximum(np.maximum(xg[:-2], xg[2:]), xg[1:-1])  # both points of each interval
        xg[0], xg[-1] = max(xg[0], xg[1]), max(xg[-1], xg[-2])
        u_line = (1.5 * C / np.sqrt(xg), -0.5 * C / xg**1.5)
    plane = PhasePlane(q1, q2, ACCELERATION_SHARE * lim.a, acc_scale[rows], u_line)
    # the acceleration cap scales with the usable acceleration (every line's room does)
    cap = np.minimum(base_cap[rows], ACCELERATION_CAP_SHARE * acc_scale[rows] * acc_cap[rows]) * cap_mult[rows]
    cap = np.minimum(cap, plateau_cap[rows])
    x[rows] = forward_backward(grid.h[rows[:-1]], cap, plane, x[rows])


def _coarse_profile(grid, base_cap, acc_cap, lim, every=4):
    """The speed profile (P,) without the jerk line, on every ``every``-th grid point of each
    segment (and its ends), interpolated linearly: where the jerk line's tangent is taken,
    which needs the speeds only roughly (the tangent is below the bound wherever it is
    taken)."""
    keep = np.zeros(len(grid.s), dtype=bool)
    for w in range(len(grid.count)):
        lo, n = int(grid.start[w]), int(grid.count[w])
        keep[lo : lo + n : every] = True
        keep[lo + n - 1] = True
    rows = np.flatnonzero(keep)
    h = np.diff(grid.s[rows])
    h[grid.seg[rows][1:] != grid.seg[rows][:-1]] = 0.0
    q1, q2 = grid.q1[rows], grid.q2[rows]
    cap = np.minimum(base_cap[rows], ACCELERATION_CAP_SHARE * acc_cap[rows])
    xc = forward_backward(h, cap, PhasePlane(q1, q2, lim.a), cap)
    x = np.empty(len(grid.s))
    for w in range(len(grid.count)):
        sl = slice(grid.start[w], grid.start[w] + grid.count[w])
        mine = grid.seg[rows] == w
        x[sl] = np.interp(grid.s[sl], grid.s[rows][mine], xc[mine])
    return x


def _rows(grid, segments):
    """Grid point indices (concatenated) of the segments."""
    return np.concatenate([np.arange(grid.start[w], grid.start[w] + grid.count[w]) for w in segments])


def _filtered_time_law(joints, grid, base_cap, lim, dt, n_min, max_repairs):
    """Steps 4-7 of the module doc: profile, filter, predicted check and local repairs until
    the samples verify (or ``max_repairs`` rounds, or a slowdown beyond ``MAX_SLOWDOWN``).
    A round redoes only the segments whose caps it changed. Returns the per-segment s
    samples of the last round, their joints (or None if the last round was not computed in
    joints), whether those joints verified, and the samples per segment of the first round."""
    n_seg = len(grid.count)
    acc_cap = acceleration_cap(grid.q1, grid.q2, ACCELERATION_SHARE * lim.a)  # at the full usable acceleration
    cap_mult = np.ones(len(grid.s))
    acc_scale = np.ones(len(grid.s))
    plateau_cap = np.full(len(grid.s), np.inf)
    floor = np.zeros(len(grid.s), dtype=np.int64)  # a repaired stretch keeps its filter width
    pieces, widest = [None] * n_seg, np.full(n_seg, n_min)
    x = np.full(len(grid.s), np.inf)
    x_first = _coarse_profile(grid, base_cap, acc_cap, lim)
    todo = np.arange(n_seg)
    first_duration = None
    for _ in range(max_repairs + 1):
        q = None
        rows = _rows(grid, todo)
        _profile(grid, base_cap, acc_cap, lim, cap_mult, acc_scale, plateau_cap, rows, x, x_first)
        wanted = _time_law(grid, x, dt, n_min, lim, floor, todo, pieces, widest, first_duration is None)
        for _ in range(PLATEAU_ROUNDS if first_duration is None else 0):
            if not wanted:
                break
            touched = _add_plateaus(grid, x, wanted, plateau_cap)
            if not len(touched):
                break
            rows = _rows(grid, touched)
            _profile(grid, base_cap, acc_cap, lim, cap_mult, acc_scale, plateau_cap, rows, x, x_first)
            floor[rows] = 0
            wanted = _time_law(grid, x, dt, n_min, lim, floor, touched, pieces, widest, True)
        duration = (sum(len(p) for p in pieces) - 1) * dt
        if first_duration is None:
            first_duration, first_lengths = duration, [len(p) for p in pieces]
        elif duration > MAX_SLOWDOWN * first_duration:
            break
        s, seg = _join([pieces[w] for w in todo], todo)
        ratios = _predicted_ratios(grid, s, seg, dt, lim)
        todo = _repair(grid, s, seg, ratios, int(widest.max()), cap_mult, acc_scale, TARGET_RATIO)
        if len(todo):
            continue
        s, seg = _join(pieces)
        q = joints(pieces)
        worst = [r.max(axis=1) for r in _sample_ratios(q, dt, lim)]
        if _slowdown_needed(worst) > MAX_SLOWDOWN:
            raise _rate_error(s, seg, q, dt, lim)
        todo = _repair(grid, s, seg, worst, int(widest.max()), cap_mult, acc_scale, 1.0)
        if not len(todo):
            return pieces, q, True, first_lengths
    return pieces, q, False, first_lengths


def _slowdown_needed(ratios):
    """The uniform slowdown that would bring (velocity, acceleration, jerk) ratios to 1."""
    rv, ra, rj = (float(r.max()) if r.size else 0.0 for r in ratios)
    return max(rv, math.sqrt(ra), rj ** (1.0 / 3.0))


def _segments_over(q, seg, dt, lim):
    """Segments (sorted list) with a sample whose finite-difference rate exceeds its limit."""
    bad = set()
    for d, r in enumerate(_sample_ratios(q, dt, lim), start=1):
        k = np.flatnonzero(r.max(axis=1) > 1.0)
        if len(k):  # the segment of the stencil's last sample (a waypoint's rest belongs to both)
            bad.update(seg[k + d].tolist())
    return sorted(bad)


def _ruckig_positions(traj, times):
    """Positions of a 1-DOF Ruckig trajectory from rest at ``times`` (n,), from its 7-phase
    profile (jerk j_k from p_k, v_k, a_k during phase k), vectorised."""
    prof = traj.profiles[0][0]
    if prof.brake.duration > 0 or prof.accel.duration > 0:  # not from rest: ask Ruckig per sample
        return np.array([traj.at_time(float(t))[0][0] for t in times])
    ends = np.cumsum(prof.t)
    k = np.clip(np.searchsorted(ends, times, side="right"), 0, 6)
    d = times - np.concatenate(([0.0], ends))[k]
    p, v, a, j = (np.asarray(arr, float)[k] for arr in (prof.p, prof.v, prof.a, prof.j))
    return p + d * (v + d * (a / 2 + d * j / 6))


def _ruckig_segment(arm, joint_path, grid, base_cap, lim, dt, w, n_filtered):
    """Fallback time law of segment w: Ruckig, rest to rest on s (1 DOF, offline ``calculate``)
    under constant limits that hold at every grid point of the segment:
    speed ``V = sqrt(min cap)``; acceleration ``a`` that every point allows at all states up
    to V^2; jerk ``j`` with ``|q1| j + 3 |q2| V a + |q3| V^3 <= jmax``. Lowered until the
    samples verify; refused once it would take ``MAX_SLOWDOWN`` times the first filtered law
    (``n_filtered`` samples) or when slowing down stops helping."""
    sl = slice(grid.start[w] + 1, grid.start[w] + grid.count[w] - 1)
    q1, q2, q3 = np.abs(grid.q1[sl]), np.abs(grid.q2[sl]), np.abs(grid.q3[sl])
    plane = PhasePlane(grid.q1[sl], grid.q2[sl], lim.a)
    cap = np.minimum(base_cap[sl], ACCELERATION_CAP_SHARE * acceleration_cap(grid.q1[sl], grid.q2[sl], lim.a))
    x_top = float(cap.min())
    scale = 1.0
    otg = Ruckig(1)
    inp = InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [0.0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [1.0], [0.0], [0.0]
    previous = math.inf
    piece = q = None
    for _ in range(12):
        xv = np.full(len(cap), x_top * scale)
        acc = min(float(np.min(np.minimum(plane.upper(xv), plane.upper(0 * xv)))),
                  float(-np.max(np.maximum(plane.lower(xv), plane.lower(0 * xv)))))
        V = math.sqrt(x_top * scale)
        with np.errstate(divide="ignore", invalid="ignore"):
            jerk = float(np.min((lim.j - 3 * q2 * V * acc - q3 * V**3) / q1))
        if not (acc > 0 and jerk > 0):
            scale *= 0.5
            continue
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [V], [acc], [jerk]
        traj = RuckigTrajectory(1)
        if otg.calculate(inp, traj) not in (Result.Working, Result.Finished):
            raise TimingError(f"Ruckig could not time segment {w} (limits {V:.3g}, {acc:.3g}, {jerk:.3g})")
        n = max(math.ceil(traj.duration / dt - 1e-9), 1)
        if n > MAX_SLOWDOWN * n_filtered:
            break
        piece = w + np.clip(_ruckig_positions(traj, np.arange(n + 1) * (traj.duration / n)), 0.0, 1.0)
        piece[0], piece[-1] = w, w + 1
        q = joint_path.configuration_at(arm, piece)
        need = _slowdown_needed(_sample_ratios(q, dt, lim))
        if need <= 1.0:
            return piece
        if need > 0.9 * previous:  # slowing down does not help: a kink or a singularity
            break
        previous = need
        scale /= (1.05 * need) ** 2
    if piece is None:
        raise TimingError(f"the joint path cannot be timed within the rate limits on segment {w}")
    raise _rate_error(piece, np.full(len(piece), w), q, dt, lim)


def time_parameterize(
    arm,
    joint_path: JointPath,
    dt: float = 0.001,
    speed_scale: float = 1.0,
    cartesian_speed: float | None = None,
    subdivisions: int = 1,
    max_repairs: int = 12,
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
        at least ``MIN_GRID_INTERVALS`` per segment). A finer grid lets the speed profile
        follow its bounds more closely: 2 gives the demo loop a 2% shorter motion for about
        20% more computing time.
    max_repairs : int
        Rounds of local slow-down allowed (predicted and verified together).

    Returns a :class:`Trajectory` sampled every ``dt``, at rest at both ends and at every
    waypoint. Raises :class:`TimingError` if the limits cannot be met (naming the path
    parameter, the joint and the limit).
    """
    if not (0 < speed_scale <= 1):
        raise ArmangleError(f"speed_scale must be in (0, 1], got {speed_scale}")
    if not (dt > 0 and math.isfinite(dt)):
        raise ArmangleError(f"dt must be positive, got {dt}")
    if isinstance(subdivisions, bool) or not isinstance(subdivisions, (int, np.integer)) or subdivisions < 1:
        raise ArmangleError(f"subdivisions must be an integer >= 1, got {subdivisions!r}")
    if cartesian_speed is not None and not cartesian_speed > 0:
        raise ArmangleError(f"cartesian_speed must be positive, got {cartesian_speed}")
    lim = _Limits(arm.max_velocity * speed_scale, arm.max_acceleration * speed_scale, arm.max_jerk * speed_scale)
    tau = float(np.max(lim.a / lim.j))
    n_filter = max(1, math.ceil(tau / (dt * TARGET_RATIO * 0.99)))
    grid = PathGrid(arm, joint_path, subdivisions, MIN_GRID_INTERVALS)
    base_cap = _base_caps(grid, lim, cartesian_speed, joint_path.cartesian.segment_lengths)
    joints = _SampleJoints(arm, joint_path)
    pieces, q, verified, first_lengths = _filtered_time_law(joints, grid, base_cap, lim, dt, n_filter, max_repairs)
    s, seg = _join(pieces)
    if q is None:
        q = joints(pieces)
    bad = [] if verified else _segments_over(q, seg, dt, lim)
    done = set()
    while bad:  # the fallback for the segments the filtered time law could not bring within the limits
        if done.issuperset(bad):
            raise _rate_error(s, seg, q, dt, lim)
        for w in sorted(set(bad) - done):
            pieces[w] = _ruckig_segment(arm, joint_path, grid, base_cap, lim, dt, w, first_lengths[w])
            done.add(w)
        s, seg = _join(pieces)
        q = joints(pieces)
        bad = _segments_over(q, seg, dt, lim)
    t = np.arange(len(s)) * dt
    inside = arm.within_limits(q)
    if not np.all(inside):
        k = int(np.flatnonzero(~inside)[0])
        j = int(np.flatnonzero((q[k] < arm.lower) | (q[k] > arm.upper))[0])
        raise TimingError(f"the timed motion leaves the limits of joint {j + 1} at t = {t[k]:.3f} s (s = {s[k]:.4f})")
    qd = np.zeros_like(q)
    qdd = np.zeros_like(q)
    jerk = np.zeros_like(q)
    qd[1:-1] = (q[2:] - q[:-2]) / (2 * dt)
    qdd[1:-1] = (q[2:] - 2 * q[1:-1] + q[:-2]) / dt**2
    jerk[1:-2] = (q[3:] - 3 * q[2:-1] + 3 * q[1:-2] - q[:-3]) / dt**3
    return Trajectory(t=t, q=q, qd=qd, qdd=qdd, jerk=jerk, s=s)


def _rate_error(s, seg, q, dt, lim):
    """TimingError naming the worst joint, rate, path parameter and segment of samples q."""
    names = ("velocity", "acceleration", "jerk")
    ratios = _sample_ratios(q, dt, lim)
    best = max(range(3), key=lambda d: ratios[d].max() if ratios[d].size else 0.0)
    r = ratios[best]
    k, j = np.unravel_index(int(np.argmax(r)), r.shape)
    return TimingError(
        f"the joint path cannot be timed within the rate limits: joint {j + 1} {names[best]} reaches "
        f"{r[k, j]:.2f}x its limit near s = {s[k]:.4f} (segment from waypoint {int(seg[k])}) and slowing "
        f"down (up to {MAX_SLOWDOWN:.0f}x) does not bring it within (a kink or a singularity in the joint path)"
    )
