"""A step's costs by model and level (:class:`Costs`) and how they are computed (:func:`step_costs`).

:func:`step_costs` integrates each phase on its own (a jump at take-off carries no work) and sums
phases and actuators; :meth:`Costs.cot` divides by M g L through
:func:`~biped_hill.energetics.cost_of_transport`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from ..display import compact_repr
from ..errors import ParameterError
from ..params import check_convention
from .flows import LEVELS, PhaseFlow, _plain, _scalar, check_level
from .models import CostModel, cost_model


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
        from ..energetics import cost_of_transport  # here: energetics loads the model (Pinocchio)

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
