"""Shared helpers of the benchmarks: timing by best of repeats, and issue 14's suite of lines
from a start configuration (used by planner.py and timing.py)."""

from __future__ import annotations

import time

import numpy as np


def best_of(fn, repeat: int = 5) -> float:
    """Best wall-clock time of ``fn()`` over ``repeat`` runs, seconds."""
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def interleaved(fns, items, repeat: int = 5) -> np.ndarray:
    """Mean over ``items`` of each ``fns[k](item)``'s best time of ``repeat`` runs, seconds (len(fns),).

    The functions run one after the other on each item, so a slow spell of the machine (this one
    varies by 10% from day to day and more within a minute) hits all of them alike; a ratio of
    the results is then steadier than of separate runs.
    """
    total = np.zeros(len(fns))
    for item in items:
        best = np.full(len(fns), np.inf)
        for _ in range(repeat):
            for k, fn in enumerate(fns):
                t = time.perf_counter()
                fn(item)
                best[k] = min(best[k], time.perf_counter() - t)
        total += best
    return total / max(len(items), 1)


def lines_from_q0(arm, n, seed=14, singular=None):
    """Issue 14's suite: straight lines from q0 uniform in 80% of the limits (0.1-0.3 m,
    10-60 degrees, 5 mm / 0.5 degree samples); ``singular``: None, or the joints (0-based)
    set to 0 (exactly singular) or to +-10^U(-4, -1.3) rad ("near")."""
    # (imported here: a script of this folder that imports this module has the folder, and
    # its planner.py, first on its path)
    from kinematics.rotations import rotation_about
    from planner import CartesianPath

    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q0 = rng.uniform(0.8 * arm.lower, 0.8 * arm.upper)
        if singular is not None:
            joints, how = singular
            for j in joints:
                q0[j] = 0.0 if how == "exact" else rng.choice([-1.0, 1.0]) * 10 ** rng.uniform(-4, -1.3)
        T0 = arm.fk(q0)
        T1 = T0.copy()
        d = rng.normal(size=3)
        T1[:3, 3] += d / np.linalg.norm(d) * rng.uniform(0.1, 0.3)
        ax = rng.normal(size=3)
        T1[:3, :3] = rotation_about(ax / np.linalg.norm(ax), np.deg2rad(rng.uniform(10, 60))) @ T0[:3, :3]
        path = CartesianPath.from_poses(np.stack([T0, T1]), translation_step=0.005, rotation_step=np.deg2rad(0.5))
        if np.all(arm.ik(path.poses, 0.0, "auto").status == 0):
            out.append((q0, path))
    return out
