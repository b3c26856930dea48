"""The one feasibility verdict: vectorized masks against the verdict of each gait, the rendered
reasons of known infeasible gaits (long and short forms), the sharing-rule registry, and the
optimizer judging the paper's muscles by the same verdict."""

import numpy as np
import pytest

from biped_hill.actuation import SHARING_RULES, arrangement, sharing_rule
from biped_hill.errors import ParameterError
from biped_hill.feasibility import Verdict, join_verdicts, reasons
from biped_hill.gait import gait_reasons, muscle_layer, plan_gait, run_gait, score_geometries
from biped_hill.muscle import GeometryBatch
from biped_hill.params import (
    PHYSICAL,
    PHYSICAL_BODY,
    FeasibilityRules,
    GaitParams,
    HillParams,
    Sampling,
    TemplateParams,
)

SAMPLING = Sampling(samples=60)
STRICT = FeasibilityRules(strict=True)
# the strict rules without issue 24's fibre and push rules, for tests of the tendon strain rule
STRAIN_ONLY = FeasibilityRules(strict=True, max_fibre_strain=1e5, max_push_impulse=1e5)
MASKS = ("moment_arm", "sharing", "slack", "strain", "unphysical")
NUMBERS = ("arm_min", "arm_time", "sharing_count", "x_b0", "x_m0", "strain_max", "strain_time")


@pytest.fixture(scope="module")
def planned30(robot):
    return plan_gait(robot=robot, gait=GaitParams.from_degrees(30.0), sampling=SAMPLING)


GEOMETRIES = GeometryBatch(
    *(
        np.array(v)
        for v in zip(
            *[
                (0.15, np.radians(175.0), np.radians(155.0)),  # the paper's
                (0.10, np.radians(155.0), np.radians(175.0)),  # three moment arms change sign
                (0.10, np.radians(165.0), np.radians(175.0)),  # two
                (0.20, np.radians(165.0), np.radians(155.0)),
            ],
            strict=True,
        )
    )
)


@pytest.mark.parametrize(
    "name, hill, rules, want",
    [
        ("single", HillParams(), FeasibilityRules(), {"moment_arm"}),
        ("single", HillParams(k2=5e3), STRICT, {"moment_arm", "strain"}),
        ("antagonist", HillParams(x_a0=0.25, k2=5e3), STRICT, {"slack", "strain"}),  # some muscles get no tendon
        ("antagonist", HillParams(x_a0=0.1), FeasibilityRules(), set()),
    ],
)
def test_vectorized_verdict_equals_the_verdict_of_each_gait(robot, planned30, name, hill, rules, want):
    """score_geometries' one Verdict over G geometries, element by element, is muscle_layer's verdict
    of that geometry alone: every mask, every deciding number, the rendered reasons."""
    sc = score_geometries(robot, planned30, GEOMETRIES, hill, rules=rules, arrangement=name)
    assert sc.verdict.shape == (len(GEOMETRIES),)
    seen = set()
    for g in range(len(GEOMETRIES)):
        one = muscle_layer(
            robot=robot, planned=planned30, geometry=GEOMETRIES.geometry(g), hill=hill, rules=rules, arrangement=name
        )
        v, w = sc.verdict.at(g), one.verdict
        for f in MASKS:
            assert np.array_equal(getattr(v, f), getattr(w, f)), (name, g, f)
            if np.any(getattr(w, f)):
                seen.add(f)
        for f in NUMBERS:
            np.testing.assert_allclose(getattr(v, f), getattr(w, f), rtol=1e-12, atol=1e-15, err_msg=f"{name} {g} {f}")
        assert bool(sc.feasible[g]) == one.summary.feasible == bool(w.feasible), (name, g)
        # a muscle without a tendon is the slack rule's (where the arrangement checks it), not the strain's
        assert not np.any(w.slack & w.strain), (name, g)
        assert tuple(gait_reasons(v, one.arrangement)) == one.summary.infeasible_reasons, (name, g)
    assert want <= seen, (name, seen)  # the case exercises the rules it is there for


