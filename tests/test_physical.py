"""Physically consistent gaits: swing-leg clearance, the first contact at the planned
touch-down, the strict feasibility rules and the --physical preset."""

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from biped_hill.cli import main
from biped_hill.contact import impact_map
from biped_hill.errors import ParameterError
from biped_hill.feasibility import strict_plan_reasons
from biped_hill.flight import FLIGHT_RISE
from biped_hill.gait import plan_gait, run_gait, score_geometries
from biped_hill.jets import bernstein_jet
from biped_hill.model import KNEE2
from biped_hill.muscle import GeometryBatch
from biped_hill.params import PHYSICAL, FeasibilityRules, GaitParams, Geometry, HillParams, Sampling
from biped_hill.plan import plan_step, swap_legs
from biped_hill.verify import verify_gait

H = 0.02
STRICT = FeasibilityRules(strict=True)
GOLDEN = Path(__file__).parent / "golden" / "default-gait.json"


@pytest.fixture(scope="module")
def physical(robot):
    """The --physical gait at the defaults (COM anchor, 2 cm clearance, strict rules)."""
    return run_gait(GaitParams(anchor="com", clearance=H), robot=robot, rules=STRICT)


def _plans(robot):
    return {
        (anchor, deg): plan_step(robot, GaitParams.from_degrees(deg, anchor=anchor, clearance=H))
        for anchor in ("hip", "com")
        for deg in (30.0, 84.0)
    }


@pytest.fixture(scope="module")
def plans(robot):
    return _plans(robot)


