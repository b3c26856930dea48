"""The parameter space: one declaration of the axes, read by the grid, the search and the CLI."""

import dataclasses
import math

import pytest

from biped_hill import space
from biped_hill.errors import ParameterError
from biped_hill.params import GaitParams, Geometry, HillParams, TemplateParams


def test_every_axis_names_a_field_of_its_dataclass_with_its_default_inside_its_bounds():
    for a in space.AXES:
        names = {f.name for f in dataclasses.fields(a.owner_class)}
        assert a.field in names, f"axis {a.name}: {a.field} is no field of {a.owner_class.__name__}"
        lo, hi = a.bounds
        assert lo <= a.default() <= hi, f"axis {a.name}: default {a.default()} outside its bounds {a.bounds}"
        assert a.display_unit == ("deg" if a.unit == "rad" else a.unit), a.name
    assert len({a.name for a in space.AXES}) == len(space.AXES), "axis names must be distinct"
    assert len({a.dim for a in space.AXES}) == len(space.AXES), "dimension names must be distinct"
    # the template's four fields are axes, not swept unless given
    template = space.axes_of("template")
    assert {a.field for a in template} == {"xd0", "zd0", "r0", "theta0"}
    assert not any(a.swept for a in template)


def test_defaults_and_units_come_from_the_dataclasses():
    assert space.axis("xd0").default() == TemplateParams().xd0
    assert space.axis("theta0").default() == TemplateParams().theta0
    assert space.axis("theta_knee").default() == GaitParams().theta_knee
    assert space.axis("k2").default() == HillParams().k2
    # an angle's help shows its default in degrees, converting back to the very radians
    theta0 = space.axis("theta0")
    shown = theta0.shown(theta0.default())
    assert math.radians(shown) == TemplateParams().theta0
    assert f"{shown:g}" in theta0.help_text() and "deg" in theta0.help_text()
    assert theta0.flag == "--theta0" and space.axis("theta_knee").flag == "--theta-knee"
    assert space.axis("l_ex").dim == "L_ex"


def test_apply_sets_each_axis_on_its_object_and_checks_it():
    gait, geo, hill = space.apply({"xd0": 4.0, "theta0": 0.3, "theta_knee": 1.0, "l_ex": 0.2, "k2": 1e5})
    assert gait.template == TemplateParams(xd0=4.0, theta0=0.3)
    assert gait.theta_knee == 1.0 and geo == Geometry(l_ex=0.2) and hill == HillParams(k2=1e5)
    # the other fields are kept
    base = GaitParams(anchor="com", clearance=0.02, template=TemplateParams(zd0=-0.4))
    gait, _, _ = space.apply({"xd0": 2.5}, base)
    assert gait == dataclasses.replace(base, template=TemplateParams(zd0=-0.4, xd0=2.5))
    assert space.apply({}) == (GaitParams(), Geometry(), HillParams())
    with pytest.raises(ParameterError, match=r"^zd0 = .*must lie in"):
        space.apply({"zd0": 0.5})
    with pytest.raises(ParameterError, match=r"^axis = 'nope': must be one of xd0, "):
        space.apply({"nope": 1.0})
    assert space.template_of({"r0": 0.8, "theta_knee": 1.0}) == TemplateParams(r0=0.8)


def test_a_bad_declaration_is_refused_in_one_line():
    with pytest.raises(ParameterError, match=r"^field = 'speed': is not a field of TemplateParams"):
        space.Axis("speed", "template", "speed", "m/s", (1.0, 2.0))
    with pytest.raises(ParameterError, match=r"^owner = 'robot'"):
        space.Axis("m", "robot", "mass", "kg", (1.0, 2.0))
    with pytest.raises(ParameterError, match=r"needs bounds lower < upper"):
        space.Axis("k2", "hill", "k2", "N/m", (0.0, 1e9), "log")


