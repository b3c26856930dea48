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

import logging
import signal
import time

from ..model import Robot, robot_or_shipped
from ..params import WAIT_FOR_VIEWER
from ..signals import sigterm_as_interrupt
from .export import MOVIE_FPS, check_movie_path, export_html, export_movie
from .frames import (
    FPS,
    LEVELS,
    MAX_FRAMES,
    ReplayFrames,
    _check_frames,
    _check_playback,
    level_colour,
    replay_frames,
    tension_levels,
)
from .scene import _meshcat, build_scene  # noqa: F401  (_meshcat: the CLI checks for meshcat before computing)
from .server import MeshcatServer

__all__ = [
    "FPS",
    "LEVELS",
    "MAX_FRAMES",
    "MOVIE_FPS",
    "MeshcatServer",
    "ReplayFrames",
    "build_scene",
    "check_movie_path",
    "export_html",
    "export_movie",
    "level_colour",
    "replay",
    "replay_frames",
    "tension_levels",
]

log = logging.getLogger(__name__)


def replay(
    result,
    *,
    robot: Robot | None = None,
    speed: float = 1.0,
    loop: bool = False,
    steps: int = 1,
    wait_for_viewer: float = WAIT_FOR_VIEWER,
    server: MeshcatServer | None = None,
):
    """Play a gait in a browser through a live Meshcat server.

    Prints the URL (``Meshcat viewer: http://127.0.0.1:PORT/static/``, on stdout), waits up to
    ``wait_for_viewer`` s (:data:`biped_hill.params.WAIT_FOR_VIEWER`) for a browser to connect (0: do not wait),
    plays the animation in real time (``speed`` times slower or faster) once, or until Ctrl-C
    with ``loop``, and stops the server. Returns the ReplayFrames shown (None when interrupted).
    ``robot``: the model the gait was planned with (default: the shipped biped5).

    What happens after the URL is logged at INFO level on the ``biped_hill.replay`` logger
    (``logging.basicConfig(level=logging.INFO)`` shows it; the CLI prints it).

    ``biped_hill.replay`` is this function; it carries :func:`export_html` and
    :func:`export_movie` as attributes (``biped_hill.replay.export_movie(result, "gait.gif")``).
    """
    _check_playback(speed, steps)
    _check_frames(result, steps, speed)
    robot = robot_or_shipped(robot)
    own = server is None
    server = server or MeshcatServer()
    try:
        if own:
            server.start()
        with sigterm_as_interrupt(signal.SIGINT) as received:
            print(f"Meshcat viewer: {server.web_url}", flush=True)
            if wait_for_viewer > 0:
                log.info("waiting up to %g s for a browser to open it ...", wait_for_viewer)
                if not _wait_for_viewer(server, wait_for_viewer):
                    log.info(
                        "no browser connected within %g s; playing anyway "
                        "(a browser that opens the URL now still gets the scene)",
                        wait_for_viewer,
                    )
            frames = build_scene(server.visualizer, result, robot, steps, speed, loop)
            if received:  # interrupted while the scene was sent, and the interrupt was lost there
                raise KeyboardInterrupt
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
        if own:
            server.stop()


# ``biped_hill.replay`` is this function (the package's top-level name), so the files it writes
# are reachable from it as from this subpackage: ``biped_hill.replay.export_movie(result, "gait.gif")``
replay.export_html = export_html
replay.export_movie = export_movie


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
