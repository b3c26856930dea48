"""The study report: our numbers beside the paper's, the paper's trends checked, figures.

The report is built once as a list of blocks (headings, paragraphs, tables, figures) and
written both as Markdown (figures linked) and as self-contained HTML (figures embedded as
base64 PNG). Every number in it is computed from the sweep, the optimum's gait and its
verification.
"""

from __future__ import annotations

import base64
import html
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import __version__
from .paper import PAPER, TABLE2
from .sweep import DIMS, SweepResult


# ---------------------------------------------------------------------------- trends
@dataclass(frozen=True)
class Trend:
    """One of the paper's trend claims, checked on the sweep.

    Attributes
    ----------
    claim : str
    held, against, unchanged : int
        Adjacent grid pairs (both gaits feasible) that move in the claimed direction, against
        it, or not at all (to 1e-12 relative: e.g. F_max set by a muscle that does not
        depend on the parameter).
    verdict : str
        "holds" (no pair against, at least one with it), "holds mostly" (>= 75 % of the
        pairs that move go with it), "does not hold", or "not testable".
    detail : str
    """

    claim: str
    held: int
    against: int
    unchanged: int
    verdict: str
    detail: str


def _verdict(held: int, against: int) -> str:
    if held + against == 0:
        return "not testable"
    if against == 0:
        return "holds"
    return "holds mostly" if held >= 0.75 * (held + against) else "does not hold"


def monotone_trend(ds, var: str, dim: str, direction: int, claim: str) -> Trend:
    """Count adjacent pairs along ``dim`` (other dims fixed, both gaits feasible) where ``var``
    moves in ``direction`` (+1 rises, -1 falls)."""
    v = ds[var].transpose(dim, ...).values
    ok = (ds["feasible"] & (ds["error"] == "")).transpose(dim, ...).values
    if v.shape[0] < 2:
        return Trend(claim, 0, 0, 0, "not testable", f"only one value of {dim}")
    diff = np.diff(v, axis=0) * direction
    both = ok[1:] & ok[:-1] & np.isfinite(diff)
    flat = np.abs(diff) <= 1e-12 * np.maximum(np.abs(v[1:]), np.abs(v[:-1]))
    held = int(np.sum((diff > 0) & ~flat & both))
    against = int(np.sum((diff < 0) & ~flat & both))
    unchanged = int(np.sum(flat & both))
    return Trend(
        claim,
        held,
        against,
        unchanged,
        _verdict(held, against),
        f"of {int(both.sum())} adjacent feasible pairs along {dim}: {held} with the claim, {against} against, "
        f"{unchanged} unchanged",
    )


def check_trends(ds) -> list[Trend]:
    """The trends of the paper's section 4, one by one."""
    out = []
    for var, name in (("F_max", "F_max"), ("COT_Fh", "COT_Fh")):
        out += [
            monotone_trend(ds, var, "theta_knee", -1, f"{name} falls with theta_knee"),
            monotone_trend(ds, var, "L_ex", -1, f"{name} falls with L_ex"),
            monotone_trend(ds, var, "theta_ex_knee", -1, f"{name} falls with theta_ex_knee"),
            monotone_trend(ds, var, "theta_ex_hip", +1, f"{name} rises with theta_ex_hip"),
        ]
    cot = ds["COT_F"].stack(other=[d for d in DIMS if d != "theta_knee"]).transpose("theta_knee", "other").values
    spread = float(np.nanmax(np.ptp(cot, axis=1) / np.abs(np.nanmean(cot, axis=1))))
    ok = spread < 1e-9
    out.append(
        Trend(
            "COT_F depends on theta_knee alone",
            int(ok),
            int(not ok),
            0,
            "holds" if ok else "does not hold",
            f"largest relative spread of COT_F across geometries and muscles at one theta_knee: {spread:.1e}",
        )
    )
    means = np.nanmean(cot, axis=1)
    falls = int(np.sum(np.diff(means) < 0))
    rises = int(np.sum(np.diff(means) > 0))
    out.append(
        Trend(
            "COT_F falls with theta_knee",
            falls,
            rises,
            len(means) - 1 - falls - rises,
            _verdict(falls, rises),
            "COT_F at theta_knee "
            + ", ".join(f"{k:g}: {c:.4f}" for k, c in zip(ds["theta_knee"].values, means, strict=True)),
        )
    )
    return out


