"""The ``biped-hill`` command: argument parsing, printing, JSON and exit codes (no physics).

Exit status: 0 on success, 2 on a bad parameter or model (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys

from . import __version__
from .errors import BipedHillError

# The paper's reported numbers (its section 4 and Table 2), for side-by-side printing.
PAPER = {
    "cot_pmb": 0.24,
    "cot_f": 0.46,
    "cot_fh": 1.45,
    "peak_tension_1": 3341.0,  # the paper's F_1 = -3341 N: a tension of 3341 N
    "peak_fh_1": 3478.0,  # the paper's -3478 N contractile force of muscle 1
    "optimum": {"theta_knee": 84.0, "l_ex": 0.15, "theta_ex_knee": 175.0, "theta_ex_hip": 155.0},
}


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line and exits 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _jsonable(value):
    """Plain JSON types; non-finite floats become null (JSON has no inf or NaN)."""
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, bool) or value is None or isinstance(value, str | int):
        return value
    value = float(value)
    return value if math.isfinite(value) else None


def _add_gait_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("gait (the paper's units; defaults are its optimum)")
    g.add_argument("--theta-knee", type=float, default=84.0, metavar="DEG", help="swing-knee flexion in stance (84)")
    g.add_argument("--l-ex", type=float, default=0.15, metavar="M", help="bone extension length (0.15)")
    g.add_argument("--theta-ex-knee", type=float, default=175.0, metavar="DEG", help="knee extension angle (175)")
    g.add_argument("--theta-ex-hip", type=float, default=155.0, metavar="DEG", help="hip extension angle (155)")
    h = p.add_argument_group("Hill muscle (SI units; defaults are the paper's Table 1)")
    h.add_argument("--k1", type=float, default=1.0e3, metavar="N/M", help="parallel stiffness (1000)")
    h.add_argument("--k2", type=float, default=3.0e4, metavar="N/M", help="series (tendon) stiffness (30000)")
    h.add_argument("--c1", type=float, default=10.0, metavar="NS/M", help="parallel damping (10)")
    h.add_argument("--xa0", type=float, default=0.25, metavar="M", help="parallel-spring free length (0.25)")
    s = p.add_argument_group("numerics and model")
    s.add_argument("--samples", type=int, default=400, help="samples per phase (400)")
    s.add_argument("--urdf", default=None, help="robot model (default: the shipped biped5.urdf)")


def _gait_inputs(args):
    """Validated parameter objects from the gait options."""
    from .params import GaitParams, Geometry, HillParams, Sampling

    return dict(
        gait=GaitParams.from_degrees(args.theta_knee),
        geometry=Geometry.from_degrees(args.l_ex, args.theta_ex_knee, args.theta_ex_hip),
        hill=HillParams(k1=args.k1, k2=args.k2, c1=args.c1, x_a0=args.xa0),
        sampling=Sampling(samples=args.samples),
    )


def summary_dict(result) -> dict:
    """The JSON object of ``biped-hill gait --json``."""
    out = dataclasses.asdict(result.summary)
    out["inputs"] = {
        "theta_knee_deg": math.degrees(result.gait.theta_knee),
        "l_ex": result.geometry.l_ex,
        "theta_ex_knee_deg": math.degrees(result.geometry.theta_ex_knee),
        "theta_ex_hip_deg": math.degrees(result.geometry.theta_ex_hip),
        **{k: v for k, v in dataclasses.asdict(result.hill).items()},
        "samples": result.sampling.samples,
    }
    out["x_b0"] = [float(x) for x in result.x_b0]
    out["version"] = __version__
    return _jsonable(out)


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
        ("peak tension muscle 1  [N]", f"{s.peak_tension[0]:.1f}", PAPER["peak_tension_1"]),
        ("peak F_h muscle 1  [N]", f"{s.peak_fh[0]:.1f}", PAPER["peak_fh_1"]),
        ("peak tensions 1-4  [N]", " ".join(f"{x:.0f}" for x in s.peak_tension), None),
        ("peak F_h 1-4  [N]", " ".join(f"{x:.0f}" for x in s.peak_fh), None),
        ("stance / flight time  [s]", f"{s.t_stance:.6f} / {s.t_flight:.6f}", None),
        ("step length  [m]", f"{s.step_length:.6f}", None),
        ("min swing-toe height  [m]", f"{s.min_swing_toe_height:.4f} at t = {s.min_swing_toe_height_time:.4f} s", None),
        ("min stance GRF_z  [N]", f"{s.min_grf_z:.2f}", None),
        ("max friction ratio |GRF_x|/GRF_z", f"{s.max_friction_ratio:.4f}", None),
        ("take-off GRF (x, z)  [N]", "({:.2f}, {:.2f})".format(*s.takeoff_grf), None),
        ("touch-down hip error (dx, dz)  [m]", "({:.5f}, {:.5f})".format(*s.touchdown_hip_error), None),
        ("touch-down impulse (x, z)  [N s]", "({:.3f}, {:.3f})".format(*s.touchdown_impulse), None),
        ("impact energy loss  [J]", f"{s.impact_energy_loss:.3f}", None),
    ]
    width = max(len(r[0]) for r in rows)
    lines = [
        "biped-hill gait: theta_knee {theta_knee_deg:g} deg, L_ex {l_ex:g} m, theta_ex_knee {theta_ex_knee_deg:g} deg, "
        "theta_ex_hip {theta_ex_hip_deg:g} deg; k1 {k1:g} N/m, k2 {k2:g} N/m, c1 {c1:g} N s/m, x_a0 {x_a0:g} m; "
        "{samples} samples per phase".format(**inp),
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


def _cmd_gait(args) -> int:
    from .gait import run_gait
    from .model import load_robot

    inputs = _gait_inputs(args)
    result = run_gait(robot=load_robot(args.urdf), **inputs)
    if args.json:
        print(json.dumps(summary_dict(result), allow_nan=False))
    else:
        print(format_summary(result))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="biped-hill", description="Running gaits of a Hill-muscle-actuated 5-link planar biped.")
    parser.add_argument("--version", action="version", version=f"biped-hill {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("gait", help="plan, solve and score one gait", description="Plan, solve and score one gait.")
    _add_gait_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.set_defaults(func=_cmd_gait)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except BipedHillError as exc:
        print(f"biped-hill: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
