"""``biped-hill verify``: one step simulated open loop with the planned muscle inputs, against the plan."""

from __future__ import annotations

from .. import __version__
from ..jsonio import dumps
from .gait import _scored_gait, _verdict_lines, arrangement_heading, compare_judgement
from .options import _add_arrangement_options, _add_gait_options, _add_tendon_option
from .output import _add_figure_options, _check_plot, _gait_work, _save_figure

# the subcommand as ``biped-hill --help`` lists it
NAME = "verify"
HELP = "check the plan by forward dynamics driven by the planned muscle inputs"
DESCRIPTION = "Simulate one step open loop with the planned muscle inputs and compare it with the plan."


def _num(x, fmt, unit) -> str:
    return "never" if x is None else f"{format(x, fmt)} {unit}"


def _level_lines(name, lv, planned_touchdown_time) -> list[str]:
    """The text of one level of a :class:`~biped_hill.verify.Verification`."""
    lines = [
        "",
        f"level {name}: {'PASS' if lv.passed else 'FAIL'} (tracks the plan until contact: "
        f"{'yes' if lv.passed else 'no'})",
        f"  max joint-angle error, stance / flight  {lv.max_angle_error_stance:.3e} / "
        f"{lv.max_angle_error_flight:.3e} rad",
        f"  max hip-position error                  {lv.max_hip_error:.3e} m",
        f"  touch-down time, sim / plan             {_num(lv.touchdown_time, '.5f', 's')} / "
        f"{_num(planned_touchdown_time, '.5f', 's')}",
        f"  touch-down time error (sim - plan)      {_num(lv.touchdown_time_error, '.5f', 's')}",
        "  touch-down foothold error (dx, dz)      "
        + ("none" if lv.touchdown_toe_error is None else "({:.5f}, {:.5f}) m".format(*lv.touchdown_toe_error)),
        "  touch-down hip error (dx, dz)           "
        + ("none" if lv.touchdown_hip_error is None else "({:.5f}, {:.5f}) m".format(*lv.touchdown_hip_error)),
        f"  first zero of stance GRF_z              {_num(lv.first_grf_zero_time, '.5f', 's')}"
        f"  (min {lv.min_grf_z:.2f} N)",
        f"  kinetic energy lost at touch-down       {_num(lv.impact_energy_loss, '.3f', 'J')}",
        f"  integrator evaluations                  {lv.evaluations}",
        f"  lands on the plan (1 ms, 5 mm)          {'yes' if lv.lands_on_plan else 'no'}",
    ]
    if lv.early_touchdown_reason is not None:
        lines.append(f"  early touch-down: {lv.early_touchdown_reason}")
    if name == "contractile":
        lines.append("  contractile impulse at take-off [N s]   " + " ".join(f"{x:.4g}" for x in lv.takeoff_fh_impulse))
    return lines


def format_verification(verification, result=None, judgement=None) -> str:
    """A readable report of a :class:`~biped_hill.verify.Verification`; ``result`` (the gait verified)
    names its muscle arrangement, and ``judgement`` (:func:`~biped_hill.cli.gait.compare_judgement`,
    with ``result``) adds the verdict compare gave the gait of its record."""
    target = verification.settings.target
    heading = f"biped-hill verify: open-loop forward dynamics against the plan (target {target:g} rad)"
    if result is not None:
        heading += f"; {arrangement_heading(result)}"
    lines = [heading]
    if judgement is not None and result is not None:
        lines += ["", *_verdict_lines(result, judgement)]
    for name, lv in verification.levels.items():
        lines += _level_lines(name, lv, verification.planned_touchdown_time)
    return "\n".join(lines + _steps_lines(verification))


def _steps_lines(verification) -> list[str]:
    """The text of ``--steps``: does the gait repeat, and its return map's multipliers."""
    run, rmap = verification.steps, verification.return_map
    if run is None:
        return []
    lines = [
        "",
        f"{run.requested} open-loop steps (muscle-end level, legs swapped at each touch-down): "
        f"{'repeats' if run.repeats else 'does not repeat'} ({run.steps_on_plan} on the plan, "
        f"{len(run.steps)} simulated)",
        "  touch-down time errors [ms]  " + " ".join(f"{1e3 * x:.3g}" for x in run.time_errors()),
        "  foothold errors [mm]         " + " ".join(f"{1e3 * x:.3g}" for x in run.foothold_errors()),
    ]
    if rmap is not None:
        lines.append(f"return map: {rmap.verdict}")
        lines.append("  |Floquet multipliers|        " + " ".join(f"{abs(m):.4g}" for m in rmap.multipliers))
    return lines


