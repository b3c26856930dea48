"""The parameter sweep of the study: many gaits, each plan's dynamics solved once.

The plan and the joint torques depend only on theta_knee (and the template); the extension
geometry and the muscle parameters change only the cheap muscle layer. A sweep therefore
has one *unit* of work per theta_knee: plan and solve the dynamics once, then score every
geometry with :func:`~biped_hill.gait.score_geometries` (vectorized) for each muscle
parameter set. Units run in worker processes.

Results are an ``xarray.Dataset`` with one dimension per swept parameter, in the paper's
units (theta in degrees, L_ex in metres)::

    dims: theta_knee, L_ex, theta_ex_knee, theta_ex_hip, k1, k2, c1, x_a0 [, muscle]

Gait-level variables (F_max, COT_F, COT_Fh, feasible, peaks, infeasible_reasons, error)
span all of them; the plan's residuals depend on theta_knee alone and carry only that
dimension. Attributes record the package version and every parameter value used.
"""

from __future__ import annotations

import hashlib
import importlib
import itertools
import json
import logging
import multiprocessing as mp
import os
import re
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .display import html_table, short_repr
from .energetics import UNPHYSICAL_REASON
from .errors import BipedHillError, CheckpointError, OutputError, ParameterError
from .files import atomic_write, remove_stale_temporaries
from .gait import plan_gait, score_arrangement, score_geometries
from .jsonio import dumps
from .limits import check_memory
from .model import load_robot
from .muscle import GeometryBatch
from .params import (
    FeasibilityRules,
    GaitParams,
    Geometry,
    HillParams,
    Sampling,
    TemplateParams,
    check_convention,
    check_type,
)
from .template import solve_template

GAIT_DIMS = ("theta_knee", "L_ex", "theta_ex_knee", "theta_ex_hip")
HILL_DIMS = ("k1", "k2", "c1", "x_a0")
DIMS = GAIT_DIMS + HILL_DIMS
LOG = logging.getLogger("biped_hill")
# peak memory of one gait through the sweep: task arrays, the Dataset and the CSV table
BYTES_PER_GAIT = 2048
UNITS = {
    "theta_knee": "deg",
    "L_ex": "m",
    "theta_ex_knee": "deg",
    "theta_ex_hip": "deg",
    "k1": "N/m",
    "k2": "N/m",
    "c1": "N s/m",
    "x_a0": "m",
}
# the plan's residuals (MODEL section 5), per theta_knee: name -> (description, unit)
RESIDUALS = {
    "touchdown_hip_error_x": ("flight hip at t_f minus the next step's planned hip, x", "m"),
    "touchdown_hip_error_z": ("flight hip at t_f minus the next step's planned hip, z", "m"),
    "touchdown_toe_error_x": ("swing toe at t_f minus (L, 0), x", "m"),
    "touchdown_toe_error_z": ("swing toe at t_f minus (L, 0), z", "m"),
    "min_swing_toe_height": ("lowest height of leg 2's toe over the step", "m"),
    "min_flight_toe1_height": ("lowest height of leg 1's toe in flight", "m"),
    "min_grf_z": ("lowest vertical ground reaction in stance", "N"),
    "max_friction_ratio": ("max |GRF_x| / GRF_z over stance", "1"),
    "takeoff_grf_z": ("vertical ground reaction at the planned take-off", "N"),
    "touchdown_impulse_x": ("ground impulse of the planned touch-down, x", "N s"),
    "touchdown_impulse_z": ("ground impulse of the planned touch-down, z (negative: pulls)", "N s"),
    "impact_energy_loss": ("kinetic energy lost at the planned touch-down", "J"),
    "max_flight_base_residual": ("largest unbalanced base force in flight", "N"),
}
PLAN_VARS = {
    "COT_joint": ("joint-level absolute-work cost of transport", "1"),
    "COT_PMB": ("template cost of transport", "1"),
}


def _values(name: str, values) -> tuple[float, ...]:
    from .params import check_real

    if values is None or isinstance(values, str | bytes):
        raise ParameterError(name, values, "must be a number or a sequence of numbers")
    if np.ndim(values) == 0:
        values = (values,)
    out = tuple(check_real(name, v) for v in values)
    if not out:
        raise ParameterError(name, values, "needs at least one value")
    if len(set(out)) != len(out):
        raise ParameterError(name, values, "values must be distinct")
    return out


