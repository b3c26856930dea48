"""Issue 27 item 4: a checkpoint task file carries its identity (its indices and a hash of the grid
and settings) and a checksum of its content; a file copied over another, or edited (NaN-filled),
is named on stderr and computed again, and a manifest that is not a regular file of sane size is
refused in one line (a FIFO does not hang the resume, /dev/zero does not exhaust the memory)."""

import logging
import os
import shutil
import threading

import numpy as np
import pytest

from biped_hill.errors import CheckpointError
from biped_hill.params import Sampling
from biped_hill.sweep import SweepGrid, resume_sweep, run_sweep

GRID = SweepGrid.from_degrees(theta_knee=(84.0, 66.0), l_ex=(0.15,))
SAMPLING = Sampling(samples=40)


@pytest.fixture(scope="module")
def fresh():
    """The sweep without a checkpoint: what every resume must give."""
    return run_sweep(GRID, SAMPLING, jobs=1).dataset


@pytest.fixture
def folder(tmp_path):
    folder = tmp_path / "partial"
    run_sweep(GRID, SAMPLING, jobs=1, checkpoint=folder)
    assert sorted(p.name for p in folder.glob("task-*.npz")) == ["task-0000-000000000.npz", "task-0001-000000000.npz"]
    return folder


def _same(a, b):
    for name in a.data_vars:
        x, y = a[name].values, b[name].values
        if x.dtype.kind == "f":
            assert np.array_equal(x, y, equal_nan=True), name
        else:
            assert (x == y).all(), name


def _resume_recomputing(folder, caplog, monkeypatch):
    import biped_hill.sweep.tasks as tasks

    computed, real = [], tasks._run_task
    monkeypatch.setattr(tasks, "_run_task", lambda task: computed.append(task.name) or real(task))
    with caplog.at_level(logging.WARNING, logger="biped_hill"):
        ds = resume_sweep(folder, jobs=1).dataset
    return ds, computed, caplog.text


def test_a_task_file_copied_over_another_is_named_and_recomputed(folder, fresh, caplog, monkeypatch):
    shutil.copyfile(folder / "task-0000-000000000.npz", folder / "task-0001-000000000.npz")
    ds, computed, log = _resume_recomputing(folder, caplog, monkeypatch)
    assert computed == ["task-0001-000000000"], computed
    assert "task-0001-000000000.npz" in log and "task-0000-000000000" in log, log  # what it is, and whose
    _same(ds, fresh)


def _rewrite(path, change):
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    change(arrays)
    with open(path, "wb") as fh:
        np.savez(fh, **arrays)


def test_a_nan_filled_task_file_is_named_and_recomputed(folder, fresh, caplog, monkeypatch):
    def nan(arrays):
        for k, v in arrays.items():
            if v.dtype.kind == "f":
                arrays[k] = np.full_like(v, np.nan)

    _rewrite(folder / "task-0001-000000000.npz", nan)
    ds, computed, log = _resume_recomputing(folder, caplog, monkeypatch)
    assert computed == ["task-0001-000000000"], computed
    assert "task-0001-000000000.npz" in log and "checksum" in log, log
    _same(ds, fresh)


def test_a_task_file_of_another_grid_is_recomputed(tmp_path, fresh, caplog, monkeypatch):
    """The same indices in a sweep of other settings (here the samples) are another task."""
    other = tmp_path / "other"
    run_sweep(GRID, Sampling(samples=41), jobs=1, checkpoint=other)
    folder = tmp_path / "partial"
    run_sweep(GRID, SAMPLING, jobs=1, checkpoint=folder)
    shutil.copyfile(other / "task-0001-000000000.npz", folder / "task-0001-000000000.npz")
    ds, computed, log = _resume_recomputing(folder, caplog, monkeypatch)
    assert computed == ["task-0001-000000000"], computed
    assert "other grid or settings" in log, log
    _same(ds, fresh)


def test_a_task_file_of_the_old_format_is_named_and_recomputed(folder, fresh, caplog, monkeypatch):
    def strip(arrays):
        arrays.pop("identity")
        arrays.pop("checksum")

    _rewrite(folder / "task-0000-000000000.npz", strip)
    ds, computed, log = _resume_recomputing(folder, caplog, monkeypatch)
    assert computed == ["task-0000-000000000"], computed
    assert "no identity" in log, log
    _same(ds, fresh)


def _replace_manifest(folder, make):
    m = folder / "manifest.json"
    m.unlink()
    make(m)


def test_a_manifest_that_is_a_fifo_is_refused_at_once(folder):
    _replace_manifest(folder, os.mkfifo)
    result = {}

    def resume():
        try:
            resume_sweep(folder, jobs=1)
        except CheckpointError as exc:
            result["error"] = str(exc)

    t = threading.Thread(target=resume, daemon=True)
    t.start()
    t.join(30)
    if t.is_alive():  # unblock the reader that hangs on the FIFO, then fail
        os.close(os.open(folder / "manifest.json", os.O_WRONLY | os.O_NONBLOCK))
        pytest.fail("resume hangs on a FIFO manifest")
    assert "not a regular file" in result.get("error", ""), result


def test_a_manifest_linked_to_dev_zero_is_refused(folder):
    _replace_manifest(folder, lambda m: m.symlink_to("/dev/zero"))
    with pytest.raises(CheckpointError, match="not a regular file"):
        resume_sweep(folder, jobs=1)


def test_a_huge_manifest_is_refused(folder):
    def huge(m):
        with open(m, "wb") as fh:
            fh.truncate(64 * 2**20)  # sparse: 64 MiB of zeros

    _replace_manifest(folder, huge)
    with pytest.raises(CheckpointError, match="too large"):
        resume_sweep(folder, jobs=1)
