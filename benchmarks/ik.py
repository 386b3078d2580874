"""IK speed: all 8 analytical solutions vs a damped-least-squares numerical baseline.

Run: python benchmarks/ik.py [--quick]

Prints microseconds per pose for one call and for batches of 10^3 and 10^5 poses, and the
same for the baseline (damped least squares on the same forward kinematics, from a nearby
seed, one solution), measured in the same run, with the ratio.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _util import best_of  # noqa: E402

from kinematics import iiwa14  # noqa: E402
from kinematics.numerical import dls_ik  # noqa: E402
from kinematics.rotations import rotation_angle_between  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="smaller batches (CI smoke run)")
    args = ap.parse_args(argv)
    arm = iiwa14()
    rng = np.random.default_rng(0)
    n_big = 10_000 if args.quick else 100_000
    q = rng.uniform(arm.lower, arm.upper, (n_big, 7))
    poses = arm.fk(q)
    psi = arm.arm_angle(q, "auto")

    single = best_of(lambda: arm.ik(poses[0], psi[0]), 1) and min(
        best_of(lambda: arm.ik(poses[i], psi[i]), 1) for i in range(200)
    )
    b3 = best_of(lambda: arm.ik(poses[:1000], psi[:1000]), 5) / 1000
    bbig = best_of(lambda: arm.ik(poses, psi), 2) / n_big

    # baseline: DLS from a seed 0.1 rad away, one solution per pose
    n_dls = 50
    seeds = q[:n_dls] + rng.normal(0, 0.1, (n_dls, 7))
    t = time.perf_counter()
    conv, iters = 0, 0
    for i in range(n_dls):
        _, it, ok = dls_ik(arm, poses[i], seeds[i], tol=1e-10, max_iter=200)
        conv += ok
        iters += it
    dls = (time.perf_counter() - t) / n_dls

    res = arm.ik(poses[:1000], psi[:1000])
    fk = arm.fk(res.q)
    dp = np.abs(fk[..., :3, 3] - poses[:1000, None, :3, 3]).max()
    dr = rotation_angle_between(fk[..., :3, :3], poses[:1000, None, :3, :3]).max()

    print(f"analytical IK, all 8 solutions, iiwa14 (numpy {np.__version__})")
    print(f"  one call          : {single * 1e6:9.1f} us per pose   (target <= 50)")
    print(f"  batch of 10^3     : {b3 * 1e6:9.2f} us per pose   (target <= 3)")
    print(f"  batch of {n_big:.0e}    : {bbig * 1e6:9.2f} us per pose   (target <= 3)")
    print(f"  FK(IK) max error  : {dp:.2e} m, {dr:.2e} rad over 8000 solutions")
    print(f"DLS baseline, one solution, seed 0.1 rad away: {dls * 1e6:9.1f} us per pose "
          f"({conv}/{n_dls} converged, {iters / n_dls:.1f} iterations on average)")
    print(f"ratio DLS / analytical: one call {dls / single:6.1f}x, batch {dls / bbig:8.1f}x "
          f"(the analytical figures are for 8 solutions, DLS for 1)")


if __name__ == "__main__":
    main()
