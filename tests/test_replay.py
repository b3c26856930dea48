"""Replay: scene content, the HTML export, the live server's life cycle, a real browser."""

import base64
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

pytest.importorskip("meshcat")
umsgpack = pytest.importorskip("umsgpack")

from biped_hill.params import Geometry  # noqa: E402
from biped_hill.replay import LEVELS, MeshcatServer, export_html, replay_frames, tension_levels  # noqa: E402

from conftest import assert_close  # noqa: E402

SERVER_MODULE = "biped_hill.meshcat_server"


# every process this test session starts inherits this tag: the scan below sees only them,
# not the servers of another test suite running on the same machine (that made it flaky)
TAG = f"BIPED_HILL_TEST_TAG={os.getpid()}-{time.time_ns()}"
os.environ["BIPED_HILL_TEST_TAG"] = TAG.split("=", 1)[1]


def _servers() -> set[int]:
    """PIDs of running Meshcat servers started by this test session (even if orphaned)."""
    out = set()
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode()
                if SERVER_MODULE in cmd and TAG.encode() in (d / "environ").read_bytes().split(b"\0"):
                    out.add(int(d.name))
            except OSError:
                continue  # ended while we looked, or not ours to read
    return out


def _commands(html: str) -> list:
    """The Meshcat commands inlined in a static page (base64 msgpack data URIs)."""
    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)', html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


@pytest.fixture(scope="module")
def exported(tmp_path_factory, result):
    path = tmp_path_factory.mktemp("replay") / "gait.html"
    export_html(result, path, steps=2, speed=0.5)
    return path


def _animation(html):
    (anim,) = [c for c in _commands(html) if c.get("type") == "set_animation"]
    return {tuple(a["path"]) if isinstance(a["path"], list) else a["path"]: a["clip"] for a in anim["animations"]}


def test_exported_file_holds_the_keyframes_and_no_network_reference(exported, result, robot):
    html = exported.read_text()
    # no http(s) URL apart from XML namespace identifiers inside three.js (not fetched)
    urls = set(re.findall(r"https?://[^\s\"'<>)]+", html))
    assert all(u.startswith("http://www.w3.org/") for u in urls), urls
    assert "<script src" not in html and "<link" not in html
    clips = _animation(html)
    frames = replay_frames(result, robot, steps=2, speed=0.5)
    n = len(frames.t)
    link_clips = {p: c for p, c in clips.items() if "robot" in str(p)}
    assert len(link_clips) == 7  # torso, 2 thighs, 2 shins, 2 toes
    for clip in link_clips.values():
        tracks = {t["name"]: t for t in clip["tracks"]}
        assert set(tracks) == {".position", ".quaternion"}
        assert len(tracks[".position"]["keys"]) == n


def _clip(clips, *parts):
    for path, clip in clips.items():
        text = "/".join(path) if isinstance(path, tuple) else str(path)
        if text.endswith("/".join(parts)):
            return {t["name"]: [k["value"] for k in t["keys"]] for t in clip["tracks"]}
    raise KeyError(parts)


