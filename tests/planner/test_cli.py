import subprocess
import sys


def _run(*args):
    return subprocess.run([sys.executable, "-m", "planner.cli", *args], capture_output=True, text=True, timeout=120)


def test_cli_ik_default_is_paper_case():
    out = _run("ik")
    assert out.returncode == 0, out.stderr
    assert "0.31     43.97    150.77" in out.stdout  # Table II row 1
    assert out.stdout.count("yes") >= 8


def test_cli_ik_unreachable_pose_reports():
    out = _run("ik", "--robot", "iiwa14", "--pose", *"1 0 0 3 0 1 0 0 0 0 1 0 0 0 0 1".split())
    assert out.returncode == 2
    assert "unreachable" in out.stderr
