"""Reliability, round two (issue 13): special files, orphaned workers, resumes, damaged
checkpoints, unusable output paths, user files in partial/, SIGTERM while writing."""

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from biped_hill.cli import main
from biped_hill.errors import CheckpointError, ModelError, OutputError
from biped_hill.files import atomic_write, check_output_dir, check_output_file
from biped_hill.model import default_urdf_path, load_robot
from biped_hill.params import Sampling
from biped_hill.sweep import PARTIAL, SweepGrid, read_csv, resume_sweep, run_sweep

SMALL = ["--theta-knee", "84", "66", "--l-ex", "0.15", "--samples", "40", "--jobs", "1"]
SMALL_GRID = SweepGrid.from_degrees(theta_knee=(84.0, 66.0), l_ex=(0.15,))
SAMPLING = Sampling(samples=40)


def _run(*argv, capsys=None):
    rc = main([str(a) for a in argv])
    return (rc, *capsys.readouterr()) if capsys is not None else rc


# ---------------------------------------------------------------------------- 1. special files
def test_a_fifo_target_is_refused_and_stays_a_fifo(tmp_path):
    fifo = tmp_path / "out.html"
    os.mkfifo(fifo)
    with pytest.raises(OutputError, match="out.html: exists and is not a regular file"):
        atomic_write(fifo, lambda p: p.write_text("x"))
    assert fifo.is_fifo()
    assert [p.name for p in tmp_path.iterdir()] == ["out.html"]


def test_a_directory_target_is_refused(tmp_path):
    (tmp_path / "report.md").mkdir()
    with pytest.raises(OutputError, match="report.md: exists and is a directory"):
        atomic_write(tmp_path / "report.md", lambda p: p.write_text("x"))
    assert (tmp_path / "report.md").is_dir()


def test_a_symlink_is_written_through_to_its_target(tmp_path):
    real = tmp_path / "data" / "table.csv"
    real.parent.mkdir()
    real.write_text("old\n")
    link = tmp_path / "table.csv"
    link.symlink_to(real)
    atomic_write(link, lambda p: p.write_text("new\n"))
    assert link.is_symlink() and real.read_text() == "new\n"
    dangling = tmp_path / "gone.csv"
    dangling.symlink_to(tmp_path / "nowhere" / "x.csv")
    with pytest.raises(OutputError, match="gone.csv: a symlink to .*does not exist"):
        atomic_write(dangling, lambda p: p.write_text("x"))


def test_replay_html_to_a_fifo_is_exit_2_before_any_work(tmp_path, capsys, monkeypatch):
    import biped_hill.gait as gait

    fifo = tmp_path / "anim.html"
    os.mkfifo(fifo)
    monkeypatch.setattr(gait, "run_gait", lambda *a, **k: pytest.fail("computed before checking --html"))
    rc, out, err = _run("replay", "--html", fifo, capsys=capsys)
    assert rc == 2 and "anim.html: exists and is not a regular file" in err and "Traceback" not in err
    assert fifo.is_fifo()


def test_sweep_refuses_a_special_file_among_its_outputs_before_computing(tmp_path, capsys, monkeypatch):
    import biped_hill.sweep.tasks as sw

    os.mkfifo(tmp_path / "sweep.csv")
    monkeypatch.setattr(sw, "_run_task", lambda task: pytest.fail("computed before checking --out"))
    rc, out, err = _run("sweep", "--out", tmp_path, *SMALL, capsys=capsys)
    assert rc == 2 and "sweep.csv: exists and is not a regular file" in err
    assert (tmp_path / "sweep.csv").is_fifo() and not (tmp_path / PARTIAL).exists()


# ---------------------------------------------------------------------------- 2. orphaned workers
def _group(pgid: int) -> list[int]:
    """PIDs of the live (not zombie) processes of a process group."""
    pids = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            fields = (d / "stat").read_text().rsplit(") ", 1)[1].split()
        except (OSError, IndexError):
            continue  # the process ended while we looked
        if int(fields[2]) == pgid and fields[0] != "Z":
            pids.append(int(d.name))
    return pids


