"""Benchmarks of biped_hill against a naive baseline measured in the same run.

    python scripts/bench.py [--samples N] [--fine N] [--jobs J] [--quick]

(a) one gait end to end (template shared), (b) the 108-gait sweep and the whole
``biped-hill sweep`` command, (c) a fine geometry sweep of about 10^5 gaits with its peak
memory, (d) the forward verification of one gait (both levels), (e) the whole paper
reproduction (``reproduce``) phase by phase, figures drawn in worker processes against the
same run drawing them one after another in this process, (f) issue 15's targets: the whole
default ``biped-hill sweep`` command against an independent vectorized NumPy implementation's
compute of the same 108 gaits (scripts/numpy_sweep.py, checked against run_sweep in the same
run), and 10^5 gaits through run_sweep on 2 cores (``--targets-only`` runs this section alone),
(g) issue 26's target: one gait with a new template and a new swing knee at the default samples,
stage by stage, against the same code path as it was before this round (scipy's dense output per
segment, a second Jacobian pass per stance sample) measured in the same run, the floor under it
(the Pinocchio calls one gait makes, alone, and with the template ODE), a population of gaits
sharing one template against each its own, and ``at_speed`` (``--gait-only`` runs it alone).

The naive baseline is what the code looked like before it was made fast: every gait from
scratch (its own template), the inverse dynamics as a plain Python loop over time
samples with one Pinocchio call and one small least-squares solve at a time, and one
muscle layer per geometry. For (c) the naive time is extrapolated from a few gaits.
Targets (2 cores, warm process): (a) <= 5 ms, (b) <= 0.1 s and the command <= 1 s,
(c) <= 10 s with peak memory <= 1 GB, (d) <= 2 s, (f) the command < 0.7x the NumPy compute and
10^5 gaits < 5 s.
"""

from __future__ import annotations

import argparse
import itertools
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np
import pinocchio as pin

from biped_hill.contact import LWA, InverseDynamics
from biped_hill.dynamics import StepDynamics
from biped_hill.gait import PlannedGait, muscle_layer, plan_gait, run_gait
from biped_hill.model import N_BASE, load_robot
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling, TemplateParams
from biped_hill.plan import plan_step
from biped_hill.sweep import SweepGrid, clear_caches, run_sweep
from biped_hill.template import solve_template
from biped_hill.verify import VerifySettings, verify_gait


# ---------------------------------------------------------------------------- the naive baseline
def naive_inverse_dynamics(model, data, traj, frame_id):
    n, nv = traj.v.shape
    tau, dtau = np.empty((n, nv - N_BASE)), np.empty((n, nv - N_BASE))
    force, dforce = np.zeros((n, 2)), np.zeros((n, 2))
    residual = np.empty((n, N_BASE))
    for i in range(n):
        q, v, a, j = traj.q[i], traj.v[i], traj.a[i], traj.j[i]
        b = pin.rnea(model, data, q, v, a)
        dq, dv, _ = pin.computeRNEADerivatives(model, data, q, v, a)
        db = dq @ v + dv @ a + pin.crba(model, data, q) @ j
        if frame_id is None:
            tau[i], dtau[i], residual[i] = b[N_BASE:], db[N_BASE:], b[:N_BASE]
            continue
        jac = pin.computeFrameJacobian(model, data, q, frame_id, LWA)[[0, 2], :]
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        djac = pin.getFrameJacobianTimeVariation(model, data, frame_id, LWA)[[0, 2], :]
        lam = np.linalg.lstsq(jac[:, :N_BASE].T, b[:N_BASE], rcond=None)[0]
        dlam = np.linalg.lstsq(jac[:, :N_BASE].T, db[:N_BASE] - djac[:, :N_BASE].T @ lam, rcond=None)[0]
        force[i], dforce[i] = lam, dlam
        residual[i] = b[:N_BASE] - jac[:, :N_BASE].T @ lam
        tau[i] = b[N_BASE:] - jac[:, N_BASE:].T @ lam
        dtau[i] = db[N_BASE:] - djac[:, N_BASE:].T @ lam - jac[:, N_BASE:].T @ dlam
    if frame_id is None:
        force = dforce = np.zeros((n, 0))
    return InverseDynamics(tau, force, residual, dtau, dforce)


