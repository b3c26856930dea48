"""Simulation of the phases of one verified step: free flight (simulate_flight), the stance with
toe 1 pinned until the planned take-off, the state after take-off (with the contractile jump),
and the flight until the swing toe touches down (by crossing the ground, or tangentially at the
planned time, or later)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..gait import GaitResult
from ..model import Robot
from .rhs import _flight_accel, _grf_along, _n_muscles, _rhs_factory
from .settings import TANGENTIAL_TOL, VerifySettings, _Budget
from .touchdown import swing_toe_height, touchdown_event


def simulate_flight(
    robot: Robot, q0, v0, duration: float, tau_joints=None, settings: VerifySettings | None = None, n_eval: int = 101
):
    """Free flight (no contact) from (q0, v0) for ``duration`` s with ABA.

    Parameters
    ----------
    tau_joints : callable ``(t, q, v) -> (4,)`` joint torques (N m), or None for zero inputs.

    Returns
    -------
    scipy OdeResult with ``t`` (n_eval,) and ``y`` (12, n_eval), ``y = [q, v]``.
    """
    settings = settings or VerifySettings()

    def rhs(t, y):
        q, v = y[:6], y[6:]
        tau = np.zeros(4) if tau_joints is None else tau_joints(t, q, v)
        return np.concatenate([v, _flight_accel(robot, q, v, tau)])

    y0 = np.concatenate([np.asarray(q0, float), np.asarray(v0, float)])
    t_eval = np.linspace(0.0, duration, n_eval)
    return solve_ivp(rhs, (0.0, duration), y0, t_eval=t_eval, **_options(settings))


def _options(settings: VerifySettings) -> dict:
    return dict(method=settings.method, rtol=settings.rtol, atol=settings.atol)


def initial_state(result: GaitResult, level: str) -> np.ndarray:
    """The plan's state at the start of the step, ``[q, v]`` (12,) or ``[q, v, x_a]`` (16,)."""
    s = result.plan.stance
    y0 = np.concatenate([s.q[0], s.v[0]])
    if level == "contractile":
        y0 = np.concatenate([y0, result.stance.contractile.x_a[0]])
    return y0


def simulate_stance(robot: Robot, result: GaitResult, level: str, settings: VerifySettings, budget: _Budget):
    """The stance, toe pinned, from the planned initial state until the planned take-off.

    Returns
    -------
    (OdeResult at the plan's stance samples, simulated ground reaction (n_s, 2) N)
    """
    s, scale = result.plan.stance, settings.tension_scale
    rhs = _rhs_factory(robot, result, level, "stance", scale)
    sol = budget.solve(rhs, (s.t[0], s.t[-1]), initial_state(result, level), t_eval=s.t, **_options(settings))
    return sol, _grf_along(robot, result, level, sol.y.T, sol.t, scale)


def takeoff_state(result: GaitResult, level: str, settings: VerifySettings, y_end: np.ndarray):
    """The state after take-off from the stance's last state y_end, and the impulse (4,) of the
    contractile forces applied there, N s (zero at the muscle-end level or without takeoff_jump)."""
    y_takeoff = y_end.copy()
    fh_impulse = np.zeros(_n_muscles(result))
    if level == "contractile" and settings.takeoff_jump:
        c1 = result.hill.arrays(_n_muscles(result))["c1"]
        jump = result.flight.contractile.x_a[0] - result.stance.contractile.x_a[-1]
        y_takeoff[12:] += jump
        fh_impulse = -c1 * jump
    return y_takeoff, fh_impulse


@dataclass(frozen=True)
class FlightSimulation:
    """The simulated flight of one level.

    Attributes
    ----------
    sol : OdeResult
        The flight at the plan's flight samples (up to the touch-down when it comes first).
    time : float or None
        Simulated touch-down, s (None: none found).
    state : ndarray, shape (12,) or (16,), or None
        State at the touch-down.
    kind : str or None
        "crossing" or "tangential".
    evaluations : int
        Right-hand-side evaluations of the flight's integrations.
    """

    sol: object
    time: float | None
    state: np.ndarray | None
    kind: str | None
    evaluations: int


def simulate_flight_to_touchdown(
    robot: Robot, result: GaitResult, level: str, settings: VerifySettings, budget: _Budget, y_takeoff: np.ndarray
) -> FlightSimulation:
    """The flight from y_takeoff until the swing toe reaches the ground.

    To the planned touch-down; a toe that arrives on the ground without crossing it (the
    COM-anchored plan lands tangentially, at rest) touches down there; otherwise the flight goes
    on, up to its planned duration again.
    """
    f, opts = result.plan.flight, _options(settings)
    touchdown = touchdown_event(robot)
    rhs = _rhs_factory(robot, result, level, "flight", settings.tension_scale)
    sol = budget.solve(rhs, (f.t[0], f.t[-1]), y_takeoff, t_eval=f.t, events=touchdown, **opts)
    if len(sol.t_events[0]):
        return FlightSimulation(sol, float(sol.t_events[0][0]), sol.y_events[0][0], "crossing", sol.nfev)
    if swing_toe_height(robot, sol.y[:6, -1]) <= TANGENTIAL_TOL:
        return FlightSimulation(sol, float(sol.t[-1]), sol.y[:, -1], "tangential", sol.nfev)
    horizon = f.t[-1] + (f.t[-1] - f.t[0])
    later = budget.solve(rhs, (f.t[-1], horizon), sol.y[:, -1], events=touchdown, **opts)
    if len(later.t_events[0]):
        return FlightSimulation(
            sol, float(later.t_events[0][0]), later.y_events[0][0], "crossing", sol.nfev + later.nfev
        )
    return FlightSimulation(sol, None, None, None, sol.nfev + later.nfev)
