"""The free torso (biped_hill.pitch): its angular-momentum balance, its periodicity, the free
model's inverse dynamics, and the model and option checks.

Oracles: Pinocchio's centroidal momentum of the free model (the planner computes H_com from
the planar chain's jets), Pinocchio's RNEA of the free model (the planner never calls it), the
template path (the centre of mass must stay on it) and the held plan (the free plan at zero
pitch inertia effect is not available, so the legs' plan is compared where it must agree).
"""

import numpy as np
import pinocchio as pin
import pytest

from biped_hill.contact import inverse_dynamics
from biped_hill.errors import ModelError, ParameterError
from biped_hill.gait import plan_gait, run_gait
from biped_hill.model import default_urdf_path, free_urdf_path, load_robot
from biped_hill.params import FeasibilityRules, GaitParams, HillParams
from biped_hill.pitch import PITCH, FreeModel, absolute_configuration, joint_configuration, swap_free
from biped_hill.plan import plan_step
from biped_hill.torso import AXIS

PHYSICAL_BODY = dict(anchor="com", clearance=0.02, leg_reference="hip")


@pytest.fixture(scope="module")
def free_gait(robot):
    return plan_gait(GaitParams(torso="free", **PHYSICAL_BODY), robot=robot)


@pytest.fixture(scope="module")
def pp(free_gait):
    return free_gait.plan.pitch


def pinocchio_h_com(free: FreeModel, tr) -> np.ndarray:
    out = np.empty(len(tr.t))
    for i in range(len(tr.t)):
        pin.computeCentroidalMomentum(free.model, free.data, tr.q[i], tr.v[i])
        out[i] = AXIS * free.data.hg.angular[1]
    return out


def test_h_com_is_constant_in_each_phase_by_pinocchio(pp):
    """Pinocchio's H_com of the free model's motion is the phase's constant to round-off."""
    for tr, h, phase in ((pp.stance, pp.h_com_stance, "stance"), (pp.flight, pp.h_com_flight, "flight")):
        dev = np.abs(pinocchio_h_com(pp.free, tr) - h)
        k = int(np.argmax(dev))
        assert dev[k] < 1e-11, f"H_com in {phase} off its constant {h:.6g} by {dev[k]:.3g} kg m^2/s at sample {k}"
    # impact-free touch-down (the --physical plan): one constant through the whole step
    assert abs(pp.h_com_stance - pp.h_com_flight) < 1e-10


def test_base_rows_of_rnea_vanish_in_flight_and_balance_the_ground_reaction_in_stance(pp):
    """The free model needs no base force or torque: flight RNEA's base rows (x, z, pitch) are zero
    to round-off; in stance they are J_base^T lambda with lambda the ground reaction."""
    m, d = pp.free.model, pp.free.data
    fl = pp.flight
    for i in range(0, len(fl.t), 7):
        b = pin.rnea(m, d, fl.q[i], fl.v[i], fl.a[i])
        assert np.max(np.abs(b[:3])) < 1e-9, f"flight sample {i}: base rows {b[:3]}"
    st = pp.stance
    inv = inverse_dynamics(m, d, st.q, st.v, st.a, frame_id=pp.free.toe_ids[0], n_base=3)
    weight = 66.0 * 9.81
    assert np.max(np.abs(inv.base_residual)) < 1e-11 * weight, "stance base rows not balanced by the toe force"
    # and that toe force is the template's leg force M (c'' - g): the COM is on the template path
    c = np.empty((len(st.t), 2))
    for i in range(len(st.t)):
        pin.centerOfMass(m, d, st.q[i], st.v[i], st.a[i])
        c[i] = d.acom[0][[0, 2]]
    assert np.allclose(inv.force, 66.0 * (c + [0.0, 9.81]), rtol=0, atol=1e-8 * weight)


def test_the_centre_of_mass_stays_on_the_template_path(pp, free_gait):
    """The hip makes room for the torso's pitch: the free model's COM is on the template path."""
    m, d = pp.free.model, pp.free.data
    px, pz = free_gait.plan.template.stance_state(pp.stance.t)
    com = np.array([pin.centerOfMass(m, d, q)[[0, 2]] for q in pp.stance.q])
    assert np.max(np.abs(com - np.stack([px.value, pz.value], -1))) < 1e-12


