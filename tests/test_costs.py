"""The cost seam and the cost models (biped_hill.costs) against closed forms, today's work
integrals and the energy budget of a step."""

import math

import numpy as np
import pinocchio as pin
import pytest

from biped_hill.costs import (
    COST_MODELS,
    COT_NAMES,
    LEVELS,
    Costs,
    CostUndefinedError,
    Joule,
    Margaria,
    MinettiAlexander,
    PhaseFlow,
    body_energies,
    cost_model,
    energy_budget,
    minetti_phi,
    step_costs,
)
from biped_hill.energetics import joint_work, muscle_work
from biped_hill.errors import ParameterError
from biped_hill.gait import muscle_layer, plan_gait, run_gait
from biped_hill.params import GaitParams, HillParams, Sampling
from biped_hill.quadrature import absolute_work, negative_work, positive_work, signed_work

from conftest import assert_close

POWER_ONLY = ("work", "positive", "margaria")  # models that depend on the power alone


def flows_of(result) -> dict:
    """{level: (stance, flight)} from a GaitResult (of any arrangement)."""
    plan, dyn = result.plan, result.dynamics
    pairs = ((plan.stance, dyn.stance, result.stance), (plan.flight, dyn.flight, result.flight))
    return {
        "joint": tuple(PhaseFlow.joint(tr.t, inv.tau, tr.v[:, 2:]) for tr, inv, _ in pairs),
        "muscle_end": tuple(
            PhaseFlow.muscle_end(tr.t, pm.forces.tension, pm.forces.kinematics.dx_m) for tr, _, pm in pairs
        ),
        "contractile": tuple(
            PhaseFlow.contractile(tr.t, pm.contractile.f_h, pm.contractile.dx_a) for tr, _, pm in pairs
        ),
    }


def costs_of(result, models=COST_MODELS) -> Costs:
    tpl = result.plan.template
    return step_costs(models, flows_of(result), tpl.mass, result.plan.params.template.g, tpl.step_length)


def budget_of(robot, result):
    plan = result.plan
    return energy_budget(
        flows_of(result),
        (result.stance.contractile.x_a, result.flight.contractile.x_a),
        result.hill,
        plan.impact_energy_loss,
        plan.residuals.touchdown_hip_error[1],
        plan.template.mass,
        plan.params.template.g,
        body_energies(robot, plan),
    )


def one_flow(t, force, velocity) -> PhaseFlow:
    """A single-actuator flow from 1-D samples."""
    return PhaseFlow(t, np.asarray(force, float)[:, None], np.asarray(velocity, float)[:, None])


# ---------------------------------------------------------------------------- closed forms


def test_sinusoid_positive_work_is_half_the_absolute_work():
    period, amp = 0.3, 7.0
    t = np.linspace(0.0, 2 * period, 2001)  # two periods; zero crossings between samples too
    for phase in (0.0, 0.37):
        p = amp * np.sin(2 * np.pi * t / period + phase)
        flow = one_flow(t, p, np.ones_like(t))
        work = COST_MODELS["work"].energy(flow)[0]
        pos = COST_MODELS["positive"].energy(flow)[0]
        assert pos == pytest.approx(work / 2, rel=1e-6), f"sinusoid, phase {phase}: positive {pos} vs work/2"
        # the trapezoidal rule's error, (h omega)^2 / 12 = 3.3e-6 here
        assert work == pytest.approx(4 * amp * period / np.pi, rel=1e-5), f"sinusoid, phase {phase}: int |P| dt"


def test_piecewise_linear_profile_is_integrated_exactly():
    # p = 2 -> -1 -> 3 on t = 0, 1, 2: zero crossings at t = 2/3 and 1.25
    t, p = np.array([0.0, 1.0, 2.0]), np.array([2.0, -1.0, 3.0])
    pos, neg = 2 / 3 + 1.125, 1 / 6 + 0.125
    assert positive_work(t, p) == pytest.approx(pos, rel=1e-15), "positive part"
    assert negative_work(t, p) == pytest.approx(neg, rel=1e-15), "negative part"
    flow = one_flow(t, p, np.ones(3))
    assert COST_MODELS["positive"].energy(flow)[0] == pytest.approx(pos, rel=1e-15)
    assert COST_MODELS["margaria"].energy(flow)[0] == pytest.approx(pos / 0.25 + neg / 1.2, rel=1e-15), "margaria"
    custom = Margaria(efficiency_positive=0.5, efficiency_negative=2.0).energy(flow)[0]
    assert custom == pytest.approx(pos / 0.5 + neg / 2.0, rel=1e-15), "margaria with other efficiencies"


