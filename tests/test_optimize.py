"""Muscle-parameter optimization and sensitivity."""

import dataclasses
import json

import numpy as np
import pytest

from biped_hill.cli import main
from biped_hill.gait import muscle_layer, plan_gait, run_gait
from biped_hill.muscle import HillBatch
from biped_hill.optimize import (
    Candidates,
    MuscleEvaluator,
    SearchSpace,
    Variable,
    decode,
    encode,
    minimize_box,
    optimize_muscles,
    paper_claim_holds,
    sensitivity,
)
from biped_hill.params import (
    PHYSICAL,
    PHYSICAL_BODY,
    FeasibilityRules,
    GaitParams,
    Geometry,
    HillParams,
    Sampling,
    TemplateParams,
)

SAMPLING = Sampling(samples=120)

HILL4 = ("k1", "k2", "c1", "x_a0")


@pytest.fixture(scope="module")
def evaluator(robot):
    return MuscleEvaluator(robot, GaitParams(), Geometry(), SAMPLING)


@pytest.fixture(scope="module")
def optimum(robot):
    return optimize_muscles(robot=robot, sampling=SAMPLING, seed=3, maxiter=120)


def _batch(*sets):
    return HillBatch(
        **{f: np.array([np.broadcast_to(np.asarray(s[k], float), 4) for s in sets]) for k, f in enumerate(HILL4)}
    )


def test_box_optimizer_finds_the_known_minimum_of_an_analytic_objective():
    def rosenbrock(x):  # (2, S) -> (S,), minimum 0 at (1, 1)
        return (1 - x[0]) ** 2 + 100 * (x[1] - x[0] ** 2) ** 2

    r = minimize_box(rosenbrock, [(-2.0, 2.0), (-1.0, 3.0)], seed=1)
    assert np.allclose(r.x, [1.0, 1.0], atol=1e-4) and r.fun < 1e-8
    # a minimum on a bound stays on it
    r = minimize_box(lambda x: (x[0] + 1.0) ** 2 + (x[1] - 0.5) ** 2, [(0.0, 2.0), (0.0, 1.0)], seed=2)
    assert np.allclose(r.x, [0.0, 0.5], atol=1e-6)


def test_fast_path_equals_the_full_gait_call(robot, evaluator):
    planned = plan_gait(robot=robot, gait=GaitParams(), sampling=SAMPLING)
    for hill in (
        HillParams(),
        HillParams(k1=0.0, k2=2e5, c1=3.0, x_a0=0.2),
        HillParams(k1=(0.0, 10.0, 500.0, 2e3), k2=(3e4, 5e4, 1e5, 2e4)),
    ):
        arrays = hill.arrays()
        fast = evaluator.evaluate(_batch([arrays[k] for k in ("k1", "k2", "c1", "x_a0")]))
        full = muscle_layer(robot=robot, planned=planned, geometry=Geometry(), hill=hill, sampling=SAMPLING).summary
        assert fast.cot_fh[0] == pytest.approx(full.cot_fh, rel=1e-12), hill
        assert fast.f_max_fh[0] == pytest.approx(max(abs(x) for x in full.peak_fh), rel=1e-12), hill
        assert fast.cot_f[0] == pytest.approx(full.cot_f, rel=1e-12)
        assert fast.f_max[0] == pytest.approx(full.f_max, rel=1e-12)
        assert bool(fast.feasible[0]) == full.feasible  # the paper's muscles: the same verdict


def test_stiff_tendon_without_parallel_elements_is_the_bare_actuator(evaluator):
    e = evaluator.evaluate(_batch((0.0, 1e12, 0.0, 0.25)))
    assert e.cot_fh[0] == pytest.approx(e.cot_f[0], rel=1e-4)
    assert e.f_max_fh[0] == pytest.approx(e.f_max[0], rel=1e-6)


