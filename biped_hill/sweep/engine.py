"""Where a sweep's tasks run: in this process, in a pool of worker processes, or on Dask.

:func:`worker_count` picks the processes from the size of the work (a pool costs more than it
saves on a small grid); :func:`execute` runs the tasks, saves each one to the checkpoint
folder as it finishes, and stops cleanly on Ctrl-C, SIGTERM, a dead or a stopped worker.
"""

from __future__ import annotations

import importlib
import os
import threading
import time
from pathlib import Path

from ..errors import BipedHillError, ParameterError, error_line
from ..limits import affordable_processes
from ..params import Sampling
from ..signals import hold, sigterm_as_interrupt, worker_signals
from . import tasks as _tasks_module
from .checkpoint import _save_task

DASK_CONNECT_TIMEOUT = "20s"
WATCH_PERIOD = 1.0  # s between the parent's checks of its workers
STOPPED_WORKER_GRACE = 30.0  # s a worker may stay stopped (SIGSTOP, a debugger) before the sweep gives up
# When a pool pays off. Work is counted in gaits scored at the default 400 samples, a plan and
# its dynamics solve costing about PLAN_WORK of them (measured: 9 ms a plan, 0.47 ms a gait,
# process time). A pool of n workers costs a fixed ~0.08 s (fork, shipping tasks and results:
# the paper's 108 gaits, ~190 units, take 0.046 s in one process and 0.102 s in a pool of two),
# about 320 units, and saves (1 - 1/n) of the work: two processes pay off from ~650 units on.
# One more process per MIN_WORK_PER_PROCESS units keeps each worker's share above that cost.
PLAN_WORK = 20
MIN_WORK_PER_PROCESS = 500
DEFAULT_SAMPLES = Sampling().samples  # the sampling task_work counts in


class _Stopped(Exception):
    """The tasks stopped before the end (why: the message)."""

    def __init__(self, why: str, interrupted: bool = False):
        super().__init__(why)
        self.interrupted = interrupted


def task_work(tasks) -> float:
    """The work of some tasks in gaits scored at 400 samples: each gait, plus PLAN_WORK a plan."""
    return sum((PLAN_WORK + t.size) * t.sampling.samples / DEFAULT_SAMPLES for t in tasks)


def check_jobs(jobs) -> None:
    """ParameterError unless ``jobs`` (worker processes) is None or a positive integer."""
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ParameterError("jobs", jobs, "must be a positive integer")


def worker_count(jobs: int | None, tasks, scheduler: str | None = None, per_process: float | None = None) -> int:
    """The processes to run ``tasks`` on.

    An explicit ``jobs`` wins (capped by the number of tasks, except on Dask, where it is the
    cluster's size); None picks one process per ``MIN_WORK_PER_PROCESS`` of work, at most one
    per core and per task, and (given the estimated peak memory of one, ``per_process`` bytes)
    no more than fit in memory together.
    """
    if scheduler is not None:
        return jobs if jobs is not None else (os.cpu_count() or 1)
    if jobs is not None:
        return min(jobs, max(1, len(tasks)))
    by_work = int(task_work(tasks) // MIN_WORK_PER_PROCESS)
    by_memory = len(tasks) if per_process is None else affordable_processes(per_process)
    return max(1, min(os.cpu_count() or 1, len(tasks), by_work, by_memory))


def execute(tasks, jobs: int, folder: Path | None, bar, scheduler: str | None = None) -> list:
    """Run ``tasks`` (in this process for jobs == 1, else in worker processes or on a Dask
    cluster); each finished task is saved to ``folder`` unless it failed for the machine.

    Returns the (task, results) pairs in the order they finished; raises _Stopped.
    """
    results = []

    def finished(task, out):
        if folder is not None and not out.get("environment"):
            _save_task(folder, task, out)
        results.append((task, out))
        bar.update(task.size)

    try:
        with sigterm_as_interrupt():
            if scheduler is not None:
                _execute_dask(tasks, scheduler, jobs, finished)
            elif jobs == 1:
                _import_xarray_meanwhile()
                for task in tasks:
                    finished(task, _run(task))
            else:
                _execute_pool(tasks, jobs, finished)
    except KeyboardInterrupt:
        raise _Stopped("interrupted", interrupted=True) from None
    return results


def _execute_pool(tasks, jobs: int, finished) -> None:
    import multiprocessing as mp  # here: a sweep in one process needs neither
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    context = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
    others = {p.pid for p in mp.active_children()}  # children that are not the pool's
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=_worker_init, initargs=(os.getpid(),))

    def workers():
        return [p for p in mp.active_children() if p.pid not in others]

    stopped = True
    try:
        futures = {pool.submit(_run, t): t for t in tasks}
        _import_xarray_meanwhile()  # the workers are forked now
        try:
            pending, stopped_since = set(futures), {}
            while pending:
                done, pending = wait(pending, timeout=WATCH_PERIOD, return_when=FIRST_COMPLETED)
                for fut in done:
                    finished(futures[fut], fut.result())
                _check_stopped_workers(workers(), stopped_since)
        except BrokenProcessPool:
            raise _Stopped("a worker process died") from None
        stopped = False
    finally:
        if stopped:  # do not wait for running tasks: their results would be lost anyway
            for proc in workers():
                if proc.is_alive():  # a stopped worker ignores SIGTERM until continued
                    proc.kill() if _process_state(proc.pid) == "T" else proc.terminate()
        pool.shutdown(wait=True, cancel_futures=True)


