"""Forward-dynamics verification: drive the robot open loop with the planned muscle inputs.

Two levels, both integrated from the planned initial state through one step (stance with
the toe pinned by Pinocchio's constrained forward dynamics, take-off at the planned time,
flight with ABA, touch-down found by event detection when the swing toe reaches the ground,
then the plastic impact):

``muscle-end``
    The inputs are the planned tensions T_i(t) (cubic Hermite interpolation through the
    exact T and dT/dt samples), mapped to joint torques through the muscle geometry at the
    *simulated* configuration: tau_j = -T_i dx_m,i/dq_j(q_sim).
``contractile``
    Each muscle is a dynamic element with state x_a: the input is the planned contractile
    force F_h(t) (cubic spline); F = k2 (x_m(q_sim) - x_a - x_b0) and
    c1 dx_a/dt = F - k1 (x_a - x_a0) - F_h, integrated together with the skeleton, with the
    tension T = s F of the gait's Hill convention (s = +1 physical, -1 the paper's F = -T).
    c1 = 0 makes this singular and is refused with a ParameterError.

Inputs are held at their final planned value if the simulated touch-down comes after the
planned one. State vector layout of the integrator: ``y = [q (6), v (6)]`` and, at the
contractile level, ``y = [q (6), v (6), x_a (4)]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicHermiteSpline, CubicSpline

from . import jets
from .contact import LWA, contact_jacobian, impact_map
from .display import html_table, short_repr
from .energetics import GRF_TOL
from .errors import BipedHillError, ParameterError
from .gait import ArrangementResult, GaitResult
from .jsonio import to_jsonable
from .model import BASE, JOINTS, Robot, frame_jet
from .muscle import hill_rate
from .params import check_range, check_type

LEVELS = ("muscle-end", "contractile")
DEFAULT_TARGET = 1e-3  # rad: largest joint-angle error over the step for a pass
TANGENTIAL_TOL = 1e-6  # m: a toe this close to the ground at the planned touch-down has landed
EARLY_TOL = 1e-4  # s: a simulated touch-down this much before the planned one is early
RTOL_MIN = 100 * np.finfo(float).eps  # scipy's solve_ivp raises a smaller rtol to this silently
ATOL_MIN = 1e-15  # below the float resolution of the states (metres and radians of order 1)
MAX_EVALUATIONS = 200_000  # per level; the defaults take about 12,500 at the contractile level


class SolverError(BipedHillError):
    """The forward integration failed or exceeded its budget of right-hand-side evaluations."""


@dataclass(frozen=True)
class VerifySettings:
    """Integrator settings of the verification.

    Parameters
    ----------
    rtol, atol : float
        Tolerances of scipy's solve_ivp, in (0, 1e-2]. Defaults 1e-10 and 1e-11.
    method : str
        solve_ivp method. Default "DOP853" (explicit); use "Radau" for very stiff muscles.
    target : float
        Joint-angle error (rad) below which a level passes. Default 1e-3.
    tension_scale : float
        Factor on every planned input (1 = the plan). A value other than 1 deliberately
        perturbs the inputs, to show that the check can fail.
    max_evaluations : int
        Budget of right-hand-side evaluations per level (stiff muscles or tight tolerances
        would otherwise run for minutes); exceeding it raises SolverError. Default 200000.
    takeoff_jump : bool
        Contractile level only. The planned tension jumps at take-off (the multibody ground
        reaction is not zero there), so the plan's x_a jumps by -dT/k2, which takes an
        impulsive contractile force of -c1 dx_a. True (default) applies that impulse: x_a
        jumps as planned. False keeps x_a continuous, and the simulated tension then cannot
        follow the planned jump.
    """

    rtol: float = 1e-10
    atol: float = 1e-11
    method: str = "DOP853"
    target: float = DEFAULT_TARGET
    tension_scale: float = 1.0
    takeoff_jump: bool = True
    max_evaluations: int = MAX_EVALUATIONS

    def __post_init__(self):
        object.__setattr__(self, "rtol", check_range("rtol", self.rtol, RTOL_MIN, 1e-2, lo_open=False, hi_open=False))
        object.__setattr__(self, "atol", check_range("atol", self.atol, ATOL_MIN, 1e-2, lo_open=False, hi_open=False))
        n = self.max_evaluations
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 100 <= n <= 10**9:
            raise ParameterError("max_evaluations", n, "must be an integer in [100, 1000000000]")
        object.__setattr__(self, "target", check_range("target", self.target, 0.0, None, unit="rad"))
        object.__setattr__(self, "tension_scale", check_range("tension_scale", self.tension_scale, None, None))
        if self.method not in ("RK45", "DOP853", "Radau", "BDF", "LSODA"):
            raise ParameterError("method", self.method, "must be one of RK45, DOP853, Radau, BDF, LSODA")


@dataclass(frozen=True)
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
        Joint-angle error below the target over the whole step, and a touch-down found.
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
    """

    settings: VerifySettings
    levels: dict = field(default_factory=dict)  # level name -> LevelVerification
    planned_touchdown_time: float | None = None
    planned_first_contact_time: float | None = None

    @property
    def passed(self) -> bool:
        return all(v.passed for v in self.levels.values())

    def _rows(self) -> list[tuple[str, str]]:
        rows = [("passed", str(self.passed)), ("target", f"{self.settings.target:g} rad")]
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
            }
        )

    def _repr_html_(self) -> str:
        return html_table("Verification", self._rows())


