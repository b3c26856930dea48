"""Figures of one gait: Fig. 9 (stick figure), Figs. 10-12 (tensions, muscle forces and velocities),
the ground reaction, and the verification against the plan."""

from __future__ import annotations

import numpy as np

from .style import JOINT_LABELS, LABELS, _pyplot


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
def _step_times(result):
    p = result.plan
    return p.stance.t, p.flight.t


TORSO_DRAWN = 0.5  # m: the torso's line above the hip in Fig. 9
STICK_HEIGHT = 4.5  # in: Fig. 9's height; its width follows the drawing's aspect
LEGEND_WIDTH = 2.9  # in: room for Fig. 9's legend beside the axes


# colour and legend label of a leg (0: leg 1, 1: leg 2, the swing leg) in stance (True) and flight
_STICK_LEGS = {
    (0, True): ("tab:blue", "leg 1, stance"),
    (1, True): ("tab:orange", "leg 2 (swing), stance"),
    (0, False): ("tab:cyan", "leg 1, flight"),
    (1, False): ("tab:red", "leg 2, flight"),
}


def _draw_stick_frame(ax, hip, knees, toes, extensions, muscles, stance: bool, l_ex: float, once) -> None:
    """One frame of Fig. 9: both legs, the bone extensions, the muscles and the torso.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    hip : ndarray, (2,)
        Hip position (x, z) [m].
    knees, toes : pair of ndarray, (2,)
        Knee and toe positions [m] of leg 1 and leg 2.
    extensions : sequence of (base, tip) ndarray pairs, (2,) each
        The bone extensions K1->B, E->D, K2->P [m].
    muscles : ndarray, (M, 2, 2)
        The muscles' two ends (x, z) [m].
    stance : bool
        Whether the frame is in stance (the legs' colours).
    l_ex : float
        Bone-extension length [m], for the legend.
    once : callable
        ``once(label)``: the label the first time it is asked for, None after (one legend entry each).
    """
    for leg in (0, 1):
        color, label = _STICK_LEGS[(leg, stance)]
        ax.plot(
            *np.stack([hip, knees[leg], toes[leg]]).T,
            "-o",
            color=color,
            ms=2.5,
            lw=1.2,
            alpha=0.8,
            label=once(label),
        )
    for base, tip in extensions:
        ax.plot(
            *np.stack([base, tip]).T,
            color="dimgrey",
            lw=2.2,
            alpha=0.8,
            label=once(f"bone extensions ({LABELS['L_ex']} = {l_ex:g} m)"),
        )
    for i in range(muscles.shape[0]):
        ax.plot(*muscles[i].T, color="tab:purple", lw=0.8, alpha=0.7, label=once("muscles 1-4"))
    ax.plot([hip[0], hip[0]], [hip[1], hip[1] + TORSO_DRAWN], color="grey", lw=2, alpha=0.6, label=once("torso"))