def naive_gait(robot, gait, geometry, sampling):
    template = solve_template(gait.template, robot.mass, sampling.ode_rtol)  # every gait its own
    plan = plan_step(robot, gait, sampling, template)
    dyn = StepDynamics(
        naive_inverse_dynamics(robot.model, robot.data, plan.stance, robot.toe_ids[0]),
        naive_inverse_dynamics(robot.model, robot.data, plan.flight, None),
    )
    return muscle_layer(
        robot=robot,
        planned=PlannedGait.from_dynamics(plan, dyn),
        geometry=geometry,
        hill=HillParams(),
        sampling=sampling,
    )


# ---------------------------------------------------------------------------- helpers
def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def peak_rss_mb() -> tuple[float, float]:
    """Peak resident memory of this process and of its largest child, MB."""
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    return own, kids


def line(label, seconds, baseline=None, target=None, unit="s"):
    scale = 1e3 if unit == "ms" else 1.0
    text = f"  {label:<58s} {seconds * scale:10.3f} {unit}"
    if baseline is not None:
        text += f"   naive {baseline * scale:10.3f} {unit}   ratio {baseline / seconds:7.1f}x"
    if target is not None:
        text += f"   target <= {target * scale:g} {unit}: {'met' if seconds <= target else 'NOT met'}"
    print(text)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--samples", type=int, default=200, help="samples per phase (converged: doubling changes COT by < 0.1 %%) (200)"
    )
    p.add_argument("--fine", type=int, default=30, help="values per geometry axis in (c): 4 x N^3 gaits (30)")
    p.add_argument("--jobs", type=int, default=None)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--quick", action="store_true", help="small sizes (a smoke run)")
    p.add_argument("--targets-fine", type=int, default=30, help="values per geometry axis in (f): 4 x N^3 gaits (30)")
    p.add_argument("--targets-only", action="store_true", help="run section (f), issue 15's targets, alone")
    p.add_argument("--gait-only", action="store_true", help="run section (g), issue 26's one-gait target, alone")
    p.add_argument("--compare-only", action="store_true", help="run section (h), issue 26's co-optimization, alone")
    args = p.parse_args(argv)
    if args.quick:
        args.fine, args.repeat, args.samples = 4, 1, 40
        args.targets_fine = 4
    if args.compare_only:
        bench_co_optimize(40 if args.quick else None, ("motors",) if args.quick else None, args.quick)
        return 0
    if args.gait_only:
        bench_new_template(args.samples if args.quick else Sampling().samples, args.repeat * 4)
        return 0
    if args.targets_only:
        bench_targets(args.samples if args.quick else Sampling().samples, args.targets_fine, args.jobs, args.repeat)
        return 0
    robot = load_robot()
    sampling = Sampling(samples=args.samples)
    gait, geometry = GaitParams(), Geometry()
    print(f"biped_hill benchmarks: {args.samples} samples per phase, jobs={args.jobs or 'all cores'}")
    one = {n: run_gait(sampling=Sampling(samples=n), robot=robot).summary for n in (args.samples, 2 * args.samples)}
    change = max(
        abs(one[2 * args.samples].cot_f / one[args.samples].cot_f - 1),
        abs(one[2 * args.samples].cot_fh / one[args.samples].cot_fh - 1),
    )
    print(
        f"  converged: doubling the samples changes COT_F and COT_Fh by at most {100 * change:.3f} % "
        f"({'<' if change < 1e-3 else 'NOT <'} 0.1 %)"
    )

    # (a) one gait
    template = solve_template(TemplateParams(), robot.mass)
    print("(a) one gait: plan + dynamics + muscles + energetics, the template shared")
    for n_a in sorted({args.samples, 2 * args.samples}):
        s_a = Sampling(samples=n_a)

        def fast(s_a=s_a):
            return muscle_layer(plan_gait(gait, s_a, robot=robot, template=template), geometry, robot=robot)

        fast()
        t_a = best(fast, args.repeat * 4)
        t_a_naive = best(lambda s_a=s_a: naive_gait(robot, gait, geometry, s_a), args.repeat)
        a, b = fast().summary, naive_gait(robot, gait, geometry, s_a).summary
        assert abs(a.cot_fh / b.cot_fh - 1) < 1e-9, "fast and naive gaits disagree"
        line(f"{n_a} samples per phase", t_a, t_a_naive, 5e-3, "ms")

    # (b) the paper's sweep
    grid = SweepGrid()

    def sweep(jobs, g=grid):
        clear_caches()  # no plan remembered from the previous repetition
        return run_sweep(g, sampling, jobs=jobs)

    sweep(args.jobs)  # warm: imports, first fork
    t_b = best(lambda: sweep(args.jobs), args.repeat)
    t_b1 = best(lambda: sweep(1), args.repeat)
    combos = list(itertools.product(grid.theta_knee, grid.l_ex, grid.theta_ex_knee, grid.theta_ex_hip))
    t_b_naive = best(
        lambda: [
            naive_gait(robot, GaitParams(theta_knee=k), Geometry(l, ek, eh), sampling)  # the grid's radians
            for k, l, ek, eh in combos
        ],
        1,
    )
    print(f"(b) the 108-gait sweep ({len(grid.theta_knee)} plans and dynamics solves instead of 108)")
    line("run_sweep, all cores", t_b, t_b_naive, 0.1)
    line("run_sweep, 1 process", t_b1, t_b_naive)
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "biped_hill.cli", "sweep", "--out", out, "--samples", str(args.samples)]
        if args.jobs:
            cmd += ["--jobs", str(args.jobs)]
        t_cmd = best(lambda: subprocess.run(cmd, check=True, capture_output=True), max(1, args.repeat // 2))
        t_imp = best(
            lambda: subprocess.run([sys.executable, "-c", "import biped_hill.sweep, xarray"], check=True),
            max(1, args.repeat // 2),
        )
    line("whole `biped-hill sweep` command, start-up included", t_cmd, None, 1.0)
    line("  of which importing biped_hill (pinocchio, scipy.integrate) and xarray", t_imp)
    # the same grid with other muscle arrangements (issue 16's target: biarticular <= 5x single)
    from dataclasses import replace

    for name in ("antagonist", "biarticular"):
        t_rule = {}
        for sharing in ("min-tension2", "min-work"):
            other = replace(grid, arrangement=name, sharing=sharing, x_a0=(0.1,))
            t_arr = t_rule[sharing] = best(lambda other=other: sweep(1, other), args.repeat)
            ratio = t_arr / t_b1
            target = ""
            if (name, sharing) == ("biarticular", "min-tension2"):
                target = "  (target <= 5x: " + ("met)" if ratio <= 5 else "NOT met)")
            label = f"run_sweep, 1 process, {name} {sharing}"
            print(f"  {label:<58s} {t_arr:10.3f} s   {ratio:5.1f}x the single sweep{target}")
        print(f"    {name}: min-work takes {t_rule['min-work'] / t_rule['min-tension2']:.2f}x the min-tension2 sweep")

    # (c) a fine geometry sweep
    n = args.fine
    fine = SweepGrid.from_degrees(
        l_ex=tuple(np.linspace(0.05, 0.25, n)),
        theta_ex_knee=tuple(np.linspace(150.0, 180.0, n)),
        theta_ex_hip=tuple(np.linspace(150.0, 180.0, n)),
    )
    t0 = time.perf_counter()
    res = sweep(args.jobs, fine)
    t_c = time.perf_counter() - t0
    few = 12
    deg = fine.to_dict()  # the grid in degrees, as given
    picks = [
        (k, fine.l_ex[i % n], deg["theta_ex_knee"][(3 * i) % n], deg["theta_ex_hip"][(7 * i) % n])
        for i, k in zip(range(few), itertools.cycle(deg["theta_knee"]), strict=False)
    ]
    picks = [p for p in picks if 180.0 - p[2] != p[0]]  # theta_knee = 180 - theta_ex_knee: no moment arm (an error)
    t_few = best(
        lambda: [
            naive_gait(robot, GaitParams.from_degrees(k), Geometry.from_degrees(l, ek, eh), sampling)
            for k, l, ek, eh in picks
        ],
        1,
    )
    own, kids = peak_rss_mb()
    print(f"(c) fine geometry sweep: {fine.size} gaits ({res.n_feasible} feasible, {res.n_failed} failed)")
    line("run_sweep", t_c, t_few / len(picks) * fine.size, 10.0)
    print(
        f"  naive time extrapolated from {len(picks)} gaits; peak memory: this process {own:.0f} MB, "
        f"largest worker {kids:.0f} MB (target <= 1024 MB: {'met' if max(own, kids) <= 1024 else 'NOT met'})"
    )

    # (d) verification of one gait
    result = fast()
    settings = VerifySettings()
    t_d = best(lambda: verify_gait(robot=robot, result=result, settings=settings), max(1, args.repeat // 2))
    naive_settings = VerifySettings(method="RK45")
    t_d_naive = best(
        lambda: verify_gait(robot=robot, result=naive_gait(robot, gait, geometry, sampling), settings=naive_settings), 1
    )
    print("(d) forward verification of one gait, both levels")
    line("verify_gait (DOP853)", t_d, t_d_naive, 2.0)
    print("  naive: the gait from scratch and scipy's default RK45 at the same tolerances")

    # (e) the paper's reproduction, phase by phase
    bench_reproduce(args.samples if args.quick else 400, args.jobs, max(1, args.repeat // 2))

    # (f) issue 15's targets, at the command's default samples
    bench_targets(args.samples if args.quick else Sampling().samples, args.targets_fine, args.jobs, args.repeat)

    # (g) issue 26's target, at the command's default samples
    bench_new_template(args.samples if args.quick else Sampling().samples, args.repeat * 4)

    # (h) issue 26's co-optimization, at compare's defaults
    bench_co_optimize(40 if args.quick else None, ("motors",) if args.quick else None, args.quick)
    return 0


def bench_co_optimize(samples=None, actuations=None, quick=False, speed: float = 3.0, target: float = 20.0) -> None:
    """(h) One (speed, actuation) co-optimization of ``biped-hill compare`` at its default budget
    and samples (CPU time, one run each), for the comparison's physical body (the torso free)
    against the same search with the torso held (the plan the strict rules refuse, 10x cheaper:
    the baseline of this run), and the default comparison's estimate on 2 cores (``quick``: a
    polish of 2 evaluations, a smoke run)."""
    from dataclasses import replace

    from biped_hill.compare import ACTUATIONS, Setting, co_optimize
    from biped_hill.compare.run import CompareSpec

    robot, spec = load_robot(), CompareSpec()
    setting = Setting() if samples is None else Setting(sampling=Sampling(samples=samples))
    held = replace(setting, gait=replace(setting.gait, torso="held"))
    names = actuations or tuple(ACTUATIONS)
    budget = dict(maxiter=spec.maxiter, popsize=spec.popsize, polish=2 if quick else spec.polish)
    print(
        f"(h) one co-optimization at {speed:g} m/s, compare's budget {budget}, "
        f"{setting.sampling.samples} samples per phase"
    )
    total = 0.0
    for name in names:
        t_free = _cpu_best(lambda name=name: co_optimize(robot, speed, name, setting, **budget), 1)
        t_held = _cpu_best(lambda name=name: co_optimize(robot, speed, name, held, **budget), 1)
        met = "met" if t_free <= target else "NOT met"
        print(
            f"  {name:<12s} torso free {t_free:8.2f} s   held {t_held:8.2f} s   "
            f"free / held {t_free / t_held:6.1f}x   target <= {target:g} s: {met}"
        )
        total += t_free
    n_speeds = len(spec.speeds)
    print(
        f"  the default comparison ({n_speeds} speeds x {len(names)} actuations) on 2 cores: about "
        f"{n_speeds * total / 2 / 60:.1f} min (target 10 min)"
    )


def bench_reproduce(samples: int, jobs, repeat: int) -> None:
    """``reproduce`` at ``samples`` with the figures drawn in workers and serially (best of ``repeat``)."""
    from biped_hill.reproduce import reproduce

    def run(workers):
        clear_caches()  # each run plans its sweeps afresh
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            rep = reproduce(out, sampling=Sampling(samples=samples), jobs=jobs, figure_workers=workers)
            return time.perf_counter() - start, rep.timings

    runs = {"serial": [], "workers": []}
    for _ in range(repeat):  # interleaved, so that both see the same machine load
        runs["serial"].append(run(0))
        runs["workers"].append(run(None))
    (t_serial, ph_serial), (t_workers, ph_workers) = (min(runs[k], key=lambda r: r[0]) for k in ("serial", "workers"))
    print(f"(e) the paper reproduction (reproduce, {samples} samples per phase), best of {repeat}")
    print(f"  {'phase':<40s} {'figures serial':>16s} {'figures in workers':>20s}")
    for name in ph_serial:
        print(f"  {name:<40s} {ph_serial[name]:14.3f} s {ph_workers.get(name, float('nan')):18.3f} s")
    line("reproduce, figures drawn in worker processes", t_workers, None)
    print(
        f"  {'reproduce, figures drawn one after another here':<58s} {t_serial:10.3f} s   "
        f"ratio {t_serial / t_workers:7.2f}x (serial / workers, same run)"
    )


def _sweep_command(out: str, samples: int) -> list[str]:
    """The `biped-hill sweep --out OUT` command line (the installed script beside this Python)."""
    script = os.path.join(os.path.dirname(sys.executable), "biped-hill")
    cmd = [script] if os.access(script, os.X_OK) else [sys.executable, "-m", "biped_hill.cli"]
    cmd += ["sweep", "--out", out]
    return cmd + (["--samples", str(samples)] if samples != Sampling().samples else [])


def _best_wall_cpu(fn, repeat: int) -> tuple[float, float]:
    """Best wall time and best CPU time (this process and its waited-for children, user + system) of
    ``repeat`` calls, s: on a loaded machine the CPU time is the steadier of the two."""
    walls, cpus = [], []
    for _ in range(repeat):
        before = [resource.getrusage(who) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)]
        start = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - start)
        after = [resource.getrusage(who) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)]
        cpus.append(sum(a.ru_utime + a.ru_stime - b.ru_utime - b.ru_stime for a, b in zip(after, before, strict=True)))
    return min(walls), min(cpus)


def bench_targets(samples: int, fine_n: int, jobs, repeat: int) -> None:
    """Issue 15's targets, each a ratio measured in this run (best of ``repeat``).

    The baseline is scripts/numpy_sweep.py, an independent vectorized NumPy implementation of the
    sweep's compute (template, plans, dynamics, muscles, Hill, COT, feasibility), first checked
    against run_sweep on the 108 gaits. The 10^5-gait target runs the fine geometry grid of (c)
    with ``fine_n`` values per axis on 2 worker processes (``jobs`` when given); the baseline at
    that size is measured on a tenth of the geometries and extrapolated (its plans counted once).
    """
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import numpy_sweep as nps

    start_load = os.getloadavg()
    print(
        f"(f) issue 15's targets, {samples} samples per phase, best of {repeat} "
        f"(load average {start_load[0]:.2f} / {start_load[1]:.2f} on {os.cpu_count()} cores at the start)"
    )
    grid = nps.Grid()
    agree = nps.agreement(nps.compute(grid, samples), nps.package_sweep(grid, samples, jobs=1))
    print(
        f"  NumPy baseline against run_sweep, {grid.size} gaits: feasible verdicts differ for "
        f"{agree['feasible_mismatches']}; max relative difference COT_F {agree['COT_F']:.1e}, "
        f"COT_Fh {agree['COT_Fh']:.1e}, F_max {agree['F_max']:.1e}"
    )
    assert agree["feasible_mismatches"] == 0 and max(agree[k] for k in ("COT_F", "COT_Fh", "F_max")) < 1e-6, (
        "the NumPy baseline and run_sweep disagree"
    )
    t_np, c_np = _best_wall_cpu(lambda: nps.compute(grid, samples), repeat)
    script = [sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "numpy_sweep.py")]
    t_np_proc, c_np_proc = _best_wall_cpu(
        lambda: subprocess.run(script + ["--samples", str(samples), "--repeat", "1"], check=True, capture_output=True),
        max(1, repeat // 2),
    )
    with tempfile.TemporaryDirectory() as tmp:
        runs = iter(range(10**6))
        shown = " ".join(os.path.basename(a) for a in _sweep_command("TMP", samples))
        t_cmd, c_cmd = _best_wall_cpu(
            lambda: subprocess.run(
                _sweep_command(os.path.join(tmp, f"run{next(runs)}"), samples), check=True, capture_output=True
            ),
            repeat,
        )
    # what the command must import before it computes anything: its own modules, the template's
    # ODE solver (scipy.integrate) and the Dataset's xarray, which builds one (pulling in pandas and,
    # when installed, dask); the same interpreter, nothing computed
    floor = (
        "import biped_hill.cli, biped_hill.sweep.engine, scipy.integrate, numpy, xarray; "
        "xarray.Dataset({'a': ('x', numpy.zeros(1))})"
    )
    t_floor, _ = _best_wall_cpu(lambda: subprocess.run([sys.executable, "-c", floor], check=True), repeat)
    ratio = t_cmd / t_np
    print(f"  {'NumPy baseline: compute of the 108 gaits alone':<62s} {t_np:9.3f} s   (CPU {c_np:.3f} s)")
    print(
        f"  {'NumPy baseline as a process (python, numpy, scipy start-up)':<62s} {t_np_proc:9.3f} s   "
        f"(CPU {c_np_proc:.3f} s)"
    )
    print(
        f"  {'whole `' + shown + '` command':<62s} {t_cmd:9.3f} s   (CPU {c_cmd:.3f} s, all its processes)   "
        f"ratio {ratio:6.2f}x the NumPy compute (target < 0.7x: {'met' if ratio < 0.7 else 'NOT met'}); "
        f"{t_cmd / t_np_proc:.2f}x the NumPy process"
    )
    print(
        f"  {'  of which start-up and imports (the same imports, no compute)':<62s} {t_floor:9.3f} s   "
        f"the rest (compute and files) {t_cmd - t_floor:.3f} s = {(t_cmd - t_floor) / t_np:.2f}x the NumPy compute; "
        f"the target is below the import floor: {'yes' if 0.7 * t_np < t_floor else 'no'}"
    )

    # 10^5 gaits: the fine geometry grid of (c) through run_sweep on 2 cores
    axes = dict(
        l_ex=tuple(np.linspace(0.05, 0.25, fine_n)),
        theta_ex_knee=tuple(np.linspace(150.0, 180.0, fine_n)),
        theta_ex_hip=tuple(np.linspace(150.0, 180.0, fine_n)),
    )
    fine, workers = SweepGrid.from_degrees(**axes), jobs or 2

    def sweep():
        clear_caches()
        return run_sweep(fine, Sampling(samples=samples), jobs=workers)

    t_sweep, c_sweep = _best_wall_cpu(sweep, max(1, repeat // 2))
    # the baseline on a tenth of the geometries (the first L_ex values), its plans timed apart
    part = nps.Grid(**{**axes, "l_ex": axes["l_ex"][: max(1, round(fine_n / 10))]})
    t_part = best(lambda: nps.compute(part, samples), 1)
    tpl = nps.solve_template()
    t_plans = best(lambda: nps.plan_all(tpl, part.theta_knee, samples), 1)
    t_np_fine = t_plans + (t_part - t_plans) * fine.size / part.size
    verdict = ("met" if t_sweep < 5.0 else "NOT met") if fine.size >= 10**5 else f"not judged at {fine.size} gaits"
    print(
        f"  {f'run_sweep, {fine.size} gaits, {workers} processes':<62s} {t_sweep:9.3f} s   "
        f"(CPU {c_sweep:.3f} s, all its processes)   target < 5 s: {verdict}"
    )
    print(
        f"  {f'NumPy baseline, {fine.size} gaits, 1 process (from {part.size})':<62s} {t_np_fine:9.3f} s   "
        f"ratio run_sweep / NumPy {t_sweep / t_np_fine:5.2f}x"
    )
    # for information: each muscle depends on its own (L_ex, angle) pair only, so the same NumPy code
    # can score each muscle once per distinct pair (what the structure allows, not the baseline)
    t_sep = best(lambda: nps.compute(nps.Grid(**axes), samples, separable=True), 1)
    print(
        f"  {f'NumPy, {fine.size} gaits, each muscle once per distinct pair':<62s} {t_sep:9.3f} s   "
        f"ratio run_sweep / it {t_sweep / t_sep:5.2f}x (for information: the muscles are separable)"
    )
    end_load = os.getloadavg()
    print(f"  load average {end_load[0]:.2f} / {end_load[1]:.2f} at the end (this machine is shared)")


class _PinBefore:
    """Pinocchio as biped_hill.contact called it before this round: a stance sample's frame Jacobians
    after a second pass (computeJointJacobiansTimeVariation) instead of the RNEA derivatives' own."""

    def __getattr__(self, name):
        return getattr(pin, name)

    def computeRNEADerivatives(self, model, data, q, v, a):  # noqa: N802 (Pinocchio's name)
        self._qv = (q, v)
        return pin.computeRNEADerivatives(model, data, q, v, a)

    def getFrameJacobian(self, model, data, frame_id, ref):  # noqa: N802
        pin.computeJointJacobiansTimeVariation(model, data, *self._qv)
        return pin.getFrameJacobian(model, data, frame_id, ref)


def _solve_template_before(params, mass, rtol=1e-12):
    """solve_template as it was before issue 26's round: its right-hand side on NumPy scalars."""
    from scipy.integrate import solve_ivp

    from biped_hill.template import Template

    p = params
    x0, z0, xd0, zd0, g = p.x0, p.z0, p.xd0, p.zd0, p.g
    a = np.array([[x0**4, x0**2, 1.0], [4 * x0**3, 2 * x0, 0.0], [12 * x0**2, 2.0, 0.0]])
    coefficients = np.linalg.solve(a, np.array([z0, zd0 / xd0, -g / xd0**2]))
    a2, a1, a0 = coefficients

    def rhs(_t, y):
        x, xd = y
        f = a2 * x**4 + a1 * x**2 + a0
        f1 = 4 * a2 * x**3 + 2 * a1 * x
        f2 = 12 * a2 * x**2 + 2 * a1
        return [xd, x * (f2 * xd * xd + g) / (f - x * f1)]

    def take_off(_t, y):
        return y[0] + x0

    def ground(_t, y):
        return a2 * y[0] ** 4 + a1 * y[0] ** 2 + a0

    take_off.terminal, take_off.direction, ground.terminal, ground.direction = True, 1.0, True, -1.0
    horizon = 20.0 * abs(x0) / xd0 + 1.0
    events = (take_off, ground)
    sol = solve_ivp(rhs, (0.0, horizon), [x0, xd0], "DOP853", rtol=rtol, atol=rtol, dense_output=True, events=events)
    assert sol.status == 1 and len(sol.t_events[0]) == 1, "the benchmark's gaits all plan"
    t_flight = 2.0 * abs(zd0) / g
    return Template(
        params=p,
        mass=float(mass),
        coefficients=coefficients,
        t_stance=float(sol.t_events[0][0]),
        t_flight=t_flight,
        step_length=2.0 * abs(x0) + xd0 * t_flight,
        _solution=sol.sol,
        rtol=float(rtol),
    )


class _before_round:
    """The one-gait code path as it was before issue 26's round (the same numbers, bit for bit)."""

    def __enter__(self):
        import biped_hill.contact as contact
        import biped_hill.plan as plan
        import biped_hill.template as template

        class ScipyDense:  # scipy's OdeSolution, one call per segment
            def __init__(self, solution):
                self.solution = solution

            def __call__(self, t):
                return self.solution(t)

        self.saved = (contact.pin, template._Dense, plan.solve_template)
        contact.pin, template._Dense, plan.solve_template = _PinBefore(), ScipyDense, _solve_template_before
        return self

    def __exit__(self, *exc):
        import biped_hill.contact as contact
        import biped_hill.plan as plan
        import biped_hill.template as template

        contact.pin, template._Dense, plan.solve_template = self.saved


def _cpu_best(fn, repeat: int) -> float:
    """Best CPU time of ``repeat`` calls, s (steadier than wall time on a shared machine)."""
    times = []
    for _ in range(repeat):
        start = time.process_time()
        fn()
        times.append(time.process_time() - start)
    return min(times)


def bench_new_template(samples: int, repeat: int, target: float = 10e-3) -> None:
    """(g) One gait with a new template and a new swing knee (nothing cached), stage by stage,
    this code against the code path before this round in the same run (best CPU time of ``repeat``)."""
    from dataclasses import replace

    import biped_hill.plan as plan_module
    from biped_hill.dynamics import step_dynamics
    from biped_hill.speed import at_speed

    robot, base = load_robot(), GaitParams()
    sampling = Sampling(samples=samples)
    counter = itertools.count(1)

    def new_gait():  # a template and a swing knee no run has seen (nothing remembered)
        e = next(counter) * 1e-9
        tp = replace(base.template, xd0=base.template.xd0 * (1 + e))
        return replace(base, theta_knee=base.theta_knee + e, template=tp)

    planned_base, plan_base = plan_gait(base, sampling, robot=robot), plan_step(robot, base, sampling)
    stages = {
        "template ODE (solve_template, DOP853 rtol 1e-12)": lambda: plan_module.solve_template(
            new_gait().template, robot.mass
        ),
        "plan_step (template, stance, impact map, flight)": lambda: plan_step(robot, new_gait(), sampling),
        "step dynamics (Pinocchio, both phases)": lambda: step_dynamics(robot, plan_base),
        "plan_gait (plan, dynamics, COT_PMB, COT_joint)": lambda: plan_gait(new_gait(), sampling, robot=robot),
        "muscle layer (sharing, Hill, costs, verdict)": lambda: muscle_layer(planned_base, robot=robot),
        "run_gait: one new gait end to end": lambda: run_gait(gait=new_gait(), sampling=sampling, robot=robot),
    }
    for gait in (base, new_gait()):
        one = run_gait(gait=gait, sampling=sampling, robot=robot).summary
        with _before_round():
            old = run_gait(gait=gait, sampling=sampling, robot=robot).summary
        assert (one.cot_fh, one.cot_f, one.cot_pmb) == (old.cot_fh, old.cot_f, old.cot_pmb), "the two paths differ"
    print(
        f"(g) issue 26's target: one gait with a new template and a new swing knee, {samples} samples per phase, "
        f"best CPU time of {repeat} (load average {os.getloadavg()[0]:.2f}); the same bits as before this round"
    )
    print(f"  {'stage':<56s} {'now':>10s} {'before':>12s}   ratio")
    for label, fn in stages.items():
        fn()
        now = _cpu_best(fn, repeat)
        with _before_round():
            fn()
            before = _cpu_best(fn, repeat)
        tail = ""
        if label.startswith("run_gait"):
            tail = f"   target <= {target * 1e3:g} ms: {'met' if now <= target else 'NOT met'} ({now / target:.1f}x it)"
        print(f"  {label:<56s} {now * 1e3:7.2f} ms {before * 1e3:9.2f} ms   {before / now:5.2f}x{tail}")
    # the floor under the target: only the Pinocchio calls one gait makes, one per sample through
    # Python (pin 4.1 has no batched RNEA derivatives or frame Jacobians), nothing stored or used
    m, d, toe = robot.model, robot.data, robot.toe_ids[0]
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def pinocchio_calls():
        for phase in (plan_base.stance, plan_base.flight):
            stance = phase is plan_base.stance
            for q, v, a in zip(phase.q, phase.v, phase.a, strict=True):
                pin.computeRNEADerivatives(m, d, q, v, a)
                if stance:
                    pin.getFrameJacobian(m, d, toe, lwa)
                    pin.getFrameJacobianTimeVariation(m, d, toe, lwa)
                pin.computeCentroidalMomentumTimeVariation(m, d, q, v, a)  # the held torso's balance

    floor = _cpu_best(pinocchio_calls, repeat)
    ode = _cpu_best(stages["template ODE (solve_template, DOP853 rtol 1e-12)"], repeat)
    n_samples = len(plan_base.stance.t) + len(plan_base.flight.t)
    print(
        f"  {'Pinocchio calls alone (' + str(n_samples) + ' samples, nothing stored)':<56s} {floor * 1e3:7.2f} ms"
        f"   {floor / target:.0%} of the target; with the template ODE {(floor + ode) * 1e3:.2f} ms "
        f"({(floor + ode) / target:.0%})"
    )
    # a population: P gaits of one template (different swing knees) against each its own template
    P = 8
    knees = [base.theta_knee + 0.01 * k for k in range(P)]

    def shared():
        tp = plan_module.solve_template(new_gait().template, robot.mass)
        return [
            plan_gait(replace(base, theta_knee=k, template=tp.params), sampling, robot=robot, template=tp)
            for k in knees
        ]

    def own():
        return [plan_gait(replace(new_gait(), theta_knee=k), sampling, robot=robot) for k in knees]

    t_shared, t_own = _cpu_best(shared, max(1, repeat // 4)), _cpu_best(own, max(1, repeat // 4))
    print(
        f"  {f'a population of {P} plans sharing one template':<56s} {t_shared / P * 1e3:7.2f} ms "
        f"{t_own / P * 1e3:9.2f} ms   {t_own / t_shared:5.2f}x (per plan; 'before': each its own template)"
    )
    speeds = iter(np.linspace(2.5, 4.5, 10**4))
    t_speed = _cpu_best(lambda: at_speed(float(next(speeds)), robot=robot), max(1, repeat // 4))
    print(f"  {'at_speed (xd0 for an average speed, Brent on the template)':<56s} {t_speed * 1e3:7.2f} ms")


if __name__ == "__main__":
    sys.exit(main())
