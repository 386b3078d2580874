"""The jerk-limited speed profile of one rest-to-rest segment by sequential linear
programming, and its time law.

Owns the third-order phase plane of one segment. The unknowns at the grid points are
``b = s_dot^2`` and ``a = s_ddot`` (1/s^2), with ``a`` linear in s on each interval, so ``b``
is quadratic there (``db/ds = 2 a``). With ``q1 q2 q3`` the derivatives of q(s)
(:class:`planner.timing.grid.PathGrid`) joint k moves with

* velocity ``q1 sqrt(b)``: a cap on b at the points and at the middle of every inner interval
  (b is quadratic there and peaks inside where s_ddot changes sign);
* acceleration ``q2 b + q1 a``: linear in (b, a);
* jerk ``sqrt(b) L`` with ``L = q3 b + 3 q2 a + q1 da/ds``, bounded at both ends of every
  interval: ``|L| <= J / sqrt(b)``, a convex bound on a linear function, which each round
  replaces by its tangent at the last round's profile. The tangent lies below the bound, so
  every round's profile keeps the true bound, and the rounds only improve (the convex-concave
  procedure; the same idea as Debrouwere et al., "Time-optimal path following for robots
  with convex-concave constraints using sequential convex programming", IEEE TCST 2013).
  The first round's tangent is taken at the velocity-and-acceleration profile.

At rest the motion starts (and ends) as ``s = c t^3``, a constant ``s_dddot``: on the first
interval ``b = 1.5 a sigma`` (sigma the distance in s from the start) instead of the trapezoid
rule, and its jerk is bounded with that constant ``s_dddot = sqrt(b) a / (3 sigma)``. Each
round maximises the decrease of the time ``int ds / sqrt(b)``, linearised at the last
profile (HiGHS, through ``highspy``, each round from the last round's basis).

The time law (:func:`jerk_time_law`) integrates the time of each interval (``dt/ds =
1/sqrt(b)``, Gauss-Legendre; ``3 h / sqrt(b)`` on the end intervals, exact for the cubic
start), stretches it to whole samples, and interpolates s(t) on each interval by the quintic
that matches s, s_dot and s_ddot at both ends, so s(t) is C2 and its jerk follows the profile's.

The programme grows with the grid faster than linearly, so :class:`planner.timing.law.TimeLaw`
uses it for paths of a bounded number of grid points only (``TimingConfig.jerk_profile_points``)
and keeps it for a segment where it is faster than the filtered law.

Units: seconds; s is the segment's fraction (0 to 1), b in 1/s^2, a in 1/s^2.
"""

from __future__ import annotations

import math

import highspy
import numpy as np
from scipy import sparse

from .speed_profile import PhasePlane, acceleration_cap, forward_backward

__all__ = ["jerk_profile", "jerk_time_law", "segment_jerk_law"]

#: Parts the profile cuts a segment's first grid intervals into (the last ones mirrored): the
#: start from rest, s = c t^3, is modelled on the first part only, and q(s) may bend sharply
#: within one grid interval there.
END_PARTS = np.array([8, 4, 2])
#: Rounds of the sequential linear programme, and the relative change of the profile that ends them.
ROUNDS, CONVERGED = 12, 1e-2
#: The tangent of the jerk bound is taken at no less than this share of the profile's peak (any
#: point gives a valid bound; a tangent at b_bar ~ 0 would hold b there for many rounds) or,
#: where that is less, ``LOCAL_FLOOR`` of the first profile at the point (the velocity-and-
#: acceleration profile, an upper bound of b), never below ``PEAK_FLOOR`` of the peak; at the
#: rests (b = 0) the share of the peak. The local floor since 2026-12-25: near a singular start
#: b stays about 1e-6 of its peak, the tangent at 1e-4 of the peak bounded the jerk there as if
#: the path moved a hundred times faster, and the programme's profile lost to the filtered law
#: (near-singular line 8 of benchmarks/planner.py: 4.96 s, now 3.34 s). A local floor of 1e-4 or
#: 1e-2 of the point's profile let a round put b near 0 inside a segment, where the next rounds
#: held it and the law stopped; where the local floor's programme fails, the peak's runs
#: (:func:`jerk_profile`; benchmarks/HISTORY.md).
REF_FLOOR = 1e-4
LOCAL_FLOOR = 0.1
PEAK_FLOOR = 1e-12
#: Gauss-Legendre nodes and weights on [0, 1] for the time of an interval.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(6)
_GL_X, _GL_W = 0.5 * (_GL_X + 1.0), 0.5 * _GL_W


