import os

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest  # noqa: E402

from biped_hill.gait import run_gait  # noqa: E402
from biped_hill.model import load_robot  # noqa: E402
from biped_hill.params import Sampling  # noqa: E402


@pytest.fixture(scope="session")
def robot():
    return load_robot()


@pytest.fixture(scope="session")
def result(robot):
    """The paper's optimum gait at the default sampling."""
    return run_gait(robot=robot)


@pytest.fixture(scope="session")
def fine_result(robot):
    """The paper's optimum at a fine sampling (for O(h^2) quadrature checks)."""
    return run_gait(robot=robot, sampling=Sampling(samples=1600))


def assert_close(actual, expected, tol, what, times=None):
    """Assert |actual - expected| <= tol elementwise; the message names the quantity and the sample."""
    import numpy as np

    actual, expected = np.broadcast_arrays(np.asarray(actual, float), np.asarray(expected, float))
    err = np.abs(actual - expected)
    if not np.all(err <= tol):
        idx = np.unravel_index(np.nanargmax(np.where(np.isnan(err), np.inf, err)), err.shape)
        where = f" at sample {idx}" + (f" (t = {times[idx[0]]:.5f} s)" if times is not None else "")
        raise AssertionError(
            f"{what}: |error| {err[idx]:.3e} > {tol:.1e}{where}: got {actual[idx]!r}, expected {expected[idx]!r}"
        )


@pytest.fixture(autouse=True)
def _close_figures():
    """The figure functions return open Figures (never shown); close them after each test."""
    yield
    import sys

    if "matplotlib.pyplot" in sys.modules:
        sys.modules["matplotlib.pyplot"].close("all")
