"""Batch fast path of the feasible arm angles: limit-crossing *events*, vectorised.

The method of :mod:`kinematics.feasibility.scalar` (which explains it) on arrays of poses:
the 8 branches share 4 shoulder and 4 wrist event lists; one line ``N cos b - D sin b = 0``
gives the crossings of a tangent-type joint for both signs; each crossing enters or leaves the
joint's range by the sign of d theta / d psi; a cumulative sum over the sorted events of a
branch counts the joints inside.

Poses that are not clean (an isolated singular arm angle, coupled joints, a limit touched
tangentially, events that do not alternate, two critical angles within 1e-12 or one on the
+-pi seam) are flagged; :func:`kinematics.feasibility.feasible_arm_angles` hands them to the
parity method (:mod:`kinematics.feasibility.parity`). Layout: pose-level arrays ``(N,)``, elbow-level ``(N, 2)`` (elbow last),
event slots in the last axis.
"""

from __future__ import annotations

import numpy as np

from ..angles import TWO_PI as _TWO_PI
from ..angles import wrap_about, wrap_lower
from .limits import DEDUP as _DEDUP
from .limits import DEGENERATE_TOLERANCE as _DEGENERATE
from .limits import DOUBLE_ROOT as _DOUBLE_ROOT
from .limits import FLAT_SINUSOID, joint_arcs
from .limits import SINGULAR_ANGLE_TOLERANCE as _SINGULAR_ANGLE_TOLERANCE

__all__ = ["event_arcs"]

_PI = np.pi


def _roots(a, b, c):
    """Roots (..., 2) in [-pi, pi) of a sin + b cos + c (NaN where none) and an unclean mask (...)."""
    R = np.hypot(a, b)
    flat = R <= FLAT_SINUSOID
    ratio = -c / np.where(flat, 1.0, R)
    unclean = (flat & (np.abs(c) <= 1e-12)) | (~flat & (np.abs(ratio) > 1.0 - _DOUBLE_ROOT) & (np.abs(ratio) <= 1.0 + 1e-12))
    ok = ~flat & (np.abs(ratio) <= 1.0 - _DOUBLE_ROOT)
    phi = np.arctan2(a, b)
    d = np.arccos(np.clip(ratio, -1.0, 1.0))
    r = np.stack([phi - d, phi + d], axis=-1)
    r = wrap_lower(r)
    return np.where(ok[..., None], r, np.nan), unclean


def _inside(joint, theta):
    """Chain angles theta (any shape) inside the joint's range (a :class:`JointArc`)."""
    q = wrap_about(joint.sign * (theta - joint.offset), joint.center)
    return (q >= joint.lo) & (q <= joint.hi)


def _finish(psi, delta, const_theta, joint):
    """Per sign: events (..., 4) psi and delta, inside-at--pi (...), unclean (...)."""
    out = []
    for k in range(2):
        p, d = psi[k], delta[k]
        shape = p.shape[:-1]
        if joint.empty:
            out.append((p, d, np.zeros(shape, dtype=np.int8), np.zeros(shape, bool)))
            continue
        order = np.argsort(p, axis=-1)
        ps = np.take_along_axis(p, order, -1)
        ds = np.take_along_axis(d, order, -1)
        n = np.sum(~np.isnan(ps), axis=-1)
        pair = np.arange(ps.shape[-1] - 1) < (n[..., None] - 1)
        unclean = (n % 2 == 1) | np.any(pair & (ds[..., 1:] == ds[..., :-1]), axis=-1)
        if joint.full:
            init = np.ones(shape, dtype=np.int8)
        else:
            init = np.where(n > 0, ds[..., 0] < 0, _inside(joint, const_theta[k])).astype(np.int8)
        out.append((p, d, init, unclean))
    return out


