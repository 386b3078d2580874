"""Trajectory files carry their robot, ψ, its reference, s and the branch; ROS conventions;
the preview draws the recorded arm and refuses another; files of the first format still read."""

import csv
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import arm_description, arm_differences, iiwa14, paper_arm, rotation_about
from planner import CartesianPath, TrajectoryFileError, follow_path, read_trajectory, time_parameterize
from planner.io.trajectory_yaml import yaml_text

from ..helpers import cli, examples

_NAMES = ("base_yaw", "shoulder", "upper_roll", "elbow", "fore_roll", "wrist", "flange")


@pytest.fixture(scope="module")
def custom():
    """A plan on a custom arm: the paper's geometry on a raised, turned base, with a tool and
    its own joint names (no preset)."""
    base = np.eye(4)
    base[:3, :3] = rotation_about(np.array([0.0, 0.0, 1.0]), 0.4)
    base[:3, 3] = [0.2, -0.1, 0.3]
    tool = np.eye(4)
    tool[:3, 3] = [0.0, 0.02, 0.08]
    arm = paper_arm(base=base, tool=tool, name="bench-arm", joint_names=_NAMES)
    q0 = np.deg2rad([10, 40, 0, -70, 0, 50, 20])
    T0 = arm.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.0, 0.06, -0.04]
    jp = follow_path(arm, CartesianPath.from_poses(np.stack([T0, T1])), q0=q0)
    return arm, time_parameterize(arm, jp)


def test_a_trajectory_records_psi_reference_and_branch_of_its_joints(custom):
    arm, tr = custom
    assert tr.arm is arm and len(tr.psi) == len(tr.reference) == len(tr.branch) == len(tr.t)
    for ref in ("z", "x"):
        k = tr.reference == ref
        if k.any():
            d = np.angle(np.exp(1j * (arm.arm_angle(tr.q[k], ref) - tr.psi[k])))
            assert np.max(np.abs(d)) < 1e-6  # the planned psi is the arm angle of the timed joints
    signs = arm.branch(tr.q)
    assert all(b == "".join("+" if v > 0 else "-" for v in s) for b, s in zip(tr.branch, signs))


@pytest.mark.parametrize("ext", [".csv", ".npz", ".json", ".yaml"])
def test_every_format_carries_the_custom_arm(tmp_path, custom, ext):
    arm, tr = custom
    f = tmp_path / f"t{ext}"
    tr.save(f)
    back = read_trajectory(f)
    assert back.arm.name == "bench-arm" and back.arm.joint_names == _NAMES
    assert arm_differences(back.arm, arm, 0.0) == []  # geometry, limits, joint map, base and tool, to the bit
    np.testing.assert_array_equal(back.arm.fk(back.q[-1]), arm.fk(tr.q[-1]))
    for name in ("q", "jerk", "s", "psi", "reference", "branch"):
        np.testing.assert_array_equal(getattr(back, name), getattr(tr, name))


