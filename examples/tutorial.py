"""A tour of biped_hill in five steps: one gait, a sweep, an arrangement, a replay, the files.

    python examples/tutorial.py [--out DIR] [--samples N] [--quick]

Each step prints what it found. ``--quick`` (what the test suite runs, tests/test_examples.py)
sweeps two gaits instead of the paper's 108 and samples coarsely; the numbers then differ from
the paper's in the third digit, the steps are the same. Everything is written to ``--out``
(default ``tutorial-out``).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import biped_hill
from biped_hill import GaitParams, Geometry, HillParams, Sampling, SweepGrid


def one_gait(sampling: Sampling):
    """Step 1: the paper's optimum gait with Table 1's muscle, and whether the Hill muscle pays off."""
    result = biped_hill.run_gait(
        gait=GaitParams.from_degrees(theta_knee=84.0),  # swing-knee flexion, deg
        geometry=Geometry.from_degrees(l_ex=0.15, theta_ex_knee=175.0, theta_ex_hip=155.0),
        hill=HillParams(k1=1e3, k2=3e4, c1=10.0, x_a0=0.25),  # Table 1
        sampling=sampling,
    )
    s = result.summary
    verdict = "pays off" if s.cot_fh <= s.cot_f else "costs more"
    print(f"1. one gait: {result!r}")
    print(f"   COT_F {s.cot_f:.3f} (bare actuator), COT_Fh {s.cot_fh:.3f} (Hill muscle): the Hill muscle {verdict}")
    print(f"   feasible under the paper's rules: {s.feasible}; swing toe down to {s.min_swing_toe_height:+.3f} m")
    return result


def a_sweep(out: Path, sampling: Sampling, quick: bool):
    """Step 2: a sweep over the paper's grid (or two gaits), written as NetCDF, CSV and JSON."""
    grid = (
        SweepGrid.from_degrees(theta_knee=(66.0, 84.0), l_ex=(0.2,), theta_ex_knee=(165.0,), theta_ex_hip=(155.0,))
        if quick
        else SweepGrid()
    )
    from biped_hill.sweep import write_csv, write_netcdf

    sweep = biped_hill.run_sweep(grid, sampling, jobs=1)
    (out / "sweep").mkdir(exist_ok=True)
    files = [
        write_netcdf(sweep.dataset, out / "sweep" / "sweep.nc"),
        write_csv(sweep.dataset, out / "sweep" / "sweep.csv"),
    ]
    o = sweep.optimum
    print(f"2. a sweep: {sweep!r}")
    print(f"   optimum {o.point}: COT_F {o.cot_f:.3f}, COT_Fh {o.cot_fh:.3f}; files {[p.name for p in files]}")
    return sweep


def an_arrangement(sampling: Sampling):
    """Step 3: twelve tension-only muscles (bi-articular) on the same plan, two sharing rules."""
    robot = biped_hill.load_robot()  # one model, reused by both layers
    planned = biped_hill.plan_gait(GaitParams(), sampling, robot=robot)  # plan + dynamics once
    hill = HillParams(x_a0=0.05)  # these muscles are shorter than Table 1's free length
    print("3. an arrangement (biarticular, 12 muscles):")
    for sharing in ("min-tension2", "min-work"):
        r = biped_hill.muscle_layer(
            planned, hill=hill, sampling=sampling, robot=robot, arrangement="biarticular", sharing=sharing
        )
        s = r.summary
        print(f"   {sharing}: COT_F {s.cot_f:.3f}, COT_Fh {s.cot_fh:.3f}, joint COT {s.cot_joint:.3f}")


def a_replay(result, out: Path):
    """Step 4: the gait in a browser (a live Meshcat server, stopped on the way out whatever happens)
    and as a self-contained HTML page that plays offline."""
    from biped_hill.replay import MeshcatServer

    page = biped_hill.export_html(result, out / "gait.html")
    print(f"4. a replay: {page} plays offline in any browser")
    with MeshcatServer() as server:  # the context stops the server, also on an error or Ctrl-C
        frames = biped_hill.replay(result, server=server, wait_for_viewer=0, speed=4.0)  # prints the URL
    print(f"   played {len(frames.t)} frames; the server is stopped")


def the_files(out: Path, result):
    """Step 5: the files, read back with xarray and pandas."""
    import pandas as pd
    import xarray as xr

    from biped_hill.export import write_csv

    ds = biped_hill.gait_dataset(result)
    ds.to_netcdf(out / "gait.nc")
    write_csv(result, out / "gait.csv")
    with xr.open_dataset(out / "gait.nc") as gait:
        t1 = gait.tension.sel(muscle="muscle_1").sel(time=0.1, method="nearest").item()
        print(f"5. the files: gait.nc, T_1 at t = 0.1 s: {t1:.0f} N; inputs {gait.attrs['inputs'][:60]}...")
    with xr.open_dataset(out / "sweep" / "sweep.nc") as sweep:
        ok = sweep.feasible.values.sum()
        print(f"   sweep.nc: {sweep.COT_Fh.size} gaits, {ok} feasible; COT_Fh by theta_knee:")
        print("  ", sweep.COT_Fh.squeeze().to_series().round(3).to_dict())
    rows = pd.read_csv(out / "sweep" / "sweep.csv")
    table = pd.read_csv(out / "gait.csv")
    print(f"   sweep.csv: {len(rows)} rows, columns {list(rows.columns)[:6]}...; gait.csv: {len(table)} samples")
    return rows, table


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("tutorial-out"), help="folder for the files (created)")
    p.add_argument("--samples", type=int, default=400, help="samples per phase (the paper's study: 400)")
    p.add_argument("--quick", action="store_true", help="two gaits in the sweep instead of 108 (for the tests)")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    sampling = Sampling(samples=args.samples)
    result = one_gait(sampling)
    a_sweep(args.out, sampling, args.quick)
    an_arrangement(sampling)
    a_replay(result, args.out)
    rows, _ = the_files(args.out, result)
    assert math.isfinite(rows["COT_Fh"].min())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
