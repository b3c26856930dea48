"""Every (speed, actuation) of a comparison as a checkpointed task, and the comparison's records.

:class:`CompareSpec` is what defines a comparison (speeds, actuations, objective, setting,
search budget, seed): its manifest in the checkpoint folder, which ``--resume`` must match.
:func:`run_task` co-optimizes one (speed, actuation) (warm-started from the optimum of the
neighbouring lower speed of the same actuation) and returns its record: a JSON object with the
optimum's complete inputs (:class:`~biped_hill.runfile.GaitInputs`), every cost model at every
level, its energy budget, timing and its verification by forward dynamics. :func:`run_compare`
runs the tasks in this process, a pool of processes or on Dask, each one as soon as its
neighbour is done, saves each record as it finishes (``tasks/<actuation>-<i>.json``) and, given
a checkpoint, runs only the missing ones: a resumed comparison writes the same records (up to
the measured seconds of the tasks run again). Once every task is done, :func:`backward_pass`
gives each speed its upper neighbour's optimum where that is feasible and cheaper there (the
checkpoint keeps the forward records). :func:`compare_dataset` gathers the records into the
xarray Dataset of ``compare.nc``.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import space as _space
from ..costs import COST_MODELS, LEVELS
from ..errors import BipedHillError, CheckpointError, ParameterError
from ..files import atomic_write
from ..jsonio import to_jsonable
from ..runfile import GaitInputs
from .actuations import ACTUATIONS, actuation, own_levels
from .continuity import JUMP_TOLERANCE, TaskContinuity, by_task, speed_steps
from .cooptimize import FIBRE_FRACTION, Setting, co_optimize, variables

MANIFEST = "manifest.json"
# the records' format: 2 adds each record's "neighbour" (the continuity check) and the search's
# START; 3 keeps only the actuation's own levels in its costs and energy budget (own_levels); a
# checkpoint of another format is not resumed (its records would mix with these)
FORMAT = 3
TASKS = "tasks"
VERIFIED_LEVEL = "muscle-end"  # the level compare verifies its optima at (the contractile one: verify --params)
HUMAN_BAND = (
    3.5,
    4.2,
)  # J/(kg m), net metabolic, human running 2-5 m/s (Margaria et al. 1963; di Prampero et al. 2005)
HUMAN_SOURCE = "Margaria et al. 1963; di Prampero et al. 2005"
DEFAULT_SPEEDS = (2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0)  # --speeds 2:5:7


@dataclass(frozen=True, kw_only=True)
class CompareSpec:
    """What defines a comparison.

    Attributes
    ----------
    speeds : tuple of float, m/s (increasing)
    actuations : tuple of str
        Names of :data:`~biped_hill.compare.ACTUATIONS`.
    cost : str or None
        The objective's cost model for every actuation (None: each actuation's own).
    setting : Setting
    seed, maxiter, popsize, polish : int
        The search (:func:`~biped_hill.compare.co_optimize`).
    verify : bool
        Verify each optimum by forward dynamics.
    backward : bool
        Run :func:`backward_pass` once every task is done (default True): each speed takes its
        upper neighbour's optimum where that is cheaper there.
    """

    speeds: tuple = DEFAULT_SPEEDS
    actuations: tuple = tuple(ACTUATIONS)
    cost: str | None = None
    setting: Setting = field(default_factory=Setting)
    seed: int = 0
    maxiter: int = 1
    popsize: int = 1
    polish: int = 20
    verify: bool = True
    backward: bool = True

    def __post_init__(self):
        speeds = tuple(float(s) for s in self.speeds)
        if not speeds or any(not math.isfinite(s) or s <= 0 for s in speeds) or list(speeds) != sorted(set(speeds)):
            raise ParameterError("speeds", self.speeds, "must be positive, distinct and increasing (m/s)")
        object.__setattr__(self, "speeds", speeds)
        acts = tuple(actuation(a).name for a in self.actuations)
        if not acts or len(set(acts)) != len(acts):
            raise ParameterError("actuations", self.actuations, "must name distinct actuations")
        object.__setattr__(self, "actuations", acts)
        for a in acts:
            if self.cost is not None:
                from ..costs import cost_model

                cost_model(self.cost).check(actuation(a).level, self.setting.hill.convention)
        for name in ("verify", "backward"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(name, getattr(self, name), "must be True or False")
        for name, lo in (("seed", 0), ("maxiter", 1), ("popsize", 1), ("polish", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise ParameterError(name, v, f"must be an integer >= {lo}")

    def to_dict(self) -> dict:
        """The manifest's record (the setting as a gait-inputs object of its fields)."""
        s = self.setting
        base = GaitInputs(gait=s.gait, hill=s.hill, rules=s.rules, sampling=s.sampling).to_dict()
        return to_jsonable(
            {
                "format": FORMAT,
                "speeds": self.speeds,
                "actuations": self.actuations,
                "cost": self.cost,
                "setting": {k: base[k] for k in ("gait", "hill", "rules", "sampling")},
                "seed": self.seed,
                "maxiter": self.maxiter,
                "popsize": self.popsize,
                "polish": self.polish,
                "verify": self.verify,
                "backward": self.backward,
            }
        )

    def tasks(self) -> list[tuple[int, str]]:
        """Every (speed index, actuation), by speed then actuation."""
        return [(i, a) for i in range(len(self.speeds)) for a in self.actuations]