def test_yaml_reads_as_the_json_document_with_awkward_numbers_and_names(tmp_path, custom):
    """The YAML file (its per-sample lists written by hand) is the JSON document: numbers whose
    shortest text has no decimal point (1e-05, 1e+16), -0.0, the smallest subnormal, an unknown
    s (NaN: null), the branch '---' (a YAML document marker unquoted) and keep-out zones;
    read with PyYAML's pure-Python loader, and back as the same arrays."""
    import dataclasses

    import yaml

    from kinematics.obstacles import ArmBody, Plane, Sphere, keep_out_description
    from planner.io.trajectory_yaml import yaml_document

    _, tr = custom
    n = 60  # the first samples (PyYAML's pure-Python loader reads the file seven times)
    cut = {f: getattr(tr, f)[:n].copy() for f in ("t", "q", "qd", "qdd", "jerk", "s", "psi", "reference", "branch")}
    qd, psi, s, branch = cut["qd"], cut["psi"], cut["s"], cut["branch"]
    qd[3, :5] = [1e-05, 1e16, -0.0, 5e-324, -2e-300]
    psi[2], s[4], branch[1] = -0.0, np.nan, "---"
    odd = dataclasses.replace(tr, **cut,
                              keep_out=(Plane([0, 0, 0.1], [0, 0, 1], name="table"), Sphere([0.4, 0, 0.5], 0.1)),
                              body=ArmBody(0.05, 0.04))
    odd.save(tmp_path / "t.yaml")
    odd.save(tmp_path / "t.json")
    text = (tmp_path / "t.yaml").read_text()
    doc = yaml.load(text, Loader=yaml.SafeLoader)
    assert doc == json.loads((tmp_path / "t.json").read_text())
    assert yaml_document(text) == doc  # the reader's own parse of its layout
    # a hand-edited file leaves the layout (012 is octal in YAML 1.1, 1e5 a string): PyYAML reads it
    for old, new in (("    velocities: [0.0,", "    velocities: [012,"), ("    velocities: [0.0,", "    velocities: [1e5,"),
                     ("\n- [0.0,", "\n- [0o7,"), ("'---'", "'-,-'"), ("psi: [", "psi:  [")):
        edited = text.replace(old, new, 1)
        assert edited != text and yaml_document(edited) == yaml.load(edited, Loader=yaml.SafeLoader)
    assert doc["joint_trajectory"]["points"][3]["velocities"][:5] == [1e-05, 1e16, -0.0, 5e-324, -2e-300]
    back = read_trajectory(tmp_path / "t.yaml")
    np.testing.assert_allclose(back.t, odd.t, atol=1e-9)  # time_from_start: whole nanoseconds, as in ROS
    for name in ("q", "qd", "qdd", "jerk", "s", "psi", "reference", "branch"):
        np.testing.assert_array_equal(getattr(back, name), getattr(odd, name))
    assert keep_out_description(back.keep_out, back.body) == keep_out_description(odd.keep_out, odd.body)


def test_an_iiwas_files_carry_e1_status_and_turn_and_other_arms_do_not(tmp_path, custom):
    """Every format of an iiwa's trajectory carries kuka_redundancy(q) per sample (CSV: three
    columns after the branch, named in the units line; JSON and YAML: ``kuka``; NPZ: kuka_*
    arrays) and still reads back whole; another arm's files have none, and asking its
    trajectory raises the library's error."""
    from kinematics import InvalidArgumentError, iiwa14, kuka_redundancy
    from planner import plan
    from planner.path import line_over_base

    tr = plan(iiwa14(), line_over_base()).trajectory
    r = kuka_redundancy(iiwa14(), tr.q)
    np.testing.assert_array_equal(tr.kuka_redundancy().turn, r.turn)
    for ext in ("csv", "json", "yaml", "npz"):
        tr.save(tmp_path / f"k.{ext}")
        back = read_trajectory(tmp_path / f"k.{ext}")
        np.testing.assert_array_equal(back.q, tr.q)
        np.testing.assert_array_equal(back.kuka_redundancy().status, r.status)
    lines = (tmp_path / "k.csv").read_text().splitlines()
    assert "kuka_status" in lines[2] and lines[3].split(",")[-3:] == ["e1_rad", "kuka_status", "kuka_turn"]
    body = np.array([ln.split(",")[-3:] for ln in lines[4:]], float)
    np.testing.assert_array_equal(body[:, 0], r.e1)
    np.testing.assert_array_equal(body[:, 1:].astype(int), np.column_stack([r.status, r.turn]))
    for ext in ("json", "yaml"):
        doc = (json.loads if ext == "json" else _yaml_load)((tmp_path / f"k.{ext}").read_text())
        assert doc["kuka"] == {"e1": r.e1.tolist(), "status": r.status.tolist(), "turn": r.turn.tolist()}
    with np.load(tmp_path / "k.npz") as z:
        np.testing.assert_array_equal(z["kuka_turn"], r.turn)
    _, other = custom
    other.save(tmp_path / "o.csv")
    other.save(tmp_path / "o.json")
    assert "kuka" not in (tmp_path / "o.csv").read_text() and json.loads((tmp_path / "o.json").read_text())["kuka"] is None
    with pytest.raises(InvalidArgumentError, match="KUKA LBR iiwa"):
        other.kuka_redundancy()


