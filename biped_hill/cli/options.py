"""The parser pieces the commands share: each option defined once, its default from the library.

The defaults shown by ``--help`` are the parameter dataclasses' own (GaitParams, Geometry,
HillParams, Sampling, FeasibilityRules, SweepGrid), read by :func:`field_default`, in the
paper's units where the option takes them (degrees). The ``*_inputs`` functions turn the parsed
options back into validated parameter objects.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import re

from .. import space as _space
from ..errors import BipedHillError
from ..params import PHYSICAL_SLACK
from ..units import degrees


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


def field_default(cls, name: str):
    """The default of dataclass ``cls``'s field ``name`` (its default factory called if it has one)."""
    (f,) = [f for f in dataclasses.fields(cls) if f.name == name]
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    raise TypeError(f"{cls.__name__}.{name} has no default")


def degrees_default(cls, name: str) -> float:
    """A radian field's default in degrees (the paper's unit on the command line)."""
    return degrees(field_default(cls, name))


def _add_choice(group, flag: str, choices, default, help_text: str) -> None:
    """An option naming one of ``choices`` (the names of a registry such as HILL_CONVENTIONS)."""
    group.add_argument(flag, choices=list(choices), default=default, help=help_text)


def _add_convention_option(group) -> None:
    from ..params import HILL_CONVENTIONS, HillParams

    _add_choice(
        group,
        "--hill-convention",
        HILL_CONVENTIONS,
        field_default(HillParams, "convention"),
        "the force fed to the Hill equations: the tension T (physical) or the paper's F = -T, its eqs. "
        "(7)-(9) as printed (paper)",
    )


def _add_slack_options(group, physical: bool = True) -> None:
    """--slack and --tendon-strain; ``physical``: the command's --physical implies --slack muscle."""
    from ..params import SLACK_RULES, HillParams

    implied = f"; --physical: {PHYSICAL_SLACK}" if physical else "; --physical keeps it"

    group.add_argument(
        "--slack",
        choices=list(SLACK_RULES),
        default=None,  # None tells --physical that no rule was asked for
        help="the tendon slack lengths' rule: "
        + "; ".join(f"{k}: {v}" for k, v in SLACK_RULES.items())
        + f" (default {field_default(HillParams, 'slack')}{implied})",
    )
    group.add_argument(
        "--tendon-strain",
        type=float,
        default=field_default(HillParams, "tendon_strain"),
        help="the tendon strain at the muscle's peak force of --slack strain",
    )


def _add_cost_options(p, objective: str, extra: bool = True) -> None:
    """--cost and --cost-level (what ``objective`` ranks by), and with ``extra`` --costs (the
    models added to the sweep files as COT_<level>_<model>)."""
    from ..costs import COST_MODELS, LEVELS

    c = p.add_argument_group("cost models (biped_hill.costs; docs/model.md, What a step costs)")
    _add_choice(c, "--cost", COST_MODELS, "work", f"the cost model {objective}")
    _add_choice(c, "--cost-level", LEVELS, "contractile", "the level of --cost (work at contractile: COT_Fh)")
    if extra:
        c.add_argument(
            "--costs",
            nargs="+",
            choices=list(COST_MODELS),
            default=[],
            metavar="MODEL",
            help="also write these cost models at every level they apply to as COT_<level>_<model> "
            f"(sweep files; one of: {', '.join(COST_MODELS)})",
        )


def _cost_inputs(args) -> dict:
    """cost, cost_level (and costs, when the command has it) as keyword arguments, each checked
    against the Hill convention before any work (a model undefined there: one line, exit 2)."""
    from ..costs import cost_pairs

    convention = getattr(args, "hill_convention", "physical")
    costs = tuple(getattr(args, "costs", None) or ())
    objective = (args.cost, args.cost_level)
    cost_pairs(costs, convention, objective)
    out = {"cost": args.cost, "cost_level": args.cost_level}
    if hasattr(args, "costs"):
        out["costs"] = costs
    return out


def _add_arrangement_options(p) -> None:
    from ..actuation import ARRANGEMENTS, SHARING_RULES
    from ..sweep import SweepGrid

    a = p.add_argument_group("muscle arrangement")
    _add_choice(
        a,
        "--arrangement",
        ARRANGEMENTS,
        field_default(SweepGrid, "arrangement"),
        "the paper's four push-pull muscles (single), a tension-only extensor and flexor per joint "
        "(antagonist), or those plus two bi-articular muscles per leg (biarticular)",
    )
    _add_choice(
        a,
        "--sharing",
        SHARING_RULES,
        None,
        "how torques are shared among the muscles: min sum T^2 (min-tension2), min muscle-end work "
        "(min-work), or min sum T^2 over each whole phase with every tension-only contractile element "
        f"pulling (pull-only; depends on the Hill parameters); when not given: {field_default(SweepGrid, 'sharing')}; "
        "the single arrangement has one solution",
    )


