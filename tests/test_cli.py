"""The biped-hill command."""

import json
import subprocess
import sys

import pytest

from biped_hill.cli import main

KEYS = {
    "cot_pmb",
    "cot_f",
    "cot_fh",
    "cot_joint",
    "f_max",
    "peak_tension",
    "peak_fh",
    "t_stance",
    "t_flight",
    "step_length",
    "min_swing_toe_height",
    "min_grf_z",
    "max_friction_ratio",
    "touchdown_hip_error",
    "feasible",
    "infeasible_reasons",
}


def test_gait_json_has_every_key_and_matches_the_library(capsys, result):
    assert main(["gait", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert KEYS <= set(out)
    assert len(out["peak_tension"]) == 4 and len(out["peak_fh"]) == 4 and len(out["touchdown_hip_error"]) == 2
    assert out["feasible"] is True and out["infeasible_reasons"] == []
    assert out["cot_f"] == pytest.approx(result.summary.cot_f, rel=1e-12)
    assert out["cot_fh"] == pytest.approx(result.summary.cot_fh, rel=1e-12)
    assert out["inputs"]["theta_knee_deg"] == pytest.approx(84.0)
    assert "x_b0" not in out["inputs"] and out["x_b0"] == pytest.approx(list(result.x_b0), rel=1e-12)


def test_gait_options_change_the_result(capsys):
    assert (
        main(
            [
                "gait",
                "--json",
                "--theta-knee",
                "48",
                "--l-ex",
                "0.1",
                "--k2",
                "1e10",
                "--k1",
                "0",
                "--c1",
                "0",
                "--samples",
                "200",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["inputs"]["theta_knee_deg"] == pytest.approx(48.0) and out["inputs"]["samples"] == 200
    assert out["cot_fh"] == pytest.approx(out["cot_f"], rel=1e-4)


def test_infeasible_gait_exits_zero_and_reports(capsys):
    assert main(["gait", "--json", "--theta-knee", "30", "--theta-ex-hip", "175"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["feasible"] is False and any("moment arm" in r for r in out["infeasible_reasons"])


def test_readable_summary_shows_paper_numbers(capsys):
    assert main(["gait"]) == 0
    text = capsys.readouterr().out
    for needle in ("COT_F", "COT_Fh", "0.46", "1.45", "3341", "3478", "feasible: yes"):
        assert needle in text


@pytest.mark.parametrize(
    "args, name",
    [
        (["--theta-knee", "200"], "theta_knee"),
        (["--l-ex", "-0.1"], "l_ex"),
        (["--k2", "0"], "k2"),
        (["--c1", "-1"], "c1"),
        (["--xa0", "nan"], "x_a0"),
        (["--samples", "2"], "samples"),
        (["--k1", "abc"], "--k1"),
        (["--urdf", "/nonexistent.urdf"], "/nonexistent.urdf"),
    ],
)
def test_bad_parameter_exits_2_with_one_line(args, name):
    proc = subprocess.run(
        [sys.executable, "-m", "biped_hill.cli", "gait", *args], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert name in lines[0] and "Traceback" not in proc.stderr
    assert proc.stdout == ""


def test_console_script_entry_point():
    from importlib.metadata import entry_points

    (ep,) = [e for e in entry_points(group="console_scripts") if e.name == "biped-hill"]
    assert ep.value == "biped_hill.cli:main"


# ---------------------------------------------------------------------------- conventions
def _subparsers():
    import argparse

    from biped_hill.cli import build_parser

    parser = build_parser()
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return parser, sub.choices


def test_python_dash_m_runs_the_command():
    proc = subprocess.run([sys.executable, "-m", "biped_hill", "--version"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.startswith("biped-hill "), proc.stderr


def test_no_arguments_prints_the_usage_and_the_commands(capsys):
    assert main([]) == 0, "no arguments asks what the command is: no error"
    out, err = capsys.readouterr()
    assert out.startswith("usage: biped-hill") and err == ""
    for command in _subparsers()[1]:
        assert command in out, command


def test_every_option_has_help_and_its_default_comes_from_the_parser():
    import re

    _, commands = _subparsers()
    for name, p in commands.items():
        text = p.format_help()
        for action in p._actions:
            assert action.help, f"{name} {action.option_strings}: no help"
            if action.default not in (None, False) and action.option_strings and action.default != "==SUPPRESS==":
                shown = f"(default: {action.default})"
                assert shown in " ".join(text.split()), f"{name} {action.option_strings[0]}: {shown} not in --help"
        # a default typed into the help text besides the parser's own, e.g. "samples per phase (400)"
        assert not re.search(r"\(\d[\d.e+-]*\) \(default:", " ".join(text.split())), name


def test_quiet_silences_the_library_messages(capsys):
    import logging

    log = logging.getLogger("biped_hill.replay")
    assert main(["gait", "--samples", "60"]) == 0
    log.info("a message")
    assert "a message" in capsys.readouterr().out
    assert main(["gait", "--samples", "60", "--quiet"]) == 0
    log.info("another message")
    out = capsys.readouterr().out
    assert "another message" not in out and "COT_Fh" in out


def test_sweep_progress_bar_names_the_anchor(capsys):
    from biped_hill.params import Sampling
    from biped_hill.sweep import SweepGrid, run_sweep

    grid = SweepGrid.from_degrees(theta_knee=(84.0,), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0,))
    run_sweep(grid, Sampling(samples=60), jobs=1, progress=True, anchor="com")
    assert "sweep, com anchor" in capsys.readouterr().err


def test_optimize_text_says_it_stopped_at_maxiter_and_rounds(capsys):
    import re

    assert main(["optimize", "--samples", "60", "--maxiter", "1", "--popsize", "4"]) == 0
    out = capsys.readouterr().out
    assert "stopped at --maxiter 1 generations" in out
    (line,) = [ln for ln in out.splitlines() if "optimum: k1 = " in ln]
    for number in re.findall(r"= ([-0-9.e+]+)", line):
        assert len(number.replace("-", "").replace(".", "").split("e")[0]) <= 4, line


# ---------------------------------------------------------------------------- defaults from the library
def test_parser_defaults_are_the_parameter_dataclasses_defaults():
    """No default is retyped: parsing no option gives the library's own parameter objects."""
    import dataclasses

    from biped_hill.cli.options import _gait_inputs, _grid_from
    from biped_hill.params import FeasibilityRules, GaitParams, Geometry, HillParams, Sampling
    from biped_hill.sweep import SweepGrid
    from biped_hill.verify import VerifySettings

    parser, commands = _subparsers()
    for command in ("gait", "verify", "replay", "optimize"):
        inputs = _gait_inputs(parser.parse_args([command]))
        assert inputs == dict(
            gait=GaitParams(), geometry=Geometry(), hill=HillParams(), sampling=Sampling(), rules=FeasibilityRules()
        ), command
    for command in ("sweep", "reproduce"):
        assert _grid_from(parser.parse_args([command])) == (SweepGrid(), Sampling()), command
    args = parser.parse_args(["verify"])
    settings = VerifySettings()
    assert (args.rtol, args.atol, args.method) == (settings.rtol, settings.atol, settings.method)
    grid_defaults = {f.name: f.default for f in dataclasses.fields(SweepGrid)}
    for command in ("gait", "verify", "replay", "sweep"):
        assert commands[command].get_default("arrangement") == grid_defaults["arrangement"], command
        assert f"when not given: {grid_defaults['sharing']}" in " ".join(commands[command].format_help().split())


def test_the_search_options_defaults_are_the_search_space_and_optimizer_defaults():
    import inspect

    from biped_hill.cli.optimize import _search_space
    from biped_hill.optimize import SearchSpace, optimize_muscles

    parser, _ = _subparsers()
    args = parser.parse_args(["optimize"])
    assert _search_space(args) == SearchSpace()
    defaults = inspect.signature(optimize_muscles).parameters
    assert (args.seed, args.maxiter, args.popsize) == tuple(defaults[k].default for k in ("seed", "maxiter", "popsize"))


def test_x_a0_has_one_spelling_and_the_old_one_still_parses():
    from biped_hill.cli.optimize import _search_space

    parser, _ = _subparsers()
    for command in ("gait", "sweep", "optimize"):
        new, old = (vars(parser.parse_args([command, flag, "0.1"])) for flag in ("--x-a0", "--xa0"))
        assert new == old and new["x_a0"] in (0.1, [[0.1]]), command
    new, old = (parser.parse_args(["optimize", flag]) for flag in ("--free-x-a0", "--free-xa0"))
    assert vars(new) == vars(old) and _search_space(new).free_x_a0


# ---------------------------------------------------------------------------- verify --arrangement
FAST_VERIFY = ["--samples", "16", "--level", "muscle-end", "--rtol", "1e-5", "--atol", "1e-7", "--method", "RK45"]


def test_verify_checks_the_arrangements_gait_and_names_it(capsys, robot):
    from biped_hill.cli.verify import format_verification
    from biped_hill.gait import muscle_layer, plan_gait
    from biped_hill.params import GaitParams, Sampling
    from biped_hill.verify import VerifySettings, verify_gait

    assert main(["verify", "--arrangement", "biarticular", "--sharing", "min-tension2", *FAST_VERIFY, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["arrangement"] == "biarticular" and out["sharing"] == "min-tension2" and len(out["muscles"]) == 12
    # the library's verification of that arrangement's gait, number for number
    result = muscle_layer(
        robot=robot,
        planned=plan_gait(robot=robot, gait=GaitParams(), sampling=Sampling(samples=16)),
        arrangement="biarticular",
    )
    settings = VerifySettings(rtol=1e-5, atol=1e-7, method="RK45")
    verification = verify_gait(robot=robot, result=result, levels=("muscle-end",), settings=settings)
    assert {k: v for k, v in out.items() if k not in ("arrangement", "sharing", "muscles", "version")} == (
        verification.to_dict()
    )
    heading = format_verification(verification, result).splitlines()[0]
    assert "arrangement biarticular (12 muscles), sharing min-tension2" in heading


@pytest.mark.parametrize("argv", [["--arrangement", "triarticular"], ["--sharing", "min-effort"]])
def test_verify_refuses_an_unknown_arrangement_or_rule_in_one_line(capsys, argv):
    with pytest.raises(SystemExit) as exc:
        main(["verify", *argv])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and argv[1] in err and argv[0] in err


def test_an_interrupt_before_the_command_starts_is_one_line_and_130(monkeypatch, capsys):
    import biped_hill.cli as cli_package

    def interrupted():
        raise KeyboardInterrupt  # a Ctrl-C while the parser's modules are imported

    monkeypatch.setattr(cli_package, "build_parser", interrupted)
    assert main(["gait"]) == 130
    assert capsys.readouterr().err == "biped-hill: interrupted\n"


def test_resume_is_offered_only_where_a_checkpoint_was_written(tmp_path):
    import argparse

    from biped_hill.cli import _resume_hint

    args = argparse.Namespace(command="sweep", resume=None, out=str(tmp_path))
    assert _resume_hint(args) == "", "interrupted before its first checkpoint: nothing to resume"
    (tmp_path / "partial").mkdir()
    (tmp_path / "partial" / "manifest.json").write_text("{}")
    assert _resume_hint(args) == f"; resume with: biped-hill sweep --resume {tmp_path}"


def _one_figure(path):  # a picklable figure job for the drawer test
    from biped_hill.figures import _pyplot

    fig = _pyplot().figure()
    fig.add_subplot().plot([0, 1], [0, 1])
    return fig


def test_figure_workers_stopped_by_the_drawer_print_no_traceback(tmp_path, capfd):
    # the command turns SIGTERM into KeyboardInterrupt; the drawer's forked workers must not
    # inherit that, or stopping an idle worker prints its traceback on the command's stderr
    from biped_hill.drawer import FigureDrawer
    from biped_hill.signals import sigterm_as_interrupt

    with sigterm_as_interrupt():
        drawer = FigureDrawer(workers=2)
        drawer.draw([("one", _one_figure, (tmp_path / "a.png",), tmp_path / "a.png")])
        assert drawer.wait()["one"].is_file()
        drawer.close()
    err = capfd.readouterr().err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err


def test_pull_only_without_tension_only_muscles_is_refused(capsys):
    assert main(["optimize", "--pull-only", "--samples", "40", "--maxiter", "1", "--popsize", "2"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pull_only" in err and "single" in err, err


def test_resume_is_offered_for_a_reproduction_whose_main_sweep_is_written(tmp_path):
    import argparse

    from biped_hill.cli import _resume_hint
    from biped_hill.params import Sampling
    from biped_hill.sweep import SweepGrid, run_sweep, write_netcdf

    args = argparse.Namespace(command="reproduce", resume=None, out=str(tmp_path))
    assert _resume_hint(args) == ""
    grid = SweepGrid.from_degrees(theta_knee=(84.0,), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0,))
    write_netcdf(run_sweep(grid, Sampling(samples=40), jobs=1).dataset, tmp_path / "sweep.nc")
    assert _resume_hint(args) == f"; resume with: biped-hill reproduce --resume {tmp_path}"
