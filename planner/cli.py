"""The ``armangle`` command line.

* ``armangle demo [--out DIR]``: plan the built-in demo path on the iiwa14 and write the
  trajectory CSV, the HTML preview and the plots into DIR (default ``armangle-demo``).
* ``armangle plan PATH_FILE -o traj.csv [--html preview.html] [--plots DIR]``: plan a path
  file (see :mod:`planner.io.path_file`); the output format follows the extension (.csv, .npz, .json, .yaml, .mcap).
* ``armangle ik [--robot NAME | --urdf FILE]``: the 8 IK solutions of a pose and each
  branch's feasible arm angles (default: the robot's own example pose, the paper's Eq. 48 for
  the paper arm, at psi = 0).
* ``armangle preview traj.csv [--html out.html | --live] [--robot NAME]``: preview a
  trajectory file with the arm it records (``--robot`` only for a file of the first format,
  which records none; a different arm is refused).

Every output target is checked before any planning (its folder must exist; armangle creates
only the folders ``demo --out`` and ``--plots`` name, not their parents) and every file is
written atomically. Exit codes: 0 done, 2 bad input or output (one line naming it), 3
infeasible path, 130 interrupted; never a traceback.
"""

from __future__ import annotations

import argparse
import importlib.util
import signal
import sys
import time
from pathlib import Path

import numpy as np

import kinematics
from kinematics import PRESETS, ArmangleError, InvalidArgumentError, arm_differences, branch_name, from_urdf, kuka_redundancy, preset
from kinematics.kuka import is_lbr_iiwa
from kinematics.paper import paper_case_pose

from .errors import InfeasiblePathError, PathFileError
from .follow.reconfigure import start_motion_note
from .io import load_path_file, urdf_visuals_of
from .io.trajectory_file import EXTENSIONS
from .path import demo_waypoints
from .plan import plan
from .timing import RateLimits, read_trajectory

__all__ = ["main", "build_parser"]


def _progress(msg: str) -> None:
    """A progress line on stderr."""
    print(f"[armangle] {msg}", file=sys.stderr, flush=True)


class _OutputError(ArmangleError):
    """An output target that cannot be written (named by the option)."""


def _check_file_target(option: str, target, extensions=None) -> None:
    """Raise :class:`_OutputError` unless ``target`` can be written as a file: its folder exists,
    it is not a folder, and (with ``extensions``) its extension is one of them."""
    t = Path(target)
    if extensions and t.suffix.lower() not in extensions:
        raise _OutputError(f"{option} {target}: the file type must be one of {', '.join(extensions)}")
    if t.is_dir():
        raise _OutputError(f"{option} {target}: is a folder, not a file")
    if not t.resolve().parent.is_dir():
        raise _OutputError(f"{option} {target}: the folder {t.parent} does not exist")


def _check_dir_target(option: str, target) -> None:
    """Raise :class:`_OutputError` unless ``target`` is a folder or can be created (its parent exists)."""
    t = Path(target)
    if t.exists() and not t.is_dir():
        raise _OutputError(f"{option} {target}: exists and is not a folder")
    if not t.exists() and not t.resolve().parent.is_dir():
        raise _OutputError(f"{option} {target}: its parent folder {t.parent} does not exist")


#: A configuration of each built-in arm whose pose is ``armangle ik``'s default (the paper arm's is its Eq. 48).
EXAMPLE_JOINTS = {"iiwa14": (0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0), "iiwa7": (0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0)}


def _intervals(arm, pose, reference) -> list:
    """Per IK row, its feasible arm angles as text ('[a, b] deg' pieces)."""
    fa = arm.feasible_arm_angles(pose, reference)
    rows = []
    for i in range(8):
        iv = fa.intervals((), i).intervals
        rows.append(", ".join(f"[{np.rad2deg(a):.1f}, {np.rad2deg(b):.1f}]" for a, b in iv) or "none")
    return rows