def test_muscle_segments_join_the_attachment_points(exported, result, robot):
    """Segment endpoints decoded from the exported keyframes equal the attachment points
    built here from Pinocchio's frames and the bone-extension geometry."""
    clips = _animation(exported.read_text())
    frames = replay_frames(result, robot, steps=2, speed=0.5)
    geo = result.geometry
    l_ex, dk, dh = geo.l_ex, geo.delta_k, geo.delta_h
    m, d = robot.model, robot.data
    for f in range(0, len(frames.t), 7):
        step = int(frames.t[f] // result.plan.flight.t[-1])
        q = frames.q[f]
        pin.framesForwardKinematics(m, d, q)
        # physical legs: on odd steps the stance leg (muscles 1, 2) is leg 2
        stance, swing = ("1", "2") if step % 2 == 0 else ("2", "1")
        pos = lambda name: d.oMf[m.getFrameId(name)].translation[[0, 2]]  # noqa: E731
        hip = q[:2]
        phi = {leg: q[2 if leg == "1" else 4] for leg in ("1", "2")}
        ext = lambda angle: l_ex * np.array([np.sin(angle), -np.cos(angle)])  # noqa: E731
        expected = [
            (pos(f"toe_{stance}"), pos(f"shin_{stance}") + ext(phi[stance] - dk)),  # A - B
            (pos(f"shin_{stance}"), hip + ext(-dh)),  # C - D
            (hip + ext(-dh), pos(f"shin_{swing}")),  # D - F
            (pos(f"shin_{swing}") + ext(phi[swing] - dk), pos(f"toe_{swing}")),  # P - S
        ]
        for i, (a, b) in enumerate(expected):
            level = int(tension_levels(frames.tension[f : f + 1, i : i + 1], np.abs(frames.tension).max())[0, 0])
            tr = _clip(clips, f"muscle_{i + 1}", f"level_{level}")
            assert tr[".visible"][f] is True
            c = np.array(tr[".position"][f])[[0, 2]]
            qx, qy, qz, qw = tr[".quaternion"][f]
            axis = pin.Quaternion(qw, qx, qy, qz).toRotationMatrix()[:, 1][[0, 2]]
            half = 0.5 * tr[".scale"][f][1] * axis
            assert_close(
                np.stack([c - half, c + half]),
                np.stack([a, b]),
                1e-5,
                f"muscle {i + 1} segment ends at frame {f} (t = {frames.t[f]:.4f} s)",
            )


def test_exactly_one_colour_level_per_muscle_is_visible(exported):
    clips = _animation(exported.read_text())
    for i in range(4):
        vis = np.array([_clip(clips, f"muscle_{i + 1}", f"level_{lv}")[".visible"] for lv in range(2 * LEVELS)])
        assert np.all(vis.sum(axis=0) == 1), f"muscle {i + 1}"


def test_tension_colours_have_two_signs_and_grow_with_magnitude():
    t = np.array([[-100.0, -1.0, 0.0, 1.0, 50.0, 100.0]])
    lv = tension_levels(t, 100.0)[0]
    assert list(lv[3:]) == sorted(lv[3:]) and lv[5] == LEVELS - 1 and lv[0] == 2 * LEVELS - 1
    assert all(x >= LEVELS for x in lv[:2]) and all(x < LEVELS for x in lv[2:])


def test_frames_move_forward_and_alternate_legs(result, robot):
    fr = replay_frames(result, robot, steps=3)
    L = result.plan.template.step_length
    n = len(fr.t) // 3
    assert_close(fr.q[n, 0] - fr.q[0, 0], L, 0.02, "hip advances one step length per step")
    assert_close(fr.q[n, 2:4], fr.q[0, 4:6], 0.05, "legs swap roles at the next step")
    assert np.all(fr.grf[~fr.stance] == 0.0) and np.all(fr.grf[fr.stance][:, 1] > 0.0)


def test_server_binds_loopback_only_and_handles_a_busy_port():
    busy = socket.socket()
    busy.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        busy.bind(("127.0.0.1", 7000))
        busy.listen(1)
        held = 7000
    except OSError:
        held = None  # already taken by someone else: the server must skip it all the same
    try:
        with MeshcatServer() as server:
            port = int(re.search(r":(\d+)/", server.web_url).group(1))
            assert port != 7000 or held is None
            assert server.web_url.startswith("http://127.0.0.1:")
            listening = Path("/proc/net/tcp").read_text().splitlines()[1:]
            ours = [
                ln.split() for ln in listening if ln.split()[3] == "0A" and int(ln.split()[1].split(":")[1], 16) == port
            ]
            assert ours and all(x[1].split(":")[0] == "0100007F" for x in ours), "web server not on 127.0.0.1 only"
            pid = server.process.pid
        assert pid not in _servers(), "the server outlived its context"
    finally:
        busy.close()


def _run_cli(*args, **kw):
    return subprocess.Popen(
        [sys.executable, "-m", "biped_hill.cli", "replay", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kw,
    )


def test_replay_command_leaves_no_server_behind():
    before = _servers()
    proc = _run_cli("--wait", "0", "--playback", "4", "--samples", "60")
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert "http://127.0.0.1:" in out
    time.sleep(0.3)
    assert _servers() - before == set()


def test_replay_without_a_browser_plays_anyway_and_stops_its_server():
    """No browser within --wait: a message, the animation, exit 0, no server left (was a ZMQError)."""
    before = _servers()
    proc = _run_cli("--wait", "1", "--playback", "4", "--samples", "60")
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert "Traceback" not in err and "ZMQError" not in err
    assert "no browser connected within 1 s" in out
    time.sleep(0.3)
    assert _servers() - before == set()


def test_wait_for_viewer_sees_a_connected_browser():
    """A websocket client stands in for the browser: the wait ends True, and the scene loads after."""
    import asyncio

    from tornado.websocket import websocket_connect

    from biped_hill.replay import _wait_for_viewer

    with MeshcatServer() as server:
        assert _wait_for_viewer(server, 0.3) is False
        ws_url = server.web_url.replace("http://", "ws://").replace("/static/", "/")

        async def connected_wait():
            conn = await websocket_connect(ws_url)
            try:
                start = time.monotonic()
                seen = await asyncio.to_thread(_wait_for_viewer, server, 10.0)
                return seen, time.monotonic() - start
            finally:
                conn.close()

        seen, waited = asyncio.run(connected_wait())
        assert seen is True and waited < 5.0
        server.visualizer["world/box"].set_transform(np.eye(4))  # the socket still works


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupted_replay_stops_its_server(sig):
    before = _servers()
    proc = _run_cli("--wait", "0", "--loop", "--samples", "60")
    try:
        line = proc.stdout.readline()
        assert "Meshcat viewer: http://127.0.0.1:" in line
        deadline = time.time() + 30
        while not (_servers() - before) and time.time() < deadline:
            time.sleep(0.1)
        assert _servers() - before, "the server did not start"
        time.sleep(1.0)
        proc.send_signal(sig)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0
    time.sleep(0.3)
    assert _servers() - before == set()


@pytest.mark.parametrize("delay", [0.1, 0.25])
def test_a_signal_while_the_scene_is_sent_still_stops_the_replay(delay):
    # the scene code (meshcat / Pinocchio's visualizer) can swallow the KeyboardInterrupt a
    # signal raises inside it; the replay must still stop instead of looping forever
    before = _servers()
    proc = _run_cli("--wait", "0", "--loop", "--samples", "60")
    try:
        assert "Meshcat viewer: http://127.0.0.1:" in proc.stdout.readline()
        time.sleep(delay)
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, f"SIGTERM {delay} s after the URL: exit {proc.returncode}"
    time.sleep(0.3)
    assert _servers() - before == set()


def test_bad_playback_parameters(tmp_path):
    from biped_hill.errors import ParameterError
    from biped_hill.gait import run_gait

    r = run_gait(geometry=Geometry())
    before = _servers()
    with pytest.raises(ParameterError, match="speed"):
        export_html(r, tmp_path / "never.html", speed=0.0)
    with pytest.raises(ParameterError, match="steps"):
        export_html(r, tmp_path / "never.html", steps=0)
    assert not (tmp_path / "never.html").exists()
    assert _servers() - before == set()


# ---------------------------------------------------------------------------- a real browser
def _chromium():
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed in CI (scripts/install-browser.sh should have installed it)")
        pytest.skip("chromium is not installed (run scripts/install-browser.sh as root)")
    return exe


def _screenshot(exe, page: Path, out: Path, budget_ms: int) -> np.ndarray:
    from matplotlib.image import imread

    profile = out.with_suffix(".profile")
    cmd = [
        exe,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--enable-unsafe-swiftshader",
        f"--user-data-dir={profile}",
        "--window-size=800,600",
        f"--virtual-time-budget={budget_ms}",
        f"--screenshot={out}",
        page.as_uri(),
    ]
    subprocess.run(cmd, check=True, capture_output=True, timeout=120)
    return imread(out)[..., :3]


def test_exported_animation_renders_and_plays_in_chromium(tmp_path, result):
    exe = _chromium()
    page = tmp_path / "gait.html"
    export_html(result, page, steps=2, speed=0.25)
    early = _screenshot(exe, page, tmp_path / "early.png", 800)
    h, w, _ = early.shape
    # the background is a white-to-pale-blue gradient; the robot stands in the middle of the view
    centre = early[int(0.2 * h) : int(0.7 * h), int(0.3 * w) : int(0.7 * w)]
    saturation = centre.max(axis=-1) - centre.min(axis=-1)
    robot_pixels = int(np.sum(saturation > 0.3))
    assert robot_pixels > 500, f"only {robot_pixels} coloured pixels where the robot stands"
    # a later frame must differ: the animation plays. On a loaded machine Chromium can take the
    # second screenshot before the animation has moved far (seen once beside a second job: 0.05 %
    # of pixels), so a still later frame is tried before failing; a page that never plays fails both
    for budget in (2600, 6000):
        late = _screenshot(exe, page, tmp_path / f"late{budget}.png", budget)
        changed = np.mean(np.abs(early - late).sum(axis=-1) > 0.1)
        if changed > 0.002:
            break
    seen = f"{100 * changed:.3f} % of pixels"
    assert changed > 0.002, f"the screenshots at 0.8 s and {budget / 1e3:g} s (virtual time) differ in only {seen}"


# ---------------------------------------------------------------------------- colours, GIF
def _contrast_on_white(rgb) -> float:
    c = np.asarray(rgb, dtype=float)
    c = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return 1.05 / (0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2] + 0.05)


def test_every_tension_colour_shows_on_white():
    from biped_hill.replay import level_colour

    contrasts = [_contrast_on_white(level_colour(lv)) for lv in range(2 * LEVELS)]
    assert min(contrasts) >= 4.5, [round(c, 2) for c in contrasts]
    for sign in (0, LEVELS):  # darker for larger magnitude
        assert contrasts[sign : sign + LEVELS] == sorted(contrasts[sign : sign + LEVELS])


def test_gif_export_has_one_frame_per_replay_frame_and_shows_the_muscles(tmp_path, result, robot):
    from PIL import Image

    from biped_hill.replay import export_movie, level_colour

    path = export_movie(result, tmp_path / "gait.gif", robot=robot, steps=2, fps=12)
    n = len(replay_frames(result, robot, steps=2, fps=12).t)
    with Image.open(path) as im:
        assert im.format == "GIF" and im.n_frames == n
        im.seek(n // 3)
        rgb = np.asarray(im.convert("RGB"), dtype=float) / 255.0
    colours = np.array([level_colour(lv) for lv in range(2 * LEVELS)])
    near = np.min(np.abs(rgb[:, :, None, :] - colours[None, None]).sum(axis=-1), axis=-1) < 0.08
    assert near.sum() > 50, f"only {int(near.sum())} pixels in muscle colours"
    assert not list(tmp_path.glob(".*tmp*"))


def test_movie_paths_are_checked_before_any_work(tmp_path):
    from biped_hill.errors import ParameterError
    from biped_hill.replay import check_movie_path

    with pytest.raises(ParameterError, match=r"must end in \.gif or \.mp4"):
        check_movie_path(tmp_path / "gait.avi")
    if shutil.which("ffmpeg") is None:
        with pytest.raises(ParameterError, match="ffmpeg"):
            check_movie_path(tmp_path / "gait.mp4")
    proc = subprocess.run(
        [sys.executable, "-m", "biped_hill", "replay", "--gif", str(tmp_path / "x.avi")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1 and ".gif or .mp4" in proc.stderr


def test_a_urdf_with_a_mesh_is_displayed_through_pinocchios_visualizer(tmp_path, result):
    """The torso as an STL mesh: the exported scene holds the mesh, animated like the links."""
    from biped_hill.model import default_urdf_path, load_robot

    (tmp_path / "torso.stl").write_text(
        "solid t\n"
        + "".join(
            f"facet normal 0 0 0\nouter loop\n{a}\n{b}\n{c}\nendloop\nendfacet\n"
            for a, b, c in [
                ("vertex 0 0 0", "vertex 0.1 0 0", "vertex 0 0.1 0"),
                ("vertex 0 0 0", "vertex 0 0.1 0", "vertex 0 0 0.5"),
                ("vertex 0 0 0", "vertex 0 0 0.5", "vertex 0.1 0 0"),
                ("vertex 0.1 0 0", "vertex 0 0 0.5", "vertex 0 0.1 0"),
            ]
        )
        + "endsolid t\n"
    )
    urdf = default_urdf_path().read_text().replace('<box size="0.12 0.2 0.5"/>', '<mesh filename="torso.stl"/>', 1)
    (tmp_path / "mesh.urdf").write_text(urdf)
    robot = load_robot(tmp_path / "mesh.urdf")
    page = export_html(result, tmp_path / "mesh.html", robot=robot)
    commands = _commands(page.read_text())
    torso = [c for c in commands if c.get("type") == "set_object" and c["path"].endswith("visuals/torso_0")]
    assert torso, "no torso object in the scene"
    assert "stl" in str(torso[0]["object"]).lower()
    assert any("torso_0" in str(p) for p in _animation(page.read_text()))


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not installed (an .mp4 needs it)")
def test_mp4_export_with_ffmpeg(tmp_path, result, robot):
    from biped_hill.replay import export_movie

    path = export_movie(result, tmp_path / "gait.mp4", robot=robot, fps=12)
    head = path.read_bytes()[:64]
    assert b"ftyp" in head and path.stat().st_size > 5_000
    probe = subprocess.run(
        ["ffmpeg", "-v", "error", "-i", str(path), "-f", "null", "-"], capture_output=True, text=True, timeout=60
    )
    assert probe.returncode == 0, probe.stderr