def _rows(h, q1, q2, q1e, q2e, q3):
    """The constraint matrices of one segment of P points (n = P - 1 >= 2 intervals); the
    variables are [b (P), a (P)].

    Returns ``acc`` (7P, 2P), the joint accelerations at the points (joint-major);
    ``jerk`` (14n, 2P), the jerk divided by sqrt(b) at the start and at the end of every
    interval (rows: end, joint, interval); ``at`` (14n,) the point whose b that sqrt is taken
    at; ``eq`` (n, 2P), the consistency of b and a on each interval. q1, q2 (P, 7) are the
    derivatives at the points, q1e, q2e (n, 2, 7) the one-sided ones at both ends of each
    interval, q3 (n, 7) each interval's third derivative.
    """
    P, n = len(q1), len(h)
    pts, iv = np.arange(P), np.arange(n)
    acc = sparse.vstack([sparse.csr_matrix((np.r_[q2[:, k], q1[:, k]], (np.r_[pts, pts], np.r_[pts, P + pts])),
                                           shape=(P, 2 * P)) for k in range(7)])
    # da/ds on each interval as coefficients of (a_i, a_i+1); on the end intervals the cubic
    # start (stop): +a_1 / 3h (-a_P-2 / 3h) of the inner point only
    d_lo, d_hi = -1.0 / h, 1.0 / h
    d_lo[0], d_hi[0] = 0.0, 1.0 / (3 * h[0])
    d_lo[-1], d_hi[-1] = -1.0 / (3 * h[-1]), 0.0
    inner = iv.copy()
    inner[0], inner[-1] = 1, P - 2  # the point whose b and a stand for an end interval's rest end
    rows, cols, vals, at = [], [], [], []
    for end in (0, 1):
        p = iv + end
        rest = ((end == 0) & (iv == 0)) | ((end == 1) & (iv == n - 1))  # the point at rest
        for k in range(7):
            base = (end * 7 + k) * n
            cb = np.where(rest, 0.0, q3[:, k])
            ca = np.where(rest, 0.0, 3 * q2e[:, end, k])
            rows.append(np.r_[iv, iv, iv, iv] + base)
            cols.append(np.r_[p, P + p, P + iv, P + iv + 1])
            vals.append(np.r_[cb, ca, q1e[:, end, k] * d_lo, q1e[:, end, k] * d_hi])
            at.append(np.where(rest, inner, p))
    jerk = sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(14 * n, 2 * P))
    eq_r = np.r_[iv, iv, iv, iv]
    eq_c = np.r_[iv + 1, iv, P + iv, P + iv + 1]
    # trapezoid b_i+1 - b_i = h (a_i + a_i+1); the cubic start b_1 = 1.5 h a_1 and stop
    # b_P-2 = -1.5 h a_P-2 (b and a are 0 at rest)
    ca_lo, ca_hi = -h.copy(), -h.copy()
    ca_lo[0], ca_hi[0] = 0.0, -1.5 * h[0]
    ca_lo[-1], ca_hi[-1] = -1.5 * h[-1], 0.0
    eq = sparse.csr_matrix((np.r_[np.ones(n), -np.ones(n), ca_lo, ca_hi], (eq_r, eq_c)), shape=(n, 2 * P))
    return acc.tocsr(), jerk, np.concatenate(at), eq.tocsr()