def test_positive_and_negative_parts_sum_to_absolute_and_differ_by_signed_on_random_profiles():
    rng = np.random.default_rng(7)
    t = np.sort(rng.uniform(0.0, 1.0, 50))
    p = rng.normal(size=(3, 50, 2))
    pos, neg = positive_work(t, p, axis=-2), negative_work(t, p, axis=-2)
    assert np.all(pos >= 0) and np.all(neg >= 0)
    assert_close(pos + neg, absolute_work(t, p, axis=-2), 1e-14, "positive + negative - absolute (random)")
    assert_close(pos - neg, signed_work(t, p, axis=-2), 1e-14, "positive - negative - signed (random)")


def test_a_flow_integrates_its_own_copy_once_and_the_callers_later_changes_do_not_reach_it():
    rng = np.random.default_rng(11)
    t = np.linspace(0.0, 0.3, 40)
    force, velocity = rng.normal(size=(40, 3)), rng.normal(size=(40, 3))
    flow = PhaseFlow(t, force, velocity)
    p = force * velocity
    expected = {
        "work": absolute_work(t, p, axis=-2),
        "positive": positive_work(t, p, axis=-2),
        "margaria": positive_work(t, p, axis=-2) / 0.25 + negative_work(t, p, axis=-2) / 1.2,
    }
    for name, value in expected.items():  # the shared integrals are the quadrature's, bit for bit
        assert np.array_equal(COST_MODELS[name].energy(flow), value), name
    force *= -2.0  # the caller reuses its arrays; the flow keeps what it was given
    velocity[:] = 0.0
    for name, value in expected.items():
        assert np.array_equal(COST_MODELS[name].energy(flow), value), f"{name} after the caller changed its arrays"
    assert not flow.force.flags.writeable and not flow.velocity.flags.writeable and not flow.t.flags.writeable
    with pytest.raises(ValueError, match="read-only"):  # the remembered integral is shared: not changed in place
        COST_MODELS["work"].energy(flow)[0] = 0.0


def test_joule_on_constant_torque():
    t = np.linspace(0.0, 0.2, 11)
    tau, omega = 120.0, -3.0  # the joint absorbs: P = -360 W
    flow = one_flow(t, np.full(11, tau), np.full(11, omega))
    model = Joule(gear=10.0, torque_constant=0.2, resistance=0.5)
    km = 0.2 / math.sqrt(0.5)
    heat = (tau / (10.0 * km)) ** 2 * 0.2
    assert model.motor_constant == pytest.approx(km, rel=1e-15)
    assert model.energy(flow)[0] == pytest.approx(heat, rel=1e-13), "no regeneration: heat only"
    regen = Joule(gear=10.0, torque_constant=0.2, resistance=0.5, regen=True)
    assert regen.energy(flow)[0] == pytest.approx(tau * omega * 0.2 + heat, rel=1e-13), "regeneration: signed + heat"
    pushing = one_flow(t, np.full(11, tau), np.full(11, -omega))
    assert model.energy(pushing)[0] == pytest.approx(-tau * omega * 0.2 + heat, rel=1e-13), "positive power + heat"
    # per-joint gears: heat scales with 1/G^2 per column
    two = PhaseFlow(t, np.full((11, 2), tau), np.zeros((11, 2)))
    assert_close(
        Joule(gear=(5.0, 10.0)).heat(two),
        [(tau / (g * Joule().motor_constant)) ** 2 * 0.2 for g in (5, 10)],
        1e-9,
        "heat per joint",
    )


