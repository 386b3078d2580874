"""Previews in a real browser (headless Chromium) and plot PNGs checked for content."""

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from kinematics import iiwa14
from planner import plan
from planner.path import demo_waypoints, line_over_base
from planner.viz import save_plots, save_preview

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_browser = pytest.mark.skipif(
    CHROMIUM is None and os.environ.get("CI") != "true", reason="headless Chromium is not installed (CI installs it)"
)


@pytest.fixture(scope="module")
def small_plan():
    return plan(iiwa14(), demo_waypoints()[:3])


def _screenshot(html: Path, png: Path, attempts: int = 3):
    """Headless Chromium screenshot; the whole process group is killed on a time-out (its
    helper processes would otherwise keep pipes open), and a hung start is retried."""
    import signal

    assert CHROMIUM is not None, "CI must install Debian's chromium"
    for _ in range(attempts):
        profile = tempfile.mkdtemp()
        log = open(Path(profile).parent / (Path(profile).name + ".log"), "w")
        proc = subprocess.Popen(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={profile}", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             "--window-size=800,600", "--virtual-time-budget=4000", f"--screenshot={png}", html.resolve().as_uri()],
            stdout=subprocess.DEVNULL, stderr=log, start_new_session=True,
        )
        try:
            proc.wait(timeout=90)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        finally:
            log.close()
            try:
                os.killpg(proc.pid, signal.SIGKILL)  # leftover helpers
            except ProcessLookupError:
                pass
            shutil.rmtree(profile, ignore_errors=True)
        if proc.returncode == 0 and png.exists():
            break
    assert png.exists(), "headless Chromium produced no screenshot"
    import matplotlib.image as mpimg

    return mpimg.imread(png)[..., :3]


def _empty_scene_html(path: Path):
    import contextlib
    import io

    import meshcat

    with contextlib.redirect_stdout(io.StringIO()):
        vis = meshcat.Visualizer()
    try:
        vis["/Cameras/default/rotated/<object>"].set_property("position", [1.8, 1.1, 1.4])
        path.write_text(vis.static_html())
    finally:
        vis.window.server_proc.terminate()
        vis.window.server_proc.wait(timeout=10)


def test_saved_preview_is_self_contained(small_plan, tmp_path):
    html = tmp_path / "preview.html"
    save_preview(small_plan, html)
    text = html.read_text()
    assert "<script" in text and "http://" not in text.split("<script", 1)[1][:200]
    assert len(text) > 100_000  # viewer code and scene are inlined


@needs_browser
def test_preview_in_headless_chromium_shows_the_arm(small_plan, tmp_path):
    html = tmp_path / "preview.html"
    save_preview(small_plan, html)
    empty = tmp_path / "empty.html"
    _empty_scene_html(empty)
    shot = _screenshot(html, tmp_path / "arm.png")
    base = _screenshot(empty, tmp_path / "empty.png")
    assert shot.shape == base.shape
    diff = np.abs(shot - base).max(axis=-1) > 0.08
    assert diff.mean() > 0.002, f"only {diff.mean():.5f} of the pixels differ from an empty scene"
    # the differences sit where the arm stands (the middle of the view), not all over the frame
    h, w = diff.shape
    centre = diff[h // 6: 5 * h // 6, w // 6: 5 * w // 6]
    assert centre.sum() > 0.8 * diff.sum()
    # the arm's orange joint axes are visible
    orange = (shot[..., 0] > 0.75) & (shot[..., 1] > 0.35) & (shot[..., 1] < 0.7) & (shot[..., 2] < 0.35)
    assert orange.sum() > 20


def test_plots_have_content(tmp_path):
    import matplotlib.image as mpimg

    p = plan(iiwa14(), line_over_base())
    files = save_plots(p, tmp_path)
    assert [Path(f).name for f in files] == ["joints.png", "feasibility.png", "rates.png"]
    for f in files:
        img = mpimg.imread(f)[..., :3]
        non_white = (img < 0.95).any(axis=-1).mean()
        assert non_white > 0.03, f
    feas = mpimg.imread(files[1])[..., :3]
    line = (np.abs(feas[..., 0] - 0x1F / 255) < 0.08) & (np.abs(feas[..., 1] - 0x77 / 255) < 0.08) & (np.abs(feas[..., 2] - 0xB4 / 255) < 0.08)
    grey = (np.abs(feas - 0.7).max(axis=-1) < 0.12)
    assert line.sum() > 200  # the chosen psi(s)
    assert grey.mean() > 0.02  # shaded infeasible arm angles
    switch = (np.abs(feas[..., 0] - 1.0) < 0.1) & (np.abs(feas[..., 1] - 0x7F / 255) < 0.1) & (feas[..., 2] < 0.2)
    assert switch.sum() > 20  # reference switches marked (orange)


def test_live_preview_serves_on_localhost(small_plan):
    import urllib.request

    from planner.viz import preview, stop_preview

    url = preview(small_plan)
    try:
        assert url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(url, timeout=20) as resp:
            assert resp.status == 200 and b"<" in resp.read(200)
    finally:
        stop_preview(url)


def test_a_live_preview_ended_by_sigterm_leaves_no_server_behind(tmp_path, small_plan):
    import signal
    import sys
    import urllib.error
    import urllib.request

    f = tmp_path / "t.csv"
    small_plan.trajectory.save(f)
    proc = subprocess.Popen([sys.executable, "-m", "planner.cli", "preview", str(f), "--live"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert "live preview at http://127.0.0.1:" in line, proc.stderr.read()
        url = line.split(" at ")[1].split()[0]
        with urllib.request.urlopen(url, timeout=20) as resp:
            assert resp.status == 200
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
    with pytest.raises((urllib.error.URLError, ConnectionError, OSError)):  # the server is gone too
        urllib.request.urlopen(url, timeout=5)


def test_the_concept_figures_are_drawn_from_the_library(tmp_path):
    """examples/concepts_figure.py (the README's Concepts figures) runs and writes both PNGs."""
    import importlib.util
    from pathlib import Path

    script = Path(__file__).resolve().parents[2] / "examples" / "concepts_figure.py"
    spec = importlib.util.spec_from_file_location("concepts_figure", script)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    paths = mod.main([str(tmp_path)])
    assert len(paths) == 2
    for p in paths:
        data = Path(p).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
