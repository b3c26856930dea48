"""Which actuation costs least at each running speed, gait and actuation parameters optimized together.

:mod:`~biped_hill.compare.actuations` names the actuations (data chosen by name) and judges a
gait by the verdict's rules that concern each; :mod:`~biped_hill.compare.cooptimize` finds, for
one (speed, actuation), the cheapest feasible gait and parameters together (:func:`co_optimize`);
:mod:`~biped_hill.compare.run` runs every (speed, actuation) as a checkpointed task and writes
``biped-hill compare``'s files; :mod:`~biped_hill.compare.continuity` finds the jumps of each
actuation's cost between neighbouring speeds (:func:`speed_steps`).
"""

from .actuations import ACTUATIONS, Actuation, actuation, judged, violation
from .continuity import JUMP_TOLERANCE, SpeedStep, speed_steps
from .cooptimize import CompareOptimum, Problem, Setting, co_optimize, grid_best, variables

__all__ = [
    "ACTUATIONS",
    "JUMP_TOLERANCE",
    "Actuation",
    "CompareOptimum",
    "Problem",
    "Setting",
    "SpeedStep",
    "actuation",
    "co_optimize",
    "grid_best",
    "judged",
    "speed_steps",
    "variables",
    "violation",
]
