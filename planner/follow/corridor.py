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

Every reachable interval lives in one *run copy* ``(i, j)``: run i of its sample shifted by
``2 pi j``. Most steps are *regular*: both samples have the same number of runs, run i of one
overlaps run i of the other and no other run (copies included). Then every interval stays in
its run copy and the step is four max/min operations per interval; which steps are regular is
decided for all samples and branches at once. The other steps (runs appear, vanish, split,
merge, cross the +-pi seam, or the reference switches) intersect every dilated interval with
every run copy it touches and merge the pieces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Corridor", "propagate", "backtrack", "bounds_around"]

_MAX_SETS = 8
#: Two candidate arm angles whose distances to the target differ by less than this (radians)
#: are a tie, which the first (lowest) candidate wins: a symmetric path puts its target exactly
#: between two feasible ends, and rounding must not pick the side.
TIE = 1e-9
_TWO_PI = 2.0 * np.pi
_INF = math.inf


@dataclass
class Corridor:
    """Forward reachable sets of the propagated branches.

    ``sets[b][k]`` is a list of ``(lo, hi, i, j)``: the chi interval [lo, hi] inside run i of
    sample k shifted by ``2 pi j`` (``None`` for branches not propagated); ``dead[b]`` is the
    first sample where branch b's reachable set is empty (-1 if none, -2 if not propagated);
    ``window[b]`` is the chi window (lo, hi) tried at that sample (the dilated previous set);
    ``run_lo``, ``run_hi`` (N, 8, R) and ``c`` (N,) are the runs of every sample and branch in
    psi, as given to :func:`propagate` (not copies; :meth:`chi_runs` gives one branch's in
    chi). The sets of a branch that dies are dropped (only the branches that reach the end are
    read back), so the corridor keeps about two hundred bytes per sample and live branch.
    """

    sets: list
    dead: np.ndarray
    window: dict
    run_lo: np.ndarray
    run_hi: np.ndarray
    c: np.ndarray

    def chi_runs(self, row: int) -> tuple:
        """Runs (N, R) of branch ``row`` in chi (copy 0): NaN-padded, (-inf, inf) for the whole circle."""
        lo, hi = _chi_runs(self.run_lo[:, row : row + 1], self.run_hi[:, row : row + 1], self.c)
        return lo[:, 0], hi[:, 0]


def _chi_runs(run_lo, run_hi, c):
    """Runs (N, 8, R) in chi (copy 0); NaN-padded; the whole circle stays (-inf, inf)."""
    full = run_lo[..., :1] == -np.inf
    lo = np.where(full, -np.inf, run_lo + c[:, None, None])
    hi = np.where(full, np.inf, run_hi + c[:, None, None])
    return lo, hi


def _regular_steps(lo, hi):
    """(N-1, 8) bool: the step from sample k to k+1 is regular (see the module docstring)."""
    n = np.sum(~np.isnan(lo), axis=-1)  # (N, 8)
    full = lo[..., 0] == -np.inf
    a_lo, a_hi, b_lo, b_hi = lo[:-1], hi[:-1], lo[1:], hi[1:]
    na, nb = n[:-1], n[1:]
    R = lo.shape[-1]
    idx = np.arange(R)
    with np.errstate(invalid="ignore"):
        overlap = (b_lo <= a_hi) & (a_lo <= b_hi)
        ok = np.all(overlap | (idx >= na[..., None]), axis=-1)
        if R > 1:
            apart = (a_hi[..., :-1] < b_lo[..., 1:]) & (b_hi[..., :-1] < a_lo[..., 1:])
            ok &= np.all(apart | (idx[:-1] >= na[..., None] - 1), axis=-1)
        last = np.maximum(na - 1, 0)[..., None]
        a_last_hi = np.take_along_axis(a_hi, last, -1)[..., 0]
        b_last_hi = np.take_along_axis(b_hi, last, -1)[..., 0]
        ok &= (a_last_hi < b_lo[..., 0] + _TWO_PI) & (b_last_hi < a_lo[..., 0] + _TWO_PI)
    both_full = full[:-1] & full[1:]
    return (na == nb) & (na >= 1) & (both_full | (~full[:-1] & ~full[1:] & ok))


