"""The sweep: equal to per-gait results, geometry invariance, files round-trip, optimum."""

import json
import math

import numpy as np
import pytest

from biped_hill.errors import BipedHillError, ParameterError
from biped_hill.gait import run_gait
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling
from biped_hill.sweep import (
    DIMS,
    RESIDUALS,
    SweepGrid,
    csv_metadata,
    find_optimum,
    read_csv,
    read_netcdf,
    run_sweep,
    tidy_table,
    write_csv,
    write_netcdf,
)

SMALL = SweepGrid.from_degrees(
    theta_knee=(48.0, 84.0), l_ex=(0.1, 0.2), theta_ex_knee=(165.0, 175.0), theta_ex_hip=(155.0, 175.0), k2=(3e4, 1e5)
)
SAMPLING = Sampling(samples=200)


@pytest.fixture(scope="module")
def small(robot):
    return run_sweep(SMALL, SAMPLING, jobs=1)


@pytest.fixture(scope="module")
def paper_sweep():
    return run_sweep(SweepGrid(), Sampling(samples=200), jobs=2)


def test_small_sweep_equals_per_gait_results(robot, small):
    ds, deg = small.dataset, SMALL.to_dict()  # the grid's labels, in degrees, through from_degrees
    for tk in deg["theta_knee"]:
        for l_ex in SMALL.l_ex:
            for th_k in deg["theta_ex_knee"]:
                for th_h in deg["theta_ex_hip"]:
                    for k2 in SMALL.k2:
                        r = run_gait(
                            GaitParams.from_degrees(tk),
                            Geometry.from_degrees(l_ex, th_k, th_h),
                            HillParams(k2=k2),
                            SAMPLING,
                            robot=robot,
                        ).summary
                        point = dict(theta_knee=tk, L_ex=l_ex, theta_ex_knee=th_k, theta_ex_hip=th_h, k2=k2)
                        sel = ds.sel(point).isel(k1=0, c1=0, x_a0=0)
                        where = f"at {point}"
                        assert float(sel.COT_F) == pytest.approx(r.cot_f, rel=1e-12), where
                        assert float(sel.COT_Fh) == pytest.approx(r.cot_fh, rel=1e-12), where
                        assert float(sel.F_max) == pytest.approx(r.f_max, rel=1e-12), where
                        assert bool(sel.feasible) == r.feasible, where
                        assert np.allclose(sel.peak_Fh.values, r.peak_fh, rtol=1e-12), where
                        assert float(ds.sel(theta_knee=tk).min_swing_toe_height) == r.min_swing_toe_height
                        assert float(ds.sel(theta_knee=tk).COT_joint) == pytest.approx(r.cot_joint, rel=1e-12)


def test_cot_f_is_invariant_across_geometry_and_muscles(paper_sweep):
    cot = paper_sweep.dataset.COT_F
    for tk in cot.theta_knee.values:
        v = cot.sel(theta_knee=tk).values
        assert np.ptp(v) <= 1e-9 * np.abs(v).max(), f"COT_F spread at theta_knee {tk}"
    # while F_max does change with the geometry
    assert float(paper_sweep.dataset.F_max.sel(theta_knee=84.0).std()) > 10.0


def test_the_paper_grid_is_108_gaits_from_4_plans(paper_sweep):
    ds = paper_sweep.dataset
    assert paper_sweep.n_gaits == 108 and ds.F_max.size == 108
    assert paper_sweep.n_failed == 0
    assert 0 < paper_sweep.n_feasible < 108  # some geometries put a moment arm through zero
    for name in RESIDUALS:
        assert ds[name].dims == ("theta_knee",)
    assert ds.attrs["biped_hill_version"]
    assert json.loads(ds.attrs["grid"])["theta_knee"] == [30.0, 48.0, 66.0, 84.0]


def test_optimum_is_the_smallest_feasible_cot_fh(paper_sweep):
    ds = paper_sweep.dataset
    opt = paper_sweep.optimum
    feasible = ds.COT_Fh.where(ds.feasible)
    assert opt.cot_fh == pytest.approx(float(feasible.min()))
    tk, l_ex, knee, hip = opt.point
    assert bool(ds.feasible.sel(theta_knee=tk, L_ex=l_ex, theta_ex_knee=knee, theta_ex_hip=hip).item())
    assert opt.params()[:2] == (GaitParams.from_degrees(tk), Geometry.from_degrees(l_ex, knee, hip))
    assert find_optimum(ds) == opt


