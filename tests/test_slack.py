"""Tendon slack rules and the fibre (issue 24): the Hill state over the two-step stride, one slack per
physical muscle, the fibre strain and its strict rule, and x_a0 as a muscle parameter.

The oracles here recompute x_a at the step boundary from the phases' lengths and tensions by hand
(x_a = x_m - x_b0 - T / k2), not through :func:`~biped_hill.muscle.stride_jump`.
"""

import numpy as np
import pytest

from biped_hill.errors import ParameterError
from biped_hill.gait import run_gait
from biped_hill.jsonio import to_jsonable
from biped_hill.optimize import SearchSpace, inert_variables
from biped_hill.params import FeasibilityRules, GaitParams, HillParams, Sampling

SAMPLING = Sampling(samples=200)
COM = GaitParams(anchor="com", clearance=0.02)
MIRROR = [3, 2, 1, 0]  # the paper's 1 <-> 4, 2 <-> 3
K2 = 3e4


@pytest.fixture(scope="module")
def gaits(robot):
    """(anchor, slack rule) -> GaitResult at the paper's optimum."""
    out = {}
    for anchor, gait in (("hip", GaitParams()), ("com", COM)):
        for slack in ("role", "muscle", "strain"):
            out[anchor, slack] = run_gait(gait, hill=HillParams(slack=slack), sampling=SAMPLING, robot=robot)
    return out


def _ends(r):
    """x_m and T of each muscle at the step's first and last sample."""
    st, fl = r.stance.forces, r.flight.forces
    return st.kinematics.x_m[0], st.tension[0], fl.kinematics.x_m[-1], fl.tension[-1]


def test_the_mirror_map_is_the_papers_and_the_legs(robot):
    from biped_hill.actuation import arrangement

    assert arrangement("single", robot=robot).mirror == (3, 2, 1, 0)
    bi = arrangement("biarticular", robot=robot)
    assert [bi.names[j] for j in bi.mirror] == [
        n.replace("_1", "#").replace("_2", "_1").replace("#", "_2") for n in bi.names
    ]


def test_role_mismatch_against_a_hand_computation(gaits):
    """Under role the next step's role j starts with x_a = x_a0 (its slack belongs to the number):
    the jump of physical muscle i is x_a0 - x_a,i(end), x_a,i(end) = x_m,i - x_b0,i - T_i / k2."""
    for anchor in ("hip", "com"):
        r = gaits[anchor, "role"]
        _, _, xm_end, t_end = _ends(r)
        hand = 0.25 - (xm_end - r.x_b0 - t_end / K2)
        np.testing.assert_allclose(r.summary.stride_x_a_jump, hand, atol=1e-12, err_msg=f"x_a jump ({anchor})")
    # the reference numbers at the paper's optimum: 38 mm (knee), 83 mm (hip)
    jump = np.array(gaits["hip", "role"].summary.stride_x_a_jump) * 1e3
    assert abs(jump[0] + 38.2) < 0.5 and abs(jump[1] - 82.9) < 0.5, f"role jumps {jump} mm"


def test_one_slack_per_muscle_makes_x_a_stride_periodic(gaits):
    """COM anchor (impact-free, periodic plan): x_a at the end of a step equals the mirrored role's
    at the start of the next, with the muscle's own slack, to round-off; mirrored muscles share one
    slack length (the mean of the role rule over the two roles)."""
    r = gaits["com", "muscle"]
    xm0, t0, xm_end, t_end = _ends(r)
    role = xm0 - 0.25 - t0 / K2
    np.testing.assert_allclose(r.x_b0, 0.5 * (role + role[MIRROR]), atol=1e-15, err_msg="x_b0 (muscle)")
    start_next = xm0[MIRROR] - r.x_b0 - t0[MIRROR] / K2
    end = xm_end - r.x_b0 - t_end / K2
    np.testing.assert_allclose(start_next, end, atol=1e-9, err_msg="x_a at the step boundary (muscle)")
    np.testing.assert_allclose(r.summary.stride_x_a_jump, 0.0, atol=1e-9, err_msg="stride_x_a_jump (muscle)")
    assert np.max(np.abs(gaits["com", "role"].summary.stride_x_a_jump)) > 0.01  # role does jump (12-134 mm)


