"""An independent vectorized NumPy implementation of the default sweep's compute (the #15 baseline).

    python scripts/numpy_sweep.py [--samples N] [--repeat R] [--compare]

The paper's 108 gaits (4 theta_knee plans x 3 L_ex x 3 theta_ex_knee x 3 theta_ex_hip, Table 1
muscles) computed the way a researcher who knows NumPy would write them from ../shared/MODEL.md:
one template (SLIP) solve with scipy, then every plan and every geometry as arrays — plans on a
leading axis, samples and geometries vectorized — with hand-written planar rigid-body dynamics of
the 5-link biped (no biped_hill, no Pinocchio). Time derivatives up to the jerk are exact: each
quantity is an array ``d`` of shape (K + 1, ...) holding it and its first K time derivatives,
propagated by the Leibniz rule and Faa di Bruno's formula (to order 3).

Outputs per gait: F_max, COT_F, COT_Fh and the feasibility verdict of MODEL.md section 5 (a moment
arm that changes sign or vanishes, or a negative stance vertical ground reaction; a non-finite
result or a tendon slack length beyond 10 m also makes a gait infeasible, as in the package).
``--compare`` runs ``biped_hill.sweep.run_sweep`` on the same grid (the only place this file
imports the package) and prints the largest relative differences. ``--separable`` scores each
muscle once per distinct (L_ex, extension angle) pair (each muscle spans one joint, so its terms
depend on its own pair only): not the baseline, a measure of what the model's structure allows.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from math import comb

import numpy as np
from scipy.integrate import solve_ivp

# ---------------------------------------------------------------------------- the model (MODEL.md 2)
G = 9.81
LINK = 0.5  # thigh and shin length, m
M_TORSO, M_LINK = 58.0, 2.0  # kg
TORSO_COM = 0.25  # m above the hip
I_LINK = M_LINK * LINK**2 / 12.0  # uniform rod about its centre, kg m^2
M_TOTAL = M_TORSO + 4 * M_LINK
# template at touch-down (MODEL.md 5)
R0, THETA0, XD0, ZD0 = 0.823, 0.360, 3.0, -0.5
# Hill parameters (paper Table 1)
K1, K2, C1, X_A0 = 1.0e3, 3.0e4, 10.0, 0.25
GRF_TOL = 1e-9  # N: a vertical ground reaction above -GRF_TOL is zero to rounding
SLACK_MAX = 10.0  # m: a tendon slack length beyond this is no muscle (the gait is infeasible)
# coordinates q = [x_E, z_E, phi_th1, beta_1, phi_th2, beta_2]; muscle i spans coordinate MUSCLE_Q[i]
MUSCLE_Q = np.array([3, 2, 4, 5])  # knee 1, hip 1, hip 2, knee 2
KNEE_MUSCLE = np.array([True, False, False, True])
SWAP = np.array([0, 1, 4, 5, 2, 3])  # exchange the legs


@dataclass(frozen=True)
class Grid:
    """Swept values in the paper's units (deg, m)."""

    theta_knee: tuple = (30.0, 48.0, 66.0, 84.0)
    l_ex: tuple = (0.10, 0.15, 0.20)
    theta_ex_knee: tuple = (155.0, 165.0, 175.0)
    theta_ex_hip: tuple = (155.0, 165.0, 175.0)

    @property
    def shape(self) -> tuple[int, int, int, int]:
        return len(self.theta_knee), len(self.l_ex), len(self.theta_ex_knee), len(self.theta_ex_hip)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))