def _model(h, acc, jerk, at, eq, A, J, cap):
    """The linear programme of one segment in HiGHS, without the round's data (the tangent
    rows' coefficients and bounds, the costs): variables [b, a, g] (P each), g_p the jerk's
    budget at point p per unit of J; rows [eq (n), acc (7P), b at the intervals' middles (n),
    jerk - J g (14n), jerk + J g (14n), tangent (P)]. Returns (solver, first tangent row)."""
    P = acc.shape[0] // 7
    n = eq.shape[0]
    budget = sparse.csr_matrix((J, (np.arange(len(at)), at)), shape=(len(at), P))
    none = sparse.csr_matrix((n, P))
    # b at each inner interval's middle, b_i + (3 a_i + a_i+1) h / 4 (b is quadratic there and
    # peaks inside where s_ddot changes sign), below the lower cap of its two points
    iv = np.arange(n)
    mid = sparse.csr_matrix((np.r_[np.ones(n), 0.75 * h, 0.25 * h], (np.r_[iv, iv, iv], np.r_[iv, P + iv, P + iv + 1])),
                            shape=(n, 3 * P))
    M = sparse.vstack([
        sparse.hstack([eq, none]), sparse.hstack([acc, sparse.csr_matrix((7 * P, P))]), mid,
        sparse.hstack([jerk, -budget]), sparse.hstack([jerk, budget]),
        sparse.hstack([sparse.identity(P), sparse.csr_matrix((P, P)), sparse.identity(P)]),  # b coefficients set per round
    ]).tocsc()
    inf = highspy.kHighsInf
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = 3 * P, M.shape[0]
    lp.col_cost_ = np.zeros(3 * P)
    lo_x, hi_x = np.full(3 * P, -inf), np.full(3 * P, inf)
    lo_x[:P], hi_x[:P] = 0.0, np.minimum(cap, 1e12)
    lo_x[[P, 2 * P - 1]] = hi_x[[P, 2 * P - 1]] = 0.0
    lp.col_lower_, lp.col_upper_ = lo_x, hi_x
    k = len(at)
    lp.row_lower_ = np.r_[np.zeros(n), -A, np.full(n, -inf), np.full(k, -inf), np.zeros(k), np.zeros(P)]
    top = np.minimum(np.minimum(cap[:-1], cap[1:]), 1e12)
    top[[0, -1]] = inf  # the end intervals' b = 1.5 a sigma is monotone
    lp.row_upper_ = np.r_[np.zeros(n), A, top, np.zeros(k), np.full(k, inf), np.zeros(P)]
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_ = M.indptr, M.indices, M.data
    solver = highspy.Highs()
    solver.setOptionValue("output_flag", False)
    solver.setOptionValue("parallel", "off")  # one thread: the same basis, bit for bit, every run
    solver.passModel(lp)
    return solver, 2 * n + 7 * P + 2 * k


def jerk_profile(h, q1, q2, q1e, q2e, q3, cap, lim, acc_share, jerk_share, scale=None, start=None):
    """The jerk-limited profile (b, a) of one segment at rest at both ends, or None when a
    linear programme fails.

    Parameters
    ----------
    h : (n,) grid steps in the segment's fraction; q1, q2 (P, 7), q1e, q2e (n, 2, 7), q3
        (n, 7) as :func:`_rows`.
    cap : (P,) upper bounds of b (the velocity and Cartesian caps; 0 at both ends).
    lim : :class:`planner.timing.config.RateLimits`; ``acc_share``, ``jerk_share`` the shares
        of its acceleration and jerk the profile may use.
    scale : (P,) or None, a factor (<= 1) of both at each point (the timing's repairs).
    start : (P,) or None, the profile to start the rounds from (an upper bound of the
        result, e.g. the velocity-and-acceleration profile); the caps if None.

    Each round is one linear programme: maximise the decrease of the time, ``-int ds /
    sqrt(b)`` linearised at the last profile, under the bounds of :func:`_rows`, with the
    jerk's ``|L| <= J / sqrt(b)`` replaced by its tangent at the last profile ``b_bar``:
    ``|L| <= J g``, ``g = 1.5 / sqrt(b_bar) - 0.5 b / b_bar^1.5``, which lies below the convex
    bound, so every round's profile keeps the true bound and the rounds converge from below
    (the convex-concave procedure). Only g's row, the bounds and the costs change from round
    to round, so HiGHS starts each round from the last one's basis.

    Returns (b (P,), a (P,)).
    """
    P = len(q1)
    scale = np.ones(P) if scale is None else np.asarray(scale, float)
    acc, jerk, at, eq = _rows(h, q1, q2, q1e, q2e, q3)
    A = np.repeat(acc_share * lim.a, P) * np.tile(scale, 7)
    J = np.tile(np.repeat(jerk_share * lim.j, len(h)), 2) * scale[at]  # rows: end, joint, interval
    span = np.r_[0.5 * h, 0] + np.r_[0, 0.5 * h]  # each point's share of s (trapezoid)
    b_bar = np.minimum(cap if start is None else start, 1e12)
    local = LOCAL_FLOOR * b_bar
    local[[0, -1]] = np.inf  # (at the rests, where b is 0, the floor of the peak)
    rows = (h, acc, jerk, at, eq, A, J, cap)
    out = _rounds(rows, span, b_bar, local)
    if out is None and np.any(local < REF_FLOOR * float(b_bar.max())):
        # where the local floor makes the tangent rows' coefficients too large for HiGHS (up to
        # 4e10 on near-singular line 49 of benchmarks/planner.py: "infeasible" at once, where
        # the zero profile is feasible), the rounds with the floor of the peak alone
        out = _rounds(rows, span, b_bar, np.full(P, np.inf))
    return out


