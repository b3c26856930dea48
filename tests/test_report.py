"""Figures, the report and the reproduce / sweep commands."""

import json

import numpy as np
import pytest

from biped_hill import figures as F
from biped_hill.analysis import check_trends, grid_statistics
from biped_hill.cli import main
from biped_hill.paper import TABLE2
from biped_hill.params import Sampling
from biped_hill.reproduce import reproduce
from biped_hill.sweep import SweepGrid, run_sweep

SAMPLING = Sampling(samples=120)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    return reproduce(out, SweepGrid(), SAMPLING, jobs=2), out


@pytest.mark.slow
def test_every_file_is_written_and_non_empty(study):
    rep, out = study
    names = ["report.md", "report.html", "optimum.json"]
    names += [
        f"sweep{s}.{ext}" for s in ("", "_com", "_paper", "_com_paper", "_physical") for ext in ("nc", "csv", "json")
    ]
    for name in names:
        assert (out / name).stat().st_size > 100, name
    for name in ("optimum.json", "sweep.json", "sweep_com.json", "sweep_physical.json"):  # strict JSON only

        def refuse(constant, name=name):
            raise AssertionError(f"{name}: non-standard JSON constant {constant}")

        json.loads((out / name).read_text(), parse_constant=refuse)
    pngs = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert pngs == sorted(
        [
            "fig06_fmax.png",
            "fig07_cot_f.png",
            "fig08_cot_fh.png",
            "fig09_stick.png",
            "fig10_tensions.png",
            "fig11_muscle1_forces.png",
            "fig12_muscle1_velocities.png",
            "grf.png",
            "verification.png",
            "sensitivity.png",
        ]
    )
    for p in (out / "figures").glob("*.png"):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000, p.name


def test_report_holds_every_paper_number(study):
    rep, out = study
    md = (out / "report.md").read_text()
    html = (out / "report.html").read_text()
    numbers = ["0.24", "0.46", "1.45", "3341", "3478", "84 deg, 0.15 m, 175 deg, 155 deg"]
    numbers += [f"{cot:g}" for _, cot in TABLE2] + [name for name, _ in TABLE2]
    for text in (md, html):
        for n in numbers:
            assert n in text, n
    # our numbers too, as computed
    o = rep.sweep.optimum
    assert f"{o.cot_fh:.3f}" in md and f"{o.cot_f:.3f}" in md
    for trend in check_trends(rep.sweep.dataset):
        assert trend.claim in md
    # the COM-anchored column and its explanation
    assert "ours, anchor com" in md and "Anchoring the template to the hip or to the centre of mass" in md
    assert html.count("data:image/png;base64,") == 10
    assert "Which muscle parameters make the Hill muscle pay off" in md and "paper's claim" in md
    assert "http://" not in html and "https://" not in html


def test_trend_checks_count_real_pairs(study):
    rep, _ = study
    trends = {t.claim: t for t in check_trends(rep.sweep.dataset)}
    assert trends["COT_F depends on theta_knee alone"].verdict == "holds"
    assert trends["F_max falls with L_ex"].held > 0
    for t in trends.values():
        assert t.verdict in ("holds", "mixed", "does not hold", "not testable")
        if t.verdict == "holds" and t.claim != "COT_F depends on theta_knee alone":
            assert t.held > 0 and t.against == 0, t
        assert f"{t.rises} rise, {t.falls} fall, {t.flat} within 0.1 %" in t.detail or "spread" in t.detail


def test_trend_check_detects_a_reversed_trend(study):
    """The check can fail: flip F_max along L_ex and the claim no longer holds."""
    from biped_hill.analysis import monotone_trend

    ds = study[0].sweep.dataset.copy(deep=True)
    ds["F_max"] = ds.F_max.isel(L_ex=slice(None, None, -1)).assign_coords(L_ex=ds.L_ex.values)
    assert monotone_trend(ds, "F_max", "L_ex", -1, "x").verdict == "does not hold"


