"""A free torso: the torso's pitch planned so that the whole body keeps its angular momentum.

The paper holds the torso level (theta_5 = 0) by a torque the world exerts on it
(:mod:`biped_hill.torso`). ``GaitParams(torso="free")`` frees the pitch p instead, as the
revolute base joint ``base_pitch`` of :meth:`Robot.free_torso_model` (the shipped
biped5_free.urdf), and plans it from the angular-momentum balance:

- the legs keep their plan: the stance hip puts the centre of mass on the template path
  (anchor "com"), the stance leg by inverse kinematics to the toe, the swing leg mirrored
  with its knee flexion (and the held plan's clearance addition); in flight each link's
  absolute angle follows a quintic between the take-off state and the next step's start, and
  the hip follows from the ballistic centre of mass. A pitched torso moves its centre of mass
  by delta(p) = (m_torso / M) (R(p) - 1) b (b its centre of mass in the torso frame, 0.25 m
  above the hip), so the hip is placed for the path minus delta(p) and the centre of mass
  stays exactly on the template path and the ballistic arc;
- with the COM anchor the ground reaction is the template's leg force, which passes through
  the centre of mass, so the whole body's angular momentum about its centre of mass H_com
  is one constant through stance, and another through flight (they differ by the moment of
  the touch-down impulse about the centre of mass, zero for an impact-free touch-down);
- at each sample H_com(q, v) is affine in the pitch rate (and its first and second time
  derivatives in the pitch's acceleration and jerk), so p', p'' and p''' follow exactly from
  H_com = const, dH_com/dt = 0 and d^2H_com/dt^2 = 0 given p; p itself is the integral of p'
  (Hermite's fourth-order rule on the samples, iterated to a fixed point);
- the pitch's free initial values are the constant H_com (which sets the pitch rate) and the
  initial pitch: H_com is chosen so that the pitch returns to its start at the touch-down (the
  step is periodic with the legs swapped: the torso is shared, the legs swap) and the initial
  pitch so that the step's time-mean pitch is zero.

Angular momenta are the package's sign (about -y, counterclockwise in the side view); a
positive pitch leans the torso back. H_com here comes from the planar chain's jets (an
independent route from Pinocchio's centroidal momentum, which the tests compare it with).
The joint coordinates the muscles see are relative to the torso: hip angle = absolute thigh
angle - p.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from . import jets
from .contact import com_state, inverse_impact_map
from .errors import ParameterError, PlanError
from .flight import FLIGHT_BUMP, LEG_FOLD, quintic_coefficients
from .model import HIP1, HIP2, JOINTS, KNEE1, KNEE2, PlanarChain, Robot, com_jet, link_coms, links_com
from .plan import Plan, Trajectory, _residuals
from .stance import com_anchored_hip, legs_from_hip

N_BASE_FREE = 3  # x_E, z_E, pitch: the free model's unactuated base
PITCH = 2  # index of the pitch in the free model's q
FREE_SWAP = np.array([0, 1, 2, 5, 6, 3, 4])  # exchange the legs in the free layout
FIXED_POINT_TOL = 1e-14  # rad: the pitch iteration stops when no sample moves more
FIXED_POINT_MAX = 60
ANDERSON_DEPTH = 3  # passes the pitch iteration mixes (Anderson acceleration)


@dataclass(frozen=True, kw_only=True)
class FreeModel:
    """The model with the torso's pitch free, read once.

    Attributes
    ----------
    model, data : pin.Model, pin.Data
        q = [x_E, z_E, p, hip_1, knee_1, hip_2, knee_2] (hips relative to the torso).
    chain : PlanarChain
    toe_ids : tuple of int
    inertia : ndarray, shape (njoints,)
        Each body's moment of inertia about its centre of mass and the y axis, kg m^2.
    torso_shift : float
        m_torso / M, the fraction of the torso's centre-of-mass motion the body's centre of mass sees.
    torso_lever : ndarray, shape (2,)
        The torso's centre of mass (x, z) in the torso frame, m.
    """

    model: pin.Model
    data: pin.Data
    chain: PlanarChain
    toe_ids: tuple[int, int]
    inertia: np.ndarray
    torso_shift: float
    torso_lever: np.ndarray

    @classmethod
    def of(cls, robot: Robot) -> FreeModel:
        """The free model of ``robot`` (:meth:`Robot.free_torso_model`; ModelError without one)."""
        model = robot.free_torso_model()
        chain = PlanarChain.from_model(model)
        torso = PITCH + 1  # joint id of base_pitch (universe, base_x, base_z, base_pitch)
        return cls(
            model=model,
            data=model.createData(),
            chain=chain,
            toe_ids=tuple(model.getFrameId(n) for n in ("toe_1", "toe_2")),
            inertia=np.array([model.inertias[i].inertia[1, 1] for i in range(model.njoints)]),
            torso_shift=float(chain.mass[torso] / chain.total_mass),
            torso_lever=chain.lever[torso].copy(),
        )

    def shift(self, p: jets.Jet) -> tuple[jets.Jet, jets.Jet]:
        """delta(p): what a torso pitched by p adds to the body's centre of mass (x, z), m, as jets."""
        s, c = jets.sincos(p)
        bx, bz = self.torso_lever
        k = self.torso_shift
        return (c * bx - s * bz - bx) * k, (s * bx + c * bz - bz) * k

    def h_com(self, q: jets.Jet) -> jets.Jet:
        """H_com, kg m^2/s (about -y), with its time derivatives: a jet one order below ``q``'s
        (free layout, d shape (order + 1, n, 7)), from the planar chain."""
        chain = self.chain
        coms, phi = link_coms(chain, q)
        cx, cz = links_com(chain, coms)
        h = 0.0
        for i, x, z in coms:
            rx, rz = x - cx, z - cz
            h = h + (rx.truncate(q.order - 1) * z.rate() - rz.truncate(q.order - 1) * x.rate()) * chain.mass[i]
            if isinstance(phi[i], jets.Jet):
                h = h + phi[i].rate() * self.inertia[i]
        return h


