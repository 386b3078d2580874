"""Writing a preview of a long trajectory: the 44 s weld seam of ``examples/weld_seam.toml``
(1320 animation frames at 30 fps).

Prints the time of ``save_preview`` and of its animation step, against meshcat's own way of
building the same animation in the same run (``Animation.at_frame`` and one
``set_transform`` per object and frame, which computes each quaternion by an eigen-solve), on
the same transforms; the quaternions agree to the bit. And the page's export: the scene
recorded in this process (``planner.viz.static_scene``) against meshcat's own
``static_html`` (a server process started, sent the scene and asked for the page), on the same
scene; both pages carry the same commands but for the objects' random UUIDs.

Run: python benchmarks/preview.py
"""

from __future__ import annotations

import importlib
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

# benchmarks/planner.py is named like the package: keep this folder off the import path
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]

from planner import plan  # noqa: E402
from planner.io import load_path_file  # noqa: E402
from planner.viz import save_preview  # noqa: E402

pv = importlib.import_module("planner.viz.preview")  # the module (planner.viz.preview is also a function's name)


def _meshcat_way(moving: dict) -> float:
    """Seconds to build the animation frame by frame with meshcat's own calls."""
    import meshcat.animation as anim_mod
    from meshcat.path import Path as ScenePath

    class _Vis:  # the path-only stand-in at_frame needs
        path = ScenePath()

    t = time.perf_counter()
    animation = anim_mod.Animation(default_framerate=30)
    n = len(next(iter(moving.values())))
    for f in range(n):
        with animation.at_frame(_Vis(), f) as frame:
            for name, T in moving.items():
                frame[name].set_transform(T[f])
    return time.perf_counter() - t


def _vectorised_way(moving: dict) -> float:
    """Seconds to build the same tracks as ``planner.viz.preview`` does."""
    t = time.perf_counter()
    for T in moving.values():
        T[:, :3, 3].tolist()
        pv._js_quaternions(T).tolist()
    return time.perf_counter() - t


def _export_ways(m) -> None:
    """Build the scene of ``m`` and export the page both ways; print the times."""
    import contextlib
    import io

    import meshcat

    from planner.viz.static_scene import StaticScene

    t = time.perf_counter()
    vis = meshcat.Visualizer(window=StaticScene())
    pv._build(vis, m, 30)
    ours = vis.window.html()
    t_ours = time.perf_counter() - t
    t = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        vis = meshcat.Visualizer()
    try:
        pv._build(vis, m, 30)
        theirs = vis.static_html()
    finally:
        pv._stop_server(vis)
    t_theirs = time.perf_counter() - t
    count = ours.count("handle_command_bytearray")
    assert count == theirs.count("handle_command_bytearray"), "the two pages carry different scenes"
    print(f"  scene and page ({count - 1} commands): recorded here {t_ours:.3f} s, through meshcat's server "
          f"{t_theirs:.3f} s -> {t_theirs / t_ours:.1f}x faster")


def main():
    arm, W, kw = load_path_file(Path(__file__).resolve().parents[1] / "examples" / "weld_seam.toml")
    p = plan(arm, W, **kw)
    m = pv._motion_of(p)
    idx = pv._frame_indices(m, 30)
    t = time.perf_counter()
    moving = pv._moving(m, idx)
    t_moving = time.perf_counter() - t
    print(f"preview of the weld seam: {p.trajectory.duration:.1f} s, {len(idx)} frames, {len(moving)} moving objects")
    print(f"  transforms of every frame (vectorised): {t_moving:.3f} s")
    fast, slow = _vectorised_way(moving), _meshcat_way(moving)
    print(f"  animation tracks: {fast:.3f} s, meshcat's at_frame loop {slow:.3f} s -> {slow / fast:.1f}x faster")
    _export_ways(m)
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        save_preview(p, Path(d) / "seam.html")
        print(f"  save_preview in all: {time.perf_counter() - t:.2f} s")
    from meshcat.animation import js_quaternion

    np.testing.assert_array_equal(pv._js_quaternions(moving["sew/se"][:5]), [js_quaternion(T) for T in moving["sew/se"][:5]])


if __name__ == "__main__":
    main()
