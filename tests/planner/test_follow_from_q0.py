"""Following from the robot's current joints q0 (issue 14): the two lines the issue reports,
singular starts, paths through singular points, refinement where the joints move fast,
determinism, and a property against a greedy numerical follower: a refusal must come with
evidence that a greedy damped least squares follower (previous-sample seed) cannot follow the
line either."""

import json
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from kinematics import iiwa14, wrap_angle
from kinematics.numerical import dls_ik, greedy_follow
from planner import CartesianPath, InfeasiblePathError, follow_path, plan, time_parameterize

from ..helpers import DEEP_FACTOR, line_end

ARM = iiwa14()

LINE3_Q0 = np.array([1.1436801553340952, -0.04891705931970436, -0.12336581729950424, -1.09303600456384,
                     0.28368887432276724, -1.6477328529331832, -1.9711155862436969])
LINE3_T1 = np.array([[0.6928609485047126, 0.42808101657188546, 0.5802502471244037, 0.09628507011480292],
                     [-0.44343314053074984, 0.8875100828885562, -0.12527131615092318, 0.08702168003269259],
                     [-0.56860421728667, -0.1705065864473557, 0.804746387417728, 0.9227164236003536],
                     [0, 0, 0, 1]])
LINE4_Q0 = np.array([-1.3186572000728785, 1.016321047551424, 1.4641341075753247, -1.0351279242243803,
                     -0.01061800956635439, -0.05187010667840419, 0.15007682283725998])
LINE4_T1 = np.array([[0.20226310141492362, -0.06921577151567071, 0.9768821908395644, 0.5963756154429513],
                     [0.6844905891289301, 0.7233864911503556, -0.09046887760499094, -0.326057570000258],
                     [-0.7004015071371184, 0.6869651820832456, 0.19369193944350505, 0.7612947728637026],
                     [0, 0, 0, 1]])


def _line(q0, T1, **kw):
    kw.setdefault("translation_step", 0.005)
    kw.setdefault("rotation_step", np.deg2rad(0.5))
    return CartesianPath.from_poses(np.stack([ARM.fk(q0), T1]), **kw)


def _check(jp, q0, max_step=0.2):
    """A followed path: starts at q0 exactly, inside the limits, no jump, FK on every sample
    (of the path as followed, inserted samples included), the branch it reports wherever the
    branch is defined (one, or one per sample through singular points)."""
    assert np.array_equal(jp.q[0], q0)
    assert np.all(ARM.within_limits(jp.q))
    assert np.abs(wrap_angle(np.diff(jp.q, axis=0))).max() <= max_step
    fk = ARM.fk(jp.q)
    assert np.abs(fk - jp.cartesian.poses).max() < 1e-9
    sines = np.abs(np.sin(ARM.to_chain(jp.q)[:, [1, 5]])).min(axis=1)
    branches = jp.branch if jp.branches is None else jp.branches[sines > 1e-9]
    assert np.all(ARM.branch(jp.q[sines > 1e-9]) == branches)


@pytest.mark.parametrize("q0, T1", [(LINE3_Q0, LINE3_T1), (LINE4_Q0, LINE4_T1)], ids=["line3-shoulder", "line4-wrist"])
def test_the_reported_lines_are_followed_from_q0(q0, T1):
    path = _line(q0, T1)
    jp = follow_path(ARM, path, q0=q0)
    _check(jp, q0)
    # the arm angle stays near the start's (the greedy follower's spans 0.07 and 0.22 rad)
    assert np.ptp(np.unwrap(jp.chi)) < 0.35


