"""A test oracle for following from q0: a dense search of the (s, psi) plane of q0's branch,
independent of the planner (it uses the arm's IK and limits only), that says whether a
continuous joint path within the limits follows a path from q0.

The path is sampled ``DENSITY`` times finer than given, with ``CELLS`` arm angles per sample
(q0's among them) and exact IK of the branch at every point (``arm.ik_branch``), inside the
limits with the planner's 0.01 rad margin. A point of sample k+1 is reached from one of sample
k if psi moves at most ``max_psi_step`` per given sample and every joint at most
``max_joint_step``; where a step is larger it is halved in (s, psi) up to ``DEPTH`` times
(2**-14 of an interval: a pair swinging near a singular arm angle is continuous if its steps
shrink below the threshold, a real jump's do not), every midpoint inside the limits. A start
exactly singular at a pair is searched on every branch q0 lies on, the singular pair free to
turn before the path (as the planner's turned starts). Not searched: a change of branch
through a singular point mid-path (the planner's greedy pass does that), and the self-motion
at a fixed pose (the TCP stopped). So where it follows a path, ``follow_path(q0=q0)`` must;
where it does not, the planner may still (through a singular point).

Used by ``tests/planner/test_follow_complete.py`` and ``benchmarks/refusals.py``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["dense_search", "search_all"]

DENSITY = 5
CELLS = 4096
DEPTH = 14
TRIES = 2  # sources bisected into each point
BISECTED = 256  # points bisected into per offset and sample
PAIRS = {1: (0, 2), 5: (4, 6)}  # a singular joint (0-based) and the pair it couples


def _reference(arm, poses) -> str:
    """"z" unless the wrist centre comes near the base's z axis (then "x")."""
    f = arm.flange_pose(poses)
    w = f[:, :3, 3] - np.array([0.0, 0.0, arm.d1]) - arm.d7 * f[:, :3, 2]
    k = np.linalg.norm(np.cross(w / np.linalg.norm(w, axis=1, keepdims=True), [0.0, 0.0, 1.0]), axis=1)
    return "z" if k.min() > 0.2 else "x"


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


def dense_search(arm, q0, path, branch=None, free=(), max_psi_step=0.05, max_joint_step=0.2, margin=0.01):
    """Whether a continuous joint path of ``branch`` (q0's by default) from q0 follows ``path``
    (see the module docstring); the joints ``free`` may turn before the path."""
    branch = arm.branch(q0) if branch is None else branch
    ref = _reference(arm, path.poses)
    seg = _Segments(arm, path, branch, ref, margin, max_joint_step, free)
    s = np.linspace(0.0, path.s[-1], (path.n_samples - 1) * DENSITY + 1)
    h = 2 * np.pi / CELLS
    window = int(np.floor(max_psi_step / DENSITY / h))  # (at most the planner's step)
    psi = float(arm.arm_angle(q0, ref)) + np.arange(CELLS) * h
    q = seg.joints(np.zeros(CELLS), psi)[0]
    q[0] = q0
    reached = np.zeros(CELLS, dtype=bool)
    reached[0] = True
    for k in range(1, len(s)):
        qn, ok = seg.joints(np.full(CELLS, s[k]), psi)
        nxt = np.zeros(CELLS, dtype=bool)
        tried = np.zeros(CELLS, dtype=np.int64)  # bisections tried into each point
        for o in sorted(range(-window, window + 1), key=abs):
            src = (np.arange(CELLS) - o) % CELLS
            use = reached[src] & ok & ~nxt
            nxt[use] = np.nan_to_num(np.abs(qn[use] - q[src[use]]).max(axis=1), nan=np.inf) <= max_joint_step
            todo = np.flatnonzero(use & ~nxt & (tried < TRIES))[:BISECTED]  # (the nearest offsets first)
            if len(todo):
                tried[todo] += 1
                a = (np.full(len(todo), s[k - 1]), psi[todo] - o * h, q[src[todo]])
                nxt[todo[seg.continuous(a, (np.full(len(todo), s[k]), psi[todo], qn[todo]), DEPTH)]] = True
        if not nxt.any():
            return False
        reached, q = nxt, qn
    return True


def search_all(arm, q0, path) -> bool:
    """:func:`dense_search` on every branch q0 lies on (a singular pair free at the start)."""
    singular = [j for j in (1, 5) if q0[j] == 0.0]
    free = tuple(i for j in singular for i in PAIRS[j])
    b = arm.branch(q0)
    branches = [b]
    for j in singular:
        col = 0 if j == 1 else 2
        branches += [np.where(np.arange(3) == col, -x, x) for x in branches]
    return any(dense_search(arm, q0, path, branch=br, free=free) for br in branches)
