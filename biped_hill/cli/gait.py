"""``biped-hill gait``: plan, solve and score one gait, printed as a table or one JSON object."""

from __future__ import annotations

from .. import __version__
from ..jsonio import dumps
from ..paper import PAPER
from .options import _add_arrangement_options, _add_gait_options, _add_tendon_option
from .output import _gait_work

# the subcommand as ``biped-hill --help`` lists it
NAME = "gait"
HELP = "plan, solve and score one gait"
DESCRIPTION = "Plan, solve and score one gait."


def _physical_note(result) -> str:
    """The clearance and strict rules in the summary's first line (nothing at the defaults)."""
    parts = [] if result.gait.clearance is None else [f"clearance {result.gait.clearance:g} m"]
    if result.rules.strict:
        parts.append(f"strict rules (mu {result.rules.mu:g}, max tendon strain {result.rules.max_strain:g})")
    return "".join(f"; {p}" for p in parts)


def _timing_rows(timing) -> list[tuple[str, str, float | None]]:
    """The rows of a :class:`~biped_hill.speed.GaitTiming` in the summary table (none without one)."""
    if timing is None:
        return []
    return [
        ("average speed  [m/s]", f"{timing.speed:.4f}", None),
        ("Froude number v^2/(g l)", f"{timing.froude:.4f}", None),
        ("duty factor / step frequency  [Hz]", f"{timing.duty_factor:.4f} / {timing.step_frequency:.4f}", None),
    ]


def _summary_rows(result, timing=None) -> list[tuple[str, str, float | None]]:
    """(quantity, this package's value, the paper's or None) of the summary table; with ``timing``
    (:func:`gait_timing_of`) also the speed, Froude number, duty factor and step frequency."""
    s = result.summary
    return [
        ("PMB template COT", f"{s.cot_pmb:.4f}", PAPER["cot_pmb"]),
        ("COT_F (muscle ends)", f"{s.cot_f:.4f}", PAPER["cot_f"]),
        ("COT_joint (joint torques)", f"{s.cot_joint:.4f}", None),
        ("COT_Fh (contractile elements)", f"{s.cot_fh:.4f}", PAPER["cot_fh"]),
        ("F_max = max |T|  [N]", f"{s.f_max:.1f}", None),
        ("peak tension muscle 1  [N]", f"{s.peak_tension[0]:.1f}", PAPER["peak_t1"]),
        ("peak F_h muscle 1  [N]", f"{s.peak_fh[0]:.1f}", PAPER["peak_fh1"] * result.hill.force_sign),
        ("peak tensions 1-4  [N]", " ".join(f"{x:.0f}" for x in s.peak_tension), None),
        ("peak F_h 1-4  [N]", " ".join(f"{x:.0f}" for x in s.peak_fh), None),
        ("stance / flight time  [s]", f"{s.t_stance:.6f} / {s.t_flight:.6f}", None),
        ("step length  [m]", f"{s.step_length:.6f}", None),
        *_timing_rows(timing),
        ("min swing-toe height  [m]", f"{s.min_swing_toe_height:.4f} at t = {s.min_swing_toe_height_time:.4f} s", None),
        *(
            [("min stance swing-toe height  [m]", f"{s.min_stance_swing_toe_height:.4f}", None)]
            if result.gait.clearance is not None  # the clearance bound (not shown at the defaults)
            else []
        ),
        ("min stance GRF_z  [N]", f"{s.min_grf_z:.2f}", None),
        ("max friction ratio |GRF_x|/GRF_z", f"{s.max_friction_ratio:.4f}", None),
        ("take-off GRF (x, z)  [N]", "({:.2f}, {:.2f})".format(*s.takeoff_grf), None),
        ("touch-down hip error (dx, dz)  [m]", "({:.5f}, {:.5f})".format(*s.touchdown_hip_error), None),
        ("touch-down impulse (x, z)  [N s]", "({:.3f}, {:.3f})".format(*s.touchdown_impulse), None),
        ("impact energy loss  [J]", f"{s.impact_energy_loss:.3f}", None),
    ]


def gait_timing_of(robot, result):
    """The :class:`~biped_hill.speed.GaitTiming` of a gait's step (its template's, the robot's leg length)."""
    from ..speed import gait_timing, leg_length

    return gait_timing(result.planned.plan.template, leg_length(robot))