# ---------------------------------------------------------------------------- dynamics
def _stance_accel(robot: Robot, q, v, tau_joints):
    """Constrained forward dynamics with toe 1 pinned; returns (a, contact force)."""
    m, d = robot.model, robot.data
    tau = np.concatenate([np.zeros(2), tau_joints])
    jac = contact_jacobian(m, d, q, robot.toe_ids[0])
    pin.forwardKinematics(m, d, q, v, np.zeros(m.nv))
    gamma = pin.getFrameClassicalAcceleration(m, d, robot.toe_ids[0], LWA).linear[[0, 2]]
    a = pin.forwardDynamics(m, d, q, v, tau, jac, gamma, 0.0)
    return np.array(a), np.array(d.lambda_c)


def _flight_accel(robot: Robot, q, v, tau_joints):
    return np.array(pin.aba(robot.model, robot.data, q, v, np.concatenate([np.zeros(2), tau_joints])))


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
    return solve_ivp(
        rhs, (0.0, duration), y0, t_eval=t_eval, method=settings.method, rtol=settings.rtol, atol=settings.atol
    )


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
    h = frame_jet(robot.model, robot.chain, robot.toe_ids[1], jets.Jet(f.q[None]))[1].value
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


def _toe_height(robot: Robot, q, which: int) -> float:
    pin.forwardKinematics(robot.model, robot.data, q)
    return float(pin.updateFramePlacement(robot.model, robot.data, robot.toe_ids[which]).translation[2])


class _Inputs:
    """Planned inputs of one phase as smooth functions of time, held outside the phase."""

    def __init__(self, t, values, rates=None):
        self.t0, self.t1 = float(t[0]), float(t[-1])
        self.spline = CubicHermiteSpline(t, values, rates, axis=0) if rates is not None else CubicSpline(t, values)

    def __call__(self, t):
        return self.spline(min(max(t, self.t0), self.t1))


def _n_muscles(result) -> int:
    return result.stance.forces.tension.shape[-1]


def _geometry_at(robot, result):
    """``q -> (x_m (m,), R (m, 4))`` of the result's muscles at one configuration, positions only
    (the cheap half of the path kinematics a right-hand side needs): the paper's four muscles for
    a GaitResult, the result's arrangement for an ArrangementResult."""
    from .actuation import PathModel, single

    arrangement = getattr(result, "arrangement", None)
    model = PathModel(robot, arrangement if arrangement is not None else single(robot, result.geometry))

    def at(q):
        x_m, arm = model.geometry(np.asarray(q)[None])
        return x_m[0], arm[0]

    return at


def _torques(arm, tension):
    """Joint torques tau = -R^T T (4,) of the moment-arm matrix R (m, 4) and the tensions T (m,)."""
    return -arm.T @ tension


class _FixedHill:
    """A Hill parameter set with its per-muscle arrays built once (a right-hand side asks for them
    at every call)."""

    def __init__(self, hill, n: int):
        self.force_sign, self._arrays = hill.force_sign, hill.arrays(n)

    def arrays(self, n: int) -> dict:
        return self._arrays


