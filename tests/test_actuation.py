"""Muscle arrangements: path kinematics against closed forms and Pinocchio, force sharing against its
optimality conditions, energy identities."""

import numpy as np
import pinocchio as pin
import pytest

from biped_hill.actuation import (
    JOINT_NAMES,
    Arrangement,
    SiteParams,
    arrangement,
    path_kinematics,
    share_forces,
)
from biped_hill.errors import ParameterError
from biped_hill.gait import plan_gait
from biped_hill.muscle import GeometryBatch
from biped_hill.params import GaitParams, Geometry, Sampling

from conftest import assert_close

SAMPLING = Sampling(samples=150)


@pytest.fixture(scope="module")
def planned(robot):
    return plan_gait(robot=robot, gait=GaitParams(), sampling=SAMPLING)


def _phases(planned):
    return ((planned.plan.stance, planned.dynamics.stance), (planned.plan.flight, planned.dynamics.flight))


# ---------------------------------------------------------------------------- the closed-form oracle
# MODEL.md section 3, written out here (and only here): muscle i spans the joint coordinate
# MUSCLE_JOINT[i] of q, its triangle has sides L_ex and l about that joint and the angle
# alpha = beta - delta_k (knees) or phi_th + delta_h (hips), so x_m = sqrt(L_ex^2 + l^2 - 2 L_ex l cos alpha).
MUSCLE_JOINT = np.array([3, 2, 4, 5])  # knee_1, hip_1, hip_2, knee_2 in q
IS_KNEE = np.array([True, False, False, True])


def closed_form(robot, geo, tr):
    """Law-of-cosines lengths, rates and moment arms of the paper's four muscles, each (n, 4)."""
    le, l = geo.l_ex, robot.link_length
    alpha = tr.q[:, MUSCLE_JOINT] + np.where(IS_KNEE, -geo.delta_k, geo.delta_h)
    x = np.sqrt(le * le + l * l - 2.0 * le * l * np.cos(alpha))
    arm = le * l * np.sin(alpha) / x  # dx/dalpha
    curvature = (le * l * np.cos(alpha) - arm * arm) / x
    qd, qdd = tr.v[:, MUSCLE_JOINT], tr.a[:, MUSCLE_JOINT]
    return {
        "x_m": x,
        "dx_m": arm * qd,
        "ddx_m": curvature * qd * qd + arm * qdd,
        "moment_arm": arm,
        "dmoment_arm": curvature * qd,
    }


def test_single_arrangement_is_the_closed_form(robot, planned):
    """Path kinematics of the sites equal the law of cosines of MODEL.md section 3."""
    geo = Geometry.from_degrees(0.12, 165.0, 160.0)
    arr = arrangement("single", robot=robot, geometry=geo)
    for tr, _ in _phases(planned):
        kin = path_kinematics(robot, arr, tr.q, tr.v, tr.a)
        ref = closed_form(robot, geo, tr)
        assert_close(kin.x_m, ref["x_m"], 1e-12, "x_m", tr.t)
        assert_close(kin.dx_m, ref["dx_m"], 1e-11, "dx_m/dt", tr.t)
        assert_close(kin.ddx_m, ref["ddx_m"], 1e-9, "d2x_m/dt2", tr.t)
        cols = MUSCLE_JOINT - 2
        assert_close(kin.moment_arm[:, np.arange(4), cols], ref["moment_arm"], 1e-12, "moment arm", tr.t)
        assert_close(kin.dmoment_arm[:, np.arange(4), cols], ref["dmoment_arm"], 1e-11, "moment-arm rate", tr.t)
        off = kin.moment_arm.copy()
        off[:, np.arange(4), cols] = 0.0
        assert np.all(off == 0.0), "a single-joint muscle has a moment arm on another joint"


def test_single_sharing_is_the_exact_solve(robot, planned):
    geo = Geometry()
    arr = arrangement("single", robot=robot, geometry=geo)
    for tr, inv in _phases(planned):
        kin = path_kinematics(robot, arr, tr.q, tr.v, tr.a)
        t_ref = -inv.tau[:, MUSCLE_JOINT - 2] / closed_form(robot, geo, tr)["moment_arm"]
        for rule in ("exact", "min-tension2", "min-work"):
            sh = share_forces(kin, inv.tau, inv.dtau, arr.tension_only, rule)
            scale = np.max(np.abs(t_ref))
            assert_close(sh.tension / scale, t_ref / scale, 1e-9, f"single tensions ({rule})", tr.t)
            assert sh.feasible.all()


