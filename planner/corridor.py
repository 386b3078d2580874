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

from dataclasses import dataclass

import numpy as np

__all__ = ["Corridor", "propagate", "backtrack", "bounds_around"]

_MAX_SETS = 8
_TWO_PI = 2.0 * np.pi


@dataclass
class Corridor:
    """Forward reachable sets of every branch: ``sets[k]`` is (8, M, 2) [lo, hi] (NaN-padded);
    ``dead[b]`` is the first sample where branch b's reachable set is empty (or -1)."""

    sets: list
    dead: np.ndarray
    window: dict  # branch -> (lo, hi) chi window at its dead sample (the dilated previous set)


def _shifted_runs(lo, hi, c, centre):
    """F in chi: runs (8, R) + c, replicated at 2 pi shifts around ``centre`` (8,) -> (8, 3R)."""
    full = np.isinf(lo[:, :1]) & (lo[:, :1] < 0)
    j0 = np.round((np.nan_to_num(centre) - c) / _TWO_PI)[:, None]
    outs_lo, outs_hi = [], []
    for dj in (-1.0, 0.0, 1.0):
        sh = c + _TWO_PI * (j0 + dj)
        outs_lo.append(lo + sh)
        outs_hi.append(hi + sh)
    L = np.concatenate(outs_lo, axis=1)
    H = np.concatenate(outs_hi, axis=1)
    L = np.where(full, np.where(np.arange(L.shape[1]) == 0, -np.inf, np.nan), L)
    H = np.where(full, np.where(np.arange(H.shape[1]) == 0, np.inf, np.nan), H)
    return L, H


def _merge(lo, hi, max_sets=_MAX_SETS):
    """Sort and merge overlapping intervals per branch; (8, n) -> (8, max_sets)."""
    order = np.argsort(lo, axis=1)
    lo = np.take_along_axis(lo, order, 1)
    hi = np.take_along_axis(hi, order, 1)
    out_lo = np.full((lo.shape[0], max_sets), np.nan)
    out_hi = np.full((lo.shape[0], max_sets), np.nan)
    for b in range(lo.shape[0]):
        m = ~np.isnan(lo[b])
        L, H = lo[b][m], hi[b][m]
        res = []
        for a, z in zip(L, H):
            if res and a <= res[-1][1]:
                res[-1][1] = max(res[-1][1], z)
            else:
                res.append([a, z])
        res.sort(key=lambda r: r[0] - r[1])  # keep the widest
        for i, (a, z) in enumerate(res[:max_sets]):
            out_lo[b, i], out_hi[b, i] = a, z
    return out_lo, out_hi


def propagate(run_lo, run_hi, c, max_step, start=None):
    """Forward reachable sets for all 8 branches.

    run_lo, run_hi : (N, 8, R) feasible psi runs per sample (own reference; see FeasibleArmAngles.runs)
    c : (N,) chi offsets; max_step : float (rad); start : None or (row, chi0).
    """
    N = run_lo.shape[0]
    L0, H0 = run_lo[0], run_hi[0]
    full0 = np.isinf(L0[:, :1])
    L0 = np.where(full0, np.where(np.arange(L0.shape[1]) == 0, -np.pi, np.nan), L0) + c[0]
    H0 = np.where(full0, np.where(np.arange(H0.shape[1]) == 0, np.pi, np.nan), H0) + c[0]
    if start is not None:
        row, chi0 = start
        inside = np.nansum((L0[row] <= chi0 + 1e-9) & (H0[row] >= chi0 - 1e-9)) > 0
        inside |= np.nansum((L0[row] - _TWO_PI <= chi0 + 1e-9) & (H0[row] - _TWO_PI >= chi0 - 1e-9)) > 0
        inside |= np.nansum((L0[row] + _TWO_PI <= chi0 + 1e-9) & (H0[row] + _TWO_PI >= chi0 - 1e-9)) > 0
        L0 = np.full_like(L0, np.nan)
        H0 = np.full_like(H0, np.nan)
        if inside:
            L0[row, 0] = H0[row, 0] = chi0
    cur_lo, cur_hi = _merge(L0, H0)
    sets = [np.stack([cur_lo, cur_hi], -1)]
    centre0 = np.zeros(8) + c[0]
    FL_prev, FH_prev = _shifted_runs(run_lo[0], run_hi[0], c[0], centre0)
    dead = np.full(8, -1)
    dead[np.all(np.isnan(cur_lo), axis=1)] = 0
    window = {}
    for k in range(1, N):
        # the run of F_{k-1} holding each reachable interval bounds its dilation
        hold = (FL_prev[:, None, :] <= cur_lo[:, :, None] + 1e-9) & (FH_prev[:, None, :] >= cur_hi[:, :, None] - 1e-9)
        run_l = np.max(np.where(hold, FL_prev[:, None, :], -np.inf), axis=2)
        run_h = np.min(np.where(hold, FH_prev[:, None, :], np.inf), axis=2)
        dl = np.maximum(cur_lo - max_step, run_l)
        dh = np.minimum(cur_hi + max_step, run_h)
        mids = np.where(np.isnan(dl), 0.0, 0.5 * (dl + dh))
        n_sets = np.sum(~np.isnan(dl), axis=1)
        centre = np.sum(mids, axis=1) / np.maximum(n_sets, 1)
        FL, FH = _shifted_runs(run_lo[k], run_hi[k], c[k], centre)
        FL_prev, FH_prev = FL, FH
        lo = np.maximum(dl[:, :, None], FL[:, None, :])
        hi = np.minimum(dh[:, :, None], FH[:, None, :])
        ok = lo <= hi
        lo = np.where(ok, lo, np.nan).reshape(8, -1)
        hi = np.where(ok, hi, np.nan).reshape(8, -1)
        cur_lo, cur_hi = _merge(lo, hi)
        newly = np.all(np.isnan(cur_lo), axis=1) & (dead < 0)
        for b in np.flatnonzero(newly):
            window[int(b)] = (np.nanmin(dl[b]), np.nanmax(dh[b]))
        dead[newly] = k
        sets.append(np.stack([cur_lo, cur_hi], -1))
    return Corridor(sets, dead, window)


