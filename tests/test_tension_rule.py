"""Issue 27 item 1: a moment arm that comes close to zero without changing sign asks a tension no
muscle could give; the verdict calls it infeasible (max_tension body weights, every rule set and
arrangement), naming the muscle, the time and the tension, while the paper's sweeps do not move."""

import numpy as np
import pytest

from biped_hill.errors import ParameterError
from biped_hill.gait import muscle_layer, plan_gait, score_geometries
from biped_hill.muscle import GeometryBatch
from biped_hill.params import FeasibilityRules, GaitParams, Geometry, HillParams, Sampling

SAMPLING = Sampling(samples=400)
# the issue's gait: muscle 2's moment arm on the hip falls to about 1e-6 m/rad without changing sign
NEAR_ZERO = Geometry.from_degrees(0.1, 155.0, 175.0)


@pytest.fixture(scope="module")
def planned372(robot):
    return plan_gait(GaitParams.from_degrees(37.2), SAMPLING, robot=robot)


def test_near_vanishing_moment_arm_is_infeasible_with_muscle_time_and_tension(robot, planned372):
    r = muscle_layer(robot=robot, planned=planned372, geometry=NEAR_ZERO)
    weight = planned372.weight
    assert abs(r.summary.f_max) > 1e4 * weight, f"F_max {r.summary.f_max:.4g} N: not the issue's gait"
    assert not r.summary.feasible, f"F_max {r.summary.f_max:.4g} N called feasible"
    why = [w for w in r.summary.infeasible_reasons if "tension" in w]
    assert len(why) == 1 and why[0].startswith("muscle 2: tension -1.084e+08 N at t = "), why
    assert "3000 body weights" in why[0], why
    assert r.verdict.tension.tolist() == [False, True, False, False], r.verdict.tension


def test_the_rule_is_relative_to_the_weight_and_equals_its_closed_form(robot, planned372):
    """Over a batch of geometries and for every arrangement, the mask is |peak T| > max_tension M g
    for the muscles whose moment arms pass their sign rule, and it is the muscle layer's verdict."""
    geos = GeometryBatch(
        np.array([0.10, 0.15, 0.20]), np.radians([155.0, 175.0, 165.0]), np.radians([175.0, 155.0, 155.0])
    )
    for name, hill in (
        ("single", HillParams()),
        ("antagonist", HillParams(x_a0=0.05)),
        ("biarticular", HillParams(x_a0=0.05)),
    ):
        for bw in (1.0, 3.0, 3000.0):
            rules = FeasibilityRules(max_tension=bw)
            sc = score_geometries(robot, planned372, geos, hill, rules=rules, arrangement=name)
            v = sc.verdict
            want = (np.abs(sc.peak_tension) > bw * planned372.weight) & ~np.any(v.moment_arm, axis=-1)
            assert np.array_equal(v.tension, want), f"{name} at {bw} body weights: {v.tension} != {want}"
            if bw == 1.0:
                assert want.any(), f"{name}: no muscle above one body weight, the test proves nothing"
            assert np.array_equal(v.tension_peak, sc.peak_tension), f"{name}: tension_peak != peak_tension"
            for g in range(len(geos)):
                one = muscle_layer(
                    robot=robot, planned=planned372, geometry=geos.geometry(g), hill=hill, rules=rules, arrangement=name
                )
                assert bool(one.summary.feasible) == bool(v.feasible[g]), f"{name} g={g} {bw} BW"


def test_max_tension_is_checked():
    for bad in (0.0, -1.0, float("nan"), "x"):
        with pytest.raises(ParameterError, match="max_tension"):
            FeasibilityRules(max_tension=bad)


def test_the_issues_sweep_flips_its_nine_rows_and_no_other(robot):
    """sweep --theta-knee 30:84:16: 9 rows of 1e7-1e8 N were feasible; now none above the limit is."""
    from biped_hill.sweep import SweepGrid, run_sweep

    grid = SweepGrid.from_degrees(theta_knee=tuple(np.linspace(30.0, 84.0, 16)))
    ds = run_sweep(grid=grid, jobs=1).dataset
    fe = ds["feasible"].values.astype(bool)
    f = ds["F_max"].values
    assert int(fe.sum()) == 399, f"{int(fe.sum())} feasible, not 408 - 9"
    assert np.all(f[fe] < 3000 * 66.0 * 9.81), f"feasible F_max up to {np.nanmax(f[fe]):.4g} N"
