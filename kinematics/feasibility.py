"""The exact set of joint-limit-feasible arm angles of a pose, for each of the 8 branches.

Method (analytical, after Shimizu et al., IEEE T-RO 24(5), 2008, and Faria et al., MMT 121,
2018): every joint is a closed-form function of psi (:mod:`kinematics.joint_sinusoids`). A
joint meets a limit b where

* tangent type, ``theta = atan2(N, D)``: ``N cos b - D sin b = 0`` with ``N sin b + D cos b > 0``;
* cosine type, ``theta = s acos(f)``: ``f = cos b``;

both are roots of sinusoids ``a sin psi + b cos psi + c``, solved in closed form. Further
critical arm angles are the *singular arm angles*, where a tangent-type joint's numerator and
denominator vanish together (``|cos theta2| = 1`` or ``|cos theta6| = 1`` at an isolated psi):
the joint jumps there, so no interval contains such a psi. All critical angles of a branch
cut the circle into arcs on which feasibility cannot change. Every limit crossing toggles
its joint in or out of its range, so one evaluation of the joints at a reference arm angle
(the middle of the widest arc) and the parity of the crossings before each arc (7-bit masks,
XOR-accumulated) decide all arcs at once; rows with singular arm angles or coupled joints
(and numerically inconsistent parities) fall back to one evaluation per arc midpoint.
Adjacent feasible arcs are merged unless a singular arm angle separates them. Intervals
therefore end exactly where a joint equals its limit (or at a singular arm angle).
Degenerate poses where a joint does not depend on psi need no special case (the joint adds no
critical angle, and the reference evaluation decides).

Two faster implementations of the same sets decide the clean poses (almost all):
:mod:`kinematics._feasibility_events` (batches) and :mod:`kinematics._feasibility_scalar`
(one pose, plain floats). They treat each crossing as an event that enters or leaves the
joint's range (the sign of d theta / d psi at the root) and share the shoulder and wrist
crossings between the branches; a pose with a singular arm angle, coupled joints, a limit
touched tangentially, near-coincident critical angles or one on the seam goes to the parity
method above. Tests check that all three agree.

Conventions: psi in radians, about the reference of :attr:`FeasibleArmAngles.reference`:
``reference="z"`` uses psi_z except where the z reference is (near-)singular, where, as in
IK's ``"auto"``, psi_x is used; ``"x"`` always psi_x; ``"auto"`` as ``"z"``. Intervals are
closed, sorted, disjoint and lie in [-pi, pi]; an interval through +-pi is reported as two
pieces, ``[a, pi]`` and ``[-pi, b]``, by :meth:`FeasibleArmAngles.intervals`, and as one
unwrapped interval (``hi > pi``) by :meth:`FeasibleArmAngles.interval_containing`. A margin
shrinks every joint's range to ``[lower + margin, upper - margin]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import math

from . import _checks, _feasibility_events, _feasibility_scalar, _ik_scalar
from .errors import ArmangleError
from .joint_sinusoids import TANGENT_JOINTS, COSINE_JOINTS, joint_sinusoids, sinusoid, sinusoid_roots
from .reference_attitude import Status, parse_reference, self_motion_geometry

__all__ = ["ArmAngleIntervals", "FeasibleArmAngles", "feasible_arm_angles", "SINGULAR_ANGLE_TOLERANCE"]

#: An isolated psi is a singular arm angle where ``1 - |cos theta2|`` (or theta6) reaches
#: below this (the shoulder or wrist passes within ~1.4e-5 rad of its singularity).
SINGULAR_ANGLE_TOLERANCE = 1e-10

_TWO_PI = 2.0 * np.pi
_DEDUP = 1e-12


def _wrap_lower(x):
    """Wrap to [-pi, pi)."""
    return x - _TWO_PI * np.floor((x + np.pi) / _TWO_PI)


@dataclass(frozen=True)
class ArmAngleIntervals:
    """Feasible arm angles of one pose and branch: sorted disjoint closed intervals in [-pi, pi].

    ``intervals`` (K, 2) radians; ``singular`` (S,) singular arm angles (excluded).
    """

    intervals: np.ndarray
    singular: np.ndarray

    def contains(self, psi) -> np.ndarray:
        p = _wrap_lower(np.asarray(psi, dtype=float))
        inside = np.zeros(p.shape, dtype=bool)
        for lo, hi in self.intervals:
            inside |= (p >= lo) & (p <= hi)
            if hi >= np.pi:  # p is wrapped to [-pi, pi): pi itself arrives as -pi
                inside |= p == -np.pi
        for s in self.singular:
            inside &= np.abs(_wrap_lower(p - s + np.pi) - np.pi) > _DEDUP
        return inside

    @property
    def measure(self) -> float:
        """Total length of the feasible set, radians."""
        return float(np.sum(self.intervals[:, 1] - self.intervals[:, 0])) if len(self.intervals) else 0.0

    @property
    def empty(self) -> bool:
        return len(self.intervals) == 0

    def interval_containing(self, psi):
        """(lo, hi) of the interval containing psi, or None."""
        p = float(_wrap_lower(np.asarray(psi, dtype=float)))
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
    * ``reference`` (...): "z" or "x"; ``status`` (...): :class:`Status` per pose.
    """

    points: np.ndarray
    singular_point: np.ndarray
    feasible: np.ndarray
    count: np.ndarray
    reference: np.ndarray
    status: np.ndarray

    # --- arc bounds -----------------------------------------------------------------
    def _arc_bounds(self):
        k = np.arange(self.points.shape[-1])
        nxt = np.concatenate([self.points[..., 1:], np.full(self.points.shape[:-1] + (1,), np.nan)], axis=-1)
        last = k == (self.count[..., None] - 1)
        hi = np.where(last, self.points[..., :1] + _TWO_PI, nxt)
        valid = k < self.count[..., None]
        return self.points, hi, valid

    def measure(self) -> np.ndarray:
        """(..., 8) total feasible length, radians."""
        lo, hi, valid = self._arc_bounds()
        return np.sum(np.where(valid & self.feasible, hi - lo, 0.0), axis=-1)

    def _arc_of(self, psi):
        p = _wrap_lower(np.asarray(psi, dtype=float))[..., None, None]  # (..., 1, 1)
        lo, hi, valid = self._arc_bounds()
        le = valid & (lo <= p)
        k = np.sum(le, axis=-1) - 1
        k = np.where(k < 0, self.count - 1, k)
        return p[..., 0], np.maximum(k, 0)

    def contains(self, psi) -> np.ndarray:
        """(..., 8) bool: psi (...) is feasible for each branch (False at singular arm angles)."""
        p, k = self._arc_of(psi)
        ok = np.take_along_axis(self.feasible, k[..., None], -1)[..., 0] & (self.count > 0)
        near_sing = np.abs(_wrap_lower(self.points - p[..., None] + np.pi) - np.pi) <= _DEDUP
        return ok & ~np.any(near_sing & self.singular_point, axis=-1)

    def interval_containing(self, psi) -> np.ndarray:
        """(..., 8, 2) [lo, hi] of the feasible interval containing psi, unwrapped around psi
        (lo <= psi' <= hi with psi' = psi wrapped to [-pi, pi) plus a multiple of 2 pi); NaN where
        psi is infeasible; [-inf, inf] where the whole circle is feasible."""
        p, k = self._arc_of(psi)
        lo, hi, valid = self._arc_bounds()
        n = np.maximum(self.count, 1)
        K = self.points.shape[-1]
        feas = self.feasible & valid
        ok = np.take_along_axis(feas, k[..., None], -1)[..., 0]
        a_lo = np.take_along_axis(lo, k[..., None], -1)[..., 0]
        a_hi = np.take_along_axis(hi, k[..., None], -1)[..., 0]
        out_lo, out_hi = a_lo.copy(), a_hi.copy()
        full = np.all(feas | ~valid, axis=-1) & ~np.any(self.singular_point & valid, axis=-1) & (self.count > 0)
        # extend forward
        going = ok.copy()
        for step in range(1, K):
            j = (k + step) % n
            sing = np.take_along_axis(self.singular_point, j[..., None], -1)[..., 0]
            f = np.take_along_axis(feas, j[..., None], -1)[..., 0]
            going &= f & ~sing & (step < n)
            length = np.take_along_axis(hi - lo, j[..., None], -1)[..., 0]
            out_hi = np.where(going, out_hi + length, out_hi)
        going = ok.copy()
        for step in range(1, K):
            j = (k - step) % n
            jn = (j + 1) % n
            sing = np.take_along_axis(self.singular_point, jn[..., None], -1)[..., 0]
            f = np.take_along_axis(feas, j[..., None], -1)[..., 0]
            going &= f & ~sing & (step < n)
            length = np.take_along_axis(hi - lo, j[..., None], -1)[..., 0]
            out_lo = np.where(going, out_lo - length, out_lo)
        # unwrap so that the interval contains psi itself (psi below the first point lies on the last arc)
        res = np.stack([out_lo, out_hi], axis=-1)
        shift = np.where(p < a_lo, -_TWO_PI, 0.0)[..., None]
        res = res + shift
        res = np.where(full[..., None], np.array([-np.inf, np.inf]), res)
        contained = self.contains(psi)
        return np.where(contained[..., None], res, np.nan)

    def runs(self, max_runs: int = 6):
        """Merged feasible intervals of every pose and branch, vectorised.

        Returns ``(lo, hi)``, each (..., 8, R) with R <= ``max_runs``, NaN-padded: run r covers
        [lo, hi] with lo in [-pi, pi) and hi <= lo + 2 pi (a run through +-pi is one run with
        hi > pi). A branch feasible on the whole circle (and free of singular arm angles) has
        ``lo = -inf, hi = inf``.
        """
        lo_a, hi_a, valid = self._arc_bounds()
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
        return np.take_along_axis(hi_a, last % n, -1) + _TWO_PI * (last // n)

    def intervals(self, index=(), branch: int = 0) -> ArmAngleIntervals:
        """The merged intervals of pose ``index`` (a tuple into the batch) and branch row ``branch``."""
        index = index if isinstance(index, tuple) else (index,)
        sel = index + (branch,)
        n = int(self.count[sel])
        pts = self.points[sel][:n]
        sing = self.singular_point[sel][:n]
        feas = self.feasible[sel][:n]
        singular = pts[sing]
        if n == 0:
            return ArmAngleIntervals(np.zeros((0, 2)), singular)
        if feas.all() and not sing.any():
            return ArmAngleIntervals(np.array([[-np.pi, np.pi]]), singular)
        his = np.append(pts[1:], pts[0] + _TWO_PI)
        runs = []
        # start at an arc whose predecessor is infeasible or separated by a singular point
        start = next((k for k in range(n) if feas[k] and (not feas[k - 1] or sing[k])), None)
        if start is None:
            return ArmAngleIntervals(np.zeros((0, 2)), singular)
        k, visited = start, 0
        while visited < n:
            if feas[k] and (not feas[k - 1] or sing[k] or not runs or visited == 0):
                runs.append([pts[k] + (_TWO_PI if k < start else 0.0), his[k] + (_TWO_PI if k < start else 0.0)])
            elif feas[k]:
                runs[-1][1] = his[k] + (_TWO_PI if k < start else 0.0)
            k = (k + 1) % n
            visited += 1
        pieces = []
        for lo, hi in runs:
            lo_w = _wrap_lower(lo)
            hi_w = lo_w + (hi - lo)
            if hi_w > np.pi:
                pieces.append([lo_w, np.pi])
                pieces.append([-np.pi, hi_w - _TWO_PI])
            else:
                pieces.append([lo_w, hi_w])
        pieces = np.array(sorted(pieces))
        return ArmAngleIntervals(pieces, singular)


def _chain_arcs(arm, margin):
    """Start (7,) and length (7,) of each joint's allowed arc in chain angles."""
    lo = np.maximum(arm.lower + margin, -np.pi)
    hi = np.minimum(arm.upper - margin, np.pi)
    length = hi - lo
    start = np.where(arm.joint_sign > 0, lo, -hi) + arm.joint_offset
    return start, length


_REF = {True: np.array("x"), False: np.array("z")}
_STATUS_OK = np.array(Status.OK)
for _a in (*_REF.values(), _STATUS_OK):
    _a.setflags(write=False)


def _single_pose(arm, pose, reference, margin):
    """The plain-float fast path (:mod:`kinematics._feasibility_scalar`) for one (4, 4) pose, or None."""
    if not isinstance(pose, np.ndarray) or pose.shape != (4, 4):
        return None
    if isinstance(margin, (float, int)) and math.isfinite(margin) and margin >= 0:
        m = [float(margin)] * 7
    else:
        try:
            m = _checks.per_joint(margin, "margin")
        except ArmangleError:
            return None  # the batch path raises the typed error
        if np.any(m < 0):
            return None
        m = m.tolist()
    T = pose.tolist()
    if _ik_scalar.validate_pose_list(T, _checks.ROTATION_TOLERANCE) is not None:
        return None
    if arm.base is not None or arm.tool is not None:
        T = arm.flange_pose(pose).tolist()
    points, feasible, status, use_x = _feasibility_scalar.solve_single(arm, T, reference, m)
    if points is None:
        return None  # not OK (the batch path raises) or not clean (the batch path decides)
    count = [len(p) for p in points]
    K = max(count)
    P = np.full((8, K), np.nan)
    F = np.zeros((8, K), dtype=bool)
    for i in range(8):
        P[i, : count[i]] = points[i]
        F[i, : count[i]] = feasible[i]
    return FeasibleArmAngles(P, np.zeros((8, K), dtype=bool), F, np.array(count), _REF[use_x], _STATUS_OK)


def feasible_arm_angles(arm, pose, reference: str = "z", margin=0.0) -> FeasibleArmAngles:
    """Joint-limit-feasible arm angles of world <- TCP pose(s) (..., 4, 4), for all 8 branches.

    ``margin``: scalar or (7,) radians; the limits are shrunk by it. Returns
    :class:`FeasibleArmAngles` (batched). A single pose that cannot be solved raises the
    typed error of IK; in a batch such poses have no feasible arm angle and a status.
    """
    from .inverse import raise_for_status

    reference = parse_reference(reference)
    fast = _single_pose(arm, pose, reference, margin)
    if fast is not None:
        return fast
    T = _checks.as_pose(pose, "pose")
    m = _checks.per_joint(margin, "margin")
    if np.any(m < 0):
        raise ArmangleError(f"margin must be non-negative, got {m}")
    shape = T.shape[:-2]
    flange = arm.flange_pose(T).reshape(-1, 4, 4)
    geo_ref = "x" if reference == "x" else "auto"
    geo = self_motion_geometry(arm, flange, geo_ref)
    if T.ndim == 2:
        raise_for_status(geo.status.reshape(()))
    P, ok, count, unclean = _feasibility_events.event_arcs(arm, geo, m)
    ok &= (geo.status == Status.OK)[:, None, None]
    S = np.zeros(P.shape, dtype=bool)
    if np.any(unclean):  # the parity method decides these poses
        idx = np.flatnonzero(unclean)
        sub = _parity_arcs(arm, self_motion_geometry(arm, flange[idx], geo_ref), m)
        K = max(P.shape[-1], sub.points.shape[-1])
        pad = lambda a, fill: np.concatenate([a, np.full(a.shape[:-1] + (K - a.shape[-1],), fill, a.dtype)], -1)  # noqa: E731
        P, ok, S = pad(P, np.nan), pad(ok, False), pad(S, False)
        P[idx], ok[idx], S[idx] = pad(sub.points, np.nan), pad(sub.feasible, False), pad(sub.singular_point, False)
        count[idx] = sub.count
    K = P.shape[-1]
    return FeasibleArmAngles(
        P.reshape(shape + (8, K)), S.reshape(shape + (8, K)), ok.reshape(shape + (8, K)), count.reshape(shape + (8,)),
        np.where(geo.use_x, "x", "z").reshape(shape), geo.status.reshape(shape),
    )


def _parity_arcs(arm, geo, m) -> FeasibleArmAngles:
    """The parity method (see the module docstring) for a batch of poses' geometry."""
    js = joint_sinusoids(geo, arm.joint_offset)
    start, length = _chain_arcs(arm, m)
    bounds = np.stack([start, start + length], axis=-1)  # (7, 2) chain angles

    pts, sing = [], []
    # tangent-type joints: theta = scale * atan2(N, D) + shift = b  <=>  atan2(N, D) = wrap(b - shift) / scale
    tb = bounds[list(TANGENT_JOINTS)]  # (4, 2)
    scale = js.tan_scale[..., None]  # (..., 8, 4, 1)
    bw = tb - js.tan_shift[..., None]
    bw = np.pi - np.mod(np.pi - bw, _TWO_PI)  # (..., 8, 4, 2) in (-pi, pi]
    beta = bw / scale  # (..., 8, 4, 2)
    beta_ok = np.abs(beta) <= np.pi + 1e-15
    cb, sb = np.cos(beta)[..., None], np.sin(beta)[..., None]
    N, D = js.tan_num[..., None, :], js.tan_den[..., None, :]  # (..., 8, 4, 1, 3)
    roots = sinusoid_roots(N * cb - D * sb)  # (..., 8, 4, 2, 2)
    Nr = sinusoid(js.tan_num[..., None, None, :], roots)
    Dr = sinusoid(js.tan_den[..., None, None, :], roots)
    crossing = (Nr * np.sin(beta)[..., None] + Dr * np.cos(beta)[..., None]) > 0
    roots = np.where(crossing & beta_ok[..., None], roots, np.nan)
    pts.append(roots.reshape(roots.shape[:-3] + (-1,)))
    sing.append(np.zeros(pts[-1].shape, bool))
    jids = [np.broadcast_to(np.array(TANGENT_JOINTS)[:, None, None], roots.shape[-3:]).reshape(-1)]
    # the coupled (scaled) joints jump where atan2(N, D) passes pi
    jump = sinusoid_roots(-js.tan_num)  # N = 0
    Dj = sinusoid(js.tan_den[..., None, :], jump)
    jump = np.where((Dj < 0) & (np.abs(js.tan_scale) != 1.0)[..., None], jump, np.nan)
    pts.append(jump.reshape(jump.shape[:-2] + (-1,)))
    sing.append(np.ones(pts[-1].shape, bool))
    jids.append(np.full(pts[-1].shape[-1], -1))
    # cosine-type joints: theta = s acos(f) = b  <=>  f = cos b  (for s b >= 0)
    cbnd = bounds[list(COSINE_JOINTS)]  # (2, 2)
    cbw = np.pi - np.mod(np.pi - cbnd, _TWO_PI)
    f = js.cos_arg[..., None, :]  # (..., 8, 2, 1, 3)
    shift = np.zeros(cbw.shape + (3,))
    shift[..., 2] = np.cos(cbw)
    croots = sinusoid_roots(f - shift)  # (..., 8, 2, 2, 2)
    side_ok = (js.cos_sign[:, :, None] * cbw >= -1e-15) | (np.abs(cbw) >= np.pi - 1e-15)  # (8, 2, 2)
    croots = np.where(side_ok[..., None], croots, np.nan)
    pts.append(croots.reshape(croots.shape[:-3] + (-1,)))
    sing.append(np.zeros(pts[-1].shape, bool))
    jids.append(np.broadcast_to(np.array(COSINE_JOINTS)[:, None, None], croots.shape[-3:]).reshape(-1))
    # isolated singular arm angles: |f| reaches 1 at one psi
    fa, fb, fc = js.cos_arg[..., 0], js.cos_arg[..., 1], js.cos_arg[..., 2]
    amp = np.hypot(fa, fb)
    phi = np.arctan2(fa, fb)
    top = (np.abs(amp + fc - 1.0) < SINGULAR_ANGLE_TOLERANCE) & (amp > 1e-12)
    bottom = (np.abs(fc - amp + 1.0) < SINGULAR_ANGLE_TOLERANCE) & (amp > 1e-12)
    s_pts = np.stack([np.where(top, phi, np.nan), np.where(bottom, phi + np.pi, np.nan)], axis=-1)
    pts.append(s_pts.reshape(s_pts.shape[:-2] + (-1,)))
    sing.append(np.ones(pts[-1].shape, bool))
    jids.append(np.full(pts[-1].shape[-1], -1))

    P = _wrap_lower(np.concatenate(pts, axis=-1))
    S = np.concatenate(sing, axis=-1)
    order = np.argsort(P, axis=-1)
    P = np.take_along_axis(P, order, -1)
    S = np.take_along_axis(S, order, -1)
    jid = np.take_along_axis(np.broadcast_to(np.concatenate(jids), P.shape), order, -1)
    valid = ~np.isnan(P)
    # Feasibility by toggles (rows without singular or coupled joints): each limit crossing
    # toggles its joint in or out, so one evaluation of the joints at a reference arm angle and
    # the parity of the crossings before each arc decide every arc.
    toggle_rows = ~np.any(S & valid, axis=-1) & np.all(js.tan_scale == 1.0, axis=-1)
    # the joint states as 7-bit masks: bit j set = joint j inside its limits
    masks = np.where(valid & (jid >= 0), np.left_shift(1, np.maximum(jid, 0)), 0).astype(np.uint8)
    parity = np.bitwise_xor.accumulate(masks, axis=-1)  # (..., 8, Kr): toggles up to each point
    n_raw = valid.sum(axis=-1)
    toggle_rows &= parity[..., -1] == 0  # an odd count would be a numerical inconsistency
    nxt = np.concatenate([P[..., 1:], np.full(P.shape[:-1] + (1,), np.nan)], axis=-1)
    is_last = np.arange(P.shape[-1]) == (n_raw[..., None] - 1)
    gaps = np.where(is_last, P[..., :1] + _TWO_PI - P, nxt - P)
    gaps = np.where(valid, gaps, -1.0)
    g = np.argmax(gaps, axis=-1)
    psi_ref = np.where(n_raw > 0, np.take_along_axis(P, g[..., None], -1)[..., 0] + 0.5 * np.take_along_axis(gaps, g[..., None], -1)[..., 0], 0.0)
    psi_ref = _wrap_lower(np.nan_to_num(psi_ref))
    par_ref = np.take_along_axis(parity, g[..., None], -1)  # (..., 8, 1)
    ref_rows = np.flatnonzero(toggle_rows.reshape(-1))
    ref_mask = np.zeros(toggle_rows.size, dtype=np.uint8)
    if len(ref_rows):
        q_ref = arm.from_chain(js.chain_angles_at(ref_rows, psi_ref.reshape(-1)[ref_rows]))
        inside = (q_ref >= arm.lower + m) & (q_ref <= arm.upper - m)
        ref_mask[ref_rows] = (inside * (1 << np.arange(7))).sum(axis=-1).astype(np.uint8)
    ref_mask = ref_mask.reshape(toggle_rows.shape)[..., None]
    feas_after = (ref_mask ^ parity ^ par_ref) == 0x7F  # (..., 8, Kr)
    # merge near-duplicates (keep the singular flag); the arc starting at a run of equal
    # points has the state after the whole run
    dup = np.zeros(P.shape, bool)
    dup[..., 1:] = valid[..., 1:] & (np.abs(P[..., 1:] - P[..., :-1]) <= _DEDUP)
    idx = np.arange(P.shape[-1])
    starts_at = np.where(~dup, idx, P.shape[-1])
    next_start = np.minimum.accumulate(starts_at[..., ::-1], axis=-1)[..., ::-1]
    next_start = np.concatenate([next_start[..., 1:], np.full(P.shape[:-1] + (1,), P.shape[-1])], axis=-1)
    last_of_run = np.minimum(next_start - 1, np.maximum(n_raw[..., None] - 1, 0))
    feas_run = np.take_along_axis(feas_after, last_of_run, -1)
    S_prev = np.zeros(S.shape, bool)
    S_prev[..., :-1] = dup[..., 1:] & S[..., 1:]
    S = S | S_prev
    P = np.where(dup, np.nan, P)
    order = np.argsort(P, axis=-1)
    P = np.take_along_axis(P, order, -1)
    S = np.take_along_axis(S, order, -1) & ~np.isnan(P)
    feas_run = np.take_along_axis(feas_run, order, -1)
    count = np.sum(~np.isnan(P), axis=-1)
    # drop a last point that equals the first across the +-pi seam
    last = np.take_along_axis(P, np.maximum(count - 1, 0)[..., None], -1)[..., 0]
    seam = (count > 1) & (P[..., 0] + _TWO_PI - last <= _DEDUP)
    if np.any(seam):
        idx = np.maximum(count - 1, 0)[..., None]
        S0 = S[..., 0] | np.take_along_axis(S, idx, -1)[..., 0]
        np.put_along_axis(P, idx, np.where(seam[..., None], np.nan, np.take_along_axis(P, idx, -1)), -1)
        S[..., 0] = np.where(seam, S0, S[..., 0])
        count = count - seam
        toggle_rows &= ~seam
    # a branch without critical angles is one arc, the whole circle
    none = count == 0
    P[..., 0] = np.where(none, -np.pi, P[..., 0])
    feas_run[..., 0] = np.where(none, ref_mask[..., 0] == 0x7F, feas_run[..., 0])
    count = np.where(none, 1, count)
    K = max(int(count.max(initial=1)), 1)
    P, S, feas_run = P[..., :K], S[..., :K], feas_run[..., :K]

    arcs = FeasibleArmAngles(P, S, np.zeros(P.shape, bool), count, np.where(geo.use_x, "x", "z"), geo.status)
    lo, hi, valid = arcs._arc_bounds()
    valid &= (geo.status == Status.OK)[..., None, None]
    ok = np.where(toggle_rows[..., None], feas_run, False) & valid
    # the other rows (singular arm angles, coupled joints, seams): one evaluation per arc midpoint
    flat_valid = (valid & ~toggle_rows[..., None]).reshape(-1, K)
    rows, arc = np.nonzero(flat_valid)
    if len(rows):
        mid = 0.5 * (lo.reshape(-1, K)[rows, arc] + hi.reshape(-1, K)[rows, arc])
        q = arm.from_chain(js.chain_angles_at(rows, mid))  # (M, 7)
        flat_ok = ok.reshape(-1, K).copy()
        flat_ok[rows, arc] = np.all((q >= arm.lower + m) & (q <= arm.upper - m), axis=-1)
        ok = flat_ok.reshape(valid.shape)
    return FeasibleArmAngles(P, S, ok, count, arcs.reference, geo.status)
