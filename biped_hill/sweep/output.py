"""A sweep's results as users read them: the xarray Dataset, NetCDF, the tidy CSV and its sidecar.

The Dataset has one dimension per swept axis (:attr:`SweepGrid.dims`), in the paper's units (theta
in degrees, L_ex in metres); the plan's residuals carry only the plan's axes (the template axes
swept and theta_knee). The CSV is the same table, one row per gait, a column per dimension, with
the metadata (:func:`metadata`) in a JSON file beside it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import __version__
from ..costs import DEFAULT_OBJECTIVE, cot_variable
from ..errors import BipedHillError
from ..files import atomic_write
from ..jsonio import dumps
from ..params import Sampling, TemplateParams
from .grid import GAIT_DIMS, PLAN_VARS, RESIDUALS, SPEED_VARS, UNITS, SweepGrid, SweepResult

if TYPE_CHECKING:
    from .tasks import _Task

# the gait-level variables: Dataset name -> (key in a task's results, description, unit)
GAIT_VARS = {
    "F_max": ("f_max", "max over muscles and time of |T|", "N"),
    "COT_F": ("cot_f", "muscle-end cost of transport", "1"),
    "COT_Fh": ("cot_fh", "contractile-element cost of transport", "1"),
    "feasible": ("feasible", "moment arms keep their sign and the stance GRF_z >= 0", "1"),
    "peak_tension": ("peak_tension", "each muscle's signed tension of largest magnitude", "N"),
    "peak_Fh": ("peak_fh", "each muscle's signed contractile force of largest magnitude", "N"),
    "infeasible_reasons": ("infeasible_reasons", "why a gait is infeasible (empty: feasible)", ""),
    "error": ("error", "error that stopped a gait (empty: none)", ""),
}


def _attrs(
    grid: SweepGrid,
    sampling: Sampling,
    template: TemplateParams,
    urdf,
    anchor,
    clearance,
    rules,
    costs=(),
    objective=None,
    collapsed=None,
    speed=None,
    body=(),
) -> dict:
    """The Dataset's attributes; ``costs`` (the (model, level) pairs computed) and a non-default
    ``objective`` (model, level) add ``costs`` and change ``optimum_rule`` (the default's stay as they were);
    a running ``speed`` (m/s) adds ``speed``."""
    extra = {}
    if costs:
        extra["costs"] = dumps([list(p) for p in costs])
    if objective is not None and tuple(objective) != DEFAULT_OBJECTIVE:
        extra["objective"] = dumps(list(objective))
    if collapsed:  # axes that move nothing for the arrangement (SweepGrid.collapsed)
        extra["collapsed"] = dumps(collapsed)
    if speed is not None:
        extra["speed"] = float(speed)
    if body:  # the body's non-default GaitParams fields (leg_reference, torso)
        extra["body"] = dumps(dict(body))
    out = {
        "title": "biped_hill parameter sweep",
        "biped_hill_version": __version__,
        "anchor": anchor,
        "hill_convention": grid.hill_convention,
        "arrangement": grid.arrangement,
        "sharing": grid.sharing,
        "clearance": dumps(clearance),
        "rules": dumps(rules),
        "grid": dumps(grid.to_dict()),
        "sampling": dumps(sampling),
        "template": dumps(template),
        "urdf": "biped5 (package data)" if urdf is None else str(urdf),
        "optimum_rule": "feasible grid point with the smallest COT_Fh",
        **extra,
    }
    if "objective" in extra:
        out["optimum_rule"] = f"feasible grid point with the smallest {objective_variable(objective)}"
    return out


def objective_variable(objective=None) -> str:
    """The Dataset variable an objective (model, level) ranks by: COT_Fh for the default
    (``work`` at the contractile level), else ``COT_<level>_<model>``."""
    if objective is None or tuple(objective) == DEFAULT_OBJECTIVE:
        return "COT_Fh"
    return cot_variable(*objective)


def cost_pairs_of(ds) -> list:
    """The (model, level) pairs a sweep's Dataset holds as COT_<level>_<model> (its ``costs`` attribute)."""
    return [tuple(p) for p in json.loads(ds.attrs["costs"])] if "costs" in ds.attrs else []


def _cost_description(model: str, level: str) -> tuple[str, str]:
    from ..costs import cost_model

    per = "M g t_step: mean force per body weight" if cost_model(model).normalization == "time" else "M g L"
    return f"cost of transport of the cost model {model!r} at the {level} level (over {per})", "1"


def _gait_arrays(grid: SweepGrid, results: list[tuple[_Task, dict]], n_m: int, costs=()) -> dict:
    """Each gait variable as (plan point, geometry, muscle set[, muscle]); gaits of no task: "not computed"."""
    n_k, n_hill = int(np.prod(grid.plan_shape)), len(grid.hill_sets())
    n_geo = grid.size // (n_k * n_hill)
    flat = {
        "F_max": np.full((n_k, n_geo, n_hill), np.nan),
        "COT_F": np.full((n_k, n_geo, n_hill), np.nan),
        "COT_Fh": np.full((n_k, n_geo, n_hill), np.nan),
        "feasible": np.zeros((n_k, n_geo, n_hill), dtype=bool),
        "peak_tension": np.full((n_k, n_geo, n_hill, n_m), np.nan),
        "peak_Fh": np.full((n_k, n_geo, n_hill, n_m), np.nan),
        "infeasible_reasons": np.full((n_k, n_geo, n_hill), "", dtype=object),
        "error": np.full((n_k, n_geo, n_hill), "not computed", dtype=object),
        **{cot_variable(m, lv): np.full((n_k, n_geo, n_hill), np.nan) for m, lv in costs},
    }
    keys = {name: key for name, (key, _, _) in GAIT_VARS.items()} | {cot_variable(*p): cot_variable(*p) for p in costs}
    for task, out in results:
        for name, key in keys.items():
            flat[name][task.k, task.g0 : task.g1] = out[key]
    return flat


def _assemble(grid: SweepGrid, results: list[tuple[_Task, dict]], attrs: dict, urdf=None):
    """The sweep's Dataset from its tasks' results (in any order)."""
    import xarray as xr

    from .tasks import muscle_names

    names = muscle_names(grid, urdf)
    shape, n_plan = grid.shape, int(np.prod(grid.plan_shape))
    plan_vars = {name: np.full(n_plan, np.nan) for name in list(RESIDUALS) + list(PLAN_VARS)}
    if "speed" in attrs:  # a sweep at a running speed: each plan point's solved xd0
        plan_vars.update({name: np.full(n_plan, np.nan) for name in SPEED_VARS})
    for task, out in results:
        for name, value in out["plan"].items():
            plan_vars[name][task.k] = value
    data_vars = {}
    costs = [tuple(p) for p in json.loads(attrs["costs"])] if "costs" in attrs else []
    described = {cot_variable(*p): ("", *_cost_description(*p)) for p in costs}
    for name, array in _gait_arrays(grid, results, len(names), costs).items():
        extra = array.shape[3:]
        dims = grid.dims + (("muscle",) if extra else ())
        _, d, u = GAIT_VARS.get(name) or described[name]
        data_vars[name] = (dims, array.reshape(shape + extra), {"long_name": d, "units": u})
    plan_dims = tuple(a.dim for a in grid.plan_axes)
    for name, array in plan_vars.items():
        d, u = RESIDUALS.get(name) or PLAN_VARS.get(name) or SPEED_VARS[name]
        data_vars[name] = (plan_dims, array.reshape(grid.plan_shape), {"long_name": d, "units": u})
    return xr.Dataset(
        data_vars,
        coords={**{k: (k, list(v), {"units": UNITS[k]}) for k, v in grid.coords().items()}, "muscle": names},
        attrs=attrs,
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
    """One row per gait, columns named as in the paper (the swept template axes first, then
    :data:`CSV_FIRST`), then the residuals and the rest."""
    from .. import space

    dims = [a.dim for a in space.in_order() if a.dim in ds.dims]
    first = [d for d in dims if not space.axis_by_dim(d).swept] + CSV_FIRST
    costs = [cot_variable(*p) for p in cost_pairs_of(ds)]  # only when asked: after the default columns
    df = ds[["F_max", "COT_F", "COT_Fh", *costs, "feasible", "infeasible_reasons", "error"]]
    df = df.to_dataframe().reset_index()
    peaks = ds[["peak_tension", "peak_Fh"]].to_dataframe().unstack("muscle")
    peaks.columns = [f"{name}_{m}" for name, m in peaks.columns]
    df = df.merge(peaks.reset_index(), on=dims)
    plan_names = list(RESIDUALS) + list(PLAN_VARS) + [v for v in SPEED_VARS if v in ds]
    plan = ds[plan_names].to_dataframe().reset_index()
    df = df.merge(plan, on=list(ds["COT_PMB"].dims))
    rest = [c for c in df.columns if c not in first + list(RESIDUALS) + ["infeasible_reasons", "error"]]
    return df[first + list(RESIDUALS) + rest + ["infeasible_reasons", "error"]]


def metadata(ds) -> dict:
    """What a sweep table was computed with: version, anchor, convention, clearance, rules, grid, ...
    (and the asked average speed, m/s, of a sweep at a speed)

    The same record is in the NetCDF attributes (grid, sampling and template as JSON text)
    and in the JSON sidecar of the CSV (as JSON objects).
    """
    keys = ("biped_hill_version", "anchor", "hill_convention", "clearance", "rules", "grid", "sampling", "template")
    meta = {k: ds.attrs[k] for k in (*keys, "urdf", "collapsed", "body", "speed") if k in ds.attrs}
    for k in ("clearance", "rules", "grid", "sampling", "template", "collapsed", "body"):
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
    opt = None if result.optimum is None else result.optimum.to_dict()
    return {
        "optimum": opt,
        "n_gaits": result.n_gaits,
        "n_feasible": result.n_feasible,
        "n_failed": result.n_failed,
        **({"collapsed": result.collapsed} if result.collapsed else {}),
        "elapsed_s": result.elapsed,
        "version": __version__,
    }