def _import_xarray_meanwhile() -> None:
    """Import xarray (for the results) in a thread while the tasks are computed."""
    threading.Thread(target=importlib.import_module, args=("xarray",), daemon=True).start()


def _process_state(pid: int) -> str:
    """The one-letter state of a process from /proc ("T": stopped), "" when unknown."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(") ", 1)[1].split()[0]
    except (OSError, IndexError):
        return ""


def _check_stopped_workers(workers, stopped_since: dict) -> None:
    """Stop the sweep when a worker has been stopped for longer than STOPPED_WORKER_GRACE."""
    now = time.monotonic()
    for proc in workers:
        if _process_state(proc.pid) in ("T", "t"):
            since = stopped_since.setdefault(proc.pid, now)
            if now - since > STOPPED_WORKER_GRACE:
                raise _Stopped(f"worker process {proc.pid} has been stopped for {now - since:.0f} s (SIGSTOP?)")
        else:
            stopped_since.pop(proc.pid, None)


def _run(task):
    """Run one task wherever the engine runs it (the "task" point of the test hook
    :func:`~biped_hill.signals.hold` is at its start)."""
    hold("task")
    return _tasks_module._run_task(task)


def _worker_init(parent: int | None = None):  # pragma: no cover - runs in worker processes
    worker_signals(parent)  # orphaned workers would block on the result pipe forever: they end with it


# ---------------------------------------------------------------------------- Dask
def _dask_client(scheduler: str, jobs: int):
    """A distributed Client: a LocalCluster for "local", else the scheduler at that address."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise BipedHillError(
            "--scheduler needs dask.distributed: pip install 'biped_hill[dask]' (or pip install 'dask[distributed]')"
        ) from None
    if scheduler == "local":
        cluster = LocalCluster(
            n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=None, host="127.0.0.1"
        )
        return Client(cluster), cluster
    return _connect(Client, scheduler), None


def _connect(client_class, scheduler: str):
    """A Client of the scheduler at ``scheduler``, or BipedHillError (one line) within
    DASK_CONNECT_TIMEOUT whatever answers there: Client's own timeout covers only the connection,
    so something that accepts it and never completes Dask's handshake (an HTTP server) would
    hang it, and a reply that is not Dask's protocol raises anything (a 3 EiB frame length is a
    MemoryError). The attempt runs in a daemon thread; a Client it makes after the deadline is closed."""
    from dask.utils import parse_timedelta

    seconds = float(parse_timedelta(DASK_CONNECT_TIMEOUT))
    box: dict = {}
    abandoned = threading.Event()

    def attempt():
        try:
            client = client_class(scheduler, timeout=DASK_CONNECT_TIMEOUT)
        except BaseException as exc:  # noqa: BLE001 - any failure to connect is reported below
            box["error"] = exc
            return
        box["client"] = client
        if abandoned.is_set():
            client.close()

    thread = threading.Thread(target=attempt, daemon=True, name="dask-connect")
    thread.start()
    thread.join(seconds)
    if thread.is_alive():
        abandoned.set()
        raise BipedHillError(f"scheduler = {scheduler!r}: no Dask scheduler answered within {seconds:g} s")
    if "client" in box:
        return box["client"]
    why = error_line(box["error"])
    raise BipedHillError(f"scheduler = {scheduler!r}: cannot connect to a Dask scheduler ({why})") from None


def _execute_dask(tasks, scheduler: str, jobs: int, finished) -> None:
    client, cluster = _dask_client(scheduler, jobs)
    futures = []
    try:
        from distributed import as_completed

        futures = {client.submit(_run, t, pure=False): t for t in tasks}
        for fut in as_completed(futures):
            if fut.status == "error":
                raise _Stopped(f"a Dask worker failed ({error_line(fut.exception())})")
            finished(futures[fut], fut.result())
    finally:
        for fut in futures:
            fut.cancel()
        client.close()
        if cluster is not None:
            cluster.close()
