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
