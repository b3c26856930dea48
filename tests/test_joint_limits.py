"""Issue 27 item 8: a plan that moves a joint outside the position limits its URDF declares is
infeasible, with its reason (the joint, its limits, the value and the time); the shipped model's
limits (+-3.14159 rad) are never reached by the paper's plans, so its results do not move."""

import re

import numpy as np
import pytest

from biped_hill.cli import main
from biped_hill.gait import muscle_layer, plan_gait
from biped_hill.model import default_urdf_path, load_robot
from biped_hill.params import GaitParams, Sampling

SAMPLING = Sampling(samples=60)


def _limited_urdf(tmp_path, joint="knee_1", lower=-0.1, upper=0.1):
    text = default_urdf_path().read_text()
    block = re.search(rf'<joint name="{joint}".*?</joint>', text, re.S).group(0)
    limited = re.sub(r'lower="[^"]*" upper="[^"]*"', f'lower="{lower}" upper="{upper}"', block)
    path = tmp_path / "limited.urdf"
    path.write_text(text.replace(block, limited))
    return path


def test_a_knee_limited_to_a_tenth_of_a_radian_makes_the_gait_infeasible(tmp_path):
    robot = load_robot(_limited_urdf(tmp_path))
    planned = plan_gait(robot=robot, gait=GaitParams.from_degrees(84.0), sampling=SAMPLING)
    r = muscle_layer(robot=robot, planned=planned)
    assert not r.summary.feasible
    why = [w for w in r.summary.infeasible_reasons if "URDF limits" in w]
    assert len(why) == 1 and why[0].startswith("joint knee_1 outside its URDF limits [-0.1, 0.1] rad ("), why
    q = np.concatenate([planned.plan.stance.q, planned.plan.flight.q])[:, 3]
    worst = q[np.argmax(np.abs(q))]
    assert f"{worst:.4g} rad" in why[0], (worst, why)


def test_the_shipped_model_declares_limits_the_paper_never_reaches(robot):
    for anchor in ("hip", "com"):
        for deg in (30.0, 48.0, 66.0, 84.0):
            planned = plan_gait(robot=robot, gait=GaitParams.from_degrees(deg, anchor=anchor), sampling=SAMPLING)
            assert planned.limit_reasons == (), (anchor, deg, planned.limit_reasons)


def test_joint_limit_reasons_closed_form():
    from biped_hill.feasibility import joint_limit_reasons

    t = np.array([0.0, 0.1, 0.2])
    q = np.array([[0.0, 5.0], [0.3, -2.0], [-0.2, 1.0]])
    got = joint_limit_reasons(q, t, [-0.25, -np.inf], [0.25, np.inf], ["a", "b"], ["rad", "m"])
    assert got == ["joint a outside its URDF limits [-0.25, 0.25] rad (0.3 rad = 17.19 deg at t = 0.1000 s)"], got
    assert joint_limit_reasons(q, t, [-0.3, -5.0], [0.3, 5.0], ["a", "b"], ["rad", "m"]) == []  # at the limit


@pytest.mark.parametrize("command", ["gait", pytest.param("sweep", marks=pytest.mark.slow)])
def test_the_command_line_reports_it(tmp_path, capsys, command):
    urdf = _limited_urdf(tmp_path)
    args = ["--urdf", str(urdf), "--samples", "40", "--theta-knee", "84"]
    if command == "sweep":
        args += ["--l-ex", "0.15", "--out", str(tmp_path / "s"), "--jobs", "1", "-q"]
    rc = main([command, *args])
    out, err = capsys.readouterr()
    assert rc == 0, err
    if command == "gait":
        assert "feasible: NO" in out and "joint knee_1 outside its URDF limits" in out, out
    else:
        assert "0 feasible" in err + out, err + out
        csv = (tmp_path / "s" / "sweep.csv").read_text()
        assert "joint knee_1 outside its URDF limits" in csv
