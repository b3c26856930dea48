"""The report's main sections: the paper's numbers against ours, Table 2, the trends, the optimum gait,
its verification and the figures; and :func:`build_blocks`, which computes the facts (by
:mod:`biped_hill.analysis`) and assembles every section in order.
"""

from __future__ import annotations

import json

import numpy as np

from .. import __version__
from ..analysis import (
    FLAT_TOL,
    anchor_run,
    check_trends,
    grid_conclusions,
    grid_statistics,
    muscle_names,
    our_numbers,
    paper_muscle,
    physical_comparison,
    rejection_reasons,
)
from ..paper import FH1_EXCESS, PAPER, PAPER_ARRANGEMENT, TABLE2, TABLE2_KINDS
from .answer import answer_section, computed_text
from .blocks import Figure, Heading, Paragraph, Table
from .comparisons import (
    anchor_section,
    arrangement_section,
    convention_section,
    costs_section,
    fair_arrangement_section,
    grid_section,
    muscle_search_skipped,
    muscle_section,
    physical_section,
)
from .text import cite_model, fmt_gait, fmt_pct, fmt_point, trend_verdict
from .torso import torso_section


def title_section(sweep) -> list:
    """The title and what was computed (:func:`build_blocks` puts the answer between them)."""
    ds = sweep.dataset
    text = f"biped_hill {__version__}. {computed_text(sweep)}"
    arrangement = ds.attrs.get("arrangement", PAPER_ARRANGEMENT)
    if arrangement != PAPER_ARRANGEMENT:  # the paper's muscles need no introduction
        names = ", ".join(str(m) for m in ds["muscle"].values)
        n, sharing = ds.sizes["muscle"], ds.attrs["sharing"]
        text += f" Muscle arrangement {arrangement} ({n} muscles: {names}), sharing {sharing}."
    if "collapsed" in ds.attrs:  # axes that move nothing for the arrangement (SweepGrid.collapsed)
        from ..sweep import collapse_text

        text += f" The sweep {collapse_text(json.loads(ds.attrs['collapsed']))}."
    return [Heading(1, "biped_hill: reproduction of the Hill-muscle running study"), Paragraph(text)]


def no_optimum_section(reasons) -> list:
    """No feasible gait: say so, with the most common reasons ((reason, count) pairs)."""
    text = "No gait of the grid is feasible: there is no optimum to report."
    if reasons:
        text += " Most common reasons: " + "; ".join(f"{r} ({n} gaits)" for r, n in reasons[:5]) + "."
    return [Paragraph(text)]


def _causes(mine, hill, whole, opt, single: bool = True) -> dict:
    """The likely cause of each difference to the paper (mine: OurNumbers, whole: SliceStats;
    ``single``: the paper's arrangement)."""
    cot_f = (
        "COT_F = joint-level COT exactly (a closed-form identity the tests hold); it depends on the plan "
        "only: the anchor of the template, the mirrored swing leg and the periodic flight quintics."
        if single
        else "Another arrangement than the paper's: COT_F depends on how its sharing rule splits the planned "
        "joint torques among the muscles (see 'Muscle arrangements' for the joint-level COT)."
    )
    return {
        "cot_pmb": "Same template: our a_i, t_s, t_f and L match the sanity values of the specification "
        f"({cite_model('The gait plan')}; the paper itself states none of them). W_PMB = int |F_r dr/dt| dt over "
        "stance; the paper does not say how it integrated the template work.",
        "optimum": "The muscle geometry is a reconstruction (the paper's figures are missing); the COT_Fh "
        "landscape depends on it through the moment arms.",
        "cot_f": cot_f,
        "cot_fh": f"With Table 1's tendon (k2 = {mine.k2_1:g} N/m) the peak muscle-1 tension stretches the tendon by "
        f"{100 * mine.stretch_1:.1f} cm: elastic storage changes the contractile work. At this optimum COT_Fh "
        f"{'<' if opt.cot_fh < opt.cot_f else '>='} COT_F; over the feasible grid {whole.n_fh_above_f} of "
        f"{whole.n_feasible} gaits have COT_Fh > COT_F (median ratio {whole.median_ratio:.2f}), see 'Conclusions "
        "over the whole grid'. The Hill convention matters most: see 'The paper's sign conventions, explained'.",
        "peak_t1": "Set by the body weight on the stance knee and the knee moment arm (L_ex, theta_ex_knee).",
        "peak_fh1": f"F_h = F - k1 (x_a - x_a0) - c1 dx_a/dt with F = {'T' if hill.force_sign > 0 else '-T'} "
        f"(the {hill.convention} convention): the parallel spring and damper shift the peak; "
        f"magnitudes are compared (the paper writes -{PAPER['peak_fh1']:g} N).",
    }


