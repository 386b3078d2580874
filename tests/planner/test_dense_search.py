"""The test oracle ``tests/dense_search.py`` itself: its singular points agree with where the
planner passes one, and its pass through a singular point (a change of branch mid-path) is
what finds a path that no single branch follows."""

import numpy as np

from kinematics.angles import wrap_angle
from planner import follow_path

from ..dense_search import CELLS, _reference, _Segments, dense_search, singular_points
from .test_follow_from_q0 import ARM, _check, _line

# The start of generic line 58 of benchmarks/planner.py's from-q0 suite: q0 near the wrist
# singularity (q6 = 0.022), the wrist singular point 0.53 mm along, which the planner passes.
Q0 = np.array([-1.9244985283883878, 0.5057719142309589, -2.144919466466933, -0.015207979831019847,
               0.08725968585289046, 0.022089961284292636, -0.5640716107527783])
T_LINE = np.array([[0.17272954341946578, -0.9790609335593479, -0.10772276086325334, -0.1770981932184291],
                   [0.9283777857971366, 0.19836590375519775, -0.3142700352655174, -0.27222004848804404],
                   [0.3290580369304308, -0.0457236985083493, 0.9432020736439296, 1.1269233877304736],
                   [0.0, 0.0, 0.0, 1.0]])
T_START = np.array([[-0.16449476664912013, -0.9685143579803498, -0.18687271103872394, -0.16664435757018717],
                    [0.9060052878324415, -0.07344876756481357, -0.41684493155472646, -0.40875632484870095],
                    [0.38999473094479886, -0.237876474097631, 0.8895610675530787, 1.1845571016030283],
                    [0.0, 0.0, 0.0, 1.0]])


def test_the_singular_point_is_where_the_planner_passes_it():
    path = _line(Q0, T_LINE)
    jp = follow_path(ARM, path, q0=Q0)
    k = int(np.argmin(np.abs(ARM.to_chain(jp.q)[:, 5])))
    assert abs(ARM.to_chain(jp.q)[k, 5]) < 1e-9  # (the planner's sample at the point)
    ref = _reference(ARM, path.poses)
    seg = _Segments(ARM, path, ARM.branch(Q0), ref, 0.01, 0.2, ())
    psi = float(ARM.arm_angle(Q0, ref)) + np.arange(CELLS) * (2 * np.pi / CELLS)
    wrist = [p for p in singular_points(seg, psi) if p[2] == 5]
    assert len(wrist) == 1
    s, psi_star, _ = wrist[0]
    assert abs(s - jp.s[k]) < 1e-9 and abs(wrap_angle(psi_star - ARM.arm_angle(jp.q[k], ref))) < 1e-7


def test_a_path_only_a_change_of_branch_follows_is_found_through_the_singular_point():
    """The line's first 2 cm: with the arm angle free to move 0.6 rad a sample, no path of q0's
    branch follows it, one through the wrist singular point does (and so does the planner)."""
    path = _line(Q0, T_START)
    assert not dense_search(ARM, Q0, path, max_psi_step=0.6, through=False)
    assert dense_search(ARM, Q0, path, max_psi_step=0.6)
    _check(follow_path(ARM, path, q0=Q0), Q0)
