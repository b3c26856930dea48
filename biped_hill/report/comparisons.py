"""The report's comparison sections: the two anchors, the physical preset, the Hill-parameter search,
the whole grid, the sign conventions and the muscle arrangements.

Each function renders results of :mod:`biped_hill.analysis` (or of a study) as a list of blocks.
"""

from __future__ import annotations

from ..analysis import FREE_LENGTH_RATIO, largest_magnitude, tendon_energy
from ..paper import PAPER
from .blocks import Heading, Paragraph, Table
from .text import cite_model, fmt_best, fmt_point, trend_verdict

_ANCHOR_TEXT = (
    "The paper plans the hip on the template path and treats it as the whole mass. The multibody centre of "
    "mass then leaves the ground with another velocity than the template's: the flight misses the next "
    "step's start, the periodic touch-down needs a ground impulse that pulls (negative vertical part) and "
    "dissipates kinetic energy. With the COM on the template path, the hip follows from an implicit "
    "equation solved by Newton's method (derivatives by implicit differentiation); the COM then leaves the "
    "ground with exactly the template's take-off state, flies ballistically onto the next step's start and "
    "needs no touch-down impulse, and the ground reaction is the template's leg force (zero at touch-down "
    "and take-off). The hip sits lower under the COM, so the stance knee bends more and its peak force "
    "changes (F_max of each optimum below). "
)

CONVENTIONS_HEADING = "Two sign conventions (`HillParams(convention=...)`, `--hill-convention`)"  # of docs/model.md


def anchor_section(runs) -> list:
    """What anchoring the template to the hip or to the COM changes (a list of AnchorRun)."""
    rows = [
        (
            r.anchor,
            ", ".join(f"{k:g}: {c:.4f}" for k, c in zip(r.theta_knee, r.cot_f, strict=True)),
            f"{r.max_impulse_z:.3g}",
            f"{r.max_energy_loss:.3g}",
            f"{r.max_hip_residual:.2g}",
            f"{r.f_max:.0f}",
            f"{r.cot_fh:.3f}",
        )
        for r in runs
    ]
    text = _ANCHOR_TEXT + " ".join(
        f"With the {r.anchor} anchor COT_F {'falls' if r.cot_f_falls else 'does not fall'} monotonically with "
        "theta_knee."
        for r in runs
    )
    header = (
        "anchor",
        "COT_F at theta_knee (deg: value)",
        "largest magnitude of the touch-down impulse z [N s]",
        "largest impact energy loss [J]",
        "largest touch-down hip residual [m]",
        "F_max of the optimum [N]",
        "COT_Fh of the optimum",
    )
    title = "Anchoring the template to the hip or to the centre of mass"
    return [Heading(3, title), Paragraph(text), Table(header, rows)]


def _optimum_cells(o) -> list:
    if o is None:
        return ["none feasible"] * 4
    return [fmt_point(o), f"{o.cot_f:.3f}", f"{o.cot_fh:.3f}", f"{o.f_max:.0f}"]


def physical_section(cmp) -> list:
    """The "physical" column (a :class:`~biped_hill.analysis.PhysicalComparison`)."""
    names = ("optimum (theta_knee, L_ex, theta_ex_knee, theta_ex_hip)", "COT_F", "COT_Fh", "F_max [N]")
    paper = (fmt_point(PAPER["optimum"]), f"{PAPER['cot_f']:g}", f"{PAPER['cot_fh']:g}", "")
    rows = list(zip(names, paper, _optimum_cells(cmp.study), _optimum_cells(cmp.physical), strict=True))
    rows.append(("feasible gaits", "", f"{cmp.n_feasible} of {cmp.n_gaits}", f"{cmp.n_feasible_physical}"))
    why = "; ".join(f"{r} ({n} gaits)" for r, n in cmp.reasons)
    text = (
        "The physical column plans every gait with the multibody centre of mass on the template (exactly periodic, "
        "no touch-down impulse), a swing leg whose toe stays 2 cm above the ground in stance and both toes above "
        "the ground in flight until the planned touch-down, and rejects also ground penetration, a pulling "
        "touch-down impulse, friction above mu, tendon strain above the limit, a held torso that needs an external "
        "torque and a stance knee flexed beyond 60 deg (sweeps plan the held torso and the template's posture). "
        + (f"Reasons for rejection on the grid: {why}." if why else "No gait of the grid is rejected.")
    )
    trends = [(a.claim, trend_verdict(a), trend_verdict(b)) for a, b in cmp.trends]
    return [
        Heading(2, "Under physical rules"),
        Paragraph(text),
        Table(("quantity", "paper", "ours, the study", "physical"), rows),
        Table(("claim", "verdict, the study", "verdict, physical"), trends),
    ]


