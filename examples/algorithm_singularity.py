"""A path whose wrist centre passes through the z0 axis (the algorithm singularity of the z
reference): the planner switches to the x reference there (with hysteresis), converting the
arm angle with phi (Eq. 36), and the joints stay continuous.

Run: python examples/algorithm_singularity.py
"""

import numpy as np

from kinematics import iiwa14, wrap_angle
from planner import CartesianPath, follow_path
from planner.path import line_over_base

arm = iiwa14()
path = CartesianPath.from_poses(line_over_base())
W = path.poses[:, :3, 3] - arm.d7 * path.poses[:, :3, 2]
print(f"closest approach of the wrist centre to the z0 axis: {np.hypot(W[:, 0], W[:, 1]).min():.2e} m")
jp = follow_path(arm, path)
print("references along the path:", "".join(jp.reference[::4]))
switches = np.flatnonzero(jp.reference[1:] != jp.reference[:-1]) + 1
print("switches at samples", switches.tolist(), "s =", np.round(jp.s[switches], 3).tolist())
step = np.abs(wrap_angle(np.diff(jp.q, axis=0))).max()
print(f"largest joint step between samples: {np.rad2deg(step):.3f} deg (continuous)")
psi_z = arm.dual_arm_angle(jp.q)[:, 0]
print(f"psi_z along the path would jump by up to {np.rad2deg(np.abs(wrap_angle(np.diff(psi_z))).max()):.1f} deg per sample near the axis")
