"""The jerk filter of a time law: centred moving averages, one width per piece, joined in cruises."""

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from planner.timing.jerk_filter import centred_average, cruises, filter_segment, piece_width

from ..helpers import examples

DT = 0.001


def _trapezoid(a1, cruise, a2, v):
    """Unfiltered samples of a one-joint motion 0 -> 1 (q = s): accelerate at a1 to speed v,
    cruise for ``cruise`` seconds, brake at a2; stretched to whole samples. Returns s0, the
    path acceleration u and the cruise flags, like the timing's unfiltered time law."""
    t1, t3 = v / a1, v / a2
    d1, d3 = 0.5 * v * t1, 0.5 * v * t3
    d2 = v * cruise
    scale = d1 + d2 + d3  # normalise the distance to 1
    total = t1 + cruise + t3
    n = int(np.ceil(total / DT))
    t = np.arange(n + 1) * (total / n)
    s = np.where(t < t1, 0.5 * a1 * t**2, np.where(t < t1 + cruise, d1 + v * (t - t1), d1 + d2 + v * (t - t1 - cruise) - 0.5 * a2 * (t - t1 - cruise) ** 2))
    u = np.where(t < t1, a1, np.where(t < t1 + cruise, 0.0, -a2))
    s, u = s / scale, u / scale
    s[-1] = 1.0
    flat = (t >= t1) & (t < t1 + cruise)
    return s, u, flat


def test_centred_average_keeps_a_line():
    line = 0.3 + 0.01 * np.arange(50)
    assert np.allclose(centred_average(line, 7), line[7:-7], atol=1e-15)


def test_cruises_are_the_long_runs():
    flat = np.array([0, 1, 1, 0, 1, 1, 1, 1, 0, 1], dtype=bool)
    assert cruises(flat, 3).tolist() == [[4, 7]]
    assert cruises(flat, 1).tolist() == [[1, 2], [4, 7], [9, 9]]


def test_piece_width_covers_a_step_from_rest():
    acc = np.full((200, 1), 2.0)
    budget = np.array([0.01])  # per sample
    n = piece_width(acc, 61, budget, rest_before=True, rest_after=False)
    assert n % 2 == 1 and 2.0 / 0.01 <= n <= 203
    assert piece_width(np.zeros((50, 1)), 11, budget, True, True) == 11
    # the growth is bounded (beyond it the timing slows the motion down instead)
    assert piece_width(acc, 11, budget, True, False) == 45


@settings(max_examples=examples(40), deadline=None)
@given(
    a1=st.floats(0.5, 6.0), a2=st.floats(0.5, 6.0), cruise=st.floats(0.0, 0.6), v=st.floats(0.3, 1.5),
    jerk=st.floats(10.0, 80.0),
)
# a cruise one sample shorter than the width between its ramps (the deep profile, seed 20261296:
# the filtered jerk was 50.0 against 46.25)
@example(a1=1.90625, a2=1.890625, cruise=0.30078125, v=0.3, jerk=46.25)
def test_filtered_law_keeps_rest_ends_and_the_jerk_limit(a1, a2, cruise, v, jerk):
    s0, u, flat = _trapezoid(a1, cruise, a2, v)
    acc = u[:, None]  # one joint with q = s: the joint acceleration is the path acceleration
    budget = np.array([jerk * DT])
    # the timing's shortest width: the largest step of the acceleration from rest
    n_min = np.full(len(s0), int(np.ceil(np.max(np.abs(u)) / budget[0])) | 1)
    z, used, short = filter_segment(s0, acc, flat, n_min, budget)
    # at rest at both ends, from 0 to 1, never going back
    assert z[0] == 0.0 and z[-1] == 1.0
    assert np.all(np.diff(z) >= -1e-15)
    # starting and ending with zero velocity and acceleration: the first and last steps are
    # those of a motion whose jerk is within the limit from rest
    assert (z[1] - z[0]) / DT <= jerk * DT**2 / 2 * 1.01 and (z[-1] - z[-2]) / DT <= jerk * DT**2 / 2 * 1.01
    # lasts the unfiltered time plus half the widths of the first and last piece
    assert len(z) == len(s0) + (used[0] - 1) // 2 + (used[-1] - 1) // 2
    # the jerk of the filtered law: its acceleration ramps at most by the budget per sample
    # (1% for the stretch to whole samples), with the acceleration never above its largest
    acc_f = np.diff(z, 2) / DT**2
    jerk_f = np.diff(z, 3) / DT**3
    assert np.max(np.abs(acc_f)) <= np.max(np.abs(u)) * (1 + 1e-6) + 1e-9
    assert np.max(np.abs(jerk_f)) <= jerk * 1.01


def test_two_pieces_get_their_own_widths_and_the_segment_pays_half_of_each():
    """Gentle acceleration, a long cruise, hard braking: the first piece keeps a short filter,
    the second a long one, and the duration grows by half of each (not by the longer)."""
    s0, u, flat = _trapezoid(1.0, 0.5, 5.0, 1.0)
    budget = np.array([40.0 * DT])
    z, used, short = filter_segment(s0, u[:, None], flat, np.full(len(s0), 31), budget)
    assert not short
    first, last = int(used[0]), int(used[-1])
    assert last > 2 * first
    assert len(z) == len(s0) + (first - 1) // 2 + (last - 1) // 2
    # in the middle of the cruise the filtered law is the unfiltered one, shifted by the first half width
    mid = int(np.flatnonzero(flat).mean())
    assert abs(z[mid + (first - 1) // 2] - s0[mid]) < 1e-12


def test_a_cruise_too_short_is_reported_and_the_pieces_merge():
    s0, u, flat = _trapezoid(2.0, 0.03, 2.0, 0.5)
    budget = np.array([200.0 * DT])
    n_min = int(np.ceil(np.max(np.abs(u)) / budget[0])) | 1
    z, used, short = filter_segment(s0, u[:, None], flat, np.full(len(s0), n_min), budget)
    assert short and short[0][1] > int(flat.sum())
    assert len(set(used.tolist())) == 1  # one piece
    assert np.max(np.abs(np.diff(z, 3) / DT**3)) <= 200.0 * 1.01


def test_a_long_slow_law_keeps_its_acceleration_to_rounding():
    """a1 = a2 = 0.5, v = 1.5: 6000 samples, where the running sums of the moving average
    reach ~6000 and their difference lost 1.2 ppm of the acceleration in float64."""
    s0, u, flat = _trapezoid(0.5, 0.0, 0.5, 1.5)
    budget = np.array([45.0 * DT])
    n_min = np.full(len(s0), int(np.ceil(np.max(np.abs(u)) / budget[0])) | 1)
    z, _, _ = filter_segment(s0, u[:, None], flat, n_min, budget)
    assert np.max(np.abs(np.diff(z, 2) / DT**2)) <= np.max(np.abs(u)) * (1 + 1e-8)