# ---------------------------------------------------------------------------- one source for every consumer
def test_the_grid_the_search_and_the_cli_read_their_axes_from_the_declaration():
    from biped_hill.cli.options import GRID_OPTIONS, HILL_OPTIONS
    from biped_hill.cli.parser import build_parser
    from biped_hill.search import PARAMETERS, SearchSpace
    from biped_hill.sweep import DIMS, UNITS, SweepGrid

    grid_fields = [f.name for f in dataclasses.fields(SweepGrid)]
    assert set(space.names()) <= set(grid_fields), "every axis is a SweepGrid field"
    assert DIMS == tuple(a.dim for a in space.AXES if a.swept), "the default dimensions are the swept axes"
    assert UNITS == {a.dim: a.display_unit for a in space.AXES}
    assert [o[0] for o in GRID_OPTIONS] == [a.flag for a in space.AXES]
    assert [o[0] for o in HILL_OPTIONS] == [a.flag for a in space.axes_of("hill")]
    assert set(space.names()) <= set(PARAMETERS)
    every = SearchSpace(free=space.names()).variables()
    assert {v.parameter for v in every} == set(space.names())
    for v in every:  # bounds and scale as declared
        a = space.axis(v.parameter)
        lo, hi = a.bounds
        assert (v.transform == "log10") == (a.scale == "log"), v.name
        if a.owner == "template":
            assert v.bounds == (lo, hi), v.name
    for command in ("gait", "verify", "replay", "optimize", "sweep", "reproduce"):
        sub = build_parser()._subparsers._group_actions[0].choices[command]
        flags = {s for action in sub._actions for s in action.option_strings}
        missing = [a.flag for a in space.AXES if a.flag not in flags]
        assert not missing, f"{command} has no option for the axes {missing}"


NEW_AXIS = """
import dataclasses, json, sys
import biped_hill.space as space
# a new swept axis: gravity, declared once (the template's field g)
space.AXES = space.AXES + (space.Axis("g", "template", "g", "m/s^2", (9.0, 10.0), help="gravity"),)
from biped_hill.cli.options import _gait_inputs, _grid_from
from biped_hill.cli.parser import build_parser
from biped_hill.params import Sampling
from biped_hill.search import SearchSpace
from biped_hill.sweep import SweepGrid, run_sweep
out = {}
out["grid_field"] = "g" in [f.name for f in dataclasses.fields(SweepGrid)]
grid = SweepGrid(g=(9.81, 9.7), theta_knee=(1.4,), l_ex=(0.15,), theta_ex_knee=(3.0,), theta_ex_hip=(2.7,))
out["dims"] = list(grid.dims)
out["variables"] = [v.name for v in SearchSpace(free=("g",)).variables()]
parser = build_parser()
out["gait_g"] = _gait_inputs(parser.parse_args(["gait", "--g", "9.7"]))["gait"].template.g
out["sweep_g"] = list(_grid_from(parser.parse_args(["sweep", "--g", "9.5:9.8:2", "--out", "x"]))[0].g)
ds = run_sweep(grid, Sampling(samples=24), jobs=1).dataset
out["dataset_g"] = ds["g"].values.tolist()
out["units"] = ds["g"].attrs["units"]
out["error"] = sorted(set(ds["error"].values.ravel().tolist()))
print(json.dumps(out))
"""


