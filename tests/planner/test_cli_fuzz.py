"""Malformed path files and trajectory files: a typed error naming the problem, and through
the CLI exit 2 with one line on stderr, never a traceback (hypothesis over documents)."""

import gc
import json
import re
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kinematics import iiwa14
from planner import PathFileError, TrajectoryFileError, plan, read_trajectory
from planner.cli import main
from planner.io import load_path_file
from planner.path import demo_waypoints

from ..helpers import examples

GOOD = {
    "robot": {"preset": "iiwa14"},
    "waypoints": [{"position": [0.55, -0.3, 0.35], "quaternion": [0, 1, 0, 0]},
                  {"position": [0.55, 0.25, 0.35], "rpy_deg": [180, 0, 30]}],
    "options": {"translation_step": 0.01},
}

json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-(10**30), 10**30) | st.floats(allow_nan=True) | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=12,
)


def _mutations():
    """GOOD with one field replaced by a random value, or a random document."""
    paths = [("robot",), ("robot", "preset"), ("robot", "d1"), ("waypoints",), ("waypoints", 0), ("waypoints", 0, "position"),
             ("waypoints", 1, "rpy_deg"), ("waypoints", 0, "quaternion"), ("options",), ("options", "speed_scale"),
             ("options", "max_psi_step_deg"), ("options", "preferred_psi_deg"), ("options", "dt"), ("options", "min_sine"), ("options", "max_joint_step_deg"),
             ("extra",)]
    return st.one_of(json_values, st.tuples(st.sampled_from(paths), json_values))


def _apply(m):
    if not isinstance(m, tuple):
        return m
    path, value = m
    doc = json.loads(json.dumps(GOOD))
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return doc


def _run_cli(tmp_path, capsys, text, suffix):
    f = tmp_path / f"p{suffix}"
    f.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8", "surrogatepass"))
    rc = main(["plan", str(f), "-o", str(tmp_path / "t.csv")])
    err = capsys.readouterr().err.strip().splitlines()
    return rc, err