# ---------------------------------------------------------------------------- content
def _at(ds, point: dict, var: str):
    sel = ds[var].sel({k: v for k, v in point.items()})
    return sel.values.item() if sel.size == 1 else sel.values


def _paper_point(ds) -> dict | None:
    """The paper's optimum as a grid point of this sweep (first muscle set), if it is on the grid."""
    names = ("theta_knee", "L_ex", "theta_ex_knee", "theta_ex_hip")
    point = dict(zip(names, PAPER["optimum"], strict=True))
    for name, value in point.items():
        if not np.any(np.isclose(ds[name].values, value)):
            return None
    point = {k: float(ds[k].values[np.isclose(ds[k].values, v)][0]) for k, v in point.items()}
    for d in ("k1", "k2", "c1", "x_a0"):
        point[d] = float(ds[d].values[0])
    return point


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
            f"{s.peak_fh[0]:.0f} ({100 * (s.peak_fh[0] / s.peak_tension[0] - 1):+.1f} % vs T_1)",
            _pct(s.peak_fh[0], PAPER["peak_fh1"]),
        ),
    }
    point = _paper_point(ds)
    if point is not None:
        feasible = "" if bool(_at(ds, point, "feasible")) else " (infeasible)"
        t1 = float(ds["peak_tension"].sel(point).sel(muscle=1))
        fh1 = float(ds["peak_Fh"].sel(point).sel(muscle=1))
        cot_f, cot_fh = _at(ds, point, "COT_F"), _at(ds, point, "COT_Fh")
        out["pp_cot_f"] = (f"{cot_f:.3f}{feasible}", _pct(cot_f, PAPER["cot_f"]))
        out["pp_cot_fh"] = (f"{cot_fh:.3f}{feasible}", _pct(cot_fh, PAPER["cot_fh"]))
        out["pp_peak_t1"] = (f"{t1:.0f}{feasible}", _pct(t1, PAPER["peak_t1"]))
        out["pp_peak_fh1"] = (f"{fh1:.0f}{feasible}", _pct(fh1, PAPER["peak_fh1"]))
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


