"""Continuous motion through waypoints (issue 13): one time law through every blend, rests
only at stops, a held process speed with the slowdowns reported, limits on every sample."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics import iiwa14
from planner import InfeasiblePathError, TimingError, plan
from planner.io import load_path_file

from ..helpers import cli, examples

ARM = iiwa14()
T0 = ARM.fk(np.deg2rad([0, 40, 0, -80, 0, 60, 0]))


def _poses(offsets):
    W = np.repeat(T0[None], len(offsets), axis=0)
    W[:, :3, 3] = T0[:3, 3] + np.asarray(offsets, dtype=float)
    return W


def _square(side):
    return _poses((np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 0]]) - [0.5, 0.5, 0]) * side)


def _polygon(n, radius):
    a = 2 * np.pi * np.arange(n + 1) / n
    return _poses(radius * np.stack([np.cos(a) - 1, np.sin(a), 0 * a], 1))


def _tcp_speed(traj):
    return np.linalg.norm(np.diff(ARM.fk(traj.q)[:, :3, 3], axis=0), axis=1) / traj.dt


def _assert_every_promise(p):
    """Limits on every 1 kHz sample (finite differences), the TCP on the blended path."""
    tr = p.trajectory
    assert np.all(ARM.within_limits(tr.q))
    for k, lim in ((1, ARM.max_velocity), (2, ARM.max_acceleration), (3, ARM.max_jerk)):
        assert np.all(np.abs(np.diff(tr.q, k, axis=0)) / tr.dt**k <= 1.01 * lim)
    fk = ARM.fk(tr.q)
    assert np.abs(fk[:, :3, 3] - p.cartesian.pose_at(tr.s)[:, :3, 3]).max() < 1e-6


def _speed_at_waypoints(p):
    sp = _tcp_speed(p.trajectory)
    k = np.searchsorted(p.trajectory.s, p.cartesian.waypoint_s[1:-1])
    return sp[np.minimum(k, len(sp) - 1)]


def test_a_blended_square_passes_every_corner_at_speed_and_is_shorter_than_stopping():
    v = 0.2
    stopping = plan(ARM, _square(0.2), cartesian_speed=v)
    blended = plan(ARM, _square(0.2), cartesian_speed=v, blend_radius=0.04)
    assert np.all(_speed_at_waypoints(stopping) < 1e-9)  # r = 0: a rest at every corner
    assert np.all(_speed_at_waypoints(blended) > 0.4 * v)
    assert blended.cartesian.n_stretches == 1
    assert blended.trajectory.duration < 0.95 * stopping.trajectory.duration
    assert _tcp_speed(blended.trajectory).max() <= 1.006 * v
    for p in (stopping, blended):
        _assert_every_promise(p)


def test_stop_rests_inside_a_blended_path():
    p = plan(ARM, _square(0.2), cartesian_speed=0.2, blend_radius=0.04, stop=[False, False, True, False, False])
    speed = _speed_at_waypoints(p)
    assert speed[1] < 1e-9 and speed[0] > 0.05 and speed[2] > 0.05
    assert p.cartesian.n_stretches == 2
    np.testing.assert_allclose(ARM.fk(p.trajectory.q[np.searchsorted(p.trajectory.s, 1.0)]), p.cartesian.waypoints[2], atol=1e-9)
    _assert_every_promise(p)


def test_a_dense_polygon_circle_runs_at_the_process_speed():
    v = 0.1
    p = plan(ARM, _polygon(128, 0.1), cartesian_speed=v, blend_radius=0.01)
    L = p.cartesian.arc_length[-1]
    assert p.trajectory.duration <= L / v + 1.0
    speed = _tcp_speed(p.trajectory)
    assert speed.max() <= 1.006 * v
    assert p.report.share >= 0.9  # at v (within 1%) over 90% of its length; the rest is the two ramps
    assert p.report.share + p.report.ramp_share >= 0.99
    assert len(p.cartesian.blend_clipped) == 127  # 4.9 mm sides: every radius clipped, and said so
    _assert_every_promise(p)


def test_a_dense_wave_as_a_spline_runs_at_the_process_speed():
    y = np.linspace(0, 0.3, 601)  # 0.5 mm apart
    W = _poses(np.stack([0.03 * np.sin(2 * np.pi * y / 0.25), y - 0.15, 0 * y], 1))
    v = 0.05
    p = plan(ARM, W, cartesian_speed=v, spline=True)
    assert p.cartesian.n_stretches == 1
    assert p.report.share >= 0.95 and _tcp_speed(p.trajectory).max() <= 1.006 * v
    assert p.trajectory.duration <= p.cartesian.arc_length[-1] / v + 0.5
    _assert_every_promise(p)


def test_joint_limits_force_a_local_reported_slowdown():
    p = plan(ARM, _square(0.3), cartesian_speed=0.25, blend_radius=0.05)
    rep = p.report
    assert 0.3 < rep.share < 0.95
    bound = [d for d in rep.slowdowns if d.joint is not None]
    assert bound and all(d.limit in ("velocity", "acceleration", "jerk") and d.ratio >= 0.8 for d in bound)
    for d in bound:  # local: each one is a short part of the path, below the speed there
        assert d.s[1] - d.s[0] < 0.25 and d.speed < 0.99 * 0.25
    assert "slower at s" in rep.summary(ARM) and f"joint {ARM.joint_label(bound[0].joint - 1)}" in rep.summary(ARM)
    _assert_every_promise(p)


def test_an_arc_through_a_via_point_is_followed():
    W = _poses([[0, -0.1, 0], [0, 0.1, 0]])
    via = T0[:3, 3] + [0.08, 0.0, 0]
    p = plan(ARM, W, via={1: via}, cartesian_speed=0.1)
    assert np.linalg.norm(ARM.fk(p.trajectory.q)[:, :3, 3] - via, axis=1).min() < 1e-4
    _assert_every_promise(p)


@settings(max_examples=examples(5), deadline=None)
@given(
    offsets=st.lists(st.lists(st.floats(-0.12, 0.12), min_size=3, max_size=3), min_size=3, max_size=5),
    radius=st.lists(st.floats(0.0, 0.06), min_size=5, max_size=5),
    speed=st.one_of(st.none(), st.floats(0.05, 0.4)),
)
def test_random_blended_paths_keep_every_limit(offsets, radius, speed):
    P = np.array(offsets)
    if np.min(np.linalg.norm(np.diff(P, axis=0), axis=1)) < 0.01:
        return
    try:
        p = plan(ARM, _poses(P), blend_radius=np.array(radius[: len(P)]), cartesian_speed=speed,
                 translation_step=0.01)
    except (InfeasiblePathError, TimingError):
        return
    _assert_every_promise(p)
    # rests exactly at the stops and nowhere else inside a stretch
    speed_k = _speed_at_waypoints(p)
    inner = p.cartesian.stops[1:-1]
    assert np.all(speed_k[inner] < 1e-9)


def test_path_files_carry_blends_stops_and_arcs(tmp_path):
    f = tmp_path / "seam.toml"
    rows = [("[0.55, -0.1, 0.35]", ""), ("[0.55, 0.0, 0.35]", "blend_radius = 0.02"),
            ("[0.55, 0.1, 0.40]", "stop = true"), ("[0.55, 0.2, 0.35]", "via = [0.58, 0.15, 0.36]")]
    text = '[robot]\npreset = "iiwa14"\n[options]\ncartesian_speed = 0.1\nblend_radius = 0.01\n'
    for pos, extra in rows:
        text += f"[[waypoints]]\nposition = {pos}\nquaternion = [0, 1, 0, 0]\n{extra}\n"
    f.write_text(text)
    arm, W, kw = load_path_file(f)
    assert kw["blend_radius"].tolist() == [0.01, 0.02, 0.01, 0.01]
    assert kw["stop"] == [False, False, True, False] and list(kw["via"]) == [3]
    p = plan(arm, W, **kw)
    assert p.cartesian.n_stretches == 2 and p.cartesian.blend_radius[1] == 0.02
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("stop = true", 'stop = "yes"'))
    with pytest.raises(Exception, match=r"waypoints\[2\].stop must be true or false"):
        load_path_file(bad)
    bad.write_text(text.replace("blend_radius = 0.01", "blend_radius = -0.01"))
    with pytest.raises(Exception, match=r"options.blend_radius must be metres in \[0, 100\], got -0.01"):
        load_path_file(bad)
    bad.write_text(text.replace("via = [0.58, 0.15, 0.36]", "via = [0.55, 0.15, 0.375]"))  # on the line 2 -> 3
    with pytest.raises(Exception, match=r"waypoints\[3\].via: via\[3\] lies on the line") as info:
        load_path_file(bad)
    assert info.value.field == "waypoints[3].via"


def test_the_readme_blend_example_runs(tmp_path):
    from ..helpers import run_readme_block

    out = run_readme_block("## Continuous motion: blends, arcs, stops and a held process speed", tmp_path)
    assert out.returncode == 0, out.stderr
    assert "1 stretch(es)" in out.stdout and "TCP at 0.2 m/s over" in out.stdout


def test_the_speed_plot_marks_the_blends_and_the_slowdowns(tmp_path):
    from matplotlib.image import imread

    from planner.viz import plot_speed

    p = plan(ARM, _square(0.3), cartesian_speed=0.25, blend_radius=0.05)
    f = plot_speed(p, tmp_path / "speed.png")
    px = np.round(imread(f)[..., :3] * 255).reshape(-1, 3).astype(int)
    grey = np.all(np.abs(px - 217) <= 3, axis=1)  # the blends' shading (0.85 grey)
    red = (px[:, 0] > 200) & (px[:, 1] < 200) & (px[:, 1] > 120) & (np.abs(px[:, 1] - px[:, 2]) < 25)  # slowdowns
    assert grey.mean() > 0.01 and red.mean() > 0.01


def test_the_preview_draws_the_commanded_corners_of_a_blended_path():
    from planner.viz import build_scene

    from ..helpers import SceneRecorder

    blended, plain = SceneRecorder(), SceneRecorder()
    build_scene(blended, plan(ARM, _square(0.2), blend_radius=0.04, cartesian_speed=0.3))
    build_scene(plain, plan(ARM, _square(0.2)))
    assert "/paths/corners" in blended.names and "/paths/tcp" in blended.names
    assert "/paths/corners" not in plain.names


def test_the_cli_prints_the_share_at_the_process_speed_and_the_clipped_blends(tmp_path):
    f = tmp_path / "square.toml"
    corners = (np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]) - [0.5, 0.5, 0]) * 0.2 + T0[:3, 3]
    text = '[robot]\npreset = "iiwa14"\n[options]\ncartesian_speed = 0.2\nblend_radius = 0.15\n'
    for c in corners:
        text += f"[[waypoints]]\nposition = {c.tolist()}\nrpy_deg = [180, 0, 0]\n"
    f.write_text(text)
    out = cli("plan", f, "-o", tmp_path / "t.csv")
    assert out.returncode == 0, out.stderr
    assert "blend radius clipped to half the neighbouring segments at 2 waypoint(s)" in out.stdout
    assert "passes 2 waypoint(s) without stopping (0 stop(s) inside)" in out.stdout and "TCP at 0.2 m/s over" in out.stdout
    assert "dense polygon" not in out.stdout
    a = np.linspace(0, 2 * np.pi, 41)  # a 40-gon of 0.1 m radius: every blend clipped
    text = '[robot]\npreset = "iiwa14"\n[options]\ncartesian_speed = 0.1\nblend_radius = 0.05\n' + "".join(
        f"[[waypoints]]\nposition = {(T0[:3, 3] + 0.1 * np.array([np.cos(t) - 1, np.sin(t), 0])).tolist()}\nrpy_deg = [180, 0, 0]\n"
        for t in a)
    f.write_text(text)
    out = cli("plan", f, "-o", tmp_path / "t.csv")
    assert out.returncode == 0, out.stderr
    assert "at 39 waypoint(s)" in out.stdout and "a dense polygon: spline = true in [options]" in out.stdout


def test_the_weld_seam_example_plans():
    from pathlib import Path

    arm, W, kw = load_path_file(Path(__file__).resolve().parents[2] / "examples" / "weld_seam.toml")
    assert kw["via"] and kw["stop"][3] and kw["blend_radius"][4] == 0.02
    p = plan(arm, W, **kw)
    assert p.cartesian.n_stretches == 2 and p.report.share > 0.6
    ws = np.searchsorted(p.trajectory.s, p.cartesian.waypoint_s[[1, 2, 4]])
    assert np.all(np.linalg.norm(np.diff(arm.fk(p.trajectory.q)[:, :3, 3], axis=0), axis=1)[ws] / p.trajectory.dt > 0.01)


def test_a_tcp_still_too_fast_when_the_repairs_run_out_is_timed_by_the_fallback(monkeypatch):
    """If the filtered time law ends with the TCP above the process speed, that stretch is
    timed by the Ruckig fallback (constant limits within every cap), so the speed holds.

    Reaches one private name on purpose, as the Ruckig fallback test of test_timing.py does:
    no public input reliably leaves the repairs with the TCP too fast."""
    import planner.timing.parameterize as parameterize
    from planner import CartesianPath, follow_path, time_parameterize

    real = parameterize._filtered_time_law

    def too_fast(joints, law, max_repairs, speed_ratios=None):
        _, _, lengths = real(joints, law, max_repairs, speed_ratios)
        from scipy.interpolate import CubicSpline

        p = law.pieces[0]  # the same time law 2% faster (smoothly: the joints stay within their limits)
        law.pieces[0] = CubicSpline(np.arange(len(p)), p)(np.append(np.arange(0, len(p) - 1, 1.02), len(p) - 1))
        return None, False, lengths

    monkeypatch.setattr(parameterize, "_filtered_time_law", too_fast)
    cart = CartesianPath.from_poses(_square(0.2), blend_radius=0.04)
    tr = time_parameterize(ARM, follow_path(ARM, cart), cartesian_speed=0.05)  # slow: the joints keep a margin
    speed = cart.tcp_rate(tr.s) * np.abs(np.gradient(tr.s, tr.dt))
    assert speed.max() <= 1.005 * 0.05
    for k, lim in ((1, ARM.max_velocity), (2, ARM.max_acceleration), (3, ARM.max_jerk)):
        assert np.all(np.abs(np.diff(tr.q, k, axis=0)) / tr.dt**k <= 1.01 * lim)


def test_a_dwell_keeps_the_arm_at_rest_at_its_waypoint(tmp_path):
    W = _square(0.2)[:4]
    moving = plan(ARM, W, blend_radius=0.04, cartesian_speed=0.2)
    p = plan(ARM, W, blend_radius=0.04, cartesian_speed=0.2, dwell=[0, 0, 0.5, 0])  # a dwell makes waypoint 2 a stop
    assert p.cartesian.stops.tolist() == [True, False, True, True] and moving.cartesian.n_stretches == 1
    q = p.trajectory.q
    still = np.all(np.diff(q, axis=0) == 0, axis=1)
    edges = np.diff(np.concatenate(([0], still.astype(int), [0])))
    longest = int(np.max(np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)))
    assert longest >= 500  # 0.5 s at 1 kHz
    k = int(np.argmax(still))  # the rest is at waypoint 2 itself
    np.testing.assert_allclose(ARM.fk(q[k + 1]), p.cartesian.waypoints[2], atol=1e-9)
    assert p.trajectory.duration > moving.trajectory.duration + 0.5
    _assert_every_promise(p)
    from kinematics import InvalidArgumentError
    from planner import CartesianPath, follow_path, time_parameterize

    cart = CartesianPath.from_poses(W, blend_radius=0.04)
    with pytest.raises(InvalidArgumentError, match="dwell at waypoint 1: the motion passes it on a blend"):
        time_parameterize(ARM, follow_path(ARM, cart), dwell=[0, 0.5, 0, 0])
    with pytest.raises(InvalidArgumentError, match="dwell must be one number of seconds"):
        time_parameterize(ARM, follow_path(ARM, cart), dwell=[0, -1, 0, 0])
    f = tmp_path / "dwell.toml"
    rows = "".join(f"[[waypoints]]\nposition = {T[:3, 3].tolist()}\nrpy_deg = [180, 0, 0]\n" + ("dwell = 0.5\n" if i == 2 else "")
                   for i, T in enumerate(W))
    f.write_text('[robot]\npreset = "iiwa14"\n[options]\nblend_radius = 0.04\n' + rows)
    arm, W2, kw = load_path_file(f)
    assert kw["dwell"].tolist() == [0, 0, 0.5, 0]