def compare_judgement(result, record) -> dict | None:
    """The verdict ``biped-hill compare`` gave the gait of its record ``record`` (a file's JSON
    object; None: the file is no compare record, and so None): the verdict of the record's
    actuation (:func:`biped_hill.compare.judged`, the one function compare judges with) with its
    reasons, the actuation's name and label, the rules that judge it, and beside it the verdict
    by every rule (``every_rule``), the one a gait-inputs file gets."""
    if record is None:
        return None
    from ..compare.actuations import actuation, judged
    from ..gait import gait_reasons

    act = actuation(record["actuation"])
    v = judged(result.verdict, act)
    return {
        "actuation": act.name,
        "label": act.label,
        "rules": act.judged_by,
        "feasible": bool(v.feasible),
        "infeasible_reasons": list(gait_reasons(v, result.arrangement)),
        "every_rule": {
            "feasible": bool(result.summary.feasible),
            "infeasible_reasons": list(result.summary.infeasible_reasons),
        },
    }


def judgement_phrase(judgement: dict) -> str:
    """``compare's verdict for actuation NAME (LABEL): RULES``, and the verdict by every rule where it differs."""
    every = judgement["every_rule"]
    other = ""
    if every["feasible"] != judgement["feasible"]:
        n = len(every["infeasible_reasons"])
        other = "; by every rule: " + ("yes" if every["feasible"] else f"NO ({n} reason{'' if n == 1 else 's'})")
    name, label, rules = judgement["actuation"], judgement["label"], judgement["rules"]
    return f"compare's verdict for actuation {name} ({label}): {rules}{other}"


def _verdict_lines(result, judgement: dict | None) -> list[str]:
    """``feasible: yes`` or ``feasible: NO`` and the reasons: the gait's verdict, or compare's
    (``judgement``, :func:`compare_judgement`) named as such."""
    if judgement is None:
        feasible, reasons, note = result.summary.feasible, result.summary.infeasible_reasons, ""
    else:
        feasible, reasons = judgement["feasible"], judgement["infeasible_reasons"]
        note = f" ({judgement_phrase(judgement)})"
    if feasible:
        return [f"feasible: yes{note}"]
    return [f"feasible: NO{note}", *(f"  - {r}" for r in reasons)]


def format_summary(result, timing=None, judgement=None) -> str:
    """A readable summary of a :class:`~biped_hill.gait.GaitResult` with the paper's numbers beside ours
    (and, with ``timing``, the step's speed and Froude number); with ``judgement``
    (:func:`compare_judgement`) the verdict is compare's, named as such."""
    inp = dict(result.to_dict()["inputs"])
    for name in ("k1", "k2", "c1", "x_a0"):  # per-muscle values (a tendon rule's k2) shown as a range
        if isinstance(inp[name], list):
            lo, hi = min(inp[name]), max(inp[name])
            inp[name] = f"{lo:g}" if lo == hi else f"{lo:g}..{hi:g}"
        else:
            inp[name] = f"{inp[name]:g}"
    rows = _summary_rows(result, timing)
    width = max(len(r[0]) for r in rows)
    lines = [
        "biped-hill gait (anchor {anchor}): theta_knee {theta_knee_deg:g} deg, L_ex {l_ex:g} m, "
        "theta_ex_knee {theta_ex_knee_deg:g} deg, theta_ex_hip {theta_ex_hip_deg:g} deg; "
        "k1 {k1} N/m, k2 {k2} N/m, c1 {c1} N s/m, x_a0 {x_a0} m, Hill convention {convention}; "
        "{samples} samples per phase".format(anchor=result.gait.anchor, **inp)
        + _physical_note(result),
        "",
        f"{'quantity':<{width}}  {'this package':>22}  paper",
    ]
    for name, ours, paper in rows:
        lines.append(f"{name:<{width}}  {ours:>22}  {'' if paper is None else f'{paper:g}'}")
    lines.append("")
    lines.extend(_verdict_lines(result, judgement))
    return "\n".join(lines)


def arrangement_heading(result) -> str:
    """``arrangement NAME (m muscles), sharing RULE``: the muscles of a GaitResult, in one phrase."""
    return f"arrangement {result.arrangement.name} ({len(result.arrangement)} muscles), sharing {result.sharing}"


