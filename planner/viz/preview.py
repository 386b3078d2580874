"""meshcat previews of a plan: the arm drawn from its model, animated in real time; live (a
local meshcat server) or as one self-contained HTML file that opens offline from file://.

Scene (world frame, metres): links as grey cylinders between the chain's frame origins (or a
URDF's own meshes and primitives, :mod:`planner.viz.meshes`), joint
axes as short orange cylinders, the S-E-W triangle (blue) and the arm plane (translucent
blue), the reference plane through S, W and the reference vector of the sample (translucent
green), the TCP path as a red line, the elbow's trace as a blue line; a plan's keep-out
zones (translucent red) and the arm's capsules (translucent green, :mod:`planner.viz.zones`). Moving parts are unit
primitives placed by affine transforms per animation frame (meshcat animates transforms
only). The camera looks at the whole motion from the front right and above, close enough
for it to fill the view; the floor grid lies at the robot base's height. A saved page adds
a title, a Play/Pause button and a time, ψ and branch readout (:mod:`planner.viz.hud`).
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
from dataclasses import dataclass

import numpy as np

from kinematics import InvalidArgumentError, SRSArm
from kinematics.arm import as_arm
from kinematics.chain import chain_frames
from kinematics.urdf_visuals import UrdfVisuals
from kinematics.validation import is_integer

from ..io.atomic import as_file_path, atomic_path
from ..plan import Plan
from ..timing import Trajectory
from .hud import with_hud
from .meshes import add_urdf_visuals, urdf_visual_transforms
from .primitives import segment_transform as _segment_transform
from .primitives import triangle_transform as _triangle_transform
from .static_scene import StaticScene
from .zones import add_capsules, capsule_objects, draw_keep_out

__all__ = ["preview", "stop_preview", "save_preview", "build_scene"]

_FPS = 30
#: The most animation frames per second :func:`build_scene` draws (a 240 Hz screen's; more
#: would only multiply the scene's size).
MAX_FPS = 240
#: meshcat's default camera: vertical field of view, degrees.
_FOV = 75.0
#: Camera distance over the distance at which the motion's bounding sphere just fills the view height.
_FILL = 0.9
#: Direction from the motion's centre to the camera, world frame (front right, above).
_VIEW = np.array([1.8, -1.4, 1.1])
#: The floor plate reaches this far beyond the motion's footprint, metres.
_FLOOR_MARGIN = 0.25


def _frames_world(arm, q):
    """World <- frame i for i = 0..7, shape (..., 8, 4, 4), of joint values q (..., 7)."""
    F = chain_frames(arm, arm.to_chain(q))  # (..., 7, 4, 4) base <- frame i
    base = np.eye(4) if arm.base is None else arm.base
    F = base @ F
    F0 = np.broadcast_to(base, F.shape[:-3] + (1, 4, 4))
    return np.concatenate([F0, F], axis=-3)  # frames 0..7


def _frame_objects(arm, F, reference):
    """Transforms (F, 4, 4) of every moving object, per name, for the arm's world frames
    ``F`` (F, 8, 4, 4) (:func:`_frames_world`) and the samples' references (F,)."""
    o = F[..., :3, 3]
    tcp = F[:, 7] @ (np.eye(4) if arm.tool is None else arm.tool)
    S, E, W = o[:, 1], o[:, 3], o[:, 5]
    objs = {}
    chain = [(0, 1), (1, 3), (3, 4), (4, 5), (5, 7)]
    for i, (a, b) in enumerate(chain):
        objs[f"links/l{i}"] = _segment_transform(o[:, a], o[:, b], 0.045)
    objs["links/tool"] = _segment_transform(o[:, 7], tcp[:, :3, 3], 0.02)
    for i in range(7):
        z = F[:, i, :3, 2]
        objs[f"axes/a{i}"] = _segment_transform(o[:, i] - 0.07 * z, o[:, i] + 0.07 * z, 0.052)
    objs["sew/se"] = _segment_transform(S, E, 0.008)
    objs["sew/ew"] = _segment_transform(E, W, 0.008)
    objs["sew/sw"] = _segment_transform(S, W, 0.008)
    objs["sew/plane"] = _triangle_transform(S, E, W)
    base_R = np.eye(3) if arm.base is None else arm.base[:3, :3]
    V = np.where((np.asarray(reference) == "x")[:, None], base_R @ [1.0, 0, 0], base_R @ [0, 0, 1.0])
    reach = np.maximum(np.linalg.norm(W - S, axis=1), 0.3)[:, None]
    objs["reference/plane"] = _triangle_transform(S, W, S + 0.5 * V * reach)
    return objs


