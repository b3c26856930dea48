"""Replay a gait in Meshcat: live in a browser, or as a self-contained HTML animation.

The scene holds the links with the URDF's primitive shapes, the ground, the four muscles
as segments between their attachment points coloured by tension (red shades pull, blue
shades push, darker for larger magnitude), the ground reaction as an arrow during stance,
and the planned path of the centre of mass. ``steps`` > 1 strings consecutive steps
together, the legs alternating and the robot moving forward by the step length each time.

meshcat is optional (``pip install biped_hill[replay]``) and imported on use. The live
server (:class:`MeshcatServer`) listens on 127.0.0.1 only and is always stopped when the
replay ends, Ctrl-C included.
"""

from __future__ import annotations

import contextlib
import io
import logging
import math
import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from . import jets
from .actuation import site_positions
from .errors import BipedHillError, ParameterError
from .gait import ArrangementResult, GaitResult
from .model import Robot, com_jet, load_robot
from .muscle import attachment_points
from .params import check_type
from .plan import swap_legs

log = logging.getLogger(__name__)

FPS = 60
LEVELS = 5  # colour intensity levels per sign of the tension
PULL = np.array([0.85, 0.1, 0.1])  # tension
PUSH = np.array([0.1, 0.25, 0.9])  # compression
GRF_SCALE = 0.5 / 650.0  # metres of arrow per newton (half a metre per body weight)
CAMERA_DISTANCE = 2.0  # m, from the side
VIEW_AHEAD = 0.15  # m: the view centre is this far ahead of the hip ...
VIEW_HEIGHT = 0.5  # m: ... and at this height


def _meshcat():
    try:
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            import meshcat
            import meshcat.animation
            import meshcat.geometry
    except ImportError as exc:  # pragma: no cover - exercised only without meshcat
        raise BipedHillError("replay needs meshcat: pip install 'biped_hill[replay]' (or pip install meshcat)") from exc
    return meshcat


# ---------------------------------------------------------------------------- what is shown
@dataclass(frozen=True)
class ReplayFrames:
    """The animation, sampled at FPS frames per second of wall-clock time.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Gait time of each frame, s (from the start of the first step).
    q : ndarray, shape (n, 6)
        Configurations with the physical leg order (legs swapped on odd steps), m, rad.
    muscle_ends : ndarray, shape (n, 4, 2, 2)
        Both ends (x, z) of muscles 1..4 (roles of the step they belong to), m.
    tension : ndarray, shape (n, 4)
        Muscle tensions, N.
    grf : ndarray, shape (n, 2)
        Ground reaction (x, z), N (zero in flight).
    toe : ndarray, shape (n, 2)
        Where the ground reaction acts (the stance toe), m.
    stance : ndarray of bool, shape (n,)
    com_path : ndarray, shape (m, 2)
        The planned centre of mass over all steps, m.
    duration : float
        Wall-clock length of the animation, s.
    """

    t: np.ndarray
    q: np.ndarray
    muscle_ends: np.ndarray
    tension: np.ndarray
    grf: np.ndarray
    toe: np.ndarray
    stance: np.ndarray
    com_path: np.ndarray
    duration: float


def _check_playback(speed, steps) -> None:
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ParameterError("steps", steps, "must be a positive integer")
    if isinstance(speed, bool) or not (isinstance(speed, int | float) and math.isfinite(speed) and speed > 0):
        raise ParameterError("speed", speed, "must be a finite number > 0")


MAX_FRAMES = 200_000  # about 55 min at 60 frames per second


def _check_frames(result, steps: int, speed: float, fps: int = FPS) -> int:
    """Frames per step; ParameterError when the whole animation would exceed MAX_FRAMES."""
    check_type("result", result, (GaitResult, ArrangementResult), optional=False)
    t_step = float(result.plan.flight.t[-1])
    per_step = t_step / speed * fps
    total = steps * per_step
    if not total <= MAX_FRAMES:
        raise ParameterError(
            "steps / speed",
            (steps, speed),
            f"{total:.3g} frames at {fps} fps; at most {MAX_FRAMES} can be shown",
            f"{steps} / {speed:g}",
        )
    return max(2, int(math.ceil(per_step)))


