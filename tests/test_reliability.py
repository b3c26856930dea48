"""Reliability: fuzzed parameters, failing gaits, interrupted sweeps and their resume, atomic files."""

import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from biped_hill.errors import BipedHillError, OutputError
from biped_hill.gait import run_gait
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling, TemplateParams
from biped_hill.sweep import PARTIAL, SweepGrid, atomic_write, read_csv, run_sweep

# ---------------------------------------------------------------------------- fuzzing
WILD = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, -1.0, 1e-300, 1e300, math.pi, math.pi / 2, 2 * math.pi]),
)


def _in(lo, hi):
    return st.one_of(st.floats(lo, hi), WILD)


def _all_numbers(obj, path="summary"):
    """Yield (path, value) for every number in a nested summary."""
    if isinstance(obj, bool) or isinstance(obj, str):
        return
    if isinstance(obj, int | float | np.floating):
        yield path, float(obj)
    elif isinstance(obj, tuple | list):
        for i, v in enumerate(obj):
            yield from _all_numbers(v, f"{path}[{i}]")


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@example(  # found by a random run: a soft tendon (k2 1 N/m) leaves no positive slack length, strain NaN
    theta_knee=1.0,
    l_ex=1.0,
    theta_ex_knee=1.0,
    theta_ex_hip=1.0,
    k1=0.0,
    k2=1.0,
    c1=0.0,
    x_a0=1.0,
    r0=0.5,
    xd0=1.0,
    zd0=-1.0,
)
@given(
    theta_knee=_in(0.0, math.pi),
    l_ex=_in(0.0, 1.0),
    theta_ex_knee=_in(0.0, math.pi),
    theta_ex_hip=_in(0.0, math.pi),
    k1=_in(0.0, 1e6),
    k2=_in(1.0, 1e10),
    c1=_in(0.0, 1e4),
    x_a0=_in(0.0, 1.0),
    r0=_in(0.5, 1.1),
    xd0=_in(0.5, 10.0),
    zd0=_in(-3.0, -0.05),
)
def test_fuzzed_parameters_give_a_finite_result_or_a_parameter_error(
    robot, theta_knee, l_ex, theta_ex_knee, theta_ex_hip, k1, k2, c1, x_a0, r0, xd0, zd0
):
    """Every number of the summary is finite, or the verdict says it is not (never a silent NaN:
    a tendon without a positive slack length has no strain, NaN, and the gait is refused as
    unphysical). Derandomized, so that a run of the suite does not depend on luck; the examples
    random runs found are kept as @example."""
    try:
        result = run_gait(
            GaitParams(theta_knee, TemplateParams(r0=r0, xd0=xd0, zd0=zd0)),
            Geometry(l_ex, theta_ex_knee, theta_ex_hip),
            HillParams(k1=k1, k2=k2, c1=c1, x_a0=x_a0),
            Sampling(samples=40),
            robot=robot,
        )
    except BipedHillError as exc:  # the package's own errors, one line each
        assert "\n" not in str(exc)
        return
    s = result.summary
    assert isinstance(s.feasible, bool)
    assert s.feasible == (len(s.infeasible_reasons) == 0)
    for name, value in vars(s).items():
        for where, x in _all_numbers(value, name):
            if name == "max_friction_ratio" and s.min_grf_z <= 0.0:
                continue  # |GRF_x| / GRF_z is unbounded when GRF_z reaches zero; reported as infinite
            reported = any("a result is not finite" in why for why in s.infeasible_reasons)
            assert math.isfinite(x) or reported, f"{where} = {x}, and the verdict does not say so"


def test_fuzz_corner_that_aligns_an_extension_with_its_link_is_a_parameter_error(robot):
    """theta_knee = 180 deg - theta_ex_knee leaves the swing-knee muscle no moment arm."""
    from biped_hill.errors import ParameterError

    with pytest.raises(ParameterError, match="theta_ex_knee = .*zero moment arm"):
        run_gait(GaitParams(math.pi / 2), Geometry(0.15, math.pi / 2, math.radians(155)), robot=robot)


