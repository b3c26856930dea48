"""The COM-anchored plan: the multibody COM on the template, periodic without an impact."""

import json

import numpy as np
import pinocchio as pin
import pytest

from biped_hill.cli import main
from biped_hill.contact import contact_jacobian
from biped_hill.errors import ParameterError
from biped_hill.gait import muscle_layer, plan_gait, run_gait
from biped_hill.model import com_jet
from biped_hill.params import GaitParams, HillParams, Sampling
from biped_hill.quadrature import signed_work
from biped_hill.verify import verify_gait

from conftest import assert_close

GRAVITY = np.array([0.0, 0.0, -9.81])


@pytest.fixture(scope="module", params=[84.0, 48.0], ids=["knee84", "knee48"])
def com_result(request, robot):
    return run_gait(GaitParams.from_degrees(request.param, anchor="com"), robot=robot, sampling=Sampling(samples=801))


def test_anchor_is_validated():
    with pytest.raises(ParameterError, match="anchor = 'pelvis'"):
        GaitParams(anchor="pelvis")


def test_com_follows_the_template_path_at_every_stance_sample(robot, com_result):
    s = com_result.plan.stance
    cx, cz = com_jet(robot.chain, s.jet())
    x, z = com_result.plan.template.stance_state(s.t)
    assert_close(cx.value, x.value, 1e-10, "COM x - template x", s.t)
    assert_close(cz.value, z.value, 1e-10, "COM z - template z", s.t)
    assert_close(cx.d[1], x.d[1], 1e-9, "COM velocity x - template", s.t)
    assert_close(cz.d[2], z.d[2], 1e-8, "COM acceleration z - template", s.t)
    # and Pinocchio agrees
    for i in range(0, len(s.t), 100):
        pin.centerOfMass(robot.model, robot.data, s.q[i], s.v[i], s.a[i])
        assert_close(robot.data.com[0][[0, 2]], [x.value[i], z.value[i]], 1e-10, f"pinocchio COM at t = {s.t[i]:.4f}")
        assert_close(robot.data.acom[0][[0, 2]], [x.d[2][i], z.d[2][i]], 1e-8, f"pinocchio a_com at t = {s.t[i]:.4f}")


def test_ground_reaction_is_the_template_leg_force_along_the_toe_com_line(com_result):
    s = com_result.plan.stance
    tpl = com_result.plan.template
    x, z = tpl.stance_state(s.t)
    r = np.hypot(x.value, z.value)
    f_r = tpl.leg_force(s.t)
    grf = com_result.dynamics.grf
    assert_close(grf[:, 0], f_r * x.value / r, 1e-7, "GRF_x - template leg force x", s.t)
    assert_close(grf[:, 1], f_r * z.value / r, 1e-7, "GRF_z - template leg force z", s.t)
    cross = grf[:, 0] * z.value - grf[:, 1] * x.value  # GRF parallel to the toe->COM line
    assert_close(cross, 0.0, 1e-7, "GRF x (toe->COM)", s.t)
    assert_close(grf[[0, -1]], 0.0, 1e-7, "GRF at touch-down and take-off")


def test_touchdown_needs_no_impulse_and_the_flight_lands_on_the_next_start(robot, com_result):
    plan = com_result.plan
    assert_close(plan.touchdown_impulse, 0.0, 1e-8, "touch-down impulse [N s]")
    assert_close(plan.residuals.touchdown_hip_error, 0.0, 1e-9, "touch-down hip residual [m]")
    assert_close(plan.residuals.touchdown_toe_error, 0.0, 1e-9, "touch-down toe residual [m]")
    assert abs(plan.impact_energy_loss) < 1e-8
    # the pre-impact velocity already is the post-impact one: the toe arrives at rest
    jac = contact_jacobian(robot.model, robot.data, plan.flight.q[-1], robot.toe_ids[1])
    assert_close(jac @ plan.flight.v[-1], 0.0, 1e-9, "swing toe velocity at touch-down")
    assert_close(plan.v_minus, plan.v_plus, 1e-9, "v- = v+")


def test_implicit_derivatives_agree_with_finite_differences(com_result):
    s = com_result.plan.stance
    h = s.t[1] - s.t[0]
    for name, low, high, tol in (("v", s.q, s.v, 1e-5), ("a", s.v, s.a, 1e-4), ("j", s.a, s.j, 1e-2)):
        fd = (low[2:] - low[:-2]) / (2 * h)
        scale = max(1.0, np.abs(high).max())
        assert_close(
            high[1:-1] / scale, fd / scale, tol, f"COM-anchored stance {name} vs central difference", s.t[1:-1]
        )


