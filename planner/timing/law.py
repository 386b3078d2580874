"""The time law of the path parameter on the grid: speed profile, plateaus, jerk filter and
local repairs (steps 4-7 of :mod:`planner.timing.parameterize`).

:class:`TimeLaw` owns the state these steps share and change round after round: the
profile ``x = s_dot^2`` on the grid points, the caps' local factors from the repairs, the
plateau caps, the filter widths, and the filtered samples of every segment. Each method
changes only its own object's state; segments are timed rest to rest, so a round redoes only
the segments whose caps changed. Units: seconds; s is dimensionless (stretch index +
fraction), x in 1/s^2.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import TimingError
from .config import RateLimits, TimingConfig
from .grid import PathGrid
from .jerk_filter import filter_segment
from .jerk_profile import segment_jerk_law
from .speed_profile import PhasePlane, acceleration_cap, forward_backward

__all__ = ["TimeLaw", "base_caps"]

#: Largest x = s_dot^2 a cap may allow (1/s^2).
X_CEILING = 1e12
#: Grid points per coarse-profile point (where the jerk line's tangent is taken).
COARSE_EVERY = 4
#: The jerk line's tangent is taken at no less than this share of the coarse profile's highest
#: x (a guard against x = 0 alone). It was 1e-3 until 2026-12-25: near a singular start the
#: joints turn fast per unit of s and the path speed there stays about 1e-6 of the path's
#: highest; a tangent taken a thousand times too high bounds s_ddot far below what the jerk
#: allows. Three near-singular lines of benchmarks/planner.py were timed 29.1, 35.0 and 9.4 s
#: (7.6, 10.5 and 5.0 s now; TOPP-RA without the jerk 3.2, 4.0 and 1.7 s; benchmarks/HISTORY.md).
XG_FLOOR = 1e-12


def _window_min(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """min(x[lo[k] : hi[k] + 1]) for every k (lo <= hi), by a sparse table of minima over
    runs of 2^level points."""
    table = [x]
    while 2 ** len(table) <= len(x):
        prev, half = table[-1], 2 ** (len(table) - 1)
        table.append(np.minimum(prev[:-half], prev[half:]))
    level = np.floor(np.log2(hi - lo + 1)).astype(np.int64)
    out = np.empty(len(lo))
    for lv in np.unique(level).tolist():
        m = level == lv
        out[m] = np.minimum(table[lv][lo[m]], table[lv][hi[m] - 2**lv + 1])
    return out


def _eroded(cap: np.ndarray, grid: PathGrid, position: np.ndarray, reach: float) -> np.ndarray:
    """cap (P,) replaced by its least value within ``reach`` metres of TCP travel
    (``position`` (P,) metres along the path) inside each segment."""
    out = cap.copy()
    for w in range(len(grid.count)):
        sl = slice(grid.start[w], grid.start[w] + grid.count[w])
        a = position[sl]
        lo = np.searchsorted(a, a - reach, side="left")
        hi = np.searchsorted(a, a + reach, side="right") - 1
        out[sl] = _window_min(cap[sl], lo, np.maximum(hi, lo))
    return out


def base_caps(grid: PathGrid, lim: RateLimits, cfg: TimingConfig, cartesian_speed, tcp_rate, reach=0.0,
              jerk=True) -> np.ndarray:
    """(P,) caps of x = s_dot^2 that do not depend on the repairs: the velocity share, the
    ``q3 s_dot^3`` share of the jerk (if ``jerk``), the Cartesian speed (m/s; ``tcp_rate`` (P,)
    the TCP's metres per unit of s at the grid points) and rest at both segment ends.

    The Cartesian cap is eroded over ``reach`` seconds at that speed (the least cap within
    that much TCP travel, both ways): the jerk filter averages the path speed over half its
    width on each side, and an average of speeds each below every cap within its reach stays
    below the cap where it lands, so a cap that rises (on a blend, where the TCP moves slower
    per unit of s) is not overshot on its flanks."""
    with np.errstate(divide="ignore", invalid="ignore"):
        cap = np.min((cfg.velocity_share * lim.v / np.abs(grid.q1)) ** 2, axis=1)
        if jerk:
            cap = np.minimum(cap, np.min((cfg.jerk_cap_share * lim.j / np.abs(grid.q3)) ** (2.0 / 3.0), axis=1))
    if cartesian_speed is not None:
        L = tcp_rate
        with np.errstate(divide="ignore"):
            cart = np.minimum(np.where(L > 0, (cartesian_speed / L) ** 2, np.inf), X_CEILING)
        if reach > 0:
            position = np.concatenate(([0.0], np.cumsum(0.5 * (L[1:] + L[:-1]) * np.diff(grid.s))))
            cart = _eroded(cart, grid, position, reach * cartesian_speed)
        cap = np.minimum(cap, cart)
    cap = np.minimum(cap, X_CEILING)
    cap[grid.start] = 0.0
    cap[grid.start + grid.count - 1] = 0.0
    return cap


def _peaks(x):
    """Indices of the strict local maxima of x (P,) inside it (x rising into the point and
    falling after it; flat runs are cruises already and are not peaks)."""
    dx = np.diff(x)
    return np.flatnonzero((dx[:-1] > 1e-12 * x[1:-1]) & (dx[1:] < -1e-12 * x[1:-1])) + 1


def _dip(i0, i1, first, last, f):
    """(lo, hi, dip): a raised cosine equal to f on points i0..i1, rising back to 1 over as
    many points again on each side, within first..last (the lowered caps keep a continuous
    slope, so they add no steps to the path acceleration)."""
    width = max(i1 - i0, 4)
    lo, hi = max(i0 - width, first), min(i1 + width, last)
    idx = np.arange(lo, hi + 1)
    dist = np.maximum(np.maximum(i0 - idx, idx - i1), 0) / width
    return lo, hi, 1.0 - (1.0 - f) * 0.5 * (1.0 + np.cos(np.pi * np.minimum(dist, 1.0)))


def _lower(factor, span, f):
    """Lower ``factor`` (a local array of the caller) to the dip of ``span`` and f."""
    lo, hi, dip = _dip(*span, f)
    factor[lo : hi + 1] = np.minimum(factor[lo : hi + 1], dip)


class TimeLaw:
    """The time law of one joint path's grid under limits ``lim`` sampled every ``dt``.

    State (P = grid points): ``x`` (P,) the profile; ``cap_mult``, ``acc_scale`` (P,) the
    repairs' factors of the speed cap and of the usable acceleration; ``plateau_cap`` (P,);
    ``floor`` (P,) the shortest filter width allowed per point (a repaired stretch keeps its
    filter, so repairs do not undo each other); ``pieces[w]`` the filtered samples of s from w
    to w + 1 at rest and ``widest[w]`` their longest filter width; ``x_first`` the coarse
    profile where the jerk line's tangent is taken; ``jerk_law[w]`` True where segment w is
    timed by the jerk-limited profile instead of the filter (:meth:`choose_jerk_profiles`).
    """

    def __init__(self, grid: PathGrid, base_cap, plain_cap, lim: RateLimits, dt: float, n_min: int, cfg: TimingConfig):
        """Set up the state for ``grid`` with the caps ``base_cap`` (:func:`base_caps`) and
        ``plain_cap``, the same without the jerk's share and erosion, for the jerk-limited
        profile."""
        P, n_seg = len(grid.s), len(grid.count)
        self.grid, self.base_cap, self.lim, self.dt, self.n_min, self.cfg = grid, base_cap, lim, dt, n_min, cfg
        self.plain_cap = plain_cap
        self.jerk_law = np.zeros(n_seg, dtype=bool)
        self.acc_cap = acceleration_cap(grid.q1, grid.q2, cfg.acceleration_share * lim.a)
        self.cap_mult, self.acc_scale = np.ones(P), np.ones(P)
        self.plateau_cap = np.full(P, np.inf)
        self.floor = np.zeros(P, dtype=np.int64)
        self.pieces, self.widest = [None] * n_seg, np.full(n_seg, n_min)
        self.x = np.full(P, np.inf)
        self.x_first = self._coarse_profile()

    # --- the speed profile (step 4) ------------------------------------------------
    def rows(self, segments) -> np.ndarray:
        """Grid point indices (concatenated) of the segments."""
        g = self.grid
        return np.concatenate([np.arange(g.start[w], g.start[w] + g.count[w]) for w in segments])

    def profile(self, rows) -> None:
        """The speed profile on the grid points ``rows`` (whole segments) into ``x``; the
        previous x there is the first guess of the active lines. The ``3 q2 s_dot u`` share of
        the jerk bounds u too: ``|u| <= C / sqrt(x)``, by its tangent at ``x_first``, which lies
        below the convex bound everywhere (it never allows more) and is exact there; a fixed
        tangent keeps the rounds from undoing each other's repairs."""
        g, lim, cfg = self.grid, self.lim, self.cfg
        q1, q2 = g.q1[rows], g.q2[rows]
        with np.errstate(divide="ignore"):
            C = np.min(cfg.jerk_q2_share * lim.j / (3 * np.abs(q2)), axis=1)
        C = np.minimum(C, X_CEILING) * self.acc_scale[rows]  # the repairs lower it with the rest of u
        xg = self.x_first[rows]
        xg = np.maximum(xg, XG_FLOOR * float(np.max(xg)))  # (only where it is 0: see XG_FLOOR)
        xg[1:-1] = np.maximum(np.maximum(xg[:-2], xg[2:]), xg[1:-1])  # both points of each interval
        xg[0], xg[-1] = max(xg[0], xg[1]), max(xg[-1], xg[-2])
        u_line = (1.5 * C / np.sqrt(xg), -0.5 * C / xg**1.5)
        plane = PhasePlane(q1, q2, cfg.acceleration_share * lim.a, self.acc_scale[rows], u_line)
        # the acceleration cap scales with the usable acceleration (every line's room does)
        cap = np.minimum(self.base_cap[rows], cfg.acceleration_cap_share * self.acc_scale[rows] * self.acc_cap[rows])
        cap = np.minimum(cap * self.cap_mult[rows], self.plateau_cap[rows])
        self.x[rows] = forward_backward(g.h[rows[:-1]], cap, plane, self.x[rows])

    def _coarse_profile(self) -> np.ndarray:
        """The profile (P,) without the jerk line on every COARSE_EVERY-th grid point of each
        segment (and its ends), interpolated linearly (the tangent needs the speeds only roughly)."""
        g, lim = self.grid, self.lim
        keep = np.zeros(len(g.s), dtype=bool)
        for w in range(len(g.count)):
            lo, n = int(g.start[w]), int(g.count[w])
            keep[lo : lo + n : COARSE_EVERY] = True
            keep[lo + n - 1] = True
        rows = np.flatnonzero(keep)
        h = np.diff(g.s[rows])
        h[g.seg[rows][1:] != g.seg[rows][:-1]] = 0.0
        cap = np.minimum(self.base_cap[rows], self.cfg.acceleration_cap_share * self.acc_cap[rows])
        xc = forward_backward(h, cap, PhasePlane(g.q1[rows], g.q2[rows], lim.a), cap)
        x = np.empty(len(g.s))
        for w in range(len(g.count)):
            sl = slice(g.start[w], g.start[w] + g.count[w])
            mine = g.seg[rows] == w
            x[sl] = np.interp(g.s[sl], g.s[rows][mine], xc[mine])
        return x

    # --- the filtered time law (step 6) -------------------------------------------
    def filter_segments(self, segments, want_plateaus: bool = False) -> list:
        """Filtered s samples of the ``segments`` from the profile into ``pieces`` and
        ``widest``, raising ``floor`` to the widths used. Returns (if ``want_plateaus``) the
        plateaus the profile should get: (s, seconds) for each cruise too short to join its
        pieces and, in a segment that needs a longer filter than ``n_min``, for each peak."""
        v = np.sqrt(self.x)
        budget = self.cfg.jerk_filter_share * self.lim.j * self.dt
        wanted = []
        for w in np.asarray(segments).tolist():
            if self.jerk_law[w]:
                self.jerk_law[w] = self._jerk_one(w)
                if self.jerk_law[w]:
                    continue
            wanted += self._filter_one(w, v, budget, want_plateaus)
        return wanted

    # --- the jerk-limited profile (:mod:`planner.timing.jerk_profile`) ------------------
    def choose_jerk_profiles(self) -> None:
        """On a grid of at most ``cfg.jerk_profile_points`` points, time every segment by the
        jerk-limited profile too, and keep it (``jerk_law``) where it is shorter than the
        filtered law in ``pieces``. (Its linear programmes grow faster than the grid, so a
        longer path keeps the filter alone and its cost stays linear in the samples.)"""
        if len(self.grid.s) > self.cfg.jerk_profile_points:
            return
        for w in range(len(self.grid.count)):
            filtered = self.pieces[w]
            if self._jerk_one(w) and len(self.pieces[w]) < len(filtered):
                self.jerk_law[w] = True
            else:
                self.pieces[w] = filtered

    def _jerk_one(self, w) -> bool:
        """Segment w's samples from its jerk-limited profile under the caps and the usable
        acceleration as repaired so far, into ``pieces``; False (nothing changed) if a linear
        programme fails or the law would stop inside the segment or last too long."""
        rows = self.rows([w])
        z = segment_jerk_law(self.grid, rows, self.plain_cap[rows] * self.cap_mult[rows], self.acc_scale[rows],
                             self.lim, self.cfg, self.dt)
        if z is None or (len(z) - 1) * self.dt > self.cfg.max_segment_duration:
            return False
        self.pieces[w] = w + z
        return True

    def _profile_samples(self, w, v):
        """The profile's time law of segment w sampled every dt: (s0, v0, u, i) per sample,
        with i the grid interval (relative to the segment) of each sample."""
        g, dt = self.grid, self.dt
        sl = slice(g.start[w], g.start[w] + g.count[w])
        sv, vv, xv = g.s[sl] - w, v[sl], self.x[sl]
        hv = np.diff(sv)
        with np.errstate(divide="ignore"):
            dts = 2 * hv / (vv[:-1] + vv[1:])
        if not np.all(np.isfinite(dts)):
            k = int(np.flatnonzero(~np.isfinite(dts))[0])
            raise TimingError(
                f"the joint path cannot be timed within the rate limits: the path speed drops to zero "
                f"inside segment {w} (s = {w + sv[k]:.4f})", kind="speed", s=float(w + sv[k]), segment=w,
            )
        t = np.concatenate(([0.0], np.cumsum(dts)))
        if t[-1] > self.cfg.max_segment_duration:
            k = int(np.argmax(dts))
            raise TimingError(
                f"the joint path cannot be timed within the rate limits: segment {w} would take "
                f"{t[-1]:.3g} s (longer than {self.cfg.max_segment_duration:.0f} s); the path speed nearly stops "
                f"near s = {w + sv[k]:.4f} (a singularity or a kink in the joint path)",
                kind="duration", s=float(w + sv[k]), segment=w,
            )
        n0 = max(math.ceil(t[-1] / dt - 1e-9), 1)
        tau = np.arange(n0 + 1) * (t[-1] / n0)  # the profile's own time, stretched to whole samples
        i = np.clip(np.searchsorted(t, tau, side="right") - 1, 0, len(sv) - 2)
        d = tau - t[i]
        u = (xv[i + 1] - xv[i]) / (2 * hv[i])
        s0 = np.minimum(sv[i] + vv[i] * d + 0.5 * u * d * d, sv[i + 1])
        s0[-1] = 1.0
        return s0, np.maximum(vv[i] + u * d, 0.0), u, i

    def _filter_one(self, w, v, budget, want_plateaus):
        """Filter segment w (see :meth:`filter_segments`); the plateaus it wants."""
        g = self.grid
        s0, v0, u, i = self._profile_samples(w, v)
        g1, g2 = g.at(w + s0, np.full(len(s0), w), orders=2)
        acc = g2 * (v0 * v0)[:, None] + g1 * u[:, None]
        xv = self.x[g.start[w] : g.start[w] + g.count[w]]
        level = np.abs(xv[1:] - xv[:-1]) <= 1e-12 * xv[:-1]
        flat = level[i] & (xv[i] > 0)
        at_grid = g.start[w] + i
        z, used, short = filter_segment(s0, acc, flat, np.maximum(self.floor[at_grid], self.n_min), budget)
        np.maximum.at(self.floor, at_grid, used)
        n = int(used.max())
        self.widest[w] = n
        self.pieces[w] = w + z
        if not want_plateaus:
            return []
        wanted = [(w + float(s0[k]), need * self.dt) for k, need in short]
        if n > self.n_min:
            sv = g.s[g.start[w] : g.start[w] + g.count[w]] - w
            wanted += [(w + float(sv[k]), (2 * (self.n_min // 2) + 4) * self.dt) for k in _peaks(xv)]
        return wanted

    def duration(self) -> float:
        """Seconds of the joined pieces."""
        return (sum(len(p) for p in self.pieces) - 1) * self.dt

    # --- plateaus (step 5) -----------------------------------------------------------
    def add_plateaus(self, wanted) -> np.ndarray:
        """Cut a cruise into the profile for each (s, seconds) in ``wanted``: cap x at the
        highest level x_c at which the part of the profile around s above x_c lasts that long
        at speed sqrt(x_c) (at a peak, the top of the peak; in a valley or on a slope, an
        interval of that length around s at the level of s), in ``plateau_cap``.

        At a peak the profile switches from accelerating to braking, and the time-optimal
        jerk-limited motion of one joint cruises there for about one filter length (a
        bang-bang speed with a plateau, filtered); a cruise is also where
        :func:`planner.timing.jerk_filter.filter_segment` can change the filter width for
        free. Returns the segments touched (sorted array)."""
        touched = set()
        for s, duration in wanted:
            w = min(int(s), len(self.grid.count) - 1)
            if self._add_plateau(w, s, duration):
                touched.add(w)
        return np.array(sorted(touched), dtype=np.int64)

    def _add_plateau(self, w, s, duration) -> bool:
        """One plateau of :meth:`add_plateaus` in segment w; False if none is cut."""
        g, x = self.grid, self.x
        lo, hi = int(g.start[w]) + 1, int(g.start[w] + g.count[w]) - 2
        if hi - lo < 2:
            return False
        xs, ss = x[lo : hi + 1], g.s[lo : hi + 1]
        c = int(np.clip(np.searchsorted(ss, s), 0, len(xs) - 1))
        top = level = float(xs[c])
        if not top > 0:
            return False
        while level >= self.cfg.plateau_lowest * top:  # lower the level until the part above it lasts long enough
            above = xs >= level
            a = c - int(np.argmin(above[c::-1])) + 1 if not above[: c + 1].all() else 0
            b = c + int(np.argmin(above[c:])) - 1 if not above[c:].all() else len(xs) - 1
            width = duration * math.sqrt(level)
            if ss[b] - ss[a] >= width:
                break
            level *= 0.98
        else:
            return False  # a plateau that low would cost more than a longer filter: none
        # keep only the width needed, centred on s where the part above the level allows it
        a2 = max(a, int(np.searchsorted(ss, ss[c] - width / 2)) - 1)
        b2 = min(b, int(np.searchsorted(ss, ss[c] + width / 2)) + 1)
        if ss[b2] - ss[a2] < width:
            if a2 == a:
                b2 = min(b, int(np.searchsorted(ss, ss[a2] + width)) + 1)
            else:
                a2 = max(a, int(np.searchsorted(ss, ss[b2] - width)) - 1)
        self.plateau_cap[lo + a2 : lo + b2 + 1] = np.minimum(self.plateau_cap[lo + a2 : lo + b2 + 1], level)
        return True

    # --- local repairs (step 7) --------------------------------------------------------
    def repair(self, s, seg, ratios, target) -> np.ndarray:
        """Lower the caps and the usable acceleration around every run of samples whose ratio
        is above ``target``. ratios: (rv, ra, rj), sample k of kind d covers samples k .. k + d.
        Returns the segments whose caps were lowered (sorted array; empty if none was above)."""
        g, cfg = self.grid, self.cfg
        n_filter = int(self.widest.max())
        f_cap, f_acc = np.ones(len(g.s)), np.ones(len(g.s))
        for d, r in enumerate(ratios, start=1):
            over = np.flatnonzero(r > target)
            if not len(over):
                continue
            breaks = np.flatnonzero(np.diff(over) > 1)
            starts, ends = over[np.r_[0, breaks + 1]], over[np.r_[breaks, len(over) - 1]]
            for k0, k1 in zip(starts.tolist(), ends.tolist()):
                f = (cfg.repair_overshoot if d < 3 else cfg.jerk_repair_overshoot) * target / float(r[k0 : k1 + 1].max())
                a0, a1 = max(k0 - n_filter // 2, 0), min(k1 + d + n_filter // 2, len(s) - 1)
                for w in np.unique(seg[a0 : a1 + 1]).tolist():
                    lo_s = max(float(s[a0]), w) if seg[a0] == w else float(w)
                    hi_s = min(float(s[a1]), w + 1) if seg[a1] == w else float(w + 1)
                    i = g.locate(np.array([lo_s, hi_s]), np.array([w, w]))[0]
                    span = (int(i[0]), int(i[1]) + 1, int(g.start[w]), int(g.start[w] + g.count[w] - 1))
                    if d == 1:  # velocity: x scales with the square
                        _lower(f_cap, span, f * f)
                    elif d == 2:  # acceleration: both terms scale with x and u
                        _lower(f_cap, span, f)
                        _lower(f_acc, span, f)
                    else:  # jerk: q3 x^1.5 and the ramps of the acceleration
                        _lower(f_cap, span, f ** (2.0 / 3.0))
                        _lower(f_acc, span, f)
        self.cap_mult *= f_cap
        self.acc_scale *= f_acc
        return np.unique(g.seg[(f_cap < 1) | (f_acc < 1)])  # a ratio above target lowers some point