def test_a_new_axis_declared_once_reaches_the_grid_the_dataset_the_search_and_the_cli():
    # in a process of its own: the declaration is read when the consumers are imported
    import json
    import subprocess
    import sys

    run = subprocess.run([sys.executable, "-c", NEW_AXIS], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    out = json.loads(run.stdout.splitlines()[-1])
    assert out["grid_field"], "SweepGrid has no field for the new axis"
    assert out["dims"][0] == "g" and "theta_knee" in out["dims"], out["dims"]
    assert out["variables"] == ["k1", "log10_k2", "g"]
    assert out["gait_g"] == 9.7 and out["sweep_g"] == [9.5, 9.8]
    assert out["dataset_g"] == [9.81, 9.7] and out["units"] == "m/s^2"
    assert out["error"] == [""], "every gait of the new axis was computed"


# ---------------------------------------------------------------------------- the CLI's template options
def test_the_template_options_parse_with_the_dataclass_defaults_on_every_command():
    from biped_hill.cli.options import _gait_inputs, _grid_from
    from biped_hill.cli.parser import build_parser
    from biped_hill.sweep import SweepGrid

    parser = build_parser()
    for command in ("gait", "verify", "replay", "optimize"):
        args = parser.parse_args([command])
        assert math.radians(args.theta0) == TemplateParams().theta0, command
        assert (args.xd0, args.zd0, args.r0) == (TemplateParams().xd0, TemplateParams().zd0, TemplateParams().r0)
        assert _gait_inputs(args)["gait"] == GaitParams(), command
        given = _gait_inputs(parser.parse_args([command, "--xd0", "4", "--theta0", "18", "--r0", "0.8"]))["gait"]
        assert given.template == TemplateParams(xd0=4.0, theta0=math.radians(18.0), r0=0.8), command
    for command in ("sweep", "reproduce"):
        args = parser.parse_args([command, "--out", "x"])
        assert (args.xd0, args.zd0, args.r0, args.theta0) == (None,) * 4, "a template axis is swept only when given"
        assert _grid_from(args)[0] == SweepGrid()
        grid, _ = _grid_from(parser.parse_args([command, "--xd0", "2:5:4", "--theta0", "18", "21", "--out", "x"]))
        assert grid.xd0 == (2.0, 3.0, 4.0, 5.0) and grid.theta0 == (math.radians(18.0), math.radians(21.0))
        assert grid.dims[:3] == ("xd0", "theta0", "theta_knee") and grid.to_dict()["theta0"] == (18.0, 21.0)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["gait", "--xd0", "-1"], "biped-hill: error: xd0 = -1 m/s: must lie in [0.01, 100] m/s\n"),
        (["gait", "--zd0", "0.5"], "biped-hill: error: zd0 = 0.5 m/s: must lie in [-100, -0.001] m/s\n"),
        (["verify", "--theta0", "nan"], "biped-hill: error: theta0 = nan deg: must be finite\n"),
        (["sweep", "--r0", "0.8", "-1", "--out", "OUT"], "biped-hill: error: r0 = -1 m: must lie in (0, inf) m\n"),
        (
            ["sweep", "--theta0", "95", "--out", "OUT"],
            "biped-hill: error: theta0 = 95 deg (1.65806 rad): must lie in (0, 90) deg\n",
        ),
        (["optimize", "--free", "speed"], None),
    ],
)
def test_a_bad_template_value_is_one_line_naming_it(argv, message, capsys, tmp_path):
    from biped_hill.cli import main

    argv = [str(tmp_path / "out") if a == "OUT" else a for a in argv]
    if message is None:  # a usage error: argparse exits 2
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        assert exit_.value.code == 2
    else:
        assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    if message is not None:
        assert err == message
    else:
        assert "speed" in err and "invalid choice" in err
    assert not (tmp_path / "out").exists(), "nothing is created for a bad value"


# ---------------------------------------------------------------------------- a sweep over a template axis
def test_a_sweep_over_a_template_axis_end_to_end(tmp_path):
    import numpy as np

    from biped_hill.gait import run_gait
    from biped_hill.params import Sampling
    from biped_hill.sweep import (
        read_csv,
        read_manifest,
        resume_sweep,
        run_sweep,
        write_csv,
        write_netcdf,
    )
    from biped_hill.sweep.grid import SweepGrid

    # xd0 = 1 m/s cannot be planned (the hip path reaches the ground): recorded per gait
    grid = SweepGrid.from_degrees(
        xd0=(1.0, 2.0, 4.0), theta_knee=(66.0, 84.0), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0, 165.0)
    )
    sampling = Sampling(samples=40)
    folder = tmp_path / "partial"
    first = run_sweep(grid, sampling, checkpoint=folder, jobs=1)
    ds = first.dataset
    assert ds["F_max"].dims[:2] == ("xd0", "theta_knee") and ds["xd0"].values.tolist() == [1.0, 2.0, 4.0]
    assert ds["xd0"].attrs["units"] == "m/s"
    assert ds["COT_PMB"].dims == ("xd0", "theta_knee"), "the plan's variables carry the template axes"
    errors = ds["error"].transpose("xd0", ...).values.reshape(3, -1)
    assert all(e.startswith("template: the hip path reaches the ground") for e in errors[0]), errors[0]
    assert (errors[1:] == "").all(), "the sweep went on past the unplannable template point"
    assert first.n_failed == errors[0].size and first.n_gaits == grid.size == 12
    # one template per template point: each gait is the gait of its own template
    pmb = ds["COT_PMB"].sel(theta_knee=84.0).values
    assert len(set(pmb[1:].tolist())) == 2, f"COT_PMB does not change with xd0: {pmb}"
    for xd0 in (2.0, 4.0):
        point = dict(xd0=xd0, theta_knee=84.0, theta_ex_hip=165.0)
        gait, geometry, hill = space.apply(
            {"xd0": xd0, "theta_knee": math.radians(84.0), "l_ex": 0.15, "theta_ex_knee": math.radians(175.0)},
            geometry=Geometry(theta_ex_hip=math.radians(165.0)),
        )
        s = run_gait(gait, geometry, hill, sampling).summary
        row = ds.sel(**point).squeeze()
        assert float(row["COT_Fh"]) == pytest.approx(s.cot_fh, rel=1e-12, abs=1e-15), f"COT_Fh at xd0 = {xd0}"
        assert float(row["COT_PMB"]) == pytest.approx(s.cot_pmb, rel=1e-12), f"COT_PMB at xd0 = {xd0}"
    # the optimum carries its template: run_gait(*optimum.params()) reproduces its row
    o = first.optimum
    assert o.template_axes == ("xd0",) and o.template == TemplateParams(xd0=o.template_point["xd0"])
    assert o.to_dict()["template_point"] == o.template_point
    again = run_gait(*o.params(), sampling=sampling).summary
    assert again.cot_fh == pytest.approx(o.cot_fh, rel=1e-12) and again.f_max == pytest.approx(o.f_max, rel=1e-12)
    # the files: a dimension with its coordinates, a CSV column first
    write_netcdf(ds, tmp_path / "a.nc")
    write_csv(ds, tmp_path / "a.csv")
    table = read_csv(tmp_path / "a.csv")
    assert list(table.columns[:2]) == ["xd0", "theta_knee"] and len(table) == grid.size
    assert sorted(set(table["xd0"])) == [1.0, 2.0, 4.0]
    # the manifest records the template axis; a resume recomputes the missing tasks to identical files
    assert read_manifest(folder)["grid"]["xd0"] == [1.0, 2.0, 4.0]
    tasks = sorted(folder.glob("task-*.npz"))
    assert len(tasks) == 6, "one task per plan point (3 templates x 2 theta_knee)"
    for t in tasks[::2]:
        t.unlink()
    resumed = resume_sweep(folder, jobs=1)
    write_netcdf(resumed.dataset, tmp_path / "b.nc")
    write_csv(resumed.dataset, tmp_path / "b.csv")
    for name in ("nc", "csv", "json"):
        assert (tmp_path / f"a.{name}").read_bytes() == (tmp_path / f"b.{name}").read_bytes(), f"resumed {name} differs"
    assert resumed.optimum == o and np.isnan(resumed.dataset["COT_Fh"].sel(xd0=1.0).values).all()