def _nearest_in(intervals, x, target):
    """Point of the union of intervals (m, 2) within [x - inf.. handled by caller] nearest target."""
    best, best_d = np.nan, np.inf
    for lo, hi in intervals:
        if np.isnan(lo):
            continue
        # target may be taken modulo 2 pi: pick the representative nearest the interval
        t = target + _TWO_PI * np.round((0.5 * (lo + hi) - target) / _TWO_PI) if np.isfinite(lo + hi) else target
        p = min(max(t, lo), hi)
        d = abs(p - t)
        if d < best_d:
            best, best_d = p, d
    return best


def _run_containing(run_lo, run_hi, c, x, row):
    """The run [lo, hi] (in chi) of branch ``row`` at one sample that contains x, or None."""
    L, H = run_lo[row], run_hi[row]
    if np.isinf(L[0]):
        return -np.inf, np.inf
    j = np.round((x - c - 0.5 * (L + H)) / _TWO_PI)
    Ls, Hs = L + c + _TWO_PI * j, H + c + _TWO_PI * j
    m = (Ls <= x + 1e-9) & (Hs >= x - 1e-9)
    if not np.any(m):
        return None
    i = int(np.flatnonzero(m)[0])
    return Ls[i], Hs[i]


def backtrack(corridor: Corridor, row: int, target, max_step, run_lo, run_hi, c):
    """A chi path (N,) through the reachable sets of branch ``row``, pulled to ``target`` (N,)."""
    N = len(corridor.sets)
    chi = np.empty(N)
    chi[-1] = _nearest_in(corridor.sets[-1][row], None, target[-1])
    for k in range(N - 2, -1, -1):
        S = corridor.sets[k][row]
        run = _run_containing(run_lo[k], run_hi[k], c[k], chi[k + 1], row)
        rl, rh = run if run is not None else (-np.inf, np.inf)
        lo = np.maximum(np.maximum(S[:, 0], chi[k + 1] - max_step), rl)
        hi = np.minimum(np.minimum(S[:, 1], chi[k + 1] + max_step), rh)
        ok = lo <= hi + 1e-12  # chi_{k+1} may sit on the dilated edge, up to rounding
        hi = np.maximum(hi, lo)
        cand = np.stack([np.where(ok, lo, np.nan), np.where(ok, hi, np.nan)], -1)
        t = target[k] + _TWO_PI * np.round((chi[k + 1] - target[k]) / _TWO_PI)
        chi[k] = _nearest_in(cand, None, t)
    return chi


def bounds_around(run_lo, run_hi, c, chi, row):
    """Per sample, the bounds of chi_k: the feasible run of branch ``row`` that contains chi_k,
    intersected with the run of sample k-1 that contains chi_{k-1} (no jump across a gap)."""
    N = len(chi)
    lo_out = np.empty(N)
    hi_out = np.empty(N)
    for k in range(N):
        run = _run_containing(run_lo[k], run_hi[k], c[k], chi[k], row)
        lo, hi = run
        if np.isinf(lo):
            lo, hi = chi[k] - 2 * np.pi, chi[k] + 2 * np.pi
        if k > 0:
            lo, hi = max(lo, lo_prev), min(hi, hi_prev)
        lo_prev, hi_prev = run if not np.isinf(run[0]) else (-np.inf, np.inf)
        lo_out[k], hi_out[k] = lo, hi
    return lo_out, hi_out
