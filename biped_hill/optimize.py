"""Which muscle parameters make the Hill muscle pay off: optimization and sensitivity.

The plan, the joint torques and the muscle tensions of a gait do not depend on the Hill
parameters, so :class:`MuscleEvaluator` computes them once and then scores many parameter
sets in one vectorized pass (a :class:`~biped_hill.muscle.HillBatch`). The optimizer is a
seeded, reproducible differential evolution (scipy) over the whole population at once,
followed by a bounded local polish (L-BFGS-B).

The paper concludes that optimizing the stiffnesses drives the parallel spring to zero and
the series spring to infinity (a bare force actuator). ``paper_claim_holds`` checks that
on the optimum found: k1 at its lower bound and k2 at its upper bound.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .errors import ParameterError
from .gait import hill_phases, muscle_works, phase_forces, plan_gait
from .limits import check_memory
from .model import Robot
from .muscle import HillBatch
from .params import GaitParams, Geometry, HillParams, Sampling, check_range, check_type
from .template import solve_template

CLAIM_TOL = 0.01  # fraction of a bound's range: "at the bound"
BYTES_PER_CANDIDATE_SAMPLE = 80  # peak memory of scoring one candidate, per time sample (measured: ~65)


@dataclass(frozen=True)
class SearchSpace:
    """What the optimizer may change, and within which bounds.

    Default: one set for the four muscles, k1 in [0, 1e4] N/m, k2 in [1e3, 1e9] N/m searched
    as log10(k2), c1 and x_a0 fixed at the gait's HillParams (Table 1).

    Parameters
    ----------
    k1 : (lo, hi), N/m
    log10_k2 : (lo, hi), log10 of N/m
    free_c1 : bool, with c1 : (lo, hi) N s/m
    free_xa0 : bool, with x_a0 : (lo, hi) m
    free_slack : bool, with slack : (lo, hi) m
        Offsets added to the default tendon slack lengths.
    per_muscle : bool
        Each muscle its own parameters (four times the variables).
    fh_max : float or None
        Bound on the peak contractile force |F_h| (N), by a penalty.
    free_geometry : bool, with l_ex (m) and theta_ex_knee, theta_ex_hip (deg) bounds
    free_theta_knee : bool, with theta_knee bounds (deg)
    """

    k1: tuple = (0.0, 1.0e4)
    log10_k2: tuple = (3.0, 9.0)
    free_c1: bool = False
    c1: tuple = (0.0, 100.0)
    free_xa0: bool = False
    x_a0: tuple = (0.05, 0.5)
    free_slack: bool = False
    slack: tuple = (-0.05, 0.05)
    per_muscle: bool = False
    fh_max: float | None = None
    free_geometry: bool = False
    l_ex: tuple = (0.05, 0.25)
    theta_ex_knee: tuple = (150.0, 180.0)
    theta_ex_hip: tuple = (150.0, 180.0)
    free_theta_knee: bool = False
    theta_knee: tuple = (30.0, 84.0)

    def __post_init__(self):
        for name in ("k1", "log10_k2", "c1", "x_a0", "slack", "l_ex", "theta_ex_knee", "theta_ex_hip", "theta_knee"):
            lo, hi = getattr(self, name)
            lo, hi = check_range(f"{name} lower bound", lo), check_range(f"{name} upper bound", hi)
            if not lo < hi:
                raise ParameterError(name, (lo, hi), "needs lower bound < upper bound")
            object.__setattr__(self, name, (lo, hi))
        if self.k1[0] < 0 or self.c1[0] < 0 or self.x_a0[0] <= 0 or self.log10_k2[1] > 15:
            raise ParameterError("bounds", self, "k1, c1 >= 0, x_a0 > 0 and k2 <= 1e15 N/m")
        if self.fh_max is not None:
            object.__setattr__(self, "fh_max", check_range("fh_max", self.fh_max, 0.0, None, unit="N"))

    def variables(self) -> list[tuple[str, float, float]]:
        """(name, lower, upper) of each optimization variable, in order."""
        per = ("_1", "_2", "_3", "_4") if self.per_muscle else ("",)
        out = [(f"k1{m}", *self.k1) for m in per] + [(f"log10_k2{m}", *self.log10_k2) for m in per]
        if self.free_c1:
            out += [(f"c1{m}", *self.c1) for m in per]
        if self.free_xa0:
            out += [(f"x_a0{m}", *self.x_a0) for m in per]
        if self.free_slack:
            out += [(f"slack{m}", *self.slack) for m in per]
        if self.free_geometry:
            out += [("l_ex", *self.l_ex), ("theta_ex_knee", *self.theta_ex_knee), ("theta_ex_hip", *self.theta_ex_hip)]
        if self.free_theta_knee:
            out += [("theta_knee", *self.theta_knee)]
        return out


class MuscleEvaluator:
    """COT_Fh and the peak contractile force of one gait for many Hill parameter sets.

    The plan, dynamics and muscle-end forces are computed once per (theta_knee, geometry)
    and remembered; each call then costs only the Hill layer and the work integrals.
    """

    def __init__(self, robot: Robot, gait: GaitParams, geometry: Geometry, sampling: Sampling | None = None):
        self.robot, self.gait, self.geometry = robot, gait, geometry
        self.sampling = sampling or Sampling()
        self._plans: dict = {}
        self._forces: dict = {}
        self._solved = None
        self.evaluations = 0

    def _template(self):
        """The gait's template, solved once for every theta_knee tried."""
        if self._solved is None:
            self._solved = solve_template(self.gait.template, self.robot.mass, self.sampling.ode_rtol)
        return self._solved

    def _muscles(self, theta_knee: float, geometry: Geometry):
        key = (theta_knee, geometry)
        if key not in self._forces:
            if theta_knee not in self._plans:
                if len(self._plans) > 64:
                    self._plans.clear()
                gait = replace(self.gait, theta_knee=theta_knee)  # anchor, clearance kept
                self._plans[theta_knee] = plan_gait(self.robot, gait, self.sampling, self._template())
            planned = self._plans[theta_knee]
            if len(self._forces) > 256:
                self._forces.clear()
            self._forces[key] = (planned, phase_forces(self.robot, planned, geometry))
        return self._forces[key]

    def evaluate(self, hill: HillBatch, slack_offset=None, theta_knee=None, geometry=None) -> tuple:
        """Score P parameter sets.

        Parameters
        ----------
        hill : HillBatch of P sets
        slack_offset : (P, 4) array or None
            Added to each set's default tendon slack lengths, m.
        theta_knee, geometry : optional, instead of the evaluator's own

        Returns
        -------
        cot_fh : (P,)   peak_fh : (P,) largest |F_h| over muscles and time, N
        cot_f : float   peak_t : float, largest |T|, N (the bare actuator: independent of hill)
        """
        tk = self.gait.theta_knee if theta_knee is None else theta_knee
        planned, forces = self._muscles(tk, geometry or self.geometry)
        phases, _ = hill_phases(forces, hill, slack_offset)
        work_f, work_fh = muscle_works(planned, phases)
        peak_fh = np.max([np.abs(pm.contractile.f_h).max(axis=(-2, -1)) for pm in phases], axis=0)
        peak_t = max(float(np.abs(f.tension).max()) for f in forces)
        self.evaluations += len(hill)
        scale = planned.weight * planned.plan.template.step_length
        return work_fh / scale, peak_fh, float(work_f) / scale, peak_t


