"""Issue 27 item 9: every public edge checks the types and ranges of its inputs; a wrong one is a
ParameterError of one line naming the parameter (not an AttributeError, TypeError, ValueError or
RuntimeError from deep inside, and not a value silently accepted)."""

import numpy as np
import pytest

from biped_hill.errors import ParameterError
from biped_hill.gait import muscle_layer, plan_gait, run_gait, score_geometries
from biped_hill.muscle import GeometryBatch
from biped_hill.params import GaitParams, Geometry, Sampling
from biped_hill.search import SearchSpace
from biped_hill.sweep import SweepGrid, resume_sweep, run_sweep

S = Sampling(samples=40)
ONE = GeometryBatch(np.array([0.15]), np.radians([175.0]), np.radians([155.0]))
EMPTY = GeometryBatch(np.array([]), np.array([]), np.array([]))
GRID = SweepGrid.from_degrees(theta_knee=(84.0,), l_ex=(0.15,))


@pytest.fixture(scope="module")
def planned(robot):
    return plan_gait(robot=robot, gait=GaitParams.from_degrees(84.0), sampling=S)


def _optimize(robot, **kw):
    from biped_hill.optimize import optimize_muscles

    return optimize_muscles(robot=robot, maxiter=1, popsize=2, sampling=S, **kw)


CASES = {
    "rules": lambda r, p: run_gait(robot=r, rules={}, sampling=S),
    "rules ": lambda r, p: run_gait(robot=r, rules=True, sampling=S),
    "hill": lambda r, p: muscle_layer(robot=r, planned=p, hill="x"),
    "planned": lambda r, p: muscle_layer(robot=r, planned=None),
    "geometries": lambda r, p: score_geometries(robot=r, planned=p, geometries=Geometry()),
    "chunk": lambda r, p: score_geometries(robot=r, planned=p, geometries=ONE, chunk=0),
    "chunk ": lambda r, p: score_geometries(robot=r, planned=p, geometries=ONE, chunk=-1),
    "chunk  ": lambda r, p: score_geometries(robot=r, planned=p, geometries=ONE, chunk=1.5),
    "geometries ": lambda r, p: score_geometries(robot=r, planned=p, geometries=EMPTY),
    "hill ": lambda r, p: score_geometries(robot=r, planned=p, geometries=ONE, hill="x"),
    "rules  ": lambda r, p: score_geometries(robot=r, planned=p, geometries=ONE, rules=1),
    "planned ": lambda r, p: score_geometries(robot=r, planned=None, geometries=ONE),
    "seed": lambda r, p: _optimize(r, seed=2**40),
    "gait": lambda r, p: _optimize(r, gait=GaitParams.from_degrees(84.0, clearance=0.95)),
    "k1": lambda r, p: SearchSpace(k1=(0.0,)),
    "free_theta_knee": lambda r, p: SearchSpace(free_theta_knee=1),
    "l_ex": lambda r, p: SearchSpace(l_ex=(-1, 0.1)),
    "log10_k2": lambda r, p: SearchSpace(log10_k2=(-5, 0)),
    "slack": lambda r, p: SearchSpace(slack=(-1e3, 1e3)),
    "bogus": lambda r, p: SweepGrid.from_degrees(bogus=(1.0,)),
    "record": lambda r, p: SweepGrid.from_dict(None),
    "rules   ": lambda r, p: run_sweep(GRID, S, rules="strict", jobs=1),
    "urdf": lambda r, p: run_sweep(GRID, S, urdf=123, jobs=1),
    "checkpoint": lambda r, p: run_sweep(GRID, S, checkpoint=123, jobs=1),
    "checkpoint ": lambda r, p: run_sweep(GRID, S, checkpoint="", jobs=1),
    "checkpoint  ": lambda r, p: resume_sweep(None),
    "result": lambda r, p: __import__("biped_hill.timeseries", fromlist=["gait_dataset"]).gait_dataset("x"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_a_wrong_input_is_one_parameter_error_naming_it(robot, planned, name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # checkpoint="" must write nothing here
    with pytest.raises(ParameterError) as exc:
        CASES[name](robot, planned)
    text = str(exc.value)
    assert exc.value.name == name.strip() and "\n" not in text, text
    assert list(tmp_path.iterdir()) == [], list(tmp_path.iterdir())


def test_the_default_search_space_still_builds():
    s = SearchSpace()
    assert s.k1 == (0.0, 1e4) and s.log10_k2 == (3.0, 9.0)
