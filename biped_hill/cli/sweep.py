"""``biped-hill sweep``: the grid of gaits to sweep.nc / sweep.csv, and its checks on ``--resume``.

A resumed sweep (or reproduction) keeps the parameters it recorded: an option given with
``--resume`` that would define a different sweep is refused (:func:`_check_resume_options`).
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import BipedHillError
from ..jsonio import dumps
from ..paper import PAPER
from .options import (
    GRID_OPTIONS,
    _add_arrangement_options,
    _add_cost_options,
    _add_grid_options,
    _add_leg_reference_option,
    _add_torso_option,
    _add_urdf_option,
    _body_inputs,
    _check_speed,
    _cost_inputs,
    _grid_from,
    _physical_inputs,
    field_default,
)
from .output import _progress

# the subcommand as ``biped-hill --help`` lists it
NAME = "sweep"
HELP = "the grid of gaits: F_max, COT_F, COT_Fh, feasibility, residuals"
DESCRIPTION = "Sweep gait, geometry and muscle parameters; write sweep.nc, sweep.csv and sweep.json."


# the options that define a sweep: a resumed sweep keeps the recorded ones
SWEEP_DEFINING = (
    *(attr for _, attr, _, _, _ in GRID_OPTIONS),
    "samples",
    "anchor",
    "hill_convention",
    "arrangement",
    "sharing",
    "slack",
    "tendon_strain",
    "pmb_samples",
    "clearance",
    "strict",
    "mu",
    "max_strain",
    "max_fibre_strain",
    "physical",
    "cost",
    "cost_level",
    "costs",
    "speed",
    "leg_reference",
    "torso",
)


def _recorded_body(d: dict) -> dict:
    """leg_reference and torso from ``d`` (a sweep's record), GaitParams' defaults where absent
    (a sweep records its body only when it is not the default)."""
    from ..params import GaitParams

    return {k: d.get(k, field_default(GaitParams, k)) for k in ("leg_reference", "torso")}


def _defining_values(grid, sampling, anchor, clearance, rules, urdf, speed=None, body=None, **costs) -> dict:
    """Each sweep-defining option's value (and the model's), to compare a resumed sweep's with."""
    return {
        **{attr: grid.to_dict().get(field_name) for _, attr, field_name, _, _ in GRID_OPTIONS},  # as given: deg
        "samples": sampling.samples,
        "anchor": anchor,
        "hill_convention": grid.hill_convention,
        "arrangement": grid.arrangement,
        "sharing": grid.sharing,
        "slack": grid.slack,
        "tendon_strain": grid.tendon_strain,
        "pmb_samples": sampling.pmb_samples,
        "clearance": clearance,
        "strict": rules,
        "mu": rules,
        "max_strain": rules,
        "max_fibre_strain": rules,
        "physical": (anchor, clearance, rules),
        "urdf": urdf,
        "speed": speed,
        **_recorded_body(body or {}),
        **costs,
    }


def _shown(value, spec: str = "g") -> str:
    """An option's value as the message shows it: numbers by ``spec`` ("g", or "r" for every digit);
    feasibility rules and the --physical preset's (anchor, clearance, rules) in words."""
    from ..params import FeasibilityRules

    def num(x) -> str:
        return repr(x) if spec == "r" else format(x, spec)

    if isinstance(value, FeasibilityRules):
        if not value.strict:
            return "(the paper's rules)"
        return f"(strict rules: mu {num(value.mu)}, max strain {num(value.max_strain)})"
    if isinstance(value, tuple) and len(value) == 3 and isinstance(value[2], FeasibilityRules):  # --physical
        anchor, clearance, rules = value
        where = "no clearance" if clearance is None else f"clearance {num(clearance)} m"
        return f"(anchor {anchor}, {where}, {_shown(rules, spec)[1:-1]})"
    if not isinstance(value, tuple):
        return str(value)
    return " ".join(num(x) for x in value)


