"""The parity method of the feasible arm angles: the general (fallback) method.

Every joint is a closed-form function of psi (:mod:`kinematics.feasibility.sinusoids`). A
joint meets a limit b where

* tangent type, ``theta = atan2(N, D)``: ``N cos b - D sin b = 0`` with ``N sin b + D cos b > 0``;
* cosine type, ``theta = s acos(f)``: ``f = cos b``;

both roots of sinusoids, solved in closed form. Further critical arm angles are the singular
arm angles, where a tangent-type joint's numerator and denominator vanish together (the
joint jumps there). All critical angles of a branch cut the circle into arcs on which
feasibility cannot change. Every limit crossing toggles its joint in or out of its range, so
one evaluation of the joints at a reference arm angle (the middle of the widest arc) and the
parity of the crossings before each arc (7-bit masks, XOR-accumulated) decide all arcs at
once; rows with singular arm angles or coupled joints (and numerically inconsistent
parities) fall back to one evaluation per arc midpoint.
"""

from __future__ import annotations

import numpy as np

from ..angles import TWO_PI, wrap_angle, wrap_lower
from ..errors import Status
from .limits import DEDUP, SINGULAR_ANGLE_TOLERANCE, joint_arcs
from .result import FeasibleArmAngles
from .sinusoids import COSINE_JOINTS, TANGENT_JOINTS, joint_sinusoids, sinusoid, sinusoid_roots

__all__ = ["parity_arcs"]


def _limit_bounds(arm, m):
    """(7, 2) chain angles of each joint's two limit crossings (NaN for a joint whose arc is
    the full circle, as the event method has it: ``FULL_SLACK``)."""
    arcs = joint_arcs(arm, m)
    return np.array([[np.nan, np.nan] if a.full else [a.start, a.start + a.length] for a in arcs])


def _inside(arm, q, m) -> np.ndarray:
    """(..., 7) joints of q (..., 7) inside their windows shrunk by m (a full arc's always)."""
    full = np.array([a.full for a in joint_arcs(arm, m)])
    return ((q >= arm.joint_window[0] + m) & (q <= arm.joint_window[1] - m)) | full


def _critical_angles(js, bounds):
    """Sorted critical arm angles P (..., 8, Kr) in [-pi, pi), NaN-padded, their singular flags
    S and the joint each crosses (``jid``, -1 for singular arm angles)."""
    pts, sing, jids = [], [], []
    # tangent-type joints: theta = scale * atan2(N, D) + shift = b  <=>  atan2(N, D) = wrap(b - shift) / scale
    bw = wrap_angle(bounds[list(TANGENT_JOINTS)] - js.tan_shift[..., None])  # (..., 8, 4, 2)
    beta = bw / js.tan_scale[..., None]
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
    jids.append(np.broadcast_to(np.array(TANGENT_JOINTS)[:, None, None], roots.shape[-3:]).reshape(-1))
    # the coupled (scaled) joints jump where atan2(N, D) passes pi
    jump = sinusoid_roots(-js.tan_num)  # N = 0
    Dj = sinusoid(js.tan_den[..., None, :], jump)
    jump = np.where((Dj < 0) & (np.abs(js.tan_scale) != 1.0)[..., None], jump, np.nan)
    pts.append(jump.reshape(jump.shape[:-2] + (-1,)))
    sing.append(np.ones(pts[-1].shape, bool))
    jids.append(np.full(pts[-1].shape[-1], -1))
    # cosine-type joints: theta = s acos(f) = b  <=>  f = cos b  (for s b >= 0)
    cbw = wrap_angle(bounds[list(COSINE_JOINTS)])  # (2, 2)
    shift = np.zeros(cbw.shape + (3,))
    shift[..., 2] = np.cos(cbw)
    croots = sinusoid_roots(js.cos_arg[..., None, :] - shift)  # (..., 8, 2, 2, 2)
    side_ok = (js.cos_sign[:, :, None] * cbw >= -1e-15) | (np.abs(cbw) >= np.pi - 1e-15)  # (8, 2, 2)
    croots = np.where(side_ok[..., None], croots, np.nan)
    pts.append(croots.reshape(croots.shape[:-3] + (-1,)))
    sing.append(np.zeros(pts[-1].shape, bool))
    jids.append(np.broadcast_to(np.array(COSINE_JOINTS)[:, None, None], croots.shape[-3:]).reshape(-1))
    # isolated singular arm angles: |f| reaches 1 at one psi
    fa, fb, fc = js.cos_arg[..., 0], js.cos_arg[..., 1], js.cos_arg[..., 2]
    amp, phi = np.hypot(fa, fb), np.arctan2(fa, fb)
    top = (np.abs(amp + fc - 1.0) < SINGULAR_ANGLE_TOLERANCE) & (amp > 1e-12)
    bottom = (np.abs(fc - amp + 1.0) < SINGULAR_ANGLE_TOLERANCE) & (amp > 1e-12)
    s_pts = np.stack([np.where(top, phi, np.nan), np.where(bottom, phi + np.pi, np.nan)], axis=-1)
    pts.append(s_pts.reshape(s_pts.shape[:-2] + (-1,)))
    sing.append(np.ones(pts[-1].shape, bool))
    jids.append(np.full(pts[-1].shape[-1], -1))
    P = wrap_lower(np.concatenate(pts, axis=-1))
    order = np.argsort(P, axis=-1)
    S = np.take_along_axis(np.concatenate(sing, axis=-1), order, -1)
    jid = np.take_along_axis(np.broadcast_to(np.concatenate(jids), P.shape), order, -1)
    return np.take_along_axis(P, order, -1), S, jid


