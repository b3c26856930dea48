"""biped-hill compare: the co-optimization of gait and actuation, its tasks, files and re-runnable optima."""

import dataclasses
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from biped_hill.cli import main
from biped_hill.compare import ACTUATIONS, Problem, Setting, co_optimize, grid_best, judged, violation
from biped_hill.compare.run import CompareSpec, compare_dataset, record_rows, run_compare, run_task
from biped_hill.gait import run_gait
from biped_hill.params import FeasibilityRules, GaitParams, Geometry, HillParams, Sampling, TemplateParams
from biped_hill.runfile import GaitInputs, inputs_from, read_inputs, write_inputs

FAST = Setting(sampling=Sampling(samples=60))
# the torso held (it plans in a tenth of the free torso's time): for checks of the records and files,
# which do not need a feasible gait (the strict rules refuse every held torso)
HELD = Setting(gait=replace(FAST.gait, torso="held"), sampling=FAST.sampling)
BUDGET = dict(maxiter=1, popsize=1, polish=4)


def test_gait_inputs_round_trip_through_json_exactly(tmp_path):
    inputs = GaitInputs(
        gait=GaitParams(
            theta_knee=1.2345678901234567,
            template=TemplateParams(r0=0.8111111111111111, theta0=0.3141592653589793 / 1.7, xd0=3.0000000000000004),
            anchor="com",
            clearance=0.02,
            leg_reference="hip",
            torso="free",
        ),
        geometry=Geometry(0.1234, 2.9876543210987654, 2.7),
        hill=HillParams(k1=(1.0, 2.0, 3.0, 4.0), k2=1e5, c1=0.5, x_a0=0.1, slack="muscle"),
        sampling=Sampling(samples=77, pmb_samples=None),
        rules=FeasibilityRules(strict=True, mu=0.7),
        arrangement="antagonist",
        sharing="min-work",
    )
    path = write_inputs(inputs, tmp_path / "inputs.json")
    assert read_inputs(path) == inputs, "the gait inputs read back from their file"
    assert GaitInputs.from_dict(json.loads(json.dumps(GaitInputs().to_dict()))) == GaitInputs()


def test_a_file_that_is_no_gait_inputs_is_refused(tmp_path):
    from biped_hill.errors import ParameterError

    with pytest.raises(ParameterError, match="params"):
        inputs_from({"something": 1})
    (tmp_path / "bad.json").write_text("{nope")
    with pytest.raises(ParameterError, match="not JSON"):
        read_inputs(tmp_path / "bad.json")


def test_judged_verdict_keeps_only_the_rules_of_the_actuation(robot):
    """A gait of the physical body whose plan meets the strict rules (knee flexed at most 60 deg in
    stance, the torso free) fails its Hill muscles' strict rules (tendon strain); the same gait is
    feasible for the motors, whose judge keeps only the plan's rules, and its violation is 0
    exactly when the judged verdict is feasible."""
    rules = FeasibilityRules(strict=True)
    gait = replace(FAST.gait, template=replace(FAST.gait.template, r0=0.96, theta0=0.3))
    r = run_gait(robot=robot, gait=gait, hill=FAST.hill, sampling=FAST.sampling, rules=rules)
    assert not r.verdict.plan_reasons and not r.summary.feasible, r.summary.infeasible_reasons
    assert any("tendon strain" in x for x in r.summary.infeasible_reasons), r.summary.infeasible_reasons
    for name, act in ACTUATIONS.items():
        if act.arrangement != "single":
            continue
        v = judged(r.verdict, act)
        viol = violation(v, r.summary, rules)
        assert (viol == 0.0) == bool(v.feasible), f"{name}: violation {viol} vs verdict {bool(v.feasible)}"
    assert bool(judged(r.verdict, ACTUATIONS["motors"]).feasible), "the motors are judged by the plan only"
    assert not bool(judged(r.verdict, ACTUATIONS["hill"]).feasible), "the Hill muscles keep the strain rules"


