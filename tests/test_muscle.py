"""Muscle geometry and the Hill model."""

import math

import numpy as np
import pytest

from biped_hill.gait import muscle_layer, plan_gait
from biped_hill.muscle import (
    attachment_points,
    hill_contractile,
    muscle_angles,
    muscle_kinematics,
    tensions_from_torques,
    torques_from_tensions,
)
from biped_hill.params import Geometry, HillParams, Sampling

from conftest import assert_close

GEOMETRIES = [Geometry.from_degrees(0.10, 155, 165), Geometry(), Geometry.from_degrees(0.20, 165, 175)]


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_moment_arms_agree_with_finite_differences(robot, result, geometry):
    traj = result.plan.stance
    kin = muscle_kinematics(robot, geometry, traj)
    h = 1e-6
    for i, j in enumerate([3, 2, 4, 5]):
        qp, qm = traj.q.copy(), traj.q.copy()
        qp[:, j] += h
        qm[:, j] -= h
        fd = (
            muscle_kinematics(robot, geometry, type(traj)(traj.t, qp, traj.v, traj.a, traj.j)).x_m[:, i]
            - muscle_kinematics(robot, geometry, type(traj)(traj.t, qm, traj.v, traj.a, traj.j)).x_m[:, i]
        ) / (2 * h)
        assert_close(kin.moment_arm[:, i], fd, 1e-8, f"muscle {i + 1} moment arm vs FD", traj.t)


def test_muscle_rates_agree_with_finite_differences(robot, fine_result):
    for traj in (fine_result.plan.stance, fine_result.plan.flight):
        kin = muscle_kinematics(robot, Geometry(), traj)
        h = traj.t[1] - traj.t[0]
        for name, low, high, tol in (
            ("dx_m", kin.x_m, kin.dx_m, 1e-5),
            ("ddx_m", kin.dx_m, kin.ddx_m, 1e-3),
            ("dmoment_arm", kin.moment_arm, kin.dmoment_arm, 1e-4),
        ):
            fd = (low[2:] - low[:-2]) / (2 * h)
            assert_close(high[1:-1], fd, tol * max(1.0, np.abs(high).max()), f"{name} vs FD", traj.t[1:-1])


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_attachment_points_span_the_muscle_length(robot, result, geometry):
    """Muscle segment endpoints are the attachment points of the model: their distance is x_m,
    and each end sits at the toe, knee, or an extension tip at L_ex from its joint."""
    for traj in (result.plan.stance, result.plan.flight):
        pts = attachment_points(robot, geometry, traj.q[::20])
        kin = muscle_kinematics(
            robot, geometry, type(traj)(traj.t[::20], traj.q[::20], traj.v[::20], traj.a[::20], traj.j[::20])
        )
        length = np.linalg.norm(pts[:, :, 1] - pts[:, :, 0], axis=-1)
        assert_close(length, kin.x_m, 1e-12, "attachment distance vs x_m")
        hip = traj.q[::20, :2]
        assert_close(np.linalg.norm(pts[:, 1, 1] - hip, axis=-1), geometry.l_ex, 1e-12, "hip extension D length")
        # D is below and behind the hip, rotated back by delta_h from straight down
        d = pts[:, 1, 1] - hip
        assert_close(np.arctan2(d[:, 0], -d[:, 1]), -geometry.delta_h, 1e-12, "direction of E->D")


def test_muscle_length_formula_matches_the_law_of_cosines(robot, result):
    g = Geometry()
    q = result.plan.stance.q
    kin = muscle_kinematics(robot, g, result.plan.stance)
    beta1 = q[:, 3]
    expected = np.sqrt(g.l_ex**2 + 0.25 - 2 * g.l_ex * 0.5 * np.cos(beta1 - g.delta_k))
    assert_close(kin.x_m[:, 0], expected, 1e-14, "muscle 1 length")
    expected = np.sqrt(g.l_ex**2 + 0.25 - 2 * g.l_ex * 0.5 * np.cos(q[:, 2] + g.delta_h))
    assert_close(kin.x_m[:, 1], expected, 1e-14, "muscle 2 length")
    assert_close(muscle_angles(g, q)[:, 3], q[:, 5] - (math.pi - g.theta_ex_knee), 1e-14, "muscle 4 angle")


def test_torques_to_tensions_and_back(robot, result):
    traj, inv = result.plan.stance, result.dynamics.stance
    kin = muscle_kinematics(robot, Geometry(), traj)
    t, _ = tensions_from_torques(kin, inv.tau, inv.dtau)
    assert_close(torques_from_tensions(kin.moment_arm, t), inv.tau, 1e-9, "tau -> T -> tau", traj.t)
    # the knee muscle of the stance leg pulls (tension) to carry the body
    assert np.max(t[:, 0]) > 1000.0


def test_tension_rate_agrees_with_finite_differences(fine_result):
    for name in ("stance", "flight"):
        forces = getattr(fine_result, name).forces
        t = getattr(fine_result.plan, name).t
        h = t[1] - t[0]
        fd = (forces.tension[2:] - forces.tension[:-2]) / (2 * h)
        scale = np.abs(forces.dtension).max()
        assert_close(forces.dtension[1:-1] / scale, fd / scale, 1e-5, f"{name} dT/dt vs FD", t[1:-1])


def test_hill_equations_hold(result):
    p = HillParams().arrays()
    for name in ("stance", "flight"):
        ph = getattr(result, name)
        f, c = ph.forces, ph.contractile
        assert_close(f.tension, p["k2"] * (f.kinematics.x_m - c.x_a - result.x_b0), 1e-8, f"{name}: series spring")
        assert_close(f.dtension, p["k2"] * (f.kinematics.dx_m - c.dx_a), 1e-6, f"{name}: tendon rate")
        assert_close(c.f_h, f.tension - p["k1"] * (c.x_a - p["x_a0"]) - p["c1"] * c.dx_a, 1e-9, f"{name}: balance")


def test_default_slack_length_puts_parallel_spring_at_free_length(result):
    assert_close(result.stance.contractile.x_a[0], 0.25, 1e-14, "x_a(0) - x_a0")


def test_stiff_tendon_limit_makes_the_hill_muscle_a_force_source(robot):
    planned = plan_gait(robot, sampling=Sampling(samples=400))
    r = muscle_layer(robot, planned, hill=HillParams(k1=0.0, c1=0.0, k2=1e9))
    for name in ("stance", "flight"):
        ph = getattr(r, name)
        assert_close(ph.contractile.f_h, ph.forces.tension, 1e-9, f"{name}: F_h - T")
        assert_close(ph.contractile.x_a, ph.forces.kinematics.x_m - r.x_b0, 1e-5, f"{name}: x_a - (x_m - x_b0)")
    assert r.summary.cot_fh == pytest.approx(r.summary.cot_f, rel=1e-4)


def test_explicit_slack_length_and_per_muscle_parameters(robot, result):
    planned = plan_gait(robot)
    hill = HillParams(k2=(3e4, 4e4, 5e4, 6e4), x_b0=(0.1, 0.2, 0.3, 0.4))
    r = muscle_layer(robot, planned, hill=hill)
    assert_close(r.x_b0, [0.1, 0.2, 0.3, 0.4], 0.0, "x_b0")
    c = hill_contractile(r.stance.forces, hill, r.x_b0)
    assert_close(
        c.x_a[:, 3],
        r.stance.forces.kinematics.x_m[:, 3] - 0.4 - r.stance.forces.tension[:, 3] / 6e4,
        1e-14,
        "muscle 4 x_a with its own k2 and x_b0",
    )
