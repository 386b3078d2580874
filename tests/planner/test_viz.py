"""Previews in a real browser (headless Chromium) and plot PNGs checked for content."""

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from kinematics import InvalidArgumentError, iiwa14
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


def _start_chromium(html: Path, mode: list, size: str, budget_ms: int):
    """Start headless Chromium on ``html`` in its own profile and process group."""
    profile = tempfile.mkdtemp()
    out = open(Path(profile).parent / (Path(profile).name + ".out"), "w+")
    proc = subprocess.Popen(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={profile}", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         f"--window-size={size}", f"--virtual-time-budget={budget_ms}", *mode, html.resolve().as_uri()],
        stdout=out, stderr=subprocess.DEVNULL, start_new_session=True,
    )
    return proc, profile, out


def _finish_chromium(proc, profile, out) -> str | None:
    """Wait for a started Chromium; its stdout, or None if it failed or hung (90 s). The whole
    process group is killed at the end (its helper processes would otherwise keep pipes open)."""
    import signal

    try:
        proc.wait(timeout=90)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # leftover helpers
        except ProcessLookupError:
            pass
        shutil.rmtree(profile, ignore_errors=True)
    out.seek(0)
    text = out.read()
    out.close()
    return text if proc.returncode == 0 else None


def _chromium_runs(jobs: list, size: str = "1280,800", budget_ms: int = 4000, attempts: int = 3) -> list:
    """Run headless Chromium once per ``(html, mode)`` job (``mode``: ``--screenshot=...`` or
    ``--dump-dom``), all at once (each mostly waits), and return their stdouts; a hung or failed
    start is retried."""
    assert CHROMIUM is not None, "CI must install Debian's chromium"
    texts = [None] * len(jobs)
    for _ in range(attempts):
        todo = [i for i, t in enumerate(texts) if t is None]
        started = [(i, _start_chromium(*jobs[i], size, budget_ms)) for i in todo]
        for i, run in started:
            texts[i] = _finish_chromium(*run)
        if all(t is not None for t in texts):
            return texts
    raise AssertionError("headless Chromium did not finish")


def _chromium(html: Path, mode: list, size: str = "1280,800", budget_ms: int = 4000) -> str:
    """One run of :func:`_chromium_runs`."""
    return _chromium_runs([(html, mode)], size, budget_ms)[0]


def _screenshots(htmls: list, pngs: list, size: str = "1280,800") -> list:
    """Screenshots after 0.5 s of virtual time (software WebGL renders every frame of it, so
    more costs seconds; the scene is loaded and drawn well before), taken at the same time."""
    import matplotlib.image as mpimg

    _chromium_runs([(h, [f"--screenshot={p}"]) for h, p in zip(htmls, pngs)], size, budget_ms=500)
    assert all(p.exists() for p in pngs), "headless Chromium produced no screenshot"
    return [mpimg.imread(p)[..., :3] for p in pngs]


def _with_script(html: Path, out: Path, script: str) -> Path:
    """A copy of the page ``html`` with ``script`` run after everything else."""
    text = html.read_text()
    head, sep, tail = text.rpartition("</body>")
    out.write_text(head + f"<script>{script}</script>" + sep + tail)
    return out


_HIDE_ARM = "".join(f'viewer.set_property(["meshcat", "{n}"], "visible", false);'
                    for n in ("links", "axes", "sew", "reference", "base", "paths"))


def test_a_bad_preview_title_is_a_typed_error(small_plan, tmp_path):
    from kinematics import InvalidArgumentError

    with pytest.raises(InvalidArgumentError, match="title must be a string"):
        save_preview(small_plan, tmp_path / "p.html", title=3)
    assert not (tmp_path / "p.html").exists()


def test_saved_preview_is_self_contained(preview_html):
    text = preview_html.read_text()
    assert "<script" in text and "http://" not in text.split("<script", 1)[1][:200]
    assert "https://" not in text.split("armangle-hud", 1)[1]  # the panel loads nothing either
    assert len(text) > 100_000  # viewer code and scene are inlined


def test_saving_a_preview_starts_no_process_and_opens_no_socket(small_plan, tmp_path, monkeypatch):
    """The page is written from a scene recorded in this process (meshcat's own export asks a
    server on 127.0.0.1 for it); the browser tests check that the page draws and animates."""
    import socket

    def refuse(*args, **kwargs):
        raise AssertionError("save_preview started a process or opened a socket")

    monkeypatch.setattr(subprocess, "Popen", refuse)
    monkeypatch.setattr(socket, "socket", refuse)
    page = Path(save_preview(small_plan, tmp_path / "p.html")).read_text()
    assert page.count("viewer.handle_command_bytearray") > 40 and "MeshCat.Viewer" in page


