"""The ``biped-hill`` command: argument parsing, printing, JSON and exit codes (no physics).

Exit status: 0 on success, 2 on a bad parameter or model (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import re
import signal
import sys
from pathlib import Path

import numpy as np

from . import __version__
from .errors import BipedHillError
from .jsonio import dumps, to_jsonable
from .paper import PAPER


class _Formatter(argparse.ArgumentDefaultsHelpFormatter):
    """Defaults from the parser itself, shown unless there is none (None) or it is a flag (False)."""

    def _get_help_string(self, action):
        if action.default is None or action.default is False:
            return action.help
        return super()._get_help_string(action)


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line and exits 2.

    Arguments such as ``-inf``, ``-nan`` and ``-1e-3`` are values, not options (argparse's
    default only knows ``-1`` and ``-.5``), so ``--theta-knee -1e-3`` reaches the range check.
    """

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(
            r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE
        )

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _common_options() -> argparse.ArgumentParser:
    """Options of every command."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument(
        "-q", "--quiet", action="store_true", help="print only the results and errors (no progress bars or messages)"
    )
    return p


def _configure_logging(quiet: bool) -> None:
    """Messages of the library (the ``biped_hill`` loggers) to stdout, plain, unless --quiet."""
    import logging

    log = logging.getLogger("biped_hill")
    for h in [h for h in log.handlers if getattr(h, "_biped_hill_cli", False)]:
        log.removeHandler(h)
    handler = logging.StreamHandler(sys.stdout)
    handler.setFormatter(logging.Formatter("%(message)s"))
    handler._biped_hill_cli = True
    log.addHandler(handler)
    log.setLevel(logging.WARNING if quiet else logging.INFO)
    log.propagate = False


def _progress(args):
    """Progress bars: never with --quiet, else only when stderr is a terminal."""
    return False if args.quiet else None


def _add_convention_option(group) -> None:
    from .params import HILL_CONVENTIONS

    group.add_argument(
        "--hill-convention",
        choices=list(HILL_CONVENTIONS),
        default="physical",
        help="the force fed to the Hill equations: the tension T (physical) or the paper's F = -T, its eqs. "
        "(7)-(9) as printed (paper)",
    )


def _add_arrangement_options(p) -> None:
    a = p.add_argument_group("muscle arrangement")
    a.add_argument(
        "--arrangement",
        choices=["single", "antagonist", "biarticular"],
        default="single",
        help="the paper's four push-pull muscles (single), a tension-only extensor and flexor per joint "
        "(antagonist), or those plus two bi-articular muscles per leg (biarticular)",
    )
    a.add_argument(
        "--sharing",
        choices=["min-tension2", "min-work"],
        default=None,
        help="how torques are shared among the muscles: min sum T^2 (min-tension2, used when not given) or min "
        "muscle-end work (min-work); the single arrangement has one solution",
    )


def _add_gait_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("gait (the paper's units; defaults are its optimum)")
    g.add_argument("--theta-knee", type=float, default=84.0, metavar="DEG", help="swing-knee flexion in stance")
    g.add_argument("--l-ex", type=float, default=0.15, metavar="M", help="bone extension length")
    g.add_argument("--theta-ex-knee", type=float, default=175.0, metavar="DEG", help="knee extension angle")
    g.add_argument("--theta-ex-hip", type=float, default=155.0, metavar="DEG", help="hip extension angle")
    h = p.add_argument_group("Hill muscle (SI units; defaults are the paper's Table 1)")
    h.add_argument("--k1", type=float, default=1.0e3, metavar="N/M", help="parallel stiffness")
    h.add_argument("--k2", type=float, default=3.0e4, metavar="N/M", help="series (tendon) stiffness")
    h.add_argument("--c1", type=float, default=10.0, metavar="NS/M", help="parallel damping")
    h.add_argument("--xa0", type=float, default=0.25, metavar="M", help="parallel-spring free length")
    _add_convention_option(h)
    g.add_argument(
        "--anchor",
        choices=["hip", "com"],
        default=None,  # "hip"; None tells --physical that no anchor was asked for
        help="what follows the template in stance: the hip (the paper; default: hip) or the multibody COM",
    )
    _add_physical_options(p)
    s = p.add_argument_group("numerics and model")
    s.add_argument("--samples", type=int, default=400, help="samples per phase")
    _add_pmb_samples(s)
    s.add_argument("--urdf", default=None, help="robot model (default: the shipped biped5.urdf)")


def _pmb_samples(text: str):
    """--pmb-samples: a number, or 'samples' for the same as --samples (None in Sampling)."""
    if text == "samples":
        return None
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected an integer or 'samples'") from None


def _add_pmb_samples(group) -> None:
    from .params import PMB_SAMPLES

    group.add_argument(
        "--pmb-samples",
        type=_pmb_samples,
        default=PMB_SAMPLES,
        metavar="N|samples",
        help="samples of the template stance for COT_PMB; 'samples': the same as --samples "
        "(the default does not follow --samples, so the default COT_PMB stays as it was)",
    )


def _add_physical_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("physically consistent gaits (defaults: the paper's plan and rules)")
    g.add_argument(
        "--clearance",
        type=float,
        default=None,
        metavar="M",
        help="swing-toe clearance: the swing knee flexes beyond theta-knee where needed (none: the mirrored leg)",
    )
    g.add_argument(
        "--strict",
        action="store_true",
        help="also reject ground penetration, a pulling touch-down, friction above --mu, strain above --max-strain",
    )
    g.add_argument("--mu", type=float, default=1.0, help="friction coefficient of the strict rules")
    g.add_argument("--max-strain", type=float, default=0.10, help="largest tendon strain of the strict rules")
    g.add_argument(
        "--physical",
        action="store_true",
        help="preset: --anchor com --clearance 0.02 --strict (a given --clearance is kept)",
    )


def _physical_inputs(args):
    """(anchor, clearance, FeasibilityRules) from the options, with the --physical preset applied."""
    from .params import PHYSICAL, FeasibilityRules, check_range

    anchor, clearance, strict = args.anchor or "hip", args.clearance, args.strict
    if args.physical and args.anchor == "hip":
        raise BipedHillError("--physical plans with the COM anchor: it cannot be combined with --anchor hip")
    if args.physical:
        anchor, strict = PHYSICAL["anchor"], PHYSICAL["strict"]
        clearance = PHYSICAL["clearance"] if clearance is None else clearance
    if clearance is not None:
        clearance = check_range("clearance", clearance, 0.0, 1.0, lo_open=False, unit="m")
    return anchor, clearance, FeasibilityRules(strict=strict, mu=args.mu, max_strain=args.max_strain)


def _gait_inputs(args):
    """Validated parameter objects from the gait options."""
    from .params import GaitParams, Geometry, HillParams, Sampling

    anchor, clearance, rules = _physical_inputs(args)
    return dict(
        gait=GaitParams.from_degrees(args.theta_knee, anchor=anchor, clearance=clearance),
        geometry=Geometry.from_degrees(args.l_ex, args.theta_ex_knee, args.theta_ex_hip),
        hill=HillParams(k1=args.k1, k2=args.k2, c1=args.c1, x_a0=args.xa0, convention=args.hill_convention),
        sampling=Sampling(samples=args.samples, pmb_samples=args.pmb_samples),
        rules=rules,
    )


def summary_dict(result) -> dict:
    """The JSON object of ``biped-hill gait --json``."""
    out = dataclasses.asdict(result.summary)
    out["anchor"] = result.gait.anchor
    out["clearance"] = result.gait.clearance
    out["rules"] = dataclasses.asdict(result.rules)
    out["inputs"] = {
        "theta_knee_deg": math.degrees(result.gait.theta_knee),
        "l_ex": result.geometry.l_ex,
        "theta_ex_knee_deg": math.degrees(result.geometry.theta_ex_knee),
        "theta_ex_hip_deg": math.degrees(result.geometry.theta_ex_hip),
        **{k: v for k, v in dataclasses.asdict(result.hill).items() if k != "x_b0"},
        "samples": result.sampling.samples,
        "pmb_samples": result.sampling.pmb_count,
    }
    out["x_b0"] = [float(x) for x in result.x_b0]  # the series-element offsets used (given or from T(0))
    out["version"] = __version__
    return to_jsonable(out)


def _physical_note(result) -> str:
    """The clearance and strict rules in the summary's first line (nothing at the defaults)."""
    parts = [] if result.gait.clearance is None else [f"clearance {result.gait.clearance:g} m"]
    if result.rules.strict:
        parts.append(f"strict rules (mu {result.rules.mu:g}, max tendon strain {result.rules.max_strain:g})")
    return "".join(f"; {p}" for p in parts)


