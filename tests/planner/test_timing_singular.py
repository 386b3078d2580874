"""The timing of paths near and through singular configurations: no stretch of the motion may
crawl with every joint far below all of its limits.

*Near a singular start* the joints turn fast per unit of path (dq/ds in the thousands) while
the path speed stays low. The three lines are from the near-singular suite of
``benchmarks/planner.py`` (q2 and q6 within 5e-4 rad of 0). Until 2026-12-25 the jerk line of
the speed profile was taken at no less than 1e-3 of the path's highest speed squared; here the
path speed near the start is about 1e-6 of it, and the lines were timed 29.1, 35.0 and 9.4 s
(TOPP-RA, velocity and acceleration only: 3.2, 4.0 and 1.7 s), for many seconds with every
joint below 0.2% of each of its limits.

*Through a singular point* (``JointPath.crossings``) the coupled pair's d2q/ds2 depends on the
arm angle's third derivative, which a cubic spline makes jump at the crossing sample: an
acceleration step the samples' jerk saw (32-53x its limit) and the repairs slowed the whole
stretch for (generic line 84: 8.56 s, now 2.52 s; near-singular line 41: 5.82 s, now 1.51 s).

The jerk-limited profile (the sequential linear programme) took its tangent of the jerk bound
at no less than 1e-4 of its peak, which near a singular start is a hundred times the profile
there, and lost to the filtered law; its tangent is now no higher than a tenth of the point's
velocity-and-acceleration profile (the near-singular starts here: least use 3-6% -> 16-55%).
"""

import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view

from kinematics import SRSArm
from planner import CartesianPath, follow_path, time_parameterize
from planner.follow.greedy import CROSSING_MERGE

from .test_follow_from_q0 import ARM, _line

LINES = {
    "near 26": (
        [4.7272996849660842e-01, -1.0499259588563996e-04, -1.4717079275494362e+00, 8.0533861664105078e-01,
         -7.9293244889349612e-01, -4.2684190945963228e-03, 1.7882671220159829e+00],
        [[0.9206462871485108, 0.2814197876765984, -0.27057959469206055, -0.2819970021249082],
         [0.06822245819462625, 0.5664482921580385, 0.8212685483501264, 0.12311448840524278],
         [0.3843905698082927, -0.7745574448775893, 0.5022993673370058, 0.9999665545239059]],
    ),
    "near 37": (
        [-3.3449108096130553e-01, 3.5146088027689304e-04, -1.7997274590971630e+00, 1.4432101456067681e-01,
         8.1902436656350108e-02, -2.6633664574584452e-03, -1.6515551549818177e+00],
        [[-0.6125120040475458, -0.6396617775753822, 0.46439407318220777, -0.002159588176272688],
         [0.7902408322160069, -0.4816481199592314, 0.37885949326668683, 0.007938422737377944],
         [-0.018667404645857366, 0.599039146340905, 0.8005021106499017, 1.2282061911167483]],
    ),
    "near 8": (
        [6.4461288891461344e-01, 4.5788603056771721e-04, -1.5062011020430033e+00, 1.3900555077328065e+00,
         1.3579441842625437e+00, 3.6182783703283666e-04, 1.7730791955016394e+00],
        [[-0.012699732719432477, -0.8190790607946181, -0.5735400674378914, -0.3661162057507068],
         [0.3290252727526106, -0.5450674751577708, 0.7711315175864641, 0.4948849080552275],
         [-0.9442357156340385, -0.17891601295842427, 0.2764199226324611, 0.9507052631469223]],
    ),
}

THROUGH = {
    "generic 84 (wrist)": (
        [-2.3377951963904393, 0.32093728892958695, 0.10313601584008714, 0.6059992119823183, 1.3281069770234044,
         -0.3564362404759447, -2.1615797179502474],
        [[-0.8848946395223274, 0.2693922249181516, 0.3799859288161843, -0.15299061090875365],
         [-0.1332419927160686, -0.9280947753361769, 0.3476875887499328, 0.16788929065393715],
         [0.4463272883453368, 0.2570368011537244, 0.8571604485339716, 1.0064658357905676]],
    ),
    "near 41 (two points)": (
        [1.4541539718995766e-01, 1.8686351126749538e-03, -2.2196395874139814e+00, -1.9919443008444748e-01,
         2.0116660415489593e+00, -2.8332129542747872e-02, 1.3410926063802138e+00],
        [[-0.38407940781639627, -0.8358200782573993, -0.3922853620429923, 0.16001475673923202],
         [0.7838733717773816, -0.07067870324142062, -0.6168849632844604, -0.07844442348391777],
         [0.4878786175984407, -0.544434860832686, 0.6823233374290582, 1.104156689958387]],
    ),
}

