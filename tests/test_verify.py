"""Forward verification: the planned muscle inputs reproduce the plan, and the check can fail."""

import json

import numpy as np
import pinocchio as pin
import pytest

from biped_hill.cli import main
from biped_hill.errors import ParameterError
from biped_hill.gait import run_gait
from biped_hill.params import HillParams
from biped_hill.verify import VerifySettings, simulate_flight, verify_gait, verify_level

from conftest import assert_close

TARGET = 1e-3


@pytest.fixture(scope="module")
def verification(robot, result):
    return verify_gait(robot=robot, result=result)


def test_free_flight_with_zero_inputs_conserves_energy_and_com_is_ballistic(robot):
    rng = np.random.default_rng(5)
    q0 = np.concatenate([[0.0, 1.0], rng.uniform(-1, 1, 4)])
    v0 = rng.normal(size=6) * 2
    settings = VerifySettings(rtol=1e-11, atol=1e-12)
    sol = simulate_flight(robot, q0, v0, 0.5, settings=settings)
    m, d = robot.model, robot.data
    energy = np.array(
        [pin.computeKineticEnergy(m, d, y[:6], y[6:]) + pin.computePotentialEnergy(m, d, y[:6]) for y in sol.y.T]
    )
    assert_close(energy, energy[0], 1e-7 * abs(energy[0]), "mechanical energy in free flight", sol.t)
    pin.centerOfMass(m, d, q0, v0)
    c0, vc0 = d.com[0].copy(), d.vcom[0].copy()
    for i, (t, y) in enumerate(zip(sol.t, sol.y.T, strict=True)):
        pin.centerOfMass(m, d, y[:6], y[6:])
        expected = c0 + vc0 * t + 0.5 * np.array([0, 0, -9.81]) * t**2
        assert_close(d.com[0], expected, 1e-8, f"ballistic COM at sample {i} (t = {t:.3f} s)")


@pytest.mark.parametrize("level", ["muscle-end", "contractile"])
def test_both_levels_reproduce_the_plan_at_the_defaults(verification, level):
    lv = verification.levels[level]
    assert lv.passed
    assert lv.max_angle_error_stance < TARGET, lv.max_angle_error_stance
    assert lv.max_angle_error_flight < TARGET, lv.max_angle_error_flight
    assert lv.max_hip_error < 1e-4
    assert lv.touchdown_time is not None and lv.impact_energy_loss > 0.0
    assert lv.min_grf_z > 0.0 and lv.first_grf_zero_time is None


def test_simulated_touchdown_matches_the_planned_swing_toe_crossing(robot, result, verification):
    """The plan's own swing toe crosses the ground before t_f (its touch-down impulse pulls):
    the simulation finds the crossing where the plan has it."""
    from biped_hill import jets
    from biped_hill.model import frame_jet

    f = result.plan.flight
    z = frame_jet(robot.model, robot.chain, robot.toe_ids[1], jets.Jet(f.q[None]))[1].value
    k = np.nonzero((z[:-1] > 0) & (z[1:] <= 0))[0][0]
    t_cross = f.t[k] + (f.t[k + 1] - f.t[k]) * z[k] / (z[k] - z[k + 1])
    lv = verification.levels["muscle-end"]
    assert lv.touchdown_time == pytest.approx(t_cross, abs=1e-6)


def test_scaled_tensions_push_the_error_past_the_target(robot, result):
    for level in ("muscle-end", "contractile"):
        lv = verify_level(robot, result, level, VerifySettings(tension_scale=1.05))
        assert not lv.passed
        assert max(lv.max_angle_error_stance, lv.max_angle_error_flight) > TARGET


def test_tightening_the_tolerance_does_not_change_the_verdict(robot, result, verification):
    tight = VerifySettings(rtol=1e-12, atol=1e-13)
    for level, lv in verification.levels.items():
        again = verify_level(robot, result, level, tight)
        assert again.passed == lv.passed
        assert again.max_angle_error_stance == pytest.approx(lv.max_angle_error_stance, abs=1e-8)
    bad = verify_level(robot, result, "muscle-end", VerifySettings(rtol=1e-12, atol=1e-13, tension_scale=1.05))
    assert not bad.passed


def test_continuous_parallel_group_cannot_follow_the_takeoff_jump(robot, result):
    """Without the take-off impulse the planned jump of T is unreachable: the error shows it."""
    lv = verify_level(robot, result, "contractile", VerifySettings(takeoff_jump=False))
    assert lv.max_angle_error_stance < 1e-8
    assert lv.max_angle_error_flight > 10 * verify_level(robot, result, "contractile").max_angle_error_flight
    assert np.all(lv.takeoff_fh_impulse == 0.0)


