"""``biped-hill optimize``: the Hill parameters that minimize COT_Fh of one gait, and their sensitivity."""

from __future__ import annotations

import math
import sys
import warnings

from .. import __version__
from ..errors import BipedHillError, ParameterError
from ..jsonio import dumps
from ..units import degrees
from .options import ALIASES, _add_arrangement_options, _add_cost_options, _add_gait_options, _cost_inputs
from .output import _add_figure_options, _check_plot, _gait_work, _progress, _save_figure

# the subcommand as ``biped-hill --help`` lists it
NAME = "optimize"
HELP = "the muscle parameters that minimize COT_Fh of a gait, and their sensitivity"
DESCRIPTION = "Optimize the Hill parameters of a gait (differential evolution, then L-BFGS-B)."


def _rounded(value, digits: int = 4) -> str:
    """A number (or one per muscle) to ``digits`` significant digits, for the text output."""
    if isinstance(value, tuple | list):
        return "(" + ", ".join(f"{float(v):.{digits}g}" for v in value) + ")"
    return f"{float(value):.{digits}g}"


def _search_space(args):
    """The SearchSpace of the command's search options (k2's bounds checked, searched in log10)."""
    from ..optimize import SearchSpace
    from ..params import check_range

    k2_min = check_range("k2_min", args.k2_min, 0.0, None, unit="N/m")
    k2_max = check_range("k2_max", args.k2_max, 0.0, None, unit="N/m")
    return SearchSpace(
        k1=(0.0, args.k1_max),
        log10_k2=(math.log10(k2_min), math.log10(k2_max)),
        free_c1=args.free_c1,
        free_x_a0=args.free_x_a0,
        free_slack=args.free_slack,
        per_muscle=args.per_muscle,
        fh_max=args.fh_max,
        free_geometry=args.free_geometry,
        free_theta_knee=args.free_theta_knee,
        pull_only=args.pull_only,
        free_template=args.free_template,
        free=tuple(args.free or ()),
    )


# the seeds of the global search: scipy's differential_evolution seeds NumPy's legacy generator
SEED_RANGE = (0, 2**32 - 1)


def _check_seed(seed: int) -> None:
    if not SEED_RANGE[0] <= seed <= SEED_RANGE[1]:
        raise ParameterError("seed", seed, "must be an integer in [{}, {}]".format(*SEED_RANGE))


def _searched(robot, inputs, space, args, arrangement):
    """optimize_muscles of the command's options, once the gait is planned (a gait that can never
    be planned is refused in one line before the search); an error of the package that the
    search wraps (scipy's RuntimeError of a failing objective) is raised as itself."""
    from ..gait import plan_gait
    from ..optimize import optimize_muscles

    plan_gait(robot=robot, gait=inputs["gait"], sampling=inputs["sampling"])
    try:
        return optimize_muscles(
            robot=robot,
            gait=inputs["gait"],
            geometry=inputs["geometry"],
            hill=inputs["hill"],
            space=space,
            sampling=inputs["sampling"],
            seed=args.seed,
            maxiter=args.maxiter,
            popsize=args.popsize,
            progress=_progress(args),
            **arrangement,
        )
    except RuntimeError as exc:
        if isinstance(exc.__cause__, BipedHillError):
            raise exc.__cause__ from None
        raise


def _cmd_optimize(args) -> int:
    from ..model import load_robot
    from ..optimize import InertVariableWarning, MuscleEvaluator, inert_variables, sensitivity

    if args.speed is not None and (args.free_template or "xd0" in (args.free or ())):
        raise BipedHillError(
            "--speed fixes xd0: it cannot be combined with a searched xd0 (--free-template, --free xd0)"
        )
    inputs = _gait_work(args)
    _check_seed(args.seed)
    costs = _cost_inputs(args)
    space = _search_space(args)
    arrangement = dict(arrangement=args.arrangement, sharing=args.sharing, rules=inputs["rules"])
    _check_plot(args.plot, "--plot", args.fig_format)
    robot = load_robot(args.urdf)
    inert = dict(arrangement=args.arrangement, sharing=args.sharing, robot=robot)
    for why in inert_variables(space, inputs["hill"], costs["cost"], costs["cost_level"], **inert):  # one line each
        print(f"biped-hill optimize: warning: {why}", file=sys.stderr)
    with warnings.catch_warnings():  # instead of the library's warning
        warnings.simplefilter("ignore", InertVariableWarning)
        opt = _searched(robot, inputs, space, args, {**arrangement, **costs})
    if args.plot:
        from ..figures import fig_sensitivity

        ev = MuscleEvaluator(robot, inputs["gait"], inputs["geometry"], inputs["sampling"], **arrangement)
        _save_figure(fig_sensitivity(sensitivity(ev, inputs["hill"]), opt), args.plot, args.dpi)
    if args.json:
        obj = opt.to_dict(__version__)
        if args.speed is not None:
            obj["asked_speed"] = float(args.speed)
        print(dumps(obj))
        return 0
    _print_optimum(args, inputs, opt, opt.summary)
    if tuple(opt.objective) != ("work", "contractile"):
        print(f"minimized: cost model {opt.objective[0]} at the {opt.objective[1]} level, COT {opt.cost:.4f}")
    return 0