def test_the_pitch_is_periodic_with_the_legs_swapped(pp, free_gait):
    """p at the touch-down is p at the start; after the touch-down the state is the next start."""
    dp, dpd = pp.periodicity_error
    assert abs(dp) < 1e-12, f"pitch at touch-down - at start = {dp:.3g} rad"
    assert abs(dpd) < 1e-10, f"pitch rate after touch-down - at start = {dpd:.3g} rad/s"
    # the flight ends in the pre-touch-down state the free model's impact map asks for
    assert np.allclose(pp.flight.q[-1], pp.q_plus, rtol=0, atol=1e-9)  # q_plus: one step ahead, x + L
    assert np.allclose(pp.flight.v[-1], pp.v_minus, atol=1e-9)
    # the next start is this one with the legs swapped (the torso is shared)
    assert np.array_equal(swap_free(pp.q_plus)[2:], pp.stance.q[0, 2:])
    # the free initial pitch: a zero time-mean over the step
    t = np.concatenate([pp.stance.t, pp.flight.t])
    assert abs(np.trapezoid(pp.pitch, t)) < 1e-12
    # and p is the integral of its planned rate (Hermite's rule on the samples)
    p_int = pp.stance.q[0, PITCH] + np.concatenate(
        [[0.0], np.cumsum(0.5 * np.diff(pp.stance.t) * (pp.stance.v[1:, PITCH] + pp.stance.v[:-1, PITCH]))]
    )
    assert np.max(np.abs(p_int - pp.stance.q[:, PITCH])) < 1e-6  # the trapezoid's own O(h^2) error


def test_the_pitch_actually_moves(pp):
    """A real degree of freedom: the pitch spans a few degrees, its rate tens of degrees per second."""
    span = np.degrees(np.ptp(pp.pitch))
    assert 1.0 < span < 20.0, span
    assert np.max(np.abs(pp.pitch_rate)) > 0.1


def test_jets_h_com_is_pinocchios(pp):
    """The planner's H_com (planar chain jets) against Pinocchio's on states it did not plan."""
    rng = np.random.default_rng(3)
    free = pp.free
    q = rng.uniform(-0.5, 0.5, (5, 7))
    v = rng.uniform(-2.0, 2.0, (5, 7))
    from biped_hill import jets

    d = np.zeros((2, 5, 7))
    d[0], d[1] = q, v
    h = free.h_com(jets.Jet(d)).value
    for i in range(5):
        pin.computeCentroidalMomentum(free.model, free.data, q[i], v[i])
        assert h[i] == pytest.approx(AXIS * free.data.hg.angular[1], abs=1e-12)


def test_layouts_round_trip(pp):
    q7 = pp.stance.q[5]
    q6 = absolute_configuration(q7)
    assert q6[2] == q7[3] + q7[2] and q6[4] == q7[5] + q7[2]
    assert np.array_equal(joint_configuration(q7), q7[[0, 1, 3, 4, 5, 6]])


def test_free_gait_torques_are_the_free_models_and_no_torso_torque_is_left(free_gait):
    """The plan's trajectories are the joint coordinates (hips relative to the torso); the torso
    needs no external torque (TorsoLoad in the free model: round-off)."""
    plan = free_gait.plan
    assert np.array_equal(plan.stance.q, joint_configuration(plan.pitch.stance.q))
    assert free_gait.torso.peak < 1e-9
    assert abs(free_gait.torso.touchdown_impulse) < 1e-10
    assert free_gait.max_flight_base_residual < 1e-8