def muscle_section(opt) -> list:
    """Whether the paper's claim (the best Hill muscle is a bare force actuator) holds (a MuscleOptimum)."""
    h = opt.hill
    verdict = "holds" if opt.paper_claim_holds else "does not hold"
    text = (
        f"The paper concludes that optimizing the stiffnesses drives the parallel spring to zero and the series "
        f"spring to infinity, i.e. that the best Hill muscle is a bare force actuator. Searching k1 in "
        f"[{opt.space.k1[0]:g}, {opt.space.k1[1]:g}] N/m and k2 in [{10 ** opt.space.log10_k2[0]:g}, "
        f"{10 ** opt.space.log10_k2[1]:g}] N/m (c1 and x_a0 of Table 1) for the optimum gait, differential evolution "
        f"(seed {opt.seed}) and a bounded local polish find k1 = {h.k1:.4g} N/m and k2 = {h.k2:.4g} N/m, where "
        f"COT_Fh = {opt.cot_fh:.4f} against {opt.cot_fh_table1:.4f} with Table 1 and {opt.cot_f:.4f} for the bare "
        f"actuator. The claim {verdict} here. At the peak muscle-end force ({opt.f_max:.0f} N) the optimum's "
        f"tendon holds {tendon_energy(opt.f_max, h.k2):.0f} J of elastic energy. "
        + (
            "A compliant tendon makes the step cheaper than the bare actuator: in stance it stores elastic energy "
            "while the knee muscle lengthens under load and returns it when the muscle shortens, so the "
            "contractile element does less absolute work than the muscle ends. A soft tendon (small k2) costs "
            "much more (the contractile element then travels far), a stiff one tends to the bare actuator."
            if opt.cot_fh < opt.cot_f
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
        Heading(2, "Which muscle parameters make the Hill muscle pay off"),
        Paragraph(text),
        Table(("quantity", "value"), rows),
    ]


def muscle_search_skipped(arrangement: str) -> list:
    """The Hill-parameter search section of an arrangement it does not cover."""
    return [
        Heading(2, "Which muscle parameters make the Hill muscle pay off"),
        Paragraph(
            f"The search for the Hill parameters (and the sensitivity figure) covers the paper's four muscles; it "
            f"is not run for the {arrangement} arrangement. Its muscles keep the grid's k1, k2, c1 and x_a0."
        ),
    ]


def _grid_text(first, conclusions) -> str:
    c = conclusions
    shrink = edge = ""
    if c.grows_as_l_ex_shrinks is not None:
        shrink = (
            f" With the {first.anchor} anchor and the {first.hill_convention} convention the median ratio "
            + ("grows as L_ex shrinks" if c.grows_as_l_ex_shrinks else "does not grow monotonically as L_ex shrinks")
            + " ("
            + ", ".join(f"L_ex {l:g} m: {r:.3f}" for l, r in c.ratios)
            + ")."
        )
    if c.edge_l_ex is not None:
        edge = (
            f" The optimum sits on the grid's edge L_ex = {c.edge_l_ex:g} m; the paper limits L_ex by the robot's "
            "geometry without giving the limit, so the best gait of each L_ex value is listed. With L_ex limited "
            f"to {c.capped_l_ex:g} m the optimum is {fmt_best(c.capped_best)}."
        )
    return (
        "A single optimum says little about whether the Hill muscle pays off. Over the feasible gaits of each "
        "sweep: how many have COT_Fh > COT_F (the contractile elements cost more than a bare force actuator at the "
        "muscle ends), and the median of COT_Fh / COT_F." + shrink + edge
    )


def grid_section(stats: list, conclusions) -> list:
    """Conclusions over the whole feasible grid (GridStats list; GridConclusions of the first)."""
    rows, per = [], []
    for st in stats:
        w = st.whole
        cells = (st.anchor, st.hill_convention)
        rows.append(
            (*cells, f"{w.n_feasible} of {w.n_gaits}", f"{w.n_fh_above_f} of {w.n_feasible}", f"{w.median_ratio:.3f}")
            + (fmt_best(w.best),)
        )
        per += [
            (*cells, f"{sl.l_ex:g}", f"{sl.n_fh_above_f} of {sl.n_feasible}", f"{sl.median_ratio:.3f}")
            + (fmt_best(sl.best),)
            for sl in st.per_l_ex
        ]
    header = ("anchor", "Hill convention", "feasible gaits", "COT_Fh > COT_F", "median COT_Fh / COT_F")
    per_header = ("anchor", "Hill convention", "L_ex [m]", "COT_Fh > COT_F", "median COT_Fh / COT_F", "best gait")
    return [
        Heading(2, "Conclusions over the whole grid"),
        Paragraph(_grid_text(stats[0], conclusions)),
        Table(header + ("optimum (smallest COT_Fh)",), rows),
        Heading(3, "Per L_ex value"),
        Table(per_header, per),
    ]


def arrangement_section(rows: list) -> list:
    """Blocks comparing the muscle arrangements (a list of ArrangementRow)."""
    from ..actuation import SHARING_RULES

    table = []
    for r in rows:
        s, largest = r.summary, largest_magnitude(r.summary.peak_strain)
        table.append(
            (
                r.gait,
                f"{r.arrangement} ({r.n_muscles})",
                SHARING_RULES[r.sharing].label,
                f"{s.cot_f:.3f}",
                f"{s.cot_joint:.3f}",
                f"{s.cot_fh:.3f}",
                f"{s.f_max:.0f}",
                "yes" if r.pays_off else "no",
                "-" if largest is None else f"{largest:.2f}",
                "yes" if s.feasible else "no: " + "; ".join(s.infeasible_reasons),
            )
        )
    below = [r for r in rows if r.below_joint]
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
        "feasible (the paper's rules)",
    )
    return [Heading(2, "Muscle arrangements"), Paragraph(text), Table(header, table)]


