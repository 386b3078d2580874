"""The path-file format of ``armangle plan``: TOML (read with tomllib) or JSON, same fields.

.. code-block:: toml

    [robot]
    preset = "iiwa14"            # "iiwa14", "iiwa7" or "paper"; or a custom geometry:
    # d1 = 0.36                  # metres (d1, d3, d4, d5, d7); with a custom geometry also
    # d3 = 0.42                  # lower_deg, upper_deg (7 each), max_velocity_deg (7),
    # d4 = 0.0                   # optional max_acceleration_deg, max_jerk_deg (7 each),
    # d5 = 0.40                  # joint_sign (7), joint_offset_deg (7)
    # d7 = 0.126
    # a preset may override: lower_deg, upper_deg, max_velocity_deg, max_acceleration_deg, max_jerk_deg
    # tool_xyz = [0, 0, 0.1]     # flange <- TCP translation, metres (optional)
    # tool_rpy_deg = [0, 0, 45]  # flange <- TCP rotation (optional; or tool_quaternion = [w, x, y, z])
    # or your own robot from a URDF (path relative to this file), instead of preset/geometry:
    # urdf = "my_arm.urdf"       # with optional base_link, tip_link (default: root, single end
    #                            # link) and tolerance (m / rad, default 1e-6); tool_* then
    #                            # place the TCP relative to the tip link; package_roots =
    #                            # ["ros_ws/src"] (relative to this file) resolve package://
    #                            # meshes for previews

    [[waypoints]]                # two or more, world = robot base frame
    position = [0.55, -0.30, 0.35]   # metres
    quaternion = [0, 1, 0, 0]        # (w, x, y, z), norm within 1e-3 of 1 (normalised); or
                                     # rpy_deg = [180, 0, 0]: R = Rz(yaw) Ry(pitch) Rx(roll), fixed axes X, Y, Z
    # blend_radius = 0.01            # metres: round this corner (overrides options.blend_radius)
    # stop = true                    # rest here even inside a blended path
    # dwell = 0.5                    # seconds at rest here (a stop)
    # via = [0.6, -0.2, 0.35]        # the segment into this waypoint is an arc through this point,
    # center = [0.6, -0.1, 0.35]     # or the shorter arc about this centre

    [options]                    # all optional
    translation_step = 0.005     # metres between samples
    rotation_step_deg = 0.5
    speed_scale = 1.0            # fraction of the velocity/acceleration/jerk limits
    cartesian_speed = 0.3        # m/s (no cap if left out): the process speed, held where the limits allow
    blend_radius = 0.0           # metres: pass the inner waypoints on G2 blends (0: stop at each)
    spline = false               # true: C2 splines through every waypoint (dense paths), rests only at stops
    preferred_psi_deg = 0.0      # elbow preference (psi_z), scalar or one per waypoint; or
    # elbow = "up"               # "up", "down", "left", "right" (base axes), [x, y, z] (m), or one per waypoint
    joint_margin_deg = 0.57
    max_psi_step_deg = 2.86
    max_joint_step_deg = 11.46   # a joint step between samples beyond this is a jump (refined, else refused)
    # min_sine = 0.25            # keep |sin q2|, |sin q6| >= this where the path allows (0: off)
    dt = 0.001                   # seconds
    q0_deg = [0, 30, 0, -60, 0, 60, 0]   # the robot's joints at the start (optional; the path's
                                         # first pose must be theirs)
    link_radius = 0.07           # metres: the arm's capsules (or [upper arm, forearm]) for keep_out
    clearance_margin = 0.01      # metres kept beyond the capsules between samples

    [[keep_out]]                 # zones the arm's links stay out of (see planner.io.keep_out_file)
    type = "plane"               # "plane" (point, normal), "sphere" (center, radius),
    point = [0, 0, 0.02]         # "box" (center, size, rpy_deg) or "cylinder" (center, radius, height)
    normal = [0, 0, 1]

Every unknown or ill-typed field is reported by name (:class:`PathFileError`). The value
checkers live in :mod:`planner.io.fields`, the fields that shape the path (blends, stops,
arcs, splines) in :mod:`planner.io.path_shape`, the zones in :mod:`planner.io.keep_out_file`.
"""