def replay_frames(result, robot: Robot, steps: int = 1, speed: float = 1.0, fps: int = FPS) -> ReplayFrames:
    """Sample ``steps`` consecutive steps of a gait for display.

    Step k is the planned step moved forward by k step lengths, with the legs swapped on
    odd k. Between samples of the plan, positions are interpolated linearly.
    """
    _check_playback(speed, steps)
    if isinstance(fps, bool) or not isinstance(fps, int) or fps < 1:
        raise ParameterError("fps", fps, "must be a positive integer")
    n_step = _check_frames(result, steps, speed, fps)
    plan = result.plan
    L = plan.template.step_length
    t_plan = np.concatenate([plan.stance.t, plan.flight.t[1:]])
    q_plan = np.concatenate([plan.stance.q, plan.flight.q[1:]])
    tension_plan = np.concatenate([result.stance.forces.tension, result.flight.forces.tension[1:]])
    t_step = float(plan.flight.t[-1])
    local = np.linspace(0.0, t_step, n_step, endpoint=False)
    interp = lambda x: np.stack([np.interp(local, t_plan, x[:, k]) for k in range(x.shape[1])], axis=1)  # noqa: E731
    q_role = interp(q_plan)
    tension = interp(tension_plan)
    stance = local <= plan.stance.t[-1]
    grf = np.where(
        stance[:, None], interp(np.concatenate([result.dynamics.grf, np.zeros((len(plan.flight.t) - 1, 2))])), 0.0
    )
    if isinstance(result, ArrangementResult):  # any arrangement: every muscle between its two sites
        ends_role = np.stack([site_positions(robot, result.arrangement, q) for q in q_role])
    else:
        ends_role = attachment_points(robot, result.geometry, q_role)
    qs, ends, toes, ts = [], [], [], []
    for k in range(steps):
        shift = np.zeros(6)
        shift[0] = k * L
        q_k = q_role + shift
        qs.append(swap_legs(q_k) if k % 2 else q_k)
        e = ends_role.copy()
        e[..., 0] += k * L
        ends.append(e)
        toes.append(np.tile([k * L, 0.0], (len(local), 1)))
        ts.append(local + k * t_step)
    cx, cz = com_jet(robot.chain, jets.Jet(q_plan[None]))  # the planned COM, all samples at once
    one = np.stack([cx.value, cz.value], axis=1)
    com = np.concatenate([one + np.array([k * L, 0.0]) for k in range(steps)])
    return ReplayFrames(
        t=np.concatenate(ts),
        q=np.concatenate(qs),
        muscle_ends=np.concatenate(ends),
        tension=np.tile(tension, (steps, 1)),
        grf=np.tile(grf, (steps, 1)),
        toe=np.concatenate(toes),
        stance=np.tile(stance, steps),
        com_path=com,
        duration=steps * n_step / fps,
    )


def tension_levels(tension: np.ndarray, scale: float) -> np.ndarray:
    """Colour level of each tension: 0..LEVELS-1 pulling, LEVELS..2 LEVELS-1 pushing."""
    mag = np.clip(np.abs(tension) / scale, 0.0, 1.0) if scale > 0 else np.zeros_like(tension)
    level = np.minimum((mag * LEVELS).astype(int), LEVELS - 1)
    return np.where(tension >= 0.0, level, LEVELS + level)


def level_colour(level: int) -> np.ndarray:
    """RGB in [0, 1]: the base colour lightened for small magnitudes, darkened for large.

    Every level keeps a contrast of at least 5:1 against white (WCAG relative luminance), so
    low tensions show on the white background of the viewer, the GIF and printed slides.
    """
    base = PULL if level < LEVELS else PUSH
    u = ((level % LEVELS) + 1) / LEVELS
    light, dark = 0.8 * base + 0.2, 0.5 * base
    return (1.0 - u) * light + u * dark


def _hex(rgb) -> int:
    r, g, b = (int(round(255 * float(c))) for c in rgb[:3])
    return (r << 16) + (g << 8) + b