def verify_json(verification, result=None, judgement=None) -> dict:
    """The JSON object of ``biped-hill verify --json``: the verification's, with the arrangement,
    sharing rule and muscle names of the gait verified, the verdict compare gave the gait of its
    record (``judged``: ``judgement``, :func:`~biped_hill.cli.gait.compare_judgement`, when given),
    and the package version."""
    out = verification.to_dict()
    if result is not None:
        out["arrangement"] = result.arrangement.name
        out["sharing"] = result.sharing
        out["muscles"] = list(result.arrangement.names)
    if judgement is not None:
        out["judged"] = judgement
    out["version"] = __version__
    return out


def _cmd_verify(args) -> int:
    from ..model import load_robot
    from ..verify import LEVELS, VerifySettings, verify_gait
    from ..verify.settings import SolverError

    settings = VerifySettings(rtol=args.rtol, atol=args.atol, method=args.method)
    _check_plot(args.plot, "--plot", args.fig_format)
    inputs = _gait_work(args)
    robot = load_robot(args.urdf)
    result = _scored_gait(robot, args, inputs)
    levels = LEVELS if args.level == "both" else (args.level,)
    record, note = getattr(args, "compare_record", None), None
    explicit = "level" in getattr(args, "given", ())  # an explicit --level is kept
    if record is not None and not explicit:
        levels, note = _compare_levels(record, args.params)
    try:
        verification = verify_gait(robot=robot, result=result, levels=levels, settings=settings, steps=args.steps)
    except SolverError as exc:
        if record is None or not explicit:
            raise
        from ..compare.run import verified_level

        level = verified_level(record)
        raise SolverError(f"{exc} (compare verified this record at the {level} level: omit --level for that)") from None
    if args.plot:
        from ..figures import plot_verification

        _save_figure(plot_verification(result, verification), args.plot, args.dpi)
    judgement = compare_judgement(result, getattr(args, "compare_record", None))  # a compare record's verdict
    if args.json:
        obj = verify_json(verification, result, judgement)
        if args.speed is not None:
            obj["asked_speed"] = float(args.speed)
        print(dumps(obj))
    else:
        print(format_verification(verification, result, judgement))
        if note:
            print(f"\n{note}")
        if args.plot:
            print(f"\nplot written to {args.plot}")
    return 0


def _compare_levels(record: dict, path) -> tuple[tuple, str]:
    """The levels ``verify --params`` checks a compare record at without --level, and the note that
    says so: the level compare verified it at (the record's ``verification``; compare verifies every
    optimum it finds at the muscle-end level only, and that is the level of a record it did not
    verify). The contractile level of compare's optima, whose stiff tendons (k2 up to 1e9 N/m) keep
    the strict tendon-strain rule, exhausts DOP853's budget of evaluations."""
    from ..compare.run import verified_level
    from ..errors import ParameterError
    from ..verify import LEVELS

    level = verified_level(record)
    if level not in LEVELS:
        raise ParameterError("params", str(path), f"records the verification level {level!r}, not one of {LEVELS}")
    done = "verified this record" if record.get("verification") else "verifies its optima"
    return (level,), (
        f"verified at the {level} level, as compare {done} (the default for a compare record; --level "
        "contractile or both for the Hill state, where a stiff tendon needs --method Radau)"
    )


# VerifySettings' defaults, typed here because biped_hill.verify imports scipy.integrate (0.7 s) that
# every other command would pay for at parser build; tests/test_cli.py checks they are the same
SETTINGS_DEFAULTS = {"rtol": 1e-10, "atol": 1e-11, "method": "DOP853"}


def add_options(p) -> None:
    """The options of ``biped-hill verify``."""
    _add_gait_options(p, free_torso=False)
    _add_arrangement_options(p)
    _add_tendon_option(p)
    p.add_argument(
        "--level",
        choices=["muscle-end", "contractile", "both"],
        default="both",
        help="drive the simulation by the planned muscle-end tensions, the contractile forces, or both "
        "(default both; for --params of a compare record, the level compare verified: muscle-end)",
    )
    p.add_argument("--rtol", type=float, default=SETTINGS_DEFAULTS["rtol"], help="integrator relative tolerance")
    p.add_argument("--atol", type=float, default=SETTINGS_DEFAULTS["atol"], help="integrator absolute tolerance")
    p.add_argument("--method", default=SETTINGS_DEFAULTS["method"], help="scipy solve_ivp method")
    p.add_argument(
        "--steps",
        type=int,
        default=None,
        metavar="N",
        help="also simulate N open-loop steps (muscle-end level, legs swapped at each touch-down) and the "
        "step-to-step return map's Floquet multipliers",
    )
    p.add_argument("--plot", metavar="FILE", help="write planned against simulated joint angles (a figure file)")
    _add_figure_options(p, 110, "--plot (default: its file name's ending; given: the name must end in it)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_verify)
