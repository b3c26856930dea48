"""The parameter sweep of the study: many gaits, each plan's dynamics solved once.

The plan and the joint torques depend only on theta_knee (and the template); the extension
geometry and the muscle parameters change only the cheap muscle layer. A sweep therefore
has one *unit* of work per theta_knee: plan and solve the dynamics once, then score every
geometry with :func:`~biped_hill.gait.score_geometries` (vectorized) for each muscle
parameter set. Units run in this process or in worker processes, chosen by the work's size.

The grid (:class:`SweepGrid`) and its optimum hold angles in radians, as every parameter
class does (:meth:`SweepGrid.from_degrees` takes the paper's degrees). Results are an
``xarray.Dataset`` with one dimension per swept parameter, in the paper's units (theta in
degrees, L_ex in metres), as are the files::

    dims: [xd0, zd0, r0, theta0,] theta_knee, L_ex, theta_ex_knee, theta_ex_hip, k1, k2, c1, x_a0 [, muscle]

The axes are those of :data:`biped_hill.space.AXES`; a template axis (xd0, zd0, r0, theta0) is
a dimension only when the grid sweeps it, and the sweep then plans one template per template
point. Gait-level variables (F_max, COT_F, COT_Fh, feasible, peaks, infeasible_reasons, error)
span all of them; the plan's residuals depend on the plan point (theta_knee and the template
axes swept) alone and carry only those dimensions. Attributes record the package version and every parameter value used.

The modules, in the order a sweep uses them:

- :mod:`~biped_hill.sweep.grid`: the grid (:class:`SweepGrid`), the dimension and unit tables,
  :class:`Optimum`, :class:`SweepResult` and :func:`find_optimum`;
- :mod:`~biped_hill.sweep.tasks`: one task (a theta_knee and a chunk of geometries), the worker
  cache of robots and plans, the scoring of a task;
- :mod:`~biped_hill.sweep.engine`: how many processes, the process pool and Dask;
- :mod:`~biped_hill.sweep.checkpoint`: the manifest and task files, resume, clean-up;
- :mod:`~biped_hill.sweep.output`: the Dataset, NetCDF, the tidy CSV and its JSON sidecar;
- :mod:`~biped_hill.sweep.run`: :func:`run_sweep` and :func:`resume_sweep`, the steps in order.
"""

from .. import _lazy_names
from ..errors import SweepIncomplete
from ..files import atomic_write
from .checkpoint import (
    MANIFEST,
    PARTIAL,
    TASK_FILE,
    read_manifest,
    remove_checkpoint,
    sweep_from_manifest,
    urdf_sha256,
)
from .grid import (
    ANGLES,
    BYTES_PER_GAIT,
    DIMS,
    GAIT_DIMS,
    HILL_DIMS,
    PLAN_VARS,
    RESIDUALS,
    UNITS,
    Optimum,
    SweepGrid,
    SweepResult,
    collapse_text,
    find_optimum,
)
from .output import (
    CSV_FIRST,
    csv_metadata,
    metadata,
    optimum_dict,
    read_csv,
    read_netcdf,
    sidecar_path,
    tidy_table,
    write_csv,
    write_netcdf,
)

# run, tasks and engine need Pinocchio and the gait pipeline: imported on first use, so that
# the tables, the grid and the readers of results (read_netcdf, find_optimum) stay light
_LAZY = {
    "run_sweep": "run",
    "resume_sweep": "run",
    "DEFAULT_CHUNK": "tasks",
    "ENVIRONMENT_ERRORS": "tasks",
    "WorkerCache": "tasks",
    "clear_caches": "tasks",
    "muscle_names": "tasks",
    "worker_count": "engine",
}


__getattr__, __dir__ = _lazy_names(__name__, _LAZY, globals())

__all__ = [
    "ANGLES",
    "BYTES_PER_GAIT",
    "CSV_FIRST",
    "DEFAULT_CHUNK",
    "DIMS",
    "ENVIRONMENT_ERRORS",
    "GAIT_DIMS",
    "HILL_DIMS",
    "MANIFEST",
    "PARTIAL",
    "PLAN_VARS",
    "RESIDUALS",
    "TASK_FILE",
    "UNITS",
    "Optimum",
    "SweepGrid",
    "SweepIncomplete",
    "SweepResult",
    "WorkerCache",
    "atomic_write",
    "clear_caches",
    "collapse_text",
    "csv_metadata",
    "find_optimum",
    "metadata",
    "muscle_names",
    "optimum_dict",
    "read_csv",
    "read_manifest",
    "read_netcdf",
    "remove_checkpoint",
    "resume_sweep",
    "run_sweep",
    "sidecar_path",
    "sweep_from_manifest",
    "tidy_table",
    "urdf_sha256",
    "worker_count",
    "write_csv",
    "write_netcdf",
]
