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
