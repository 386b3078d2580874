"""The arm angles at which the arm's body keeps out of every keep-out shape, per pose and
elbow solution, and their intersection with the joint-limit-feasible arcs.

Which pairs are exact (closed form, to rounding at the interval ends) and which certified:

==========================  ======  ======  ===========================  ==========================
body part                   Plane   Sphere  Cylinder                     Box
==========================  ======  ======  ===========================  ==========================
capsules (upper, forearm)   exact   cert.   certified                    certified
elbow ball of radius r > 0  exact   exact   exact (unbounded); cert.     certified
elbow point (r = 0)         exact   exact   exact                        exact
==========================  ======  ======  ===========================  ==========================

"exact": the breakpoints are the roots of the clearance's trigonometric polynomial (a capsule
keeps clear of a plane where both its end circles do; an elbow circle of a sphere or a
vertical cylinder where a polynomial of degree 1 or 2 in psi is >= 0; of a box, r = 0,
where one of its six slab sinusoids is). "certified": :func:`kinematics.obstacles.arcs.certified_arcs`,
never clear where the capsule touches the shape, and short of the true set by at most
``CERTIFIED_TOLERANCE`` (1 mrad) at each boundary.

The body does not depend on the shoulder or wrist sign of a branch, only on its elbow: the
sets are computed for the two elbow solutions and shared by the four branches of each.
"""

from __future__ import annotations

import numpy as np

from ..branches import BRANCHES
from ..feasibility.result import FeasibleArmAngles
from ..feasibility.sinusoids import sinusoid_roots
from ..geometry import self_motion_geometry
from ..validation import as_pose
from .arcs import ArcSet, arc_flags, certified_arcs, compact, exact_arcs, intersect, sorted_union, trig2_roots
from .body import ArmBody, arm_body, body_circles
from .shapes import Box, Cylinder, Plane, Sphere, as_keep_out, segment_distance
from .single import single_pose_keep_out

__all__ = ["clear_sets", "with_keep_out", "restricted_to", "capsule_clearance", "keep_out_of"]

_ELBOW = (BRANCHES[:, 1] > 0).astype(int)


def _at(C, U, V, rows, psi, i):
    """Point i of rows ``rows`` at psi, (..., 3) (rows and psi broadcast)."""
    c, s = np.cos(psi)[..., None], np.sin(psi)[..., None]
    return C[rows, i] + U[rows, i] * c + V[rows, i] * s


def _sinusoid_of(C, U, V, i, normal, offset):
    """Coefficients (R, 3) [a, b, c] of ``normal . P_i(psi) - offset`` as a sin + b cos + c."""
    return np.stack([V[:, i] @ normal, U[:, i] @ normal, C[:, i] @ normal - offset], axis=-1)


def _dot2(X, Y):
    """Coefficients (c0, a1, b1, a2, b2) of ``X(psi) . Y(psi)`` for ``X = X0 + X1 cos + X2 sin``
    given as (X0, X1, X2) (each (R, d)), Y alike: a trigonometric polynomial of degree 2."""
    d = lambda u, v: np.sum(u * v, axis=-1)  # noqa: E731
    (x0, x1, x2), (y0, y1, y2) = X, Y
    return (d(x0, y0) + 0.5 * (d(x1, y1) + d(x2, y2)), d(x0, y1) + d(x1, y0), d(x0, y2) + d(x2, y0),
            0.5 * (d(x1, y1) - d(x2, y2)), 0.5 * (d(x1, y2) + d(x2, y1)))


def _fixed_end(capsule):
    """(fixed end, moving end) of a capsule with one end on the axis (S or W), else None."""
    i, j, _ = capsule
    if i != j and (i in (0, 3)) != (j in (0, 3)):
        return (i, j) if i in (0, 3) else (j, i)
    return None


def _sphere_cone_roots(shape, C, U, V, capsule):
    """Roots (R, 2) for a capsule from a fixed end A to a moving end B (|B - A| = L constant)
    and a sphere: at fixed |c - A| = D the distance of c to the segment grows with the angle
    theta between B - A and c - A, so it is below R' exactly where cos theta > cos theta*,
    a sinusoid in psi (theta* where the distance is R': the foot inside, D sin theta = R', or
    beyond B, |c - B| = R')."""
    A, B = _fixed_end(capsule)
    Rp = shape.radius + capsule[2]
    cA = shape.center - C[:, A]
    D = np.linalg.norm(cA, axis=-1)
    L = np.linalg.norm(C[:, B] - C[:, A] + U[:, B], axis=-1)  # |B - A| at psi = 0 (the same at every psi)
    foot = np.sqrt(np.maximum(D * D - Rp * Rp, 0.0)) <= L
    cos_t = np.where(foot, np.sqrt(np.maximum(1.0 - (Rp / np.where(D > 0, D, 1.0)) ** 2, 0.0)),
                     (D * D + L * L - Rp * Rp) / np.where(D * L > 0, 2.0 * D * L, 1.0))
    coef = np.stack([np.sum(V[:, B] * cA, -1), np.sum(U[:, B] * cA, -1),
                     np.sum((C[:, B] - C[:, A]) * cA, -1) - L * D * cos_t], -1)
    return sinusoid_roots(coef)


