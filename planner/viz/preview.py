"""meshcat previews of a plan: the arm drawn from its model, animated in real time; live (a
local meshcat server) or as one self-contained HTML file that opens offline from file://.

Scene (world frame, metres): links as grey cylinders between the chain's frame origins, joint
axes as short orange cylinders, the S-E-W triangle (blue) and the arm plane (translucent
blue), the reference plane through S, W and the reference vector of the sample (translucent
green for z, purple for x), the TCP path as a red line, the elbow's trace as a blue line.
Moving parts are unit primitives placed by affine transforms per animation frame (meshcat
animates transforms only).
"""

from __future__ import annotations

import contextlib
import io
import os
from typing import TYPE_CHECKING

import numpy as np

from kinematics import SRSArm
from kinematics.chain import chain_frames

from ..io.atomic import atomic_path

if TYPE_CHECKING:
    from ..plan import Plan
    from ..timing import Trajectory

__all__ = ["preview", "stop_preview", "save_preview", "build_scene"]

_FPS = 30


def _segment_transform(a, b, radius):
    """Affine map of meshcat's unit cylinder (height 1 along y, centred) onto segment a -> b."""
    d = b - a
    length = np.linalg.norm(d)
    T = np.eye(4)
    if length < 1e-12:
        T[:3, :3] *= 1e-6
        T[:3, 3] = a
        return T
    y = d / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(y[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, y)
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    T[:3, 0], T[:3, 1], T[:3, 2] = x * radius, y * length, z * radius
    T[:3, 3] = 0.5 * (a + b)
    return T


def _triangle_transform(p0, p1, p2):
    """Affine map of the unit triangle (0,0,0), (1,0,0), (0,1,0) onto p0, p1, p2."""
    T = np.eye(4)
    e1, e2 = p1 - p0, p2 - p0
    n = np.cross(e1, e2)
    nn = np.linalg.norm(n)
    T[:3, 0], T[:3, 1] = e1, e2
    T[:3, 2] = n / nn * 1e-3 if nn > 1e-12 else np.array([0, 0, 1e-3])
    T[:3, 3] = p0
    return T


def _frames_world(arm, q):
    """World <- frame i for i = 0..7, shape (..., 8, 4, 4), of joint values q (..., 7)."""
    F = chain_frames(arm, arm.to_chain(q))  # (..., 7, 4, 4) base <- frame i
    base = np.eye(4) if arm.base is None else arm.base
    F = base @ F
    F0 = np.broadcast_to(base, F.shape[:-3] + (1, 4, 4))
    return np.concatenate([F0, F], axis=-3)  # frames 0..7


def _frame_objects(arm, q, reference):
    """Transforms of every moving object for one joint vector q (7,)."""
    F = _frames_world(arm, q)
    o = F[:, :3, 3]
    tcp = F[7] @ (np.eye(4) if arm.tool is None else arm.tool)
    S, E, W = o[1], o[3], o[5]
    objs = {}
    chain = [(0, 1), (1, 3), (3, 4), (4, 5), (5, 7)]
    for i, (a, b) in enumerate(chain):
        objs[f"links/l{i}"] = _segment_transform(o[a], o[b], 0.045)
    objs["links/tool"] = _segment_transform(o[7], tcp[:3, 3], 0.02)
    for i in range(7):
        z = F[i][:3, 2]
        objs[f"axes/a{i}"] = _segment_transform(o[i] - 0.07 * z, o[i] + 0.07 * z, 0.052)
    objs["sew/se"] = _segment_transform(S, E, 0.008)
    objs["sew/ew"] = _segment_transform(E, W, 0.008)
    objs["sew/sw"] = _segment_transform(S, W, 0.008)
    objs["sew/plane"] = _triangle_transform(S, E, W)
    base_R = np.eye(3) if arm.base is None else arm.base[:3, :3]
    V = base_R @ (np.array([1.0, 0, 0]) if reference == "x" else np.array([0, 0, 1.0]))
    objs["reference/plane"] = _triangle_transform(S, W, S + 0.5 * V * max(np.linalg.norm(W - S), 0.3))
    return objs


def _motion_of(plan_or_traj, arm=None):
    """(arm, t, q, reference per sample, tcp path points) of a Plan or of (arm, Trajectory)."""
    if hasattr(plan_or_traj, "trajectory"):
        p = plan_or_traj
        tr = p.trajectory
        k = np.clip(np.searchsorted(p.path.s, tr.s, side="right") - 1, 0, p.path.n_samples - 1)
        return p.arm, tr.t, tr.q, p.path.reference[k], p.cartesian.poses[:, :3, 3]
    tr = plan_or_traj
    tcp = arm.fk(tr.q[:: max(1, len(tr.q) // 2000)])[:, :3, 3]
    return arm, tr.t, tr.q, np.full(len(tr.t), "z"), tcp


def build_scene(vis, plan, fps: int = _FPS, arm=None) -> None:
    """Populate a meshcat Visualizer with the arm, the paths and the real-time animation.

    ``plan`` is a :class:`~planner.plan.Plan`, or a :class:`~planner.trajectory.Trajectory`
    together with ``arm`` (then the reference plane shown is the z plane)."""
    import meshcat.animation as anim_mod
    import meshcat.geometry as g

    arm, t, q, refs, tcp = _motion_of(plan, arm)
    grey = g.MeshLambertMaterial(color=0x9FA6AD)
    orange = g.MeshLambertMaterial(color=0xF08C28)
    blue = g.MeshLambertMaterial(color=0x2B6CD4)
    plane_blue = g.MeshBasicMaterial(color=0x2B6CD4, transparent=True, opacity=0.25)
    tri = g.TriangularMeshGeometry(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]]), np.array([[0, 1, 2]]))
    for i in range(5):
        vis[f"links/l{i}"].set_object(g.Cylinder(1.0, 1.0), grey)
    vis["links/tool"].set_object(g.Cylinder(1.0, 1.0), grey)
    for i in range(7):
        vis[f"axes/a{i}"].set_object(g.Cylinder(1.0, 1.0), orange)
    for name in ("se", "ew", "sw"):
        vis[f"sew/{name}"].set_object(g.Cylinder(1.0, 1.0), blue)
    vis["sew/plane"].set_object(tri, plane_blue)
    vis["reference/plane"].set_object(tri, g.MeshBasicMaterial(color=0x2CA02C, transparent=True, opacity=0.2))
    vis["base"].set_object(g.Cylinder(0.02, 0.12), grey)
    vis["base"].set_transform(np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0.01], [0, 0, 0, 1.0]]))
    vis["paths/tcp"].set_object(g.Line(g.PointsGeometry(tcp.T.astype(np.float32)), g.LineBasicMaterial(color=0xD62728, linewidth=3)))
    step = max(1, len(q) // 2000)
    elbow = arm.sew(q[::step])[:, 1].T.astype(np.float32)
    vis["paths/elbow"].set_object(g.Line(g.PointsGeometry(elbow), g.LineBasicMaterial(color=0x1F77B4, linewidth=2)))
    for name, T in _frame_objects(arm, q[0], refs[0]).items():
        vis[name].set_transform(T)
    animation = anim_mod.Animation(default_framerate=fps)
    duration = float(t[-1] - t[0])
    dt = float(t[1] - t[0]) if len(t) > 1 else 1.0
    n_frames = int(np.floor(duration * fps)) + 1
    idx = np.minimum(np.round(np.arange(n_frames) / fps / dt).astype(int), len(t) - 1)
    for f, i in enumerate(idx):
        with animation.at_frame(vis, f) as frame:
            for name, T in _frame_objects(arm, q[i], refs[i]).items():
                frame[name].set_transform(T)
    vis.set_animation(animation, play=True, repetitions=0)
    # camera: three-js frame (y up); look at the arm from the front-right, about 2.5 m away
    vis["/Cameras/default/rotated/<object>"].set_property("position", [1.8, 1.1, 1.4])
    return vis


_LIVE = {}


def preview(plan: Plan | Trajectory, open_browser: bool = False, arm: SRSArm | None = None) -> str:
    """Show ``plan`` (or a Trajectory with ``arm``) in a live local meshcat viewer; returns its URL.

    The server runs in a child process bound to 127.0.0.1 until :func:`stop_preview` (or the
    end of the interpreter); meshcat 0.3.2's own ``close()`` is broken.
    """
    import meshcat

    with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL
        vis = meshcat.Visualizer()
    build_scene(vis, plan, arm=arm)
    if open_browser:
        vis.open()
    url = vis.url()
    _LIVE[url] = vis
    return url


def stop_preview(url: str | None = None) -> None:
    """Stop the live preview server at ``url`` (all of them when None)."""
    for key in [url] if url is not None else list(_LIVE):
        vis = _LIVE.pop(key, None)
        proc = getattr(getattr(vis, "window", None), "server_proc", None)
        if proc is not None:
            proc.terminate()
            proc.wait(timeout=10)


def save_preview(plan: Plan | Trajectory, path: str | os.PathLike, arm: SRSArm | None = None) -> str:
    """Write a self-contained HTML preview (viewer, scene and animation inlined) to ``path``.

    ``plan`` is a Plan, or a Trajectory with ``arm``. A meshcat server is started on
    127.0.0.1 for the export and stopped again."""
    import meshcat

    with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL
        vis = meshcat.Visualizer()
    try:
        build_scene(vis, plan, arm=arm)
        html = vis.static_html()
    finally:
        proc = getattr(vis.window, "server_proc", None)
        if proc is not None:
            proc.terminate()
            proc.wait(timeout=10)
    with atomic_path(path) as tmp:
        tmp.write_text(html, encoding="utf-8")
    return str(path)
