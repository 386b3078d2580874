"""Timing quality and speed: armangle's jerk-limited timing (the jerk-limited profile by
sequential linear programming on paths of a bounded grid, else the time-optimal speed profile
with plateaus and a piecewise moving-average jerk filter; local repairs, Ruckig fallback; see
planner/timing/parameterize.py) vs the time-optimal duration of the same
joint path under the same velocity and acceleration limits, computed with TOPP-RA (``toppra``,
a bench-only dependency: ``pip install -e ".[bench]"``) in the same run.

Both time every segment between waypoints rest-to-rest (the path has corners there) on the
same q(s) (IK on the Cartesian path with the planned arm angle); TOPP-RA ignores jerk, so
the ratio also prices the jerk limit. The baseline in the same run is the filtered law alone
(``TimingConfig(jerk_profile_points=0)``, the timing before the jerk-limited profile). Also
prints the largest deviation of the timed TCP from the path, and the time to time a
1000-sample path.

Run: python benchmarks/timing.py [--quick]
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

import numpy as np

# benchmarks/planner.py is named like the package: keep this folder off the import path
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
_spec = importlib.util.spec_from_file_location("_bench_util", _HERE / "_util.py")
_util = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_util)

from kinematics import iiwa14  # noqa: E402
from kinematics.errors import ArmangleError  # noqa: E402
from kinematics.rotations import rotation_about, rotation_angle_between  # noqa: E402
from planner import CartesianPath, InfeasiblePathError, TimingError, follow_path, time_parameterize  # noqa: E402
from planner.path import demo_waypoints, line_over_base  # noqa: E402
from planner.timing import TimingConfig  # noqa: E402


def toppra_duration(arm, jp, n_grid=400, on_samples=False):
    """TOPP-RA's duration of the joint path, each stretch rest to rest: on a uniform grid of
    ``n_grid`` points, or (``on_samples``) on the path's own samples with every interval cut
    in ten (a path refined near a singular start has its fast turns between samples a uniform
    grid does not see)."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    ta.setup_logging("WARNING")
    total = 0.0
    for w in range(jp.cartesian.n_stretches):  # each stretch rest to rest, as armangle times it
        s = np.linspace(w, w + 1, 200)
        if on_samples:
            own = jp.s[(jp.s >= w) & (jp.s <= w + 1)]
            s = np.unique(np.concatenate([np.linspace(a, b, 11) for a, b in zip(own[:-1], own[1:])]))
        q = jp.configuration_at(arm, s)
        path = ta.SplineInterpolator(s - w, q)
        vlim = np.stack([-arm.max_velocity, arm.max_velocity], axis=1)
        alim = np.stack([-arm.max_acceleration, arm.max_acceleration], axis=1)
        inst = algo.TOPPRA(
            [constraint.JointVelocityConstraint(vlim), constraint.JointAccelerationConstraint(alim)],
            path, gridpoints=s - w if on_samples else np.linspace(0, 1, n_grid), parametrizer="ParametrizeConstAccel",
        )
        traj = inst.compute_trajectory(0, 0)
        total += traj.duration
    return total


FILTER_ONLY = TimingConfig(jerk_profile_points=0)


def _short_line_suite(arm, n, seed=2026):
    """Issue 13's suite: n seeded random short straight lines (0.1-0.3 m, 10-60 degrees, from
    q0 uniform in 80% of the limits), rest to rest; duration / TOPP-RA's per line, and the
    time to time a line, by the default timing and by the filtered law alone."""
    rng = np.random.default_rng(seed)
    ratios, base, bounds, secs = [], [], [], [[], []]
    while len(ratios) < n:
        q0 = rng.uniform(0.8 * arm.lower, 0.8 * arm.upper)
        T0 = arm.fk(q0)
        d, ax = rng.normal(size=3), rng.normal(size=3)
        T1 = T0.copy()
        T1[:3, 3] += d / np.linalg.norm(d) * rng.uniform(0.1, 0.3)
        T1[:3, :3] = rotation_about(ax / np.linalg.norm(ax), np.deg2rad(rng.uniform(10, 60))) @ T0[:3, :3]
        try:
            jp = follow_path(arm, CartesianPath.from_poses(np.stack([T0, T1])))
            durations = []
            for k, cfg in enumerate((None, FILTER_ONLY)):
                t = time.perf_counter()
                durations.append(time_parameterize(arm, jp, config=cfg).duration)
                secs[k].append(time.perf_counter() - t)
            t_opt = toppra_duration(arm, jp)
        except ImportError:
            print("  short-line suite: TOPP-RA is not installed")
            return
        except ArmangleError:
            continue  # an infeasible line: the suite is of timings
        ratios.append(durations[0] / t_opt)
        base.append(durations[1] / t_opt)
        bounds.append(max(t_opt, _point_to_point(arm, jp.q[0], jp.q[-1])) / t_opt)
    r, r0, b = np.array(ratios), np.array(base), np.array(bounds)
    print(f"  {n} random short lines: duration / TOPP-RA median {np.median(r):.3f}x, min {r.min():.2f}x, "
          f"max {r.max():.2f}x (targets: median <= 1.20x, worst <= 1.5x)")
    print(f"    baseline (the filtered law alone): median {np.median(r0):.3f}x, max {r0.max():.2f}x; "
          f"default / baseline per line: median {np.median(r / r0):.3f}, max {(r / r0).max():.3f}")
    print(f"    time to time a line: {1e3 * np.mean(secs[0]):.1f} ms (baseline {1e3 * np.mean(secs[1]):.1f} ms, "
          f"ratio {np.mean(secs[0]) / np.mean(secs[1]):.1f})")
    print(f"    lower bound with the jerk limit, max(TOPP-RA, Ruckig point to point) / TOPP-RA: median "
          f"{np.median(b):.2f}x, max {b.max():.2f}x; armangle / that bound: median {np.median(r / b):.2f}x, max {(r / b).max():.2f}x")


