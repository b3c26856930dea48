"""The whole-phase sharing ``pull-only`` (issue 24): tension-only contractile elements that only pull.

Oracles: the Hill law written out here (F_h = T - k1 (x_a - x_a0) - c1 dx_a/dt with x_a = x_m - x_b0 -
T/k2), the derivative by ``np.gradient`` (independent of the rule's difference matrix), and the same
QP solved by scipy's SLSQP on a tiny instance.
"""

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from biped_hill.actuation import PathModel, arrangement, sharing_rule
from biped_hill.actuation.pull_only import difference_matrix, pull_only_step, solve_qp
from biped_hill.errors import ParameterError
from biped_hill.gait import plan_gait, run_gait
from biped_hill.gait.layer import muscle_forces
from biped_hill.params import GaitParams, HillParams, Sampling

HILL = HillParams(x_a0=0.05)


@pytest.fixture(scope="module")
def gaits(robot):
    """The bi-articular gait at the paper's optimum under min-work and pull-only (60 samples a phase)."""
    s = Sampling(samples=60)
    return {
        rule: run_gait(hill=HILL, sampling=s, robot=robot, arrangement="biarticular", sharing=rule)
        for rule in ("min-work", "pull-only")
    }


def test_difference_matrix_is_np_gradient():
    t = np.cumsum(np.r_[0.0, np.random.default_rng(1).uniform(0.5, 1.5, 20)])
    f = np.sin(t)
    np.testing.assert_allclose(difference_matrix(t) @ f, np.gradient(f, t, edge_order=2), rtol=1e-12, atol=1e-12)


def test_pull_only_pulls_meets_the_torques_and_is_continuous(gaits):
    r = gaits["pull-only"]
    for name, pm, inv, tr in (
        ("stance", r.stance, r.dynamics.stance, r.plan.stance),
        ("flight", r.flight, r.dynamics.flight, r.plan.flight),
    ):
        T, kin = pm.forces.tension, pm.forces.kinematics
        tau = -np.einsum("nmk,nm->nk", kin.moment_arm, T)
        np.testing.assert_allclose(tau, inv.tau, atol=1e-9, err_msg=f"torques ({name})")
        assert T.min() >= -1e-6, f"T < 0 ({name}): {T.min()} N at sample {np.unravel_index(T.argmin(), T.shape)}"
        dT = np.gradient(T, tr.t, axis=0, edge_order=2)
        np.testing.assert_allclose(pm.forces.dtension, dT, atol=1e-6, err_msg=f"dT/dt is T's derivative ({name})")
        x_a = kin.x_m - r.x_b0 - T / 3e4
        f_h = T - 1e3 * (x_a - 0.05) - 10.0 * (kin.dx_m - dT / 3e4)
        assert f_h.min() >= -1e-6, f"F_h < 0 ({name}): {f_h.min()} N at {np.unravel_index(f_h.argmin(), f_h.shape)}"
    assert r.summary.feasible and max(r.summary.fh_push_impulse) < 1e-6
    # min-work pushes: the 84 % of the step for hamstring_2, now an impulse
    push = dict(zip(r.arrangement.names, gaits["min-work"].summary.fh_push_impulse, strict=True))
    assert push["hamstring_2"] > 1.0, push


def test_pull_only_tensions_do_not_jump(robot):
    """Continuity on the grid: the largest |dT/dt| does not grow with the sampling (a jump between
    samples would make it grow with n)."""
    peaks = []
    for n in (40, 80):
        r = run_gait(
            hill=HILL, sampling=Sampling(samples=n), robot=robot, arrangement="biarticular", sharing="pull-only"
        )
        peaks.append(max(np.max(np.abs(pm.forces.dtension)) for pm in (r.stance, r.flight)))
    assert peaks[1] < 1.5 * peaks[0], f"max |dT/dt| {peaks} N/s at 40 and 80 samples"


def _tiny(robot, n=10):
    planned = plan_gait(robot=robot, gait=GaitParams(), sampling=Sampling(samples=n))
    arr = arrangement("biarticular", robot=robot)
    kin = PathModel(robot, arr).kinematics(planned.plan.stance.q, planned.plan.stance.v, planned.plan.stance.a)
    return planned, arr, kin


