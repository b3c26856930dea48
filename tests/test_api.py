"""The public API: names in biped_hill, short representations, load_robot's sources."""

import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

import biped_hill
from biped_hill.errors import ModelError
from biped_hill.model import default_urdf_path


def test_every_public_name_is_importable_from_the_package():
    assert set(biped_hill.__all__) >= {
        "run_gait",
        "plan_gait",
        "muscle_layer",
        "run_sweep",
        "GaitParams",
        "Geometry",
        "HillParams",
        "Sampling",
        "TemplateParams",
        "load_robot",
        "verify_gait",
        "optimize_muscles",
        "replay",
        "export_html",
    }
    for name in biped_hill.__all__:
        value = getattr(biped_hill, name)
        assert not isinstance(value, type(sys)), f"biped_hill.{name} is a module"
        if name != "__version__":
            assert value.__doc__, f"biped_hill.{name} has no docstring"


def test_replay_stays_the_function_after_its_module_is_imported():
    code = "import biped_hill.replay; import biped_hill; from biped_hill.replay import replay_frames; " + (
        "assert callable(biped_hill.replay) and biped_hill.replay.__name__ == 'replay', biped_hill.replay"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr


def test_importing_the_package_imports_no_heavy_optional_part():
    heavy = "('matplotlib', 'meshcat', 'dask', 'scipy')"
    code = f"import sys, biped_hill; print(sorted(m for m in {heavy} if m in sys.modules))"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == "[]", proc.stdout + proc.stderr


def test_results_have_a_short_repr_and_an_html_view(result, robot):
    text = repr(result)
    assert len(text) < 400 and text.startswith("GaitResult(") and "cot_fh=" in text and "feasible=True" in text
    assert f"{result.summary.cot_fh:.4f}" in text
    page = result._repr_html_()
    assert page.startswith("<table>") and "cot_fh" in page and len(page) < 2000
    planned = biped_hill.plan_gait(robot=robot, gait=result.gait, sampling=result.sampling)
    assert len(repr(planned)) < 400 and "cot_pmb=" in repr(planned)


def test_sweep_and_verification_reprs_are_short(robot):
    grid = biped_hill.SweepGrid.from_degrees(
        theta_knee=(84.0,), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0,)
    )
    sweep = biped_hill.run_sweep(grid, biped_hill.Sampling(samples=60), jobs=1)
    assert repr(sweep).startswith("SweepResult(gaits=1, feasible=1") and len(repr(sweep)) < 400
    assert "<table>" in sweep._repr_html_()
    r = biped_hill.run_gait(sampling=biped_hill.Sampling(samples=60), robot=robot)
    v = biped_hill.verify_gait(robot=robot, result=r, levels=("muscle-end",))
    assert repr(v).startswith("Verification(passed=") and len(repr(v)) < 300


def test_load_robot_takes_a_model_a_wrapper_or_a_path(robot):
    wrapper = pin.RobotWrapper.BuildFromURDF(str(default_urdf_path()))
    from_wrapper = biped_hill.load_robot(wrapper)
    from_model = biped_hill.load_robot(wrapper.model)
    from_path = biped_hill.load_robot(str(default_urdf_path()))
    for r in (from_wrapper, from_model, from_path):
        assert r.mass == pytest.approx(robot.mass, rel=1e-15) and r.toe_ids == robot.toe_ids
    assert from_wrapper.visual_model is wrapper.visual_model and from_wrapper.visuals().ngeoms == 7
    assert from_model.urdf_path is None and from_model.model is not wrapper.model  # a copy
    assert biped_hill.load_robot(robot) is robot
    sampling = biped_hill.Sampling(samples=60)
    a = biped_hill.run_gait(sampling=sampling, robot=from_model).summary.cot_fh
    b = biped_hill.run_gait(sampling=sampling, robot=robot).summary.cot_fh
    assert a == b
    with pytest.raises(ModelError, match="no visual geometry"):
        from_model.visuals()


def test_load_robot_checks_a_model_in_memory():
    model = pin.buildModelFromUrdf(str(default_urdf_path()))
    model.inertias[2].mass = 0.0
    with pytest.raises(ModelError, match=r"model 'biped5': link .* has mass 0"):
        biped_hill.load_robot(model)
    with pytest.raises(ModelError, match="expected a URDF path, a pin.Model or a RobotWrapper, got int"):
        biped_hill.load_robot(3)
    assert np.isfinite(biped_hill.load_robot(pin.buildModelFromUrdf(str(default_urdf_path()))).mass)


def test_reproduce_takes_a_urdf_and_refuses_a_bad_one_before_any_work(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "biped_hill", "reproduce", "--out", str(tmp_path / "o"), "--urdf", "/nonexistent.urdf"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and "/nonexistent.urdf: no such file" in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and not (tmp_path / "o").exists()