def test_the_default_preference_with_q0_is_to_hold_the_start_arm_angle():
    """benchmarks/planner.py compares the two preferences from q0 (the README has the numbers)."""
    path = _line(LINE4_Q0, LINE4_T1)
    auto = follow_path(ARM, path, q0=LINE4_Q0)
    held = follow_path(ARM, path, q0=LINE4_Q0, prefer="start")
    middle = follow_path(ARM, path, q0=LINE4_Q0, prefer="middle")
    assert np.array_equal(auto.chi, held.chi)
    _check(middle, LINE4_Q0)
    # held: nearer the start's arm angle on average than the middle preference
    assert np.mean(np.abs(held.chi - held.chi[0])) < np.mean(np.abs(middle.chi - middle.chi[0]))


def test_prefer_is_validated():
    from kinematics import InvalidArgumentError

    path = _line(LINE3_Q0, LINE3_T1)
    with pytest.raises(InvalidArgumentError, match="prefer must be one of auto, start, middle"):
        follow_path(ARM, path, prefer="elbow")
    with pytest.raises(InvalidArgumentError, match='prefer="start" needs a start configuration q0'):
        follow_path(ARM, path, prefer="start")


def test_same_input_same_output_bit_for_bit():
    path = _line(LINE4_Q0, LINE4_T1)
    a = follow_path(ARM, path, q0=LINE4_Q0)
    b = follow_path(ARM, _line(LINE4_Q0, LINE4_T1), q0=LINE4_Q0.copy())
    assert np.array_equal(a.q, b.q) and np.array_equal(a.chi, b.chi) and np.array_equal(a.s, b.s)


def test_same_output_across_processes():
    """Bit for bit across runs too (separate interpreters, so no state or hash seed is shared)."""
    import subprocess
    import sys

    code = ("import hashlib, numpy as np; import tests.planner.test_follow_from_q0 as t; "
            "jp = t.follow_path(t.ARM, t._line(t.LINE4_Q0, t.LINE4_T1), q0=t.LINE4_Q0); "
            "print(hashlib.sha256(jp.q.tobytes() + jp.chi.tobytes()).hexdigest())")
    procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env={**__import__("os").environ, "PYTHONHASHSEED": str(seed)}) for seed in (1, 2)]
    runs = [proc.communicate(timeout=300) for proc in procs]  # both at once: each is mostly start-up
    assert [proc.returncode for proc in procs] == [0, 0], [err for _, err in runs]
    assert runs[0][0] == runs[1][0] and len(runs[0][0].strip()) == 64


def _singular_start(joints, seed):
    """A seeded line from a q0 whose ``joints`` (0-based) are exactly 0."""
    rng = np.random.default_rng(seed)
    while True:
        q0 = rng.uniform(0.8 * ARM.lower, 0.8 * ARM.upper)
        q0[list(joints)] = 0.0
        path = _line(q0, line_end(ARM, q0, rng))
        if np.all(ARM.ik(path.poses, 0.0, "auto").status == 0):
            return q0, path


@pytest.mark.parametrize("joints, seed", [((1,), 3), ((1,), 12), ((5,), 1), ((5,), 16)],
                         ids=["q2-a", "q2-b", "q6-a", "q6-b"])
def test_an_exactly_singular_start_is_followed_and_timed_from_q0(joints, seed):
    """These starts were refused before ("joint 1 jumps 2.0 rad between samples 0 and 1"): the
    first step must leave the singular q0 the way its coupled pair is split, the arm-angle
    spline leaves with that slope, and the trajectory starts at q0 exactly."""
    q0, path = _singular_start(joints, seed)
    jp = follow_path(ARM, path, q0=q0)
    _check(jp, q0)
    assert jp.start_slope is not None
    # the joints leave q0 continuously (no hidden step inside the first interval)
    inside = jp.configuration_at(ARM, np.array([0.0, 1e-9, 1e-6]) * jp.s[1])
    assert np.array_equal(inside[0], q0) and np.abs(inside[1:] - q0).max() < 1e-4
    p = plan(ARM, np.stack([path.waypoints[0], path.waypoints[-1]]), q0=q0)
    assert np.array_equal(p.trajectory.q[0], q0) and np.all(ARM.within_limits(p.trajectory.q))