def _segment_transform(a, b):
    """Homogeneous transform putting a unit y-axis cylinder between a and b (x-z points); and its length."""
    a3, b3 = np.array([a[0], 0.0, a[1]]), np.array([b[0], 0.0, b[1]])
    d = b3 - a3
    length = float(np.linalg.norm(d))
    e2 = d / length if length > 0 else np.array([0.0, 0.0, 1.0])
    e3 = np.array([0.0, 1.0, 0.0])
    e1 = np.cross(e2, e3)
    T = np.eye(4)
    T[:3, :3] = np.stack([e1, e2, e3], axis=1)
    T[:3, 3] = 0.5 * (a3 + b3)
    return T, length


def _pinocchio_visualizer(robot: Robot, visual_model, node):
    """pinocchio.visualize.MeshcatVisualizer drawing ``visual_model`` under the meshcat ``node``."""
    import warnings

    from pinocchio.visualize import MeshcatVisualizer

    viz = MeshcatVisualizer(robot.model, None, visual_model)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        viz.initViewer(viewer=node)
        viz.loadViewerModel(rootNodeName="pinocchio")
    return viz


def _scaled(T: np.ndarray, scale) -> np.ndarray:
    """A placement with a mesh scale applied (as Pinocchio's visualizer does)."""
    from pinocchio.visualize.meshcat_visualizer import applyScalingOnHomegeneousTransform

    return applyScalingOnHomegeneousTransform(T, scale)


def build_scene(vis, result, robot: Robot | None = None, steps: int = 1, speed: float = 1.0, loop: bool = True):
    """Load the scene into a meshcat Visualizer and set its animation. Returns ReplayFrames."""
    mc = _meshcat()
    robot = robot or load_robot()
    frames = replay_frames(result, robot, steps, speed)
    gmodel = robot.visuals()
    g = mc.geometry
    vis.delete()
    vis["/Background"].set_property("top_color", [1.0, 1.0, 1.0])
    vis["/Background"].set_property("bottom_color", [0.93, 0.95, 1.0])
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    # Meshcat's orbit camera looks at the world origin: keep it on the side (-y), level with
    # the origin, and move the world instead, so that the hip stays in view
    vis["/Cameras/default"].set_transform(np.eye(4))
    vis["/Cameras/default/rotated/<object>"].set_property("position", [0.0, 0.0, CAMERA_DISTANCE])
    world = vis["world"]
    x_end = float(frames.q[-1, 0]) + 1.5
    world["ground"].set_object(g.Box([x_end + 3.0, 1.0, 0.02]), g.MeshLambertMaterial(color=0x8B6B4A))
    world["ground"].set_transform(pin.SE3(np.eye(3), np.array([(x_end - 1.5) / 2, 0.0, -0.011])).homogeneous)
    # the robot's visuals (primitives or meshes) through Pinocchio's own Meshcat loader
    viz = _pinocchio_visualizer(robot, gmodel, world["robot"])
    gdata = viz.visual_data
    links = [viz.getViewerNodeName(obj, pin.GeometryType.VISUAL) for obj in gmodel.geometryObjects]
    scales = [obj.meshScale for obj in gmodel.geometryObjects]
    # muscles: one pre-coloured segment per colour level, exactly one visible per frame
    scale = float(np.max(np.abs(frames.tension))) if frames.tension.size else 1.0
    levels = tension_levels(frames.tension, scale)
    for i in range(frames.muscle_ends.shape[1]):
        for lv in range(2 * LEVELS):
            node = world["muscles"][f"muscle_{i + 1}"][f"level_{lv}"]
            node.set_object(g.Cylinder(1.0, 0.012), g.MeshLambertMaterial(color=_hex(level_colour(lv))))
    # ground reaction arrow: shaft and head
    world["grf"]["shaft"].set_object(g.Cylinder(1.0, 0.01), g.MeshLambertMaterial(color=0x2E8B57))
    world["grf"]["head"].set_object(
        g.Cylinder(0.06, radiusTop=0.0, radiusBottom=0.03), g.MeshLambertMaterial(color=0x2E8B57)
    )
    # planned centre-of-mass path (slightly in front of the robot so that it is not hidden)
    pts = np.stack([frames.com_path[:, 0], np.full(len(frames.com_path), -0.05), frames.com_path[:, 1]])
    world["com_path"].set_object(
        g.Line(g.PointsGeometry(pts.astype(np.float32)), g.LineBasicMaterial(color=0x000000, linewidth=2))
    )
    # the animation
    anim = mc.animation.Animation(default_framerate=FPS)
    for f in range(len(frames.t)):
        pin.updateGeometryPlacements(robot.model, robot.data, gmodel, gdata, frames.q[f])
        with anim.at_frame(vis, f) as frame:
            w = frame["world"]
            view = np.eye(4)
            view[:3, 3] = [-frames.q[f, 0] - VIEW_AHEAD, 0.0, -VIEW_HEIGHT]
            w.set_transform(view)
            for name, placement, scale in zip(links, gdata.oMg, scales, strict=True):
                w["robot"][name].set_transform(_scaled(placement.homogeneous, scale))
            for i in range(frames.muscle_ends.shape[1]):
                T, length = _segment_transform(*frames.muscle_ends[f, i])
                for lv in range(2 * LEVELS):
                    node = w["muscles"][f"muscle_{i + 1}"][f"level_{lv}"]
                    node.set_transform(T)
                    node.set_property("scale", "vector3", [1.0, max(length, 1e-6), 1.0])
                    node.set_property("visible", "boolean", bool(levels[f, i] == lv))
            force = frames.grf[f]
            on = bool(frames.stance[f] and np.hypot(*force) > 1e-6)
            tip = frames.toe[f] + force * GRF_SCALE
            T, length = _segment_transform(frames.toe[f], tip if on else frames.toe[f] + np.array([0.0, 1e-3]))
            w["grf"]["shaft"].set_transform(T)
            w["grf"]["shaft"].set_property("scale", "vector3", [1.0, max(length, 1e-6), 1.0])
            w["grf"]["shaft"].set_property("visible", "boolean", on)
            H = T.copy()
            H[:3, 3] = np.array([tip[0], 0.0, tip[1]]) + 0.03 * H[:3, 1]
            w["grf"]["head"].set_transform(H)
            w["grf"]["head"].set_property("visible", "boolean", on)
    vis.set_animation(anim, play=True, repetitions=10_000 if loop else 1)
    return frames


