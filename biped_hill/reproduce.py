"""The whole study (``biped-hill reproduce``): the sweeps, the optimum, its verification, the figures
(drawn in worker processes while the rest is computed) and the report, written as files.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path

from .drawer import DPI, FigureDrawer
from .paper import PAPER, PAPER_ARRANGEMENT


@dataclass(frozen=True)
class Reproduction:
    """What ``reproduce`` wrote and computed.

    Attributes
    ----------
    sweep : SweepResult
    optimum_result : GaitResult or None
    verification : Verification or None
    files : dict of str -> Path
    timings : dict of str -> float
        Wall time of each phase, s (``figures``: drawing, or waiting for the drawing
        processes once the rest is done).
    summary : Summary or None
        The optimum gait's scalar results.
    """

    sweep: object
    optimum_result: object
    verification: object
    files: dict
    timings: dict = field(default_factory=dict, compare=False)
    summary: object = None

    @property
    def paper_muscle(self) -> int:
        """Index of the paper's muscle 1 (its counterpart in another arrangement) in the optimum's muscles."""
        from .analysis import muscle_names, paper_muscle

        return 0 if self.optimum_result is None else paper_muscle(muscle_names(self.optimum_result))


FIGURES = {
    "fig06_fmax": "Fig. 6: F_max over the grid (rows theta_ex_knee, columns theta_ex_hip, curves L_ex); infeasible "
    "gaits are hollow and do not set the axis range (triangles on the edge: infeasible values outside it)",
    "fig07_cot_f": "Fig. 7: COT_F against theta_knee for every geometry",
    "fig08_cot_fh": "Fig. 8: COT_Fh over the grid; infeasible gaits are hollow and do not set the axis range "
    "(triangles on the edge: infeasible values outside it)",
    "fig09_stick": "Fig. 9: stick diagram of the optimum step with the bone extensions, the muscles and the COM path",
    "fig10_tensions": "Fig. 10: muscle tensions of the optimum (stance solid, flight dashed)",
    "fig11_muscle1_forces": "Fig. 11: muscle 1 tension and contractile force",
    "fig12_muscle1_velocities": "Fig. 12: muscle 1 muscle-end and contractile velocities",
    "grf": "Ground reaction of the optimum in stance, with the template leg force",
    "verification": "Planned against simulated joint angles of the optimum (both verification levels)",
    "sensitivity": "COT_Fh and peak contractile force of the optimum gait against the Hill parameters",
    "arrangements": "The muscle arrangements at the optimum's geometry, at mid-stance of the optimum gait "
    "(tension-only muscles solid, push-pull dashed)",
}


def figure_captions(arrangement: str = PAPER_ARRANGEMENT, muscle: str | None = None) -> dict:
    """The figures' captions; under another arrangement, fig. 9 shows the paper's four muscles and
    figs. 10-12 the arrangement's (``muscle``: the counterpart of the paper's muscle 1)."""
    if arrangement == PAPER_ARRANGEMENT:  # the captions are the paper's figures'
        return FIGURES
    return {
        **FIGURES,
        "fig09_stick": "Fig. 9: stick diagram of the optimum step with the bone extensions, the paper's four muscles "
        f"and the COM path (the {arrangement} arrangement's muscles: the figure of the arrangements below)",
        "fig10_tensions": f"Fig. 10: muscle tensions of the optimum, {arrangement} arrangement (stance solid, flight "
        "dashed)",
        "fig11_muscle1_forces": f"Fig. 11: {muscle} (the paper's muscle 1) tension and contractile force",
        "fig12_muscle1_velocities": f"Fig. 12: {muscle} (the paper's muscle 1) muscle-end and contractile velocities",
    }


def convention_suffix(convention: str) -> str:
    """The file-name part of a Hill convention (the physical one is not "_physical": that names
    the physical-preset sweep)."""
    return "_physical-convention" if convention == "physical" else f"_{convention}"


def _sweep_suffix(anchor: str, convention: str, main_anchor: str, main_convention: str) -> str:
    """File-name suffix of a sweep: "" for the main one, then _<anchor> and/or the convention's."""
    return ("" if anchor == main_anchor else f"_{anchor}") + (
        "" if convention == main_convention else convention_suffix(convention)
    )


