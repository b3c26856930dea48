"""The report's section on the torso: what holds it level, and what it does when it is free.

The held torso (the paper's theta_5 = 0) needs a torque from the world (:mod:`biped_hill.torso`);
the free torso (:mod:`biped_hill.pitch`) keeps the body's angular momentum and pitches instead.
"""

from __future__ import annotations

import math

from .blocks import Heading, Paragraph, Table


def torso_section(held, free) -> list:
    """Blocks comparing the held torso of ``held`` (a GaitResult, e.g. the study's optimum) with
    the free torso of ``free`` (a GaitResult planned with ``GaitParams(torso="free")``)."""
    h, f = held.planned.torso, free.planned.torso
    pp = free.plan.pitch
    p, rate = pp.pitch, pp.pitch_rate
    rows = [
        (
            "plan",
            f"{held.plan.params.anchor} anchor, leg reference {held.plan.params.leg_reference}",
            f"{free.plan.params.anchor} anchor, leg reference {free.plan.params.leg_reference}",
        ),
        ("torque on the torso, peak (N m)", f"{h.peak:.4g}", f"{f.peak:.2g}"),
        ("flight angular impulse (N m s)", f"{h.impulse_flight:.4g}", f"{f.impulse_flight:.2g}"),
        (
            "H_com over the step (kg m^2/s)",
            f"{min(h.h_com_stance.min(), h.h_com_flight.min()):.4g} to "
            f"{max(h.h_com_stance.max(), h.h_com_flight.max()):.4g}",
            f"{pp.h_com_stance:.4g} (constant)",
        ),
        ("torso pitch (deg)", "0 (held)", f"{math.degrees(p.min()):.2f} to {math.degrees(p.max()):.2f}"),
        ("pitch rate (deg/s)", "0", f"{math.degrees(rate.min()):.1f} to {math.degrees(rate.max()):.1f}"),
        (
            "COT_F / COT_Fh",
            f"{held.summary.cot_f:.4f} / {held.summary.cot_fh:.4f}",
            f"{free.summary.cot_f:.4f} / {free.summary.cot_fh:.4f}",
        ),
    ]
    text = (
        "The paper holds the torso level (theta_5 = 0): the world exerts the torque in the first column on "
        "it, which no cost sees. A free torso (--torso free, implied by --physical for one gait) needs none: "
        "its pitch is planned so that the whole body keeps its angular momentum about its centre of mass "
        "(constant through the step with the COM anchor and an impact-free touch-down) and the step is "
        'periodic with the legs swapped (docs/model.md, "The free torso").'
    )
    return [Heading(2, "What holds the torso"), Paragraph(text), Table(("", "held torso", "free torso"), rows)]
