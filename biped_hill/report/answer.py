"""The report's opening: the answer to the study's question, in numbers, before any table.

Does the Hill muscle pay off, i.e. is COT_Fh (the contractile elements' work) below COT_F (a bare
force actuator at the muscle ends)? :func:`answer_section` says so at the paper's optimum, over
the grid (how often, and at which bone extensions), at the best gait and with optimized
stiffnesses, and qualifies "feasible" as the paper's rules with the physical preset beside it.
Every number is read from the results it is given; nothing is written in advance.
"""

from __future__ import annotations

import json

import numpy as np

from ..analysis import grid_statistics, largest_magnitude, rejection_reasons
from ..paper import PAPER
from .blocks import Heading, Paragraph
from .text import cite_model, fmt_point

PHYSICAL_HEADING = "Physically consistent gaits (clearance, strict rules, `--physical`)"  # of docs/model.md

# units of the template's and the sampling's attributes, for the sentence that says what was computed
_UNITS = {"r0": "m", "theta0": "rad", "xd0": "m/s", "zd0": "m/s", "g": "m/s^2"}


def _pays(sl) -> int:
    """Feasible gaits of a SliceStats whose COT_Fh is not above COT_F."""
    return sl.n_feasible - sl.n_fh_above_f


def _where(per_l_ex) -> str:
    """At which L_ex values the Hill muscle pays off: "only at the longest bone extension, L_ex 0.2 m",
    "only at L_ex >= 0.15 m", "at L_ex 0.1, 0.2 m" or "at no L_ex value"."""
    ordered = sorted(per_l_ex, key=lambda sl: sl.l_ex)
    paying = [sl.l_ex for sl in ordered if _pays(sl) > 0]
    values = [sl.l_ex for sl in ordered]
    if not paying:
        return "at no L_ex value"
    if len(paying) == len(values):
        return "at every L_ex value"
    if paying == values[-len(paying) :]:
        if len(paying) == 1:
            return f"only at the longest bone extension, L_ex {paying[0]:g} m"
        return f"only at the longer bone extensions, L_ex >= {paying[0]:g} m"
    return "only at L_ex " + ", ".join(f"{v:g}" for v in paying) + " m"


def _k(value) -> str:
    return f"{value:.4g}" if np.ndim(value) == 0 else "per muscle " + ", ".join(f"{v:.4g}" for v in value)


def _bottom_line(stats) -> str:
    whole, n_pay = stats.whole, _pays(stats.whole)
    per = "; ".join(f"L_ex {sl.l_ex:g} m: {_pays(sl)} of {sl.n_feasible}" for sl in stats.per_l_ex)
    return (
        f"With Table 1's muscle ({stats.hill_convention} Hill convention, anchor {stats.anchor}) the Hill muscle pays "
        f"off (COT_Fh <= COT_F) in {n_pay} of the {whole.n_feasible} gaits of the grid that are feasible under the "
        f"paper's rules (median COT_Fh / COT_F {whole.median_ratio:.2f}), {_where(stats.per_l_ex)} ({per})."
    )


def _paper_point(mine) -> str:
    p = mine.at_paper_point
    if p is None:
        return ""
    pays = p.cot_fh.value <= p.cot_f.value
    return (
        f" At the paper's optimum gait ({fmt_point(PAPER['optimum'])}) it {'pays off' if pays else 'does not'}: "
        f"COT_Fh {p.cot_fh.value:.3f} against COT_F {p.cot_f.value:.3f} (the paper: {PAPER['cot_fh']:g} against "
        f"{PAPER['cot_f']:g})."
    )


def _best(opt) -> str:
    if opt.cot_fh <= opt.cot_f:
        return (
            f" The cheapest feasible gait, {fmt_point(opt)}, has COT_Fh {opt.cot_fh:.3f} against COT_F "
            f"{opt.cot_f:.3f}: {100 * (1 - opt.cot_fh / opt.cot_f):.0f} % less than the bare actuator."
        )
    return (
        f" Even the cheapest feasible gait, {fmt_point(opt)}, costs more with the Hill muscle: COT_Fh "
        f"{opt.cot_fh:.3f} against COT_F {opt.cot_f:.3f}."
    )