from __future__ import annotations

import json
import os
import tomllib
from pathlib import Path

import numpy as np

from kinematics import SRSArm
from kinematics.errors import ArmangleError
from kinematics.presets import ACCELERATION_PER_VELOCITY, JERK_PER_ACCELERATION, PRESETS

from ..argument_ranges import DT_RANGE, MAX_CARTESIAN_SPEED
from ..errors import PathFileError
from ..follow.elbow import ELBOW_DIRECTIONS
from .atomic import as_file_path
from .fields import number, quaternion_rotation, rpy_to_matrix, show, unknown, vector
from .keep_out_file import keep_out_zones
from .path_shape import check_arcs, shape_options

__all__ = ["PathFileError", "load_path_file", "rpy_to_matrix", "urdf_visuals_of"]

_ROBOT_KEYS = {"preset", "d1", "d3", "d4", "d5", "d7", "lower_deg", "upper_deg", "max_velocity_deg",
               "max_acceleration_deg", "max_jerk_deg", "joint_sign", "joint_offset_deg", "tool_xyz", "tool_rpy_deg",
               "tool_quaternion", "name", "urdf", "base_link", "tip_link", "tolerance", "package_roots"}
_URDF_KEYS = {"urdf", "base_link", "tip_link", "tolerance", "name", "tool_xyz", "tool_rpy_deg", "tool_quaternion",
              "package_roots"}
_WAYPOINT_KEYS = {"position", "quaternion", "rpy_deg", "blend_radius", "stop", "via", "center", "dwell"}
#: The numbers of ``[options]``: field -> (keyword of :func:`planner.plan`, factor to its unit,
#: the accepted range and whether each end is open or closed), checked before planning.
_NUMBERS = {
    "translation_step": ("translation_step", 1.0, 0.0, np.inf, "()"),
    "rotation_step_deg": ("rotation_step", np.pi / 180, 0.0, 180.0, "(]"),
    "speed_scale": ("speed_scale", 1.0, 0.0, 1.0, "(]"),
    "cartesian_speed": ("cartesian_speed", 1.0, 0.0, MAX_CARTESIAN_SPEED, "(]"),
    "joint_margin_deg": ("joint_margin", np.pi / 180, 0.0, 180.0, "[]"),
    "max_psi_step_deg": ("max_psi_step", np.pi / 180, 0.0, 180.0, "(]"),
    "max_joint_step_deg": ("max_joint_step", np.pi / 180, 0.0, 180.0, "(]"),
    "dt": ("dt", 1.0, DT_RANGE[0], DT_RANGE[1], "[]"),
    "clearance_margin": ("clearance_margin", 1.0, 0.0, np.inf, "[)"),
    "min_sine": ("min_sine", 1.0, 0.0, 1.0, "[)"),
}
_OPTION_KEYS = set(_NUMBERS) | {"preferred_psi_deg", "q0_deg", "link_radius", "elbow", "blend_radius", "spline"}


def _urdf_robot(d, folder: Path):
    """The arm of a ``[robot]`` table with ``urdf`` (a path relative to the path file's folder)."""
    from kinematics import from_urdf

    unknown(d, _URDF_KEYS, "[robot] with urdf")
    if "package_roots" in d and (not isinstance(d["package_roots"], list) or not all(isinstance(r, str) for r in d["package_roots"])):
        raise PathFileError(f"robot.package_roots must be a list of folders, got {show(d['package_roots'])}",
                            field="robot.package_roots")
    for key in ("urdf", "base_link", "tip_link"):
        if key in d and not isinstance(d[key], str):
            raise PathFileError(f"robot.{key} must be a string, got {show(d[key])}", field=f"robot.{key}")
    kw = {k: d[k] for k in ("base_link", "tip_link") if k in d}
    if "tolerance" in d:
        kw["tolerance"] = number(d["tolerance"], "robot.tolerance")
    if "name" in d:
        kw["name"] = d["name"]
    try:
        arm = from_urdf(folder / d["urdf"], **kw)
    except ArmangleError as exc:
        raise PathFileError(f"robot.urdf: {exc}", field="robot.urdf") from exc
    tool = _tool(d)
    return arm if tool is None else arm.with_(tool=arm.tool @ tool)


