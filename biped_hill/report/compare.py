"""The comparison's report: which actuation costs least at each speed, answered first, with numbers.

:func:`compare_blocks` builds the report's blocks from the records of
:func:`~biped_hill.compare.run.run_compare`; :func:`write_compare_report` writes ``report.md``
and a self-contained ``report.html``.
"""

from __future__ import annotations

import math
from pathlib import Path

from ..files import atomic_write
from .blocks import Figure, Heading, Paragraph, Table, to_html, to_markdown

# the budget's columns; an actuation without Hill muscles has no damper, springs or contractile balance ("-")
BUDGET_KEYS = (
    "impact_loss",
    "dissipation",
    "tendon_change",
    "spring_change",
    "body_change",
    "residual",
    "muscle_end_residual",
)


def _fmt(x, spec=".3f") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _cheapest(rows, speed):
    found = [r for r in rows if r["speed"] == speed and r["found"] and math.isfinite(r["cost_per_kg_m"])]
    return min(found, key=lambda r: r["cost_per_kg_m"]) if found else None


def answer(rows: list[dict], band: tuple, source: str) -> str:
    """The first paragraph: at each speed the cheapest actuation and its cost, the range of each
    actuation's costs, beside the human band."""
    speeds = sorted({r["speed"] for r in rows})
    per_speed = []
    for v in speeds:
        c = _cheapest(rows, v)
        per_speed.append(
            f"{v:g} m/s: none found" if c is None else f"{v:g} m/s: {c['actuation']} {c['cost_per_kg_m']:.2f}"
        )
    acts = list(dict.fromkeys(r["actuation"] for r in rows))
    ranges = []
    for a in acts:
        mine = [r for r in rows if r["actuation"] == a and r["found"] and math.isfinite(r["cost_per_kg_m"])]
        n = sum(1 for r in rows if r["actuation"] == a)
        if mine:
            lo, hi = min(r["cost_per_kg_m"] for r in mine), max(r["cost_per_kg_m"] for r in mine)
            kind = f"{mine[0]['cost_model']} at the {mine[0]['level'].replace('_', ' ')} level"
            ranges.append(f"{a} {lo:.2f}-{hi:.2f} ({kind}; feasible at {len(mine)} of {n} speeds)")
        else:
            ranges.append(f"{a}: no feasible gait found at any speed")
    wins = {}
    for v in speeds:
        c = _cheapest(rows, v)
        if c is not None:
            wins[c["actuation"]] = wins.get(c["actuation"], 0) + 1
    lead = max(wins, key=wins.get) if wins else None
    head = (
        f"Cheapest at most speeds: {lead} ({wins[lead]} of {len(speeds)} speeds). "
        if lead
        else "No feasible gait was found. "
    )
    return (
        head
        + "The cheapest feasible actuation, cost in J/(kg m), by speed: "
        + "; ".join(per_speed)
        + ". Each actuation's optimum over the speeds: "
        + "; ".join(ranges)
        + f". Human running costs {band[0]:g}-{band[1]:g} J/(kg m) net metabolic ({source}). "
        "The robots' costs are each actuation's own kind (the model and level named): the mechanical "
        "ones are not metabolic, and a cost of different kind or level is not the same quantity."
    )


def continuity_summary(steps, backward: bool = True) -> str:
    """One sentence: how many neighbouring steps jump, miss a cheaper point or change feasibility
    (``backward``: whether the comparison ran its backward pass)."""
    if not steps:
        return "With one speed there is no continuity in speed to check."
    tol = steps[0].tolerance
    jumps = sum(st.jump for st in steps)
    adopted = sum(1 for st in steps if st.adopted)
    missed = sum(st.missed_lower + st.missed_upper for st in steps)
    changes = sum(st.feasibility_changes for st in steps)
    return (
        f"Between neighbouring speeds ({len(steps)} steps over the actuations): {jumps} jumps of the "
        f"objective by more than {100 * tol:.0f} %, {missed} searches that missed a cheaper feasible point "
        f"(a neighbour's optimum scored at their speed) and {changes} changes of feasibility"
        + (
            f", after the backward pass gave {adopted} speeds their upper neighbour's cheaper optimum"
            if backward
            else ", with no backward pass"
        )
        + " (section Continuity in speed)."
    )


def continuity_blocks(steps, backward: bool = True) -> list:
    """The section "Continuity in speed": every neighbouring step of every actuation."""
    blocks = [
        Heading(2, "Continuity in speed"),
        Paragraph(
            "Each actuation's optimum at neighbouring speeds, and the same point (gait and actuation "
            "parameters) scored at both speeds: the lower speed's optimum at the upper speed (the upper "
            "search's warm start) and the upper speed's optimum at the lower speed. A jump is a change of "
            "the objective by more than the tolerance of the smaller cost; where the same point costs about "
            "the same at both speeds, a jump is the search's (its optimum moved to another region), not the "
            "cost of running's. A missed point is the upper speed's optimum that is feasible and cheaper at "
            "the lower speed than the lower speed's own optimum (the reverse would mean a lost warm start: the "
            "upper search starts from the lower optimum and keeps the cheapest point it scores). "
            + continuity_summary(steps, backward)
        ),
    ]
    if steps:
        header = (
            "actuation",
            "speeds [m/s]",
            "COT lower",
            "COT upper",
            "change",
            "lower optimum at upper",
            "upper optimum at lower",
            "finding",
        )

        def scored(x, ok):
            return _fmt(x, ".4f") + ("" if ok or not math.isfinite(x) else " (infeasible)")

        table = tuple(
            (
                st.actuation,
                f"{st.lower:g} -> {st.upper:g}",
                _fmt(st.cost_lower, ".4f"),
                _fmt(st.cost_upper, ".4f"),
                "-" if not math.isfinite(st.change) else f"{100 * st.change:+.1f} %",
                scored(st.lower_optimum_at_upper, st.lower_optimum_feasible_at_upper),
                scored(st.upper_optimum_at_lower, st.upper_optimum_feasible_at_lower),
                st.describe(),
            )
            for st in steps
        )
        blocks.append(Table(header, table))
    return blocks