def _cells(n) -> dict:
    """Our text and the difference to the paper for each row of the side-by-side table (OurNumbers)."""
    out = {
        "cot_pmb": (f"{n.cot_pmb.value:.3f}", fmt_pct(n.cot_pmb)),
        "optimum": (fmt_point(n.optimum), "same" if n.same_optimum else "differs"),
        "cot_f": (f"{n.cot_f.value:.3f}", fmt_pct(n.cot_f)),
        "cot_fh": (f"{n.cot_fh.value:.3f}", fmt_pct(n.cot_fh)),
        "peak_t1": (f"{n.peak_t1.value:.0f}", fmt_pct(n.peak_t1)),
        "peak_fh1": (f"{n.peak_fh1.value:.0f} ({n.fh1_excess:+.1f} % vs T_1 in magnitude)", fmt_pct(n.peak_fh1)),
    }
    p = n.at_paper_point
    if p is not None:
        mark = "" if p.feasible else " (infeasible)"
        for key, c, fmt in (("cot_f", p.cot_f, ".3f"), ("cot_fh", p.cot_fh, ".3f")):
            out[f"pp_{key}"] = (f"{c.value:{fmt}}{mark}", fmt_pct(c))
        out["pp_peak_t1"] = (f"{p.peak_t1.value:.0f}{mark}", fmt_pct(p.peak_t1))
        out["pp_peak_fh1"] = (f"{p.peak_fh1.value:.0f}{mark}", fmt_pct(p.peak_fh1))
    return out


def _labels(muscle: str | None) -> dict:
    """Each row's label and the paper's value; ``muscle`` names the paper's muscle 1 in an arrangement."""
    t1 = "peak stance-knee tension T_1" if muscle is None else f"peak tension of {muscle} (the paper's T_1)"
    fh1 = "peak contractile force of muscle 1" if muscle is None else f"peak contractile force of {muscle}"
    return {
        "cot_pmb": ("PMB template COT", f"{PAPER['cot_pmb']:g}"),
        "optimum": ("optimum (theta_knee, L_ex, theta_ex_knee, theta_ex_hip)", fmt_point(PAPER["optimum"])),
        "cot_f": ("COT_F at the optimum", f"{PAPER['cot_f']:g}"),
        "cot_fh": ("COT_Fh at the optimum", f"{PAPER['cot_fh']:g}"),
        "peak_t1": (f"{t1} at the optimum [N]", f"{PAPER['peak_t1']:g}"),
        "peak_fh1": (f"{fh1} at the optimum [N]", f"{PAPER['peak_fh1']:g} ({100 * FH1_EXCESS:.0f} % above T_1)"),
        "pp_cot_f": ("COT_F at the paper's optimum point", f"{PAPER['cot_f']:g}"),
        "pp_cot_fh": ("COT_Fh at the paper's optimum point", f"{PAPER['cot_fh']:g}"),
        "pp_peak_t1": ("peak T_1 at the paper's optimum point [N]", f"{PAPER['peak_t1']:g}"),
        "pp_peak_fh1": ("peak F_h,1 at the paper's optimum point [N]", f"{PAPER['peak_fh1']:g}"),
    }


def paper_table_section(mine, other, anchors: tuple, hill, whole, opt, muscle: str | None = None) -> list:
    """The paper's numbers against ours (OurNumbers of the main anchor, and of the other or None)."""
    causes = _causes(mine, hill, whole, opt, muscle is None)
    ours, theirs = _cells(mine), None if other is None else _cells(other)
    rows = []
    for key, (label, paper_text) in _labels(muscle).items():
        if key not in ours:
            continue
        text, diff = ours[key]
        row = [label, paper_text, text] + ([] if theirs is None else [theirs.get(key, ("", ""))[0]])
        cause = "The paper's optimum point of our grid." if key.startswith("pp_") else causes.get(key, "")
        rows.append((*row, diff, cause))
    header = ["quantity", "paper", f"ours, anchor {anchors[0]}"]
    header += [] if other is None else [f"ours, anchor {anchors[1]}"]
    header += [f"difference (anchor {anchors[0]})", "likely cause"]
    return [Heading(2, "The paper's numbers against ours"), Table(header, rows)]