def test_a_sweep_without_template_axes_records_what_it_did_before():
    from biped_hill.params import Sampling
    from biped_hill.sweep import SweepGrid
    from biped_hill.sweep.checkpoint import _manifest

    grid = _manifest(SweepGrid(), Sampling(), TemplateParams(), None, 4096, "hip")["grid"]
    fields = ("theta_knee", "l_ex", "theta_ex_knee", "theta_ex_hip", "k1", "k2", "c1", "x_a0")
    assert set(grid) == {*fields, "hill_convention", "arrangement", "sharing", "given_degrees"}
    assert "xd0" not in SweepGrid().to_dict() and SweepGrid().dims == (
        "theta_knee",
        "L_ex",
        "theta_ex_knee",
        "theta_ex_hip",
        "k1",
        "k2",
        "c1",
        "x_a0",
    )


# ---------------------------------------------------------------------------- the template in the optimizer
def test_the_evaluator_solves_each_template_once_and_scores_an_unplannable_one_as_infeasible(robot, monkeypatch):
    import numpy as np

    from biped_hill import evaluator
    from biped_hill.optimize import MuscleEvaluator, SearchSpace, decode, encode, objective_values, table1_batch
    from biped_hill.params import Sampling

    solved = []
    solve = evaluator.solve_template
    monkeypatch.setattr(evaluator, "solve_template", lambda t, *a: solved.append(t) or solve(t, *a))
    ev = MuscleEvaluator(robot, GaitParams(), Geometry(), Sampling(samples=40))
    search = SearchSpace(free=("xd0",), bounds={"xd0": (1.0, 4.0)})
    variables = search.variables()
    assert [v.name for v in variables] == ["k1", "log10_k2", "xd0"] and variables[2].bounds == (1.0, 4.0)
    x = np.array([[1e3] * 4, [np.log10(3e4)] * 4, [3.0, 2.5, 3.0, 1.0]])
    candidates = decode(variables, HillParams(), x, 4, None, TemplateParams())
    assert [t.xd0 for t in candidates.template] == [3.0, 2.5, 3.0, 1.0]
    assert encode(variables, candidates) == pytest.approx(x, rel=1e-15)
    scores = ev.evaluate_candidates(candidates)
    assert solved == [TemplateParams(), TemplateParams(xd0=2.5), TemplateParams(xd0=1.0)], "one solve per template"
    knee = GaitParams().theta_knee
    assert set(ev._plans) == {(TemplateParams(), knee), (TemplateParams(xd0=2.5), knee)}, "plans keyed by both"
    own = ev.evaluate(table1_batch(HillParams()))
    other = ev.evaluate(table1_batch(HillParams()), template=TemplateParams(xd0=2.5))
    assert scores.cot_fh[[0, 2]] == pytest.approx([own.cot_fh[0]] * 2, rel=1e-12)
    assert scores.cot_fh[1] == pytest.approx(other.cot_fh[0], rel=1e-12) and other.cot_fh[0] != own.cot_fh[0]
    assert np.isnan(scores.cot_fh[3]), "the unplannable template (xd0 = 1 m/s) scores NaN"
    assert objective_values(search, scores)[3] == 1e6
    with pytest.raises(ParameterError, match=r"^xd0 = -1 m/s: must lie in"):
        SearchSpace(free=("xd0",), bounds={"xd0": (-1.0, 3.0)})