# ---------------------------------------------------------------------------- time-derivative arrays
def jmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Product of two derivative arrays (Leibniz), to the lower of their orders."""
    k = min(len(a), len(b))
    return np.stack([sum(comb(n, i) * a[i] * b[n - i] for i in range(n + 1)) for n in range(k)])


def jcompose(f: list, u: np.ndarray) -> np.ndarray:
    """Derivatives of f(u(t)) from f, f', f'', f''' at u(t) and the derivatives of u (Faa di Bruno)."""
    out = [f[0]]
    if len(u) > 1:
        out.append(f[1] * u[1])
    if len(u) > 2:
        out.append(f[2] * u[1] ** 2 + f[1] * u[2])
    if len(u) > 3:
        out.append(f[3] * u[1] ** 3 + 3.0 * f[2] * u[1] * u[2] + f[1] * u[3])
    return np.stack(np.broadcast_arrays(*out))


def jsin(u):
    s, c = np.sin(u[0]), np.cos(u[0])
    return jcompose([s, c, -s, -c], u)


def jcos(u):
    s, c = np.sin(u[0]), np.cos(u[0])
    return jcompose([c, -s, -c, s], u)


def jsqrt(u):
    s = np.sqrt(u[0])
    return jcompose([s, 0.5 / s, -0.25 / s**3, 0.375 / s**5], u)


def jrecip(u):
    r = 1.0 / u[0]
    return jcompose([r, -(r**2), 2.0 * r**3, -6.0 * r**4], u)


def jarctan(u):
    w = 1.0 / (1.0 + u[0] ** 2)
    return jcompose([np.arctan(u[0]), w, -2.0 * u[0] * w**2, (6.0 * u[0] ** 2 - 2.0) * w**3], u)


def jarccos(u):
    s = 1.0 - u[0] ** 2
    return jcompose([np.arccos(u[0]), -(s**-0.5), -u[0] * s**-1.5, -(1.0 + 2.0 * u[0] ** 2) * s**-2.5], u)


def jconst(value, like: np.ndarray) -> np.ndarray:
    """A constant with the order and sample shape of ``like``."""
    out = np.zeros(like.shape)
    out[0] = value
    return out


def jdot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot product over the last axis (size 2) of two derivative arrays."""
    return jmul(a[..., 0], b[..., 0]) + jmul(a[..., 1], b[..., 1])


def unit(angle: np.ndarray) -> np.ndarray:
    """(sin a, -cos a): the direction of a link at absolute angle a from the downward vertical."""
    return np.stack([jsin(angle), -jcos(angle)], axis=-1)


def unit_rate(angle: np.ndarray) -> np.ndarray:
    """d unit(a) / da = (cos a, sin a)."""
    return np.stack([jcos(angle), jsin(angle)], axis=-1)


# ---------------------------------------------------------------------------- template (SLIP) solve
@dataclass(frozen=True)
class Template:
    a: tuple  # (a2, a1, a0): z = a2 x^4 + a1 x^2 + a0
    x0: float
    z0: float
    t_stance: float
    t_flight: float
    step_length: float
    solution: object  # dense output of (x, xdot)


def solve_template(rtol: float = 1e-12) -> Template:
    """The point-mass stance: the quartic path through the touch-down state and the leg ODE."""
    x0, z0 = -R0 * math.sin(THETA0), R0 * math.cos(THETA0)
    # z(x0) = z0, z'(x0) = zd0 / xd0, z''(x0) xd0^2 = -g (no leg force at touch-down)
    lhs = np.array([[x0**4, x0**2, 1.0], [4 * x0**3, 2 * x0, 0.0], [12 * x0**2, 2.0, 0.0]])
    a2, a1, a0 = np.linalg.solve(lhs, [z0, ZD0 / XD0, -G / XD0**2])

    def rhs(_t, y):
        x, xd = y
        f = a2 * x**4 + a1 * x**2 + a0
        f1 = 4 * a2 * x**3 + 2 * a1 * x
        f2 = 12 * a2 * x**2 + 2 * a1
        return [xd, x * (f2 * xd**2 + G) / (f - x * f1)]

    def take_off(_t, y):
        return y[0] + x0

    take_off.terminal, take_off.direction = True, 1.0
    sol = solve_ivp(
        rhs, (0.0, 2.0), [x0, XD0], method="DOP853", rtol=rtol, atol=rtol, dense_output=True, events=take_off
    )
    t_stance = float(sol.t_events[0][0])
    t_flight = 2.0 * abs(ZD0) / G
    return Template((a2, a1, a0), x0, z0, t_stance, t_flight, 2 * abs(x0) + XD0 * t_flight, sol.sol)