@pytest.fixture(scope="module")
def preview_html(small_plan, tmp_path_factory):
    html = tmp_path_factory.mktemp("preview") / "preview.html"
    save_preview(small_plan, html)
    return html


@needs_browser
def test_preview_in_headless_chromium_frames_the_arm(preview_html, tmp_path):
    """At 1280x800 the arm fills most of the view's height, in the middle of it; the floor
    lies under it (not a band at the horizon); the joint axes are visible."""
    html = preview_html
    shot, hidden = _screenshots([html, _with_script(html, tmp_path / "hidden.html", _HIDE_ARM)],
                                [tmp_path / "arm.png", tmp_path / "hidden.png"])
    assert shot.shape == hidden.shape == (800, 1280, 3)
    arm = np.abs(shot - hidden).max(axis=-1) > 0.08  # the arm's pixels: only the arm differs
    rows, cols = np.flatnonzero(arm.any(axis=1)), np.flatnonzero(arm.any(axis=0))
    assert arm.mean() > 0.05, f"the arm covers only {arm.mean():.3f} of the view"
    assert rows[-1] - rows[0] > 0.45 * 800, f"the arm is {rows[-1] - rows[0]} px tall of 800"
    assert 0.3 * 1280 < 0.5 * (cols[0] + cols[-1]) < 0.7 * 1280  # centred
    orange = (shot[..., 0] > 0.75) & (shot[..., 1] > 0.35) & (shot[..., 1] < 0.7) & (shot[..., 2] < 0.35)
    assert orange.mean() > 0.01
    floor = (np.abs(hidden - 0xC8 / 255).max(axis=-1) < 0.12) & (hidden[..., 2] - hidden[..., 0] < 0.1)
    assert floor[400:].mean() > 0.2, "no floor under the arm"


def _readout(dom: str, readout: str = "armangle-readout", button: str = "armangle-play") -> dict:
    """The panel's title, button and readout (t, duration, psi in degrees) in a dumped DOM
    (the elements of ids ``readout`` and ``button``)."""
    import re

    title = re.search(r'id="armangle-title"[^>]*>([^<]*)<', dom).group(1)
    button = re.search(rf'id="{button}"[^>]*>([^<]*)<', dom).group(1)
    text = re.search(rf'id="{readout}"[^>]*>([^<]*)<', dom).group(1)
    m = re.match(r"t = ([\d.]+) / ([\d.]+) s · ψ = (-?[\d.]+)° \((z|x)\) · branch ([+-]{3})", text)
    assert m, text
    return {"title": title, "button": button, "t": float(m[1]), "duration": float(m[2]), "psi": float(m[3]),
            "reference": m[4], "branch": m[5]}


@needs_browser
def test_preview_shows_title_time_psi_and_a_play_button(preview_html, small_plan, tmp_path):
    """The panel names the robot and the duration; while playing, the readout follows the
    animation with the trajectory's own ψ and branch; the button pauses and resumes it.

    meshcat's saved page applies its scene commands asynchronously (``fetch`` of data URLs), so
    the page records what the test checks at the moments that matter: once the animation is
    past 0.4 s, a copy of the readout and the button (playing), then the animator's
    ``playing`` right after a first click and after a second one 0.1 s later. (The button's
    label is redrawn every browser frame; headless Chromium's virtual time skips frames while
    it fast-forwards, so a later label would be stale. On a loaded machine the polling timer
    can first fire after the animation has ended, where the label rightly reads "Play": the
    page then restarts the animation and polls again.)"""
    tr = small_plan.trajectory
    script = ('const rec = {}; document.body.dataset.rec = "";'
              'function note(k, v) { rec[k] = v; document.body.dataset.rec = JSON.stringify(rec); }'
              'const btn = () => document.getElementById("armangle-play");'
              'const poll = setInterval(function () {'
              ' if (!window.viewer) return;'
              ' const a = viewer.animator;'
              ' if (a.time > a.duration - 0.3) { a.reset(); a.play(); return; }'  # the timer came late: again
              ' if (!a.playing || a.time < 0.4) return;'
              ' clearInterval(poll);'
              ' for (const id of ["armangle-readout", "armangle-play"]) {'
              '  const c = document.getElementById(id).cloneNode(true); c.id = "playing-" + id; document.body.appendChild(c); }'
              ' btn().click(); note("after_pause", viewer.animator.playing);'
              ' setTimeout(() => { btn().click(); note("after_resume", viewer.animator.playing); }, 100); }, 20);')
    page = _with_script(preview_html, tmp_path / "click.html", script)
    for budget in (5000, 10000, 20000):  # a loaded machine can take longer (virtual time) to load the scene
        dom = _chromium(page, ["--dump-dom"], budget_ms=budget)
        if 'id="playing-armangle-readout"' in dom and "after_resume" in dom:
            break
    r = _readout(dom, "playing-armangle-readout", "playing-armangle-play")
    assert r["title"] == f"iiwa14: 3 waypoints, {tr.duration:.2f} s" and r["duration"] == round(tr.duration, 2)
    assert r["button"] == "Pause" and 0.35 < r["t"] < tr.duration
    k = int(round(r["t"] / tr.dt))
    rate = np.max(np.abs(np.gradient(tr.psi, tr.dt)))  # the readout is of a frame up to 1/30 s off
    assert abs(r["psi"] - np.rad2deg(tr.psi[k])) < np.rad2deg(rate / 30 * 1.5) + 0.06
    assert r["reference"] == tr.reference[k] and r["branch"] == tr.branch[k]
    import html as html_mod
    import json
    import re

    rec = json.loads(html_mod.unescape(re.search(r'data-rec="([^"]*)"', dom).group(1)))
    assert rec == {"after_pause": False, "after_resume": True}, rec


