"""The shoulder and wrist singular points of a path (``planner.follow.crossings``), as the joint
grid across them (the last stage from q0) finds them: the batched scan that picks which
intervals and kinds to search finds every point that a search of every interval of the path,
for both kinds, finds (the lines of the completeness property, from generic and near-singular
q0, where such points are common)."""

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from planner.follow.crossings import crossing_between, crossings_on
from planner.follow.options import FollowOptions
from planner.follow.samples import sample_path

from ..helpers import examples
from .test_follow_complete import ARM, _short_line
from .test_follow_from_q0 import _line


def _every_interval(path, use_x, elbow):
    found = []
    for k in range(path.n_samples - 1):
        for joint in (1, 5):
            c = crossing_between(ARM, path, path.s[k], path.s[k + 1], "x" if use_x[k] else "z", joint, elbow)
            if c is not None and path.s[k] < c.s < path.s[k + 1]:
                found.append((k, c))
    return sorted(found, key=lambda kc: kc[1].s)


@settings(max_examples=examples(3), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
@example(844)
def test_the_scan_finds_every_singular_point_of_the_path(seed):
    """(The first 16 samples of the line: the search of every interval takes 25 ms per
    interval, joint and elbow.)"""
    line = _short_line(seed)
    if line is None:
        return
    q0, path = line
    path = _line(q0, path.poses[min(16, path.n_samples - 1)])
    use_x = sample_path(ARM, path, FollowOptions.build(None, q0=q0)).use_x
    for elbow in (-1, 1):
        assert crossings_on(ARM, path, use_x, elbow) == _every_interval(path, use_x, elbow)


def test_a_line_through_the_wrist_point_has_it():
    """Seed 844's line passes the wrist point of q0's elbow in its first interval."""
    q0, path = _short_line(844)
    use_x = sample_path(ARM, path, FollowOptions.build(None, q0=q0)).use_x
    points = crossings_on(ARM, path, use_x, int(ARM.branch(q0)[1]))
    assert [(k, c.joint) for k, c in points][:1] == [(0, 5)] and abs(points[0][1].s - 0.00971) < 1e-5
    assert np.isclose(points[0][1].psi, 3.1404, atol=1e-4)
