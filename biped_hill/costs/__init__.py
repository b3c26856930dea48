"""The cost seam: what a step costs, by cost model and level, and the energy budget of a step.

A cost model (:class:`CostModel`, chosen by name from :data:`COST_MODELS`) turns one phase's flow
at one level (:class:`PhaseFlow`: force and velocity per actuator, their product the power the
actuator delivers to the body, MODEL.md section 11) into energy per actuator. Levels
(:data:`LEVELS`): the joints (tau, qd), the muscle ends (T, -dx_m/dt) and the contractile elements
(F_h, -dx_a/dt). :func:`step_costs` integrates each phase on its own (a jump at take-off carries
no work) and sums phases and actuators into :class:`Costs`, whose :meth:`Costs.cot` divides by
M g L through :func:`~biped_hill.energetics.cost_of_transport`. Today's COT_joint, COT_F and
COT_Fh are the model ``work`` at the three levels (:data:`COT_NAMES`).

:func:`energy_budget` accounts for a step's energy: positive and negative work at each level,
the touch-down impact loss, the damper's dissipation, what the tendons and parallel springs
store and return, the touch-down height residual, and what is left (:class:`EnergyBudget`).
The formulas, constants and sources are in docs/model.md ("What a step costs").
"""

from .budget import EnergyBudget, body_energies, energy_budget
from .flows import CONVENTIONS, COT_NAMES, LEVELS, CostUndefinedError, PhaseFlow, check_level
from .jumps import JUMP_TOL, TensionJumps, tension_jumps
from .models import (
    CHEETAH3_GEAR,
    CHEETAH3_KT,
    CHEETAH3_R,
    COST_MODELS,
    DEFAULT_OBJECTIVE,
    PUSH_RULES,
    CostModel,
    ForceTime,
    Joule,
    Margaria,
    MinettiAlexander,
    Positive,
    Work,
    cost_model,
    cost_pairs,
    cot_variable,
    minetti_phi,
)
from .record import Costs, step_costs

__all__ = [
    "CHEETAH3_GEAR",
    "CHEETAH3_KT",
    "CHEETAH3_R",
    "CONVENTIONS",
    "COST_MODELS",
    "COT_NAMES",
    "DEFAULT_OBJECTIVE",
    "LEVELS",
    "PUSH_RULES",
    "CostModel",
    "CostUndefinedError",
    "Costs",
    "EnergyBudget",
    "ForceTime",
    "JUMP_TOL",
    "Joule",
    "Margaria",
    "MinettiAlexander",
    "PhaseFlow",
    "TensionJumps",
    "Positive",
    "Work",
    "body_energies",
    "check_level",
    "cost_model",
    "cost_pairs",
    "cot_variable",
    "energy_budget",
    "minetti_phi",
    "step_costs",
    "tension_jumps",
]
