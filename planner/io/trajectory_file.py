"""Trajectory files: CSV, NPZ and JSON, written and read as plain arrays plus the arm.

Every format (``armangle-trajectory-2``) stores, per sample: the time, the joints' positions,
velocities, accelerations and jerks (robot joint values), the path parameter ``s``, the arm
angle ``psi`` with its reference (``z`` or ``x``) and the branch (signs of shoulder, elbow,
wrist, e.g. ``+-+``); for a KUKA LBR iiwa also E1, status and turn
(:func:`kinematics.kuka_redundancy`: derived from q for other tools, not read back); and
once: the arm (:func:`kinematics.arm_description`: preset, geometry, joint names and map,
limits, base and tool) and, for a plan with keep-out zones, the zones
and the capsules (:func:`kinematics.obstacles.keep_out_description`; CSV: a line
``# keep_out: {...}`` after the robot's; JSON, YAML, MCAP metadata and NPZ: ``keep_out``,
null without zones). Units: s, rad, rad/s, rad/s^2, rad/s^3; metres.

* CSV: line 1 ``# armangle-trajectory-2 rows=N``, line 2 ``# robot: {...}`` (the description
  as JSON), line 3 a comment naming the units, then the header
  ``t_s, q1_rad..q7_rad, qd1_rad_s.., qdd1_rad_s2.., jerk1_rad_s3.., s, psi_rad,
  psi_reference, branch`` (an iiwa's: then ``e1_rad, kuka_status, kuka_turn``); numbers with
  17 significant digits.
* JSON: ``format``, ``rows``, ``dt``, ``robot``, ``units``, and ``joint_trajectory`` in the
  form of a ROS ``trajectory_msgs/JointTrajectory`` (``joint_names``, ``points`` with
  ``positions``, ``velocities``, ``accelerations`` and ``time_from_start`` {sec, nanosec}),
  beside ``jerk``, ``s``, ``psi``, ``reference`` and ``branch`` per point, and ``kuka``
  (``{e1, status, turn}`` lists for an iiwa, else null).
* YAML: the JSON document in YAML (libyaml's dumper where PyYAML has it); its
  ``joint_trajectory`` is the message a ROS 2 tool takes.
* NPZ: arrays t, q, qd, qdd, jerk, s, psi, reference, branch, rows, format and robot (the
  description as a JSON string), an iiwa's kuka_e1, kuka_status, kuka_turn; no pickles.
* MCAP (written, not read here): ROS 2 messages, see :mod:`planner.io.ros`.

Each reads back what it stores without loss (JSON's time to the nanosecond). Files of the
first format (``armangle-trajectory-1``: no arm, ψ or branch) are still read. Files are
written atomically (:func:`planner.io.atomic.atomic_path`), and a reader refuses a file that
holds fewer rows than it says (a copy cut short). This module knows nothing of
:class:`planner.Trajectory`: :meth:`~planner.Trajectory.save` passes a dict of arrays in,
:func:`planner.read_trajectory` builds the object from what :func:`read_arrays` returns.
"""

from __future__ import annotations

import json
import os
import zipfile
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import yaml

from kinematics import BRANCHES, arm_description, arm_from_description, kuka_redundancy, short_branch_names
from kinematics.arm import DEFAULT_JOINT_NAMES
from kinematics.errors import ArmangleError, InvalidArgumentError
from kinematics.kuka import is_lbr_iiwa
from kinematics.obstacles import keep_out_description, keep_out_from_description
from kinematics.validation import as_float_array, is_integer, is_real_number

from ..errors import TrajectoryFileError
from .atomic import as_file_path, atomic_path
from .ros import joint_trajectory, write_mcap
from .trajectory_csv import read_csv, write_csv
from .trajectory_yaml import yaml_document, yaml_text

__all__ = ["FORMAT", "EXTENSIONS", "READABLE", "UNITS", "write_arrays", "read_arrays"]