def _from_q0_suites(arm, quick):
    """Issue 14's lines from q0 (benchmarks/planner.py), generic and near-singular: the timed
    duration over TOPP-RA's on the path's own samples, per suite, and the worst lines."""
    for label, n, singular in (("generic", 30, None), ("near-singular", 50, ((1, 5), "near"))):
        n = min(n, 15) if quick else n
        rows, secs = [], []
        for i, (q0, path) in enumerate(_util.lines_from_q0(arm, n, singular=singular)):
            try:
                jp = follow_path(arm, path, q0=q0)
                t = time.perf_counter()
                duration = time_parameterize(arm, jp).duration
                secs.append(time.perf_counter() - t)
                t_opt = toppra_duration(arm, jp, on_samples=True)
            except ImportError:
                print("  from-q0 suites: TOPP-RA is not installed")
                return
            except (InfeasiblePathError, TimingError):
                continue
            rows.append((duration / t_opt, duration, t_opt, i))
        r = np.array([x[0] for x in rows])
        worst = ", ".join(f"line {i} {d:.2f} s ({o:.2f})" for _, d, o, i in sorted(rows, reverse=True)[:3])
        print(f"  from q0, {label} ({len(rows)} of {n} lines timed): duration / TOPP-RA median {np.median(r):.2f}x, "
              f"90% {np.percentile(r, 90):.2f}x, max {r.max():.2f}x; {sum(x[1] for x in rows):.1f} s in all "
              f"(TOPP-RA {sum(x[2] for x in rows):.1f} s); timed in {1e3 * np.mean(secs):.0f} ms a line")
        print(f"    longest against TOPP-RA: {worst}")


def _point_to_point(arm, q_start, q_end) -> float:
    """Seconds of Ruckig's time-optimal jerk-limited rest-to-rest motion from q_start to q_end,
    every joint free of the path (offline ``calculate``): a lower bound for any motion that
    follows the path under the same limits."""
    from ruckig import InputParameter, Ruckig
    from ruckig import Trajectory as RuckigTrajectory

    inp = InputParameter(7)
    inp.current_position, inp.target_position = q_start.tolist(), q_end.tolist()
    inp.current_velocity = inp.current_acceleration = inp.target_velocity = inp.target_acceleration = [0.0] * 7
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = arm.max_velocity.tolist(), arm.max_acceleration.tolist(), arm.max_jerk.tolist()
    traj = RuckigTrajectory(7)
    Ruckig(7).calculate(inp, traj)
    return traj.duration


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    arm = iiwa14()
    cases = {"demo loop": demo_waypoints(), "line over the base": line_over_base(), "demo, first 3": demo_waypoints()[:3]}
    print("timing: armangle (jerk-limited) vs TOPP-RA (velocity + acceleration only), iiwa14")
    worst_dev = (0.0, 0.0)
    for name, W in cases.items():
        jp = follow_path(arm, CartesianPath.from_poses(W))
        tr = time_parameterize(arm, jp)
        t0 = time.perf_counter()
        baseline = time_parameterize(arm, jp, config=FILTER_ONLY).duration
        t_base = time.perf_counter() - t0
        t0 = time.perf_counter()
        time_parameterize(arm, jp)
        t_new = time.perf_counter() - t0
        try:
            t_opt = toppra_duration(arm, jp)
        except ImportError:
            t_opt = float("nan")
        fk = arm.fk(tr.q)
        at = jp.cartesian.pose_at(tr.s)
        dp = np.linalg.norm(fk[:, :3, 3] - at[:, :3, 3], axis=1).max()
        dr = np.rad2deg(rotation_angle_between(fk[:, :3, :3], at[:, :3, :3]).max())
        worst_dev = (max(worst_dev[0], dp), max(worst_dev[1], dr))
        print(f"  {name:<20}: {tr.duration:7.3f} s vs TOPP-RA {t_opt:7.3f} s  ratio {tr.duration / t_opt:5.2f} (target <= 1.25); "
              f"baseline {baseline / t_opt:5.2f}; timed in {1e3 * t_new:.0f} ms (baseline {1e3 * t_base:.0f} ms)")
    print(f"  largest TCP deviation from the path: {worst_dev[0] * 1e3:.2e} mm, {worst_dev[1]:.2e} deg (limits 0.1 mm, 0.05 deg)")
    _short_line_suite(arm, 8 if args.quick else 30)
    _from_q0_suites(arm, args.quick)
    long = follow_path(arm, CartesianPath.from_poses(demo_waypoints(), translation_step=0.0025))
    runs = []
    for _ in range(5):
        t = time.perf_counter()
        tr = time_parameterize(arm, long)
        runs.append(time.perf_counter() - t)
    el = float(np.median(runs))
    print(f"  timing a {long.n_samples}-sample path: {1e3 * el:.0f} ms (median of 5, best {1e3 * min(runs):.0f}) "
          f"for {len(tr.t)} samples at 1 kHz (target <= 50 ms)")


if __name__ == "__main__":
    main()