def _check_resume_options(args, recorded: dict) -> None:
    """Refuse sweep-defining options that differ from the recorded sweep's (they would be ignored)."""
    given = args.given & (set(SWEEP_DEFINING) | {"urdf"})
    # --physical also implies the body (sweep plans it): checked after the options given
    implied = {"leg_reference", "torso"} - given if "physical" in given else set()
    if not given:
        return
    from ..params import FeasibilityRules

    grid, sampling = _grid_from(args)
    anchor, clearance, rules = _physical_inputs(args)  # the anchor is the given one whenever it was given
    urdf = None if getattr(args, "urdf", None) is None else str(Path(args.urdf).absolute())
    asked_costs = {"cost": args.cost, "cost_level": args.cost_level, "costs": tuple(getattr(args, "costs", ()))}
    had_costs = {
        "cost": recorded.get("cost", "work"),
        "cost_level": recorded.get("cost_level", "contractile"),
        "costs": tuple(recorded.get("costs", ())),
    }
    speed = getattr(args, "speed", None)
    body = _body_inputs(args) if hasattr(args, "leg_reference") else None  # reproduce plans the paper's body
    asked = _defining_values(grid, sampling, anchor, clearance, rules, urdf, speed, body, **asked_costs)
    had = _defining_values(
        recorded["grid"],
        recorded["sampling"],
        recorded["anchor"],
        recorded.get("clearance"),
        recorded.get("rules") or FeasibilityRules(),
        recorded["urdf"],
        recorded.get("speed"),
        _recorded_body(recorded),
        **had_costs,
    )
    for dest in sorted(given) + sorted(implied):
        if asked[dest] != had[dest]:
            flag = ("--physical's " if dest in implied else "") + "--" + dest.replace("_", "-")
            shown = [_shown(asked[dest]), _shown(had[dest])]
            if shown[0] == shown[1]:  # apart only beyond 6 digits: every digit
                shown = [_shown(asked[dest], "r"), _shown(had[dest], "r")]
            raise BipedHillError(
                f"{flag} {shown[0]} differs from the resumed sweep's {shown[1]}: "
                "--resume keeps the recorded parameters (omit the option, or start a new sweep with --out)"
            )


def _final_files(out: Path, names) -> None:
    """Check, before computing, that each final file of a run can replace what is there."""
    from ..files import resolve_target

    for name in names:
        resolve_target(out / name, "--out")


def _resumable(out: Path, folders) -> str | None:
    """Why ``out`` cannot be resumed: None if a checkpoint is there, else a message."""
    if any((out / f / "manifest.json").exists() for f in folders):
        return None
    return "complete" if (out / "sweep.nc").is_file() else "missing"


def _print_sweep(result, out_dir, extra_files=()) -> None:
    o = result.optimum
    print(
        f"biped-hill: {result.n_gaits} gaits, {result.n_feasible} feasible, {result.n_failed} failed, "
        f"computed in {result.elapsed:.2f} s"
    )
    if o is None:
        print("no feasible gait: no optimum")
    else:
        point = "theta_knee {:g} deg, L_ex {:g} m, theta_ex_knee {:g} deg, theta_ex_hip {:g} deg"
        from .. import space

        swept = "".join(f", {k} {v:g} {space.axis(k).display_unit}" for k, v in o.template_point.items())
        rule = "COT_Fh" if o.objective is None else f"COT_{o.objective[1]}_{o.objective[0]} {o.cost:.4f}"
        print(
            f"optimum (smallest {rule.split()[0]} among feasible gaits): {point.format(*o.point)}{swept}; "
            + ("" if o.objective is None else f"{rule}, ")
            + f"COT_F {o.cot_f:.4f} (paper {PAPER['cot_f']:g}), COT_Fh {o.cot_fh:.4f} (paper {PAPER['cot_fh']:g}), "
            f"F_max {o.f_max:.0f} N ({o.hill_convention} Hill convention)"
        )
        print("paper's optimum: " + point.format(*PAPER["optimum"]))
    print(f"written to {out_dir}: " + ", ".join(str(p.name) for p in extra_files))


def _resume(args):
    """(folder, SweepResult) of the resumed sweep in --resume, or (folder, None) if it is complete."""
    from ..files import check_output_dir, remove_stale_temporaries
    from ..sweep import PARTIAL, resume_sweep, sweep_from_manifest

    out = Path(args.resume)
    state = _resumable(out, (PARTIAL,))
    if state == "complete":
        return out, None
    if state == "missing":
        raise BipedHillError(f"{out}: no sweep to resume (no {PARTIAL}/manifest.json)")
    _check_resume_options(args, sweep_from_manifest(out / PARTIAL))
    check_output_dir(out, "--resume")
    _final_files(out, ("sweep.nc", "sweep.csv"))
    remove_stale_temporaries(out)
    return out, resume_sweep(out / PARTIAL, jobs=args.jobs, progress=_progress(args), scheduler=args.scheduler)


