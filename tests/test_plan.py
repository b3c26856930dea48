"""The multibody plan: analytic derivatives, stance constraints, flight boundary conditions."""

import math

import numpy as np
import pinocchio as pin
import pytest

from biped_hill import jets
from biped_hill.contact import com_state, impact_map
from biped_hill.errors import ParameterError
from biped_hill.model import BASE, JOINTS, com_jet, frame_jet
from biped_hill.params import GaitParams, Sampling, TemplateParams
from biped_hill.plan import plan_step, swap_legs

from conftest import assert_close


@pytest.fixture(scope="module", params=[84.0, 30.0], ids=["knee84", "knee30"])
def plan(request, robot):
    return plan_step(robot, GaitParams.from_degrees(request.param), Sampling(samples=401))


def _fd_check(traj, what):
    """v, a, j of a phase against central differences of q, v, a (interior samples)."""
    h = traj.t[1] - traj.t[0]
    for name, lower, upper, tol in (
        ("v", traj.q, traj.v, 2e-4),
        ("a", traj.v, traj.a, 2e-3),
        ("j", traj.a, traj.j, 5e-2),
    ):
        fd = (lower[2:] - lower[:-2]) / (2 * h)
        scale = max(1.0, np.max(np.abs(upper)))
        assert_close(upper[1:-1] / scale, fd / scale, tol, f"{what} {name} vs central difference", traj.t[1:-1])


def test_stance_derivatives_agree_with_finite_differences(plan):
    _fd_check(plan.stance, "stance")


def test_flight_derivatives_agree_with_finite_differences(plan):
    _fd_check(plan.flight, "flight")


def test_stance_follows_template_and_pins_toe(robot, plan):
    s = plan.stance
    x, z = plan.template.stance_state(s.t)
    assert_close(s.q[:, 0], x.value, 1e-14, "hip x on the template path", s.t)
    assert_close(s.q[:, 1], z.value, 1e-14, "hip z on the template path", s.t)
    toe = frame_jet(robot.model, robot.chain, robot.toe_ids[0], s.jet())
    for k, name in enumerate(["position", "velocity", "acceleration", "jerk"]):
        assert_close(toe[0].d[k], 0.0, 1e-9, f"stance toe x {name}", s.t)
        assert_close(toe[1].d[k], 0.0, 1e-9, f"stance toe z {name}", s.t)
    # the same with Pinocchio's classical acceleration (not the spatial one)
    m, d = robot.model, robot.data
    for i in range(0, len(s.t), 40):
        pin.forwardKinematics(m, d, s.q[i], s.v[i], s.a[i])
        pin.updateFramePlacements(m, d)
        vel = pin.getFrameVelocity(m, d, robot.toe_ids[0], pin.LOCAL_WORLD_ALIGNED).linear
        acc = pin.getFrameClassicalAcceleration(m, d, robot.toe_ids[0], pin.LOCAL_WORLD_ALIGNED).linear
        assert_close(vel, 0.0, 1e-12, f"stance toe velocity (pinocchio) at t = {s.t[i]:.4f}")
        assert_close(acc, 0.0, 1e-10, f"stance toe classical acceleration (pinocchio) at t = {s.t[i]:.4f}")


def test_stance_knee_forward_and_swing_leg_mirrored(robot, plan):
    s = plan.stance
    assert np.all(s.q[:, 3] > 0), "stance knee flexion beta_1 > 0 (knee forward)"
    assert_close(s.q[:, 5], plan.params.theta_knee, 0.0, "swing knee flexion held at theta_knee", s.t)
    psi1 = s.q[:, 2] - s.q[:, 3] / 2
    psi2 = s.q[:, 4] - s.q[:, 5] / 2
    assert_close(psi2, -psi1, 1e-14, "swing hip->toe line mirrors the stance one", s.t)


def test_flight_boundary_conditions(robot, plan):
    s, f = plan.stance, plan.flight
    for name, a, b in (("q", s.q, f.q), ("v", s.v, f.v)):
        assert_close(b[0], a[-1], 1e-12, f"take-off continuity of {name}")
    assert_close(f.a[0, JOINTS], s.a[-1, JOINTS], 1e-9, "take-off joint accelerations")
    assert_close(f.q[-1, JOINTS], plan.q_plus[JOINTS], 1e-10, "touch-down joint angles = next start, legs swapped")
    assert_close(f.v[-1, JOINTS], plan.v_minus[JOINTS], 1e-9, "touch-down joint rates = inverse impact map")
    assert_close(f.a[-1, JOINTS], swap_legs(s.a[0])[JOINTS], 1e-8, "touch-down joint accelerations")
    assert_close(f.v[-1, BASE], plan.v_minus[BASE], 1e-10, "touch-down hip velocity = inverse impact map")


