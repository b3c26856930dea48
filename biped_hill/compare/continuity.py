"""Is each actuation's cheapest cost continuous in speed? The jumps between neighbouring speeds.

A comparison samples speed at a few values; between two neighbours the optimum's cost may change
steeply because the cost of running does, or because one of the two searches (a small, seeded
budget) ended far from the other's optimum. Each record of :func:`~biped_hill.compare.run.run_task`
carries the same gait-and-actuation point (unit-cube coordinates) scored at both speeds: the
lower speed's optimum at this speed (the warm start) and this optimum at the lower speed.
:func:`speed_steps` reads them into one :class:`SpeedStep` per neighbouring pair and actuation:

- a *jump*: both speeds found a feasible optimum and the objective changes by more than
  ``tolerance`` of the smaller of the two;
- a *missed point*: the other speed's optimum, scored at this speed, is feasible and cheaper than
  this speed's optimum (or this speed found none): this speed's search did not find its least cost.
  The informative one is the lower speed's (``missed_lower``): the upper speed's search starts
  from the lower optimum and keeps the cheapest point it scored, so ``missed_upper`` fires only if
  that warm start was lost (a check of the engine, not of the costs);
- a *feasibility change*: one speed found a feasible optimum and the other did not.

After :func:`~biped_hill.compare.run.backward_pass` no missed point of a lower speed remains (the
pass gives that speed the cheaper point); ``adopted`` marks the speeds it changed. Nothing here
plans a gait: the numbers are the records'.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError

JUMP_TOLERANCE = 0.25  # a change of the objective above this fraction of the smaller cost is a jump
CHEAPER = 1e-9  # relative margin below which a point is not counted as cheaper (round-off)


def _cost(rec: dict) -> float:
    c = rec.get("cost")
    return float(c) if rec.get("found") and c is not None and math.isfinite(c) else math.nan


def _scored(d: dict | None) -> tuple[float, bool]:
    """(cost, feasible) of a point scored at the other speed (NaN, False when not scored)."""
    if not d or d.get("cost") is None or d.get("violation") is None:
        return math.nan, False
    return float(d["cost"]), float(d["violation"]) == 0.0 and math.isfinite(float(d["cost"]))


def _forward_cost(rec: dict) -> float:
    """The forward optimum's cost of a record the backward pass changed (NaN otherwise)."""
    b = rec.get("backward") or {}
    return math.nan if b.get("forward_cost") is None else float(b["forward_cost"])


def cheaper(other: float, feasible: bool, mine: float) -> bool:
    """Whether a point of cost ``other`` (feasible or not) beats an optimum of cost ``mine`` (NaN:
    none found) by more than :data:`CHEAPER`: the one rule of the check and the backward pass."""
    return feasible and (math.isnan(mine) or other < mine * (1.0 - CHEAPER))


@dataclass(frozen=True, kw_only=True)
class SpeedStep:
    """One actuation between two neighbouring speeds.

    Attributes
    ----------
    actuation : str
    lower, upper : float
        The two speeds, m/s.
    cost_lower, cost_upper : float
        The objective's COT at each speed's optimum (NaN: none found).
    change : float
        (cost_upper - cost_lower) / min(cost_lower, cost_upper) (NaN unless both found).
    lower_optimum_at_upper, upper_optimum_at_lower : float
        The other speed's optimum scored here (NaN: not scored or not plannable).
    lower_optimum_feasible_at_upper, upper_optimum_feasible_at_lower : bool
    jump : bool
        ``|change| > tolerance``.
    missed_lower, missed_upper : bool
        That speed's search missed a cheaper feasible point (the other speed's optimum);
        ``missed_upper`` only if the upper search lost its warm start (module docstring).
    feasibility_changes : bool
    adopted : bool
        The lower speed's optimum is its upper neighbour's, given by the backward pass
        (:func:`~biped_hill.compare.run.backward_pass`; its forward optimum cost ``forward_cost``).
    forward_cost : float
        The lower speed's forward optimum's cost when adopted (NaN: none found, or not adopted).
    tolerance : float
    """

    actuation: str
    lower: float
    upper: float
    cost_lower: float
    cost_upper: float
    change: float
    lower_optimum_at_upper: float
    upper_optimum_at_lower: float
    lower_optimum_feasible_at_upper: bool
    upper_optimum_feasible_at_lower: bool
    jump: bool
    missed_lower: bool
    missed_upper: bool
    feasibility_changes: bool
    tolerance: float
    adopted: bool = False
    forward_cost: float = math.nan

    @property
    def flagged(self) -> bool:
        """A jump, a missed point or a change of feasibility."""
        return self.jump or self.missed_lower or self.missed_upper or self.feasibility_changes

    def describe(self) -> str:
        """What the step shows, in words."""
        out = []
        if self.jump:
            out.append(f"jump of {100 * self.change:+.0f} % (more than {100 * self.tolerance:.0f} %)")
        if self.feasibility_changes:
            out.append(
                "feasible only at " + (f"{self.lower:g}" if math.isnan(self.cost_upper) else f"{self.upper:g}") + " m/s"
            )
        if self.missed_lower:
            out.append(
                f"the search at {self.lower:g} m/s missed a cheaper point: the {self.upper:g} m/s optimum costs "
                f"{self.upper_optimum_at_lower:.4g} there"
            )
        if self.adopted:
            was = "none found" if math.isnan(self.forward_cost) else f"{self.forward_cost:.4g}"
            out.append(f"the {self.lower:g} m/s optimum is the {self.upper:g} m/s one (backward pass; forward: {was})")
        if self.missed_upper:
            out.append(
                f"the search at {self.upper:g} m/s missed a cheaper point: the {self.lower:g} m/s optimum costs "
                f"{self.lower_optimum_at_upper:.4g} there"
            )
        return "; ".join(out) if out else "continuous"


