"""The actuations ``biped-hill compare`` weighs against each other, as data chosen by name.

An :class:`Actuation` names an arrangement of :mod:`biped_hill.actuation` and the sharing rule
that suits it, the level its cost is priced at (:data:`~biped_hill.costs.LEVELS`), whether its
Hill parameters are search variables (and the Hill rules of the verdict apply), the geometry
axes that move one of its sites, and its default cost model. :func:`judged` gives the package's
one verdict (:mod:`biped_hill.feasibility`) restricted to the rules that concern the actuation:
ideal joint motors have no muscles, so only the plan's rules (lift-off and the strict rules of
the plan) judge them; push-pull actuators without Hill are also judged by their moment arms and
sharing; the Hill muscles by every rule.

Sharing: the tension-only arrangements share by ``min-tension2`` (per sample; a contractile
element that pushes is then refused by the strict ``push`` rule, so the search must find Hill
parameters under which none pushes). The whole-step ``pull-only`` rule, which keeps every
F_h >= 0 by construction, costs about 13 s per gait (measured on this machine: a co-optimization
scores hundreds of gaits) and is not used.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..costs import LEVELS, cost_model
from ..errors import ParameterError
from ..feasibility import Verdict

# the verdict's per-muscle masks of the Hill model (meaningless without one)
HILL_MASKS = ("slack", "strain", "fibre", "push", "jump")  # a tension jump needs an impulsive contractile force
# the verdict's masks of the muscles' paths and sharing
MUSCLE_MASKS = ("moment_arm", "sharing", "unphysical", "tension")
GEOMETRY = ("l_ex", "theta_ex_knee", "theta_ex_hip")


@dataclass(frozen=True, kw_only=True)
class Actuation:
    """One way to drive the joints.

    Parameters
    ----------
    name : str
        The name on the command line (``--actuations``).
    label : str
        What it is, for the figure and the report.
    arrangement : str
        A name of :data:`~biped_hill.actuation.ARRANGEMENTS`.
    sharing : str
        A name of :data:`~biped_hill.actuation.SHARING_RULES`.
    level : str
        Where its energy is priced: one of :data:`~biped_hill.costs.LEVELS`.
    hill : bool
        Its Hill parameters (k1, k2, c1, x_a0) are searched and the Hill rules judge it.
    muscles : bool
        It has muscles (their paths and sharing are judged); False: ideal joint motors.
    geometry : tuple of str
        The geometry axes (:data:`biped_hill.space.AXES`) that move one of its sites.
    cost : str
        Its default cost model (:data:`~biped_hill.costs.COST_MODELS`).
    """

    name: str
    label: str
    arrangement: str
    sharing: str
    level: str
    hill: bool
    muscles: bool
    geometry: tuple
    cost: str

    def __post_init__(self):
        from ..actuation import ARRANGEMENTS, SHARING_RULES

        if self.arrangement not in ARRANGEMENTS:
            raise ParameterError("arrangement", self.arrangement, f"must be one of {', '.join(ARRANGEMENTS)}")
        if self.sharing not in SHARING_RULES:
            raise ParameterError("sharing", self.sharing, f"must be one of {', '.join(SHARING_RULES)}")
        if self.level not in LEVELS:
            raise ParameterError("level", self.level, f"must be one of {', '.join(LEVELS)}")
        if not set(self.geometry) <= set(GEOMETRY):
            raise ParameterError("geometry", self.geometry, f"must be axes among {', '.join(GEOMETRY)}")
        cost_model(self.cost).check(self.level)
        if self.level not in self.levels:
            raise ParameterError("level", self.level, f"is not a level of this actuation ({', '.join(self.levels)})")

    @property
    def levels(self) -> tuple[str, ...]:
        """The levels it has (of :data:`~biped_hill.costs.LEVELS`): the joints always, the muscle
        ends where it has muscles, the contractile elements where they are Hill muscles. At the
        others the gait layer's numbers belong to the muscles it is run with, not to it."""
        return tuple(
            level for level, has in (("joint", True), ("muscle_end", self.muscles), ("contractile", self.hill)) if has
        )

    @property
    def judged_by(self) -> str:
        """The rules :func:`judged` keeps for it, in words (from the same two flags)."""
        if not self.muscles:
            return "the plan's rules only (no muscles)"
        if not self.hill:
            return "the plan's rules and the muscles' paths and sharing (no Hill rules)"
        return "every rule"

    @property
    def cost_kind(self) -> str:
        """What kind of cost it is, for a figure's label: the level's words."""
        return {
            "joint": "joint work",
            "muscle_end": "muscle-end work",
            "contractile": "contractile-element work",
        }[self.level]


# the energy budget's terms of the Hill model (the damper, the springs, the contractile balance):
# an actuation without Hill muscles has none of them
HILL_BUDGET = (
    "dissipation",
    "tendon_stored",
    "tendon_returned",
    "tendon_change",
    "spring_stored",
    "spring_returned",
    "spring_change",
    "takeoff_jump",
    "elastic_change",
    "tendon_share",
    "residual",
    "parts",
)