@pytest.mark.parametrize("seed, pair", [(0, "wrist"), (2, "shoulder")])
def test_a_start_singular_at_shoulder_and_wrist_turns_one_pair_first(seed, pair):
    """q2 = q6 = 0 at once: no direction continues both coupled pairs of q0 (refused before),
    but one pair can turn with the TCP held. The JointPath starts at q0* (that pair turned),
    ``start_motion`` is [q0, q0*]; the trajectory starts at q0 exactly, holds the TCP (1e-12 m)
    while only that pair turns, then follows the path; every rate within its limit on every
    sample (finite differences)."""
    q0, path = _singular_start((1, 5), seed)
    jp = follow_path(ARM, path, q0=q0)
    assert jp.start_motion is not None and np.array_equal(jp.start_motion[0], q0)
    assert jp.found_by.startswith(f"{pair} pair turned first, ")
    q_star = jp.start_motion[1]
    _check(jp, q_star)
    moved = np.flatnonzero(q_star != q0)
    assert moved.tolist() == ([4, 6] if pair == "wrist" else [0, 2])
    assert np.abs(ARM.fk(q_star) - ARM.fk(q0)).max() < 1e-12
    tr = time_parameterize(ARM, jp)
    assert np.array_equal(tr.q[0], q0)
    before = np.flatnonzero(tr.s == tr.s[0])  # the turn, then the rest at q0*
    assert np.abs(ARM.fk(tr.q[before]) - ARM.fk(q0)).max() < 1e-12
    assert np.array_equal(np.flatnonzero(np.ptp(tr.q[before], axis=0) > 0), moved)
    assert tr.dt * len(before) > 0.1 and np.array_equal(tr.q[before[-1]], q_star)
    for k, lim in enumerate((ARM.max_velocity, ARM.max_acceleration, ARM.max_jerk), start=1):
        assert np.all(np.abs(np.diff(tr.q, k, axis=0)) / tr.dt**k <= lim * (1 + 1e-9))


def test_the_cli_says_when_the_start_turns_a_pair_first(tmp_path):
    from scipy.spatial.transform import Rotation

    from ..helpers import cli

    q0, path = _singular_start((1, 5), 0)
    rows = ""
    for T in (path.waypoints[0], path.waypoints[-1]):
        x, y, z, w = Rotation.from_matrix(T[:3, :3]).as_quat()
        rows += f"[[waypoints]]\nposition = {T[:3, 3].tolist()}\nquaternion = {[float(v) for v in (w, x, y, z)]}\n"
    f = tmp_path / "candle.toml"
    f.write_text(f'[robot]\npreset = "iiwa14"\n[options]\nq0_deg = {np.rad2deg(q0).tolist()}\n{rows}')
    out = cli("plan", f, "-o", tmp_path / "t.csv")
    assert out.returncode == 0, out.stderr
    assert "q0 is singular at the shoulder and the wrist (q2 = q6 = 0)" in out.stdout
    assert "turns q5 by -26.5 deg and q7 by +26.5 deg with the TCP held" in out.stdout


# A line of benchmarks/planner.py's q6 = 0 suite refused before stage 7 of follow_path: the
# local cuts went after one jump while the path needed finer steps elsewhere; followed at 1 mm
# by stage 7, and since 2026-12-20 first by the joint grid (planner.follow.joint_grid), which
# cuts only the intervals where no grid path continues.
WHOLE_PATH_FINER = (
    [0.8704747474504453, -0.06983660301600736, 1.2659731832237342, 0.972095381268087, 1.738894681070693, 0.0,
     0.7549204747976832],
    [[-0.1951534228245848, 0.690291339148082, 0.6967158736938582, 0.4405271711037953],
     [-0.9577184563485807, 0.018993119770353225, -0.28707946595094685, -0.3891067440211056],
     [-0.21140127702816905, -0.7232821914706157, 0.6573981834263941, 0.9297792757162568], [0, 0, 0, 1]],
)


