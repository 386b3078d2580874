"""Branch feasibility along a path: a continuous arm-angle corridor through the feasible
arm-angle ranges of consecutive samples (dynamic programming over intervals).

For one branch, the reachable set ``R_0 = F_0`` (or the start's chi0), and
``R_{k+1} = ((R_k dilated by max_step) within the runs of F_k) intersected with F_{k+1}``,
where ``F_k`` is sample k's set of feasible arm angles (in the continuous coordinate chi,
periodic with 2 pi). Keeping the dilation inside F_k's run means the arm angle never jumps
across an infeasible gap between samples: chi_k and chi_{k+1} lie in one feasible run of
sample k. A branch can follow the path iff ``R_{N-1}`` is not empty. A feasible chi path is
then read backwards: ``chi_{N-1}`` in ``R_{N-1}`` nearest the target, and each ``chi_k`` in
``R_k``, within max_step of ``chi_{k+1}`` and in the run of F_k that holds chi_{k+1}, nearest
the target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Corridor", "propagate", "backtrack", "bounds_around"]

_MAX_SETS = 8
_TWO_PI = 2.0 * np.pi


@dataclass
class Corridor:
    """Forward reachable sets: ``sets[b][k]`` is a list of (lo, hi) chi intervals of branch b at
    sample k (only for the branches propagated; ``None`` for the others); ``dead[b]`` is the
    first sample where branch b's reachable set is empty (-1 if none, -2 if not propagated);
    ``window[b]`` is the chi window (lo, hi) tried at that sample (the dilated previous set)."""

    sets: list
    dead: np.ndarray
    window: dict


def _runs_of(L, H):
    """Runs of one sample and branch (lists in its own reference) as [(lo, hi)], full circle -> [(-inf, inf)]."""
    if L[0] == -math.inf:
        return [(-math.inf, math.inf)]
    return [(lo, hi) for lo, hi in zip(L, H) if lo == lo]


def _intersect_periodic(lo, hi, runs, c):
    """Intersections of [lo, hi] with the runs (+ c + 2 pi j, all j): [(a, b, run_a, run_b)]."""
    out = []
    for rl, rh in runs:
        if rl == -math.inf:
            out.append((lo, hi, -math.inf, math.inf))
            continue
        j0 = math.floor((lo - c - rh) / _TWO_PI)
        j1 = math.ceil((hi - c - rl) / _TWO_PI)
        for j in range(j0, j1 + 1):
            a_r, b_r = rl + c + _TWO_PI * j, rh + c + _TWO_PI * j
            a, b = max(lo, a_r), min(hi, b_r)
            if a <= b:
                out.append((a, b, a_r, b_r))
    return out


def _merge(items, max_sets=_MAX_SETS):
    """Merge overlapping (lo, hi, run_lo, run_hi) items that share a run; keep the widest max_sets."""
    items.sort()
    res = []
    for it in items:
        if res and it[0] <= res[-1][1] and it[2] == res[-1][2]:
            last = res[-1]
            res[-1] = (last[0], max(last[1], it[1]), last[2], last[3])
        else:
            res.append(it)
    if len(res) > max_sets:
        res = sorted(sorted(res, key=lambda r: r[0] - r[1])[:max_sets])
    return res


def propagate(run_lo, run_hi, c, max_step, start=None, rows=range(8)):
    """Forward reachable sets of the branches ``rows``.

    run_lo, run_hi : (N, 8, R) feasible psi runs per sample (own reference; see FeasibleArmAngles.runs)
    c : (N,) chi offsets; max_step : float (rad); start : None or (row, chi0).
    """
    N = len(c)
    Lr, Hr, cl = run_lo.tolist(), run_hi.tolist(), c.tolist()
    sets = [None] * 8
    dead = np.full(8, -2)
    window = {}
    for b in rows:
        runs0 = _runs_of(Lr[0][b], Hr[0][b])
        if runs0 == [(-math.inf, math.inf)]:
            cur = [(-math.pi + cl[0], math.pi + cl[0], -math.inf, math.inf)]
        else:
            cur = [(lo + cl[0], hi + cl[0], lo + cl[0], hi + cl[0]) for lo, hi in runs0]
        if start is not None:
            row, chi0 = start
            hit = _intersect_periodic(chi0, chi0, runs0, cl[0]) if b == row else []
            cur = [(chi0, chi0, h[2], h[3]) for h in hit[:1]]
        sets_b = [[(it[0], it[1]) for it in cur]]
        dead[b] = -1 if cur else 0
        if not cur:
            window[b] = (-math.inf, math.inf)
        for k in range(1, N):
            if not cur:
                break
            runs = _runs_of(Lr[k][b], Hr[k][b])
            items = []
            w_lo, w_hi = math.inf, -math.inf
            for lo, hi, rl, rh in cur:
                dl, dh = max(lo - max_step, rl), min(hi + max_step, rh)
                w_lo, w_hi = min(w_lo, dl), max(w_hi, dh)
                items.extend(_intersect_periodic(dl, dh, runs, cl[k]))
            cur = _merge(items)
            if not cur:
                dead[b] = k
                window[b] = (w_lo, w_hi)
                break
            sets_b.append([(it[0], it[1]) for it in cur])
        sets[b] = sets_b
    return Corridor(sets, dead, window)


def _nearest_in(intervals, target):
    """Point of a union of intervals [(lo, hi), ...] nearest target (mod 2 pi); NaN if empty."""
    best, best_d = math.nan, math.inf
    for lo, hi in intervals:
        if lo != lo:  # NaN
            continue
        t = target
        if math.isfinite(lo) and math.isfinite(hi):
            t = target + _TWO_PI * round((0.5 * (lo + hi) - target) / _TWO_PI)
        p = min(max(t, lo), hi)
        d = abs(p - t)
        if d < best_d:
            best, best_d = p, d
    return best


def _run_containing(L, H, c, x):
    """The run (lo, hi) in chi, from one sample's runs L, H (lists, own reference), that contains x."""
    if L[0] == -math.inf:
        return -math.inf, math.inf
    for lo, hi in zip(L, H):
        if lo != lo:
            continue
        j = round((x - c - 0.5 * (lo + hi)) / _TWO_PI)
        a, b = lo + c + _TWO_PI * j, hi + c + _TWO_PI * j
        if a <= x + 1e-9 and b >= x - 1e-9:
            return a, b
    return None