def format_summary(result) -> str:
    """A readable summary with the paper's numbers beside ours."""
    s = result.summary
    inp = summary_dict(result)["inputs"]
    rows = [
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
    width = max(len(r[0]) for r in rows)
    lines = [
        "biped-hill gait (anchor {anchor}): theta_knee {theta_knee_deg:g} deg, L_ex {l_ex:g} m, "
        "theta_ex_knee {theta_ex_knee_deg:g} deg, theta_ex_hip {theta_ex_hip_deg:g} deg; "
        "k1 {k1:g} N/m, k2 {k2:g} N/m, c1 {c1:g} N s/m, x_a0 {x_a0:g} m, Hill convention {convention}; "
        "{samples} samples per phase".format(anchor=result.gait.anchor, **inp)
        + _physical_note(result),
        "",
        f"{'quantity':<{width}}  {'this package':>22}  paper",
    ]
    for name, ours, paper in rows:
        lines.append(f"{name:<{width}}  {ours:>22}  {'' if paper is None else f'{paper:g}'}")
    lines.append("")
    if s.feasible:
        lines.append("feasible: yes")
    else:
        lines.append("feasible: NO")
        lines.extend(f"  - {r}" for r in s.infeasible_reasons)
    return "\n".join(lines)


def arrangement_dict(result) -> dict:
    """The JSON object of ``biped-hill gait --arrangement NAME --json``."""
    out = dataclasses.asdict(result.summary)
    out["arrangement"] = result.arrangement.name
    out["sharing"] = result.sharing
    out["muscles"] = list(result.arrangement.names)
    out["tension_only"] = [bool(x) for x in result.arrangement.tension_only]
    out["x_b0"] = [float(x) for x in result.x_b0]
    out["hill_convention"] = result.hill.convention
    out["anchor"] = result.plan.params.anchor
    out["clearance"] = result.plan.params.clearance
    out["version"] = __version__
    return to_jsonable(out)


def format_arrangement(result) -> str:
    """A readable per-muscle table of an arrangement's gait."""
    s = result.summary
    lines = [
        f"biped-hill gait: arrangement {result.arrangement.name} ({len(result.arrangement)} muscles), "
        f"sharing {result.sharing}, Hill convention {result.hill.convention}",
        "",
        f"COT_F {s.cot_f:.4f}   COT_Fh {s.cot_fh:.4f}   joint COT {s.cot_joint:.4f}   F_max {s.f_max:.0f} N",
        "",
        f"{'muscle':<20} {'kind':<13} {'peak T [N]':>11} {'peak F_h [N]':>13} {'peak strain':>12} {'F_h < 0':>8}",
    ]
    for i, name in enumerate(result.arrangement.names):
        kind = "tension-only" if result.arrangement.tension_only[i] else "push-pull"
        lines.append(
            f"{name:<20} {kind:<13} {s.peak_tension[i]:>11.0f} {s.peak_fh[i]:>13.0f} {s.peak_strain[i]:>12.3f} "
            f"{100 * s.fh_push_fraction[i]:>7.0f}%"
        )
    lines.append("")
    lines.append("feasible: yes" if s.feasible else "feasible: NO")
    lines.extend(f"  - {r}" for r in s.infeasible_reasons)
    return "\n".join(lines)


def _scored_gait(robot, args, inputs: dict):
    """The gait of the options (``inputs`` from :func:`_gait_inputs`): run_gait for the paper's four
    muscles (the default), else the arrangement layer with its sharing rule."""
    from .gait import arrangement_layer, plan_gait, run_gait

    if getattr(args, "arrangement", "single") == "single" and getattr(args, "sharing", None) is None:
        return run_gait(robot=robot, **inputs)
    planned = plan_gait(robot, inputs["gait"], inputs["sampling"])
    sharing = args.sharing or "min-tension2"
    return arrangement_layer(
        robot, planned, args.arrangement, inputs["geometry"], inputs["hill"], sharing, rules=inputs["rules"]
    )


def _cmd_gait(args) -> int:

    from .model import load_robot

    inputs = _gait_inputs(args)  # bad parameters are refused before anything is created or computed
    out = None
    if args.out:
        from .files import check_output_dir, resolve_target

        out = check_output_dir(args.out, "--out")  # before the work: a folder that can take the file
        resolve_target(out / "gait.nc", "--out")
    robot = load_robot(args.urdf)
    result = _scored_gait(robot, args, inputs)
    if hasattr(result, "arrangement"):
        text, obj = format_arrangement(result), arrangement_dict(result)
    else:
        text, obj = format_summary(result), summary_dict(result)
    if out is not None:
        from .sweep import write_netcdf
        from .timeseries import gait_dataset

        out.mkdir(parents=True, exist_ok=True)
        path = write_netcdf(gait_dataset(result), out / "gait.nc")
        obj["files"] = {"gait_nc": str(path)}
        text += f"\n\ntime series written to {path}"
    print(dumps(obj) if args.json else text)
    return 0


def verify_dict(verification) -> dict:
    """The JSON object of ``biped-hill verify --json``."""
    levels = {}
    for name, lv in verification.levels.items():
        levels[name] = {
            "max_angle_error_stance": lv.max_angle_error_stance,
            "max_angle_error_flight": lv.max_angle_error_flight,
            "max_hip_error": lv.max_hip_error,
            "touchdown_time": lv.touchdown_time,
            "touchdown_time_error": lv.touchdown_time_error,
            "touchdown_kind": lv.touchdown_kind,
            "touchdown_hip_error": None if lv.touchdown_hip_error is None else list(lv.touchdown_hip_error),
            "touchdown_toe_error": None if lv.touchdown_toe_error is None else list(lv.touchdown_toe_error),
            "first_grf_zero_time": lv.first_grf_zero_time,
            "min_grf_z": lv.min_grf_z,
            "impact_energy_loss": lv.impact_energy_loss,
            "takeoff_fh_impulse": list(lv.takeoff_fh_impulse),
            "evaluations": lv.evaluations,
            "early_touchdown_reason": lv.early_touchdown_reason,
            "passed": lv.passed,
        }
    st = verification.settings
    return to_jsonable(
        {
            "levels": levels,
            "planned_touchdown_time": verification.planned_touchdown_time,
            "planned_first_contact_time": verification.planned_first_contact_time,
            "passed": verification.passed,
            "target": st.target,
            "settings": {"rtol": st.rtol, "atol": st.atol, "method": st.method, "takeoff_jump": st.takeoff_jump},
            "version": __version__,
        }
    )


def format_verification(verification) -> str:
    def num(x, fmt, unit):
        return "never" if x is None else f"{format(x, fmt)} {unit}"

    lines = [
        f"biped-hill verify: open-loop forward dynamics against the plan (target {verification.settings.target:g} rad)"
    ]
    for name, lv in verification.levels.items():
        lines += [
            "",
            f"level {name}: {'PASS' if lv.passed else 'FAIL'}",
            f"  max joint-angle error, stance / flight  {lv.max_angle_error_stance:.3e} / "
            f"{lv.max_angle_error_flight:.3e} rad",
            f"  max hip-position error                  {lv.max_hip_error:.3e} m",
            f"  touch-down time, sim / plan             {num(lv.touchdown_time, '.5f', 's')} / "
            f"{num(verification.planned_touchdown_time, '.5f', 's')}",
            f"  touch-down time error (sim - plan)      {num(lv.touchdown_time_error, '.5f', 's')}",
            "  touch-down foothold error (dx, dz)      "
            + ("none" if lv.touchdown_toe_error is None else "({:.5f}, {:.5f}) m".format(*lv.touchdown_toe_error)),
            "  touch-down hip error (dx, dz)           "
            + ("none" if lv.touchdown_hip_error is None else "({:.5f}, {:.5f}) m".format(*lv.touchdown_hip_error)),
            f"  first zero of stance GRF_z              {num(lv.first_grf_zero_time, '.5f', 's')}"
            f"  (min {lv.min_grf_z:.2f} N)",
            f"  kinetic energy lost at touch-down       {num(lv.impact_energy_loss, '.3f', 'J')}",
            f"  integrator evaluations                  {lv.evaluations}",
        ]
        if lv.early_touchdown_reason is not None:
            lines.append(f"  early touch-down: {lv.early_touchdown_reason}")
        if name == "contractile":
            lines.append(
                "  contractile impulse at take-off [N s]   " + " ".join(f"{x:.4g}" for x in lv.takeoff_fh_impulse)
            )
    return "\n".join(lines)


# the file endings matplotlib's Agg, PDF, SVG and PS backends write
FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".svgz", ".eps", ".ps", ".jpg", ".jpeg", ".tif", ".tiff", ".webp")


