"""Any muscle arrangement through one gait: energetics identities, limits, the forward check, gait.nc."""

import json

import numpy as np
import pytest
import xarray as xr

from biped_hill.cli import main
from biped_hill.gait import arrangement_layer, muscle_layer, plan_gait
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling
from biped_hill.verify import verify_gait

from conftest import assert_close

SAMPLING = Sampling(samples=150)


@pytest.fixture(scope="module")
def planned(robot):
    return plan_gait(robot, GaitParams(), SAMPLING)


def test_single_through_the_arrangement_layer_gives_todays_numbers(robot, planned):
    geo, hill = Geometry.from_degrees(0.12, 165.0, 160.0), HillParams(k1=500.0, k2=5e4)
    ref = muscle_layer(robot, planned, geo, hill, SAMPLING).summary
    for rule in ("min-tension2", "min-work"):
        got = arrangement_layer(robot, planned, "single", geo, hill, rule)
        s = got.summary
        for name in ("cot_f", "cot_fh", "f_max"):
            assert getattr(s, name) == pytest.approx(getattr(ref, name), rel=1e-9), name
        assert_close(s.peak_tension, ref.peak_tension, 1e-9 * ref.f_max, "peak tensions")
        assert_close(s.peak_fh, ref.peak_fh, 1e-9 * ref.f_max, "peak F_h")
        assert s.feasible == ref.feasible


@pytest.mark.parametrize("rule", ["min-tension2", "min-work"])
def test_antagonist_cot_f_is_the_joint_cot(robot, planned, rule):
    """Exact in time (the powers agree at every sample, test_actuation); the work integrals differ by
    the quadrature only (each muscle of a pair carries the torque part of the time), which must
    shrink at second order as the sampling is refined."""
    s = arrangement_layer(robot, planned, "antagonist", sharing=rule).summary
    assert s.cot_f == pytest.approx(s.cot_joint, rel=2e-4)
    assert s.sharing_feasible and len(s.peak_tension) == 8
    assert min(s.peak_tension) >= 0.0  # tension-only
    if rule == "min-tension2":
        fine = arrangement_layer(robot, plan_gait(robot, GaitParams(), Sampling(samples=600)), "antagonist").summary
        assert abs(fine.cot_f - fine.cot_joint) < abs(s.cot_f - s.cot_joint) / 8


def test_biarticular_min_work_is_at_most_the_joint_cot(robot, planned):
    """The bi-articular set contains the antagonists, whose min-work power is the joint power at every
    sample: the LP's optimum cannot be above it (and moving energy between joints takes it below)."""
    s2 = arrangement_layer(robot, planned, "biarticular", sharing="min-tension2").summary
    sw = arrangement_layer(robot, planned, "biarticular", sharing="min-work").summary
    assert sw.cot_f <= s2.cot_f
    assert sw.cot_f <= sw.cot_joint * (1 + 1e-7)
    assert sw.cot_f < 0.99 * sw.cot_joint


@pytest.mark.parametrize("name", ["single", "antagonist", "biarticular"])
def test_stiff_tendon_limit_per_arrangement(robot, planned, name):
    hill = HillParams(k1=0.0, k2=1e10, c1=0.0)
    s = arrangement_layer(robot, planned, name, hill=hill).summary
    assert s.cot_fh == pytest.approx(s.cot_f, rel=1e-5), name


def test_forward_simulation_of_the_biarticular_arrangement_reproduces_the_plan(robot):
    """The verification drives the skeleton with tau = -R(q_sim)^T T_plan of all twelve muscles."""
    r = arrangement_layer(robot, plan_gait(robot), "biarticular")
    lv = verify_gait(robot, r, levels="muscle-end").levels["muscle-end"]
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
    assert "--out" in capsys.readouterr().err
