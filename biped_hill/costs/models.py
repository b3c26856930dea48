"""The cost models: named ways to price one phase's flow (:data:`COST_MODELS`, :func:`cost_model`).

Each model turns a :class:`~biped_hill.costs.flows.PhaseFlow` into energy per actuator; the
formulas, constants and sources are in docs/model.md ("What a step costs").
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from ..errors import ParameterError
from ..params import check_convention
from ..quadrature import absolute_work, signed_work
from .flows import CONVENTIONS, LEVELS, CostUndefinedError, PhaseFlow, check_level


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
        return flow.absolute_work


@dataclass(frozen=True)
class Positive(CostModel):
    """int max(P, 0) dt: negative work is free (ideal regeneration or elastic recovery)."""

    name: ClassVar[str] = "positive"

    def energy(self, flow: PhaseFlow) -> np.ndarray:
        return flow.positive_work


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
        return flow.positive_work / self.efficiency_positive + flow.negative_work / self.efficiency_negative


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
        mech = flow.signed_work if self.regen else flow.positive_work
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