def _add_anchor_option(group) -> None:
    from ..params import ANCHORS, GaitParams

    _add_choice(
        group,
        "--anchor",
        ANCHORS,
        None,  # None tells --physical that no anchor was asked for
        f"what follows the template in stance: the hip (the paper; default: {field_default(GaitParams, 'anchor')}) "
        "or the multibody COM",
    )


def _add_leg_reference_option(group) -> None:
    from ..params import LEG_REFERENCES, GaitParams

    _add_choice(
        group,
        "--leg-reference",
        LEG_REFERENCES,
        None,  # None tells --physical that none was asked for
        "what the template's touch-down leg (r0, theta0) measures: the toe to the anchored point "
        f"(anchor, the default: {field_default(GaitParams, 'leg_reference')}) or to the hip whatever the anchor "
        "(hip: with --anchor com the hip-anchored plan's touch-down hip and knee flexion; --physical's)",
    )


def _add_torso_option(group, free: bool) -> None:
    from ..params import TORSOS, GaitParams

    _add_choice(
        group,
        "--torso",
        TORSOS,
        None,  # None tells --physical that none was asked for
        "the torso held level by an external torque (held, the paper's; default: "
        f"{field_default(GaitParams, 'torso')}) "
        "or its pitch free, planned so the body keeps its angular momentum (free: --anchor com only"
        + ("; --physical's)" if free else "; not for this command, which runs the held torso's model)"),
    )
    group.set_defaults(free_torso=free)


def _add_samples_options(group) -> None:
    """--samples and --pmb-samples."""
    from ..params import Sampling

    group.add_argument("--samples", type=int, default=field_default(Sampling, "samples"), help="samples per phase")
    group.add_argument(
        "--pmb-samples",
        type=_pmb_samples,
        default=field_default(Sampling, "pmb_samples"),
        metavar="N|samples",
        help="samples of the template stance for COT_PMB, independent of --samples; 'samples': the same as --samples",
    )


def _add_urdf_option(p) -> None:
    p.add_argument("--urdf", default=None, help="robot model (default: the shipped biped5.urdf)")


# the option groups of one gait's axes, by the owner of the axis (biped_hill.space.OWNERS)
_GAIT_GROUPS = {
    "gait": "gait (the paper's units; defaults are its optimum)",
    "geometry": "gait (the paper's units; defaults are its optimum)",
    "template": "template at touch-down (SI, theta0 in degrees; defaults: TemplateParams)",
    "hill": "Hill muscle (SI units; defaults are the paper's Table 1)",
}


def _axis_groups(p, titles: dict) -> dict:
    """One argument group per distinct title, in the order of ``titles``; owner -> group."""
    groups: dict = {}
    for title in titles.values():
        groups[title] = groups.get(title) or p.add_argument_group(title)
    return {owner: groups[title] for owner, title in titles.items()}


def _add_gait_options(p: argparse.ArgumentParser, free_torso: bool = True) -> None:
    """One gait's parameters (gait, verify, replay, optimize): one option per axis of
    :data:`biped_hill.space.AXES`, a single value in its display unit, default the dataclass's.
    ``free_torso``: whether the command runs ``--torso free`` (and --physical implies it)."""
    from .. import space

    groups = _axis_groups(p, _GAIT_GROUPS)
    for a in space.AXES:
        groups[a.owner].add_argument(
            a.flag, *ALIASES.get(a.flag, ()), type=float, default=a.shown(a.default()), metavar=a.metavar, help=a.help
        )
    _add_speed_option(groups["template"])
    _add_convention_option(groups["hill"])
    _add_slack_options(groups["hill"])
    _add_anchor_option(groups["gait"])
    _add_leg_reference_option(groups["gait"])
    _add_torso_option(groups["gait"], free_torso)
    _add_physical_options(p)
    s = p.add_argument_group("numerics and model")
    _add_samples_options(s)
    _add_urdf_option(s)
    p.add_argument(
        "--params",
        metavar="FILE",
        default=None,
        help="the gait's inputs from a file the package wrote (compare's optima/*.json, optimize --json, "
        "optimum.json); they replace the options above (a file's missing fields keep the options', but "
        "a sweep's optimum.json records its body and slack rule only when not the defaults: there an "
        "absent one is the default); not with --speed: the file fixes the gait and its speed. A compare "
        "record's gait is judged as compare judged it, by its actuation's rules",
    )


