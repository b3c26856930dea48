"""The muscle-independent half of a gait: :func:`plan_gait` and :class:`PlannedGait`.

The expensive half (template, plan, Pinocchio inverse dynamics) depends only on the gait
parameters; a planned gait is then scored for any muscle arrangement (the paper's four muscles
by default) by :mod:`biped_hill.gait.layer`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..display import html_table, short_repr
from ..dynamics import StepDynamics, step_dynamics
from ..energetics import cost_of_transport, joint_work
from ..feasibility import friction_ratio, grf_negative, strict_plan_reasons
from ..model import Robot, robot_or_shipped
from ..params import PMB_SAMPLES, FeasibilityRules, GaitParams, Sampling, check_type
from ..plan import Plan, plan_step
from ..template import Template


@dataclass(frozen=True, repr=False)
class PlannedGait:
    """The muscle-independent half of a gait: plan and inverse dynamics.

    Attributes
    ----------
    plan : Plan
    dynamics : StepDynamics
    cot_pmb : float
        Template cost of transport.
    work_joint : float
        Joint-level absolute work over the step, J (independent of the muscles).
    """

    plan: Plan
    dynamics: StepDynamics
    cot_pmb: float
    work_joint: float

    @classmethod
    def from_dynamics(cls, plan: Plan, dynamics: StepDynamics, pmb_samples: int = PMB_SAMPLES) -> PlannedGait:
        """The muscle-independent summary of a solved plan (COT_PMB from ``pmb_samples`` samples)."""
        work = sum(
            float(joint_work(tr.t, inv.tau, tr.v).sum())
            for tr, inv in ((plan.stance, dynamics.stance), (plan.flight, dynamics.flight))
        )
        return cls(plan, dynamics, plan.template.cot(pmb_samples), work)

    @property
    def weight(self) -> float:
        """M g, N."""
        return float(self.plan.template.mass * self.plan.params.template.g)

    def cot(self, work):
        """Cost of transport W / (M g L) of a work (J; float or array) over this gait's step."""
        tpl = self.plan.template
        return cost_of_transport(work, tpl.mass, self.plan.params.template.g, tpl.step_length)

    @property
    def cot_joint(self) -> float:
        """Cost of transport of the joints' absolute work (= COT_F of the paper's muscles), dimensionless."""
        return self.cot(self.work_joint)

    @property
    def min_grf_z(self) -> float:
        """Smallest vertical ground reaction in stance, N (the paper's rule: it must not be negative)."""
        return float(np.min(self.dynamics.grf[:, 1]))

    @property
    def max_friction_ratio(self) -> float:
        """Largest |GRF_x| / GRF_z in stance (a strict rule compares it with mu), dimensionless."""
        return float(np.max(friction_ratio(self.dynamics.grf, self.weight)))

    @property
    def max_flight_base_residual(self) -> float:
        """Largest base wrench residual of the flight's inverse dynamics (zero for a ballistic flight)."""
        return float(np.max(np.abs(self.dynamics.flight.base_residual)))

    def strict_reasons(self, rules: FeasibilityRules) -> list[str]:
        """The strict rules that depend on the plan only (toes, impulse, friction)."""
        plan, res = self.plan, self.plan.residuals
        return strict_plan_reasons(
            rules,
            res.swing_toe_heights,
            np.concatenate([plan.stance.t, plan.flight.t]),
            res.flight_toe1_heights,
            plan.flight.t,
            plan.touchdown_impulse,
            friction_ratio(self.dynamics.grf, self.weight),
            plan.stance.t,
        )

    @property
    def lifts_off(self) -> bool:
        """The stance vertical ground reaction goes negative (the gait is then infeasible)."""
        return bool(np.any(grf_negative(self.dynamics.grf[:, 1])))

    def _rows(self) -> list[tuple[str, str]]:
        g = self.plan.params
        return [
            ("theta_knee", f"{math.degrees(g.theta_knee):g} deg"),
            ("anchor", g.anchor),
            ("samples", f"{len(self.plan.stance.t)} + {len(self.plan.flight.t)}"),
            ("cot_pmb", f"{self.cot_pmb:.4f}"),
            ("cot_joint", f"{self.cot_joint:.4f}"),
            ("min_grf_z", f"{self.min_grf_z:.1f} N"),
        ]

    def __repr__(self) -> str:
        return short_repr("PlannedGait", self._rows())

    def _repr_html_(self) -> str:
        return html_table("PlannedGait", self._rows())


def plan_gait(
    gait: GaitParams | None = None,
    sampling: Sampling | None = None,
    *,
    robot: Robot | None = None,
    template: Template | None = None,
) -> PlannedGait:
    """Plan a step and solve its inverse dynamics (the muscle-independent half).

    ``robot``: the model (default: the shipped biped5); ``template``: a solved template of
    ``gait.template`` to reuse (default: solved here).
    """
    robot = robot_or_shipped(robot)
    check_type("gait", gait, GaitParams)
    check_type("sampling", sampling, Sampling)
    sampling = sampling or Sampling()
    plan = plan_step(robot, gait, sampling, template)
    return PlannedGait.from_dynamics(plan, step_dynamics(robot, plan), sampling.pmb_count)