@dataclass(frozen=True)
class BoxResult:
    """A bounded minimization: x (n,), fun, evaluations, and what each stage found.

    ``generations`` is the number of generations of the global search; ``hit_maxiter`` is
    True when it stopped because it reached ``maxiter`` rather than converging.
    """

    x: np.ndarray
    fun: float
    evaluations: int
    global_fun: float
    local_fun: float
    message: str
    generations: int = 0
    hit_maxiter: bool = False


def minimize_box(fun_batch, bounds, seed: int = 0, maxiter: int = 200, popsize: int = 20, tol: float = 1e-8):
    """Differential evolution (seeded; the population scored in one call) then L-BFGS-B.

    Parameters
    ----------
    fun_batch : callable, (n, S) array -> (S,) objective values
    bounds : list of (lo, hi)
    """
    from scipy.optimize import differential_evolution, minimize

    lo, hi = np.array(bounds, dtype=float).T
    count = [0]

    def batch(x):
        x = np.asarray(x, dtype=float)
        if x.ndim == 1:
            x = x[:, None]
        count[0] += x.shape[1]
        return np.asarray(fun_batch(x), dtype=float)

    de = differential_evolution(
        batch,
        list(zip(lo, hi, strict=True)),
        seed=seed,
        maxiter=maxiter,
        popsize=popsize,
        tol=tol,
        vectorized=True,
        updating="deferred",
        polish=False,
        init="sobol",
    )
    local = minimize(
        lambda x: float(batch(x[:, None])[0]),
        de.x,
        method="L-BFGS-B",
        bounds=list(zip(lo, hi, strict=True)),
        options={"maxiter": 200},
    )
    best = local if local.fun <= de.fun else de
    return BoxResult(
        np.clip(np.asarray(best.x, dtype=float), lo, hi),
        float(best.fun),
        count[0],
        float(de.fun),
        float(local.fun),
        f"global: {de.message}; local: {local.message}",
        int(de.nit),
        bool(not de.success and de.nit >= maxiter),
    )