#: Every JointPath.found_by that follow_path gives.
FOUND_BY = re.compile(r"((shoulder pair|wrist pair|both pairs) turned first, )?(every interval cut, )?(((q0's arm angle held|arm angle mid-range), )?(as sampled|refined)|greedy seed(, cut where it stepped too far)?|joint grid(, bridged| (through|around) singular points)?)")


def test_found_by_names_the_stage_that_found_the_path():
    assert follow_path(ARM, _line(LINE3_Q0, LINE3_T1)).found_by == "as sampled"
    assert follow_path(ARM, _line(LINE3_Q0, LINE3_T1), q0=LINE3_Q0).found_by == "q0's arm angle held, as sampled"
    # (mid-range, line 3 jumps as the issue reported; the greedy follower's arm angles follow it)
    assert follow_path(ARM, _line(LINE3_Q0, LINE3_T1), q0=LINE3_Q0, prefer="middle").found_by == "greedy seed"
    coarse = _line(LINE3_Q0, LINE3_T1, translation_step=0.05, rotation_step=np.deg2rad(5))
    assert follow_path(ARM, coarse, q0=LINE3_Q0, max_joint_step=0.05).found_by == "q0's arm angle held, refined"


def test_a_path_refused_for_a_jump_as_sampled_is_followed_with_samples_inserted():
    q0, T1 = (np.array(v, dtype=float) for v in WHOLE_PATH_FINER)
    path = _line(q0, T1)
    jp = follow_path(ARM, path, q0=q0)
    _check(jp, q0)
    assert jp.found_by == "joint grid"
    assert jp.n_samples > path.n_samples  # samples inserted where the joints move fast
    assert np.all(np.isin(path.s, jp.s))  # the path's own samples kept


# A generic line of benchmarks/planner.py's from-q0 suite (line 84) that only stage 7 follows
# (every other stage, the joint grid included, refuses it with a jump).
ONLY_STAGE_7 = (
    [-2.3377951963904393, 0.32093728892958695, 0.10313601584008714, 0.6059992119823183, 1.3281069770234044,
     -0.3564362404759447, -2.1615797179502474],
    [[-0.8848946395223274, 0.2693922249181516, 0.3799859288161843, -0.15299061090875365],
     [-0.1332419927160686, -0.9280947753361769, 0.3476875887499328, 0.16788929065393715],
     [0.4463272883453368, 0.2570368011537244, 0.8571604485339716, 1.0064658357905676], [0, 0, 0, 1]],
)


def test_a_path_refused_for_a_jump_is_planned_again_with_every_interval_cut():
    q0, T1 = (np.array(v, dtype=float) for v in ONLY_STAGE_7)
    path = _line(q0, T1)
    jp = follow_path(ARM, path, q0=q0)
    _check(jp, q0)
    assert jp.found_by == "every interval cut, greedy seed"
    assert jp.n_samples >= 5 * (path.n_samples - 1) + 1  # every interval cut into five (at least)
    assert np.all(np.isin(path.s, jp.s))  # the path's own samples kept


def test_a_singular_start_refused_as_sampled_leaves_continuously_when_cut_finer():
    """Refused at first ("no direction leaves the singular q0 on this branch without a jump";
    before that it 'planned' with a hidden step of 0.17 rad in its first interval): with every
    interval cut into five (stage 7) a branch leaves q0 continuously, the joints within 1e-4
    of q0 at a millionth of the first interval, and the path is timed from q0."""
    q0, path = _singular_start((1,), 10)
    jp = follow_path(ARM, path, q0=q0)
    _check(jp, q0)
    assert jp.n_samples > path.n_samples and jp.start_slope is not None
    inside = jp.configuration_at(ARM, np.array([0.0, 1e-9, 1e-6]) * jp.s[1])
    assert np.array_equal(inside[0], q0) and np.abs(inside[1:] - q0).max() < 1e-4
    tr = time_parameterize(ARM, jp)
    assert np.array_equal(tr.q[0], q0) and np.all(ARM.within_limits(tr.q))