def test_netcdf_and_csv_round_trip(tmp_path, small):
    ds = small.dataset
    nc = write_netcdf(ds, tmp_path / "s.nc")
    assert read_netcdf(nc).identical(ds)
    csv = write_csv(ds, tmp_path / "s.csv")
    table = read_csv(csv)
    expected = tidy_table(ds)
    assert list(table.columns[:8]) == [
        "theta_knee",
        "L_ex",
        "theta_ex_knee",
        "theta_ex_hip",
        "F_max",
        "COT_F",
        "COT_Fh",
        "feasible",
    ]
    assert len(table) == SMALL.size
    for col in expected.columns:
        a, b = table[col].to_numpy(), expected[col].to_numpy()
        if a.dtype.kind in "fi":
            np.testing.assert_array_equal(a, b.astype(float), err_msg=col)
        else:
            assert [str(x) for x in a] == [str(x) for x in b], col
    meta = csv_metadata(csv)
    assert meta["biped_hill_version"] and meta["grid"]["k2"] == [3e4, 1e5]
    assert meta == json.loads((tmp_path / "s.json").read_text())
    assert json.loads(ds.attrs["grid"]) == meta["grid"] and ds.attrs["anchor"] == meta["anchor"]
    assert not list(tmp_path.glob(".*tmp*")), "temporary files left behind"


