"""Benchmark: the 108-gait sweep (plans shared, muscle layer vectorized) against a naive
baseline (every gait from scratch, one after another), both measured in this run.

    python scripts/bench_sweep.py [--samples N] [--jobs J] [--repeat R]

Prints the wall times, the dynamics-solve counts and the ratio; the start-up of the whole
``biped-hill sweep`` command is timed too (a subprocess).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time


def _best(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--samples", type=int, default=400)
    p.add_argument("--jobs", type=int, default=None)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--no-command", action="store_true", help="skip timing the biped-hill sweep command")
    args = p.parse_args(argv)

    import itertools

    from biped_hill.gait import run_gait
    from biped_hill.model import load_robot
    from biped_hill.params import GaitParams, Geometry, HillParams, Sampling
    from biped_hill.sweep import SweepGrid, run_sweep

    grid = SweepGrid()
    sampling = Sampling(samples=args.samples)
    robot = load_robot()

    def naive():
        for tk, l_ex, k, h in itertools.product(grid.theta_knee, grid.l_ex, grid.theta_ex_knee, grid.theta_ex_hip):
            run_gait(
                GaitParams.from_degrees(tk), Geometry.from_degrees(l_ex, k, h), HillParams(), sampling, robot=robot
            )

    run_sweep(grid, sampling, jobs=args.jobs)  # warm-up (imports, first fork)
    t_sweep = _best(lambda: run_sweep(grid, sampling, jobs=args.jobs), args.repeat)
    t_serial = _best(lambda: run_sweep(grid, sampling, jobs=1), args.repeat)
    t_naive = _best(naive, 1)
    print(f"108-gait sweep, {args.samples} samples per phase")
    print(f"  naive baseline (108 plans + dynamics solves, serial): {t_naive:8.3f} s")
    print(
        f"  sweep, jobs=1 (4 dynamics solves, vectorized muscles): {t_serial:8.3f} s   ratio {t_naive / t_serial:6.1f}x"
    )
    print(
        f"  sweep, jobs={args.jobs or 'all'}:                                  {t_sweep:8.3f} s   "
        f"ratio {t_naive / t_sweep:6.1f}x"
    )
    if not args.no_command:
        with tempfile.TemporaryDirectory() as out:
            cmd = [sys.executable, "-m", "biped_hill.cli", "sweep", "--out", out, "--samples", str(args.samples)]
            t_cmd = _best(lambda: subprocess.run(cmd, check=True, capture_output=True), args.repeat)
            t_py = _best(lambda: subprocess.run([sys.executable, "-c", "pass"], check=True), args.repeat)
        print(
            f"  whole `biped-hill sweep` command, start-up included:  {t_cmd:8.3f} s "
            f"(bare interpreter start {t_py:.3f} s)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