# Lines of benchmarks/planner.py's from-q0 suite that only a path through a shoulder (wrist)
# singular point follows: every branch alone swings the coupled pair by ~pi near it.
THROUGH_SHOULDER = (
    [-1.4992982273015838, -0.016255496135663128, -2.2838211208104022, 1.2331126785232642, 1.3339502646524508,
     -0.9299956681065247, 0.8811578495798691],
    [[0.27665799611300157, -0.7014281178586516, 0.6568553483560958, 0.6227930357014188],
     [-0.5931044763129524, 0.4131775898711104, 0.6910219673829763, -0.04460433278950296],
     [-0.7561001477081437, -0.5807606001663422, -0.30171127246119434, 0.7967588478137266], [0, 0, 0, 1]],
)
THROUGH_WRIST = (
    [1.2844197185645632, -0.9104774945058788, 2.183958961349837, -1.4863489677066462, 0.018006035214663374,
     -0.09913356460894684, 1.2729962797660481],
    [[0.6156977041330649, -0.03065937131694268, -0.7873857631909044, -0.8025018107946706],
     [-0.2249912485595349, -0.9644847000347351, -0.13837702652726974, -0.35293448540925854],
     [-0.7551789689847663, 0.262353323495924, -0.6007291057155033, 0.36362396947271775], [0, 0, 0, 1]],
)


@pytest.mark.parametrize("case, joint", [(THROUGH_SHOULDER, 1), (THROUGH_WRIST, 5)], ids=["shoulder", "wrist"])
def test_a_path_through_a_singular_point_is_followed_and_timed(case, joint):
    q0, T1 = np.array(case[0]), np.array(case[1])
    path = _line(q0, T1)
    jp = follow_path(ARM, path, q0=q0)
    assert jp.crossings is not None and len(jp.crossings) == 1
    k = int(jp.crossings[0])
    # the sign of sin(theta) flips there, and nowhere else; the joints stay continuous
    sines = np.sin(ARM.to_chain(jp.q)[:, joint])
    assert abs(sines[k]) < 1e-9 and np.sign(sines[k - 1]) != np.sign(sines[k + 1])
    assert np.all(ARM.branch(jp.q[np.arange(jp.n_samples) != k]) == jp.branches[np.arange(jp.n_samples) != k])
    assert np.array_equal(jp.q[0], q0) and np.all(ARM.within_limits(jp.q))
    assert np.abs(wrap_angle(np.diff(jp.q, axis=0))).max() < 0.1
    assert np.abs(ARM.fk(jp.q) - jp.cartesian.poses).max() < 1e-9
    near = jp.configuration_at(ARM, jp.s[k] + (jp.s[k + 1] - jp.s[k]) * np.array([-1e-3, -1e-6, 0.0, 1e-6, 1e-3]))
    assert np.abs(wrap_angle(np.diff(near, axis=0))).max() < 1e-3
    p = plan(ARM, np.stack([ARM.fk(q0), T1]), q0=q0)
    assert np.array_equal(p.trajectory.q[0], q0) and np.all(ARM.within_limits(p.trajectory.q))


def test_a_coarsely_sampled_line_is_refined_where_the_joints_move_fast():
    """Line 3 sampled at 5 cm: the joints step too far between some samples; the planner cuts
    those intervals instead of refusing, and keeps every sample of the path it was given."""
    path = _line(LINE3_Q0, LINE3_T1, translation_step=0.05, rotation_step=np.deg2rad(5))
    jp = follow_path(ARM, path, q0=LINE3_Q0, max_joint_step=0.05)
    assert jp.n_samples > path.n_samples
    assert np.all(np.isin(path.s, jp.s))
    _check(jp, LINE3_Q0, max_step=0.05)


