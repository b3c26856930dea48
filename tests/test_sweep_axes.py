"""Sweeps that do not multiply gaits along axes that move nothing, and the slack rule on sweep.

The oracle of "moves nothing" is the arrangement's own site coordinates (built independently
here at every grid value); the oracle of a collapsed sweep's numbers is the uncollapsed gait
computed one by one through the gait layer.
"""

import json

import numpy as np
import pytest

from biped_hill.actuation import arrangement, inert_geometry_fields
from biped_hill.cli import main
from biped_hill.gait import muscle_layer, plan_gait, run_gait
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling
from biped_hill.sweep import SweepGrid, collapse_text, run_sweep

SAMPLING = Sampling(samples=120)


def _sites(arr) -> np.ndarray:
    return np.array([float(c) for m in arr.muscles for s in (m.origin, m.insertion) for c in (s.x, s.z)])


@pytest.mark.parametrize("name", ["single", "antagonist", "biarticular"])
def test_inert_fields_are_those_whose_every_grid_value_builds_the_same_sites(robot, name):
    """A field is inert exactly when the arrangement's sites at every value of the sweep's grid
    are equal (not only at the function's two probes)."""
    grid = SweepGrid()
    got = set(inert_geometry_fields(name, robot))
    for field in ("l_ex", "theta_ex_knee", "theta_ex_hip"):
        tables = [_sites(arrangement(name, Geometry(**{field: v}), robot=robot)) for v in getattr(grid, field)]
        same = all(np.array_equal(t, tables[0]) for t in tables)
        assert (field in got) == same, f"{name}: {field} inert {field in got}, sites equal over the grid {same}"
    if name == "single":
        assert not got, "the paper's muscles move with every geometry field"
    else:
        assert got == {"theta_ex_knee", "theta_ex_hip"}, got


@pytest.mark.slow
def test_a_biarticular_sweep_collapses_the_extension_angles_and_keeps_each_gait(robot):
    grid = SweepGrid.from_degrees(
        theta_knee=(66.0,), l_ex=(0.12, 0.2), theta_ex_knee=(165.0, 175.0), x_a0=(0.05,), arrangement="biarticular"
    )
    sweep = run_sweep(grid, SAMPLING, jobs=1)
    ds = sweep.dataset
    assert sweep.n_gaits == 2, f"distinct gaits {sweep.n_gaits}, expected 2 (2 L_ex values)"
    assert ds.sizes["theta_ex_knee"] == 1 and ds.sizes["theta_ex_hip"] == 1
    rec = sweep.collapsed
    assert rec["axes"] == {"theta_ex_knee": [165.0, 175.0], "theta_ex_hip": [155.0, 165.0, 175.0]}, rec
    assert rec["kept"] == {"theta_ex_knee": 165.0, "theta_ex_hip": 155.0} and rec["n_gaits_given"] == 12
    assert json.loads(ds.attrs["collapsed"]) == rec
    assert "2 distinct gaits computed instead of 12 (6 copies of each)" in collapse_text(rec)
    # every collapsed-away value gives the kept row's numbers, through the gait layer one by one
    planned = plan_gait(GaitParams.from_degrees(66.0), SAMPLING, robot=robot)
    hill = HillParams(x_a0=0.05)
    for l_ex in grid.l_ex:
        row = ds.sel(L_ex=l_ex).isel(theta_knee=0, theta_ex_knee=0, theta_ex_hip=0, k1=0, k2=0, c1=0, x_a0=0)
        for knee, hip in ((165.0, 155.0), (175.0, 155.0), (175.0, 175.0)):
            geo = Geometry.from_degrees(l_ex, knee, hip)
            s = muscle_layer(planned, geo, hill, robot=robot, arrangement="biarticular", sharing="min-tension2").summary
            for var, want in (("COT_F", s.cot_f), ("COT_Fh", s.cot_fh), ("F_max", s.f_max)):
                got = float(row[var])
                assert got == pytest.approx(want, rel=1e-12), (var, l_ex, knee, hip, got, want)