def build_blocks(sweep: SweepResult, optimum_result, verification, figures: dict, alt=None, muscles=None) -> list:
    """The report as blocks: ("h", level, text), ("p", text), ("table", header, rows), ("img", path, caption).

    ``alt`` = (SweepResult, GaitResult of its optimum) for the other anchor, shown beside;
    ``muscles`` = the MuscleOptimum of the optimum gait.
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
    k2 = optimum_result.hill.arrays()["k2"][0]
    stretch = s.peak_tension[0] / k2

    # ---- the side-by-side table
    blocks.append(("h", 2, "The paper's numbers against ours"))
    causes = {
        "cot_pmb": "Same template (our a_i, t_s, t_f, L match the stated sanity values); W_PMB = int |F_r dr/dt| dt "
        "over stance. The paper does not say how it integrated the template work.",
        "optimum": "The muscle geometry is a reconstruction (the paper's figures are missing); the COT_Fh "
        "landscape depends on it through the moment arms.",
        "cot_f": "COT_F = joint-level COT exactly (a closed-form identity the tests hold); it depends on the plan "
        "only: the anchor of the template, the mirrored swing leg and the periodic flight quintics.",
        "cot_fh": f"With Table 1's tendon (k2 = {k2:g} N/m) the peak muscle-1 tension stretches the tendon by "
        f"{100 * stretch:.1f} cm: elastic storage changes the contractile work. "
        + (
            "Here COT_Fh < COT_F: the tendon returns stored energy, the opposite of the paper's conclusion."
            if sweep.optimum.cot_fh < sweep.optimum.cot_f
            else "Here COT_Fh > COT_F, as in the paper."
        ),
        "peak_t1": "Set by the body weight on the stance knee and the knee moment arm (L_ex, theta_ex_knee).",
        "peak_fh1": "F_h = T - k1 (x_a - x_a0) - c1 dx_a/dt: the parallel spring and damper shift the peak.",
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

    # ---- Table 2
    blocks.append(("h", 2, "Table 2: cost of transport of biped systems"))
    t2 = [(name, f"{cot:g}", "", "reference of the paper") for name, cot in TABLE2]
    t2 += [
        ("PMB model with degree-4 path", f"{PAPER['cot_pmb']:g}", f"{s.cot_pmb:.3f}", "paper / this package"),
        (
            "The 5-link biped without muscles (COT_F)",
            f"{PAPER['cot_f']:g}",
            f"{opt.cot_f:.3f}",
            "paper / this package, at each one's optimum",
        ),
        (
            "The 5-link biped with muscles (COT_Fh)",
            f"{PAPER['cot_fh']:g}",
            f"{opt.cot_fh:.3f}",
            "paper / this package, at each one's optimum",
        ),
    ]
    blocks.append(("table", ("biped system", "COT (paper)", "COT (ours)", "source"), t2))

    # ---- trends
    blocks.append(("h", 2, "The paper's trends, checked one by one"))
    trends = check_trends(ds)
    blocks.append(("table", ("claim", "verdict", "evidence"), [(t.claim, t.verdict, t.detail) for t in trends]))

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
                    "none" if lv.touchdown_time_error is None else f"{lv.touchdown_time_error:+.4f}",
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
                    "touch-down time error [s]",
                    "impact loss [J]",
                ),
                vrows,
            )
        )
        blocks.append(
            (
                "p",
                "The planned periodic touch-down needs a ground impulse that pulls, so the plan's swing "
                "toe comes up from below the ground at t_f; the simulation touches down where the plan's "
                "toe first crosses the ground, hence the negative touch-down time error.",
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
    """

    sweep: SweepResult
    optimum_result: object
    verification: object
    files: dict


