"""Optimizer variables that cannot change the objective are flagged, never silently searched.

Each flag is checked against an independent route: the evaluator's cost at two values of the
flagged variable is the same bit for bit, and at two values of a variable that is not flagged
it differs.
"""

import math

import numpy as np
import pytest

from biped_hill.muscle import HillBatch
from biped_hill.optimize import InertVariableWarning, MuscleEvaluator, SearchSpace, inert_variables, optimize_muscles
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling

SAMPLING = Sampling(samples=80)


def _cost(ev, geometry=None, k2=3e4) -> float:
    one = lambda v: np.array([[v]])  # noqa: E731  (P = 1 set, shared by the muscles)
    batch = HillBatch(k1=one(1e3), k2=one(k2), c1=one(10.0), x_a0=one(0.05))
    return float(ev.evaluate(batch, geometry=geometry).cost[0])


@pytest.mark.parametrize("name", ["single", "antagonist", "biarticular"])
def test_extension_angles_are_flagged_exactly_where_they_move_no_site(robot, name):
    space = SearchSpace(free_geometry=True)
    lines = inert_variables(space, HillParams(), arrangement=name, robot=robot)
    ev = MuscleEvaluator(robot, GaitParams(), Geometry(), SAMPLING, arrangement=name)
    base = _cost(ev)
    for field in ("theta_ex_knee", "theta_ex_hip", "l_ex"):
        moved = Geometry(**{field: 0.9 * getattr(Geometry(), field)})
        same = _cost(ev, moved) == base
        flagged = any(field in line for line in lines)
        assert flagged == same, f"{name}: {field} flagged {flagged}, COT_Fh unchanged by it {same}: {lines}"
    assert (name != "single") == bool(lines), lines


def test_hill_parameters_are_flagged_at_the_muscle_ends_and_joints_unless_the_sharing_reads_them(robot):
    space = SearchSpace()
    for level in ("joint", "muscle_end"):
        lines = inert_variables(space, HillParams(), "work", level, robot=robot)
        assert len(lines) == 1 and "k1, k2" in lines[0] and level in lines[0], lines
        ev = MuscleEvaluator(robot, GaitParams(), Geometry(), SAMPLING, cost_level=level)
        a, b = _cost(ev, k2=3e4), _cost(ev, k2=3e6)
        assert a == b, f"COT at the {level} level moved with k2: {a} vs {b}"
    assert inert_variables(space, HillParams(), "work", "contractile", robot=robot) == []
    ev = MuscleEvaluator(robot, GaitParams(), Geometry(), SAMPLING)
    assert _cost(ev, k2=3e4) != _cost(ev, k2=3e6), "COT_Fh did not move with k2"
    pull = inert_variables(space, HillParams(), "work", "muscle_end", arrangement="antagonist", sharing="pull-only")
    assert pull == [], f"pull-only reads the Hill parameters: nothing is inert at the muscle ends, got {pull}"
    joint = inert_variables(SearchSpace(free_geometry=True), HillParams(), "work", "joint", robot=robot)
    assert any("l_ex, theta_ex_knee, theta_ex_hip" in line for line in joint), joint


def test_the_search_warns_of_inert_extension_angles(robot):
    space = SearchSpace(free=("theta_ex_hip",), log10_k2=(4.0, 5.0))
    gait = GaitParams(theta_knee=math.radians(84.0))
    with pytest.warns(InertVariableWarning, match="theta_ex_hip cannot change anything under the antagonist"):
        optimize_muscles(
            gait,
            Geometry(),
            HillParams(x_a0=0.05),
            robot=robot,
            space=space,
            sampling=SAMPLING,
            maxiter=1,
            popsize=2,
            arrangement="antagonist",
        )


@pytest.mark.slow
def test_the_optimize_command_prints_the_flag(capsys):
    from biped_hill.cli import main

    args = ["optimize", "--arrangement", "biarticular", "--x-a0", "0.05", "--free-geometry", "--samples", "40"]
    assert main(args + ["--maxiter", "1", "--popsize", "2", "--json"]) == 0
    err = capsys.readouterr().err
    assert "theta_ex_knee, theta_ex_hip cannot change anything under the biarticular arrangement" in err, err
