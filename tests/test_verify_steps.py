"""Several open-loop steps and the step-to-step return map (biped_hill.verify.steps)."""

import numpy as np
import pinocchio as pin
import pytest

from biped_hill import GaitParams, run_gait
from biped_hill.contact import LWA
from biped_hill.errors import ParameterError
from biped_hill.verify import (
    return_map,
    simulate_step,
    simulate_steps,
    verify_gait,
    verify_level,
)
from biped_hill.verify.steps import full_state, planned_start, reduced_state
from tests.conftest import assert_close


@pytest.fixture(scope="module")
def com_result(robot):
    return run_gait(GaitParams(anchor="com"), robot=robot)


@pytest.fixture(scope="module")
def hip_map(robot, result):
    return return_map(robot, result)


def test_reduced_coordinates_pin_the_toe_at_rest(robot, result):
    rng = np.random.default_rng(3)
    for x in [planned_start(result)] + [planned_start(result) + 0.1 * rng.standard_normal(8) for _ in range(3)]:
        y = full_state(robot, x)
        assert_close(reduced_state(y), x, 0.0, "reduced(full(x))")
        pin.framesForwardKinematics(robot.model, robot.data, y[:6])
        assert_close(robot.data.oMf[robot.toe_ids[0]].translation[[0, 2]], 0.0, 1e-15, "stance toe position")
        jac = pin.computeFrameJacobian(robot.model, robot.data, y[:6], robot.toe_ids[0], LWA)[[0, 2], :]
        assert_close(jac @ y[6:12], 0.0, 1e-14, "stance toe velocity")
    s = result.plan.stance
    assert_close(full_state(robot, planned_start(result)), np.concatenate([s.q[0], s.v[0]]), 1e-12, "plan's start")


def test_first_step_is_the_one_step_verification(robot, result):
    lv = verify_level(robot, result, "muscle-end")
    step = simulate_step(robot, result, planned_start(result))
    assert_close(step.touchdown_time, lv.touchdown_time, 1e-9, "touch-down time, steps vs verify_level")
    run = simulate_steps(robot, result, 1)
    assert_close(step.foothold - run.planned_foothold, lv.touchdown_toe_error, 1e-8, "foothold error")
    assert_close(run.foothold_errors()[0], np.linalg.norm(lv.touchdown_toe_error), 1e-8, "foothold error norm")


def test_the_exactly_periodic_plan_repeats(robot, com_result):
    """The COM anchor's plan is exactly periodic: simulated, it reproduces itself step after step."""
    run = simulate_steps(robot, com_result, 4)
    assert run.repeats and run.steps_on_plan == 4 and len(run.steps) == 4
    assert_close(run.time_errors(), 0.0, 1e-9, "touch-down time error per step")
    assert_close(run.foothold_errors(), 0.0, 1e-5, "foothold error per step")
    assert_close(run.deviations(planned_start(com_result)), 0.0, 1e-6, "|x_k - x*| per step")
    # the return map has no derivative at its tangential touch-down: no verdict is claimed
    rmap = return_map(robot, com_result)
    assert rmap.periodic and rmap.stable is None and rmap.verdict.startswith("undefined")


def test_perturbations_grow_and_shrink_as_the_multipliers_say(robot, result, hip_map):
    """Along an eigenvector of the Jacobian, the deviation after one step is the multiplier times the
    perturbation (the hip plan's touch-down is a transversal crossing, so the map is smooth)."""
    values, vectors = np.linalg.eig(hip_map.jacobian)
    x0, base = planned_start(result), hip_map.image
    real = np.nonzero(np.abs(values.imag) < 1e-12)[0]
    grow, shrink = real[np.argmax(np.abs(values[real]))], real[np.argsort(np.abs(values[real]))[-2]]
    assert abs(values[grow]) > 1.0 > abs(values[shrink]) > 0.1
    for k in (grow, shrink):
        direction = vectors[:, k].real
        delta = 1e-5
        after = simulate_step(robot, result, x0 + delta * direction).end - base
        assert_close(after / delta, values[k].real * direction, 0.02 * abs(values[k]), f"deviation along mode {k}")
    assert not hip_map.stable and hip_map.spectral_radius == pytest.approx(5.84, abs=0.01)
    assert not hip_map.periodic and "does not repeat" in hip_map.verdict


def test_verification_separates_what_it_checked(robot, result, com_result):
    hip = verify_gait(robot=robot, result=result, levels=("muscle-end",), steps=2)
    assert hip.passed and hip.tracks_plan and not hip.lands_on_plan
    d = hip.to_dict()
    assert d["repeats"]["repeats"] is False and d["return_map"]["stable"] is False
    assert d["levels"]["muscle-end"]["lands_on_plan"] is False and d["levels"]["muscle-end"]["tracks_plan"]
    com = verify_gait(robot=robot, result=com_result, levels=("muscle-end",))
    assert com.lands_on_plan and "repeats" not in com.to_dict()
    with pytest.raises(ParameterError, match="steps"):
        verify_gait(robot=robot, result=result, levels=("muscle-end",), steps=0)


def test_verify_steps_on_the_command_line(capsys):
    import json

    from biped_hill.cli import main

    args = ["verify", "--json", "--level", "muscle-end", "--samples", "60", "--anchor", "com", "--steps", "2"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["repeats"]["repeats"] is True and out["lands_on_plan"] is True
    assert out["return_map"]["stable"] is None and out["return_map"]["verdict"].startswith("undefined")
    assert main(["verify", "--level", "muscle-end", "--samples", "60", "--steps", "1"]) == 0
    text = capsys.readouterr().out
    assert "tracks the plan until contact: yes" in text and "lands on the plan (1 ms, 5 mm)          no" in text
    assert "return map: unstable linearization" in text
