"""Every public callable of planner, each argument replaced by odd values in turn (wrong types,
shapes, dtypes, NaN, infinities, numbers beyond float range, paths that are no paths): the
answer or a typed error of the library, never a raw exception, a warning or a hang
(tests/odd_arguments.py)."""

import contextlib
from pathlib import Path

import meshcat
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import planner as P
import planner.io as IO
import planner.path as PP
import planner.timing as PT
import planner.viz as V
from kinematics import InvalidArgumentError, iiwa14

from ..helpers import examples
from ..odd_arguments import failures, junk, odd_values, one_replaced, slots

ARM = iiwa14()
Q = np.array([0.1, 0.5, 0.2, -1.2, 0.3, 0.8, 0.1])
T, T2 = ARM.fk(Q), ARM.fk(Q + 0.05)
W = np.stack([T, T2])
PATH = P.CartesianPath.from_poses(W)
JP = P.follow_path(ARM, PATH)
TRAJ = P.time_parameterize(ARM, JP)
PLAN = P.plan(ARM, W)
ODD = odd_values(T, W)


class _Window:
    """A meshcat window that drops the commands (build_scene without a server)."""

    def send(self, command):
        pass


def cases(tmp):
    """(name, callable, args, kwargs) of every public callable, files in the folder ``tmp``."""
    out = [
        ("CartesianPath.from_poses", P.CartesianPath.from_poses, (W,), {"translation_step": 0.005, "rotation_step": 0.01,
                                                                       "blend_radius": 0.0, "stop": None, "via": None,
                                                                       "center": None, "spline": False}),
        ("CartesianPath.from_positions_quaternions", P.CartesianPath.from_positions_quaternions,
         (np.array([[0.5, 0, 0.5], [0.5, 0.1, 0.5]]), np.array([[0, 1.0, 0, 0]] * 2)), {}),
        ("CartesianPath.pose_at", PATH.pose_at, (np.array([0.5]),), {}),
        ("CartesianPath.tcp_rate", PATH.tcp_rate, (np.array([0.5]),), {}),
        ("CartesianPath.segment_at", PATH.segment_at, (np.array([0.5]),), {}),
        ("CartesianPath.waypoint_at", PATH.waypoint_at, (0.5,), {}),
        ("CartesianPath.waypoint_of", PATH.waypoint_of, (1,), {}),
        ("CartesianPath.refined", PATH.refined, (np.array([0]), 2), {}),
        ("CartesianPath.with_samples", PATH.with_samples, (np.array([0.51]),), {}),
        ("follow_path", P.follow_path, (ARM, PATH), {"options": None, "q0": Q}),
        ("JointPath.configuration_at", JP.configuration_at, (ARM, 0.5), {}),
        ("JointPath.arm_angle_at", JP.arm_angle_at, (0.5,), {"arm": None}),
        ("JointPath.branch_of", JP.branch_of, (0,), {}),
        ("time_parameterize", P.time_parameterize, (ARM, JP), {"dt": 0.001, "speed_scale": 1.0, "cartesian_speed": None,
                                                               "subdivisions": 1, "max_repairs": 12, "config": None,
                                                               "dwell": None}),
        ("plan", P.plan, (ARM, W), {"translation_step": 0.005, "rotation_step": 0.01, "blend_radius": 0.0, "stop": None,
                                    "via": None, "center": None, "spline": False, "dwell": None, "dt": 0.001,
                                    "speed_scale": 1.0, "cartesian_speed": None, "options": None, "timing": None}),
        ("Trajectory.at", TRAJ.at, (0.01,), {}),
        ("Trajectory.save", TRAJ.save, (tmp / "t.npz",), {}),
        ("Trajectory.to_csv", TRAJ.to_csv, (tmp / "t.csv",), {}),
        ("Trajectory.to_json", TRAJ.to_json, (tmp / "t.json",), {}),
        ("read_trajectory", P.read_trajectory, (tmp / "missing.npz",), {}),
        ("speed_report", PT.speed_report, (TRAJ, PATH, 0.1), {"arm": None}),
        ("tcp_speed", PT.tcp_speed, (PATH, TRAJ.s, 0.001), {}),
        ("arc_around_base", PP.arc_around_base, (), {"span_deg": 161.0, "n_waypoints": 41, "radius": 0.55, "height": 0.45}),
        ("line_over_base", PP.line_over_base, (), {"height": 0.9, "half_length": 0.3}),
        ("save_preview", V.save_preview, (PLAN, tmp / "p.html"), {"arm": None, "title": None}),
        ("build_scene", V.build_scene, (meshcat.Visualizer(window=_Window()), PLAN), {"fps": 30, "arm": None, "visuals": None}),
        ("plot_joints", V.plot_joints, (PLAN, tmp / "j.png"), {}),
        ("plot_feasibility", V.plot_feasibility, (PLAN, tmp / "f.png"), {"n_psi": 36}),
        ("save_plots", V.save_plots, (PLAN, tmp / "plots"), {}),
        ("load_path_file", IO.load_path_file, (tmp / "missing.toml",), {"urdf": None}),
        ("write_arrays", IO.write_arrays, (tmp / "w.npz", TRAJ._arrays()), {"fmt": None}),
        ("read_arrays", IO.read_arrays, (tmp / "missing.npz",), {}),
        ("TimingConfig", P.TimingConfig, (), {}),
        ("QPWeights", P.QPWeights, (), {"smooth": 10.0, "pull": 1e-3}),
    ]
    out += [(f"FollowOptions.{f}", P.FollowOptions, (), {f: getattr(P.FollowOptions(), f)}) for f in P.FollowOptions.__dataclass_fields__]
    out += [(f"TimingConfig.{f}", P.TimingConfig, (), {f: getattr(P.TimingConfig(), f)}) for f in P.TimingConfig.__dataclass_fields__]
    return out