def format_muscles(result) -> str:
    """A readable per-muscle table of a :class:`~biped_hill.gait.GaitResult`."""
    s = result.summary
    lines = [
        f"{arrangement_heading(result)}",
        f"{'muscle':<20} {'kind':<13} {'peak T [N]':>11} {'peak F_h [N]':>13} {'peak strain':>12} {'F_h < 0':>8}",
    ]
    for i, name in enumerate(result.arrangement.names):
        kind = "tension-only" if result.arrangement.tension_only[i] else "push-pull"
        lines.append(
            f"{name:<20} {kind:<13} {s.peak_tension[i]:>11.0f} {s.peak_fh[i]:>13.0f} {s.peak_strain[i]:>12.3f} "
            f"{100 * s.fh_push_fraction[i]:>7.0f}%"
        )
    return "\n".join(lines)


def format_gait(result, timing=None, judgement=None) -> str:
    """The text output of ``biped-hill gait``: the summary table, then the per-muscle table (the
    verdict compare's with ``judgement``: :func:`compare_judgement`)."""
    summary = format_summary(result, timing, judgement)
    head, sep, verdict = summary.rpartition("\n\nfeasible")
    return f"{head}\n\n{format_muscles(result)}{sep}{verdict}"


def _scored_gait(robot, args, inputs: dict):
    """The gait of the options (``inputs`` from :func:`_gait_inputs`): the arrangement (default the
    paper's four muscles) with its sharing rule (default the arrangement's own)."""
    from ..gait import run_gait
    from ..paper import PAPER_ARRANGEMENT

    arrangement = getattr(args, "arrangement", None) or PAPER_ARRANGEMENT
    sharing = getattr(args, "sharing", None)
    tendon = getattr(args, "tendon", "table1")
    if tendon == "table1":
        return run_gait(robot=robot, arrangement=arrangement, sharing=sharing, **inputs)
    from ..actuation import with_tendon_rule
    from ..gait import muscle_layer, plan_gait

    planned = plan_gait(inputs["gait"], inputs["sampling"], robot=robot)
    hill = with_tendon_rule(
        tendon,
        robot=robot,
        planned=planned,
        geometry=inputs["geometry"],
        hill=inputs["hill"],
        arrangement_name=arrangement,
    )
    return muscle_layer(
        robot=robot,
        planned=planned,
        geometry=inputs["geometry"],
        hill=hill,
        sampling=inputs["sampling"],
        rules=inputs["rules"],
        arrangement=arrangement,
        sharing=sharing,
    )


# the trajectory exports: option, files key, writer in biped_hill.export, file endings
EXPORTS = (
    ("sto", "sto", "write_storage", (".sto",)),
    ("mot", "mot", "write_storage", (".mot",)),
    ("csv", "csv", "write_csv", (".csv",)),
)


def _check_outputs(args):
    """Check --out (its gait.nc is replaced only with --force) and the export files; the folder or None."""
    from ..errors import BipedHillError
    from ..export import csv_sidecar
    from ..files import check_output_dir, check_output_file, resolve_target

    for option, _, _, suffixes in EXPORTS:
        if getattr(args, option, None):
            target = check_output_file(getattr(args, option), f"--{option}", suffixes)
            if option == "csv":
                resolve_target(csv_sidecar(target), "--csv")  # its units file beside it
    if not args.out:
        return None
    out = check_output_dir(args.out, "--out")
    target = resolve_target(out / "gait.nc", "--out")
    if target.exists() and not args.force:
        raise BipedHillError(f"{out / 'gait.nc'}: exists; pass --force to replace it (or choose another --out)")
    return out


def _write_exports(args, result, obj: dict) -> str:
    """The --sto, --mot and --csv files (biped_hill.export); their paths added to ``obj["files"]``."""
    from .. import export

    text = ""
    for option, key, writer, _ in EXPORTS:
        if getattr(args, option, None):
            path = getattr(export, writer)(result, getattr(args, option))
            obj.setdefault("files", {})[key] = str(path)
            if option == "csv":
                obj["files"]["csv_metadata"] = str(export.csv_sidecar(path))
            text += f"\ntrajectory written to {path}"
    return ("\n" + text) if text else ""