def test_dx_a_at_the_boundary_is_the_plans_not_the_slacks(gaits):
    """dx_a = dx_m - dT/k2 has no slack in it: its jump is the same under every rule; under the COM
    anchor dx_m is continuous to round-off, and what is left is the flight quintic's torque-rate jump."""
    jumps = []
    for slack in ("role", "muscle", "strain"):
        st, fl = gaits["com", slack].stance.contractile, gaits["com", slack].flight.contractile
        jumps.append(st.dx_a[0][MIRROR] - fl.dx_a[-1])
    np.testing.assert_array_equal(jumps[0], jumps[1])
    np.testing.assert_array_equal(jumps[0], jumps[2])
    r = gaits["com", "muscle"]
    st, fl = r.stance.forces, r.flight.forces
    np.testing.assert_allclose(st.kinematics.dx_m[0][MIRROR], fl.kinematics.dx_m[-1], atol=1e-9, err_msg="dx_m")
    hand = -(st.dtension[0][MIRROR] - fl.dtension[-1]) / K2
    np.testing.assert_allclose(jumps[1], hand, atol=1e-9, err_msg="dx_a jump = -jump(dT/dt)/k2")


def test_muscle_rule_at_the_papers_optimum(gaits):
    """Hip anchor: COT_Fh 0.7887 (role) -> 0.79-0.82 (muscle); the jumps of muscles 1, 2, 4 fall below
    1 mm; muscle 3 (swing hip -> stance hip) keeps the touch-down impact's tension jump / k2."""
    role, muscle = gaits["hip", "role"].summary, gaits["hip", "muscle"].summary
    assert abs(role.cot_fh - 0.7887) < 5e-4 and 0.79 < muscle.cot_fh < 0.82, (role.cot_fh, muscle.cot_fh)
    jump = np.array(muscle.stride_x_a_jump)
    assert np.all(np.abs(jump[[0, 1, 3]]) < 1e-3), f"jumps {jump} m"
    xm0, t0, xm_end, t_end = _ends(gaits["hip", "muscle"])
    np.testing.assert_allclose(jump[2], xm0[1] - xm_end[2] - (t0[1] - t_end[2]) / K2, atol=1e-12)


def test_strain_rule_sets_the_tendon_strain_at_peak_force(gaits):
    r = gaits["hip", "strain"]
    peak = np.max(np.abs(np.concatenate([r.stance.forces.tension, r.flight.forces.tension])), axis=0)
    np.testing.assert_allclose(r.x_b0, peak / (K2 * 0.03), rtol=1e-14, err_msg="x_b0 (strain)")
    np.testing.assert_allclose(np.abs(r.summary.peak_strain), 0.03, rtol=1e-12, err_msg="peak tendon strain")


def test_x_a0_changes_the_cost_only_once_the_slack_is_a_parameter(robot):
    """Under role and muscle x_a - x_a0 does not depend on x_a0 (to round-off: x_b0 carries -x_a0 and
    x_a + x_a0 - x_a0 rounds); under strain or a given x_b0 it does."""
    cot = {}
    for slack in ("role", "muscle", "strain", None):
        for x_a0 in (0.1, 0.25):
            hill = HillParams(x_a0=x_a0, slack=slack or "role", x_b0=0.2 if slack is None else None)
            cot[slack, x_a0] = run_gait(hill=hill, sampling=SAMPLING, robot=robot).summary.cot_fh
    for slack in ("role", "muscle"):
        np.testing.assert_allclose(cot[slack, 0.1], cot[slack, 0.25], rtol=1e-13, atol=0, err_msg=slack)
    assert abs(cot["strain", 0.1] - cot["strain", 0.25]) > 1e-3 and abs(cot[None, 0.1] - cot[None, 0.25]) > 1e-3