def free_configuration(q_abs: jets.Jet, p: jets.Jet) -> jets.Jet:
    """The free layout [x, z, p, hip_1 - p, knee_1, hip_2 - p, knee_2] from the absolute one and p."""
    d, pd = q_abs.d, p.d
    columns = [d[..., 0], d[..., 1], pd, d[..., HIP1] - pd, d[..., KNEE1], d[..., HIP2] - pd, d[..., KNEE2]]
    return jets.Jet(np.stack(columns, -1))


def absolute_configuration(q7: np.ndarray) -> np.ndarray:
    """The held layout with absolute thigh angles, from the free layout (last axis 7 -> 6)."""
    q7 = np.asarray(q7, float)
    p = q7[..., PITCH]
    return np.stack([q7[..., 0], q7[..., 1], q7[..., 3] + p, q7[..., 4], q7[..., 5] + p, q7[..., 6]], -1)


def joint_configuration(q7: np.ndarray) -> np.ndarray:
    """The held layout's slots with the free model's joint angles (hips relative to the torso):
    what the actuators and muscles see (last axis 7 -> 6)."""
    return np.asarray(q7, float)[..., [0, 1, 3, 4, 5, 6]]


@dataclass(frozen=True, kw_only=True)
class PitchPlan:
    """The free torso's pitch over one planned step, and the body's motion in the free model.

    Attributes
    ----------
    stance, flight : Trajectory
        The free model's q, v, a, j, shape (n, 7), layout [x_E, z_E, p, hip_1, knee_1, hip_2, knee_2].
    h_com_stance, h_com_flight : float
        The constant angular momentum about the centre of mass in each phase, kg m^2/s.
    q_plus, v_plus, v_minus : ndarray, shape (7,)
        The next step's start (legs swapped, one step ahead) and the pre-touch-down velocity.
    iterations : int
        Fixed-point iterations of the pitch.
    free : FreeModel
        The model it moves.
    """

    stance: Trajectory
    flight: Trajectory
    h_com_stance: float
    h_com_flight: float
    q_plus: np.ndarray
    v_plus: np.ndarray
    v_minus: np.ndarray
    iterations: int
    free: FreeModel

    def _all(self, k: int) -> np.ndarray:
        return np.concatenate([getattr(self.stance, "qvaj"[k])[:, PITCH], getattr(self.flight, "qvaj"[k])[:, PITCH]])

    @property
    def pitch(self) -> np.ndarray:
        """p over stance then flight, rad."""
        return self._all(0)

    @property
    def pitch_rate(self) -> np.ndarray:
        """dp/dt over stance then flight, rad/s."""
        return self._all(1)

    @property
    def periodicity_error(self) -> tuple[float, float]:
        """(p at the touch-down - p at the start, rad; p' after the touch-down's impact - p' at the start, rad/s)."""
        return (
            float(self.flight.q[-1, PITCH] - self.stance.q[0, PITCH]),
            float(self.v_plus[PITCH] - self.stance.v[0, PITCH]),
        )

    def to_dict(self) -> dict:
        """Headline numbers (no arrays): pitch and its rate in degrees, H_com in kg m^2/s."""
        p, pd = np.degrees(self.pitch), np.degrees(self.pitch_rate)
        return {
            "pitch_min_deg": float(p.min()),
            "pitch_max_deg": float(p.max()),
            "pitch_range_deg": float(p.max() - p.min()),
            "pitch_touchdown_deg": float(p[0]),
            "pitch_rate_min_deg_s": float(pd.min()),
            "pitch_rate_max_deg_s": float(pd.max()),
            "h_com_stance": self.h_com_stance,
            "h_com_flight": self.h_com_flight,
            "periodicity_error": list(self.periodicity_error),
        }