def backtrack(corridor: Corridor, row: int, target, max_step, run_lo, run_hi, c):
    """A chi path (N,) through the reachable sets of branch ``row``, pulled to ``target`` (N,)."""
    sets = corridor.sets[row]
    N = len(sets)
    L_all, H_all = run_lo[:, row].tolist(), run_hi[:, row].tolist()
    cl, tl = c.tolist(), np.asarray(target, dtype=float).tolist()
    chi = [0.0] * N
    chi[-1] = _nearest_in(sets[-1], tl[-1])
    for k in range(N - 2, -1, -1):
        x = chi[k + 1]
        run = _run_containing(L_all[k], H_all[k], cl[k], x)
        rl, rh = run if run is not None else (-math.inf, math.inf)
        cand = []
        for lo, hi in sets[k]:
            if lo != lo:
                continue
            a = max(lo, x - max_step, rl)
            b = min(hi, x + max_step, rh)
            if a <= b + 1e-12:  # chi_{k+1} may sit on the dilated edge, up to rounding
                cand.append((a, max(a, b)))
        t = tl[k] + _TWO_PI * round((x - tl[k]) / _TWO_PI)
        chi[k] = _nearest_in(cand, t)
    return np.array(chi)


def bounds_around(run_lo, run_hi, c, chi, row):
    """Per sample, the bounds of chi_k: the feasible run of branch ``row`` that contains chi_k,
    intersected with the run of sample k-1 that contains chi_{k-1} (no jump across a gap)."""
    N = len(chi)
    L_all, H_all = run_lo[:, row].tolist(), run_hi[:, row].tolist()
    cl, xl = c.tolist(), chi.tolist()
    lo_out, hi_out = [0.0] * N, [0.0] * N
    prev = (-math.inf, math.inf)
    for k in range(N):
        run = _run_containing(L_all[k], H_all[k], cl[k], xl[k])
        lo, hi = run
        own = run
        if lo == -math.inf:
            lo, hi = xl[k] - 2 * math.pi, xl[k] + 2 * math.pi
        lo_out[k], hi_out[k] = max(lo, prev[0]), min(hi, prev[1])
        prev = own
    return np.array(lo_out), np.array(hi_out)
