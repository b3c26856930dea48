"""The comparison's figure: cost of transport against speed, per actuation, beside human running."""

from __future__ import annotations

import math

from .style import _pyplot

HUMAN_LABEL = "human running, net metabolic"


def fig_cost_speed(rows: list[dict], band: tuple, source: str):
    """Each actuation's optimum cost (J/(kg m)) against speed, one line per actuation, each labelled
    with what kind of cost it is (model and level); the human band shaded; a "none found" speed is
    marked on the axis.

    Parameters
    ----------
    rows : list of dict
        :func:`~biped_hill.compare.run.record_rows`' rows (speed, actuation, found, cost_model,
        level, cost_per_kg_m).
    band : (low, high)
        The human band, J/(kg m).
    source : str
        Where the band is from.

    Returns
    -------
    Figure
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10.5, 6.5), constrained_layout=True)
    speeds = sorted({r["speed"] for r in rows})
    ax.axhspan(*band, color="tab:gray", alpha=0.25, label=f"{HUMAN_LABEL} {band[0]:g}-{band[1]:g} J/(kg m) ({source})")
    acts = list(dict.fromkeys(r["actuation"] for r in rows))
    for n, act in enumerate(acts):
        mine = [r for r in rows if r["actuation"] == act]
        kind = f"{mine[0]['cost_model']}, {mine[0]['level'].replace('_', '-')} level"
        xs = [r["speed"] for r in mine if r["found"] and math.isfinite(r["cost_per_kg_m"])]
        ys = [r["cost_per_kg_m"] for r in mine if r["found"] and math.isfinite(r["cost_per_kg_m"])]
        (line,) = ax.plot(xs, ys, "o-", color=f"C{n}", label=f"{act} ({kind})")
        missed = [r["speed"] for r in mine if not r["found"]]
        if missed:
            ax.plot(missed, [0.0] * len(missed), "x", color=line.get_color(), ms=9, clip_on=False)
    ax.set_xlabel("average running speed [m/s]")
    ax.set_ylabel("cost of transport [J/(kg m)]")
    ax.set_title("Cost of transport against speed: each actuation's cheapest feasible gait")
    ax.set_xticks(speeds)
    ax.set_ylim(bottom=0.0)
    if any(not r["found"] for r in rows):  # a key entry, not a note inside the axes (it sat on the marks)
        ax.plot([], [], "x", color="k", ms=9, label="x on the axis: none found at that speed")
    # below the axes, where it hides no point (inside, it covered the motors' costliest one)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=2, fontsize=8)
    return fig
