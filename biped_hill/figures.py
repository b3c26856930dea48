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
        ax.set_xlabel("time from touch-down [s]")
    axes[0, 0].legend(loc="best", fontsize=8)
    worst = {n: max(v.max_angle_error_stance, v.max_angle_error_flight) for n, v in verification.levels.items()}
    fig.suptitle(
        "Forward dynamics driven by the planned muscle inputs against the plan "
        "(grey line: take-off; dotted: simulated touch-down)\nmax joint-angle error: "
        + ", ".join(f"{n} {e:.2e} rad" for n, e in worst.items()),
        fontsize=11,
    )
    return fig


# ---------------------------------------------------------------------------- the sweep (Figs. 6-8)
def _first_hill_set(ds):
    """The sweep restricted to its first muscle parameter set (and a note if there were more)."""
    sizes = {d: ds.sizes[d] for d in ("k1", "k2", "c1", "x_a0")}
    sub = ds.isel(k1=0, k2=0, c1=0, x_a0=0)
    note = "" if all(n == 1 for n in sizes.values()) else " (first muscle parameter set)"
    return sub, note


def _grid_figure(ds, var: str, ylabel: str, title: str):
    """Rows theta_ex_knee, columns theta_ex_hip, x theta_knee, one labelled curve per L_ex.

    Feasible gaits are filled markers, infeasible ones hollow: nothing is hidden, but only
    the feasible gaits set the y range; an infeasible value outside it is drawn as a hollow
    triangle on the axes' edge, pointing the way it lies. A log y axis is used when the
    feasible values span more than two decades.
    """
    plt = _pyplot()
    sub, note = _first_hill_set(ds)
    rows, cols = sub["theta_ex_knee"].values, sub["theta_ex_hip"].values
    fig, axes = plt.subplots(
        len(rows),
        len(cols),
        figsize=(3.6 * len(cols), 2.9 * len(rows)),
        sharex=True,
        sharey=True,
        squeeze=False,
        constrained_layout=True,
    )
    values = sub[var].transpose(*sub["feasible"].dims).values
    ok_all = sub["feasible"].values & np.isfinite(values)
    finite = values[ok_all & (values > 0)] if ok_all.any() else values[np.isfinite(values) & (values > 0)]
    logy = bool(finite.size and finite.max() / finite.min() > 100.0)
    ylim = None
    if finite.size:
        lo, hi = float(finite.min()), float(finite.max())
        ylim = (lo / 1.15, hi * 1.15) if logy else (lo - 0.06 * (hi - lo or abs(hi)), hi + 0.06 * (hi - lo or abs(hi)))
    x = sub["theta_knee"].values
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, tk in enumerate(rows):
        for j, th in enumerate(cols):
            ax = axes[i, j]
            for n, l_ex in enumerate(sub["L_ex"].values):
                sel = sub.sel(theta_ex_knee=tk, theta_ex_hip=th, L_ex=l_ex)
                y = sel[var].values
                ok = sel["feasible"].values
                c = colors[n % len(colors)]
                ax.plot(x, np.where(ok, y, np.nan), color=c, lw=1.2, label=f"L_ex = {l_ex:g} m")
                ax.plot(x[ok], y[ok], "o", color=c, ms=5)
                inside = ~ok if ylim is None else ~ok & (y >= ylim[0]) & (y <= ylim[1])
                ax.plot(x[inside], y[inside], "o", mfc="none", color=c, ms=6)
                if ylim is not None:
                    # at the top / bottom edge: x in data, y in axes coordinates
                    for out, edge, marker in ((~ok & (y > ylim[1]), 0.97, "^"), (~ok & (y < ylim[0]), 0.03, "v")):
                        ax.plot(
                            x[out],
                            np.full(out.sum(), edge),
                            marker,
                            mfc="none",
                            color=c,
                            ms=6,
                            transform=ax.get_xaxis_transform(),
                        )
                if np.isfinite(y[-1]) and (ylim is None or ylim[0] <= y[-1] <= ylim[1]):
                    ax.annotate(
                        f"{l_ex:g}",
                        (x[-1], y[-1]),
                        textcoords="offset points",
                        xytext=(4, 0),
                        fontsize=7,
                        color=c,
                        va="center",
                    )
            if logy:
                ax.set_yscale("log")
            if ylim is not None:
                ax.set_ylim(*ylim)
            ax.set_title(f"theta_ex_knee {tk:g} deg, theta_ex_hip {th:g} deg", fontsize=8)
            ax.grid(alpha=0.3)
            if i == len(rows) - 1:
                ax.set_xlabel("theta_knee [deg]")
            if j == 0:
                ax.set_ylabel(ylabel)
    axes[0, 0].legend(fontsize=7, loc="best")
    fig.suptitle(
        f"{title}{note}\nfilled: feasible; hollow: infeasible (moment arm through zero), not used for the axis range; "
        "triangles on the edge: infeasible values outside it",
        fontsize=10,
    )
    return fig


