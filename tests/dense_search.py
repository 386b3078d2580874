"""A test oracle for following from q0: a dense search of the (s, psi) plane, independent of
the planner (it uses the arm's IK and limits only), that says whether a continuous joint path
within the limits follows a path from q0.

The path is sampled ``DENSITY`` times finer than given, with ``CELLS`` arm angles per sample
(q0's among them) and exact IK of a branch at every point (``arm.ik_branch``), inside the
limits with the planner's 0.01 rad margin. A point of sample k+1 is reached from one of sample
k if psi moves at most ``max_psi_step`` per given sample and every joint at most
``max_joint_step``; where a step is larger it is halved in (s, psi) up to ``DEPTH`` times
(2**-14 of an interval: a pair swinging near a singular arm angle is continuous if its steps
shrink below the threshold, a real jump's do not), every midpoint inside the limits.

A change of branch: where the elbow passes a shoulder or wrist singular point (s*, psi*) of the
path (theta2 or theta6 = 0: an isolated point of the plane, found by Newton's method on the
pair's tilt, ``sin theta * (cos, sin)`` of the pair's outer joint, from the minima of
``|sin theta|`` on the path's samples), a straight segment from a reached point through it
continues on the branch with that pair's sign flipped, its joints continuous through the point
(the segment must be straight there: the pair's angles at the point depend on the direction
of approach). Its end, off the grid, is a point of the next sample of the flipped branch.
A start exactly singular at a pair is searched on every branch q0 lies on, the singular pair
free to turn before the path (as the planner's turned starts). Not searched: the self-motion
at a fixed pose (the TCP stopped), the singular points at theta = pi (outside the iiwa's
limits) and the elbow's. So where it follows a path, ``follow_path(q0=q0)`` must.

Used by ``tests/planner/test_follow_complete.py`` and ``benchmarks/refusals.py``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["dense_search", "search_all", "singular_points"]

DENSITY = 5
CELLS = 4096
DEPTH = 14
TRIES = 2  # sources bisected into each point
BISECTED = 256  # points bisected into per offset and sample
PAIRS = {1: (0, 2), 5: (4, 6)}  # a singular joint (0-based) and the pair it couples
SEED_SINE = 0.05  # a local minimum of |sin theta| on the samples below this seeds Newton's method
NEWTON = 40
THROUGH = 1e-9  # the points either side of a singular point, as a fraction of the segment's halves


def _reference(arm, poses) -> str:
    """"z" unless the wrist centre comes near the base's z axis (then "x")."""
    f = arm.flange_pose(poses)
    w = f[:, :3, 3] - np.array([0.0, 0.0, arm.d1]) - arm.d7 * f[:, :3, 2]
    k = np.linalg.norm(np.cross(w / np.linalg.norm(w, axis=1, keepdims=True), [0.0, 0.0, 1.0]), axis=1)
    return "z" if k.min() > 0.2 else "x"


def _flipped(branch: tuple, joint: int) -> tuple:
    """The branch (signs of theta2, theta4, theta6) with the sign of ``joint`` (1 or 5) flipped."""
    col = 0 if joint == 1 else 2
    return tuple(-x if i == col else x for i, x in enumerate(branch))


class _Segments:
    """Bisection of the straight (s, psi) segments between two samples' points on one branch."""

    def __init__(self, arm, path, branch, ref, margin, max_step, free):
        self.arm, self.path, self.branch, self.ref, self.margin, self.max_step = arm, path, branch, ref, margin, max_step
        self.held = np.setdiff1d(np.arange(7), free)  # joints compared on a step from s = 0

    def joints(self, s, psi):
        q = self.arm.ik_branch(self.path.pose_at(s), psi, self.branch, self.ref)
        ok = np.all(np.isfinite(q), axis=1)
        ok[ok] = self.arm.within_limits(q[ok], self.margin)
        return q, ok

    def continuous(self, a, b, depth):
        """(n,) whether each segment from a = (s, psi, q) to b is continuous within the limits."""
        d = np.abs(b[2] - a[2])
        d[a[0] == 0.0] = np.where(np.isin(np.arange(7), self.held), d[a[0] == 0.0], 0.0)
        out = np.nan_to_num(d.max(axis=1), nan=np.inf) <= self.max_step
        bad = np.flatnonzero(~out)
        if not len(bad) or depth == 0:
            return out
        m = (0.5 * (a[0][bad] + b[0][bad]), 0.5 * (a[1][bad] + b[1][bad]))
        qm, ok = self.joints(*m)
        bad, m, qm = bad[ok], (m[0][ok], m[1][ok]), qm[ok]
        left = self.continuous(tuple(x[bad] for x in a), (*m, qm), depth - 1)
        bad, m, qm = bad[left], (m[0][left], m[1][left]), qm[left]
        out[bad[self.continuous((*m, qm), tuple(x[bad] for x in b), depth - 1)]] = True
        return out

    def halved(self, a, b):
        """:meth:`continuous`, its midpoint checked inside the limits however short the steps."""
        m = (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]))
        qm, ok = self.joints(*m)
        ok[ok] = self.continuous(tuple(x[ok] for x in a), (m[0][ok], m[1][ok], qm[ok]), DEPTH)
        ok[ok] = self.continuous((m[0][ok], m[1][ok], qm[ok]), tuple(x[ok] for x in b), DEPTH)
        return ok