def _tension_law(robot, result: GaitResult, level: str, phase: str, scale: float):
    """The muscle tensions a simulated state produces: ``(t, y) -> (T (4,), moment arms (4,), y_rate)``.

    Muscle-end level: the planned tensions (Hermite through T and dT/dt). Contractile level:
    the tendon law T = k2 (x_m - x_a - x_b0) of the state, and y_rate = dx_a/dt from the
    force balance with the planned F_h.
    """
    traj, pm = getattr(result.plan, phase), getattr(result, phase)
    geometry_at = _geometry_at(robot, result)
    if level == "muscle-end":
        planned = _Inputs(traj.t, scale * pm.forces.tension, scale * pm.forces.dtension)

        def law(t, y):
            return planned(t), geometry_at(y[:6])[1], None

        return law
    hill, xb0 = _FixedHill(result.hill, _n_muscles(result)), result.x_b0
    f_h = _Inputs(traj.t, scale * pm.contractile.f_h)

    def law(t, y):
        x_m, arm = geometry_at(y[:6])
        tension, dx_a = hill_rate(hill, x_m, y[12:], xb0, f_h(t))
        return tension, arm, dx_a

    return law


def _rhs_factory(robot, result: GaitResult, level: str, phase: str, scale: float):
    """Right-hand side of the integrator, state layout y = [q, v (, x_a)]."""
    law = _tension_law(robot, result, level, phase, scale)

    def rhs(t, y):
        q, v = y[:6], y[6:12]
        tension, arm, dx_a = law(t, y)
        tau = _torques(arm, tension)
        a = _stance_accel(robot, q, v, tau)[0] if phase == "stance" else _flight_accel(robot, q, v, tau)
        return np.concatenate([v, a]) if dx_a is None else np.concatenate([v, a, dx_a])

    return rhs


def _grf_along(robot, result, level, ys, ts, scale):
    """Simulated stance ground reaction at the sample states, (n, 2), N."""
    law = _tension_law(robot, result, level, "stance", scale)
    out = np.empty((len(ts), 2))
    for i, (t, y) in enumerate(zip(ts, ys, strict=True)):
        tension, arm, _ = law(t, y)
        _, out[i] = _stance_accel(robot, y[:6], y[6:12], _torques(arm, tension))
    return out