def fig6_fmax(ds):
    """Fig. 6: F_max over the grid."""
    return _grid_figure(ds, "F_max", "F_max [N]", "Fig. 6  Largest muscle force F_max = max |T|")


def fig8_cot_fh(ds):
    """Fig. 8: COT_Fh over the grid."""
    return _grid_figure(ds, "COT_Fh", "COT_Fh", "Fig. 8  Contractile-element cost of transport COT_Fh")


def fig7_cot_f(ds):
    """Fig. 7: COT_F against theta_knee, every geometry of the grid overlaid."""
    plt = _pyplot()
    sub, note = _first_hill_set(ds)
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    x = sub["theta_knee"].values
    stacked = sub["COT_F"].stack(geometry=("L_ex", "theta_ex_knee", "theta_ex_hip")).transpose("theta_knee", ...)
    ax.plot(x, stacked.values, color="tab:blue", alpha=0.35, lw=1)
    ax.plot(x, sub["COT_joint"].values, "ks--", ms=5, lw=1, label="joint-level COT")
    ax.plot([], [], color="tab:blue", label=f"COT_F, all {stacked.sizes['geometry']} geometries")
    spread = float(np.nanmax(np.ptp(stacked.values, axis=1) / np.abs(np.nanmean(stacked.values, axis=1))))
    ax.set_xlabel("theta_knee [deg]")
    ax.set_ylabel("COT_F")
    ax.set_title(
        f"Fig. 7  COT_F against the swing-knee angle{note}\nlargest relative spread across geometries {spread:.1e}",
        fontsize=10,
    )
    ax.grid(alpha=0.3)
    ax.legend()
    return fig


# ---------------------------------------------------------------------------- one gait (Figs. 9-12)
def _step_times(result):
    p = result.plan
    return p.stance.t, p.flight.t