def _kill_group(proc, pgid) -> None:
    """End a test's process group and its leader, whatever state the test left them in."""
    try:
        os.killpg(pgid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    if proc.poll() is None:
        proc.kill()
    proc.wait(timeout=30)


# the test hook of biped_hill.signals.hold: each process that runs tasks waits at its first one
HELD = {**os.environ, "BIPED_HILL_HOLD": "task:1"}


def test_sigkill_of_a_parallel_sweep_leaves_no_worker_behind(tmp_path):
    """Workers notice their parent is gone and exit: nothing of the sweep remains, pipes close."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "biped_hill.cli", "sweep", "--out", str(tmp_path)]
        + ["--theta-knee", "30:84:20", "--samples", "400", "--jobs", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,  # its own process group: every worker is found (and cleaned up) by it
        env=HELD,  # the workers wait at their first task: the sweep is running when it is killed
    )
    pgid = proc.pid
    try:
        deadline = time.time() + 180
        while len(_group(pgid)) < 3:  # the parent and its two workers
            assert proc.poll() is None and time.time() < deadline, "the sweep did not start its workers"
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        # a `| tee` of the sweep returns: every holder of the pipes has exited
        out, err = proc.communicate(timeout=30)
        deadline = time.time() + 30
        while _group(pgid) and time.time() < deadline:
            time.sleep(0.05)
        assert _group(pgid) == [], "workers of the killed sweep are still running"
    finally:
        _kill_group(proc, pgid)


STOPPED_SWEEP = """
import sys
import biped_hill.sweep.engine as engine
engine.STOPPED_WORKER_GRACE = 1.0
from biped_hill.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_a_stopped_worker_ends_the_sweep_instead_of_hanging_it(tmp_path):
    proc = subprocess.Popen(
        [sys.executable, "-c", STOPPED_SWEEP, "sweep", "--out", str(tmp_path)]
        + ["--theta-knee", "30:84:20", "--samples", "400", "--jobs", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        env=HELD,  # the workers wait at their first task: the sweep cannot end before a worker is stopped
    )
    try:
        deadline = time.time() + 180
        while len(_group(proc.pid)) < 3:
            assert proc.poll() is None and time.time() < deadline, "the sweep did not start its workers"
            time.sleep(0.05)
        worker = max(p for p in _group(proc.pid) if p != proc.pid)
        os.kill(worker, signal.SIGSTOP)
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 1, err
        assert f"worker process {worker} has been stopped" in err and "--resume" in err and "Traceback" not in err
        deadline = time.time() + 30
        while _group(proc.pid) and time.time() < deadline:
            time.sleep(0.05)
        assert _group(proc.pid) == []  # the stopped worker was killed too
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        if proc.poll() is None:
            proc.kill()
        proc.wait(timeout=30)


# ---------------------------------------------------------------------------- 3. resumes that lose data
def _copy_urdf(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    dst = folder / "robot.urdf"
    dst.write_text(default_urdf_path().read_text())
    return dst


def test_a_relative_urdf_is_found_when_resumed_from_another_folder(tmp_path, monkeypatch):
    _copy_urdf(tmp_path / "a")
    monkeypatch.chdir(tmp_path / "a")
    ckpt = tmp_path / "ck"
    whole = run_sweep(SMALL_GRID, SAMPLING, urdf="robot.urdf", jobs=1, checkpoint=ckpt)
    assert whole.n_failed == 0
    next(ckpt.glob("task-0001-*.npz")).unlink()  # as if interrupted
    monkeypatch.chdir(tmp_path)
    resumed = resume_sweep(ckpt, jobs=1)
    assert resumed.n_failed == 0
    assert resumed.dataset.attrs["urdf"] == str(tmp_path / "a" / "robot.urdf")
    assert resumed.dataset.identical(whole.dataset)


def test_resume_refuses_a_changed_or_missing_urdf(tmp_path):
    urdf = _copy_urdf(tmp_path)
    ckpt = tmp_path / "ck"
    run_sweep(SweepGrid.from_degrees(theta_knee=(84.0,), l_ex=(0.15,)), SAMPLING, urdf=urdf, jobs=1, checkpoint=ckpt)
    urdf.write_text(urdf.read_text().replace('<mass value="58"/>', '<mass value="60"/>'))
    with pytest.raises(CheckpointError, match="robot.urdf changed since the sweep started"):
        resume_sweep(ckpt, jobs=1)
    urdf.unlink()
    with pytest.raises(CheckpointError, match="robot.urdf no longer exists"):
        resume_sweep(ckpt, jobs=1)


def test_sweep_with_a_missing_urdf_is_exit_2(tmp_path, capsys):
    rc, out, err = _run("sweep", "--out", tmp_path / "o", "--urdf", tmp_path / "missing.urdf", *SMALL, capsys=capsys)
    assert rc == 2 and "missing.urdf: no such file" in err
    assert not list((tmp_path / "o").glob("sweep.*"))


def test_failures_from_the_environment_keep_their_tasks_for_the_resume(tmp_path, capsys, monkeypatch):
    import biped_hill.sweep.tasks as sw

    real = sw._planned

    def no_memory(theta_knee, *a, **k):
        if theta_knee == math.radians(66.0):  # the grid holds radians
            raise MemoryError("planted")
        return real(theta_knee, *a, **k)

    monkeypatch.setattr(sw, "_planned", no_memory)
    rc, out, err = _run("sweep", "--out", tmp_path, *SMALL, capsys=capsys)
    assert rc == 1 and "outside the model" in err and "--resume" in err
    names = sorted(p.name for p in (tmp_path / PARTIAL).iterdir())
    assert names == ["manifest.json", "task-0000-000000000.npz"]  # the failed task is not checkpointed
    monkeypatch.setattr(sw, "_planned", real)
    rc, out, err = _run("sweep", "--resume", tmp_path, capsys=capsys)
    assert rc == 0, err
    table = read_csv(tmp_path / "sweep.csv")
    assert (table["error"] == "").all() and len(table) == 18
    assert not (tmp_path / PARTIAL).exists()


# ---------------------------------------------------------------------------- 4. flipped joint axes
@pytest.mark.parametrize("joint, want", [("hip_1", "0 -1 0"), ("knee_2", "0 1 0")])
def test_a_flipped_joint_axis_is_refused(tmp_path, joint, want):
    text = default_urdf_path().read_text()
    i = text.index(f'<joint name="{joint}"')
    j = text.index("</joint>", i)
    flipped = {"0 -1 0": "0 1 0", "0 1 0": "0 -1 0"}[want]
    part = text[i:j].replace(f'<axis xyz="{want}"/>', f'<axis xyz="{flipped}"/>')
    assert part != text[i:j]
    path = tmp_path / "flipped.urdf"
    path.write_text(text[:i] + part + text[j:])
    with pytest.raises(ModelError, match=f"joint {joint} has axis {flipped}; this package needs axis {want}") as e:
        load_robot(path)
    assert "\n" not in str(e.value)


# ---------------------------------------------------------------------------- 5. damaged checkpoints
@pytest.fixture(scope="module")
def clean_sweep(tmp_path_factory):
    folder = tmp_path_factory.mktemp("clean") / PARTIAL
    result = run_sweep(SMALL_GRID, SAMPLING, jobs=1, checkpoint=folder)
    return folder, result


def _wrong_shape(path: Path):
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["f_max"] = arrays["f_max"][:, :0]
    with open(path, "wb") as fh:
        np.savez(fh, **arrays)


DAMAGE = {
    "truncated": lambda p: p.write_bytes(p.read_bytes()[: p.stat().st_size // 2]),
    "garbage": lambda p: p.write_bytes(b"\x00garbage" * 50),
    "empty": lambda p: p.write_bytes(b""),
    "wrong_shape": _wrong_shape,
    "missing_array": lambda p: np.savez(open(p, "wb"), f_max=np.zeros((3, 1))),
}


def test_a_folder_where_a_checkpoint_belongs_is_exit_2(tmp_path, clean_sweep, capsys):
    import shutil

    shutil.copytree(clean_sweep[0], tmp_path / PARTIAL)
    task = tmp_path / PARTIAL / "task-0001-000000000.npz"
    task.unlink()
    task.mkdir()
    rc, out, err = _run("sweep", "--resume", tmp_path, capsys=capsys)
    assert rc == 2 and err.count("\n") == 1 and "task-0001-000000000.npz: not a file" in err, err


def test_once_the_command_is_done_a_late_signal_cannot_kill_it(monkeypatch, capsys):
    """A Ctrl-C after the files are written made a finished run die by SIGINT (exit -2)."""
    monkeypatch.setattr(sys, "argv", ["biped-hill", "gait", "--samples", "40", "--json"])
    saved = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    try:
        assert main() == 0
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN == signal.getsignal(signal.SIGTERM)
    finally:
        signal.signal(signal.SIGINT, saved[0])
        signal.signal(signal.SIGTERM, saved[1])
    assert main(["gait", "--samples", "40", "--json"]) == 0  # a call from Python keeps its handlers
    assert signal.getsignal(signal.SIGINT) == saved[0]


@pytest.mark.parametrize("how", list(DAMAGE))
def test_a_damaged_task_is_recomputed_and_named(tmp_path, clean_sweep, how, caplog):
    import shutil

    folder, whole = clean_sweep
    ckpt = tmp_path / PARTIAL
    shutil.copytree(folder, ckpt)
    DAMAGE[how](ckpt / "task-0001-000000000.npz")
    with caplog.at_level("WARNING", logger="biped_hill"):
        resumed = resume_sweep(ckpt, jobs=1)
    assert "recomputing 1 damaged checkpoint" in caplog.text and "task-0001-000000000.npz" in caplog.text
    assert resumed.dataset.identical(whole.dataset)


MANIFEST_DAMAGE = {
    "empty": "",
    "truncated": '{"biped_hill_version": "0.1", "grid": {"theta_',
    "garbage": "\x00\x01 not json",
    "a list": "[1, 2, 3]",
    "no grid": json.dumps({"sampling": {}, "template": {}, "chunk": 4096}),
    "bad value": None,  # filled in by the test: a grid value of the wrong type
}


@pytest.mark.parametrize("how", list(MANIFEST_DAMAGE))
def test_a_damaged_manifest_is_exit_2_naming_the_file(tmp_path, clean_sweep, capsys, how):
    import shutil

    folder, _ = clean_sweep
    shutil.copytree(folder, tmp_path / PARTIAL)
    mpath = tmp_path / PARTIAL / "manifest.json"
    text = MANIFEST_DAMAGE[how]
    if text is None:
        m = json.loads(mpath.read_text())
        m["grid"]["theta_knee"] = ["eighty"]
        text = json.dumps(m)
    mpath.write_text(text)
    rc, out, err = _run("sweep", "--resume", tmp_path, capsys=capsys)
    assert rc == 2, err
    assert "manifest.json: damaged manifest" in err and "Traceback" not in err and err.count("\n") == 1
    with pytest.raises(CheckpointError, match="manifest.json: damaged manifest"):
        resume_sweep(tmp_path / PARTIAL, jobs=1)


# ---------------------------------------------------------------------------- 6. unusable output paths
def test_unusable_output_folders_are_refused_before_computing(tmp_path, capsys, monkeypatch):
    import biped_hill.sweep.tasks as sw

    monkeypatch.setattr(sw, "_run_task", lambda task: pytest.fail("computed before checking --out"))
    (tmp_path / "a_file").write_text("x")
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    for out, why in (
        (tmp_path / "a_file", "exists and is not a folder"),
        (tmp_path / "a_file" / "sub", "cannot create the folder"),
        (tmp_path / "dangling", "which does not exist"),
        ("/proc/biped_hill_out", "cannot"),
        ("/sys/biped_hill_out", "cannot"),
    ):
        for command in ("sweep", "reproduce"):
            rc, _, err = _run(command, "--out", out, *SMALL, capsys=capsys)
            assert rc == 2 and why in err and "Traceback" not in err, (command, out, err)


def test_unusable_plot_and_html_paths_are_refused_before_computing(tmp_path, capsys, monkeypatch):
    import biped_hill.gait as gait

    monkeypatch.setattr(gait, "run_gait", lambda *a, **k: pytest.fail("computed before checking the path"))
    long = "x" * 250 + ".png"  # fits, but not with a temporary suffix
    (tmp_path / "file").write_text("x")
    for argv, why in (
        (["verify", "--plot", tmp_path / "missing" / "v.png"], "does not exist"),
        (["verify", "--plot", tmp_path / "v.xyz"], "--plot = "),
        (["verify", "--plot", tmp_path / "v"], "must end in"),
        (["verify", "--plot", "/proc/v.png"], "cannot write in /proc"),
        (["verify", "--plot", tmp_path / "file" / "v.png"], "is not a folder"),
        (["verify", "--plot", tmp_path / "file" / "sub" / "v.png"], "is not a folder"),
        (["verify", "--plot", tmp_path / ("y" * 300 + ".png")], "file name longer than"),
        (["optimize", "--plot", tmp_path / "missing" / "s.png"], "does not exist"),
        (["replay", "--html", tmp_path / "missing" / "a.html"], "does not exist"),
        (["replay", "--html", "/sys/a.html"], "cannot write in /sys"),
    ):
        rc, _, err = _run(*argv, capsys=capsys)
        assert rc == 2 and why in err and "Traceback" not in err, (argv, err)
    assert check_output_file(tmp_path / long) == tmp_path / long


def test_a_name_that_fits_only_without_the_temporary_suffix_is_written(tmp_path):
    target = tmp_path / ("x" * 250 + ".csv")
    atomic_write(target, lambda p: p.write_text("ok\n"))
    assert target.read_text() == "ok\n" and len(list(tmp_path.iterdir())) == 1


def test_a_full_disk_while_writing_is_one_line_and_the_sweep_stays_resumable(tmp_path, capsys, monkeypatch):
    import errno

    import biped_hill.sweep as sw

    def full(ds, path):
        raise OutputError(f"{path}: cannot write ({os.strerror(errno.ENOSPC)})")

    monkeypatch.setattr(sw, "write_csv", full)
    rc, out, err = _run("sweep", "--out", tmp_path, *SMALL, capsys=capsys)
    assert rc == 2 and "No space left on device" in err and "--resume" in err and err.count("\n") == 1
    assert len(list((tmp_path / PARTIAL).glob("task-*.npz"))) == 2
    monkeypatch.undo()
    rc, out, err = _run("sweep", "--resume", tmp_path, capsys=capsys)
    assert rc == 0 and len(read_csv(tmp_path / "sweep.csv")) == 18


def test_check_output_dir_creates_the_folder(tmp_path):
    assert check_output_dir(tmp_path / "a" / "b").is_dir()


# ---------------------------------------------------------------------------- 7. a user's files in partial/
def test_only_the_files_the_sweep_wrote_are_deleted(tmp_path, capsys, caplog):
    (tmp_path / PARTIAL).mkdir()
    (tmp_path / PARTIAL / "notes.txt").write_text("my notes\n")
    (tmp_path / PARTIAL / "task-mine.npz").write_text("not the sweep's\n")
    rc, out, err = _run("sweep", "--out", tmp_path, *SMALL, capsys=capsys)
    assert rc == 0, err
    assert sorted(p.name for p in (tmp_path / PARTIAL).iterdir()) == ["notes.txt", "task-mine.npz"]
    assert "kept" in caplog.text and "files the sweep did not write" in caplog.text


# ---------------------------------------------------------------------------- 8. SIGTERM while writing
TERM_WHILE_WRITING = """
import os, signal, sys
import biped_hill.sweep as sw
real = sw.write_csv
def slow(ds, path):
    def write(p):
        p.write_text("half a table")
        os.kill(os.getpid(), signal.SIGTERM)
    sw.atomic_write(path, write)
sw.write_csv = slow
from biped_hill.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_sigterm_while_writing_the_final_files_leaves_a_resumable_sweep(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-c", TERM_WHILE_WRITING, "sweep", "--out", str(tmp_path), *SMALL],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 130, proc.stderr
    assert "interrupted while writing" in proc.stderr and "biped-hill sweep --resume" in proc.stderr
    assert not [p.name for p in tmp_path.iterdir() if ".tmp-" in p.name]
    assert len(list((tmp_path / PARTIAL).glob("task-*.npz"))) == 2


def test_stale_temporaries_are_removed_on_resume(tmp_path, capsys, monkeypatch):

    run_sweep(SMALL_GRID, SAMPLING, jobs=1, checkpoint=tmp_path / PARTIAL)
    dead = 2**22 + 12345  # above pid_max on common systems: no such process
    for p in (tmp_path / f".sweep.csv.tmp-{dead}", tmp_path / PARTIAL / f".task-0000-000000000.npz.tmp-{dead}"):
        p.write_text("left by a killed run")
    mine = tmp_path / f".sweep.nc.tmp-{os.getppid()}"  # a live process's: kept
    mine.write_text("being written")
    rc, out, err = _run("sweep", "--resume", tmp_path, capsys=capsys)
    assert rc == 0, err
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([mine.name, "sweep.csv", "sweep.json", "sweep.nc"])


# ---------------------------------------------------------------------------- issue 14: resuming
REPRO = ["--theta-knee", "84", "--l-ex", "0.15", "--samples", "60", "--jobs", "1"]


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduced")
    assert main(["reproduce", "--out", str(out), *REPRO]) == 0
    return out


def _files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


@pytest.mark.slow
@pytest.mark.parametrize("stop_in", ["hip", "com"])
def test_an_interrupted_reproduce_resumes_to_the_same_files(tmp_path, reproduced, capsys, monkeypatch, stop_in):
    import biped_hill.sweep.tasks as sw

    real = sw._run_task

    def interrupt(task):
        if task.anchor == stop_in:
            raise KeyboardInterrupt
        return real(task)

    monkeypatch.setattr(sw, "_run_task", interrupt)
    rc, out, err = _run("reproduce", "--out", tmp_path, *REPRO, capsys=capsys)
    assert rc == 130 and f"resume with: biped-hill reproduce --resume {tmp_path}" in err, err
    monkeypatch.setattr(sw, "_run_task", real)
    rc, out, err = _run("reproduce", "--resume", tmp_path, "--jobs", "1", capsys=capsys)
    assert rc == 0, err
    assert _files(tmp_path) == _files(reproduced)
    for name in ("sweep.nc", "sweep.csv", "sweep_com.nc", "sweep_com.csv"):
        assert (tmp_path / name).read_bytes() == (reproduced / name).read_bytes(), name
    rc, out, err = _run("reproduce", "--resume", tmp_path, capsys=capsys)
    assert rc == 0 and "is complete" in out


def test_sweep_resume_refuses_other_grid_options_and_says_when_complete(tmp_path, capsys, monkeypatch):
    import biped_hill.sweep.tasks as sw

    real = sw._run_task

    def interrupt_the_second(task):
        if task.k:
            raise KeyboardInterrupt
        return real(task)

    monkeypatch.setattr(sw, "_run_task", interrupt_the_second)
    rc, out, err = _run("sweep", "--out", tmp_path, *SMALL, capsys=capsys)
    assert rc == 130 and f"biped-hill sweep --resume {tmp_path}" in err
    monkeypatch.setattr(sw, "_run_task", real)
    for option, value, shown in (
        ("--theta-knee", "84", "84 differs from the resumed sweep's 84 66"),
        ("--samples", "400", "--samples 400 differs from the resumed sweep's 40"),
        ("--anchor", "com", "--anchor com differs"),
        ("--k2", "1e5", "--k2 100000 differs from the resumed sweep's 30000"),
        ("--urdf", str(default_urdf_path()), "--urdf"),
    ):
        rc, out, err = _run("sweep", "--resume", tmp_path, option, value, capsys=capsys)
        assert rc == 2 and shown in err and "keeps the recorded parameters" in err, (option, err)
    # apart beyond the sixth digit: every digit shown, so that the two sides differ
    rc, out, err = _run("sweep", "--resume", tmp_path, "--theta-knee", "84.0000001", "66", capsys=capsys)
    assert rc == 2 and "--theta-knee 84.0000001 66.0 differs from the resumed sweep's 84.0 66.0" in err, err
    # the recorded values themselves are accepted
    rc, out, err = _run("sweep", "--resume", tmp_path, "--theta-knee", "84", "66", "--samples", "40", capsys=capsys)
    assert rc == 0, err
    rc, out, err = _run("sweep", "--resume", tmp_path, capsys=capsys)
    assert rc == 0 and "is complete" in out
    rc, out, err = _run("sweep", "--resume", tmp_path / "never", capsys=capsys)
    assert rc == 2 and "no sweep to resume" in err


# ---------------------------------------------------------------------------- 9. unbounded work
def test_a_grid_too_big_for_memory_is_refused_with_its_size(capsys):
    import biped_hill.limits as limits
    from biped_hill.errors import ParameterError

    with pytest.raises(ParameterError, match=r"grid = '100000x100000x3x3.*a grid of 9e\+10 gaits would need about"):
        SweepGrid.from_degrees(theta_knee=np.linspace(30, 84, 100000), l_ex=np.linspace(0.1, 0.2, 100000))
    assert limits.memory_budget() > SweepGrid().size * 2048  # the paper's grid is far inside
    with pytest.raises(SystemExit) as e:  # an argparse usage error
        main(["sweep", "--out", "/nonexistent/never", "--theta-knee", "30:84:100000000"])
    assert e.value.code == 2 and "NUM must be at most 1000000" in capsys.readouterr().err


def test_a_population_too_big_for_memory_is_refused(robot):
    from biped_hill.errors import ParameterError
    from biped_hill.optimize import optimize_muscles

    with pytest.raises(ParameterError, match="popsize = 1000000: a population of 2000000 candidates would need"):
        optimize_muscles(robot=robot, popsize=1_000_000)


@pytest.mark.parametrize("kw", [{"steps": 1_000_000}, {"speed": 1e-6}])
def test_a_replay_of_too_many_frames_is_refused_before_any_work(tmp_path, robot, kw):
    from biped_hill.errors import ParameterError
    from biped_hill.gait import run_gait
    from biped_hill.replay import export_html, replay_frames

    r = run_gait(sampling=Sampling(samples=40), robot=robot)
    with pytest.raises(ParameterError, match="frames at 60 fps; at most 200000 can be shown"):
        replay_frames(r, robot, **kw)
    with pytest.raises(ParameterError, match="at most 200000"):
        export_html(r, tmp_path / "a.html", robot=robot, **kw)
    assert not (tmp_path / "a.html").exists()


def test_the_verification_solver_is_bounded_and_its_failures_are_one_line(robot):
    from biped_hill.errors import ParameterError
    from biped_hill.gait import run_gait
    from biped_hill.verify import SolverError, VerifySettings, verify_level

    r = run_gait(sampling=Sampling(samples=60), robot=robot)
    with pytest.raises(SolverError, match="level contractile: the integrator needed more than max_evaluations = 500"):
        verify_level(robot, r, "contractile", VerifySettings(max_evaluations=500))
    for name, value in (("atol", 1e-300), ("atol", 1e-20), ("rtol", 1e-15)):
        with pytest.raises(ParameterError, match=f"{name} = .*must lie in"):
            VerifySettings(**{name: value})


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_a_failed_integration_is_a_solver_error(robot, monkeypatch):
    import biped_hill.verify as V
    import biped_hill.verify.phases as phases
    from biped_hill.gait import run_gait

    r = run_gait(sampling=Sampling(samples=60), robot=robot)
    real = phases._rhs_factory

    def blows_up(*a, **k):
        rhs = real(*a, **k)
        return lambda t, y: rhs(t, y) * (np.inf if t > 0.05 else 1.0)

    monkeypatch.setattr(phases, "_rhs_factory", blows_up)
    with pytest.raises(V.SolverError, match="level muscle-end: solve_ivp failed"):
        V.verify_level(robot, r, "muscle-end")


# ---------------------------------------------------------------------------- 10. absurd parameters
def test_a_tendon_of_kilometres_is_refused_or_infeasible(robot, capsys):
    from biped_hill.errors import ParameterError
    from biped_hill.gait import run_gait
    from biped_hill.params import HillParams

    with pytest.raises(ParameterError, match=r"k2 = 0.001 N/m: must lie in \[1, 1e\+15\]"):
        HillParams(k2=1e-3)
    soft = run_gait(hill=HillParams(k2=1.0), sampling=Sampling(samples=60), robot=robot)
    assert np.max(np.abs(soft.x_b0)) > 10.0
    assert not soft.summary.feasible and any("tendon slack" in x for x in soft.summary.infeasible_reasons)
    # the same rule in a sweep
    sw = run_sweep(
        SweepGrid.from_degrees(theta_knee=(84.0,), l_ex=(0.15,), k2=(1.0, 3e4)), Sampling(samples=60), jobs=1
    )
    feasible = sw.dataset.feasible.sel(theta_knee=84.0, L_ex=0.15).values
    assert not feasible[..., 0, :, :].any() and feasible[..., 1, :, :].any()
    assert "tendon slack" in str(sw.dataset.infeasible_reasons.values.ravel()[0])
    # the defaults and the optimizer's search bounds stay accepted and feasible
    for k2 in (1e3, 3e4, 1e9):
        assert "tendon slack" not in " ".join(
            run_gait(hill=HillParams(k2=k2), sampling=Sampling(samples=60), robot=robot).summary.infeasible_reasons
        )


def test_a_non_finite_result_is_never_feasible(robot, monkeypatch):
    import biped_hill.gait as G
    import biped_hill.gait.scores as scores

    real = scores.phase_works  # every score's work integrals, one gait or a batch of geometries
    monkeypatch.setattr(scores, "phase_works", lambda *a: tuple(tuple(w * np.nan for w in p) for p in real(*a)))
    r = G.run_gait(sampling=Sampling(samples=60), robot=robot)
    assert not r.summary.feasible and any("not finite" in x for x in r.summary.infeasible_reasons)
    planned = G.plan_gait(robot=robot, sampling=Sampling(samples=60))
    assert not G.score_geometries(robot, planned, SweepGrid(l_ex=(0.15,)).geometry_batch()).feasible.any()


# ---------------------------------------------------------------------------- 11. library types
def test_wrong_types_at_the_public_functions_are_parameter_errors(robot, result, tmp_path):
    from biped_hill.errors import ParameterError
    from biped_hill.gait import muscle_layer, plan_gait, run_gait
    from biped_hill.optimize import optimize_muscles
    from biped_hill.params import HillParams
    from biped_hill.replay import replay_frames
    from biped_hill.verify import verify_gait

    cases = [
        (lambda: run_gait("84", robot=robot), "gait = '84': must be a GaitParams, not str"),
        (lambda: run_gait(geometry=0.15, robot=robot), "geometry = 0.15: must be a Geometry"),
        (lambda: run_gait(hill={"k1": 1}, robot=robot), "hill = .*must be a HillParams, not dict"),
        (lambda: run_gait(robot="biped5.urdf"), "robot = 'biped5.urdf': must be a Robot"),
        (lambda: plan_gait(robot=robot, sampling=400), "sampling = 400: must be a Sampling"),
        (lambda: muscle_layer(robot=robot, planned=result), "planned = .*must be a PlannedGait"),
        (lambda: SweepGrid.from_degrees(theta_knee=None), "theta_knee = None: must be a number or a sequence"),
        (lambda: SweepGrid(l_ex="0.15"), "l_ex = '0.15': must be a number or a sequence"),
        (lambda: SweepGrid(k1=(1e3, "x")), "k1 = 'x': must be a real number"),
        (lambda: run_sweep(grid=(84.0,)), "grid = .*must be a SweepGrid"),
        (lambda: verify_gait(robot=robot, result=result, levels=[]), "levels = \\[\\]: needs at least one"),
        (lambda: verify_gait(robot=robot, result="result"), "result = 'result': must be a GaitResult"),
        (lambda: optimize_muscles(robot=robot, hill=3e4), "hill = 30000.0: must be a HillParams"),
        (lambda: replay_frames(result, robot, fps=0), "fps = 0: must be a positive integer"),
        (lambda: replay_frames("gait", robot), "result = 'gait': must be a GaitResult"),
        (lambda: HillParams(k1=(1.0, 2.0, 3.0, 1e13)), r"k1\[3\] = .*must lie in \[0, 1e\+12\]"),
        (lambda: HillParams(x_a0=(0.25, 0.25, 0.25, 1e3)), r"x_a0\[3\] = .*must lie in"),
        (lambda: load_robot(3), "robot: expected a URDF path, a pin.Model or a RobotWrapper, got int"),
    ]
    for call, message in cases:
        with pytest.raises(ModelError if "URDF" in message else ParameterError, match=message) as e:
            call()
        assert "\n" not in str(e.value)


# ---------------------------------------------------------------------------- 12. the smaller ones
def test_small_cli_edges(capsys, tmp_path):
    for argv, message in (
        (["replay", "--wait", "-1"], "wait = -1 s: must lie in [0, 86400] s"),
        (["replay", "--wait", "nan"], "wait = nan s: must be finite"),
        (["replay", "--wait", "inf"], "wait = inf s: must be finite"),
        (["gait", "--theta-knee", "-inf"], "theta_knee = -inf deg: must be finite"),
        (["gait", "--theta-knee", "-1e-3"], "theta_knee = -0.001 deg"),
        (["gait", "--urdf", tmp_path], "is a folder, not a URDF file"),
    ):
        rc, out, err = _run(*argv, capsys=capsys)
        assert rc == 2 and message in err and "Traceback" not in err, (argv, err)
    with pytest.raises(SystemExit) as e:  # an argparse usage error, no longer "values must be distinct"
        main(["sweep", "--out", str(tmp_path), "--theta-knee", "30:inf:3"])
    assert e.value.code == 2 and "START and STOP must be finite" in capsys.readouterr().err


@pytest.mark.parametrize(
    "edit, message",
    [
        (('<mass value="58"/>', '<mass value="nan"/>'), "link torso has mass value = 'nan' (must be a finite number)"),
        (('<mass value="2"/>', '<mass value="inf"/>'), "has mass value = 'inf'"),
        (('ixx="1.2083333333333333"', 'ixx="nan"'), "link torso has inertia ixx = 'nan'"),
        (
            (
                '<geometry><box size="0.12 0.2 0.5"/></geometry>',
                '<geometry><mesh filename="meshes/torso.stl"/></geometry>',
            ),
            "mesh file 'meshes/torso.stl' not found",
        ),
    ],
)
def test_urdf_numbers_and_meshes_are_checked(tmp_path, edit, message):
    text = default_urdf_path().read_text()
    assert edit[0] in text
    path = tmp_path / "bad.urdf"
    path.write_text(text.replace(edit[0], edit[1], 1))
    with pytest.raises(ModelError, match=message.replace("(", r"\(").replace(")", r"\)")):
        load_robot(path)
    if "mesh" in message:  # with the file there it loads
        (tmp_path / "meshes").mkdir()
        (tmp_path / "meshes" / "torso.stl").write_text("solid x\nendsolid x\n")
        load_robot(path)


def test_a_closed_stdout_ends_quietly():
    proc = subprocess.run(
        f"{sys.executable} -m biped_hill.cli gait --samples 40 | head -c 10",
        shell=True,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.stdout == "biped-hill" and "BrokenPipe" not in proc.stderr and "Traceback" not in proc.stderr


def test_run_gait_checks_its_arguments_before_planning(robot, monkeypatch):
    import biped_hill.gait as G
    import biped_hill.gait.layer as pm
    from biped_hill.errors import ParameterError

    monkeypatch.setattr(pm, "plan_gait", lambda *a, **k: pytest.fail("planned before checking the arguments"))
    with pytest.raises(ParameterError, match="geometry = 0.15: must be a Geometry"):
        G.run_gait(geometry=0.15, robot=robot)


@pytest.mark.slow
def test_reproduce_keeps_the_checkpoint_of_gaits_that_failed_for_the_machine(tmp_path, reproduced, capsys, monkeypatch):
    import biped_hill.sweep.tasks as sw

    real = sw._planned

    def no_memory(theta_knee, sampling, template, urdf, anchor="hip", solved=None, clearance=None, body=()):
        if anchor == "com":
            raise MemoryError("planted")
        return real(theta_knee, sampling, template, urdf, anchor, solved, clearance, body)

    monkeypatch.setattr(sw, "_planned", no_memory)
    rc, out, err = _run("reproduce", "--out", tmp_path, *REPRO, capsys=capsys)
    assert rc == 1 and "outside the model" in err and f"reproduce --resume {tmp_path}" in err, err
    assert not (tmp_path / PARTIAL).exists() and (tmp_path / f"{PARTIAL}_com" / "manifest.json").exists()
    monkeypatch.setattr(sw, "_planned", real)
    rc, out, err = _run("reproduce", "--resume", tmp_path, "--jobs", "1", capsys=capsys)
    assert rc == 0, err
    assert (tmp_path / "sweep_com.csv").read_bytes() == (reproduced / "sweep_com.csv").read_bytes()
    assert _files(tmp_path) == _files(reproduced)


# ---------------------------------------------------------------------------- 9. figure workers (issue 27)
def test_sigkill_of_reproduce_while_figures_are_drawn_leaves_no_figure_worker(tmp_path):
    """A figure worker dies with its parent, as the sweep workers do: the pipes close."""
    held = tmp_path / "held"
    proc = subprocess.Popen(
        [sys.executable, "-m", "biped_hill.cli", "reproduce", "--out", str(tmp_path / "out"), *SMALL[:-2]],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
        # each figure worker waits at its first figure, writing `held`: the kill comes while it draws
        env={**os.environ, "BIPED_HILL_HOLD": "figure:1", "BIPED_HILL_HOLD_FILE": str(held)},
    )
    pgid = proc.pid
    try:
        deadline = time.time() + 180
        while not held.exists():
            assert proc.poll() is None and time.time() < deadline, f"no figure was drawn: {proc.communicate()}"
            time.sleep(0.05)
        workers = [int(line.split()[1]) for line in held.read_text().splitlines()]
        assert proc.pid not in workers, "the figure was drawn in the parent, not in a worker"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        proc.communicate(timeout=10)  # ends only when no process holds the pipes
        deadline = time.time() + 10
        while _group(pgid) and time.time() < deadline:
            time.sleep(0.05)
        assert _group(pgid) == [], "figure workers of the killed reproduce are still running"
    finally:
        _kill_group(proc, pgid)