# ---------------------------------------------------------------------------- the live server
def _die_with_parent():  # pragma: no cover - runs in the child before exec
    try:
        import ctypes

        ctypes.CDLL("libc.so.6").prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except Exception:
        pass


class MeshcatServer:
    """A loopback-only Meshcat server in a child process, stopped on exit.

    Use as a context manager::

        with MeshcatServer() as server:
            vis = server.visualizer
            print(server.web_url)
    """

    def __init__(self, startup_timeout: float = 20.0):
        self.startup_timeout = startup_timeout
        self.process = None
        self.zmq_url = self.web_url = None
        self.visualizer = None

    def start(self) -> MeshcatServer:
        mc = _meshcat()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "biped_hill.meshcat_server"],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            preexec_fn=_die_with_parent if sys.platform.startswith("linux") else None,
        )
        deadline = time.monotonic() + self.startup_timeout
        try:
            while self.web_url is None:
                line = self.process.stdout.readline()
                if not line:
                    raise BipedHillError("replay: the Meshcat server exited before it was ready")
                if m := re.match(r"^zmq_url=(.*)$", line.strip()):
                    self.zmq_url = m.group(1)
                if m := re.match(r"^web_url=(.*)$", line.strip()):
                    self.web_url = m.group(1)
                if time.monotonic() > deadline:
                    raise BipedHillError("replay: the Meshcat server did not start in time")
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL itself
                self.visualizer = mc.Visualizer(zmq_url=self.zmq_url)
        except BaseException:
            self.stop()
            raise
        return self

    def stop(self) -> None:
        p, self.process = self.process, None
        if p is None:
            return
        if p.poll() is None:
            p.terminate()
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        if p.stdout:
            p.stdout.close()

    def __enter__(self) -> MeshcatServer:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()