#: The ``format`` tag of the files written.
FORMAT = "armangle-trajectory-2"
#: The file types by extension (.mcap is written, not read: see :mod:`planner.io.ros`).
EXTENSIONS = (".csv", ".npz", ".json", ".yaml", ".mcap")
#: The file types :func:`read_arrays` reads.
READABLE = (".csv", ".npz", ".json", ".yaml")
#: The units of the stored quantities.
UNITS = {"t": "s", "q": "rad", "qd": "rad/s", "qdd": "rad/s^2", "jerk": "rad/s^3", "s": "stretch index + fraction",
         "psi": "rad"}
_FORMATS = ("armangle-trajectory-1", FORMAT)
_BRANCH_NAMES = short_branch_names(BRANCHES).tolist()


def _extension(path) -> str:
    ext = Path(path).suffix.lower()
    if ext not in EXTENSIONS:
        raise TrajectoryFileError(f"unknown trajectory file type {Path(path).suffix!r} (use {', '.join(EXTENSIONS)})", path=str(path))
    return ext


def _filled(arrays: dict) -> dict:
    """``arrays`` with psi (NaN), reference and branch ("") filled in where unknown, the
    arm's description (None if unknown) under ``robot`` and an iiwa's E1, status and turn
    (:func:`kinematics.kuka_redundancy`, else None) under ``kuka``."""
    n = len(arrays["t"])
    out = dict(arrays)
    out["psi"] = np.full(n, np.nan) if arrays.get("psi") is None else np.asarray(arrays["psi"], float)
    for key in ("reference", "branch"):
        out[key] = np.full(n, "") if arrays.get(key) is None else np.asarray(arrays[key]).astype(str)
    arm = arrays.get("arm")
    out["robot"] = None if arm is None else arm_description(arm)
    out["kuka"] = kuka_redundancy(arm, arrays["q"]) if arm is not None and is_lbr_iiwa(arm) else None
    zones = arrays.get("keep_out") or ()
    out["keep_out"] = keep_out_description(zones, arrays["body"]) if zones else None
    return out


def _checked_arrays(arrays) -> Mapping:
    """``arrays`` if it holds t (T,), q, qd, qdd, jerk (T, 7) and s (T,) as real numbers, else
    :class:`InvalidArgumentError` naming the array."""
    if not isinstance(arrays, Mapping):
        raise InvalidArgumentError(f"arrays must be a dict of a trajectory's arrays, got {type(arrays).__name__}", argument="arrays")
    shapes = {"t": (), "q": (7,), "qd": (7,), "qdd": (7,), "jerk": (7,), "s": ()}
    n = None
    for key, tail in shapes.items():
        if key not in arrays:
            raise InvalidArgumentError(f"arrays must hold {', '.join(shapes)}; {key} is missing", argument="arrays")
        try:
            a = as_float_array(arrays[key], f"arrays[{key!r}]")
        except ArmangleError as exc:
            raise InvalidArgumentError(str(exc), argument="arrays") from exc
        n = len(a) if n is None and a.ndim else n
        if a.shape != (n,) + tail:
            raise InvalidArgumentError(f"arrays[{key!r}] must have shape {(n if n is not None else 'T',) + tail}, got {a.shape}",
                                       argument="arrays")
    return arrays


def write_arrays(path: str | os.PathLike, arrays: dict, fmt: str | None = None) -> None:
    """Write a trajectory's ``arrays`` as ``fmt`` (one of :data:`EXTENSIONS`; by default the
    extension of ``path``): t (T,), q, qd, qdd, jerk (T, 7), s (T,), and optionally psi,
    reference, branch (T,) and arm (an :class:`~kinematics.SRSArm`)."""
    path = as_file_path(path)
    if fmt is not None and not isinstance(fmt, str):
        raise InvalidArgumentError(f"fmt must be None or one of {', '.join(EXTENSIONS)}, got {fmt!r:.60}", argument="fmt")
    ext = _extension(path) if fmt is None else _extension("x" + fmt)
    a = _filled(_checked_arrays(arrays))
    with atomic_path(path) as tmp:
        if ext == ".csv":
            write_csv(tmp, a, FORMAT)
        elif ext == ".npz":
            with open(tmp, "wb") as fh:
                kuka = {} if a["kuka"] is None else {f"kuka_{k}": v for k, v in a["kuka"]._asdict().items()}
                np.savez(fh, **{k: a[k] for k in ("t", "q", "qd", "qdd", "jerk", "s", "psi", "reference", "branch")},
                         rows=np.array(len(a["t"])), format=np.array(FORMAT), robot=np.array(json.dumps(a["robot"])),
                         keep_out=np.array(json.dumps(a["keep_out"])), **kuka)
        elif ext == ".json":
            tmp.write_text(json.dumps(_json_doc(a)))
        elif ext == ".yaml":
            tmp.write_text(yaml_text(_json_doc(a)), encoding="utf-8")
        else:
            doc = _json_doc(a)
            write_mcap(tmp, doc.pop("joint_trajectory"), {k: doc[k] for k in ("format", "rows", "dt", "robot", "units", "keep_out")})