def _statements_table(cmp) -> Table:
    names = list(cmp.facts)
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
    return Table(header, rows)


def _convention_verdict(cmp) -> str:
    """Which convention the paper's statements single out, counted on the statements that tell the
    conventions apart (one agrees, the other does not); a statement both meet, or neither, does not count."""
    apart = [s for s in cmp.statements if len(set(s.consistent.values())) > 1]
    closer = {c: sum(bool(s.consistent[c]) for s in apart) for c in cmp.counts}
    both = sum(all(s.consistent.values()) for s in cmp.statements)
    neither = sum(not any(s.consistent.values()) for s in cmp.statements)
    nearest = sum(s.rule.startswith("nearest") for s in apart)
    rest = f"{both} of the {len(cmp.statements)} statements {'holds' if both == 1 else 'hold'} under both conventions"
    rest += f" and {neither} under neither" if neither else ""
    if not apart:
        return f"No statement tells the conventions apart ({rest})."
    best = max(closer.values())
    winners = [c for c, n in closer.items() if n == best]
    counts = ", ".join(f"{c} {n}" for c, n in closer.items())
    if len(winners) > 1:
        return (
            f"The statements do not single out one convention (closer on the {len(apart)} that tell them apart: "
            f"{counts}; {rest})."
        )
    how = f"all {len(apart)}" if best == len(apart) else f"{best} of the {len(apart)}"
    text = (
        f"The paper's Hill-muscle results are consistent with the '{winners[0]}' convention: it is closer on "
        f"{how} statements that tell the conventions apart (closer: {counts}); {rest}, which does not count."
    )
    if nearest:
        text += (
            f" {nearest} of the {len(apart)} ask which convention's value is nearer the paper's, a choice between the "
            "two rather than an agreement of its own."
        )
    return text


def _fig12_text(cmp) -> str:
    f12 = " ".join(
        f"Under the {c} convention |dx_a/dt| exceeds |dx_m/dt| of muscle 1 in {100 * f.faster_fraction:.0f} % of the "
        "stance time."
        for c, f in cmp.facts.items()
    )
    return (
        "The paper reads its Fig. 12 (muscle 1's muscle-end and contractile velocities) as the contractile element "
        "moving faster than the muscle end, and so doing more work. At the paper's optimum gait: " + f12 + " The "
        "convention decides whether the knee muscle's load stretches or compresses the tendon (dx_a/dt = dx_m/dt - "
        "(dF/dt)/k2), and so whether the tendon's length change takes motion off the contractile element or adds "
        "to it. This report's Fig. 12 shows the optimum gait under the main convention."
    )


