"""The multibody gait plan: one running step, stance then flight, with exact derivatives.

Stance (toe 1 pinned at the origin): the hip E follows the template path; the stance leg
comes from two-link inverse kinematics between toe and hip with the knee forward; the
swing leg holds its knee flexion at ``theta_knee`` and mirrors the stance leg's hip->toe
line about the vertical. Flight: each link angle follows a quintic in time from its
take-off angle, rate and acceleration to its pre-touch-down target (the step's initial
configuration with the legs swapped; rates through the inverse plastic impact map, so
the planned gait is periodic; accelerations those of the next stance), and the hip
follows from the ballistic centre of mass.

With ``GaitParams(clearance=H)`` the swing knee flexes beyond ``theta_knee`` in stance by the
least smooth addition that keeps its toe H above the ground, and each flight leg gets a
flexion bump that vanishes with its rate and acceleration at both ends, so that both toes
stay above the ground until the planned touch-down (docs/model.md).

All positions, velocities, accelerations and jerks are analytic (jets), never finite
differences. Trajectory arrays use the configuration layout of :mod:`biped_hill.model`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import jets
from .contact import com_state, inverse_impact_map
from .display import compact_repr
from .errors import ParameterError
from .flight import flight_jet, flight_lift
from .model import BASE, HIP1, HIP2, IX, IZ, JOINTS, KNEE1, KNEE2, Robot, com_jet, frame_jet, frame_jets
from .params import GaitParams, Sampling
from .stance import stance_jet, template_params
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

    def __repr__(self) -> str:
        """The samples and the time span only (the arrays are in the attributes)."""
        n = len(self.t)
        span = f"{self.t[0]:.6g}..{self.t[-1]:.6g} s" if n else "none"
        return f"Trajectory(samples={n}, t={span}, q/v/a/j=({n}, {self.q.shape[-1] if self.q.ndim > 1 else 0}))"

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


@dataclass(frozen=True, kw_only=True)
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
    swing_toe_heights : ndarray, shape (2 n,)
        Height of leg 2's toe at the stance then the flight samples, m (the last one is the
        planned touch-down).
    flight_toe1_heights : ndarray, shape (n,)
        Height of leg 1's toe at the flight samples, m (the first one is the take-off).
    """

    touchdown_hip_error: np.ndarray
    touchdown_toe_error: np.ndarray
    min_swing_toe_height: float
    min_swing_toe_height_time: float
    min_flight_toe1_height: float
    swing_toe_heights: np.ndarray | None = None
    flight_toe1_heights: np.ndarray | None = None


@dataclass(frozen=True, kw_only=True)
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
    added_flexion : ndarray, shape (4, n) or None
        With a clearance: the swing knee's flexion beyond theta_knee in stance and its first
        three time derivatives, rad, rad/s, rad/s^2, rad/s^3 (None without a clearance).
    flight_lift : ndarray, shape (2,) or None
        With a clearance: each leg's added flexion at mid-flight, rad; None without a
        clearance, or when no lift can make the planned touch-down the first contact (a
        touch-down impulse that pulls brings the toe up through the ground).
    pitch : biped_hill.pitch.PitchPlan or None
        With a free torso: the pitch and the motion in the free model; the trajectories above
        then hold the joint angles the actuators see (hips relative to the torso). None: the
        torso is held (the paper's).
    """

    __repr__ = compact_repr  # the shapes of the arrays, not their values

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
    added_flexion: np.ndarray | None = None
    flight_lift: np.ndarray | None = None
    pitch: object | None = None  # a pitch.PitchPlan when the torso is free (GaitParams(torso="free"))


def _residuals(robot: Robot, stance: Trajectory, flight: Trajectory, q_plus: np.ndarray, L: float) -> Residuals:
    """What the planned step misses: the touch-down hip and toe, and the toes' lowest heights."""
    model = robot.model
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
        swing_toe_heights=heights,
        flight_toe1_heights=toe1_f[1].value.copy(),
    )
    return residuals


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
        several plans can share one; with anchor "com" and leg_reference "hip" the plan
        solves the template of :func:`~biped_hill.stance.template_params` itself).
    """
    params = params or GaitParams()
    sampling = sampling or Sampling()
    wanted = template_params(robot, params)  # params.template unless the legs are read from the hip
    if template is not None and template.params not in (params.template, wanted):
        raise ParameterError("template", template.params, "does not match params.template")
    if template is None or template.params != wanted:
        template = solve_template(wanted, robot.mass, sampling.ode_rtol)
    model, data, g = robot.model, robot.data, params.template.g
    n = sampling.samples

    # ---- stance
    t_s, t_f, L = template.t_stance, template.t_flight, template.step_length
    ts = np.linspace(0.0, t_s, n)
    stance_q, added_flexion = stance_jet(robot, template, params, ts)
    stance = Trajectory.from_jet(ts, stance_q)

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
    lift = None
    if params.clearance is not None:
        # None when the planned toe must come up through the ground (a pulling touch-down
        # impulse, or a toe planned below the ground at t_f): then the quintics stay as they are
        lift = flight_lift(robot, params.clearance, tau, t_f, start, end, com0, vcom0, g)
    flight = Trajectory.from_jet(t_s + tau, flight_jet(robot, tau, t_f, start, end, com0, vcom0, g, lift))

    residuals = _residuals(robot, stance, flight, q_plus, L)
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
        added_flexion=None if added_flexion is None else added_flexion.d.copy(),
        flight_lift=lift,
    )
