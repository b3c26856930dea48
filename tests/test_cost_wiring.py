"""The cost seam wired through the results: GaitResult.costs, gait --json, gait.nc, the sweep's
COT_<level>_<model> variables and optimum rule, the optimizer's objective, the paper-convention refusal."""

import json

import numpy as np
import pytest

from biped_hill.cli import main
from biped_hill.costs import COST_MODELS, LEVELS, cost_model
from biped_hill.evaluator import table1_batch
from biped_hill.gait import muscle_layer, plan_gait, run_gait
from biped_hill.muscle import HillBatch
from biped_hill.optimize import MuscleEvaluator, optimize_muscles
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling
from biped_hill.quadrature import absolute_work
from biped_hill.search import HILL_FIELDS
from biped_hill.sweep import SweepGrid, find_optimum, read_csv, run_sweep

SMALL = Sampling(samples=80)


def test_the_summary_cots_are_the_records_work_bit_for_bit(robot, result):
    s, c = result.summary, result.costs
    assert s.cot_f == c.cot("work", "muscle_end"), "COT_F"
    assert s.cot_fh == c.cot("work", "contractile"), "COT_Fh"
    assert s.cot_joint == c.cot("work", "joint") == result.planned.cot_joint, "COT_joint"
    # against the old route: the work integrals of the summary through the plan's M g L
    assert s.cot_f == result.planned.cot(s.work_f) and s.cot_fh == result.planned.cot(s.work_fh)


def test_every_model_at_every_level_it_applies_to(result):
    for name, model in COST_MODELS.items():
        assert set(result.costs.energy[name]) == set(model.levels), name


