"""Results of the forward verification: LevelVerification (one level) and Verification (a gait
at one or both levels), with their plain-JSON ``to_dict``."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..display import html_table, short_repr
from ..jsonio import to_jsonable
from .settings import VerifySettings


@dataclass(frozen=True, kw_only=True)
class LevelVerification:
    """One level of the forward check.

    Attributes
    ----------
    level : str
        "muscle-end" or "contractile".
    t_stance, t_flight : ndarray, shape (n_s,), (n_f,)
        Plan sample times the simulation is compared at, s (flight: up to the simulated
        touch-down).
    q_stance, q_flight : ndarray, shape (n_s, 6), (n_f, 6)
        Simulated configurations at those times.
    max_angle_error_stance, max_angle_error_flight : float
        Largest |joint angle - plan| in each phase, rad.
    max_hip_error : float
        Largest |hip position - plan| over the step, m.
    touchdown_time : float or None
        Simulated touch-down, s from the start of the step (None: no touch-down found).
    touchdown_time_error : float or None
        Simulated minus planned touch-down time, s.
    touchdown_hip_error, touchdown_toe_error : ndarray, shape (2,), or None
        Simulated hip and swing toe at touch-down minus the plan's flight end, m.
    first_grf_zero_time : float or None
        First time in stance the simulated vertical ground reaction reaches zero (None: never).
    min_grf_z : float
        Lowest simulated vertical ground reaction in stance, N.
    impact_energy_loss : float or None
        Kinetic energy lost in the simulated touch-down, J.
    takeoff_fh_impulse : ndarray, shape (4,)
        Impulse of the contractile forces applied at take-off, N s (zero at the muscle-end
        level or without ``takeoff_jump``).
    v_plus : ndarray, shape (6,), or None
        Velocity after the simulated touch-down.
    evaluations : int
        Right-hand-side evaluations of the integrator.
    touchdown_kind : str or None
        "crossing" (the toe crossed the ground) or "tangential" (it reached the ground at the
        planned time without crossing it, within TANGENTIAL_TOL).
    early_touchdown_reason : str or None
        Why the simulated touch-down comes more than EARLY_TOL before the planned one (None
        when it does not): the plan's own swing toe reaching the ground first, with the times.
    passed : bool
        Joint-angle error below the target over the whole step, and a touch-down found: the
        simulation tracks the plan until contact (``tracks_plan``, the same verdict).
    lands_on_plan : bool or None
        The simulated touch-down comes within the settings' landing_time_tol (1 ms) of the
        planned one and its swing toe within landing_foothold_tol (5 mm) of the planned
        foothold (None: not computed).
    """

    level: str
    t_stance: np.ndarray
    t_flight: np.ndarray
    q_stance: np.ndarray
    q_flight: np.ndarray
    max_angle_error_stance: float
    max_angle_error_flight: float
    max_hip_error: float
    touchdown_time: float | None
    touchdown_time_error: float | None
    touchdown_hip_error: np.ndarray | None
    touchdown_toe_error: np.ndarray | None
    first_grf_zero_time: float | None
    min_grf_z: float
    impact_energy_loss: float | None
    takeoff_fh_impulse: np.ndarray
    v_plus: np.ndarray | None
    evaluations: int
    touchdown_kind: str | None
    early_touchdown_reason: str | None
    passed: bool
    lands_on_plan: bool | None = None

    @property
    def tracks_plan(self) -> bool:
        """The joint angles stay within the target of the plan until contact (``passed``)."""
        return self.passed

    def to_dict(self) -> dict:
        """The level's verdict and errors as plain JSON types (:func:`~biped_hill.jsonio.to_jsonable`;
        the simulated trajectories are left out)."""
        return to_jsonable(
            {
                "max_angle_error_stance": self.max_angle_error_stance,
                "max_angle_error_flight": self.max_angle_error_flight,
                "max_hip_error": self.max_hip_error,
                "touchdown_time": self.touchdown_time,
                "touchdown_time_error": self.touchdown_time_error,
                "touchdown_kind": self.touchdown_kind,
                "touchdown_hip_error": self.touchdown_hip_error,
                "touchdown_toe_error": self.touchdown_toe_error,
                "first_grf_zero_time": self.first_grf_zero_time,
                "min_grf_z": self.min_grf_z,
                "impact_energy_loss": self.impact_energy_loss,
                "takeoff_fh_impulse": self.takeoff_fh_impulse,
                "evaluations": self.evaluations,
                "early_touchdown_reason": self.early_touchdown_reason,
                "passed": self.passed,
                "tracks_plan": self.tracks_plan,
                "lands_on_plan": self.lands_on_plan,
            }
        )


@dataclass(frozen=True, repr=False)
class Verification:
    """The forward check of one gait at one or both levels.

    Attributes
    ----------
    settings : VerifySettings
    levels : dict of level name -> LevelVerification
    planned_touchdown_time : float or None
        The plan's touch-down, s from the start of the step.
    planned_first_contact_time : float or None
        First time in the planned flight that the plan's own swing toe reaches the ground from
        above before the planned touch-down, s (None: it stays above the ground until then).
    steps : StepsRun or None
        Several open-loop steps at the muscle-end level (``verify_gait(..., steps=N)``), or None.
    return_map : ReturnMap or None
        The step-to-step map linearized at the plan's start, with its Floquet multipliers.
    """

    settings: VerifySettings
    levels: dict = field(default_factory=dict)  # level name -> LevelVerification
    planned_touchdown_time: float | None = None
    planned_first_contact_time: float | None = None
    steps: object = None
    return_map: object = None

    @property
    def passed(self) -> bool:
        """Every level tracks the plan until contact (the verdict says no more than that)."""
        return all(v.passed for v in self.levels.values())

    @property
    def tracks_plan(self) -> bool:
        """Every level tracks the plan until contact (``passed``)."""
        return self.passed

    @property
    def lands_on_plan(self) -> bool:
        """Every level lands on the plan (touch-down time and foothold within the tolerances)."""
        return all(bool(v.lands_on_plan) for v in self.levels.values())

    def _rows(self) -> list[tuple[str, str]]:
        rows = [
            ("passed", str(self.passed)),
            ("target", f"{self.settings.target:g} rad"),
            ("lands on the plan", str(self.lands_on_plan)),
        ]
        for name, lv in self.levels.items():
            worst = max(lv.max_angle_error_stance, lv.max_angle_error_flight)
            rows.append((name, f"{'pass' if lv.passed else 'FAIL'}, max angle error {worst:.2e} rad"))
        return rows

    def __repr__(self) -> str:
        """The verdicts only (the simulated trajectories are in ``levels``)."""
        return short_repr("Verification", self._rows())

    def to_dict(self) -> dict:
        """Each level's :meth:`LevelVerification.to_dict`, the planned touch-down and first contact, the
        verdict, the target and the integrator settings, as plain JSON types; ``biped-hill verify
        --json`` prints it."""
        st = self.settings
        return to_jsonable(
            {
                "levels": {name: lv.to_dict() for name, lv in self.levels.items()},
                "planned_touchdown_time": self.planned_touchdown_time,
                "planned_first_contact_time": self.planned_first_contact_time,
                "passed": self.passed,
                "target": st.target,
                "settings": {"rtol": st.rtol, "atol": st.atol, "method": st.method, "takeoff_jump": st.takeoff_jump},
                "tracks_plan": self.tracks_plan,
                "lands_on_plan": self.lands_on_plan,
                "landing_tolerances": {"time": st.landing_time_tol, "foothold": st.landing_foothold_tol},
                **({} if self.steps is None else {"repeats": self.steps.to_dict()}),
                **({} if self.return_map is None else {"return_map": self.return_map.to_dict()}),
            }
        )

    def _repr_html_(self) -> str:
        return html_table("Verification", self._rows())
