"""Angles: radians in the library, the paper's degrees in files and text, exactly both ways."""

from __future__ import annotations

import json
import math
from decimal import Decimal

import numpy as np
import pytest

from biped_hill.errors import ParameterError
from biped_hill.params import GaitParams, Geometry, Sampling, TemplateParams
from biped_hill.sweep import ANGLES, SweepGrid, find_optimum, run_sweep
from biped_hill.sweep.checkpoint import MANIFEST, _manifest, open_checkpoint, sweep_from_manifest
from biped_hill.units import degrees


def test_degrees_gives_back_the_decimal_a_value_was_made_from():
    rng = np.random.default_rng(7)
    naive_misses = 0
    for digits in range(1, 16):
        for x in rng.uniform(-720.0, 720.0, 300):
            d = float(f"{x:.{digits}g}")
            rad = math.radians(d)
            assert degrees(rad) == d, f"degrees(radians({d!r})) = {degrees(rad)!r}"
            naive_misses += math.degrees(rad) != d
    assert naive_misses > 100  # the naive conversion misses often: the test can tell them apart
    # a label the angle was made from wins over the shortest decimal, only if it converts to it
    odd = 62.400000000000006
    assert degrees(math.radians(odd)) == 62.40000000000001 and degrees(math.radians(odd), odd) == odd
    assert degrees(math.radians(odd), 62.5) == 62.40000000000001
    for d in (30.0, 48.0, 60.0, 0.0, -0.0, 180.0, 1e-300):
        assert degrees(math.radians(d)) == d and math.copysign(1, degrees(math.radians(d))) == math.copysign(1, d)


def test_degrees_of_an_angle_made_in_radians_is_the_same_angle():
    rng = np.random.default_rng(3)
    for rad in rng.uniform(-7.0, 7.0, 2000):
        deg = degrees(rad)
        # the value in degrees to within the last bit (an independent route: exact decimal arithmetic)
        exact = Decimal(float(rad)) * 180 / Decimal(math.pi)
        assert abs(Decimal(deg) - exact) <= abs(exact) * Decimal(4e-16), rad
        if math.radians(deg) != rad:  # no decimal maps back exactly: the plain conversion
            assert deg == math.degrees(rad)
    assert math.isnan(degrees(float("nan"))) and degrees(float("inf")) == float("inf")


def test_a_grid_holds_radians_and_shows_the_degrees_it_was_given():
    grid = SweepGrid.from_degrees(theta_knee=(30.0, 48.0), theta_ex_knee=(175.0,), theta_ex_hip=(155.0, 3.3))
    assert grid.theta_knee == (math.radians(30.0), math.radians(48.0))
    assert grid.theta_ex_hip == (math.radians(155.0), math.radians(3.3))
    record = grid.to_dict()
    assert record["theta_knee"] == (30.0, 48.0) and record["theta_ex_hip"] == (155.0, 3.3)
    assert record["l_ex"] == grid.l_ex and record["arrangement"] == "single"
    assert grid.coords()["theta_ex_hip"] == (155.0, 3.3) and grid.coords()["L_ex"] == grid.l_ex
    assert SweepGrid.from_dict(json.loads(json.dumps(record))) == grid
    # the paper's grid: radians of eq. (17)'s degrees
    paper = SweepGrid()
    assert paper == SweepGrid.from_degrees(
        theta_knee=(30.0, 48.0, 66.0, 84.0), theta_ex_knee=(155.0, 165.0, 175.0), theta_ex_hip=(155.0, 165.0, 175.0)
    )
    # its geometries are the GaitParams / Geometry of the same degrees
    batch = paper.geometry_batch()
    assert batch.theta_ex_knee[0] == Geometry.from_degrees(theta_ex_knee=155.0).theta_ex_knee
    assert set(ANGLES) == {"theta_knee", "theta_ex_knee", "theta_ex_hip", "theta0"}  # theta0: a template axis


