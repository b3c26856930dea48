"""The fair arrangement comparison: every row re-scored by an independent call of the gait layer,
the like-for-like row's tendons by the closed form, and "feasible" said only where the verdict is."""

import pytest

from biped_hill.actuation import arrangement, path_kinematics, tendon_stiffness
from biped_hill.analysis import FairRow
from biped_hill.errors import ParameterError
from biped_hill.gait import muscle_layer, plan_gait, run_gait
from biped_hill.params import PHYSICAL_BODY, FeasibilityRules, GaitParams, Geometry, HillParams, Sampling
from biped_hill.report import to_markdown
from biped_hill.report.comparisons import fair_arrangement_section
from biped_hill.studies import FairBudget, fair_arrangement_study

SAMPLING = Sampling(samples=50)
BUDGET = FairBudget(maxiter=1, popsize=2)
PRESET = dict(anchor="com", clearance=0.02, **PHYSICAL_BODY)  # the study plans the physical body
STRICT = FeasibilityRules(strict=True)


@pytest.fixture(scope="module")
def rows(robot):
    return fair_arrangement_study(robot, {"paper": (GaitParams(), Geometry())}, SAMPLING, BUDGET)


@pytest.mark.slow
def test_each_row_is_what_the_gait_layer_gives_for_its_parameters(robot, rows):
    kinds = [(r.arrangement, r.parameters, r.sharing) for r in rows]
    assert kinds == [
        ("single", "Table 1", "exact"),
        ("single", "optimized", "exact"),
        ("antagonist", "equal joint stiffness", "min-tension2"),
        ("antagonist", "optimized", "pull-only"),
        ("biarticular", "equal joint stiffness", "min-tension2"),
        ("biarticular", "optimized", "pull-only"),
    ], kinds
    table1 = run_gait(
        GaitParams(**PRESET), hill=HillParams(slack="muscle"), sampling=SAMPLING, robot=robot, rules=STRICT
    )
    assert rows[0].summary.cot_fh == table1.summary.cot_fh, ("Table 1 COT_Fh", rows[0].summary.cot_fh)
    assert rows[0].feasible == table1.summary.feasible
    planned = plan_gait(GaitParams(**PRESET), SAMPLING, robot=robot)
    for r in rows:
        again = muscle_layer(
            robot=robot,
            planned=planned,
            geometry=Geometry(),
            hill=r.hill,
            sampling=SAMPLING,
            rules=STRICT,
            arrangement=r.arrangement,
            sharing=r.sharing,
        ).summary
        what = f"{r.arrangement} {r.parameters}"
        assert again.cot_fh == pytest.approx(r.summary.cot_fh, rel=1e-12), (what, "COT_Fh")
        assert again.feasible == r.feasible and again.infeasible_reasons == r.summary.infeasible_reasons, what
        assert r.hill.slack == "muscle", what
        assert r.push_impulse == max(again.fh_push_impulse), (what, "push impulse")
        if r.parameters == "optimized":
            assert r.evaluations > 0 and r.searched_with in ("exact", "min-tension2"), what
    s0 = planned.plan.stance
    for r in rows:
        if r.parameters != "equal joint stiffness":
            continue
        arr = arrangement(r.arrangement, Geometry(), robot=robot)
        x_m0 = path_kinematics(robot, arr, s0.q[:1], s0.v[:1], s0.a[:1]).x_m[0]
        assert r.hill.x_a0 == pytest.approx(tuple(0.5 * x_m0), rel=1e-14), ("x_a0 of", r.arrangement)
        want = tendon_stiffness("equal-joint-stiffness", robot, r.arrangement, Geometry(), s0.q[0], HillParams())
        assert r.hill.k2 == pytest.approx(tuple(want), rel=1e-14), ("k2 of", r.arrangement)


@pytest.mark.slow
def test_the_section_calls_a_row_feasible_only_where_the_verdict_does(rows):
    md = to_markdown(fair_arrangement_section(rows, BUDGET), ".")
    lines = [line for line in md.splitlines() if line.startswith("| paper |")]
    assert len(lines) == len(rows)
    for line, r in zip(lines, rows, strict=True):
        cell = line.rstrip(" |").rsplit("|", 1)[-1].strip()
        assert (cell == "feasible") == r.feasible, (r.arrangement, r.parameters, cell)
        if not r.feasible:
            assert cell.startswith("infeasible: ") and r.summary.infeasible_reasons[0] in cell
    assert "1 generations of 2 candidates per variable" in md


def test_rows_and_budgets_are_validated():
    with pytest.raises(ParameterError, match="maxiter"):
        FairBudget(maxiter=0)
    with pytest.raises(ParameterError, match="parameters"):
        FairRow(
            gait="g", arrangement="single", n_muscles=4, parameters="tuned", sharing="exact", hill=None, summary=None
        )