@settings(max_examples=examples(120), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(m=_mutations())
def test_malformed_json_documents_give_one_line_and_exit_2(tmp_path, capsys, m):
    doc = _apply(m)
    try:
        text = json.dumps(doc, allow_nan=True)
    except (TypeError, ValueError):
        return
    rc, err = _run_cli(tmp_path, capsys, text, ".json")
    if rc == 0:  # a valid document (the mutation kept it valid): it planned
        return
    assert rc in (2, 3), err
    progress = [ln for ln in err if ln.startswith("[armangle]")]
    errors = [ln for ln in err if not ln.startswith("[armangle]")]
    assert len(errors) == 1 and errors[0].startswith("armangle plan:"), err
    # no traceback and no NumPy repr (the message may echo the document's own text, "np." too)
    assert "Traceback (most recent call last)" not in "\n".join(err)
    assert not re.search(r"np\.(float|int|bool|str)\w*\(", errors[0]), errors[0]
    assert len(progress) <= 1


@settings(max_examples=examples(60), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=st.one_of(st.text(max_size=200), st.binary(max_size=200)))
def test_random_toml_text_and_bytes_give_one_line_and_exit_2(tmp_path, capsys, text):
    rc, err = _run_cli(tmp_path, capsys, text, ".toml")
    assert rc == 2 and len(err) == 1 and err[0].startswith("armangle plan:"), err


@pytest.mark.parametrize("text, match", [
    ('{"robot": {"preset": "iiwa14"}, "waypoints": [{"position": [1e400, 0, 0], "quaternion": [0, 1, 0, 0]}, {"position": [0.5, 0.2, 0.5], "quaternion": [0, 1, 0, 0]}]}', "position"),
    ('{"robot": {"preset": ["iiwa14"]}, "waypoints": []}', "robot.preset"),
    ('{"robot": {"preset": "iiwa14"}, "waypoints": [{"position": [100000000000000000000000000000000000000000, 0, 0], '
     '"quaternion": [0, 1, 0, 0]}, {"position": [0.5, 0.2, 0.5], "quaternion": [0, 1, 0, 0]}]}', None),
    ("null", "must be a table"), ("3", "must be a table"), ("[[1]]", "must be a table"), ('"bort"', "must be a table"),
    ('{"robot": {"preset": "iiwa14"}, "waypoints": [{"position": [true, false, true], "quaternion": [0, 1, 0, 0]}, {"position": [0.5, 0.2, 0.5], "quaternion": [0, 1, 0, 0]}]}', "position"),
    ("[" * 100000 + "]" * 100000, "nested too deeply|not valid JSON"),
])
def test_named_broken_json_files(tmp_path, text, match):
    f = tmp_path / "p.json"
    f.write_text(text)
    if match is None:  # a valid file whose waypoint is out of bounds: refused when the path is built
        from planner import CartesianPath, PathError

        with pytest.raises(PathError, match="from the origin"):
            CartesianPath.from_poses(load_path_file(f)[1])
        return
    with pytest.raises(PathFileError, match=match):
        load_path_file(f)


_CUSTOM_ROBOT = """[robot]
d1 = 0.36
d3 = 0.42
d4 = 0.0
d5 = 0.4
d7 = 0.126
lower_deg = [-170, -120, -170, -120, -170, -120, -175]
upper_deg = [170, 120, 170, 120, 170, 120, 175]
max_velocity_deg = [85, 85, 100, 75, 130, 135, 135]
{extra}
[[waypoints]]
position = [0.55, -0.30, 0.35]
quaternion = [0.0, 1.0, 0.0, 0.0]
[[waypoints]]
position = [0.55, 0.25, 0.35]
quaternion = [0.0, 1.0, 0.0, 0.0]
"""


@pytest.mark.parametrize("change, extra, match", [
    (("d3 = 0.42", "d3 = 1e300"), "", r"robot: d3 must be at most 1000 m long, got 1e\+300 m"),
    (("d5 = 0.4", "d5 = 0.0004"), "", "robot: d3 and d5 must be at least 1 mm"),
    (("max_velocity_deg = [85", "max_velocity_deg = [1e300"), "",
     r"robot.max_velocity_deg \(degrees, checked in radians\): max_velocity of joint 1 must be within"),
    (None, "max_jerk_deg = [1, 1, 1, 1, 1, 1, 1e-6]", "robot.max_jerk_deg .*max_jerk of joint 7 must be within"),
    (None, "max_acceleration_deg = [1e300, 1, 1, 1, 1, 1, 1]", "robot.max_acceleration_deg"),
    (None, "tool_xyz = [2000, 0, 0]", "robot: tool's translation must be at most 1000 m"),
    (("lower_deg = [-170", "lower_deg = [190"), "", r"robot.lower_deg \(degrees, checked in radians\): joint 1: lower limit"),
    ((("lower_deg = [-170", "lower_deg = [-900"), ("upper_deg = [170", "upper_deg = [-190")), "",
     r"robot.lower_deg .*joint 1: limits \[-15.708, -3.31613\] rad must lie within \+-12.5664 rad"),
])
def test_robot_numbers_beyond_any_robot_give_one_line_naming_the_field(tmp_path, capsys, change, extra, match):
    text = _CUSTOM_ROBOT.format(extra=extra)
    for old, new in () if change is None else (change,) if isinstance(change[0], str) else change:
        assert old in text
        text = text.replace(old, new)
    rc, err = _run_cli(tmp_path, capsys, text, ".toml")
    assert rc == 2 and len(err) == 1 and re.search(match, err[0]), err
    ok, _ = _run_cli(tmp_path, capsys, _CUSTOM_ROBOT.format(extra=""), ".toml")
    assert ok == 0


def test_a_speed_scale_too_small_for_the_robot_is_refused_before_planning(tmp_path, capsys):
    text = _CUSTOM_ROBOT.format(extra="max_jerk_deg = [1, 1, 1, 1, 1, 1, 1]") + "[options]\nspeed_scale = 0.01\n"
    rc, err = _run_cli(tmp_path, capsys, text, ".toml")
    assert rc == 2 and len(err) == 1, err
    assert err[0].startswith("armangle plan: speed_scale 0.01 scales joint 1's max_jerk to 0.000175 rad/s^3, below the 0.001"), err


def test_a_bom_and_non_utf8_bytes(tmp_path):
    f = tmp_path / "p.toml"
    f.write_bytes(b"\xef\xbb\xbf" + b'[robot]\npreset = "iiwa14"\n[[waypoints]]\nposition=[0.55,-0.3,0.35]\nquaternion=[0,1,0,0]\n'
                  b'[[waypoints]]\nposition=[0.55,0.25,0.35]\nquaternion=[0,1,0,0]\n')
    arm, W, kw = load_path_file(f)
    assert arm.name == "iiwa14" and W.shape == (2, 4, 4)
    f.write_bytes(b"[robot]\npreset = \"\xff\xfe\"\n")
    with pytest.raises(PathFileError, match="not UTF-8"):
        load_path_file(f)


@pytest.fixture(scope="module")
def trajectory():
    return plan(iiwa14(), demo_waypoints()[:2]).trajectory


@pytest.mark.parametrize("ext", [".csv", ".npz", ".json"])
def test_a_trajectory_file_cut_short_is_refused(tmp_path, trajectory, ext):
    f = tmp_path / f"t{ext}"
    trajectory.save(f)
    data = f.read_bytes()
    f.write_bytes(data[: len(data) // 3])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(TrajectoryFileError):
            read_trajectory(f)
        gc.collect()
    assert not [w for w in caught if issubclass(w.category, ResourceWarning)]  # (np.load(path) left a damaged NPZ open)


def test_a_csv_cut_at_a_line_end_is_refused_and_names_the_count(tmp_path, trajectory):
    f = tmp_path / "t.csv"
    trajectory.save(f)
    lines = f.read_text().splitlines()
    f.write_text("\n".join(lines[: len(lines) // 2]) + "\n")
    with pytest.raises(TrajectoryFileError, match=rf"holds {len(lines) // 2 - 4} rows but says {len(trajectory.t)}"):
        read_trajectory(f)
    bad = lines[:7] + [lines[7].replace(lines[7].split(",")[3], "x", 1)]
    f.write_text("\n".join(bad) + "\n")
    with pytest.raises(TrajectoryFileError, match=r"line 8, column q3_rad: not a number"):
        read_trajectory(f)


def test_writes_are_atomic(tmp_path, trajectory, monkeypatch):
    """A write that fails half way leaves the old file whole and no temporary file behind."""
    f = tmp_path / "t.csv"
    trajectory.save(f)
    before = f.read_bytes()
    import planner.io.trajectory_file as tf

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(tf.np, "column_stack", boom)
    with pytest.raises(KeyboardInterrupt):
        trajectory.save(f)
    assert f.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv"]
    np.testing.assert_array_equal(read_trajectory(f).q, trajectory.q)


def test_writing_into_a_missing_folder_is_a_typed_error(tmp_path, trajectory):
    from planner import OutputFileError

    with pytest.raises(OutputFileError, match="cannot write") as info:
        trajectory.save(tmp_path / "nodir" / "t.csv")
    assert info.value.path.endswith("t.csv")


def test_a_start_configuration_and_a_tool_rotation_in_a_path_file(tmp_path):
    arm = iiwa14()
    q0 = np.deg2rad([10, 40, 0, -70, 0, 50, 20])
    tool = np.eye(4)
    tool[:3, 3] = [0.0, 0.0, 0.1]
    from planner.io import rpy_to_matrix

    tool[:3, :3] = rpy_to_matrix(np.deg2rad([0.0, 0.0, 45.0]))
    T0 = arm.with_(tool=tool).fk(q0)
    from scipy.spatial.transform import Rotation

    quat = Rotation.from_matrix(T0[:3, :3]).as_quat(scalar_first=True).tolist()
    doc = {"robot": {"preset": "iiwa14", "tool_xyz": [0, 0, 0.1], "tool_rpy_deg": [0, 0, 45]},
           "waypoints": [{"position": T0[:3, 3].tolist(), "quaternion": quat},
                         {"position": (T0[:3, 3] + [0.0, 0.05, 0.0]).tolist(), "quaternion": quat}],
           "options": {"q0_deg": np.rad2deg(q0).tolist()}}
    f = tmp_path / "p.json"
    f.write_text(json.dumps(doc))
    arm_f, W, kw = load_path_file(f)
    np.testing.assert_allclose(arm_f.tool, tool, atol=1e-12)
    p = plan(arm_f, W, **kw)
    np.testing.assert_allclose(p.path.q[0], q0, atol=1e-9)  # it starts at the robot's joints
    doc["robot"]["tool_quaternion"] = [1, 0, 0, 0]
    f.write_text(json.dumps(doc))
    with pytest.raises(PathFileError, match="at most one of tool_rpy_deg or tool_quaternion"):
        load_path_file(f)


def test_written_files_get_the_usual_permissions(tmp_path, trajectory):
    import os
    import stat

    f = tmp_path / "t.csv"
    trajectory.save(f)
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~umask  # not mkstemp's 0600
    os.chmod(f, 0o640)
    trajectory.save(f)  # replacing keeps the file's own mode
    assert stat.S_IMODE(f.stat().st_mode) == 0o640


def test_a_path_file_robot_with_a_joint_beyond_half_a_turn_plans_from_its_own_start(tmp_path, capsys):
    """[robot] limits of +-270 degrees on q7 and a start q0_deg at 200 degrees there: the
    trajectory file starts at 200 degrees and stays continuous inside the limits (joint
    values were wrapped to (-180, 180] before, and such a start's path jumped by a turn)."""
    from scipy.spatial.transform import Rotation

    q0_deg = [0, 30, 0, -60, 0, 60, 200]
    text = _CUSTOM_ROBOT.format(extra="").replace("-175]", "-270]").replace("175]", "270]")
    arm = load_path_file(_written(tmp_path, text))[0]
    T0 = arm.fk(np.deg2rad(q0_deg))
    w, x, y, z = (float(v) for v in np.roll(Rotation.from_matrix(T0[:3, :3]).as_quat(), 1))
    start = f"position = {T0[:3, 3].tolist()}\nquaternion = {[w, x, y, z]}"
    text = text.replace("position = [0.55, -0.30, 0.35]\nquaternion = [0.0, 1.0, 0.0, 0.0]", start, 1)
    text = text.replace("position = [0.55, 0.25, 0.35]", f"position = {(T0[:3, 3] + [0.0, 0.08, 0.0]).tolist()}")
    text = text.replace("quaternion = [0.0, 1.0, 0.0, 0.0]", f"quaternion = {[w, x, y, z]}") + f"[options]\nq0_deg = {q0_deg}\n"
    rc, err = _run_cli(tmp_path, capsys, text, ".toml")
    assert rc == 0, err
    q = read_trajectory(tmp_path / "t.csv").q
    np.testing.assert_allclose(np.rad2deg(q[0]), q0_deg, atol=1e-6)
    assert np.all(np.abs(np.diff(q, axis=0)) < 0.01) and np.all(arm.within_limits(q))


def _written(tmp_path, text):
    f = tmp_path / "robot.toml"
    f.write_text(text)
    return f