def test_force_time_on_constant_force_and_its_normalization():
    t = np.linspace(0.0, 0.3, 7)
    flow = one_flow(t, np.full(7, -250.0), np.zeros(7))
    assert COST_MODELS["force-time"].energy(flow)[0] == pytest.approx(250.0 * 0.3, rel=1e-14)
    stance, flight = flow, one_flow(t + 0.3, np.full(7, 100.0), np.zeros(7))
    costs = step_costs(["force-time"], {"muscle_end": (stance, flight)}, mass=10.0, g=10.0, step_length=2.0)
    assert costs.step_time == pytest.approx(0.6)
    # mean |F| over the step per body weight: (250 * 0.3 + 100 * 0.3) / (0.6 * 100)
    assert costs.cot("force-time", "muscle_end") == pytest.approx(105.0 / 60.0, rel=1e-14)
    with pytest.raises(ParameterError, match="no J/\\(kg m\\)"):
        costs.per_kg_m("force-time", "muscle_end")
    assert costs.to_dict(per_kg_m=True) == {}


def test_minetti_alexander_phi_published_values():
    assert minetti_phi(0.0) == pytest.approx(0.054, abs=1e-15)
    # phi(1) = (0.054 + 0.506 + 2.46) / (1 - 1.13 + 12.8 - 1.64) = 3.02 / 11.03
    assert minetti_phi(1.0) == pytest.approx(3.02 / 11.03, rel=1e-14)
    assert round(float(minetti_phi(1.0)), 4) == 0.2738


def test_minetti_alexander_on_constant_force_and_speed_and_its_rules():
    t = np.linspace(0.0, 0.25, 6)
    model = MinettiAlexander(rate=10.0, fibre_length=0.2)  # vmax = 2 m/s
    vmax = 2.0

    def energy(force, velocity):
        return model.energy(one_flow(t, np.full(6, force), np.full(6, velocity)))[0]

    for v in (0.0, 0.5, 1.3, 2.0):
        expected = 1000.0 * vmax * float(minetti_phi(v / vmax)) * 0.25
        assert energy(1000.0, v) == pytest.approx(expected, rel=1e-13), f"shortening at {v} m/s"
    isometric = 1000.0 * vmax * 0.054 * 0.25
    assert energy(1000.0, -1.0) == pytest.approx(isometric, rel=1e-13), "lengthening costs the isometric rate"
    assert energy(1000.0, 5.0) == pytest.approx(energy(1000.0, 2.0), rel=1e-13), "faster than vmax held at phi(1)"
    # a pushing F_h: an antagonist pulling with |F_h|, shortening at -v
    assert energy(-1000.0, -0.5) == pytest.approx(energy(1000.0, 0.5), rel=1e-13), "push: antagonist shortens"
    assert energy(-1000.0, 0.5) == pytest.approx(isometric, rel=1e-13), "push: antagonist lengthens"
    free = MinettiAlexander(rate=10.0, fibre_length=0.2, push="free")
    assert free.energy(one_flow(t, np.full(6, -1000.0), np.full(6, 0.5)))[0] == 0.0, "push free"
    bound = MinettiAlexander().bind(HillParams(x_a0=(0.1, 0.2)))
    assert_close(bound.vmax(2), [1.0, 2.0], 1e-15, "vmax = 10 x_a0 per muscle")


# ---------------------------------------------------------------------------- the default gait


def test_work_is_bit_identical_to_todays_integrals_at_every_level(result):
    flows = flows_of(result)
    work = COST_MODELS["work"]
    plan, dyn = result.plan, result.dynamics
    for k, (tr, inv, pm) in enumerate(
        ((plan.stance, dyn.stance, result.stance), (plan.flight, dyn.flight, result.flight))
    ):
        phase = ("stance", "flight")[k]
        assert np.array_equal(work.energy(flows["joint"][k]), joint_work(tr.t, inv.tau, tr.v)), f"joint, {phase}"
        ends = muscle_work(tr.t, pm.forces.tension, pm.forces.kinematics.dx_m)
        assert np.array_equal(work.energy(flows["muscle_end"][k]), ends), f"muscle end, {phase}"
        hill = muscle_work(tr.t, pm.contractile.f_h, pm.contractile.dx_a)
        assert np.array_equal(work.energy(flows["contractile"][k]), hill), f"contractile, {phase}"
    costs, s = costs_of(result), result.summary
    assert costs.energy["work"]["joint"] == s.work_joint
    assert costs.energy["work"]["muscle_end"] == s.work_f
    assert costs.energy["work"]["contractile"] == s.work_fh
    for level, name in COT_NAMES.items():
        assert costs.cot("work", level) == getattr(s, name), name
    assert costs.cot() == s.cot_fh, "the default cost is work at the contractile level"