def test_long_reasons_of_known_infeasible_gaits(robot, planned30):
    """Today's texts, number for number (the golden outputs of gait --json hold them too)."""
    physical = run_gait(GaitParams(anchor="com", clearance=0.02), robot=robot, rules=STRICT)
    assert physical.summary.infeasible_reasons == (
        "the held torso needs an external torque of up to 118.7 N m (in flight, flight angular impulse 6.471 N m s)"
        " above 1 N m: the body does not keep its angular momentum",
        "the stance knee flexes to 114.5 deg (touch-down 97.0 deg), beyond 60 deg: a crouched gait",
        "muscle 1: tendon strain 0.5326 > 0.1 (at t = 0.1080 s)",
        "muscle 3: tendon strain 0.1249 > 0.1 (at t = 0.2517 s)",
        "muscle 2: fibre strain (x_a - x_a0) / x_a0 = -0.5378 beyond +-0.5 (at t = 0.3033 s)",
        "muscle 3: fibre strain (x_a - x_a0) / x_a0 = 0.5565 beyond +-0.5 (at t = 0.2941 s)",
    )
    r = muscle_layer(robot=robot, planned=planned30, geometry=GEOMETRIES.geometry(1))
    assert [x.split(" (")[0] for x in r.summary.infeasible_reasons] == [
        f"muscle {i}: moment arm changes sign or vanishes" for i in (2, 3, 4)
    ]
    k = int(
        np.argmin(np.abs(np.concatenate([pm.forces.kinematics.moment_arm[:, 3, 3] for pm in (r.stance, r.flight)])))
    )
    t = np.concatenate([planned30.plan.stance.t, planned30.plan.flight.t])[k]
    assert r.summary.infeasible_reasons[2].endswith(f"at t = {t:.4f} s)"), "the time of the smallest arm"


def test_short_reasons_of_a_sweep_row(robot, planned30):
    """The short form the sweep's CSV and NetCDF store (texts of the default sweep at 30 deg)."""
    sc = score_geometries(robot, planned30, GEOMETRIES, HillParams())
    arr = arrangement("single", robot=robot)
    short = ["; ".join(gait_reasons(sc.verdict.at(g), arr, detail=False)) for g in range(len(GEOMETRIES))]
    assert short[1] == "; ".join(f"muscle {i}: moment arm changes sign or vanishes" for i in (2, 3, 4))
    assert short[2] == "muscle 2: moment arm changes sign or vanishes; muscle 3: moment arm changes sign or vanishes"
    strict = score_geometries(robot, planned30, GEOMETRIES[:1], HillParams(), rules=STRICT)
    text = "; ".join(gait_reasons(strict.verdict.at(0), arr, detail=False))
    assert "muscle 1: tendon strain above the limit" in text


def test_a_verdict_of_hand_made_numbers_renders_each_rule(robot):
    """Every rule of the long and the short form from one verdict, in each form's order."""
    one = muscle_layer(
        robot=robot, planned=plan_gait(robot=robot, gait=GaitParams(), sampling=SAMPLING), rules=STRICT
    ).verdict
    values = {f: getattr(one, f) for f in Verdict.__dataclass_fields__}
    values.update(
        sharing=np.bool_(True),
        sharing_count=np.int64(3),
        sharing_time=np.float64(0.05),
        lift_off=True,
        grf_min=-2.5,
        grf_time=0.01,
        slack=np.array([False, True, False, False]),
        x_b0=np.array([0.1, -0.02, 0.1, 0.1]),
        plan_reasons=("friction ratio 1.2 > mu = 1 (at t = 0.0100 s)",),
        unphysical=np.bool_(True),
        sharing_rule="min-tension2",
    )
    v = Verdict(**values)
    long = reasons(v, (1, 2, 3, 4), ("hip_1", "knee_1", "hip_2", "knee_2"))
    order = ["min-tension2:", "toe would lift off", "x_b0 = -0.02", "friction", "tendon strain", "not finite"]
    kinds = [next(i for i, key in enumerate(order) if key in text) for text in long]
    assert kinds == sorted(kinds) and set(kinds) == set(range(len(order))), long
    assert "stance vertical ground reaction negative (-2.5 N at t = 0.0100 s)" in long[kinds.index(1)]
    assert "at 3 samples (first at t = 0.0500 s)" in long[kinds.index(0)]
    short = reasons(v, (1, 2, 3, 4), ("hip_1", "knee_1", "hip_2", "knee_2"), detail=False)
    assert short[-1] == "no tensions within the muscles' limits produce the torques at some sample"
    # the sweep's order: moment arms, slack lengths, lift-off, the plan's rules, strain, unphysical, sharing
    slack, lift = (
        short.index("muscle 2: tendon slack length not positive"),
        short.index("stance vertical ground reaction negative"),
    )
    assert (
        slack < lift < short.index(values["plan_reasons"][0]) < short.index("muscle 1: tendon strain above the limit")
    )
    assert not v.feasible and one.feasible is not None