def _tilt(arm, q, joint):
    """(n, 2): sin theta_joint (cos, sin) of the pair's outer joint (theta1 or theta7): zero
    exactly at the singular point, smooth through it and the same on both of its branches."""
    th = arm.to_chain(q)
    outer = th[:, 0] if joint == 1 else th[:, 6]
    return np.sin(th[:, joint])[:, None] * np.stack([np.cos(outer), np.sin(outer)], axis=1)


def _newton(seg, joint, s, psi):
    """(s*, psi*) where the tilt of ``joint`` vanishes, from (s, psi); None if it does not converge."""
    end = float(seg.path.s[-1])
    x = np.array([s, psi])
    hs, hp = 1e-7 * end, 1e-7
    for _ in range(NEWTON):
        pts = x + np.array([[0, 0], [hs, 0], [-hs, 0], [0, hp], [0, -hp]])
        if not (0.0 <= pts[:, 0].min() and pts[:, 0].max() <= end):
            pts[:, 0] = np.clip(pts[:, 0], 0.0, end)
        q, _ = seg.joints(pts[:, 0], pts[:, 1])
        F = _tilt(seg.arm, q, joint)
        if not np.all(np.isfinite(F)):
            return None
        if np.abs(F[0]).max() < 1e-13:
            return (float(x[0]), float(x[1])) if 0.0 < x[0] < end else None
        J = np.stack([(F[1] - F[2]) / (pts[1, 0] - pts[2, 0]), (F[3] - F[4]) / (2 * hp)], axis=1)
        try:
            dx = np.linalg.solve(J, -F[0])
        except np.linalg.LinAlgError:
            return None
        x = x + dx
        x[0] = np.clip(x[0], 0.0, end)
    return None


def singular_points(seg, psi) -> list:
    """[(s*, psi*, joint)]: the shoulder (joint 1) and wrist (5) singular points of the path on
    ``seg``'s branch (they depend on its elbow sign only), from the local minima of |sin theta|
    on the path's own samples and the arm angles ``psi`` (CELLS,)."""
    path, n = seg.path, seg.path.n_samples
    q, _ = seg.joints(np.repeat(path.s, len(psi)), np.tile(psi, n))
    th = seg.arm.to_chain(q)
    found = []
    for joint in (1, 5):
        v = np.nan_to_num(np.abs(np.sin(th[:, joint])), nan=np.inf).reshape(n, len(psi))
        low = v < SEED_SINE
        for axis, shift in ((0, 1), (0, -1), (1, 1), (1, -1)):
            nb = np.roll(v, shift, axis=axis)
            if axis == 0:
                nb[0 if shift == 1 else -1] = np.inf
            low &= v <= nb
        for k, i in sorted(zip(*np.nonzero(low)), key=lambda ki: v[ki])[:8]:
            p = _newton(seg, joint, float(path.s[k]), float(psi[i]))
            if p is not None and all(abs(p[0] - f[0]) > 1e-9 or abs(np.angle(np.exp(1j * (p[1] - f[1])))) > 1e-9
                                     for f in found if f[2] == joint):
                found.append((*p, joint))
    return sorted(found)


_NONE = (np.zeros(0), np.zeros((0, 7)))  # no points off the grid


def _steps(seg, s_a, s_b, psi, window, front, qn, ok):
    """(CELLS,) the grid points at s_b reached from ``front`` at s_a (its grid points and its
    points off the grid), on one branch."""
    reached, q, (pe, qe) = front
    nxt = np.zeros(CELLS, dtype=bool)
    tried = np.zeros(CELLS, dtype=np.int64)  # bisections tried into each point
    h = psi[1] - psi[0]
    for o in sorted(range(-window, window + 1), key=abs) if reached.any() else ():
        src = (np.arange(CELLS) - o) % CELLS
        use = reached[src] & ok & ~nxt
        nxt[use] = np.nan_to_num(np.abs(qn[use] - q[src[use]]).max(axis=1), nan=np.inf) <= seg.max_step
        todo = np.flatnonzero(use & ~nxt & (tried < TRIES))[:BISECTED]  # (the nearest offsets first)
        if len(todo):
            tried[todo] += 1
            a = (np.full(len(todo), s_a), psi[todo] - o * h, q[src[todo]])
            nxt[todo[seg.continuous(a, (np.full(len(todo), s_b), psi[todo], qn[todo]), DEPTH)]] = True
    for p, qp in zip(pe, qe):
        off = np.angle(np.exp(1j * (psi - p)))
        to = np.flatnonzero((np.abs(off) <= window * h) & ok & ~nxt)
        if len(to):
            a = (np.full(len(to), s_a), psi[to] - off[to], np.repeat(qp[None], len(to), axis=0))
            nxt[to[seg.continuous(a, (np.full(len(to), s_b), psi[to], qn[to]), DEPTH)]] = True
    return nxt


