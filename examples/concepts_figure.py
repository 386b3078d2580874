"""The README's concept figures, drawn from the library itself (public API only).

1. ``docs/concepts-arm-angle.png``: one TCP pose of the iiwa14 and its self-motion. S and W
   stay put; the elbow E turns on a circle about the line SW; the arm angle psi is the angle
   of the plane S-E-W from the reference plane (spanned by SW and the base's z0 axis).
2. ``docs/concepts-feasible.png``: along the demo path, the arm angles of the plan's branch
   at which every joint is inside its limits (white), and the psi(s) the planner chose.

Run: python examples/concepts_figure.py [output folder, default docs]
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from kinematics import iiwa14  # noqa: E402
from planner import plan  # noqa: E402
from planner.path import demo_waypoints  # noqa: E402
from planner.viz.plots import plot_feasibility  # noqa: E402


def arm_angle_figure(path: Path) -> Path:
    """Panel 1: the elbow circle of one pose, with the arm drawn at four arm angles."""
    arm = iiwa14()
    q_home = np.deg2rad([0.0, 40.0, 0.0, -80.0, 0.0, 60.0, 0.0])
    pose = arm.fk(q_home)
    row = 0 if arm.branch(q_home)[1] < 0 else 4
    ring = np.linspace(-np.pi, np.pi, 181)
    q_ring = arm.ik_branch(np.broadcast_to(pose, (len(ring), 4, 4)), ring, row, "z")
    sew = arm.sew(q_ring)  # (n, 3, 3): S, E, W
    fig = plt.figure(figsize=(6.5, 5.5))
    ax = fig.add_subplot(projection="3d")
    S, W = sew[0, 0], sew[0, 2]
    ax.plot(*sew[:, 1].T, color="0.6", lw=1.5, label="elbow circle (the self-motion)")
    ax.plot(*np.stack([S, W]).T, color="k", ls="--", lw=1, label="S-W (fixed by the pose)")
    ax.plot(*np.stack([S, S + np.array([0.0, 0.0, 0.15])]).T, color="C2", lw=1, label="z0 (reference plane: z0 and SW)")
    for k, deg in enumerate((0, 90, 180, -90)):
        i = int(np.argmin(np.abs(ring - np.deg2rad(deg))))
        P = sew[i]
        ax.plot(*P.T, "-o", color=f"C{k}", lw=2, ms=4, label=f"S-E-W at psi = {deg} deg")
    ax.plot(*np.stack([W, pose[:3, 3]]).T, color="k", lw=2)
    ax.scatter(*pose[:3, 3], color="k", s=20)
    for name, p in (("S", S), ("W", W), ("TCP", pose[:3, 3])):
        ax.text(*(p + [0.02, 0.0, 0.02]), name)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title("one TCP pose, its arm angles psi (iiwa14)")
    ax.legend(loc="upper left", fontsize=7)
    ax.set_box_aspect((1, 1, 1))
    lo, hi = np.min(sew.reshape(-1, 3), axis=0) - 0.05, np.max(sew.reshape(-1, 3), axis=0) + 0.05
    mid, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo))
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None) -> list:
    """Write both figures into the folder ``argv[0]`` (default ``docs``); return their paths."""
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0] if argv else "docs")
    out.mkdir(parents=True, exist_ok=True)
    first = arm_angle_figure(out / "concepts-arm-angle.png")
    second = plot_feasibility(plan(iiwa14(), demo_waypoints()), out / "concepts-feasible.png")
    return [str(first), str(second)]


if __name__ == "__main__":
    for p in main():
        print(p)
