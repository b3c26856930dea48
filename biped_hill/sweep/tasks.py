"""One unit of a sweep's work: a task, what a worker caches, how a task is scored.

A task is one plan point (a theta_knee and, when the sweep sweeps template axes, a template
point: :meth:`SweepGrid.plan_points`) and one chunk of the geometry combinations (all muscle
sets). Workers cache their robot and their last plans (:class:`WorkerCache`), keyed by the
template and theta_knee, so a plan point is planned once per worker; with the default chunk size
the paper's grid is 4 tasks and 4 dynamics solves. :func:`_run_task` never raises for a failing
gait: it records the error.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import space
from ..costs import cot_variable
from ..errors import error_line
from ..gait import gait_reasons, plan_gait, score_geometries
from ..model import load_robot
from ..params import FeasibilityRules, GaitParams, Geometry, Sampling, TemplateParams
from .grid import SweepGrid

DEFAULT_CHUNK = 4096  # geometry combinations per task
# failures that come from the machine (memory, files), not from the gait: a resume retries them
ENVIRONMENT_ERRORS = (OSError, MemoryError, ImportError)


class WorkerCache:
    """The robots and the newest plans of one process (each worker has its own).

    Parameters
    ----------
    keep : int
        Plans kept; the oldest is forgotten first. A worker plans the tasks of one
        theta_knee after another, so a few are enough.
    """

    def __init__(self, keep: int = 4):
        self.keep = keep
        self.robots: dict = {}
        self.plans: dict = {}

    def clear(self) -> None:
        self.robots.clear()
        self.plans.clear()

    def robot(self, urdf):
        """The robot of ``urdf`` (None: the shipped biped5), loaded once."""
        key = None if urdf is None else str(urdf)
        if key not in self.robots:
            self.robots[key] = load_robot(urdf)
        return self.robots[key]

    def plan(self, key, make):
        """The plan remembered under ``key``, else ``make()`` (remembered)."""
        if key not in self.plans:
            if len(self.plans) >= self.keep:
                self.plans.pop(next(iter(self.plans)))
            self.plans[key] = make()
        return self.plans[key]


CACHE = WorkerCache()


def clear_caches() -> None:
    """Forget the robots and plans this process has cached for sweeps (benchmarks use it)."""
    CACHE.clear()


def _robot(urdf):
    return CACHE.robot(urdf)


def body_of(leg_reference: str = "anchor", torso: str = "held") -> tuple:
    """The sweep's body as its record: the (field, value) pairs of GaitParams' ``leg_reference``
    and ``torso`` that are not their defaults (empty for the paper's body, so that its records
    stay as they were)."""
    defaults = GaitParams()
    return tuple(
        (name, value)
        for name, value in (("leg_reference", leg_reference), ("torso", torso))
        if value != getattr(defaults, name)
    )


def _planned(theta_knee, sampling, template, urdf, anchor="hip", solved=None, clearance=None, body=()):
    """The plan of one theta_knee (rad) and template (remembered under both); ``solved`` is the
    sweep's shared template, used only when it is ``template``'s; ``body`` is :func:`body_of`'s."""
    key = (theta_knee, sampling, template, None if urdf is None else str(urdf), anchor, clearance, body)

    def make():
        gait = GaitParams(theta_knee=theta_knee, template=template, anchor=anchor, clearance=clearance, **dict(body))
        return plan_gait(robot=_robot(urdf), gait=gait, sampling=sampling, template=solved)

    return CACHE.plan(key, make)


@dataclass(frozen=True)
class _Task:
    k: int  # index of the plan point (SweepGrid.plan_points: template axes given, theta_knee)
    g0: int  # geometry slice [g0, g1) of the C-ordered (L_ex, theta_ex_knee, theta_ex_hip) combinations
    g1: int
    grid: SweepGrid
    sampling: Sampling
    template: TemplateParams
    urdf: object
    anchor: str = "hip"
    solved: object = field(default=None, compare=False, repr=False)  # the shared Template
    clearance: float | None = None
    rules: FeasibilityRules = field(default_factory=FeasibilityRules)
    costs: tuple = ()  # (model, level) pairs to add as COT_<level>_<model> (biped_hill.costs.cost_pairs)
    speed: float | None = None  # a running speed, m/s: each template point's xd0 solved for it
    body: tuple = ()  # the body's non-default GaitParams fields (body_of)

    @property
    def name(self) -> str:
        return f"task-{self.k:04d}-{self.g0:09d}"

    @property
    def size(self) -> int:
        return (self.g1 - self.g0) * len(self.grid.hill_sets())