def _tool(d):
    """The ``tool_*`` fields of ``[robot]`` as one 4x4 transform, or None."""
    if "tool_rpy_deg" in d and "tool_quaternion" in d:
        raise PathFileError("robot: give at most one of tool_rpy_deg or tool_quaternion", field="robot.tool_quaternion")
    if not any(k in d for k in ("tool_xyz", "tool_rpy_deg", "tool_quaternion")):
        return None
    T = np.eye(4)
    if "tool_xyz" in d:
        T[:3, 3] = vector(d["tool_xyz"], 3, "robot.tool_xyz")
    if "tool_rpy_deg" in d:
        T[:3, :3] = rpy_to_matrix(np.deg2rad(vector(d["tool_rpy_deg"], 3, "robot.tool_rpy_deg")))
    if "tool_quaternion" in d:
        T[:3, :3] = quaternion_rotation(d["tool_quaternion"], "robot.tool_quaternion")
    return T


#: The per-joint fields of ``[robot]``: the arm's argument, the file's field, and whether the
#: file gives it in degrees.
_JOINT_FIELDS = (("lower", "lower_deg", True), ("upper", "upper_deg", True), ("max_velocity", "max_velocity_deg", True),
                 ("max_acceleration", "max_acceleration_deg", True), ("max_jerk", "max_jerk_deg", True),
                 ("joint_sign", "joint_sign", False), ("joint_offset", "joint_offset_deg", True))


def _robot(d, folder: Path = Path(".")):
    """The arm of the ``[robot]`` table (a URDF's path is relative to ``folder``)."""
    if not isinstance(d, dict):
        raise PathFileError("[robot] must be a table")
    unknown(d, _ROBOT_KEYS, "[robot]")
    if "urdf" in d:
        return _urdf_robot(d, folder)
    kw = {}
    for key, field, scale in _JOINT_FIELDS:
        if field in d:
            v = vector(d[field], 7, f"robot.{field}")
            kw[key] = np.deg2rad(v) if scale else v
    tool = _tool(d)
    if tool is not None:
        kw["tool"] = tool
    if "name" in d:
        if not isinstance(d["name"], str):
            raise PathFileError(f"robot.name must be a string, got {show(d['name'])}", field="robot.name")
        kw["name"] = d["name"]
    try:
        if "preset" in d:
            if not isinstance(d["preset"], str) or d["preset"] not in PRESETS:
                raise PathFileError(f"robot.preset must be one of {', '.join(PRESETS)}, got {show(d['preset'])}",
                                    field="robot.preset")
            geometry = [k for k in ("d1", "d3", "d4", "d5", "d7") if k in d]
            if geometry:
                raise PathFileError(f"robot: give either preset or a geometry, not both (found {', '.join(geometry)})")
            return PRESETS[d["preset"]](**kw)
        for k in ("d1", "d3", "d4", "d5", "d7"):
            if k not in d:
                raise PathFileError(f"robot.{k} is missing (or give robot.preset)")
            kw[k] = number(d[k], f"robot.{k}")
        for k in ("lower", "upper", "max_velocity"):
            if k not in kw:
                raise PathFileError(f"robot.{k}_deg is missing for a custom geometry")
        kw.setdefault("max_acceleration", ACCELERATION_PER_VELOCITY * kw["max_velocity"])
        kw.setdefault("max_jerk", JERK_PER_ACCELERATION * kw["max_acceleration"])
        return SRSArm(**kw)
    except PathFileError:
        raise
    except ArmangleError as exc:
        arm_field = getattr(exc, "field", None)  # (InvalidModelError's: the SRSArm field at fault)
        in_degrees = next((f for k, f, scale in _JOINT_FIELDS if scale and k == arm_field), None)
        if in_degrees is None:
            raise PathFileError(f"robot: {exc}", field=f"robot.{arm_field}" if arm_field in d else None) from exc
        raise PathFileError(f"robot.{in_degrees} (degrees, checked in radians): {exc}", field=f"robot.{in_degrees}") from exc


