"""``FollowOptions.min_sine``: the corridor keeps the shoulder and wrist away from their
singularities where the path allows, and passes through where it must."""

import numpy as np
import pytest

from kinematics import InvalidArgumentError, iiwa14
from planner import CartesianPath, FollowOptions, PathFileError, follow_path, plan, time_parameterize
from planner.io import load_path_file

from ..helpers import cli, two_waypoint_file


def _line(arm, q0, end):
    """A straight line from FK(q0) to ``end`` at 5 mm / 0.5 degrees (the from-q0 suites' sampling)."""
    return CartesianPath.from_poses(np.stack([arm.fk(q0), np.array(end)]), translation_step=0.005,
                                    rotation_step=np.deg2rad(0.5))


def _sines(arm, q):
    return np.abs(np.sin(arm.to_chain(q)[:, [1, 5]])).min()


#: Generic line 4 of the from-q0 suite of ``benchmarks/planner.py``: q0 has |sin q2|, |sin q6|
#: >= 0.268, and holding its arm angle takes the wrist to |sin q6| = 0.08.
Q0_AWAY = np.array([-0.16180650021770093, 0.2712661138457191, 2.3640305109202404, 1.3299500512854177, -1.688539001655482,
                    1.3185948457231145, -1.4504828305958968])
END_AWAY = [[-0.34600085902861166, 0.04400254980972384, 0.9372017825216219, 0.3940619669105031],
            [-0.7418820424017294, 0.5986710898048848, -0.30199993608222864, -0.35240724792651784],
            [-0.5743643797392917, -0.7997854098707193, -0.17449600982436342, 0.7999778685471844], [0.0, 0.0, 0.0, 1.0]]
#: Generic line 0: q0 itself has |sin q6| = 0.16.
Q0_INSIDE = np.array([1.5712756419917873, -0.46597219192605177, 0.9624634063269473, 1.206769636871958, 0.6708758498626266,
                      0.16206666827939853, 1.2819052106964324])
END_INSIDE = [[-0.15037210885601837, 0.3198092715431169, 0.9354732805982512, 0.47877795147099955],
              [-0.8140783192229972, 0.4968386377445115, -0.30071225152167935, -0.35907827003112996],
              [-0.5609498364820632, -0.8067672513676041, 0.18563912053095805, 0.6340811728290889], [0.0, 0.0, 0.0, 1.0]]


def test_the_corridor_keeps_the_wrist_away_from_its_singularity_where_the_path_allows():
    arm = iiwa14()
    path = _line(arm, Q0_AWAY, END_AWAY)
    near = follow_path(arm, path, q0=Q0_AWAY)
    assert _sines(arm, near.q) < 0.1  # the default holds q0's arm angle, through the neighbourhood
    away = follow_path(arm, path, q0=Q0_AWAY, min_sine=0.25)
    assert _sines(arm, away.q) >= 0.25 - 1e-9
    np.testing.assert_array_equal(away.q[0], Q0_AWAY)
    fk = arm.fk(away.q)
    assert np.abs(fk[:, :3, 3] - away.poses[:, :3, 3]).max() < 1e-9
    assert np.abs(np.diff(away.q, axis=0)).max() <= 0.2
    assert time_parameterize(arm, away).duration > 0


def test_where_the_start_is_inside_a_neighbourhood_the_path_passes_through_it():
    arm = iiwa14()
    path = _line(arm, Q0_INSIDE, END_INSIDE)
    plain = follow_path(arm, path, q0=Q0_INSIDE)
    kept = follow_path(arm, path, q0=Q0_INSIDE, min_sine=0.25)
    assert _sines(arm, kept.q) < 0.25
    np.testing.assert_array_equal(kept.q, plain.q)  # no branch can keep away: the full corridor's path


def test_a_free_start_stays_as_far_as_asked_where_it_can_and_else_plans_as_without():
    """Free, the line keeps |sin| >= 0.952; asked for 0.98 it keeps that; 0.99 no branch
    keeps all along, and the path is the one planned without the option."""
    arm = iiwa14()
    path = _line(arm, Q0_AWAY, END_AWAY)
    free = follow_path(arm, path)
    assert _sines(arm, free.q) < 0.98
    assert _sines(arm, follow_path(arm, path, min_sine=0.98).q) >= 0.98 - 1e-9
    np.testing.assert_array_equal(follow_path(arm, path, min_sine=0.99).q, free.q)


@pytest.mark.parametrize("bad", [-0.1, 1.0, float("nan"), "0.2", None])
def test_bad_min_sine_is_refused_by_name(bad):
    with pytest.raises(InvalidArgumentError, match="min_sine"):
        FollowOptions(min_sine=bad)


def test_a_path_file_asks_for_it_and_a_bad_value_is_one_line_naming_it(tmp_path):
    f = two_waypoint_file(tmp_path, "min_sine = 0.98")
    arm, W, kw = load_path_file(f)
    assert kw["min_sine"] == 0.98
    assert _sines(arm, plan(arm, W, **kw).path.q) >= 0.98 - 1e-9
    assert _sines(arm, plan(arm, W, **{**kw, "min_sine": 0.0}).path.q) < 0.98  # (the default: 0.948)
    two_waypoint_file(tmp_path, "min_sine = 1.5")
    with pytest.raises(PathFileError) as info:
        load_path_file(f)
    assert info.value.field == "options.min_sine"
    out = cli("plan", f, "-o", tmp_path / "t.csv")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert out.stderr.strip().splitlines() == [f"armangle plan: {f}: options.min_sine must be in [0, 1), got 1.5"]