def paper_claim_holds(space: SearchSpace, values: dict) -> bool:
    """k1 within CLAIM_TOL of its range of the lower bound and log10 k2 within CLAIM_TOL of
    its range of the upper bound, for every muscle: the optimum is a bare force actuator."""
    k1_lo, k1_hi = space.k1
    k2_lo, k2_hi = space.log10_k2
    k1s = [v for n, v in values.items() if n.startswith("k1")]
    k2s = [v for n, v in values.items() if n.startswith("log10_k2")]
    return all(k <= k1_lo + CLAIM_TOL * (k1_hi - k1_lo) for k in k1s) and all(
        k >= k2_hi - CLAIM_TOL * (k2_hi - k2_lo) for k in k2s
    )


@dataclass(frozen=True)
class MuscleOptimum:
    """The result of :func:`optimize_muscles`.

    Attributes
    ----------
    variables : dict name -> value (k2 as log10 in the names log10_k2*)
    hill : HillParams at the optimum (per muscle when searched so)
    slack_offset : ndarray (4,), m (zero unless searched)
    theta_knee, geometry : the gait's, or the optimized ones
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


def _shared(hill: HillParams) -> HillParams:
    """The same parameter set with one value per field (all four muscles share it)."""
    one = lambda v: v[0] if isinstance(v, tuple) and len(set(v)) == 1 else v  # noqa: E731
    return HillParams(one(hill.k1), one(hill.k2), one(hill.c1), one(hill.x_a0), hill.x_b0, hill.convention)


def _decode(space: SearchSpace, base: HillParams, x: np.ndarray):
    """Variables (n, S) -> HillBatch, slack offsets, theta_knee and geometry per candidate."""
    names = [v[0] for v in space.variables()]
    vals = dict(zip(names, x, strict=True))
    S = x.shape[1]
    table = base.arrays()

    def group(prefix, default, transform=lambda v: v):
        if f"{prefix}_1" in vals:
            return np.stack([transform(vals[f"{prefix}_{m}"]) for m in range(1, 5)], axis=1)
        if prefix in vals:
            return np.repeat(transform(vals[prefix])[:, None], 4, axis=1)
        return np.broadcast_to(default, (S, 4))

    hill = HillBatch(
        k1=group("k1", table["k1"]),
        k2=group("log10_k2", table["k2"], lambda v: 10.0**v),
        c1=group("c1", table["c1"]),
        x_a0=group("x_a0", table["x_a0"]),
        convention=base.convention,
    )
    slack = group("slack", np.zeros(4)) if space.free_slack else None
    tk = np.radians(vals["theta_knee"]) if "theta_knee" in vals else None
    geo = None
    if "l_ex" in vals:
        geo = [
            Geometry.from_degrees(a, b, c)
            for a, b, c in zip(vals["l_ex"], vals["theta_ex_knee"], vals["theta_ex_hip"], strict=True)
        ]
    return hill, slack, tk, geo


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
) -> MuscleOptimum:
    """Find the Hill parameters that minimize COT_Fh of a gait (see the module docstring)."""
    check_type("robot", robot, Robot, optional=False)
    for name, value, cls in (
        ("gait", gait, GaitParams),
        ("geometry", geometry, Geometry),
        ("hill", hill, HillParams),
        ("space", space, SearchSpace),
        ("sampling", sampling, Sampling),
    ):
        check_type(name, value, cls)
    gait, geometry, hill = gait or GaitParams(), geometry or Geometry(), hill or HillParams()
    space = space or SearchSpace()
    for name, value, lo in (("seed", seed, 0), ("maxiter", maxiter, 1), ("popsize", popsize, 1)):
        if isinstance(value, bool) or not isinstance(value, int) or value < lo:
            raise ParameterError(name, value, f"must be an integer >= {lo}")
    variables = space.variables()
    n_pop = popsize * len(variables)  # differential evolution scores this many candidates at once
    n_time = 2 * (sampling or Sampling()).samples
    check_memory("popsize", popsize, n_pop * n_time * BYTES_PER_CANDIDATE_SAMPLE, f"a population of {n_pop} candidates")
    ev = MuscleEvaluator(robot, gait, geometry, sampling)

    def objective(x):
        batch, slack, tk, geos = _decode(space, hill, x)
        if tk is None and geos is None:
            cot, peak, _, _ = ev.evaluate(batch, slack)
        else:  # the plan or the muscle forces change with each candidate
            cot, peak = np.empty(x.shape[1]), np.empty(x.shape[1])
            for s in range(x.shape[1]):
                one = batch.select(slice(s, s + 1))
                c, p, _, _ = ev.evaluate(
                    one,
                    None if slack is None else slack[s : s + 1],
                    None if tk is None else float(tk[s]),
                    None if geos is None else geos[s],
                )
                cot[s], peak[s] = c[0], p[0]
        if space.fh_max is not None:
            cot = cot + 10.0 * np.maximum(0.0, peak / space.fh_max - 1.0)
        return np.where(np.isfinite(cot), cot, 1e6)

    box = minimize_box(objective, [(lo, hi) for _, lo, hi in variables], seed, maxiter, popsize)
    batch, slack, tk, geos = _decode(space, hill, box.x[:, None])
    theta_knee = gait.theta_knee if tk is None else float(tk[0])
    geo = geometry if geos is None else geos[0]
    cot, peak, cot_f, peak_t = ev.evaluate(batch, slack, theta_knee, geo)
    t1 = HillBatch(
        *(np.asarray(v)[None] for v in (hill.arrays()[k] for k in ("k1", "k2", "c1", "x_a0"))),
        convention=hill.convention,
    )
    cot_t1, peak_t1, _, _ = ev.evaluate(t1, None, theta_knee, geo)
    values = dict(zip([v[0] for v in variables], box.x, strict=True))
    claim = paper_claim_holds(space, values)
    return MuscleOptimum(
        variables={k: float(v) for k, v in values.items()},
        hill=batch.params(0) if space.per_muscle else _shared(batch.params(0)),
        slack_offset=np.zeros(4) if slack is None else np.asarray(slack[0]),
        theta_knee=theta_knee,
        geometry=geo,
        cot_fh=float(cot[0]),
        f_max_fh=float(peak[0]),
        cot_fh_table1=float(cot_t1[0]),
        f_max_fh_table1=float(peak_t1[0]),
        cot_f=cot_f,
        f_max=peak_t,
        paper_claim_holds=bool(claim),
        evaluations=box.evaluations,
        seed=seed,
        space=space,
        message=box.message,
        generations=box.generations,
        hit_maxiter=box.hit_maxiter,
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
    """One-parameter sweeps around ``base`` (Table 1 by default), all vectorized."""
    base = base or HillParams()
    b = base.arrays()

    def batch(k1, k2, c1):
        k1, k2, c1 = np.broadcast_arrays(np.asarray(k1, float), np.asarray(k2, float), np.asarray(c1, float))
        rep = lambda v: np.repeat(v.reshape(-1, 1), 4, axis=1)  # noqa: E731
        return HillBatch(
            rep(k1), rep(k2), rep(c1), np.broadcast_to(b["x_a0"], (k1.size, 4)), convention=base.convention
        )

    k2 = np.logspace(3, 9, n)
    rows = [evaluator.evaluate(batch(k1, k2, b["c1"][0])) for k1 in k1_values]
    k1 = np.linspace(0.0, 1e4, n)
    c1 = np.linspace(0.0, 100.0, n)
    ck1, pk1, cot_f, f_max = evaluator.evaluate(batch(k1, b["k2"][0], b["c1"][0]))
    cc1, pc1, _, _ = evaluator.evaluate(batch(b["k1"][0], b["k2"][0], c1))
    return Sensitivity(
        k2=k2,
        k1_values=np.asarray(k1_values, float),
        cot_fh_k2=np.stack([r[0] for r in rows]),
        peak_fh_k2=np.stack([r[1] for r in rows]),
        k1=k1,
        cot_fh_k1=ck1,
        peak_fh_k1=pk1,
        c1=c1,
        cot_fh_c1=cc1,
        peak_fh_c1=pc1,
        cot_f=cot_f,
        f_max=f_max,
        base=base,
    )
