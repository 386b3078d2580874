"""Your own robot from a URDF through the path file and the CLI: the example URDF arm plans
end to end, its joint names reach the trajectory file, and the TCP is where the URDF says."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from kinematics import iiwa14
from planner import PathFileError, read_trajectory
from planner.io import load_path_file

from ..helpers import cli
from ..urdf_writer import IIWA14_URDF

ROOT = Path(__file__).resolve().parents[2]


def _urdf_tcp(path, q):
    """The URDF's own FK (yourdfpy) of the tip link at q (7,)."""
    import yourdfpy

    u = yourdfpy.URDF.load(str(path), load_meshes=False, load_collision_meshes=False, build_collision_scene_graph=False)
    u.update_cfg(q)
    return u.get_transform("lwr_link_ee", u.base_link)


def test_the_example_urdf_arm_plans_end_to_end(tmp_path):
    out = cli("plan", ROOT / "examples" / "my_arm_seam.toml", "-o", tmp_path / "seam.yaml")
    assert out.returncode == 0, out.stderr
    doc = yaml.load((tmp_path / "seam.yaml").read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))  # libyaml: fast
    assert doc["joint_trajectory"]["joint_names"] == [f"lwr_joint_{k}" for k in range(1, 8)]
    tr = read_trajectory(tmp_path / "seam.yaml")
    arm, W, _ = load_path_file(ROOT / "examples" / "my_arm_seam.toml")
    end = _urdf_tcp(ROOT / "examples" / "my_arm.urdf", tr.q[-1])
    assert np.max(np.abs(end - W[-1])) < 1e-9  # the URDF's own FK puts the TCP on the last waypoint
    assert tr.arm.name == "lwr4" and tr.arm.approximation == 0.0


def test_urdf_replaces_the_robot_table_and_keeps_the_joint_values(tmp_path):
    f = tmp_path / "iiwa14.urdf"
    f.write_text(IIWA14_URDF)
    arm, W, kw = load_path_file(ROOT / "examples" / "pick_and_place.toml", urdf=f)
    q = np.random.default_rng(0).uniform(arm.lower, arm.upper, (100, 7))
    assert np.max(np.abs(arm.fk(q) - iiwa14().fk(q))) < 1e-12 and arm.joint_names[0] == "iiwa_joint_1"


@pytest.mark.parametrize("robot,match", [
    ('urdf = "my_arm.urdf"\npreset = "iiwa14"', r"unknown field.*preset"),
    ('urdf = "missing.urdf"', r"robot.urdf: no URDF file"),
    ('urdf = "my_arm.urdf"\ntip_link = "nope"', r"robot.urdf: tip_link 'nope' is not a link"),
    ('urdf = 3', r"robot.urdf must be a string"),
])
def test_urdf_fields_of_a_path_file_are_checked(tmp_path, robot, match):
    (tmp_path / "my_arm.urdf").write_text((ROOT / "examples" / "my_arm.urdf").read_text())
    f = tmp_path / "p.toml"
    f.write_text(f"[robot]\n{robot}\n\n[[waypoints]]\nposition = [0.5, 0, 0.3]\nrpy_deg = [0, 175, 0]\n\n"
                 "[[waypoints]]\nposition = [0.5, 0.1, 0.3]\nrpy_deg = [0, 175, 0]\n")
    with pytest.raises(PathFileError, match=match):
        load_path_file(f)


def test_messages_name_the_robots_own_joints():
    from planner import CartesianPath, InfeasiblePathError, follow_path

    arm, W, _ = load_path_file(ROOT / "examples" / "my_arm_seam.toml")
    assert arm.joint_label(3) == "q4 (lwr_joint_4)" and iiwa14().joint_label(3) == "q4"
    upper = arm.upper.copy()
    upper[3] = -1.9  # the elbow may barely bend: the seam is blocked
    with pytest.raises(InfeasiblePathError, match=r"blocked (there )?by .*\(lwr_joint_\d\)"):
        follow_path(arm.with_(upper=upper, lower=np.minimum(arm.lower, upper - 0.1)), CartesianPath.from_poses(W))


def test_ik_of_a_urdf_arm_names_its_joints_and_finds_its_example():
    out = cli("ik", "--urdf", ROOT / "examples" / "my_arm.urdf")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("robot lwr4;") and "q4 (lwr_joint_4)" in out.stdout
    rows = [ln.split() for ln in out.stdout.splitlines() if ln.strip()[:1].isdigit() and ln.split()[-1] != "rad:"]
    found = [r for r in rows if len(r) > 11 and r[11] == "yes"]
    assert any(np.allclose([float(v) for v in r[4:11]], [0, 35, 0, -80, 0, 60, 0], atol=1e-6) for r in found)