def test_the_search_starts_from_a_gait_every_actuation_can_run(robot):
    """Without a warm start the first candidate is the upright touch-down with the bare force
    actuator in series with a stiff tendon (START): feasible by each actuation's verdict at 3 m/s,
    so a small search has a feasible point to improve on."""
    from biped_hill.compare.cooptimize import START

    for name in ACTUATIONS:
        problem = Problem(robot, 3.0, name, FAST)
        p = problem.point(problem.start())
        assert p.feasible, f"{name}: the start is infeasible: {p.reasons}"
        values = {v.name: v.value(u) for v, u in zip(problem.vars, p.u, strict=True)}
        for k, want in START.items():
            if k in values:
                assert math.isclose(values[k], want, rel_tol=1e-12, abs_tol=1e-12), f"{name}: start {k} {values[k]}"


@pytest.mark.slow
@pytest.mark.parametrize("name", list(ACTUATIONS))
def test_every_optimum_is_feasible_by_the_verdict_or_none_found(robot, name):
    opt = co_optimize(robot, 3.0, name, FAST, **BUDGET)
    assert opt.evaluations >= 5 and opt.seconds > 0
    if opt.found:
        again = run_gait(robot=robot, **opt.inputs.run_kwargs())
        assert bool(judged(again.verdict, ACTUATIONS[name]).feasible), f"{name}: optimum infeasible on re-run"
        assert again.costs.cot(opt.cost_model, opt.level) == opt.cost, f"{name}: the optimum's cost on re-run"
        assert (
            abs(again.plan.template.step_length / (again.plan.template.t_stance + again.plan.template.t_flight) - 3.0)
            < 1e-9
        )
    else:
        assert opt.violation > 0 and opt.reasons, f"{name}: none found must give its closest point's reasons"


@pytest.mark.slow
def test_no_optimum_worse_than_the_best_feasible_point_of_a_coarse_grid(robot):
    """The motors at 3 m/s: 2 values of each of the 4 variables (16 gaits) against the search."""
    grid = grid_best(Problem(robot, 3.0, "motors", FAST, cost="work"), levels=2)
    assert grid.feasible, "the coarse grid has a feasible gait"
    opt = co_optimize(robot, 3.0, "motors", FAST, cost="work", maxiter=3, popsize=3, polish=20)
    assert opt.found and opt.cost <= grid.cost, f"optimum {opt.cost} worse than the grid's {grid.cost}"


@pytest.mark.slow
def test_under_work_the_push_pull_optimum_is_never_below_the_motors(robot):
    """COT_F = COT_joint for every gait of the paper's single-joint actuators, and the motors'
    rules are a subset of theirs: started from the push-pull optimum's gait, the motors' search
    ends at or below it."""
    pp = co_optimize(robot, 3.0, "push-pull", FAST, cost="work", **BUDGET)
    assert pp.found
    r = pp.result
    assert math.isclose(r.summary.cot_f, r.summary.cot_joint, rel_tol=1e-12), "COT_F = COT_joint (single, exact)"
    warm = pp.unit[:4]  # the template and the knee: the motors' variables
    motors = co_optimize(robot, 3.0, "motors", FAST, cost="work", warm=warm, **BUDGET)
    assert motors.found and motors.cost <= pp.cost * (1 + 1e-12), f"motors {motors.cost} above push-pull {pp.cost}"