#: The example joints (degrees) of an arm read from a URDF: the elbow and the wrist bent.
URDF_EXAMPLE_DEG = (0.0, 35.0, 0.0, -80.0, 0.0, 60.0, 0.0)


def _ik_arm_and_pose(args) -> tuple:
    """(arm, pose, where the pose comes from, the example's joints or None) of ``armangle ik``."""
    if args.urdf:
        arm = kinematics.from_urdf(args.urdf)
        q_ex = np.clip(np.deg2rad(URDF_EXAMPLE_DEG), arm.lower, arm.upper)
    else:
        arm = preset(args.robot)
        q_ex = None if args.robot == "paper" else np.array(EXAMPLE_JOINTS[args.robot])
    if args.pose is not None:
        pose = np.array(args.pose, dtype=float).reshape(4, 4)
        source = "--pose"
        if args.project:
            pose = kinematics.nearest_pose(pose)
            source += " (projected onto SE(3))"
        return arm, pose, source, None
    if q_ex is None:
        return arm, paper_case_pose(), "the paper's Eq. (48)", None
    return arm, arm.fk(q_ex), f"the {arm.name} at q = {np.round(q_ex, 4).tolist()} rad", q_ex


def _cmd_ik(args) -> int:
    """``armangle ik``: the 8 solutions of a pose at an arm angle, and each branch's feasible arm angles."""
    arm, pose, source, q_ex = _ik_arm_and_pose(args)
    if args.psi is None:  # the example's own arm angle (0 for the paper's case and for --pose)
        args.psi = 0.0 if q_ex is None else float(np.rad2deg(arm.arm_angle(q_ex, args.reference)))
    res = arm.ik(pose, np.deg2rad(args.psi), reference=args.reference)
    feasible = _intervals(arm, pose, "x" if str(res.reference) == "x" else "auto")
    print(f"robot {arm.name}; pose ({source}), world <- TCP, metres:")
    for row in pose:
        print("  " + "  ".join(f"{v:9.4f}" for v in row))
    print(f"psi = {args.psi:g} deg about the {res.reference} reference (requested {args.reference})")
    header = "  ".join(f"{'q' + str(j + 1):>8}" for j in range(7))
    if arm.joint_names != kinematics.arm.DEFAULT_JOINT_NAMES:
        print("joints: " + ", ".join(arm.joint_label(j) for j in range(7)))
    print(f"row  shoulder elbow wrist  {header}  in-limits  feasible psi (deg) of the branch")
    for i in range(8):
        sh, el, wr = (("+" if s > 0 else "-") for s in res.branches[i])
        qs = "  ".join(f"{v:8.2f}" for v in np.rad2deg(res.q[i]))
        print(f"{i + 1:>3}  {sh:>8} {el:>5} {wr:>5}  {qs}  {'yes' if res.within_limits[i] else 'no':>9}  {feasible[i]}")
    print("joint values in degrees, robot convention; branch signs are the chain's (theta2, theta4, theta6)")
    if is_lbr_iiwa(arm):
        _print_kuka_redundancy(arm, res.q)
    if not np.any(res.within_limits):
        print(f"no solution is within the joint limits at psi = {args.psi:g} deg: choose --psi inside a branch's "
              "feasible interval above")
    return 0


def _print_kuka_redundancy(arm, q) -> None:
    """The KUKA Sunrise redundancy values (E1, status, turn) of the solutions q (8, 7) of an iiwa."""
    ok = np.all(np.isfinite(q), axis=1)
    r = kuka_redundancy(arm, np.where(ok[:, None], q, 0.0))
    print("KUKA Sunrise redundancy of each row (E1 = q3; status, turn bits: see the README):")
    print("row  E1 (deg)  status       turn")
    for i in np.flatnonzero(ok):
        print(f"{i + 1:>3}  {np.rad2deg(r.e1[i]):8.2f}   {int(r.status[i]):#05b}  {int(r.turn[i]):#09b}")


