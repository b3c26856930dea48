"""The baseline of issue 15's speed targets is honest: scripts/numpy_sweep.py, an independent NumPy
implementation of the default sweep's compute, gives the package's numbers for all 108 gaits."""

import ast
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "numpy_sweep.py"


@pytest.fixture(scope="module")
def numpy_sweep():
    spec = importlib.util.spec_from_file_location("numpy_sweep", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules["numpy_sweep"] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    yield module
    sys.modules.pop("numpy_sweep", None)


def test_baseline_does_not_use_the_package():
    """Only the comparison (package_sweep) imports biped_hill; nothing imports pinocchio."""
    tree = ast.parse(SCRIPT.read_text())
    comparison = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "package_sweep")
    inside = {id(n) for n in ast.walk(comparison)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import | ast.ImportFrom):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            for name in names:
                assert not name.startswith("pinocchio"), name
                assert not name.startswith("biped_hill") or id(node) in inside, name


def test_baseline_template_meets_the_model_sanity_values(numpy_sweep):
    tpl = numpy_sweep.solve_template()
    # MODEL.md section 5: a2, a1, a0, t_s, t_f, L for the defaults
    got = (*tpl.a, tpl.t_stance, tpl.t_flight, tpl.step_length)
    want = (-2.47587, 0.703651, 0.728590, 0.201369, 0.101937, 0.885654)
    np.testing.assert_allclose(got, want, rtol=5e-6)


def test_baseline_agrees_with_run_sweep_on_the_108_gaits(numpy_sweep):
    grid = numpy_sweep.Grid()
    mine = numpy_sweep.compute(grid, samples=400)
    theirs = numpy_sweep.package_sweep(grid, samples=400, jobs=1)
    assert mine["COT_F"].shape == (4, 3, 3, 3)
    agree = numpy_sweep.agreement(mine, theirs)
    assert agree["feasible_mismatches"] == 0
    assert 0 < int(mine["feasible"].sum()) < 108  # both verdicts occur on the grid
    for key in ("F_max", "COT_F", "COT_Fh"):
        assert agree[key] < 1e-6, (key, agree[key])
    # COT_F depends on theta_knee alone (MODEL.md section 7), in the baseline too
    spread = mine["COT_F"].reshape(4, -1)
    np.testing.assert_allclose(spread, spread[:, :1] * np.ones_like(spread), rtol=1e-12)


def test_separable_scoring_gives_the_same_gaits(numpy_sweep):
    """Each muscle scored once per distinct (L_ex, angle) pair gives every gait's numbers."""
    grid = numpy_sweep.Grid(l_ex=(0.1, 0.2), theta_ex_knee=(150.0, 165.0, 180.0), theta_ex_hip=(155.0, 175.0))
    plain = numpy_sweep.compute(grid, samples=60)
    separable = numpy_sweep.compute(grid, samples=60, separable=True)
    np.testing.assert_array_equal(plain["feasible"], separable["feasible"])
    for key in ("F_max", "COT_F", "COT_Fh"):
        np.testing.assert_allclose(separable[key], plain[key], rtol=1e-13)