@pytest.mark.parametrize("level", LEVELS)
def test_positive_minus_negative_is_net_and_plus_is_work(result, level):
    for k, flow in enumerate(flows_of(result)[level]):
        pos, neg = positive_work(flow.t, flow.power, axis=-2), negative_work(flow.t, flow.power, axis=-2)
        scale = np.max(np.abs(flow.power)) * flow.duration
        net = signed_work(flow.t, flow.power, axis=-2)
        assert_close(pos - neg, net, 1e-13 * scale, f"{level}, phase {k}: positive - negative - net")
        assert_close(
            pos + neg, COST_MODELS["work"].energy(flow), 1e-13 * scale, f"{level}, phase {k}: pos + neg - work"
        )


def test_joint_equals_muscle_end_for_every_power_only_model(result):
    costs = costs_of(result, POWER_ONLY)
    for model in POWER_ONLY:
        joint, ends = costs.energy[model]["joint"], costs.energy[model]["muscle_end"]
        assert ends == pytest.approx(joint, rel=1e-12), f"{model}: muscle end {ends} J vs joint {joint} J"


def test_costs_record_and_its_dict(result):
    costs = costs_of(result)
    d = costs.to_dict()
    assert list(d) == list(COST_MODELS)
    assert set(d["minetti-alexander"]) == {"contractile"} and set(d["joule"]) == {"joint"}
    assert all(set(d[m]) == set(LEVELS) for m in ("work", "positive", "margaria", "force-time"))
    assert d["work"]["muscle_end"] == result.summary.cot_f
    per = costs.to_dict(per_kg_m=True)
    assert "force-time" not in per
    assert per["margaria"]["joint"] == pytest.approx(d["margaria"]["joint"] * 9.81, rel=1e-15)
    # the orderings the physics fixes: negative work priced below positive, regeneration cheaper
    assert d["positive"]["joint"] < d["work"]["joint"] < d["margaria"]["joint"]
    regen = costs_of(result, [Joule(regen=True)]).cot("joule", "joint")
    assert regen < d["joule"]["joint"]
    tpl = result.plan.template
    assert costs.step_time == pytest.approx(tpl.t_stance + tpl.t_flight, rel=1e-12)


def test_paper_convention_keeps_only_sign_blind_models_at_the_contractile_level(robot):
    r = run_gait(hill=HillParams(convention="paper"), robot=robot, sampling=Sampling(samples=100))
    tpl = r.plan.template
    costs = step_costs(COST_MODELS, flows_of(r), tpl.mass, 9.81, tpl.step_length, convention="paper")
    have = {m for m, levels in costs.energy.items() if "contractile" in levels}
    assert have == {"work", "force-time"}
    assert costs.energy["work"]["contractile"] == r.summary.work_fh
    assert "muscle_end" in costs.energy["margaria"], "the muscle-end tension does not depend on the convention"


def test_a_batch_of_flows_gives_arrays():
    t = np.linspace(0.0, 1.0, 5)
    force = np.stack([np.full((5, 2), 1.0), np.full((5, 2), 2.0)])  # (2, 5, 2)
    flow = PhaseFlow(t, force, np.ones_like(force))
    costs = step_costs(["work"], {"joint": (flow, flow)}, 1.0, 1.0, 1.0)
    assert_close(costs.cot("work", "joint"), [4.0, 8.0], 1e-14, "batch COT")
    assert costs.to_dict()["work"]["joint"] == [4.0, 8.0]


# ---------------------------------------------------------------------------- one-line errors


def _one_line(exc_info):
    text = str(exc_info.value)
    assert "\n" not in text, text
    return text


