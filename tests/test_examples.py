"""The tutorial in examples/ runs as written, at small sizes: one gait, a sweep, an arrangement, a
replay (its Meshcat server stopped afterwards) and the files read back with xarray and pandas."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "examples" / "tutorial.py"


def _servers(tag: str) -> set[int]:
    """PIDs of Meshcat servers whose environment carries ``tag``."""
    out = set()
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode()
                if "biped_hill.meshcat_server" in cmd and tag.encode() in (d / "environ").read_bytes().split(b"\0"):
                    out.add(int(d.name))
            except OSError:
                continue
    return out


@pytest.mark.slow
def test_the_tutorial_runs_every_step_and_leaves_no_server(tmp_path):
    pytest.importorskip("meshcat")
    tag = f"BIPED_HILL_TEST_TAG=tutorial-{os.getpid()}-{time.time_ns()}"
    env = {**os.environ, "MPLBACKEND": "Agg", "BIPED_HILL_TEST_TAG": tag.split("=", 1)[1]}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    proc = subprocess.run(
        [sys.executable, str(TUTORIAL), "--out", str(tmp_path), "--samples", "40", "--quick"],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout
    for step in ("1. one gait", "2. a sweep", "3. an arrangement", "4. a replay", "5. the files"):
        assert step in out, f"the tutorial did not print {step!r}:\n{out}"
    assert "Meshcat viewer: http://127.0.0.1:" in out and "the Hill muscle costs more" in out
    for name in ("gait.html", "gait.nc", "gait.csv", "gait.json", "sweep/sweep.nc", "sweep/sweep.csv"):
        assert (tmp_path / name).stat().st_size > 0, name
    time.sleep(0.3)
    assert _servers(tag) == set(), "the tutorial's Meshcat server outlived it"


def test_the_tutorial_is_documented_in_the_readme():
    readme = (ROOT / "README.md").read_text()
    assert "examples/tutorial.py" in readme
