"""The joint grid across singular points: from q0, a grid path that changes branch where the
path passes a shoulder or wrist singular point (the last resort from a start configuration).

The grid of :mod:`planner.follow.joint_grid` keeps to the branches q0 lies on. But where the
path's poses pass a singular point (s*, psi*) of q0's elbow (theta2 or theta6 = 0 or pi,
:func:`planner.follow.crossings.crossings_on`), a continuous joint path may go through it onto
the branch with that pair's sign flipped, and continue where no path of one branch does (the
dense search of ``tests/dense_search.py`` found such a line among the refusals of
``benchmarks/planner.py``: near-singular line 48, through the shoulder point at s = 0.267).
Here the grid's dynamic programming runs over (branch, grid point): q0's branch and those its
path's points lead to, a step changing branch only across an interval that holds a point of
that pair, every step (a change included) within ``max_joint_step`` for every joint: a direct
grid step, or a step straight through the point (:func:`_through_into`: the pair's joints at the
point depend on the direction of approach in (s, chi), so a pass must not bend there; from a
start near both singularities that is the only way past a point in the first samples). The grid
path of least joint motion then goes through the points as the greedy follower's does
(:func:`planner.follow.greedy.through_crossings`: each point a sample at its singular arm
angle, the branch flipped there, verified), its arm angle the grid's, without the QP; one that
stays on q0's branch (around the points: a pair swinging fast near one) seeds the QP.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from kinematics.angles import wrap_angle
from kinematics.branches import BRANCHES, branch_index
from kinematics.ik.singular import SINGULAR_JOINT, pair_sines

from ..path import CartesianPath
from .bridge import Bridge, bridges
from .crossings import crossings_on, singular_arm_angle
from .greedy import on_one_branch, sample_signs, through_crossings
from .joint_grid import GRID_CELLS, GRID_MAX_SAMPLES, Grid, GridJoints, bridged_steps, refined_search, with_bridges
from .joint_path import JointPath
from .options import FollowOptions
from .samples import sample_path
from .start import start_of

__all__ = ["from_grid_crossing", "THROUGH"]

#: A pass through a singular point crosses it between the points this fraction of the line's
#: halves from it (either side; their joints within ``max_joint_step`` of each other, the pair's
#: sine there above 100 times IK's ``SINGULAR_JOINT``: nearer, IK splits the pair as at the point).
THROUGH = 1e-4


def _flip(row: int, col: int) -> int:
    """The branch row with the sign of column ``col`` (0 shoulder, 2 wrist) flipped."""
    signs = BRANCHES[row].copy()
    signs[col] *= -1
    return branch_index(signs)


def from_grid_crossing(arm, path: CartesianPath, opts: FollowOptions) -> JointPath | None:
    """The path followed from ``opts.q0`` by the least-joint-motion grid path across the
    path's singular points (see the module docstring; the sampling refined where no grid path
    continues, as the joint grid's), or None: also where q0 is singular (its turned starts do
    that), the branch is fixed, the path has no singular point or more than
    ``GRID_MAX_SAMPLES`` samples."""
    if opts.branch is not None or path.n_samples > GRID_MAX_SAMPLES:
        return None
    smp = sample_path(arm, path, opts)
    rows, _ = start_of(arm, smp, opts)
    if len(rows) != 1:
        return None
    crossings = [c for _, c in crossings_on(arm, path, smp.use_x, int(BRANCHES[rows[0]][1]))]
    if not crossings:
        return None
    for col in sorted({_column(c) for c in crossings}):
        rows = rows + [_flip(r, col) for r in rows]
    grid = Grid.build(opts.max_psi_step)

    def search(path, smp, _, start, memo):
        changes = {}  # interval k: the (row, row) index pairs a step across it may change between
        points = {}  # interval k: [(crossing, its (row, row) index pairs)]
        for c in crossings:
            k = int(np.searchsorted(path.s, c.s)) - 1
            pairs = [(i, rows.index(_flip(r, _column(c)))) for i, r in enumerate(rows)]
            changes.setdefault(k, []).extend(pairs)
            points.setdefault(k, []).append((c, pairs))
        q, spans = _grid_path(GridJoints(arm, smp, rows, start[1], grid, opts.joint_margin, memo), changes, points,
                               opts)
        if q is None:
            return None, [spans]
        path, q = with_bridges(path, q, spans)
        signs = sample_signs(arm, q)
        switch = np.flatnonzero(np.any(signs[1:] != signs[:-1], axis=1))
        if len(switch):
            jp, how = through_crossings(arm, path, opts, q, signs, switch), "through"
        else:  # (around the points, on q0's branch: a pair swinging fast near one)
            jp, how = on_one_branch(arm, path, opts, q, branch_index(signs[0])), "around"
        return (None if jp is None else replace(jp, found_by=f"joint grid {how} singular points")), []

    return refined_search(arm, path, opts, search)


def _column(crossing) -> int:
    """The column of the branch signs (0 shoulder, 2 wrist) that a crossing flips."""
    return 0 if crossing.joint == 1 else 2


def _grid_path(joints: GridJoints, changes: dict, points: dict, opts: FollowOptions) -> tuple:
    """(the joints (N, 7), q0 first, and the bridges on the path ({sample k: the Bridge from
    k-1 into k}, :func:`planner.follow.joint_grid.with_bridges`) of the least-joint-motion
    grid path over (branch, point): within each branch of ``joints.rows`` by the grid's steps,
    and from branch i to i2 across interval k where ``(i, i2)`` is in ``changes[k]``; across
    such an interval (where a pair may swing fast, passing near the point) and where no step
    reaches a sample, the points no step reaches bridged (as in the joint grid's stage 9). Or
    (None, the first sample none reaches)."""
    R, N, M = joints.q.shape[:3]
    q0 = opts.q0
    spans = [{} for _ in range(R)]  # per branch, (sample, point): the bridge into it
    cost = np.full((R, M), np.inf)
    for i in {0} | {i2 for i1, i2 in changes.get(0, []) if i1 == 0}:
        q1, ok1 = joints.at(i, 1)
        first = np.abs(q1 - q0)
        cost[i] = np.where(ok1 & (first.max(axis=1) <= opts.max_joint_step), np.sum(first**2, axis=1), np.inf)
    start = np.full(M, GRID_CELLS // 2)  # (every step from chi0's point, whose joints are q0)
    from_q0 = np.full((R, M), np.inf)
    from_q0[0, GRID_CELLS // 2] = 0.0
    for c, pairs in points.get(0, []):
        _through_into(joints, 0, cost, np.zeros((R, M), dtype=np.int64), from_q0, np.broadcast_to(q0, (R, M, 7)), c,
                      pairs, opts, spans)
    _bridge_into(joints, 0, cost, np.zeros((R, M), dtype=np.int64), (start, np.arange(M)), np.zeros(M),
                 np.broadcast_to(q0, (M, 7)), 0 in changes or not np.isfinite(cost).any(), opts, spans, rows=[0])
    if not np.isfinite(cost).any():
        return None, 1
    back = np.zeros((N, R, M), dtype=np.int64)  # (branch index * M + point) of the sample before
    back[1] = GRID_CELLS // 2  # (sample 0: chi0's point on branch 0; its joints are q0)
    every = joints.grid.packed[:2]  # (every step: from points, to points)
    for k in range(1, N - 1):
        best, arg = _steps(joints, k, cost, [(i, i) for i in range(R)] + changes.get(k, []), opts)
        for c, pairs in points.get(k, []):
            _through_into(joints, k, best, arg, cost, joints.q[:, k], c, pairs, opts, spans)
        for i in np.flatnonzero(np.isfinite(cost).any(axis=1)):
            qk, _ = joints.at(i, k)
            _bridge_into(joints, k, best, arg, every, cost[i], qk, k in changes or not np.isfinite(best).any(), opts, spans,
                         rows=[i])
        cost, back[k + 1] = best, arg
        if not np.isfinite(cost).any():
            return None, k + 1
    at = int(np.argmin(cost))
    branch, point = np.zeros(N, dtype=np.int64), np.full(N, GRID_CELLS // 2)
    branch[-1], point[-1] = divmod(at, M)
    for k in range(N - 1, 0, -1):
        branch[k - 1], point[k - 1] = divmod(int(back[k, branch[k], point[k]]), M)
    q = joints.q[branch, np.arange(N), point]
    q[0] = q0
    return q, {k: spans[b][k, p] for k, (b, p) in enumerate(zip(branch, point)) if (k, p) in spans[b]}


def _bridge_into(joints: GridJoints, k: int, best, arg, steps: tuple, cost, q_src, wanted: bool, opts, spans: list, rows) -> None:
    """Where ``wanted``, the points of sample k+1 on the branches ``rows`` (indices) that no
    step reaches (``best`` inf) reached by bridges of the steps ``steps`` = (from points, to
    points) from sample k (costs ``cost`` (M,), joints ``q_src`` (M, 7)): ``best`` and ``arg``
    (R, M) updated in place, the bridges in ``spans``."""
    if not wanted:
        return
    M = joints.q.shape[2]
    src, to = steps
    for i in rows:
        qn, okn = joints.at(i, k + 1)
        open_ = ~np.isfinite(best[i, to])
        if not open_.any():
            continue
        b, a = bridged_steps(joints, i, k, src[open_], to[open_], cost[src[open_]], q_src[src[open_]], qn, okn, opts, spans[i])
        better = b < best[i]
        best[i, better], arg[i, better] = b[better], i * M + a[better]


def _through_into(joints: GridJoints, k: int, best, arg, cost, q_src, crossing, pairs: list, opts, spans: list) -> None:
    """The change steps from branch i at sample k to i2 at k+1 (``pairs``) straight through the
    singular point ``crossing`` of interval k: from each live point a of sample k (costs
    ``cost`` (R, M), joints ``q_src`` (R, M, 7)) along the line through (s*, chi*) in the
    (s, chi) plane, bridged up to ``THROUGH`` of it on branch i, across it (the pair's joints
    continuous there, their limit the same from both sides), bridged on branch i2 to its exit
    halfway between s* and s_k+1, then bridged to the grid point nearest the line at s_k+1.
    ``best``, ``arg`` and ``spans`` are updated in place where such a step is the cheaper; the
    samples it inserts are its span. (A direct grid step across the interval passes the point
    at up to half a cell, where the pair swings by up to pi.)"""
    smp, grid = joints.smp, joints.grid
    s = smp.path.s
    if smp.use_x[k] != smp.use_x[k + 1] or smp.c[k] != smp.c[k + 1] or not s[k] < crossing.s < s[k + 1]:
        return  # (a reference switch: no straight line in chi; a point on a sample: no interval to pass it in)
    star = singular_arm_angle(joints.arm, smp.path.pose_at(np.array([crossing.s]))[0], "x" if smp.use_x[k] else "z",
                              crossing) + smp.c[k]
    chi = joints.chi0 + grid.offsets
    order = np.argsort(grid.offsets)
    M = len(chi)
    for i, i2 in pairs:
        src = np.flatnonzero(np.isfinite(cost[i]))
        c_star = star + 2 * np.pi * np.round((chi[src] - star) / (2 * np.pi))
        slope = (c_star - chi[src]) / (crossing.s - s[k])
        end = c_star + slope * (s[k + 1] - crossing.s)
        at = np.clip(np.searchsorted(grid.offsets[order], end - joints.chi0), 1, M - 1)
        to = np.where(np.abs(chi[order[at - 1]] - end) <= np.abs(chi[order[at]] - end), order[at - 1], order[at])
        qn, okn = joints.at(i2, k + 1)
        use = okn[to] & (np.abs(chi[to] - chi[src]) <= opts.max_psi_step + 1e-12)
        if not use.any():
            continue
        src, to = src[use], to[use]
        got = _through_line(joints, k, (i, i2), crossing.s, (chi[src], q_src[i, src]), c_star[use], (chi[to], qn[to]), opts)
        for j, (extra, bridge) in enumerate(got):
            if bridge is not None and cost[i, src[j]] + extra < best[i2, to[j]]:
                best[i2, to[j]], arg[i2, to[j]] = cost[i, src[j]] + extra, i * M + src[j]
                spans[i2][k + 1, int(to[j])] = bridge


def _through_line(joints: GridJoints, k: int, branches: tuple, s_star: float, a: tuple, c_star, b: tuple, opts) -> list:
    """[(cost, Bridge or None)] of each step from a = (chi (n,), q (n, 7)) at sample k on branch
    index ``branches[0]`` through (s*, chi* (n,)) to b = (chi, q) at k+1 on ``branches[1]`` (see
    :func:`_through_into`): the bridges on either side of the point and from the line's exit to
    b as one, their costs summed with the step across the point's."""
    smp, arm, n = joints.smp, joints.arm, len(c_star)
    s, ref, off = smp.path.s, ("x" if smp.use_x[k] else "z"), float(smp.c[k])
    rows = [joints.rows[i] for i in branches]
    slope = (c_star - a[0]) / (s_star - s[k])
    s_m, s_p, s_e = s_star - THROUGH * (s_star - s[k]), s_star + THROUGH * (s[k + 1] - s_star), 0.5 * (s_star + s[k + 1])
    ends = [(np.full(n, x), c_star + slope * (x - s_star)) for x in (s_m, s_p, s_e)]
    lo, hi = arm.joint_window
    q = []
    for (sx, cx), row in zip(ends, (rows[0], rows[1], rows[1])):
        qx = arm.ik_branch(smp.path.pose_at(sx), wrap_angle(cx - off), row, ref)
        q.append(np.where(np.all((qx >= lo + joints.margin) & (qx <= hi - joints.margin), axis=1)[:, None], qx, np.nan))
    across = np.sum((q[1] - q[0]) ** 2, axis=1)
    ok = np.abs(q[1] - q[0]).max(axis=1) <= opts.max_joint_step  # (NaN: False)
    ok &= np.minimum(pair_sines(arm, q[0]).min(axis=1), pair_sines(arm, q[1]).min(axis=1)) > 100 * SINGULAR_JOINT
    legs = [(rows[0], (np.full(n, s[k]), *a), (*ends[0], q[0])), (rows[1], (*ends[1], q[1]), (*ends[2], q[2])),
            (rows[1], (*ends[2], q[2]), (np.full(n, s[k + 1]), *b))]
    out = [[] for _ in range(n)]
    for row, x, y in legs:
        got = [None] * n
        if ok.any():
            for j, bridge in zip(np.flatnonzero(ok), bridges(arm, smp.path, row, ref, off, tuple(v[ok] for v in x),
                                                                tuple(v[ok] for v in y), opts.max_joint_step, joints.margin)):
                got[j] = bridge
        ok &= np.array([g is not None for g in got])
        for j in np.flatnonzero(ok):
            out[j].append(got[j])
    return [(float(across[j] + sum(g.cost for g in out[j])), _joined(out[j], ends[2][0][j], ends[2][1][j], q[2][j]))
            if ok[j] else (np.inf, None) for j in range(n)]


def _joined(legs: list, s_e: float, chi_e: float, q_e) -> Bridge:
    """The bridges of the three legs of a pass through a singular point as one, the exit
    (s_e, chi_e, q_e) a sample between the second and the third."""
    first, second, third = legs
    return Bridge(np.r_[first.s, second.s, s_e, third.s], np.r_[first.chi, second.chi, chi_e, third.chi],
                  np.vstack([first.q, second.q, q_e[None], third.q]), first.cost + second.cost + third.cost)


def _steps(joints: GridJoints, k: int, cost, pairs: list, opts: FollowOptions) -> tuple:
    """(cost (R, M), the (branch index * M + point) each came from) at sample k+1 by the grid
    steps from sample k within and between the branches of ``pairs`` ((i, i2) index pairs)."""
    R, _, M = joints.q.shape[:3]
    best, arg = np.full((R, M), np.inf), np.zeros((R, M), dtype=np.int64)
    for i, i2 in pairs:
        live = np.isfinite(cost[i])
        if not live.any():
            continue
        qk, _ = joints.at(i, k)
        qn, okn = joints.at(i2, k + 1)
        b, a = joints.grid.step_costs(qk, qn, okn, cost[i], opts.max_joint_step)
        better = b < best[i2]  # (ties to the earlier pair)
        best[i2, better], arg[i2, better] = b[better], i * M + a[better]
    return best, arg
