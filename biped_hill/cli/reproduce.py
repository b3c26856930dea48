"""``biped-hill reproduce``: the paper's study (sweeps, optimum, verification, figures, report), resumable."""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

from ..drawer import DPI
from ..errors import BipedHillError
from ..jsonio import dumps
from ..paper import PAPER
from .options import (
    _add_arrangement_options,
    _add_cost_options,
    _add_grid_options,
    _add_urdf_option,
    _check_speed,
    _cost_inputs,
    _grid_from,
    _physical_inputs,
)
from .output import _add_figure_options, _progress
from .sweep import _check_resume_options, _final_files, _print_sweep

# the subcommand as ``biped-hill --help`` lists it
NAME = "reproduce"
HELP = "the paper's study: sweep, optimum, verification, figures 6-12, report"
DESCRIPTION = "Reproduce the study: sweep, optimum, its verification, figures and the report."


REPRODUCE_FILES = ("sweep.nc", "sweep.csv", "report.md", "report.html", "optimum.json")


def _reproduction_complete(out: Path) -> bool:
    """Every file of a reproduction is there and no sweep checkpoint is left."""
    from ..sweep import PARTIAL

    if any(out.glob(f"{PARTIAL}*/manifest.json")) or not all((out / n).is_file() for n in REPRODUCE_FILES):
        return False
    # the other anchor, both anchors under the other convention, and the physical preset
    return len(list(out.glob("sweep_*.nc"))) >= 4


def _recorded_checkpoint(out: Path) -> dict | None:
    """The main study's parameters from the first sweep checkpoint in ``out`` (a comparison sweep's
    mapped back to the main anchor and convention), or None."""
    from ..params import HILL_CONVENTIONS
    from ..reproduce import convention_suffix
    from ..sweep import PARTIAL, sweep_from_manifest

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
    return None


def _recorded_sweep_file(out: Path) -> dict:
    """The main study's parameters from its finished sweep.nc's attributes."""
    from ..params import FeasibilityRules, Sampling
    from ..sweep import SweepGrid, read_netcdf

    attrs = read_netcdf(out / "sweep.nc").attrs  # the sweeps finished: the rest again, from them
    urdf = attrs.get("urdf")
    recorded = {
        "grid": SweepGrid.from_dict(json.loads(attrs["grid"])),
        "sampling": Sampling(**json.loads(attrs["sampling"])),
        "anchor": attrs["anchor"],
        "urdf": None if urdf is None or urdf.startswith("biped5 (package data)") else urdf,
    }
    if "clearance" in attrs:
        recorded["clearance"] = json.loads(attrs["clearance"])
    if "rules" in attrs:
        recorded["rules"] = FeasibilityRules(**json.loads(attrs["rules"]))
    if "speed" in attrs:
        recorded["speed"] = float(attrs["speed"])
    if recorded["urdf"] is not None and not Path(recorded["urdf"]).is_file():
        raise BipedHillError(f"{out / 'sweep.nc'}: the reproduction's robot model {recorded['urdf']} no longer exists")
    return recorded


def _recorded_reproduction(out: Path) -> dict | None:
    """The main study's parameters of an interrupted reproduction in ``out``: from its main sweep's
    checkpoint, else from a comparison sweep's (mapped back to the main anchor and convention), else
    from the finished main sweep's file; None when there is none of them (or it is complete)."""
    recorded = _recorded_checkpoint(out)
    if recorded is not None:
        return recorded
    if not (out / "sweep.nc").is_file() or _reproduction_complete(out):
        return None
    return _recorded_sweep_file(out)


