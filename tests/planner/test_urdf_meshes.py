"""A URDF's own visuals in previews (issue 18): meshes resolved through package roots or
relative paths, primitives, each placed where the URDF's own kinematics puts its link; the
built-in shapes when a mesh does not resolve."""

import numpy as np
import pytest

from kinematics import from_urdf
from kinematics.chain import chain_frames
from kinematics.urdf_visuals import urdf_visuals
from planner import plan
from planner.viz import build_scene
from planner.viz.meshes import urdf_visual_transforms

from ..helpers import SceneRecorder, cli
from ..urdf_writer import IIWA14_URDF

OBJ = "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"


def _urdf_with_visuals(tmp_path, mesh_path):
    text = IIWA14_URDF.replace('<link name="iiwa_link_3"/>', (
        '<link name="iiwa_link_3"><visual><origin xyz="0.01 0.02 0.03" rpy="0.1 0.2 0.3"/>'
        f'<geometry><mesh filename="{mesh_path}" scale="1 2 1"/></geometry>'
        '<material name="orange"><color rgba="1 0.5 0 1"/></material></visual></link>'))
    text = text.replace('<link name="iiwa_link_5"/>', (
        '<link name="iiwa_link_5"><visual><origin xyz="0 0 0.05"/><geometry><box size="0.1 0.08 0.2"/></geometry></visual></link>'))
    text = text.replace('<link name="iiwa_link_0"/>', (
        '<link name="iiwa_link_0"><visual><geometry><cylinder radius="0.1" length="0.05"/></geometry></visual></link>'))
    text = text.replace('<link name="iiwa_link_ee"/>', (
        '<link name="iiwa_link_ee"><visual><geometry><sphere radius="0.02"/></geometry></visual></link>'))
    f = tmp_path / "robot" / "iiwa.urdf"
    f.parent.mkdir(parents=True, exist_ok=True)
    f.write_text(text)
    return f


@pytest.fixture
def package(tmp_path):
    mesh = tmp_path / "pkgs" / "iiwa_description" / "meshes" / "link3.obj"
    mesh.parent.mkdir(parents=True)
    mesh.write_text(OBJ)
    return tmp_path / "pkgs"


def _frames(arm, q):
    base = np.eye(4) if arm.base is None else arm.base
    return np.concatenate([base[None], base @ chain_frames(arm, arm.to_chain(q))])


def test_meshes_resolve_through_package_roots_and_relative_paths(tmp_path, package):
    f = _urdf_with_visuals(tmp_path, "package://iiwa_description/meshes/link3.obj")
    vis = urdf_visuals(f, package_roots=[package])
    assert vis.complete and [v.kind for v in vis.visuals] == ["cylinder", "mesh", "box", "sphere"]
    assert [v.frame for v in vis.visuals] == [0, 3, 5, 7] and vis.visuals[1].color.tolist() == [1, 0.5, 0, 1]
    assert urdf_visuals(f, package_roots=package / "iiwa_description").complete  # the package's own folder
    missing = urdf_visuals(f)
    assert not missing.complete and missing.unresolved == (("iiwa_link_3", "package://iiwa_description/meshes/link3.obj"),)
    (tmp_path / "robot" / "meshes").mkdir()
    (tmp_path / "robot" / "meshes" / "l3.obj").write_text(OBJ)
    assert urdf_visuals(_urdf_with_visuals(tmp_path, "meshes/l3.obj")).complete  # relative to the URDF


