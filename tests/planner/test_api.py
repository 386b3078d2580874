"""The public API of the planner after the redesign: options objects validated once, typed
errors with fields, the README's ten-line example."""

from pathlib import Path

import numpy as np
import pytest

from kinematics import InvalidArgumentError, iiwa14
from planner import (
    CartesianPath,
    FollowOptions,
    InfeasiblePathError,
    QPWeights,
    TimingConfig,
    TimingError,
    follow_path,
    plan,
    time_parameterize,
)
from planner.path import demo_waypoints, line_over_base

from ..helpers import run_readme_block

ARM = iiwa14()
ROOT = Path(__file__).resolve().parents[2]


def test_the_readme_example_runs_unchanged(tmp_path):
    out = run_readme_block("## Ten lines of API", tmp_path)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "trajectory.csv").stat().st_size > 0


@pytest.mark.parametrize("name, value", [
    ("max_psi_step", -0.1), ("max_psi_step", np.nan), ("max_psi_step", "a"), ("joint_margin", -1.0),
    ("max_joint_step", np.nan), ("max_joint_step", 0.0), ("relinearize", 0), ("relinearize", 1.5),
    ("switch_to_x", 0.2), ("branch", (2, 1, 1)), ("q0", "abc"), ("q0", np.zeros((1, 7))), ("weights", 3),
])
def test_bad_follow_options_name_the_option(name, value):
    with pytest.raises(InvalidArgumentError) as info:
        FollowOptions(**{name: value})
    assert info.value.argument == name


def test_unknown_keywords_list_the_valid_options():
    W = demo_waypoints()[:2]
    with pytest.raises(InvalidArgumentError, match=r"unknown option\(s\) speedscale .*max_psi_step") as info:
        plan(ARM, W, speedscale=0.5)
    assert info.value.argument == "speedscale"
    path = CartesianPath.from_poses(W)
    with pytest.raises(InvalidArgumentError, match="unknown option"):
        follow_path(ARM, path, maxpsistep=0.1)


def test_an_options_object_equals_the_same_keywords():
    path = CartesianPath.from_poses(demo_waypoints()[:3])
    opts = FollowOptions(max_psi_step=0.03, joint_margin=0.02, weights=QPWeights(smooth=5.0))
    a = follow_path(ARM, path, opts)
    b = follow_path(ARM, path, max_psi_step=0.03, joint_margin=0.02, weights=QPWeights(smooth=5.0))
    np.testing.assert_array_equal(a.q, b.q)
    c = follow_path(ARM, path, opts, joint_margin=0.01)  # keywords override the object's fields
    assert FollowOptions.build(opts, joint_margin=0.01).joint_margin == 0.01 and c.q.shape == a.q.shape


def test_preferred_psi_of_the_wrong_length_is_a_typed_error():
    with pytest.raises(InvalidArgumentError, match="preferred_psi") as info:
        plan(ARM, demo_waypoints(), preferred_psi=[0.0, 0.1])
    assert info.value.argument == "preferred_psi"


@pytest.mark.parametrize("kw, name", [
    ({"speed_scale": 0}, "speed_scale"), ({"speed_scale": "1"}, "speed_scale"), ({"speed_scale": None}, "speed_scale"),
    ({"dt": -1}, "dt"), ({"dt": None}, "dt"), ({"max_repairs": -1}, "max_repairs"), ({"subdivisions": 0}, "subdivisions"),
    ({"cartesian_speed": -0.1}, "cartesian_speed"), ({"config": {"target_ratio": 0.9}}, "config"),
])
def test_bad_timing_arguments_name_the_argument(kw, name):
    jp = follow_path(ARM, CartesianPath.from_poses(demo_waypoints()[:2]))
    with pytest.raises(InvalidArgumentError) as info:
        time_parameterize(ARM, jp, **kw)
    assert info.value.argument == name


@pytest.mark.parametrize("name, value", [("target_ratio", 1.5), ("max_slowdown", 1.0), ("plateau_rounds", -1),
                                         ("min_grid_intervals", 2), ("velocity_share", np.nan)])
def test_timing_config_is_validated(name, value):
    with pytest.raises(InvalidArgumentError) as info:
        TimingConfig(**{name: value})
    assert info.value.argument == name


def test_a_timing_config_changes_the_timing():
    jp = follow_path(ARM, CartesianPath.from_poses(line_over_base()))
    fast = time_parameterize(ARM, jp)
    gentle = time_parameterize(ARM, jp, config=TimingConfig(velocity_share=0.5))
    assert gentle.duration > fast.duration
    assert np.max(np.abs(np.diff(gentle.q, axis=0)) / gentle.dt / ARM.max_velocity) <= 0.51


def err_path_samples(W):
    return CartesianPath.from_poses(W).s


def test_infeasible_path_error_carries_its_fields():
    W = demo_waypoints()[:2].copy()
    W[1, :3, 3] = [1.5, 0.0, 0.3]  # out of reach
    with pytest.raises(InfeasiblePathError) as info:
        plan(ARM, W)
    err = info.value
    assert err.reason == "unreachable" and err.waypoint == 1 and err.sample == len(err_path_samples(W)) - 1 and err.s == 1.0


def test_timing_error_carries_its_fields():
    from .test_timing import untimeable_joint_path

    jp = untimeable_joint_path()
    with pytest.raises(TimingError) as info:
        time_parameterize(ARM, jp)
    err = info.value
    assert err.kind in ("velocity", "acceleration", "jerk") and 1 <= err.joint <= 7
    assert err.ratio > 1 and err.segment == 0 and 0 <= err.s <= 1
