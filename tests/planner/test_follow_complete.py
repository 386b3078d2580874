"""Following from q0 is complete against a dense search (issue 14: "a path is refused only when
the joints really jump"): on random short lines from q0 (generic, and with q2 and q6 within
1e-4..0.05 rad of 0), wherever the test oracle ``tests/dense_search.py`` (exact IK of q0's
branch on a grid of 4096 arm angles at 1 mm, fast steps halved down to 2**-14 of an interval,
and through the path's singular points onto the branches they lead to) finds a continuous
joint path within the limits, ``follow_path(q0=q0)`` follows the line, and its path passes the
checks of a followed path. (Its first deep run on the suites found near-singular line 20, now
followed by the joint grid with its steps bridged; its pass through singular points found
near-singular line 48, now followed by the joint grid across them.)
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from planner import InfeasiblePathError, follow_path

from ..dense_search import dense_search
from ..helpers import DEEP_FACTOR, line_end
from .test_follow_from_q0 import ARM, _check, _line


def _short_line(seed: int):
    """(q0, path): q0 uniform in 80% of the limits, in one case of three with q2 and q6 and in
    one with one of them at +-10^U(-4, -1.3) rad; a line of 3-8 cm and 5-30 degrees, 5 mm / 0.5
    degree samples; None where a sample is out of reach."""
    rng = np.random.default_rng(seed)
    q0 = rng.uniform(0.8 * ARM.lower, 0.8 * ARM.upper)
    near = rng.integers(0, 3)
    joints = [1, 5] if near == 1 else [int(rng.choice([1, 5]))] if near == 2 else []
    q0[joints] = rng.choice([-1.0, 1.0], len(joints)) * 10 ** rng.uniform(-4, -1.3, len(joints))
    path = _line(q0, line_end(ARM, q0, rng, (0.03, 0.08), (5, 30)))
    return (q0, path) if np.all(ARM.ik(path.poses, 0.0, "auto").status == 0) else None


@settings(max_examples=10 * DEEP_FACTOR, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
@example(11)  # refused for a jump (q7 "jumps 5.144 rad"), and the search finds no path either
@example(17)  # the exact sets refused it at sample 1, a continuous path exists: stage 9 follows it
@example(265)  # refused for a jump; the q7 swing near the wrist point at s = 0.011 (stage 10, around it)
@example(338)  # refused for a jump; only through the wrist and shoulder points at s = 0.029, 0.036 (stage 10)
@example(844)  # from near both singularities, only straight through the wrist point at s = 0.0097 (stage 10)
@example(926)  # the same, |sin q2|, |sin q6| 0.0005, 0.001: through the wrist point at s = 0.0091 (stage 10)
def test_a_line_the_dense_search_follows_from_q0_is_followed(seed):
    line = _short_line(seed)
    if line is None:
        return
    q0, path = line
    try:
        jp = follow_path(ARM, path, q0=q0)
    except InfeasiblePathError as exc:
        assert not dense_search(ARM, q0, path), f"refused, but a continuous path exists: {exc}"
        return
    _check(jp, q0)


def test_a_refusal_at_the_last_sample_names_the_last_segment():
    """Refused by the exact sets at the final sample of a two-waypoint line: the segment named
    is the line's (waypoint 0), not one after it."""
    q0, path = _short_line(257)
    with pytest.raises(InfeasiblePathError) as info:
        follow_path(ARM, path, q0=q0)
    exc = info.value
    assert exc.reason == "joint limits" and exc.sample == path.n_samples - 1 and exc.waypoint == 0
    assert f"to sample {exc.sample} (s = 1.0000, on the segment from waypoint 0)" in str(exc)

