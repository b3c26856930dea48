"""The Hill sign convention: "physical" (tension positive) and "paper" (its F = -T fed to eqs. 7-9).

The oracle is the paper's equations written out here, literally, from the plan's tensions:
x_a from the series spring, dx_a/dt by numerical differentiation of that x_a (not the code's
analytic rate), F_h from the force balance, and the work integral by the trapezoidal rule.
"""

import dataclasses
import json
import math

import numpy as np
import pytest

from biped_hill.cli import main
from biped_hill.errors import ParameterError
from biped_hill.gait import run_gait
from biped_hill.muscle import HillBatch
from biped_hill.optimize import MuscleEvaluator
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling
from biped_hill.sweep import SweepGrid, run_sweep
from biped_hill.verify import verify_gait

from conftest import assert_close

G = 9.81
MASS = 66.0


@pytest.fixture(scope="module")
def paper(robot):
    return run_gait(hill=HillParams(convention="paper"), robot=robot)


def _literal_paper_cot_fh(result, k1=1e3, k2=3e4, c1=10.0, x_a0=0.25):
    """COT_Fh of the paper's eqs. (7)-(9) fed F = -T, evaluated independently of the package."""
    phases = [(result.plan.stance.t, result.stance), (result.plan.flight.t, result.flight)]
    first = result.stance.forces
    f0 = -first.tension[0]
    x_b0 = first.kinematics.x_m[0] - x_a0 - f0 / k2  # (4,)
    work = 0.0
    for t, pm in phases:
        force = -pm.forces.tension  # the paper's F of eq. (2)
        x_a = pm.forces.kinematics.x_m - x_b0 - force / k2  # eq. (7): F = k2 (x_m - x_a - x_b0)
        dx_a = np.gradient(x_a, t, axis=0, edge_order=2)
        f_h = force - k1 * (x_a - x_a0) - c1 * dx_a  # eq. (8)
        power = np.abs(f_h * dx_a)
        work += float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)[:, None]))
    return work / (MASS * G * result.summary.step_length), x_b0


def test_paper_convention_matches_the_literal_equations(result, paper):
    cot_fh, x_b0 = _literal_paper_cot_fh(paper)
    assert paper.summary.cot_fh == pytest.approx(cot_fh, rel=0.01), "COT_Fh, paper convention, vs literal eqs."
    assert_close(paper.x_b0, x_b0, 1e-12, "slack lengths x_b0 = x_m(0) - x_a0 - F(0)/k2")
    # the muscle ends do not depend on the Hill model
    assert paper.summary.cot_f == result.summary.cot_f
    assert paper.summary.peak_tension == result.summary.peak_tension
    # and the two conventions differ where the paper says they do
    assert paper.summary.cot_fh > 1.5 * result.summary.cot_fh
    assert paper.summary.peak_fh[0] < 0 < result.summary.peak_fh[0]  # the paper's sign: F_h,1 = -3478 N


def test_physical_convention_is_the_literal_tension_positive_law(result):
    """The same oracle with F = +T gives the default model's COT_Fh (1 %)."""
    phases = [(result.plan.stance.t, result.stance), (result.plan.flight.t, result.flight)]
    x_b0 = result.stance.forces.kinematics.x_m[0] - 0.25 - result.stance.forces.tension[0] / 3e4
    work = 0.0
    for t, pm in phases:
        x_a = pm.forces.kinematics.x_m - x_b0 - pm.forces.tension / 3e4
        dx_a = np.gradient(x_a, t, axis=0, edge_order=2)
        power = np.abs((pm.forces.tension - 1e3 * (x_a - 0.25) - 10.0 * dx_a) * dx_a)
        work += float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)[:, None]))
    assert result.summary.cot_fh == pytest.approx(work / (MASS * G * result.summary.step_length), rel=0.01)


@pytest.mark.parametrize("convention", ["physical", "paper"])
def test_stiff_tendon_limit_is_the_bare_actuator_in_both_conventions(robot, convention):
    """k1 = c1 = 0, k2 -> infinity: F_h -> s T, x_a -> x_m - x_b0, COT_Fh -> COT_F."""
    gaps = []
    for k2 in (1e6, 1e8, 1e10):
        r = run_gait(hill=HillParams(k1=0.0, k2=k2, c1=0.0, convention=convention), robot=robot)
        sign = r.hill.force_sign
        for name in ("stance", "flight"):
            pm = getattr(r, name)
            assert_close(pm.contractile.f_h, sign * pm.forces.tension, 1e-9, f"F_h = s T ({name}, k2 {k2:g})")
            x_a = pm.forces.kinematics.x_m - r.x_b0
            assert_close(pm.contractile.x_a, x_a, 5e3 / k2, f"x_a -> x_m - x_b0 ({name}, k2 {k2:g})")
        gaps.append(abs(r.summary.cot_fh - r.summary.cot_f) / r.summary.cot_f)
    assert gaps[-1] < 1e-4, gaps
    assert gaps[0] > gaps[1] > gaps[2], f"COT_Fh does not converge to COT_F as k2 grows: {gaps}"