def _rounds(rows, span, b_bar, local):
    """The rounds of :func:`jerk_profile` from the profile ``b_bar`` (P,), the tangent taken at
    no less than the lesser of ``REF_FLOOR`` of the peak and ``local`` (P,); (b, a) or None."""
    P = len(b_bar)
    solver, first = _model(*rows)
    tangent_rows = np.arange(first, first + P, dtype=np.int32)
    b_cols = np.arange(P, dtype=np.int32)
    out = None
    for _ in range(ROUNDS):
        peak = max(float(b_bar.max()), 1e-12)
        ref = np.maximum(b_bar, np.maximum(np.minimum(REF_FLOOR * peak, local), PEAK_FLOOR * peak))
        w = np.zeros(P)  # dT/db = -0.5 b^-1.5 per unit of s (b is 0 at both ends)
        w[1:-1] = -span[1:-1] * ref[1:-1] ** -1.5
        solver.changeColsCost(P, b_cols, w / np.max(np.abs(w)))
        for p, v in enumerate((0.5 / ref**1.5).tolist()):
            solver.changeCoeff(first + p, p, v)
        g0 = 1.5 / np.sqrt(ref)
        solver.changeRowsBounds(P, tangent_rows, g0, g0)
        solver.run()
        if solver.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            return out
        # the next rounds start from this basis: primal simplex, no presolve (which would drop it)
        solver.setOptionValue("presolve", "off")
        solver.setOptionValue("simplex_strategy", 4)
        x = np.asarray(solver.getSolution().col_value)
        b = np.maximum(x[:P], 0.0)
        out = (b, x[P : 2 * P])
        change = float(np.max(np.abs(b - b_bar))) / max(float(b.max()), 1e-12)
        b_bar = b
        if change < CONVERGED:
            break
    return out


def jerk_time_law(h, b, a, dt):
    """The time law of a profile, sampled.

    Parameters
    ----------
    h : (n,) steps of the segment's fraction between the profile's points (they sum to 1).
    b, a : (n + 1,) s_dot^2 and s_ddot at the points (1/s^2), 0 at both ends
        (:func:`jerk_profile`).
    dt : sample period, seconds.

    Returns the samples (T,) of the fraction every ``dt`` from 0 to 1 (at rest at both ends,
    non-decreasing), the time stretched by less than one sample to a whole number of them;
    None if the profile stops inside the segment (b <= 0 at an inner point).
    """
    P = len(b)
    s = np.r_[0.0, np.cumsum(h)]
    v = np.sqrt(b)
    slope = np.diff(a) / h  # da/ds on each interval
    sig = h[:, None] * _GL_X  # (n, m) nodes
    bb = b[:-1, None] + 2 * a[:-1, None] * sig + slope[:, None] * sig * sig
    if np.any(bb[1:-1] <= 0) or np.any(v[1:-1] <= 0):
        return None
    dts = h * np.sum(_GL_W / np.sqrt(np.maximum(bb, 1e-300)), axis=1)
    dts[0], dts[-1] = 3 * h[0] / v[1], 3 * h[-1] / v[P - 2]  # s = c t^3 from (to) rest
    t = np.r_[0.0, np.cumsum(dts)]
    n0 = max(math.ceil(t[-1] / dt - 1e-9), 1)
    k = t[-1] / (n0 * dt)  # <= 1: the law slowed to whole samples
    t = t / k
    vel, accel = v * k, a * k * k
    tau = np.arange(n0 + 1) * dt
    i = np.clip(np.searchsorted(t, tau, side="right") - 1, 0, P - 2)
    T = t[i + 1] - t[i]
    x = (tau - t[i]) / T
    # quintic Hermite in x on [0, 1] through (s, s_dot T, s_ddot T^2) at both ends
    p0, v0, a0 = s[i], vel[i] * T, accel[i] * T * T
    p1, v1, a1 = s[i + 1], vel[i + 1] * T, accel[i + 1] * T * T
    x2, x3 = x * x, x * x * x
    h0 = 1 - 10 * x3 + 15 * x3 * x - 6 * x3 * x2
    h1 = x - 6 * x3 + 8 * x3 * x - 3 * x3 * x2
    h2 = 0.5 * x2 - 1.5 * x3 + 1.5 * x3 * x - 0.5 * x3 * x2
    h5 = 10 * x3 - 15 * x3 * x + 6 * x3 * x2
    h4 = -4 * x3 + 7 * x3 * x - 3 * x3 * x2
    h3 = 0.5 * x3 - x3 * x + 0.5 * x3 * x2
    z = p0 * h0 + v0 * h1 + a0 * h2 + a1 * h3 + v1 * h4 + p1 * h5
    z[0], z[-1] = 0.0, 1.0
    return np.minimum(np.maximum.accumulate(z), 1.0)