def _print_optimum(args, inputs, opt, strict) -> None:
    """The text output of ``biped-hill optimize``: the search, the optimum, its scores and verdicts."""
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
    template = {k: v for k, v in opt.to_dict().items() if k in _TEMPLATE_KEYS}
    if template:  # the searched template axes
        print("  template: " + ", ".join(f"{k.removesuffix('_deg')} = {v:.4g} {_unit(k)}" for k, v in template.items()))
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
    print(f"  arrangement {opt.arrangement} ({len(opt.muscles)} muscles), sharing {opt.sharing}")
    rules = "the strict rules" if inputs["rules"].strict else "the gait's rules"
    if strict.feasible:
        print(f"  feasible under {rules} at the optimum: yes")
    else:
        print(
            f"  no feasible optimum found under {rules} (every candidate the search scored was infeasible); "
            "at the best one: " + "; ".join(strict.infeasible_reasons)
        )
    if args.plot:
        print(f"  sensitivity figure written to {args.plot}")


def _unit(key: str) -> str:
    from .. import space

    return space.axis(key.removesuffix("_deg")).display_unit


def _template_keys() -> set:
    from .. import space

    return {a.name + ("_deg" if a.angle else "") for a in space.axes_of("template")}


_TEMPLATE_KEYS = _template_keys()


def _search_default(name: str):
    """The default of :func:`~biped_hill.optimize.optimize_muscles`' keyword ``name``."""
    import inspect

    from ..optimize import optimize_muscles

    return inspect.signature(optimize_muscles).parameters[name].default


def add_options(p) -> None:
    """The options of ``biped-hill optimize``."""
    _add_gait_options(p)
    from ..search import SearchSpace

    d = SearchSpace()  # the search's defaults, not retyped here
    span = lambda name, unit, shown=float: "[{:g}, {:g}] {}".format(*map(shown, getattr(d, name)), unit)  # noqa: E731
    o = p.add_argument_group("search")
    o.add_argument("--k1-max", type=float, default=d.k1[1], help=f"upper bound of k1, N/m (lower: {d.k1[0]:g})")
    o.add_argument(
        "--k2-min", type=float, default=10.0 ** d.log10_k2[0], help="lower bound of k2, N/m (searched in log10)"
    )
    o.add_argument("--k2-max", type=float, default=10.0 ** d.log10_k2[1], help="upper bound of k2, N/m")
    o.add_argument("--free-c1", action="store_true", help=f"also search c1 in {span('c1', 'N s/m')}")
    free_x_a0 = f"also search x_a0 in {span('x_a0', 'm')}"
    o.add_argument("--free-x-a0", *ALIASES["--free-x-a0"], action="store_true", help=free_x_a0)
    slack = f"also search tendon slack offsets in {span('slack', 'm')}"
    o.add_argument("--free-slack", action="store_true", help=slack)
    o.add_argument("--per-muscle", action="store_true", help="each muscle its own parameters")
    o.add_argument("--fh-max", type=float, default=d.fh_max, metavar="N", help="bound on the peak contractile force")
    o.add_argument("--free-geometry", action="store_true", help="also search L_ex and the extension angles")
    o.add_argument(
        "--free-theta-knee",
        action="store_true",
        help=f"also search theta_knee in {span('theta_knee', 'deg', degrees)}",
    )
    from .. import space

    template = space.axes_of("template")
    o.add_argument(
        "--free-template",
        action="store_true",
        help="also search the template at touch-down: "
        + ", ".join(
            f"{a.name} in [{a.shown(a.bounds[0]):g}, {a.shown(a.bounds[1]):g}] {a.display_unit}" for a in template
        )
        + " (a candidate that cannot be planned scores as infeasible)",
    )
    o.add_argument(
        "--free",
        nargs="+",
        choices=list(space.names()),
        metavar="AXIS",
        default=None,
        help="also search these axes by name, within their declared bounds (biped_hill.space.AXES: "
        + ", ".join(space.names())
        + ")",
    )
    o.add_argument(
        "--pull-only",
        action="store_true",
        help="with --arrangement antagonist|biarticular: penalize contractile elements of tension-only muscles "
        "that would push (F_h < 0), graded on the fraction of the step they push",
    )
    _add_arrangement_options(p)
    o.add_argument("--seed", type=int, default=_search_default("seed"), help="random seed of the global search")
    o.add_argument("--maxiter", type=int, default=_search_default("maxiter"), help="generations of the global search")
    o.add_argument("--popsize", type=int, default=_search_default("popsize"), help="population size factor")
    _add_cost_options(p, "to minimize (with the penalties)", extra=False)
    p.add_argument("--plot", metavar="FILE", help="write the sensitivity figure (a figure file)")
    _add_figure_options(p, 100, "--plot (default: its file name's ending; given: the name must end in it)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_optimize)