def test_the_files_hold_what_readers_without_xarray_or_pandas_see(tmp_path, small):
    """The NetCDF through scipy's reader and the CSV through the csv module: the grid in degrees,
    one row per grid point in C order, each value the Dataset's at that point, exactly."""
    import csv
    import itertools

    from scipy.io import netcdf_file

    ds = small.dataset
    nc, table = write_netcdf(ds, tmp_path / "s.nc"), write_csv(ds, tmp_path / "s.csv")
    with netcdf_file(nc, mmap=False) as f:
        coords = {d: f.variables[d][:].tolist() for d in DIMS}
        values = {v: f.variables[v][:].copy() for v in ("COT_Fh", "F_max", "peak_tension", "min_grf_z")}
        assert f.variables["theta_knee"].units == b"deg"
    assert coords == {d: list(v) for d, v in SMALL.coords().items()}  # the user's degrees, unrounded
    for name, array in values.items():
        np.testing.assert_array_equal(array, ds[name].values, err_msg=name)
    with open(table, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    points = list(itertools.product(*(range(len(v)) for v in coords.values())))
    assert len(rows) == len(points) == SMALL.size
    for row, idx in zip(rows, points, strict=True):
        assert [float(row[d]) for d in DIMS] == [coords[d][i] for d, i in zip(DIMS, idx, strict=True)]
        for name in ("COT_Fh", "F_max"):
            np.testing.assert_equal(float(row[name]), values[name][idx])
        np.testing.assert_equal([float(row[f"peak_tension_{m}"]) for m in (1, 2, 3, 4)], values["peak_tension"][idx])
        assert float(row["min_grf_z"]) == values["min_grf_z"][idx[0]]
        assert row["feasible"] == str(bool(ds.feasible.values[idx]))


def test_plain_pandas_read_csv_reads_the_table(tmp_path, small):
    """pandas.read_csv with default arguments: one header, every row, exact floats, real booleans."""
    import pandas as pd

    csv = write_csv(small.dataset, tmp_path / "sweep.csv")
    expected = tidy_table(small.dataset)
    table = pd.read_csv(csv)
    assert table.shape == expected.shape
    assert list(table.columns) == list(expected.columns)
    assert table["feasible"].dtype == bool
    assert table["feasible"].tolist() == expected["feasible"].tolist()
    for col in expected.columns:
        if expected[col].dtype.kind == "f":
            np.testing.assert_array_equal(table[col].to_numpy(), expected[col].to_numpy(), err_msg=col)
    text = csv.read_text()
    assert not text.startswith("#")
    first_row = text.splitlines()[1].split(",")
    assert first_row[1] == "0.1", f"L_ex written as {first_row[1]} (not its shortest round-trip form)"


def test_parallel_sweep_equals_serial(small):
    par = run_sweep(SMALL, SAMPLING, jobs=2)
    assert par.dataset.identical(small.dataset)


def test_dims_in_paper_units(small):
    assert tuple(small.dataset.F_max.dims) == DIMS
    assert small.dataset.theta_knee.attrs["units"] == "deg" and small.dataset.L_ex.attrs["units"] == "m"


def test_bad_grids_are_parameter_errors():
    with pytest.raises(ParameterError, match="theta_knee"):
        SweepGrid.from_degrees(theta_knee=(30.0, 190.0))
    with pytest.raises(ParameterError, match="l_ex"):
        SweepGrid(l_ex=(-0.1,))
    with pytest.raises(ParameterError, match="k2"):
        SweepGrid(k2=(0.0,))
    with pytest.raises(ParameterError, match="distinct"):
        SweepGrid(l_ex=(0.1, 0.1))
    with pytest.raises(ParameterError, match="jobs"):
        run_sweep(SMALL, jobs=0)


def test_a_plan_that_cannot_be_made_is_recorded_not_raised(monkeypatch):
    """A unit whose planning raises is recorded with its message; the other units go on."""
    import biped_hill.sweep.tasks as sw

    real = sw.plan_gait

    def failing(gait=None, sampling=None, *, robot=None, template=None):
        if math.isclose(math.degrees(gait.theta_knee), 48.0):
            raise BipedHillError("planted failure for theta_knee 48")
        return real(gait, sampling, robot=robot, template=template)

    monkeypatch.setattr(sw, "plan_gait", failing)
    monkeypatch.setattr(sw, "CACHE", sw.WorkerCache())  # no plan cached from an earlier sweep
    r = run_sweep(SMALL, SAMPLING, jobs=1)
    assert r.n_failed == SMALL.size // 2
    assert (r.dataset.error.sel(theta_knee=48.0) == "planted failure for theta_knee 48").all()
    assert (r.dataset.error.sel(theta_knee=84.0) == "").all()
    assert np.isfinite(r.dataset.COT_Fh.sel(theta_knee=84.0)).all()
    assert r.optimum is not None and r.optimum.point[0] == 84.0 and r.optimum.theta_knee == math.radians(84.0)


def test_dask_local_cluster_gives_the_same_results(small):
    pytest.importorskip("distributed")
    r = run_sweep(SMALL, SAMPLING, jobs=2, scheduler="local")
    assert r.dataset.identical(small.dataset)
    assert r.n_gaits == small.n_gaits and r.optimum == small.optimum


def test_unreachable_dask_scheduler_is_a_clear_error(monkeypatch):
    pytest.importorskip("distributed")
    import biped_hill.sweep.engine as engine

    monkeypatch.setattr(engine, "DASK_CONNECT_TIMEOUT", "2s")
    with pytest.raises(BipedHillError, match="scheduler = 'tcp://127.0.0.1:1'"):
        run_sweep(SMALL, SAMPLING, scheduler="tcp://127.0.0.1:1")


def test_the_sweep_solves_its_template_once(monkeypatch):
    import biped_hill.plan as plan_module
    import biped_hill.sweep.run as run
    import biped_hill.sweep.tasks as tasks

    calls = []
    real = run.solve_template
    monkeypatch.setattr(run, "solve_template", lambda *a, **k: calls.append("sweep") or real(*a, **k))
    monkeypatch.setattr(plan_module, "solve_template", lambda *a, **k: calls.append("plan") or real(*a, **k))
    monkeypatch.setattr(tasks, "CACHE", tasks.WorkerCache())
    run_sweep(SweepGrid.from_degrees(theta_knee=(30.0, 48.0, 66.0)), SAMPLING, jobs=1)
    assert calls == ["sweep"]


def test_optimum_params_keep_the_sweeps_anchor_and_template():
    """run_gait(*optimum.params()) after a COM-anchored sweep with its own template is the sweep's gait."""
    import dataclasses

    from biped_hill.gait import run_gait
    from biped_hill.params import TemplateParams

    template = dataclasses.replace(TemplateParams(), xd0=TemplateParams().xd0 * 1.02)
    grid = SweepGrid.from_degrees(theta_knee=(84.0,), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0,))
    sweep = run_sweep(grid, SAMPLING, template=template, jobs=1, anchor="com", clearance=0.02)
    gait, geometry, hill = sweep.optimum.params()
    assert gait.anchor == "com" and gait.template == template and gait.clearance == 0.02
    again = run_gait(gait, geometry, hill, SAMPLING)
    assert again.summary.cot_fh == pytest.approx(sweep.optimum.cot_fh, rel=1e-12)