def _muscles(muscles) -> str:
    if muscles is None:
        return ""
    h = muscles.hill
    verb = "pays off" if muscles.cot_fh <= muscles.cot_f else "still costs more"
    return (
        f" With its stiffnesses optimized (k1 {_k(h.k1)} N/m, k2 {_k(h.k2)} N/m, section 'Which muscle parameters "
        f"make the Hill muscle pay off') that gait's Hill muscle {verb}: COT_Fh {muscles.cot_fh:.3f} against "
        f"{muscles.cot_fh_table1:.3f} with Table 1 and COT_F {muscles.cot_f:.3f}."
    )


def _other_sweeps(grids) -> str:
    if len(grids) < 2:
        return ""
    rest = "; ".join(
        f"anchor {g.anchor}, {g.hill_convention} convention: {_pays(g.whole)} of {g.whole.n_feasible}"
        for g in grids[1:]
    )
    return f" The other sweeps of this report, gaits that pay off of those feasible: {rest}."


def _feasible_means(summary, physical) -> str:
    text = (
        " 'Feasible' throughout means the paper's two rules only: every moment arm keeps its sign and the stance "
        "ground reaction pushes. They pass gaits that could not happen:"
    )
    facts = [f"the study's optimum puts its swing toe {-100 * summary.min_swing_toe_height:.1f} cm below the ground"]
    strain = largest_magnitude(summary.peak_strain)
    if strain is not None:
        facts.append(f"stretches a tendon by {100 * strain:.0f} % of its slack length")
    text += " " + " and ".join(facts) + "."
    if physical is None:
        return text
    text += (
        " Beside them, the physical preset (--physical: the centre of mass on the template, 2 cm swing-toe "
        f"clearance, strict rules; {cite_model(PHYSICAL_HEADING)}) "
        f"finds {physical.n_feasible} of {physical.n_gaits} gaits feasible"
    )
    if physical.n_feasible == 0:
        reasons = rejection_reasons(physical.dataset)
        top = f" (most common reason: {reasons[0][0]}, {reasons[0][1]} gaits)" if reasons else ""
        return (
            text + f"{top}, so under physical rules the question has no answer on this grid "
            "(section 'Under physical rules')."
        )
    stats = grid_statistics(physical.dataset)
    return text + f", of which {_pays(stats.whole)} pay off, {_where(stats.per_l_ex)} (section 'Under physical rules')."


def answer_section(sweep, summary, mine, grids, muscles=None, physical=None) -> list:
    """The answer first: a heading and one paragraph, every number from the arguments.

    ``sweep``: the study's SweepResult (with a feasible optimum); ``summary``: its optimum gait's
    Summary; ``mine``: its :class:`~biped_hill.analysis.OurNumbers`; ``grids``: GridStats, the
    study's first; ``muscles``: the optimum's MuscleOptimum; ``physical``: the SweepResult of the
    physical preset.
    """
    text = _bottom_line(grids[0]) + _paper_point(mine) + _best(sweep.optimum) + _muscles(muscles)
    text += _other_sweeps(grids) + _feasible_means(summary, physical)
    return [Heading(2, "The answer: does the Hill muscle pay off?"), Paragraph(text)]


def computed_text(sweep) -> str:
    """What was computed, in words: the sweep's size, time, sampling and template."""
    ds = sweep.dataset
    sampling = json.loads(ds.attrs["sampling"])
    template = json.loads(ds.attrs["template"])
    how = ", ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in sampling.items())
    tpl = ", ".join(f"{k} {v:g} {_UNITS.get(k, '')}".rstrip() for k, v in template.items())
    return (
        f"Sweep of {sweep.n_gaits} gaits ({sweep.n_feasible} feasible under the paper's rules, {sweep.n_failed} "
        f"failed) in {sweep.elapsed:.2f} s. Sampling: {how}. Template at touch-down: {tpl}."
    )
