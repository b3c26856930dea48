"""The README's library examples run as written, and its two commands are the CI's."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_examples_run():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) >= 2
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)  # noqa: S102 - our own documentation
    assert namespace["s"].feasible is True


def test_readme_opens_with_the_two_commands_and_ci_runs_the_second():
    first_block = README.read_text().split("```")[1].strip().splitlines()
    assert len(first_block) == 2
    assert "biped-hill reproduce" in first_block[0] and "pytest" in first_block[1]
    ci = (README.parent / ".ci" / "run").read_text()
    assert "sed -n 2p" in ci and "README.md" in ci


def test_readme_reads_top_down_for_a_newcomer():
    text = README.read_text()
    lines = text.splitlines()
    assert lines[0] == "# biped_hill" and lines[1] == "" and lines[2], "a title, then what this is"
    first_code = text.index("```")
    intro = text[len(lines[0]) : first_code]
    assert "#" not in intro and len(intro.split()) < 60, "only a line or two between the title and the commands"
    after = text[text.index("```", first_code + 3) + 3 :]
    head = after[: after.index("\n## ")]
    for fact in ("out/", "report.html", "sweep.csv", "tests", "Chromium", "apt", " s ", "minutes"):
        assert fact in head, f"the commands' section does not say {fact!r}"
    assert text.index("## Command line") < text.index("## Library")
    links = re.findall(r"\]\((docs/api/[^)]+)\)", text)
    assert links and all((README.parent / link).is_file() for link in links)


def test_readme_layout_names_every_module():
    # the Layout section is how a newcomer finds a module: it must name each one that exists
    text = README.read_text()
    layout = text[text.index("## Layout") :]
    pkg = README.parent / "biped_hill"
    missing = []
    for path in sorted(pkg.rglob("*.py")):
        rel = path.relative_to(pkg)
        if rel.name in ("__init__.py", "__main__.py"):
            continue
        name = rel.stem
        if f"`{name}`" not in layout and f"`{rel.parent.name}/{name}.py`" not in layout:
            missing.append(str(rel))
    assert not missing, f"README Layout does not name: {missing}"