def test_a_sweep_of_the_physical_body_plans_the_free_torso_and_scores_each_gait_as_run_gait(tmp_path):
    """The physical body (r0 the hip's, the torso's pitch free), upright enough for the strict
    rules: every gait of the sweep equals run_gait's, some are feasible by the strict rules, the
    optimum's params() are that body, and a resumed checkpoint keeps it."""
    import dataclasses

    from biped_hill.params import PHYSICAL_BODY, FeasibilityRules, TemplateParams

    template = dataclasses.replace(TemplateParams(), r0=0.96, theta0=0.3)
    grid = SweepGrid.from_degrees(
        theta_knee=(30.0, 66.0), l_ex=(0.15,), theta_ex_knee=(165.0, 175.0), theta_ex_hip=(155.0,), k2=(1e6,)
    )
    rules = FeasibilityRules(strict=True)
    kw = dict(template=template, anchor="com", clearance=0.02, rules=rules, **PHYSICAL_BODY)
    sweep = run_sweep(grid, SAMPLING, jobs=1, checkpoint=tmp_path / "part", **kw)
    ds = sweep.dataset
    assert json.loads(ds.attrs["body"]) == PHYSICAL_BODY
    assert sweep.n_feasible > 0, "the strict rules accept a gait of the upright physical body"
    for tk in (30.0, 66.0):
        for knee in (165.0, 175.0):
            gait = GaitParams.from_degrees(tk, template=template, anchor="com", clearance=0.02, **PHYSICAL_BODY)
            hill = HillParams(k2=1e6)
            r = run_gait(gait, Geometry.from_degrees(0.15, knee, 155.0), hill, SAMPLING, rules=rules)
            row = ds.sel(theta_knee=tk, L_ex=0.15, theta_ex_knee=knee, theta_ex_hip=155.0, k2=1e6).squeeze()
            assert r.plan.pitch is not None, "the free torso's pitch is planned"
            for name, value in (("COT_F", r.summary.cot_f), ("COT_Fh", r.summary.cot_fh)):
                assert float(row[name]) == pytest.approx(value, rel=1e-12), f"{name} at {tk} deg, knee {knee} deg"
            assert bool(row["feasible"]) == r.summary.feasible, f"feasible at {tk} deg, knee {knee} deg"
    gait, geometry, hill = sweep.optimum.params()
    assert (gait.leg_reference, gait.torso) == (PHYSICAL_BODY["leg_reference"], PHYSICAL_BODY["torso"])
    assert run_gait(gait, geometry, hill, SAMPLING, rules=rules).summary.cot_fh == pytest.approx(
        sweep.optimum.cot_fh, rel=1e-12
    )
    assert sweep.optimum.to_dict()["torso"] == "free"
    from biped_hill.sweep import resume_sweep
    from biped_hill.sweep.checkpoint import sweep_from_manifest

    recorded = sweep_from_manifest(tmp_path / "part")
    assert (recorded["leg_reference"], recorded["torso"]) == ("hip", "free"), "the checkpoint keeps the body"
    tasks = sorted((tmp_path / "part").rglob("task-*"))
    assert len(tasks) == 2
    tasks[-1].unlink()  # one task lost: the resumed sweep plans it again, with the recorded body
    resumed = resume_sweep(tmp_path / "part", jobs=1)
    assert json.loads(resumed.dataset.attrs["body"]) == PHYSICAL_BODY
    np.testing.assert_array_equal(resumed.dataset["COT_Fh"].values, ds["COT_Fh"].values, "COT_Fh after a resume")
    held = run_sweep(grid, SAMPLING, jobs=1, template=template, anchor="com", clearance=0.02, rules=rules)
    assert "body" not in held.dataset.attrs, "the paper's body adds no attribute"
    assert held.n_feasible == 0 and held.optimum is None, "a held torso needs an external torque: strict refuses it"