def _json_doc(a: dict) -> dict:
    """The JSON (and YAML) document of filled arrays ``a``: a ROS joint trajectory plus the rest."""
    t = a["t"]
    names = a["robot"]["joint_names"] if a["robot"] else list(DEFAULT_JOINT_NAMES)
    return {
        "format": FORMAT, "rows": len(t), "dt": float(t[1] - t[0]) if len(t) > 1 else 0.0, "robot": a["robot"],
        "units": UNITS, "joint_trajectory": joint_trajectory(t, a["q"], a["qd"], a["qdd"], names),
        "jerk": a["jerk"].tolist(), "s": _nullable(a["s"]), "psi": _nullable(a["psi"]),
        "reference": a["reference"].tolist(), "branch": a["branch"].tolist(), "keep_out": a["keep_out"],
        "kuka": None if a["kuka"] is None else {k: v.tolist() for k, v in a["kuka"]._asdict().items()},
    }


def _nullable(x) -> list:
    """A float array as a list with None for NaN (JSON has no NaN)."""
    return [None if np.isnan(v) else v for v in np.asarray(x, float).tolist()]


def _from_nullable(x) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in x], float)


def _json(path: Path) -> dict:
    """The arrays of a JSON or YAML trajectory (JSON: either format)."""
    if path.suffix.lower() == ".yaml":
        d = yaml_document(path.read_text(encoding="utf-8"))
    else:
        d = json.loads(path.read_text(encoding="utf-8"))
    if not isinstance(d, dict) or d.get("format") not in _FORMATS:
        raise TrajectoryFileError(f"{path}: not an armangle trajectory (format {d.get('format') if isinstance(d, dict) else None!r})",
                                  path=str(path))
    if d["format"] != FORMAT:  # the first format: columns of t, q, qd, qdd, jerk, s
        out = {k: d[k] for k in ("t", "q", "qd", "qdd", "jerk")}
        out["s"] = _from_nullable(d["s"])
        return {**out, "rows": d.get("rows")}
    points = d["joint_trajectory"]["points"]
    out = {
        "t": np.array([p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] * 1e-9 for p in points], float),
        "q": [p["positions"] for p in points], "qd": [p["velocities"] for p in points],
        "qdd": [p["accelerations"] for p in points], "jerk": d["jerk"], "s": _from_nullable(d["s"]),
        "psi": _from_nullable(d["psi"]), "reference": d["reference"], "branch": d["branch"], "robot": d["robot"],
        "rows": d.get("rows"), "keep_out": d.get("keep_out"),
    }
    if not (d["robot"] is None or isinstance(d["robot"], dict)):
        raise TrajectoryFileError(f"{path}: robot must be a table of the arm's fields, got {type(d['robot']).__name__}",
                                  path=str(path), field="robot")
    names = d["joint_trajectory"]["joint_names"]
    if d["robot"] is not None and names != d["robot"].get("joint_names"):
        raise TrajectoryFileError(f"{path}: joint_trajectory.joint_names {names} differ from robot.joint_names", path=str(path))
    return out


def _npz(path: Path) -> dict:
    """The arrays of an NPZ trajectory (either format). (The file is opened here, so that a
    damaged one is closed too: ``np.load(path)`` leaves it open when the zip cannot be read.)"""
    with open(path, "rb") as fh, np.load(fh, allow_pickle=False) as d:
        out = {k: d[k] for k in ("t", "q", "qd", "qdd", "jerk", "s")}
        if "format" in d and str(d["format"]) == FORMAT:
            out.update({k: d[k] for k in ("psi", "reference", "branch")})
            out["robot"] = json.loads(str(d["robot"]))
            out["keep_out"] = json.loads(str(d["keep_out"])) if "keep_out" in d else None
        out["rows"] = d["rows"] if "rows" in d else None
    return out


