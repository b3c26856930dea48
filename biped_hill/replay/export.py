"""A replay written to a file: Meshcat's self-contained HTML page, or a GIF / MP4 stick-figure movie."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import ParameterError
from ..model import Robot, robot_or_shipped
from .frames import GRF_SCALE, VIEW_AHEAD, _check_frames, _check_playback, level_colour, replay_frames, tension_levels
from .scene import build_scene
from .server import MeshcatServer


def export_html(
    result, path, *, robot: Robot | None = None, speed: float = 1.0, steps: int = 1, loop: bool = True
) -> Path:
    """Write a self-contained HTML animation of the gait (Meshcat's static export).

    The page inlines three.js and every scene command; it needs no server or network.
    ``robot``: the model the gait was planned with (default: the shipped biped5).
    """
    from ..files import atomic_write, check_output_file

    _check_playback(speed, steps)
    _check_frames(result, steps, speed)
    check_output_file(path, "path")
    robot = robot_or_shipped(robot)
    with MeshcatServer() as server:
        build_scene(server.visualizer, result, robot, steps, speed, loop)
        page = server.visualizer.static_html()
    return atomic_write(Path(path), lambda p: p.write_text(page, encoding="utf-8"))


MOVIE_FPS = 30


def _movie_writer(path: Path, fps: int, what: str = "path"):
    """The matplotlib writer for ``path``: Pillow for .gif, ffmpeg for .mp4 (when installed); a
    ParameterError names ``path`` as ``what`` (the argument or the command-line option)."""
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise ParameterError(what, str(path), "an .mp4 needs ffmpeg on the PATH (write a .gif instead)")
        return animation.FFMpegWriter(fps=fps)
    raise ParameterError(what, str(path), "must end in .gif or .mp4")


def check_movie_path(path, what: str = "path") -> Path:
    """Raise ParameterError now if ``path`` cannot be written as a movie (suffix, ffmpeg); the
    error names it as ``what`` (``"--mp4"`` on the command line)."""
    from ..figures import _pyplot

    _pyplot()
    path = Path(path)
    _movie_writer(path, MOVIE_FPS, what)
    return path


def export_movie(
    result, path, *, robot: Robot | None = None, speed: float = 1.0, steps: int = 1, fps: int = MOVIE_FPS, dpi: int = 80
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

    from ..files import atomic_write

    path = check_movie_path(path)
    if isinstance(fps, bool) or not isinstance(fps, int) or not 1 <= fps <= 120:
        raise ParameterError("fps", fps, "must be an integer in [1, 120]")
    robot = robot_or_shipped(robot)
    frames = replay_frames(result, robot, steps, speed, fps)
    from ..figures import _pyplot

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=dpi)
    draw = _movie_drawer(ax, robot, frames)
    anim = animation.FuncAnimation(fig, draw, frames=len(frames.t), blit=False)

    def write(tmp: Path) -> None:
        try:
            anim.save(str(tmp), writer=_movie_writer(path, fps), dpi=dpi)
        except subprocess.CalledProcessError as exc:  # ffmpeg failed (a full disk, among others)
            raise OSError(f"ffmpeg exited with status {exc.returncode}") from None

    try:  # through a temporary name that keeps the suffix (the writers pick the format from it)
        return atomic_write(path, write, keep_suffix=True)
    finally:
        plt.close(fig)


def _movie_drawer(ax, robot: Robot, frames):
    """Lay out the movie's axes (ground, COM path, empty artists) and return ``draw(f)``, which poses frame f."""
    fig = ax.figure
    m, d = robot.model, robot.data
    hips = [m.getJointId(n) for n in ("hip_1", "hip_2")]
    knees = [m.getJointId(n) for n in ("knee_1", "knee_2")]
    scale = float(np.max(np.abs(frames.tension))) if frames.tension.size else 1.0
    levels = tension_levels(frames.tension, scale)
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

    return draw