def task_name(i: int, act: str) -> str:
    """A task's checkpoint name: ``<actuation>-<speed index>``."""
    return f"{act}-{i:03d}"


def is_task_name(name: str) -> bool:
    """Whether ``name`` is a :func:`task_name` (a known actuation, a speed index of three digits or more)."""
    act, sep, index = name.rpartition("-")
    return bool(sep) and act in ACTUATIONS and len(index) >= 3 and index.isdigit()


# ---------------------------------------------------------------------------- one task
_ROBOT = {}


def _robot():
    from ..model import load_robot

    if "robot" not in _ROBOT:
        _ROBOT["robot"] = load_robot()
    return _ROBOT["robot"]


def _verification(robot, result) -> dict:
    """The optimum's forward check by forward dynamics at the muscle ends (the tensions of the
    optimum's sharing drive the multibody model open loop: for the joint motors the paper's four
    actuators, T = -tau / R, give the same joint torques). The contractile level, which also
    integrates each Hill state, costs 10-15 s a gait (measured) and is left to ``biped-hill verify
    --params``."""
    from ..verify import verify_gait

    try:
        d = verify_gait(robot=robot, result=result, levels=(VERIFIED_LEVEL,)).to_dict()
    except BipedHillError as exc:
        return {"level": VERIFIED_LEVEL, "passed": None, "error": str(exc)}
    return {"level": VERIFIED_LEVEL, "passed": d["passed"], "lands_on_plan": d["lands_on_plan"], "check": d}


def verified_level(record: dict) -> str:
    """The level a record's optimum was verified at (its ``verification``), or the one compare
    verifies at (:data:`VERIFIED_LEVEL`) where it was not verified."""
    return (record.get("verification") or {}).get("level", VERIFIED_LEVEL)


def _scored_at(spec: CompareSpec, robot, i: int, a, unit):
    """The point ``unit`` (an optimum's unit-cube coordinates) scored at speed index ``i``."""
    from .cooptimize import Problem

    return Problem(robot, spec.speeds[i], a, spec.setting, spec.cost).point(tuple(unit))


def _neighbour(spec: CompareSpec, i: int, lower_here, here_at_lower) -> dict | None:
    """The record's ``neighbour``: the lower neighbouring speed's optimum scored at this speed and
    this optimum scored at the lower speed, each a (cost, violation) pair or None (not scored): the
    same gait-and-actuation point at both speeds, for
    :func:`~biped_hill.compare.continuity.speed_steps` (None at the lowest speed)."""
    if i == 0:
        return None

    def scores(pair):
        return None if pair is None else {"cost": pair[0], "violation": pair[1]}

    return {
        "speed": spec.speeds[i - 1],
        "lower_optimum_here": scores(lower_here),
        "here_at_lower": scores(here_at_lower),
    }


