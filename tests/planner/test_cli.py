"""``armangle ik`` and the CLI's messages (in this process: :func:`tests.helpers.cli`)."""

from ..helpers import cli as _run


def test_cli_ik_default_is_paper_case():
    out = _run("ik")
    assert out.returncode == 0, out.stderr
    assert "0.31     43.97    150.77" in out.stdout  # Table II row 1
    assert "pose (the paper's Eq. (48))" in out.stdout and "1.4248" in out.stdout  # the pose is echoed
    assert out.stdout.count("[") >= 8  # every branch's feasible arm angles


def test_cli_ik_defaults_to_each_robots_own_pose():
    for robot in ("iiwa14", "iiwa7"):
        out = _run("ik", "--robot", robot)
        assert out.returncode == 0, out.stderr
        assert f"the {robot} at q = " in out.stdout and " yes " in out.stdout
        # an iiwa's rows with KUKA's E1, status and turn: row 3 is the example (A4 < 0 only)
        table = out.stdout.split("KUKA Sunrise redundancy of each row")[1].splitlines()
        assert table[4].split() == ["3", "0.00", "0b010", "0b0001000"]
    assert "KUKA" not in _run("ik").stdout  # not for the paper's arm


def test_cli_ik_unreachable_pose_reports():
    out = _run("ik", "--robot", "iiwa14", "--pose", *"1 0 0 3 0 1 0 0 0 0 1 0 0 0 0 1".split())
    assert out.returncode == 2
    assert "unreachable" in out.stderr


def test_cli_ik_with_no_solution_in_limits_says_where_to_look():
    # the iiwa14 straight up, turned about the base axis: psi = 180 deg sends q1/q3 beyond their limits
    out = _run("ik", "--robot", "iiwa14", "--pose", *"1 0 0 0.5 0 -1 0 0 0 0 -1 0.4 0 0 0 1".split(), "--psi", "179")
    assert out.returncode == 0, out.stderr
    assert " yes " not in out.stdout and "choose --psi inside a branch's feasible interval" in out.stdout