#: Crossings beside a near-singular wrist or shoulder (the curvature test's fit does not hold
#: there: the other pair's d2q/ds2 changes by its size within the fit's stretch). Seed 77, near
#: 27: a shoulder crossing at the first sample after a start with |sin q6| = 1.4e-3, where the
#: samples' joints were interpolated linearly next to the crossing, all seven, across a wrist
#: whose d2q/ds2 is about 1e6, a kink in its rates (timed 19.4 s, 35.7 s with the quintic; 4.7
#: s with only the shoulder's joints interpolated). Seed 78, near 6: a wrist and a shoulder
#: crossing within 2e-4 of a start singular at both to 2e-4 rad: the jerk-limited profile's
#: tangent at 1e-4 of its peak lost to the filtered law (14.7 s; 3.8 s with the local floor).
BESIDE = {
    "seed 77, near 27": (
        [1.3925319531189158e+00, 4.3149377547601096e-04, -1.7237142873943831e+00, 1.6485569775239390e+00,
         8.8328324468672959e-01, -1.3673743031693863e-03, 1.0273733191261725e-01],
        [[0.4178437176413696, 0.23382155038051483, -0.8779146371973141, -0.4141274374775545],
         [0.8527068347158311, 0.2325370823780577, 0.4677793917521472, -0.029274037141282017],
         [0.3135246109263958, -0.9440624915209548, -0.10221707512299186, 0.9195789809862845]],
    ),
    "seed 78, near 6": (
        [-1.6288959867817887e-01, -2.0924304410520667e-04, -9.3629279306656632e-01, 5.8068851809106259e-01,
         -2.1112601236611930e+00, 1.2062995890046153e-04, 1.2015818194627403e+00],
        [[-0.7188226681943435, 0.6238031169700256, 0.30686095051088647, -0.15504949056818954],
         [-0.5959588542147068, -0.7802095991614411, 0.19001585581060548, -0.01732072162687026],
         [0.35794834232478034, -0.04628879599669268, 0.9325933366650859, 1.1946373269221642]],
    ),
}

#: No stretch of this many seconds may keep every joint below ``LEAST_USE[group]`` of each of its
#: velocity, acceleration and jerk limits (the motion would crawl there). Reached now: the
#: near-singular starts 16-55% (0.10-0.59% before 2026-12-25; 3-6% with the jerk line's change
#: alone), the paths through singular points 34% and 83% (1.4% and 0.18%), those beside a
#: near-singular pair 2.5% and 8.3% (0.16% and 0.28%).
WINDOW = 0.25
LEAST_USE = {"near": 0.1, "through": 0.1, "beside": 0.02}


def _least_use(tr) -> float:
    """The lowest, over every WINDOW of the trajectory, of the highest ratio of a joint's
    velocity, acceleration or jerk to its limit inside the window."""
    r = np.maximum.reduce([np.abs(tr.qd) / ARM.max_velocity, np.abs(tr.qdd) / ARM.max_acceleration,
                           np.abs(tr.jerk) / ARM.max_jerk]).max(axis=1)
    return float(sliding_window_view(r, int(round(WINDOW / tr.dt))).max(axis=1).min())


#: At a crossing, d2q/ds2 from the two sides may differ by this share of its largest entry
#: (the cubic spline of the arm angle gave 2.5-89%; the quintic 0.0-0.35%).
CURVATURE_JUMP = 0.01


def _followed(case):
    q0, T1 = case
    q0 = np.array(q0)
    return q0, follow_path(ARM, _line(q0, np.vstack([np.array(T1), [0.0, 0.0, 0.0, 1.0]])), q0=q0)


def _curvature_from_either_side(jp, k):
    """d2q/ds2 (7,) at the crossing sample k from the samples' interval before it and after it:
    a degree-5 polynomial fitted to the joints over 2-30% of each interval, evaluated at s_k
    (IK's split of the coupled pair loses digits closer to the point)."""
    out = []
    for other in (k - 1, k + 1):
        ds = (jp.s[other] - jp.s[k]) * np.linspace(0.02, 0.3, 40)
        q = jp.configuration_at(ARM, np.sort(jp.s[k] + ds))
        q = q if other > k else q[::-1]
        out.append(2.0 * np.polynomial.polynomial.polyfit(ds, q, 5)[2])
    return out


@pytest.mark.parametrize("name", sorted(THROUGH))
def test_the_joints_accelerate_continuously_through_a_singular_point(name):
    _, jp = _followed(THROUGH[name])
    assert jp.crossings is not None and len(jp.crossings)
    for k in jp.crossings:
        before, after = _curvature_from_either_side(jp, int(k))
        assert np.abs(after - before).max() <= CURVATURE_JUMP * max(np.abs(before).max(), np.abs(after).max())