def convention_section(cmp) -> list:
    """The paper's two sign conventions side by side (a ConventionComparison)."""
    text = (
        "The paper mixes two sign conventions. Its eq. (2), Q = +F dx/dq, makes its muscle force F "
        f"compression-positive (it reports F_1 = -{PAPER['peak_t1']:g} N for a pulling knee muscle), while its Hill "
        "equations (7)-(9) are written for a tension-positive force. The 'physical' convention (this package's "
        f"default, {cite_model(CONVENTIONS_HEADING)}) feeds the tension T into eqs. (7)-(9); the 'paper' "
        "convention feeds F = -T, "
        "literally as printed, with the slack length by the same rule (x_b0 = x_m(0) - x_a0 - F(0)/k2). The muscle-end "
        "quantities (COT_F, F_max) do not depend on the convention; the contractile ones do. The table evaluates "
        f"each of the paper's Hill statements at the paper's optimum gait ({fmt_point(PAPER['optimum'])}, "
        "Table 1 muscles) under both conventions."
    )
    orows = []
    for c in cmp.facts:
        o, f = cmp.optima.get(c), cmp.optimum_facts.get(c)
        extra = ("-", "-") if f is None else (f"{100 * f.fh1_excess:+.1f} %", f"{100 * f.faster_fraction:.0f} %")
        orows.append((c, fmt_best(o), *extra))
    header = (
        "Hill convention",
        "sweep optimum (main anchor)",
        "peak |F_h,1| above peak |T_1|",
        "stance with |dx_a,1/dt| > |dx_m,1/dt|",
    )
    return [
        Heading(2, "The paper's sign conventions, explained"),
        Paragraph(text),
        _statements_table(cmp),
        Paragraph(_convention_verdict(cmp)),
        Paragraph(_fig12_text(cmp)),
        Table(header, orows),
    ]


def _cost_cell(costs, model: str, level: str, per_kg_m: bool) -> str:
    """One cost of a Costs record as text: "undefined" where the model does not apply there (or
    under the Hill convention), "-" for J/(kg m) of a cost normalized by time."""
    from ..costs import cost_model

    if costs is None or level not in costs.energy.get(model, {}):
        return "undefined"
    if per_kg_m:
        return "-" if cost_model(model).normalization != "distance" else f"{costs.per_kg_m(model, level):.3f}"
    return f"{costs.cot(model, level):.4f}"