def table2_rows(
    cot_pmb: float, optima: dict, convention: str, anchor: str, muscles=None, arrangement: str = PAPER_ARRANGEMENT
) -> list:
    """Our models for Table 2: (name, COT, the gait it was taken at). ``optima`` maps (anchor, Hill
    convention) to each sweep's optimum (None: none feasible); ``muscles`` is the optimum's MuscleOptimum."""
    of = "" if arrangement == PAPER_ARRANGEMENT else f", {arrangement} arrangement"
    name_f = "The 5-link biped without muscles, COT_F"
    if of:
        name_f = f"The 5-link biped at the muscle ends, COT_F ({arrangement} arrangement)"
    rows = [("PMB model with degree-4 path", cot_pmb, "the template of every gait")]
    for (anc, conv), o in optima.items():
        if o is None:
            continue
        if conv == convention:
            rows.append((name_f, o.cot_f, fmt_gait(o, anc)))
        rows.append((f"The 5-link biped with muscles, COT_Fh ({conv} convention{of})", o.cot_fh, fmt_gait(o, anc)))
    if muscles is not None:
        g = muscles.geometry
        gait = (
            f"{np.degrees(muscles.theta_knee):.4g} deg, {g.l_ex:g} m, {np.degrees(g.theta_ex_knee):.4g} deg, "
            f"{np.degrees(g.theta_ex_hip):.4g} deg (the optimum, anchor {anchor}), k1 {muscles.hill.k1:.4g} N/m, "
            f"k2 {muscles.hill.k2:.4g} N/m"
        )
        name = f"The 5-link biped with optimized Hill muscles, COT_Fh ({muscles.hill.convention} convention)"
        rows.append((name, muscles.cot_fh, gait))
    return rows


def table2_section(ours: list) -> list:
    """Table 2 of the paper with our models ((name, COT, gait) rows) below, each row with the kind
    of cost it is (:data:`~biped_hill.paper.TABLE2_KINDS`; ours and the paper's models: mechanical)."""
    t2 = [(name, f"{cot:g}", "", TABLE2_KINDS[name][0], "reference of the paper", "") for name, cot in TABLE2]
    paper_gait = f"{fmt_point(PAPER['optimum'])} (the paper's optimum)"
    mech = "mechanical (|work|)"
    t2 += [
        ("PMB model with degree-4 path (paper)", f"{PAPER['cot_pmb']:g}", "", mech, "paper", "its template"),
        ("The 5-link biped without muscles, COT_F (paper)", f"{PAPER['cot_f']:g}", "", mech, "paper", paper_gait),
        ("The 5-link biped with muscles, COT_Fh (paper)", f"{PAPER['cot_fh']:g}", "", mech, "paper", paper_gait),
    ]
    t2 += [(f"{name} (ours)", "", f"{cot:.3f}", mech, "this package", gait) for name, cot, gait in ours]
    header = ("biped system", "COT (paper)", "COT (ours)", "kind of cost", "source", "gait it was taken at")
    text = (
        "The kind of each cost: metabolic (muscles' chemical energy), electrical (motors' energy) or mechanical "
        '(actuator work); rows of different kinds are not one kind of number (the section "What running costs" '
        "sets them beside each other by kind)."
    )
    return [Heading(2, "Table 2: cost of transport of biped systems"), Paragraph(text), Table(header, t2)]


def trends_section(trends: list) -> list:
    """The paper's trends (a list of Trend), one by one."""
    text = (
        "For each claim, the adjacent pairs of feasible gaits along its parameter (all other parameters fixed) "
        f"that rise, fall, or stay within {100 * FLAT_TOL:g} %. A claim holds when every pair that changes moves "
        "its way, does not hold when none does, and is mixed when some rise and others fall (with how many of "
        "the changing pairs move its way)."
    )
    rows = [
        (t.claim, trend_verdict(t), *((t.rises, t.falls, t.flat) if t.counted else ("-", "-", "-")), t.detail)
        for t in trends
    ]
    header = ("claim", "verdict", "rise", "fall", f"within {100 * FLAT_TOL:g} %", "evidence")
    return [Heading(2, "The paper's trends, checked one by one"), Paragraph(text), Table(header, rows)]


