"""The multibody gait plan: one running step, stance then flight, with exact derivatives.

Stance (toe 1 pinned at the origin): the hip E follows the template path; the stance leg
comes from two-link inverse kinematics between toe and hip with the knee forward; the
swing leg holds its knee flexion at ``theta_knee`` and mirrors the stance leg's hip->toe
line about the vertical. Flight: each link angle follows a quintic in time from its
take-off angle, rate and acceleration to its pre-touch-down target (the step's initial
configuration with the legs swapped; rates through the inverse plastic impact map, so
the planned gait is periodic; accelerations those of the next stance), and the hip
follows from the ballistic centre of mass.

All positions, velocities, accelerations and jerks are analytic (jets), never finite
differences. Trajectory arrays use the configuration layout of :mod:`biped_hill.model`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import jets
from .contact import com_state, inverse_impact_map
from .errors import ParameterError, PlanError
from .model import BASE, HIP1, HIP2, IX, IZ, JOINTS, KNEE1, KNEE2, Robot, com_jet, frame_jet, frame_jets
from .params import GaitParams, Sampling
from .template import Template, solve_template

SWAP = np.array([IX, IZ, HIP2, KNEE2, HIP1, KNEE1])  # exchange the legs' coordinates


def swap_legs(x: np.ndarray) -> np.ndarray:
    """Exchange leg 1 and leg 2 in a configuration-layout array (last axis of size 6)."""
    return np.asarray(x)[..., SWAP]


@dataclass(frozen=True)
class Trajectory:
    """One phase of the plan, sampled.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time from the start of the step (touch-down of leg 1), s.
    q, v, a, j : ndarray, shape (n, 6)
        Configuration, velocity, acceleration and jerk,
        layout ``[x_E, z_E, phi_th1, beta_1, phi_th2, beta_2]`` (m, rad and their rates).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    j: np.ndarray

    @classmethod
    def from_jet(cls, t: np.ndarray, q: jets.Jet) -> Trajectory:
        d = q.d
        return cls(np.asarray(t, dtype=float), d[0].copy(), d[1].copy(), d[2].copy(), d[3].copy())

    def jet(self) -> jets.Jet:
        """The trajectory as an order-3 jet, d of shape (4, n, 6)."""
        return jets.Jet(np.stack([self.q, self.v, self.a, self.j]))


@dataclass(frozen=True)
class Residuals:
    """What the plan does not meet exactly (reported, never hidden).

    Attributes
    ----------
    touchdown_hip_error : ndarray, shape (2,)
        Flight hip at t_f minus the next step's planned hip, m (anchor "hip": (L + x0, z0);
        anchor "com": the next start's hip, where the COM is on the template).
    touchdown_toe_error : ndarray, shape (2,)
        Swing toe at t_f minus the planned next stance toe (L, 0), m.
    min_swing_toe_height : float
        Lowest height of leg 2's toe over stance and flight, m (negative: below ground).
    min_swing_toe_height_time : float
        When it occurs, s from the start of the step.
    min_flight_toe1_height : float
        Lowest height of leg 1's toe in flight, m.
    """

    touchdown_hip_error: np.ndarray
    touchdown_toe_error: np.ndarray
    min_swing_toe_height: float
    min_swing_toe_height_time: float
    min_flight_toe1_height: float


@dataclass(frozen=True)
class Plan:
    """A planned step.

    Attributes
    ----------
    params : GaitParams
    template : Template
    stance, flight : Trajectory
    q_plus, v_plus : ndarray, shape (6,)
        Planned post-touch-down state (the next step's start, legs swapped, x_E + L).
    v_minus : ndarray, shape (6,)
        Pre-touch-down velocity from the inverse impact map (the flight's target).
    touchdown_impulse : ndarray, shape (2,)
        Ground impulse (x, z) the planned touch-down asks for, N s
        (Lambda = M (v_com+ - v_com-)); a negative z component means the ground pulls.
    impact_energy_loss : float
        Kinetic energy lost in the planned touch-down, J.
    com_takeoff : ndarray, shape (2, 2)
        Multibody COM position and velocity (x, z) at take-off, the ballistic start.
    residuals : Residuals
    """

    params: GaitParams
    template: Template
    stance: Trajectory
    flight: Trajectory
    q_plus: np.ndarray
    v_plus: np.ndarray
    v_minus: np.ndarray
    touchdown_impulse: np.ndarray
    impact_energy_loss: float
    com_takeoff: np.ndarray
    residuals: Residuals