# ---------------------------------------------------------------------------- defaults
def test_defaults_give_the_golden_numbers(capsys):
    assert main(["gait", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key, ref in json.loads(GOLDEN.read_text()).items():
        np.testing.assert_allclose(out[key], ref, rtol=1e-9, atol=0.0, err_msg=key)
    assert out["clearance"] is None and out["rules"] == {"strict": False, "mu": 1.0, "max_strain": 0.1}


def test_default_rules_keep_the_paper_verdict(result):
    # the paper's optimum goes through the ground and needs a pulling impulse: reported, not rejected
    assert result.summary.min_swing_toe_height < 0 and result.summary.touchdown_impulse[1] < 0
    assert result.summary.feasible and result.rules == FeasibilityRules()
    assert result.plan.added_flexion is None and result.plan.flight_lift is None


def test_bad_options_are_refused():
    with pytest.raises(ParameterError, match="clearance"):
        GaitParams(clearance=-0.01)
    with pytest.raises(ParameterError, match="mu"):
        FeasibilityRules(mu=0.0)
    with pytest.raises(ParameterError, match="max_strain"):
        FeasibilityRules(max_strain=float("nan"))
    with pytest.raises(ParameterError, match="strict"):
        FeasibilityRules(strict="yes")


@pytest.mark.parametrize("argv", [["--clearance", "-1"], ["--mu", "0"], ["--max-strain", "-0.1"]])
def test_cli_bad_values_exit_2_with_one_line(capsys, argv):
    assert main(["gait", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and argv[0].lstrip("-").replace("-", "_") in err


# ---------------------------------------------------------------------------- clearance
@pytest.mark.parametrize("key", [("hip", 30.0), ("hip", 84.0), ("com", 30.0), ("com", 84.0)])
def test_swing_toe_clears_h_at_every_stance_sample(robot, plans, key):
    plan = plans[key]
    n = len(plan.stance.t)
    assert np.min(plan.residuals.swing_toe_heights[:n]) >= H
    # it flexes beyond theta_knee, never less, and the hip->toe line stays mirrored
    beta = plan.stance.q[:, KNEE2]
    assert np.all(beta >= plan.params.theta_knee - 1e-12)
    np.testing.assert_allclose(beta - plan.params.theta_knee, plan.added_flexion[0], atol=1e-12)


def test_mirrored_leg_flexes_only_where_it_needs_and_vanishes_through_jerk_at_both_ends(plans):
    """At 84 deg the hip-anchored mirrored leg clears the ground at both ends of the stance:
    the addition is then zero with its rate, acceleration and jerk at touch-down and take-off."""
    d = plans[("hip", 84.0)].added_flexion
    assert np.max(d[0]) > 0.05  # the mirrored toe dips 14.6 mm below the ground: it must flex
    np.testing.assert_allclose(d[:, [0, -1]], 0.0, atol=1e-9)


@pytest.mark.parametrize("anchor", ["hip", "com"])
def test_added_flexion_is_continuous_through_jerk(robot, anchor):
    """Each derivative of the added flexion is the finite-difference derivative of the one
    below (a fine sampling), and the stance's swing knee carries them: exact through jerk."""
    plan = plan_step(robot, GaitParams(anchor=anchor, clearance=H), Sampling(samples=4001))
    t, d = plan.stance.t, plan.added_flexion
    for k in range(3):
        fd = np.gradient(d[k], t, edge_order=2)
        assert np.max(np.abs(fd - d[k + 1])) < 1e-5 * np.max(np.abs(d[k + 1])), k
    tr = plan.stance
    for k, arr in enumerate((tr.v, tr.a, tr.j), start=1):
        np.testing.assert_allclose(arr[:, KNEE2], d[k], atol=1e-9 * np.max(np.abs(d[k])))


def test_bernstein_jet_derivatives_are_exact():
    rng = np.random.default_rng(3)
    c = rng.normal(size=9)
    t = np.linspace(0.0, 0.3, 7)
    jet = bernstein_jet(c, t, 0.3).d
    # the same polynomial in the power basis
    from math import comb

    s = np.polynomial.Polynomial([0.0, 1 / 0.3])
    p = sum(ck * comb(8, k) * s**k * (1 - s) ** (8 - k) for k, ck in enumerate(c))
    for k in range(4):
        np.testing.assert_allclose(jet[k], p.deriv(k)(t), rtol=1e-9, atol=1e-9 * np.max(np.abs(p.deriv(k)(t))))


# ---------------------------------------------------------------------------- flight and touch-down
@pytest.mark.parametrize("deg", [30.0, 84.0])
def test_flight_keeps_both_toes_above_the_ground_until_the_planned_touchdown(plans, deg):
    plan = plans[("com", deg)]
    res = plan.residuals
    n = len(plan.flight.t)
    s = (plan.flight.t - plan.flight.t[0]) / plan.template.t_flight
    toe1, toe2 = res.flight_toe1_heights, res.swing_toe_heights[n:]
    ramp = lambda u: H * np.minimum(1.0, u / FLIGHT_RISE) ** 3  # noqa: E731
    assert np.all(toe1[1:-1] >= ramp(s[1:-1])) and np.all(toe1[1:] > 0)
    assert np.all(toe2[1:-1] >= ramp(1 - s[1:-1])) and np.all(toe2[:-1] > 0)
    # the planned touch-down is a contact: the toe on (L, 0), coming down onto it
    assert abs(toe2[-1]) < 1e-9 and np.max(np.abs(res.touchdown_toe_error)) < 1e-9
    assert np.all(np.diff(toe2[-n // 4 :]) < 0)
    assert plan.flight_lift is not None and np.all(plan.flight_lift > 0)


def test_clearance_keeps_periodicity_through_the_impact(robot, plans):
    for key in (("com", 84.0), ("com", 30.0), ("hip", 84.0)):
        plan = plans[key]
        L = plan.template.step_length
        q_next = swap_legs(plan.stance.q[0]).copy()
        q_next[0] += L
        np.testing.assert_allclose(plan.q_plus, q_next, atol=1e-15)
        np.testing.assert_allclose(plan.v_plus, swap_legs(plan.stance.v[0]), atol=1e-15)
        fq, fv = plan.flight.q[-1], plan.flight.v[-1]
        np.testing.assert_allclose(fq[2:], plan.q_plus[2:], atol=1e-10)  # link angles on target
        np.testing.assert_allclose(fv[2:], plan.v_minus[2:], atol=1e-9)
        # the lift leaves the quintics' end conditions as they are: take-off state and target accelerations
        np.testing.assert_allclose(plan.flight.a[-1, 2:], swap_legs(plan.stance.a[0])[2:], atol=1e-8)
        for arr in ("q", "v", "a"):
            np.testing.assert_allclose(getattr(plan.flight, arr)[0, 2:], getattr(plan.stance, arr)[-1, 2:], atol=1e-8)
        if key[0] == "com":  # exactly periodic: the impact of the flight's end state is the next start
            np.testing.assert_allclose(fq, plan.q_plus, atol=1e-10)
            after = impact_map(robot.model, robot.data, fq, fv, robot.toe_ids[1])
            np.testing.assert_allclose(after.v_plus, plan.v_plus, atol=1e-8)
            assert abs(after.energy_loss) < 1e-8 and np.max(np.abs(after.impulse)) < 1e-8


def test_a_touchdown_after_a_pulling_impulse_is_not_lifted(plans):
    """With the hip anchor the toe must come up through the ground at t_f: no flight lift can
    make the touch-down the first contact, and the quintics are left as they are."""
    plan = plans[("hip", 84.0)]
    assert plan.flight_lift is None and plan.touchdown_impulse[1] < 0


# ---------------------------------------------------------------------------- strict rules
def _clean_arrays():
    n = 20
    t = np.linspace(0, 0.3, 2 * n)
    swing = np.concatenate([np.full(2 * n - 1, 0.05), [0.0]])
    toe1 = np.concatenate([[0.0], np.full(n - 1, 0.05)])
    return dict(
        swing_toe_heights=swing,
        step_times=t,
        flight_toe1_heights=toe1,
        flight_times=t[n:],
        touchdown_impulse=np.array([1.0, 0.5]),
        friction=np.full(n, 0.3),
        stance_times=t[:n],
    )


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda a: a["swing_toe_heights"].__setitem__(7, -1e-3), "swing toe"),
        (lambda a: a["flight_toe1_heights"].__setitem__(3, -1e-3), "stance toe"),
        (lambda a: a["touchdown_impulse"].__setitem__(1, -0.1), "touch-down impulse pulls"),
        (lambda a: a["friction"].__setitem__(5, 1.2), "friction ratio 1.2 > mu = 1"),
    ],
)
def test_each_strict_plan_rule_fails_on_its_own(change, message):
    arrays = _clean_arrays()
    assert strict_plan_reasons(STRICT, **arrays) == []
    change(arrays)
    reasons = strict_plan_reasons(STRICT, **arrays)
    assert len(reasons) == 1 and message in reasons[0]
    assert strict_plan_reasons(FeasibilityRules(), **arrays) == []  # not without strict


def test_contacts_themselves_are_not_penetration():
    arrays = _clean_arrays()
    arrays["swing_toe_heights"][-1] = -1e-3  # the planned touch-down sample
    arrays["flight_toe1_heights"][0] = -1e-3  # the take-off sample
    assert strict_plan_reasons(STRICT, **arrays) == []


def test_paper_gait_breaks_the_ground_and_impulse_rules(robot):
    r = run_gait(robot=robot, rules=STRICT)
    text = " | ".join(r.summary.infeasible_reasons)
    assert not r.summary.feasible
    assert "swing toe (leg 2) before the planned touch-down below the ground" in text
    assert "touch-down impulse pulls" in text


def test_friction_rule_rejects_a_gait_that_needs_more_than_mu(robot, physical):
    mu = 0.9 * physical.summary.max_friction_ratio
    r = run_gait(physical.gait, robot=robot, rules=replace(STRICT, mu=mu))
    assert any(f"> mu = {mu:g}" in x for x in r.summary.infeasible_reasons)
    assert not any("friction" in x for x in physical.summary.infeasible_reasons)


def test_strain_rule_uses_the_tendon_strain_and_a_stiff_tendon_passes(robot, physical):
    """Table 1's soft tendon (k2 = 30 kN/m) stretches about 53 %: rejected. With k2 = 1 MN/m
    the --physical gait at the defaults passes every rule."""
    # the strict rules also reject the held torso and the crouched knee (issue 25): the body's reasons
    body = [x for x in physical.summary.infeasible_reasons if "held torso" in x or "stance knee" in x]
    assert len(body) == 2
    reasons = [x for x in physical.summary.infeasible_reasons if x not in body]
    assert reasons and all("tendon strain" in x or "fibre strain" in x for x in reasons)
    st = physical.stance
    strain = (st.forces.kinematics.x_m - st.contractile.x_a - physical.x_b0) / physical.x_b0
    k = int(np.argmax(strain[:, 0]))
    assert f"muscle 1: tendon strain {strain[k, 0]:.4g} > 0.1" in reasons[0]
    # T / (k2 x_b0) is the same number
    assert strain[k, 0] == pytest.approx(st.forces.tension[k, 0] / (3e4 * physical.x_b0[0]), rel=1e-9)
    # the fibre rule (issue 24) off: under the role slack the hip fibres strain 54-56 % whatever k2
    loose = run_gait(physical.gait, robot=robot, rules=replace(STRICT, max_strain=1.0, max_fibre_strain=1e5))
    assert list(loose.summary.infeasible_reasons) == body
    stiff = run_gait(physical.gait, hill=HillParams(k2=1e6), robot=robot, rules=replace(STRICT, max_fibre_strain=1e5))
    assert list(stiff.summary.infeasible_reasons) == body


def test_sweep_scoring_applies_the_same_strict_rules(robot, physical):
    planned = plan_gait(robot=robot, gait=physical.gait)
    geos = [Geometry(), Geometry.from_degrees(0.2, 165.0, 165.0)]
    batch = GeometryBatch(*(np.array([getattr(g, n) for g in geos]) for n in ("l_ex", "theta_ex_knee", "theta_ex_hip")))
    for hill in (HillParams(), HillParams(k2=1e6)):
        sc = score_geometries(robot, planned, batch, hill, rules=STRICT)
        for i, g in enumerate(geos):
            one = run_gait(physical.gait, g, hill, robot=robot, rules=STRICT)
            assert bool(sc.feasible[i]) == one.summary.feasible
            assert sc.strain_fails[i].any() == any("tendon strain" in x for x in one.summary.infeasible_reasons)


# ---------------------------------------------------------------------------- the preset, CLI, verification
def test_physical_gait_json_meets_the_issue(capsys):
    assert main(["gait", "--physical", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["anchor"] == PHYSICAL["anchor"] and out["clearance"] == PHYSICAL["clearance"]
    assert out["rules"]["strict"] is True
    assert out["min_stance_swing_toe_height"] >= 0.02
    assert out["min_swing_toe_height"] > -1e-12  # the flight ends with the toe on the ground
    assert out["touchdown_impulse"][1] >= -1e-9
    # the strict rules (issue 25): the tendons stretch too far and the stance knee crouches
    reasons = out["infeasible_reasons"]
    assert out["feasible"] is False and all("tendon strain" in r or "stance knee" in r for r in reasons)
    assert sum("stance knee" in r for r in reasons) == 1 and any("tendon strain" in r for r in reasons)
    assert main(["gait", "--physical", "--k2", "1e6", "--json"]) == 0
    stiff = json.loads(capsys.readouterr().out)
    assert stiff["feasible"] is False and len(stiff["infeasible_reasons"]) == 1
    assert "stance knee" in stiff["infeasible_reasons"][0]


def test_verification_of_the_physical_gait_lands_on_the_plan(robot, physical):
    verification = verify_gait(robot=robot, result=physical)
    t_f_end = physical.plan.flight.t[-1]
    for lv in verification.levels.values():
        assert lv.touchdown_time is not None
        assert abs(lv.touchdown_time - t_f_end) <= 1e-3
        assert math.hypot(*lv.touchdown_toe_error) <= 5e-3
        assert lv.passed


def test_every_command_takes_the_physical_options(capsys):
    from biped_hill.cli import build_parser

    parser = build_parser()
    for command in ("gait", "verify", "sweep", "reproduce", "optimize", "replay"):
        args = parser.parse_args([command, "--physical", "--clearance", "0.03", "--mu", "0.8", "--max-strain", "0.2"])
        assert args.physical and args.clearance == 0.03 and args.mu == 0.8 and args.max_strain == 0.2


def test_verify_cli_physical(capsys):
    assert main(["verify", "--physical", "--level", "muscle-end", "--json"]) == 0
    lv = json.loads(capsys.readouterr().out)["levels"]["muscle-end"]
    assert abs(lv["touchdown_time_error"]) <= 1e-3 and math.hypot(*lv["touchdown_toe_error"]) <= 5e-3


def test_optimize_reports_the_verdict_of_its_rules(capsys):
    fast = ["--maxiter", "2", "--popsize", "3", "--json"]
    assert main(["optimize", *fast]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["feasible"] is True and out["infeasible_reasons"] == []  # the paper's two rules
    assert main(["optimize", "--physical", *fast]) == 0
    out = json.loads(capsys.readouterr().out)
    assert isinstance(out["feasible"], bool)
    assert out["feasible"] == (out["infeasible_reasons"] == [])


def test_report_physical_column_names_the_optimum_and_the_reasons():
    from biped_hill.analysis.grid import rejection_reasons
    from biped_hill.report import check_trends, physical_blocks, to_markdown
    from biped_hill.sweep import SweepGrid, run_sweep

    few = Sampling(samples=60)
    grid = dict(theta_knee=(66.0, 84.0), l_ex=(0.15, 0.2))
    # the fibre rule (issue 24) off: under the sweep's role slack the hip fibres strain beyond 50 %
    preset = dict(anchor="com", clearance=0.02, rules=replace(STRICT, max_fibre_strain=1e5))
    study = run_sweep(SweepGrid.from_degrees(**grid), few, jobs=1)
    soft = run_sweep(SweepGrid.from_degrees(**grid), few, jobs=1, **preset)
    stiff = run_sweep(SweepGrid.from_degrees(k2=(1e6,), **grid), few, jobs=1, **preset)
    md = to_markdown(physical_blocks(study, soft), Path("."))
    assert soft.n_feasible == 0 and "none feasible" in md and "tendon strain above the limit" in md
    # stiff tendons under the strict rules: the sweep's held torso needs a torque and its stance knee crouches
    md = to_markdown(physical_blocks(study, stiff), Path("."))
    assert stiff.n_feasible == 0 and "the held torso needs an external torque" in md and "stance knee flexes" in md
    assert not any("; " in r for r, _ in rejection_reasons(stiff.dataset)), "a reason split in two"
    # the paper's rules on the preset's plan: the column names the optimum and its trends
    plain = run_sweep(SweepGrid.from_degrees(k2=(1e6,), **grid), few, jobs=1, anchor="com", clearance=0.02)
    o, stiff = plain.optimum, plain
    md = to_markdown(physical_blocks(study, plain), Path("."))
    assert o is not None and "{:g} deg, {:g} m".format(*o.point[:2]) in md and f"{o.cot_fh:.3f}" in md
    for trend in check_trends(stiff.dataset):
        assert f"| {trend.claim} |" in md and trend.verdict in md


def test_physical_refuses_the_hip_anchor(capsys):
    assert main(["gait", "--physical", "--anchor", "hip"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--anchor hip" in err