def _tangent(N, D, joint):
    """Events of theta = atan2(sigma N, sigma D), sigma = +1 and -1; N, D = [sin, cos, const] arrays."""
    na, nb, nc = N
    da, db, dc = D
    shape = np.broadcast_shapes(na.shape, da.shape)
    psi = [np.full(shape + (4,), np.nan), np.full(shape + (4,), np.nan)]
    delta = [np.zeros(shape + (4,), np.int8), np.zeros(shape + (4,), np.int8)]
    unclean = np.zeros(shape, bool)
    if not joint.full and not joint.empty:
        for i, (_b, cb, sb, is_start) in enumerate(joint.ends):
            r, bad = _roots(na * cb - da * sb, nb * cb - db * sb, nc * cb - dc * sb)
            unclean |= bad
            s, c = np.sin(r), np.cos(r)
            Nr = na[..., None] * s + nb[..., None] * c + nc[..., None]
            Dr = da[..., None] * s + db[..., None] * c + dc[..., None]
            der = (na[..., None] * c - nb[..., None] * s) * Dr - Nr * (da[..., None] * c - db[..., None] * s)
            valid = ~np.isnan(r)
            unclean |= np.any(valid & (np.abs(der) < 1e-12), axis=-1)
            plus = (Nr * sb + Dr * cb) > 0
            d = np.where((der > 0) == is_start, 1, -1).astype(np.int8)
            for k, mine in ((0, plus), (1, ~plus)):
                sel = valid & mine
                psi[k][..., 2 * i: 2 * i + 2] = np.where(sel, r, np.nan)
                delta[k][..., 2 * i: 2 * i + 2] = np.where(sel, d, 0)
    const = [np.arctan2(sg * (nb + nc), sg * (db + dc)) for sg in (1.0, -1.0)]
    res = _finish(psi, delta, const, joint)
    return res, unclean


def _cosine(f, joint):
    """Events of theta = sigma acos(f), sigma = +1 and -1."""
    fa, fb, fc = f
    shape = fa.shape
    amp = np.hypot(fa, fb)
    unclean = (amp < _DEGENERATE) & (np.abs(np.abs(fc) - 1.0) < _DEGENERATE)
    unclean |= (amp > 1e-12) & (
        (np.abs(amp + fc - 1.0) < _SINGULAR_ANGLE_TOLERANCE) | (np.abs(fc - amp + 1.0) < _SINGULAR_ANGLE_TOLERANCE)
    )
    psi = [np.full(shape + (4,), np.nan), np.full(shape + (4,), np.nan)]
    delta = [np.zeros(shape + (4,), np.int8), np.zeros(shape + (4,), np.int8)]
    if not joint.full and not joint.empty:
        for i, (b, cb, _sb, is_start) in enumerate(joint.ends):
            if 0.0 < b < _PI:
                k, sigma = 0, 1.0
            elif -_PI < b < 0.0:
                k, sigma = 1, -1.0
            else:
                continue
            r, bad = _roots(fa, fb, fc - cb)
            unclean |= bad
            d1 = fa[..., None] * np.cos(r) - fb[..., None] * np.sin(r)
            valid = ~np.isnan(r)
            unclean |= np.any(valid & (np.abs(d1) < 1e-12), axis=-1)
            psi[k][..., 2 * i: 2 * i + 2] = r
            delta[k][..., 2 * i: 2 * i + 2] = np.where(valid, np.where((-sigma * d1 > 0) == is_start, 1, -1), 0)
    c0 = np.arccos(np.clip(fb + fc, -1.0, 1.0))
    res = _finish(psi, delta, [c0, -c0], joint)
    return res, unclean