def test_the_paper_arrangement_sweep_collapses_nothing(robot):
    grid = SweepGrid.from_degrees(theta_knee=(84.0,), l_ex=(0.15,), theta_ex_knee=(165.0, 175.0), theta_ex_hip=(155.0,))
    sweep = run_sweep(grid, SAMPLING, jobs=1)
    assert sweep.n_gaits == 2 and sweep.collapsed == {} and "collapsed" not in sweep.dataset.attrs
    assert grid.collapsed(()) == (grid, {})


def test_sweep_cli_says_what_it_collapsed(tmp_path, capsys):
    args = ["sweep", "--out", str(tmp_path), "-q", "--json", "--samples", "60", "--arrangement", "antagonist"]
    args += ["--theta-knee", "84", "--l-ex", "0.15", "--x-a0", "0.05"]
    assert main(args) == 0
    out, err = capsys.readouterr()
    assert "9 copies of each" in err and "antagonist" in err, err
    record = json.loads(out)
    assert record["n_gaits"] == 1 and record["collapsed"]["n_gaits_given"] == 9
    side = json.loads((tmp_path / "sweep.json").read_text())
    assert side["collapsed"]["kept"] == {"theta_ex_knee": 155.0, "theta_ex_hip": 155.0}


def test_a_sweep_under_the_strain_slack_rule_scores_each_gait_as_the_gait_command(robot, tmp_path, capsys):
    """--slack on sweep: the grid's rule reaches every muscle set, the optimum reproduces its gait,
    and the files record the rule (the default records nothing new)."""
    grid = SweepGrid.from_degrees(theta_knee=(66.0, 84.0), l_ex=(0.15,), theta_ex_knee=(175.0,), slack="strain")
    sweep = run_sweep(grid, SAMPLING, jobs=1)
    o = sweep.optimum
    assert o.slack == "strain" and o.to_dict()["slack"] == "strain"
    gait, geo, hill = o.params()
    assert hill.slack == "strain", hill
    again = run_gait(gait, geo, hill, SAMPLING, robot=robot).summary
    assert again.cot_fh == pytest.approx(o.cot_fh, rel=1e-12), ("COT_Fh", again.cot_fh, o.cot_fh)
    role = run_sweep(SweepGrid.from_degrees(theta_knee=(66.0, 84.0), l_ex=(0.15,), theta_ex_knee=(175.0,)), SAMPLING)
    assert "slack" not in role.optimum.to_dict() and "slack" not in json.loads(role.dataset.attrs["grid"])
    assert not np.array_equal(role.dataset.COT_Fh.values, sweep.dataset.COT_Fh.values), "the rule changed nothing"
    args = ["sweep", "--out", str(tmp_path), "-q", "--json", "--samples", "120", "--theta-knee", "66", "84"]
    args += ["--l-ex", "0.15", "--theta-ex-knee", "175", "--slack", "strain"]
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out)["optimum"]["cot_fh"] == pytest.approx(o.cot_fh, rel=1e-12)


@pytest.mark.parametrize("command", ["sweep", "reproduce"])
def test_sweep_and_reproduce_take_the_slack_rule(command):
    from biped_hill.cli import build_parser
    from biped_hill.cli.options import _grid_from

    parser = build_parser()
    grid, _ = _grid_from(parser.parse_args([command, "--slack", "strain", "--tendon-strain", "0.05"]))
    assert (grid.slack, grid.tendon_strain) == ("strain", 0.05), command
    assert all(h.slack == "strain" and h.tendon_strain == 0.05 for h in grid.hill_params())
    physical, _ = _grid_from(parser.parse_args([command, "--physical"]))
    assert physical.slack == "role", "--physical keeps the sweep's slack rule"
    assert grid.to_dict()["slack"] == "strain" and "slack" not in SweepGrid().to_dict()