def test_unknown_names_levels_and_conventions_are_one_line_errors():
    with pytest.raises(ParameterError) as e:
        cost_model("metabolic")
    assert "work, positive, margaria, minetti-alexander, joule, force-time" in _one_line(e)
    with pytest.raises(ParameterError, match="level = 'knee'") as e:
        COST_MODELS["work"].check("knee")
    assert "joint, muscle_end, contractile" in _one_line(e)
    with pytest.raises(ParameterError, match="convention = 'tension'") as e:
        COST_MODELS["work"].check("joint", "tension")
    _one_line(e)
    with pytest.raises(ParameterError, match="cost = 'metabolic'"):
        step_costs(["metabolic"], {}, 1.0, 1.0, 1.0)


@pytest.mark.parametrize(
    "model, level, convention",
    [
        ("minetti-alexander", "joint", "physical"),
        ("minetti-alexander", "muscle_end", "physical"),
        ("joule", "contractile", "physical"),
        ("positive", "contractile", "paper"),
        ("margaria", "contractile", "paper"),
        ("minetti-alexander", "contractile", "paper"),
    ],
)
def test_undefined_combinations_are_refused(model, level, convention):
    with pytest.raises(CostUndefinedError, match=model) as e:
        COST_MODELS[model].check(level, convention)
    _one_line(e)


def test_defined_combinations_pass():
    for level in LEVELS:
        for convention in ("physical", "paper"):
            COST_MODELS["work"].check(level, convention)
            COST_MODELS["force-time"].check(level, convention)
    COST_MODELS["margaria"].check("muscle_end", "paper")
    COST_MODELS["minetti-alexander"].check("contractile")
    COST_MODELS["joule"].check("joint")


def test_absent_values_and_bad_parameters_are_one_line_errors(result):
    costs = costs_of(result, ["work", "joule"])
    with pytest.raises(ParameterError, match="level = 'contractile'.*'joule'") as e:
        costs.cot("joule", "contractile")
    _one_line(e)
    with pytest.raises(ParameterError, match="cost = 'margaria'.*not computed") as e:
        costs.cot("margaria", "joint")
    _one_line(e)
    for bad in (
        lambda: Margaria(efficiency_positive=0.0),
        lambda: Joule(gear=(1.0, -2.0)),
        lambda: Joule(resistance=float("nan")),
        lambda: MinettiAlexander(push="pull"),
        lambda: MinettiAlexander(fibre_length=-0.1),
        lambda: PhaseFlow(np.arange(3.0), np.zeros((4, 1)), np.zeros((4, 1))),
        lambda: PhaseFlow(np.arange(3.0), np.zeros((3, 1)), np.zeros((3, 2))),
    ):
        with pytest.raises(ParameterError) as e:
            bad()
        _one_line(e)
    with pytest.raises(ParameterError, match="gear"):
        Joule(gear=(1.0, 2.0)).energy(PhaseFlow(np.arange(3.0), np.ones((3, 4)), np.ones((3, 4))))


# ---------------------------------------------------------------------------- the energy budget


def _check_budget(budget, what):
    """The balance closes to rounding; the sampled powers' net differs from it by the trapezoidal
    rule's error alone (the identities close to rounding)."""
    scale = budget.work["contractile"]
    assert abs(budget.residual) < 1e-12 * scale, f"{what}: residual {budget.residual:.3e} J"
    assert abs(budget.muscle_end_residual) < 1e-12 * scale, f"{what}: muscle-end residual"
    parts = budget.parts
    for name in ("contractile - muscle end", "muscle end - joint"):
        assert abs(parts[name]) < 1e-12 * scale, f"{what}: {name} = {parts[name]:.3e} J"
    assert sum(parts.values()) == pytest.approx(budget.quadrature["contractile"], abs=1e-12 * scale), f"{what}: parts"
    for level, q in budget.quadrature.items():
        assert abs(q) < 2e-5 * scale, f"{what}: quadrature error at the {level} level {q:.3e} J"
        assert budget.sampled_net[level] == budget.positive[level] - budget.negative[level], f"{what}: {level}"
    assert budget.quadrature["muscle_end"] == pytest.approx(parts["body quadrature"], abs=1e-12 * scale)


