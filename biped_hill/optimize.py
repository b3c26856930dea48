"""Which muscle parameters make the Hill muscle pay off: optimization and sensitivity.

The plan, the joint torques and the muscle tensions of a gait do not depend on the Hill
parameters (for any arrangement: the sharing rule gives the muscle-end tensions from the
torques and the moment arms alone), so :class:`MuscleEvaluator` computes them once and then
scores many parameter sets in one vectorized pass (a :class:`~biped_hill.muscle.HillBatch`),
returning an :class:`Evaluation`. The search variables are data (:mod:`biped_hill.search`:
:class:`~biped_hill.search.Variable`, :class:`~biped_hill.search.SearchSpace`,
``decode`` / ``encode``; re-exported here). The optimizer is a seeded, reproducible
differential evolution (scipy) over the whole population at once, followed by a bounded local
polish (L-BFGS-B).

Angles are radians everywhere here (SI); degrees belong to the CLI and the report.

The paper concludes that optimizing the stiffnesses drives the parallel spring to zero and
the series spring to infinity (a bare force actuator). ``paper_claim_holds`` checks that
on the optimum found: k1 at its lower bound and k2 at its upper bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .errors import ParameterError
from .gait import (
    ArrangementSummary,
    arrangement_forces,
    arrangement_layer,
    arrangement_scores,
    hill_phases,
    muscle_works,
    phase_forces,
    plan_gait,
)
from .jsonio import to_jsonable
from .limits import check_memory
from .model import Robot
from .muscle import HillBatch
from .params import (
    N_MUSCLES,
    FeasibilityRules,
    GaitParams,
    Geometry,
    HillParams,
    Sampling,
    check_type,
)
from .search import (
    CLAIM_TOL,
    HILL_FIELDS,
    BoxResult,
    Candidates,
    SearchSpace,
    Variable,
    decode,
    encode,
    minimize_box,
    paper_claim_holds,
)
from .template import solve_template

__all__ = [
    "CLAIM_TOL",
    "BoxResult",
    "Candidates",
    "Evaluation",
    "MuscleEvaluator",
    "MuscleOptimum",
    "SearchSpace",
    "Sensitivity",
    "Variable",
    "decode",
    "encode",
    "minimize_box",
    "objective_values",
    "optimize_muscles",
    "paper_claim_holds",
    "sensitivity",
    "table1_batch",
]

BYTES_PER_CANDIDATE_SAMPLE = 80  # peak memory of scoring one candidate of 4 muscles, per time sample (measured: ~65)
INFEASIBLE_PENALTY = 1.0e3  # added to the COT_Fh of a candidate the gait layer finds infeasible
PLAN_CACHE = 64  # plans kept for a search over theta_knee
PAPER_MUSCLES = ("knee_1", "hip_1", "hip_2", "knee_2")  # the paper's muscles 1..4 (the single arrangement's order)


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
    feasible : (P,) bool, or None
        The gait layer's verdict (:func:`~biped_hill.gait.arrangement_scores`: moment arms,
        sharing, toe lift-off, slack lengths, strict rules and strain, unphysical numbers) for an
        arrangement; None for the paper's closed-form muscles, which the optimizer scores by cost
        alone (as it always has: their verdict is :func:`~biped_hill.gait.muscle_layer`'s).
    fh_push_fraction : (P, m), or None
        For an arrangement, per muscle, the fraction of the step in which a tension-only muscle's
        contractile element would push (:func:`~biped_hill.gait.push_fraction`); None as ``feasible``.
    """

    cot_fh: np.ndarray
    f_max_fh: np.ndarray
    cot_f: np.ndarray
    f_max: np.ndarray
    x_b0: np.ndarray
    feasible: np.ndarray | None = None
    fh_push_fraction: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.cot_fh)

    @classmethod
    def concatenate(cls, parts) -> Evaluation:
        """One Evaluation of the candidates of ``parts`` in order."""
        parts = list(parts)
        join = lambda name: np.concatenate([getattr(p, name) for p in parts])  # noqa: E731
        judged = parts[0].feasible is not None
        return cls(
            *(join(n) for n in ("cot_fh", "f_max_fh", "cot_f", "f_max", "x_b0")),
            *((join("feasible"), join("fh_push_fraction")) if judged else ()),
        )