def _column_roots(shape, C, U, V, capsule):
    """Roots (R, 8) for a capsule with a fixed end A and an unbounded vertical cylinder. In the
    horizontal plane the axis's distance to the segment is continuous in psi and equals the end
    B's distance, the distance to the segment's line (its foot inside) or the constant distance
    of A: it crosses R' only where one of the first two does, each a trigonometric polynomial of
    degree 2 in psi (where the foot leaves the segment, the distance does not jump)."""
    A, B = _fixed_end(capsule)
    Rp = shape.radius + capsule[2]
    AB = (C[:, B, :2] - C[:, A, :2], U[:, B, :2], V[:, B, :2])
    cA0 = shape.center[:2] - C[:, A, :2]
    cB = (shape.center[:2] - C[:, B, :2], -U[:, B, :2], -V[:, B, :2])
    cross = tuple((x[..., 0] * cA0[..., 1] - x[..., 1] * cA0[..., 0])[..., None] for x in AB)
    ab, bb = np.array(_dot2(AB, AB)), np.array(_dot2(cB, cB))
    bb[0] -= Rp * Rp
    polys = np.stack([bb, Rp * Rp * ab - np.array(_dot2(cross, cross))], axis=1)  # (5, 2, R)
    R = polys.shape[-1]
    return trig2_roots(*polys.reshape(5, -1)).reshape(2, R, 4).transpose(1, 0, 2).reshape(R, 8)  # one call: 2x less overhead


def _exact_roots(shape, C, U, V, capsule):
    """Roots (R, k) of the clearance of an exact pair, or None if the pair is certified."""
    i, j, r = capsule
    if isinstance(shape, Plane):
        off = shape.point @ shape.normal + r
        return np.concatenate([sinusoid_roots(_sinusoid_of(C, U, V, k, shape.normal, off)) for k in {i, j}], axis=1)
    if _fixed_end(capsule) is not None and isinstance(shape, Sphere):
        return _sphere_cone_roots(shape, C, U, V, capsule)
    if _fixed_end(capsule) is not None and isinstance(shape, Cylinder) and shape.height is None:
        return _column_roots(shape, C, U, V, capsule)
    if i != j:
        return None
    d = C[:, i] - getattr(shape, "center", 0.0)
    if isinstance(shape, Sphere):  # |P - c|^2 - (R + r)^2, U and V of equal length and perpendicular
        coef = np.stack([2 * np.sum(d * V[:, i], -1), 2 * np.sum(d * U[:, i], -1),
                         np.sum(d * d, -1) + np.sum(U[:, i] ** 2, -1) - (shape.radius + r) ** 2], -1)
        return sinusoid_roots(coef)
    if isinstance(shape, Cylinder) and (shape.height is None or r == 0.0):
        dh, Uh, Vh = d[:, :2], U[:, i, :2], V[:, i, :2]
        g = np.array(_dot2((dh, Uh, Vh), (dh, Uh, Vh)))
        g[0] -= (shape.radius + r) ** 2
        roots = [trig2_roots(*g)]
        if shape.height is not None:
            z = np.array([0.0, 0.0, 1.0])
            roots += [sinusoid_roots(_sinusoid_of(C, U, V, i, z, shape.center[2] + sgn * 0.5 * shape.height)) for sgn in (-1, 1)]
        return np.concatenate(roots, axis=1)
    if isinstance(shape, Box) and r == 0.0:
        return np.concatenate([sinusoid_roots(_sinusoid_of(C, U, V, i, axis, axis @ shape.center + sgn * 0.5 * size))
                               for axis, size in zip(shape.rotation.T, shape.size) for sgn in (-1, 1)], axis=1)
    return None


def capsule_clearance(shape, a, b, radius) -> tuple:
    """(lower, upper) bounds (...) of the clearance (m) between the capsule a-b (each (..., 3))
    of ``radius`` and ``shape``: negative where they overlap."""
    value, err = segment_distance(shape, a, b)
    return value - err - radius, value - radius


