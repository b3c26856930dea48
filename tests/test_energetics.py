"""Energetics: closed-form identities, the stiff-tendon limit, energy balance, convergence."""

import itertools

import numpy as np
import pinocchio as pin
import pytest

from biped_hill.gait import muscle_layer, plan_gait, run_gait
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling
from biped_hill.quadrature import absolute_work, signed_work

from conftest import assert_close

GRID_GEOMETRIES = [
    Geometry.from_degrees(l_ex, k, h)
    for l_ex, k, h in itertools.product((0.10, 0.15, 0.20), (155, 165, 175), (155, 165, 175))
]


def test_absolute_work_is_exact_for_piecewise_linear_power():
    t = np.array([0.0, 1.0, 3.0])
    p = np.array([2.0, -2.0, 4.0])
    # |p| triangles: 0..0.5 area 0.5, 0.5..1 area 0.5, 1..1.667 area 2/3, 1.667..3 area 8/3
    assert absolute_work(t, p) == pytest.approx(0.5 + 0.5 + 2 / 3 + 8 / 3, rel=1e-14)
    assert signed_work(t, p) == pytest.approx(0.0 + 2.0, rel=1e-14)
    # columns are independent; zero samples handled
    two = absolute_work(t, np.stack([p, np.zeros(3)], axis=1))
    assert two[1] == 0.0


def test_absolute_work_converges_at_second_order():
    errs = []
    for n in (101, 201, 401):
        t = np.linspace(0.0, 1.0, n)
        errs.append(abs(absolute_work(t, np.sin(7 * t)) - _exact_abs_sin(7.0)))
    assert errs[1] < errs[0] / 3.5 and errs[2] < errs[1] / 3.5


def _exact_abs_sin(w):
    # int_0^1 |sin(w t)| dt
    k = int(np.floor(w / np.pi))
    rest = w - k * np.pi
    return (2 * k + (1 - np.cos(rest))) / w


@pytest.mark.parametrize("knee", [30.0, 84.0])
def test_cot_f_equals_joint_level_cot(robot, knee):
    r = run_gait(GaitParams.from_degrees(knee), robot=robot)
    assert r.summary.cot_f == pytest.approx(r.summary.cot_joint, rel=1e-9)
    # pointwise: T dx_m/dt = -tau qdot for each muscle and its joint
    for ph, inv, traj in ((r.stance, r.dynamics.stance, r.plan.stance), (r.flight, r.dynamics.flight, r.plan.flight)):
        p_muscle = ph.forces.tension * ph.forces.kinematics.dx_m
        p_joint = inv.tau[:, [1, 0, 2, 3]] * traj.v[:, [3, 2, 4, 5]]
        assert_close(p_muscle, -p_joint, 1e-8 * np.abs(p_joint).max(), "T dx_m/dt + tau qdot", traj.t)


@pytest.mark.parametrize("knee", [30.0, 48.0, 66.0, 84.0])
def test_cot_f_is_the_same_for_every_extension_geometry_of_the_grid(robot, knee):
    planned = plan_gait(robot=robot, gait=GaitParams.from_degrees(knee))
    cots = np.array([muscle_layer(robot=robot, planned=planned, geometry=g).summary.cot_f for g in GRID_GEOMETRIES])
    assert_close(cots, cots[0], 1e-9 * cots[0], f"COT_F across the 27 geometries at theta_knee {knee}")
    fmax = np.array([muscle_layer(robot=robot, planned=planned, geometry=g).summary.f_max for g in GRID_GEOMETRIES])
    assert np.ptp(fmax) > 100.0, "the geometry does change the forces (so the invariance is not trivial)"


def test_stiff_tendon_limit(robot, result):
    r = run_gait(hill=HillParams(k1=0.0, c1=0.0, k2=1e9), robot=robot)
    assert r.summary.cot_fh == pytest.approx(r.summary.cot_f, rel=1e-4)
    assert r.summary.peak_fh == pytest.approx(r.summary.peak_tension, rel=1e-9)
    # and the compliant Table-1 muscle is measurably different
    assert abs(result.summary.cot_fh / result.summary.cot_f - 1.0) > 0.05


# the flight's faster joint motion makes the trapezoidal error larger than in stance
@pytest.mark.parametrize("phase, rel", [("stance", 1e-6), ("flight", 1e-5)])
def test_muscle_work_equals_change_of_mechanical_energy(robot, fine_result, phase, rel):
    traj = getattr(fine_result.plan, phase)
    f = getattr(fine_result, phase).forces
    work = signed_work(traj.t, -np.sum(f.tension * f.kinematics.dx_m, axis=1))
    m, d = robot.model, robot.data
    energy = [
        pin.computeKineticEnergy(m, d, traj.q[i], traj.v[i]) + pin.computePotentialEnergy(m, d, traj.q[i])
        for i in (0, -1)
    ]
    delta = energy[1] - energy[0]
    assert work == pytest.approx(delta, rel=rel), f"{phase}: signed muscle work {work} J vs delta E {delta} J"


def test_doubling_samples_changes_cots_by_less_than_a_tenth_of_a_percent(robot):
    a = run_gait(sampling=Sampling(samples=400), robot=robot).summary
    b = run_gait(sampling=Sampling(samples=800), robot=robot).summary
    for name in ("cot_f", "cot_fh", "cot_joint", "cot_pmb"):
        assert getattr(b, name) == pytest.approx(getattr(a, name), rel=1e-3), name


def test_summary_peaks_and_grf(result):
    s = result.summary
    t = np.concatenate([result.stance.forces.tension, result.flight.forces.tension])
    assert s.f_max == pytest.approx(np.abs(t).max())
    for i in range(4):
        k = np.argmax(np.abs(t[:, i]))
        assert s.peak_tension[i] == t[k, i]
    grf = result.dynamics.grf
    assert s.min_grf_z == pytest.approx(grf[:, 1].min())
    assert s.max_friction_ratio == pytest.approx(np.max(np.abs(grf[:, 0]) / grf[:, 1]))
    assert s.feasible and s.infeasible_reasons == ()


def test_moment_arm_through_zero_is_reported_infeasible_not_raised(robot):
    # theta_ex_hip 175 deg puts the hip extension 5 deg off vertical: the swing thigh crosses it
    r = run_gait(GaitParams.from_degrees(30.0), Geometry.from_degrees(0.15, 175, 175), robot=robot)
    assert not r.summary.feasible
    assert any("moment arm" in reason for reason in r.summary.infeasible_reasons)
    assert np.isfinite(r.summary.cot_f)


def test_negative_vertical_ground_reaction_is_reported_infeasible(robot):
    from test_guards import plan_reasons

    t = np.linspace(0, 1, 5)
    arms = np.ones((5, 4))
    reasons = plan_reasons(t, arms, t, np.array([1.0, 2.0, -0.5, 1.0, 0.0]))
    assert len(reasons) == 1 and "ground reaction negative (-0.5 N at t = 0.5000 s)" in reasons[0]
    assert plan_reasons(t, arms, t, np.ones(5)) == []