def replay(
    result,
    robot: Robot | None = None,
    speed: float = 1.0,
    loop: bool = False,
    steps: int = 1,
    wait_for_viewer: float = 60.0,
    server: MeshcatServer | None = None,
):
    """Play a gait in a browser through a live Meshcat server.

    Prints the URL, waits up to ``wait_for_viewer`` s for a browser to connect (0: do not
    wait), plays the animation in real time (``speed`` times slower or faster) once, or
    until Ctrl-C with ``loop``, and stops the server. Returns the ReplayFrames shown.

    The URL and what happens are logged at INFO level on the ``biped_hill.replay`` logger
    (``logging.basicConfig(level=logging.INFO)`` shows them; the CLI prints them).
    """
    _check_playback(speed, steps)
    _check_frames(result, steps, speed)
    robot = robot or load_robot()
    own = server is None
    server = server or MeshcatServer()
    previous = signal.getsignal(signal.SIGTERM)

    def _terminate(signum, frame):
        raise KeyboardInterrupt

    try:
        if own:
            server.start()
        signal.signal(signal.SIGTERM, _terminate)
        log.info("Meshcat viewer: %s", server.web_url)
        if wait_for_viewer > 0:
            log.info("waiting up to %g s for a browser to open it ...", wait_for_viewer)
            if not _wait_for_viewer(server, wait_for_viewer):
                log.info(
                    "no browser connected within %g s; playing anyway "
                    "(a browser that opens the URL now still gets the scene)",
                    wait_for_viewer,
                )
        frames = build_scene(server.visualizer, result, robot, steps, speed, loop)
        if loop:
            log.info("playing in a loop; Ctrl-C stops")
            while True:
                time.sleep(1.0)
        time.sleep(frames.duration + 0.5)
        return frames
    except KeyboardInterrupt:
        log.info("stopped")
        return None
    finally:
        signal.signal(signal.SIGTERM, previous)
        if own:
            server.stop()


def _wait_for_viewer(server: MeshcatServer, timeout: float, poll: float = 0.1) -> bool:
    """Whether a browser connected to ``server`` within ``timeout`` seconds.

    Asks the server how many browsers are connected (its ``viewers`` command answers at
    once) until one is or the time is up, so the visualizer's request-reply socket is
    never left waiting for an answer.
    """
    window = server.visualizer.window
    deadline = time.monotonic() + timeout
    while True:
        window.zmq_socket.send(b"viewers")
        if int(window.zmq_socket.recv().decode() or 0) > 0:
            return True
        if time.monotonic() >= deadline:
            return False
        time.sleep(min(poll, max(0.0, deadline - time.monotonic())))


def export_html(
    result, path, robot: Robot | None = None, speed: float = 1.0, steps: int = 1, loop: bool = True
) -> Path:
    """Write a self-contained HTML animation of the gait (Meshcat's static export).

    The page inlines three.js and every scene command; it needs no server or network.
    """
    from .files import atomic_write, check_output_file

    _check_playback(speed, steps)
    _check_frames(result, steps, speed)
    check_output_file(path, "path")
    with MeshcatServer() as server:
        build_scene(server.visualizer, result, robot, steps, speed, loop)
        page = server.visualizer.static_html()
    return atomic_write(Path(path), lambda p: p.write_text(page, encoding="utf-8"))


# ---------------------------------------------------------------------------- GIF / MP4
MOVIE_FPS = 30


def _movie_writer(path: Path, fps: int):
    """The matplotlib writer for ``path``: Pillow for .gif, ffmpeg for .mp4 (when installed)."""
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise ParameterError("path", str(path), "an .mp4 needs ffmpeg on the PATH (write a .gif instead)")
        return animation.FFMpegWriter(fps=fps)
    raise ParameterError("path", str(path), "must end in .gif or .mp4")


def check_movie_path(path) -> Path:
    """Raise ParameterError now if ``path`` cannot be written as a movie (suffix, ffmpeg)."""
    from .figures import _pyplot

    _pyplot()
    path = Path(path)
    _movie_writer(path, MOVIE_FPS)
    return path


