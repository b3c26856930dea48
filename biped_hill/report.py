"""The study report: our numbers beside the paper's, the paper's trends checked, figures.

The report is built once as a list of blocks (headings, paragraphs, tables, figures) and
written both as Markdown (figures linked) and as self-contained HTML (figures embedded as
base64 PNG). Every number in it is computed from the sweep, the optimum's gait and its
verification.
"""

from __future__ import annotations

import base64
import html
import itertools
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .analysis import FLAT_TOL, check_trends, grid_statistics, paper_point
from .paper import PAPER, TABLE2
from .sweep import SweepResult


# ---------------------------------------------------------------------------- content
def _at(ds, point: dict, var: str):
    sel = ds[var].sel({k: v for k, v in point.items()})
    return sel.values.item() if sel.size == 1 else sel.values


def _pct(ours, paper):
    return f"{100.0 * (ours - paper) / paper:+.0f} %"


def _our_values(sweep: SweepResult, result) -> dict:
    """Our number for each row of the side-by-side table: key -> (text, difference to the paper)."""
    ds, opt, s = sweep.dataset, sweep.optimum, result.summary
    out = {
        "cot_pmb": (f"{s.cot_pmb:.3f}", _pct(s.cot_pmb, PAPER["cot_pmb"])),
        "optimum": (
            f"{opt.theta_knee:g} deg, {opt.l_ex:g} m, {opt.theta_ex_knee:g} deg, {opt.theta_ex_hip:g} deg",
            "same"
            if (opt.theta_knee, opt.l_ex, opt.theta_ex_knee, opt.theta_ex_hip) == PAPER["optimum"]
            else "differs",
        ),
        "cot_f": (f"{opt.cot_f:.3f}", _pct(opt.cot_f, PAPER["cot_f"])),
        "cot_fh": (f"{opt.cot_fh:.3f}", _pct(opt.cot_fh, PAPER["cot_fh"])),
        "peak_t1": (f"{s.peak_tension[0]:.0f}", _pct(s.peak_tension[0], PAPER["peak_t1"])),
        "peak_fh1": (
            f"{s.peak_fh[0]:.0f} ({100 * (abs(s.peak_fh[0]) / abs(s.peak_tension[0]) - 1):+.1f} % vs T_1 in magnitude)",
            _pct(abs(s.peak_fh[0]), PAPER["peak_fh1"]),
        ),
    }
    point = paper_point(ds)
    if point is not None:
        feasible = "" if bool(_at(ds, point, "feasible")) else " (infeasible)"
        t1 = float(ds["peak_tension"].sel(point).sel(muscle=1))
        fh1 = float(ds["peak_Fh"].sel(point).sel(muscle=1))
        cot_f, cot_fh = _at(ds, point, "COT_F"), _at(ds, point, "COT_Fh")
        out["pp_cot_f"] = (f"{cot_f:.3f}{feasible}", _pct(cot_f, PAPER["cot_f"]))
        out["pp_cot_fh"] = (f"{cot_fh:.3f}{feasible}", _pct(cot_fh, PAPER["cot_fh"]))
        out["pp_peak_t1"] = (f"{t1:.0f}{feasible}", _pct(t1, PAPER["peak_t1"]))
        out["pp_peak_fh1"] = (f"{fh1:.0f}{feasible}", _pct(abs(fh1), PAPER["peak_fh1"]))
    return out


def _anchor_explanation(sweep: SweepResult, result, alt) -> list:
    """What anchoring the template to the hip or to the COM changes, with the numbers."""
    alt_sweep, alt_result = alt
    runs = [
        (sweep.dataset.attrs.get("anchor", "hip"), sweep, result.summary),
        (alt_sweep.dataset.attrs.get("anchor"), alt_sweep, alt_result.summary),
    ]
    rows, trend = [], []
    for name, sw, s in runs:
        cot = sw.dataset["COT_F"].isel(L_ex=0, theta_ex_knee=0, theta_ex_hip=0, k1=0, k2=0, c1=0, x_a0=0)
        trend.append((name, bool(np.all(np.diff(cot.values) < 0))))
        impulse = sw.dataset["touchdown_impulse_z"].values
        loss = sw.dataset["impact_energy_loss"].values
        hip = np.hypot(sw.dataset["touchdown_hip_error_x"].values, sw.dataset["touchdown_hip_error_z"].values)
        rows.append(
            (
                name,
                ", ".join(f"{k:g}: {c:.4f}" for k, c in zip(cot["theta_knee"].values, cot.values, strict=True)),
                f"{np.max(np.abs(impulse)):.3g}",
                f"{np.max(loss):.3g}",
                f"{np.max(hip):.2g}",
                f"{s.f_max:.0f}",
                f"{sw.optimum.cot_fh:.3f}",
            )
        )
    text = (
        "The paper plans the hip on the template path and treats it as the whole mass. The multibody centre of "
        "mass then leaves the ground with another velocity than the template's: the flight misses the next "
        "step's start, the periodic touch-down needs a ground impulse that pulls (negative vertical part) and "
        "dissipates kinetic energy. With the COM on the template path, the hip follows from an implicit "
        "equation solved by Newton's method (derivatives by implicit differentiation); the COM then leaves the "
        "ground with exactly the template's take-off state, flies ballistically onto the next step's start and "
        "needs no touch-down impulse, and the ground reaction is the template's leg force (zero at touch-down "
        "and take-off). The hip sits lower under the COM, so the stance knee bends more and its peak force "
        "changes (F_max of each optimum below). "
        + " ".join(
            f"With the {name} anchor COT_F {'falls' if falls else 'does not fall'} monotonically with theta_knee."
            for name, falls in trend
        )
    )
    return [
        ("h", 3, "Anchoring the template to the hip or to the centre of mass"),
        ("p", text),
        (
            "table",
            (
                "anchor",
                "COT_F at theta_knee (deg: value)",
                "largest magnitude of the touch-down impulse z [N s]",
                "largest impact energy loss [J]",
                "largest touch-down hip residual [m]",
                "F_max of the optimum [N]",
                "COT_Fh of the optimum",
            ),
            rows,
        ),
    ]