def fig9_stick(result, robot, frames: int = 14):
    """Fig. 9: stick diagram of the step with the bone extensions, the muscles, the COM path and the
    template hip path; the legend names the legs in each phase."""
    plt = _pyplot()
    from .. import jets
    from ..model import com_jet
    from ..muscle import attachment_points

    p = result.plan
    q_all = np.concatenate([p.stance.q, p.flight.q])
    t_all = np.concatenate([p.stance.t, p.flight.t])
    fig, ax = plt.subplots(figsize=(9.0, STICK_HEIGHT), constrained_layout=True)
    picks = np.unique(np.linspace(0, len(t_all) - 1, frames).astype(int))
    ends = attachment_points(robot, result.geometry, q_all[picks])  # (frames, 4 muscles, 2 ends, 2)
    # ends of the bone extensions: (base, tip) of K1->B, E->D, K2->P (see attachment_points' order)
    knee1, tip_b, tip_d, knee2, tip_p = ends[:, 1, 0], ends[:, 0, 1], ends[:, 1, 1], ends[:, 2, 1], ends[:, 3, 0]
    labelled = set()

    def once(label):
        if label in labelled:
            return None
        labelled.add(label)
        return label

    for n, k in enumerate(picks):
        hip = q_all[k, :2]
        stance = bool(t_all[k] <= p.stance.t[-1])
        extensions = ((knee1[n], tip_b[n]), (hip, tip_d[n]), (knee2[n], tip_p[n]))
        knees, toes = (knee1[n], knee2[n]), (ends[n, 0, 0], ends[n, 3, 1])
        _draw_stick_frame(ax, hip, knees, toes, extensions, ends[n], stance, result.geometry.l_ex, once)
    cx, cz = com_jet(robot.chain, jets.Jet(q_all[None]))  # all samples in one pass
    ax.plot(cx.value, cz.value, "k-", lw=1.5, label="multibody COM")
    ax.plot(p.stance.q[:, 0], p.stance.q[:, 1], "g--", lw=1.5, label="hip on the degree-4 template path")
    ax.axhline(0.0, color="saddlebrown", lw=1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    ax.set_title("Fig. 9  Stick diagram of the step with bone extensions and muscles", fontsize=10)
    xs = np.concatenate([ends[..., 0].ravel(), q_all[picks, 0], np.ravel(cx.value)])
    zs = np.concatenate([ends[..., 1].ravel(), q_all[picks, 1] + TORSO_DRAWN, np.ravel(cz.value), [0.0]])
    _fit_to_drawing(fig, ax, (xs.min(), xs.max()), (zs.min(), zs.max()))
    return fig


def _fit_to_drawing(fig, ax, x_range, z_range, pad: float = 0.04) -> None:
    """Limits of an equal-aspect axes around the drawing (``pad`` of the larger extent on each side),
    and a figure as wide as that drawing at :data:`STICK_HEIGHT` plus the legend: no empty margin."""
    (x0, x1), (z0, z1) = x_range, z_range
    margin = pad * max(x1 - x0, z1 - z0)
    ax.set_xlim(x0 - margin, x1 + margin)
    ax.set_ylim(z0 - margin, z1 + margin)
    drawn = STICK_HEIGHT - 1.0  # in: the axes' height (title and x label take the rest)
    width = drawn * (x1 - x0 + 2 * margin) / (z1 - z0 + 2 * margin)
    fig.set_size_inches(width + 0.8 + LEGEND_WIDTH, STICK_HEIGHT)  # 0.8 in: the z label and ticks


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
    """Each muscle's legend label: T_1..T_4 for the paper's numbered muscles, the names otherwise."""
    return tuple(x if isinstance(x, str) else f"$T_{x}$" for x in result.arrangement.muscle_labels)


def fig10_tensions(result):
    """Fig. 10: every muscle's tension over the step (stance solid, flight dashed); the paper's four
    muscles or an arrangement's."""
    st, fl = result.stance.forces.tension, result.flight.forces.tension
    colors = ("tab:blue", "tab:orange", "tab:green", "tab:red")
    if st.shape[1] > len(colors):
        colors = tuple(_pyplot().colormaps["tab20"](i % 20) for i in range(st.shape[1]))
    curves = [(label, colors[i], st[:, i], fl[:, i]) for i, label in enumerate(_muscle_labels(result))]
    return _step_figure(
        result,
        curves,
        r"muscle tension $T$ [N] ($T > 0$ pulls)",
        "Fig. 10  Muscle-end forces (stance solid, flight dashed)",
    )


def _muscle_title(result, muscle: int) -> str:
    """ "Muscle" and the arrangement's label ("Muscle 1" for the paper's first muscle)."""
    return f"Muscle {result.arrangement.muscle_labels[muscle]}"


def fig11_muscle1_forces(result, muscle: int = 0):
    """Fig. 11: muscle 1 (or the muscle of index ``muscle``) tension and contractile force."""
    st, fl, k = result.stance, result.flight, muscle
    sign = result.hill.force_sign  # both curves in the Hill convention's sign: F = s T beside F_h
    n = result.arrangement.muscle_labels[k]
    n = str(n) if not isinstance(n, str) else rf"\mathrm{{{n}}}".replace("_", r"\_")
    end = f"muscle end $T_{{{n}}}$" if sign > 0 else f"muscle end $F_{{{n}}} = -T_{{{n}}}$ (the paper's $F$)"
    curves = [
        (end, "tab:blue", sign * st.forces.tension[:, k], sign * fl.forces.tension[:, k]),
        (f"contractile element $F_{{h,{n}}}$", "tab:red", st.contractile.f_h[:, k], fl.contractile.f_h[:, k]),
    ]
    return _step_figure(
        result,
        curves,
        "force [N] ($> 0$: tension)" if sign > 0 else "force [N] ($> 0$: compression, the paper's sign)",
        f"Fig. 11  {_muscle_title(result, k)}: muscle-end and contractile forces (stance solid, flight dashed)",
    )


def fig12_muscle1_velocities(result, muscle: int = 0):
    """Fig. 12: muscle 1 (or the muscle of index ``muscle``) muscle-end and contractile-element velocities."""
    st, fl, k = result.stance, result.flight, muscle
    curves = [
        (r"muscle end $\dot x_m$", "tab:blue", st.forces.kinematics.dx_m[:, k], fl.forces.kinematics.dx_m[:, k]),
        (r"contractile element $\dot x_a$", "tab:red", st.contractile.dx_a[:, k], fl.contractile.dx_a[:, k]),
    ]
    return _step_figure(
        result,
        curves,
        "velocity [m/s] ($> 0$: lengthening)",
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