def _legs_from_hip(robot: Robot, x: jets.Jet, z: jets.Jet, theta_knee: float, r0: float) -> jets.Jet:
    """Stance configuration (as a jet) for a hip at (x, z) over the stance toe at the origin.

    Stance leg by two-link inverse kinematics with the knee forward; swing leg with knee
    flexion ``theta_knee`` whose hip->toe line mirrors the stance leg's about the vertical.
    """
    l = robot.link_length
    r = jets.sqrt(x * x + z * z)
    too_long = max(float(np.max(r.value)), r0)
    if too_long >= 2.0 * l:
        raise ParameterError(
            "r0",
            r0,
            f"template leg reaches {too_long:.6g} m, as long as or longer than the leg can reach (2 l = {2 * l:.6g} m)",
        )
    psi1 = jets.arctan2(-x, z)  # hip->toe line, from the downward vertical, + toward +x
    beta1 = jets.arccos(r / (2.0 * l)) * 2.0
    phi1 = psi1 + beta1 * 0.5
    phi2 = -psi1 + 0.5 * theta_knee
    beta2 = jets.Jet.constant(np.full_like(x.value, theta_knee), x.order)
    return jets.Jet(np.stack([x.d, z.d, phi1.d, beta1.d, phi2.d, beta2.d], axis=-1))


NEWTON_TOL = 1e-14  # m
NEWTON_MAX = 30


def _com_anchored_hip(robot: Robot, template: Template, theta_knee: float, t: np.ndarray):
    """The hip (x, z) jets, order 3, that put the multibody COM on the template path.

    The COM is c(E) = E + offset(legs(E)), the legs following from the hip by the stance
    rules. The value solves c(E) = p(t) by Newton's method with the exact 2x2 Jacobian
    dc/dE (directional jets); each derivative then follows by implicit differentiation,
    order by order: the k-th derivative of c(E(t)) is J E^(k) plus terms of the lower
    derivatives only, so E^(k) = J^-1 (p^(k) - [c^(k) with E^(k) = 0]).
    """
    chain, r0 = robot.chain, template.params.r0
    px, pz = template.stance_state(t)

    def com(ex: jets.Jet, ez: jets.Jet):
        return com_jet(chain, _legs_from_hip(robot, ex, ez, theta_knee, r0))

    def jacobian(ex0, ez0):
        one, zero = np.ones_like(ex0), np.zeros_like(ex0)
        cx_x, cz_x = com(jets.Jet([ex0, one]), jets.Jet([ez0, zero]))
        cx_z, cz_z = com(jets.Jet([ex0, zero]), jets.Jet([ez0, one]))
        return np.stack([np.stack([cx_x.d[1], cx_z.d[1]], -1), np.stack([cz_x.d[1], cz_z.d[1]], -1)], -2)

    target = np.stack([px.value, pz.value], axis=-1)
    cx, cz = com(jets.Jet([px.value]), jets.Jet([pz.value]))
    e = target - (np.stack([cx.value, cz.value], -1) - target)  # start: shift by the COM offset at the path
    for _ in range(NEWTON_MAX):
        cx, cz = com(jets.Jet([e[:, 0]]), jets.Jet([e[:, 1]]))
        residual = np.stack([cx.value, cz.value], -1) - target
        if np.max(np.abs(residual)) <= NEWTON_TOL:
            break
        e = e - np.linalg.solve(jacobian(e[:, 0], e[:, 1]), residual[..., None])[..., 0]
    else:
        raise PlanError(
            f"COM-anchored stance: Newton's method did not converge (residual {np.max(np.abs(residual)):.3g} m)"
        )
    jac = jacobian(e[:, 0], e[:, 1])
    dx, dz = [e[:, 0]], [e[:, 1]]
    for k in range(1, 4):
        zero = np.zeros_like(e[:, 0])
        cx, cz = com(jets.Jet(dx + [zero]), jets.Jet(dz + [zero]))
        rhs = np.stack([px.d[k] - cx.d[k], pz.d[k] - cz.d[k]], -1)
        step = np.linalg.solve(jac, rhs[..., None])[..., 0]
        dx.append(step[:, 0])
        dz.append(step[:, 1])
    return jets.Jet(dx), jets.Jet(dz)


def _stance_jet(robot: Robot, template: Template, params: GaitParams, t: np.ndarray) -> jets.Jet:
    """Stance configuration jet, d shape (4, n, 6), for the plan's anchor."""
    if params.anchor == "hip":
        x, z = template.stance_state(t)
    else:
        x, z = _com_anchored_hip(robot, template, params.theta_knee, t)
    return _legs_from_hip(robot, x, z, params.theta_knee, template.params.r0)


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