def _hermite(t: np.ndarray, f: np.ndarray, df: np.ndarray) -> np.ndarray:
    """Cumulative integral of f from t[0] (Hermite's fourth-order rule with the derivative df)."""
    h = np.diff(t)
    steps = 0.5 * h * (f[:-1] + f[1:]) + h**2 / 12.0 * (df[:-1] - df[1:])
    return np.concatenate([[0.0], np.cumsum(steps)])


def _pitch_jet(p, *rates, order: int = 3) -> jets.Jet:
    """A jet of the pitch, order 3 unless told, with the given value and rates (the missing ones zero)."""
    d = np.zeros((order + 1,) + np.shape(p))
    d[0] = p
    for k, r in enumerate(rates, start=1):
        d[k] = r
    return jets.Jet(d)


def _solve_rates(config, free: FreeModel, p: np.ndarray, h_target: float):
    """p', p'' and p''' at pitch values p that meet H_com = h_target, dH/dt = 0, d^2H/dt^2 = 0.

    ``config(pjet)`` returns the free configuration jet, of the pitch jet's order, for a pitch
    jet. Each condition is affine in the unknown rate it solves for, with one coefficient:
    H_com = A p' + B (A, B depending on the pitch and the legs), so the k-th time derivative of
    H_com is A p^(k+1) plus terms of the lower rates. Two evaluations give A and p', one more
    each further rate; each is planned to the order it reads (the k-th derivative of H_com needs
    the configuration to order k + 1).
    """
    h0 = free.h_com(config(_pitch_jet(p, np.zeros_like(p), order=1))).d[0]
    slope = free.h_com(config(_pitch_jet(p, np.ones_like(p), order=1))).d[0] - h0
    rates = [(h_target - h0) / slope]
    for k in (1, 2):
        h0 = free.h_com(config(_pitch_jet(p, *rates, np.zeros_like(p), order=k + 1))).d[k]
        rates.append(-h0 / slope)
    return rates, slope