def pinocchio_sites(robot, arr):
    """A copy of the robot's Pinocchio model with a frame at each muscle site: (model, data,
    [(origin frame id, insertion frame id)] per muscle)."""
    from biped_hill.actuation import BODIES

    model = robot.model.copy()
    ids = []
    for muscle in arr.muscles:
        pair = []
        for site in (muscle.origin, muscle.insertion):
            joint = model.getJointId(BODIES[site.body])
            placement = pin.SE3(np.eye(3), np.array([float(site.x), 0.0, float(site.z)]))
            pair.append(model.addFrame(pin.Frame(f"site{len(ids)}_{len(pair)}", joint, placement, pin.OP_FRAME)))
        ids.append(pair)
    return model, model.createData(), ids


def pinocchio_moment_arms(robot, arr, q):
    """R = u . (J_insertion - J_origin) from Pinocchio frame Jacobians of frames added at the sites."""
    model, data, ids = pinocchio_sites(robot, arr)
    cols = [model.joints[model.getJointId(n)].idx_v for n in JOINT_NAMES]
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    out = np.zeros((len(ids), 4))
    for i, (a, b) in enumerate(ids):
        pa, pb = data.oMf[a].translation, data.oMf[b].translation
        u = (pb - pa) / np.linalg.norm(pb - pa)
        ja = pin.getFrameJacobian(model, data, a, pin.LOCAL_WORLD_ALIGNED)[:3]
        jb = pin.getFrameJacobian(model, data, b, pin.LOCAL_WORLD_ALIGNED)[:3]
        out[i] = (u @ (jb - ja))[cols]
    return out


@pytest.mark.parametrize("name", ["single", "antagonist", "biarticular"])
def test_moment_arms_equal_pinocchio_frame_jacobians(robot, planned, name):
    arr = arrangement(name, robot=robot, geometry=Geometry())
    tr = planned.plan.stance
    kin = path_kinematics(robot, arr, tr.q, tr.v, tr.a)
    for k in (0, 40, 90, len(tr.t) - 1):
        assert_close(kin.moment_arm[k], pinocchio_moment_arms(robot, arr, tr.q[k]), 1e-12, f"R ({name}) at sample {k}")


@pytest.mark.parametrize("name", ["antagonist", "biarticular"])
def test_rates_agree_with_finite_differences(robot, name):
    fine = plan_gait(robot=robot, gait=GaitParams(), sampling=Sampling(samples=2000))
    tr, inv = fine.plan.stance, fine.dynamics.stance
    arr = arrangement(name, robot=robot, geometry=Geometry())
    kin = path_kinematics(robot, arr, tr.q, tr.v, tr.a)
    h = tr.t[1] - tr.t[0]
    assert_close(kin.dx_m[1:-1], (kin.x_m[2:] - kin.x_m[:-2]) / (2 * h), 1e-5, "dx_m/dt", tr.t[1:-1])
    fd = (kin.moment_arm[2:] - kin.moment_arm[:-2]) / (2 * h)
    assert_close(kin.dmoment_arm[1:-1], fd, 1e-4, "dR/dt", tr.t[1:-1])
    assert_close(kin.dx_m, np.einsum("nmk,nk->nm", kin.moment_arm, tr.v[:, 2:]), 1e-12, "dx_m = R qd", tr.t)
    sh = share_forces(kin, inv.tau, inv.dtau, arr.tension_only)
    same = np.all(
        (sh.tension[2:] > 0) == (sh.tension[:-2] > 0), axis=-1
    )  # the active set does not switch across the difference
    fd_t = (sh.tension[2:] - sh.tension[:-2]) / (2 * h)
    scale = np.max(np.abs(sh.dtension))
    assert_close(sh.dtension[1:-1][same] / scale, fd_t[same] / scale, 1e-4, "dT/dt (min-tension2)")


