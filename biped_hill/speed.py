"""Running speed as an input: the touch-down speed that gives an average forward speed.

The template fixes a step's timing: stance ``t_stance``, flight ``t_flight = 2 |zd0| / g`` and
step length ``L = 2 |x0| + xd0 t_flight``. The average forward speed is ``L / (t_stance +
t_flight)``. With the touch-down leg (r0, theta0) and the vertical touch-down speed zd0 fixed,
it rises monotonically with the horizontal touch-down speed xd0, which :func:`at_speed` solves
for on the template alone (no multibody plan is needed): secant steps from a model of the stance
time (about four templates), else Brent's method on a bracket.

:func:`gait_timing` gives the numbers a locomotion researcher compares gaits by: speed, Froude
number ``v^2 / (g l)`` with ``l`` the leg length (thigh + shank), duty factor (one foot's
stance time over the stride time, ``t_stance / (2 (t_stance + t_flight))``), step frequency
and flight time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .checks import check_range
from .errors import ParameterError, PlanError
from .model import Robot
from .params import GaitParams, Sampling
from .stance import template_params
from .template import Template, solve_template

#: The touch-down speeds searched, m/s: TemplateParams' own range of xd0.
XD0_RANGE = (0.01, 100.0)


@dataclass(frozen=True, kw_only=True)
class GaitTiming:
    """A step's timing and the speed measures derived from it.

    Attributes
    ----------
    speed : float
        Average forward speed, step length over step time, m/s.
    froude : float
        Froude number v^2 / (g l), l the leg length (thigh + shank), dimensionless.
    duty_factor : float
        One foot's stance time over the stride (two steps) time, dimensionless (< 0.5 when running).
    step_frequency : float
        Steps per second, Hz (1 / step time).
    stance_time, flight_time, step_time : float
        s.
    step_length : float
        m.
    leg_length : float
        The l of the Froude number, m.
    """

    speed: float
    froude: float
    duty_factor: float
    step_frequency: float
    stance_time: float
    flight_time: float
    step_time: float
    step_length: float
    leg_length: float

    def to_dict(self) -> dict:
        """Every field by name (floats)."""
        return {name: float(getattr(self, name)) for name in self.__dataclass_fields__}


def mean_speed(template: Template) -> float:
    """Average forward speed of a solved template's step, L / (t_stance + t_flight), m/s."""
    return template.step_length / (template.t_stance + template.t_flight)


def gait_timing(template: Template, leg_length: float) -> GaitTiming:
    """The step's :class:`GaitTiming` for a solved template and the robot's leg length (m)."""
    t_step = template.t_stance + template.t_flight
    v = mean_speed(template)
    return GaitTiming(
        speed=v,
        froude=v * v / (template.params.g * leg_length),
        duty_factor=template.t_stance / (2.0 * t_step),
        step_frequency=1.0 / t_step,
        stance_time=template.t_stance,
        flight_time=template.t_flight,
        step_time=t_step,
        step_length=template.step_length,
        leg_length=float(leg_length),
    )


def leg_length(robot: Robot) -> float:
    """The robot's leg length, thigh + shank, m."""
    return 2.0 * robot.link_length


class _SpeedOf:
    """Average speed as a function of xd0, the other template fields fixed (None: no template)."""

    def __init__(self, robot: Robot, params: GaitParams, sampling: Sampling):
        self.robot, self.params, self.rtol = robot, params, sampling.ode_rtol

    def gait(self, xd0: float) -> GaitParams:
        return replace(self.params, template=replace(self.params.template, xd0=float(xd0)))

    def solve(self, xd0: float) -> Template | None:
        try:
            return solve_template(template_params(self.robot, self.gait(xd0)), self.robot.mass, self.rtol)
        except PlanError:
            return None

    def __call__(self, xd0: float) -> float | None:
        template = self.solve(xd0)
        return None if template is None else mean_speed(template)


def speed_range(robot: Robot | None = None, params: GaitParams | None = None, sampling: Sampling | None = None):
    """The average speeds reachable by varying xd0 continuously from ``params``' own, m/s.

    Returns ``(low, high)``: the speeds at the ends of the interval of plannable xd0 that
    holds the given one (below it the hip path reaches the ground in stance; the low end is
    found by bisection on plannability to 1e-9 relative), or None when the given xd0 plans no
    template.
    """
    robot, params, sampling = _defaults(robot, params, sampling)
    speed = _SpeedOf(robot, params, sampling)
    lo_bound, hi_bound = XD0_RANGE
    x = params.template.xd0
    if speed(x) is None:
        return None
    good = x
    while good > lo_bound:
        below = max(lo_bound, good / 1.5)
        if speed(below) is None:
            good = _lowest_plannable(speed, below, good, rtol=1e-9)
            break
        good = below
    high = hi_bound
    while speed(high) is None:  # the plannable interval ends below xd0's upper bound
        high = 0.5 * (x + high)
    return speed(good), speed(high)


