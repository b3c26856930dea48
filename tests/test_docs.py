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
    _check_pages(built, names)

    committed = ROOT / "docs" / "api"
    have = {p.relative_to(committed).as_posix() for p in committed.rglob("*.html")}
    stale = sorted(n for n in names & have if (committed / n).read_bytes() != (built / n).read_bytes())
    assert have == names and not stale, (
        f"docs/api is out of date (missing {sorted(names - have)}, extra {sorted(have - names)}, changed {stale}): "
        "run python scripts/build_docs.py and commit docs/api"
    )


def _check_pages(built, names):
    """The landing page lists every module (subpackages' too); no page shows Sphinx's ``~`` literally;
    every attribute of the public API's page has a description (issue 28 point 6)."""
    import pkgutil
    import re

    index = (built / "index.html").read_text()
    every = ["biped_hill"] + [
        m.name
        for m in pkgutil.walk_packages(biped_hill.__path__, "biped_hill.")
        if not any(p.startswith("_") for p in m.name.split(".")[1:])
    ]
    for name in every:
        page = name.replace(".", "/") + ".html"
        assert f'href="{page}"' in index, f"the landing page does not list {name}"
        assert page in names, f"no page for {name}"
    assert len(every) > 80
    literal = sorted(n for n in names if "~biped_hill" in (built / n).read_text())
    assert not literal, f"pages that render a literal ~biped_hill: {literal}"
    public = (built / "biped_hill.html").read_text()
    parts = re.split(r'<div id="([\w.]+)" class="classattr">', public)
    empty = [
        name
        for name, body in zip(parts[1::2], parts[2::2], strict=True)
        if 'class="attr variable"' in body.split('class="classattr"')[0]
        and 'class="docstring"' not in body.split('class="classattr"')[0]
    ]
    assert not empty, f"attributes of the public API without a description: {empty}"
