"""Muscle geometry and the Hill model, each against an independent route: finite differences,
Pinocchio frame placements and Jacobians, and the forward Hill law integrated in time."""

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicHermiteSpline, CubicSpline
from test_actuation import pinocchio_moment_arms, pinocchio_sites

from biped_hill.actuation import PathModel, arrangement
from biped_hill.gait import muscle_layer, plan_gait
from biped_hill.muscle import (
    attachment_points,
    hill_contractile,
    hill_rate,
)
from biped_hill.params import Geometry, HillParams, Sampling

from conftest import assert_close


def muscle_kinematics(robot, geometry, traj):
    """The paper's four muscles along a phase, each moment arm on the joint it spans ((n, 4) each)."""
    return PathModel(robot, arrangement("single", robot=robot, geometry=geometry)).pair_kinematics(
        traj.q, traj.v, traj.a
    )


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


@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_lengths_and_ends_are_pinocchio_frame_placements(robot, result, geometry):
    """x_m is the distance of the sites' Pinocchio frames (pin.updateFramePlacements on the model
    with a frame at each site) and the attachment points are those frames' positions."""
    model, data, ids = pinocchio_sites(robot, arrangement("single", robot=robot, geometry=geometry))
    for traj in (result.plan.stance, result.plan.flight):
        kin = muscle_kinematics(robot, geometry, traj)
        pts = attachment_points(robot, geometry, traj.q)
        for k in range(0, len(traj.t), 25):
            pin.forwardKinematics(model, data, traj.q[k])
            pin.updateFramePlacements(model, data)
            ends = np.array([[data.oMf[f].translation[[0, 2]] for f in pair] for pair in ids])  # (4, 2, 2)
            assert_close(pts[k], ends, 1e-14, f"attachment points at sample {k}")
            assert_close(kin.x_m[k], np.linalg.norm(ends[:, 1] - ends[:, 0], axis=-1), 1e-14, f"x_m at sample {k}")


def test_tensions_make_the_torques_through_pinocchio_moment_arms(robot, result):
    """tau = -R^T T with R from Pinocchio frame Jacobians at the sites (each muscle on its joint)."""
    traj, inv = result.plan.stance, result.dynamics.stance
    forces = result.stance.forces
    arr = result.arrangement
    for k in range(0, len(traj.t), 20):
        tau = -pinocchio_moment_arms(robot, arr, traj.q[k]).T @ forces.tension[k]
        assert_close(tau, inv.tau[k], 1e-9 * np.max(np.abs(inv.tau)), f"tau from T at sample {k}")
    # the knee muscle of the stance leg pulls (tension) to carry the body
    assert np.max(forces.tension[:, 0]) > 1000.0


def test_tension_rate_agrees_with_finite_differences(fine_result):
    for name in ("stance", "flight"):
        forces = getattr(fine_result, name).forces
        t = getattr(fine_result.plan, name).t
        h = t[1] - t[0]
        fd = (forces.tension[2:] - forces.tension[:-2]) / (2 * h)
        scale = np.abs(forces.dtension).max()
        assert_close(forces.dtension[1:-1] / scale, fd / scale, 1e-5, f"{name} dT/dt vs FD", t[1:-1])


@pytest.mark.parametrize("convention", ["physical", "paper"])
def test_forward_hill_law_integrated_reproduces_the_inverse_form(fine_result, convention):
    """Drive the forward Hill law (muscle.hill_rate: tension and dx_a/dt of a state) with the planned
    muscle length and the inverse form's contractile force F_h, integrate x_a with solve_ivp from the
    inverse form's x_a(0): x_a(t), dx_a/dt and the tension follow the inverse form along the stance."""
    hill = HillParams(convention=convention)
    traj = fine_result.plan.stance
    forces = fine_result.stance.forces
    inverse = hill_contractile(forces, hill, fine_result.x_b0)
    x_m = CubicHermiteSpline(traj.t, forces.kinematics.x_m, forces.kinematics.dx_m, axis=0)
    f_h = CubicSpline(traj.t, inverse.f_h, axis=0)

    def rhs(t, x_a):
        return hill_rate(hill, x_m(t), x_a, fine_result.x_b0, f_h(t))[1]

    sol = solve_ivp(rhs, traj.t[[0, -1]], inverse.x_a[0], method="Radau", t_eval=traj.t, rtol=1e-10, atol=1e-13)
    assert sol.success
    x_a = sol.y.T
    assert_close(x_a, inverse.x_a, 1e-7, f"x_a ({convention})", traj.t)
    tension, dx_a = hill_rate(hill, forces.kinematics.x_m, x_a, fine_result.x_b0, inverse.f_h)
    scale = np.max(np.abs(forces.tension))
    assert_close(tension / scale, forces.tension / scale, 1e-4, f"tension ({convention})", traj.t)
    assert_close(dx_a, inverse.dx_a, 1e-3 * np.max(np.abs(inverse.dx_a)), f"dx_a/dt ({convention})", traj.t)


def test_default_slack_length_puts_parallel_spring_at_free_length(result):
    assert_close(result.stance.contractile.x_a[0], 0.25, 1e-14, "x_a(0) - x_a0")


def test_stiff_tendon_limit_makes_the_hill_muscle_a_force_source(robot):
    planned = plan_gait(robot=robot, sampling=Sampling(samples=400))
    r = muscle_layer(robot=robot, planned=planned, hill=HillParams(k1=0.0, c1=0.0, k2=1e9))
    for name in ("stance", "flight"):
        ph = getattr(r, name)
        assert_close(ph.contractile.f_h, ph.forces.tension, 1e-9, f"{name}: F_h - T")
        assert_close(ph.contractile.x_a, ph.forces.kinematics.x_m - r.x_b0, 1e-5, f"{name}: x_a - (x_m - x_b0)")
    assert r.summary.cot_fh == pytest.approx(r.summary.cot_f, rel=1e-4)


def test_explicit_slack_length_and_per_muscle_parameters(robot, result):
    planned = plan_gait(robot=robot)
    hill = HillParams(k2=(3e4, 4e4, 5e4, 6e4), x_b0=(0.1, 0.2, 0.3, 0.4))
    r = muscle_layer(robot=robot, planned=planned, hill=hill)
    assert_close(r.x_b0, [0.1, 0.2, 0.3, 0.4], 0.0, "x_b0")
    c = hill_contractile(r.stance.forces, hill, r.x_b0)
    assert_close(
        c.x_a[:, 3],
        r.stance.forces.kinematics.x_m[:, 3] - 0.4 - r.stance.forces.tension[:, 3] / 6e4,
        1e-14,
        "muscle 4 x_a with its own k2 and x_b0",
    )