def costs_section(at_paper, at_study, torso_mass: float) -> list:
    """ "What running costs": every cost model at the three levels at the paper's optimum and the
    study's (two GaitResults), dimensionless and in J/(kg m); the anchors (human running, the robots of
    Table 2) with their source and kind; the study optimum's energy budget; and the template COT's
    candidate cause (``torso_mass``: the model's torso mass, kg)."""
    from ..costs import COST_MODELS, LEVELS
    from ..paper import HUMAN_RUNNING, TABLE2, TABLE2_KINDS

    g = at_study.plan.params.template.g
    rows = []
    for name, model in COST_MODELS.items():
        for level in LEVELS:
            if level not in model.levels:
                continue
            cells = [_cost_cell(r.costs, name, level, per) for r in (at_paper, at_study) for per in (False, True)]
            rows.append((name, level, *cells))
    header = (
        "cost model",
        "level",
        "paper's optimum, COT",
        "J/(kg m)",
        "study's optimum, COT",
        "J/(kg m)",
    )
    convention = at_study.hill.convention
    text = (
        "Each cost model of biped_hill.costs ("
        + cite_model("What a step costs: cost models and the energy budget (`biped_hill.costs`)")
        + ', "What a step costs") at the joints, the muscle ends '
        "and the contractile elements, divided by M g L (force-time: by M g t_step, a mean force per body weight; "
        "at the joints in metres), and as energy per body mass and distance, J/(kg m) = COT g. work is the paper's "
        "measure (COT_joint, COT_F, COT_Fh). work and positive are mechanical; margaria and minetti-alexander are "
        "metabolic estimates; joule is the electrical energy of the MIT Cheetah 3's motors at the joints. "
        f"Hill convention: {convention}"
        + (
            "; under the paper's convention F_h has no power meaning, so only work and force-time are defined at "
            "the contractile level."
            if convention == "paper"
            else "."
        )
    )
    lo, hi = HUMAN_RUNNING["net_metabolic"]
    anchors = [
        (
            "Human running, net metabolic",
            f"{lo / g:.2f}-{hi / g:.2f}",
            f"{lo:g}-{hi:g}",
            "metabolic",
            f"{HUMAN_RUNNING['source']}; nearly flat over 2-5 m/s",
        )
    ]
    for name, cot in TABLE2:
        kind, basis = TABLE2_KINDS[name]
        anchors.append((f"{name} (the paper's Table 2)", f"{cot:g}", f"{cot * g:.3g}", kind, basis))
    blocks = [
        Heading(2, "What running costs"),
        Paragraph(text),
        Table(header, rows),
        Paragraph(
            "Anchors, each with what kind of cost it is: compare metabolic estimates (margaria, "
            "minetti-alexander) with the human band, mechanical ones (work, positive) with the mechanical rows."
        ),
        Table(("anchor", "COT", "J/(kg m)", "kind", "source"), anchors),
    ]
    blocks += _budget_blocks(at_study)
    tpl = at_study.plan.template
    ratio = torso_mass / tpl.mass
    ours = at_study.summary.cot_pmb
    blocks.append(
        Paragraph(
            f"The template's COT: ours {ours:.4f}, the paper's {PAPER['cot_pmb']:g}. A candidate cause (a "
            f"hypothesis, not checked against the paper's code): the paper's leg force carries the torso's mass only, "
            f"{torso_mass:g} kg of the model's {tpl.mass:g} kg, which scales the COT by {ratio:.4f} to "
            f"{ours * ratio:.4f}, {abs(ours * ratio - PAPER['cot_pmb']):.4f} from the paper's "
            f"(ours unscaled: {abs(ours - PAPER['cot_pmb']):.4f} from it)."
        )
    )
    return blocks


def _budget_blocks(result) -> list:
    """The energy budget of one gait (physical Hill convention), as a table of J per step."""
    b = result.energy_budget
    if b is None:
        return [Paragraph("No energy budget: it holds in the physical Hill convention only.")]
    rows = [(f"positive work, {lv}", b.positive[lv]) for lv in b.positive]
    rows += [(f"negative work, {lv}", b.negative[lv]) for lv in b.negative]
    rows += [
        ("touch-down impact loss", b.impact_loss),
        ("touch-down height residual M g dz", b.height_residual),
        ("damper dissipation", b.dissipation),
        ("tendons: stored", b.tendon_stored),
        ("tendons: returned", b.tendon_returned),
        ("parallel springs: stored", b.spring_stored),
        ("parallel springs: returned", b.spring_returned),
        ("change of stored elastic energy", b.elastic_change),
        ("net contractile work", b.net["contractile"]),
        ("residual of the balance (contractile)", b.residual),
        ("sampled powers' net minus net (contractile)", b.quadrature["contractile"]),
    ]
    text = (
        "The energy budget of the study's optimum, J per step: net contractile work = impact loss + dissipation "
        "+ height residual + change of stored elastic energy + residual. The stored energies, the body's energy and "
        "with it the net work come from the sampled states, the dissipation and the gross works from the "
        "trapezoidal rule of the sampled powers (the COTs' rule); the residual is what the plan's impact loss and "
        "height residual leave (zero to rounding), and the sampled powers' net differs from the net work by the "
        "rule's O(h^2) error (and, under min-work, by the tension jumps it misses). "
        f"The tendons return {b.tendon_share:.2f} of the muscle-end positive "
        "work (humans: roughly 0.3-0.6 at 3-4.5 m/s)."
    )
    return [Paragraph(text), Table(("quantity", "J"), [(name, f"{value:.4g}") for name, value in rows])]


def _values(v) -> str:
    """One number, or the range of per-muscle values."""
    if isinstance(v, tuple | list):
        lo, hi = min(v), max(v)
        return f"{lo:.4g}" if lo == hi else f"{lo:.4g}..{hi:.4g}"
    return f"{v:.4g}"


def _verdict(row) -> str:
    """The package's verdict of a row, in words: "feasible" only when it says so."""
    if row.feasible:
        return "feasible"
    reasons = list(row.summary.infeasible_reasons)
    more = f" (and {len(reasons) - 2} more)" if len(reasons) > 2 else ""
    return "infeasible: " + "; ".join(reasons[:2]) + more


