"""Speed as an input: at_speed solves the touch-down speed for an average forward speed.

The oracle is the multibody plan itself: the hip's x advance over one step (q_plus - q at
touch-down) divided by the step's duration (the flight's last time sample), which never
reads the template's step_length or its timing formulas.
"""

from __future__ import annotations

import math

import pytest

from biped_hill.errors import ParameterError
from biped_hill.model import IX
from biped_hill.params import GaitParams, TemplateParams
from biped_hill.plan import plan_step
from biped_hill.speed import at_speed, gait_timing, leg_length, mean_speed, speed_range
from biped_hill.template import solve_template


def planned_speed(robot, gait):
    plan = plan_step(robot, gait)
    return (plan.q_plus[IX] - plan.stance.q[0, IX]) / plan.flight.t[-1]


@pytest.mark.parametrize(
    "gait",
    [GaitParams(), GaitParams(anchor="com"), GaitParams(anchor="com", leg_reference="hip")],
    ids=["hip", "com", "com-hip-leg"],
)
@pytest.mark.parametrize("speed", [2.0, 3.5, 5.0])
def test_the_planned_step_runs_at_the_asked_speed(robot, gait, speed):
    solved = at_speed(speed, robot=robot, params=gait)
    got = planned_speed(robot, solved)
    assert got == pytest.approx(speed, rel=1e-10), f"planned speed {got} m/s for {speed} m/s"
    # every other field is kept
    assert solved.template.r0 == gait.template.r0 and solved.template.zd0 == gait.template.zd0
    kept = ("anchor", "theta_knee", "leg_reference", "clearance")
    assert [getattr(solved, k) for k in kept] == [getattr(gait, k) for k in kept]


def test_the_default_speed_gives_back_the_default_touch_down_speed(robot):
    v = mean_speed(solve_template(TemplateParams(), robot.mass))
    assert at_speed(v, robot=robot).template.xd0 == pytest.approx(3.0, rel=1e-9)


def test_speed_rises_with_the_touch_down_speed(robot):
    speeds = [mean_speed(solve_template(TemplateParams(xd0=x), robot.mass)) for x in (1.5, 2, 3, 5, 8, 20)]
    assert all(b > a for a, b in zip(speeds, speeds[1:], strict=False)), speeds


def test_an_unreachable_speed_is_refused_with_the_reachable_range(robot):
    low, high = speed_range(robot)
    assert 0 < low < 1.5 and high > 50
    with pytest.raises(ParameterError, match=r"^speed = 200\.0: unreachable .* reachable [0-9.]+ to [0-9.]+ m/s"):
        at_speed(200.0, robot=robot)
    for bad in (0.0, -1.0, math.nan, "3"):
        with pytest.raises(ParameterError, match="^speed = "):
            at_speed(bad, robot=robot)
    # inside the range, both ends are reached
    assert planned_speed(robot, at_speed(0.5 * (low + 1.5), robot=robot)) == pytest.approx(0.5 * (low + 1.5), rel=1e-8)


def test_gait_timing_at_the_defaults(robot):
    template = solve_template(TemplateParams(), robot.mass)
    timing = gait_timing(template, leg_length(robot))
    t_step = template.t_stance + 2 * 0.5 / 9.81  # flight time 2 |zd0| / g
    assert timing.step_time == pytest.approx(t_step, rel=1e-14)
    assert timing.speed == pytest.approx(planned_speed(robot, GaitParams()), rel=1e-12)
    assert timing.froude == pytest.approx(timing.speed**2 / (9.81 * 1.0), rel=1e-14)  # legs of 0.5 + 0.5 m
    assert timing.duty_factor == pytest.approx(template.t_stance / (2 * t_step), rel=1e-14)
    assert 0 < timing.duty_factor < 0.5  # running: a flight phase
    assert timing.step_frequency * timing.step_time == pytest.approx(1.0, rel=1e-15)
    assert set(timing.to_dict()) >= {"speed", "froude", "duty_factor", "step_frequency", "flight_time"}