GROUPS = {"near": LINES, "through": THROUGH, "beside": BESIDE}


@pytest.mark.parametrize("group, name", [(g, n) for g, cases in GROUPS.items() for n in sorted(cases)])
def test_a_path_near_or_through_a_singular_point_is_not_timed_at_a_crawl(group, name):
    q0, jp = _followed(GROUPS[group][name])
    tr = time_parameterize(ARM, jp)
    for k, lim in ((1, ARM.max_velocity), (2, ARM.max_acceleration), (3, ARM.max_jerk)):
        assert np.all(np.abs(np.diff(tr.q, k, axis=0)) / tr.dt**k <= 1.01 * lim), k
    np.testing.assert_array_equal(tr.q[0], q0)
    assert _least_use(tr) >= LEAST_USE[group]


#: A random S-R-S arm of the fuzz (offset elbow, joint maps), q0 exactly singular at the shoulder
#: (chain theta2 = pi), a 1 cm blend: the greedy path passes a wrist singular point 7.4e-5 of an
#: interval after a sample. The two knots that near bent the arm angle's spline there and the
#: timing refused the path ("segment 0 would take 1.9e+03 s"); the crossing now takes the
#: sample's place (``planner.follow.greedy.CROSSING_MERGE``).
FUZZ_ARM = dict(d1=0.19817887234092046, d3=0.47086322571576583, d4=-0.18121575638621756, d5=0.20679061933864104,
                d7=0.09792093091287168,
                lower=[-2.2268143960426703, -2.2990086639735825, -2.179752900112622, -2.8038015904179083,
                       -2.4339957373779564, -1.5155391954300916, -2.1056086836145305],
                upper=[2.208839240925412, 2.130466769147004, 1.7027701119302723, 2.8038015904179083, 2.0151760493585247,
                       1.7903847312570904, 2.0148601188193176],
                joint_sign=[-1.0, 1.0, 1.0, 1.0, 1.0, 1.0, -1.0],
                joint_offset=[np.pi / 2, -np.pi / 2, np.pi / 2, 0.0, 0.0, np.pi, 0.0])
FUZZ_Q0 = [-0.11761678618162308, -1.5707963267948966, -1.4005058898300213, -1.644337133355321, -0.23644986251714095,
           0.04953483981209761, -0.4539649022874974]
FUZZ_T = [[[0.6138576876807401, 0.732242450229197, 0.2949571720735013, -0.20343317808953212],
           [0.16907197587390702, 0.24301939258593977, -0.9551734092829709, 0.05275623439613081],
           [-0.771098830403307, 0.6362095322372205, 0.025377644515381638, 0.6563332556954607]],
          [[0.785871156663804, 0.5178421232552418, 0.3380030480726438, -0.21794618606426297],
           [0.04670573609898715, 0.49531984451173455, -0.8674542211830678, 0.08268854214088059],
           [-0.6166239529399963, 0.6974939333179709, 0.3650713815752738, 0.6638885356871809]],
          [[0.371966108627442, 0.8316817188333444, 0.412245961279152, -0.24539850110051428],
           [0.3151041099410788, 0.3046085179956173, -0.8988453986435899, 0.04439521961950767],
           [-0.8731269174242647, 0.46424042189680953, -0.14876228267364563, 0.5038335017107705]]]


def test_a_crossing_beside_a_sample_takes_its_place_and_the_path_is_timed():
    arm = SRSArm(**FUZZ_ARM)
    q0 = np.array(FUZZ_Q0)
    T = np.concatenate([np.array(FUZZ_T), np.tile([0.0, 0.0, 0.0, 1.0], (3, 1, 1))], axis=1)
    path = CartesianPath.from_poses(T, translation_step=0.005, rotation_step=np.deg2rad(0.5), blend_radius=0.01)
    jp = follow_path(arm, path, q0=q0)
    assert jp.crossings is not None and len(jp.crossings) == 2
    k = np.asarray(jp.crossings)
    gap = np.minimum(jp.s[k] - jp.s[k - 1], jp.s[k + 1] - jp.s[k]) / (jp.s[k + 1] - jp.s[k - 1])
    assert gap.min() > CROSSING_MERGE / 2  # no sample beside a crossing
    assert np.abs(arm.fk(jp.q) - jp.cartesian.poses).max() < 1e-9 and np.all(arm.within_limits(jp.q))
    tr = time_parameterize(arm, jp)
    np.testing.assert_array_equal(tr.q[0], q0)
    for order, lim in ((1, arm.max_velocity), (2, arm.max_acceleration), (3, arm.max_jerk)):
        assert np.all(np.abs(np.diff(tr.q, order, axis=0)) / tr.dt**order <= 1.01 * lim), order
    assert tr.duration < 10.0  # (1.9 s; refused before, at 1.9e3 s)
