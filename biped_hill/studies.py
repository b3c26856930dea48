"""The gaits the report compares beyond the sweep: the paper's Hill statements under each sign
convention, every muscle arrangement under both sharing rules (Table 1's parameters), the fair
comparison of the arrangements (each with its parameters searched under the strict rules,
:func:`fair_arrangement_study`); and the optimum's muscle layer under the study's arrangement.

Each function plans and scores gaits, then hands the numbers to :mod:`biped_hill.analysis`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .analysis import FREE_LENGTH_RATIO, ArrangementRow, muscle_names, paper_muscle
from .paper import PAPER


@dataclass(frozen=True)
class OptimumGait:
    """One planned gait's muscle layer under an arrangement.

    Attributes
    ----------
    result : GaitResult
        Under the arrangement.
    plain : GaitResult
        The same plan with the paper's four muscles (the stick figure); ``result`` itself when the
        arrangement is the paper's.
    summary : Summary
        ``result``'s summary.
    geometry : Geometry
    """

    result: object
    plain: object
    summary: object
    geometry: object


def optimum_layer(
    robot, planned, geometry, hill, sampling=None, arrangement="single", sharing="min-tension2", rules=None
) -> OptimumGait:
    """One planned gait's muscle layer under ``arrangement`` and ``sharing`` (an :class:`OptimumGait`)."""
    from .gait import muscle_layer

    plain = muscle_layer(robot=robot, planned=planned, geometry=geometry, hill=hill, sampling=sampling, rules=rules)
    same = arrangement == plain.arrangement.name  # the paper's muscles have one solution: any rule gives it
    result = (
        plain
        if same
        else muscle_layer(
            robot=robot,
            planned=planned,
            geometry=geometry,
            hill=hill,
            sampling=sampling,
            rules=rules,
            arrangement=arrangement,
            sharing=sharing,
        )
    )
    return OptimumGait(result, plain, result.summary, geometry)


def convention_study(
    robot, sampling=None, anchor="hip", optima=None, clearance=None, arrangement="single", sharing="min-tension2"
) -> object:
    """The paper's Hill statements under each convention at the paper's optimum gait (Table 1 muscles).

    Returns a :class:`~biped_hill.analysis.ConventionComparison`; ``optima`` maps each convention to its
    sweep's optimum, where the same quantities are computed too (under ``arrangement`` and ``sharing``,
    for the paper's muscle 1's counterpart, :func:`~biped_hill.analysis.paper_muscle`).
    """
    from .analysis import compare_conventions, hill_facts, stiffness_claim
    from .gait import muscle_layer, plan_gait
    from .optimize import MuscleEvaluator, optimize_muscles, sensitivity
    from .params import HILL_CONVENTIONS, GaitParams, Geometry, HillParams

    theta_knee, l_ex, knee, hip = PAPER["optimum"]
    gait = GaitParams.from_degrees(theta_knee, anchor=anchor, clearance=clearance)
    geometry = Geometry.from_degrees(l_ex, knee, hip)
    planned = plan_gait(robot=robot, gait=gait, sampling=sampling)
    evaluator = MuscleEvaluator(robot, gait, geometry, sampling)
    facts, claims, at_optimum = {}, {}, {}
    for name in HILL_CONVENTIONS:
        hill = replace(HillParams(), convention=name)
        facts[name] = hill_facts(
            muscle_layer(robot=robot, planned=planned, geometry=geometry, hill=hill, sampling=sampling)
        )
        found = optimize_muscles(robot=robot, gait=gait, geometry=geometry, hill=hill, sampling=sampling)
        claims[name] = stiffness_claim(sensitivity(evaluator, hill), found)
        best = (optima or {}).get(name)
        if best is not None:
            g, geo, h = best.params()
            g = replace(g, anchor=anchor, template=gait.template, clearance=gait.clearance)
            planned_best = plan_gait(robot=robot, gait=g, sampling=sampling)
            result = optimum_layer(robot, planned_best, geo, h, sampling, arrangement, sharing).result
            at_optimum[name] = hill_facts(result, paper_muscle(muscle_names(result)))
    return compare_conventions(facts, claims, dict(optima or {}), at_optimum)