@pytest.mark.parametrize("name", ["antagonist", "biarticular"])
def test_moment_arms_keep_one_sign_over_the_paper_grid(robot, name):
    geos = GeometryBatch(np.array([0.10, 0.15, 0.20]), np.radians(175.0), np.radians(155.0))
    arr = arrangement(name, robot=robot, geometry=geos)
    for anchor in ("hip", "com"):
        for tk in (30.0, 48.0, 66.0, 84.0):
            p = plan_gait(robot=robot, gait=GaitParams.from_degrees(tk, anchor=anchor), sampling=Sampling(samples=100))
            arms = np.concatenate(
                [path_kinematics(robot, arr, tr.q, tr.v, tr.a).moment_arm for tr, _ in _phases(p)], axis=-3
            )
            spans = np.any(arms != 0.0, axis=-3)  # (G, m, k): the joints each muscle spans
            pos, neg = np.all(arms > 0, axis=-3), np.all(arms < 0, axis=-3)
            bad = spans & ~(pos | neg)
            assert not bad.any(), f"{name}, anchor {anchor}, theta_knee {tk}: {np.argwhere(bad)} change sign"


@pytest.mark.parametrize("name", ["antagonist", "biarticular"])
@pytest.mark.parametrize("rule", ["min-tension2", "min-work"])
def test_sharing_produces_the_torques_with_tensions_only(robot, planned, name, rule):
    arr = arrangement(name, robot=robot, geometry=Geometry())
    for tr, inv in _phases(planned):
        kin = path_kinematics(robot, arr, tr.q, tr.v, tr.a)
        sh = share_forces(kin, inv.tau, inv.dtau, arr.tension_only, rule)
        assert sh.feasible.all(), f"{name} {rule}: no tensions at t = {tr.t[~sh.feasible][:3]}"
        tau = -np.einsum("nmk,nm->nk", kin.moment_arm, sh.tension)
        assert_close(tau, inv.tau, 1e-6 * np.max(np.abs(inv.tau)), f"tau = -R^T T ({name}, {rule})", tr.t)
        assert np.all(sh.tension >= -1e-9 * np.max(sh.tension)), "a tension-only muscle pushes"


@pytest.mark.parametrize("name", ["antagonist", "biarticular"])
def test_min_tension2_meets_its_optimality_conditions(robot, planned, name):
    """KKT: T = max(0, R lambda) for some lambda (the multipliers of the torque constraints)."""
    arr = arrangement(name, robot=robot, geometry=Geometry())
    tr, inv = planned.plan.stance, planned.dynamics.stance
    kin = path_kinematics(robot, arr, tr.q, tr.v, tr.a)
    sh = share_forces(kin, inv.tau, inv.dtau, arr.tension_only)
    R = kin.moment_arm
    active = sh.tension > 0
    for k in range(0, len(tr.t), 7):
        ra = R[k][active[k]]
        lam = np.linalg.lstsq(ra, sh.tension[k][active[k]], rcond=None)[0]  # T_A = R_A lambda
        assert_close(np.maximum(0.0, R[k] @ lam), sh.tension[k], 1e-6 * np.max(sh.tension[k]), f"KKT at sample {k}")


def test_min_work_is_never_above_min_tension2(robot, planned):
    arr = arrangement("biarticular", robot=robot, geometry=Geometry())
    tr, inv = planned.plan.stance, planned.dynamics.stance
    kin = path_kinematics(robot, arr, tr.q, tr.v, tr.a)
    power = {
        rule: np.sum(np.abs(share_forces(kin, inv.tau, inv.dtau, arr.tension_only, rule).tension * kin.dx_m), axis=-1)
        for rule in ("min-tension2", "min-work")
    }
    assert np.all(power["min-work"] <= power["min-tension2"] * (1 + 1e-7) + 1e-6), "min-work above min-tension2"
    assert np.sum(power["min-work"]) < np.sum(power["min-tension2"])


@pytest.mark.parametrize("rule", ["min-tension2", "min-work"])
def test_antagonist_muscle_power_is_the_joint_power(robot, planned, rule):
    """Single-joint antagonists: one muscle of each pair carries the torque, so sum |T dx_m| = sum |tau qd|."""
    arr = arrangement("antagonist", robot=robot, geometry=Geometry())
    for tr, inv in _phases(planned):
        kin = path_kinematics(robot, arr, tr.q, tr.v, tr.a)
        sh = share_forces(kin, inv.tau, inv.dtau, arr.tension_only, rule)
        muscle = np.sum(np.abs(sh.tension * kin.dx_m), axis=-1)
        joint = np.sum(np.abs(inv.tau * tr.v[:, 2:]), axis=-1)
        assert_close(muscle, joint, 1e-6 * np.max(joint), f"muscle-end vs joint power ({rule})", tr.t)


