"""The jerk-limited profile by sequential linear programming and its time law: against
Ruckig's time-optimal jerk-limited motion where the path is a straight joint line, against a
known motion, and in :func:`planner.time_parameterize` (shorter than the filtered law on
short lines, every rate within its limit on the samples, the filter alone on long paths)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from ruckig import InputParameter, Ruckig
from ruckig import Trajectory as RuckigTrajectory

from kinematics import iiwa14
from kinematics.errors import InvalidArgumentError
from kinematics.rotations import rotation_about
from planner import CartesianPath, follow_path, time_parameterize
from planner.path import demo_waypoints
from planner.timing import TimingConfig
from planner.timing.config import RateLimits
from planner.timing.jerk_profile import jerk_profile, jerk_time_law

from ..helpers import examples

ARM = iiwa14()
DT = 1e-3


def _ruckig_seconds(v, a, j) -> float:
    """Ruckig's time-optimal rest-to-rest motion of one coordinate from 0 to 1 (offline)."""
    inp = InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [1.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v], [a], [j]
    traj = RuckigTrajectory(1)
    Ruckig(1).calculate(inp, traj)
    return traj.duration


def _rates(q):
    """Finite-difference velocity, acceleration and jerk (T-k, 7) of samples q every DT."""
    return [np.diff(q, k, axis=0) / DT**k for k in (1, 2, 3)]


@settings(max_examples=examples(12), deadline=None)
@given(seed=st.integers(0, 2**32 - 1), P=st.integers(60, 200))
def test_a_straight_joint_line_is_timed_close_to_ruckigs_optimum(seed, P):
    """On q(s) = s d (every joint moving in proportion) the time-optimal jerk-limited motion
    is Ruckig's 1-DOF one on s under the tightest joint's limits. The profile's samples keep
    every limit (finite differences) and take at most 15% longer than Ruckig at the shares it
    may use (s_ddot is piecewise linear in s on 60-200 intervals: 0.3-13% measured, the most
    on the coarsest grids)."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=7) * rng.uniform(0.2, 2.0)
    lim = RateLimits(rng.uniform(1, 3, 7), rng.uniform(3, 15, 7), rng.uniform(20, 200, 7))
    share = 0.985
    h = np.diff(np.linspace(0.0, 1.0, P))
    q1, zero = np.tile(d, (P, 1)), np.zeros((P, 7))
    cap = np.full(P, np.min((share * lim.v / np.abs(d)) ** 2))
    cap[[0, -1]] = 0.0
    b, a = jerk_profile(h, q1, zero, np.tile(d, (P - 1, 2, 1)), np.zeros((P - 1, 2, 7)), zero[1:], cap, lim, share, share)
    z = jerk_time_law(h, b, a, DT)
    assert z[0] == 0.0 and z[-1] == 1.0 and np.all(np.diff(z) >= 0)
    for rate, limit in zip(_rates(z[:, None] * d), (lim.v, lim.a, lim.j)):
        assert np.max(np.abs(rate) / limit) <= 1.0
    seconds = (len(z) - 1) * DT
    tightest = [float(np.min(x / np.abs(d))) for x in (lim.v, lim.a, lim.j)]
    assert seconds >= _ruckig_seconds(*tightest) - DT  # no faster than the optimum at the full limits
    assert seconds <= 1.15 * _ruckig_seconds(*(share * x for x in tightest)) + 2 * DT


def test_the_time_law_reproduces_ruckigs_s_curve():
    """(b, a) of Ruckig's jerk-limited rest-to-rest motion of s from 0 to 1 at 201 points (its
    first jerk phase longer than the first interval, so the s = c t^3 start is exact there):
    the samples take its time to a sample and follow s(t) to 1e-3 (in the time stretched to
    whole samples)."""
    inp = InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [1.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [2.0], [6.0], [40.0]
    traj = RuckigTrajectory(1)
    Ruckig(1).calculate(inp, traj)
    t = np.linspace(0.0, traj.duration, 20001)
    s, v, acc = np.array([[x[0] for x in traj.at_time(ti)] for ti in t.tolist()]).T
    grid = np.linspace(0.0, 1.0, 201)
    b, a = np.interp(grid, s, v * v), np.interp(grid, s, acc)
    b[[0, -1]], a[[0, -1]] = 0.0, 0.0
    z = jerk_time_law(np.diff(grid), b, a, DT)
    seconds = (len(z) - 1) * DT
    assert abs(seconds - traj.duration) <= DT
    exact = np.interp(np.arange(len(z)) * DT * traj.duration / seconds, t, s)
    assert np.max(np.abs(z - exact)) < 1e-3


def _short_lines(n, seed=2026):
    """n seeded random short straight lines of the timing benchmark (0.1-0.3 m, 10-60 deg)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q0 = rng.uniform(0.8 * ARM.lower, 0.8 * ARM.upper)
        T0 = ARM.fk(q0)
        d, ax = rng.normal(size=3), rng.normal(size=3)
        T1 = T0.copy()
        T1[:3, 3] += d / np.linalg.norm(d) * rng.uniform(0.1, 0.3)
        T1[:3, :3] = rotation_about(ax / np.linalg.norm(ax), np.deg2rad(rng.uniform(10, 60))) @ T0[:3, :3]
        try:
            out.append(follow_path(ARM, CartesianPath.from_poses(np.stack([T0, T1]))))
        except Exception:  # an unreachable line: the suite is of timings
            continue
    return out


def test_short_lines_are_faster_than_the_filtered_law_and_keep_every_limit():
    """Eight lines of the benchmark suite: the default timing (the jerk-limited profile where
    it is faster) is at least 5% shorter than the filtered law alone in the median and never
    longer than 1.02x it, and every rate of its samples is within the limits."""
    ratios = []
    for jp in _short_lines(8):
        tr = time_parameterize(ARM, jp)
        filtered = time_parameterize(ARM, jp, config=TimingConfig(jerk_profile_points=0))
        ratios.append(tr.duration / filtered.duration)
        for rate, limit in zip(_rates(tr.q), (ARM.max_velocity, ARM.max_acceleration, ARM.max_jerk)):
            assert np.max(np.abs(rate) / limit) <= 1.0
    assert np.median(ratios) <= 0.95 and max(ratios) <= 1.02


def test_a_path_beyond_the_budget_keeps_the_filtered_law_and_runs_are_identical():
    """A path of more grid points than ``jerk_profile_points`` is timed by the filter alone
    (the same samples as with the profile switched off); timing is deterministic."""
    jp = follow_path(ARM, CartesianPath.from_poses(demo_waypoints()))
    small = TimingConfig(jerk_profile_points=100)
    assert np.array_equal(time_parameterize(ARM, jp, config=small).q,
                          time_parameterize(ARM, jp, config=TimingConfig(jerk_profile_points=0)).q)
    first, again = time_parameterize(ARM, jp), time_parameterize(ARM, jp)
    assert np.array_equal(first.q, again.q)
    assert first.duration < time_parameterize(ARM, jp, config=small).duration


@pytest.mark.parametrize("field,value", [("jerk_profile_points", -1), ("jerk_profile_points", 1.5),
                                         ("jerk_profile_share", 0.0), ("jerk_profile_share", 1.2)])
def test_bad_profile_options_are_named(field, value):
    with pytest.raises(InvalidArgumentError, match=field):
        TimingConfig(**{field: value})
