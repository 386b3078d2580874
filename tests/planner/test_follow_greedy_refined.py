"""The greedy seed's adaptive sampling, the last stage of follow_path from q0 (issue 14: "subdivide the Cartesian path there and decide
again, so a path is refused only when the joints really jump"): where the greedy follower from
q0 steps too far into a sample, the intervals next to it are cut and it runs again, while the
step shrinks. Two lines of benchmarks/planner.py's from-q0 suites that were refused before
(near-singular line 18: the wrist pair swings 0.65 rad into the first sample; generic line 58),
followed now with samples inserted where the greedy follower needed them."""

import numpy as np
import pytest

from kinematics.numerical import greedy_follow
from planner import follow_path, time_parameterize

from .test_follow_from_q0 import ARM, _check, _line

NEAR_18 = ([2.3108147346213337, 0.01016288168330187, -2.1512904198787677, -1.5672215105714016, -0.39659887500179747,
            -0.0003037482457736616, 2.2527783474894574],
           [[0.23272217052951572, -0.11871610493368656, 0.9652703651171547, 0.6410765886512616],
            [0.8834315588063801, -0.38922989269561825, -0.2608615945996785, 0.2521707836910082],
            [0.4066805530744745, 0.9134585798280794, 0.014295128173893945, 0.9019843772856907], [0, 0, 0, 1]])
GENERIC_58 = ([-1.9244985283883878, 0.5057719142309589, -2.144919466466933, -0.015207979831019847, 0.08725968585289046,
               0.022089961284292636, -0.5640716107527783],
              [[0.17272954341946578, -0.9790609335593479, -0.10772276086325334, -0.1770981932184291],
               [0.9283777857971366, 0.19836590375519775, -0.3142700352655174, -0.27222004848804404],
               [0.3290580369304308, -0.0457236985083493, 0.9432020736439296, 1.1269233877304736], [0, 0, 0, 1]])


@pytest.mark.parametrize("line", [NEAR_18, GENERIC_58], ids=["near-18", "generic-58"])
def test_a_line_the_greedy_follower_steps_too_far_on_is_followed_with_samples_inserted(line):
    q0, T1 = np.array(line[0]), np.array(line[1])
    path = _line(q0, T1)
    g = greedy_follow(ARM, path.poses, q0, max_joint_step=0.2, margin=0.01)
    assert not g.ok and g.stop in ("step", "limits")  # as sampled: a step too far, or out of the limits
    assert g.stop != "step" or (g.step > 0.2 and f"{g.step:.3f} rad" in g.reason)
    jp = follow_path(ARM, path, q0=q0)
    assert jp.found_by == "greedy seed, cut where it stepped too far"
    assert len(jp.s) > path.n_samples and np.all(np.isin(path.s, jp.s))  # samples inserted, the path's kept
    assert np.abs(ARM.fk(jp.q) - jp.cartesian.poses).max() < 1e-9
    _check(jp, q0)
    tr = time_parameterize(ARM, jp)
    assert np.array_equal(tr.q[0], q0) and np.all(ARM.within_limits(tr.q))
