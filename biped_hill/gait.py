"""One gait from parameters to cost of transport: :func:`run_gait` and :class:`GaitResult`.

The expensive half (template, plan, Pinocchio dynamics) depends only on the gait
parameters; the muscle layer (geometry, Hill model, energetics) is cheap. :func:`plan_gait`
and :func:`muscle_layer` expose the two halves so that sweeps and optimizers can reuse a
plan across many geometries and muscle parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dynamics import StepDynamics, step_dynamics
from .energetics import (
    UNPHYSICAL_REASON,
    Summary,
    cost_of_transport,
    friction_ratio,
    grf_negative,
    infeasibility,
    joint_work,
    moment_arm_fails,
    muscle_work,
    signed_peak,
    unphysical,
)
from .model import Robot, load_robot
from .muscle import Contractile, GeometryBatch, MuscleForces, hill_contractile, muscle_forces, slack_lengths
from .params import GaitParams, Geometry, HillParams, Sampling, check_type
from .plan import Plan, plan_step
from .template import Template


@dataclass(frozen=True)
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
    def from_dynamics(cls, plan: Plan, dynamics: StepDynamics) -> PlannedGait:
        """The muscle-independent summary of a solved plan."""
        work = sum(
            float(joint_work(tr.t, inv.tau, tr.v).sum())
            for tr, inv in ((plan.stance, dynamics.stance), (plan.flight, dynamics.flight))
        )
        return cls(plan, dynamics, plan.template.cot(), work)

    @property
    def weight(self) -> float:
        """M g, N."""
        return float(self.plan.template.mass * self.plan.params.template.g)

    @property
    def cot_joint(self) -> float:
        return self.work_joint / (self.weight * self.plan.template.step_length)

    @property
    def min_grf_z(self) -> float:
        return float(np.min(self.dynamics.grf[:, 1]))

    @property
    def max_friction_ratio(self) -> float:
        return float(np.max(friction_ratio(self.dynamics.grf, self.weight)))

    @property
    def max_flight_base_residual(self) -> float:
        return float(np.max(np.abs(self.dynamics.flight.base_residual)))

    @property
    def lifts_off(self) -> bool:
        """The stance vertical ground reaction goes negative (the gait is then infeasible)."""
        return bool(np.any(grf_negative(self.dynamics.grf[:, 1])))


@dataclass(frozen=True)
class PhaseMuscles:
    """Muscle quantities along one phase (arrays of shape (n, 4), muscles 1..4)."""

    forces: MuscleForces
    contractile: Contractile


@dataclass(frozen=True)
class GaitResult:
    """Everything computed for one gait.

    Attributes
    ----------
    gait, geometry, hill, sampling : the parameters used.
    plan : Plan
        ``plan.stance`` / ``plan.flight``: t (n,), q, v, a, j (n, 6).
    dynamics : StepDynamics
        Joint torques (n, 4), ground reaction (n_stance, 2) and their rates.
    stance, flight : PhaseMuscles
        Tensions T, dT/dt, x_m, dx_m/dt, moment arms; x_a, dx_a/dt, F_h.
    x_b0 : ndarray, shape (4,)
        Tendon slack lengths used, m.
    summary : Summary
    """

    gait: GaitParams
    geometry: Geometry
    hill: HillParams
    sampling: Sampling
    plan: Plan
    dynamics: StepDynamics
    stance: PhaseMuscles
    flight: PhaseMuscles
    x_b0: np.ndarray
    summary: Summary

    @property
    def template(self) -> Template:
        return self.plan.template


def plan_gait(
    robot: Robot, gait: GaitParams | None = None, sampling: Sampling | None = None, template: Template | None = None
) -> PlannedGait:
    """Plan a step and solve its inverse dynamics (the muscle-independent half)."""
    check_type("robot", robot, Robot, optional=False)
    check_type("gait", gait, GaitParams)
    check_type("sampling", sampling, Sampling)
    sampling = sampling or Sampling()
    plan = plan_step(robot, gait, sampling, template)
    return PlannedGait.from_dynamics(plan, step_dynamics(robot, plan))


def phase_forces(robot: Robot, planned: PlannedGait, geometry) -> list[MuscleForces]:
    """Muscle-end forces of the stance and the flight (a GeometryBatch adds a leading axis)."""
    plan, dyn = planned.plan, planned.dynamics
    return [
        muscle_forces(robot, geometry, tr, inv.tau, inv.dtau)
        for tr, inv in ((plan.stance, dyn.stance), (plan.flight, dyn.flight))
    ]


def hill_phases(forces: list[MuscleForces], hill, slack_offset=None) -> tuple[tuple, np.ndarray]:
    """Hill quantities per phase and the slack lengths (a HillBatch adds a leading axis).

    One phase at a time: the Hill quantities and the work integrals are per phase, so a jump
    of T at take-off carries no work; x_b0 belongs to the first instant of the step
    (``slack_offset`` is added to it).
    """
    x_b0 = slack_lengths(forces[0], hill)
    if slack_offset is not None:
        x_b0 = x_b0 + slack_offset
    return tuple(PhaseMuscles(f, hill_contractile(f, hill, x_b0)) for f in forces), x_b0


def muscle_works(planned: PlannedGait, phases) -> tuple[np.ndarray, np.ndarray]:
    """Muscle-end and contractile absolute work over the step, summed over muscles, J."""
    work_f = work_fh = 0.0
    for tr, pm in zip((planned.plan.stance, planned.plan.flight), phases, strict=True):
        work_f = work_f + muscle_work(tr.t, pm.forces.tension, pm.forces.kinematics.dx_m).sum(axis=-1)
        work_fh = work_fh + muscle_work(tr.t, pm.contractile.f_h, pm.contractile.dx_a).sum(axis=-1)
    return work_f, work_fh


@dataclass(frozen=True)
class GeometryScores:
    """Scores of one planned gait for many geometries (one muscle parameter set).

    Attributes
    ----------
    geometries : GeometryBatch, size G
    hill : HillParams
    f_max, cot_f, cot_fh : ndarray, shape (G,)
    peak_tension, peak_fh : ndarray, shape (G, 4)
        Signed values of largest magnitude, N.
    moment_arm_fails : ndarray of bool, shape (G, 4)
        Muscles whose moment arm changes sign or vanishes.
    feasible : ndarray of bool, shape (G,)
    unphysical : ndarray of bool, shape (G,)
        A result is not finite or a tendon slack length exceeds SLACK_MAX (see energetics).
    """

    geometries: GeometryBatch
    hill: HillParams
    f_max: np.ndarray
    cot_f: np.ndarray
    cot_fh: np.ndarray
    peak_tension: np.ndarray
    peak_fh: np.ndarray
    moment_arm_fails: np.ndarray
    feasible: np.ndarray
    unphysical: np.ndarray | None = None


def score_geometries(
    robot: Robot, planned: PlannedGait, geometries: GeometryBatch, hill: HillParams | None = None, chunk: int = 128
) -> GeometryScores:
    """The muscle layer of :func:`muscle_layer`, vectorized over many geometries.

    Equal to calling :func:`muscle_layer` once per geometry (the tests hold it to that), at
    a fraction of the cost; memory is bounded by processing ``chunk`` geometries at a time.
    """
    hill = hill or HillParams()
    plan = planned.plan
    scale = robot.mass * plan.params.template.g * plan.template.step_length
    grf_ok = not planned.lifts_off
    parts = []
    for start in range(0, len(geometries), chunk):
        batch = geometries[start : start + chunk]
        (st, fl), x_b0 = hill_phases(phase_forces(robot, planned, batch), hill)
        work_f, work_fh = muscle_works(planned, (st, fl))
        peak = signed_peak(st.forces.tension, fl.forces.tension)
        fails = moment_arm_fails(
            np.concatenate([st.forces.kinematics.moment_arm, fl.forces.kinematics.moment_arm], axis=-2)
        )
        parts.append(
            (
                np.max(np.abs(peak), axis=-1),
                work_f / scale,
                work_fh / scale,
                peak,
                signed_peak(st.contractile.f_h, fl.contractile.f_h),
                fails,
                unphysical(x_b0, np.max(np.abs(peak), axis=-1), work_f, work_fh),
            )
        )
    f_max, cot_f, cot_fh, peak_t, peak_fh, fails, bad = (np.concatenate(x) for x in zip(*parts, strict=True))
    return GeometryScores(
        geometries, hill, f_max, cot_f, cot_fh, peak_t, peak_fh, fails, ~np.any(fails, axis=-1) & grf_ok & ~bad, bad
    )


def muscle_layer(
    robot: Robot,
    planned: PlannedGait,
    geometry: Geometry | None = None,
    hill: HillParams | None = None,
    sampling: Sampling | None = None,
) -> GaitResult:
    """Muscle geometry, Hill model, energetics and feasibility on a planned gait."""
    check_type("robot", robot, Robot, optional=False)
    check_type("planned", planned, PlannedGait, optional=False)
    check_type("geometry", geometry, Geometry)
    check_type("hill", hill, HillParams)
    check_type("sampling", sampling, Sampling)
    geometry = geometry or Geometry()
    hill = hill or HillParams()
    sampling = sampling or Sampling()
    plan, dyn = planned.plan, planned.dynamics
    tpl = plan.template
    g = plan.params.template.g
    (st, fl), x_b0 = hill_phases(phase_forces(robot, planned, geometry), hill)
    work_f, work_fh = (float(w) for w in muscle_works(planned, (st, fl)))
    work_joint = planned.work_joint

    grf = dyn.grf
    t_all = np.concatenate([plan.stance.t, plan.flight.t])
    arms = np.concatenate([st.forces.kinematics.moment_arm, fl.forces.kinematics.moment_arm])
    reasons = infeasibility(t_all, arms, plan.stance.t, grf[:, 1])
    res = plan.residuals
    cot = lambda w: cost_of_transport(w, robot.mass, g, tpl.step_length)  # noqa: E731
    tension_peak = signed_peak(st.forces.tension, fl.forces.tension)
    if unphysical(x_b0, np.max(np.abs(tension_peak)), work_f, work_fh):
        reasons.append(UNPHYSICAL_REASON)
    summary = Summary(
        cot_pmb=planned.cot_pmb,
        cot_f=cot(work_f),
        cot_fh=cot(work_fh),
        cot_joint=planned.cot_joint,
        work_f=work_f,
        work_fh=work_fh,
        work_joint=work_joint,
        f_max=float(np.max(np.abs(tension_peak))),
        peak_tension=tuple(float(x) for x in tension_peak),
        peak_fh=tuple(float(x) for x in signed_peak(st.contractile.f_h, fl.contractile.f_h)),
        t_stance=tpl.t_stance,
        t_flight=tpl.t_flight,
        step_length=tpl.step_length,
        min_swing_toe_height=res.min_swing_toe_height,
        min_swing_toe_height_time=res.min_swing_toe_height_time,
        min_flight_toe1_height=res.min_flight_toe1_height,
        min_grf_z=planned.min_grf_z,
        max_friction_ratio=planned.max_friction_ratio,
        takeoff_grf=tuple(float(x) for x in grf[-1]),
        touchdown_grf=tuple(float(x) for x in grf[0]),
        touchdown_hip_error=tuple(float(x) for x in res.touchdown_hip_error),
        touchdown_toe_error=tuple(float(x) for x in res.touchdown_toe_error),
        touchdown_impulse=tuple(float(x) for x in plan.touchdown_impulse),
        impact_energy_loss=float(plan.impact_energy_loss),
        max_flight_base_residual=planned.max_flight_base_residual,
        feasible=not reasons,
        infeasible_reasons=tuple(reasons),
    )
    return GaitResult(plan.params, geometry, hill, sampling, plan, dyn, st, fl, x_b0, summary)


def run_gait(
    gait: GaitParams | None = None,
    geometry: Geometry | None = None,
    hill: HillParams | None = None,
    sampling: Sampling | None = None,
    robot: Robot | None = None,
) -> GaitResult:
    """Plan, solve and score one running gait.

    Parameters
    ----------
    gait : GaitParams, optional
        Swing-knee flexion and template (defaults: the paper's optimum, 84 deg).
    geometry : Geometry, optional
        Bone extensions (default: L_ex 0.15 m, 175 deg, 155 deg).
    hill : HillParams, optional
        Muscle parameters (default: the paper's Table 1).
    sampling : Sampling, optional
        Samples per phase and ODE tolerance.
    robot : Robot, optional
        A loaded model (default: the shipped biped5); pass one to reuse its Data.

    Returns
    -------
    GaitResult
    """
    for name, value, cls in (
        ("gait", gait, GaitParams),
        ("geometry", geometry, Geometry),
        ("hill", hill, HillParams),
        ("sampling", sampling, Sampling),
        ("robot", robot, Robot),
    ):  # before any work
        check_type(name, value, cls)
    robot = robot or load_robot()
    sampling = sampling or Sampling()
    return muscle_layer(robot, plan_gait(robot, gait, sampling), geometry, hill, sampling)
