"""The API reference: scripts/build_docs.py builds it from the docstrings with pdoc, and the
checked-in docs/api is what it builds."""

import subprocess
import sys
from pathlib import Path

import biped_hill

ROOT = Path(__file__).resolve().parents[1]


def test_reference_builds_documents_the_public_api_and_is_checked_in(tmp_path):
    built = tmp_path / "api"
    proc = subprocess.run(
        [sys.executable, "-W", "error", str(ROOT / "scripts" / "build_docs.py"), "--out", str(built)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    names = {p.relative_to(built).as_posix() for p in built.rglob("*.html")}
    assert {"index.html", "biped_hill.html", "biped_hill/gait.html", "biped_hill/replay.html"} <= names
    index = (built / "biped_hill.html").read_text()
    for name in biped_hill.__all__:
        if name != "__version__":
            assert f'id="{name}"' in index, f"{name} missing from the reference"
    gait = (built / "biped_hill" / "gait.html").read_text()
    assert "Parameters" in gait and "GaitResult" in gait  # numpydoc sections rendered

    committed = ROOT / "docs" / "api"
    have = {p.relative_to(committed).as_posix() for p in committed.rglob("*.html")}
    stale = sorted(n for n in names & have if (committed / n).read_bytes() != (built / n).read_bytes())
    assert have == names and not stale, (
        f"docs/api is out of date (missing {sorted(names - have)}, extra {sorted(have - names)}, changed {stale}): "
        "run python scripts/build_docs.py and commit docs/api"
    )
