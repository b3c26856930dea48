"""Options of different features used together (the Hill convention, the physical preset, the
arrangements, resuming): each keeps its effect when combined with the others."""

import json
from dataclasses import replace

import pytest
import xarray as xr

from biped_hill.cli import main
from biped_hill.cli.reproduce import _recorded_reproduction
from biped_hill.params import Sampling
from biped_hill.reproduce import reproduce
from biped_hill.sweep import PARTIAL, SweepGrid, run_sweep

SMALL = ["--theta-knee", "84", "66", "--l-ex", "0.15", "--samples", "40", "--jobs", "1"]
GRID = SweepGrid.from_degrees(theta_knee=(84.0, 66.0), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0,))
SAMPLING = Sampling(samples=40)


def _run(capsys, *argv):
    rc = main([str(a) for a in argv])
    return (rc, *capsys.readouterr())


@pytest.mark.slow
def test_a_paper_convention_reproduction_keeps_every_sweep_apart(tmp_path):
    """With the paper convention as the main one, the physical-convention sweeps and the physical
    preset's must not share a file (they did: sweep_physical)."""
    reproduce(tmp_path, replace(GRID, hill_convention="paper"), SAMPLING, jobs=1)
    seen = {}
    for path in sorted(tmp_path.glob("sweep*.nc")):
        a = xr.load_dataset(path).attrs
        seen[path.stem] = (a["anchor"], a["hill_convention"], json.loads(a["clearance"]))
    assert seen == {
        "sweep": ("hip", "paper", None),
        "sweep_com": ("com", "paper", None),
        "sweep_physical-convention": ("hip", "physical", None),
        "sweep_com_physical-convention": ("com", "physical", None),
        "sweep_physical": ("com", "paper", 0.02),
    }
    assert not list(tmp_path.glob(f"{PARTIAL}*"))


def test_reproduce_resume_finds_any_sweeps_checkpoint_and_maps_it_to_the_main_study(tmp_path):
    # a checkpoint of the other-convention sweep only (the main one finished): the main study is physical
    run_sweep(replace(GRID, hill_convention="paper"), SAMPLING, jobs=1, checkpoint=tmp_path / f"{PARTIAL}_paper")
    recorded = _recorded_reproduction(tmp_path)
    assert recorded["grid"].hill_convention == "physical" and recorded["anchor"] == "hip"
    run_sweep(GRID, SAMPLING, jobs=1, checkpoint=tmp_path / f"{PARTIAL}_com", anchor="com")
    assert _recorded_reproduction(tmp_path)["anchor"] == "hip"  # the comparison ran the other anchor


@pytest.mark.slow
def test_a_reproduction_missing_one_file_is_not_complete(tmp_path, capsys):
    rc, _, err = _run(capsys, "reproduce", "--out", tmp_path, *SMALL)
    assert rc == 0, err
    rc, out, _ = _run(capsys, "reproduce", "--resume", tmp_path)
    assert rc == 0 and "complete" in out
    (tmp_path / "sweep_com_paper.nc").unlink()
    rc, out, err = _run(capsys, "reproduce", "--resume", tmp_path, "--jobs", "1")
    assert rc == 0 and "complete" not in out, err
    assert (tmp_path / "sweep_com_paper.nc").is_file()


def test_resume_refuses_a_different_convention_or_physical_option(tmp_path, capsys):
    from biped_hill.params import PHYSICAL_BODY, FeasibilityRules

    # the checkpoint `sweep --hill-convention paper --physical` leaves when interrupted after a task
    # (--physical: the COM anchor, 2 cm clearance, strict rules and the physical body)
    folder = tmp_path / PARTIAL
    grid = replace(SweepGrid.from_degrees(theta_knee=(84.0, 66.0), l_ex=(0.15,)), hill_convention="paper")
    rules = FeasibilityRules(strict=True)
    run_sweep(grid, SAMPLING, jobs=1, checkpoint=folder, anchor="com", clearance=0.02, rules=rules, **PHYSICAL_BODY)
    sorted(folder.glob("task-*.npz"))[0].unlink()
    for option in (
        ["--hill-convention", "physical"],
        ["--clearance", "0.05"],
        ["--mu", "0.5"],
        ["--pmb-samples", "99"],
        ["--torso", "held"],
    ):
        rc, _, err = _run(capsys, "sweep", "--resume", tmp_path, *option)
        assert rc == 2 and "differs from the resumed sweep" in err, (option, err)
    rc, _, err = _run(capsys, "sweep", "--resume", tmp_path, "--hill-convention", "paper", "--physical")
    assert rc == 0, err
    assert xr.load_dataset(tmp_path / "sweep.nc").attrs["hill_convention"] == "paper"


def test_strict_rules_reach_an_arrangement_from_the_command_line(capsys):
    rc, out, _ = _run(capsys, "gait", "--strict", "--sharing", "min-tension2", "--samples", "80", "--json")
    plain = json.loads(out)
    assert rc == 0 and not plain["feasible"] and plain["infeasible_reasons"]
    rc, out, _ = _run(capsys, "gait", "--sharing", "min-tension2", "--samples", "80", "--json")
    assert json.loads(out)["feasible"]


@pytest.mark.parametrize(
    "argv", [["gait", "--out", "/proc/biped-hill-test"], ["replay", "--gif", "/proc/biped-hill-test/x.gif"]]
)
def test_unwritable_outputs_of_the_newer_options_are_one_line_errors(capsys, argv):
    rc, _, err = _run(capsys, *argv)
    assert rc == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