def test_grid_figures_layout(study):
    ds = study[0].sweep.dataset
    for fig in (F.fig6_fmax(ds), F.fig8_cot_fh(ds)):
        axes = fig.get_axes()
        assert len(axes) == 9
        assert axes[0].get_title() == r"$\theta_\mathrm{ex,knee}$ = 155°, $\theta_\mathrm{ex,hip}$ = 155°"
        assert axes[-1].get_xlabel() == r"$\theta_\mathrm{knee}$ [deg]"
        # per L_ex: curve, feasible and infeasible markers, infeasible values above and below the range
        assert len(axes[0].get_lines()) == 3 * 5
        labels = [t.get_text() for t in axes[0].get_legend().get_texts()]
        assert labels == [rf"$L_\mathrm{{ex}}$ = {v} m" for v in ("0.1", "0.15", "0.2")]
    fig = F.fig7_cot_f(ds)
    (ax,) = fig.get_axes()
    assert ax.get_ylabel() == r"$\mathrm{COT}_F$ [-]" and ax.get_xlabel() == r"$\theta_\mathrm{knee}$ [deg]"


def test_gait_figures_layout(study, robot):
    result = study[0].optimum_result
    for make, n_lines, ylabel in (
        (F.fig10_tensions, 8, r"muscle tension $T$ [N] ($T > 0$ pulls)"),
        (F.fig11_muscle1_forces, 4, "force [N] ($> 0$: tension)"),
        (F.fig12_muscle1_velocities, 4, "velocity [m/s] ($> 0$: lengthening)"),
        (F.fig_grf, 4, "force on the robot [N]"),
    ):
        (ax,) = make(result).get_axes()
        assert ax.get_ylabel() == ylabel
        assert len([ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]) == n_lines
    (ax,) = F.fig9_stick(result, robot).get_axes()
    assert ax.get_xlabel() == "x [m]" and ax.get_aspect() == 1.0


