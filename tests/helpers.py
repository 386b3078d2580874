"""Helpers shared by the tests: angle and pose differences, README code blocks, the CLI in
this process."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

import kinematics
from kinematics.rotations import rotation_angle_between

#: How many times more examples the ``deep`` hypothesis profile runs.
DEEP_FACTOR = 20 if os.environ.get("HYPOTHESIS_PROFILE") == "deep" else 1


def examples(n: int) -> int:
    """``n`` hypothesis examples, times DEEP_FACTOR under the deep profile."""
    return n * DEEP_FACTOR


def angle_diff(a, b):
    """|wrap(a - b)| elementwise, radians."""
    return np.abs(kinematics.wrap_angle(np.asarray(a) - np.asarray(b)))


def pose_error(T1, T2):
    """(translation error metres, rotation error radians), elementwise max over the batch."""
    dp = np.linalg.norm(T1[..., :3, 3] - T2[..., :3, 3], axis=-1)
    dr = rotation_angle_between(T1[..., :3, :3], T2[..., :3, :3])
    return float(np.max(dp)), float(np.max(dr))


def line_end(arm, q0, rng, metres=(0.1, 0.3), degrees=(10, 60)):
    """The far end (4, 4) of a random straight line from fk(q0): ``metres`` (uniform in the
    range) in a random direction and ``degrees`` about a random axis (by default the from-q0
    suites of issue 14)."""
    from kinematics import rotation_about

    T1 = arm.fk(q0)
    d = rng.normal(size=3)
    T1[:3, 3] += d / np.linalg.norm(d) * rng.uniform(*metres)
    ax = rng.normal(size=3)
    T1[:3, :3] = rotation_about(ax / np.linalg.norm(ax), np.deg2rad(rng.uniform(*degrees))) @ T1[:3, :3]
    return T1


def run_readme_block(heading: str, cwd) -> subprocess.CompletedProcess:
    """Run the first ```python block after the README's ``heading`` in a fresh interpreter in ``cwd``."""
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    start = text.index(heading)
    begin = text.index("```python", start) + len("```python")
    code = text[begin: text.index("```", begin)]
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, timeout=300)


def two_waypoint_file(folder, options: str) -> Path:
    """A path file ``p.toml`` in ``folder``: the iiwa14 on a 0.55 m line with a 30 degree turn,
    with the ``[options]`` lines ``options`` (TOML text)."""
    f = Path(folder) / "p.toml"
    f.write_text('[robot]\npreset = "iiwa14"\n[[waypoints]]\nposition = [0.55, -0.3, 0.35]\nquaternion = [0, 1, 0, 0]\n'
                 f'[[waypoints]]\nposition = [0.55, 0.25, 0.35]\nrpy_deg = [180, 0, 30]\n[options]\n{options}\n')
    return f


def cli(*args, cwd=None) -> subprocess.CompletedProcess:
    """Run ``armangle *args`` in this process (``planner.cli.main``, as the console script
    does, with stdout and stderr captured and argparse's exits kept), optionally in ``cwd``:
    the result of a subprocess without an interpreter's start and imports (about 1.5 s each).
    The tests that need a process of their own (signals, the console script itself) start one."""
    import contextlib
    import io

    from planner.cli import main

    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc = main([str(a) for a in args])
            except SystemExit as exc:  # argparse: --help, --version, a usage error
                rc = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        os.chdir(old)
    return subprocess.CompletedProcess(["armangle", *map(str, args)], rc, out.getvalue(), err.getvalue())


class SceneRecorder:
    """A stand-in for a meshcat Visualizer that records the names given objects and transforms."""

    def __init__(self, names=None, path=None):
        from meshcat.path import Path as ScenePath

        self.names, self.path = (set() if names is None else names), ScenePath() if path is None else path

    def __getitem__(self, key):
        return SceneRecorder(self.names, self.path.append(key))

    def set_object(self, *args, **kwargs):
        self.names.add(self.path.lower())

    def set_transform(self, *args, **kwargs):
        pass

    def set_property(self, *args, **kwargs):
        pass

    def set_animation(self, animation, **kwargs):
        self.animation = animation
