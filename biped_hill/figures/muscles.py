"""Figures of the muscles themselves: the cost's sensitivity to the Hill parameters, the arrangements' sites."""

from __future__ import annotations

import numpy as np

from .style import _pyplot


def fig_sensitivity(sens, optimum=None):
    """COT_Fh and peak |F_h| against k2 (log axis, one curve per k1), against k1 and against c1,
    with the bare actuator (COT_F, max |T|) as a line.

    Parameters
    ----------
    sens : Sensitivity
    optimum : MuscleOptimum, optional (marked)

    Returns
    -------
    Figure with 6 axes: row 1 COT_Fh, row 2 peak |F_h|; columns k2, k1, c1.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5), constrained_layout=True)
    b = sens.base.arrays()
    for n, k1 in enumerate(sens.k1_values):
        axes[0, 0].semilogx(sens.k2, sens.cot_fh_k2[n], label=f"k1 = {k1:g} N/m")
        axes[1, 0].semilogx(sens.k2, sens.peak_fh_k2[n], label=f"k1 = {k1:g} N/m")
    axes[0, 1].plot(sens.k1, sens.cot_fh_k1, color="tab:purple", label=f"k2 = {b['k2'][0]:g} N/m")
    axes[1, 1].plot(sens.k1, sens.peak_fh_k1, color="tab:purple", label=f"k2 = {b['k2'][0]:g} N/m")
    axes[0, 2].plot(sens.c1, sens.cot_fh_c1, color="tab:brown", label=f"k1 = {b['k1'][0]:g}, k2 = {b['k2'][0]:g}")
    axes[1, 2].plot(sens.c1, sens.peak_fh_c1, color="tab:brown", label=f"k1 = {b['k1'][0]:g}, k2 = {b['k2'][0]:g}")
    axes[0, 0].set_yscale("log")  # a soft tendon costs orders of magnitude more
    axes[1, 0].set_yscale("log")
    for ax in axes[0]:
        ax.axhline(sens.cot_f, color="black", ls="--", lw=1.2, label=f"bare actuator COT_F = {sens.cot_f:.3f}")
        ax.set_ylabel("COT_Fh")
    for ax in axes[1]:
        ax.axhline(sens.f_max, color="black", ls="--", lw=1.2, label=f"bare actuator max |T| = {sens.f_max:.0f} N")
        ax.set_ylabel("peak |F_h| [N]")
    if optimum is not None and np.ndim(optimum.hill.k2) == 0:
        axes[0, 0].plot(
            [optimum.hill.k2], [optimum.cot_fh], "k*", ms=12, label=f"optimum (k1 = {optimum.hill.k1:.0f} N/m)"
        )
    for ax, label in zip(
        axes[1],
        ("k2 [N/m] (series, tendon)", "k1 [N/m] (parallel spring)", "c1 [N s/m] (parallel damper)"),
        strict=True,
    ):
        ax.set_xlabel(label)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(
        f"Sensitivity of the contractile cost and force to the Hill parameters (others at k1 "
        f"{b['k1'][0]:g} N/m, k2 {b['k2'][0]:g} N/m, c1 {b['c1'][0]:g} N s/m, x_a0 {b['x_a0'][0]:g} m)",
        fontsize=10,
    )
    return fig


def fig_arrangements(robot, geometry=None, q=None, sites=None):
    """The shipped muscle arrangements drawn on the robot at one configuration (one panel each).

    Parameters
    ----------
    robot : Robot
    geometry : Geometry, optional (default: the paper's optimum)
    q : ndarray (6,), optional (default: mid-stance of the paper's optimum gait, legs apart)
    sites : SiteParams, optional

    Returns
    -------
    Figure with one axes per arrangement; tension-only muscles solid, push-pull dashed.
    """
    plt = _pyplot()
    from ..actuation import ARRANGEMENTS, arrangement, site_positions
    from ..params import Geometry

    geometry = geometry or Geometry()
    if q is None:
        q = np.array([0.0, 0.75, np.radians(20.0), np.radians(60.0), np.radians(-25.0), np.radians(45.0)])
    fig, axes = plt.subplots(1, len(ARRANGEMENTS), figsize=(5.2 * len(ARRANGEMENTS), 5.4), constrained_layout=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, name in zip(axes, ARRANGEMENTS, strict=True):
        arr = arrangement(name, robot=robot, geometry=geometry, sites=sites)
        ends = site_positions(robot, arr, q)  # (m, 2 ends, 2)
        joints = site_positions(robot, None, q)
        for leg, color in ((1, "tab:blue"), (2, "tab:orange")):
            chain = np.stack([joints["hip"], joints[f"knee_{leg}"], joints[f"toe_{leg}"]])
            ax.plot(*chain.T, "-o", color=color, lw=3, ms=4, alpha=0.5, label=f"leg {leg}")
        ax.plot(*np.stack([joints["hip"], joints["hip"] + [0.0, 0.5]]).T, color="grey", lw=4, alpha=0.5, label="torso")
        for i, muscle in enumerate(arr.muscles):
            ls = "-" if muscle.tension_only else "--"
            ax.plot(*ends[i].T, ls, color=colors[i % len(colors)], lw=1.6, label=muscle.name)
            ax.plot(*ends[i].T, "k.", ms=4)
        ax.set_aspect("equal")
        ax.set_title(
            f"{name}: {len(arr)} muscles ({'tension-only' if arr.tension_only.all() else 'push-pull'})", fontsize=10
        )
        ax.set_xlabel("x [m]")
        ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0))
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("z [m]")
    return fig
