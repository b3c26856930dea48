"""Adversarial probe of the CLI and the library (issue 13): how many cases end cleanly.

A case is *clean* when the command either succeeds or refuses in one line on stderr with
exit status 2 (never a traceback, never another status for bad input), leaves special files
as they were, and loses nothing already computed. Classes of cases:

    options     bad values of every scalar option of ``gait``/``verify``/``replay``/``optimize``
    urdf        malformed robot models
    paths       unusable output paths of verify --plot, replay --html, sweep/reproduce --out
    checkpoint  damaged task files and manifests, then ``sweep --resume``
    disk        a full disk while writing the final files, then ``sweep --resume``
    work        unbounded work (grids, populations, frames, solver tolerances)
    library     wrong types at the public functions
    signals     SIGINT/SIGTERM at random times, SIGKILL of the parent (subprocesses)
    memory      --samples too big for memory: sweeps (fresh and resumed), gait/verify/optimize
    scheduler   --scheduler addresses that are not Dask's (HTTP, silent, garbage servers)
    edges       resume with other rules, unplannable gaits in optimize and sweep, seeds out of
                range, names too long, a movie on a full disk, a URDF unreadable at resume,
                a checkpoint of another version
    figures     SIGKILL of reproduce while a figure worker draws: no worker left (subprocess)

Usage::

    python scripts/probe_reliability.py              # every class, full size
    python scripts/probe_reliability.py --small      # a few cases per class (the test suite)
    python scripts/probe_reliability.py --only urdf paths

Prints one line per unclean case and a final count; exits 1 when a case was not clean.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import importlib.util
import io
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from unittest import mock

SMALL_GRID = ["--theta-knee", "84", "66", "--l-ex", "0.15", "--samples", "40", "--jobs", "1"]
WORK_SECONDS = 20.0  # a refusal of unbounded work must come quickly
BOUNDED_SECONDS = 120.0  # a search of the smallest budget must end (4.5 minutes before the polish was bounded)


class Probe:
    def __init__(self, small: bool):
        self.small = small
        self.cases = 0
        self.unclean: list[str] = []
        self.tmp = Path(tempfile.mkdtemp(prefix="biped-hill-probe-"))

    def pick(self, items):
        items = list(items)
        return items[:: max(1, len(items) // 3)] if self.small else items

    def record(self, name: str, clean: bool, detail: str = "") -> None:
        self.cases += 1
        if not clean:
            self.unclean.append(f"{name}: {detail}".rstrip(": "))

    def cli(self, *argv) -> tuple[int, str, str]:
        """Run the CLI in this process; (exit status, stdout, stderr)."""
        from biped_hill.cli import main

        out, err = io.StringIO(), io.StringIO()
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                rc = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse usage errors
            rc = exc.code if isinstance(exc.code, int) else 2
        except BaseException as exc:  # noqa: BLE001 - an escaping exception is what the probe looks for
            return -1, out.getvalue(), f"{err.getvalue()}ESCAPED {type(exc).__name__}: {exc}"
        return rc, out.getvalue(), err.getvalue()

    def one_line_refusal(self, name, rc, err, allow_ok=False) -> bool:
        lines = [ln for ln in err.strip().splitlines() if ln.strip()]
        clean = "Traceback" not in err and (
            (rc == 2 and len(lines) == 1) or (allow_ok and rc == 0 and not any("error" in ln for ln in lines))
        )
        self.record(name, clean, f"exit {rc}, stderr {err.strip()[:200]!r}")
        return clean

    def fresh(self, name: str) -> Path:
        d = self.tmp / f"{name}-{self.cases}"
        d.mkdir(parents=True)
        return d

    # ------------------------------------------------------------------ classes
    def options(self):
        values = ["nan", "inf", "-inf", "-1", "0", "1e300", "-1e-3", "abc", ""]
        scalar = {
            "gait": ["--theta-knee", "--l-ex", "--theta-ex-knee", "--theta-ex-hip", "--k1", "--k2", "--c1", "--x-a0"],
            "verify": ["--rtol", "--atol"],
            "optimize": ["--k1-max", "--k2-min", "--k2-max", "--fh-max", "--seed", "--maxiter", "--popsize"],
        }
        for command, options in scalar.items():
            for option in self.pick(options):
                for value in self.pick(values):
                    if command == "optimize" and value in ("0", "-1e-3", "1e300") and option != "--popsize":
                        continue  # valid or slow searches: the probe is about refusals
                    argv = [command, option, value, "--samples", "40"]
                    if command == "optimize":
                        argv += ["--maxiter", "1", "--popsize", "2"] if option not in ("--maxiter", "--popsize") else []
                    rc, _, err = self.cli(*argv)
                    self.one_line_refusal(f"options {' '.join(argv)}", rc, err, allow_ok=True)
        for argv in (["replay", "--wait", v] for v in self.pick(["-1", "nan", "inf", "-inf"])):
            rc, _, err = self.cli(*argv)
            self.one_line_refusal(f"options {' '.join(argv)}", rc, err)

    def urdf(self):
        from biped_hill.model import default_urdf_path

        text = default_urdf_path().read_text()
        edits = {
            "flipped hip": ('<axis xyz="0 -1 0"/>', '<axis xyz="0 1 0"/>'),
            "flipped knee": ('<axis xyz="0 1 0"/>', '<axis xyz="0 -1 0"/>'),
            "nan mass": ('<mass value="58"/>', '<mass value="nan"/>'),
            "inf mass": ('<mass value="2"/>', '<mass value="inf"/>'),
            "zero mass": ('<mass value="2"/>', '<mass value="0"/>'),
            "nan inertia": ('ixx="1.2083333333333333"', 'ixx="nan"'),
            "missing mesh": ('<box size="0.12 0.2 0.5"/>', '<mesh filename="nowhere/torso.stl"/>'),
            "no toe": ('name="toe_1"', 'name="toe_x"'),
            "truncated": (text[len(text) // 2 :], ""),
            "not xml": (text, "garbage <<<"),
            "empty": (text, ""),
            "joint renamed": ('name="knee_1"', 'name="knee_one"'),
            "continuous hip": ('name="hip_1" type="revolute"', 'name="hip_1" type="continuous"'),
        }
        folder = self.fresh("urdf")
        for name, (old, new) in self.pick(edits.items()):
            path = folder / f"{name.replace(' ', '_')}.urdf"
            path.write_text(text.replace(old, new, 1))
            rc, _, err = self.cli("gait", "--urdf", path, "--samples", "40")
            self.one_line_refusal(f"urdf {name}", rc, err)
        for name, path in (("a folder", folder), ("missing", folder / "missing.urdf")):
            rc, _, err = self.cli("gait", "--urdf", path)
            self.one_line_refusal(f"urdf {name}", rc, err)
            rc, _, err = self.cli("sweep", "--urdf", path, "--out", folder / "o", *SMALL_GRID)
            self.one_line_refusal(f"urdf sweep {name}", rc, err)

    def paths(self):
        root = self.fresh("paths")
        (root / "a_file").write_text("x")
        for suffix in (".png", ".html"):
            os.mkfifo(root / f"fifo{suffix}")
            (root / f"dir{suffix}").mkdir()
            (root / f"dangling{suffix}").symlink_to(root / "nowhere" / f"x{suffix}")
        bad_files = {
            "fifo": root / "fifo",
            "a directory": root / "dir",
            "dangling symlink": root / "dangling",
            "missing folder": root / "missing" / "x",
            "file as folder": root / "a_file" / "x",
            "/proc": Path("/proc/biped_hill_probe"),
            "/sys": Path("/sys/biped_hill_probe"),
            "name too long": root / ("y" * 300),
        }
        for name, stem in self.pick(bad_files.items()):
            for option, suffix, command in (("--plot", ".png", "verify"), ("--html", ".html", "replay")):
                path = stem.with_name(stem.name + suffix)
                rc, _, err = self.cli(command, option, path, "--samples", "40")
                if self.one_line_refusal(f"paths {command} {option} {name}", rc, err) and name == "fifo":
                    self.record(f"paths {command} {option} fifo kept", path.is_fifo())
        bad_dirs = {
            "a file": root / "a_file",
            "below a file": root / "a_file" / "sub",
            "dangling symlink": root / "dangling.png",
            "/proc": Path("/proc/biped_hill_probe"),
            "/sys": Path("/sys/biped_hill_probe"),
        }
        for name, path in self.pick(bad_dirs.items()):
            for command in ("sweep", "reproduce"):
                rc, _, err = self.cli(command, "--out", path, *SMALL_GRID)
                self.one_line_refusal(f"paths {command} --out {name}", rc, err)
        out = self.fresh("special-output")
        os.mkfifo(out / "sweep.csv")
        rc, _, err = self.cli("sweep", "--out", out, *SMALL_GRID)
        if self.one_line_refusal("paths sweep.csv is a fifo", rc, err):
            self.record("paths sweep.csv fifo kept", (out / "sweep.csv").is_fifo())

    def _checkpointed(self) -> tuple[Path, bytes]:
        """A finished small sweep (its CSV) and a copy of its checkpoint folder."""
        if not hasattr(self, "_ckpt"):
            from biped_hill.params import Sampling
            from biped_hill.sweep import SweepGrid, run_sweep, write_csv

            d = self.fresh("checkpoint-source")
            result = run_sweep(
                SweepGrid.from_degrees(theta_knee=(84.0, 66.0), l_ex=(0.15,)),
                Sampling(samples=40),
                jobs=1,
                checkpoint=d / "partial",
            )
            write_csv(result.dataset, d / "sweep.csv")
            self._ckpt = (d / "partial", (d / "sweep.csv").read_bytes())
        return self._ckpt

    def checkpoint(self):
        import numpy as np

        source, csv = self._checkpointed()
        task = "task-0001-000000000.npz"

        def wrong_shape(p):
            with np.load(p) as z:
                arrays = {k: z[k] for k in z.files}
            arrays["cot_fh"] = arrays["cot_fh"][:0]
            with open(p, "wb") as fh:
                np.savez(fh, **arrays)

        damage = {
            "task truncated": (task, lambda p: p.write_bytes(p.read_bytes()[:100])),
            "task garbage": (task, lambda p: p.write_bytes(os.urandom(500))),
            "task empty": (task, lambda p: p.write_bytes(b"")),
            "task wrong shape": (task, wrong_shape),
            "task a folder": (task, lambda p: (p.unlink(), p.mkdir())),
            "manifest empty": ("manifest.json", lambda p: p.write_text("")),
            "manifest truncated": ("manifest.json", lambda p: p.write_text(p.read_text()[:40])),
            "manifest garbage": ("manifest.json", lambda p: p.write_bytes(os.urandom(64))),
            "manifest altered grid": (
                "manifest.json",
                lambda p: p.write_text(json.dumps({**json.loads(p.read_text()), "grid": {"theta_knee": "x"}})),
            ),
            "manifest altered chunk": (
                "manifest.json",
                lambda p: p.write_text(json.dumps({**json.loads(p.read_text()), "chunk": -1})),
            ),
        }
        for name, (file, hurt) in self.pick(damage.items()):
            out = self.fresh("checkpoint")
            shutil.copytree(source, out / "partial")
            hurt(out / "partial" / file)
            rc, _, err = self.cli("sweep", "--resume", out)
            if rc == 0:
                same = (out / "sweep.csv").read_bytes() == csv
                self.record(f"checkpoint {name}", same and "Traceback" not in err, "resumed to other results")
            else:
                self.one_line_refusal(f"checkpoint {name}", rc, err)

    def disk(self):
        import biped_hill.files as files

        real = files.os.replace
        for target in self.pick(["sweep.nc", "sweep.csv"]):
            out = self.fresh("disk")

            def full(src, dst, _target=target):
                if Path(dst).name == _target:
                    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
                return real(src, dst)

            with mock.patch.object(files.os, "replace", full):
                rc, _, err = self.cli("sweep", "--out", out, *SMALL_GRID)
            clean = self.one_line_refusal(f"disk full writing {target}", rc, err)
            leftovers = [p.name for p in out.iterdir() if ".tmp-" in p.name]
            self.record(f"disk full {target}: no temporary left", not leftovers, str(leftovers))
            if clean:
                rc, _, err = self.cli("sweep", "--resume", out)
                self.record(f"disk full {target}: resumable", rc == 0 and (out / "sweep.csv").is_file(), err[-200:])

    def work(self):
        cases = [
            ["sweep", "--out", self.tmp / "never", "--theta-knee", "30:84:100000000"],
            ["sweep", "--out", self.tmp / "never", "--theta-knee", "30:84:1000000", "--l-ex", "0.1:0.2:100000"],
            ["sweep", "--out", self.tmp / "never", "--theta-knee", "30:inf:3"],
            ["optimize", "--popsize", "1000000"],
            ["replay", "--steps", "1000000", "--html", self.tmp / "never.html"],
            ["replay", "--speed", "1e-6", "--html", self.tmp / "never.html"],
            ["verify", "--atol", "1e-300"],
            ["verify", "--atol", "1e-20"],
            ["verify", "--rtol", "1e-16"],
        ]
        for argv in self.pick(cases):
            start = time.perf_counter()
            rc, _, err = self.cli(*argv, "--samples", "40") if argv[0] != "sweep" else self.cli(*argv)
            took = time.perf_counter() - start
            if self.one_line_refusal(f"work {' '.join(map(str, argv))}", rc, err):
                self.record(f"work {' '.join(map(str, argv))} quickly", took < WORK_SECONDS, f"{took:.1f} s")
        # a search of every variable with the smallest budget ends: --maxiter and --popsize bound the polish too
        many = ["--per-muscle", "--free-geometry", "--free-theta-knee", "--free-slack", "--free-c1", "--free-x-a0"]
        argv = ["optimize", *many, "--arrangement", "biarticular", "--pull-only", "--maxiter", "1", "--popsize", "1"]
        start = time.perf_counter()
        rc, _, err = self.cli(*argv, "--samples", "40", "-q")
        took = time.perf_counter() - start
        self.record(f"work {' '.join(argv)} ends", rc == 0 and took < BOUNDED_SECONDS, f"exit {rc}, {took:.1f} s")

    def library(self):
        from biped_hill.errors import BipedHillError
        from biped_hill.gait import muscle_layer, plan_gait, run_gait
        from biped_hill.model import load_robot
        from biped_hill.optimize import optimize_muscles
        from biped_hill.params import GaitParams, Sampling
        from biped_hill.replay import replay_frames
        from biped_hill.sweep import SweepGrid, run_sweep
        from biped_hill.verify import verify_gait

        robot = load_robot()
        result = run_gait(sampling=Sampling(samples=40), robot=robot)
        calls = {
            "run_gait(gait=str)": lambda: run_gait("84", robot=robot),
            "run_gait(geometry=float)": lambda: run_gait(geometry=0.15, robot=robot),
            "run_gait(hill=dict)": lambda: run_gait(hill={"k1": 1.0}, robot=robot),
            "run_gait(robot=str)": lambda: run_gait(robot="biped5"),
            "plan_gait(sampling=int)": lambda: plan_gait(robot=robot, sampling=400),
            "muscle_layer(planned=GaitResult)": lambda: muscle_layer(robot=robot, planned=result),
            "SweepGrid(axis=None)": lambda: SweepGrid.from_degrees(theta_knee=None),
            "SweepGrid(axis=str)": lambda: SweepGrid(l_ex="0.15"),
            "SweepGrid(value=str)": lambda: SweepGrid(k1=(1.0, "x")),
            "run_sweep(grid=tuple)": lambda: run_sweep(grid=(84.0,)),
            "verify_gait(levels=[])": lambda: verify_gait(robot=robot, result=result, levels=[]),
            "verify_gait(result=str)": lambda: verify_gait(robot=robot, result="x"),
            "optimize_muscles(hill=float)": lambda: optimize_muscles(robot=robot, hill=3e4),
            "replay_frames(fps=0)": lambda: replay_frames(result, robot, fps=0),
            "replay_frames(result=str)": lambda: replay_frames("x", robot),
            "GaitParams(theta_knee=str)": lambda: GaitParams(theta_knee="84"),
            "load_robot(3)": lambda: load_robot(3),
        }
        for name, call in self.pick(calls.items()):
            try:
                call()
            except BipedHillError as exc:
                self.record(f"library {name}", "\n" not in str(exc), str(exc))
            except Exception as exc:  # noqa: BLE001
                self.record(f"library {name}", False, f"{type(exc).__name__}: {exc}")
            else:
                self.record(f"library {name}", False, "accepted")

    def signals(self):
        rng = random.Random(13)
        grid = ["--theta-knee", "30:84:8", "--samples", "2000"]
        whole = self.fresh("signals-whole")
        subprocess.run(
            [sys.executable, "-m", "biped_hill.cli", "sweep", "--out", str(whole), *grid, "--jobs", "1"],
            capture_output=True,
            timeout=600,
            check=True,
        )
        runs = [(signal.SIGINT, "1"), (signal.SIGTERM, "2"), (signal.SIGTERM, "1"), (signal.SIGINT, "2")]
        for sig, jobs in runs[: 2 if self.small else len(runs)]:
            out = self.fresh("signals")
            proc = subprocess.Popen(
                [sys.executable, "-m", "biped_hill.cli", "sweep", "--out", str(out), *grid, "--jobs", jobs],
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
                start_new_session=True,
            )
            try:
                time.sleep(rng.uniform(0.5, 4.0))
                proc.send_signal(sig)
                _, err = proc.communicate(timeout=120)
            finally:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
            name = f"signals {signal.Signals(sig).name} jobs {jobs}"
            clean = proc.returncode in (0, 130) and "Traceback" not in err
            clean = clean and not [p for p in out.rglob("*") if ".tmp-" in p.name]
            self.record(name, clean, f"exit {proc.returncode}: {err.strip()[-200:]!r}")
            if proc.returncode == 130 and "resume with" not in err:  # interrupted before the first checkpoint
                none = not (out / "partial" / "manifest.json").exists()
                self.record(f"{name}: no resume offered, none possible", none)
            elif proc.returncode == 130:
                r = subprocess.run(
                    [sys.executable, "-m", "biped_hill.cli", "sweep", "--resume", str(out)],
                    capture_output=True,
                    timeout=600,
                )
                same = r.returncode == 0 and (out / "sweep.csv").read_bytes() == (whole / "sweep.csv").read_bytes()
                self.record(f"{name}: resumed to the same table", same, r.stderr.decode()[-200:])
        # SIGKILL of the parent: no worker survives (the process pool, and a Dask LocalCluster)
        pools = [[]]
        if not self.small and importlib.util.find_spec("distributed") is not None:
            pools.append(["--scheduler", "local"])
        for extra in pools:
            out = self.fresh("sigkill")
            proc = subprocess.Popen(
                [sys.executable, "-m", "biped_hill.cli", "sweep", "--out", str(out), *grid, "--jobs", "2", *extra],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                start_new_session=True,
            )
            try:
                time.sleep(rng.uniform(1.0, 3.0) + (3.0 if extra else 0.0))
                proc.kill()
                proc.wait(timeout=30)
                deadline = time.time() + 30
                while _group(proc.pid) and time.time() < deadline:
                    time.sleep(0.1)
                self.record(f"signals SIGKILL of the parent {' '.join(extra)}: no worker left", not _group(proc.pid))
            finally:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGKILL)

    def memory(self):
        import biped_hill.limits as limits

        cases = [
            ["sweep", "--out", self.tmp / "never", "--samples", "1000000", "--jobs", "2"],
            # 10^6 samples: the biarticular sweep collapses its extension angles to 12 gaits (issue 24),
            # so 2 x 10^5 samples fit in memory and run
            ["sweep", "--out", self.tmp / "never", "--samples", "1000000", "--arrangement", "biarticular"],
        ]
        small = [["gait", "--samples", "1000000"], ["verify", "--samples", "1000000"], ["optimize", "--samples", "1e6"]]
        for argv in self.pick(cases):
            start = time.perf_counter()
            rc, _, err = self.cli(*argv)
            took = time.perf_counter() - start
            if self.one_line_refusal(f"memory {' '.join(map(str, argv))}", rc, err):
                self.record(f"memory {' '.join(map(str, argv))} quickly", took < WORK_SECONDS, f"{took:.1f} s")
        with mock.patch.object(limits, "physical_memory", lambda: 2 * 2**30):  # a small machine
            for argv in self.pick(small):
                argv = [a.replace("1e6", "1000000") for a in argv]
                rc, _, err = self.cli(*argv)
                self.one_line_refusal(f"memory on 2 GiB {' '.join(argv)}", rc, err)
        out = self.fresh("memory-resume")  # a checkpoint recorded with 10^6 samples
        rc, _, err = self.cli("sweep", "--out", out, *SMALL_GRID)
        shutil.rmtree(out / "partial", ignore_errors=True)
        from biped_hill.params import Sampling
        from biped_hill.sweep import SweepGrid, run_sweep

        run_sweep(SweepGrid.from_degrees(theta_knee=(84.0,)), Sampling(samples=40), jobs=1, checkpoint=out / "partial")
        (out / "sweep.nc").unlink()
        m = json.loads((out / "partial" / "manifest.json").read_text())
        m["sampling"]["samples"] = 1_000_000
        (out / "partial" / "manifest.json").write_text(json.dumps(m))
        next((out / "partial").glob("task-*.npz")).unlink()
        rc, _, err = self.cli("sweep", "--resume", out)
        self.one_line_refusal("memory resume of 10^6 samples", rc, err)

    def scheduler(self):
        import socket
        import threading

        import biped_hill.sweep.engine as engine

        replies = {
            "http": None,
            "silent": b"",
            "huge frame length": b"HTTP/1.1 400 Bad Request\r\n\r\n",
            "garbage": b"\xff" * 64 + b"garbage\r\n" * 10,
        }
        for name, reply in self.pick(replies.items()):
            sock = socket.create_server(("127.0.0.1", 0))
            conns = []

            def serve(sock=sock, reply=reply, conns=conns):
                while True:
                    try:
                        conn, _ = sock.accept()
                    except OSError:
                        return
                    conns.append(conn)
                    with contextlib.suppress(OSError):
                        if reply is None:
                            conn.recv(65536)
                            conn.sendall(b"HTTP/1.0 400 Bad Request\r\n\r\n")
                        elif reply:
                            conn.sendall(reply)

            threading.Thread(target=serve, daemon=True).start()
            address = f"tcp://127.0.0.1:{sock.getsockname()[1]}"
            try:
                start, argv = time.perf_counter(), ["sweep", "--out", self.fresh("scheduler"), *SMALL_GRID]
                with mock.patch.object(engine, "DASK_CONNECT_TIMEOUT", "3s"):
                    rc, _, err = self.cli(*argv, "--scheduler", address)
                took = time.perf_counter() - start
            finally:
                sock.close()
                for conn in conns:
                    conn.close()
            if self.one_line_refusal(f"scheduler {name}", rc, err):
                self.record(f"scheduler {name} within the timeout", took < 3.0 + WORK_SECONDS, f"{took:.1f} s")

    def edges(self):
        import pathlib

        from biped_hill.model import default_urdf_path
        from biped_hill.params import Sampling
        from biped_hill.sweep import SweepGrid, run_sweep

        def interrupted(name, **kw):
            out = self.fresh(name)
            grid = SweepGrid.from_degrees(theta_knee=(84.0, 66.0), l_ex=(0.15,))
            run_sweep(grid, Sampling(samples=40), jobs=1, checkpoint=out / "partial", **kw)
            return out

        out = interrupted("edges-resume")
        for extra in self.pick([["--physical"], ["--strict"], ["--strict", "--mu", "0.5"], ["--clearance", "0.05"]]):
            rc, _, err = self.cli("sweep", "--resume", out, *extra)
            self.one_line_refusal(f"edges sweep --resume {' '.join(extra)}", rc, err)
        long = self.tmp / ("y" * 300)
        cases = [
            ["optimize", "--clearance", "0.95", "--samples", "40", "--maxiter", "1", "--popsize", "2"],
            ["optimize", "--seed", "18446744073709551616", "--samples", "40"],
            ["optimize", "--seed", "-1", "--samples", "40"],
            ["sweep", "--out", self.fresh("edges-planned"), "--clearance", "0.95", *SMALL_GRID],
            ["sweep", "--out", long, *SMALL_GRID],
            ["gait", "--out", long, "--samples", "40"],
            ["gait", "--out", long / "x", "--samples", "40"],
            ["sweep", "--resume", long],
            ["gait", "--urdf", long, "--samples", "40"],
        ]
        for argv in self.pick(cases):
            rc, _, err = self.cli(*argv)
            self.one_line_refusal(f"edges {' '.join(map(str, argv))[:120]}", rc, err)
        from matplotlib import animation

        def full(writer_self):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        movie = self.fresh("edges-movie") / "gait.gif"
        movie.write_bytes(b"old")
        with mock.patch.object(animation.PillowWriter, "finish", full):
            rc, _, err = self.cli("replay", "--gif", movie, "--samples", "40")
        if self.one_line_refusal("edges replay --gif on a full disk", rc, err):
            kept = movie.read_bytes() == b"old" and [p.name for p in movie.parent.iterdir()] == ["gait.gif"]
            self.record("edges replay --gif on a full disk: old movie kept, no temporary", kept)
        urdf = self.fresh("edges-urdf") / "robot.urdf"
        shutil.copy(default_urdf_path(), urdf)
        out = interrupted("edges-urdf-sweep", urdf=urdf)
        real = pathlib.Path.read_bytes

        def denied(path):
            if path == urdf:
                raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(path))
            return real(path)

        with mock.patch.object(pathlib.Path, "read_bytes", denied):
            rc, _, err = self.cli("sweep", "--resume", out)
        self.one_line_refusal("edges recorded URDF unreadable at resume", rc, err)
        urdf.unlink()
        urdf.mkdir()
        rc, _, err = self.cli("sweep", "--resume", out)
        self.one_line_refusal("edges recorded URDF now a folder", rc, err)
        out = interrupted("edges-version")
        m = json.loads((out / "partial" / "manifest.json").read_text())
        m["biped_hill_version"] = "0.0.1"
        (out / "partial" / "manifest.json").write_text(json.dumps(m))
        rc, _, err = self.cli("sweep", "--resume", out)
        if self.one_line_refusal("edges checkpoint of another version", rc, err):
            self.record("edges checkpoint of another version: named", "written by biped_hill 0.0.1" in err, err)

    def figures(self):
        out = self.fresh("figures")
        held = out / "held"
        env = {**os.environ, "BIPED_HILL_HOLD": "figure:1", "BIPED_HILL_HOLD_FILE": str(held)}
        proc = subprocess.Popen(
            [sys.executable, "-m", "biped_hill.cli", "reproduce", "--out", str(out / "o"), *SMALL_GRID[:-2]],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            start_new_session=True,
            env=env,
        )
        try:
            deadline = time.time() + 300
            while not held.exists() and proc.poll() is None and time.time() < deadline:
                time.sleep(0.05)
            self.record("figures a figure worker drew", held.exists(), "no figure worker waited")
            proc.kill()
            proc.wait(timeout=30)
            try:
                proc.communicate(timeout=10)
                closed = True
            except subprocess.TimeoutExpired:
                closed = False
            deadline = time.time() + 10
            while _group(proc.pid) and time.time() < deadline:
                time.sleep(0.1)
            self.record("figures SIGKILL of reproduce: pipes closed, no worker left", closed and not _group(proc.pid))
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)

    CLASSES = (
        "options",
        "urdf",
        "paths",
        "checkpoint",
        "disk",
        "work",
        "library",
        "signals",
        "memory",
        "scheduler",
        "edges",
        "figures",
    )


def _group(pgid: int) -> list[int]:
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(") ", 1)[1].split()
            except (OSError, IndexError):
                continue
            if int(fields[2]) == pgid and fields[0] != "Z":
                pids.append(int(d.name))
    return pids


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--small", action="store_true", help="a few cases per class (for the test suite)")
    parser.add_argument("--only", nargs="+", choices=Probe.CLASSES, help="probe only these classes")
    args = parser.parse_args(argv)
    os.environ.setdefault("MPLBACKEND", "Agg")
    probe = Probe(args.small)
    try:
        for name in args.only or Probe.CLASSES:
            before = probe.cases
            try:
                getattr(probe, name)()
            except Exception as exc:  # noqa: BLE001 - the probe itself must report, not crash
                probe.record(f"{name} (the class stopped)", False, f"{type(exc).__name__}: {exc}")
            print(f"{name:<11} {probe.cases - before:4d} cases")
    finally:
        shutil.rmtree(probe.tmp, ignore_errors=True)
    for line in probe.unclean:
        print(f"UNCLEAN {line}")
    print(f"{probe.cases - len(probe.unclean)} of {probe.cases} cases clean")
    return 1 if probe.unclean else 0


if __name__ == "__main__":
    sys.exit(main())
