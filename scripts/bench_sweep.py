"""Benchmark: the 108-gait sweep (plans shared, muscle layer vectorized) against the naive
baseline of scripts/bench.py (every gait from scratch, one after another), both measured in
this run, and the whole ``biped-hill sweep`` command with its start-up.

    python scripts/bench_sweep.py [--samples N] [--jobs J] [--repeat R] [--no-command]
"""

from __future__ import annotations

import argparse
import itertools
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench import best, line, naive_gait  # noqa: E402

from biped_hill.model import load_robot  # noqa: E402
from biped_hill.params import GaitParams, Geometry, Sampling  # noqa: E402
from biped_hill.sweep import SweepGrid, clear_caches, run_sweep  # noqa: E402


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--samples", type=int, default=100)
    p.add_argument("--jobs", type=int, default=None)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--no-command", action="store_true", help="skip timing the biped-hill sweep command")
    args = p.parse_args(argv)
    grid, sampling, robot = SweepGrid(), Sampling(samples=args.samples), load_robot()

    def sweep(jobs):
        clear_caches()
        return run_sweep(grid, sampling, jobs=jobs)

    sweep(args.jobs)  # warm-up (imports, first fork)
    t_sweep = best(lambda: sweep(args.jobs), args.repeat)
    t_serial = best(lambda: sweep(1), args.repeat)
    combos = itertools.product(grid.theta_knee, grid.l_ex, grid.theta_ex_knee, grid.theta_ex_hip)
    gaits = [(GaitParams(theta_knee=k), Geometry(l_ex, ek, eh)) for k, l_ex, ek, eh in combos]  # radians
    t_naive = best(lambda: [naive_gait(robot, g, geo, sampling) for g, geo in gaits], 1)
    print(f"108-gait sweep, {args.samples} samples per phase")
    line("sweep, default processes (4 dynamics solves, vectorized muscles)", t_sweep, t_naive, 0.1)
    line("sweep, 1 process", t_serial, t_naive)
    if not args.no_command:
        with tempfile.TemporaryDirectory() as out:
            cmd = [sys.executable, "-m", "biped_hill.cli", "sweep", "--out", out, "--samples", str(args.samples)]
            t_cmd = best(lambda: subprocess.run(cmd, check=True, capture_output=True), args.repeat)
        line("whole `biped-hill sweep` command, start-up included", t_cmd, None, 1.0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