def _waypoints(items):
    """(M, 4, 4) poses of the ``[[waypoints]]`` list."""
    if not isinstance(items, list) or len(items) < 2:
        raise PathFileError("waypoints must be a list of at least two entries")
    out = []
    for i, w in enumerate(items):
        where = f"waypoints[{i}]"
        if not isinstance(w, dict):
            raise PathFileError(f"{where} must be a table")
        unknown(w, _WAYPOINT_KEYS, where)
        if "position" not in w:
            raise PathFileError(f"{where}.position is missing")
        T = np.eye(4)
        T[:3, 3] = vector(w["position"], 3, f"{where}.position")
        if ("quaternion" in w) == ("rpy_deg" in w):
            raise PathFileError(f"{where}: give exactly one of quaternion (w, x, y, z) or rpy_deg")
        if "quaternion" in w:
            T[:3, :3] = quaternion_rotation(w["quaternion"], f"{where}.quaternion")
        else:
            T[:3, :3] = rpy_to_matrix(np.deg2rad(vector(w["rpy_deg"], 3, f"{where}.rpy_deg")))
        out.append(T)
    return np.stack(out)


def _options(d, n_waypoints):
    """Keyword arguments of :func:`planner.plan` from the ``[options]`` table (radians, metres)."""
    if not isinstance(d, dict):
        raise PathFileError("[options] must be a table")
    unknown(d, _OPTION_KEYS, "[options]")
    plan_kw = {}
    for field, (key, conv, lo, hi, bounds) in _NUMBERS.items():
        if field in d:
            v = number(d[field], f"options.{field}")
            if not ((lo < v) if bounds[0] == "(" else (lo <= v)) or not ((v < hi) if bounds[1] == ")" else (v <= hi)):
                raise PathFileError(f"options.{field} must be in {bounds[0]}{lo:g}, {hi:g}{bounds[1]}, got {show(d[field])}",
                                    field=f"options.{field}")
            plan_kw[key] = v * conv
    if "link_radius" in d:  # metres: both capsules, or [upper arm, forearm]
        v = d["link_radius"]
        plan_kw["link_radius"] = tuple(vector(v, 2, "options.link_radius")) if isinstance(v, list) else number(v, "options.link_radius")
    if "elbow" in d:  # "up", "down", "left", "right", [x, y, z] (m), or one of those per waypoint
        plan_kw["elbow"] = _elbow(d["elbow"], n_waypoints)
    if "q0_deg" in d:  # the robot's joints at the start, its own joint values
        plan_kw["q0"] = np.deg2rad(vector(d["q0_deg"], 7, "options.q0_deg"))
    if "preferred_psi_deg" in d:
        v = d["preferred_psi_deg"]
        if isinstance(v, list):
            plan_kw["preferred_psi"] = np.deg2rad(vector(v, n_waypoints, "options.preferred_psi_deg"))
        else:
            plan_kw["preferred_psi"] = np.deg2rad(number(v, "options.preferred_psi_deg"))
    return plan_kw


def _elbow(value, n_waypoints):
    """The ``elbow`` option: a word, a point, or a list of them with one per waypoint."""
    def one(v, field):
        if isinstance(v, str):
            if v not in ELBOW_DIRECTIONS:
                raise PathFileError(f"{field} must be one of {', '.join(ELBOW_DIRECTIONS)} or a point [x, y, z], got {v!r}"[:160],
                                    field=field)
            return v
        return vector(v, 3, field)

    if isinstance(value, list) and value and all(isinstance(v, (str, list)) for v in value):
        if len(value) != n_waypoints:
            raise PathFileError(f"options.elbow must be one preference or one per waypoint ({n_waypoints}), "
                                f"got {len(value)}", field="options.elbow")
        return [one(v, f"options.elbow[{i}]") for i, v in enumerate(value)]
    return one(value, "options.elbow")