def export_movie(
    result, path, robot: Robot | None = None, speed: float = 1.0, steps: int = 1, fps: int = MOVIE_FPS, dpi: int = 80
) -> Path:
    """Write the stick figure of the gait as an animated GIF (or an MP4 when ffmpeg is installed).

    The same content as the live replay, in the x-z plane: links, ground, the four muscles
    in their tension colours (:func:`level_colour`), the ground reaction in stance and the
    planned COM path; the view follows the hip. For slides and papers.

    Parameters
    ----------
    path : str or Path
        ``.gif`` (Pillow, installed with matplotlib) or ``.mp4`` (needs ffmpeg).
    speed, steps : as for :func:`replay`.
    fps : int
        Frames per second of the movie.
    """
    from matplotlib import animation

    path = check_movie_path(path)
    if isinstance(fps, bool) or not isinstance(fps, int) or not 1 <= fps <= 120:
        raise ParameterError("fps", fps, "must be an integer in [1, 120]")
    robot = robot or load_robot()
    frames = replay_frames(result, robot, steps, speed, fps)
    from .figures import _pyplot

    plt = _pyplot()
    m, d = robot.model, robot.data
    hips = [m.getJointId(n) for n in ("hip_1", "hip_2")]
    knees = [m.getJointId(n) for n in ("knee_1", "knee_2")]
    scale = float(np.max(np.abs(frames.tension))) if frames.tension.size else 1.0
    levels = tension_levels(frames.tension, scale)
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=dpi)
    fig.subplots_adjust(0.01, 0.01, 0.99, 0.93)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.axhline(0.0, color="#8B6B4A", lw=3)
    ax.plot(frames.com_path[:, 0], frames.com_path[:, 1], color="black", lw=1.0, ls=":")
    legs = [ax.plot([], [], "-o", color=c, lw=4, ms=5)[0] for c in ("#444444", "#888888")]
    torso = ax.plot([], [], color="#444444", lw=6)[0]
    muscles = [ax.plot([], [], lw=2.5, solid_capstyle="round")[0] for _ in range(frames.muscle_ends.shape[1])]
    grf = ax.annotate("", xy=(0, 0), xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="#2E8B57", lw=2))
    title = ax.set_title("", fontsize=9)
    half_width, height = 1.0, 1.5

    def draw(f):
        q = frames.q[f]
        pin.framesForwardKinematics(m, d, q)
        hip = d.oMi[hips[0]].translation[[0, 2]]
        for leg in range(2):
            toe = d.oMf[robot.toe_ids[leg]].translation[[0, 2]]
            knee = d.oMi[knees[leg]].translation[[0, 2]]
            legs[leg].set_data([hip[0], knee[0], toe[0]], [hip[1], knee[1], toe[1]])
        torso.set_data([hip[0], hip[0]], [hip[1], hip[1] + 0.5])
        for i, line in enumerate(muscles):
            (ax_, az_), (bx_, bz_) = frames.muscle_ends[f, i]
            line.set_data([ax_, bx_], [az_, bz_])
            line.set_color(level_colour(int(levels[f, i])))
        on = bool(frames.stance[f] and np.hypot(*frames.grf[f]) > 1e-6)
        tip = frames.toe[f] + (frames.grf[f] * GRF_SCALE if on else 0.0)
        grf.xy, grf.xyann = tuple(tip), tuple(frames.toe[f])
        grf.set_visible(on)
        ax.set_xlim(hip[0] + VIEW_AHEAD - half_width, hip[0] + VIEW_AHEAD + half_width)
        ax.set_ylim(-0.05, height)
        title.set_text(f"t = {frames.t[f]:.3f} s")
        return [*legs, torso, *muscles, grf, title]

    anim = animation.FuncAnimation(fig, draw, frames=len(frames.t), blit=False)
    # through a temporary name that keeps the suffix (the writers pick the format from it)
    tmp = path.with_name(f".{path.stem}.tmp-{os.getpid()}{path.suffix}")
    try:
        anim.save(str(tmp), writer=_movie_writer(path, fps), dpi=dpi)
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()
    return path