def _flight_jet(robot: Robot, tau: np.ndarray, duration: float, start, end, com0, vcom0, g) -> jets.Jet:
    """Flight configuration jet: quintic link angles, hip from the ballistic COM."""
    angles = jets.time_polynomial(quintic_coefficients(duration, start, end), tau, 3)  # d (4, n, 4)
    zero = np.zeros(angles.d.shape[:2] + (2,))
    q_rel = jets.Jet(np.concatenate([zero, angles.d], axis=-1))  # hip at the origin
    cx, cz = com_jet(robot.chain, q_rel)
    px = jets.Jet(np.stack([com0[0] + vcom0[0] * tau, np.full_like(tau, vcom0[0]), 0 * tau, 0 * tau]))
    pz = jets.Jet(
        np.stack([com0[1] + vcom0[1] * tau - 0.5 * g * tau**2, vcom0[1] - g * tau, np.full_like(tau, -g), 0 * tau])
    )
    hx, hz = px - cx, pz - cz
    return jets.Jet(np.concatenate([np.stack([hx.d, hz.d], axis=-1), angles.d], axis=-1))


def plan_step(
    robot: Robot, params: GaitParams | None = None, sampling: Sampling | None = None, template: Template | None = None
) -> Plan:
    """Plan one running step.

    Parameters
    ----------
    robot : Robot
    params : GaitParams, optional
    sampling : Sampling, optional
        ``samples`` per phase, endpoints included.
    template : Template, optional
        A solved template for ``params.template`` (solved here when omitted, so that
        several plans can share one).
    """
    params = params or GaitParams()
    sampling = sampling or Sampling()
    if template is None:
        template = solve_template(params.template, robot.mass, sampling.ode_rtol)
    elif template.params != params.template:
        raise ParameterError("template", template.params, "does not match params.template")
    model, data, g = robot.model, robot.data, params.template.g
    n = sampling.samples

    # ---- stance
    t_s, t_f, L = template.t_stance, template.t_flight, template.step_length
    ts = np.linspace(0.0, t_s, n)
    stance = Trajectory.from_jet(ts, _stance_jet(robot, template, params, ts))

    # ---- the next step's start (legs swapped, one step ahead) and the inverse impact map
    q_plus = swap_legs(stance.q[0]).copy()
    q_plus[IX] += L
    v_plus = swap_legs(stance.v[0])
    a_target = swap_legs(stance.a[0])
    cq = jets.Jet(np.stack([stance.q[-1], stance.v[-1]])[:, None, :])
    cx, cz = com_jet(robot.chain, cq)
    com0 = np.array([cx.value[0], cz.value[0]])
    vcom0 = np.array([cx.d[1][0], cz.d[1][0]])
    vcom_minus = vcom0 + np.array([0.0, -g * t_f])
    _, vcom_plus = com_state(model, data, q_plus, v_plus)
    impulse = robot.mass * (vcom_plus[[0, 2]] - vcom_minus)
    impact = inverse_impact_map(model, data, q_plus, v_plus, impulse, robot.toe_ids[1])

    # ---- flight
    tau = np.linspace(0.0, t_f, n)
    start = np.stack([stance.q[-1, JOINTS], stance.v[-1, JOINTS], stance.a[-1, JOINTS]])
    end = np.stack([q_plus[JOINTS], impact.v_minus[JOINTS], a_target[JOINTS]])
    flight = Trajectory.from_jet(t_s + tau, _flight_jet(robot, tau, t_f, start, end, com0, vcom0, g))

    # ---- residuals
    toe2_s = frame_jet(model, robot.chain, robot.toe_ids[1], jets.Jet(stance.q[None]))
    toe1_f, toe2_f = frame_jets(model, robot.chain, robot.toe_ids, jets.Jet(flight.q[None]))
    heights = np.concatenate([toe2_s[1].value, toe2_f[1].value])
    times = np.concatenate([stance.t, flight.t])
    k = int(np.argmin(heights))
    residuals = Residuals(
        touchdown_hip_error=flight.q[-1, BASE] - q_plus[BASE],
        touchdown_toe_error=np.array([toe2_f[0].value[-1] - L, toe2_f[1].value[-1]]),
        min_swing_toe_height=float(heights[k]),
        min_swing_toe_height_time=float(times[k]),
        min_flight_toe1_height=float(np.min(toe1_f[1].value)),
    )
    return Plan(
        params=params,
        template=template,
        stance=stance,
        flight=flight,
        q_plus=q_plus,
        v_plus=v_plus,
        v_minus=impact.v_minus,
        touchdown_impulse=impulse,
        impact_energy_loss=impact.energy_loss,
        com_takeoff=np.stack([com0, vcom0]),
        residuals=residuals,
    )
