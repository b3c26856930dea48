"""Guards for rule boundaries that mutation probes found unguarded: the documented parameter
ranges at their closed ends, the unphysical and friction rules, the strict toe rules next to
the contacts."""

import math

import numpy as np
import pytest

from biped_hill.errors import ParameterError
from biped_hill.feasibility import SLACK_MAX, UNPHYSICAL_REASON, friction_ratio, strict_plan_reasons, unphysical
from biped_hill.gait import muscle_layer, plan_gait
from biped_hill.muscle import GeometryBatch
from biped_hill.params import FeasibilityRules, GaitParams, Geometry, HillParams, Sampling

STRICT = FeasibilityRules(strict=True)


# ---------------------------------------------------------------------------- closed ends of the ranges
def test_extension_angles_of_180_deg_are_accepted_and_beyond_refused():
    """Geometry: theta_ex_knee, theta_ex_hip in (0, pi] (an extension straight on from its link)."""
    g = Geometry.from_degrees(0.15, 180.0, 180.0)
    assert g.delta_k == 0.0 and g.delta_h == 0.0
    assert len(GeometryBatch([0.15], [math.pi], [math.pi])) == 1
    for bad in (math.pi + 1e-9, 0.0):
        with pytest.raises(ParameterError, match="theta_ex_knee"):
            Geometry(0.15, bad, math.radians(155.0))
        with pytest.raises(ParameterError, match="theta_ex_hip"):
            GeometryBatch([0.15], [math.pi], [bad])


def test_zero_clearance_is_a_clearance_and_a_negative_one_is_refused():
    """GaitParams: clearance H >= 0 (0: the toe may touch the ground but not go through it)."""
    assert GaitParams(clearance=0.0).clearance == 0.0
    with pytest.raises(ParameterError, match="clearance"):
        GaitParams(clearance=-1e-9)


def test_eight_samples_per_phase_are_enough_and_seven_are_refused(robot):
    """Sampling: samples >= 8 (and pmb_samples >= 8); the smallest sampling plans a gait."""
    r = muscle_layer(
        robot=robot, planned=plan_gait(robot=robot, sampling=Sampling(samples=8)), sampling=Sampling(samples=8)
    )
    assert len(r.plan.stance.t) == len(r.plan.flight.t) == 8 and np.isfinite(r.summary.cot_fh)
    assert Sampling(pmb_samples=8).pmb_count == 8
    with pytest.raises(ParameterError, match="samples"):
        Sampling(samples=7)
    with pytest.raises(ParameterError, match="pmb_samples"):
        Sampling(pmb_samples=7)


# ---------------------------------------------------------------------------- the unphysical rule
def test_a_slack_length_beyond_the_bound_on_either_side_is_unphysical(robot):
    x_b0 = np.full((3, 4), 0.1)
    x_b0[1, 2], x_b0[2, 0] = SLACK_MAX * 1.5, -SLACK_MAX * 1.5
    assert unphysical(x_b0).tolist() == [False, True, True]
    planned = plan_gait(robot=robot, sampling=Sampling(samples=30))
    for x in (-50.0, 50.0):  # a tendon tens of metres long, pushed or pulled: no muscle of a biped
        s = muscle_layer(robot=robot, planned=planned, hill=HillParams(x_b0=x), sampling=Sampling(samples=30)).summary
        assert not s.feasible and UNPHYSICAL_REASON in s.infeasible_reasons, x
    assert muscle_layer(
        robot=robot, planned=planned, hill=HillParams(x_b0=0.1), sampling=Sampling(samples=30)
    ).summary.feasible


# ---------------------------------------------------------------------------- friction at an unloaded toe
def test_friction_ratio_of_an_unloaded_or_pulling_toe():
    """|GRF_x| / GRF_z; undefined (0) with no load at all; a sideways force without load needs
    infinite friction, and the strict rules reject it."""
    weight = 647.46
    grf = np.array([[3.0, 10.0], [0.0, 0.0], [5.0, 0.0], [1.0, -1.0], [-2.0, 4.0]])
    assert friction_ratio(grf, weight).tolist() == [0.3, 0.0, math.inf, math.inf, 0.5]
    n = len(grf)
    reasons = strict_plan_reasons(
        STRICT,
        np.full(2 * n, 0.05),
        np.linspace(0.0, 0.3, 2 * n),
        np.full(n, 0.05),
        np.linspace(0.15, 0.3, n),
        np.array([1.0, 0.5]),
        friction_ratio(grf, weight),
        np.linspace(0.0, 0.15, n),
    )
    assert reasons == ["friction ratio inf > mu = 1 (at t = 0.0750 s)"]


# ---------------------------------------------------------------------------- toes next to the contacts
def test_toes_below_the_ground_one_sample_away_from_a_contact_are_penetration():
    """Only the take-off sample (leg 1) and the touch-down sample (leg 2) are contacts."""
    n = 20
    t = np.linspace(0.0, 0.3, 2 * n)
    swing = np.full(2 * n, 0.05)
    swing[-1] = 0.0
    toe1 = np.full(n, 0.05)
    toe1[0] = 0.0
    args = dict(
        swing_toe_heights=swing,
        step_times=t,
        flight_toe1_heights=toe1,
        flight_times=t[n:],
        touchdown_impulse=np.array([1.0, 0.5]),
        friction=np.full(n, 0.3),
        stance_times=t[:n],
    )
    assert strict_plan_reasons(STRICT, **args) == []
    toe1[1] = -1e-3  # just after take-off
    swing[-2] = -2e-3  # just before the touch-down
    reasons = strict_plan_reasons(STRICT, **args)
    assert reasons == [
        f"swing toe (leg 2) before the planned touch-down below the ground (-0.002 m at t = {t[-2]:.4f} s)",
        f"stance toe (leg 1) after take-off below the ground (-0.001 m at t = {t[n + 1]:.4f} s)",
    ]