def _profile_grid(n):
    """The intervals of a segment's profile on its n grid intervals: those next to the ends
    cut into END_PARTS equal parts. Returns the grid interval (m,) of each (0 .. n - 1), its
    fractions there at its start and its end (m,) each, and the grid point (m + 1,) whose
    caps each point takes (for a cut, its interval's nearer inner end)."""
    parts = np.ones(n, dtype=np.int64)
    k = min(len(END_PARTS), n // 2)
    parts[:k], parts[n - k :] = END_PARTS[:k], END_PARTS[:k][::-1]
    interval = np.repeat(np.arange(n), parts)
    j = np.arange(len(interval)) - np.repeat(np.r_[0, np.cumsum(parts)[:-1]], parts)  # the part's number
    f0, f1 = j / parts[interval], (j + 1) / parts[interval]
    own = np.where(interval < n / 2, interval + 1, interval)
    source = np.r_[0, np.where(j[1:] > 0, own[1:], interval[1:]), n]
    return interval, f0, f1, source


def segment_jerk_law(grid, rows, cap, scale, lim, cfg, dt):
    """Samples (T,) of one segment's fraction every ``dt`` from 0 to 1 at rest, by its
    jerk-limited profile, or None (a programme failed, or the profile stops inside).

    Parameters
    ----------
    grid : :class:`planner.timing.grid.PathGrid`; ``rows`` (P,) the segment's grid points.
    cap : (P,) caps of b at those points (velocity, Cartesian, repairs; 0 at both ends).
    scale : (P,) share of the acceleration and jerk usable there (the repairs).
    lim : :class:`planner.timing.config.RateLimits`; cfg : :class:`planner.timing.TimingConfig`.
    """
    interval, f0, f1, source = _profile_grid(len(rows) - 1)
    iv = rows[:-1][interval]
    q1a, q2a, q3 = grid.on_interval(iv, f0)
    q1b, q2b = grid.on_interval(iv, f1, orders=2)
    q1 = np.r_[q1a[:1], 0.5 * (q1b[:-1] + q1a[1:]), q1b[-1:]]  # at the points: both sides' mean
    q2 = np.r_[q2a[:1], 0.5 * (q2b[:-1] + q2a[1:]), q2b[-1:]]
    h = (f1 - f0) * grid.h[iv]
    share, scale = cfg.jerk_profile_share, scale[source]
    with np.errstate(divide="ignore"):
        v_cap = np.min((cfg.velocity_share * lim.v / np.abs(q1)) ** 2, axis=1)
    cap = np.minimum(cap[source], v_cap)
    cap[0] = cap[-1] = 0.0
    start = forward_backward(h, np.minimum(cap, scale * acceleration_cap(q1, q2, share * lim.a)),
                             PhasePlane(q1, q2, share * lim.a, scale))
    profile = jerk_profile(h, q1, q2, np.stack((q1a, q1b), 1), np.stack((q2a, q2b), 1), q3, cap, lim, share, share,
                           scale, start)
    return None if profile is None else jerk_time_law(h, *profile, dt)