def _pair_set(shape, C, U, V, capsule) -> ArcSet:
    """The clear arm angles of one capsule and one shape, rows (R,). Rows where the capsule's
    sweep (within the larger end-circle radius of the segment between the circles' centres)
    misses the shape are clear on the whole circle without more work."""
    i, j, r = capsule
    R = len(C)
    reach = np.maximum(np.linalg.norm(U[:, i], axis=-1), np.linalg.norm(U[:, j], axis=-1))
    far = capsule_clearance(shape, C[:, i], C[:, j], r)[0] - reach > 0.0
    near = np.flatnonzero(~far)
    if not len(near):
        return intersect([], R)
    C, U, V = C[near], U[near], V[near]
    rows = np.arange(len(C))
    roots = _exact_roots(shape, C, U, V, capsule)
    if roots is not None:
        part = exact_arcs(roots, lambda psi: capsule_clearance(shape, _at(C, U, V, rows[:, None], psi, i),
                                                               _at(C, U, V, rows[:, None], psi, j), r)[1])
    else:
        part = certified_arcs(lambda row, psi: capsule_clearance(shape, _at(C, U, V, row, psi, i), _at(C, U, V, row, psi, j), r),
                              reach[near], len(C))
    return _scatter(part, near, R)


def _scatter(part: ArcSet, rows, R: int) -> ArcSet:
    """``part`` (the rows ``rows``) in a set of R rows, the others clear."""
    M = part.points.shape[1]
    points, clear = np.full((R, M), np.nan), np.zeros((R, M), bool)
    count, whole = np.zeros(R, np.int64), np.ones(R, bool)
    points[rows], clear[rows], count[rows], whole[rows] = part.points, part.clear, part.count, part.whole
    return ArcSet(points, clear, count, whole)


def clear_sets(arm, geo, keep_out, body: ArmBody) -> ArcSet:
    """The clear arm angles of the poses of ``geo`` (flattened to P poses), rows ``2 p + e``
    for pose p and elbow solution e (the :class:`ArcSet` of P * 2 rows)."""
    C, U, V = body_circles(arm, geo)
    one_elbow = arm.d4 == 0.0  # E and E' coincide: both elbow solutions share one set, computed once
    C, U, V = (x[..., :1, :, :] if one_elbow else x for x in (C, U, V))
    C, U, V = (x.reshape(-1, 4, 3) for x in (C, U, V))
    capsules = body.capsules(abs(arm.d4) > 0.0)
    r = max(body.upper, body.fore)
    sets = []
    for shape in keep_out:
        # the upper arm (and the offset) lies within d3 + |d4| + r of S, the forearm (and the
        # offset) within d5 + |d4| + r of W: rows whose S and W are both further than that from
        # the shape are clear of it without more work
        far = ((shape.signed_distance(C[:, 0]) > arm.d3 + abs(arm.d4) + r + 1e-9)
               & (shape.signed_distance(C[:, 3]) > arm.d5 + abs(arm.d4) + r + 1e-9))
        near = np.flatnonzero(~far)
        if len(near) == len(C):
            sets += [_pair_set(shape, C, U, V, cap) for cap in capsules]
        elif len(near):
            sets += [_scatter(_pair_set(shape, C[near], U[near], V[near], cap), near, len(C)) for cap in capsules]
    out = intersect(sets, len(C))
    if one_elbow:
        out = ArcSet(*(np.repeat(x, 2, axis=0) for x in (out.points, out.clear, out.count, out.whole)))
    return out


def _merge(points, singular, feasible, count, c_points, c_clear, c_count) -> tuple:
    """Critical points (n, K) (sorted, NaN-padded) with their singular flags, arc flags and
    counts, merged with the clear set's breakpoints (n, M), arc flags and counts of the same
    rows (:func:`~kinematics.obstacles.arcs.sorted_union`): (points, count, singular, feasible)."""
    merged, order, valid, dup, (oi, ci) = sorted_union([points, c_points], [count, c_count])
    flags = arc_flags(feasible, oi) & arc_flags(c_clear, ci)
    sing = np.take_along_axis(np.concatenate([singular, np.zeros(c_points.shape, bool)], 1), order, 1) & valid
    # an equal point dropped hands its singular flag on, and a critical point its exact value
    # (a clear set's breakpoint within 1e-12 of it must not move a singular arm angle)
    own = order < points.shape[1]
    hand = dup[:, :-1] & own[:, :-1]
    sing[:, 1:] |= dup[:, :-1] & sing[:, :-1]
    merged[:, 1:] = np.where(hand, merged[:, :-1], merged[:, 1:])
    return compact(merged, valid & ~dup, sing, flags)


