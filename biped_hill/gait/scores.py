"""The pieces of the muscle layer: the Hill model per phase (:func:`hill_phases`), the work
integrals (:func:`muscle_works`), the flows and costs of the step at the three levels
(:func:`step_flows`, :func:`phase_costs`: the cost seam :mod:`biped_hill.costs`), the step's
peaks, moment arms and strain (``_StepScores``) and the vectorized scores' container
(:class:`GeometryScores`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..costs import CostModel, Costs, PhaseFlow, cost_model, cot_variable, step_costs  # noqa: F401
from ..display import compact_repr
from ..energetics import muscle_work, signed_peak
from ..errors import ParameterError
from ..feasibility import Verdict, join_verdicts
from ..model import N_BASE
from ..muscle import (
    Contractile,
    GeometryBatch,
    MuscleForces,
    fibre_strain,
    hill_contractile,
    slack_lengths,
    tendon_strain,
)
from ..params import HillParams
from .planned import PlannedGait


@dataclass(frozen=True)
class PhaseMuscles:
    """Muscle quantities along one phase (arrays of shape (n, m))."""

    __repr__ = compact_repr  # the shapes of the arrays, not their values

    forces: MuscleForces
    contractile: Contractile


def hill_phases(forces: list[MuscleForces], hill, slack_offset=None, mirror=None) -> tuple[tuple, np.ndarray]:
    """Hill quantities per phase and the slack lengths (a HillBatch adds a leading axis).

    One phase at a time: the Hill quantities and the work integrals are per phase, so a jump
    of T at take-off carries no work; x_b0 by the rule ``hill.slack``
    (:func:`~biped_hill.muscle.slack_lengths`, ``mirror`` the arrangement's mirror map;
    ``slack_offset`` is added to it).
    """
    x_b0 = slack_lengths(forces, hill, mirror)
    if slack_offset is not None:
        x_b0 = x_b0 + slack_offset
    return tuple(PhaseMuscles(f, hill_contractile(f, hill, x_b0)) for f in forces), x_b0


def phase_works(planned: PlannedGait, phases) -> tuple[tuple, tuple]:
    """Absolute work of each muscle in each phase, J: ((muscle end: stance, flight),
    (contractile element: stance, flight)), each of shape (..., m) (the muscle-end works without
    a Hill batch's axis)."""
    pairs = list(zip((planned.plan.stance, planned.plan.flight), phases, strict=True))
    return (
        tuple(muscle_work(tr.t, pm.forces.tension, pm.forces.kinematics.dx_m) for tr, pm in pairs),
        tuple(muscle_work(tr.t, pm.contractile.f_h, pm.contractile.dx_a) for tr, pm in pairs),
    )


def step_works(works) -> tuple[np.ndarray, np.ndarray]:
    """Muscle-end and contractile work over the step, summed over muscles, J, from
    :func:`phase_works` (each phase's sum over muscles, stance then flight)."""
    return tuple(stance.sum(axis=-1) + flight.sum(axis=-1) for stance, flight in works)


def muscle_works(planned: PlannedGait, phases) -> tuple[np.ndarray, np.ndarray]:
    """Muscle-end and contractile absolute work over the step, summed over muscles, J."""
    return step_works(phase_works(planned, phases))


def step_flows(planned: PlannedGait, phases) -> dict:
    """{level: (stance PhaseFlow, flight PhaseFlow)} of the step at the joints (tau, qd), the
    muscle ends (T, -dx_m/dt) and the contractile elements (F_h, -dx_a/dt); the muscle flows carry
    the phases' leading axes (a HillBatch's, a geometry batch's), the joint flow none."""
    plan, dyn = planned.plan, planned.dynamics
    pairs = ((plan.stance, dyn.stance, phases[0]), (plan.flight, dyn.flight, phases[1]))
    return {
        "joint": tuple(PhaseFlow.joint(tr.t, inv.tau, tr.v[:, N_BASE:]) for tr, inv, _ in pairs),
        "muscle_end": tuple(
            PhaseFlow.muscle_end(tr.t, pm.forces.tension, pm.forces.kinematics.dx_m) for tr, _, pm in pairs
        ),
        "contractile": tuple(
            PhaseFlow.contractile(tr.t, pm.contractile.f_h, pm.contractile.dx_a) for tr, _, pm in pairs
        ),
    }


def bound_model(model, hill):
    """The cost model ``model`` (a name or a CostModel) with its per-muscle parameters from
    ``hill`` (a HillParams, or a HillBatch whose sets share them: a per-set x_a0 is refused)."""
    model = cost_model(model)
    if type(model).bind is CostModel.bind:  # no per-muscle parameters
        return model
    x_a0 = np.asarray(hill.x_a0, dtype=float)
    if x_a0.ndim == 2:  # a HillBatch: (P, m) or (P, 1)
        if not np.all(x_a0 == x_a0[:1]):
            raise ParameterError("x_a0", "per set", f"cost model {model.name!r} needs one x_a0 for the whole batch")
        row = x_a0[0]
        return model.bind(HillParams(x_a0=float(row[0]) if row.size == 1 else tuple(float(x) for x in row)))
    return model.bind(hill)


def phase_costs(planned: PlannedGait, phases, models, hill) -> Costs:
    """The step's costs (:func:`~biped_hill.costs.step_costs`) of ``models`` at every level they
    apply to under ``hill``'s convention (each model bound to ``hill``: :func:`bound_model`)."""
    tpl = planned.plan.template
    return step_costs(
        [bound_model(m, hill) for m in models],
        step_flows(planned, phases),
        tpl.mass,
        planned.plan.params.template.g,
        tpl.step_length,
        convention=hill.convention,
    )


@dataclass(frozen=True, kw_only=True)
class GeometryScores:
    """Scores of one planned gait for many geometries (or, from
    :func:`~biped_hill.gait.score_phases`, for the leading axes of its phases, e.g. a HillBatch's
    P sets: ``geometries`` None there, fields without the batch's axis broadcast).

    Attributes
    ----------
    geometries : GeometryBatch, size G, or None
    hill : HillParams
    f_max, cot_f, cot_fh : ndarray, shape (G,)
    peak_tension, peak_fh : ndarray, shape (G, m)
        Signed values of largest magnitude, N.
    fh_push_fraction : ndarray, shape (G, m)
        :func:`~biped_hill.gait.push_fraction` (reported, not a rule of the verdict).
    verdict : Verdict
        Every feasibility rule over the batch (:mod:`biped_hill.feasibility`); ``feasible`` and the
        per-rule masks below are its.
    cot : dict (model, level) -> ndarray, shape (G,)
        The costs asked for (``costs`` of :func:`~biped_hill.gait.score_phases`), each the
        :meth:`~biped_hill.costs.Costs.cot` of the model at the level; empty unless asked.
    """

    geometries: GeometryBatch | None
    hill: HillParams
    f_max: np.ndarray
    cot_f: np.ndarray
    cot_fh: np.ndarray
    peak_tension: np.ndarray
    peak_fh: np.ndarray
    fh_push_fraction: np.ndarray
    verdict: Verdict
    cot: dict = field(default_factory=dict)

    @property
    def feasible(self) -> np.ndarray:
        """(G,) bool."""
        return self.verdict.feasible

    @property
    def moment_arm_fails(self) -> np.ndarray:
        """(G, m) bool: muscles whose moment arm on a joint they span changes sign or vanishes."""
        return np.any(self.verdict.moment_arm, axis=-1)

    @property
    def strain_fails(self) -> np.ndarray:
        """(G, m) bool: tendon strain above the strict limit (all False without strict rules)."""
        return self.verdict.strain

    @property
    def unphysical(self) -> np.ndarray:
        """(G,) bool: a result is not finite or a tendon slack length exceeds SLACK_MAX."""
        return self.verdict.unphysical

    @property
    def sharing_fails(self) -> np.ndarray:
        """(G,) bool: no admissible tensions produce the torques at some sample."""
        return self.verdict.sharing

    @property
    def slack_fails(self) -> np.ndarray:
        """(G, m) bool: tendon slack length not positive (where the arrangement checks it)."""
        return self.verdict.slack

    @classmethod
    def join(cls, parts, where, geometries) -> GeometryScores:
        """The scores of consecutive batches ``parts`` concatenated and spread to every geometry
        (``where[g]``: the row of geometry g)."""
        fields = ("f_max", "cot_f", "cot_fh", "peak_tension", "peak_fh", "fh_push_fraction")
        values = {f: np.concatenate([getattr(p, f) for p in parts])[where] for f in fields}
        cot = {k: np.concatenate([p.cot[k] for p in parts])[where] for k in parts[0].cot}
        return cls(
            geometries=geometries,
            hill=parts[0].hill,
            verdict=join_verdicts([p.verdict for p in parts], where),
            cot=cot,
            **values,
        )


def _step_strain(stance: PhaseMuscles, flight: PhaseMuscles, x_b0: np.ndarray) -> np.ndarray:
    """Tendon strain over the step (stance then flight samples), shape (..., 2 n, 4)."""
    return np.concatenate(
        [tendon_strain(pm.forces.kinematics.x_m, pm.contractile.x_a, x_b0) for pm in (stance, flight)], axis=-2
    )


class _StepScores:
    """What every score of the muscle layer takes from its two phases (one geometry or leading
    axes): the work integrals, each muscle's signed peak tension and F_h, the moment arms over the
    step and (computed when asked) the tendon strain."""

    def __init__(self, planned: PlannedGait, phases, x_b0: np.ndarray):
        st, fl = self.phases = phases
        self.x_b0 = x_b0
        self.phase_works = phase_works(planned, phases)
        self.work_f, self.work_fh = step_works(self.phase_works)
        self.peak_tension = signed_peak(st.forces.tension, fl.forces.tension)
        self.peak_fh = signed_peak(st.contractile.f_h, fl.contractile.f_h)
        arm = st.forces.kinematics.moment_arm  # (..., n, m) per muscle, or (..., n, m, 4) matrices
        axis = -2 - (arm.ndim - st.forces.tension.ndim)
        self.moment_arms = np.concatenate([arm, fl.forces.kinematics.moment_arm], axis=axis)

    def strain(self) -> np.ndarray:
        return _step_strain(*self.phases, self.x_b0)

    def fibre_strain(self, hill) -> np.ndarray:
        """Fibre strain (x_a - x_a0) / x_a0 over the step (stance then flight samples), (..., 2 n, m)."""
        x_a0 = hill.arrays(self.phases[0].forces.tension.shape[-1])["x_a0"]
        return np.concatenate([fibre_strain(pm.contractile.x_a, x_a0) for pm in self.phases], axis=-2)
