"""Many Hill parameter sets of one gait scored at once: :class:`MuscleEvaluator`, its
:class:`Evaluation`, and the :func:`sensitivity` of the cost to k1 and k2.

The plan, the joint torques and the muscle tensions of a gait do not depend on the Hill
parameters (for any arrangement: the sharing rule gives the muscle-end tensions from the
torques and the moment arms alone), so the evaluator computes them once per gait (a plan cache
keyed by the template and theta_knee; a template solved once per distinct template) and then
scores a whole population in one vectorized pass (a :class:`~biped_hill.muscle.HillBatch`).
Angles are radians (SI).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .costs import DEFAULT_OBJECTIVE
from .errors import BipedHillError
from .gait import hill_phases, muscle_forces, muscle_layer, plan_gait, score_phases
from .model import Robot
from .muscle import HillBatch
from .params import (
    N_MUSCLES,
    FeasibilityRules,
    GaitParams,
    Geometry,
    HillParams,
    Sampling,
)
from .search import HILL_FIELDS, Candidates
from .template import solve_template

PLAN_CACHE = 64  # plans kept for a search over theta_knee and the template


@dataclass(frozen=True)
class Evaluation:
    """The scores of P candidates (one gait), arrays of shape (P,).

    Attributes
    ----------
    cot_fh : COT_Fh of each candidate
    f_max_fh : largest |F_h| over muscles and time, N
    cot_f : COT_F, the bare actuator at the muscle ends (independent of the Hill parameters;
        differs between candidates only when their plans or geometries do)
    f_max : largest |T| over muscles and time, N (as cot_f)
    x_b0 : (P, m) tendon slack lengths used, m
    feasible : (P,) bool
        The gait layer's verdict (:mod:`biped_hill.feasibility` through
        :func:`~biped_hill.gait.score_phases`: moment arms, sharing, toe lift-off, slack lengths,
        strict rules and strain, unphysical numbers), for every arrangement, the paper's four
        muscles included: :func:`~biped_hill.gait.muscle_layer`'s verdict, set by set.
    fh_push_fraction : (P, m)
        Per muscle, the fraction of the step in which a tension-only muscle's contractile element
        would push (:func:`~biped_hill.gait.push_fraction`).
    cost : (P,)
        The evaluator's objective (its ``cost`` model at its ``cost_level``): ``cot_fh`` itself
        for the default (``work`` at the contractile level).
    """

    cot_fh: np.ndarray
    f_max_fh: np.ndarray
    cot_f: np.ndarray
    f_max: np.ndarray
    x_b0: np.ndarray
    feasible: np.ndarray
    fh_push_fraction: np.ndarray
    cost: np.ndarray

    def __len__(self) -> int:
        return len(self.cot_fh)

    @classmethod
    def concatenate(cls, parts) -> Evaluation:
        """One Evaluation of the candidates of ``parts`` in order."""
        parts = list(parts)
        join = lambda name: np.concatenate([getattr(p, name) for p in parts])  # noqa: E731
        return cls(*(join(n) for n in cls.__dataclass_fields__))


@dataclass(frozen=True)
class _Layer:
    """The Hill-independent half of one gait: plan, arrangement, muscle-end forces, the sharing."""

    planned: object
    arrangement: object
    forces: list
    shares: tuple


class MuscleEvaluator:
    """COT_Fh and the peak contractile force of one gait for many Hill parameter sets.

    Parameters
    ----------
    robot, gait, geometry, sampling
    arrangement : str or None
        A name of :data:`~biped_hill.actuation.ARRANGEMENTS` (None: "single", the paper's four
        muscles), scored as :func:`~biped_hill.gait.muscle_layer` does, with its verdict.
    sharing : str or None
        The sharing rule (default: the arrangement's own, ``exact`` for ``single``).
    rules : FeasibilityRules, optional
        The feasibility rules of the verdict.
    sites : SiteParams, optional
        The arrangement's sites.
    cost, cost_level : str
        The objective's cost model (:data:`~biped_hill.costs.COST_MODELS`) and level (default
        ``work`` at ``contractile``, COT_Fh), computed vectorized over the HillBatch.

    The plan and the muscle-end forces of the evaluator's own gait and geometry are computed once;
    other theta_knee values and templates (a search over them) reuse a bounded cache of plans keyed
    by both, and each distinct template is solved once.
    """

    def __init__(
        self,
        robot: Robot,
        gait: GaitParams,
        geometry: Geometry,
        sampling: Sampling | None = None,
        arrangement: str | None = None,
        sharing: str | None = None,
        rules: FeasibilityRules | None = None,
        sites=None,
        cost: str = "work",
        cost_level: str = "contractile",
    ):
        from .actuation import arrangement as build
        from .actuation import sharing_rule
        from .costs import check_level, cost_model

        self.objective = (cost_model(cost).name, check_level(cost_level))

        self.robot, self.gait, self.geometry = robot, gait, geometry
        self.sampling = sampling or Sampling()
        self.rules = rules or FeasibilityRules()
        arrangement = arrangement or "single"
        arr = build(arrangement, robot=robot, geometry=geometry, sites=sites)
        self.arrangement, self.sites = arrangement, sites
        self.sharing = sharing_rule(arr.sharing if sharing is None else sharing).name
        self.names, self.tension_only = arr.names, arr.tension_only
        self._solved: dict = {}  # TemplateParams -> its solved Template
        self._plans: dict = {}
        self._own = None
        self.evaluations = 0

    @property
    def muscles(self) -> int:
        """m, the number of muscles."""
        return len(self.names)

    def _plan(self, theta_knee: float, template=None):
        template = template or self.gait.template
        key = (template, theta_knee)
        if key not in self._plans:
            if template not in self._solved:  # the template does not depend on theta_knee: solved once
                if len(self._solved) >= PLAN_CACHE:
                    self._solved.clear()
                self._solved[template] = solve_template(template, self.robot.mass, self.sampling.ode_rtol)
            if len(self._plans) >= PLAN_CACHE:
                self._plans.clear()
            gait = replace(self.gait, theta_knee=theta_knee, template=template)  # anchor, clearance kept
            self._plans[key] = plan_gait(
                robot=self.robot, gait=gait, sampling=self.sampling, template=self._solved[template]
            )
        return self._plans[key]

    def _layer(self, theta_knee: float, geometry: Geometry, template=None) -> _Layer:
        from .actuation import arrangement

        template = template or self.gait.template
        own = theta_knee == self.gait.theta_knee and geometry == self.geometry and template == self.gait.template
        if own and self._own is not None:
            return self._own
        planned = self._plan(theta_knee, template)
        arr = arrangement(self.arrangement, robot=self.robot, geometry=geometry, sites=self.sites)
        layer = _Layer(planned, arr, *muscle_forces(self.robot, planned, arr, self.sharing))
        if own:
            self._own = layer
        return layer

    def evaluate(self, hill: HillBatch, slack_offset=None, theta_knee=None, geometry=None, template=None) -> Evaluation:
        """Score P parameter sets.

        Parameters
        ----------
        hill : HillBatch of P sets (m muscles, or shared sets)
        slack_offset : (P, m) array or None
            Added to each set's default tendon slack lengths, m.
        theta_knee : float, rad, optional; geometry : Geometry, optional; template : TemplateParams, optional
            Instead of the evaluator's own.
        """
        theta_knee = self.gait.theta_knee if theta_knee is None else theta_knee
        layer = self._layer(theta_knee, geometry or self.geometry, template)
        planned, forces, shares = layer.planned, layer.forces, layer.shares
        P = len(hill)
        phases, x_b0 = hill_phases(forces, hill, slack_offset, layer.arrangement.mirror)
        self.evaluations += P
        full = lambda v: np.full(P, float(v))  # noqa: E731
        default = self.objective == DEFAULT_OBJECTIVE
        costs = () if default else (self.objective,)
        s = score_phases(planned, layer.arrangement, phases, shares, x_b0, hill, self.rules, costs)
        peak_fh = np.nanmax(np.abs(s.peak_fh), axis=-1)
        feasible = np.broadcast_to(s.feasible, (P,))
        push = np.broadcast_to(s.fh_push_fraction, (P, self.muscles))
        cost = s.cot_fh if default else np.broadcast_to(s.cot[self.objective], (P,))
        return Evaluation(s.cot_fh, peak_fh, full(s.cot_f), full(s.f_max), x_b0, feasible, push, cost)

    def evaluate_candidates(self, candidates: Candidates) -> Evaluation:
        """Score decoded candidates: in one pass, or one at a time when their plans or geometries
        differ; a candidate whose gait cannot be planned (a template that does not solve) scores
        NaN (infeasible), and the search goes on."""
        if not candidates.per_candidate_layer:
            return self.evaluate(candidates.hill, candidates.slack_offset)
        parts = []
        for s in range(len(candidates)):
            one = candidates.select(s)
            try:
                parts.append(
                    self.evaluate(
                        one.hill,
                        one.slack_offset,
                        None if one.theta_knee is None else float(one.theta_knee[0]),
                        None if one.geometry is None else one.geometry[0],
                        None if one.template is None else one.template[0],
                    )
                )
            except BipedHillError:  # this candidate's gait: not a property of the search
                parts.append(self._unplanned())
        return Evaluation.concatenate(parts)

    def _unplanned(self) -> Evaluation:
        """The Evaluation of one candidate that cannot be planned: NaN scores, infeasible."""
        nan, m = np.full(1, np.nan), self.muscles
        return Evaluation(nan, nan, nan, nan, np.full((1, m), np.nan), np.zeros(1, dtype=bool), np.zeros((1, m)), nan)

    def gait_result(
        self, hill: HillParams, theta_knee: float | None = None, geometry: Geometry | None = None, template=None
    ):
        """The full gait layer at one parameter set: :func:`~biped_hill.gait.muscle_layer`'s GaitResult."""
        planned = self._plan(self.gait.theta_knee if theta_knee is None else theta_knee, template)
        geometry = geometry or self.geometry
        return muscle_layer(
            robot=self.robot,
            planned=planned,
            geometry=geometry,
            hill=hill,
            sampling=self.sampling,
            rules=self.rules,
            arrangement=self.arrangement,
            sharing=self.sharing,
            sites=self.sites,
        )