# ---------------------------------------------------------------------------- failures inside a sweep
def test_a_failing_gait_is_recorded_and_the_sweep_goes_on(monkeypatch):
    import biped_hill.sweep.tasks as sw

    real = sw.score_geometries

    def flaky(robot, planned, geos, hill, **kw):
        if np.any(np.isclose(geos.l_ex, 0.15)):
            raise FloatingPointError("planted failure at L_ex 0.15")
        return real(robot, planned, geos, hill, **kw)

    monkeypatch.setattr(sw, "score_geometries", flaky)
    r = run_sweep(SweepGrid.from_degrees(theta_knee=(84.0,)), Sampling(samples=60), jobs=1)
    err = r.dataset.error.sel(theta_knee=84.0)
    assert (err.sel(L_ex=0.15) == "FloatingPointError: planted failure at L_ex 0.15").all()
    assert (err.sel(L_ex=[0.1, 0.2]) == "").all()
    assert r.n_failed == 9 and np.isfinite(r.dataset.COT_Fh.sel(L_ex=0.2)).all()


# ---------------------------------------------------------------------------- interrupt and resume
GRID_ARGS = ["--theta-knee", "30:84:10", "--samples", "2500"]
_HOLDS = tempfile.TemporaryDirectory(prefix="biped-hill-hold-")  # the hold files of the subprocesses


def _cli(*args, hold=None, **kw):
    """The CLI in a subprocess; ``hold`` ("point:N", see biped_hill.signals.hold) makes it wait
    there, writing the file ``proc.held`` when it does."""
    env, held = None, None
    if hold:
        held = Path(_HOLDS.name) / f"held-{time.time_ns()}"
        env = {**os.environ, "BIPED_HILL_HOLD": hold, "BIPED_HILL_HOLD_FILE": str(held)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "biped_hill.cli", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        **kw,
    )
    proc.held = held
    return proc


def _wait_for_tasks(folder: Path, proc, n=1, timeout=120.0):
    """Until ``n`` tasks are checkpointed (and the sweep waits at its hold, if it has one)."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        if proc.poll() is not None:
            raise AssertionError(f"the sweep ended before it could be interrupted: {proc.communicate()}")
        if len(list(folder.glob("task-*.npz"))) >= n and (proc.held is None or proc.held.exists()):
            return
        time.sleep(0.02)
    raise AssertionError("no task finished in time")


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if int((d / "stat").read_text().split(") ")[1].split()[1]) == pid:
                    out.append(int(d.name))
            except (OSError, IndexError, ValueError):
                pass
    return out


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole")
    proc = _cli("sweep", "--out", str(out), *GRID_ARGS, "--jobs", "2")
    assert proc.wait(timeout=300) == 0, proc.communicate()
    return out


@pytest.mark.parametrize("sig, jobs", [(signal.SIGINT, "1"), (signal.SIGTERM, "2")])
def test_interrupted_sweep_keeps_finished_gaits_and_resumes_to_the_same_files(
    tmp_path, uninterrupted, sig, jobs, monkeypatch
):
    # every process that runs tasks waits at the start of its second one: the sweep cannot end
    # before the signal, however fast the machine (1 task kept with one process, 2 with two)
    proc = _cli("sweep", "--out", str(tmp_path), *GRID_ARGS, "--jobs", jobs, hold="task:2")
    try:
        _wait_for_tasks(tmp_path / PARTIAL, proc)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted" in err and "--resume" in err and "Traceback" not in err
    kept = sorted((tmp_path / PARTIAL).glob("task-*.npz"))
    assert 1 <= len(kept) <= int(jobs), [p.name for p in kept]
    assert not (tmp_path / "sweep.nc").exists()
    # finishing it computes only the tasks that were not kept
    import biped_hill.sweep.tasks as sw
    from biped_hill.sweep import resume_sweep

    computed = []
    real = sw._run_task
    monkeypatch.setattr(sw, "_run_task", lambda task: computed.append(task.name) or real(task))
    resume_sweep(tmp_path / PARTIAL, jobs=1)
    assert sorted(computed) == sorted(set(f"task-{k:04d}-000000000" for k in range(10)) - {p.stem for p in kept})
    # and the command writes the same files as an uninterrupted run
    resumed = _cli("sweep", "--resume", str(tmp_path))
    out, err = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, err
    for name in ("sweep.nc", "sweep.csv"):
        assert (tmp_path / name).read_bytes() == (uninterrupted / name).read_bytes(), name
    assert not (tmp_path / PARTIAL).exists()


def test_killed_worker_keeps_finished_gaits_and_resumes(tmp_path, uninterrupted):
    # each worker waits at the start of its second task: both are alive when one is killed
    proc = _cli("sweep", "--out", str(tmp_path), *GRID_ARGS, "--jobs", "2", hold="task:2")
    try:
        _wait_for_tasks(tmp_path / PARTIAL, proc)
        workers = _children(proc.pid)
        assert workers, "no worker processes found"
        os.kill(workers[0], signal.SIGKILL)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1, err
    assert "worker process died" in err and "Traceback" not in err
    resumed = _cli("sweep", "--resume", str(tmp_path))
    assert resumed.wait(timeout=300) == 0
    assert (tmp_path / "sweep.csv").read_bytes() == (uninterrupted / "sweep.csv").read_bytes()
    assert len(read_csv(tmp_path / "sweep.csv")) == 270


def test_the_exit_status_of_an_incomplete_sweep_comes_from_its_interrupted_field(tmp_path, monkeypatch, capsys):
    """130 for the user's interrupt, 1 for a failure, whatever the message says."""
    import biped_hill.sweep
    import biped_hill.sweep.tasks as tasks
    from biped_hill.cli import main
    from biped_hill.errors import SweepIncomplete

    def ctrl_c(task):
        raise KeyboardInterrupt

    monkeypatch.setattr(tasks, "_run_task", ctrl_c)
    with pytest.raises(SweepIncomplete) as caught:
        run_sweep(
            SweepGrid.from_degrees(theta_knee=(84.0,)), Sampling(samples=40), jobs=1, checkpoint=tmp_path / PARTIAL
        )
    assert caught.value.interrupted and (caught.value.done, caught.value.total) == (0, 27)
    for interrupted, message, status in ((True, "sweep stopped", 130), (False, "sweep not interrupted: failed", 1)):

        def stop(*args, interrupted=interrupted, message=message, **kw):
            raise SweepIncomplete(message, 0, 27, tmp_path / PARTIAL, interrupted=interrupted)

        monkeypatch.setattr(biped_hill.sweep, "run_sweep", stop)
        assert main(["sweep", "--out", str(tmp_path / "out")]) == status
        assert message in capsys.readouterr().err


