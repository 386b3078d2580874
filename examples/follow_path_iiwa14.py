"""Joint-limit-aware path following on the KUKA LBR iiwa 14: a path that no constant arm angle
can follow on any branch, planned, timed at 1 kHz and checked.

Run: python examples/follow_path_iiwa14.py
"""

import numpy as np

from kinematics import iiwa14, nearest_pose
from planner import plan

arm = iiwa14()
waypoints = nearest_pose(np.array([  # world <- TCP, metres (rounded to 5 decimals, hence nearest_pose)
    [[0.43014, -0.50106, -0.75094, -0.06588], [-0.90179, -0.27714, -0.33163, 0.44835], [-0.04195, 0.81984, -0.57106, 0.36496], [0, 0, 0, 1]],
    [[0.31577, -0.81262, -0.48984, 0.18004], [-0.59543, 0.23224, -0.76911, 0.29849], [0.73875, 0.53452, -0.41052, 0.4659], [0, 0, 0, 1]],
    [[0.7094, -0.41898, -0.56675, 0.32029], [-0.25574, 0.59631, -0.76093, 0.18567], [0.65677, 0.68475, 0.31588, 0.24901], [0, 0, 0, 1]],
]))

# every constant arm angle breaks a joint limit somewhere on this path, on every branch (tests/test_planner.py checks it)
result = plan(arm, waypoints)
jp, tr = result.path, result.trajectory
print(f"branch (shoulder, elbow, wrist) = {tuple(int(v) for v in jp.branch)}; branches able to follow: {int(jp.feasible_branches.sum())}/8")
print(f"arm angle varies over {np.rad2deg(np.ptp(jp.chi)):.1f} deg along the path")
print(f"trajectory: {tr.duration:.3f} s, {len(tr.t)} samples at 1 kHz")
for k, lim, name in ((1, arm.max_velocity, "velocity"), (2, arm.max_acceleration, "acceleration"), (3, arm.max_jerk, "jerk")):
    ratio = np.max(np.abs(np.diff(tr.q, k, axis=0)) / tr.dt**k / lim)
    print(f"  largest {name:<12} / limit: {ratio:.3f}")
margin = np.min(np.minimum(tr.q - arm.lower, arm.upper - tr.q))
print(f"  closest approach to a position limit: {np.rad2deg(margin):.2f} deg")
tr.save("follow_path_iiwa14.csv")
print("wrote follow_path_iiwa14.csv")