def _write_sweep(run, out: Path, suffix: str, files: dict) -> None:
    """A finished sweep's NetCDF, CSV and metadata; its checkpoint removed unless gaits are to retry."""
    from .sweep import PARTIAL, remove_checkpoint, sidecar_path, write_csv, write_netcdf

    key = suffix.lstrip("_")
    tail = f"_{key}" if key else ""
    files["netcdf" + tail] = write_netcdf(run.dataset, out / f"sweep{suffix}.nc")
    files["csv" + tail] = write_csv(run.dataset, out / f"sweep{suffix}.csv")
    files["csv_metadata" + tail] = sidecar_path(out / f"sweep{suffix}.csv")
    if not run.n_retry:  # gaits that failed for the machine's reasons stay resumable
        remove_checkpoint(out / f"{PARTIAL}{suffix}")  # only the files the sweep wrote


def _run_sweeps(out: Path, grid, sampling, anchor: str, rules, same: dict, files: dict, costs=None):
    """The main sweep, the other anchor's, both under the other convention, and the physical preset's:
    ({(anchor, convention): SweepResult}, the physical SweepResult). ``costs`` (run_sweep's costs,
    cost, cost_level) apply to the main sweep only."""
    from dataclasses import replace

    from .params import HILL_CONVENTIONS, PHYSICAL, FeasibilityRules
    from .sweep import PARTIAL, run_sweep

    convention, other = grid.hill_convention, "com" if anchor == "hip" else "hip"
    runs = {}
    for conv in [convention] + [c for c in HILL_CONVENTIONS if c != convention]:
        for anc in (anchor, other):
            suffix = _sweep_suffix(anc, conv, anchor, convention)
            main = {} if (anc, conv) != (anchor, convention) else (costs or {})
            runs[(anc, conv)] = run_sweep(
                replace(grid, hill_convention=conv),
                sampling,
                checkpoint=out / f"{PARTIAL}{suffix}",
                anchor=anc,
                **same,
                **main,
            )
            _write_sweep(runs[(anc, conv)], out, suffix, files)
    preset = dict(
        anchor=PHYSICAL["anchor"],
        clearance=PHYSICAL["clearance"],
        rules=FeasibilityRules(strict=PHYSICAL["strict"], mu=rules.mu, max_strain=rules.max_strain),
    )
    physical = run_sweep(grid, sampling, checkpoint=out / f"{PARTIAL}_physical", **{**same, **preset})
    _write_sweep(physical, out, "_physical", files)
    return _at_template_point(runs, physical, runs[(anchor, convention)])


def _at_template_point(runs: dict, physical, main):
    """With template axes swept: every sweep at the main sweep's optimum template point (its first
    point without an optimum), for the figures, statistics and report, which show one template;
    the files written hold every point. Without them: the sweeps as they are."""
    from dataclasses import replace

    from . import space
    from .jsonio import dumps

    axes = [a for a in space.axes_of("template") if a.dim in main.dataset.dims]
    if not axes:
        return runs, physical
    o = main.optimum
    point = {a.dim: o.template_point[a.name] if o is not None else main.dataset[a.dim].values[0] for a in axes}
    template = o.template if o is not None else None

    def view(run):
        ds = run.dataset.sel(point)
        if template is not None:  # the slice's own template, so that its optimum plans its gait
            ds.attrs["template"] = dumps(template)
        return replace(run, dataset=ds)

    return {k: view(r) for k, r in runs.items()}, view(physical)


