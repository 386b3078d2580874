"""Path following on a seeded suite of random paths on the iiwa14, in one run:

(a) this planner (free branch and start; and from the suite's start configuration q0),
(b) constant arm angle at its start value (IK with psi = psi(q0) on q0's branch at every sample),
(c) a greedy numerical baseline in the style of MoveIt's computeCartesianPath: damped least
    squares seeded from the previous sample, joint limits clamped, a jump threshold.

Success: every sample reached (1e-6 m / rad), every joint within limits, no joint step above
0.2 rad. Then issue 14's "from q0" suites: straight lines from a start configuration q0
(generic, near-singular and exactly singular shoulders and wrists), armangle with either
preference against a greedy numerical follower (:func:`kinematics.numerical.greedy_follow`:
damped least squares seeded from the previous sample, 0.01 rad inside the limits, a branch
change accepted only as a continuous pass; and the same with only its samples checked, as
numerical path following usually is), with the cases only one of them follows. Then the
generic lines from q0 with ``min_sine=0.25`` (the corridor first keeping the shoulder and wrist
away from their singularities) against the default (off): lines followed, planning time, how
many come that near a singularity, and the timed duration. Also prints the planning time of a
1000-sample path.

Run: python benchmarks/planner.py [--quick]
"""

from __future__ import annotations

import argparse
import collections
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
from kinematics.numerical import dls_ik, greedy_follow  # noqa: E402
from kinematics.rotations import rotation_about  # noqa: E402
from planner import CartesianPath, InfeasiblePathError, TimingError, follow_path, time_parameterize  # noqa: E402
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
        q, _, ok = dls_ik(arm, T, q, damping=0.05, tol=1e-6, max_iter=100, clamp=True)
        if not ok or np.abs(q - q_prev).max() > JUMP:
            return False
    return True


def _switches_branch(arm, q) -> bool:
    """True if a joint sequence changes the sign of sin q2 or sin q6 (crosses a singularity)."""
    sines = np.sin(arm.to_chain(q)[:, [1, 5]])
    signs = np.sign(sines[np.abs(sines).min(axis=1) > 1e-9])
    return bool(np.any(signs[1:] != signs[:-1]))


def from_q0_suite(arm, n, label, singular=None):
    """armangle from q0 (both preferences) against the greedy DLS on the same lines."""
    lines = _util.lines_from_q0(arm, n, singular=singular)
    t = {"greedy": 0.0, "samples": 0.0, "auto": 0.0, "start": 0.0, "middle": 0.0}
    ok = {k: np.zeros(n, bool) for k in t}
    switch = np.zeros(n, bool)
    found = collections.Counter()  # the stage that found each path of the default (JointPath.found_by)
    for i, (q0, path) in enumerate(lines):
        t0 = time.perf_counter()
        g = greedy_follow(arm, path.poses, q0, max_joint_step=JUMP, margin=0.01)
        t["greedy"] += time.perf_counter() - t0
        ok["greedy"][i] = g.ok
        t0 = time.perf_counter()
        loose = greedy_follow(arm, path.poses, q0, max_joint_step=JUMP, margin=0.01, levels=None)
        t["samples"] += time.perf_counter() - t0
        ok["samples"][i] = loose.ok
        switch[i] = loose.ok and _switches_branch(arm, loose.q)
        for prefer in ("auto", "start", "middle"):
            t0 = time.perf_counter()
            try:
                jp = follow_path(arm, path, q0=q0, prefer=prefer)
                ok[prefer][i] = True
                if prefer == "auto":
                    found[jp.found_by + ("" if jp.arm_angle_optimised else " (arm angle not optimised)")] += 1
            except InfeasiblePathError:
                pass
            t[prefer] += time.perf_counter() - t0
    only_g = ok["greedy"] & ~ok["auto"]
    print(f"from q0, {label}: {n} seeded lines (0.1-0.3 m, 10-60 deg, q0 in 80% of the limits)")
    for k, name in (("auto", "armangle (default: 'start', then 'middle')"), ("start", "armangle, prefer='start' (hold q0's)"),
                    ("middle", "armangle, prefer='middle'"),
                    ("greedy", "greedy DLS (previous-sample seed)"),
                    ("samples", "greedy DLS, its samples only checked")):
        print(f"  {name:<42}: {ok[k].sum():3d}/{n} ({100 * ok[k].mean():5.1f}%), {1e3 * t[k] / n:7.1f} ms per path")
    print("  found by (default): " + ", ".join(f"{how} {k}" for how, k in found.most_common()))
    only_s = ok["samples"] & ~ok["auto"]
    print(f"  greedy only: {only_g.sum()}; armangle only: {(ok['auto'] & ~ok['greedy']).sum()}; greedy (samples only) "
          f"only: {only_s.sum()} ({(only_s & switch).sum()} of them change branch between two samples without a "
          f"continuous pass)")


def min_sine_suite(arm, n, min_sine=0.25):
    """The generic lines from q0 with the default (``min_sine=0``) and with ``min_sine``."""
    lines = _util.lines_from_q0(arm, n)
    print(f"from q0, generic, {n} lines: min_sine = {min_sine} (the corridor first away from the singularities) "
          f"against the default (0, off)")
    durations = {}
    for value in (0.0, min_sine):
        ok, near, t_plan, dur = 0, 0, 0.0, []
        for q0, path in lines:
            t0 = time.perf_counter()
            try:
                jp = follow_path(arm, path, q0=q0, min_sine=value)
            except InfeasiblePathError:
                dur.append(np.nan)
                continue
            t_plan += time.perf_counter() - t0
            ok += 1
            near += bool(np.abs(np.sin(arm.to_chain(jp.q)[:, [1, 5]])).min() < min_sine)
            try:
                dur.append(time_parameterize(arm, jp).duration)
            except TimingError:
                dur.append(np.nan)
        durations[value] = np.array(dur)
        print(f"  min_sine = {value:<4}: {ok:3d}/{n} followed, {1e3 * t_plan / n:6.1f} ms per path, {near:3d} come within "
              f"|sin| < {min_sine}, timed in {np.nansum(dur):7.2f} s in all")
    a, b = durations[0.0], durations[min_sine]
    both = np.isfinite(a) & np.isfinite(b)
    r = b[both] / a[both]
    changed = np.abs(r - 1.0) > 1e-9
    print(f"  duration with / without, on the {changed.sum()} lines it changes: median {np.median(r[changed]) if changed.any() else 1:.3f}, "
          f"{r.min():.3f}-{r.max():.3f}")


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
    m = 30 if args.quick else 100
    from_q0_suite(arm, m, "generic")
    from_q0_suite(arm, m // 2, "q2 and q6 near 0 (1e-4 to 0.05 rad)", singular=((1, 5), "near"))
    from_q0_suite(arm, m // 2, "q2 = 0 exactly", singular=((1,), "exact"))
    from_q0_suite(arm, m // 2, "q6 = 0 exactly", singular=((5,), "exact"))
    from_q0_suite(arm, m // 5, "q2 = q6 = 0 exactly (a coupled pair may turn first, the TCP held)", singular=((1, 5), "exact"))
    min_sine_suite(arm, 10 if args.quick else 40)
    long = CartesianPath.from_poses(demo_waypoints(), translation_step=0.0025)
    t = min(_time(lambda: follow_path(arm, long)) for _ in range(3))
    print(f"planning time of a {long.n_samples}-sample path (demo path at 2.5 mm): {1e3 * t:.0f} ms (target <= 100 ms)")


def _time(fn):
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


if __name__ == "__main__":
    main()
