"""Muscle-parameter optimization and sensitivity."""

import json

import numpy as np
import pytest

from biped_hill.cli import main
from biped_hill.gait import muscle_layer, plan_gait
from biped_hill.muscle import HillBatch
from biped_hill.optimize import (
    MuscleEvaluator,
    SearchSpace,
    minimize_box,
    optimize_muscles,
    paper_claim_holds,
    sensitivity,
)
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling

SAMPLING = Sampling(samples=120)


@pytest.fixture(scope="module")
def evaluator(robot):
    return MuscleEvaluator(robot, GaitParams(), Geometry(), SAMPLING)


@pytest.fixture(scope="module")
def optimum(robot):
    return optimize_muscles(robot, sampling=SAMPLING, seed=3, maxiter=120)


def _batch(*sets):
    return HillBatch(*(np.array([np.broadcast_to(np.asarray(s[k], float), 4) for s in sets]) for k in range(4)))


def test_box_optimizer_finds_the_known_minimum_of_an_analytic_objective():
    def rosenbrock(x):  # (2, S) -> (S,), minimum 0 at (1, 1)
        return (1 - x[0]) ** 2 + 100 * (x[1] - x[0] ** 2) ** 2

    r = minimize_box(rosenbrock, [(-2.0, 2.0), (-1.0, 3.0)], seed=1)
    assert np.allclose(r.x, [1.0, 1.0], atol=1e-4) and r.fun < 1e-8
    # a minimum on a bound stays on it
    r = minimize_box(lambda x: (x[0] + 1.0) ** 2 + (x[1] - 0.5) ** 2, [(0.0, 2.0), (0.0, 1.0)], seed=2)
    assert np.allclose(r.x, [0.0, 0.5], atol=1e-6)


def test_fast_path_equals_the_full_gait_call(robot, evaluator):
    planned = plan_gait(robot, GaitParams(), SAMPLING)
    for hill in (
        HillParams(),
        HillParams(k1=0.0, k2=2e5, c1=3.0, x_a0=0.2),
        HillParams(k1=(0.0, 10.0, 500.0, 2e3), k2=(3e4, 5e4, 1e5, 2e4)),
    ):
        arrays = hill.arrays()
        fast_cot, fast_peak, cot_f, _ = evaluator.evaluate(_batch([arrays[k] for k in ("k1", "k2", "c1", "x_a0")]))
        full = muscle_layer(robot, planned, Geometry(), hill, SAMPLING).summary
        assert fast_cot[0] == pytest.approx(full.cot_fh, rel=1e-12), hill
        assert fast_peak[0] == pytest.approx(max(abs(x) for x in full.peak_fh), rel=1e-12), hill
        assert cot_f == pytest.approx(full.cot_f, rel=1e-12)


def test_stiff_tendon_without_parallel_elements_is_the_bare_actuator(evaluator):
    cot, peak, cot_f, f_max = evaluator.evaluate(_batch((0.0, 1e12, 0.0, 0.25)))
    assert cot[0] == pytest.approx(cot_f, rel=1e-4)
    assert peak[0] == pytest.approx(f_max, rel=1e-6)


def test_optimum_is_a_local_minimum(robot, optimum, evaluator):
    names = list(optimum.variables)
    bounds = {n: (lo, hi) for n, lo, hi in SearchSpace().variables()}
    x = np.array([optimum.variables[n] for n in names])

    def cot_at(v):
        k1, lk2 = v
        return evaluator.evaluate(_batch((k1, 10.0**lk2, 10.0, 0.25)))[0][0]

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
    again = optimize_muscles(robot, sampling=SAMPLING, seed=3, maxiter=120)
    assert again.variables == optimum.variables and again.cot_fh == optimum.cot_fh
    assert again.evaluations == optimum.evaluations


def test_optimum_beats_or_matches_table1_and_reports_the_claim(optimum):
    assert optimum.cot_fh <= optimum.cot_fh_table1
    assert optimum.paper_claim_holds == paper_claim_holds(SearchSpace(), optimum.variables)


def test_claim_rule():
    space = SearchSpace()
    assert paper_claim_holds(space, {"k1": 0.0, "log10_k2": 9.0})
    assert paper_claim_holds(space, {"k1": 50.0, "log10_k2": 8.95})
    assert not paper_claim_holds(space, {"k1": 500.0, "log10_k2": 9.0})
    assert not paper_claim_holds(space, {"k1": 0.0, "log10_k2": 8.0})
    assert not paper_claim_holds(
        space,
        {
            "k1_1": 0.0,
            "k1_2": 0.0,
            "k1_3": 0.0,
            "k1_4": 900.0,
            "log10_k2_1": 9,
            "log10_k2_2": 9,
            "log10_k2_3": 9,
            "log10_k2_4": 9,
        },
    )


def test_per_muscle_search_and_a_force_bound(robot):
    r = optimize_muscles(
        robot, space=SearchSpace(per_muscle=True), sampling=Sampling(samples=60), maxiter=25, popsize=8
    )
    assert len(r.variables) == 8 and len(r.hill.k1) == 4
    bound = 0.9 * r.f_max
    b = optimize_muscles(robot, space=SearchSpace(fh_max=bound), sampling=Sampling(samples=60), maxiter=60)
    assert b.f_max_fh <= bound * 1.01, (b.f_max_fh, bound)


def test_free_theta_knee_and_geometry_search_runs(robot):
    r = optimize_muscles(
        robot,
        space=SearchSpace(free_theta_knee=True, free_geometry=True),
        sampling=Sampling(samples=40),
        maxiter=3,
        popsize=4,
    )
    assert 30.0 <= np.degrees(r.theta_knee) <= 84.0
    assert 0.05 <= r.geometry.l_ex <= 0.25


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
        HillBatch(np.zeros((1, 4)), np.zeros((1, 4)), np.zeros((1, 4)), np.ones((1, 4)))