@dataclass(frozen=True)
class SweepGrid:
    """The values of each swept parameter, in the paper's units (deg, m) and SI.

    Defaults are the paper's eq. (17) grid (108 gaits) with Table 1 muscles.
    ``hill_convention`` (not swept) is the Hill sign convention of every gait
    (:class:`~biped_hill.params.HillConvention`; default "physical"); ``arrangement`` and
    ``sharing`` (not swept) the muscle arrangement and force-sharing rule of every gait
    (:mod:`biped_hill.actuation`; default the paper's four muscles, whose sharing is exact).
    """

    theta_knee: tuple = (30.0, 48.0, 66.0, 84.0)
    l_ex: tuple = (0.10, 0.15, 0.20)
    theta_ex_knee: tuple = (155.0, 165.0, 175.0)
    theta_ex_hip: tuple = (155.0, 165.0, 175.0)
    k1: tuple = (1.0e3,)
    k2: tuple = (3.0e4,)
    c1: tuple = (10.0,)
    x_a0: tuple = (0.25,)
    hill_convention: str = "physical"
    arrangement: str = "single"
    sharing: str = "min-tension2"

    def __post_init__(self):
        names = ("theta_knee", "l_ex", "theta_ex_knee", "theta_ex_hip", "k1", "k2", "c1", "x_a0")
        sizes = []
        for name in names:  # the size first: a grid too big for memory is refused before any work
            value = getattr(self, name)
            if value is None or isinstance(value, str | bytes):
                raise ParameterError(name, value, "must be a number or a sequence of numbers")
            try:
                sizes.append(1 if np.ndim(value) == 0 else len(value))
            except TypeError:
                raise ParameterError(name, value, "must be a number or a sequence of numbers") from None
        n = float(np.prod(np.array(sizes, dtype=float)))
        check_memory("grid", "x".join(str(k) for k in sizes), n * BYTES_PER_GAIT, f"a grid of {n:.6g} gaits")
        for name in names:
            object.__setattr__(self, name, _values(name, getattr(self, name)))
        check_convention(self.hill_convention, "hill_convention")
        from .actuation import ARRANGEMENTS, SHARING_RULES

        for name, choices in (("arrangement", ARRANGEMENTS), ("sharing", SHARING_RULES)):
            value = getattr(self, name)
            if not isinstance(value, str) or value not in choices:
                raise ParameterError(name, value, f"must be one of {', '.join(choices)}")
        # every value through the parameter classes' own checks
        for v in self.theta_knee:
            GaitParams.from_degrees(v)
        for v in self.l_ex:
            Geometry(l_ex=v)
        for v in self.theta_ex_knee:
            Geometry.from_degrees(theta_ex_knee_deg=v)
        for v in self.theta_ex_hip:
            Geometry.from_degrees(theta_ex_hip_deg=v)
        for k1, k2, c1, xa0 in self.hill_sets():
            HillParams(k1=k1, k2=k2, c1=c1, x_a0=xa0)

    def coords(self) -> dict[str, tuple]:
        """Coordinate values per dimension name of the Dataset."""
        return dict(
            zip(
                DIMS,
                (
                    self.theta_knee,
                    self.l_ex,
                    self.theta_ex_knee,
                    self.theta_ex_hip,
                    self.k1,
                    self.k2,
                    self.c1,
                    self.x_a0,
                ),
                strict=True,
            )
        )

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.coords().values())

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    def hill_sets(self):
        return list(itertools.product(self.k1, self.k2, self.c1, self.x_a0))

    def geometry_batch(self) -> GeometryBatch:
        """All (L_ex, theta_ex_knee, theta_ex_hip) combinations, C order."""
        l, k, h = (np.array(v) for v in (self.l_ex, self.theta_ex_knee, self.theta_ex_hip))
        L, K, H = np.meshgrid(l, np.radians(k), np.radians(h), indexing="ij")
        return GeometryBatch(L.ravel(), K.ravel(), H.ravel())


@dataclass(frozen=True)
class Optimum:
    """The feasible grid point with the smallest COT_Fh (paper units).

    ``anchor``, ``template``, ``clearance`` and ``hill_convention`` are the sweep's, so that
    ``run_gait(*optimum.params())`` plans the same gait as the sweep did (its feasibility
    rules are the sweep's ``rules`` attribute). ``arrangement`` and ``sharing`` are the sweep's
    muscles: for another arrangement than "single" score the gait with
    :func:`~biped_hill.gait.arrangement_layer` (``run_gait`` scores the paper's four muscles).
    """

    theta_knee: float
    l_ex: float
    theta_ex_knee: float
    theta_ex_hip: float
    k1: float
    k2: float
    c1: float
    x_a0: float
    f_max: float
    cot_f: float
    cot_fh: float
    hill_convention: str = "physical"
    anchor: str = "hip"
    template: TemplateParams = field(default_factory=TemplateParams)
    clearance: float | None = None
    arrangement: str = "single"
    sharing: str = "min-tension2"

    def params(self) -> tuple[GaitParams, Geometry, HillParams]:
        """The gait (with the sweep's anchor, template and clearance), geometry and muscle of the optimum."""
        return (
            GaitParams.from_degrees(
                self.theta_knee, template=self.template, anchor=self.anchor, clearance=self.clearance
            ),
            Geometry.from_degrees(self.l_ex, self.theta_ex_knee, self.theta_ex_hip),
            HillParams(k1=self.k1, k2=self.k2, c1=self.c1, x_a0=self.x_a0, convention=self.hill_convention),
        )