@dataclass(frozen=True)
class _Layer:
    """The Hill-independent half of one gait: plan, muscle-end forces, and the sharing (None for
    the paper's closed-form muscles)."""

    planned: object
    forces: list
    shares: tuple | None


class MuscleEvaluator:
    """COT_Fh and the peak contractile force of one gait for many Hill parameter sets.

    Parameters
    ----------
    robot, gait, geometry, sampling
    arrangement : str or None
        None (or "single" without ``sharing``): the paper's four closed-form muscles, the numbers
        of :func:`~biped_hill.gait.muscle_layer`; else a name of
        :data:`~biped_hill.actuation.ARRANGEMENTS`, scored as
        :func:`~biped_hill.gait.arrangement_layer` does (with its feasibility verdict).
    sharing : str or None
        The arrangement's sharing rule (default min-tension2).
    rules : FeasibilityRules, optional
        The feasibility rules of an arrangement's verdict.
    sites : SiteParams, optional
        The arrangement's sites.

    The plan and the muscle-end forces of the evaluator's own gait and geometry are computed once;
    other theta_knee values (a search over it) reuse a bounded cache of plans.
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
    ):
        from .actuation import SHARING_RULES
        from .actuation import arrangement as build

        self.robot, self.gait, self.geometry = robot, gait, geometry
        self.sampling = sampling or Sampling()
        self.rules = rules or FeasibilityRules()
        if sharing is not None and sharing not in SHARING_RULES:
            raise ParameterError("sharing", sharing, f"must be one of {', '.join(SHARING_RULES)}")
        if arrangement == "single" and sharing is None:
            arrangement = None
        self.arrangement, self.sites = arrangement, sites
        self.sharing = None if arrangement is None else (sharing or "min-tension2")
        if arrangement is None:
            self.names, self.tension_only = PAPER_MUSCLES, np.zeros(N_MUSCLES, dtype=bool)
        else:
            arr = build(arrangement, robot, geometry, sites)
            self.names, self.tension_only = arr.names, arr.tension_only
        self._solved = None
        self._plans: dict = {}
        self._own = None
        self.evaluations = 0

    @property
    def muscles(self) -> int:
        """m, the number of muscles."""
        return len(self.names)

    def _plan(self, theta_knee: float):
        if theta_knee not in self._plans:
            if self._solved is None:  # the template does not depend on theta_knee: solved once
                self._solved = solve_template(self.gait.template, self.robot.mass, self.sampling.ode_rtol)
            if len(self._plans) >= PLAN_CACHE:
                self._plans.clear()
            gait = replace(self.gait, theta_knee=theta_knee)  # anchor, clearance kept
            self._plans[theta_knee] = plan_gait(self.robot, gait, self.sampling, self._solved)
        return self._plans[theta_knee]

    def _layer(self, theta_knee: float, geometry: Geometry) -> _Layer:
        from .actuation import arrangement

        own = theta_knee == self.gait.theta_knee and geometry == self.geometry
        if own and self._own is not None:
            return self._own
        planned = self._plan(theta_knee)
        if self.arrangement is None:
            layer = _Layer(planned, phase_forces(self.robot, planned, geometry), None)
        else:
            arr = arrangement(self.arrangement, self.robot, geometry, self.sites)
            layer = _Layer(planned, *arrangement_forces(self.robot, planned, arr, self.sharing))
        if own:
            self._own = layer
        return layer

    def evaluate(self, hill: HillBatch, slack_offset=None, theta_knee=None, geometry=None) -> Evaluation:
        """Score P parameter sets.

        Parameters
        ----------
        hill : HillBatch of P sets (m muscles, or shared sets)
        slack_offset : (P, m) array or None
            Added to each set's default tendon slack lengths, m.
        theta_knee : float, rad, optional; geometry : Geometry, optional
            Instead of the evaluator's own.
        """
        layer = self._layer(self.gait.theta_knee if theta_knee is None else theta_knee, geometry or self.geometry)
        planned, forces, shares = layer.planned, layer.forces, layer.shares
        P = len(hill)
        phases, x_b0 = hill_phases(forces, hill, slack_offset)
        self.evaluations += P
        full = lambda v: np.full(P, float(v))  # noqa: E731
        if shares is None:
            peak_t = max(float(np.abs(f.tension).max()) for f in forces)
            work_f, work_fh = muscle_works(planned, phases)
            peak_fh = np.max([np.abs(pm.contractile.f_h).max(axis=(-2, -1)) for pm in phases], axis=0)
            scale = planned.weight * planned.plan.template.step_length
            return Evaluation(work_fh / scale, peak_fh, full(work_f / scale), full(peak_t), x_b0)
        s = arrangement_scores(planned, phases, shares, x_b0, hill, self.tension_only, self.rules)
        peak_fh = np.nanmax(np.abs(s.peak_fh), axis=-1)
        feasible = np.broadcast_to(s.feasible, (P,))
        return Evaluation(s.cot_fh, peak_fh, full(s.cot_f), full(s.f_max), x_b0, feasible, s.fh_push_fraction)

    def evaluate_candidates(self, candidates: Candidates) -> Evaluation:
        """Score decoded candidates: in one pass, or one at a time when their plans or geometries differ."""
        if not candidates.per_candidate_layer:
            return self.evaluate(candidates.hill, candidates.slack_offset)
        parts = []
        for s in range(len(candidates)):
            one = candidates.select(s)
            parts.append(
                self.evaluate(
                    one.hill,
                    one.slack_offset,
                    None if one.theta_knee is None else float(one.theta_knee[0]),
                    None if one.geometry is None else one.geometry[0],
                )
            )
        return Evaluation.concatenate(parts)

    def gait_result(self, hill: HillParams, theta_knee: float | None = None, geometry: Geometry | None = None):
        """The full gait layer at one parameter set: :func:`~biped_hill.gait.muscle_layer`'s
        GaitResult for the paper's muscles, :func:`~biped_hill.gait.arrangement_layer`'s
        ArrangementResult for an arrangement."""
        from .gait import muscle_layer

        planned = self._plan(self.gait.theta_knee if theta_knee is None else theta_knee)
        geometry = geometry or self.geometry
        if self.arrangement is None:
            return muscle_layer(self.robot, planned, geometry, hill, self.sampling, self.rules)
        return arrangement_layer(
            self.robot, planned, self.arrangement, geometry, hill, self.sharing, self.sites, self.rules
        )


@dataclass(frozen=True)
class MuscleOptimum:
    """The result of :func:`optimize_muscles`.

    Attributes
    ----------
    variables : dict name -> value (SI: k2 as log10 of N/m in the names log10_k2*, angles rad)
    hill : HillParams at the optimum (per muscle when searched so)
    slack_offset : ndarray (m,), m (zero unless searched)
    theta_knee : float, rad;  geometry : Geometry
        The gait's, or the optimized ones.
    cot_fh, f_max_fh : at the optimum (f_max_fh: largest |F_h|, N)
    cot_fh_table1, f_max_fh_table1 : with the gait's HillParams (Table 1 by default)
    cot_f, f_max : the bare force actuator (muscle ends)
    paper_claim_holds : bool
        k1 within 1 % of its range of the lower bound and k2 within 1 % (in log10) of the
        upper bound, for every muscle.
    evaluations, seed : int
    message : str
    generations : int
        Generations of the global search (differential evolution).
    hit_maxiter : bool
        The global search stopped at ``maxiter`` generations without converging.
    arrangement, sharing : str or None
        The muscle arrangement and its sharing rule; None: the paper's closed-form four muscles.
    muscles : tuple of str
        The muscles' names, in the order of the per-muscle values.
    x_b0 : ndarray (m,)
        Tendon slack lengths at the optimum, m.
    summary : ArrangementSummary or None
        For an arrangement: the full gait layer (:func:`~biped_hill.gait.arrangement_layer`) at
        the optimum, with its feasibility verdict and reasons, each muscle's peak strain and the
        fraction of the step in which a tension-only muscle's contractile element would push.
    """

    variables: dict
    hill: HillParams
    slack_offset: np.ndarray
    theta_knee: float
    geometry: Geometry
    cot_fh: float
    f_max_fh: float
    cot_fh_table1: float
    f_max_fh_table1: float
    cot_f: float
    f_max: float
    paper_claim_holds: bool
    evaluations: int
    seed: int
    space: SearchSpace = field(repr=False, default_factory=SearchSpace)
    message: str = ""
    generations: int = 0
    hit_maxiter: bool = False
    arrangement: str | None = None
    sharing: str | None = None
    muscles: tuple = PAPER_MUSCLES
    x_b0: np.ndarray | None = field(repr=False, default=None)
    summary: ArrangementSummary | None = field(repr=False, default=None)

    @property
    def gait_hill(self) -> HillParams:
        """The HillParams that give this optimum in a gait call: ``hill`` with the optimum's slack
        lengths when they were searched (the offsets are relative to the default ones)."""
        if not np.any(self.slack_offset):
            return self.hill
        return replace(self.hill, x_b0=tuple(float(x) for x in self.x_b0))

    def to_dict(self, version: str | None = None) -> dict:
        """The JSON object of ``biped-hill optimize --json`` (degrees for the angles).

        k1, k2, c1 and x_a0 are always lists of one number per muscle, shared or not. An
        arrangement adds its name, sharing rule, muscle names and its verdict at the optimum.
        """
        h = self.hill.arrays(len(self.muscles))
        out = {
            "k1": h["k1"],
            "k2": h["k2"],
            "c1": h["c1"],
            "x_a0": h["x_a0"],
            "slack_offset": list(self.slack_offset),
            "theta_knee_deg": math.degrees(self.theta_knee),
            "l_ex": self.geometry.l_ex,
            "theta_ex_knee_deg": math.degrees(self.geometry.theta_ex_knee),
            "theta_ex_hip_deg": math.degrees(self.geometry.theta_ex_hip),
            "cot_fh": self.cot_fh,
            "cot_fh_table1": self.cot_fh_table1,
            "cot_f": self.cot_f,
            "f_max_fh": self.f_max_fh,
            "f_max_fh_table1": self.f_max_fh_table1,
            "f_max": self.f_max,
            "paper_claim_holds": self.paper_claim_holds,
            "evaluations": self.evaluations,
            "seed": self.seed,
            "variables": self.variables,
            "message": self.message,
        }
        if self.arrangement is not None:
            s = self.summary
            out.update(
                arrangement=self.arrangement,
                sharing=self.sharing,
                muscles=list(self.muscles),
                x_b0=self.x_b0,
                peak_strain=s.peak_strain,
                fh_push_fraction=s.fh_push_fraction,
                feasible=s.feasible,
                infeasible_reasons=s.infeasible_reasons,
            )
        if version is not None:
            out["version"] = version
        return to_jsonable(out)


def _shared(hill: HillParams) -> HillParams:
    """The same parameter set with one value per field where all muscles share it."""
    one = lambda v: v[0] if isinstance(v, tuple) and len(set(v)) == 1 else v  # noqa: E731
    return HillParams(one(hill.k1), one(hill.k2), one(hill.c1), one(hill.x_a0), hill.x_b0, hill.convention)


def objective_values(space: SearchSpace, scores: Evaluation) -> np.ndarray:
    """What the optimizer minimizes for scored candidates, (P,): COT_Fh, plus the penalties of
    ``space.fh_max``, of the gait layer's infeasible verdict and of ``space.pull_only``; 1e6 where
    not finite."""
    cot = scores.cot_fh
    if space.fh_max is not None:
        cot = cot + 10.0 * np.maximum(0.0, scores.f_max_fh / space.fh_max - 1.0)
    if scores.feasible is not None:
        cot = np.where(scores.feasible, cot, cot + INFEASIBLE_PENALTY)
        if space.pull_only:  # graded: the less a contractile element pushes, the better
            cot = cot + INFEASIBLE_PENALTY * scores.fh_push_fraction.sum(axis=-1)
    return np.where(np.isfinite(cot), cot, 1e6)


def optimize_muscles(
    robot: Robot,
    gait: GaitParams | None = None,
    geometry: Geometry | None = None,
    hill: HillParams | None = None,
    space: SearchSpace | None = None,
    sampling: Sampling | None = None,
    seed: int = 0,
    maxiter: int = 200,
    popsize: int = 20,
    arrangement: str | None = None,
    sharing: str | None = None,
    rules: FeasibilityRules | None = None,
) -> MuscleOptimum:
    """Find the Hill parameters that minimize COT_Fh of a gait (see the module docstring).

    ``arrangement`` and ``sharing`` choose the muscles (:class:`MuscleEvaluator`; default the
    paper's four). For an arrangement, a candidate the gait layer finds infeasible under
    ``rules`` pays INFEASIBLE_PENALTY on its COT_Fh, so that a feasible optimum wins wherever one
    exists; with ``space.pull_only`` a candidate also pays INFEASIBLE_PENALTY times the summed
    fractions of the step in which its tension-only contractile elements push. The optimum's own
    verdict is in ``summary``.
    """
    check_type("robot", robot, Robot, optional=False)
    for name, value, cls in (
        ("gait", gait, GaitParams),
        ("geometry", geometry, Geometry),
        ("hill", hill, HillParams),
        ("space", space, SearchSpace),
        ("sampling", sampling, Sampling),
        ("rules", rules, FeasibilityRules),
    ):
        check_type(name, value, cls)
    gait, geometry, hill = gait or GaitParams(), geometry or Geometry(), hill or HillParams()
    space = space or SearchSpace()
    for name, value, lo in (("seed", seed, 0), ("maxiter", maxiter, 1), ("popsize", popsize, 1)):
        if isinstance(value, bool) or not isinstance(value, int) or value < lo:
            raise ParameterError(name, value, f"must be an integer >= {lo}")
    ev = MuscleEvaluator(robot, gait, geometry, sampling, arrangement, sharing, rules)
    m = ev.muscles
    hill.arrays(m)  # per-muscle values must match the arrangement, before any work
    variables = space.variables(m)
    n_pop = popsize * len(variables)  # differential evolution scores this many candidates at once
    n_time = 2 * ev.sampling.samples
    need = n_pop * n_time * BYTES_PER_CANDIDATE_SAMPLE * max(1, m // N_MUSCLES)
    check_memory("popsize", popsize, need, f"a population of {n_pop} candidates")

    def objective(x):
        return objective_values(space, ev.evaluate_candidates(decode(variables, hill, x, m, geometry)))

    box = minimize_box(objective, [v.bounds for v in variables], seed, maxiter, popsize)
    best = decode(variables, hill, box.x[:, None], m, geometry)
    theta_knee = gait.theta_knee if best.theta_knee is None else float(best.theta_knee[0])
    geo = geometry if best.geometry is None else best.geometry[0]
    at = ev.evaluate(best.hill, best.slack_offset, theta_knee, geo)
    table1 = ev.evaluate(table1_batch(hill, m), None, theta_knee, geo)
    found = best.hill.params(0) if space.per_muscle else _shared(best.hill.params(0))
    slack = np.zeros(m) if best.slack_offset is None else np.asarray(best.slack_offset[0])
    summary = None
    if ev.arrangement is not None:
        gait_hill = found if best.slack_offset is None else replace(found, x_b0=tuple(float(x) for x in at.x_b0[0]))
        summary = ev.gait_result(gait_hill, theta_knee, geo).summary
    return MuscleOptimum(
        variables={v.name: float(x) for v, x in zip(variables, box.x, strict=True)},
        hill=found,
        slack_offset=slack,
        theta_knee=theta_knee,
        geometry=geo,
        cot_fh=float(at.cot_fh[0]),
        f_max_fh=float(at.f_max_fh[0]),
        cot_fh_table1=float(table1.cot_fh[0]),
        f_max_fh_table1=float(table1.f_max_fh[0]),
        cot_f=float(at.cot_f[0]),
        f_max=float(at.f_max[0]),
        paper_claim_holds=paper_claim_holds(space, found),
        evaluations=box.evaluations,
        seed=seed,
        space=space,
        message=box.message,
        generations=box.generations,
        hit_maxiter=box.hit_maxiter,
        arrangement=ev.arrangement,
        sharing=ev.sharing,
        muscles=ev.names,
        x_b0=np.asarray(at.x_b0[0]),
        summary=summary,
    )


def table1_batch(hill: HillParams, muscles: int = N_MUSCLES) -> HillBatch:
    """``hill`` as a HillBatch of one set for ``muscles`` muscles."""
    return HillBatch(*(hill.arrays(muscles)[k][None] for k in HILL_FIELDS), convention=hill.convention)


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
        return HillBatch(col(k1), col(k2), col(c1), x_a0, convention=base.convention)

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
