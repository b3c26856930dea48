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
from math import comb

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
    added_flexion : ndarray, shape (4, n) or None
        With a clearance: the swing knee's flexion beyond theta_knee in stance and its first
        three time derivatives, rad, rad/s, rad/s^2, rad/s^3 (None without a clearance).
    flight_lift : ndarray, shape (2,) or None
        With a clearance: each leg's added flexion at mid-flight, rad; None without a
        clearance, or when no lift can make the planned touch-down the first contact (a
        touch-down impulse that pulls brings the toe up through the ground).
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
    added_flexion: np.ndarray | None = None
    flight_lift: np.ndarray | None = None


def _legs_from_hip(
    robot: Robot, x: jets.Jet, z: jets.Jet, theta_knee: float, r0: float, extra: jets.Jet | None = None
) -> jets.Jet:
    """Stance configuration (as a jet) for a hip at (x, z) over the stance toe at the origin.

    Stance leg by two-link inverse kinematics with the knee forward; swing leg with knee
    flexion ``theta_knee`` (plus ``extra``, a jet of the same order as ``x``, when given)
    whose hip->toe line mirrors the stance leg's about the vertical.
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
    if extra is None:
        phi2 = -psi1 + 0.5 * theta_knee
        beta2 = jets.Jet.constant(np.full_like(x.value, theta_knee), x.order)
    else:
        beta2 = extra + theta_knee
        phi2 = -psi1 + beta2 * 0.5
    return jets.Jet(np.stack([x.d, z.d, phi1.d, beta1.d, phi2.d, beta2.d], axis=-1))


NEWTON_TOL = 1e-14  # m
NEWTON_MAX = 30


def _com_anchored_hip(robot: Robot, template: Template, theta_knee: float, t: np.ndarray, extra=None):
    """The hip (x, z) jets, order 3, that put the multibody COM on the template path.

    The COM is c(E) = E + offset(legs(E)), the legs following from the hip by the stance
    rules. The value solves c(E) = p(t) by Newton's method with the exact 2x2 Jacobian
    dc/dE (directional jets); each derivative then follows by implicit differentiation,
    order by order: the k-th derivative of c(E(t)) is J E^(k) plus terms of the lower
    derivatives only, so E^(k) = J^-1 (p^(k) - [c^(k) with E^(k) = 0]). ``extra`` (an order-3
    time jet or None) is the swing knee's added flexion; it does not depend on the hip.
    """
    chain, r0 = robot.chain, template.params.r0
    px, pz = template.stance_state(t)

    def com(ex: jets.Jet, ez: jets.Jet, time_jet: bool = False):
        if extra is None:
            add = None
        elif time_jet:  # derivatives in time, to the order of ex
            add = extra.truncate(ex.order)
        else:  # a value, or a direction in E: the added flexion does not move with E
            add = jets.Jet.constant(extra.value, ex.order)
        return com_jet(chain, _legs_from_hip(robot, ex, ez, theta_knee, r0, add))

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
        cx, cz = com(jets.Jet(dx + [zero]), jets.Jet(dz + [zero]), time_jet=True)
        rhs = np.stack([px.d[k] - cx.d[k], pz.d[k] - cz.d[k]], -1)
        step = np.linalg.solve(jac, rhs[..., None])[..., 0]
        dx.append(step[:, 0])
        dz.append(step[:, 1])
    return jets.Jet(dx), jets.Jet(dz)


def _stance_hip(robot: Robot, template: Template, params: GaitParams, t: np.ndarray, extra=None):
    """The stance hip (x, z) jets, order 3, for the plan's anchor."""
    if params.anchor == "hip":
        return template.stance_state(t)
    return _com_anchored_hip(robot, template, params.theta_knee, t, extra)