def urdf_visuals_of(path: str | os.PathLike, urdf: str | os.PathLike | None = None, package_roots=()):
    """The URDF visuals (:func:`kinematics.urdf_visuals.urdf_visuals`) of a path file's robot
    when it comes from a URDF (``[robot] urdf``, or ``urdf`` given as :func:`load_path_file`'s),
    with the file's ``package_roots`` (relative to it) and ``package_roots`` added; None for a
    robot given by a preset or a geometry. Call it after :func:`load_path_file` has checked the file."""
    from kinematics.urdf_visuals import urdf_visuals

    path = as_file_path(path, PathFileError)
    text = path.read_bytes().decode("utf-8-sig")
    doc = json.loads(text) if path.suffix.lower() == ".json" else tomllib.loads(text)
    robot = doc.get("robot", {}) if urdf is None else {"urdf": str(Path(urdf).resolve())}
    if not isinstance(robot, dict) or "urdf" not in robot:
        return None
    roots = robot.get("package_roots", [])
    if not isinstance(roots, list) or not all(isinstance(r, str) for r in roots):
        raise PathFileError(f"robot.package_roots must be a list of folders, got {show(roots)}", field="robot.package_roots")
    roots = [path.parent / r for r in roots] + [Path(r) for r in package_roots]
    try:
        return urdf_visuals(path.parent / robot["urdf"], robot.get("base_link"), robot.get("tip_link"), roots)
    except ArmangleError as exc:
        raise PathFileError(f"robot.urdf: {exc}", field="robot.urdf") from exc


def load_path_file(path: str | os.PathLike, urdf: str | os.PathLike | None = None) -> tuple:
    """Read a path file; returns (arm, waypoints (M, 4, 4), plan keyword arguments).

    ``urdf`` (a file) replaces the file's ``[robot]`` table by ``{urdf = ...}`` (the CLI's
    ``--urdf``)."""
    path = as_file_path(path, PathFileError)
    kind = "JSON" if path.suffix.lower() == ".json" else "TOML"
    try:
        text = path.read_bytes().decode("utf-8-sig")  # a UTF-8 byte-order mark is allowed
    except OSError as exc:
        raise PathFileError(f"cannot read {path}: {exc.strerror or exc}") from exc
    except UnicodeDecodeError as exc:
        raise PathFileError(f"not UTF-8 text (byte {exc.start}): a path file is {kind} text") from exc
    try:
        doc = json.loads(text) if kind == "JSON" else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise PathFileError(f"not valid {kind}: {exc}") from exc
    except RecursionError as exc:
        raise PathFileError(f"not valid {kind}: nested too deeply") from exc
    if not isinstance(doc, dict):
        raise PathFileError(f"the file must be a table (a JSON object) with robot, waypoints, options and keep_out; got {type(doc).__name__}")
    unknown(doc, {"robot", "waypoints", "options", "keep_out"}, "the file")
    if urdf is not None:
        doc["robot"] = {"urdf": str(Path(urdf).resolve())}
    if "robot" not in doc:
        raise PathFileError("the [robot] table is missing", field="robot")
    if "waypoints" not in doc:
        raise PathFileError("waypoints are missing", field="waypoints")
    arm = _robot(doc["robot"], path.parent)
    W = _waypoints(doc["waypoints"])
    kw = _options(doc.get("options", {}), len(W))
    kw.update(shape_options(doc["waypoints"], doc.get("options", {})))
    check_arcs(kw, W)
    if "keep_out" in doc:
        kw["keep_out"] = keep_out_zones(doc["keep_out"])
    return arm, W, kw
