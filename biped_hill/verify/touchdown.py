"""Touch-down in the forward verification: the event that ends the simulated flight (the swing toe
reaching the ground from above), where the plan's own swing toe meets the ground
(planned_ground_crossings), why a simulated touch-down comes early, and the errors and impact at
the simulated touch-down."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..contact import impact_map
from ..model import BASE, Robot
from ..stance import toe_height
from .settings import EARLY_TOL, TANGENTIAL_TOL


@dataclass(frozen=True)
class GroundCrossings:
    """Where the plan's own swing toe meets the ground in the planned flight.

    Attributes
    ----------
    start_height : float
        Swing-toe height at take-off, m (negative: the plan starts the flight below the ground).
    down, up : float or None
        First time it comes down to the ground from above before the planned touch-down, and
        the first time after that it rises above it again, s (None: it does not).
    """

    start_height: float
    down: float | None
    up: float | None


def _crossing(t, h, k):
    """Linear interpolation of the zero of h between samples k - 1 and k."""
    return float(t[k - 1] + (t[k] - t[k - 1]) * h[k - 1] / (h[k - 1] - h[k]))


def planned_ground_crossings(robot: Robot, plan) -> GroundCrossings:
    """The plan's swing-toe crossings of the ground in flight (the planned touch-down excluded),
    each located by linear interpolation between samples, within TANGENTIAL_TOL."""
    f = plan.flight
    h = toe_height(robot, f.q, 1)
    above, below = h >= -TANGENTIAL_TOL, h < -TANGENTIAL_TOL
    down_k = np.nonzero(above[:-2] & below[1:-1])[0]  # from above to below, before the last sample
    if len(down_k) == 0:
        return GroundCrossings(float(h[0]), None, None)
    k = int(down_k[0]) + 1
    up_k = np.nonzero(below[k:-1] & above[k + 1 :])[0]
    up = None if len(up_k) == 0 else _crossing(f.t, h, k + int(up_k[0]) + 1)
    return GroundCrossings(float(h[0]), _crossing(f.t, h, k), up)


def _early_reason(time_error: float | None, touchdown: float | None, crossings: GroundCrossings, t_f: float):
    """Why a simulated touch-down comes early (None when it does not)."""
    if time_error is None or time_error >= -EARLY_TOL:
        return None
    if crossings.down is None:
        return (
            f"the simulated swing toe reaches the ground {-time_error * 1e3:.1f} ms before the planned touch-down "
            "although the plan's toe stays above it: the simulation departs from the plan"
        )
    parts = []
    if crossings.start_height < -TANGENTIAL_TOL:
        parts.append(f"the plan's swing toe starts the flight {-crossings.start_height * 1e3:.1f} mm below the ground")
    parts.append(
        f"the plan's own swing toe reaches the ground at t = {crossings.down:.4f} s, "
        f"{(t_f - crossings.down) * 1e3:.1f} ms before the planned touch-down"
    )
    if crossings.up is not None:
        parts.append(f"it comes back up from below the ground at t = {crossings.up:.4f} s")
    if abs(touchdown - crossings.down) <= 1e-3:
        parts.append(f"the simulation lands there (t = {touchdown:.4f} s)")
    else:
        parts.append(f"the simulation lands at t = {touchdown:.4f} s")
    return "; ".join(parts)


def swing_toe_height(robot: Robot, q) -> float:
    """Height of the swing toe (leg 1) at one configuration q (6,), m, by Pinocchio's forward
    kinematics (the simulation's own). It is the height :func:`~biped_hill.stance.toe_height`
    gives through the planar chain, but not to the last bit (4e-17 m at the default plan's
    touch-down), which moves the located touch-down by about 1e-16 s and the impact loss by 1e-13 J;
    the verification keeps Pinocchio's so that its numbers do not change."""
    pin.forwardKinematics(robot.model, robot.data, q)
    return float(pin.updateFramePlacement(robot.model, robot.data, robot.toe_ids[1]).translation[2])


def touchdown_event(robot: Robot):
    """The solve_ivp event ``(t, y) -> swing-toe height``, terminal, on the way down."""

    def touchdown(_t, y):
        return swing_toe_height(robot, y[:6])

    touchdown.terminal = True
    touchdown.direction = -1.0
    return touchdown


def touchdown_errors(robot: Robot, flight, y_td):
    """Hip and swing-toe errors (2,) at the simulated touch-down state y_td against the plan's
    flight end, m, and the plastic impact there: ``(hip error, toe error, energy loss J, v_plus (6,))``."""
    q_td, v_td = y_td[:6], y_td[6:12]
    td_hip = q_td[BASE] - flight.q[-1, BASE]
    pin.framesForwardKinematics(robot.model, robot.data, q_td)
    toe = robot.data.oMf[robot.toe_ids[1]].translation[[0, 2]]
    pin.framesForwardKinematics(robot.model, robot.data, flight.q[-1])
    td_toe = toe - robot.data.oMf[robot.toe_ids[1]].translation[[0, 2]]
    impact = impact_map(robot.model, robot.data, q_td, v_td, robot.toe_ids[1])
    return td_hip, td_toe, impact.energy_loss, impact.v_plus