def table1_batch(hill: HillParams, muscles: int = N_MUSCLES) -> HillBatch:
    """``hill`` as a HillBatch of one set for ``muscles`` muscles."""
    return HillBatch(
        **{k: hill.arrays(muscles)[k][None] for k in HILL_FIELDS},
        convention=hill.convention,
        slack=hill.slack,
        tendon_strain=hill.tendon_strain,
    )


@dataclass(frozen=True)
class Sensitivity:
    """COT_Fh and peak |F_h| over one-parameter sweeps of the Hill parameters.

    Attributes
    ----------
    k2 : (n,) N/m;  k1_values : (m,) N/m
    cot_fh_k2, peak_fh_k2 : (m, n): against k2 for each k1
    k1 : (n1,);  cot_fh_k1, peak_fh_k1 : (n1,): against k1 (k2, c1 of the base)
    c1 : (n2,);  cot_fh_c1, peak_fh_c1 : (n2,): against c1
    cot_f, f_max : the bare actuator
    base : HillParams held fixed where not varied
    """

    k2: np.ndarray
    k1_values: np.ndarray
    cot_fh_k2: np.ndarray
    peak_fh_k2: np.ndarray
    k1: np.ndarray
    cot_fh_k1: np.ndarray
    peak_fh_k1: np.ndarray
    c1: np.ndarray
    cot_fh_c1: np.ndarray
    peak_fh_c1: np.ndarray
    cot_f: float
    f_max: float
    base: HillParams


