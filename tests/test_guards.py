"""Guards for outputs that mutation probes found unguarded (issue 15, "Tests, while there").

Each test checks a reported number against physics or an independent route (Pinocchio's own
kinematics, Newton's law for the whole body), so that swapping two fields or reading the wrong
frame fails here.
"""

import math

import numpy as np
import pinocchio as pin
import pytest

from biped_hill.errors import ParameterError
from biped_hill.feasibility import moment_arm_fails, moment_arm_matrix_fails
from biped_hill.gait import muscle_layer, plan_gait
from biped_hill.muscle import muscle_geometry
from biped_hill.params import GaitParams, Geometry, Sampling

from conftest import assert_close

SMALL = Sampling(samples=60)


def plan_reasons(t, arms, t_stance, grf_z):
    """The long reasons of the verdict of per-muscle moment arms ``arms`` (n, 4) over the step (each
    muscle on a joint of its own) and a stance vertical ground reaction, every other rule passing."""
    from biped_hill.feasibility import reasons, verdict
    from biped_hill.params import FeasibilityRules

    n, m = arms.shape
    v = verdict(
        t=t,
        moment_arms=np.eye(m)[None] * arms[:, :, None],
        sharing_ok=np.ones(n, dtype=bool),
        sharing_rule="exact",
        t_stance=t_stance,
        grf_z=grf_z,
        x_b0=np.full(m, 0.1),
        x_m0=np.full(m, 0.3),
        x_a0=np.full(m, 0.2),
        check_slack=False,
        plan_reasons=[],
        rules=FeasibilityRules(),
        strain=np.zeros((n, m)),
        results=(),
    )
    return reasons(v, tuple(range(1, m + 1)), ("hip_1", "knee_1", "hip_2", "knee_2")[:m])


def _newton_grf(robot, traj, i):
    """The ground reaction at stance sample i from Newton's law for the whole body:
    with one contact, GRF = M (a_com + g e_z) (Pinocchio's COM acceleration), (x, z) in N."""
    m, d = robot.model, robot.data
    pin.centerOfMass(m, d, traj.q[i], traj.v[i], traj.a[i])
    return robot.mass * (d.acom[0][[0, 2]] + np.array([0.0, 9.81]))


# ---------------------------------------------------------------------------- take-off / touch-down GRF
def test_touchdown_and_takeoff_grf_are_newtons_law_at_the_first_and_last_stance_sample(robot, result):
    s, stance = result.summary, result.plan.stance
    touchdown, takeoff = _newton_grf(robot, stance, 0), _newton_grf(robot, stance, -1)
    # the two ends differ by far more than the tolerance, so a swap cannot pass
    assert np.max(np.abs(takeoff - touchdown)) > 10.0
    assert_close(s.touchdown_grf, touchdown, 1e-8 * robot.mass * 9.81, "touch-down GRF (x, z) vs M (a_com + g)")
    assert_close(s.takeoff_grf, takeoff, 1e-8 * robot.mass * 9.81, "take-off GRF (x, z) vs M (a_com + g)")


def test_com_anchored_plan_touches_down_without_a_ground_reaction(robot):
    """The COM follows the template, which starts with acceleration (0, -g): zero leg force."""
    r = muscle_layer(
        robot=robot, planned=plan_gait(robot=robot, gait=GaitParams(anchor="com"), sampling=SMALL), sampling=SMALL
    )
    assert_close(r.summary.touchdown_grf, 0.0, 1e-9 * robot.mass * 9.81, "COM-anchored touch-down GRF")
    assert_close(r.summary.takeoff_grf, _newton_grf(robot, r.plan.stance, -1), 1e-6, "COM-anchored take-off GRF")


# ---------------------------------------------------------------------------- toe heights from the frames
def _frame_heights(robot, q, frame):
    m, d, fid = robot.model, robot.data, robot.model.getFrameId(frame)
    heights = []
    for qi in q:
        pin.framesForwardKinematics(m, d, qi)
        heights.append(d.oMf[fid].translation[2])
    return np.array(heights)


def test_flight_toe_heights_are_those_of_the_right_pinocchio_frames(robot, result):
    plan, res = result.plan, result.plan.residuals
    toe1 = _frame_heights(robot, plan.flight.q, "toe_1")
    toe2 = _frame_heights(robot, np.concatenate([plan.stance.q, plan.flight.q]), "toe_2")
    # leg 1's toe rises from the ground at take-off while leg 2's dips below it before
    # touch-down: reading the wrong toe changes the minimum by millimetres
    assert abs(toe1.min() - toe2[len(plan.stance.t) :].min()) > 1e-3
    assert_close(res.flight_toe1_heights, toe1, 1e-12, "leg 1's toe height in flight", plan.flight.t)
    assert_close(res.swing_toe_heights, toe2, 1e-12, "leg 2's toe height over the step")
    s = result.summary
    assert s.min_flight_toe1_height == pytest.approx(toe1.min(), abs=1e-12)
    assert s.min_swing_toe_height == pytest.approx(toe2.min(), abs=1e-12)
    assert s.min_stance_swing_toe_height == pytest.approx(toe2[: len(plan.stance.t)].min(), abs=1e-12)
    k = int(np.argmin(toe2))
    assert s.min_swing_toe_height_time == np.concatenate([plan.stance.t, plan.flight.t])[k]