# the Hill options: flag, HillParams field, metavar, help (read from the declaration)
HILL_OPTIONS = tuple((a.flag, a.field, a.metavar, a.help) for a in _space.axes_of("hill"))
# the spellings of before the one-spelling rule, still accepted
ALIASES = {"--x-a0": ("--xa0",), "--free-x-a0": ("--free-xa0",)}


def _pmb_samples(text: str):
    """--pmb-samples: a number, or 'samples' for the same as --samples (None in Sampling)."""
    if text == "samples":
        return None
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected an integer or 'samples'") from None


def _add_physical_options(p: argparse.ArgumentParser) -> None:
    from ..params import PHYSICAL, FeasibilityRules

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
    mu = field_default(FeasibilityRules, "mu")
    g.add_argument("--mu", type=float, default=mu, help="friction coefficient of the strict rules")
    g.add_argument(
        "--max-strain",
        type=float,
        default=field_default(FeasibilityRules, "max_strain"),
        help="largest tendon strain of the strict rules",
    )
    g.add_argument(
        "--max-fibre-strain",
        type=float,
        default=field_default(FeasibilityRules, "max_fibre_strain"),
        help="largest magnitude of the fibre strain (x_a - x_a0) / x_a0 of the strict rules",
    )
    g.add_argument(
        "--physical",
        action="store_true",
        help=f"preset: --anchor {PHYSICAL['anchor']} --clearance {PHYSICAL['clearance']:g} --strict "
        f"(and --slack {PHYSICAL_SLACK} on the commands of one gait; a given --clearance or --slack is kept; "
        "for gait, optimize and sweep also --leg-reference hip and --torso free, for verify and replay "
        "--leg-reference hip; reproduce's sweeps plan the paper's body)",
    )


def _physical_inputs(args):
    """(anchor, clearance, FeasibilityRules) from the options, with the --physical preset applied."""
    from ..params import PHYSICAL, FeasibilityRules, GaitParams, check_range

    anchor, clearance, strict = args.anchor or field_default(GaitParams, "anchor"), args.clearance, args.strict
    if args.physical and args.anchor == "hip":
        raise BipedHillError("--physical plans with the COM anchor: it cannot be combined with --anchor hip")
    if args.physical:
        anchor, strict = PHYSICAL["anchor"], PHYSICAL["strict"]
        clearance = PHYSICAL["clearance"] if clearance is None else clearance
    if clearance is not None:
        clearance = check_range("clearance", clearance, 0.0, 1.0, lo_open=False, unit="m")
    return (
        anchor,
        clearance,
        FeasibilityRules(strict=strict, mu=args.mu, max_strain=args.max_strain, max_fibre_strain=args.max_fibre_strain),
    )


def _body_inputs(args) -> dict:
    """GaitParams' leg_reference and torso from the options: --physical implies the upright
    posture (leg_reference "hip") and, where the command runs it, the free torso."""
    from ..params import PHYSICAL_BODY, GaitParams

    physical = getattr(args, "physical", False)
    free_ok = getattr(args, "free_torso", True)
    leg_reference = args.leg_reference or (
        PHYSICAL_BODY["leg_reference"] if physical else field_default(GaitParams, "leg_reference")
    )
    torso = getattr(args, "torso", None)
    if torso == "free" and not free_ok:
        raise BipedHillError(
            "--torso free: this command runs the held torso's model only (gait and optimize plan it free)"
        )
    torso = torso or (PHYSICAL_BODY["torso"] if physical and free_ok else field_default(GaitParams, "torso"))
    return {"leg_reference": leg_reference, "torso": torso}


def _gait_inputs(args):
    """Validated parameter objects from the gait options."""
    from ..params import GaitParams, Geometry, HillParams, Sampling, check_real

    anchor, clearance, rules = _physical_inputs(args)
    point = {}  # each axis's value, SI (an angle given in degrees)
    for a in _space.AXES:
        point[a.name] = a.si(check_real(a.name, getattr(args, a.name), a.display_unit))
    slack = args.slack or (PHYSICAL_SLACK if args.physical else field_default(HillParams, "slack"))
    base_hill = HillParams(convention=args.hill_convention, slack=slack, tendon_strain=args.tendon_strain)
    gait, geometry, hill = _space.apply(
        point,
        GaitParams(anchor=anchor, clearance=clearance, **_body_inputs(args)),
        Geometry(),
        base_hill,
    )
    sampling = Sampling(samples=args.samples, pmb_samples=args.pmb_samples)
    return dict(gait=_gait_at_speed(args, gait, sampling), geometry=geometry, hill=hill, sampling=sampling, rules=rules)