@pytest.mark.slow
def test_at_the_default_speed_the_hill_optimum_is_no_worse_than_optimize_on_the_studys_gait(robot):
    """The study's best gait (the default sweep's optimum: its swing knee and geometry), given the
    physical body upright enough for the strict rules (r0 0.96 m, theta0 0.3 rad) at the default
    template's speed: ``optimize`` searches its shared k1, k2 and c1 (each x_a0 half its muscle's
    first length) under the comparison's rules and objective; the compare problem scores that same
    point to the same cost, and the Hill co-optimization, which searches it and more, ends no
    higher."""
    from biped_hill import space
    from biped_hill.compare.cooptimize import FIBRE_FRACTION
    from biped_hill.gait import muscle_layer, plan_gait
    from biped_hill.optimize import SearchSpace, optimize_muscles
    from biped_hill.speed import at_speed, mean_speed
    from biped_hill.sweep import SweepGrid, run_sweep

    s = FAST
    speed = mean_speed(plan_gait(GaitParams(), s.sampling, robot=robot).plan.template)
    assert abs(speed - 2.92) < 5e-3, f"the default template's speed {speed} m/s"
    theta_knee, l_ex, knee, hip = run_sweep(SweepGrid(), jobs=1).optimum.point
    upright = replace(s.gait, template=replace(s.gait.template, r0=0.96, theta0=0.3))
    gait = at_speed(
        speed, robot=robot, params=replace(upright, theta_knee=math.radians(theta_knee)), sampling=s.sampling
    )
    geometry = Geometry.from_degrees(l_ex, knee, hip)
    first = muscle_layer(plan_gait(gait, s.sampling, robot=robot), geometry, s.hill, s.sampling, robot=robot)
    hill = replace(s.hill, x_a0=tuple(0.5 * float(x) for x in first.stance.forces.kinematics.x_m[0]))
    best = optimize_muscles(
        gait,
        geometry,
        hill,
        robot=robot,
        space=SearchSpace(free_c1=True),
        sampling=s.sampling,
        rules=s.rules,
        cost="margaria",
        cost_level="contractile",
        maxiter=10,
        popsize=6,
    )
    assert best.summary.feasible, f"optimize's optimum infeasible: {best.summary.infeasible_reasons}"
    problem = Problem(robot, speed, "hill", s, cost="margaria")
    values = {FIBRE_FRACTION: 0.5}
    for v in problem.vars:
        if v.name != FIBRE_FRACTION:
            values[v.name] = space.axis(v.name).of(gait, geometry, best.hill)
    u = tuple(v.unit(values[v.name]) for v in problem.vars)
    same = problem.point(u)
    assert same.feasible and math.isclose(same.cost, best.cost, rel_tol=1e-9), (
        f"the compare problem scores optimize's optimum {same.cost} (violation {same.violation}), optimize {best.cost}"
    )
    opt = co_optimize(robot, speed, "hill", s, cost="margaria", warm=u, **BUDGET)
    assert opt.found and opt.cost <= best.cost * (1 + 1e-9), f"co-optimized {opt.cost} above optimize's {best.cost}"