def test_flight_com_is_ballistic(robot, plan):
    f = plan.flight
    cx, cz = com_jet(robot.chain, f.jet())
    tau = f.t - f.t[0]
    (p0, v0) = plan.com_takeoff
    g = plan.params.template.g
    assert_close(cx.value, p0[0] + v0[0] * tau, 1e-12, "flight COM x", f.t)
    assert_close(cz.value, p0[1] + v0[1] * tau - 0.5 * g * tau**2, 1e-12, "flight COM z", f.t)
    assert_close(cx.d[2], 0.0, 1e-10, "flight COM x acceleration", f.t)
    assert_close(cz.d[2], -g, 1e-10, "flight COM z acceleration", f.t)
    assert_close(cx.d[3], 0.0, 1e-8, "flight COM jerk", f.t)


def test_planned_gait_is_periodic_through_the_impact(robot, plan):
    """The forward plastic impact of the flight's end state gives the next step's start."""
    f = plan.flight
    imp = impact_map(robot.model, robot.data, f.q[-1], f.v[-1], robot.toe_ids[1])
    assert_close(imp.v_plus, plan.v_plus, 1e-9, "post-impact velocity = next step's start")
    assert_close(imp.impulse, plan.touchdown_impulse, 1e-7, "impact impulse = M (v_com+ - v_com-)")
    assert imp.energy_loss == pytest.approx(plan.impact_energy_loss, rel=1e-9)
    _, vcom_plus = com_state(robot.model, robot.data, plan.q_plus, plan.v_plus)
    vcom_minus = plan.com_takeoff[1] + [0.0, -plan.params.template.g * plan.template.t_flight]
    assert_close(robot.mass * (vcom_plus[[0, 2]] - vcom_minus), plan.touchdown_impulse, 1e-10, "impulse")


def test_residuals_reported(robot, plan):
    r = plan.residuals
    f = plan.flight
    tpl = plan.params.template
    L = plan.template.step_length
    assert_close(r.touchdown_hip_error, f.q[-1, BASE] - [L + tpl.x0, tpl.z0], 0.0, "hip residual")
    toe = frame_jet(robot.model, robot.chain, robot.toe_ids[1], jets.Jet(f.q[None]))
    assert_close(r.touchdown_toe_error, [toe[0].value[-1] - L, toe[1].value[-1]], 0.0, "toe residual")
    # the multibody COM is not at the hip: the residual is real and of the order of a centimetre
    assert 1e-4 < np.linalg.norm(r.touchdown_hip_error) < 0.05
    assert r.min_swing_toe_height < plan.stance.q[0, 1]  # a height, below the hip


def test_mirrored_swing_leg_dips_below_ground_at_84_deg(robot):
    plan = plan_step(robot, GaitParams.from_degrees(84.0), Sampling(samples=201))
    assert plan.residuals.min_swing_toe_height < 0.0
    assert 0.0 < plan.residuals.min_swing_toe_height_time < plan.template.t_stance


def test_leg_too_long_is_a_parameter_error(robot):
    for r0 in (1.0, 1.2):
        with pytest.raises(ParameterError, match="r0 = .*leg can reach"):
            plan_step(robot, GaitParams(template=TemplateParams(r0=r0)))


def test_a_hip_the_stance_carries_out_of_reach_is_named_as_such_not_as_r0(robot):
    from biped_hill import jets
    from biped_hill.stance import legs_from_hip

    reach = 2.0 * robot.link_length
    x = jets.Jet([np.array([-0.3, 0.0, 0.3 * reach])])
    z = jets.Jet([np.array([0.9, 0.95, reach])])  # the last sample beyond the reach
    farthest = float(np.hypot(0.3 * reach, reach))
    for r0 in (None, 0.9):  # a touch-down in reach (or none given): the stance's hip is at fault
        with pytest.raises(ParameterError, match=rf"stance hip distance = {farthest:.6g}.*carries the hip") as exc:
            legs_from_hip(robot, x, z, 1.0, r0)
        assert "r0" not in str(exc.value), str(exc.value)
    with pytest.raises(ParameterError, match=r"^r0 = 1\.2: template leg reaches 1\.2 m"):
        legs_from_hip(robot, x, z, 1.0, 1.2)


def test_plan_of_other_knee_angle_changes_swing_only(robot):
    a = plan_step(robot, GaitParams.from_degrees(30.0), Sampling(samples=50))
    b = plan_step(robot, GaitParams.from_degrees(66.0), Sampling(samples=50))
    assert_close(a.stance.q[:, :4], b.stance.q[:, :4], 0.0, "stance leg independent of theta_knee")
    assert_close(b.stance.q[:, 5] - a.stance.q[:, 5], math.radians(36.0), 1e-14, "swing knee")
