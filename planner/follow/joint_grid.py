"""A corridor that sees the joints: the arm angle chosen on a grid by dynamic programming over
the joint steps that verification checks (a last resort from a start configuration q0).

The corridor of :mod:`planner.follow.corridor` keeps chi inside the feasible runs and bounds its
step per sample; it does not see how far the joints move, and near a singular arm angle of a
branch (where a shoulder or wrist joint turns fast, dq/dpsi in the hundreds) a path it finds can
still make the joints jump. Here every sample's chi is taken from the grid
``chi0 + 2 pi i / GRID_CELLS`` (chi0 the start's arm angle, so holding it is a grid path), the
joints of the branch are computed by exact IK at every grid point, and a grid path may step from
one sample to the next only where chi moves at most ``max_psi_step`` and *every joint* at most
``max_joint_step``, inside the joint limits with the margin. The path of least joint motion
(sum of squared joint steps; from q0 itself at sample 0) is found by dynamic programming over
the samples, in O(samples x window x cells). Where no grid path continues past a sample, the
intervals before it are cut into ``REFINE_PARTS`` (down to ``MIN_STEP_RATIO``) and the search
runs again, at most ``MAX_REFINEMENTS`` times, and stops after ``STALLED_ROUNDS`` rounds in a
row that do not get further along the path. A grid path found is then handled as the greedy
follower's (:func:`planner.follow.greedy.on_one_branch`: the QP's first guess, or itself,
verified like any planned path).
"""

from __future__ import annotations

import numpy as np

from kinematics.angles import wrap_angle

from ..path import CartesianPath
from .greedy import on_one_branch
from .joint_path import JointPath
from .options import FollowOptions
from .samples import MAX_REFINEMENTS, MIN_STEP_RATIO, REFINE_PARTS, sample_path
from .start import start_of

__all__ = ["from_joint_grid", "GRID_CELLS"]

#: Grid points of chi per sample (0.01 rad apart; 0.005 followed the same lines of the suites
#: of ``benchmarks/planner.py`` at twice the cost).
GRID_CELLS = 628
#: Rounds of cutting in a row that do not take the grid paths further along the path (past the
#: first interval, which a start near a singular configuration may need cut many times) before
#: the search stops.
STALLED_ROUNDS = 2
#: Samples of the longest path (after cutting) searched: the grid's joints take
#: samples x cells x 7 floats per branch, 14 MB at this size.
GRID_MAX_SAMPLES = 400
#: Grid points solved per IK call (all 8 branches; the call's temporaries grow with it).
IK_CHUNK = 8192


def _grid_joints(arm, smp, rows, chi0: float, window: int) -> np.ndarray:
    """(len(rows), N, G, 7) IK of the branches ``rows`` at every sample and grid cell that a
    grid path from chi0 can reach (``window`` cells a sample; NaN elsewhere and where
    unreachable)."""
    N, G = len(smp.c), GRID_CELLS
    span = np.minimum(G // 2, window * np.arange(N))  # sample k: cells G/2 -+ k window
    ks = np.repeat(np.arange(N), 2 * span + 1)
    cells = (G // 2 + np.concatenate([np.arange(-w, w + 1) for w in span])) % G
    chi = chi0 - np.pi + (2.0 * np.pi / G) * cells
    q = np.full((len(rows), N, G, 7), np.nan)
    for flag, ref in ((False, "z"), (True, "x")):
        at = np.flatnonzero(smp.use_x[ks] == flag)
        for part in np.array_split(at, -(-len(at) // IK_CHUNK)) if len(at) else ():  # IK's temporaries stay small
            sol = arm.ik(smp.poses[ks[part]], wrap_angle(chi[part] - smp.c[ks[part]]), ref).q  # (M, 8, 7)
            for i, row in enumerate(rows):
                q[i, ks[part], cells[part]] = sol[:, row]
    return q


def grid_path(arm, q: np.ndarray, q0: np.ndarray, opts: FollowOptions) -> tuple:
    """(joints (N, 7) with q0 first, or None; the first sample no grid path reaches, or -1):
    the least-joint-motion grid path through the grid joints ``q`` (N, G, 7) of one branch
    (see the module docstring)."""
    N = len(q)
    m = opts.joint_margin
    ok = np.all((q >= arm.lower + m) & (q <= arm.upper - m), axis=2)  # NaN compares False
    first = np.abs(wrap_angle(q[1] - q0))
    cost = np.where(ok[1] & (first.max(axis=1) <= opts.max_joint_step), np.sum(first**2, axis=1), np.inf)
    if not np.isfinite(cost).any():
        return None, 1
    window = _window(opts)
    back = np.zeros((N, GRID_CELLS), dtype=np.int64)
    cells = np.arange(GRID_CELLS)
    for k in range(1, N - 1):
        best, arg = np.full(GRID_CELLS, np.inf), np.zeros(GRID_CELLS, dtype=np.int64)
        live = np.isfinite(cost)
        for d in range(-window, window + 1):
            src = (cells - d) % GRID_CELLS  # chi_{k+1} = chi_k + d cells (periodic grid)
            use = live[src] & ok[k + 1]
            if not np.any(use):
                continue
            step = np.abs(wrap_angle(q[k + 1, use] - q[k, src[use]]))
            c = np.where(step.max(axis=1) <= opts.max_joint_step, cost[src[use]] + np.sum(step**2, axis=1), np.inf)
            to = cells[use]
            better = c < best[to]
            best[to[better]], arg[to[better]] = c[better], src[use][better]
        cost, back[k + 1] = best, arg
        if not np.isfinite(cost).any():
            return None, k + 1
    idx = np.full(N, GRID_CELLS // 2)  # (sample 0: chi0's cell; its joints are q0)
    idx[-1] = int(np.argmin(cost))
    for k in range(N - 1, 1, -1):
        idx[k - 1] = back[k, idx[k]]
    joints = q[np.arange(N), idx]
    joints[0] = q0
    return joints, -1


def _window(opts: FollowOptions) -> int:
    """Grid cells chi may move per sample (``max_psi_step``)."""
    return max(1, int(opts.max_psi_step // (2.0 * np.pi / GRID_CELLS)))


def from_joint_grid(arm, path: CartesianPath, opts: FollowOptions) -> JointPath | None:
    """The path followed from ``opts.q0`` with the arm angles of the least-joint-motion grid path
    (each branch q0 lies on, the sampling refined where no grid path continues), or None (also
    for a path of more than ``GRID_MAX_SAMPLES`` samples)."""
    reached, stalled = -np.inf, 0  # the furthest s no grid path reached; rounds since it moved
    for _ in range(MAX_REFINEMENTS + 1):
        if path.n_samples > GRID_MAX_SAMPLES:
            return None
        smp = sample_path(arm, path, opts)
        rows, start = start_of(arm, smp, opts)
        q = _grid_joints(arm, smp, rows, start[1], _window(opts))
        dead = []
        for i, row in enumerate(rows):
            joints, k = grid_path(arm, q[i], opts.q0, opts)
            if joints is None:
                dead.append(k)
                continue
            jp = on_one_branch(arm, path, opts, joints, row)
            if jp is not None:
                return jp
        if not dead:
            return None  # grid paths were found but none verifies: cutting would not help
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