def test_importing_the_sweep_package_loads_neither_pinocchio_nor_scipy_nor_xarray():
    """The grid, the tables and the readers are importable without the gait pipeline; running
    a sweep imports what it needs when it needs it."""
    import subprocess
    import sys

    heavy = "('pinocchio', 'scipy', 'xarray', 'pandas', 'biped_hill.gait', 'concurrent.futures')"
    code = (
        "import sys; from biped_hill.sweep import SweepGrid, read_netcdf, find_optimum, DIMS; "
        f"print(sorted(m for m in {heavy} if m in sys.modules))"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == "[]", proc.stdout + proc.stderr


def test_scores_of_shuffled_geometries_with_shared_muscle_placements_equal_each_gait(robot):
    # score_geometries scores each distinct (L_ex, angle) pair of a muscle once and gathers the
    # rows back: every geometry, in any order and any chunking, must get its own gait's numbers
    from biped_hill.gait import muscle_layer, plan_gait, score_geometries
    from biped_hill.muscle import GeometryBatch

    rng = np.random.default_rng(5)
    l_ex = rng.choice([0.1, 0.15, 0.2], 14)
    knee = np.radians(rng.choice([150.0, 160.0, 175.0], 14))
    hip = np.radians(rng.choice([145.0, 155.0, 170.0], 14))
    sampling = Sampling(samples=40)
    planned = plan_gait(robot=robot, gait=GaitParams(), sampling=sampling)
    scores = score_geometries(robot, planned, GeometryBatch(l_ex, knee, hip), chunk=3)
    for g in range(14):
        s = muscle_layer(
            robot=robot, planned=planned, geometry=Geometry(l_ex[g], knee[g], hip[g]), sampling=sampling
        ).summary
        got = (scores.cot_f[g], scores.cot_fh[g], scores.f_max[g], tuple(scores.peak_fh[g]), scores.feasible[g])
        want = (s.cot_f, s.cot_fh, s.f_max, tuple(s.peak_fh), s.feasible)
        assert got == want, f"geometry {g} (L_ex {l_ex[g]}, {np.degrees(knee[g]):.0f}, {np.degrees(hip[g]):.0f})"


def test_the_sweep_command_runs_the_physical_body_and_gait_params_reruns_its_optimum(tmp_path, capsys):
    """sweep --physical plans the upright posture and the free torso; gait --params of its --json
    optimum (with the same rules) gives the optimum's COT_Fh; a free torso with the hip anchor is
    refused in one line."""
    from biped_hill.cli import main

    grid = ["--theta-knee", "30", "--l-ex", "0.15", "--theta-ex-knee", "175", "--theta-ex-hip", "155", "--k2", "1e6"]
    argv = ["sweep", "--physical", "--r0", "0.96", "--theta0", "17.19", *grid, "--samples", "100", "--json"]
    assert main([*argv, "--out", str(tmp_path / "s")]) == 0
    out = json.loads(capsys.readouterr().out)
    opt = out["optimum"]
    assert opt is not None and (opt["leg_reference"], opt["torso"]) == ("hip", "free"), opt
    path = tmp_path / "optimum.json"
    path.write_text(json.dumps(out))
    assert main(["gait", "--params", str(path), "--physical", "--samples", "100", "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["cot_fh"] == pytest.approx(opt["cot_fh"], rel=1e-12) and again["feasible"]
    assert again["torso_mode"] == "free"
    assert main(["sweep", "--torso", "free", *grid, "--out", str(tmp_path / "bad")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "torso" in err[0], err


@pytest.mark.parametrize("body", ["paper", "physical"])
def test_a_sweep_at_a_speed_runs_every_plan_point_and_its_optimum_at_that_speed(body):
    """At a running speed each plan point solves its own xd0 (a template axis moves it, and so does
    theta_knee for the physical body, whose template starts from the stance configuration): every
    point's recorded touchdown_xd0 gives the speed, and the optimum's params() re-run it."""
    import dataclasses

    from biped_hill.params import PHYSICAL_BODY, TemplateParams
    from biped_hill.speed import mean_speed

    s = Sampling(samples=60)
    if body == "paper":
        kw, template, axes = {}, TemplateParams(), {"r0": (0.8, 0.84)}
    else:
        kw = dict(anchor="com", clearance=0.02, **PHYSICAL_BODY)
        template, axes = dataclasses.replace(TemplateParams(), r0=0.96, theta0=0.3), {}
    grid = SweepGrid.from_degrees(
        theta_knee=(48.0, 84.0), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0,), **axes
    )
    sweep = run_sweep(grid, s, template=template, jobs=1, speed=3.0, **kw)
    xd0 = sweep.dataset["touchdown_xd0"]
    for tk in (48.0, 84.0):
        for r0 in axes.get("r0", (template.r0,)):
            point = {"theta_knee": tk} | ({"r0": r0} if axes else {})
            tp = dataclasses.replace(template, r0=r0, xd0=float(xd0.sel(point)))
            gait = GaitParams.from_degrees(tk, template=tp, **kw)
            v = mean_speed(run_gait(gait, sampling=s).plan.template)
            assert abs(v - 3.0) < 1e-9, f"{body}: the plan point {point} runs at {v} m/s"
    gait, geometry, hill = sweep.optimum.params()
    again = run_gait(gait, geometry, hill, s)
    assert abs(mean_speed(again.plan.template) - 3.0) < 1e-9, "the optimum re-run at the sweep's speed"
    assert again.summary.cot_fh == pytest.approx(sweep.optimum.cot_fh, rel=1e-12)