FIGURES = {
    "fig06_fmax": "Fig. 6: F_max over the grid (rows theta_ex_knee, columns theta_ex_hip, curves L_ex)",
    "fig07_cot_f": "Fig. 7: COT_F against theta_knee for every geometry",
    "fig08_cot_fh": "Fig. 8: COT_Fh over the grid",
    "fig09_stick": "Fig. 9: stick diagram of the optimum step with the COM path",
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


def reproduce(
    out_dir, grid=None, sampling=None, jobs=None, progress=False, verify_settings=None, scheduler=None, anchor="hip"
) -> Reproduction:
    """Run the study: sweep, optimum, its verification, Figs. 6-12, the report (MD and HTML).

    ``anchor`` selects the plan of the main study (the paper's "hip" by default); the same
    sweep with the other anchor is run beside it for the report's comparison column and
    written as ``sweep_<anchor>.nc`` / ``.csv``. Every file is written through a temporary
    name and renamed.
    """
    import json
    from dataclasses import asdict

    from . import figures as F
    from .gait import run_gait
    from .model import load_robot
    from .optimize import MuscleEvaluator, optimize_muscles, sensitivity
    from .params import GaitParams
    from .sweep import PARTIAL, atomic_write, optimum_dict, remove_checkpoint, run_sweep, write_csv, write_netcdf
    from .verify import verify_gait

    out = Path(out_dir)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    other = "com" if anchor == "hip" else "hip"
    sweep = run_sweep(
        grid, sampling, jobs=jobs, progress=progress, checkpoint=out / PARTIAL, scheduler=scheduler, anchor=anchor
    )
    alt_sweep = run_sweep(
        grid,
        sampling,
        jobs=jobs,
        progress=progress,
        checkpoint=out / f"{PARTIAL}_{other}",
        scheduler=scheduler,
        anchor=other,
    )
    files = {
        "netcdf": write_netcdf(sweep.dataset, out / "sweep.nc"),
        "csv": write_csv(sweep.dataset, out / "sweep.csv"),
        f"netcdf_{other}": write_netcdf(alt_sweep.dataset, out / f"sweep_{other}.nc"),
        f"csv_{other}": write_csv(alt_sweep.dataset, out / f"sweep_{other}.csv"),
    }
    for folder, done in ((PARTIAL, sweep), (f"{PARTIAL}_{other}", alt_sweep)):
        if not done.n_retry:  # gaits that failed for the machine's reasons stay resumable
            remove_checkpoint(out / folder)  # only the files the sweeps wrote
    robot = load_robot()
    result = verification = muscles = None
    figs = {}
    ds = sweep.dataset
    figs["fig06_fmax"] = _save(F.fig6_fmax(ds), out / "figures" / "fig06_fmax.png")
    figs["fig07_cot_f"] = _save(F.fig7_cot_f(ds), out / "figures" / "fig07_cot_f.png")
    figs["fig08_cot_fh"] = _save(F.fig8_cot_fh(ds), out / "figures" / "fig08_cot_fh.png")
    if sweep.optimum is not None:
        gait, geometry, hill = sweep.optimum.params()
        result = run_gait(GaitParams(gait.theta_knee, gait.template, anchor), geometry, hill, sampling, robot=robot)
        verification = verify_gait(robot, result, settings=verify_settings)
        figs["fig09_stick"] = _save(F.fig9_stick(result, robot), out / "figures" / "fig09_stick.png")
        figs["fig10_tensions"] = _save(F.fig10_tensions(result), out / "figures" / "fig10_tensions.png")
        figs["fig11_muscle1_forces"] = _save(
            F.fig11_muscle1_forces(result), out / "figures" / "fig11_muscle1_forces.png"
        )
        figs["fig12_muscle1_velocities"] = _save(
            F.fig12_muscle1_velocities(result), out / "figures" / "fig12_muscle1_velocities.png"
        )
        figs["grf"] = _save(F.fig_grf(result), out / "figures" / "grf.png")
        figs["verification"] = _save(F.plot_verification(result, verification), out / "figures" / "verification.png")
        evaluator = MuscleEvaluator(robot, result.gait, result.geometry, sampling)
        muscles = optimize_muscles(robot, result.gait, result.geometry, result.hill, sampling=sampling)
        sens = sensitivity(evaluator, result.hill)
        figs["sensitivity"] = _save(F.fig_sensitivity(sens, muscles), out / "figures" / "sensitivity.png")
    files.update({f"figure_{k}": v for k, v in figs.items()})
    alt = None
    if alt_sweep.optimum is not None and result is not None:
        g_alt, geo_alt, hill_alt = alt_sweep.optimum.params()
        alt_gait = GaitParams(g_alt.theta_knee, g_alt.template, other)
        alt = (alt_sweep, run_gait(alt_gait, geo_alt, hill_alt, sampling, robot=robot))
    blocks = build_blocks(sweep, result, verification, {k: (v, FIGURES[k]) for k, v in figs.items()}, alt, muscles)
    md = to_markdown(blocks, out)
    files["report_md"] = atomic_write(out / "report.md", lambda p: p.write_text(md))
    page = to_html(blocks)
    files["report_html"] = atomic_write(out / "report.html", lambda p: p.write_text(page))
    summary = optimum_dict(sweep)
    if verification is not None:
        summary["verification_passed"] = verification.passed
        summary["optimum_summary"] = asdict(result.summary)
    text = json.dumps(summary, default=float, allow_nan=True, indent=1)
    files["optimum_json"] = atomic_write(out / "optimum.json", lambda p: p.write_text(text))
    return Reproduction(sweep, result, verification, files)
