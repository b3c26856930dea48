"""``biped-hill compare``: which actuation costs least at each running speed (gait and actuation
parameters optimized together), to compare.nc / compare.csv / figures / report / optima."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

NAME = "compare"
HELP = "which actuation costs least at each running speed (gait and actuation optimized together)"
DESCRIPTION = (
    "For every speed and actuation, find the cheapest feasible gait and actuation parameters together "
    "(under the physical preset's strict rules) and compare them with human running."
)
CHECKPOINT = "checkpoint"


def _speeds(text: str) -> list[float]:
    from .options import _grid_values

    return _grid_values(text)


def _spec(args):
    from dataclasses import replace

    from ..compare.cooptimize import Setting
    from ..compare.run import CompareSpec
    from ..params import Sampling

    setting = Setting()
    setting = replace(setting, sampling=Sampling(samples=args.samples))
    if args.max_strain is not None or args.max_fibre_strain is not None or args.mu is not None:
        rules = setting.rules
        rules = replace(
            rules,
            **{
                k: v
                for k, v in (
                    ("mu", args.mu),
                    ("max_strain", args.max_strain),
                    ("max_fibre_strain", args.max_fibre_strain),
                )
                if v is not None
            },
        )
        setting = replace(setting, rules=rules)
    defaults = CompareSpec()
    speeds = defaults.speeds if args.speeds is None else tuple(v for chunk in args.speeds for v in chunk)
    return CompareSpec(
        speeds=speeds,
        actuations=defaults.actuations if args.actuations is None else tuple(args.actuations),
        cost=args.cost,
        setting=setting,
        seed=args.seed,
        maxiter=args.maxiter,
        popsize=args.popsize,
        polish=args.polish,
        verify=not args.no_verify,
        backward=not args.no_backward,
    )


def _progress(args):
    if args.quiet:
        return None

    def show(k, n, rec):
        per = (rec.get("costs_per_kg_m") or {}).get(rec["cost_model"], {}).get(rec["level"])
        what = f"{per:.3f} J/(kg m)" if rec["found"] and per is not None else "none found"
        print(
            f"compare: {k}/{n} {rec['actuation']} at {rec['speed']:g} m/s: {what} "
            f"({rec['evaluations']} evaluations, {rec['seconds']:.1f} s)",
            file=sys.stderr,
        )

    return show


def write_outputs(spec, done: dict, out: Path, elapsed: float) -> dict:
    """Every file of the comparison from its records; the files by name."""
    import csv
    import io

    from ..compare.run import (
        HUMAN_BAND,
        HUMAN_SOURCE,
        column_units,
        compare_dataset,
        is_task_name,
        ordered,
        record_rows,
        task_name,
    )
    from ..figures.compare import fig_cost_speed
    from ..files import atomic_write
    from ..report.compare import compare_blocks, write_compare_report
    from ..sweep import write_netcdf
    from .output import _save_figure

    files = {}
    records = ordered(spec, done)
    rows = record_rows(spec, done)
    files["nc"] = write_netcdf(compare_dataset(spec, done), out / "compare.nc")
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    text = buf.getvalue()
    files["csv"] = atomic_write(out / "compare.csv", lambda p: Path(p).write_text(text))
    optima = out / "optima"
    optima.mkdir(exist_ok=True)
    names = set()
    for rec in records:
        name = task_name(rec["index"], rec["actuation"])
        names.add(f"{name}.json")
        body = json.dumps(rec, indent=1, allow_nan=False) + "\n"
        atomic_write(optima / f"{name}.json", lambda p, b=body: Path(p).write_text(b))
    for old in optima.glob("*.json"):  # an earlier comparison's optima (--force): only the files it named
        if old.name not in names and is_task_name(old.stem):
            old.unlink()
    figs = out / "figures"
    figs.mkdir(exist_ok=True)
    fig = fig_cost_speed(rows, HUMAN_BAND, HUMAN_SOURCE)
    _save_figure(fig, figs / "cost_speed.png", 120)
    files["figure"] = figs / "cost_speed.png"
    md, page = write_compare_report(
        out, compare_blocks(spec, rows, records, figs / "cost_speed.png", HUMAN_BAND, HUMAN_SOURCE)
    )
    files["report_md"], files["report_html"] = md, page
    from .. import __version__

    meta = {
        "spec": spec.to_dict(),
        "columns": list(rows[0]),
        "units": column_units(spec),
        "human_band_J_per_kg_m": list(HUMAN_BAND),
        "human_source": HUMAN_SOURCE,
        "optima": [f"optima/{task_name(r['index'], r['actuation'])}.json" for r in records],
        "version": __version__,
    }
    body = json.dumps(meta, indent=1, allow_nan=False) + "\n"
    files["json"] = atomic_write(out / "compare.json", lambda p: Path(p).write_text(body))
    return {k: str(v) for k, v in files.items()}


def _cmd_compare(args) -> int:
    from ..compare.run import TASKS, run_compare
    from ..errors import BipedHillError
    from ..files import check_output_dir
    from ..sweep.engine import check_jobs
    from .output import _configure_logging  # noqa: F401 (logging is set by main)

    spec = _spec(args)  # bad options are refused before anything is created
    check_jobs(args.jobs)
    out = check_output_dir(args.out, "--out")
    if not (args.resume or args.force):
        if (out / "compare.nc").exists():
            raise BipedHillError(f"{out / 'compare.nc'}: exists; pass --force to replace it or --resume to finish it")
        saved = sorted((out / CHECKPOINT / TASKS).glob("*.json"))
        if saved:  # an interrupted comparison: its finished tasks are not thrown away unasked
            raise BipedHillError(
                f"{out / CHECKPOINT}: holds {len(saved)} finished task(s) of an unfinished comparison; "
                "pass --resume (with the same options) to finish it or --force to start again"
            )
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    try:
        done = run_compare(
            spec,
            out / CHECKPOINT,
            jobs=1 if args.jobs is None else args.jobs,
            scheduler=args.scheduler,
            resume=args.resume,
            progress=_progress(args),
        )
    except KeyboardInterrupt:
        print(
            f"biped-hill: interrupted; resume with: biped-hill compare --resume --out {out} (and the same options)",
            file=sys.stderr,
        )
        return 130
    files = write_outputs(spec, done, out, time.perf_counter() - t0)
    if not args.quiet:
        print(f"comparison written to {out} ({', '.join(Path(f).name for f in files.values())})")
    return 0


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of ``biped-hill compare``."""
    from ..compare.actuations import ACTUATIONS
    from ..compare.cooptimize import DEFAULT_SAMPLES
    from ..compare.run import CompareSpec
    from ..costs import COST_MODELS

    d = CompareSpec()
    rules = d.setting.rules  # the strict rules' defaults, as the comparison uses them
    p.add_argument(
        "--speeds",
        nargs="+",
        type=_speeds,
        default=None,  # None: CompareSpec's (2:5:7), shown in its own words
        metavar="M/S",
        help="average running speeds, values or START:STOP:NUM "
        f"(default: {d.speeds[0]:g}:{d.speeds[-1]:g}:{len(d.speeds)})",
    )
    p.add_argument("--out", metavar="DIR", required=True, help="output folder (created if missing)")
    p.add_argument(
        "--actuations",
        nargs="+",
        choices=list(ACTUATIONS),
        default=None,  # None: every actuation
        metavar="NAME",
        help=f"actuations to compare (default: all: {', '.join(ACTUATIONS)})",
    )
    p.add_argument(
        "--cost",
        choices=list(COST_MODELS),
        default=None,
        help="the objective's cost model for every actuation (default: joule for the motors, margaria for the muscles)",
    )
    r = p.add_argument_group("rules (default: the physical preset: COM anchor, 2 cm clearance, strict rules)")
    r.add_argument("--physical", action="store_true", help="the physical preset (the default; accepted for clarity)")
    r.add_argument(
        "--mu", type=float, default=None, help=f"friction coefficient of the strict rules (default {rules.mu:g})"
    )
    r.add_argument(
        "--max-strain", type=float, default=None, help=f"largest tendon strain (default {rules.max_strain:g})"
    )
    r.add_argument(
        "--max-fibre-strain",
        type=float,
        default=None,
        help=f"largest fibre strain (default {rules.max_fibre_strain:g})",
    )
    s = p.add_argument_group("search (seeded, deterministic)")
    s.add_argument("--seed", type=int, default=d.seed, help="seed of the global stage")
    s.add_argument("--maxiter", type=int, default=d.maxiter, help="generations of differential evolution")
    s.add_argument("--popsize", type=int, default=d.popsize, help="population per variable")
    s.add_argument("--polish", type=int, default=d.polish, help="evaluations of the COBYLA polish")
    s.add_argument("--samples", type=int, default=DEFAULT_SAMPLES, help="samples per phase")
    s.add_argument("--no-verify", action="store_true", help="do not verify each optimum by forward dynamics")
    s.add_argument(
        "--no-backward",
        action="store_true",
        help="no backward pass (by default each speed then takes its upper neighbour's optimum where that "
        "is feasible and cheaper there)",
    )
    e = p.add_argument_group("engine")
    e.add_argument("--jobs", type=int, default=None, help="worker processes (default 1)")
    e.add_argument("--scheduler", metavar="ADDRESS", default=None, help="run on Dask: 'local' or a scheduler address")
    e.add_argument("--resume", action="store_true", help="finish an interrupted comparison in --out (same options)")
    e.add_argument("--force", action="store_true", help="replace an existing comparison in --out")
    p.set_defaults(func=_cmd_compare)