def run_task(spec: CompareSpec, i: int, act: str, warm=None) -> dict:
    """The record of one (speed, actuation): its optimum (see the module docstring)."""
    robot = _robot()
    a = actuation(act)
    opt = co_optimize(
        robot,
        spec.speeds[i],
        a,
        spec.setting,
        spec.cost,
        seed=spec.seed,
        maxiter=spec.maxiter,
        popsize=spec.popsize,
        polish=spec.polish,
        warm=None if warm is None else tuple(warm),
    )
    lower_here = (opt.warm_cost, opt.warm_violation) if math.isfinite(opt.warm_violation) else None
    here_at_lower = None
    if i > 0 and opt.inputs is not None:
        p = _scored_at(spec, robot, i - 1, a, opt.unit)
        here_at_lower = (p.cost, p.violation)
    return _record(spec, robot, i, a, opt, _neighbour(spec, i, lower_here, here_at_lower))


def _record(spec: CompareSpec, robot, i: int, a, opt, neighbour) -> dict:
    """The JSON record of an optimum (a CompareOptimum) of speed index ``i``."""
    from ..speed import gait_timing, leg_length

    rec = {
        "speed": spec.speeds[i],
        "index": i,
        "actuation": a.name,
        "label": a.label,
        "arrangement": a.arrangement,
        "sharing": a.sharing,
        "found": opt.found,
        "cost_model": opt.cost_model,
        "level": opt.level,
        "cost": opt.cost,
        "variables": opt.variables,
        "unit": list(opt.unit),
        "violation": opt.violation,
        "reasons": list(opt.reasons),
        "evaluations": opt.evaluations,
        "polish_evaluations": opt.polish_evaluations,
        "generations": opt.generations,
        "seconds": opt.seconds,
        "message": opt.message,
        "inputs": None if opt.inputs is None else opt.inputs.to_dict(),
        "neighbour": neighbour,
    }
    r = opt.result
    if r is not None:  # only the levels (and budget terms) the actuation has
        budget = None if r.energy_budget is None else r.energy_budget.to_dict()
        rec["costs"], rec["energy_budget"] = own_levels(a, r.costs.to_dict(), budget)
        rec["costs_per_kg_m"] = own_levels(a, r.costs.to_dict(per_kg_m=True), None)[0]
        rec["timing"] = gait_timing(r.template, leg_length(robot)).to_dict()
        rec["xd0"] = r.gait.template.xd0
        rec["verification"] = _verification(robot, r) if spec.verify and opt.found else None
    return to_jsonable(rec)


# ---------------------------------------------------------------------------- the backward pass
def backward_pass(spec: CompareSpec, done: dict, robot=None) -> dict:
    """The records after the backward pass: from the highest speed down, each speed's optimum is
    replaced by its upper neighbour's (the same unit-cube point, planned and scored at this speed)
    when that point is feasible here and cheaper than this speed's own optimum, or this speed found
    none. The forward pass warm-starts each speed from the lower one, so the upper search never
    ends above the lower optimum's cost at the upper speed; this pass gives the lower speed the
    upper's optimum in return (a record it
    changes has ``backward``: the upper speed and the forward optimum's cost). The neighbours'
    scores (``neighbour``) of the records it changes and of those above them are redone: each
    point planned at most once per speed, a record's own optimum at its speed being its cost.
    Deterministic: the same records give the same result (a resumed comparison runs it again).

    Parameters
    ----------
    spec : CompareSpec
    done : dict
        Every task's record by (speed index, actuation) (:func:`run_compare`'s forward records).
    robot : Robot, optional
    """
    from .continuity import cheaper
    from .cooptimize import CompareOptimum

    robot = robot or _robot()
    final, changed, points = dict(done), set(), {}

    def scored(i, act, unit):  # each point at each speed planned once
        key = (i, act.name, tuple(unit))
        if key not in points:
            points[key] = _scored_at(spec, robot, i, act, unit)
        return points[key]

    def pair(i, act, unit):  # (cost, violation); a record's own optimum is its cost, feasible
        rec = final[(i, act.name)]
        if rec["found"] and list(unit) == rec["unit"]:
            return rec["cost"], 0.0
        p = scored(i, act, unit)
        return p.cost, p.violation

    for a in spec.actuations:
        act = actuation(a)
        names = variables(act, spec.setting.gait.leg_reference)
        for i in range(len(spec.speeds) - 2, -1, -1):
            upper, rec = final[(i + 1, a)], final[(i, a)]
            if not upper["found"]:
                continue
            p = scored(i, act, upper["unit"])
            if not cheaper(p.cost, p.feasible, rec["cost"] if rec["found"] else math.nan):
                continue
            opt = CompareOptimum(
                speed=spec.speeds[i],
                actuation=act.name,
                found=True,
                inputs=p.inputs,
                cost_model=rec["cost_model"],
                level=rec["level"],
                cost=p.cost,
                variables={v.name: v.value(x) for v, x in zip(names, p.u, strict=True)},
                unit=p.u,
                violation=0.0,
                reasons=(),
                evaluations=rec["evaluations"],
                seconds=rec["seconds"],
                generations=rec["generations"],
                polish_evaluations=rec["polish_evaluations"],
                message=rec["message"],
                result=p.result,
            )
            new = _record(spec, robot, i, act, opt, rec["neighbour"])
            forward = rec["cost"] if rec["found"] else None  # a "none found" record's cost is its closest point's
            new["backward"] = to_jsonable({"from_speed": spec.speeds[i + 1], "forward_cost": forward})
            final[(i, a)] = new
            changed.add((i, a))
    for i, a in sorted(changed | {(i + 1, a) for i, a in changed if i + 1 < len(spec.speeds)}):
        if i == 0:
            continue
        act, lower, rec = actuation(a), final[(i - 1, a)], final[(i, a)]
        lower_here = pair(i, act, lower["unit"]) if lower["found"] else None
        here_at_lower = pair(i - 1, act, rec["unit"]) if rec["inputs"] is not None else None
        final[(i, a)] = {**rec, "neighbour": to_jsonable(_neighbour(spec, i, lower_here, here_at_lower))}
    return final


