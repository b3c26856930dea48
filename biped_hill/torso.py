"""What the held torso costs: the external torque that keeps it level, and the body's angular momentum.

The model has no torso pitch (the paper's theta_5 = 0): the base is a translation of the hip,
so whatever keeps the torso level against the hip torques is a torque the world exerts on it
through the base joints. It does no work (the torso never turns), so no cost sees it, but a
body that could run has no such torque: in flight its angular momentum about its centre of
mass is conserved, in stance it changes only by the moment of the ground reaction.

Moments and angular momenta here are about the axis -y, the hip joints' axis: positive
counterclockwise in the side view (x forward to the right, z up), the sense in which the
joint angles grow. With H_com the whole body's angular momentum about its centre of mass
(Pinocchio's centroidal momentum, ``pin.computeCentroidalMomentumTimeVariation``) the moment
balance about the centre of mass gives the held torso's torque

    tau_torso = dH_com/dt - (p_toe - c) x F_grf        (stance; the second term is zero in flight)

Gravity has no moment about the centre of mass. At the planned touch-down the same balance,
for impulses, gives the torso's angular impulse there: Delta H_com - (p_toe - c) x Lambda.

:func:`torso_load` computes it along a plan; :func:`torso_reasons` states it as infeasibility
reasons for the strict rules (for the gait layer to add to its verdict).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .dynamics import StepDynamics
from .model import Robot
from .params import FeasibilityRules
from .plan import Plan, Trajectory
from .quadrature import absolute_work

AXIS = -1.0  # moments about -y: the sign that turns Pinocchio's +y components into the package's
# the strict rules' tolerances: a body that could run needs no external torque on its torso at
# all; the plan meets its own balances to ~1e-9 N m, and 1 N m is 0.15 % of M g l (66 kg, 1 m legs)
TORSO_TORQUE_TOL = 1.0  # N m, peak |tau_torso| over the step
TORSO_IMPULSE_TOL = 0.01  # N m s, |angular impulse| of the torso at the touch-down


def _cross(r: np.ndarray, f: np.ndarray) -> np.ndarray:
    """The package-sign moment (about -y) of forces f (n, 2) (x, z) at arms r (n, 2), N m."""
    return AXIS * (r[:, 1] * f[:, 0] - r[:, 0] * f[:, 1])


def centroidal(robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray, model=None):
    """Centre of mass (n, 2) m, H_com (n,) kg m^2/s and dH_com/dt (n,) N m at each sample (Pinocchio).

    ``model``: (pin.Model, pin.Data) to use instead of the robot's (the free torso's model)."""
    m, d = model or (robot.model, robot.data)
    n = len(q)
    # one Pinocchio call per sample into preallocated rows; the components are picked out
    # afterwards for all samples at once (indexing each sample's small vectors costs more
    # than the call itself)
    com, hg, dhg = np.empty((n, 3)), np.empty((n, 6)), np.empty((n, 6))
    com_vector, momentum = d.com, d.hg  # references into d, updated by every call
    for i in range(n):
        dhg[i] = pin.computeCentroidalMomentumTimeVariation(m, d, q[i], v[i], a[i]).np
        com[i] = com_vector[0]
        hg[i] = momentum.np
    return com[:, [0, 2]], AXIS * hg[:, 4], AXIS * dhg[:, 4]


def angular_momentum(robot: Robot, q: np.ndarray, v: np.ndarray, model=None) -> float:
    """H_com of one state, kg m^2/s, about -y (Pinocchio's centroidal momentum); ``model`` as :func:`centroidal`."""
    m, d = model or (robot.model, robot.data)
    pin.computeCentroidalMomentum(m, d, np.asarray(q, float), np.asarray(v, float))
    return float(AXIS * d.hg.angular[1])


@dataclass(frozen=True, kw_only=True)
class TorsoLoad:
    """The held torso's external torque and the body's angular momentum over one planned step.

    Attributes
    ----------
    t_stance, t_flight : ndarray, shape (n,)
        Sample times, s.
    h_com_stance, h_com_flight : ndarray, shape (n,)
        Whole-body angular momentum about the centre of mass, kg m^2/s (about -y).
    grf_moment : ndarray, shape (n_stance,)
        Moment of the ground reaction about the centre of mass in stance, N m.
    torque_stance, torque_flight : ndarray, shape (n,)
        Torque the world exerts on the held torso, N m (zero for a body that could run).
    touchdown_impulse : float
        Angular impulse the held torso takes at the planned touch-down, N m s:
        H_com after minus before minus the moment of the touch-down impulse.
    """

    t_stance: np.ndarray
    t_flight: np.ndarray
    h_com_stance: np.ndarray
    h_com_flight: np.ndarray
    grf_moment: np.ndarray
    torque_stance: np.ndarray
    torque_flight: np.ndarray
    touchdown_impulse: float

    @property
    def peak_stance(self) -> float:
        """Largest |torso torque| in stance, N m."""
        return float(np.max(np.abs(self.torque_stance)))

    @property
    def peak_flight(self) -> float:
        """Largest |torso torque| in flight, N m."""
        return float(np.max(np.abs(self.torque_flight)))

    @property
    def peak(self) -> float:
        """Largest |torso torque| over the step, N m."""
        return max(self.peak_stance, self.peak_flight)

    @property
    def impulse_stance(self) -> float:
        """Signed angular impulse int tau dt over stance, N m s (trapezoidal)."""
        return float(np.trapezoid(self.torque_stance, self.t_stance))

    @property
    def impulse_flight(self) -> float:
        """Signed angular impulse over flight, N m s: the flight's change of H_com."""
        return float(np.trapezoid(self.torque_flight, self.t_flight))

    @property
    def absolute_impulse(self) -> float:
        """int |tau| dt over the step, N m s (zero crossings located), plus |touch-down impulse|."""
        return float(
            absolute_work(self.t_stance, self.torque_stance)
            + absolute_work(self.t_flight, self.torque_flight)
            + abs(self.touchdown_impulse)
        )

    def to_dict(self) -> dict:
        """The headline numbers (no arrays), SI units, for the gait's JSON."""
        h = np.concatenate([self.h_com_stance, self.h_com_flight])
        return {
            "peak": self.peak,
            "peak_stance": self.peak_stance,
            "peak_flight": self.peak_flight,
            "impulse_stance": self.impulse_stance,
            "impulse_flight": self.impulse_flight,
            "touchdown_impulse": self.touchdown_impulse,
            "absolute_impulse": self.absolute_impulse,
            "h_com_touchdown": float(self.h_com_stance[0]),
            "h_com_takeoff": float(self.h_com_flight[0]),
            "h_com_before_touchdown": float(self.h_com_flight[-1]),
            "h_com_min": float(np.min(h)),
            "h_com_max": float(np.max(h)),
        }


def _phase(robot: Robot, tr: Trajectory, toe=None, force=None, model=None):
    com, h, dh = centroidal(robot, tr.q, tr.v, tr.a, model)
    moment = np.zeros(len(tr.t)) if force is None else _cross(toe[None, :] - com, force)
    return h, moment, dh - moment


def torso_load(robot: Robot, plan: Plan, dynamics: StepDynamics) -> TorsoLoad:
    """The held torso's torque along a plan (toe 1 at the origin in stance).

    Parameters
    ----------
    robot : Robot
    plan : Plan
    dynamics : StepDynamics
        Its inverse dynamics (the ground reaction in stance).

    With a free torso (``plan.pitch``) the same balance is read in the free model: the torque
    is then what its pitch does not balance (zero to round-off for a consistent plan).
    """
    model, toe_ids, phases = None, robot.toe_ids, (plan.stance, plan.flight)
    q_td, v_minus, q_plus, v_plus = plan.flight.q[-1], plan.v_minus, plan.q_plus, plan.v_plus
    if plan.pitch is not None:
        pp = plan.pitch
        model, toe_ids, phases = (pp.free.model, pp.free.data), pp.free.toe_ids, (pp.stance, pp.flight)
        q_td, v_minus, q_plus, v_plus = pp.flight.q[-1], pp.v_minus, pp.q_plus, pp.v_plus
    h_s, moment, tau_s = _phase(robot, phases[0], np.zeros(2), dynamics.grf, model)
    h_f, _, tau_f = _phase(robot, phases[1], model=model)
    # the touch-down: plan.q_plus is the next step's start (legs swapped, one step ahead); the
    # swapped legs carry the same masses, so H_com there is the next stance's first value
    h_minus = angular_momentum(robot, q_td, v_minus, model)
    h_plus = angular_momentum(robot, q_plus, v_plus, model)  # legs swapped: the same H_com
    m, d = model or (robot.model, robot.data)
    pin.framesForwardKinematics(m, d, q_td)
    toe = d.oMf[toe_ids[1]].translation[[0, 2]]  # the landing toe
    pin.centerOfMass(m, d, q_td)
    arm = toe - d.com[0][[0, 2]]
    impulse_moment = float(_cross(arm[None, :], np.asarray(plan.touchdown_impulse, float)[None, :])[0])
    return TorsoLoad(
        t_stance=plan.stance.t,
        t_flight=plan.flight.t,
        h_com_stance=h_s,
        h_com_flight=h_f,
        grf_moment=moment,
        torque_stance=tau_s,
        torque_flight=tau_f,
        touchdown_impulse=h_plus - h_minus - impulse_moment,
    )


def torso_reasons(
    rules: FeasibilityRules,
    load: TorsoLoad,
    max_torque: float = TORSO_TORQUE_TOL,
    max_impulse: float = TORSO_IMPULSE_TOL,
) -> list[str]:
    """Infeasibility reasons of a held torso under the strict rules (none under the paper's).

    A body that could run has no external torque on its torso: under ``rules.strict`` a peak
    |tau_torso| above ``max_torque`` (N m) or a touch-down angular impulse above
    ``max_impulse`` (N m s) is a reason. Returns [] when the rules are not strict.
    """
    if not rules.strict:
        return []
    reasons = []
    if load.peak > max_torque:
        phase = "flight" if load.peak_flight >= load.peak_stance else "stance"
        reasons.append(
            f"the held torso needs an external torque of up to {load.peak:.4g} N m (in {phase}, "
            f"flight angular impulse {load.impulse_flight:.4g} N m s) above {max_torque:g} N m: "
            "the body does not keep its angular momentum"
        )
    if abs(load.touchdown_impulse) > max_impulse:
        reasons.append(
            f"the held torso takes an angular impulse of {load.touchdown_impulse:.4g} N m s at the touch-down "
            f"(above {max_impulse:g} N m s)"
        )
    return reasons