def _energy_by_hand(robot, q, v) -> float:
    """1/2 v^T M(q) v + M g z_com(q): the mass matrix (CRBA) and the centre of mass, not
    Pinocchio's energy functions."""
    model, data = robot.model, robot.data
    mass_matrix = pin.crba(model, data, q)
    mass_matrix = np.triu(mass_matrix) + np.triu(mass_matrix, 1).T
    com = pin.centerOfMass(model, data, q)
    total = sum(inertia.mass for inertia in model.inertias)
    return 0.5 * v @ mass_matrix @ v - total * float(model.gravity.linear @ com)


def test_body_energies_are_pinocchios_and_continuous_at_take_off(robot, result):
    e = body_energies(robot, result.plan)
    st = result.plan.stance
    direct = pin.computeKineticEnergy(robot.model, robot.data, st.q[0], st.v[0]) + pin.computePotentialEnergy(
        robot.model, robot.data, st.q[0]
    )
    assert e.shape == (2, 2) and e[0, 0] == direct
    assert e[1, 0] == pytest.approx(e[0, 1], abs=1e-9), "take-off: the body's state is continuous"
    for i, tr in enumerate((result.plan.stance, result.plan.flight)):
        for j, k in enumerate((0, -1)):
            by_hand = _energy_by_hand(robot, tr.q[k], tr.v[k])
            assert e[i, j] == pytest.approx(by_hand, abs=1e-9), f"body energy, phase {i}, end {j}"


def test_joint_power_is_the_rate_of_the_bodys_energy_at_every_sample(robot, result):
    # sum tau qd = v^T RNEA(q, v, a) (dE/dt, the skew symmetry of Mdot - 2C; the base rows carry
    # the pinned toe's reaction in stance, which does no work, and nothing in flight)
    flows = flows_of(result)
    for name, tr, flow in zip(
        ("stance", "flight"), (result.plan.stance, result.plan.flight), flows["joint"], strict=True
    ):
        rate = np.array(
            [v @ pin.rnea(robot.model, robot.data, q, v, a) for q, v, a in zip(tr.q, tr.v, tr.a, strict=True)]
        )
        scale = np.max(np.abs(flow.power))
        assert_close(flow.power.sum(axis=-1), rate, 1e-9 * scale, f"{name}: sum tau qd vs dE/dt", tr.t)


def test_budget_at_the_defaults_matches_model_md(robot, result):
    b = budget_of(robot, result)
    _check_budget(b, "defaults")
    # MODEL.md section 11: 39.92 J = 37.47 J + 2.45 J
    assert round(b.net["muscle_end"], 2) == 39.92
    assert round(b.impact_loss, 2) == 37.47
    assert round(b.height_residual, 2) == 2.45
    assert b.positive["muscle_end"] == pytest.approx(costs_of(result, ["positive"]).energy["positive"]["muscle_end"])
    cot_work = costs_of(result, ["work"]).energy["work"]["contractile"]
    assert b.work["contractile"] == pytest.approx(cot_work, rel=1e-14), "work is the COT's"
    assert b.dissipation > 0 and b.tendon_stored > 0 and b.tendon_returned > 0
    assert b.tendon_share == b.tendon_returned / b.positive["muscle_end"]
    e = body_energies(robot, result.plan)
    assert b.net["joint"] == (e[0, 1] - e[0, 0]) + (e[1, 1] - e[1, 0]), "net work by the energy theorem"


def test_budget_quadrature_is_the_trapezoidal_error(robot, result, fine_result):
    # the sampled powers' net converges to the states' net work as h^2, at every level
    coarse, fine = budget_of(robot, result), budget_of(robot, fine_result)
    _check_budget(fine, "1600 samples")
    for level in LEVELS:
        ratio = coarse.quadrature[level] / fine.quadrature[level]
        assert 12.0 < ratio < 20.0, f"{level}: 400 -> 1600 samples shrinks the quadrature {ratio:.2f} x (O(h^2): 16)"
    for name in ("body quadrature", "elastic quadrature"):
        ratio = coarse.parts[name] / fine.parts[name]
        assert 12.0 < ratio < 20.0, f"{name}: 400 -> 1600 samples shrinks it {ratio:.2f} x (O(h^2): 16)"
    assert fine.elastic_change == pytest.approx(coarse.elastic_change, rel=1e-12), "stored energies from the states"
    assert fine.net["muscle_end"] == pytest.approx(coarse.net["muscle_end"], rel=1e-12), "net work from the states"


