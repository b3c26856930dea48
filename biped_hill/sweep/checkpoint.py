"""Checkpoints of a sweep: the manifest, one file per finished task, resume, clean-up.

A checkpoint folder holds ``manifest.json`` (every parameter of the sweep, so that a resume
recomputes nothing else) and one ``task-KKKK-GGGGGGGGG.npz`` per finished task, each written
atomically as the task finishes. A task file records its identity (its indices and a hash of the
grid and settings, :func:`task_identity`) and a SHA-256 checksum of its arrays; at a resume a file
whose identity or checksum does not match (copied over another task's file, edited, written before
task files had an identity) is named on stderr and its task computed again.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import re
import stat
from dataclasses import asdict, fields
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import __version__
from ..errors import CheckpointError, OutputError, error_line
from ..files import atomic_write, remove_stale_temporaries
from ..jsonio import OMIT_DEFAULT
from ..params import FeasibilityRules, Sampling, TemplateParams
from .grid import PLAN_VARS, RESIDUALS, SPEED_VARS, SweepGrid

if TYPE_CHECKING:
    from .tasks import _Task

LOG = logging.getLogger("biped_hill")
PARTIAL = "partial"  # the checkpoint folder's name inside the CLI's --out folder
TASK_FILE = re.compile(r"^task-\d{4,}-\d{9}\.npz$")
MANIFEST = "manifest.json"
MANIFEST_MAX_BYTES = 4 * 2**20  # a manifest is a few kB (its grid's values): anything this large is not one
IDENTITY, CHECKSUM = "identity", "checksum"  # the task file's arrays that identify and check it


def urdf_sha256(urdf) -> str | None:
    """SHA-256 of a URDF file (None for the shipped model)."""
    if urdf is None:
        return None
    return hashlib.sha256(Path(urdf).read_bytes()).hexdigest()


def _manifest(
    grid,
    sampling,
    template,
    urdf,
    chunk,
    anchor,
    clearance=None,
    rules=None,
    costs=(),
    objective=None,
    speed=None,
    body=(),
) -> dict:
    out = {
        "biped_hill_version": __version__,
        "anchor": anchor,
        "grid": _grid_record(grid),  # SI, exactly: a grid given in radians resumes bit for bit
        "angle_unit": "rad",
        "sampling": asdict(sampling),
        "template": asdict(template),
        "urdf": None if urdf is None else str(urdf),
        "urdf_sha256": urdf_sha256(urdf),
        "chunk": chunk,
    }
    # only when set, so that a checkpoint of the paper's rules keeps its manifest
    if clearance is not None:
        out["clearance"] = clearance
    if rules is not None and rules != FeasibilityRules():
        out["rules"] = asdict(rules)
    if costs:
        out["costs"] = list(costs)
    if objective is not None and tuple(objective) != ("work", "contractile"):
        out["cost"], out["cost_level"] = objective
    if speed is not None:  # the template is the one given; each plan point's xd0 is solved for it
        out["speed"] = speed
    if body:  # the body's non-default fields (leg_reference, torso)
        out["body"] = dict(body)
    return out


def _grid_record(grid: SweepGrid) -> dict:
    """The grid as a manifest records it: every field (SI), but the axes not swept (None), so that
    a sweep without template axes records what it did before they were axes (and the slack rule
    only when it is not the default's)."""
    omit = {f.name for f in fields(grid) if f.metadata.get(OMIT_DEFAULT) and getattr(grid, f.name) == f.default}
    return {k: v for k, v in asdict(grid).items() if v is not None and k not in omit}


def _recorded(manifest: dict) -> dict:
    """A manifest as this version writes it: one written before the Hill convention was an
    option recorded the physical convention implicitly, one written before the grid held
    radians (no ``angle_unit``) its angles in degrees."""
    if isinstance(manifest.get("grid"), dict):
        manifest["grid"].setdefault("hill_convention", "physical")
        manifest["grid"].setdefault("arrangement", "single")
        manifest["grid"].setdefault("sharing", "min-tension2")
        converted = None if "angle_unit" in manifest else _grid_in_radians(manifest["grid"])
        if converted is not None:  # written before the grid held radians: its degrees converted
            manifest["grid"], manifest["angle_unit"] = converted, "rad"
    if isinstance(manifest.get("sampling"), dict):  # written before the PMB sampling was an option
        from ..params import PMB_SAMPLES

        manifest["sampling"].setdefault("pmb_samples", PMB_SAMPLES)
    manifest.setdefault("urdf_sha256", None)  # (a recorded URDF without its hash cannot be checked: refused)
    return manifest


def _grid_in_radians(grid: dict) -> dict:
    """A manifest's grid of before the grid held radians (angles in degrees) as this version records
    it: radians, the degrees kept as labels. None for a damaged grid (:func:`sweep_from_manifest`
    names what is wrong with it)."""
    try:
        return json.loads(json.dumps(_grid_record(SweepGrid.from_dict(grid))))
    except (TypeError, ValueError):
        return None


def open_checkpoint(folder: Path, manifest: dict, tasks: list[_Task]) -> list[tuple[_Task, dict]]:
    """Create the checkpoint folder (or check that it holds this sweep); the tasks found finished there.

    Raises OutputError when the folder cannot be made, CheckpointError when it holds another
    sweep; damaged task files are logged and computed again.
    """
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{folder}: cannot create the checkpoint folder ({exc.strerror or exc})") from None
    remove_stale_temporaries(folder)
    mpath = folder / MANIFEST
    if mpath.exists() or mpath.is_symlink():
        recorded = _recorded(read_manifest(folder))
        if recorded != json.loads(json.dumps(manifest)):
            version = recorded.get("biped_hill_version")
            if version != manifest["biped_hill_version"]:  # the likeliest reason: say it
                raise CheckpointError(
                    f"{folder}: holds a sweep written by biped_hill {version}, this is "
                    f"{manifest['biped_hill_version']}; finish it with that version, or use another folder"
                )
            raise CheckpointError(f"{folder}: holds a sweep with other parameters; use another folder")
    else:
        atomic_write(mpath, lambda p: p.write_text(json.dumps(manifest, indent=1)))
    return _finished_tasks(folder, tasks)


def _finished_tasks(folder: Path, tasks: list[_Task]) -> list[tuple[_Task, dict]]:
    done, damaged = [], []
    for task in tasks:
        path = folder / f"{task.name}.npz"
        if path.exists() and not path.is_file():
            raise CheckpointError(f"{path}: not a file where a checkpoint belongs; remove it to resume")
        if path.exists():
            try:
                done.append((task, _load_task(path, task)))
            except ValueError as exc:
                damaged.append(f"{path.name} ({exc})")
    if damaged:
        LOG.warning(
            "biped-hill: recomputing %d damaged checkpoint(s) in %s: %s", len(damaged), folder, "; ".join(damaged)
        )
    return done


def kept_gaits(folder: Path | None, tasks: list[_Task]) -> int:
    """Gaits whose task file is in the checkpoint folder (0 without one)."""
    return sum(t.size for t in tasks if folder is not None and (folder / f"{t.name}.npz").exists())


def _damaged(mpath: Path, why: str) -> CheckpointError:
    return CheckpointError(f"{mpath}: damaged manifest ({why}); delete {mpath.parent} to start over")


def _check_regular(mpath: Path) -> None:
    """CheckpointError unless ``mpath`` is a regular file (after links) of at most MANIFEST_MAX_BYTES:
    a FIFO would block the reader, a link to /dev/zero would fill the memory."""
    try:
        st = os.stat(mpath)
    except OSError as exc:
        raise CheckpointError(f"{mpath}: cannot read ({exc.strerror or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        raise CheckpointError(f"{mpath}: not a regular file (a FIFO, device or folder); remove it to start over")
    if st.st_size > MANIFEST_MAX_BYTES:
        raise CheckpointError(
            f"{mpath}: too large for a manifest ({st.st_size} bytes > {MANIFEST_MAX_BYTES}); remove it to start over"
        )


def read_manifest(folder) -> dict:
    """The manifest of a checkpoint folder, checked; CheckpointError naming the file if damaged,
    not a regular file or too large."""
    mpath = Path(folder) / MANIFEST
    _check_regular(mpath)
    try:
        m = json.loads(mpath.read_text())
    except OSError as exc:
        raise CheckpointError(f"{mpath}: cannot read ({exc.strerror or exc})") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise _damaged(mpath, error_line(exc)) from None
    need = {"grid": dict, "sampling": dict, "template": dict, "chunk": int}
    bad = [k for k, kind in need.items() if not isinstance(m, dict) or not isinstance(m.get(k), kind)]
    if bad:
        raise _damaged(mpath, f"missing or wrong {', '.join(bad)}")
    if m.get("angle_unit", "rad") != "rad":  # "rad", or none at all (written in degrees, before it)
        raise _damaged(mpath, f"angle_unit = {m['angle_unit']!r}, not 'rad'")
    return m


def _grid(record: dict, angle_unit) -> SweepGrid:
    """The SweepGrid of a manifest's grid record: radians (``angle_unit`` "rad") or degrees (None)."""
    if angle_unit is None:
        return SweepGrid.from_dict(record)
    return SweepGrid(**{k: v if isinstance(v, str | dict) else tuple(v) for k, v in record.items()})


def sweep_from_manifest(folder) -> dict:
    """The run_sweep arguments recorded in a checkpoint folder (CheckpointError if unusable)."""
    folder = Path(folder)
    m = _recorded(read_manifest(folder))
    mpath = folder / MANIFEST
    try:
        kwargs = dict(
            grid=_grid(m["grid"], m.get("angle_unit")),
            sampling=Sampling(**m["sampling"]),
            template=TemplateParams(**m["template"]),
            urdf=m.get("urdf"),
            chunk=m["chunk"],
            anchor=m.get("anchor", "hip"),
            clearance=m.get("clearance"),
            rules=FeasibilityRules(**m["rules"]) if "rules" in m else None,
            costs=tuple(m.get("costs", ())),
            cost=m.get("cost", "work"),
            cost_level=m.get("cost_level", "contractile"),
            speed=m.get("speed"),
            **m.get("body", {}),
        )
    except (TypeError, ValueError) as exc:
        raise _damaged(mpath, error_line(exc)) from None
    urdf = kwargs["urdf"]
    if urdf is not None:
        if not isinstance(urdf, str):
            raise _damaged(mpath, f"urdf = {urdf!r}")
        if not Path(urdf).exists():
            raise CheckpointError(f"{mpath}: the sweep's robot model {urdf} no longer exists")
        if not Path(urdf).is_file():
            raise CheckpointError(f"{mpath}: the sweep's robot model {urdf} is no longer a file")
        try:
            sha = urdf_sha256(urdf)
        except OSError as exc:
            raise CheckpointError(
                f"{mpath}: cannot read the sweep's robot model {urdf} ({exc.strerror or exc})"
            ) from None
        if sha != m.get("urdf_sha256"):
            raise CheckpointError(f"{mpath}: the sweep's robot model {urdf} changed since the sweep started")
    return kwargs


def remove_checkpoint(folder) -> bool:
    """Delete the files a sweep wrote in its checkpoint folder, and the folder if then empty.

    Other files (a user's) are never deleted; returns True when the folder is gone.
    """
    folder = Path(folder)
    if not folder.is_dir():
        return True
    remove_stale_temporaries(folder)
    for p in folder.iterdir():
        if (p.name == MANIFEST or TASK_FILE.match(p.name)) and p.is_file() and not p.is_symlink():
            p.unlink()
    try:
        folder.rmdir()
    except OSError:
        LOG.warning("biped-hill: kept %s: it holds files the sweep did not write", folder)
        return False
    return True


def task_identity(task: _Task) -> str:
    """What a task file must be the result of: the task's indices and the SHA-256 of its grid and
    settings (sampling, template, robot model, anchor, clearance, rules, costs), as one JSON string."""
    settings = {
        "grid": _grid_record(task.grid),
        "sampling": asdict(task.sampling),
        "template": asdict(task.template),
        "urdf": None if task.urdf is None else str(task.urdf),
        "anchor": task.anchor,
        "clearance": task.clearance,
        "rules": asdict(task.rules),
        "costs": [list(c) for c in task.costs],
    }
    if task.body:  # only when set: the paper's body keeps its task identities
        settings["body"] = dict(task.body)
    digest = hashlib.sha256(json.dumps(settings, sort_keys=True, default=str).encode()).hexdigest()
    return json.dumps({"task": task.name, "k": task.k, "g0": task.g0, "g1": task.g1, "settings": digest})


def _checksum(arrays: dict) -> str:
    """SHA-256 of a task file's arrays (names, dtypes, shapes and bytes, in name order; not the checksum)."""
    h = hashlib.sha256()
    for name in sorted(k for k in arrays if k != CHECKSUM):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _save_task(folder: Path, task: _Task, out: dict) -> None:
    arrays = {k: v for k, v in out.items() if k not in ("plan", "environment")}
    arrays["infeasible_reasons"] = np.asarray(arrays["infeasible_reasons"], dtype=str)
    arrays["error"] = np.asarray(arrays["error"], dtype=str)
    arrays["plan_names"] = np.array(list(out["plan"]), dtype=str)
    arrays["plan_values"] = np.array(list(out["plan"].values()), dtype=float)
    arrays[IDENTITY] = np.array(task_identity(task))
    arrays[CHECKSUM] = np.array(_checksum(arrays))

    def write(p):
        with open(p, "wb") as fh:
            np.savez(fh, **arrays)

    atomic_write(folder / f"{task.name}.npz", write)


def _load_task(path: Path, task: _Task | None = None) -> dict:
    """A saved task; ValueError when the file is damaged or does not fit ``task``."""
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except Exception as exc:  # truncated, garbage, empty, not an npz
        raise ValueError(error_line(exc)) from None
    if task is not None:
        _check_identity(arrays, task)
    try:
        out = {k: v for k, v in arrays.items() if k not in ("plan_names", "plan_values", IDENTITY, CHECKSUM)}
        out["plan"] = dict(zip(arrays["plan_names"].tolist(), arrays["plan_values"].tolist(), strict=True))
    except Exception as exc:  # missing or mismatched plan arrays
        raise ValueError(error_line(exc)) from None
    if task is not None:
        from .tasks import muscle_names

        n = (task.g1 - task.g0, len(task.grid.hill_sets()))
        shapes = {
            "f_max": n,
            "cot_f": n,
            "cot_fh": n,
            "feasible": n,
            "infeasible_reasons": n,
            "error": n,
            "peak_tension": n + (len(muscle_names(task.grid, task.urdf)),),
            "peak_fh": n + (len(muscle_names(task.grid, task.urdf)),),
        }
        shapes.update({f"COT_{level}_{model}": n for model, level in task.costs})
        for k, shape in shapes.items():
            if k not in out or out[k].shape != shape:
                raise ValueError(f"array {k} missing or of shape {getattr(out.get(k), 'shape', None)}, not {shape}")
        if not set(out["plan"]) <= set(RESIDUALS) | set(PLAN_VARS) | set(SPEED_VARS):
            raise ValueError("unknown plan variables")
        if out["feasible"].dtype != bool or out["error"].dtype.kind != "U":
            raise ValueError("arrays of the wrong type")
    for k in ("infeasible_reasons", "error"):
        out[k] = out[k].astype(object)
    return out


def _check_identity(arrays: dict, task: _Task) -> None:
    """ValueError unless the file's identity is ``task``'s and its checksum matches its arrays."""
    if IDENTITY not in arrays or CHECKSUM not in arrays:
        raise ValueError("no identity or checksum: written by an older version")
    if arrays[CHECKSUM].shape != () or str(arrays[CHECKSUM]) != _checksum(arrays):
        raise ValueError("checksum mismatch: the file was changed after it was written")
    try:
        found = json.loads(str(arrays[IDENTITY]))
        mine = json.loads(task_identity(task))
        same_task = all(found[k] == mine[k] for k in ("k", "g0", "g1"))
    except (ValueError, TypeError, KeyError):
        raise ValueError("unreadable identity") from None
    if not same_task:
        raise ValueError(f"holds the result of {found.get('task')}, not of {task.name}")
    if found["settings"] != mine["settings"]:
        raise ValueError("the result of this task for other grid or settings")
