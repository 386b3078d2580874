"""Reproduce the paper's Section 6: Eqs. (49)-(55) and Tables II, III and VI.

Run: python examples/paper_case_study.py
"""

import numpy as np

from kinematics import paper_arm
from kinematics.geometry import self_motion_geometry
from kinematics.paper import paper_case_pose, paper_singular_pose, paper_tables

np.set_printoptions(precision=4, suppress=True)
arm = paper_arm()
pose = paper_case_pose()
geo = self_motion_geometry(arm, pose, "z")
print("Eq. (49)  w      =", geo.w)
print("Eq. (50)  theta4 =", np.mod(geo.theta4, 2 * np.pi), "rad")
print("Eq. (51)  l      =", np.cross(geo.w, [0, 0, 1]))
print("Eq. (52)  alpha  =", round(float(np.arccos(geo.cos_alpha)), 4), "rad")
R0 = arm.reference_attitude(pose, "z")
print("Eq. (53)  o3     =", R0[0][:, 1])
print("Eq. (54)  0R3^{psi=0} (theta4 = 5.4105):\n", R0[0])
print("Eq. (55)  0R3^{psi=0} (theta4 = 0.8727):\n", R0[1])

worst = 0.0
for case in paper_tables()["cases"]:
    T = paper_singular_pose() if case["name"] == "table_VI" else pose
    res = arm.ik(T, np.deg2rad(case["psi_deg"]), reference=case["reference"])
    q = np.rad2deg(res.q)
    err = np.abs((q - np.array(case["joints_deg"]) + 180) % 360 - 180).max()
    worst = max(worst, err)
    print(f"\n{case['name']}: psi_{case['reference']} = {case['psi_deg']} deg (max deviation from the table {err:.4f} deg)")
    for i, row in enumerate(q):
        print(f"  {i + 1}: " + " ".join(f"{v:8.2f}" for v in row))
print(f"\nall tables reproduced within {worst:.4f} deg (print precision 0.01 deg)")
print("phi (Eq. 36) at Eq. (48):", round(float(np.rad2deg(arm.reference_offset(pose))), 4), "deg")
