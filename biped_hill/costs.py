"""The cost seam: what a step costs, by cost model and level, and the energy budget of a step.

A cost model (:class:`CostModel`, chosen by name from :data:`COST_MODELS`) turns one phase's flow
at one level (:class:`PhaseFlow`: force and velocity per actuator, their product the power the
actuator delivers to the body, MODEL.md section 11) into energy per actuator. Levels
(:data:`LEVELS`): the joints (tau, qd), the muscle ends (T, -dx_m/dt) and the contractile elements
(F_h, -dx_a/dt). :func:`step_costs` integrates each phase on its own (a jump at take-off carries
no work) and sums phases and actuators into :class:`Costs`, whose :meth:`Costs.cot` divides by
M g L through :func:`~biped_hill.energetics.cost_of_transport`. Today's COT_joint, COT_F and
COT_Fh are the model ``work`` at the three levels (:data:`COT_NAMES`).

:func:`energy_budget` accounts for a step's energy: positive and negative work at each level,
the touch-down impact loss, the damper's dissipation, what the tendons and parallel springs
store and return, the touch-down height residual, and what is left (:class:`EnergyBudget`).
The formulas, constants and sources are in docs/model.md ("What a step costs").
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, fields, replace
from typing import ClassVar

import numpy as np

from .display import compact_repr
from .errors import ParameterError
from .params import check_convention
from .quadrature import absolute_work, negative_work, positive_work, signed_work

LEVELS = ("joint", "muscle_end", "contractile")  # today's COT_joint, COT_F, COT_Fh
COT_NAMES = {"joint": "cot_joint", "muscle_end": "cot_f", "contractile": "cot_fh"}
CONVENTIONS = ("physical", "paper")  # the Hill conventions of biped_hill.params


class CostUndefinedError(ParameterError):
    """A cost model is not defined at a level, or under a Hill convention (one line naming both)."""


def check_level(level) -> str:
    """Return ``level`` if it is one of :data:`LEVELS`, else raise ParameterError naming the choices."""
    if not isinstance(level, str) or level not in LEVELS:
        raise ParameterError("level", level, f"must be one of {', '.join(LEVELS)}")
    return level


@dataclass(frozen=True)
class PhaseFlow:
    """One phase at one level: time, force and velocity per actuator.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times, s, increasing.
    force : ndarray, shape (..., n, m)
        tau (N m) at a joint, T (N) at a muscle end, F_h (N) at a contractile element; tension
        positive (time on axis -2, actuators on the last axis, any leading batch axes).
    velocity : ndarray, shape (..., n, m)
        qd (rad/s) at a joint, -dx_m/dt or -dx_a/dt (m/s, shortening positive) at a muscle, so
        that ``power = force * velocity`` is positive when the actuator does work on the body.

    Use :meth:`joint`, :meth:`muscle_end` and :meth:`contractile` to build one from the
    package's arrays: they apply the sign rule once.
    """

    t: np.ndarray
    force: np.ndarray
    velocity: np.ndarray

    def __post_init__(self):
        t = np.asarray(self.t, dtype=float)
        force = np.asarray(self.force, dtype=float)
        velocity = np.asarray(self.velocity, dtype=float)
        if t.ndim != 1 or len(t) < 2:
            raise ParameterError("t", t.shape, "must be one-dimensional with at least 2 samples")
        if force.shape != velocity.shape:
            raise ParameterError("velocity", velocity.shape, f"must have the shape of force {force.shape}")
        if force.ndim < 2 or force.shape[-2] != len(t):
            raise ParameterError("force", force.shape, f"must have shape (..., n, m) with n = len(t) = {len(t)}")
        for name, value in (("t", t), ("force", force), ("velocity", velocity)):
            object.__setattr__(self, name, value)

    @classmethod
    def joint(cls, t, tau, qd) -> PhaseFlow:
        """Joint torques ``tau`` (..., n, k) N m and joint rates ``qd`` (..., n, k) rad/s."""
        return cls(t, tau, qd)

    @classmethod
    def muscle_end(cls, t, tension, dx_m) -> PhaseFlow:
        """Muscle tensions T (..., n, m) N and muscle-length rates dx_m/dt (..., n, m) m/s."""
        return cls(t, tension, -np.asarray(dx_m, dtype=float))

    @classmethod
    def contractile(cls, t, f_h, dx_a) -> PhaseFlow:
        """Contractile forces F_h (..., n, m) N (tension positive: the physical Hill convention;
        the paper's convention gives its own F_h, meaningful for the sign-blind models only) and
        parallel-group length rates dx_a/dt (..., n, m) m/s."""
        return cls(t, f_h, -np.asarray(dx_a, dtype=float))

    @property
    def power(self) -> np.ndarray:
        """force * velocity, W (or N m rad/s at a joint), shape (..., n, m)."""
        return self.force * self.velocity

    @property
    def duration(self) -> float:
        """t[-1] - t[0], s."""
        return float(self.t[-1] - self.t[0])


# ---------------------------------------------------------------------------- the cost models


@dataclass(frozen=True)
class CostModel(ABC):
    """A named way to price one phase's flow; subclasses are the models, :data:`COST_MODELS` the
    registry (choose by name with :func:`cost_model`).

    Class attributes
    ----------------
    name : str
    levels : tuple of str
        The levels the model applies to.
    conventions : tuple of str
        The Hill conventions under which it is defined at the contractile level (the joint and
        muscle-end flows are the same in both conventions: the tension is the real one; the
        paper's convention feeds F = -T to the Hill law, so its F_h has no power meaning and only
        sign-blind models are defined there).
    normalization : {"distance", "time"}
        What :meth:`Costs.cot` divides the step's integral by: M g L (a cost of transport) or
        M g t_step (a mean force per body weight).
    unit : str
        Unit of :meth:`energy` at the muscle levels.
    """

    name: ClassVar[str] = ""
    levels: ClassVar[tuple[str, ...]] = LEVELS
    conventions: ClassVar[tuple[str, ...]] = ("physical",)
    normalization: ClassVar[str] = "distance"
    unit: ClassVar[str] = "J"

    def check(self, level: str, convention: str = "physical") -> None:
        """Raise :class:`CostUndefinedError` (one line) unless the model is defined at ``level``
        under the Hill ``convention``."""
        check_level(level)
        check_convention(convention)
        if level not in self.levels:
            raise CostUndefinedError(
                "level", level, f"cost model {self.name!r} applies to the {', '.join(self.levels)} level only"
            )
        if level == "contractile" and convention not in self.conventions:
            raise CostUndefinedError(
                "convention",
                convention,
                f"cost model {self.name!r} is not defined at the contractile level under this Hill convention "
                f"(defined: {', '.join(self.conventions)}; the paper's F_h has no power meaning)",
            )

    def applies(self, level: str, convention: str = "physical") -> bool:
        """Whether :meth:`check` passes."""
        try:
            self.check(level, convention)
        except CostUndefinedError:
            return False
        return True

    def bind(self, hill) -> CostModel:
        """The model with its per-muscle parameters taken from ``hill`` (a HillParams); models
        without such parameters return themselves."""
        return self

    @abstractmethod
    def energy(self, flow: PhaseFlow) -> np.ndarray:
        """The model's integral over the phase per actuator, shape (..., m) (J; N s for
        ``force-time``)."""


@dataclass(frozen=True)
class Work(CostModel):
    """int |P| dt, the paper's eqs. 14-15 (exact at sign changes of the piecewise-linear power)."""

    name: ClassVar[str] = "work"
    conventions: ClassVar[tuple[str, ...]] = CONVENTIONS

    def energy(self, flow: PhaseFlow) -> np.ndarray:
        return absolute_work(flow.t, flow.power, axis=-2)