def sensitivity(
    evaluator: MuscleEvaluator, base: HillParams | None = None, n: int = 61, k1_values=(0.0, 1e2, 1e3, 1e4)
) -> Sensitivity:
    """One-parameter sweeps around ``base`` (Table 1 by default), all vectorized; the swept
    parameter is shared by all the evaluator's muscles, the others are ``base``'s (its first
    muscle's value)."""
    base = base or HillParams()
    b = base.arrays(evaluator.muscles)

    def batch(k1, k2, c1):
        k1, k2, c1 = np.broadcast_arrays(np.asarray(k1, float), np.asarray(k2, float), np.asarray(c1, float))
        col = lambda v: v.reshape(-1, 1)  # noqa: E731  one value shared by the muscles of each set
        x_a0 = np.broadcast_to(b["x_a0"], (k1.size, evaluator.muscles))
        return HillBatch(
            k1=col(k1),
            k2=col(k2),
            c1=col(c1),
            x_a0=x_a0,
            convention=base.convention,
            slack=base.slack,
            tendon_strain=base.tendon_strain,
        )

    k2 = np.logspace(3, 9, n)
    rows = [evaluator.evaluate(batch(k1, k2, b["c1"][0])) for k1 in k1_values]
    k1 = np.linspace(0.0, 1e4, n)
    c1 = np.linspace(0.0, 100.0, n)
    by_k1 = evaluator.evaluate(batch(k1, b["k2"][0], b["c1"][0]))
    by_c1 = evaluator.evaluate(batch(b["k1"][0], b["k2"][0], c1))
    return Sensitivity(
        k2=k2,
        k1_values=np.asarray(k1_values, float),
        cot_fh_k2=np.stack([r.cot_fh for r in rows]),
        peak_fh_k2=np.stack([r.f_max_fh for r in rows]),
        k1=k1,
        cot_fh_k1=by_k1.cot_fh,
        peak_fh_k1=by_k1.f_max_fh,
        c1=c1,
        cot_fh_c1=by_c1.cot_fh,
        peak_fh_c1=by_c1.f_max_fh,
        cot_f=float(by_k1.cot_f[0]),
        f_max=float(by_k1.f_max[0]),
        base=base,
    )