def _visuals_note(visuals):
    """A progress line for URDF visuals that will not be drawn (a mesh did not resolve)."""
    if visuals is not None and visuals.unresolved:
        link, name = visuals.unresolved[0]
        _progress(f"{len(visuals.unresolved)} URDF mesh(es) did not resolve (first: {name!r} of {link}; give "
                  "--package-root): the preview draws the built-in shapes")


def _write_outputs(p, path_name, traj_file, html=None, plots=None, visuals=None):
    """Write the trajectory and, if asked, the preview (titled with the robot, ``path_name``,
    the waypoints and the duration; a URDF's ``visuals`` when they all resolve) and the plots."""
    from .viz import save_plots, save_preview  # meshcat and matplotlib load on first use

    _progress(f"writing {traj_file}")
    p.trajectory.save(traj_file)
    if html:
        _progress(f"writing the preview {html}")
        title = f"{p.arm.name}: {path_name}, {len(p.cartesian.waypoints)} waypoints, {p.trajectory.duration:.2f} s"
        save_preview(p, html, title=title, visuals=visuals)
    if plots:
        _progress(f"writing plots into {plots}")
        save_plots(p, plots)


#: With at least this many blends clipped (and most of them), the summary suggests a spline.
DENSE_CLIPPED = 20


def _summary(p, t0, t_planned):
    """The one-line summary of a plan on stdout (``t0``: the command's start, ``t_planned``:
    when the plan was ready, before its outputs were written; perf_counter seconds)."""
    tr, jp = p.trajectory, p.path
    zones = ""
    if p.keep_out:
        least = p.clearance
        k = int(np.argmin(least))
        zones = (f"clear of {len(p.keep_out)} keep-out zone(s) at every sample (least clearance "
                 f"{least[k] * 1e3:.1f} mm, from '{p.keep_out[k].name}'); ")
    cart = p.cartesian
    passed = len(cart.waypoints) - 1 - cart.n_stretches
    stops = f"passes {passed} waypoint(s) without stopping ({cart.n_stretches - 1} stop(s) inside); " if passed else ""
    clipped = cart.blend_clipped
    if len(clipped):
        stops += (f"blend radius clipped to half the neighbouring segments at {len(clipped)} waypoint(s) "
                  f"(first: waypoint {int(clipped[0])}, {cart.blend_radius[clipped[0]] * 1e3:.1f} mm); ")
        if len(clipped) >= DENSE_CLIPPED and len(clipped) >= 0.8 * (len(cart.waypoints) - 2):
            stops += "a dense polygon: spline = true in [options] follows it at a steadier speed; "
    found = f" ({jp.found_by})" if jp.found_by not in ("", "as sampled") else ""  # (JointPath.found_by: the stage)
    if not jp.arm_angle_optimised:
        found += " (its arm angle as the seed had it, not smoothed by the QP)"
    print(
        f"planned {jp.n_samples} samples on branch {branch_name(jp.branch)}{found}; "
        f"{int((jp.reference == 'x').sum())} samples on the x reference; {zones}{stops}"
        f"trajectory {tr.duration:.3f} s long at {1 / tr.dt:.0f} Hz ({len(tr.t)} samples); "
        f"planned in {t_planned - t0:.2f} s, outputs written in {time.perf_counter() - t_planned:.2f} s"
    )
    if p.report is not None:
        print(p.report.summary(p.arm))
    if jp.start_motion is not None:
        print(start_motion_note(p.arm, jp.start_motion, tr.dt * (int(np.sum(tr.s == tr.s[0])) - 1)))


def _plan(arm, waypoints, kw):
    """plan() with a progress line."""
    _progress(f"planning {len(waypoints)} waypoints on {arm.name}")
    return plan(arm, waypoints, **kw)