def test_optimum_is_a_local_minimum(robot, optimum, evaluator):
    names = list(optimum.variables)
    bounds = {v.name: v.bounds for v in SearchSpace().variables()}
    x = np.array([optimum.variables[n] for n in names])

    def cot_at(v):
        k1, lk2 = v
        return evaluator.evaluate(_batch((k1, 10.0**lk2, 10.0, 0.25))).cot_fh[0]

    base = cot_at(x)
    assert base == pytest.approx(optimum.cot_fh, rel=1e-12)
    for i, n in enumerate(names):
        lo, hi = bounds[n]
        for sign in (-1.0, 1.0):
            step = 1e-3 * (hi - lo)
            y = x.copy()
            y[i] = np.clip(y[i] + sign * step, lo, hi)
            if y[i] == x[i]:
                continue  # on a bound: no move outward
            assert cot_at(y) >= base * (1 - 1e-9), f"moving {n} by {sign * step:g} lowers COT_Fh"


def test_same_seed_same_result(robot, optimum):
    again = optimize_muscles(robot=robot, sampling=SAMPLING, seed=3, maxiter=120)
    assert again.variables == optimum.variables and again.cot_fh == optimum.cot_fh
    assert again.evaluations == optimum.evaluations


def test_optimum_beats_or_matches_table1_and_reports_the_claim(optimum):
    assert optimum.cot_fh <= optimum.cot_fh_table1
    assert optimum.paper_claim_holds == paper_claim_holds(SearchSpace(), optimum.hill)


def test_claim_rule():
    space = SearchSpace()
    assert paper_claim_holds(space, HillParams(k1=0.0, k2=1e9))
    assert paper_claim_holds(space, HillParams(k1=50.0, k2=10**8.95))
    assert not paper_claim_holds(space, HillParams(k1=500.0, k2=1e9))
    assert not paper_claim_holds(space, HillParams(k1=0.0, k2=1e8))
    assert not paper_claim_holds(space, HillParams(k1=(0.0, 0.0, 0.0, 900.0), k2=1e9))
    assert not paper_claim_holds(space, HillParams(k1=0.0, k2=(1e9, 1e9, 1e8, 1e9)))


def test_per_muscle_search_and_a_force_bound(robot):
    r = optimize_muscles(
        robot=robot, space=SearchSpace(per_muscle=True), sampling=Sampling(samples=60), maxiter=25, popsize=8
    )
    assert len(r.variables) == 8 and len(r.hill.k1) == 4
    bound = 0.9 * r.f_max
    b = optimize_muscles(robot=robot, space=SearchSpace(fh_max=bound), sampling=Sampling(samples=60), maxiter=60)
    assert b.f_max_fh <= bound * 1.01, (b.f_max_fh, bound)


def test_free_theta_knee_and_geometry_search_matches_a_fresh_gait_call(robot):
    """The optimum of a search over theta_knee and the geometry is the gait at what it returns
    (radians decoded, plan and geometry of that candidate), and no worse than Table 1 there."""
    sampling = Sampling(samples=40)
    space = SearchSpace(free_theta_knee=True, free_geometry=True)
    r = optimize_muscles(robot=robot, space=space, sampling=sampling, maxiter=3, popsize=4)
    assert r.theta_knee != GaitParams().theta_knee and r.geometry != Geometry()
    assert r.variables["theta_knee"] == r.theta_knee and r.variables["l_ex"] == r.geometry.l_ex
    full = run_gait(GaitParams(theta_knee=r.theta_knee), r.geometry, r.hill, sampling, robot=robot).summary
    assert r.cot_fh == pytest.approx(full.cot_fh, rel=1e-9) and r.cot_f == pytest.approx(full.cot_f, rel=1e-9)
    assert r.f_max_fh == pytest.approx(max(abs(x) for x in full.peak_fh), rel=1e-9)
    table1 = run_gait(GaitParams(theta_knee=r.theta_knee), r.geometry, HillParams(), sampling, robot=robot).summary
    assert r.cot_fh_table1 == pytest.approx(table1.cot_fh, rel=1e-9)
    assert r.cot_fh <= table1.cot_fh


def test_sensitivity_and_its_figure(evaluator):
    from biped_hill.figures import fig_sensitivity

    s = sensitivity(evaluator, n=21)
    assert s.cot_fh_k2.shape == (4, 21)
    # stiffer tendon without parallel spring -> the bare actuator
    assert s.cot_fh_k2[0, -1] == pytest.approx(s.cot_f, rel=1e-2)
    fig = fig_sensitivity(s)
    axes = fig.get_axes()
    assert len(axes) == 6
    assert axes[3].get_xlabel().startswith("k2") and axes[0].get_ylabel() == "COT_Fh"
    assert axes[0].get_xscale() == "log"


