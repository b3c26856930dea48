"""--params FILE on the commands of one gait: what the file fixes is not asked again (--speed), and a
compare record is run as compare ran it (its actuation's verdict, the level compare verified)."""

from __future__ import annotations

import pytest

from biped_hill.cli import main
from biped_hill.params import Sampling
from biped_hill.runfile import GaitInputs, write_inputs

SAMPLES = Sampling(samples=40)


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture
def inputs_file(tmp_path):
    """A gait-inputs file of the paper's gait at 40 samples per phase."""
    return write_inputs(GaitInputs(sampling=SAMPLES), tmp_path / "inputs.json")


@pytest.mark.parametrize(
    "argv",
    [
        ["gait", "--json"],
        ["verify", "--level", "muscle-end", "--json"],
        ["replay", "--html", "{tmp}/a.html"],
        ["optimize", "--maxiter", "1", "--popsize", "1", "--json"],
    ],
    ids=["gait", "verify", "replay", "optimize"],
)
def test_speed_with_params_is_refused_in_one_line(capsys, tmp_path, inputs_file, argv):
    """The file fixes the gait, so its speed: a reachable --speed that the file's xd0 would silently
    override (while the run recorded it as asked_speed) is refused before any work."""
    argv = [a.format(tmp=tmp_path) for a in argv]
    code, out, err = run(capsys, *argv, "--params", inputs_file, "--speed", "3.2")
    assert code == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "--speed 3.2" in lines[0] and f"--params {inputs_file}" in lines[0], err
    assert out == "" and not (tmp_path / "a.html").exists()


def test_gait_params_without_speed_still_runs_the_file(capsys, inputs_file):
    """--params alone is as before: the file's gait, no asked_speed."""
    import json

    code, out, err = run(capsys, "gait", "--params", inputs_file, "--json")
    assert code == 0, err
    obj = json.loads(out)
    assert "asked_speed" not in obj and obj["inputs"]["samples"] == 40


def compare_record(speed: float, act: str, **spec) -> dict:
    """The record ``biped-hill compare`` writes as optima/<act>-000.json, of a tiny search at one speed."""
    from biped_hill.compare import Setting
    from biped_hill.compare.run import CompareSpec, run_task

    setting = Setting(sampling=SAMPLES)
    spec = CompareSpec(speeds=(speed,), actuations=(act,), setting=setting, maxiter=1, popsize=1, polish=4, **spec)
    return run_task(spec, 0, act)


@pytest.fixture(scope="module")
def unplanned_record():
    """A compare record whose search planned no gait (no template runs at 60 m/s): inputs null."""
    rec = compare_record(60.0, "hill", verify=False)
    assert rec["inputs"] is None and not rec["found"], "the record of a search that planned nothing"
    return rec


@pytest.mark.parametrize("command", ["gait", "verify"])
def test_a_compare_record_without_an_optimum_says_so_naming_the_file(capsys, tmp_path, unplanned_record, command):
    import json

    path = tmp_path / "hill-000.json"
    path.write_text(json.dumps(unplanned_record))
    code, out, err = run(capsys, command, "--params", path)
    assert code == 2 and out == "", (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0], err
    assert "compare record" in lines[0] and "no optimum for hill at 60 m/s" in lines[0], err
    assert "nothing to run" in lines[0] and "a JSON object" not in lines[0], err


def test_a_file_that_is_none_of_the_files_is_refused_naming_its_path(capsys, tmp_path):
    path = tmp_path / "other.json"
    path.write_text('{"something": 1}')
    code, _, err = run(capsys, "gait", "--params", path)
    assert code == 2 and len(err.strip().splitlines()) == 1 and f"params = '{path}'" in err, err
