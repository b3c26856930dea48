"""Running a sweep: check the arguments, plan the tasks, load the checkpoint, execute, assemble."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from ..actuation import inert_geometry_fields
from ..costs import DEFAULT_OBJECTIVE, check_level, cost_model, cost_pairs
from ..errors import BipedHillError, CheckpointError, ParameterError, PlanError, SweepIncomplete
from ..limits import check_gait_memory, gait_memory
from ..params import FeasibilityRules, GaitParams, Sampling, TemplateParams, check_type
from ..template import solve_template
from .checkpoint import MANIFEST, _manifest, kept_gaits, open_checkpoint, sweep_from_manifest
from .engine import _Stopped, check_jobs, execute, worker_count
from .grid import SweepGrid, SweepResult, find_optimum
from .output import _assemble, _attrs
from .tasks import DEFAULT_CHUNK, _planned, _robot, _tasks, body_of


def _check_counts(jobs, chunk) -> None:
    check_jobs(jobs)
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise ParameterError("chunk", chunk, "must be a positive integer")


def run_sweep(
    grid: SweepGrid | None = None,
    sampling: Sampling | None = None,
    template: TemplateParams | None = None,
    urdf=None,
    jobs: int | None = None,
    progress: bool | None = False,
    checkpoint=None,
    chunk: int = DEFAULT_CHUNK,
    scheduler: str | None = None,
    anchor: str = "hip",
    clearance: float | None = None,
    rules: FeasibilityRules | None = None,
    costs=(),
    cost: str = "work",
    cost_level: str = "contractile",
    speed: float | None = None,
    leg_reference: str = "anchor",
    torso: str = "held",
) -> SweepResult:
    """Run a sweep.

    Parameters
    ----------
    grid : SweepGrid, optional
        Default: the paper's 108 gaits.
    sampling, template : optional
        Shared by every gait.
    urdf : path, optional
        Robot model (default: the shipped biped5).
    jobs : int, optional
        Worker processes (1 runs in this process). Default: chosen by the size of the work,
        one process below ``MIN_WORK_PER_PROCESS`` gaits' work (:func:`~biped_hill.sweep.engine.worker_count`),
        at most all cores. Results are identical for any number.
    progress : bool or None
        Show a tqdm progress bar on stderr (None: only when stderr is a terminal).
    checkpoint : path, optional
        Folder for finished tasks. Each task is saved there (atomically) as it finishes;
        tasks already there (from an interrupted run with the same parameters) are loaded,
        not recomputed. Raises SweepIncomplete on an interrupt or a dead worker.
    chunk : int
        Geometry combinations per task.
    scheduler : str, optional
        Run the tasks on Dask instead of the local process pool: "local" starts a
        LocalCluster of ``jobs`` worker processes on this machine, anything else is the
        address of a running Dask scheduler ("tcp://host:8786"). Results are identical.
    anchor : {"hip", "com"}
        What follows the template in stance (see GaitParams).
    clearance : float, optional
        Swing-toe clearance of every plan, m (see GaitParams; None: the mirrored swing leg).
    rules : FeasibilityRules, optional
        Which rules make a gait infeasible (default: the paper's two).
    costs : sequence of str
        Cost models (:data:`~biped_hill.costs.COST_MODELS`) to add to the Dataset and CSV as
        ``COT_<level>_<model>``, at every level each applies to under the grid's Hill convention
        (computed vectorized; none by default, so the default files stay as they were).
    cost, cost_level : str
        The optimum rule: the feasible gait of least cost of this model at this level (default
        ``work`` at ``contractile``, COT_Fh). A model undefined there (under the paper's Hill
        convention, every model but ``work`` and ``force-time`` at the contractile level) is
        refused before any work.
    speed : float, optional
        An average running speed, m/s (:func:`~biped_hill.speed.at_speed`): the template's xd0 is
        solved for it (refused when unreachable, or with an xd0 axis in the grid), and each
        template point of the swept template axes (zd0, r0, theta0) solves its own xd0, recorded
        per plan point as ``touchdown_xd0``; the ``template`` attribute is the solved one and the
        ``speed`` attribute the speed. None (the default): xd0 as given.
    leg_reference, torso : str
        The body of every plan (see GaitParams): what r0 and theta0 measure ("anchor", the
        default, or "hip") and the torso held level (the default) or its pitch free (planned once
        per theta_knee, so a grid of geometries and muscles costs no more plans). Recorded, when
        not the defaults, in the checkpoint, the Dataset's ``body`` attribute and the optimum.

    A gait that raises is recorded in the ``error`` variable with its message, and the
    sweep goes on; ``n_failed`` counts them.

    Axes that move nothing for the grid's arrangement (the extension angles for the antagonist
    and bi-articular muscles, whose sites do not depend on them:
    :func:`~biped_hill.actuation.inert_geometry_fields`) are collapsed to their first value
    (:meth:`SweepGrid.collapsed`), so that no gait is counted more than once; the record is the
    result's ``collapsed`` and the Dataset's ``collapsed`` attribute (absent when nothing was).
    """
    check_type("grid", grid, SweepGrid)
    check_type("sampling", sampling, Sampling)
    check_type("template", template, TemplateParams)
    check_type("rules", rules, FeasibilityRules)
    _check_path("urdf", urdf)
    _check_path("checkpoint", checkpoint)
    grid = grid or SweepGrid()
    sampling = sampling or Sampling()
    template = template or TemplateParams()
    _check_counts(jobs, chunk)
    GaitParams(anchor=anchor, clearance=clearance, leg_reference=leg_reference, torso=torso)  # validates them
    body = body_of(leg_reference, torso)
    rules = rules or FeasibilityRules()
    objective = (cost_model(cost).name, check_level(cost_level))
    costs = tuple(cost_model(c).name for c in costs)
    pairs = cost_pairs(costs, grid.hill_convention, None if objective == DEFAULT_OBJECTIVE else objective)
    start = time.perf_counter()
    if urdf is not None:  # recorded absolute: a resume from another folder finds the same file
        urdf = str(Path(urdf).absolute())
    given = template  # the manifest's: a resumed sweep solves its speed again, bit for bit
    if speed is not None:
        template = _template_at_speed(speed, grid, template, sampling, urdf, anchor, clearance, body)
    solved = _shared_template(template, sampling, urdf)
    given_grid = grid  # the checkpoint records the grid as given: a resume collapses it again
    grid, collapsed = grid.collapsed(inert_geometry_fields(grid.arrangement, _robot(urdf)))
    tasks = _tasks(grid, sampling, template, urdf, chunk, anchor, solved, clearance, rules, pairs, speed, body)
    # before the checkpoint is written: too much memory, or nothing that can be planned
    per_process = _check_memory(tasks, sampling, grid, jobs, scheduler)
    _check_plannable(grid, sampling, template, urdf, anchor, solved, clearance, body)
    folder = None if checkpoint is None else Path(checkpoint)
    done = []
    if folder is not None:
        manifest = _manifest(
            given_grid, sampling, given, urdf, chunk, anchor, clearance, rules, costs, objective, speed, body
        )
        done = open_checkpoint(folder, manifest, tasks)
    remaining = [t for t in tasks if not any(t is d for d, _ in done)]
    workers = worker_count(jobs, remaining, scheduler, per_process)
    results = done + _execute_tasks(grid, tasks, done, remaining, workers, folder, scheduler, progress, anchor)
    results.sort(key=lambda r: (r[0].k, r[0].g0))
    attrs = _attrs(
        grid,
        sampling,
        template,
        urdf,
        anchor,
        clearance,
        rules,
        pairs,
        objective,
        collapsed=collapsed,
        speed=speed,
        body=body,
    )
    ds = _assemble(grid, results, attrs, urdf)
    return SweepResult(
        dataset=ds,
        optimum=find_optimum(ds, grid, objective),
        n_gaits=grid.size,
        n_feasible=int((ds["feasible"].values & (ds["error"].values == "")).sum()),
        n_failed=int((ds["error"].values != "").sum()),
        elapsed=time.perf_counter() - start,
        n_retry=sum(t.size for t, out in results if out.get("environment")),
        collapsed=collapsed,
    )


def _check_memory(tasks, sampling: Sampling, grid: SweepGrid, jobs, scheduler) -> float:
    """Refuse, in one line naming the numbers, a sweep whose worker processes on this machine
    (each scoring one task's gaits at once) would need more memory than a run may use; the
    estimated peak of one process, bytes. (A remote Dask cluster's memory is its own.)"""
    gaits = max((t.g1 - t.g0 for t in tasks), default=1)
    per_process = gait_memory(sampling.samples, gaits, grid.arrangement)
    if scheduler is None or scheduler == "local":
        processes = worker_count(jobs, tasks, scheduler, per_process)
        check_gait_memory(sampling.samples, gaits, grid.arrangement, processes)
    return per_process


def _check_plannable(grid: SweepGrid, sampling, template, urdf, anchor, solved, clearance, body=()) -> None:
    """Refuse (the plan's own error, one line) a sweep none of whose gaits can be planned, as
    ``gait`` refuses one of them, instead of failing every gait.

    The theta_knee values are planned in order until one plans; that plan is kept in this
    process's cache, which the sweep (in this process, or in forked workers) uses again, so a
    plannable grid costs nothing more. A grid whose first plan fails plans its others here.
    """
    if solved is None:  # no template: each task records that error (a bad template is refused before)
        return
    first = None
    for theta_knee in grid.theta_knee:
        try:
            _planned(theta_knee, sampling, template, urdf, anchor, solved, clearance, body)
            return
        except BipedHillError as exc:
            first = first or exc
        except Exception:  # not a property of these parameters: the sweep records it per gait
            return
    n = len(grid.theta_knee)
    where = "the grid's theta_knee" if n == 1 else f"each of the grid's {n} theta_knee values"
    raise PlanError(f"{first} (at {where}: no gait of the sweep can be planned)") from None


def _template_at_speed(speed, grid: SweepGrid, template, sampling, urdf, anchor, clearance, body=()) -> TemplateParams:
    """The sweep's template with the xd0 of the running ``speed`` (ParameterError in one line when
    unreachable, or when the grid sweeps xd0 itself)."""
    from ..speed import at_speed

    if grid.xd0 is not None:
        raise ParameterError("speed", speed, "sets xd0: it cannot be combined with an xd0 axis")
    gait = GaitParams(template=template, anchor=anchor, clearance=clearance, **dict(body))
    return at_speed(speed, robot=_robot(urdf), params=gait, sampling=sampling).template


def _shared_template(template: TemplateParams, sampling: Sampling, urdf):
    """The one template of every plan of the sweep (workers get it with their task); None when
    it cannot be solved (each task then records the error for its gaits)."""
    robot = _robot(urdf)  # a missing or malformed model is bad input (ModelError), not 108 failures
    try:
        return solve_template(template, robot.mass, sampling.ode_rtol)
    except BipedHillError:
        return None


def _execute_tasks(grid, tasks, done, remaining, jobs, folder, scheduler, progress, anchor) -> list:
    """Run the remaining tasks behind a progress bar; SweepIncomplete when they stop early."""
    from tqdm import tqdm

    bar = tqdm(
        total=grid.size,
        initial=sum(t.size for t, _ in done),
        unit="gait",
        desc=f"sweep, {anchor} anchor",
        disable=(None if progress is None else not progress),
        file=sys.stderr,
    )
    try:
        return execute(remaining, jobs, folder, bar, scheduler)
    except _Stopped as why:
        kept = kept_gaits(folder, tasks)
        where = f"; {kept} of {grid.size} gaits are kept in {folder}" if folder is not None else ""
        raise SweepIncomplete(f"sweep {why}{where}", kept, grid.size, folder, why.interrupted) from None
    finally:
        bar.close()


def _check_path(name: str, value) -> None:
    """ParameterError unless ``value`` is None or a non-empty path (str or os.PathLike): an empty
    string would name the current folder."""
    if value is None:
        return
    if not isinstance(value, str | os.PathLike):
        raise ParameterError(name, value, f"must be a path (str or Path), not {type(value).__name__}")
    if str(value) == "" or (isinstance(value, str) and not value.strip()):
        raise ParameterError(name, value, "must be a non-empty path")


def resume_sweep(
    checkpoint, jobs: int | None = None, progress: bool | None = False, scheduler: str | None = None
) -> SweepResult:
    """Finish an interrupted sweep from its checkpoint folder (parameters from its manifest)."""
    if checkpoint is None:
        raise ParameterError("checkpoint", checkpoint, "must be the path of a checkpoint folder")
    _check_path("checkpoint", checkpoint)
    folder = Path(checkpoint)
    mpath = folder / MANIFEST
    if not (mpath.exists() or mpath.is_symlink()):
        raise CheckpointError(f"{folder}: no sweep to resume (no {MANIFEST})")
    return run_sweep(
        jobs=jobs, progress=progress, checkpoint=folder, scheduler=scheduler, **sweep_from_manifest(folder)
    )