def fair_arrangement_section(rows: list, budget) -> list:
    """The arrangements compared under the strict rules (FairRow list; ``budget`` a
    :class:`~biped_hill.studies.FairBudget`)."""
    from ..analysis.comparison import PARAMETER_SETS
    from ..params import PHYSICAL, PHYSICAL_SLACK, FeasibilityRules

    rules = FeasibilityRules(strict=True)
    table = []
    for r in rows:
        s, h = r.summary, r.hill
        strain, fibre = r.tendon_strain, r.fibre_strain
        table.append(
            (
                r.gait,
                f"{r.arrangement} ({r.n_muscles})",
                r.parameters,
                r.sharing + ("" if r.searched_with in (None, r.sharing) else f" (searched with {r.searched_with})"),
                _values(h.k1),
                _values(h.k2),
                _values(h.c1),
                f"{s.cot_f:.3f}",
                f"{s.cot_fh:.3f}",
                "-" if strain is None else f"{strain:.3f}",
                "-" if fibre is None else f"{fibre:.3f}",
                f"{r.push_impulse:.2g}",
                "yes" if r.pays_off else "no",
                _verdict(r),
            )
        )
    searched = [r for r in rows if r.evaluations]
    evaluations = ", ".join(str(r.evaluations) for r in searched)
    feasible = [r for r in rows if r.feasible]
    text = (
        "The paper's future work asks about other arrangements of tension-only muscles. Each arrangement maps "
        "the planned joint torques to muscle tensions (tau = -R^T T, R the moment-arm matrix from the model's "
        "kinematics). Comparing them with one set of muscle parameters is not fair: Table 1's tendon (k2 3e4 N/m) "
        "on a muscle of a shorter moment arm makes a softer joint and a longer stretch. Here each arrangement is "
        "judged by the strict rules (tendon strain above "
        f"{rules.max_strain:g}, fibre strain (x_a - x_a0) / x_a0 beyond +-{rules.max_fibre_strain:g}, a "
        f"tension-only contractile element pushing with more than {rules.max_push_impulse:g} N s, and the plan's "
        "rules), each gait planned under the physical preset (anchor "
        f"{PHYSICAL['anchor']}, clearance {PHYSICAL['clearance']:g} m) so that the plan itself can meet them, with one "
        f"tendon slack length per physical muscle (slack rule {PHYSICAL_SLACK}) and the physical Hill convention. "
        "Rows: "
        + "; ".join(f"{k}: {v}" for k, v in PARAMETER_SETS.items())
        + ". The search is differential evolution with a small bounded budget "
        f"({budget.maxiter} generations of {budget.popsize} candidates per variable, seed {budget.seed}, then a "
        f"bounded local polish; evaluations: {evaluations}): its optimum is the best found within it, not a "
        "converged one. A candidate that breaks a strict rule pays a penalty, so a feasible one wins where the "
        "search finds one. The search scores a whole population at once and so shares the torques with the "
        "arrangement's per-sample rule (exact for the paper's muscles, min-tension2 for the tension-only "
        "ones); each optimized row is then scored with the rule that suits the arrangement: exact for the "
        "paper's push-pull muscles, pull-only (the whole-step sharing that keeps every contractile element "
        "pulling and every tension continuous) for the tension-only ones. x_a0 is Table 1's 0.25 m for the "
        f"paper's muscles and {FREE_LENGTH_RATIO:g} times each other muscle's length at the start of the step, "
        "not searched (under this slack rule it moves only the fibre strain). 'Pays off' means COT_Fh < COT_F; a "
        "row is called feasible only where the package's verdict says so"
        + (
            ": here " + ", ".join(f"{r.arrangement} ({r.parameters}) at {r.gait}" for r in feasible) + "."
            if feasible
            else "; no row is."
        )
    )
    header = (
        "gait",
        "arrangement (muscles)",
        "parameters",
        "sharing",
        "k1 [N/m]",
        "k2 [N/m]",
        "c1 [N s/m]",
        "COT_F",
        "COT_Fh",
        "largest tendon strain",
        "largest fibre strain",
        "largest push impulse [N s]",
        "Hill pays off",
        "verdict (strict rules)",
    )
    return [Heading(2, "Muscle arrangements"), Paragraph(text), Table(header, table)]