def test_gait_json_keys(result, tmp_path, capsys):
    d = result.to_dict()
    costs = d["costs"]
    assert list(costs) == list(COST_MODELS)
    for name, model in COST_MODELS.items():
        assert list(costs[name]) == [lv for lv in LEVELS if lv in model.levels], name
    assert costs["work"] == {"joint": d["cot_joint"], "muscle_end": d["cot_f"], "contractile": d["cot_fh"]}
    per = d["costs_per_kg_m"]
    assert "force-time" not in per and set(per) == set(COST_MODELS) - {"force-time"}
    assert per["margaria"]["contractile"] == pytest.approx(costs["margaria"]["contractile"] * 9.81, rel=1e-15)
    b = d["energy_budget"]
    assert abs(b["residual"]) < 1e-12 * b["work"]["contractile"]
    for level in LEVELS:
        assert b["positive"][level] - b["negative"][level] == b["sampled_net"][level], level
        assert b["sampled_net"][level] - b["net"][level] == b["quadrature"][level], level
    assert main(["gait", "--json", "--samples", "80"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"costs", "costs_per_kg_m", "energy_budget"} <= set(out)
    golden = json.loads(open("tests/golden/default-gait.json").read())
    assert not {"costs", "costs_per_kg_m", "energy_budget"} & set(golden), "the golden file predates the costs"


def test_paper_convention_json_has_only_the_defined_costs_and_no_budget(robot):
    r = run_gait(hill=HillParams(convention="paper"), sampling=SMALL, robot=robot)
    d = r.to_dict()
    assert set(d["costs"]["work"]) == set(LEVELS) and "contractile" not in d["costs"]["margaria"]
    assert "minetti-alexander" not in d["costs"] or not d["costs"]["minetti-alexander"]
    assert "energy_budget" not in d and r.energy_budget is None


def test_gait_nc_power_per_actuator_at_each_level(result):
    from biped_hill.timeseries import gait_dataset

    ds = gait_dataset(result)
    n_s = len(result.plan.stance.t)
    for level, dim in (("joint", "joint"), ("muscle_end", "muscle"), ("contractile", "muscle")):
        p = ds[f"power_{level}"]
        assert p.dims == ("time", dim) and p.attrs["units"] == "W" and p.attrs["long_name"], level
        t = ds["t"].values
        work = sum(float(absolute_work(t[sl], p.values[sl], axis=0).sum()) for sl in (slice(0, n_s), slice(n_s, None)))
        assert work == pytest.approx(result.costs.value("work", level), rel=1e-12), f"int |P| dt at {level}"
    assert np.array_equal(ds["power_joint"].values, (ds["tau"] * ds["qd"]).values)


GRID = SweepGrid.from_degrees(theta_knee=(66.0, 84.0), l_ex=(0.15, 0.2), theta_ex_knee=(165.0, 175.0))


@pytest.fixture(scope="module")
def costed():
    return run_sweep(GRID, SMALL, jobs=1, costs=("margaria", "joule"), cost="minetti-alexander")


def test_sweep_cost_variables_only_when_asked(costed):
    plain = run_sweep(GRID, SMALL, jobs=1)
    assert not [v for v in plain.dataset.data_vars if v.startswith("COT_") and v.count("_") > 1]
    assert "costs" not in plain.dataset.attrs and "objective" not in plain.dataset.attrs
    names = [v for v in costed.dataset.data_vars if v.count("_") > 1 and v.startswith("COT_")]
    assert names == [
        "COT_joint_margaria",
        "COT_muscle_end_margaria",
        "COT_contractile_margaria",
        "COT_joint_joule",
        "COT_contractile_minetti-alexander",
    ]
    assert costed.dataset["COT_Fh"].equals(plain.dataset["COT_Fh"]), "the default variables unchanged"
    assert plain.optimum == find_optimum(costed.dataset), "the default rule on the costed Dataset"


def test_sweep_costs_are_the_gait_layers(robot, costed):
    ds = costed.dataset
    for tk, l_ex, knee in ((66.0, 0.15, 165.0), (84.0, 0.2, 175.0)):
        r = run_gait(GaitParams.from_degrees(tk), Geometry.from_degrees(l_ex, knee, 155.0), sampling=SMALL, robot=robot)
        at = dict(theta_knee=tk, L_ex=l_ex, theta_ex_knee=knee)
        for model, level in (("margaria", "contractile"), ("margaria", "joint"), ("minetti-alexander", "contractile")):
            swept = float(ds[f"COT_{level}_{model}"].sel(**at).values.ravel()[0])
            assert swept == pytest.approx(r.costs.cot(model, level), rel=1e-12), f"{model} {level} at {at}"


def test_sweep_optimum_is_the_feasible_gait_of_least_chosen_cost(costed):
    ds, o = costed.dataset, costed.optimum
    v = ds["COT_contractile_minetti-alexander"]
    ok = ds["feasible"] & (ds["error"] == "")
    least = float(v.where(ok).min())
    assert o.cost == least and o.objective == ("minetti-alexander", "contractile")
    where = v.where(ok) == least
    assert float(ds["COT_Fh"].where(where).max()) == o.cot_fh, "the optimum's record is that gait's"
    assert o.to_dict()["objective"] == {"model": "minetti-alexander", "level": "contractile"}
    assert "minimum" not in ds.attrs["optimum_rule"] and "minetti-alexander" in ds.attrs["optimum_rule"]


def test_sweep_cli_costs_columns_and_cost(tmp_path, capsys):
    out = tmp_path / "s"
    argv = ["sweep", "--out", str(out), "--theta-knee", "84", "--samples", "60", "--jobs", "1", "--json"]
    assert main(argv + ["--costs", "positive", "--cost", "positive", "--cost-level", "joint"]) == 0
    rec = json.loads(capsys.readouterr().out)
    df = read_csv(out / "sweep.csv")
    assert {"COT_joint_positive", "COT_muscle_end_positive", "COT_contractile_positive"} <= set(df.columns)
    ok = df["feasible"] & (df["error"] == "")
    assert rec["optimum"]["cost"] == df.loc[ok, "COT_joint_positive"].min()


@pytest.mark.parametrize("command", ["sweep", "optimize", "reproduce"])
def test_paper_convention_refuses_undefined_models_before_any_work(tmp_path, capsys, command):
    out = tmp_path / "never"
    argv = [command, "--hill-convention", "paper", "--cost", "margaria"]
    argv += [] if command == "optimize" else ["--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "margaria" in err[0] and "contractile" in err[0], err
    assert not out.exists(), "nothing created"
    if command != "optimize":
        assert main([command, "--hill-convention", "paper", "--costs", "minetti-alexander", "--out", str(out)]) == 2
        assert "defined at no level" in capsys.readouterr().err


def test_optimize_cost_margaria_does_not_cost_more_margaria_than_the_default(robot):
    kw = dict(sampling=SMALL, seed=1, maxiter=40, popsize=10)
    default = optimize_muscles(robot=robot, **kw)
    margaria = optimize_muscles(robot=robot, cost="margaria", **kw)
    assert margaria.objective == ("margaria", "contractile") and default.cost == default.cot_fh
    ev = MuscleEvaluator(robot, GaitParams(), Geometry(), SMALL, cost="margaria")
    of = lambda opt: float(ev.evaluate(table1_batch(opt.hill)).cost[0])  # noqa: E731
    assert of(margaria) == pytest.approx(margaria.cost, rel=1e-12)
    assert margaria.summary.feasible == default.summary.feasible
    assert of(margaria) <= of(default) + 1e-12, f"margaria {of(margaria)} vs at the default optimum {of(default)}"
    assert "objective" not in default.to_dict() and margaria.to_dict()["cost"] == margaria.cost
    # each search minimizes its own objective (seeded: the two optima differ here)
    assert margaria.hill != default.hill and default.cot_fh <= margaria.cot_fh + 1e-12


def test_evaluator_cost_is_vectorized_and_matches_the_gait_layer(robot):
    planned = plan_gait(robot=robot, gait=GaitParams(), sampling=SMALL)
    sets = [HillParams(k1=k1, k2=k2, x_a0=0.18) for k1, k2 in ((1000.0, 30000.0), (3000.0, 8000.0), (200.0, 90000.0))]
    for model in ("margaria", "minetti-alexander", "positive"):
        ev = MuscleEvaluator(robot, GaitParams(), Geometry(), SMALL, cost=model)
        batch = HillBatch(**{k: np.stack([h.arrays(4)[k] for h in sets]) for k in HILL_FIELDS})
        got = ev.evaluate(batch).cost
        want = [
            muscle_layer(robot=robot, planned=planned, geometry=Geometry(), hill=h, sampling=SMALL).costs.cot(
                model, "contractile"
            )
            for h in sets
        ]
        assert got == pytest.approx(want, rel=1e-12), model
    assert cost_model("work").name == "work"


def test_a_resumed_sweep_keeps_its_costs(tmp_path):
    from biped_hill.sweep import resume_sweep, sweep_from_manifest

    grid = SweepGrid.from_degrees(theta_knee=(84.0,), l_ex=(0.15,))
    first = run_sweep(grid, SMALL, jobs=1, checkpoint=tmp_path, costs=("positive",), cost="margaria")
    recorded = sweep_from_manifest(tmp_path)
    assert recorded["costs"] == ("positive",) and (recorded["cost"], recorded["cost_level"]) == (
        "margaria",
        "contractile",
    )
    again = resume_sweep(tmp_path, jobs=1)  # every task from the checkpoint
    assert again.dataset["COT_joint_positive"].equals(first.dataset["COT_joint_positive"])
    assert again.optimum == first.optimum and again.optimum.objective == ("margaria", "contractile")