# ---------------------------------------------------------------------------- phase boundaries
def test_flight_starts_at_take_off_and_its_com_is_ballistic_in_the_time_since(robot, result):
    """Times run from the start of the step (MODEL.md section 5); the state is continuous at
    take-off; Pinocchio's COM follows c0 + v0 (t - t_s) - g (t - t_s)^2 / 2 through the flight."""
    st, fl, tpl = result.plan.stance, result.plan.flight, result.template
    assert st.t[0] == 0.0 and st.t[-1] == pytest.approx(tpl.t_stance, rel=1e-14)
    assert fl.t[0] == pytest.approx(tpl.t_stance, rel=1e-14)
    assert fl.t[-1] == pytest.approx(tpl.t_stance + tpl.t_flight, rel=1e-14)
    assert_close(fl.q[0], st.q[-1], 1e-12, "configuration at take-off (flight vs stance)")
    assert_close(fl.v[0], st.v[-1], 1e-10, "velocity at take-off (flight vs stance)")
    m, d = robot.model, robot.data
    pin.centerOfMass(m, d, fl.q[0], fl.v[0])
    c0, v0 = d.com[0][[0, 2]].copy(), d.vcom[0][[0, 2]].copy()
    for i in range(0, len(fl.t), 40):
        s = fl.t[i] - tpl.t_stance
        pin.centerOfMass(m, d, fl.q[i], fl.v[i])
        expected = c0 + v0 * s + np.array([0.0, -0.5 * 9.81 * s * s])
        assert_close(d.com[0][[0, 2]], expected, 1e-10, f"ballistic COM at flight sample {i} (t = {fl.t[i]:.4f} s)")


# ---------------------------------------------------------------------------- zero moment arm
@pytest.fixture(scope="module")
def aligned(robot):
    """The default plan and a knee extension that lies along the swing shin through stance:
    theta_ex_knee = 180 deg - theta_knee (delta_k equals theta_knee exactly in floating point)."""
    gait = GaitParams()
    geometry = Geometry(0.15, math.pi - gait.theta_knee, math.radians(155.0))
    assert geometry.delta_k == gait.theta_knee
    return plan_gait(robot=robot, gait=gait, sampling=SMALL), geometry


def test_extension_along_the_swing_shin_has_zero_moment_arm_by_pinocchio_geometry(robot, aligned):
    planned, geometry = aligned
    stance = planned.plan.stance
    m, d = robot.model, robot.data
    knee, toe = m.getJointId("knee_2"), m.getFrameId("toe_2")
    for qi in stance.q[[0, len(stance.t) // 2, -1]]:
        pin.framesForwardKinematics(m, d, qi)
        k, s = d.oMi[knee].translation[[0, 2]], d.oMf[toe].translation[[0, 2]]
        phi = qi[4] - geometry.delta_k  # direction of K->P: the thigh's distal axis turned back by delta_k
        tip = k + geometry.l_ex * np.array([math.sin(phi), -math.cos(phi)])
        # P on the line knee -> toe: the muscle P-S runs along the shin, through the joint
        u, w = tip - k, s - k
        assert abs(u[0] * w[1] - u[1] * w[0]) < 1e-12
    _, arm, _ = muscle_geometry(robot, geometry, stance.q)
    # zero to rounding through stance (the path route's last bits: ~1e-16 m/rad, either sign)
    assert np.max(np.abs(arm[:, 3])) < 1e-12 * geometry.l_ex, "muscle 4 has no moment arm through stance"


def test_a_vanishing_moment_arm_that_never_changes_sign_makes_the_gait_infeasible(robot, aligned):
    """MODEL.md section 5: infeasible when a moment arm changes sign *or is zero* on the step."""
    planned, geometry = aligned
    plan = planned.plan
    q = np.concatenate([plan.stance.q, plan.flight.q])
    t = np.concatenate([plan.stance.t, plan.flight.t])
    _, arms, _ = muscle_geometry(robot, geometry, q)
    # the stance arms are zero to rounding; rounded to exact zeros, only the zero clause rejects them
    arms = np.where(np.abs(arms) < 1e-12 * geometry.l_ex, 0.0, arms)
    assert np.all(arms[:, 3] <= 0.0) and np.any(arms[:, 3] < 0.0), "no sign change: only the zero clause rejects"
    assert moment_arm_fails(arms)[3]
    assert moment_arm_matrix_fails(arms[:, :, None])[3, 0]
    reasons = plan_reasons(t, arms, plan.stance.t, planned.dynamics.grf[:, 1])
    assert any(r.startswith("muscle 4: moment arm") and "|dx_m/dq| = 0 m/rad" in r for r in reasons), reasons
    # the muscle layer refuses the geometry outright (the tension there would be unbounded)
    with pytest.raises(ParameterError, match="theta_ex_knee = 96 deg.*muscle 4 exactly along its link"):
        muscle_layer(robot=robot, planned=planned, geometry=geometry, sampling=SMALL)


def test_moment_arm_rule_on_hand_made_arms():
    arms = np.ones((5, 4))
    arms[:, 1] = -1.0
    assert not moment_arm_fails(arms).any()
    assert not moment_arm_matrix_fails(arms[:, :, None]).any()
    arms[2, 0] = 0.0  # a zero without a sign change
    arms[3, 2] = -1e-300  # a sign change without a zero
    assert moment_arm_fails(arms).tolist() == [True, False, True, False]
    assert moment_arm_matrix_fails(arms[:, :, None])[:, 0].tolist() == [True, False, True, False]
    # a muscle that does not span a joint (zero arm throughout) is not failed by the matrix rule
    assert not moment_arm_matrix_fails(np.zeros((5, 1, 1))).any()
