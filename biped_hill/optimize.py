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
import sys
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from . import space as _space
from .costs import DEFAULT_OBJECTIVE, CostModel, cost_model
from .display import short_repr, value_text
from .errors import ParameterError, PlanError
from .evaluator import (
    Evaluation,
    MuscleEvaluator,
    Sensitivity,
    sensitivity,
    table1_batch,
)
from .gait import Summary
from .jsonio import to_jsonable
from .limits import check_memory
from .model import Robot, robot_or_shipped
from .params import (
    N_MUSCLES,
    FeasibilityRules,
    GaitParams,
    Geometry,
    HillParams,
    Sampling,
    TemplateParams,
    check_type,
)
from .search import (
    CLAIM_TOL,
    BoxResult,
    Candidates,
    SearchSpace,
    Variable,
    decode,
    encode,
    minimize_box,
    paper_claim_holds,
    search_evaluations,
)
from .units import degrees

__all__ = [
    "CLAIM_TOL",
    "BoxResult",
    "Candidates",
    "Evaluation",
    "InertVariableWarning",
    "MuscleEvaluator",
    "MuscleOptimum",
    "SearchSpace",
    "Sensitivity",
    "Variable",
    "decode",
    "encode",
    "inert_variables",
    "minimize_box",
    "objective_values",
    "optimize_muscles",
    "paper_claim_holds",
    "sensitivity",
    "table1_batch",
]

BYTES_PER_CANDIDATE_SAMPLE = 80  # peak memory of scoring one candidate of 4 muscles, per time sample (measured: ~65)
SEED_MAX = 2**32 - 1  # numpy's legacy seed range, which scipy's differential evolution takes
INFEASIBLE_PENALTY = 1.0e3  # added to the COT_Fh of a candidate the gait layer finds infeasible