def test_degrees_given_to_the_radian_grid_are_refused_with_a_hint():
    with pytest.raises(ParameterError, match=r"theta_knee = .*\(66 rad\).*SweepGrid.from_degrees takes degrees"):
        SweepGrid(theta_knee=(66.0,))
    with pytest.raises(ParameterError, match=r"theta_ex_hip = .*\(155 rad\).*from_degrees"):
        SweepGrid(theta_ex_hip=(155.0,))
    with pytest.raises(ParameterError, match=r"theta_knee = 190 deg") as caught:
        SweepGrid.from_degrees(theta_knee=(190.0,))  # degrees out of range: no hint about radians
    assert "from_degrees" not in str(caught.value)
    with pytest.raises(ParameterError, match="theta_ex_knee = 'x': must be a real number"):
        SweepGrid.from_degrees(theta_ex_knee=("x",))


def test_a_sweep_labels_its_files_in_the_degrees_it_was_given_and_its_optimum_in_radians(tmp_path):
    grid = SweepGrid.from_degrees(theta_knee=(30.0, 48.0), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0,))
    sweep = run_sweep(grid, Sampling(samples=40), jobs=1)
    ds = sweep.dataset
    assert list(ds.theta_knee.values) == [30.0, 48.0] and ds.theta_knee.attrs["units"] == "deg"
    assert json.loads(ds.attrs["grid"])["theta_knee"] == [30.0, 48.0]
    opt = sweep.optimum
    assert opt is not None and opt.point[0] in (30.0, 48.0) and opt.point[1:] == (0.15, 175.0, 155.0)
    assert opt.theta_knee == math.radians(opt.point[0]) and opt.theta_ex_hip == math.radians(155.0)
    gait, geometry, _ = opt.params()
    assert gait == GaitParams.from_degrees(opt.point[0]) and geometry == Geometry.from_degrees(0.15, 175.0, 155.0)
    record = opt.to_dict()
    assert (record["theta_knee"], record["theta_ex_knee"], record["theta_ex_hip"]) == (opt.point[0], 175.0, 155.0)
    assert find_optimum(ds) == opt


def _checkpoint_folder(grid):
    from biped_hill.sweep.tasks import _tasks

    sampling, template = Sampling(samples=40), TemplateParams()
    manifest = _manifest(grid, sampling, template, None, 27, "hip")
    tasks = _tasks(grid, sampling, template, None, 27, "hip", None, None, None)
    return manifest, tasks


def test_a_checkpoint_records_the_grid_in_radians_exactly_and_reads_older_ones_in_degrees(tmp_path):
    grid = SweepGrid(theta_knee=(1.0, 1.6765124752497265), l_ex=(0.15,))  # the second: no decimal degree maps to it
    assert any(math.radians(degrees(v)) != v for v in grid.theta_knee)
    manifest, tasks = _checkpoint_folder(grid)
    assert manifest["angle_unit"] == "rad" and manifest["grid"]["theta_knee"] == grid.theta_knee
    new = tmp_path / "new"
    open_checkpoint(new, manifest, tasks)
    assert sweep_from_manifest(new)["grid"] == grid  # bit for bit
    # a manifest written before the grid held radians: degrees, no angle_unit
    paper = SweepGrid.from_degrees(theta_knee=(30.0, 84.0), l_ex=(0.15,))
    manifest, tasks = _checkpoint_folder(paper)
    old = json.loads(json.dumps(manifest))
    del old["angle_unit"], old["grid"]["given_degrees"]
    old["grid"].update({name: list(v) for name, v in paper.to_dict().items() if name in ANGLES})
    assert old["grid"]["theta_knee"] == [30.0, 84.0]
    folder = tmp_path / "old"
    folder.mkdir()
    (folder / MANIFEST).write_text(json.dumps(old))
    assert sweep_from_manifest(folder)["grid"] == paper
    open_checkpoint(folder, manifest, tasks)  # the same sweep: accepted, not "other parameters"


