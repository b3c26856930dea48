"""A loopback-only Meshcat server in a child process (biped_hill.meshcat_server), always stopped."""

from __future__ import annotations

import contextlib
import io
import re
import signal
import subprocess
import sys
import time

from ..errors import BipedHillError
from .scene import _meshcat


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
        vis, self.visualizer = self.visualizer, None
        if vis is not None:  # drop unsent scene commands: a socket left with them blocks the exit
            vis.window.zmq_socket.close(linger=0)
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
