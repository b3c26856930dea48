"""Reliability, round three (issue 27): memory from the sample count, schedulers that are not
Dask's, one-line refusals instead of tracebacks, and what can never be planned."""

import json
import time

import pytest

from biped_hill.cli import main
from biped_hill.errors import ParameterError
from biped_hill.params import Sampling
from biped_hill.sweep import PARTIAL, SweepGrid, run_sweep

SMALL = ["--theta-knee", "84", "66", "--l-ex", "0.15", "--samples", "40", "--jobs", "1"]


def _run(capsys, *argv):
    rc = main([str(a) for a in argv])
    return (rc, *capsys.readouterr())


def _one_line(err: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


# ---------------------------------------------------------------------------- 2. memory from the samples
def test_a_sweep_of_a_million_samples_is_refused_at_once_with_its_numbers(tmp_path, capsys):
    start = time.perf_counter()
    rc, out, err = _run(capsys, "sweep", "--out", tmp_path, "--samples", "1000000", "--jobs", "2")
    line = _one_line(err)
    assert rc == 2 and time.perf_counter() - start < 30, err
    # the default grid: 27 geometries a task, two processes; about 2 x (0.3 + 1e6 x 73 kB) GiB
    assert "samples = 1000000: 2 processes, each scoring 27 gaits of 1000000 samples per phase at once" in line
    assert "would need about 137 GiB of memory" in line, line
    assert not (tmp_path / PARTIAL).exists()  # refused before the checkpoint was written


def test_a_resume_of_a_checkpoint_of_a_million_samples_is_refused(tmp_path, capsys):
    # a checkpoint recorded with 10^6 samples, of an interrupted sweep with one task kept
    manifest = tmp_path / "c" / PARTIAL / "manifest.json"
    run_sweep(
        SweepGrid.from_degrees(theta_knee=(84.0, 66.0), l_ex=(0.15,)),
        Sampling(samples=40),
        jobs=1,
        checkpoint=manifest.parent,
    )
    m = json.loads(manifest.read_text())
    m["sampling"]["samples"] = 1_000_000
    manifest.write_text(json.dumps(m))
    (manifest.parent / "task-0000-000000000.npz").unlink()
    start = time.perf_counter()
    rc, out, err = _run(capsys, "sweep", "--resume", tmp_path / "c")
    line = _one_line(err)
    assert rc == 2 and time.perf_counter() - start < 30, err
    assert "samples = 1000000: scoring 9 gaits of 1000000 samples per phase at once would need about" in line


def test_the_estimate_grows_with_samples_gaits_and_processes():
    from biped_hill.limits import PROCESS_BYTES, SCORED_AT_ONCE, gait_memory

    one = gait_memory(400)
    assert PROCESS_BYTES < one < gait_memory(800) < gait_memory(800, 2) < gait_memory(800, 2, "biarticular")
    # a batch is scored a chunk at a time: more gaits than that need no more
    cap = SCORED_AT_ONCE["single"]
    assert gait_memory(400, cap) == gait_memory(400, 10 * cap) > gait_memory(400, cap - 1)
    # linear in the samples beyond the process itself
    assert gait_memory(2000, 27) - PROCESS_BYTES == pytest.approx(5 * (gait_memory(400, 27) - PROCESS_BYTES))


def test_a_sweep_picks_no_more_processes_than_fit_in_memory(monkeypatch):
    import biped_hill.limits as limits
    from biped_hill.sweep.engine import worker_count
    from biped_hill.sweep.tasks import _tasks

    grid, sampling = SweepGrid(), Sampling(samples=20000)
    tasks = _tasks(grid, sampling, None, None, 4096, "hip")
    per = limits.gait_memory(sampling.samples, 27)
    monkeypatch.setattr(limits.os, "cpu_count", lambda: 4)
    monkeypatch.setattr(limits, "memory_budget", lambda: 4 * per)
    assert worker_count(None, tasks, None, per) == 4
    monkeypatch.setattr(limits, "memory_budget", lambda: 2.5 * per)
    assert worker_count(None, tasks, None, per) == 2
    monkeypatch.setattr(limits, "memory_budget", lambda: 0.5 * per)
    assert worker_count(None, tasks, None, per) == 1
    with pytest.raises(ParameterError, match="samples = 20000: scoring 27 gaits of 20000 samples per phase"):
        run_sweep(grid, sampling, jobs=1)
    with pytest.raises(ParameterError, match="samples = 20000: 3 processes, each scoring 27 gaits"):
        run_sweep(grid, sampling, jobs=3)


@pytest.mark.parametrize(
    "argv, gaits",
    [
        (["gait", "--samples", "1000000"], "1 gait of 1000000"),
        (["gait", "--samples", "1000000", "--arrangement", "biarticular", "--x-a0", "0.05"], "1 gait of 1000000"),
        (["verify", "--samples", "1000000"], "1 gait of 1000000"),
        (["optimize", "--samples", "1000000"], "1 gait of 1000000"),
    ],
)
def test_one_gait_of_too_many_samples_is_refused_before_planning(capsys, monkeypatch, argv, gaits):
    import biped_hill.limits as limits
    import biped_hill.model as model

    monkeypatch.setattr(limits, "physical_memory", lambda: 2 * 2**30)  # a small machine: 1 GiB for a run
    monkeypatch.setattr(model, "load_robot", lambda *a, **k: pytest.fail("work started before the memory check"))
    rc, out, err = _run(capsys, *argv)
    line = _one_line(err)
    assert rc == 2 and f"samples = 1000000: scoring {gaits} samples per phase at once would need" in line, line
    assert "more than the 1 GiB (50% of this machine's)" in line


# ---------------------------------------------------------------------------- 6. schedulers that are not Dask's
SCHEDULER_RUN = """
import sys, time
import biped_hill.sweep.engine as engine
engine.DASK_CONNECT_TIMEOUT = "3s"
from biped_hill.cli import main
start = time.perf_counter()
rc = main(sys.argv[1:])
print(f"{time.perf_counter() - start:.2f}")
sys.exit(rc)
"""


class _Answering:
    """A TCP server on 127.0.0.1 that answers each connection with ``reply`` (b"": says nothing),
    or an HTTP server; stopped (with its connections) by close()."""

    def __init__(self, reply: bytes | None):
        import socket
        import threading

        self.reply, self.conns = reply, []
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(conn)
            try:
                if self.reply is None:  # an HTTP server: reads the request, answers at its end
                    conn.recv(65536)
                    conn.sendall(b"HTTP/1.0 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
                elif self.reply:
                    conn.sendall(self.reply)
            except OSError:
                pass

    def close(self):
        self.sock.close()
        for conn in self.conns:
            conn.close()


@pytest.mark.parametrize(
    "reply",
    [
        None,  # an HTTP server (answers once the request is complete; Dask's never is): hung
        b"",  # accepts and says nothing: hung
        b"HTTP/1.1 400 Bad Request\r\n\r\n",  # at once: read as a frame length of 3 EiB
        b"\xff" * 64 + b"garbage\r\n" * 10,  # a ValueError deep in the protocol
    ],
    ids=["http", "silent", "huge-length", "garbage"],
)
def test_a_scheduler_address_that_is_not_dask_is_one_line_within_the_connect_timeout(tmp_path, reply):
    import subprocess
    import sys

    pytest.importorskip("distributed")
    server = _Answering(reply)
    try:
        proc = subprocess.run(
            [sys.executable, "-c", SCHEDULER_RUN, "sweep", "--out", str(tmp_path), *SMALL]
            + ["--scheduler", f"tcp://127.0.0.1:{server.port}"],
            capture_output=True,
            text=True,
            timeout=120,
        )
    finally:
        server.close()
    line = _one_line(proc.stderr)
    assert proc.returncode == 2, proc.stderr
    assert f"scheduler = 'tcp://127.0.0.1:{server.port}'" in line and "Dask scheduler" in line, line
    # within the timeout once connecting starts (the message says so for the servers that never
    # answer); the bound on the whole command (imports included, on a loaded machine) only shows it ends
    assert float(proc.stdout.split()[-1]) < 3.0 + 30.0, f"took {proc.stdout.split()[-1]} s with a 3 s timeout"
    if reply == b"":  # nothing ever answers: the deadline decides
        assert "no Dask scheduler answered within 3 s" in line, line
    if reply is None:  # the HTTP server answers once it has read a request: whether Dask's first
        # bytes count as one depends on timing, so either refusal is right (each one line, exit 2)
        assert "no Dask scheduler answered within 3 s" in line or "cannot connect to a Dask scheduler" in line, line


# ---------------------------------------------------------------------------- 5. tracebacks
def _interrupted_sweep(folder):
    """A checkpoint folder of a small sweep, as an interrupted run leaves it (no final files)."""
    run_sweep(
        SweepGrid.from_degrees(theta_knee=(84.0, 66.0), l_ex=(0.15,)),
        Sampling(samples=40),
        jobs=1,
        checkpoint=folder / PARTIAL,
    )


@pytest.mark.parametrize(
    "given, shown",
    [
        (
            ["--physical"],
            "--physical (anchor com, clearance 0.02 m, strict rules: mu 1, max strain 0.1) differs "
            "from the resumed sweep's (anchor hip, no clearance, the paper's rules)",
        ),
        (
            ["--strict"],
            "--strict (strict rules: mu 1, max strain 0.1) differs from the resumed sweep's (the paper's rules)",
        ),
        (["--strict", "--mu", "0.5"], "--mu (strict rules: mu 0.5, max strain 0.1) differs"),
    ],
)
def test_a_resume_with_physical_options_is_refused_in_one_line(tmp_path, capsys, given, shown):
    _interrupted_sweep(tmp_path)
    rc, out, err = _run(capsys, "sweep", "--resume", tmp_path, *given)
    line = _one_line(err)
    assert rc == 2 and shown in line and "--resume keeps the recorded parameters" in line, line


def test_a_resume_with_rules_apart_beyond_six_digits_shows_every_digit(tmp_path, capsys):
    folder = tmp_path / PARTIAL
    from biped_hill.params import FeasibilityRules

    run_sweep(
        SweepGrid.from_degrees(theta_knee=(84.0,), l_ex=(0.15,)),
        Sampling(samples=40),
        jobs=1,
        checkpoint=folder,
        rules=FeasibilityRules(strict=True, mu=0.1),
    )
    rc, out, err = _run(capsys, "sweep", "--resume", tmp_path, "--strict", "--mu", "0.10000001")
    assert (
        rc == 2
        and "--mu (strict rules: mu 0.10000001, max strain 0.1) differs from the resumed sweep's "
        "(strict rules: mu 0.1, max strain 0.1)"
        in _one_line(err)
    ), err


LONG = "y" * 300


@pytest.mark.parametrize(
    "argv",
    [
        ["sweep", "--out", "{d}/" + LONG, *SMALL],
        ["sweep", "--out", "{d}/" + LONG + "/x", *SMALL],
        ["reproduce", "--out", "{d}/" + LONG + "/x", *SMALL],
        ["gait", "--out", "{d}/" + LONG, "--samples", "40"],
        ["gait", "--out", "{d}/" + LONG + "/x", "--samples", "40"],
        ["verify", "--plot", "{d}/" + LONG + "/x.png", "--samples", "40"],
        ["replay", "--html", "{d}/" + LONG + "/x.html", "--samples", "40"],
    ],
    ids=["sweep", "sweep-below", "reproduce-below", "gait", "gait-below", "verify-plot", "replay-html"],
)
def test_a_path_with_a_name_too_long_is_one_line_naming_it(tmp_path, capsys, argv):
    rc, out, err = _run(capsys, *(a.format(d=tmp_path) for a in argv))
    line = _one_line(err)
    assert rc == 2 and f"{tmp_path}/{LONG}" in line and "name longer than 255 bytes" in line, line
    assert list(tmp_path.iterdir()) == []


def test_a_path_longer_than_path_max_is_one_line(tmp_path, capsys):
    deep = "/".join(["z" * 200] * 25)  # every name fits, the whole does not
    rc, out, err = _run(capsys, "gait", "--out", f"{tmp_path}/{deep}", "--samples", "40")
    assert rc == 2 and "path longer than 4095 bytes" in _one_line(err), err


@pytest.mark.parametrize(
    "argv",
    [
        ["sweep", "--resume", "{d}/" + LONG],
        ["reproduce", "--resume", "{d}/" + LONG],
        ["gait", "--urdf", "{d}/" + LONG, "--samples", "40"],
        ["sweep", "--out", "{d}/o", "--urdf", "{d}/" + LONG, *SMALL],
    ],
    ids=["sweep-resume", "reproduce-resume", "gait-urdf", "sweep-urdf"],
)
def test_an_input_path_with_a_name_too_long_is_one_line(tmp_path, capsys, argv):
    rc, out, err = _run(capsys, *(a.format(d=tmp_path) for a in argv))
    line = _one_line(err)
    assert rc == 2 and f"{tmp_path}/{LONG}" in line and "too long" in line, line


def test_optimize_of_a_gait_that_cannot_be_planned_is_refused_before_the_search(capsys, monkeypatch):
    import biped_hill.optimize as optimize

    monkeypatch.setattr(optimize, "minimize_box", lambda *a, **k: pytest.fail("searched an unplannable gait"))
    rc, out, err = _run(capsys, "optimize", "--clearance", "0.95", "--samples", "40", "--maxiter", "1")
    line = _one_line(err)
    assert rc == 2 and "clearance = 0.95 m: the hip is only" in line, line


@pytest.mark.parametrize("seed", ["18446744073709551616", "4294967296", "-1"])
def test_optimize_refuses_a_seed_outside_the_generator_range(capsys, monkeypatch, seed):
    import biped_hill.model as model

    monkeypatch.setattr(model, "load_robot", lambda *a, **k: pytest.fail("work started before the seed was checked"))
    rc, out, err = _run(capsys, "optimize", "--seed", seed, "--samples", "40")
    line = _one_line(err)
    assert rc == 2 and f"seed = {seed}: must be an integer in [0, 4294967295]" in line, line


def test_optimize_accepts_the_largest_seed(capsys):
    rc, out, err = _run(
        capsys, "optimize", "--seed", "4294967295", "--samples", "40", "--maxiter", "1", "--popsize", "2"
    )
    assert rc == 0 and "seed 4294967295" in out, err


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_a_movie_on_a_full_disk_is_one_line_and_leaves_the_old_file(tmp_path, capsys, monkeypatch, suffix):
    import errno
    import os
    import shutil

    from matplotlib import animation

    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        pytest.skip("no ffmpeg")
    writer = animation.PillowWriter if suffix == ".gif" else animation.FFMpegWriter

    def full(self):  # the disk fills while the movie is written: half a file, then ENOSPC
        with open(self.outfile, "wb") as fh:
            fh.write(b"GIF89a half a movie")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(writer, "finish", full)
    movie = tmp_path / f"gait{suffix}"
    movie.write_bytes(b"the old movie")
    rc, out, err = _run(capsys, "replay", "--gif" if suffix == ".gif" else "--mp4", movie, "--samples", "40")
    line = _one_line(err)
    assert rc == 2 and f"{movie}: cannot write (No space left on device)" in line, line
    assert movie.read_bytes() == b"the old movie" and [p.name for p in tmp_path.iterdir()] == [movie.name]


def test_a_movie_goes_through_the_atomic_writer(tmp_path, result, robot, monkeypatch):
    import biped_hill.files as files
    from biped_hill.replay import export_movie

    written, real = [], files.atomic_write
    monkeypatch.setattr(files, "atomic_write", lambda p, write, **kw: written.append(p) or real(p, write, **kw))
    path = export_movie(result, tmp_path / "gait.gif", robot=robot, fps=4)
    assert written == [path] and path.read_bytes()[:6] == b"GIF89a"


@pytest.mark.parametrize("how", ["unreadable", "a folder now"])
def test_a_recorded_urdf_that_became_unreadable_is_one_line_at_resume(tmp_path, capsys, monkeypatch, how):
    import pathlib
    import shutil

    from biped_hill.model import default_urdf_path

    urdf = tmp_path / "robot.urdf"
    shutil.copy(default_urdf_path(), urdf)
    run_sweep(
        SweepGrid.from_degrees(theta_knee=(84.0, 66.0), l_ex=(0.15,)),
        Sampling(samples=40),
        jobs=1,
        checkpoint=tmp_path / PARTIAL,
        urdf=urdf,
    )
    if how == "unreadable":  # tests run as root, whom chmod does not stop: the read itself fails
        real = pathlib.Path.read_bytes

        def denied(self):
            if self == urdf:
                raise PermissionError(13, "Permission denied", str(self))
            return real(self)

        monkeypatch.setattr(pathlib.Path, "read_bytes", denied)
        expected = f"cannot read the sweep's robot model {urdf} (Permission denied)"
    else:
        urdf.unlink()
        urdf.mkdir()
        expected = f"the sweep's robot model {urdf} is no longer a file"
    rc, out, err = _run(capsys, "sweep", "--resume", tmp_path)
    line = _one_line(err)
    assert rc == 2 and expected in line, line


# ---------------------------------------------------------------------------- 8. what can never be planned
def test_a_sweep_none_of_whose_gaits_can_be_planned_is_refused_like_gait(tmp_path, capsys):
    rc, out, err = _run(capsys, "gait", "--clearance", "0.95", "--samples", "40")
    gait_line = _one_line(err)
    assert rc == 2
    rc, out, err = _run(capsys, "sweep", "--out", tmp_path, "--clearance", "0.95", *SMALL)
    line = _one_line(err)
    assert rc == 2 and gait_line.removeprefix("biped-hill: error: ") in line, (gait_line, line)
    assert "no gait of the sweep can be planned" in line and not (tmp_path / PARTIAL).exists()


def test_a_sweep_with_some_plannable_gaits_goes_on_and_records_the_others(monkeypatch):
    import biped_hill.sweep.tasks as tasks
    from biped_hill.errors import PlanError

    real = tasks.plan_gait

    def first_fails(gait=None, sampling=None, *, robot=None, template=None):
        if abs(gait.theta_knee - 84.0 * 3.141592653589793 / 180) < 1e-9:
            raise PlanError("planted: theta_knee 84 cannot be planned")
        return real(gait, sampling, robot=robot, template=template)

    monkeypatch.setattr(tasks, "plan_gait", first_fails)
    tasks.clear_caches()
    try:
        r = run_sweep(SweepGrid.from_degrees(theta_knee=(84.0, 66.0), l_ex=(0.15,)), Sampling(samples=40), jobs=1)
    finally:
        tasks.clear_caches()
    assert (r.dataset.error.sel(theta_knee=84.0) == "planted: theta_knee 84 cannot be planned").all()
    assert (r.dataset.error.sel(theta_knee=66.0) == "").all() and r.n_failed == 9


# ---------------------------------------------------------------------------- 10. messages
def test_a_checkpoint_of_another_version_says_so(tmp_path, capsys):
    from biped_hill import __version__

    _interrupted_sweep(tmp_path)
    manifest = tmp_path / PARTIAL / "manifest.json"
    m = json.loads(manifest.read_text())
    m["biped_hill_version"] = "0.0.1"
    manifest.write_text(json.dumps(m))
    rc, out, err = _run(capsys, "sweep", "--resume", tmp_path)
    line = _one_line(err)
    assert rc == 2 and f"written by biped_hill 0.0.1, this is {__version__}" in line, line
    assert "other parameters" not in line


def test_an_interrupted_dask_sweep_is_quiet_under_q(tmp_path):
    import os
    import signal
    import subprocess
    import sys

    pytest.importorskip("distributed")
    held = tmp_path / "held"
    env = {**os.environ, "BIPED_HILL_HOLD": "task:2", "BIPED_HILL_HOLD_FILE": str(held)}
    env.pop("DASK_LOGGING__DISTRIBUTED", None)
    proc = subprocess.Popen(
        [sys.executable, "-m", "biped_hill", "sweep", "-q", "--out", str(tmp_path / "out")]
        + ["--theta-knee", "30:84:10", "--samples", "40", "--jobs", "2", "--scheduler", "local"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.time() + 120
        while not held.exists():  # a Dask worker waits at its second task
            assert proc.poll() is None and time.time() < deadline, proc.communicate()
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130
    assert "sweep interrupted" in _one_line(err) and "distributed" not in err, err


@pytest.mark.slow
def test_a_sigint_swallowed_near_the_end_of_reproduce_still_ends_it_as_interrupted(tmp_path, capsys, monkeypatch):
    """A SIGINT whose KeyboardInterrupt is raised inside a __del__ (closing a file, freeing a
    figure) is swallowed by Python ("Exception ignored in ..."): the command must still end as
    interrupted, 130 and one line, not 0 with a traceback."""
    import importlib
    import os
    import signal

    rp = importlib.import_module("biped_hill.reproduce")  # the module (the package exports a function of that name)

    class Finalized:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):  # the handler runs here, inside __del__
                time.sleep(0.001)

    real = rp._write_report

    def write_then_interrupted(*a, **k):
        files = real(*a, **k)
        Finalized()  # freed at once: its __del__ receives the interrupt
        return files

    monkeypatch.setattr(rp, "_write_report", write_then_interrupted)
    rc, out, err = _run(capsys, "reproduce", "--out", tmp_path, *SMALL)
    assert rc == 130 and "interrupted" in _one_line(err) and "Exception ignored" not in err, err