def test_plots_have_content(tmp_path):
    import matplotlib.image as mpimg

    p = plan(iiwa14(), line_over_base())
    files = save_plots(p, tmp_path)
    assert [Path(f).name for f in files] == ["joints.png", "feasibility.png", "rates.png", "speed.png"]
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


def _meshcat_servers() -> int:
    """This process's running meshcat server children (from Linux's /proc)."""
    count = 0
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            cmdline = (stat.parent / "cmdline").read_bytes()
        except OSError:  # (ended meanwhile)
            continue
        count += fields[0] != "Z" and int(fields[1]) == os.getpid() and b"meshcat.servers" in cmdline
    return count


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process table from Linux's /proc")
def test_a_live_preview_of_bad_arguments_is_refused_before_a_server_starts(small_plan):
    """(a bad plan or visuals was found only after the server had started, which was then left
    running; visuals=3 raised a raw AttributeError, open_browser="no" opened a browser)"""
    from planner.viz import preview, stop_preview

    before = _meshcat_servers()
    for kwargs, match in ((dict(plan=3), "plan must be a Plan"), (dict(plan=small_plan, visuals=3), "visuals must be a UrdfVisuals"),
                          (dict(plan=small_plan, open_browser="no"), "open_browser must be True or False"),
                          (dict(plan=small_plan.trajectory, arm="iiwa14"), "arm must be an SRSArm")):
        with pytest.raises(InvalidArgumentError, match=match):
            preview(**kwargs)
    assert _meshcat_servers() == before
    with pytest.raises(InvalidArgumentError, match="url must be a preview's URL"):
        stop_preview(3)


def test_build_scene_checks_its_viewer_and_frame_rate(small_plan):
    import meshcat

    from planner.viz import build_scene

    class Recorder:  # a meshcat window that keeps the commands (no server)
        def __init__(self):
            self.sent = []

        def send(self, command):
            self.sent.append(command)

    for vis, fps, match in ((None, 30, "vis must be a meshcat.Visualizer"), (Recorder(), 0, r"fps must be an integer in \[1, 240\]"),
                            (Recorder(), 1.5, "fps must be an integer"), (Recorder(), 10**7, "fps must be an integer")):
        with pytest.raises(InvalidArgumentError, match=match):
            build_scene(vis if vis is None else meshcat.Visualizer(window=vis), small_plan, fps=fps)
    window = Recorder()
    build_scene(meshcat.Visualizer(window=window), small_plan, fps=240)
    assert len(window.sent) > 20


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process table from Linux's /proc")
def test_a_live_preview_ended_by_sigterm_leaves_no_server_behind(tmp_path, small_plan):
    import signal
    import sys
    import time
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
        servers = _meshcat_servers_of(proc.pid)
        assert servers, "no meshcat server process under the preview"
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
    # the server process is gone too (not its port: another test's server may take it up)
    deadline = time.monotonic() + 10
    while any(_alive(pid) for pid in servers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(pid) for pid in servers), "the meshcat server outlived the preview"


def _meshcat_servers_of(parent: int) -> list:
    """PIDs of the meshcat server processes whose parent is ``parent`` (Linux /proc)."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == parent and "meshcat.servers.zmqserver" in cmd:
            out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    """True if the process ``pid`` exists and is not a zombie (Linux /proc)."""
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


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