@dataclass(frozen=True)
class _Motion:
    """What a preview shows: the arm, the samples (t (T,), q (T, 7), reference, psi and branch
    (T,); psi NaN and branch "?" where unknown), the TCP path points (P, 3) and a title."""

    arm: SRSArm
    t: np.ndarray
    q: np.ndarray
    refs: np.ndarray
    psi: np.ndarray
    branch: np.ndarray
    tcp: np.ndarray
    title: str
    keep_out: tuple = ()
    body: object = None
    corners: np.ndarray | None = None
    visuals: object = None
    frames_zero: np.ndarray | None = None


def _motion_of(plan_or_traj, arm=None, title=None, visuals=None) -> _Motion:
    """The :class:`_Motion` of a Plan, or of a Trajectory (drawn with ``arm`` or its own);
    ``visuals``: a URDF's :class:`~kinematics.urdf_visuals.UrdfVisuals` to draw instead of
    the built-in links (used only when :attr:`~kinematics.urdf_visuals.UrdfVisuals.complete`)."""
    if title is not None and not isinstance(title, str):
        raise InvalidArgumentError(f"title must be a string, got {type(title).__name__}", argument="title")
    if visuals is not None and not isinstance(visuals, UrdfVisuals):
        raise InvalidArgumentError(f"visuals must be a UrdfVisuals (kinematics.urdf_visuals) or None, got {type(visuals).__name__}",
                                   argument="visuals")
    if arm is not None:
        as_arm(arm)
    if isinstance(plan_or_traj, Plan):
        tr, arm, tcp = plan_or_traj.trajectory, plan_or_traj.arm, plan_or_traj.cartesian.poses[:, :3, 3]
        what = f"{len(plan_or_traj.cartesian.waypoints)} waypoints"
    elif isinstance(plan_or_traj, Trajectory):
        tr = plan_or_traj
        arm = tr.arm if arm is None else arm
        if arm is None:
            raise InvalidArgumentError("this trajectory records no arm: pass arm=", argument="arm")
        tcp = arm.fk(tr.q[:: max(1, len(tr.q) // 2000)])[:, :3, 3]
        what = "trajectory"
    else:
        raise InvalidArgumentError(f"plan must be a Plan or a Trajectory, got {type(plan_or_traj).__name__}", argument="plan")
    n = len(tr.t)
    refs = np.full(n, "z") if tr.reference is None else tr.reference
    psi = np.full(n, np.nan) if tr.psi is None else tr.psi
    branch = np.full(n, "?") if tr.branch is None else tr.branch
    title = title if title is not None else f"{arm.name}: {what}, {tr.duration:.2f} s"
    keep_out = tuple(getattr(plan_or_traj, "keep_out", ()))
    body = getattr(plan_or_traj, "body", None) if keep_out else None
    cart = getattr(plan_or_traj, "cartesian", None)
    blended = cart is not None and cart.n_stretches < len(cart.waypoints) - 1
    corners = cart.waypoints[:, :3, 3].copy() if blended else None  # the commanded polyline, drawn faint
    use = visuals if visuals is not None and visuals.complete else None
    zero = _frames_world(arm, np.zeros(7)) if use is not None else None
    return _Motion(arm, tr.t, tr.q, refs, psi, branch, tcp, title, keep_out, body, corners, use, zero)


def _moving(m: _Motion, idx: np.ndarray) -> dict:
    """Transforms (F, 4, 4) of every moving object at the samples idx (F,), per name (the arm,
    a URDF's visuals instead of its links, its capsules with keep-out zones)."""
    q = m.q[idx]
    frames = _frames_world(m.arm, q)
    objs = _frame_objects(m.arm, frames, m.refs[idx])
    if m.visuals is not None:  # the URDF's own links instead of the grey cylinders
        objs = {k: T for k, T in objs.items() if not k.startswith("links/")}
        objs.update(urdf_visual_transforms(m.visuals, frames, m.frames_zero))
    if m.body is not None:
        objs.update(capsule_objects(m.arm, m.body, q))
    return objs


def _js_quaternions(T: np.ndarray) -> np.ndarray:
    """(F, 4) quaternions (x, y, z, w) of the transforms T (F, 4, 4), as meshcat's animation
    takes them from each matrix (``transformations.quaternion_from_matrix``: the eigenvector
    of the largest eigenvalue of its symmetric K matrix, w >= 0), for all frames at once."""
    M = T[:, :3, :3]
    m = {f"{i}{j}": M[:, i, j] for i in range(3) for j in range(3)}
    K = np.zeros((len(T), 4, 4))
    K[:, 0, 0] = m["00"] - m["11"] - m["22"]
    K[:, 1, 0], K[:, 1, 1] = m["01"] + m["10"], m["11"] - m["00"] - m["22"]
    K[:, 2, 0], K[:, 2, 1], K[:, 2, 2] = m["02"] + m["20"], m["12"] + m["21"], m["22"] - m["00"] - m["11"]
    K[:, 3, 0], K[:, 3, 1], K[:, 3, 2] = m["21"] - m["12"], m["02"] - m["20"], m["10"] - m["01"]
    K[:, 3, 3] = m["00"] + m["11"] + m["22"]
    w, V = np.linalg.eigh(K / 3.0)  # the lower triangle, as numpy's eigh reads it
    q = V[np.arange(len(T)), :, np.argmax(w, axis=1)]  # (x, y, z, w) in K's order
    return np.where(q[:, 3:4] < 0, -q, q)


def _frame_camera(vis, m: _Motion) -> None:
    """Aim the camera at the arm's whole motion (its frame origins and the TCP path) from the
    front right and above, close enough for the motion's bounding sphere to fill the view
    height, and lay a floor under it at the robot base's height.

    meshcat's orbit controls look at the world origin and cannot be re-aimed from Python, so
    the scene (``/meshcat``) and the world axes are shifted to put the motion's centre there.
    meshcat's own 20 m grid is hidden: its lines pass behind the camera, and software WebGL
    (headless Chromium) then drops them, leaving a thin band at the horizon."""
    import meshcat.geometry as g

    q = m.q[:: max(1, len(m.q) // 200)]
    pts = np.concatenate([_frames_world(m.arm, q)[..., :3, 3].reshape(-1, 3), m.tcp])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = 0.5 * (lo + hi)
    radius = max(float(np.max(np.linalg.norm(pts - centre, axis=1))), 0.2)
    distance = _FILL * radius / np.sin(np.deg2rad(_FOV / 2))
    x, y, z = distance * _VIEW / np.linalg.norm(_VIEW)
    vis["/Cameras/default/rotated/<object>"].set_property("position", [float(x), float(z), float(-y)])  # y up
    shift = np.eye(4)
    shift[:3, 3] = -centre
    vis.set_transform(shift)
    vis["/Axes"].set_transform(shift)
    vis["/Grid"].set_property("visible", False)
    floor_z = 0.0 if m.arm.base is None else float(m.arm.base[2, 3])
    size = np.maximum(hi[:2] - lo[:2], 0.2) + 2 * _FLOOR_MARGIN
    plate = np.eye(4)
    plate[:3, 3] = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), floor_z - 0.003]
    vis["floor/plate"].set_object(g.Box([float(size[0]), float(size[1]), 0.006]),
                                  g.MeshLambertMaterial(color=0xC8CDD2, transparent=True, opacity=0.85))
    vis["floor/plate"].set_transform(plate)
    vis["floor/lines"].set_object(g.LineSegments(g.PointsGeometry(_grid_lines(plate[:3, 3], size)),
                                                 g.LineBasicMaterial(color=0x8A939C)))


def _grid_lines(centre, size, spacing: float = 0.1) -> np.ndarray:
    """Segment end points (3, 2 L) of a grid of ``spacing`` metres over a floor of ``size``
    (2,) m centred at ``centre`` (3,), 1 mm above it."""
    ends = []
    for axis in (0, 1):
        half = 0.5 * size[axis]
        other = 0.5 * size[1 - axis]
        for c in np.arange(-np.floor(half / spacing), np.floor(half / spacing) + 1) * spacing:
            a, b = np.zeros(3), np.zeros(3)
            a[axis] = b[axis] = c
            a[1 - axis], b[1 - axis] = -other, other
            ends += [a, b]
    return (np.array(ends) + centre + [0, 0, 0.004]).T.astype(np.float32)


def _frame_indices(m: _Motion, fps: int) -> np.ndarray:
    """The sample shown in each animation frame (F,), frames 1/fps apart."""
    duration = float(m.t[-1] - m.t[0])
    dt = float(m.t[1] - m.t[0]) if len(m.t) > 1 else 1.0
    n_frames = int(np.floor(duration * fps)) + 1
    return np.minimum(np.round(np.arange(n_frames) / fps / dt).astype(int), len(m.t) - 1)


def build_scene(vis, plan, fps: int = _FPS, arm=None, visuals=None) -> None:
    """Populate a meshcat Visualizer with the arm, the paths and the real-time animation,
    the camera framed on the motion.

    ``plan`` is a :class:`~planner.plan.Plan`, or a :class:`~planner.Trajectory` (drawn with
    ``arm``, by default the arm it records; the reference plane shown is the one it records,
    else the z plane). ``visuals``: a URDF's
    :class:`~kinematics.urdf_visuals.UrdfVisuals`, drawn instead of the built-in links when
    every one of its meshes resolved. ``fps``: animation frames per second, an integer in
    [1, 240]."""
    if not all(callable(getattr(vis, name, None)) for name in ("__getitem__", "set_animation")):
        raise InvalidArgumentError(f"vis must be a meshcat.Visualizer (or have its [] and set_animation), got {type(vis).__name__}",
                                   argument="vis")
    if not (is_integer(fps) and 1 <= fps <= MAX_FPS):
        raise InvalidArgumentError(f"fps must be an integer in [1, {MAX_FPS}], got {fps!r:.60}", argument="fps")
    _build(vis, _motion_of(plan, arm, visuals=visuals), int(fps))
    return vis


def _build(vis, m: _Motion, fps: int) -> None:
    """:func:`build_scene` of a :class:`_Motion`."""
    import meshcat.animation as anim_mod
    import meshcat.geometry as g

    grey = g.MeshLambertMaterial(color=0x9FA6AD)
    orange = g.MeshLambertMaterial(color=0xF08C28)
    blue = g.MeshLambertMaterial(color=0x2B6CD4)
    plane_blue = g.MeshBasicMaterial(color=0x2B6CD4, transparent=True, opacity=0.25)
    tri = g.TriangularMeshGeometry(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]]), np.array([[0, 1, 2]]))
    if m.visuals is None:
        for i in range(5):
            vis[f"links/l{i}"].set_object(g.Cylinder(1.0, 1.0), grey)
        vis["links/tool"].set_object(g.Cylinder(1.0, 1.0), grey)
    else:
        add_urdf_visuals(vis, m.visuals)
    for i in range(7):
        vis[f"axes/a{i}"].set_object(g.Cylinder(1.0, 1.0), orange)
    for name in ("se", "ew", "sw"):
        vis[f"sew/{name}"].set_object(g.Cylinder(1.0, 1.0), blue)
    vis["sew/plane"].set_object(tri, plane_blue)
    vis["reference/plane"].set_object(tri, g.MeshBasicMaterial(color=0x2CA02C, transparent=True, opacity=0.2))
    base = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0.01], [0, 0, 0, 1.0]])
    vis["base"].set_object(g.Cylinder(0.02, 0.12), grey)
    vis["base"].set_transform(base if m.arm.base is None else m.arm.base @ base)
    vis["paths/tcp"].set_object(g.Line(g.PointsGeometry(m.tcp.T.astype(np.float32)), g.LineBasicMaterial(color=0xD62728, linewidth=3)))
    if m.corners is not None:
        vis["paths/corners"].set_object(g.Line(g.PointsGeometry(m.corners.T.astype(np.float32)),
                                               g.LineBasicMaterial(color=0xBBBBBB, transparent=True, opacity=0.6)))
    elbow = m.arm.sew(m.q[:: max(1, len(m.q) // 2000)])[:, 1].T.astype(np.float32)
    vis["paths/elbow"].set_object(g.Line(g.PointsGeometry(elbow), g.LineBasicMaterial(color=0x1F77B4, linewidth=2)))
    if m.keep_out:
        draw_keep_out(vis, m.keep_out, 0.5 * (m.tcp.min(axis=0) + m.tcp.max(axis=0)))
        add_capsules(vis, m.arm, m.body)
    idx = _frame_indices(m, fps)
    moving = _moving(m, idx)  # every frame's transforms at once
    for name, T in moving.items():
        vis[name].set_transform(T[0])
    animation = anim_mod.Animation(default_framerate=fps)
    frames = list(range(len(idx)))
    for name, T in moving.items():  # the tracks meshcat's at_frame would write, built in one go
        clip = anim_mod.AnimationClip(fps=fps)
        clip.tracks["position"] = anim_mod.AnimationTrack("position", "vector3", frames, T[:, :3, 3].tolist())
        clip.tracks["quaternion"] = anim_mod.AnimationTrack("quaternion", "quaternion", frames, _js_quaternions(T).tolist())
        animation.clips[vis[name].path] = clip
    vis.set_animation(animation, play=True, repetitions=0)
    _frame_camera(vis, m)


_LIVE = {}


def preview(plan: Plan | Trajectory, open_browser: bool = False, arm: SRSArm | None = None, visuals=None) -> str:
    """Show ``plan`` (or a Trajectory with ``arm``) in a live local meshcat viewer; returns its URL.

    The server runs in a child process bound to 127.0.0.1 until :func:`stop_preview` (or the
    end of the interpreter); meshcat 0.3.2's own ``close()`` is broken.
    """
    import meshcat

    if not isinstance(open_browser, bool):
        raise InvalidArgumentError(f"open_browser must be True or False, got {open_browser!r:.60}", argument="open_browser")
    m = _motion_of(plan, arm, visuals=visuals)  # (checked before a server is started)
    with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL
        vis = meshcat.Visualizer()
    try:
        _build(vis, m, _FPS)
        if open_browser:
            vis.open()
    except BaseException:
        _stop_server(vis)
        raise
    url = vis.url()
    _LIVE[url] = vis
    return url


def stop_preview(url: str | None = None) -> None:
    """Stop the live preview server at ``url`` (all of them when None; an unknown URL: none)."""
    if url is not None and not isinstance(url, str):
        raise InvalidArgumentError(f"url must be a preview's URL (a string) or None, got {type(url).__name__}", argument="url")
    for key in [url] if url is not None else list(_LIVE):
        vis = _LIVE.pop(key, None)
        if vis is not None:
            _stop_server(vis)


def _stop_server(vis) -> None:
    """Stop the meshcat server process of ``vis`` and close its socket and pipes (meshcat
    0.3.2's own ``close()`` is broken)."""
    window = getattr(vis, "window", None)
    socket = getattr(window, "zmq_socket", None)
    if socket is not None:
        socket.close(linger=0)
    proc = getattr(window, "server_proc", None)
    if proc is None:
        return
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    for pipe in (proc.stdout, proc.stderr):
        if pipe is not None:
            pipe.close()


def save_preview(plan: Plan | Trajectory, path: str | os.PathLike, arm: SRSArm | None = None,
                 title: str | None = None, visuals=None) -> str:
    """Write a self-contained HTML preview (viewer, scene and animation inlined) to ``path``.

    ``plan`` is a Plan, or a Trajectory (drawn with ``arm``, by default its own). The page
    shows ``title`` (default: the robot, the number of waypoints and the duration), a
    Play/Pause button and the time, ψ and branch of the frame on screen
    (:mod:`planner.viz.hud`). ``visuals``: as :func:`build_scene`'s. The scene is recorded in
    this process (:class:`~planner.viz.static_scene.StaticScene`): no server is started."""
    import meshcat

    as_file_path(path)
    m = _motion_of(plan, arm, title, visuals)
    vis = meshcat.Visualizer(window=StaticScene())
    _build(vis, m, _FPS)
    page = vis.window.html()
    k = _frame_indices(m, _FPS)
    page = with_hud(page, m.title, _FPS, float(m.t[-1] - m.t[0]), m.psi[k], m.refs[k], m.branch[k])
    with atomic_path(path) as tmp:
        tmp.write_text(page, encoding="utf-8")
    return str(path)