@dataclass(frozen=True, repr=False)
class SweepResult:
    """A finished sweep.

    Attributes
    ----------
    dataset : xarray.Dataset
    optimum : Optimum or None (None when no gait is feasible)
    n_gaits, n_feasible, n_failed : int
    elapsed : float
        Wall time of the computation, s.
    n_retry : int
        Gaits that failed for a reason outside the model (a file, memory): their tasks are
        not checkpointed, so ``resume_sweep`` computes them again.
    """

    dataset: object
    optimum: Optimum | None
    n_gaits: int
    n_feasible: int
    n_failed: int
    elapsed: float = field(default=0.0, compare=False)
    n_retry: int = 0

    def _rows(self) -> list[tuple[str, str]]:
        o = self.optimum
        best = (
            "none feasible"
            if o is None
            else f"theta_knee {o.theta_knee:g} deg, L_ex {o.l_ex:g} m, theta_ex_knee {o.theta_ex_knee:g} deg, "
            f"theta_ex_hip {o.theta_ex_hip:g} deg, COT_Fh {o.cot_fh:.4f}"
        )
        return [
            ("gaits", str(self.n_gaits)),
            ("feasible", str(self.n_feasible)),
            ("failed", str(self.n_failed)),
            ("anchor", str(self.dataset.attrs.get("anchor", "hip"))),
            ("optimum", best),
        ]

    def __repr__(self) -> str:
        """Counts and the optimum (the table is ``dataset``)."""
        return short_repr("SweepResult", self._rows())

    def _repr_html_(self) -> str:
        return html_table("SweepResult", self._rows())


# ---------------------------------------------------------------------------- one unit of work
# ---------------------------------------------------------------------------- tasks
# A task is one theta_knee and one chunk of the geometry combinations (all muscle sets).
# Workers cache their robot and their last plans, so a theta_knee is planned once per
# worker; with the default chunk size the paper's grid is 4 tasks and 4 dynamics solves.
DEFAULT_CHUNK = 4096
DASK_CONNECT_TIMEOUT = "20s"
_ROBOTS: dict = {}
_PLANS: dict = {}


def clear_caches() -> None:
    """Forget the robots and plans this process has cached for sweeps (benchmarks use it)."""
    _ROBOTS.clear()
    _PLANS.clear()


def _robot(urdf):
    key = None if urdf is None else str(urdf)
    if key not in _ROBOTS:
        _ROBOTS[key] = load_robot(urdf)
    return _ROBOTS[key]


def _planned(theta_knee, sampling, template, urdf, anchor="hip", solved=None, clearance=None):
    """The plan of one theta_knee (remembered); ``solved`` is the sweep's shared template."""
    key = (theta_knee, sampling, template, None if urdf is None else str(urdf), anchor, clearance)
    if key not in _PLANS:
        if len(_PLANS) >= 4:
            _PLANS.pop(next(iter(_PLANS)))
        gait = GaitParams.from_degrees(theta_knee, template=template, anchor=anchor, clearance=clearance)
        _PLANS[key] = plan_gait(_robot(urdf), gait, sampling, solved)
    return _PLANS[key]


def _reasons(
    fails: np.ndarray,
    lifts_off: bool,
    strict=(),
    strained=None,
    unphysical: bool = False,
    unshared: bool | None = None,
    names=(1, 2, 3, 4),
    slack=None,
) -> str:
    parts = [f"muscle {names[i]}: moment arm changes sign or vanishes" for i in np.nonzero(fails)[0]]
    if slack is not None:
        parts += [f"muscle {names[i]}: tendon slack length not positive" for i in np.nonzero(slack)[0]]
    if lifts_off:
        parts.append("stance vertical ground reaction negative")
    parts += list(strict)  # the strict rules of the plan (toes, impulse, friction)
    if strained is not None:
        parts += [f"muscle {names[i]}: tendon strain above the limit" for i in np.nonzero(strained)[0]]
    if unphysical:
        parts.append(UNPHYSICAL_REASON)
    if unshared:
        parts.append("no tensions within the muscles' limits produce the torques at some sample")
    return "; ".join(parts)


