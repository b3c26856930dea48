"""One gait from parameters to cost of transport: :func:`run_gait` and :class:`GaitResult`.

The expensive half (template, plan, Pinocchio dynamics) depends only on the gait
parameters; the muscle layer (geometry, Hill model, energetics) is cheap. :func:`plan_gait`
and :func:`muscle_layer` expose the two halves so that sweeps and optimizers can reuse a
plan across many geometries and muscle parameters.

Modules (every name is importable from ``biped_hill.gait``):

- :mod:`~biped_hill.gait.planned`: :func:`plan_gait`, :class:`PlannedGait` (the muscle-independent half);
- :mod:`~biped_hill.gait.scores`: what every muscle layer shares (:func:`hill_phases`,
  :func:`muscle_works`, :class:`GeometryScores`, :class:`PhaseMuscles`);
- :mod:`~biped_hill.gait.paper_muscles`: the paper's four muscles (:func:`muscle_layer`,
  :func:`run_gait`, :class:`GaitResult`, :func:`score_geometries`, :func:`phase_forces`);
- :mod:`~biped_hill.gait.arrangements`: any muscle arrangement (:func:`arrangement_layer`,
  :class:`ArrangementResult`, :class:`ArrangementSummary`, :func:`arrangement_forces`,
  :func:`arrangement_scores`, :func:`score_arrangement`, :func:`push_fraction`).
"""

from .arrangements import (
    ArrangementResult,
    ArrangementSummary,
    arrangement_forces,
    arrangement_layer,
    arrangement_scores,
    push_fraction,
    score_arrangement,
)
from .paper_muscles import GaitResult, muscle_layer, phase_forces, run_gait, score_geometries
from .planned import PlannedGait, plan_gait
from .scores import GeometryScores, PhaseMuscles, hill_phases, muscle_works

__all__ = [
    "ArrangementResult",
    "ArrangementSummary",
    "GaitResult",
    "GeometryScores",
    "PhaseMuscles",
    "PlannedGait",
    "arrangement_forces",
    "arrangement_layer",
    "arrangement_scores",
    "hill_phases",
    "muscle_layer",
    "muscle_works",
    "phase_forces",
    "plan_gait",
    "push_fraction",
    "run_gait",
    "score_arrangement",
    "score_geometries",
]