def test_zero_damping_is_refused_before_anything_runs(robot):
    r = run_gait(hill=HillParams(c1=0.0), robot=robot)
    with pytest.raises(ParameterError, match="c1 = 0.0: must be > 0 for the contractile"):
        verify_gait(robot=robot, result=r)
    # the muscle-end level needs no damping
    assert verify_level(robot, r, "muscle-end").passed


def test_bad_settings_are_parameter_errors():
    with pytest.raises(ParameterError, match="rtol"):
        VerifySettings(rtol=0.0)
    with pytest.raises(ParameterError, match="method"):
        VerifySettings(method="Euler")


def test_verify_command_json_and_plot(capsys, tmp_path):
    plot = tmp_path / "angles.png"
    assert main(["verify", "--json", "--level", "both", "--plot", str(plot)]) == 0
    out = json.loads(capsys.readouterr().out)
    for level in ("muscle-end", "contractile"):
        d = out["levels"][level]
        for key in (
            "max_angle_error_stance",
            "max_angle_error_flight",
            "max_hip_error",
            "touchdown_time_error",
            "impact_energy_loss",
        ):
            assert key in d
        assert d["passed"] is True
    assert plot.stat().st_size > 10_000


def test_verify_command_zero_damping_exits_2(capsys):
    assert main(["verify", "--c1", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "c1" in err[0]


def test_verification_plot_axes(robot, result, verification):
    from biped_hill.figures import plot_verification

    fig = plot_verification(result, verification)
    axes = fig.get_axes()
    assert len(axes) == 4
    assert [ax.get_title() for ax in axes] == [
        "hip 1 (phi_th1)",
        "knee 1 (beta_1)",
        "hip 2 (phi_th2)",
        "knee 2 (beta_2)",
    ]
    assert len(axes[0].get_lines()) >= 3  # plan + two simulated levels


def _crossings_by_loop(robot, plan, tol=1e-6):
    """The plan's swing-toe ground crossings in flight, sample by sample (the oracle)."""
    heights = []
    for q in plan.flight.q:
        pin.framesForwardKinematics(robot.model, robot.data, q)
        heights.append(robot.data.oMf[robot.toe_ids[1]].translation[2])
    t, down, up = plan.flight.t, None, None
    for k in range(1, len(t) - 1):
        if down is None and heights[k - 1] >= -tol and heights[k] < -tol:
            down = t[k - 1] + (t[k] - t[k - 1]) * heights[k - 1] / (heights[k - 1] - heights[k])
        elif down is not None and heights[k - 1] < -tol and heights[k] >= -tol:
            up = t[k - 1] + (t[k] - t[k - 1]) * heights[k - 1] / (heights[k - 1] - heights[k])
            break
    return heights[0], down, up


@pytest.mark.parametrize("theta_knee, l_ex, knee", [(84.0, 0.15, 175.0), (66.0, 0.20, 165.0)])
def test_early_touchdown_reason_names_the_plans_own_crossing(capsys, robot, theta_knee, l_ex, knee):
    """At 66 deg the plan's swing toe starts the flight below the ground, rises above it and comes
    down again: the reason must give that crossing, the one the simulation lands at."""
    from biped_hill.cli import main
    from biped_hill.params import GaitParams, Geometry
    from biped_hill.verify import planned_ground_crossings

    r = run_gait(GaitParams.from_degrees(theta_knee), Geometry.from_degrees(l_ex, knee, 155.0), robot=robot)
    start, down, up = _crossings_by_loop(robot, r.plan)
    c = planned_ground_crossings(robot, r.plan)
    assert c.start_height == pytest.approx(start, abs=1e-12)
    assert c.down == pytest.approx(down, abs=1e-12) and (c.up is None) == (up is None)
    if up is not None:
        assert c.up == pytest.approx(up, abs=1e-12)
    v = verify_gait(robot=robot, result=r, levels="muscle-end")
    lv = v.levels["muscle-end"]
    assert v.planned_first_contact_time == c.down
    assert lv.touchdown_time == pytest.approx(c.down, abs=1e-6)
    assert f"reaches the ground at t = {c.down:.4f} s" in lv.early_touchdown_reason
    assert "the simulation lands there" in lv.early_touchdown_reason
    assert ("below the ground" in lv.early_touchdown_reason.split(";")[0]) == (start < 0)
    args = ["verify", "--theta-knee", str(theta_knee), "--l-ex", str(l_ex), "--theta-ex-knee", str(knee)]
    assert main(args + ["--level", "muscle-end", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["planned_first_contact_time"] == pytest.approx(c.down)
    assert out["levels"]["muscle-end"]["early_touchdown_reason"] == lv.early_touchdown_reason
    assert out["planned_touchdown_time"] == pytest.approx(r.plan.flight.t[-1])