def with_keep_out(fa: FeasibleArmAngles, clear: ArcSet) -> FeasibleArmAngles:
    """``fa`` (a flat batch of P poses) with the arcs that are not clear of the obstacles marked
    infeasible: the clear set's breakpoints become critical points of the branches they cut."""
    P, _, K = fa.points.shape
    rows = (2 * np.arange(P)[:, None] + _ELBOW[None, :]).ravel()  # (P * 8,) clear-set row of each branch
    points, sing = fa.points.reshape(P * 8, K), fa.singular_point.reshape(P * 8, K)
    feasible, count = fa.feasible.reshape(P * 8, K).copy(), fa.count.reshape(-1).copy()
    feasible &= clear.whole[rows][:, None] | (clear.count[rows] > 0)[:, None]  # no breakpoint: all clear or none
    cut = np.flatnonzero((clear.count[rows] > 0) & np.any(feasible, axis=1))  # a branch with nothing feasible stays as it is
    if len(cut):
        valid = np.arange(K) < count[cut, None]
        r = rows[cut]
        m_pts, m_count, m_sing, m_feas = _merge(np.where(valid, points[cut], np.nan), np.where(valid, sing[cut], False),
                                                fa.feasible.reshape(P * 8, K)[cut], count[cut],
                                                clear.points[r], clear.clear[r], clear.count[r])
        Kn = max(K, m_pts.shape[1])
        pad = lambda a, v: np.concatenate([a, np.full((len(a), Kn - a.shape[1]), v, a.dtype)], 1)  # noqa: E731
        points, sing, feasible = pad(points, np.nan), pad(sing, False), pad(feasible, False)
        points[cut], sing[cut], feasible[cut], count[cut] = pad(m_pts, np.nan), pad(m_sing, False), pad(m_feas, False), m_count
        K = Kn
    return FeasibleArmAngles(points.reshape(P, 8, K), sing.reshape(P, 8, K), feasible.reshape(P, 8, K),
                             count.reshape(P, 8), fa.reference, fa.status, fa.method)


def keep_out_of(arm, pose, fa: FeasibleArmAngles, keep_out, link_radius=None) -> FeasibleArmAngles:
    """``fa`` (the feasible arm angles of world <- TCP poses ``pose`` (..., 4, 4)) restricted
    to the arm angles at which the body (:func:`~kinematics.obstacles.arm_body` of
    ``link_radius``) keeps out of every shape of ``keep_out``."""
    shapes = as_keep_out(keep_out)
    body = arm_body(arm, link_radius)
    if not shapes:
        return fa
    T = as_pose(pose, "pose")
    if T.ndim == 2:
        fast = single_pose_keep_out(arm, T, fa, shapes, body)
        if fast is not None:
            return fast
    shape = T.shape[:-2]
    flat = arm.flange_pose(T).reshape(-1, 4, 4)
    if not len(flat):
        return fa  # an empty batch
    use_x = np.asarray(fa.reference).reshape(-1) == "x"
    parts = []
    for flag in (False, True):  # each pose in the reference of its arm angles
        idx = np.flatnonzero(use_x == flag)
        if len(idx):
            geo = self_motion_geometry(arm, flat[idx], "x" if flag else "z")
            parts.append(((2 * idx[:, None] + np.arange(2)).ravel(), clear_sets(arm, geo, shapes, body)))
    return restricted_to(fa, parts, len(flat), shape)


def restricted_to(fa: FeasibleArmAngles, parts, n_poses: int, shape: tuple) -> FeasibleArmAngles:
    """``fa`` (a batch of ``shape``, ``n_poses`` poses flattened) with the arcs outside the arm
    angle sets ``parts`` (a list of ``(rows, ArcSet)``, rows ``2 p + e`` for pose p and elbow
    solution e; a row in no part is kept whole) marked infeasible (:func:`with_keep_out`)."""
    M = max(cs.points.shape[1] for _, cs in parts)
    points, clear = np.full((2 * n_poses, M), np.nan), np.zeros((2 * n_poses, M), bool)
    count, whole = np.zeros(2 * n_poses, np.int64), np.ones(2 * n_poses, bool)
    for rows, cs in parts:
        m = cs.points.shape[1]
        points[rows, :m], clear[rows, :m], count[rows], whole[rows] = cs.points, cs.clear, cs.count, cs.whole
    K = fa.points.shape[-1]
    flat_fa = FeasibleArmAngles(fa.points.reshape(-1, 8, K), fa.singular_point.reshape(-1, 8, K), fa.feasible.reshape(-1, 8, K),
                                fa.count.reshape(-1, 8), fa.reference, fa.status, fa.method)
    out = with_keep_out(flat_fa, ArcSet(points, clear, count, whole))
    K = out.points.shape[-1]
    return FeasibleArmAngles(out.points.reshape(shape + (8, K)), out.singular_point.reshape(shape + (8, K)),
                             out.feasible.reshape(shape + (8, K)), out.count.reshape(shape + (8,)), fa.reference, fa.status, fa.method)
