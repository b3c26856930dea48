"""The flight phase of the plan: quintic link angles, the hip from the ballistic centre of mass.

Each link angle follows a quintic in time from its take-off angle, rate and acceleration to
its pre-touch-down target; the hip follows from the ballistic centre of mass. With a
clearance each leg gets a flexion bump that vanishes with its rate and acceleration at both
ends, so both toes stay above the ground until the planned touch-down (docs/model.md).
"""

from __future__ import annotations

import numpy as np

from . import jets
from .model import Robot, com_jet
from .stance import CLEARANCE_ITERATIONS, toe_height

FLIGHT_RISE = 1.0 / 3.0  # fraction of the flight over which a toe's required height ramps (cubically) to H


def quintic_coefficients(duration: float, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Ascending coefficients of quintics meeting position, rate and acceleration at both ends.

    Parameters
    ----------
    duration : float
        s.
    start, end : ndarray, shape (3, m)
        (value, rate, acceleration) at t = 0 and t = duration for m independent curves.

    Returns
    -------
    ndarray, shape (6, m)
    """
    T = duration
    rows = np.array(
        [
            [1, 0, 0, 0, 0, 0],
            [0, 1, 0, 0, 0, 0],
            [0, 0, 2, 0, 0, 0],
            [1, T, T**2, T**3, T**4, T**5],
            [0, 1, 2 * T, 3 * T**2, 4 * T**3, 5 * T**4],
            [0, 0, 2, 6 * T, 12 * T**2, 20 * T**3],
        ],
        dtype=float,
    )
    return np.linalg.solve(rows, np.concatenate([start, end], axis=0))


# direction, in the joints' layout [phi_th1, beta_1, phi_th2, beta_2], of a leg's knee flexion
# that keeps its hip->toe line (the thigh turns by half the flexion): it pulls the toe toward the hip
LEG_FOLD = np.array([[0.5, 1.0, 0.0, 0.0], [0.0, 0.0, 0.5, 1.0]])
# 64 s^3 (1 - s)^3 (peak 1 at mid-flight) in the Bernstein basis of degree 6: zero with its
# rate and acceleration at both ends, so the quintic's end conditions stay exactly as they are
FLIGHT_BUMP = np.array([0.0, 0.0, 0.0, 64.0 / 20.0, 0.0, 0.0, 0.0])


def flight_jet(robot: Robot, tau: np.ndarray, duration: float, start, end, com0, vcom0, g, lift=None) -> jets.Jet:
    """Flight configuration jet: quintic link angles, hip from the ballistic COM.

    ``lift`` (2,), rad: each leg's added flexion at mid-flight, along LEG_FOLD, shaped by
    FLIGHT_BUMP (None: the quintics alone, the paper's plan).
    """
    angles = jets.time_polynomial(quintic_coefficients(duration, start, end), tau, 3)  # d (4, n, 4)
    if lift is not None:
        bump = jets.bernstein_jet(FLIGHT_BUMP, tau, duration)
        angles = jets.Jet(angles.d + bump.d[..., None] * (np.asarray(lift, dtype=float) @ LEG_FOLD))
    zero = np.zeros(angles.d.shape[:2] + (2,))
    q_rel = jets.Jet(np.concatenate([zero, angles.d], axis=-1))  # hip at the origin
    cx, cz = com_jet(robot.chain, q_rel)
    px = jets.Jet(np.stack([com0[0] + vcom0[0] * tau, np.full_like(tau, vcom0[0]), 0 * tau, 0 * tau]))
    pz = jets.Jet(
        np.stack([com0[1] + vcom0[1] * tau - 0.5 * g * tau**2, vcom0[1] - g * tau, np.full_like(tau, -g), 0 * tau])
    )
    hx, hz = px - cx, pz - cz
    return jets.Jet(np.concatenate([np.stack([hx.d, hz.d], axis=-1), angles.d], axis=-1))


def flight_lift(robot: Robot, clearance: float, tau: np.ndarray, *flight_args) -> np.ndarray:
    """The least leg flexions (2,), rad, that keep both flight toes above their required heights.

    The required height of the toe that took off ramps from 0 as H min(1, (s / rise)^3) with
    s = tau / t_f, that of the landing toe as H min(1, ((1 - s) / rise)^3), so each toe leaves
    and reaches the ground as a cubic from above. The heights are linearized in the two
    flexions (finite differences), the least sum meeting every interior sample is a small
    linear programme, and the linearization is repeated at the solution until the exact
    heights meet the bound. None when no flexion can (the caller keeps the quintics).
    """
    from scipy.optimize import linprog

    t_f = flight_args[0]
    s = tau / t_f
    ramp = lambda u: clearance * np.minimum(1.0, u / FLIGHT_RISE) ** 3  # noqa: E731
    target = np.concatenate([ramp(s[1:-1]), ramp(1.0 - s[1:-1])])
    scale = np.where(target > 0.0, target, 1.0)

    def heights(c):
        q = flight_jet(robot, tau, *flight_args, lift=c).value
        return np.concatenate([toe_height(robot, q, 0)[1:-1], toe_height(robot, q, 1)[1:-1]])

    c = np.zeros(2)
    for _ in range(CLEARANCE_ITERATIONS):
        h = heights(c)
        if np.all(h >= target):
            return c
        step = 1e-3
        sens = np.stack([(heights(c + step * e) - h) / step for e in np.eye(2)], axis=-1)
        goal = target * (1.0 + 1e-9) + 1e-15
        res = linprog(
            np.ones(2),
            A_ub=-sens / scale[:, None],
            b_ub=(h - goal) / scale - sens @ c / scale,
            bounds=[(0.0, 2.0)] * 2,
        )
        if res.status != 0:
            return None
        c = res.x
    return c if np.all(heights(c) >= target) else None