def test_refined_paths_keep_the_path_and_weigh_the_new_intervals():
    path = _line(LINE3_Q0, LINE3_T1)
    fine = path.refined([0, 3, 3, path.n_samples - 2], 4)
    assert fine.n_samples == path.n_samples + 3 * 3
    assert np.abs(fine.pose_at(fine.s) - fine.poses).max() < 1e-12
    assert np.all(np.isin(path.s, fine.s)) and np.all(np.diff(fine.s) > 0)
    assert np.isclose(fine.step_ratio.sum(), path.step_ratio.sum())
    assert np.array_equal(fine.sample_of_waypoint, [0, fine.n_samples - 1])


def test_dls_ik_reaches_a_pose():
    q0 = LINE3_Q0
    q, _, ok = dls_ik(ARM, ARM.fk(q0 + 0.05), q0)
    assert ok and np.abs(ARM.fk(q) - ARM.fk(q0 + 0.05)).max() < 1e-10


# on and near the singularities (q2 = 0 or q6 = 0 exactly, or both, or within 1e-5..0.05 rad)
_near_zero = st.one_of(st.just(None), st.just(0.0), st.floats(1e-5, 0.05), st.floats(-0.05, -1e-5),
                       st.sampled_from([1e-4, -1e-4, 1e-3, -1e-3]))


@settings(max_examples=25 * DEEP_FACTOR, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), q2=_near_zero, q6=_near_zero)
def test_a_refused_line_is_one_the_greedy_follower_cannot_follow(seed, q2, q6):
    rng = np.random.default_rng(seed)
    q0 = rng.uniform(0.8 * ARM.lower, 0.8 * ARM.upper)
    if q2 is not None:
        q0[1] = q2
    if q6 is not None:
        q0[5] = q6
    path = _line(q0, line_end(ARM, q0, rng))
    if np.any(ARM.ik(path.poses, 0.0, "auto").status != 0):
        return  # leaves the workspace: not a question of following
    try:
        jp = follow_path(ARM, path, q0=q0)
    except InfeasiblePathError:
        greedy = greedy_follow(ARM, path.poses, q0, max_joint_step=0.2, margin=0.01)
        assert not greedy.ok, "the greedy follower follows a refused line"
        return
    if jp.start_motion is not None:  # q2 = q6 = 0: a coupled pair turns first, the TCP held
        assert np.array_equal(jp.start_motion[0], q0) and np.abs(ARM.fk(jp.q[0]) - ARM.fk(q0)).max() < 1e-12
        q0 = jp.start_motion[1]
    _check(jp, q0)
    assert FOUND_BY.fullmatch(jp.found_by), jp.found_by


def test_refined_with_and_without_samples_refuse_bad_arguments():
    from planner import PathError

    path = _line(LINE3_Q0, LINE3_T1)
    for bad in ([path.n_samples - 1], ["a"]):
        with pytest.raises(PathError, match="interval"):
            path.refined(bad, 4)
    with pytest.raises(PathError, match="parts must be an integer"):
        path.refined([0], 2.5)
    for bad in ([float("nan")], [0.0], [path.s[1]], [5.0]):
        with pytest.raises(PathError, match="new samples must lie strictly inside|new_s"):
            path.with_samples(bad)
    for bad in ([path.n_samples], ["a"], [-1.5]):
        with pytest.raises(PathError, match="samples"):
            path.without_samples(bad)
    for end in ([0], [path.n_samples - 1]):
        with pytest.raises(PathError, match="not an end or a boundary"):
            path.without_samples(end)
    T1 = ARM.fk(LINE3_Q0)
    T1[:3, 3] += [0.1, 0.0, 0.0]
    T2 = T1.copy()
    T2[:3, 3] += [0.0, 0.1, 0.0]
    blended = CartesianPath.from_poses(np.stack([ARM.fk(LINE3_Q0), T1, T2]), blend_radius=0.01)
    for edge in np.flatnonzero(np.isin(blended.s, blended.blend_s[1]) | (blended.s == blended.waypoint_s[1])):
        with pytest.raises(PathError, match="not an end or a boundary"):
            blended.without_samples([edge])
    fewer = path.without_samples([3, 1])
    assert fewer.n_samples == path.n_samples - 2 and np.array_equal(fewer.s, np.delete(path.s, [1, 3]))
    assert np.array_equal(fewer.poses, np.delete(path.poses, [1, 3], axis=0))
    assert np.array_equal(fewer.with_samples(path.s[[1, 3]]).poses, path.poses)


