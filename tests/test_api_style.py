"""The public functions read alike: main inputs first, ``robot`` an optional keyword (the shipped
model by default); results print short; from_degrees takes the fields' names."""

import inspect
import math
import re

import pytest

import biped_hill
from biped_hill import GaitParams, Geometry, Sampling
from biped_hill.errors import ParameterError

SMALL = Sampling(samples=40)

# each public function that takes the model, and its main inputs (positional or by name)
TAKES_ROBOT = {
    "run_gait": ("gait", "geometry", "hill", "sampling"),
    "plan_gait": ("gait", "sampling"),
    "muscle_layer": ("planned", "geometry", "hill", "sampling"),
    "arrangement": ("name", "geometry", "sites"),
    "verify_gait": ("result",),
    "optimize_muscles": ("gait", "geometry", "hill"),
    "replay": ("result",),
    "export_html": ("result", "path"),
}


@pytest.mark.parametrize("name", sorted(TAKES_ROBOT))
def test_robot_is_an_optional_keyword_after_the_main_inputs(name):
    params = inspect.signature(getattr(biped_hill, name)).parameters
    robot = params["robot"]
    assert robot.kind is inspect.Parameter.KEYWORD_ONLY and robot.default is None, f"{name}: robot {robot}"
    positional = [p.name for p in params.values() if p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD]
    assert tuple(positional) == TAKES_ROBOT[name], f"{name}: positional parameters {positional}"


def test_export_movie_reads_like_export_html():
    from biped_hill.replay import export_movie

    robot = inspect.signature(export_movie).parameters["robot"]
    assert robot.kind is inspect.Parameter.KEYWORD_ONLY and robot.default is None


def test_every_function_runs_without_a_robot_and_matches_a_given_one():
    robot = biped_hill.load_robot()
    planned = biped_hill.plan_gait(GaitParams(), SMALL)
    given = biped_hill.plan_gait(GaitParams(), SMALL, robot=robot)
    assert planned.plan.stance.q.tolist() == given.plan.stance.q.tolist(), "plan: shipped default vs given model"
    r = biped_hill.muscle_layer(planned, Geometry(), sampling=SMALL)
    same = biped_hill.run_gait(sampling=SMALL, robot=robot)
    assert r.summary.cot_fh == same.summary.cot_fh, "COT_Fh: muscle_layer without robot vs run_gait with it"
    assert len(biped_hill.arrangement("biarticular")) == 12
    v = biped_hill.verify_gait(r, levels=("muscle-end",))
    assert v.levels["muscle-end"].tracks_plan


def test_a_robot_that_is_not_one_is_one_line_naming_robot():
    with pytest.raises(ParameterError, match=r"^robot = .*must be a Robot"):
        biped_hill.plan_gait(robot="biped5.urdf")
    with pytest.raises(ParameterError, match=r"^gait = .*must be a GaitParams"):
        biped_hill.plan_gait(biped_hill.load_robot())  # the old positional robot: named, not deep


def test_from_degrees_takes_the_fields_names():
    assert GaitParams.from_degrees(theta_knee=84) == GaitParams.from_degrees(84.0) == GaitParams()
    assert GaitParams.from_degrees(theta_knee=66, anchor="com").theta_knee == pytest.approx(math.radians(66))
    assert Geometry.from_degrees(l_ex=0.15, theta_ex_knee=175, theta_ex_hip=155) == Geometry()
    assert Geometry.from_degrees(0.2, 165.0, 155.0).theta_ex_knee == pytest.approx(math.radians(165))


def test_large_results_print_short():
    r = biped_hill.run_gait(sampling=SMALL)
    records = {
        "Summary": r.summary,
        "Trajectory": r.plan.stance,
        "Robot": biped_hill.load_robot(),
        "Plan": r.plan,
        "StepDynamics": r.dynamics,
        "PhaseMuscles": r.stance,
        "MuscleForces": r.stance.forces,
        "Sharing": r.shares[0],
        "Verdict": r.verdict,
        "Costs": r.costs,
        "EnergyBudget": r.energy_budget,
        "Arrangement": r.arrangement,
    }
    for name, record in records.items():
        text = repr(record)
        assert text.startswith(f"{name}(") and len(text) < 300, f"repr of {name}: {len(text)} characters"
        assert "array([" not in text, f"repr of {name} prints array values"
    assert f"cot_fh={r.summary.cot_fh:.6g}" in repr(r.summary) and "feasible=True" in repr(r.summary)
    assert repr(r.plan.stance).startswith("Trajectory(samples=40, t=0..")
    assert "biped5.urdf" in repr(biped_hill.load_robot())


def test_muscle_optimum_prints_short():
    opt = biped_hill.optimize_muscles(sampling=Sampling(samples=30), maxiter=1, popsize=2)
    text = repr(opt)
    assert text.startswith("MuscleOptimum(k1=") and len(text) < 300 and f"cot_fh={opt.cot_fh:.4f}" in text


def test_replay_waits_as_long_as_the_command_by_default():
    from biped_hill.cli.parser import build_parser
    from biped_hill.params import WAIT_FOR_VIEWER

    wait = inspect.signature(biped_hill.replay).parameters["wait_for_viewer"].default
    cli = build_parser().parse_args(["replay"]).wait
    assert wait == cli == WAIT_FOR_VIEWER


def test_replay_prints_its_url_and_stops_its_server(capsys):
    pytest.importorskip("meshcat")
    r = biped_hill.run_gait(sampling=SMALL)
    frames = biped_hill.replay(r, wait_for_viewer=0, speed=8.0)
    out = capsys.readouterr().out
    assert re.search(r"^Meshcat viewer: http://127\.0\.0\.1:\d+/static/", out, re.M), out
    assert frames is not None and frames.duration > 0