def physical_blocks(sweep: SweepResult, physical: SweepResult) -> list:
    """The "physical" column: the grid's optimum under the --physical preset (COM anchor,
    clearance 0.02 m, strict rules) beside the study's, and which of the paper's trends hold there."""
    from collections import Counter

    def optimum(sw):
        o = sw.optimum
        if o is None:
            return ["none feasible"] * 4
        point = f"{o.theta_knee:g} deg, {o.l_ex:g} m, {o.theta_ex_knee:g} deg, {o.theta_ex_hip:g} deg"
        return [point, f"{o.cot_f:.3f}", f"{o.cot_fh:.3f}", f"{o.f_max:.0f}"]

    ours, phys = optimum(sweep), optimum(physical)
    names = ("optimum (theta_knee, L_ex, theta_ex_knee, theta_ex_hip)", "COT_F", "COT_Fh", "F_max [N]")
    paper = ("84 deg, 0.15 m, 175 deg, 155 deg", f"{PAPER['cot_f']:g}", f"{PAPER['cot_fh']:g}", "")
    rows = [(n, p, a, b) for n, p, a, b in zip(names, paper, ours, phys, strict=True)]
    rows.append(("feasible gaits", "", f"{sweep.n_feasible} of {sweep.n_gaits}", f"{physical.n_feasible}"))
    reasons = Counter(
        r for text in physical.dataset["infeasible_reasons"].values.ravel() for r in str(text).split("; ") if r
    )
    why = "; ".join(f"{r} ({n} gaits)" for r, n in reasons.most_common())
    trends = [
        (a.claim, a.verdict, b.verdict)
        for a, b in zip(check_trends(sweep.dataset), check_trends(physical.dataset), strict=True)
    ]
    text = (
        "The physical column plans every gait with the multibody centre of mass on the template (exactly periodic, "
        "no touch-down impulse), a swing leg whose toe stays 2 cm above the ground in stance and both toes above "
        "the ground in flight until the planned touch-down, and rejects also ground penetration, a pulling "
        "touch-down impulse, friction above mu and tendon strain above the limit. "
        + (f"Reasons for rejection on the grid: {why}." if why else "No gait of the grid is rejected.")
    )
    return [
        ("h", 2, "Under physical rules"),
        ("p", text),
        ("table", ("quantity", "paper", "ours, the study", "physical"), rows),
        ("table", ("claim", "verdict, the study", "verdict, physical"), trends),
    ]


def _muscle_section(opt) -> list:
    """Whether the paper's claim (the best Hill muscle is a bare force actuator) holds."""
    h = opt.hill
    verdict = "holds" if opt.paper_claim_holds else "does not hold"
    better = opt.cot_fh < opt.cot_f
    text = (
        f"The paper concludes that optimizing the stiffnesses drives the parallel spring to zero and the series "
        f"spring to infinity, i.e. that the best Hill muscle is a bare force actuator. Searching k1 in "
        f"[{opt.space.k1[0]:g}, {opt.space.k1[1]:g}] N/m and k2 in [{10 ** opt.space.log10_k2[0]:g}, "
        f"{10 ** opt.space.log10_k2[1]:g}] N/m (c1 and x_a0 of Table 1) for the optimum gait, differential evolution "
        f"(seed {opt.seed}) and a bounded local polish find k1 = {h.k1:.4g} N/m and k2 = {h.k2:.4g} N/m, where "
        f"COT_Fh = {opt.cot_fh:.4f} against {opt.cot_fh_table1:.4f} with Table 1 and {opt.cot_f:.4f} for the bare "
        f"actuator. The claim {verdict} here. At the peak muscle-end force ({opt.f_max:.0f} N) the optimum's "
        f"tendon holds {opt.f_max**2 / (2 * h.k2):.0f} J of elastic energy. "
        + (
            "A compliant tendon makes the step cheaper than the bare actuator: in stance it stores elastic energy "
            "while the knee muscle lengthens under load and returns it when the muscle shortens, so the "
            "contractile element does less absolute work than the muscle ends. A soft tendon (small k2) costs "
            "much more (the contractile element then travels far), a stiff one tends to the bare actuator."
            if better
            else "No compliant tendon beats the bare actuator for this gait: the stored elastic energy cannot be "
            "returned at the right time, and the contractile element works against the springs."
        )
    )
    rows = [
        ("k1 [N/m]", f"{h.k1:.4g}"),
        ("k2 [N/m]", f"{h.k2:.4g}"),
        (
            "COT_Fh at the optimum / with Table 1 / bare actuator COT_F",
            f"{opt.cot_fh:.4f} / {opt.cot_fh_table1:.4f} / {opt.cot_f:.4f}",
        ),
        (
            "peak |F_h| at the optimum / with Table 1 / bare max |T| [N]",
            f"{opt.f_max_fh:.0f} / {opt.f_max_fh_table1:.0f} / {opt.f_max:.0f}",
        ),
        ("paper's claim (k1 -> 0, k2 -> upper bound)", verdict),
        ("evaluations", str(opt.evaluations)),
    ]
    return [
        ("h", 2, "Which muscle parameters make the Hill muscle pay off"),
        ("p", text),
        ("table", ("quantity", "value"), rows),
    ]


def _fmt_gait(o, anchor: str) -> str:
    """An Optimum's gait in the paper's units, with the anchor and the Hill convention."""
    return (
        f"{o.theta_knee:g} deg, {o.l_ex:g} m, {o.theta_ex_knee:g} deg, {o.theta_ex_hip:g} deg "
        f"(optimum, anchor {anchor}, {o.hill_convention} convention)"
    )


def _fmt_best(best) -> str:
    if best is None:
        return "none feasible"
    return (
        f"{best.theta_knee:g} deg, {best.l_ex:g} m, {best.theta_ex_knee:g} deg, {best.theta_ex_hip:g} deg: "
        f"COT_F {best.cot_f:.3f}, COT_Fh {best.cot_fh:.3f}, F_max {best.f_max:.0f} N"
    )