def test_joined_verdicts_are_the_verdict_of_the_whole_batch(robot, planned30):
    whole = score_geometries(robot, planned30, GEOMETRIES, HillParams(), chunk=64).verdict
    parts = [score_geometries(robot, planned30, GEOMETRIES[i : i + 1], HillParams()).verdict for i in range(4)]
    joined = join_verdicts(parts)
    for f in MASKS + NUMBERS:
        np.testing.assert_array_equal(getattr(joined, f), getattr(whole, f), err_msg=f)


def test_sharing_rules_are_a_registry_of_named_objects(robot):
    assert list(SHARING_RULES) == ["exact", "min-tension2", "min-work", "pull-only"]
    assert sharing_rule("exact") is SHARING_RULES["exact"] and not SHARING_RULES["exact"].can_fail
    assert all(SHARING_RULES[r].can_fail for r in ("min-tension2", "min-work"))
    assert (
        arrangement("single", robot=robot).sharing == "exact"
        and arrangement("antagonist", robot=robot).sharing == "min-tension2"
    )
    with pytest.raises(ParameterError, match="sharing = 'max-fun': must be one of exact, min-tension2, min-work"):
        sharing_rule("max-fun")


def test_optimize_physical_is_feasible_and_independent_of_the_sharing_rule(robot):
    """The optimizer judges the paper's muscles by the gait layer's verdict: under the strict rules,
    at a gait of the physical body whose plan meets them (torso free, knee flexed at most 60 deg in
    stance), its optimum is feasible, and the same as with min-tension2 sharing (one solution
    either way)."""
    from biped_hill.optimize import optimize_muscles

    template = TemplateParams(r0=0.93, theta0=0.25)
    gait = GaitParams(anchor=PHYSICAL["anchor"], clearance=PHYSICAL["clearance"], template=template, **PHYSICAL_BODY)
    kw = dict(gait=gait, sampling=SAMPLING, maxiter=4, popsize=4, rules=STRAIN_ONLY)
    exact = optimize_muscles(robot=robot, **kw)
    qp = optimize_muscles(robot=robot, sharing="min-tension2", **kw)
    assert exact.sharing == "exact" and qp.sharing == "min-tension2"
    assert exact.summary.feasible and qp.summary.feasible, exact.summary.infeasible_reasons
    assert max(exact.summary.peak_strain) <= STRICT.max_strain
    for a, b in zip(exact.hill.arrays(4)["k1"], qp.hill.arrays(4)["k1"], strict=True):
        assert a == pytest.approx(b, rel=1e-9, abs=1e-9)
    np.testing.assert_allclose(exact.hill.arrays(4)["k2"], qp.hill.arrays(4)["k2"], rtol=1e-9)
    assert exact.cot_fh == pytest.approx(qp.cot_fh, rel=1e-9)
    # scored by cost alone (today's behaviour before the one verdict), the optimum breaks the strain limit
    loose = optimize_muscles(robot=robot, **{**kw, "rules": FeasibilityRules()})
    strained = run_gait(gait, hill=loose.gait_hill, sampling=SAMPLING, robot=robot, rules=STRAIN_ONLY).summary
    assert not strained.feasible and exact.cot_fh > loose.cot_fh
