"""The stance posture (biped_hill.posture) and GaitParams(leg_reference="hip") (biped_hill.stance)."""

import math

import numpy as np
import pytest

from biped_hill import GaitParams
from biped_hill.errors import ParameterError
from biped_hill.gait import plan_gait
from biped_hill.model import KNEE1
from biped_hill.params import FeasibilityRules
from biped_hill.posture import MAX_STANCE_KNEE_FLEXION, posture, posture_reasons
from biped_hill.stance import template_params
from tests.conftest import assert_close


def test_touchdown_flexion_is_the_two_link_closed_form(robot):
    """With the hip on the template the touch-down leg is r0 long: beta = 2 arccos(r0 / 2 l)."""
    plan = plan_gait(robot=robot, gait=GaitParams()).plan
    p = posture(plan)
    r0, l = plan.params.template.r0, robot.link_length
    assert_close(p.touchdown_knee_flexion, 2 * math.acos(r0 / (2 * l)), 1e-12, "touch-down stance-knee flexion")
    assert_close(p.touchdown_hip_height, plan.params.template.z0, 1e-12, "touch-down hip height")
    assert p.max_knee_flexion == np.max(plan.stance.q[:, KNEE1]) >= p.touchdown_knee_flexion
    assert round(math.degrees(p.touchdown_knee_flexion)) == 69 and round(math.degrees(p.max_knee_flexion)) == 86


@pytest.mark.parametrize("clearance", [None, 0.02])
def test_hip_leg_reference_puts_the_com_anchored_hip_where_the_hip_anchor_has_it(robot, clearance):
    hip = posture(plan_gait(robot=robot, gait=GaitParams(clearance=clearance)).plan)
    com = posture(plan_gait(robot=robot, gait=GaitParams(anchor="com", clearance=clearance)).plan)
    upright = plan_gait(robot=robot, gait=GaitParams(anchor="com", clearance=clearance, leg_reference="hip")).plan
    up = posture(upright)
    assert round(math.degrees(com.touchdown_knee_flexion)) == 97 and round(math.degrees(com.max_knee_flexion)) >= 113
    assert_close(up.touchdown_knee_flexion, hip.touchdown_knee_flexion, 1e-9, "touch-down flexion, leg_reference hip")
    assert_close(up.touchdown_hip_height, hip.touchdown_hip_height, 1e-9, "touch-down hip height, leg_reference hip")
    assert abs(up.max_knee_flexion - hip.max_knee_flexion) < math.radians(1.0)
    # the COM is still on the template: exactly periodic, impact-free
    assert_close(upright.residuals.touchdown_hip_error, 0.0, 1e-12, "touch-down hip error, leg_reference hip")
    assert upright.template.params == template_params(robot, upright.params) != upright.params.template


def test_leg_reference_keeps_the_other_plans(robot):
    for gait in (GaitParams(), GaitParams(anchor="com")):
        assert template_params(robot, gait) is gait.template
    a = plan_gait(robot=robot, gait=GaitParams(leg_reference="hip")).plan
    b = plan_gait(robot=robot, gait=GaitParams()).plan
    assert np.array_equal(a.stance.q, b.stance.q) and np.array_equal(a.flight.q, b.flight.q)
    with pytest.raises(ParameterError, match="leg_reference"):
        GaitParams(leg_reference="toe")


def test_posture_reasons(robot):
    p = posture(plan_gait(robot=robot, gait=GaitParams()).plan)
    assert posture_reasons(FeasibilityRules(), p) == []
    (reason,) = posture_reasons(FeasibilityRules(strict=True), p)
    assert "86.5 deg" in reason and "69.2 deg" in reason and "60 deg" in reason
    assert posture_reasons(FeasibilityRules(strict=True), p, max_flexion=math.radians(90.0)) == []
    assert math.degrees(MAX_STANCE_KNEE_FLEXION) == pytest.approx(60.0)


def test_gait_json_reports_torso_and_posture(capsys):
    import json

    from biped_hill.cli import main

    assert main(["gait", "--json", "--samples", "60", "--anchor", "com", "--leg-reference", "hip"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["posture"]["leg_reference"] == "hip"
    assert round(out["posture"]["stance_knee_flexion_touchdown_deg"], 1) == 69.2
    assert out["torso"]["peak"] >= out["torso"]["peak_flight"] > 0.0


def test_a_template_of_the_given_params_is_re_solved_for_the_hip_reference(robot):
    from biped_hill.plan import plan_step
    from biped_hill.template import solve_template

    gait = GaitParams(anchor="com", leg_reference="hip")
    given = solve_template(gait.template, robot.mass)  # as the sweep and the evaluator pass it
    a, b = plan_step(robot, gait, template=given), plan_step(robot, gait)
    assert a.template.params == b.template.params != gait.template
    assert np.array_equal(a.stance.q, b.stance.q)
    other = solve_template(replace_r0(gait.template), robot.mass)
    with pytest.raises(ParameterError, match="template"):
        plan_step(robot, gait, template=other)


def replace_r0(template):
    from dataclasses import replace

    return replace(template, r0=0.9)