def test_strict_rules_judge_the_torso_and_the_knee(robot, free_gait):
    strict = FeasibilityRules(strict=True)
    held = plan_gait(GaitParams(**PHYSICAL_BODY), robot=robot)
    held_why = held.strict_reasons(strict)
    assert any("held torso needs an external torque" in x for x in held_why)
    free_why = free_gait.strict_reasons(strict)
    assert not any("torso" in x for x in free_why)
    # the upright posture still flexes the stance knee to 86 deg, beyond the 60 deg limit
    assert any("stance knee flexes to 86.0 deg" in x for x in free_why)
    # the paper's rules: none of these
    assert held.strict_reasons(FeasibilityRules()) == [] and free_gait.strict_reasons(FeasibilityRules()) == []


def test_free_torso_needs_the_com_anchor():
    with pytest.raises(ParameterError, match="torso"):
        GaitParams(torso="free")
    with pytest.raises(ParameterError, match="torso"):
        GaitParams(torso="loose", anchor="com")


def test_a_urdf_without_the_pitch_joint_is_refused_for_free(robot, tmp_path):
    copy = tmp_path / "mine.urdf"
    copy.write_text(default_urdf_path().read_text())
    mine = load_robot(copy)
    with pytest.raises(ModelError) as err:
        mine.free_torso_model()
    assert "base_pitch" in str(err.value) and "\n" not in str(err.value) and str(copy) in str(err.value)
    # the shipped model has its shipped variant
    assert robot.free_torso_model().nq == 7


def test_the_free_urdf_locked_is_the_shipped_model(robot):
    """biped5_free.urdf loads as the robot with the pitch locked at 0 (the same dynamics) and keeps its free model."""
    free = load_robot(free_urdf_path())
    assert free.pitch_model is not None and free.pitch_model.nq == 7
    rng = np.random.default_rng(0)
    q, v, a = (rng.uniform(-1, 1, 6) for _ in range(3))
    assert np.array_equal(pin.rnea(free.model, free.data, q, v, a), pin.rnea(robot.model, robot.data, q, v, a))


def test_held_plans_are_untouched(robot):
    """torso 'held' (the default) is the plan of plan_step as it is: no pitch."""
    g = GaitParams(**PHYSICAL_BODY)
    planned = plan_gait(g, robot=robot)
    assert planned.plan.pitch is None
    assert np.array_equal(planned.plan.stance.q, plan_step(robot, g).stance.q)


@pytest.mark.slow
def test_free_torso_costs_and_json(robot, capsys):
    """The free torso's gait: its COTs and the JSON's torso (issue 25's note)."""
    from biped_hill.cli import main

    assert main(["gait", "--physical", "--json"]) == 0
    import json

    obj = json.loads(capsys.readouterr().out)
    assert obj["torso_mode"] == "free" and obj["posture"]["leg_reference"] == "hip"
    assert 1.0 < obj["pitch"]["pitch_range_deg"] < 20.0
    assert obj["torso"]["peak"] < 1e-9
    # --physical = this GaitParams, one tendon slack per muscle and the strict rules
    r = run_gait(
        GaitParams(torso="free", **PHYSICAL_BODY),
        hill=HillParams(slack="muscle"),
        robot=robot,
        rules=FeasibilityRules(strict=True),
    )
    assert obj["cot_fh"] == r.summary.cot_fh and obj["cot_f"] == r.summary.cot_f
    assert obj["infeasible_reasons"] == list(r.summary.infeasible_reasons)


def test_report_section_states_the_pitch_range(robot, free_gait):
    from biped_hill.gait import muscle_layer
    from biped_hill.report.blocks import Table
    from biped_hill.report.torso import torso_section

    free = muscle_layer(robot=robot, planned=free_gait)
    held = muscle_layer(robot=robot, planned=plan_gait(GaitParams(**PHYSICAL_BODY), robot=robot))
    blocks = torso_section(held, free)
    table = next(b for b in blocks if isinstance(b, Table))
    cells = {row[0]: row[1:] for row in table.rows}
    p = np.degrees(free_gait.plan.pitch.pitch)
    assert cells["torso pitch (deg)"] == ("0 (held)", f"{p.min():.2f} to {p.max():.2f}")
    assert cells["torque on the torso, peak (N m)"][0] == f"{held.planned.torso.peak:.4g}"
