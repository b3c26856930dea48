"""The drivers of the forward verification: verify_level (one level: simulate the step, then
compare it with the plan) and verify_gait (the levels asked for, with their input checks)."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..gait import GaitResult
from ..model import BASE, JOINTS, Robot, robot_or_shipped
from ..params import check_type
from .phases import FlightSimulation, simulate_flight_to_touchdown, simulate_stance, takeoff_state
from .results import LevelVerification, Verification
from .rhs import _first_zero, _n_muscles
from .settings import LEVELS, VerifySettings, _Budget
from .steps import check_steps, return_map, simulate_steps
from .touchdown import _early_reason, planned_ground_crossings, touchdown_errors


def _check_level(result: GaitResult, level: str) -> None:
    if level not in LEVELS:
        raise ParameterError("level", level, f"must be one of {', '.join(LEVELS)}")
    if level == "contractile" and np.any(result.hill.arrays(_n_muscles(result))["c1"] <= 0.0):
        raise ParameterError(
            "c1",
            result.hill.c1,
            "must be > 0 for the contractile-level verification (c1 dx_a/dt = F - k1 (x_a - x_a0) - F_h "
            "is singular at c1 = 0)",
        )


def verify_level(robot: Robot, result: GaitResult, level: str, settings: VerifySettings | None = None, crossings=None):
    """Simulate one step open loop at one level and compare it with the plan.

    Parameters
    ----------
    robot : Robot
        The model the gait was planned on (its Data is reused).
    result : GaitResult
    level : {"muscle-end", "contractile"}
    settings : VerifySettings, optional
    crossings : GroundCrossings, optional
        The plan's :func:`planned_ground_crossings` when already known (None: compute them).

    Returns
    -------
    LevelVerification
    """
    settings = settings or VerifySettings()
    _check_level(result, level)
    budget = _Budget(settings, level)  # every integration counts against the level's budget
    sol_s, grf = simulate_stance(robot, result, level, settings, budget)
    y_takeoff, fh_impulse = takeoff_state(result, level, settings, sol_s.y[:, -1])
    flight = simulate_flight_to_touchdown(robot, result, level, settings, budget, y_takeoff)
    if crossings is None:
        crossings = planned_ground_crossings(robot, result.plan)
    return _compare(robot, result, level, settings, sol_s, grf, flight, fh_impulse, crossings)


def _compare(robot, result, level, settings, sol_s, grf, flight: FlightSimulation, fh_impulse, crossings):
    """The LevelVerification of a simulated step against the plan."""
    s, f = result.plan.stance, result.plan.flight
    sol_f = flight.sol
    n_f = min(len(sol_f.t), len(f.t))
    q_flight = sol_f.y[:6, :n_f].T
    err_s = np.abs(sol_s.y[:6].T - s.q)
    err_f = np.abs(q_flight - f.q[:n_f])
    hip_err = max(
        np.max(np.linalg.norm(sol_s.y[:2].T - s.q[:, BASE], axis=1)),
        np.max(np.linalg.norm(q_flight[:, BASE] - f.q[:n_f, BASE], axis=1)),
    )
    found = flight.state is not None
    td_hip = td_toe = loss = v_plus = None
    if found:
        td_hip, td_toe, loss, v_plus = touchdown_errors(robot, f, flight.state)
    max_s = float(np.max(err_s[:, JOINTS]))
    max_f = float(np.max(err_f[:, JOINTS]))
    td_time = flight.time
    time_error = None if td_time is None else td_time - float(f.t[-1])
    return LevelVerification(
        level=level,
        t_stance=sol_s.t,
        t_flight=sol_f.t[:n_f],
        q_stance=sol_s.y[:6].T,
        q_flight=q_flight,
        max_angle_error_stance=max_s,
        max_angle_error_flight=max_f,
        max_hip_error=float(hip_err),
        touchdown_time=td_time,
        touchdown_time_error=time_error,
        touchdown_hip_error=td_hip,
        touchdown_toe_error=td_toe,
        first_grf_zero_time=_first_zero(sol_s.t, grf[:, 1]),
        min_grf_z=float(np.min(grf[:, 1])),
        impact_energy_loss=loss,
        takeoff_fh_impulse=fh_impulse,
        v_plus=v_plus,
        evaluations=int(sol_s.nfev + flight.evaluations),
        touchdown_kind=flight.kind,
        early_touchdown_reason=_early_reason(time_error, td_time, crossings, float(f.t[-1])),
        passed=bool(found and max(max_s, max_f) < settings.target),
        lands_on_plan=bool(
            found
            and abs(time_error) <= settings.landing_time_tol
            and float(np.linalg.norm(td_toe)) <= settings.landing_foothold_tol
        ),
    )


def verify_gait(
    result: GaitResult,
    *,
    robot: Robot | None = None,
    levels=LEVELS,
    settings: VerifySettings | None = None,
    steps: int | None = None,
) -> Verification:
    """Run the forward check of ``result`` (a GaitResult) at each of ``levels`` (default both),
    on ``robot``, the model the gait was planned with (default: the shipped biped5).

    With ``steps`` = N also simulate N open-loop steps at the muscle-end level, legs swapped at
    each touch-down (:func:`~biped_hill.verify.steps.simulate_steps`: does it repeat?), and
    linearize the step-to-step map at the plan's start (:func:`~biped_hill.verify.steps.return_map`:
    its Floquet multipliers, stable or unstable).
    """
    robot = robot_or_shipped(robot)
    check_type("result", result, GaitResult, optional=False)
    check_type("settings", settings, VerifySettings)
    settings = settings or VerifySettings()
    if isinstance(levels, str):
        levels = (levels,)
    given = levels
    try:
        levels = tuple(levels)
    except TypeError:
        raise ParameterError("levels", levels, f"must be a sequence of {', '.join(LEVELS)}") from None
    if not levels:
        raise ParameterError("levels", given, f"needs at least one of {', '.join(LEVELS)} (nothing would be checked)")
    for level in levels:  # refuse bad input before any level is computed
        _check_level(result, level)
    if steps is not None:
        check_steps(steps)  # before any work
    crossings = planned_ground_crossings(robot, result.plan)
    checked = {lv: verify_level(robot, result, lv, settings, crossings) for lv in levels}
    run = the_map = None
    if steps is not None:
        run, the_map = simulate_steps(robot, result, steps, settings), return_map(robot, result, settings)
    return Verification(settings, checked, float(result.plan.flight.t[-1]), crossings.down, run, the_map)