def test_verification_follows_the_convention(robot, paper):
    """The contractile level simulates the muscle state of the chosen convention: it reproduces the
    paper-convention plan, and fails when the same inputs are read with the other convention."""
    ok = verify_gait(robot=robot, result=paper, levels="contractile")
    assert ok.passed, ok.levels["contractile"].max_angle_error_flight
    swapped = dataclasses.replace(paper, hill=dataclasses.replace(paper.hill, convention="physical"))
    wrong = verify_gait(robot=robot, result=swapped, levels="contractile").levels["contractile"]
    assert not wrong.passed
    assert max(wrong.max_angle_error_stance, wrong.max_angle_error_flight) > 0.01


def test_fast_optimizer_path_follows_the_convention(robot, paper):
    ev = MuscleEvaluator(robot, GaitParams(), Geometry(), Sampling())
    one = lambda a: np.full((1, 4), a)  # noqa: E731
    e = ev.evaluate(HillBatch(k1=one(1e3), k2=one(3e4), c1=one(10.0), x_a0=one(0.25), convention="paper"))
    assert e.cot_fh[0] == pytest.approx(paper.summary.cot_fh, rel=1e-12)
    assert e.f_max_fh[0] == pytest.approx(np.max(np.abs(paper.summary.peak_fh)), rel=1e-12)
    assert (
        HillBatch(k1=one(1e3), k2=one(3e4), c1=one(10.0), x_a0=one(0.25), convention="paper").params(0).convention
        == "paper"
    )


def test_bad_convention_is_a_parameter_error():
    with pytest.raises(ParameterError, match="convention"):
        HillParams(convention="tension")
    with pytest.raises(ParameterError, match="convention"):
        SweepGrid(hill_convention=None)


def test_sweep_records_the_convention(robot):
    grid = dict(theta_knee=(84.0,), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0, 165.0))
    sampling = Sampling(samples=120)
    phys = run_sweep(SweepGrid.from_degrees(**grid), sampling, jobs=1)
    pap = run_sweep(SweepGrid.from_degrees(**grid, hill_convention="paper"), sampling, jobs=1)
    assert pap.dataset.attrs["hill_convention"] == "paper"
    assert json.loads(pap.dataset.attrs["grid"])["hill_convention"] == "paper"
    assert pap.optimum.hill_convention == "paper" and pap.optimum.params()[2].convention == "paper"
    np.testing.assert_array_equal(pap.dataset.COT_F.values, phys.dataset.COT_F.values)
    single = run_gait(
        GaitParams.from_degrees(84.0),
        Geometry.from_degrees(0.15, 175.0, 165.0),
        HillParams(convention="paper"),
        sampling,
        robot=robot,
    )
    got = float(pap.dataset.COT_Fh.sel(theta_ex_hip=165.0).values.ravel()[0])
    assert got == pytest.approx(single.summary.cot_fh, rel=1e-12)


