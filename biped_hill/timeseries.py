"""One gait's time series as an xarray Dataset, and ``gait.nc`` on disk.

Dimensions: ``time`` (the stance samples, then the flight samples), ``muscle`` (the
arrangement's muscle names), ``joint`` (hip_1, knee_1, hip_2, knee_2) and ``axis`` (x, z).
``moment_arm`` is dx_m/dq, so that ``tau = -sum over muscles of moment_arm * tension`` at
every sample. ``power_joint``, ``power_muscle_end`` and ``power_contractile`` are the power each
actuator delivers to the body at each level (:mod:`biped_hill.costs`: tau qd, -T dx_m/dt,
-F_h dx_a/dt; positive when it does work), the integrands of every cost model.
``torso_pitch``, ``torso_pitch_rate``, ``torso_torque`` and ``h_com`` are the torso's series (held:
pitch zero, the torque the world exerts on it; free: its pitch, that torque zero to round-off);
with a free torso ``q`` holds the joint angles (hips relative to the torso).

The ``time`` coordinate (s) is the index: unique and increasing, so ``ds.sel(time=0.1,
method="nearest")``, slices and xarray's plots use it. Take-off appears twice, once per phase
(the tensions may jump there): the ``phase`` coordinate tells the two apart, ``t`` holds the
exact sample times, and in ``time`` the flight's take-off is the next float after the
stance's (one unit in the last place later), which keeps the index unique. The file holds
the inputs of ``biped-hill gait --json`` (each as an attribute of its own name, and all as
the JSON attribute ``inputs``), the template, the plan's sampling and the feasibility rules
(JSON attributes ``template``, ``sampling``, ``rules``, ``clearance``, ``x_b0``), so that
``xr.open_dataset("gait.nc")`` says which gait it holds.
"""

from __future__ import annotations

import numpy as np

from . import __version__
from .jsonio import dumps, to_jsonable

JOINTS = ("hip_1", "knee_1", "hip_2", "knee_2")


def _unique_times(t: np.ndarray) -> np.ndarray:
    """``t`` with each repeated instant (take-off) moved to the next float: a unique, increasing index."""
    time = np.array(t, dtype=float)
    for i in range(1, len(time)):
        if time[i] <= time[i - 1]:
            time[i] = np.nextafter(time[i - 1], np.inf)
    return time


def _description(result) -> dict:
    """The attributes that say which gait a Dataset holds: the inputs, the template, sampling and rules."""
    given = result.to_dict()["inputs"]
    tpl = result.plan.template
    template = {
        **to_jsonable(tpl.params),
        "mass": tpl.mass,
        "coefficients": tpl.coefficients,
        "t_stance": tpl.t_stance,
        "t_flight": tpl.t_flight,
        "step_length": tpl.step_length,
    }
    attrs = {k: v for k, v in to_jsonable(given).items() if v is not None}
    attrs["inputs"] = dumps(given)
    attrs["template"] = dumps(template)
    attrs["sampling"] = dumps(result.sampling)
    attrs["rules"] = dumps(result.rules)
    attrs["clearance"] = dumps(result.plan.params.clearance)
    attrs["x_b0"] = dumps(np.asarray(result.x_b0, dtype=float))
    return attrs