def _optimum_of(robot, sweep, anchor, clearance, sampling, rules, grid):
    """The sweep optimum's gait planned with ``anchor`` and scored under the grid's arrangement (an
    :class:`~biped_hill.studies.OptimumGait`), or None with no optimum."""
    from .gait import plan_gait
    from .params import GaitParams
    from .studies import optimum_layer

    if sweep.optimum is None:
        return None
    gait, geometry, hill = sweep.optimum.params()
    planned = plan_gait(
        robot=robot, gait=GaitParams(gait.theta_knee, gait.template, anchor, clearance), sampling=sampling
    )
    return optimum_layer(robot, planned, geometry, hill, sampling, grid.arrangement, grid.sharing, rules)


def _gait_figures(best, robot, fig_dir: Path, muscle: int) -> list:
    """The optimum gait's figure jobs (an OptimumGait; ``muscle``: the paper's muscle 1's index)."""
    from . import figures as F

    result = best.result
    jobs = [
        ("fig09_stick", F.fig9_stick, (best.plain, robot), fig_dir / "fig09_stick.png"),
        ("fig10_tensions", F.fig10_tensions, (result,), fig_dir / "fig10_tensions.png"),
        ("fig11_muscle1_forces", F.fig11_muscle1_forces, (result,), fig_dir / "fig11_muscle1_forces.png"),
        ("fig12_muscle1_velocities", F.fig12_muscle1_velocities, (result,), fig_dir / "fig12_muscle1_velocities.png"),
        ("grf", F.fig_grf, (result,), fig_dir / "grf.png"),
    ]
    if result is best.plain:
        return jobs
    jobs[2:4] = [(n, f, (result, muscle), p) for n, f, _, p in jobs[2:4]]  # the counterpart of muscle 1
    stance = result.plan.stance
    q = stance.q[len(stance.t) // 2]  # mid-stance
    return jobs + [("arrangements", F.fig_arrangements, (robot, best.geometry, q), fig_dir / "arrangements.png")]


@dataclass(frozen=True, kw_only=True)
class _Setup:
    """What every phase of the study is computed with."""

    robot: object
    grid: object
    sampling: object
    anchor: str
    clearance: object
    rules: object
    verify_settings: object
    fig_dir: Path
    cost: tuple = ("work", "contractile")  # the main sweep's optimum rule and the muscle search's objective


@dataclass(frozen=True)
class _Found:
    """The optimum's part of the study (None: no feasible gait)."""

    best: object = None  # OptimumGait
    verification: object = None
    muscles: object = None  # MuscleOptimum (the paper's arrangement only)
    alt: tuple | None = None  # (SweepResult, result, Summary) of the other anchor


def _timer(timings: dict):
    """``with timed(name):`` adds the block's wall time to ``timings[name]``."""
    from contextlib import contextmanager

    @contextmanager
    def timed(name):
        clock = time.perf_counter()
        yield
        timings[name] = timings.get(name, 0.0) + time.perf_counter() - clock

    return timed


def _optimum_study(setup: _Setup, runs: dict, drawer: FigureDrawer, timed) -> _Found:
    """The optimum gait, its verification and Hill-parameter search, the other anchor's optimum;
    their figures handed to ``drawer``."""
    from . import figures as F
    from .analysis import muscle_names, paper_muscle
    from .optimize import MuscleEvaluator, optimize_muscles, sensitivity
    from .verify import verify_gait

    s, d = setup, setup.fig_dir
    sweep = runs[(s.anchor, s.grid.hill_convention)]
    with timed("figures"):
        grids = [("fig06_fmax", F.fig6_fmax), ("fig07_cot_f", F.fig7_cot_f), ("fig08_cot_fh", F.fig8_cot_fh)]
        drawer.draw([(name, func, (sweep.dataset,), d / f"{name}.png") for name, func in grids])
    if sweep.optimum is None:
        return _Found()
    with timed("optimum gait"):
        best = _optimum_of(s.robot, sweep, s.anchor, s.clearance, s.sampling, s.rules, s.grid)
    result = best.result
    with timed("figures"):
        drawer.draw(_gait_figures(best, s.robot, d, paper_muscle(muscle_names(result))))
    with timed("verification"):
        verification = verify_gait(robot=s.robot, result=result, settings=s.verify_settings)
    with timed("figures"):
        drawer.draw([("verification", F.plot_verification, (result, verification), d / "verification.png")])
    muscles = None
    if result is best.plain:  # the search covers the paper's four muscles
        with timed("muscle optimization"):
            evaluator = MuscleEvaluator(s.robot, result.gait, result.geometry, s.sampling)
            muscles = optimize_muscles(
                robot=s.robot,
                gait=result.gait,
                geometry=result.geometry,
                hill=result.hill,
                sampling=s.sampling,
                cost=s.cost[0],
                cost_level=s.cost[1],
            )
            sens = sensitivity(evaluator, result.hill)
        with timed("figures"):
            drawer.draw([("sensitivity", F.fig_sensitivity, (sens, muscles), d / "sensitivity.png")])
    other = "com" if s.anchor == "hip" else "hip"
    alt_sweep, alt = runs[(other, s.grid.hill_convention)], None
    if alt_sweep.optimum is not None:
        with timed("other anchor's optimum"):
            found = _optimum_of(s.robot, alt_sweep, other, s.clearance, s.sampling, s.rules, s.grid)
            alt = (alt_sweep, found.result, found.summary)
    return _Found(best, verification, muscles, alt)


def _comparisons(setup: _Setup, runs: dict, found: _Found):
    """The convention study, Table 2's rows and the fair arrangement comparison (its rows and budget)
    at the paper's gait and the optimum."""
    from .params import HILL_CONVENTIONS, GaitParams, Geometry
    from .report import table2_rows
    from .studies import FairBudget, convention_study, fair_arrangement_study

    s, best = setup, found.best
    optima = {c: runs[(s.anchor, c)].optimum for c in HILL_CONVENTIONS}
    conventions = convention_study(
        s.robot, s.sampling, s.anchor, optima, s.clearance, s.grid.arrangement, s.grid.sharing
    )
    table2 = table2_rows(
        best.summary.cot_pmb,
        {key: run.optimum for key, run in runs.items()},
        best.plain.hill.convention,
        s.anchor,
        found.muscles,
        s.grid.arrangement,
    )
    theta_knee, l_ex, knee, hip = PAPER["optimum"]
    paper_gait = (
        GaitParams.from_degrees(theta_knee, anchor=s.anchor, clearance=s.clearance),
        Geometry.from_degrees(l_ex, knee, hip),
    )
    gaits = {"the paper's gait": paper_gait, "this study's optimum": (best.plain.gait, best.geometry)}
    budget = FairBudget()  # small and bounded: the report says so
    fair = (fair_arrangement_study(s.robot, gaits, s.sampling, budget), budget)
    return conventions, table2, fair


def _costs_inputs(setup: _Setup, best) -> tuple:
    """(GaitResult at the paper's optimum, the study optimum's GaitResult, the torso mass in kg) for
    the report's "What running costs": the paper's optimum under the study's anchor, clearance,
    rules and Hill convention, the paper's four muscles (as the study's optimum, ``best.plain``)."""
    from dataclasses import replace

    from .gait import run_gait
    from .model import N_BASE
    from .params import GaitParams, Geometry

    theta_knee, l_ex, knee, hip = PAPER["optimum"]
    gait = GaitParams.from_degrees(theta_knee, anchor=setup.anchor, clearance=setup.clearance)
    hill = replace(best.plain.hill, x_b0=None)
    paper = run_gait(
        gait, Geometry.from_degrees(l_ex, knee, hip), hill, setup.sampling, robot=setup.robot, rules=setup.rules
    )
    torso = float(setup.robot.model.inertias[N_BASE].mass)  # the body of the last base joint: the torso
    return paper, best.plain, torso


def _torso_inputs(setup: _Setup, best) -> tuple:
    """(the study optimum's GaitResult, its torso held; the paper's optimum under --physical's body:
    COM anchor, clearance, upright posture, free torso, one tendon slack per muscle, strict rules)
    for the report's "What holds the torso"."""
    from dataclasses import replace

    from .gait import run_gait
    from .params import PHYSICAL, PHYSICAL_BODY, PHYSICAL_SLACK, FeasibilityRules, GaitParams, Geometry

    theta_knee, l_ex, knee, hip = PAPER["optimum"]
    gait = GaitParams.from_degrees(
        theta_knee, anchor=PHYSICAL["anchor"], clearance=PHYSICAL["clearance"], **PHYSICAL_BODY
    )
    hill = replace(best.plain.hill, x_b0=None, slack=PHYSICAL_SLACK)
    rules = FeasibilityRules(strict=True, mu=setup.rules.mu, max_strain=setup.rules.max_strain)
    free = run_gait(gait, Geometry.from_degrees(l_ex, knee, hip), hill, setup.sampling, robot=setup.robot, rules=rules)
    return best.plain, free


def _write_report(out: Path, setup: _Setup, runs: dict, physical, found: _Found, studies, figs: dict) -> dict:
    """report.md, report.html and optimum.json; name -> path."""
    from dataclasses import asdict

    from .analysis import grid_statistics, muscle_names, paper_muscle
    from .files import atomic_write
    from .jsonio import dumps
    from .report import build_blocks, to_html, to_markdown
    from .sweep import optimum_dict

    sweep, best = runs[(setup.anchor, setup.grid.hill_convention)], found.best
    result = None if best is None else best.result
    names = None if result is None else muscle_names(result)
    captions = figure_captions(setup.grid.arrangement, None if names is None else names[paper_muscle(names)])
    blocks = build_blocks(
        sweep,
        result,
        found.verification,
        {k: (v, captions[k]) for k, v in figs.items()},
        found.alt,
        found.muscles,
        *studies[:1],
        [grid_statistics(r.dataset) for r in runs.values()],
        *studies[1:2],
        physical=physical,
        summary=None if best is None else best.summary,
        costs=None if best is None else _costs_inputs(setup, best),
        fair=studies[2],
        torso=None if best is None else _torso_inputs(setup, best),
    )
    files = {}
    md, page = to_markdown(blocks, out), to_html(blocks)
    files["report_md"] = atomic_write(out / "report.md", lambda p: p.write_text(md))
    files["report_html"] = atomic_write(out / "report.html", lambda p: p.write_text(page))
    summary = optimum_dict(sweep)
    if found.verification is not None:
        summary["verification_passed"] = found.verification.passed
        summary["optimum_summary"] = asdict(best.summary)
        if result is not best.plain:
            summary["arrangement_summary"] = asdict(result.summary)
    text = dumps(summary, indent=1)
    files["optimum_json"] = atomic_write(out / "optimum.json", lambda p: p.write_text(text))
    return files


def reproduce(
    out_dir,
    grid=None,
    sampling=None,
    jobs=None,
    progress=False,
    verify_settings=None,
    scheduler=None,
    anchor="hip",
    clearance=None,
    rules=None,
    urdf=None,
    figure_workers=None,
    costs=(),
    cost="work",
    cost_level="contractile",
    fig_format="png",
    dpi=None,
    speed=None,
) -> Reproduction:
    """Run the study: sweeps, optimum, its verification, Figs. 6-12, the report (MD and HTML).

    ``anchor`` selects the plan of the main study (the paper's "hip" by default) and
    ``grid.hill_convention`` its Hill convention ("physical" by default). The same sweep is run
    with the other anchor, and both with the other convention, for the report's comparisons;
    they are written as ``sweep_<anchor>``, ``sweep_<convention>`` and
    ``sweep_<anchor>_<convention>`` (``.nc`` / ``.csv``). ``clearance`` and ``rules`` (default:
    the paper's plan and rules) apply to all of them. The same grid under the physical preset
    (COM anchor, clearance 0.02 m, strict rules) is run for the report's "physical" column and
    written as ``sweep_physical.nc`` / ``.csv``; each CSV has its metadata in the ``.json``
    beside it. ``grid.arrangement`` and ``grid.sharing`` choose the muscles of every sweep and of
    the optimum gait (its figures 10-12 show the arrangement's muscles; the Hill-parameter search
    covers the paper's arrangement only). ``urdf`` is the robot model (default: the shipped
    biped5.urdf). Every file is written through a temporary name and renamed.
    With template axes in ``grid`` the sweep files hold every template point, and the figures,
    statistics and report (and the returned sweep's ``dataset``) show the main sweep's optimum
    template point. ``figure_workers``: processes that draw the figures while the study goes on
    (:class:`FigureDrawer`; default: one less than ``jobs``, else than the cores, so none for
    ``jobs=1``); 0 draws them here, one after another. The files are the same.
    ``costs``, ``cost`` and ``cost_level`` (:func:`~biped_hill.sweep.run_sweep`) apply to the main
    sweep (its extra COT_<level>_<model> variables and its optimum rule) and ``cost`` at
    ``cost_level`` is the muscle search's objective; the comparison sweeps keep COT_Fh.
    The figures are PNGs of ``dpi`` dots per inch (default 100; the report shows them);
    ``fig_format`` "pdf" or "svg" writes each also in that format beside its PNG
    (``files["figure_<name>_<format>"]``).
    ``speed`` (m/s, :func:`~biped_hill.sweep.run_sweep`'s) runs every sweep at that average running
    speed: the template's xd0 solved for it (each sweep's anchor and each template point its own).
    """
    from .costs import cost_pairs
    from .model import load_robot
    from .params import FeasibilityRules
    from .sweep import SweepGrid

    robot = load_robot(urdf)  # a bad model fails here, before any work
    cost_pairs(costs, (grid or SweepGrid()).hill_convention, (cost, cost_level))  # refused before any work
    timings = {}
    timed = _timer(timings)
    out = Path(out_dir)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    grid, rules = grid or SweepGrid(), rules or FeasibilityRules()
    setup = _Setup(
        robot=robot,
        grid=grid,
        sampling=sampling,
        anchor=anchor,
        clearance=clearance,
        rules=rules,
        verify_settings=verify_settings,
        fig_dir=out / "figures",
        cost=(cost, cost_level),
    )
    same = dict(jobs=jobs, progress=progress, scheduler=scheduler, clearance=clearance, rules=rules, urdf=urdf)
    if speed is not None:  # only when given: the default call of run_sweep stays as it was
        same["speed"] = speed
    files = {}
    with timed("sweeps"):
        main_costs = dict(costs=tuple(costs), cost=cost, cost_level=cost_level)
        runs, physical = _run_sweeps(out, grid, sampling, anchor, rules, same, files, main_costs)
    if figure_workers is None:  # one core stays with the study; jobs=1 keeps everything in this process
        figure_workers = (jobs or os.cpu_count() or 1) - 1
    if fig_format not in ("png", "pdf", "svg"):
        from .errors import ParameterError

        raise ParameterError("fig_format", fig_format, "must be png, pdf or svg")
    extra = () if fig_format == "png" else (fig_format,)
    drawer = FigureDrawer(figure_workers, DPI if dpi is None else dpi, extra)
    try:
        found = _optimum_study(setup, runs, drawer, timed)
        studies = (None, None, None)
        with timed("convention and arrangement studies"):
            if found.best is not None:
                studies = _comparisons(setup, runs, found)
        with timed("figures"):
            figs = drawer.wait()
    finally:
        drawer.close()
    files.update({f"figure_{k}": v for k, v in figs.items()})
    files.update({f"figure_{k}_{f}": Path(v).with_suffix(f".{f}") for k, v in figs.items() for f in extra})
    with timed("report"):
        files.update(_write_report(out, setup, runs, physical, found, studies, figs))
    best = found.best
    result, summary = (None, None) if best is None else (best.result, best.summary)
    return Reproduction(runs[(anchor, grid.hill_convention)], result, found.verification, files, timings, summary)
