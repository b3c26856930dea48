"""The tendon rule of equal joint rotational stiffness, against its closed form with moment arms
taken by central differences of the muscle lengths (an independent route to R = dx_m/dq)."""

import json

import numpy as np
import pytest

from biped_hill.actuation import arrangement, path_kinematics, tendon_stiffness, with_tendon_rule
from biped_hill.actuation.tendons import check_tendon_rule
from biped_hill.errors import ParameterError
from biped_hill.gait import plan_gait
from biped_hill.model import JOINTS
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling

SAMPLING = Sampling(samples=60)
H = 1e-6  # rad, the central difference's step


@pytest.fixture(scope="module")
def posture(robot):
    """The planned step's first instant: the rule's reference posture."""
    return plan_gait(GaitParams(), SAMPLING, robot=robot)


def _arms_by_differences(robot, name, geometry, q0) -> np.ndarray:
    """(m, 4) dx_m/dq of the joint coordinates by central differences of the muscle lengths."""
    arr = arrangement(name, geometry, robot=robot)
    cols = []
    for k in range(JOINTS.start, JOINTS.stop):
        qs = np.array([q0, q0])
        qs[0, k] += H
        qs[1, k] -= H
        x = path_kinematics(robot, arr, qs, np.zeros_like(qs), np.zeros_like(qs)).x_m
        cols.append((x[0] - x[1]) / (2 * H))
    return np.stack(cols, axis=1)


@pytest.mark.parametrize("name", ["antagonist", "biarticular"])
@pytest.mark.parametrize("k2", [3e4, (2e4, 5e4, 8e4, 1e5)])
def test_each_muscle_gives_its_joints_the_single_arrangements_rotational_stiffness(robot, posture, name, k2):
    geo = Geometry.from_degrees(0.12, 170.0, 160.0)
    q0 = posture.plan.stance.q[0]
    hill = HillParams(k2=k2)
    got = tendon_stiffness("equal-joint-stiffness", robot, name, geo, q0, hill)
    Rs = _arms_by_differences(robot, "single", geo, q0)
    K = np.sum(np.asarray(hill.arrays(4)["k2"])[:, None] * Rs**2, axis=0)  # per joint, N m/rad
    R = _arms_by_differences(robot, name, geo, q0)
    names = arrangement(name, geo, robot=robot).names
    for i, muscle in enumerate(names):
        spans = np.abs(R[i]) > 1e-9
        norm2 = float(np.sum(R[i] ** 2))
        want = float(np.sum(R[i] ** 2 * K)) / norm2  # one joint: K_j; two: the r^2-weighted mean
        if spans.sum() == 1:
            want_single = float(K[spans][0])
            assert want == pytest.approx(want_single, rel=1e-12)
        assert got[i] * norm2 == pytest.approx(want, rel=1e-6), (
            f"{name} {muscle}: k2 |r|^2 = {got[i] * norm2:.6g} N m/rad, expected {want:.6g} (joints {spans})"
        )


def test_the_rule_is_the_identity_for_the_paper_muscles_and_table1_changes_nothing(robot, posture):
    hill = HillParams(k2=(2e4, 5e4, 8e4, 1e5))
    q0 = posture.plan.stance.q[0]
    np.testing.assert_array_equal(
        tendon_stiffness("equal-joint-stiffness", robot, "single", Geometry(), q0, hill), hill.k2
    )
    same = with_tendon_rule(
        "equal-joint-stiffness", robot=robot, planned=posture, geometry=Geometry(), hill=hill, arrangement_name="single"
    )
    assert same is hill
    table1 = with_tendon_rule(
        "table1", robot=robot, planned=posture, geometry=Geometry(), hill=hill, arrangement_name="antagonist"
    )
    assert table1 is hill
    with pytest.raises(ParameterError, match="tendon"):
        check_tendon_rule("stiff")


def test_gait_command_takes_the_rule(capsys):
    from biped_hill.cli import main

    base = ["gait", "--arrangement", "antagonist", "--x-a0", "0.05", "--samples", "60", "--json"]
    assert main(base + ["--tendon", "equal-joint-stiffness"]) == 0
    ruled = json.loads(capsys.readouterr().out)
    assert main(base) == 0
    table1 = json.loads(capsys.readouterr().out)
    k2 = ruled["inputs"]["k2"]
    assert isinstance(k2, list) and len(k2) == 8 and len(set(k2)) == 8, k2
    assert ruled["cot_f"] == table1["cot_f"], "the tendon rule moved the muscle-end cost"
    assert ruled["cot_fh"] != table1["cot_fh"], "the tendon rule changed no contractile cost"