def fig9_stick(result, robot, frames: int = 14):
    """Fig. 9: stick diagram of the step with the bone extensions, the muscles, the COM path and the
    template hip path; the legend names the legs in each phase."""
    plt = _pyplot()
    from . import jets
    from .model import com_jet
    from .muscle import attachment_points

    p = result.plan
    q_all = np.concatenate([p.stance.q, p.flight.q])
    t_all = np.concatenate([p.stance.t, p.flight.t])
    fig, ax = plt.subplots(figsize=(12, 4.5), constrained_layout=True)
    picks = np.unique(np.linspace(0, len(t_all) - 1, frames).astype(int))
    ends = attachment_points(robot, result.geometry, q_all[picks])  # (frames, 4 muscles, 2 ends, 2)
    # ends of the bone extensions: (base, tip) of K1->B, E->D, K2->P (see attachment_points' order)
    knee1, tip_b, tip_d, knee2, tip_p = ends[:, 1, 0], ends[:, 0, 1], ends[:, 1, 1], ends[:, 2, 1], ends[:, 3, 0]
    styles = {
        (0, True): ("tab:blue", "leg 1, stance"),
        (1, True): ("tab:orange", "leg 2 (swing), stance"),
        (0, False): ("tab:cyan", "leg 1, flight"),
        (1, False): ("tab:red", "leg 2, flight"),
    }
    labelled = set()

    def once(label):
        if label in labelled:
            return None
        labelled.add(label)
        return label

    for n, k in enumerate(picks):
        hip = q_all[k, :2]
        stance = bool(t_all[k] <= p.stance.t[-1])
        knees, toes = (knee1[n], knee2[n]), (ends[n, 0, 0], ends[n, 3, 1])
        for leg in (0, 1):
            color, label = styles[(leg, stance)]
            ax.plot(
                *np.stack([hip, knees[leg], toes[leg]]).T,
                "-o",
                color=color,
                ms=2.5,
                lw=1.2,
                alpha=0.8,
                label=once(label),
            )
        for base, tip in ((knee1[n], tip_b[n]), (hip, tip_d[n]), (knee2[n], tip_p[n])):
            ax.plot(
                *np.stack([base, tip]).T,
                color="dimgrey",
                lw=2.2,
                alpha=0.8,
                label=once(f"bone extensions (L_ex {result.geometry.l_ex:g} m)"),
            )
        for i in range(ends.shape[1]):
            ax.plot(*ends[n, i].T, color="tab:purple", lw=0.8, alpha=0.7, label=once("muscles 1-4"))
        ax.plot([hip[0], hip[0]], [hip[1], hip[1] + 0.5], color="grey", lw=2, alpha=0.6, label=once("torso"))
    cx, cz = com_jet(robot.chain, jets.Jet(q_all[None]))  # all samples in one pass
    ax.plot(cx.value, cz.value, "k-", lw=1.5, label="multibody COM")
    ax.plot(p.stance.q[:, 0], p.stance.q[:, 1], "g--", lw=1.5, label="hip on the degree-4 template path")
    ax.axhline(0.0, color="saddlebrown", lw=1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.set_title("Fig. 9  Stick diagram of the step with bone extensions and muscles", fontsize=10)
    return fig


def _step_figure(result, curves, ylabel: str, title: str):
    """One axes over the step: each curve (label, colour, stance values, flight values) solid
    in stance and dashed in flight, with the take-off marked."""
    plt = _pyplot()
    t_s, t_f = _step_times(result)
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    for label, color, stance, flight in curves:
        ax.plot(t_s, stance, color=color, lw=1.5, label=label)
        ax.plot(t_f, flight, color=color, lw=1.5, ls="--")
    ax.axvline(t_s[-1], color="grey", lw=0.8)
    ax.set_xlabel("time from touch-down [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend()
    return fig


def _muscle_labels(result) -> tuple:
    """Each muscle's label: T_1..T_4 for the paper's muscles, the arrangement's names otherwise."""
    arrangement = getattr(result, "arrangement", None)
    if arrangement is None:
        return tuple(f"T_{i + 1}" for i in range(result.stance.forces.tension.shape[1]))
    return tuple(arrangement.names)


def fig10_tensions(result):
    """Fig. 10: every muscle's tension over the step (stance solid, flight dashed); the paper's four
    muscles (a GaitResult) or an arrangement's (an ArrangementResult)."""
    st, fl = result.stance.forces.tension, result.flight.forces.tension
    colors = ("tab:blue", "tab:orange", "tab:green", "tab:red")
    if st.shape[1] > len(colors):
        colors = tuple(_pyplot().colormaps["tab20"](i % 20) for i in range(st.shape[1]))
    curves = [(label, colors[i], st[:, i], fl[:, i]) for i, label in enumerate(_muscle_labels(result))]
    return _step_figure(
        result, curves, "muscle tension T [N] (tension > 0)", "Fig. 10  Muscle-end forces (stance solid, flight dashed)"
    )


def _muscle_title(result, muscle: int) -> str:
    """ "Muscle 1" for the paper's first muscle, else the muscle's name."""
    arrangement = getattr(result, "arrangement", None)
    return f"Muscle {muscle + 1}" if arrangement is None else f"Muscle {arrangement.names[muscle]}"


def fig11_muscle1_forces(result, muscle: int = 0):
    """Fig. 11: muscle 1 (or the muscle of index ``muscle``) tension and contractile force."""
    st, fl, k = result.stance, result.flight, muscle
    sign = result.hill.force_sign  # both curves in the Hill convention's sign: F = s T beside F_h
    n = str(k + 1) if getattr(result, "arrangement", None) is None else result.arrangement.names[k]
    end = f"muscle end T_{n}" if sign > 0 else f"muscle end F_{n} = -T_{n} (the paper's F)"
    curves = [
        (end, "tab:blue", sign * st.forces.tension[:, k], sign * fl.forces.tension[:, k]),
        (f"contractile element F_h,{n}", "tab:red", st.contractile.f_h[:, k], fl.contractile.f_h[:, k]),
    ]
    return _step_figure(
        result,
        curves,
        "force [N] (tension > 0)" if sign > 0 else "force [N] (compression > 0, the paper's sign)",
        f"Fig. 11  {_muscle_title(result, k)}: muscle-end and contractile forces (stance solid, flight dashed)",
    )


def fig12_muscle1_velocities(result, muscle: int = 0):
    """Fig. 12: muscle 1 (or the muscle of index ``muscle``) muscle-end and contractile-element velocities."""
    st, fl, k = result.stance, result.flight, muscle
    curves = [
        ("muscle end dx_m/dt", "tab:blue", st.forces.kinematics.dx_m[:, k], fl.forces.kinematics.dx_m[:, k]),
        ("contractile element dx_a/dt", "tab:red", st.contractile.dx_a[:, k], fl.contractile.dx_a[:, k]),
    ]
    return _step_figure(
        result,
        curves,
        "velocity [m/s] (> 0: lengthening)",
        f"Fig. 12  {_muscle_title(result, k)}: muscle-end and contractile velocities (stance solid, flight dashed)",
    )


def fig_grf(result):
    """Ground reaction on the stance toe with the template leg force's components."""
    plt = _pyplot()
    p = result.plan
    t = p.stance.t
    grf = result.dynamics.grf
    x, z = p.template.stance_state(t)
    r = np.hypot(x.value, z.value)
    fr = p.template.leg_force(t)
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    ax.plot(t, grf[:, 0], color="tab:blue", lw=1.5, label="GRF_x (multibody)")
    ax.plot(t, grf[:, 1], color="tab:red", lw=1.5, label="GRF_z (multibody)")
    ax.plot(t, fr * x.value / r, color="tab:blue", ls=":", label="template leg force, x")
    ax.plot(t, fr * z.value / r, color="tab:red", ls=":", label="template leg force, z")
    ax.axhline(0.0, color="grey", lw=0.8)
    ax.set_xlabel("time from touch-down [s]")
    ax.set_ylabel("force on the robot [N]")
    ax.set_title("Ground reaction of the gait in stance", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend()
    return fig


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
    from .actuation import ARRANGEMENTS, arrangement, site_positions
    from .params import Geometry

    geometry = geometry or Geometry()
    if q is None:
        q = np.array([0.0, 0.75, np.radians(20.0), np.radians(60.0), np.radians(-25.0), np.radians(45.0)])
    fig, axes = plt.subplots(1, len(ARRANGEMENTS), figsize=(5.2 * len(ARRANGEMENTS), 5.4), constrained_layout=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, name in zip(axes, ARRANGEMENTS, strict=True):
        arr = arrangement(name, robot, geometry, sites)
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
