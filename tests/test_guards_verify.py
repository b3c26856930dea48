"""Guards for the forward verification's verdict and reports (found unguarded by mutation probes)."""

import math

import pytest

from biped_hill.gait import muscle_layer, plan_gait
from biped_hill.params import GaitParams, Sampling
from biped_hill.verify import VerifySettings, verify_level


@pytest.fixture(scope="module")
def com_verified(robot):
    """The COM-anchored gait (impact-free, tangential touch-down) and its muscle-end verification."""
    sampling = Sampling(samples=60)
    r = muscle_layer(
        robot=robot, planned=plan_gait(robot=robot, gait=GaitParams(anchor="com"), sampling=sampling), sampling=sampling
    )
    return r, verify_level(robot, r, "muscle-end")


def test_a_level_passes_only_when_both_phases_are_within_the_target(robot, result):
    lv = verify_level(robot, result, "muscle-end")
    stance, flight = lv.max_angle_error_stance, lv.max_angle_error_flight
    assert lv.passed and max(stance, flight) < 1e-3
    assert abs(math.log10(flight / stance)) > 1.0, "the phases' errors must differ for the check to mean anything"
    between = math.sqrt(stance * flight)  # above one phase's error, below the other's
    tight = verify_level(robot, result, "muscle-end", VerifySettings(target=between))
    assert tight.max_angle_error_stance == pytest.approx(stance, rel=1e-6)
    assert tight.max_angle_error_flight == pytest.approx(flight, rel=1e-6)
    assert not tight.passed, f"stance error {stance:.3g}, flight error {flight:.3g}, target {between:.3g}"


def test_an_on_time_tangential_touchdown_has_no_early_reason(com_verified):
    r, lv = com_verified
    assert lv.touchdown_kind == "tangential"
    assert lv.touchdown_time == pytest.approx(r.plan.flight.t[-1], abs=1e-12)
    assert abs(lv.touchdown_time_error) < 1e-9
    assert lv.early_touchdown_reason is None


def test_a_stance_that_starts_unloaded_has_no_early_grf_zero(com_verified):
    """The impact-free touch-down starts with zero vertical reaction (the template's leg force
    is zero there) and the reaction stays positive until take-off: no premature lift-off."""
    r, lv = com_verified
    assert abs(r.summary.touchdown_grf[1]) < 1e-9 and lv.min_grf_z > -1e-9
    assert lv.first_grf_zero_time is None