def _check_plot(path, option: str):
    """Check a figure path and that matplotlib is installed, before any work; None if no plot."""
    if not path:
        return None
    from .files import check_output_file

    target = check_output_file(path, option, FIGURE_SUFFIXES)
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise BipedHillError(f"{option} needs matplotlib: pip install 'biped_hill[plot]'") from None
    return target


def _save_figure(fig, path, dpi) -> None:
    from .files import atomic_write

    fmt = Path(path).suffix.lower().lstrip(".")
    atomic_write(path, lambda p: fig.savefig(p, dpi=dpi, format=fmt))


def _cmd_verify(args) -> int:
    from .gait import run_gait
    from .model import load_robot
    from .verify import LEVELS, VerifySettings, verify_gait

    settings = VerifySettings(rtol=args.rtol, atol=args.atol, method=args.method)
    _check_plot(args.plot, "--plot")
    robot = load_robot(args.urdf)
    result = run_gait(robot=robot, **_gait_inputs(args))
    levels = LEVELS if args.level == "both" else (args.level,)
    verification = verify_gait(robot, result, levels, settings)
    if args.plot:
        from .figures import plot_verification

        _save_figure(plot_verification(result, verification), args.plot, 110)
    if args.json:
        print(dumps(verify_dict(verification)))
    else:
        print(format_verification(verification))
        if args.plot:
            print(f"\nplot written to {args.plot}")
    return 0


MAX_AXIS_VALUES = 1_000_000  # values of one grid axis from START:STOP:NUM