def test_no_tensions_for_a_torque_no_muscle_can_make_is_infeasible(robot, planned):
    full = arrangement("antagonist", robot=robot, geometry=Geometry())
    extensors = Arrangement("extensors", tuple(m for m in full.muscles if m.name.endswith("extensor")))
    tr, inv = planned.plan.stance, planned.dynamics.stance
    kin = path_kinematics(robot, extensors, tr.q, tr.v, tr.a)
    sh = share_forces(kin, inv.tau, inv.dtau, extensors.tension_only)
    # one extensor per joint: feasible exactly where every joint's torque is one an extensor pulls for
    arms = np.sum(kin.moment_arm, axis=-2)  # (n, 4): each joint's one extensor
    pulls = np.all(-inv.tau / arms >= 0.0, axis=-1)
    assert not sh.feasible.all()
    np.testing.assert_array_equal(sh.feasible, pulls)


def test_bad_names_are_parameter_errors(robot):
    with pytest.raises(ParameterError, match="arrangement"):
        arrangement("triple", robot=robot)
    with pytest.raises(ParameterError, match="reach"):
        SiteParams(reach=-1.0)
    kin = path_kinematics(
        robot, arrangement("single", robot=robot), np.zeros((2, 6)), np.zeros((2, 6)), np.zeros((2, 6))
    )
    with pytest.raises(ParameterError, match="sharing"):
        share_forces(kin, np.zeros((2, 4)), np.zeros((2, 4)), np.zeros(4, bool), "max-fun")


def test_arrangement_figure_draws_every_muscle_at_its_sites(robot):
    from biped_hill.actuation import site_positions
    from biped_hill.figures import fig_arrangements

    q = np.array([0.0, 0.75, 0.3, 1.0, -0.4, 0.8])
    axes = fig_arrangements(robot, q=q).get_axes()
    assert len(axes) == 3
    for ax, name in zip(axes, ("single", "antagonist", "biarticular"), strict=True):
        arr = arrangement(name, robot=robot, geometry=Geometry())
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert set(arr.names) <= set(labels)
        lines = {ln.get_label(): ln for ln in ax.get_lines()}
        ends = site_positions(robot, arr, q)
        kin = path_kinematics(robot, arr, q[None], np.zeros((1, 6)), np.zeros((1, 6)))
        for i, muscle in enumerate(arr.muscles):
            x, z = lines[muscle.name].get_data()
            assert np.hypot(np.diff(x), np.diff(z))[0] == pytest.approx(kin.x_m[0, i], rel=1e-12)
            np.testing.assert_allclose(np.c_[x, z], ends[i], atol=1e-15)


def test_min_tension2_on_random_problems_agrees_with_an_lp_and_a_qp():
    """Random 12 x 4 moment arms and torques: feasible exactly where an LP finds T >= 0 with
    R^T T = -tau, and where feasible the minimum of sum T^2 found by SLSQP."""
    from scipy.optimize import linprog, minimize

    from biped_hill.actuation import PathKinematics

    rng = np.random.default_rng(0)
    n = 600
    R, tau = rng.normal(size=(n, 12, 4)), rng.normal(size=(n, 4))
    only = np.ones(12, dtype=bool)
    kin = PathKinematics(np.ones((n, 12)), np.ones((n, 12)), np.zeros((n, 12)), R, np.zeros_like(R))
    sh = share_forces(kin, tau, np.zeros_like(tau), only)
    lp = np.array(
        [
            linprog(np.zeros(12), A_eq=R[i].T, b_eq=-tau[i], bounds=(0, None), method="highs").status == 0
            for i in range(n)
        ]
    )
    np.testing.assert_array_equal(sh.feasible, lp)
    assert 0 < (~lp).sum() < n
    for i in np.nonzero(lp)[0][:25]:
        cons = {"type": "eq", "fun": lambda x, i=i: R[i].T @ x + tau[i]}
        ref = minimize(lambda x: x @ x, np.ones(12), bounds=[(0, None)] * 12, constraints=[cons], method="SLSQP")
        assert sh.tension[i] @ sh.tension[i] <= ref.fun * (1 + 1e-6) + 1e-9, f"sample {i}: not the minimum"


