"""Pinocchio dynamics along the plan: cross-algorithm identities, contact force, impact map,
exact torque rates, and the same contact inverse dynamics on a robot nobody here wrote."""

import site
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from biped_hill.contact import SPATIAL_XYZ, contact_jacobian, impact_map, inverse_dynamics, inverse_impact_map

from conftest import assert_close

GRAVITY = np.array([0.0, 0.0, -9.81])


def _planned_states(result):
    p = result.plan
    return [(p.stance, "stance"), (p.flight, "flight")]


def test_rnea_equals_crba_a_plus_nle_and_aba_inverts_rnea(robot, result):
    m, d = robot.model, robot.data
    for traj, phase in _planned_states(result):
        for i in range(0, len(traj.t), 25):
            q, v, a = traj.q[i], traj.v[i], traj.a[i]
            tau = pin.rnea(m, d, q, v, a)
            mass_matrix = pin.crba(m, d, q)
            nle = pin.nonLinearEffects(m, d, q, v)
            assert_close(tau, mass_matrix @ a + nle, 1e-9, f"{phase}: rnea - (crba a + nle) at t = {traj.t[i]:.4f}")
            assert_close(pin.aba(m, d, q, v, tau), a, 1e-8, f"{phase}: aba(rnea(a)) - a at t = {traj.t[i]:.4f}")


def test_ground_reaction_is_total_mass_times_com_acceleration_minus_gravity(robot, result):
    s = result.plan.stance
    grf = result.dynamics.grf
    for i in range(len(s.t)):
        pin.centerOfMass(robot.model, robot.data, s.q[i], s.v[i], s.a[i])
        expected = robot.mass * (robot.data.acom[0] - GRAVITY)
        assert_close(grf[i], expected[[0, 2]], 1e-8, f"GRF - M (a_com - g) at t = {s.t[i]:.4f}")


def test_joint_torques_reproduce_the_motion_with_the_contact_force(robot, result):
    """M a + h = S^T tau + J^T lam holds row by row (the base rows included)."""
    s, st = result.plan.stance, result.dynamics.stance
    for i in range(0, len(s.t), 20):
        b = pin.rnea(robot.model, robot.data, s.q[i], s.v[i], s.a[i])
        jac = contact_jacobian(robot.model, robot.data, s.q[i], robot.toe_ids[0])
        gen = np.concatenate([np.zeros(2), st.tau[i]]) + jac.T @ st.force[i]
        assert_close(gen, b, 1e-9, f"S^T tau + J^T lam - rnea at t = {s.t[i]:.4f}")
    assert_close(st.base_residual, 0.0, 1e-9, "stance base residual")


def test_flight_base_rows_balance(result):
    """The ballistic hip leaves the unactuated rows of the flight dynamics at zero."""
    assert_close(result.dynamics.flight.base_residual, 0.0, 1e-8, "flight base force", result.plan.flight.t)


@pytest.mark.parametrize("phase", ["stance", "flight"])
def test_torque_and_force_rates_agree_with_finite_differences(robot, fine_result, phase):
    traj = getattr(fine_result.plan, phase)
    inv = getattr(fine_result.dynamics, phase)
    h = traj.t[1] - traj.t[0]
    fd = (inv.tau[2:] - inv.tau[:-2]) / (2 * h)
    scale = np.max(np.abs(inv.dtau))
    assert_close(inv.dtau[1:-1] / scale, fd / scale, 1e-5, f"{phase} dtau/dt vs central difference", traj.t[1:-1])
    if phase == "stance":
        fd = (inv.force[2:] - inv.force[:-2]) / (2 * h)
        scale = np.max(np.abs(inv.dforce))
        assert_close(inv.dforce[1:-1] / scale, fd / scale, 1e-5, "dGRF/dt vs central difference", traj.t[1:-1])


