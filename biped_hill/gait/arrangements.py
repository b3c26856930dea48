"""Any muscle arrangement of :mod:`biped_hill.actuation` on a planned gait: :func:`arrangement_layer`
and its :class:`ArrangementResult` / :class:`ArrangementSummary`, the Hill-independent half
(:func:`arrangement_forces`), the vectorized verdict (:func:`arrangement_scores`,
:func:`score_arrangement`) and :func:`push_fraction`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics import StepDynamics
from ..energetics import UNPHYSICAL_REASON, moment_arm_matrix_fails, signed_peak, strain_exceeds, unphysical
from ..jsonio import to_jsonable
from ..model import Robot
from ..muscle import GeometryBatch, MuscleForces
from ..params import FeasibilityRules, Geometry, HillParams
from ..plan import Plan
from ..quadrature import trapezoid_weights
from .planned import PlannedGait
from .scores import GeometryScores, PhaseMuscles, _StepScores, hill_phases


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
    from ..actuation import path_kinematics, share_forces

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
    arrangement gives the numbers of :func:`~biped_hill.gait.muscle_layer`. Infeasible: a moment arm that changes
    sign on a joint the muscle spans, samples where no admissible tensions make the torques, a
    lifting toe, a slack length that is not positive, and under strict ``rules`` the plan's strict
    rules and the tendon strain limit.
    """
    from ..actuation import arrangement

    rules = rules or FeasibilityRules()
    geometry = geometry or Geometry()
    hill = hill or HillParams()
    arr = arrangement(name, robot, geometry, sites)
    (st, fl), shares, x_b0 = _arrangement_phases(robot, planned, arr, hill, sharing)
    sc = _StepScores(planned, (st, fl), x_b0)
    strain = sc.strain()
    reasons = _arrangement_reasons(planned, arr, sc, strain, shares, hill, sharing, rules)
    push = push_fraction(planned, (st, fl), hill, arr.tension_only)
    summary = _arrangement_summary(planned, sc, strain, shares, push, reasons)
    return ArrangementResult(arr, sharing, hill, planned, st, fl, shares, x_b0, summary)


def _arrangement_reasons(
    planned: PlannedGait, arr, sc: _StepScores, strain, shares, hill: HillParams, sharing: str, rules: FeasibilityRules
) -> list[str]:
    """Why an arrangement makes the gait infeasible (empty: feasible), in the verdict's order: moment
    arms, the sharing rule, lift-off, slack lengths, the plan's strict rules, the tendon strain and
    numbers that are not physical. ``strain``: ``_StepScores.strain()``, (2 n, m)."""
    plan, x_b0 = planned.plan, sc.x_b0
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
    x_m0 = sc.phases[0].forces.kinematics.x_m[0]
    for i in np.nonzero(x_b0 <= 0.0)[0]:  # the Hill model has no tendon there: its numbers mean nothing
        reasons.append(
            f"muscle {arr.names[i]}: tendon slack length x_b0 = {x_b0[i]:.4g} m is not positive (the muscle is "
            f"{float(x_m0[i]):.4g} m long at the start, x_a0 = {x_a0[i]:g} m): give this "
            "muscle a shorter x_a0 or its own x_b0"
        )
    reasons += planned.strict_reasons(rules)
    for i in np.nonzero(strain_exceeds(rules, strain) & (x_b0 > 0.0))[0]:
        k = int(np.argmax(strain[:, i]))
        reasons.append(
            f"muscle {arr.names[i]}: tendon strain {strain[k, i]:.4g} > {rules.max_strain:g} (at t = {t_all[k]:.4f} s)"
        )
    if unphysical(x_b0, float(np.nanmax(np.abs(sc.peak_tension))), float(sc.work_f), float(sc.work_fh)):
        reasons.append(UNPHYSICAL_REASON)
    return reasons


def _arrangement_summary(planned: PlannedGait, sc: _StepScores, strain, shares, push, reasons) -> ArrangementSummary:
    """The scalar results of an arrangement on a planned gait (``strain`` (2 n, m), ``push`` (m,)),
    with the verdict's ``reasons``."""
    work_f, work_fh = float(sc.work_f), float(sc.work_fh)
    peak = sc.peak_tension
    return ArrangementSummary(
        cot_f=planned.cot(work_f),
        cot_fh=planned.cot(work_fh),
        cot_joint=planned.cot_joint,
        work_f=work_f,
        work_fh=work_fh,
        f_max=float(np.nanmax(np.abs(peak))),
        peak_tension=tuple(float(x) for x in peak),
        peak_fh=tuple(float(x) for x in sc.peak_fh),
        peak_strain=tuple(float(x) for x in signed_peak(strain)),
        fh_push_fraction=tuple(float(x) for x in push),
        sharing_feasible=bool(all(s.feasible.all() for s in shares)),
        feasible=not reasons,
        infeasible_reasons=tuple(reasons),
    )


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
    from ..actuation import arrangement, distinct_sites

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