def own_levels(act: Actuation, costs: dict | None, budget: dict | None) -> tuple[dict | None, dict | None]:
    """A gait's costs (``{model: {level: value}}``) and energy budget (its ``to_dict``) with only
    what belongs to ``act``: its :attr:`~Actuation.levels`, and the budget's Hill terms only for
    Hill muscles (the muscle-end balance only where it has muscles)."""
    if costs is not None:
        costs = {m: {lv: v for lv, v in by.items() if lv in act.levels} for m, by in costs.items()}
        costs = {m: by for m, by in costs.items() if by}
    if budget is not None and not act.hill:
        drop = set(HILL_BUDGET) | (set() if act.muscles else {"muscle_end_residual"})
        budget = {
            k: ({lv: x for lv, x in v.items() if lv in act.levels} if isinstance(v, dict) else v)
            for k, v in budget.items()
            if k not in drop
        }
    return costs, budget


ACTUATIONS = {
    a.name: a
    for a in (
        Actuation(
            name="motors",
            label="ideal joint torque motors",
            arrangement="single",
            sharing="exact",
            level="joint",
            hill=False,
            muscles=False,
            geometry=(),
            cost="joule",
        ),
        Actuation(
            name="push-pull",
            label="the paper's four push-pull actuators, no Hill",
            arrangement="single",
            sharing="exact",
            level="muscle_end",
            hill=False,
            muscles=True,
            geometry=GEOMETRY,
            cost="margaria",
        ),
        Actuation(
            name="hill",
            label="the paper's four Hill muscles",
            arrangement="single",
            sharing="exact",
            level="contractile",
            hill=True,
            muscles=True,
            geometry=GEOMETRY,
            cost="margaria",
        ),
        Actuation(
            name="antagonist",
            label="tension-only Hill antagonists (8)",
            arrangement="antagonist",
            sharing="min-tension2",
            level="contractile",
            hill=True,
            muscles=True,
            geometry=("l_ex",),
            cost="margaria",
        ),
        Actuation(
            name="biarticular",
            label="tension-only Hill antagonists and bi-articular muscles (12)",
            arrangement="biarticular",
            sharing="min-tension2",
            level="contractile",
            hill=True,
            muscles=True,
            geometry=("l_ex",),
            cost="margaria",
        ),
    )
}


def actuation(name) -> Actuation:
    """The actuation called ``name`` (an Actuation passes through); ParameterError naming the choices."""
    if isinstance(name, Actuation):
        return name
    if not isinstance(name, str) or name not in ACTUATIONS:
        raise ParameterError("actuation", name, f"must be one of {', '.join(ACTUATIONS)}")
    return ACTUATIONS[name]


def judged(v: Verdict, act: Actuation) -> Verdict:
    """The verdict ``v`` of one gait with the rules that do not concern ``act`` cleared: the Hill
    rules for an actuation without Hill, and the muscles' for one without muscles."""
    cleared = (() if act.hill else HILL_MASKS) + (() if act.muscles else MUSCLE_MASKS)
    return dataclasses.replace(v, **{name: np.zeros_like(getattr(v, name)) for name in cleared})


def violation(v: Verdict, summary, rules) -> float:
    """How far a gait is from feasible by its (judged) verdict: 0 exactly when ``v.feasible``,
    else a positive sum of the rules' excesses (strain, fibre strain and push impulse beyond their
    limits, the tension beyond its limit relative to it, friction beyond mu, a negative stance ground
    reaction, a toe below the ground) and counts (moment arms, sharing samples, tension jumps, the
    plan's strict rules, unphysical numbers)."""
    total = float(np.count_nonzero(v.moment_arm)) + float(np.sum(np.where(v.sharing, v.sharing_count, 0)))
    if v.lift_off:
        total += 1.0 + max(0.0, -v.grf_min) / 100.0
    if v.plan_reasons:
        total += 0.1 * len(v.plan_reasons)
        if np.isfinite(summary.max_friction_ratio):
            total += max(0.0, summary.max_friction_ratio - rules.mu)
        else:
            total += 1.0
        total += 10.0 * max(0.0, -summary.min_stance_swing_toe_height, -summary.min_flight_toe1_height)
        total += max(0.0, -summary.touchdown_impulse[1])
    total += float(np.count_nonzero(v.slack))
    excess = lambda x, lim: np.where(np.isfinite(x), np.maximum(np.abs(x) - lim, 0.0), 1.0)  # noqa: E731
    total += float(np.sum(np.where(v.strain, 1e-3 + excess(v.strain_max, v.max_strain), 0.0)))
    total += float(np.sum(np.where(v.fibre, 1e-3 + excess(v.fibre_max, v.max_fibre_strain), 0.0)))
    total += float(np.sum(np.where(v.push, 1e-3 + excess(v.push_impulse, v.max_push_impulse), 0.0)))
    total += float(np.sum(np.where(v.tension, 1e-3 + excess(v.tension_peak, v.tension_limit) / v.tension_limit, 0.0)))
    total += float(np.count_nonzero(v.jump))
    total += 10.0 * float(np.any(v.unphysical))
    return total