def _cmd_demo(args) -> int:
    """``armangle demo``: the built-in demo path on the iiwa14."""
    t0 = time.perf_counter()
    out = Path(args.out)
    _check_dir_target("--out", out)
    out.mkdir(exist_ok=True)
    p = _plan(kinematics.iiwa14(), demo_waypoints(), {})
    t_planned = time.perf_counter()
    _write_outputs(p, "demo path", out / "trajectory.csv", out / "preview.html", out / "plots")
    _summary(p, t0, t_planned)
    print(f"wrote {out / 'trajectory.csv'}, {out / 'preview.html'} (open it in a browser) and {out / 'plots'}/*.png")
    return 0


def _cmd_plan(args) -> int:
    """``armangle plan``: plan a path file (outputs checked first)."""
    t0 = time.perf_counter()
    _check_file_target("-o", args.output, EXTENSIONS)
    if Path(args.output).suffix.lower() == ".mcap" and importlib.util.find_spec("mcap_ros2") is None:
        raise InvalidArgumentError('-o: writing .mcap needs the mcap packages: pip install "armangle[mcap]"', argument="-o")
    if args.html:
        _check_file_target("--html", args.html, (".html",))
    if args.plots:
        _check_dir_target("--plots", args.plots)
    arm, W, kw = load_path_file(args.path_file, urdf=args.urdf)
    RateLimits.of(arm, kw.get("speed_scale", 1.0))  # (a speed_scale too small for this arm: refused before planning)
    visuals = urdf_visuals_of(args.path_file, args.urdf, args.package_root or ()) if args.html else None
    _visuals_note(visuals)
    p = _plan(arm, W, kw)
    t_planned = time.perf_counter()
    _write_outputs(p, Path(args.path_file).name, args.output, args.html, args.plots, visuals)
    _summary(p, t0, t_planned)
    return 0


def _preview_arm(tr, robot, file):
    """The arm to draw a trajectory with: the file's own, or ``--robot`` where the file has
    none (the iiwa14 if neither); a ``--robot`` that differs from the file's is refused."""
    if tr.arm is None:
        return preset(robot or "iiwa14")
    if robot is not None:
        diff = arm_differences(preset(robot), tr.arm)
        if diff:
            raise InvalidArgumentError(
                f"--robot {robot} is not the arm {file} was planned for ({tr.arm.name}): "
                f"{'; '.join(diff[:3])}; leave --robot out to draw the file's own arm", argument="--robot")
    return tr.arm


def _cmd_preview(args) -> int:
    """``armangle preview``: preview a trajectory file."""
    from .viz import preview, save_preview, stop_preview  # meshcat loads on first use

    html = args.html or str(Path(args.trajectory).with_suffix(".html"))
    if not args.live:
        _check_file_target("--html", html, (".html",))
    tr = read_trajectory(args.trajectory)
    arm = _preview_arm(tr, args.robot, args.trajectory)
    visuals = None
    if args.urdf:
        from kinematics.urdf_visuals import urdf_visuals

        diff = arm_differences(from_urdf(args.urdf), arm)
        if diff:
            raise InvalidArgumentError(f"--urdf {args.urdf} is not the arm {args.trajectory} was planned for ({arm.name}): "
                                       f"{'; '.join(diff[:3])}", argument="--urdf")
        visuals = urdf_visuals(args.urdf, package_roots=args.package_root or ())
        _visuals_note(visuals)
    if args.live:
        url = preview(tr, arm=arm, visuals=visuals)
        print(f"live preview at {url} (Ctrl-C to stop)", flush=True)

        def _stop(signum, frame):  # SIGTERM stops it as cleanly as Ctrl-C (else the server outlives us)
            raise KeyboardInterrupt

        previous = signal.signal(signal.SIGTERM, _stop)
        try:
            while True:
                time.sleep(1)
        except KeyboardInterrupt:
            pass
        finally:
            stop_preview(url)
            signal.signal(signal.SIGTERM, previous)
        return 0
    save_preview(tr, html, arm=arm, visuals=visuals)
    print(f"wrote {html}")
    return 0


