"""The forward check of stiff muscles: an explicit integrator's diverged trial stages are counted and
named, never leaked as numpy warnings, and never accepted into the simulated state."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from biped_hill.gait import run_gait
from biped_hill.params import HillParams, Sampling
from biped_hill.verify import VerifySettings, verify_level
from biped_hill.verify.settings import SolverError, _Budget

# a compare optimum's tendon (k2 4.9e8 N/m, c1 13 N s/m: c1 / k2 = 3e-8 s) on the paper's gait
STIFF = HillParams(k2=4.9e8, c1=13.4)


@pytest.fixture(scope="module")
def stiff(robot):
    return run_gait(robot=robot, hill=STIFF, sampling=Sampling(samples=60))


def test_diverged_trial_stages_are_named_not_warned(robot, stiff):
    """DOP853's first too-long trial steps on the stiff tendon reach states of order 1e33, where a
    muscle's two sites round to one point (0 / 0 in its direction): numpy warned 'invalid value
    encountered in divide' from the path kinematics; now the failure names those stages."""
    settings = VerifySettings(max_evaluations=3000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any warning fails the test
        with pytest.raises(SolverError) as info:
            verify_level(robot, stiff, "contractile", settings)
    message = str(info.value)
    assert len(message.splitlines()) == 1, message
    assert "max_evaluations = 3000" in message and "--method Radau" in message, message
    assert "diverged to a right-hand side that is not finite, the first at t = " in message, message


def test_a_right_hand_side_that_is_never_finite_is_refused_naming_it():
    """Every step rejected: solve_ivp gives up, and the message says why (no warning either)."""
    budget = _Budget(VerifySettings(method="RK45"), "muscle-end")

    def rhs(t, y):
        return np.array([np.log(-1.0 - y[0] ** 2)])  # nan, with numpy's invalid-value warning

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(SolverError, match=r"solve_ivp failed .*trial stages? diverged"):
            budget.solve(rhs, (0.0, 1.0), np.array([0.0]))
    assert budget.diverged > 0 and budget.first_diverged == 0.0
