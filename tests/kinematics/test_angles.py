"""Angle wrapping keeps to its half-open intervals, up to the last rounding step."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from kinematics.angles import TWO_PI, wrap_angle, wrap_float, wrap_lower, wrap_lower_float

#: Angles one or two rounding steps from the ends of the intervals, and their 2 pi copies
#: (deep profile, seed 20261250: the feasible sets' parity method put a critical arm angle at
#: -pi - 4e-16, where the event method had pi - 4e-16).
EDGES = [np.nextafter(v, t) for k in (-2, -1, 0, 1, 2) for v in (math.pi + k * TWO_PI, -math.pi + k * TWO_PI)
         for t in (-np.inf, np.inf)] + [math.pi, -math.pi]


def _check(x):
    a, b = float(wrap_angle(x)), float(wrap_lower(x))
    assert -math.pi < a <= math.pi and -math.pi <= b < math.pi
    assert a == wrap_float(x) and b == wrap_lower_float(x)
    for y in (a, b):  # the same angle
        assert abs(math.remainder(y - x, TWO_PI)) <= 1e-12 * max(1.0, abs(x))


def test_angles_at_the_ends_stay_inside():
    for x in EDGES:
        _check(float(x))
    assert np.all(np.abs(wrap_angle(np.array(EDGES))) <= math.pi)


@given(st.floats(-1e6, 1e6, allow_nan=False))
def test_every_angle_wraps_into_its_interval(x):
    _check(x)