def at_speed(
    speed: float, robot: Robot | None = None, params: GaitParams | None = None, sampling: Sampling | None = None
) -> GaitParams:
    """``params`` with the touch-down speed xd0 that gives an average forward speed ``speed``.

    Parameters
    ----------
    speed : float
        Average forward speed (step length over step time), m/s.
    robot : Robot, optional
        The shipped model by default (its mass and, with anchor "com" and leg_reference
        "hip", its configuration shape the template).
    params : GaitParams, optional
        Every other template field (r0, theta0, zd0, g) and planning choice is kept.
    sampling : Sampling, optional
        Its ``ode_rtol`` is the template's integration tolerance (the plan's).

    Returns
    -------
    GaitParams
        Whose template's average speed equals ``speed`` to about 1e-12 relative.

    Raises
    ------
    ParameterError
        ``speed`` is not a positive number, or is outside the reachable range (which the
        message gives).
    """
    speed = check_range("speed", speed, 0.0, None, unit="m/s")
    robot, params, sampling = _defaults(robot, params, sampling)
    of = _SpeedOf(robot, params, sampling)
    lo_bound, hi_bound = XD0_RANGE
    x = params.template.xd0
    first = of.solve(x)
    if first is not None:  # the fast route: a model of the stance time, then secant steps
        xd0 = _secant(of, first, speed)
        if xd0 is not None:
            return of.gait(xd0)
    v = None if first is None else mean_speed(first)
    if v is None:  # below the plannable interval of xd0 (the hip path reaches the ground)
        x = _lowest_plannable(of, x, hi_bound, rtol=1e-6)
        v = None if x is None else of(x)
        if v is None:
            _unreachable(speed, robot, params, sampling)
    # bracket outwards from the given xd0 (the speed rises with xd0): a few templates at most
    a, va, b, vb = x, v, x, v
    while va > speed:
        if a <= lo_bound:
            _unreachable(speed, robot, params, sampling)
        b, vb = a, va
        a = max(lo_bound, a / 1.5)
        va = of(a)
        if va is None:  # the plannable interval ends between a and b: bisect for a slower plan
            bad, a, va = a, b, vb
            while va > speed and a - bad > 1e-9 * a:
                mid = 0.5 * (bad + a)
                vm = of(mid)
                bad, a, va = (mid, a, va) if vm is None else (bad, mid, vm)
            if va > speed:
                _unreachable(speed, robot, params, sampling)
    while vb < speed:
        if b >= hi_bound:
            _unreachable(speed, robot, params, sampling)
        a, va = b, vb
        b = min(hi_bound, b * 1.5)
        vb = of(b)
        if vb is None:
            raise PlanError(f"template: no plan at xd0 = {b:.6g} m/s above a plannable {a:.6g} m/s")
    if va == speed:
        return of.gait(a)
    if vb == speed:
        return of.gait(b)
    from scipy.optimize import brentq

    xd0 = brentq(lambda x: _value(of, x) - speed, a, b, xtol=1e-14, rtol=4 * math.ulp(1.0), maxiter=200)
    return of.gait(xd0)


#: The secant route's stopping tolerance on the speed (relative): the template's own error (its ODE at
#: rtol 1e-12) is below it, and Brent's bracketed search takes over when the route does not reach it.
SECANT_RTOL = 2e-13
SECANT_STEPS = 8


def _predicted_xd0(template: Template, speed: float) -> float:
    """The xd0 that gives ``speed`` if the stance time scaled as 1 / xd0 from ``template``'s (the
    step length's flight part is exact): the root of t_f x^2 + (2 |x0| - V t_f) x - V t_s xd0 = 0."""
    tp = template.params
    t_f, c, reach = template.t_flight, template.t_stance * tp.xd0, 2.0 * abs(tp.x0)
    if t_f == 0.0:
        return speed * c / reach
    b = reach - speed * t_f
    return (-b + math.sqrt(b * b + 4.0 * t_f * speed * c)) / (2.0 * t_f)


def _secant(of: _SpeedOf, first: Template, speed: float) -> float | None:
    """xd0 of ``speed`` by secant steps from ``first``'s xd0 and the model's prediction, to
    SECANT_RTOL; None when a step leaves the plannable xd0 or the steps do not converge (the
    caller then brackets and runs Brent's method)."""
    lo, hi = XD0_RANGE
    x_a, v_a = first.params.xd0, mean_speed(first)
    if abs(v_a - speed) <= SECANT_RTOL * speed:
        return x_a
    x_b = _predicted_xd0(first, speed)
    for _ in range(SECANT_STEPS):
        if not (lo <= x_b <= hi) or x_b == x_a:
            return None
        v_b = of(x_b)
        if v_b is None:
            return None
        if abs(v_b - speed) <= SECANT_RTOL * speed:
            return x_b
        if v_b == v_a:
            return None
        x_a, v_a, x_b = x_b, v_b, x_b + (speed - v_b) * (x_b - x_a) / (v_b - v_a)
    return None


def _lowest_plannable(of: _SpeedOf, bad: float, good: float, rtol: float = 1e-6) -> float | None:
    """The lowest xd0 in (bad, good] that plans, to ``rtol`` relative, for ``bad`` that does not
    (None if ``good`` does not plan either)."""
    if of(good) is None:
        return None
    while good - bad > rtol * good:
        mid = 0.5 * (bad + good)
        bad, good = (mid, good) if of(mid) is None else (bad, mid)
    return good


def _value(of: _SpeedOf, xd0: float) -> float:
    v = of(xd0)
    if v is None:  # inside a bracket whose ends both plan: the template's domain is an interval
        raise PlanError(f"template: no plan at xd0 = {xd0:.6g} m/s inside a plannable bracket")
    return v


def _unreachable(speed, robot, params, sampling):
    tp = params.template
    where = (
        f"xd0 from {tp.xd0:.4g} m/s, r0 = {tp.r0:.4g} m, theta0 = {math.degrees(tp.theta0):.4g} deg, "
        f"zd0 = {tp.zd0:.4g} m/s"
    )
    reach = speed_range(robot, params, sampling)
    if reach is None:
        raise ParameterError("speed", speed, f"the template does not plan with {where}")
    raise ParameterError(
        "speed", speed, f"unreachable with {where}: reachable {reach[0]:.4g} to {reach[1]:.4g} m/s (by xd0)"
    )


def _defaults(robot, params, sampling):
    if robot is None:
        from .model import load_robot

        robot = load_robot()
    return robot, params or GaitParams(), sampling or Sampling()