@pytest.mark.slow
def test_a_compare_optimum_equals_gait_params_of_itself_bit_for_bit(tmp_path, capsys):
    spec = CompareSpec(speeds=(3.0,), actuations=("hill",), setting=FAST, verify=False, **BUDGET)
    rec = run_task(spec, 0, "hill")
    path = tmp_path / "hill.json"
    path.write_text(json.dumps(rec))
    capsys.readouterr()
    assert main(["gait", "--params", str(path), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["costs"] == rec["costs"], "every cost model and level, bit for bit"
    assert got["energy_budget"] == rec["energy_budget"]
    assert main(["verify", "--params", str(path), "--json", "--level", "muscle-end"]) == 0


def _files(out):
    return {p.relative_to(out).as_posix(): p for p in sorted(out.rglob("*")) if p.is_file()}


def _without_seconds(path):
    """A file's content with the measured seconds left out."""
    if path.suffix == ".nc":
        import xarray as xr

        with xr.open_dataset(path) as ds:
            return ds.drop_vars("seconds").load()
    if path.suffix == ".csv":
        lines = path.read_text().splitlines()
        col = lines[0].split(",").index("seconds")
        return [",".join(c for k, c in enumerate(line.split(",")) if k != col) for line in lines]
    if path.suffix == ".json":
        obj = json.loads(path.read_text())
        obj.pop("seconds", None)
        return obj
    return path.read_bytes()


@pytest.mark.slow
def test_a_resumed_comparison_writes_the_same_records(tmp_path):
    spec = CompareSpec(speeds=(2.6, 3.0), actuations=("motors", "push-pull"), setting=HELD, verify=False, **BUDGET)
    whole = run_compare(spec, tmp_path / "whole")
    part = run_compare(spec, tmp_path / "part", limit=1)
    assert len(part) == 1
    first = json.loads(next((tmp_path / "part" / "tasks").glob("*.json")).read_text())
    resumed = run_compare(spec, tmp_path / "part", resume=True, jobs=2)
    assert set(resumed) == set(whole)
    for key in whole:
        a, b = dict(whole[key]), dict(resumed[key])
        a.pop("seconds"), b.pop("seconds")
        assert a == b, f"task {key}: resumed record differs"
    kept = resumed[(first["index"], first["actuation"])]
    assert kept == first, "a checkpointed task is not run again"
    # the warm start: the second speed starts from the first's optimum
    ds = compare_dataset(spec, resumed)
    assert ds["cot"].dims == ("speed", "actuation", "model", "level")
    assert set(r["actuation"] for r in record_rows(spec, resumed)) == {"motors", "push-pull"}
    from biped_hill.errors import CheckpointError

    with pytest.raises(CheckpointError, match=rf"other options than the comparison's: seed {spec.seed} \(now 1\)"):
        run_compare(dataclasses.replace(spec, seed=1), tmp_path / "part", resume=True)
    with pytest.raises(CheckpointError, match=r"setting\.sampling\.samples 60 \(now 30\)"):  # nested, by its dotted key
        setting = replace(HELD, sampling=Sampling(samples=30))
        run_compare(dataclasses.replace(spec, setting=setting), tmp_path / "part", resume=True)


def test_a_rerun_without_resume_keeps_an_interrupted_comparisons_tasks_and_bad_jobs_are_refused(tmp_path, capsys):
    from biped_hill.errors import ParameterError

    out = tmp_path / "cmp"
    task = out / "checkpoint" / "tasks" / "motors-000.json"
    task.parent.mkdir(parents=True)
    task.write_text("{}")
    argv = ["compare", "--speeds", "3", "--actuations", "motors", "--out", str(out), "-q"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "1 finished task(s) of an unfinished comparison" in err and "--resume" in err and len(err.splitlines()) == 1
    assert task.read_text() == "{}", "the finished task was thrown away"
    for jobs in ("0", "-1"):
        assert main([*argv[:-1], "--out", str(tmp_path / f"j{jobs}"), "--jobs", jobs]) == 2
        err = capsys.readouterr().err
        assert f"jobs = {jobs}: must be a positive integer" in err, err
        assert not (tmp_path / f"j{jobs}").exists(), "the folder is created only for a run that can start"
    spec = CompareSpec(speeds=(3.0,), actuations=("motors",), setting=HELD, verify=False, **BUDGET)
    with pytest.raises(ParameterError, match="jobs"):
        run_compare(spec, tmp_path / "lib", jobs=0)
    afile = tmp_path / "afile"
    afile.write_text("")
    assert main([*argv[:-2], str(afile)]) == 2
    assert f"--out {afile}: exists and is not a folder" in capsys.readouterr().err


@pytest.fixture(scope="module")
def held_comparison(tmp_path_factory):
    """The motors and the push-pull actuators at 3 m/s with the torso held (records and files only)."""
    spec = CompareSpec(speeds=(3.0,), actuations=("motors", "push-pull"), setting=HELD, verify=False, **BUDGET)
    return spec, run_compare(spec, tmp_path_factory.mktemp("held") / "checkpoint")


def test_a_record_keeps_only_the_levels_its_actuation_has(held_comparison):
    from biped_hill.compare.actuations import HILL_BUDGET

    assert ACTUATIONS["motors"].levels == ("joint",)
    assert ACTUATIONS["push-pull"].levels == ("joint", "muscle_end")
    assert ACTUATIONS["hill"].levels == ("joint", "muscle_end", "contractile")
    spec, done = held_comparison
    for (_, name), rec in done.items():
        levels = set(ACTUATIONS[name].levels)
        for key in ("costs", "costs_per_kg_m"):
            have = {lv for by in rec[key].values() for lv in by}
            assert have == levels, f"{name}: {key} at {sorted(have)}"
        b = rec["energy_budget"]
        assert not set(HILL_BUDGET) & set(b), f"{name}: Hill terms {sorted(set(HILL_BUDGET) & set(b))} in its budget"
        assert set(b["work"]) == levels and b["body_change"] == b["net"]["joint"], name
        assert ("muscle_end_residual" in b) == (name == "push-pull"), name
    ds = compare_dataset(spec, done)
    assert "force-time at the joints: m" in ds["cot"].attrs["long_name"], "the one model whose COT has a unit"
    cot = ds["cot"].sel(speed=3.0, model="work")
    assert np.isnan(cot.sel(actuation="motors", level=["muscle_end", "contractile"])).all(), "motors: no muscles"
    assert np.isnan(cot.sel(actuation="push-pull", level="contractile")), "push-pull: no contractile element"
    assert np.isfinite(cot.sel(actuation="push-pull", level=["joint", "muscle_end"])).all()
    rows = {r["actuation"]: r for r in record_rows(spec, done)}
    assert math.isnan(rows["motors"]["COT_contractile_work"]) and math.isfinite(rows["motors"]["COT_joint_joule"])


def test_force_replaces_the_earlier_comparisons_optima_and_keeps_other_files(tmp_path, held_comparison):
    from biped_hill.cli.compare import write_outputs

    spec, done = held_comparison
    optima = tmp_path / "optima"
    optima.mkdir()
    for name in ("hill-001.json", "push-pull-000.json", "motors-1000.json", "notes.json", "hill-x.json"):
        (optima / name).write_text("{}")
    write_outputs(spec, done, tmp_path, 0.0)
    have = sorted(p.name for p in optima.iterdir())
    assert have == ["hill-x.json", "motors-000.json", "notes.json", "push-pull-000.json"], have
    meta = json.loads((tmp_path / "compare.json").read_text())
    assert meta["optima"] == ["optima/motors-000.json", "optima/push-pull-000.json"]
    rows = record_rows(spec, done)
    numeric = [k for k, v in rows[0].items() if isinstance(v, float | int) and not isinstance(v, bool)]
    assert set(numeric) <= set(meta["units"]), f"columns without a unit: {sorted(set(numeric) - set(meta['units']))}"
    assert meta["units"]["theta0"] == "rad" and meta["units"]["l_ex"] == "m" and meta["units"]["COT_joint_work"] == "1"
    assert meta["units"]["COT_joint_force-time"] == "m" and meta["units"]["COT_muscle_end_force-time"] == "1"
    md = (tmp_path / "report.md").read_text()
    budget = md.split("## Energy budgets")[1].split("\n## ")[0]
    motors = next(line for line in budget.splitlines() if "| motors |" in line)
    assert motors.count(" - |") >= 6, f"the motors' budget row shows Hill terms: {motors}"


@pytest.mark.slow
def test_the_compare_command_writes_its_files_and_answers_first(tmp_path, capsys):
    out = tmp_path / "cmp"
    argv = ["compare", "--speeds", "2.6", "3", "--actuations", "motors", "hill", "--out", str(out)]
    argv += ["--maxiter", "1", "--popsize", "1", "--polish", "2", "--samples", "60", "-q"]
    assert main(argv) == 0
    files = _files(out)
    for name in ("compare.nc", "compare.csv", "compare.json", "report.md", "report.html", "figures/cost_speed.png"):
        assert name in files and files[name].stat().st_size > 100, name
    assert "optima/hill-001.json" in files and "optima/motors-000.json" in files
    md = files["report.md"].read_text()
    first = md.split("\n\n")[1]
    rows = list(csv_rows(files["compare.csv"]))
    found = [r for r in rows if r["found"] == "True"]
    assert found, "a feasible optimum at some speed"
    best = min(found, key=lambda r: float(r["cost_per_kg_m"]))
    assert f"{float(best['cost_per_kg_m']):.2f}" in first and "3.5-4.2 J/(kg m)" in first
    assert "data:image/png;base64," in files["report.html"].read_text()
    assert "## Continuity in speed" in md and "Between neighbouring speeds (2 steps over the actuations)" in first
    import xarray as xr

    with xr.open_dataset(files["compare.nc"]) as ds:
        assert ds.sizes["speed"] == 2 and ds.sizes["actuation"] == 2
        hill = ds.sel(actuation="hill", speed=3.0)
        rec = json.loads(files["optima/hill-001.json"].read_text())
        assert float(hill["cot"].sel(model="work", level="contractile")) == rec["costs"]["work"]["contractile"]
        assert np.isnan(float(ds["param_k1"].sel(actuation="motors", speed=3.0))), "the motors have no k1"
        assert ds["jump_from_lower"].dims == ("speed", "actuation") and ds["search_missed"].dtype == np.int8
        assert np.isnan(ds["change_from_lower"].sel(speed=2.6)).all(), "no lower neighbour at the lowest speed"
    assert main(argv) == 2, "an existing comparison is not replaced without --force"
    # --resume of a finished comparison computes nothing and writes the same files
    before = {k: _without_seconds(p) for k, p in files.items() if not k.endswith(".png") and not k.startswith("report")}
    assert main([*argv, "--resume"]) == 0
    after = {k: _without_seconds(p) for k, p in _files(out).items() if k in before}
    for k in before:
        if k.endswith(".nc"):
            assert before[k].identical(after[k]), k
        elif k != "compare.json":
            assert before[k] == after[k], k


def csv_rows(path):
    import csv

    with open(path) as fh:
        yield from csv.DictReader(fh)


def _record(act, i, speed, cost, found=True, lower_here=None, here_lower=None):
    """A task record with only what the continuity check reads."""
    nb = None
    if i > 0:
        nb = {
            "speed": None,
            "lower_optimum_here": None if lower_here is None else {"cost": lower_here[0], "violation": lower_here[1]},
            "here_at_lower": None if here_lower is None else {"cost": here_lower[0], "violation": here_lower[1]},
        }
    return {"actuation": act, "index": i, "speed": speed, "cost": cost, "found": found, "neighbour": nb}


def test_speed_steps_find_jumps_missed_points_and_feasibility_changes():
    from biped_hill.compare import speed_steps
    from biped_hill.errors import ParameterError

    recs = [
        _record("a", 0, 2.0, 1.00),
        _record("a", 1, 2.5, 1.10, lower_here=(1.12, 0.0), here_lower=(1.05, 0.0)),  # +10 %: continuous
        _record("a", 2, 3.0, 0.50, lower_here=(1.2, 0.0), here_lower=(0.90, 0.0)),  # -120 %; 2.5 missed 0.90 < 1.10
        _record("a", 3, 3.5, math.nan, found=False, lower_here=(0.6, 2.0), here_lower=None),  # none found at 3.5
        _record("b", 0, 2.0, 2.0),
        _record("b", 1, 2.5, 2.2, lower_here=(2.1, 0.0), here_lower=(2.3, 1.0)),  # 2.5 missed the 2.0 optimum's 2.1
    ]
    steps = {(s.actuation, s.lower): s for s in speed_steps(list(reversed(recs)))}
    assert len(steps) == 4
    s = steps[("a", 2.0)]
    assert not s.flagged and math.isclose(s.change, 0.1) and s.describe() == "continuous"
    s = steps[("a", 2.5)]
    assert s.jump and math.isclose(s.change, (0.5 - 1.1) / 0.5) and s.missed_lower and not s.missed_upper
    assert "jump of -120 %" in s.describe() and "missed a cheaper point" in s.describe()
    s = steps[("a", 3.0)]
    assert s.feasibility_changes and not s.jump and not s.missed_upper, "an infeasible neighbour point is not cheaper"
    assert "feasible only at 3 m/s" in s.describe()
    s = steps[("b", 2.0)]
    assert s.missed_upper and not s.missed_lower and not s.jump, "an infeasible point (violation 1) is never cheaper"
    loose = {(s.actuation, s.lower): s for s in speed_steps(recs, tolerance=2.0)}
    assert not loose[("a", 2.5)].jump, "a change below the tolerance is no jump"
    with pytest.raises(ParameterError, match="tolerance"):
        speed_steps(recs, tolerance=0.0)
    from biped_hill.report.compare import continuity_summary

    said = continuity_summary(speed_steps(recs))
    assert "1 jumps of the objective by more than 25 %" in said and "2 searches that missed" in said, said
    assert "1 changes of feasibility, after the backward pass gave 0 speeds" in said, said
    assert continuity_summary(speed_steps(recs), backward=False).endswith(
        "with no backward pass (section Continuity in speed)."
    )


@pytest.mark.slow
def test_the_same_point_costs_about_the_same_at_neighbouring_speeds(robot, tmp_path):
    """Push-pull under work at 3.0 and 3.05 m/s: the lower optimum scored at the upper speed (the
    warm start) changes its cost by a few per cent at most (xd0 is solved continuously for the
    speed), and the upper search ends no higher than that point; the records' continuity says so."""
    from biped_hill.compare import speed_steps

    spec = CompareSpec(speeds=(3.0, 3.05), actuations=("push-pull",), cost="work", setting=FAST, verify=False, **BUDGET)
    done = run_compare(spec, tmp_path / "c")
    lo, hi = done[(0, "push-pull")], done[(1, "push-pull")]
    assert lo["found"] and hi["found"]
    here = hi["neighbour"]["lower_optimum_here"]
    assert here is not None and here["violation"] == 0.0, "the lower optimum is feasible at 3.05 m/s"
    assert abs(here["cost"] - lo["cost"]) < 0.05 * lo["cost"], (
        f"the same point: {lo['cost']} at 3.0, {here['cost']} at 3.05"
    )
    assert hi["cost"] <= here["cost"] * (1 + 1e-12), (
        f"the upper search {hi['cost']} above its warm start {here['cost']}"
    )
    (step,) = speed_steps([lo, hi])
    assert not step.missed_upper and not step.feasibility_changes
    assert step.jump == (abs(hi["cost"] - lo["cost"]) > 0.25 * min(lo["cost"], hi["cost"]))
    rows = record_rows(spec, done)
    assert rows[1]["change_from_lower"] == step.change and rows[0]["change_from_lower"] != rows[0]["change_from_lower"]


def test_a_checkpoint_of_another_records_format_is_not_resumed(tmp_path):
    """A comparison checkpointed before the records' format (no "format" in its manifest) would mix
    its records with today's: --resume refuses it, naming the difference."""
    from biped_hill.compare.run import MANIFEST, open_checkpoint
    from biped_hill.errors import CheckpointError

    spec = CompareSpec(speeds=(3.0,), actuations=("motors",), setting=HELD, verify=False, **BUDGET)
    open_checkpoint(tmp_path, spec, resume=False)
    assert open_checkpoint(tmp_path, spec, resume=True) == {}, "the same format resumes"
    old = json.loads((tmp_path / MANIFEST).read_text())
    del old["format"]
    (tmp_path / MANIFEST).write_text(json.dumps(old))
    with pytest.raises(CheckpointError, match="format"):
        open_checkpoint(tmp_path, spec, resume=True)


@pytest.mark.slow
def test_the_backward_pass_gives_a_speed_its_upper_neighbours_cheaper_optimum(robot, tmp_path):
    """Push-pull under work at 3.0 and 3.2 m/s. With the lower search made to have found nothing,
    the backward pass gives 3.0 m/s the 3.2 m/s optimum, planned at 3.0 m/s: the point the forward
    task scored there, re-run by run_gait to the same costs; after the pass on the real records no
    lower speed misses its upper neighbour's cheaper optimum."""
    from biped_hill.compare import speed_steps
    from biped_hill.compare.run import backward_pass
    from biped_hill.errors import ParameterError
    from biped_hill.speed import mean_speed

    a = "push-pull"
    spec = CompareSpec(
        speeds=(3.0, 3.2), actuations=(a,), cost="work", setting=FAST, verify=False, backward=False, **BUDGET
    )
    forward = run_compare(spec, tmp_path / "c")
    lo, hi = forward[(0, a)], forward[(1, a)]
    assert lo["found"] and hi["found"] and "backward" not in lo
    poor = {**forward, (0, a): {**lo, "found": False, "cost": 1e-3}}  # none found: the cost is its closest point's
    final = backward_pass(spec, poor, robot)
    got = final[(0, a)]
    assert got["found"] and got["backward"] == {"from_speed": 3.2, "forward_cost": None}
    assert got["unit"] == hi["unit"], "the upper optimum's point"
    assert got["cost"] == hi["neighbour"]["here_at_lower"]["cost"], "as the forward task scored it at 3.0 m/s"
    again = run_gait(robot=robot, **GaitInputs.from_dict(got["inputs"]).run_kwargs())
    assert again.costs.cot("work", "muscle_end") == got["cost"] and abs(mean_speed(again.plan.template) - 3.0) < 1e-9
    assert final[(1, a)]["neighbour"]["lower_optimum_here"]["cost"] == hi["cost"], "the same point at 3.2 m/s"
    again_here = Problem(robot, 3.2, a, FAST, cost="work").point(tuple(got["unit"]))
    assert again_here.feasible and again_here.cost == hi["cost"], "scored anew at 3.2 m/s: the record's cost"
    for st in speed_steps(list(backward_pass(spec, forward, robot).values())):
        assert not st.missed_lower and not st.missed_upper, st.describe()
    with pytest.raises(ParameterError, match="backward"):
        CompareSpec(backward="yes")


def test_the_cost_speed_figure_labels_each_line_and_its_legend_hides_no_point():
    from biped_hill.figures.compare import fig_cost_speed

    rows = []
    for act, model, level, costs in (
        ("motors", "joule", "joint", (27.3, 20.0, 18.0)),  # the costliest point at the lowest speed: upper left
        ("hill", "margaria", "contractile", (7.6, 6.5, 6.2)),
        ("antagonist", "margaria", "contractile", (19.5, 9.0, float("nan"))),
    ):
        for speed, c in zip((2.5, 3.0, 3.5), costs, strict=True):
            rows.append(dict(speed=speed, actuation=act, found=c == c, cost_model=model, level=level, cost_per_kg_m=c))
    fig = fig_cost_speed(rows, (3.5, 4.2), "Margaria et al. 1963")
    fig.canvas.draw()
    (legend,) = fig.legends
    labels = [t.get_text() for t in legend.get_texts()]
    for act, model in (("motors", "joule"), ("hill", "margaria")):
        assert any(label.startswith(f"{act} ({model}") for label in labels), labels
    assert any("none found" in label for label in labels), "the antagonists' missing 3.5 m/s has a key"
    box = legend.get_window_extent()
    ax = fig.axes[0]
    for line in ax.lines:
        for x, y in ax.transData.transform(np.column_stack(line.get_data())):
            assert not box.contains(x, y), f"the legend hides the point of {line.get_label()} at ({x:.0f}, {y:.0f}) px"
