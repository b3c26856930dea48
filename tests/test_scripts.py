"""The benchmark scripts run (smoke test at small sizes; they print, they do not time-test)."""

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


@pytest.mark.slow
def test_bench_quick_runs_and_prints_every_figure():
    proc = subprocess.run(
        [sys.executable, str(SCRIPTS / "bench.py"), "--quick", "--jobs", "2"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    for label in (
        "converged",
        "(a) one gait",
        "(b) the 108-gait sweep",
        "(c) fine geometry sweep",
        "(d) forward verification",
        "(e) the paper reproduction",
        "figures drawn in worker processes",
        "serial / workers",
        "ratio",
        "peak memory",
        "(f) issue 15's targets",
        "NumPy baseline against run_sweep",
        "the NumPy compute (target < 0.7x",
        "target < 5 s",
        "(g) issue 26's target",
        "run_gait: one new gait end to end",
        "sharing one template",
        "Pinocchio calls alone",
        "(h) one co-optimization",
        "free / held",
        "the default comparison",
    ):
        assert label in proc.stdout, label


def test_bench_sweep_runs():
    proc = subprocess.run(
        [sys.executable, str(SCRIPTS / "bench_sweep.py"), "--samples", "40", "--repeat", "1", "--no-command"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    assert "ratio" in proc.stdout and "108-gait sweep" in proc.stdout


def test_draw_arrangements_writes_the_figure(tmp_path):
    out = tmp_path / "arr.png"
    proc = subprocess.run(
        [sys.executable, str(SCRIPTS / "draw_arrangements.py"), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_probe_reliability_small_is_clean():
    """The adversarial probe of issue 13 at a small size: every case refuses or succeeds cleanly."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("probe_reliability", SCRIPTS / "probe_reliability.py")
    probe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(probe)
    proc = subprocess.run(
        [sys.executable, str(SCRIPTS / "probe_reliability.py"), "--small"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
    last = proc.stdout.strip().splitlines()[-1]
    n_clean, n_cases = int(last.split()[0]), int(last.split()[2])
    assert last.endswith("cases clean") and n_clean == n_cases >= 60, last
    for name in probe.Probe.CLASSES:
        assert f"{name} " in proc.stdout, name