def _first_zero(t, f, tol: float = GRF_TOL):
    """First time the reaction comes down to zero after having been positive (linear
    interpolation between samples), or None. A reaction that starts at zero (a touch-down
    without impact) does not count until it has risen above ``tol``."""
    positive = np.nonzero(f > tol)[0]
    if len(positive) == 0:
        return float(t[0])
    after = np.nonzero(f[positive[0] :] <= tol)[0]
    if len(after) == 0:
        return None
    k = int(positive[0] + after[0])
    return float(t[k - 1] + (t[k] - t[k - 1]) * (f[k - 1] - tol) / (f[k - 1] - f[k]))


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
    c1 = result.hill.arrays(_n_muscles(result))["c1"]
    plan = result.plan
    s, f = plan.stance, plan.flight
    opts = dict(method=settings.method, rtol=settings.rtol, atol=settings.atol)
    budget = _Budget(settings, level)

    def solve_ivp(fun, *args, **kwargs):  # every integration counts against the level's budget
        return budget.solve(fun, *args, **kwargs)

    y0 = np.concatenate([s.q[0], s.v[0]])
    if level == "contractile":
        y0 = np.concatenate([y0, result.stance.contractile.x_a[0]])
    scale = settings.tension_scale

    # ---- stance, toe pinned, until the planned take-off
    rhs = _rhs_factory(robot, result, level, "stance", scale)
    sol_s = solve_ivp(rhs, (s.t[0], s.t[-1]), y0, t_eval=s.t, **opts)
    grf = _grf_along(robot, result, level, sol_s.y.T, sol_s.t, scale)

    # ---- flight until the swing toe reaches the ground
    def touchdown(_t, y):
        return _toe_height(robot, y[:6], 1)

    touchdown.terminal = True
    touchdown.direction = -1.0
    y_takeoff = sol_s.y[:, -1].copy()
    fh_impulse = np.zeros(_n_muscles(result))
    if level == "contractile" and settings.takeoff_jump:
        jump = result.flight.contractile.x_a[0] - result.stance.contractile.x_a[-1]
        y_takeoff[12:] += jump
        fh_impulse = -c1 * jump
    rhs = _rhs_factory(robot, result, level, "flight", scale)
    # to the planned touch-down; a toe that arrives on the ground without crossing it (the
    # COM-anchored plan lands tangentially, at rest) touches down there; otherwise go on
    sol_f = solve_ivp(rhs, (f.t[0], f.t[-1]), y_takeoff, t_eval=f.t, events=touchdown, **opts)
    evaluations = sol_s.nfev + sol_f.nfev
    y_td = t_td = None
    kind = None
    if len(sol_f.t_events[0]):
        t_td, y_td, kind = float(sol_f.t_events[0][0]), sol_f.y_events[0][0], "crossing"
    elif _toe_height(robot, sol_f.y[:6, -1], 1) <= TANGENTIAL_TOL:
        t_td, y_td, kind = float(sol_f.t[-1]), sol_f.y[:, -1], "tangential"
    else:
        horizon = f.t[-1] + (f.t[-1] - f.t[0])
        later = solve_ivp(rhs, (f.t[-1], horizon), sol_f.y[:, -1], events=touchdown, **opts)
        evaluations += later.nfev
        if len(later.t_events[0]):
            t_td, y_td, kind = float(later.t_events[0][0]), later.y_events[0][0], "crossing"
    found = y_td is not None
    n_f = min(len(sol_f.t), len(f.t))
    q_flight = sol_f.y[:6, :n_f].T

    err_s = np.abs(sol_s.y[:6].T - s.q)
    err_f = np.abs(q_flight - f.q[:n_f])
    hip_err = max(
        np.max(np.linalg.norm(sol_s.y[:2].T - s.q[:, BASE], axis=1)),
        np.max(np.linalg.norm(q_flight[:, BASE] - f.q[:n_f, BASE], axis=1)),
    )
    td_time = td_hip = td_toe = loss = v_plus = None
    if found:
        td_time = t_td
        q_td, v_td = y_td[:6], y_td[6:12]
        td_hip = q_td[BASE] - f.q[-1, BASE]
        pin.framesForwardKinematics(robot.model, robot.data, q_td)
        toe = robot.data.oMf[robot.toe_ids[1]].translation[[0, 2]]
        pin.framesForwardKinematics(robot.model, robot.data, f.q[-1])
        td_toe = toe - robot.data.oMf[robot.toe_ids[1]].translation[[0, 2]]
        impact = impact_map(robot.model, robot.data, q_td, v_td, robot.toe_ids[1])
        loss, v_plus = impact.energy_loss, impact.v_plus
    max_s = float(np.max(err_s[:, JOINTS]))
    max_f = float(np.max(err_f[:, JOINTS]))
    time_error = None if td_time is None else td_time - float(f.t[-1])
    if crossings is None:
        crossings = planned_ground_crossings(robot, plan)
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
        evaluations=int(evaluations),
        touchdown_kind=kind,
        early_touchdown_reason=_early_reason(time_error, td_time, crossings, float(f.t[-1])),
        passed=bool(found and max(max_s, max_f) < settings.target),
    )


class _OverBudget(Exception):
    pass


class _Budget:
    """Counts right-hand-side evaluations over a level's integrations and checks each result."""

    def __init__(self, settings: VerifySettings, level: str):
        self.settings, self.level, self.used = settings, level, 0

    def solve(self, fun, *args, **kwargs):
        def counted(t, y):
            self.used += 1
            if self.used > self.settings.max_evaluations:
                raise _OverBudget
            return fun(t, y)

        st = self.settings
        try:
            sol = solve_ivp(counted, *args, **kwargs)
        except _OverBudget:
            raise SolverError(
                f"verify, level {self.level}: the integrator needed more than max_evaluations = "
                f"{st.max_evaluations} evaluations (method {st.method}, rtol {st.rtol:g}, atol {st.atol:g}); "
                "loosen the tolerances or use --method Radau for stiff muscles"
            ) from None
        if sol.status < 0:
            raise SolverError(
                f"verify, level {self.level}: solve_ivp failed ({sol.message}; method {st.method}, "
                f"rtol {st.rtol:g}, atol {st.atol:g})"
            )
        return sol


def verify_gait(
    robot: Robot, result: GaitResult, levels=LEVELS, settings: VerifySettings | None = None
) -> Verification:
    """Run the forward check at each of ``levels`` (default both)."""
    check_type("robot", robot, Robot, optional=False)
    check_type("result", result, (GaitResult, ArrangementResult), optional=False)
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
    crossings = planned_ground_crossings(robot, result.plan)
    return Verification(
        settings,
        {lv: verify_level(robot, result, lv, settings, crossings) for lv in levels},
        float(result.plan.flight.t[-1]),
        crossings.down,
    )
