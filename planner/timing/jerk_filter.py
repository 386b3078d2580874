"""The jerk-limiting filter of a time law: centred moving averages, one width per piece.

Owns the step from an unfiltered time law s0 (samples every dt of the path parameter of one
segment, from rest at 0 to rest at 1, with a piecewise constant path acceleration from the
speed profile) to a jerk-limited one.

A moving average of width n keeps the ends and the rest at both ends, never raises |s_ddot|
above its largest value in the window, and turns each step of a joint's acceleration into a
ramp of ``step / n`` (Biagiotti & Melchiorri's FIR trajectory filters). A single width per
segment pays for its largest swing everywhere: the segment lasts n - 1 samples longer. Here
the segment is split at its *cruises* (runs of samples at constant speed, where s0 is linear
in time): a centred moving average of any width returns a linear function unchanged, so the
pieces between cruises can have widths of their own and be joined inside a cruise where all
of them are on its line. The segment then lasts its unfiltered time plus the half widths of
its first and last piece only; the pieces in between cost only the cruises (which the timing
cuts into the profile at its peaks, see :func:`planner.timing.time_parameterize`).

Units: samples (one per dt); s is the fraction of the segment (0 to 1); accelerations and the
jerk budget in rad/s^2 and rad/s^2 per sample.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["MAX_GROWTH", "centred_average", "cruises", "filter_segment", "piece_width"]

#: A piece's width may grow to this many times the shortest width (beyond, the timing's
#: repairs slow the motion down instead).
MAX_GROWTH = 4.0


def piece_width(acc, n_min, budget, rest_before, rest_after) -> int:
    """Odd moving-average width (samples) for one piece of a time law.

    Parameters
    ----------
    acc : (T, 7) unfiltered joint accelerations ``q2 s_dot^2 + q1 s_ddot`` at the piece's
        samples, rad/s^2.
    n_min : int, the shortest width allowed.
    budget : (7,) jerk limit times dt (rad/s^2 per sample): the largest change of a joint's
        acceleration per sample the filtered motion may have.
    rest_before, rest_after : bool, the motion is at rest before (after) the piece
        (acceleration 0 there); otherwise it cruises on (the end values continue).

    The filtered jerk of a joint is about the change of acc over one width divided by the
    width, so the width grows until those changes stay within ``budget`` per sample (a few
    fixed-point rounds, since the changes grow with the width), up to ``MAX_GROWTH * n_min``.
    The changes are taken over one sample more than the width: a sample of s0 at a change of
    the profile's acceleration has a part of each (the law is stretched to whole samples), so
    two changes a width apart in acc can meet in one window of s0 (a cruise one sample shorter
    than the width between two ramps of 1.9 rad/s^2 gave 50.0 rad/s^3 against 46.25; the deep
    profile, seed 20261296).
    """
    n = n_min
    before = np.zeros((1, acc.shape[1])) if rest_before else acc[:1]
    after = np.zeros((1, acc.shape[1])) if rest_after else acc[-1:]
    for _ in range(4):
        ext = np.concatenate((np.repeat(before, n + 1, 0), acc, np.repeat(after, n + 1, 0)))
        need = math.ceil(float(np.max(np.abs(ext[n + 1 :] - ext[: -n - 1]) / budget)))
        if need <= n:
            break
        n = min(need, int(MAX_GROWTH * n_min) if n_min > 1 else need)
    n = max(n, n_min)
    return n + 1 - n % 2


def centred_average(ext, half) -> np.ndarray:
    """Centred moving average of width ``2 half + 1``: (T,) from ext (T + 2 half,)."""
    n = 2 * half + 1
    # the running sum reaches ~T (the law runs 0 -> 1 over T samples): in float64 the
    # difference of two such sums loses ~T eps, which the second and third differences of the
    # result magnify by 1/dt^2 and 1/dt^3; the extended precision of longdouble keeps it exact
    c = np.concatenate(([0.0], np.cumsum(ext, dtype=np.longdouble)))
    return ((c[n:] - c[:-n]) / n).astype(float)


def cruises(flat, shortest) -> np.ndarray:
    """(r, 2) first and last sample of each run of True in flat (T,) (bool: the sample lies
    where the speed is constant) that has at least ``shortest`` samples."""
    edges = np.diff(np.concatenate(([0], np.asarray(flat).astype(np.int8), [0])))
    first, stop = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    keep = stop - first >= shortest
    return np.stack((first[keep], stop[keep] - 1), axis=1)


def filter_segment(s0, acc, flat, n_min, budget) -> tuple:
    """Jerk-limited time law of one segment, from its unfiltered samples.

    Parameters
    ----------
    s0 : (T,) unfiltered path fraction every dt, from 0 (at rest) to 1 (at rest).
    acc : (T, 7) unfiltered joint accelerations at those samples (:func:`piece_width`).
    flat : (T,) bool, the sample lies on a stretch of constant speed (s0 linear there).
    n_min : (T,) int, the shortest width allowed at each sample (a piece takes the largest
        of its samples).
    budget : (7,) jerk limit times dt, rad/s^2 per sample.

    Each piece between two cruises gets its own width (:func:`piece_width`) and is averaged
    on its samples continued along the lines of the neighbouring cruises (at rest beyond the
    segment's ends). Two pieces of half widths L_a, L_b are joined inside a cruise of m + 1
    samples if ``L_a + L_b + 3 <= m`` (3: a jerk stencil across the join sees only the
    cruise's line), at L_a samples into it; a cruise too short for that is dropped (its
    pieces merge) and reported.

    Returns
    -------
    z : (T + L_first + L_last,) the filtered fractions, from 0 to 1 at rest (the unfiltered
        sample k is output sample k + L_first).
    used : (T,) int, the width used for each unfiltered sample.
    short : list of (sample of the cruise's middle in s0, samples it would need), the
        cruises too short to join their pieces.
    """
    T = len(s0)
    n_min = np.asarray(n_min)
    runs = [tuple(r) for r in cruises(flat, max(int(n_min.min()) // 4, 4)).tolist()]
    short = []
    while True:
        cuts = [0] + [(a + b) // 2 for a, b in runs] + [T - 1]
        widths = [
            piece_width(acc[cuts[p] : cuts[p + 1] + 1], int(n_min[cuts[p] : cuts[p + 1] + 1].max()), budget,
                        p == 0, p == len(cuts) - 2)
            for p in range(len(cuts) - 1)
        ]
        halves = [(n - 1) // 2 for n in widths]
        fits = [halves[r] + halves[r + 1] + 3 <= b - a for r, (a, b) in enumerate(runs)]
        if all(fits):
            break
        short += [((a + b) // 2, halves[r] + halves[r + 1] + 4) for r, (a, b) in enumerate(runs) if not fits[r]]
        runs = [run for run, ok in zip(runs, fits) if ok]
    P = len(halves)
    # piece p gives the output samples first[p] .. first[p + 1] - 1 (in unfiltered sample
    # numbers: the first piece starts L_first before 0, the last ends L_last after T - 1)
    first = [-halves[0]] + [a + halves[r] + 1 for r, (a, b) in enumerate(runs)] + [T + halves[-1]]
    out = []
    for p in range(P):
        L = halves[p]
        j = np.arange(first[p] - L, first[p + 1] + L)
        e = np.where(j <= 0, 0.0, np.where(j >= T - 1, 1.0, s0[np.clip(j, 0, T - 1)]))
        if p > 0:  # continue along the line of the cruise before the piece
            a, b = runs[p - 1]
            e = np.where(j < a, s0[a] + (j - a) * (s0[b] - s0[a]) / (b - a), e)
        if p < P - 1:  # and along the line of the cruise after it
            a, b = runs[p]
            e = np.where(j > b, s0[b] + (j - b) * (s0[b] - s0[a]) / (b - a), e)
        out.append(centred_average(e, L) if L else e)
    z = np.concatenate(out)
    z[0], z[-1] = 0.0, 1.0
    bounds = np.array([0] + first[1:-1] + [T], dtype=np.int64)
    used = np.repeat(np.array(widths, dtype=np.int64), np.diff(bounds))
    return z, used, short
