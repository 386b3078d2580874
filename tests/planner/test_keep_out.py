"""Planning with keep-out zones: the table-top scenarios on the iiwa14 (a plane that forbids
where the unconstrained elbow goes, a sphere where it passes), every 1 kHz sample checked
clear; refusals that name the zone; path-file entries; the preview's zones and capsules."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import InvalidArgumentError, iiwa14
from kinematics.obstacles import Box, Cylinder, Plane, Sphere, body_clearance, body_points
from planner import FollowOptions, InfeasiblePathError, PathFileError, plan
from planner.io import load_path_file
from planner.viz import build_scene

from ..helpers import SceneRecorder, cli, examples, run_readme_block

ROOT = Path(__file__).resolve().parents[2]


def _pose(p):
    T = np.diag([1.0, -1.0, -1.0, 1.0])
    T[:3, 3] = p
    return T


LINE = np.stack([_pose([0.6, -0.25, 0.05]), _pose([0.6, 0.25, 0.05])])


@pytest.fixture(scope="module")
def free():
    return plan(iiwa14(), LINE)


def _assert_clear(p, shapes):
    clear = body_clearance(p.arm, p.trajectory.q, shapes, p.body)
    assert clear.min() >= 0.0, f"the arm enters a zone by {-clear.min() * 1e3:.2f} mm"
    tcp = p.arm.fk(p.trajectory.q[:: 50])[:, :3, 3]
    start = p.cartesian.poses[0, :3, 3]
    assert np.abs(tcp[:, [0, 2]] - start[[0, 2]]).max() < 1e-6  # still on the line (along y)


def test_a_plane_forbids_the_side_the_free_elbow_takes(free):
    """The plane runs parallel to the shoulder-wrist line (9 cm from it, clear of S and W) on
    the side opposite to the unconstrained elbow... facing it: the elbow must turn over."""
    arm = iiwa14()
    pts = body_points(arm, free.trajectory.q)
    S, W = pts[0, 0], pts[len(pts) // 2, 3]
    n = np.cross(W - S, [0.0, 1.0, 0.0])
    n /= np.linalg.norm(n)
    side = np.sign(np.mean((pts[:, 2] - S) @ n))  # the free elbow's side of the line
    wall = Plane(S + 0.09 * side * n, -side * n, name="fixture")  # the arm must keep to the other side
    assert body_clearance(arm, free.trajectory.q, [wall]).min() < -0.01  # the free plan would collide
    p = plan(arm, LINE, keep_out=[wall])
    _assert_clear(p, [wall])
    assert np.all((body_points(arm, p.trajectory.q)[:, 2] - S) @ n * side < 0.09)


def test_a_sphere_where_the_free_elbow_passes(free):
    arm = iiwa14()
    elbow = body_points(arm, free.trajectory.q)[len(free.trajectory.q) // 2, 2]
    ball = Sphere(elbow, 0.08, name="ball")
    assert body_clearance(arm, free.trajectory.q, [ball]).min() < -0.1
    p = plan(arm, LINE, keep_out=ball, link_radius=0.07)
    _assert_clear(p, [ball])
    assert p.keep_out == (ball,) and p.body.upper == 0.07
    assert p.clearance.shape == (1,) and p.clearance[0] == body_clearance(p.arm, p.trajectory.q, [ball], p.body).min()


def test_a_path_through_a_zone_is_refused_naming_it():
    box = Box([0.6, 0.0, 0.2], [0.1, 0.1, 0.1], name="vise")  # the wrist centre passes through it
    with pytest.raises(InfeasiblePathError, match="keep-out zone 'vise'") as info:
        plan(iiwa14(), LINE, keep_out=[box, Cylinder([-1, -1, 0], 0.1)])
    assert info.value.reason == "keep-out" and all(z == ["vise"] for z in info.value.zones.values())


def test_keep_out_options_are_checked():
    with pytest.raises(InvalidArgumentError, match="keep_out must be a shape") as info:
        FollowOptions(keep_out="table")
    assert info.value.argument == "keep_out"
    with pytest.raises(InvalidArgumentError, match="clearance_margin"):
        FollowOptions(clearance_margin=-1.0)
    with pytest.raises(InvalidArgumentError, match="link_radius"):
        plan(iiwa14(), LINE, keep_out=[], link_radius="thick")


def test_the_example_path_file_plans_clear_of_its_zones(tmp_path):
    arm, W, kw = load_path_file(ROOT / "examples" / "table_top.toml")
    assert [type(s).__name__ for s in kw["keep_out"]] == ["Plane", "Sphere", "Cylinder"]
    assert kw["keep_out"][1].name == "fixture" and kw["link_radius"] == (0.075, 0.07)
    out = cli("plan", ROOT / "examples" / "table_top.toml", "-o", tmp_path / "t.csv")
    assert out.returncode == 0, out.stderr
    assert "clear of 3 keep-out zone(s) at every sample" in out.stdout
    free = plan(arm, W, cartesian_speed=kw["cartesian_speed"])
    assert body_clearance(arm, free.trajectory.q, kw["keep_out"][1:2]).min() < 0  # the fixture matters


@pytest.mark.parametrize("entry,field", [
    ('type = "sphere"\ncenter = [0, 0, 1]', "keep_out[0].radius"),
    ('type = "cone"', "keep_out[0].type"),
    ('type = "sphere"\ncenter = [0, 0, 1]\nradius = -2', "keep_out[0].radius"),
    ('type = "plane"\npoint = [0, 0, 0]\nnormal = [0, 0, 0]', "keep_out[0].normal"),
    ('type = "box"\ncenter = [0, 0, 1]\nsize = [1, 1]', "keep_out[0].size"),
    ('type = "cylinder"\ncenter = [0, 0, 1]\nradius = 0.1\nheigth = 1', "heigth"),
    ('type = "sphere"\ncenter = [0, 0, 1]\nradius = 0.1\nname = 3', "keep_out[0].name"),
])
def test_bad_keep_out_entries_name_their_field(tmp_path, entry, field):
    f = tmp_path / "p.toml"
    f.write_text('[robot]\npreset = "iiwa14"\n[[waypoints]]\nposition = [0.6, -0.2, 0.1]\nrpy_deg = [180, 0, 0]\n'
                 '[[waypoints]]\nposition = [0.6, 0.2, 0.1]\nrpy_deg = [180, 0, 0]\n[[keep_out]]\n' + entry + "\n")
    with pytest.raises(PathFileError) as info:
        load_path_file(f)
    assert info.value.field == field, str(info.value)


def test_the_preview_draws_the_zones_and_the_capsules(free):
    ball = Sphere(body_points(iiwa14(), free.trajectory.q)[len(free.trajectory.q) // 2, 2], 0.08)
    vis = SceneRecorder()
    build_scene(vis, plan(iiwa14(), LINE, keep_out=[ball, Plane([0, 0, 0], [0, 0, 1])]))
    assert {"/keep_out/0", "/keep_out/1", "/capsules/c0", "/capsules/c1", "/capsules/b3"} <= vis.names
    vis = SceneRecorder()
    build_scene(vis, free)
    assert not any(n.startswith(("/keep_out", "/capsules")) for n in vis.names)


def test_elbow_words_and_points_move_the_elbow():
    arm = iiwa14()
    line = np.stack([_pose([0.6, -0.25, 0.3]), _pose([0.6, 0.25, 0.3])])
    mean_elbow = {e if isinstance(e, str) else "point": body_points(arm, plan(arm, line, elbow=e).trajectory.q)[:, 1].mean(axis=0)
                  for e in ("up", "down", "left", "right", [0.3, -0.4, 0.3])}
    assert mean_elbow["up"][2] > mean_elbow["left"][2] > mean_elbow["down"][2] and mean_elbow["up"][2] > mean_elbow["down"][2] + 0.3
    assert mean_elbow["left"][1] > mean_elbow["up"][1] > mean_elbow["right"][1] + 0.3
    assert np.linalg.norm(mean_elbow["point"] - [0.3, -0.4, 0.3]) < np.linalg.norm(mean_elbow["left"] - [0.3, -0.4, 0.3]) - 0.2
    with pytest.raises(InvalidArgumentError, match="elbow must be one of up, down, left, right"):
        plan(arm, line, elbow="sideways")
    with pytest.raises(InvalidArgumentError, match="give preferred_psi or elbow, not both"):
        plan(arm, line, elbow="up", preferred_psi=0.5)


def test_the_readme_keep_out_example_runs_unchanged(tmp_path):
    out = run_readme_block("## Keeping the elbow out of the way", tmp_path)
    assert out.returncode == 0, out.stderr


def test_the_feasibility_plot_shades_zones_apart_from_joint_limits(free, tmp_path):
    import matplotlib.image as mpimg

    from planner.viz import plot_feasibility

    ball = Sphere(body_points(iiwa14(), free.trajectory.q)[len(free.trajectory.q) // 2, 2], 0.08)
    red = []
    for name, p in (("free", free), ("zones", plan(iiwa14(), LINE, keep_out=ball))):
        img = mpimg.imread(plot_feasibility(p, tmp_path / f"{name}.png"))[..., :3]
        red.append(np.mean((np.abs(img - (0.93, 0.55, 0.55)) < 0.03).all(axis=-1)))
    assert red[0] == 0 and red[1] > 0.01


def test_a_start_inside_a_zone_is_refused_as_such(free):
    q0 = free.trajectory.q[0]
    ball = Sphere(body_points(iiwa14(), q0)[1], 0.05, name="ball")
    with pytest.raises(InfeasiblePathError, match="start configuration q0 puts the arm .* inside keep-out zone 'ball'") as info:
        plan(iiwa14(), LINE, q0=q0, keep_out=ball)
    assert info.value.reason == "start configuration"
    p = plan(iiwa14(), LINE, q0=q0, keep_out=Sphere(ball.center + [0, 0, 0.3], 0.05))  # clear at the start: followed
    assert np.abs(p.trajectory.q[0] - q0).max() < 1e-9


def test_elbow_preferences_per_waypoint_and_a_table_that_lifts_a_low_elbow():
    """``elbow=["down", "up"]`` lowers the elbow at the start and raises it at the end; a table
    plane 5 cm below the elbow the "down" preference gives lifts it clear (the plane forbids
    that elbow height), every 1 kHz sample checked."""
    arm = iiwa14()
    line = np.stack([_pose([0.6, -0.25, 0.3]), _pose([0.6, 0.25, 0.3])])
    z = body_points(arm, plan(arm, line, elbow=["down", "up"]).trajectory.q)[:, 1, 2]
    assert z[-1] > z[0] + 0.15
    low = plan(arm, line, elbow="down")
    z_low = body_points(arm, low.trajectory.q)[:, 1, 2]
    table = Plane([0, 0, z_low.min() + 0.05 - 0.075], [0, 0, 1], name="table")  # the capsule's radius below
    assert body_clearance(arm, low.trajectory.q, [table]).min() < -0.04
    lifted = plan(arm, line, elbow="down", keep_out=table)
    _assert_clear(lifted, [table])
    assert body_points(arm, lifted.trajectory.q)[:, 1, 2].min() > z_low.min() + 0.05
    with pytest.raises(InvalidArgumentError, match=r"one per waypoint \(2\), got 3"):
        plan(arm, line, elbow=["up", "up", "down"])
    with pytest.raises(InvalidArgumentError, match=r"elbow\[1\] must be one of"):
        plan(arm, line, elbow=["up", "above"])


@pytest.mark.parametrize("value,expect", [('"up"', "up"), ("[0.3, -0.4, 0.3]", [0.3, -0.4, 0.3]), ('["down", [0.3, 0.2, 0.5]]', ["down", [0.3, 0.2, 0.5]]),
                                          ('"above"', "options.elbow"), ('["up"]', "options.elbow"), ('["up", "sideways"]', "options.elbow[1]")])
def test_the_elbow_option_of_a_path_file(tmp_path, value, expect):
    f = tmp_path / "p.toml"
    f.write_text('[robot]\npreset = "iiwa14"\n[[waypoints]]\nposition = [0.6, -0.2, 0.3]\nrpy_deg = [180, 0, 0]\n'
                 f'[[waypoints]]\nposition = [0.6, 0.2, 0.3]\nrpy_deg = [180, 0, 0]\n[options]\nelbow = {value}\n')
    if isinstance(expect, str) and expect.startswith("options"):
        with pytest.raises(PathFileError) as info:
            load_path_file(f)
        assert info.value.field == expect
        return
    arm, W, kw = load_path_file(f)
    got = kw["elbow"]
    assert (got == expect) if isinstance(expect, str) else all(np.all(np.asarray(a) == np.asarray(b)) for a, b in zip(got, expect))
    plan(arm, W, **kw)


@settings(max_examples=examples(6), deadline=None)
@given(x=st.floats(0.45, 0.65), y0=st.floats(-0.3, 0.0), z=st.floats(0.05, 0.4), where=st.floats(0.0, 1.0),
       offset=st.tuples(*[st.floats(-0.08, 0.08)] * 3), radius=st.floats(0.03, 0.12), tilt=st.floats(-0.3, 0.3))
def test_random_zones_give_a_clear_trajectory_or_a_refusal(x, y0, z, where, offset, radius, tilt):
    """A ball where the unconstrained elbow passes (moved a little) and a tilted table under
    the line: the plan keeps every 1 kHz sample clear of both, or refuses naming why."""
    arm = iiwa14()
    line = np.stack([_pose([x, y0, z]), _pose([x, y0 + 0.4, z])])
    free = plan(arm, line)
    elbow = body_points(arm, free.trajectory.q)[int(where * (len(free.trajectory.q) - 1)), 1]
    zones = [Sphere(elbow + np.array(offset), radius, name="ball"), Plane([0, 0, -0.02], [tilt, 0, 1], name="table")]
    try:
        p = plan(arm, line, keep_out=zones)
    except InfeasiblePathError as exc:
        assert exc.reason in ("keep-out", "joint limits", "verification"), exc.reason
        assert "keep-out" in str(exc) or exc.reason != "keep-out"
        return
    assert body_clearance(arm, p.trajectory.q, zones, p.body).min() >= 0.0


@pytest.mark.parametrize("ext", ["csv", "npz", "json", "yaml"])
def test_trajectory_files_record_the_zones_and_the_preview_draws_them(tmp_path, ext):
    import json

    from planner import TrajectoryFileError, read_trajectory

    zones = (Plane([0, 0, 0], [0, 0.1, 1], name="table"), Box([0.9, 0.2, 0.3], [0.1, 0.2, 0.3], np.eye(3), name="bin"),
             Cylinder([-0.5, 0.5, 0.4], 0.1, 0.8, name="post"), Sphere([0.9, -0.6, 0.6], 0.05))
    p = plan(iiwa14(), LINE, keep_out=zones, link_radius=(0.07, 0.06))
    p.trajectory.save(tmp_path / f"t.{ext}")
    tr = read_trajectory(tmp_path / f"t.{ext}")
    assert [type(z) for z in tr.keep_out] == [type(z) for z in zones] and [z.name for z in tr.keep_out] == [z.name for z in zones]
    for a, b in zip(tr.keep_out, zones):
        for f in ("point", "normal", "center", "radius", "size", "rotation", "height"):
            assert np.array_equal(getattr(a, f, None), getattr(b, f, None))
    assert (tr.body.upper, tr.body.fore) == (0.07, 0.06)
    vis = SceneRecorder()
    build_scene(vis, tr)
    assert {"/keep_out/0", "/keep_out/3", "/capsules/c1"} <= vis.names
    if ext == "json":
        doc = json.loads((tmp_path / "t.json").read_text())
        doc["keep_out"]["zones"][1]["size"] = [1, -1, 1]
        (tmp_path / "bad.json").write_text(json.dumps(doc))
        with pytest.raises(TrajectoryFileError, match=r"keep_out.zones\[1\].*size must be positive") as info:
            read_trajectory(tmp_path / "bad.json")
        assert info.value.field == "keep_out"


def test_a_trajectory_without_zones_records_none(free, tmp_path):
    from planner import read_trajectory

    free.trajectory.save(tmp_path / "t.csv")
    assert "# keep_out:" not in (tmp_path / "t.csv").read_text()[:5000]
    assert read_trajectory(tmp_path / "t.csv").keep_out == () and read_trajectory(tmp_path / "t.csv").body is None