def test_each_visual_sits_where_the_urdf_puts_its_link(tmp_path, package):
    import yourdfpy

    f = _urdf_with_visuals(tmp_path, "package://iiwa_description/meshes/link3.obj")
    arm, vis = from_urdf(f), urdf_visuals(f, package_roots=package)
    robot = yourdfpy.URDF.load(str(f), load_meshes=False, build_collision_scene_graph=False)
    rng = np.random.default_rng(3)
    for q in rng.uniform(arm.lower, arm.upper, (5, 7)):
        got = urdf_visual_transforms(vis, _frames(arm, q), _frames(arm, np.zeros(7)))
        robot.update_cfg(q)
        for i, v in enumerate(vis.visuals):
            link = robot.link_map[v.link]
            origin = np.eye(4) if link.visuals[0].origin is None else link.visuals[0].origin
            want = robot.get_transform(v.link) @ origin
            np.testing.assert_allclose(got[f"urdf/v{i}"][:3, 3], want[:3, 3], atol=1e-9)
            if v.kind in ("mesh", "box"):  # the rotation, scaled by the element's size
                np.testing.assert_allclose(got[f"urdf/v{i}"][:3, :3], want[:3, :3] @ np.diag(v.size), atol=1e-9)


def test_the_preview_draws_the_urdf_visuals_or_else_the_built_in_links(tmp_path, package):
    f = _urdf_with_visuals(tmp_path, "package://iiwa_description/meshes/link3.obj")
    arm = from_urdf(f)
    T0 = arm.fk(np.deg2rad([0, 40, 0, -80, 0, 60, 0]))
    T1 = T0.copy()
    T1[1, 3] += 0.1
    p = plan(arm, np.stack([T0, T1]))
    scene = SceneRecorder()
    build_scene(scene, p, visuals=urdf_visuals(f, package_roots=package))
    assert {"/urdf/v0", "/urdf/v1", "/urdf/v2", "/urdf/v3"} <= scene.names and "/links/l0" not in scene.names
    fallback = SceneRecorder()
    build_scene(fallback, p, visuals=urdf_visuals(f))  # the mesh does not resolve: the built-in shapes
    assert "/links/l0" in fallback.names and not any(n.startswith("/urdf") for n in fallback.names)


def test_the_cli_draws_the_urdf_meshes_when_they_resolve(tmp_path, package):
    from planner.io import urdf_visuals_of

    f = _urdf_with_visuals(tmp_path, "package://iiwa_description/meshes/link3.obj")
    arm = from_urdf(f)
    T0 = arm.fk(np.deg2rad([0, 40, 0, -80, 0, 60, 0]))
    rows = "".join(f"[[waypoints]]\nposition = {(T0[:3, 3] + [0, dy, 0]).tolist()}\nquaternion = [0, 1, 0, 0]\n" for dy in (0, 0.1))
    path_file = tmp_path / "robot" / "line.toml"
    path_file.write_text(f'[robot]\nurdf = "iiwa.urdf"\npackage_roots = ["../pkgs"]\n{rows}')
    assert urdf_visuals_of(path_file).complete  # the file's own package roots, relative to it
    path_file.write_text(f'[robot]\nurdf = "iiwa.urdf"\n{rows}')
    assert not urdf_visuals_of(path_file).complete and urdf_visuals_of(path_file, package_roots=[package]).complete

    run = cli

    out = run("plan", str(path_file), "-o", str(tmp_path / "t.csv"), "--html", str(tmp_path / "p.html"))
    assert out.returncode == 0, out.stderr
    assert "1 URDF mesh(es) did not resolve (first: 'package://iiwa_description/meshes/link3.obj'" in out.stderr
    out = run("plan", str(path_file), "-o", str(tmp_path / "t.csv"), "--html", str(tmp_path / "p.html"),
              "--package-root", str(package))
    assert out.returncode == 0 and "did not resolve" not in out.stderr, out.stderr
    out = run("preview", str(tmp_path / "t.csv"), "--urdf", str(f), "--package-root", str(package), "--html", str(tmp_path / "q.html"))
    assert out.returncode == 0 and (tmp_path / "q.html").stat().st_size > 100_000, out.stderr
    other = tmp_path / "other.urdf"
    other.write_text(IIWA14_URDF.replace('xyz="0 0 0.1575"', 'xyz="0 0 0.2"'))
    out = run("preview", str(tmp_path / "t.csv"), "--urdf", str(other), "--html", str(tmp_path / "r.html"))
    assert out.returncode == 2 and "--urdf" in out.stderr and "is not the arm" in out.stderr
