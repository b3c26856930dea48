"""One gait from parameters to cost of transport: :func:`run_gait` and :class:`GaitResult`.

The expensive half (template, plan, Pinocchio dynamics) depends only on the gait
parameters; the muscle layer (geometry, Hill model, energetics) is cheap. :func:`plan_gait`
and :func:`muscle_layer` expose the two halves so that sweeps and optimizers can reuse a
plan across many geometries and muscle parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .display import html_table, short_repr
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
    moment_arm_matrix_fails,
    muscle_work,
    signed_peak,
    strain_exceeds,
    strain_reasons,
    strict_plan_reasons,
    unphysical,
)
from .jsonio import to_jsonable
from .model import Robot, load_robot
from .muscle import (
    Contractile,
    GeometryBatch,
    MuscleForces,
    hill_contractile,
    muscle_forces,
    slack_lengths,
    tendon_strain,
)
from .params import N_MUSCLES, PMB_SAMPLES, FeasibilityRules, GaitParams, Geometry, HillParams, Sampling, check_type
from .plan import Plan, plan_step
from .quadrature import trapezoid_weights
from .template import Template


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
        return self.cot(self.work_joint)

    @property
    def min_grf_z(self) -> float:
        return float(np.min(self.dynamics.grf[:, 1]))

    @property
    def max_friction_ratio(self) -> float:
        return float(np.max(friction_ratio(self.dynamics.grf, self.weight)))

    @property
    def max_flight_base_residual(self) -> float:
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


@dataclass(frozen=True)
class PhaseMuscles:
    """Muscle quantities along one phase (arrays of shape (n, 4), muscles 1..4)."""

    forces: MuscleForces
    contractile: Contractile


@dataclass(frozen=True, repr=False)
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
    rules : FeasibilityRules
        The feasibility rules the verdict used.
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
    rules: FeasibilityRules = field(default_factory=FeasibilityRules)

    @property
    def template(self) -> Template:
        return self.plan.template

    def _rows(self) -> list[tuple[str, str]]:
        s, g = self.summary, self.geometry
        rows = [
            ("theta_knee", f"{math.degrees(self.gait.theta_knee):g} deg"),
            ("anchor", self.gait.anchor),
            (
                "geometry",
                f"L_ex {g.l_ex:g} m, theta_ex_knee {math.degrees(g.theta_ex_knee):g} deg, "
                f"theta_ex_hip {math.degrees(g.theta_ex_hip):g} deg",
            ),
            ("cot_f", f"{s.cot_f:.4f}"),
            ("cot_fh", f"{s.cot_fh:.4f}"),
            ("f_max", f"{s.f_max:.0f} N"),
            ("feasible", str(s.feasible)),
        ]
        return rows

    def __repr__(self) -> str:
        """Parameters and headline numbers only (the trajectories are in the attributes)."""
        return short_repr("GaitResult", self._rows())

    def to_dict(self) -> dict:
        """The summary, the plan's anchor and clearance, the rules, the inputs (angles in degrees, as
        on the command line) and the slack lengths used, as plain JSON types
        (:func:`~biped_hill.jsonio.to_jsonable`); ``biped-hill gait --json`` prints it."""
        out = to_jsonable(self.summary)
        out["anchor"] = self.gait.anchor
        out["clearance"] = self.gait.clearance
        out["rules"] = to_jsonable(self.rules)
        out["inputs"] = {
            "theta_knee_deg": math.degrees(self.gait.theta_knee),
            "l_ex": self.geometry.l_ex,
            "theta_ex_knee_deg": math.degrees(self.geometry.theta_ex_knee),
            "theta_ex_hip_deg": math.degrees(self.geometry.theta_ex_hip),
            **{k: v for k, v in to_jsonable(self.hill).items() if k != "x_b0"},
            "samples": self.sampling.samples,
            "pmb_samples": self.sampling.pmb_count,
        }
        out["x_b0"] = [float(x) for x in self.x_b0]  # the series-element offsets used (given or from T(0))
        return to_jsonable(out)

    def _repr_html_(self) -> str:
        return html_table("GaitResult", self._rows())


def plan_gait(
    robot: Robot, gait: GaitParams | None = None, sampling: Sampling | None = None, template: Template | None = None
) -> PlannedGait:
    """Plan a step and solve its inverse dynamics (the muscle-independent half)."""
    check_type("robot", robot, Robot, optional=False)
    check_type("gait", gait, GaitParams)
    check_type("sampling", sampling, Sampling)
    sampling = sampling or Sampling()
    plan = plan_step(robot, gait, sampling, template)
    return PlannedGait.from_dynamics(plan, step_dynamics(robot, plan), sampling.pmb_count)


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
    strain_fails : ndarray of bool, shape (G, 4)
        Muscles whose tendon strain exceeds the strict limit (all False without strict rules).
    unphysical : ndarray of bool, shape (G,)
        A result is not finite or a tendon slack length exceeds SLACK_MAX (see energetics).
    sharing_fails : ndarray of bool, shape (G,), or None
        For an arrangement (:func:`score_arrangement`, where the muscle axes have m entries): no
        admissible tensions produce the torques at some sample.
    slack_fails : ndarray of bool, shape (G, m), or None
        For an arrangement: muscles whose tendon slack length is not positive.
    fh_push_fraction : ndarray, shape (G, m), or None
        For an arrangement: :func:`push_fraction` (reported, not a rule of the verdict).

    :func:`arrangement_scores` gives the same scores for the leading axes of its phases (a
    HillBatch's P sets instead of G geometries: ``geometries`` None there, fields without the
    batch's axis broadcast).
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
    strain_fails: np.ndarray | None = None
    unphysical: np.ndarray | None = None
    sharing_fails: np.ndarray | None = None
    slack_fails: np.ndarray | None = None
    fh_push_fraction: np.ndarray | None = None


def score_geometries(
    robot: Robot,
    planned: PlannedGait,
    geometries: GeometryBatch,
    hill: HillParams | None = None,
    chunk: int = 128,
    rules: FeasibilityRules | None = None,
) -> GeometryScores:
    """The muscle layer of :func:`muscle_layer`, vectorized over many geometries.

    Equal to calling :func:`muscle_layer` once per geometry (the tests hold it to that), at
    a fraction of the cost; memory is bounded by processing ``chunk`` geometries at a time.
    ``rules`` (default: the paper's) decides ``feasible``.
    """
    hill = hill or HillParams()
    rules = rules or FeasibilityRules()
    plan_ok = not planned.lifts_off and not planned.strict_reasons(rules)
    parts = []
    for start in range(0, len(geometries), chunk):
        batch = geometries[start : start + chunk]
        with np.errstate(invalid="ignore"):  # a vanishing moment arm: infinite tension, reported as unphysical
            (st, fl), x_b0 = hill_phases(phase_forces(robot, planned, batch), hill)
            sc = _StepScores(planned, (st, fl), x_b0)
        work_f, work_fh, peak = sc.work_f, sc.work_fh, sc.peak_tension
        fails = moment_arm_fails(sc.moment_arms)
        strained = strain_exceeds(rules, sc.strain()) if rules.strict else np.zeros_like(fails)
        parts.append(
            (
                np.max(np.abs(peak), axis=-1),
                planned.cot(work_f),
                planned.cot(work_fh),
                peak,
                sc.peak_fh,
                fails,
                strained,
                unphysical(x_b0, np.max(np.abs(peak), axis=-1), work_f, work_fh),
            )
        )
    f_max, cot_f, cot_fh, peak_t, peak_fh, fails, strained, bad = (np.concatenate(x) for x in zip(*parts, strict=True))
    feasible = ~np.any(fails, axis=-1) & ~np.any(strained, axis=-1) & plan_ok & ~bad
    return GeometryScores(
        geometries, hill, f_max, cot_f, cot_fh, peak_t, peak_fh, fails, feasible, strain_fails=strained, unphysical=bad
    )


def _step_strain(stance: PhaseMuscles, flight: PhaseMuscles, x_b0: np.ndarray) -> np.ndarray:
    """Tendon strain over the step (stance then flight samples), shape (..., 2 n, 4)."""
    return np.concatenate(
        [tendon_strain(pm.forces.kinematics.x_m, pm.contractile.x_a, x_b0) for pm in (stance, flight)], axis=-2
    )


class _StepScores:
    """What every score of a muscle layer takes from its two phases (the paper's four muscles or an
    arrangement, one geometry or a leading geometry axis): the work integrals, each muscle's signed
    peak tension and F_h, the moment arms over the step and (computed when asked) the tendon strain."""

    def __init__(self, planned: PlannedGait, phases, x_b0: np.ndarray):
        st, fl = self.phases = phases
        self.x_b0 = x_b0
        self.work_f, self.work_fh = muscle_works(planned, phases)
        self.peak_tension = signed_peak(st.forces.tension, fl.forces.tension)
        self.peak_fh = signed_peak(st.contractile.f_h, fl.contractile.f_h)
        arm = st.forces.kinematics.moment_arm  # (..., n, m) per muscle, or (..., n, m, 4) matrices
        axis = -2 - (arm.ndim - st.forces.tension.ndim)
        self.moment_arms = np.concatenate([arm, fl.forces.kinematics.moment_arm], axis=axis)

    def strain(self) -> np.ndarray:
        return _step_strain(*self.phases, self.x_b0)


def muscle_layer(
    robot: Robot,
    planned: PlannedGait,
    geometry: Geometry | None = None,
    hill: HillParams | None = None,
    sampling: Sampling | None = None,
    rules: FeasibilityRules | None = None,
) -> GaitResult:
    """Muscle geometry, Hill model, energetics and feasibility on a planned gait.

    ``rules`` (default: the paper's two rules) decides the feasibility verdict and its reasons.
    """
    rules = rules or FeasibilityRules()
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
    (st, fl), x_b0 = hill_phases(phase_forces(robot, planned, geometry), hill)
    sc = _StepScores(planned, (st, fl), x_b0)
    work_f, work_fh = float(sc.work_f), float(sc.work_fh)
    work_joint = planned.work_joint

    grf = dyn.grf
    t_all = np.concatenate([plan.stance.t, plan.flight.t])
    reasons = infeasibility(t_all, sc.moment_arms, plan.stance.t, grf[:, 1])
    reasons += planned.strict_reasons(rules)
    reasons += strain_reasons(rules, sc.strain(), t_all) if rules.strict else []
    res = plan.residuals
    tension_peak = sc.peak_tension
    if unphysical(x_b0, np.max(np.abs(tension_peak)), work_f, work_fh):
        reasons.append(UNPHYSICAL_REASON)
    summary = Summary(
        cot_pmb=planned.cot_pmb,
        cot_f=planned.cot(work_f),
        cot_fh=planned.cot(work_fh),
        cot_joint=planned.cot_joint,
        work_f=work_f,
        work_fh=work_fh,
        work_joint=work_joint,
        f_max=float(np.max(np.abs(tension_peak))),
        peak_tension=tuple(float(x) for x in tension_peak),
        peak_fh=tuple(float(x) for x in sc.peak_fh),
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
        min_stance_swing_toe_height=float(np.min(res.swing_toe_heights[: len(plan.stance.t)])),
    )
    return GaitResult(plan.params, geometry, hill, sampling, plan, dyn, st, fl, x_b0, summary, rules)


def run_gait(
    gait: GaitParams | None = None,
    geometry: Geometry | None = None,
    hill: HillParams | None = None,
    sampling: Sampling | None = None,
    robot: Robot | None = None,
    rules: FeasibilityRules | None = None,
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
    rules : FeasibilityRules, optional
        Which rules make the gait infeasible (default: the paper's two).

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
    (hill or HillParams()).arrays(N_MUSCLES)  # per-muscle values for the paper's four muscles, before planning
    return muscle_layer(robot, plan_gait(robot, gait, sampling), geometry, hill, sampling, rules)


# ---------------------------------------------------------------------------- any muscle arrangement
@dataclass(frozen=True)
class ArrangementSummary:
    """The scalar results of one gait under a muscle arrangement and a sharing rule.

    Attributes
    ----------
    cot_f, cot_fh, cot_joint : float
        Muscle-end, contractile-element and joint-level costs of transport.
    work_f, work_fh : float
        J.
    f_max : float
        max over muscles and time of |T|, N.
    peak_tension, peak_fh : tuple of m float
        Each muscle's signed T and F_h of largest magnitude, N.
    peak_strain : tuple of m float
        Each tendon's largest strain (x_m - x_a - x_b0) / x_b0 over the step.
    fh_push_fraction : tuple of m float
        For a tension-only muscle, the fraction of the step's time in which its contractile element
        would have to push (tension-signed F_h < 0); 0 for push-pull muscles.
    sharing_feasible : bool
        The sharing rule found tensions within every muscle's limits at every sample.
    feasible : bool
    infeasible_reasons : tuple of str
    """

    cot_f: float
    cot_fh: float
    cot_joint: float
    work_f: float
    work_fh: float
    f_max: float
    peak_tension: tuple
    peak_fh: tuple
    peak_strain: tuple
    fh_push_fraction: tuple
    sharing_feasible: bool
    feasible: bool
    infeasible_reasons: tuple


@dataclass(frozen=True)
class ArrangementResult:
    """One gait's muscle layer under an arrangement (m muscles).

    Attributes
    ----------
    arrangement : Arrangement
    sharing : str
    hill : HillParams
    planned : PlannedGait
    stance, flight : PhaseMuscles
        ``forces.kinematics`` is a :class:`~biped_hill.actuation.PathKinematics` (moment arms
        (n, m, 4)); tensions and Hill quantities (n, m).
    shares : tuple of 2 Sharing
        The sharing of the stance and the flight.
    x_b0 : ndarray (m,)
    summary : ArrangementSummary
    """

    arrangement: object
    sharing: str
    hill: HillParams
    planned: PlannedGait
    stance: PhaseMuscles
    flight: PhaseMuscles
    shares: tuple
    x_b0: np.ndarray
    summary: ArrangementSummary

    @property
    def plan(self) -> Plan:
        return self.planned.plan

    @property
    def dynamics(self) -> StepDynamics:
        return self.planned.dynamics

    def to_dict(self) -> dict:
        """The summary, the arrangement's name, sharing rule and muscles (names, tension-only), the
        slack lengths, the Hill convention and the plan's anchor and clearance, as plain JSON types
        (:func:`~biped_hill.jsonio.to_jsonable`); ``biped-hill gait --arrangement NAME --json`` prints it."""
        out = to_jsonable(self.summary)
        out["arrangement"] = self.arrangement.name
        out["sharing"] = self.sharing
        out["muscles"] = list(self.arrangement.names)
        out["tension_only"] = [bool(x) for x in self.arrangement.tension_only]
        out["x_b0"] = [float(x) for x in self.x_b0]
        out["hill_convention"] = self.hill.convention
        out["anchor"] = self.plan.params.anchor
        out["clearance"] = self.plan.params.clearance
        return to_jsonable(out)


def arrangement_forces(robot: Robot, planned: PlannedGait, arr, sharing: str) -> tuple[list, tuple]:
    """The muscle-end half of an arrangement's two phases, independent of the Hill parameters: path
    kinematics and tensions by the sharing rule (an Arrangement of one geometry or a batch).

    Returns
    -------
    forces : list of 2 MuscleForces (stance, flight)
    shares : tuple of 2 Sharing
    """
    from .actuation import path_kinematics, share_forces

    plan, dyn = planned.plan, planned.dynamics
    forces, shares = [], []
    for tr, inv in ((plan.stance, dyn.stance), (plan.flight, dyn.flight)):
        kin = path_kinematics(robot, arr, tr.q, tr.v, tr.a)
        share = share_forces(kin, inv.tau, inv.dtau, arr.tension_only, sharing)
        forces.append(MuscleForces(kin, share.tension, share.dtension))
        shares.append(share)
    return forces, tuple(shares)


def _arrangement_phases(robot: Robot, planned: PlannedGait, arr, hill: HillParams, sharing: str):
    """Both phases of an arrangement (Arrangement of one geometry or a batch): path kinematics,
    tensions by the sharing rule, the Hill model. Returns ((stance, flight) PhaseMuscles, the two
    Sharing results, x_b0)."""
    forces, shares = arrangement_forces(robot, planned, arr, sharing)
    phases, x_b0 = hill_phases(forces, hill)
    return phases, shares, x_b0


def push_fraction(planned: PlannedGait, phases, hill, tension_only) -> np.ndarray:
    """Per muscle, the fraction of the step's time in which a tension-only muscle's contractile
    element would have to push (tension-signed F_h < 0), (..., m); 0 for push-pull muscles."""
    plan = planned.plan
    pulling = hill.force_sign * np.concatenate([pm.contractile.f_h for pm in phases], axis=-2)  # tension-signed
    weights = np.concatenate([trapezoid_weights(plan.stance.t), trapezoid_weights(plan.flight.t)])
    return np.where(tension_only, np.einsum("n,...nm->...m", weights, pulling < 0.0) / weights.sum(), 0.0)


def arrangement_layer(
    robot: Robot,
    planned: PlannedGait,
    name: str = "single",
    geometry: Geometry | None = None,
    hill: HillParams | None = None,
    sharing: str = "min-tension2",
    sites=None,
    rules: FeasibilityRules | None = None,
) -> ArrangementResult:
    """The muscle layer of a planned gait for any arrangement of :mod:`biped_hill.actuation`.

    Tensions come from the sharing rule (tau = -R^T T), then the Hill model per muscle (one law,
    :func:`~biped_hill.muscle.hill_contractile`) and the work integrals. The "single"
    arrangement gives the numbers of :func:`muscle_layer`. Infeasible: a moment arm that changes
    sign on a joint the muscle spans, samples where no admissible tensions make the torques, a
    lifting toe, a slack length that is not positive, and under strict ``rules`` the plan's strict
    rules and the tendon strain limit.
    """
    from .actuation import arrangement

    rules = rules or FeasibilityRules()
    geometry = geometry or Geometry()
    hill = hill or HillParams()
    arr = arrangement(name, robot, geometry, sites)
    plan = planned.plan
    (st, fl), shares, x_b0 = _arrangement_phases(robot, planned, arr, hill, sharing)
    sc = _StepScores(planned, (st, fl), x_b0)
    work_f, work_fh = float(sc.work_f), float(sc.work_fh)
    t_all = np.concatenate([plan.stance.t, plan.flight.t])
    arms = sc.moment_arms  # (n, m, 4)
    reasons = []
    for i, j in np.argwhere(moment_arm_matrix_fails(arms)):
        k = int(np.argmin(np.abs(arms[:, i, j])))
        reasons.append(
            f"muscle {arr.names[i]}: moment arm on {('hip_1', 'knee_1', 'hip_2', 'knee_2')[j]} changes sign or "
            f"vanishes (|dx_m/dq| = {abs(arms[k, i, j]):.3g} m/rad at t = {t_all[k]:.4f} s)"
        )
    ok = np.concatenate([s.feasible for s in shares])
    if not ok.all():
        k = int(np.argmin(ok))
        reasons.append(
            f"{sharing}: no tensions within the muscles' limits produce the torques at {int((~ok).sum())} samples "
            f"(first at t = {t_all[k]:.4f} s)"
        )
    if planned.lifts_off:
        reasons.append("stance vertical ground reaction negative: the toe would lift off")
    x_a0 = hill.arrays(len(arr))["x_a0"]
    for i in np.nonzero(x_b0 <= 0.0)[0]:  # the Hill model has no tendon there: its numbers mean nothing
        reasons.append(
            f"muscle {arr.names[i]}: tendon slack length x_b0 = {x_b0[i]:.4g} m is not positive (the muscle is "
            f"{float(st.forces.kinematics.x_m[0, i]):.4g} m long at the start, x_a0 = {x_a0[i]:g} m): give this "
            "muscle a shorter x_a0 or its own x_b0"
        )
    reasons += planned.strict_reasons(rules)
    strain = sc.strain()
    for i in np.nonzero(strain_exceeds(rules, strain) & (x_b0 > 0.0))[0]:
        k = int(np.argmax(strain[:, i]))
        reasons.append(
            f"muscle {arr.names[i]}: tendon strain {strain[k, i]:.4g} > {rules.max_strain:g} (at t = {t_all[k]:.4f} s)"
        )
    peak = sc.peak_tension
    f_max = float(np.nanmax(np.abs(peak)))
    if unphysical(x_b0, f_max, work_f, work_fh):
        reasons.append(UNPHYSICAL_REASON)
    push = push_fraction(planned, (st, fl), hill, arr.tension_only)
    summary = ArrangementSummary(
        cot_f=planned.cot(work_f),
        cot_fh=planned.cot(work_fh),
        cot_joint=planned.cot_joint,
        work_f=work_f,
        work_fh=work_fh,
        f_max=f_max,
        peak_tension=tuple(float(x) for x in peak),
        peak_fh=tuple(float(x) for x in sc.peak_fh),
        peak_strain=tuple(float(x) for x in signed_peak(strain)),
        fh_push_fraction=tuple(float(x) for x in push),
        sharing_feasible=bool(ok.all()),
        feasible=not reasons,
        infeasible_reasons=tuple(reasons),
    )
    return ArrangementResult(arr, sharing, hill, planned, st, fl, shares, x_b0, summary)


def arrangement_scores(
    planned: PlannedGait, phases, shares, x_b0, hill, tension_only, rules: FeasibilityRules
) -> GeometryScores:
    """Costs and the feasibility verdict of :func:`arrangement_layer`, vectorized over the phases'
    leading axes (``phases``, ``shares``, ``x_b0`` as :func:`_arrangement_phases` returns them,
    for ``hill`` and the arrangement's ``tension_only`` (m,) bool)."""
    plan_ok = not planned.lifts_off and not planned.strict_reasons(rules)
    sc = _StepScores(planned, phases, x_b0)
    work_f, work_fh, peak = sc.work_f, sc.work_fh, sc.peak_tension
    fails = np.any(moment_arm_matrix_fails(sc.moment_arms), axis=-1)
    strained = strain_exceeds(rules, sc.strain()) & (x_b0 > 0.0)
    f_max = np.nanmax(np.abs(peak), axis=-1)
    bad = unphysical(x_b0, f_max, work_f, work_fh)
    unshared = ~(np.all(shares[0].feasible, axis=-1) & np.all(shares[1].feasible, axis=-1))
    slack = x_b0 <= 0.0
    feasible = ~np.any(fails | strained | slack, axis=-1) & plan_ok & ~bad & ~unshared
    push = push_fraction(planned, phases, hill, tension_only)
    return GeometryScores(
        None,
        hill,
        f_max,
        planned.cot(work_f),
        planned.cot(work_fh),
        peak,
        sc.peak_fh,
        fails,
        feasible,
        strained,
        bad,
        unshared,
        slack,
        push,
    )


def score_arrangement(
    robot: Robot,
    planned: PlannedGait,
    geometries: GeometryBatch,
    hill: HillParams | None = None,
    name: str = "single",
    sharing: str = "min-tension2",
    rules: FeasibilityRules | None = None,
    chunk: int = 32,
) -> GeometryScores:
    """:func:`arrangement_layer`'s scores vectorized over many geometries (m muscles).

    Equal to calling :func:`arrangement_layer` once per geometry (the tests hold it to that).
    ``moment_arm_fails`` and ``strain_fails`` are (G, m); ``sharing_fails`` (G,) marks geometries
    where the sharing rule found no admissible tensions at some sample.
    """
    from .actuation import arrangement, distinct_sites

    hill = hill or HillParams()
    rules = rules or FeasibilityRules()
    # geometries whose sites coincide (the antagonist and bi-articular sites depend on L_ex only)
    # share one computation: the scores of the distinct site sets, then spread to every geometry
    arr, where = distinct_sites(arrangement(name, robot, geometries))
    n_sets = int(where.max()) + 1
    parts = []
    for start in range(0, n_sets, chunk):
        sub = arr.take(np.arange(start, min(start + chunk, n_sets)))
        phases, shares, x_b0 = _arrangement_phases(robot, planned, sub, hill, sharing)
        parts.append(arrangement_scores(planned, phases, shares, x_b0, hill, sub.tension_only, rules))
    fields = [f for f in GeometryScores.__dataclass_fields__ if f not in ("geometries", "hill")]
    return GeometryScores(
        geometries, hill, **{f: np.concatenate([getattr(p, f) for p in parts])[where] for f in fields}
    )