def test_hip_solves_the_implicit_equation_to_machine_precision(robot):
    from biped_hill.stance import com_anchored_hip as _com_anchored_hip
    from biped_hill.template import solve_template

    tpl = solve_template(GaitParams().template, robot.mass)
    t = np.linspace(0.0, tpl.t_stance, 57)
    x, z = _com_anchored_hip(robot, tpl, np.radians(66.0), t)
    from biped_hill import jets
    from biped_hill.stance import legs_from_hip as _legs_from_hip

    q = _legs_from_hip(robot, jets.Jet(x.d[:1]), jets.Jet(z.d[:1]), np.radians(66.0), tpl.params.r0)
    cx, cz = com_jet(robot.chain, q)
    px, pz = tpl.stance_state(t)
    assert_close(np.stack([cx.value, cz.value]), np.stack([px.value, pz.value]), 1e-13, "c(E) - p")


@pytest.mark.parametrize("anchor", ["hip", "com"])
def test_closed_form_checks_hold_for_both_anchors(robot, anchor):
    r = run_gait(GaitParams(anchor=anchor), robot=robot, sampling=Sampling(samples=1600))
    s = r.summary
    assert s.cot_f == pytest.approx(s.cot_joint, rel=1e-9)
    stiff = muscle_layer(
        robot=robot,
        planned=plan_gait(robot=robot, gait=GaitParams(anchor=anchor), sampling=Sampling(samples=400)),
        hill=HillParams(k1=0.0, c1=0.0, k2=1e9),
    )
    assert stiff.summary.cot_fh == pytest.approx(stiff.summary.cot_f, rel=1e-4)
    st, f = r.plan.stance, r.stance.forces
    work = signed_work(st.t, -np.sum(f.tension * f.kinematics.dx_m, axis=1))
    m, d = robot.model, robot.data
    e = [pin.computeKineticEnergy(m, d, st.q[i], st.v[i]) + pin.computePotentialEnergy(m, d, st.q[i]) for i in (0, -1)]
    assert work == pytest.approx(e[1] - e[0], rel=1e-6)
    for i in range(0, len(st.t), 200):
        pin.centerOfMass(m, d, st.q[i], st.v[i], st.a[i])
        assert_close(r.dynamics.grf[i], (robot.mass * (d.acom[0] - GRAVITY))[[0, 2]], 1e-8, f"GRF at t={st.t[i]:.4f}")
        tau = pin.rnea(m, d, st.q[i], st.v[i], st.a[i])
        assert_close(
            tau,
            pin.crba(m, d, st.q[i]) @ st.a[i] + pin.nonLinearEffects(m, d, st.q[i], st.v[i]),
            1e-9,
            f"rnea identity at t={st.t[i]:.4f}",
        )
    assert_close(r.dynamics.flight.base_residual, 0.0, 1e-7, "flight base rows")


def test_com_anchored_gait_is_reproduced_by_forward_dynamics(robot):
    r = run_gait(GaitParams(anchor="com"), robot=robot)
    v = verify_gait(robot=robot, result=r)
    for name, lv in v.levels.items():
        assert lv.passed, name
        assert lv.touchdown_kind == "tangential" and abs(lv.touchdown_time_error) < 1e-12
        assert abs(lv.impact_energy_loss) < 1e-6


def test_gait_command_reports_the_anchor_and_the_impulse(capsys):
    for anchor in ("hip", "com"):
        assert main(["gait", "--json", "--anchor", anchor, "--samples", "200"]) == 0
        out = json.loads(capsys.readouterr().out)
        assert out["anchor"] == anchor and len(out["touchdown_impulse"]) == 2
        if anchor == "hip":
            assert out["touchdown_impulse"][1] < -0.1  # the ground would have to pull
        else:
            assert max(abs(x) for x in out["touchdown_impulse"]) < 1e-8


def test_sweep_with_the_com_anchor(tmp_path, capsys):
    assert (
        main(
            [
                "sweep",
                "--out",
                str(tmp_path),
                "--anchor",
                "com",
                "--theta-knee",
                "84",
                "--samples",
                "100",
                "--jobs",
                "1",
                "--json",
            ]
        )
        == 0
    )
    json.loads(capsys.readouterr().out)
    from biped_hill.sweep import read_netcdf

    ds = read_netcdf(tmp_path / "sweep.nc")
    assert ds.attrs["anchor"] == "com"
    assert abs(float(ds.touchdown_impulse_z.sel(theta_knee=84.0))) < 1e-8


def test_resume_keeps_the_anchor_of_the_interrupted_sweep(tmp_path):
    from biped_hill.sweep import SweepGrid, resume_sweep, run_sweep

    grid = SweepGrid.from_degrees(theta_knee=(66.0, 84.0), l_ex=(0.15,))
    full = run_sweep(grid, Sampling(samples=60), jobs=1, anchor="com")
    run_sweep(
        SweepGrid.from_degrees(theta_knee=(66.0, 84.0), l_ex=(0.15,)),
        Sampling(samples=60),
        jobs=1,
        checkpoint=tmp_path,
        anchor="com",
    )
    (tmp_path / "task-0001-000000000.npz").unlink()  # as if interrupted before the last task
    resumed = resume_sweep(tmp_path, jobs=1)
    assert resumed.dataset.attrs["anchor"] == "com"
    assert resumed.dataset.identical(full.dataset)