def test_a_long_finely_sampled_path_from_q0_gets_the_optimised_arm_angle():
    """The demo path at 0.2 mm (12 624 samples) from its own start: the QP's active set used to
    give up there from q0 (its pinned first sample cycled), OSQP left the QP unsolved, and the
    corridor's guess was returned unoptimised: kinks in chi of up to 7.9e-4 rad per sample^2,
    timed in 7.87 s (5.96 s now; from a free start 1.8e-6, as now)."""
    from planner.path import demo_waypoints

    arm = iiwa14()
    path = CartesianPath.from_poses(demo_waypoints(), translation_step=0.0002, rotation_step=np.deg2rad(0.02))
    free = follow_path(arm, path)
    jp = follow_path(arm, path, q0=free.q[0])
    assert path.n_samples > 12_000
    assert np.abs(np.diff(jp.chi, 2)).max() < 2e-5 and np.abs(np.diff(free.chi, 2)).max() < 2e-5


# benchmarks/planner.py's q6 = 0 suite, line 3: from its singular start the QP's steps between
# the two pinned samples exceeded the step bound (no feasible point), OSQP stopped unsolved,
# and the corridor's arm angle was kept, unoptimised (timed 2.74 s; 1.64 s now).
Q6_LINE3 = (
    [-1.0405236282111374, 0.5174753322143173, 0.8830996100386921, 0.6329510693768297, 2.3545013367081, 0.0,
     -0.3421555668931888],
    [[-0.055195977451954814, -0.6978083864850129, -0.7141546469948269, -0.01224246122657316],
     [0.9564423444745521, 0.1683909239229725, -0.23845867238662088, -0.11910464220631561],
     [0.2866556222528094, -0.6962097043934035, 0.6581189875237641, 1.0691864408272675], [0, 0, 0, 1]],
)


def test_joint_path_says_whether_its_arm_angle_is_the_qp_s(monkeypatch, tmp_path, capsys):
    q0 = np.array(Q6_LINE3[0])
    jp = follow_path(ARM, _line(q0, np.array(Q6_LINE3[1])), q0=q0)
    assert jp.arm_angle_optimised and jp.found_by == "q0's arm angle held, as sampled"
    assert time_parameterize(ARM, jp).duration < 2.0
    # a QP that nothing solves: the corridor's arm angle, verified, and said so
    import planner.follow.qp as qp

    monkeypatch.setattr(qp, "_unconstrained_minimiser", lambda P, qv: None)
    monkeypatch.setattr(qp, "_bound_solution", lambda *a: None)
    monkeypatch.setattr(qp, "_osqp", lambda *a: None)
    jp = follow_path(ARM, _line(LINE3_Q0, LINE3_T1), q0=LINE3_Q0)
    assert not jp.arm_angle_optimised
    _check(jp, LINE3_Q0)
    from planner.cli import main
    from planner.path import demo_waypoints

    f = tmp_path / "p.json"
    f.write_text(json.dumps({"robot": {"preset": "iiwa14"}, "waypoints": [
        {"position": T[:3, 3].tolist(), "quaternion": np.roll(Rotation.from_matrix(T[:3, :3]).as_quat(), 1).tolist()}
        for T in demo_waypoints()[:2]]}))
    assert main(["plan", str(f), "-o", str(tmp_path / "t.csv")]) == 0
    assert "its arm angle as the seed had it, not smoothed by the QP" in capsys.readouterr().out