def _stance_config(robot: Robot, free: FreeModel, plan: Plan):
    template, params, t = plan.template, plan.params, plan.stance.t
    extra = None if plan.added_flexion is None else jets.Jet(plan.added_flexion)
    memo: dict = {}  # what the hip solves met, order by order (the probes of one pass share orders)
    last = [None]  # the last hip solved: Newton's start for the next pitch

    def config(pjet: jets.Jet) -> jets.Jet:
        x, z = com_anchored_hip(
            robot, template, params.theta_knee, t, extra, shift=free.shift(pjet), start=last[0], memo=memo
        )
        last[0] = np.stack([x.value, z.value], -1)
        add = None if extra is None else extra.truncate(pjet.order)
        return free_configuration(legs_from_hip(robot, x, z, params.theta_knee, None, add), pjet)

    return config


def _flight_config(robot: Robot, free: FreeModel, plan: Plan, start: np.ndarray, end: np.ndarray):
    """The flight's free configuration for a pitch jet: absolute link angles by quintics from
    ``start`` to ``end`` ((3, 4): angles, rates, accelerations), the hip from the ballistic COM."""
    t_f, g = plan.template.t_flight, plan.params.template.g
    tau = plan.flight.t - plan.flight.t[0]
    angles = jets.time_polynomial(quintic_coefficients(t_f, start, end), tau, 3)
    if plan.flight_lift is not None:
        bump = jets.bernstein_jet(FLIGHT_BUMP, tau, t_f)
        angles = jets.Jet(angles.d + bump.d[..., None] * (np.asarray(plan.flight_lift, dtype=float) @ LEG_FOLD))
    zero = np.zeros(angles.d.shape[:2] + (2,))
    cx, cz = com_jet(robot.chain, jets.Jet(np.concatenate([zero, angles.d], axis=-1)))  # hip at the origin
    com0, vcom0 = plan.com_takeoff
    px = jets.Jet(np.stack([com0[0] + vcom0[0] * tau, np.full_like(tau, vcom0[0]), 0 * tau, 0 * tau]))
    pz = jets.Jet(
        np.stack([com0[1] + vcom0[1] * tau - 0.5 * g * tau**2, vcom0[1] - g * tau, np.full_like(tau, -g), 0 * tau])
    )

    def config(pjet: jets.Jet) -> jets.Jet:
        sx, sz = free.shift(pjet)
        hx, hz = px - cx - sx, pz - cz - sz
        q_abs = jets.Jet(np.concatenate([np.stack([hx.d, hz.d], axis=-1), angles.d[: pjet.order + 1]], axis=-1))
        return free_configuration(q_abs, pjet)

    return config


def _free_trajectory(t, config, p, rates) -> Trajectory:
    return Trajectory.from_jet(t, config(_pitch_jet(p, *rates)))


def plan_pitch(robot: Robot, plan: Plan, free: FreeModel | None = None) -> PitchPlan:
    """The free torso's pitch for a held plan of anchor "com" (see the module's docstring).

    Raises ParameterError for anchor "hip" (its ground reaction does not pass through the
    centre of mass, so H_com is not a constant of its stance) and PlanError when the fixed
    point does not converge.
    """
    if plan.params.anchor != "com":  # GaitParams refuses torso "free" with any other anchor
        raise ParameterError("anchor", plan.params.anchor, "a free torso's pitch is planned with anchor 'com' only")
    free = free or FreeModel.of(robot)
    ts, tf = plan.stance.t, plan.flight.t
    t_all = np.concatenate([ts, tf])
    stance_config = _stance_config(robot, free, plan)
    ps, pf = np.zeros_like(ts), np.zeros_like(tf)
    # at the first pass, the constant H_com that makes p' zero at the start
    h_s = float(free.h_com(stance_config(_pitch_jet(ps, order=1))).d[0][0])
    moved, passes, scale = np.inf, 0, None
    history: list[tuple[np.ndarray, np.ndarray]] = []  # (x, G(x) - x) of the last passes
    n_s = len(ts)
    while passes < FIXED_POINT_MAX:
        passes += 1
        step = _pass(robot, free, plan, stance_config, ps, pf, h_s)
        # the pitch from its rates; then H_com for periodicity and p0 for a zero mean
        p0 = ps[0]
        new_s = p0 + _hermite(ts, step.stance.v[:, PITCH], step.stance.a[:, PITCH])
        new_f = new_s[-1] + _hermite(tf, step.flight.v[:, PITCH], step.flight.a[:, PITCH])
        gap = new_f[-1] - p0
        mean = np.trapezoid(np.concatenate([new_s, new_f]), t_all) / (t_all[-1] - t_all[0])
        moved = max(np.max(np.abs(new_s - ps)), np.max(np.abs(new_f - pf)), abs(gap))
        scale = scale or step.iterations  # rad per N m s: H_com in the pitch's units
        x = np.concatenate([ps, pf, [h_s * scale]])
        g = np.concatenate([new_s - mean, new_f - mean, [(h_s - gap / step.iterations) * scale]])
        if moved <= FIXED_POINT_TOL:
            ps, pf, h_s = g[:n_s], g[n_s:-1], g[-1] / scale
            return replace(_pass(robot, free, plan, stance_config, ps, pf, h_s), iterations=passes)
        nxt = _anderson(history, x, g)
        ps, pf, h_s = nxt[:n_s], nxt[n_s:-1], nxt[-1] / scale
    raise PlanError(f"free torso: the pitch did not converge (moved {moved:.3g} rad at the last iteration)")