def _version() -> str:
    """The installed package's version."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("armangle")
    except PackageNotFoundError:
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``armangle``."""
    p = argparse.ArgumentParser(prog="armangle", description="Dual-arm-angle IK and joint-limit-aware planning for S-R-S arms")
    p.add_argument("--version", action="version", version=f"armangle {_version()}")
    sub = p.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="plan the built-in demo path on the iiwa14; write CSV, HTML preview and plots")
    demo.add_argument("--out", default="armangle-demo", help="output directory (default: armangle-demo)")
    demo.set_defaults(func=_cmd_demo)
    pl = sub.add_parser("plan", help="plan a path file (TOML or JSON)")
    pl.add_argument("path_file")
    pl.add_argument("-o", "--output", required=True, help="trajectory file: .csv, .npz, .json, .yaml (JSON and YAML hold a ROS JointTrajectory) "
                    "or .mcap (ROS 2 messages)")
    pl.add_argument("--html", help="also write a self-contained HTML preview")
    pl.add_argument("--plots", help="also write PNG plots into this directory")
    pl.add_argument("--urdf", help="plan for the robot of this URDF (replaces the path file's [robot] table)")
    pl.add_argument("--package-root", action="append", metavar="DIR",
                    help="a folder holding ROS packages, for a URDF's package:// meshes in the preview (repeatable)")
    pl.set_defaults(func=_cmd_plan)
    ik = sub.add_parser("ik", help="print the 8 IK solutions of a pose at an arm angle")
    ik.add_argument("--robot", default="paper", choices=sorted(PRESETS), help="built-in arm (default: paper)")
    ik.add_argument("--urdf", help="the arm of this URDF instead of a built-in one (example pose: q = "
                    f"{list(URDF_EXAMPLE_DEG)} deg, within its limits)")
    ik.add_argument("--pose", nargs=16, type=float, metavar="T",
                    help="world <- TCP pose, 16 numbers row-major, metres (default: the robot's example pose)")
    ik.add_argument("--project", action="store_true", help="project a rounded --pose onto SE(3) first")
    ik.add_argument("--psi", type=float, default=None,
                    help="arm angle in degrees (default: 0, or the example configuration's own for an iiwa)")
    ik.add_argument("--reference", default="auto", choices=["z", "x", "auto"], help="reference of psi (default auto)")
    ik.set_defaults(func=_cmd_ik)
    pv = sub.add_parser("preview", help="preview a trajectory file")
    pv.add_argument("trajectory")
    pv.add_argument("--robot", default=None, choices=sorted(PRESETS),
                    help="built-in arm, only for a file that records none (default: the file's own arm)")
    pv.add_argument("--html", help="output HTML (default: the trajectory's name with .html)")
    pv.add_argument("--live", action="store_true", help="serve a live viewer instead of writing HTML")
    pv.add_argument("--urdf", help="draw the arm with this URDF's meshes (it must be the arm the file records)")
    pv.add_argument("--package-root", action="append", metavar="DIR", help="a folder holding ROS packages (repeatable)")
    pv.set_defaults(func=_cmd_preview)
    return p


def main(argv=None) -> int:
    """Run ``armangle`` with ``argv`` (default: the command line); returns the exit code.

    Errors become one line on stderr: 2 for bad input or output, 3 for an infeasible path,
    130 for Ctrl-C, 1 for an internal error (a bug: please report it)."""
    args = build_parser().parse_args(argv)
    where = f"armangle {args.command}"
    try:
        return args.func(args)
    except InfeasiblePathError as exc:  # the summary line (the per-branch detail is on the error)
        print(f"{where}: infeasible path: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 3
    except ArmangleError as exc:
        prefix = f"{args.path_file}: " if isinstance(exc, PathFileError) else ""
        print(f"{where}: {prefix}{exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"{where}: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{where}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: still one line, never a traceback
        print(f"{where}: internal error ({type(exc).__name__}: {exc}); please report it", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