def _toggle_states(arm, js, P, S, jid, m):
    """Feasibility after each critical angle from the parities (rows without singular arm
    angles or coupled joints): (toggle_rows (..., 8), feas_after (..., 8, Kr), ref_mask
    (..., 8, 1) the joints inside at the reference arm angle as 7-bit masks, n_raw (..., 8))."""
    valid = ~np.isnan(P)
    toggle_rows = ~np.any(S & valid, axis=-1) & np.all(js.tan_scale == 1.0, axis=-1)
    # bit j set = joint j inside its limits
    masks = np.where(valid & (jid >= 0), np.left_shift(1, np.maximum(jid, 0)), 0).astype(np.uint8)
    parity = np.bitwise_xor.accumulate(masks, axis=-1)  # toggles up to each point
    n_raw = valid.sum(axis=-1)
    toggle_rows &= parity[..., -1] == 0  # an odd count would be a numerical inconsistency
    nxt = np.concatenate([P[..., 1:], np.full(P.shape[:-1] + (1,), np.nan)], axis=-1)
    is_last = np.arange(P.shape[-1]) == (n_raw[..., None] - 1)
    gaps = np.where(valid, np.where(is_last, P[..., :1] + TWO_PI - P, nxt - P), -1.0)
    g = np.argmax(gaps, axis=-1)[..., None]
    psi_ref = np.take_along_axis(P, g, -1)[..., 0] + 0.5 * np.take_along_axis(gaps, g, -1)[..., 0]
    psi_ref = wrap_lower(np.nan_to_num(np.where(n_raw > 0, psi_ref, 0.0)))
    par_ref = np.take_along_axis(parity, g, -1)  # (..., 8, 1)
    ref_rows = np.flatnonzero(toggle_rows.reshape(-1))
    ref_mask = np.zeros(toggle_rows.size, dtype=np.uint8)
    if len(ref_rows):
        q_ref = arm.from_chain(js.chain_angles_at(ref_rows, psi_ref.reshape(-1)[ref_rows]))
        inside = _inside(arm, q_ref, m)
        ref_mask[ref_rows] = (inside * (1 << np.arange(7))).sum(axis=-1).astype(np.uint8)
    ref_mask = ref_mask.reshape(toggle_rows.shape)[..., None]
    return toggle_rows, (ref_mask ^ parity ^ par_ref) == 0x7F, ref_mask, n_raw