def _refuse_finished(out: Path, force: bool) -> None:
    """A folder that holds a finished sweep's files (and no checkpoint, which is for --resume or
    the same sweep) is written over only with --force."""
    from ..sweep import PARTIAL

    if force or (out / PARTIAL / "manifest.json").exists():
        return
    for name in ("sweep.nc", "sweep.csv", "sweep.json"):
        if (out / name).exists():
            raise BipedHillError(
                f"{out / name}: exists (a finished sweep); pass --force to replace it (or choose another --out)"
            )


def _start(args):
    """(folder, SweepResult) of a new sweep in --out."""
    from ..files import check_output_dir
    from ..sweep import PARTIAL, run_sweep

    if not args.out:
        raise BipedHillError("sweep needs --out DIR (or --resume DIR)")
    grid, sampling = _grid_from(args)
    anchor, clearance, rules = _physical_inputs(args)
    costs = _cost_inputs(args)
    speed = _check_speed(args)
    if speed is not None:  # an unreachable speed is refused before the folder is created
        _check_reachable(speed, grid, sampling, args.urdf, anchor, clearance, _body_inputs(args))
    out = check_output_dir(args.out, "--out")
    _final_files(out, ("sweep.nc", "sweep.csv", "sweep.json"))
    _refuse_finished(out, args.force)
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
        speed=speed,
        **_body_inputs(args),
        **costs,
    )
    return out, result


def _check_reachable(speed, grid, sampling, urdf, anchor, clearance, body: dict) -> None:
    """ParameterError (one line) when the sweep's template cannot run at ``speed``: run_sweep's own
    check (the xd0 it solves, about 30 ms), made before --out is created."""
    from ..params import TemplateParams
    from ..sweep.run import _template_at_speed
    from ..sweep.tasks import body_of

    _template_at_speed(speed, grid, TemplateParams(), sampling, urdf, anchor, clearance, body_of(**body))


def _write_sweep_files(result, out: Path) -> list[Path]:
    """sweep.nc, sweep.csv and its sidecar sweep.json; the checkpoint is kept if this fails."""
    from ..sweep import PARTIAL, SweepIncomplete, sidecar_path, write_csv, write_netcdf

    try:
        files = [write_netcdf(result.dataset, out / "sweep.nc"), write_csv(result.dataset, out / "sweep.csv")]
        files.append(sidecar_path(files[1]))
    except KeyboardInterrupt:
        raise SweepIncomplete(
            f"sweep interrupted while writing its files; every gait is kept in {out / PARTIAL}",
            0,
            result.n_gaits,
            out / PARTIAL,
            interrupted=True,
        ) from None
    except BipedHillError as exc:
        raise BipedHillError(
            f"{exc}; every gait is kept in {out / PARTIAL}: resume with biped-hill sweep --resume {out}"
        ) from None
    return files


def _cmd_sweep(args) -> int:
    from ..sweep import PARTIAL, optimum_dict, remove_checkpoint

    out, result = _resume(args) if args.resume else _start(args)
    if result is None:
        print(f"biped-hill: the sweep in {out} is complete (sweep.nc and sweep.csv); nothing to resume")
        return 0
    files = _write_sweep_files(result, out)
    if result.collapsed:  # what the gait count means: always said, -q or not
        from ..sweep import collapse_text

        print(f"biped-hill: {collapse_text(result.collapsed)}", file=sys.stderr)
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


def add_options(p) -> None:
    """The options of ``biped-hill sweep``."""
    _add_grid_options(p)
    body = p.add_argument_group("body (default: the paper's; --physical: the upright posture and the free torso)")
    _add_leg_reference_option(body)
    _add_torso_option(body, True)
    _add_arrangement_options(p)
    _add_urdf_option(p)
    _add_cost_options(p, "whose least cost among feasible gaits is the optimum")
    p.add_argument("--resume", metavar="DIR", help="finish the interrupted sweep in DIR (its parameters are kept)")
    p.add_argument("--force", action="store_true", help="replace the finished sweep's files in --out DIR")
    p.set_defaults(func=_cmd_sweep)
