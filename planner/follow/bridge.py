"""Bridges: a step of the joint grid (:mod:`planner.follow.joint_grid`) on which the joints
move further than the jump threshold, checked for continuity by bisection in the (s, chi)
plane and, where the joints turn fast but continuously, kept with samples inserted.

Near a singular point of a branch (a shoulder or wrist sine of 1e-4, say) a pair of joints
turns by up to pi within a sliver of (s, chi) as narrow as the sine, whatever the sampling:
from a start q0 that near-singular, the arm angle has to leave q0's within a cone, and the
pair swings by radians while the TCP moves a millimetre. No grid of fixed resolution in chi
sees that swing in steps below ``max_joint_step``. A bridge does: the straight segment from
``(s_a, chi_a)`` to ``(s_b, chi_b)`` is halved where its joints step too far (exact IK of the
branch at each midpoint, inside the joint limits with the margin), up to ``BRIDGE_DEPTH``
times: down to 2**-12 of the interval (1.2 um of a 5 mm sample), the documented minimum step
of this adaptive sampling. Where the joints really jump (the segment crosses a sliver outside
the joint limits, or passes exactly through a singular point), a midpoint falls outside the
limits or the step does not shrink, and the segment is no bridge: a segment is refused exactly
where, among the 2**12 even points of it that the halvings can make, a point it needed leaves
the limits or two neighbours still step too far. A bridge keeps every midpoint it made as a
sample of the path, so the joint path it gives passes verification as sampled.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinematics.angles import wrap_angle

__all__ = ["Bridge", "bridges", "BRIDGE_DEPTH"]

#: Halvings of a sample interval a bridge may make (2**-12 of it).
BRIDGE_DEPTH = 12


@dataclass(frozen=True)
class Bridge:
    """A continuous joint motion along a straight segment of the (s, chi) plane between two
    samples: the samples it inserts, strictly between the two, in increasing s."""

    #: (n,) path parameters of the inserted samples.
    s: np.ndarray
    #: (n,) their continuous arm angles, radians.
    chi: np.ndarray
    #: (n, 7) their joints.
    q: np.ndarray
    #: The squared joint travel along the bridge, summed over the joints (radians squared: what
    #: one direct step of that size would cost the joint grid).
    cost: float


def bridges(arm, path, row: int, ref: str, c: float, a: tuple, b: tuple, max_step: float, margin: float) -> list[Bridge | None]:
    """The bridge (or None) of each segment from ``a = (s (n,), chi (n,), q (n, 7))`` to ``b``
    (the same), on branch ``row`` of ``arm`` along ``path`` with reference ``ref`` (``"z"`` or
    ``"x"``) and chi offset ``c`` (psi = chi - c): every joint step of a bridge is at most
    ``max_step`` radians and every sample inside the joint limits with ``margin``."""
    n = len(a[0])
    piece = _Pieces(np.arange(n), *a, *b)
    points = []  # (segment, s, chi, q) of the midpoints made
    alive = np.ones(n, dtype=bool)
    lo, hi = arm.joint_window
    for level in range(BRIDGE_DEPTH + 1):
        piece = piece.where(alive[piece.seg])
        bad = piece.steps() > max_step
        if not bad.any():
            break
        if level == BRIDGE_DEPTH:
            alive[piece.seg[bad]] = False
            break
        long = piece.where(bad)
        sm, cm = 0.5 * (long.sa + long.sb), 0.5 * (long.ca + long.cb)
        qm = arm.ik_branch(path.pose_at(sm), wrap_angle(cm - c), row, ref)
        inside = np.all((qm >= lo + margin) & (qm <= hi - margin), axis=1)  # (NaN: False)
        alive[long.seg[~inside]] = False
        points.append((long.seg, sm, cm, qm))
        piece = piece.where(~bad).join(long.split(sm, cm, qm))
    piece = piece.where(alive[piece.seg])
    travel = np.stack([np.bincount(piece.seg, weights=np.abs(piece.qb[:, j] - piece.qa[:, j]), minlength=n) for j in range(7)], axis=1)
    cost = np.sum(travel**2, axis=1)
    return _gathered(points, alive, cost)


def _gathered(points: list, alive: np.ndarray, cost: np.ndarray) -> list:
    """The bridge of each segment from the midpoints ``points`` made (None where not ``alive``)."""
    if points:
        seg, s, chi, q = (np.concatenate(x) for x in zip(*points))
    else:
        seg, s, chi, q = np.zeros(0, np.int64), np.zeros(0), np.zeros(0), np.zeros((0, 7))
    order = np.lexsort((s, seg))
    seg, s, chi, q = seg[order], s[order], chi[order], q[order]
    edges = np.searchsorted(seg, np.arange(len(alive) + 1))
    return [Bridge(s[i:j], chi[i:j], q[i:j], float(cost[k])) if alive[k] else None
            for k, (i, j) in enumerate(zip(edges[:-1], edges[1:]))]


@dataclass(frozen=True)
class _Pieces:
    """Sub-segments of the segments being bridged: segment index, and each end's s, chi, q."""

    seg: np.ndarray
    sa: np.ndarray
    ca: np.ndarray
    qa: np.ndarray
    sb: np.ndarray
    cb: np.ndarray
    qb: np.ndarray

    def where(self, keep: np.ndarray) -> _Pieces:
        return _Pieces(*(x[keep] for x in (self.seg, self.sa, self.ca, self.qa, self.sb, self.cb, self.qb)))

    def steps(self) -> np.ndarray:
        """The largest joint step of each piece (NaN: infinite)."""
        return np.nan_to_num(np.max(np.abs(self.qb - self.qa), axis=1), nan=np.inf) if len(self.seg) else np.zeros(0)

    def split(self, sm, cm, qm) -> _Pieces:
        """Each piece cut at its midpoint (sm, cm, qm) into two."""
        return _Pieces(np.concatenate([self.seg, self.seg]), np.concatenate([self.sa, sm]), np.concatenate([self.ca, cm]),
                       np.concatenate([self.qa, qm]), np.concatenate([sm, self.sb]), np.concatenate([cm, self.cb]),
                       np.concatenate([qm, self.qb]))

    def join(self, other: _Pieces) -> _Pieces:
        return _Pieces(*(np.concatenate([x, y]) for x, y in zip(
            (self.seg, self.sa, self.ca, self.qa, self.sb, self.cb, self.qb),
            (other.seg, other.sa, other.ca, other.qa, other.sb, other.cb, other.qb))))
