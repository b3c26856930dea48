"""The point-mass template: path conditions, ODE, symmetry, leg force."""

import numpy as np
import pytest

from biped_hill import jets
from biped_hill.errors import PlanError
from biped_hill.params import TemplateParams
from biped_hill.template import solve_template

from conftest import assert_close

P = TemplateParams()


@pytest.fixture(scope="module")
def tpl():
    return solve_template(P, 66.0)


def test_sanity_values(tpl):
    a2, a1, a0 = tpl.coefficients
    assert a2 == pytest.approx(-2.47587, abs=5e-6)
    assert a1 == pytest.approx(0.703651, abs=5e-7)
    assert a0 == pytest.approx(0.728590, abs=5e-7)
    assert tpl.t_stance == pytest.approx(0.201369, abs=5e-7)
    assert tpl.t_flight == pytest.approx(0.101937, abs=5e-7)
    assert tpl.step_length == pytest.approx(0.885654, abs=5e-7)


def test_path_meets_touchdown_position_slope_and_curvature(tpl):
    x0 = jets.Jet([[P.x0]])
    f, f1, f2 = tpl.path(x0)
    assert_close(f.value, P.z0, 1e-14, "z(x0)")
    assert_close(f1.value, P.zd0 / P.xd0, 1e-14, "z'(x0)")
    assert_close(f2.value * P.xd0**2, -P.g, 1e-12, "z''(x0) xd0^2")
    x, z = tpl.stance_state([0.0])
    assert_close([x.value[0], z.value[0]], [P.x0, P.z0], 1e-12, "initial hip position")
    assert_close([x.d[1][0], z.d[1][0]], [P.xd0, P.zd0], 1e-12, "initial hip velocity")
    assert_close([x.d[2][0], z.d[2][0]], [0.0, -P.g], 1e-12, "initial hip acceleration")


def test_takeoff_mirrors_touchdown(tpl):
    x, z = tpl.stance_state([tpl.t_stance])
    assert_close(x.value[0], -P.x0, 1e-10, "take-off x")
    assert_close(z.value[0], P.z0, 1e-10, "take-off z")
    assert_close(x.d[1][0], P.xd0, 1e-9, "take-off xdot")
    assert_close(z.d[1][0], -P.zd0, 1e-9, "take-off zdot")
    # the stance is time-symmetric about mid-stance
    t = np.linspace(0, tpl.t_stance, 41)
    xa, za = tpl.stance_state(t)
    xb, zb = tpl.stance_state(tpl.t_stance - t)
    assert_close(xa.value, -xb.value, 1e-9, "x(t) = -x(t_s - t)", t)
    assert_close(za.value, zb.value, 1e-9, "z(t) = z(t_s - t)", t)


def test_leg_force_zero_at_touchdown_and_takeoff_positive_between(tpl):
    t = np.linspace(0, tpl.t_stance, 201)
    f = tpl.leg_force(t)
    assert_close(f[[0, -1]], 0.0, 1e-6, "leg force at touch-down and take-off")
    assert np.all(f[1:-1] > 0), "the massless leg pushes throughout stance"


def test_leg_force_is_along_the_leg(tpl):
    """x'' and z'' + g are in the ratio x : z (force along toe->mass), i.e. the ODE holds."""
    t = np.linspace(0, tpl.t_stance, 51)
    x, z = tpl.stance_state(t)
    assert_close(x.d[2] * z.value, (z.d[2] + P.g) * x.value, 1e-9, "x'' z - (z'' + g) x", t)


def test_jerk_agrees_with_finite_differences(tpl):
    t = np.linspace(0.02, tpl.t_stance - 0.02, 9)
    h = 1e-5
    xp, zp = tpl.stance_state(t + h)
    xm, zm = tpl.stance_state(t - h)
    x, z = tpl.stance_state(t)
    assert_close(x.d[3], (xp.d[2] - xm.d[2]) / (2 * h), 1e-4, "x jerk vs FD", t)
    assert_close(z.d[3], (zp.d[2] - zm.d[2]) / (2 * h), 1e-4, "z jerk vs FD", t)
    assert_close(x.d[2], (xp.d[1] - xm.d[1]) / (2 * h), 1e-6, "x accel vs FD", t)


def test_template_cot_converges(tpl):
    assert tpl.cot(4001) == pytest.approx(tpl.cot(2001), rel=1e-5)


def test_unreachable_takeoff_raises():
    # too slow for the curvature it must follow: the hip turns back and falls
    with pytest.raises(PlanError, match="reaches the ground"):
        solve_template(TemplateParams(xd0=0.5, zd0=-0.1), 66.0)
    # steep and slow: the path dives below the toe
    with pytest.raises(PlanError, match="reaches the ground"):
        solve_template(TemplateParams(r0=0.9, theta0=1.2, xd0=0.3, zd0=-3.0), 66.0)


def test_template_is_comparable_hashable_and_does_not_grow_attributes(tpl):
    import dataclasses

    before = set(vars(tpl))
    tpl.cot(2001)
    tpl.stance_state(np.linspace(0.0, tpl.t_stance, 17))
    assert set(vars(tpl)) == before, "the frozen template gained attributes"
    again = solve_template(tpl.params, tpl.mass, tpl.rtol)
    assert again == tpl and hash(again) == hash(tpl) and len({tpl, again}) == 1
    other = solve_template(dataclasses.replace(tpl.params, xd0=tpl.params.xd0 * 1.01), tpl.mass, tpl.rtol)
    assert other != tpl and tpl != "a template"
    assert repr(tpl).count("memo") == 0


def test_cot_pmb_follows_samples_only_when_asked(robot):
    from biped_hill.gait import plan_gait
    from biped_hill.params import PMB_SAMPLES, GaitParams, Sampling

    gait = GaitParams()
    default = plan_gait(robot=robot, gait=gait, sampling=Sampling(samples=60))
    assert PMB_SAMPLES == 2001 and Sampling(samples=60).pmb_count == 2001
    assert default.cot_pmb == default.plan.template.cot(2001)  # unchanged by --samples
    tied = plan_gait(robot=robot, gait=gait, sampling=Sampling(samples=60, pmb_samples=None))
    assert tied.cot_pmb == tied.plan.template.cot(60) and tied.cot_pmb != default.cot_pmb
    assert plan_gait(robot=robot, gait=gait, sampling=Sampling(samples=60, pmb_samples=4001)).cot_pmb == pytest.approx(
        default.cot_pmb, rel=1e-6
    )
    from biped_hill.errors import ParameterError

    with pytest.raises(ParameterError, match="pmb_samples"):
        Sampling(pmb_samples=3)