def _grid_section(stats: list) -> list:
    """Conclusions over the whole feasible grid, for each anchor and convention (GridStats list)."""
    rows, per = [], []
    for st in stats:
        w = st.whole
        rows.append(
            (
                st.anchor,
                st.hill_convention,
                f"{w.n_feasible} of {w.n_gaits}",
                f"{w.n_fh_above_f} of {w.n_feasible}",
                f"{w.median_ratio:.3f}",
                _fmt_best(w.best),
            )
        )
        for sl in st.per_l_ex:
            per.append(
                (
                    st.anchor,
                    st.hill_convention,
                    f"{sl.l_ex:g}",
                    f"{sl.n_fh_above_f} of {sl.n_feasible}",
                    f"{sl.median_ratio:.3f}",
                    _fmt_best(sl.best),
                )
            )
    first = stats[0]
    ratios = [(sl.l_ex, sl.median_ratio) for sl in first.per_l_ex]
    finite = sorted((l, r) for l, r in ratios if np.isfinite(r))
    shrink = ""
    if len(finite) > 1:
        grows = all(a[1] > b[1] for a, b in itertools.pairwise(finite))  # L_ex ascending
        shrink = (
            f" With the {first.anchor} anchor and the {first.hill_convention} convention the median ratio "
            + ("grows as L_ex shrinks" if grows else "does not grow monotonically as L_ex shrinks")
            + " ("
            + ", ".join(f"L_ex {l:g} m: {r:.3f}" for l, r in finite)
            + ")."
        )
    edge = ""
    best = first.whole.best
    if best is not None and len(first.per_l_ex) > 1:
        l_values = [sl.l_ex for sl in first.per_l_ex]
        if best.l_ex == max(l_values):
            limit = sorted(l_values)[-2]
            capped = [sl.best for sl in first.per_l_ex if sl.l_ex <= limit and sl.best is not None]
            capped_best = min(capped, key=lambda o: o.cot_fh) if capped else None
            edge = (
                f" The optimum sits on the grid's edge L_ex = {best.l_ex:g} m; the paper limits L_ex by the robot's "
                "geometry without giving the limit, so the best gait of each L_ex value is listed. With L_ex limited "
                f"to {limit:g} m the optimum is {_fmt_best(capped_best)}."
            )
    text = (
        "A single optimum says little about whether the Hill muscle pays off. Over the feasible gaits of each "
        "sweep: how many have COT_Fh > COT_F (the contractile elements cost more than a bare force actuator at the "
        "muscle ends), and the median of COT_Fh / COT_F." + shrink + edge
    )
    header = ("anchor", "Hill convention", "feasible gaits", "COT_Fh > COT_F", "median COT_Fh / COT_F")
    return [
        ("h", 2, "Conclusions over the whole grid"),
        ("p", text),
        ("table", header + ("optimum (smallest COT_Fh)",), rows),
        ("h", 3, "Per L_ex value"),
        (
            "table",
            ("anchor", "Hill convention", "L_ex [m]", "COT_Fh > COT_F", "median COT_Fh / COT_F", "best gait"),
            per,
        ),
    ]


def _convention_section(cmp) -> list:
    """The paper's two sign conventions side by side (a ConventionComparison)."""
    names = list(cmp.facts)
    text = (
        "The paper mixes two sign conventions. Its eq. (2), Q = +F dx/dq, makes its muscle force F "
        "compression-positive (it reports F_1 = -3341 N for a pulling knee muscle), while its Hill equations "
        "(7)-(9) are written for a tension-positive force. The 'physical' convention (this package's default, "
        "MODEL.md section 4) feeds the tension T into eqs. (7)-(9); the 'paper' convention feeds F = -T, literally "
        "as printed, with the slack length by the same rule (x_b0 = x_m(0) - x_a0 - F(0)/k2). The muscle-end "
        "quantities (COT_F, F_max) do not depend on the convention; the contractile ones do. The table evaluates "
        "each of the paper's Hill statements at the paper's optimum gait (84 deg, 0.15 m, 175 deg, 155 deg, "
        "Table 1 muscles) under both conventions."
    )
    rows = [
        (
            st.text,
            st.paper,
            *(st.values[c] for c in names),
            *("yes" if st.consistent[c] else "no" for c in names),
            st.rule,
        )
        for st in cmp.statements
    ]
    header = (
        "statement",
        "the paper",
        *(f"ours, {c} convention" for c in names),
        *(f"{c} agrees" for c in names),
        "rule",
    )
    counts = ", ".join(f"{c} {n} of {len(cmp.statements)}" for c, n in cmp.counts.items())
    if cmp.consistent is None:
        verdict = f"The statements do not single out one convention (agreements: {counts})."
    else:
        verdict = (
            f"The paper's Hill-muscle results are consistent with the '{cmp.consistent}' convention: it agrees with "
            f"more of the paper's statements than the other (agreements: {counts})."
        )
    orows = []
    for c in names:
        o, f = cmp.optima.get(c), cmp.optimum_facts.get(c)
        extra = ("-", "-") if f is None else (f"{100 * f.fh1_excess:+.1f} %", f"{100 * f.faster_fraction:.0f} %")
        orows.append((c, _fmt_best(o), *extra))
    f12 = " ".join(
        f"Under the {c} convention |dx_a/dt| exceeds |dx_m/dt| of muscle 1 in {100 * f.faster_fraction:.0f} % of the "
        "stance time."
        for c, f in cmp.facts.items()
    )
    fig12 = (
        "The paper reads its Fig. 12 (muscle 1's muscle-end and contractile velocities) as the contractile element "
        "moving faster than the muscle end, and so doing more work. At the paper's optimum gait: " + f12 + " The "
        "convention decides whether the knee muscle's load stretches or compresses the tendon (dx_a/dt = dx_m/dt - "
        "(dF/dt)/k2), and so whether the tendon's length change takes motion off the contractile element or adds "
        "to it. This report's Fig. 12 shows the optimum gait under the main convention."
    )
    return [
        ("h", 2, "The paper's sign conventions, explained"),
        ("p", text),
        ("table", header, rows),
        ("p", verdict),
        ("p", fig12),
        (
            "table",
            (
                "Hill convention",
                "sweep optimum (main anchor)",
                "peak |F_h,1| above peak |T_1|",
                "stance with |dx_a,1/dt| > |dx_m,1/dt|",
            ),
            orows,
        ),
    ]