def test_sigterm_as_interrupt_raises_keyboardinterrupt_and_restores_the_handler():
    from biped_hill.signals import sigterm_as_interrupt

    def mine(signum, frame):
        pass

    previous = signal.signal(signal.SIGTERM, mine)
    try:
        with pytest.raises(KeyboardInterrupt), sigterm_as_interrupt():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)  # the handler raises before this ends
        assert signal.getsignal(signal.SIGTERM) is mine
    finally:
        signal.signal(signal.SIGTERM, previous)


def test_resume_refuses_a_folder_of_another_sweep(tmp_path):
    folder = tmp_path / PARTIAL
    with pytest.raises(BipedHillError):
        from biped_hill.sweep import resume_sweep

        resume_sweep(folder)
    run_sweep(SweepGrid.from_degrees(theta_knee=(84.0,)), Sampling(samples=40), jobs=1, checkpoint=folder)
    with pytest.raises(BipedHillError, match="other parameters"):
        run_sweep(SweepGrid.from_degrees(theta_knee=(66.0,)), Sampling(samples=40), jobs=1, checkpoint=folder)


# ---------------------------------------------------------------------------- atomic files
def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "result.csv"
    target.write_text("old complete content\n")

    def half_then_fail(p):
        p.write_text("half a fi")
        raise OSError("disk full (planted)")

    with pytest.raises(OutputError, match="result.csv: cannot write .disk full .planted"):
        atomic_write(target, half_then_fail)
    assert target.read_text() == "old complete content\n"
    assert [p.name for p in tmp_path.iterdir()] == ["result.csv"]


@pytest.mark.slow
def test_every_output_goes_through_a_temporary_name(tmp_path, monkeypatch):
    """Readers never see a half-written file: every file of reproduce is renamed into place."""
    from biped_hill.reproduce import reproduce

    renamed = []
    real = os.replace

    def spy(src, dst):
        renamed.append(Path(dst).name)
        assert Path(src).name.startswith(".") and ".tmp-" in Path(src).name
        return real(src, dst)

    monkeypatch.setattr(os, "replace", spy)
    reproduce(tmp_path, SweepGrid.from_degrees(theta_knee=(84.0,), l_ex=(0.15,)), Sampling(samples=60), jobs=1)
    written = {p.name for p in tmp_path.rglob("*") if p.is_file()}
    assert written <= set(renamed), written - set(renamed)
