"""A corridor that sees the joints: the arm angle chosen on a grid by dynamic programming over
the joint steps that verification checks (a last resort from a start configuration q0).

The corridor of :mod:`planner.follow.corridor` keeps chi inside the feasible runs and bounds its
step per sample; it does not see how far the joints move, and near a singular arm angle of a
branch (where a shoulder or wrist joint turns fast, dq/dpsi in the hundreds) a path it finds can
still make the joints jump. Here every sample's chi is taken from the grid
``chi0 + 2 pi i / GRID_CELLS`` (chi0 the start's arm angle, so holding it is a grid path), each
cell within ``FINE_HALF_WIDTH`` of chi0 cut into ``FINE_PARTS`` (a start near a singular arm
angle, where one coarse cell moves a joint by radians, leaves it in such small steps), the
joints of the branch are computed by exact IK at every grid point the search gets to (a block
of samples at a time, so a search that dies early solves no further), and a grid path may step from
one sample to the next only where chi moves at most ``max_psi_step`` and *every joint* at most
``max_joint_step``, inside the joint limits with the margin. The path of least joint motion
(sum of squared joint steps; from q0 itself at sample 0) is found by dynamic programming over
the samples, in O(samples x window x cells). With ``bridge`` (stage 9 of following
from q0), where no grid step reaches a sample, the steps into it (to the ``MAX_BRIDGES`` points
of the smallest joint steps, each from its source of the smallest) are bridged
(:mod:`planner.follow.bridge`: the straight segment in (s, chi) halved where its joints step too
far, down to 2**-12 of the interval, its midpoints then samples of the path), each bridge
costing its squared joint travel: a start within 1e-4 rad of a singular configuration leaves it
so, the pair swinging by radians over a millimetre of path. Where no grid path continues past a
sample, the intervals before it are cut into ``REFINE_PARTS`` (down to ``MIN_STEP_RATIO``) and the search
runs again, at most ``MAX_REFINEMENTS`` times, and stops after ``STALLED_ROUNDS`` rounds in a
row that do not get further along the path. A grid path found is then handled as the greedy
follower's (:func:`planner.follow.greedy.on_one_branch`: the QP's first guess, or itself,
verified like any planned path).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from kinematics.angles import wrap_angle
from kinematics.ik.singular import pair_sines

from ..path import CartesianPath
from .bridge import bridges
from .greedy import on_one_branch
from .joint_path import JointPath
from .options import FollowOptions
from .samples import MAX_REFINEMENTS, MIN_STEP_RATIO, REFINE_PARTS, sample_path
from .start import start_of

__all__ = ["from_joint_grid", "bridged_after", "refined_search", "bridged_steps", "with_bridges", "Grid", "GridJoints",
           "GRID_MAX_SAMPLES", "GRID_CELLS", "FINE_PARTS", "FINE_HALF_WIDTH", "NEAR_SAMPLES", "NEAR_SINGULAR"]

#: Grid points of chi per sample (0.01 rad apart; 0.005 followed the same lines of the suites
#: of ``benchmarks/planner.py`` at twice the cost).
GRID_CELLS = 628
#: Parts each grid cell within ``FINE_HALF_WIDTH`` of the start's arm angle is cut into (0.001
#: rad). On the 14 verification refusals of the from-q0 suites of ``benchmarks/planner.py``
#: that reach the grid, the fine points follow two lines more than the coarse grid alone, at
#: 1.4 times its time there; 5 parts followed one. 30 or 40 parts followed one more (q2 = 0
#: line 38), whose joint path the timing then refuses (joint 7's jerk 1e8 times its limit: a
#: kink that the step bound does not see), and 100 parts (1e-4 rad) none beyond these.
FINE_PARTS = 10
#: Half-width (radians) of the finer grid around the start's arm angle (0.02 followed one line
#: fewer on the suites, 0.1 none more at 1.1 times the cost).
FINE_HALF_WIDTH = 0.05
#: Rounds of cutting in a row that do not take the grid paths further along the path (past the
#: first interval, which a start near a singular configuration may need cut many times) before
#: the search stops.
STALLED_ROUNDS = 2
#: Samples of the longest path (after cutting) searched: the grid's joints take
#: samples x points x 7 floats per branch, 16 MB at this size (a 313-sample search peaked at 27
#: MB; a round keeps the last round's joints as well, GridJoints' memo: on the 3-waypoint
#: refusals of benchmarks/planner.py the grid of one branch peaks at 22-26 MB instead of
#: 16-18 MB, the grid across singular points, 2-4 branches, at 42-89 MB instead of 31-57 MB).
GRID_MAX_SAMPLES = 400
#: Grid points of a sample that no grid step reaches tried as the end of a bridge (those of the
#: smallest joint steps).
MAX_BRIDGES = 128
#: Stage 9 follows the exact sets' refusal too where it comes within this many samples of a q0
#: whose |sin theta2| or |sin theta6| is below this (their rule that chi_k and chi_k+1 share a
#: run of sample k refuses where the runs move away that fast; the dense search of
#: tests/dense_search.py followed one such line; on the suites it cost 0.1-0.4 s per such
#: refusal when tried after every refusal of the sets from a q0 that near).
NEAR_SAMPLES, NEAR_SINGULAR = 3, 0.05
#: Grid points solved per IK call (all 8 branches; the call's temporaries grow with it).
IK_CHUNK = 8192


@dataclass(frozen=True)
class Grid:
    """The grid points (chi - chi0, radians, (M,)): the ``GRID_CELLS`` coarse ones first (chi0
    at ``GRID_CELLS // 2``), then the fine ones between them near chi0; and the steps a grid path
    may take, as families ``(points, periodic, window)``: from ``points[p - d]`` to
    ``points[p]`` for ``|d| <= window`` (index p taken modulo the family's length if periodic).
    The coarse family steps up to ``max_psi_step``, the fine one (the fine points and the coarse
    ones among them) up to half a coarse cell: a path near chi0 moves further by the coarse
    points (on the suites a fine step up to ``max_psi_step`` followed no more lines at 1.4
    times the cost of the grid's search, up to 0.3 of a cell one line fewer)."""

    offsets: np.ndarray
    families: tuple
    #: The largest step of chi (radians) any family allows.
    reach: float

    @classmethod
    def build(cls, max_psi_step: float) -> Grid:
        """The grid whose steps move chi by at most ``max_psi_step``."""
        h = 2.0 * np.pi / GRID_CELLS
        half = int(round(FINE_HALF_WIDTH / h)) * FINE_PARTS  # fine points each side of chi0
        j = np.arange(-half, half + 1)
        extra = j[j % FINE_PARTS != 0]
        fine = np.empty(len(j), dtype=np.int64)
        fine[j % FINE_PARTS == 0] = GRID_CELLS // 2 + j[j % FINE_PARTS == 0] // FINE_PARTS
        fine[j % FINE_PARTS != 0] = GRID_CELLS + np.arange(len(extra))
        offsets = np.concatenate([(np.arange(GRID_CELLS) - GRID_CELLS // 2) * h, extra * (h / FINE_PARTS)])
        w = max(1, int(max_psi_step // h))
        wf = max(1, min(FINE_PARTS // 2, int(max_psi_step // (h / FINE_PARTS))))  # (longer steps: by the coarse points)
        return cls(offsets, ((np.arange(GRID_CELLS), True, w), (fine, False, wf)), max(w * h, wf * h / FINE_PARTS))

    @cached_property
    def packed(self) -> tuple:
        """Every step at once, as (from points, to points, shift) in the order of :meth:`steps`
        (shift: the index of its family's shift there)."""
        steps = list(self.steps())
        shift = np.concatenate([np.full(len(to), j) for j, (_, to) in enumerate(steps)])
        return (*(np.concatenate(x) for x in zip(*steps)), shift)

    def step_costs(self, qk, qn, okn, cost, max_step: float) -> tuple:
        """(cost (M,), the point each came from (M,), 0 where none) of the points of a sample
        (joints ``qn`` (M, 7), inside the limits ``okn``) by the steps from the sample before
        (joints ``qk``, costs ``cost`` (M,), inf where not reached) on which every joint moves
        at most ``max_step``: the least of the sources' cost plus the squared joint step,
        ties to the first step in the order of :meth:`steps`, as one shift at a time would
        give them (all steps at once, in a table of shift x point: see :class:`GridJoints`)."""
        src, to, shift = self.packed
        M = len(self.offsets)
        best, arg = np.full(M, np.inf), np.zeros(M, dtype=np.int64)
        use = np.isfinite(cost)[src] & okn[to]
        if not use.any():
            return best, arg
        src, to, shift = src[use], to[use], shift[use]
        step = np.abs(qn[to] - qk[src])  # (plain: a value wrapped at its window's edge jumps)
        c = np.where(step.max(axis=1) <= max_step, cost[src] + np.sum(step**2, axis=1), np.inf)
        table = np.full((int(self.packed[2][-1]) + 1, M), np.inf)  # (shifts, points)
        table[shift, to] = c  # (within one shift every point is reached once)
        origin = np.zeros(table.shape, dtype=np.int64)
        origin[shift, to] = src
        first = np.argmin(table, axis=0)  # (the first least: ties to the earlier shift)
        best = table[first, np.arange(M)]
        return best, np.where(np.isfinite(best), origin[first, np.arange(M)], 0)

    def steps(self):
        """Every allowed step as (from points, to points), one shift of one family at a time."""
        for points, periodic, window in self.families:
            n = len(points)
            to = np.arange(n)
            for d in range(-window, window + 1):
                src = to - d
                if periodic:
                    yield points[src % n], points
                else:
                    inside = (src >= 0) & (src < n)
                    yield points[src[inside]], points[to[inside]]


class GridJoints:
    """The joints (N, M, 7) of the branches ``rows`` at every sample and grid point that a grid
    path from chi0 may reach (within ``k grid.reach`` of chi0 at sample k; NaN elsewhere and
    where unreachable), by exact IK a block of samples at a time as the search gets there (a
    search that stops early, as most refused ones do, solves no further), and whether they are
    inside the limits with ``margin``. ``memo``: (the last round's, this round's) dicts of the
    rounds of one :func:`refined_search` (the path cut finer each round keeps most of its
    samples), holding each solved sample's joints by its pose, reference, offset, branches and
    chi0; a sample the last round solved at every point it needs is not solved again. (With
    :meth:`Grid.step_costs` and the scan of :func:`~planner.follow.crossings.crossings_on`:
    the grid across singular points takes 1.6-1.9 s instead of 3.0-3.2 s on the 5 refusals of
    benchmarks/planner.py's 3-waypoint paths from q0 that it searches, 3 rounds each; the
    suites' joint paths bit for bit.)"""

    def __init__(self, arm, smp, rows, chi0: float, grid: Grid, margin: float, memo: tuple | None = None):
        self.arm, self.smp, self.rows, self.chi0, self.grid, self.margin = arm, smp, list(rows), chi0, grid, margin
        N, M = len(smp.c), len(grid.offsets)
        self.q = np.full((len(self.rows), N, M, 7), np.nan)
        self.ok = np.zeros((len(self.rows), N, M), dtype=bool)
        self.done = 0  # samples solved
        self.block = max(1, IK_CHUNK // M)
        self.last, self.now = ({}, {}) if memo is None else memo

    def at(self, i: int, k: int) -> tuple:
        """(joints (M, 7), within the limits (M,)) of branch ``rows[i]`` at sample k."""
        if k >= self.done:
            self._solve(self.done, min(len(self.smp.c), max(k + 1, self.done + self.block)))
        return self.q[i, k], self.ok[i, k]

    def _key(self, k: int) -> tuple:
        smp = self.smp
        return smp.poses[k].tobytes(), bool(smp.use_x[k]), float(smp.c[k]), tuple(self.rows), self.chi0

    def _solve(self, k0: int, k1: int) -> None:
        """IK of samples k0..k1-1 at their reachable grid points, per reference (those in the
        memo with every such point copied from it)."""
        arm, smp, g = self.arm, self.smp, self.grid
        need = np.abs(g.offsets) <= g.reach * np.arange(k0, k1)[:, None] + 1e-9
        reach = need.copy()  # (the points still to solve)
        for k in range(k0, k1):
            known = self.last.get(self._key(k))
            if known is not None and np.all(known[0][need[k - k0]]):
                self.q[:, k, need[k - k0]] = known[1][:, need[k - k0]]
                reach[k - k0] = False
        ks, cells = np.nonzero(reach)
        ks += k0
        chi = self.chi0 + g.offsets[cells]
        for flag, ref in ((False, "z"), (True, "x")):
            at = np.flatnonzero(smp.use_x[ks] == flag)
            if not len(at):
                continue
            kk, cc = ks[at], cells[at]
            poses, psi = smp.poses[kk], wrap_angle(chi[at] - smp.c[kk])
            if len(self.rows) == 1:  # (one branch: half the work of all eight, the same bits)
                self.q[0, kk, cc] = arm.ik_branch(poses, psi, self.rows[0], ref)
                continue
            sol = arm.ik(poses, psi, ref).q  # (len(at), 8, 7)
            for i, row in enumerate(self.rows):
                self.q[i, kk, cc] = sol[:, row]
        for k in range(k0, k1):  # (views: the next round keeps this one's joints, no copy)
            self.now[self._key(k)] = (need[k - k0], self.q[:, k])
        q = self.q[:, k0:k1]
        lo, hi = arm.joint_window
        self.ok[:, k0:k1] = np.all((q >= lo + self.margin) & (q <= hi - self.margin), axis=-1)  # NaN: False
        self.done = k1


def grid_path(joints: GridJoints, i: int, q0: np.ndarray, opts: FollowOptions, bridge: bool = False) -> tuple:
    """(joints (N, 7) with q0 first, or None; the first sample no grid path reaches, or -1; the
    bridges on the path, {sample k: the :class:`~planner.follow.bridge.Bridge` from k-1 into
    k}): the least-joint-motion grid path of branch ``joints.rows[i]`` (see the module
    docstring); with ``bridge``, where no grid step reaches a sample, the bridges into it."""
    N, M = joints.q.shape[1:3]
    spans = {}  # (sample, point): the bridge into it
    q1, ok1 = joints.at(i, 1)
    first = np.abs(q1 - q0)
    cost = np.where(ok1 & (first.max(axis=1) <= opts.max_joint_step), np.sum(first**2, axis=1), np.inf)
    if bridge and not np.isfinite(cost).any():
        start = np.full(M, GRID_CELLS // 2)  # (every step from chi0's point, whose joints are q0)
        cost = bridged_steps(joints, i, 0, start, np.arange(M), np.zeros(M), np.broadcast_to(q0, (M, 7)), q1, ok1, opts, spans)[0]
    if not np.isfinite(cost).any():
        return None, 1, {}
    back = np.zeros((N, M), dtype=np.int64)
    for k in range(1, N - 1):
        qk, _ = joints.at(i, k)
        qn, okn = joints.at(i, k + 1)
        best, arg = joints.grid.step_costs(qk, qn, okn, cost, opts.max_joint_step)
        if bridge and not np.isfinite(best).any():
            src, to = joints.grid.packed[:2]
            best, arg = bridged_steps(joints, i, k, src, to, cost[src], qk[src], qn, okn, opts, spans)
        cost, back[k + 1] = best, arg
        if not np.isfinite(cost).any():
            return None, k + 1, {}
    idx = np.full(N, GRID_CELLS // 2)  # (sample 0: chi0's point; its joints are q0)
    idx[-1] = int(np.argmin(cost))
    for k in range(N - 1, 1, -1):
        idx[k - 1] = back[k, idx[k]]
    path = joints.q[i, np.arange(N), idx]
    path[0] = q0
    return path, -1, {k: spans[k, p] for k, p in enumerate(idx) if (k, p) in spans}


def bridged_steps(joints: GridJoints, i: int, k: int, src, to, cost, q_src, qn, okn, opts, spans: dict) -> tuple:
    """(cost (M,), the point each came from (M,)) of sample k+1 by bridges
    (:mod:`planner.follow.bridge`) of the steps ``src -> to`` (points) with the sources' costs
    and joints (one per step); at most ``MAX_BRIDGES`` targets, those of the smallest joint
    steps, each from its source of the smallest step. The bridges go into ``spans``."""
    M = joints.q.shape[2]
    best, arg = np.full(M, np.inf), np.zeros(M, dtype=np.int64)
    smp = joints.smp
    use = np.isfinite(cost) & okn[to]
    if smp.use_x[k] != smp.use_x[k + 1] or not use.any():  # (a reference switch: no straight segment in chi)
        return best, arg
    src, to, cost, q_src = src[use], to[use], cost[use], q_src[use]
    step = np.max(np.abs(qn[to] - q_src), axis=1)
    order = np.lexsort((step, to))
    keep = order[np.r_[True, np.diff(to[order]) != 0]]  # each target from its source of the smallest step
    keep = keep[np.argsort(step[keep], kind="stable")[:MAX_BRIDGES]]
    chi = joints.chi0 + joints.grid.offsets
    s = smp.path.s
    n = len(keep)
    got = bridges(joints.arm, smp.path, joints.rows[i], "x" if smp.use_x[k] else "z", float(smp.c[k]),
                  (np.full(n, s[k]), chi[src[keep]], q_src[keep]), (np.full(n, s[k + 1]), chi[to[keep]], qn[to[keep]]),
                  opts.max_joint_step, joints.margin)
    for j, bridge in zip(keep, got):
        if bridge is not None and cost[j] + bridge.cost < best[to[j]]:
            best[to[j]], arg[to[j]] = cost[j] + bridge.cost, src[j]
            spans[k + 1, int(to[j])] = bridge
    return best, arg


def from_joint_grid(arm, path: CartesianPath, opts: FollowOptions, bridge: bool = False) -> JointPath | None:
    """The path followed from ``opts.q0`` with the arm angles of the least-joint-motion grid path
    (each branch q0 lies on, the sampling refined where no grid path continues; with
    ``bridge``, the steps no grid step takes bridged first), or None (also for a path of more
    than ``GRID_MAX_SAMPLES`` samples)."""
    grid = Grid.build(opts.max_psi_step)

    def search(path, smp, rows, start, memo):
        grid_joints = GridJoints(arm, smp, rows, start[1], grid, opts.joint_margin, memo)
        dead = []
        for i, row in enumerate(rows):
            joints, k, spans = grid_path(grid_joints, i, opts.q0, opts, bridge)
            if joints is None:
                dead.append(k)
                continue
            bridged, joints = with_bridges(path, joints, spans)
            jp = on_one_branch(arm, bridged, opts, joints, row)
            if jp is not None:
                return jp, []
        return None, dead

    return refined_search(arm, path, opts, search)


def refined_search(arm, path: CartesianPath, opts: FollowOptions, search) -> JointPath | None:
    """``search(path, samples, rows, start, memo)`` (-> (the JointPath or None, the first
    samples no grid path reaches, one per search that died); ``memo`` for its
    :class:`GridJoints`) on the path as sampled and, where no grid
    path continues past a sample, with the intervals before it cut (the module docstring);
    None where it finds nothing, no search died (grid paths were found but none verifies:
    cutting would not help), or the path has more than ``GRID_MAX_SAMPLES`` samples."""
    reached, stalled = -np.inf, 0  # the furthest s no grid path reached; rounds since it moved
    last = {}  # (the last round's solved samples: GridJoints' memo)
    for _ in range(MAX_REFINEMENTS + 1):
        if path.n_samples > GRID_MAX_SAMPLES:
            return None
        smp = sample_path(arm, path, opts)
        rows, start = start_of(arm, smp, opts)
        now = {}
        jp, dead = search(path, smp, rows, start, (last, now))
        last = now
        if jp is not None or not dead:
            return jp
        k = max(dead)
        stalled = stalled + 1 if path.s[k] <= reached and k > 1 else 0  # (the start may need many cuts)
        if stalled == STALLED_ROUNDS:
            return None  # cutting did not take the grid paths further
        reached = max(reached, path.s[k])
        cut = np.arange(max(0, k - 2), min(path.n_samples - 1, k + 1))
        cut = cut[path.step_ratio[cut] > MIN_STEP_RATIO * REFINE_PARTS * (1 - 1e-9)]
        if not len(cut):
            return None
        path = path.refined(cut, REFINE_PARTS)
    return None


def bridged_after(arm, path: CartesianPath, opts: FollowOptions, refusal) -> JointPath | None:
    """Stage 9 of following from q0 (:mod:`planner.follow.follow`): after ``refusal`` (an
    :class:`~planner.errors.InfeasiblePathError`) for a jump, or by the exact sets within
    ``NEAR_SAMPLES`` of a q0 near a singularity (``NEAR_SINGULAR``), the path followed with the
    grid's steps bridged (``found_by`` "joint grid, bridged"); else None."""
    near = (refusal.reason == "joint limits" and (refusal.sample or 0) <= NEAR_SAMPLES
            and pair_sines(arm, opts.q0).min() < NEAR_SINGULAR)
    jp = from_joint_grid(arm, path, opts, bridge=True) if refusal.reason == "verification" or near else None
    return None if jp is None else replace(jp, found_by="joint grid, bridged")


def with_bridges(path: CartesianPath, q: np.ndarray, spans: dict) -> tuple:
    """(the path, joints (N', 7)) with the samples of the bridges ``spans`` inserted."""
    if not spans:
        return path, q
    new = [spans[k] for k in sorted(spans)]
    s = np.concatenate([path.s] + [b.s for b in new])
    q = np.concatenate([q] + [b.q for b in new])[np.argsort(s, kind="stable")]
    return path.with_samples(np.concatenate([b.s for b in new])), q