def test_optimize_command_json(capsys, tmp_path):
    plot = tmp_path / "sens.png"
    assert main(["optimize", "--json", "--samples", "60", "--maxiter", "20", "--seed", "5", "--plot", str(plot)]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in (
        "k1",
        "k2",
        "c1",
        "cot_fh",
        "cot_fh_table1",
        "cot_f",
        "f_max_fh",
        "paper_claim_holds",
        "evaluations",
        "seed",
    ):
        assert key in out, key
    assert out["seed"] == 5 and isinstance(out["paper_claim_holds"], bool) and plot.stat().st_size > 10_000
    shared = [out[k] for k in ("k1", "k2", "c1", "x_a0")]
    assert all(len(v) == 4 and len(set(v)) == 1 for v in shared), shared


def test_optimize_json_has_one_shape_with_per_muscle(capsys):
    """--per-muscle keeps the keys' shape: four numbers per parameter, as without it."""
    args = ["optimize", "--json", "--samples", "60", "--maxiter", "3", "--popsize", "4", "--per-muscle"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("k1", "k2", "c1", "x_a0"):
        assert isinstance(out[key], list) and len(out[key]) == 4, key
        assert all(isinstance(x, float) for x in out[key]), key
    assert len(set(out["k1"])) > 1 or len(set(out["k2"])) > 1, "per-muscle search gave one shared set"


def test_bad_search_bounds_are_parameter_errors():
    from biped_hill.errors import ParameterError

    with pytest.raises(ParameterError):
        SearchSpace(k1=(10.0, 1.0))
    with pytest.raises(ParameterError, match="fh_max"):
        SearchSpace(fh_max=-1.0)
    with pytest.raises(ParameterError, match="k2"):
        HillBatch(k1=np.zeros((1, 4)), k2=np.zeros((1, 4)), c1=np.zeros((1, 4)), x_a0=np.ones((1, 4)))


# ---------------------------------------------------------------------------- any muscle arrangement
ARR_SAMPLING = Sampling(samples=40)
# the physical body (torso free, r0 the hip's) at a template whose plan passes the strict plan rules
PHYSICAL_GAIT = GaitParams(
    anchor=PHYSICAL["anchor"],
    clearance=PHYSICAL["clearance"],
    template=TemplateParams(r0=0.93, theta0=0.25),
    **PHYSICAL_BODY,
)


@pytest.fixture(scope="module")
def planned40(robot):
    return plan_gait(robot=robot, gait=GaitParams(), sampling=ARR_SAMPLING)


@pytest.fixture(scope="module")
def antagonist_optimum(robot):
    space = SearchSpace(free_x_a0=True)
    return optimize_muscles(
        robot=robot, space=space, sampling=ARR_SAMPLING, maxiter=6, popsize=5, arrangement="antagonist"
    )


def test_variables_are_data_and_decoding_round_trips():
    space = SearchSpace(per_muscle=True, free_c1=True, free_x_a0=True, free_slack=True, free_geometry=True)
    space = SearchSpace(**{**space.__dict__, "free_theta_knee": True})
    variables = space.variables(8)
    names = [v.name for v in variables]
    assert len(names) == 5 * 8 + 4 and len(set(names)) == len(names)
    assert names[:2] == ["k1_1", "k1_2"] and "log10_k2_8" in names and names[-1] == "theta_knee"
    rng = np.random.default_rng(0)
    x = np.array([rng.uniform(v.lower, v.upper, 5) for v in variables])
    cand = decode(variables, HillParams(), x, 8)
    assert isinstance(cand, Candidates) and len(cand) == 5 and cand.hill.muscles == 8
    row = names.index("log10_k2_3")
    assert np.allclose(cand.hill.k2[:, 2], 10.0 ** x[row], rtol=1e-15)  # muscle 3 (index 2), log10 undone
    assert np.allclose(cand.slack_offset[:, 7], x[names.index("slack_8")])
    assert np.allclose([g.theta_ex_hip for g in cand.geometry], x[names.index("theta_ex_hip")])  # radians
    assert np.allclose(encode(variables, cand), x, rtol=1e-12, atol=1e-15)
    shared = SearchSpace().variables(12)  # shared: one value in every muscle of each set
    one = decode(shared, HillParams(), np.array([[10.0, 20.0], [4.0, 5.0]]), 12)
    assert one.hill.k1.shape == (2, 12) and np.all(one.hill.k1[1] == 20.0) and np.all(one.hill.k2[0] == 1e4)
    assert np.allclose(encode(shared, one), [[10.0, 20.0], [4.0, 5.0]])
    from biped_hill.errors import ParameterError

    with pytest.raises(ParameterError, match="parameter"):
        Variable("k3", 0.0, 1.0)
    with pytest.raises(ParameterError, match="muscle"):
        Variable("theta_knee", 0.5, 1.0, muscle=0)
    with pytest.raises(ParameterError, match="k1_9"):
        decode((Variable("k1", 0.0, 1.0, muscle=8),), HillParams(), np.zeros((1, 1)), 8)


def test_hill_batch_holds_any_number_of_muscles():
    from biped_hill.errors import ParameterError

    b = HillBatch(k1=np.zeros((2, 8)), k2=np.full((2, 1), 1e5), c1=np.full((2, 8), 10.0), x_a0=np.full((2, 1), 0.2))
    assert b.muscles == 8 and b.arrays()["k2"].shape == (2, 8) and len(b.params(1).k2) == 8
    shared = HillBatch(k1=np.zeros((3, 1)), k2=np.full((3, 1), 1e5), c1=np.ones((3, 1)), x_a0=np.full((3, 1), 0.2))
    assert shared.arrays(12)["c1"].shape == (3, 12) and shared.params(0).k2 == 1e5
    with pytest.raises(ParameterError, match="muscles"):
        b.arrays(4)
    with pytest.raises(ParameterError, match="muscles"):
        HillBatch(k1=np.zeros((2, 8)), k2=np.ones((2, 4)), c1=np.ones((2, 8)), x_a0=np.ones((2, 8)))


@pytest.mark.parametrize(
    "name, sharing", [("antagonist", "min-tension2"), ("biarticular", "min-tension2"), ("biarticular", "min-work")]
)
def test_arrangement_evaluation_is_the_gait_layer(robot, name, sharing):
    """Costs and the feasibility verdict of the vectorized evaluation equal the gait layer's, set by set,
    for sets the gait layer accepts and sets it rejects (x_b0 <= 0, tendon strain under strict rules)."""
    # the fibre and push rules (issue 24) off: the sets are chosen for the slack and strain rules
    rules = FeasibilityRules(strict=True, max_strain=0.5, max_fibre_strain=1e5, max_push_impulse=1e5)
    planned = plan_gait(robot=robot, gait=PHYSICAL_GAIT, sampling=ARR_SAMPLING)
    ev = MuscleEvaluator(robot, PHYSICAL_GAIT, Geometry(), ARR_SAMPLING, name, sharing, rules)
    sets = [HillParams(k1=0.0, k2=1e5, x_a0=0.1), HillParams(), HillParams(k1=10.0, k2=2e3, c1=1.0, x_a0=0.08)]
    m = ev.muscles
    batch = HillBatch(**{k: np.array([h.arrays(m)[k] for h in sets]) for k in HILL4})
    fast = ev.evaluate(batch)
    verdicts, reasons = [], []
    for i, hill in enumerate(sets):
        full = muscle_layer(
            robot=robot,
            planned=planned,
            geometry=Geometry(),
            hill=hill,
            sampling=None,
            rules=rules,
            arrangement=name,
            sharing=sharing,
        ).summary
        assert fast.cot_fh[i] == pytest.approx(full.cot_fh, rel=1e-12) and fast.cot_f[i] == pytest.approx(full.cot_f)
        assert fast.f_max_fh[i] == pytest.approx(np.max(np.abs(full.peak_fh)), rel=1e-12)
        assert fast.f_max[i] == pytest.approx(full.f_max, rel=1e-12)
        assert bool(fast.feasible[i]) == full.feasible, (i, full.infeasible_reasons)
        verdicts.append(full.feasible)
        reasons.append(full.infeasible_reasons)
    # the check sees both verdicts; the first set passes, but that min-work may refuse it for its
    # tension jumps alone (issue 24)
    assert verdicts[1:] == [False, False]
    if sharing == "min-work" and not verdicts[0]:
        assert all("tension jump" in r for r in reasons[0]), reasons[0]
    else:
        assert verdicts[0], reasons[0]


def test_arrangement_optimum_is_the_gait_layer_at_its_parameters(robot, planned40, antagonist_optimum):
    opt = antagonist_optimum
    assert opt.arrangement == "antagonist" and opt.sharing == "min-tension2" and len(opt.muscles) == 8
    full = muscle_layer(
        robot=robot,
        planned=planned40,
        geometry=Geometry(),
        hill=opt.gait_hill,
        sampling=ARR_SAMPLING,
        rules=None,
        arrangement="antagonist",
        sharing="min-tension2",
    )
    full = full.summary
    assert opt.cot_fh == pytest.approx(full.cot_fh, rel=1e-12) and opt.cot_f == pytest.approx(full.cot_f, rel=1e-12)
    assert opt.f_max_fh == pytest.approx(np.max(np.abs(full.peak_fh)), rel=1e-12)
    for f in dataclasses.fields(full):  # field by field: a muscle without a tension jump has its time NaN
        a, b = getattr(opt.summary, f.name), getattr(full, f.name)
        same = (
            a == b
            if isinstance(a, (str, bool)) or (isinstance(a, tuple) and a and isinstance(a[0], str))
            else (np.array_equal(np.asarray(a, float), np.asarray(b, float), equal_nan=True))
        )
        assert same, f"summary.{f.name}: optimizer {a} != gait layer {b}"
    assert full.feasible  # x_a0 searched: the optimizer found a feasible set
    assert opt.cot_fh <= opt.cot_fh_table1
    # Table 1's x_a0 = 0.25 m is longer than some antagonist muscles: every set infeasible, reported so
    fixed = optimize_muscles(robot=robot, sampling=ARR_SAMPLING, maxiter=2, popsize=3, arrangement="antagonist")
    assert not fixed.summary.feasible and any("slack length" in r for r in fixed.summary.infeasible_reasons)


def test_infeasible_candidates_lose_to_feasible_ones(robot):
    """Under strict rules with a tight strain limit, soft tendons are infeasible: the optimum avoids them,
    where the same search with a loose limit does not."""
    space = SearchSpace(log10_k2=(3.0, 7.0), free_x_a0=True)
    kw = dict(gait=PHYSICAL_GAIT, space=space, sampling=ARR_SAMPLING, maxiter=6, popsize=5, arrangement="antagonist")
    off = dict(max_fibre_strain=1e5, max_push_impulse=1e5)  # the fibre and push rules (issue 24) off
    loose = optimize_muscles(robot=robot, rules=FeasibilityRules(strict=True, max_strain=100.0, **off), **kw)
    tight = optimize_muscles(robot=robot, rules=FeasibilityRules(strict=True, max_strain=0.03, **off), **kw)
    assert loose.summary.feasible and max(loose.summary.peak_strain) > 0.03  # the limit binds
    assert tight.summary.feasible and max(tight.summary.peak_strain) <= 0.03 and tight.cot_fh > loose.cot_fh


def test_arrangement_same_seed_same_result(robot, antagonist_optimum):
    space = SearchSpace(free_x_a0=True)
    again = optimize_muscles(
        robot=robot, space=space, sampling=ARR_SAMPLING, maxiter=6, popsize=5, arrangement="antagonist"
    )
    assert again.variables == antagonist_optimum.variables and again.cot_fh == antagonist_optimum.cot_fh


@pytest.mark.parametrize("name, sharing", [("antagonist", "min-work"), ("biarticular", "min-tension2")])
def test_stiff_tendon_limit_per_arrangement(robot, name, sharing):
    ev = MuscleEvaluator(robot, GaitParams(), Geometry(), ARR_SAMPLING, name, sharing)
    one = lambda v: np.full((1, 1), v)  # noqa: E731
    stiff = ev.evaluate(HillBatch(k1=one(0.0), k2=one(1e12), c1=one(0.0), x_a0=one(0.1)))
    soft = ev.evaluate(HillBatch(k1=one(0.0), k2=one(1e4), c1=one(0.0), x_a0=one(0.1)))
    assert stiff.cot_fh[0] == pytest.approx(stiff.cot_f[0], rel=1e-4)
    assert abs(soft.cot_fh[0] - soft.cot_f[0]) > 1e-3 * soft.cot_f[0]  # the limit is not trivially reached


def test_single_under_min_tension2_is_the_exact_sharing(robot, evaluator):
    """The paper's muscles have one solution: min-tension2 (a QP) gives the exact rule's numbers and verdict."""
    via = MuscleEvaluator(robot, GaitParams(), Geometry(), SAMPLING, "single", "min-tension2")
    batch = _batch((0.0, 1e5, 10.0, 0.25), (100.0, 3e4, 10.0, 0.25))
    a, b = via.evaluate(batch), evaluator.evaluate(batch)
    assert evaluator.sharing == "exact" and via.sharing == "min-tension2"
    assert np.allclose(a.cot_fh, b.cot_fh, rtol=1e-9) and np.allclose(a.f_max_fh, b.f_max_fh, rtol=1e-9)
    assert np.all(a.feasible) and np.array_equal(a.feasible, b.feasible)


def test_optimize_command_with_an_arrangement(capsys):
    args = ["optimize", "--json", "--samples", "40", "--maxiter", "2", "--popsize", "3", "--arrangement", "antagonist"]
    assert main(args + ["--sharing", "min-work", "--free-xa0"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["arrangement"] == "antagonist" and out["sharing"] == "min-work" and len(out["muscles"]) == 8
    assert all(len(out[k]) == 8 for k in ("k1", "k2", "c1", "x_a0", "x_b0", "fh_push_fraction", "peak_strain"))
    assert isinstance(out["feasible"], bool) and isinstance(out["infeasible_reasons"], list)
    assert main(args[:-2] + ["--per-muscle"]) == 0 and "feasible under" not in capsys.readouterr().out


def test_pull_only_penalizes_contractile_elements_that_push(robot):
    """--pull-only: a tension-only muscle's contractile element pushing (F_h < 0, the gait layer's
    fh_push_fraction) is penalized. Without parallel elements (k1 = c1 = 0) F_h = T >= 0 never pushes;
    a damper (c1 > 0) makes it push while the muscle lengthens slack."""
    from biped_hill.optimize import INFEASIBLE_PENALTY, objective_values

    ev = MuscleEvaluator(robot, GaitParams(), Geometry(), ARR_SAMPLING, "antagonist")
    col = lambda *v: np.array(v, float)[:, None]  # noqa: E731
    scores = ev.evaluate(HillBatch(k1=col(0.0, 0.0), k2=col(1e5, 1e5), c1=col(0.0, 10.0), x_a0=col(0.1, 0.1)))
    push = scores.fh_push_fraction.sum(axis=-1)
    assert push[0] == 0.0 and push[1] > 0.05 and np.all(scores.feasible)
    plain = objective_values(SearchSpace(), scores)
    pull = objective_values(SearchSpace(pull_only=True), scores)
    assert np.array_equal(plain, scores.cot_fh)
    assert pull[0] == plain[0] and pull[1] == pytest.approx(plain[1] + INFEASIBLE_PENALTY * push[1])
    opt = optimize_muscles(
        robot=robot,
        space=SearchSpace(free_x_a0=True, free_c1=True, pull_only=True),
        sampling=ARR_SAMPLING,
        maxiter=3,
        popsize=4,
        arrangement="antagonist",
    )
    assert opt.space.pull_only and opt.summary.feasible


def test_the_search_is_bounded_by_maxiter_and_popsize():
    """Issue 27 item 7: the polish stops near the global stage's count of evaluations, so a search
    of many variables with a small --maxiter and --popsize ends, and the progress bar's total
    (search_evaluations) is an upper bound of what it scores."""
    from biped_hill.search import minimize_box, search_evaluations

    n, seen = 40, []
    target = np.linspace(0.1, 0.9, n)[:, None]
    box = minimize_box(
        lambda x: np.sum((x - target) ** 2 + 0.1 * np.sin(20 * x) ** 2, axis=0),
        [(0.0, 1.0)] * n,
        seed=0,
        maxiter=2,
        popsize=3,
        progress=seen.append,
    )
    first, polish = search_evaluations(n, 2, 3)
    assert sum(seen) == box.evaluations, "the progress callback sees every scored candidate"
    assert box.evaluations <= first + polish, (box.evaluations, first, polish)
    assert box.evaluations > first, "the polish ran"
