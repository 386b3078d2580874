"""The ``armangle`` command line.

``armangle ik``: solve a pose for an arm angle and print the 8 solutions (default: the
paper's case study, Eq. 48 at psi = 0 on the paper arm), marking which are valid and within
the joint limits.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import kinematics
from kinematics.paper import paper_case_pose

ROBOTS = {"paper": kinematics.paper_arm, "iiwa7": kinematics.iiwa7, "iiwa14": kinematics.iiwa14}


def _robot(name: str):
    try:
        return ROBOTS[name]()
    except KeyError:
        raise SystemExit(f"armangle: unknown robot {name!r}; choose one of {', '.join(ROBOTS)}")


def _cmd_ik(args) -> int:
    arm = _robot(args.robot)
    if args.pose is None:
        pose = paper_case_pose()
    else:
        pose = np.array(args.pose, dtype=float).reshape(4, 4)
        if args.project:
            pose = kinematics.nearest_pose(pose)
    try:
        res = arm.ik(pose, np.deg2rad(args.psi), reference=args.reference)
    except kinematics.ArmangleError as exc:
        print(f"armangle ik: {exc}", file=sys.stderr)
        return 2
    print(f"robot {arm.name}; psi = {args.psi:g} deg about the {res.reference} reference (requested {args.reference})")
    header = "  ".join(f"{'q' + str(j + 1):>8}" for j in range(7))
    print(f"row  shoulder elbow wrist  {header}  valid  in-limits")
    for i in range(8):
        sh, el, wr = (("+" if s > 0 else "-") for s in res.branches[i])
        qs = "  ".join(f"{v:8.2f}" for v in np.rad2deg(res.q[i]))
        print(f"{i + 1:>3}  {sh:>8} {el:>5} {wr:>5}  {qs}  {'yes' if res.valid[i] else 'no':>5}  {'yes' if res.within_limits[i] else 'no':>9}")
    print("joint values in degrees, robot convention; branch signs are the chain's (theta2, theta4, theta6)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="armangle", description="Dual-arm-angle IK and joint-limit-aware planning for S-R-S arms")
    sub = p.add_subparsers(dest="command", required=True)
    ik = sub.add_parser("ik", help="print the 8 IK solutions of a pose at an arm angle")
    ik.add_argument("--robot", default="paper", choices=sorted(ROBOTS), help="built-in arm (default: paper)")
    ik.add_argument("--pose", nargs=16, type=float, metavar="T", help="world <- TCP pose, 16 numbers row-major, metres (default: Eq. 48)")
    ik.add_argument("--project", action="store_true", help="project a rounded --pose onto SE(3) first")
    ik.add_argument("--psi", type=float, default=0.0, help="arm angle in degrees (default 0)")
    ik.add_argument("--reference", default="auto", choices=["z", "x", "auto"], help="reference of psi (default auto)")
    ik.set_defaults(func=_cmd_ik)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