def speed_steps(records: list[dict], tolerance: float = JUMP_TOLERANCE) -> list[SpeedStep]:
    """Every neighbouring pair of speeds of every actuation in ``records`` (the comparison's task
    records, any order), by actuation then speed.

    Parameters
    ----------
    records : list of dict
        :func:`~biped_hill.compare.run.run_task`'s records.
    tolerance : float
        The relative change of the objective above which a step is a jump (> 0).
    """
    if isinstance(tolerance, bool) or not isinstance(tolerance, int | float) or not tolerance > 0:
        raise ParameterError("tolerance", tolerance, "must be a number > 0 (a fraction of the cost)")
    tolerance = float(tolerance)
    by = {}
    for rec in records:
        by.setdefault(rec["actuation"], {})[int(rec["index"])] = rec
    steps = []
    for act, recs in by.items():
        for i in sorted(recs):
            if i == 0 or i - 1 not in recs:
                continue
            lo, hi = recs[i - 1], recs[i]
            c_lo, c_hi = _cost(lo), _cost(hi)
            nb = hi.get("neighbour") or {}
            at_hi, ok_hi = _scored(nb.get("lower_optimum_here"))
            at_lo, ok_lo = _scored(nb.get("here_at_lower"))
            both = math.isfinite(c_lo) and math.isfinite(c_hi)
            change = (c_hi - c_lo) / min(c_lo, c_hi) if both and min(c_lo, c_hi) > 0 else math.nan
            steps.append(
                SpeedStep(
                    actuation=act,
                    lower=float(lo["speed"]),
                    upper=float(hi["speed"]),
                    cost_lower=c_lo,
                    cost_upper=c_hi,
                    change=change,
                    lower_optimum_at_upper=at_hi,
                    upper_optimum_at_lower=at_lo,
                    lower_optimum_feasible_at_upper=ok_hi,
                    upper_optimum_feasible_at_lower=ok_lo,
                    jump=bool(math.isfinite(change) and abs(change) > tolerance),
                    missed_lower=cheaper(at_lo, ok_lo, c_lo),
                    missed_upper=cheaper(at_hi, ok_hi, c_hi),
                    feasibility_changes=math.isfinite(c_lo) != math.isfinite(c_hi),
                    tolerance=tolerance,
                    adopted=lo.get("backward") is not None,
                    forward_cost=_forward_cost(lo),
                )
            )
    return steps


@dataclass(frozen=True, kw_only=True)
class TaskContinuity:
    """One (speed, actuation)'s share of the steps: what the records' rows and Dataset carry.

    Attributes
    ----------
    change_from_lower : float
        The step from the lower speed's ``change`` (NaN at the lowest speed or unless both found).
    jump_from_lower : bool
    missed : bool
        This speed's search missed a cheaper feasible point (a neighbour's optimum).
    """

    change_from_lower: float = math.nan
    jump_from_lower: bool = False
    missed: bool = False


def by_task(steps: list[SpeedStep]) -> dict:
    """(actuation, speed) -> :class:`TaskContinuity` of every speed that is in a step."""
    out: dict = {}
    for st in steps:
        lo, hi = (st.actuation, st.lower), (st.actuation, st.upper)
        prev = out.get(hi, TaskContinuity())
        out[hi] = TaskContinuity(
            change_from_lower=st.change, jump_from_lower=st.jump, missed=prev.missed or st.missed_upper
        )
        prev = out.get(lo, TaskContinuity())
        out[lo] = TaskContinuity(
            change_from_lower=prev.change_from_lower,
            jump_from_lower=prev.jump_from_lower,
            missed=prev.missed or st.missed_lower,
        )
    return out


__all__ = ["CHEAPER", "JUMP_TOLERANCE", "SpeedStep", "TaskContinuity", "by_task", "cheaper", "speed_steps"]