def _stance_jet(robot: Robot, template: Template, params: GaitParams, t: np.ndarray):
    """Stance configuration jet, d shape (4, n, 6), for the plan's anchor, and the swing
    knee's added flexion (an order-3 jet, or None without a clearance)."""
    if params.clearance is None:
        x, z = _stance_hip(robot, template, params, t)
        return _legs_from_hip(robot, x, z, params.theta_knee, template.params.r0), None
    return _cleared_stance(robot, template, params, t)


# ---- swing-leg clearance (GaitParams.clearance; docs/model.md, "Physically consistent gaits")

BERNSTEIN_DEGREE = 16  # degree of the stance added flexion (a polynomial in t / t_s)
END_ORDER = 3  # the addition vanishes with its first END_ORDER derivatives at both ends when it can
CLEARANCE_ITERATIONS = 12
FLIGHT_RISE = 1.0 / 3.0  # fraction of the flight over which a toe's required height ramps (cubically) to H


def bernstein_jet(coefficients: np.ndarray, t: np.ndarray, duration: float, order: int = 3) -> jets.Jet:
    """Jet of ``sum_k c_k B_k^N(t / duration)`` (Bernstein basis of degree N = len(c) - 1).

    Each derivative is a Bernstein polynomial of the differenced coefficients (the stable
    form), ``d/dt sum c_k B_k^N = (N / duration) sum (c_{k+1} - c_k) B_k^{N-1}``.

    Parameters
    ----------
    coefficients : ndarray, shape (N + 1,)
    t : ndarray, shape (n,), s;  duration : float, s
    order : int

    Returns
    -------
    Jet, d of shape (order + 1, n)
    """
    s = np.asarray(t, dtype=float) / duration
    c = np.asarray(coefficients, dtype=float)
    out, scale = [], 1.0
    for _ in range(order + 1):
        out.append(scale * (_bernstein_basis(len(c) - 1, s) @ c) if len(c) else np.zeros_like(s))
        n = len(c) - 1
        scale *= n / duration if n > 0 else 0.0
        c = np.diff(c)
    return jets.Jet(np.stack(out))


def _bernstein_basis(degree: int, s: np.ndarray) -> np.ndarray:
    """B_k^degree(s) for k = 0..degree, shape (n, degree + 1)."""
    k = np.arange(degree + 1)
    binom = np.array([comb(degree, int(i)) for i in k], dtype=float)
    return binom * s[:, None] ** k * (1.0 - s[:, None]) ** (degree - k)


def _least_cover(basis: np.ndarray, need: np.ndarray, fixed_zero: np.ndarray) -> np.ndarray | None:
    """Non-negative coefficients c with ``basis @ c >= need`` of least sum (None if none).

    With a partition-of-unity basis the sum is proportional to the integral of the addition.
    ``fixed_zero`` marks coefficients held at zero. Each row is scaled by its need so that
    the solver's absolute tolerance is relative to what each sample asks for.
    """
    from scipy.optimize import linprog

    rows = need > 0.0
    if not np.any(rows):
        return np.zeros(basis.shape[1])
    scale = need[rows]
    bounds = [(0.0, 0.0) if z else (0.0, None) for z in fixed_zero]
    res = linprog(np.ones(basis.shape[1]), A_ub=-basis[rows] / scale[:, None], b_ub=-np.ones(rows.sum()), bounds=bounds)
    return res.x if res.status == 0 else None


def _toe_height(robot: Robot, q: np.ndarray, leg: int) -> np.ndarray:
    """Height of leg ``leg``'s toe (0 or 1) at configurations q (n, 6), m."""
    return frame_jet(robot.model, robot.chain, robot.toe_ids[leg], jets.Jet(q[None]))[1].value