def arrangement_study(robot, gaits: dict, sampling=None, hill=None, ratio: float = FREE_LENGTH_RATIO) -> list:
    """Every shipped arrangement at each gait, under each sharing rule that can differ: the
    arrangement's own rule where it has one solution (the paper's ``exact``), else every rule
    that applies to any arrangement.

    Parameters
    ----------
    gaits : dict of label -> (GaitParams, Geometry)
    hill : HillParams (default Table 1)
        For the paper's ``single`` arrangement as given; the new arrangements' muscles are
        shorter than Table 1's free length x_a0 = 0.25 m, so there each muscle's x_a0 is
        ``ratio`` times its length at the start of the step (the paper's 0.25 m is about half of
        its muscles' lengths), the rest of ``hill`` unchanged.

    Returns
    -------
    list of ArrangementRow
    """
    from .actuation import ARRANGEMENTS, SHARING_RULES, arrangement, path_kinematics
    from .gait import muscle_layer, plan_gait
    from .params import HillParams

    hill = hill or HillParams()
    rows = []
    for label, (gait, geometry) in gaits.items():
        planned = plan_gait(robot=robot, gait=gait, sampling=sampling)
        for name in ARRANGEMENTS:
            arr = arrangement(name, robot=robot, geometry=geometry)
            own = hill
            if not arr.labels:  # the new arrangements' muscles: x_a0 from their own lengths (see above)
                s0 = planned.plan.stance
                x_m0 = path_kinematics(robot, arr, s0.q[:1], s0.v[:1], s0.a[:1]).x_m[0]
                own = replace(hill, x_a0=tuple(float(x) for x in ratio * x_m0))
            one = not SHARING_RULES[arr.sharing].can_fail  # one solution: every rule gives it
            # the per-sample rules (pull-only, which needs the Hill parameters, is not compared here yet)
            per_sample = [r for r, rule in SHARING_RULES.items() if rule.can_fail and not rule.needs_hill]
            rules = [arr.sharing] if one else per_sample
            for rule in rules:
                r = muscle_layer(
                    robot=robot,
                    planned=planned,
                    geometry=geometry,
                    hill=own,
                    sampling=sampling,
                    rules=None,
                    arrangement=name,
                    sharing=rule,
                )
                rows.append(ArrangementRow(label, name, len(r.arrangement), rule, r.summary))
    return rows


@dataclass(frozen=True)
class FairBudget:
    """The bounded search of the fair arrangement comparison (:func:`fair_arrangement_study`).

    Parameters
    ----------
    maxiter : int
        Generations of differential evolution, >= 1. Default 5.
    popsize : int
        Population per variable, >= 1. Default 5 (three variables: 15 candidates a generation).
    seed : int
        >= 0. Default 0.
    """

    maxiter: int = 5
    popsize: int = 5
    seed: int = 0

    def __post_init__(self):
        from .errors import ParameterError

        for name in ("maxiter", "popsize", "seed"):
            value, lo = getattr(self, name), 0 if name == "seed" else 1
            if isinstance(value, bool) or not isinstance(value, int) or value < lo:
                raise ParameterError(name, value, f"must be an integer >= {lo}")


def _scored(robot, planned, geometry, hill, sampling, rules, name, sharing):
    from .gait import muscle_layer

    return muscle_layer(
        robot=robot,
        planned=planned,
        geometry=geometry,
        hill=hill,
        sampling=sampling,
        rules=rules,
        arrangement=name,
        sharing=sharing,
    ).summary


