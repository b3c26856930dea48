"""The muscle layer of a planned gait, for any arrangement: :func:`muscle_layer`, :func:`run_gait`
(plan and muscle layer in one call), :class:`GaitResult` with its :class:`Summary`, the
Hill-independent half (:func:`muscle_forces`), the vectorized scores (:func:`score_geometries`
over geometries, :func:`score_phases` over the leading axes of a phase, e.g. a HillBatch) and
:func:`push_fraction`.

One layer: path kinematics of the arrangement (:class:`~biped_hill.actuation.PathModel`),
tensions by its sharing rule (:func:`~biped_hill.actuation.share_forces`; the paper's four
muscles, arrangement ``single``, share exactly: T = -tau / R), the Hill model per muscle, the
work integrals and one feasibility verdict (:mod:`biped_hill.feasibility`). What is particular to
the paper's muscles (their numbers 1..4, their default rule, which checks apply) is data of the
arrangement, not a branch here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..costs import COST_MODELS, Costs, EnergyBudget, body_energies, energy_budget, tension_jumps
from ..display import compact_repr, html_table, short_repr
from ..dynamics import StepDynamics
from ..energetics import signed_peak
from ..errors import ParameterError
from ..feasibility import Verdict, reasons, verdict
from ..jsonio import to_jsonable
from ..model import Robot, robot_or_shipped
from ..muscle import GeometryBatch, MuscleForces, stride_jump
from ..params import FeasibilityRules, GaitParams, Geometry, HillParams, Sampling, check_type
from ..plan import Plan
from ..quadrature import trapezoid_weights
from ..template import Template
from ..units import degrees
from .planned import PlannedGait, plan_gait
from .scores import GeometryScores, PhaseMuscles, _StepScores, hill_phases, phase_costs, step_flows

ZERO_ARM = 1e-12  # a moment arm below this fraction of L_ex (m/rad) is zero: the extension lies along its link


@dataclass(frozen=True, kw_only=True)
class Summary:
    """The scalar results of one gait (SI units; times from the start of the step).

    Attributes
    ----------
    cot_pmb, cot_f, cot_fh, cot_joint : float
        Template, muscle-end, contractile-element and joint-level costs of transport.
    work_f, work_fh, work_joint : float
        The corresponding absolute works, J.
    f_max : float
        max over muscles and time of |T|, N.
    peak_tension, peak_fh : tuple of m float
        Each muscle's signed T and F_h of largest magnitude, N (tension positive).
    t_stance, t_flight, step_length : float
        s, s, m (template).
    min_swing_toe_height, min_swing_toe_height_time, min_flight_toe1_height : float
        m, s, m.
    min_grf_z : float
        Lowest vertical ground reaction in stance, N.
    max_friction_ratio : float
        max |GRF_x| / GRF_z over stance (inf if GRF_z <= 0 somewhere).
    takeoff_grf, touchdown_grf : tuple of 2 float
        Ground reaction (x, z) at the last and first stance sample, N.
    touchdown_hip_error, touchdown_toe_error : tuple of 2 float
        Flight end minus the next step's planned hip and toe, m.
    touchdown_impulse : tuple of 2 float
        Ground impulse the planned touch-down needs, N s.
    impact_energy_loss : float
        Kinetic energy lost at the planned touch-down, J.
    max_flight_base_residual : float
        Largest unbalanced base force in flight, N (zero for a ballistic hip).
    feasible : bool
    infeasible_reasons : tuple of str
        :func:`~biped_hill.feasibility.reasons` of the gait's verdict (long form).
    min_stance_swing_toe_height : float
        Lowest height of leg 2's toe in stance, m: the clearance bound (the whole-step
        minimum includes the flight, which ends with the toe on the ground at touch-down).
    peak_strain : tuple of m float
        Each tendon's largest strain (x_m - x_a - x_b0) / x_b0 over the step.
    peak_fibre_strain : tuple of m float
        Each contractile element's fibre strain (x_a - x_a0) / x_a0 of largest magnitude over the
        step, signed (:func:`~biped_hill.muscle.fibre_strain`).
    stride_x_a_jump : tuple of m float
        Per physical muscle, the jump of x_a at the step boundary of the two-step stride, m: its
        x_a at the start of the next step (in its mirrored role) minus its x_a at the end of this
        one (:func:`~biped_hill.muscle.stride_jump`; zero to round-off under ``slack="muscle"``
        wherever x_m and T are continuous at touch-down).
    fh_push_impulse : tuple of m float
        For a tension-only muscle, the impulse with which its contractile element would have to
        push, N s (:func:`push_impulse`; a strict rule beyond ``FeasibilityRules.max_push_impulse``);
        0 for push-pull muscles.
    tension_jump, tension_jump_time, tension_jump_work : tuple of m float
        Each muscle's largest tension jump between two samples within a phase (N, signed; 0: none),
        its time (s; NaN: none) and the absolute work of all its jumps without the damper (J):
        work that no COT counts (COT_Fh integrates the sampled powers, which never see a jump);
        with c1 > 0 a jump needs an impulsive contractile force and its work cannot be counted
        (:func:`~biped_hill.costs.tension_jumps`; a strict rule). Only a per-sample sharing rule
        that switches solution (``min-work``) jumps.
    fh_push_fraction : tuple of m float
        For a tension-only muscle, the fraction of the step's time in which its contractile element
        would have to push (tension-signed F_h < 0); 0 for push-pull muscles.
    sharing_feasible : bool
        The sharing rule found tensions within every muscle's limits at every sample.
    arrangement, sharing : str
        The arrangement's and the sharing rule's names.
    """

    def __repr__(self) -> str:
        """The headline numbers only (every field is an attribute)."""
        return compact_repr(
            self,
            ("cot_f", "cot_joint", "cot_fh", "f_max", "t_stance", "t_flight", "feasible", "arrangement", "sharing"),
        )

    cot_pmb: float
    cot_f: float
    cot_fh: float
    cot_joint: float
    work_f: float
    work_fh: float
    work_joint: float
    f_max: float
    peak_tension: tuple
    peak_fh: tuple
    t_stance: float
    t_flight: float
    step_length: float
    min_swing_toe_height: float
    min_swing_toe_height_time: float
    min_flight_toe1_height: float
    min_grf_z: float
    max_friction_ratio: float
    takeoff_grf: tuple
    touchdown_grf: tuple
    touchdown_hip_error: tuple
    touchdown_toe_error: tuple
    touchdown_impulse: tuple
    impact_energy_loss: float
    max_flight_base_residual: float
    feasible: bool
    infeasible_reasons: tuple
    min_stance_swing_toe_height: float
    peak_strain: tuple
    fh_push_fraction: tuple
    sharing_feasible: bool
    arrangement: str
    sharing: str
    peak_fibre_strain: tuple = ()
    stride_x_a_jump: tuple = ()
    fh_push_impulse: tuple = ()
    tension_jump: tuple = ()
    tension_jump_time: tuple = ()
    tension_jump_work: tuple = ()


@dataclass(frozen=True, repr=False, kw_only=True)
class GaitResult:
    """Everything computed for one gait under one muscle arrangement and sharing rule (m muscles).

    Attributes
    ----------
    gait, geometry, hill, sampling : the parameters used.
    planned : PlannedGait
        The plan and its inverse dynamics (``plan``, ``dynamics`` are its).
    arrangement : Arrangement
        The muscles (``single``: the paper's four, numbered 1..4).
    sharing : str
        The sharing rule's name.
    stance, flight : PhaseMuscles
        ``forces``: tensions T, dT/dt (n, m) and the path kinematics
        (:class:`~biped_hill.actuation.PathKinematics`: x_m, dx_m (n, m), moment arms (n, m, 4));
        ``contractile``: x_a, dx_a/dt, F_h (n, m).
    shares : tuple of 2 Sharing
        The sharing of the stance and the flight.
    x_b0 : ndarray, shape (m,)
        Tendon slack lengths used, m.
    summary : Summary
    rules : FeasibilityRules
        The feasibility rules the verdict used.
    verdict : Verdict
        Every rule's mask and the numbers that decided it (:mod:`biped_hill.feasibility`).
    costs : Costs
        Every model of :data:`~biped_hill.costs.COST_MODELS` at every level it applies to under
        the Hill convention (:mod:`biped_hill.costs`); the summary's cot_joint, cot_f and cot_fh
        are its ``work`` at the three levels.
    energy_budget : EnergyBudget or None
        Where the step's energy goes (:func:`~biped_hill.costs.energy_budget`); None under the
        paper's Hill convention, where the balance does not hold.
    """

    gait: GaitParams
    geometry: Geometry
    hill: HillParams
    sampling: Sampling
    planned: PlannedGait
    arrangement: object
    sharing: str
    stance: PhaseMuscles
    flight: PhaseMuscles
    shares: tuple
    x_b0: np.ndarray
    summary: Summary
    rules: FeasibilityRules = field(default_factory=FeasibilityRules)
    verdict: Verdict | None = None
    costs: Costs | None = None
    energy_budget: EnergyBudget | None = None

    @property
    def plan(self) -> Plan:
        """The planned step (``planned.plan``)."""
        return self.planned.plan

    @property
    def dynamics(self) -> StepDynamics:
        """The step's inverse dynamics (``planned.dynamics``)."""
        return self.planned.dynamics

    @property
    def template(self) -> Template:
        """The solved point-mass template (``plan.template``)."""
        return self.plan.template

    def _rows(self) -> list[tuple[str, str]]:
        s, g = self.summary, self.geometry
        return [
            ("theta_knee", f"{math.degrees(self.gait.theta_knee):g} deg"),
            ("anchor", self.gait.anchor),
            ("muscles", f"{self.arrangement.name} ({len(self.arrangement)}), sharing {self.sharing}"),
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

    def __repr__(self) -> str:
        """Parameters and headline numbers only (the trajectories are in the attributes)."""
        return short_repr("GaitResult", self._rows())

    def _repr_html_(self) -> str:
        return html_table("GaitResult", self._rows())

    def to_dict(self) -> dict:
        """The summary, the plan's anchor and clearance, the rules, the inputs (angles in degrees, as
        on the command line), the slack lengths used, the arrangement's name, sharing rule and
        muscles (names, tension-only) and the Hill convention, as plain JSON types
        (:func:`~biped_hill.jsonio.to_jsonable`); ``biped-hill gait --json`` prints it."""
        out = to_jsonable(self.summary)
        out["anchor"] = self.gait.anchor
        out["clearance"] = self.gait.clearance
        out["rules"] = to_jsonable(self.rules)
        out["inputs"] = {
            "theta_knee_deg": degrees(self.gait.theta_knee),
            "l_ex": self.geometry.l_ex,
            "theta_ex_knee_deg": degrees(self.geometry.theta_ex_knee),
            "theta_ex_hip_deg": degrees(self.geometry.theta_ex_hip),
            **{k: v for k, v in to_jsonable(self.hill).items() if k != "x_b0"},
            "samples": self.sampling.samples,
            "pmb_samples": self.sampling.pmb_count,
        }
        out["x_b0"] = [float(x) for x in self.x_b0]  # the series-element offsets used (given or from T(0))
        out["muscles"] = list(self.arrangement.names)
        out["tension_only"] = [bool(x) for x in self.arrangement.tension_only]
        out["hill_convention"] = self.hill.convention
        if self.costs is not None:
            out["costs"] = self.costs.to_dict()
            out["costs_per_kg_m"] = self.costs.to_dict(per_kg_m=True)
        if self.energy_budget is not None:
            out["energy_budget"] = self.energy_budget.to_dict()
        return to_jsonable(out)


def _refuse_zero_arms(model, arr, geometry, trajectories) -> None:
    """For one Geometry under a rule with one solution: refuse a moment arm that is zero at a sample
    to rounding (the extension lies along its link; the tension there would be unbounded). In a
    GeometryBatch (a sweep) such a geometry is reported infeasible instead (its moment arm
    vanishes), so that one corner does not fail the others."""
    if not isinstance(geometry, Geometry):
        return
    muscle_of, joint_of = model.pairs[:, 0], model.pairs[:, 1]
    for tr, kin in trajectories:
        arm = kin.moment_arm[..., muscle_of, joint_of]  # (n, P): each muscle on each joint it spans
        # zero to rounding: the ends' positions carry errors of ~1e-16 m, so an extension exactly along
        # its link leaves a moment arm of that size (or exactly 0), never a usable one
        singular = ~np.isfinite(arm) | (np.abs(arm) <= ZERO_ARM * geometry.l_ex)
        if np.any(singular):
            sample, pair = (int(x) for x in np.argwhere(singular)[0])
            i = int(muscle_of[pair])
            which = arr.levers[i] if arr.levers else "l_ex"
            value = getattr(geometry, which)
            raise ParameterError(
                which,
                value,
                f"puts the extension of muscle {arr.muscle_labels[i]} exactly along its link at t = "
                f"{tr.t[sample]:.4f} s (zero moment arm: the tension would be unbounded)",
                f"{np.degrees(value):.6g} deg" if which != "l_ex" else None,
            )


def muscle_forces(robot: Robot, planned: PlannedGait, arr, sharing=None, hill=None) -> tuple[list, tuple]:
    """The muscle-end half of the two phases: path kinematics of ``arr`` (an Arrangement of one
    geometry or a batch) and tensions by the sharing rule (default: the arrangement's own, ``exact``
    for the paper's four muscles). Independent of the Hill parameters except under a rule that
    ``needs_hill`` (``pull-only``), which is given ``hill``.

    Returns
    -------
    forces : list of 2 MuscleForces (stance, flight)
    shares : tuple of 2 Sharing
    """
    from ..actuation import PathModel, sharing_rule

    rule = sharing_rule(arr.sharing if sharing is None else sharing)
    plan, dyn = planned.plan, planned.dynamics
    model = PathModel(robot, arr)  # compiled once for both phases
    phases = ((plan.stance, dyn.stance), (plan.flight, dyn.flight))
    kins = [model.kinematics(tr.q, tr.v, tr.a) for tr, _ in phases]
    shares = rule.share_phases(
        kins,
        [inv.tau for _, inv in phases],
        [inv.dtau for _, inv in phases],
        [tr.t for tr, _ in phases],
        arr.tension_only,
        arr.name,
        hill=hill,
        mirror=arr.mirror,
    )
    forces = [MuscleForces(kin, share.tension, share.dtension) for kin, share in zip(kins, shares, strict=True)]
    return forces, tuple(shares)


def push_fraction(planned: PlannedGait, phases, hill, tension_only) -> np.ndarray:
    """Per muscle, the fraction of the step's time in which a tension-only muscle's contractile
    element would have to push (tension-signed F_h < 0), (..., m); 0 for push-pull muscles."""
    plan = planned.plan
    pulling = hill.force_sign * np.concatenate([pm.contractile.f_h for pm in phases], axis=-2)  # tension-signed
    weights = np.concatenate([trapezoid_weights(plan.stance.t), trapezoid_weights(plan.flight.t)])
    return np.where(tension_only, np.einsum("n,...nm->...m", weights, pulling < 0.0) / weights.sum(), 0.0)


def push_impulse(planned: PlannedGait, phases, hill, tension_only) -> np.ndarray:
    """Per muscle, the impulse with which a tension-only muscle's contractile element would have to
    push, N s: the integral over the step of max(-F_h, 0) (tension-signed F_h), (..., m); 0 for
    push-pull muscles."""
    plan = planned.plan
    pulling = hill.force_sign * np.concatenate([pm.contractile.f_h for pm in phases], axis=-2)  # tension-signed
    weights = np.concatenate([trapezoid_weights(plan.stance.t), trapezoid_weights(plan.flight.t)])
    return np.where(tension_only, np.einsum("n,...nm->...m", weights, np.maximum(-pulling, 0.0)), 0.0)


def _verdict(
    planned: PlannedGait, arr, sc: _StepScores, shares, hill, rules: FeasibilityRules, strain, f_max, fibre=None
):
    """The verdict of the step's scores ``sc`` (any leading axes); ``fibre``: ``sc.fibre_strain(hill)``
    when the caller has computed it."""
    plan = planned.plan
    t_all = np.concatenate([plan.stance.t, plan.flight.t])
    ok = np.concatenate([s.feasible for s in shares], axis=-1)  # (..., 2 n)
    return verdict(
        t=t_all,
        moment_arms=sc.moment_arms,
        sharing_ok=ok,
        sharing_rule=shares[0].rule,
        t_stance=plan.stance.t,
        grf_z=planned.dynamics.grf[:, 1],
        x_b0=sc.x_b0,
        x_m0=sc.phases[0].forces.kinematics.x_m[..., 0, :],
        x_a0=hill.arrays(len(arr))["x_a0"],
        check_slack=arr.check_slack,
        plan_reasons=planned.plan_reasons(rules),
        rules=rules,
        strain=strain,
        results=(f_max, sc.work_f, sc.work_fh),
        fibre_strain=sc.fibre_strain(hill) if fibre is None else fibre,
        push_impulse=push_impulse(planned, sc.phases, hill, arr.tension_only),
        tension_jumps=tension_jumps(sc.phases, (plan.stance.t, plan.flight.t), hill),
        tension=np.concatenate([pm.forces.tension for pm in sc.phases], axis=-2),
        weight=planned.weight,
    )


def score_phases(
    planned: PlannedGait, arr, phases, shares, x_b0, hill, rules: FeasibilityRules, costs=()
) -> GeometryScores:
    """Costs, peaks and the verdict of the muscle layer, vectorized over the phases' leading axes
    (``phases``, ``shares``, ``x_b0`` as :func:`muscle_forces` and
    :func:`~biped_hill.gait.hill_phases` give them; e.g. a HillBatch's P sets: fields without
    the batch's axis broadcast), for the arrangement ``arr``. ``costs``: (model, level) pairs
    whose COT to add (:attr:`GeometryScores.cot`, broadcast to the batch), computed in one pass."""
    sc = _StepScores(planned, phases, x_b0)
    peak = sc.peak_tension
    with np.errstate(invalid="ignore"):
        f_max = np.nanmax(np.abs(peak), axis=-1)
    v = _verdict(planned, arr, sc, shares, hill, rules, sc.strain(), f_max)
    push = push_fraction(planned, phases, hill, arr.tension_only)
    cot = {}
    if costs:
        record = phase_costs(planned, phases, dict.fromkeys(m for m, _ in costs), hill)
        values = {(m, lv): record.cot(m, lv) for m, lv in costs}
        shape = np.broadcast_shapes(np.shape(f_max), *(np.shape(x) for x in values.values()))
        cot = {k: np.broadcast_to(x, shape).copy() for k, x in values.items()}
    return GeometryScores(
        geometries=None,
        hill=hill,
        f_max=f_max,
        cot_f=planned.cot(sc.work_f),
        cot_fh=planned.cot(sc.work_fh),
        peak_tension=peak,
        peak_fh=sc.peak_fh,
        fh_push_fraction=push,
        verdict=v,
        cot=cot,
    )


def score_geometries(
    robot: Robot,
    planned: PlannedGait,
    geometries: GeometryBatch,
    hill: HillParams | None = None,
    chunk: int = 32,
    rules: FeasibilityRules | None = None,
    arrangement: str = "single",
    sharing: str | None = None,
    sites=None,
    costs=(),
) -> GeometryScores:
    """The muscle layer of :func:`muscle_layer`, vectorized over many geometries.

    Equal to calling :func:`muscle_layer` once per geometry (the tests hold it to that), at a
    fraction of the cost; geometries whose sites coincide (the antagonist and bi-articular sites
    depend on L_ex only) share one computation, and memory is bounded by scoring ``chunk`` site
    sets at a time. ``rules`` (default: the paper's) decides ``feasible``; ``costs`` as
    :func:`score_phases`.
    """
    from ..actuation import arrangement as build
    from ..actuation import distinct_sites

    check_type("robot", robot, Robot, optional=False)
    check_type("planned", planned, PlannedGait, optional=False)
    check_type("geometries", geometries, GeometryBatch, optional=False)
    check_type("hill", hill, HillParams)
    check_type("rules", rules, FeasibilityRules)
    if isinstance(chunk, bool) or not isinstance(chunk, int | np.integer) or chunk < 1:
        raise ParameterError("chunk", chunk, "must be a whole number >= 1 (site sets scored at a time)")
    if len(geometries) == 0:
        raise ParameterError("geometries", geometries, "needs at least one geometry", "an empty batch")
    hill = hill or HillParams()
    rules = rules or FeasibilityRules()
    arr, where = distinct_sites(build(arrangement, robot=robot, geometry=geometries, sites=sites))
    n_sets = int(where.max()) + 1
    parts = []
    for start in range(0, n_sets, chunk):
        sub = arr.take(np.arange(start, min(start + chunk, n_sets)))
        with np.errstate(divide="ignore", invalid="ignore"):  # a vanishing moment arm: reported, not raised
            forces, shares = muscle_forces(robot, planned, sub, sharing, hill)
            phases, x_b0 = hill_phases(forces, hill, mirror=sub.mirror)
            parts.append(score_phases(planned, sub, phases, shares, x_b0, hill, rules, costs))
    return GeometryScores.join(parts, where, geometries)


def muscle_layer(
    planned: PlannedGait,
    geometry: Geometry | None = None,
    hill: HillParams | None = None,
    sampling: Sampling | None = None,
    *,
    robot: Robot | None = None,
    rules: FeasibilityRules | None = None,
    arrangement: str = "single",
    sharing: str | None = None,
    sites=None,
) -> GaitResult:
    """The muscle layer of a planned gait: geometry, sharing, Hill model, energetics, verdict.

    Parameters
    ----------
    planned : PlannedGait
        The plan and its inverse dynamics (:func:`~biped_hill.gait.plan_gait`).
    geometry, hill, sampling : Geometry, HillParams, Sampling, optional
        Bone extensions, muscle parameters, samples (defaults as :func:`run_gait`).
    robot : Robot, optional
        The model the plan was made with (default: the shipped biped5).
    rules : FeasibilityRules, optional
        Which rules make the gait infeasible (default: the paper's two).
    arrangement : str
        A name of :data:`~biped_hill.actuation.ARRANGEMENTS` (default the paper's four muscles).
    sharing : str, optional
        A name of :data:`~biped_hill.actuation.SHARING_RULES` (default: the arrangement's own,
        ``exact`` for ``single``).
    sites : SiteParams, optional
        Where the antagonist and bi-articular muscles attach.

    Raises
    ------
    ParameterError
        Under a rule with one solution (``exact``), when a moment arm is zero at a sample to
        rounding (below ZERO_ARM L_ex: the extension lies along its link): the tension needed there
        is unbounded. A moment arm that changes sign *between* samples is not an error; the gait is
        then reported infeasible.
    """
    from ..actuation import PathModel, sharing_rule
    from ..actuation import arrangement as build

    robot = robot_or_shipped(robot)
    check_type("planned", planned, PlannedGait, optional=False)
    check_type("geometry", geometry, Geometry)
    check_type("hill", hill, HillParams)
    check_type("sampling", sampling, Sampling)
    check_type("rules", rules, FeasibilityRules)
    geometry = geometry or Geometry()
    hill = hill or HillParams()
    sampling = sampling or Sampling()
    rules = rules or FeasibilityRules()
    arr = build(arrangement, robot=robot, geometry=geometry, sites=sites)
    rule = sharing_rule(arr.sharing if sharing is None else sharing)
    forces, shares = muscle_forces(robot, planned, arr, rule, hill)
    if not rule.can_fail:
        phases = zip((planned.plan.stance, planned.plan.flight), (f.kinematics for f in forces), strict=True)
        _refuse_zero_arms(PathModel(robot, arr), arr, geometry, phases)
    (st, fl), x_b0 = hill_phases(forces, hill, mirror=arr.mirror)
    sc = _StepScores(planned, (st, fl), x_b0)
    strain = sc.strain()
    peak = sc.peak_tension
    with np.errstate(invalid="ignore"):
        f_max = float(np.nanmax(np.abs(peak)))
    fibre = sc.fibre_strain(hill)
    v = _verdict(planned, arr, sc, shares, hill, rules, strain, f_max, fibre)
    why = reasons(v, arr.muscle_labels, _joint_names(), detail=True)
    push = push_fraction(planned, (st, fl), hill, arr.tension_only)
    costs = phase_costs(planned, (st, fl), COST_MODELS, hill)
    summary = _summary(
        planned,
        sc,
        costs,
        strain,
        shares,
        push,
        why,
        f_max,
        arr.name,
        rule.name,
        peak_fibre_strain=tuple(float(x) for x in signed_peak(fibre)),
        stride_x_a_jump=tuple(float(x) for x in stride_jump((st, fl), x_b0, hill, arr.mirror)),
        fh_push_impulse=tuple(float(x) for x in v.push_impulse),
        tension_jump=tuple(float(x) for x in v.jump_size),
        tension_jump_time=tuple(float(x) for x in v.jump_time),
        tension_jump_work=tuple(float(x) for x in v.jump_work),
    )
    budget = _energy_budget(robot, planned, (st, fl), hill) if hill.convention == "physical" else None
    return GaitResult(
        gait=planned.plan.params,
        geometry=geometry,
        hill=hill,
        sampling=sampling,
        planned=planned,
        arrangement=arr,
        sharing=rule.name,
        stance=st,
        flight=fl,
        shares=shares,
        x_b0=x_b0,
        summary=summary,
        rules=rules,
        verdict=v,
        costs=costs,
        energy_budget=budget,
    )


def _energy_budget(robot: Robot, planned: PlannedGait, phases, hill) -> EnergyBudget:
    """:func:`~biped_hill.costs.energy_budget` of the step (physical Hill convention)."""
    plan = planned.plan
    return energy_budget(
        step_flows(planned, phases),
        tuple(pm.contractile.x_a for pm in phases),
        hill,
        plan.impact_energy_loss,
        plan.residuals.touchdown_hip_error[1],
        plan.template.mass,
        plan.params.template.g,
        body_energies(robot, plan),
    )


def _joint_names() -> tuple:
    from ..actuation import JOINT_NAMES

    return JOINT_NAMES


def gait_reasons(v: Verdict, arr, detail: bool = True) -> list[str]:
    """:func:`~biped_hill.feasibility.reasons` of one gait's verdict with the arrangement's labels."""
    return reasons(v, arr.muscle_labels, _joint_names(), detail)


def _summary(
    planned: PlannedGait,
    sc: _StepScores,
    costs: Costs,
    strain,
    shares,
    push,
    why,
    f_max,
    arrangement,
    sharing,
    **muscle_state,
) -> Summary:
    """The scalar results of the muscle layer on a planned gait, with the verdict's reasons ``why``
    (the COTs from ``costs``: the model ``work`` at each level) and ``muscle_state``, the Summary's
    per-muscle fields of the Hill state (peak_fibre_strain, stride_x_a_jump, fh_push_impulse, tension_jump...)."""
    plan, grf = planned.plan, planned.dynamics.grf
    tpl, res = plan.template, plan.residuals
    work_f, work_fh = float(sc.work_f), float(sc.work_fh)
    return Summary(
        cot_pmb=planned.cot_pmb,
        cot_f=costs.cot("work", "muscle_end"),
        cot_fh=costs.cot("work", "contractile"),
        cot_joint=costs.cot("work", "joint"),
        work_f=work_f,
        work_fh=work_fh,
        work_joint=planned.work_joint,
        f_max=f_max,
        peak_tension=tuple(float(x) for x in sc.peak_tension),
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
        feasible=not why,
        infeasible_reasons=tuple(why),
        min_stance_swing_toe_height=float(np.min(res.swing_toe_heights[: len(plan.stance.t)])),
        peak_strain=tuple(float(x) for x in signed_peak(strain)),
        fh_push_fraction=tuple(float(x) for x in push),
        sharing_feasible=bool(all(s.feasible.all() for s in shares)),
        arrangement=arrangement,
        sharing=sharing,
        **muscle_state,
    )


def run_gait(
    gait: GaitParams | None = None,
    geometry: Geometry | None = None,
    hill: HillParams | None = None,
    sampling: Sampling | None = None,
    *,
    robot: Robot | None = None,
    rules: FeasibilityRules | None = None,
    arrangement: str = "single",
    sharing: str | None = None,
    sites=None,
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
    arrangement, sharing, sites : as :func:`muscle_layer` (default: the paper's four muscles,
        shared exactly).

    Returns
    -------
    GaitResult
    """
    from ..actuation import arrangement as build
    from ..actuation import sharing_rule

    for name, value, cls in (
        ("gait", gait, GaitParams),
        ("geometry", geometry, Geometry),
        ("hill", hill, HillParams),
        ("sampling", sampling, Sampling),
    ):  # before any work
        check_type(name, value, cls)
    robot = robot_or_shipped(robot)
    sampling = sampling or Sampling()
    arr = build(arrangement, robot=robot, geometry=geometry or Geometry(), sites=sites)
    sharing_rule(arr.sharing if sharing is None else sharing)  # a known rule, before planning
    (hill or HillParams()).arrays(len(arr))  # per-muscle values for the arrangement's muscles, before planning
    planned = plan_gait(robot=robot, gait=gait, sampling=sampling)
    return muscle_layer(
        robot=robot,
        planned=planned,
        geometry=geometry,
        hill=hill,
        sampling=sampling,
        rules=rules,
        arrangement=arrangement,
        sharing=sharing,
        sites=sites,
    )