def _anderson(history: list, x: np.ndarray, g: np.ndarray) -> np.ndarray:
    """The next iterate of the fixed point x = G(x) by Anderson's mixing over the last
    ANDERSON_DEPTH passes (``history`` of (x, G(x) - x), updated in place); plain G(x) at first."""
    f = g - x
    history.append((x, f))
    del history[: max(0, len(history) - ANDERSON_DEPTH - 1)]
    if len(history) < 2:
        return g
    dx = np.stack([b[0] - a[0] for a, b in zip(history, history[1:], strict=False)], -1)
    df = np.stack([b[1] - a[1] for a, b in zip(history, history[1:], strict=False)], -1)
    gamma = np.linalg.lstsq(df, f, rcond=None)[0]
    return g - (dx + df) @ gamma


def _pass(robot: Robot, free: FreeModel, plan: Plan, stance_config, ps, pf, h_s) -> PitchPlan:
    """One pass at pitch samples (ps, pf) and stance H_com h_s: the rates, the motion, the
    touch-down; ``iterations`` carries d(p at touch-down)/dH_com (the caller replaces it)."""
    m7, d7 = free.model, free.data
    ts, tf = plan.stance.t, plan.flight.t
    rs, slope_s = _solve_rates(stance_config, free, ps, h_s)
    stance7 = _free_trajectory(ts, stance_config, ps, rs)
    # the next step's start and the touch-down (the free model's inverse impact map)
    q_plus = stance7.q[0, FREE_SWAP].copy()
    q_plus[0] += plan.template.step_length
    v_plus, a_plus = stance7.v[0, FREE_SWAP], stance7.a[0, FREE_SWAP]
    impulse = touchdown_impulse(robot, free, plan, q_plus, v_plus)
    v_minus = inverse_impact_map(m7, d7, q_plus, v_plus, impulse, free.toe_ids[1]).v_minus
    # the flight: absolute link angles from the take-off to the touch-down state
    start = np.stack([absolute_configuration(x)[JOINTS] for x in (stance7.q[-1], stance7.v[-1], stance7.a[-1])])
    end = np.stack([absolute_configuration(q_plus)[JOINTS], absolute_rates(v_minus), absolute_rates(a_plus)])
    flight_config = _flight_config(robot, free, plan, start, end)
    h_f = h_s + _impulse_moment(free, q_plus, impulse)  # H_com just before the touch-down
    pf = pf - pf[0] + ps[-1]
    rf, slope_f = _solve_rates(flight_config, free, pf, h_f)
    # d(p at touch-down)/dH_com: each sample's p' moves by dH / (dH/dp')
    sens = float(np.trapezoid(1.0 / slope_s, ts) + np.trapezoid(1.0 / slope_f, tf))
    return PitchPlan(
        stance=stance7,
        flight=_free_trajectory(tf, flight_config, pf, rf),
        h_com_stance=h_s,
        h_com_flight=h_f,
        q_plus=q_plus,
        v_plus=v_plus,
        v_minus=v_minus,
        iterations=sens,
        free=free,
    )


