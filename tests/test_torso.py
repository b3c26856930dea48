"""The held torso's torque and the body's angular momentum (biped_hill.torso), against oracles.

Oracles: (1) a variant of the URDF with a torso pitch joint, whose RNEA row at zero pitch,
rate and acceleration is the torque that holds the torso (minus the contact force's share in
stance): a route through the joint-space equations, not through the centroidal momentum;
(2) central finite differences of H_com; (3) the moment balance of the flight (impulse =
change of H_com) and of the COM anchor (the ground reaction passes through the centre of mass).
"""

import numpy as np
import pinocchio as pin
import pytest

from biped_hill import GaitParams
from biped_hill.contact import LWA
from biped_hill.gait import plan_gait
from biped_hill.model import default_urdf_path
from biped_hill.params import FeasibilityRules
from biped_hill.torso import torso_load, torso_reasons
from tests.conftest import assert_close


def pitch_model():
    """The shipped URDF with a revolute torso pitch (axis -y, the hip's) between base_z and the torso."""
    text = default_urdf_path().read_text()
    old = '<parent link="base_x_carriage"/>\n    <child link="torso"/>'
    assert old in text
    text = text.replace(old, '<parent link="base_x_carriage"/>\n    <child link="base_z_carriage"/>')
    pitch = (
        '<link name="base_z_carriage"/>\n  <joint name="torso_pitch" type="revolute">\n'
        '    <parent link="base_z_carriage"/>\n    <child link="torso"/>\n'
        '    <origin xyz="0 0 0" rpy="0 0 0"/>\n    <axis xyz="0 -1 0"/>\n'
        '    <limit lower="-3" upper="3" effort="1e6" velocity="1e3"/>\n  </joint>\n  <link name="torso">'
    )
    text = text.replace('<link name="torso">', pitch, 1)
    return pin.buildModelFromXML(text)


def held_torque_by_rnea(model, tr, grf=None):
    """The pitch row of RNEA at zero pitch, minus the toe force's generalized force there."""
    data = model.createData()
    toe = model.getFrameId("toe_1")
    out = np.empty(len(tr.t))
    for i in range(len(tr.t)):
        ins = lambda x: np.insert(x, 2, 0.0)  # noqa: E731 (pitch after base_x, base_z)
        b = pin.rnea(model, data, ins(tr.q[i]), ins(tr.v[i]), ins(tr.a[i]))
        out[i] = b[2]
        if grf is not None:
            jac = pin.computeFrameJacobian(model, data, ins(tr.q[i]), toe, LWA)[[0, 2], :]
            out[i] -= jac[:, 2] @ grf[i]
    return out


@pytest.fixture(scope="module", params=["hip", "com"])
def planned(request, robot):
    return plan_gait(robot=robot, gait=GaitParams(anchor=request.param))


def test_torso_torque_matches_a_pitch_joint(robot, planned):
    model = pitch_model()
    assert model.nv == 7
    load = torso_load(robot, planned.plan, planned.dynamics)
    s, f = planned.plan.stance, planned.plan.flight
    assert_close(load.torque_stance, held_torque_by_rnea(model, s, planned.dynamics.grf), 1e-8, "stance torque", s.t)
    assert_close(load.torque_flight, held_torque_by_rnea(model, f), 1e-8, "flight torque", f.t)


def test_angular_momentum_rate_is_its_finite_difference(robot, planned):
    load = torso_load(robot, planned.plan, planned.dynamics)
    for tr, h, moment, tau in (
        (planned.plan.stance, load.h_com_stance, load.grf_moment, load.torque_stance),
        (planned.plan.flight, load.h_com_flight, 0.0, load.torque_flight),
    ):
        dt = tr.t[1] - tr.t[0]
        fd = (h[2:] - h[:-2]) / (2 * dt)
        rate = (tau + moment)[1:-1]
        assert_close(fd, rate, 2e-3 * np.max(np.abs(rate)), "dH_com/dt by central differences", tr.t[1:-1])


def test_flight_impulse_is_the_change_of_h_com(robot, planned):
    load = torso_load(robot, planned.plan, planned.dynamics)
    change = load.h_com_flight[-1] - load.h_com_flight[0]
    assert_close(load.impulse_flight, change, 1e-4 * abs(change), "flight angular impulse vs Delta H_com")


def test_com_anchor_grf_passes_through_the_centre_of_mass(robot):
    pg = plan_gait(robot=robot, gait=GaitParams(anchor="com"))
    load = torso_load(robot, pg.plan, pg.dynamics)
    assert_close(load.grf_moment, 0.0, 1e-8, "moment of the GRF about the COM (COM anchor)", pg.plan.stance.t)
    assert_close(load.touchdown_impulse, 0.0, 1e-9, "torso impulse at the impact-free touch-down")


def test_reference_numbers(robot):
    """MODEL.md section 11 and issue 25: 343 N m peak in flight, 2.93 N m s at the defaults; under
    --physical H_com from -3.35 to +3.12 in flight, peak 119 N m, 43 N m in stance, 6.5 N m s."""
    pg = plan_gait(robot=robot, gait=GaitParams())
    d = torso_load(robot, pg.plan, pg.dynamics)
    assert round(d.peak_flight) == 343 and d.peak == d.peak_flight
    assert round(abs(d.impulse_flight), 2) == 2.93
    pg = plan_gait(robot=robot, gait=GaitParams(anchor="com", clearance=0.02))
    p = torso_load(robot, pg.plan, pg.dynamics)
    assert round(p.h_com_flight[0], 2) == -3.35 and round(p.h_com_flight[-1], 2) == 3.12
    assert round(p.peak_flight) == 119 and round(p.peak_stance) == 43
    assert round(p.impulse_flight, 1) == 6.5


def test_torso_reasons(robot):
    pg = plan_gait(robot=robot, gait=GaitParams())
    load = torso_load(robot, pg.plan, pg.dynamics)
    assert torso_reasons(FeasibilityRules(), load) == []
    reasons = torso_reasons(FeasibilityRules(strict=True), load)
    assert len(reasons) == 2 and "343.4 N m (in flight" in reasons[0] and "touch-down" in reasons[1]
    assert torso_reasons(FeasibilityRules(strict=True), load, max_torque=1e4, max_impulse=1e4) == []