def _peaks(values, names) -> str:
    if names is None:
        return " ".join(f"{x:.0f}" for x in values)
    return ", ".join(f"{n} {x:.0f}" for n, x in zip(names, values, strict=True))


def optimum_section(s, names=None) -> list:
    """The optimum gait's scalar results (a Summary); ``names``: the arrangement's muscles (None: the paper's)."""
    tensions = "peak tensions T_1..T_4 [N]" if names is None else "peak tensions [N]"
    rows = [
        ("COT_F / COT_joint / COT_Fh", f"{s.cot_f:.4f} / {s.cot_joint:.4f} / {s.cot_fh:.4f}"),
        ("F_max [N]", f"{s.f_max:.1f}"),
        (tensions, _peaks(s.peak_tension, names)),
        ("peak contractile forces [N]", _peaks(s.peak_fh, names)),
        ("stance / flight time [s]; step length [m]", f"{s.t_stance:.6f} / {s.t_flight:.6f}; {s.step_length:.6f}"),
        ("touch-down hip error (dx, dz) [m]", "({:.5f}, {:.5f})".format(*s.touchdown_hip_error)),
        ("touch-down impulse (x, z) [N s]", "({:.3f}, {:.3f})".format(*s.touchdown_impulse)),
        ("impact energy loss [J]", f"{s.impact_energy_loss:.2f}"),
        ("minimum swing-toe height [m]", f"{s.min_swing_toe_height:.4f} at t = {s.min_swing_toe_height_time:.4f} s"),
        ("minimum stance GRF_z [N]; take-off GRF_z [N]", f"{s.min_grf_z:.2f}; {s.takeoff_grf[1]:.2f}"),
        ("max friction ratio |GRF_x|/GRF_z", f"{s.max_friction_ratio:.3f}"),
        ("feasible under the paper's rules", "yes" if s.feasible else "no: " + "; ".join(s.infeasible_reasons)),
    ]
    text = (
        "The paper's rules: every moment arm keeps its sign and the stance ground reaction pushes; the swing toe's "
        "depth, the touch-down impulse's sign and the tendon strains above are reported, not judged (the physical "
        "preset judges them: section 'Under physical rules')."
    )
    return [Heading(2, "The optimum gait"), Table(("quantity", "value"), rows), Paragraph(text)]


def _none_or(value, fmt: str) -> str:
    return "none" if value is None else format(value, fmt)


def _yes_no(value) -> str:
    return "not checked" if value is None else ("yes" if value else "no")


def verification_section(verification) -> list:
    """The forward-dynamics check of the optimum (a Verification), level by level."""
    rows = []
    for name, lv in verification.levels.items():
        toe = lv.touchdown_toe_error
        rows.append(
            (
                name,
                "yes" if lv.tracks_plan else "no",
                _yes_no(lv.lands_on_plan),
                f"{lv.max_angle_error_stance:.2e}",
                f"{lv.max_angle_error_flight:.2e}",
                f"{lv.max_hip_error:.2e}",
                _none_or(lv.touchdown_time, ".4f"),
                f"{verification.planned_touchdown_time:.4f}",
                _none_or(lv.touchdown_time_error, "+.4f"),
                "none" if toe is None else "({:+.4f}, {:+.4f})".format(*toe),
                _none_or(lv.impact_energy_loss, ".2f"),
            )
        )
    header = (
        "level",
        "tracks the plan until contact",
        "lands on the plan",
        "max angle error stance [rad]",
        "flight [rad]",
        "max hip error [m]",
        "simulated touch-down [s]",
        "planned touch-down [s]",
        "touch-down time error [s]",
        "foothold error (dx, dz) [m]",
        "impact loss [J]",
    )
    levels = verification.levels.items()
    reasons = [f"{n}: {lv.early_touchdown_reason}." for n, lv in levels if lv.early_touchdown_reason is not None]
    text = (
        "Early touch-down, "
        + " ".join(reasons)
        + " The foothold error is the simulated swing toe at touch-down minus the plan's at t_f."
        if reasons
        else "The simulated touch-down comes at the planned time at every level."
    )
    text += (
        " 'Tracks the plan until contact': the joint angles stay within the target of the plan until the"
        " simulated touch-down; 'lands on the plan': the touch-down within the verification's time and"
        " foothold tolerances. One open-loop step is simulated: whether the gait repeats is not checked"
        " here (biped-hill verify --steps N)."
    )
    return [Heading(3, "Verification by forward dynamics"), Table(header, rows), Paragraph(text)]


