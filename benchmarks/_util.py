"""Shared helpers of the benchmarks (timing by best of repeats)."""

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


def dls_ik(arm, target, seed, damping=1e-3, tol=1e-10, max_iter=200, clamp=False):
    """Damped least squares on the arm's FK towards ``target`` (4, 4) from ``seed`` (7,).

    Returns (q, iterations, converged); with ``clamp`` the joints are clamped to the limits
    after every step (as MoveIt's Cartesian-path IK does)."""
    q = np.array(seed, dtype=float)
    for it in range(max_iter):
        T = arm.fk(q)
        Re = target[:3, :3] @ T[:3, :3].T
        e = np.concatenate([target[:3, 3] - T[:3, 3], 0.5 * np.array([Re[2, 1] - Re[1, 2], Re[0, 2] - Re[2, 0], Re[1, 0] - Re[0, 1]])])
        if np.linalg.norm(e) < tol:
            return q, it, True
        J = arm.jacobian(q)
        q = q + J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(6), e)
        if clamp:
            q = np.clip(q, arm.lower, arm.upper)
    return q, max_iter, False
