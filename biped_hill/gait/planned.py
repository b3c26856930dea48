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
from ..feasibility import friction_ratio, grf_negative, joint_limit_reasons, strict_plan_reasons
from ..model import Robot, robot_or_shipped
from ..params import PMB_SAMPLES, FeasibilityRules, GaitParams, Sampling, check_type
from ..pitch import torso_plan
from ..plan import Plan, plan_step
from ..posture import posture, posture_reasons
from ..template import Template
from ..torso import TorsoLoad, torso_load, torso_reasons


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
    limit_reasons : tuple of str
        The joints the plan moves outside the position limits of the robot's URDF
        (:func:`~biped_hill.feasibility.joint_limit_reasons`; a rule of every rule set).
    torso : TorsoLoad or None
        The torque the world exerts on the torso and the body's H_com (zero torque to round-off
        with a free torso); None when not computed (then the strict rules skip the torso's rule).
    """

    plan: Plan
    dynamics: StepDynamics
    cot_pmb: float
    work_joint: float
    limit_reasons: tuple = ()
    torso: TorsoLoad | None = None

    @classmethod
    def from_dynamics(
        cls,
        plan: Plan,
        dynamics: StepDynamics,
        pmb_samples: int = PMB_SAMPLES,
        limit_reasons=(),
        torso: TorsoLoad | None = None,
    ) -> PlannedGait:
        """The muscle-independent summary of a solved plan (COT_PMB from ``pmb_samples`` samples)."""
        work = sum(
            float(joint_work(tr.t, inv.tau, tr.v).sum())
            for tr, inv in ((plan.stance, dynamics.stance), (plan.flight, dynamics.flight))
        )
        return cls(plan, dynamics, plan.template.cot(pmb_samples), work, tuple(limit_reasons), torso)

    def plan_reasons(self, rules: FeasibilityRules) -> list[str]:
        """Every rule of the plan alone that fails: its joint limits, then the strict rules."""
        return list(self.limit_reasons) + self.strict_reasons(rules)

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
        """The strict rules that depend on the plan only (toes, impulse, friction; the torso's
        external torque, :func:`~biped_hill.torso.torso_reasons`; the stance knee's flexion,
        :func:`~biped_hill.posture.posture_reasons`). Empty under the paper's rules."""
        if not rules.strict:
            return []
        plan, res = self.plan, self.plan.residuals
        toes = strict_plan_reasons(
            rules,
            res.swing_toe_heights,
            np.concatenate([plan.stance.t, plan.flight.t]),
            res.flight_toe1_heights,
            plan.flight.t,
            plan.touchdown_impulse,
            friction_ratio(self.dynamics.grf, self.weight),
            plan.stance.t,
        )
        body = torso_reasons(rules, self.torso) if self.torso is not None else []
        return toes + body + posture_reasons(rules, posture(plan))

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
    plan = torso_plan(robot, plan_step(robot, gait, sampling, template))  # the torso held, or its pitch free
    dynamics = step_dynamics(robot, plan)
    return PlannedGait.from_dynamics(
        plan, dynamics, sampling.pmb_count, _limit_reasons(robot, plan), torso_load(robot, plan, dynamics)
    )


def _limit_reasons(robot: Robot, plan: Plan) -> list[str]:
    """The plan's joints outside the URDF's position limits (the model's 1-dof joints, in q order)."""
    model = robot.model
    joints = [j for j in range(1, model.njoints) if model.joints[j].nq == 1]
    cols = [model.joints[j].idx_q for j in joints]
    q = np.concatenate([plan.stance.q, plan.flight.q])[:, cols]
    t = np.concatenate([plan.stance.t, plan.flight.t])
    units = ["m" if model.joints[j].shortname().startswith("JointModelP") else "rad" for j in joints]
    return joint_limit_reasons(
        q,
        t,
        model.lowerPositionLimit[cols],
        model.upperPositionLimit[cols],
        [model.names[j] for j in joints],
        units,
    )
