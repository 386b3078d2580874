"""Property test of the one-call plan on random short paths: either a typed error, or a
trajectory that keeps every promise (limits, rates, path, rest)."""

import os

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import iiwa14, wrap_angle
from kinematics.rotations import rotation_about
from planner import InfeasiblePathError, TimingError, plan

from ..helpers import examples

ARM = iiwa14()


# PLAN_EXAMPLES=300 python -m pytest tests/test_plan_properties.py runs a longer search
@settings(max_examples=examples(int(os.environ.get("PLAN_EXAMPLES", "12"))), deadline=None)
@given(
    q=st.lists(st.floats(-0.85, 0.85), min_size=7, max_size=7),
    d=st.lists(st.floats(-1, 1), min_size=3, max_size=3),
    length=st.floats(0.05, 0.3),
    axis=st.lists(st.floats(-1, 1), min_size=3, max_size=3),
    angle=st.floats(0.0, 1.0),
)
def test_random_short_paths(q, d, length, axis, angle):
    q = np.array(q) * ARM.upper
    T0 = ARM.fk(q)
    d, axis = np.array(d), np.array(axis)
    if np.linalg.norm(d) < 1e-3 or np.linalg.norm(axis) < 1e-3:
        return
    T1 = T0.copy()
    T1[:3, 3] += length * d / np.linalg.norm(d)
    T1[:3, :3] = rotation_about(axis / np.linalg.norm(axis), angle) @ T0[:3, :3]
    try:
        p = plan(ARM, np.stack([T0, T1]), translation_step=0.01, rotation_step=np.deg2rad(1))
    except InfeasiblePathError as exc:
        assert exc.reason in ("unreachable", "joint limits", "verification")
        return
    except TimingError as exc:
        # e.g. a path that starts exactly at a shoulder and wrist singularity (q2 = q6 = 0):
        # the wrist must turn infinitely fast as it leaves; a typed error, never a bad trajectory
        assert "rate limits" in str(exc)
        return
    tr = p.trajectory
    assert np.all(ARM.within_limits(tr.q)) and np.all(ARM.within_limits(p.path.q))
    for k, lim in ((1, ARM.max_velocity), (2, ARM.max_acceleration), (3, ARM.max_jerk)):
        assert np.all(np.abs(np.diff(tr.q, k, axis=0)) / tr.dt**k <= 1.01 * lim)
    fk = ARM.fk(tr.q)
    assert np.abs(fk[:, :3, 3] - p.cartesian.pose_at(tr.s)[:, :3, 3]).max() < 1e-4
    np.testing.assert_allclose(fk[[0, -1]], p.cartesian.poses[[0, -1]], atol=1e-9)
    # one branch along the path; at an exactly singular sample (theta = 0) its sign is undefined
    defined = np.abs(np.sin(ARM.to_chain(p.path.q)[:, [1, 3, 5]])) > 1e-9
    assert np.all((ARM.branch(p.path.q) == p.path.branch) | ~defined)
    assert np.abs(wrap_angle(np.diff(p.path.q, axis=0))).max() <= 0.2