# ---------------------------------------------------------------------------- the checkpoint
def _save(folder: Path, name: str, rec: dict) -> None:
    text = json.dumps(rec, indent=1, allow_nan=False) + "\n"
    atomic_write(folder / TASKS / f"{name}.json", lambda p: Path(p).write_text(text))


def _changes(old, new, prefix: str = "") -> str:
    """The options two manifests differ in, each with its value in the checkpoint and now (nested
    dictionaries by their dotted keys): ``setting.sampling.samples 100 (now 30)``."""
    if isinstance(old, dict) and isinstance(new, dict):
        keys = sorted(set(old) | set(new))
        parts = [_changes(old.get(k), new.get(k), f"{prefix}{k}.") for k in keys if old.get(k) != new.get(k)]
        return "; ".join(parts)
    return f"{prefix.rstrip('.')} {json.dumps(old)} (now {json.dumps(new)})"


def open_checkpoint(folder: Path, spec: CompareSpec, resume: bool) -> dict:
    """The records already done (resume) after checking the manifest; a new checkpoint otherwise."""
    mpath = folder / MANIFEST
    record = spec.to_dict()
    if resume:
        if not mpath.exists():
            raise CheckpointError(f"{folder}: no comparison to resume (no {MANIFEST})")
        try:
            old = json.loads(mpath.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise CheckpointError(f"{mpath}: damaged ({exc})") from None
        if old != record:
            changes = _changes(old, record)
            raise CheckpointError(f"{folder}: --resume with other options than the comparison's: {changes}")
    else:
        (folder / TASKS).mkdir(parents=True, exist_ok=True)
        for old in (folder / TASKS).glob("*.json"):
            old.unlink()
        atomic_write(mpath, lambda p: Path(p).write_text(json.dumps(record, indent=1) + "\n"))
    (folder / TASKS).mkdir(parents=True, exist_ok=True)
    done = {}
    for i, a in spec.tasks():
        p = folder / TASKS / f"{task_name(i, a)}.json"
        if p.exists():
            try:
                done[(i, a)] = json.loads(p.read_text())
            except json.JSONDecodeError:
                p.unlink()  # a damaged record is computed again
    return done


# ---------------------------------------------------------------------------- the engine
def _warm(done: dict, i: int, a: str):
    """The warm start of (i, a): the unit-cube optimum of (i - 1, a) when it was found."""
    prev = done.get((i - 1, a))
    return prev["unit"] if prev is not None and prev["found"] else None


def _ready(spec: CompareSpec, done: dict, running: set) -> list:
    """The tasks whose neighbour is done and that are neither done nor running."""
    out = []
    for i, a in spec.tasks():
        if (i, a) in done or (i, a) in running:
            continue
        if i == 0 or (i - 1, a) in done:
            out.append((i, a))
    return out


def _pool_task(spec, i, a, warm):  # pragma: no cover - runs in worker processes
    from ..signals import hold

    hold("task")
    return run_task(spec, i, a, warm)


def _worker_init(parent):  # pragma: no cover - runs in worker processes
    from ..signals import worker_signals

    worker_signals(parent)


def run_compare(
    spec: CompareSpec,
    folder,
    jobs: int = 1,
    scheduler: str | None = None,
    resume: bool = False,
    progress=None,
    limit: int | None = None,
) -> dict:
    """Run the comparison's missing tasks; the records by (speed index, actuation).

    Parameters
    ----------
    spec : CompareSpec
    folder : path
        The checkpoint folder (its manifest and ``tasks/``).
    jobs : int
        Processes (1: this process); with ``scheduler`` the local Dask cluster's workers.
    scheduler : str, optional
        "local" or a Dask scheduler's address.
    resume : bool
        Keep the records of a checkpoint of the same spec.
    progress : callable, optional
        ``progress(done, total, record)`` after each task.
    limit : int, optional
        Stop after this many new tasks (the tests' interruption).

    Returns the records after :func:`backward_pass` once every task is done (with
    ``spec.backward``); the checkpoint keeps the forward records, from which a resume runs it again.
    """
    from ..signals import sigterm_as_interrupt
    from ..sweep.engine import check_jobs

    check_jobs(jobs)
    folder = Path(folder)
    done = open_checkpoint(folder, spec, resume)
    total = len(spec.tasks())
    count = [0]

    def finished(key, rec):
        _save(folder, task_name(*key), rec)
        done[key] = rec
        count[0] += 1
        if progress is not None:
            progress(len(done), total, rec)

    with sigterm_as_interrupt():
        if scheduler is not None:
            _run_dask(spec, done, finished, scheduler, jobs, limit, count)
        elif jobs <= 1:
            while (ready := _ready(spec, done, set())) and (limit is None or count[0] < limit):
                key = ready[0]
                finished(key, run_task(spec, *key, _warm(done, *key)))
        else:
            _run_pool(spec, done, finished, jobs, limit, count)
    if spec.backward and all(key in done for key in spec.tasks()):
        return backward_pass(spec, done)
    return done


def _run_pool(spec, done, finished, jobs, limit, count) -> None:
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    context = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=_worker_init, initargs=(os.getpid(),))
    running: dict = {}
    ok = False
    try:
        while True:
            if limit is None or count[0] + len(running) < limit:
                for key in _ready(spec, done, set(running.values())):
                    if limit is not None and count[0] + len(running) >= limit:
                        break
                    running[pool.submit(_pool_task, spec, *key, _warm(done, *key))] = key
            if not running:
                break
            finished_now, _ = wait(set(running), return_when=FIRST_COMPLETED)
            for fut in sorted(finished_now, key=lambda f: running[f]):
                finished(running.pop(fut), fut.result())
        ok = True
    finally:
        if not ok:
            for proc in mp.active_children():
                proc.terminate()
        pool.shutdown(wait=True, cancel_futures=True)