def _general_step(items, L0, H0, L1, H1, max_step, max_sets=_MAX_SETS):
    """Items of sample k -> items of sample k+1 by intersecting with every run copy; and the window."""
    out = []
    w_lo, w_hi = _INF, -_INF
    for lo, hi, i, j in items:
        off = _TWO_PI * j
        dl = max(lo - max_step, L0[i] + off)
        dh = min(hi + max_step, H0[i] + off)
        w_lo, w_hi = min(w_lo, dl), max(w_hi, dh)
        for i1, (rl, rh) in enumerate(zip(L1, H1)):
            if rl != rl:  # NaN padding
                break
            if rl == -_INF:
                out.append((dl, dh, i1, 0))
                continue
            for j1 in range(math.floor((dl - rh) / _TWO_PI), math.ceil((dh - rl) / _TWO_PI) + 1):
                a, b = max(dl, rl + _TWO_PI * j1), min(dh, rh + _TWO_PI * j1)
                if a <= b:
                    out.append((a, b, i1, j1))
    if not out:
        return out, (w_lo, w_hi)
    out.sort(key=lambda it: (it[2], it[3], it[0]))
    merged = [out[0]]
    for it in out[1:]:
        last = merged[-1]
        if it[2] == last[2] and it[3] == last[3] and it[0] <= last[1]:
            merged[-1] = (last[0], max(last[1], it[1]), last[2], last[3])
        else:
            merged.append(it)
    if len(merged) > max_sets:
        merged = sorted(merged, key=lambda it: it[0] - it[1])[:max_sets]
    merged.sort(key=lambda it: it[0])
    return merged, (w_lo, w_hi)


def _dilated_window(items, L0, H0, max_step):
    """(lo, hi) hull of the items dilated by max_step within their runs."""
    w_lo, w_hi = _INF, -_INF
    for lo, hi, i, j in items:
        off = _TWO_PI * j
        w_lo = min(w_lo, max(lo - max_step, L0[i] + off))
        w_hi = max(w_hi, min(hi + max_step, H0[i] + off))
    return w_lo, w_hi


def propagate(run_lo, run_hi, c, max_step, start=None, rows=range(8)) -> Corridor:
    """Forward reachable sets of the branches ``rows``.

    Long by design: the regular step is inlined in the sample loop (four min/max per
    interval); a function call per sample would double the planner's time.

    run_lo, run_hi : (N, 8, R) feasible psi runs per sample (own reference; see FeasibleArmAngles.runs)
    c : (N,) chi offsets; max_step : float (rad); start : None or (rows, chi0), the branch
    rows that start at chi0 (several where the start configuration is singular).
    """
    N = len(c)
    lo_c, hi_c = _chi_runs(run_lo, run_hi, c)
    R = lo_c.shape[-1]
    regular = _regular_steps(lo_c, hi_c).T.tolist() if N > 1 else [[] for _ in range(8)]  # [branch][k]
    sets = [None] * 8
    dead = np.full(8, -2)
    window = {}
    two_pi, step = _TWO_PI, float(max_step)
    for b in rows:
        # flat lists (index k * R + i): far fewer container objects than lists of lists
        Lb, Hb = lo_c[:, b].ravel().tolist(), hi_c[:, b].ravel().tolist()
        L0, H0 = Lb[:R], Hb[:R]
        if L0[0] == -_INF:
            cur = [(-math.pi + c[0], math.pi + c[0], 0, 0)]
        else:
            cur = [(lo, hi, i, 0) for i, (lo, hi) in enumerate(zip(L0, H0)) if lo == lo]
        if start is not None:
            start_rows, chi0 = start
            cur = []
            if b in start_rows:
                if L0[0] == -_INF:
                    cur = [(chi0, chi0, 0, 0)]
                else:
                    for i, (lo, hi) in enumerate(zip(L0, H0)):
                        if lo != lo:
                            break
                        j = math.floor((chi0 - lo) / two_pi)
                        if lo + two_pi * j <= chi0 <= hi + two_pi * j:
                            cur = [(chi0, chi0, i, j)]
                            break
        sets_b = [cur]
        dead[b] = -1 if cur else 0
        if not cur:
            window[b] = (-_INF, _INF)
        reg_b = regular[b]
        for k in range(1, N):
            base0, base1 = R * (k - 1), R * k
            if reg_b[k - 1]:
                nxt = []
                for lo, hi, i, j in cur:
                    i0, i1 = base0 + i, base1 + i
                    if j:
                        off = two_pi * j
                        r0, r1, a, z = Lb[i0] + off, Hb[i0] + off, Lb[i1] + off, Hb[i1] + off
                    else:
                        r0, r1, a, z = Lb[i0], Hb[i0], Lb[i1], Hb[i1]
                    dl, dh = lo - step, hi + step
                    if r0 > dl:
                        dl = r0
                    if r1 < dh:
                        dh = r1
                    if dl > a:
                        a = dl
                    if dh < z:
                        z = dh
                    if a <= z:
                        nxt.append((a, z, i, j))
                if not nxt:  # the window tried: the dilated previous set
                    win = _dilated_window(cur, Lb[base0: base0 + R], Hb[base0: base0 + R], step)
                cur = nxt
            else:
                cur, win = _general_step(cur, Lb[base0: base0 + R], Hb[base0: base0 + R],
                                         Lb[base1: base1 + R], Hb[base1: base1 + R], step)
            if not cur:
                dead[b] = k
                window[b] = win
                break
            sets_b.append(cur)
        sets[b] = sets_b if dead[b] == -1 else None
    return Corridor(sets, dead, window, run_lo, run_hi, c)