def test_inert_x_a0_is_flagged():
    space = SearchSpace(free_x_a0=True)
    assert len(inert_variables(space, HillParams())) == 1 and "x_a0" in inert_variables(space, HillParams())[0]
    assert len(inert_variables(space, HillParams(slack="muscle"))) == 1
    assert inert_variables(space, HillParams(slack="strain")) == []
    assert inert_variables(space, HillParams(x_b0=0.2)) == [] and inert_variables(SearchSpace(), HillParams()) == []


def test_x_a0_is_not_inert_for_a_cost_that_reads_it(robot):
    """minetti-alexander's vmax is rate * x_a0: under slack 'role' x_a0 moves that cost (while
    COT_Fh stays), so the search does not flag it."""
    space = SearchSpace(free_x_a0=True)
    assert inert_variables(space, HillParams(), "minetti-alexander") == []
    assert len(inert_variables(space, HillParams(), "margaria")) == 1
    results = {x: run_gait(hill=HillParams(x_a0=x), sampling=SAMPLING, robot=robot) for x in (0.1, 0.25)}
    ma = {x: r.costs.cot("minetti-alexander", "contractile") for x, r in results.items()}
    assert abs(ma[0.1] - ma[0.25]) > 1e-3 * abs(ma[0.25]), f"minetti-alexander COT at x_a0 0.1, 0.25: {ma}"


def test_fibre_strain_is_reported_and_a_strict_rule(robot, gaits):
    r = gaits["hip", "role"]
    fibre = (np.concatenate([r.stance.contractile.x_a, r.flight.contractile.x_a]) - 0.25) / 0.25
    k = np.argmax(np.abs(fibre), axis=0)
    np.testing.assert_allclose(r.summary.peak_fibre_strain, fibre[k, range(4)], rtol=1e-14, err_msg="fibre strain")
    limit = 0.9 * float(np.max(np.abs(fibre)))
    worst = int(np.argmax(np.max(np.abs(fibre), axis=0)))
    loose = run_gait(hill=HillParams(), sampling=SAMPLING, robot=robot, rules=FeasibilityRules(max_fibre_strain=limit))
    assert loose.summary.feasible  # not strict: reported only
    tight = run_gait(
        hill=HillParams(), sampling=SAMPLING, robot=robot, rules=FeasibilityRules(strict=True, max_fibre_strain=limit)
    )
    text = [w for w in tight.summary.infeasible_reasons if "fibre strain" in w]
    assert text and text[0].startswith(f"muscle {worst + 1}: fibre strain"), tight.summary.infeasible_reasons
    assert tight.verdict.fibre[worst] and not tight.summary.feasible


def test_slack_options_are_validated_and_recorded_only_when_changed():
    with pytest.raises(ParameterError, match="slack"):
        HillParams(slack="tendon")
    with pytest.raises(ParameterError, match="tendon_strain"):
        HillParams(tendon_strain=0.0)
    with pytest.raises(ParameterError, match="max_fibre_strain"):
        FeasibilityRules(max_fibre_strain=-1.0)
    assert "slack" not in to_jsonable(HillParams()) and to_jsonable(HillParams(slack="muscle"))["slack"] == "muscle"
    assert "max_fibre_strain" not in to_jsonable(FeasibilityRules())


def test_stiff_tendon_limit_under_every_slack_rule(robot):
    """k1 = c1 = 0, k2 -> infinity: COT_Fh -> COT_F whatever the slack rule."""
    for slack in ("role", "muscle", "strain"):
        s = run_gait(hill=HillParams(k1=0.0, c1=0.0, k2=1e12, slack=slack), sampling=SAMPLING, robot=robot).summary
        assert abs(s.cot_fh - s.cot_f) < 1e-6 * s.cot_f, (slack, s.cot_fh, s.cot_f)