def _study(args) -> dict | None:
    """The folder and the study's parameters: recorded (--resume) or from the options; None when
    the reproduction to resume is complete."""
    from ..files import check_output_dir, remove_stale_temporaries
    from ..sweep import PARTIAL

    if args.resume:
        out = Path(args.resume)
        recorded = _recorded_reproduction(out)
        if recorded is None and _reproduction_complete(out):
            return None
        if recorded is None:
            raise BipedHillError(f"{out}: no reproduction to resume (no {PARTIAL}/manifest.json, no sweep.nc)")
        _check_resume_options(args, recorded)
        study = {k: recorded.get(k) for k in ("grid", "sampling", "anchor", "clearance", "rules", "urdf", "speed")}
        study.update({k: recorded[k] for k in ("costs", "cost", "cost_level") if k in recorded})
        study["out"] = check_output_dir(out, "--resume")
        remove_stale_temporaries(study["out"])
        remove_stale_temporaries(study["out"] / "figures")
        return study
    grid, sampling = _grid_from(args)
    if not args.out:
        raise BipedHillError("reproduce needs --out DIR (or --resume DIR)")
    anchor, clearance, rules = _physical_inputs(args)
    costs = _cost_inputs(args)
    speed = _check_speed(args)
    from ..model import load_robot

    load_robot(args.urdf)  # a bad model is refused before anything is created or computed
    out = check_output_dir(args.out, "--out")
    study = dict(
        grid=grid, sampling=sampling, anchor=anchor, clearance=clearance, rules=rules, urdf=args.urdf, out=out, **costs
    )
    if speed is not None:
        study["speed"] = speed
    return study


def _print_reproduction(rep, out: Path) -> None:
    """The text output: the sweep, the optimum gait against the paper's, the verification's verdicts."""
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
            f"{n} {'tracks the plan until contact' if lv.tracks_plan else 'does NOT track the plan'}, "
            f"{'lands on the plan' if lv.lands_on_plan else 'does not land on the plan'} "
            f"(max angle error {worst[n]:.1e} rad)"
            for n, lv in rep.verification.levels.items()
        ]
        print("verification of the optimum: " + ", ".join(verdicts))
    print(f"report: {rep.files['report_html']} and {rep.files['report_md']}")


def _cmd_reproduce(args) -> int:
    from ..files import check_output_dir
    from ..reproduce import reproduce
    from ..sweep import PARTIAL

    study = _study(args)
    if study is None:
        print(f"biped-hill: the reproduction in {Path(args.resume)} is complete (report.html); nothing to resume")
        return 0
    out = study.pop("out")
    check_output_dir(out / "figures", "--out")
    _final_files(out, REPRODUCE_FILES)
    try:  # the figures need the optional extra: say so before the sweeps, not after
        import matplotlib  # noqa: F401
    except ImportError:
        raise BipedHillError("reproduce needs matplotlib: pip install 'biped_hill[plot]'") from None
    figures = dict(fig_format=args.fig_format or "png", dpi=args.dpi)
    rep = reproduce(out, jobs=args.jobs, progress=_progress(args), scheduler=args.scheduler, **study, **figures)
    kept = sorted(f.parent.name for f in out.glob(f"{PARTIAL}*/manifest.json"))
    if kept:  # reproduce keeps a sweep's checkpoint only when gaits failed for the machine's reasons
        print(
            f"biped-hill: some gaits failed for a reason outside the model (see the error column); their "
            f"checkpoints are kept in {', '.join(kept)}: fix it and run biped-hill reproduce --resume {out}",
            file=sys.stderr,
        )
    status = 1 if kept else 0
    if args.json:
        from ..sweep import optimum_dict

        obj = optimum_dict(rep.sweep)
        obj["verification_passed"] = None if rep.verification is None else rep.verification.passed
        obj["files"] = {k: str(v) for k, v in rep.files.items()}
        print(dumps(obj))
        return status
    _print_reproduction(rep, out)
    return status


def add_options(p) -> None:
    """The options of ``biped-hill reproduce``."""
    _add_grid_options(p)
    _add_arrangement_options(p)
    _add_urdf_option(p)
    _add_cost_options(p, "whose least cost among the main sweep's feasible gaits is the study's optimum")
    p.add_argument(
        "--resume", metavar="DIR", help="finish the interrupted reproduction in DIR (its parameters are kept)"
    )
    _add_figure_options(p, DPI, "the figures (pdf or svg: also written beside the PNGs, which the report shows)")
    p.set_defaults(func=_cmd_reproduce)