def _merge_duplicates(P, S, feas_after, n_raw, toggle_rows, ref_mask):
    """Merge near-duplicate critical angles (keeping the singular flag; the arc after a run of
    equal points has the state after the whole run) and a point equal to the first across the
    seam. Returns (P, S, feasible, count, toggle_rows), trimmed to the longest row."""
    valid = ~np.isnan(P)
    dup = np.zeros(P.shape, bool)
    dup[..., 1:] = valid[..., 1:] & (np.abs(P[..., 1:] - P[..., :-1]) <= DEDUP)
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
    last = np.take_along_axis(P, np.maximum(count - 1, 0)[..., None], -1)[..., 0]
    seam = (count > 1) & (P[..., 0] + TWO_PI - last <= DEDUP)
    if np.any(seam):
        idx = np.maximum(count - 1, 0)[..., None]
        S0 = S[..., 0] | np.take_along_axis(S, idx, -1)[..., 0]
        np.put_along_axis(P, idx, np.where(seam[..., None], np.nan, np.take_along_axis(P, idx, -1)), -1)
        S[..., 0] = np.where(seam, S0, S[..., 0])
        count = count - seam
        toggle_rows = toggle_rows & ~seam
    # a branch without critical angles is one arc, the whole circle
    none = count == 0
    P[..., 0] = np.where(none, -np.pi, P[..., 0])
    feas_run[..., 0] = np.where(none, ref_mask[..., 0] == 0x7F, feas_run[..., 0])
    count = np.where(none, 1, count)
    K = max(int(count.max(initial=1)), 1)
    return P[..., :K], S[..., :K], feas_run[..., :K], count, toggle_rows


def _nowhere(geo) -> FeasibleArmAngles:
    """No arm angle feasible for any branch: one infeasible arc, the whole circle."""
    shape = geo.status.shape + (8, 1)
    return FeasibleArmAngles(np.full(shape, -np.pi), np.zeros(shape, bool), np.zeros(shape, bool),
                             np.ones(shape[:-1], dtype=np.int64), np.where(geo.use_x, "x", "z"), geo.status,
                             np.full(geo.status.shape, "parity"))


def parity_arcs(arm, geo, m) -> FeasibleArmAngles:
    """The parity method for a batch of poses' :class:`~kinematics.geometry.SelfMotionGeometry`
    with the limits shrunk by ``m`` (7,) radians; see the module docstring."""
    js = joint_sinusoids(geo, arm.joint_offset)
    if any(a.empty for a in joint_arcs(arm, m)):  # a margin wider than half a joint's range
        return _nowhere(geo)
    P, S, jid = _critical_angles(js, _limit_bounds(arm, m))
    toggle_rows, feas_after, ref_mask, n_raw = _toggle_states(arm, js, P, S, jid, m)
    P, S, feas_run, count, toggle_rows = _merge_duplicates(P, S, feas_after, n_raw, toggle_rows, ref_mask)
    K = P.shape[-1]
    method = np.full(geo.status.shape, "parity")
    reference = np.where(geo.use_x, "x", "z")
    arcs = FeasibleArmAngles(P, S, np.zeros(P.shape, bool), count, reference, geo.status, method)
    lo, hi, valid = arcs.arc_bounds()
    valid &= (geo.status == Status.OK)[..., None, None]
    ok = np.where(toggle_rows[..., None], feas_run, False) & valid
    # the other rows (singular arm angles, coupled joints, seams): one evaluation per arc midpoint
    rows, arc = np.nonzero((valid & ~toggle_rows[..., None]).reshape(-1, K))
    if len(rows):
        mid = 0.5 * (lo.reshape(-1, K)[rows, arc] + hi.reshape(-1, K)[rows, arc])
        q = arm.from_chain(js.chain_angles_at(rows, mid))  # (M, 7)
        flat_ok = ok.reshape(-1, K).copy()
        flat_ok[rows, arc] = np.all(_inside(arm, q, m), axis=-1)
        ok = flat_ok.reshape(valid.shape)
    return FeasibleArmAngles(P, S, ok, count, reference, geo.status, method)