def build_blocks(
    sweep: SweepResult,
    optimum_result,
    verification,
    figures: dict,
    alt=None,
    muscles=None,
    conventions=None,
    grids=None,
    table2=None,
    arrangements=None,
) -> list:
    """The report as blocks: ("h", level, text), ("p", text), ("table", header, rows), ("img", path, caption).

    ``alt`` = (SweepResult, GaitResult of its optimum) for the other anchor, shown beside;
    ``muscles`` = the MuscleOptimum of the optimum gait; ``conventions`` = the
    :class:`~biped_hill.analysis.ConventionComparison`; ``grids`` = a list of
    :class:`~biped_hill.analysis.GridStats` (default: the main sweep's); ``table2`` = our models as
    (name, COT, the gait it was taken at) rows; ``arrangements`` = :class:`ArrangementRow` list.
    """
    ds = sweep.dataset
    opt = sweep.optimum
    blocks: list = [("h", 1, "biped_hill: reproduction of the Hill-muscle running study")]
    blocks.append(
        (
            "p",
            f"biped_hill {__version__}. Sweep of {sweep.n_gaits} gaits "
            f"({sweep.n_feasible} feasible, {sweep.n_failed} failed) in {sweep.elapsed:.2f} s; "
            f"{ds.attrs['sampling']} ; template {ds.attrs['template']}.",
        )
    )
    if opt is None:
        blocks.append(("p", "No gait of the grid is feasible: there is no optimum to report."))
        return blocks
    s = optimum_result.summary
    mine = _our_values(sweep, optimum_result)
    other = _our_values(*alt) if alt is not None and alt[0].optimum is not None else None
    anchor = ds.attrs.get("anchor", "hip")
    other_anchor = None if alt is None else alt[0].dataset.attrs.get("anchor")
    hill = optimum_result.hill
    k2 = hill.arrays()["k2"][0]
    stretch = s.peak_tension[0] / k2
    grids = grids or [grid_statistics(ds)]
    whole = grids[0].whole

    # ---- the side-by-side table
    blocks.append(("h", 2, "The paper's numbers against ours"))
    causes = {
        "cot_pmb": "Same template: our a_i, t_s, t_f and L match the sanity values of the specification (MODEL.md "
        "section 5; the paper itself states none of them). W_PMB = int |F_r dr/dt| dt over stance; the paper does "
        "not say how it integrated the template work.",
        "optimum": "The muscle geometry is a reconstruction (the paper's figures are missing); the COT_Fh "
        "landscape depends on it through the moment arms.",
        "cot_f": "COT_F = joint-level COT exactly (a closed-form identity the tests hold); it depends on the plan "
        "only: the anchor of the template, the mirrored swing leg and the periodic flight quintics.",
        "cot_fh": f"With Table 1's tendon (k2 = {k2:g} N/m) the peak muscle-1 tension stretches the tendon by "
        f"{100 * stretch:.1f} cm: elastic storage changes the contractile work. At this optimum COT_Fh "
        f"{'<' if opt.cot_fh < opt.cot_f else '>='} COT_F; over the feasible grid {whole.n_fh_above_f} of "
        f"{whole.n_feasible} gaits have COT_Fh > COT_F (median ratio {whole.median_ratio:.2f}), see 'Conclusions "
        "over the whole grid'. The Hill convention matters most: see 'The paper's sign conventions, explained'.",
        "peak_t1": "Set by the body weight on the stance knee and the knee moment arm (L_ex, theta_ex_knee).",
        "peak_fh1": f"F_h = F - k1 (x_a - x_a0) - c1 dx_a/dt with F = {'T' if hill.force_sign > 0 else '-T'} "
        f"(the {hill.convention} convention): the parallel spring and damper shift the peak; "
        "magnitudes are compared (the paper writes -3478 N).",
        "pp": "The paper's optimum point of our grid.",
    }
    labels = {
        "cot_pmb": ("PMB template COT", f"{PAPER['cot_pmb']:g}"),
        "optimum": ("optimum (theta_knee, L_ex, theta_ex_knee, theta_ex_hip)", "84 deg, 0.15 m, 175 deg, 155 deg"),
        "cot_f": ("COT_F at the optimum", f"{PAPER['cot_f']:g}"),
        "cot_fh": ("COT_Fh at the optimum", f"{PAPER['cot_fh']:g}"),
        "peak_t1": ("peak stance-knee tension T_1 at the optimum [N]", f"{PAPER['peak_t1']:g}"),
        "peak_fh1": ("peak contractile force of muscle 1 at the optimum [N]", f"{PAPER['peak_fh1']:g} (4 % above T_1)"),
        "pp_cot_f": ("COT_F at the paper's optimum point", f"{PAPER['cot_f']:g}"),
        "pp_cot_fh": ("COT_Fh at the paper's optimum point", f"{PAPER['cot_fh']:g}"),
        "pp_peak_t1": ("peak T_1 at the paper's optimum point [N]", f"{PAPER['peak_t1']:g}"),
        "pp_peak_fh1": ("peak F_h,1 at the paper's optimum point [N]", f"{PAPER['peak_fh1']:g}"),
    }
    rows = []
    for key, (label, paper_text) in labels.items():
        if key not in mine:
            continue
        text, diff = mine[key]
        row = [label, paper_text, text]
        if other is not None:
            row.append(other.get(key, ("", ""))[0])
        row += [diff, causes.get(key, causes["pp"] if key.startswith("pp_") else "")]
        rows.append(tuple(row))
    header = ["quantity", "paper", f"ours, anchor {anchor}"]
    if other is not None:
        header.append(f"ours, anchor {other_anchor}")
    header += [f"difference (anchor {anchor})", "likely cause"]
    blocks.append(("table", tuple(header), rows))
    if other is not None:
        blocks += _anchor_explanation(sweep, optimum_result, alt)
    if conventions is not None:
        blocks += _convention_section(conventions)
    blocks += _grid_section(grids)
    if arrangements:
        blocks += _arrangement_section(arrangements)

    # ---- Table 2
    blocks.append(("h", 2, "Table 2: cost of transport of biped systems"))
    t2 = [(name, f"{cot:g}", "", "reference of the paper", "") for name, cot in TABLE2]
    paper_gait = "84 deg, 0.15 m, 175 deg, 155 deg (the paper's optimum)"
    t2 += [
        ("PMB model with degree-4 path (paper)", f"{PAPER['cot_pmb']:g}", "", "paper", "its template"),
        ("The 5-link biped without muscles, COT_F (paper)", f"{PAPER['cot_f']:g}", "", "paper", paper_gait),
        ("The 5-link biped with muscles, COT_Fh (paper)", f"{PAPER['cot_fh']:g}", "", "paper", paper_gait),
    ]
    ours = table2 or [
        ("PMB model with degree-4 path", s.cot_pmb, "the template of every gait"),
        ("The 5-link biped without muscles, COT_F", opt.cot_f, _fmt_gait(opt, anchor)),
        ("The 5-link biped with muscles, COT_Fh", opt.cot_fh, _fmt_gait(opt, anchor)),
    ]
    t2 += [(f"{name} (ours)", "", f"{cot:.3f}", "this package", gait) for name, cot, gait in ours]
    header = ("biped system", "COT (paper)", "COT (ours)", "source", "gait it was taken at")
    blocks.append(("table", header, t2))

    # ---- trends
    blocks.append(("h", 2, "The paper's trends, checked one by one"))
    blocks.append(
        (
            "p",
            "For each claim, the adjacent pairs of feasible gaits along its parameter (all other parameters fixed) "
            f"that rise, fall, or stay within {100 * FLAT_TOL:g} %. A claim holds when its direction wins among "
            "the pairs that change.",
        )
    )
    trends = check_trends(ds)
    blocks.append(
        (
            "table",
            ("claim", "verdict", "rise", "fall", f"within {100 * FLAT_TOL:g} %", "evidence"),
            [
                (t.claim, t.verdict, *((t.rises, t.falls, t.flat) if t.counted else ("-", "-", "-")), t.detail)
                for t in trends
            ],
        )
    )

    # ---- the optimum's gait
    blocks.append(("h", 2, "The optimum gait"))
    blocks.append(
        (
            "table",
            ("quantity", "value"),
            [
                ("COT_F / COT_joint / COT_Fh", f"{s.cot_f:.4f} / {s.cot_joint:.4f} / {s.cot_fh:.4f}"),
                ("F_max [N]", f"{s.f_max:.1f}"),
                ("peak tensions T_1..T_4 [N]", " ".join(f"{x:.0f}" for x in s.peak_tension)),
                ("peak contractile forces [N]", " ".join(f"{x:.0f}" for x in s.peak_fh)),
                (
                    "stance / flight time [s]; step length [m]",
                    f"{s.t_stance:.6f} / {s.t_flight:.6f}; {s.step_length:.6f}",
                ),
                ("touch-down hip error (dx, dz) [m]", "({:.5f}, {:.5f})".format(*s.touchdown_hip_error)),
                ("touch-down impulse (x, z) [N s]", "({:.3f}, {:.3f})".format(*s.touchdown_impulse)),
                ("impact energy loss [J]", f"{s.impact_energy_loss:.2f}"),
                (
                    "minimum swing-toe height [m]",
                    f"{s.min_swing_toe_height:.4f} at t = {s.min_swing_toe_height_time:.4f} s",
                ),
                ("minimum stance GRF_z [N]; take-off GRF_z [N]", f"{s.min_grf_z:.2f}; {s.takeoff_grf[1]:.2f}"),
                ("max friction ratio |GRF_x|/GRF_z", f"{s.max_friction_ratio:.3f}"),
                ("feasible", "yes" if s.feasible else "no: " + "; ".join(s.infeasible_reasons)),
            ],
        )
    )
    if verification is not None:
        blocks.append(("h", 3, "Verification by forward dynamics"))
        vrows = []
        for name, lv in verification.levels.items():
            vrows.append(
                (
                    name,
                    "pass" if lv.passed else "FAIL",
                    f"{lv.max_angle_error_stance:.2e}",
                    f"{lv.max_angle_error_flight:.2e}",
                    f"{lv.max_hip_error:.2e}",
                    "none" if lv.touchdown_time is None else f"{lv.touchdown_time:.4f}",
                    f"{verification.planned_touchdown_time:.4f}",
                    "none" if lv.touchdown_time_error is None else f"{lv.touchdown_time_error:+.4f}",
                    "none" if lv.touchdown_toe_error is None else "({:+.4f}, {:+.4f})".format(*lv.touchdown_toe_error),
                    "none" if lv.impact_energy_loss is None else f"{lv.impact_energy_loss:.2f}",
                )
            )
        blocks.append(
            (
                "table",
                (
                    "level",
                    "verdict",
                    "max angle error stance [rad]",
                    "flight [rad]",
                    "max hip error [m]",
                    "simulated touch-down [s]",
                    "planned touch-down [s]",
                    "touch-down time error [s]",
                    "foothold error (dx, dz) [m]",
                    "impact loss [J]",
                ),
                vrows,
            )
        )
        reasons = [
            f"{name}: {lv.early_touchdown_reason}."
            for name, lv in verification.levels.items()
            if lv.early_touchdown_reason is not None
        ]
        blocks.append(
            (
                "p",
                "Early touch-down, "
                + " ".join(reasons)
                + " The foothold error is the simulated swing toe at touch-down minus the plan's at t_f."
                if reasons
                else "The simulated touch-down comes at the planned time at every level.",
            )
        )
    if muscles is not None:
        blocks += _muscle_section(muscles)
    blocks.append(("h", 2, "Figures"))
    for path, caption in figures.values():
        blocks.append(("img", path, caption))
    return blocks