def _cleared_stance(robot: Robot, template: Template, params: GaitParams, t: np.ndarray):
    """The stance with the swing knee flexed beyond theta_knee so its toe clears H.

    The addition d(t) is a degree-16 polynomial in t / t_s with non-negative Bernstein
    coefficients (so d >= 0), of least integral, covering at every sample the flexion the
    mirrored leg needs for its toe to be H above the ground. Its first and last four
    coefficients are zero (d vanishes with its first three derivatives at touch-down and
    take-off) when that can cover the need; when the mirrored leg is below H at an end of
    the stance (the COM anchor's lower hip), no such addition can, and the end coefficients
    are freed. With the COM anchor the hip depends on the legs, so need and hip are iterated
    until the bound holds at every sample.
    """
    H, l, r0, t_s = params.clearance, robot.link_length, template.params.r0, template.t_stance
    s = t / t_s
    basis = _bernstein_basis(BERNSTEIN_DEGREE, s)
    ends = np.zeros(BERNSTEIN_DEGREE + 1, dtype=bool)
    ends[: END_ORDER + 1] = ends[-(END_ORDER + 1) :] = True
    extra, target = None, H
    for _ in range(CLEARANCE_ITERATIONS):
        x, z = _stance_hip(robot, template, params, t, extra)
        xv, zv = x.value, z.value
        if np.any(zv <= target):
            k = int(np.argmin(zv))
            raise PlanError(f"clearance = {H:g} m: the hip is only {zv[k]:.4g} m high at t = {t[k]:.4f} s")
        r = np.hypot(xv, zv)
        reach = np.clip(r * (1.0 - target / zv) / (2.0 * l), -1.0, 1.0)  # cos(beta/2) of a toe at `target`
        need = np.maximum(2.0 * np.arccos(reach) - params.theta_knee, 0.0)
        coef = _least_cover(basis, need, ends)
        if coef is None:
            coef = _least_cover(basis, need, np.zeros_like(ends))
        if coef is None:  # pragma: no cover - a non-negative polynomial always covers a bounded need
            raise PlanError(f"clearance = {H:g} m: no added swing-knee flexion covers the need")
        extra = bernstein_jet(coef, t, t_s)
        x, z = _stance_hip(robot, template, params, t, extra)
        q = _legs_from_hip(robot, x, z, params.theta_knee, r0, extra)
        beta = q.value[:, KNEE2]
        if np.max(beta) >= np.pi:
            raise PlanError(
                f"clearance = {H:g} m needs a swing-knee flexion of {np.degrees(np.max(beta)):.1f} deg (>= 180 deg)"
            )
        lowest = float(np.min(_toe_height(robot, q.value, 1)))
        if lowest >= H:
            return q, extra
        target += (H - lowest) + 1e-12
    raise PlanError(f"clearance = {H:g} m: the swing toe reaches only {lowest:.6g} m")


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


def _flight_jet(robot: Robot, tau: np.ndarray, duration: float, start, end, com0, vcom0, g, lift=None) -> jets.Jet:
    """Flight configuration jet: quintic link angles, hip from the ballistic COM.

    ``lift`` (2,), rad: each leg's added flexion at mid-flight, along LEG_FOLD, shaped by
    FLIGHT_BUMP (None: the quintics alone, the paper's plan).
    """
    angles = jets.time_polynomial(quintic_coefficients(duration, start, end), tau, 3)  # d (4, n, 4)
    if lift is not None:
        bump = bernstein_jet(FLIGHT_BUMP, tau, duration)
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


def _flight_lift(robot: Robot, clearance: float, tau: np.ndarray, *flight_args) -> np.ndarray:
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
        q = _flight_jet(robot, tau, *flight_args, lift=c).value
        return np.concatenate([_toe_height(robot, q, 0)[1:-1], _toe_height(robot, q, 1)[1:-1]])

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
    stance_q, added_flexion = _stance_jet(robot, template, params, ts)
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
        lift = _flight_lift(robot, params.clearance, tau, t_f, start, end, com0, vcom0, g)
    flight = Trajectory.from_jet(t_s + tau, _flight_jet(robot, tau, t_f, start, end, com0, vcom0, g, lift))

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
        swing_toe_heights=heights,
        flight_toe1_heights=toe1_f[1].value.copy(),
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
        added_flexion=None if added_flexion is None else added_flexion.d.copy(),
        flight_lift=lift,
    )