def test_fig10_stance_solid_flight_dashed(study):
    result = study[0].optimum_result
    (ax,) = F.fig10_tensions(result).get_axes()
    styles = [ln.get_linestyle() for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
    assert styles == ["-", "--"] * 4
    ydata = ax.get_lines()[0].get_ydata()
    np.testing.assert_array_equal(ydata, result.stance.forces.tension[:, 0])


def test_sweep_command_json(tmp_path, capsys):
    assert (
        main(
            [
                "sweep",
                "--out",
                str(tmp_path),
                "--json",
                "--theta-knee",
                "66",
                "84",
                "--l-ex",
                "0.1:0.2:3",
                "--samples",
                "100",
                "--jobs",
                "1",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["n_gaits"] == 2 * 3 * 9 and out["n_failed"] == 0
    assert 0 < out["n_feasible"] <= out["n_gaits"]
    assert set(out["optimum"]) >= {"theta_knee", "l_ex", "theta_ex_knee", "theta_ex_hip", "cot_fh", "cot_f", "f_max"}
    assert (tmp_path / "sweep.nc").exists() and (tmp_path / "sweep.csv").exists()


def test_sweep_command_bad_grid_exits_2(tmp_path, capsys):
    assert main(["sweep", "--out", str(tmp_path), "--theta-knee", "200"]) == 2
    assert "theta_knee" in capsys.readouterr().err


@pytest.mark.slow
def test_reproduce_command_small(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path), "--theta-knee", "84", "--samples", "100", "--jobs", "1"]) == 0
    text = capsys.readouterr().out
    assert "optimum" in text and "report:" in text
    assert (tmp_path / "report.html").exists()


def test_no_feasible_gait_gives_no_optimum_but_a_report(tmp_path):
    grid = SweepGrid.from_degrees(theta_knee=(30.0,), l_ex=(0.1,), theta_ex_knee=(155.0,), theta_ex_hip=(175.0,))
    r = run_sweep(grid, SAMPLING, jobs=1)
    assert r.n_feasible == 0 and r.optimum is None
    rep = reproduce(tmp_path, grid, SAMPLING, jobs=1)
    assert "No gait of the grid is feasible" in (tmp_path / "report.md").read_text()
    assert rep.optimum_result is None


def _text_outside(fig) -> list[str]:
    """What a drawn figure puts outside its own area (empty: nothing is cut off).

    The figure's tight box (every drawn artist) must lie inside the figure; when it does not,
    the texts that stick out are named.
    """
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    tight = fig.get_tightbbox(renderer).transformed(fig.dpi_scale_trans)
    box = fig.bbox
    if tight.x0 >= box.x0 - 1 and tight.y0 >= box.y0 - 1 and tight.x1 <= box.x1 + 1 and tight.y1 <= box.y1 + 1:
        return []
    out = []
    for ax in fig.get_axes():
        texts = [ax.title, ax.xaxis.label, ax.yaxis.label, *ax.texts]
        legend = ax.get_legend()
        texts += [] if legend is None else legend.get_texts()
        for text in texts:
            ext = text.get_window_extent(renderer)
            if text.get_text() and (
                ext.x0 < box.x0 - 1 or ext.x1 > box.x1 + 1 or ext.y0 < box.y0 - 1 or ext.y1 > box.y1 + 1
            ):
                out.append(text.get_text())
    return out or [f"something drawn at {tight.bounds} outside the figure {box.bounds}"]


def test_no_label_is_cut_off(study, robot):
    rep, _ = study
    r, ds = rep.optimum_result, rep.sweep.dataset
    figs = {
        "fig6": F.fig6_fmax(ds),
        "fig7": F.fig7_cot_f(ds),
        "fig8": F.fig8_cot_fh(ds),
        "fig9": F.fig9_stick(r, robot),
        "fig10": F.fig10_tensions(r),
        "fig11": F.fig11_muscle1_forces(r),
        "fig12": F.fig12_muscle1_velocities(r),
        "grf": F.fig_grf(r),
        "verification": F.plot_verification(r, rep.verification),
    }
    import matplotlib.pyplot as plt

    for name, fig in figs.items():
        assert _text_outside(fig) == [], name
        plt.close(fig)


def test_text_check_sees_a_cut_label(study):
    fig = F.plot_verification(study[0].optimum_result, study[0].verification)
    fig.get_axes()[-1].set_xlabel("x" * 400)
    assert _text_outside(fig)


def test_grid_figures_ignore_infeasible_gaits_for_the_range(study):
    ds = study[0].sweep.dataset.copy(deep=True)
    sub = ds.isel(k1=0, k2=0, c1=0, x_a0=0)
    ok = sub.feasible.values
    assert (~ok).any(), "the paper's grid has infeasible gaits"
    ds["F_max"] = ds.F_max.where(ds.feasible, 1e9)  # an absurd infeasible value must not set the range
    ax = F.fig6_fmax(ds).get_axes()[0]
    assert ax.get_ylim()[1] < 2 * float(sub.F_max.values[ok].max())


def test_fig9_draws_extensions_muscles_and_a_leg_legend(study, robot):
    r = study[0].optimum_result
    (ax,) = F.fig9_stick(r, robot).get_axes()
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for want in ("leg 1, stance", "leg 2 (swing), stance", "leg 1, flight", "leg 2, flight", "muscles 1-4"):
        assert want in labels, (want, labels)
    assert any(lbl.startswith("bone extensions") for lbl in labels)
    # a muscle line spans its muscle's length at its frame
    from biped_hill.muscle import muscle_geometry

    muscle_lines = [ln for ln in ax.get_lines() if ln.get_color() == "tab:purple"]
    x, z = muscle_lines[0].get_data()
    x_m, _, _ = muscle_geometry(robot, r.geometry, r.plan.stance.q[0])
    assert np.hypot(np.diff(x), np.diff(z))[0] == pytest.approx(x_m[0], rel=1e-9)


def test_report_grid_counts_come_from_the_data(study):
    rep, out = study
    md = (out / "report.md").read_text()
    for section in (
        "The paper's sign conventions, explained",
        "Conclusions over the whole grid",
        "Per L_ex value",
        "consistent with the 'paper' convention",
        "Fig. 12",
        "specification",
    ):
        assert section in md, section
    ds = rep.sweep.dataset
    df = ds[["COT_F", "COT_Fh", "feasible", "error"]].to_dataframe()
    ok = df[df.feasible & (df.error == "") & np.isfinite(df.COT_Fh)]
    above = int((ok.COT_Fh > ok.COT_F).sum())
    stats = grid_statistics(ds)
    assert (stats.whole.n_feasible, stats.whole.n_fh_above_f) == (len(ok), above)
    assert stats.whole.median_ratio == pytest.approx(float(np.median(ok.COT_Fh / ok.COT_F)), rel=1e-12)
    n = ds.sizes["theta_knee"] * ds.sizes["L_ex"] * ds.sizes["theta_ex_knee"] * ds.sizes["theta_ex_hip"]
    assert f"| hip | physical | {len(ok)} of {n} | {above} of {len(ok)} | {stats.whole.median_ratio:.3f} |" in md
    for sl in stats.per_l_ex:
        part = ok.xs(sl.l_ex, level="L_ex")
        assert sl.n_fh_above_f == int((part.COT_Fh > part.COT_F).sum())
        assert sl.best.cot_fh == pytest.approx(float(part.COT_Fh.min()), rel=1e-12)
    # a changed data set changes the counts
    ds2 = ds.copy(deep=True)
    below = ds2.feasible & (ds2.error == "") & (ds2.COT_Fh < ds2.COT_F)
    ds2["COT_Fh"] = ds2.COT_Fh.where(~below, 10 * ds2.COT_F)
    assert grid_statistics(ds2).whole.n_fh_above_f == len(ok)


@pytest.mark.slow
def test_paper_convention_report_compares_magnitudes(tmp_path):
    grid = SweepGrid.from_degrees(
        theta_knee=(66.0, 84.0),
        l_ex=(0.15, 0.2),
        theta_ex_knee=(175.0,),
        theta_ex_hip=(155.0,),
        hill_convention="paper",
    )
    rep = reproduce(tmp_path, grid, SAMPLING, jobs=1)
    md = (tmp_path / "report.md").read_text()
    s = rep.optimum_result.summary
    assert rep.optimum_result.hill.convention == "paper" and s.peak_fh[0] < 0
    excess = 100 * (abs(s.peak_fh[0]) / abs(s.peak_tension[0]) - 1)
    assert f"{s.peak_fh[0]:.0f} ({excess:+.1f} % vs T_1 in magnitude)" in md
    assert "with F = -T (the paper convention)" in md
    (ax,) = F.fig11_muscle1_forces(rep.optimum_result).get_axes()
    assert ax.get_ylabel() == "force [N] ($> 0$: compression, the paper's sign)"
    np.testing.assert_array_equal(ax.get_lines()[0].get_ydata(), -rep.optimum_result.stance.forces.tension[:, 0])


def _failing_figure(result):
    raise ValueError("no such panel")


def test_figures_drawn_in_workers_equal_those_drawn_here(tmp_path):
    import multiprocessing as mp

    from biped_hill.drawer import FigureDrawer
    from biped_hill.gait import run_gait

    result = run_gait(sampling=Sampling(samples=60))
    out = {}
    for workers in (0, 2):
        d = tmp_path / f"w{workers}"
        d.mkdir()
        drawer = FigureDrawer(workers)
        try:
            drawer.draw([("fig10", F.fig10_tensions, (result,), d / "fig10.png")])
            drawer.draw([("grf", F.fig_grf, (result,), d / "grf.png")])
            out[workers] = drawer.wait()
        finally:
            drawer.close()
        assert list(out[workers]) == ["fig10", "grf"]
    if "fork" in mp.get_all_start_methods():
        assert FigureDrawer(2).workers == 2
    for name in ("fig10", "grf"):
        assert out[0][name].read_bytes() == out[2][name].read_bytes(), name
    assert mp.active_children() == []


def test_a_failing_figure_in_a_worker_names_the_figure_and_stops_the_workers(tmp_path):
    import multiprocessing as mp

    from biped_hill.drawer import FigureDrawer
    from biped_hill.errors import BipedHillError

    drawer = FigureDrawer(2)
    try:
        drawer.draw([("broken", _failing_figure, (None,), tmp_path / "broken.png")])
        with pytest.raises(BipedHillError, match="figure broken: ValueError: no such panel"):
            drawer.wait()
    finally:
        drawer.close()
    assert not (tmp_path / "broken.png").exists() and mp.active_children() == []


# ---------------------------------------------------------------------------- reproduce --arrangement
ARRANGED = SweepGrid.from_degrees(
    theta_knee=(84.0,),
    l_ex=(0.15,),
    theta_ex_knee=(175.0,),
    theta_ex_hip=(155.0,),
    x_a0=(0.05,),  # Table 1's 0.25 m is longer than these muscles: no tendon would be left
    c1=(300.0,),  # a less stiff contractile element keeps the verification's integration short
    arrangement="biarticular",
)


@pytest.fixture(scope="module")
def arranged(tmp_path_factory):
    from biped_hill.verify import VerifySettings

    out = tmp_path_factory.mktemp("arranged")
    loose = VerifySettings(rtol=1e-6, atol=1e-8)
    return reproduce(out, ARRANGED, Sampling(samples=40), jobs=1, verify_settings=loose), out


@pytest.mark.slow
def test_a_reproduction_of_an_arrangement_reports_its_muscles(arranged):
    from biped_hill.sweep import read_netcdf

    rep, out = arranged
    names = list(rep.optimum_result.arrangement.names)
    assert len(names) == 12 and list(read_netcdf(out / "sweep.nc")["muscle"].values) == names
    md = (out / "report.md").read_text()
    assert "Muscle arrangement biarticular (12 muscles: hip_1_extensor, " in md
    peaks = rep.optimum_result.summary.peak_tension  # the arrangement's tensions, not the paper's four
    assert "| peak tensions [N] | " + ", ".join(f"{n} {t:.0f}" for n, t in zip(names, peaks, strict=True)) in md
    k = names.index("knee_1_extensor")
    assert rep.paper_muscle == k and rep.summary.peak_tension == peaks
    assert f"| peak tension of knee_1_extensor (the paper's T_1) at the optimum [N] | 3341 | {peaks[k]:.0f} |" in md
    assert f"| COT_F / COT_joint / COT_Fh | {rep.optimum_result.summary.cot_f:.4f} / " in md
    assert "## Muscle arrangements" in md and "it is not run for the biarticular arrangement" in md
    assert rep.verification is not None and "### Verification by forward dynamics" in md
    # the verdict says what was checked, level by level (issue 25): tracking, landing, and that
    # repetition is not checked by one step
    assert "| level | tracks the plan until contact | lands on the plan |" in md
    for name, lv in rep.verification.levels.items():
        tracks, lands = ("yes" if lv.tracks_plan else "no"), ("yes" if lv.lands_on_plan else "no")
        assert f"| {name} | {tracks} | {lands} |" in md, f"verification row of level {name}"
    assert "whether the gait repeats is not checked here" in md
    saved = json.loads((out / "optimum.json").read_text())
    assert len(saved["optimum_summary"]["peak_tension"]) == 12
    assert saved["arrangement_summary"]["peak_strain"] == list(rep.optimum_result.summary.peak_strain)
    assert (out / "figures" / "arrangements.png").is_file() and not (out / "figures" / "sensitivity.png").exists()


def test_an_arrangements_figures_show_each_of_its_muscles(arranged):
    rep = arranged[0]
    result, k = rep.optimum_result, rep.paper_muscle
    names = list(result.arrangement.names)
    (ax,) = F.fig10_tensions(result).get_axes()
    assert [t.get_text() for t in ax.get_legend().get_texts()] == names
    curves = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
    assert len(curves) == 2 * len(names)
    np.testing.assert_array_equal(curves[2 * k].get_ydata(), result.stance.forces.tension[:, k])
    (ax,) = F.fig11_muscle1_forces(result, k).get_axes()
    assert "knee_1_extensor" in ax.get_title()
    np.testing.assert_array_equal(ax.get_lines()[0].get_ydata(), result.stance.forces.tension[:, k])
    (ax,) = F.fig12_muscle1_velocities(result, k).get_axes()
    np.testing.assert_array_equal(ax.get_lines()[2].get_ydata(), result.stance.contractile.dx_a[:, k])


def test_the_default_reproduction_names_no_arrangement(study):
    rep, out = study
    md = (out / "report.md").read_text()
    assert "Muscle arrangement " not in md and "| peak tensions T_1..T_4 [N] |" in md
    assert rep.paper_muscle == 0 and rep.summary is rep.optimum_result.summary
    assert not (out / "figures" / "arrangements.png").exists()


def test_reproduce_takes_the_arrangement_and_resume_refuses_another(tmp_path, capsys):
    from biped_hill.cli import build_parser
    from biped_hill.cli.options import _grid_from
    from biped_hill.sweep import PARTIAL

    argv = ["reproduce", "--out", "x", "--arrangement", "antagonist", "--sharing", "min-work"]
    grid, _ = _grid_from(build_parser().parse_args(argv))
    assert (grid.arrangement, grid.sharing) == ("antagonist", "min-work")
    run_sweep(ARRANGED, Sampling(samples=40), jobs=1, checkpoint=tmp_path / PARTIAL)  # an interrupted study
    for option in (["--arrangement", "antagonist"], ["--sharing", "min-work"]):
        assert main(["reproduce", "--resume", str(tmp_path), *option]) == 2
        assert "differs from the resumed sweep" in capsys.readouterr().err, option


def test_what_running_costs_holds_the_computed_costs(study):
    from biped_hill.costs import COST_MODELS, LEVELS
    from biped_hill.gait import run_gait
    from biped_hill.model import load_robot
    from biped_hill.paper import HUMAN_RUNNING, PAPER, TABLE2_KINDS
    from biped_hill.params import GaitParams, Geometry

    rep, out = study
    md = (out / "report.md").read_text()
    assert "## What running costs" in md, "the section is missing"
    section = md.split("## What running costs", 1)[1].split("\n## ", 1)[0]
    theta_knee, l_ex, knee, hip = PAPER["optimum"]
    paper = run_gait(GaitParams.from_degrees(theta_knee), Geometry.from_degrees(l_ex, knee, hip), sampling=SAMPLING)
    for r, what in ((paper, "paper's optimum"), (rep.optimum_result, "study's optimum")):
        for model in COST_MODELS:
            for level in LEVELS:
                if level in r.costs.energy[model]:
                    cell = f"{r.costs.cot(model, level):.4f}"
                    assert f"| {model} | {level} |" in section and cell in section, f"{what}: {model} {level} {cell}"
    lo, hi = HUMAN_RUNNING["net_metabolic"]
    assert f"{lo / 9.81:.2f}-{hi / 9.81:.2f}" in section, "the human band as a dimensionless COT"
    for name, (kind, _) in TABLE2_KINDS.items():
        assert f"| {name} (the paper's Table 2) |" in section and kind in section, name
    robot = load_robot()
    torso = robot.model.inertias[2].mass
    scaled = rep.summary.cot_pmb * torso / robot.mass
    assert f"{scaled:.4f}" in section and f"{torso:g} kg" in section, "the template hypothesis, computed"
    assert f"{rep.optimum_result.energy_budget.residual:.4g}" in section, "the energy budget's residual"
    table2 = md.split("## Table 2", 1)[1].split("\n## ", 1)[0]
    assert "| kind of cost |" in table2 and "| Monopod I | 0.7 |  | mechanical |" in table2


# ---------------------------------------------------------------------------- the answer first (issue 28 point 1)
def test_report_answers_its_question_first_with_computed_numbers(study):
    import xarray as xr

    rep, out = study
    md = (out / "report.md").read_text()
    lines = md.splitlines()
    assert lines[0].startswith("# ") and lines[2] == "## The answer: does the Hill muscle pay off?", lines[:3]
    answer = lines[4]
    stats = grid_statistics(rep.sweep.dataset)
    pays = stats.whole.n_feasible - stats.whole.n_fh_above_f
    assert f"pays off (COT_Fh <= COT_F) in {pays} of the {stats.whole.n_feasible} gaits" in answer, answer
    for sl in stats.per_l_ex:
        assert f"L_ex {sl.l_ex:g} m: {sl.n_feasible - sl.n_fh_above_f} of {sl.n_feasible}" in answer, sl
    opt = rep.sweep.optimum
    assert f"COT_Fh {opt.cot_fh:.3f} against COT_F {opt.cot_f:.3f}" in answer
    s = rep.summary or rep.optimum_result.summary
    assert f"swing toe {-100 * s.min_swing_toe_height:.1f} cm below the ground" in answer
    with xr.open_dataset(out / "sweep_physical.nc") as phys:
        n, total = int((phys.feasible.values & (phys.error.values == "")).sum()), phys.feasible.size
    assert "the physical preset (--physical" in answer and f"finds {n} of {total} gaits feasible" in answer
    assert "feasible under the paper's rules" in answer and "'Feasible' throughout means the paper's" in answer
    opening = md[: md.index("## The paper's numbers")]
    assert "{" not in opening and "feasible under the paper's rules" in lines[6], "the opening: words, not JSON"


def test_report_cites_docs_model_md_by_anchors_that_exist(study):
    import re
    from pathlib import Path

    from biped_hill.report.text import anchor

    md = (study[1] / "report.md").read_text()
    doc = Path(__file__).resolve().parents[1] / "docs" / "model.md"
    anchors = {anchor(line.lstrip("#")) for line in doc.read_text().splitlines() if line.startswith("#")}
    cited = re.findall(r"docs/model\.md#([\w-]+)", md)
    assert len(cited) >= 3, cited
    assert not [c for c in cited if c not in anchors], f"anchors not in docs/model.md: {set(cited) - anchors}"
    assert "MODEL.md" not in md, "the report cites the specification users do not have"
    # the slug is GitHub's: code marks and punctuation dropped, spaces to hyphens
    assert anchor("Two sign conventions (`HillParams(convention=...)`, `--hill-convention`)") == (
        "two-sign-conventions-hillparamsconvention---hill-convention"
    )


def test_a_trend_with_rises_and_falls_is_mixed(study):
    from biped_hill.analysis.trends import _trend

    assert _trend("x", -1, 1, 2, 0, "w").verdict == "mixed"
    assert _trend("x", -1, 0, 2, 5, "w").verdict == "holds"
    assert _trend("x", -1, 3, 0, 0, "w").verdict == "does not hold"
    assert _trend("x", +1, 0, 0, 4, "w").verdict == "not testable"
    md = (study[1] / "report.md").read_text()
    for t in check_trends(study[0].sweep.dataset):
        if t.counted and t.rises and t.falls:
            way = "rise" if t.direction > 0 else "fall"
            row = f"| {t.claim} | mixed ({t.held} of {t.rises + t.falls} changing pairs {way}) |"
            assert row in md, row
    assert "| COT_F falls with theta_knee | mixed (2 of 3 changing pairs fall) |" in md


def test_the_convention_count_is_of_the_statements_that_tell_them_apart(study):
    from biped_hill.report.comparisons import _convention_verdict

    md = (study[1] / "report.md").read_text()
    line = next(ln for ln in md.splitlines() if ln.startswith("The paper's Hill-muscle results are consistent"))
    assert "closer on all 4 statements that tell the conventions apart" in line, line
    assert "1 of the 5 statements holds under both conventions, which does not count" in line
    assert "agreements:" not in md

    class S:
        def __init__(self, phys, paper, rule="same direction"):
            self.consistent, self.rule = {"physical": phys, "paper": paper}, rule

    class Cmp:
        statements = [S(True, False), S(False, True), S(False, True, "nearest"), S(True, True)]
        counts = {"physical": 2, "paper": 3}

    text = _convention_verdict(Cmp())
    assert "'paper' convention: it is closer on 2 of the 3 statements that tell the conventions apart" in text
    assert "1 of the 3 ask which convention's value is nearer" in text


def test_fig9_has_no_empty_margin(result, robot):
    # issue 28 point 4: the equal-aspect drawing filled a third of a 12 in wide figure; the figure
    # is now as wide as the drawing plus its legend
    fig = F.fig9_stick(result, robot)
    fig.canvas.draw()
    (ax,) = fig.get_axes()
    width = fig.bbox.width
    axes, legend = ax.get_window_extent(), ax.get_legend().get_window_extent()
    assert axes.x0 / width < 0.15, f"Fig. 9: empty margin left of the axes ({axes.x0 / width:.2f} of the width)"
    assert legend.x0 >= axes.x1 and legend.x1 <= width + 1, "Fig. 9: the legend beside the axes, inside the figure"
    assert (width - legend.x1) / width < 0.05, f"Fig. 9: empty margin right of the legend ({1 - legend.x1 / width:.2f})"
    x0, x1 = ax.get_xlim()
    lines = np.concatenate([ln.get_xdata() for ln in ax.get_lines() if len(ln.get_xdata()) > 2])
    assert x0 <= lines.min() and lines.max() <= x1 and (x1 - x0) < 1.2 * (lines.max() - lines.min())
