"""Feasible arm-angle ranges: the analytical method vs dense sampling at 0.1 degrees.

Run: python benchmarks/feasibility.py [--quick]

Prints microseconds per pose for all 8 branches (one call; a batch of 10^4 poses) and, in the
same run, the baseline: IK at 3600 arm angles per pose (0.1 degree) with the limit check,
which is what the exact ranges replace; and the ratio. Then the cost with keep-out zones (a
table plane, a sphere and a column, the iiwa14's default capsules: all exact cases) against
the same call without (target: at most 2x), and with a box (a certified case). Last, the
cost of ``min_sine=0.25`` (the arm angles away from the shoulder and wrist singularities)
against the plain call, in a batch.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _util import best_of, interleaved  # noqa: E402

from kinematics import iiwa14  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    arm = iiwa14()
    rng = np.random.default_rng(0)
    n = 2000 if args.quick else 10_000
    poses = arm.fk(rng.uniform(arm.lower, arm.upper, (n, 7)))
    single = min(best_of(lambda: arm.feasible_arm_angles(poses[i]), 1) for i in range(50))
    batch = best_of(lambda: arm.feasible_arm_angles(poses), 2) / n
    grid = np.deg2rad(np.arange(-180.0, 180.0, 0.1))
    n_base = 20
    base = best_of(lambda: [arm.ik(np.broadcast_to(poses[i], (len(grid), 4, 4)), grid).within_limits for i in range(n_base)], 1) / n_base
    fa = arm.feasible_arm_angles(poses[:n_base])
    sampled = np.stack([arm.ik(np.broadcast_to(poses[i], (len(grid), 4, 4)), grid).within_limits.mean(axis=0) for i in range(n_base)])
    err = np.abs(fa.measure() / (2 * np.pi) - sampled).max()
    print(f"feasible arm angles, 8 branches, iiwa14 limits (numpy {np.__version__})")
    print(f"  one call        : {single * 1e6:9.1f} us per pose   (target <= 200)")
    print(f"  batch of {n:>6}  : {batch * 1e6:9.1f} us per pose   (target <= 30)")
    print(f"  baseline, dense sampling at 0.1 deg (3600 IK calls per pose, batched): {base * 1e6:9.1f} us per pose")
    print(f"  ratio baseline / exact: one call {base / single:6.1f}x, batch {base / batch:6.1f}x")
    print(f"  largest difference of the feasible fraction vs the sampling: {err:.2e} (sampling resolution {1 / 3600:.1e})")
    keep_out(arm, poses)
    away(arm, poses)


def away(arm, poses, min_sine=0.25):
    """The cost of ``min_sine`` against the plain call's, in a batch, both measured alternately."""
    n = len(poses)
    batch, kept = interleaved([lambda T: arm.feasible_arm_angles(T), lambda T: arm.feasible_arm_angles(T, min_sine=min_sine)],
                              [poses], 3) / n
    cut = float(np.mean(arm.feasible_arm_angles(poses, min_sine=min_sine).measure() < arm.feasible_arm_angles(poses).measure() - 1e-12))
    print(f"away from the singularities (min_sine = {min_sine}), same run:")
    print(f"  batch of {n:>6}  : {kept * 1e6:9.1f} us per pose   ({kept / batch:4.1f}x the plain call's {batch * 1e6:.1f} us, "
          f"best of 3 each, alternately); share of (pose, branch) sets it cuts: {cut:.2f}")


def keep_out(arm, poses):
    """The cost of the keep-out zones against the plain call's, both measured alternately here."""
    from kinematics.obstacles import Box, Cylinder, Plane, Sphere

    n = len(poses)
    zones = [Plane([0, 0, 0.0], [0, 0, 1], name="table"), Sphere([0.45, 0.25, 0.55], 0.1, name="fixture"),
             Cylinder([-0.35, 0.45, 0.5], 0.08, name="column")]
    single, one = interleaved([lambda T: arm.feasible_arm_angles(T), lambda T: arm.feasible_arm_angles(T, keep_out=zones)],
                              poses[:100])  # mean over 100 poses, each the best of 5 (both calls alternating)
    plain_np, one_np = interleaved([lambda T: arm.feasible_arm_angles(T[None]), lambda T: arm.feasible_arm_angles(T[None], keep_out=zones)],
                                   poses[:20], 3)
    batch, many = interleaved([lambda T: arm.feasible_arm_angles(T), lambda T: arm.feasible_arm_angles(T, keep_out=zones)], [poses], 3) / n
    boxed = best_of(lambda: arm.feasible_arm_angles(poses, keep_out=[Box([0.45, 0.25, 0.55], [0.2, 0.2, 0.2])]), 1) / n
    fa = arm.feasible_arm_angles(poses, keep_out=zones)
    plain = arm.feasible_arm_angles(poses)
    cut = float(np.mean(fa.measure() < plain.measure() - 1e-12))
    print(f"keep-out zones (plane, sphere, column; capsules {arm.name} default), same run:")
    print(f"  one call        : {one * 1e6:9.1f} us per pose   ({one / single:4.1f}x the plain call's {single * 1e6:.1f} us, "
          "each the mean over 100 poses of the best of 5, measured alternately; target <= 2x)")
    print(f"  a batch of one pose (the NumPy paths): {one_np * 1e6:9.1f} us, plain {plain_np * 1e6:9.1f} us: "
          f"the zones' float path is {(one_np - plain_np) / max(one - single, 1e-9):4.1f}x faster than theirs")
    print(f"  batch of {n:>6}  : {many * 1e6:9.1f} us per pose   ({many / batch:4.1f}x the plain call's {batch * 1e6:.1f} us, "
          "best of 3 each, alternately; target <= 2x)")
    print(f"  batch, one box (certified): {boxed * 1e6:9.1f} us per pose   ({boxed / batch:4.1f}x)")
    print(f"  share of (pose, branch) sets the zones cut: {cut:.2f}")


if __name__ == "__main__":
    main()
