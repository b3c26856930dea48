"""Any muscle arrangement through one gait: energetics identities, limits, the forward check, gait.nc."""

import json

import numpy as np
import pytest
import xarray as xr

from biped_hill.cli import main
from biped_hill.gait import muscle_layer, plan_gait, run_gait
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling
from biped_hill.verify import verify_gait

from conftest import assert_close

SAMPLING = Sampling(samples=150)


@pytest.fixture(scope="module")
def planned(robot):
    return plan_gait(robot=robot, gait=GaitParams(), sampling=SAMPLING)


def layer(robot, planned, name="single", geometry=None, hill=None, sharing=None, rules=None):
    """The one muscle layer for the arrangement ``name`` (keywords as muscle_layer's)."""
    return muscle_layer(
        robot=robot, planned=planned, geometry=geometry, hill=hill, rules=rules, arrangement=name, sharing=sharing
    )


def test_single_layer_against_the_law_of_cosines_and_every_sharing_rule(robot, planned):
    """The paper's muscles through the one layer: tensions T = -tau / R with R of the law of cosines
    (the oracle of test_actuation), and the costs those tensions give by an independent quadrature;
    min-tension2 and min-work, which solve a QP/LP instead, agree with ``exact`` to 1e-9."""
    from test_actuation import MUSCLE_JOINT, closed_form

    geo, hill = Geometry.from_degrees(0.12, 165.0, 160.0), HillParams(k1=500.0, k2=5e4)
    ref = layer(robot, planned, geometry=geo, hill=hill)
    assert ref.sharing == "exact" and ref.arrangement.name == "single"
    work = 0.0
    for (tr, inv), pm in zip(
        ((planned.plan.stance, planned.dynamics.stance), (planned.plan.flight, planned.dynamics.flight)),
        (ref.stance, ref.flight),
        strict=True,
    ):
        cf = closed_form(robot, geo, tr)
        t_ref = -inv.tau[:, MUSCLE_JOINT - 2] / cf["moment_arm"]
        scale = np.max(np.abs(t_ref))
        assert_close(pm.forces.tension / scale, t_ref / scale, 1e-9, "T = -tau / R (law of cosines)", tr.t)
        power = np.abs(t_ref * cf["dx_m"])  # no sign change inside an interval matters at 1e-3 here
        work += float(np.sum(0.5 * np.diff(tr.t)[:, None] * (power[1:] + power[:-1])))
    assert ref.summary.work_f == pytest.approx(work, rel=1e-3), "W_F against a plain trapezoid of |T dx_m|"
    for rule in ("min-tension2", "min-work"):
        s = layer(robot, planned, "single", geo, hill, rule).summary
        for name in ("cot_f", "cot_fh", "f_max"):
            assert getattr(s, name) == pytest.approx(getattr(ref.summary, name), rel=1e-9), (rule, name)
        assert_close(s.peak_tension, ref.summary.peak_tension, 1e-9 * ref.summary.f_max, f"peak tensions ({rule})")
        assert_close(s.peak_fh, ref.summary.peak_fh, 1e-9 * ref.summary.f_max, f"peak F_h ({rule})")
        assert s.feasible == ref.summary.feasible and s.sharing == rule


def test_exact_sharing_refuses_an_arrangement_it_does_not_apply_to(robot, planned):
    from biped_hill.errors import ParameterError

    with pytest.raises(ParameterError, match="sharing = 'exact'.*exactly one push-pull muscle.*antagonist"):
        layer(robot, planned, "antagonist", sharing="exact")
    with pytest.raises(ParameterError, match="sharing = 'max-fun': must be one of exact, min-tension2, min-work"):
        run_gait(sampling=SAMPLING, robot=robot, sharing="max-fun")


@pytest.mark.parametrize("rule", ["min-tension2", "min-work"])
def test_antagonist_cot_f_is_the_joint_cot(robot, planned, rule):
    """Exact in time (the powers agree at every sample, test_actuation); the work integrals differ by
    the quadrature only (each muscle of a pair carries the torque part of the time), which must
    shrink at second order as the sampling is refined."""
    s = layer(robot, planned, "antagonist", sharing=rule).summary
    assert s.cot_f == pytest.approx(s.cot_joint, rel=2e-4)
    assert s.sharing_feasible and len(s.peak_tension) == 8
    assert min(s.peak_tension) >= 0.0  # tension-only
    if rule == "min-tension2":
        fine = layer(
            robot, plan_gait(robot=robot, gait=GaitParams(), sampling=Sampling(samples=600)), "antagonist"
        ).summary
        assert abs(fine.cot_f - fine.cot_joint) < abs(s.cot_f - s.cot_joint) / 8