def compare_blocks(spec, rows: list[dict], records: list[dict], figure: Path, band: tuple, source: str) -> list:
    """The report's blocks."""
    from ..compare.continuity import speed_steps

    steps = speed_steps(records)
    blocks = [
        Heading(1, "Which actuation costs least at each running speed"),
        Paragraph(answer(rows, band, source) + " " + continuity_summary(steps, spec.backward)),
    ]
    s = spec.setting
    blocks.append(
        Paragraph(
            f"Each (speed, actuation) is a co-optimization of the gait (template theta0, r0, zd0 at the speed, "
            f"xd0 solved for it; the swing knee), the geometry that moves a site and the Hill parameters "
            f"(k1, k2, c1, x_a0, shared by the muscles), under the verdict's rules (strict: {s.rules.strict}; "
            f"anchor {s.gait.anchor}, clearance {s.gait.clearance} m, slack rule {s.hill.slack}) as a constraint. "
            f"Search: differential evolution (seed {spec.seed}, maxiter {spec.maxiter}, popsize {spec.popsize}) "
            f"then COBYLA ({spec.polish} evaluations), warm-started from the lower speed's optimum "
            "(without one: an upright touch-down with the bare force actuator in series with a stiff tendon); "
            + (
                "then a backward pass gives each speed its upper neighbour's optimum where that is feasible "
                "and cheaper there; "
                if spec.backward
                else "no backward pass; "
            )
            + f"{s.sampling.samples} samples per phase."
        )
    )
    blocks.append(Figure(figure, "Cost of transport against speed, each actuation's cheapest feasible gait"))
    header = ("speed [m/s]", "actuation", "found", "objective", "J/(kg m)", "COT", "evaluations", "seconds", "verified")
    table = []
    for r in rows:
        table.append(
            (
                f"{r['speed']:g}",
                r["actuation"],
                "yes" if r["found"] else "none found",
                f"{r['cost_model']} ({r['level']})",
                _fmt(r["cost_per_kg_m"]),
                _fmt(r["cost"], ".4f"),
                r["evaluations"],
                _fmt(r["seconds"], ".1f"),
                {True: "yes", False: "NO", "": "-"}[r["verified"]],
            )
        )
    blocks += [Heading(2, "Every optimum"), Table(header, tuple(table))]
    blocks += continuity_blocks(steps, spec.backward)
    blocks.append(Heading(2, "Energy budgets of the optima (J per step)"))
    blocks.append(
        Paragraph(
            "Each actuation's own levels only: the motors have joints alone, the push-pull actuators "
            "no contractile element, damper or springs (-). residual: the net contractile work less the "
            "impact loss, damper dissipation, touch-down height residual and the springs' change; "
            "muscle_end_residual: the net muscle-end (= joint) work less the impact loss and height residual."
        )
    )
    btab = []
    for rec in records:
        b = rec.get("energy_budget")
        if not b:
            continue
        btab.append(
            (f"{rec['speed']:g}", rec["actuation"])
            + tuple(_fmt(b["work"].get(lv), ".1f") for lv in ("joint", "muscle_end", "contractile"))
            + tuple(_fmt(b.get(k), ".2f") for k in BUDGET_KEYS)
        )
    blocks.append(
        Table(
            ("speed", "actuation", "work joint", "work muscle end", "work contractile", *BUDGET_KEYS),
            tuple(btab),
        )
    )
    missed = [r for r in records if not r["found"]]
    if missed:
        blocks.append(Heading(2, "None found: the closest points and why"))
        blocks.append(
            Table(
                ("speed", "actuation", "violation", "reasons"),
                tuple(
                    (f"{r['speed']:g}", r["actuation"], _fmt(r["violation"], ".4g"), "; ".join(r["reasons"]))
                    for r in missed
                ),
            )
        )
    blocks.append(
        Paragraph(
            "Every optimum's record is in optima/<actuation>-<speed index>.json: a found optimum's with its "
            "complete inputs, which `biped-hill gait --params FILE` (and verify, replay) re-runs to the same "
            "costs exactly; a 'none found' record's with the closest point's variables and reasons only."
        )
    )
    return blocks


def write_compare_report(out: Path, blocks) -> tuple[Path, Path]:
    """Write ``out/report.md`` and the self-contained ``out/report.html``."""
    md, page = out / "report.md", out / "report.html"
    text_md, text_html = to_markdown(blocks, out), to_html(blocks)
    atomic_write(md, lambda p: Path(p).write_text(text_md))
    atomic_write(page, lambda p: Path(p).write_text(text_html))
    return md, page