NAMES = [c[0] for c in cases(Path("."))]


@pytest.mark.parametrize("name", NAMES)
def test_every_argument_meets_odd_values_with_a_typed_error(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # (an odd value such as "x" is a file name: written here)
    _, fn, args, kwargs = next(c for c in cases(tmp_path) if c[0] == name)
    found = failures(fn, args, kwargs, ODD)
    assert not found, f"{name}: " + "; ".join(f"argument {a} = {v}: {what}" for a, v, what in found)


@settings(max_examples=examples(60))
@given(st.sampled_from([n for n in NAMES if not n.startswith(("save_", "plot_", "Trajectory.save", "Trajectory.to_", "write_"))]),
       st.data())
def test_random_junk_in_any_argument_gives_a_typed_error(tmp_path_factory, name, data):
    folder = tmp_path_factory.mktemp("odd")
    _, fn, args, kwargs = next(c for c in cases(folder) if c[0] == name)
    if not slots(args, kwargs):
        return  # (TimingConfig() without arguments)
    slot = data.draw(st.sampled_from(slots(args, kwargs)), label="argument")
    with contextlib.chdir(folder):  # (a junk string may be a file name: read there; no writer is drawn, as
        # "/ab" would be written at the root)
        what = one_replaced(fn, args, kwargs, slot, data.draw(junk(), label="value"))
    assert not what, f"{name}, argument {slot}: {what}"


def test_a_sample_s_gives_the_planned_joints_of_that_sample():
    # (a scalar s had failed: the reference of one sample is a str, whose == "x" has no ravel)
    for k in (0, JP.n_samples // 2, JP.n_samples - 1):
        assert np.array_equal(JP.configuration_at(ARM, float(JP.s[k])), JP.q[k])
    assert JP.configuration_at(ARM, 0).shape == (7,)


def test_the_checks_name_the_argument_and_the_problem():
    with pytest.raises(P.PathError, match="intervals must be an integer index"):
        PATH.refined([0.5], 2)  # (had been truncated to interval 0)
    assert PATH.refined([], 2) is PATH  # (no interval to cut, whatever the empty list's dtype)
    with pytest.raises(P.PathError, match="parts must be at most"):
        PATH.refined([0], 10**7)
    with pytest.raises(InvalidArgumentError, match="arm must be an SRSArm, got NoneType"):
        P.follow_path(None, PATH)
    with pytest.raises(InvalidArgumentError, match="joint_path must be a JointPath"):
        P.time_parameterize(ARM, PATH)
    with pytest.raises(InvalidArgumentError, match="preferred_psi must be a finite scalar"):
        P.follow_path(ARM, PATH, preferred_psi=np.array([0.1 + 1j]))  # (the imaginary part had been dropped)
    with pytest.raises(InvalidArgumentError, match=r"cartesian_speed must be a number of m/s in \(0, 1000\]"):
        P.time_parameterize(ARM, JP, cartesian_speed=1e308)
    with pytest.raises(P.OutputFileError, match="path must be a file path"):
        TRAJ.save(None)
    with pytest.raises(P.TrajectoryFileError, match="path must be a file path"):
        P.read_trajectory(None)