def test_biarticular_min_work_is_at_most_the_joint_cot(robot, planned):
    """The bi-articular set contains the antagonists, whose min-work power is the joint power at every
    sample: the LP's optimum cannot be above it (and moving energy between joints takes it below)."""
    s2 = layer(robot, planned, "biarticular", sharing="min-tension2").summary
    sw = layer(robot, planned, "biarticular", sharing="min-work").summary
    assert sw.cot_f <= s2.cot_f
    assert sw.cot_f <= sw.cot_joint * (1 + 1e-7)
    assert sw.cot_f < 0.99 * sw.cot_joint


@pytest.mark.parametrize("name", ["single", "antagonist", "biarticular"])
def test_stiff_tendon_limit_per_arrangement(robot, planned, name):
    hill = HillParams(k1=0.0, k2=1e10, c1=0.0)
    s = layer(robot, planned, name, hill=hill).summary
    assert s.cot_fh == pytest.approx(s.cot_f, rel=1e-5), name


def test_forward_simulation_of_the_biarticular_arrangement_reproduces_the_plan(robot):
    """The verification drives the skeleton with tau = -R(q_sim)^T T_plan of all twelve muscles."""
    r = layer(robot, plan_gait(robot=robot), "biarticular")
    lv = verify_gait(robot=robot, result=r, levels="muscle-end").levels["muscle-end"]
    assert lv.passed, (lv.max_angle_error_stance, lv.max_angle_error_flight)
    assert max(lv.max_angle_error_stance, lv.max_angle_error_flight) < 1e-6


@pytest.mark.parametrize("args", [[], ["--arrangement", "biarticular"]])
def test_gait_out_writes_a_time_series_that_closes_the_torque_balance(tmp_path, capsys, args):
    assert main(["gait", "--samples", "80", "--out", str(tmp_path), "--json", *args]) == 0
    out = json.loads(capsys.readouterr().out)
    ds = xr.load_dataset(out["files"]["gait_nc"])
    assert set(ds.dims) == {"time", "muscle", "joint", "axis"}
    assert list(ds.joint.values) == ["hip_1", "knee_1", "hip_2", "knee_2"]
    assert ds.sizes["time"] == 160 and list(np.unique(ds.phase.values)) == ["flight", "stance"]
    for var in ("t", "q", "qd", "tau", "tension", "moment_arm", "x_m", "dx_m", "f_h", "x_a", "dx_a", "grf"):
        assert var in ds and "units" in ds[var].attrs, var
    tau = -(ds.moment_arm * ds.tension).sum("muscle")
    assert_close(tau.values, ds.tau.values, 1e-8 * float(np.abs(ds.tau).max()), "tau = -sum R T (gait.nc)")
    stance = ds.phase.values == "stance"
    assert np.isfinite(ds.grf.values[stance]).all() and np.isnan(ds.grf.values[~stance]).all()
    n = 12 if args else 4
    assert ds.sizes["muscle"] == n and len(out.get("muscles", [0] * 4)) == n