def template_hip(tpl: Template, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hip (x, z) in stance with derivatives to the jerk, each (4, n)."""
    a2, a1, a0 = tpl.a
    x, xd = tpl.solution(t)
    f = a2 * x**4 + a1 * x**2 + a0
    f1 = 4 * a2 * x**3 + 2 * a1 * x
    f2 = 12 * a2 * x**2 + 2 * a1
    f3 = 24 * a2 * x
    den = f - x * f1
    num = f2 * xd**2 + G
    xdd = x * num / den
    # d/dt of x'' = x num / den, with d(den)/dx = -x f2
    xddd = (num + x * f3 * xd**2) / den * xd + x * num * x * f2 / den**2 * xd + 2 * x * f2 * xd / den * xdd
    X = np.stack([x, xd, xdd, xddd])
    return X, jcompose([f, f1, f2, f3], X)


# ---------------------------------------------------------------------------- kinematics and dynamics
def com_offset(q: np.ndarray) -> np.ndarray:
    """Centre of mass minus hip, (K + 1, ..., 2), of configurations q (K + 1, ..., 6)."""
    out = np.zeros(q.shape[:-1] + (2,))
    out[0, ..., 1] = M_TORSO * TORSO_COM
    for a, b in ((2, 3), (4, 5)):
        phi, psh = q[..., a], q[..., a] - q[..., b]
        # thigh COM at l/2 along the thigh, shin COM at l along the thigh plus l/2 along the shin
        out = out + M_LINK * (1.5 * LINK * unit(phi) + 0.5 * LINK * unit(psh))
    return out / M_TOTAL


def generalized_forces(q: np.ndarray) -> np.ndarray:
    """M(q) qdd + h(q, qd) (gravity included) and its time derivative, (2, ..., 6).

    Virtual work, body by body: Q_k = sum_b m_b (a_b + g e_z) . dp_b/dq_k + I_b theta_b'' dtheta_b/dq_k,
    with the bodies' accelerations (and jerks) from the derivative arrays of q (K >= 3).
    """
    hip = q[..., 0:2]
    out = np.zeros((2,) + q.shape[1:])

    def force(mass, pos):  # m (a + g e_z) with its rate, (2, ..., 2)
        f = mass * pos[2:4].copy()
        f[0, ..., 1] += mass * G
        return f

    out[..., 0:2] += force(M_TORSO, hip)
    for a, b in ((2, 3), (4, 5)):
        phi, psh = q[..., a], q[..., a] - q[..., b]
        u_th, u_sh = unit(phi), unit(psh)
        du_th, du_sh = unit_rate(phi[:2]), unit_rate(psh[:2])
        thigh = hip + 0.5 * LINK * u_th
        shin = hip + LINK * u_th + 0.5 * LINK * u_sh
        f_th, f_sh = force(M_LINK, thigh), force(M_LINK, shin)
        out[..., 0:2] += f_th + f_sh
        out[..., a] += jdot(f_th, 0.5 * LINK * du_th) + I_LINK * phi[2:4]
        out[..., a] += jdot(f_sh, LINK * du_th + 0.5 * LINK * du_sh) + I_LINK * psh[2:4]
        out[..., b] += jdot(f_sh, -0.5 * LINK * du_sh) - I_LINK * psh[2:4]
    return out


def toe_jacobian(q: np.ndarray, leg: int) -> np.ndarray:
    """d toe / dq of a leg (0 or 1), (K + 1, ..., 2, 6) (the hip rows are the identity)."""
    a = 2 + 2 * leg
    phi, psh = q[..., a], q[..., a] - q[..., a + 1]
    du_th, du_sh = unit_rate(phi), unit_rate(psh)
    jac = np.zeros(q.shape[:-1] + (2, 6))
    jac[0, ..., 0, 0] = jac[0, ..., 1, 1] = 1.0
    jac[..., a] = LINK * (du_th + du_sh)
    jac[..., a + 1] = -LINK * du_sh
    return jac


def mass_matrix(q: np.ndarray) -> np.ndarray:
    """M(q), (..., 6, 6), of configurations q (..., 6): sum_b m_b J_b^T J_b + I_b w_b w_b^T."""
    out = np.zeros(q.shape[:-1] + (6, 6))
    base = np.zeros(q.shape[:-1] + (2, 6))
    base[..., 0, 0] = base[..., 1, 1] = 1.0
    out += M_TORSO * np.swapaxes(base, -1, -2) @ base
    for a, b in ((2, 3), (4, 5)):
        phi, psh = q[..., a], q[..., a] - q[..., b]
        d_th = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
        d_sh = np.stack([np.cos(psh), np.sin(psh)], axis=-1)
        j_th, j_sh = base.copy(), base.copy()
        j_th[..., a] = 0.5 * LINK * d_th
        j_sh[..., a] = LINK * d_th + 0.5 * LINK * d_sh
        j_sh[..., b] = -0.5 * LINK * d_sh
        w_th, w_sh = np.zeros(q.shape[:-1] + (6,)), np.zeros(q.shape[:-1] + (6,))
        w_th[..., a] = 1.0
        w_sh[..., a], w_sh[..., b] = 1.0, -1.0
        for jac, w in ((j_th, w_th), (j_sh, w_sh)):
            out += M_LINK * np.swapaxes(jac, -1, -2) @ jac + I_LINK * w[..., :, None] * w[..., None, :]
    return out


def quintic(duration: float, start: np.ndarray, end: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Quintics from (value, rate, acceleration) ``start`` to ``end`` (3, m), evaluated at tau (n,):
    derivatives to the jerk, (4, n, m)."""
    T = duration
    (p0, v0, a0), (p1, v1, a1) = start, end
    c = [
        p0,
        v0,
        a0 / 2.0,
        (20 * (p1 - p0) - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T**2) / (2 * T**3),
        (30 * (p0 - p1) + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T**2) / (2 * T**4),
        (12 * (p1 - p0) - 6 * (v1 + v0) * T + (a1 - a0) * T**2) / (2 * T**5),
    ]
    out = np.zeros((4, len(tau), len(p0)))
    for order in range(4):
        for k in range(order, 6):
            out[order] += (math.factorial(k) // math.factorial(k - order)) * np.outer(tau ** (k - order), c[k])
    return out


@dataclass(frozen=True)
class Plans:
    """Every plan's two phases: times (n,), configuration derivative arrays (4, P, n, 6), joint
    torques and their rates (P, n, 6; base columns unused), stance vertical ground reaction (P, n)."""

    t_stance: np.ndarray
    t_flight: np.ndarray
    q_stance: np.ndarray
    q_flight: np.ndarray
    tau_stance: np.ndarray
    tau_flight: np.ndarray
    grf_z: np.ndarray
    step_length: float


def plan_all(tpl: Template, theta_knee_deg, samples: int) -> Plans:
    """Plan and solve the inverse dynamics of every theta_knee at once (plans on axis 1)."""
    knee = np.radians(np.asarray(theta_knee_deg, dtype=float))[:, None]  # (P, 1)
    n_plans = len(knee)
    # ---- stance: the hip on the template path, leg 1 by inverse kinematics (knee forward), leg 2
    # with its flexion held and its hip->toe line mirrored about the vertical
    ts = np.linspace(0.0, tpl.t_stance, samples)
    x, z = template_hip(tpl, ts)
    r = jsqrt(jmul(x, x) + jmul(z, z))
    psi = jarctan(-jmul(x, jrecip(z)))
    beta1 = 2.0 * jarccos(r / (2.0 * LINK))
    q_st = np.zeros((4, n_plans, samples, 6))
    q_st[..., 0], q_st[..., 1] = x[:, None], z[:, None]
    q_st[..., 2], q_st[..., 3] = (psi + 0.5 * beta1)[:, None], beta1[:, None]
    q_st[..., 4] = -psi[:, None] + jconst(0.5 * knee, q_st[..., 4])
    q_st[..., 5] = jconst(knee, q_st[..., 5])
    # ---- the next step's start (legs swapped, one step on) and the inverse plastic impact map
    L = tpl.step_length
    q_plus = q_st[0, :, 0][:, SWAP]
    q_plus[:, 0] += L
    v_plus, a_next = q_st[1, :, 0][:, SWAP], q_st[2, :, 0][:, SWAP]
    com_end = q_st[:2, :, -1, 0:2] + com_offset(q_st[:2, :, -1])  # (2, P, 2): COM and its velocity at take-off
    com0, vcom0 = com_end[0], com_end[1]
    vcom_minus = vcom0 + np.array([0.0, -G * tpl.t_flight])
    vcom_plus = v_plus[:, 0:2] + com_offset(np.stack([q_plus, v_plus]))[1]
    impulse = M_TOTAL * (vcom_plus - vcom_minus)  # (P, 2)
    jac_s = toe_jacobian(q_plus[None], 1)[0]  # (P, 2, 6)
    kick = np.einsum("pkn,pk->pn", jac_s, impulse)
    v_minus = v_plus - np.linalg.solve(mass_matrix(q_plus), kick[..., None])[..., 0]
    # ---- flight: quintic link angles to the swapped start, the hip from the ballistic COM
    tau = np.linspace(0.0, tpl.t_flight, samples)
    joints = slice(2, 6)
    start = np.stack([q_st[0, :, -1, joints], q_st[1, :, -1, joints], q_st[2, :, -1, joints]])  # (3, P, 4)
    end = np.stack([q_plus[:, joints], v_minus[:, joints], a_next[:, joints]])
    angles = quintic(tpl.t_flight, start.reshape(3, -1), end.reshape(3, -1), tau).reshape(4, samples, n_plans, 4)
    q_fl = np.zeros((4, n_plans, samples, 6))
    q_fl[..., 2:6] = np.swapaxes(angles, 1, 2)
    ballistic = np.zeros((4, n_plans, samples, 2))
    ballistic[0] = com0[:, None, :] + vcom0[:, None, :] * tau[:, None]
    ballistic[0, ..., 1] -= 0.5 * G * tau**2
    ballistic[1] = vcom0[:, None, :]
    ballistic[1, ..., 1] -= G * tau
    ballistic[2, ..., 1] = -G
    q_fl[..., 0:2] = ballistic - com_offset(q_fl)
    # ---- inverse dynamics: stance with toe 1 pinned (the base rows give the contact force), flight free
    Q = generalized_forces(q_st)  # (2, P, n, 6)
    lam = Q[..., 0:2]
    jac_a = toe_jacobian(q_st[:2], 0)  # (2, P, n, 2, 6)
    tau_st = Q.copy()
    for k in (2, 3):
        tau_st[..., k] -= jdot(jac_a[..., k], lam)
    return Plans(ts, tpl.t_stance + tau, q_st, q_fl, tau_st, generalized_forces(q_fl), lam[0, ..., 1], L)


# ---------------------------------------------------------------------------- muscles, Hill, energetics
def absolute_work(t: np.ndarray, power: np.ndarray) -> np.ndarray:
    """int |p| dt of the piecewise-linear interpolant of samples along axis -2 (a sign change splits
    its interval at the zero)."""
    h = np.diff(t)[:, None]
    a, b = power[..., :-1, :], power[..., 1:, :]
    s = np.abs(a) + np.abs(b)
    cross = np.maximum(-a * b, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = s - 2.0 * np.where(s > 0.0, cross / s, 0.0)
    return 0.5 * np.sum(h * s, axis=-2)


def phase_muscles(q: np.ndarray, tau: np.ndarray, le, dk, dh):
    """Lengths, rates, moment arms and tensions (with rates) of the four muscles, (P, G, n, 4) each,
    for geometries le (G,) m, dk and dh (G,) rad (the extensions' backward rotations)."""
    offset = np.where(KNEE_MUSCLE, -dk[:, None], dh[:, None])[None, :, None, :]  # (1, G, 1, 4)
    angle = q[0][..., MUSCLE_Q][:, None] + offset
    rate = q[1][..., MUSCLE_Q][:, None]
    tq, dtq = tau[0][..., MUSCLE_Q][:, None], tau[1][..., MUSCLE_Q][:, None]
    le = le[None, :, None, None]
    lel = le * LINK
    x_m = np.sqrt(le**2 + LINK**2 - 2.0 * lel * np.cos(angle))
    arm = lel * np.sin(angle) / x_m  # dx_m / dq
    darm = (lel * np.cos(angle) - arm**2) / x_m * rate  # its time derivative
    with np.errstate(divide="ignore", invalid="ignore"):
        tension = -tq / arm  # tau = -T dx_m/dq
        dtension = -(dtq * arm - tq * darm) / arm**2
    return x_m, arm * rate, arm, tension, dtension


def muscle_terms(plans: Plans, le, dk, dh, chunk: int = 256) -> dict:
    """Per muscle over the step: absolute works W_F and W_Fh (J), peak |T| (N), whether the moment arm
    changes sign or vanishes, the slack length x_b0 (m); each (P, G, 4), for geometries le (G,) m,
    dk, dh (G,) rad."""
    parts = []
    for g0 in range(0, len(le), chunk):
        sl = slice(g0, g0 + chunk)
        phases = [
            phase_muscles(q, tau, le[sl], dk[sl], dh[sl])
            for q, tau in ((plans.q_stance, plans.tau_stance), (plans.q_flight, plans.tau_flight))
        ]
        x_m0, tension0 = phases[0][0][..., 0, :], phases[0][3][..., 0, :]
        x_b0 = x_m0 - X_A0 - tension0 / K2  # the parallel spring at its free length at the start
        work_f = work_fh = peak = 0.0
        positive = negative = zero = False
        for t, (x_m, dx_m, arm, tension, dtension) in zip((plans.t_stance, plans.t_flight), phases, strict=True):
            x_a = x_m - x_b0[..., None, :] - tension / K2
            dx_a = dx_m - dtension / K2
            f_h = tension - K1 * (x_a - X_A0) - C1 * dx_a
            work_f = work_f + absolute_work(t, tension * dx_m)
            work_fh = work_fh + absolute_work(t, f_h * dx_a)
            peak = np.maximum(peak, np.max(np.abs(tension), axis=-2))
            positive = positive | np.any(arm > 0.0, axis=-2)
            negative = negative | np.any(arm < 0.0, axis=-2)
            zero = zero | np.any(arm == 0.0, axis=-2)
        parts.append((work_f, work_fh, peak, zero | (positive & negative), x_b0))
    keys = ("work_f", "work_fh", "peak", "arm_fails", "x_b0")
    return {k: np.concatenate(p, axis=1) for k, p in zip(keys, zip(*parts, strict=True), strict=True)}


def score(plans: Plans, l_ex, theta_ex_knee_deg, theta_ex_hip_deg, chunk: int = 256, separable: bool = False) -> dict:
    """F_max, COT_F, COT_Fh and feasible of every plan and geometry, each (P, G).

    ``separable`` (not the baseline the benchmark measures; a measure of what the model's structure
    allows): a knee muscle depends on (L_ex, theta_ex_knee) alone and a hip muscle on (L_ex,
    theta_ex_hip) alone, so each muscle's terms are computed once per distinct pair and gathered.
    """
    le = np.asarray(l_ex, dtype=float)
    dk = math.pi - np.radians(np.asarray(theta_ex_knee_deg, dtype=float))
    dh = math.pi - np.radians(np.asarray(theta_ex_hip_deg, dtype=float))
    if separable:
        knee_pairs, knee_of = np.unique(np.stack([le, dk], -1), axis=0, return_inverse=True)
        hip_pairs, hip_of = np.unique(np.stack([le, dh], -1), axis=0, return_inverse=True)
        knee = muscle_terms(plans, knee_pairs[:, 0], knee_pairs[:, 1], knee_pairs[:, 1], chunk)
        hip = muscle_terms(plans, hip_pairs[:, 0], hip_pairs[:, 1], hip_pairs[:, 1], chunk)
        terms = {k: np.where(KNEE_MUSCLE, knee[k][:, knee_of.ravel()], hip[k][:, hip_of.ravel()]) for k in knee}
    else:
        terms = muscle_terms(plans, le, dk, dh, chunk)
    scale = M_TOTAL * G * plans.step_length
    lifts = np.any(plans.grf_z < -GRF_TOL, axis=-1)[:, None]  # (P, 1)
    f_max, work_f, work_fh = terms["peak"].max(-1), terms["work_f"].sum(-1), terms["work_fh"].sum(-1)
    bad = ~np.all(np.abs(terms["x_b0"]) <= SLACK_MAX, axis=-1) | ~np.isfinite(f_max + work_f + work_fh)
    feasible = ~np.any(terms["arm_fails"], axis=-1) & ~bad & ~lifts
    return {"F_max": f_max, "COT_F": work_f / scale, "COT_Fh": work_fh / scale, "feasible": feasible}


def compute(grid: Grid | None = None, samples: int = 400, template: Template | None = None, separable=False) -> dict:
    """The whole compute of a sweep: template, plans, dynamics, muscle layer. Arrays of grid.shape."""
    grid = grid or Grid()
    tpl = template or solve_template()
    plans = plan_all(tpl, grid.theta_knee, samples)
    L, K, H = np.meshgrid(grid.l_ex, grid.theta_ex_knee, grid.theta_ex_hip, indexing="ij")
    out = score(plans, L.ravel(), K.ravel(), H.ravel(), separable=separable)
    return {k: v.reshape(grid.shape) for k, v in out.items()}


# ---------------------------------------------------------------------------- against the package
def package_sweep(grid: Grid, samples: int, jobs: int = 1) -> dict:
    """The same grid through biped_hill.sweep.run_sweep (Table 1 muscles), arrays of grid.shape."""
    from biped_hill.params import Sampling
    from biped_hill.sweep import SweepGrid, run_sweep

    sg = SweepGrid.from_degrees(
        theta_knee=grid.theta_knee, l_ex=grid.l_ex, theta_ex_knee=grid.theta_ex_knee, theta_ex_hip=grid.theta_ex_hip
    )
    ds = run_sweep(sg, Sampling(samples=samples), jobs=jobs).dataset
    return {k: ds[k].values.reshape(grid.shape) for k in ("F_max", "COT_F", "COT_Fh", "feasible")}


def agreement(mine: dict, theirs: dict) -> dict:
    """Largest relative difference per quantity (over every gait and over the feasible ones) and
    the number of gaits whose verdicts differ."""
    out = {"feasible_mismatches": int(np.sum(mine["feasible"] != theirs["feasible"]))}
    ok = theirs["feasible"]
    for k in ("F_max", "COT_F", "COT_Fh"):
        rel = np.abs(mine[k] / theirs[k] - 1.0)
        out[k] = float(np.max(rel))
        out[f"{k}_feasible"] = float(np.max(rel[ok])) if ok.any() else 0.0
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--samples", type=int, default=400, help="samples per phase (400, as `biped-hill sweep`)")
    p.add_argument("--repeat", type=int, default=5, help="time the compute best of R (5)")
    p.add_argument("--compare", action="store_true", help="compare with biped_hill's run_sweep on the same grid")
    p.add_argument("--separable", action="store_true", help="score each muscle once per distinct geometry pair")
    args = p.parse_args(argv)
    grid = Grid()
    times = []
    for _ in range(max(1, args.repeat)):
        start = time.perf_counter()
        mine = compute(grid, args.samples, separable=args.separable)
        times.append(time.perf_counter() - start)
    print(
        f"NumPy implementation: {grid.size} gaits, {args.samples} samples per phase, "
        f"compute {min(times):.4f} s (best of {len(times)}), {int(mine['feasible'].sum())} feasible"
    )
    if args.compare:
        agree = agreement(mine, package_sweep(grid, args.samples))
        print(f"  against biped_hill.run_sweep: feasible verdicts differ for {agree['feasible_mismatches']} gaits")
        for k in ("F_max", "COT_F", "COT_Fh"):
            print(f"  {k:<7s} max relative difference {agree[k]:.3e} (feasible gaits {agree[k + '_feasible']:.3e})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