def _said_rows(path: Path, rows) -> int | None:
    """The number of rows a file says it holds (None if it does not say), checked: a whole
    number >= 0 (a row count of infinity, as YAML's .inf, raised a raw OverflowError)."""
    if rows is None:
        return None
    value = rows.item() if isinstance(rows, np.ndarray) and rows.shape == () else rows
    if not (is_integer(value) or (is_real_number(value) and float(value).is_integer())) or value < 0:
        raise TrajectoryFileError(f"{path}: rows must be a whole number >= 0, got {value!r:.40}", path=str(path), field="rows")
    return int(value)


def _checked(path: Path, d: dict) -> dict:
    """``d`` with its row count checked, the arm built from its description and the
    per-sample psi, reference and branch checked (None where the file has none)."""
    rows = _said_rows(path, d.pop("rows", None))
    n = {len(d[k]) for k in ("t", "q", "qd", "qdd")}
    if rows is not None and n != {rows}:
        raise TrajectoryFileError(f"{path}: holds {sorted(n)} rows but says {rows} (cut short?)", path=str(path))
    robot = d.pop("robot", None)
    try:
        d["arm"] = None if robot is None else arm_from_description(robot)
    except ArmangleError as exc:
        raise TrajectoryFileError(f"{path}: {exc}", path=str(path), field="robot") from exc
    zones = d.pop("keep_out", None)
    try:
        d["keep_out"], d["body"] = ((), None) if zones is None else keep_out_from_description(zones)
    except ArmangleError as exc:
        raise TrajectoryFileError(f"{path}: {exc}", path=str(path), field="keep_out") from exc
    if "reference" not in d:
        return d
    ref, branch = np.asarray(d["reference"]).astype(str), np.asarray(d["branch"]).astype(str)
    psi = np.asarray(d["psi"], float)
    if np.all(ref == "") and np.all(branch == "") and np.all(np.isnan(psi)):
        d["psi"] = d["reference"] = d["branch"] = None
        return d
    for name, bad in (("psi", ~np.isfinite(psi)), ("reference", ~np.isin(ref, ["z", "x"])),
                      ("branch", ~np.isin(branch, _BRANCH_NAMES))):
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            value = psi[k] if name == "psi" else (ref if name == "reference" else branch)[k]
            raise TrajectoryFileError(f"{path}: row {k + 1}: {name} {value!r} is not valid "
                                      f"(psi: a finite angle; reference: z or x; branch: three signs such as +-+)",
                                      path=str(path), field=name)
    d["psi"], d["reference"], d["branch"] = psi, ref, branch
    return d


def read_arrays(path: str | os.PathLike) -> dict:
    """The arrays of a trajectory file: a dict with t, q, qd, qdd, s, jerk (None if a CSV of the
    first format), psi, reference and branch (None if not stored) and arm (None if not stored)."""
    path = as_file_path(path, TrajectoryFileError)
    ext = _extension(path)
    if ext not in READABLE:
        raise TrajectoryFileError(f"{path}: armangle writes {ext} files for other tools and reads {', '.join(READABLE)}; "
                                  "read an MCAP file with mcap_ros2.reader", path=str(path))
    try:
        d = read_csv(path, FORMAT) if ext == ".csv" else _npz(path) if ext == ".npz" else _json(path)
        return _checked(path, d)
    except TrajectoryFileError:
        raise
    except OSError as exc:
        raise TrajectoryFileError(f"cannot read {path}: {exc.strerror or exc}", path=str(path)) from exc
    except (KeyError, ValueError, IndexError, TypeError, AttributeError, EOFError, UnicodeDecodeError, RecursionError,
            OverflowError, zipfile.BadZipFile, yaml.YAMLError) as exc:  # the shapes of parsed data; AttributeError: a list where a table is
        raise TrajectoryFileError(f"{path}: malformed trajectory file: {type(exc).__name__}: {exc}"[:300], path=str(path)) from exc