def _plan_values(planned) -> dict:
    plan = planned.plan
    res = plan.residuals
    return {
        "touchdown_hip_error_x": res.touchdown_hip_error[0],
        "touchdown_hip_error_z": res.touchdown_hip_error[1],
        "touchdown_toe_error_x": res.touchdown_toe_error[0],
        "touchdown_toe_error_z": res.touchdown_toe_error[1],
        "min_swing_toe_height": res.min_swing_toe_height,
        "min_flight_toe1_height": res.min_flight_toe1_height,
        "min_grf_z": planned.min_grf_z,
        "max_friction_ratio": planned.max_friction_ratio,
        "takeoff_grf_z": float(planned.dynamics.grf[-1, 1]),
        "touchdown_impulse_x": plan.touchdown_impulse[0],
        "touchdown_impulse_z": plan.touchdown_impulse[1],
        "impact_energy_loss": plan.impact_energy_loss,
        "max_flight_base_residual": planned.max_flight_base_residual,
        "COT_joint": planned.cot_joint,
        "COT_PMB": planned.cot_pmb,
    }


def muscle_names(grid: SweepGrid, urdf=None) -> list:
    """The sweep's ``muscle`` coordinate: the arrangement's labels (1..4 for the paper's muscles)."""
    return list(_arrangement(grid, urdf).muscle_labels)


def _arrangement(grid: SweepGrid, urdf=None):
    from ..actuation import arrangement

    return arrangement(grid.arrangement, robot=_robot(urdf), geometry=Geometry())


def _score(robot, planned, geos, hill, grid: SweepGrid, rules, costs=()):
    """The vectorized muscle layer of the grid's arrangement and sharing rule (and the costs asked)."""
    return score_geometries(
        robot, planned, geos, hill, rules=rules, arrangement=grid.arrangement, sharing=grid.sharing, costs=costs
    )


def _empty_out(n_geo: int, n_hill: int, n_m: int, costs=()) -> dict:
    """A task's results before scoring: NaN, infeasible, no reason, no error."""
    return {
        **{cot_variable(m, lv): np.full((n_geo, n_hill), np.nan) for m, lv in costs},
        "f_max": np.full((n_geo, n_hill), np.nan),
        "cot_f": np.full((n_geo, n_hill), np.nan),
        "cot_fh": np.full((n_geo, n_hill), np.nan),
        "feasible": np.zeros((n_geo, n_hill), dtype=bool),
        "peak_tension": np.full((n_geo, n_hill, n_m), np.nan),
        "peak_fh": np.full((n_geo, n_hill, n_m), np.nan),
        "infeasible_reasons": np.full((n_geo, n_hill), "", dtype=object),
        "error": np.full((n_geo, n_hill), "", dtype=object),
        "plan": {},
        "environment": False,  # a failure caused by the machine, not the gait: never checkpointed
    }


def _score_parts(robot, planned, geos, hill, task, out: dict, h: int) -> list:
    """(geometry indices, scores) of one muscle set; a failing batch is scored gait by gait,
    each failing gait's error recorded in ``out``."""
    try:
        return [(np.arange(len(geos)), _score(robot, planned, geos, hill, task.grid, task.rules, task.costs))]
    except Exception:  # isolate the failing gaits: score them one by one
        parts = []
        for g in range(len(geos)):
            try:
                one = _score(robot, planned, geos[g : g + 1], hill, task.grid, task.rules, task.costs)
                parts.append((np.array([g]), one))
            except Exception as exc:
                out["error"][g, h] = error_line(exc)
                out["environment"] = out["environment"] or isinstance(exc, ENVIRONMENT_ERRORS)
        return parts