def event_arcs(arm, geo, margin) -> tuple:
    """Arcs of all 8 branches for a flat batch (N,) of poses of a :class:`SelfMotionGeometry`.

    Returns ``(points, feasible, count, unclean)``: (N, 8, K) sorted critical arm angles
    (NaN-padded), (N, 8, K) feasibility of the arc after each point, (N, 8) arc counts and
    (N,) the poses that need the parity method (their other outputs are meaningless).
    """
    joints = joint_arcs(arm, margin)
    F, R7 = geo.F, geo.R7
    ux, uy, uz = F[:, 0, 0], F[:, 1, 0], F[:, 2, 0]
    nx, ny, nz = F[:, 0, 1], F[:, 1, 1], F[:, 2, 1]
    bx, by, bz = F[:, 0, 2], F[:, 1, 2], F[:, 2, 2]
    ca, sa = geo.cos_alpha, geo.sin_alpha
    e = lambda v: v[:, None]  # noqa: E731  pose level -> elbow level
    # shoulder: theta1 = atan2(-o3y, -o3x), theta2 = acos(o3z); o3 = [-sa b, -sa n, -ca w]
    (sh1, un1) = _tangent((sa * by, sa * ny, ca * uy), (sa * bx, sa * nx, ca * ux), joints[0])
    (sh2, un2) = _cosine((-sa * bz, -sa * nz, -ca * uz), joints[1])
    cg, sg = geo.cos_gamma, geo.sin_gamma  # (N, 2)
    cgca, sgca, cgsa, sgsa = cg * e(ca), sg * e(ca), cg * e(sa), sg * e(sa)
    # theta3 = atan2(-a3z, n3z); n3 = [-cg ca b - sg n, -cg ca n + sg b, cg sa w], a3 = [-sg ca b + cg n, -sg ca n - cg b, sg sa w]
    (sh3, un3) = _tangent(
        (sgca * e(bz) - cg * e(nz), sgca * e(nz) + cg * e(bz), -sgsa * e(uz)),
        (-cgca * e(bz) - sg * e(nz), -cgca * e(nz) + sg * e(bz), cgsa * e(uz)),
        joints[2],
    )
    dots = []
    for j in range(3):
        cx, cy, cz = R7[:, 0, j], R7[:, 1, j], R7[:, 2, j]
        dots.append((e(ux * cx + uy * cy + uz * cz), e(nx * cx + ny * cy + nz * cz), e(bx * cx + by * cy + bz * cz)))
    o_dot = [(-e(sa) * bd, -e(sa) * nd, -e(ca) * ud) for ud, nd, bd in dots]
    n_dot = [(-cgca * bd - sg * nd, -cgca * nd + sg * bd, cgsa * ud) for ud, nd, bd in dots]
    u2, n2, b2 = dots[2]
    m12 = (-sgca * b2 + cg * n2, -sgca * n2 - cg * b2, sgsa * u2)
    s4, c4 = np.sin(geo.theta4), np.cos(geo.theta4)
    m02 = tuple(c4 * x + s4 * y for x, y in zip(n_dot[2], o_dot[2]))
    m22 = tuple(s4 * x - c4 * y for x, y in zip(n_dot[2], o_dot[2]))
    minus_m20 = tuple(c4 * y - s4 * x for x, y in zip(n_dot[0], o_dot[0]))
    m21 = tuple(s4 * x - c4 * y for x, y in zip(n_dot[1], o_dot[1]))
    (wr5, un5) = _tangent(m12, m02, joints[4])
    (wr6, un6) = _cosine(m22, joints[5])
    (wr7, un7) = _tangent(m21, minus_m20, joints[6])
    t4 = np.where(geo.theta4 <= -_PI, _PI, geo.theta4)
    elbow_ok = _inside(joints[3], t4)  # (N, 2)
    unclean = un1 | un2 | np.any(un3 | un5 | un6 | un7, axis=-1)

    n = len(ux)
    groups_s = [_stack_sign(sh1, False, n), _stack_sign(sh2, False, n), _stack_sign(sh3, True, n)]
    groups_w = [_stack_sign(wr5, True, n), _stack_sign(wr6, True, n), _stack_sign(wr7, True, n)]
    for g in groups_s + groups_w:
        unclean |= np.any(g[3], axis=(1, 2))
    psi, feasible, count, unclean_sweep = _sweep(n, groups_s, groups_w, elbow_ok)
    return psi, feasible, count, unclean | unclean_sweep