def touchdown_impulse(robot: Robot, free: FreeModel, plan: Plan, q_plus, v_plus) -> np.ndarray:
    """The ground impulse (x, z) of the touch-down, N s: M (v_com after - v_com of the ballistic arc)."""
    _, vcom_plus = com_state(free.model, free.data, q_plus, v_plus)
    vcom_minus = plan.com_takeoff[1] + np.array([0.0, -plan.params.template.g * plan.template.t_flight])
    return robot.mass * (vcom_plus[[0, 2]] - vcom_minus)


def absolute_rates(v7: np.ndarray) -> np.ndarray:
    """The absolute link rates of the legs (hip_1, knee_1, hip_2, knee_2) from free-layout rates."""
    return absolute_configuration(v7)[JOINTS]


def _impulse_moment(free: FreeModel, q: np.ndarray, impulse: np.ndarray) -> float:
    """Minus the moment (package sign) about the centre of mass of the touch-down impulse at the
    landing toe: what H_com before the touch-down has beyond H_com after it, N m s."""
    m, d = free.model, free.data
    pin.framesForwardKinematics(m, d, q)
    pin.centerOfMass(m, d, q)
    toe = d.oMf[free.toe_ids[0]].translation[[0, 2]]  # legs swapped: leg 1 lands at the next start
    r = toe - d.com[0][[0, 2]]
    return -float(r[0] * impulse[1] - r[1] * impulse[0])


def free_plan(robot: Robot, plan: Plan, free: FreeModel | None = None) -> Plan:
    """The held plan ``plan`` with its torso freed: trajectories in the joint coordinates the
    actuators see (hips relative to the torso), the pitch in ``Plan.pitch`` (a PitchPlan), the
    residuals of the absolute motion."""
    free = free or FreeModel.of(robot)
    pp = plan_pitch(robot, plan, free)

    def joints(tr: Trajectory) -> Trajectory:
        return Trajectory(tr.t, *(joint_configuration(x) for x in (tr.q, tr.v, tr.a, tr.j)))

    def absolute(tr: Trajectory) -> Trajectory:
        return Trajectory(tr.t, *(absolute_configuration(x) for x in (tr.q, tr.v, tr.a, tr.j)))

    q_plus_abs = absolute_configuration(pp.q_plus)
    residuals = _residuals(robot, absolute(pp.stance), absolute(pp.flight), q_plus_abs, plan.template.step_length)
    impulse = touchdown_impulse(robot, free, plan, pp.q_plus, pp.v_plus)
    impact = inverse_impact_map(free.model, free.data, pp.q_plus, pp.v_plus, impulse, free.toe_ids[1])
    return replace(
        plan,
        stance=joints(pp.stance),
        flight=joints(pp.flight),
        q_plus=joint_configuration(pp.q_plus),
        v_plus=joint_configuration(pp.v_plus),
        v_minus=joint_configuration(pp.v_minus),
        touchdown_impulse=impulse,
        impact_energy_loss=impact.energy_loss,
        residuals=residuals,
        pitch=pp,
    )


def held_plan(robot: Robot, plan: Plan) -> Plan:
    """The plan as it is: the torso held level (the paper's)."""
    return plan


# what GaitParams.torso names: how the torso moves over a planned step
TORSO_PLANS = {"held": held_plan, "free": free_plan}


def torso_plan(robot: Robot, plan: Plan) -> Plan:
    """``plan`` with its torso as ``plan.params.torso`` says (:data:`TORSO_PLANS`)."""
    return TORSO_PLANS[plan.params.torso](robot, plan)


def swap_free(x: np.ndarray) -> np.ndarray:
    """Exchange the legs in a free-layout array (last axis of size 7)."""
    return np.asarray(x)[..., FREE_SWAP]


__all__ = [
    "FreeModel",
    "PitchPlan",
    "absolute_configuration",
    "free_configuration",
    "free_plan",
    "joint_configuration",
    "plan_pitch",
    "swap_free",
    "torso_plan",
]