def _record(out: dict, h: int, idx, sc, arr) -> None:
    """Store the scores ``sc`` of the geometries ``idx`` for muscle set ``h`` (the short reasons of
    each one's verdict, muscles labelled as the arrangement ``arr`` labels them)."""
    out["f_max"][idx, h] = sc.f_max
    out["cot_f"][idx, h] = sc.cot_f
    out["cot_fh"][idx, h] = sc.cot_fh
    out["feasible"][idx, h] = sc.feasible
    out["peak_tension"][idx, h] = sc.peak_tension
    out["peak_fh"][idx, h] = sc.peak_fh
    for (model, level), cot in sc.cot.items():
        out[cot_variable(model, level)][idx, h] = cot
    for j, g in enumerate(idx):
        out["infeasible_reasons"][g, h] = "; ".join(gait_reasons(sc.verdict.at(j), arr, detail=False))


def _run_task(task: _Task) -> dict:
    """Score one task. Never raises for a failing gait: errors are recorded per gait."""
    grid = task.grid
    hills = grid.hill_sets()
    arr = None
    try:
        arr = _arrangement(grid, task.urdf)
    except Exception:  # the model is loaded (and its error recorded) below
        pass
    out = _empty_out(task.g1 - task.g0, len(hills), 4 if arr is None else len(arr), task.costs)
    try:
        robot = _robot(task.urdf)
    except Exception as exc:  # the model file went away or changed: not a property of the gaits
        out["error"][:] = error_line(exc)
        out["environment"] = True
        return out
    try:
        point = grid.plan_points()[task.k]
        template = space.template_of(point, task.template)
        if task.speed is not None and (template != task.template or _knee_shapes_template(task)):
            template = _at_speed(robot, task, template, point["theta_knee"])  # its own xd0 for the speed
        solved = task.solved if template == task.template else None  # a template point solves its own
        planned = _planned(
            point["theta_knee"], task.sampling, template, task.urdf, task.anchor, solved, task.clearance, task.body
        )
    except Exception as exc:  # recorded for every gait of the task; the sweep goes on
        out["error"][:] = error_line(exc)
        out["environment"] = isinstance(exc, ENVIRONMENT_ERRORS)
        return out
    out["plan"] = _plan_values(planned)
    if task.speed is not None:
        out["plan"]["touchdown_xd0"] = template.xd0
    geos = grid.geometry_batch()[task.g0 : task.g1]
    for h, hill in enumerate(grid.hill_params()):
        for idx, sc in _score_parts(robot, planned, geos, hill, task, out, h):
            _record(out, h, idx, sc, arr)
    return out


def _knee_shapes_template(task: _Task) -> bool:
    """Whether each theta_knee solves its own xd0: the plan's template depends on it
    (:attr:`~biped_hill.params.GaitParams.template_from_hip`)."""
    return GaitParams(anchor=task.anchor, **dict(task.body)).template_from_hip


def _at_speed(robot, task: _Task, template: TemplateParams, theta_knee: float) -> TemplateParams:
    """``template`` (a template point of the sweep) with the xd0 that gives the task's running speed
    at ``theta_knee`` (rad), its other fields fixed (:func:`biped_hill.speed.at_speed`;
    ParameterError when unreachable)."""
    from ..speed import at_speed

    gait = GaitParams(
        theta_knee=theta_knee, template=template, anchor=task.anchor, clearance=task.clearance, **dict(task.body)
    )
    return at_speed(task.speed, robot=robot, params=gait, sampling=task.sampling).template


def _tasks(
    grid,
    sampling,
    template,
    urdf,
    chunk,
    anchor,
    solved=None,
    clearance=None,
    rules=None,
    costs=(),
    speed=None,
    body=(),
) -> list[_Task]:
    n_geo = len(grid.l_ex) * len(grid.theta_ex_knee) * len(grid.theta_ex_hip)
    rules = rules or FeasibilityRules()
    common = (grid, sampling, template, urdf, anchor, solved, clearance, rules, costs, speed, body)
    return [
        _Task(k, g0, min(g0 + chunk, n_geo), *common)
        for k in range(len(grid.plan_points()))
        for g0 in range(0, n_geo, chunk)
    ]
