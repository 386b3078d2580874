"""How planning scales with the number of path samples: time and peak Python memory
(tracemalloc) of follow_path and time_parameterize, 10^3 to 10^5 samples of the demo path.

Run: python benchmarks/scaling.py [--quick]   (--quick: up to 10^4 samples)

Peak memory is measured in a second run under tracemalloc (which slows Python down), the time
in a first run without it. The baseline is the smallest size of the same run: the per-sample
figures should stay flat as the path grows.
"""

from __future__ import annotations

import argparse
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

sys.path[:] = [p for p in sys.path if Path(p).resolve() != Path(__file__).resolve().parent]
from kinematics import iiwa14  # noqa: E402
from planner import CartesianPath, follow_path, time_parameterize  # noqa: E402

try:
    from planner.path import demo_waypoints  # noqa: E402
except ImportError:  # the layout before 0.2 (to measure the same sizes on an older tree)
    from planner.demo_paths import demo_waypoints  # noqa: E402


def _measure(fn):
    t = time.perf_counter()
    out = fn()
    elapsed = time.perf_counter() - t
    tracemalloc.start()
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return out, elapsed, peak


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    arm, W = iiwa14(), demo_waypoints()
    steps = (0.0025, 0.00025) if args.quick else (0.0025, 0.00025, 0.000025)
    print("samples | follow_path: time, peak, per sample | time_parameterize: time, peak, per path sample")
    base = None
    for step in steps:
        path = CartesianPath.from_poses(W, translation_step=step, rotation_step=np.deg2rad(0.5) * step / 0.005)
        n = path.n_samples
        jp, t1, m1 = _measure(lambda: follow_path(arm, path))
        _, t2, m2 = _measure(lambda: time_parameterize(arm, jp))
        row = (t1 / n * 1e6, m1 / n, t2 / n * 1e6, m2 / n)
        base = base or row
        print(f"{n:7d} | {t1:6.2f} s {m1 / 1e6:7.1f} MB {m1 / n:6.0f} B ({row[1] / base[1]:4.2f}x) "
              f"| {t2:6.2f} s {m2 / 1e6:7.1f} MB {m2 / n:6.0f} B ({row[3] / base[3]:4.2f}x); "
              f"{row[0]:5.0f} + {row[2]:4.0f} us per sample")


if __name__ == "__main__":
    main()