def backtrack(corridor: Corridor, row: int, target, max_step) -> np.ndarray:
    """A chi path (N,) through the reachable sets of branch ``row``, pulled to ``target`` (N,);
    ``max_step`` in rad.

    Long by design: one backwards pass of plain-float interval arithmetic (the hot loop of
    the planner; a function call per sample and set would double its cost).
    """
    sets = corridor.sets[row]
    N = len(sets)
    tl = np.asarray(target, dtype=float).tolist()
    chi = [0.0] * N
    chi[-1] = _nearest_in([(it[0], it[1]) for it in sets[-1]], tl[-1])
    lo_c, hi_c = corridor.chi_runs(row)
    Lr, Hr = lo_c.ravel().tolist(), hi_c.ravel().tolist()
    R = lo_c.shape[-1]
    two_pi, step = _TWO_PI, float(max_step)
    for k in range(N - 2, -1, -1):
        x = chi[k + 1]
        base = R * k
        tk = tl[k]
        t = tk + two_pi * round((x - tk) / two_pi) if x == x else tk
        best, best_d = math.nan, _INF
        for lo, hi, i, j in sets[k]:
            if j:
                off = two_pi * j
                rl, rh = Lr[base + i] + off, Hr[base + i] + off
            else:
                rl, rh = Lr[base + i], Hr[base + i]
            if x < rl - 1e-9 or x > rh + 1e-9:
                continue  # chi_k and chi_{k+1} must share a run of sample k
            a = x - step
            if lo > a:
                a = lo
            if rl > a:
                a = rl
            z = x + step
            if hi < z:
                z = hi
            if rh < z:
                z = rh
            if a > z + 1e-12:  # chi_{k+1} may sit on the dilated edge, up to rounding
                continue
            if z < a:
                z = a
            tt = t
            if a > -_INF and z < _INF:
                tt = t + two_pi * round((0.5 * (a + z) - t) / two_pi)
            p = a if tt < a else (z if tt > z else tt)
            d = abs(p - tt)
            if d < best_d - TIE:
                best, best_d = p, d
        chi[k] = best
    return np.array(chi)


def _nearest_in(intervals, target):
    """Point of a union of intervals [(lo, hi), ...] nearest target (mod 2 pi); NaN if empty."""
    best, best_d = math.nan, _INF
    for lo, hi in intervals:
        if lo != lo:  # NaN
            continue
        t = target
        if math.isfinite(lo) and math.isfinite(hi):
            t = target + _TWO_PI * round((0.5 * (lo + hi) - target) / _TWO_PI)
        p = min(max(t, lo), hi)
        d = abs(p - t)
        if d < best_d - TIE:
            best, best_d = p, d
    return best


def bounds_around(run_lo, run_hi, c, chi, row) -> tuple:
    """Per sample, the bounds of chi_k: the feasible run of branch ``row`` that contains chi_k,
    intersected with the run of sample k-1 that contains chi_{k-1} (no jump across a gap).
    A sample whose runs cover the whole circle contributes ``chi_k +- 2 pi``."""
    lo_c, hi_c = _chi_runs(run_lo[:, row : row + 1], run_hi[:, row : row + 1], c)
    lo_c, hi_c = lo_c[:, 0], hi_c[:, 0]  # (N, R)
    x = np.asarray(chi, dtype=float)[:, None]
    full = lo_c[:, 0] == -np.inf
    with np.errstate(invalid="ignore"):
        j = np.round((x - 0.5 * (lo_c + hi_c)) / _TWO_PI)
        a, z = lo_c + _TWO_PI * j, hi_c + _TWO_PI * j
        inside = (a <= x + 1e-9) & (z >= x - 1e-9)
    k = np.argmax(inside, axis=1)
    hit = inside[np.arange(len(k)), k]
    own_lo = np.where(full, -np.inf, np.where(hit, a[np.arange(len(k)), k], x[:, 0]))
    own_hi = np.where(full, np.inf, np.where(hit, z[np.arange(len(k)), k], x[:, 0]))
    cur_lo = np.where(full, x[:, 0] - _TWO_PI, own_lo)
    cur_hi = np.where(full, x[:, 0] + _TWO_PI, own_hi)
    prev_lo = np.concatenate([[-np.inf], own_lo[:-1]])
    prev_hi = np.concatenate([[np.inf], own_hi[:-1]])
    return np.maximum(cur_lo, prev_lo), np.minimum(cur_hi, prev_hi)