# ---------------------------------------------------------------------------- writers
def _md_cell(x) -> str:
    return str(x).replace("|", "\\|").replace("\n", " ")


def to_markdown(blocks, base: Path) -> str:
    out = []
    for b in blocks:
        if b[0] == "h":
            out.append("#" * b[1] + " " + b[2])
        elif b[0] == "p":
            out.append(b[1])
        elif b[0] == "table":
            header, rows = b[1], b[2]
            out.append("| " + " | ".join(_md_cell(h) for h in header) + " |")
            out.append("|" + "---|" * len(header))
            out += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in rows]
        elif b[0] == "img":
            rel = Path(b[1]).relative_to(base) if Path(b[1]).is_relative_to(base) else Path(b[1])
            out.append(f"![{b[2]}]({rel.as_posix()})\n\n*{b[2]}*")
        out.append("")
    return "\n".join(out)


def to_html(blocks) -> str:
    out = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>biped_hill report</title><style>"
        "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.4}"
        "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 8px;"
        "vertical-align:top;font-size:0.9em}th{background:#eee}img{max-width:100%}</style></head><body>"
    ]
    for b in blocks:
        if b[0] == "h":
            out.append(f"<h{b[1]}>{html.escape(b[2])}</h{b[1]}>")
        elif b[0] == "p":
            out.append(f"<p>{html.escape(b[1])}</p>")
        elif b[0] == "table":
            out.append("<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in b[1]) + "</tr>")
            for row in b[2]:
                out.append("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>")
            out.append("</table>")
        elif b[0] == "img":
            data = base64.b64encode(Path(b[1]).read_bytes()).decode("ascii")
            out.append(
                f"<figure><img alt='{html.escape(b[2])}' src='data:image/png;base64,{data}'>"
                f"<figcaption>{html.escape(b[2])}</figcaption></figure>"
            )
    out.append("</body></html>")
    return "\n".join(out)


# ---------------------------------------------------------------------------- the whole study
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
    """

    sweep: SweepResult
    optimum_result: object
    verification: object
    files: dict
    timings: dict = field(default_factory=dict, compare=False)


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
}


def _save(fig, path: Path) -> Path:
    from .sweep import atomic_write

    atomic_write(path, lambda p: fig.savefig(p, dpi=100, format="png"))
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def _table2_rows(result, runs: dict, anchor: str, muscles) -> list:
    """Our models for Table 2: (name, COT, the gait it was taken at)."""
    rows = [("PMB model with degree-4 path", result.summary.cot_pmb, "the template of every gait")]
    for (anc, conv), run in runs.items():
        o = run.optimum
        if o is None:
            continue
        if conv == result.hill.convention:
            rows.append(("The 5-link biped without muscles, COT_F", o.cot_f, _fmt_gait(o, anc)))
        rows.append((f"The 5-link biped with muscles, COT_Fh ({conv} convention)", o.cot_fh, _fmt_gait(o, anc)))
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


def convention_suffix(convention: str) -> str:
    """The file-name part of a Hill convention (the physical one is not "_physical": that names
    the physical-preset sweep)."""
    return "_physical-convention" if convention == "physical" else f"_{convention}"


def _sweep_suffix(anchor: str, convention: str, main_anchor: str, main_convention: str) -> str:
    """File-name suffix of a sweep: "" for the main one, then _<anchor> and/or the convention's."""
    return ("" if anchor == main_anchor else f"_{anchor}") + (
        "" if convention == main_convention else convention_suffix(convention)
    )


@dataclass(frozen=True)
class ArrangementRow:
    """One arrangement and sharing rule at one gait (for the report's comparison)."""

    gait: str
    arrangement: str
    n_muscles: int
    sharing: str
    summary: object  # ArrangementSummary


FREE_LENGTH_RATIO = 0.5  # the paper's x_a0 = 0.25 m is about half its muscles' length


def arrangement_study(robot, gaits: dict, sampling=None, hill=None, ratio: float = FREE_LENGTH_RATIO) -> list:
    """Every shipped arrangement under both sharing rules at each gait.

    Parameters
    ----------
    gaits : dict of label -> (GaitParams, Geometry)
    hill : HillParams (default Table 1)
        For the paper's ``single`` arrangement as given; the new arrangements' muscles are
        shorter than Table 1's free length x_a0 = 0.25 m, so there each muscle's x_a0 is
        ``ratio`` times its length at the start of the step (the paper's 0.25 m is about half of
        its muscles' lengths), the rest of ``hill`` unchanged.

    Returns
    -------
    list of ArrangementRow
    """
    from dataclasses import replace

    from .actuation import ARRANGEMENTS, SHARING_RULES, arrangement, path_kinematics
    from .gait import arrangement_layer, plan_gait
    from .params import HillParams

    hill = hill or HillParams()
    rows = []
    for label, (gait, geometry) in gaits.items():
        planned = plan_gait(robot, gait, sampling)
        for name in ARRANGEMENTS:
            own = hill
            if name != "single":
                s0 = planned.plan.stance
                x_m0 = path_kinematics(robot, arrangement(name, robot, geometry), s0.q[:1], s0.v[:1], s0.a[:1]).x_m[0]
                own = replace(hill, x_a0=tuple(float(x) for x in ratio * x_m0))
            for rule in SHARING_RULES if name != "single" else SHARING_RULES[:1]:
                r = arrangement_layer(robot, planned, name, geometry, own, rule)
                rows.append(ArrangementRow(label, name, len(r.arrangement), rule, r.summary))
    return rows


def _largest(values) -> str:
    """The entry of largest magnitude, ignoring undefined (NaN) ones ('-' if none is defined)."""
    v = np.asarray(values, dtype=float)
    if not np.isfinite(v).any():
        return "-"
    return f"{v[np.nanargmax(np.abs(v))]:.2f}"


def _arrangement_section(rows: list) -> list:
    """Blocks comparing the muscle arrangements (a list of ArrangementRow)."""
    table = []
    for r in rows:
        s = r.summary
        table.append(
            (
                r.gait,
                f"{r.arrangement} ({r.n_muscles})",
                r.sharing if r.arrangement != "single" else "exact (square R)",
                f"{s.cot_f:.3f}",
                f"{s.cot_joint:.3f}",
                f"{s.cot_fh:.3f}",
                f"{s.f_max:.0f}",
                "yes" if s.cot_fh < s.cot_f else "no",
                _largest(s.peak_strain),
                "yes" if s.feasible else "no: " + "; ".join(s.infeasible_reasons),
            )
        )
    below = [r for r in rows if r.summary.cot_f < r.summary.cot_joint * (1 - 1e-6)]
    text = (
        "The paper's future work asks about other arrangements of tension-only muscles. Each arrangement maps "
        "the planned joint torques to muscle tensions (tau = -R^T T, R the moment-arm matrix from the model's "
        "kinematics); with more muscles than joints a sharing rule chooses among the solutions: min-tension2 "
        "minimizes sum T^2, min-work the muscle-end absolute power (the energetic lower bound of the arrangement). "
        "Single-joint antagonists reproduce the joint-level COT; bi-articular muscles can move energy between "
        "joints and go below it"
        + (
            ": here "
            + ", ".join(f"{r.arrangement} {r.sharing} at {r.gait} ({r.summary.cot_f:.3f})" for r in below)
            + "."
            if below
            else "; none does here."
        )
        + f" Every muscle uses Table 1's k1, k2 and c1; the new arrangements' muscles are shorter than Table 1's "
        f"free length (0.25 m), so their x_a0 is {FREE_LENGTH_RATIO:g} times each muscle's length at the start of "
        "the step. 'Pays off' means COT_Fh < COT_F."
    )
    header = (
        "gait",
        "arrangement (muscles)",
        "sharing",
        "COT_F",
        "joint COT",
        "COT_Fh",
        "F_max [N]",
        "Hill pays off",
        "largest tendon strain",
        "feasible",
    )
    return [("h", 2, "Muscle arrangements"), ("p", text), ("table", header, table)]


def convention_study(robot, sampling=None, anchor="hip", optima=None, clearance=None) -> object:
    """The paper's Hill statements under each convention at the paper's optimum gait (Table 1 muscles).

    Returns a :class:`~biped_hill.analysis.ConventionComparison`; ``optima`` maps each convention to its
    sweep's optimum, where the same quantities are computed too.
    """
    from dataclasses import replace

    from .analysis import compare_conventions, hill_facts, stiffness_claim
    from .gait import muscle_layer, plan_gait
    from .optimize import MuscleEvaluator, optimize_muscles, sensitivity
    from .params import HILL_CONVENTIONS, GaitParams, Geometry, HillParams

    theta_knee, l_ex, knee, hip = PAPER["optimum"]
    gait = GaitParams.from_degrees(theta_knee, anchor=anchor, clearance=clearance)
    geometry = Geometry.from_degrees(l_ex, knee, hip)
    planned = plan_gait(robot, gait, sampling)
    evaluator = MuscleEvaluator(robot, gait, geometry, sampling)
    facts, claims, at_optimum = {}, {}, {}
    for name in HILL_CONVENTIONS:
        hill = replace(HillParams(), convention=name)
        facts[name] = hill_facts(muscle_layer(robot, planned, geometry, hill, sampling))
        found = optimize_muscles(robot, gait, geometry, hill, sampling=sampling)
        claims[name] = stiffness_claim(sensitivity(evaluator, hill), found)
        best = (optima or {}).get(name)
        if best is not None:
            g, geo, h = best.params()
            g = replace(g, anchor=anchor, template=gait.template, clearance=gait.clearance)
            at_optimum[name] = hill_facts(muscle_layer(robot, plan_gait(robot, g, sampling), geo, h, sampling))
    return compare_conventions(facts, claims, dict(optima or {}), at_optimum)


def _draw_one(func, args, path) -> Path:  # pragma: no cover - runs in a drawing process
    return _save(func(*args), path)


class FigureDrawer:
    """Draws figures into PNG files in worker processes while the caller goes on computing.

    ``workers`` processes (forked, matplotlib imported once before) draw one figure each
    at a time, from arguments pickled to them; ``workers=0`` (or no ``fork`` on this
    platform) draws in this process, one after another. :meth:`wait` returns name -> path
    in submission order; a figure that fails raises BipedHillError naming it, and
    :meth:`close` stops the workers.
    """

    def __init__(self, workers: int = 2):
        import multiprocessing as mp

        self.workers = int(workers) if "fork" in mp.get_all_start_methods() else 0
        self._pool = None
        self._futures = {}  # name -> Future (or the path, when drawn here)

    def draw(self, jobs) -> None:
        """Draw ``jobs``, a list of (name, figure function, its arguments, PNG path)."""
        if self.workers <= 0:
            for name, func, args, path in jobs:
                self._futures[name] = _save(func(*args), path)
            return
        if self._pool is None:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            from .figures import _pyplot

            _pyplot()  # imported once here, inherited by the forked workers
            self._pool = ProcessPoolExecutor(self.workers, mp_context=mp.get_context("fork"))
        for name, func, args, path in jobs:
            self._futures[name] = self._pool.submit(_draw_one, func, args, path)

    def wait(self) -> dict:
        """Wait for every figure; name -> path, in the order they were asked for."""
        from concurrent.futures import Future

        from .errors import BipedHillError

        out = {}
        for name, fut in self._futures.items():
            if not isinstance(fut, Future):
                out[name] = fut
                continue
            try:
                out[name] = fut.result()
            except Exception as exc:
                self.close()
                text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
                raise BipedHillError(f"figure {name}: {type(exc).__name__}: {text}") from None
        return out

    def close(self) -> None:
        """Stop the workers (figures not drawn yet are dropped)."""
        pool, self._pool = self._pool, None
        if pool is not None:
            for proc in list((getattr(pool, "_processes", None) or {}).values()):
                if proc.is_alive():
                    proc.terminate()
            pool.shutdown(wait=True, cancel_futures=True)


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
    beside it. ``urdf`` is the robot model (default: the shipped biped5.urdf). Every file is
    written through a temporary name and renamed. ``figure_workers``: processes that draw the
    figures while the study goes on (:class:`FigureDrawer`; default: one less than ``jobs``,
    else than the cores, so none for ``jobs=1``); 0 draws them here, one after another. The
    files are the same.
    """
    from dataclasses import asdict, replace

    from . import figures as F
    from .gait import run_gait
    from .jsonio import dumps
    from .model import load_robot
    from .optimize import MuscleEvaluator, optimize_muscles, sensitivity
    from .params import HILL_CONVENTIONS, PHYSICAL, FeasibilityRules, GaitParams, Geometry
    from .sweep import (
        PARTIAL,
        SweepGrid,
        atomic_write,
        optimum_dict,
        remove_checkpoint,
        run_sweep,
        sidecar_path,
        write_csv,
        write_netcdf,
    )
    from .verify import verify_gait

    robot = load_robot(urdf)  # a bad model fails here, before any work
    timings, clock = {}, time.perf_counter()
    out = Path(out_dir)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    grid = grid or SweepGrid()
    convention = grid.hill_convention
    other = "com" if anchor == "hip" else "hip"
    rules = rules or FeasibilityRules()
    same = dict(jobs=jobs, progress=progress, scheduler=scheduler, clearance=clearance, rules=rules, urdf=urdf)
    runs, files = {}, {}
    for conv in [convention] + [c for c in HILL_CONVENTIONS if c != convention]:
        for anc in (anchor, other):
            suffix = _sweep_suffix(anc, conv, anchor, convention)
            runs[(anc, conv)] = run_sweep(
                replace(grid, hill_convention=conv), sampling, checkpoint=out / f"{PARTIAL}{suffix}", anchor=anc, **same
            )
            key = suffix.lstrip("_")
            files["netcdf" + (f"_{key}" if key else "")] = write_netcdf(
                runs[(anc, conv)].dataset, out / f"sweep{suffix}.nc"
            )
            files["csv" + (f"_{key}" if key else "")] = write_csv(runs[(anc, conv)].dataset, out / f"sweep{suffix}.csv")
            files["csv_metadata" + (f"_{key}" if key else "")] = sidecar_path(out / f"sweep{suffix}.csv")
            if not runs[(anc, conv)].n_retry:  # gaits that failed for the machine's reasons stay resumable
                remove_checkpoint(out / f"{PARTIAL}{suffix}")  # only the files the sweep wrote
    sweep, alt_sweep = runs[(anchor, convention)], runs[(other, convention)]
    physical = run_sweep(
        grid,
        sampling,
        urdf=urdf,
        jobs=jobs,
        progress=progress,
        checkpoint=out / f"{PARTIAL}_physical",
        scheduler=scheduler,
        anchor=PHYSICAL["anchor"],
        clearance=PHYSICAL["clearance"],
        rules=FeasibilityRules(strict=PHYSICAL["strict"], mu=rules.mu, max_strain=rules.max_strain),
    )
    files["netcdf_physical"] = write_netcdf(physical.dataset, out / "sweep_physical.nc")
    files["csv_physical"] = write_csv(physical.dataset, out / "sweep_physical.csv")
    files["csv_metadata_physical"] = sidecar_path(out / "sweep_physical.csv")
    if not physical.n_retry:
        remove_checkpoint(out / f"{PARTIAL}_physical")
    timings["sweeps"] = time.perf_counter() - clock
    result = verification = muscles = None
    fig_dir = out / "figures"
    ds = sweep.dataset
    if figure_workers is None:  # one core stays with the study; jobs=1 keeps everything in this process
        figure_workers = (jobs or os.cpu_count() or 1) - 1
    drawer = FigureDrawer(figure_workers)
    try:
        clock = time.perf_counter()
        drawer.draw(
            [
                ("fig06_fmax", F.fig6_fmax, (ds,), fig_dir / "fig06_fmax.png"),
                ("fig07_cot_f", F.fig7_cot_f, (ds,), fig_dir / "fig07_cot_f.png"),
                ("fig08_cot_fh", F.fig8_cot_fh, (ds,), fig_dir / "fig08_cot_fh.png"),
            ]
        )
        drawn = time.perf_counter() - clock
        if sweep.optimum is not None:
            clock = time.perf_counter()
            gait, geometry, hill = sweep.optimum.params()
            gait = GaitParams(gait.theta_knee, gait.template, anchor, clearance)
            result = run_gait(gait, geometry, hill, sampling, robot=robot, rules=rules)
            timings["optimum gait"] = time.perf_counter() - clock
            clock = time.perf_counter()
            drawer.draw(
                [
                    ("fig09_stick", F.fig9_stick, (result, robot), fig_dir / "fig09_stick.png"),
                    ("fig10_tensions", F.fig10_tensions, (result,), fig_dir / "fig10_tensions.png"),
                    ("fig11_muscle1_forces", F.fig11_muscle1_forces, (result,), fig_dir / "fig11_muscle1_forces.png"),
                    (
                        "fig12_muscle1_velocities",
                        F.fig12_muscle1_velocities,
                        (result,),
                        fig_dir / "fig12_muscle1_velocities.png",
                    ),
                    ("grf", F.fig_grf, (result,), fig_dir / "grf.png"),
                ]
            )
            drawn += time.perf_counter() - clock
            clock = time.perf_counter()
            verification = verify_gait(robot, result, settings=verify_settings)
            timings["verification"] = time.perf_counter() - clock
            clock = time.perf_counter()
            drawer.draw([("verification", F.plot_verification, (result, verification), fig_dir / "verification.png")])
            drawn += time.perf_counter() - clock
            clock = time.perf_counter()
            evaluator = MuscleEvaluator(robot, result.gait, result.geometry, sampling)
            muscles = optimize_muscles(robot, result.gait, result.geometry, result.hill, sampling=sampling)
            sens = sensitivity(evaluator, result.hill)
            timings["muscle optimization"] = time.perf_counter() - clock
            clock = time.perf_counter()
            drawer.draw([("sensitivity", F.fig_sensitivity, (sens, muscles), fig_dir / "sensitivity.png")])
            drawn += time.perf_counter() - clock
        alt = None
        if alt_sweep.optimum is not None and result is not None:
            clock = time.perf_counter()
            g_alt, geo_alt, hill_alt = alt_sweep.optimum.params()
            alt_gait = GaitParams(g_alt.theta_knee, g_alt.template, other, clearance)
            alt = (alt_sweep, run_gait(alt_gait, geo_alt, hill_alt, sampling, robot=robot, rules=rules))
            timings["other anchor's optimum"] = time.perf_counter() - clock
        clock = time.perf_counter()
        conventions = table2 = arrangements = None
        if result is not None:
            optima = {c: runs[(anchor, c)].optimum for c in HILL_CONVENTIONS}
            conventions = convention_study(robot, sampling, anchor, optima, clearance)
            table2 = _table2_rows(result, runs, anchor, muscles)
            theta_knee, l_ex, knee, hip = PAPER["optimum"]
            paper_gait = (
                GaitParams.from_degrees(theta_knee, anchor=anchor, clearance=clearance),
                Geometry.from_degrees(l_ex, knee, hip),
            )
            arrangements = arrangement_study(
                robot,
                {"the paper's optimum": paper_gait, "this study's optimum": (result.gait, result.geometry)},
                sampling,
                replace(result.hill, x_b0=None),
            )
        timings["convention and arrangement studies"] = time.perf_counter() - clock
        clock = time.perf_counter()
        figs = drawer.wait()
        timings["figures"] = drawn + time.perf_counter() - clock
    finally:
        drawer.close()
    files.update({f"figure_{k}": v for k, v in figs.items()})
    clock = time.perf_counter()
    grids = [grid_statistics(r.dataset) for r in runs.values()]
    blocks = build_blocks(
        sweep,
        result,
        verification,
        {k: (v, FIGURES[k]) for k, v in figs.items()},
        alt,
        muscles,
        conventions,
        grids,
        table2,
        arrangements,
    )
    at = next((i for i, b in enumerate(blocks) if b == ("h", 2, "Figures")), len(blocks))
    blocks[at:at] = physical_blocks(sweep, physical)  # before the figures
    md = to_markdown(blocks, out)
    files["report_md"] = atomic_write(out / "report.md", lambda p: p.write_text(md))
    page = to_html(blocks)
    files["report_html"] = atomic_write(out / "report.html", lambda p: p.write_text(page))
    summary = optimum_dict(sweep)
    if verification is not None:
        summary["verification_passed"] = verification.passed
        summary["optimum_summary"] = asdict(result.summary)
    text = dumps(summary, indent=1)
    files["optimum_json"] = atomic_write(out / "optimum.json", lambda p: p.write_text(text))
    timings["report"] = time.perf_counter() - clock
    return Reproduction(sweep, result, verification, files, timings)
