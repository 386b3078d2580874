"""The result types of the feasible arm angles: arcs of the circle per pose and branch.

:class:`FeasibleArmAngles` holds, batched over poses and for the 8 branches, the sorted
critical arm angles, which arcs between them are feasible and which are singular arm
angles; :class:`ArmAngleIntervals` the merged intervals of one pose and branch. Radians,
about the reference of :attr:`FeasibleArmAngles.reference`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..angles import TWO_PI, wrap_lower
from ..branches import branch_index
from ..errors import InvalidArgumentError, ShapeError
from ..validation import as_angles, as_one_index, is_integer
from .limits import DEDUP

__all__ = ["ArmAngleIntervals", "FeasibleArmAngles"]

#: The most runs :meth:`FeasibleArmAngles.runs` returns per pose and branch.
MAX_RUNS = 1000


def _pose_index(index, batch: tuple) -> tuple:
    """``index`` (an integer, or a tuple of one per batch dimension) as a tuple of ints inside
    the batch shape ``batch``, else :class:`InvalidArgumentError` naming it."""
    index = index if isinstance(index, tuple) else (index,)
    if len(index) != len(batch):
        raise InvalidArgumentError(f"index must have one entry per batch dimension {batch}, got {index!r:.60}", argument="index")
    return tuple(as_one_index(i, f"index[{d}]", n) for d, (i, n) in enumerate(zip(index, batch, strict=True)))


@dataclass(frozen=True)
class ArmAngleIntervals:
    """Feasible arm angles of one pose and branch: sorted disjoint closed intervals in [-pi, pi].

    ``intervals`` (K, 2) radians; ``singular`` (S,) singular arm angles (excluded).
    """

    intervals: np.ndarray
    singular: np.ndarray

    def contains(self, psi) -> np.ndarray:
        """(...) bool: psi (...) radians lies in an interval and on no singular arm angle."""
        p = wrap_lower(as_angles(psi, "psi"))
        inside = np.zeros(p.shape, dtype=bool)
        for lo, hi in self.intervals:
            inside |= (p >= lo) & (p <= hi)
            if hi >= np.pi:  # p is wrapped to [-pi, pi): pi itself arrives as -pi
                inside |= p == -np.pi
        for s in self.singular:
            inside &= np.abs(wrap_lower(p - s + np.pi) - np.pi) > DEDUP
        return inside

    def measure(self) -> float:
        """Total length of the feasible set, radians."""
        return float(np.sum(self.intervals[:, 1] - self.intervals[:, 0])) if len(self.intervals) else 0.0

    @property
    def empty(self) -> bool:
        """True if no arm angle is feasible."""
        return len(self.intervals) == 0

    def interval_containing(self, psi) -> tuple | None:
        """(lo, hi) of the interval containing psi (one angle, radians), or None."""
        p = wrap_lower(as_angles(psi, "psi"))
        if p.ndim:
            raise ShapeError(f"psi must be one angle, got shape {p.shape}")
        p = float(p)
        for lo, hi in self.intervals:
            if lo <= p <= hi:
                return float(lo), float(hi)
        return None


@dataclass(frozen=True)
class FeasibleArmAngles:
    """Feasible arm angles of a batch of poses, per branch, as arcs of the circle.

    Arrays (``...`` = the pose batch shape, rows = IK branches):

    * ``points`` (..., 8, K): sorted critical arm angles in [-pi, pi), NaN-padded; arc k runs
      from ``points[k]`` to ``points[k + 1]`` (the last one to ``points[0] + 2 pi``);
    * ``singular_point`` (..., 8, K): True where ``points[k]`` is a singular arm angle;
    * ``feasible`` (..., 8, K): every joint within limits on arc k;
    * ``count`` (..., 8): number of arcs;
    * ``reference`` (...): "z" or "x"; ``status`` (...): :class:`Status` per pose;
    * ``method`` (...): which method decided each pose, ``"scalar"`` (the single-pose event
      sweep), ``"events"`` (the vectorised event sweep) or ``"parity"``.
    """

    points: np.ndarray
    singular_point: np.ndarray
    feasible: np.ndarray
    count: np.ndarray
    reference: np.ndarray
    status: np.ndarray
    method: np.ndarray

    # --- arc bounds -----------------------------------------------------------------
    def arc_bounds(self) -> tuple:
        """(lo, hi, valid), each (..., 8, K): arc k runs from lo to hi (unwrapped); valid below count."""
        k = np.arange(self.points.shape[-1])
        nxt = np.concatenate([self.points[..., 1:], np.full(self.points.shape[:-1] + (1,), np.nan)], axis=-1)
        last = k == (self.count[..., None] - 1)
        hi = np.where(last, self.points[..., :1] + TWO_PI, nxt)
        valid = k < self.count[..., None]
        return self.points, hi, valid

    def measure(self) -> np.ndarray:
        """(..., 8) total feasible length, radians."""
        lo, hi, valid = self.arc_bounds()
        return np.sum(np.where(valid & self.feasible, hi - lo, 0.0), axis=-1)

    def _arc_of(self, psi):
        p = wrap_lower(as_angles(psi, "psi"))
        batch = self.count.shape[:-1]
        try:
            np.broadcast_shapes(p.shape, batch)
        except ValueError as exc:
            raise ShapeError(f"psi shape {p.shape} does not broadcast against the pose batch shape {batch}") from exc
        p = p[..., None, None]  # (..., 1, 1)
        lo, hi, valid = self.arc_bounds()
        le = valid & (lo <= p)
        k = np.sum(le, axis=-1) - 1
        k = np.where(k < 0, self.count - 1, k)
        return p[..., 0], np.maximum(k, 0)

    @staticmethod
    def _along(arr, k) -> np.ndarray:
        """arr (batch..., 8, K) at the arc indices k (..., 8), batch broadcast against k's shape."""
        return np.take_along_axis(np.broadcast_to(arr, k.shape + arr.shape[-1:]), k[..., None], -1)[..., 0]

    def contains(self, psi) -> np.ndarray:
        """(..., 8) bool: psi (...) is feasible for each branch (False at singular arm angles).

        psi broadcasts against the batch shape: (N, B) angles for B poses give (N, B, 8)."""
        p, k = self._arc_of(psi)
        ok = self._along(self.feasible, k) & (self.count > 0)
        near_sing = np.abs(wrap_lower(self.points - p[..., None] + np.pi) - np.pi) <= DEDUP
        return ok & ~np.any(near_sing & self.singular_point, axis=-1)

    def interval_containing(self, psi) -> np.ndarray:
        """(..., 8, 2) [lo, hi] of the feasible interval containing psi, unwrapped around psi
        (lo <= psi' <= hi with psi' = psi wrapped to [-pi, pi) plus a multiple of 2 pi); NaN where
        psi is infeasible; [-inf, inf] where the whole circle is feasible."""
        p, k = self._arc_of(psi)
        lo, hi, valid = self.arc_bounds()
        n = np.maximum(self.count, 1)
        K = self.points.shape[-1]
        feas = self.feasible & valid
        ok = self._along(feas, k)
        a_lo = self._along(lo, k)
        a_hi = self._along(hi, k)
        out_lo, out_hi = a_lo.copy(), a_hi.copy()
        full = np.all(feas | ~valid, axis=-1) & ~np.any(self.singular_point & valid, axis=-1) & (self.count > 0)
        # extend forward
        going = ok.copy()
        for step in range(1, K):
            j = (k + step) % n
            sing = self._along(self.singular_point, j)
            f = self._along(feas, j)
            going &= f & ~sing & (step < n)
            length = self._along(hi - lo, j)
            out_hi = np.where(going, out_hi + length, out_hi)
        going = ok.copy()
        for step in range(1, K):
            j = (k - step) % n
            jn = (j + 1) % n
            sing = self._along(self.singular_point, jn)
            f = self._along(feas, j)
            going &= f & ~sing & (step < n)
            length = self._along(hi - lo, j)
            out_lo = np.where(going, out_lo - length, out_lo)
        # unwrap so that the interval contains psi itself (psi below the first point lies on the last arc)
        res = np.stack([out_lo, out_hi], axis=-1)
        shift = np.where(p < a_lo, -TWO_PI, 0.0)[..., None]
        res = res + shift
        res = np.where(full[..., None], np.array([-np.inf, np.inf]), res)
        contained = self.contains(psi)
        return np.where(contained[..., None], res, np.nan)

    def runs(self, max_runs: int = 6) -> tuple:
        """Merged feasible intervals of every pose and branch, vectorised.

        Returns ``(lo, hi)``, each (..., 8, R) with R <= ``max_runs``, NaN-padded: run r covers
        [lo, hi] with lo in [-pi, pi) and hi <= lo + 2 pi (a run through +-pi is one run with
        hi > pi). A branch feasible on the whole circle (and free of singular arm angles) has
        ``lo = -inf, hi = inf``.
        """
        if not is_integer(max_runs) or not 1 <= max_runs <= MAX_RUNS:
            raise InvalidArgumentError(f"max_runs must be an integer in [1, {MAX_RUNS}], got {max_runs!r:.60}", argument="max_runs")
        lo_a, hi_a, valid = self.arc_bounds()
        K = lo_a.shape[-1]
        n = np.maximum(self.count, 1)[..., None]
        feas = self.feasible & valid
        k_idx = np.arange(K)
        prev = (k_idx - 1) % n  # (..., 8, K)
        prev_feas = np.take_along_axis(feas, prev, -1)
        starts = feas & (~prev_feas | self.singular_point)
        full = np.all(feas | ~valid, axis=-1) & ~np.any(self.singular_point & valid, axis=-1) & (self.count > 0)
        if not np.any(starts != feas):  # no two feasible arcs in a row: every feasible arc is a run
            end = hi_a
        else:
            end = self._run_ends(feas, hi_a, n, K)
        lo_r = np.where(starts, lo_a, np.nan)
        hi_r = np.where(starts, end, np.nan)
        order = np.argsort(lo_r, axis=-1)[..., :max_runs]
        lo_r = np.take_along_axis(lo_r, order, -1)
        hi_r = np.take_along_axis(hi_r, order, -1)
        if lo_r.shape[-1] < max_runs:
            pad = np.full(lo_r.shape[:-1] + (max_runs - lo_r.shape[-1],), np.nan)
            lo_r, hi_r = np.concatenate([lo_r, pad], -1), np.concatenate([hi_r, pad], -1)
        lo_r = np.where(full[..., None], np.where(np.arange(max_runs) == 0, -np.inf, np.nan), lo_r)
        hi_r = np.where(full[..., None], np.where(np.arange(max_runs) == 0, np.inf, np.nan), hi_r)
        return lo_r, hi_r

    def _run_ends(self, feas, hi_a, n, K):
        """End (unwrapped) of the run starting at each arc, (..., 8, K)."""
        k_idx = np.arange(K)
        # a run from arc k continues over arcs k+1, k+2, ... (cyclically) up to the next arc that
        # is infeasible or starts at a singular arm angle: find it on the doubled circle
        pos = np.arange(2 * K)
        arc = pos % n  # (..., 8, 2K)
        brk = ~np.take_along_axis(feas & ~self.singular_point, arc, -1) | (pos >= 2 * n)
        at = np.where(brk, pos, 2 * K)
        next_brk = np.minimum.accumulate(at[..., ::-1], axis=-1)[..., ::-1]  # first break at or after pos
        nb = np.take_along_axis(next_brk, np.broadcast_to(k_idx + 1, next_brk.shape[:-1] + (K,)), -1)
        last = np.minimum(nb - 1, k_idx + n - 1)  # doubled position of the run's last arc
        return np.take_along_axis(hi_a, last % n, -1) + TWO_PI * (last // n)

    def intervals(self, index=(), branch=0) -> ArmAngleIntervals:
        """The merged intervals of pose ``index`` (a tuple into the batch) and ``branch`` (a
        sign triple or a row index of :data:`kinematics.BRANCHES`).

        Long by design: one walk around the circle that merges, unwraps and splits the runs.
        """
        sel = _pose_index(index, self.count.shape[:-1]) + (branch_index(branch),)
        n = int(self.count[sel])
        pts = self.points[sel][:n]
        sing = self.singular_point[sel][:n]
        feas = self.feasible[sel][:n]
        singular = pts[sing]
        if n == 0:
            return ArmAngleIntervals(np.zeros((0, 2)), singular)
        if feas.all() and not sing.any():
            return ArmAngleIntervals(np.array([[-np.pi, np.pi]]), singular)
        his = np.append(pts[1:], pts[0] + TWO_PI)
        runs = []
        # start at an arc whose predecessor is infeasible or separated by a singular point
        start = next((k for k in range(n) if feas[k] and (not feas[k - 1] or sing[k])), None)
        if start is None:
            return ArmAngleIntervals(np.zeros((0, 2)), singular)
        k, visited = start, 0
        while visited < n:
            if feas[k] and (not feas[k - 1] or sing[k] or not runs or visited == 0):
                runs.append([pts[k] + (TWO_PI if k < start else 0.0), his[k] + (TWO_PI if k < start else 0.0)])
            elif feas[k]:
                runs[-1][1] = his[k] + (TWO_PI if k < start else 0.0)
            k = (k + 1) % n
            visited += 1
        pieces = []
        for lo, hi in runs:
            lo_w = wrap_lower(lo)
            hi_w = lo_w + (hi - lo)
            if hi_w > np.pi:
                pieces.append([lo_w, np.pi])
                pieces.append([-np.pi, hi_w - TWO_PI])
            else:
                pieces.append([lo_w, hi_w])
        pieces = np.array(sorted(pieces))
        return ArmAngleIntervals(pieces, singular)
