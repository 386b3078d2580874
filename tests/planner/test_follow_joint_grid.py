"""Lines from q0 that only the joint grid follows (:mod:`planner.follow.joint_grid`: the arm
angle chosen by dynamic programming over exact IK on a grid, every joint's step bounded).

They are from the from-q0 suites of ``benchmarks/planner.py`` (near-singular line 28, q2 = 0
line 8, q6 = 0 line 29), which every other stage refused with a jump, with any of the other
settings tried (README, issue 14), and which the greedy numerical follower does not follow.
Near-singular line 26 (q2 = -1e-4, q6 = -0.004) starts so close to a singular arm angle that one
0.01 rad grid cell moves a joint by radians: only the grid's finer points around the start's
arm angle (``FINE_PARTS``, ``FINE_HALF_WIDTH``) follow it."""

import numpy as np
import pytest

from kinematics.numerical import greedy_follow
from planner import follow_path, time_parameterize

from .test_follow_from_q0 import ARM, _check, _line

LINES = {
    "near-singular": (
        [-1.6232008322982936, 0.0005238897940425804, 1.554955486315429, -1.5220584066591907, 1.362951257605535,
         -0.003091120881871469, 0.624321665009298],
        [[0.06780345758692219, 0.45864980463642036, 0.8860265503054813, 0.6376489241867739],
         [0.8067869548130776, -0.5476508362747361, 0.22175069576220785, -0.24147595172958083],
         [0.5869390945257433, 0.6997991985095122, -0.40716529945802715, 0.8721791818631262], [0.0, 0.0, 0.0, 1.0]]),
    "beside a singular arm angle": (
        [0.4727299684966084, -0.00010499259588563996, -1.4717079275494362, 0.8053386166410508, -0.7929324488934961,
         -0.004268419094596323, 1.788267122015983],
        [[0.9206462871485108, 0.2814197876765984, -0.27057959469206055, -0.2819970021249082],
         [0.06822245819462625, 0.5664482921580385, 0.8212685483501264, 0.12311448840524278],
         [0.3843905698082927, -0.7745574448775893, 0.5022993673370058, 0.9999665545239059], [0.0, 0.0, 0.0, 1.0]]),
    "q2=0": (
        [1.9696893258203185, 0.0, 1.275170019643007, 0.2705068191587443, 0.6011838575701867, -1.5826955707423471,
         -2.2104001800005815],
        [[-0.6506650871576565, -0.5294372548520825, 0.544363056726676, 0.2362768573683534],
         [-0.021591816989173656, 0.7294755758079128, 0.6836659840439777, 0.187292502344221],
         [-0.7590577960822386, 0.4330837995981903, -0.48607580142645385, 1.013701798129753], [0.0, 0.0, 0.0, 1.0]]),
    "q6=0": (
        [-2.1587565829516637, 1.180816755736392, -0.5067806770641403, -1.493930442496159, -0.5571891346953031, 0.0,
         -2.162572459230285],
        [[-0.9069583606588316, -0.32552696726787683, 0.26731764927221613, -0.7227418401247155],
         [-0.3238426998894809, 0.9446987947366295, 0.05167294215981112, -0.25896939505030997],
         [-0.2693555972303833, -0.03970366235674288, -0.9622220021575714, 0.2958432375354306], [0.0, 0.0, 0.0, 1.0]]),
}


@pytest.mark.parametrize("name", list(LINES))
def test_a_line_only_the_joint_grid_follows_is_followed_verified_and_timed(name):
    q0, T1 = (np.array(v) for v in LINES[name])
    path = _line(q0, T1)
    assert not greedy_follow(ARM, path.poses, q0, max_joint_step=0.2, margin=0.01).ok  # the numerical baseline does not
    jp = follow_path(ARM, path, q0=q0)
    _check(jp, q0)  # from q0 exactly, in the limits, no step above 0.2 rad, FK on every sample, the branch it reports
    # the grid's arm angle smoothed by the QP (beside a singular arm angle its answer jumps, and
    # it is the QP within a trust region of the grid's that verifies: TRUST_RADII)
    assert jp.arm_angle_optimised
    assert np.array_equal(follow_path(ARM, path, q0=q0).q, jp.q)  # deterministic
    tr = time_parameterize(ARM, jp)
    assert np.abs(tr.q[0] - q0).max() < 1e-12 and np.all(ARM.within_limits(tr.q))
    assert np.abs(np.diff(tr.q, axis=0)).max() < 0.01  # 1 kHz samples of a continuous motion
