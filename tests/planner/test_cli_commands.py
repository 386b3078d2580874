"""Every armangle command: Ctrl-C through a subprocess, the others in this process
(``tests.helpers.cli``, ``planner.cli.main`` as the console script calls it; ``.ci/run`` runs
the console script ``armangle demo`` itself, as the README says)."""

import csv
import subprocess
import sys
from pathlib import Path

import pytest

from ..helpers import cli, two_waypoint_file

ROOT = Path(__file__).resolve().parents[2]


_run = cli


def test_demo_writes_trajectory_preview_and_plots(tmp_path):
    out = _run("demo", "--out", tmp_path / "demo")
    assert out.returncode == 0, out.stderr
    d = tmp_path / "demo"
    assert (d / "preview.html").stat().st_size > 100_000
    for name in ("joints.png", "feasibility.png", "rates.png", "speed.png"):
        assert (d / "plots" / name).stat().st_size > 10_000
    with open(d / "trajectory.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][0] == f"# armangle-trajectory-2 rows={len(rows) - 4}"  # the row count, robot, units, header
    assert rows[1][0].startswith("# robot: {") and rows[2][0].startswith("# t_s = time_from_start")
    rows = rows[3:]
    assert rows[0][:3] == ["t_s", "q1_rad", "q2_rad"] and rows[0][30:33] == ["psi_rad", "psi_reference", "branch"]
    assert rows[0][33:] == ["e1_rad", "kuka_status", "kuka_turn"]  # the demo's arm is an iiwa14
    assert len(rows[0]) == 36 and len(rows) > 1000
    assert "planned" in out.stdout and "[armangle]" in out.stderr  # progress on stderr


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """``armangle plan`` of the example path file with every output, run once for the module."""
    d = tmp_path_factory.mktemp("plan")
    out = _run("plan", str(ROOT / "examples" / "pick_and_place.toml"), "-o", str(d / "t.yaml"), "--html", str(d / "p.html"),
               "--plots", str(d / "plots"))
    return out, d


def test_plan_example_file(planned):
    out, d = planned
    assert out.returncode == 0, out.stderr
    assert (d / "t.yaml").exists() and (d / "p.html").exists() and (d / "plots" / "rates.png").exists()
    assert "<title>iiwa14: pick_and_place.toml, " in (d / "p.html").read_text()  # the preview names robot and path


@pytest.mark.parametrize(
    "text,field",
    [
        ('[robot]\npreset = "iiwa14"\nspeed = 3\n[[waypoints]]\nposition=[0.5,0,0.5]\nquaternion=[0,1,0,0]\n[[waypoints]]\nposition=[0.5,0.2,0.5]\nquaternion=[0,1,0,0]\n', "'speed'"),
        ('[robot]\npreset = "iiwa14"\n[[waypoints]]\nposition=[0.5,0,0.5]\nquaternoin=[0,1,0,0]\n[[waypoints]]\nposition=[0.5,0.2,0.5]\nquaternion=[0,1,0,0]\n', "'quaternoin'"),
        ('[robot]\npreset = "iiwa14"\n[[waypoints]]\nposition=[0.5,0,0.5]\nquaternion=[0,1,0,0]\n[[waypoints]]\nposition=[0.5,0.2]\nquaternion=[0,1,0,0]\n', "waypoints[1].position"),
        ('[robot]\npreset = "iiwa14"\n[[waypoints]]\nposition=[0.5,0,0.5]\nquaternion=[0,1,0,0]\n[[waypoints]]\nposition=[0.5,0.2,0.5]\nquaternion=[0,1,0,0]\n[options]\nspeed_scale="fast"\n', "options.speed_scale"),
    ],
)
def test_plan_reports_a_wrong_field_by_name(tmp_path, text, field):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    out = _run("plan", str(f), "-o", str(tmp_path / "t.csv"))
    assert out.returncode == 2
    assert field in out.stderr, out.stderr


def test_plan_infeasible_path_reports(tmp_path):
    f = tmp_path / "far.json"
    f.write_text('{"robot": {"preset": "iiwa14"}, "waypoints": [{"position": [0.5, 0, 0.5], "quaternion": [0, 1, 0, 0]}, {"position": [1.8, 0, 0.5], "quaternion": [0, 1, 0, 0]}]}')
    out = _run("plan", str(f), "-o", str(tmp_path / "t.csv"))
    assert out.returncode == 3 and "waypoint 1 at (1.800, 0.000, 0.500) m is not reachable" in out.stderr


def test_ik_and_preview_commands(tmp_path, planned):
    out = _run("ik", "--psi", "60")
    assert out.returncode == 0 and "28.34" in out.stdout
    assert planned[0].returncode == 0, planned[0].stderr
    pv = _run("preview", str(planned[1] / "t.yaml"), "--html", str(tmp_path / "v.html"))
    assert pv.returncode == 0, pv.stderr
    assert (tmp_path / "v.html").stat().st_size > 100_000
    bad = _run("preview", str(tmp_path / "missing.csv"))
    assert bad.returncode == 2


def test_ctrl_c_ends_a_plan_with_one_line_and_exit_130(tmp_path):
    import signal
    import time

    f = tmp_path / "long.toml"
    f.write_text('[robot]\npreset = "iiwa14"\n[[waypoints]]\nposition = [0.55, -0.30, 0.35]\nquaternion = [0, 1, 0, 0]\n'
                 '[[waypoints]]\nposition = [0.55, 0.25, 0.35]\nquaternion = [0, 1, 0, 0]\n'
                 '[options]\ntranslation_step = 0.00002\n')  # 27.5k samples, 2-6 s of planning and 0.25 GB
    # (137k samples took 0.8 GB and 20 s, beside the browser tests slow enough to swap)
    proc = subprocess.Popen([sys.executable, "-m", "planner.cli", "plan", str(f), "-o", str(tmp_path / "t.csv")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = proc.stderr.readline()  # "[armangle] planning ...": past the imports, inside main's handler
    assert "planning" in first, first + proc.stderr.read()
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    err = first + err
    if proc.returncode == 0:  # finished before the signal: nothing to check
        return
    assert proc.returncode == 130, err
    lines = [ln for ln in err.splitlines() if not ln.startswith("[armangle]")]
    assert lines == ["armangle plan: interrupted"], err
    assert not (tmp_path / "t.csv").exists()


def test_a_path_file_sets_the_jump_threshold(tmp_path):
    from planner import plan
    from planner.io import load_path_file

    f = two_waypoint_file(tmp_path, "max_joint_step_deg = 0.5")
    arm, W, kw = load_path_file(f)
    assert kw["max_joint_step"] == pytest.approx(0.5 * 3.141592653589793 / 180)
    jp = plan(arm, W, **kw).path
    assert abs(jp.q[1:] - jp.q[:-1]).max() <= kw["max_joint_step"]  # (samples are inserted where a joint steps further)
    assert jp.n_samples > plan(arm, W, **{**kw, "max_joint_step": 0.2}).path.n_samples
    assert jp.found_by == "refined"
    out = cli("plan", str(f), "-o", str(tmp_path / "t.csv"))
    assert out.returncode == 0 and f"planned {jp.n_samples} samples on branch " in out.stdout and " (refined); " in out.stdout
    for bad in (0, 200):
        two_waypoint_file(tmp_path, f"max_joint_step_deg = {bad}")
        out = _run("plan", str(f), "-o", str(tmp_path / "t.csv"))
        assert out.returncode == 2 and "Traceback" not in out.stderr
        assert out.stderr.strip().splitlines() == [f"armangle plan: {f}: options.max_joint_step_deg must be in (0, 180], got {bad}"]


@pytest.mark.parametrize("field,value,bounds", [("cartesian_speed", "5000.0", "(0, 1000]"), ("dt", "1.0", "[1e-05, 0.05]"),
                                                ("speed_scale", "2.0", "(0, 1]"), ("translation_step", "-1.0", "(0, inf)"),
                                                ("joint_margin_deg", "-1", "[0, 180]"), ("min_sine", "1.0", "[0, 1)"),
                                                ("max_psi_step_deg", "0", "(0, 180]"), ("clearance_margin", "-0.01", "[0, inf)")])
def test_a_path_files_numbers_are_checked_against_their_ranges_before_planning(tmp_path, field, value, bounds):
    f = two_waypoint_file(tmp_path, f"{field} = {value}")
    out = _run("plan", str(f), "-o", str(tmp_path / "t.csv"))
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [f"armangle plan: {f}: options.{field} must be in {bounds}, got {value}"]