def _run_dask(spec, done, finished, scheduler, jobs, limit, count) -> None:
    from ..sweep.engine import _dask_client

    client, cluster = _dask_client(scheduler, jobs or 1)
    running: dict = {}
    try:
        from distributed import wait

        while True:
            for key in _ready(spec, done, set(running.values())):
                if limit is not None and count[0] + len(running) >= limit:
                    break
                running[client.submit(run_task, spec, *key, _warm(done, *key), pure=False)] = key
            if not running:
                break
            result = wait(list(running), return_when="FIRST_COMPLETED")
            for fut in sorted(result.done, key=lambda f: running[f]):
                if fut.status == "error":
                    raise BipedHillError(f"a Dask worker failed ({fut.exception()})")
                finished(running.pop(fut), fut.result())
    finally:
        for fut in running:
            fut.cancel()
        client.close()
        if cluster is not None:
            cluster.close()


# ---------------------------------------------------------------------------- the records gathered
def ordered(spec: CompareSpec, done: dict) -> list[dict]:
    """The records by speed then actuation (every task must be done)."""
    return [done[key] for key in spec.tasks()]


def _variable_names(spec: CompareSpec) -> list[str]:
    names = []
    for a in spec.actuations:
        for v in variables(actuation(a), spec.setting.gait.leg_reference):
            if v.name not in names:
                names.append(v.name)
    return names