def fair_arrangement_study(robot, gaits: dict, sampling=None, budget=None, ratio: float = FREE_LENGTH_RATIO) -> list:
    """Every shipped arrangement at each gait, compared under one set of strict rules.

    Each gait is planned under the physical preset (:data:`~biped_hill.params.PHYSICAL`: COM anchor,
    2 cm swing-toe clearance), so that the plan itself meets the strict rules, and every muscle is
    judged by them (tendon strain, fibre strain, push impulse, moment arms, slack lengths), with one
    tendon slack length per physical muscle (:data:`~biped_hill.params.PHYSICAL_SLACK`) and the
    physical Hill convention. Per gait the rows are (:class:`~biped_hill.analysis.FairRow`):

    - the paper's four muscles with Table 1's parameters (labelled "Table 1");
    - for each tension-only arrangement, Table 1's k1 and c1 with each muscle's k2 by the tendon rule
      ``equal-joint-stiffness`` (the joints as stiff as the paper's muscles make them: the
      like-for-like row), shared by the arrangement's per-sample rule (min-tension2);
    - for each arrangement, k1, k2 and c1 (one set) searched under the strict rules by
      :func:`~biped_hill.optimize.optimize_muscles` within ``budget`` (:class:`FairBudget`), with
      the arrangement's per-sample sharing rule, and then scored with the rule that suits it:
      ``exact`` for the paper's push-pull muscles, ``pull-only`` (the whole-step sharing that keeps
      every contractile element pulling) for tension-only ones.

    x_a0 is Table 1's 0.25 m for the paper's muscles and ``ratio`` times each muscle's length at the
    start of the step for the others (as :func:`arrangement_study`); it is not searched (under the
    slack rule "muscle" it moves only the fibre strain, never a cost).

    Parameters
    ----------
    gaits : dict of label -> (GaitParams, Geometry)
        The gaits' points (their anchor and clearance are replaced by the preset's).

    Returns
    -------
    list of FairRow
    """
    import warnings

    from .actuation import ARRANGEMENTS, arrangement, path_kinematics, with_tendon_rule
    from .analysis import FairRow
    from .gait import plan_gait
    from .optimize import InertVariableWarning, SearchSpace, optimize_muscles
    from .params import PHYSICAL, PHYSICAL_BODY, PHYSICAL_SLACK, FeasibilityRules, HillParams

    budget = budget or FairBudget()
    rules = FeasibilityRules(strict=PHYSICAL["strict"])
    base = HillParams(slack=PHYSICAL_SLACK)
    space = SearchSpace(free_c1=True)
    rows = []
    for label, (gait, geometry) in gaits.items():
        gait = replace(gait, anchor=PHYSICAL["anchor"], clearance=PHYSICAL["clearance"], **PHYSICAL_BODY)
        planned = plan_gait(gait, sampling, robot=robot)
        for name in ARRANGEMENTS:
            arr = arrangement(name, geometry, robot=robot)
            n, own = len(arr), arr.sharing
            row = dict(gait=label, arrangement=name, n_muscles=n)
            hill = base
            if not arr.labels:  # x_a0 from the muscles' own lengths (see above)
                s0 = planned.plan.stance
                x_m0 = path_kinematics(robot, arr, s0.q[:1], s0.v[:1], s0.a[:1]).x_m[0]
                hill = replace(base, x_a0=tuple(float(x) for x in ratio * x_m0))
            suits = "pull-only" if np.any(arr.tension_only) else own
            if arr.labels:
                summary = _scored(robot, planned, geometry, hill, sampling, rules, name, own)
                rows.append(FairRow(**row, parameters="Table 1", sharing=own, hill=hill, summary=summary))
            else:
                like = with_tendon_rule(
                    "equal-joint-stiffness",
                    robot=robot,
                    planned=planned,
                    geometry=geometry,
                    hill=hill,
                    arrangement_name=name,
                )
                summary = _scored(robot, planned, geometry, like, sampling, rules, name, own)
                rows.append(FairRow(**row, parameters="equal joint stiffness", sharing=own, hill=like, summary=summary))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", InertVariableWarning)
                found = optimize_muscles(
                    gait,
                    geometry,
                    hill,
                    robot=robot,
                    space=space,
                    sampling=sampling,
                    seed=budget.seed,
                    maxiter=budget.maxiter,
                    popsize=budget.popsize,
                    arrangement=name,
                    sharing=own,
                    rules=rules,
                )
            best = found.gait_hill
            summary = (
                found.summary if suits == own else _scored(robot, planned, geometry, best, sampling, rules, name, suits)
            )
            rows.append(
                FairRow(
                    **row,
                    parameters="optimized",
                    sharing=suits,
                    hill=best,
                    summary=summary,
                    searched_with=own,
                    evaluations=found.evaluations,
                )
            )
    return rows