def _error_text(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return text if isinstance(exc, BipedHillError) else f"{type(exc).__name__}: {text}"


@dataclass(frozen=True)
class _Task:
    k: int  # index of theta_knee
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


# failures that come from the machine (memory, files), not from the gait: a resume retries them
ENVIRONMENT_ERRORS = (OSError, MemoryError, ImportError)


def muscle_names(grid: SweepGrid, urdf=None) -> list:
    """The sweep's ``muscle`` coordinate: 1..4 for the paper's arrangement, else the names."""
    if grid.arrangement == "single":
        return [1, 2, 3, 4]
    from .actuation import arrangement

    return list(arrangement(grid.arrangement, _robot(urdf), Geometry()).names)


def _score(robot, planned, geos, hill, grid: SweepGrid, rules):
    """The vectorized muscle layer of the grid's arrangement (the paper's: score_geometries)."""
    if grid.arrangement == "single":
        return score_geometries(robot, planned, geos, hill, rules=rules)
    return score_arrangement(robot, planned, geos, hill, grid.arrangement, grid.sharing, rules)


def _run_task(task: _Task) -> dict:
    """Score one task. Never raises for a failing gait: errors are recorded per gait."""
    grid = task.grid
    n_geo, hills = task.g1 - task.g0, grid.hill_sets()
    n_hill = len(hills)
    names = [1, 2, 3, 4]
    try:
        names = muscle_names(grid, task.urdf)
    except Exception:  # the model is loaded (and its error recorded) below
        pass
    n_m = len(names)
    out = {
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
    theta_knee = grid.theta_knee[task.k]
    try:
        robot = _robot(task.urdf)
    except Exception as exc:  # the model file went away or changed: not a property of the gaits
        out["error"][:] = _error_text(exc)
        out["environment"] = True
        return out
    try:
        planned = _planned(
            theta_knee, task.sampling, task.template, task.urdf, task.anchor, task.solved, task.clearance
        )
    except Exception as exc:  # recorded for every gait of the task; the sweep goes on
        out["error"][:] = _error_text(exc)
        out["environment"] = isinstance(exc, ENVIRONMENT_ERRORS)
        return out
    out["plan"] = _plan_values(planned)
    lifts_off = planned.lifts_off
    strict = planned.strict_reasons(task.rules)
    geos = grid.geometry_batch()[task.g0 : task.g1]
    for h, (k1, k2, c1, xa0) in enumerate(hills):
        hill = HillParams(k1=k1, k2=k2, c1=c1, x_a0=xa0, convention=grid.hill_convention)
        try:
            parts = [(np.arange(n_geo), _score(robot, planned, geos, hill, grid, task.rules))]
        except Exception:  # isolate the failing gaits: score them one by one
            parts = []
            for g in range(n_geo):
                try:
                    one = _score(robot, planned, geos[g : g + 1], hill, grid, task.rules)
                    parts.append((np.array([g]), one))
                except Exception as exc:
                    out["error"][g, h] = _error_text(exc)
                    out["environment"] = out["environment"] or isinstance(exc, ENVIRONMENT_ERRORS)
        for idx, sc in parts:
            out["f_max"][idx, h] = sc.f_max
            out["cot_f"][idx, h] = sc.cot_f
            out["cot_fh"][idx, h] = sc.cot_fh
            out["feasible"][idx, h] = sc.feasible
            out["peak_tension"][idx, h] = sc.peak_tension
            out["peak_fh"][idx, h] = sc.peak_fh
            for j, g in enumerate(idx):
                out["infeasible_reasons"][g, h] = _reasons(
                    sc.moment_arm_fails[j],
                    lifts_off,
                    strict,
                    sc.strain_fails[j],
                    sc.unphysical[j],
                    None if sc.sharing_fails is None else sc.sharing_fails[j],
                    names,
                    None if sc.slack_fails is None else sc.slack_fails[j],
                )
    return out


def _tasks(grid, sampling, template, urdf, chunk, anchor, solved=None, clearance=None, rules=None) -> list[_Task]:
    n_geo = len(grid.l_ex) * len(grid.theta_ex_knee) * len(grid.theta_ex_hip)
    rules = rules or FeasibilityRules()
    return [
        _Task(k, g0, min(g0 + chunk, n_geo), grid, sampling, template, urdf, anchor, solved, clearance, rules)
        for k in range(len(grid.theta_knee))
        for g0 in range(0, n_geo, chunk)
    ]


# ---------------------------------------------------------------------------- checkpoints
PARTIAL = "partial"


TASK_FILE = re.compile(r"^task-\d{4}-\d{9}\.npz$")
MANIFEST = "manifest.json"


def urdf_sha256(urdf) -> str | None:
    """SHA-256 of a URDF file (None for the shipped model)."""
    if urdf is None:
        return None
    return hashlib.sha256(Path(urdf).read_bytes()).hexdigest()


def _manifest(grid, sampling, template, urdf, chunk, anchor, clearance=None, rules=None) -> dict:
    out = {
        "biped_hill_version": __version__,
        "anchor": anchor,
        "grid": asdict(grid),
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
    return out


def _recorded(manifest: dict) -> dict:
    """A manifest as this version writes it: one written before the Hill convention was an
    option recorded the physical convention implicitly."""
    if isinstance(manifest.get("grid"), dict):
        manifest["grid"].setdefault("hill_convention", "physical")
        manifest["grid"].setdefault("arrangement", "single")
        manifest["grid"].setdefault("sharing", "min-tension2")
    if isinstance(manifest.get("sampling"), dict):  # written before the PMB sampling was an option
        from .params import PMB_SAMPLES

        manifest["sampling"].setdefault("pmb_samples", PMB_SAMPLES)
    manifest.setdefault("urdf_sha256", None)  # (a recorded URDF without its hash cannot be checked: refused)
    return manifest


def _damaged(mpath: Path, why: str) -> CheckpointError:
    return CheckpointError(f"{mpath}: damaged manifest ({why}); delete {mpath.parent} to start over")


def read_manifest(folder) -> dict:
    """The manifest of a checkpoint folder, checked; CheckpointError naming the file if damaged."""
    mpath = Path(folder) / MANIFEST
    try:
        m = json.loads(mpath.read_text())
    except OSError as exc:
        raise CheckpointError(f"{mpath}: cannot read ({exc.strerror or exc})") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise _damaged(mpath, _error_text(exc)) from None
    need = {"grid": dict, "sampling": dict, "template": dict, "chunk": int}
    bad = [k for k, kind in need.items() if not isinstance(m, dict) or not isinstance(m.get(k), kind)]
    if bad:
        raise _damaged(mpath, f"missing or wrong {', '.join(bad)}")
    return m


def sweep_from_manifest(folder) -> dict:
    """The run_sweep arguments recorded in a checkpoint folder (CheckpointError if unusable)."""
    folder = Path(folder)
    m = _recorded(read_manifest(folder))
    mpath = folder / MANIFEST
    try:
        kwargs = dict(
            grid=SweepGrid(**{k: v if isinstance(v, str) else tuple(v) for k, v in m["grid"].items()}),
            sampling=Sampling(**m["sampling"]),
            template=TemplateParams(**m["template"]),
            urdf=m.get("urdf"),
            chunk=m["chunk"],
            anchor=m.get("anchor", "hip"),
            clearance=m.get("clearance"),
            rules=FeasibilityRules(**m["rules"]) if "rules" in m else None,
        )
    except (TypeError, ValueError) as exc:
        raise _damaged(mpath, _error_text(exc)) from None
    urdf = kwargs["urdf"]
    if urdf is not None:
        if not isinstance(urdf, str):
            raise _damaged(mpath, f"urdf = {urdf!r}")
        if not Path(urdf).is_file():
            raise CheckpointError(f"{mpath}: the sweep's robot model {urdf} no longer exists")
        if urdf_sha256(urdf) != m.get("urdf_sha256"):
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


def _save_task(folder: Path, task: _Task, out: dict) -> None:
    arrays = {k: v for k, v in out.items() if k not in ("plan", "environment")}
    arrays["infeasible_reasons"] = np.asarray(arrays["infeasible_reasons"], dtype=str)
    arrays["error"] = np.asarray(arrays["error"], dtype=str)
    arrays["plan_names"] = np.array(list(out["plan"]), dtype=str)
    arrays["plan_values"] = np.array(list(out["plan"].values()), dtype=float)

    def write(p):
        with open(p, "wb") as fh:
            np.savez(fh, **arrays)

    atomic_write(folder / f"{task.name}.npz", write)


def _load_task(path: Path, task: _Task | None = None) -> dict:
    """A saved task; ValueError when the file is damaged or does not fit ``task``."""
    try:
        with np.load(path, allow_pickle=False) as z:
            out = {k: z[k] for k in z.files if k not in ("plan_names", "plan_values")}
            out["plan"] = dict(zip(z["plan_names"].tolist(), z["plan_values"].tolist(), strict=True))
    except Exception as exc:  # truncated, garbage, empty, not an npz, missing arrays
        raise ValueError(_error_text(exc)) from None
    if task is not None:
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
        for k, shape in shapes.items():
            if k not in out or out[k].shape != shape:
                raise ValueError(f"array {k} missing or of shape {getattr(out.get(k), 'shape', None)}, not {shape}")
        if not set(out["plan"]) <= set(RESIDUALS) | set(PLAN_VARS):
            raise ValueError("unknown plan variables")
        if out["feasible"].dtype != bool or out["error"].dtype.kind != "U":
            raise ValueError("arrays of the wrong type")
    for k in ("infeasible_reasons", "error"):
        out[k] = out[k].astype(object)
    return out


class SweepIncomplete(BipedHillError):
    """A sweep stopped before every gait was computed (interrupt or a dead worker).

    Every finished gait is kept in the checkpoint folder; ``resume_sweep`` finishes it.
    """

    def __init__(self, message: str, done: int, total: int, folder):
        super().__init__(message)
        self.done, self.total, self.folder = done, total, folder


PARENT_POLL = 0.2  # s between a worker's checks that its parent still runs


def _watch_parent(parent: int) -> None:  # pragma: no cover - runs in worker processes
    """End this worker as soon as its parent is gone (even by SIGKILL, which no handler sees)."""
    while os.getppid() == parent:
        time.sleep(PARENT_POLL)
    os._exit(1)


def _worker_init(parent: int | None = None):  # pragma: no cover - runs in worker processes
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides what an interrupt does
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # and stops workers with SIGTERM
    if parent is not None:  # orphaned workers would block on the result pipe forever
        threading.Thread(target=_watch_parent, args=(parent,), daemon=True, name="parent-watch").start()


# ---------------------------------------------------------------------------- assembling
def _attrs(grid: SweepGrid, sampling: Sampling, template: TemplateParams, urdf, anchor, clearance, rules) -> dict:
    return {
        "title": "biped_hill parameter sweep",
        "biped_hill_version": __version__,
        "anchor": anchor,
        "hill_convention": grid.hill_convention,
        "arrangement": grid.arrangement,
        "sharing": grid.sharing,
        "clearance": dumps(clearance),
        "rules": dumps(rules),
        "grid": dumps(grid),
        "sampling": dumps(sampling),
        "template": dumps(template),
        "urdf": "biped5 (package data)" if urdf is None else str(urdf),
        "optimum_rule": "feasible grid point with the smallest COT_Fh",
    }


def _assemble(grid: SweepGrid, results: list[tuple[_Task, dict]], attrs: dict, urdf=None):
    import xarray as xr

    names = muscle_names(grid, urdf)
    coords = grid.coords()
    shape = grid.shape
    n_geo = shape[1] * shape[2] * shape[3]
    n_hill = len(grid.hill_sets())
    flat = {
        "F_max": np.full((shape[0], n_geo, n_hill), np.nan),
        "COT_F": np.full((shape[0], n_geo, n_hill), np.nan),
        "COT_Fh": np.full((shape[0], n_geo, n_hill), np.nan),
        "feasible": np.zeros((shape[0], n_geo, n_hill), dtype=bool),
        "peak_tension": np.full((shape[0], n_geo, n_hill, len(names)), np.nan),
        "peak_Fh": np.full((shape[0], n_geo, n_hill, len(names)), np.nan),
        "infeasible_reasons": np.full((shape[0], n_geo, n_hill), "", dtype=object),
        "error": np.full((shape[0], n_geo, n_hill), "not computed", dtype=object),
    }
    plan_vars = {name: np.full(shape[0], np.nan) for name in list(RESIDUALS) + list(PLAN_VARS)}
    src = {
        "F_max": "f_max",
        "COT_F": "cot_f",
        "COT_Fh": "cot_fh",
        "feasible": "feasible",
        "peak_tension": "peak_tension",
        "peak_Fh": "peak_fh",
        "infeasible_reasons": "infeasible_reasons",
        "error": "error",
    }
    for task, out in results:
        for name, key in src.items():
            flat[name][task.k, task.g0 : task.g1] = out[key]
        for name, value in out["plan"].items():
            plan_vars[name][task.k] = value
    descr = {
        "F_max": ("max over muscles and time of |T|", "N"),
        "COT_F": ("muscle-end cost of transport", "1"),
        "COT_Fh": ("contractile-element cost of transport", "1"),
        "feasible": ("moment arms keep their sign and the stance GRF_z >= 0", "1"),
        "peak_tension": ("each muscle's signed tension of largest magnitude", "N"),
        "peak_Fh": ("each muscle's signed contractile force of largest magnitude", "N"),
        "infeasible_reasons": ("why a gait is infeasible (empty: feasible)", ""),
        "error": ("error that stopped a gait (empty: none)", ""),
    }
    data_vars = {}
    for name, array in flat.items():
        extra = array.shape[3:]
        array = array.reshape(shape + extra)
        dims = DIMS + (("muscle",) if extra else ())
        data_vars[name] = (dims, array, {"long_name": descr[name][0], "units": descr[name][1]})
    for name, array in plan_vars.items():
        d, u = RESIDUALS.get(name) or PLAN_VARS[name]
        data_vars[name] = (("theta_knee",), array, {"long_name": d, "units": u})
    return xr.Dataset(
        data_vars,
        coords={**{k: (k, list(v), {"units": UNITS[k]}) for k, v in coords.items()}, "muscle": names},
        attrs=attrs,
    )


def find_optimum(ds) -> Optimum | None:
    """The feasible, error-free gait with the smallest COT_Fh."""
    ds = ds.transpose(*DIMS, ...)
    ok = ds["feasible"].values & (ds["error"].values == "") & np.isfinite(ds["COT_Fh"].values)
    if not ok.any():
        return None
    cot = np.where(ok, ds["COT_Fh"].values, np.inf)
    idx = np.unravel_index(int(np.argmin(cot)), cot.shape)
    point = {d: float(ds[d].values[i]) for d, i in zip(DIMS, idx, strict=True)}
    return Optimum(
        theta_knee=point["theta_knee"],
        l_ex=point["L_ex"],
        theta_ex_knee=point["theta_ex_knee"],
        theta_ex_hip=point["theta_ex_hip"],
        k1=point["k1"],
        k2=point["k2"],
        c1=point["c1"],
        x_a0=point["x_a0"],
        f_max=float(ds["F_max"].values[idx]),
        cot_f=float(ds["COT_F"].values[idx]),
        cot_fh=float(ds["COT_Fh"].values[idx]),
        hill_convention=ds.attrs.get("hill_convention", "physical"),
        anchor=ds.attrs.get("anchor", "hip"),
        template=TemplateParams(**json.loads(ds.attrs["template"])) if "template" in ds.attrs else TemplateParams(),
        clearance=json.loads(ds.attrs["clearance"]) if "clearance" in ds.attrs else None,
        arrangement=ds.attrs.get("arrangement", "single"),
        sharing=ds.attrs.get("sharing", "min-tension2"),
    )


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
    try:
        return Client(scheduler, timeout=DASK_CONNECT_TIMEOUT), None
    except (OSError, TimeoutError, ValueError) as exc:
        raise BipedHillError(f"scheduler = {scheduler!r}: cannot connect ({_error_text(exc)})") from None


def _execute_dask(tasks, scheduler, jobs, finished) -> None:
    client, cluster = _dask_client(scheduler, jobs)
    futures = []
    try:
        from distributed import as_completed

        futures = {client.submit(_run_task, t, pure=False): t for t in tasks}
        for fut in as_completed(futures):
            if fut.status == "error":
                raise _Stopped(f"a Dask worker failed ({_error_text(fut.exception())})")
            finished(futures[fut], fut.result())
    finally:
        for fut in futures:
            fut.cancel()
        client.close()
        if cluster is not None:
            cluster.close()


WATCH_PERIOD = 1.0  # s between the parent's checks of its workers
STOPPED_WORKER_GRACE = 30.0  # s a worker may stay stopped (SIGSTOP, a debugger) before the sweep gives up


def _process_state(pid: int) -> str:
    """The one-letter state of a process from /proc ("T": stopped), "" when unknown."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(") ", 1)[1].split()[0]
    except (OSError, IndexError):
        return ""


def _check_stopped_workers(pool, stopped_since: dict) -> None:
    """Stop the sweep when a worker has been stopped for longer than STOPPED_WORKER_GRACE."""
    now = time.monotonic()
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        if _process_state(proc.pid) in ("T", "t"):
            since = stopped_since.setdefault(proc.pid, now)
            if now - since > STOPPED_WORKER_GRACE:
                raise _Stopped(f"worker process {proc.pid} has been stopped for {now - since:.0f} s (SIGSTOP?)")
        else:
            stopped_since.pop(proc.pid, None)


def _execute(tasks, jobs, folder, bar, scheduler=None) -> list:
    """Run tasks (in worker processes when jobs > 1, or on a Dask cluster), saving each to
    ``folder`` as it finishes."""
    import signal

    results = []

    def finished(task, out):
        if folder is not None and not out.get("environment"):
            _save_task(folder, task, out)
        results.append((task, out))
        bar.update(task.size)

    def on_term(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, on_term)
    pool = None
    stopped = True
    try:
        if scheduler is not None:
            _execute_dask(tasks, scheduler, jobs, finished)
        elif jobs == 1:
            for task in tasks:
                finished(task, _run_task(task))
        else:
            from concurrent.futures import FIRST_COMPLETED, wait
            from concurrent.futures.process import BrokenProcessPool

            context = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
            pool = ProcessPoolExecutor(
                max_workers=jobs, mp_context=context, initializer=_worker_init, initargs=(os.getpid(),)
            )
            futures = {pool.submit(_run_task, t): t for t in tasks}
            # the workers are forked now: import xarray (for the results) while they compute
            threading.Thread(target=importlib.import_module, args=("xarray",), daemon=True).start()
            try:
                pending, stopped_since = set(futures), {}
                while pending:
                    done, pending = wait(pending, timeout=WATCH_PERIOD, return_when=FIRST_COMPLETED)
                    for fut in done:
                        finished(futures[fut], fut.result())
                    _check_stopped_workers(pool, stopped_since)
            except BrokenProcessPool:
                raise _Stopped("a worker process died") from None
        stopped = False
    except KeyboardInterrupt:
        raise _Stopped("interrupted") from None
    finally:
        if pool is not None:
            if stopped:  # do not wait for running tasks: their results would be lost anyway
                for proc in list((getattr(pool, "_processes", None) or {}).values()):
                    if proc.is_alive():  # a stopped worker ignores SIGTERM until continued
                        proc.kill() if _process_state(proc.pid) == "T" else proc.terminate()
            pool.shutdown(wait=True, cancel_futures=True)
        signal.signal(signal.SIGTERM, previous)
    return results


class _Stopped(Exception):
    pass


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
        Worker processes (default: all cores; 1 runs in this process).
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

    A gait that raises is recorded in the ``error`` variable with its message, and the
    sweep goes on; ``n_failed`` counts them.
    """
    check_type("grid", grid, SweepGrid)
    check_type("sampling", sampling, Sampling)
    check_type("template", template, TemplateParams)
    grid = grid or SweepGrid()
    sampling = sampling or Sampling()
    template = template or TemplateParams()
    if jobs is None:
        jobs = os.cpu_count() or 1
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ParameterError("jobs", jobs, "must be a positive integer")
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise ParameterError("chunk", chunk, "must be a positive integer")
    GaitParams(anchor=anchor, clearance=clearance)  # validates them
    rules = rules or FeasibilityRules()
    from tqdm import tqdm

    start = time.perf_counter()
    if urdf is not None:  # recorded absolute: a resume from another folder finds the same file
        urdf = str(Path(urdf).absolute())
    robot = _robot(urdf)  # a missing or malformed model is bad input (ModelError), not 108 failures
    try:  # one template for every plan of the sweep (workers get it with their task)
        solved = solve_template(template, robot.mass, sampling.ode_rtol)
    except BipedHillError:
        solved = None  # each task then records the error for its gaits
    tasks = _tasks(grid, sampling, template, urdf, chunk, anchor, solved, clearance, rules)
    done, folder = [], None
    if checkpoint is not None:
        folder = Path(checkpoint)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"{folder}: cannot create the checkpoint folder ({exc.strerror or exc})") from None
        remove_stale_temporaries(folder)
        manifest = _manifest(grid, sampling, template, urdf, chunk, anchor, clearance, rules)
        mpath = folder / MANIFEST
        if mpath.exists() or mpath.is_symlink():
            if _recorded(read_manifest(folder)) != json.loads(json.dumps(manifest)):
                raise CheckpointError(f"{folder}: holds a sweep with other parameters; use another folder")
        else:
            atomic_write(mpath, lambda p: p.write_text(json.dumps(manifest, indent=1)))
        damaged = []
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
    remaining = [t for t in tasks if not any(t is d for d, _ in done)]
    bar = tqdm(
        total=grid.size,
        initial=sum(t.size for t, _ in done),
        unit="gait",
        desc=f"sweep, {anchor} anchor",
        disable=(None if progress is None else not progress),
        file=sys.stderr,
    )
    try:
        workers = jobs if scheduler is not None else min(jobs, max(1, len(remaining)))
        results = done + _execute(remaining, workers, folder, bar, scheduler)
    except _Stopped as why:
        kept = sum(t.size for t in tasks if folder is not None and (folder / f"{t.name}.npz").exists())
        where = f"; {kept} of {grid.size} gaits are kept in {folder}" if folder is not None else ""
        raise SweepIncomplete(f"sweep {why}{where}", kept, grid.size, folder) from None
    finally:
        bar.close()
    results.sort(key=lambda r: (r[0].k, r[0].g0))
    ds = _assemble(grid, results, _attrs(grid, sampling, template, urdf, anchor, clearance, rules), urdf)
    return SweepResult(
        dataset=ds,
        optimum=find_optimum(ds),
        n_gaits=grid.size,
        n_feasible=int((ds["feasible"].values & (ds["error"].values == "")).sum()),
        n_failed=int((ds["error"].values != "").sum()),
        elapsed=time.perf_counter() - start,
        n_retry=sum(t.size for t, out in results if out.get("environment")),
    )


def resume_sweep(
    checkpoint, jobs: int | None = None, progress: bool | None = False, scheduler: str | None = None
) -> SweepResult:
    """Finish an interrupted sweep from its checkpoint folder (parameters from its manifest)."""
    folder = Path(checkpoint)
    mpath = folder / MANIFEST
    if not (mpath.exists() or mpath.is_symlink()):
        raise CheckpointError(f"{folder}: no sweep to resume (no {MANIFEST})")
    return run_sweep(
        jobs=jobs, progress=progress, checkpoint=folder, scheduler=scheduler, **sweep_from_manifest(folder)
    )


def write_netcdf(ds, path) -> Path:
    """Write the Dataset as NetCDF (scipy's writer, no extra dependency), atomically.

    Through the data store directly, without a lock: ``Dataset.to_netcdf`` looks for a
    Dask scheduler to pick its lock, which imports dask (when installed) for nothing here.
    """
    from xarray.backends import ScipyDataStore

    def write(p):
        store = ScipyDataStore(str(p), mode="w", lock=False)
        try:
            ds.dump_to_store(store)
        finally:
            store.close()

    return atomic_write(path, write)


def read_netcdf(path):
    import xarray as xr

    return xr.load_dataset(path, engine="scipy")


CSV_FIRST = list(GAIT_DIMS) + ["F_max", "COT_F", "COT_Fh", "feasible"]


def tidy_table(ds):
    """One row per gait, columns named as in the paper, then the residuals and the rest."""
    df = ds[["F_max", "COT_F", "COT_Fh", "feasible", "infeasible_reasons", "error"]].to_dataframe().reset_index()
    peaks = ds[["peak_tension", "peak_Fh"]].to_dataframe().unstack("muscle")
    peaks.columns = [f"{name}_{m}" for name, m in peaks.columns]
    df = df.merge(peaks.reset_index(), on=list(DIMS))
    plan = ds[list(RESIDUALS) + list(PLAN_VARS)].to_dataframe().reset_index()
    df = df.merge(plan, on="theta_knee")
    rest = [c for c in df.columns if c not in CSV_FIRST + list(RESIDUALS) + ["infeasible_reasons", "error"]]
    return df[CSV_FIRST + list(RESIDUALS) + rest + ["infeasible_reasons", "error"]]


def metadata(ds) -> dict:
    """What a sweep table was computed with: version, anchor, convention, clearance, rules, grid, ...

    The same record is in the NetCDF attributes (grid, sampling and template as JSON text)
    and in the JSON sidecar of the CSV (as JSON objects).
    """
    keys = ("biped_hill_version", "anchor", "hill_convention", "clearance", "rules", "grid", "sampling", "template")
    meta = {k: ds.attrs[k] for k in (*keys, "urdf") if k in ds.attrs}
    for k in ("clearance", "rules", "grid", "sampling", "template"):
        if k in meta:
            meta[k] = json.loads(meta[k])
    return meta


def sidecar_path(path) -> Path:
    """The JSON file beside a sweep CSV that holds its metadata: ``sweep.csv`` -> ``sweep.json``."""
    return Path(path).with_suffix(".json")


def write_csv(ds, path) -> Path:
    """The tidy table as a plain CSV that ``pandas.read_csv(path)`` reads as it is.

    One header line, one row per gait, floats in their shortest round-trip form (``repr``),
    NaN as ``NaN``. The metadata (:func:`metadata`) goes to the sidecar :func:`sidecar_path`
    (``sweep.csv`` -> ``sweep.json``), written first, both atomically.
    """
    text = dumps(metadata(ds), indent=1) + "\n"
    atomic_write(sidecar_path(path), lambda p: p.write_text(text, encoding="utf-8"))

    def write(p):
        with open(p, "w", newline="", encoding="utf-8") as fh:
            tidy_table(ds).to_csv(fh, index=False, na_rep="NaN")

    return atomic_write(path, write)


def read_csv(path):
    """The tidy table back (pandas DataFrame); empty strings stay empty strings."""
    import pandas as pd

    return pd.read_csv(path, keep_default_na=False, na_values=["NaN"])


def csv_metadata(path) -> dict:
    """The metadata of a sweep CSV, from its JSON sidecar."""
    side = sidecar_path(path)
    if not side.is_file():
        raise BipedHillError(f"{path}: not a biped_hill sweep table (no metadata file {side.name} beside it)")
    return json.loads(side.read_text(encoding="utf-8"))


def optimum_dict(result: SweepResult) -> dict:
    opt = None if result.optimum is None else asdict(result.optimum)
    return {
        "optimum": opt,
        "n_gaits": result.n_gaits,
        "n_feasible": result.n_feasible,
        "n_failed": result.n_failed,
        "elapsed_s": result.elapsed,
        "version": __version__,
    }