def figures_section(figures: dict) -> list:
    """Every figure (name -> (path, caption))."""
    return [Heading(2, "Figures")] + [Figure(path, caption) for path, caption in figures.values()]


def build_blocks(
    sweep,
    optimum_result,
    verification,
    figures: dict,
    alt=None,
    muscles=None,
    conventions=None,
    grids=None,
    table2=None,
    arrangements=None,
    physical=None,
    summary=None,
    costs=None,
    fair=None,
    torso=None,
) -> list:
    """The report as a list of blocks (:mod:`biped_hill.report.blocks`).

    ``alt`` = (SweepResult, its optimum's result[, Summary]) for the other anchor, shown beside;
    ``muscles`` = the MuscleOptimum of the optimum gait; ``conventions`` = the
    :class:`~biped_hill.analysis.ConventionComparison`; ``grids`` = a list of
    :class:`~biped_hill.analysis.GridStats` (default: the main sweep's); ``table2`` = our models as
    (name, COT, the gait it was taken at) rows; ``arrangements`` = ArrangementRow list;
    ``physical`` = the SweepResult of the physical preset (its section comes before the figures);
    ``summary`` = the optimum gait's Summary (default ``optimum_result.summary``; under another
    arrangement than the paper's, its plan's facts with the arrangement's muscles); ``fair`` =
    (FairRow list, FairBudget) of :func:`~biped_hill.studies.fair_arrangement_study`, shown
    instead of ``arrangements`` as the "Muscle arrangements" section; ``torso`` = (held, free)
    GaitResults for "What holds the torso" (:mod:`biped_hill.report.torso`).
    """
    ds, opt = sweep.dataset, sweep.optimum
    blocks = title_section(sweep)
    if opt is None:
        return blocks + no_optimum_section(rejection_reasons(ds))
    s = summary or optimum_result.summary
    names = muscle_names(optimum_result)
    k = paper_muscle(names)
    single = bool(optimum_result.arrangement.labels)  # the paper's numbered muscles
    mine = our_numbers(sweep, s, optimum_result.hill, k)
    grids = grids or [grid_statistics(ds)]
    blocks[1:1] = answer_section(sweep, s, mine, grids, muscles, physical)  # the answer first, after the title
    other = runs = None
    if alt is not None and alt[0].optimum is not None:
        alt_summary = alt[2] if len(alt) > 2 else alt[1].summary
        other = our_numbers(alt[0], alt_summary, alt[1].hill, k)
        runs = [anchor_run(sweep, s), anchor_run(alt[0], alt_summary)]
    anchors = (ds.attrs.get("anchor", "hip"), None if alt is None else alt[0].dataset.attrs.get("anchor"))
    muscle = None if single else names[k]
    blocks += paper_table_section(mine, other, anchors, optimum_result.hill, grids[0].whole, opt, muscle)
    blocks += [] if runs is None else anchor_section(runs)
    blocks += [] if conventions is None else convention_section(conventions)
    blocks += grid_section(grids, grid_conclusions(grids[0]))
    if fair is not None:
        blocks += fair_arrangement_section(*fair)
    else:
        blocks += arrangement_section(arrangements) if arrangements else []
    convention = optimum_result.hill.convention
    blocks += table2_section(table2 or table2_rows(s.cot_pmb, {(anchors[0], convention): opt}, convention, anchors[0]))
    blocks += [] if costs is None else costs_section(*costs)
    blocks += trends_section(check_trends(ds))
    blocks += optimum_section(s, None if single else names)
    blocks += [] if verification is None else verification_section(verification)
    if muscles is not None:
        blocks += muscle_section(muscles)
    elif not single:
        blocks += muscle_search_skipped(optimum_result.arrangement.name)
    blocks += [] if physical is None else physical_section(physical_comparison(sweep, physical))
    blocks += [] if torso is None else torso_section(*torso)
    return blocks + figures_section(figures)


def physical_blocks(sweep, physical) -> list:
    """The "physical" column: the grid's optimum under the --physical preset (COM anchor,
    clearance 0.02 m, strict rules) beside the study's, and which of the paper's trends hold there."""
    return physical_section(physical_comparison(sweep, physical))
