"""Path following on a seeded suite of random paths on the iiwa14, in one run:

(a) this planner (free branch and start; and from the suite's start configuration q0),
(b) constant arm angle at its start value (IK with psi = psi(q0) on q0's branch at every sample),
(c) a greedy numerical baseline in the style of MoveIt's computeCartesianPath: damped least
    squares seeded from the previous sample, joint limits clamped, a jump threshold.

Success: every sample reached (1e-6 m / rad), every joint within limits, no joint step above
0.2 rad. Also prints the planning time of a 1000-sample path (IK, ranges, corridor and QP).

Run: python benchmarks/planner.py [--quick]
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

import numpy as np

# this file is named like the package it measures: keep its folder off the import path
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
_spec = importlib.util.spec_from_file_location("_bench_util", _HERE / "_util.py")
_util = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_util)

from kinematics import branch_index, iiwa14, wrap_angle  # noqa: E402
from kinematics.rotations import rotation_about  # noqa: E402
from planner import CartesianPath, InfeasiblePathError, follow_path  # noqa: E402
from planner.path import demo_waypoints  # noqa: E402

JUMP = 0.2


def suite(arm, n, seed=2026):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = rng.uniform(arm.lower * 0.9, arm.upper * 0.9)
        Ts = [arm.fk(q)]
        for _ in range(2):
            T = Ts[-1].copy()
            d = rng.normal(size=3)
            T[:3, 3] += d * rng.uniform(0.15, 0.35) / np.linalg.norm(d)
            ax = rng.normal(size=3)
            T[:3, :3] = rotation_about(ax / np.linalg.norm(ax), rng.uniform(0.2, 1.0)) @ T[:3, :3]
            Ts.append(T)
        try:
            path = CartesianPath.from_poses(np.stack(Ts), translation_step=0.005)
        except ValueError:
            continue
        # keep paths whose samples are all reachable (the suite is about joint limits)
        if np.any(arm.ik(path.poses, 0.0, "auto").status != 0):
            continue
        out.append((q, path))
    return out


def constant_psi(arm, q0, path):
    row = branch_index(arm.branch(q0))
    psi0 = arm.arm_angle(q0, "auto")
    q = arm.ik(path.poses, psi0, "auto").q[:, row]
    return bool(np.all(arm.within_limits(q)) and np.abs(wrap_angle(np.diff(q, axis=0))).max() <= JUMP)


def greedy_dls(arm, q0, path):
    q = q0.copy()
    for T in path.poses[1:]:
        q_prev = q
        q, _, ok = _util.dls_ik(arm, T, q, damping=0.05, tol=1e-6, max_iter=100, clamp=True)
        if not ok or np.abs(q - q_prev).max() > JUMP:
            return False
    return True


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    arm = iiwa14()
    paths = suite(arm, 8 if args.quick else 30)
    res = {k: [0, 0.0] for k in ("planner", "planner from q0", "constant psi", "greedy DLS")}
    for q0, path in paths:
        for name, fn in (
            ("planner", lambda: follow_path(arm, path)),
            ("planner from q0", lambda: follow_path(arm, path, q0=q0)),
            ("constant psi", lambda: constant_psi(arm, q0, path) or None),
            ("greedy DLS", lambda: greedy_dls(arm, q0, path) or None),
        ):
            t = time.perf_counter()
            try:
                ok = fn() is not None
            except InfeasiblePathError:
                ok = False
            res[name][1] += time.perf_counter() - t
            res[name][0] += ok
    n = len(paths)
    samples = np.mean([p.n_samples for _, p in paths])
    print(f"suite: {n} seeded random 3-waypoint paths on the iiwa14, {samples:.0f} samples on average (5 mm / 0.5 deg)")
    base = res["greedy DLS"][1] / n
    for name, (ok, t) in res.items():
        print(f"  {name:<16}: success {ok:3d}/{n} ({100 * ok / n:5.1f}%), {1e3 * t / n:8.1f} ms per path ({t / n / base:5.2f}x the DLS time)")
    long = CartesianPath.from_poses(demo_waypoints(), translation_step=0.0025)
    t = min(_time(lambda: follow_path(arm, long)) for _ in range(3))
    print(f"planning time of a {long.n_samples}-sample path (demo path at 2.5 mm): {1e3 * t:.0f} ms (target <= 100 ms)")


def _time(fn):
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


if __name__ == "__main__":
    main()