SCALARS = (  # name, record key path, unit, long name
    ("cost", ("cost",), "1", "the objective's cost of transport at the optimum"),
    ("violation", ("violation",), "1", "the verdict's violation at the point (0: feasible)"),
    ("evaluations", ("evaluations",), "1", "gaits scored by the search"),
    ("polish_evaluations", ("polish_evaluations",), "1", "gaits scored by the local polish"),
    ("generations", ("generations",), "1", "generations of differential evolution"),
    ("seconds", ("seconds",), "s", "the task's search time (measured, not reproducible)"),
    ("xd0", ("xd0",), "m/s", "touch-down forward speed solved for the speed"),
    ("froude", ("timing", "froude"), "1", "Froude number v^2 / (g l)"),
    ("duty_factor", ("timing", "duty_factor"), "1", "duty factor"),
    ("step_frequency", ("timing", "step_frequency"), "Hz", "step frequency"),
    ("flight_time", ("timing", "flight_time"), "s", "flight time"),
    ("step_length", ("timing", "step_length"), "m", "step length"),
)


def _get(rec: dict, path):
    for k in path:
        if not isinstance(rec, dict) or rec.get(k) is None:
            return math.nan
        rec = rec[k]
    return rec


def _continuity(spec: CompareSpec, done: dict) -> dict:
    """(actuation, speed) -> TaskContinuity of the comparison's records."""
    return by_task(speed_steps(ordered(spec, done)))


def record_rows(spec: CompareSpec, done: dict) -> list[dict]:
    """One flat row per (speed, actuation): the CSV's."""
    names = _variable_names(spec)
    rows = []
    cont = _continuity(spec, done)
    for rec in ordered(spec, done):
        row = {
            "speed": rec["speed"],
            "actuation": rec["actuation"],
            "found": bool(rec["found"]),
            "cost_model": rec["cost_model"],
            "level": rec["level"],
        }
        for name, path, _, _ in SCALARS:
            row[name] = _get(rec, path)
        per = rec.get("costs_per_kg_m") or {}
        row["cost_per_kg_m"] = _get(per, (rec["cost_model"], rec["level"]))
        for n in names:
            row[n] = rec["variables"].get(n, math.nan)
        for model in COST_MODELS:
            for level in LEVELS:
                row[f"COT_{level}_{model}"] = _get(rec.get("costs") or {}, (model, level))
        ver = rec.get("verification")
        row["verified"] = "" if ver is None or ver.get("passed") is None else bool(ver["passed"])
        c = cont.get((rec["actuation"], rec["speed"]), TaskContinuity())
        row["change_from_lower"] = c.change_from_lower
        row["jump_from_lower"] = c.jump_from_lower
        row["search_missed"] = c.missed
        row["reasons"] = "; ".join(rec["reasons"])
        rows.append(row)
    return rows


def column_units(spec: CompareSpec) -> dict:
    """The unit of every numeric column of :func:`record_rows` (the CSV's sidecar JSON): the
    angles in radians, as the search's variables are stored (the command line takes degrees)."""
    from ..costs import cost_model

    units = {"speed": "m/s", "cost_per_kg_m": "J/(kg m)"}
    units.update({name: unit for name, _, unit, _ in SCALARS})
    units.update({n: _variable_meta(n)[0] for n in _variable_names(spec)})
    for model in COST_MODELS:
        time_normalized = cost_model(model).normalization == "time"
        for level in LEVELS:  # force-time: the mean |force| per body weight, in metres at the joints
            units[f"COT_{level}_{model}"] = "m" if time_normalized and level == "joint" else "1"
    units["change_from_lower"] = "1"
    return units


def _variable_meta(name: str) -> tuple[str, str]:
    """(unit, what) of a search variable."""
    if name == FIBRE_FRACTION:
        return "1", "x_a0 of each muscle over its length at the step's first instant"
    a = _space.axis(name)
    return a.unit, a.help