def test_a_grid_made_in_radians_gives_its_optimum_the_very_radians_it_computed_with():
    from biped_hill.gait import run_gait

    tk = 1.300600300150075  # about 74.5 deg; no decimal number of degrees converts to it exactly
    assert math.radians(degrees(tk)) != tk
    grid = SweepGrid(theta_knee=(tk,), l_ex=(0.15,), theta_ex_knee=(math.radians(175.0),), theta_ex_hip=(2.7,))
    sampling = Sampling(samples=40)
    sweep = run_sweep(grid, sampling, jobs=1)
    opt = sweep.optimum
    assert opt is not None and (opt.theta_knee, opt.theta_ex_hip) == (tk, 2.7)
    gait, geometry, hill = opt.params()
    again = run_gait(gait, geometry, hill, sampling).summary
    assert again.cot_fh == pytest.approx(opt.cot_fh, rel=1e-12)
    # from the Dataset alone (as read from a file) the labels give the angle to within a bit
    from_file = find_optimum(sweep.dataset)
    assert from_file.theta_knee == pytest.approx(tk, rel=4e-16) and from_file.point == pytest.approx(
        opt.point, rel=4e-16
    )


def test_degrees_from_start_stop_num_keep_every_digit_as_labels():
    values = tuple(np.linspace(30.0, 84.0, 6))  # 62.400000000000006 among them
    grid = SweepGrid.from_degrees(theta_knee=values, theta_ex_hip=(155.0, 175.0))
    assert degrees(grid.theta_knee[3]) != values[3]  # the shortest decimal would not be the given one
    assert grid.to_dict()["theta_knee"] == values and grid.coords()["theta_knee"] == values
    assert SweepGrid.from_dict(json.loads(json.dumps(grid.to_dict()))).to_dict() == grid.to_dict()
    assert grid.given_degrees == {"theta_knee": values}  # the paper's hip angles say nothing more
    # the optimum shows the label, every digit, in its point and its --json record
    from biped_hill.sweep import optimum_dict

    one = SweepGrid.from_degrees(theta_knee=(values[3],), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0,))
    sweep = run_sweep(one, Sampling(samples=40), jobs=1)
    opt = sweep.optimum
    assert opt.theta_knee == one.theta_knee[0] and opt.point[0] == values[3] == 62.400000000000006
    assert optimum_dict(sweep)["optimum"]["theta_knee"] == values[3]
    import dataclasses

    moved = dataclasses.replace(grid, theta_knee=(1.0,))  # its labels no longer fit: dropped
    assert moved.given_degrees == {} and moved.to_dict()["theta_knee"] == (degrees(1.0),)
    with pytest.raises(
        ParameterError, match=r"theta_knee = \(62.400000000000006, 62.40000000000001\).*equal in radians"
    ):
        SweepGrid.from_degrees(theta_knee=(62.400000000000006, 62.40000000000001))
    with pytest.raises(ParameterError, match=r"theta_knee = 400 deg") as caught:
        SweepGrid.from_degrees(theta_knee=(400.0,))
    assert "from_degrees" not in str(caught.value)


def test_a_grid_too_big_is_refused_before_its_degrees_are_converted(monkeypatch):
    import biped_hill.sweep.grid as grid_module

    def no_work(values):
        raise AssertionError("converted before the size check")

    monkeypatch.setattr(grid_module, "radians_all", no_work)
    with pytest.raises(ParameterError, match="grid = "):
        SweepGrid.from_degrees(theta_knee=np.linspace(30, 84, 10**7), l_ex=np.linspace(0.1, 0.2, 10**4))


def test_a_manifest_with_another_angle_unit_is_refused_naming_it(tmp_path):
    from biped_hill.errors import CheckpointError

    manifest, _ = _checkpoint_folder(SweepGrid.from_degrees(theta_knee=(84.0,), l_ex=(0.15,)))
    manifest["angle_unit"] = "grad"
    (tmp_path / MANIFEST).write_text(json.dumps(manifest))
    with pytest.raises(CheckpointError, match=r"damaged manifest \(angle_unit = 'grad', not 'rad'\)"):
        sweep_from_manifest(tmp_path)