def _yaml_load(text):
    import yaml

    return yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def test_json_is_a_ros_joint_trajectory_and_csv_names_its_units(tmp_path, custom):
    arm, tr = custom
    tr.save(tmp_path / "t.json")
    doc = json.loads((tmp_path / "t.json").read_text())
    jt = doc["joint_trajectory"]
    assert jt["joint_names"] == list(_NAMES) and len(jt["points"]) == len(tr.t)
    p = jt["points"][123]
    assert set(p) == {"positions", "velocities", "accelerations", "effort", "time_from_start"}
    assert p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] * 1e-9 == pytest.approx(tr.t[123], abs=1e-9)
    assert p["positions"] == tr.q[123].tolist() and doc["units"]["qdd"] == "rad/s^2"
    assert doc["robot"]["preset"] is None and doc["robot"]["tool"] == arm.tool.tolist()
    tr.save(tmp_path / "t.csv")
    with open(tmp_path / "t.csv") as fh:
        lines = fh.read().splitlines()
    assert json.loads(lines[1][len("# robot:"):])["joint_names"] == list(_NAMES)
    assert "rad/s^2" in lines[2]
    header = next(csv.reader([lines[3]]))
    assert header[0] == "t_s" and "qdd7_rad_s2" in header and "jerk1_rad_s3" in header
    assert header[-4:] == ["s", "psi_rad", "psi_reference", "branch"]
    assert arm_description(iiwa14())["preset"] == "iiwa14"  # a preset is named as well


_cli = cli


def test_preview_draws_the_recorded_arm_and_refuses_another(tmp_path, custom):
    arm, tr = custom
    f = tmp_path / "t.csv"
    tr.save(f)
    out = _cli("preview", str(f), "--html", str(tmp_path / "p.html"))
    assert out.returncode == 0, out.stderr
    assert "<title>bench-arm: trajectory," in (tmp_path / "p.html").read_text()
    bad = _cli("preview", str(f), "--robot", "paper", "--html", str(tmp_path / "q.html"))
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
    assert "--robot paper is not the arm" in bad.stderr and "base differs" in bad.stderr
    assert not (tmp_path / "q.html").exists()


def test_a_file_of_the_first_format_still_reads(tmp_path, custom):
    """A CSV written by armangle 0.2 (t, q, qd, qdd; no arm): read, previewed with --robot."""
    _, tr = custom
    f = tmp_path / "old.csv"
    header = ["t"] + [f"{k}{j}" for k in ("q", "qd", "qdd") for j in range(1, 8)]
    rows = np.column_stack([tr.t, tr.q, tr.qd, tr.qdd])
    f.write_text(f"# armangle-trajectory-1 rows={len(rows)}\n" + ",".join(header) + "\n"
                 + "\n".join(",".join(repr(float(v)) for v in r) for r in rows) + "\n")
    back = read_trajectory(f)
    assert back.arm is None and back.psi is None and back.branch is None
    np.testing.assert_array_equal(back.q, tr.q)
    out = _cli("preview", str(f), "--robot", "paper", "--html", str(tmp_path / "p.html"))
    assert out.returncode == 0, out.stderr


@pytest.mark.parametrize("column,value,field", [("branch", "+x+", "branch"), ("psi_reference", "y", "reference"),
                                                ("psi_rad", "nan", "psi")])
def test_bad_recorded_values_are_named(tmp_path, custom, column, value, field):
    _, tr = custom
    f = tmp_path / "t.csv"
    tr.save(f)
    lines = f.read_text().splitlines()
    header = lines[3].split(",")
    cells = lines[10].split(",")
    cells[header.index(column)] = value
    lines[10] = ",".join(cells)
    f.write_text("\n".join(lines) + "\n")
    with pytest.raises(TrajectoryFileError, match=f"row 7: {field}") as info:
        read_trajectory(f)
    assert info.value.field == field