def test_budget_of_the_com_anchor(robot):
    r = run_gait(GaitParams(anchor="com"), robot=robot)
    b = budget_of(robot, r)
    _check_budget(b, "COM anchor")
    assert abs(b.impact_loss) < 1e-8 and abs(b.height_residual) < 1e-6
    assert abs(b.net["muscle_end"]) < 1e-12 * b.work["muscle_end"], "no impact: no net muscle-end work"


def test_budget_of_the_physical_preset(robot):
    from biped_hill.params import PHYSICAL, FeasibilityRules

    gait = GaitParams(anchor=PHYSICAL["anchor"], clearance=PHYSICAL["clearance"])
    r = run_gait(gait, hill=HillParams(slack="muscle"), rules=FeasibilityRules(strict=True), robot=robot)
    assert r.energy_budget is not None
    _check_budget(r.energy_budget, "--physical")
    assert r.energy_budget.to_dict() == budget_of(robot, r).to_dict(), "the gait's budget is energy_budget's"


@pytest.mark.parametrize("name", ["antagonist", "biarticular"])
def test_budget_of_an_arrangement(robot, name):
    planned = plan_gait(robot=robot, gait=GaitParams(), sampling=Sampling())
    hill = HillParams(x_a0=0.05)
    r = muscle_layer(robot=robot, planned=planned, hill=hill, arrangement=name)
    b = budget_of(robot, r)
    _check_budget(b, name)
    if name == "antagonist":
        assert b.net["muscle_end"] == pytest.approx(budget_of(robot, run_gait(robot=robot)).net["muscle_end"], rel=1e-9)


def test_budget_refuses_the_paper_convention_and_missing_levels(robot, result):
    flows = flows_of(result)
    x_a = (result.stance.contractile.x_a, result.flight.contractile.x_a)
    e = body_energies(robot, result.plan)
    with pytest.raises(CostUndefinedError, match="physical Hill convention") as err:
        energy_budget(flows, x_a, HillParams(convention="paper"), 0.0, 0.0, 66.0, 9.81, e)
    _one_line(err)
    with pytest.raises(ParameterError, match="missing contractile"):
        energy_budget({k: v for k, v in flows.items() if k != "contractile"}, x_a, result.hill, 0.0, 0.0, 66.0, 9.81, e)
    for bad in (None, e[0], np.full((2, 2), np.nan)):
        with pytest.raises(ParameterError, match="body_energy"):
            energy_budget(flows, x_a, result.hill, 0.0, 0.0, 66.0, 9.81, bad)


# ---------------------------------------------------------------------------- the documentation


def test_model_md_documents_every_model_and_its_costs_at_the_defaults(result):
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "model.md").read_text()
    section = text[text.index("## What a step costs") : text.index("## The sweep and the optimum")]
    table = section[section.index("At the paper's optimum") : section.index("### The energy budget")]
    d = costs_of(result).to_dict()
    for name in COST_MODELS:
        assert f"| `{name}` |" in section, f"docs/model.md: no row for cost model {name!r}"
        row = next(line for line in table.splitlines() if line.startswith(f"| `{name}`"))
        cells = [c.strip() for c in row.strip("|").split("|")[1:]]
        for level, cell in zip(LEVELS, cells, strict=True):
            if level not in d[name]:
                assert cell == "", f"docs/model.md: {name} at {level} should be empty, is {cell!r}"
                continue
            shown = float(cell.split()[0])
            digits = len(cell.split()[0].split(".")[1])
            assert shown == round(d[name][level], digits), (
                f"docs/model.md: {name} at {level}: {cell} vs {d[name][level]}"
            )