def compare_dataset(spec: CompareSpec, done: dict):
    """The Dataset of ``compare.nc``: dimensions speed and actuation (and model, level for the
    costs): every cost model at every level, the objective, the optimum's variables, verdict,
    evaluations and seconds, timing and verification."""
    import xarray as xr

    recs = {(r["index"], r["actuation"]): r for r in ordered(spec, done)}
    ns, na = len(spec.speeds), len(spec.actuations)
    models, levels = list(COST_MODELS), list(LEVELS)

    def grid(fn, dtype=float):
        out = np.empty((ns, na), dtype=dtype)
        for i in range(ns):
            for j, a in enumerate(spec.actuations):
                out[i, j] = fn(recs[(i, a)])
        return out

    dims = ("speed", "actuation")
    data = {}
    for name, path, unit, long in SCALARS:
        data[name] = (dims, grid(lambda r, p=path: float(_get(r, p))), {"units": unit, "long_name": long})
    data["found"] = (dims, grid(lambda r: int(bool(r["found"])), np.int8), {"long_name": "a feasible optimum found"})
    data["cost_model"] = (dims, grid(lambda r: r["cost_model"], object), {"long_name": "the objective's cost model"})
    data["cost_level"] = (dims, grid(lambda r: r["level"], object), {"long_name": "the level it is priced at"})
    data["reasons"] = (dims, grid(lambda r: "; ".join(r["reasons"]), object), {"long_name": "why infeasible"})
    data["verified"] = (
        dims,
        grid(
            lambda r: (
                -1
                if not r.get("verification") or r["verification"].get("passed") is None
                else int(bool(r["verification"]["passed"]))
            ),
            np.int8,
        ),
        {"long_name": "forward dynamics tracks the plan until contact (1 yes, 0 no, -1 not verified)"},
    )
    cont = _continuity(spec, done)

    def continuity(name):
        return lambda r: getattr(cont.get((r["actuation"], r["speed"]), TaskContinuity()), name)

    data["change_from_lower"] = (
        dims,
        grid(continuity("change_from_lower")),
        {"units": "1", "long_name": "relative change of the objective from the lower speed's optimum"},
    )
    data["jump_from_lower"] = (
        dims,
        grid(continuity("jump_from_lower"), np.int8),
        {"long_name": f"the change from the lower speed exceeds {JUMP_TOLERANCE:g} of the smaller cost"},
    )
    data["search_missed"] = (
        dims,
        grid(continuity("missed"), np.int8),
        {
            "long_name": "the upper neighbour's optimum is feasible and cheaper at this speed "
            "(or the warm start was lost)"
        },
    )
    for n in _variable_names(spec):
        unit, what = _variable_meta(n)
        data[f"param_{n}"] = (
            dims,
            grid(lambda r, n=n: float(r["variables"].get(n, math.nan))),
            {"units": unit, "long_name": f"optimum's {what} (NaN: not a variable of the actuation)"},
        )
    cot = np.full((ns, na, len(models), len(levels)), np.nan)
    per = np.full_like(cot, np.nan)
    for i in range(ns):
        for j, a in enumerate(spec.actuations):
            r = recs[(i, a)]
            for k, m in enumerate(models):
                for lv, level in enumerate(levels):
                    cot[i, j, k, lv] = _get(r.get("costs") or {}, (m, level))
                    per[i, j, k, lv] = _get(r.get("costs_per_kg_m") or {}, (m, level))
    data["cot"] = (
        dims + ("model", "level"),
        cot,
        {"units": "1", "long_name": "cost of transport by model and level (force-time at the joints: m)"},
    )
    data["cot_per_kg_m"] = (
        dims + ("model", "level"),
        per,
        {"units": "J/(kg m)", "long_name": "cost per kg and metre (energy-per-distance models)"},
    )
    ds = xr.Dataset(
        {k: xr.Variable(*v) for k, v in data.items()},
        coords={
            "speed": ("speed", np.asarray(spec.speeds), {"units": "m/s", "long_name": "average forward speed"}),
            "actuation": ("actuation", np.asarray(spec.actuations, dtype=object)),
            "model": ("model", np.asarray(models, dtype=object)),
            "level": ("level", np.asarray(levels, dtype=object)),
        },
        attrs={
            "spec": json.dumps(spec.to_dict()),
            "human_band_J_per_kg_m": list(HUMAN_BAND),
            "human_source": HUMAN_SOURCE,
        },
    )
    return ds