def _stack_sign(parts, per_elbow, n):
    """(N, 2e, 2sigma, slots) psi, delta; (N, 2e, 2sigma) init and unclean of a joint's events
    (``per_elbow``: the joint depends on the elbow solution; else broadcast over it)."""
    ps = np.stack([p[0] for p in parts], axis=-2)  # (..., 2sigma, 4)
    ds = np.stack([p[1] for p in parts], axis=-2)
    ini = np.stack([p[2] for p in parts], axis=-1)
    unc = np.stack([p[3] for p in parts], axis=-1)
    if not per_elbow:
        ps, ds = np.broadcast_to(ps[:, None], (n, 2) + ps.shape[1:]), np.broadcast_to(ds[:, None], (n, 2) + ds.shape[1:])
        ini, unc = np.broadcast_to(ini[:, None], (n, 2, 2)), np.broadcast_to(unc[:, None], (n, 2, 2))
    return ps, ds, ini, unc


def _sweep(n, groups_s, groups_w, elbow_ok):
    """The sweep over the sorted events of every branch: (points, feasible, count) as
    :func:`event_arcs` returns them, and the poses (N,) with critical angles too close."""
    sh_psi = np.concatenate([g[0] for g in groups_s], axis=-1)  # (N, 2e, 2s, 12)
    sh_d = np.concatenate([g[1] for g in groups_s], axis=-1)
    sh_in = sum(g[2].astype(np.int16) for g in groups_s)  # (N, 2e, 2s)
    wr_psi = np.concatenate([g[0] for g in groups_w], axis=-1)  # (N, 2e, 2w, 12)
    wr_d = np.concatenate([g[1] for g in groups_w], axis=-1)
    wr_in = sum(g[2].astype(np.int16) for g in groups_w)
    S = sh_psi.shape[-1]
    shape = (n, 2, 2, 2, S + wr_psi.shape[-1])
    psi = np.empty(shape)
    psi[..., :S] = sh_psi[:, :, :, None, :]
    psi[..., S:] = wr_psi[:, :, None, :, :]
    dl = np.empty(shape, np.int16)
    dl[..., :S] = sh_d[:, :, :, None, :]
    dl[..., S:] = wr_d[:, :, None, :, :]
    init = (sh_in[:, :, :, None] + wr_in[:, :, None, :]).reshape(n, 8)
    psi, dl = psi.reshape(n, 8, -1), dl.reshape(n, 8, -1)
    ok4 = np.repeat(elbow_ok, 4, axis=1)  # (N, 8): rows 4 e + 2 s + w
    order = np.argsort(psi, axis=-1)
    psi = np.take_along_axis(psi, order, -1)
    dl = np.take_along_axis(dl, order, -1)
    count = np.sum(~np.isnan(psi), axis=-1)  # (N, 8)
    K = max(int(count.max(initial=0)), 1)
    psi, dl = psi[..., :K], dl[..., :K]
    inside = init[..., None] + np.cumsum(dl, axis=-1)
    feasible = (inside == 6) & ok4[..., None]
    # two critical angles within 1e-12 of each other, or across the seam: the parity method decides
    close = np.abs(psi[..., 1:] - psi[..., :-1]) <= _DEDUP
    last = np.take_along_axis(psi, np.maximum(count - 1, 0)[..., None], -1)[..., 0]
    seam = (count > 1) & (psi[..., 0] + _TWO_PI - last <= _DEDUP)
    unclean = np.any(close, axis=(1, 2)) | np.any(seam, axis=1)
    none = count == 0
    psi[..., 0] = np.where(none, -_PI, psi[..., 0])
    feasible[..., 0] = np.where(none, (init == 6) & ok4, feasible[..., 0])
    count = np.where(none, 1, count)
    return psi, feasible, count, unclean