def test_pull_only_is_the_qps_optimum_by_its_kkt_conditions(robot):
    """The stance of a 10-sample bi-articular gait with a given slack length: its KKT
    conditions (matrices built here: np.gradient for d/dt, the Hill law written out): the torques met,
    T >= 0 and F_h >= 0, and the objective's gradient a combination of the equality rows and of the
    active constraints' gradients with non-negative multipliers (optimal: the QP is convex)."""
    planned, arr, kin = _tiny(robot)
    hill = HillParams(x_a0=0.05, x_b0=0.1, k1=3e3, c1=30.0)
    tau, t = planned.dynamics.stance.tau, planned.plan.stance.t
    (T, *_), *_ = pull_only_step([kin], [tau], [t], arr.tension_only, hill, arr.mirror)
    n, m = T.shape
    w = np.gradient(t)  # trapezoid weights: t_{k+1} - t_{k-1} over 2, halved at the ends
    w[0], w[-1] = (t[1] - t[0]) / 2, (t[-1] - t[-2]) / 2

    Dt = np.gradient(np.eye(n), t, axis=0, edge_order=2)  # d/dt on the samples, by np.gradient
    # F_h = T - k1 (x_m - x_b0 - T/k2 - x_a0) - c1 (dx_m - dT/k2), linear in the (n m) tensions
    lin = np.kron(np.eye(n), np.eye(m)) * (1 + 3e3 / 3e4) + np.kron(Dt, np.eye(m)) * (30.0 / 3e4)
    const = (-3e3 * (kin.x_m - 0.1 - 0.05) - 30.0 * kin.dx_m).ravel()
    E = np.zeros((n * 4, n * m))  # torques: sum_i R[k, i, j] T[k, i] = -tau[k, j]
    for k in range(n):
        E[4 * k : 4 * k + 4, m * k : m * k + m] = kin.moment_arm[k].T

    def f_h(x):
        return lin @ x + const

    W = np.repeat(w, m)
    x = T.ravel()
    assert np.max(np.abs(E @ x + tau.ravel())) < 1e-9 and f_h(x).min() >= -1e-6 and x.min() >= -1e-9
    # KKT: 2 W T = E^T y + sum over active constraints of lambda (their gradients), lambda >= 0
    scale = float(np.max(np.abs(x)))
    active_t = np.nonzero(x <= 1e-6 * scale)[0]
    active_f = np.nonzero(f_h(x) <= 1e-6 * scale)[0]
    basis = np.hstack([E.T, np.eye(n * m)[:, active_t], lin[active_f].T])
    lo = np.r_[np.full(E.shape[0], -np.inf), np.zeros(len(active_t) + len(active_f))]
    fit = lsq_linear(basis, 2 * W * x, bounds=(lo, np.inf), tol=1e-14, lsmr_tol="auto")
    assert len(active_f) > 0, "no F_h constraint is active: the instance does not test the pull-only rows"
    rel = np.linalg.norm(basis @ fit.x - 2 * W * x) / np.linalg.norm(2 * W * x)
    assert rel < 1e-6, f"KKT stationarity residual {rel:.3g} (relative)"


def test_solve_qp_reports_an_infeasible_problem():
    # x >= 1 and x <= 0
    x, ok = solve_qp(
        np.eye(1), np.zeros(1), np.zeros((0, 1)), np.zeros(0), np.array([[-1.0], [1.0]]), np.array([-1.0, 0.0])
    )
    assert not ok


def test_pull_only_needs_one_hill_parameter_set(robot):
    planned, arr, _ = _tiny(robot)
    rule = sharing_rule("pull-only")
    assert rule.needs_hill and not sharing_rule("min-work").needs_hill
    with pytest.raises(ParameterError, match="Hill parameters"):
        muscle_forces(robot, planned, arr, "pull-only")
    with pytest.raises(ParameterError, match="physical"):
        muscle_forces(robot, planned, arr, "pull-only", HillParams(convention="paper"))
    with pytest.raises(ParameterError, match="slack"):
        muscle_forces(robot, planned, arr, "pull-only", HillParams(slack="strain"))