def test_min_work_rates_agree_with_finite_differences_on_a_fixed_basis(robot):
    fine = plan_gait(robot=robot, gait=GaitParams(), sampling=Sampling(samples=2000))
    tr, inv = fine.plan.stance, fine.dynamics.stance
    arr = arrangement("biarticular", robot=robot, geometry=Geometry())
    kin = path_kinematics(robot, arr, tr.q, tr.v, tr.a)
    sh = share_forces(kin, inv.tau, inv.dtau, arr.tension_only, "min-work")
    basis = sh.tension > 1e-6 * np.max(sh.tension)
    same = np.all(basis[2:] == basis[:-2], axis=-1) & np.all(basis[1:-1] == basis[2:], axis=-1)
    assert same.sum() > 100
    h = tr.t[1] - tr.t[0]
    fd = (sh.tension[2:] - sh.tension[:-2]) / (2 * h)
    scale = np.max(np.abs(sh.dtension))
    assert_close(sh.dtension[1:-1][same] / scale, fd[same] / scale, 1e-4, "dT/dt (min-work)")


def test_min_work_by_basis_enumeration_is_the_lp_optimum(robot, planned):
    """Per sample, the enumerated basis solution equals HiGHS's optimum in muscle-end power (exact to
    rounding where HiGHS is held to its 1e-7 tolerance), never costs more with the 1e-9 tie-breaker,
    and the random 12 x 4 problems (495 bases: the HiGHS route) agree with one LP per sample."""
    from scipy.optimize import linprog

    from biped_hill.actuation import _min_work_bases, _min_work_highs

    arr = arrangement("biarticular", robot=robot, geometry=Geometry())
    tr, inv = planned.plan.stance, planned.dynamics.stance
    kin = path_kinematics(robot, arr, tr.q, tr.v, tr.a)
    legs = [np.arange(6), np.arange(6, 12)]  # the two independent groups: each leg's muscles and joints
    for mus, jts in zip(legs, ([0, 1], [2, 3]), strict=True):
        R, speed = kin.moment_arm[:, mus][:, :, jts], kin.dx_m[:, mus]
        t_enum, ok, rankless = _min_work_bases(R, inv.tau[:, jts], arr.tension_only[mus], speed)
        t_lp, ok_lp = _min_work_highs(R, inv.tau[:, jts], arr.tension_only[mus], speed)
        assert ok.all() and ok_lp.all() and not rankless.any()
        power = lambda t, s=speed: np.sum(t * np.abs(s), axis=-1)  # noqa: E731
        assert_close(power(t_enum), power(t_lp), 1e-9 * np.max(power(t_lp)), "min-work power", tr.t)
        cost = lambda t, s=speed: np.sum(t * (np.abs(s) + 1e-9), axis=-1)  # noqa: E731
        assert np.all(cost(t_enum) <= cost(t_lp) * (1 + 1e-12)), "enumeration above HiGHS"
        assert_close(np.einsum("nmk,nm->nk", R, t_enum), -inv.tau[:, jts], 1e-9 * np.max(np.abs(inv.tau)), "R^T T")
        assert np.all(t_enum >= -1e-9 * np.max(t_enum))
    rng = np.random.default_rng(1)
    n = 60
    R, tau, speed = rng.normal(size=(n, 12, 4)), rng.normal(size=(n, 4)), rng.normal(size=(n, 12))
    from biped_hill.actuation import PathKinematics

    kin = PathKinematics(np.ones((n, 12)), speed, np.zeros((n, 12)), R, np.zeros_like(R))
    sh = share_forces(kin, tau, np.zeros_like(tau), np.ones(12, dtype=bool), "min-work")
    for i in range(n):
        ref = linprog(np.abs(speed[i]) + 1e-9, A_eq=R[i].T, b_eq=-tau[i], bounds=(0, None), method="highs")
        assert sh.feasible[i] == (ref.status == 0), f"sample {i}: feasibility"
        if ref.status == 0:
            assert np.abs(speed[i]) @ sh.tension[i] == pytest.approx(np.abs(speed[i]) @ ref.x, rel=1e-7, abs=1e-9)
