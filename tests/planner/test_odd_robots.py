"""Robots of every size and speed, real or absurd: an arm is refused by name when made, or a
short line plans to a trajectory inside its limits, or is refused with the library's typed
error; never a raw exception, a warning, a hang or a MemoryError (tests/odd_arguments.py).
This is how the timing's MemoryError for an acceleration limit far above the jerk's was found."""

import math
from dataclasses import replace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import ArmangleError, InvalidArgumentError, InvalidModelError, iiwa14
from kinematics.arm import RATE_RANGES
from planner import plan

from ..helpers import examples
from ..odd_arguments import outcome

BASE = iiwa14()
Q = np.array([0.1, 0.5, 0.2, -1.2, 0.3, 0.8, 0.1])


def _spanning(lo: float, hi: float):
    """Positive numbers from far below ``lo`` to far above ``hi``, log-uniform, with both
    bounds, their neighbours and float range's ends among them."""
    specials = [lo, hi, math.nextafter(lo, 0.0), math.nextafter(hi, math.inf), 1e-300, 1e300, 5e-324, 1.7e308]
    spread = st.floats(math.log10(lo) - 6, math.log10(hi) + 6).map(lambda e: 10.0**e)
    return st.one_of(st.sampled_from(specials), spread)


_RATES = {key: _spanning(lo, hi) for key, (lo, hi, _unit) in RATE_RANGES.items()}


@st.composite
def _arms(draw):
    """Keyword changes to the iiwa14: some rate limits and link lengths replaced."""
    changes = {}
    for key, values in _RATES.items():
        if draw(st.booleans()):
            changes[key] = draw(values)
    for key in ("d3", "d5", "d7"):
        if draw(st.integers(0, 3)) == 0:
            changes[key] = draw(_spanning(1e-3, 1e3))
    for key in ("d1", "d4"):
        if draw(st.integers(0, 3)) == 0:
            changes[key] = draw(st.sampled_from([-1.0, 1.0])) * draw(_spanning(1e-3, 1e3))
    if draw(st.integers(0, 3)) == 0:  # limits of any width around Q, or shifted by turns
        half = np.array(draw(st.lists(st.floats(1e-3, 4.0), min_size=7, max_size=7)))
        shift = 2 * np.pi * draw(st.integers(-1, 1))
        changes["lower"], changes["upper"] = Q - half + shift, Q + half + shift
    if draw(st.integers(0, 3)) == 0:  # a base or tool offset of any size
        T = np.eye(4)
        T[:3, 3] = np.array(draw(st.lists(st.floats(-2e3, 2e3), min_size=3, max_size=3)))
        changes[draw(st.sampled_from(["base", "tool"]))] = T
    return changes


def _plans_within_limits(arm, speed_scale=1.0) -> None:
    """Plan a short line from FK at Q; an answer must keep every rate within 1% of its limit
    times ``speed_scale``."""
    T0 = arm.fk(Q)
    T1 = T0.copy()
    T1[:3, 3] += [0.0, 0.05, 0.02]
    tr = plan(arm, np.stack([T0, T1]), speed_scale=speed_scale).trajectory
    for k, lim in ((1, arm.max_velocity), (2, arm.max_acceleration), (3, arm.max_jerk)):
        rate = np.abs(np.diff(tr.q, k, axis=0)) / tr.dt**k
        assert np.all(rate <= 1.01 * speed_scale * lim), (k, (rate / lim).max())


@settings(max_examples=examples(25), deadline=None)
@given(changes=_arms(), speed_scale=st.one_of(st.just(1.0), _spanning(1e-6, 1.0)))
def test_an_arm_of_any_size_and_speed_is_refused_by_name_or_plans_within_its_limits(changes, speed_scale):
    try:
        arm = replace(BASE, **changes)
    except InvalidModelError:
        return
    what = outcome(_plans_within_limits, (arm, speed_scale), {})
    assert not what, (changes, speed_scale, what)


def test_the_ranges_ends_are_accepted_and_just_beyond_them_refused():
    for key, (lo, hi, unit) in RATE_RANGES.items():
        for ok in (lo, hi):
            replace(BASE, **{key: ok})
        for bad in (math.nextafter(lo, 0.0), math.nextafter(hi, math.inf)):
            try:
                replace(BASE, **{key: bad})
            except InvalidModelError as exc:
                assert key in str(exc) and unit in str(exc)
            else:
                raise AssertionError((key, bad))


def test_every_end_of_the_rate_ranges_plans_or_is_refused_with_a_typed_error():
    """The corners of the ranges, all three limits at once (27 arms): the fastest plans a
    trajectory of a few samples, the slowest are refused as longer than 600 s."""
    corners = [(lo, None, hi) for lo, hi, _ in RATE_RANGES.values()]
    for v in corners[0]:
        for a in corners[1]:
            for j in corners[2]:
                kw = {k: x for k, x in zip(RATE_RANGES, (v, a, j)) if x is not None}
                arm = replace(BASE, **kw)
                assert not outcome(_plans_within_limits, (arm,), {}), kw
                try:
                    _plans_within_limits(arm)
                except ArmangleError:
                    pass


def test_a_speed_scale_that_takes_a_limit_below_its_range_is_refused_by_name():
    """(1e-300 divided by zero in the timing; 1e-6 of the iiwa14's jerk, 6e-5 rad/s^3, is the
    range where the timing took minutes)"""
    T0 = BASE.fk(Q)
    T1 = T0.copy()
    T1[:3, 3] += [0.0, 0.05, 0.02]
    for scale, key in ((1e-300, "max_velocity"), (1e-6, "max_jerk")):
        try:
            plan(BASE, np.stack([T0, T1]), speed_scale=scale)
        except InvalidArgumentError as exc:
            assert exc.argument == "speed_scale" and key in str(exc), exc
        else:
            raise AssertionError(scale)