def test_a_row_count_that_is_no_whole_number_is_named(tmp_path, custom):
    """(a row count of infinity, as YAML's .inf or JSON's Infinity, raised a raw OverflowError;
    deep profile, seed 20261277)"""
    _, tr = custom
    tr.save(tmp_path / "t.json")
    doc = json.loads((tmp_path / "t.json").read_text())
    for rows in (float("inf"), 2.5, -1, "12", True):
        doc["rows"] = rows
        (tmp_path / "t.json").write_text(json.dumps(doc))
        with pytest.raises(TrajectoryFileError, match="rows must be a whole number >= 0") as info:
            read_trajectory(tmp_path / "t.json")
        assert info.value.field == "rows"
    (tmp_path / "t.yaml").write_text((tmp_path / "t.json").read_text().replace('"rows": true', '"rows": .inf'))
    with pytest.raises(TrajectoryFileError, match="rows must be a whole number"):
        read_trajectory(tmp_path / "t.yaml")
    doc["rows"] = float(len(tr.t))  # a whole number written as a float is one
    (tmp_path / "t.json").write_text(json.dumps(doc))
    assert len(read_trajectory(tmp_path / "t.json").t) == len(tr.t)
    tr.save(tmp_path / "t.npz")
    with np.load(tmp_path / "t.npz") as z:
        arrays = {k: z[k] for k in z.files}
    np.savez(tmp_path / "t.npz", **{**arrays, "rows": np.array(np.inf)})
    with pytest.raises(TrajectoryFileError, match="rows must be a whole number"):
        read_trajectory(tmp_path / "t.npz")


def test_a_bad_recorded_robot_is_named(tmp_path, custom):
    _, tr = custom
    tr.save(tmp_path / "t.json")
    doc = json.loads((tmp_path / "t.json").read_text())
    doc["robot"]["d3"] = -0.4
    (tmp_path / "t.json").write_text(json.dumps(doc))
    with pytest.raises(TrajectoryFileError, match="d3 and d5 must be at least 1 mm") as info:
        read_trajectory(tmp_path / "t.json")
    assert info.value.field == "robot"
    doc["robot"]["d3"], doc["robot"]["elbow"] = 0.7, 1
    (tmp_path / "t.json").write_text(json.dumps(doc))
    with pytest.raises(TrajectoryFileError, match="unknown field.*elbow"):
        read_trajectory(tmp_path / "t.json")


def test_to_joint_trajectory_is_the_ros_message_layout(custom):
    arm, tr = custom
    msg = tr.to_joint_trajectory()
    assert set(msg) == {"header", "joint_names", "points"} and msg["joint_names"] == list(_NAMES)
    assert msg["header"] == {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""}
    last = msg["points"][-1]
    assert set(last) == {"positions", "velocities", "accelerations", "effort", "time_from_start"}
    ns = last["time_from_start"]["sec"] * 10**9 + last["time_from_start"]["nanosec"]
    assert ns == round(tr.t[-1] * 1e9) and last["positions"] == tr.q[-1].tolist() and last["effort"] == []


