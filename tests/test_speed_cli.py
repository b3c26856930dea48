"""--speed on the commands (issue 26): the gait at the asked running speed, its timing block, the
refusals, replay's --playback, and sweeps that solve xd0 per template point.

The oracle of a speed is the multibody plan (the hip's advance over the step divided by the step's
duration, as tests/test_speed.py), never the timing formulas under test.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from biped_hill.cli import main
from biped_hill.model import IX
from biped_hill.params import GaitParams, Sampling, TemplateParams
from biped_hill.plan import plan_step

SAMPLES = ["--samples", "60"]


def planned_speed(robot, gait, sampling=None):
    plan = plan_step(robot, gait, sampling)
    return (plan.q_plus[IX] - plan.stance.q[0, IX]) / plan.flight.t[-1]


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_gait_json_at_a_speed_reports_it_and_runs_at_it(capsys, robot):
    code, out, _ = run(capsys, "gait", "--json", "--speed", "3.6", *SAMPLES)
    assert code == 0
    obj = json.loads(out)
    assert obj["asked_speed"] == 3.6
    timing = obj["timing"]
    assert timing["speed"] == pytest.approx(3.6, rel=1e-10), "timing.speed"
    # the plan of the gait the command ran (its xd0 read back from the step length) runs at 3.6 m/s
    tp = TemplateParams()
    xd0 = (obj["step_length"] - 2 * abs(tp.x0)) / obj["t_flight"]
    got = planned_speed(robot, GaitParams(template=TemplateParams(xd0=xd0)), Sampling(samples=60))
    assert got == pytest.approx(3.6, rel=1e-9), f"planned speed {got} m/s"
    # Froude number, duty factor, step frequency from their definitions and the summary's own times
    t_step = obj["t_stance"] + obj["t_flight"]
    assert timing["froude"] == pytest.approx(3.6**2 / (9.81 * 2 * robot.link_length), rel=1e-9), "Froude"
    assert timing["duty_factor"] == pytest.approx(obj["t_stance"] / (2 * t_step), rel=1e-12), "duty factor"
    assert timing["step_frequency"] == pytest.approx(1 / t_step, rel=1e-12), "step frequency"
    assert timing["flight_time"] == pytest.approx(obj["t_flight"], rel=1e-12), "flight time"


def test_default_gait_json_only_adds_the_timing_block(capsys, robot, result):
    code, out, _ = run(capsys, "gait", "--json")
    assert code == 0
    obj = json.loads(out)
    assert "asked_speed" not in obj, "no --speed: no asked_speed"
    s = result.summary
    assert obj["timing"]["speed"] == pytest.approx(s.step_length / (s.t_stance + s.t_flight), rel=1e-12)
    from biped_hill.cli.gait import body_dict
    from biped_hill.jsonio import dumps

    # every other key is the library's, in its order, as before the timing block existed
    before = {**result.to_dict(), **body_dict(robot, result)}
    rest = {k: v for k, v in obj.items() if k not in ("timing", "version")}
    assert dumps(rest) == dumps(json.loads(dumps(before)))


def test_gait_text_prints_speed_and_froude(capsys):
    code, out, _ = run(capsys, "gait", "--speed", "3", *SAMPLES)
    assert code == 0
    line = next(x for x in out.splitlines() if x.startswith("average speed"))
    assert float(line.split()[-1]) == pytest.approx(3.0, abs=5e-5), line
    assert any(x.startswith("Froude number") for x in out.splitlines())


@pytest.mark.parametrize(
    "argv",
    [
        ["gait", "--speed", "3", "--xd0", "3"],
        ["verify", "--speed", "3", "--xd0", "3"],
        ["optimize", "--speed", "3", "--xd0", "3"],
        ["optimize", "--speed", "3", "--free-template"],
        ["sweep", "--speed", "3", "--xd0", "2.5", "3", "--out", "never"],
    ],
    ids=["gait", "verify", "optimize", "optimize-free-template", "sweep-axis"],
)
def test_speed_with_an_explicit_xd0_is_refused_in_one_line(capsys, argv, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    assert code == 2, (out, err)
    assert "--speed" in err and "xd0" in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "never").exists()


def test_an_unreachable_speed_is_refused_with_the_range(capsys):
    code, _, err = run(capsys, "gait", "--speed", "150", *SAMPLES)
    assert code == 2
    assert "unreachable" in err and "reachable" in err and "m/s" in err and len(err.strip().splitlines()) == 1, err


def test_an_unreachable_sweep_speed_is_refused_before_out_is_created(capsys, tmp_path):
    out = tmp_path / "new" / "sweep"
    code, _, err = run(capsys, "sweep", "--speed", "0.1", "--out", str(out), *SAMPLES)
    assert code == 2
    assert "speed = 0.1: unreachable" in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "new").exists(), "the refused sweep created its folder"


def test_replay_speed_is_the_running_speed_never_the_playback_rate(capsys, tmp_path):
    page = tmp_path / "a.html"
    code, _, err = run(capsys, "replay", "--speed", "150", "--html", str(page), *SAMPLES)
    assert code == 2
    lines = err.strip().splitlines()
    assert "--playback" in lines[0] and "running speed" in lines[0], "the note on stderr"
    assert "unreachable" in lines[1] and "--playback 150" in lines[1], "the refusal's hint"
    assert not page.exists()


@pytest.mark.parametrize("speed", ["-1", "nan", "0"])
def test_replay_speed_hint_recommends_a_valid_playback_rate(capsys, tmp_path, speed):
    """The hint of a refused --speed offers it as a playback rate only when it is a valid one."""
    page = tmp_path / "a.html"
    code, _, err = run(capsys, "replay", "--speed", speed, "--html", str(page), *SAMPLES)
    assert code == 2
    refusal = err.strip().splitlines()[-1]
    assert refusal.startswith("biped-hill: error: speed = ") and "use --playback 0.5)" in refusal, refusal
    assert not page.exists()


@pytest.mark.parametrize("rate", ["-1", "nan", "0", "inf"])
def test_replay_refuses_a_bad_playback_rate_naming_playback(capsys, tmp_path, rate, monkeypatch):
    """Named as the option (the library's parameter is ``speed``, the running speed's option on the
    command line), and before the gait is computed."""
    import biped_hill.cli.replay as cli_replay

    def never(*args, **kwargs):
        raise AssertionError("the gait was computed before --playback was checked")

    monkeypatch.setattr(cli_replay, "_scored_gait", never)
    page = tmp_path / "a.html"
    code, _, err = run(capsys, "replay", "--playback", rate, "--html", str(page), *SAMPLES)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"biped-hill: error: playback = {float(rate)!r}: "), err
    assert not page.exists()


def test_replay_playback_is_the_rate(capsys, tmp_path, monkeypatch):
    import sys

    import biped_hill.replay  # noqa: F401  (the package attribute is the function; the module is this)

    rp = sys.modules["biped_hill.replay"]
    seen = {}
    monkeypatch.setattr(rp, "export_html", lambda result, path, robot, speed, steps, loop: seen.update(rate=speed))
    code, _, err = run(capsys, "replay", "--playback", "0.5", "--html", str(tmp_path / "a.html"), *SAMPLES)
    assert code == 0 and seen["rate"] == 0.5 and err == ""


def test_gait_nc_records_the_speed(capsys, tmp_path):
    from biped_hill.sweep import read_netcdf

    code, _, _ = run(capsys, "gait", "--speed", "3.3", "--out", str(tmp_path), *SAMPLES, "-q")
    assert code == 0
    attrs = read_netcdf(tmp_path / "gait.nc").attrs
    # numbers as numbers (a NetCDF attribute holds a float): the asked speed is no JSON text
    assert isinstance(attrs["asked_speed"], float | np.floating) and attrs["asked_speed"] == 3.3, attrs["asked_speed"]
    assert attrs["speed"] == pytest.approx(3.3, rel=1e-10) and json.loads(attrs["timing"])["froude"] == attrs["froude"]


def test_a_sweep_at_a_speed_solves_each_template_point(robot):
    from biped_hill.sweep import SweepGrid, run_sweep

    grid = SweepGrid.from_degrees(
        theta_knee=[84.0], l_ex=[0.15], theta_ex_knee=[175.0], theta_ex_hip=[155.0], r0=[0.80, 0.83], theta0=[19, 21]
    )
    sampling = Sampling(samples=60)
    ds = run_sweep(grid, sampling, jobs=1, speed=3.2).dataset
    assert ds.attrs["speed"] == 3.2
    xd0 = ds["touchdown_xd0"]
    assert len(np.unique(xd0.values)) == 4, "each template point its own xd0"
    for r0 in ds["r0"].values:
        for th in ds["theta0"].values:
            v = float(xd0.sel(r0=r0, theta0=th).values.ravel()[0])
            gait = GaitParams(template=TemplateParams(r0=float(r0), theta0=math.radians(float(th)), xd0=v))
            got = planned_speed(robot, gait, sampling)
            assert got == pytest.approx(3.2, rel=1e-9), f"r0 {r0}, theta0 {th}: {got} m/s"
    # the gaits are those of their solved templates
    one = ds.isel(r0=1, theta0=0)
    from biped_hill.gait import run_gait

    xd0 = float(one["touchdown_xd0"].values.ravel()[0])
    tp = TemplateParams(r0=float(one["r0"]), theta0=math.radians(float(one["theta0"])), xd0=xd0)
    r = run_gait(gait=GaitParams(template=tp), sampling=sampling, robot=robot)
    assert float(one["COT_Fh"].values.ravel()[0]) == pytest.approx(r.summary.cot_fh, rel=1e-12)


def test_a_sweep_without_speed_has_no_speed_records():
    from biped_hill.sweep import SweepGrid, run_sweep

    grid = SweepGrid.from_degrees(theta_knee=[84.0], l_ex=[0.15], theta_ex_knee=[175.0], theta_ex_hip=[155.0])
    ds = run_sweep(grid, Sampling(samples=60), jobs=1).dataset
    assert "speed" not in ds.attrs and "touchdown_xd0" not in ds


def test_sweep_command_records_the_speed_and_resumes_it(capsys, tmp_path):
    from biped_hill.sweep import read_netcdf, sweep_from_manifest
    from biped_hill.sweep.checkpoint import _manifest

    out = tmp_path / "s"
    argv = ["sweep", "--speed", "3.4", "--theta-knee", "84", "--l-ex", "0.15", "--theta-ex-knee", "175"]
    code, stdout, err = run(capsys, *argv, "--theta-ex-hip", "155", *SAMPLES, "--out", str(out), "-q")
    assert code == 0, err
    ds = read_netcdf(out / "sweep.nc")
    assert json.loads((out / "sweep.json").read_text())["speed"] == 3.4, "the CSV's sidecar records the speed"
    assert ds.attrs["speed"] == 3.4 and json.loads(ds.attrs["template"])["xd0"] == pytest.approx(
        float(ds["touchdown_xd0"].values.ravel()[0]), rel=0
    )
    # the manifest keeps the asked speed (and the given template): a resume solves it again
    from biped_hill.sweep import SweepGrid

    m = _manifest(SweepGrid(), Sampling(), TemplateParams(), None, 10, "hip", speed=3.4)
    assert m["speed"] == 3.4 and m["template"]["xd0"] == TemplateParams().xd0
    folder = tmp_path / "m"
    folder.mkdir()
    (folder / "manifest.json").write_text(json.dumps(m))
    assert sweep_from_manifest(folder)["speed"] == 3.4


@pytest.mark.parametrize("speed", [0.8, 2.5, 4.0, 7.0])
def test_the_secant_route_and_brent_agree(robot, speed, monkeypatch):
    """at_speed's fast route (secant steps from a stance-time model) against its bracketed Brent search."""
    import biped_hill.speed as sp
    from biped_hill.speed import at_speed, mean_speed
    from biped_hill.template import solve_template

    gait = GaitParams(template=TemplateParams(r0=0.8, theta0=0.4))
    fast = at_speed(speed, robot=robot, params=gait).template
    monkeypatch.setattr(sp, "_secant", lambda *a: None)
    brent = at_speed(speed, robot=robot, params=gait).template
    assert fast.xd0 == pytest.approx(brent.xd0, rel=1e-11), f"xd0 at {speed} m/s"
    for tp in (fast, brent):
        assert mean_speed(solve_template(tp, robot.mass)) == pytest.approx(speed, rel=1e-12)
