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


@pytest.fixture(scope="module")
def motors_record():
    """compare's record of the ideal joint motors at 3 m/s: feasible by its actuation's verdict (the
    plan's rules), while the Table 1 tendons it carries fail the strict tendon-strain rule."""
    rec = compare_record(3.0, "motors")
    assert rec["found"] and rec["inputs"]["arrangement"] == "single", rec["reasons"]
    assert rec["verification"]["level"] == "muscle-end", "compare verifies at the muscle ends"
    return rec


def test_gait_params_of_a_compare_record_gives_compares_verdict_named(capsys, tmp_path, motors_record):
    import json

    path = tmp_path / "motors-000.json"
    path.write_text(json.dumps(motors_record))
    code, out, err = run(capsys, "gait", "--params", path, "--json")
    assert code == 0, err
    obj = json.loads(out)
    every = obj["judged"]["every_rule"]
    assert not every["feasible"] and any("tendon strain" in r for r in every["infeasible_reasons"]), (
        "the premise: by every rule the motors' Table 1 tendons are too strained"
    )
    assert obj["feasible"] is True and obj["infeasible_reasons"] == [], "compare found it feasible"
    assert obj["judged"]["actuation"] == "motors" and obj["judged"]["feasible"] is True
    code, out, err = run(capsys, "gait", "--params", path)
    assert code == 0, err
    verdict = out.splitlines()[-1]
    assert verdict.startswith("feasible: yes (compare's verdict for actuation motors"), verdict
    assert "the plan's rules only" in verdict and "by every rule: NO" in verdict, verdict
    code, out, err = run(capsys, "verify", "--params", path, "--level", "muscle-end")
    assert code == 0, err
    assert "feasible: yes (compare's verdict for actuation motors" in out, out


def test_gait_params_of_the_same_inputs_alone_keeps_every_rule(capsys, tmp_path, motors_record):
    """The record's inputs as a gait-inputs file (no actuation): judged by every rule, as before."""
    import json

    path = tmp_path / "inputs.json"
    path.write_text(json.dumps(motors_record["inputs"]))
    code, out, err = run(capsys, "gait", "--params", path)
    assert code == 0, err
    assert "feasible: NO\n" in out and "tendon strain" in out and "compare's verdict" not in out, out
    code, out, _ = run(capsys, "gait", "--params", path, "--json")
    obj = json.loads(out)
    assert obj["feasible"] is False and "judged" not in obj


def test_verify_params_of_a_compare_record_checks_the_level_compare_verified(capsys, tmp_path, motors_record):
    """Without --level, the level compare verified (its optima's stiff tendons exhaust DOP853 at the
    contractile level), said in the output; a given --level is kept."""
    import json

    path = tmp_path / "motors-000.json"
    path.write_text(json.dumps(motors_record))
    code, out, err = run(capsys, "verify", "--params", path, "--json")
    assert code == 0, err
    assert list(json.loads(out)["levels"]) == ["muscle-end"]
    code, out, err = run(capsys, "verify", "--params", path)
    assert code == 0, err
    assert "level contractile:" not in out and out.strip().splitlines()[-1].startswith(
        "verified at the muscle-end level, as compare verified this record"
    ), out
    code, out, err = run(capsys, "verify", "--params", path, "--level", "contractile", "--json")
    assert code == 0, err
    assert list(json.loads(out)["levels"]) == ["contractile"], "an explicit --level is kept"
    damaged = tmp_path / "damaged.json"
    damaged.write_text(json.dumps({**motors_record, "verification": {"level": "somewhere"}}))
    code, out, err = run(capsys, "verify", "--params", damaged)
    assert code == 2 and len(err.strip().splitlines()) == 1 and str(damaged) in err and "somewhere" in err, err


def test_an_explicit_level_that_fails_on_a_compare_record_names_the_level_compare_verified(
    capsys, tmp_path, motors_record, monkeypatch
):
    import json

    import biped_hill.verify as verify
    from biped_hill.verify.settings import SolverError

    def fails(**_):  # the integrator's failure at the level asked (a stiff tendon at the contractile level)
        raise SolverError("verify, level contractile: the integrator needed more than max_evaluations")

    path = tmp_path / "motors-000.json"
    path.write_text(json.dumps(motors_record))
    monkeypatch.setattr(verify, "verify_gait", fails)
    code, _, err = run(capsys, "verify", "--params", path, "--level", "contractile")
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "max_evaluations (compare verified this record at the muscle-end level: omit --level for that)" in err


def test_verify_of_a_gait_inputs_file_keeps_both_levels(capsys, inputs_file):
    import json

    code, out, err = run(capsys, "verify", "--params", inputs_file, "--json")
    assert code == 0, err
    assert list(json.loads(out)["levels"]) == ["muscle-end", "contractile"]