@dataclass(frozen=True)
class Positive(CostModel):
    """int max(P, 0) dt: negative work is free (ideal regeneration or elastic recovery)."""

    name: ClassVar[str] = "positive"

    def energy(self, flow: PhaseFlow) -> np.ndarray:
        return positive_work(flow.t, flow.power, axis=-2)


@dataclass(frozen=True)
class Margaria(CostModel):
    """int max(P, 0) / eta_pos + max(-P, 0) / eta_neg dt (Margaria 1968: 0.25 and 1.2).

    Parameters
    ----------
    efficiency_positive, efficiency_negative : float
        Muscle efficiencies of positive and negative work, > 0.
    """

    name: ClassVar[str] = "margaria"
    efficiency_positive: float = 0.25
    efficiency_negative: float = 1.2

    def __post_init__(self):
        for name in ("efficiency_positive", "efficiency_negative"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
                raise ParameterError(name, value, "must be a finite number > 0")

    def energy(self, flow: PhaseFlow) -> np.ndarray:
        p = flow.power
        return (
            positive_work(flow.t, p, axis=-2) / self.efficiency_positive
            + negative_work(flow.t, p, axis=-2) / self.efficiency_negative
        )


def _per_actuator(name: str, value, m: int) -> np.ndarray:
    """A scalar or a per-actuator sequence as an (m,) array, or ParameterError naming it."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return np.full(m, float(a))
    if a.shape != (m,):
        raise ParameterError(name, value, f"has {a.size} per-actuator values for {m} actuators")
    return a


def _positive_values(name: str, value) -> object:
    """Check a scalar or a sequence of finite values > 0; return it as a float or a tuple."""
    values = np.atleast_1d(np.asarray(value, dtype=float)) if not isinstance(value, str) else None
    if values is None or values.ndim != 1 or not np.all(np.isfinite(values) & (values > 0.0)):
        raise ParameterError(name, value, "must be a finite number > 0 or a sequence of them")
    return float(values[0]) if np.ndim(value) == 0 else tuple(float(v) for v in values)


def minetti_phi(x) -> np.ndarray:
    """Minetti & Alexander's (1997) metabolic rate per unit a F0 vmax at shortening speed x vmax:
    phi(x) = (0.054 + 0.506 x + 2.46 x^2) / (1 - 1.13 x + 12.8 x^2 - 1.64 x^3), their fit for
    0 <= x <= 1 (phi(0) = 0.054, phi(1) = 0.2738)."""
    x = np.asarray(x, dtype=float)
    return (0.054 + x * (0.506 + 2.46 * x)) / (1.0 + x * (-1.13 + x * (12.8 - 1.64 * x)))


PUSH_RULES = ("antagonist", "free")


@dataclass(frozen=True)
class MinettiAlexander(CostModel):
    """int a F0 vmax phi(v / vmax) dt at the contractile elements (Minetti & Alexander 1997).

    ``a F0`` is the contractile force (so holding force costs energy), ``v`` the contractile
    element's shortening speed -dx_a/dt and ``vmax = rate * fibre_length`` per muscle.
    Rules beyond the published fit (0 <= v/vmax <= 1): lengthening (v < 0) costs the isometric
    rate phi(0) (an upper bound: eccentric work costs less than isometric force, Abbott, Bigland &
    Ritchie 1952); v > vmax is held at phi(1) (the Hill muscle produces no force there). A pushing
    F_h (tension-signed < 0): ``push="antagonist"`` prices it as an antagonist of the same
    properties pulling with |F_h| and shortening at -v; ``push="free"`` counts only F_h >= 0.

    Parameters
    ----------
    rate : float
        vmax in fibre lengths per second, > 0. Default 10 /s (the maximum contraction velocity of
        OpenSim's Thelen 2003 and Millard 2012 muscle models, 10 optimal fibre lengths per second).
    fibre_length : float or tuple of float
        The fibre length vmax scales with, m, per muscle or shared; default 0.25 m, the paper's
        x_a0 (:meth:`bind` takes each muscle's x_a0 from a HillParams).
    push : {"antagonist", "free"}
    """

    name: ClassVar[str] = "minetti-alexander"
    levels: ClassVar[tuple[str, ...]] = ("contractile",)
    rate: float = 10.0
    fibre_length: float | tuple = 0.25
    push: str = "antagonist"

    def __post_init__(self):
        object.__setattr__(self, "rate", _positive_values("rate", self.rate))
        if not isinstance(self.rate, float):
            raise ParameterError("rate", self.rate, "must be one number (fibre lengths per second)")
        object.__setattr__(self, "fibre_length", _positive_values("fibre_length", self.fibre_length))
        if self.push not in PUSH_RULES:
            raise ParameterError("push", self.push, f"must be one of {', '.join(PUSH_RULES)}")

    def bind(self, hill) -> MinettiAlexander:
        """vmax from each muscle's x_a0 of ``hill`` (a HillParams)."""
        return replace(self, fibre_length=hill.x_a0)

    def vmax(self, m: int) -> np.ndarray:
        """Maximum shortening speed per muscle, (m,) m/s."""
        return self.rate * _per_actuator("fibre_length", self.fibre_length, m)

    def speed_ratio(self, flow: PhaseFlow) -> np.ndarray:
        """x = v / vmax of the force-producing element (the antagonist's for a pushing F_h under
        ``push="antagonist"``), before the rules clip it to [0, 1], shape (..., n, m)."""
        x = flow.velocity / self.vmax(flow.force.shape[-1])
        return np.where(flow.force < 0.0, -x, x) if self.push == "antagonist" else x

    def energy(self, flow: PhaseFlow) -> np.ndarray:
        vmax = self.vmax(flow.force.shape[-1])
        f = np.abs(flow.force) if self.push == "antagonist" else np.maximum(flow.force, 0.0)
        rate = f * vmax * minetti_phi(np.clip(self.speed_ratio(flow), 0.0, 1.0))  # >= 0: trapezoidal rule
        return signed_work(flow.t, rate, axis=-2)


# the MIT Cheetah 3's actuators (mit-biomimetics/Cheetah-Software, common/include/Dynamics/Cheetah3.h):
# torque constant 0.266 N m/A, winding resistance 0.45 ohm, gear 7.667:1 at the hips, 8.846:1 at the knees
CHEETAH3_KT = 0.266
CHEETAH3_R = 0.45
CHEETAH3_GEAR = (23.0 / 3.0, 8.846, 23.0 / 3.0, 8.846)  # hip_1, knee_1, hip_2, knee_2


@dataclass(frozen=True)
class Joule(CostModel):
    """Electrical energy of geared motors at the joints: int P_mech + (tau / (G K_m))^2 dt,
    K_m = k_t / sqrt(R) (the Joule heat R i^2 with i = tau / (G k_t)).

    ``regen=False``: negative mechanical power is not recovered (P_mech = max(tau qd, 0));
    ``regen=True``: it is (P_mech = tau qd, signed). Friction, iron and driver losses are not
    modelled. Defaults: the MIT Cheetah 3's motors and gears (docs/model.md).

    Parameters
    ----------
    gear : float or tuple of 4 float
        Gear ratio G per joint (hip_1, knee_1, hip_2, knee_2) or shared, > 0.
    torque_constant : float
        k_t, N m/A, > 0.
    resistance : float
        R, ohm, > 0.
    regen : bool
    """

    name: ClassVar[str] = "joule"
    levels: ClassVar[tuple[str, ...]] = ("joint",)
    gear: float | tuple = CHEETAH3_GEAR
    torque_constant: float = CHEETAH3_KT
    resistance: float = CHEETAH3_R
    regen: bool = False

    def __post_init__(self):
        object.__setattr__(self, "gear", _positive_values("gear", self.gear))
        for name in ("torque_constant", "resistance"):
            value = _positive_values(name, getattr(self, name))
            if not isinstance(value, float):
                raise ParameterError(name, getattr(self, name), "must be one number")
            object.__setattr__(self, name, value)
        if not isinstance(self.regen, bool):
            raise ParameterError("regen", self.regen, "must be True or False")

    @property
    def motor_constant(self) -> float:
        """K_m = k_t / sqrt(R), N m / sqrt(W)."""
        return self.torque_constant / math.sqrt(self.resistance)

    def heat(self, flow: PhaseFlow) -> np.ndarray:
        """int (tau / (G K_m))^2 dt per joint, J, shape (..., m)."""
        g = _per_actuator("gear", self.gear, flow.force.shape[-1])
        return signed_work(flow.t, (flow.force / (g * self.motor_constant)) ** 2, axis=-2)

    def energy(self, flow: PhaseFlow) -> np.ndarray:
        p = flow.power
        mech = signed_work(flow.t, p, axis=-2) if self.regen else positive_work(flow.t, p, axis=-2)
        return mech + self.heat(flow)


@dataclass(frozen=True)
class ForceTime(CostModel):
    """int |F| dt (Kram & Taylor 1990's cost of generating force), normalized by body weight and
    step time: its "COT" is the mean |force| per body weight (dimensionless at the muscle levels;
    at the joints, int |tau| dt / (M g t_step) is in metres)."""

    name: ClassVar[str] = "force-time"
    conventions: ClassVar[tuple[str, ...]] = CONVENTIONS
    normalization: ClassVar[str] = "time"
    unit: ClassVar[str] = "N s"

    def energy(self, flow: PhaseFlow) -> np.ndarray:
        return absolute_work(flow.t, flow.force, axis=-2)


COST_MODELS: dict[str, CostModel] = {
    m.name: m for m in (Work(), Positive(), Margaria(), MinettiAlexander(), Joule(), ForceTime())
}


def cost_model(name) -> CostModel:
    """The registered model called ``name`` (a CostModel passes through), or a one-line
    ParameterError listing the names."""
    if isinstance(name, CostModel):
        return name
    if not isinstance(name, str) or name not in COST_MODELS:
        raise ParameterError("cost", name, f"unknown cost model; one of: {', '.join(COST_MODELS)}")
    return COST_MODELS[name]


def cost_pairs(models=(), convention: str = "physical", objective=None) -> tuple:
    """The (model, level) pairs to compute: each of ``models`` at every level it applies to under
    the Hill ``convention``, then the ``objective`` (model, level) if not among them.

    Raises :class:`CostUndefinedError` (one line) for a model defined at no level under the
    convention, or an objective undefined at its level: before any work.
    """
    check_convention(convention)
    pairs = []
    for m in models:
        model = cost_model(m)
        levels = [lv for lv in LEVELS if model.applies(lv, convention)]
        if not levels:
            raise CostUndefinedError(
                "cost", model.name, f"is defined at no level under the {convention} Hill convention"
            )
        pairs += [(model.name, lv) for lv in levels]
    if objective is not None:
        model, level = cost_model(objective[0]), objective[1]
        model.check(level, convention)
        if (model.name, level) not in pairs:
            pairs.append((model.name, level))
    return tuple(dict.fromkeys(pairs))


DEFAULT_OBJECTIVE = ("work", "contractile")  # COT_Fh, the paper's


def cot_variable(model: str, level: str) -> str:
    """The sweep's name of a cost: ``COT_<level>_<model>``."""
    return f"COT_{level}_{model}"


# ---------------------------------------------------------------------------- a step's costs


def _plain(x):
    """A float as it is, an array as a (nested) list: JSON types."""
    return x if isinstance(x, float) else np.asarray(x, dtype=float).tolist()


def _scalar(x):
    """A 0-d result as a float, arrays as they are."""
    x = np.asarray(x, dtype=float)
    return float(x) if x.ndim == 0 else x


@dataclass(frozen=True, kw_only=True)
class Costs:
    """A step's costs by model and level (values float, or arrays for a batch).

    Attributes
    ----------
    energy : mapping model -> level -> float or ndarray
        The model's integral over the step, summed over actuators and phases (J; N s for
        ``force-time``); a level the model does not apply to is absent.
    mass : float
        M, kg.
    g : float
        m/s^2.
    step_length : float
        L, m (the template's).
    step_time : float or None
        t_stance + t_flight, s (for models normalized by time; :func:`step_costs` sets it).
    models : mapping name -> CostModel
        The model objects used (their normalization decides :meth:`cot`).
    """

    __repr__ = compact_repr  # the shapes of the arrays, not their values

    energy: Mapping[str, Mapping[str, float | np.ndarray]]
    mass: float
    g: float
    step_length: float
    step_time: float | None = None
    models: Mapping[str, CostModel] = field(default_factory=dict)

    def _model(self, model: str) -> CostModel:
        return self.models.get(model) or cost_model(model)

    def value(self, model: str = "work", level: str = "contractile"):
        """The step's integral of ``model`` at ``level``; ParameterError naming them if absent."""
        check_level(level)
        if model not in self.energy:
            raise ParameterError("cost", model, f"not computed here (computed: {', '.join(self.energy) or 'none'})")
        if level not in self.energy[model]:
            have = ", ".join(self.energy[model]) or "none"
            raise ParameterError("level", level, f"cost model {model!r} has no value there (levels: {have})")
        return self.energy[model][level]

    def cot(self, model: str = "work", level: str = "contractile"):
        """energy / (M g L) through :func:`~biped_hill.energetics.cost_of_transport`; for a model
        normalized by time (``force-time``) the same division by M g t_step."""
        from .energetics import cost_of_transport  # here: energetics loads the model (Pinocchio)

        value = self.value(model, level)
        if self._model(model).normalization == "time":
            if self.step_time is None:
                raise ParameterError("step_time", None, f"cost model {model!r} is normalized by the step time")
            return cost_of_transport(value, self.mass, self.g, self.step_time)
        return cost_of_transport(value, self.mass, self.g, self.step_length)

    def per_kg_m(self, model: str = "work", level: str = "contractile"):
        """J/(kg m) = cot * g (energy per body mass and distance; not defined for ``force-time``)."""
        if self._model(model).normalization != "distance":
            raise ParameterError("cost", model, "is not an energy per distance (no J/(kg m))")
        return self.cot(model, level) * self.g

    def to_dict(self, per_kg_m: bool = False) -> dict:
        """``{"model": {"level": COT}}`` (J/(kg m) with ``per_kg_m``, energy-per-distance models
        only); a level a model does not apply to is absent. Plain floats (lists for a batch)."""
        out = {}
        for model, levels in self.energy.items():
            if per_kg_m and self._model(model).normalization != "distance":
                continue
            f = self.per_kg_m if per_kg_m else self.cot
            out[model] = {level: _plain(f(model, level)) for level in LEVELS if level in levels}
        return out


def step_costs(
    models: Iterable,
    flows: Mapping[str, tuple[PhaseFlow, PhaseFlow]],
    mass: float,
    g: float,
    step_length: float,
    *,
    convention: str = "physical",
) -> Costs:
    """Each model at each level of ``flows`` it applies to.

    Parameters
    ----------
    models : iterable of str or CostModel
        Names of :data:`COST_MODELS` or model objects (e.g. ``COST_MODELS["joule"]`` replaced).
    flows : mapping level -> (stance PhaseFlow, flight PhaseFlow)
        Each phase is integrated on its own (a jump at take-off carries no work), then summed
        over actuators per phase, stance plus flight.
    mass, g, step_length : float
        M (kg), g (m/s^2), L (m).
    convention : {"physical", "paper"}
        The Hill convention of the contractile flows (models not defined under it are skipped
        there, as at levels they do not apply to).

    Returns
    -------
    Costs
    """
    check_convention(convention)
    for level in flows:
        check_level(level)
    chosen = {}
    for m in models:
        model = cost_model(m)
        chosen[model.name] = model
    energy: dict[str, dict] = {}
    for name, model in chosen.items():
        energy[name] = {}
        for level in LEVELS:
            if level in flows and model.applies(level, convention):
                stance, flight = flows[level]
                energy[name][level] = _scalar(model.energy(stance).sum(axis=-1) + model.energy(flight).sum(axis=-1))
    step_time = None
    if flows:
        stance, flight = next(iter(flows.values()))
        step_time = stance.duration + flight.duration
    return Costs(
        energy=energy, mass=float(mass), g=float(g), step_length=float(step_length), step_time=step_time, models=chosen
    )


# ---------------------------------------------------------------------------- the energy budget


@dataclass(frozen=True, kw_only=True)
class EnergyBudget:
    """Where a step's energy goes (J; float, or arrays for a batch).

    The balance: net actuator work at the contractile elements = impact loss + damper dissipation
    + touch-down height residual + change of the springs' stored energy (+ :attr:`residual`); at
    the muscle ends and the joints, net work = impact loss + height residual
    (+ :attr:`muscle_end_residual`). Stored energies change per phase (the take-off jump of T,
    and with it of x_a, carries no work; its energy is :attr:`takeoff_jump`, outside the balance).

    Attributes
    ----------
    positive, negative : mapping level -> J
        int max(P, 0) dt and int max(-P, 0) dt over the step (summed over actuators), >= 0.
    impact_loss : float
        Kinetic energy lost at the planned touch-down.
    height_residual : float
        M g dz, dz the flight's hip height at t_f minus the next step's planned hip height.
    dissipation : float
        int c1 (dx_a/dt)^2 dt, the dampers.
    tendon_stored, tendon_returned : float
        int max(P_t, 0) dt and int max(-P_t, 0) dt, P_t = T (dx_m - dx_a)/dt the power the tendons
        absorb (d/dt T^2 / (2 k2)).
    spring_stored, spring_returned : float
        The same for the parallel springs, P_p = k1 (x_a - x_a0) dx_a/dt.
    tendon_change, spring_change : float
        Stored energy at the end minus the start of each phase, summed over phases (from the states).
    takeoff_jump : float
        Stored elastic energy at the first flight sample minus the last stance sample.
    body_change : float or None
        The body's mechanical energy (kinetic + potential) at the end minus the start of each
        phase, summed, when given to :func:`energy_budget` (it splits the residual).
    """

    __repr__ = compact_repr  # the shapes of the arrays, not their values

    positive: Mapping[str, float | np.ndarray]
    negative: Mapping[str, float | np.ndarray]
    impact_loss: float
    height_residual: float
    dissipation: float | np.ndarray
    tendon_stored: float | np.ndarray
    tendon_returned: float | np.ndarray
    tendon_change: float | np.ndarray
    spring_stored: float | np.ndarray
    spring_returned: float | np.ndarray
    spring_change: float | np.ndarray
    takeoff_jump: float | np.ndarray
    body_change: float | None = None

    @property
    def net(self) -> dict:
        """positive - negative per level: the signed work the actuators do on the body, J."""
        return {level: self.positive[level] - self.negative[level] for level in self.positive}

    @property
    def work(self) -> dict:
        """positive + negative per level: the model ``work``'s int |P| dt, J."""
        return {level: self.positive[level] + self.negative[level] for level in self.positive}

    @property
    def elastic_change(self):
        """tendon_change + spring_change, J."""
        return self.tendon_change + self.spring_change

    @property
    def tendon_share(self):
        """The tendons' returned energy over the muscle-end positive work (humans: 0.3-0.6 at
        3-4.5 m/s)."""
        return self.tendon_returned / self.positive["muscle_end"]

    @property
    def residual(self):
        """net contractile work - (impact loss + dissipation + height residual + elastic change), J."""
        return self.net["contractile"] - (
            self.impact_loss + self.dissipation + self.height_residual + self.elastic_change
        )

    @property
    def muscle_end_residual(self):
        """net muscle-end work - (impact loss + height residual), J."""
        return self.net["muscle_end"] - (self.impact_loss + self.height_residual)

    def to_dict(self) -> dict:
        """The record as plain JSON types (J): every field, then ``net``, ``work``,
        ``elastic_change``, ``tendon_share``, ``residual``, ``muscle_end_residual`` and, with
        :attr:`body_change`, ``parts``."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out.update(
            net=self.net,
            work=self.work,
            elastic_change=self.elastic_change,
            tendon_share=self.tendon_share,
            residual=self.residual,
            muscle_end_residual=self.muscle_end_residual,
        )
        if self.body_change is not None:
            out["parts"] = self.parts

        def plain(x):
            return {k: plain(v) for k, v in x.items()} if isinstance(x, Mapping) else (None if x is None else _plain(x))

        return plain(out)

    @property
    def parts(self) -> dict:
        """:attr:`residual` split into identities (rounding: "contractile - muscle end", the Hill
        law sample by sample; "muscle end - joint", tau = -R^T T; "state", the body's energy at the
        phase ends against impact loss and height residual) and quadrature errors of the
        trapezoidal rule against the states' energies ("body quadrature", "elastic quadrature", O(h^2)).
        Needs :attr:`body_change`; the parts sum to :attr:`residual`."""
        if self.body_change is None:
            raise ParameterError("body_change", None, "give energy_budget the body's energies to split the residual")
        elastic_rate = (self.tendon_stored - self.tendon_returned) + (self.spring_stored - self.spring_returned)
        net = self.net
        return {
            "contractile - muscle end": net["contractile"] - net["muscle_end"] - self.dissipation - elastic_rate,
            "muscle end - joint": net["muscle_end"] - net["joint"],
            "state": self.body_change - self.impact_loss - self.height_residual,
            "body quadrature": net["joint"] - self.body_change,
            "elastic quadrature": elastic_rate - self.elastic_change,
        }


def body_energies(robot, plan) -> np.ndarray:
    """The body's kinetic + potential energy (Pinocchio) at the (start, end) of the plan's
    (stance, flight), shape (2, 2), J: the ``body_energy`` of :func:`energy_budget`."""
    import pinocchio as pin

    model, data = robot.model, robot.data
    return np.array(
        [
            [
                pin.computeKineticEnergy(model, data, tr.q[k], tr.v[k])
                + pin.computePotentialEnergy(model, data, tr.q[k])
                for k in (0, -1)
            ]
            for tr in (plan.stance, plan.flight)
        ]
    )


def energy_budget(
    flows: Mapping[str, tuple[PhaseFlow, PhaseFlow]],
    x_a: tuple[np.ndarray, np.ndarray],
    hill,
    impact_loss: float,
    touchdown_dz: float,
    mass: float,
    g: float,
    body_energy=None,
) -> EnergyBudget:
    """The energy budget of one step (physical Hill convention).

    Parameters
    ----------
    flows : mapping level -> (stance PhaseFlow, flight PhaseFlow)
        All three :data:`LEVELS` (contractile flows in the physical convention).
    x_a : (stance, flight) ndarrays, shape (..., n, m)
        Parallel-group lengths, m.
    hill : HillParams (or HillBatch)
        k1, k2, c1, x_a0 per muscle; its convention must be "physical" (the paper's convention
        feeds F = -T to the Hill law, whose springs then do not carry the tension's energy).
    impact_loss : float
        Kinetic energy lost at the planned touch-down, J (``plan.impact_energy_loss``).
    touchdown_dz : float
        The flight's hip height at t_f minus the next step's planned one, m
        (``plan.residuals.touchdown_hip_error[1]``).
    mass, g : float
        kg, m/s^2.
    body_energy : array_like, shape (2, 2), optional
        The body's kinetic + potential energy at the (start, end) of (stance, flight), J
        (:func:`body_energies`): then :attr:`EnergyBudget.parts` splits the residual.
    """
    missing = [level for level in LEVELS if level not in flows]
    if missing:
        raise ParameterError(
            "flows", sorted(flows), f"the energy budget needs every level (missing {', '.join(missing)})"
        )
    if check_convention(hill.convention, "hill.convention") != "physical":
        raise CostUndefinedError(
            "hill.convention", hill.convention, "the energy budget holds in the physical Hill convention only"
        )
    m = flows["muscle_end"][0].force.shape[-1]
    p = {k: np.asarray(v, dtype=float)[..., None, :] for k, v in hill.arrays(m).items()}  # (..., 1, m)
    positive, negative = {}, {}
    for level in LEVELS:
        parts = [(f.t, f.power) for f in flows[level]]
        positive[level] = _scalar(sum(positive_work(t, pw, axis=-2).sum(axis=-1) for t, pw in parts))
        negative[level] = _scalar(sum(negative_work(t, pw, axis=-2).sum(axis=-1) for t, pw in parts))
    totals = dict.fromkeys(("diss", "t+", "t-", "s+", "s-", "dt", "ds"), 0.0)
    ends = []
    for end, con, xa in zip(flows["muscle_end"], flows["contractile"], x_a, strict=True):
        t, tension, dx_m, dx_a = end.t, end.force, -end.velocity, -con.velocity
        stretch = xa - p["x_a0"]
        tendon_power = tension * (dx_m - dx_a)
        spring_power = p["k1"] * stretch * dx_a
        totals["diss"] = totals["diss"] + signed_work(t, p["c1"] * dx_a**2, axis=-2).sum(axis=-1)
        totals["t+"] = totals["t+"] + positive_work(t, tendon_power, axis=-2).sum(axis=-1)
        totals["t-"] = totals["t-"] + negative_work(t, tendon_power, axis=-2).sum(axis=-1)
        totals["s+"] = totals["s+"] + positive_work(t, spring_power, axis=-2).sum(axis=-1)
        totals["s-"] = totals["s-"] + negative_work(t, spring_power, axis=-2).sum(axis=-1)
        tendon = np.sum(tension**2 / (2.0 * p["k2"]), axis=-1)  # (..., n)
        spring = np.sum(0.5 * p["k1"] * stretch**2, axis=-1)
        totals["dt"] = totals["dt"] + tendon[..., -1] - tendon[..., 0]
        totals["ds"] = totals["ds"] + spring[..., -1] - spring[..., 0]
        ends.append((tendon + spring)[..., [0, -1]])
    body_change = None
    if body_energy is not None:
        e = np.asarray(body_energy, dtype=float)
        if e.shape != (2, 2):
            raise ParameterError("body_energy", e.shape, "must have shape (2, 2): (stance, flight) x (start, end)")
        body_change = float((e[0, 1] - e[0, 0]) + (e[1, 1] - e[1, 0]))
    return EnergyBudget(
        positive=positive,
        negative=negative,
        impact_loss=float(impact_loss),
        height_residual=float(mass * g * touchdown_dz),
        dissipation=_scalar(totals["diss"]),
        tendon_stored=_scalar(totals["t+"]),
        tendon_returned=_scalar(totals["t-"]),
        tendon_change=_scalar(totals["dt"]),
        spring_stored=_scalar(totals["s+"]),
        spring_returned=_scalar(totals["s-"]),
        spring_change=_scalar(totals["ds"]),
        takeoff_jump=_scalar(ends[1][..., 0] - ends[0][..., 1]),
        body_change=body_change,
    )