def test_an_optimum_over_the_template_is_the_gait_run_gait_gives(robot):
    from biped_hill.gait import run_gait
    from biped_hill.optimize import SearchSpace, optimize_muscles
    from biped_hill.params import Sampling

    sampling = Sampling(samples=40)
    search = SearchSpace(free_template=True)
    opt = optimize_muscles(robot=robot, space=search, sampling=sampling, maxiter=2, popsize=3)
    assert list(opt.variables)[2:] == ["xd0", "zd0", "r0", "theta0"]
    assert opt.template != TemplateParams() and opt.template.xd0 == opt.variables["xd0"]
    out = opt.to_dict()
    assert out["xd0"] == opt.template.xd0 and math.radians(out["theta0_deg"]) == opt.template.theta0
    assert "xd0" not in optimize_muscles(robot=robot, sampling=sampling, maxiter=1, popsize=2).to_dict()
    gait = dataclasses.replace(GaitParams(), template=opt.template)
    s = run_gait(gait, opt.geometry, opt.gait_hill, sampling).summary
    assert s.cot_fh == pytest.approx(opt.cot_fh, rel=1e-9)


def test_a_template_sweep_resumes_from_the_cli_and_refuses_another_template(tmp_path, capsys):
    from biped_hill.cli import main
    from biped_hill.params import Sampling
    from biped_hill.sweep import PARTIAL, SweepGrid, read_csv, run_sweep

    out = tmp_path / "out"
    grid = SweepGrid.from_degrees(
        xd0=(2.0, 3.0), theta_knee=(84.0,), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0,)
    )
    run_sweep(grid, Sampling(samples=40), checkpoint=out / PARTIAL, jobs=1)  # as if interrupted before the files
    (sorted((out / PARTIAL).glob("task-*.npz"))[0]).unlink()
    assert main(["sweep", "--resume", str(out), "--xd0", "2", "-q"]) == 2
    assert "--xd0 2 differs from the resumed sweep's 2 3" in capsys.readouterr().err
    assert main(["sweep", "--resume", str(out), "-q"]) == 0
    assert "xd0 " in capsys.readouterr().out, "the optimum's template point is printed"
    assert read_csv(out / "sweep.csv")["xd0"].tolist() == [2.0, 3.0]


@pytest.mark.slow
def test_reproduce_over_a_template_axis_studies_the_optimum_template_point(tmp_path):
    from biped_hill.params import Sampling
    from biped_hill.reproduce import reproduce
    from biped_hill.sweep import SweepGrid, read_netcdf

    grid = SweepGrid.from_degrees(
        xd0=(2.5, 3.5), theta_knee=(66.0, 84.0), l_ex=(0.2,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0,)
    )
    rep = reproduce(tmp_path, grid=grid, sampling=Sampling(samples=40), jobs=1, figure_workers=0)
    assert read_netcdf(tmp_path / "sweep.nc")["xd0"].values.tolist() == [2.5, 3.5], "the files hold every point"
    o = rep.sweep.optimum
    assert "xd0" not in rep.sweep.dataset.dims and float(rep.sweep.dataset["xd0"]) == o.template_point["xd0"]
    assert rep.optimum_result.gait.template == o.template and (tmp_path / "report.html").is_file()
