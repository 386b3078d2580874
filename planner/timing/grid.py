"""q(s) of a joint path and its derivatives on a grid of the path parameter, for the timing.

Owns :class:`PathGrid`: the grid points of every segment (the path's samples, the knots of the
arm-angle spline, subdivided) and, on each grid interval, the cubic through q(s) at four
points (IK at the ends and at two inner points). From the cubics it gives dq/ds, d2q/ds2 and
d3q/ds3 anywhere (:meth:`PathGrid.at`), which the speed profile's bounds and the timing's
predicted rates use.

The timing's *segments* are the path's stretches, from one stop (where the motion rests) to
the next (:class:`planner.CartesianPath`): segment w is s in [w, w + 1].

Units: s is the path parameter (stretch index + fraction); q in radians, so q1 = dq/ds is
rad per unit of s, q2 rad per unit squared, q3 rad per unit cubed.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["PathGrid"]

#: Interior points of a grid interval at which q(s) is evaluated for its cubic (fractions).
_INNER = (1.0 / 3.0, 2.0 / 3.0)
#: Maps q at fractions 0, 1/3, 2/3, 1 of an interval to the coefficients of its cubic in the
#: fraction (constant, linear, quadratic, cubic).
#: The most knot intervals a segment's grid takes from the path's samples.
MAX_KNOT_INTERVALS = 512
_CUBIC_FIT = np.linalg.inv(np.vander(np.array([0.0, *_INNER, 1.0]), 4, increasing=True))


def _segment_points(knots_s, w, subdivisions, min_intervals, most) -> np.ndarray:
    """Grid points of segment w (s from w to w + 1): the knots ``knots_s`` inside it (every
    k-th when there are ``most`` or more), each knot interval cut into ``subdivisions`` parts
    (more where the segment has fewer than ``min_intervals``)."""
    inside = knots_s[(knots_s > w + 1e-12) & (knots_s < w + 1 - 1e-12)]
    if len(inside) >= most:  # a densely sampled segment: every k-th knot
        inside = inside[math.ceil(len(inside) / most) - 1 :: math.ceil(len(inside) / most)]
    knots = np.concatenate(([w], inside, [w + 1.0]))
    m = max(subdivisions, math.ceil(min_intervals / (len(knots) - 1)))
    frac = np.arange(m) / m
    pts = (knots[:-1, None] + np.diff(knots)[:, None] * frac).ravel()
    return np.concatenate((pts, [w + 1.0]))


class PathGrid:
    """Grid points of all segments (P,), the two copies of a waypoint kept apart, and q(s) as
    one cubic per grid interval.

    The grid points of segment w are the path's samples in it (the knots of the arm-angle
    spline), each knot interval cut into ``subdivisions`` equal parts (more where the segment
    has fewer than ``min_intervals`` of them); a segment sampled more densely than
    ``max_intervals`` knot intervals keeps every k-th knot only, so that the grid, and with it
    the timing, does not depend on how finely the user sampled the path (derivatives from
    cubics over tiny intervals also lose precision, as rounding / h^3). On each grid interval q(s) is the cubic
    through q at its ends and at two inner points (IK there too): inside a knot interval the
    arm angle is one cubic, so q is smooth and its third derivative nearly constant, while at
    the knots the spline's third derivative jumps; fitting per interval keeps those jumps
    (finite differences across the knots would smear them, and the jerk with them).

    ``s`` (P,); ``q1 q2`` (P, 7) dq/ds and d2q/ds2 at the points (mean of both sides), ``q3``
    (P, 7) the larger third derivative of both sides; ``start[w]``, ``count[w]`` the points of
    segment w; ``h`` (P-1,) steps (0 across a waypoint); :meth:`at` the derivatives anywhere."""

    def __init__(self, arm, joint_path, subdivisions=1, min_intervals=64, max_intervals=MAX_KNOT_INTERVALS):
        cart = joint_path.cartesian
        n_seg = cart.n_stretches
        # the timing's segments are the path's stretches (rest to rest); a stretch of several
        # waypoint segments may keep max_intervals knot intervals per waypoint segment
        per_stretch = cart.stretch_segments
        self.first_waypoint = np.concatenate(([0], np.cumsum(per_stretch)))[:-1]  # (K,) where each starts
        parts = [_segment_points(joint_path.s, w, subdivisions, min_intervals, max_intervals * int(per_stretch[w]))
                 for w in range(n_seg)]
        counts = [len(p) for p in parts]
        self.s = np.concatenate(parts)
        self.count = np.array(counts)
        self.start = np.concatenate(([0], np.cumsum(self.count)[:-1]))
        self.seg = np.repeat(np.arange(n_seg), self.count)
        self.h = np.diff(self.s)
        self.h[self.start[1:] - 1] = 0.0
        inner = self.s[:-1, None] + self.h[:, None] * np.array(_INNER)  # (P-1, 2)
        q_all = joint_path.configuration_at(arm, np.concatenate((self.s, inner.ravel())))
        q = q_all[: len(self.s)]
        q_in = q_all[len(self.s) :].reshape(len(self.h), len(_INNER), 7)
        values = np.concatenate((q[:-1, None], q_in, q[1:, None]), axis=1)  # (P-1, 4, 7)
        # (P-1, 4, 7) coefficients in the fraction: one 4x4 product for all intervals and joints
        self.coef = np.moveaxis((_CUBIC_FIT @ np.moveaxis(values, 1, 0).reshape(4, -1)).reshape(4, -1, 7), 0, 1)
        cross = self.h == 0
        self.coef[cross] = 0.0
        hh = np.where(cross, 1.0, self.h)[:, None]
        self.inv_h = 1.0 / hh[:, 0]
        c1, c2, c3 = self.coef[:, 1], self.coef[:, 2], self.coef[:, 3]
        # derivative polynomials in the fraction f, per interval (contiguous for :meth:`at`):
        # q1 = c1' + f (c2' + f c3'), q2 = d2 + f e2, q3 = d3
        ih = self.inv_h[:, None]
        self.c1, self.c2, self.c3 = c1 * ih, 2 * c2 * ih, 3 * c3 * ih
        self.d2, self.e2 = 2 * c2 * ih**2, 6 * c3 * ih**2
        self.d3 = 6 * c3 * ih**3
        # one-sided derivatives at both ends of every interval (fraction 0 and 1)
        left = (c1 / hh, 2 * c2 / hh**2, 6 * c3 / hh**3)
        right = ((c1 + 2 * c2 + 3 * c3) / hh, (2 * c2 + 6 * c3) / hh**2, 6 * c3 / hh**3)
        P = len(self.s)
        first = np.zeros(P, dtype=bool)
        first[self.start] = True
        last = np.zeros(P, dtype=bool)
        last[self.start + self.count - 1] = True
        derivs = []
        for k in range(3):
            from_right = np.zeros((P, 7))  # the interval starting at the point
            from_left = np.zeros((P, 7))  # the interval ending at the point
            from_right[:-1] = left[k]
            from_left[1:] = right[k]
            from_right[last] = from_left[last]
            from_left[first] = from_right[first]
            if k < 2:
                derivs.append(0.5 * (from_left + from_right))
            else:
                derivs.append(np.where(np.abs(from_left) > np.abs(from_right), from_left, from_right))
        self.q1, self.q2, self.q3 = derivs

    def locate(self, s, seg) -> tuple:
        """Interval index i (...,) and fraction f of s in segment seg."""
        lo = self.start[seg]
        hi = lo + self.count[seg] - 2
        i = np.minimum(np.maximum(np.searchsorted(self.s, s, side="right") - 1, lo), hi)
        f = (s - self.s[i]) * self.inv_h[i]
        return i, np.minimum(np.maximum(f, 0.0), 1.0)

    def at(self, s, seg, orders=3) -> tuple:
        """The first ``orders`` of q1, q2, q3 ((n, 7) arrays) at path parameters s (n,) of
        segments seg (n,), from the cubics."""
        return self.on_interval(*self.locate(s, seg), orders)

    def on_interval(self, i, f, orders=3) -> tuple:
        """The first ``orders`` of q1, q2, q3 ((n, 7) arrays) from the cubics of the grid
        intervals i (n,) at their fractions f (n,) (f = 1: the interval's end, from its side)."""
        c1, c2, c3 = self.c1[i], self.c2[i], self.c3[i]  # per interval, over its length
        f = np.asarray(f, float)[:, None]
        out = [c1 + f * (c2 + f * c3)]
        if orders > 1:
            out.append(self.d2[i] + f * self.e2[i])
        if orders > 2:
            out.append(self.d3[i])
        return tuple(out)
