"""The search of :mod:`biped_hill.optimize`: variables as data, the search space, and the bounded minimizer.

A :class:`Variable` names one parameter (an axis of :data:`biped_hill.space.AXES`: a Hill
parameter of one muscle or shared by all, a geometry field, theta_knee, a template field; or a
tendon slack offset), its transform (``log10`` for an axis of log scale, k2) and its bounds;
:meth:`SearchSpace.variables` lists them for an arrangement of m muscles, and :func:`decode` /
:func:`encode` map a (n, P) matrix of variable values to P candidates and back. The axes, their
default bounds and scales are read from :mod:`biped_hill.space`. Angles are radians (SI);
degrees belong to the CLI and the report.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from . import space as _space
from .errors import ParameterError
from .feasibility import SLACK_MAX
from .muscle import HillBatch
from .params import N_MUSCLES, Geometry, HillParams, TemplateParams, check_range

_FLAGS = (
    "free_c1",
    "free_x_a0",
    "free_slack",
    "per_muscle",
    "free_geometry",
    "free_theta_knee",
    "pull_only",
    "free_template",
)  # SearchSpace's switches: True or False only
CLAIM_TOL = 0.01  # fraction of a bound's range: "at the bound"
HILL_FIELDS = tuple(a.field for a in _space.axes_of("hill"))
MUSCLE_PARAMETERS = HILL_FIELDS + ("slack",)  # one value per muscle (or shared); slack is an offset, not a field
GEOMETRY_PARAMETERS = tuple(a.name for a in _space.axes_of("geometry"))
GAIT_PARAMETERS = tuple(a.name for a in _space.axes_of("gait"))
TEMPLATE_PARAMETERS = tuple(a.name for a in _space.axes_of("template"))
# the order of the variables of a search: the muscles', the geometry's, the gait's, the template's
PARAMETERS = MUSCLE_PARAMETERS + GEOMETRY_PARAMETERS + GAIT_PARAMETERS + TEMPLATE_PARAMETERS
TRANSFORMS = {  # name -> (variable -> parameter, parameter -> variable)
    "identity": (lambda v: v, lambda p: p),
    "log10": (lambda v: 10.0**v, np.log10),
}


@dataclass(frozen=True)
class Variable:
    """One search variable.

    Parameters
    ----------
    parameter : str
        One of :data:`PARAMETERS`: a Hill parameter (k1 N/m, k2 N/m, c1 N s/m, x_a0 m), a tendon
        slack offset ``slack`` (m, added to the default slack length), a geometry field (l_ex m,
        theta_ex_knee and theta_ex_hip rad), ``theta_knee`` (rad) or a template field (xd0, zd0
        m/s, r0 m, theta0 rad): the axes of :data:`biped_hill.space.AXES`.
    lower, upper : float
        Bounds of the variable (after the transform: log10 of N/m for a log10 k2).
    muscle : int or None
        The muscle (0-based index in the arrangement's order) the value belongs to; None: one value
        shared by every muscle (always None for the geometry and theta_knee).
    transform : str
        One of :data:`TRANSFORMS`: the parameter is ``transform(variable)`` (``log10``: the
        variable is log10 of the parameter).
    """

    parameter: str
    lower: float
    upper: float
    muscle: int | None = None
    transform: str = "identity"

    def __post_init__(self):
        if self.parameter not in PARAMETERS:
            raise ParameterError("parameter", self.parameter, f"must be one of {', '.join(PARAMETERS)}")
        if self.transform not in TRANSFORMS:
            raise ParameterError("transform", self.transform, f"must be one of {', '.join(TRANSFORMS)}")
        if self.muscle is not None and (
            self.parameter not in MUSCLE_PARAMETERS
            or isinstance(self.muscle, bool)
            or not isinstance(self.muscle, int)
            or self.muscle < 0
        ):
            raise ParameterError("muscle", self.muscle, f"must be None or a muscle index >= 0 for {self.parameter}")
        lo = check_range(f"{self.name} lower bound", self.lower)
        hi = check_range(f"{self.name} upper bound", self.upper)
        if not lo < hi:
            raise ParameterError(self.name, (lo, hi), "needs lower bound < upper bound")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    @property
    def name(self) -> str:
        """The variable's name: ``log10_k2``, ``k1_3`` (muscle 3, counted from 1), ``theta_knee``."""
        prefix = "" if self.transform == "identity" else f"{self.transform}_"
        return prefix + self.parameter + ("" if self.muscle is None else f"_{self.muscle + 1}")

    @property
    def bounds(self) -> tuple[float, float]:
        return self.lower, self.upper

    def value(self, x):
        """The parameter's value(s) for variable value(s) ``x``."""
        return TRANSFORMS[self.transform][0](x)

    def variable(self, value):
        """The variable's value(s) for parameter value(s) ``value`` (the inverse of :meth:`value`)."""
        return TRANSFORMS[self.transform][1](value)


@dataclass(frozen=True)
class Candidates:
    """P candidates of a search: what :func:`decode` makes of a (n, P) variable matrix.

    Attributes
    ----------
    hill : HillBatch of P sets, (P, m)
    slack_offset : ndarray (P, m) m, or None (not searched)
    theta_knee : ndarray (P,) rad, or None (the gait's)
    geometry : tuple of P Geometry, or None (the evaluator's)
    template : tuple of P TemplateParams, or None (the gait's)
    """

    hill: HillBatch
    slack_offset: np.ndarray | None = None
    theta_knee: np.ndarray | None = None
    geometry: tuple | None = None
    template: tuple | None = None

    def __len__(self) -> int:
        return len(self.hill)

    @property
    def per_candidate_layer(self) -> bool:
        """The plan or the muscle-end forces change from one candidate to the next."""
        return self.theta_knee is not None or self.geometry is not None or self.template is not None

    def select(self, i: int) -> Candidates:
        """Candidate i alone."""
        one = lambda v: None if v is None else v[i : i + 1]  # noqa: E731
        return Candidates(
            self.hill.select(slice(i, i + 1)),
            one(self.slack_offset),
            one(self.theta_knee),
            one(self.geometry),
            one(self.template),
        )


def decode(
    variables,
    base: HillParams,
    x: np.ndarray,
    muscles: int = N_MUSCLES,
    geometry: Geometry | None = None,
    template: TemplateParams | None = None,
):
    """Variable values (n, P) -> :class:`Candidates` of P sets for ``muscles`` muscles.

    Parameters not searched keep the values of ``base`` (HillParams), ``geometry`` and
    ``template`` (each checked by its dataclass: a value out of its range raises ParameterError).
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[0] != len(variables):
        raise ParameterError("x", x.shape, f"must have shape ({len(variables)}, P)")
    P = x.shape[1]
    table = base.arrays(muscles)
    per_muscle = {k: np.array(np.broadcast_to(table[k], (P, muscles))) for k in HILL_FIELDS}
    if any(v.parameter == "slack" for v in variables):
        per_muscle["slack"] = np.zeros((P, muscles))
    scalars = {}
    for var, row in zip(variables, x, strict=True):
        value = var.value(row)
        if var.parameter not in per_muscle:
            scalars[var.parameter] = value
        elif var.muscle is None:
            per_muscle[var.parameter][:] = value[:, None]
        elif var.muscle < muscles:
            per_muscle[var.parameter][:, var.muscle] = value
        else:
            raise ParameterError(var.name, var.muscle + 1, f"names a muscle beyond the arrangement's {muscles}")
    hill = HillBatch(
        **{k: per_muscle[k] for k in HILL_FIELDS},
        convention=base.convention,
        slack=base.slack,
        tendon_strain=base.tendon_strain,
    )
    geo = _objects(scalars, GEOMETRY_PARAMETERS, geometry or Geometry(), P)
    tpl = _objects(scalars, TEMPLATE_PARAMETERS, template or TemplateParams(), P)
    return Candidates(hill, per_muscle.get("slack"), scalars.get("theta_knee"), geo, tpl)


def _objects(scalars: dict, names, base, P: int):
    """P copies of ``base`` (a Geometry or TemplateParams) with the searched axes of ``names`` set;
    None when none of them is searched."""
    given = {_space.axis(n).field: np.broadcast_to(scalars[n], (P,)) for n in names if n in scalars}
    if not given:
        return None
    return tuple(replace(base, **{k: float(v[s]) for k, v in given.items()}) for s in range(P))


def encode(variables, candidates: Candidates) -> np.ndarray:
    """The (n, P) variable values of ``candidates`` (the inverse of :func:`decode`; a shared
    variable reads its first muscle)."""
    rows = []
    for var in variables:
        if var.parameter in HILL_FIELDS:
            value = candidates.hill.arrays()[var.parameter][:, var.muscle or 0]
        elif var.parameter == "slack":
            value = candidates.slack_offset[:, var.muscle or 0]
        elif var.parameter == "theta_knee":
            value = candidates.theta_knee
        elif var.parameter in TEMPLATE_PARAMETERS:
            value = np.array([getattr(t, _space.axis(var.parameter).field) for t in candidates.template])
        else:
            value = np.array([getattr(g, _space.axis(var.parameter).field) for g in candidates.geometry])
        rows.append(var.variable(np.asarray(value, dtype=float)))
    return np.array(rows)


@dataclass(frozen=True)
class SearchSpace:
    """What the optimizer may change, and within which bounds (SI units: N/m, m, rad).

    Default: one set for all the muscles, k1 in [0, 1e4] N/m, k2 in [1e3, 1e9] N/m searched
    as log10(k2), c1 and x_a0 fixed at the gait's HillParams (Table 1).

    Parameters
    ----------
    k1 : (lo, hi), N/m
    log10_k2 : (lo, hi), log10 of N/m
    free_c1 : bool, with c1 : (lo, hi) N s/m
    free_x_a0 : bool, with x_a0 : (lo, hi) m
    free_slack : bool, with slack : (lo, hi) m
        Offsets added to the default tendon slack lengths.
    per_muscle : bool
        Each muscle its own parameters (m times the variables, m the arrangement's muscles).
    fh_max : float or None
        Bound on the peak contractile force |F_h| (N), by a penalty.
    free_geometry : bool, with l_ex (m) and theta_ex_knee, theta_ex_hip (rad) bounds
        Default angles [150, 180] deg.
    free_theta_knee : bool, with theta_knee bounds (rad)
        Default [30, 84] deg.
    free_template : bool
        Also search the template's axes (xd0, zd0, r0, theta0), within ``bounds`` or the
        declaration's (:data:`biped_hill.space.AXES`).
    free : tuple of str
        Also search these axes by name (any of :data:`biped_hill.space.AXES`; those the switches
        above free are searched once).
    bounds : dict or None
        Axis name -> (lo, hi), SI, for the axes freed by ``free_template`` or ``free`` (default:
        the declaration's bounds); each bound goes through its dataclass's check.
    pull_only : bool
        For an arrangement with tension-only muscles: their contractile elements may not push
        (tension-signed F_h < 0), by a penalty graded on the fraction of the step in which they
        would (:func:`biped_hill.gait.push_fraction`). No effect on push-pull muscles.
    """

    k1: tuple = _space.axis("k1").bounds
    log10_k2: tuple = tuple(math.log10(b) for b in _space.axis("k2").bounds)
    free_c1: bool = False
    c1: tuple = _space.axis("c1").bounds
    free_x_a0: bool = False
    x_a0: tuple = _space.axis("x_a0").bounds
    free_slack: bool = False
    slack: tuple = (-0.05, 0.05)
    per_muscle: bool = False
    fh_max: float | None = None
    free_geometry: bool = False
    l_ex: tuple = _space.axis("l_ex").bounds
    theta_ex_knee: tuple = _space.axis("theta_ex_knee").bounds
    theta_ex_hip: tuple = _space.axis("theta_ex_hip").bounds
    free_theta_knee: bool = False
    theta_knee: tuple = _space.axis("theta_knee").bounds
    pull_only: bool = False
    free_template: bool = False
    free: tuple = ()
    bounds: dict | None = field(default=None, hash=False)

    def __post_init__(self):
        for name in _FLAGS:
            if not isinstance(getattr(self, name), bool | np.bool_):
                raise ParameterError(name, getattr(self, name), "must be True or False")
            object.__setattr__(self, name, bool(getattr(self, name)))
        for name in ("k1", "log10_k2", "c1", "x_a0", "slack", "l_ex", "theta_ex_knee", "theta_ex_hip", "theta_knee"):
            b = getattr(self, name)
            if isinstance(b, str) or np.ndim(b) != 1 or len(b) != 2:
                raise ParameterError(name, b, "must be a pair (lo, hi)")
            lo, hi = b
            lo, hi = check_range(f"{name} lower bound", lo), check_range(f"{name} upper bound", hi)
            if not lo < hi:
                raise ParameterError(name, (lo, hi), "needs lower bound < upper bound")
            object.__setattr__(self, name, (lo, hi))
        # each bound a value its dataclass accepts (k2 = 10^bound >= 1 N/m, 0 < l_ex <= L_EX_MAX, ...)
        for name in ("k1", "c1", "x_a0", "l_ex"):
            self._checked_bounds(name, getattr(self, name))
        try:
            self._checked_bounds("k2", tuple(10.0**v for v in self.log10_k2))
        except ParameterError as exc:
            raise ParameterError("log10_k2", self.log10_k2, f"gives {exc}") from None
        if max(abs(v) for v in self.slack) > SLACK_MAX:
            raise ParameterError("slack", self.slack, f"offsets must lie within +-{SLACK_MAX:g} m (SLACK_MAX)")
        if self.k1[0] < 0 or self.c1[0] < 0 or self.x_a0[0] <= 0 or self.log10_k2[1] > 15:
            raise ParameterError("bounds", self, "k1, c1 >= 0, x_a0 > 0 and k2 <= 1e15 N/m")
        for name in ("theta_ex_knee", "theta_ex_hip", "theta_knee"):
            lo, hi = getattr(self, name)
            if lo <= 0.0 or hi > math.pi:
                raise ParameterError(name, getattr(self, name), "angle bounds must lie in (0, pi] rad")
        if self.fh_max is not None:
            object.__setattr__(self, "fh_max", check_range("fh_max", self.fh_max, 0.0, None, unit="N"))
        if isinstance(self.free, str) or not all(isinstance(n, str) for n in self.free):
            raise ParameterError("free", self.free, "must be a sequence of axis names")
        object.__setattr__(self, "free", tuple(self.free))
        for name in self.free:
            _space.axis(name)  # a name of the declaration
        if self.bounds is not None and not isinstance(self.bounds, dict):
            raise ParameterError("bounds", self.bounds, "must be a dict of axis name -> (lo, hi)")
        for name, b in (self.bounds or {}).items():
            self._checked_bounds(name, b)

    @staticmethod
    def _checked_bounds(name: str, b) -> tuple[float, float]:
        """(lo, hi) of axis ``name``, SI, each through the axis's dataclass check."""
        a = _space.axis(name)
        if isinstance(b, str) or np.ndim(b) != 1 or len(b) != 2:
            raise ParameterError(f"{name} bounds", b, "must be a pair (lo, hi)")
        lo, hi = (check_range(f"{name} {side} bound", v) for side, v in zip(("lower", "upper"), b, strict=True))
        if not lo < hi:
            raise ParameterError(name, (lo, hi), "needs lower bound < upper bound")
        for v in (lo, hi):
            a.owner_class(**{a.field: v})
        return lo, hi

    def _freed(self) -> set:
        """The axes searched besides k1 and k2."""
        switched = {"c1": self.free_c1, "x_a0": self.free_x_a0, "theta_knee": self.free_theta_knee}
        freed = {n for n, on in switched.items() if on} | set(self.free)
        freed |= set(GEOMETRY_PARAMETERS) if self.free_geometry else set()
        return freed | (set(TEMPLATE_PARAMETERS) if self.free_template else set())

    def _axis_bounds(self, name: str) -> tuple[float, float]:
        """The search bounds of axis ``name`` after its transform: this space's own field, else
        ``bounds``, else the declaration's (log10 of them for a log axis)."""
        a = _space.axis(name)
        if a.scale == "log" and hasattr(self, f"log10_{name}"):
            return getattr(self, f"log10_{name}")
        if name in {f for f in self.__dataclass_fields__ if f != "bounds"}:
            return getattr(self, name)
        b = self._checked_bounds(name, (self.bounds or {}).get(name, a.bounds))
        return tuple(math.log10(v) for v in b) if a.scale == "log" else b

    def variables(self, muscles: int = N_MUSCLES) -> tuple[Variable, ...]:
        """The search variables, in order, for an arrangement of ``muscles`` muscles: k1 and k2
        (log10), the freed Hill axes and slack offsets (per muscle or shared), then the freed
        geometry, gait and template axes (:data:`PARAMETERS`' order)."""
        per = tuple(range(muscles)) if self.per_muscle else (None,)
        freed = self._freed() | {"k1", "k2"}
        out = []
        for name in PARAMETERS:
            if name == "slack":
                out += [Variable("slack", *self.slack, m) for m in per] if self.free_slack else []
                continue
            if name not in freed:
                continue
            transform = "log10" if _space.axis(name).scale == "log" else "identity"
            for m in per if name in HILL_FIELDS else (None,):
                out.append(Variable(name, *self._axis_bounds(name), m, transform))
        return tuple(out)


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


LOCAL_MAXITER = 200  # iterations of the L-BFGS-B polish


class _PolishBudget(Exception):
    """The polish has scored as many candidates as the global stage."""


def search_evaluations(n: int, maxiter: int, popsize: int) -> tuple[int, int]:
    """The most objective evaluations of :func:`minimize_box` over ``n`` variables: the global
    stage's (scipy's population of popsize * n raised to a power of two, initial and ``maxiter``
    generations) and the polish's (at most the global stage's count), so that ``maxiter`` and
    ``popsize`` bound the whole search."""
    population = max(int(popsize) * int(n), 5)
    population = 1 << (population - 1).bit_length()  # the Sobol initialization's power of two
    first = population * (int(maxiter) + 1)
    return first, first


def minimize_box(
    fun_batch, bounds, seed: int = 0, maxiter: int = 200, popsize: int = 20, tol: float = 1e-8, progress=None
):
    """Differential evolution (seeded; the population scored in one call) then L-BFGS-B, which
    scores at most as many candidates as the global stage did (:func:`search_evaluations`) and
    then ends with the best it has seen.

    Parameters
    ----------
    fun_batch : callable, (n, S) array -> (S,) objective values
    bounds : list of (lo, hi)
    progress : callable or None
        Called with the number of candidates of each scored batch (a progress bar's ``update``).
    """
    from scipy.optimize import OptimizeResult, differential_evolution, minimize

    lo, hi = np.array(bounds, dtype=float).T
    count = [0]

    def batch(x):
        x = np.asarray(x, dtype=float)
        if x.ndim == 1:
            x = x[:, None]
        count[0] += x.shape[1]
        values = np.asarray(fun_batch(x), dtype=float)
        if progress is not None:
            progress(x.shape[1])
        return values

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
    budget, spent = count[0], count[0]  # the polish scores at most as many candidates as the global stage
    seen = {"x": np.asarray(de.x, dtype=float), "fun": float(de.fun)}

    def one(x):
        if count[0] - spent >= budget:
            raise _PolishBudget
        value = float(batch(x[:, None])[0])
        if value < seen["fun"]:
            seen["x"], seen["fun"] = np.array(x, dtype=float), value
        return value

    try:
        local = minimize(
            one, de.x, method="L-BFGS-B", bounds=list(zip(lo, hi, strict=True)), options={"maxiter": LOCAL_MAXITER}
        )
    except _PolishBudget:
        local = OptimizeResult(x=seen["x"], fun=seen["fun"], message=f"stopped at its budget of {budget} evaluations")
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


def paper_claim_holds(space: SearchSpace, hill: HillParams) -> bool:
    """k1 within CLAIM_TOL of its range of the lower bound and log10 k2 within CLAIM_TOL of
    its range of the upper bound, for every muscle of ``hill``: the optimum is a bare force actuator."""
    k1_lo, k1_hi = space.k1
    k2_lo, k2_hi = space.log10_k2
    k1, k2 = np.atleast_1d(hill.k1), np.log10(np.atleast_1d(hill.k2))
    return bool(np.all(k1 <= k1_lo + CLAIM_TOL * (k1_hi - k1_lo)) and np.all(k2 >= k2_hi - CLAIM_TOL * (k2_hi - k2_lo)))