def test_gait_out_refuses_a_file_where_the_folder_goes(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("x")
    assert main(["gait", "--out", str(target)]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err


def test_reported_quantities_against_direct_computations(robot, planned):
    from biped_hill.muscle import tendon_strain

    hill = HillParams(x_a0=tuple([0.1] * 12))  # per-muscle values for twelve muscles
    r = layer(robot, planned, "biarticular", hill=hill)
    s = r.summary
    phases = [(planned.plan.stance.t, r.stance), (planned.plan.flight.t, r.flight)]
    strain = np.concatenate([tendon_strain(pm.forces.kinematics.x_m, pm.contractile.x_a, r.x_b0) for _, pm in phases])
    k = np.argmax(np.abs(strain), axis=0)
    assert_close(s.peak_strain, strain[k, np.arange(12)], 1e-12, "peak tendon strain")
    # the time in which each contractile element pushes, phase by phase: the pushing share of each
    # interval between samples, by the trapezoidal rule (half an interval per end sample)
    pushing, total = np.zeros(12), 0.0
    for t, pm in phases:
        for a in range(len(t) - 1):
            dt = t[a + 1] - t[a]
            pushing += 0.5 * dt * ((pm.contractile.f_h[a] < 0).astype(float) + (pm.contractile.f_h[a + 1] < 0))
            total += dt
    assert_close(s.fh_push_fraction, pushing / total, 1e-12, "fraction of the step with F_h < 0")
    assert r.x_b0.shape == (12,) and np.all(r.x_b0 > 0) and s.feasible


def test_unusable_slack_lengths_sign_changes_and_strict_rules_are_reasons(robot, planned):
    from biped_hill.params import FeasibilityRules

    table1 = layer(robot, planned, "antagonist").summary  # x_a0 = 0.25 m > some muscles
    assert not table1.feasible
    assert any("tendon slack length" in r and "hip_1_flexor" in r for r in table1.infeasible_reasons)
    strict = layer(robot, planned, "single", rules=FeasibilityRules(strict=True)).summary
    assert any("tendon strain" in r for r in strict.infeasible_reasons)
    # the paper's arrangement at a geometry whose knee moment arm changes sign: every rule, one verdict
    geo = Geometry.from_degrees(0.1, 155.0, 175.0)
    p30 = plan_gait(robot=robot, gait=GaitParams.from_degrees(30.0), sampling=SAMPLING)
    ref = layer(robot, p30, "single", geo).summary
    got = layer(robot, p30, "single", geo, sharing="min-tension2").summary
    assert not ref.feasible and not got.feasible
    assert got.infeasible_reasons == ref.infeasible_reasons
    knee = "muscle 4: moment arm changes sign or vanishes (|dx_m/dq| = "
    assert any(r.startswith(knee) for r in ref.infeasible_reasons), ref.infeasible_reasons


def test_a_sweep_of_an_arrangement_equals_its_gaits_one_by_one(robot, tmp_path, capsys):
    from biped_hill.sweep import PARTIAL, SweepGrid, resume_sweep, run_sweep

    grid = SweepGrid.from_degrees(
        theta_knee=(66.0, 84.0),
        l_ex=(0.12, 0.2),
        theta_ex_knee=(175.0,),
        theta_ex_hip=(155.0,),
        x_a0=(0.1,),
        arrangement="antagonist",
    )
    sweep = run_sweep(grid, SAMPLING, jobs=1, checkpoint=tmp_path / PARTIAL)
    ds = sweep.dataset
    assert ds.attrs["arrangement"] == "antagonist" and ds.sizes["muscle"] == 8
    assert list(ds.muscle.values)[:2] == ["hip_1_extensor", "hip_1_flexor"]
    for tk in grid.to_dict()["theta_knee"]:  # the Dataset's labels, deg
        p = plan_gait(robot=robot, gait=GaitParams.from_degrees(tk), sampling=SAMPLING)
        for l_ex in grid.l_ex:
            s = layer(robot, p, "antagonist", Geometry.from_degrees(l_ex, 175.0, 155.0), HillParams(x_a0=0.1)).summary
            point = ds.sel(theta_knee=tk, L_ex=l_ex).isel(theta_ex_knee=0, theta_ex_hip=0, k1=0, k2=0, c1=0, x_a0=0)
            for var, want in (("COT_F", s.cot_f), ("COT_Fh", s.cot_fh), ("F_max", s.f_max)):
                assert float(point[var]) == pytest.approx(want, rel=1e-12), (var, tk, l_ex)
            assert bool(point.feasible) == s.feasible
            assert_close(point.peak_tension.values, s.peak_tension, 1e-9 * s.f_max, "peak tensions")
    # resumed from its checkpoint: the same numbers; a different arrangement is refused
    sorted((tmp_path / PARTIAL).glob("task-*.npz"))[0].unlink()
    again = resume_sweep(tmp_path / PARTIAL, jobs=1).dataset
    np.testing.assert_array_equal(again.COT_Fh.values, ds.COT_Fh.values)
    assert main(["sweep", "--resume", str(tmp_path), "--arrangement", "single"]) == 2
    assert "--arrangement" in capsys.readouterr().err


def test_replay_draws_every_muscle_of_an_arrangement(robot, planned, tmp_path):
    from biped_hill.replay import export_html, replay_frames

    r = layer(robot, planned, "biarticular")
    frames = replay_frames(r, robot, steps=2)
    assert frames.muscle_ends.shape[1:] == (12, 2, 2) and frames.tension.shape[1] == 12
    lengths = np.linalg.norm(frames.muscle_ends[0, :, 1] - frames.muscle_ends[0, :, 0], axis=-1)
    assert_close(lengths, r.stance.forces.kinematics.x_m[0], 1e-12, "muscle lengths drawn at the first frame")
    path = export_html(r, tmp_path / "arr.html", robot=robot)
    assert path.stat().st_size > 10_000