def test_cli_gait_and_sweep_take_the_convention(capsys, tmp_path, result, paper):
    assert main(["gait", "--hill-convention", "paper", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["cot_f"] == pytest.approx(result.summary.cot_f, rel=1e-12)
    assert out["cot_fh"] == pytest.approx(paper.summary.cot_fh, rel=1e-12)
    assert out["inputs"]["convention"] == "paper"
    args = ["sweep", "--out", str(tmp_path), "--theta-knee", "84", "--l-ex", "0.15", "--samples", "60"]
    assert main(args + ["--hill-convention", "paper", "--json", "--jobs", "1"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["optimum"]["hill_convention"] == "paper"
    assert out["optimum"]["cot_fh"] > 0


def _count_by_loop(v, ok):
    """Rises, falls and flat steps down the first axis of v (n, k), both neighbours ok: the oracle."""
    from biped_hill.analysis import FLAT_TOL

    rises = falls = flat = 0
    for j in range(v.shape[1]):
        for i in range(v.shape[0] - 1):
            if not (ok[i, j] and ok[i + 1, j]):
                continue
            d = v[i + 1, j] - v[i, j]
            if abs(d) <= FLAT_TOL * max(abs(v[i, j]), abs(v[i + 1, j])):
                flat += 1
            elif d > 0:
                rises += 1
            else:
                falls += 1
    return rises, falls, flat


def test_count_steps_against_a_loop():
    from biped_hill.analysis import FLAT_TOL, count_steps

    rng = np.random.default_rng(4)
    v = rng.normal(size=(7, 5)) * 10
    v[3, 2] = v[2, 2] * (1 + FLAT_TOL / 2)  # a flat step
    ok = rng.random((7, 5)) > 0.2
    counts = _count_by_loop(v, ok)
    assert count_steps(v, ok) == counts
    assert counts[2] >= 1


def test_faster_fraction_is_a_time_fraction():
    from biped_hill.analysis import faster_fraction

    t = np.linspace(0.0, 1.0, 1001)
    assert faster_fraction(t, np.where(t < 0.25, 2.0, 0.5), np.ones_like(t)) == pytest.approx(0.25, abs=1e-3)


def test_convention_study_names_the_convention_the_paper_matches(robot):
    from biped_hill.analysis import hill_facts
    from biped_hill.report import convention_study

    sampling = Sampling(samples=120)
    cmp = convention_study(robot, sampling)
    assert cmp.consistent == "paper", cmp.counts
    assert cmp.counts["paper"] > cmp.counts["physical"]
    for name in ("physical", "paper"):
        facts = hill_facts(run_gait(hill=HillParams(convention=name), sampling=sampling, robot=robot))
        assert cmp.facts[name] == facts
    assert cmp.facts["paper"].faster_fraction > 0.9 > cmp.facts["physical"].faster_fraction
    assert cmp.claims["paper"].holds and not cmp.claims["physical"].holds
    assert cmp.optimum_facts == {}  # no sweep optima given
    from biped_hill.sweep import Optimum

    tk, knee, hip = (math.radians(d) for d in (66.0, 165.0, 155.0))
    best = Optimum(tk, 0.2, knee, hip, 1e3, 3e4, 10.0, 0.25, 0.0, 0.0, 0.0, hill_convention="paper")
    with_optimum = convention_study(robot, sampling, optima={"paper": best})
    at = run_gait(
        GaitParams.from_degrees(66.0),
        Geometry.from_degrees(0.2, 165.0, 155.0),
        HillParams(convention="paper"),
        sampling,
        robot=robot,
    )
    assert with_optimum.optimum_facts["paper"] == hill_facts(at)


def test_trend_counts_against_an_independent_count_in_any_dim_order(robot):
    """Count the pairs along theta_knee with a plain loop over the grid points, and with the data set's
    variables transposed into other dim orders."""
    from biped_hill.analysis import check_trends, monotone_trend

    ds = run_sweep(
        SweepGrid.from_degrees(theta_knee=(30.0, 48.0, 66.0, 84.0), theta_ex_hip=(155.0,)), Sampling(samples=80), jobs=1
    ).dataset
    f = ds.F_max.transpose("theta_knee", ...)
    ok = (ds.feasible & (ds.error == "") & np.isfinite(ds.COT_Fh)).transpose(*f.dims)
    v, o = f.values.reshape(4, -1), ok.values.reshape(4, -1)
    t = monotone_trend(ds, "F_max", "theta_knee", -1, "x")
    assert (t.rises, t.falls, t.flat) == _count_by_loop(v, o)
    shuffled = ds.copy()
    shuffled["F_max"] = ds.F_max.transpose(*ds.F_max.dims[::-1])
    shuffled["feasible"] = ds.feasible.transpose("L_ex", ...)
    assert [(x.rises, x.falls, x.flat) for x in check_trends(shuffled)] == [
        (x.rises, x.falls, x.flat) for x in check_trends(ds)
    ]


def test_an_interrupted_sweep_from_before_the_convention_option_resumes(tmp_path):
    from biped_hill.sweep import PARTIAL, resume_sweep

    grid = SweepGrid.from_degrees(theta_knee=(84.0, 66.0), l_ex=(0.15,), theta_ex_knee=(175.0,), theta_ex_hip=(155.0,))
    folder = tmp_path / PARTIAL
    whole = run_sweep(grid, Sampling(samples=60), jobs=1, checkpoint=folder)
    manifest = json.loads((folder / "manifest.json").read_text())
    del manifest["grid"]["hill_convention"]  # as an earlier version wrote it
    (folder / "manifest.json").write_text(json.dumps(manifest))
    sorted(folder.glob("task-*.npz"))[-1].unlink()
    resumed = resume_sweep(folder, jobs=1)
    np.testing.assert_array_equal(resumed.dataset.COT_Fh.values, whole.dataset.COT_Fh.values)
    assert resumed.dataset.attrs["hill_convention"] == "physical"


def test_trends_of_a_sweep_with_no_computed_gait_are_not_testable():
    import warnings

    from biped_hill.analysis import check_trends

    ds = run_sweep(
        SweepGrid.from_degrees(theta_knee=(84.0, 66.0), l_ex=(0.15,)), Sampling(samples=40), jobs=1
    ).dataset.copy(deep=True)
    for var in ("COT_F", "COT_Fh", "F_max"):
        ds[var] = ds[var] * np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        trends = {t.claim: t.verdict for t in check_trends(ds)}
    assert trends["COT_F depends on theta_knee alone"] == "not testable"
    assert trends["COT_F falls with theta_knee"] == "not testable"