# ---------------------------------------------------------------------------- --speed (issue 26)
def _add_speed_option(group, where: str = "") -> None:
    group.add_argument(
        "--speed",
        type=float,
        default=None,
        metavar="M/S",
        help="average forward running speed (step length over step time): sets xd0, the other template "
        f"fields fixed{where}; not with --xd0",
    )


def _check_speed(args) -> float | None:
    """--speed (m/s) or None; refused with a given --xd0 (it sets xd0), before any work."""
    from ..checks import check_range

    if getattr(args, "speed", None) is None:
        return None
    xd0_axis = isinstance(getattr(args, "xd0", None), list)  # sweep and reproduce: an xd0 axis was given
    if xd0_axis or "xd0" in getattr(args, "given", ()):
        raise BipedHillError("--speed sets xd0: it cannot be combined with --xd0 (give one of them)")
    return check_range("speed", args.speed, 0.0, None, unit="m/s")


def _gait_at_speed(args, gait, sampling):
    """The gait with the xd0 of --speed (biped_hill.speed.at_speed; the model of --urdf), or as given."""
    speed = _check_speed(args)
    if speed is None:
        return gait
    from ..model import load_robot
    from ..speed import at_speed

    return at_speed(speed, robot=load_robot(getattr(args, "urdf", None)), params=gait, sampling=sampling)


# ---------------------------------------------------------------------------- the grid of sweep and reproduce
MAX_AXIS_VALUES = 1_000_000  # values of one grid axis from START:STOP:NUM


def _grid_help(a) -> str:
    """The sweep's help of axis ``a``: its default values, or the template's value it keeps when not given."""
    if a.swept:
        return f"{a.grid_help or a.help} (default: {' '.join(f'{a.shown(v):g}' for v in a.grid)})"
    return f"{a.help} values, {a.display_unit} (default: not swept, {a.shown(a.default()):g})"


# the grid options, one per axis of the declaration: flag, args destination, SweepGrid field, metavar, help
GRID_OPTIONS = tuple((a.flag, a.name, a.name, a.metavar, _grid_help(a)) for a in _space.AXES)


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
    """The grid, numerics and output options of sweep and reproduce."""
    g = p.add_argument_group("grid (values or START:STOP:NUM; defaults: the paper's 108 gaits, Table 1 muscle)")
    for flag, _, _, unit, what in GRID_OPTIONS:
        g.add_argument(flag, *ALIASES.get(flag, ()), nargs="+", type=_grid_values, metavar=unit, help=what)
    _add_speed_option(g, " (each template point of --zd0/--r0/--theta0 solves its own)")
    _add_convention_option(g)
    _add_slack_options(g, physical=False)  # the physical sweep keeps the paper's slack rule unless told
    _add_anchor_option(g)
    _add_physical_options(p)
    s = p.add_argument_group("numerics")
    _add_samples_options(s)
    s.add_argument("--jobs", type=int, default=None, help="worker processes (default: by work size, up to all cores)")
    s.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="run on Dask: 'local' starts a LocalCluster of --jobs workers, or a scheduler address",
    )
    p.add_argument("--out", metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--json", action="store_true", help="print one JSON object: the optimum and the counts")


def _grid_from(args):
    """(SweepGrid, Sampling) from the grid options (angles in degrees; the grid's defaults where none is given)."""
    from ..params import Sampling
    from ..sweep import SweepGrid

    values = {}
    for _, attr, field_name, _, _ in GRID_OPTIONS:
        given = getattr(args, attr)
        if given is not None:
            values[field_name] = [v for chunk in given for v in chunk]
    muscles = dict(arrangement=getattr(args, "arrangement", field_default(SweepGrid, "arrangement")))
    muscles["sharing"] = getattr(args, "sharing", None) or field_default(SweepGrid, "sharing")
    muscles["slack"] = args.slack or field_default(SweepGrid, "slack")
    muscles["tendon_strain"] = args.tendon_strain
    return SweepGrid.from_degrees(**values, hill_convention=args.hill_convention, **muscles), Sampling(
        samples=args.samples, pmb_samples=args.pmb_samples
    )


def _add_tendon_option(p) -> None:
    """--tendon: the tendon rule of the arrangement's muscles (biped_hill.actuation.tendons)."""
    from ..actuation import TENDON_RULES

    _add_choice(
        p,
        "--tendon",
        TENDON_RULES,
        "table1",
        "each muscle's tendon stiffness: " + "; ".join(f"{k}: {v}" for k, v in TENDON_RULES.items()),
    )