def _grid_values(text: str) -> list[float]:
    """A grid option item: a number, or START:STOP:NUM for NUM evenly spaced values."""
    import numpy as np

    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise argparse.ArgumentTypeError(f"{text!r}: expected START:STOP:NUM")
        try:
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: expected START:STOP:NUM") from None
        if num < 1:
            raise argparse.ArgumentTypeError(f"{text!r}: NUM must be at least 1")
        if num > MAX_AXIS_VALUES:
            raise argparse.ArgumentTypeError(f"{text!r}: NUM must be at most {MAX_AXIS_VALUES}")
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise argparse.ArgumentTypeError(f"{text!r}: START and STOP must be finite")
        return [float(x) for x in np.linspace(start, stop, num)]
    try:
        return [float(text)]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: not a number") from None


def _add_grid_options(p: argparse.ArgumentParser) -> None:
    import dataclasses

    from .sweep import SweepGrid

    g = p.add_argument_group("grid (values or START:STOP:NUM; defaults: the paper's 108 gaits, Table 1 muscle)")
    defaults = {f.name: f.default for f in dataclasses.fields(SweepGrid)}
    for flag, field_name, unit, what in (
        ("--theta-knee", "theta_knee", "DEG", "swing-knee flexion values"),
        ("--l-ex", "l_ex", "M", "bone extension lengths"),
        ("--theta-ex-knee", "theta_ex_knee", "DEG", "knee extension angles"),
        ("--theta-ex-hip", "theta_ex_hip", "DEG", "hip extension angles"),
        ("--k1", "k1", "N/M", "parallel stiffnesses"),
        ("--k2", "k2", "N/M", "series (tendon) stiffnesses"),
        ("--c1", "c1", "NS/M", "parallel dampings"),
        ("--xa0", "x_a0", "M", "parallel-spring free lengths"),
    ):
        shown = " ".join(f"{v:g}" for v in defaults[field_name])
        g.add_argument(flag, nargs="+", type=_grid_values, metavar=unit, help=f"{what} (default: {shown})")
    _add_convention_option(g)
    g.add_argument(
        "--anchor",
        choices=["hip", "com"],
        default=None,  # "hip"; None tells --physical that no anchor was asked for
        help="what follows the template in stance: the hip (the paper; default: hip) or the multibody COM",
    )
    _add_physical_options(p)
    s = p.add_argument_group("numerics")
    s.add_argument("--samples", type=int, default=400, help="samples per phase")
    _add_pmb_samples(s)
    s.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    s.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="run on Dask: 'local' starts a LocalCluster of --jobs workers, or a scheduler address",
    )
    p.add_argument("--out", metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--json", action="store_true", help="print one JSON object: the optimum and the counts")


def _grid_from(args):
    from .params import Sampling
    from .sweep import SweepGrid

    names = {
        "theta_knee": "theta_knee",
        "l_ex": "l_ex",
        "theta_ex_knee": "theta_ex_knee",
        "theta_ex_hip": "theta_ex_hip",
        "k1": "k1",
        "k2": "k2",
        "c1": "c1",
        "xa0": "x_a0",
    }
    values = {}
    for attr, field_name in names.items():
        given = getattr(args, attr)
        if given is not None:
            values[field_name] = [v for chunk in given for v in chunk]
    muscles = dict(arrangement=getattr(args, "arrangement", "single"), sharing=getattr(args, "sharing", None))
    muscles["sharing"] = muscles["sharing"] or "min-tension2"
    return SweepGrid(**values, hill_convention=args.hill_convention, **muscles), Sampling(
        samples=args.samples, pmb_samples=args.pmb_samples
    )


def _print_sweep(result, out_dir, extra_files=()) -> None:
    o = result.optimum
    print(
        f"biped-hill: {result.n_gaits} gaits, {result.n_feasible} feasible, {result.n_failed} failed, "
        f"computed in {result.elapsed:.2f} s"
    )
    if o is None:
        print("no feasible gait: no optimum")
    else:
        print(
            f"optimum (smallest COT_Fh among feasible gaits): theta_knee {o.theta_knee:g} deg, L_ex {o.l_ex:g} m, "
            f"theta_ex_knee {o.theta_ex_knee:g} deg, theta_ex_hip {o.theta_ex_hip:g} deg; "
            f"COT_F {o.cot_f:.4f} (paper {PAPER['cot_f']:g}), COT_Fh {o.cot_fh:.4f} (paper {PAPER['cot_fh']:g}), "
            f"F_max {o.f_max:.0f} N ({o.hill_convention} Hill convention)"
        )
        paper = "theta_knee {:g} deg, L_ex {:g} m, theta_ex_knee {:g} deg, theta_ex_hip {:g} deg"
        print("paper's optimum: " + paper.format(*PAPER["optimum"]))
    print(f"written to {out_dir}: " + ", ".join(str(p.name) for p in extra_files))


_UNSET = object()
# the options that define a sweep: a resumed sweep keeps the recorded ones
SWEEP_DEFINING = (
    "theta_knee",
    "l_ex",
    "theta_ex_knee",
    "theta_ex_hip",
    "k1",
    "k2",
    "c1",
    "xa0",
    "samples",
    "anchor",
    "hill_convention",
    "arrangement",
    "sharing",
    "pmb_samples",
    "clearance",
    "strict",
    "mu",
    "max_strain",
    "physical",
)


def _given_options(args) -> set:
    """The destinations of the options given on the command line (not left at their default)."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[args.command]
    for action in sub._actions:
        if action.dest != "help":
            action.default = _UNSET
    again = parser.parse_args(args.argv)
    return {k for k, v in vars(again).items() if v is not _UNSET and k in {a.dest for a in sub._actions}}


def _check_resume_options(args, recorded: dict) -> None:
    """Refuse sweep-defining options that differ from the recorded sweep's (they would be ignored)."""
    given = _given_options(args) & (set(SWEEP_DEFINING) | {"urdf"})
    if not given:
        return
    from .params import FeasibilityRules

    grid, sampling = _grid_from(args)
    anchor, clearance, rules = _physical_inputs(args)
    asked = {
        "theta_knee": grid.theta_knee,
        "l_ex": grid.l_ex,
        "theta_ex_knee": grid.theta_ex_knee,
        "theta_ex_hip": grid.theta_ex_hip,
        "k1": grid.k1,
        "k2": grid.k2,
        "c1": grid.c1,
        "xa0": grid.x_a0,
        "samples": sampling.samples,
        "anchor": args.anchor,
        "hill_convention": grid.hill_convention,
        "arrangement": grid.arrangement,
        "sharing": grid.sharing,
        "pmb_samples": sampling.pmb_samples,
        "clearance": clearance,
        "strict": rules,
        "mu": rules,
        "max_strain": rules,
        "physical": (anchor, clearance, rules),
        "urdf": None if getattr(args, "urdf", None) is None else str(Path(args.urdf).absolute()),
    }
    rgrid, rsampling = recorded["grid"], recorded["sampling"]
    had = {
        "theta_knee": rgrid.theta_knee,
        "l_ex": rgrid.l_ex,
        "theta_ex_knee": rgrid.theta_ex_knee,
        "theta_ex_hip": rgrid.theta_ex_hip,
        "k1": rgrid.k1,
        "k2": rgrid.k2,
        "c1": rgrid.c1,
        "xa0": rgrid.x_a0,
        "samples": rsampling.samples,
        "anchor": recorded["anchor"],
        "hill_convention": rgrid.hill_convention,
        "arrangement": rgrid.arrangement,
        "sharing": rgrid.sharing,
        "pmb_samples": rsampling.pmb_samples,
        "clearance": recorded.get("clearance"),
        "strict": recorded.get("rules") or FeasibilityRules(),
        "mu": recorded.get("rules") or FeasibilityRules(),
        "max_strain": recorded.get("rules") or FeasibilityRules(),
        "physical": (recorded["anchor"], recorded.get("clearance"), recorded.get("rules") or FeasibilityRules()),
        "urdf": recorded["urdf"],
    }
    for dest in sorted(given):
        if asked[dest] != had[dest]:
            flag = "--" + dest.replace("_", "-")
            shown = lambda v: " ".join(f"{x:g}" for x in v) if isinstance(v, tuple) else str(v)  # noqa: E731
            raise BipedHillError(
                f"{flag} {shown(asked[dest])} differs from the resumed sweep's {shown(had[dest])}: "
                "--resume keeps the recorded parameters (omit the option, or start a new sweep with --out)"
            )


def _final_files(out: Path, names) -> None:
    """Check, before computing, that each final file of a run can replace what is there."""
    from .files import resolve_target

    for name in names:
        resolve_target(out / name, "--out")


def _resumable(out: Path, folders) -> str | None:
    """Why ``out`` cannot be resumed: None if a checkpoint is there, else a message."""
    if any((out / f / "manifest.json").exists() for f in folders):
        return None
    return "complete" if (out / "sweep.nc").is_file() else "missing"


def _cmd_sweep(args) -> int:
    from .files import check_output_dir, remove_stale_temporaries
    from .sweep import (
        PARTIAL,
        SweepIncomplete,
        optimum_dict,
        remove_checkpoint,
        resume_sweep,
        run_sweep,
        sidecar_path,
        sweep_from_manifest,
        write_csv,
        write_netcdf,
    )

    if args.resume:
        out = Path(args.resume)
        state = _resumable(out, (PARTIAL,))
        if state == "complete":
            print(f"biped-hill: the sweep in {out} is complete (sweep.nc and sweep.csv); nothing to resume")
            return 0
        if state == "missing":
            raise BipedHillError(f"{out}: no sweep to resume (no {PARTIAL}/manifest.json)")
        _check_resume_options(args, sweep_from_manifest(out / PARTIAL))
        check_output_dir(out, "--resume")
        _final_files(out, ("sweep.nc", "sweep.csv"))
        remove_stale_temporaries(out)
        result = resume_sweep(out / PARTIAL, jobs=args.jobs, progress=_progress(args), scheduler=args.scheduler)
    else:
        if not args.out:
            raise BipedHillError("sweep needs --out DIR (or --resume DIR)")
        grid, sampling = _grid_from(args)
        anchor, clearance, rules = _physical_inputs(args)
        out = check_output_dir(args.out, "--out")
        _final_files(out, ("sweep.nc", "sweep.csv", "sweep.json"))
        result = run_sweep(
            grid,
            sampling,
            urdf=args.urdf,
            jobs=args.jobs,
            progress=_progress(args),
            checkpoint=out / PARTIAL,
            scheduler=args.scheduler,
            anchor=anchor,
            clearance=clearance,
            rules=rules,
        )
    try:
        files = [write_netcdf(result.dataset, out / "sweep.nc"), write_csv(result.dataset, out / "sweep.csv")]
        files.append(sidecar_path(files[1]))
    except KeyboardInterrupt:
        raise SweepIncomplete(
            f"sweep interrupted while writing its files; every gait is kept in {out / PARTIAL}",
            0,
            result.n_gaits,
            out / PARTIAL,
        ) from None
    except BipedHillError as exc:
        raise BipedHillError(
            f"{exc}; every gait is kept in {out / PARTIAL}: resume with biped-hill sweep --resume {out}"
        ) from None
    if result.n_retry:
        print(
            f"biped-hill: {result.n_retry} gaits failed for a reason outside the model (see the error column); "
            f"they are not checkpointed: fix it and run biped-hill sweep --resume {out}",
            file=sys.stderr,
        )
    else:
        remove_checkpoint(out / PARTIAL)  # the final files hold everything now
    if args.json:
        print(dumps(optimum_dict(result)))
    else:
        _print_sweep(result, out, files)
    return 1 if result.n_retry else 0


REPRODUCE_FILES = ("sweep.nc", "sweep.csv", "report.md", "report.html", "optimum.json")


def _reproduction_complete(out: Path) -> bool:
    """Every file of a reproduction is there and no sweep checkpoint is left."""
    from .sweep import PARTIAL

    if any(out.glob(f"{PARTIAL}*/manifest.json")) or not all((out / n).is_file() for n in REPRODUCE_FILES):
        return False
    # the other anchor, both anchors under the other convention, and the physical preset
    return len(list(out.glob("sweep_*.nc"))) >= 4


def _recorded_reproduction(out: Path) -> dict | None:
    """The main study's parameters of an interrupted reproduction in ``out``: from its main sweep's
    checkpoint, else from a comparison sweep's (mapped back to the main anchor and convention), else
    from the finished main sweep's file; None when there is none of them (or it is complete)."""
    from .params import HILL_CONVENTIONS, FeasibilityRules, Sampling
    from .report import convention_suffix
    from .sweep import PARTIAL, SweepGrid, read_netcdf, sweep_from_manifest

    folders = [out / PARTIAL] + sorted(p for p in out.glob(f"{PARTIAL}_*") if p.name != f"{PARTIAL}_physical")
    for folder in folders:
        if not (folder / "manifest.json").exists():
            continue
        recorded = sweep_from_manifest(folder)
        suffix = folder.name[len(PARTIAL) :]
        if suffix.startswith(("_hip", "_com")):  # the comparison runs the other anchor
            recorded["anchor"] = "com" if recorded["anchor"] == "hip" else "hip"
        for name in HILL_CONVENTIONS:  # ... and the other convention
            if suffix.endswith(convention_suffix(name)):
                main = next(c for c in HILL_CONVENTIONS if c != name)
                recorded["grid"] = dataclasses.replace(recorded["grid"], hill_convention=main)
        return recorded
    if not (out / "sweep.nc").is_file() or _reproduction_complete(out):
        return None
    attrs = read_netcdf(out / "sweep.nc").attrs  # the sweeps finished: the rest again, from them
    urdf = attrs.get("urdf")
    recorded = {
        "grid": SweepGrid(**{k: v if isinstance(v, str) else tuple(v) for k, v in json.loads(attrs["grid"]).items()}),
        "sampling": Sampling(**json.loads(attrs["sampling"])),
        "anchor": attrs["anchor"],
        "urdf": None if urdf is None or urdf.startswith("biped5 (package data)") else urdf,
    }
    if "clearance" in attrs:
        recorded["clearance"] = json.loads(attrs["clearance"])
    if "rules" in attrs:
        recorded["rules"] = FeasibilityRules(**json.loads(attrs["rules"]))
    if recorded["urdf"] is not None and not Path(recorded["urdf"]).is_file():
        raise BipedHillError(f"{out / 'sweep.nc'}: the reproduction's robot model {recorded['urdf']} no longer exists")
    return recorded


def _cmd_reproduce(args) -> int:
    from .files import check_output_dir, remove_stale_temporaries
    from .report import reproduce
    from .sweep import PARTIAL

    if args.resume:
        out = Path(args.resume)
        recorded = _recorded_reproduction(out)
        if recorded is None and _reproduction_complete(out):
            print(f"biped-hill: the reproduction in {out} is complete (report.html); nothing to resume")
            return 0
        if recorded is None:
            raise BipedHillError(f"{out}: no reproduction to resume (no {PARTIAL}/manifest.json, no sweep.nc)")
        _check_resume_options(args, recorded)
        grid, sampling, anchor = recorded["grid"], recorded["sampling"], recorded["anchor"]
        clearance, rules, urdf = recorded.get("clearance"), recorded.get("rules"), recorded.get("urdf")
        out = check_output_dir(out, "--resume")
        remove_stale_temporaries(out)
        remove_stale_temporaries(out / "figures")
    else:
        grid, sampling = _grid_from(args)
        if not args.out:
            raise BipedHillError("reproduce needs --out DIR (or --resume DIR)")
        anchor, clearance, rules = _physical_inputs(args)
        urdf = args.urdf
        from .model import load_robot

        load_robot(urdf)  # a bad model is refused before anything is created or computed
        out = check_output_dir(args.out, "--out")
    check_output_dir(out / "figures", "--out")
    _final_files(out, REPRODUCE_FILES)
    try:  # the figures need the optional extra: say so before the sweeps, not after
        import matplotlib  # noqa: F401
    except ImportError:
        raise BipedHillError("reproduce needs matplotlib: pip install 'biped_hill[plot]'") from None
    rep = reproduce(
        out,
        grid,
        sampling,
        jobs=args.jobs,
        progress=_progress(args),
        scheduler=args.scheduler,
        anchor=anchor,
        clearance=clearance,
        rules=rules,
        urdf=urdf,
    )
    kept = sorted(f.parent.name for f in out.glob(f"{PARTIAL}*/manifest.json"))
    if kept:  # reproduce keeps a sweep's checkpoint only when gaits failed for the machine's reasons
        print(
            f"biped-hill: some gaits failed for a reason outside the model (see the error column); their "
            f"checkpoints are kept in {', '.join(kept)}: fix it and run biped-hill reproduce --resume {out}",
            file=sys.stderr,
        )
    status = 1 if kept else 0
    if args.json:
        from .sweep import optimum_dict

        obj = optimum_dict(rep.sweep)
        obj["verification_passed"] = None if rep.verification is None else rep.verification.passed
        obj["files"] = {k: str(v) for k, v in rep.files.items()}
        print(dumps(obj))
        return status
    _print_sweep(rep.sweep, out, rep.files.values())
    if rep.optimum_result is not None:
        s, k = rep.summary, rep.paper_muscle  # the paper's muscle 1 (its counterpart in another arrangement)
        print(
            f"optimum gait: peak T_1 {s.peak_tension[k]:.0f} N (paper {PAPER['peak_t1']:g}), "
            f"peak F_h,1 {s.peak_fh[k]:.0f} N "
            f"(paper {PAPER['peak_fh1'] * rep.optimum_result.hill.force_sign:g}), PMB COT {s.cot_pmb:.3f} "
            f"(paper {PAPER['cot_pmb']:g})"
        )
        worst = {
            n: max(lv.max_angle_error_stance, lv.max_angle_error_flight) for n, lv in rep.verification.levels.items()
        }
        verdicts = [
            f"{n} {'pass' if lv.passed else 'FAIL'} (max angle error {worst[n]:.1e} rad)"
            for n, lv in rep.verification.levels.items()
        ]
        print("verification of the optimum: " + ", ".join(verdicts))
    print(f"report: {rep.files['report_html']} and {rep.files['report_md']}")
    return status


MAX_WAIT = 86400.0  # s: --wait longer than a day is a typo


def _cmd_replay(args) -> int:
    from .model import load_robot
    from .params import check_range
    from .replay import _meshcat, export_html, replay

    check_range("wait", args.wait, 0.0, MAX_WAIT, lo_open=False, hi_open=False, unit="s")
    movie = args.gif or args.mp4
    if movie:
        from .replay import check_movie_path

        check_movie_path(movie)  # before the work: suffix and ffmpeg
        from .files import check_output_file

        check_output_file(movie, "--gif" if args.gif else "--mp4")
    else:
        _meshcat()  # the optional extra, before any work
    if args.html:
        from .files import check_output_file

        check_output_file(args.html, "--html")
    robot = load_robot(args.urdf)
    result = _scored_gait(robot, args, _gait_inputs(args))
    if movie:
        from .replay import export_movie

        path = export_movie(result, movie, robot, speed=args.speed, steps=args.steps)
        print(f"stick-figure animation written to {path}")
        return 0
    if args.html:
        path = export_html(result, args.html, robot, speed=args.speed, steps=args.steps, loop=True)
        print(f"self-contained animation written to {path}")
        return 0
    replay(result, robot, speed=args.speed, loop=args.loop, steps=args.steps, wait_for_viewer=args.wait)
    return 0


def _rounded(value, digits: int = 4) -> str:
    """A number (or one per muscle) to ``digits`` significant digits, for the text output."""
    if isinstance(value, tuple | list):
        return "(" + ", ".join(f"{float(v):.{digits}g}" for v in value) + ")"
    return f"{float(value):.{digits}g}"


def _cmd_optimize(args) -> int:
    from .model import load_robot
    from .optimize import MuscleEvaluator, SearchSpace, optimize_muscles, sensitivity
    from .params import check_range

    inputs = _gait_inputs(args)
    k2_min = check_range("k2_min", args.k2_min, 0.0, None, unit="N/m")
    k2_max = check_range("k2_max", args.k2_max, 0.0, None, unit="N/m")
    space = SearchSpace(
        k1=(0.0, args.k1_max),
        log10_k2=(math.log10(k2_min), math.log10(k2_max)),
        free_c1=args.free_c1,
        free_xa0=args.free_xa0,
        free_slack=args.free_slack,
        per_muscle=args.per_muscle,
        fh_max=args.fh_max,
        free_geometry=args.free_geometry,
        free_theta_knee=args.free_theta_knee,
        pull_only=args.pull_only,
    )
    arrangement = dict(arrangement=args.arrangement, sharing=args.sharing, rules=inputs["rules"])
    _check_plot(args.plot, "--plot")
    robot = load_robot(args.urdf)
    opt = optimize_muscles(
        robot,
        inputs["gait"],
        inputs["geometry"],
        inputs["hill"],
        space,
        inputs["sampling"],
        seed=args.seed,
        maxiter=args.maxiter,
        popsize=args.popsize,
        **arrangement,
    )
    if args.plot:
        from .figures import fig_sensitivity

        ev = MuscleEvaluator(robot, inputs["gait"], inputs["geometry"], inputs["sampling"], **arrangement)
        _save_figure(fig_sensitivity(sensitivity(ev, inputs["hill"]), opt), args.plot, 100)
    strict = _strict_verdict(robot, inputs, opt) if opt.summary is None else opt.summary
    if args.json:
        out = opt.to_dict(__version__)
        if strict is not None:
            out["feasible"], out["infeasible_reasons"] = strict.feasible, list(strict.infeasible_reasons)
        print(dumps(out))
        return 0
    h = opt.hill
    print(
        f"biped-hill optimize: {', '.join(opt.variables)} by differential evolution (seed {opt.seed}) and "
        f"L-BFGS-B; {opt.evaluations} evaluations; Hill convention {h.convention}"
    )
    if opt.hit_maxiter:
        print(
            f"  the global search stopped at --maxiter {args.maxiter} generations before converging "
            "(raise --maxiter for a converged optimum)"
        )
    print(
        f"  optimum: k1 = {_rounded(h.k1)} N/m, k2 = {_rounded(h.k2)} N/m, c1 = {_rounded(h.c1)} N s/m, "
        f"x_a0 = {_rounded(h.x_a0)} m"
    )
    print(
        f"  COT_Fh at the optimum {opt.cot_fh:.4f}; with Table 1 {opt.cot_fh_table1:.4f}; "
        f"bare actuator COT_F {opt.cot_f:.4f}"
    )
    print(
        f"  peak |F_h| at the optimum {opt.f_max_fh:.0f} N; with Table 1 {opt.f_max_fh_table1:.0f} N; "
        f"bare actuator max |T| {opt.f_max:.0f} N"
    )
    verdict = "holds" if opt.paper_claim_holds else "does not hold"
    print(f"  the paper's claim (k1 -> 0 and k2 -> its upper bound: a bare force actuator) {verdict}")
    if opt.arrangement is not None:
        print(f"  arrangement {opt.arrangement} ({len(opt.muscles)} muscles), sharing {opt.sharing}")
    if strict is not None:
        verdict = "yes" if strict.feasible else "NO: " + "; ".join(strict.infeasible_reasons)
        rules = "the strict rules" if inputs["rules"].strict else "the gait's rules"
        print(f"  feasible under {rules} at the optimum: {verdict}")
    if args.plot:
        print(f"  sensitivity figure written to {args.plot}")
    return 0


def _strict_verdict(robot, inputs, opt):
    """The optimum's Summary under the strict rules (None without --strict / --physical)."""
    from .gait import run_gait

    if not inputs["rules"].strict:
        return None
    gait = dataclasses.replace(inputs["gait"], theta_knee=opt.theta_knee)
    run = lambda hill: run_gait(gait, opt.geometry, hill, inputs["sampling"], robot, inputs["rules"])  # noqa: E731
    result = run(opt.hill)
    if np.any(opt.slack_offset):  # the optimized slack lengths are offsets from the default ones
        h = opt.hill
        result = run(dataclasses.replace(h, x_b0=tuple(result.x_b0 + opt.slack_offset)))
    return result.summary


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="biped-hill", description="Running gaits of a Hill-muscle-actuated 5-link planar biped.")
    parser.add_argument("--version", action="version", version=f"biped-hill {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")
    common = _common_options()

    def add(name, **kwargs):
        return sub.add_parser(name, parents=[common], **kwargs)

    p = add("gait", help="plan, solve and score one gait", description="Plan, solve and score one gait.")
    _add_gait_options(p)
    _add_arrangement_options(p)
    p.add_argument("--out", metavar="DIR", help="also write the time series as DIR/gait.nc")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.set_defaults(func=_cmd_gait)

    p = add(
        "verify",
        help="check the plan by forward dynamics driven by the planned muscle inputs",
        description="Simulate one step open loop with the planned muscle inputs and compare it with the plan.",
    )
    _add_gait_options(p)
    p.add_argument(
        "--level",
        choices=["muscle-end", "contractile", "both"],
        default="both",
        help="drive the simulation by the planned muscle-end tensions, the contractile forces, or both",
    )
    p.add_argument("--rtol", type=float, default=1e-10, help="integrator relative tolerance")
    p.add_argument("--atol", type=float, default=1e-11, help="integrator absolute tolerance")
    p.add_argument("--method", default="DOP853", help="scipy solve_ivp method")
    p.add_argument("--plot", metavar="FILE", help="write planned against simulated joint angles (PNG)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_verify)

    p = add(
        "sweep",
        help="the grid of gaits: F_max, COT_F, COT_Fh, feasibility, residuals",
        description="Sweep gait, geometry and muscle parameters; write sweep.nc, sweep.csv and sweep.json.",
    )
    _add_grid_options(p)
    _add_arrangement_options(p)
    p.add_argument("--urdf", default=None, help="robot model (default: the shipped biped5.urdf)")
    p.add_argument("--resume", metavar="DIR", help="finish the interrupted sweep in DIR (its parameters are kept)")
    p.set_defaults(func=_cmd_sweep)

    p = add(
        "reproduce",
        help="the paper's study: sweep, optimum, verification, figures 6-12, report",
        description="Reproduce the study: sweep, optimum, its verification, figures and the report.",
    )
    _add_grid_options(p)
    _add_arrangement_options(p)
    p.add_argument("--urdf", default=None, help="robot model (default: the shipped biped5.urdf)")
    p.add_argument(
        "--resume", metavar="DIR", help="finish the interrupted reproduction in DIR (its parameters are kept)"
    )
    p.set_defaults(func=_cmd_reproduce)

    p = add(
        "replay",
        help="play the gait in a browser through Meshcat, or export a self-contained HTML animation",
        description="Play the gait in a browser (Meshcat server on 127.0.0.1), or write it as HTML with --html.",
    )
    _add_gait_options(p)
    _add_arrangement_options(p)
    p.add_argument("--speed", type=float, default=1.0, help="playback speed factor (1 = real time)")
    p.add_argument("--loop", action="store_true", help="play until Ctrl-C")
    p.add_argument("--steps", type=int, default=1, help="consecutive steps, legs alternating")
    p.add_argument(
        "--wait",
        type=float,
        default=30.0,
        metavar="S",
        help="seconds to wait for a browser to open the URL before playing (0: do not wait)",
    )
    out = p.add_mutually_exclusive_group()
    out.add_argument("--html", metavar="FILE", help="write a self-contained HTML animation instead of serving")
    out.add_argument("--gif", metavar="FILE", help="write the stick figure as an animated GIF instead of serving")
    out.add_argument("--mp4", metavar="FILE", help="write the stick figure as an MP4 video (needs ffmpeg)")
    p.set_defaults(func=_cmd_replay)

    p = add(
        "optimize",
        help="the muscle parameters that minimize COT_Fh of a gait, and their sensitivity",
        description="Optimize the Hill parameters of a gait (differential evolution, then L-BFGS-B).",
    )
    _add_gait_options(p)
    o = p.add_argument_group("search")
    o.add_argument("--k1-max", type=float, default=1.0e4, help="upper bound of k1, N/m (lower: 0)")
    o.add_argument("--k2-min", type=float, default=1.0e3, help="lower bound of k2, N/m (searched in log10)")
    o.add_argument("--k2-max", type=float, default=1.0e9, help="upper bound of k2, N/m")
    o.add_argument("--free-c1", action="store_true", help="also search c1 in [0, 100] N s/m")
    o.add_argument("--free-xa0", action="store_true", help="also search x_a0 in [0.05, 0.5] m")
    o.add_argument("--free-slack", action="store_true", help="also search tendon slack offsets in [-0.05, 0.05] m")
    o.add_argument("--per-muscle", action="store_true", help="each muscle its own parameters")
    o.add_argument("--fh-max", type=float, default=None, metavar="N", help="bound on the peak contractile force")
    o.add_argument("--free-geometry", action="store_true", help="also search L_ex and the extension angles")
    o.add_argument("--free-theta-knee", action="store_true", help="also search theta_knee in [30, 84] deg")
    o.add_argument(
        "--pull-only",
        action="store_true",
        help="with --arrangement antagonist|biarticular: penalize contractile elements of tension-only muscles "
        "that would push (F_h < 0), graded on the fraction of the step they push",
    )
    _add_arrangement_options(p)
    o.add_argument("--seed", type=int, default=0, help="random seed of the global search")
    o.add_argument("--maxiter", type=int, default=200, help="generations of the global search")
    o.add_argument("--popsize", type=int, default=20, help="population size factor")
    p.add_argument("--plot", metavar="FILE", help="write the sensitivity figure (PNG)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_optimize)
    return parser


def _on_sigterm(signum, frame):
    raise KeyboardInterrupt


def _resume_hint(args) -> str:
    """How to finish an interrupted run of this command (empty when there is nothing to resume)."""
    if args.command not in ("sweep", "reproduce"):
        return ""
    out = args.resume or args.out
    return f"; resume with: biped-hill {args.command} --resume {out}" if out else ""


def main(argv=None) -> int:
    """Run the ``biped-hill`` command with ``argv`` (default: the process arguments); the exit status."""
    from .sweep import SweepIncomplete

    as_program = argv is None  # the `biped-hill` command itself, not a call from Python
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    if not argv:  # a usage and the commands, not one error line
        parser.print_help(sys.stderr)
        return 2
    args = parser.parse_args(argv)
    args.argv = argv
    _configure_logging(args.quiet)
    # SIGTERM stops the command like Ctrl-C, also while the final files are written: temporary
    # files are removed and the checkpoints kept (the default action would leave both behind)
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        return args.func(args)
    except BrokenPipeError:  # `biped-hill ... | head`: the reader has gone, so stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except SweepIncomplete as exc:
        hint = _resume_hint(args) if exc.folder is not None else ""
        print(f"biped-hill: {exc}{hint}", file=sys.stderr)
        return 130 if "interrupted" in str(exc) else 1
    except KeyboardInterrupt:
        print(f"biped-hill: interrupted{_resume_hint(args)}", file=sys.stderr)
        return 130
    except BipedHillError as exc:
        print(f"biped-hill: error: {exc}", file=sys.stderr)
        return 2
    finally:
        signal.signal(signal.SIGTERM, previous)
        if as_program:  # the outcome is decided: a late Ctrl-C must not turn it into a death by signal
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