def gait_dataset(result):
    """The time series of a :class:`~biped_hill.gait.GaitResult` as an ``xarray.Dataset``.

    Every variable and coordinate has ``units`` and ``long_name``; the attributes hold the
    inputs, template, sampling and rules (module docstring). The ``muscle`` coordinate is the
    arrangement's columns: muscle_1..muscle_4 for the paper's muscles, the names otherwise.
    """
    import xarray as xr

    from .gait import GaitResult
    from .params import check_type

    check_type("result", result, GaitResult, optional=False)
    plan, dyn = result.plan, result.dynamics
    names = list(result.arrangement.columns)
    phases = [(plan.stance, dyn.stance, result.stance), (plan.flight, dyn.flight, result.flight)]
    cat = lambda f: np.concatenate([f(*p) for p in phases])  # noqa: E731
    n_s = len(plan.stance.t)
    grf = np.full((n_s + len(plan.flight.t), 2), np.nan)
    grf[:n_s] = dyn.grf
    t, m, j = ("time",), ("time", "muscle"), ("time", "joint")
    data = {
        "t": (t, cat(lambda tr, inv, pm: tr.t), {"units": "s", "long_name": "time from the start of the step"}),
        "hip": (
            ("time", "axis"),
            cat(lambda tr, inv, pm: tr.q[:, :2]),
            {"units": "m", "long_name": "hip position (x_E, z_E)"},
        ),
        "q": (
            j,
            cat(lambda tr, inv, pm: tr.q[:, 2:]),
            {"units": "rad", "long_name": "joint angles" + ("" if plan.pitch is None else " (hips relative to torso)")},
        ),
        "qd": (j, cat(lambda tr, inv, pm: tr.v[:, 2:]), {"units": "rad/s", "long_name": "joint angular velocities"}),
        "tau": (j, cat(lambda tr, inv, pm: inv.tau), {"units": "N m", "long_name": "joint torques"}),
        "tension": (
            m,
            cat(lambda tr, inv, pm: pm.forces.tension),
            {"units": "N", "long_name": "muscle tension T (> 0 pulls)"},
        ),
        "moment_arm": (
            ("time", "muscle", "joint"),
            cat(lambda tr, inv, pm: pm.forces.kinematics.moment_arm),
            {"units": "m/rad", "long_name": "dx_m/dq: tau = -sum_muscles moment_arm * tension"},
        ),
        "x_m": (m, cat(lambda tr, inv, pm: pm.forces.kinematics.x_m), {"units": "m", "long_name": "muscle length"}),
        "dx_m": (
            m,
            cat(lambda tr, inv, pm: pm.forces.kinematics.dx_m),
            {"units": "m/s", "long_name": "muscle lengthening velocity"},
        ),
        "f_h": (
            m,
            cat(lambda tr, inv, pm: pm.contractile.f_h),
            {"units": "N", "long_name": f"contractile force ({result.hill.convention} convention's sign)"},
        ),
        "x_a": (m, cat(lambda tr, inv, pm: pm.contractile.x_a), {"units": "m", "long_name": "parallel-group length"}),
        "dx_a": (
            m,
            cat(lambda tr, inv, pm: pm.contractile.dx_a),
            {"units": "m/s", "long_name": "parallel-group lengthening velocity"},
        ),
        "grf": (
            ("time", "axis"),
            grf,
            {"units": "N", "long_name": "ground reaction on the stance toe (NaN in flight)"},
        ),
        "x_b0": (("muscle",), np.asarray(result.x_b0, dtype=float), {"units": "m", "long_name": "tendon slack"}),
    }
    data.update(_powers(result))
    data.update(_torso_series(result))
    phase = ["stance"] * n_s + ["flight"] * len(plan.flight.t)
    t_values = data.pop("t")
    time_attrs = {"units": "s", "long_name": "time from the start of the step (flight's take-off: next float)"}
    return xr.Dataset(
        data,
        coords={
            "time": ("time", _unique_times(t_values[1]), time_attrs),
            "t": t_values,  # the exact times: take-off appears in both phases
            "phase": ("time", phase, {"units": "1", "long_name": "phase of the step (stance or flight)"}),
            "muscle": ("muscle", names, {"units": "1", "long_name": "muscle"}),
            "joint": ("joint", list(JOINTS), {"units": "1", "long_name": "joint (leg 1 in stance)"}),
            "axis": ("axis", ["x", "z"], {"units": "1", "long_name": "axis (x forward, z up)"}),
        },
        attrs={
            "title": "biped_hill gait time series",
            "biped_hill_version": __version__,
            "arrangement": result.arrangement.name,
            "sharing": result.sharing,
            "hill_convention": result.hill.convention,
            "anchor": plan.params.anchor,
            **_description(result),
        },
    )


def _torso_series(result) -> dict:
    """The torso's time series (stance then flight samples): its pitch and pitch rate (zero for the
    held torso), the torque the world exerts on it (zero to round-off for the free torso) and the
    body's angular momentum about its centre of mass (:mod:`biped_hill.torso`, :mod:`biped_hill.pitch`;
    these two only when the planned gait carries its TorsoLoad, as :func:`~biped_hill.gait.plan_gait` gives it)."""
    planned = result.planned
    plan, load = planned.plan, planned.torso
    n = len(plan.stance.t) + len(plan.flight.t)
    pitch = np.zeros(n) if plan.pitch is None else plan.pitch.pitch
    rate = np.zeros(n) if plan.pitch is None else plan.pitch.pitch_rate
    held = "held level (the paper's)" if plan.pitch is None else "free"
    t = ("time",)
    out = {
        "torso_pitch": (t, pitch, {"units": "rad", "long_name": f"torso pitch, + leaning back (torso {held})"}),
        "torso_pitch_rate": (t, rate, {"units": "rad/s", "long_name": "torso pitch rate"}),
    }
    if load is None:
        return out
    return {
        **out,
        "torso_torque": (
            t,
            np.concatenate([load.torque_stance, load.torque_flight]),
            {"units": "N m", "long_name": "torque the world exerts on the torso (+ counterclockwise, side view)"},
        ),
        "h_com": (
            t,
            np.concatenate([load.h_com_stance, load.h_com_flight]),
            {"units": "kg m^2/s", "long_name": "whole-body angular momentum about the centre of mass (+ ccw)"},
        ),
    }


POWER_NAMES = {
    "joint": ("joint", "power of each joint torque, tau qd"),
    "muscle_end": ("muscle", "power of each muscle at its ends, -T dx_m/dt"),
    "contractile": ("muscle", "power of each contractile element, -F_h dx_a/dt"),
}


def _powers(result) -> dict:
    """The power time series per actuator at the three levels, W (stance then flight samples)."""
    from .gait.scores import step_flows

    flows = step_flows(result.planned, (result.stance, result.flight))
    out = {}
    for level, (dim, what) in POWER_NAMES.items():
        note = (
            ""
            if level != "contractile" or result.hill.convention == "physical"
            else " (paper convention: no power meaning)"
        )
        out[f"power_{level}"] = (
            ("time", dim),
            np.concatenate([f.power for f in flows[level]]),
            {"units": "W", "long_name": f"{what}, positive when the actuator does work on the body{note}"},
        )
    return out
