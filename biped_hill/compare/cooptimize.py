"""One (speed, actuation) co-optimization: the cheapest gait and actuation parameters together.

The variables (:func:`variables`): the template at the speed (touch-down leg angle theta0 and
length r0, vertical touch-down speed zd0; the horizontal touch-down speed xd0 follows from
:func:`~biped_hill.speed.at_speed`), the swing knee theta_knee, the geometry axes that move one
of the actuation's sites, and for a Hill actuation the muscle parameters shared by its muscles
(k1, log10 k2, c1) and the fibre fraction f: each muscle's x_a0 is f times its own length at
the step's first instant (x_a0 changes no cost under the slack rules "role" and "muscle" but
moves the tendon slack length and the fibre strain, strict rules; one x_a0 shared by muscles of
different lengths leaves the short ones no tendon). Bounds are those of
:data:`biped_hill.space.AXES` (f in FIBRE_FRACTION_BOUNDS; r0 in HIP_R0_BOUNDS where the gait
reads it as the hip's, the physical body's default). The search runs in the unit cube of those
bounds.

The objective is a cost model by name at the actuation's level; the constraint is the package's
one verdict (:func:`~biped_hill.compare.actuations.judged`), as a constraint: its
:func:`~biped_hill.compare.actuations.violation` must be 0. The search is seeded and
deterministic: a global stage (scipy's differential evolution with the constraint, which ranks a
feasible candidate above any infeasible one and infeasible ones by their violation, never a
penalty), warm-started from the neighbouring speed's optimum when given, then a constrained local
polish (COBYLA) from the best feasible point. The result is the cheapest feasible gait scored, or
"none found" with the closest point (least violation) and its reasons.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from .. import space as _space
from ..costs import COST_MODELS, cost_model
from ..errors import BipedHillError
from ..params import PHYSICAL, PHYSICAL_BODY, PHYSICAL_SLACK, FeasibilityRules, GaitParams, HillParams, Sampling
from ..runfile import GaitInputs
from .actuations import Actuation, actuation, judged, violation

TEMPLATE_VARIABLES = ("theta0", "r0", "zd0")
HILL_VARIABLES = ("k1", "k2", "c1")
# each muscle's x_a0 (the parallel spring's free length, the fibre's rest length) as this fraction
# of its own length x_m at the step's first instant: one shared variable that fits muscles of any
# length (a shared x_a0 longer than a short muscle leaves it no tendon)
FIBRE_FRACTION = "fibre_fraction"
FIBRE_FRACTION_BOUNDS = (0.1, 0.9)
# r0 as the hip's distance from the toe at touch-down, m: from a crouched touch-down (knee flexed
# 74 deg) to a nearly straight leg (28 deg; the legs reach 2 l = 1 m)
HIP_R0_BOUNDS = (0.80, 0.97)
# The search's first candidate (without a warm start): an upright touch-down (r0 the top of
# HIP_R0_BOUNDS, theta0 0.25 rad, for the hip-referenced body: its stance knee stays within the
# strict rules' 60 deg at 2-5 m/s) and, for the Hill actuations, the bare force actuator in
# series with a stiff tendon: k1 = c1 = 0 makes F_h = T, which a tension-only element never
# pushes; k2 = 1e7 N/m keeps the tendon strain T / (k2 x_b0) near 1e-3; x_a0 0.8 of each
# muscle's length keeps its fibre strain within 0.5. Every actuation's start is feasible by the
# strict rules at 3 m/s (a test), the Hill muscles' also at 2 and 5 m/s (measured); Table 1's
# muscles on the template's crouched default (knee 70 deg at touch-down) were feasible nowhere.
START = {"r0": 0.97, "theta0": 0.25, "k1": 0.0, "c1": 0.0, "k2": 1.0e7, FIBRE_FRACTION: 0.8}
START_UPRIGHT = ("r0", "theta0")  # START's values for the hip-referenced body only
UNPLANNED = 1.0e3  # the violation of a point whose gait cannot be planned (no template at the speed)
DEFAULT_SAMPLES = 100  # samples per phase of a co-optimization (the default gait's 400 cost 4x)


@dataclass(frozen=True)
class CompareVariable:
    """One search variable: an axis of :data:`biped_hill.space.AXES` (log10 for a log axis)."""

    name: str
    lower: float
    upper: float
    log: bool = False

    def value(self, u: float) -> float:
        """The axis value (SI) at the unit-cube coordinate ``u`` in [0, 1]."""
        x = self.lower + float(u) * (self.upper - self.lower)
        return 10.0**x if self.log else x

    def unit(self, value: float) -> float:
        """The unit-cube coordinate of an axis value (clipped to [0, 1])."""
        x = math.log10(value) if self.log else value
        return min(1.0, max(0.0, (x - self.lower) / (self.upper - self.lower)))


def variables(act: Actuation, leg_reference: str = "anchor") -> tuple[CompareVariable, ...]:
    """The search variables of an actuation, in order: template, theta_knee, geometry, Hill.

    With ``leg_reference="hip"`` (the physical body's, :data:`~biped_hill.params.PHYSICAL_BODY`)
    r0 is the hip's distance from the toe at touch-down and spans :data:`HIP_R0_BOUNDS` instead of
    the axis' bounds (the template's leg through the centre of mass, which lies above the hip)."""
    names = TEMPLATE_VARIABLES + ("theta_knee",) + tuple(act.geometry) + (HILL_VARIABLES if act.hill else ())
    out = []
    for n in names + ((FIBRE_FRACTION,) if act.hill else ()):
        if n == FIBRE_FRACTION:
            out.append(CompareVariable(n, *FIBRE_FRACTION_BOUNDS))
            continue
        a = _space.axis(n)
        lo, hi = HIP_R0_BOUNDS if (n == "r0" and leg_reference == "hip") else a.bounds
        log = a.scale == "log"
        out.append(CompareVariable(n, math.log10(lo) if log else lo, math.log10(hi) if log else hi, log))
    return tuple(out)


@dataclass(frozen=True, kw_only=True)
class Setting:
    """What every task of a comparison shares: the plan's and the verdict's choices.

    Attributes
    ----------
    gait : GaitParams
        Anchor, clearance, leg reference, torso and the template's fields not searched (g); default
        the physical preset's (COM anchor, 2 cm clearance, r0 read as the hip's, the torso's pitch
        free: a held torso needs an external torque, which the strict rules refuse).
    hill : HillParams
        The Hill parameters of the actuations without Hill (never priced) and the base of the
        others (convention, slack rule; default the physical preset's slack "muscle").
    rules : FeasibilityRules
        Default: the strict rules.
    sampling : Sampling
        Default: DEFAULT_SAMPLES per phase.
    """

    gait: GaitParams = field(
        default_factory=lambda: GaitParams(anchor=PHYSICAL["anchor"], clearance=PHYSICAL["clearance"], **PHYSICAL_BODY)
    )
    hill: HillParams = field(default_factory=lambda: HillParams(slack=PHYSICAL_SLACK))
    rules: FeasibilityRules = field(default_factory=lambda: FeasibilityRules(strict=PHYSICAL["strict"]))
    sampling: Sampling = field(default_factory=lambda: Sampling(samples=DEFAULT_SAMPLES))


@dataclass(frozen=True, kw_only=True)
class Point:
    """One scored point of a search.

    Attributes
    ----------
    u : tuple of float
        Its unit-cube coordinates.
    inputs : GaitInputs or None
        The gait's complete inputs (None: no template reaches the speed with these fields).
    cost : float
        The objective's COT (NaN when not scored).
    violation : float
        0: feasible by the verdict.
    reasons : tuple of str
        The judged verdict's reasons (or why it could not be planned).
    result : GaitResult or None
    """

    u: tuple
    inputs: GaitInputs | None
    cost: float
    violation: float
    reasons: tuple
    result: object = field(default=None, repr=False)

    @property
    def feasible(self) -> bool:
        return self.violation == 0.0 and math.isfinite(self.cost)


class Problem:
    """The objective and constraint of one (speed, actuation), with every point scored kept.

    Parameters
    ----------
    robot : Robot
    speed : float, m/s
    act : Actuation or str
    setting : Setting
    cost : str or None
        The objective's cost model (default the actuation's own) at the actuation's level.
    """

    def __init__(self, robot, speed: float, act, setting: Setting | None = None, cost: str | None = None):
        self.robot, self.speed = robot, float(speed)
        self.act = actuation(act)
        self.setting = setting or Setting()
        self.cost = cost_model(cost or self.act.cost).name
        cost_model(self.cost).check(self.act.level, self.setting.hill.convention)
        self.vars = variables(self.act, self.setting.gait.leg_reference)
        self.points: dict = {}
        self.evaluations = 0

    def inputs(self, u):
        """The gait inputs at unit-cube point ``u`` and the planned gait (xd0 solved for the speed;
        ParameterError or PlanError when no template reaches it, or it cannot be planned). With
        the fibre fraction f, muscle i's x_a0 is f times its length at the step's first instant."""
        from ..gait import muscle_layer, plan_gait
        from ..speed import at_speed

        values = {v.name: v.value(x) for v, x in zip(self.vars, u, strict=True)}
        fraction = values.pop(FIBRE_FRACTION, None)
        s = self.setting
        gait, geometry, hill = _space.apply(values, s.gait, None, s.hill)
        gait = at_speed(self.speed, robot=self.robot, params=gait, sampling=s.sampling)
        planned = plan_gait(gait, s.sampling, robot=self.robot)
        if fraction is not None:
            first = muscle_layer(
                planned,
                geometry,
                hill,
                s.sampling,
                robot=self.robot,
                rules=s.rules,
                arrangement=self.act.arrangement,
                sharing=self.act.sharing,
            )
            x_m0 = first.stance.forces.kinematics.x_m[0]
            hill = replace(hill, x_a0=tuple(float(fraction * x) for x in x_m0))
        inputs = GaitInputs(
            gait=gait,
            geometry=geometry,
            hill=hill,
            sampling=s.sampling,
            rules=s.rules,
            arrangement=self.act.arrangement,
            sharing=self.act.sharing,
        )
        return inputs, planned

    def score(self, inputs: GaitInputs, planned):
        """(cost, violation, reasons, result) of one gait's inputs and its plan (the muscle layer of
        :func:`~biped_hill.gait.run_gait`: the same numbers)."""
        from ..gait import gait_reasons, muscle_layer

        kw = inputs.run_kwargs()
        result = muscle_layer(
            planned,
            kw["geometry"],
            kw["hill"],
            kw["sampling"],
            robot=self.robot,
            rules=kw["rules"],
            arrangement=kw["arrangement"],
            sharing=kw["sharing"],
        )
        v = judged(result.verdict, self.act)
        cost = float(result.costs.cot(self.cost, self.act.level))
        return cost, violation(v, result.summary, inputs.rules), tuple(gait_reasons(v, result.arrangement)), result

    def point(self, u) -> Point:
        """The scored point at ``u`` (each distinct point scored once)."""
        key = tuple(float(x) for x in np.clip(u, 0.0, 1.0))
        if key not in self.points:
            self.evaluations += 1
            try:
                with np.errstate(all="ignore"), warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    inputs, planned = self.inputs(key)
            except BipedHillError as exc:
                self.points[key] = Point(u=key, inputs=None, cost=math.nan, violation=UNPLANNED, reasons=(str(exc),))
                return self.points[key]
            try:
                with np.errstate(all="ignore"), warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    cost, viol, why, result = self.score(inputs, planned)
            except BipedHillError as exc:
                cost, viol, why, result = math.nan, UNPLANNED, (str(exc),), None
            if not math.isfinite(cost) and viol == 0.0:
                viol, why = UNPLANNED, ("the cost is not finite",)
            self.points[key] = Point(u=key, inputs=inputs, cost=cost, violation=viol, reasons=why, result=result)
        return self.points[key]

    def objective(self, u) -> float:
        p = self.point(u)
        return p.cost if math.isfinite(p.cost) else 1e6

    def constraint(self, u) -> float:
        return self.point(u).violation

    def best(self) -> Point:
        """The cheapest feasible point scored, else the one of least violation (then cost)."""
        pts = list(self.points.values())
        feasible = [p for p in pts if p.feasible]
        if feasible:
            return min(feasible, key=lambda p: (p.cost, p.u))
        return min(pts, key=lambda p: (p.violation, p.cost if math.isfinite(p.cost) else math.inf, p.u))

    def start(self) -> tuple:
        """The first candidate without a warm start, in the unit cube: the setting's own gait
        (the template's other fields, the paper's knee and geometry) with :data:`START`'s values
        (the upright touch-down only where r0 is the hip's)."""
        s = self.setting
        geometry = GaitInputs().geometry
        upright = s.gait.leg_reference == "hip"
        out = []
        for v in self.vars:
            if v.name in START and (upright or v.name not in START_UPRIGHT):
                out.append(v.unit(START[v.name]))
            else:
                out.append(v.unit(_space.axis(v.name).of(s.gait, geometry, s.hill)))
        return tuple(out)


@dataclass(frozen=True, kw_only=True)
class CompareOptimum:
    """The result of :func:`co_optimize` for one (speed, actuation).

    Attributes
    ----------
    speed : float, m/s;  actuation : str
    found : bool
        A feasible point was found (False: "none found"; ``inputs`` is the closest point).
    inputs : GaitInputs or None
        The optimum's complete inputs (None: no point could be planned).
    cost_model, level : str
        The objective.
    cost : float
        The objective's COT at the optimum.
    variables : dict
        The searched variables' values, SI (k2 in N/m).
    unit : tuple
        Their unit-cube coordinates (the neighbour's warm start).
    violation : float;  reasons : tuple of str
    evaluations : int;  seconds : float;  generations : int;  polish_evaluations : int
    message : str
    warm_cost, warm_violation : float
        The warm start (the neighbouring speed's optimum) scored at this speed: its objective and
        violation (NaN without a warm start): a check of continuity in speed, not counted in
        ``evaluations``.
    result : GaitResult or None (not serialized)
    """

    speed: float
    actuation: str
    found: bool
    inputs: GaitInputs | None
    cost_model: str
    level: str
    cost: float
    variables: dict
    unit: tuple
    violation: float
    reasons: tuple
    evaluations: int
    seconds: float
    generations: int
    polish_evaluations: int
    message: str
    warm_cost: float = math.nan
    warm_violation: float = math.nan
    result: object = field(default=None, repr=False, compare=False)


def co_optimize(
    robot,
    speed: float,
    act,
    setting: Setting | None = None,
    cost: str | None = None,
    seed: int = 0,
    maxiter: int = 2,
    popsize: int = 2,
    polish: int = 40,
    warm: tuple | None = None,
) -> CompareOptimum:
    """The cheapest feasible gait and actuation parameters of ``act`` at ``speed`` (module docstring).

    Parameters
    ----------
    robot : Robot
    speed : float
        Average forward speed, m/s.
    act : str or Actuation
    setting : Setting, optional
    cost : str, optional
        The objective's cost model (default the actuation's own).
    seed : int
        Seeds the global stage (deterministic).
    maxiter, popsize : int
        Differential evolution's generations and population (times the number of variables).
    polish : int
        Evaluations of the local polish (0: none).
    warm : tuple, optional
        A unit-cube point (the neighbouring speed's optimum) put in the first population.
    """
    from scipy.optimize import NonlinearConstraint, differential_evolution, minimize

    t0 = time.perf_counter()
    problem = Problem(robot, speed, act, setting, cost)
    n = len(problem.vars)
    x0 = np.asarray(warm if warm is not None and len(warm) == n else problem.start(), dtype=float)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        de = differential_evolution(
            problem.objective,
            [(0.0, 1.0)] * n,
            constraints=NonlinearConstraint(problem.constraint, -np.inf, 0.0),
            seed=seed,
            maxiter=maxiter,
            popsize=popsize,
            init="latinhypercube",
            x0=x0,
            polish=False,
            tol=0.0,
        )
    global_evals = problem.evaluations
    best = problem.best()
    if polish > 0 and best.feasible:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            minimize(
                problem.objective,
                np.asarray(best.u),
                method="COBYLA",
                bounds=[(0.0, 1.0)] * n,
                constraints=[{"type": "ineq", "fun": lambda u: -problem.constraint(u)}],
                options={"maxiter": polish, "rhobeg": 0.05},
            )
        best = problem.best()
    evaluations = problem.evaluations
    # the warm start itself at this speed (differential evolution's copy of it may differ by an ulp)
    warm_point = problem.point(warm) if warm is not None and len(warm) == n else None
    values = {v.name: v.value(x) for v, x in zip(problem.vars, best.u, strict=True)}
    return CompareOptimum(
        speed=problem.speed,
        actuation=problem.act.name,
        found=best.feasible,
        inputs=best.inputs,
        cost_model=problem.cost,
        level=problem.act.level,
        cost=best.cost,
        variables=values,
        unit=best.u,
        violation=best.violation,
        reasons=best.reasons,
        evaluations=evaluations,
        seconds=time.perf_counter() - t0,
        generations=int(de.nit),
        polish_evaluations=evaluations - global_evals,
        message=str(de.message),
        warm_cost=math.nan if warm_point is None else warm_point.cost,
        warm_violation=math.nan if warm_point is None else warm_point.violation,
        result=best.result,
    )


def grid_best(problem: Problem, levels: int = 2) -> Point:
    """The best point of a coarse grid over the problem's variables (``levels`` values per
    variable, in the unit cube's interior: 1/(2 levels), ...): the tests' reference."""
    axes = [(np.arange(levels) + 0.5) / levels] * len(problem.vars)
    for u in np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes)):
        problem.point(u)
    return problem.best()


__all__ = [
    "COST_MODELS",
    "CompareOptimum",
    "CompareVariable",
    "Point",
    "Problem",
    "Setting",
    "co_optimize",
    "grid_best",
    "variables",
]