def body_dict(robot, result) -> dict:
    """The body's keys of the gait's JSON (issue 25): ``torso``, what the held torso needs
    (TorsoLoad.to_dict; zero to round-off for a free torso), ``posture``, the stance knee's flexion
    (Posture.to_dict), ``torso_mode`` (held or free) and, for a free torso, ``pitch`` (PitchPlan.to_dict)."""
    from ..posture import posture
    from ..torso import torso_load

    planned = result.planned  # the plan and its inverse dynamics
    plan = planned.plan
    load = planned.torso or torso_load(robot, plan, planned.dynamics)
    body = {
        "torso": load.to_dict(),
        "posture": {**posture(plan).to_dict(), "leg_reference": plan.params.leg_reference},
        "torso_mode": plan.params.torso,
    }
    if plan.pitch is not None:  # the free torso's pitch (PitchPlan.to_dict)
        body["pitch"] = plan.pitch.to_dict()
    return body


def speed_keys(args, timing) -> dict:
    """The gait JSON's speed keys (issue 26): ``timing`` (GaitTiming.to_dict: speed, Froude number,
    duty factor, step frequency, stance, flight and step time, step and leg length) and, when
    --speed was given, ``asked_speed`` (m/s)."""
    out = {"timing": timing.to_dict()}
    if getattr(args, "speed", None) is not None:
        out["asked_speed"] = float(args.speed)
    return out


def speed_attrs(args, timing) -> dict:
    """gait.nc's speed attributes: ``speed`` and ``froude`` (numbers), ``timing`` (JSON: a NetCDF
    attribute cannot hold an object) and, when --speed was given, ``asked_speed`` (a number, m/s;
    absent without --speed)."""
    keys = speed_keys(args, timing)
    attrs = {"speed": timing.speed, "froude": timing.froude, "timing": dumps(keys["timing"])}
    if "asked_speed" in keys:
        attrs["asked_speed"] = keys["asked_speed"]
    return attrs


def _cmd_gait(args) -> int:
    from ..model import load_robot

    inputs = _gait_work(args)  # bad parameters (or too many samples) are refused before anything is created or computed
    out = _check_outputs(args)  # before the work: the folders and files can be written
    robot = load_robot(args.urdf)
    result = _scored_gait(robot, args, inputs)
    timing = gait_timing_of(robot, result)
    judgement = compare_judgement(result, getattr(args, "compare_record", None))  # a compare record's verdict
    text = format_gait(result, timing, judgement)
    obj = {**result.to_dict(), **body_dict(robot, result), **speed_keys(args, timing), "version": __version__}
    if judgement is not None:  # the verdict compare gave, named: ``judged`` (the one by every rule in it)
        obj["feasible"], obj["infeasible_reasons"] = judgement["feasible"], judgement["infeasible_reasons"]
        obj["judged"] = judgement
    if out is not None:
        from ..sweep import write_netcdf
        from ..timeseries import gait_dataset

        out.mkdir(parents=True, exist_ok=True)
        ds = gait_dataset(result)
        ds.attrs.update(speed_attrs(args, timing))
        path = write_netcdf(ds, out / "gait.nc")
        obj["files"] = {"gait_nc": str(path)}
        text += f"\n\ntime series written to {path}"
    text += _write_exports(args, result, obj)
    print(dumps(obj) if args.json else text)
    return 0


def add_options(p) -> None:
    """The options of ``biped-hill gait``."""
    _add_gait_options(p)
    _add_arrangement_options(p)
    _add_tendon_option(p)
    p.add_argument("--out", metavar="DIR", help="also write the time series as DIR/gait.nc")
    p.add_argument("--force", action="store_true", help="replace an existing DIR/gait.nc")
    e = p.add_argument_group("trajectory exports")
    e.add_argument("--sto", metavar="FILE", help="write the trajectory as an OpenSim storage file (.sto)")
    e.add_argument("--mot", metavar="FILE", help="write the trajectory as an OpenSim motion file (.mot)")
    e.add_argument(
        "--csv", metavar="FILE", help="write the trajectory as a CSV, one row per sample (units in FILE's .json)"
    )
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.set_defaults(func=_cmd_gait)