def _through(seg_in, seg_out, s_a, s_b, psi, front, point, cap):
    """The points (psi (m,), q (m, 7)) at s_b on ``seg_out``'s branch that straight segments
    from ``front`` at s_a on ``seg_in``'s reach through the singular point (s*, psi*, joint),
    continuous either side of it and across it, psi moving at most ``cap``."""
    s_star, psi_star, _ = point
    reached, q, (pe, qe) = front
    d = np.angle(np.exp(1j * (np.concatenate([psi[reached], pe]) - psi_star)))  # (the turn nearest psi*)
    qa = np.concatenate([q[reached], qe]) if reached.any() else qe
    pb = psi_star - d * (s_b - s_star) / (s_star - s_a)
    use = np.abs(pb - (psi_star + d)) <= cap
    if not use.any():
        return _NONE
    pa, pb, qa = psi_star + d[use], pb[use], qa[use]
    n = len(pa)
    sm, pm = np.full(n, s_star - THROUGH * (s_star - s_a)), psi_star + THROUGH * (pa - psi_star)
    sp, pp = np.full(n, s_star + THROUGH * (s_b - s_star)), psi_star + THROUGH * (pb - psi_star)
    qm, ok = seg_in.joints(sm, pm)
    qp, okp = seg_out.joints(sp, pp)
    qb, okb = seg_out.joints(np.full(n, s_b), pb)
    ok &= okp & okb
    ok[ok] = np.abs(qm[ok] - qp[ok]).max(axis=1) <= seg_in.max_step
    for seg, a, b in ((seg_in, (np.full(n, s_a), pa, qa), (sm, pm, qm)), (seg_out, (sp, pp, qp), (np.full(n, s_b), pb, qb))):
        if ok.any():
            ok[ok] = seg.halved(tuple(x[ok] for x in a), tuple(x[ok] for x in b))
    return pb[ok], qb[ok]


def dense_search(arm, q0, path, branch=None, free=(), max_psi_step=0.05, max_joint_step=0.2, margin=0.01,
                 through=True) -> bool:
    """Whether a continuous joint path from q0 on ``branch`` (q0's by default), and on the
    branches its singular points lead to (``through``), follows ``path`` (see the module
    docstring); the joints ``free`` may turn before the path."""
    branch = tuple(int(x) for x in (arm.branch(q0) if branch is None else branch))
    ref = _reference(arm, path.poses)
    segs = {}

    def seg(br):
        return segs.setdefault(br, _Segments(arm, path, np.array(br), ref, margin, max_joint_step, free))

    s = np.linspace(0.0, path.s[-1], (path.n_samples - 1) * DENSITY + 1)
    h = 2 * np.pi / CELLS
    window = int(np.floor(max_psi_step / DENSITY / h))  # (at most the planner's step)
    psi = float(arm.arm_angle(q0, ref)) + np.arange(CELLS) * h
    points = [p for p in singular_points(seg(branch), psi) if p[0] > 1e-6 * s[1]] if through else []
    q = seg(branch).joints(np.zeros(CELLS), psi)[0]
    q[0] = q0
    fronts, before = {branch: (np.arange(CELLS) == 0, q, _NONE)}, None
    for k in range(1, len(s)):
        new = {}
        for br, front in fronts.items():
            qn, ok = seg(br).joints(np.full(CELLS, s[k]), psi)
            new[br] = (_steps(seg(br), s[k - 1], s[k], psi, window, front, qn, ok), qn, _NONE)
        for point in (p for p in points if s[k - 1] < p[0] <= s[k]):
            near = point[0] - s[k - 1] < 0.5 * (s[k] - s[k - 1])  # (then from two samples back too)
            for back, src in ((1, fronts), (2, before if near and k > 1 else None)):
                for br, front in (src or {}).items():
                    out = _flipped(br, point[2])
                    pb, qb = _through(seg(br), seg(out), s[k - back], s[k], psi, front, point, back * window * h)
                    grid, qn, (pe, qe) = new.get(out, (np.zeros(CELLS, dtype=bool), None, _NONE))
                    new[out] = (grid, qn, (np.concatenate([pe, pb]), np.concatenate([qe, qb])))
        before, fronts = fronts, {br: f for br, f in new.items() if f[0].any() or len(f[2][0])}
        if not fronts:
            return False
    return True


def search_all(arm, q0, path, through=True) -> bool:
    """:func:`dense_search` on every branch q0 lies on (a singular pair free at the start)."""
    singular = [j for j in (1, 5) if q0[j] == 0.0]
    free = tuple(i for j in singular for i in PAIRS[j])
    b = arm.branch(q0)
    branches = [b]
    for j in singular:
        col = 0 if j == 1 else 2
        branches += [np.where(np.arange(3) == col, -x, x) for x in branches]
    return any(dense_search(arm, q0, path, branch=br, free=free, through=through) for br in branches)