def test_mcap_holds_ros2_messages_that_read_back(tmp_path, custom):
    """The MCAP file reads back with mcap_ros2: one JointTrajectory, a JointState per sample
    at its own time, and the robot in the metadata."""
    from mcap.reader import make_reader
    from mcap_ros2.reader import read_ros2_messages

    from kinematics import arm_from_description

    arm, tr = custom
    f = tmp_path / "t.mcap"
    tr.save(f)
    with open(f, "rb") as fh:
        msgs = list(read_ros2_messages(fh))
    trajectory = [m for m in msgs if m.channel.topic == "/joint_trajectory"]
    states = [m for m in msgs if m.channel.topic == "/joint_states"]
    assert len(trajectory) == 1 and trajectory[0].schema.name == "trajectory_msgs/msg/JointTrajectory"
    jt = trajectory[0].ros_msg
    assert list(jt.joint_names) == list(_NAMES) and len(jt.points) == len(tr.t)
    np.testing.assert_array_equal(np.array([p.positions for p in jt.points]), tr.q)
    np.testing.assert_array_equal(np.array([p.accelerations for p in jt.points]), tr.qdd)
    assert len(states) == len(tr.t) and states[0].schema.name == "sensor_msgs/msg/JointState"
    assert [m.log_time_ns for m in states[:3]] == [round(v * 1e9) for v in tr.t[:3]]
    np.testing.assert_array_equal(np.array(states[-1].ros_msg.velocity), tr.qd[-1])
    with open(f, "rb") as fh:
        meta = {m.name: m.metadata for m in make_reader(fh).iter_metadata()}
    assert arm_differences(arm_from_description(json.loads(meta["armangle"]["robot"])), arm, 0.0) == []
    with pytest.raises(TrajectoryFileError, match="read an MCAP file with mcap_ros2"):
        read_trajectory(f)


@pytest.fixture(scope="module")
def small_doc(custom, tmp_path_factory):
    """The JSON document of the first 6 samples of the custom trajectory."""
    import dataclasses

    _, tr = custom
    short = dataclasses.replace(tr, **{k: getattr(tr, k)[:6] for k in ("t", "q", "qd", "qdd", "jerk", "s", "psi",
                                                                        "reference", "branch")})
    f = tmp_path_factory.mktemp("doc") / "t.json"
    short.save(f)
    return json.loads(f.read_text())


_JUNK = st.one_of(st.none(), st.booleans(), st.integers(-3, 10**20), st.floats(allow_nan=True), st.text(max_size=5),
                  st.lists(st.floats(allow_nan=False), max_size=8), st.dictionaries(st.text(max_size=3), st.integers(), max_size=2))


def _paths(doc, prefix=()):
    """Every key path into a JSON document."""
    out = [prefix] if prefix else []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(doc, list) and doc:
        for i in {0, len(doc) - 1}:
            out += _paths(doc[i], prefix + (i,))
    return out


@settings(max_examples=examples(60), deadline=None)
@given(data=st.data(), ext=st.sampled_from([".json", ".yaml"]))
def test_a_damaged_trajectory_document_gives_a_typed_error(tmp_path_factory, small_doc, data, ext):
    """Any value of the document replaced by junk: read_trajectory reads it or raises
    TrajectoryFileError, nothing else."""
    import copy

    import yaml

    doc = copy.deepcopy(small_doc)
    for path in data.draw(st.lists(st.sampled_from(_paths(doc)), min_size=1, max_size=3)):
        node = doc
        try:
            for key in path[:-1]:
                node = node[key]
            node[path[-1]] = data.draw(_JUNK)
        except (KeyError, IndexError, TypeError):
            continue  # an earlier change removed this path
    f = tmp_path_factory.mktemp("bad") / f"t{ext}"
    text = json.dumps(doc) if ext == ".json" else yaml.safe_dump(doc)
    if ext == ".yaml" and data.draw(st.booleans()):  # in the writer's own layout, which the reader parses itself
        try:
            text = yaml_text(doc)
        except (TypeError, KeyError, AttributeError, ValueError, OverflowError):
            pass  # junk the writer itself never gets (OverflowError: an infinite time stamp)
    f.write_text(text)
    try:
        read_trajectory(f)
    except TrajectoryFileError:
        pass


def test_a_cut_short_yaml_file_gives_a_typed_error(tmp_path, small_doc):
    """The writer's own YAML layout cut at any of 60 places: read or a TrajectoryFileError."""
    text = yaml_text(small_doc)
    f = tmp_path / "t.yaml"
    for cut in np.linspace(1, len(text) - 1, 60).astype(int):
        f.write_text(text[:cut])
        try:
            read_trajectory(f)
        except TrajectoryFileError:
            pass
