"""Figures. Each function returns a matplotlib Figure and never calls ``plt.show()``.

matplotlib is optional (``pip install biped_hill[plot]``) and imported only here, on use.
"""

from __future__ import annotations

import numpy as np

from .errors import BipedHillError

JOINT_LABELS = ("hip 1 (phi_th1)", "knee 1 (beta_1)", "hip 2 (phi_th2)", "knee 2 (beta_2)")


def _pyplot():
    try:
        import matplotlib

        if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo"):
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - exercised only without matplotlib
        raise BipedHillError(
            "plotting needs matplotlib: pip install 'biped_hill[plot]' (or pip install matplotlib)"
        ) from exc
    return plt


def plot_verification(result, verification):
    """Planned against simulated joint angles, one panel per joint, for each verified level.

    Parameters
    ----------
    result : GaitResult
    verification : Verification

    Returns
    -------
    matplotlib.figure.Figure with 4 axes (plus a twin axis per panel for the error).
    """
    plt = _pyplot()
    plan = result.plan
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True, constrained_layout=True)
    t_plan = np.concatenate([plan.stance.t, plan.flight.t])
    q_plan = np.degrees(np.concatenate([plan.stance.q, plan.flight.q])[:, 2:])
    styles = {"muscle-end": ("tab:red", "--"), "contractile": ("tab:green", ":")}
    for k, ax in enumerate(axes.flat):
        ax.plot(t_plan, q_plan[:, k], color="black", lw=2.0, label="plan")
        for name, lv in verification.levels.items():
            color, ls = styles.get(name, ("tab:blue", "-."))
            t_sim = np.concatenate([lv.t_stance, lv.t_flight])
            q_sim = np.degrees(np.concatenate([lv.q_stance, lv.q_flight])[:, 2 + k])
            ax.plot(t_sim, q_sim, color=color, ls=ls, lw=1.5, label=f"simulated, {name}")
        ax.axvline(plan.stance.t[-1], color="grey", lw=0.8)
        for lv in verification.levels.values():
            if lv.touchdown_time is not None:
                ax.axvline(lv.touchdown_time, color="grey", lw=0.8, ls=":")
        ax.set_title(JOINT_LABELS[k])
        ax.set_ylabel("angle [deg]")
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time from touch-down [s]  (grey: take-off; dotted: simulated touch-down)")
    axes[0, 0].legend(loc="best", fontsize=8)
    worst = {n: max(v.max_angle_error_stance, v.max_angle_error_flight) for n, v in verification.levels.items()}
    fig.suptitle(
        "Forward dynamics driven by the planned muscle inputs against the plan\nmax joint-angle error: "
        + ", ".join(f"{n} {e:.2e} rad" for n, e in worst.items()),
        fontsize=11,
    )
    return fig
