"""The paper's four muscles on a planned gait: :func:`muscle_layer`, :func:`run_gait` (plan and
muscle layer in one call), :class:`GaitResult`, and :func:`score_geometries` (the same layer
vectorized over many geometries).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..display import html_table, short_repr
from ..dynamics import StepDynamics
from ..energetics import (
    UNPHYSICAL_REASON,
    Summary,
    infeasibility,
    moment_arm_fails,
    strain_exceeds,
    strain_reasons,
    unphysical,
)
from ..jsonio import to_jsonable
from ..model import Robot, load_robot
from ..muscle import IS_KNEE, GeometryBatch, MuscleForces, muscle_forces
from ..params import N_MUSCLES, FeasibilityRules, GaitParams, Geometry, HillParams, Sampling, check_type
from ..plan import Plan
from ..template import Template
from ..units import degrees
from .planned import PlannedGait, plan_gait
from .scores import GeometryScores, PhaseMuscles, _StepScores, hill_phases, step_works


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
            "theta_knee_deg": degrees(self.gait.theta_knee),
            "l_ex": self.geometry.l_ex,
            "theta_ex_knee_deg": degrees(self.geometry.theta_ex_knee),
            "theta_ex_hip_deg": degrees(self.geometry.theta_ex_hip),
            **{k: v for k, v in to_jsonable(self.hill).items() if k != "x_b0"},
            "samples": self.sampling.samples,
            "pmb_samples": self.sampling.pmb_count,
        }
        out["x_b0"] = [float(x) for x in self.x_b0]  # the series-element offsets used (given or from T(0))
        return to_jsonable(out)

    def _repr_html_(self) -> str:
        return html_table("GaitResult", self._rows())


def phase_forces(robot: Robot, planned: PlannedGait, geometry) -> list[MuscleForces]:
    """Muscle-end forces of the stance and the flight (a GeometryBatch adds a leading axis)."""
    plan, dyn = planned.plan, planned.dynamics
    return [
        muscle_forces(robot, geometry, tr, inv.tau, inv.dtau)
        for tr, inv in ((plan.stance, dyn.stance), (plan.flight, dyn.flight))
    ]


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
    rows, index = _distinct_muscle_rows(geometries)
    parts = []
    for start in range(0, len(rows), chunk):
        with np.errstate(invalid="ignore"):  # a vanishing moment arm: infinite tension, reported as unphysical
            (st, fl), x_b0 = hill_phases(phase_forces(robot, planned, rows[start : start + chunk]), hill)
            sc = _StepScores(planned, (st, fl), x_b0)
            strained = strain_exceeds(rules, sc.strain()) if rules.strict else np.zeros(x_b0.shape, dtype=bool)
            works = np.stack([w for pair in sc.phase_works for w in pair], axis=-1)  # (rows, m, 4 integrals)
            parts.append((works, sc.peak_tension, sc.peak_fh, moment_arm_fails(sc.moment_arms), strained, x_b0))
    # each geometry's muscles from their rows, then the step's sums over muscles
    col = np.arange(N_MUSCLES)
    works, peak, peak_fh, fails, strained, x_b0 = (np.concatenate(x)[index, col] for x in zip(*parts, strict=True))
    work_f, work_fh = step_works(((works[..., 0], works[..., 1]), (works[..., 2], works[..., 3])))
    f_max = np.max(np.abs(peak), axis=-1)
    bad = unphysical(x_b0, f_max, work_f, work_fh)
    feasible = ~np.any(fails, axis=-1) & ~np.any(strained, axis=-1) & plan_ok & ~bad
    return GeometryScores(
        geometries,
        hill,
        f_max,
        planned.cot(work_f),
        planned.cot(work_fh),
        peak,
        peak_fh,
        fails,
        feasible,
        strain_fails=strained,
        unphysical=bad,
    )


def _distinct_muscle_rows(geometries: GeometryBatch) -> tuple[GeometryBatch, np.ndarray]:
    """The geometries that cover every distinct muscle placement once, and where each muscle of
    each geometry is found: (rows, index (G, 4)), muscle i of geometry g being muscle i of
    ``rows[index[g, i]]``.

    A knee muscle's sites depend on L_ex and theta_ex_knee only, a hip muscle's on L_ex and
    theta_ex_hip only (MODEL.md section 3), and every score of a muscle depends on its own sites
    alone; so a grid of G geometries needs only its distinct (L_ex, theta_ex_knee) and (L_ex,
    theta_ex_hip) pairs (the first geometry holding each pair scores it). For the paper's grid
    that is 18 rows instead of 27, for a fine grid of N values per axis 2 N^2 instead of N^3.
    """
    firsts, inverses = [], []
    for angle in (geometries.theta_ex_knee, geometries.theta_ex_hip):
        _, first, inverse = np.unique(
            np.stack([geometries.l_ex, angle], axis=-1), axis=0, return_index=True, return_inverse=True
        )
        firsts.append(first)
        inverses.append(inverse.reshape(-1))
    rows = geometries[np.concatenate(firsts)]
    knee, hip = inverses[0], len(firsts[0]) + inverses[1]
    index = np.stack([knee if is_knee else hip for is_knee in IS_KNEE], axis=-1)
    return rows, index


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
    plan = planned.plan
    (st, fl), x_b0 = hill_phases(phase_forces(robot, planned, geometry), hill)
    sc = _StepScores(planned, (st, fl), x_b0)
    summary = _summary(planned, sc, _infeasible_reasons(planned, sc, rules))
    return GaitResult(plan.params, geometry, hill, sampling, plan, planned.dynamics, st, fl, x_b0, summary, rules)


def _infeasible_reasons(planned: PlannedGait, sc: _StepScores, rules: FeasibilityRules) -> list[str]:
    """Why the paper's four muscles make the gait infeasible (empty: feasible), in the verdict's
    order: moment arms and lift-off, the plan's strict rules, the tendon strain (strict rules
    only), numbers that are not physical."""
    plan = planned.plan
    t_all = np.concatenate([plan.stance.t, plan.flight.t])
    reasons = infeasibility(t_all, sc.moment_arms, plan.stance.t, planned.dynamics.grf[:, 1])
    reasons += planned.strict_reasons(rules)
    reasons += strain_reasons(rules, sc.strain(), t_all) if rules.strict else []
    if unphysical(sc.x_b0, np.max(np.abs(sc.peak_tension)), float(sc.work_f), float(sc.work_fh)):
        reasons.append(UNPHYSICAL_REASON)
    return reasons


def _summary(planned: PlannedGait, sc: _StepScores, reasons: list[str]) -> Summary:
    """The scalar results of the paper's four muscles on a planned gait, with the verdict's ``reasons``."""
    plan, grf = planned.plan, planned.dynamics.grf
    tpl, res = plan.template, plan.residuals
    work_f, work_fh = float(sc.work_f), float(sc.work_fh)
    tension_peak = sc.peak_tension
    return Summary(
        cot_pmb=planned.cot_pmb,
        cot_f=planned.cot(work_f),
        cot_fh=planned.cot(work_fh),
        cot_joint=planned.cot_joint,
        work_f=work_f,
        work_fh=work_fh,
        work_joint=planned.work_joint,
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