@dataclass(frozen=True)
class MuscleOptimum:
    """The result of :func:`optimize_muscles`.

    Attributes
    ----------
    variables : dict name -> value (SI: k2 as log10 of N/m in the names log10_k2*, angles rad)
    hill : HillParams at the optimum (per muscle when searched so)
    slack_offset : ndarray (m,), m (zero unless searched)
    theta_knee : float, rad;  geometry : Geometry;  template : TemplateParams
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
    arrangement, sharing : str
        The muscle arrangement and its sharing rule (default "single", the paper's four muscles,
        shared "exact").
    muscles : tuple of str
        The muscles' names, in the order of the per-muscle values.
    x_b0 : ndarray (m,)
        Tendon slack lengths at the optimum, m.
    objective : (model, level)
        What was minimized (default ``("work", "contractile")``: COT_Fh).
    cost : float
        The objective's cost at the optimum (``cot_fh`` for the default).
    space : SearchSpace
        What was searched.
    summary : Summary or None
        The full gait layer (:func:`~biped_hill.gait.muscle_layer`) at the optimum, with its
        feasibility verdict and reasons (``feasible`` False: the search found no feasible
        candidate), each muscle's peak strain and the fraction of the step in which a
        tension-only muscle's contractile element would push.
    """

    def __repr__(self) -> str:
        """The optimum's Hill parameters and costs only (every field is an attribute)."""
        h = self.hill
        rows = [
            ("k1", value_text(h.k1)),
            ("k2", value_text(h.k2)),
            ("cot_fh", f"{self.cot_fh:.4f}"),
            ("cot_fh_table1", f"{self.cot_fh_table1:.4f}"),
            ("cot_f", f"{self.cot_f:.4f}"),
            ("feasible", value_text(None if self.summary is None else self.summary.feasible)),
            ("arrangement", self.arrangement),
            ("paper_claim_holds", str(self.paper_claim_holds)),
            ("evaluations", str(self.evaluations)),
        ]
        return short_repr("MuscleOptimum", rows)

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
    arrangement: str = "single"
    sharing: str = "exact"
    muscles: tuple = ("knee_1", "hip_1", "hip_2", "knee_2")
    x_b0: np.ndarray | None = field(repr=False, default=None)
    summary: Summary | None = field(repr=False, default=None)
    template: TemplateParams = field(default_factory=TemplateParams)
    objective: tuple = ("work", "contractile")
    cost: float | None = None

    @property
    def gait_hill(self) -> HillParams:
        """The HillParams that give this optimum in a gait call: ``hill`` with the optimum's slack
        lengths when they were searched (the offsets are relative to the default ones)."""
        if not np.any(self.slack_offset):
            return self.hill
        return replace(self.hill, x_b0=tuple(float(x) for x in self.x_b0))

    def to_dict(self, version: str | None = None) -> dict:
        """The JSON object of ``biped-hill optimize --json`` (degrees for the angles).

        k1, k2, c1 and x_a0 are always lists of one number per muscle, shared or not; then the
        arrangement's name, sharing rule, muscle names and the gait layer's verdict at the optimum.
        """
        h = self.hill.arrays(len(self.muscles))
        out = {
            "k1": h["k1"],
            "k2": h["k2"],
            "c1": h["c1"],
            "x_a0": h["x_a0"],
            "slack_offset": list(self.slack_offset),
            "theta_knee_deg": degrees(self.theta_knee),
            "l_ex": self.geometry.l_ex,
            "theta_ex_knee_deg": degrees(self.geometry.theta_ex_knee),
            "theta_ex_hip_deg": degrees(self.geometry.theta_ex_hip),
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
        searched = {_space.axis(v.parameter) for v in self.space.variables(len(self.muscles)) if v.parameter != "slack"}
        for a in sorted(searched, key=_space.AXES.index):  # the searched template axes (theta0 in degrees)
            if a.owner == "template":
                out[a.name + ("_deg" if a.angle else "")] = a.shown(getattr(self.template, a.field))
        if self.summary is not None:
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
        if tuple(self.objective) != DEFAULT_OBJECTIVE:  # the default record stays as it was
            out["objective"] = {"model": self.objective[0], "level": self.objective[1]}
            out["cost"] = self.cost
        if version is not None:
            out["version"] = version
        return to_jsonable(out)


def _shared(hill: HillParams) -> HillParams:
    """The same parameter set with one value per field where all muscles share it."""
    one = lambda v: v[0] if isinstance(v, tuple) and len(set(v)) == 1 else v  # noqa: E731
    return replace(hill, k1=one(hill.k1), k2=one(hill.k2), c1=one(hill.c1), x_a0=one(hill.x_a0))


def objective_values(space: SearchSpace, scores: Evaluation) -> np.ndarray:
    """What the optimizer minimizes for scored candidates, (P,): the evaluator's cost (COT_Fh by
    default), plus the penalties of ``space.fh_max``, of the gait layer's infeasible verdict and
    of ``space.pull_only``; 1e6 where not finite."""
    cot = scores.cost
    if space.fh_max is not None:
        cot = cot + 10.0 * np.maximum(0.0, scores.f_max_fh / space.fh_max - 1.0)
    cot = np.where(scores.feasible, cot, cot + INFEASIBLE_PENALTY)
    if space.pull_only:  # graded: the less a contractile element pushes, the better
        cot = cot + INFEASIBLE_PENALTY * scores.fh_push_fraction.sum(axis=-1)
    return np.where(np.isfinite(cot), cot, 1e6)


class InertVariableWarning(UserWarning):
    """A searched variable that cannot change the objective (:func:`inert_variables`)."""


# the slack rules under which x_a - x_a0 does not depend on x_a0 (x_b0 carries -x_a0 along)
X_A0_INERT_SLACK = ("role", "muscle")


def inert_variables(
    space: SearchSpace,
    hill: HillParams,
    cost: str = "work",
    cost_level: str = "contractile",
    *,
    arrangement: str | None = None,
    sharing: str | None = None,
    robot: Robot | None = None,
) -> list[str]:
    """Why searched variables of ``space`` cannot change the cost ``cost`` at ``cost_level``
    (default COT_Fh) at ``hill`` (one line each; empty: none); such a variable can move only the
    verdict (the strains), never the cost.

    - Under the slack rules "role" and "muscle" the default slack length carries -x_a0, so
      ``x_a - x_a0 = x_m - x_m(0) - (F - F(0)) / k2`` (role) does not depend on x_a0, for every
      cost model without per-muscle parameters (``minetti-alexander`` reads x_a0 for its vmax).
    - At the joints and (unless the sharing rule reads the Hill parameters, as ``pull-only``
      does) at the muscle ends no Hill parameter (k1, k2, c1, x_a0, slack offsets) enters the cost.
    - At the joints no geometry field enters the cost (the joint torques do not depend on it).
    - A geometry field that moves no site of ``arrangement`` (the extension angles of the
      antagonist and bi-articular muscles; :func:`~biped_hill.actuation.inert_geometry_fields`,
      checked when ``robot`` is given) changes nothing at all.
    """
    from .actuation import SHARING_RULES, inert_geometry_fields
    from .actuation import arrangement as build
    from .search import GEOMETRY_PARAMETERS, MUSCLE_PARAMETERS

    out = []
    model = cost_model(cost)
    binds = type(model).bind is not CostModel.bind
    searched = {v.parameter for v in space.variables()}
    if space.free_x_a0 and hill.x_b0 is None and hill.slack in X_A0_INERT_SLACK and not binds:
        out.append(
            f"x_a0 cannot change COT_Fh under the slack rule {hill.slack!r} (x_a - x_a0 does not depend on it; "
            "it moves only the strains): use slack 'strain' or give x_b0 to make it a muscle parameter"
        )
    rule = sharing
    if rule is None and robot is not None:
        rule = build(arrangement or "single", robot=robot).sharing
    reads_hill = rule is not None and SHARING_RULES[rule].needs_hill
    if cost_level == "joint" or (cost_level == "muscle_end" and not reads_hill):
        hill_vars = [p for p in MUSCLE_PARAMETERS if p in searched]
        out.append(
            f"{', '.join(hill_vars)} cannot change a cost at the {cost_level} level (no Hill parameter enters "
            "it; they move only the verdict): search the contractile level"
        )
    geometry = [p for p in GEOMETRY_PARAMETERS if p in searched]
    if geometry and cost_level == "joint":
        out.append(
            f"{', '.join(geometry)} cannot change a cost at the joint level (the joint torques do not depend on it)"
        )
    elif geometry and robot is not None:
        idle = [p for p in geometry if p in inert_geometry_fields(arrangement or "single", robot)]
        if idle:
            out.append(
                f"{', '.join(idle)} cannot change anything under the {arrangement} arrangement (they move no "
                "muscle site): search the other geometry fields only"
            )
    return out


def optimize_muscles(
    gait: GaitParams | None = None,
    geometry: Geometry | None = None,
    hill: HillParams | None = None,
    *,
    robot: Robot | None = None,
    space: SearchSpace | None = None,
    sampling: Sampling | None = None,
    seed: int = 0,
    maxiter: int = 200,
    popsize: int = 20,
    arrangement: str | None = None,
    sharing: str | None = None,
    rules: FeasibilityRules | None = None,
    cost: str = "work",
    cost_level: str = "contractile",
    progress: bool | None = False,
) -> MuscleOptimum:
    """Find the Hill parameters that minimize COT_Fh of a gait (see the module docstring), or the
    cost of the model ``cost`` at ``cost_level`` (:mod:`biped_hill.costs`; a model undefined
    there under ``hill``'s convention is refused before any work).

    ``arrangement`` and ``sharing`` choose the muscles (:class:`MuscleEvaluator`; default the
    paper's four). For every arrangement, a candidate the gait layer finds infeasible under
    ``rules`` pays INFEASIBLE_PENALTY on its COT_Fh, so that a feasible optimum wins wherever one
    exists; with ``space.pull_only`` a candidate also pays INFEASIBLE_PENALTY times the summed
    fractions of the step in which its tension-only contractile elements push. The optimum's own
    verdict is in ``summary`` (infeasible: no feasible candidate was found). A searched variable
    that cannot change COT_Fh (:func:`inert_variables`) is searched but flagged by an
    :class:`InertVariableWarning`. ``robot``: the model (default: the shipped biped5). The search
    scores at most the two counts of :func:`~biped_hill.search.search_evaluations` candidates
    (``maxiter`` and ``popsize`` bound both stages); ``progress``: a tqdm bar of them on stderr (None: only
    when stderr is a terminal; default False).
    """
    robot = robot_or_shipped(robot)
    _check_inputs(robot, gait, geometry, hill, space, sampling, rules, seed, maxiter, popsize)
    gait, geometry, hill = gait or GaitParams(), geometry or Geometry(), hill or HillParams()
    space = space or SearchSpace()
    cost_model(cost).check(cost_level, hill.convention)
    for why in inert_variables(space, hill, cost, cost_level, arrangement=arrangement, sharing=sharing, robot=robot):
        warnings.warn(why, InertVariableWarning, stacklevel=2)
    ev = MuscleEvaluator(robot, gait, geometry, sampling, arrangement, sharing, rules, cost=cost, cost_level=cost_level)
    _plan_fixed_gait(ev, space, gait)
    variables = _search_variables(ev, space, hill, popsize)
    m = ev.muscles

    def objective(x):
        return objective_values(space, ev.evaluate_candidates(decode(variables, hill, x, m, geometry, gait.template)))

    from tqdm import tqdm

    bar = tqdm(
        total=sum(search_evaluations(len(variables), maxiter, popsize)),
        unit="candidate",
        desc="optimize",
        disable=(None if progress is None else not progress),
        file=sys.stderr,
    )
    with bar:
        box = minimize_box(objective, [v.bounds for v in variables], seed, maxiter, popsize, progress=bar.update)
    return _optimum(ev, space, variables, box, gait, geometry, hill, seed)


def _check_inputs(robot, gait, geometry, hill, space, sampling, rules, seed, maxiter, popsize) -> None:
    """Raise ParameterError for an input of :func:`optimize_muscles` of the wrong type or range."""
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
    for name, value, lo in (("seed", seed, 0), ("maxiter", maxiter, 1), ("popsize", popsize, 1)):
        if isinstance(value, bool) or not isinstance(value, int) or value < lo:
            raise ParameterError(name, value, f"must be an integer >= {lo}")
    if seed > SEED_MAX:
        raise ParameterError("seed", seed, f"must be at most 2**32 - 1 = {SEED_MAX} (the generator's seed range)")


def _plan_fixed_gait(ev: MuscleEvaluator, space: SearchSpace, gait: GaitParams) -> None:
    """Plan the gait once before the search when the search does not move it: a gait that cannot be
    planned is a ParameterError naming why, before any work (not an error inside the search)."""
    from .search import GAIT_PARAMETERS, TEMPLATE_PARAMETERS

    if space._freed() & set(GAIT_PARAMETERS + TEMPLATE_PARAMETERS):
        return
    try:
        ev._plan(gait.theta_knee)
    except PlanError as exc:
        raise ParameterError(
            "gait", gait, f"cannot be planned: {exc}", f"theta_knee {math.degrees(gait.theta_knee):g} deg"
        ) from None


def _search_variables(ev: MuscleEvaluator, space: SearchSpace, hill: HillParams, popsize: int) -> tuple[Variable, ...]:
    """The search variables of ``space`` for the evaluator's muscles, once the search is checked to fit them.

    Raises ParameterError, before any work, if ``space.pull_only`` has no tension-only muscle,
    if per-muscle values of ``hill`` do not match the arrangement, or if a population of
    ``popsize`` times the number of variables would not fit in memory.
    """
    if space.pull_only and not np.any(ev.tension_only):
        raise ParameterError("pull_only", True, f"needs tension-only muscles; arrangement {ev.arrangement} has none")
    m = ev.muscles
    hill.arrays(m)  # per-muscle values must match the arrangement, before any work
    variables = space.variables(m)
    n_pop = popsize * len(variables)  # differential evolution scores this many candidates at once
    n_time = 2 * ev.sampling.samples
    need = n_pop * n_time * BYTES_PER_CANDIDATE_SAMPLE * max(1, m // N_MUSCLES)
    check_memory("popsize", popsize, need, f"a population of {n_pop} candidates")
    return variables


def _optimum(
    ev: MuscleEvaluator,
    space: SearchSpace,
    variables: tuple[Variable, ...],
    box: BoxResult,
    gait: GaitParams,
    geometry: Geometry,
    hill: HillParams,
    seed: int,
) -> MuscleOptimum:
    """The MuscleOptimum of a finished search: its best candidate scored, with Table 1 and by the gait layer."""
    m = ev.muscles
    best = decode(variables, hill, box.x[:, None], m, geometry, gait.template)
    theta_knee = gait.theta_knee if best.theta_knee is None else float(best.theta_knee[0])
    geo = geometry if best.geometry is None else best.geometry[0]
    template = gait.template if best.template is None else best.template[0]
    at = ev.evaluate(best.hill, best.slack_offset, theta_knee, geo, template)
    table1 = ev.evaluate(table1_batch(hill, m), None, theta_knee, geo, template)
    found = best.hill.params(0) if space.per_muscle else _shared(best.hill.params(0))
    slack = np.zeros(m) if best.slack_offset is None else np.asarray(best.slack_offset[0])
    gait_hill = found if best.slack_offset is None else replace(found, x_b0=tuple(float(x) for x in at.x_b0[0]))
    summary = ev.gait_result(gait_hill, theta_knee, geo, template).summary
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
        template=template,
        objective=ev.objective,
        cost=float(at.cost[0]),
    )
