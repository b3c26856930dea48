"""Inverse dynamics of a planned step through Pinocchio.

Stance: toe 1 pinned, ``M(q) a + h(q, v) = S^T tau + J_A^T lam``; the base rows give the
ground reaction ``lam`` and the joint rows the torques. Flight: the same model with no
contact; its base rows are the residual of the ballistic hip (zero to rounding).
Torque rates come from the plan's jerk and Pinocchio's RNEA derivatives (exact).
"""

from __future__ import annotations

from dataclasses import dataclass

from .contact import InverseDynamics, inverse_dynamics
from .display import compact_repr
from .model import N_BASE, Robot  # N_BASE: the configuration layout's, also importable from here
from .plan import Plan


@dataclass(frozen=True)
class StepDynamics:
    """Inverse dynamics of both phases.

    Attributes
    ----------
    stance : InverseDynamics
        ``tau`` (n, 4) joint torques in the order hip_1, knee_1, hip_2, knee_2, N m;
        ``force`` (n, 2) ground reaction on toe 1 (x, z), N; their rates ``dtau``, ``dforce``.
    flight : InverseDynamics
        ``tau`` (n, 4); ``base_residual`` (n, 2) the unbalanced base force, N.
    """

    __repr__ = compact_repr  # the shapes of the arrays, not their values

    stance: InverseDynamics
    flight: InverseDynamics

    @property
    def grf(self):
        """Ground reaction on the stance toe, shape (n_stance, 2), N."""
        return self.stance.force


def step_dynamics(robot: Robot, plan: Plan) -> StepDynamics:
    """Joint torques, their rates and the ground reaction along a plan (one reused Data)."""
    if plan.pitch is not None:
        return free_step_dynamics(plan)
    m, d = robot.model, robot.data
    s, f = plan.stance, plan.flight
    stance = inverse_dynamics(m, d, s.q, s.v, s.a, s.j, frame_id=robot.toe_ids[0], n_base=N_BASE)
    flight = inverse_dynamics(m, d, f.q, f.v, f.a, f.j, frame_id=None, n_base=N_BASE)
    return StepDynamics(stance, flight)


def free_step_dynamics(plan: Plan) -> StepDynamics:
    """The inverse dynamics of a plan with a free torso, in the free model (base x, z and pitch
    unactuated: ``base_residual`` has three columns, the pitch's last; the torques are the
    joints' relative ones)."""
    from .pitch import N_BASE_FREE

    free, pp = plan.pitch.free, plan.pitch
    m, d = free.model, free.data
    s, f = pp.stance, pp.flight
    stance = inverse_dynamics(m, d, s.q, s.v, s.a, s.j, frame_id=free.toe_ids[0], n_base=N_BASE_FREE)
    flight = inverse_dynamics(m, d, f.q, f.v, f.a, f.j, frame_id=None, n_base=N_BASE_FREE)
    return StepDynamics(stance, flight)