def test_impact_removes_kinetic_energy_and_pins_the_new_stance_toe(robot, result):
    f = result.plan.flight
    q, v = f.q[-1], f.v[-1]
    imp = impact_map(robot.model, robot.data, q, v, robot.toe_ids[1])
    assert imp.energy_loss > 0.0
    ke = [pin.computeKineticEnergy(robot.model, robot.data, q, x) for x in (imp.v_minus, imp.v_plus)]
    assert ke[1] < ke[0]
    assert imp.energy_loss == pytest.approx(ke[0] - ke[1], rel=1e-12)
    jac = contact_jacobian(robot.model, robot.data, q, robot.toe_ids[1])
    assert_close(jac @ imp.v_plus, 0.0, 1e-12, "new stance toe velocity after impact")
    # M (v+ - v-) = J^T Lambda
    mass_matrix = pin.crba(robot.model, robot.data, q)
    assert_close(mass_matrix @ (imp.v_plus - imp.v_minus), jac.T @ imp.impulse, 1e-10, "impact momentum balance")


def test_inverse_impact_map_round_trip(robot):
    rng = np.random.default_rng(3)
    m, d = robot.model, robot.data
    for _ in range(5):
        q = np.concatenate([[0.0, 0.8], rng.uniform(-1, 1, 4)])
        jac = contact_jacobian(m, d, q, robot.toe_ids[1])
        v_plus = rng.normal(size=6)
        v_plus -= np.linalg.pinv(jac) @ (jac @ v_plus)  # toe at rest after the impact
        impulse = rng.normal(size=2) * 10
        inv = inverse_impact_map(m, d, q, v_plus, impulse, robot.toe_ids[1])
        fwd = impact_map(m, d, q, inv.v_minus, robot.toe_ids[1])
        assert_close(fwd.v_plus, v_plus, 1e-10, "impact(inverse_impact(v+)) - v+")
        assert_close(fwd.impulse, impulse, 1e-9, "recovered impulse")


def _bolt():
    for root in site.getsitepackages():
        urdf = Path(root) / "cmeel.prefix/share/example-robot-data/robots/bolt_description/robots/bolt.urdf"
        if urdf.is_file():
            return pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    pytest.skip("example-robot-data (bolt) is not installed")


def test_pinned_contact_inverse_dynamics_on_bolt():
    """A foreign robot (free-flyer base, 3D point foot): random motion consistent with the
    pinned foot from constrained forward dynamics; our inverse dynamics recovers the torques
    and a contact force equal to M_total (a_com - g)."""
    model = _bolt()
    data = model.createData()
    foot = model.getFrameId("FL_FOOT")
    rng = np.random.default_rng(4)
    total = pin.computeTotalMass(model)
    for trial in range(5):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        q[3:7] = pin.Quaternion(pin.SE3.Random().rotation).coeffs()
        jac = contact_jacobian(model, data, q, foot, SPATIAL_XYZ)
        v = rng.normal(size=model.nv)
        v -= np.linalg.pinv(jac) @ (jac @ v)  # foot at rest
        tau = np.concatenate([np.zeros(6), rng.normal(size=model.nv - 6)])
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        gamma = pin.getFrameClassicalAcceleration(model, data, foot, pin.LOCAL_WORLD_ALIGNED).linear
        a = pin.forwardDynamics(model, data, q, v, tau, jac, gamma, 0.0)
        a = np.array(a)
        inv = inverse_dynamics(model, data, q[None], v[None], a[None], frame_id=foot, n_base=6, axes=SPATIAL_XYZ)
        pin.centerOfMass(model, data, q, v, a)
        expected = total * (data.acom[0] - GRAVITY)
        assert_close(inv.force[0], expected, 1e-8, f"bolt contact force - M (a_com - g), trial {trial}")
        assert_close(inv.tau[0], tau[6:], 1e-8, f"bolt joint torques, trial {trial}")
        assert_close(inv.base_residual[0], 0.0, 1e-8, f"bolt base residual, trial {trial}")
