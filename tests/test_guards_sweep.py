"""Guards for the sweep's records: each gait of a sweep holds the numbers and the verdict that
:func:`biped_hill.gait.run_gait` gives for the same gait (found unguarded by mutation probes)."""

import re

import numpy as np
import pytest

from biped_hill.gait import muscle_layer, plan_gait
from biped_hill.params import GaitParams, Geometry, Sampling
from biped_hill.sweep import SweepGrid, run_sweep

SMALL = Sampling(samples=60)
HIPS = (155.0, 175.0)  # at theta_knee 30 deg, 175 deg puts both hip muscles through a zero moment arm


@pytest.fixture(scope="module")
def pair(robot):
    """A two-gait sweep and the same two gaits from the gait pipeline."""
    grid = SweepGrid.from_degrees(theta_knee=(30.0,), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=HIPS)
    ds = run_sweep(grid, sampling=SMALL, jobs=1).dataset
    planned = plan_gait(robot=robot, gait=GaitParams.from_degrees(30.0), sampling=SMALL)
    gaits = [
        muscle_layer(robot=robot, planned=planned, geometry=Geometry.from_degrees(0.15, 175.0, h), sampling=SMALL)
        for h in HIPS
    ]
    return ds, gaits


def _at(ds, name, hip=None):
    v = ds[name].sel(theta_knee=30.0)
    if "theta_ex_hip" in v.dims:
        v = v.sel(theta_ex_hip=hip)
    return v.values.squeeze()


def test_sweep_residuals_are_those_of_the_gait(pair):
    ds, gaits = pair
    s = gaits[0].summary
    expected = {
        "takeoff_grf_z": s.takeoff_grf[1],
        "min_grf_z": s.min_grf_z,
        "min_swing_toe_height": s.min_swing_toe_height,
        "min_flight_toe1_height": s.min_flight_toe1_height,
        "touchdown_toe_error_x": s.touchdown_toe_error[0],
        "touchdown_toe_error_z": s.touchdown_toe_error[1],
        "touchdown_hip_error_z": s.touchdown_hip_error[1],
        "max_friction_ratio": s.max_friction_ratio,
    }
    for name, value in expected.items():
        assert float(_at(ds, name)) == pytest.approx(value, rel=1e-12, abs=1e-15), name
    # the take-off reaction is not the touch-down one (a swap would pass the comparison otherwise)
    assert abs(s.takeoff_grf[1] - s.touchdown_grf[1]) > 10.0


def test_sweep_verdict_and_reasons_name_the_muscles_the_gait_names(pair):
    ds, gaits = pair
    muscles = lambda text: sorted(int(m) for m in re.findall(r"muscle (\d): moment arm", text))  # noqa: E731
    for hip, gait in zip(HIPS, gaits, strict=True):
        s = gait.summary
        assert bool(_at(ds, "feasible", hip)) == s.feasible
        assert float(_at(ds, "F_max", hip)) == pytest.approx(s.f_max, rel=1e-12)
        assert float(_at(ds, "COT_Fh", hip)) == pytest.approx(s.cot_fh, rel=1e-12)
        np.testing.assert_allclose(_at(ds, "peak_tension", hip), s.peak_tension, rtol=1e-12)
        assert muscles(str(_at(ds, "infeasible_reasons", hip))) == muscles(" ".join(s.infeasible_reasons))
    assert not gaits[1].summary.feasible and muscles(" ".join(gaits[1].summary.infeasible_reasons)) == [2, 3]
